"""Coupling of wheelset, rails and contacts, checked in the frequency domain.

The time loop (railsqueal.dynamics.loop) couples the wheelset and the two rails through the two
contacts step by step. Here the same coupling is rebuilt independently of the loop from the
receptances of the uncoupled subsystems at the contact points and the contact's linear law
(docs/theory/dynamics_coupling_check.md): for the impulse response of the contact forces

    (I + Λ G(z)) F(z) = −Λ γ(z) J,        z = e^{(σ + iω)Δt},

with G the 6 × 6 matrix of wheel and rail receptances (both contacts, three components each,
coupled through the wheelset, the rails separate) including the creep-velocity operator and the
convective terms ΩΦ,θ and −Vθ,x, Λ the contact law (Hertz tangent k_n along x3; Kalker's linear
creep coefficients c11/V, c22/V along x1, x2) and γ the free wheel's kinematic response to the
impulse. It is compared with the FFT of the recorded forces of a loop run.

The system is modified (copies, :func:`_damped_restrained`) so that the comparison is well
posed: modal damping ≥ 1e-2 on every wheelset and rail mode, and the six rigid-body modes of the
wheelset restrained by a (2π·20 Hz)² spring with 10 % damping. Without the restraint the free
rigid-body modes (spin, longitudinal and yaw have no stiffness in the frozen model) drift
neutrally and their response never decays; with the light damping of the artifact (ζ down to
1e-4) the wheel modes ring for seconds. With both, the response decays within the record, so
its discrete Fourier transform is the z-transform of the whole response and not of a truncated
one (checked: the last 10 % of the record is below 1e-7 of the peak).

Time discretisation: the prediction uses the scheme's own discrete receptances (the known
discrete-time correction, not a smaller step): the central-difference scheme with averaged
velocity terms is exactly (z − 2 + z⁻¹)/Δt² x + C (z − z⁻¹)/(2Δt) x + K x = f in the z-domain,
and the contact velocity, extrapolated as (3 v_{n−½} − v_{n−3/2})/2, is (3 − 4z⁻¹ + z⁻²)/(2Δt) x.
The impulse is a one-step force pulse J/Δt in step 0 from the rest state (x_n = 0 for n ≤ 0),
for which the z-transform of the recorded sequence is exact — no start-up error, unlike an
initial velocity set at v_{−½}. The continuous receptances (s = iω) differ from the discrete ones
by (ωΔt)²/24 in frequency, which near a resonance of damping ζ shifts the magnitude by about
(ωΔt)²/(24ζ): measured up to 6 % at 1–3 kHz for Δt = 10 µs (0.3 % at 2.5 µs, second order);
the tests print that difference too.

Exponential window: the record (0.25 s) is multiplied by e^{−σt}, σ = 40 1/s, and the prediction
is taken at the same complex point s = σ + iω; exact, and it lets a short record converge.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse as sp

from railsqueal.dynamics import loop as L
from railsqueal.dynamics import simulate as dsim

ZETA_MIN = 1e-2  #: modal damping floor, wheelset and rail
F_RESTRAIN_HZ = 20.0  #: restraint frequency of the six rigid-body modes
ZETA_RESTRAIN = 0.1  #: damping of the restraint
BAND_HZ = (100.0, 5000.0)
TOLERANCE = 0.01  #: relative magnitude error away from anti-resonances (the issue's criterion)
#: the agreement achieved (guards terms below 1 %, e.g. the rail's −Vθ,x at 4.5e-4): frozen
#: Hertz is nonlinear (residual ∝ J, 9e-5 at 1e-3 N s), the linear model exact to round-off
TIGHT = {"frozen": 1e-3, "linear": 1e-5}
NOTCH_FACTOR = 10.0  #: anti-resonance rule: |P(f)| < envelope / NOTCH_FACTOR is excluded
NOTCH_WINDOW = 0.1  #: envelope = max |P| over [f/(1+w), f(1+w)]
DT = 1e-5  #: the test configuration's time step
DURATION_S = 0.25  #: record length (4 Hz bins)
SIGMA = 40.0  #: exponential window e^{−σt}, 1/s (the prediction is taken at s = σ + iω)
N_RAIL_BLOCKS = 8  #: rail truncated to its first |k| blocks (runtime; same basis both ways)


# ----------------------------------------------------------------------------- the system


def _damped_restrained(system, zeta_min=ZETA_MIN, f_restrain=F_RESTRAIN_HZ,
                       zeta_restrain=ZETA_RESTRAIN):
    """A copy with modal damping ≥ ``zeta_min`` everywhere and the rigid modes restrained.

    Wheelset: the diagonal of C_w (2ζω; the gyroscopic ΩA and the yaw-rate term B are skew and
    have none) is raised to 2 ζ_min ω on every flexible mode; the six rigid modes get
    ω_r² = (2π f_restrain)² on the diagonal of K_w and 2 ζ_r ω_r on that of C_w. Rails: 2 ζ_min ω
    added to the diagonal of C_r on top of the bedding (diagonal: the |k| block structure is
    kept).
    """
    w = np.sqrt(np.maximum(system.omega2_w, 0.0))
    C_w = system.C_w.copy()
    K_w = system.K_w.copy()
    d = np.diag(C_w).copy()
    flex = ~system.rigid
    add = np.where(flex, np.maximum(2.0 * zeta_min * w - d, 0.0), 0.0)
    wr = 2.0 * math.pi * f_restrain
    add[system.rigid] += 2.0 * zeta_restrain * wr
    C_w[np.diag_indices_from(C_w)] += add
    K_w[np.diag_indices_from(K_w)] += np.where(system.rigid, wr * wr, 0.0)
    w_r = np.sqrt(system.omega2_r)
    C_r = (system.C_r + sp.diags(2.0 * zeta_min * w_r)).tocsr()
    return dataclasses.replace(system, C_w=C_w, K_w=K_w, C_r=C_r)


# ----------------------------------------------------------------------------- the loop


def _impulse_run(system, opts, axle_load, *, model, direction, J, dt, duration, side=0):
    """Record the contact forces after an impulse J (N s) on the wheel at contact ``side``
    along its contact-frame axis ``direction`` (0: x1, 1: x2, 2: x3): a force pulse J/Δt in
    step 0 from the equilibrium at rest. Returns (ΔF (n, 2, 3) in the contact frames, run)."""
    o = dict(opts, contact_model=model, patch_window_s=0.0, modal_window_s=dt)
    run = dsim.prepare(system, dt=dt, duration=duration, options=o, axle_load=axle_load)
    c = system.contacts[side]
    # the loop adds L f0 (``cw``) to v_{½}; the pulse Φ_cᵀ x_j J/Δt enters as L Φ_cᵀ (``LPhi``)
    cw = run.arrays["cw"].copy()
    run.arrays["cw"][:] = cw + run.arrays["LPhi"][side] @ c.frame[direction] * (J / dt)
    code, k = dsim._chunk(run, 1)
    assert code == L.OK
    run.arrays["cw"][:] = cw
    run.step = 1
    code, k = dsim._chunk(run, run.n_steps)
    assert code == L.OK, (code, k)
    rec = run.arrays["rec"][:, :, [L.R_F1, L.R_F2, L.R_F3]]
    return rec - rec[0], run


# ----------------------------------------------------------------------------- receptances


def _operators(z, dt):
    """Acceleration, damping-velocity and contact-velocity operators of the scheme at z
    (dt = None: the continuous ones, z taken as s = σ + iω)."""
    if dt is None:
        return z * z, z, z
    zi = 1.0 / z
    return ((z - 2.0 + zi) / dt**2, (z - zi) / (2.0 * dt),
            (3.0 - 4.0 * zi + zi * zi) / (2.0 * dt))


class _Resolvent:
    """(a(λ) I + b(λ) C + K)⁻¹ for many λ by one eigen-decomposition.

    Continuous: λ = s, Q(s) = s² I + s C + K. Discrete: λ = z and z·Z_d(z) = z² M2 + z M1 + M0
    with M2 = I/Δt² + C/(2Δt), M1 = K − 2I/Δt², M0 = I/Δt² − C/(2Δt), so Z_d⁻¹ = z Q(z)⁻¹.
    Q(λ)⁻¹ = [I 0](λ − A)⁻¹[0; M2⁻¹] with the companion matrix A = V diag(λ_k) V⁻¹.
    """

    def __init__(self, C, K, dt):
        n = K.shape[0]
        eye = np.eye(n)
        if dt is None:
            M2, M1, M0 = eye, C, K
        else:
            M2, M1, M0 = eye / dt**2 + C / (2.0 * dt), K - 2.0 * eye / dt**2, \
                eye / dt**2 - C / (2.0 * dt)
        M2i = np.linalg.inv(M2)
        A = np.block([[np.zeros((n, n)), eye], [-M2i @ M0, -M2i @ M1]])
        self.lam, vec = np.linalg.eig(A)
        self.top = vec[:n]
        self.right = np.linalg.solve(vec, np.vstack([np.zeros((n, n)), M2i]))
        self.discrete = dt is not None
        self.C, self.K, self.dt = C, K, dt

    def bilinear(self, lam, left, right):
        """left·Z(λ)⁻¹·rightᵀ for every λ, shape (nλ, m, p)."""
        lt = left @ self.top
        rt = self.right @ right.T
        g = 1.0 / (lam[:, None] - self.lam[None, :])
        if self.discrete:
            g = g * lam[:, None]
        return np.einsum("mk,fk,kp->fmp", lt, g, rt, optimize=True)

    def check(self, lam, left, right):
        """Largest relative difference to a direct solve at the given λ (self-test)."""
        a, b, _ = _operators(lam, self.dt)
        got = self.bilinear(lam, left, right)
        n = self.K.shape[0]
        err = 0.0
        for i in range(lam.size):
            Z = a[i] * np.eye(n) + b[i] * self.C + self.K
            ref = left @ np.linalg.solve(Z, right.T)
            err = max(err, np.abs(got[i] - ref).max() / np.abs(ref).max())
        return err


def receptances(system, freq_hz, dt, sigma=0.0, check=False):
    """Receptances at the two contacts in their contact frames at s = σ + iω, ω = 2π f
    (the scheme's discrete ones at z = e^{sΔt} for step dt, the continuous ones for dt = None).

    Returns a dict with, per frequency (first axis):
      Yw  (nf, 2, 3, 2, 3): wheel displacement at contact s (frame s) per force at t (frame t)
      Ywt (nf, 2, 3, 2, 3): the same for Φ,θ (Ω Ywt F is the convective velocity)
      Yr  (nf, 2, 3, 3):    rail displacement at contact s per force on the rail (frame s)
      Yrx (nf, 2, 3, 3):    the same for θ,x
      c: the contact-velocity operator (s in continuous time)
      check: largest relative error of the eigen-expansion against direct solves
    """
    s_ = sigma + 2j * np.pi * np.asarray(freq_hz, dtype=float)
    lam = np.exp(s_ * dt) if dt is not None else s_
    _, _, cv = _operators(lam, dt)
    nf = lam.size
    cs = system.contacts
    U = np.concatenate([c.frame @ c.phi_w for c in cs])  # (6, nw) displacement and force map
    Ut = np.concatenate([c.frame @ c.dphi_w for c in cs])
    rw = _Resolvent(system.C_w, system.K_w, dt)
    Yw = rw.bilinear(lam, U, U).reshape(nf, 2, 3, 2, 3)
    Ywt = rw.bilinear(lam, Ut, U).reshape(nf, 2, 3, 2, 3)
    err = rw.check(lam[:: max(1, nf // 7)], np.vstack([U, Ut]), U) if check else 0.0
    Yr = np.zeros((nf, 2, 3, 3), dtype=complex)
    Yrx = np.zeros((nf, 2, 3, 3), dtype=complex)
    Cr, Kr = system.C_r.tocsr(), system.K_r.tocsr()
    bp = system.block_ptr
    for k in range(bp.size - 1):
        sl = slice(int(bp[k]), int(bp[k + 1]))
        rb = _Resolvent(Cr[sl, sl].toarray(), Kr[sl, sl].toarray(), dt)
        for s, c in enumerate(cs):
            V = c.frame @ c.theta_r[:, sl]
            Vx = c.frame @ c.dtheta_r[:, sl]
            Yr[:, s] += rb.bilinear(lam, V, V)
            Yrx[:, s] += rb.bilinear(lam, Vx, V)
            if check and k < 3:
                err = max(err, rb.check(lam[:: max(1, nf // 7)], np.vstack([V, Vx]), V))
    return dict(Yw=Yw, Ywt=Ywt, Yr=Yr, Yrx=Yrx, c=cv, check=err)


def contact_law(system, cpar, model):
    """Λ (2, 3): the linearised contact law F = −Λ·(g1, g2, d3) per contact, with g the
    relative (wheel − rail) material velocity and d3 the relative displacement along x3."""
    lam = np.zeros((2, 3))
    for s in range(2):
        lam[s, 2] = cpar[s, L.C_LIN_K]  # 1.5 K_H δ̄^½
        if model == "linear":
            lam[s, 0] = cpar[s, L.C_LIN_C11] / system.speed
            lam[s, 1] = cpar[s, L.C_LIN_C22] / system.speed
    return lam


def coupled_impulse_response(system, R, lam, *, side, direction):
    """Δt·(z-transform) of the contact forces (nf, 2, 3) per unit impulse on the wheel at
    contact ``side`` along its axis ``direction`` (docs/theory/dynamics_coupling_check.md)."""
    nf = R["c"].size
    Om, V = system.spin, system.speed
    cv = R["c"][:, None, None]
    Yw = R["Yw"].reshape(nf, 6, 6)
    Ywt = R["Ywt"].reshape(nf, 6, 6)
    Yr = np.zeros((nf, 6, 6), dtype=complex)
    Yrx = np.zeros((nf, 6, 6), dtype=complex)
    for s in range(2):
        Yr[:, 3 * s:3 * s + 3, 3 * s:3 * s + 3] = R["Yr"][:, s]
        Yrx[:, 3 * s:3 * s + 3, 3 * s:3 * s + 3] = R["Yrx"][:, s]
    # relative displacement d = w − r and velocity g = v_w − v_r per force on the wheel:
    # w = Yw F, r = −Yr F; v_w = c w + Ω Ywt F, v_r = c r − V (−Yrx F)
    Dm = Yw + Yr
    Gm = cv * (Yw + Yr) + Om * Ywt - V * Yrx
    # kinematic quantity of each force row: g1, g2 (tangential rows), d3 (normal row)
    is_n = np.tile([False, False, True], 2)
    Km = np.where(is_n[None, :, None], Dm, Gm)
    lamv = lam.ravel()
    A = np.eye(6)[None] + lamv[None, :, None] * Km
    # the impulse acts on the wheel alone: the free wheel's kinematic response
    j = 3 * side + direction
    Kimp = np.where(is_n[None, :], Yw[:, :, j], R["c"][:, None] * Yw[:, :, j] + Om * Ywt[:, :, j])
    rhs = -lamv[None, :] * Kimp
    return np.linalg.solve(A, rhs[..., None])[..., 0].reshape(nf, 2, 3)


# ----------------------------------------------------------------------------- comparison


def notch_mask(P, freq, factor=NOTCH_FACTOR, window=NOTCH_WINDOW):
    """True away from anti-resonances: |P(f)| ≥ max_{|log f'/f| ≤ log(1+w)} |P(f')| / factor."""
    m = np.abs(P)
    lf = np.log(freq)
    h = math.log1p(window)
    lo = np.searchsorted(lf, lf - h, side="left")
    hi = np.searchsorted(lf, lf + h, side="right")
    env = np.array([m[i:j].max() for i, j in zip(lo, hi, strict=True)])
    return m >= env / factor


def _compare(system, opts, axle_load, *, model, direction, J, dt=DT, duration=DURATION_S,
             sigma=SIGMA, side=0, response_component):
    """Loop run and prediction for an impulse at contact ``side`` (see the module doc); the
    scalar comparison is the driving-point force (that contact, ``response_component``)."""
    dF, run = _impulse_run(system, opts, axle_load, model=model, direction=direction, J=J,
                           dt=dt, duration=duration, side=side)
    n = dF.shape[0]
    t = np.arange(n) * dt
    win = np.exp(-sigma * t)[:, None, None]
    tail = np.abs((win * dF)[int(0.9 * n):]).max() / np.abs(dF).max()
    freq = np.fft.rfftfreq(n, dt)
    band = (freq >= BAND_HZ[0]) & (freq <= BAND_HZ[1])
    f = freq[band]
    meas = dt * np.fft.rfft(win * dF, axis=0)[band] / J  # (nf, 2, 3)
    lam = contact_law(system, run.arrays["cpar"], model)
    R = receptances(system, f, dt, sigma, check=True)
    pred = coupled_impulse_response(system, R, lam, side=side, direction=direction)
    Rc = receptances(system, f, None, sigma)
    pred_c = coupled_impulse_response(system, Rc, lam, side=side, direction=direction)
    P, M = pred[:, side, response_component], meas[:, side, response_component]
    keep = notch_mask(P, f)
    err = np.abs(np.abs(M) / np.abs(P) - 1.0)
    err_c = np.abs(np.abs(pred_c[:, side, response_component]) / np.abs(P) - 1.0)
    return dict(f=f, P=P, M=M, keep=keep, err=err, err_c=err_c, tail=tail, pred=pred,
                pred_c=pred_c, meas=meas, run=run, dF=dF, check=R["check"])


def _report(name, r):
    f, keep, err = r["f"], r["keep"], r["err"]
    lines = [f"{name}: windowed tail/peak {r['tail']:.1e}, bins kept {keep.sum()}/{keep.size}, "
             f"eigen-expansion vs direct solve {r['check']:.1e}"]
    for lo, hi in ((100, 1000), (1000, 3000), (3000, 5000)):
        sel = (f >= lo) & (f <= hi)
        lines.append(f"  {lo}-{hi} Hz: max | |F_loop|/|F_pred| - 1 | = {err[sel & keep].max():.1e} "
                     f"(all bins {err[sel].max():.1e}); continuous instead of discrete "
                     f"receptances: {r['err_c'][sel & keep].max():.1e}")
    print("\n".join(lines))
    return lines


@pytest.fixture(scope="module")
def damped_I(system_I, rail_truncator):
    system, full, opts, axle_load = system_I
    return rail_truncator(_damped_restrained(system), N_RAIL_BLOCKS), opts, axle_load


def _max_error(r, s, i):
    P, M = r["pred"][:, s, i], r["meas"][:, s, i]
    k = notch_mask(P, r["f"])
    return float(np.max(np.abs(np.abs(M[k]) / np.abs(P[k]) - 1.0)))


def _assert_prediction(r, model):
    """The checks both impulse tests share: the receptances' own consistency and truncation,
    enough frequencies away from anti-resonances, and the error within TOLERANCE and the
    model's tighter bound."""
    assert r["check"] < 1e-8
    assert r["tail"] < 1e-7
    assert r["keep"].mean() > 0.8
    assert r["err"][r["keep"]].max() < TOLERANCE
    assert r["err"][r["keep"]].max() < TIGHT[model]


@pytest.mark.parametrize("side", [0, 1], ids=["inner", "outer"])
def test_vertical_impulse_matches_the_coupled_receptance_prediction(damped_I, side):
    """Tangential forces frozen, 1e-3 N s impulse along x3 at one contact: |F3(f)| of both
    contacts equals the receptance prediction within 1 % over 100 Hz – 5 kHz away from
    anti-resonances. Achieved ~1e-4: the Hertz nonlinearity (peak ΔF3 ≈ 1.5 N against
    F̄3 ≈ 52 kN; the residual scales with J)."""
    system, opts, axle_load = damped_I
    r = _compare(system, opts, axle_load, model="frozen", direction=2, J=1e-3, side=side,
                 response_component=2)
    _report(f"vertical impulse at the {('inner', 'outer')[side]} contact, its F3", r)
    _assert_prediction(r, "frozen")
    # frozen: no tangential perturbation at all
    assert np.all(r["meas"][:, :, :2] == 0.0)
    # the other contact, coupled through the wheelset
    assert _max_error(r, 1 - side, 2) < TOLERANCE


@pytest.mark.parametrize("side", [0, 1], ids=["inner", "outer"])
def test_lateral_impulse_matches_the_coupled_receptance_prediction(damped_I, side):
    """Hertz tangent and Kalker's linear creep law, 1e-3 N s impulse along x2 at one contact:
    |F2(f)| of that contact equals the receptance prediction (creep impedance with the
    convective terms ΩΦ,θ and −Vθ,x) within 1 % over 100 Hz – 5 kHz away from anti-resonances;
    so do F1, F3 and the other contact's forces. Achieved: round-off (the model is linear)."""
    system, opts, axle_load = damped_I
    r = _compare(system, opts, axle_load, model="linear", direction=1, J=1e-3, side=side,
                 response_component=1)
    _report(f"lateral impulse at the {('inner', 'outer')[side]} contact, its F2", r)
    _assert_prediction(r, "linear")
    for s in range(2):
        for i in range(3):
            assert _max_error(r, s, i) < TOLERANCE, (s, i)
