"""Kalker's exact tangential theory (contact/kalker.py) against independent references.

References: Carter (1926) 2D closed form (Johnson 1985, §8.2), Cattaneo–Mindlin (Johnson 1985,
Eqs. 7.39–7.42), Kalker's creep coefficients (Kalker 1990, Table E.3, as tabulated in CONTACT's
``m_hertz.f90`` subroutine ``linrol``), Hertz (Johnson 1985, Eqs. 4.22–4.23).
"""

import math

import numba
import numpy as np
import pytest
from scipy import integrate

from railsqueal.contact.grid import ContactGrid, grid_for_ellipse, hertz_pressure
from railsqueal.contact.kalker import (
    OUT_F1,
    NonSteadyKalker,
    make_state,
    nonsteady_step,
    solve_shift,
    solve_steady,
)
from railsqueal.contact.kalker_normal import solve_normal
from railsqueal.contact.types import ADHESION, OUTSIDE, SLIP

G = 80e9
MU = 0.3
F3 = 10e3

# Kalker (1990) Table E.3 (via CONTACT m_hertz.f90 `linrol`): (C11, C22, C23) for
# a/b -> {nu: (...)}. a/b > 1 rows are the table's b/a = 0.2, 0.5 rows of the "a > b" part.
KALKER_TABLE = {
    0.2: {0.0: (2.59, 2.59, 0.483), 0.25: (3.37, 2.63, 0.603), 0.5: (4.81, 2.66, 0.809)},
    0.5: {0.0: (2.88, 2.88, 0.827), 0.25: (3.62, 3.01, 0.929), 0.5: (4.83, 3.14, 1.07)},
    1.0: {0.0: (3.40, 3.40, 1.33), 0.25: (4.12, 3.67, 1.47), 0.5: (5.20, 3.98, 1.63)},
    2.0: {0.0: (4.37, 4.37, 2.35), 0.25: (5.10, 4.90, 2.62), 0.5: (6.11, 5.56, 2.96)},
    5.0: {0.0: (6.96, 6.96, 5.72), 0.25: (7.78, 8.14, 6.63), 0.5: (8.82, 9.79, 7.89)},
}


def _aligned_grid(a, b, n):
    """n elements over 2a and 2b with element edges on the ellipse's bounding box, 1 spare row."""
    return ContactGrid(n + 2, n + 2, 2 * a / n, 2 * b / n)


def _creep_coefficients(aob, nu, n):
    c = 5e-3
    a, b = c * math.sqrt(aob), c / math.sqrt(aob)
    grid = _aligned_grid(a, b, n)
    p0 = 3 * F3 / (2 * math.pi * a * b)
    xi = 1e-4 * 2 * MU * p0 * (1 - nu) / G  # 1e-4 of Carter's saturation: full adhesion
    s1 = solve_steady(grid, F3=F3, a=a, b=b, xi1=xi, mu=MU, G=G, nu=nu)
    s2 = solve_steady(grid, F3=F3, a=a, b=b, xi1=0.0, xi2=xi, mu=MU, G=G, nu=nu)
    s3 = solve_steady(grid, F3=F3, a=a, b=b, xi1=0.0, phi=xi / c, mu=MU, G=G, nu=nu)
    assert s1.slip_fraction == 0.0 and s2.slip_fraction == 0.0
    # Kalker: F1 = -G c² C11 ξ1, F2 = -G c² (C22 ξ2 + c C23 φ), c² = ab
    return (-s1.F1 / (G * a * b * xi), -s2.F2 / (G * a * b * xi),
            -s3.F2 / (G * (a * b) ** 1.5 * xi / c))


@pytest.mark.validate  # a grid-refinement series of steady solves, ~20 s
def test_creep_coefficients_circle_converge_to_kalker():
    # Piecewise-constant tractions converge like O(h) (Kalker 1990 §5.4): 10 → 20 elements
    # per axis must halve the error roughly, and at 20 elements all three coefficients are
    # within 3 % of the table (measured: +1.9 %, +2.3 %, −2.6 %).
    ref = KALKER_TABLE[1.0][0.25]
    c10 = _creep_coefficients(1.0, 0.25, 10)
    c20 = _creep_coefficients(1.0, 0.25, 20)
    for v10, v20, r in zip(c10, c20, ref, strict=False):
        assert abs(v20 / r - 1) < 0.03
        assert abs(v20 / r - 1) < 0.8 * abs(v10 / r - 1)


