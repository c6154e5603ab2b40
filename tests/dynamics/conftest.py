"""Fixtures of the time-domain tests: the coupled system of the test configuration, assembled
from the artifacts of the shared pipeline run (tests/conftest.py ``pipeline_workdir``)."""

from __future__ import annotations

import copy
import dataclasses

import pytest


def build_system(workdir, sim_id="I", curving_overrides=None, sim_overrides=None, **overrides):
    """(system, config, options, axle load) of ``sim_id`` from the pipeline's artifacts."""
    from railsqueal import config as rsconfig
    from railsqueal import io, pipeline
    from railsqueal.curving.vehicle import vehicle_from_config
    from railsqueal.dynamics.system import GRAVITY, assemble
    from railsqueal.track.section import Outline60E1

    cfg = rsconfig.load(workdir / "config/test.yaml")
    full = pipeline._with_simulations(cfg, sim_id)
    sim = {**rsconfig.simulation(full, sim_id), **(sim_overrides or {})}
    results = workdir / cfg["results_dir"]
    ws = io.read_artifact(results / "wheelset/modes.h5")
    rl = io.read_artifact(results / "track/rail_modes.h5")
    cv = io.read_artifact(results / f"curving/{sim_id}.h5")
    veh = vehicle_from_config(full.get("vehicle"))
    opts = {**full["contact"], **full["dynamics"],
            "rotating": bool(sim.get("rotating_wheelset", True)),
            "convective_creepage": bool(sim.get("convective_creepage", True)),
            "vehicle_wheelset_mass_kg": veh.wheelset_mass,
            "rail_frequency_margin": float(full["track"]["frequency_margin"]), **overrides}
    datasets = {k: copy.deepcopy(v) for k, v in cv.datasets.items()}
    datasets.update(curving_overrides or {})
    system = assemble(ws.datasets, rl.datasets, datasets, sim=sim, options=opts,
                      materials=full["materials"]["steel"], geometry=full["geometry"],
                      rail_height=Outline60E1().height)
    return system, full, opts, veh.axle_load(GRAVITY)


@pytest.fixture(scope="module")
def system_I(pipeline_workdir):
    return build_system(pipeline_workdir, "I")


@pytest.fixture(scope="module")
def system_builder():
    return build_system


def truncate_rail(system, n_blocks):
    """The same system with the rails cut to their first ``n_blocks`` |k| blocks (small
    enough for dense checks: matrix exponential, receptances)."""
    nr = int(system.block_ptr[n_blocks])
    contacts = tuple(dataclasses.replace(c, theta_r=c.theta_r[:, :nr],
                                         dtheta_r=c.dtheta_r[:, :nr]) for c in system.contacts)
    return dataclasses.replace(system, nr=nr, omega2_r=system.omega2_r[:nr],
                               C_r=system.C_r[:nr, :nr], K_r=system.K_r[:nr, :nr],
                               block_ptr=system.block_ptr[:n_blocks + 1], contacts=contacts)


@pytest.fixture(scope="module")
def rail_truncator():
    return truncate_rail
