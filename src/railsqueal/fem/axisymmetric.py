"""Axisymmetric harmonic (Fourier) finite elements for an isotropic solid of revolution.

The body occupies a meridian section in the (r, y) half-plane (r >= 0 radial, y the axis of
revolution; for the wheelset y is the axle axis Y_T).  A 3D displacement field of
circumferential order n is separated as (DESIGN.md §5)

    "c" (symmetric) type   u_r = U_r cos nθ,  u_θ =  U_θ sin nθ,  u_y = U_y cos nθ
    "s" (antisymmetric)    u_r = U_r sin nθ,  u_θ = -U_θ cos nθ,  u_y = U_y sin nθ

with (U_r, U_θ, U_y)(r, y) interpolated by isoparametric 6-node triangles.  θ is right-handed
about +y (e_r × e_θ = e_y).  For n >= 1 both types have the same stiffness and mass, so one
2D eigenproblem gives a degenerate cos/sin pair of 3D modes.  For n = 0 the "c" type is the
radial/axial family (U_r, U_y) and the "s" type the torsional family (U_θ alone).

Strains (engineering shear) in cylindrical coordinates, e.g. Zienkiewicz & Taylor, "The Finite
Element Method", Vol. 1, 5th ed. (2000), ch. 15 "axisymmetric solids with non-symmetric
loads"; Wilson (1965) AIAA J. 3, 2269:

    ε_rr = U_r,r                        (× cos nθ for the "c" type)
    ε_θθ = (U_r + n U_θ)/r
    ε_yy = U_y,y
    γ_ry = U_r,y + U_y,r
    γ_rθ = U_θ,r − U_θ/r − n U_r/r      (× sin nθ)
    γ_θy = U_θ,y − n U_y/r

so B(n) = B0 + n B1 and K(n) = K00 + n (K01 + K10) + n² K11, assembled once for all n.  The
θ-integrals ∫cos² = ∫sin² = π (n >= 1) and ∫cos² 0θ = 2π (n = 0) are included, so the mass
matrix is the mass of the 3D body and an M-normalised eigenvector is a 3D mass-normalised mode
(∫ρ u·u dV = 1).

Regularity on the axis (r = 0): n = 0: U_r = U_θ = 0; n = 1: U_θ = −U_r, U_y = 0;
n >= 2: U_r = U_θ = U_y = 0 (single-valued, smooth Cartesian field at r = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from railsqueal.fem.eigen import eigenpairs_below

__all__ = [
    "AxisymmetricMatrices",
    "HarmonicModes",
    "assemble",
    "harmonic_system",
    "solve_harmonic",
    "rigid_body_fields",
    "theta_weights",
    "scalar_mass",
    "shape_functions_tri6",
]

_TWO_PI = 2.0 * np.pi


# ----------------------------------------------------------------------------- elements
def shape_functions_tri6(xi: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quadratic triangle shape functions and their (ξ, η) derivatives (gmsh node order:
    corners 0,1,2 then mid-sides of edges 0-1, 1-2, 2-0).  Returns N (g, 6), dN (g, 6, 2)."""
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    eta = np.atleast_1d(np.asarray(eta, dtype=float))
    L1, L2, L3 = 1.0 - xi - eta, xi, eta
    N = np.stack([L1 * (2 * L1 - 1), L2 * (2 * L2 - 1), L3 * (2 * L3 - 1),
                  4 * L1 * L2, 4 * L2 * L3, 4 * L3 * L1], axis=1)
    # dL/dξ = (-1, 1, 0), dL/dη = (-1, 0, 1)
    dxi = np.stack([-(4 * L1 - 1), 4 * L2 - 1, np.zeros_like(xi),
                    4 * (L1 - L2), 4 * L3, -4 * L3], axis=1)
    deta = np.stack([-(4 * L1 - 1), np.zeros_like(xi), 4 * L3 - 1,
                     -4 * L2, 4 * L2, 4 * (L1 - L3)], axis=1)
    return N, np.stack([dxi, deta], axis=2)


