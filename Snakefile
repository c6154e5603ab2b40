# railsqueal pipeline: `snakemake --cores 2` builds what exists of the paper so far.
# Thin by design: the config is validated by railsqueal.config (the same code as the CLI),
# and every rule calls `railsqueal <stage>`. One rules file per stage in workflow/rules/.
# `snakemake --report results/report.html` (after a run) collects every table and figure with
# captions saying what each shows and the paper's counterpart (workflow/report/).


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/warmup.smk"
include: "workflow/rules/geometry.smk"
include: "workflow/rules/wheelset.smk"
include: "workflow/rules/track.smk"
include: "workflow/rules/contact.smk"
include: "workflow/rules/curving.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        rules.geometry.output,
        rules.wheelset_modes.output,
        rules.rail_modes.output,
        expand(result("curving/{sim}.h5"), sim=config["run"]),
        expand(result("simulate/{sim}.h5"), sim=config["run"]),
        rules.tables.output,
        rules.contact_figures.output,
        expand(result("spectra/{sim}.h5"), sim=config["run"]),
        expand(result("figures/simulations/{sim}"), sim=config["run"]),
        rules.squeal_tables.output,
        rules.squeal_figures.output,
        expand(result("stability/{sim}.h5"), sim=config["run"]),
        report_tables(rules.stability_table.output, "Stability (issue 13)"),
        # the squeal map, when the configuration defines one
        rules.squeal_map.output if MAP_IDS else [],
        # the earlier stages' tables and figures in the report
        report_figures(result("figures/geometry"), "Contact geometry"),
        report_figures(result("figures/wheelset"), "Wheelset modes"),
        report_figures(result("figures/track"), "Rail modes"),
        report_figures(result("figures/contact"), "Tangential contact"),
        report_tables(rules.tables.output.tables, "Curving (Tables 2-4)"),
        report_figures(result("figures/curving"), "Curving (Figs. 3-4)"),
        report_tables(result("tables/wheelset"), "Wheelset modes"),
