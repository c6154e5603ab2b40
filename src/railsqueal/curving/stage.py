"""Stage edge of the curving model: config -> quasi-static state datasets of one simulation.

``compute(cfg, sim_id, table=None)`` returns ``{name: (array, units, description)}`` (the lead
wires ``railsqueal curving --sim S`` and the HDF5 writing). Names follow the geometry stage:
``wheelset/...`` for the leading wheelset, ``inner/...`` and ``outer/...`` for its wheels
(index 0 = inner = +Y_T), ``vehicle/...`` for all bodies, ``operating/...`` and ``solver/...``.
Frames and signs: docs/conventions.md; theory: docs/theory/curving.md.

A simulation listed in ``curving.prescribed_simulations`` returns the paper's own state
(Simulation I, Tables 3–4; ``data/curving_prescribed_sim1.json``) with ``prescribed = 1``.
"""

from __future__ import annotations

import json
import math
from importlib import resources

import numpy as np

from railsqueal.config import section_defaults
from railsqueal.curving.contact_table import ContactTable, build_contact_table
from railsqueal.curving.creep import Material
from railsqueal.curving.solver import (
    CurvingOptions,
    Operating,
    solve_curving,
    wheelset_details,
)
from railsqueal.curving.vehicle import vehicle_from_config

__all__ = ["DEFAULTS", "compute", "table_from_config", "options_from_config",
           "prescribed_state", "state_datasets"]

#: Defaults of the ``curving`` config section, read from the one config schema.
DEFAULTS = section_defaults("curving")
SIDES = ("inner", "outer")


def _section(cfg, name):
    return dict((cfg or {}).get(name) or {})


def _curving_cfg(cfg):
    c = _section(cfg, "curving")
    unknown = set(c) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"curving config: unknown keys {sorted(unknown)}; expected "
                         f"{sorted(DEFAULTS)}")
    return {**DEFAULTS, **c}


def options_from_config(cfg) -> CurvingOptions:
    c = _curving_cfg(cfg)
    return CurvingOptions(final_law=c["final_creep_law"],
                          continuation_law=c["continuation_creep_law"],
                          continuation_steps=int(c["continuation_steps"]),
                          tolerance=float(c["tolerance"]), gyroscopic=bool(c["gyroscopic"]))


def table_from_config(cfg, workers: int = 1) -> ContactTable:
    """Contact table over the configured (yaw, shift) grid, geometry from the geometry section.

    With ``curving.contact_model = "elastic"`` every contact is the elastic equivalent point at
    the vehicle's static wheel load (total mass · g / 8); ``workers`` processes share the rows.
    """
    from railsqueal.geometry.stage import geometry_from_config

    c = _curving_cfg(cfg)
    geom = geometry_from_config(_section(cfg, "geometry"))
    dy = float(c["table_lateral_shift_step_m"])
    y = np.arange(c["table_lateral_shift_min_m"], c["table_lateral_shift_max_m"] + 0.5 * dy, dy)
    dp = float(c["table_yaw_step_mrad"])
    psi = 1e-3 * np.arange(c["table_yaw_min_mrad"], c["table_yaw_max_mrad"] + 0.5 * dp, dp)
    elastic = None
    if c["contact_model"] == "elastic":
        wheel_load = 0.5 * vehicle_from_config(_section(cfg, "vehicle")).axle_load(9.81)
        elastic = (wheel_load, _material(cfg), float(c["elastic_elements_per_semi_axis"]),
                   str(c["elastic_normal_solver"]))
    elif c["contact_model"] != "rigid":
        raise ValueError(f"curving.contact_model={c['contact_model']!r}: expected 'elastic' "
                         "or 'rigid'")
    from railsqueal.progress import task

    with task(f"railsqueal curving-table: {c['contact_model']} contact, {y.size} shifts per "
              "yaw row", psi.size, "rows", every_update=True) as bar:
        table = build_contact_table(geom, y, psi, elastic=elastic, workers=workers,
                                    progress=bar)
        bar.close(f"{psi.size * y.size} table nodes, {workers} process(es)")
    return table


def _material(cfg):
    steel = {**section_defaults("materials")["steel"],
             **_section(_section(cfg, "materials"), "steel")}
    return Material(youngs_modulus=float(steel["youngs_modulus_pa"]),
                    poisson_ratio=float(steel["poisson_ratio"]))


