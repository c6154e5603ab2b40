"""Stage edge of the geometry model: config section -> named datasets, and the figures.

``compute(geometry_cfg)`` returns ``{name: (array, units, description)}``; the CLI writes them
to ``results/geometry/contact_geometry.h5`` (DESIGN.md §2). Per-side datasets live in the groups
``inner/`` (+Y_T, towards the curve centre) and ``outer/`` (-Y_T); the secondary (second-point)
candidates in ``inner/secondary/`` and ``outer/secondary/``. Arrays over the sweep have shape
(n_yaw, n_shift). Frames and signs: docs/conventions.md.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railsqueal.config import section_defaults
from railsqueal.geometry import profiles as P
from railsqueal.geometry.conicity import equivalent_conicity_harmonic, equivalent_conicity_klingel
from railsqueal.geometry.contact import SIDE_NAMES, TrackWheelset, contact_sweep, solve_contact

__all__ = ["DEFAULTS", "compute", "make_figures", "geometry_from_config", "locate_jumps"]

#: Defaults of the config section (SI), read from the one config schema (defaults live there).
DEFAULTS = section_defaults("geometry")

_FIELDS = {
    # field: (dataset name, units, description)
    "s": ("wheel_lateral_position", "m", "contact on the wheel: s from the taping line, <0 flange"),
    "eta": (
        "rail_lateral_position",
        "m",
        "contact on the rail: rail-frame lateral from the rail centre line, >0 field side",
    ),
    "Y": ("track_lateral_position", "m", "contact lateral position Y_T in the track frame"),
    "X": ("track_longitudinal_position", "m", "contact longitudinal position X_T (yaw lead/lag)"),
    "Z": ("track_vertical_position", "m", "contact height Z_T above the top of rail level"),
    "rolling_radius": ("rolling_radius", "m", "wheel rolling radius r0 + F(s) at the contact"),
    "gamma_track": (
        "contact_angle_track",
        "rad",
        "contact angle from Z_T, >0 normal tilted towards the track centre",
    ),
    "gamma_rail": (
        "contact_angle_rail",
        "rad",
        "contact angle from the inclined rail's Z axis, >0 towards the track centre",
    ),
    "gamma_wheel": (
        "wheel_profile_angle",
        "rad",
        "angle of the wheel profile normal from the wheel's radial plane (|atan F'|)",
    ),
    "kappa_wheel_rolling": (
        "wheel_curvature_rolling",
        "1/m",
        "wheel normal curvature along the rolling direction cos(gamma_w)/r (convex +)",
    ),
    "kappa_wheel_lateral": ("wheel_curvature_lateral", "1/m", "wheel profile curvature (convex +)"),
    "kappa_rail_lateral": (
        "rail_curvature_lateral",
        "1/m",
        "rail head profile curvature (convex +)",
    ),
    "A": ("hertz_A", "1/m", "Hertz relative curvature, principal value nearer x1 (rolling)"),
    "B": ("hertz_B", "1/m", "Hertz relative curvature, principal value nearer x2 (lateral)"),
    "gap": ("gap", "m", "vertical wheel/rail gap at the point (0 for the primary contact)"),
}


def _get(cfg, key):
    return cfg.get(key, DEFAULTS[key])


def geometry_from_config(cfg: dict) -> TrackWheelset:
    """TrackWheelset from the config section (keys of ``DEFAULTS``)."""
    unknown = set(cfg) - set(DEFAULTS)
    if unknown:
        raise ValueError(
            f"geometry config: unknown keys {sorted(unknown)}; expected {list(DEFAULTS)}"
        )
    return TrackWheelset(
        wheel_profile=_get(cfg, "wheel_profile"),
        rail_profile=_get(cfg, "rail_profile"),
        r0=_get(cfg, "nominal_rolling_radius_m"),
        gauge=_get(cfg, "gauge_m"),
        gauge_depth=_get(cfg, "gauge_measurement_depth_m"),
        flange_back=_get(cfg, "flange_back_distance_m"),
        inclination=_get(cfg, "rail_inclination"),
        profile_spacing=_get(cfg, "profile_spacing_m"),
        two_point_gap_tolerance=_get(cfg, "two_point_gap_tolerance_m"),
        two_point_min_separation=_get(cfg, "two_point_min_separation_m"),
    )


def _shift_grid(cfg) -> np.ndarray:
    lo, hi, st = (
        float(_get(cfg, k))
        for k in ("lateral_shift_min_m", "lateral_shift_max_m", "lateral_shift_step_m")
    )
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"lateral_shift_min_m={lo}, lateral_shift_max_m={hi}: expected min < max")
    if not (0.0 < st <= hi - lo):
        raise ValueError(f"lateral_shift_step_m={st}: expected 0 < step <= max - min")
    if max(abs(lo), abs(hi)) > 0.02:
        raise ValueError(f"lateral shift range [{lo}, {hi}] m: expected within ±0.02 m")
    n = int(round((hi - lo) / st)) + 1
    return np.round(lo + st * np.arange(n), 12)


def locate_jumps(geom: TrackWheelset, y: np.ndarray, s: np.ndarray, psi: float, side: int):
    """Exact lateral shifts where the contact point of ``side`` jumps on the wheel.

    Between grid shifts whose contact positions differ by more than the two-point separation,
    bisect on y (to 1e-8 m) for the shift where both contact branches touch at once (two-point
    contact). Returns a list of (y*, before, after) with ContactPoints on both branches.
    """
    sep = geom.two_point_min_separation
    out = []
    for i in np.flatnonzero(np.abs(np.diff(s)) > sep):
        ya, yb = float(y[i]), float(y[i + 1])
        sa, sb = float(s[i]), float(s[i + 1])
        pa = pb = None
        for _ in range(40):
            ym = 0.5 * (ya + yb)
            sol = solve_contact(geom, ym, psi)
            sm = sol.primary[side].s
            if abs(sm - sa) <= abs(sm - sb):
                ya, pa = ym, sol.primary[side]
            else:
                yb, pb = ym, sol.primary[side]
            if yb - ya < 1e-8:
                break
        pa = pa or solve_contact(geom, ya, psi).primary[side]
        pb = pb or solve_contact(geom, yb, psi).primary[side]
        out.append((0.5 * (ya + yb), pa, pb))
    return out


def compute(geometry_cfg: dict) -> dict:
    """Run the geometry stage. Returns {dataset name: (array, SI units, description)}."""
    cfg = dict(geometry_cfg or {})
    geom = geometry_from_config(cfg)
    y = _shift_grid(cfg)
    yaw_mrad = np.atleast_1d(np.asarray(_get(cfg, "yaw_angles_mrad"), dtype=float))
    if yaw_mrad.ndim != 1 or not np.all(np.isfinite(yaw_mrad)) or np.any(np.abs(yaw_mrad) > 50):
        raise ValueError(f"yaw_angles_mrad={yaw_mrad.tolist()}: expected a list within ±50 mrad")
    psi = yaw_mrad * 1e-3
    amps = np.atleast_1d(np.asarray(_get(cfg, "conicity_amplitudes_m"), dtype=float))
    e0 = float(_get(cfg, "conicity_contact_half_distance_m"))
    from railsqueal.progress import note, task

    with task("railsqueal geometry: contact sweep", psi.size * y.size, "points") as bar:
        res = contact_sweep(geom, y, psi, progress=bar)
        n_two = int(res["two_point"].sum())
        bar.close(f"{n_two} two-point contacts (inner + outer)")
    z0 = solve_contact(geom, 0.0, 0.0).z

    d: dict = {}
    d["lateral_shift"] = (y, "m", "wheelset lateral shift y along +Y_T (towards the curve centre)")
    d["yaw_angle"] = (psi, "rad", "wheelset yaw angle about +Z_T (>0 turns towards +Y_T)")
    d["wheelset/roll_angle"] = (res["roll"], "rad", "wheelset roll about +X_T (>0 lifts inner end)")
    d["wheelset/vertical_displacement"] = (
        res["z"] - z0,
        "m",
        "axle-centre rise relative to the centred, unyawed wheelset",
    )
    d["rolling_radius_difference"] = (
        res["rolling_radius_difference"],
        "m",
        "Δr = r_inner - r_outer (primary contacts)",
    )
    for side, name in enumerate(SIDE_NAMES):
        for f, (ds, units, desc) in _FIELDS.items():
            if f != "gap":
                d[f"{name}/{ds}"] = (res["primary/" + f][side], units, f"{name} wheel: {desc}")
            d[f"{name}/secondary/{ds}"] = (
                res["secondary/" + f][side],
                units,
                f"{name} wheel, second local gap minimum (NaN: none): {desc}",
            )
        d[f"{name}/two_point_contact"] = (
            res["two_point"][side],
            "1",
            f"{name} wheel: 1 where a second point is within the two-point gap tolerance",
        )
        # exact jump shifts (two-point contact configurations) per yaw angle
        jy, js0, js1, jg0, jg1 = [], [], [], [], []
        for j, p in enumerate(psi):
            for ys, pa, pb in locate_jumps(geom, y, res["primary/s"][side, j], float(p), side):
                jy.append((p, ys))
                js0.append(pa.s)
                js1.append(pb.s)
                jg0.append(pa.gamma_track)
                jg1.append(pb.gamma_track)
        jy = np.array(jy, dtype=float).reshape(-1, 2)
        d[f"{name}/jumps/yaw_angle"] = (jy[:, 0], "rad", f"{name}: yaw angle of each contact jump")
        d[f"{name}/jumps/lateral_shift"] = (
            jy[:, 1],
            "m",
            f"{name}: shift y at which the contact jumps (two-point contact)",
        )
        d[f"{name}/jumps/wheel_lateral_position_before"] = (
            np.array(js0),
            "m",
            f"{name}: wheel contact s on the branch below the jump shift",
        )
        d[f"{name}/jumps/wheel_lateral_position_after"] = (
            np.array(js1),
            "m",
            f"{name}: wheel contact s on the branch above the jump shift",
        )
        d[f"{name}/jumps/contact_angle_track_before"] = (
            np.array(jg0),
            "rad",
            f"{name}: contact angle on the branch below the jump shift",
        )
        d[f"{name}/jumps/contact_angle_track_after"] = (
            np.array(jg1),
            "rad",
            f"{name}: contact angle on the branch above the jump shift",
        )
        shifts = ", ".join(f"{1e3 * v:.3f}" for v in jy[:, 1]) or "none"
        note(f"railsqueal geometry: {name} wheel: {len(jy)} contact jump(s) located by "
             f"bisection to 1e-8 m, at y = {shifts} mm")

    j0 = int(np.argmin(np.abs(psi)))
    dr0 = res["rolling_radius_difference"][j0]
    r0 = geom.r0
    ok = [a for a in amps if -a >= y[0] - 1e-12 and a <= y[-1] + 1e-12 and a > 0]
    gk = np.array([equivalent_conicity_klingel(y, dr0, a, e0, r0)[0] for a in ok])
    gh = np.array([equivalent_conicity_harmonic(y, dr0, a) for a in ok])
    d["conicity/amplitude"] = (np.array(ok), "m", "wheelset amplitude ŷ for the conicity")
    d["conicity/equivalent_conicity"] = (
        gk,
        "1",
        "tan gamma_e, EN 15302 principle: Klingel integration of Δr(y) (yaw nearest 0)",
    )
    d["conicity/equivalent_conicity_harmonic"] = (
        gh,
        "1",
        "tan gamma_e by harmonic linearisation of Δr (cross-check)",
    )

    # profiles for plotting / downstream use
    s_w, f_w = P.s1002_outline(geom.profile_spacing)
    d["profiles/wheel_s"] = (s_w, "m", "S1002 outline: s from the taping line (<0 flange)")
    d["profiles/wheel_F"] = (f_w, "m", "S1002 outline: radial offset F(s), radius = r0 + F")
    y_r, z_r = P.uic60_head_outline(geom.profile_spacing)
    d["profiles/rail_y"] = (y_r, "m", "UIC60 head outline: lateral from the rail centre line")
    d["profiles/rail_z"] = (z_r, "m", "UIC60 head outline: depth below the crown")
    d["parameters/nominal_rolling_radius"] = (np.array(geom.r0), "m", "nominal rolling radius r0")
    d["parameters/rail_inclination_angle"] = (np.array(geom.delta), "rad", "rail cant atan(1/40)")
    d["parameters/centred_axle_height"] = (
        np.array(z0),
        "m",
        "axle height of centred wheelset above the top-of-rail level",
    )
    return d


def make_figures(datasets: dict, out_dir: Path) -> list[Path]:
    """Write Fig.-3-like contact positions, Δr(y) and contact angle(y) PNGs; return the paths."""
    from railsqueal._plot import pyplot_into
    from railsqueal.io import dataset_array

    plt, out_dir = pyplot_into(out_dir)

    def a(name):
        return dataset_array(datasets, name)

    y = a("lateral_shift")
    psi = a("yaw_angle")
    j0 = int(np.argmin(np.abs(psi)))
    paths = []

    yaw = f"yaw ψ = {psi[j0] * 1e3:.1f} mrad"
    # Fig. 3-like: inner and outer wheel/rail with contact points for a few shifts (the
    # curving states' own points: stage `tables`, railsqueal.curving.figures)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.2), layout="constrained")
    shifts = [v for v in (-0.006, -0.003, 0.0, 0.003, 0.006) if y[0] <= v <= y[-1]]
    s_w, f_w = a("profiles/wheel_s"), a("profiles/wheel_F")
    y_r, z_r = a("profiles/rail_y"), a("profiles/rail_z")
    for side, name in enumerate(SIDE_NAMES):
        ax = axes[side]
        ax.plot(s_w * 1e3, -f_w * 1e3, "k-", lw=1, label="S1002 wheel (s, -F)")
        # rail in the rail frame, field side to the right: eta > 0 field
        ax.plot(y_r * 1e3, -z_r * 1e3 - 35.0, "0.4", lw=1, label="UIC60 rail (offset -35 mm)")
        i0 = int(np.argmin(np.abs(y)))
        ax.plot(
            a(f"{name}/wheel_lateral_position")[j0, i0] * 1e3,
            0.0,
            "o",
            mfc="none",
            mec="k",
            ms=8,
            label="nominal (y = 0)",
        )
        for v in shifts:
            i = int(np.argmin(np.abs(y - v)))
            sw = a(f"{name}/wheel_lateral_position")[j0, i]
            er = a(f"{name}/rail_lateral_position")[j0, i]
            fw = np.interp(sw, s_w[::-1], f_w[::-1])
            zr = np.interp(abs(er), y_r[y_r >= 0], z_r[y_r >= 0])
            (h,) = ax.plot(sw * 1e3, -fw * 1e3, "s", ms=6, label=f"y = {v * 1e3:+.0f} mm")
            ax.plot(er * 1e3, -zr * 1e3 - 35.0, "s", ms=6, color=h.get_color())
        ax.set_title(f"{name} wheel/rail at {yaw} (s and η: + field side)", fontsize=10)
        ax.set_xlabel("lateral position (mm)")
        ax.set_ylabel("height (mm)")
        ax.set_xlim(-75, 65)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="outside lower center", ncols=4)
    fig.suptitle(f"Contact points of the geometry sweep for a few lateral shifts y at {yaw}",
                 fontsize=10)
    p = out_dir / "geometry_contact_points.png"
    fig.savefig(p, dpi=130)
    plt.close(fig)
    paths.append(p)

    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for j, pj in enumerate(psi):
        ax.plot(y * 1e3, a("rolling_radius_difference")[j] * 1e3,
                label=f"yaw ψ = {pj * 1e3:.1f} mrad")
    ax.set_xlabel("lateral shift y (mm)")
    ax.set_ylabel("Δr = r_inner - r_outer (mm)")
    ax.set_title("Rolling radius difference at each yaw angle of the sweep", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    p = out_dir / "geometry_rolling_radius_difference.png"
    fig.savefig(p, dpi=130)
    plt.close(fig)
    paths.append(p)

    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for name in SIDE_NAMES:
        ax.plot(y * 1e3, np.degrees(a(f"{name}/contact_angle_track")[j0]),
                label=f"{name} wheel")
    ax.set_xlabel("lateral shift y (mm)")
    ax.set_ylabel("contact angle in the track plane (deg)")
    ax.set_title(f"Contact angle of each wheel at {yaw}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    p = out_dir / "geometry_contact_angle.png"
    fig.savefig(p, dpi=130)
    plt.close(fig)
    paths.append(p)
    return paths
