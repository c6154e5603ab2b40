"""The squeal map: its expansion into simulation ids (railsqueal.config), the workflow it
makes (dry run), and the map table and figure from stability artifacts."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from railsqueal import config as rsconfig

REPO = Path(__file__).resolve().parents[2]
MAP = {"squeal_map": {"base": "III", "radius_m": [120, 300], "friction": [0.3, 0.5],
                      "added_wheel_axial_damping": [0.0, 0.001]}}


def test_map_expands_into_simulations_copied_from_the_base():
    cfg = rsconfig.load(REPO / "config/test.yaml", overrides=MAP)
    ids = rsconfig.squeal_map_ids(cfg)
    assert len(ids) == 8 and len(set(ids)) == 8
    base = rsconfig.simulation(cfg, "III")
    p = rsconfig.simulation(cfg, "III-r300mu0.5z0.001")
    assert (p["radius_m"], p["friction"], p["added_wheel_axial_damping"]) == (300.0, 0.5, 0.001)
    assert p["speed_kmh"] == base["speed_kmh"] and p["map_point"] is True
    assert "III-r300mu0.5z0.001" not in cfg["run"]  # the map does not run the time domain
    again = rsconfig.validate(cfg)  # idempotent
    assert rsconfig.squeal_map_ids(again) == ids


def test_map_with_an_unknown_base_is_refused():
    bad = {"squeal_map": {**MAP["squeal_map"], "base": "IX"}}
    with pytest.raises(rsconfig.ConfigError) as exc:
        rsconfig.load(REPO / "config/test.yaml", overrides=bad)
    assert "squeal_map.base: value 'IX'" in str(exc.value)


def test_default_map_is_config_yaml_s_and_not_the_tests():
    """`snakemake --cores 2` builds config.yaml's 12-point map; the test configuration (merged
    over config.yaml as Snakemake does) has none; an overlay that drops the base is told to set
    squeal_map: null, and with it is valid."""
    paper = rsconfig.load(REPO / "config/config.yaml")
    ids = rsconfig.squeal_map_ids(paper)
    assert len(ids) == 12 and {"III-r120mu0.2", "III-r300mu0.6z0.001"} <= set(ids)
    assert rsconfig.squeal_map_ids(rsconfig.load(REPO / "config/config.yaml",
                                                 REPO / "config/test.yaml")) == []
    only_i = {"simulations": [rsconfig.simulation(paper, "I")], "run": ["I"]}
    with pytest.raises(rsconfig.ConfigError) as exc:
        rsconfig.load(REPO / "config/config.yaml", overrides=only_i)
    assert "squeal_map: null" in str(exc.value)
    cfg = rsconfig.load(REPO / "config/config.yaml", overrides={**only_i, "squeal_map": None})
    assert rsconfig.squeal_map_ids(cfg) == []


def test_map_workflow_builds_curving_and_stability_of_every_point(tmp_path):
    """`snakemake -n` with a map overlay: a curving and a stability job per point and the map
    rule; no simulate job for the points."""
    spec = importlib.util.spec_from_file_location("rootconftest", REPO / "tests/conftest.py")
    conf = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conf)
    work = conf.copy_workflow(tmp_path)
    overlay = tmp_path / "map.yaml"
    import yaml

    overlay.write_text(yaml.safe_dump(MAP))
    proc = conf.run_snakemake(work, "-n", "--configfile", "config/test.yaml", str(overlay))
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout
    for sid in rsconfig.squeal_map_ids(rsconfig.load(REPO / "config/test.yaml",
                                                     overrides=MAP)):
        assert f"results/test/curving/{sid}.h5" in out
        assert f"results/test/stability/{sid}.h5" in out
        assert f"results/test/simulate/{sid}.h5" not in out
    assert "rule squeal_map:" in out


def _fake(re_max, f_at):
    """Stability datasets with one flexible eigenvalue of growth ``re_max`` at ``f_at`` Hz above
    a stable one and a rigid one."""
    re = np.array([re_max, -5.0, 3.0])
    f = np.array([f_at, 300.0, 0.5])
    return {"eigenvalue_real": re, "frequency_hz": f, "rigid": np.array([0, 0, 1], np.int8),
            "wheel_mode_label": np.array([b"(3,0,a)", b"(2,0,a)", b"(1,0,r)"]),
            "contact_power": np.array([[0.9, 0.1], [0.2, 0.8], [0.5, 0.5]])}


def test_map_table_and_figure(tmp_path):
    """The map's rows take the most unstable flexible eigenvalue (not the rigid one), its
    frequency, mode and driving contact; the figure has one panel per added damping with a
    labelled colour bar."""
    from railsqueal.stability import stage

    entries, results = {}, {}
    for k, (R, mu, z) in enumerate([(120, 0.3, 0.0), (300, 0.3, 0.0), (120, 0.5, 0.0),
                                    (300, 0.5, 0.0), (120, 0.3, 0.001)]):
        sid = rsconfig.squeal_map_id("III", R, mu, None, z)
        entries[sid] = {"radius_m": R, "friction": mu, "speed_kmh": 39.13,
                        "added_wheel_axial_damping": z}
        results[sid] = _fake(0.5 * k - 1.0, 1000.0 + 10 * k)
    frame = stage.squeal_map_frame(results, entries)
    row = frame[frame.point == "III-r300mu0.5"].iloc[0]
    assert row["max growth rate σ (1/s)"] == 0.5 and row["its frequency (Hz)"] == 1030.0
    assert row["its wheel mode"] == "(3,0,a)" and row["driving contact"] == "inner"
    assert row["unstable flexible eigenvalues"] == 1
    assert frame[frame.point == "III-r120mu0.3"].iloc[0]["unstable flexible eigenvalues"] == 0
    paths = stage.write_squeal_map(frame, tmp_path)
    assert {p.name for p in paths} == {"squeal_map.csv", "squeal_map.png", "squeal_map.pdf"}
    fig = stage.squeal_map_figure(frame, tmp_path / "again")
    assert all(p.exists() for p in fig)
