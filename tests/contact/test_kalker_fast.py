"""The fast non-steady step (contact/kalker.py ``nonsteady_step``) against the reference
Gauss–Seidel solver (``nonsteady_step_reference``) and against the discrete equations.

Both solve the same discrete problem (Kalker 1990 §5.2, docs/theory/contact_kalker.md): per
element S = Δ·w + A q − K_Δ q', |q| ≤ g, S = 0 in adhesion, q = −g S/|S| in slip. At a tight
solver tolerance (1e-10: no traction changes by more than 1e-10·max|q| in the last sweep) both
are within ≈ 1e-9 μp_max of the exact discrete solution, so they must agree to the issue's
1e-6·μ·p_max at every step of a sequence. At the default tolerance 1e-5 each may be off the
exact solution by a few tol·max|q| (the remaining error of a Gauss–Seidel stopped on its last
change, tol·ρ/(1 − ρ) with ρ ≈ 0.5–0.8 measured), and the fast path's partial sweeps and
higher-order warm start put it at a different point within that band: checked against
2e-4·μp_max (measured below 4e-5 on the paper-grid squeal sequence).

The residual checks recompute h = K_Δ q' with scipy.fft (``kalker_fft.fft_matvec``, not used by
the solvers) from independently built kernels.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from railsqueal.contact.grid import ContactGrid, grid_for_ellipse
from railsqueal.contact.influence import tangential_kernel
from railsqueal.contact.kalker import (
    KalkerState,
    make_state,
    nonsteady_step,
    nonsteady_step_reference,
)
from railsqueal.contact.kalker_fft import fft_matvec, kernel_fft
from railsqueal.contact.types import ADHESION, OUTSIDE, SLIP

G, NU = 80e9, 0.28
TIGHT = 1e-10
#: relative creepage oscillation of the dead-band test
EPS = 1e-6


def _copy(st: KalkerState) -> KalkerState:
    return type(st)(*[x.copy() for x in st])


def _sequence(seed: int, n: int):
    """Randomised non-steady sequence: ellipse shape, μ, creepages, spin, shift, oscillating
    F3 (a, b ∝ F3^(1/3)), for some seeds a loss of contact (F3 = 0) and re-contact."""
    rng = np.random.default_rng(seed)
    a0 = rng.uniform(2.5e-3, 5e-3)
    b0 = a0 * rng.uniform(0.5, 2.0)
    F0 = rng.uniform(5e3, 50e3)
    mu = rng.uniform(0.2, 0.5)
    p0 = 3 * F0 / (2 * math.pi * a0 * b0)
    xs = 2 * mu * p0 * (1 - NU) / G  # Carter's saturation creepage
    k = rng.uniform(0.05, 1.5)
    ang = rng.uniform(0, 2 * math.pi)
    xi1, xi2 = k * xs * math.cos(ang), k * xs * math.sin(ang)
    phi = rng.uniform(-0.5, 0.5) * xs / a0
    amp_f, w_f = rng.uniform(0.0, 0.2), rng.uniform(0.1, 0.6)
    amp_x, w_x = rng.uniform(0.0, 0.2), rng.uniform(0.1, 0.9)
    grid = grid_for_ellipse(a0 * 1.08, b0 * 1.08, a0 / 6, b0 / 5, margin=1.1)
    dist = rng.uniform(0.2, 1.0) * grid.dx
    lost = set(range(9, 11)) if seed % 2 else set()
    steps = []
    for kk in range(n):
        f = 0.0 if kk in lost else F0 * (1 + amp_f * math.sin(w_f * kk))
        s = (f / F0) ** (1 / 3)
        c = 1 + amp_x * math.sin(w_x * kk)
        steps.append((f, a0 * s, b0 * s, xi1 * c, xi2 * c, phi * c, mu, dist))
    return grid, steps


def _run(grid, steps, fast, tol=TIGHT, maxit=200000, st=None):
    """Records of the steps on ``st`` (a fresh state of the grid if None)."""
    st = make_state(grid, G, NU) if st is None else st
    out = []
    for args in steps:
        prev = (st.q1.copy(), st.q2.copy())
        fn = nonsteady_step if fast else nonsteady_step_reference
        code = fn(st, *args, tol, maxit)
        assert code >= 0, code
        out.append(dict(q1=st.q1.copy(), q2=st.q2.copy(), s1=st.s1.copy(), s2=st.s2.copy(),
                        status=st.status.copy(), p=st.p.copy(), F=st.out[:3].copy(),
                        prev=prev, args=args))
    return out


def _check_equations(grid, rec, G=G, nu=NU):
    """Complementarity and friction bound at every element, from the discrete equations."""
    f, a, b, xi1, xi2, phi, mu, dist = rec["args"]
    q1, q2, p, status = rec["q1"], rec["q2"], rec["p"], rec["status"]
    g = mu * p
    inside = p > 0
    assert np.all(status[~inside] == OUTSIDE)
    assert np.all(q1[~inside] == 0) and np.all(q2[~inside] == 0)
    if not inside.any():
        return
    K0 = tangential_kernel(grid.n1, grid.n2, grid.dx, grid.dy, G, nu)
    Ks = tangential_kernel(grid.n1, grid.n2, grid.dx, grid.dy, G, nu, shift=dist)
    u1, u2 = fft_matvec(kernel_fft(K0), q1, q2)
    h1, h2 = fft_matvec(kernel_fft(Ks), *rec["prev"])
    x1, x2 = np.meshgrid(grid.x1, grid.x2, indexing="ij")
    S1 = dist * (xi1 - phi * x2) + u1 - h1
    S2 = dist * (xi2 + phi * x1) + u2 - h2
    gmax = g.max()
    a11 = K0[0, grid.n1 - 1, grid.n2 - 1]
    eps_s = 1e-6 * a11 * gmax  # slip-distance scale of a 1e-6 traction error
    tn = np.hypot(q1, q2)
    Sn = np.hypot(S1, S2)
    assert np.all(tn[inside] <= g[inside] * (1 + 1e-12))  # friction bound
    st_ = inside & (status == ADHESION)
    sl = inside & (status == SLIP)
    assert np.all(st_ | sl | ~inside)
    assert np.all(Sn[st_] <= eps_s)  # no slip in adhesion
    np.testing.assert_allclose(tn[sl], g[sl], rtol=1e-9)  # slip: on the bound
    # slip: traction opposite to the slip, q|S| + g S = 0
    r = np.hypot(q1 * Sn + g * S1, q2 * Sn + g * S2)
    assert np.all(r[sl] <= 2 * eps_s * g[sl])
    assert np.all((q1 * S1 + q2 * S2)[sl] <= 0)  # dissipation


def _assert_same(ref, new, tol=1e-6):
    """Tractions and forces within tol·μ p_max / tol·μ F3 at every step, the same stick/slip
    partition except at elements within tol of the bound."""
    for r, n in zip(ref, new, strict=True):
        scale = r["args"][6] * max(r["p"].max(), 1.0)
        assert np.abs(n["q1"] - r["q1"]).max() <= tol * scale
        assert np.abs(n["q2"] - r["q2"]).max() <= tol * scale
        fs = r["args"][6] * max(r["args"][0], 1.0)
        assert np.abs(n["F"] - r["F"])[:2].max() <= tol * fs
        g = r["args"][6] * r["p"]
        margin = np.abs(np.hypot(r["q1"], r["q2"]) - g) > tol * scale
        assert np.all((n["status"] == r["status"])[margin])


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5, 6])
def test_fast_equals_reference_on_random_sequences(seed):
    # 1e-6·μ·p_max at every step and element (measured ≤ 2e-9 at tol 1e-10)
    grid, steps = _sequence(seed, 30)
    ref = _run(grid, steps, fast=False)
    new = _run(grid, steps, fast=True)
    _assert_same(ref, new)
    for n in new[::3]:
        _check_equations(grid, n)


def _spin_sequence(fac):
    """Creepages × fac of Carter's saturation with spin, F3 ± 5 %: (grid, steps, μ)."""
    a, b, F, mu = 4e-3, 3e-3, 20e3, 0.35
    grid = grid_for_ellipse(a, b, a / 8, b / 6, margin=1.15)
    xs = 2 * mu * 3 * F / (2 * math.pi * a * b) * (1 - NU) / G
    steps = [(F * (1 + 0.05 * math.sin(0.4 * k)), a, b, fac * 0.6 * xs, fac * 0.8 * xs,
              fac * 0.3 * xs / a, mu, 0.4 * grid.dx) for k in range(25)]
    return grid, steps, mu


