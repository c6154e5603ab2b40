"""The active-set Newton–CG solver of the transient tangential step (contact/kalker_cg.py,
issue 15 item 2) against the reference Gauss–Seidel solver and the discrete equations.

Both solve the same discrete problem (the minimum of the strictly convex complementary energy
over the product of discs, docs/theory/contact_kalker.md "Newton–CG"), so at the tight
tolerance 1e-10 both are within ≈ 1e-9 μp_max of its unique solution and must agree to the
issue's 1e-6 μp_max; the Newton–CG's stopping test is the Gauss–Seidel solvers' (no element's
best response differs by more than the bound), so the same argument as in
tests/contact/test_kalker_fast.py applies. Independent references: Kalker's steady state of the
onset of rolling (steady solver), the discrete equations checked with scipy.fft products.
"""

import math

import numpy as np
import pytest

from railsqueal.contact import kalker as kk
from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.kalker import make_state, nonsteady_step, solve_steady
from railsqueal.contact.types import OUTSIDE, SLIP

from .test_kalker_fast import (
    NU,
    TIGHT,
    G,
    _assert_same,
    _check_equations,
    _run,
    _sequence,
    _spin_sequence,
)


def _run_cg(grid, steps, tol=TIGHT, mode=kk.CG_ALWAYS, newton=None):
    """:func:`_run` of test_kalker_fast.py with the Newton–CG iteration; returns the records
    and the state (its fallback count)."""
    st = make_state(grid, G, NU)
    st.cgpar[kk.CG_MODE] = mode
    if newton is not None:
        st.cgpar[kk.CG_NEWTON] = newton
    return _run(grid, steps, True, tol=tol, st=st), st


def _run_ref(grid, steps):
    return _run(grid, steps, fast=False)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5, 6])
def test_newton_cg_equals_reference_on_random_sequences(seed):
    # ellipse shape, μ, creepages, spin, shift, oscillating F3; odd seeds lose and regain contact
    grid, steps = _sequence(seed, 30)
    ref = _run_ref(grid, steps)
    new, st = _run_cg(grid, steps)
    _assert_same(ref, new)
    assert st.cgpar[kk.CG_FALLBACKS] == 0
    for n in new[::3]:
        _check_equations(grid, n)


@pytest.mark.parametrize("fac", [0.3, 3.0])
def test_partial_slip_with_spin_and_full_slip(fac):
    grid, steps, _ = _spin_sequence(fac)
    ref = _run_ref(grid, steps)
    new, st = _run_cg(grid, steps)
    _assert_same(ref, new)
    last = new[-1]
    inside = last["p"] > 0
    nslip = (last["status"][inside] == SLIP).mean()
    if fac > 1:
        assert nslip == 1.0
    else:
        assert 0.05 < nslip < 0.95
    for n in new[::4]:
        _check_equations(grid, n)


def test_loss_of_contact_and_recontact():
    grid, steps = _sequence(7, 16)  # F3 = 0 at steps 9 and 10
    new, _ = _run_cg(grid, steps)
    for k in (9, 10):
        assert np.all(new[k]["status"] == OUTSIDE)
        assert np.all(new[k]["F"] == 0.0)
    _assert_same(_run_ref(grid, steps), new)


def test_fallback_to_gauss_seidel_is_counted_and_exact():
    # one Newton iteration per step is not enough from an unloaded start: the step falls back
    # to the Gauss–Seidel sweeps from where Newton stopped, and still solves the problem
    grid, steps = _sequence(4, 12)
    new, st = _run_cg(grid, steps, newton=1)
    assert st.cgpar[kk.CG_FALLBACKS] >= 1
    _assert_same(_run_ref(grid, steps), new)


def test_onset_of_rolling_reaches_the_steady_solution():
    # Kalker's "from Cattaneo to Carter" (tests/contact/test_kalker.py): with the shift Δ = dx
    # the non-steady equations are the steady ones, so the Newton–CG transient must end at the
    # steady solver's solution (the independent reference: a different discrete problem
    # solver, steady_solve); measured 4e-4 after 3.75 contact lengths and 3e-10 in the traction
    # after 19 with the Gauss–Seidel step; tolerance 1e-5 after 8
    F3, mu, nu = 10e3, 0.3, NU
    a, b = 3e-3, 3e-3
    grid = grid_for_ellipse(a, b, a / 8, b / 8, margin=1.1)
    xi1 = 0.3 * 2 * mu * (3 * F3 / (2 * math.pi * a * b)) * (1 - nu) / G
    steady = solve_steady(grid, F3=F3, a=a, b=b, xi1=xi1, xi2=0.0, mu=mu, G=G, nu=nu,
                          tol=1e-9)
    n = int(round(8 * 2 * a / grid.dx))
    steps = [(F3, a, b, xi1, 0.0, 0.0, mu, grid.dx)] * n
    new, st = _run_cg(grid, steps, tol=1e-9)
    assert new[-1]["F"][0] == pytest.approx(steady.F1, rel=1e-5)
    assert np.abs(new[-1]["q1"] - steady.traction[0]).max() <= 1e-4 * mu * steady.pressure.max()


