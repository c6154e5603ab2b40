"""How a comparison table reads: a sentence title, a header that says what each column is
(units in brackets, the difference column's formula), the stated tolerance and the flags of
the rows beyond it (issue 14, item 10).

The table builders (:mod:`railsqueal.analysis.tables`, :mod:`railsqueal.analysis.squeal_tables`,
:mod:`railsqueal.wheelset.report`) return DataFrames with short machine names (their API, used
by the figures and the tests); a :class:`TableSpec` maps every one of those names to the header
a reader sees, and :func:`write_table` writes the CSV (with those headers), Markdown and HTML.
A frame column without a header is an error, so no column reaches a reader unexplained.
"""

from __future__ import annotations

import html
import math
import os
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["Column", "TableSpec", "RELATIVE_DIFFERENCE", "BEYOND", "WITHIN", "flag",
           "relative_difference", "display_frame", "render", "write_table"]

#: The header of every signed relative difference column.
RELATIVE_DIFFERENCE = "(ours − paper)/|paper| [%, signed]"
#: Values of a flag column.
BEYOND, WITHIN = "BEYOND", "within"
#: Provenance columns a writer may append to any table (shown under their own names).
PROVENANCE_COLUMNS = ("input_content_digest", "config_digest", "git_commit")


@dataclass(frozen=True)
class Column:
    """``header``: what the reader sees (unit in brackets); ``definition``: one sentence listed
    under the table (empty: the header says it all)."""

    header: str
    definition: str = ""


@dataclass(frozen=True)
class TableSpec:
    """A table's sentence ``title`` ("Table 3 — Simulation I: ..."), its ``caption`` (what is
    compared, conventions), the ``tolerance`` sentence (what the flag columns test) and the
    ``columns`` (machine name -> :class:`Column`, in the order shown)."""

    title: str
    caption: str
    tolerance: str
    columns: Mapping[str, Column] = field(default_factory=dict)


def relative_difference(ours: float, paper: float) -> float:
    """100 (ours − paper)/|paper|, %; NaN without a (non-zero, finite) paper value."""
    if not (np.isfinite(paper) and np.isfinite(ours)) or paper == 0.0:
        return float("nan")
    return 100.0 * (ours - paper) / abs(paper)


def flag(difference: float, tolerance: float) -> str:
    """:data:`BEYOND` when ``|difference| > tolerance``, :data:`WITHIN` when not, '' when either
    is undefined (no paper value)."""
    if not (np.isfinite(difference) and np.isfinite(tolerance)):
        return ""
    return BEYOND if abs(difference) > tolerance else WITHIN


def display_frame(frame: pd.DataFrame, spec: TableSpec) -> pd.DataFrame:
    """``frame`` with the spec's columns, in the spec's order, under their headers."""
    missing = [c for c in frame.columns if c not in spec.columns and c not in
               PROVENANCE_COLUMNS]
    if missing:
        raise ValueError(f"table {spec.title!r}: columns {missing} have no header")
    cols = [c for c in spec.columns if c in frame.columns]
    prov = [c for c in PROVENANCE_COLUMNS if c in frame.columns and c not in spec.columns]
    headers = [spec.columns[c].header for c in cols] + prov
    cols += prov
    if len(set(headers)) != len(headers):
        raise ValueError(f"table {spec.title!r}: headers {headers} are not unique")
    out = frame[cols].copy()
    out.columns = headers
    return out


def _cell(v) -> str:
    if v is None or v is pd.NA:
        return ""
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            return ""
        return f"{v:.0f}" if abs(v) >= 1e3 else f"{v:.4g}"
    return str(v)


def _definitions(frame: pd.DataFrame, spec: TableSpec) -> list[tuple[str, str]]:
    return [(spec.columns[c].header, spec.columns[c].definition) for c in spec.columns
            if c in frame.columns and spec.columns[c].definition]


def provenance_markdown(provenance: Mapping[str, str] | None) -> list[str]:
    """The Markdown lines listing ``provenance`` under a table's caption (none if empty)."""
    prov = dict(provenance or {})
    return ["Provenance:", ""] + [f"- `{k}`: {v}" for k, v in prov.items()] + [""] if prov else []


