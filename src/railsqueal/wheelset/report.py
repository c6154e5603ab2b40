"""Wheelset mode table and the comparison with the paper's Table 6 (issue 4).

Pure functions over the ``wheelset-modes`` datasets — either the stage's raw output
``{name: (array, units, description)}`` (:func:`railsqueal.wheelset.stage.compute`) or
``{name: array}`` as read back from ``modes.h5`` (``railsqueal.io.read_artifact(...).datasets``).

* :func:`mode_table`: every computed mode (all lie below the stage's f_max) with its label
  (n, m, a/r/t, dominating part) — the classification of the paper's Table 6 (Giner-Navarro
  et al. 2018, §5.3: n nodal diameters, m nodal circles, axial/radial), computed by
  :func:`railsqueal.wheelset.modes.label_modes`: a/r/t is the out-of-plane (axial) or in-plane
  (radial, circumferential) family, decided by the rigid-section translation of the rim, or by
  the web's motion when the rim section essentially rotates (one-nodal-circle axial modes).
* :func:`table6_comparison`: each row of the paper's Table 6 beside our nearest mode *of the
  same label*.  Nothing is tuned: the column ``note`` states our value, the paper's value and
  the difference.
* :func:`write_report`: both as CSV and one Markdown file, written atomically.

The paper's frequency of a row is its bracketed mode frequency (``mode_frequency_Hz``, the
non-bold entries) where given, else the squeal frequency (bold entries: "frequencies in bold
correspond exactly to wheelset modes", Table 6 caption).
"""

from __future__ import annotations

import csv
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["mode_table", "table6_comparison", "write_report", "parse_paper_label",
           "paper_table6", "MODE_TOLERANCE_PERCENT", "TABLE6_COMPARISON_SPEC"]

#: Tolerance of the flag of the Table 6 comparison: |ours − paper| / paper, %.
MODE_TOLERANCE_PERCENT = 5.0

_LABEL_RE = re.compile(
    r"^\s*(?P<dir>axial|radial|torsional|tangential)?\s*"
    r"(?:\(\s*(?P<n>\d+)\s*,\s*(?P<m>\d+)\s*,\s*(?P<d2>[art])\s*\))?\s*"
    r"(?P<part>wheel|axle|disc|combined)\s*(?:mode)?\s*$", re.IGNORECASE)
_DIR = {"axial": "a", "radial": "r", "torsional": "t", "tangential": "t"}


def parse_paper_label(label: str) -> dict:
    """Parse a Table 6 label: ``"axial (2,0,a) wheel"`` -> ``{n: 2, m: 0, direction: 'a',
    part: 'wheel'}``; ``"radial axle"`` -> n = m = None, direction 'r', part 'axle';
    ``"combined"`` -> part 'combined', direction None.  ValueError for anything else."""
    if not isinstance(label, str):
        raise ValueError(f"label: value {label!r}; expected a Table 6 mode label string")
    mt = _LABEL_RE.match(label)
    if mt is None:
        raise ValueError(f"label: value {label!r}; expected e.g. 'axial (2,0,a) wheel', "
                         "'radial axle' or 'combined'")
    word = mt["dir"].lower() if mt["dir"] else None
    d2 = mt["d2"].lower() if mt["d2"] else None
    if word and d2 and _DIR[word] != d2:
        raise ValueError(f"label: value {label!r}; the word {word!r} contradicts {d2!r}")
    part = mt["part"].lower()
    if part == "combined" and (word or mt["n"]):
        raise ValueError(f"label: value {label!r}; 'combined' takes no direction or (n,m)")
    return {"n": int(mt["n"]) if mt["n"] else None, "m": int(mt["m"]) if mt["m"] else None,
            "direction": d2 or (_DIR[word] if word else None), "part": part}


def paper_table6() -> pd.DataFrame:
    """The paper's Table 6 from the package data (``paper_table6_modes.csv``).

    Read with :mod:`csv` and the label re-joined: the shipped file leaves the labels with
    commas, e.g. ``axial (2,0,a) wheel``, unquoted, which ``pandas.read_csv`` (and so
    ``railsqueal.data.paper_table(6)``) splits into extra columns.  The first three and the
    last field of a row are fixed, everything between them is the label.
    """
    from railsqueal.data import data_path

    with open(data_path("paper_table6_modes.csv"), newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], [r for r in rows[1:] if r]
    if head != ["squeal_frequency_Hz", "mode_frequency_Hz", "exact_mode", "mode",
                "simulations"]:
        raise ValueError(f"paper_table6_modes.csv: header {head!r}; expected squeal_frequency_"
                         "Hz, mode_frequency_Hz, exact_mode, mode, simulations")
    recs = []
    for r in body:
        if len(r) < 5:
            raise ValueError(f"paper_table6_modes.csv: row {r!r} has fewer than 5 fields")
        recs.append({"squeal_frequency_Hz": float(r[0]),
                     "mode_frequency_Hz": float(r[1]) if r[1].strip() else np.nan,
                     "exact_mode": r[2].strip(), "mode": ",".join(r[3:-1]).strip(),
                     "simulations": r[-1].strip()})
    return pd.DataFrame.from_records(recs)


