# Shared by every rules file: config validation and the params that trigger reruns.

import os
from pathlib import Path

from snakemake.exceptions import WorkflowError

from railsqueal import config as rsconfig
from railsqueal import pipeline as rspipeline

try:
    _validated = rsconfig.validate(config, source="snakemake configuration")
except rsconfig.ConfigError as _err:
    raise WorkflowError(str(_err)) from None
config.clear()
config.update(_validated)

# Every output, log and benchmark of this configuration lives under its `results_dir`
# (config/config.yaml: results/, config/test.yaml: results/test/), so that two configurations
# never overwrite, or trigger the rerun of, each other's results.
RESULTS = config["results_dir"]


def result(path):
    """``path`` under this configuration's results folder (wildcards such as {sim} kept)."""
    return f"{RESULTS}/{path}"


def log_file(path):
    """A rule's log file, ``<results_dir>/logs/<path>``."""
    return f"{RESULTS}/logs/{path}"


def benchmark_file(name):
    """A rule's benchmark file, ``<results_dir>/benchmarks/<name>.tsv``."""
    return f"{RESULTS}/benchmarks/{name}.tsv"


# conda: paths are relative to the rules file that uses them.
ENV = "../../envs/railsqueal.yaml"
SIM_IDS = [sim["id"] for sim in config["simulations"]]
# any name without a slash (but the contact table beside the curving states): an id that is
# not defined is named by check_simulation (below), not left to "No rule to produce ..."
SIM_PATTERN = r"(?!contact_table\.)[^/]+"
# the stage config subsets, one file per digest (written while the workflow is parsed)
STAGE_CONFIG_DIR = Path(".snakemake/railsqueal/stage_config")


def check_simulation(wildcards):
    """Input function of every per-simulation rule: an undefined simulation id stops the DAG
    with the valid ids (the rule itself adds no input)."""
    if wildcards.sim not in SIM_IDS:
        raise WorkflowError(
            f"simulation id {wildcards.sim!r} is not defined in the configuration; "
            f"defined: {', '.join(SIM_IDS)} (config key simulations[].id; `run` selects "
            "which of them `snakemake` builds by default)")
    return []


def _stage_config_file(stage, subset, digest):
    """The subset as canonical JSON in a file named by its digest (content-addressed, so it
    is written once and never changes; an atomic rename guards parallel parses)."""
    path = STAGE_CONFIG_DIR / f"{stage}-{digest[:16]}.json"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(rsconfig.canonical_json(subset) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    return str(path)


def stage_params(stage, sim=None):
    """What a stage receives: its config subset (with simulation ``sim``'s entry if given, as
    a JSON file named by the subset's digest), that digest and the hash of the package sources
    it depends on. A change of any of them reruns exactly this stage; the command line (and a
    rerun reason) stays short."""
    subset = rsconfig.stage_subset(config, stage, sim)
    digest = rsconfig.subset_digest(subset)
    name = stage if sim is None else f"{stage}-{sim}"
    return {
        "stage_config": _stage_config_file(name, subset, digest),
        "config_digest": digest,
        "source_hash": rspipeline.source_hash(stage),
    }


def simulation_stage_params(stage):
    """stage_params of a per-simulation stage, as functions of the {sim} wildcard."""

    def subset(wildcards):
        return rsconfig.stage_subset(config, stage, wildcards.sim)

    def config_file(wildcards):
        s = subset(wildcards)
        return _stage_config_file(f"{stage}-{wildcards.sim}", s, rsconfig.subset_digest(s))

    return {
        "stage_config": config_file,
        "config_digest": lambda wc: rsconfig.subset_digest(subset(wc)),
        "source_hash": rspipeline.source_hash(stage),
    }
