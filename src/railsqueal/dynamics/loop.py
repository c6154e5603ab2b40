"""The numba time loop of the coupled model: preallocated state, recorder, no Python per step.

Scheme (docs/theory/dynamics.md §3). Every structural subsystem (wheelset, each rail) is

    ẍ + C ẋ + K x = f_body + f_contact(x, ẋ, history)

and is advanced by the central-difference (leapfrog) scheme with the linear velocity terms
averaged (trapezoidal):

    (I + h C) v_{n+½} = (I − h C) v_{n−½} + Δt (f_n − K x_n),    x_{n+1} = x_n + Δt v_{n+½}

with h = Δt/2, i.e. v_{n+½} = P v_{n−½} − (LK) x_n + L f_body + (LΦ_cᵀ) F_c, with
P = (I + hC)⁻¹(I − hC), L = Δt (I + hC)⁻¹, LK, L f_body and L Φ_cᵀ (the contact forces
have three components per contact) precomputed, block by block: the rails' matrices are
block-diagonal by |k|; the wheelset's are block-diagonal by the order n but for the
frame-rotation terms B and ΩE (n ± 1, ∝ V/R ≤ 0.1 rad/s), which are taken explicitly with the
extrapolated velocity (still second order). Second order; for C skew (gyroscopic,
moving-frame terms) P is a Cayley transform (no numerical energy growth), for dissipative C
a contraction. The undamped stability limit is Δt·ω_max < 2 with ω_max the highest
frequency of the system including the contact stiffnesses (checked before the loop).

The contact forces f_n are evaluated once per step from x_n and the velocity at t_n predicted
by second-order extrapolation, v_n ≈ (3 v_{n−½} − v_{n−3/2})/2: Hertz from the approach
(Eq. 25–28), creepages (Eq. 29–30, spin Eq. 31 frozen) and Kalker's non-steady step with the
shift V·Δt (:func:`railsqueal.contact.kalker.nonsteady_step`), which treats the stiff creep
"damper" implicitly inside the patch. Optionally the contact is linearised about the start
(Hertz tangent; Kalker's linear creep law for the creepage increments about the start forces,
spin frozen) for the verification against the exact solution of the linear system. For quick
studies the tangential contact can be Kalker's transient FASTSIM instead
(:func:`railsqueal.contact.fastsim.fastsim_transient_kernel`, the same Hertzian patch, travel
V·Δt per step, one pass without iteration; docs/theory/dynamics.md, "FASTSIM in the loop").
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np
import scipy.sparse as sp

from railsqueal.contact.fastsim import fastsim_transient_kernel
from railsqueal.contact.kalker import (
    OUT_F1,
    OUT_F2,
    OUT_ITER,
    OUT_MZ,
    OUT_SLIPFRAC,
    nonsteady_resolve,
    nonsteady_step,
)

# indices of the per-wheel scalar parameters (cpar[side, :])
C_KH, C_DELTA, C_AA, C_AB, C_ESTAR, C_XI1, C_XI2, C_SPIN, C_MU, C_LIN_K, C_LIN_C11, \
    C_LIN_C22, C_LIN_C23, C_F1_FROZEN, C_F2_FROZEN, C_G, C_NU, C_A_MAX, C_B_MAX = range(19)
N_CPAR = 19
# recorder columns per wheel (rec[step, side, :])
R_F1, R_F2, R_F3, R_MUF3, R_FT, R_XI1, R_XI2, R_SPIN, R_SLIP, R_LOSS, R_ITER = range(11)
N_REC = 11
REC_NAMES = ("F1", "F2", "F3", "traction_bound", "tangential_force", "xi1", "xi2", "spin",
             "slip_fraction", "contact_loss", "iterations")
# energy audit columns (rec_work[step, :]; docs/theory/dynamics.md, "Energy balance"): the
# state energies at the step and the works accumulated from the start (J)
(W_E_STRUCT, W_U_HERTZ, W_U_PATCH, W_CONTACT, W_NORMAL, W_DAMP_MODAL, W_DAMP_BEDDING,
 W_CIRCULATORY, W_CONVECTIVE, W_CREEP, W_INPUT, W_FRICTION, W_ROLL) = range(13)
N_WORK = 13
WORK_NAMES = ("structure_energy", "hertz_energy", "patch_energy", "contact_work",
              "normal_contact_work", "modal_damping", "bedding_damping", "circulatory_work",
              "convective_work", "creep_work", "rolling_input", "friction_dissipation",
              "rigid_slip_work")
# contact models
MODEL_KALKER, MODEL_LINEAR, MODEL_FROZEN, MODEL_FASTSIM = 0, 1, 2, 3
# exit codes of run_chunk
OK, SOLVER_NOT_CONVERGED, GRID_TOO_SMALL, NON_FINITE = 0, 1, 2, 3


#: the wheelset's step operators: dense blocks by circumferential order n over the permuted
#: mode list ``idx`` (block b = idx[ptr[b]:ptr[b+1]], matrices flattened row-major from off[b]),
#: and the cross-order terms (B, ΩE: frame rotation, V/R ≤ 0.1 rad/s) in CSR, explicit
WheelStep = namedtuple("WheelStep", ["ptr", "idx", "off", "P", "LK", "L", "cx_ptr", "cx_col",
                                     "cx_val", "kx_ptr", "kx_col", "kx_val"])

#: the energy audit's operators: the symmetric part C_s of the velocity matrix and the
#: symmetric and skew parts K_s, K_a of the stiffness, of the wheelset (C_s in CSR, K_s and K_a
#: dense, K_a of shape (0, 0) when the stiffness is symmetric) and of one
#: rail (both rails share them) as dense |k| blocks flattened like the rail's step matrices
#: (r*, offsets of :func:`rail_step_blocks`); ``fbar`` (2, 3) the start's contact forces F1,
#: F2, F3 per wheel (contact frame); work arrays: the step's force increments ``dfc`` (2, 3),
#: K_s y and K_a y of the wheelset (nw) and the rails (2, nr), y of the wheelset (nw)
EnergyAudit = namedtuple("EnergyAudit", [
    "wc_ptr", "wc_col", "wc_val", "wks", "wka", "rc", "rks", "rka", "fbar", "dfc", "ksy_w",
    "kay_w", "ksy_r", "kay_r", "y_w"])


@numba.njit(cache=True, fastmath=True)
def _dense_apply(M, x, xbar, y, out):
    """out = M (x − x̄), with ``y`` a work array for x − x̄ (contiguous rows: vectorised)."""
    n = x.size
    for j in range(n):
        y[j] = x[j] - xbar[j]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += M[i, j] * y[j]
        out[i] = acc


@numba.njit(cache=True, fastmath=True)
def _csr_mid_quad(ptr, col, val, a, b):
    """v̄ᵀ M v̄ with v̄ = (a + b)/2, M in CSR."""
    tot = 0.0
    for i in range(ptr.size - 1):
        acc = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = col[k]
            acc += val[k] * (a[j] + b[j])
        tot += (a[i] + b[i]) * acc
    return 0.25 * tot


@numba.njit(cache=True, fastmath=True)
def _block_audit(bptr, boff, Cs, Ks, Ka, p, p_bar, vp, vp_old, ksy, kay, work):
    """Rail of dense |k| blocks: K_s y and K_a y (y = p − p̄) into ``ksy``, ``kay``; returns
    v̄ᵀ C_s v̄ and v̄ᵀ K_a y with v̄ = (vp + vp_old)/2. ``work`` (≥ 2 nr): y, v̄."""
    nr = p.size
    for i in range(nr):
        work[i] = p[i] - p_bar[i]
        work[nr + i] = 0.5 * (vp[i] + vp_old[i])
    dis = 0.0
    circ = 0.0
    for b in range(bptr.size - 1):
        i0 = bptr[b]
        n = bptr[b + 1] - i0
        o = boff[b]
        u0 = numba.uint64(i0)
        u1 = numba.uint64(nr + i0)
        for i in range(n):
            r = numba.uint64(o + i * n)
            a_s = 0.0
            a_a = 0.0
            a_c = 0.0
            for j in range(numba.uint64(n)):
                a_s += Ks[r + j] * work[u0 + j]
                a_a += Ka[r + j] * work[u0 + j]
                a_c += Cs[r + j] * work[u1 + j]
            ksy[i0 + i] = a_s
            kay[i0 + i] = a_a
            vb = work[nr + i0 + i]
            dis += vb * a_c
            circ += vb * a_a
    return dis, circ


@numba.njit(cache=True, fastmath=True)
def _wheelset_update(ws, cw, LPhi, fc, q, v, v_old, g, work):
    """v ← P v − (LK) q + L f0 + Σ_s (LΦ_sᵀ) F_s + L g, g = −(C_x v_k + K_x q) with the
    cross-order terms explicit (v_k extrapolated to t_k); P, LK, L block-diagonal by order n.
    ``work`` (3·nw): v, q, g gathered in block order, so the block products run contiguously."""
    n = q.size
    for i in range(n):
        acc = 0.0
        for k in range(numba.uint64(ws.cx_ptr[i]), numba.uint64(ws.cx_ptr[i + 1])):
            j = numba.uint64(ws.cx_col[k])
            acc += ws.cx_val[k] * (1.5 * v[j] - 0.5 * v_old[j])
        for k in range(numba.uint64(ws.kx_ptr[i]), numba.uint64(ws.kx_ptr[i + 1])):
            acc += ws.kx_val[k] * q[numba.uint64(ws.kx_col[k])]
        g[i] = -acc
    for a in range(n):
        i = numba.uint64(ws.idx[a])
        work[a] = v[i]
        work[n + a] = q[i]
        work[2 * n + a] = g[i]
    nb = ws.ptr.size - 1
    for b in range(nb):
        i0 = ws.ptr[b]
        m = ws.ptr[b + 1] - i0
        o = ws.off[b]
        for a in range(m):
            i = ws.idx[i0 + a]
            acc = cw[i]
            for s in range(2):
                acc += (LPhi[s, i, 0] * fc[s, 0] + LPhi[s, i, 1] * fc[s, 1]
                        + LPhi[s, i, 2] * fc[s, 2])
            # unsigned indices: no negative-index wrap-around test, so LLVM vectorises
            r = numba.uint64(o + a * m)
            u0 = numba.uint64(i0)
            u1 = numba.uint64(n + i0)
            u2 = numba.uint64(2 * n + i0)
            for c in range(numba.uint64(m)):
                acc += (ws.P[r + c] * work[u0 + c] - ws.LK[r + c] * work[u1 + c]
                        + ws.L[r + c] * work[u2 + c])
            v[i] = acc


@numba.njit(cache=True, fastmath=True)
def _rail_update(bptr, boff, Pf, LKf, Lth, F, p, v, work):
    """Block-diagonal v ← P v − (LK) p − (Lθᵀ) F (the rail gets −F); blocks
    [bptr[b], bptr[b+1]), matrices flattened row-major from boff[b]."""
    nb = bptr.size - 1
    for b in range(nb):
        i0 = bptr[b]
        n = bptr[b + 1] - i0
        o = boff[b]
        u0 = numba.uint64(i0)
        for i in range(n):
            acc = -(Lth[i0 + i, 0] * F[0] + Lth[i0 + i, 1] * F[1] + Lth[i0 + i, 2] * F[2])
            r = numba.uint64(o + i * n)
            for j in range(numba.uint64(n)):
                acc += Pf[r + j] * v[u0 + j] - LKf[r + j] * p[u0 + j]
            work[i] = acc
        for i in range(n):
            v[i0 + i] = work[i]


@numba.njit(cache=True)
def _dot3(M, k, x):
    """Rows of M[k] (3, n) times x: returns 3 components."""
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    for j in range(x.size):
        xj = x[j]
        a0 += M[k, 0, j] * xj
        a1 += M[k, 1, j] * xj
        a2 += M[k, 2, j] * xj
    return a0, a1, a2


@numba.njit(cache=True)
def contact_kinematics(k, phi_w, dphi_w, th_r, dth_r, spin, speed, q, vq, p, vp):
    """Wheel and rail contact-point displacement and material velocity (trajectory frame):
    w = Φ q, v_w = Φ q̇ + Ω Φ,θ q; r = θ p, v_r = θ ṗ − V θ,x p."""
    w0, w1, w2 = _dot3(phi_w, k, q)
    a0, a1, a2 = _dot3(phi_w, k, vq)
    b0, b1, b2 = _dot3(dphi_w, k, q)
    r0, r1, r2 = _dot3(th_r, k, p)
    c0, c1, c2 = _dot3(th_r, k, vp)
    d0, d1, d2 = _dot3(dth_r, k, p)
    return (w0, w1, w2, a0 + spin * b0, a1 + spin * b1, a2 + spin * b2,
            r0, r1, r2, c0 - speed * d0, c1 - speed * d1, c2 - speed * d2)


#: quasi-static residual flexibility (``dynamics.dynamic_f_max_hz``): G0, G1 (6, 6) of
#: :attr:`railsqueal.dynamics.system.CoupledSystem.residual_G0`; the start forces ``fbar``
#: (2, 3); the force increments of the last two steps ``prev``, ``prev2`` (6, state) and the
#: iterate ``it`` (6); the modal inputs ``inp`` (2, 3: δδ, ξ1, ξ2) and the solution ``sol``
#: (2, 10: F1, F2, F3, loss, sweeps, slip fraction, δ, ξ1, ξ2, δδ) of the step; ``par``: on
#: (> 0), relative tolerance of the outer iteration, its largest count; ``stats``: outer
#: iterations in total and at most (state)
Residual = namedtuple("Residual", ["G0", "G1", "fbar", "prev", "prev2", "it", "inp", "sol",
                                   "par", "stats"])


@numba.njit(cache=True)
def _solve_side(s, st, fs, model, cpar, ddelta, xi1, xi2, distance, tol, maxit, fs_table,
                fs_kind, again, sol):
    """The contact of wheel ``s`` for the inputs (approach increment, creepages): Hertz and the
    tangential model; results into sol[s]. ``again``: the step's solve repeated with other
    inputs (Kalker: :func:`nonsteady_resolve`). Returns an exit code of :func:`run_chunk`."""
    phi_sp = cpar[s, C_SPIN]
    mu = cpar[s, C_MU]
    dtot = cpar[s, C_DELTA] + ddelta
    loss = 0.0
    iters = 0.0
    slipfrac = 0.0
    if model == MODEL_LINEAR:
        F3 = cpar[s, C_KH] * cpar[s, C_DELTA] ** 1.5 + cpar[s, C_LIN_K] * ddelta
        # Kalker's linear law for the increment about the model's own start forces
        F1 = cpar[s, C_F1_FROZEN] - cpar[s, C_LIN_C11] * (xi1 - cpar[s, C_XI1])
        F2 = cpar[s, C_F2_FROZEN] - cpar[s, C_LIN_C22] * (xi2 - cpar[s, C_XI2])
    elif model == MODEL_FROZEN:
        F3 = cpar[s, C_KH] * dtot * math.sqrt(dtot) if dtot > 0.0 else 0.0
        F1 = cpar[s, C_F1_FROZEN]
        F2 = cpar[s, C_F2_FROZEN]
    elif model == MODEL_FASTSIM:
        iters = 1.0
        F3 = 0.0
        aa = 0.0
        bb = 0.0
        if dtot > 0.0:
            F3 = cpar[s, C_KH] * dtot * math.sqrt(dtot)
            sc = (F3 / cpar[s, C_ESTAR]) ** (1.0 / 3.0)
            aa = cpar[s, C_AA] * sc
            bb = cpar[s, C_AB] * sc
            if aa > cpar[s, C_A_MAX] or bb > cpar[s, C_B_MAX]:
                return GRID_TOO_SMALL
        else:
            loss = 1.0
        # separated (F3 = 0): the kernel returns no traction and clears its memory, so
        # contact restarts from a virgin patch
        F1, F2, _, slipfrac = fastsim_transient_kernel(
            fs_table, cpar[s, C_NU], cpar[s, C_G], aa, bb, xi1, xi2, phi_sp, mu, F3,
            distance, fs_kind[0], fs_kind[1], *fs)
    else:
        if dtot > 0.0:
            F3 = cpar[s, C_KH] * dtot * math.sqrt(dtot)
        else:
            F3 = 0.0
            loss = 1.0
        sc = (F3 / cpar[s, C_ESTAR]) ** (1.0 / 3.0)
        if again:
            code = nonsteady_resolve(st, F3, cpar[s, C_AA] * sc, cpar[s, C_AB] * sc, xi1, xi2,
                                     phi_sp, mu, distance, tol, maxit)
        else:
            code = nonsteady_step(st, F3, cpar[s, C_AA] * sc, cpar[s, C_AB] * sc, xi1, xi2,
                                  phi_sp, mu, distance, tol, maxit)
        F1 = st.out[OUT_F1]
        F2 = st.out[OUT_F2]
        iters = st.out[OUT_ITER]
        slipfrac = st.out[OUT_SLIPFRAC]
        if code == -1:
            return SOLVER_NOT_CONVERGED
        if code == -2:
            return GRID_TOO_SMALL
    if not (math.isfinite(F1) and math.isfinite(F2) and math.isfinite(F3)):
        return NON_FINITE
    sol[s, 0] = F1
    sol[s, 1] = F2
    sol[s, 2] = F3
    sol[s, 3] = loss
    sol[s, 4] = iters + (sol[s, 4] if again else 0.0)
    sol[s, 5] = slipfrac
    sol[s, 6] = dtot
    sol[s, 7] = xi1
    sol[s, 8] = xi2
    sol[s, 9] = ddelta
    return OK


@numba.njit(cache=True)
def _solve_with_residual(k, dt, res, st0, st1, fs0, fs1, model, cpar, distance, tol, maxit,
                         fs_table, fs_kind):
    """Both contacts with the quasi-static residual flexibility in series: the inputs
    y = y_modal + G0 dF + G1 (dF − dF_prev)/Δt depend on this step's force increments dF, so
    the contacts are solved again until dF changes by less than par[1] × the largest start
    normal force (a contraction: the residual compliance is small against the contacts').
    Starts from the linear extrapolation of the last two steps' increments."""
    scale = res.par[1] * max(abs(res.fbar[0, 2]), abs(res.fbar[1, 2]), 1.0)
    w = 2.0 if k >= 2 else 1.0
    for i in range(6):
        res.it[i] = w * res.prev[i] - (w - 1.0) * res.prev2[i]
    m = 0
    while True:
        for s in range(2):
            st = st0 if s == 0 else st1
            fs = fs0 if s == 0 else fs1
            y0 = 0.0
            y1 = 0.0
            y2 = 0.0
            for j in range(6):
                rate = (res.it[j] - res.prev[j]) / dt
                y0 += res.G0[3 * s, j] * res.it[j] + res.G1[3 * s, j] * rate
                y1 += res.G0[3 * s + 1, j] * res.it[j] + res.G1[3 * s + 1, j] * rate
                y2 += res.G0[3 * s + 2, j] * res.it[j] + res.G1[3 * s + 2, j] * rate
            code = _solve_side(s, st, fs, model, cpar, res.inp[s, 0] + y0, res.inp[s, 1] + y1,
                               res.inp[s, 2] + y2, distance, tol, maxit, fs_table, fs_kind,
                               m > 0, res.sol)
            if code != OK:
                return code
        m += 1
        change = 0.0
        for s in range(2):
            for c in range(3):
                d = res.sol[s, c] - res.fbar[s, c]
                change = max(change, abs(d - res.it[3 * s + c]))
                res.it[3 * s + c] = d
        if change <= scale:
            break
        if m >= res.par[2]:
            return SOLVER_NOT_CONVERGED
    res.stats[0] += m
    res.stats[1] = max(res.stats[1], float(m))
    for i in range(6):
        res.prev2[i] = res.prev[i]
        res.prev[i] = res.it[i]
    return OK


@numba.njit(cache=True)
def run_chunk(k0, k1, dt, speed, spin, model, tol, maxit,
              wstep, cw, LPhi, bptr, boff, Pr, LKr, Lth,
              phi_w, dphi_w, th_r, dth_r, frame, cpar, ref, st0, st1,
              q, vq, vq_old, p, vp, vp_old, fc, work_w, work_g, work_v, work_r,
              rec, rec_q, rec_q_k0, rec_rigid, rigid_map, rec_energy, fam, omega2_w, omega2_r,
              q_bar, p_bar, patch_k0, patch_every, patch_n, pq, pstat, pp, fs_table, fs_kind,
              fs0, fs1, aud, rec_work, res):
    """Advance steps k0 … k1−1 (step k records the state at t_k, then advances to t_{k+1}).

    ``fs_table``, ``fs_kind`` (pressure kind, extrapolation), ``fs0``/``fs1``: the transient
    FASTSIM states of both wheels (``FastsimTransientState.kernel_args()``), used with
    MODEL_FASTSIM only.

    ``ref[side]``: reference wheel displacement (0:3), rail displacement (3:6) and relative
    velocity (6:9) at equilibrium. Returns (exit code, step reached). Exit codes: OK,
    SOLVER_NOT_CONVERGED, GRID_TOO_SMALL, NON_FINITE (state left at the last good step).

    ``aud`` (:data:`EnergyAudit`) and ``rec_work`` (n_steps, N_WORK): the energy audit, filled
    when ``rec_work`` has rows (docs/theory/dynamics.md, "Energy balance"). ``res``
    (:data:`Residual`): the quasi-static residual flexibility, when res.par[0] > 0, and the
    step's contact inputs and solution in any case.
    """
    nw = q.size
    nr = p.shape[1]
    distance = speed * dt
    audit = rec_work.shape[0] > 0
    for k in range(k0, k1):
        u_hertz = 0.0
        u_patch = 0.0
        w_creep = 0.0
        w_input = 0.0
        w_roll = 0.0
        w_fric = 0.0
        # the contact inputs of both wheels from the dynamic modes
        for s in range(2):
            # velocities predicted at t_k (second-order extrapolation of the half steps)
            for i in range(nw):
                work_w[i] = 1.5 * vq[i] - 0.5 * vq_old[i]
            for i in range(nr):
                work_r[i] = 1.5 * vp[s, i] - 0.5 * vp_old[s, i]
            (w0, w1, w2, vw0, vw1, vw2, r0, r1, r2, vr0, vr1, vr2) = contact_kinematics(
                s, phi_w, dphi_w, th_r, dth_r, spin, speed, q, work_w, p[s], work_r[:nr])
            d0 = (r0 - ref[s, 3]) - (w0 - ref[s, 0])
            d1 = (r1 - ref[s, 4]) - (w1 - ref[s, 1])
            d2 = (r2 - ref[s, 5]) - (w2 - ref[s, 2])
            res.inp[s, 0] = d0 * frame[s, 2, 0] + d1 * frame[s, 2, 1] + d2 * frame[s, 2, 2]
            g0 = (vw0 - vr0) - ref[s, 6]
            g1 = (vw1 - vr1) - ref[s, 7]
            g2 = (vw2 - vr2) - ref[s, 8]
            res.inp[s, 1] = cpar[s, C_XI1] + (g0 * frame[s, 0, 0] + g1 * frame[s, 0, 1]
                                              + g2 * frame[s, 0, 2]) / speed
            res.inp[s, 2] = cpar[s, C_XI2] + (g0 * frame[s, 1, 0] + g1 * frame[s, 1, 1]
                                              + g2 * frame[s, 1, 2]) / speed
        if res.par[0] > 0.0:
            code = _solve_with_residual(k, dt, res, st0, st1, fs0, fs1, model, cpar,
                                        distance, tol, maxit, fs_table, fs_kind)
        else:
            code = OK
            for s in range(2):
                st = st0 if s == 0 else st1
                fs = fs0 if s == 0 else fs1
                code = _solve_side(s, st, fs, model, cpar, res.inp[s, 0], res.inp[s, 1],
                                   res.inp[s, 2], distance, tol, maxit, fs_table, fs_kind,
                                   False, res.sol)
                if code != OK:
                    break
        if code != OK:
            return code, k
        for s in range(2):
            st = st0 if s == 0 else st1
            F1 = res.sol[s, 0]
            F2 = res.sol[s, 1]
            F3 = res.sol[s, 2]
            loss = res.sol[s, 3]
            iters = res.sol[s, 4]
            slipfrac = res.sol[s, 5]
            dtot = res.sol[s, 6]
            xi1 = res.sol[s, 7]
            xi2 = res.sol[s, 8]
            ddelta = res.sol[s, 9]
            phi_sp = cpar[s, C_SPIN]
            mu = cpar[s, C_MU]
            if audit:
                xb1 = cpar[s, C_XI1]
                xb2 = cpar[s, C_XI2]
                fb1 = aud.fbar[s, 0]
                fb2 = aud.fbar[s, 1]
                aud.dfc[s, 0] = F1 - fb1
                aud.dfc[s, 1] = F2 - fb2
                aud.dfc[s, 2] = F3 - aud.fbar[s, 2]
                delta = cpar[s, C_DELTA]
                if model == MODEL_LINEAR:
                    u_hertz += 0.5 * cpar[s, C_LIN_K] * ddelta * ddelta
                else:
                    # Hertz's potential (2/5) K_H δ^(5/2) about the start, less the start
                    # force's work
                    dpos = dtot if dtot > 0.0 else 0.0
                    u_hertz += (0.4 * cpar[s, C_KH] * (dpos * dpos * math.sqrt(dpos)
                                                       - delta * delta * math.sqrt(delta))
                                - cpar[s, C_KH] * delta * math.sqrt(delta) * ddelta)
                w_creep += distance * ((F1 - fb1) * (xi1 - xb1) + (F2 - fb2) * (xi2 - xb2))
                if model == MODEL_KALKER:
                    mz = st.out[OUT_MZ]
                    dA = st.fpar[0] * st.fpar[1]
                    fr = 0.0
                    ue = 0.0
                    for i in range(st.rows[0], st.rows[1]):
                        for j in range(st.jlo[i], st.jhi[i]):
                            fr += st.q1[i, j] * st.s1[i, j] + st.q2[i, j] * st.s2[i, j]
                            ue += st.q1[i, j] * st.u1[i, j] + st.q2[i, j] * st.u2[i, j]
                    w_fric -= dA * distance * fr
                    u_patch += 0.5 * dA * ue
                    w_roll -= distance * (F1 * xi1 + F2 * xi2 + phi_sp * mz)
                    w_input -= distance * (F1 * xb1 + F2 * xb2 + fb1 * (xi1 - xb1)
                                           + fb2 * (xi2 - xb2) + phi_sp * mz)
                else:
                    w_fric = math.nan
                    u_patch = math.nan
                    w_roll = math.nan
                    w_input = math.nan
            rec[k, s, R_F1] = F1
            rec[k, s, R_F2] = F2
            rec[k, s, R_F3] = F3
            rec[k, s, R_MUF3] = mu * F3
            rec[k, s, R_FT] = math.sqrt(F1 * F1 + F2 * F2)
            rec[k, s, R_XI1] = xi1
            rec[k, s, R_XI2] = xi2
            rec[k, s, R_SPIN] = phi_sp
            rec[k, s, R_SLIP] = slipfrac
            rec[k, s, R_LOSS] = loss
            rec[k, s, R_ITER] = iters
            # force on the wheel in the trajectory frame; the rail gets the opposite
            Fx = F1 * frame[s, 0, 0] + F2 * frame[s, 1, 0] + F3 * frame[s, 2, 0]
            Fy = F1 * frame[s, 0, 1] + F2 * frame[s, 1, 1] + F3 * frame[s, 2, 1]
            Fz = F1 * frame[s, 0, 2] + F2 * frame[s, 1, 2] + F3 * frame[s, 2, 2]
            fc[s, 0] = Fx
            fc[s, 1] = Fy
            fc[s, 2] = Fz
            if patch_n > 0 and k >= patch_k0 and (k - patch_k0) % patch_every == 0:
                ip = (k - patch_k0) // patch_every
                if ip < patch_n and model == MODEL_KALKER:
                    n1s, n2s = st.q1.shape
                    for i in range(n1s):
                        for j in range(n2s):
                            pq[ip, s, 0, i, j] = st.q1[i, j]
                            pq[ip, s, 1, i, j] = st.q2[i, j]
                            pstat[ip, s, i, j] = st.status[i, j]
                            pp[ip, s, i, j] = st.p[i, j]
        # recorder: rigid-body motion, modal energies, modal coordinates
        for r in range(rec_rigid.shape[1]):
            acc = 0.0
            for i in range(nw):
                acc += rigid_map[r, i] * (q[i] - q_bar[i])
            rec_rigid[k, r] = acc
        for f in range(rec_energy.shape[1]):
            rec_energy[k, f] = 0.0
        for i in range(nw):
            vi = 1.5 * vq[i] - 0.5 * vq_old[i]  # velocity at t_k, as for the contact
            dq = q[i] - q_bar[i]
            rec_energy[k, fam[i]] += 0.5 * (vi * vi + omega2_w[i] * dq * dq)
        nfam = rec_energy.shape[1] - 2
        for s in range(2):
            e = 0.0
            for i in range(nr):
                vi = 1.5 * vp[s, i] - 0.5 * vp_old[s, i]
                dp = p[s, i] - p_bar[s, i]
                e += 0.5 * (vi * vi + omega2_r[i] * dp * dp)
            rec_energy[k, nfam + s] = e
        if k >= rec_q_k0:
            for i in range(nw):
                rec_q[k - rec_q_k0, i] = q[i]
        # structural update: v_{k+1/2} of every subsystem first, then x_{k+1}; a non-finite
        # velocity leaves the state at t_k untouched (the last good state)
        for i in range(nw):
            work_w[i] = vq[i]
        _wheelset_update(wstep, cw, LPhi, fc, q, vq, vq_old, work_g, work_v)
        for i in range(nw):
            vq_old[i] = work_w[i]
        for s in range(2):
            for i in range(nr):
                vp_old[s, i] = vp[s, i]
            _rail_update(bptr, boff, Pr, LKr, Lth[s], fc[s], p[s], vp[s], work_r)
        bad = False
        for i in range(nw):
            if not math.isfinite(vq[i]):
                bad = True
        for s in range(2):
            for i in range(nr):
                if not math.isfinite(vp[s, i]):
                    bad = True
        if bad:
            for i in range(nw):
                vq[i] = vq_old[i]
            for s in range(2):
                for i in range(nr):
                    vp[s, i] = vp_old[s, i]
            return NON_FINITE, k
        if audit:
            _audit_works(k, dt, speed, spin, aud, rec_work, q, vq, vq_old, p, vp, vp_old,
                         q_bar, p_bar, phi_w, dphi_w, th_r, dth_r, frame, bptr, boff, work_r)
        for i in range(nw):
            q[i] += dt * vq[i]
        for s in range(2):
            for i in range(nr):
                p[s, i] += dt * vp[s, i]
        if audit:
            # E_{k+1/2} = ½|v_{k+1/2}|² + ½ y_{k+1}ᵀ K_s y_k (the scheme's discrete energy)
            e = 0.0
            for i in range(nw):
                e += 0.5 * (vq[i] * vq[i] + (q[i] - q_bar[i]) * aud.ksy_w[i])
            for s in range(2):
                for i in range(nr):
                    e += 0.5 * (vp[s, i] * vp[s, i] + (p[s, i] - p_bar[s, i]) * aud.ksy_r[s, i])
            rec_work[k, W_E_STRUCT] = e
            rec_work[k, W_U_HERTZ] = u_hertz
            rec_work[k, W_U_PATCH] = u_patch
            prev = k - 1 if k > 0 else k
            z = 1.0 if k > 0 else 0.0
            rec_work[k, W_CREEP] = z * rec_work[prev, W_CREEP] + w_creep
            rec_work[k, W_INPUT] = z * rec_work[prev, W_INPUT] + w_input
            rec_work[k, W_FRICTION] = z * rec_work[prev, W_FRICTION] + w_fric
            rec_work[k, W_ROLL] = z * rec_work[prev, W_ROLL] + w_roll
    return OK, k1


@numba.njit(cache=True, fastmath=True)
def _audit_works(k, dt, speed, spin, aud, rec_work, q, vq, vq_old, p, vp, vp_old, q_bar, p_bar,
                 phi_w, dphi_w, th_r, dth_r, frame, bptr, boff, work_r):
    """The step's structural works (x at t_k, v at k ± ½, v̄ their mean), accumulated into
    rec_work[k]: contact work dFᵀ(Φ v̄ − θ v̄_r) Δt and its normal part, the dissipation
    Δt v̄ᵀ C_s v̄ of the wheelset and the rails, the circulatory work Δt v̄ᵀ K_a y and the
    convective work of the tangential force increments; K_s y_k into aud.ksy_* for the energy."""
    nw = q.size
    nr = p.shape[1]
    _dense_apply(aud.wks, q, q_bar, aud.y_w, aud.ksy_w)
    d_modal = dt * _csr_mid_quad(aud.wc_ptr, aud.wc_col, aud.wc_val, vq, vq_old)
    w_circ = 0.0
    if aud.wka.shape[0] > 0:
        _dense_apply(aud.wka, q, q_bar, aud.y_w, aud.kay_w)
        for i in range(nw):
            w_circ += 0.5 * (vq[i] + vq_old[i]) * aud.kay_w[i]
    d_bed = 0.0
    for s in range(2):
        dis, circ = _block_audit(bptr, boff, aud.rc, aud.rks, aud.rka, p[s], p_bar[s], vp[s],
                                 vp_old[s], aud.ksy_r[s], aud.kay_r[s], work_r)
        d_bed += dt * dis
        w_circ += circ
    w_circ *= dt
    w_c = 0.0
    w_n = 0.0
    w_conv = 0.0
    for s in range(2):
        # relative modal velocity Φ v̄ − θ v̄_r and the convective velocity Ω Φ,θ y + V θ,x y_r
        u0 = 0.0
        u1 = 0.0
        u2 = 0.0
        c0 = 0.0
        c1 = 0.0
        c2 = 0.0
        for i in range(nw):
            vb = 0.5 * (vq[i] + vq_old[i])
            y = q[i] - q_bar[i]
            u0 += phi_w[s, 0, i] * vb
            u1 += phi_w[s, 1, i] * vb
            u2 += phi_w[s, 2, i] * vb
            c0 += spin * dphi_w[s, 0, i] * y
            c1 += spin * dphi_w[s, 1, i] * y
            c2 += spin * dphi_w[s, 2, i] * y
        for i in range(nr):
            vb = 0.5 * (vp[s, i] + vp_old[s, i])
            y = p[s, i] - p_bar[s, i]
            u0 -= th_r[s, 0, i] * vb
            u1 -= th_r[s, 1, i] * vb
            u2 -= th_r[s, 2, i] * vb
            c0 += speed * dth_r[s, 0, i] * y
            c1 += speed * dth_r[s, 1, i] * y
            c2 += speed * dth_r[s, 2, i] * y
        a = (aud.dfc[s, 0] * frame[s, 0, 0] + aud.dfc[s, 1] * frame[s, 1, 0]
             + aud.dfc[s, 2] * frame[s, 2, 0])
        b = (aud.dfc[s, 0] * frame[s, 0, 1] + aud.dfc[s, 1] * frame[s, 1, 1]
             + aud.dfc[s, 2] * frame[s, 2, 1])
        c = (aud.dfc[s, 0] * frame[s, 0, 2] + aud.dfc[s, 1] * frame[s, 1, 2]
             + aud.dfc[s, 2] * frame[s, 2, 2])
        w_c += a * u0 + b * u1 + c * u2
        w_n += aud.dfc[s, 2] * (frame[s, 2, 0] * u0 + frame[s, 2, 1] * u1 + frame[s, 2, 2] * u2)
        at = a - aud.dfc[s, 2] * frame[s, 2, 0]
        bt = b - aud.dfc[s, 2] * frame[s, 2, 1]
        ct = c - aud.dfc[s, 2] * frame[s, 2, 2]
        w_conv += at * c0 + bt * c1 + ct * c2
    prev = k - 1 if k > 0 else k
    z = 1.0 if k > 0 else 0.0
    rec_work[k, W_CONTACT] = z * rec_work[prev, W_CONTACT] + dt * w_c
    rec_work[k, W_NORMAL] = z * rec_work[prev, W_NORMAL] + dt * w_n
    rec_work[k, W_DAMP_MODAL] = z * rec_work[prev, W_DAMP_MODAL] + d_modal
    rec_work[k, W_DAMP_BEDDING] = z * rec_work[prev, W_DAMP_BEDDING] + d_bed
    rec_work[k, W_CIRCULATORY] = z * rec_work[prev, W_CIRCULATORY] + w_circ
    rec_work[k, W_CONVECTIVE] = z * rec_work[prev, W_CONVECTIVE] + dt * w_conv


@numba.njit(cache=True)
def structural_only(nsteps, dt, wstep, cw, LPhi, bptr, boff, Pr, LKr, Lth, q, vq, vq_old, p, vp,
                    fc, work_w, work_g, work_v, work_r):
    """The structural part of the loop alone (for the per-step cost split)."""
    for _ in range(nsteps):
        for i in range(q.size):
            work_w[i] = vq[i]
        _wheelset_update(wstep, cw, LPhi, fc, q, vq, vq_old, work_g, work_v)
        for i in range(q.size):
            vq_old[i] = work_w[i]
            q[i] += dt * vq[i]
        for s in range(2):
            _rail_update(bptr, boff, Pr, LKr, Lth[s], fc[s], p[s], vp[s], work_r)
            for i in range(p.shape[1]):
                p[s, i] += dt * vp[s, i]


@numba.njit(cache=True)
def audit_only(nsteps, dt, speed, spin, aud, rec_work, q, vq, vq_old, p, vp, vp_old, q_bar,
               p_bar, phi_w, dphi_w, th_r, dth_r, frame, bptr, boff, work_r):
    """The energy audit's structural part alone (for the per-step cost split; ``rec_work``
    of two rows, written at row 1)."""
    for _ in range(nsteps):
        _audit_works(1, dt, speed, spin, aud, rec_work, q, vq, vq_old, p, vp, vp_old, q_bar,
                     p_bar, phi_w, dphi_w, th_r, dth_r, frame, bptr, boff, work_r)


def step_matrices(C: np.ndarray, K: np.ndarray, dt: float):
    """P = (I + hC)⁻¹(I − hC), L = Δt (I + hC)⁻¹ and LK = L K (dense), h = Δt/2."""
    n = C.shape[0]
    I = np.eye(n)
    Minv = np.linalg.inv(I + 0.5 * dt * C)
    L = dt * Minv
    return Minv @ (I - 0.5 * dt * C), L, L @ K


def rail_step_blocks(C_r, K_r, block_ptr, dt: float):
    """Flattened per-block (P, L, LK) of the rail (block-diagonal by |k|) and the offsets."""
    C = C_r.tocsr()
    K = K_r.tocsr()
    P_list, L_list, K_list, offs = [], [], [], [0]
    for b in range(block_ptr.size - 1):
        sl = slice(int(block_ptr[b]), int(block_ptr[b + 1]))
        Cb = C[sl, sl].toarray()
        Kb = K[sl, sl].toarray()
        Pb, Lb, Kb = step_matrices(Cb, Kb, dt)  # Kb: L K of the block
        P_list.append(Pb.ravel())
        L_list.append(Lb.ravel())
        K_list.append(Kb.ravel())
        offs.append(offs[-1] + Pb.size)
    # the blocks must be the whole matrix (block-diagonal by |k|)
    blk = np.repeat(np.arange(block_ptr.size - 1), np.diff(block_ptr))
    for M in (C.tocoo(), K.tocoo()):
        off = blk[M.row] != blk[M.col]
        if np.any(M.data[off] != 0.0):
            raise ValueError("rail modal matrices are not block-diagonal by |k| (block_ptr)")
    return (np.concatenate(P_list), np.concatenate(L_list), np.concatenate(K_list),
            np.asarray(offs, dtype=np.int64))


def wheelset_step(C: np.ndarray, K: np.ndarray, order_n: np.ndarray, dt: float):
    """(WheelStep, L as a dense matrix) for the wheelset: the parts of C and K within one
    circumferential order n implicit (blocks), the cross-order parts (B and ΩE of Eq. 2, which
    couple n with n ± 1 and scale with the yaw rate V/R) explicit."""
    order_n = np.asarray(order_n)
    same = order_n[:, None] == order_n[None, :]
    idx = np.argsort(order_n, kind="stable").astype(np.int64)
    counts = np.bincount(order_n)
    ptr = np.concatenate([[0], np.cumsum(counts[counts > 0])]).astype(np.int64)
    P_l, LK_l, L_l, off = [], [], [], [0]
    L_full = np.zeros_like(C)
    for b in range(ptr.size - 1):
        sel = idx[ptr[b]:ptr[b + 1]]
        Pb, Lb, LKb = step_matrices(C[np.ix_(sel, sel)], K[np.ix_(sel, sel)], dt)
        P_l.append(Pb.ravel())
        LK_l.append(LKb.ravel())
        L_l.append(Lb.ravel())
        off.append(off[-1] + Pb.size)
        L_full[np.ix_(sel, sel)] = Lb
    cx = sp.csr_matrix(np.where(same, 0.0, C))
    kx = sp.csr_matrix(np.where(same, 0.0, K))
    ws = WheelStep(ptr=ptr, idx=idx, off=np.asarray(off, dtype=np.int64),
                   P=np.concatenate(P_l), LK=np.concatenate(LK_l), L=np.concatenate(L_l),
                   cx_ptr=cx.indptr.astype(np.int64), cx_col=cx.indices.astype(np.int64),
                   cx_val=cx.data.astype(float), kx_ptr=kx.indptr.astype(np.int64),
                   kx_col=kx.indices.astype(np.int64), kx_val=kx.data.astype(float))
    return ws, L_full
