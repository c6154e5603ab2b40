"""The paper's Tables 2–4 regenerated from our quasi-static curving states, ours beside the paper's.

Our quantities are mapped to the paper's columns with the conventions of ``docs/conventions.md``
(frames and signs; the paper's creepages are magnitudes, its Table 4 yaw is minus the angle of
attack of Table 3, its Table 4 creep forces are those on the rail in each rail's frame with the
lateral axis to the field side, and its "vertical creep force" is the vertical component, not
the normal force). Values prescribed from the paper (``curving.prescribed_simulations``) are
marked ``prescribed``, never ``computed``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from railsqueal.data import paper_table

SIDES = ("inner", "outer")
_SGN = {"inner": 1.0, "outer": -1.0}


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
    if not np.isfinite(paper) or paper == 0.0:
        return float("nan")
    return 100.0 * (ours - paper) / abs(paper)


def curving_tables(states: Mapping[str, Mapping]) -> dict[str, pd.DataFrame]:
    """Tables 2, 3 and 4 (those whose simulations are present) as DataFrames."""
    out: dict[str, pd.DataFrame] = {}
    paper2 = paper_table(2).set_index("simulation")
    rows = []
    for sim_id, state in states.items():
        base = sim_id.split("-")[0]
        ours = _table2_row(state)
        for column, value in ours.items():
            paper = float(paper2.loc[base, column]) if base in paper2.index else float("nan")
            rows.append(
                {
                    "simulation": sim_id,
                    "quantity": column,
                    "ours": value,
                    "paper": paper,
                    "difference_percent": _relative(value, paper),
                    "ours_source": _source(state),
                }
            )
    out["table2_contact_creepage"] = pd.DataFrame(rows)

    if "I" in states:
        state = states["I"]
        paper3 = paper_table(3).set_index("quantity")
        rows = []
        for quantity, value in _table3_rows(state).items():
            paper = float(paper3.loc[quantity, "value"])
            rows.append(
                {
                    "quantity": quantity,
                    "ours": value,
                    "paper": paper,
                    "difference_percent": _relative(value, paper),
                    "unit": paper3.loc[quantity, "unit"],
                    "ours_source": _source(state),
                }
            )
        out["table3_sim1_wheelset"] = pd.DataFrame(rows)

        paper4 = paper_table(4).set_index("quantity")
        rows = []
        sides = {side: _table4_side(state, side) for side in SIDES}
        for quantity in paper4.index:
            row = {"quantity": quantity}
            for side in SIDES:
                value = sides[side][quantity]
                paper = float(paper4.loc[quantity, side])
                row[f"ours_{side}"] = value
                row[f"paper_{side}"] = paper
                row[f"difference_{side}_percent"] = _relative(value, paper)
            row["unit"] = paper4.loc[quantity, "unit"]
            row["ours_source"] = _source(state)
            rows.append(row)
        out["table4_sim1_wheels"] = pd.DataFrame(rows)
    return out


def write_tables(frames: Mapping[str, pd.DataFrame], out_dir: Path,
                 provenance: Mapping[str, str] | None = None,
                 row_inputs: Mapping[str, str] | None = None) -> list[Path]:
    """Write each table as CSV and Markdown; returns the written paths.

    ``provenance`` (name -> value: config digest, input digests, commit, ...) is listed under
    the Markdown title; ``row_inputs`` (simulation id -> content digest of its curving state)
    adds to each CSV row the digest of the artifact it was made from (Tables 3–4: Simulation
    I's), and ``provenance``'s ``config_digest`` and ``git_commit`` become columns of every CSV
    (the CSV stays one rectangular table that any reader loads).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    provenance = dict(provenance or {})
    written = []
    for name, frame in frames.items():
        csv = out_dir / f"{name}.csv"
        md = out_dir / f"{name}.md"
        tmp_csv, tmp_md = csv.with_suffix(".csv.tmp"), md.with_suffix(".md.tmp")
        table = frame.copy()
        if row_inputs:
            if "simulation" in table.columns:
                table["input_content_digest"] = [row_inputs.get(str(s), "")
                                                 for s in table["simulation"]]
            elif "I" in row_inputs:  # Tables 3 and 4: Simulation I alone
                table["input_content_digest"] = row_inputs["I"]
        for key in ("config_digest", "git_commit"):
            if key in provenance:
                table[key] = provenance[key]
        table.to_csv(tmp_csv, index=False, float_format="%.6g")
        prov_md = "".join(f"- `{key}`: {value}\n" for key, value in provenance.items())
        tmp_md.write_text(
            f"# {name}\n\nOurs beside the paper's (Giner-Navarro et al. 2018); columns mapped "
            "to the paper's conventions as in docs/conventions.md. `ours_source`: computed by "
            "railsqueal.curving, or prescribed from the paper.\n\n"
            + (f"Provenance:\n\n{prov_md}\n" if prov_md else "")
            + frame.to_markdown(index=False, floatfmt=".4g")
            + "\n"
        )
        tmp_csv.replace(csv)
        tmp_md.replace(md)
        written += [csv, md]
    return written