@pytest.mark.parametrize("fac", [0.3, 3.0])
def test_partial_slip_with_spin_and_full_slip(fac):
    # creepages × fac of Carter's saturation, with spin: partial slip (0.3) and full slip (3)
    grid, steps, mu = _spin_sequence(fac)
    ref = _run(grid, steps, fast=False)
    new = _run(grid, steps, fast=True)
    for r, n in zip(ref, new, strict=True):
        scale = mu * r["p"].max()
        assert max(np.abs(n["q1"] - r["q1"]).max(), np.abs(n["q2"] - r["q2"]).max()) \
            <= 1e-6 * scale
    last = new[-1]
    inside = last["p"] > 0
    nslip = (last["status"][inside] == SLIP).mean()
    if fac > 1:
        assert nslip == 1.0
        # |F| ≤ μF3, a little below it because spin turns the slip directions (measured 0.995)
        assert 0.98 * mu * steps[-1][0] < math.hypot(*last["F"][:2]) <= mu * steps[-1][0]
    else:
        assert 0.05 < nslip < 0.95
    for n in new[::4]:
        _check_equations(grid, n)


def test_loss_of_contact_and_recontact():
    grid, steps = _sequence(7, 16)  # odd seed: F3 = 0 at steps 9 and 10
    new = _run(grid, steps, fast=True)
    ref = _run(grid, steps, fast=False)
    for k in (9, 10):
        assert np.all(new[k]["status"] == OUTSIDE)
        assert np.all(new[k]["F"] == 0.0)
    for r, n in zip(ref, new, strict=True):
        scale = r["args"][6] * max(r["p"].max(), 1.0)
        assert np.abs(n["q1"] - r["q1"]).max() <= 1e-6 * scale
    # re-contact is an unloaded start: small force
    assert 0 < abs(new[11]["F"][0]) + abs(new[11]["F"][1]) < 0.5 * steps[11][6] * steps[11][0]


