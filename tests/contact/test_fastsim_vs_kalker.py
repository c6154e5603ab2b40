"""FASTSIM against Kalker's exact theory (second method) on a circular contact.

Kalker (1982, VSD 11, "A fast algorithm for the simplified theory of rolling contact") reports
FASTSIM creep forces within a few per cent of μF3 of the exact theory for pure creepage;
benchmarks/compare_fastsim_kalker.py gives the full curves (docs/validation/
contact_fastsim_vs_kalker.md: at most 0.042 μF3 for longitudinal and lateral creepage,
0.093 μF3 for large spin, on 40 × 40 grids). Here a coarse 20 × 20 version of two points.
"""

from __future__ import annotations

import pytest

from railsqueal.contact.creep_coefficients import creep_coefficients
from railsqueal.contact.fastsim import fastsim_steady
from railsqueal.contact.grid import grid_for_ellipse
from railsqueal.contact.kalker import NonSteadyKalker

A = B = 6.0e-3
F3, MU, NU = 5.0e4, 0.4, 0.3
G = 2.1e11 / (2 * (1 + NU))
N = 20


def _exact(xi1):
    grid = grid_for_ellipse(A, B, 2 * A / N, 2 * B / N, margin=1.05)
    solver = NonSteadyKalker(grid, G, NU, tol=1e-6)
    for _ in range(int(3 * 2 * A / grid.dx) + 1):  # three contact lengths, one element a step
        sol = solver.step(F3=F3, a=A, b=B, xi1=xi1, mu=MU, distance=grid.dx)
    return sol.F1 / (MU * F3)


# 0.5 (partial slip: the exact solver's slowest case, ~35 s) runs under make validate
@pytest.mark.parametrize("fraction", [pytest.param(0.5, marks=pytest.mark.validate), 1.0])
def test_fastsim_longitudinal_creep_curve_close_to_exact(fraction):
    c11 = creep_coefficients(A / B, NU)[0]
    xi1 = fraction * MU * F3 / (G * A * B * c11)
    exact = _exact(xi1)
    fast = fastsim_steady(A, B, xi1, 0.0, 0.0, MU, F3, G, NU, N, N).F1 / (MU * F3)
    # both saturate below the linear theory and oppose the creepage (energy dissipated)
    assert -fraction < exact < 0.0 and -fraction < fast < 0.0
    # FASTSIM's known under-estimate of the exact curve: 0.013 / 0.034 uF3 at 40 x 40;
    # 0.05 uF3 leaves room for the coarse grid's discretisation error (~2 % of the force)
    assert fast - exact == pytest.approx(0.0, abs=0.05)
    assert fast >= exact - 0.005  # FASTSIM lies below the exact curve in magnitude
