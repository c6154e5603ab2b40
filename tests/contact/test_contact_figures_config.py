"""contact-figures reads its patch from the configuration and the curving state (issue 14,
item 3): it hard-coded F3 = 52 kN and ν = 0.28 while the configuration says ν = 0.3."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from railsqueal import config, io, pipeline
from railsqueal.contact import figures

#: one wheel of a curving state (the paper's Simulation I inner wheel, test configuration run)
STATE = {
    "normal_force": 52191.3, "longitudinal_creepage": 0.00368, "lateral_creepage": 0.00459,
    "spin_creepage": -0.0183, "points/hertz_A": [1.075], "points/hertz_B": [1.649],
    "points/load_share": [1.0],
}


def _curving_artifact(path, cfg, sim_id="I", wheel_state=STATE):
    raw = {f"{side}/{name}": (np.asarray(value, dtype=float), "1", "test state")
           for side in ("inner", "outer") for name, value in wheel_state.items()}
    raw["operating/friction"] = (np.array(0.35), "1", "friction")
    raw["operating/speed"] = (np.array(22.18), "m/s", "speed")
    return pipeline._write_stage("curving", path, raw, cfg, sim_id, attrs={"simulation": sim_id})


def test_patch_from_state_takes_the_configured_constants(test_config):
    patch = figures.patch_from_state(STATE, {"friction": 0.4, "speed": 22.18}, test_config, "I")
    assert (patch.F3, patch.A, patch.B) == (52191.3, 1.075, 1.649)
    assert (patch.xi1, patch.xi2, patch.spin) == (0.00368, 0.00459, -0.0183)
    assert patch.nu == test_config["materials"]["steel"]["poisson_ratio"] == 0.3
    assert patch.E == 2.1e11
    assert patch.dx == test_config["contact"]["grid_rolling_m"]
    assert patch.dy == test_config["contact"]["grid_lateral_inner_m"]
    assert patch.dt == test_config["discretisation"]["time_step_s"]
    assert "Simulation I, inner wheel: F3 = 52.2 kN, μ = 0.4, E = 210 GPa, ν = 0.3" in \
        patch.caption()
    # two contact points: the curvatures of the point carrying more of the load
    two = dict(STATE, **{"points/hertz_A": [1.0, 3.0], "points/hertz_B": [2.0, 9.0],
                         "points/load_share": [0.3, 0.7]})
    patch = figures.patch_from_state(two, {"friction": 0.4, "speed": 22.0}, test_config, "I",
                                     "outer")
    assert (patch.A, patch.B) == (3.0, 9.0)
    assert patch.dy == test_config["contact"]["grid_lateral_outer_m"]


def test_stage_reads_the_curving_state_and_the_configuration(tmp_path, test_config, monkeypatch):
    """The stage hands make_figures the state's F3/creepages and the config's ν, grid, dt
    (the drawing itself, numba's Kalker solver, is not run here)."""
    seen = {}

    def fake_make_figures(out_dir, patch):
        seen["patch"] = patch
        return [out_dir / "kalker_steady.png"]

    monkeypatch.setattr(figures, "make_figures", fake_make_figures)
    cfg = copy.deepcopy(test_config)
    cfg["materials"]["steel"]["poisson_ratio"] = 0.27
    cfg["contact"]["grid_rolling_m"] = 4.0e-4
    cfg = config.validate(cfg)
    state = _curving_artifact(tmp_path / "I.h5", cfg)
    pipeline.run_contact_figures(cfg, "I", state, tmp_path / "figs")
    patch = seen["patch"]
    assert patch.nu == 0.27 and patch.dx == 4.0e-4
    assert patch.F3 == pytest.approx(52191.3) and patch.mu == pytest.approx(0.35)
    assert patch.speed == pytest.approx(22.18) and patch.simulation == "I"
    # a state made with another configuration is refused (config digest), as every stage does
    with pytest.raises(io.ArtifactError, match="made for another curving configuration"):
        pipeline.run_contact_figures(test_config, "I", state, tmp_path / "figs")


def test_contact_figures_subset_is_what_it_reads(test_config):
    """Its config digest follows the keys it reads, and not the others."""
    base = config.digest(test_config, "contact-figures", "I")
    for section, key, value in (("materials", "steel", {"youngs_modulus_pa": 2.0e11,
                                                       "poisson_ratio": 0.3,
                                                       "density_kg_m3": 7800.0}),
                                ("contact", "grid_rolling_m", 4.0e-4),
                                ("discretisation", "time_step_s", 2.0e-6)):
        other = copy.deepcopy(test_config)
        other[section][key] = value
        assert config.digest(other, "contact-figures", "I") != base, key
    other = copy.deepcopy(test_config)
    other["discretisation"]["duration_s"] = 0.02
    other["simulations"][1]["friction"] = 0.3  # III, not I
    assert config.digest(other, "contact-figures", "I") == base
