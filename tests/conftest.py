"""Shared fixtures: the repository root and the coarse test configuration."""

from __future__ import annotations

from pathlib import Path

import pytest

# before any test module imports numba: railsqueal sets NUMBA_CACHE_DIR (keyed by the package's
# sources, railsqueal/_env.py); with numba's default cache next to the sources, a cached caller
# would keep running the old code of a callee edited in another module
import railsqueal  # noqa: F401

REPO_ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = REPO_ROOT / "config" / "test.yaml"
PAPER_CONFIG = REPO_ROOT / "config" / "config.yaml"


def results_dir(config_file: Path) -> str:
    """The ``results_dir`` of a configuration file (schema default ``results``)."""
    import yaml

    return (yaml.safe_load(Path(config_file).read_text()) or {}).get("results_dir", "results")


#: Where the test configuration writes (config/test.yaml ``results_dir``), relative to the
#: workflow directory; the paper's configuration writes to ``results``.
TEST_RESULTS_DIR = results_dir(TEST_CONFIG)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def test_config() -> dict:
    from railsqueal import config

    return config.load(TEST_CONFIG)


def copy_workflow(dest: Path) -> Path:
    """The workflow files (Snakefile, rules, configs, envs) copied into ``dest``."""
    import shutil

    for name in ("Snakefile", "workflow", "config", "envs"):
        src = REPO_ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name)
        elif src.exists():
            shutil.copy2(src, dest / name)
    return dest


def run_snakemake(cwd: Path, *args: str, timeout: float = 900):
    """``snakemake --cores 2 ARGS`` in ``cwd`` with this environment's executables."""
    import os
    import subprocess
    import sys

    bindir = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{bindir}{os.pathsep}{os.environ.get('PATH', '')}")
    return subprocess.run([str(bindir / "snakemake"), "--cores", "2", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="session")
def pipeline_workdir(tmp_path_factory) -> Path:
    """One real run of the whole pipeline on config/test.yaml (shared by the pipeline and the
    time-domain tests: the modes, curving states and short simulations of I, III, III-norot).

    ``RAILSQUEAL_TEST_PIPELINE=DIR`` reuses a finished run in DIR (a copy of the workflow on
    which ``snakemake --cores 2 --configfile config/test.yaml`` has run), for quick iteration.
    """
    import os

    reuse = os.environ.get("RAILSQUEAL_TEST_PIPELINE")
    if reuse:
        return Path(reuse)
    work = copy_workflow(tmp_path_factory.mktemp("pipeline"))
    proc = run_snakemake(work, "--configfile", "config/test.yaml")
    assert proc.returncode == 0, proc.stderr[-4000:]
    return work


@pytest.fixture(scope="session")
def pipeline_results(pipeline_workdir) -> Path:
    """The results folder of the shared pipeline run (``results_dir`` of its config/test.yaml)."""
    return pipeline_workdir / results_dir(pipeline_workdir / "config" / "test.yaml")
