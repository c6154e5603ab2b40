"""Parametric meridian section of a monobloc wheelset (two S1002 wheels, solid axle, discs).

Coordinates of the meridian half-plane: r (radial, m) and y (along the axle, m, y = 0 at the
wheelset centre, +y towards the wheel on the +Y_T side).  The right (+y) wheel's profile
coordinate s (EN 13715: from the taping line, negative towards the flange) maps to
y = y_taping + s; the left wheel is its mirror image.

Default dimensions: a standard-gauge 920 mm passenger wheelset.  Where each number comes from
is given in :data:`DEFAULTS_SOURCES` (and in docs/theory/wheelset.md).  The paper does not give
its wheelset drawing (it says only: S1002 wheels, solid axle, brake discs, 12340 20-node
elements), so the web, hub and disc dimensions are generic assumptions, not fitted to the
paper's frequencies.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from railsqueal.fem.gmsh_tools import Curve

__all__ = ["WheelsetGeometry", "DEFAULTS_SOURCES", "build_regions", "PART_NAMES",
           "is_mirror_symmetric"]

PART_NAMES = ("axle", "wheel", "disc")

#: Source of each default dimension.
DEFAULTS_SOURCES = {
    "nominal_radius_m": "920 mm new wheel (REFERENCE-DATA: nominal wheel radius 460 mm; "
                        "paper: Omega = V/r0)",
    "taping_line_half_distance_m": "1500 mm between taping lines = flange-back distance 1360 mm "
                                   "(EN 13260) + 2 x 70 mm (S1002 flange back at s = -70 mm, "
                                   "EN 13715)",
    "rim_outer_s_m": "wheel (rim) width 135 mm from the flange back (EN 13715 standard width)",
    "rim_inner_radius_m": "assumed: rim radial thickness 70 mm at the taping line (new wheel)",
    "web_thickness_rim_m": "assumed (typical straight/inclined web of a 920 mm passenger wheel)",
    "web_thickness_hub_m": "assumed",
    "web_s_rim_m": "assumed: web centre near the rim centre",
    "web_s_hub_m": "assumed: web inclined towards the flange side at the hub",
    "hub_outer_radius_m": "assumed: hub diameter 250 mm",
    "hub_length_m": "assumed: 175 mm (about the wheel-seat length of EN 13103/13104 axles)",
    "hub_s_centre_m": "assumed",
    "wheel_seat_radius_m": "assumed: wheel seat diameter 195 mm (EN 13104 passenger axles "
                           "are 190-200 mm)",
    "axle_body_radius_m": "assumed: body diameter 165 mm",
    "dust_guard_radius_m": "assumed: 165 mm",
    "journal_radius_m": "journal diameter 130 mm (common 130 mm passenger axlebox bearing)",
    "journal_centre_m": "2000 mm between axlebox centres (standard-gauge passenger bogies; "
                        "Manchester benchmark suspension semi-spacing 1.0 m, REFERENCE-DATA)",
    "journal_length_m": "assumed: 190 mm",
    "disc_count": "assumed: two axle-mounted discs (the paper says only 'brake discs')",
    "disc_centres_m": "assumed: +/- 0.345 m",
    "disc_outer_radius_m": "640 mm ventilated disc (common size for 920 mm passenger wheels)",
    "disc_ring_inner_radius_m": "assumed: friction ring 120 mm wide",
    "disc_ring_thickness_m": "110 mm (640 x 110 ventilated disc)",
    "disc_web_thickness_m": "assumed: equivalent axisymmetric web for the disc hat/arms",
    "disc_hub_outer_radius_m": "assumed",
    "disc_hub_length_m": "assumed",
    "disc_seat_radius_m": "assumed: disc seat diameter 185 mm",
    "disc_ring_density_factor": "assumed: solid fraction of a ventilated ring (two plates + "
                                "vanes) ~0.6; equivalent density = factor x rho",
    "disc_ring_stiffness_factor": "assumed equal to the density factor (same wave speeds)",
    "rim_chamfer_m": "assumed 5 mm chamfer between the tread end (s = 60 mm) and the outer face",
}


@dataclass(frozen=True)
class WheelsetGeometry:
    """All dimensions in m (see :data:`DEFAULTS_SOURCES`)."""

    nominal_radius_m: float = 0.46
    taping_line_half_distance_m: float = 0.75
    rim_outer_s_m: float = 0.065
    rim_chamfer_m: float = 0.005
    rim_inner_radius_m: float = 0.39
    web_thickness_rim_m: float = 0.026
    web_thickness_hub_m: float = 0.036
    web_s_rim_m: float = -0.005
    web_s_hub_m: float = -0.030
    hub_outer_radius_m: float = 0.125
    hub_length_m: float = 0.175
    hub_s_centre_m: float = -0.0125
    wheel_seat_radius_m: float = 0.0975
    axle_body_radius_m: float = 0.0825
    dust_guard_radius_m: float = 0.0825
    journal_radius_m: float = 0.065
    journal_centre_m: float = 1.0
    journal_length_m: float = 0.19
    disc_count: int = 2
    disc_centres_m: tuple = (-0.345, 0.345)
    disc_outer_radius_m: float = 0.32
    disc_ring_inner_radius_m: float = 0.20
    disc_ring_thickness_m: float = 0.11
    disc_web_thickness_m: float = 0.04
    disc_hub_outer_radius_m: float = 0.14
    disc_hub_length_m: float = 0.16
    disc_seat_radius_m: float = 0.0925
    disc_ring_density_factor: float = 0.6
    disc_ring_stiffness_factor: float = 0.6

    @classmethod
    def from_dict(cls, cfg: dict | None) -> WheelsetGeometry:
        cfg = dict(cfg or {})
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(cfg) - names)
        if unknown:
            raise ValueError(f"wheelset geometry: unknown key(s) {unknown}; expected some of "
                             f"{sorted(names)}")
        if "disc_centres_m" in cfg:
            cfg["disc_centres_m"] = tuple(float(v) for v in cfg["disc_centres_m"])
        g = cls(**cfg)
        g.validate()
        return g

    def to_dict(self) -> dict:
        d = asdict(self)
        d["disc_centres_m"] = list(d["disc_centres_m"])
        return d

    # ------------------------------------------------------------------ derived
    @property
    def hub_y_range(self) -> tuple[float, float]:
        c = self.taping_line_half_distance_m + self.hub_s_centre_m
        return c - self.hub_length_m / 2, c + self.hub_length_m / 2

    @property
    def axle_end_m(self) -> float:
        return self.journal_centre_m + self.journal_length_m / 2

    def validate(self) -> None:
        """Refuse impossible geometry with a ValueError naming the (first) parameter."""
        problems = self.problems()
        if problems:
            name, msg = problems[0]
            raise ValueError(f"wheelset geometry: {name}={getattr(self, name)!r}: {msg}")

    def problems(self) -> list[tuple[str, str]]:
        """Every rule the dimensions break, as (parameter, what is expected); [] if none.

        The configuration's validation reports them all (railsqueal.config), the mesher
        refuses the first (:meth:`validate`).
        """
        from railsqueal.geometry.profiles import s1002_offset

        found: list[tuple[str, str]] = []

        def need(cond, name, msg):
            if not cond:
                found.append((name, msg))

        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "disc_centres_m":
                continue
            need(np.isfinite(v), f.name, "expected a finite number")
        if found:
            return found
        r0 = self.nominal_radius_m
        need(0.2 <= r0 <= 0.7, "nominal_radius_m", "expected 0.2 ... 0.7 m")
        y_tl = self.taping_line_half_distance_m
        need(0.3 <= y_tl <= 1.2, "taping_line_half_distance_m", "expected 0.3 ... 1.2 m")
        need(0.06 < self.rim_outer_s_m <= 0.12, "rim_outer_s_m",
             "expected the rim outer face beyond the tread end s = 0.060 m (0.06 < rim_outer_s_m "
             "<= 0.12)")
        r_tread_end = r0 + float(s1002_offset(0.06))
        need(0 <= self.rim_chamfer_m < 0.5 * (r_tread_end - self.rim_inner_radius_m),
             "rim_chamfer_m", "expected 0 <= chamfer < half the rim thickness")
        need(self.hub_outer_radius_m < self.rim_inner_radius_m < r_tread_end - 0.01,
             "rim_inner_radius_m",
             f"expected hub_outer_radius_m < rim_inner_radius_m < tread-end radius "
             f"{r_tread_end:.4f} - 0.01 m")
        need(self.wheel_seat_radius_m < self.hub_outer_radius_m, "hub_outer_radius_m",
             "expected > wheel_seat_radius_m")
        need(0 < self.journal_radius_m <= self.dust_guard_radius_m, "journal_radius_m",
             "expected 0 < journal_radius_m <= dust_guard_radius_m")
        need(self.dust_guard_radius_m <= self.wheel_seat_radius_m, "dust_guard_radius_m",
             "expected <= wheel_seat_radius_m")
        need(0 < self.axle_body_radius_m <= self.wheel_seat_radius_m, "axle_body_radius_m",
             "expected 0 < axle_body_radius_m <= wheel_seat_radius_m")
        s_fb = -0.070
        for name, t in (("web_thickness_rim_m", self.web_thickness_rim_m),
                        ("web_thickness_hub_m", self.web_thickness_hub_m)):
            need(t > 0.005, name, "expected a web thickness > 5 mm")
        need(s_fb < self.web_s_rim_m - self.web_thickness_rim_m / 2
             and self.web_s_rim_m + self.web_thickness_rim_m / 2 < self.rim_outer_s_m,
             "web_s_rim_m", "expected the web to join the rim between the flange back (s=-0.070) "
             "and the rim outer face")
        s_h0 = self.hub_s_centre_m - self.hub_length_m / 2
        s_h1 = self.hub_s_centre_m + self.hub_length_m / 2
        need(s_h0 < self.web_s_hub_m - self.web_thickness_hub_m / 2
             and self.web_s_hub_m + self.web_thickness_hub_m / 2 < s_h1,
             "web_s_hub_m", "expected the web to join the hub within its length")
        need(self.hub_length_m > 0, "hub_length_m", "expected > 0")
        y0, y1 = self.hub_y_range
        need(y0 > 0.05, "hub_s_centre_m",
             "expected the two wheel hubs apart (they overlap or cross y = 0)")
        j0 = self.journal_centre_m - self.journal_length_m / 2
        need(self.journal_length_m > 0, "journal_length_m", "expected > 0")
        need(j0 > y1, "journal_centre_m",
             f"expected the journal (starts at y={j0:.4f}) outboard of the hub (ends at "
             f"y={y1:.4f})")
        nd = int(self.disc_count)
        need(nd == self.disc_count and 0 <= nd <= 6, "disc_count", "expected an integer 0 ... 6")
        need(len(self.disc_centres_m) == nd, "disc_centres_m",
             f"expected {nd} disc centre positions (disc_count)")
        if nd:
            need(self.disc_seat_radius_m >= self.axle_body_radius_m
                 and self.disc_seat_radius_m < self.disc_hub_outer_radius_m,
                 "disc_seat_radius_m",
                 "expected axle_body_radius_m <= disc_seat_radius_m < disc_hub_outer_radius_m")
            need(self.disc_hub_outer_radius_m < self.disc_ring_inner_radius_m,
                 "disc_hub_outer_radius_m", "expected < disc_ring_inner_radius_m")
            need(self.disc_ring_inner_radius_m < self.disc_outer_radius_m,
                 "disc_ring_inner_radius_m", "expected < disc_outer_radius_m")
            need(self.disc_outer_radius_m < r0 - 0.04, "disc_outer_radius_m",
                 f"expected a brake disc smaller than the wheel (< r0 - 0.04 = {r0 - 0.04:.3f})")
            for name in ("disc_ring_thickness_m", "disc_web_thickness_m", "disc_hub_length_m"):
                need(getattr(self, name) > 0.005, name, "expected > 5 mm")
            need(self.disc_web_thickness_m <= min(self.disc_ring_thickness_m,
                                                  self.disc_hub_length_m),
                 "disc_web_thickness_m", "expected <= ring thickness and hub length")
            need(0 < self.disc_ring_density_factor <= 1.0, "disc_ring_density_factor",
                 "expected 0 < factor <= 1")
            need(0 < self.disc_ring_stiffness_factor <= 1.0, "disc_ring_stiffness_factor",
                 "expected 0 < factor <= 1")
            half = max(self.disc_ring_thickness_m, self.disc_hub_length_m) / 2
            cs = sorted(self.disc_centres_m)
            for a, b in zip(cs[:-1], cs[1:], strict=True):
                need(b - a > 2 * half + 0.005, "disc_centres_m",
                     f"expected discs > {2 * half + 0.005:.3f} m apart (at y={a} and y={b} "
                     "they overlap)")
            wheel_inner = min(y0, y_tl - 0.070)
            need(not cs or max(abs(c) for c in cs) + half < wheel_inner - 0.005,
                 "disc_centres_m", f"expected |y| + {half:.3f} < {wheel_inner - 0.005:.3f} "
                 "(a disc overlaps a wheel)")
        return found


def _wheel_outline(g: WheelsetGeometry, side: int, spacing: float) -> list[Curve]:
    """Closed loop of the wheel (side = +1 right, -1 left) in (r, y)."""
    from railsqueal.geometry.profiles import s1002_offset, s1002_outline

    r0, y_tl = g.nominal_radius_m, g.taping_line_half_distance_m
    s, F = s1002_outline(spacing)  # tread end (s = +0.06) -> flange back (s = -0.07)
    s = np.asarray(s)
    tread = np.column_stack([r0 + np.asarray(F), y_tl + s])
    r_fb = tread[-1, 0]
    y_fb = y_tl - 0.070
    y_out = y_tl + g.rim_outer_s_m
    r_end = r0 + float(s1002_offset(0.06))
    ri = g.rim_inner_radius_m
    yh0, yh1 = g.hub_y_range
    ywr = y_tl + g.web_s_rim_m
    ywh = y_tl + g.web_s_hub_m
    rh = g.hub_outer_radius_m
    rs = g.wheel_seat_radius_m
    poly = np.array([
        [r_fb, y_fb], [ri, y_fb],                      # flange back face
        [ri, ywr - g.web_thickness_rim_m / 2],         # rim underside (flange side)
        [rh, ywh - g.web_thickness_hub_m / 2],         # web, flange-side face
        [rh, yh0], [rs, yh0],                          # hub, inner face
        [rs, yh1], [rh, yh1],                          # bore (on the wheel seat), outer face
        [rh, ywh + g.web_thickness_hub_m / 2],
        [ri, ywr + g.web_thickness_rim_m / 2],         # web, field-side face
        [ri, y_out],                                   # rim underside (field side)
        [r_end - g.rim_chamfer_m, y_out],              # rim outer face
        [r_end, y_tl + 0.06],                          # chamfer to the tread end
    ])
    # drop zero-length segments (e.g. web face meeting the hub corner)
    keep = np.ones(len(poly), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(poly, axis=0), axis=1) > 1e-9
    poly = poly[keep]
    curves = [Curve(tread, "spline"), Curve(poly)]
    if side < 0:
        curves = [Curve(c.points[::-1] * [1.0, -1.0], c.kind) for c in curves[::-1]]
    return curves


def _axle_outline(g: WheelsetGeometry, half: bool = False) -> list[Curve]:
    yh0, yh1 = g.hub_y_range
    j0 = g.journal_centre_m - g.journal_length_m / 2
    ye = g.axle_end_m
    # steps for y >= 0: (y_from, y_to, radius), from the centre outwards
    steps = []
    disc_ranges = []
    for c in g.disc_centres_m[: g.disc_count]:
        if c > 0:
            disc_ranges.append((c - g.disc_hub_length_m / 2, c + g.disc_hub_length_m / 2))
    breaks = [(0.0, g.axle_body_radius_m)]
    for a, b in sorted(disc_ranges):
        breaks += [(a, g.disc_seat_radius_m), (b, g.axle_body_radius_m)]
    breaks += [(yh0, g.wheel_seat_radius_m), (yh1, g.dust_guard_radius_m),
               (j0, g.journal_radius_m)]
    ys = [b[0] for b in breaks] + [ye]
    for i, (y, r) in enumerate(breaks):
        steps.append((y, ys[i + 1], r))
    pts_h = []
    for y_a, y_b, r in steps:
        pts_h += [[r, y_a], [r, y_b]]
    pts_h = np.array(pts_h)
    keep = np.ones(len(pts_h), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(pts_h, axis=0), axis=1) > 1e-12
    pts_h = pts_h[keep]
    if half:
        loop = np.vstack([[[0.0, 0.0], [0.0, ye]], pts_h[::-1], [[0.0, 0.0]]])
        return [Curve(loop)]
    half = pts_h
    # merge duplicate consecutive points
    top = np.vstack([half[::-1] * [1, -1], half])  # from y = -ye to +ye along the surface
    keep = np.ones(len(top), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(top, axis=0), axis=1) > 1e-12
    top = top[keep]
    # remove collinear duplicates at y = 0 (body continues through the centre)
    pts = [p for i, p in enumerate(top) if not (abs(p[1]) < 1e-12 and 0 < i < len(top) - 1)]
    top = np.array(pts)
    loop = np.vstack([[[0.0, -ye]], top, [[0.0, ye]], [[0.0, -ye]]])
    return [Curve(loop)]


def _disc_outline(g: WheelsetGeometry, yc: float) -> tuple[list[Curve], list[Curve]]:
    """(ring loop, hub+web loop) of a disc centred at y = yc."""
    tr, tw, lh = g.disc_ring_thickness_m / 2, g.disc_web_thickness_m / 2, g.disc_hub_length_m / 2
    ri, ro = g.disc_ring_inner_radius_m, g.disc_outer_radius_m
    rs, rh = g.disc_seat_radius_m, g.disc_hub_outer_radius_m
    ring = np.array([[ri, yc - tr], [ro, yc - tr], [ro, yc + tr], [ri, yc + tr],
                     [ri, yc + tw], [ri, yc - tw], [ri, yc - tr]])
    hub = np.array([[rs, yc - lh], [rh, yc - lh], [rh, yc - tw], [ri, yc - tw], [ri, yc + tw],
                    [rh, yc + tw], [rh, yc + lh], [rs, yc + lh], [rs, yc - lh]])
    return [Curve(ring)], [Curve(hub)]


def is_mirror_symmetric(g: WheelsetGeometry) -> bool:
    """True when the section is symmetric about y = 0 with no disc on the plane y = 0."""
    cs = np.sort(np.asarray(g.disc_centres_m[: g.disc_count], dtype=float))
    return bool(np.allclose(cs, -cs[::-1], atol=1e-12) and np.all(np.abs(cs) > 1e-9))


def build_regions(g: WheelsetGeometry, tread_spacing_m: float = 1.0e-3, half: bool = False):
    """Regions for :func:`railsqueal.fem.gmsh_tools.mesh_planar_regions` and their labels.

    Returns (regions, labels) with labels[i] = (part name, part index, subpart), e.g.
    ("wheel", 0, "left"), ("disc", 1, "ring").  ``half=True``: only the part y >= 0 of a
    mirror-symmetric wheelset (right wheel, discs at y > 0; labels keep the full-body indices).
    """
    if half and not is_mirror_symmetric(g):
        raise ValueError("half: the geometry is not mirror-symmetric about y = 0 "
                         "(disc_centres_m must be symmetric with no disc at y = 0)")
    regions = [_axle_outline(g, half)]
    labels = [("axle", 0, "axle")]
    if not half:
        regions.append(_wheel_outline(g, -1, tread_spacing_m))
        labels.append(("wheel", 0, "left"))
    regions.append(_wheel_outline(g, +1, tread_spacing_m))
    labels.append(("wheel", 1, "right"))
    cs_all = sorted(g.disc_centres_m[: g.disc_count])
    for i, c in enumerate(cs_all):
        if half and c < 0:
            continue
        ring, hub = _disc_outline(g, c)
        regions.append(ring)
        labels.append(("disc", i, "ring"))
        regions.append(hub)
        labels.append(("disc", i, "hub"))
    return regions, labels


def tread_polyline(g: WheelsetGeometry, side: int, spacing: float = 1.0e-3) -> np.ndarray:
    """(m, 2) points (r, y) along the S1002 tread of one wheel (for refinement)."""
    from railsqueal.geometry.profiles import s1002_outline

    s, F = s1002_outline(spacing)
    pts = np.column_stack([g.nominal_radius_m + np.asarray(F),
                           g.taping_line_half_distance_m + np.asarray(s)])
    return pts * [1.0, float(np.sign(side))]
