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
        result("curving/contact_table.h5"),
    params:
        **stage_params("curving-table"),
    log:
        log_file("curving_table/curving_table.log"),
    benchmark:
        benchmark_file("curving_table")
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
        result("curving/{sim}.h5"),
    wildcard_constraints:
        sim=SIM_PATTERN,
    params:
        **simulation_stage_params("curving"),
    log:
        log_file("curving/{sim}.log"),
    benchmark:
        benchmark_file("curving_{sim}")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal curving --sim {wildcards.sim} --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} "
        "--threads {threads} --table {input.table} --output {output} > {log} 2>&1"


rule tables:
    input:
        expand(result("curving/{sim}.h5"), sim=config["run"]),
    output:
        tables=expand(result("tables/{table}.{ext}"), table=CURVING_TABLES, ext=("csv", "md")),
        figures=directory(result("figures/curving")),
    params:
        **stage_params("tables"),
        curving_dir=lambda w, input: os.path.dirname(input[0]),
        tables_dir=lambda w, output: os.path.dirname(output.tables[0]),
    log:
        log_file("tables/tables.log"),
    benchmark:
        benchmark_file("tables")
    threads: 1
    conda:
        ENV
    shell:
        "railsqueal tables --stage-config-file {params.stage_config} "
        "--config-digest {params.config_digest} --curving-dir {params.curving_dir} "
        "--output {params.tables_dir} --figures {output.figures} > {log} 2>&1"
