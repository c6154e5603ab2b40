"""Run one time-domain simulation: assemble, start from the equilibrium, integrate in chunks.

:func:`prepare` builds everything before the loop (assembly, tangential start-up, equilibrium,
stability check, preallocated state and recorders); :func:`run` advances it chunk by chunk
(progress line per chunk, checkpoint every ``checkpoint_interval_s`` of simulated time through
a callback) and :func:`datasets` turns the recorded arrays into the artifact's datasets.
Checkpoint/resume: :func:`state_arrays` / :func:`restore_state` give and take every array of
the run (modal coordinates and velocities, every array of both tangential states, recorders
and the step reached), so a resumed run continues bit for bit.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from railsqueal.contact import kalker
from railsqueal.contact.creep_coefficients import creep_coefficients
from railsqueal.contact.kalker import make_state
from railsqueal.dynamics import loop as L
from railsqueal.dynamics.equilibrium import (
    fastsim_states,
    solve_equilibrium,
    start_fastsim,
    start_tangential,
)
from railsqueal.dynamics.system import WHEEL_FAMILIES, CoupledSystem

__all__ = ["Run", "prepare", "run", "datasets", "state_arrays", "restore_state",
           "stability_frequency", "SimulationError"]

_MODELS = {"kalker": L.MODEL_KALKER, "linear": L.MODEL_LINEAR, "frozen": L.MODEL_FROZEN,
           "fastsim": L.MODEL_FASTSIM}


class SimulationError(RuntimeError):
    """The run stopped (solver failure, non-finite state); the last good state is kept."""


@dataclass
class Run:
    system: CoupledSystem
    options: dict
    dt: float
    n_steps: int
    model: int
    eq: object
    arrays: dict  #: every array the loop reads or writes (state, recorders, matrices)
    states: list  #: the two KalkerState namedtuples
    fastsim: list = field(default_factory=list)  #: the two FastsimTransientState (fastsim model)
    step: int = 0
    cost: dict = field(default_factory=dict)


def _rigid_map(system: CoupledSystem) -> np.ndarray:
    """(6, nw): rigid-body motion (x, y, z of the centre; roll, yaw; spin angle) per unit
    modal coordinate, from the journal shapes (centre = their mean, rotations from their
    difference over the journal distance) and the spin mode's rotation."""
    ab = system.axlebox_phi  # [inner (+Y), outer (−Y)], XYZ, mode
    jc = 1.0
    M = np.zeros((6, system.nw))
    M[0:3] = 0.5 * (ab[0] + ab[1])
    d = ab[0] - ab[1]  # u(+jc) − u(−jc) = ω × (0, 2jc, 0) = 2jc (−ω_z, 0, ω_x)
    M[3] = d[2] / (2.0 * jc)
    M[4] = -d[0] / (2.0 * jc)
    M[:, ~system.rigid] = 0.0
    M[5, system.spin_mode] = system.spin_per_q
    return M


def stability_frequency(system: CoupledSystem) -> float:
    """Upper bound of the highest angular frequency of the undamped coupled system (rad/s).

    λ_max(A + Σ k_i d_i d_iᵀ) ≤ λ_max(A) + Σ k_i |d_i|² with A the symmetric part of the
    structural stiffness (wheelset dense, rail blocks) and the contact springs: the Hertz
    tangent 1.5 K_H δ̄^½ along x3 and the patch's tangential stiffness 8 G c/(3 (2 − ν))·…
    (Mindlin, c = √(ab)) along x1 and x2, d_i the contact-point direction row [−Φ_c; θ_c].
    """
    Kw = 0.5 * (system.K_w + system.K_w.T)
    lam = float(np.linalg.eigvalsh(Kw)[-1])
    Kr = system.K_r.tocsr()
    lam_r = 0.0
    bp = system.block_ptr
    for b in range(bp.size - 1):
        sl = slice(int(bp[b]), int(bp[b + 1]))
        kb = Kr[sl, sl].toarray()
        lam_r = max(lam_r, float(np.linalg.eigvalsh(0.5 * (kb + kb.T))[-1]))
    extra = 0.0
    for c in system.contacts:
        kn = 1.5 * c.K_H * math.sqrt(c.delta_bar)
        sc = (c.F3_bar / system.E_star) ** (1.0 / 3.0)
        cab = math.sqrt(c.alpha_a * c.alpha_b) * sc
        kt = 8.0 * system.G * cab / (2.0 - system.nu)
        for i, k in ((2, kn), (0, kt), (1, kt)):
            x = c.frame[i]
            dw = x @ c.phi_w
            dr = x @ c.theta_r
            extra += k * (dw @ dw + dr @ dr)
    return math.sqrt(max(lam, lam_r) + extra)


