"""Stage runners: config in, one HDF5 artifact (and figures) out.

The command line (:mod:`railsqueal.cli`) and the Snakemake rules both go through these
functions; the physics lives in the model subpackages, which know nothing of files.
:func:`source_hash` gives, per stage, the digest of the package sources that determine its
artifact, which the rules pass as a ``params`` value so that editing a kernel reruns exactly
the stages it affects (DESIGN.md §2).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from functools import cache
from pathlib import Path

from railsqueal import config as rsconfig
from railsqueal import io

PACKAGE_ROOT = Path(__file__).resolve().parent

#: Files (globs relative to the package root) whose content determines each stage's artifact.
_COMMON_SOURCES = ("__init__.py", "_env.py", "config.py", "io.py", "pipeline.py", "progress.py",
                   "schemas/*.json")
_GEOMETRY_SOURCES = ("geometry/*.py", "data/geometry_*", "data/manchester_*")
_CURVING_SOURCES = (
    *_GEOMETRY_SOURCES,
    "curving/*.py",
    "contact/*.py",
    "data/curving_*",
    "data/vehicle_*",
    "data/kalker_*",
)
_SPECTRUM_SOURCES = ("analysis/__init__.py", "analysis/spectrum.py", "analysis/peaks.py",
                     "analysis/stage.py", "analysis/squeal_tables.py")
_SQUEAL_TABLE_SOURCES = (*_SPECTRUM_SOURCES, "analysis/tables.py", "_tables.py",
                         "data/__init__.py", "data/paper_*", "wheelset/report.py",
                         "wheelset/rotation.py")
STAGE_SOURCES: dict[str, tuple[str, ...]] = {
    "geometry": (*_COMMON_SOURCES, *_GEOMETRY_SOURCES),
    "wheelset-modes": (
        *_COMMON_SOURCES,
        "fem/*.py",
        "wheelset/*.py",
        "geometry/profiles.py",
        "_tables.py",
        "_plot.py",
    ),
    "rail-modes": (
        *_COMMON_SOURCES,
        "fem/*.py",
        "track/*.py",
        "geometry/profiles.py",
        "data/uic60_*",
    ),
    "curving-table": (*_COMMON_SOURCES, *_GEOMETRY_SOURCES, "curving/contact_table.py"),
    "curving": (*_COMMON_SOURCES, *_CURVING_SOURCES),
    "simulate": (*_COMMON_SOURCES, "dynamics/*.py", "contact/*.py", "geometry/*.py",
                 "track/moving_frame.py", "track/stage.py", "track/rail_modes.py",
                 "track/section.py", "fem/waveguide.py", "wheelset/rotation.py",
                 "curving/vehicle.py"),
    "tables": (*_COMMON_SOURCES, "analysis/*.py", "_tables.py", "data/paper_*", "_plot.py",
               "curving/figures.py", "geometry/profiles.py", "data/s1002_*", "data/uic60_*",
               "contact/hertz.py", "contact/elliptic.py"),
    # post-processing of the simulations (issue 12)
    "spectrum": (*_COMMON_SOURCES, *_SPECTRUM_SOURCES),
    "simulation-figures": (*_COMMON_SOURCES, *_SPECTRUM_SOURCES, "_plot.py",
                           "analysis/sim_figures.py", "contact/types.py"),
    "squeal-tables": (*_COMMON_SOURCES, *_SQUEAL_TABLE_SOURCES),
    "squeal-figures": (*_COMMON_SOURCES, *_SQUEAL_TABLE_SOURCES, "_plot.py",
                       "analysis/sim_figures.py", "wheelset/figures.py", "fem/gmsh_tools.py"),
    "contact-figures": (*_COMMON_SOURCES, "_plot.py", "contact/*.py"),
    "stability": (*_COMMON_SOURCES, "dynamics/*.py", "contact/*.py", "geometry/*.py",
                  "stability/*.py", "track/moving_frame.py", "track/stage.py",
                  "track/rail_modes.py", "track/section.py", "fem/waveguide.py",
                  "wheelset/rotation.py", "curving/vehicle.py"),
    "stability-table": (*_COMMON_SOURCES, "stability/stage.py", "_tables.py", "data/paper_*"),
    "squeal-map": (*_COMMON_SOURCES, "stability/stage.py", "_tables.py", "_plot.py"),
    "warmup": ("__init__.py", "_env.py", "warmup.py", "contact/*.py", "curving/creep.py",
               "dynamics/*.py"),
}

#: Artifact schema of each stage.
STAGE_SCHEMAS: dict[str, str] = {
    "geometry": "railsqueal.contact_geometry/1",
    "wheelset-modes": "railsqueal.wheelset_modes/1",
    "rail-modes": "railsqueal.rail_modes/1",
    "curving-table": "railsqueal.curving_contact_table/1",
    "curving": "railsqueal.curving_state/1",
    "simulate": "railsqueal.simulation/1",
    "stability": "railsqueal.stability/1",
    "spectrum": "railsqueal.spectrum/1",
}


@cache
def source_hash(stage: str) -> str:
    """sha256 over the (relative path, content) of the stage's source files."""
    if stage not in STAGE_SOURCES:
        raise ValueError(f"stage: value {stage!r}; expected one of {', '.join(STAGE_SOURCES)}")
    files = sorted({p for pattern in STAGE_SOURCES[stage] for p in PACKAGE_ROOT.glob(pattern)})
    h = hashlib.sha256()
    for path in files:
        if path.is_file() and "__pycache__" not in path.parts:
            h.update(str(path.relative_to(PACKAGE_ROOT)).encode() + b"\0")
            h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def _as_datasets(raw: Mapping[str, tuple]) -> dict[str, io.Dataset]:
    out = {}
    for name, entry in raw.items():
        data, units, description = entry
        out[name] = io.Dataset(data, units, description)
    return out


