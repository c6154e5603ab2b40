"""Wheelset modes below f_max from the harmonic axisymmetric FE model, with labels.

Orders n = 0, 1, 2, ... are solved until an order n >= 1 has no mode below f_max (the lowest
frequency of an order grows with n once the wheel's (n, 0, a) branch dominates).  n = 0 gives
the radial/axial ('c') and torsional ('s') families; n >= 1 gives one 2D eigenproblem whose
eigenvectors are used twice, as the cos ('c') and the sin ('s') partner (DESIGN.md §5).

Labels as in the paper's Table 6: (n, m, a/r) with n nodal diameters, m nodal circles on the
wheel web and 'a'/'r' the axial (out-of-plane) / radial (in-plane) family, from the rigid
translation of the rim section (or the web's motion when the rim section mainly rotates; 't'
for circumferential rim motion, e.g. torsion) — see :func:`label_modes`; and the dominating
part from the kinetic energy fractions of axle, wheels and discs ('combined' when none exceeds
60 %).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from railsqueal.fem import axisymmetric as ax

__all__ = ["ModalBasis", "compute_modes", "label_modes", "mode_shapes_at", "rim_section_motion",
           "tread_points", "web_line"]


@dataclass
class ModalBasis:
    """3D modes of a body of revolution, sorted by frequency.

    n (m,), kind (m,) 0 = cos ('c'), 1 = sin ('s'); omega2 (m,); U (N, 3, m) amplitudes
    (U_r, U_θ, U_y) — the 3D field is U_p(r, y) h_p(θ) with h = (cos, sin, cos) nθ for 'c' and
    (sin, −cos, sin) nθ for 's'; rigid (m,) True for the exact rigid-body modes;
    partner (m,) index of the cos/sin partner (itself for n = 0).
    """

    nodes: np.ndarray
    n: np.ndarray
    kind: np.ndarray
    omega2: np.ndarray
    U: np.ndarray
    rigid: np.ndarray
    partner: np.ndarray
    Mbar: object
    info: dict = field(default_factory=dict)

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.sqrt(np.maximum(self.omega2, 0.0)) / (2 * np.pi)

    @property
    def n_modes(self) -> int:
        return int(self.n.size)


def _expand_mirror(hm: ax.HarmonicModes, mirror: np.ndarray, n_half: int, parity: int):
    """Half-mesh modes -> full-mesh modes (mass-normalised over the full body)."""
    k = hm.omega2.size
    U = np.zeros((mirror.size, 3, k))
    U[:n_half] = hm.U / np.sqrt(2.0)
    P = np.array([parity, parity, -parity], dtype=float)[None, :, None]
    U[mirror[:n_half]] = P * hm.U / np.sqrt(2.0)
    U[:n_half] = hm.U / np.sqrt(2.0)  # plane nodes: both writes agree (zeroed components)
    return ax.HarmonicModes(n=hm.n, kind=hm.kind, omega2=hm.omega2, U=U, n_rigid=hm.n_rigid)


def compute_modes(mats: ax.AxisymmetricMatrices, f_max_hz: float, *, n_max: int = 80,
                  free_body: bool = True, symmetry: dict | None = None,
                  progress=None) -> ModalBasis:
    """All 3D modes with f <= f_max_hz (rigid-body modes included).

    ``symmetry``: for a mesh that is exactly mirror-symmetric about y = 0 (see
    :func:`railsqueal.wheelset.mesh.mesh_wheelset`), ``{"mats_half": matrices of the half mesh
    (the first n_half nodes), "mirror": (N,) mirror node map}``: each order is solved on the half
    mesh twice, with the symmetric (U_y = 0 on y = 0) and the antisymmetric (U_r = U_θ = 0)
    conditions — half the size, and the nearly degenerate pairs of the two wheels separated.
    ``progress``: optional :class:`railsqueal.progress.Progress`, advanced once per order with
    its mode count and eigen-residual (``info["residual_max"]`` holds the largest).
    """
    if not (np.isfinite(f_max_hz) and f_max_hz > 0):
        raise ValueError(f"f_max_hz: expected a positive frequency, got {f_max_hz!r}")
    blocks = []
    n = 0
    per_order = {}
    if symmetry is not None:
        mh = symmetry["mats_half"]
        mirror = np.asarray(symmetry["mirror"])
        nh = mh.n_nodes
        plane = np.abs(mh.nodes[:, 1]) == 0.0
        zc = {+1: np.zeros((nh, 3), dtype=bool), -1: np.zeros((nh, 3), dtype=bool)}
        zc[+1][plane, 2] = True
        zc[-1][plane, 0] = True
        zc[-1][plane, 1] = True
    res_max = 0.0
    while True:
        kinds = ("c", "s") if n == 0 else ("c",)
        count = 0
        res_n = 0.0
        for kind in kinds:
            if symmetry is None:
                hm = ax.solve_harmonic(mats, n, kind, f_max_hz=f_max_hz, free_body=free_body)
                blocks.append(hm)
                count += hm.omega2.size
                res_n = max(res_n, hm.residual_max)
            else:
                for parity in (+1, -1):
                    hh = ax.solve_harmonic(mh, n, kind, f_max_hz=f_max_hz, free_body=free_body,
                                           zero_components=zc[parity])
                    blocks.append(_expand_mirror(hh, mirror, nh, parity))
                    count += hh.omega2.size
                    res_n = max(res_n, hh.residual_max)
        per_order[n] = count
        res_max = max(res_max, res_n)
        if progress is not None:
            progress.update(1, f"n = {n}: {count} modes, residual {res_n:.1e}")
        if n >= 1 and count == 0:
            break
        n += 1
        if n > n_max:
            raise RuntimeError(f"order n = {n_max} still has modes below {f_max_hz} Hz; "
                               "increase n_max")
    ns, kinds, w2, cols, rig, src = [], [], [], [], [], []
    for ib, hm in enumerate(blocks):
        for j in range(hm.omega2.size):
            types = (0 if hm.kind == "c" else 1,) if hm.n == 0 else (0, 1)
            for t in types:
                ns.append(hm.n)
                kinds.append(t)
                w2.append(hm.omega2[j])
                cols.append(hm.U[:, :, j])
                rig.append(j < hm.n_rigid)
                src.append((ib, j))
    w2 = np.array(w2)
    ns = np.array(ns)
    kinds = np.array(kinds)
    rig = np.array(rig)
    # canonical order: frequency, then n, then cos before sin (partners have equal ω²)
    order = np.lexsort((kinds, ns, np.round(w2, 6)))
    U = np.stack([cols[i] for i in order], axis=2)
    ns, kinds, w2, rig = ns[order], kinds[order], w2[order], rig[order]
    w2 = np.where(rig, 0.0, w2)
    src = [src[i] for i in order]
    key = {}
    for i, s_ in enumerate(src):
        key.setdefault(s_, []).append(i)
    partner = np.arange(ns.size)
    for idx in key.values():
        if len(idx) == 2:
            partner[idx[0]], partner[idx[1]] = idx[1], idx[0]
    return ModalBasis(nodes=mats.nodes, n=ns, kind=kinds, omega2=w2, U=U, rigid=rig,
                      partner=partner, Mbar=mats.Mbar,
                      info={"modes_per_order": per_order, "f_max_hz": float(f_max_hz),
                            "n_orders": n, "residual_max": res_max})


# ----------------------------------------------------------------------------- labels
def _interp_on_line(nodes, tri6, values, pts):
    """Values (N, k) interpolated at points (p, 2) with the tri6 shape functions.  The element
    is found from straight-sided barycentric coordinates (least violation, so a point on a
    curved boundary outside its chord is found), then the isoparametric map is inverted by
    Newton's method, so points on the curved tread are evaluated exactly."""
    from scipy.spatial import cKDTree

    cent = nodes[tri6[:, :3]].mean(axis=1)
    tree = cKDTree(cent)
    out = np.full((len(pts), values.shape[1]), np.nan)
    X = nodes[tri6]
    for ip, p in enumerate(np.asarray(pts, dtype=float)):
        _, cand = tree.query(p, k=min(12, len(cent)))
        best, best_v = None, np.inf
        for e in np.atleast_1d(cand):
            a, b, c = X[e, 0], X[e, 1], X[e, 2]
            T = np.array([b - a, c - a]).T
            xi, eta = np.linalg.solve(T, p - a)
            viol = max(-xi, -eta, xi + eta - 1.0)
            if viol < best_v:
                best, best_v = (e, xi, eta), viol
            if viol <= 1e-9:
                break
        e, xi, eta = best
        for _ in range(8):  # Newton on the isoparametric (curved) map x(ξ, η) = p
            N, dN = ax.shape_functions_tri6(np.array([xi]), np.array([eta]))
            res = N[0] @ X[e] - p
            if np.abs(res).max() < 1e-13:
                break
            J = X[e].T @ dN[0]
            dxi, deta = np.linalg.solve(J, -res)
            xi, eta = xi + dxi, eta + deta
        N, _ = ax.shape_functions_tri6(np.array([xi]), np.array([eta]))
        out[ip] = N[0] @ values[tri6[e]]
    return out


