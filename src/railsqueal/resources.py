"""Resource guard: each stage's element counts and memory, estimated from the configuration.

:func:`estimates` gives, per Snakemake rule, the counts of the arrays that grow with the
configuration (lateral shifts × yaw angles of the geometry sweep, mesh nodes × modes of the
wheelset, contact-grid elements, time steps of the recorders, …) and the memory they need on
top of a measured fixed part (interpreter, libraries, numba). :func:`check` compares each
estimate with ``resources.memory_limit_mb.<rule>`` (defaults: the rule's ``mem_mb`` of the SLURM
profile) and returns one message per stage that would not fit, naming the keys that set the
size, their values, the estimate and the limit. :func:`railsqueal.config.validate` calls it, so
`railsqueal config`, every stage run with ``--configfile`` and the Snakefile refuse such a
configuration before any work starts (issue 14).

The estimates are models, not measurements: the arrays each stage allocates (counted from the
code) plus a fixed part, checked against the measured maximum RSS of the paper's and the test
configuration in tests/test_resources.py (within a factor 2). They are meant to catch a
configuration that is orders of magnitude too large, not to size a job to the megabyte. Pure
arithmetic on the configuration: no model module is imported.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

__all__ = ["Estimate", "estimates", "check", "CURVING_TABLE_PROCESSES"]

MB = 1.0e6
_F8 = 8  # bytes per float64

#: processes of the curving-table rule (its `threads:`, one process per thread)
CURVING_TABLE_PROCESSES = 2

# Fixed part of each stage (MB): the maximum RSS measured with a configuration whose arrays are
# small (Snakemake benchmark files of the test configuration, 2026-12-16, and the SLURM profile's
# comments): interpreter, numpy/scipy/h5py, numba and its cache, matplotlib for figures.
_BASE_MB = {
    "geometry": 190.0,
    "wheelset_modes": 350.0,
    "rail_modes": 220.0,
    "curving_table": 330.0,  # per process
    "curving": 220.0,
    "simulate": 480.0,
    "spectrum": 280.0,
    "simulation_figures": 330.0,
    "contact_figures": 250.0,
    "stability": 480.0,
}

# Measured sizes the models scale from (the test configuration's artifacts, 2026-12-16):
# wheelset: 4299 mesh nodes at mesh_size_m = 0.04 and 103 modes below 3 kHz; 373 modes below
# 9 kHz at 0.02 m (docs/benchmarks.md) -> modes ~ f^1.17. Rail: 852 section DOFs at
# mesh_size_m = 0.02 / mesh_head_size_m = 0.01; 793 modes up to 3.3 kHz on 42 m, 3482 up to
# 9.9 kHz -> modes ~ L f^1.35.
_WS_NODES_REF, _WS_H_REF = 4299.0, 0.04
_WS_MODES_REF, _WS_F_REF, _WS_F_EXP = 103.0, 3000.0, 1.17
_RAIL_DOF_REF, _RAIL_H_REF, _RAIL_HEAD_REF = 852.0, 0.02, 0.01
_RAIL_MODES_REF, _RAIL_F_REF, _RAIL_L_REF, _RAIL_F_EXP = 793.0, 3300.0, 42.0, 1.35
#: wheel tread length per wheel on the meridian section (S1002: s = -0.070 ... 0.060 m), m
_TREAD_LENGTH = 0.130
#: quasi-static Hertz semi-axis bound for the contact grids (the paper's largest is 7.3 mm along
#: x1, outer wheel of Simulation I: docs/benchmarks.md), m
_SEMI_AXIS = 8.0e-3
#: a dynamic patch the recorders keep per step: F1, F2, F3, μF3, |Ft|, ξ1, ξ2, spin, slip
#: fraction, contact loss, sweeps (dynamics.loop.N_REC) per wheel; rigid motion (6); modal
#: energy by family (5 families + 2 rails); the energy audit (dynamics.loop.N_WORK, when
#: dynamics.energy_audit)
_REC_PER_STEP = 2 * 11 + 6 + 7
_AUDIT_PER_STEP = 13
#: wheel-load semi-axes of the elastic contact candidates: the candidate region (gap below
#: 0.25 mm) is about 4 times the contact area, which is ~π e² elements (e per semi-axis)
_ELASTIC_CANDIDATE_FACTOR = 4.0
#: fields of the geometry sweep per (yaw, shift): 15 per contact point, primary and secondary,
#: both wheels, plus roll, z, the two-point flag and the rolling-radius difference
_GEOMETRY_PER_POINT = 2 * 2 * 15 + 3
#: fields of the curving table per (yaw, shift): 12 per point, 2 points per wheel, 2 wheels
_TABLE_PER_POINT = 2 * 2 * 12 + 2


@dataclass(frozen=True)
class Estimate:
    """Memory estimate of one rule's job."""

    rule: str
    memory_mb: float
    #: what the size is made of, in words (counts)
    detail: str
    #: (config key, value) pairs that set the size, the most sensitive first
    keys: tuple = field(default_factory=tuple)