def triangle_rule(k: int = 4) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Collapsed (Duffy) Gauss–Legendre product rule on the unit triangle, k² points, exact
    for polynomials of degree <= 2k − 2 (Stroud 1971, "Approximate calculation of multiple
    integrals", §2.7).  Weights sum to 1/2 (the reference area)."""
    x, w = np.polynomial.legendre.leggauss(k)
    u = 0.5 * (x + 1.0)
    wu = 0.5 * w
    xi = np.repeat(u, k)
    t = np.tile(u, k)
    eta = (1.0 - xi) * t
    wt = np.repeat(wu, k) * np.tile(wu, k) * (1.0 - xi)
    return xi, eta, wt


def _isotropic_C(E: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """(ne, 6, 6) elasticity matrices for the strain order (rr, θθ, yy, ry, rθ, θy)."""
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    C = np.zeros((E.size, 6, 6))
    for i in range(3):
        for j in range(3):
            C[:, i, j] = lam
        C[:, i, i] = lam + 2 * mu
    for i in range(3, 6):
        C[:, i, i] = mu
    return C


# ----------------------------------------------------------------------------- assembly
@dataclass
class AxisymmetricMatrices:
    """Order-independent pieces of the harmonic stiffness and mass (no θ-weight applied).

    KN = (KN0, KN1, KN2): normal strains + γ_ry, so that K_N(n) = KN0 + n KN1 + n² KN2;
    KS likewise for the (γ_rθ, γ_θy) shears; Mbar: scalar nodal mass ∫ρ N_i N_j r dr dy.
    DOF numbering: node-major, 3 per node (U_r, U_θ, U_y).
    """

    nodes: np.ndarray
    tri6: np.ndarray
    KN: tuple
    KS: tuple
    Mbar: sp.csr_array
    axis_nodes: np.ndarray
    volume_weight: np.ndarray  # ∫ N_i r dr dy (scalar nodal), for loads
    mass_weight: np.ndarray    # ∫ ρ N_i r dr dy

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])


def _as_elem_array(v, ne: int, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (ne,)).copy()
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name}: expected positive finite values, got min {a.min()!r}")
    return a


