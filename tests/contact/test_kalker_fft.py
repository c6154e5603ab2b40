"""FFT influence products of the fast non-steady path (issue 15, item 1).

Second method: the dense restricted products of contact/kalker.py (``_matvec`` row layout,
``_tproduct`` transposed), which sum the same Toeplitz kernel element by element, and
scipy.fft on the (2n1, 2n2) padding (``kalker_fft.fft_matvec``). The circular convolution on
L ≥ 2n − 1 points has no wrap-around (kalker_fft module docstring), so the products agree to
rounding: the sums have ≈ N terms of both signs, relative rounding ≈ 1e-16·√N·(Σ|K q|/|K q|);
1e-12 of max|u| covers it (measured 2e-16 … 3e-14 up to 20 000 elements,
benchmarks/bench_nonsteady.py --products).
"""

import math

import numpy as np
import pytest

from railsqueal.contact import kalker as kk
from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.kalker import make_state, nonsteady_step
from railsqueal.contact.kalker_fft import (
    fft_matvec,
    fft_product,
    fft_shape,
    fft_tproduct,
    kernel_fft,
)

from .test_kalker_fast import NU, TIGHT, G, _check_equations, _run, _sequence


def _smooth(n):
    while n % 2 == 0:
        n //= 2
    for p in (3, 5):
        while n % p == 0:
            n //= p
    return n == 1


@pytest.mark.parametrize("n1, n2", [(1, 1), (2, 3), (10, 53), (53, 10), (106, 20), (97, 13)])
def test_fft_shape_is_long_enough_and_fast(n1, n2):
    L1, L2 = fft_shape(n1, n2)
    assert L1 >= 2 * n1 - 1 and L2 >= 2 * n2 - 1
    assert _smooth(L1) and _smooth(L2)
    assert L1 < 2 * (2 * n1 - 1) + 2 and L2 < 2 * (2 * n2 - 1) + 2


@pytest.mark.parametrize("shift", [0.0, 0.37])
@pytest.mark.parametrize("a, b, dx, dy", [(4e-3, 3e-3, 0.25e-3, 1e-3),
                                          (2e-3, 6e-3, 0.3e-3, 0.4e-3),
                                          (1.5e-3, 1.2e-3, 0.5e-3, 0.5e-3)])
def test_fft_products_equal_the_dense_products(a, b, dx, dy, shift):
    grid = grid_for_ellipse(a, b, dx, dy, margin=1.15)
    st = make_state(grid, G, NU)
    kk._set_pressure(st, 2e4, a, b, 0.3)
    K = st.K0
    Kf = st.Kf0
    KT = st.KT0
    if shift:
        kk._shifted_kernel(st, grid.n1, grid.n2, shift * dx)
        kk._shifted_kernel_fft(st)
        K, Kf, KT = st.Ks, st.Kfs, st.KTs
    r = st.rows
    jmin, jmax = kk._col_ranges(r[0], r[1], st.jlo, st.jhi, st.cilo, st.cihi)
    rng = np.random.default_rng(7)
    inside = st.p > 0
    q1 = rng.standard_normal(inside.shape) * inside
    q2 = rng.standard_normal(inside.shape) * inside
    d1, d2 = np.zeros_like(q1), np.zeros_like(q1)
    kk._matvec(K, q1, q2, r[0], r[1], st.jlo, st.jhi, r[0], r[1], st.jlo, st.jhi, d1, d2)
    f1, f2 = np.zeros_like(q1), np.zeros_like(q1)
    fft_product(Kf, q1, q2, r[0], r[1], st.jlo, st.jhi, r[0], r[1], st.jlo, st.jhi, st.fw,
                st.ff1, st.ff2, f1, f2)
    scale = max(np.abs(d1).max(), np.abs(d2).max())
    assert np.abs(f1 - d1)[inside].max() <= 1e-12 * scale
    assert np.abs(f2 - d2)[inside].max() <= 1e-12 * scale
    t1, t2 = np.zeros_like(st.tu1), np.zeros_like(st.tu1)
    o1, o2 = np.zeros_like(st.tu1), np.zeros_like(st.tu1)
    kk._tproduct(KT, q1, q2, r[0], r[1], st.jlo, st.jhi, jmin, jmax, st.cilo, st.cihi, t1, t2)
    fft_tproduct(Kf, q1, q2, r[0], r[1], st.jlo, st.jhi, jmin, jmax, st.cilo, st.cihi, st.fw,
                 st.ff1, st.ff2, o1, o2)
    assert np.abs(o1 - t1).max() <= 1e-12 * scale
    assert np.abs(o2 - t2).max() <= 1e-12 * scale
    # and scipy.fft on the (2n1, 2n2) padding, on the whole grid
    s1, s2 = fft_matvec(kernel_fft(K), q1, q2)
    assert np.abs(s1 - d1)[inside].max() <= 1e-12 * scale


