"""The README's troubleshooting section (issue 14, item 7): what to do after an interrupted run,
the locked-directory message as the installed Snakemake words it, and where the logs are."""

from __future__ import annotations

import re
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def _troubleshooting() -> str:
    text = (REPO_ROOT / "README.md").read_text()
    start = text.index("\n## Troubleshooting\n")
    end = text.index("\n## ", start + 5)
    return text[start:end]


def _words(text: str) -> str:
    return " ".join(text.split())


def test_readme_explains_the_lock_and_unlock():
    from snakemake.exceptions import LockException

    section = _troubleshooting()
    assert "snakemake --unlock" in section and "--rerun-incomplete" in section
    # the quoted message is the one this Snakemake prints (but the folder)
    message = str(LockException()).replace(str(Path.cwd()), "/path/to/railsqueal")
    assert _words(message) in _words(section)


def test_readme_log_locations_match_the_rules():
    section = _troubleshooting()
    assert "logs/<rule>/<rule>.log" in section and "logs/<rule>/<S>.log" in section
    assert "configuration validation" in section  # resource refusals: pointer to validation
    rules = {}
    for path in sorted((REPO_ROOT / "workflow/rules").glob("*.smk")):
        for name, body in re.findall(r"^rule (\w+):\n((?:    .*\n|\n)*)", path.read_text(), re.M):
            # log_file("<rule>/<name>.log"): <results_dir>/logs/<rule>/<name>.log
            log = re.search(r"log:\n\s+log_file\(\"([^\"]+)\"\)", body)
            if log:
                rules[name] = log.group(1)
    assert len(rules) >= 12
    for name, log in rules.items():
        assert re.fullmatch(rf"{name}/({name}|\{{sim\}})\.log", log), (name, log)
