"""Elastic equivalent contact (railsqueal.curving.elastic_contact) against Hertz and itself."""

import math

import numpy as np
import pytest

from railsqueal.contact.hertz import hertz_semi_axes_nb
from railsqueal.curving.creep import Material
from railsqueal.curving.elastic_contact import (
    elastic_equivalent_point,
    equivalent_curvatures,
    wheel_patch,
)
from railsqueal.geometry.contact import TrackWheelset

MAT = Material()


def _parabolic_strip(A, B, half_width=12e-3, n=241):
    sigma = np.linspace(0.0, 2 * half_width, n)
    s = sigma - half_width
    gap = B * s**2
    normals = np.tile([0.0, 0.0, 1.0], (n, 1))
    return s, sigma, gap, np.zeros(n), np.zeros(n), np.full(n, 2.0 * A), normals


@pytest.mark.parametrize("A,B", [(1.087, 1.764), (0.9, 6.6)])
def test_hertz_limit(A, B):
    """Constant curvatures: the discrete half-space solution is the Hertz ellipse.

    Reference: Hertz (hertz_semi_axes_nb, Johnson 1985 §4.2). With 10 elements per semi-axis
    the piecewise-constant discretisation leaves ~1–2 % on the approach and the semi-axes
    (Kalker 1990 §2.3 reports the same order for 10–20 elements across); tolerances 3 % (δ, a,
    b) and 6 % for the curvatures inverted from them (A + B ∝ a⁻³).
    """
    Q = 6.0e4
    a_h, b_h, _, d_h, _ = hertz_semi_axes_nb(A, B, Q, MAT.estar)
    s, sigma, gap, gamma, lead, k_roll, normals = _parabolic_strip(A, B)
    p = elastic_equivalent_point(s, sigma, gap, gamma, lead, k_roll, normals, Q,
                                 MAT.shear_modulus, MAT.poisson_ratio, a_h / 10, b_h / 10,
                                 h_max=1.5 * d_h)
    assert p.normal_force == pytest.approx(Q, rel=1e-6)
    assert p.approach == pytest.approx(d_h, rel=0.03)
    assert p.a == pytest.approx(a_h, rel=0.03)
    assert p.b == pytest.approx(b_h, rel=0.03)
    assert abs(p.s) < 0.05 * b_h and abs(p.x) < 0.05 * a_h  # centred on the symmetric gap
    Ae, Be = equivalent_curvatures(p.a, p.b, p.normal_force, MAT.estar)
    assert Ae == pytest.approx(A, rel=0.06) and Be == pytest.approx(B, rel=0.06)


def test_hertz_limit_converges():
    """The approach error falls with the element size (first-order or better)."""
    A, B, Q = 1.087, 1.764, 6.0e4
    a_h, b_h, _, d_h, _ = hertz_semi_axes_nb(A, B, Q, MAT.estar)
    strip = _parabolic_strip(A, B)
    errs = []
    for n in (5, 10):
        p = elastic_equivalent_point(*strip, Q, MAT.shear_modulus, MAT.poisson_ratio,
                                     a_h / n, b_h / n, h_max=1.5 * d_h)
        errs.append(abs(p.approach / d_h - 1.0))
    assert errs[1] < 0.7 * errs[0]


def test_equivalent_curvatures_round_trip():
    """Inverse of the Hertz semi-axes: exact to the bisection tolerance."""
    for A, B in ((1.087, 0.376), (0.9, 6.6), (0.36, 42.0)):
        a, b, _, _, _ = hertz_semi_axes_nb(A, B, 5e4, MAT.estar)
        Ae, Be = equivalent_curvatures(a, b, 5e4, MAT.estar)
        assert Ae == pytest.approx(A, rel=1e-8) and Be == pytest.approx(B, rel=1e-8)
    with pytest.raises(ValueError, match="expected > 0"):
        equivalent_curvatures(0.0, 1e-3, 5e4, MAT.estar)


@pytest.fixture(scope="module")
def sim1_outer():
    g = TrackWheelset()
    return g, wheel_patch(g, -6.21e-3, -4.58e-3, 1, 54820.0, MAT)


