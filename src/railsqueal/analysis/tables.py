"""The paper's Tables 2–4 regenerated from our quasi-static curving states, ours beside the paper's.

Our quantities are mapped to the paper's columns with the conventions of ``docs/conventions.md``
(frames and signs; the paper's creepages are magnitudes, its Table 4 yaw is minus the angle of
attack of Table 3, its Table 4 creep forces are those on the rail in each rail's frame with the
lateral axis to the field side, and its "vertical creep force" is the vertical component, not
the normal force). Values prescribed from the paper (``curving.prescribed_simulations``) are
marked ``prescribed``, never ``computed``.

Every row has its unit and a description, the signed relative difference
(ours − paper)/|paper| and a flag: ``BEYOND`` when |ours − paper| exceeds the stated tolerance,
the larger of :data:`TOLERANCE_PERCENT` of |paper| and half a unit of the last digit the paper
prints (its rounding), ``within`` otherwise (:data:`SPECS` gives each table's title, headers
and tolerance sentence; :mod:`railsqueal._tables` writes them).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from railsqueal import _tables as tf
from railsqueal.data import data_path, paper_table

SIDES = ("inner", "outer")
_SGN = {"inner": 1.0, "outer": -1.0}
#: Relative tolerance of the flags of Tables 2–4, % of |paper| (or the paper's rounding, if
#: larger).
TOLERANCE_PERCENT = 5.0
#: Absolute tolerances (in the table's unit) that replace the relative one where 5 % of the
#: value says nothing: a rolling radius within 5 % (23 mm) would hide any contact position.
ABSOLUTE_TOLERANCE = {"rolling_radius": 0.5}
_TOLERANCE = (f"a row is flagged BEYOND when |ours − paper| exceeds the larger of "
              f"{TOLERANCE_PERCENT:g} % of |paper| and half a unit of the last digit the paper "
              "prints (its rounding), else within; empty: no paper value.")
_TOLERANCE4 = (_TOLERANCE + " Absolute tolerances instead: "
               + ", ".join(f"{k} ±{v:g}" for k, v in ABSOLUTE_TOLERANCE.items()) + " mm.")

#: (description, unit) of every quantity of Tables 2–4 (conventions: docs/conventions.md).
QUANTITIES = {
    "dy_contact_inner_wheel_mm": ("contact on the inner wheel from its taping line "
                                  "(+ towards the field side), Δy^w_inn", "mm"),
    "dy_contact_outer_wheel_mm": ("contact on the outer wheel from its taping line "
                                  "(+ towards the flange), Δy^w_out", "mm"),
    "lateral_creepage_inner": ("lateral creepage of the inner wheel, |ξ2|", "1"),
    "lateral_creepage_outer": ("lateral creepage of the outer wheel, |ξ2|", "1"),
    "lateral_displacement": ("lateral displacement y of the wheelset (+ towards the curve "
                             "centre)", "mm"),
    "vertical_displacement": ("vertical displacement z of the axle centre", "mm"),
    "angle_of_attack": ("angle of attack ψ (yaw about +Z)", "deg"),
    "longitudinal_force": ("force from the carbody on the wheelset along X", "N"),
    "lateral_force": ("force from the carbody on the wheelset along Y", "N"),
    "vertical_force": ("force from the carbody on the wheelset along Z", "N"),
    "rail_lateral_contact_shift": ("contact on the rail from its centre line, Δy^r "
                                   "(+ towards the field side)", "mm"),
    "rolling_radius": ("rolling radius r11", "mm"),
    "normal_angle": ("contact normal angle θ in the track plane", "deg"),
    "longitudinal_creepage": ("longitudinal creepage |ξ1|", "1"),
    "lateral_creepage": ("lateral creepage |ξ2|", "1"),
    "spin_creepage": ("spin creepage |ξsp|", "1/m"),
    "yaw_angle": ("yaw angle ᾱ (magnitude of the angle of attack)", "deg"),
    "longitudinal_creep_force": ("longitudinal creep force on the rail, F1", "N"),
    "lateral_creep_force": ("lateral creep force on the rail (+ towards its field side), F2",
                            "N"),
    "vertical_creep_force": ("vertical component of the contact force on the rail, F3", "N"),
}
_UNIT_NAMES = {"-": "1"}


def _scalar(states: Mapping, name: str) -> float:
    value = np.asarray(states[name])
    return float(value.reshape(-1)[0]) if value.size else float("nan")


def _source(state: Mapping) -> str:
    return "prescribed" if int(_scalar(state, "prescribed")) == 1 else "computed"


def _table2_row(state: Mapping) -> dict:
    """Table 2 columns (paper convention) from one curving state."""
    return {
        "dy_contact_inner_wheel_mm": 1e3 * _scalar(state, "inner/wheel_lateral_position"),
        "dy_contact_outer_wheel_mm": -1e3 * _scalar(state, "outer/wheel_lateral_position"),
        "lateral_creepage_inner": _creepage(state, "inner", "lateral_creepage"),
        "lateral_creepage_outer": _creepage(state, "outer", "lateral_creepage"),
    }


def _creepage(state: Mapping, side: str, name: str) -> float:
    key = f"{side}/{name}" if f"{side}/{name}" in state else f"{side}/paper_{name}"
    return abs(_scalar(state, key))


def _table3_rows(state: Mapping) -> dict:
    force = np.asarray(state["wheelset/suspension_force_resultant"], dtype=float).reshape(3)
    return {
        "lateral_displacement": 1e3 * _scalar(state, "wheelset/lateral_shift"),
        "vertical_displacement": 1e3 * _scalar(state, "wheelset/vertical_displacement"),
        "angle_of_attack": math.degrees(_scalar(state, "wheelset/yaw_angle")),
        "longitudinal_force": force[0],
        "lateral_force": force[1],
        "vertical_force": force[2],
    }


def _table4_side(state: Mapping, side: str) -> dict:
    sgn = _SGN[side]
    prescribed = _source(state) == "prescribed"
    out = {
        "rail_lateral_contact_shift": sgn * 1e3 * _scalar(state, f"{side}/rail_lateral_position"),
        "rolling_radius": 1e3 * _scalar(state, f"{side}/rolling_radius"),
        "normal_angle": math.degrees(_scalar(state, f"{side}/contact_angle_track")),
        "longitudinal_creepage": _creepage(state, side, "longitudinal_creepage"),
        "lateral_creepage": _creepage(state, side, "lateral_creepage"),
        "spin_creepage": _creepage(state, side, "spin_creepage"),
        "yaw_angle": -math.degrees(_scalar(state, "wheelset/yaw_angle")),
    }
    if prescribed:
        # the shipped prescribed state keeps the paper's own signs for these columns
        out["longitudinal_creep_force"] = _scalar(state, f"{side}/paper_longitudinal_creep_force")
        out["lateral_creep_force"] = _scalar(state, f"{side}/paper_lateral_creep_force")
        out["vertical_creep_force"] = _scalar(state, f"{side}/paper_vertical_force")
    else:
        out["longitudinal_creep_force"] = -_scalar(state, f"{side}/longitudinal_creep_force")
        out["lateral_creep_force"] = -sgn * _scalar(state, f"{side}/lateral_creep_force")
        out["vertical_creep_force"] = -_scalar(state, f"{side}/vertical_force")
    return out


def _relative(ours: float, paper: float) -> float:
    return tf.relative_difference(ours, paper)


def _printed(number: int, key: str) -> dict[str, str]:
    """The paper's Table ``number`` as printed (strings), column ``key`` as the row index."""
    raw = pd.read_csv(data_path(f"paper_table{number}_" + {
        2: "contact_creepage", 3: "sim1_wheelset", 4: "sim1_wheels"}[number] + ".csv"),
        dtype=str, keep_default_na=False)
    return raw.set_index(key)