def _write_stage(
    stage: str,
    output: str | Path,
    raw: Mapping[str, tuple],
    cfg: Mapping,
    sim_id: str | None = None,
    inputs: Mapping[str, str | Path] | None = None,
    attrs: Mapping | None = None,
) -> Path:
    """Write a stage's datasets with its schema, config digest and source hash."""
    return io.write_artifact(
        output,
        STAGE_SCHEMAS[stage],
        _as_datasets(raw),
        config_digest=rsconfig.digest(cfg, stage, sim_id),
        inputs=inputs,
        attrs={"source_hash": source_hash(stage), **(attrs or {})},
    )


def run_geometry(cfg: Mapping, output: str | Path, figures_dir: str | Path | None = None) -> Path:
    """Stage ``railsqueal geometry``: contact geometry of S1002 on UIC60 (DESIGN.md §2)."""
    from railsqueal.geometry import stage

    raw = stage.compute(cfg["geometry"])
    path = _write_stage("geometry", output, raw, cfg)
    if figures_dir is not None:
        stage.make_figures(raw, Path(figures_dir))
    return path


def wheelset_section(cfg: Mapping) -> dict:
    """The wheelset section with the radius and taping lines of the geometry section (one
    source for both stages)."""
    geometry = cfg["geometry"]
    section = dict(cfg["wheelset"])
    section["nominal_radius_m"] = geometry["nominal_rolling_radius_m"]
    section["taping_line_half_distance_m"] = geometry["flange_back_distance_m"] / 2 + 0.070
    return section


def run_wheelset_modes(
    cfg: Mapping,
    output: str | Path,
    figures_dir: str | Path | None = None,
    report_dir: str | Path | None = None,
) -> list[Path]:
    """Stage ``railsqueal wheelset-modes``: harmonic FE modes and the matrices of Eq. (2);
    optionally the mode table with the paper's Table 6 beside ours, and Fig. 8-like figures."""
    from railsqueal.wheelset import figures, report, stage

    raw = stage.compute(
        wheelset_section(cfg), cfg["discretisation"]["f_max_hz"], cfg["materials"]["steel"]
    )
    written = [_write_stage("wheelset-modes", output, raw, cfg)]
    if report_dir is not None:
        written += report.write_report(raw, Path(report_dir))
    if figures_dir is not None:
        written += figures.make_mode_figures(raw, Path(figures_dir))
    return written


def run_rail_modes(cfg: Mapping, output: str | Path, figures_dir: str | Path | None = None) -> Path:
    """Stage ``railsqueal rail-modes``: cyclic UIC60 rail on a Winkler bedding (Eq. 21–24)."""
    from railsqueal.track import stage

    raw = stage.compute(cfg["track"], cfg["discretisation"]["f_max_hz"], cfg["materials"]["steel"])
    path = _write_stage("rail-modes", output, raw, cfg)
    if figures_dir is not None:
        stage.make_figures(raw, Path(figures_dir))
    return path


