"""Independent test oracles of the linear stability solver (issue #13).

Written without reference to the solver's implementation; only its public API
(``ModalModel.from_second_order``, ``model.G``, ``model.poles``, ``coupled_eigenvalues``) is
assumed by the tests that use these oracles.  Everything here is closed form or a dense
eigensolver (``scipy.linalg.eig``) on an explicitly assembled first-order matrix pencil.

1. :class:`MinimalModeCoupling` — the friction-coupled two-degree-of-freedom oscillator of
   Hoffmann, Fischer, Gasch & Kessler (2002), "A minimal model for studying properties of the
   mode-coupling type instability in friction induced oscillations", Mech. Res. Commun. 29,
   197-205: a point mass m on a belt moving in +x, held by two linear springs k1, k2 inclined at
   angles alpha1, alpha2 to the belt, pressed onto the belt through a normal contact spring k3,
   with Coulomb friction of constant coefficient mu.  The equations below were derived here
   from that description (not copied); see the class docstring for the derivation.
2. :func:`dense_closed_loop` — the eigenvalues of ``M x'' + C x' + K x = B f``,
   ``y = Cd x + Cv x'``, closed by a *rational* contact law ``f = H(s) y`` with
   ``H(s) = Dh + Ch (sI - Ah)^-1 Bh`` (a contact with internal states), from one dense
   generalized eigenproblem of the full first-order closed loop.
3. :func:`random_reduced_model` — a seeded random reduced model (modal damping, skew gyroscopic
   damping, non-diagonal SPD mass) with a three-channel contact of friction type (normal spring,
   tangential "slip damper in series with a patch stiffness" elements, non-symmetric friction
   coupling) that, for the seeds and friction levels used in the tests, makes at least one
   mode unstable.
4. :func:`match_eigenvalues` — one-to-one matching of two eigenvalue sets.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

# ----------------------------------------------------------------------------------------------
# 1. The minimal mode-coupling model (Hoffmann et al. 2002)
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class MinimalModeCoupling:
    r"""The friction-coupled 2-DOF oscillator of Hoffmann, Fischer, Gasch & Kessler (2002).

    Derivation (done here).  Coordinates: x along the belt (the belt moves in +x), y normal to
    the belt, positive away from it; the mass sits at its steady sliding equilibrium and
    (x, y) are small deviations from it.

    * Spring i (stiffness k_i) runs from the mass to a fixed wall along the unit vector
      e_i = (cos alpha_i, sin alpha_i).  For small motion its force on the mass is
      -k_i e_i e_i^T (x, y)^T, so the structural stiffness is
      K_s = k1 e1 e1^T + k2 e2 e2^T, i.e.
      k11 = k1 cos^2 a1 + k2 cos^2 a2,  k12 = k21 = k1 cos a1 sin a1 + k2 cos a2 sin a2,
      k22 = k1 sin^2 a1 + k2 sin^2 a2.
    * The contact spring k3 is compressed by the preload: the normal force is N = N0 - k3 y,
      acting on the mass in +y.  Its perturbation -k3 y adds k3 to the (y, y) stiffness.
    * The belt drags the sliding mass with F_x = mu N = mu N0 - mu k3 y (constant mu, full
      slip; its direction is fixed by the belt speed, which is much larger than the velocity of
      the mass).  Its perturbation -mu k3 y adds the *non-symmetric* entry mu k3 to (x, y).

    Hence (damping C = c I, mass-proportional, optional)::

        m [x'' y'']^T + c [x' y']^T + K(mu) [x y]^T = 0,
        K(mu) = [[k11, k12 + mu k3], [k12, k22 + k3]].

    This has the structure of the Hoffmann et al. (2002) model: a symmetric spring stiffness
    plus one non-symmetric friction entry mu k3 in the tangential row, normal column (whether
    it adds to or subtracts from k12 depends on the orientation of the springs and the belt;
    here the springs' angles make k12 < 0).  The paper's text was not available to the
    search tool used while writing this, so the derivation is this module's own, checked by
    the self-tests against LAPACK and against the structure + contact split.

    Eigenvalues.  With x = v exp(lambda t), kappa = eigenvalue of K(mu)/m solves
    ``m^2 kappa^2 - m (k11 + k22') kappa + k11 k22' - k12 (k12 + mu k3) = 0`` (k22' = k22 + k3):

        kappa_pm = [ (k11 + k22') pm sqrt(D(mu)) ] / (2 m),
        D(mu) = (k11 - k22')^2 + 4 k12 (k12 + mu k3),

    and, since C = c M commutes with everything, each kappa gives
    ``lambda^2 + 2 gamma lambda + kappa = 0`` with gamma = c / (2 m):
    lambda = -gamma pm i sqrt(kappa - gamma^2).  Undamped (gamma = 0): lambda^2 = -kappa.

    Flutter boundary (undamped).  The two frequencies merge where D(mu) = 0.  D decreases in mu
    only if k12 < 0 (for mu > 0), which the constructor requires; then

        mu_c = [ (k11 - k22')^2 + 4 k12^2 ] / (4 k3 |k12|),

    below which all four eigenvalues are imaginary (neutral) and above which kappa is complex
    and one pair has Re lambda > 0.

    Flutter boundary with mass-proportional damping c.  Above mu_c write kappa = a + i b with
    a = (k11 + k22')/(2m), b = sqrt(4 k3 |k12| (mu - mu_c)) / (2m).  Re lambda = 0 requires
    Re sqrt(gamma^2 - kappa) = gamma; squaring sqrt(gamma^2 - a - i b) = gamma + i q gives
    q = -b/(2 gamma) and gamma^2 - q^2 = gamma^2 - a, i.e. b^2 = 4 gamma^2 a, so

        mu_d = mu_c + c^2 (k11 + k22') / (2 m k3 |k12|)

    (damping proportional to the mass only delays the merging; it does not remove it, cf.
    Hoffmann & Gaul 2003, ZAMM 83, "Effects of damping on mode-coupling instability in
    friction induced oscillations", on how non-proportional damping can instead lower it).
    """

    m: float = 0.5
    k1: float = 2.0e6
    k2: float = 1.0e6
    k3: float = 0.8e6
    alpha1_deg: float = 150.0
    alpha2_deg: float = 45.0
    c: float = 0.0  # mass-proportional damping coefficient [N s/m], C = c I

    def __post_init__(self):
        if not self.k12 < 0.0:
            raise ValueError("the flutter boundary at mu > 0 needs k12 < 0 (see the docstring)")

    # structural stiffness ------------------------------------------------------------------
    @property
    def directions(self) -> np.ndarray:
        a = np.radians([self.alpha1_deg, self.alpha2_deg])
        return np.stack([np.cos(a), np.sin(a)], axis=1)  # rows e1, e2

    @property
    def K_springs(self) -> np.ndarray:
        """K_s = sum_i k_i e_i e_i^T (the two inclined springs, no contact)."""
        e = self.directions
        return self.k1 * np.outer(e[0], e[0]) + self.k2 * np.outer(e[1], e[1])

    @property
    def k11(self) -> float:
        a1, a2 = np.radians(self.alpha1_deg), np.radians(self.alpha2_deg)
        return self.k1 * np.cos(a1) ** 2 + self.k2 * np.cos(a2) ** 2

    @property
    def k12(self) -> float:
        a1, a2 = np.radians(self.alpha1_deg), np.radians(self.alpha2_deg)
        return self.k1 * np.cos(a1) * np.sin(a1) + self.k2 * np.cos(a2) * np.sin(a2)

    @property
    def k22(self) -> float:
        """(y, y) stiffness of the two springs *without* the contact spring k3."""
        a1, a2 = np.radians(self.alpha1_deg), np.radians(self.alpha2_deg)
        return self.k1 * np.sin(a1) ** 2 + self.k2 * np.sin(a2) ** 2

    # coupled model ---------------------------------------------------------------------------
    def M(self) -> np.ndarray:
        return self.m * np.eye(2)

    def C(self) -> np.ndarray:
        return self.c * np.eye(2)

    def K(self, mu: float) -> np.ndarray:
        """The non-symmetric stiffness K(mu) of the coupled model (springs + contact)."""
        return np.array([[self.k11, self.k12 + mu * self.k3],
                         [self.k12, self.k22 + self.k3]])

    def discriminant(self, mu: float) -> float:
        """D(mu) = (k11 - k22')^2 + 4 k12 (k12 + mu k3); the frequencies merge at D = 0."""
        k22p = self.k22 + self.k3
        return (self.k11 - k22p) ** 2 + 4.0 * self.k12 * (self.k12 + mu * self.k3)

    def kappa(self, mu: float) -> np.ndarray:
        """The two eigenvalues kappa of K(mu)/m (complex above mu_c)."""
        k22p = self.k22 + self.k3
        r = np.sqrt(complex(self.discriminant(mu)))
        return np.array([(self.k11 + k22p) - r, (self.k11 + k22p) + r]) / (2.0 * self.m)

    def eigenvalues(self, mu: float) -> np.ndarray:
        """Closed-form eigenvalues lambda with Im >= 0 (two of them; conjugates implied).

        lambda = -gamma + i sqrt(kappa - gamma^2), principal square root (Re >= 0), so that
        Im lambda >= 0; requires an underdamped model (kappa - gamma^2 not on the negative
        real axis), which the default parameters satisfy by far.
        """
        g = self.c / (2.0 * self.m)
        return -g + 1j * np.sqrt(self.kappa(mu) - g * g)

    def all_eigenvalues(self, mu: float) -> np.ndarray:
        lam = self.eigenvalues(mu)
        return np.concatenate([lam, lam.conj()])

    @property
    def mu_c(self) -> float:
        """Undamped flutter boundary (closed form): D(mu_c) = 0."""
        k22p = self.k22 + self.k3
        return ((self.k11 - k22p) ** 2 + 4.0 * self.k12 ** 2) / (4.0 * self.k3 * abs(self.k12))

    @property
    def mu_boundary(self) -> float:
        """Flutter boundary with the mass-proportional damping c (= mu_c for c = 0)."""
        k22p = self.k22 + self.k3
        return self.mu_c + self.c ** 2 * (self.k11 + k22p) / (
            2.0 * self.m * self.k3 * abs(self.k12))

    # the same model as structure + contact feedback ------------------------------------------
    def structure(self, outputs: str = "xy"):
        """(M, C, K, B_in, C_disp, C_vel) of the structure alone: mass + two springs.

        ``outputs="xy"``: both displacements are outputs (H is 2 x 2);
        ``outputs="y"``: only the normal displacement is an output (H is 2 x 1).
        """
        B_in = np.eye(2)
        if outputs == "xy":
            C_disp = np.eye(2)
        elif outputs == "y":
            C_disp = np.array([[0.0, 1.0]])
        else:
            raise ValueError(outputs)
        return self.M(), self.C(), self.K_springs, B_in, C_disp, np.zeros_like(C_disp)

    def contact_matrix(self, mu: float, outputs: str = "xy") -> np.ndarray:
        """The contact law f = H y (constant H): f_y = -k3 y, f_x = -mu k3 y."""
        col = np.array([-mu * self.k3, -self.k3])
        if outputs == "xy":
            return np.column_stack([np.zeros(2), col])
        if outputs == "y":
            return col[:, None]
        raise ValueError(outputs)

    def contact(self, mu: float, outputs: str = "xy"):
        """H as the callable s -> (m_in, m_out) complex array the solver takes."""
        h = self.contact_matrix(mu, outputs).astype(complex)
        return lambda s: h.copy()


# ----------------------------------------------------------------------------------------------
# 2. Dense closed-loop reference for a rational contact law
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class RationalContact:
    """H(s) = Dh + Ch (sI - Ah)^-1 Bh, shape (m_in, m_out); Ah may have zero states."""

    Ah: np.ndarray
    Bh: np.ndarray
    Ch: np.ndarray
    Dh: np.ndarray

    @classmethod
    def static(cls, D: np.ndarray) -> RationalContact:
        D = np.asarray(D, dtype=float)
        m_in, m_out = D.shape
        return cls(np.zeros((0, 0)), np.zeros((0, m_out)), np.zeros((m_in, 0)), D)

    @property
    def n_states(self) -> int:
        return self.Ah.shape[0]

    def scaled(self, eps: float) -> RationalContact:
        """eps * H (same internal dynamics Ah, Bh)."""
        return RationalContact(self.Ah, self.Bh, eps * self.Ch, eps * self.Dh)

    def __call__(self, s) -> np.ndarray:
        s = complex(s)
        H = self.Dh.astype(complex)
        if self.n_states:
            H = H + self.Ch @ np.linalg.solve(s * np.eye(self.n_states) - self.Ah, self.Bh)
        return H


def closed_loop_pencil(M, C, K, B_in, C_disp, C_vel, contact: RationalContact):
    """(A, E) of the first-order closed loop E q' = A q, q = (x, v, z).

    z are the contact's internal states: z' = Ah z + Bh y, f = Ch z + Dh y, y = Cd x + Cv v;
    M v' = -K x - C v + B f.  Kept as a pencil (E = diag(I, M, I)) so M is never inverted.
    """
    M, C, K, B, Cd, Cv = (np.asarray(a, dtype=float) for a in (M, C, K, B_in, C_disp, C_vel))
    n, nh = M.shape[0], contact.n_states
    Ah, Bh, Ch, Dh = contact.Ah, contact.Bh, contact.Ch, contact.Dh
    N = 2 * n + nh
    A = np.zeros((N, N))
    E = np.eye(N)
    ix, iv, iz = slice(0, n), slice(n, 2 * n), slice(2 * n, N)
    A[ix, iv] = np.eye(n)
    A[iv, ix] = -K + B @ Dh @ Cd
    A[iv, iv] = -C + B @ Dh @ Cv
    if nh:
        A[iv, iz] = B @ Ch
        A[iz, ix] = Bh @ Cd
        A[iz, iv] = Bh @ Cv
        A[iz, iz] = Ah
    E[iv, iv] = M
    return A, E


def dense_closed_loop(M, C, K, B_in, C_disp, C_vel, contact: RationalContact | None = None,
                      time_scale: float = 1.0) -> np.ndarray:
    """All 2n + n_h closed-loop eigenvalues from ``scipy.linalg.eig`` of the dense closed loop.

    The pencil (A, E) of :func:`closed_loop_pencil` is reduced to the standard matrix E^-1 A
    (M^-1 by a Cholesky solve; M is SPD and well conditioned in the tests) and solved with the
    *standard* eigensolver, because LAPACK's ``geev`` balances the matrix (diagonal scaling)
    while the generalized ``ggev`` only permutes: on the reduced test model, whose blocks
    range from 1 (x' = v) to |K| ~ 1e9, QZ on the unbalanced pencil loses ~3e-8 relative
    accuracy, balanced QR keeps ~1e-13 (measured by :func:`residual`).

    ``time_scale`` t0 solves the same problem in the time t / t0 (s = s_hat / t0; an exact
    similarity up to the scaling of the velocity states), a second, differently rounded
    evaluation used by the oracle self-tests.
    """
    if contact is None:
        m_in, m_out = np.shape(B_in)[1], np.shape(C_disp)[0]
        contact = RationalContact.static(np.zeros((m_in, m_out)))
    t0 = float(time_scale)
    # M x'' + C x' + K x in the time t_hat = t / t0: (M/t0^2) x^'' + (C/t0) x^' + K x; the
    # velocity outputs become Cv/t0 and the contact dynamics z^' = t0 (Ah z + Bh y).
    scaled = RationalContact(contact.Ah * t0, contact.Bh * t0, contact.Ch, contact.Dh)
    A, E = closed_loop_pencil(np.asarray(M) / t0**2, np.asarray(C) / t0, K, B_in, C_disp,
                              np.asarray(C_vel) / t0, scaled)
    n = np.shape(M)[0]
    iv = slice(n, 2 * n)
    cho = sla.cho_factor(E[iv, iv])
    A[iv, :] = sla.cho_solve(cho, A[iv, :])
    return sla.eigvals(A) / t0


def upper_half(lam, scale: float | None = None, rtol: float = 1e-10) -> np.ndarray:
    """The eigenvalues with Im >= 0 (real ones counted once, to ``rtol * scale``)."""
    lam = np.asarray(lam, dtype=complex)
    scale = np.max(np.abs(lam)) if scale is None else scale
    return lam[lam.imag >= -rtol * scale]


def residual(M, C, K, B_in, C_disp, C_vel, H, s) -> float:
    """sigma_min(T(s)) / ||T(s)||_2 with T(s) = s^2 M + s C + K - B H(s) (Cd + s Cv).

    Zero (to roundoff) exactly at the closed-loop eigenvalues that are not poles of H — an
    independent check of :func:`dense_closed_loop` straight from the second-order form.
    """
    T = s * s * M + s * C + K - B_in @ H(s) @ (C_disp + s * C_vel)
    sv = np.linalg.svd(T, compute_uv=False)
    return float(sv[-1] / sv[0])


def continued_branches(M, C, K, B_in, C_disp, C_vel, contact: RationalContact,
                       steps: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Closed-loop eigenvalues sorted into structural and contact branches by continuation.

    The coupling is switched on as eps * H, eps = 0 -> 1; at eps = 0 the eigenvalues are the
    open-loop poles (structural) and eig(Ah) (contact).  Each step matches the dense
    eigenvalues one-to-one with those of the previous step (steps are halved where needed).
    Only the *label* (structural or contact) is carried: two eigenvalues of the same class may
    collide and exchange (a flutter merging does exactly that) without harm, while a step in
    which an eigenvalue moves by more than 0.3 x its distance to the nearest eigenvalue of the
    other class is refined, and raises if it cannot be resolved.
    Returns (structural, contact) at eps = 1: all 2n resp. n_h of them (both half planes).
    """
    args = (M, C, K, B_in, C_disp, C_vel)
    n = np.shape(M)[0]
    lam = dense_closed_loop(*args, contact.scaled(0.0))
    struct0 = dense_closed_loop(*args, None)
    is_struct = np.zeros(lam.size, bool)
    is_struct[_assign(struct0, lam)] = True
    if is_struct.sum() != 2 * n:
        raise RuntimeError("open-loop poles not found among the eps = 0 eigenvalues")

    def step_ok(old, new):
        other = np.where(is_struct[:, None] != is_struct[None, :],
                         np.abs(old[:, None] - old[None, :]), np.inf).min(axis=1)
        return np.all(np.abs(new - old) <= 0.3 * other)

    eps, d_eps = 0.0, 1.0 / steps
    while eps < 1.0:
        e1 = min(1.0, eps + d_eps)
        new = dense_closed_loop(*args, contact.scaled(e1))
        new = new[_assign(lam, new)]  # new[i] continues lam[i]
        if step_ok(lam, new):
            lam, eps = new, e1
            d_eps = min(2 * d_eps, 1.0 / steps)
        else:
            d_eps /= 2
            if d_eps < 1e-9:
                raise RuntimeError(f"structural and contact branches collide at eps={eps:.6f}")
    return lam[is_struct], lam[~is_struct]


def _assign(a, b) -> np.ndarray:
    """Index j such that b[j[i]] is matched to a[i], minimising the total distance."""
    cost = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    rows, cols = linear_sum_assignment(cost)
    j = np.empty(len(a), int)
    j[rows] = cols
    return j


def match_eigenvalues(reference, found) -> np.ndarray:
    """Relative error |found - reference| / |reference| of a one-to-one matching.

    Each reference eigenvalue is paired with a distinct found one (optimal assignment, which
    for well-separated sets is the nearest one); ``found`` must have at least as many entries.
    Returns the relative error per reference eigenvalue.
    """
    reference = np.asarray(reference, dtype=complex).ravel()
    found = np.asarray(found, dtype=complex).ravel()
    if found.size < reference.size:
        raise AssertionError(f"{found.size} eigenvalues found, {reference.size} expected:\n"
                             f"found {np.sort_complex(found)}\nexpected {reference}")
    j = _assign(reference, found)
    return np.abs(found[j] - reference) / np.abs(reference)


# ----------------------------------------------------------------------------------------------
# 3. A random reduced model with a friction-type rational contact
# ----------------------------------------------------------------------------------------------


@dataclasses.dataclass
class ReducedModel:
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    B_in: np.ndarray
    C_disp: np.ndarray
    C_vel: np.ndarray
    contact: RationalContact
    omega: np.ndarray  # undamped modal frequencies [rad/s]

    @property
    def arrays(self):
        return self.M, self.C, self.K, self.B_in, self.C_disp, self.C_vel


def random_reduced_model(seed: int = 13, n: int = 8, friction: float = 0.35,
                         gyro: float = 0.03, normal: float = 0.6, patch: float = 0.15,
                         corner: tuple[float, float] = (0.5, 0.8)) -> ReducedModel:
    """A seeded random reduced structure with a three-channel friction contact.

    Structure, in modal coordinates q (x = Phi q, Phi random and well conditioned so that M, C,
    K are full): q'' + (2 zeta omega + G) q' + omega^2 q = Phi^T B f, frequencies 2 pi x
    (300 ... 4000) Hz, modal damping ratios zeta in [0.5, 2] %, G skew-symmetric (gyroscopic,
    |G| ~ ``gyro`` * omega_min, like the Coriolis coupling of a rotating wheel).

    Contact at one point, channels (normal, tangential 1, tangential 2), collocated: the
    outputs are W x or W x' and the forces act through B = W^T, W (3, n) random:

    * outputs: the normal displacement u_n (a row of C_disp) and the two tangential
      velocities w_1, w_2 (rows of C_vel) — so both C_disp and C_vel are exercised;
    * normal: Hertz-like spring with a small lagging part, f_n = -k_n u_n - 0.05 k_n z_3,
      z_3' = -2 omega_max z_3 + 0.2 omega_max u_n (one stable real state);
    * tangential j: the full-slip "direction-change" damper c_j in series with a patch spring
      k_p (issue #13), driven by the slip velocity: its force F_j obeys
      F_j' = -(k_p/c_j) F_j + k_p w_j and acts as f_j = -F_j (two stable states, weakly
      coupled to each other by 10 % off-diagonal terms so that Ah is not diagonal);
    * friction: the tangential forces follow the normal force, f_j += -mu_j k_n u_n — the
      non-symmetric coupling that drives mode-coupling (flutter) instabilities.

    The corner frequencies k_p / c_t of the tangential elements are ``corner`` x the median
    modal frequency, inside the band: below them the element is the slip damper, above it the
    patch spring (as the issue describes the full-slip contact at squeal frequencies), so H
    has poles on the negative real axis at the scale of the modes.
    """
    rng = np.random.default_rng(seed)
    f_hz = np.sort(rng.uniform(300.0, 4000.0, n))
    omega = 2 * np.pi * f_hz
    zeta = rng.uniform(0.005, 0.02, n)
    G = rng.normal(size=(n, n))
    G = gyro * omega.min() * (G - G.T) / 2.0
    Phi = np.eye(n) + 0.3 * rng.normal(size=(n, n)) / np.sqrt(n)
    Pinv = np.linalg.inv(Phi)
    M = Pinv.T @ Pinv
    M = 0.5 * (M + M.T)
    K = Pinv.T @ np.diag(omega**2) @ Pinv
    K = 0.5 * (K + K.T)
    C = Pinv.T @ (np.diag(2 * zeta * omega) + G) @ Pinv
    # contact point: 3 physical directions at the contact, modal participation of each mode
    # in physical coordinates x = Phi q a generic (random) shape: W (3, n), row = direction
    W = rng.normal(size=(3, n)) @ Pinv  # W x = (random modal shape) q
    B_in = W.T.copy()  # collocated: the contact forces do work on the contact motion
    C_disp = np.zeros((3, n))
    C_vel = np.zeros((3, n))
    C_disp[0] = W[0]
    C_vel[1:] = W[1:]
    # contact parameters relative to the modal stiffness (unit modal mass)
    w_med = np.median(omega)
    k_n = normal * w_med**2
    k_p = patch * w_med**2
    c_t = k_p / (w_med * np.asarray(corner))  # corner frequencies k_p / c_t = corner x w_med
    mu = friction * np.array([1.0, 0.6])
    Ah = np.array([[-k_p / c_t[0], 0.1 * k_p / c_t[0], 0.0],
                   [-0.1 * k_p / c_t[1], -k_p / c_t[1], 0.0],
                   [0.0, 0.0, -2.0 * omega.max()]])
    Bh = np.array([[0.0, k_p, 0.0],
                   [0.0, 0.0, k_p],
                   [0.2 * omega.max(), 0.0, 0.0]])  # third state: a normal-force lag filter
    Ch = np.array([[0.0, 0.0, -0.05 * k_n],
                   [-1.0, 0.0, 0.0],
                   [0.0, -1.0, 0.0]])
    Dh = np.array([[-k_n, 0.0, 0.0],
                   [-mu[0] * k_n, 0.0, 0.0],
                   [-mu[1] * k_n, 0.0, 0.0]])
    return ReducedModel(M, C, K, B_in, C_disp, C_vel, RationalContact(Ah, Bh, Ch, Dh), omega)


# ----------------------------------------------------------------------------------------------
# 4. Set comparison of solver output with oracle eigenvalues
# ----------------------------------------------------------------------------------------------


def check_found(found, must_find, may_find=(), rtol: float = 1e-8) -> np.ndarray:
    """Assert that ``found`` is the upper-half set ``must_find`` (plus possibly ``may_find``).

    * every found eigenvalue has Im >= -rtol |lambda| (conjugates are implied, not returned);
    * the found eigenvalues are matched one-to-one (optimal assignment) to distinct oracle
      eigenvalues of must_find + may_find, each to relative error <= rtol: no spurious roots,
      no duplicates (a conjugate or a root found twice has no partner left);
    * every eigenvalue of must_find is among the matched ones.

    Returns the relative errors of the must_find eigenvalues.
    """
    found = np.asarray(found, dtype=complex).ravel()
    must = np.asarray(must_find, dtype=complex).ravel()
    may = np.asarray(may_find, dtype=complex).ravel()
    cand = np.concatenate([must, may])
    info = (f"\nfound    {np.array2string(np.sort_complex(found), precision=10)}"
            f"\nexpected {np.array2string(np.sort_complex(must), precision=10)}"
            + (f"\nallowed  {np.array2string(np.sort_complex(may), precision=10)}"
               if may.size else ""))
    low = found.imag < -rtol * np.abs(found)
    assert not low.any(), f"eigenvalues with Im < 0 returned: {found[low]}" + info
    assert found.size <= cand.size, f"{found.size} returned, at most {cand.size} exist" + info
    cost = np.abs(found[:, None] - cand[None, :]) / np.abs(cand[None, :])
    rows, cols = linear_sum_assignment(cost)
    err = cost[rows, cols]
    bad = err > rtol
    assert not bad.any(), (f"returned eigenvalues without an oracle partner to rtol={rtol:g}: "
                           f"{found[rows[bad]]} (rel. errors {err[bad]})" + info)
    matched = np.full(cand.size, np.nan)
    matched[cols] = err
    missing = np.isnan(matched[: must.size])
    assert not missing.any(), f"eigenvalues not found: {must[missing]}" + info
    return matched[: must.size]


def assert_sorted(found, rtol: float = 1e-9) -> None:
    """The API returns eigenvalues sorted by imaginary part (then real part); ties within
    the solver's accuracy may come in either order, so only Im nondecreasing is checked."""
    found = np.asarray(found, dtype=complex).ravel()
    scale = np.max(np.abs(found)) if found.size else 1.0
    d = np.diff(found.imag)
    assert np.all(d >= -rtol * scale), f"not sorted by imaginary part: {found}"