# ----------------------------------------------------------------------------- datasets
def _get(datasets, name: str, default=None):
    src = datasets.datasets if hasattr(datasets, "datasets") else datasets
    if name not in src:
        if default is not None:
            return default
        raise ValueError(f"datasets: no {name!r}; expected the wheelset-modes stage output "
                         f"(has {', '.join(sorted(src))})")
    v = src[name]
    if isinstance(v, tuple):
        v = v[0]
    a = np.asarray(v)
    if a.dtype.kind in ("S", "O"):
        a = np.array([x.decode() if isinstance(x, bytes) else str(x) for x in a.ravel()],
                     dtype=object).reshape(a.shape)
    return a


def _label(n, m, d, part) -> str:
    return f"({int(n)},{int(m)},{d}) {part}"


def mode_table(datasets) -> pd.DataFrame:
    """One row per computed mode (cos and sin partners both listed, rigid-body modes flagged):
    mode, frequency_hz, n, kind (cos/sin), partner, rigid, m, direction (a/r/t family),
    part, part_direction (motion of the dominating part), label and the kinetic-energy shares
    of axle, wheels and discs."""
    f = _get(datasets, "frequency_hz").astype(float)
    n = _get(datasets, "order_n").astype(int)
    kind = _get(datasets, "kind").astype(int)
    m = _get(datasets, "label_m").astype(int)
    d = _get(datasets, "label_direction")
    part = _get(datasets, "label_part")
    pdir = _get(datasets, "label_part_direction", default=d)
    rigid = _get(datasets, "rigid").astype(bool)
    partner = _get(datasets, "partner").astype(int)
    ef = _get(datasets, "energy_fraction").astype(float)
    df = pd.DataFrame({
        "mode": np.arange(f.size), "frequency_hz": f, "n": n,
        "kind": np.where(n == 0, np.where(kind == 0, "c (r/a)", "s (torsion)"),
                         np.where(kind == 0, "cos", "sin")),
        "partner": partner, "rigid": rigid, "m": m, "direction": d.astype(str),
        "part": part.astype(str), "part_direction": pdir.astype(str),
        "label": [("rigid" if r else _label(*x)) for r, x in zip(rigid, zip(n, m, d, part,
                                                                           strict=True),
                                                               strict=True)],
        "energy_axle": ef[:, 0], "energy_wheels": ef[:, 1], "energy_discs": ef[:, 2]})
    return df


def table6_comparison(datasets) -> pd.DataFrame:
    """The paper's Table 6 beside our nearest mode of the same label.

    Matching: rows with (n, m, a/r) match modes of that n, m, direction and part; "axial
    axle" / "radial axle" match axle-dominated modes by the direction of the axle's own motion
    (``part_direction``); "combined" matches any 'combined' mode.  Among the matching elastic
    modes (one per cos/sin pair) the one nearest in frequency to the paper's is taken.
    """
    tab = mode_table(datasets)
    el = tab[(~tab["rigid"]) & ((tab["n"] == 0) | (tab["kind"] == "cos"))]
    f_top = float(tab["frequency_hz"].max())
    paper = paper_table6()
    rows = []
    for _, pr in paper.iterrows():
        lab = parse_paper_label(pr["mode"])
        f_p = (float(pr["mode_frequency_Hz"]) if np.isfinite(pr["mode_frequency_Hz"])
               else float(pr["squeal_frequency_Hz"]))
        sel = el["part"] == lab["part"]
        if lab["n"] is not None:
            sel &= (el["n"] == lab["n"]) & (el["m"] == lab["m"]) & (el["direction"]
                                                                     == lab["direction"])
            want = f"({lab['n']},{lab['m']},{lab['direction']}) {lab['part']}"
        elif lab["direction"] is not None:
            sel &= el["part_direction"] == lab["direction"]
            want = f"{lab['part']} with {lab['direction']}-motion of the {lab['part']}"
        else:
            want = lab["part"]
        cand = el[sel]
        rec = {"squeal_frequency_hz": float(pr["squeal_frequency_Hz"]),
               "paper_mode_frequency_hz": f_p, "exact_mode": pr["exact_mode"],
               "paper_mode": pr["mode"], "simulations": pr["simulations"],
               "n": lab["n"], "m": lab["m"], "direction": lab["direction"],
               "part": lab["part"], "candidates": int(len(cand))}
        if len(cand) == 0:
            rec.update({"our_mode": -1, "our_label": "", "our_frequency_hz": np.nan,
                        "difference_hz": np.nan, "difference_percent": np.nan, "flag": "",
                        "note": f"no mode '{want}' among our {len(tab)} modes "
                                f"(highest {f_top:.0f} Hz); paper {f_p:.0f} Hz"})
        else:
            j = int(np.argmin(np.abs(cand["frequency_hz"].to_numpy() - f_p)))
            c = cand.iloc[j]
            f_o = float(c["frequency_hz"])
            dp = 100.0 * (f_o - f_p) / f_p
            lab_o = c["label"] + (f" ({c['part_direction']}-motion)"
                                  if lab["n"] is None else "")
            rec.update({"our_mode": int(c["mode"]), "our_label": lab_o,
                        "our_frequency_hz": f_o, "difference_hz": f_o - f_p,
                        "difference_percent": dp,
                        "flag": "BEYOND" if abs(dp) > MODE_TOLERANCE_PERCENT else "within",
                        "note": f"ours {f_o:.0f} Hz vs paper {f_p:.0f} Hz: {dp:+.1f} % "
                                f"(nearest of {len(cand)} '{want}' modes)"})
        rows.append(rec)
    return pd.DataFrame.from_records(rows)


