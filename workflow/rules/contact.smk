# Figures of the tangential contact library: one wheel's patch of a simulation's curving state
# (F3, curvatures, creepages; the paper's Simulation I inner wheel when I is run), steady and
# non-steady (adhesion/slip map and traction, like Fig. 6), with the configured elastic
# constants, contact grid and time step.

CONTACT_FIGURES_SIM = "I" if "I" in config["run"] else config["run"][0]


rule contact_figures:
    input:
        warmup=rules.numba_warmup.output,
        curving=result(f"curving/{CONTACT_FIGURES_SIM}.h5"),
    output:
        directory(result("figures/contact")),
    params:
        sim=CONTACT_FIGURES_SIM,
        **stage_params("contact-figures", CONTACT_FIGURES_SIM),
    log:
        log_file("contact_figures/contact_figures.log"),
    benchmark:
        benchmark_file("contact_figures")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal contact-figures --sim {params.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} --curving {input.curving} "
        "--output {output} > {log} 2>&1"