def run_curving_table(cfg: Mapping, output: str | Path, workers: int = 1) -> Path:
    """Stage ``railsqueal curving-table``: contact table over (yaw, shift) for curving."""
    from railsqueal.curving import stage

    table = stage.table_from_config(cfg, workers=workers)
    return _write_stage("curving-table", output, table.to_datasets(), cfg)


def _with_simulations(cfg: Mapping, sim_id: str) -> dict:
    """A full config or a stage subset (with ``simulation``) as the curving model expects it."""
    out = dict(cfg)
    if "simulations" not in out:
        sim = out.get("simulation")
        if not sim or sim.get("id") != sim_id:
            found = sim.get("id") if sim else None
            raise rsconfig.ConfigError(
                [f"simulation id: value {sim_id!r}; the stage config is for {found!r}"]
            )
        out["simulations"] = [sim]
    else:
        rsconfig.simulation(out, sim_id)  # unknown ids: a ConfigError listing the known ones
    return out


def run_curving(
    cfg: Mapping, sim_id: str, output: str | Path, table_path: str | Path | None = None
) -> Path:
    """Stage ``railsqueal curving --sim S``: quasi-static curving state of simulation S."""
    from railsqueal.curving import stage
    from railsqueal.curving.contact_table import ContactTable

    full = _with_simulations(cfg, sim_id)
    inputs = {}
    table = None
    if table_path is not None:
        art = io.read_artifact(table_path, STAGE_SCHEMAS["curving-table"])
        expected = rsconfig.digest(full, "curving-table")
        if art.attrs.get("config_digest") != expected:
            raise io.ArtifactError(
                f"{table_path}: made for another geometry/curving configuration "
                f"(config digest {str(art.attrs.get('config_digest'))[:12]}…, expected "
                f"{expected[:12]}…); rerun `railsqueal curving-table`"
            )
        table = ContactTable.from_datasets(art.datasets)
        inputs["contact_table"] = table_path
    raw = stage.compute(full, sim_id, table)
    return _write_stage(
        "curving", output, raw, full, sim_id, inputs=inputs, attrs={"simulation": sim_id}
    )


def _checked_input(path, stage: str, cfg: Mapping, sim_id: str | None = None):
    """Read an input artifact and check that it was made with this configuration."""
    art = io.read_artifact(path, STAGE_SCHEMAS[stage])
    expected = rsconfig.digest(cfg, stage, sim_id)
    if art.attrs.get("config_digest") != expected:
        raise io.ArtifactError(
            f"{path}: made for another {stage} configuration (config digest "
            f"{str(art.attrs.get('config_digest'))[:12]}…, expected {expected[:12]}…); rerun "
            f"`railsqueal {stage}`"
        )
    return art


def checkpoint_path(output: str | Path) -> Path:
    """Where ``simulate`` keeps its checkpoint for ``output`` (same folder, hidden name)."""
    output = Path(output)
    return output.parent / f".{output.name}.checkpoint.h5"


def _coupled_system(cfg: Mapping, sim_id: str, wheelset, rail, curving):
    """(full config, CoupledSystem, options, vehicle, wheelset datasets) of simulation
    ``sim_id`` from the three artifacts, their digests checked (shared by the simulate and
    stability stages)."""
    from railsqueal.curving.vehicle import vehicle_from_config
    from railsqueal.dynamics.system import assemble
    from railsqueal.track.section import Outline60E1

    full = _with_simulations(cfg, sim_id)
    sim = rsconfig.simulation(full, sim_id)
    ws = _checked_input(wheelset, "wheelset-modes", full)
    rl = _checked_input(rail, "rail-modes", full)
    cv = _checked_input(curving, "curving", full, sim_id)
    vehicle = vehicle_from_config(full.get("vehicle"))
    options = {**full["contact"], **full["dynamics"],
               "rotating": bool(sim.get("rotating_wheelset", True)),
               "convective_creepage": bool(sim.get("convective_creepage", True)),
               "vehicle_wheelset_mass_kg": vehicle.wheelset_mass,
               "rail_frequency_margin": float(full["track"]["frequency_margin"])}
    system = assemble(ws.datasets, rl.datasets, cv.datasets, sim=sim, options=options,
                      materials=full["materials"]["steel"], geometry=full["geometry"],
                      rail_height=Outline60E1().height)
    return full, system, options, vehicle, ws.datasets