def assemble(nodes: np.ndarray, tri6: np.ndarray, E, nu, rho, *, quad_order: int = 4,
             chunk: int = 4000) -> AxisymmetricMatrices:
    """Assemble the order-independent harmonic matrices on a tri6 meridian mesh.

    nodes : (N, 2) array of (r, y) in m, r >= 0; tri6 : (ne, 6) connectivity (gmsh order);
    E, nu, rho : scalars or per-element arrays (Pa, -, kg/m³).
    """
    nodes = np.asarray(nodes, dtype=float)
    tri6 = np.asarray(tri6, dtype=np.int64)
    if nodes.ndim != 2 or nodes.shape[1] != 2:
        raise ValueError(f"nodes: expected (N, 2) array of (r, y), got shape {nodes.shape}")
    if tri6.ndim != 2 or tri6.shape[1] != 6:
        raise ValueError(f"tri6: expected (ne, 6) connectivity, got shape {tri6.shape}")
    scale = float(np.ptp(nodes, axis=0).max())
    if nodes[:, 0].min() < -1e-9 * scale:
        raise ValueError(f"nodes: radial coordinate must be >= 0, min is {nodes[:, 0].min()!r}")
    ne = tri6.shape[0]
    E = _as_elem_array(E, ne, "E")
    nu = np.broadcast_to(np.asarray(nu, dtype=float), (ne,)).copy()
    if np.any(nu <= -1) or np.any(nu >= 0.5):
        raise ValueError(f"nu: expected -1 < nu < 0.5, got range [{nu.min()}, {nu.max()}]")
    rho = _as_elem_array(rho, ne, "rho")
    C = _isotropic_C(E, nu)

    xi, eta, wq = triangle_rule(quad_order)
    N, dN = shape_functions_tri6(xi, eta)  # (g,6), (g,6,2)
    ng = xi.size
    nn = nodes.shape[0]
    ndof = 3 * nn

    rows_l, cols_l = [], []
    vals = {k: [] for k in ("N0", "N1", "N2", "S0", "S1", "S2")}
    mrows, mcols, mvals = [], [], []
    vw = np.zeros(nn)
    mw = np.zeros(nn)
    for e0 in range(0, ne, chunk):
        conn = tri6[e0:e0 + chunk]
        nc = conn.shape[0]
        X = nodes[conn]  # (e,6,2)
        # Jacobian J[e,g,i,j] = d x_i / d ξ_j
        J = np.einsum("gaj,eai->egij", dN, X)
        det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
        if np.any(det <= 0):
            bad = e0 + int(np.nonzero((det <= 0).any(axis=1))[0][0])
            raise ValueError(f"tri6: element {bad} has a non-positive Jacobian (inverted or "
                             "badly curved element)")
        inv = np.empty_like(J)
        inv[..., 0, 0] = J[..., 1, 1] / det
        inv[..., 1, 1] = J[..., 0, 0] / det
        inv[..., 0, 1] = -J[..., 0, 1] / det
        inv[..., 1, 0] = -J[..., 1, 0] / det
        # dN/dx_i = dN/dξ_j (J^-1)_{j i}
        dNx = np.einsum("gaj,egji->egai", dN, inv)  # (e,g,6,2): [:,:,:,0]=∂/∂r, 1=∂/∂y
        r = np.einsum("ga,ea->eg", N, X[:, :, 0])
        if np.any(r <= 0):
            raise ValueError("nodes: a quadrature point has r <= 0 (element outside r >= 0)")
        wdet = wq[None, :] * det * r  # (e,g) includes the r of the volume element
        Nr = dNx[..., 0]
        Ny = dNx[..., 1]
        Nor = N[None, :, :] / r[:, :, None]  # (e,g,6)
        # B0, B1: (e,g,6 strains, 18 dofs) with dof = 3*a + comp (r=0, θ=1, y=2)
        B0 = np.zeros((nc, ng, 6, 18))
        B1 = np.zeros((nc, ng, 6, 18))
        ir = np.arange(6) * 3
        it = ir + 1
        iy = ir + 2
        B0[:, :, 0, ir] = Nr
        B0[:, :, 1, ir] = Nor
        B1[:, :, 1, it] = Nor
        B0[:, :, 2, iy] = Ny
        B0[:, :, 3, ir] = Ny
        B0[:, :, 3, iy] = Nr
        B0[:, :, 4, it] = Nr - Nor
        B1[:, :, 4, ir] = -Nor
        B0[:, :, 5, it] = Ny
        B1[:, :, 5, iy] = -Nor
        Ce = C[e0:e0 + nc]
        for grp, sl in (("N", slice(0, 4)), ("S", slice(4, 6))):
            Cg = Ce[:, sl, sl]
            b0 = B0[:, :, sl, :]
            b1 = B1[:, :, sl, :]
            CB0 = np.einsum("est,egtj->egsj", Cg, b0)
            CB1 = np.einsum("est,egtj->egsj", Cg, b1)
            k00 = np.einsum("eg,egsi,egsj->eij", wdet, b0, CB0)
            k01 = np.einsum("eg,egsi,egsj->eij", wdet, b0, CB1)
            k11 = np.einsum("eg,egsi,egsj->eij", wdet, b1, CB1)
            vals[grp + "0"].append(k00.ravel())
            vals[grp + "1"].append((k01 + k01.transpose(0, 2, 1)).ravel())
            vals[grp + "2"].append(k11.ravel())
        dofs = (3 * conn[:, :, None] + np.arange(3)[None, None, :]).reshape(nc, 18)
        rows_l.append(np.repeat(dofs, 18, axis=1).ravel())
        cols_l.append(np.tile(dofs, (1, 18)).ravel())
        rhoe = rho[e0:e0 + nc]
        me = np.einsum("eg,ga,gb->eab", wdet * rhoe[:, None], N, N)
        mrows.append(np.repeat(conn, 6, axis=1).ravel())
        mcols.append(np.tile(conn, (1, 6)).ravel())
        mvals.append(me.ravel())
        np.add.at(vw, conn.ravel(), np.einsum("eg,ga->ea", wdet, N).ravel())
        np.add.at(mw, conn.ravel(), np.einsum("eg,ga->ea", wdet * rhoe[:, None], N).ravel())

    rows = np.concatenate(rows_l)
    cols = np.concatenate(cols_l)

    def build(key):
        m = sp.coo_array((np.concatenate(vals[key]), (rows, cols)), shape=(ndof, ndof)).tocsr()
        m.sum_duplicates()
        return m

    KN = (build("N0"), build("N1"), build("N2"))
    KS = (build("S0"), build("S1"), build("S2"))
    Mbar = sp.coo_array((np.concatenate(mvals), (np.concatenate(mrows), np.concatenate(mcols))),
                        shape=(nn, nn)).tocsr()
    Mbar.sum_duplicates()
    axis = np.nonzero(nodes[:, 0] <= 1e-9 * scale)[0]
    return AxisymmetricMatrices(nodes=nodes, tri6=tri6, KN=KN, KS=KS, Mbar=Mbar,
                                axis_nodes=axis, volume_weight=vw, mass_weight=mw)