def render(frame: pd.DataFrame, spec: TableSpec,
           provenance: Mapping[str, str] | None = None) -> dict[str, str]:
    """``{"csv": ..., "md": ..., "html": ...}`` of the table (see the module docstring);
    ``provenance`` (name -> value) is listed under the caption of the Markdown and HTML."""
    shown = display_frame(frame, spec)
    csv = shown.to_csv(index=False, float_format="%.6g")
    rows = [[_cell(v) for v in rec] for rec in shown.itertuples(index=False)]

    def md_escape(text: str) -> str:
        return str(text).replace("|", "\\|")

    prov = dict(provenance or {})
    md = [f"# {spec.title}", "", spec.caption, ""] + provenance_markdown(prov)
    md += [f"**Tolerance.** {spec.tolerance}", "",
          "| " + " | ".join(md_escape(h) for h in shown.columns) + " |",
          "|" + "---|" * len(shown.columns)]
    md += ["| " + " | ".join(md_escape(v) for v in r) + " |" for r in rows]
    defs = _definitions(frame, spec)
    if defs:
        md += ["", "**Columns.**", ""] + [f"* {md_escape(h)}: {d}" for h, d in defs]
    esc = html.escape
    body = "".join("<tr>" + "".join(f"<td>{esc(v)}</td>" for v in r) + "</tr>" for r in rows)
    dl = "".join(f"<li><b>{esc(h)}</b>: {esc(d)}</li>" for h, d in defs)
    page = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">"
            f"<title>{esc(spec.title)}</title><style>body{{font-family:sans-serif;"
            "font-size:13px}} table{border-collapse:collapse} td,th{border:1px solid #bbb;"
            "padding:2px 6px;text-align:left}</style></head><body>"
            f"<h3>{esc(spec.title)}</h3><p>{esc(spec.caption)}</p>"
            + ("<p>Provenance:</p><ul>" + "".join(f"<li><code>{esc(k)}</code>: {esc(str(v))}"
                                                  "</li>" for k, v in prov.items()) + "</ul>"
               if prov else "")
            + f"<p><b>Tolerance.</b> {esc(spec.tolerance)}</p><table><thead><tr>"
            + "".join(f"<th>{esc(h)}</th>" for h in shown.columns)
            + f"</tr></thead><tbody>{body}</tbody></table>"
            + (f"<p><b>Columns.</b></p><ul>{dl}</ul>" if dl else "") + "</body></html>\n")
    return {"csv": csv, "md": "\n".join(md) + "\n", "html": page}


def atomic_write_text(path: Path, text: str) -> Path:
    """``text`` to ``path`` through a temporary beside it (fsynced), renamed."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def with_provenance_columns(frame: pd.DataFrame, provenance: Mapping[str, str] | None,
                            row_inputs: Mapping[str, str] | None = None,
                            single: str | None = None) -> pd.DataFrame:
    """``frame`` with the provenance columns of the CSV: ``input_content_digest`` per row from
    ``row_inputs`` (simulation id -> content digest of the artifact the row was made from; a
    table without a ``simulation`` column takes ``row_inputs[single]``), and the provenance's
    ``config_digest`` and ``git_commit`` on every row (one rectangular table any reader loads).
    """
    table = frame.copy()
    if row_inputs:
        if "simulation" in table.columns:
            table["input_content_digest"] = [row_inputs.get(str(s), "")
                                             for s in table["simulation"]]
        elif single is not None and single in row_inputs:
            table["input_content_digest"] = row_inputs[single]
    for key in ("config_digest", "git_commit"):
        if key in (provenance or {}):
            table[key] = provenance[key]
    return table


def write_table(frame: pd.DataFrame, spec: TableSpec, out_dir: str | Path, name: str,
                formats: Sequence[str] = ("csv", "md"),
                provenance: Mapping[str, str] | None = None) -> list[Path]:
    """``{name}.{fmt}`` for each of ``formats`` (csv, md, html) into ``out_dir`` (created),
    each written to a temporary beside it and renamed."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    text = render(frame, spec, provenance)
    return [atomic_write_text(out_dir / f"{name}.{fmt}", text[fmt]) for fmt in formats]
