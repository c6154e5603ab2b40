"""The ``railsqueal`` command: one sub-command per pipeline stage, plus ``info`` and ``config``.

Bad input (an invalid configuration, a missing or corrupted artifact, an output path that
cannot be written) ends with a message that names the problem and exit status 2, without a
traceback; ``--debug`` (before or after the sub-command) shows it. Output cut short by a closed
pipe (``railsqueal info ... | head``) ends quietly with status 141, as a process killed by
SIGPIPE. Long stages report progress on stderr (:mod:`railsqueal.progress`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

DEFAULT_CONFIG = "config/config.yaml"


def _add_system_inputs(p: argparse.ArgumentParser) -> None:
    """--sim and the three artifacts the coupled system is assembled from (simulate,
    stability)."""
    p.add_argument("--sim", required=True, help="simulation id (Table 1: I ... VIII, variants)")
    p.add_argument("--wheelset", type=Path, default=Path("results/wheelset/modes.h5"),
                   help="wheelset modes artifact")
    p.add_argument("--rail", type=Path, default=Path("results/track/rail_modes.h5"),
                   help="rail modes artifact")
    p.add_argument("--curving", type=Path, default=None,
                   help="curving state (default results/curving/<sim>.h5)")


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
            help="the stage's config subset as JSON; replaces --configfile",
        )
        p.add_argument(
            "--stage-config-file",
            metavar="FILE",
            type=Path,
            help="the stage's config subset as a JSON file (what the Snakemake rules pass); "
            "replaces --configfile",
        )
        p.add_argument(
            "--config-digest",
            metavar="SHA256",
            help="expected digest of the stage config subset (the rules pass it; a file that "
            "does not match is refused)",
        )
    p.add_argument("--threads", type=int, default=None,
                   help="threads for numba and BLAS (processes for curving-table)")


def _load_config(args):
    from railsqueal import config as rsconfig

    text, option, origin = getattr(args, "stage_config", None), "--stage-config", "command line"
    if getattr(args, "stage_config_file", None):
        if text:
            raise rsconfig.ConfigError(["--stage-config-file: expected alone, without "
                                        "--stage-config"])
        option = f"--stage-config-file {args.stage_config_file}"
        origin = str(args.stage_config_file)
        try:
            text = Path(args.stage_config_file).read_text(encoding="utf-8")
        except OSError as exc:
            raise rsconfig.ConfigError([f"{option}: cannot be read ({exc.strerror}); the "
                                        "Snakefile writes it when the workflow is parsed — "
                                        "rerun snakemake"]) from None
    if text:
        if args.configfile or args.config_json:
            raise rsconfig.ConfigError([f"{option.split()[0]}: expected alone, without "
                                        "--configfile"])
        try:
            subset = json.loads(text)
        except json.JSONDecodeError as exc:
            raise rsconfig.ConfigError([f"{option}: not valid JSON ({exc})"]) from None
        expected = getattr(args, "config_digest", None)
        if expected and isinstance(subset, dict) and rsconfig.subset_digest(subset) != expected:
            raise rsconfig.ConfigError([
                f"{option}: digest {rsconfig.subset_digest(subset)[:16]}…, expected "
                f"{expected[:16]}… (--config-digest); the file was modified — rerun snakemake"])
        cfg = rsconfig.validate_stage_subset(subset, args.command)
        print(f"railsqueal {args.command}: config subset {rsconfig.subset_digest(subset)} "
              f"from {origin}", file=sys.stderr)
        return cfg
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


#: options naming an output file (an existing folder there is refused before any work)
_FILE_OUTPUTS = {"geometry": ("output",), "wheelset-modes": ("output",),
                 "rail-modes": ("output",), "curving-table": ("output",), "curving": ("output",),
                 "simulate": ("output",), "spectrum": ("output",), "warmup": ("output",),
                 "stability": ("output",)}
#: options naming an output folder (an existing file there is refused)
_FOLDER_OUTPUTS = {"geometry": ("figures",), "wheelset-modes": ("figures", "report"),
                   "rail-modes": ("figures",), "tables": ("output",),
                   "simulation-figures": ("output",), "squeal-tables": ("output",),
                   "squeal-figures": ("output",), "contact-figures": ("output",),
                   "stability-table": ("output",), "squeal-map": ("output",)}


class UsageError(ValueError):
    """A command-line value that cannot work (reported like a configuration error)."""


def _check_outputs(args) -> None:
    """Refuse output paths that cannot be written before any work is done."""
    for name in _FILE_OUTPUTS.get(args.command, ()):
        path = getattr(args, name, None)
        if path is None:
            continue
        if Path(path).is_dir():
            raise UsageError(f"--{name}: {path} is a folder; expected the path of the "
                             f"artifact file to write (for example {Path(path) / 'out.h5'})")
        parent = Path(path).parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"--{name}: cannot create the folder {parent} for {path} "
                             f"({exc.strerror or exc})") from None
        if not os.access(parent, os.W_OK):
            raise UsageError(f"--{name}: the folder {parent} is not writable")
    for name in _FOLDER_OUTPUTS.get(args.command, ()):
        path = getattr(args, name, None)
        if path is not None and Path(path).exists() and not Path(path).is_dir():
            option = name.replace("_", "-")
            raise UsageError(f"--{option}: {path} is a file; expected a folder for the "
                             "figures/tables")


def _stage_command(run):
    """A sub-command that loads the config, calls ``run(cfg, args)`` and reports what it wrote."""

    def command(args) -> int:
        cfg = _load_config(args)  # an invalid configuration first: it creates no folder
        _check_outputs(args)
        written = run(cfg, args)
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


def _run_stability(cfg, args):
    from railsqueal import pipeline

    output = args.output or Path(f"results/stability/{args.sim}.h5")
    curving = args.curving or Path(f"results/curving/{args.sim}.h5")
    return pipeline.run_stability(cfg, args.sim, output, wheelset=args.wheelset, rail=args.rail,
                                  curving=curving)


def _run_stability_table(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_stability_table(cfg, args.stability_dir, args.spectra_dir, args.output)


def _run_squeal_map(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_squeal_map(cfg, args.stability_dir, args.output)


def _run_simulate(cfg, args):
    from railsqueal import pipeline

    output = args.output or Path(f"results/simulate/{args.sim}.h5")
    curving = args.curving or Path(f"results/curving/{args.sim}.h5")
    return pipeline.run_simulate(cfg, args.sim, output, wheelset=args.wheelset, rail=args.rail,
                                 curving=curving, resume=not args.no_resume)


def _run_tables(cfg, args):
    from railsqueal import pipeline

    return pipeline.run_tables(cfg, args.curving_dir, args.output, args.figures)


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

    _check_outputs(args)
    out = pipeline.run_warmup(args.output)
    print(f"railsqueal warmup: numba kernels compiled; wrote {out}")
    return 0


def _cmd_info(args) -> int:
    """Describe every file given; a file that is missing, not an artifact or fails its
    integrity check is reported (stderr) and makes the exit status 2, the others are still
    described."""
    from railsqueal import io

    failed = []
    for path in args.files:
        try:
            text, ok = io.describe_checked(path)
        except io.ArtifactError as exc:
            print(f"railsqueal info: error: {exc}", file=sys.stderr, flush=True)
            failed.append(path)
            continue
        print(text, flush=True)
        if not ok:
            print(f"railsqueal info: error: {path}: fails its integrity check (see above)",
                  file=sys.stderr, flush=True)
            failed.append(path)
    if failed and len(args.files) > 1:
        print(f"railsqueal info: {len(failed)} of {len(args.files)} file(s) failed: "
              f"{', '.join(map(str, failed))}", file=sys.stderr)
    return 2 if failed else 0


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
    # --debug after the sub-command too (SUPPRESS: an absent one leaves the top-level value)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add(name, **kwargs):
        return sub.add_parser(name, parents=[common], **kwargs)

    p = add("geometry", help="wheel/rail contact geometry (S1002 on UIC60 1:40)")
    _add_config_args(p)
    p.add_argument("--output", default="results/geometry/contact_geometry.h5", type=Path,
                   help="artifact file to write (default %(default)s)")
    p.add_argument(
        "--figures",
        default="results/figures/geometry",
        type=Path,
        help="folder for the figures (Fig. 3 like, Δr(y), contact angle(y))",
    )
    p.set_defaults(func=_stage_command(_run_geometry))

    p = add(
        "wheelset-modes", help="harmonic FE modes of the wheelset and the matrices of Eq. (2)"
    )
    _add_config_args(p)
    p.add_argument("--output", default="results/wheelset/modes.h5", type=Path,
                   help="artifact file to write (default %(default)s)")
    p.add_argument("--figures", default="results/figures/wheelset", type=Path,
                   help="folder for the mode-shape figures (like the paper's Fig. 8)")
    p.add_argument("--report", default="results/tables/wheelset", type=Path,
                   help="folder for the mode table and the comparison with Table 6")
    p.set_defaults(func=_stage_command(_run_wheelset_modes))

    p = add("rail-modes", help="modal basis of the cyclic UIC60 rail (waveguide FE)")
    _add_config_args(p)
    p.add_argument("--output", default="results/track/rail_modes.h5", type=Path,
                   help="artifact file to write (default %(default)s)")
    p.add_argument(
        "--figures",
        default="results/figures/track",
        type=Path,
        help="folder for the dispersion-curve and receptance figures",
    )
    p.set_defaults(func=_stage_command(_run_rail_modes))

    p = add(
        "curving-table", help="contact table over (yaw, lateral shift) for the curving solver"
    )
    _add_config_args(p)
    p.add_argument("--output", default="results/curving/contact_table.h5", type=Path,
                   help="artifact file to write (default %(default)s)")
    p.set_defaults(func=_stage_command(_run_curving_table))

    p = add("curving", help="quasi-static curving state of one simulation")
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

    p = add("simulate", help="coupled time-domain simulation of one simulation id")
    _add_config_args(p)
    _add_system_inputs(p)
    p.add_argument("--output", type=Path, default=None, help="default results/simulate/<sim>.h5")
    p.add_argument("--no-resume", action="store_true",
                   help="start afresh even if a checkpoint of the same inputs exists")
    p.set_defaults(func=_stage_command(_run_simulate))

    p = add("stability", help="linear stability (closed-loop eigenvalues) of one simulation "
            "id about the time-domain model's start state")
    _add_config_args(p)
    _add_system_inputs(p)
    p.add_argument("--output", type=Path, default=None,
                   help="default results/stability/<sim>.h5")
    p.set_defaults(func=_stage_command(_run_stability))

    p = add("stability-table", help="unstable eigenvalues of every simulation of `run` beside "
            "the time-domain main peaks and the paper's Table 5")
    _add_config_args(p)
    p.add_argument("--stability-dir", type=Path, default=Path("results/stability"),
                   help="folder of the stability artifacts (default %(default)s)")
    p.add_argument("--spectra-dir", type=Path, default=None,
                   help="folder of the spectrum artifacts (time-domain main peaks; optional)")
    p.add_argument("--output", type=Path, default=Path("results/tables"),
                   help="folder of stability.csv and stability.md (default %(default)s)")
    p.set_defaults(func=_stage_command(_run_stability_table))

    p = add("squeal-map", help="the squeal map (max growth rate over curve radius x friction, "
            "config squeal_map) from its points' stability artifacts")
    _add_config_args(p)
    p.add_argument("--stability-dir", type=Path, default=Path("results/stability"),
                   help="folder of the stability artifacts (default %(default)s)")
    p.add_argument("--output", type=Path, default=Path("results/maps"),
                   help="folder of squeal_map.csv/.png/.pdf (default %(default)s)")
    p.set_defaults(func=_stage_command(_run_squeal_map))

    p = add("tables", help="the paper's Tables 2-4, ours beside the paper's")
    _add_config_args(p)
    p.add_argument("--curving-dir", default="results/curving", type=Path,
                   help="folder of the curving states <sim>.h5 of every simulation in `run` "
                   "(default %(default)s)")
    p.add_argument("--output", default="results/tables", type=Path,
                   help="folder for the tables (.csv, .md; default %(default)s)")
    p.add_argument("--figures", default=None, type=Path,
                   help="folder for the contact points of the curving states (like Fig. 3; "
                   "the workflow gives <results_dir>/figures/curving; default: not drawn)")
    p.set_defaults(func=_stage_command(_run_tables))

    p = add(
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

    p = add(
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

    p = add(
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

    p = add(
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

    p = add(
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
                   help="folder for the figures (default %(default)s)")
    p.set_defaults(func=_stage_command(_run_contact_figures))

    p = add("warmup", help="compile the numba kernels once, before the fan-out")
    p.add_argument("--output", default="results/warmup/numba.txt", type=Path,
                   help="stamp file listing the compiled kernels (default %(default)s)")
    p.add_argument("--threads", type=int, default=None, help="threads for numba kernels")
    p.set_defaults(func=_cmd_warmup)

    p = add("info", help="what an artifact is and where it came from")
    p.add_argument("files", nargs="+", type=Path, metavar="FILE",
                   help="artifact file(s); each is described, problems are reported and make "
                   "the exit status 2")
    p.set_defaults(func=_cmd_info)

    p = add("config", help="validate a configuration and print its stage digests")
    _add_config_args(p, stage=False)
    p.add_argument("--show", action="store_true", help="print the complete configuration")
    p.set_defaults(func=_cmd_config)
    return parser


def _quiet_broken_pipe() -> int:
    """The reader of stdout went away (``| head``): no traceback, no second error at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 141  # 128 + SIGPIPE, what a shell reports for a process killed by a closed pipe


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
        status = int(args.func(args) or 0)
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except (ConfigError, ArtifactError, CurvingError, ValueError, OSError,
            SimulationError) as exc:
        if args.debug:
            raise
        print(f"railsqueal {args.command}: error: {_message(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"railsqueal {args.command}: interrupted", file=sys.stderr)
        return 130


def _message(exc: BaseException) -> str:
    """The message of a user error; an OSError names its file and the reason."""
    if isinstance(exc, OSError) and exc.strerror and not isinstance(exc, BrokenPipeError):
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{exc.strerror}"
    return str(exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
