"""The time loop with Kalker's transient FASTSIM as the tangential contact
(``dynamics.contact_model: fastsim``, issue 11 item 3), on the test configuration's Simulation I.

References: the steady FASTSIM of the contact library (``fastsim_steady``, strip integration
along the exact chords, tested against Kalker 1982 in tests/contact) for the start; the loop's
own equilibrium (nothing may move) and its checkpoint contract (bit-identical resume)."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.contact.fastsim import fastsim_steady
from railsqueal.dynamics import loop as L
from railsqueal.dynamics import simulate as dsim


def _prepare(system_I, duration_steps, **options):
    system, full, opts, axle = system_I
    dt = float(full["discretisation"]["time_step_s"])
    o = {**opts, "contact_model": "fastsim", "patch_window_s": 0.0, "start_impulse_n_s": 0.0,
         **options}
    return dsim.prepare(system, dt=dt, duration=duration_steps * dt, options=o, axle_load=axle)


def test_start_forces_are_the_steady_fastsim_of_the_quasi_static_state(system_I):
    # The transient FASTSIM stepped at frozen inputs until stationary equals the steady FASTSIM
    # on the same grid: within 1 % of μF3 (the transient interpolates the previous traction
    # linearly between evaluation points, exact only for the linear no-spin profile; measured
    # 0.04 % inner, 0.8 % outer, whose spin makes the profile quadratic)
    system = system_I[0]
    run = _prepare(system_I, 1)
    for s, c in enumerate(system.contacts):
        sc = (c.F3_bar / system.E_star) ** (1.0 / 3.0)
        ref = fastsim_steady(c.alpha_a * sc, c.alpha_b * sc, *c.xi_bar, c.friction, c.F3_bar,
                             system.G, system.nu, x1=c.grid.x1, x2=c.grid.x2)
        F = run.eq.contact_forces[s]
        assert abs(F[0] - ref.F1) <= 1e-2 * c.friction * c.F3_bar, c.side
        assert abs(F[1] - ref.F2) <= 1e-2 * c.friction * c.F3_bar, c.side
        assert np.hypot(F[0], F[1]) <= c.friction * c.F3_bar * (1 + 1e-12)


def test_fastsim_run_from_its_equilibrium_stays_put(system_I):
    # the equilibrium is solved with FASTSIM's own start forces, so nothing moves: contact
    # forces constant to 1e-9 of F3 over 200 steps, one pass per step
    run = _prepare(system_I, 200)
    code, k = dsim._chunk(run, run.n_steps)
    assert (code, k) == (L.OK, 200)
    rec = run.arrays["rec"]
    for s, c in enumerate(run.system.contacts):
        for col in (L.R_F1, L.R_F2, L.R_F3):
            assert np.ptp(rec[:, s, col]) <= 1e-9 * c.F3_bar, (c.side, col)
        assert np.all(rec[:, s, L.R_ITER] == 1.0)


def test_loss_of_contact_and_bit_identical_resume(system_I):
    # a normal impulse of 100 N s lifts the inner wheel for a while (no tangential force while
    # separated, a virgin FASTSIM memory when contact returns); the whole state, FASTSIM memory
    # included, goes through state_arrays/restore_state: the resumed run equals the
    # uninterrupted one bit for bit
    full = _prepare(system_I, 600, start_impulse_n_s=100.0, start_impulse_direction="normal")
    assert dsim._chunk(full, 600) == (L.OK, 600)
    rec = full.arrays["rec"]
    lost = rec[:, 0, L.R_LOSS] == 1.0
    assert lost.sum() > 10 and not lost[-1]
    assert np.all(rec[lost, 0, L.R_F3] == 0.0)
    assert np.all(rec[lost, 0, L.R_F1] == 0.0) and np.all(rec[lost, 0, L.R_F2] == 0.0)
    back = np.flatnonzero(lost)[-1] + 1  # first step in contact again
    assert 0.0 < rec[back, 0, L.R_FT] <= rec[back, 0, L.R_MUF3] * (1 + 1e-12)

    first = _prepare(system_I, 600, start_impulse_n_s=100.0, start_impulse_direction="normal")
    assert dsim._chunk(first, 250) == (L.OK, 250)
    first.step = 250
    saved = {k: np.copy(v) for k, v in dsim.state_arrays(first).items()}
    second = _prepare(system_I, 600, start_impulse_n_s=100.0, start_impulse_direction="normal")
    dsim.restore_state(second, saved)
    assert dsim._chunk(second, 600) == (L.OK, 600)
    np.testing.assert_array_equal(second.arrays["rec"], rec)
    np.testing.assert_array_equal(second.arrays["q"], full.arrays["q"])


def test_unknown_contact_model_is_refused(system_I):
    system, full, opts, axle = system_I
    with pytest.raises(ValueError, match="dynamics.contact_model: value 'fastsimm'"):
        dsim.prepare(system, dt=1e-5, duration=1e-5, options=dict(opts, contact_model="fastsimm"),
                     axle_load=axle)
