# Stage `railsqueal geometry`: S1002/UIC60 contact geometry -> results/geometry/contact_geometry.h5


rule geometry:
    output:
        artifact="results/geometry/contact_geometry.h5",
        figures=directory("results/figures/geometry"),
    params:
        **stage_params("geometry"),
    log:
        "logs/geometry/geometry.log",
    benchmark:
        "results/benchmarks/geometry.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal geometry --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--output {output.artifact} --figures {output.figures} > {log} 2>&1"