def run_simulate(
    cfg: Mapping, sim_id: str, output: str | Path, *, wheelset: str | Path, rail: str | Path,
    curving: str | Path, log=None, resume: bool = True,
) -> Path:
    """Stage ``railsqueal simulate --sim S``: the coupled time integration (paper §4–5).

    Resumes from ``.<output>.checkpoint.h5`` when it exists and belongs to the same inputs
    and configuration; the checkpoint is removed once the artifact is written.
    """
    import sys

    from railsqueal.dynamics import simulate as dsim
    from railsqueal.dynamics.system import GRAVITY

    log = log or sys.stderr
    full, system, options, vehicle, _ = _coupled_system(cfg, sim_id, wheelset, rail, curving)
    disc = full["discretisation"]
    run = dsim.prepare(system, dt=float(disc["time_step_s"]), duration=float(disc["duration_s"]),
                       options=options, axle_load=vehicle.axle_load(GRAVITY))
    inputs = {"wheelset_modes": wheelset, "rail_modes": rail, "curving_state": curving}
    run_key = rsconfig.digest(full, "simulate", sim_id) + "".join(
        io.content_digest(p) for p in inputs.values()) + source_hash("simulate")
    ckpt = checkpoint_path(output)
    if resume and ckpt.exists():
        try:
            saved = io.read_artifact(ckpt, "railsqueal.simulation_checkpoint/1")
            if saved.attrs.get("run_key") == run_key:
                dsim.restore_state(run, saved.datasets)
                print(f"simulate {sim_id}: resuming from {ckpt} at step {run.step}", file=log)
            else:
                print(f"simulate {sim_id}: ignoring {ckpt} (other inputs)", file=log)
        except io.ArtifactError as exc:
            print(f"simulate {sim_id}: ignoring unreadable checkpoint ({exc})", file=log)

    def checkpoint(r):
        arrays = dsim.state_arrays(r)
        io.write_artifact(ckpt, "railsqueal.simulation_checkpoint/1",
                          {k: io.Dataset(v, "1", "run state (checkpoint)")
                           for k, v in arrays.items()},
                          config_digest=rsconfig.digest(full, "simulate", sim_id),
                          attrs={"run_key": run_key})

    dsim.run(run, checkpoint=checkpoint, log=log)
    structural = dsim.structural_cost_per_step(run)
    audit = dsim.audit_cost_per_step(run)
    steps = run.n_steps
    rec = run.arrays["rec"]
    cost = {
        "cpu_s": run.cost["cpu_s"], "wall_s": run.cost["wall_s"],
        "cpu_per_step_ms": 1e3 * run.cost["cpu_s"] / steps,
        "structural_per_step_ms": 1e3 * structural,
        "energy_audit_per_step_ms": 1e3 * audit,
        "contact_per_step_ms": 1e3 * (run.cost["cpu_s"] / steps - structural - audit),
        "mean_sweeps_inner": float(rec[:, 0, -1].mean()),
        "mean_sweeps_outer": float(rec[:, 1, -1].mean()),
        "max_sweeps": float(rec[:, :, -1].max()),
        "n_wheelset_modes": system.nw, "n_rail_modes": system.nr,
        "grid_inner": [system.contacts[0].grid.n1, system.contacts[0].grid.n2],
        "grid_outer": [system.contacts[1].grid.n1, system.contacts[1].grid.n2],
        "omega_max_rad_s": run.options["omega_max"],
        "quasi_static_modes": [int(system.info.get("n_quasi_static_wheelset", 0)),
                               int(system.info.get("n_quasi_static_rail", 0))],
        "residual_outer_iterations_mean": float(run.arrays["res_stats"][0]) / steps,
        "residual_outer_iterations_max": float(run.arrays["res_stats"][1]),
    }
    attrs = {"simulation": sim_id, "time_step_s": run.dt, "speed_m_s": system.speed,
             "angular_velocity_rad_s": system.spin, "friction": system.friction,
             "radius_m": system.radius, "rotating_wheelset": int(system.rotating),
             "convective_creepage": int(system.convective_creepage),
             "contact_model": run.options["contact_model"],
             "run_cost": json.dumps(cost, sort_keys=True)}
    datasets = dsim.datasets(run)
    balance = None
    if run.arrays["rec_work"].shape[0] > 1:
        from railsqueal.dynamics.energy import balance_summary

        balance = balance_summary({k[len("energy/"):]: v[0] for k, v in datasets.items()
                                   if k.startswith("energy/") and k != "energy/modal"})
        attrs["energy_balance"] = json.dumps(balance, sort_keys=True)
    path = _write_stage("simulate", output, datasets, full, sim_id, inputs=inputs,
                        attrs=attrs)
    ckpt.unlink(missing_ok=True)
    print(f"simulate {sim_id}: {steps} steps, CPU {cost['cpu_s']:.1f} s "
          f"({cost['cpu_per_step_ms']:.3f} ms/step: contact {cost['contact_per_step_ms']:.3f}, "
          f"structural {cost['structural_per_step_ms']:.3f}); tangential solver sweeps per "
          f"step: mean {cost['mean_sweeps_inner']:.2f} inner, {cost['mean_sweeps_outer']:.2f} "
          f"outer, max {cost['max_sweeps']:.0f}", file=log)
    if cost["quasi_static_modes"][0] + cost["quasi_static_modes"][1]:
        print(f"simulate {sim_id}: residual flexibility of {cost['quasi_static_modes'][0]} "
              f"wheelset and {cost['quasi_static_modes'][1]} rail modes above "
              f"dynamics.dynamic_f_max_hz; contact solves per step: "
              f"{cost['residual_outer_iterations_mean']:.2f} mean, "
              f"{cost['residual_outer_iterations_max']:.0f} max", file=log)
    if balance is not None:
        scale = ("the round-off floor (the structure stays at rest: contact work "
                 f"{balance['contact_work_abs_J']:.1e} J)" if balance["at_rest"] else
                 f"the contact work ({balance['contact_work_abs_J']:.3e} J)")
        print(f"simulate {sim_id}: energy balance (docs/theory/dynamics.md §8): structure "
              f"{balance['structure']:.1e}, Hertz {balance['hertz']:.1e}, coupling "
              f"{balance['coupling']:.1e} of {scale}; total {balance['total']:.1e} of the "
              f"rolling input ({balance['rolling_input_J']:.4g} J), of which the patches' "
              f"transport (first order in dt) {balance['patch']:.1e}", file=log)
    return path


