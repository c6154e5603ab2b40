# Stage `railsqueal simulate`: the coupled time-domain simulation of one simulation id (the
# flexible rotating wheelset, both rails, Hertz + Kalker's non-steady contact) ->
# <results_dir>/simulate/{sim}.h5. One job per simulation, 1 thread. An interrupted job resumes from
# its checkpoint (<results_dir>/simulate/.{sim}.h5.checkpoint.h5) when rerun.


rule simulate:
    input:
        warmup=rules.numba_warmup.output,
        wheelset=result("wheelset/modes.h5"),
        rail=result("track/rail_modes.h5"),
        curving=result("curving/{sim}.h5"),
        defined=check_simulation,
    output:
        result("simulate/{sim}.h5"),
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("simulate"),
    log:
        log_file("simulate/{sim}.log"),
    benchmark:
        benchmark_file("simulate_{sim}")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal simulate --sim {wildcards.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} "
        "--threads {threads} --wheelset {input.wheelset} --rail {input.rail} "
        "--curving {input.curving} --output {output} > {log} 2>&1"