def scalar_mass(nodes: np.ndarray, tri6: np.ndarray, rho, *, quad_order: int = 4) -> sp.csr_array:
    """Scalar nodal mass ∫ρ N_i N_j r dr dy (no θ-weight) for per-element ρ (may be 0)."""
    nodes = np.asarray(nodes, dtype=float)
    tri6 = np.asarray(tri6, dtype=np.int64)
    rho = np.broadcast_to(np.asarray(rho, dtype=float), (tri6.shape[0],))
    xi, eta, wq = triangle_rule(quad_order)
    N, dN = shape_functions_tri6(xi, eta)
    X = nodes[tri6]
    J = np.einsum("gaj,eai->egij", dN, X)
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    r = np.einsum("ga,ea->eg", N, X[:, :, 0])
    me = np.einsum("eg,ga,gb->eab", wq[None] * det * r * rho[:, None], N, N)
    nn = nodes.shape[0]
    m = sp.coo_array((me.ravel(), (np.repeat(tri6, 6, axis=1).ravel(),
                                   np.tile(tri6, (1, 6)).ravel())), shape=(nn, nn)).tocsr()
    m.sum_duplicates()
    return m


def theta_weights(n: int, kind: str) -> tuple[float, float]:
    """(w_rz, w_t): ∫ over θ of the squared θ-function of the (U_r, U_y) components and of the
    U_θ component, for a field of order n and type kind ('c' or 's')."""
    if n < 0:
        raise ValueError(f"n: expected a circumferential order >= 0, got {n}")
    if kind not in ("c", "s"):
        raise ValueError(f"kind: expected 'c' or 's', got {kind!r}")
    if n >= 1:
        return np.pi, np.pi
    return (_TWO_PI, 0.0) if kind == "c" else (0.0, _TWO_PI)


def _reduction(mats: AxisymmetricMatrices, n: int, kind: str,
               fixed_nodes=None, zero_components=None) -> sp.csr_array:
    """Sparse map T (3N × n_free) from free DOFs to all DOFs, imposing the axis conditions,
    clamped nodes (all three components zero) and, for n = 0, the family (c: U_r, U_y;
    s: U_θ)."""
    nn = mats.n_nodes
    on_axis = np.zeros(nn, dtype=bool)
    on_axis[mats.axis_nodes] = True
    fixed = np.zeros(nn, dtype=bool)
    if fixed_nodes is not None:
        fixed[np.asarray(fixed_nodes, dtype=np.int64)] = True
    zc = np.zeros((nn, 3), dtype=bool)
    if zero_components is not None:
        zc = np.asarray(zero_components, dtype=bool).reshape(nn, 3)
    rows, cols, vals = [], [], []
    k = 0
    for a in range(nn):
        if fixed[a]:
            continue
        if n == 0:
            comps = (0, 2) if kind == "c" else (1,)
            for c in comps:
                if (on_axis[a] and c in (0, 1)) or zc[a, c]:
                    continue
                rows.append(3 * a + c)
                cols.append(k)
                vals.append(1.0)
                k += 1
        elif n == 1 and on_axis[a]:
            # U_θ = -U_r, U_y = 0
            if zc[a, 0] or zc[a, 1]:
                continue
            rows += [3 * a, 3 * a + 1]
            cols += [k, k]
            vals += [1.0, -1.0]
            k += 1
        elif on_axis[a]:
            continue
        else:
            for c in range(3):
                if zc[a, c]:
                    continue
                rows.append(3 * a + c)
                cols.append(k)
                vals.append(1.0)
                k += 1
    return sp.csr_array((np.array(vals), (np.array(rows), np.array(cols))), shape=(3 * nn, k))


