"""Moving-frame (Eulerian) modal matrices of the cyclic rail, paper Eq. (20)-(24).

Eq. (24): p'' + (C - V G) p' + (diag(omega^2) - V Ct - V^2 Mh) p = theta^T F_c, with

    C  = theta^T C_W theta        (Eq. 18, bedding damping)
    G  = theta^T M~ theta,  M~ = 2 int rho N^T dN/dx   (Eq. 10-11, factor 2 included)
    Ct = theta^T C~_W theta, C~_W = int_S N^T c_W dN/dx  (Eq. 19)
    Mh = theta^T M^ theta,  M^ = int rho dN^T/dx dN/dx  (Eq. 10, after Eq. 7)

For the waveguide modes (see rail_modes) the x-integrals are analytic. In the block of
wavenumber k > 0, modes ordered (c_1..c_n, s_1..s_n), with Cb = (L/2) V^T C_W V (n x n,
symmetric, V the mass-normalised section vectors):

    C = [[Cb, 0], [0, Cb]],   G = 2k [[0, I], [-I, 0]],   Ct = k [[0, Cb], [-Cb, 0]],
    Mh = k^2 I;

for k = 0: C = L V^T C_W V, G = Ct = Mh = 0. Optional rail damping (config
``track.rail_loss_factor`` eta, ``RailModes.rail_loss_factor``): modal damping zeta_b = eta/2 of
the rail's own modes, Cb -> Cb + diag(eta omega_b) in BOTH C and Ct (a translation-invariant
damping acts on the material rate d/dt + V d/dx like the bedding's; docs/theory/rail.md §4a).
All four are block-diagonal by |k|, V-independent,
G and Ct skew (Ct is circulatory: its work enters any energy balance). Derivation:
docs/theory/rail.md. Free undamped waves then satisfy p = e^{lambda t} with
lambda = i(+-omega_b +- k V): seen from the contact frame they appear at omega +- kV.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from railsqueal.fem.waveguide import interpolation_weights
from railsqueal.track.rail_modes import RailModes

__all__ = ["modal_matrices", "theta_at", "block_slices", "modal_receptance",
           "direct_receptance", "block_eigenvalues", "receptance_poles", "pole_receptance",
           "receptance_frequencies"]


def block_slices(modes: RailModes):
    """Slices of the mode list, one per wavenumber block."""
    p = modes.block_ptr
    return [slice(int(p[i]), int(p[i + 1])) for i in range(p.size - 1)]


def _block_cb(modes: RailModes, sl: slice):
    """Per-branch damping block Cb of one |k| block (bedding + optional rail modal damping)."""
    cols = modes.branch_of_mode[sl]
    j0 = modes.j[sl.start]
    eta = float(getattr(modes, "rail_loss_factor", 0.0))
    if j0 == 0:
        Vb = modes.V[:, cols]
        Cb = modes.length * (Vb.T @ (modes.mats.CW @ Vb))
        k, n = 0.0, cols.size
    else:
        n = cols.size // 2
        Vb = modes.V[:, cols[:n]]
        Cb = 0.5 * modes.length * (Vb.T @ (modes.mats.CW @ Vb))
        k = float(modes.k[sl.start])
    if eta:
        # modal damping of the rail's own modes: 2 zeta omega = eta omega (zeta = eta / 2)
        Cb = Cb + np.diag(eta * modes.omega[sl][:n])
    return Cb, k, n


def modal_matrices(modes: RailModes) -> dict[str, sp.csr_matrix]:
    """theta^T C_W theta, theta^T M~ theta, theta^T C~_W theta, theta^T M^ theta (Eq. 24).

    Keys "C_W", "M_tilde", "C_W_tilde", "M_hat"; sparse (n_modes, n_modes), block-diagonal.
    Units: C_W 1/s, M_tilde 1/m, C_W_tilde 1/(m s), M_hat 1/m^2 (mass-normalised modes).
    With ``modes.rail_loss_factor`` = eta > 0, "C_W" and "C_W_tilde" include the rail's modal
    damping diag(eta omega) and its convective (circulatory) counterpart (module docstring).
    """
    out = {name: [] for name in ("C_W", "M_tilde", "C_W_tilde", "M_hat")}
    for sl in block_slices(modes):
        Cb, k, n = _block_cb(modes, sl)
        if modes.j[sl.start] == 0:
            z = np.zeros_like(Cb)
            blocks = {"C_W": Cb, "M_tilde": z, "C_W_tilde": z, "M_hat": z}
        else:
            eye, zero = np.eye(n), np.zeros((n, n))
            blocks = {
                "C_W": np.block([[Cb, zero], [zero, Cb]]),
                "M_tilde": 2 * k * np.block([[zero, eye], [-eye, zero]]),
                "C_W_tilde": k * np.block([[zero, Cb], [-Cb, zero]]),
                "M_hat": k * k * np.eye(2 * n),
            }
        for name, b in blocks.items():
            out[name].append(b)
    return {name: sp.block_diag(bl, format="csr") for name, bl in out.items()}


def theta_at(modes: RailModes, y: float, z: float, x: float = 0.0, mirror: bool = False):
    """Mode shapes and their x-derivatives at the section point (y, z), rail position x.

    mirror=True: the same basis used for the other rail of the track, mirrored in Y
    (DESIGN.md §4): the point is taken at (-y, z) and the Y row changes sign. (The 60E1
    section is symmetric, so the mirrored modes are modes of the same section.)

    Returns (phi, dphi): (3, n_modes) arrays, rows (X, Y, Z) of the rail frame; phi in
    m/sqrt(kg)-units of the mass-normalised modes, dphi = d phi / dx. At the contact (x = 0)
    the c-modes carry the section components Y, Z and the s-modes the axial one.
    """
    if mirror:
        phi, dphi = theta_at(modes, -y, z, x)
        phi[1] *= -1.0
        dphi[1] *= -1.0
        return phi, dphi
    nodes, N = interpolation_weights(modes.mesh, y, z)
    dofs = 3 * nodes[:, None] + np.arange(3)[None, :]  # (6, 3)
    vb = np.einsum("a,acm->cm", N, modes.V[dofs, :])  # (3, n_branch_cols)
    v = vb[:, modes.branch_of_mode]
    k = modes.k
    c, s = np.cos(k * x), np.sin(k * x)
    phi = np.zeros_like(v)
    dphi = np.zeros_like(v)
    m0, mc, ms = modes.kind == 0, modes.kind == 1, modes.kind == 2
    phi[:, m0] = v[:, m0]
    phi[1:, mc] = v[1:, mc] * c[mc]
    phi[0, mc] = -v[0, mc] * s[mc]
    dphi[1:, mc] = -k[mc] * v[1:, mc] * s[mc]
    dphi[0, mc] = -k[mc] * v[0, mc] * c[mc]
    phi[1:, ms] = v[1:, ms] * s[ms]
    phi[0, ms] = v[0, ms] * c[ms]
    dphi[1:, ms] = k[ms] * v[1:, ms] * c[ms]
    dphi[0, ms] = -k[ms] * v[0, ms] * s[ms]
    return phi, dphi


def modal_receptance(modes: RailModes, y: float, z: float, omega: np.ndarray,
                     speed: float = 0.0) -> np.ndarray:
    """Point receptance H (n_omega, 3, 3) at (y, z, x = 0) from Eq. (24), m/N.

    Exact for the modal basis: each |k| block is solved with its full damping and moving-frame
    coupling, (-w^2 + i w (C - V G) + Om^2 - V Ct - V^2 Mh) q = phi^T F.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    phi, _ = theta_at(modes, y, z, 0.0)
    mm = modal_matrices(modes)
    H = np.zeros((omega.size, 3, 3), dtype=complex)
    for sl in block_slices(modes):
        C = mm["C_W"][sl, sl].toarray() - speed * mm["M_tilde"][sl, sl].toarray()
        K = (np.diag(modes.omega[sl] ** 2) - speed * mm["C_W_tilde"][sl, sl].toarray()
             - speed**2 * mm["M_hat"][sl, sl].toarray())
        P = phi[:, sl]
        for i, w in enumerate(omega):
            A = K - w * w * np.eye(K.shape[0]) + 1j * w * C
            H[i] += P @ np.linalg.solve(A, P.T)
    return H


