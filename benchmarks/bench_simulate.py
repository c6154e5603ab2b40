"""Benchmark of the time loop: CPU time per step of `railsqueal simulate` at a configuration.

Runs the stage (process time, one thread) on artifacts already built in a workflow folder and
prints the run's cost record (the artifact's ``run_cost``: CPU and wall time, per-step split
between the two contacts and the structural update, solver sweeps), and the projection to the
configured duration.

    python benchmarks/bench_simulate.py --workdir DIR --sim I --duration 0.05 \\
        [--configfile config/config.yaml] [--set dynamics.tangential_tolerance=1e-5]

DIR is a workflow copy in which `snakemake --cores 2 results/curving/I.h5
results/wheelset/modes.h5 results/track/rail_modes.h5` has run. Results go to
docs/benchmarks.md by hand, with the machine and the date.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _overlay(duration: float, sets: list[str]) -> dict:
    out: dict = {"discretisation": {"duration_s": duration},
                 "dynamics": {"checkpoint_interval_s": 100.0}}
    for item in sets:
        key, _, value = item.partition("=")
        section, _, name = key.partition(".")
        out.setdefault(section, {})[name] = json.loads(value)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, required=True, help="workflow copy with artifacts")
    ap.add_argument("--sim", default="I", help="simulation id")
    ap.add_argument("--duration", type=float, default=0.05, help="simulated time, s")
    ap.add_argument("--configfile", default="config/config.yaml", help="base configuration")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=JSON",
                    help="override a config value")
    args = ap.parse_args(argv)
    import yaml

    from railsqueal import config as rsconfig
    from railsqueal import io

    wd = args.workdir.resolve()
    with tempfile.TemporaryDirectory() as tmp:
        overlay = Path(tmp) / "bench.yaml"
        overlay.write_text(yaml.safe_dump(_overlay(args.duration, args.set)))
        out = Path(tmp) / f"{args.sim}.h5"
        cmd = [sys.executable, "-m", "railsqueal.cli", "simulate", "--sim", args.sim,
               "--configfile", str(wd / args.configfile), "--configfile", str(overlay),
               "--wheelset", str(wd / "results/wheelset/modes.h5"),
               "--rail", str(wd / "results/track/rail_modes.h5"),
               "--curving", str(wd / f"results/curving/{args.sim}.h5"),
               "--output", str(out), "--threads", "1", "--no-resume"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True,
                              env=dict(os.environ, PYTHONUNBUFFERED="1"))
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            print(proc.stderr, file=sys.stderr)
            return proc.returncode
        art = io.read_artifact(out)
        cost = json.loads(art.attrs["run_cost"])
        full = rsconfig.load(wd / args.configfile)
        paper_duration = float(full["discretisation"]["duration_s"])
        steps = art.datasets["time_s"].size
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{time.strftime('%Y-%m-%d')}")
    print(f"simulation {args.sim}: {steps} steps of {art.attrs['time_step_s']:g} s, "
          f"{cost['n_wheelset_modes']} wheelset + 2 x {cost['n_rail_modes']} rail modes, "
          f"grids inner {cost['grid_inner']}, outer {cost['grid_outer']}")
    print(f"CPU {cost['cpu_s']:.2f} s in the loop ({cost['cpu_per_step_ms']:.3f} ms/step: "
          f"contact {cost['contact_per_step_ms']:.3f}, structural "
          f"{cost['structural_per_step_ms']:.3f}); mean sweeps inner "
          f"{cost['mean_sweeps_inner']:.2f}, outer {cost['mean_sweeps_outer']:.2f}, "
          f"max {cost['max_sweeps']:.0f}; process wall {wall:.1f} s")
    per_s = cost["cpu_per_step_ms"] * 1e-3 / float(art.attrs["time_step_s"])
    print(f"projected loop CPU for {paper_duration:g} s simulated: "
          f"{per_s * paper_duration / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