def run_tables(cfg: Mapping, curving_dir: str | Path, output_dir: str | Path,
               figures_dir: str | Path | None = None) -> list[Path]:
    """Stage ``railsqueal tables``: the paper's Tables 2–4, ours beside the paper's, and (into
    ``figures_dir``) the curving states' contact points like the paper's Fig. 3 and, when
    Simulation I is computed, its contact locations with their normal pressure like Fig. 4.

    Every curving state must have been made with this configuration (config digest, as every
    stage checks its inputs); the tables record their provenance: the stage's config digest,
    the content digest of each curving state they were made from and the git commit.
    """
    from railsqueal.analysis import tables

    states, inputs = {}, {}
    for sim_id in cfg["run"]:
        path = Path(curving_dir) / f"{sim_id}.h5"
        art = _checked_input(path, "curving", cfg, sim_id)
        states[sim_id] = art.datasets
        inputs[sim_id] = str(art.attrs.get("content_digest"))
    provenance = _table_provenance(cfg, "tables",
                                   {f"curving/{k}.h5": v for k, v in inputs.items()})
    frames = tables.curving_tables(states)
    written = tables.write_tables(frames, Path(output_dir), provenance=provenance,
                                  row_inputs=inputs)
    if figures_dir is not None:
        from railsqueal.analysis import contact_patches
        from railsqueal.curving import figures

        written += figures.make_figures(states, Path(figures_dir))
        written += contact_patches.make_figure(states, cfg, Path(figures_dir))
    return written


#: Root attributes of a simulation artifact carried into its spectrum artifact: Tables 5–6 and
#: the comparison figures read them there (the spectra are small, the simulations are not).
SPECTRUM_SIMULATION_ATTRS = ("radius_m", "friction", "speed_m_s", "angular_velocity_rad_s",
                             "rotating_wheelset", "convective_creepage", "time_step_s",
                             "contact_model")


