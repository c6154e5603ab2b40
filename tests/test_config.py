"""Configuration: the paper's values, the schema's defaults and every class of bad input."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from railsqueal import config
from railsqueal.data import paper_table

REPO_ROOT = Path(__file__).resolve().parents[1]
PAPER_CONFIG = REPO_ROOT / "config" / "config.yaml"
TEST_CONFIG = REPO_ROOT / "config" / "test.yaml"


def _paper() -> dict:
    return yaml.safe_load(PAPER_CONFIG.read_text())


def _errors(cfg) -> list[str]:
    with pytest.raises(config.ConfigError) as info:
        config.validate(cfg)
    return info.value.errors


def test_paper_config_matches_table1():
    """config.yaml holds the eight cases of the paper's Table 1 (the shipped CSV), then the
    non-rotating variants of II, III and IV (Fig. 9) with the same operating points."""
    cfg = config.load(PAPER_CONFIG)
    table = paper_table(1)
    n = len(table)
    assert [s["id"] for s in cfg["simulations"][:n]] == list(table["simulation"])
    for sim, row in zip(cfg["simulations"][:n], table.itertuples(), strict=True):
        assert sim["radius_m"] == row.radius_m
        assert sim["speed_kmh"] == row.speed_kmh
        assert sim["friction"] == row.friction
        assert sim["rotating_wheelset"] is True
    by_id = {s["id"]: s for s in cfg["simulations"]}
    variants = cfg["simulations"][n:]
    assert [s["id"] for s in variants] == ["II-norot", "III-norot", "IV-norot"]
    for sim in variants:
        base = by_id[sim["id"].split("-")[0]]
        assert sim["rotating_wheelset"] is False
        assert {k: sim[k] for k in ("radius_m", "speed_kmh", "friction")} == \
            {k: base[k] for k in ("radius_m", "speed_kmh", "friction")}
    assert cfg["run"] == [s["id"] for s in cfg["simulations"]]


def test_paper_discretisation_section_5_1():
    cfg = config.load(PAPER_CONFIG)
    assert cfg["discretisation"] == {"f_max_hz": 9000.0, "time_step_s": 5.0e-6, "duration_s": 1.0}
    assert cfg["contact"]["grid_rolling_m"] == 2.5e-4
    assert cfg["contact"]["grid_lateral_inner_m"] == 1.0e-3
    assert cfg["track"]["rail_length_m"] == 42.0
    assert cfg["track"]["winkler_vertical_stiffness"] == 43.7e6
    assert cfg["track"]["winkler_vertical_damping"] == 12.6e3


def test_schema_defaults_are_the_paper():
    """The defaults live in the schema once: a config with only simulations gets the paper."""
    minimal = {"simulations": _paper()["simulations"]}
    full = config.load(PAPER_CONFIG)
    filled = config.validate(minimal)
    for section in ("materials", "discretisation", "contact", "track", "curving", "vehicle"):
        assert filled[section] == full[section], section
    geometry = dict(full["geometry"])
    geometry["yaw_angles_mrad"] = [0.0]  # config.yaml widens the yaw set for the benchmark
    assert filled["geometry"] == geometry


def test_test_config_is_complete_in_itself():
    """test.yaml sets every key it uses (no silent inheritance through Snakemake's merge)."""
    raw = yaml.safe_load(TEST_CONFIG.read_text())
    paper = _paper()
    for section, values in paper.items():
        if isinstance(values, dict):
            assert section in raw, section
            assert set(raw[section]) == set(values), section


@pytest.mark.parametrize(
    ("mutate", "key", "fragment"),
    [
        (lambda c: c["simulations"][0].update(friction=-0.1), "simulations[0].friction", "> 0"),
        (lambda c: c["simulations"][2].update(radius_m=0.0), "simulations[2].radius_m", "> 0"),
        (
            lambda c: c["simulations"][1].update(speed_kmh="79.86"),
            "simulations[1].speed_kmh",
            "a number written as a string",
        ),
        (
            lambda c: c["discretisation"].update(time_step_s="5e-6"),
            "discretisation.time_step_s",
            "write 5.0e-6",
        ),
        (
            lambda c: c["simulations"][0].update(speed_ms=22.0),
            "simulations[0].speed_ms",
            "unknown key",
        ),
        (lambda c: c.update(run=["I", "IX"]), "run[1]", "defined under simulations"),
        (lambda c: c["simulations"][3].update(id="4"), "simulations[3].id", "matching"),
        (lambda c: c["simulations"][4].update(id="I"), "simulations[4].id", "unique"),
        (
            lambda c: c["contact"].update(tangential_model="carter"),
            "contact.tangential_model",
            "one of 'kalker', 'fastsim'",
        ),
        (
            lambda c: c["materials"]["steel"].update(poisson_ratio=0.5),
            "materials.steel.poisson_ratio",
            "< 0.5",
        ),
        (
            lambda c: c["geometry"].update(flange_back_distance_m=1.5),
            "geometry.flange_back_distance_m",
            "less than geometry.gauge_m",
        ),
        (lambda c: c["simulations"][0].pop("friction"), "simulations[0].friction", "missing"),
    ],
)
def test_each_error_names_key_value_and_expectation(mutate, key, fragment):
    cfg = _paper()
    mutate(cfg)
    errors = _errors(cfg)
    matching = [e for e in errors if e.startswith(key + ":")]
    assert matching, errors
    assert fragment in matching[0], matching[0]


def test_all_errors_reported_at_once():
    cfg = _paper()
    cfg["simulations"][0]["friction"] = -1.0
    cfg["simulations"][1]["radius_m"] = 0
    cfg["discretisation"]["f_max_hz"] = "9 kHz"
    cfg["run"] = ["XI"]
    errors = _errors(cfg)
    keys = {e.split(":")[0] for e in errors}
    assert {
        "simulations[0].friction",
        "simulations[1].radius_m",
        "discretisation.f_max_hz",
        "run[0]",
    } <= keys


def test_bad_yaml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("simulations: [\n")
    with pytest.raises(config.ConfigError, match="not valid YAML"):
        config.load(bad)
    with pytest.raises(config.ConfigError, match="cannot read"):
        config.load(tmp_path / "missing.yaml")
    scalar = tmp_path / "scalar.yaml"
    scalar.write_text("42\n")
    with pytest.raises(config.ConfigError, match="expected a mapping"):
        config.load(scalar)


def test_overlay_merges_like_snakemake(tmp_path):
    overlay = tmp_path / "o.yaml"
    overlay.write_text("geometry:\n  gauge_m: 1.437\n")
    cfg = config.load(PAPER_CONFIG, overlay)
    assert cfg["geometry"]["gauge_m"] == 1.437
    assert cfg["geometry"]["rail_inclination"] == 0.025


def test_digest_depends_only_on_the_stage_subset():
    cfg = config.load(PAPER_CONFIG)
    other = copy.deepcopy(cfg)
    other["simulations"][0]["friction"] = 0.41
    assert config.digest(cfg, "geometry") == config.digest(other, "geometry")
    other["geometry"]["gauge_m"] = 1.436
    assert config.digest(cfg, "geometry") != config.digest(other, "geometry")


def test_unknown_simulation_id_lookup():
    cfg = config.load(PAPER_CONFIG)
    assert config.simulation(cfg, "III")["radius_m"] == 120.0
    with pytest.raises(config.ConfigError, match="'IX'.*expected one of I, II"):
        config.simulation(cfg, "IX")