# ----------------------------------------------------------------------------- output
def _spec():
    from railsqueal import _tables as tf

    return tf.TableSpec(
        title="Table 6 modes — our wheelset modes of the labels of the paper's Table 6",
        caption=("Each row of the paper's Table 6 (Giner-Navarro et al. 2018) beside our "
                 "nearest mode of the same label. Paper frequency: the bracketed mode "
                 "frequency where given, else the (bold, exact) squeal frequency. Nothing "
                 "tuned."),
        tolerance=(f"a row is flagged BEYOND when |ours − paper| exceeds "
                   f"{MODE_TOLERANCE_PERCENT:g} % of the paper's frequency, within when not; "
                   "empty: no mode of ours with the label."),
        columns={
            "squeal_frequency_hz": tf.Column("paper: squeal frequency [Hz]"),
            "paper_mode_frequency_hz": tf.Column("paper: mode frequency [Hz]"),
            "exact_mode": tf.Column("paper: exact mode (bold in the paper)"),
            "paper_mode": tf.Column("paper: mode"),
            "simulations": tf.Column("paper: simulations"),
            "n": tf.Column("label: nodal diameters n [1]"),
            "m": tf.Column("label: nodal circles m [1]"),
            "direction": tf.Column("label: direction (a/r/t)"),
            "part": tf.Column("label: part"),
            "candidates": tf.Column("our modes with the label [1]"),
            "our_mode": tf.Column("ours: mode index"),
            "our_label": tf.Column("ours: label"),
            "our_frequency_hz": tf.Column("ours: mode frequency [Hz]"),
            "difference_hz": tf.Column("ours − paper [Hz, signed]"),
            "difference_percent": tf.Column(tf.RELATIVE_DIFFERENCE),
            "flag": tf.Column(f"flag (tolerance {MODE_TOLERANCE_PERCENT:g} %)"),
            "note": tf.Column("note"),
        })


#: Title, caption, tolerance and headers of ``table6_comparison``.
TABLE6_COMPARISON_SPEC = _spec()



def _fmt(v) -> str:
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return ""
        return f"{v:.1f}" if abs(v) >= 1 or v == 0 else f"{v:.3f}"
    if v is None:
        return ""
    return str(v).replace("|", "\\|")


def _markdown(df: pd.DataFrame) -> str:
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    for rec in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in rec) + " |")
    return "\n".join(lines) + "\n"


def write_report(datasets, out_dir: Path) -> list[Path]:
    """Write ``modes.csv``, ``table6_comparison.csv`` and ``modes.md`` (both tables) into
    ``out_dir`` (created); each file goes to a temporary beside it and is renamed."""
    if not isinstance(datasets, Mapping) and not hasattr(datasets, "datasets"):
        raise ValueError(f"datasets: value of type {type(datasets).__name__}; expected the "
                         "wheelset-modes datasets mapping")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    tab = mode_table(datasets)
    cmp_ = table6_comparison(datasets)
    from railsqueal._tables import atomic_write_text, display_frame, render

    spec = TABLE6_COMPARISON_SPEC
    paths = [atomic_write_text(out_dir / "modes.csv", tab.to_csv(index=False)),
             atomic_write_text(out_dir / "table6_comparison.csv", render(cmp_, spec)["csv"])]
    short = display_frame(cmp_[["squeal_frequency_hz", "paper_mode_frequency_hz", "paper_mode",
                                "simulations", "our_label", "our_frequency_hz",
                                "difference_percent", "flag", "note"]], spec)
    md = ("# Wheelset modes\n\n"
          f"{len(tab)} modes (cos/sin partners listed separately; {int(tab['rigid'].sum())} "
          "rigid-body modes). Labels (n, m, a/r/t): n nodal diameters, m nodal circles on the "
          "web, a/r/t the axial (out-of-plane) / radial / circumferential (in-plane) family "
          "from the rigid-section translation of the rim (the web's motion when the rim "
          "section mainly rotates); part from the kinetic-energy shares "
          "('combined' when none exceeds 60 %); part_direction is the motion of the "
          "dominating part itself.\n\n"
          f"## {spec.title}\n\n{spec.caption}\n\n**Tolerance.** {spec.tolerance}\n\n"
          + _markdown(short)
          + "\n## All modes\n\n"
          + _markdown(tab[["mode", "frequency_hz", "n", "kind", "m", "direction", "part",
                           "part_direction", "label"]]))
    paths.append(atomic_write_text(out_dir / "modes.md", md))
    return paths
