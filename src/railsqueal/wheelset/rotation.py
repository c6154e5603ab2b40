"""Eulerian rotation matrices A, B, D, E and load vectors α, β, γ of the paper's Eq. (2).

Eq. (2) (Giner-Navarro et al. 2018; derivation in Martínez-Casas et al. 2014, J. Sound Vib.
333, 4152):

    q̈ + (Ω A + B) q̇ + (Ω² D + Ω E + K) q = α + Ω β + Ω² γ + Q_c + Q_s

with Φ the mass-normalised modes in the trajectory frame and Φ,θ the θ-derivative of their
*Cartesian* components at a fixed spatial point, whose cylindrical components are
(∂u_r/∂θ − u_θ, ∂u_θ/∂θ + u_r, ∂u_y/∂θ) (DESIGN.md §5).  From the kinetic energy of the
particle velocity v = v_O + W(x + Φq) + Ω J x + Φ q̇ + Ω Φ,θ q (J = skew(e_y), W = skew(ω_f),
ω_f = ψ̇ e_Z the yaw rate V/R of the trajectory frame) and Lagrange's equations:

    A = 2 ∫ρ Φᵀ Φ,θ dV            (skew: ∫ over the circle of ∂/∂θ(Φ_kᵀΦ_l) vanishes)
    D = −∫ρ Φ,θᵀ Φ,θ dV           (symmetric, negative semi-definite)
    B = 2 ∫ρ Φᵀ W Φ dV            (skew)            — stored for unit yaw rate, × V/R
    E = 2 ∫ρ Φᵀ W Φ,θ dV          (symmetric)       — stored for unit yaw rate, × V/R
    α = −∫ρ Φᵀ W v_O dV = −(V²/R) ∫ρ Φᵀ e_Y dV        — stored as −∫ρ Φᵀ e_Y, × V²/R
    β = −2 ∫ρ Φᵀ W J x dV = 2 ψ̇ ∫ρ r cos θ u_y dV       — stored for unit yaw rate, × V/R
    γ = −∫ρ Φᵀ J² x dV = ∫ρ r u_r dV                    (centrifugal, × Ω²)

(the (V/R)² terms ∫ρ ΦᵀWᵀWΦ and ∫ρ ΦᵀWᵀW x are dropped: V/R <= 0.1 rad/s).  A, D and K are
block-diagonal by order n; B, E couple n with n ± 1 (W has cos θ, sin θ components).

Angular convention: e_r(θ) = (−sin θ, 0, −cos θ) in (X_T, Y_T, Z_T), e_θ = de_r/dθ, e_y = Y_T;
θ is right-handed about +Y_T and θ = 0 is the bottom of the wheel (the contact point).  The spin
of a wheelset rolling forward is Ω = V/r0 > 0 about +Y_T.

Spurious softening of the rigid-body modes.  Without the centrifugal stress stiffening, Ω²D
acts on the rigid spin and tilt modes as a negative stiffness: the spin mode gets q̈ − Ω² q = 0
and the tilt pair a complex pair of roots (unstable when I_y/I_x < 2).  The physical motion of a
rigid body has no such stiffness: with D (and E) removed on the rigid-body modes, the tilt pair
of Eq. (2) becomes q̈_c + (I_y/I_x) Ω q̇_s = 0, q̈_s − (I_y/I_x) Ω q̇_c = 0, i.e. exactly Euler's
torque-free precession of a symmetric top, ω = (I_y/I_x) Ω (tested).  Default: remove.
"""

from __future__ import annotations

import numpy as np

__all__ = ["theta_functions", "rotation_matrices", "spin_eigenvalues", "cyl_basis",
           "cartesian_from_meridian"]


def cyl_basis(theta: np.ndarray) -> np.ndarray:
    """(nθ, 3, 3) matrices Q with columns e_r, e_θ, e_y in trajectory (X, Y, Z) components."""
    th = np.asarray(theta, dtype=float)
    Q = np.zeros(th.shape + (3, 3))
    Q[..., 0, 0], Q[..., 2, 0] = -np.sin(th), -np.cos(th)
    Q[..., 0, 1], Q[..., 2, 1] = -np.cos(th), np.sin(th)
    Q[..., 1, 2] = 1.0
    return Q


