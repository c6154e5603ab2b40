"""The ``railsqueal`` command: one sub-command per pipeline stage, plus ``info`` and ``config``.

Bad input (an invalid configuration, a missing or corrupted artifact) ends with a message that
names the problem and exit status 2, without a traceback; ``--debug`` shows it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

DEFAULT_CONFIG = "config/config.yaml"


def _add_config_args(p: argparse.ArgumentParser, stage: bool = True) -> None:
    p.add_argument(
        "--configfile",
        action="append",
        metavar="FILE",
        help=f"YAML configuration; repeat to deep-merge overlays (default {DEFAULT_CONFIG})",
    )
    p.add_argument(
        "--config-json",
        metavar="JSON",
        help="JSON mapping deep-merged over the files (what Snakemake's --config passes on)",
    )
    if stage:
        p.add_argument(
            "--stage-config",
            metavar="JSON",
            help="the stage's config subset as JSON (what the Snakemake rules pass); "
            "replaces --configfile",
        )
    p.add_argument("--threads", type=int, default=None, help="threads for numba kernels")


def _load_config(args):
    from railsqueal import config as rsconfig

    if getattr(args, "stage_config", None):
        if args.configfile or args.config_json:
            raise rsconfig.ConfigError(["--stage-config: expected alone, without --configfile"])
        try:
            subset = json.loads(args.stage_config)
        except json.JSONDecodeError as exc:
            raise rsconfig.ConfigError([f"--stage-config: not valid JSON ({exc})"]) from None
        return rsconfig.validate_stage_subset(subset, args.command)
    files = args.configfile or [DEFAULT_CONFIG]
    overrides = None
    if args.config_json:
        try:
            overrides = json.loads(args.config_json)
        except json.JSONDecodeError as exc:
            raise rsconfig.ConfigError([f"--config-json: not valid JSON ({exc})"]) from None
    return rsconfig.load(*files, overrides=overrides)


#: stages that parallelise over processes (one BLAS thread each; ``--threads`` = processes)
_PROCESS_PARALLEL = ("curving-table",)


def _set_threads(threads: int | None, command: str | None = None) -> None:
    """Thread counts for numba and BLAS; must run before numpy/numba are imported."""
    if threads is None:
        return
    if threads < 1:
        raise ValueError(f"--threads: value {threads}; expected a positive integer")
    blas = 1 if command in _PROCESS_PARALLEL else threads
    os.environ["NUMBA_NUM_THREADS"] = str(threads)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(blas)


def _stage_command(run):
    """A sub-command that loads the config, calls ``run(cfg, args)`` and reports what it wrote."""

    def command(args) -> int:
        written = run(_load_config(args), args)
        for path in written if isinstance(written, list) else [written]:
            print(f"railsqueal {args.command}: wrote {path}")
        return 0

    return command


def _run_geometry(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_geometry(cfg, args.output, args.figures)


def _run_wheelset_modes(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_wheelset_modes(cfg, args.output, args.figures, args.report)


def _run_rail_modes(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_rail_modes(cfg, args.output, args.figures)


def _run_curving_table(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_curving_table(cfg, args.output, workers=args.threads or 1)


def _run_curving(cfg, args):
    from railsqueal import pipeline

    output = args.output or Path(f"results/curving/{args.sim}.h5")
    return pipeline.run_curving(cfg, args.sim, output, args.table)


def _run_simulate(cfg, args):
    from railsqueal import pipeline

    output = args.output or Path(f"results/simulate/{args.sim}.h5")
    curving = args.curving or Path(f"results/curving/{args.sim}.h5")
    return pipeline.run_simulate(cfg, args.sim, output, wheelset=args.wheelset, rail=args.rail,
                                 curving=curving, resume=not args.no_resume)


def _run_tables(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_tables(cfg, args.curving_dir, args.output)


def _run_spectrum(cfg, args):
    from railsqueal import pipeline

    output = args.output or Path(f"results/spectra/{args.sim}.h5")
    simulation = args.simulation or Path(f"results/simulate/{args.sim}.h5")
    return pipeline.run_spectrum(cfg, args.sim, simulation, output)


def _run_simulation_figures(cfg, args):
    from railsqueal import pipeline

    simulation = args.simulation or Path(f"results/simulate/{args.sim}.h5")
    spectrum = args.spectrum or Path(f"results/spectra/{args.sim}.h5")
    output = args.output or Path(f"results/figures/simulations/{args.sim}")
    return pipeline.run_simulation_figures(cfg, args.sim, simulation, spectrum, output)


def _run_squeal_tables(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_squeal_tables(cfg, args.spectra_dir, args.wheelset, args.output)


def _run_squeal_figures(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_squeal_figures(cfg, args.spectra_dir, args.wheelset, args.output)


def _run_contact_figures(cfg, args):
    from railsqueal import pipeline

    curving = args.curving or Path(f"results/curving/{args.sim}.h5")
    return pipeline.run_contact_figures(cfg, args.sim, curving, args.output, args.wheel)


def _cmd_warmup(args) -> int:
    from railsqueal import pipeline

    out = pipeline.run_warmup(args.output)
    print(f"railsqueal warmup: numba kernels compiled; wrote {out}")
    return 0


def _cmd_info(args) -> int:
    from railsqueal import io

    status = 0
    for path in args.files:
        print(io.describe(path))
    return status


def _cmd_config(args) -> int:
    from railsqueal import config as rsconfig
    from railsqueal import pipeline

    cfg = _load_config(args)
    if args.show:
        print(json.dumps(cfg, indent=2, sort_keys=True))
    else:
        print(f"configuration valid; simulations to run: {', '.join(cfg['run'])}")
        for stage in pipeline.STAGE_SOURCES:
            print(
                f"  {stage:<16} config {rsconfig.digest(cfg, stage)[:16]}  "
                f"source {pipeline.source_hash(stage)[:16]}"
            )
    return 0


def build_parser() -> argparse.ArgumentParser:
    from railsqueal import __version__

    parser = argparse.ArgumentParser(
        prog="railsqueal",
        description="Railway curve squeal in the time domain (Giner-Navarro et al., JSV 2018).",
    )
    parser.add_argument("--version", action="version", version=f"railsqueal {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("geometry", help="wheel/rail contact geometry (S1002 on UIC60 1:40)")
    _add_config_args(p)
    p.add_argument("--output", default="results/geometry/contact_geometry.h5", type=Path)
    p.add_argument(
        "--figures",
        default="results/figures/geometry",
        type=Path,
        help="folder for the figures (Fig. 3 like, Δr(y), contact angle(y))",
    )
    p.set_defaults(func=_stage_command(_run_geometry))

    p = sub.add_parser(
        "wheelset-modes", help="harmonic FE modes of the wheelset and the matrices of Eq. (2)"
    )
    _add_config_args(p)
    p.add_argument("--output", default="results/wheelset/modes.h5", type=Path)
    p.add_argument("--figures", default="results/figures/wheelset", type=Path,
                   help="folder for the mode-shape figures (like the paper's Fig. 8)")
    p.add_argument("--report", default="results/tables/wheelset", type=Path,
                   help="folder for the mode table and the comparison with Table 6")
    p.set_defaults(func=_stage_command(_run_wheelset_modes))

    p = sub.add_parser("rail-modes", help="modal basis of the cyclic UIC60 rail (waveguide FE)")
    _add_config_args(p)
    p.add_argument("--output", default="results/track/rail_modes.h5", type=Path)
    p.add_argument(
        "--figures",
        default="results/figures/track",
        type=Path,
        help="folder for the dispersion-curve and receptance figures",
    )
    p.set_defaults(func=_stage_command(_run_rail_modes))

    p = sub.add_parser(
        "curving-table", help="contact table over (yaw, lateral shift) for the curving solver"
    )
    _add_config_args(p)
    p.add_argument("--output", default="results/curving/contact_table.h5", type=Path)
    p.set_defaults(func=_stage_command(_run_curving_table))

    p = sub.add_parser("curving", help="quasi-static curving state of one simulation")
    _add_config_args(p)
    p.add_argument("--sim", required=True, help="simulation id (Table 1: I ... VIII)")
    p.add_argument(
        "--table",
        type=Path,
        default=None,
        help="contact table from `railsqueal curving-table` (default: built in this process)",
    )
    p.add_argument("--output", type=Path, default=None, help="default results/curving/<sim>.h5")
    p.set_defaults(func=_stage_command(_run_curving))

    p = sub.add_parser("simulate", help="coupled time-domain simulation of one simulation id")
    _add_config_args(p)
    p.add_argument("--sim", required=True, help="simulation id (Table 1: I ... VIII, variants)")
    p.add_argument("--wheelset", type=Path, default=Path("results/wheelset/modes.h5"),
                   help="wheelset modes artifact")
    p.add_argument("--rail", type=Path, default=Path("results/track/rail_modes.h5"),
                   help="rail modes artifact")
    p.add_argument("--curving", type=Path, default=None,
                   help="curving state (default results/curving/<sim>.h5)")
    p.add_argument("--output", type=Path, default=None, help="default results/simulate/<sim>.h5")
    p.add_argument("--no-resume", action="store_true",
                   help="start afresh even if a checkpoint of the same inputs exists")
    p.set_defaults(func=_stage_command(_run_simulate))

    p = sub.add_parser("tables", help="the paper's Tables 2-4, ours beside the paper's")
    _add_config_args(p)
    p.add_argument("--curving-dir", default="results/curving", type=Path)
    p.add_argument("--output", default="results/tables", type=Path)
    p.set_defaults(func=_stage_command(_run_tables))

    p = sub.add_parser(
        "spectrum",
        help="spectra, Welch PSDs and tonal peaks of one simulation's contact forces (§5.3)",
    )
    _add_config_args(p)
    p.add_argument("--sim", required=True, help="simulation id (Table 1: I ... VIII, variants)")
    p.add_argument("--simulation", type=Path, default=None,
                   help="simulation artifact of `railsqueal simulate` "
                   "(default results/simulate/<sim>.h5)")
    p.add_argument("--output", type=Path, default=None, help="default results/spectra/<sim>.h5")
    p.set_defaults(func=_stage_command(_run_spectrum))

    p = sub.add_parser(
        "simulation-figures",
        help="Figs. 5-7 of one simulation: lateral force, stick/slip zoom, spectrum",
    )
    _add_config_args(p)
    p.add_argument("--sim", required=True, help="simulation id (Table 1: I ... VIII, variants)")
    p.add_argument("--simulation", type=Path, default=None,
                   help="simulation artifact (default results/simulate/<sim>.h5)")
    p.add_argument("--spectrum", type=Path, default=None,
                   help="spectrum artifact of `railsqueal spectrum` "
                   "(default results/spectra/<sim>.h5)")
    p.add_argument("--output", type=Path, default=None,
                   help="folder for the figures (default results/figures/simulations/<sim>)")
    p.set_defaults(func=_stage_command(_run_simulation_figures))

    p = sub.add_parser(
        "squeal-tables",
        help="the paper's Tables 5 (squeal peaks) and 6 (nearest wheelset modes), ours beside "
        "the paper's",
    )
    _add_config_args(p)
    p.add_argument("--spectra-dir", default="results/spectra", type=Path,
                   help="folder of the spectrum artifacts <sim>.h5 of every simulation in `run`")
    p.add_argument("--wheelset", default="results/wheelset/modes.h5", type=Path,
                   help="wheelset modes artifact (mode labels and the rotating-frame split)")
    p.add_argument("--output", default="results/tables", type=Path,
                   help="folder for table5_squeal_peaks and table6_modes (.csv, .md)")
    p.set_defaults(func=_stage_command(_run_squeal_tables))

    p = sub.add_parser(
        "squeal-figures",
        help="Fig. 8 (modes at the main peaks), Fig. 9 (rotating vs non-rotating) and the "
        "squeal overview across the simulations",
    )
    _add_config_args(p)
    p.add_argument("--spectra-dir", default="results/spectra", type=Path,
                   help="folder of the spectrum artifacts <sim>.h5 of every simulation in `run`")
    p.add_argument("--wheelset", default="results/wheelset/modes.h5", type=Path,
                   help="wheelset modes artifact (the mode shapes of Fig. 8)")
    p.add_argument("--output", default="results/figures/squeal", type=Path,
                   help="folder for the figures")
    p.set_defaults(func=_stage_command(_run_squeal_figures))

    p = sub.add_parser(
        "contact-figures",
        help="adhesion/slip map and traction of a steady and a non-steady case (Fig. 6) for "
        "one wheel's patch of a simulation's curving state",
    )
    _add_config_args(p)
    p.add_argument("--sim", default="I", help="simulation id whose curving state gives the "
                   "patch (default I, the paper's Fig. 6)")
    p.add_argument("--wheel", choices=("inner", "outer"), default="inner",
                   help="which wheel's patch (default inner)")
    p.add_argument("--curving", type=Path, default=None,
                   help="curving state (default results/curving/<sim>.h5)")
    p.add_argument("--output", default="results/figures/contact", type=Path,
                   help="folder for the figures")
    p.set_defaults(func=_stage_command(_run_contact_figures))

    p = sub.add_parser("warmup", help="compile the numba kernels once, before the fan-out")
    p.add_argument("--output", default="results/warmup/numba.txt", type=Path)
    p.add_argument("--threads", type=int, default=None, help="threads for numba kernels")
    p.set_defaults(func=_cmd_warmup)

    p = sub.add_parser("info", help="what an artifact is and where it came from")
    p.add_argument("files", nargs="+", type=Path)
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("config", help="validate a configuration and print its stage digests")
    _add_config_args(p, stage=False)
    p.add_argument("--show", action="store_true", help="print the complete configuration")
    p.set_defaults(func=_cmd_config)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        _set_threads(getattr(args, "threads", None), getattr(args, "command", None))
    except ValueError as exc:
        print(f"railsqueal {args.command}: error: {exc}", file=sys.stderr)
        return 2
    # imported after the thread settings: OpenBLAS and numba read them when they load
    from railsqueal.config import ConfigError
    from railsqueal.curving.solver import CurvingError
    from railsqueal.dynamics.simulate import SimulationError
    from railsqueal.io import ArtifactError

    try:
        return int(args.func(args) or 0)
    except (ConfigError, ArtifactError, CurvingError, ValueError, FileNotFoundError,
            SimulationError) as exc:
        if args.debug:
            raise
        print(f"railsqueal {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"railsqueal {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
