"""Benchmark: one stability analysis (railsqueal stability) of a simulation id.

Usage: python benchmarks/bench_stability.py WORKDIR CONFIG SIM [F_MAX_HZ]

WORKDIR holds <results_dir>/wheelset/modes.h5, <results_dir>/track/rail_modes.h5 and
<results_dir>/curving/SIM.h5 of CONFIG (its ``results_dir``: results/ or results/test/; e.g. a
finished `snakemake --configfile CONFIG` run). Prints
the CPU time of each part (structure model, stationary contact states, linearised contact
steps, eigenvalue search) and the search's counts; results go to docs/benchmarks.md.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path


def main(argv):
    import numpy as np

    from railsqueal import config as rsconfig
    from railsqueal import io, pipeline
    from railsqueal.curving.vehicle import vehicle_from_config
    from railsqueal.dynamics.equilibrium import start_tangential
    from railsqueal.dynamics.system import assemble
    from railsqueal.stability import stage
    from railsqueal.stability.coupled import analyse, structure_model
    from railsqueal.track.section import Outline60E1

    work, cfg_path, sim_id = Path(argv[0]), argv[1], argv[2]
    cfg = rsconfig.load(cfg_path)
    full = pipeline._with_simulations(cfg, sim_id)
    sim = rsconfig.simulation(full, sim_id)
    results = work / str(cfg.get("results_dir", "results"))
    ws = io.read_artifact(results / "wheelset/modes.h5")
    rl = io.read_artifact(results / "track/rail_modes.h5")
    cv = io.read_artifact(results / f"curving/{sim_id}.h5")
    veh = vehicle_from_config(full.get("vehicle"))
    opts = {**full["contact"], **full["dynamics"], "rotating": True,
            "convective_creepage": bool(sim.get("convective_creepage", True)),
            "vehicle_wheelset_mass_kg": veh.wheelset_mass}
    system = assemble(ws.datasets, rl.datasets, cv.datasets, sim=sim, options=opts,
                      materials=full["materials"]["steel"], geometry=full["geometry"],
                      rail_height=Outline60E1().height)
    so = stage.options(full.get("stability"))
    f_max = float(argv[3]) if len(argv) > 3 else float(so["f_max_hz"] or
                                                       full["discretisation"]["f_max_hz"])
    dt = float(full["discretisation"]["time_step_s"])
    t = time.process_time()
    model = structure_model(system)
    t_model = time.process_time() - t
    t = time.process_time()
    states, _, _ = start_tangential(system, dt, float(so["tangential_tolerance"]), 100000)
    t_start = time.process_time() - t
    t = time.process_time()
    res = analyse(system, states, dt, f_max_hz=f_max, rail_screen=float(so["rail_screen"]),
                  model=model)
    t_an = time.process_time() - t
    lam = res.eigenvalues
    flex = ~res.rigid
    print(f"{sim_id}: nw={system.nw} nr={system.nr} f_max={f_max:.0f} Hz "
          f"grids={[(c.grid.n1, c.grid.n2) for c in system.contacts]} "
          f"elements={[e.n_elements for e in res.elements]}")
    print(f"CPU: structure model {t_model:.1f} s, stationary contacts {t_start:.1f} s, "
          f"linearisation + eigenvalues {t_an:.1f} s; total {t_model + t_start + t_an:.1f} s")
    print(f"starts {res.info['starts']}, evaluations {res.info['evaluations']}, "
          f"eigenvalues {lam.size}, without a new zero {len(res.info['failed_starts'])}")
    k = int(np.argmax(np.where(flex, lam.real, -np.inf)))
    print(f"unstable flexible: {int((flex & (lam.real > 0)).sum())}; max σ flexible "
          f"{lam.real[k]:.3f} 1/s at {res.frequency_hz[k]:.1f} Hz")


if __name__ == "__main__":
    main(sys.argv[1:])