def _table_provenance(cfg: Mapping, stage: str, inputs: Mapping[str, str]) -> dict[str, str]:
    """What a table records of how it was made: the stage's config digest, the content digest
    of every artifact it read (``inputs``: path relative to the results folder -> digest), the
    commit, the version and the stage's source hash."""
    prov = io.provenance()
    commit = prov["git_commit"] + (" (with uncommitted changes)" if prov["git_dirty"] else "")
    return {
        "config_digest": rsconfig.digest(cfg, stage),
        "input_digests": json.dumps(dict(inputs), sort_keys=True),
        "git_commit": commit,
        "railsqueal_version": prov["railsqueal_version"],
        "source_hash": source_hash(stage),
    }


def _read_for_simulation(path: str | Path, stage: str, sim_id: str) -> io.Artifact:
    """An input artifact of ``stage`` (schema checked) that must belong to simulation ``sim_id``."""
    art = io.read_artifact(path, STAGE_SCHEMAS[stage])
    found = art.attrs.get("simulation")
    if found != sim_id:
        raise io.ArtifactError(
            f"{path}: the {stage} artifact of simulation {found!r}, expected {sim_id!r}")
    return art


def run_spectrum(cfg: Mapping, sim_id: str, simulation_path: str | Path,
                 output: str | Path) -> Path:
    """Stage ``railsqueal spectrum --sim S``: spectra, Welch PSDs, tonal peaks and harmonic
    relations of the contact forces of simulation S after its start-up transient (paper §5.3;
    :func:`railsqueal.analysis.stage.run_spectrum`) -> ``results/spectra/{S}.h5``."""
    from railsqueal.analysis import stage

    full = _with_simulations(cfg, sim_id)
    sim = _read_for_simulation(simulation_path, "simulate", sim_id)
    raw = stage.run_spectrum(sim.datasets, sim.attrs, full["analysis"])
    attrs = {"simulation": sim_id,
             **{k: sim.attrs[k] for k in SPECTRUM_SIMULATION_ATTRS if k in sim.attrs}}
    return _write_stage("spectrum", output, raw, full, sim_id,
                        inputs={"simulation": simulation_path}, attrs=attrs)


def _read_spectra(cfg: Mapping, spectra_dir: str | Path) -> tuple[dict, dict]:
    """The spectrum datasets and root attributes of every simulation in ``run``."""
    spectra, attrs = {}, {}
    for sim_id in cfg["run"]:
        art = _read_for_simulation(Path(spectra_dir) / f"{sim_id}.h5", "spectrum", sim_id)
        spectra[sim_id] = art.datasets
        attrs[sim_id] = art.attrs
    return spectra, attrs


def run_stability(cfg: Mapping, sim_id: str, output: str | Path, *, wheelset: str | Path,
                  rail: str | Path, curving: str | Path, log=None) -> Path:
    """Stage ``railsqueal stability --sim S``: the closed-loop eigenvalues of the time-domain
    model linearised about its own start state (issue 13)."""
    import sys

    import numpy as np

    from railsqueal.dynamics.equilibrium import start_tangential
    from railsqueal.stability import stage

    log = log or sys.stderr
    full, system, options, _, ws_datasets = _coupled_system(cfg, sim_id, wheelset, rail, curving)
    opts = stage.options(full.get("stability"))
    dt = float(full["discretisation"]["time_step_s"])
    states, forces, steps = start_tangential(
        system, dt, float(opts["tangential_tolerance"]),
        int(options.get("tangential_max_sweeps", 5000)),
        iteration=str(options.get("tangential_iteration", "auto")))
    res, cpu = stage.run_analysis(system, states, dt, opts,
                                  float(full["discretisation"]["f_max_hz"]))
    labels = stage.wheel_mode_labels(ws_datasets)
    if "dynamic_wheelset_modes" in system.info:  # modes taken quasi-statically
        labels = [labels[int(i)] for i in system.info["dynamic_wheelset_modes"]]
    raw = stage.datasets(res, labels)
    raw["contact/start_forces"] = (forces, "N", "[inner, outer] × (F1, F2, F3) of the "
                                   "stationary contact states linearised about")
    lam = res.eigenvalues
    flex = ~res.rigid
    n_uns = int(np.count_nonzero(flex & (lam.real > 0)))
    attrs = {"simulation": sim_id, "time_step_s": dt, "f_max_hz": res.info["f_max_hz"],
             "n_unstable_flexible": n_uns,
             "max_growth_rate_flexible": float(lam.real[flex].max()) if flex.any() else 0.0,
             "run_cost": json.dumps({"cpu_s": cpu, **{k: v for k, v in res.info.items()
                                                    if k != "failed_starts"},
                                     "failed_starts": len(res.info["failed_starts"])},
                                    sort_keys=True)}
    inputs = {"wheelset_modes": wheelset, "rail_modes": rail, "curving_state": curving}
    path = _write_stage("stability", output, raw, full, sim_id, inputs=inputs, attrs=attrs)
    top = np.argsort(-np.where(flex, lam.real, -np.inf))[:3]
    print(f"stability {sim_id}: {lam.size} eigenvalues up to {res.info['f_max_hz']:.0f} Hz "
          f"from {res.info['starts']} starts ({len(res.info['failed_starts'])} without a new "
          f"zero), {n_uns} unstable flexible; least damped: "
          + ", ".join(f"{lam[i].imag / (2 * np.pi):.1f} Hz σ = {lam[i].real:+.2f} 1/s"
                      for i in top) + f"; CPU {cpu:.1f} s", file=log)
    return path