def receptance_poles(modes: RailModes, y: float, z: float):
    """Poles and residues of the point receptance at (y, z, x = 0) of the rail at rest (V = 0),
    with all its damping (bedding, and the rail loss factor when set):
    ``(lam (N,), L (3, N), R (N, 3))`` with H(ω) = Σ_k L[:, k] R[k, :] / (iω − λ_k)
    (:func:`pole_receptance`).  Per |k| block the state-space matrix [[0, I], [−K, −C]] of
    Eq. (24) is diagonalised once, so that the receptance costs O(N) per frequency and can be
    evaluated on as many frequencies as its peaks need; it equals :func:`modal_receptance` at
    V = 0 to round-off."""
    phi, _ = theta_at(modes, y, z, 0.0)
    mm = modal_matrices(modes)
    lams, Ls, Rs = [], [], []
    for sl in block_slices(modes):
        n = sl.stop - sl.start
        C = mm["C_W"][sl, sl].toarray()
        K = np.diag(modes.omega[sl] ** 2)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
        lam, V = np.linalg.eig(A)
        W = np.linalg.solve(V, np.vstack([np.zeros((n, 3)), phi[:, sl].T]))  # V^-1 [0; P^T]
        lams.append(lam)
        Ls.append(phi[:, sl] @ V[:n, :])
        Rs.append(W)
    if not lams:
        return np.zeros(0, complex), np.zeros((3, 0), complex), np.zeros((0, 3), complex)
    return np.concatenate(lams), np.hstack(Ls), np.vstack(Rs)


