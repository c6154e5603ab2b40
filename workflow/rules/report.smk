# The report marks of the earlier stages' outputs (`snakemake --report <results_dir>/report.html`):
# their rules leave their tables and figures unmarked, so `rule all` lists them again through
# these helpers, with captions in workflow/report/. (Input files marked with report() are
# collected like outputs.) Functions only, no rules.

from pathlib import Path

# captions are resolved relative to the Snakefile that uses the helpers (rule all)
REPORT = "workflow/report"


def report_figures(folder, category):
    """A figure folder of the earlier stages, marked for the report here (their rules leave it
    unmarked)."""
    return report(folder, patterns=["{figure}.png"], caption=f"{REPORT}/earlier_figures.rst",
                  category=category, labels={"figure": "{figure}"})


def report_tables(files, category):
    """Tables of the earlier stages: the CSV files of a rule's output, each with its caption
    ``{REPORT}/<tableN>.rst`` (the file name up to the first ``_``), or every CSV of a folder
    output (caption ``{REPORT}/<folder name>_tables.rst``)."""
    if isinstance(files, str):  # a folder output
        return report(files, patterns=["{table}.csv"],
                      caption=f"{REPORT}/{Path(files).name}_tables.rst", category=category,
                      labels={"table": "{table}"})
    return [report(str(f), caption=f"{REPORT}/{Path(f).stem.split('_')[0]}.rst",
                   category=category, labels={"table": Path(f).stem})
            for f in files if str(f).endswith(".csv")]