def _simulation(cfg, sim_id):
    for s in (cfg or {}).get("simulations", []):
        if s.get("id") == sim_id:
            return s
    ids = [s.get("id") for s in (cfg or {}).get("simulations", [])]
    raise ValueError(f"simulation {sim_id!r}: not in the config's simulations {ids}")


def prescribed_state(sim_id: str) -> dict:
    """The paper's quasi-static state (only Simulation I is shipped), as datasets."""
    if sim_id != "I":
        raise ValueError(f"prescribed_simulations: {sim_id!r} has no shipped prescribed state "
                         "(only 'I', from the paper's Tables 3-4)")
    d = json.loads(resources.files("railsqueal.data").joinpath("curving_prescribed_sim1.json")
                   .read_text())
    src = "PRESCRIBED (paper Tables 3-4, Sim. I): "
    w = d["wheelset"]
    out = {
        "prescribed": (np.array(1), "1", "1: values prescribed from the paper, not computed"),
        "wheelset/lateral_shift": (np.array(w["lateral_shift_m"]), "m", src + "lateral shift"),
        "wheelset/vertical_displacement": (np.array(w["vertical_displacement_m"]), "m",
                                           src + "vertical displacement"),
        "wheelset/yaw_angle": (np.array(math.radians(w["yaw_angle_deg"])), "rad",
                               src + "angle of attack"),
        "wheelset/suspension_force_resultant": (np.array(w["suspension_force_resultant_n"]), "N",
                                                src + "X, Y, Z forces from the carbody"),
    }
    for side in SIDES:
        p = d[side]
        out[f"{side}/wheel_lateral_position"] = (np.array(p["wheel_lateral_position_m"]), "m",
                                                 src + "contact on the wheel, s")
        out[f"{side}/rail_lateral_position"] = (np.array(p["rail_lateral_position_m"]), "m",
                                                src + "contact on the rail, eta")
        out[f"{side}/rolling_radius"] = (np.array(p["rolling_radius_m"]), "m", src + "radius")
        out[f"{side}/contact_angle_track"] = (np.array(math.radians(p["contact_angle_track_deg"])),
                                              "rad", src + "normal angle")
        for key, unit in (("longitudinal_creepage", "1"), ("lateral_creepage", "1"),
                          ("spin_creepage_1_m", "1/m"), ("longitudinal_creep_force_n", "N"),
                          ("lateral_creep_force_n", "N"), ("vertical_force_n", "N")):
            name = key.replace("_1_m", "").replace("_n", "") if key.endswith(("_n", "_1_m")) \
                else key
            out[f"{side}/paper_{name}"] = (np.array(p["paper_" + key]), unit,
                                           src + key + " with the paper's (unmapped) sign")
    return out


def _equivalent(pts):
    """Load-weighted equivalent single contact of one wheel (see docs/theory/curving.md §5)."""
    w = np.array([c["weight"] for c in pts])
    f = np.sum([c["weight"] * c["f"] for c in pts], axis=0)
    n = np.sum([c["weight"] * c["n"] for c in pts], axis=0)
    n /= np.linalg.norm(n)
    p = np.sum([c["weight"] * c["p"] for c in pts], axis=0)
    avg = {k: float(np.dot(w, [c[k] for c in pts])) for k in ("xi1", "xi2", "spin")}
    tot = {k: float(np.sum([c[k] for c in pts])) for k in ("N", "F1", "F2", "Mz")}
    fz = float(np.sum([c["Fc"][2] for c in pts]))
    return f, n, p, avg, tot, fz


