# Stage `railsqueal wheelset-modes`: harmonic FE modes of the wheelset up to f_max and the
# Eulerian matrices of Eq. (2) -> <results_dir>/wheelset/modes.h5, the mode table beside the paper's
# Table 6 and mode-shape figures like Fig. 8.


rule wheelset_modes:
    output:
        artifact=result("wheelset/modes.h5"),
        figures=directory(result("figures/wheelset")),
        report=directory(result("tables/wheelset")),
    params:
        **stage_params("wheelset-modes"),
    log:
        log_file("wheelset_modes/wheelset_modes.log"),
    benchmark:
        benchmark_file("wheelset_modes")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal wheelset-modes --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--output {output.artifact} --figures {output.figures} --report {output.report} "
        "> {log} 2>&1"
