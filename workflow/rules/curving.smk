# Stage `railsqueal curving`: quasi-static curving of the vehicle for each simulation.
# One contact table (elastic or rigid contact over yaw x shift) is built once, in parallel over
# the yaw rows, and read by every simulation.

# Tables 3 and 4 describe Simulation I; they exist when it is run.
CURVING_TABLES = ["table2_contact_creepage"] + (
    ["table3_sim1_wheelset", "table4_sim1_wheels"] if "I" in config["run"] else []
)


rule curving_table:
    input:
        rules.numba_warmup.output,
    output:
        "results/curving/contact_table.h5",
    params:
        **stage_params("curving-table"),
    log:
        "logs/curving_table/curving_table.log",
    benchmark:
        "results/benchmarks/curving_table.tsv"
    threads: 2
    conda:
        ENV
    shell:
        "railsqueal curving-table --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --threads {threads} "
        "--output {output} > {log} 2>&1"


rule curving:
    input:
        warmup=rules.numba_warmup.output,
        table=rules.curving_table.output,
        defined=check_simulation,
    output:
        "results/curving/{sim}.h5",
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("curving"),
    log:
        "logs/curving/{sim}.log",
    benchmark:
        "results/benchmarks/curving_{sim}.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal curving --sim {wildcards.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} "
        "--threads {threads} --table {input.table} --output {output} > {log} 2>&1"


rule tables:
    input:
        expand("results/curving/{sim}.h5", sim=config["run"]),
    output:
        expand("results/tables/{table}.{ext}", table=CURVING_TABLES, ext=("csv", "md")),
    params:
        **stage_params("tables"),
    log:
        "logs/tables/tables.log",
    benchmark:
        "results/benchmarks/tables.tsv"
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal tables --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --curving-dir results/curving "
        "--output results/tables > {log} 2>&1"
