# Stage `railsqueal rail-modes`: cyclic UIC60 rail on a Winkler bedding, modal basis and the
# moving-frame matrices of Eq. (24) -> results/track/rail_modes.h5


rule rail_modes:
    output:
        artifact="results/track/rail_modes.h5",
        figures=directory("results/figures/track"),
    params:
        **stage_params("rail-modes"),
    log:
        "logs/rail_modes/rail_modes.log",
    benchmark:
        "results/benchmarks/rail_modes.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal rail-modes --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--output {output.artifact} --figures {output.figures} > {log} 2>&1"
