# Post-processing of the simulations (issue 12; railsqueal.analysis, docs/theory/spectra.md):
# spectra and tonal peaks of the contact forces per simulation -> <results_dir>/spectra/{sim}.h5,
# Figs. 5-7 per simulation, the paper's Tables 5-6, Figs. 8-9 and the squeal overview.
# Every table and figure is marked for `snakemake --report <results_dir>/report.html` (captions in
# workflow/report/). All serial, 1 thread.

SQUEAL_TABLES = ["table5_squeal_peaks", "table6_modes"]


rule spectrum:
    input:
        simulation=result("simulate/{sim}.h5"),
        defined=check_simulation,
    output:
        result("spectra/{sim}.h5"),
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("spectrum"),
    log:
        log_file("spectrum/{sim}.log"),
    benchmark:
        benchmark_file("spectrum_{sim}")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal spectrum --sim {wildcards.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} "
        "--threads {threads} --simulation {input.simulation} --output {output} > {log} 2>&1"


rule simulation_figures:
    input:
        simulation=result("simulate/{sim}.h5"),
        spectrum=result("spectra/{sim}.h5"),
        defined=check_simulation,
    output:
        report(
            directory(result("figures/simulations/{sim}")),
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
        log_file("simulation_figures/{sim}.log"),
    benchmark:
        benchmark_file("simulation_figures_{sim}")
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
        spectra=expand(result("spectra/{sim}.h5"), sim=config["run"]),
        wheelset=result("wheelset/modes.h5"),
    output:
        report(
            result("tables/table5_squeal_peaks.html"),
            caption="../report/table5.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 5", "format": "HTML"},
        ),
        report(
            result("tables/table5_squeal_peaks.csv"),
            caption="../report/table5.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 5", "format": "CSV"},
        ),
        result("tables/table5_squeal_peaks.md"),
        report(
            result("tables/table6_modes.html"),
            caption="../report/table6.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 6", "format": "HTML"},
        ),
        report(
            result("tables/table6_modes.csv"),
            caption="../report/table6.rst",
            category="Squeal tables (Tables 5-6)",
            labels={"table": "Table 6", "format": "CSV"},
        ),
        result("tables/table6_modes.md"),
    params:
        **stage_params("squeal-tables"),
        spectra_dir=lambda w, input: os.path.dirname(input.spectra[0]),
        tables_dir=lambda w, output: os.path.dirname(output[0]),
    log:
        log_file("squeal_tables/squeal_tables.log"),
    benchmark:
        benchmark_file("squeal_tables")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal squeal-tables --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--spectra-dir {params.spectra_dir} --wheelset {input.wheelset} "
        "--output {params.tables_dir} "
        "> {log} 2>&1"


rule squeal_figures:
    input:
        spectra=expand(result("spectra/{sim}.h5"), sim=config["run"]),
        wheelset=result("wheelset/modes.h5"),
    output:
        report(
            directory(result("figures/squeal")),
            patterns=["{figure}.png"],
            caption="../report/squeal_figures.rst",
            category="Squeal across the simulations (Figs. 8-9)",
            labels={"figure": "{figure}"},
        ),
    params:
        **stage_params("squeal-figures"),
        spectra_dir=lambda w, input: os.path.dirname(input.spectra[0]),
    log:
        log_file("squeal_figures/squeal_figures.log"),
    benchmark:
        benchmark_file("squeal_figures")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal squeal-figures --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--spectra-dir {params.spectra_dir} --wheelset {input.wheelset} --output {output} "
        "> {log} 2>&1"
