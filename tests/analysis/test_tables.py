"""Tables 2–4 from curving states: the sign mapping of docs/conventions.md.

The prescribed Simulation I state is shipped as its own data file (curving_prescribed_sim1.json,
transcribed separately from the paper's Tables 3–4); run through the mapping it must give back
the paper's table CSVs exactly, marked prescribed. A synthetic computed state checks the signs
of every mapped column one by one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from railsqueal.analysis import tables
from railsqueal.curving.stage import prescribed_state


def _values(raw):
    return {name: np.asarray(entry[0]) for name, entry in raw.items()}


def test_prescribed_simulation_reproduces_the_paper_tables(tmp_path):
    frames = tables.curving_tables({"I": _values(prescribed_state("I"))})
    t3 = frames["table3_sim1_wheelset"]
    assert (t3["ours_source"] == "prescribed").all()
    np.testing.assert_allclose(t3["ours"], t3["paper"], rtol=1e-12)
    t4 = frames["table4_sim1_wheels"]
    for side in ("inner", "outer"):
        np.testing.assert_allclose(t4[f"ours_{side}"], t4[f"paper_{side}"], rtol=1e-12)
    t2 = frames["table2_contact_creepage"]
    np.testing.assert_allclose(t2["ours"], t2["paper"], rtol=1e-12)
    written = tables.write_tables(frames, tmp_path)
    assert {p.name for p in written} >= {"table4_sim1_wheels.csv", "table4_sim1_wheels.md"}
    assert "prescribed" in (tmp_path / "table3_sim1_wheelset.md").read_text()


def _synthetic_state():
    state = {
        "prescribed": 0,
        "wheelset/lateral_shift": -0.0062,
        "wheelset/vertical_displacement": 4e-4,
        "wheelset/yaw_angle": -4.6e-3,
        "wheelset/suspension_force_resultant": np.array([162.0, -1770.0, -109620.0]),
    }
    for side, s, eta, gamma in (("inner", 0.0143, 0.0048, 0.56), ("outer", -0.0333, -0.0298, 33.4)):
        state |= {
            f"{side}/wheel_lateral_position": s,
            f"{side}/rail_lateral_position": eta,
            f"{side}/rolling_radius": 0.46,
            f"{side}/contact_angle_track": math.radians(gamma),
            f"{side}/longitudinal_creepage": -0.004,
            f"{side}/lateral_creepage": -0.005,
            f"{side}/spin_creepage": 0.5,
            f"{side}/longitudinal_creep_force": 1000.0,
            f"{side}/lateral_creep_force": 2000.0,
            f"{side}/vertical_force": 50000.0,
        }
    return {k: np.asarray(v) for k, v in state.items()}


def test_computed_state_sign_mapping():
    frames = tables.curving_tables({"I": _synthetic_state()})
    t2 = frames["table2_contact_creepage"].set_index("quantity")["ours"]
    assert t2["dy_contact_inner_wheel_mm"] == pytest.approx(14.3)  # s = +dy (field side)
    assert t2["dy_contact_outer_wheel_mm"] == pytest.approx(33.3)  # s = -dy (flange)
    assert t2["lateral_creepage_inner"] == pytest.approx(0.005)  # magnitudes
    t3 = frames["table3_sim1_wheelset"].set_index("quantity")["ours"]
    assert t3["angle_of_attack"] == pytest.approx(math.degrees(-4.6e-3))
    assert t3["lateral_force"] == pytest.approx(-1770.0)
    t4 = frames["table4_sim1_wheels"].set_index("quantity")
    assert t4.loc["yaw_angle", "ours_inner"] == pytest.approx(math.degrees(4.6e-3))  # -psi
    assert t4.loc["rail_lateral_contact_shift", "ours_outer"] == pytest.approx(29.8)
    # forces on the rail in each rail's frame, lateral axis to that rail's field side
    assert t4.loc["longitudinal_creep_force", "ours_inner"] == pytest.approx(-1000.0)
    assert t4.loc["lateral_creep_force", "ours_inner"] == pytest.approx(-2000.0)
    assert t4.loc["lateral_creep_force", "ours_outer"] == pytest.approx(2000.0)
    assert t4.loc["vertical_creep_force", "ours_outer"] == pytest.approx(-50000.0)
    assert (t4["ours_source"] == "computed").all()


def test_table2_without_simulation_I_has_no_tables_3_4():
    frames = tables.curving_tables({"III": _synthetic_state()})
    assert set(frames) == {"table2_contact_creepage"}


def _table3(frames):
    return frames["table3_sim1_wheelset"].set_index("quantity")


def test_tables_2_4_flag_differences_beyond_the_stated_tolerance(tmp_path):
    """Issue 14, item 10, on a table built from a small synthetic state: a 10 % difference is
    flagged BEYOND the 5 % tolerance, an exact value within; a small value is judged by the
    paper's rounding (0.4 mm printed: ±0.05 mm), not by 5 % of itself."""
    from railsqueal import _tables as tf

    state = _synthetic_state()
    state["wheelset/suspension_force_resultant"] = np.array([162.0, -1770.0 * 1.10, -109620.0])
    state["wheelset/vertical_displacement"] = np.asarray(4.4e-4)  # 0.44 mm vs 0.4 printed
    t3 = _table3(tables.curving_tables({"I": state}))
    assert t3.loc["lateral_force", "difference_percent"] == pytest.approx(-10.0)
    assert t3.loc["lateral_force", "flag"] == tf.BEYOND
    assert t3.loc["longitudinal_force", "flag"] == tf.WITHIN
    assert t3.loc["vertical_displacement", "flag"] == tf.WITHIN  # |0.04| <= 0.05 mm rounding
    state["wheelset/vertical_displacement"] = np.asarray(4.6e-4)
    frames = tables.curving_tables({"I": state})
    assert _table3(frames).loc["vertical_displacement", "flag"] == tf.BEYOND
    t4 = frames["table4_sim1_wheels"].set_index("quantity")
    assert t4.loc["rail_lateral_contact_shift", "flag_outer"] == tf.WITHIN  # 29.8 = 29.8
    # rolling radius: an absolute ±0.5 mm (5 % would be 23 mm)
    assert t4.loc["rolling_radius", "flag_inner"] == tf.WITHIN  # 460.0 vs 459.7
    assert t4.loc["rolling_radius", "flag_outer"] == tf.BEYOND  # 460.0 vs 465.6
    # every quantity has a unit and a description; Table 2 as well
    for frame in frames.values():
        assert frame["unit"].astype(str).str.len().min() > 0
        assert frame["description"].astype(str).str.len().min() > 10
    assert set(frames["table2_contact_creepage"]["unit"]) == {"mm", "1"}

    tables.write_tables(frames, tmp_path)
    md = (tmp_path / "table3_sim1_wheelset.md").read_text()
    assert md.startswith("# Table 3 — Simulation I: quasi-static state of the leading wheelset")
    assert "**Tolerance.**" in md and "5 % of |paper|" in md
    import pandas as pd

    back = pd.read_csv(tmp_path / "table3_sim1_wheelset.csv")
    assert {"unit", "(ours − paper)/|paper| [%, signed]"} <= set(back.columns)
    flag_col = [c for c in back.columns if c.startswith("flag")]
    assert flag_col == ["flag (tolerance 5 % or the paper's rounding)"]
    assert dict(zip(back["quantity"], back[flag_col[0]], strict=True))["lateral_force"] == \
        tf.BEYOND
    head4 = list(pd.read_csv(tmp_path / "table4_sim1_wheels.csv", nrows=0).columns)
    for side in ("inner", "outer"):
        assert f"{side} wheel: (ours − paper)/|paper| [%, signed]" in head4
        assert f"{side} wheel: flag" in head4
    md2 = (tmp_path / "table2_contact_creepage.md").read_text()
    assert md2.startswith("# Table 2 — ")


