# Stage `railsqueal geometry`: S1002/UIC60 contact geometry ->
# <results_dir>/geometry/contact_geometry.h5


rule geometry:
    output:
        artifact=result("geometry/contact_geometry.h5"),
        figures=directory(result("figures/geometry")),
    params:
        **stage_params("geometry"),
    log:
        log_file("geometry/geometry.log"),
    benchmark:
        benchmark_file("geometry")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal geometry --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--output {output.artifact} --figures {output.figures} > {log} 2>&1"