@pytest.mark.parametrize("f, margin, expected", [
    (1.0, 1.15, False),  # the paper grid: 304 elements, m²/FFT cost 1.6
    (0.7, 1.15, True),  # 642 elements, ratio 4.2 (Newton–CG faster in every regime measured)
    (0.7, 2.5, False),  # the same patch on a grid 2.2 × wider each way: FFT cost with the grid
    (0.25, 1.15, True),  # 4996 elements
])
def test_auto_rule_compares_a_dense_product_with_fft_products(f, margin, expected):
    # kalker._cg_wins: Newton–CG when m ≥ CG_MIN_ELEMENTS and m² > CG_PAIR_RATIO·(FFT cost in
    # pairs); the ratios quoted from docs/benchmarks.md's grid series
    a, b = 5.76e-3, 4.33e-3
    grid = grid_for_ellipse(a, b, 0.25e-3 * f, 1e-3 * f, margin=margin)
    st = make_state(grid, 82e9, 0.28)
    kk._set_pressure(st, 52e3, a, b, 0.4)
    assert kk._cg_wins(st, st.rows[0], st.rows[1]) == expected
    st.cgpar[kk.CG_MODE] = kk.CG_NEVER
    assert not kk._cg_wins(st, st.rows[0], st.rows[1])
    st.cgpar[kk.CG_MODE] = kk.CG_ALWAYS
    assert kk._cg_wins(st, st.rows[0], st.rows[1])
    # and the step reports which ran: influence products of Newton–CG, none for the sweeps
    st.cgpar[kk.CG_MODE] = kk.CG_AUTO
    nonsteady_step(st, 52e3, a, b, 1e-3, 1e-3, 0.0, 0.4, 0.111e-3, 1e-5, 5000)
    assert (st.cgpar[kk.CG_LAST_PRODUCTS] > 0) == expected


def _stick_cg_iterations(f, fft_pre):
    """PCG iterations of the Newton system with every element in stick (H = A on the
    contact, random right-hand side) to CG_RTOL on the paper's inner patch, grid × f."""
    from railsqueal.contact import kalker_cg as kc

    a, b = 5.76e-3, 4.33e-3
    grid = grid_for_ellipse(a, b, 0.25e-3 * f, 1e-3 * f, margin=1.15)
    st = make_state(grid, 82e9, 0.28)
    kk._set_pressure(st, 52e3, a, b, 0.4)
    ilo, ihi = int(st.rows[0]), int(st.rows[1])
    inside = st.p > 0
    cw = st.cgw
    cw[kc._TYP] = np.where(inside, kc._STICK, kc._OUT)
    rng = np.random.default_rng(3)
    cw[kc._R1] = rng.standard_normal(inside.shape) * inside
    cw[kc._R2] = rng.standard_normal(inside.shape) * inside
    rmax = max(np.abs(cw[kc._R1]).max(), np.abs(cw[kc._R2]).max())
    n1, n2 = grid.n1, grid.n2
    a11, a22 = st.K0[0, n1 - 1, n2 - 1], st.K0[2, n1 - 1, n2 - 1]
    its = kc._pcg(st.Kf0, st.Kinv, fft_pre, a11, a22, ilo, ihi, st.jlo, st.jhi, st.fw, st.ff1,
                  st.ff2, cw, rmax, 0.0, 1000)
    return its, int(inside.sum())


def test_fft_preconditioner_makes_cg_iterations_grid_independent():
    # the condition number of A on the contact grows like the elements per semi-axis n, so
    # diagonally preconditioned CG needs ∝ √n iterations (measured 18, 27, 35 to CG_RTOL = 1e-3
    # on 304, 1256, 4996 elements); with the inverse of the kernel's circulant the count stays
    # flat (measured 7, 6, 6): bounded by 10 on every grid and growing by at most 2
    fft = [_stick_cg_iterations(f, True) for f in (1.0, 0.5, 0.25)]
    diag = [_stick_cg_iterations(f, False) for f in (1.0, 0.5, 0.25)]
    assert [m for _, m in fft] == [m for _, m in diag]
    assert max(i for i, _ in fft) <= 10
    assert fft[-1][0] - fft[0][0] <= 2
    assert diag[-1][0] >= 1.5 * diag[0][0]
    assert all(i_f < i_d for (i_f, _), (i_d, _) in zip(fft, diag, strict=True))