def theta_functions(n: int, kind: int, theta: np.ndarray):
    """(h, dh): (nθ, 3) θ-functions of the (r, θ, y) components and their derivatives."""
    c, s = np.cos(n * theta), np.sin(n * theta)
    if kind == 0:
        h = np.stack([c, s, c], axis=1)
        dh = np.stack([-n * s, n * c, -n * s], axis=1)
    else:
        h = np.stack([s, -c, s], axis=1)
        dh = np.stack([n * c, n * s, n * c], axis=1)
    return h, dh


def _F_field(h):
    """(nθ, 3, 3): cylindrical field = F(θ) @ U for the mode itself (diag h)."""
    F = np.zeros(h.shape[:1] + (3, 3))
    for p in range(3):
        F[:, p, p] = h[:, p]
    return F


def _F_dtheta(h, dh):
    """(nθ, 3, 3): cylindrical components of the Cartesian θ-derivative, F @ U."""
    F = np.zeros(h.shape[:1] + (3, 3))
    F[:, 0, 0], F[:, 0, 1] = dh[:, 0], -h[:, 1]
    F[:, 1, 0], F[:, 1, 1] = h[:, 0], dh[:, 1]
    F[:, 2, 2] = dh[:, 2]
    return F


def cartesian_from_meridian(U: np.ndarray, order_n: np.ndarray, kind: np.ndarray,
                            theta: np.ndarray):
    """Φ and Φ,θ (p, 3, m) in trajectory Cartesian components (X_T, Y_T, Z_T) at angles θ (p,)
    from the meridian amplitudes U (p, 3, m) = (U_r, U_θ, U_y) of each mode at the points."""
    th = np.broadcast_to(np.asarray(theta, dtype=float), (U.shape[0],))
    Q = cyl_basis(th)  # (p, 3, 3)
    phi = np.zeros(U.shape)
    dphi = np.zeros(U.shape)
    order_n = np.asarray(order_n)
    kind = np.asarray(kind)
    for key in sorted({(int(a), int(b)) for a, b in zip(order_n, kind, strict=True)}):
        j = np.nonzero((order_n == key[0]) & (kind == key[1]))[0]
        h, dh = theta_functions(key[0], key[1], th)
        F, T = _F_field(h), _F_dtheta(h, dh)  # (p, 3, 3)
        cyl = np.einsum("pab,pbj->paj", F, U[:, :, j])
        dcyl = np.einsum("pab,pbj->paj", T, U[:, :, j])
        phi[:, :, j] = np.einsum("pca,paj->pcj", Q, cyl)
        dphi[:, :, j] = np.einsum("pca,paj->pcj", Q, dcyl)
    return phi, dphi


def _snap(x: float) -> float:
    """θ-integrals of trigonometric products are 0, π or 2π (times small integers): remove the
    quadrature round-off of the structural zeros."""
    return 0.0 if abs(x) < 1e-12 else float(x)