def _num(value) -> str:
    """A configured value as the user wrote it (no numpy reprs)."""
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float) or hasattr(value, "__float__"):
        return repr(float(value))
    if isinstance(value, (list, tuple)):
        return f"[{', '.join(_num(v) for v in value)}]"
    return repr(value)


def _count(lo: float, hi: float, step: float) -> int:
    """Points of a range swept in steps, as the stages build it (both ends included)."""
    return int(math.floor((hi - lo) / step + 0.5)) + 1


def _geometry(cfg: Mapping) -> Estimate:
    g = cfg["geometry"]
    n_y = _count(g["lateral_shift_min_m"], g["lateral_shift_max_m"], g["lateral_shift_step_m"])
    n_yaw = len(g["yaw_angles_mrad"])
    # wheel and rail profile samples of the contact search (a few arrays each)
    n_profile = int(0.14 / g["profile_spacing_m"]) + 1
    arrays = n_y * n_yaw * _GEOMETRY_PER_POINT * _F8 + 20 * n_profile * _F8
    return Estimate(
        "geometry", _BASE_MB["geometry"] + arrays / MB,
        f"{n_y:,} lateral shifts × {n_yaw} yaw angle(s), {n_profile:,} profile samples",
        (("geometry.lateral_shift_step_m", g["lateral_shift_step_m"]),
         ("geometry.lateral_shift_min_m", g["lateral_shift_min_m"]),
         ("geometry.lateral_shift_max_m", g["lateral_shift_max_m"]),
         ("geometry.yaw_angles_mrad", g["yaw_angles_mrad"]),
         ("geometry.profile_spacing_m", g["profile_spacing_m"])))


def _wheelset_sizes(cfg: Mapping) -> tuple[int, int]:
    """(mesh nodes of the meridian section, modes below f_max) of the wheelset stage."""
    w = cfg["wheelset"]
    h = float(w["mesh_size_m"])
    nodes = _WS_NODES_REF * (_WS_H_REF / h) ** 2
    # refined band along both treads (element size h × tread_size_factor over the refine
    # distance) and the corners (graded from h × corner_size_factor: ~ log-many rings)
    h_t = h * float(w["tread_size_factor"])
    band = 2 * _TREAD_LENGTH * max(float(w["tread_refine_distance_m"]), h_t)
    nodes += 4.0 * band / h_t**2
    h_c = h * float(w["corner_size_factor"])
    nodes += 40 * 30.0 * max(1.0, math.log(h / h_c))
    f_max = float(cfg["discretisation"]["f_max_hz"])
    modes = _WS_MODES_REF * (f_max / _WS_F_REF) ** _WS_F_EXP
    return int(nodes), int(math.ceil(modes))