def test_grid_too_small_code_and_state_consistency_with_reference():
    grid = grid_for_ellipse(3e-3, 3e-3, 0.25e-3, 0.5e-3, margin=1.1)
    st = make_state(grid, G, NU)
    assert nonsteady_step(st, 1e4, 4e-3, 3e-3, 1e-3, 0, 0, 0.3, 1e-4, 1e-6, 500) == -2
    # mixing the two paths on one state: the fast path leaves u = A q etc. as the reference
    st1 = make_state(grid, G, NU)
    st2 = make_state(grid, G, NU)
    for k in range(12):
        args = (1e4 * (1 + 0.1 * math.sin(k)), 2.5e-3, 2.5e-3, 1e-3, 2e-4, 0.2, 0.3, 1e-4)
        f = nonsteady_step if k % 2 else nonsteady_step_reference
        assert f(st1, *args, TIGHT, 100000) >= 0
        assert nonsteady_step_reference(st2, *args, TIGHT, 100000) >= 0
        assert np.abs(st1.q1 - st2.q1).max() <= 1e-6 * 0.3 * st2.p.max()
    np.testing.assert_allclose(st1.u1, st2.u1, rtol=0, atol=1e-9 * np.abs(st2.u1).max())


def test_deterministic_and_restartable():
    # same inputs -> bit-identical outputs; a copy of the state taken mid-run continues
    # bit-identically (checkpoint/restart of a time loop)
    grid, steps = _sequence(3, 24)
    st1 = make_state(grid, G, NU)
    st2 = make_state(grid, G, NU)
    ck = None
    for k, args in enumerate(steps):
        nonsteady_step(st1, *args, 1e-5, 5000)
        nonsteady_step(st2, *args, 1e-5, 5000)
        if k == 11:
            ck = _copy(st1)
    for x, y in zip(st1, st2, strict=True):
        assert np.array_equal(x, y, equal_nan=True)
    for args in steps[12:]:
        nonsteady_step(ck, *args, 1e-5, 5000)
    for x, y in zip(st1, ck, strict=True):
        assert np.array_equal(x, y, equal_nan=True)


def _paper_sequence(n):
    # Simulation I inner patch, squeal regime: F3 ± 5 % at 1.6 kHz, creepages ± 5 % at 4.8 kHz
    a, b, F, dt = 5.76e-3, 4.33e-3, 52e3, 5e-6
    rows = []
    for k in range(n):
        f = F * (1 + 0.05 * math.sin(2 * math.pi * 1600 * k * dt))
        s = (f / F) ** (1 / 3)
        c = 0.3 * (1 + 0.05 * math.sin(2 * math.pi * 4800 * k * dt))
        rows.append((f, a * s, b * s, 0.0037 * c, 0.0046 * c, 0.021 * c, 0.4, 22.18 * dt))
    grid = grid_for_ellipse(a, b, 0.25e-3, 1e-3, margin=1.15)
    return grid, np.array(rows)


