"""The paper's Fig. 4 from our curving state: where the leading wheelset of Simulation I touches
its inner and its outer rail, and the normal traction (pressure) of each contact patch.

The paper (Section 5.1, Fig. 4) shows a 3D view of the wheels on the rails at the quasi-static
position (y = −6.2 mm, ψ = −0.264°) with the normal traction distribution drawn at each contact.
We show the same content in two projections, one column per wheel/rail pair ((a) inner,
(b) outer):

* top: the cross-section in the inclined rail's frame (η lateral from the rail centre line,
  + towards that rail's field side; height −ζ from the crown; mm) with the UIC60 head, the S1002
  wheel profile placed on it, the contact point of the curving state and the pressure along the
  lateral axis of the patch, p(x1 = 0, x2), drawn along the contact normal;
* bottom: the pressure p(x1, x2) over the patch (colour, MPa, one colour bar for both), centred
  at the contact's lateral position on the rail η and its longitudinal position X_T ahead of
  the axle (the lead the yaw gives it).

Everything comes from the curving state (per contact point: the wheel and rail positions s, η,
the normal force F3 and the Hertz relative curvatures A, B; per wheel: the contact position in
the local track frame and the wheelset's roll) and the contact library: the Hertz ellipse of
the paper's Eqs. (25)–(27) (semi-axes a along x1 and b along x2,
:func:`railsqueal.contact.hertz.hertz_contact` with E and ν of ``materials.steel``) carrying the
ellipsoidal pressure p = p0 √(1 − (x1/a)² − (x2/b)²), p0 = 3 F3 / (2π a b) (Johnson 1985,
Eq. 4.41) — the same ellipse the time-domain contact model starts from. On the outer wheel the
curving stage's contact is the equivalent ellipse of the elastic (non-Hertzian) flange-root
patch (:mod:`railsqueal.curving.elastic_contact`): same area and shape, so the figure shows that
ellipse, not the elastic patch itself.

The wheel profile is turned about the contact point by its roll relative to the rail,
sgn·φ − δ (φ the wheelset roll about +X_T, δ = atan(rail inclination), sgn = +1 inner,
−1 outer: docs/conventions.md), and moved so that its contact point s meets the rail's η; in
the nearly conformal flange root the elastic approach then shows as a small overlap or gap.
With two contact points on a wheel every point's own ellipse is drawn (with its own F3, A, B at
its own η); the curving state gives one longitudinal position per wheel (load-weighted), used
for all its points.

``contact_patches(state, ...)`` computes the patches (pure; tests check it),
``contact_patches_figure`` draws them and ``make_figure(states, cfg, out_dir)`` writes
``fig4_contact_patches.png`` and ``.pdf`` (only when Simulation I is run and its state is
computed: a prescribed state from Tables 3–4 has no normal forces or curvatures).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["ContactPatch", "contact_patches", "hertz_pressure_field", "contact_patches_figure",
           "make_figure", "FIGURE_STEM", "SIMULATION", "FIGSIZE", "DPI",
           "PRESSURE_SCALE_MM_PER_GPA", "SAMPLES"]

FIGURE_STEM = "fig4_contact_patches"
#: The paper's Fig. 4 is drawn for Simulation I.
SIMULATION = "I"
FIGSIZE = (11.0, 8.0)  # inches
DPI = 130
#: In the cross-sections, the pressure p(0, x2) is drawn this far along the normal per GPa.
PRESSURE_SCALE_MM_PER_GPA = 5.0
#: Samples of the pressure maps along each semi-axis range [-1.1, 1.1] × (a, b); odd, so that
#: the centre (the maximum p0) is a sample.
SAMPLES = 221
SIDES = ("inner", "outer")
_SGN = {"inner": 1.0, "outer": -1.0}
#: Datasets of one wheel that the figure reads from the curving state.
STATE_DATASETS = ("points/wheel_lateral_position", "points/rail_lateral_position",
                  "points/normal_force", "points/hertz_A", "points/hertz_B", "contact_position",
                  "contact_angle_track")


@dataclass(frozen=True)
class ContactPatch:
    """One contact point of the curving state with its Hertz ellipse (SI units)."""

    side: str
    point: int  #: index among the wheel's contact points (largest load share first)
    s: float  #: contact on the wheel profile from the taping line, + field side, m
    eta: float  #: contact on the rail from its centre line, + field side, m
    x_lead: float  #: longitudinal position X_T of the contact ahead of the axle, m
    contact_angle: float  #: angle of the wheel's contact normal from Z_T, rad
    wheel_rotation: float  #: angle of the wheel profile relative to the rail frame, rad
    F3: float  #: normal force, N
    A: float  #: Hertz relative curvature along x1, 1/m
    B: float  #: Hertz relative curvature along x2, 1/m
    a: float  #: semi-axis along x1 (rolling), m
    b: float  #: semi-axis along x2 (lateral), m
    p0: float  #: maximum pressure 3 F3 / (2π a b), Pa


def _array(state: Mapping, name: str) -> np.ndarray:
    from railsqueal.io import dataset_array

    return np.atleast_1d(dataset_array(state, name)).astype(float)


def _scalar(state: Mapping, name: str) -> float:
    return float(_array(state, name).reshape(-1)[0])


def has_patches(state: Mapping) -> bool:
    """Whether a curving state carries what the figure needs (a prescribed one does not)."""
    return all(f"{side}/{name}" in state for side in SIDES for name in STATE_DATASETS) and (
        "wheelset/roll_angle" in state)


def contact_patches(state: Mapping, *, youngs_modulus_pa: float, poisson_ratio: float,
                    rail_inclination: float) -> dict[str, list[ContactPatch]]:
    """The contact patches of both wheels of a curving state ``{dataset name: array}``:
    ``{"inner": [...], "outer": [...]}``, one per contact point carrying load (F3 > 0).

    ``rail_inclination`` is the tangent of the rails' cant towards the track centre (1:40 =
    0.025).  The semi-axes and p0 are those of :func:`railsqueal.contact.hertz.hertz_contact`
    (paper Eqs. 25–27) for the point's F3 and curvatures A, B.
    """
    from railsqueal.contact.hertz import hertz_contact

    if not has_patches(state):
        raise ValueError("curving state: no contact points with normal forces and Hertz "
                         f"curvatures (needs {', '.join(STATE_DATASETS)} per wheel; a "
                         "prescribed state has none)")
    delta = math.atan(float(rail_inclination))
    roll = _scalar(state, "wheelset/roll_angle")
    out: dict[str, list[ContactPatch]] = {}
    for side in SIDES:
        cols = [_array(state, f"{side}/{name}") for name in STATE_DATASETS[:5]]
        x_lead = float(_array(state, f"{side}/contact_position")[0])
        gamma = _scalar(state, f"{side}/contact_angle_track")
        patches = []
        for k, (s, eta, F3, A, B) in enumerate(zip(*cols, strict=True)):
            if not F3 > 0.0:
                continue
            hz = hertz_contact(A, B, F3, E=youngs_modulus_pa, nu=poisson_ratio)
            patches.append(ContactPatch(
                side=side, point=k, s=float(s), eta=float(eta), x_lead=x_lead,
                contact_angle=gamma, wheel_rotation=_SGN[side] * roll - delta, F3=float(F3),
                A=float(A), B=float(B), a=hz.a, b=hz.b, p0=hz.p0))
        out[side] = patches
    return out


def hertz_pressure_field(x1, x2, a: float, b: float, p0: float) -> np.ndarray:
    """Ellipsoidal Hertz pressure p0 √(1 − (x1/a)² − (x2/b)²), 0 outside the ellipse (Pa;
    x1, x2, a, b in m; broadcast).  Paper Eq. (25)–(27); Johnson 1985, Eq. 4.41."""
    arg = 1.0 - (np.asarray(x1, dtype=float) / a) ** 2 - (np.asarray(x2, dtype=float) / b) ** 2
    return p0 * np.sqrt(np.maximum(arg, 0.0))


def _rail_height_mm(eta_mm):
    """Height −ζ(η) of the UIC60 head in its own frame, mm (η in mm, either sign)."""
    from railsqueal.geometry import profiles as P

    return -1e3 * np.asarray(P.uic60_head(np.abs(1e-3 * np.asarray(eta_mm, dtype=float))))


def _rotate(x, y, angle):
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y


def _draw_section(ax, patches: list[ContactPatch], side: str, half_width_mm: float):
    from railsqueal.geometry import profiles as P

    y_r, z_r = P.uic60_head_outline(1e-4)
    ax.fill_between(1e3 * y_r, -1e3 * z_r, -1e3 * P.UIC60_FLANK_DEPTH - 5.0, color="0.8",
                    lw=0)
    ax.plot(1e3 * y_r, -1e3 * z_r, color="0.3", lw=1.2, label="UIC60 rail head")
    s_w, f_w = P.s1002_outline(1e-4)
    main = patches[0]
    eta_c = 1e3 * main.eta
    h_c = float(_rail_height_mm(eta_c))
    # the wheel profile (s, −F) turned by its roll relative to the rail and moved onto the
    # rail's contact point
    dx, dy = _rotate(1e3 * (s_w - main.s), -1e3 * (f_w - P.s1002_offset(main.s)),
                     main.wheel_rotation)
    xw, yw = eta_c + dx, h_c + dy
    lid = h_c + 10.0 * half_width_mm  # close the wheel's section far above the view
    ax.fill(np.r_[xw, xw[-1], xw[0]], np.r_[yw, lid, lid], fill=False, hatch="///",
            ec="0.65", lw=0)
    ax.plot(xw, yw, "k-", lw=1.2, label="S1002 wheel profile (wheel hatched)")
    for k, p in enumerate(patches):
        e = 1e3 * p.eta
        h = float(_rail_height_mm(e))
        slope = -float(P.uic60_head_slope(p.eta))  # d(−ζ)/dη (the head slope is odd in η)
        t = np.array([1.0, slope]) / math.hypot(1.0, slope)  # tangent, + field side
        n = np.array([-t[1], t[0]])  # normal into the wheel
        u = np.linspace(-1e3 * p.b, 1e3 * p.b, SAMPLES)
        hump = PRESSURE_SCALE_MM_PER_GPA * 1e-9 * hertz_pressure_field(0.0, 1e-3 * u, p.a, p.b,
                                                                       p.p0)
        base = np.array([e, h])[:, None] + t[:, None] * u
        top = base + n[:, None] * hump
        ax.fill(np.r_[base[0], top[0][::-1]], np.r_[base[1], top[1][::-1]], color="tab:red",
                alpha=0.45, lw=0,
                label=(f"p(x1 = 0, x2) along the normal, 1 GPa ≙ "
                       f"{PRESSURE_SCALE_MM_PER_GPA:g} mm") if k == 0 else None)
        ax.plot([e], [h], "s", color="tab:blue", ms=6,
                label="contact point (curving state)" if k == 0 else None)
    ax.set_xlim(eta_c - half_width_mm, eta_c + half_width_mm)
    ax.set_ylim(h_c - 0.55 * half_width_mm, h_c + 0.75 * half_width_mm)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("η: lateral position on the rail, + field side [mm]")
    ax.set_ylabel("height in the inclined rail's frame [mm]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=7)


def _draw_patches(ax, patches: list[ContactPatch], vmax_mpa: float, half_width_mm: float,
                  reach_mm: float):
    from matplotlib.patches import Ellipse

    mesh = None
    for p in patches:
        u1 = np.linspace(-1.1, 1.1, SAMPLES)
        x1 = p.a * u1
        x2 = p.b * u1
        pres = hertz_pressure_field(x1[:, None], x2[None, :], p.a, p.b, p.p0)
        X = 1e3 * (p.eta + x2)
        Y = 1e3 * (p.x_lead + x1)
        mesh = ax.pcolormesh(X, Y, np.ma.masked_equal(1e-6 * pres, 0.0), cmap="viridis",
                             vmin=0.0, vmax=vmax_mpa, shading="nearest", rasterized=True)
        mesh.set_gid(f"pressure_{p.side}_{p.point}")
        ax.add_patch(Ellipse((1e3 * p.eta, 1e3 * p.x_lead), 2e3 * p.b, 2e3 * p.a, fill=False,
                             ec="k", lw=0.8))
        ax.plot([1e3 * p.eta], [1e3 * p.x_lead], "+", color="w", ms=8)
    main = patches[0]
    ax.axhline(0.0, color="0.5", lw=0.8, ls="--", label="axle plane (X_T = 0)")
    ax.set_xlim(1e3 * main.eta - half_width_mm, 1e3 * main.eta + half_width_mm)
    ax.set_ylim(-reach_mm, reach_mm)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("η + x2: lateral, from the rail centre line, + field side [mm]")
    ax.set_ylabel("X_T: longitudinal, ahead of the axle [mm]")
    ax.legend(loc="lower left", fontsize=7)
    ax.grid(alpha=0.3)
    return mesh


def _title(side: str, letter: str, p: ContactPatch, n_points: int) -> str:
    more = f" (+{n_points - 1} point)" if n_points > 1 else ""
    return (f"({letter}) {side} wheel/rail pair{more}: s = {1e3 * p.s:+.1f}, "
            f"η = {1e3 * p.eta:+.1f}, X_T = {1e3 * p.x_lead:+.1f} mm, "
            f"γ = {math.degrees(p.contact_angle):.1f}°\n"
            f"F3 = {p.F3 / 1e3:.1f} kN, a × b = {1e3 * p.a:.2f} × {1e3 * p.b:.2f} mm, "
            f"p0 = {p.p0 / 1e6:.0f} MPa")


def contact_patches_figure(state: Mapping, patches: Mapping[str, list[ContactPatch]],
                           simulation: str = SIMULATION, plt=None, *,
                           half_width_mm: float = 22.0):
    """Fig. 4 of one curving state (datasets) and its :func:`contact_patches` (see the module
    docstring); returns the matplotlib figure."""
    if plt is None:
        from railsqueal._plot import pyplot_into

        plt, _ = pyplot_into(".")
    fig, axes = plt.subplots(2, 2, figsize=FIGSIZE, layout="constrained",
                             height_ratios=(1.3, 1.0))
    every = [p for side in SIDES for p in patches[side]]
    if not every:
        raise ValueError("contact_patches_figure: no loaded contact point on either wheel")
    vmax = max(p.p0 for p in every) * 1e-6  # one colour scale for both patches
    reach = 1e3 * max(abs(p.x_lead) + 1.2 * p.a for p in every)
    mesh = None
    for col, (side, letter) in enumerate(zip(SIDES, "ab", strict=True)):
        ps = patches[side]
        if not ps:
            for ax in axes[:, col]:
                ax.set_axis_off()
            axes[0, col].set_title(f"({letter}) {side} wheel: no loaded contact point")
            continue
        _draw_section(axes[0, col], ps, side, half_width_mm)
        axes[0, col].set_title(_title(side, letter, ps[0], len(ps)), fontsize=9)
        mesh = _draw_patches(axes[1, col], ps, vmax, half_width_mm, reach) or mesh
    if mesh is not None:
        fig.colorbar(mesh, ax=axes[1, :], shrink=0.9, label="normal pressure p [MPa]")
    fig.suptitle(_suptitle(state, simulation), fontsize=10)
    return fig


def _suptitle(state: Mapping, simulation: str) -> str:
    y = 1e3 * _scalar(state, "wheelset/lateral_shift")
    psi = math.degrees(_scalar(state, "wheelset/yaw_angle"))
    text = (f"Simulation {simulation}: contact locations and Hertz normal pressure of the "
            f"quasi-static curving state (cf. the paper's Fig. 4)\n"
            f"wheelset y = {y:+.2f} mm, ψ = {psi:+.3f}°")
    if simulation == SIMULATION:
        from railsqueal.data import paper_table

        t3 = paper_table(3).set_index("quantity")["value"]
        text += (f" (paper, Fig. 4 and Table 3: y = {float(t3['lateral_displacement']):+.1f} "
                 f"mm, ψ = {float(t3['angle_of_attack']):+.3f}°)")
    return text


def make_figure(states: Mapping[str, Mapping], cfg: Mapping, out_dir) -> list[Path]:
    """``fig4_contact_patches.png`` and ``.pdf`` into ``out_dir`` from the curving state of
    Simulation I (E, ν from ``materials.steel``, the rail inclination from ``geometry``);
    nothing when Simulation I is not run or its state is prescribed (no F3, no curvatures)."""
    from railsqueal._plot import pyplot_into, save_png_pdf

    state = states.get(SIMULATION)
    if state is None or not has_patches(state):
        return []
    steel = cfg["materials"]["steel"]
    patches = contact_patches(state, youngs_modulus_pa=float(steel["youngs_modulus_pa"]),
                              poisson_ratio=float(steel["poisson_ratio"]),
                              rail_inclination=float(cfg["geometry"]["rail_inclination"]))
    plt, out = pyplot_into(out_dir)
    fig = contact_patches_figure(state, patches, SIMULATION, plt)
    try:
        return save_png_pdf(fig, out, FIGURE_STEM, DPI)
    finally:
        plt.close(fig)