def mode_shapes_at(basis: ModalBasis, tri6: np.ndarray, points_ry, theta):
    """Φ and Φ,θ at spatial points (r, y, θ): arrays (p, 3, m) of trajectory-frame Cartesian
    components (X_T, Y_T, Z_T); θ = 0 is the bottom of the wheel (DESIGN.md §5 convention of
    :mod:`railsqueal.wheelset.rotation`)."""
    from railsqueal.wheelset.rotation import cartesian_from_meridian

    pts = np.atleast_2d(np.asarray(points_ry, dtype=float))
    th = np.broadcast_to(np.asarray(theta, dtype=float), (pts.shape[0],))
    m = basis.n_modes
    Uflat = basis.U.reshape(basis.U.shape[0], 3 * m)
    Up = _interp_on_line(basis.nodes, tri6, Uflat, pts).reshape(len(pts), 3, m)
    phi, dphi = cartesian_from_meridian(Up, basis.n, basis.kind, th)
    return phi, dphi


def tread_points(geometry, s_m, side: int) -> np.ndarray:
    """(p, 2) meridian points (r, y) on the tread of the wheel on side +1 (+Y_T) or −1."""
    from railsqueal.geometry.profiles import s1002_offset

    s = np.atleast_1d(np.asarray(s_m, dtype=float))
    if side not in (-1, 1):
        raise ValueError(f"side: expected +1 or -1, got {side!r}")
    r = geometry.nominal_radius_m + np.asarray(s1002_offset(s))
    y = side * (geometry.taping_line_half_distance_m + s)
    return np.column_stack([r, y])


