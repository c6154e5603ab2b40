# Stage `railsqueal rail-modes`: cyclic UIC60 rail on a Winkler bedding, modal basis and the
# moving-frame matrices of Eq. (24) -> <results_dir>/track/rail_modes.h5


rule rail_modes:
    output:
        artifact=result("track/rail_modes.h5"),
        figures=directory(result("figures/track")),
    params:
        **stage_params("rail-modes"),
    log:
        log_file("rail_modes/rail_modes.log"),
    benchmark:
        benchmark_file("rail_modes")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal rail-modes --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--output {output.artifact} --figures {output.figures} > {log} 2>&1"
