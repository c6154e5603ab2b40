"""Elastic (non-Hertzian) equivalent contact of one wheel: the conformal flange-root region.

Why: in the rigid S1002/UIC60 1:40 geometry the outer wheel of a wheelset shifted by ~6 mm
touches the rail at a point of the flange root (γ ≈ 30°) while the rigid gap stays below
0.1 mm over the whole flange root and flank (s ≈ −31 … −38 mm, γ = 30 … 70°): the surfaces are
nearly conformal there, and the elastic approach of a ~60 kN contact (≈ 0.05–0.1 mm) is of the
size of that gap. A rigid contact-point search then jumps between two points; the real contact
is one long, non-elliptic patch whose centroid moves continuously. The paper's single contact
per wheel (Table 4: 33.4° on the outer wheel, positions between our two rigid points in
Table 2) is of that kind.

Method (per wheel, at a given lateral shift y and yaw ψ of the rigid placement):

1. The contact locus of the geometry stage (points of the wheel whose normal is perpendicular
   to the rail direction, Wang 1984) with its vertical gaps g(s) to the rail, s on the wheel
   profile, in the window |s − s_min| ≤ ``window`` around the rigid contact point.
2. Quasi-planar unrolling (the usual simplification of conformal wheel/rail contact, e.g.
   Piotrowski & Kik 2008, VSD 46, 27–48; Vollebregt & Segal 2014, VSD 52 suppl.): the lateral
   coordinate is the arc length σ of the locus in the cross-section plane, the longitudinal
   coordinate x runs along the rail; the undeformed normal separation is
   h(x, σ) = g(σ) cos γ(σ) + k(σ) (x − X(σ))² / 2, with γ(σ) the local contact angle, X(σ) the
   lead of the locus point (yaw) and k(σ) = cos γ_w / r the wheel's normal curvature in the
   rolling direction (the rail is straight).
3. The normal problem on that strip is solved exactly for a half-space (Kalker's discrete
   Boussinesq problem with the active-set iteration of
   :func:`railsqueal.contact.kalker_normal.solve_normal`); the approach δ is found such that the
   vertical resultant equals the reference wheel load Q (secant iterations on δ ∝ Q^{2/3}).
4. The equivalent contact is the locus point at the pressure centroid σ_c (its radius, rail
   position), with the normal of the force resultant ∫ p n dA, the longitudinal position the
   pressure centroid x_c, and the Hertz curvatures A, B of the ellipse with the same area and
   shape (ratio of second moments, sub-patch by sub-patch) as the elastic patch (so that a
   Hertz + Kalker law downstream sees a patch of the right size and shape and scales it with
   N^{1/3}, paper Eq. 25–27).

With constant curvatures (a Hertzian gap) the method returns Hertz's approach and ellipse to
the discretisation error (tested against the closed form); it is applied to every contact of
the table, so tread contacts, whose S1002/UIC60 gap is mildly non-Hertzian too (B within
~10 %), are treated alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from railsqueal.contact.hertz import hertz_semi_axes_nb
from railsqueal.contact.influence import dense_matrix, normal_kernel
from railsqueal.contact.kalker_normal import active_set_pressure

__all__ = ["ElasticPatch", "elastic_equivalent_point", "equivalent_curvatures", "wheel_patch"]


@dataclass
class ElasticPatch:
    """Result of the elastic normal solve of one wheel (SI)."""

    s: float  #: pressure-centroid position on the wheel profile, m
    x: float  #: pressure-centroid longitudinal position, m (track frame, relative to axle)
    normal: np.ndarray  #: unit direction of ∫ p n dA (into the wheel)
    normal_force: float  #: |∫ p n dA|, N
    approach: float  #: normal approach δ, m
    area: float  #: contact area, m²
    a: float  #: equivalent semi-axis along the rail, m
    b: float  #: equivalent semi-axis across (along σ), m
    s_extent: tuple  #: (s_min, s_max) of the contact area on the wheel profile, m
    n_elements: int  #: elements in contact


def equivalent_curvatures(a: float, b: float, N: float, estar: float) -> tuple[float, float]:
    """Hertz relative curvatures (A along a, B along b), 1/m, whose ellipse under N is a × b.

    Inverts :func:`railsqueal.contact.hertz.hertz_semi_axes_nb`: the shape ratio a/b fixes
    B/A (monotone, bisection on log(B/A)), the size then fixes A + B (a ∝ (A + B)^{-1/3}).
    """
    if not (a > 0.0 and b > 0.0 and N > 0.0):
        raise ValueError(f"equivalent_curvatures: a={a!r}, b={b!r}, N={N!r}: expected > 0")
    target = math.log(a / b)

    def ratio(lg):
        A = 1.0
        B = math.exp(lg)
        aa, bb, _, _, _ = hertz_semi_axes_nb(A, B, N, estar)
        return math.log(aa / bb)

    lo, hi = -12.0, 12.0
    flo = ratio(lo) - target
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        fm = ratio(mid) - target
        if (fm > 0.0) == (flo > 0.0):
            lo, flo = mid, fm
        else:
            hi = mid
    g = math.exp(0.5 * (lo + hi))
    aa, _, _, _, _ = hertz_semi_axes_nb(1.0, g, N, estar)
    scale = (aa / a) ** 3  # A + B scales as a^-3
    return scale, g * scale


def _equivalent_ellipse(x, sig, col, dx, dsigma):
    """Area and semi-axes (a along x, b along σ) of the ellipse equivalent to a contact area.

    The contact area (element centres x, σ; σ-column index ``col``) may consist of separate
    sub-patches along σ (e.g. flange root and flank, or tread and flange root, split by a gap
    of at least one empty column). Each sub-patch k gives the ratio a_k/b_k of the ellipse with
    its second moments (an ellipse has I_xx/I_σσ = (a/b)²); the equivalent ellipse has the total
    area and the area-weighted mean ratio, so that the separation between sub-patches does not
    stretch it.
    """
    cols = np.unique(col)
    breaks = np.flatnonzero(np.diff(cols) > 1)
    groups = np.split(cols, breaks + 1)
    area_tot = 0.0
    ratio_sum = 0.0
    for g in groups:
        m = np.isin(col, g)
        ar = float(m.sum()) * dx * dsigma
        ixx = float(np.var(x[m])) + dx * dx / 12.0
        iss = float(np.var(sig[m])) + dsigma * dsigma / 12.0
        area_tot += ar
        ratio_sum += ar * math.sqrt(ixx / iss)
    ratio = ratio_sum / area_tot
    return (area_tot, math.sqrt(area_tot * ratio / math.pi),
            math.sqrt(area_tot / (ratio * math.pi)))


def elastic_equivalent_point(s, sigma, gap_v, gamma, lead, k_roll, normals, wheel_load,
                             shear_modulus, poisson_ratio, dx, dsigma, h_max=0.25e-3,
                             normal_solver="dense"):
    """Elastic normal contact on the unrolled strip and its equivalent point (module doc).

    Parameters (arrays over the locus samples of the window, ordered by σ):
    s (m) wheel-profile position; sigma (m) arc length; gap_v (m) vertical rigid gap (≥ 0,
    0 at the rigid contact); gamma (rad) local contact angle (normal from Z_T); lead (m) X of
    the locus point; k_roll (1/m) rolling-direction wheel curvature; normals (n, 3) unit
    normals into the wheel; wheel_load (N) vertical load to carry; dx, dsigma (m) element size.
    ``normal_solver``: "dense" (the dense active set with Cholesky,
    :func:`railsqueal.contact.kalker_normal.active_set_pressure`) or "fft_cg" (the FFT
    conjugate gradient, :func:`railsqueal.contact.normal_cg.solve_normal_cg`; the same discrete
    problem, O(N log N) per iteration instead of the O(N³) factorisations).
    """
    if normal_solver not in ("dense", "fft_cg"):
        raise ValueError(f"curving.elastic_normal_solver = {normal_solver!r}: expected "
                         "'dense' or 'fft_cg'")
    sigma = np.asarray(sigma, float)
    if sigma.size < 3 or np.any(np.diff(sigma) <= 0.0):
        raise ValueError("elastic_equivalent_point: sigma must increase over >= 3 samples")
    if not wheel_load > 0.0:
        raise ValueError(f"wheel_load={wheel_load!r} N: expected > 0")
    gap_n = np.maximum(np.asarray(gap_v, float), 0.0) * np.cos(gamma)
    for _ in range(4):
        out = _patch(s, sigma, gap_n, lead, k_roll, normals, wheel_load, shear_modulus,
                     poisson_ratio, dx, dsigma, h_max, normal_solver)
        if out is not None:
            return out
        h_max *= 1.5
    raise RuntimeError(f"elastic contact wider than the candidate region (h_max={h_max} m)")


def _patch(s, sigma, gap_n, lead, k_roll, normals, wheel_load, shear_modulus, poisson_ratio,
           dx, dsigma, h_max, normal_solver="dense"):
    """One solve on the candidate elements with h < h_max; None if the contact reaches them."""
    sig_c = np.arange(sigma[0] + 0.5 * dsigma, sigma[-1], dsigma)
    gs = np.interp(sig_c, sigma, gap_n)
    keep = gs < h_max
    if not keep.any():
        raise ValueError("elastic_equivalent_point: no part of the window is near contact")
    j0, j1 = np.flatnonzero(keep)[[0, -1]]
    sig_c = sig_c[j0:j1 + 1]
    gs = gs[j0:j1 + 1]
    Xs = np.interp(sig_c, sigma, lead)
    ks = np.interp(sig_c, sigma, k_roll)
    half = np.sqrt(2.0 * np.maximum(h_max - gs, 0.0) / ks)
    x_lo = float(np.min(Xs - half))
    x_hi = float(np.max(Xs + half))
    n1 = max(3, int(math.ceil((x_hi - x_lo) / dx)))
    x_c = x_lo + (np.arange(n1) + 0.5) * (x_hi - x_lo) / n1
    dx_eff = (x_hi - x_lo) / n1
    n2 = sig_c.size
    H = gs[None, :] + 0.5 * ks[None, :] * (x_c[:, None] - Xs[None, :]) ** 2
    cand = H < h_max
    i1, i2 = np.nonzero(cand)
    h = H[i1, i2]
    nz = np.interp(sig_c, sigma, np.asarray(normals)[:, 2])
    dA = dx_eff * dsigma

    state = {"active": None, "p": None}
    if normal_solver == "fft_cg":
        from railsqueal.contact.grid import ContactGrid
        from railsqueal.contact.normal_cg import normal_operator, solve_normal_cg

        grid = ContactGrid(n1, n2, dx_eff, dsigma)
        op = normal_operator(grid, shear_modulus, poisson_ratio)
        H_full = np.where(cand, H, h_max)

        def vertical(delta):
            p_full, _ = solve_normal_cg(grid, H_full, delta, shear_modulus, poisson_ratio,
                                        mask=cand, operator=op, p0=state["p"])
            state["p"] = p_full
            p = p_full[i1, i2]
            return float(np.sum(p * nz[i2]) * dA), p
    else:
        A = dense_matrix(normal_kernel(n1, n2, dx_eff, dsigma, shear_modulus, poisson_ratio),
                         cand)

        def vertical(delta):
            p, ok = active_set_pressure(A, h, delta, state["active"], cholesky=True)
            if not ok:
                raise RuntimeError("elastic contact: the contact set did not settle")
            state["active"] = p > 0.0
            return float(np.sum(p * nz[i2]) * dA), p

    # secant on F^(2/3) ~ linear in δ (Hertz-like growth), from a Hertz-sized first guess
    d0 = 5e-5
    f0, p = vertical(d0)
    d1 = d0 * 2.0 if f0 <= 0.0 else d0 * (wheel_load / f0) ** (2.0 / 3.0)
    f1, p = vertical(d1)
    for _ in range(30):
        if abs(f1 - wheel_load) <= 1e-6 * wheel_load:
            break
        t0 = max(f0, 0.0) ** (2.0 / 3.0)
        t1 = max(f1, 0.0) ** (2.0 / 3.0)
        tq = wheel_load ** (2.0 / 3.0)
        d2 = d1 + (tq - t1) * (d1 - d0) / (t1 - t0) if t1 != t0 else 1.5 * d1
        if not d2 > 0.0:
            d2 = 0.5 * d1
        d0, f0 = d1, f1
        d1 = d2
        f1, p = vertical(d1)
    else:
        raise RuntimeError(f"elastic contact: approach for Q={wheel_load:.1f} N not found")
    if np.any(p[np.flatnonzero(h >= h_max * 0.9)] > 0.0) or d1 >= 0.9 * h_max:
        return None  # the contact reaches the edge of the candidate region: enlarge it
    w = p * dA
    ns = np.asarray(normals, float)
    nvec = np.stack([np.interp(sig_c, sigma, ns[:, c]) for c in range(3)], axis=1)
    Fvec = (w[:, None] * nvec[i2]).sum(axis=0)
    Fn = float(np.linalg.norm(Fvec))
    W = float(w.sum())
    sc = float(np.sum(w * sig_c[i2]) / W)
    xc = float(np.sum(w * x_c[i1]) / W)
    on = p > 0.0
    area, a, b = _equivalent_ellipse(x_c[i1[on]], sig_c[i2[on]], i2[on], dx_eff, dsigma)
    s_of = np.interp(sig_c[i2[on]], sigma, s)
    return ElasticPatch(s=float(np.interp(sc, sigma, s)), x=xc, normal=Fvec / Fn,
                        normal_force=Fn, approach=float(d1), area=area, a=a, b=b,
                        s_extent=(float(s_of.min()), float(s_of.max())),
                        n_elements=int(on.sum()))


def wheel_patch(geom, y: float, psi: float, side: int, wheel_load: float, material,
                window: float = 9.0e-3, elements_per_semi_axis: float = 6.0, sol=None,
                normal_solver: str = "dense"):
    """Elastic equivalent contact of wheel ``side`` (0 inner, 1 outer) of the rigid placement.

    ``geom``: :class:`railsqueal.geometry.contact.TrackWheelset`; ``material``: an object with
    ``shear_modulus``, ``poisson_ratio`` and ``estar``; ``sol``: the rigid solution
    (``solve_contact``) if already at hand. Returns (rigid ContactPoint, ElasticPatch,
    equivalent ContactPoint): the equivalent point is the locus point at the pressure centroid
    with the resultant's normal, the centroid's lead and the equivalent Hertz curvatures.
    ``normal_solver``: see :func:`elastic_equivalent_point`.
    """
    from dataclasses import replace

    from railsqueal.geometry import profiles as P
    from railsqueal.geometry.contact import _model, solve_contact

    m = _model(geom)
    sol = solve_contact(geom, y, psi) if sol is None else sol
    rigid = sol.primary[side]
    sel = np.abs(m.s - rigid.s) <= window
    s = m.s[sel]
    pts, Nw, _ = m.locus(side, s, m.F[sel], m.dF[sel], y, sol.z, sol.roll, psi)
    g, _ = m.gaps(side, pts)
    fin = np.isfinite(g)
    s, pts, Nw, g = s[fin], pts[fin], Nw[fin], g[fin]
    sgn = 1.0 if side == 0 else -1.0  # side frame: u = sgn·Y_T points to the rail's field side
    order = np.argsort(-sgn * pts[:, 1])
    s, pts, Nw, g = s[order], pts[order], Nw[order], g[order]
    g = g - float(g.min())
    d = np.hypot(np.diff(pts[:, 1]), np.diff(pts[:, 2]))
    sigma = np.concatenate([[0.0], np.cumsum(d)])
    keep = np.concatenate([[True], d > 0.0])
    s, pts, Nw, g, sigma = s[keep], pts[keep], Nw[keep], g[keep], sigma[keep]
    n_in = -Nw
    gamma = np.arctan2(-sgn * n_in[:, 1], n_in[:, 2])
    r = geom.r0 + P.s1002_offset(s)
    k_roll = np.cos(np.arctan(np.abs(P.s1002_slope(s)))) / r
    a_h, b_h, _, d_h, _ = hertz_semi_axes_nb(rigid.A, rigid.B, wheel_load / math.cos(
        rigid.gamma_track), material.estar)
    dx = min(a_h / elements_per_semi_axis, 0.6e-3)
    ds = min(b_h / elements_per_semi_axis, 0.5e-3)
    patch = elastic_equivalent_point(s, sigma, g, gamma, pts[:, 0], k_roll, n_in, wheel_load,
                                     material.shear_modulus, material.poisson_ratio, dx, ds,
                                     h_max=1.5 * d_h, normal_solver=normal_solver)
    eq = m.point(side, patch.s, y, sol.z, sol.roll, psi)
    n = patch.normal
    A, B = equivalent_curvatures(patch.a, patch.b, patch.normal_force, material.estar)
    eq = replace(eq, X=patch.x, gamma_track=float(np.arctan2(-sgn * n[1], n[2])),
                 gamma_rail=float(np.arctan2(-sgn * n[1], n[2])) - geom.delta, A=A, B=B,
                 normal=n.copy())
    return rigid, patch, eq

