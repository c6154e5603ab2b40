"""The project's workflow through a real SLURM equals a local run (issue 7, item 4).

The test configuration (`--configfile config/test.yaml`) runs twice, each in a fresh copy of
the workflow: locally with `snakemake --cores 2` (no profile) and through the scheduler with
`--profile workflow/profiles/slurm`.  Checked:

* every job of the SLURM run went through the scheduler: each rule job printed a SLURM job id,
  the controller knows that id as COMPLETED, and its SLURM log file exists;
* the same rules ran, and both runs wrote the same per-rule logs (`<results_dir>/logs/{rule}/…`)
  and benchmark files (`<results_dir>/benchmarks/…`), all under the test configuration's
  `results_dir` (results/test), none under the paper's `results/` outside it;
* the artifacts are equal (DESIGN.md §2): the same HDF5 files, with equal datasets and
  attributes except `created_utc` — `railsqueal.io.compare_artifacts`.

The reference is the local run: the scheduler must not change a single number.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slurm

CONFIG_ARGS = ["--configfile", "config/test.yaml"]
#: the test configuration's results folder (config/test.yaml `results_dir`)
RESULTS = yaml.safe_load((Path(__file__).resolve().parents[2] / "config/test.yaml")
                         .read_text())["results_dir"]
# job headers: "rule NAME:" for a submitted job, "localrule NAME:" for one run in-process
RULE_HEADER = re.compile(r"^\s*rule (\w+):\s*$", re.MULTILINE)
ANY_HEADER = re.compile(r"^\s*(?:local)?rule (\w+):\s*$", re.MULTILINE)


def _files(root: Path, sub: str, pattern: str = "*") -> set[str]:
    base = root / sub
    return {str(p.relative_to(root)) for p in base.rglob(pattern) if p.is_file()}


def test_workflow_on_slurm_equals_local_run(tmp_path, slurm_cluster, sk):
    from railsqueal import io

    local = sk.copy_workflow(tmp_path / "local")
    cluster = sk.copy_workflow(tmp_path / "slurm")

    loc = sk.run_snakemake(["--cores", "2", *CONFIG_ARGS], local, 1800, "snakemake.log")
    assert loc.returncode == 0, loc.tail()
    assert loc.job_ids() == []  # no profile: nothing was submitted

    # --max-threads 2: the thread counts of the local reference run (--cores 2 scales a rule's
    # threads down to 2), which also fit the test node
    slurm = sk.slurm_args("--max-threads", "2")
    run = sk.run_snakemake([*slurm, *CONFIG_ARGS], cluster, 2400, "snakemake.log")
    assert run.returncode == 0, run.tail()

    # --- the jobs went through the scheduler
    jobs = run.job_ids()
    started = RULE_HEADER.findall(run.output)  # one "rule NAME:" header per submitted job
    assert jobs, run.tail()
    assert len(jobs) == len(started), (jobs, started)
    submitted_rules = sorted(re.search(r"/rule_(\w+)/", log).group(1) for _, log in jobs)
    assert submitted_rules == sorted(started)
    # the same jobs ran in both modes; only local rules (such as `all`) stayed off the cluster
    assert sorted(ANY_HEADER.findall(run.output)) == sorted(ANY_HEADER.findall(loc.output))
    for job_id, slurm_log in jobs:
        record = sk.scontrol_job(job_id)
        assert record["JobState"] == "COMPLETED", (job_id, record)
        assert record["ExitCode"] == "0:0", (job_id, record)
        assert Path(slurm_log).is_file(), slurm_log
        assert Path(record["WorkDir"]).resolve() == cluster.resolve()

    # --- the same per-rule logs and benchmark files
    rule_logs = _files(local, f"{RESULTS}/logs")
    assert rule_logs, f"no per-rule logs under {RESULTS}/logs/"
    assert _files(cluster, f"{RESULTS}/logs") == rule_logs
    benchmarks = _files(local, f"{RESULTS}/benchmarks")
    assert benchmarks, f"no benchmark files under {RESULTS}/benchmarks/"
    assert _files(cluster, f"{RESULTS}/benchmarks") == benchmarks
    # nothing of the test configuration outside its folder (the SLURM job logs aside)
    for root in (local, cluster):
        outside = {p for p in _files(root, "results") if not p.startswith(f"{RESULTS}/")}
        assert outside == set(), outside
    assert not (local / "logs").exists()

    # --- equal artifacts: datasets and attributes except created_utc
    artifacts = _files(local, RESULTS, "*.h5")
    assert artifacts, "the test configuration produced no HDF5 artifact"
    assert _files(cluster, RESULTS, "*.h5") == artifacts
    differences = {
        name: diff
        for name in sorted(artifacts)
        if (diff := io.compare_artifacts(local / name, cluster / name))
    }
    assert differences == {}
    # and every other result file (figures, tables) exists in both
    assert _files(cluster, RESULTS) == _files(local, RESULTS)

    report = {
        "local_wall_s": round(loc.wall_s, 1),
        "slurm_wall_s": round(run.wall_s, 1),
        "slurm_jobs": {job: re.search(r"/rule_(\w+)/", log).group(1) for job, log in jobs},
        "artifacts": sorted(artifacts),
    }
    print(json.dumps(report, indent=1))
    if os.environ.get("RAILSQUEAL_SLURM_REPORT"):
        Path(os.environ["RAILSQUEAL_SLURM_REPORT"]).write_text(json.dumps(report, indent=1))