def _linear_creep(system, c):
    """Kalker's linear creep law at the quasi-static patch: (G ab C11, G ab C22, G (ab)^1.5 C23)."""
    sc = (c.F3_bar / system.E_star) ** (1.0 / 3.0)
    a, b = c.alpha_a * sc, c.alpha_b * sc
    c11, c22, c23 = creep_coefficients(a / b, system.nu, extrapolate="asymptotic")
    ab = a * b
    return system.G * ab * c11, system.G * ab * c22, system.G * ab**1.5 * c23


def prepare(system: CoupledSystem, *, dt: float, duration: float, options: dict,
            axle_load: float) -> Run:
    """Everything before the loop; raises ValueError for inputs the run cannot take."""
    model_name = options.get("contact_model", "kalker")
    if model_name not in _MODELS:
        raise ValueError(f"dynamics.contact_model: value {model_name!r}; expected one of "
                         f"{sorted(_MODELS)}")
    _check_residual_model(system, model_name)
    n_steps = int(round(duration / dt))
    if n_steps < 1:
        raise ValueError(f"discretisation.duration_s = {duration} with time_step_s = {dt}: "
                         "expected at least one step")
    w_max = stability_frequency(system)
    limit = float(options.get("stability_limit", 1.8))
    if dt * w_max > limit:
        raise ValueError(
            f"discretisation.time_step_s = {dt:g} s: the central-difference scheme needs "
            f"dt·ω_max ≤ {limit} and the coupled system with the contact stiffnesses reaches "
            f"ω_max = {w_max:.4g} rad/s ({w_max / (2 * math.pi):.0f} Hz): use "
            f"time_step_s ≤ {limit / w_max:.3g} s")
    if model_name == "fastsim":
        fastsim, forces, steps = start_fastsim(system, dt)
        states = [make_state(c.grid, system.G, system.nu) for c in system.contacts]  # unused
    else:
        states, forces, steps = start_tangential(
            system, dt, *_solver_settings(options),
            iteration=str(options.get("tangential_iteration", "auto")))
        fastsim = None
    eq = solve_equilibrium(system, forces, axle_load=axle_load,
                           max_correction_fraction=float(
                               options.get("max_axlebox_correction_fraction", 0.01)))
    eq.tangential_steps = steps
    run = build_run(system, dt=dt, duration=duration, options=options, eq=eq, states=states,
                    omega_max=w_max, fastsim=fastsim)
    apply_start_impulse(run, float(options.get("start_impulse_n_s", 0.0)),
                        options.get("start_impulse_wheel", "inner"),
                        options.get("start_impulse_direction", "lateral"))
    return run


def apply_start_impulse(run: Run, impulse: float, wheel: str, direction: str) -> None:
    """An impulse J on the wheel at t = 0 at one contact along one contact axis: the wheelset's
    modal velocities jump by Φ_cᵀ J x_i (unit modal masses). Both half-step velocities take
    the jump (an impulse just before t = 0)."""
    run.options["start_impulse"] = (impulse, wheel, direction)
    if impulse == 0.0:
        return
    axis = {"longitudinal": 0, "lateral": 1, "normal": 2}[direction]
    c = next(c for c in run.system.contacts if c.side == wheel)
    dv = c.phi_w.T @ (impulse * c.frame[axis])
    run.arrays["vq"] += dv
    run.arrays["vq_old"] += dv
    # the energy audit's start: E_{-1/2} = ½|v_{-1/2}|² (the positions are at equilibrium) and
    # the Hertz energy at t_{-1} = −Δt, where the approach was Δt n·Φ v_{-1/2} (rails at rest)
    cp = run.arrays["cpar"]
    u_m1 = 0.0
    for s, cs in enumerate(run.system.contacts):
        dd = run.dt * float(cs.frame[2] @ (cs.phi_w @ dv))
        u_m1 += hertz_perturbation_energy(cp[s, L.C_KH], cp[s, L.C_DELTA], dd, cp[s, L.C_LIN_K]
                                          if run.model == L.MODEL_LINEAR else None)
    e = run.options["energy_start"]
    run.options["energy_start"] = (0.5 * float(dv @ dv), e[1], u_m1)


def hertz_perturbation_energy(K_H: float, delta_bar: float, ddelta: float,
                              k_linear: float | None = None) -> float:
    """Hertz's potential (2/5) K_H δ^(5/2) at δ = δ̄ + Δδ less its value and the start force's
    work at δ̄ (the loop's ``hertz_energy``); ½ k Δδ² for the linearised contact."""
    if k_linear is not None:
        return 0.5 * k_linear * ddelta**2
    d = max(delta_bar + ddelta, 0.0)
    return 0.4 * K_H * (d**2.5 - delta_bar**2.5) - K_H * delta_bar**1.5 * ddelta


def _solver_settings(options) -> tuple[float, int]:
    return (float(options.get("tangential_tolerance", 1e-5)),
            int(options.get("tangential_max_sweeps", 5000)))