def harmonic_system(mats: AxisymmetricMatrices, n: int, kind: str = "c", fixed_nodes=None,
                    zero_components=None):
    """Reduced (K, M, T) of order n and type kind, θ-weights included (3D body mass).

    The full-DOF amplitude vector is x = T x_red.
    """
    w_rz, w_t = theta_weights(n, kind)
    if n >= 1:
        wN = wS = np.pi
    else:
        wN, wS = (_TWO_PI, 0.0) if kind == "c" else (0.0, _TWO_PI)
    K = (wN * (mats.KN[0] + n * mats.KN[1] + n * n * mats.KN[2])
         + wS * (mats.KS[0] + n * mats.KS[1] + n * n * mats.KS[2]))
    cw = np.tile(np.array([w_rz, w_t, w_rz]), mats.n_nodes)
    M = sp.kron(mats.Mbar, sp.eye_array(3), format="csr")
    M = sp.diags_array(np.sqrt(cw)) @ M @ sp.diags_array(np.sqrt(cw))
    T = _reduction(mats, n, kind, fixed_nodes, zero_components)
    Kr = (T.T @ K @ T).tocsc()
    Mr = (T.T @ M @ T).tocsc()
    Kr = 0.5 * (Kr + Kr.T)
    Mr = 0.5 * (Mr + Mr.T)
    return Kr, Mr, T


def rigid_body_fields(mats: AxisymmetricMatrices, n: int, kind: str = "c") -> np.ndarray:
    """Exact rigid-body amplitude fields (3N × k) of order n (free body):
    n = 0 'c': axial translation; n = 0 's': rotation about the axis (U_θ = r);
    n = 1: translation (U_r, U_θ, U_y) = (1, −1, 0) and tilt (−y, y, r); n >= 2: none."""
    r, y = mats.nodes[:, 0], mats.nodes[:, 1]
    nn = mats.n_nodes
    out = []
    if n == 0 and kind == "c":
        f = np.zeros((nn, 3))
        f[:, 2] = 1.0
        out.append(f)
    elif n == 0:
        f = np.zeros((nn, 3))
        f[:, 1] = r
        out.append(f)
    elif n == 1:
        f = np.zeros((nn, 3))
        f[:, 0], f[:, 1] = 1.0, -1.0
        out.append(f)
        g = np.zeros((nn, 3))
        g[:, 0], g[:, 1], g[:, 2] = -y, y, r
        out.append(g)
    if not out:
        return np.zeros((3 * nn, 0))
    return np.stack([f.ravel() for f in out], axis=1)


# ----------------------------------------------------------------------------- eigen
@dataclass
class HarmonicModes:
    """Modes of one order n and type: omega2 (m,), U (N, 3, m) full amplitudes (mass-normalised
    in the 3D sense), n, kind, n_rigid (leading entries that are exact rigid-body modes)."""

    n: int
    kind: str
    omega2: np.ndarray
    U: np.ndarray
    n_rigid: int = 0
    #: max relative eigen-residual |K v - w M v| / |w M v| of the elastic modes (0: none)
    residual_max: float = 0.0

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.omega2, 0.0)) / _TWO_PI


def _sign_weights(size: int) -> np.ndarray:
    return np.random.default_rng(20181).standard_normal(size)


def _normalise_signs(X: np.ndarray) -> np.ndarray:
    w = _sign_weights(X.shape[0])
    s = np.sign(w @ X)
    s[s == 0] = 1.0
    return X * s


