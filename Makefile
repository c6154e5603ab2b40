# railsqueal — quick start: `make run` (pipeline) and `make test` (test suite).
# Both create .venv from the pinned lock on first use and reinstall when the lock or
# pyproject.toml changes.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PIP_VERSION := 26.3
CORES ?= 2
export PATH := $(abspath $(BIN)):$(PATH)

.PHONY: help install run dry-run test validate test-slurm lint bench clean-results

help:
	@echo "make run         build the venv if needed, then snakemake --cores $(CORES) (config/config.yaml + the default squeal map) and the report"
	@echo "make test        build the venv if needed, then the test suite (fast checks)"
	@echo "make validate    slow physics validation tests"
	@echo "make test-slurm  the workflow through a real single-node SLURM"
	@echo "make lint        ruff and snakemake --lint"

$(STAMP): requirements.lock pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q "pip==$(PIP_VERSION)"
	$(BIN)/python -m pip install -q -r requirements.lock
	$(BIN)/python -m pip install -q --no-deps --no-build-isolation -e .
	@touch $(STAMP)

install: $(STAMP)

# the paper's configuration (config/config.yaml, the Snakefile's configfile), with its default
# squeal map; a RUN_CONFIG of yours adds overlays: make run RUN_CONFIG="--configfile my.yaml"
RUN_CONFIG ?=

run: $(STAMP)
	$(BIN)/snakemake --cores $(CORES) $(RUN_CONFIG)
	$(BIN)/snakemake --report results/report.html $(RUN_CONFIG)
	@echo "railsqueal: results in results/, the report with every table and figure: results/report.html"

dry-run: $(STAMP)
	$(BIN)/snakemake --cores $(CORES) $(RUN_CONFIG) --dry-run

test: $(STAMP)
	$(BIN)/python -m pytest -m "not validate and not slurm" -q

validate: $(STAMP)
	$(BIN)/python -m pytest -m validate -q

test-slurm: $(STAMP)
	bash ci/slurm/run-tests.sh

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks workflow
	$(BIN)/snakemake --lint

clean-results:
	rm -rf results/* logs .snakemake