def _wheelset(cfg: Mapping) -> Estimate:
    w = cfg["wheelset"]
    nodes, modes = _wheelset_sizes(cfg)
    # the mode shapes on the whole mesh (nodes × 3 × modes), stacked once more when sorted,
    # the matrices A, B, D, E (modes²), Φ and Φ,θ at the tread samples
    n_tread = int(0.125 / float(w["tread_sample_spacing_m"])) + 1
    arrays = (2 * nodes * 3 * modes + 4 * modes**2 + 4 * 2 * n_tread * 3 * modes) * _F8
    return Estimate(
        "wheelset_modes", _BASE_MB["wheelset_modes"] + arrays / MB,
        f"~{nodes:,} mesh nodes × ~{modes:,} modes below discretisation.f_max_hz",
        (("wheelset.mesh_size_m", w["mesh_size_m"]),
         ("discretisation.f_max_hz", cfg["discretisation"]["f_max_hz"]),
         ("wheelset.tread_size_factor", w["tread_size_factor"]),
         ("wheelset.corner_size_factor", w["corner_size_factor"]),
         ("wheelset.tread_sample_spacing_m", w["tread_sample_spacing_m"])))


def _rail_sizes(cfg: Mapping) -> tuple[int, int, int]:
    """(section DOFs, rail modes, wavenumber blocks) of the rail stage."""
    t = cfg["track"]
    h, hh = float(t["mesh_size_m"]), float(t["mesh_head_size_m"])
    # about half the section's DOFs sit in the head at the reference sizes
    dofs = 0.5 * _RAIL_DOF_REF * ((_RAIL_H_REF / h) ** 2 + (_RAIL_HEAD_REF / hh) ** 2)
    f = float(cfg["discretisation"]["f_max_hz"]) * (1.0 + float(t["frequency_margin"]))
    scale = float(t["rail_length_m"]) / _RAIL_L_REF
    modes = _RAIL_MODES_REF * scale * (f / _RAIL_F_REF) ** _RAIL_F_EXP
    blocks = 114.0 * scale * (f / _RAIL_F_REF)  # wavenumbers below f: ~ L f (bending ~ f^0.5)
    return int(dofs), int(math.ceil(modes)), max(1, int(math.ceil(blocks)))


def _rail(cfg: Mapping) -> Estimate:
    t = cfg["track"]
    dofs, modes, blocks = _rail_sizes(cfg)
    per_block = modes / blocks
    # per wavenumber: a sparse factor (~60 entries per DOF in 2D) and the Krylov basis; kept:
    # the section vectors of the modes (DOFs × modes of a block ... few blocks), the block
    # matrices of Eq. (24) (4 × Σ n_b²) and θ, ∂θ/∂x at the contact
    solve = (dofs * 60 * 12 + dofs * 3 * per_block * _F8 + 2 * dofs * 400 * _F8 * (dofs <= 400))
    kept = (4 * blocks * per_block**2 * 3 + 6 * modes + dofs * min(modes, 400)) * _F8
    n_rec = int(t["receptance_n_points"])
    arrays = solve + kept + n_rec * modes * 16
    return Estimate(
        "rail_modes", _BASE_MB["rail_modes"] + arrays / MB,
        f"~{dofs:,} section DOFs, ~{modes:,} rail modes in ~{blocks:,} wavenumber blocks",
        (("track.mesh_head_size_m", t["mesh_head_size_m"]),
         ("track.mesh_size_m", t["mesh_size_m"]),
         ("track.rail_length_m", t["rail_length_m"]),
         ("discretisation.f_max_hz", cfg["discretisation"]["f_max_hz"]),
         ("track.frequency_margin", t["frequency_margin"]),
         ("track.receptance_n_points", t["receptance_n_points"])))


def _table_points(c: Mapping) -> tuple[int, int]:
    n_y = _count(c["table_lateral_shift_min_m"], c["table_lateral_shift_max_m"],
                 c["table_lateral_shift_step_m"])
    n_psi = _count(c["table_yaw_min_mrad"], c["table_yaw_max_mrad"], c["table_yaw_step_mrad"])
    return n_y, n_psi


