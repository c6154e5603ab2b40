"""The FFT conjugate-gradient normal solver (contact/normal_cg.py) against the dense active set
(contact/kalker_normal.py, the same discrete problem), the discrete complementarity conditions
and Hertz's closed form."""

import math

import numpy as np
import pytest

from railsqueal.contact.grid import ContactGrid
from railsqueal.contact.influence import normal_kernel
from railsqueal.contact.kalker_normal import solve_normal
from railsqueal.contact.normal_cg import normal_operator, solve_normal_cg, solve_normal_cg_load

G, NU, R, A = 80e9, 0.28, 0.3, 4e-3


def _sphere(n):
    m = int(n * 1.3) * 2
    grid = ContactGrid(m, m, A / n, A / n)
    x1, x2 = np.meshgrid(grid.x1, grid.x2, indexing="ij")
    return grid, (x1**2 + x2**2) / (2 * R)


def _bumps():
    """A non-Hertzian gap: two ellipsoidal bumps of different curvature and a waviness."""
    grid = ContactGrid(30, 24, 0.4e-3, 0.5e-3)
    x1, x2 = np.meshgrid(grid.x1, grid.x2, indexing="ij")
    h = np.minimum((x1 - 2e-3) ** 2 / 0.6 + x2**2 / 0.4,
                   (x1 + 2.5e-3) ** 2 / 0.5 + (x2 - 1e-3) ** 2 / 0.3) + 2e-6 * np.sin(x1 / 7e-4)
    return grid, h


def test_fft_operator_equals_the_dense_product():
    grid, _ = _bumps()
    rng = np.random.default_rng(3)
    p = rng.uniform(0, 1e9, grid.shape)
    K = normal_kernel(grid.n1, grid.n2, grid.dx, grid.dy, G, NU)
    i, j = np.meshgrid(np.arange(grid.n1), np.arange(grid.n2), indexing="ij")
    u_ref = np.zeros(grid.shape)
    for a in range(grid.n1):
        for b in range(grid.n2):
            u_ref[a, b] = np.sum(K[a - i + grid.n1 - 1, b - j + grid.n2 - 1] * p)
    np.testing.assert_allclose(normal_operator(grid, G, NU)(p), u_ref, rtol=1e-12,
                               atol=1e-13 * np.abs(u_ref).max())


@pytest.mark.parametrize("case", ["sphere", "bumps"])
def test_cg_equals_the_dense_active_set(case):
    """Both solve the same discrete problem: pressures within 1e-8 of p_max (measured 6e-12),
    and the load form with the dense solution's force returns its pressure and approach."""
    grid, h = _sphere(12) if case == "sphere" else _bumps()
    delta = A * A / R if case == "sphere" else 3e-5
    pd = solve_normal(grid, h, delta, G, NU)
    pc, _ = solve_normal_cg(grid, h, delta, G, NU)
    np.testing.assert_allclose(pc, pd, rtol=0, atol=1e-8 * pd.max())
    F = pd.sum() * grid.element_area
    pl, d, _ = solve_normal_cg_load(grid, h, F, G, NU)
    np.testing.assert_allclose(pl, pd, rtol=0, atol=1e-8 * pd.max())
    assert abs(d / delta - 1) < 1e-8


def test_complementarity_at_every_element():
    grid, h = _bumps()
    delta = 3e-5
    p, _ = solve_normal_cg(grid, h, delta, G, NU)
    e = h - delta + normal_operator(grid, G, NU)(p)
    assert np.all(p >= 0.0)
    assert np.all(e >= -1e-11 * delta)  # no interpenetration
    assert np.all(np.abs(e[p > 0]) <= 1e-11 * delta)  # closed where pressed
    mask = np.ones(grid.shape, bool)
    mask[:, :4] = False  # a candidate region: no pressure outside it
    pm, _ = solve_normal_cg(grid, h, delta, G, NU, mask=mask)
    assert np.all(pm[~mask] == 0.0) and pm.sum() > 0


def test_converges_to_hertz_at_second_order():
    """Force error against Hertz at 12, 24 and 48 elements per contact radius (measured 4.8e-4,
    1.15e-4, 2.6e-5: order 2.1): below 1e-3 and falling by more than 3 per halving. The
    48-per-radius grid (124 × 124, 7272 elements in contact) was out of reach of the dense
    solve."""
    errs = []
    for n in (12, 24, 48):
        grid, h = _sphere(n)
        delta = A * A / R
        p, _ = solve_normal_cg(grid, h, delta, G, NU)
        F = p.sum() * grid.element_area
        F_ref = 4 / 3 * G / (1 - NU) * math.sqrt(R) * delta**1.5
        errs.append(abs(F / F_ref - 1))
    assert errs[0] < 1e-3
    assert errs[0] / errs[1] > 3 and errs[1] / errs[2] > 3, errs


def test_bad_input_is_refused():
    grid, h = _bumps()
    with pytest.raises(ValueError, match="gap shape"):
        solve_normal_cg(grid, h[:-1], 1e-5, G, NU)
    with pytest.raises(ValueError, match="approach"):
        solve_normal_cg(grid, h, 0.0, G, NU)
    with pytest.raises(ValueError, match="load"):
        solve_normal_cg_load(grid, h, -1.0, G, NU)
    with pytest.raises(ValueError, match="mask shape"):
        solve_normal_cg(grid, h, 1e-5, G, NU, mask=np.ones((2, 2), bool))
