"""The state at t = 0: tangential states, static deflections and the axlebox correction.

At t = 0 the total generalised force must vanish (DESIGN.md §5, issue 11 item 4):

* each tangential state is started by :func:`railsqueal.contact.kalker.nonsteady_step` at
  frozen quasi-static inputs until stationary (the model's own creep forces, not the curving
  stage's steady ones, which differ by 0.1–0.6 %);
* the flexible wheelset modes take their static deflection K_ff q̄_f = f_f under the body
  loads (α + Ωβ + Ω²γ, gravity in the canted frame), the axlebox forces and the model's contact
  forces; the rails theirs, (diag ω² − V C̃_W − V² M̂) p̄ = θᵀF_rail (the static operator of the
  moving frame);
* the six rigid-body rows of Eq. (2) have no stiffness: they are load conditions. They are
  evaluated with the FE wheelset's own mass; the difference to the curving vehicle's wheelset
  mass (axleboxes, bearings and other unsprung parts the FE body does not contain) rides on
  the journals, so its weight and centrifugal force are added there. The remaining residual is
  cancelled by the minimum-norm correction of the six axlebox force components (least squares);
  the spin row, which no force at the axle can reach, by a constant axle torque (a drive or
  brake torque of the free axle). Both are recorded, and the run is refused if the force
  correction exceeds ``max_correction_fraction`` (1 %) of the axle load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from railsqueal.contact.kalker import (
    CG_ALWAYS,
    CG_AUTO,
    CG_MODE,
    CG_NEVER,
    OUT_F1,
    OUT_F2,
    make_state,
    nonsteady_step,
)

__all__ = ["Equilibrium", "start_tangential", "solve_equilibrium", "contact_force_vector"]


@dataclass
class Equilibrium:
    q_bar: np.ndarray  #: wheelset modal coordinates at t = 0
    p_bar: np.ndarray  #: (2, nr) rail modal coordinates [inner, outer]
    f0_w: np.ndarray  #: constant generalised load of the wheelset (body + axlebox + torque)
    contact_forces: np.ndarray  #: (2, 3) F1, F2, F3 of the model at t = 0
    axlebox_force: np.ndarray  #: (2, 3) corrected axlebox forces [inner, outer] × XYZ
    axlebox_correction: np.ndarray  #: (2, 3) the minimum-norm correction, N
    unmodelled_mass_force: np.ndarray  #: (3,) per journal, N
    axle_torque: float  #: constant torque about the axle added to the spin row, N m
    rigid_residual_before: np.ndarray  #: (nrigid,) generalised residual before correction
    rigid_residual_after: np.ndarray
    ref: np.ndarray  #: (2, 9) w̄, r̄, v̄_rel per side
    tangential_steps: np.ndarray  #: (2,) start-up steps of each tangential state


def contact_force_vector(frame: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Force on the wheel in trajectory components from (F1, F2, F3) in the contact frame."""
    return np.asarray(frame).T @ np.asarray(F)


def _until_stationary(system, dt: float, step, what: str, max_steps: int, rtol: float):
    """Step each contact at its frozen quasi-static inputs until stationary: the force change
    over one step below ``rtol``·F3 after the particles have crossed the grid twice.
    ``step(s, c, a, b, distance)`` advances contact s by one step and returns (F1, F2).
    Returns (forces (2, 3), steps (2,))."""
    forces, steps = np.zeros((2, 3)), np.zeros(2, dtype=np.int64)
    distance = system.speed * dt
    for s, c in enumerate(system.contacts):
        sc = (c.F3_bar / system.E_star) ** (1.0 / 3.0)
        a, b = c.alpha_a * sc, c.alpha_b * sc
        n_min = int(np.ceil(2.0 * c.grid.n1 * c.grid.dx / distance))
        prev = np.array([np.inf, np.inf])
        for k in range(max_steps):
            F = np.array(step(s, c, a, b, distance))
            if k >= n_min and np.max(np.abs(F - prev)) <= rtol * c.F3_bar:
                break
            prev = F
        else:
            raise RuntimeError(f"simulation {system.sim_id!r}, {c.side} wheel: {what} "
                               f"state not stationary after {max_steps} steps")
        forces[s] = (F[0], F[1], c.F3_bar)
        steps[s] = k + 1
    return forces, steps


#: dynamics.tangential_iteration → KalkerState.cgpar[CG_MODE] (contact/kalker.py)
TANGENTIAL_ITERATIONS = {"auto": CG_AUTO, "gauss_seidel": CG_NEVER, "newton_cg": CG_ALWAYS}


def start_tangential(system, dt: float, tol: float, maxit: int, *, max_steps: int = 20000,
                     rtol: float = 1e-10, iteration: str = "auto"):
    """Kalker states at frozen quasi-static inputs, stepped until stationary
    (:func:`_until_stationary`). ``iteration`` (dynamics.tangential_iteration): the fast
    step's iteration, chosen by the patch size (auto) or forced (gauss_seidel, newton_cg).
    Returns (states, forces (2, 3), steps (2,))."""
    if iteration not in TANGENTIAL_ITERATIONS:
        raise ValueError(f"dynamics.tangential_iteration = {iteration!r}: expected one of "
                         f"{sorted(TANGENTIAL_ITERATIONS)}")
    states = [make_state(c.grid, system.G, system.nu) for c in system.contacts]
    for st in states:
        st.cgpar[CG_MODE] = TANGENTIAL_ITERATIONS[iteration]

    def step(s, c, a, b, distance):
        st = states[s]
        code = nonsteady_step(st, c.F3_bar, a, b, c.xi_bar[0], c.xi_bar[1], c.xi_bar[2],
                              c.friction, distance, tol, maxit)
        if code < 0:
            raise RuntimeError(f"simulation {system.sim_id!r}, {c.side} wheel: the "
                               f"tangential start-up failed (solver code {code}: "
                               f"{'grid too small' if code == -2 else 'not converged'})")
        return st.out[OUT_F1], st.out[OUT_F2]

    forces, steps = _until_stationary(system, dt, step, "tangential", max_steps, rtol)
    return states, forces, steps