def _check_residual_model(system: CoupledSystem, model_name: str) -> bool:
    """Whether modes are taken quasi-statically; refused with a single-pass contact model."""
    on = bool(np.any(system.residual_G0) or np.any(system.residual_G1))
    if on and _MODELS[model_name] not in (L.MODEL_KALKER, L.MODEL_LINEAR):
        raise ValueError(f"dynamics.dynamic_f_max_hz with dynamics.contact_model = "
                         f"{model_name!r}: the quasi-static residual flexibility needs the "
                         "contact solved again within a step; expected 'kalker' or 'linear'")
    return on


def build_run(system: CoupledSystem, *, dt: float, duration: float, options: dict, eq,
              states, omega_max: float = float("nan"), fastsim=None) -> Run:
    """Step matrices, state and recorders of a run from a given start (``eq``, ``states``;
    ``fastsim``: the FASTSIM states of the fastsim model, virgin ones otherwise)."""
    model_name = options.get("contact_model", "kalker")
    model = _MODELS[model_name]
    tol, maxit = _solver_settings(options)
    n_steps = int(round(duration / dt))
    forces = eq.contact_forces
    nw, nr = system.nw, system.nr
    wstep, Lw = L.wheelset_step(system.C_w, system.K_w, system.order_w, dt)
    Pr, Lr, LKr, boff = L.rail_step_blocks(system.C_r, system.K_r, system.block_ptr, dt)
    # L θ_cᵀ per rail (block-diagonal L applied to the three contact columns)
    Lth = np.zeros((2, nr, 3))
    bp = system.block_ptr
    for b in range(bp.size - 1):
        i0, i1 = int(bp[b]), int(bp[b + 1])
        nb = i1 - i0
        Lb = Lr[boff[b]:boff[b] + nb * nb].reshape(nb, nb)
        for s, c in enumerate(system.contacts):
            Lth[s, i0:i1] = Lb @ c.theta_r[:, i0:i1].T
    maxb = int(np.max(np.diff(system.block_ptr)))
    cpar = np.zeros((2, L.N_CPAR))
    for s, c in enumerate(system.contacts):
        cpar[s, L.C_KH] = c.K_H
        cpar[s, L.C_DELTA] = c.delta_bar
        cpar[s, L.C_AA] = c.alpha_a
        cpar[s, L.C_AB] = c.alpha_b
        cpar[s, L.C_ESTAR] = system.E_star
        cpar[s, L.C_XI1:L.C_SPIN + 1] = c.xi_bar
        cpar[s, L.C_MU] = c.friction
        cpar[s, L.C_LIN_K] = 1.5 * c.K_H * math.sqrt(c.delta_bar)
        cpar[s, L.C_LIN_C11:L.C_LIN_C23 + 1] = _linear_creep(system, c)
        cpar[s, L.C_F1_FROZEN] = forces[s, 0]
        cpar[s, L.C_F2_FROZEN] = forces[s, 1]
        cpar[s, L.C_G] = system.G
        cpar[s, L.C_NU] = system.nu
        cpar[s, L.C_A_MAX] = 0.5 * c.grid.n1 * c.grid.dx  # FASTSIM: the patch must fit
        cpar[s, L.C_B_MAX] = 0.5 * c.grid.n2 * c.grid.dy
    modal_window = float(options.get("modal_window_s", 0.05))
    n_q = min(n_steps, max(1, int(round(modal_window / dt))))
    patch_window = float(options.get("patch_window_s", 0.005))
    patch_every = int(options.get("patch_every_steps", 2))
    n_patch_steps = min(n_steps, int(round(patch_window / dt)))
    patch_n = n_patch_steps // patch_every if model == L.MODEL_KALKER else 0
    n1 = max(c.grid.n1 for c in system.contacts)
    n2 = max(c.grid.n2 for c in system.contacts)
    # both patches in one recorder array, each in the leading corner of the larger grid
    arr = dict(
        wstep=wstep, cw=Lw @ eq.f0_w,
        LPhi=np.stack([Lw @ c.phi_w.T for c in system.contacts]),
        bptr=system.block_ptr.copy(), boff=boff, Pr=Pr, LKr=LKr, Lth=Lth,
        phi_w=np.stack([c.phi_w for c in system.contacts]),
        dphi_w=np.stack([c.dphi_w for c in system.contacts]),
        th_r=np.stack([c.theta_r for c in system.contacts]),
        dth_r=np.stack([c.dtheta_r for c in system.contacts]),
        frame=np.stack([c.frame for c in system.contacts]), cpar=cpar, ref=eq.ref.copy(),
        q=eq.q_bar.copy(), vq=np.zeros(nw), vq_old=np.zeros(nw), p=eq.p_bar.copy(),
        vp=np.zeros((2, nr)), vp_old=np.zeros((2, nr)), fc=np.zeros((2, 3)),
        work_w=np.zeros(nw), work_g=np.zeros(nw), work_v=np.zeros(3 * nw),
        work_r=np.zeros(max(2 * nr, 2 * maxb)),
        rec=np.zeros((n_steps, 2, L.N_REC)), rec_q=np.zeros((n_q, nw)),
        rec_rigid=np.zeros((n_steps, 6)), rigid_map=_rigid_map(system),
        rec_energy=np.zeros((n_steps, len(WHEEL_FAMILIES) + 2)),
        fam=system.family_w.astype(np.int64), omega2_w=system.omega2_w.copy(),
        omega2_r=system.omega2_r.copy(), q_bar=eq.q_bar.copy(), p_bar=eq.p_bar.copy(),
        pq=np.zeros((max(patch_n, 1), 2, 2, n1, n2)),
        pstat=np.zeros((max(patch_n, 1), 2, n1, n2), dtype=np.int8),
        pp=np.zeros((max(patch_n, 1), 2, n1, n2)),
    )
    audit_on = bool(options.get("energy_audit", True))
    # the tangential states' elastic energy ½ ∫ q·u dA at the start (after their start-up)
    u_patch0 = sum(0.5 * c.grid.dx * c.grid.dy * float(np.sum(st.q1 * st.u1 + st.q2 * st.u2))
                   for c, st in zip(system.contacts, states, strict=True))
    arr["aud"] = energy_audit_operators(system, forces)
    arr["rec_work"] = np.zeros((n_steps if audit_on else 0, L.N_WORK))
    residual_on = _check_residual_model(system, model_name)
    for key in ("res_prev", "res_prev2"):
        arr[key] = np.zeros(6)
    arr["res_stats"] = np.zeros(2)
    arr["res"] = L.Residual(
        G0=np.ascontiguousarray(system.residual_G0, dtype=float),
        G1=np.ascontiguousarray(system.residual_G1, dtype=float),
        fbar=np.asarray(forces, dtype=float).copy(), prev=arr["res_prev"],
        prev2=arr["res_prev2"], it=np.zeros(6), inp=np.zeros((2, 3)), sol=np.zeros((2, 10)),
        par=np.array([1.0 if residual_on else 0.0,
                      float(options.get("residual_tolerance", 1e-9)),
                      float(options.get("residual_max_iterations", 50))]),
        stats=arr["res_stats"])
    opts = dict(options, contact_model=model_name, tol=tol, maxit=maxit,
                rec_q_k0=n_steps - n_q, patch_k0=n_steps - patch_n * patch_every,
                patch_every=patch_every, patch_n=patch_n, omega_max=omega_max,
                energy_start=(0.0, u_patch0 if model == L.MODEL_KALKER else float("nan"), 0.0))
    if fastsim is None:
        fastsim = fastsim_states(system)
    arr["fs_table"] = fastsim[0].table
    arr["fs_kind"] = np.array([fastsim[0].pressure_kind, fastsim[0].extrapolate], dtype=np.int64)
    return Run(system=system, options=opts, dt=dt, n_steps=n_steps, model=model, eq=eq,
               arrays=arr, states=list(states), fastsim=list(fastsim))


