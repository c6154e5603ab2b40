"""``nonsteady_resolve``: the last non-steady step solved again with other inputs from the same
previous state (the outer iteration of the time loop's residual flexibility).

Reference: a fresh ``nonsteady_step`` with those inputs from a copy of the state before the
step — the same discrete problem, whose solution is unique (strictly convex) — and the
discrete equations themselves (``_check_equations`` of test_kalker_fast.py, with h from
scipy.fft)."""

import numpy as np
import pytest

from railsqueal.contact import kalker as kk
from railsqueal.contact.kalker import make_state, nonsteady_resolve, nonsteady_step

from .test_kalker_fast import NU, TIGHT, G, _check_equations, _copy, _sequence


@pytest.mark.parametrize("solver", ["gauss-seidel", "newton-cg"])
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_resolve_equals_a_fresh_step_with_the_new_inputs(seed, solver):
    """After 12 steps of a random sequence (loss of contact and re-contact for odd seeds), the
    step solved with perturbed inputs (F3 ± 3 %, creepages ± 10 %, then a second change) and
    then again with the final ones equals a fresh step with the final inputs to 1e-6 μ p_max
    (solver tolerance 1e-10), and satisfies the discrete equations; with either iteration of
    the fast path (Gauss–Seidel sweeps or Newton–CG)."""
    grid, steps = _sequence(seed, 14)
    st = make_state(grid, G, NU)
    if solver == "newton-cg":
        st.cgpar[kk.CG_MODE] = kk.CG_ALWAYS
    for args in steps[:12]:
        assert nonsteady_step(st, *args, TIGHT, 200000) >= 0
    before = _copy(st)
    f, a, b, xi1, xi2, phi, mu, dist = steps[12]
    trial = (f * 1.03, a * 1.03 ** (1 / 3), b * 1.03 ** (1 / 3), xi1 * 1.1, xi2 * 0.9, phi, mu,
             dist)
    trial2 = (f * 0.98, a * 0.98 ** (1 / 3), b * 0.98 ** (1 / 3), xi1 * 0.95, xi2 * 1.05, phi,
              mu, dist)
    final = steps[12]
    assert nonsteady_step(st, *trial, TIGHT, 200000) >= 0
    assert nonsteady_resolve(st, *trial2, TIGHT, 200000) >= 0
    assert nonsteady_resolve(st, *final, TIGHT, 200000) >= 0
    fresh = _copy(before)
    assert nonsteady_step(fresh, *final, TIGHT, 200000) >= 0
    gmax = mu * fresh.p.max()
    assert gmax > 0
    np.testing.assert_allclose(st.q1, fresh.q1, rtol=0, atol=1e-6 * gmax)
    np.testing.assert_allclose(st.q2, fresh.q2, rtol=0, atol=1e-6 * gmax)
    np.testing.assert_allclose(st.out[:3], fresh.out[:3], rtol=1e-6, atol=1e-6 * final[0])
    rec = dict(q1=st.q1, q2=st.q2, status=st.status, p=st.p, args=final,
               prev=(before.q1, before.q2))
    _check_equations(grid, rec)
    # the next step continues from the resolved state as from the fresh one
    assert nonsteady_step(st, *steps[13], TIGHT, 200000) >= 0
    assert nonsteady_step(fresh, *steps[13], TIGHT, 200000) >= 0
    np.testing.assert_allclose(st.q1, fresh.q1, rtol=0, atol=1e-6 * gmax)