def _curving_table(cfg: Mapping) -> Estimate:
    c = cfg["curving"]
    n_y, n_psi = _table_points(c)
    per_process = _BASE_MB["curving_table"] * MB
    detail = f"{n_psi:,} yaw angles × {n_y:,} lateral shifts"
    keys = [("curving.table_yaw_step_mrad", c["table_yaw_step_mrad"]),
            ("curving.table_yaw_min_mrad", c["table_yaw_min_mrad"]),
            ("curving.table_yaw_max_mrad", c["table_yaw_max_mrad"]),
            ("curving.table_lateral_shift_step_m", c["table_lateral_shift_step_m"]),
            ("curving.table_lateral_shift_min_m", c["table_lateral_shift_min_m"]),
            ("curving.table_lateral_shift_max_m", c["table_lateral_shift_max_m"])]
    if c["contact_model"] == "elastic":
        e = float(c["elastic_elements_per_semi_axis"])
        n_cand = int(_ELASTIC_CANDIDATE_FACTOR * math.pi * e * e)
        # dense influence matrix of the candidates and its Cholesky factor, per process
        per_process += 2 * n_cand**2 * _F8
        detail += f", ~{n_cand:,} elastic-contact elements per patch"
        keys.insert(0, ("curving.elastic_elements_per_semi_axis", e))
    table = n_y * n_psi * _TABLE_PER_POINT * _F8
    total = CURVING_TABLE_PROCESSES * per_process + 2 * table
    return Estimate("curving_table", total / MB,
                    detail + f", {CURVING_TABLE_PROCESSES} processes", tuple(keys))


def _curving(cfg: Mapping) -> Estimate:
    c = cfg["curving"]
    n_y, n_psi = _table_points(c)
    table = n_y * n_psi * _TABLE_PER_POINT * _F8
    return Estimate("curving", _BASE_MB["curving"] + 2 * table / MB,
                    f"contact table of {n_psi:,} yaw angles × {n_y:,} lateral shifts",
                    (("curving.table_yaw_step_mrad", c["table_yaw_step_mrad"]),
                     ("curving.table_lateral_shift_step_m", c["table_lateral_shift_step_m"])))


def _grid(cfg: Mapping, side: str) -> tuple[int, int]:
    """Tangential grid of one wheel over the bound semi-axes (dynamics.system.contact_grid)."""
    c, d = cfg["contact"], cfg["dynamics"]
    margin, n_min = float(d["grid_margin"]), float(d["min_elements_across"])
    dy = min(float(c[f"grid_lateral_{side}_m"]), 2.0 * _SEMI_AXIS / n_min)
    n1 = max(3, math.ceil(2.0 * margin * _SEMI_AXIS / float(c["grid_rolling_m"])))
    n2 = max(3, math.ceil(2.0 * margin * _SEMI_AXIS / dy), math.ceil(margin * n_min))
    return n1, n2


def _steps(cfg: Mapping) -> tuple[int, float]:
    disc = cfg["discretisation"]
    dt = float(disc["time_step_s"])
    return max(1, int(round(float(disc["duration_s"]) / dt))), dt