def test_paper_grid_squeal_regime_default_tol():
    # default tol 1e-5 of NonSteadyKalker, partial slip, 150 steps from an unloaded start:
    # forces within 2e-4 μF3 and tractions within 2e-4 μp_max of the reference at every step
    # (different points inside the tolerance band, see the module docstring)
    grid, steps = _paper_sequence(150)
    st_r = make_state(grid, 82e9, 0.28)
    st_f = make_state(grid, 82e9, 0.28)
    for row in steps:
        assert nonsteady_step_reference(st_r, *row, 1e-5, 5000) >= 0
        assert nonsteady_step(st_f, *row, 1e-5, 5000) >= 0
        assert np.abs(st_f.out[:2] - st_r.out[:2]).max() <= 2e-4 * 0.4 * 52e3
        scale = 0.4 * st_r.p.max()
        assert max(np.abs(st_f.q1 - st_r.q1).max(), np.abs(st_f.q2 - st_r.q2).max()) \
            <= 2e-4 * scale


def test_tiny_patches():
    # patches of a single lateral column (b = 0.6 mm on 1 mm columns centred on the patch): two
    # elements and twelve (the element centres (k + 1/2)·dx inside |x| < a: 2·ceil(a/dx − 1/2))
    dx = 0.25e-3
    for a, b in ((0.2e-3, 0.6e-3), (1.5e-3, 0.6e-3)):
        grid = ContactGrid(16, 5, dx, 1e-3)
        steps = [(5e3 * (1 + 0.1 * k), a, b, 1e-3, 5e-4, 0.1, 0.3, 1e-4) for k in range(5)]
        ref, new = _run(grid, steps, False), _run(grid, steps, True)
        loaded = np.argwhere(ref[-1]["p"] > 0)
        assert len(loaded) == 2 * math.ceil(a / dx - 0.5)
        assert np.unique(loaded[:, 1]).size == 1
        for r, n in zip(ref, new, strict=True):
            assert np.abs(n["q1"] - r["q1"]).max() <= 1e-6 * 0.3 * r["p"].max()
            assert np.abs(n["q2"] - r["q2"]).max() <= 1e-6 * 0.3 * r["p"].max()


@pytest.mark.validate
@pytest.mark.parametrize("setup", [
    "",  # the default: the paper-size patch takes the sweeps and the FFT rule
    "st.fftpar[kk.FFT_MODE] = kk.FFT_ALWAYS",  # every full product by FFT
    "st.cgpar[kk.CG_MODE] = kk.CG_ALWAYS",  # Newton–CG on FFT products
])
def test_fast_step_allocates_nothing_inside_numba(setup):
    # numba's NRT allocation counter (NUMBA_NRT_STATS=1 at start-up, hence a subprocess):
    # 1 and 50 oscillating steps of the fast path cost the same number of allocations
    code = """
import railsqueal
import numba
from numba.core.runtime import rtsys
from railsqueal.contact import kalker as kk
from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.kalker import make_state, nonsteady_step
st = make_state(grid_for_ellipse(3e-3, 3e-3, 0.25e-3, 0.5e-3, margin=1.2), 80e9, 0.28)
SETUP
@numba.njit
def loop(st, n):
    for k in range(n):
        f = 1e4 * (1 + 0.05 * (k % 7))
        nonsteady_step(st, f, 3e-3 * (f / 1e4) ** (1 / 3), 2.8e-3, 1e-3 * (1 + 0.01 * k), 2e-4,
                       0.3, 0.3, 1e-4, 1e-5, 1000)
loop(st, 1)
s0 = rtsys.get_allocation_stats(); loop(st, 1); s1 = rtsys.get_allocation_stats()
loop(st, 50); s2 = rtsys.get_allocation_stats()
print(s1.alloc - s0.alloc, s2.alloc - s1.alloc)
""".replace("SETUP", setup)
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    assert int(out[0]) == int(out[1])


def _small_oscillation(step, tol, eps, fastpar=None):
    """Amplitude (complex, N) of F2 at 1 kHz when ξ2 oscillates by ±eps·ξ2 about partial slip
    on the paper's Simulation I inner patch (0.5 × 1 mm grid), after 500 steps of spin-up."""
    a, b, F, mu, dt, f0 = 5.76e-3, 4.33e-3, 52e3, 0.4, 5e-6, 1000.0
    grid = grid_for_ellipse(a, b, 0.5e-3, 1e-3, margin=1.15)
    st = make_state(grid, 82e9, 0.28)
    if fastpar is not None:
        st.fastpar[:] = fastpar
    n0, n = 500, 1400
    f2 = np.zeros(n)
    for k in range(n):
        s = math.sin(2 * math.pi * f0 * k * dt) if k >= n0 else 0.0
        code = step(st, F, a, b, 0.3 * 0.0037, 0.3 * 0.0046 * (1 + eps * s), 0.3 * 0.021, mu,
                    22.18 * dt, tol, 100000)
        assert code >= 0, code
        f2[k] = st.out[1]
    t = np.arange(n) * dt
    m = t >= (n - 600) * dt  # the last three periods
    M = np.c_[np.sin(2 * math.pi * f0 * t[m]), np.cos(2 * math.pi * f0 * t[m]), np.ones(m.sum())]
    c = np.linalg.lstsq(M, f2[m], rcond=None)[0]
    return complex(c[0], c[1])


