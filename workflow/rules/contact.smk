# Figures of the tangential contact library: the paper's Simulation I inner-wheel patch,
# steady and non-steady (adhesion/slip map and traction, like Fig. 6).


rule contact_figures:
    input:
        rules.numba_warmup.output,
    output:
        directory(result("figures/contact")),
    params:
        source_hash=rspipeline.source_hash("contact-figures"),
    log:
        log_file("contact_figures/contact_figures.log"),
    benchmark:
        benchmark_file("contact_figures")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal contact-figures --threads {threads} --output {output} > {log} 2>&1"
