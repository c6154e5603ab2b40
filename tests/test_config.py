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
    variants = [s for s in cfg["simulations"][n:] if not s.get("map_point")]
    assert [s["id"] for s in variants] == ["II-norot", "III-norot", "IV-norot"]
    for sim in variants:
        base = by_id[sim["id"].split("-")[0]]
        assert sim["rotating_wheelset"] is False
        assert {k: sim[k] for k in ("radius_m", "speed_kmh", "friction")} == \
            {k: base[k] for k in ("radius_m", "speed_kmh", "friction")}
    assert cfg["run"] == [s["id"] for s in cfg["simulations"] if not s.get("map_point")]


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
        # the squeal map is optional (config.yaml's default map is not part of the tests)
        if isinstance(values, dict) and section != "squeal_map":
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
            lambda c: c["dynamics"].update(contact_model="carter"),
            "dynamics.contact_model",
            "one of 'kalker', 'linear', 'frozen'",
        ),
        (
            # removed (issue 14, item 3): the time loop's model is dynamics.contact_model
            lambda c: c["contact"].update(tangential_model="kalker"),
            "contact.tangential_model",
            "unknown key",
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
        # cross-field and physical ranges (issue 14, item 2), at validation, not at run time
        (
            lambda c: c["wheelset"].update(rim_inner_radius_m=-0.39),
            "wheelset.rim_inner_radius_m",
            "value -0.39; expected hub_outer_radius_m < rim_inner_radius_m < tread-end radius",
        ),
        (
            lambda c: c["wheelset"].update(disc_count=3),
            "wheelset.disc_centres_m",
            "expected 3 disc centre positions",
        ),
        (
            lambda c: c["geometry"].update(nominal_rolling_radius_m=0.3),
            "wheelset.disc_outer_radius_m",
            "expected a brake disc smaller than the wheel",
        ),
        (
            lambda c: c["track"].update(receptance_f_min_hz=6000.0),
            "track.receptance_f_min_hz",
            "value 6000.0; expected less than track.receptance_f_max_hz (5000.0)",
        ),
        (
            lambda c: c["discretisation"].update(duration_s=1.0e-6),
            "discretisation.duration_s",
            "expected at least one time step (discretisation.time_step_s = 5e-06)",
        ),
        (
            lambda c: c.setdefault("analysis", {}).update(transient_s=1.0),
            "analysis.transient_s",
            "expected less than discretisation.duration_s (1.0)",
        ),
        (
            lambda c: c["curving"].update(table_yaw_max_mrad=0.0, table_yaw_min_mrad=-1.0),
            "curving.table_yaw_max_mrad",
            "expected at least one step (curving.table_yaw_step_mrad = 5.0)",
        ),
        (
            lambda c: c.setdefault("analysis", {}).update(min_frequency_hz=2.0e4),
            "analysis.min_frequency_hz",
            "expected less than analysis.max_frequency_hz",
        ),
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


def test_impossible_cant_names_the_simulation_and_the_keys():
    """Zero cant deficiency at R = 30 m and 150 km/h needs h = 8.85 m (the curving solver said
    "cant h = 5.899 m too large" at run time, naming neither the simulation nor the keys)."""
    cfg = _paper()
    cfg["simulations"][3].update(radius_m=30.0, speed_kmh=150.0)
    errors = _errors(cfg)
    assert errors == [
        "simulations[3].speed_kmh: value 150.0; simulation 'IV' on radius_m 30.0 needs a cant "
        "h = 8.849 m for zero cant deficiency (V²/R = g h/s, s = curving.rail_distance_m = "
        "1.5 m); expected h < 0.750 m (s/2, a cant angle below 30°), i.e. speed_kmh < 43.7 at "
        "this radius"], errors
    # the limit is the solver's: just below it, the configuration is accepted
    cfg["simulations"][3]["speed_kmh"] = 43.6
    config.validate(cfg)
    # a stage run from its subset (what a rule passes) is refused the same way
    subset = config.stage_subset(config.load(PAPER_CONFIG), "curving", "IV")
    subset["simulation"].update(radius_m=30.0, speed_kmh=150.0)
    with pytest.raises(config.ConfigError) as info:
        config.validate_stage_subset(subset, "curving")
    assert info.value.errors[0].startswith("simulation.speed_kmh: value 150.0; simulation 'IV'")


def test_cross_field_messages_show_numbers_as_configured():
    """numpy scalars given through the Python API print as the numbers they are."""
    import numpy as np

    cfg = _paper()
    cfg["track"]["receptance_f_min_hz"] = np.float64(6000.0)
    cfg["simulations"][0]["speed_kmh"] = np.float64(300.0)
    errors = _errors(cfg)
    assert errors and not any("np.float64" in e or "float64" in e for e in errors), errors


# --------------------------------------------------------------------------- Snakemake's merge
# Issue 14, item 4: `railsqueal config --configfile config/config.yaml --configfile overlay.yaml`
# merges as `snakemake --configfile overlay.yaml` does over the Snakefile's
# `configfile: config/config.yaml`: compared here with Snakemake's own functions.

_TRICKY = [
    {"a": {"x": 1, "y": {"p": 1}}, "b": [1, 2], "c": 3, "d": {"k": 1}, "e": 5},
    {"a": {"y": {"q": 2}}, "b": [3], "c": {"z": 1}, "d": 7, "e": {}, "f": {}},
    {"a": {"y": 4}, "d": {"m": 2}, "g": None},
]


def _snakemake_merge(base: dict, *overlays: dict) -> dict:
    from snakemake.utils import update_config

    merged = copy.deepcopy(base)
    for overlay in overlays:
        update_config(merged, copy.deepcopy(overlay))
    return merged


@pytest.mark.parametrize("n", [1, 2, 3])
def test_deep_merge_is_snakemakes_update_config(n):
    """Mappings merged key by key, lists and scalars replaced, a mapping over a scalar
    replaces it, an empty mapping over a scalar keeps it, None replaces."""
    ours: dict = {}
    for overlay in _TRICKY[:n]:
        ours = config.deep_merge(ours, overlay)
    assert ours == _snakemake_merge({}, *_TRICKY[:n])
    assert config.deep_merge({"e": 5}, {"e": {}}) == {"e": 5}  # as Snakemake, not {}


def test_overlay_files_merge_as_snakemake_configfiles(tmp_path):
    """The configuration railsqueal validates is the one the Snakefile validates, for the
    paper with two overlays (Snakemake: the Snakefile's configfile, then the --configfile
    files merged in order by ConfigSettings, then --config)."""
    from snakemake.common.configfile import load_configfile
    from snakemake.settings.types import ConfigSettings

    first = tmp_path / "first.yaml"
    first.write_text(
        "geometry:\n  gauge_m: 1.437\n"
        "simulations:\n  - {id: I, radius_m: 500.0, speed_kmh: 79.86, friction: 0.40}\n"
        "run: [I]\n"
        "squeal_map: null\n"  # the default map's base III is gone
        "track: {receptance_n_points: 300}\n")
    second = tmp_path / "second.yaml"
    second.write_text("geometry: {lateral_shift_step_m: 2.0e-4}\ntrack: {}\n"
                      "curving: {table_yaw_step_mrad: 2.5}\n")
    overrides = {"discretisation": {"duration_s": 0.5}}
    settings = ConfigSettings(configfiles=[first, second], config=overrides)
    snakemake_config = load_configfile(str(PAPER_CONFIG))
    from snakemake.utils import update_config

    update_config(snakemake_config, settings.overwrite_config)  # Workflow.configfile
    ours = config.merge_files(PAPER_CONFIG, first, second, overrides=overrides)
    assert ours == snakemake_config
    assert ours["geometry"]["rail_inclination"] == 0.025  # inherited from the paper
    assert ours["track"]["receptance_n_points"] == 300  # an empty mapping replaces nothing
    assert config.load(PAPER_CONFIG, first, second, overrides=overrides) == \
        config.validate(snakemake_config)


def test_overlay_verdicts_agree_with_snakemake(tmp_path):
    """An overlay that breaks the configuration is refused with the same messages."""
    from snakemake.common.configfile import load_configfile
    from snakemake.settings.types import ConfigSettings
    from snakemake.utils import update_config

    overlay = tmp_path / "bad.yaml"
    overlay.write_text("geometry: {lateral_shift_step_m: 1.0e-9}\n"
                       "track: {receptance_f_min_hz: 6000.0}\n")
    snakemake_config = load_configfile(str(PAPER_CONFIG))
    update_config(snakemake_config, ConfigSettings(configfiles=[overlay]).overwrite_config)
    with pytest.raises(config.ConfigError) as theirs:
        config.validate(snakemake_config)
    with pytest.raises(config.ConfigError) as ours:
        config.load(PAPER_CONFIG, overlay)
    assert ours.value.errors == theirs.value.errors
    assert len(ours.value.errors) == 2


def test_seeded_overlay_is_valid_and_writes_apart():
    """config/seeded.yaml (the README's seeded runs) merges over config.yaml into a valid
    configuration of two seeded 2 s runs, under its own results folder and without the map."""
    cfg = config.load(PAPER_CONFIG, PAPER_CONFIG.parent / "seeded.yaml")
    assert cfg["run"] == ["III", "III-norot"] and cfg["results_dir"] == "results/seeded"
    assert config.squeal_map_ids(cfg) == []
    assert cfg["dynamics"]["start_impulse_n_s"] == 0.01
    assert cfg["discretisation"]["duration_s"] == 2.0