def test_size_rule():
    # the rule of kalker._fft_wins: dense below FFT_PAIRS_OFFSET + FFT_PAIRS_PER_POINT·L1·L2
    # element pairs, FFT above; the modes override it
    grid = grid_for_ellipse(5.76e-3, 4.33e-3, 0.25e-3, 1e-3, margin=1.15)
    st = make_state(grid, G, NU)
    L = st.fw.shape[0] * st.fw.shape[1]
    limit = kk.FFT_PAIRS_OFFSET + kk.FFT_PAIRS_PER_POINT * L
    assert not kk._fft_wins(st, math.floor(limit))
    assert kk._fft_wins(st, math.floor(limit) + 1)
    st.fftpar[kk.FFT_MODE] = kk.FFT_NEVER
    assert not kk._fft_wins(st, 10 * limit)
    st.fftpar[kk.FFT_MODE] = kk.FFT_ALWAYS
    assert kk._fft_wins(st, 1)


@pytest.mark.parametrize("seed", [2, 5])
def test_step_with_fft_products_equals_the_dense_step(seed):
    # the fast step with every full product by FFT against the same step with dense products
    # only: the same iteration, products equal to rounding, so at tol 1e-10 the tractions agree
    # to the 1e-6 μ p_max at every step (seed 5: with loss of contact)
    grid, steps = _sequence(seed, 24)
    modes = {}
    for mode in (kk.FFT_NEVER, kk.FFT_ALWAYS):
        st = make_state(grid, G, NU)
        st.fftpar[kk.FFT_MODE] = mode
        rec = []
        for args in steps:
            assert nonsteady_step(st, *args, TIGHT, 200000) >= 0
            rec.append((st.q1.copy(), st.q2.copy(), st.p.max(), args[6]))
        modes[mode] = (rec, st.fftpar[kk.FFT_COUNT])
    assert modes[kk.FFT_NEVER][1] == 0 and modes[kk.FFT_ALWAYS][1] >= len(steps)
    for (a1, a2, pmax, mu), (b1, b2, _, _) in zip(modes[kk.FFT_NEVER][0],
                                                  modes[kk.FFT_ALWAYS][0], strict=True):
        scale = mu * max(pmax, 1.0)
        assert max(np.abs(a1 - b1).max(), np.abs(a2 - b2).max()) <= 1e-6 * scale


def test_default_rule_takes_fft_on_a_fine_grid_and_matches_the_reference():
    # 0.125 mm × 0.5 mm on the paper's inner patch (≈ 1250 elements): the size rule takes FFT
    # products; the step still equals the reference Gauss–Seidel solver to 1e-6 μ p_max
    a, b, F, mu = 5.76e-3, 4.33e-3, 52e3, 0.4
    grid = grid_for_ellipse(a, b, 0.125e-3, 0.5e-3, margin=1.15)
    steps = [(F * (1 + 0.05 * math.sin(0.3 * k)), a, b, 0.3 * 0.0037, 0.3 * 0.0046,
              0.3 * 0.021, mu, 0.111e-3) for k in range(6)]
    st = make_state(grid, 82e9, 0.28)
    st.cgpar[kk.CG_MODE] = kk.CG_NEVER
    st_r = make_state(grid, 82e9, 0.28)
    for args in steps:
        assert nonsteady_step(st, *args, TIGHT, 200000) >= 0
        assert kk.nonsteady_step_reference(st_r, *args, TIGHT, 200000) >= 0
        assert np.abs(st.q1 - st_r.q1).max() <= 1e-6 * mu * st_r.p.max()
        assert np.abs(st.q2 - st_r.q2).max() <= 1e-6 * mu * st_r.p.max()
    assert st.fftpar[kk.FFT_COUNT] >= len(steps)


def test_fft_step_satisfies_the_discrete_equations():
    grid, steps = _sequence(3, 12)
    st_steps = _run(grid, steps, fast=True)
    for rec in st_steps[::4]:
        _check_equations(grid, rec)