def solve_harmonic(mats: AxisymmetricMatrices, n: int, kind: str = "c", *,
                   f_max_hz: float, free_body: bool = True, dense_limit: int = 400,
                   sigma_hz: float = -10.0, k_start: int = 24,
                   rigid_tol_hz: float = 1.0, fixed_nodes=None,
                   zero_components=None) -> HarmonicModes:
    """All modes of order n (type kind) with f <= f_max_hz.

    Shift-invert Lanczos (ARPACK, scipy.sparse.linalg.eigsh with a single sparse LU of
    K − σM, σ = −(2π sigma_hz)², fixed start vector) enlarging the number of requested modes
    until the largest one exceeds f_max; dense LAPACK for small systems.  Zero-frequency modes
    of a free body are replaced by the exact rigid-body fields (M-orthonormalised: translation
    first), so they are canonical and exact.  Signs: w·x > 0 for a fixed pseudo-random w.
    """
    if not np.isfinite(f_max_hz) or f_max_hz <= 0:
        raise ValueError(f"f_max_hz: expected a positive frequency, got {f_max_hz!r}")
    if fixed_nodes is not None and len(fixed_nodes) > 0:
        free_body = False
    K, M, T = harmonic_system(mats, n, kind, fixed_nodes, zero_components)
    ndof = K.shape[0]
    lam_max = (_TWO_PI * f_max_hz) ** 2
    if ndof == 0:
        return HarmonicModes(n, kind, np.zeros(0), np.zeros((mats.n_nodes, 3, 0)))
    if ndof <= dense_limit:
        w, V = sla.eigh(K.toarray(), M.toarray(), subset_by_value=(-np.inf, lam_max))
    else:
        sigma = -((_TWO_PI * sigma_hz) ** 2) if sigma_hz < 0 else (_TWO_PI * sigma_hz) ** 2
        lu = spla.splu((K - sigma * M).tocsc(), permc_spec="MMD_AT_PLUS_A")
        op = spla.LinearOperator((ndof, ndof), matvec=lu.solve, dtype=float)
        v0 = np.random.default_rng(4).standard_normal(ndof)
        w, V = eigenpairs_below(K, M, lam_max, sigma=sigma, v0=v0, k_start=k_start, OPinv=op)
    # rigid-body modes
    n_rigid = 0
    if free_body:
        Rf = rigid_body_fields(mats, n, kind)
        if zero_components is not None and Rf.shape[1]:
            # keep only the rigid fields compatible with the zeroed components (symmetry)
            zc = np.asarray(zero_components, dtype=bool).ravel()
            ok = np.abs(Rf[zc]).max(axis=0, initial=0.0) <= 1e-12 * np.abs(Rf).max(axis=0)
            Rf = Rf[:, ok]
        if Rf.shape[1]:
            # express in reduced DOFs (the fields satisfy the axis conditions)
            Tpinv_diag = np.asarray(abs(T).sum(axis=0)).ravel()
            Rr = (T.T @ Rf) / Tpinv_diag[:, None]
            # M-orthonormalise (Gram–Schmidt in the given order)
            cols = []
            for j in range(Rr.shape[1]):
                v = Rr[:, j].copy()
                for c in cols:
                    v -= (c @ (M @ v)) * c
                v /= np.sqrt(v @ (M @ v))
                cols.append(v)
            Rr = np.stack(cols, axis=1)
            n_rigid = Rr.shape[1]
            f_rigid = np.sqrt(np.abs(w)) / _TWO_PI
            is_rigid = f_rigid < rigid_tol_hz
            if int(is_rigid.sum()) != n_rigid:
                raise RuntimeError(
                    f"order n={n} ({kind}): found {int(is_rigid.sum())} modes below "
                    f"{rigid_tol_hz} Hz, expected {n_rigid} rigid-body modes of a free body")
            V = np.concatenate([Rr, V[:, ~is_rigid]], axis=1)
            w = np.concatenate([np.zeros(n_rigid), w[~is_rigid]])
            # keep elastic modes M-orthogonal to the exact rigid ones
            P = Rr.T @ (M @ V[:, n_rigid:])
            V[:, n_rigid:] -= Rr @ P
    # M-normalise (ARPACK/LAPACK already do; re-normalise after the projection)
    nrm = np.sqrt(np.einsum("ij,ij->j", V, M @ V))
    V = V / nrm
    U = (T @ V).reshape(mats.n_nodes, 3, -1)
    Uf = _normalise_signs(U.reshape(3 * mats.n_nodes, -1)).reshape(U.shape)
    return HarmonicModes(n=n, kind=kind, omega2=np.asarray(w), U=Uf, n_rigid=n_rigid,
                         residual_max=eigen_residual(K, M, w[n_rigid:], V[:, n_rigid:]))


def eigen_residual(K, M, lam: np.ndarray, V: np.ndarray) -> float:
    """Max relative residual |K v - λ M v| / |λ M v| over the columns (0 for none): the
    convergence figure of an eigen-solve that the stage logs report."""
    lam = np.asarray(lam, dtype=float)
    if lam.size == 0:
        return 0.0
    MV = M @ V
    R = K @ V - MV * lam[None, :]
    den = np.maximum(np.abs(lam) * np.linalg.norm(MV, axis=0), np.finfo(float).tiny)
    return float(np.max(np.linalg.norm(R, axis=0) / den))