@pytest.mark.validate
@pytest.mark.parametrize("aob", sorted(KALKER_TABLE))
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_creep_coefficients_table(aob, nu):
    # 20 and 40 elements per axis; the error decreases and the Richardson extrapolation
    # 2·C(40) − C(20) (first-order convergence) is within 2 % of the 3-digit table.
    ref = KALKER_TABLE[aob][nu]
    c20 = _creep_coefficients(aob, nu, 20)
    c40 = _creep_coefficients(aob, nu, 40)
    for v20, v40, r in zip(c20, c40, ref, strict=False):
        assert abs(v40 / r - 1) <= abs(v20 / r - 1) + 2e-3
        assert (2 * v40 - v20) == pytest.approx(r, rel=0.02)


# ---------------------------------------------------------------- Carter ------------------


def _carter_strip(xi, a, b, nu):
    """Carter's 2D creep law applied strip by strip over the ellipse (exact as b/a → ∞)."""
    p0 = 3 * F3 / (2 * math.pi * a * b)

    def f(y):
        r = 1 - (y / b) ** 2
        force_per_length = math.pi / 2 * a * p0 * r
        xi_sat = 2 * MU * p0 * math.sqrt(r) * (1 - nu) / G  # μa/R of the strip, E* = G/(1−ν)
        k = min(abs(xi) / xi_sat, 1.0)
        return MU * force_per_length * (1 - (1 - k) ** 2)

    return -math.copysign(integrate.quad(f, -b, b, limit=200)[0], xi)


