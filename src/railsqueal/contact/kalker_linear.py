"""Kalker's non-steady step linearised as a discrete-time dynamic element (issue 13, item 1).

The time loop's tangential contact is :func:`railsqueal.contact.kalker.nonsteady_step`: on the
fixed grid, with the particles shifted by Δ = V·Δt per step, the traction q_n of step n solves

    S = Δ w(ξ) + A q_n − A_Δ q_{n−1},      |q_I| ≤ g_I = μ p_I(F3),
    S_I = 0 where |q_I| < g_I (stick),      q_I = −g_I S_I/|S_I| where S_I ≠ 0 (slip),

with A the influence matrix and A_Δ the one at observation points shifted by Δ (the previous
displacement of the same particle). About a stationary solution (q̄, S̄) at constant inputs
(ξ̄1, ξ̄2, F̄3; the spin is held, as in the time loop) and with the **active set frozen** (the
contact set and each element's stick/slip status), the increments obey, exactly to first order:

* stick I:  (A δq)_I = (A_Δ δq')_I − Δ δw_I
* slip I:   δq_I = −δg_I e_I − (g_I/|S̄_I|)(I − e_I e_Iᵀ) δS_I,   e_I = S̄_I/|S̄_I|,
            δS = Δ δw + A δq − A_Δ δq'

(the slip direction follows the slip, the elastic term A δq included; the slip rows are scaled
by |S̄_I|/g_I so that nearly-sticking elements stay well conditioned), with δw_I = (δξ1, δξ2)
and δg_I = μ (∂p_I/∂F3) δF3 for the Hertzian pressure normalised to Σ p dA = F3 on the grid
(semi-axes ∝ F3^{1/3}: :func:`railsqueal.contact.grid.fill_hertz_pressure`). Written
J δq_n = R δq_{n−1} + W u_n with u = (δξ1, δξ2, δF3):

    δq_n = M δq_{n−1} + N u_n,   M = J⁻¹R,  N = J⁻¹W,   δF = dA Σ_I δq_I,

a linear recursion whose transfer matrix at z = e^{sΔt} is

    H_t(z) = S (I − M/z)⁻¹ N = S z (zI − M)⁻¹ N          (2 × 3: δF1, δF2 per δξ1, δξ2, δF3)

evaluated through the complex Schur form of M (stable for the strongly non-normal transport
part of M). Its z → 1 limit is the steady creep-force Jacobian of the same discrete model
(tested against finite differences of stationary solutions). Derivation: docs/theory/stability.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np
import scipy.linalg as sl

from railsqueal.contact.influence import dense_matrix, fill_tangential_kernel
from railsqueal.contact.types import ADHESION, SLIP

__all__ = ["DiscreteContact", "linearise_nonsteady", "pressure_derivative"]


@dataclass
class DiscreteContact:
    """The linear recursion δq_n = M δq_{n−1} + N u_n of one contact: its impulse response,
    and its Schur form (made on first use, for z inside the series' convergence)."""

    dt: float  #: time step of the recursion, s
    distance: float  #: Δ = V·Δt, m
    n_elements: int  #: elements in contact
    n_slip: int
    M: np.ndarray  #: (2m, 2m), ordering [q1 of all elements, q2 of all elements]
    N: np.ndarray  #: (2m, 3)
    S: np.ndarray  #: (2, 2m) δF = S δq
    slip_margin: float  #: smallest |s̄_I| of a slip element over the largest (0: none slips)
    stick_margin: float  #: smallest 1 − |q̄_I|/g_I of a stick element (1: none sticks)
    spectral_radius: float  #: max |eig M| (< 1: the recursion forgets its start)
    markov: np.ndarray  #: (K, 2, 3) impulse response h_k = S M^k N, k < K

    @cached_property
    def _schur(self):
        """(T, S Z, Zᴴ N) of the complex Schur form M = Z T Zᴴ."""
        T, Z = sl.schur(self.M, output="complex", check_finite=False)
        return T, self.S @ Z, Z.conj().T @ self.N

    @property
    def T(self) -> np.ndarray:
        """Complex Schur form of M (M = Z T Zᴴ)."""
        return self._schur[0]

    @property
    def SZ(self) -> np.ndarray:
        """S Z."""
        return self._schur[1]

    @property
    def NZ(self) -> np.ndarray:
        """Zᴴ N."""
        return self._schur[2]

    def transfer(self, z: complex) -> np.ndarray:
        """H_t(z) (2 × 3)."""
        return self.transfer_s(np.log(complex(z)) / self.dt)[0]

    def _series_ok(self, z: complex) -> bool:
        """The truncated impulse response is accurate to 1e-12 at z: its last term, scaled by
        |z|^{-K}, is below 1e-12 of the first (and |z| beyond the spectral radius)."""
        K = self.markov.shape[0]
        az = abs(z)
        if not az > self.spectral_radius or K == 0:
            return False
        return K * math.log(1.0 / az) + math.log(self._tail) < math.log(1e-12)

    def transfer_s(self, s: complex) -> tuple[np.ndarray, np.ndarray]:
        """(H_t, dH_t/ds) at z = e^{sΔt}: from the impulse response, H = Σ_k h_k z^{−k},
        dH/ds = −Δt Σ_k k h_k z^{−k}, where it has converged (|z| ≳ 1, every eigenvalue of
        interest); else through the Schur form."""
        z = np.exp(s * self.dt)
        if self._series_ok(z):
            H = np.empty(self.markov.shape[1:], complex)
            dH = np.empty_like(H)
            impulse_series(complex(1.0 / z), self._markov_c, float(self.dt), H, dH)
            return H, dH
        k = self.T.shape[0]
        Tz = self.T - z * np.eye(k)
        X = sl.solve_triangular(Tz, self.NZ, check_finite=False)  # (T − z)⁻¹ N
        Y = sl.solve_triangular(Tz, X, check_finite=False)
        H = -z * (self.SZ @ X)
        # d/dz [z (zI − T)⁻¹] = (zI − T)⁻¹ − z (zI − T)⁻²
        dHdz = self.SZ @ (-X - z * Y)
        return H, dHdz * self.dt * z

    @cached_property
    def _markov_c(self) -> np.ndarray:
        """The impulse response, C-contiguous float (for the compiled series)."""
        return np.ascontiguousarray(self.markov, dtype=float)

    @cached_property
    def _tail(self) -> float:
        h = self.markov
        return float(np.abs(h[-1]).max() / max(np.abs(h[0]).max(), 1e-300))

    def steady(self) -> np.ndarray:
        """z → 1: the steady creep-force Jacobian (2 × 3)."""
        k = self.M.shape[0]
        return self.S @ np.linalg.solve(np.eye(k) - self.M, self.N)


def pressure_derivative(p: np.ndarray, mask: np.ndarray, x: np.ndarray, y: np.ndarray,
                        a: float, b: float, F3: float) -> np.ndarray:
    """∂p_I/∂F3 of the grid-normalised Hertzian pressure p_I = F3 v_I/(Σ v dA),
    v = √(1 − x²/a² − y²/b²), a, b ∝ F3^{1/3}: d ln p_I = dF3/F3 + dv_I/v_I − d(Σv)/Σv with
    dv_I/dF3 = r_I²/(3 F3 v_I), r² = x²/a² + y²/b²."""
    r2 = (x / a) ** 2 + (y / b) ** 2
    v = np.sqrt(np.maximum(1.0 - r2, 0.0))
    dv = np.where(mask, r2 / (3.0 * F3 * np.where(v > 0, v, 1.0)), 0.0)
    vs, dvs = float(np.sum(v[mask])), float(np.sum(dv[mask]))
    return np.where(mask, p * (1.0 / F3 + dv / np.where(v > 0, v, 1.0) - dvs / vs), 0.0)


def linearise_nonsteady(st, *, F3: float, a: float, b: float, mu: float, distance: float,
                        dt: float) -> DiscreteContact:
    """Linearise the non-steady step about the stationary solution held in ``st`` (a
    :class:`railsqueal.contact.kalker.KalkerState` after repeated steps at constant inputs
    F3, a, b, μ and shift ``distance``), active set frozen."""
    if not (distance > 0.0 and dt > 0.0):
        raise ValueError(f"distance={distance!r} m, dt={dt!r} s: expected positive values")
    n1, n2 = st.p.shape
    dx, dy, G, nu = (float(v) for v in st.fpar[:4])
    status = np.asarray(st.status)
    mask = (status == ADHESION) | (status == SLIP)
    m = int(np.count_nonzero(mask))
    if m == 0:
        raise ValueError("linearise_nonsteady: no element in contact")
    slip = (status == SLIP)[mask]
    K0 = np.empty((3, 2 * n1 - 1, 2 * n2 - 1))
    Ks = np.empty_like(K0)
    fill_tangential_kernel(n1, n2, dx, dy, G, nu, 0.0, K0)
    fill_tangential_kernel(n1, n2, dx, dy, G, nu, distance, Ks)
    A = dense_matrix(K0, mask)
    As = dense_matrix(Ks, mask)
    p = np.asarray(st.p)[mask]
    g = mu * p
    X, Y = np.meshgrid((np.arange(n1) - 0.5 * (n1 - 1)) * dx,
                       (np.arange(n2) - 0.5 * (n2 - 1)) * dy, indexing="ij")
    dp = pressure_derivative(np.asarray(st.p), mask, X, Y, a, b, F3)[mask]
    q1, q2 = np.asarray(st.q1)[mask], np.asarray(st.q2)[mask]
    # slip of the last solve: st.s holds slip velocity / V, i.e. S/Δ
    s1, s2 = np.asarray(st.s1)[mask], np.asarray(st.s2)[mask]
    smag = np.hypot(s1, s2)
    k = 2 * m
    J = A.copy()
    Rm = As.copy()
    W = np.zeros((k, 3))
    W[:m, 0] = -distance
    W[m:, 1] = -distance
    sl_idx = np.nonzero(slip)[0]
    if sl_idx.size:
        e1 = s1[sl_idx] / smag[sl_idx]
        e2 = s2[sl_idx] / smag[sl_idx]
        c = smag[sl_idx] * distance / g[sl_idx]  # |S̄|/g
        # P⊥ = I − e eᵀ
        p11, p12, p22 = 1.0 - e1 * e1, -e1 * e2, 1.0 - e2 * e2
        r1, r2 = sl_idx, sl_idx + m
        for Mx in (J, Rm):
            row1, row2 = Mx[r1].copy(), Mx[r2].copy()
            Mx[r1] = p11[:, None] * row1 + p12[:, None] * row2
            Mx[r2] = p12[:, None] * row1 + p22[:, None] * row2
        J[r1, r1] += c
        J[r2, r2] += c
        w1, w2 = W[r1].copy(), W[r2].copy()
        W[r1] = p11[:, None] * w1 + p12[:, None] * w2
        W[r2] = p12[:, None] * w1 + p22[:, None] * w2
        # magnitude: e·δq = −μ ∂p/∂F3 δF3  →  row c·δq_I gets −c μ dp e_I
        W[r1, 2] = -c * mu * dp[sl_idx] * e1
        W[r2, 2] = -c * mu * dp[sl_idx] * e2
    lu = sl.lu_factor(J, check_finite=False)
    M = sl.lu_solve(lu, Rm, check_finite=False)
    N = sl.lu_solve(lu, W, check_finite=False)
    S = np.zeros((2, k))
    S[0, :m] = dx * dy
    S[1, m:] = dx * dy
    markov = _impulse_response(M, N, S)
    qn = np.hypot(q1, q2)
    stick = ~slip
    return DiscreteContact(
        dt=float(dt), distance=float(distance), n_elements=m, n_slip=int(slip.sum()),
        M=M, N=N, S=S,
        slip_margin=float(smag[slip].min() / smag.max()) if slip.any() else 0.0,
        stick_margin=float(np.min(1.0 - qn[stick] / g[stick])) if stick.any() else 1.0,
        spectral_radius=float(np.max(np.abs(np.linalg.eigvals(M)))), markov=markov)


def _impulse_response(M, N, S, *, rtol: float = 1e-15, max_terms: int = 20000) -> np.ndarray:
    """h_k = S M^k N until |h_k| < rtol·|h_0| for 20 terms in a row (at most ``max_terms``)."""
    out = []
    X = N.copy()
    h0 = max(float(np.abs(S @ N).max()), 1e-300)
    small = 0
    for _ in range(max_terms):
        h = S @ X
        out.append(h)
        small = small + 1 if np.abs(h).max() < rtol * h0 else 0
        if small >= 20:
            break
        X = M @ X
    return np.asarray(out)


@numba.njit(cache=True)
def impulse_series(w, markov, dt, H, dH):
    """H = Σ_k h_k w^k and dH/ds = −Δt Σ_k k h_k w^k with w = e^{−sΔt} (``markov`` (K, p, q);
    ``H``, ``dH`` (p, q) overwritten). The powers of w by recurrence, restarted from an exact
    power every 64 terms so the rounding does not accumulate over 10⁴ terms."""
    K = markov.shape[0]
    p = markov.shape[1]
    q = markov.shape[2]
    for a in range(p):
        for b in range(q):
            H[a, b] = 0.0
            dH[a, b] = 0.0
    wk = 1.0 + 0j
    for k in range(K):
        if k % 64 == 0 and k > 0:
            wk = w ** k
        fk = float(k)
        for a in range(p):
            for b in range(q):
                t = markov[k, a, b] * wk
                H[a, b] += t
                dH[a, b] += fk * t
        wk *= w
    for a in range(p):
        for b in range(q):
            dH[a, b] *= -dt