def _csr_parts(M) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR triplet (int64 pointers and columns, float values) of M without explicit zeros."""
    M = sp.csr_matrix(M)
    M.eliminate_zeros()
    return M.indptr.astype(np.int64), M.indices.astype(np.int64), M.data.astype(float)


def energy_audit_operators(system: CoupledSystem, forces: np.ndarray) -> L.EnergyAudit:
    """The energy audit's operators: the symmetric part of the velocity matrices (the
    dissipative part; the skew part, gyroscopic and moving-frame, does no work) and the
    symmetric (potential) and skew (circulatory) parts of the stiffness matrices of the
    wheelset (C_s in CSR, K_s and K_a dense) and the rails (dense |k| blocks), with the
    start's contact forces ``forces`` (2, 3)."""
    Cw, Kw = np.asarray(system.C_w, dtype=float), np.asarray(system.K_w, dtype=float)
    parts = list(_csr_parts(0.5 * (Cw + Cw.T)))
    Ka = 0.5 * (Kw - Kw.T)
    parts += [np.ascontiguousarray(0.5 * (Kw + Kw.T)),
              np.ascontiguousarray(Ka) if np.any(Ka != 0.0) else np.zeros((0, 0))]
    Cr, Kr = system.C_r.tocsr(), system.K_r.tocsr()
    bp = system.block_ptr
    blocks = ([], [], [])
    for b in range(bp.size - 1):
        sl = slice(int(bp[b]), int(bp[b + 1]))
        Cb, Kb = Cr[sl, sl].toarray(), Kr[sl, sl].toarray()
        parts_b = (0.5 * (Cb + Cb.T), 0.5 * (Kb + Kb.T), 0.5 * (Kb - Kb.T))
        for lst, M in zip(blocks, parts_b, strict=True):
            lst.append(M.ravel())
    nw, nr = system.nw, system.nr
    return L.EnergyAudit(*parts, *(np.concatenate(lst) for lst in blocks),
                         fbar=np.asarray(forces, dtype=float).copy(), dfc=np.zeros((2, 3)),
                         ksy_w=np.zeros(nw), kay_w=np.zeros(nw), ksy_r=np.zeros((2, nr)),
                         kay_r=np.zeros((2, nr)), y_w=np.zeros(nw))