def test_a_column_without_a_header_is_refused():
    import pandas as pd

    from railsqueal import _tables as tf

    spec = tf.TableSpec("Table 0 — A test", "caption", "tolerance",
                        {"ours": tf.Column("ours [m]")})
    assert list(tf.display_frame(pd.DataFrame({"ours": [1.0]}), spec).columns) == ["ours [m]"]
    with pytest.raises(ValueError, match="no header"):
        tf.render(pd.DataFrame({"ours": [1.0], "secret": [2.0]}), spec)
    assert tf.flag(float("nan"), 1.0) == "" and tf.flag(-2.0, 1.0) == tf.BEYOND


def test_fig3_shows_the_curving_contact_points_and_their_yaw():
    """Issue 14, item 11: the Fig. 3 figure of the curving states marks each simulation's own
    contact points (wheel s and rail η, mm) beside the paper's, states each yaw in its legend
    (a single simulation's in the title) and keeps the legend outside the axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from railsqueal.curving import figures

    state_i = _synthetic_state()
    state_iii = dict(_synthetic_state(), **{"wheelset/yaw_angle": np.asarray(-17.05e-3),
                                           "inner/wheel_lateral_position": np.asarray(0.012)})
    fig = figures.contact_points_figure({"I": state_i, "III": state_iii}, plt)
    axes = [ax for ax in fig.axes if ax.get_xlabel()]
    assert len(axes) == 2
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert "Simulation I, ours (ψ = -4.60 mrad, y = -6.20 mm)" in labels
    assert any(t.startswith("Simulation III, ours (ψ = -17.05 mrad") for t in labels)
    assert "Simulation I, paper (Tables 2 and 4)" in labels
    assert "Simulation III, paper (Table 2)" in labels
    assert "own yaw" in fig._suptitle.get_text()
    # ours at the state's positions: inner wheel s = +14.3 mm, rail η = +4.8 mm
    inner = axes[0]
    (ours_i,) = [ln for ln in inner.get_lines() if ln.get_label().startswith("Simulation I, ours")]
    np.testing.assert_allclose(ours_i.get_xdata(), [14.3, 4.8])
    (ours_o,) = [ln for ln in axes[1].get_lines()
                 if ln.get_label().startswith("Simulation I, ours")]
    np.testing.assert_allclose(ours_o.get_xdata(), [-33.3, -29.8])
    (paper_o,) = [ln for ln in axes[1].get_lines()
                  if ln.get_label() == "Simulation I, paper (Tables 2 and 4)"]
    np.testing.assert_allclose(paper_o.get_xdata(), [-33.3, -29.8])  # the paper's, our signs
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    for ax in axes:
        assert not box.overlaps(ax.get_window_extent(renderer))
        assert not box.overlaps(ax.xaxis.label.get_window_extent(renderer))
    plt.close(fig)
    one = figures.contact_points_figure({"I": state_i}, plt)
    assert "Simulation I at ψ = -4.60 mrad, y = -6.20 mm" in one._suptitle.get_text()
    plt.close(one)