def _rounding(printed: str) -> float:
    """Half a unit of the last digit of a number as the paper prints it ('0.0046' -> 5e-5)."""
    text = str(printed).strip()
    if not text:
        return float("nan")
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** -decimals


def _compare(ours: float, paper: float, printed: str, quantity: str = "") -> dict:
    """difference (%, signed) and the flag against the stated tolerance."""
    rel = ABSOLUTE_TOLERANCE.get(quantity, TOLERANCE_PERCENT / 100.0 * abs(paper))
    tol = max(rel, _rounding(printed)) if np.isfinite(paper) else float("nan")
    return {"difference_percent": _relative(ours, paper), "flag": tf.flag(ours - paper, tol)}


def curving_tables(states: Mapping[str, Mapping]) -> dict[str, pd.DataFrame]:
    """Tables 2, 3 and 4 (those whose simulations are present) as DataFrames."""
    out: dict[str, pd.DataFrame] = {}
    paper2 = paper_table(2).set_index("simulation")
    printed2 = _printed(2, "simulation")
    rows = []
    for sim_id, state in states.items():
        base = sim_id.split("-")[0]
        ours = _table2_row(state)
        for column, value in ours.items():
            known = base in paper2.index
            paper = float(paper2.loc[base, column]) if known else float("nan")
            rows.append(
                {
                    "simulation": sim_id,
                    "quantity": column,
                    "description": QUANTITIES[column][0],
                    "unit": QUANTITIES[column][1],
                    "ours": value,
                    "paper": paper,
                    **_compare(value, paper, printed2.loc[base, column] if known else ""),
                    "ours_source": _source(state),
                }
            )
    out["table2_contact_creepage"] = pd.DataFrame(rows)

    if "I" in states:
        state = states["I"]
        paper3 = paper_table(3).set_index("quantity")
        printed3 = _printed(3, "quantity")
        rows = []
        for quantity, value in _table3_rows(state).items():
            paper = float(paper3.loc[quantity, "value"])
            unit = str(paper3.loc[quantity, "unit"])
            rows.append(
                {
                    "quantity": quantity,
                    "description": QUANTITIES[quantity][0],
                    "unit": _UNIT_NAMES.get(unit, unit),
                    "ours": value,
                    "paper": paper,
                    **_compare(value, paper, printed3.loc[quantity, "value"]),
                    "ours_source": _source(state),
                }
            )
        out["table3_sim1_wheelset"] = pd.DataFrame(rows)

        paper4 = paper_table(4).set_index("quantity")
        printed4 = _printed(4, "quantity")
        rows = []
        sides = {side: _table4_side(state, side) for side in SIDES}
        for quantity in paper4.index:
            unit = str(paper4.loc[quantity, "unit"])
            row = {"quantity": quantity, "description": QUANTITIES[quantity][0],
                   "unit": _UNIT_NAMES.get(unit, unit)}
            for side in SIDES:
                value = sides[side][quantity]
                paper = float(paper4.loc[quantity, side])
                cmp_ = _compare(value, paper, printed4.loc[quantity, side], quantity)
                row[f"ours_{side}"] = value
                row[f"paper_{side}"] = paper
                row[f"difference_{side}_percent"] = cmp_["difference_percent"]
                row[f"flag_{side}"] = cmp_["flag"]
            row["ours_source"] = _source(state)
            rows.append(row)
        out["table4_sim1_wheels"] = pd.DataFrame(rows)
    return out


