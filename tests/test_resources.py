"""Resource guard (issue 14, item 1): sizes that would exhaust the machine are refused by
validation, naming the keys, the estimate and the limit; the estimates of the shipped
configurations agree with the measured memory of their stages."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest
import yaml

from railsqueal import cli, config, resources

REPO_ROOT = Path(__file__).resolve().parents[1]
PAPER_CONFIG = REPO_ROOT / "config" / "config.yaml"
TEST_CONFIG = REPO_ROOT / "config" / "test.yaml"
PROFILE = REPO_ROOT / "workflow" / "profiles" / "slurm" / "config.yaml"
RULE_FILES = sorted((REPO_ROOT / "workflow" / "rules").glob("*.smk"))

#: maximum RSS measured, MB: the paper's configuration on the project's 2-core VM (comments of
#: workflow/profiles/slurm/config.yaml, 2026-12-13/16; curving_table: 2 processes of ~330 MB)
#: and the test configuration (Snakemake benchmark files, 2026-12-16)
MEASURED_MB = {
    "paper": {"geometry": 198, "wheelset_modes": 543, "rail_modes": 229, "curving_table": 660,
              "curving": 224, "simulate": 748},
    "test": {"geometry": 197, "wheelset_modes": 495, "rail_modes": 342, "curving_table": 742,
             "curving": 256, "simulate": 490, "spectrum": 285, "simulation_figures": 340},
}


def _paper() -> dict:
    return yaml.safe_load(PAPER_CONFIG.read_text())


def _errors(cfg) -> list[str]:
    with pytest.raises(config.ConfigError) as info:
        config.validate(cfg)
    return info.value.errors


@pytest.mark.parametrize(("which", "path"), [("paper", PAPER_CONFIG), ("test", TEST_CONFIG)])
def test_estimates_of_the_shipped_configurations_match_their_measured_memory(which, path):
    """Within a factor 2 of the measured maximum RSS: close enough to refuse a configuration
    that is orders of magnitude too large, and the shipped ones fit their limits."""
    cfg = config.load(path)
    est = resources.estimates(cfg)
    for rule, measured in MEASURED_MB[which].items():
        assert 0.5 * measured <= est[rule].memory_mb <= 2.0 * measured, (
            rule, est[rule].memory_mb, measured)
    for rule, e in est.items():
        assert e.memory_mb <= cfg["resources"]["memory_limit_mb"][rule], (rule, e)


def test_default_limits_are_the_slurm_profile_requests():
    """The default limit of each rule is its mem_mb on SLURM (so an accepted configuration
    fits its job), every estimated rule exists in the workflow, and the defaults fit the
    project's machine (24 GB) with the two jobs `snakemake --cores 2` runs at once."""
    profile = yaml.safe_load(PROFILE.read_text())["set-resources"]
    limits = config.section_defaults("resources")["memory_limit_mb"]
    rules = {m for f in RULE_FILES for m in re.findall(r"^rule\s+(\w+)\s*:", f.read_text(), re.M)}
    assert set(limits) == set(resources.estimates(config.load(TEST_CONFIG)))
    for rule, limit in limits.items():
        assert rule in rules, rule
        assert limit == profile[rule]["mem_mb"], (rule, limit, profile[rule]["mem_mb"])
    assert 2 * max(limits.values()) < 24_000


@pytest.mark.parametrize(
    ("section", "key", "value", "rule", "limit"),
    [
        # the three of the issue: 9.8 GB in 11 s for the geometry stage with a 1 GB rule
        ("geometry", "lateral_shift_step_m", 1.0e-9, "geometry", "1,000"),
        ("contact", "grid_rolling_m", 1.0e-9, "simulate", "4,000"),
        ("curving", "table_yaw_step_mrad", 1.0e-6, "curving_table", "2,000"),
        # the other size-driving keys, one per stage
        ("wheelset", "mesh_size_m", 0.002, "wheelset_modes", "4,000"),
        ("curving", "elastic_elements_per_semi_axis", 30.0, "curving_table", "2,000"),
        ("discretisation", "duration_s", 100.0, "simulate", "4,000"),
        ("wheelset", "tread_size_factor", 0.001, "wheelset_modes", "4,000"),
        ("discretisation", "time_step_s", 1.0e-8, "spectrum", "4,000"),
    ],
)
def test_a_configuration_too_large_is_refused_naming_keys_estimate_and_limit(
        section, key, value, rule, limit):
    cfg = _paper()
    cfg[section][key] = value
    messages = [e for e in _errors(cfg) if f" the {rule} stage " in e]
    assert messages, _errors(cfg)
    msg = messages[0]
    assert msg.startswith(f"{section}.{key}: value {value!r}; the {rule} stage would need about ")
    estimate = float(re.search(r"need about ([\d,]+) MB", msg).group(1).replace(",", ""))
    assert estimate > float(limit.replace(",", ""))
    assert f"expected at most resources.memory_limit_mb.{rule} = {limit} MB" in msg
    assert "np.float64" not in msg


def test_raising_the_limit_accepts_the_configuration():
    cfg = _paper()
    cfg["discretisation"]["duration_s"] = 40.0
    assert any("the simulate stage" in e for e in _errors(cfg))
    cfg["resources"] = {"memory_limit_mb": {"simulate": 8000.0, "spectrum": 8000.0,
                                            "simulation_figures": 8000.0}}
    full = config.validate(cfg)
    assert 4000.0 < resources.estimates(full)["simulate"].memory_mb < 8000.0
    # the limits determine no artifact: no stage digest changes
    paper = config.load(PAPER_CONFIG)
    for stage in config.STAGE_SECTIONS:
        if stage != "simulate" and "discretisation" not in str(config.STAGE_SECTIONS[stage]):
            assert config.digest(full, stage) == config.digest(paper, stage), stage


def test_railsqueal_config_refuses_before_any_work(tmp_path, capsys):
    overlay = tmp_path / "fine.yaml"
    overlay.write_text("geometry:\n  lateral_shift_step_m: 1.0e-9\n")
    status = cli.main(["config", "--configfile", str(PAPER_CONFIG), "--configfile", str(overlay)])
    err = capsys.readouterr().err
    assert status == 2
    assert "geometry.lateral_shift_step_m: value 1e-09; the geometry stage would need" in err
    assert "Traceback" not in err


def test_estimates_follow_every_size_driving_key():
    """Each key listed as driving an estimate does change it (no key listed for show)."""
    base = config.load(PAPER_CONFIG)
    est = resources.estimates(base)
    for rule, e in est.items():
        for key, value in e.keys:
            section, name = key.split(".")
            trial = copy.deepcopy(base)
            if isinstance(value, list):
                trial[section][name] = list(value) * 4
            elif key.endswith(("_max_m", "_max_mrad", "duration_s", "window_s", "f_max_hz",
                               "rail_length_m", "margin", "_points", "elements_per_semi_axis")):
                trial[section][name] = value * 1.5
            elif key.endswith("_min_m") or key.endswith("_min_mrad"):
                trial[section][name] = value * 1.5
            else:
                trial[section][name] = value / 2
            assert resources.estimates(trial)[rule].memory_mb != e.memory_mb, (rule, key)