def _stability_artifact(stability_dir, sim_id: str) -> io.Artifact:
    """``<stability_dir>/<sim_id>.h5``, refused if made for another simulation."""
    path = Path(stability_dir) / f"{sim_id}.h5"
    art = io.read_artifact(path, STAGE_SCHEMAS["stability"])
    if art.attrs.get("simulation") != sim_id:
        raise ValueError(f"{path}: stability artifact of simulation "
                         f"{art.attrs.get('simulation')!r}, expected {sim_id!r}")
    return art


def run_stability_table(cfg: Mapping, stability_dir: str | Path, spectra_dir: str | Path | None,
                        output_dir: str | Path) -> list[Path]:
    """Stage ``railsqueal stability-table``: results/tables/stability.{csv,md}."""
    from railsqueal.stability import stage

    results, peaks, rows, inputs = {}, {}, {}, {}
    for sim in cfg["run"]:
        art = _stability_artifact(stability_dir, sim)
        results[sim] = art.datasets
        rows[sim] = inputs[f"stability/{sim}.h5"] = str(art.attrs.get("content_digest"))
        peaks[sim] = None
        if spectra_dir is not None and (Path(spectra_dir) / f"{sim}.h5").exists():
            from railsqueal.analysis.peaks import PeakSet
            from railsqueal.analysis.squeal_tables import PEAK_PREFIX

            sp = io.read_artifact(Path(spectra_dir) / f"{sim}.h5", STAGE_SCHEMAS["spectrum"])
            inputs[f"spectra/{sim}.h5"] = str(sp.attrs.get("content_digest"))
            pk = PeakSet.from_datasets(sp.datasets, PEAK_PREFIX)
            peaks[sim] = float(pk.frequency_hz[pk.main]) if len(pk) else float("nan")
    opts = stage.options(cfg.get("stability"))
    frame = stage.stability_table(results, peaks, least_damped=min(int(opts["least_damped"]), 5))
    return stage.write_table(frame, Path(output_dir),
                             provenance=_table_provenance(cfg, "stability-table", inputs),
                             row_inputs=rows)


def run_squeal_map(cfg: Mapping, stability_dir: str | Path, output_dir: str | Path) -> list[Path]:
    """Stage ``railsqueal squeal-map``: the squeal map (CSV, PNG, PDF) from the stability
    artifacts of the map's points (config ``squeal_map``)."""
    from railsqueal.stability import stage

    ids = rsconfig.squeal_map_ids(cfg)
    if not ids:
        raise rsconfig.ConfigError(["squeal_map: value null; expected a map (base, radius_m, "
                                    "friction) for `railsqueal squeal-map`"])
    entries = {s["id"]: s for s in cfg["simulations"]}
    results = {sid: _stability_artifact(stability_dir, sid).datasets for sid in ids}
    return stage.write_squeal_map(stage.squeal_map_frame(results, entries), Path(output_dir))


