"""The linearised non-steady step (railsqueal.contact.kalker_linear) against the nonlinear step
it linearises: its z → 1 limit against finite differences of stationary solutions (the steady
creep-force Jacobian of the same discrete model), its recursion against small-perturbation
runs of :func:`railsqueal.contact.kalker.nonsteady_step` (error second order in the
amplitude), its two evaluation paths against each other, and ∂p/∂F3 against a difference of
the grid pressure.

A coarse grid (0.5 × 1 mm) at the paper's Simulation I inner patch (a = 5.76 mm, b = 4.33 mm,
F3 = 52 kN, μ = 0.4, V = 11.1 m/s) with Δt = 20 µs: the patch is crossed in ~50 steps."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.contact.grid import ContactGrid, fill_hertz_pressure
from railsqueal.contact.influence import combined_constants
from railsqueal.contact.kalker import OUT_F1, OUT_F2, make_state, nonsteady_step
from railsqueal.contact.kalker_linear import linearise_nonsteady, pressure_derivative

E, NU = 2.1e11, 0.3
A0, B0, F30, MU = 5.76e-3, 4.33e-3, 52e3, 0.4
DT, V = 2e-5, 11.1
DIST = V * DT
TOL = 1e-12
GRID = ContactGrid(n1=int(np.ceil(2 * 1.3 * A0 / 5e-4)), n2=int(np.ceil(2 * 1.3 * B0 / 1e-3)),
                   dx=5e-4, dy=1e-3)
G, NUC = combined_constants(E / (2 * (1 + NU)), NU)
#: (ξ1, ξ2, φ): near full slip (the curving state of Simulation I) and partial slip
CASES = {"full_slip": (-2e-3, -8e-3, 0.5), "partial_slip": (-0.6e-3, -2.4e-3, 0.15)}


def semi_axes(F3):
    c = (F3 / F30) ** (1.0 / 3.0)
    return A0 * c, B0 * c


def stationary(xi1, xi2, phi, F3, n=250):
    st = make_state(GRID, G, NUC)
    a, b = semi_axes(F3)
    for _ in range(n):
        code = nonsteady_step(st, F3, a, b, xi1, xi2, phi, MU, DIST, TOL, 100000)
        assert code >= 0
    return st


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    xi1, xi2, phi = CASES[request.param]
    st = stationary(xi1, xi2, phi, F30)
    lin = linearise_nonsteady(st, F3=F30, a=A0, b=B0, mu=MU, distance=DIST, dt=DT)
    return request.param, (xi1, xi2, phi), st, lin


def test_steady_limit_is_the_finite_difference_jacobian(case):
    """H_t(z = 1) = ∂(F1, F2)/∂(ξ1, ξ2, F3) of the stationary solutions, by central
    differences (steps 1e-6 in ξ, 20 N in F3: truncation ~ step², solver tolerance 1e-12).
    Partial slip: the difference quotient includes elements switching between stick and slip
    (the linearisation freezes them), so 2e-3 there; 1e-4 in full slip."""
    name, (xi1, xi2, phi), st, lin = case
    J = lin.steady()
    steps = (1e-6, 1e-6, 20.0)
    Jfd = np.zeros((2, 3))
    for c in range(3):
        F = []
        for sg in (1.0, -1.0):
            x = [xi1, xi2, F30]
            x[c] += sg * steps[c]
            s2 = stationary(x[0], x[1], phi, x[2])
            F.append(np.array([s2.out[OUT_F1], s2.out[OUT_F2]]))
        Jfd[:, c] = (F[0] - F[1]) / (2 * steps[c])
    scale = np.abs(Jfd).max(axis=0)  # per input column
    err = np.abs(J - Jfd) / scale
    assert err.max() < (1e-4 if name == "full_slip" else 2e-3), (J, Jfd)
    np.testing.assert_allclose(lin.transfer(1.0), J, rtol=1e-9, atol=1e-9 * np.abs(J).max())


def test_recursion_follows_the_nonlinear_step_to_second_order(case):
    """Sinusoidal creepage (±1e-5) and normal-force (±50 N) perturbations at 2.0, 2.6 and
    1.4 kHz (ωa/V ≈ 3–7, the squeal range) over 300 steps: the linear recursion's force
    increments follow the nonlinear step's to 0.3 %, and halving the amplitude halves the
    relative error (the remainder is second order) — unless it is at the floor of the solver
    tolerance and of the edge elements entering or leaving the patch (1e-4). Amplitudes large
    enough to switch the nearest element between slip and stick (slip margin ≈ 2 % of the rigid
    slip here) break the frozen active set: 10× these gives 2 %."""
    name, (xi1, xi2, phi), st0, lin = case
    n = 300
    t = np.arange(n) * DT

    def forces(u):
        st = stationary(xi1, xi2, phi, F30)
        F = np.zeros((n, 2))
        for k in range(n):
            F3 = F30 + u[k, 2]
            a, b = semi_axes(F3)
            nonsteady_step(st, F3, a, b, xi1 + u[k, 0], xi2 + u[k, 1], phi, MU, DIST, TOL,
                           100000)
            F[k] = st.out[OUT_F1], st.out[OUT_F2]
        return F

    # the unperturbed continuation (the partial-slip state still creeps at the 1e-6 level)
    F_ref = forces(np.zeros((n, 3)))

    def run(amp):
        u = np.stack([amp * 1e-5 * np.sin(2 * np.pi * 2000 * t),
                      amp * 1e-5 * np.sin(2 * np.pi * 2600 * t + 0.4),
                      amp * 50.0 * np.sin(2 * np.pi * 1400 * t + 1.0)], axis=1)
        Fn = forces(u) - F_ref
        dq = np.zeros(lin.M.shape[0])
        Fl = np.zeros((n, 2))
        for k in range(n):
            dq = lin.M @ dq + lin.N @ u[k]
            Fl[k] = lin.S @ dq
        return np.abs(Fn - Fl).max() / np.abs(Fn).max()

    e1, e2 = run(1.0), run(0.5)
    assert e1 < 3e-3
    assert e2 < 0.65 * e1 or e2 < 1e-4


def test_transfer_series_and_schur_paths_agree(case):
    """H_t from the impulse response (the fast path) equals H_t from the Schur form of M at
    points on and off the unit circle, with the derivative against a central difference."""
    _, _, _, lin = case
    for s in (1j * 2 * np.pi * 300.0, -40.0 + 1j * 2 * np.pi * 2500.0, 25.0 + 1j * 9000.0):
        assert lin._series_ok(np.exp(s * lin.dt))
        H, dH = lin.transfer_s(s)
        z = np.exp(s * lin.dt)
        k = lin.T.shape[0]
        X = np.linalg.solve(lin.T - z * np.eye(k), lin.NZ)
        H_schur = -z * (lin.SZ @ X)
        np.testing.assert_allclose(H, H_schur, rtol=1e-9, atol=1e-9 * np.abs(H_schur).max())
        h = 1e-3
        dH_fd = (lin.transfer_s(s + h)[0] - lin.transfer_s(s - h)[0]) / (2 * h)
        np.testing.assert_allclose(dH, dH_fd, rtol=1e-5, atol=1e-6 * np.abs(dH_fd).max())


def test_margins_and_memory(case):
    """Full slip: every element slips (stick margin 1); partial slip: stick elements with a
    positive margin; the recursion forgets its start (spectral radius < 1)."""
    name, _, st, lin = case
    assert 0.0 < lin.spectral_radius < 1.0
    if name == "full_slip":
        assert lin.n_slip >= 0.95 * lin.n_elements
    else:
        assert lin.n_slip < lin.n_elements and 0.0 < lin.stick_margin < 1.0


def test_pressure_derivative_against_a_difference_of_the_grid_pressure():
    """∂p_I/∂F3 of the normalised grid Hertz pressure (semi-axes ∝ F3^{1/3}) against a central
    difference of fill_hertz_pressure, on the elements inside at both forces."""
    n1, n2 = GRID.n1, GRID.n2
    X, Y = np.meshgrid((np.arange(n1) - 0.5 * (n1 - 1)) * GRID.dx,
                       (np.arange(n2) - 0.5 * (n2 - 1)) * GRID.dy, indexing="ij")

    def p(F3):
        out = np.zeros((n1, n2))
        a, b = semi_axes(F3)
        fill_hertz_pressure(n1, n2, GRID.dx, GRID.dy, a, b, F3, out)
        return out

    h = 1.0
    pp, pm, p0 = p(F30 + h), p(F30 - h), p(F30)
    inside = (pp > 0) & (pm > 0)
    fd = (pp - pm) / (2 * h)
    an = pressure_derivative(p0, p0 > 0, X, Y, A0, B0, F30)
    np.testing.assert_allclose(an[inside], fd[inside], rtol=1e-5)
