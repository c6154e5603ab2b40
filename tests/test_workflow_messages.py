"""What a user of the Snakemake workflow sees (issue 14, items 6 and 8): an undefined simulation
id names the valid ones, the rules pass each stage its config subset as a file named by its
digest (short command lines and rerun reasons, reruns still exact), and the stage logs show
progress. One real run of the geometry rule (no numba kernel) in a temporary copy."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location(
    "railsqueal_tests_conftest", Path(__file__).with_name("conftest.py"))
_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_conftest)
copy_workflow, run_snakemake = _conftest.copy_workflow, _conftest.run_snakemake
RESULTS = _conftest.TEST_RESULTS_DIR  # the test configuration's results_dir

GEOMETRY = f"{RESULTS}/geometry/contact_geometry.h5"


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return copy_workflow(tmp_path_factory.mktemp("workflow"))


def test_an_undefined_simulation_id_names_the_valid_ones(work):
    for target in (f"{RESULTS}/curving/IX.h5", f"{RESULTS}/simulate/IX.h5",
                   f"{RESULTS}/spectra/IX.h5"):
        proc = run_snakemake(work, target, "-n", "--configfile", "config/test.yaml")
        assert proc.returncode != 0
        text = proc.stdout + proc.stderr
        assert "simulation id 'IX' is not defined in the configuration; defined: I, III, " \
               "III-norot" in text, text[-2000:]
        assert "No rule to produce" not in text
    # the contact table beside the curving states is still made by its own rule
    proc = run_snakemake(work, f"{RESULTS}/curving/contact_table.h5", "-n", "--configfile",
                         "config/test.yaml")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "curving_table" in proc.stdout and "rule curving:" not in proc.stdout


def test_command_lines_carry_no_json(work):
    proc = run_snakemake(work, "-n", "-p", "--configfile", "config/test.yaml")
    assert proc.returncode == 0, proc.stderr[-2000:]
    commands = [ln for ln in (proc.stdout + proc.stderr).splitlines() if "railsqueal " in ln]
    assert len(commands) > 10
    for line in commands:
        assert "{" not in line and len(line) < 600, line  # was several kB
    assert any("--stage-config-file .snakemake/railsqueal/stage_config/geometry-" in ln
               for ln in commands)


def test_reruns_follow_the_subset_and_the_log_shows_progress(work):
    proc = run_snakemake(work, GEOMETRY, "--configfile", "config/test.yaml")
    assert proc.returncode == 0, proc.stderr[-3000:]
    log = (work / RESULTS / "logs/geometry/geometry.log").read_text()
    assert "railsqueal geometry: config subset " in log
    assert "contact sweep 41/41 points (100 %)" in log and "contact jump(s) located" in log
    assert log.count("contact sweep") >= 10  # a line per tenth, not only "wrote"
    text = (work / "config/test.yaml").read_text()
    # a key of the geometry subset reruns the geometry, with a short reason
    (work / "config/gauge.yaml").write_text(text.replace("gauge_m: 1.435", "gauge_m: 1.437"))
    proc = run_snakemake(work, GEOMETRY, "-n", "--configfile", "config/gauge.yaml")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "Params have changed since last execution" in out, out
    reason = next(ln for ln in out.splitlines() if "Params have changed" in ln)
    assert "{" not in reason and len(reason) < 500, reason
    # a key outside it (a friction coefficient) reruns nothing
    sim = "{id: III, radius_m: 120.0, speed_kmh: 39.13, friction: 0.40}"
    assert sim in text
    (work / "config/friction.yaml").write_text(text.replace(sim, sim.replace("0.40", "0.45")))
    proc = run_snakemake(work, GEOMETRY, "-n", "--configfile", "config/friction.yaml")
    assert proc.returncode == 0 and "Nothing to be done" in proc.stdout + proc.stderr


def test_a_modified_stage_config_file_is_refused(work, tmp_path):
    import json
    import subprocess
    import sys

    from railsqueal import config

    subset = config.stage_subset(config.load(work / "config/test.yaml"), "geometry")
    path = tmp_path / "geometry.json"
    path.write_text(json.dumps(subset))
    digest = config.subset_digest(subset)
    subset["geometry"]["gauge_m"] = 1.44
    path.write_text(json.dumps(subset))
    proc = subprocess.run([sys.executable, "-m", "railsqueal.cli", "geometry",
                           "--stage-config-file", str(path), "--config-digest", digest,
                           "--output", str(tmp_path / "g.h5")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "the file was modified" in proc.stderr, proc.stderr
    assert not (tmp_path / "g.h5").exists()