def run_squeal_tables(cfg: Mapping, spectra_dir: str | Path, modes: str | Path,
                      output_dir: str | Path) -> list[Path]:
    """Stage ``railsqueal squeal-tables``: the paper's Tables 5 (squeal peaks) and 6 (wheelset
    modes nearest to them), ours beside the paper's, CSV, Markdown and HTML (which the Snakemake
    report shows inline; it offers CSV and Markdown only as downloads)."""
    from railsqueal.analysis import stage

    spectra, attrs = _read_spectra(cfg, spectra_dir)
    ws = io.read_artifact(modes, STAGE_SCHEMAS["wheelset-modes"])
    rows = {sim: str(a.get("content_digest")) for sim, a in attrs.items()}
    inputs = {f"spectra/{sim}.h5": d for sim, d in rows.items()}
    inputs["wheelset/modes.h5"] = str(ws.attrs.get("content_digest"))
    return stage.write_squeal_tables(spectra, attrs, ws.datasets, Path(output_dir),
                                     cfg["analysis"],
                                     provenance=_table_provenance(cfg, "squeal-tables", inputs),
                                     row_inputs=rows)


def run_simulation_figures(cfg: Mapping, sim_id: str, simulation_path: str | Path,
                           spectrum_path: str | Path, output_dir: str | Path) -> list[Path]:
    """Stage ``railsqueal simulation-figures --sim S``: Figs. 5 (lateral force over the run),
    6 (stick/slip zoom and adhesion/slip maps) and 7 (spectrum with its peaks) of simulation S."""
    from railsqueal.analysis import stage

    full = _with_simulations(cfg, sim_id)
    sim = _read_for_simulation(simulation_path, "simulate", sim_id)
    spec = _read_for_simulation(spectrum_path, "spectrum", sim_id)
    made_from = json.loads(spec.attrs.get("input_digests", "{}")).get("simulation")
    if made_from != sim.attrs.get("content_digest"):
        raise io.ArtifactError(
            f"{spectrum_path}: made from another simulation artifact than {simulation_path}; "
            f"rerun `railsqueal spectrum --sim {sim_id}`")
    return stage.make_simulation_figures(sim_id, sim.datasets, spec.datasets, Path(output_dir),
                                         full["analysis"])


def run_squeal_figures(cfg: Mapping, spectra_dir: str | Path, modes: str | Path,
                       output_dir: str | Path) -> list[Path]:
    """Stage ``railsqueal squeal-figures``: Fig. 8 (mode shapes of the modes carrying the main
    peaks), Fig. 9 (rotating against non-rotating spectra) and the squeal overview (Table 5 as
    a picture)."""
    from railsqueal.analysis import stage

    spectra, attrs = _read_spectra(cfg, spectra_dir)
    ws = io.read_artifact(modes, STAGE_SCHEMAS["wheelset-modes"])
    out = Path(output_dir)
    written = stage.make_comparison_figures(spectra, attrs, out, cfg["analysis"])
    written += stage.make_mode_figures(spectra, attrs, ws.datasets, out, cfg["analysis"])
    return written


def run_warmup(output: str | Path) -> Path:
    """Compile the numba kernels into the shared cache; write a small text stamp atomically."""
    import os

    from railsqueal import warmup

    times = warmup.warm_up()
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"NUMBA_CACHE_DIR={os.environ.get('NUMBA_CACHE_DIR', '')}"]
    lines += [f"{name}\t{seconds:.2f} s" for name, seconds in times.items()]
    tmp = output.with_name(f".{output.name}.{os.getpid()}.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(output)
    return output


def run_contact_figures(cfg: Mapping, sim_id: str, curving: str | Path, out_dir: str | Path,
                        wheel: str = "inner") -> list[Path]:
    """Stage ``railsqueal contact-figures --sim S``: adhesion/slip map and traction (like
    Fig. 6) of one wheel's patch of simulation S: F3, curvatures and creepages from its curving
    state (digest checked), E, ν, the grid and the time step from the configuration."""
    from railsqueal.contact.figures import STATE_DATASETS, make_figures, patch_from_state

    full = _with_simulations(cfg, sim_id)
    art = _checked_input(curving, "curving", full, sim_id)
    d = art.datasets
    state = {name: io.dataset_array(d, f"{wheel}/{name}") for name in STATE_DATASETS}
    operating = {"friction": io.dataset_array(d, "operating/friction"),
                 "speed": io.dataset_array(d, "operating/speed")}
    patch = patch_from_state(state, operating, full, sim_id, wheel)
    return make_figures(Path(out_dir), patch)