def test_small_oscillation_is_resolved_at_the_default_tolerance():
    # The stop is relative to the step's traction increment (FAST_TOL_INC = 1e-2), so an
    # oscillation of the creepage by ±1e-6 of itself, whose traction increments per step lie
    # three orders below tol·max|q| = 1e-5·μp_max, is resolved at the default tolerance 1e-5:
    # its F2 amplitude and phase equal the reference solver's at 1e-10 within 1e-2 (the bound
    # FAST_TOL_INC·ρ/(1 − ρ) with the measured contraction ρ ≲ 0.5 of the sweeps; measured
    # 6.4e-4). With the stop absolute in max|q| only (FAST_TOL_INC = ∞, the reference's test),
    # the same oscillation falls into the solver's dead band: measured 39 % off (the reference
    # solver at 1e-5: 10 %; on the 0.25 mm paper grid the whole response is lost).
    from railsqueal.contact import kalker

    ref = _small_oscillation(nonsteady_step_reference, TIGHT, EPS)
    assert abs(ref) > 1e-3  # N: about 4 mN on 7 kN
    fast = _small_oscillation(nonsteady_step, 1e-5, EPS)
    assert abs(fast - ref) <= 1e-2 * abs(ref)
    absolute = _make_fastpar(kalker, tol_inc=np.inf)
    lost = _small_oscillation(nonsteady_step, 1e-5, EPS, fastpar=absolute)
    assert abs(lost - ref) > 0.1 * abs(ref)


def _make_fastpar(kalker, tol_inc):
    fp = np.array([kalker.FAST_SKIP, kalker.FAST_ACT, kalker.FAST_PART_TOL, kalker.FAST_NPART,
                   kalker.FAST_EXTRAP, kalker.FAST_OMEGA, kalker.FAST_ADAPT, kalker.FAST_TOL_INC,
                   kalker.FAST_TOL_FLOOR])
    fp[kalker.FP_TOL_INC] = tol_inc
    return fp


def test_constant_inputs_settle_to_the_stationary_state_at_one_sweep():
    # Constant inputs: the stationary tractions are a fixed point of the step, so the stopped
    # iteration must reach them and then cost one sweep (nothing left to change). The paper's
    # Simulation I inner patch in partial slip (creepages × 0.3, docs/benchmarks.md, regime
    # "partial"; 0.25 × 1 mm grid): one sweep per step from step 1151 on, where a stopping
    # floor equal to the warm start's extrapolation threshold (both 1e-3·tol) left a limit
    # cycle of the stopped iteration at 2.6 sweeps per step for ever (docs/theory/
    # contact_kalker.md, "Fast non-steady step", items 5-6). The settled
    # forces equal the reference solver's stationary forces at tolerance 1e-9 within 1e-5,
    # the solver tolerance (the fast step stops a few tol·max|q| off the discrete solution,
    # at most about tol of the force; measured 1.6e-10, and the reference from a cold start
    # agrees with the one from the settled state to 7e-12).
    from railsqueal.contact.kalker import OUT_F1, OUT_F2, OUT_ITER

    a, b, F3, mu, dt = 5.76e-3, 4.33e-3, 52e3, 0.4, 5e-6
    xi = (0.3 * 0.0037, 0.3 * 0.0046, 0.3 * 0.021)
    gr = grid_for_ellipse(a, b, 0.25e-3, 1e-3, margin=1.15)

    def run(st, step, tol, n):
        sweeps = np.zeros(n)
        for k in range(n):
            assert step(st, F3, a, b, *xi, mu, 22.18 * dt, tol, 100000) >= 0
            sweeps[k] = st.out[OUT_ITER]
        return sweeps, np.array([st.out[OUT_F1], st.out[OUT_F2]])

    st = make_state(gr, G, NU)
    sweeps, F_fast = run(st, nonsteady_step, 1e-5, 2000)
    assert np.all(sweeps[-500:] == 1.0), np.unique(sweeps[-500:], return_counts=True)
    # the reference from the settled state (the fixed point does not depend on the start)
    _, F_ref = run(_copy(st), nonsteady_step_reference, 1e-9, 300)
    assert np.all(np.abs(F_fast - F_ref) <= 1e-5 * np.abs(F_ref).max()), (F_fast, F_ref)