def _wheel_datasets(name, pts) -> dict:
    f, n, p, avg, tot, fz = _equivalent(pts)
    eq = " (load-weighted over the contact points; = the point itself in one-point contact)"
    rows = {
        "wheel_lateral_position": (f[0], "m", "contact on the wheel: s from the taping line" + eq),
        "rail_lateral_position": (f[1], "m", "contact on the rail: eta (rail frame)" + eq),
        "rolling_radius": (f[5], "m", "rolling radius" + eq),
        "contact_angle_track": (float(np.arctan2(abs(n[1]), n[2])), "rad",
                                "angle of the equivalent normal from Z_T (+ to the track centre)"),
        "longitudinal_creepage": (avg["xi1"], "1", "xi1 = (v_w - v_r).x1 / V" + eq),
        "lateral_creepage": (avg["xi2"], "1", "xi2 = (v_w - v_r).x2 / V" + eq),
        "spin_creepage": (avg["spin"], "1/m", "(omega_w - omega_r).x3 / V" + eq),
        "longitudinal_creep_force": (tot["F1"], "N", "F1 on the wheel (sum over the points)"),
        "lateral_creep_force": (tot["F2"], "N", "F2 on the wheel (sum over the points)"),
        "spin_moment": (tot["Mz"], "N m", "creep moment about x3 (sum over the points)"),
        "normal_force": (tot["N"], "N", "normal force on the wheel (sum over the points)"),
        "vertical_force": (fz, "N", "Z_T component of the contact force (the paper's F3)"),
    }
    out = {f"{name}/{k}": (np.array(v), u, dsc) for k, (v, u, dsc) in rows.items()}
    out[f"{name}/contact_normal"] = (n, "1", "unit normal x3 into the wheel" + eq)
    out[f"{name}/contact_position"] = (p, "m", "contact point, local track frame" + eq)
    out[f"{name}/two_point"] = (np.array(int(len(pts) > 1)), "1", "1: two-point contact")
    desc = "per contact point, largest load share first"
    for key, idx, unit in (("wheel_lateral_position", 0, "m"), ("rail_lateral_position", 1, "m"),
                           ("rolling_radius", 5, "m"), ("contact_angle_track", 6, "rad"),
                           ("hertz_A", 7, "1/m"), ("hertz_B", 8, "1/m")):
        out[f"{name}/points/{key}"] = (np.array([c["f"][idx] for c in pts]), unit, desc)
    for key, dk, unit in (("load_share", "weight", "1"), ("normal_force", "N", "N"),
                          ("longitudinal_creepage", "xi1", "1"), ("lateral_creepage", "xi2", "1"),
                          ("spin_creepage", "spin", "1/m"), ("longitudinal_creep_force", "F1", "N"),
                          ("lateral_creep_force", "F2", "N"), ("spin_moment", "Mz", "N m")):
        out[f"{name}/points/{key}"] = (np.array([c[dk] for c in pts]), unit, desc)
    out[f"{name}/points/contact_normal"] = (np.array([c["n"] for c in pts]), "1", desc)
    return out


