"""Rigid wheelset-on-track contact geometry (S1002 wheels on UIC60 rails inclined 1:40).

Frames and signs: docs/conventions.md (summary). Track frame X_T forward, Y_T towards the curve
centre, Z_T up (DESIGN.md §4). The *inner* wheel/rail is the one on +Y_T. Each side is handled
in a mirrored "side frame" u = sgn·Y_T (sgn = +1 inner, -1 outer), so u points to the field
side of that rail. Roll phi is about +X_T (phi > 0 lifts the inner (+Y) end of the axle), yaw
psi about +Z_T (psi > 0 turns the rolling direction towards +Y_T, i.e. towards the curve centre).

Method
------
1. Rails: the UIC60 head (rail frame eta towards the field side, zeta down from the crown) is
   rotated by delta = atan(inclination) so that its axis tilts towards the track centre, and
   translated so that its highest point is at Z_T = 0 and its gauge face, ``gauge_depth`` below
   that level, is at u = gauge/2 (EN 13848-1 definition of the track gauge).
2. Wheels: the S1002 profile with the taping lines at ±(flange_back/2 + 0.070 m) on the axle.
   For a yawed and rolled wheelset each wheel is replaced by its *contact locus*: for every
   profile abscissa s the point of the wheel circle whose surface normal is perpendicular to the
   rail direction X_T (the contact-locus method of Wang 1984, as used by Vollebregt 2022,
   Vehicle System Dynamics 60(4), 1253-1291). At zero yaw the locus is the lowest generator of
   the wheel. The rail is a prism along X_T, so
   contact can only occur on the locus, and the problem becomes two-dimensional in (Y_T, Z_T).
3. Gaps: on each side the vertical distance g(s) = Z_wheel(s) − Z_rail(Y_wheel(s)) between the
   locus and the rail head. A vertical translation dz of the wheelset shifts every g by dz, so
   for a given roll phi the wheelset height is z = −min_s g_inner, and phi solves
   min g_inner(phi) = min g_outer(phi) (monotonic in phi; Brent's method). At the solution both
   wheels touch their rail with zero penetration; where the vertical gap is zero and a minimum
   the two surfaces are tangent, i.e. it is also the minimum-distance point.
4. Discrete minimum on the profile grid (spacing ``profile_spacing``), refined by the vertex of
   the parabola through the three neighbouring samples; the contact point and its data are then
   evaluated analytically on the profiles at the refined abscissa.
5. Two-point contact: the lowest *other* local minimum of g(s), at least
   ``two_point_min_separation`` away from the primary one on the wheel, is always reported
   (its gap, position, angle, radii, curvatures) and flagged as a contact when its gap is at
   most ``two_point_gap_tolerance``.

Curvatures for Hertz (convex positive; Johnson 1985, Contact Mechanics, §4.1, eq. 4.4-4.5):
wheel, rolling direction: the normal curvature of the wheel circle, cos(gamma_w)/r, i.e. the
principal radius r / cos(gamma_w) measured along the normal from the contact to the axle, with
gamma_w the angle of the profile normal from the wheel's radial plane; wheel, lateral: the
profile curvature -F''/(1+F'^2)^{3/2}; rail longitudinal: 0 (straight rail); rail lateral: the
head profile curvature. The relative curvature tensor 1/2 (K_wheel + K_rail) in the tangent
plane (basis x1 = rail direction, x2 = x3 × x1) has principal values A (direction nearer x1,
rolling) and B (nearer x2, lateral); A + B = 1/2 (sum of the four curvatures) and, for aligned
principal planes (zero yaw), A = cos(gamma_w) / (2 r) and B = (kappa_w,lat + kappa_r,lat) / 2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from railsqueal.geometry import profiles as P

__all__ = [
    "TrackWheelset",
    "ContactPoint",
    "WheelsetContact",
    "solve_contact",
    "contact_sweep",
    "SIDE_NAMES",
]

#: Side names in array order: index 0 = inner (+Y_T), index 1 = outer (-Y_T).
SIDE_NAMES = ("inner", "outer")
_SGN = (1.0, -1.0)


def _check(name, value, lo, hi, unit):
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name}={value!r}: expected a number in {unit}, not a string")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: expected a number in {unit}") from None
    if isinstance(value, bool) or not np.isfinite(v) or not (lo <= v <= hi):
        raise ValueError(f"{name}={value!r}: expected {lo} <= {name} <= {hi} {unit}")
    return v


@dataclass(frozen=True)
class TrackWheelset:
    """Nominal track and wheelset geometry (SI). Defaults: the paper / Manchester benchmark.

    Attributes: nominal rolling radius r0 at the taping line; track gauge measured
    ``gauge_depth`` below the top of rail; flange-back distance (inner faces of the flanges);
    rail inclination as a tangent (1:40 = 0.025, towards the track centre); profile grid spacing;
    two-point contact tolerances.
    """

    wheel_profile: str = "S1002"
    rail_profile: str = "UIC60"
    r0: float = 0.46
    gauge: float = 1.435
    gauge_depth: float = 0.014
    flange_back: float = 1.360
    inclination: float = 0.025
    profile_spacing: float = 1.0e-4
    two_point_gap_tolerance: float = 5.0e-5
    two_point_min_separation: float = 5.0e-3

    def __post_init__(self):
        if str(self.wheel_profile).upper() != "S1002":
            raise ValueError(f"wheel_profile={self.wheel_profile!r}: expected 'S1002'")
        if str(self.rail_profile).upper() not in ("UIC60", "60E1"):
            raise ValueError(f"rail_profile={self.rail_profile!r}: expected 'UIC60' or '60E1'")
        _check("nominal_rolling_radius_m", self.r0, 0.2, 0.8, "m")
        _check("gauge_m", self.gauge, 0.9, 2.0, "m")
        _check("gauge_measurement_depth_m", self.gauge_depth, 0.0, 0.030, "m")
        _check("flange_back_distance_m", self.flange_back, 0.8, 1.9, "m")
        _check("rail_inclination", self.inclination, 0.0, 0.1, "(tangent)")
        _check("profile_spacing_m", self.profile_spacing, 1e-6, 1e-3, "m")
        _check("two_point_gap_tolerance_m", self.two_point_gap_tolerance, 0.0, 1e-3, "m")
        _check("two_point_min_separation_m", self.two_point_min_separation, 1e-4, 0.05, "m")
        if self.gauge - self.flange_back < 0.02 or self.gauge - self.flange_back > 0.12:
            raise ValueError(
                f"gauge_m - flange_back_distance_m = {self.gauge - self.flange_back:.4f} m: "
                "expected 0.02 ... 0.12 m (the flanges must fit between the rails)"
            )

    @property
    def delta(self) -> float:
        """Rail inclination angle, rad."""
        return float(np.arctan(self.inclination))

    @property
    def taping_line(self) -> float:
        """Distance of each taping line from the wheelset centre, m (flange back at s=-0.070)."""
        return 0.5 * self.flange_back - P.S1002_S_MIN


@dataclass
class _Rail:
    """A rail placed in its side frame.

    u = U + eta cos d + zeta sin d,  Z = H + eta sin d - zeta cos d  (d = inclination angle).
    """

    U: float
    H: float
    c: float
    s: float
    u_lo: float
    u_hi: float
    height: object = None  #: cubic Hermite spline Z_rail(u) (exact slopes), for the gap search


def _rail_zeta(eta):
    a = np.abs(eta)
    return P._uic_eval(a, 0)


def _rail_dzeta(eta):
    a = np.abs(eta)
    return P._uic_eval(a, 1) * np.sign(eta)


def _place_rail(g: TrackWheelset) -> _Rail:
    d = g.delta
    c, s = np.cos(d), np.sin(d)
    # highest point of the inclined head: d/deta (eta s - zeta c) = 0 -> zeta' = tan d (crown)
    r = P.UIC60_RADII[0]
    eta_top = r * np.sin(d)
    if eta_top > P.UIC60_JOINTS[0]:
        raise ValueError(
            f"rail_inclination={g.inclination}: the highest point leaves the crown arc"
        )
    h_top = eta_top * s - float(_rail_zeta(np.array([eta_top]))[0]) * c

    def depth(eta):
        return h_top - (eta * s - float(_rail_zeta(np.array([eta]))[0]) * c) - g.gauge_depth

    ym = P.uic60_y_max()
    eta_g = brentq(depth, -ym, -eta_top, xtol=1e-14)
    u_g = eta_g * c + float(_rail_zeta(np.array([eta_g]))[0]) * s
    U = 0.5 * g.gauge - u_g
    H = -h_top
    ends = np.array([-ym, ym])
    u_ends = U + ends * c + _rail_zeta(ends) * s
    rail = _Rail(U=U, H=H, c=c, s=s, u_lo=float(u_ends[0]), u_hi=float(u_ends[1]))
    # dense table of the placed head, cut at every profile joint (C1 joints, exact slopes):
    # interpolation error ~ h^4 kappa^3 < 1e-15 m for h ~ 4 um away from joints, ~ h^2 dkappa
    # < 1e-9 m in the joint intervals
    eta = np.unique(np.concatenate([np.linspace(-ym, ym, 20001), -P.UIC60_JOINTS, P.UIC60_JOINTS]))
    zeta = _rail_zeta(eta)
    dzeta = _rail_dzeta(eta)
    u = U + eta * c + zeta * s
    zr = H + eta * s - zeta * c
    dz_du = (s - dzeta * c) / (c + dzeta * s)
    rail.height = CubicHermiteSpline(u, zr, dz_du, extrapolate=False)
    return rail


def _rail_eta_of_u(rail: _Rail, u):
    """Invert u(eta) (monotonic) by Newton; returns eta (clipped to the head) and a mask."""
    ym = P.uic60_y_max()
    w = u - rail.U
    inside = (u >= rail.u_lo) & (u <= rail.u_hi)
    eta = np.clip(w / rail.c, -ym, ym)
    for _ in range(30):
        f = eta * rail.c + _rail_zeta(eta) * rail.s - w
        df = rail.c + _rail_dzeta(eta) * rail.s
        step = f / df
        eta = np.clip(eta - step, -ym, ym)
        if np.max(np.abs(step[inside]), initial=0.0) < 1e-13:
            break
    return eta, inside


@dataclass
class ContactPoint:
    """Data of one contact point (SI, frames of docs/conventions.md)."""

    s: float  #: wheel lateral position from the taping line, m (negative towards the flange)
    eta: float  #: rail lateral position from the rail centre line, rail frame, m (+ field side)
    Y: float  #: lateral position in the track frame Y_T, m
    X: float  #: longitudinal position in the track frame (yaw lead/lag), m
    Z: float  #: height in the track frame (0 = top of rail), m
    rolling_radius: float  #: r0 + F(s), m
    gamma_track: float  #: contact angle from Z_T, rad, + when the normal tilts to track centre
    gamma_rail: float  #: contact angle from the inclined rail's Z axis, rad (same sign rule)
    gamma_wheel: float  #: angle of the profile normal from the wheel's radial plane, rad
    kappa_wheel_rolling: float  #: cos(gamma_wheel)/r, 1/m (convex +)
    kappa_wheel_lateral: float  #: profile curvature of the wheel, 1/m (convex +)
    kappa_rail_lateral: float  #: profile curvature of the rail head, 1/m (convex +)
    A: float  #: relative curvature, principal value nearer the rolling direction x1, 1/m
    B: float  #: relative curvature, principal value nearer the lateral direction x2, 1/m
    gap: float  #: vertical gap, m (0 for the primary point)
    normal: np.ndarray = field(default_factory=lambda: np.zeros(3))  #: unit normal into wheel


@dataclass
class WheelsetContact:
    """Solution for one lateral shift y and yaw psi."""

    y: float
    psi: float
    roll: float  #: wheelset roll angle phi, rad
    z: float  #: axle centre height in the track frame, m
    primary: tuple  #: (inner, outer) ContactPoint
    secondary: tuple  #: (inner, outer) ContactPoint or None
    two_point: tuple  #: (inner, outer) bool


class _Model:
    """Precomputed profile samples and placed rail for one TrackWheelset."""

    def __init__(self, g: TrackWheelset):
        self.g = g
        self.rail = _place_rail(g)
        n = int(np.ceil((P.S1002_S_MAX - P.S1002_S_MIN) / g.profile_spacing)) + 1
        s = np.linspace(P.S1002_S_MAX, P.S1002_S_MIN, n)
        # drop the vertical end of the flange back (never in contact, infinite slope)
        self.s = s[s > P.S1002_S_MIN + 0.5e-3]
        self.F = P.s1002_offset(self.s)
        self.dF = P.s1002_slope(self.s)

    # ---- kinematics ---------------------------------------------------------------------------
    @staticmethod
    def axle(phi, psi):
        cf, sf, cp, sp = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
        return np.array([-sp * cf, cp * cf, sf])

    def locus(self, side, s, F, dF, y, z, phi, psi):
        """Contact-locus points (X, Y, Z), unit outward normal of the wheel, and n_hat."""
        sgn = _SGN[side]
        ea = self.axle(phi, psi)
        t = sgn * (self.g.taping_line + s)  # signed axial coordinate of the profile point
        r = self.g.r0 + F
        drdt = sgn * dF
        ez = np.array([0.0, 0.0, 1.0])
        u1 = -ez + ea[2] * ea
        u1 /= np.linalg.norm(u1)
        u2 = np.cross(ea, u1)
        A, B = u1[0], u2[0]
        rho = np.hypot(A, B)
        c = drdt * ea[0]
        beta = np.arctan2(B, A)
        arg = np.clip(c / rho, -1.0, 1.0)
        th1 = beta + np.arccos(arg)
        th2 = beta - np.arccos(arg)
        th1 = (th1 + np.pi) % (2 * np.pi) - np.pi
        th2 = (th2 + np.pi) % (2 * np.pi) - np.pi
        th = np.where(np.abs(th1) <= np.abs(th2), th1, th2)
        ct, st = np.cos(th), np.sin(th)
        nh = ct[:, None] * u1[None, :] + st[:, None] * u2[None, :]
        C = np.array([0.0, y, z])
        pts = C[None, :] + t[:, None] * ea[None, :] + r[:, None] * nh
        N = nh - drdt[:, None] * ea[None, :]
        N /= np.linalg.norm(N, axis=1)[:, None]
        return pts, N, nh

    def gaps(self, side, pts, exact=False):
        """Vertical gaps of the locus points; ``exact`` inverts the analytic rail (slower)."""
        sgn = _SGN[side]
        u = sgn * pts[:, 1]
        if exact:
            eta, inside = _rail_eta_of_u(self.rail, u)
            zr = self.rail.H + eta * self.rail.s - _rail_zeta(eta) * self.rail.c
        else:
            eta = None
            inside = (u >= self.rail.u_lo) & (u <= self.rail.u_hi)
            zr = self.rail.height(np.clip(u, self.rail.u_lo, self.rail.u_hi))
        g = np.where(inside, pts[:, 2] - zr, np.inf)
        return g, eta

    def min_gaps(self, y, z, phi, psi):
        out = []
        for side in (0, 1):
            pts, _, _ = self.locus(side, self.s, self.F, self.dF, y, z, phi, psi)
            g, _ = self.gaps(side, pts)
            k = int(np.argmin(g))
            out.append(_parabola_min(g, k)[1])
        return out

    # ---- solution -----------------------------------------------------------------------------
    def solve(self, y, psi):
        def f(phi):
            gi, go = self.min_gaps(y, 0.0, phi, psi)
            return gi - go

        lo, hi = -2e-3, 2e-3
        flo, fhi = f(lo), f(hi)
        while not (flo < 0.0 < fhi) and hi < 0.06:
            lo, hi = 3.0 * lo, 3.0 * hi
            flo, fhi = f(lo), f(hi)
        if not (flo < 0.0 < fhi):
            raise ValueError(
                f"lateral shift y={y!r} m, yaw={psi!r} rad: no wheelset roll in "
                f"[{lo}, {hi}] rad puts both wheels on their rails (shift too large?)"
            )
        phi = brentq(f, lo, hi, xtol=1e-13, rtol=1e-12, maxiter=200)
        gi, _ = self.min_gaps(y, 0.0, phi, psi)
        z = -gi
        prim, sec, two = [], [], []
        for side in (0, 1):
            pts, _, _ = self.locus(side, self.s, self.F, self.dF, y, z, phi, psi)
            g, _ = self.gaps(side, pts)
            k = int(np.argmin(g))
            s_star, _ = _parabola_min(g, k, self.s)
            prim.append(self.point(side, s_star, y, z, phi, psi))
            k2 = _secondary_index(g, self.s, k, self.g.two_point_min_separation)
            if k2 is None:
                sec.append(None)
                two.append(False)
            else:
                s2, _ = _parabola_min(g, k2, self.s)
                cp2 = self.point(side, s2, y, z, phi, psi)
                sec.append(cp2)
                two.append(bool(cp2.gap <= self.g.two_point_gap_tolerance))
        return WheelsetContact(y, psi, phi, z, tuple(prim), tuple(sec), tuple(two))

    def point(self, side, s, y, z, phi, psi) -> ContactPoint:
        sgn = _SGN[side]
        sa = np.array([s])
        F = P.s1002_offset(sa)
        dF = P.s1002_slope(sa)
        kw_lat = float(P.s1002_curvature(sa)[0])
        pts, N, nh = self.locus(side, sa, F, dF, y, z, phi, psi)
        g, eta = self.gaps(side, pts, exact=True)
        X, Y, Z = pts[0]
        n_up = -N[0]  # normal into the wheel (from rail to wheel)
        gamma = float(np.arctan2(-sgn * n_up[1], n_up[2]))
        r = self.g.r0 + float(F[0])
        gamma_w = float(np.arctan(abs(dF[0])))
        k_roll = np.cos(gamma_w) / r
        k_rail = float(P.uic60_head_curvature(np.clip(eta, -P.uic60_y_max(), P.uic60_y_max()))[0])
        # tangent plane basis: x1 = rail direction projected, x2 = x3 x x1
        ex = np.array([1.0, 0.0, 0.0])
        x1 = ex - np.dot(ex, n_up) * n_up
        x1 /= np.linalg.norm(x1)
        x2 = np.cross(n_up, x1)
        ea = self.axle(phi, psi)
        tc = np.cross(ea, nh[0])  # circumferential direction of the wheel
        tc -= np.dot(tc, n_up) * n_up
        tc /= np.linalg.norm(tc)
        om = np.arctan2(np.dot(tc, x2), np.dot(tc, x1))
        co, so = np.cos(om), np.sin(om)
        R = np.array([[co, -so], [so, co]])
        Kw = R @ np.diag([k_roll, kw_lat]) @ R.T
        Kr = np.diag([0.0, k_rail])
        Krel = 0.5 * (Kw + Kr)
        w, v = np.linalg.eigh(Krel)
        i1 = int(np.argmax(np.abs(v[0, :])))  # eigenvector nearer x1
        A, B = float(w[i1]), float(w[1 - i1])
        return ContactPoint(
            s=float(s),
            eta=float(eta[0]),
            Y=float(Y),
            X=float(X),
            Z=float(Z),
            rolling_radius=r,
            gamma_track=gamma,
            gamma_rail=gamma - self.g.delta,
            gamma_wheel=gamma_w,
            kappa_wheel_rolling=float(k_roll),
            kappa_wheel_lateral=kw_lat,
            kappa_rail_lateral=k_rail,
            A=A,
            B=B,
            gap=float(g[0]),
            normal=n_up,
        )


def _parabola_min(g, k, s=None):
    """Vertex of the parabola through samples k-1, k, k+1 of g (abscissa s, uniform)."""
    n = len(g)
    if k <= 0 or k >= n - 1 or not np.all(np.isfinite(g[k - 1 : k + 2])):
        return (None if s is None else float(s[k])), float(g[k])
    g0, g1, g2 = g[k - 1], g[k], g[k + 1]
    den = g0 - 2.0 * g1 + g2
    if den <= 0.0:
        return (None if s is None else float(s[k])), float(g1)
    t = 0.5 * (g0 - g2) / den  # in [-0.5, 0.5] for a discrete minimum
    gv = g1 - 0.25 * (g0 - g2) * t
    if s is None:
        return None, float(gv)
    return float(s[k] + t * (s[k + 1] - s[k])), float(gv)


def _secondary_index(g, s, k, sep):
    fin = np.isfinite(g)
    loc = np.zeros_like(fin)
    loc[1:-1] = fin[1:-1] & (g[1:-1] <= g[:-2]) & (g[1:-1] <= g[2:])
    loc &= np.abs(s - s[k]) >= sep
    if not np.any(loc):
        return None
    idx = np.flatnonzero(loc)
    return int(idx[np.argmin(g[idx])])


_MODEL_CACHE: dict = {}


def _model(g: TrackWheelset) -> _Model:
    m = _MODEL_CACHE.get(g)
    if m is None:
        m = _Model(g)
        _MODEL_CACHE.clear()
        _MODEL_CACHE[g] = m
    return m


def solve_contact(geom: TrackWheelset, y: float, psi: float = 0.0) -> WheelsetContact:
    """Contact points of both wheels for lateral shift ``y`` (m, +Y_T) and yaw ``psi`` (rad)."""
    y = _check("lateral shift y", y, -0.025, 0.025, "m")
    psi = _check("yaw angle psi", psi, -0.1, 0.1, "rad")
    return _model(geom).solve(y, psi)


def centred_height(geom: TrackWheelset) -> float:
    """Axle-centre height of the centred, unyawed wheelset (reference for vertical motion), m."""
    return _model(geom).solve(0.0, 0.0).z


def two_point_shift(geom: TrackWheelset, side: int, psi: float, y_a: float, y_b: float):
    """Lateral shift at which the secondary (flange) gap of ``side`` closes, between y_a, y_b.

    Returns None if the secondary gap does not change sign in the interval.
    """
    m = _model(geom)

    def f(y):
        sol = m.solve(y, psi)
        sec = sol.secondary[side]
        prim = sol.primary[side]
        if sec is None:
            return np.nan
        # signed: positive while the flange (more negative s) is open
        return sec.gap if sec.s < prim.s else -sec.gap

    fa, fb = f(y_a), f(y_b)
    if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
        return None
    return brentq(f, y_a, y_b, xtol=1e-9)


def contact_sweep(geom: TrackWheelset, y: np.ndarray, psi: np.ndarray, progress=None) -> dict:
    """Contact geometry over a grid of lateral shifts ``y`` (n_y,) and yaw angles ``psi`` (n_psi,).

    Returns a dict of arrays with shape (n_psi, n_y) (per-side arrays: (2, n_psi, n_y), index 0
    inner, 1 outer); secondary-point arrays are NaN where no secondary local minimum exists.
    ``progress``: optional :class:`railsqueal.progress.Progress`, advanced once per point.
    """
    y = np.asarray(y, dtype=float)
    psi = np.asarray(psi, dtype=float)
    ny, npsi = y.size, psi.size
    fields = [
        "s",
        "eta",
        "Y",
        "X",
        "Z",
        "rolling_radius",
        "gamma_track",
        "gamma_rail",
        "gamma_wheel",
        "kappa_wheel_rolling",
        "kappa_wheel_lateral",
        "kappa_rail_lateral",
        "A",
        "B",
        "gap",
    ]
    out = {
        "y": y.copy(),
        "psi": psi.copy(),
        "roll": np.empty((npsi, ny)),
        "z": np.empty((npsi, ny)),
        "two_point": np.zeros((2, npsi, ny), dtype=np.int8),
    }
    for f in fields:
        out["primary/" + f] = np.full((2, npsi, ny), np.nan)
        out["secondary/" + f] = np.full((2, npsi, ny), np.nan)
    for j, p in enumerate(psi):
        for i, yy in enumerate(y):
            sol = solve_contact(geom, float(yy), float(p))
            out["roll"][j, i] = sol.roll
            out["z"][j, i] = sol.z
            for side in (0, 1):
                cp = sol.primary[side]
                for f in fields:
                    out["primary/" + f][side, j, i] = getattr(cp, f)
                cs = sol.secondary[side]
                if cs is not None:
                    for f in fields:
                        out["secondary/" + f][side, j, i] = getattr(cs, f)
                out["two_point"][side, j, i] = int(sol.two_point[side])
            if progress is not None:
                progress.update(1, f"yaw {1e3 * float(p):.1f} mrad")
    out["rolling_radius_difference"] = (
        out["primary/rolling_radius"][0] - out["primary/rolling_radius"][1]
    )
    return out