def _simulate(cfg: Mapping) -> Estimate:
    d = cfg["dynamics"]
    n_steps, dt = _steps(cfg)
    _, nw = _wheelset_sizes(cfg)
    _, nr, blocks = _rail_sizes(cfg)
    (n1i, n2i), (n1o, n2o) = _grid(cfg, "inner"), _grid(cfg, "outer")
    n1, n2 = max(n1i, n1o), max(n2i, n2o)
    n_q = min(n_steps, max(1, int(round(float(d["modal_window_s"]) / dt))))
    n_patch = 0
    if d["contact_model"] == "kalker":
        n_patch = min(n_steps, int(round(float(d["patch_window_s"]) / dt)))
        n_patch //= int(d["patch_every_steps"])
    # the recorders, and their copies in the artifact's datasets (written once at the end)
    per_step = _REC_PER_STEP + 1 + (_AUDIT_PER_STEP if d.get("energy_audit", True) else 0)
    rec = 2 * n_steps * per_step * _F8
    modal = 2 * n_q * nw * _F8
    patch = 2 * max(n_patch, 1) * 2 * n1 * n2 * (2 * _F8 + 1 + _F8)
    # the non-steady Kalker state of both wheels: compact kernels over (2 n1 - 1)(2 n2 - 1)
    kalker = sum(12 * 4 * a * b * _F8 for a, b in ((n1i, n2i), (n1o, n2o)))
    # the structure: both rails' block matrices and contact columns, the wheelset's matrices
    per_block = nr / blocks
    structure = (2 * 6 * blocks * per_block**2 + 2 * 8 * nr + 8 * nw * nw) * _F8
    arrays = rec + modal + patch + kalker + structure
    return Estimate(
        "simulate", _BASE_MB["simulate"] + arrays / MB,
        f"{n_steps:,} time steps recorded, wheelset modal coordinates over {n_q:,} steps × "
        f"~{nw:,} modes, {max(n_patch, 0):,} patch snapshots of {n1:,} × {n2:,} elements, "
        f"~{nr:,} modes per rail",
        (("discretisation.time_step_s", cfg["discretisation"]["time_step_s"]),
         ("discretisation.duration_s", cfg["discretisation"]["duration_s"]),
         ("dynamics.modal_window_s", d["modal_window_s"]),
         ("dynamics.patch_window_s", d["patch_window_s"]),
         ("dynamics.patch_every_steps", d["patch_every_steps"]),
         ("contact.grid_rolling_m", cfg["contact"]["grid_rolling_m"]),
         ("contact.grid_lateral_inner_m", cfg["contact"]["grid_lateral_inner_m"]),
         ("contact.grid_lateral_outer_m", cfg["contact"]["grid_lateral_outer_m"]),
         ("dynamics.grid_margin", d["grid_margin"]),
         ("discretisation.f_max_hz", cfg["discretisation"]["f_max_hz"])))


def _spectrum_like(cfg: Mapping, rule: str) -> Estimate:
    n_steps, _ = _steps(cfg)
    n_sig = len(cfg["analysis"]["signals"])
    # the simulation artifact's records read whole, then per analysed signal and wheel the
    # windowed record and its complex spectrum
    arrays = n_steps * (_REC_PER_STEP + 1) * _F8 + 2 * n_sig * n_steps * 4 * _F8
    return Estimate(
        rule, _BASE_MB[rule] + arrays / MB,
        f"{n_steps:,} recorded time steps, {n_sig} signals per wheel",
        (("discretisation.time_step_s", cfg["discretisation"]["time_step_s"]),
         ("discretisation.duration_s", cfg["discretisation"]["duration_s"])))


def _contact_figures(cfg: Mapping) -> Estimate:
    c = cfg["contact"]
    # the figures' grid covers 1.15 × the semi-axes of the Simulation I inner patch (bounded
    # here by the largest quasi-static semi-axis), with the configured element sizes; the
    # steady and the non-steady solvers keep compact kernels over (2 n1 - 1)(2 n2 - 1)
    n1 = max(1, math.ceil(2.0 * 1.15 * _SEMI_AXIS / float(c["grid_rolling_m"])))
    n2 = max(1, math.ceil(2.0 * 1.15 * _SEMI_AXIS / float(c["grid_lateral_inner_m"])))
    arrays = 2 * (12 * 4 * n1 * n2 + 30 * n1 * n2) * _F8
    return Estimate(
        "contact_figures", _BASE_MB["contact_figures"] + arrays / MB,
        f"contact grid of ~{n1:,} × {n2:,} elements",
        (("contact.grid_rolling_m", c["grid_rolling_m"]),
         ("contact.grid_lateral_inner_m", c["grid_lateral_inner_m"])))


