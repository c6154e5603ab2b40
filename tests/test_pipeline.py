"""The Snakemake pipeline: a real run of the test configuration in a temporary copy,
rerun triggers (config digest and source hash as params), a dry run of the paper's config,
and `snakemake --lint`."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from railsqueal import io

# the shared helpers of tests/conftest.py (pytest's importlib mode: no package import)
_spec = importlib.util.spec_from_file_location(
    "railsqueal_tests_conftest", Path(__file__).with_name("conftest.py"))
_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_conftest)
copy_workflow, run_snakemake = _conftest.copy_workflow, _conftest.run_snakemake
TEST_RESULTS_DIR = _conftest.TEST_RESULTS_DIR

REPO_ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _snakemake(cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return run_snakemake(cwd, *args, timeout=timeout)


def _copy_workflow(dest: Path) -> Path:
    return copy_workflow(dest)


@pytest.fixture(scope="module")
def workdir(pipeline_workdir) -> Path:
    return pipeline_workdir


@pytest.fixture(scope="module")
def results(pipeline_results) -> Path:
    """The test configuration's results folder in the pipeline run."""
    return pipeline_results


def test_pipeline_builds_the_geometry_artifact(results):
    art = io.read_artifact(
        results / "geometry/contact_geometry.h5", "railsqueal.contact_geometry/1"
    )
    assert art.datasets, "empty artifact"
    assert all(art.units[name] for name in art.datasets)
    assert (results / "logs/geometry/geometry.log").exists()
    assert (results / "benchmarks/geometry.tsv").exists()
    assert list((results / "figures/geometry").glob("*.png"))


def test_pipeline_builds_rail_curving_and_tables(results):
    """Every stage of the DAG ran and wrote a readable artifact with its inputs' digests."""
    rail = io.read_artifact(results / "track/rail_modes.h5", "railsqueal.rail_modes/1")
    assert rail.datasets
    modes = io.read_artifact(results / "wheelset/modes.h5", "railsqueal.wheelset_modes/1")
    assert modes["frequency_hz"].max() <= 3000.0  # the test config's f_max
    assert (results / "tables/wheelset/table6_comparison.csv").exists()
    assert list((results / "figures/wheelset").glob("wheelset_mode_*.png"))
    table = results / "curving/contact_table.h5"
    for sim in ("I", "III"):
        state = io.read_artifact(
            results / f"curving/{sim}.h5", "railsqueal.curving_state/1"
        )
        assert io.content_digest(table) in state.attrs["input_digests"]
        assert state.attrs["simulation"] == sim
    for name in ("table2_contact_creepage", "table3_sim1_wheelset", "table4_sim1_wheels"):
        assert (results / f"tables/{name}.csv").exists()
        assert (results / f"tables/{name}.md").exists()
    assert (results / "figures/curving/fig3_contact_points.png").exists()
    for ext in ("png", "pdf"):  # Fig. 4 of Simulation I, computed in the test config
        assert (results / f"figures/curving/fig4_contact_patches.{ext}").exists()
    assert (results / "warmup/numba.txt").exists()
    assert len(list((results / "figures/contact").glob("*.png"))) == 2


def _planned_rules(proc) -> dict[str, int]:
    """Rule -> job count from the job-stats table of a dry run."""
    assert proc.returncode == 0, proc.stderr[-3000:]
    counts = {}
    text = proc.stdout + proc.stderr
    for line in text[text.index("Job stats:") :].splitlines()[3:]:
        parts = line.split()
        if not parts:
            break
        if len(parts) == 2 and parts[1].isdigit() and parts[0] not in ("total", "job"):
            counts[parts[0]] = int(parts[1])
    return counts


