"""The linear stability solver against a dense eigensolver on random reduced models.

Oracle: ``oracles.dense_closed_loop`` — the full first-order closed loop (structure states
x, v and the contact's internal states z) assembled explicitly and solved by
``scipy.linalg.eig``; plus ``oracles.continued_branches``, which labels each closed-loop
eigenvalue as structural (continued from an open-loop pole as the coupling is switched on)
or contact (continued from an eigenvalue of Ah).

The models (``oracles.random_reduced_model``): n = 6, 8, 10 DOF, modal damping 0.5-2 %, a skew
gyroscopic part in C, a full SPD mass matrix, m = 3 contact channels (normal displacement,
two tangential velocities) and a contact with 3 stable internal states (two slip-damper /
patch-spring elements, one normal-force lag) and non-symmetric friction coupling; each case
below has at least one unstable eigenvalue (asserted).

Tolerances:
* solver vs dense, coupled: 1e-8 relative (issue #13).  The dense oracle itself is good to
  ~1e-13: its residual sigma_min(T(lambda))/|T(lambda)| is <= 1e-12 (test_dense_oracle_*)
  and a differently scaled evaluation agrees to 1e-12; the eigenvalues are simple and their
  condition numbers are modest (closest pair of modes ~1 % apart in frequency).
* uncoupled (H = 0): 1e-9 relative (issue #13, "with the contact removed ... to 1e-9").
* G(s): 1e-10 relative, at points >= 5 % (relative) away from any pole, where the linear
  solve loses at most ~cond ~ 1e3 x eps.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "stability_oracles", Path(__file__).with_name("oracles.py"))
oracles = sys.modules.setdefault("stability_oracles", importlib.util.module_from_spec(_spec))
if not hasattr(oracles, "MinimalModeCoupling"):
    _spec.loader.exec_module(oracles)

# (seed, n, friction): chosen so that each has unstable eigenvalues (test_cases_are_unstable)
CASES = {"n8": (13, 8, 0.35), "n6": (8, 6, 0.8), "n10": (10, 10, 0.5)}
RTOL_COUPLED = 1e-8
RTOL_OPEN = 1e-9


@pytest.fixture(scope="module")
def roots():
    """The solver module; an ImportError is a test error (not a skip) until it exists."""
    return importlib.import_module("railsqueal.stability.roots")


_CACHE: dict = {}


def case(name):
    """(reduced model, all dense closed-loop eigenvalues, structural, contact branches)."""
    if name not in _CACHE:
        seed, n, friction = CASES[name]
        rm = oracles.random_reduced_model(seed=seed, n=n, friction=friction)
        lam = oracles.dense_closed_loop(*rm.arrays, rm.contact)
        struct, cont = oracles.continued_branches(*rm.arrays, rm.contact)
        _CACHE[name] = rm, lam, struct, cont
    return _CACHE[name]


def zero_contact(s):
    return np.zeros((3, 3), dtype=complex)


# ---------------------------------------------------------------------------------------------
# oracle self-tests (no solver needed)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", CASES)
def test_cases_are_unstable_and_well_formed(name):
    rm, lam, struct, cont = case(name)
    n = rm.M.shape[0]
    assert 6 <= n <= 10 and rm.B_in.shape == (n, 3) and rm.C_disp.shape == (3, n)
    assert np.all(np.linalg.eigvalsh(rm.M) > 0)
    assert np.all(np.linalg.eigvals(rm.contact.Ah).real < 0)  # the contact itself is stable
    assert 2 <= rm.contact.n_states <= 4
    # C has a skew (gyroscopic) part and C_vel / C_disp are both used
    assert np.linalg.norm(rm.C - rm.C.T) > 0.1 * np.linalg.norm(rm.C + rm.C.T)
    assert np.any(rm.C_vel) and np.any(rm.C_disp)
    # uncoupled modal damping 0.5-2 % (gyroscopic coupling shifts it slightly)
    open_loop = oracles.upper_half(oracles.dense_closed_loop(*rm.arrays))
    zeta = -open_loop.real / np.abs(open_loop)
    assert open_loop.size == n and np.all((zeta > 0.003) & (zeta < 0.03))
    # the coupled system has unstable modes, and they are structural (flutter) ones
    assert lam.size == 2 * n + rm.contact.n_states
    assert np.sum(lam.real > 0) >= 2            # >= 1 unstable pair
    assert np.sum(struct.real > 0) == np.sum(lam.real > 0)
    assert struct.size == 2 * n and cont.size == rm.contact.n_states


@pytest.mark.parametrize("name", CASES)
def test_dense_oracle_residual_and_scaling(name):
    """Every dense eigenvalue makes T(s) = s^2 M + s C + K - B H(s) (Cd + s Cv) singular, and
    a differently scaled evaluation (time in units of 1/omega_max) gives the same set."""
    rm, lam, _, _ = case(name)
    res = [oracles.residual(*rm.arrays, rm.contact, s) for s in lam]
    assert max(res) < 1e-12
    other = oracles.dense_closed_loop(*rm.arrays, rm.contact, time_scale=1 / rm.omega.max())
    assert oracles.match_eigenvalues(lam, other).max() < 1e-12
    # H = 0: the open-loop eigenvalues are those of the structure alone
    zero = oracles.RationalContact.static(np.zeros((3, 3)))
    ol = oracles.dense_closed_loop(*rm.arrays)
    assert max(oracles.residual(*rm.arrays, zero, s) for s in ol) < 1e-13


# ---------------------------------------------------------------------------------------------
# the solver
# ---------------------------------------------------------------------------------------------


def build(roots, rm):
    return roots.ModalModel.from_second_order(*rm.arrays)


@pytest.mark.parametrize("name", CASES)
def test_solver_matches_dense_closed_loop(roots, name):
    """starts=None: every structural eigenvalue with Im >= 0 — the unstable ones included —
    is returned to 1e-8; anything else returned must be a (contact-branch) closed-loop
    eigenvalue too, returned once."""
    rm, lam, struct, cont = case(name)
    # passes=2: a second search from every pole with all zeros found divided out — in case
    # n8 the first pass reaches a contact-branch zero from the pole whose own zero the stiff
    # patch pushes above the top open-loop mode
    found = np.asarray(roots.coupled_eigenvalues(build(roots, rm), rm.contact, starts=None,
                                                 passes=2))
    must = oracles.upper_half(struct, scale=np.abs(lam).max())
    may = oracles.upper_half(cont, scale=np.abs(lam).max())
    err = oracles.check_found(found, must, may, rtol=RTOL_COUPLED)
    assert err.max() <= RTOL_COUPLED
    unstable = found[found.real > 0]
    assert unstable.size >= 1 and unstable.size == np.sum(must.real > 0)
    oracles.assert_sorted(found)


@pytest.mark.parametrize("name", CASES)
def test_solver_from_given_starts_finds_every_eigenvalue(roots, name):
    """starts = the dense eigenvalues (Im >= 0) moved by 1e-3 relative: every closed-loop
    eigenvalue, contact ones and real ones included, is returned once, to 1e-8.  (The API:
    ``starts`` are complex start points in the s plane.)"""
    rm, lam, _, _ = case(name)
    ref = oracles.upper_half(lam)
    rng = np.random.default_rng(1)
    starts = ref * (1 + 1e-3 * (rng.normal(size=ref.size) + 1j * rng.normal(size=ref.size)))
    found = np.asarray(roots.coupled_eigenvalues(build(roots, rm), rm.contact, starts=starts))
    err = oracles.check_found(found, ref, rtol=RTOL_COUPLED)
    assert err.max() <= RTOL_COUPLED


@pytest.mark.parametrize("name", CASES)
def test_model_poles_are_the_dense_open_loop_eigenvalues(roots, name):
    """model.poles (both half planes, 2n of them) equal the dense open-loop eigenvalues to
    1e-9, matched one-to-one in both directions."""
    rm, _, _, _ = case(name)
    dense = oracles.dense_closed_loop(*rm.arrays)
    poles = np.asarray(build(roots, rm).poles)
    assert poles.shape == (2 * rm.M.shape[0],)
    assert oracles.match_eigenvalues(dense, poles).max() <= RTOL_OPEN
    assert oracles.match_eigenvalues(poles, dense).max() <= RTOL_OPEN


@pytest.mark.parametrize("name", CASES)
def test_uncoupled_eigenvalues_are_the_open_loop_poles(roots, name):
    """H = 0: coupled_eigenvalues returns the structure's own eigenvalues with Im >= 0 (all n
    of them) to 1e-9.  With H = 0, det(I - H G) = 1 has no zeros: the closed-loop eigenvalues
    are then the poles of G themselves, which the solver must still report (the issue's
    "with the contact removed, the eigenvalues are the uncoupled ... ones to 1e-9")."""
    rm, _, _, _ = case(name)
    dense = oracles.dense_closed_loop(*rm.arrays)
    found = np.asarray(roots.coupled_eigenvalues(build(roots, rm), zero_contact, starts=None))
    oracles.check_found(found, oracles.upper_half(dense), rtol=RTOL_OPEN)


@pytest.mark.parametrize("name", CASES)
def test_receptance_against_state_space(roots, name):
    """model.G(s) = (Cd + s Cv)(s^2 M + s C + K)^-1 B, checked against the first-order
    realisation Cq (sE - A)^-1 Bq of the open-loop pencil, off the imaginary axis and on it."""
    rm, _, _, _ = case(name)
    model = build(roots, rm)
    n = rm.M.shape[0]
    zero = oracles.RationalContact.static(np.zeros((3, 3)))
    A, E = oracles.closed_loop_pencil(*rm.arrays, zero)
    Bq = np.vstack([np.zeros((n, 3)), rm.B_in])
    Cq = np.hstack([rm.C_disp, rm.C_vel])
    w = rm.omega
    points = [1j * 0.5 * (w[0] + w[1]), 1j * 1.1 * w[-1], -0.05 * w[2] + 1j * w[2],
              0.03 * w[-2] + 0.97j * w[-2], 0.2 * w[0] * (1 + 0j)]
    for s in points:
        ref = Cq @ np.linalg.solve(s * E - A, Bq)
        G = np.asarray(model.G(s))
        assert G.shape == (3, 3)
        assert np.linalg.norm(G - ref) <= 1e-10 * np.linalg.norm(ref), s


# ---------------------------------------------------------------------------------------------
# the argument principle: an independent count, and the completion of a search
# ---------------------------------------------------------------------------------------------


def _boxes(lam):
    """Boxes of the upper half plane: right half (the unstable ones) and two reaching into the
    left half plane, 0.01-1.2 x the highest frequency."""
    w = np.abs(lam.imag).max()
    return [(lo, 0.5 * w, 0.01 * w, 1.2 * w) for lo in (0.0, -0.01 * w, -0.05 * w)]


def _inside(lam, box):
    return lam[(lam.real > box[0]) & (lam.real < box[1]) & (lam.imag > box[2])
               & (lam.imag < box[3])]


@pytest.mark.parametrize("name", CASES)
def test_argument_principle_counts_the_dense_eigenvalues(roots, name):
    """count_eigenvalues on three boxes per case equals the number of dense closed-loop
    eigenvalues inside (exact integers; one box edge passes 0.35 from an eigenvalue), and its
    moment is their sum to 1e-3 of the box's size (a start for Newton: the boundary samples
    are spaced by up to 0.4 rad of phase; observed ≤ 2e-4)."""
    rm, lam, _, _ = case(name)
    model = build(roots, rm)
    for box in _boxes(lam):
        c = roots.count_eigenvalues(model, rm.contact, box)
        ref = _inside(lam, box)
        assert c.eigenvalues == ref.size, box
        assert abs(c.moment - ref.sum()) <= 1e-3 * abs(complex(box[1] - box[0], box[3] - box[2]))


@pytest.mark.parametrize("name", CASES)
def test_completion_finds_the_eigenvalues_a_search_missed(roots, name):
    """Given the dense eigenvalues of the widest box but the most unstable one and one stable
    one, complete_in_box returns exactly those two, to 1e-8."""
    rm, lam, _, _ = case(name)
    model = build(roots, rm)
    box = _boxes(lam)[-1]
    ref = _inside(lam, box)
    drop = [int(np.argmax(ref.real)), int(np.argmin(ref.real))]
    assert ref[drop[0]].real > 0 > ref[drop[1]].real
    given = np.delete(ref, drop)
    added, total, _ = roots.complete_in_box(model, rm.contact, box, given)
    assert total == ref.size and added.size == 2
    err = oracles.match_eigenvalues(ref[drop], added)
    assert err.max() <= RTOL_COUPLED
