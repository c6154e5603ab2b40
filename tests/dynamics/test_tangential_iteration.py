"""``dynamics.tangential_iteration``: the time loop with the Newton–CG iteration of the
tangential step (contact/kalker_cg.py, issue 15) against the same run with the Gauss–Seidel
sweeps.

Simulation I of the test configuration, a lateral impulse of 0.5 N s at the inner contact,
4 ms at 5 µs: both iterations solve the same discrete problem per step to the loop's tolerance
1e-5, so the contact forces agree within a few tol·μF3 per step; over 800 coupled steps of a
stable, damped response those differences do not grow: bound 5e-5 μF3 (5 tol; measured
6.3e-6 on the inner wheel, whose forces the impulse moves by 3–6 % of μF3). The reference is
the Gauss–Seidel run, itself checked against the reference solver and the discrete
equations.
"""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.dynamics import loop as L
from railsqueal.dynamics import simulate as dsim

DURATION_S = 0.004


@pytest.fixture(scope="module")
def runs(system_I):
    system, full, opts, axle_load = system_I
    out = {}
    for iteration in ("gauss_seidel", "newton_cg"):
        o = dict(opts, start_impulse_n_s=0.5, start_impulse_wheel="inner",
                 start_impulse_direction="lateral", patch_window_s=0.0,
                 tangential_iteration=iteration)
        run = dsim.prepare(system, dt=5e-6, duration=DURATION_S, options=o,
                           axle_load=axle_load)
        code, _ = dsim._chunk(run, run.n_steps)
        assert code == L.OK
        out[iteration] = (run, dsim.datasets(run))
    return out


def test_newton_cg_loop_equals_the_gauss_seidel_loop(runs, system_I):
    system = system_I[0]
    _, gs = runs["gauss_seidel"]
    _, cg = runs["newton_cg"]
    for c in system.contacts:
        bound = float(np.max(gs[f"{c.side}/traction_bound"][0]))
        for name in ("F1", "F2", "F3"):
            d = np.max(np.abs(cg[f"{c.side}/{name}"][0] - gs[f"{c.side}/{name}"][0]))
            assert d <= 5e-5 * bound, (c.side, name, d / bound)
        # the impulse moved the inner wheel's forces by far more than that
        if c.side == "inner":
            assert np.ptp(gs[f"{c.side}/F2"][0]) > 1e-2 * bound


def test_the_artifact_records_which_iteration_ran(runs, system_I):
    system = system_I[0]
    _, gs = runs["gauss_seidel"]
    _, cg = runs["newton_cg"]
    for c in system.contacts:
        assert float(cg[f"{c.side}/newton_cg_fallbacks"][0]) == 0.0
        assert float(cg[f"{c.side}/fft_products"][0]) > 0.0
        assert float(gs[f"{c.side}/newton_cg_fallbacks"][0]) == 0.0


def test_unknown_iteration_is_refused(system_I):
    system, full, opts, axle_load = system_I
    o = dict(opts, tangential_iteration="multigrid")
    with pytest.raises(ValueError, match="tangential_iteration.*multigrid.*expected"):
        dsim.prepare(system, dt=5e-6, duration=DURATION_S, options=o, axle_load=axle_load)
