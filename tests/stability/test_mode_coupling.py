"""The linear stability solver on the minimal mode-coupling model (Hoffmann et al. 2002).

Oracle: the closed-form eigenvalues and flutter boundary of ``oracles.MinimalModeCoupling``
(derivation in its docstring).  The structure handed to the solver is the mass with the two
inclined springs only; the normal contact spring and the friction force are the contact law
f = H y with a constant H, so that the closed loop is the friction-coupled model.

Tolerances (issue #13, "reproduces the boundary and the eigenvalues to 1e-6"):
* solver vs closed form: 1e-6 relative.  The closed form is exact to roundoff (~1e-15); the
  hardest points are 0.99 and 1.01 mu_c, 1 % from the exceptional point where the two
  eigenvalues merge and their sensitivity grows like 1/sqrt(|mu - mu_c|) — still ~1e-14 here.
* the oracle self-tests compare two formulations of the same exact problem: 1e-12.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

# sibling helper module (tests are imported with --import-mode=importlib: no package import)
_spec = importlib.util.spec_from_file_location(
    "stability_oracles", Path(__file__).with_name("oracles.py"))
oracles = sys.modules.setdefault("stability_oracles", importlib.util.module_from_spec(_spec))
if not hasattr(oracles, "MinimalModeCoupling"):
    _spec.loader.exec_module(oracles)

MU_FACTORS = (0.5, 0.99, 1.01, 2.0)

# Default: m = 0.5 kg, k1 = 2e6, k2 = 1e6, k3 = 0.8e6 N/m at 150 deg and 45 deg:
# k11 = 2.0e6, k12 = -0.366e6, k22 + k3 = 1.8e6 N/m, f = 278 and 340 Hz at mu = 0,
# mu_c = 0.49168.
UNDAMPED = oracles.MinimalModeCoupling()
# mass-proportional damping c = 2 zeta m omega_1 with zeta = 2 %: mu_d = mu_c + 0.0158.
DAMPED = oracles.MinimalModeCoupling(
    c=2 * 0.02 * 0.5 * float(np.sqrt(UNDAMPED.kappa(0.0).real.min())))
MODELS = {"undamped": UNDAMPED, "damped": DAMPED}

# Threshold on max Re(lambda)/|lambda| that counts as unstable in the *undamped* bisection:
# below mu_c the exact eigenvalues are imaginary, so a solver returns Re ~ roundoff; above,
# Re/|lambda| ~ 0.1 sqrt(mu/mu_c - 1) for these parameters (test_threshold_bias), so the
# threshold 1e-6 shifts the bisected boundary by ~1e-10 relative, far inside 1e-6, and still
# tolerates solver noise in Re up to the eigenvalue tolerance 1e-6.  With damping the
# crossing is transversal and the threshold is 0.
RE_THRESHOLD = {"undamped": 1e-6, "damped": 0.0}


@pytest.fixture(scope="module")
def roots():
    """The solver module; an ImportError is a test error (not a skip) until it exists."""
    return importlib.import_module("railsqueal.stability.roots")


def first_order_eigenvalues(mc: oracles.MinimalModeCoupling, mu: float) -> np.ndarray:
    """Eigenvalues of [[0, I], [-K/m, -C/m]] by LAPACK (independent of the closed form)."""
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-mc.K(mu) / mc.m, -mc.C() / mc.m]])
    return sla.eigvals(A)


def max_growth(lam) -> float:
    lam = np.asarray(lam)
    return float(np.max(lam.real / np.abs(lam)))


def bisect_boundary(max_re, lo: float, hi: float, threshold: float, rtol: float = 1e-9):
    """Bisection on mu of ``max_re(mu) > threshold`` in [lo, hi] (lo stable, hi unstable)."""
    assert max_re(lo) <= threshold, "lower bracket is not stable"
    assert max_re(hi) > threshold, "upper bracket is not unstable"
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if max_re(mid) > threshold:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


# ---------------------------------------------------------------------------------------------
# oracle self-tests (no solver needed)
# ---------------------------------------------------------------------------------------------


def test_stiffness_entries_are_the_springs_and_contact():
    mc = UNDAMPED
    e = mc.directions
    np.testing.assert_allclose(np.linalg.norm(e, axis=1), 1.0, rtol=1e-15)
    Ks = mc.K_springs
    np.testing.assert_allclose(Ks, [[mc.k11, mc.k12], [mc.k12, mc.k22]], rtol=1e-12)
    assert mc.k12 < 0
    mu = 0.3
    # K(mu) = springs - contact feedback (M x'' + K_s x = H x  <=>  M x'' + (K_s - H) x = 0)
    np.testing.assert_allclose(mc.K(mu), Ks - mc.contact_matrix(mu), rtol=1e-12, atol=1e-6)
    # only the friction entry is non-symmetric, and it is mu k3
    np.testing.assert_allclose(mc.K(mu) - mc.K(mu).T, [[0, mu * mc.k3], [-mu * mc.k3, 0]],
                               atol=1e-6)
    # the documented numbers
    assert mc.mu_c == pytest.approx(0.49168, abs=1e-5)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("factor", (0.0, *MU_FACTORS, 5.0))
def test_closed_form_against_lapack(name, factor):
    mc = MODELS[name]
    mu = factor * mc.mu_c
    lam = mc.eigenvalues(mu)
    assert lam.shape == (2,) and np.all(lam.imag > 0)
    err = oracles.check_found(lam, oracles.upper_half(first_order_eigenvalues(mc, mu)),
                              rtol=1e-12)
    assert err.max() < 1e-12


@pytest.mark.parametrize("outputs", ["xy", "y"])
@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("factor", MU_FACTORS)
def test_structure_plus_contact_is_the_model(name, factor, outputs):
    """The dense closed loop of structure + H equals the closed form (checks the split)."""
    mc = MODELS[name]
    mu = factor * mc.mu_c
    H = oracles.RationalContact.static(mc.contact_matrix(mu, outputs))
    lam = oracles.dense_closed_loop(*mc.structure(outputs), H)
    oracles.check_found(oracles.upper_half(lam), mc.eigenvalues(mu), rtol=1e-12)


def test_mu_c_is_where_the_frequencies_merge():
    mc = UNDAMPED
    assert abs(mc.discriminant(mc.mu_c)) < 1e-12 * (mc.k11 + mc.k22 + mc.k3) ** 2
    below = mc.eigenvalues(mc.mu_c * (1 - 1e-8))
    above = mc.eigenvalues(mc.mu_c * (1 + 1e-8))
    assert np.all(np.abs(below.real) < 1e-14 * np.abs(below))  # neutral, imaginary
    assert np.abs(np.diff(below)) < 1e-3 * np.abs(below[0])     # but about to merge
    assert max_growth(above) > 5e-6                              # one pair grows
    # and independently of the closed form
    assert max_growth(first_order_eigenvalues(mc, 0.999 * mc.mu_c)) < 1e-12
    assert max_growth(first_order_eigenvalues(mc, 1.001 * mc.mu_c)) > 1e-3


def test_damped_boundary_closed_form():
    mc = DAMPED
    mu_d = mc.mu_boundary
    assert mu_d > mc.mu_c * (1 + 1e-3)  # the damping visibly shifts the boundary
    at = first_order_eigenvalues(mc, mu_d)
    assert abs(max_growth(at)) < 1e-12
    assert max_growth(first_order_eigenvalues(mc, mu_d * (1 - 1e-6))) < 0
    assert max_growth(first_order_eigenvalues(mc, mu_d * (1 + 1e-6))) > 0


@pytest.mark.parametrize("name", MODELS)
def test_threshold_bias(name):
    """The bisection with its threshold finds the closed-form boundary from the closed form."""
    mc = MODELS[name]
    mu_b = mc.mu_boundary
    found = bisect_boundary(lambda mu: max_growth(mc.eigenvalues(mu)), 0.5 * mc.mu_c,
                            2 * mc.mu_c, RE_THRESHOLD[name], rtol=1e-12)
    # the undamped threshold biases the result by (1e-6 / 0.1)^2 = 1e-10 (see RE_THRESHOLD)
    assert found == pytest.approx(mu_b, rel=3e-10)
    if name == "undamped":
        # growth ~ 0.1 sqrt(mu / mu_c - 1) just above mu_c (the estimate in RE_THRESHOLD)
        g = max_growth(mc.eigenvalues(mu_b * (1 + 1e-6)))
        assert 0.05e-3 < g < 0.2e-3


# ---------------------------------------------------------------------------------------------
# the solver
# ---------------------------------------------------------------------------------------------


def solver_eigenvalues(roots, mc, mu, outputs="xy", starts=None):
    model = roots.ModalModel.from_second_order(*mc.structure(outputs))
    return np.asarray(roots.coupled_eigenvalues(model, mc.contact(mu, outputs), starts=starts))


@pytest.mark.parametrize("outputs", ["xy", "y"])
@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("factor", MU_FACTORS)
def test_solver_reproduces_closed_form_eigenvalues(roots, name, factor, outputs):
    """Below, at 1 % from and above the flutter boundary; H square (2 x 2) and rectangular
    (2 x 1: only the normal displacement is an output).  Exactly two eigenvalues with Im >= 0
    exist (a 2-DOF underdamped system) and both must be returned, to 1e-6."""
    mc = MODELS[name]
    mu = factor * mc.mu_c
    lam = solver_eigenvalues(roots, mc, mu, outputs)
    err = oracles.check_found(lam, mc.eigenvalues(mu), rtol=1e-6)
    assert err.max() <= 1e-6
    oracles.assert_sorted(lam)
    if name == "undamped" and factor > 1:
        assert max_growth(lam) > 1e-3  # the flutter pair is there, with its unstable member


def test_solver_open_loop_poles(roots):
    """H = 0 leaves the structure: its poles are those of K_s (mu = 0 and no k3)."""
    mc = UNDAMPED
    model = roots.ModalModel.from_second_order(*mc.structure())
    w = np.sqrt(sla.eigvalsh(mc.K_springs, mc.M()))
    expected = np.concatenate([1j * w, -1j * w])
    poles = np.asarray(model.poles)
    assert poles.shape == (4,)
    oracles.check_found(oracles.upper_half(poles), 1j * w, rtol=1e-9)
    assert oracles.match_eigenvalues(expected, poles).max() < 1e-9


@pytest.mark.parametrize("name", MODELS)
def test_solver_flutter_boundary(roots, name):
    """Bisection in mu on max Re(lambda) of the solver gives the boundary to 1e-6."""
    mc = MODELS[name]
    model = roots.ModalModel.from_second_order(*mc.structure())

    def max_re(mu):
        return max_growth(roots.coupled_eigenvalues(model, mc.contact(mu), starts=None))

    found = bisect_boundary(max_re, 0.5 * mc.mu_c, 2.0 * mc.mu_c, RE_THRESHOLD[name],
                            rtol=1e-8)
    assert found == pytest.approx(mc.mu_boundary, rel=1e-6)