def test_rerun_triggers_follow_the_config_digest(workdir):
    """Config digests and source hashes as params rerun exactly the stages a change affects."""
    proc = _snakemake(workdir, "--configfile", "config/test.yaml", "-n")
    assert proc.returncode == 0 and "Nothing to be done" in proc.stdout + proc.stderr
    text = (workdir / "config/test.yaml").read_text()
    # the friction of simulation III: only its curving state, its time history and what is
    # made of them rerun (not III-norot, not I)
    sim3 = "{id: III, radius_m: 120.0, speed_kmh: 39.13, friction: 0.40}"
    assert sim3 in text
    other = workdir / "config/other_sim.yaml"
    other.write_text(text.replace(sim3, sim3.replace("0.40", "0.45")))
    proc = _snakemake(workdir, "--configfile", "config/other_sim.yaml", "-n")
    per_sim = {"curving": 1, "simulate": 1, "spectrum": 1, "simulation_figures": 1,
               "stability": 1}
    after = {"tables": 1, "squeal_tables": 1, "squeal_figures": 1, "stability_table": 1,
             "all": 1}
    assert _planned_rules(proc) == {**per_sim, **after}, proc.stdout
    # a geometry value: geometry, the contact table and all after it rerun, not the rail
    changed = workdir / "config/other_gauge.yaml"
    changed.write_text(text.replace("gauge_m: 1.435", "gauge_m: 1.437"))
    proc = _snakemake(workdir, "--configfile", "config/other_gauge.yaml", "-n")
    # (contact_figures draws Simulation I's curving state: it follows it)
    expected = {"geometry": 1, "curving_table": 1, **{k: 3 for k in per_sim}, **after,
                "contact_figures": 1}
    assert _planned_rules(proc) == expected, proc.stdout
    # a time-loop value: only the simulations and what follows them (and the stability
    # analyses, whose subset holds the dynamics section: grid margin, element sizes)
    changed = workdir / "config/other_dynamics.yaml"
    changed.write_text(text.replace("tangential_tolerance: 1.0e-5", "tangential_tolerance: 2.0e-5"))
    proc = _snakemake(workdir, "--configfile", "config/other_dynamics.yaml", "-n")
    expected = {"simulate": 3, "spectrum": 3, "simulation_figures": 3, "stability": 3,
                "squeal_tables": 1, "squeal_figures": 1, "stability_table": 1, "all": 1}
    assert _planned_rules(proc) == expected, proc.stdout


def test_invalid_config_stops_before_any_work(tmp_path):
    work = _copy_workflow(tmp_path)
    bad = work / "config/bad.yaml"
    bad.write_text(
        (work / "config/test.yaml").read_text().replace("friction: 0.40", "friction: -0.40")
    )
    proc = _snakemake(work, "--configfile", "config/bad.yaml")
    assert proc.returncode != 0
    assert "simulations[0].friction: value -0.4; expected a number > 0.0" in proc.stderr
    assert not (work / "results").exists()


