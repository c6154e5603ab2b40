# Post-processing of the simulations (issue 12; railsqueal.analysis, docs/theory/spectra.md):
# spectra and tonal peaks of the contact forces per simulation -> results/spectra/{sim}.h5,
# Figs. 5-7 per simulation, the paper's Tables 5-6, Figs. 8-9 and the squeal overview.
# Every table and figure is marked for `snakemake --report results/report.html` (captions in
# workflow/report/). All serial, 1 thread.

SQUEAL_TABLES = ["table5_squeal_peaks", "table6_modes"]


rule spectrum:
    input:
        simulation="results/simulate/{sim}.h5",
        defined=check_simulation,
    output:
        "results/spectra/{sim}.h5",
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("spectrum"),
    log:
        "logs/spectrum/{sim}.log",
    benchmark:
        "results/benchmarks/spectrum_{sim}.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal spectrum --sim {wildcards.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} "
        "--threads {threads} --simulation {input.simulation} --output {output} > {log} 2>&1"


rule simulation_figures:
    input:
        simulation="results/simulate/{sim}.h5",
        spectrum="results/spectra/{sim}.h5",
        defined=check_simulation,
    output:
        report(
            directory("results/figures/simulations/{sim}"),
            patterns=["{figure}.png"],
            caption="../report/simulation_figures.rst",
            category="Simulations (Figs. 5-7)",
            subcategory="Simulation {sim}",
            labels={"simulation": "{sim}", "figure": "{figure}"},
        ),
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("simulation-figures"),
    log:
        "logs/simulation_figures/{sim}.log",
    benchmark:
        "results/benchmarks/simulation_figures_{sim}.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal simulation-figures --sim {wildcards.sim} "
        "--stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--simulation {input.simulation} --spectrum {input.spectrum} --output {output} "
        "> {log} 2>&1"


rule squeal_tables:
    input:
        spectra=expand("results/spectra/{sim}.h5", sim=config["run"]),
        wheelset="results/wheelset/modes.h5",
    output:
        report(
            "results/tables/table5_squeal_peaks.html",
            caption="../report/table5.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 5", "format": "HTML"},
        ),
        report(
            "results/tables/table5_squeal_peaks.csv",
            caption="../report/table5.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 5", "format": "CSV"},
        ),
        "results/tables/table5_squeal_peaks.md",
        report(
            "results/tables/table6_modes.html",
            caption="../report/table6.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 6", "format": "HTML"},
        ),
        report(
            "results/tables/table6_modes.csv",
            caption="../report/table6.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 6", "format": "CSV"},
        ),
        "results/tables/table6_modes.md",
    params:
        **stage_params("squeal-tables"),
    log:
        "logs/squeal_tables/squeal_tables.log",
    benchmark:
        "results/benchmarks/squeal_tables.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal squeal-tables --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--spectra-dir results/spectra --wheelset {input.wheelset} --output results/tables "
        "> {log} 2>&1"


rule squeal_figures:
    input:
        spectra=expand("results/spectra/{sim}.h5", sim=config["run"]),
        wheelset="results/wheelset/modes.h5",
    output:
        report(
            directory("results/figures/squeal"),
            patterns=["{figure}.png"],
            caption="../report/squeal_figures.rst",
            category="Squeal across the simulations (Figs. 8-9)",
            labels={"figure": "{figure}"},
        ),
    params:
        **stage_params("squeal-figures"),
    log:
        "logs/squeal_figures/squeal_figures.log",
    benchmark:
        "results/benchmarks/squeal_figures.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal squeal-figures --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--spectra-dir results/spectra --wheelset {input.wheelset} --output {output} "
        "> {log} 2>&1"