def rotation_matrices(basis, *, rigid_treatment: str = "remove") -> dict:
    """A, D (Ω-terms), B, E (per unit yaw rate), α, β (per V²/R, V/R), γ (per Ω²).

    ``basis`` is a :class:`railsqueal.wheelset.modes.ModalBasis`.  ``rigid_treatment``:
    'remove' (zero D and E rows/columns of rigid-body modes, default) or 'keep'.
    """
    if rigid_treatment not in ("remove", "keep"):
        raise ValueError(f"rigid_treatment: expected 'remove' or 'keep', got {rigid_treatment!r}")
    nm = basis.n_modes
    nmax = int(basis.n.max()) if nm else 0
    nq = 4 * (nmax + 3)
    th = 2 * np.pi * np.arange(nq) / nq
    wq = 2 * np.pi / nq
    Q = cyl_basis(th)
    eZ = np.array([0.0, 0.0, 1.0])
    Wc = np.array([[0, -eZ[2], eZ[1]], [eZ[2], 0, -eZ[0]], [-eZ[1], eZ[0], 0]])
    Wcyl = np.einsum("tji,jk,tkl->til", Q, Wc, Q)  # Qᵀ W Q
    U = basis.U
    Mb = basis.Mbar
    MU = np.stack([Mb @ U[:, c, :] for c in range(3)], axis=1)  # (N, 3, m)
    groups = {}
    for j in range(nm):
        groups.setdefault((int(basis.n[j]), int(basis.kind[j])), []).append(j)
    funcs = {k: theta_functions(k[0], k[1], th) for k in groups}
    A = np.zeros((nm, nm))
    D = np.zeros((nm, nm))
    B = np.zeros((nm, nm))
    E = np.zeros((nm, nm))
    for k1, i1 in groups.items():
        h1, d1 = funcs[k1]
        F1, T1 = _F_field(h1), _F_dtheta(h1, d1)
        for k2, i2 in groups.items():
            if abs(k1[0] - k2[0]) > 1:
                continue
            h2, d2 = funcs[k2]
            F2, T2 = _F_field(h2), _F_dtheta(h2, d2)
            ix = np.ix_(i1, i2)
            # Gram blocks U_qᵀ Mbar U_s (3, 3, m1, m2) of the two groups only
            sub = np.einsum("nqi,nsj->qsij", U[:, :, i1], MU[:, :, i2], optimize=True)
            if k1[0] == k2[0]:
                CA = wq * np.einsum("tpq,tps->qs", F1, T2)
                CD = wq * np.einsum("tpq,tps->qs", T1, T2)
                A[ix] = 2 * np.einsum("qs,qsij->ij", CA, sub)
                D[ix] = -np.einsum("qs,qsij->ij", CD, sub)
            if k1[0] == k2[0]:
                continue  # W carries cos θ, sin θ: no coupling within one order
            CB = wq * np.einsum("tpq,tpr,trs->qs", F1, Wcyl, F2)
            CE = wq * np.einsum("tpq,tpr,trs->qs", F1, Wcyl, T2)
            B[ix] = 2 * np.einsum("qs,qsij->ij", CB, sub)
            E[ix] = 2 * np.einsum("qs,qsij->ij", CE, sub)
    # loads: ∫ρ Φ·g with g's cylindrical components a_p(r, y) g_p(θ)
    r = basis.nodes[:, 0]
    ones = np.ones_like(r)
    alpha = np.zeros(nm)
    beta = np.zeros(nm)
    gamma = np.zeros(nm)
    for k, idx in groups.items():
        h, _ = funcs[k]
        i = np.array(idx)
        # α: g = −e_Y → cylindrical (0, 0, −1)
        alpha[i] = -_snap(wq * h[:, 2].sum()) * (MU[:, 2, i].T @ ones)
        # β: g = −2 W J x = 2 r cos θ e_y
        beta[i] = 2 * _snap(wq * (h[:, 2] * np.cos(th)).sum()) * (MU[:, 2, i].T @ r)
        # γ: g = r e_r
        gamma[i] = _snap(wq * h[:, 0].sum()) * (MU[:, 0, i].T @ r)
    if rigid_treatment == "remove":
        rg = np.asarray(basis.rigid)
        D[rg, :] = 0.0
        D[:, rg] = 0.0
        E[rg, :] = 0.0
        E[:, rg] = 0.0
    # the symmetries are properties of the integrals, not imposed: report the raw residuals,
    # then remove the round-off
    def _res(X, sign):
        den = np.abs(X).max()
        return float(np.abs(X - sign * X.T).max() / den) if den > 0 else 0.0

    residual = {"A_skew": _res(A, -1), "B_skew": _res(B, -1), "D_sym": _res(D, 1),
                "E_sym": _res(E, 1)}
    A = 0.5 * (A - A.T)
    B = 0.5 * (B - B.T)
    D = 0.5 * (D + D.T)
    E = 0.5 * (E + E.T)
    return {"A": A, "B_per_yaw_rate": B, "D": D, "E_per_yaw_rate": E,
            "alpha_per_lateral_acceleration": alpha, "beta_per_yaw_rate": beta,
            "gamma": gamma, "rigid_treatment": rigid_treatment, "structure_residual": residual}


def spin_eigenvalues(omega2: np.ndarray, A: np.ndarray, D: np.ndarray, spin: float,
                     damping: np.ndarray | None = None) -> np.ndarray:
    """Eigenvalues s of q̈ + (Ω A + C) q̇ + (Ω² D + K) q = 0 (free spinning wheelset, no yaw),
    K = diag(ω²).  Response ~ exp(s t); Im s are frequencies seen from the non-rotating frame."""
    m = omega2.size
    C = spin * A + (np.zeros((m, m)) if damping is None else damping)
    Kt = np.diag(omega2) + spin**2 * D
    S = np.block([[np.zeros((m, m)), np.eye(m)], [-Kt, -C]])
    return np.linalg.eigvals(S)