def test_dry_run_of_the_paper_config(tmp_path):
    work = _copy_workflow(tmp_path)
    proc = _snakemake(work, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "geometry" in proc.stdout


def _planned_paths(proc) -> tuple[list[str], list[str]]:
    """(output, log and benchmark paths; result paths in the shell commands) of a dry run with
    ``--printshellcmds``."""
    import re

    assert proc.returncode == 0, proc.stderr[-3000:]
    text = proc.stdout + proc.stderr
    files = [p.strip() for m in re.finditer(r"^\s+(?:output|log|benchmark): (.*)$", text, re.M)
             for p in m.group(1).split(",")]
    commands = [line.partition("railsqueal ")[2] for line in text.splitlines()
                if line.lstrip().startswith(("Shell command: railsqueal ", "railsqueal "))]
    in_shell = [tok for cmd in commands for tok in cmd.split()
                if tok.startswith(("results", "logs"))]
    return files, in_shell


def test_each_configuration_writes_only_under_its_results_dir(tmp_path):
    """Issue 14, item 9: the paper's configuration plans every output, log and benchmark file
    under results/ (none under the test configuration's folder), the test configuration under
    results/test/; their files are disjoint, so neither run overwrites or reruns the other's."""
    work = _copy_workflow(tmp_path)
    planned = {}
    for configfile in ("config/config.yaml", "config/test.yaml"):
        folder = _conftest.results_dir(work / configfile)
        proc = _snakemake(work, "-n", "--printshellcmds", "--configfile", configfile)
        files, in_shell = _planned_paths(proc)
        assert len(files) > 30 and in_shell, proc.stdout[-2000:]
        assert [f for f in files + in_shell if not f.startswith(f"{folder}/")] == [], configfile
        assert any(f.startswith(f"{folder}/logs/") for f in files)
        assert any(f.startswith(f"{folder}/benchmarks/") for f in files)
        planned[folder] = set(files)
    assert set(planned) == {"results", TEST_RESULTS_DIR} and TEST_RESULTS_DIR != "results"
    paper, test = planned["results"], planned[TEST_RESULTS_DIR]
    assert not any(f.startswith(f"{TEST_RESULTS_DIR}/") for f in paper)
    assert paper.isdisjoint(test)


def test_results_dir_determines_no_artifact():
    """Moving the results reruns nothing: no stage's config digest depends on `results_dir`;
    a folder outside the workflow directory is refused."""
    from railsqueal import config as rsconfig
    from railsqueal import pipeline

    base = rsconfig.load(_conftest.TEST_CONFIG)
    moved = rsconfig.load(_conftest.TEST_CONFIG, overrides={"results_dir": "elsewhere/x"})
    assert moved["results_dir"] == "elsewhere/x"
    for stage in pipeline.STAGE_SOURCES:
        assert rsconfig.digest(base, stage) == rsconfig.digest(moved, stage), stage
    for bad in ("/tmp/results", "../results", "results/../..", "results/"):
        with pytest.raises(rsconfig.ConfigError) as info:
            rsconfig.load(_conftest.TEST_CONFIG, overrides={"results_dir": bad})
        assert any(e.startswith("results_dir: value") for e in info.value.errors), bad


def test_snakemake_lint_is_clean(tmp_path):
    work = _copy_workflow(tmp_path)
    proc = _snakemake(work, "--lint")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_pipeline_builds_the_squeal_results_and_the_report(workdir, results):
    """Issue 12 on the short runs of the test config: a spectrum per simulation, Figs. 5-7 per
    simulation, Tables 5-6 (the paper's values carried from the package data), Figs. 8-9 and
    the overview, and `snakemake --report` with every table and figure."""
    import matplotlib.image as mpimg
    import pandas as pd

    sims = ("I", "III", "III-norot")
    for sim in sims:
        spec = io.read_artifact(results / f"spectra/{sim}.h5", "railsqueal.spectrum/1")
        simulation = results / f"simulate/{sim}.h5"
        assert io.content_digest(simulation) in spec.attrs["input_digests"]
        assert spec.attrs["simulation"] == sim
        assert spec.units["inner/F2/amplitude"] == "kN"
        assert (results / f"logs/spectrum/{sim}.log").exists()
        assert (results / f"benchmarks/spectrum_{sim}.tsv").exists()
        figs = results / f"figures/simulations/{sim}"
        for name in ("fig5_lateral_force", "fig6_stick_slip", "fig7_spectrum"):
            assert mpimg.imread(figs / f"{name}_{sim}.png").std() > 0.01
            assert (figs / f"{name}_{sim}.pdf").read_bytes()[:4] == b"%PDF"
    t5 = pd.read_csv(results / "tables/table5_squeal_peaks.csv")
    assert set(sims) <= set(t5["simulation"])
    assert len(t5) == 8 + 1  # the paper's eight (not run: "not simulated") and III-norot
    paper_i = t5.set_index("simulation").loc["I"]
    assert paper_i["paper: main frequency [kHz]"] == pytest.approx(1.6, abs=0.05)
    assert t5.set_index("simulation").loc["VII", "verdict"] == "not simulated"
    t6 = pd.read_csv(results / "tables/table6_modes.csv")
    assert {"simulation(s)", "ours: squeal frequency [Hz]", "label (n,m,a/r/t) part",
            "squeal − nearest branch [Hz, signed]", "flag"} <= set(t6.columns)
    for name, number in (("table5_squeal_peaks", 5), ("table6_modes", 6)):
        assert (results / f"tables/{name}.md").read_text().startswith(f"# Table {number} — ")
        assert "<table" in (results / f"tables/{name}.html").read_text()
    squeal = results / "figures/squeal"
    assert (squeal / "squeal_overview.png").exists()
    assert (squeal / "fig9_rotating_vs_nonrotating.png").exists()  # III vs III-norot

    proc = _snakemake(workdir, "--configfile", "config/test.yaml", "--report",
                      f"{TEST_RESULTS_DIR}/report.html")
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = (results / "report.html").read_text()
    for name in ("fig7_spectrum_I.png", "table5_squeal_peaks.html", "table6_modes.csv",
                 "squeal_overview.png", "table2_contact_creepage.csv", "kalker_steady.png",
                 "fig3_contact_points.png", "fig4_contact_patches.png", "rail_receptance.png"):
        assert name in report, name