def pole_receptance(poles, omega: np.ndarray) -> np.ndarray:
    """H (n_omega, 3, 3), m/N, from :func:`receptance_poles` at the angular frequencies."""
    lam, L, R = poles
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    g = 1.0 / (1j * omega[:, None] - lam[None, :])
    return np.einsum("ik,fk,kj->fij", L, g, R)


def receptance_frequencies(lam: np.ndarray, f_min: float, f_max: float,
                           n_points: int) -> np.ndarray:
    """Frequencies (Hz, ascending) on which a receptance with the poles ``lam`` shows its peaks:
    ``n_points`` log-spaced from ``f_min`` to ``f_max`` plus, for every resonance in the range
    (pole with Im λ > 0), its damped frequency Im λ/2π and the two half-power points
    ± (−Re λ)/2π beside it, so that no peak falls between two points however light its
    damping."""
    base = np.geomspace(float(f_min), float(f_max), int(n_points))
    lam = np.asarray(lam)
    lam = lam[lam.imag > 0]
    fd = lam.imag / (2 * np.pi)
    half = np.maximum(-lam.real / (2 * np.pi), 1e-9 * fd)
    extra = (fd[:, None] + half[:, None] * np.array([-1.0, 0.0, 1.0])[None, :]).ravel()
    extra = extra[(extra >= f_min) & (extra <= f_max)]
    return np.unique(np.concatenate([base, extra]))


def block_eigenvalues(modes: RailModes, speed: float, damping: bool = True) -> np.ndarray:
    """Eigenvalues lambda of Eq. (24) (state-space, per block), concatenated.

    damping=False drops all damping terms (C_W and the circulatory V C~_W: bedding and, if
    any, the rail's modal damping).
    """
    mm = modal_matrices(modes)
    out = []
    for sl in block_slices(modes):
        n = sl.stop - sl.start
        C = (mm["C_W"][sl, sl].toarray() if damping else 0) - speed * mm["M_tilde"][sl, sl]
        K = (np.diag(modes.omega[sl] ** 2)
             - (speed if damping else 0.0) * mm["C_W_tilde"][sl, sl]
             - speed**2 * mm["M_hat"][sl, sl])
        C = np.asarray(C if not sp.issparse(C) else C.toarray())
        K = np.asarray(K if not sp.issparse(K) else K.toarray())
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
        out.append(np.linalg.eigvals(A))
    return np.concatenate(out) if out else np.zeros(0, dtype=complex)


def direct_receptance(mats, mesh, y: float, z: float, omega: np.ndarray, length: float,
                      j_max: int) -> np.ndarray:
    """Point receptance of the cyclic rail by direct forced solution (no modal reduction).

    A unit point force at (y, z, x = 0) is the Fourier series (1/L) sum_j e^{i k_j x}; each
    term is solved on the section, (K(k_j) + K_W + i w C_W - w^2 M) U_j = F / L, and the
    displacement at x = 0 is sum_j U_j for |j| <= j_max (complex Hermitian form). The force
    and the response are interpolated at the point with the same shape functions.
    """
    import scipy.sparse.linalg as spla

    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    nodes, N = interpolation_weights(mesh, y, z)
    n = mats.n_dof
    H = np.zeros((omega.size, 3, 3), dtype=complex)
    F = np.zeros((n, 3))
    for c in range(3):
        F[3 * nodes + c, c] = N
    for jj in range(-j_max, j_max + 1):
        k = 2 * np.pi * jj / length
        Kk = mats.stiffness_complex(k)
        for i, w in enumerate(omega):
            A = (Kk + 1j * w * mats.CW - (w * w) * mats.M).tocsc()
            U = spla.splu(A).solve(F.astype(complex) / length)
            H[i] += F.T @ U
    return H