_FLAG = tf.Column(f"flag (tolerance {TOLERANCE_PERCENT:g} % or the paper's rounding)",
                  "BEYOND when |ours − paper| exceeds the tolerance, within when not")
_SOURCE = tf.Column("ours: computed or prescribed",
                    "computed by railsqueal.curving, or prescribed from the paper "
                    "(curving.prescribed_simulations)")
_COMMON = {
    "quantity": tf.Column("quantity"),
    "description": tf.Column("description", "the paper's column mapped to our frames and "
                             "signs as in docs/conventions.md"),
    "unit": tf.Column("unit"),
}
_CONVENTIONS = ("Ours beside the paper's (Giner-Navarro et al. 2018), from our quasi-static "
                "curving model, mapped to the paper's conventions as in docs/conventions.md.")

#: Title, caption, tolerance and column headers of Tables 2–4.
SPECS = {
    "table2_contact_creepage": tf.TableSpec(
        title="Table 2 — Contact positions and lateral creepages of the leading wheelset's "
              "wheels in each simulation",
        caption=_CONVENTIONS, tolerance=_TOLERANCE,
        columns={"simulation": tf.Column("simulation"), **_COMMON,
                 "ours": tf.Column("ours"), "paper": tf.Column("paper (Table 2)"),
                 "difference_percent": tf.Column(tf.RELATIVE_DIFFERENCE),
                 "flag": _FLAG, "ours_source": _SOURCE}),
    "table3_sim1_wheelset": tf.TableSpec(
        title="Table 3 — Simulation I: quasi-static state of the leading wheelset",
        caption=_CONVENTIONS, tolerance=_TOLERANCE,
        columns={**_COMMON, "ours": tf.Column("ours"), "paper": tf.Column("paper (Table 3)"),
                 "difference_percent": tf.Column(tf.RELATIVE_DIFFERENCE),
                 "flag": _FLAG, "ours_source": _SOURCE}),
    "table4_sim1_wheels": tf.TableSpec(
        title="Table 4 — Simulation I: contact of the inner and outer wheel of the leading "
              "wheelset",
        caption=_CONVENTIONS + " Creep forces are those on the rail, in each rail's frame with "
                "the lateral axis to its field side.", tolerance=_TOLERANCE4,
        columns={**_COMMON,
                 **{k: v for side in SIDES for k, v in (
                     (f"ours_{side}", tf.Column(f"ours, {side} wheel")),
                     (f"paper_{side}", tf.Column(f"paper (Table 4), {side} wheel")),
                     (f"difference_{side}_percent",
                      tf.Column(f"{side} wheel: {tf.RELATIVE_DIFFERENCE}")),
                     (f"flag_{side}", tf.Column(f"{side} wheel: flag",
                                                _FLAG.definition)))},
                 "ours_source": _SOURCE}),
}


def write_tables(frames: Mapping[str, pd.DataFrame], out_dir: Path,
                 provenance: Mapping[str, str] | None = None,
                 row_inputs: Mapping[str, str] | None = None) -> list[Path]:
    """Write each table as CSV and Markdown (headers, title and tolerance of :data:`SPECS`);
    returns the written paths.

    ``provenance`` (name -> value: config digest, input digests, commit, ...) is listed under
    the Markdown title; ``row_inputs`` (simulation id -> content digest of its curving state)
    adds to each CSV row the digest of the artifact it was made from (Tables 3–4: Simulation
    I's), and ``provenance``'s ``config_digest`` and ``git_commit`` become columns of every CSV
    (the CSV stays one rectangular table that any reader loads).
    """
    provenance = dict(provenance or {})
    written = []
    for name, frame in frames.items():
        # Tables 3 and 4 (no simulation column) describe Simulation I alone
        table = tf.with_provenance_columns(frame, provenance, row_inputs, single="I")
        written += tf.write_table(table, SPECS[name], out_dir, name, ("csv", "md"),
                                  provenance=provenance)
    return written