def _chunk(run: Run, k1: int) -> tuple[int, int]:
    a, s = run.arrays, run.system
    o = run.options
    return L.run_chunk(
        run.step, k1, run.dt, s.speed, s.spin, run.model, o["tol"], o["maxit"],
        a["wstep"], a["cw"], a["LPhi"], a["bptr"], a["boff"], a["Pr"], a["LKr"],
        a["Lth"], a["phi_w"], a["dphi_w"], a["th_r"], a["dth_r"], a["frame"], a["cpar"],
        a["ref"], run.states[0], run.states[1],
        a["q"], a["vq"], a["vq_old"], a["p"], a["vp"], a["vp_old"], a["fc"],
        a["work_w"], a["work_g"], a["work_v"], a["work_r"],
        a["rec"], a["rec_q"], o["rec_q_k0"], a["rec_rigid"], a["rigid_map"], a["rec_energy"],
        a["fam"], a["omega2_w"], a["omega2_r"], a["q_bar"], a["p_bar"],
        o["patch_k0"], o["patch_every"], o["patch_n"], a["pq"], a["pstat"], a["pp"],
        a["fs_table"], a["fs_kind"], run.fastsim[0].kernel_args(),
        run.fastsim[1].kernel_args(), a["aud"], a["rec_work"], a["res"])