@pytest.mark.parametrize("k", [0.1, 0.3, 0.6])
def test_carter_elongated_contact(k):
    # b = 10 a; 8 elements over a (rolling), 10 over b: measured deviation ≤ 1.9 % of μF3,
    # halving on a 2x finer grid (validate test). Tolerance 3 % of μF3.
    nu = 0.28
    a, b = 2e-3, 20e-3
    grid = grid_for_ellipse(a, b, a / 8, b / 10, margin=1.08)
    xc = 2 * MU * (3 * F3 / (2 * math.pi * a * b)) * (1 - nu) / G
    s = solve_steady(grid, F3=F3, a=a, b=b, xi1=k * xc, mu=MU, G=G, nu=nu)
    assert s.F1 == pytest.approx(_carter_strip(k * xc, a, b, nu), abs=0.03 * MU * F3)
    # adhesion at the leading edge (x1 > 0), slip at the trailing edge (Carter)
    row = s.status[:, grid.n2 // 2]
    inside = np.nonzero(row != OUTSIDE)[0]
    assert row[inside[-1]] == ADHESION and row[inside[0]] == SLIP


@pytest.mark.validate
def test_carter_elongated_contact_fine():
    nu = 0.28
    a, b = 2e-3, 20e-3
    xc = 2 * MU * (3 * F3 / (2 * math.pi * a * b)) * (1 - nu) / G
    for k in (0.1, 0.3, 0.6):
        errs = []
        for na, nb in ((8, 10), (16, 20)):
            grid = grid_for_ellipse(a, b, a / na, b / nb, margin=1.08)
            s = solve_steady(grid, F3=F3, a=a, b=b, xi1=k * xc, mu=MU, G=G, nu=nu)
            errs.append(abs(s.F1 - _carter_strip(k * xc, a, b, nu)) / (MU * F3))
        assert errs[1] < 0.01 and errs[1] < errs[0]


def test_full_slip_reaches_traction_bound():
    nu = 0.28
    a, b = 2e-3, 20e-3
    grid = grid_for_ellipse(a, b, a / 8, b / 10, margin=1.08)
    xc = 2 * MU * (3 * F3 / (2 * math.pi * a * b)) * (1 - nu) / G
    s = solve_steady(grid, F3=F3, a=a, b=b, xi1=20 * xc, mu=MU, G=G, nu=nu)
    inside = s.status != OUTSIDE
    assert np.all(s.status[inside] == SLIP)
    tn = np.hypot(*s.traction)[inside]
    # every element exactly on the bound (closed-form local solve, 1e-12 relative)
    assert np.allclose(tn, MU * s.pressure[inside], rtol=1e-12)
    # |F| = μF3 up to the small lateral slip component from the ν coupling (< 1e-4 here)
    assert math.hypot(s.F1, s.F2) == pytest.approx(MU * F3, rel=1e-4)
    assert s.F1 < 0


# ---------------------------------------------------------------- Cattaneo ----------------


@pytest.mark.parametrize("nu", [0.0, 0.28])
@pytest.mark.parametrize("ratio", [0.3, 0.6, 0.9])
def test_cattaneo_mindlin_shift(nu, ratio):
    # Two identical spheres pressed by P, shifted by δ: Q = μP[1 − (1 − 8Gaδ/(3μP(2−ν)))^{3/2}],
    # stick radius c/a = (1 − Q/μP)^{1/3} (Johnson 1985 Eqs. 7.41–7.42; exact for ν = 0).
    # 10 elements per radius: measured |ΔQ| ≤ 0.3 % of μP and c/a within 0.015 (the stick
    # area counts whole elements); tolerances 1 % and 0.03 (≈ one element, dx/a = 0.1 → the
    # equivalent radius √(area/π) resolves ≈ dx²/(2πc) ... < 0.03).
    a = 5e-3
    grid = grid_for_ellipse(a, a, a / 10, a / 10, margin=1.05)
    delta = 3 * MU * F3 * (2 - nu) / (8 * G * a) * (1 - (1 - ratio) ** (2 / 3))
    s = solve_shift(grid, F3=F3, a=a, b=a, shift1=delta, mu=MU, G=G, nu=nu)
    assert -s.F1 == pytest.approx(ratio * MU * F3, abs=0.01 * MU * F3)
    assert abs(s.F2) < 1e-6 * F3
    c = math.sqrt((s.status == ADHESION).sum() * grid.dx * grid.dy / math.pi)
    assert c / a == pytest.approx((1 - ratio) ** (1 / 3), abs=0.03)


def test_shift_from_previous_state_unloads_elastically():
    # Loading to δ then back by a small amount: reversed slip starts at the edge
    # (Mindlin unloading), the force decreases and stays below the loading curve.
    nu = 0.0
    a = 5e-3
    grid = grid_for_ellipse(a, a, a / 10, a / 10, margin=1.05)
    d = 3 * MU * F3 * 2 / (8 * G * a) * (1 - 0.4 ** (2 / 3))
    s1 = solve_shift(grid, F3=F3, a=a, b=a, shift1=d, mu=MU, G=G, nu=nu)
    s2 = solve_shift(grid, F3=F3, a=a, b=a, shift1=-0.1 * d, mu=MU, G=G, nu=nu, previous=s1)
    assert -s2.F1 < -s1.F1
    # Mindlin unloading: Q* − Q = 2μP[1 − (1 − (Q*−Q)/(2μP))] ... linear start: the change
    # of force for a small reversal equals the initial (full-stick) stiffness 4Ga/(2−ν).
    dq = -(s1.F1 - s2.F1)
    assert dq == pytest.approx(4 * G * a / (2 - nu) * 0.1 * d, rel=0.05)


# ---------------------------------------------------------------- non-steady -------------


@pytest.mark.parametrize("frac", [1.0, 0.43])
def test_onset_of_rolling_approaches_steady(frac):
    # Kalker's "from Cattaneo to Carter": start unloaded, roll with constant creepage. With a
    # step of exactly dx the non-steady equations are the steady ones, so the transient must
    # reach the steady solution (measured: 2 % after two contact lengths, 4e-4 after 3.75,
    # 3e-10 in the traction after 19; test 1e-5 after 8); with Δ = 0.43 dx the discretisation
    # differs by O(dx): tolerance 1 %. After two contact lengths (4a) the force is within 3 %
    # of steady; after a/4 it is still far from it.
    nu = 0.28
    a, b = 3e-3, 3e-3
    grid = grid_for_ellipse(a, b, a / 8, b / 8, margin=1.1)
    xi1, xi2 = 0.3 * 2 * MU * (3 * F3 / (2 * math.pi * a * b)) * (1 - nu) / G, 0.0
    st = solve_steady(grid, F3=F3, a=a, b=b, xi1=xi1, xi2=xi2, mu=MU, G=G, nu=nu, tol=1e-9)
    ns = NonSteadyKalker(grid, G, nu, tol=1e-9)
    dist = frac * grid.dx
    n = int(round(8 * 2 * a / dist))
    hist = []
    for _ in range(n):
        sol = ns.step(F3=F3, a=a, b=b, xi1=xi1, xi2=xi2, mu=MU, distance=dist)
        hist.append(sol.F1)
    hist = np.array(hist)
    travelled = dist * np.arange(1, n + 1)
    tol_end = 1e-5 if frac == 1.0 else 1e-2
    assert hist[-1] == pytest.approx(st.F1, rel=tol_end)
    assert hist[np.searchsorted(travelled, 4 * a)] == pytest.approx(st.F1, rel=0.03)
    assert abs(hist[np.searchsorted(travelled, 0.25 * a)]) < 0.7 * abs(st.F1)


def test_nonsteady_contact_lost_and_found_and_changing_patch():
    nu = 0.28
    grid = grid_for_ellipse(4e-3, 4e-3, 0.25e-3, 0.5e-3, margin=1.3)
    ns = NonSteadyKalker(grid, G, nu)
    kw = dict(xi1=1e-3, xi2=-5e-4, phi=0.5, mu=MU, distance=0.111e-3)
    for k in range(40):
        F = F3 * (1 + 0.3 * math.sin(k / 5))
        a = 3e-3 * (F / F3) ** (1 / 3)  # Hertz: a ∝ F^{1/3}
        s = ns.step(F3=F, a=a, b=a, **kw)
        assert np.all(np.hypot(*s.traction) <= MU * s.pressure * (1 + 1e-12) + 1e-9)
    s = ns.step(F3=0.0, a=0.0, b=0.0, **kw)
    assert s.F1 == 0.0 and s.F2 == 0.0 and np.all(s.status == OUTSIDE)
    s = ns.step(F3=F3, a=3e-3, b=3e-3, **kw)  # found again: unloaded start, small force
    assert 0 < abs(s.F1) < 0.2 * MU * F3
    with pytest.raises(ValueError, match="grid"):
        ns.step(F3=F3, a=6e-3, b=3e-3, **kw)


@numba.njit
def _user_loop(st, n, F3, a, b, xi1, mu, dist):
    acc = 0.0
    for _ in range(n):
        code = nonsteady_step(st, F3, a, b, xi1, 0.0, 0.0, mu, dist, 1e-7, 500)
        if code < 0:
            return -1.0
        acc = st.out[OUT_F1]
    return acc


def test_nonsteady_step_inside_user_numba_loop():
    # The same 60 steps through the Python wrapper and through a user numba loop agree.
    grid = grid_for_ellipse(3e-3, 3e-3, 0.25e-3, 0.5e-3, margin=1.1)
    st = make_state(grid, G, 0.28)
    f_jit = _user_loop(st, 60, F3, 3e-3, 3e-3, 1e-3, MU, 0.111e-3)
    ns = NonSteadyKalker(grid, G, 0.28, tol=1e-7, maxit=500)
    for _ in range(60):
        s = ns.step(F3=F3, a=3e-3, b=3e-3, xi1=1e-3, mu=MU, distance=0.111e-3)
    assert f_jit == pytest.approx(s.F1, rel=1e-12)


# ---------------------------------------------------------------- energy / signs ----------


@pytest.mark.parametrize("angle", np.linspace(0.0, 2 * math.pi, 7)[:-1])
def test_small_creepage_dissipates_energy(angle):
    # DESIGN.md §4: ξ = (v_wheel − v_rail)/V, forces on the wheel → the rigid-slip power
    # ∫ q·w dA = F1ξ1 + F2ξ2 + Mz·φ < 0 (energy dissipated), and locally the traction never
    # does positive work on the slip (q·s ≤ 0 in every element). Without spin: F·ξ < 0.
    nu = 0.28
    a, b = 3e-3, 2e-3
    grid = grid_for_ellipse(a, b, a / 8, b / 8, margin=1.1)
    xi = 1e-4 * np.array([math.cos(angle), math.sin(angle)])
    s = solve_steady(grid, F3=F3, a=a, b=b, xi1=xi[0], xi2=xi[1], phi=0.3, mu=MU, G=G, nu=nu)
    assert s.F1 * xi[0] + s.F2 * xi[1] + s.Mz * 0.3 < 0
    assert np.all((s.traction * s.slip).sum(axis=0) <= 1e-12 * MU * s.pressure.max())
    ns = NonSteadyKalker(grid, G, nu)
    for _ in range(10):
        t = ns.step(F3=F3, a=a, b=b, xi1=xi[0], xi2=xi[1], mu=MU, distance=0.1e-3)
    assert t.F1 * xi[0] + t.F2 * xi[1] < 0
    assert np.all((t.traction * t.slip).sum(axis=0) <= 1e-12 * MU * t.pressure.max())


# ---------------------------------------------------------------- normal / Hertz ----------


def _hertz_normal_error(n):
    nu = 0.28
    R = 0.3
    a = 4e-3
    delta = a * a / R
    grid = ContactGrid(int(n * 1.3) * 2, int(n * 1.3) * 2, a / n, a / n)
    x1, x2 = np.meshgrid(grid.x1, grid.x2, indexing="ij")
    p = solve_normal(grid, (x1**2 + x2**2) / (2 * R), delta, G, nu)
    F = p.sum() * grid.element_area
    Estar = G / (1 - nu)  # combined, identical bodies: 1/E* = (1 − ν)/G
    F_ref = 4 / 3 * Estar * math.sqrt(R) * delta**1.5
    return abs(F / F_ref - 1)


def test_normal_solve_converges_to_hertz():
    # Boussinesq solve with 6 and 12 elements per contact radius: force error vs Hertz
    # measured 0.25 % and 0.048 % (about second order); require < 1 % and a decrease by > 2.
    e6, e12 = _hertz_normal_error(6), _hertz_normal_error(12)
    assert e12 < 0.01 and e12 < 0.5 * e6


@pytest.mark.validate
def test_normal_solve_converges_to_hertz_fine():
    # 24 elements per radius: the trend above (factor ≈ 5 per halving) gives ≈ 0.01 %
    assert _hertz_normal_error(24) < 0.002


def test_hertz_pressure_resultant_and_errors():
    grid = grid_for_ellipse(6e-3, 5e-3)
    p = hertz_pressure(grid, 6e-3, 5e-3, 52e3)
    assert p.sum() * grid.element_area == pytest.approx(52e3, rel=1e-12)
    with pytest.raises(ValueError, match="dx"):
        grid_for_ellipse(6e-3, 5e-3, dx=0.0)
    with pytest.raises(ValueError, match="mu"):
        solve_steady(grid, F3=1e3, a=6e-3, b=5e-3, xi1=1e-3, mu=-0.1, G=G, nu=0.3)
    with pytest.raises(ValueError, match="nu"):
        make_state(grid, G, 0.7)


def test_transcribed_table_matches_package_data():
    # Two independent transcriptions of Kalker's Table E.3 (this file, and the package data
    # of contact/creep_coefficients.py) must agree digit for digit.
    import csv
    from importlib import resources

    text = resources.files("railsqueal.data").joinpath("kalker_creep_coefficients.csv")
    rows = [r for r in csv.reader(text.read_text().splitlines()) if r and not r[0].startswith("#")]
    header = rows[0]
    data = {}
    for r in rows[1:]:
        d = dict(zip(header, r, strict=False))
        data[(float(d["a_over_b"]), float(d["nu"]))] = (float(d["C11"]), float(d["C22"]),
                                                        float(d["C23"]))
    for aob, by_nu in KALKER_TABLE.items():
        for nu, vals in by_nu.items():
            assert data[(aob, nu)] == vals


@pytest.mark.validate
def test_nonsteady_step_allocates_nothing_inside_numba():
    # numba's NRT allocation counter (needs NUMBA_NRT_STATS=1 at start-up, hence a
    # subprocess): 1 call and 50 calls of nonsteady_step inside one numba loop must cost the
    # same number of allocations (those are the boxing of the state's arrays on entry).
    import os
    import subprocess
    import sys

    code = """
import numba
from numba.core.runtime import rtsys
from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.kalker import make_state, nonsteady_step
st = make_state(grid_for_ellipse(3e-3, 3e-3, 0.25e-3, 0.5e-3, margin=1.1), 80e9, 0.28)
@numba.njit
def loop(st, n):
    for k in range(n):
        nonsteady_step(st, 1e4 * (1 + 0.01 * k), 3e-3, 3e-3, 1e-3, 0., 0., 0.3, 1e-4, 1e-6, 100)
loop(st, 1)
s0 = rtsys.get_allocation_stats(); loop(st, 1); s1 = rtsys.get_allocation_stats()
loop(st, 50); s2 = rtsys.get_allocation_stats()
print(s1.alloc - s0.alloc, s2.alloc - s1.alloc)
"""
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    assert int(out[0]) == int(out[1])
