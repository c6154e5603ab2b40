"""Energy balance of the coupled time loop (docs/theory/dynamics.md, "Energy balance").

Simulation I of the test configuration, started with a lateral impulse of 0.02 N s at the
inner contact and run for 10 ms at two time steps: the ledgers of
:func:`railsqueal.dynamics.energy.energy_balance` close at the orders their derivations give
(the references here are those orders and the round-off of an algebraic identity)."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal import resources
from railsqueal.dynamics import loop as L
from railsqueal.dynamics import simulate as dsim
from railsqueal.dynamics.energy import LEDGERS, balance_summary, energy_balance

DURATION_S = 0.01
TIME_STEPS_S = (5e-6, 2.5e-6)


def _energy(run) -> dict:
    ds = dsim.datasets(run)
    return {k[len("energy/"):]: v[0] for k, v in ds.items()
            if k.startswith("energy/") and k != "energy/modal"}


@pytest.fixture(scope="module")
def balances(system_I):
    system, full, opts, axle_load = system_I
    out = {}
    for dt in TIME_STEPS_S:
        o = dict(opts, start_impulse_n_s=0.02, start_impulse_wheel="inner",
                 start_impulse_direction="lateral", patch_window_s=0.0, energy_audit=True)
        run = dsim.prepare(system, dt=dt, duration=DURATION_S, options=o, axle_load=axle_load)
        code, _ = dsim._chunk(run, run.n_steps)
        assert code == L.OK
        en = _energy(run)
        out[dt] = (energy_balance(en), en)
    return out


def test_structure_ledger_closes_to_round_off(balances):
    """E_{k+1/2} − E_{−1/2} = W_contact − D_modal − D_bedding − W_circ is an identity of the
    scheme for its implicit parts; the wheelset's explicit cross-order terms (B, ΩE ∝ V/R)
    leave O(Δt²) of a small term. Measured 1.6e-9 of Σ|contact work| at 5 µs; bound 1e-7."""
    for dt in TIME_STEPS_S:
        b, _ = balances[dt]
        scale = b["contact_work_abs"][-1]
        assert scale > 1e-7  # the impulse does work on the structure
        assert np.max(np.abs(b["structure"])) < 1e-7 * scale, dt


def test_contact_ledgers_converge_at_the_orders_of_their_discretisation(balances):
    """Hertz's potential against the normal work, and the creep work against the structure's
    tangential work, close to O(Δt²) (ratio 4 per halving: measured 4.0 and 4.4); the
    patches' rigid-slip work against friction dissipation and elastic energy closes to O(Δt)
    (the non-steady theory's backward-difference transport: ratio 2, measured 2.0)."""
    (b1, _), (b2, _) = balances[TIME_STEPS_S[0]], balances[TIME_STEPS_S[1]]
    for name in ("hertz", "coupling"):
        r1 = np.max(np.abs(b1[name]))
        r2 = np.max(np.abs(b2[name]))
        assert 3.2 < r1 / r2 < 5.5, (name, r1, r2)
        assert r2 < 1e-3 * b2["contact_work_abs"][-1], name
    p1, p2 = b1["patch"][-1], b2["patch"][-1]
    assert p1 > 0.0 and p2 > 0.0  # a numerical dissipation, not a source
    assert 1.8 < p1 / p2 < 2.2, (p1, p2)


def test_total_energy_balance_to_a_thousandth_of_the_work_done(balances):
    """The rolling's input equals every energy change and dissipation: all but the patches'
    first-order transport closes to 1e-3 of the input at each step, and with the transport's
    first-order term removed (Richardson, 2R(Δt/2) − R(Δt)) the whole balance does too
    (measured 5e-5)."""
    ends = {}
    for dt in TIME_STEPS_S:
        b, _ = balances[dt]
        w_in = b["rolling_input"]
        assert w_in[-1] > 0.0
        assert np.max(np.abs(b["total"] - b["patch"])) < 1e-3 * w_in[-1], dt
        ends[dt] = b["total"][-1] / w_in[-1]
    richardson = 2.0 * ends[TIME_STEPS_S[1]] - ends[TIME_STEPS_S[0]]
    assert abs(richardson) < 1e-3, ends
    # the total's residual is the sum of the sub-ledgers' (a check of the bookkeeping)
    b, _ = balances[TIME_STEPS_S[1]]
    parts = b["patch"] + b["coupling"] + b["hertz"] - b["structure"]
    np.testing.assert_allclose(b["total"], parts, rtol=0, atol=1e-9 * b["rolling_input"][-1])


def test_balance_summary_and_the_artifact_columns(balances):
    _, en = balances[TIME_STEPS_S[1]]
    summary = balance_summary(en)
    assert set(LEDGERS) <= set(summary)
    assert summary["structure"] < 1e-7
    assert summary["at_rest"] == 0.0  # the impulse moved it: scaled by the contact work
    assert len(L.WORK_NAMES) == L.N_WORK == resources._AUDIT_PER_STEP
    assert set(L.WORK_NAMES) <= set(dsim.WORK_DESCRIPTIONS)
    with pytest.raises(ValueError, match="energy/friction_dissipation"):
        energy_balance({k: v for k, v in en.items() if k != "friction_dissipation"})