def _stability(cfg: Mapping) -> Estimate:
    _, nw = _wheelset_sizes(cfg)
    _, nr, blocks = _rail_sizes(cfg)
    # the wheelset's first-order eigenproblem with both eigenvector sets (complex, 2nw), the
    # rail blocks' residues, and per contact the dense influence, recursion and Schur matrices
    # over the elements in contact (at most the grid's 0.79·n1·n2 inside the ellipse)
    wheel = 6 * (2 * nw) ** 2 * 2 * _F8
    rail = 2 * 12 * nr * 2 * _F8
    contact = 0.0
    for side in ("inner", "outer"):
        n1, n2 = _grid(cfg, side)
        m2 = 2 * 0.79 * n1 * n2 / cfg["dynamics"]["grid_margin"] ** 2
        contact += 10 * m2 * m2 * 2 * _F8
    arrays = wheel + rail + contact
    return Estimate(
        "stability", _BASE_MB["stability"] + arrays / MB,
        f"~{nw:,} wheelset modes (first-order eigenproblem), ~{nr:,} modes per rail in "
        f"{blocks:,} blocks, dense linearised contact steps",
        (("discretisation.f_max_hz", cfg["discretisation"]["f_max_hz"]),
         ("contact.grid_rolling_m", cfg["contact"]["grid_rolling_m"]),
         ("contact.grid_lateral_inner_m", cfg["contact"]["grid_lateral_inner_m"]),
         ("contact.grid_lateral_outer_m", cfg["contact"]["grid_lateral_outer_m"])))


_ESTIMATORS = {
    "geometry": _geometry,
    "wheelset_modes": _wheelset,
    "rail_modes": _rail,
    "curving_table": _curving_table,
    "curving": _curving,
    "simulate": _simulate,
    "spectrum": lambda cfg: _spectrum_like(cfg, "spectrum"),
    "simulation_figures": lambda cfg: _spectrum_like(cfg, "simulation_figures"),
    "contact_figures": _contact_figures,
    "stability": _stability,
}


def estimates(cfg: Mapping) -> dict[str, Estimate]:
    """Memory estimate of every rule's job for a complete, schema-valid configuration."""
    return {rule: fn(cfg) for rule, fn in _ESTIMATORS.items()}


def _culprit(cfg: Mapping, rule: str, est: Estimate) -> int:
    """Index in ``est.keys`` of the key whose schema default shrinks the estimate most."""
    import copy

    from railsqueal.config import section_defaults

    best, best_mb = 0, est.memory_mb
    for i, (key, _) in enumerate(est.keys):
        section, name = key.split(".")
        trial = copy.deepcopy(dict(cfg))
        trial[section] = {**trial[section], name: section_defaults(section)[name]}
        mb = _ESTIMATORS[rule](trial).memory_mb
        if mb < best_mb:
            best, best_mb = i, mb
    return best


def check(cfg: Mapping) -> list[str]:
    """One message per stage whose estimate exceeds ``resources.memory_limit_mb.<rule>``.

    The message leads with the key whose default would shrink the estimate most and lists
    the other keys the estimate follows, with their values.
    """
    limits = cfg["resources"]["memory_limit_mb"]
    errors = []
    for rule, est in estimates(cfg).items():
        limit = float(limits[rule])
        if est.memory_mb <= limit:
            continue
        lead = _culprit(cfg, rule, est)
        key, value = est.keys[lead]
        set_by = ", ".join(f"{k} = {_num(v)}" for i, (k, v) in enumerate(est.keys) if i != lead)
        errors.append(
            f"{key}: value {_num(value)}; the {rule} stage would need about "
            f"{est.memory_mb:,.0f} MB ({est.detail}), expected at most "
            f"resources.memory_limit_mb.{rule} = {limit:,.0f} MB: coarsen {key} (the estimate "
            f"also follows {set_by}), or raise the limit with the job's memory (SLURM: "
            f"--set-resources {rule}:mem_mb=...)")
    return errors
