# Shared by every rules file: config validation and the params that trigger reruns.

import shlex

from snakemake.exceptions import WorkflowError

from railsqueal import config as rsconfig
from railsqueal import pipeline as rspipeline

try:
    _validated = rsconfig.validate(config, source="snakemake configuration")
except rsconfig.ConfigError as _err:
    raise WorkflowError(str(_err)) from None
config.clear()
config.update(_validated)

# conda: paths are relative to the rules file that uses them.
ENV = "../../envs/railsqueal.yaml"
SIM_PATTERN = "|".join(sim["id"] for sim in config["simulations"])


def stage_params(stage, sim=None):
    """What a stage receives: its config subset (as JSON; with simulation ``sim``'s entry if
    given), that subset's digest and the hash of the package sources it depends on. A change
    of any of them reruns exactly this stage."""
    subset = rsconfig.stage_subset(config, stage, sim)
    return {
        "stage_config": shlex.quote(rsconfig.canonical_json(subset)),
        "config_digest": rsconfig.subset_digest(subset),
        "source_hash": rspipeline.source_hash(stage),
    }


def simulation_stage_params(stage):
    """stage_params of a per-simulation stage, as functions of the {sim} wildcard."""

    def subset(wildcards):
        return rsconfig.stage_subset(config, stage, wildcards.sim)

    return {
        "stage_config": lambda wc: shlex.quote(rsconfig.canonical_json(subset(wc))),
        "config_digest": lambda wc: rsconfig.subset_digest(subset(wc)),
        "source_hash": rspipeline.source_hash(stage),
    }