def rim_section_motion(nodes: np.ndarray, tri6: np.ndarray, rho, U: np.ndarray,
                       elements: np.ndarray) -> dict:
    """Rigid-section decomposition of the motion of one rim (a set of meridian elements).

    The mass-weighted least-squares fit of a rigid motion of the rim's meridian section to the
    mode amplitudes U (N, 3, k) = (U_r, U_θ, U_y): a translation T = (T_r, T_θ, T_y), the
    ρ r dA-weighted mean of each component over the section (r dA: the axisymmetric volume
    element, so these are 3D mass averages), and a rotation β of the section about the
    circumferential direction e_θ through its centroid (r_c, y_c), defined by the rigid field
    (U_r, U_y) = β (y − y_c, −(r − r_c)).  With the centroid as pivot the four fields are
    orthogonal in the mass inner product, so

        T_c = ∫ρ U_c dV / m,   β = ∫ρ [U_r (y − y_c) − U_y (r − r_c)] dV / J,
        J = ∫ρ [(r − r_c)² + (y − y_c)²] dV,

    and the kinetic-energy-like quantities m T_c² (translation), J β² (rotation) and the
    remainder (deformation of the section) add up to the rim's ∫ρ |U|² dV (per unit θ-weight:
    the common factor ∫h² dθ of a harmonic is left out, it cancels in every ratio).

    Returns ``{"mass": m, "centroid": (r_c, y_c), "J": J, "T": (3, k), "beta": (k,),
    "E_translation": (3, k), "E_rotation": (k,), "E_total": (k,)}``.
    """
    sel = np.zeros(tri6.shape[0], dtype=bool)
    sel[np.asarray(elements)] = True
    rho = np.broadcast_to(np.asarray(rho, dtype=float), (tri6.shape[0],))
    M = ax.scalar_mass(nodes, tri6, np.where(sel, rho, 0.0))
    one = np.ones(nodes.shape[0])
    m = float(one @ (M @ one))
    if not m > 0:
        raise ValueError("elements: the selected rim elements have no mass; expected the "
                         "elements of one wheel rim")
    rc = float(one @ (M @ nodes[:, 0])) / m
    yc = float(one @ (M @ nodes[:, 1])) / m
    dr, dy = nodes[:, 0] - rc, nodes[:, 1] - yc
    J = float(dr @ (M @ dr) + dy @ (M @ dy))
    MU = np.stack([M @ U[:, c, :] for c in range(3)], axis=1)  # (N, 3, k)
    T = np.einsum("n,nck->ck", one, MU) / m
    beta = (dy @ MU[:, 0, :] - dr @ MU[:, 2, :]) / J
    e_tot = np.einsum("nck,nck->k", U, MU)
    return {"mass": m, "centroid": (rc, yc), "J": J, "T": T, "beta": beta,
            "E_translation": m * T**2, "E_rotation": J * beta**2, "E_total": e_tot}