def fastsim_states(system) -> list:
    """Transient FASTSIM states (``FastsimTransientState``, parabolic traction bound, Kalker
    1982) on the element centres of each contact's grid, virgin."""
    from railsqueal.contact.fastsim import FastsimTransientState

    return [FastsimTransientState.create(c.grid.x1, c.grid.x2, system.G, system.nu)
            for c in system.contacts]


def start_fastsim(system, dt: float, *, max_steps: int = 20000, rtol: float = 1e-10):
    """Transient FASTSIM at frozen quasi-static inputs, stepped until stationary (the same
    criterion as :func:`start_tangential`). Returns (states, forces (2, 3), steps (2,))."""
    from railsqueal.contact.fastsim import fastsim_transient_kernel

    states = fastsim_states(system)

    def step(s, c, a, b, distance):
        fs = states[s]
        F1, F2, _, _ = fastsim_transient_kernel(
            fs.table, system.nu, system.G, a, b, c.xi_bar[0], c.xi_bar[1], c.xi_bar[2],
            c.friction, c.F3_bar, distance, fs.pressure_kind, fs.extrapolate,
            *fs.kernel_args())
        return F1, F2

    forces, steps = _until_stationary(system, dt, step, "FASTSIM", max_steps, rtol)
    return states, forces, steps


def _rigid_rows(system) -> np.ndarray:
    return np.nonzero(system.rigid)[0]


def solve_equilibrium(system, contact_forces: np.ndarray, *, axle_load: float,
                      max_correction_fraction: float = 0.01) -> Equilibrium:
    """Static state and constant loads so that the generalised force vanishes at t = 0."""
    nw = system.nw
    fw = system.f_body_w.copy()  # constant loads and, for the residual, the contact forces
    q_c = np.zeros(nw)
    # unmodelled unsprung mass on the journals
    dm = system.mass_vehicle - system.mass_fe
    f_unmod = 0.5 * dm * system.body_force_per_mass
    boxes = system.axlebox_force.copy()
    Fc = np.zeros((2, 3))
    for s, c in enumerate(system.contacts):
        Fc[s] = contact_force_vector(c.frame, contact_forces[s])
        q_c += c.phi_w.T @ Fc[s]

    def box_load(bx):
        out = np.zeros(nw)
        for i in range(2):
            out += system.axlebox_phi[i].T @ (bx[i] + f_unmod)
        return out

    rig = _rigid_rows(system)
    res0 = (fw + q_c + box_load(boxes))[rig]
    # minimum-norm correction of the 6 axlebox components: Φ_rᵀ ΔF = −res
    Phi = np.concatenate([system.axlebox_phi[0][:, rig], system.axlebox_phi[1][:, rig]]).T
    dF, *_ = np.linalg.lstsq(Phi, -res0, rcond=1e-10)
    dF = dF.reshape(2, 3)
    boxes_c = boxes + dF
    f0 = fw + box_load(boxes_c)  # the constant load of the time loop
    # spin row: no axle force reaches it -> constant axle torque T (recorded); the spin
    # mode's generalised force per unit torque is its rotation per unit coordinate
    j = system.spin_mode
    torque = -(f0[j] + q_c[j]) / system.spin_per_q
    f0[j] = -q_c[j]
    res_after = (f0 + q_c)[rig]
    if np.max(np.abs(dF)) > max_correction_fraction * axle_load:
        raise ValueError(
            f"simulation {system.sim_id!r}: the equilibrium needs an axlebox force correction "
            f"of {np.max(np.abs(dF)) / 1e3:.2f} kN, more than "
            f"{max_correction_fraction * 100:.1f} % of the axle load {axle_load / 1e3:.1f} kN "
            "(dynamics.max_axlebox_correction_fraction): the curving state and this model's "
            "contact forces do not agree")
    # flexible static deflection
    flex = ~system.rigid
    q_bar = np.zeros(nw)
    Kff = system.K_w[np.ix_(flex, flex)]
    q_bar[flex] = np.linalg.solve(Kff, (f0 + q_c)[flex])
    # rails
    p_bar = np.zeros((2, system.nr))
    K_r = system.K_r.tocsc()
    lu = spla.splu(K_r)
    for s, c in enumerate(system.contacts):
        p_bar[s] = lu.solve(-(c.theta_r.T @ Fc[s]))
    ref = np.zeros((2, 9))
    for s, c in enumerate(system.contacts):
        ref[s, 0:3] = c.phi_w @ q_bar
        ref[s, 3:6] = c.theta_r @ p_bar[s]
        ref[s, 6:9] = system.spin * (c.dphi_w @ q_bar) + system.speed * (c.dtheta_r @ p_bar[s])
    return Equilibrium(q_bar=q_bar, p_bar=p_bar, f0_w=f0, contact_forces=contact_forces.copy(),
                       axlebox_force=boxes_c, axlebox_correction=dF,
                       unmodelled_mass_force=f_unmod, axle_torque=float(torque),
                       rigid_residual_before=res0, rigid_residual_after=res_after, ref=ref,
                       tangential_steps=np.zeros(2, dtype=np.int64))
