"""Stage outputs (datasets for rail_modes.h5, figures) and contact-point evaluation."""

import numpy as np
import pytest

from railsqueal.track import moving_frame as mf
from railsqueal.track import stage
from railsqueal.track.stage import contact_point

STEEL = {"youngs_modulus_pa": 2.1e11, "poisson_ratio": 0.3, "density_kg_m3": 7800.0}


@pytest.fixture(scope="module")
def small_stage():
    cfg = {"rail_length_m": 5.0, "mesh_size_m": 0.02, "mesh_head_size_m": 0.012,
           "receptance_n_points": 20, "receptance_f_max_hz": 1000.0}
    return stage.compute(cfg, 1000.0, STEEL)


def test_datasets_complete(small_stage, tmp_path):
    for name, v in small_stage.items():
        arr, units, desc = v
        assert isinstance(units, str) and units and isinstance(desc, str) and desc, name
        assert np.all(np.isfinite(np.asarray(arr).real)), name
    f = small_stage["frequency_hz"][0]
    assert f.max() <= 1100.0 + 1e-9  # f_max (1 + 10 % margin)
    n = f.size
    assert small_stage["theta_contact"][0].shape == (3, n)
    assert small_stage["block_ptr"][0][-1] == n
    # COO of the modal matrices addresses modes only within their |k| block
    j = small_stage["j"][0]
    r, c = small_stage["C_W_row"][0], small_stage["C_W_col"][0]
    assert np.all(j[r] == j[c])
    # the basis rebuilt from the datasets reproduces theta at the contact point
    modes = stage.modes_from_datasets(small_stage)
    y, z = small_stage["contact_point_yz"][0]
    phi, dphi = mf.theta_at(modes, y, z)
    np.testing.assert_allclose(phi, small_stage["theta_contact"][0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(dphi, small_stage["dtheta_dx_contact"][0], rtol=1e-12, atol=0)
    assert modes.length == pytest.approx(5.0, rel=1e-12)
    paths = stage.make_figures(small_stage, tmp_path)
    assert all(p.exists() and p.stat().st_size > 1000 for p in paths)


def test_bad_materials():
    with pytest.raises(ValueError, match="materials"):
        stage.compute({}, 1000.0, {"poisson_ratio": 0.3})


def test_theta_derivative_and_interpolation(short_rail, rail_mesh):
    # d theta / dx against a central difference of theta_at along X (independent of the
    # analytic derivative formulas); theta at a mesh node equals the nodal vector.
    y, z = contact_point(rail_mesh, 0.01)
    h = 1e-5
    p0, d0 = mf.theta_at(short_rail, y, z, 0.0)
    pp, _ = mf.theta_at(short_rail, y, z, h)
    pm, _ = mf.theta_at(short_rail, y, z, -h)
    fd = (pp - pm) / (2 * h)
    assert np.abs(fd - d0).max() < 1e-6 * np.abs(d0).max()
    node = int(np.argmax(rail_mesh.nodes[:, 1]))
    yn, zn = rail_mesh.nodes[node]
    pn, _ = mf.theta_at(short_rail, yn, zn, 0.0)
    r = np.flatnonzero(short_rail.kind == 1)[0]
    v = short_rail.V[3 * node:3 * node + 3, short_rail.branch_of_mode[r]]
    np.testing.assert_allclose(pn[1:, r], v[1:], rtol=1e-10, atol=1e-14)
    with pytest.raises(ValueError, match="outside"):
        mf.theta_at(short_rail, 0.0, 0.5)


def test_contact_point_on_surface(rail_mesh):
    y, z = contact_point(rail_mesh, 0.0)
    assert z == pytest.approx(0.172, abs=1e-9)
    y, z = contact_point(rail_mesh, 0.02)
    assert 0.165 < z < 0.172


def test_section_symmetry_of_modes(short_rail, rail_mesh):
    # The section is symmetric in Y, so the modal sum S = sum_r phi_r phi_r^T / omega_r^2 at
    # (y, z) and (-y, z) must have equal YY, ZZ and opposite YZ entries. This is what lets one
    # basis serve both rails (mirrored, theta_at(mirror=True)). The unstructured gmsh mesh is
    # symmetric only to ~1e-3, hence 1 %.
    y, z = contact_point(rail_mesh, 0.015)
    w2 = short_rail.omega**2
    p, _ = mf.theta_at(short_rail, y, z)
    q, _ = mf.theta_at(short_rail, -y, z)
    A, B = (p / w2) @ p.T, (q / w2) @ q.T
    assert B[2, 2] == pytest.approx(A[2, 2], rel=1e-2)
    assert B[1, 1] == pytest.approx(A[1, 1], rel=1e-2)
    assert B[1, 2] == pytest.approx(-A[1, 2], rel=2e-2)
    assert abs(A[1, 2]) > 0.05 * np.sqrt(A[1, 1] * A[2, 2])  # the coupling is not trivial
    # API of the mirrored basis (an identity, not physics): rail 2 at -y is rail 1 at y
    pm, _ = mf.theta_at(short_rail, -y, z, mirror=True)
    np.testing.assert_allclose(pm[1], -p[1])
    np.testing.assert_allclose(pm[[0, 2]], p[[0, 2]])


# ----------------------------------------------------------------------------- receptance
def test_pole_receptance_equals_the_block_solve(short_rail, rail_mesh):
    """The receptance from the poles and residues (one eigen-decomposition per block) equals
    the per-frequency block solve of Eq. (24) at V = 0, damping included."""
    y, z = contact_point(rail_mesh, 0.0)
    w = 2 * np.pi * np.array([60.0, 333.0, 1234.5, 2000.0])
    H0 = mf.modal_receptance(short_rail, y, z, w)
    H1 = mf.pole_receptance(mf.receptance_poles(short_rail, y, z), w)
    assert np.abs(H1 - H0).max() < 1e-9 * np.abs(H0).max()


@pytest.mark.validate  # a dense frequency sweep of the receptance, ~13 s
def test_receptance_grid_resolves_every_peak(short_rail, rail_mesh):
    """Issue 14, item 11: every peak of |H| (vertical and lateral, found on a 100 000-point
    grid) is on the stage's grid (20 log-spaced points + each resonance and its half-power
    points) within 2 % of its frequency and 5 % of its height; the 20 log-spaced points alone
    miss most of them."""
    from scipy.signal import find_peaks

    y, z = contact_point(rail_mesh, 0.0)
    poles = mf.receptance_poles(short_rail, y, z)
    grid = mf.receptance_frequencies(poles[0], 50.0, 2000.0, 20)
    base = np.geomspace(50.0, 2000.0, 20)
    fine = np.linspace(50.0, 2000.0, 100_000)

    def resolved(freqs, i):
        top = np.abs(mf.pole_receptance(poles, 2 * np.pi * fine)[:, i, i])
        h = np.abs(mf.pole_receptance(poles, 2 * np.pi * freqs)[:, i, i])
        peaks, _ = find_peaks(top)
        assert len(peaks) >= 5
        near = [np.abs(freqs - fine[k]) <= 0.02 * fine[k] for k in peaks]
        return np.array([h[m].max() / top[k] if m.any() else 0.0
                         for k, m in zip(peaks, near, strict=True)])

    for i in (1, 2):
        assert resolved(grid, i).min() > 0.95, i
        assert np.mean(resolved(base, i) > 0.95) < 0.5, i
    lam = poles[0][poles[0].imag > 0]
    fd = lam.imag[(lam.imag >= 2 * np.pi * 50.0) & (lam.imag <= 2 * np.pi * 2000.0)] / (2 * np.pi)
    assert np.all(np.min(np.abs(grid[None, :] - fd[:, None]), axis=1) < 1e-6)


def test_receptance_figure_shows_magnitude_phase_and_the_damping(small_stage):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = small_stage["receptance_frequency_hz"][0]
    assert f.size > 20  # the stage's 20 log-spaced points and the resonances below 1 kHz
    fig = stage.receptance_figure(small_stage, plt)
    ax_m, ax_p = fig.axes
    assert ax_m.get_ylabel() == "|receptance| [m/N]" and ax_p.get_ylabel() == "phase [deg]"
    assert ax_p.get_xlabel() == "frequency f [Hz]"
    for ax in (ax_m, ax_p):
        assert [t.get_text() for t in ax.get_legend().get_texts()] == ["vertical", "lateral"]
        assert all(line.get_xdata().size == f.size for line in ax.get_lines())
    phase = ax_p.get_lines()[0].get_ydata()
    assert phase.min() >= -180.0 and phase.max() <= 0.0  # a passive driving-point receptance
    title = fig._suptitle.get_text()
    assert "η = 0 (the paper's" in title and f"{f.size} frequency points" in title
    plt.close(fig)
    damped = dict(small_stage, rail_loss_factor=(np.array([0.02]), "1", "eta"))
    fig = stage.receptance_figure(damped, plt)
    assert "rail loss factor η = 0.02 (track.rail_loss_factor)" in fig._suptitle.get_text()
    plt.close(fig)