def web_line(geometry, samples: int = 40) -> dict:
    """Centre line of the +Y wheel's (straight, tapered) web from the hub to the rim: points
    (p, 2) (r, y), unit tangent and normal (r, y components), and the weights t(s) r ds of the
    mid-surface integral ∫ρ t |u|² r ds (trapezoid rule; t the local web thickness, linear from
    ``web_thickness_hub_m`` to ``web_thickness_rim_m`` as in :func:`build_regions`)."""
    g = geometry
    y_tl = g.taping_line_half_distance_m
    a = np.array([g.hub_outer_radius_m, y_tl + g.web_s_hub_m])
    b = np.array([g.rim_inner_radius_m, y_tl + g.web_s_rim_m])
    t = np.linspace(0.0, 1.0, samples)
    pts = a[None, :] + t[:, None] * (b - a)[None, :]
    length = float(np.linalg.norm(b - a))
    tang = (b - a) / length
    normal = np.array([-tang[1], tang[0]])
    thick = g.web_thickness_hub_m + t * (g.web_thickness_rim_m - g.web_thickness_hub_m)
    w = thick * pts[:, 0] * length / (samples - 1)
    w[[0, -1]] *= 0.5
    return {"points": pts, "tangent": tang, "normal": normal, "weights": w}


def label_modes(basis: ModalBasis, wmesh, *, web_samples: int = 40,
                part_threshold: float = 0.6, sign_tol: float = 0.05,
                translation_min: float = 0.2) -> dict:
    """Labels (n, m, a/r/t) and dominating part per mode, computed from the shapes (the
    classification of the paper's Table 6, Giner-Navarro et al. 2018 §5.3).

    **m** (nodal circles): sign changes of U_y along the web centre line of the +Y wheel from
    the hub to the rim, continued by one point at the rim centre (samples with
    |U_y| < sign_tol·max ignored).

    **direction** a/r/t — the usual wheel-mode families (Thompson 2009, *Railway Noise and
    Vibration*, Elsevier, the chapter on wheel vibration = the paper's ref. [4]; Thompson &
    Jones 2002, J. Sound Vib. 253, 401–419 = ref. [19]; quoted from the literature as known,
    the texts were not retrievable with the search tool): *axial* modes are the out-of-plane
    family (axial motion of the rim, bending of the web), *radial* modes the in-plane family
    (radial motion of the rim, in-plane motion of the web), *circumferential* ('t') the
    in-plane family with tangential rim motion, which for n = 0 is torsion.  As in the theory
    of thin rings (Love, *A Treatise on the Mathematical Theory of Elasticity*, 4th ed. 1927,
    vibrations of a circular ring; the NAFEMS ring benchmark "in-plane and out-of-plane
    vibration"), the out-of-plane family couples the axial translation of a section with its
    rotation about the circumferential axis (twist), the in-plane family the radial with the
    tangential translation.  A wide rim (135 mm) that rotates about e_θ moves its
    faces radially by ±β·(y − y_c) without any radial displacement of the rim as a whole; a
    criterion on the raw rim energy of U_r, U_θ, U_y therefore calls the one-nodal-circle
    axial modes (web bending, rim rotating) 'r'.  Here the rim's motion is split by
    :func:`rim_section_motion` (both wheels summed) into the rigid translation (T_r, T_θ,
    T_y), the rotation β and the section's deformation, and

    1. n = 0 'sin' family (U_θ only): 't';
    2. if the translation carries at least ``translation_min`` of the rim's rigid-section
       energy (translation + rotation): the largest translation component, T_y -> 'a',
       T_r -> 'r', T_θ -> 't';
    3. otherwise (the rim section essentially rotates about its centroid): the web's family,
       'a' when the out-of-plane (web-normal) share of the web mid-line energy
       ∫ρ t |u|² r ds is >= 1/2, else 'r' or 't' by the larger in-plane part (U along the
       web line in the meridian plane, or U_θ).

    ``translation_min`` = 0.2 is a judgement, not fitted: the (n, 0, a) and (n, 1, a) wheel
    series are the same for any value (their largest rim translation is T_y); between 0.1
    and 0.3 a handful of mixed modes change (docs/validation/wheelset.md, "Comparison with
    the paper's Table 6").

    **part**: kinetic-energy fraction of axle / wheels / discs above ``part_threshold``, else
    'combined'.

    Returns ``m``, ``direction``, ``part``, ``energy_fraction`` (k, 3) and the diagnostics
    ``rim_translation_share`` (k, 3: T_r, T_θ, T_y energy / rim rigid-section energy),
    ``rim_rotation_share`` (k,), ``rim_rigid_share`` (k,: rigid-section / total rim energy)
    and ``web_out_of_plane_share`` (k,).
    """
    if not (0.0 <= translation_min <= 1.0):
        raise ValueError(f"translation_min: expected a fraction in [0, 1], got "
                         f"{translation_min!r}")
    g = wmesh.geometry
    y_tl = g.taping_line_half_distance_m
    U = basis.U
    k = basis.n_modes
    # ---- nodal circles on the +Y web (unchanged criterion)
    t = np.linspace(0.02, 1.0, web_samples)
    r_line = g.hub_outer_radius_m + t * (g.rim_inner_radius_m - g.hub_outer_radius_m)
    y_line = y_tl + g.web_s_hub_m + t * (g.web_s_rim_m - g.web_s_hub_m)
    r_rim = 0.5 * (g.rim_inner_radius_m + g.nominal_radius_m)
    pts = np.vstack([np.column_stack([r_line, y_line]),
                     [[r_rim, y_tl + 0.5 * (g.rim_outer_s_m - 0.07)]]])
    line = _interp_on_line(wmesh.nodes, wmesh.tri6, U[:, 2, :], pts)
    m_circ = np.zeros(k, dtype=np.int64)
    for j in range(k):
        v = line[:, j]
        v = v[np.isfinite(v)]
        mx = np.abs(v).max() if v.size else 0.0
        if mx == 0:
            continue
        v = v[np.abs(v) > sign_tol * mx]
        m_circ[j] = int(np.sum(np.sign(v[1:]) != np.sign(v[:-1])))
    # ---- energies by part
    part = wmesh.part
    e_part = np.zeros((3, k))
    for code in range(3):
        Mp = ax.scalar_mass(wmesh.nodes, wmesh.tri6, np.where(part == code, wmesh.rho, 0.0))
        e_part[code] = sum(np.einsum("nj,nj->j", U[:, c, :], Mp @ U[:, c, :])
                           for c in range(3))
    tot = e_part.sum(axis=0)
    frac = e_part / np.where(tot > 0, tot, 1.0)
    names = np.array(["axle", "wheel", "disc"])
    dom = np.where(frac.max(axis=0) > part_threshold, names[np.argmax(frac, axis=0)],
                   "combined")
    # ---- rim: rigid translation / rotation of each wheel's rim section
    rim_el = (part == 1) & _elements_in_rim(wmesh)
    widx = wmesh.wheel_index
    e_T = np.zeros((3, k))
    e_rot = np.zeros(k)
    e_rim = np.zeros(k)
    for w in np.unique(widx[rim_el]):
        rs = rim_section_motion(wmesh.nodes, wmesh.tri6, wmesh.rho, U,
                                np.nonzero(rim_el & (widx == w))[0])
        e_T += rs["E_translation"]
        e_rot += rs["E_rotation"]
        e_rim += rs["E_total"]
    e_rigid = e_T.sum(axis=0) + e_rot
    safe = np.where(e_rigid > 0, e_rigid, 1.0)
    share_T = e_T / safe
    share_rot = e_rot / safe
    # ---- web family: mid-line energies of both webs (the -Y web is the mirror image)
    wl = web_line(g, web_samples + 1)
    e_out = np.zeros(k)
    e_in = np.zeros(k)
    e_tan = np.zeros(k)
    for side in (1.0, -1.0):
        p = wl["points"] * np.array([1.0, side])
        tng = wl["tangent"] * np.array([1.0, side])
        nrm = wl["normal"] * np.array([1.0, side])
        W = _interp_on_line(wmesh.nodes, wmesh.tri6, U.reshape(U.shape[0], -1),
                            p).reshape(len(p), 3, k)
        W = np.nan_to_num(W)
        un = W[:, 0, :] * nrm[0] + W[:, 2, :] * nrm[1]
        ut = W[:, 0, :] * tng[0] + W[:, 2, :] * tng[1]
        wt = wl["weights"][:, None]
        e_out += (wt * un**2).sum(axis=0)
        e_in += (wt * ut**2).sum(axis=0)
        e_tan += (wt * W[:, 1, :] ** 2).sum(axis=0)
    e_web = e_out + e_in + e_tan
    web_oop = e_out / np.where(e_web > 0, e_web, 1.0)
    # ---- direction
    by_T = np.array(["r", "t", "a"])[np.argmax(e_T, axis=0)]
    by_web = np.where(web_oop >= 0.5, "a", np.where(e_in >= e_tan, "r", "t"))
    comp = np.where(share_T.sum(axis=0) >= translation_min, by_T, by_web)
    comp = np.where((basis.n == 0) & (basis.kind == 1), "t", comp)
    return {"m": m_circ, "direction": comp, "part": dom, "energy_fraction": frac.T,
            "rim_translation_share": share_T.T, "rim_rotation_share": share_rot,
            "rim_rigid_share": e_rigid / np.where(e_rim > 0, e_rim, 1.0),
            "web_out_of_plane_share": web_oop}


def _elements_in_rim(wmesh) -> np.ndarray:
    g = wmesh.geometry
    cent = wmesh.nodes[wmesh.tri6[:, :3]].mean(axis=1)
    return cent[:, 0] > g.rim_inner_radius_m
