# Stage `railsqueal stability`: the closed-loop eigenvalues of the time-domain model of one
# simulation id, linearised about its own start state (the wheelset, both rails, Hertz tangent
# and the linearised discrete non-steady contact step) -> <results_dir>/stability/{sim}.h5; and
# `railsqueal stability-table`: all simulations of `run` beside the time-domain main peaks and
# the paper's Table 5 -> <results_dir>/tables/stability.{csv,md} (issue 13).


rule stability:
    input:
        warmup=rules.numba_warmup.output,
        wheelset=result("wheelset/modes.h5"),
        rail=result("track/rail_modes.h5"),
        curving=result("curving/{sim}.h5"),
        defined=check_simulation,
    output:
        result("stability/{sim}.h5"),
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("stability"),
    log:
        log_file("stability/{sim}.log"),
    benchmark:
        benchmark_file("stability_{sim}")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal stability --sim {wildcards.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} "
        "--threads {threads} --wheelset {input.wheelset} --rail {input.rail} "
        "--curving {input.curving} --output {output} > {log} 2>&1"


rule stability_table:
    input:
        stability=expand(result("stability/{sim}.h5"), sim=config["run"]),
        spectra=expand(result("spectra/{sim}.h5"), sim=config["run"]),
    output:
        csv=result("tables/stability.csv"),
        md=result("tables/stability.md"),
    params:
        **stage_params("stability-table"),
        stability_dir=lambda w, input: os.path.dirname(input.stability[0]),
        spectra_dir=lambda w, input: os.path.dirname(input.spectra[0]),
        tables_dir=lambda w, output: os.path.dirname(output.csv),
    log:
        log_file("stability_table/stability_table.log"),
    benchmark:
        benchmark_file("stability_table")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal stability-table --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--stability-dir {params.stability_dir} --spectra-dir {params.spectra_dir} "
        "--output {params.tables_dir} > {log} 2>&1"


# The squeal map (config `squeal_map`): every point a simulation id of its own (curving, then
# stability; no time domain) -> <results_dir>/maps/squeal_map.{csv,png,pdf}.
MAP_IDS = rsconfig.squeal_map_ids(config)


rule squeal_map:
    input:
        stability=expand(result("stability/{sim}.h5"), sim=MAP_IDS),
    output:
        directory(result("maps")),
    params:
        **stage_params("squeal-map"),
        stability_dir=lambda w, input: os.path.dirname(input.stability[0]),
    log:
        log_file("squeal_map/squeal_map.log"),
    benchmark:
        benchmark_file("squeal_map")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal squeal-map --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--stability-dir {params.stability_dir} --output {output} > {log} 2>&1"
