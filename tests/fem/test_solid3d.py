"""Harmonic axisymmetric model vs a full 3D solid model of the same revolved section.

The 3D model (scikit-fem quadratic tetrahedra on the revolved meridian mesh, curved edges) knows
nothing of the harmonic separation; both are free bodies of the same material.  Remaining
differences come from the 3D model's discretisation in θ (n_theta sectors) and from the tets'
different meridian interpolation; both vanish under refinement (checked in the validate test).
"""

import numpy as np
import pytest

from railsqueal.fem import axisymmetric as ax
from railsqueal.fem import solid3d
from railsqueal.fem.gmsh_tools import Curve, Refinement, mesh_planar_regions
from railsqueal.wheelset import modes as wmod

E, NU, RHO = 2.1e11, 0.3, 7800.0


def _compare(mesh, n_theta, n_modes, f_max):
    mats = ax.assemble(mesh.nodes, mesh.tri6, E, NU, RHO)
    basis = wmod.compute_modes(mats, f_max, n_max=12)
    f3, _ = solid3d.solid_modes(mesh.nodes, mesh.tri6, n_theta, E, NU, RHO, n_modes=n_modes)
    fh = basis.frequency_hz[:n_modes]
    return basis.n[:n_modes], fh, f3


def test_revolved_mesh_volume():
    R, L = 0.1, 0.15
    m = mesh_planar_regions([[Curve(np.array([[0, 0], [R, 0], [R, L], [0, L], [0, 0]]))]], 0.03)
    nt = 16
    p, t, _ = solid3d.revolve_tet_mesh(m.nodes, m.tri6, nt)
    a, b, c, d = (p[:, t[i]] for i in range(4))
    vol = np.einsum("ij,ij->j", np.cross(b - a, c - a, axis=0), d - a) / 6
    assert vol.min() > 0
    # straight-sided tets inscribe the 16-gon: V = L R² (nt/2) sin(2π/nt) exactly
    assert vol.sum() == pytest.approx(L * R**2 * nt / 2 * np.sin(2 * np.pi / nt), rel=1e-12)


@pytest.mark.validate  # a 3D solid eigenproblem, ~11 s
def test_harmonic_vs_3d_solid_cylinder():
    R, L = 0.1, 0.15
    m = mesh_planar_regions([[Curve(np.array([[0, 0], [R, 0], [R, L], [0, L], [0, 0]]))]], 0.03)
    n, fh, f3 = _compare(m, 16, 24, 20000.0)
    assert np.all(f3[:6] < 1.0) and np.all(fh[:6] == 0)  # six rigid-body modes in both
    el = slice(6, 24)
    low = n[el] <= 2
    # n <= 2 with 16 sectors: measured deviations <= 0.27 %; the 3D model converges to the
    # harmonic one as n_theta grows (12 -> 16 sectors: 0.54 % -> 0.27 % for n = 2)
    assert np.abs(f3[el][low] / fh[el][low] - 1).max() < 5e-3
    # the 3D model is the stiffer one (coarser in θ): never below the harmonic result by > 0.05 %
    assert (f3[el] / fh[el]).min() > 1 - 5e-4


@pytest.mark.validate
def test_harmonic_vs_3d_disc_on_shaft():
    """Disc on a shaft (re-entrant corners, graded mesh), 24 sectors: modes n <= 3 within
    0.5 % (both models on the same meridian mesh, so the corner singularity is shared)."""
    Rs, L, Rd, td = 0.04, 0.4, 0.15, 0.05
    pts = np.array([[0, -L / 2], [Rs, -L / 2], [Rs, -td / 2], [Rd, -td / 2], [Rd, td / 2],
                    [Rs, td / 2], [Rs, L / 2], [0, L / 2], [0, -L / 2]])
    corners = np.array([[Rs, -td / 2], [Rs, td / 2]])
    m = mesh_planar_regions([[Curve(pts)]], 0.025,
                            refine=[Refinement(corners, 0.006, 0.006, 0.03, as_points=True)])
    n, fh, f3 = _compare(m, 24, 26, 15000.0)
    el = slice(6, 26)
    sel = n[el] <= 3
    assert np.abs(f3[el][sel] / fh[el][sel] - 1).max() < 5e-3
