# One compile of the numba kernels before the fan-out: every compute rule that runs numba
# kernels depends on this rule, so parallel jobs load the shared cache (DESIGN.md §2).


rule numba_warmup:
    output:
        result("warmup/numba.txt"),
    params:
        source_hash=rspipeline.source_hash("warmup"),
    log:
        log_file("numba_warmup/numba_warmup.log"),
    benchmark:
        benchmark_file("numba_warmup")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal warmup --threads {threads} --output {output} > {log} 2>&1"