def state_datasets(sol, table, material=None) -> dict:
    """Datasets of a computed solution (the leading wheelset in detail, all bodies)."""
    material = material or Material()
    out = {"prescribed": (np.array(0), "1", "0: computed by railsqueal.curving")}
    dets = [wheelset_details(sol, table, k, material) for k in range(4)]
    d = dets[0]
    out["wheelset/lateral_shift"] = (np.array(d["y"]), "m", "leading wheelset lateral shift y")
    out["wheelset/vertical_displacement"] = (
        np.array(d["z"] - table.z0), "m", "axle-centre rise w.r.t. the centred wheelset")
    out["wheelset/yaw_angle"] = (np.array(d["psi"]), "rad",
                                 "angle of attack (yaw about +Z_T w.r.t. the local track)")
    out["wheelset/roll_angle"] = (np.array(d["roll"]), "rad", "roll about +X_T")
    out["wheelset/longitudinal_shift"] = (np.array(d["x"]), "m", "shift along X_T")
    out["wheelset/angular_velocity"] = (np.array(d["Omega"]), "rad/s",
                                        "spin Omega = V (1 + eps) / r0 about the axle")
    out["wheelset/spin_perturbation"] = (np.array(d["eps"]), "1", "eps of Omega")
    boxes = np.array(d["boxes"])
    out["wheelset/axlebox_force"] = (boxes, "N", "primary suspension force on the leading "
                                     "wheelset, [inner(left), outer(right)] x [X_T, Y_T, Z_T]")
    out["wheelset/suspension_force_resultant"] = (
        boxes.sum(axis=0) + d["body_force"], "N",
        "axlebox forces plus the wheelset's own weight/centrifugal force (the paper's Table 3 "
        "X, Y, Z: the wheelset's external non-contact load)")
    out["wheelset/axlebox_force_resultant"] = (boxes.sum(axis=0), "N", "sum of the axlebox forces")
    for side, name in enumerate(SIDES):
        pts = [c for c in d["contacts"] if c["side"] == side]
        pts.sort(key=lambda c: -c["weight"])
        out.update(_wheel_datasets(name, pts))
    ws = sol.u[:24].reshape(4, 6)
    out["vehicle/wheelset_lateral_shift"] = (ws[:, 1] * 1e-3, "m", "wheelsets 0..3 front to rear")
    out["vehicle/wheelset_yaw_angle"] = (ws[:, 2] * 1e-3, "rad", "wheelsets 0..3")
    out["vehicle/wheelset_longitudinal_shift"] = (ws[:, 0] * 1e-3, "m", "wheelsets 0..3")
    out["vehicle/wheelset_spin_perturbation"] = (ws[:, 3] * 1e-3, "1", "wheelsets 0..3")
    out["vehicle/normal_force"] = (np.array([ws[:, 4], ws[:, 5]]).T * dets[0]["axle_load"] / 2,
                                   "N", "wheel normal force, [wheelset, inner/outer]")
    for key, dk in (("lateral_creepage", "xi2"), ("longitudinal_creepage", "xi1"),
                    ("spin_creepage", "spin")):
        arr = np.array([[sum(c["weight"] * c[dk] for c in dd["contacts"] if c["side"] == s)
                         for s in (0, 1)] for dd in dets])
        out[f"vehicle/{key}"] = (arr, "1" if dk != "spin" else "1/m",
                                 "load-weighted over the contact points, [wheelset, inner/outer]")
    bg = sol.u[24:30].reshape(2, 3) * 1e-3
    out["vehicle/bogie_lateral_shift"] = (bg[:, 1], "m", "bogies front, rear")
    out["vehicle/bogie_yaw_angle"] = (bg[:, 2], "rad", "bogies front, rear")
    out["vehicle/carbody_lateral_shift"] = (np.array(sol.u[30] * 1e-3), "m", "carbody")
    out["vehicle/carbody_yaw_angle"] = (np.array(sol.u[31] * 1e-3), "rad", "carbody")
    op = sol.operating
    out["operating/radius"] = (np.array(op.radius), "m", "curve radius")
    out["operating/speed"] = (np.array(op.speed), "m/s", "speed")
    out["operating/friction"] = (np.array(op.friction), "1", "friction coefficient")
    out["operating/cant_angle"] = (np.array(sol.theta), "rad", "track cant angle")
    out["operating/cant"] = (np.array(op.rail_distance * math.sin(sol.theta)), "m",
                             "superelevation h = s sin(theta)")
    out["solver/residual_max"] = (np.array(sol.residual_max), "1",
                                  "max |residual| / axle load (moments / (axle load * 1 m))")
    out["solver/residuals_leading_wheelset"] = (d["residual"], "1", "Fx,Fy,Fz,Mx,My,Mz / W")
    return out


def compute(cfg: dict, sim_id: str, table: ContactTable | None = None) -> dict:
    """Quasi-static state datasets of simulation ``sim_id`` (pure function of the config)."""
    c = _curving_cfg(cfg)
    sim = _simulation(cfg, sim_id)
    if sim_id in c["prescribed_simulations"]:
        return prescribed_state(sim_id)
    table = table_from_config(cfg) if table is None else table
    op = Operating(radius=float(sim["radius_m"]), speed=float(sim["speed_kmh"]) / 3.6,
                   friction=float(sim["friction"]), rail_distance=float(c["rail_distance_m"]))
    vehicle = vehicle_from_config(_section(cfg, "vehicle"))
    mat = _material(cfg)
    from railsqueal.progress import task

    with task(f"railsqueal curving {sim_id}: continuation from straight track", None, "solves",
              every_update=True) as bar:
        sol = solve_curving(vehicle, table, op, mat, options_from_config(cfg), progress=bar)
        bar.close(f"equilibrium at R = {op.radius:g} m, mu = {op.friction:g}: max residual "
                  f"{sol.residual_max:.2e} of the axle load (tolerance "
                  f"{options_from_config(cfg).tolerance:.0e})")
    return state_datasets(sol, table, mat)