def run(run: Run, *, checkpoint=None, log=None) -> Run:
    """Advance to the end (or raise SimulationError after saving the last good state).

    Progress (:mod:`railsqueal.progress`, on ``log``, default ``sys.stderr``): a line per
    chunk of ``progress_interval_s`` simulated seconds with the time reached, the rate, the
    ETA and the chunk's largest number of tangential solver sweeps (a bar on a terminal).
    """
    from railsqueal.progress import Progress

    o = run.options
    chunk = max(1, int(round(float(o.get("progress_interval_s", 0.01)) / run.dt)))
    every = max(1, int(round(float(o.get("checkpoint_interval_s", 0.05)) / run.dt)))
    _chunk(run, run.step)  # zero steps: compiles (or loads) the kernel outside the timing
    cpu0, wall0 = time.process_time(), time.perf_counter()
    cpu_prev = run.cost.get("cpu_s", 0.0)
    wall_prev = run.cost.get("wall_s", 0.0)
    next_ckpt = (run.step // every + 1) * every
    bar = Progress(f"simulate {run.system.sim_id}: time loop", run.n_steps, "steps",
                   stream=sys.stderr if log is None else log, every_update=True,
                   initial=run.step)
    while run.step < run.n_steps:
        k1 = min(run.n_steps, run.step + chunk, next_ckpt)
        t_start = time.perf_counter()
        code, k = _chunk(run, k1)
        run.cost["cpu_s"] = cpu_prev + time.process_time() - cpu0
        run.cost["wall_s"] = wall_prev + time.perf_counter() - wall0
        if code != L.OK:
            run.step = k
            bar.close(f"stopped at step {k}")
            if checkpoint is not None:
                checkpoint(run)
            what = {L.SOLVER_NOT_CONVERGED: "the tangential solver did not converge",
                    L.GRID_TOO_SMALL: "the contact patch outgrew its grid "
                                      "(dynamics.grid_margin)",
                    L.NON_FINITE: "the state became non-finite (diverging response)"}[code]
            raise SimulationError(f"simulation {run.system.sim_id!r} stopped at step {k} "
                                  f"(t = {k * run.dt * 1e3:.3f} ms): {what}; the last good "
                                  "state is in the checkpoint")
        steps = k1 - run.step
        sweeps = int(run.arrays["rec"][run.step:k1, :, L.R_ITER].max()) if steps else 0
        run.step = k1
        rate = steps / max(time.perf_counter() - t_start, 1e-9)
        bar.update(steps, f"t = {run.step * run.dt * 1e3:.3f} ms, {rate:.0f} steps/s, "
                          f"max {sweeps} solver sweeps")
        if run.step >= next_ckpt:
            # (advanced without a callback too: else the next chunk would end here again)
            if checkpoint is not None and run.step < run.n_steps:
                checkpoint(run)
            next_ckpt += every
    bar.close()
    return run


def structural_cost_per_step(run: Run, nsteps: int = 2000) -> float:
    """CPU seconds per step of the structural part alone (on copies of the state)."""
    a = run.arrays
    q, vq, vq_old = a["q"].copy(), a["vq"].copy(), a["vq_old"].copy()
    p, vp = a["p"].copy(), a["vp"].copy()
    args = (run.dt, a["wstep"], a["cw"], a["LPhi"], a["bptr"], a["boff"], a["Pr"],
            a["LKr"], a["Lth"], q, vq, vq_old, p, vp, a["fc"].copy(), a["work_w"].copy(),
            a["work_g"].copy(), a["work_v"].copy(), a["work_r"].copy())
    L.structural_only(10, *args)
    t0 = time.process_time()
    L.structural_only(nsteps, *args)
    return (time.process_time() - t0) / nsteps


#: the energy audit's datasets (docs/theory/dynamics.md, "Energy balance"); energies at the
#: step, works accumulated over the steps so far
WORK_DESCRIPTIONS = {
    "structure_energy": "E_{k+1/2} = |v_{k+1/2}|^2/2 + y_{k+1}.K_s y_k/2 of wheelset and both "
                        "rails about the equilibrium (y = x - x_bar; the scheme's discrete "
                        "energy)",
    "hertz_energy": "Hertz potential (2/5) K_H delta^(5/2) of both wheels about the start, less "
                    "the start force's work, at t_k",
    "patch_energy": "elastic energy of the tangential deformation, sum over both patches of "
                    "q.u dA / 2 (u = A q), at t_k (NaN unless contact_model is kalker)",
    "contact_work": "work of the contact force increments F - F_bar on the structure, "
                    "sum dt dF.(Phi v_bar - theta v_bar_rail), accumulated",
    "normal_contact_work": "its normal part (dF3 along x3), accumulated",
    "modal_damping": "wheelset dissipation dt v_bar.C_s v_bar (C_s: symmetric part of the "
                     "velocity matrix), accumulated",
    "bedding_damping": "the rails' dissipation dt v_bar.C_s v_bar (bedding), accumulated",
    "circulatory_work": "dt v_bar.K_a y (K_a: skew part of the stiffness), accumulated",
    "convective_work": "dt (dF1 x1 + dF2 x2).(Omega Phi_theta y + V theta_x y_rail): the "
                       "tangential force increments on the convective velocity, accumulated",
    "creep_work": "V dt (dF1 dxi1 + dF2 dxi2): the force increments on the creepage "
                  "increments, accumulated",
    "rolling_input": "-V dt (F.xi_bar + F_bar.dxi + phi Mz): the rolling's work on both patches "
                     "less creep_work, accumulated (NaN unless kalker)",
    "friction_dissipation": "-dA sum q.s over both patches per step (s: slip distance), "
                            "accumulated (NaN unless kalker)",
    "rigid_slip_work": "-V dt (F1 xi1 + F2 xi2 + phi Mz), both patches, accumulated "
                       "(NaN unless kalker)",
}

def audit_cost_per_step(run: Run, nsteps: int = 2000) -> float:
    """CPU seconds per step of the energy audit's structural part (0 when it is off)."""
    a = run.arrays
    if a["rec_work"].shape[0] == 0:
        return 0.0
    s = run.system
    aud = a["aud"]
    aud = aud._replace(**{f: getattr(aud, f).copy() for f in ("dfc", "ksy_w", "kay_w",
                                                                 "ksy_r", "kay_r", "y_w")})
    args = (run.dt, s.speed, s.spin, aud, np.zeros((2, L.N_WORK)), a["q"], a["vq"],
            a["vq_old"], a["p"], a["vp"], a["vp_old"], a["q_bar"], a["p_bar"], a["phi_w"],
            a["dphi_w"], a["th_r"], a["dth_r"], a["frame"], a["bptr"], a["boff"],
            a["work_r"].copy())
    L.audit_only(10, *args)
    t0 = time.process_time()
    L.audit_only(nsteps, *args)
    return (time.process_time() - t0) / nsteps


#: arrays of a FastsimTransientState that carry its memory and outputs (checkpointed)
FASTSIM_STATE = ("p_old", "xr_old", "in_old", "aj_old", "pressure", "xr", "weight", "traction",
                 "slip", "status", "row_p", "row_x", "row_in", "work")

#: arrays of the run state saved in a checkpoint (besides both tangential states)
STATE_KEYS = ("q", "vq", "vq_old", "p", "vp", "vp_old", "fc", "rec", "rec_q", "rec_rigid",
              "rec_energy", "rec_work", "pq", "pstat", "pp", "res_prev", "res_prev2",
              "res_stats")


def state_arrays(run: Run) -> dict:
    """Every array needed to resume: run state, recorders, both KalkerStates, the step."""
    out = {k: run.arrays[k] for k in STATE_KEYS}
    for s, st in enumerate(run.states):
        for name in st._fields:
            out[f"kalker{s}/{name}"] = getattr(st, name)
    for s, fs in enumerate(run.fastsim):
        for name in FASTSIM_STATE:
            out[f"fastsim{s}/{name}"] = getattr(fs, name)
    out["step"] = np.array(run.step, dtype=np.int64)
    out["cost_cpu_s"] = np.array(run.cost.get("cpu_s", 0.0))
    out["cost_wall_s"] = np.array(run.cost.get("wall_s", 0.0))
    return out


def restore_state(run: Run, saved: dict) -> None:
    """Inverse of :func:`state_arrays` (in place, so numba sees the same buffers)."""
    for k in STATE_KEYS:
        run.arrays[k][...] = saved[k]
    for s, st in enumerate(run.states):
        for name in st._fields:
            getattr(st, name)[...] = saved[f"kalker{s}/{name}"]
    for s, fs in enumerate(run.fastsim):
        for name in FASTSIM_STATE:
            getattr(fs, name)[...] = saved[f"fastsim{s}/{name}"]
    run.step = int(saved["step"])
    run.cost["cpu_s"] = float(saved["cost_cpu_s"])
    run.cost["wall_s"] = float(saved["cost_wall_s"])


def datasets(run: Run) -> dict:
    """The artifact's datasets {name: (array, units, description)}."""
    s, a, eq = run.system, run.arrays, run.eq
    n = run.n_steps
    t = np.arange(n) * run.dt
    out = {"time_s": (t, "s", "time of each recorded step (every step, no decimation)")}
    units = {"F1": "N", "F2": "N", "F3": "N", "traction_bound": "N", "tangential_force": "N",
             "xi1": "1", "xi2": "1", "spin": "1/m", "slip_fraction": "1",
             "contact_loss": "1", "iterations": "1"}
    desc = {"F1": "longitudinal contact force on the wheel, contact frame x1",
            "F2": "lateral contact force on the wheel, contact frame x2 (the paper's Fig. 5/7)",
            "F3": "normal contact force, Hertz incremental (Eq. 25-28)",
            "traction_bound": "mu F3", "tangential_force": "|F_t| = sqrt(F1^2 + F2^2)",
            "xi1": "longitudinal creepage (Eq. 29)", "xi2": "lateral creepage (Eq. 30)",
            "spin": "spin creepage, held at its quasi-static value (Eq. 31)",
            "slip_fraction": "fraction of the contact elements in slip",
            "contact_loss": "1 while the wheel is separated from the rail",
            "iterations": "iterations of the tangential solve: Gauss-Seidel sweeps, or "
                          "influence products of the Newton-CG iteration where it is taken "
                          "(dynamics.tangential_iteration; summed over the step's solves "
                          "with dynamics.dynamic_f_max_hz)"}
    for si, c in enumerate(s.contacts):
        for j, name in enumerate(L.REC_NAMES):
            out[f"{c.side}/{name}"] = (a["rec"][:, si, j].copy(), units[name], desc[name])
        st = run.states[si]
        out[f"{c.side}/fft_products"] = (np.array(st.fftpar[kalker.FFT_COUNT]), "1",
                                         "influence products of the tangential solves made by "
                                         "FFT (the size rule of contact/kalker.py)")
        out[f"{c.side}/newton_cg_fallbacks"] = (
            np.array(st.cgpar[kalker.CG_FALLBACKS]), "1",
            "tangential steps whose Newton-CG iteration fell back to Gauss-Seidel sweeps")
        out[f"{c.side}/contact_frame"] = (c.frame, "1", "rows x1, x2, x3 (trajectory frame)")
        out[f"{c.side}/wheel_contact_s"] = (np.array(c.wheel_s), "m", "wheel profile s")
        out[f"{c.side}/wheel_contact_theta"] = (np.array(c.wheel_theta), "rad",
                                                "angle of the contact on the wheel (0: bottom)")
        out[f"{c.side}/rail_contact_section_yz"] = (np.array(c.rail_section_yz), "m",
                                                    "contact in the rail section (y_s, z_s)")
        out[f"{c.side}/rail_contact_inset"] = (np.array(c.rail_inset), "m",
                                               "distance the rail contact point was moved into "
                                               "the section mesh (curved-boundary tolerance)")
        out[f"{c.side}/hertz_constant"] = (np.array(c.K_H), "N/m^1.5", "K_H of Eq. (26)")
        out[f"{c.side}/approach_bar"] = (np.array(c.delta_bar), "m", "quasi-static approach")
        out[f"{c.side}/creepage_bar"] = (c.xi_bar, "1, 1, 1/m", "quasi-static xi1, xi2, spin")
        out[f"{c.side}/force_start"] = (eq.contact_forces[si], "N",
                                        "F1, F2, F3 of this model at t = 0")
        out[f"{c.side}/force_curving"] = (c.curving_forces, "N",
                                          "F1, F2, F3 of the curving state (steady law)")
        g = c.grid
        out[f"patch/{c.side}/x1"] = (np.asarray(g.x1), "m", "element centres along x1")
        out[f"patch/{c.side}/x2"] = (np.asarray(g.x2), "m", "element centres along x2")
        if run.options["patch_n"] > 0:
            sl = (slice(None), si, slice(0, g.n1), slice(0, g.n2))
            out[f"patch/{c.side}/traction"] = (
                np.stack([a["pq"][:, si, 0, :g.n1, :g.n2], a["pq"][:, si, 1, :g.n1, :g.n2]],
                         axis=1), "Pa", "tangential traction q1, q2 on the wheel [snap, 2, x1, x2]")
            out[f"patch/{c.side}/status"] = (a["pstat"][sl], "1",
                                             "0 outside, 1 adhesion, 2 slip")
            out[f"patch/{c.side}/pressure"] = (a["pp"][sl], "Pa", "Hertzian pressure")
    if run.options["patch_n"] > 0:
        k0, ev, npch = run.options["patch_k0"], run.options["patch_every"], run.options["patch_n"]
        out["patch/time_s"] = ((k0 + ev * np.arange(npch)) * run.dt, "s", "snapshot times")
    out["wheelset/rigid_motion"] = (a["rec_rigid"], "m, m, m, rad, rad, rad",
                                    "rigid-body motion from the start: x, y, z, roll, yaw, spin")
    out["energy/modal"] = (a["rec_energy"], "J/kg-modal",
                           "modal energy 0.5(v^2 + w^2 dq^2) about the start, families: "
                           + ", ".join(WHEEL_FAMILIES) + ", rail inner, rail outer")
    if a["rec_work"].shape[0]:
        for j, name in enumerate(L.WORK_NAMES):
            out[f"energy/{name}"] = (a["rec_work"][:, j].copy(), "J", WORK_DESCRIPTIONS[name])
        e0, up0, uh0 = run.options["energy_start"]
        out["energy/structure_energy_start"] = (np.array(e0), "J",
                                                "structure_energy before the first step")
        out["energy/patch_energy_start"] = (np.array(up0), "J",
                                            "patch_energy of the tangential start-up state")
        out["energy/hertz_energy_before_start"] = (np.array(uh0), "J",
                                                   "hertz_energy at t = -dt")
        n_qs = int(s.info.get("n_quasi_static_wheelset", 0)
                   + s.info.get("n_quasi_static_rail", 0))
        out["energy/quasi_static_modes"] = (
            np.array(n_qs), "1", "modes taken quasi-statically (dynamics.dynamic_f_max_hz): "
            "their series compliance is not in the contact ledgers, which energy_balance then "
            "leaves open (NaN)")
    k0 = run.options["rec_q_k0"]
    out["modal/time_s"] = (t[k0:], "s", "times of the recorded wheelset modal coordinates")
    out["modal/wheelset_q"] = (a["rec_q"], "kg^0.5 m", "wheelset modal coordinates")
    n_basis = s.nw + int(s.info.get("n_quasi_static_wheelset", 0))
    out["modal/wheelset_mode_index"] = (
        np.asarray(s.info.get("dynamic_wheelset_modes", np.arange(s.nw)), dtype=np.int64), "1",
        "index of each column of wheelset_q in the modes artifact's basis (the others are "
        "taken quasi-statically, dynamics.dynamic_f_max_hz)")
    out["modal/wheelset_modes_in_basis"] = (np.array(n_basis, dtype=np.int64), "1",
                                            "number of modes of the modes artifact's basis")
    out["equilibrium/q_bar"] = (eq.q_bar, "kg^0.5 m", "wheelset static deflection at t = 0")
    out["equilibrium/axlebox_force"] = (eq.axlebox_force, "N",
                                        "corrected axlebox forces [inner, outer] x XYZ")
    out["equilibrium/axlebox_correction"] = (eq.axlebox_correction, "N",
                                             "minimum-norm correction of the axlebox forces")
    out["equilibrium/unmodelled_mass_force"] = (
        eq.unmodelled_mass_force, "N", "per journal: weight and centrifugal force of the "
        "vehicle's wheelset mass not in the FE body (axleboxes, bearings)")
    out["equilibrium/axle_torque"] = (np.array(eq.axle_torque), "N m",
                                      "constant torque about the axle closing the spin row")
    out["equilibrium/rigid_residual_before"] = (eq.rigid_residual_before, "N kg^-0.5",
                                                "rigid-row residual before the correction")
    out["equilibrium/tangential_startup_steps"] = (eq.tangential_steps, "1",
                                                   "frozen-input steps to stationary traction")
    out["equilibrium/fe_mass"] = (np.array(s.mass_fe), "kg", "FE wheelset mass")
    J, wheel, direction = run.options.get("start_impulse", (0.0, "inner", "lateral"))
    out["equilibrium/start_impulse"] = (np.array(J), "N s",
                                        f"impulse on the {wheel} wheel at t = 0 along its "
                                        f"{direction} contact axis (0: none)")
    return out