def test_conformal_flange_root_patch(sim1_outer):
    """Sim. I outer wheel: the rigid gap stays < 0.09 mm over s = −31 … −38 mm (conformal).

    The elastic patch must contain the rigid contact point, extend towards the flank beyond a
    Hertz half-width, carry the wheel load, and its resultant normal must lie between the
    rigid point's 30.5° and the flank's 70°.
    """
    g, (rigid, patch, eq) = sim1_outer
    a_h, b_h, _, _, _ = hertz_semi_axes_nb(rigid.A, rigid.B, 54820.0 / math.cos(
        rigid.gamma_track), MAT.estar)
    lo, hi = patch.s_extent
    assert lo < rigid.s < hi
    assert rigid.s - lo > 1.5 * b_h  # wider than a Hertz ellipse towards the flank
    assert patch.normal_force * patch.normal[2] == pytest.approx(54820.0, rel=1e-6)
    assert rigid.gamma_track < eq.gamma_track < math.radians(70.0)
    assert eq.s < rigid.s


def test_conformal_patch_mesh_convergence(sim1_outer):
    """Second resolution: centroid, normal angle and approach agree with a 1.5× finer grid."""
    g, (_, coarse, eq) = sim1_outer
    _, fine, eqf = wheel_patch(g, -6.21e-3, -4.58e-3, 1, 54820.0, MAT,
                               elements_per_semi_axis=9.0)
    assert fine.s == pytest.approx(coarse.s, abs=0.3e-3)
    assert math.degrees(abs(eqf.gamma_track - eq.gamma_track)) < 1.0
    assert fine.approach == pytest.approx(coarse.approach, rel=0.03)


def test_mirror_symmetry_centred():
    """Centred wheelset: inner and outer wheel patches are mirror images."""
    g = TrackWheelset()
    _, pi, ei = wheel_patch(g, 0.0, 0.0, 0, 5e4, MAT)
    _, po, eo = wheel_patch(g, 0.0, 0.0, 1, 5e4, MAT)
    assert pi.s == pytest.approx(po.s, abs=1e-9)
    assert ei.gamma_track == pytest.approx(eo.gamma_track, abs=1e-9)
    assert pi.approach == pytest.approx(po.approach, rel=1e-9)


def test_table_reports_where_the_elastic_contact_fails(monkeypatch):
    """A non-converging elastic solve becomes a ValueError that names the wheel, y and ψ."""
    import railsqueal.curving.elastic_contact as ec
    from railsqueal.curving.contact_table import build_contact_table

    def fail(*args, **kwargs):
        raise RuntimeError("the contact set did not settle")

    monkeypatch.setattr(ec, "wheel_patch", fail)
    with pytest.raises(ValueError, match=r"inner wheel at lateral shift y=0 m, yaw psi=0 rad"):
        build_contact_table(TrackWheelset(), np.array([0.0, 1e-3]), np.array([0.0]),
                            elastic=(5e4, MAT, 4.0))


def test_fft_cg_normal_solver_equals_the_dense_one(sim1_outer):
    """curving.elastic_normal_solver: fft_cg solves the same discrete problem as the dense
    active set (contact/normal_cg.py): on Simulation I's conformal outer patch, and at 1.5x the
    resolution, the equivalent point agrees to 1e-7 (s, approach, normal force, angle)."""
    g, (_, dense, eq) = sim1_outer
    for per_axis, ref in ((6.0, (dense, eq)), (9.0, None)):
        _, cg, eqc = wheel_patch(g, -6.21e-3, -4.58e-3, 1, 54820.0, MAT,
                                 elements_per_semi_axis=per_axis, normal_solver="fft_cg")
        if ref is None:
            _, d, e = wheel_patch(g, -6.21e-3, -4.58e-3, 1, 54820.0, MAT,
                                  elements_per_semi_axis=per_axis)
        else:
            d, e = ref
        assert cg.n_elements == d.n_elements
        assert cg.s == pytest.approx(d.s, abs=1e-9)
        assert cg.approach == pytest.approx(d.approach, rel=1e-7)
        assert cg.normal_force == pytest.approx(d.normal_force, rel=1e-7)
        assert eqc.gamma_track == pytest.approx(e.gamma_track, abs=1e-7)
    with pytest.raises(ValueError, match="elastic_normal_solver"):
        wheel_patch(g, -6.21e-3, -4.58e-3, 1, 54820.0, MAT, normal_solver="lu")
