"""The paper's Fig. 3 from our curving states: where the leading wheelset's wheels touch their
rails in each simulation, on the S1002 wheel and the UIC60 rail profiles, ours beside the
paper's (Table 2 gives the wheel positions of every simulation, Table 4 the rail positions of
Simulation I), at each simulation's own yaw and lateral shift (stated in the legend and the
title).  Positions as in docs/conventions.md: on the wheel from the taping line, on the rail
from the rail centre line in the inclined rail's frame, + towards each side's field side; the
paper's nominal point (circle) is the taping line on the wheel and the centre line on the rail.

``contact_points_figure(states)`` returns the matplotlib figure (tests inspect it);
``make_figures(states, out_dir)`` writes ``fig3_contact_points.png``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["contact_points_figure", "make_figures", "RAIL_OFFSET_MM", "FIGURE_NAME"]

#: The rail is drawn this far below the wheel (mm), so that both profiles and their points show.
RAIL_OFFSET_MM = 35.0
FIGURE_NAME = "fig3_contact_points.png"
SIDES = ("inner", "outer")


def _scalar(state: Mapping, name: str) -> float:
    value = np.asarray(state[name], dtype=float)
    return float(value.reshape(-1)[0]) if value.size else float("nan")


def paper_points() -> dict[str, dict[str, tuple[float, float]]]:
    """The paper's contact points (mm, our signs): simulation -> side -> (wheel s, rail η);
    η is NaN where the paper gives none (Table 4 is Simulation I only)."""
    from railsqueal.data import paper_table

    t2 = paper_table(2).set_index("simulation")
    t4 = paper_table(4).set_index("quantity")
    out = {}
    for sim in t2.index:
        # Table 2: + field side on the inner wheel, + towards the flange on the outer one
        s = {"inner": float(t2.loc[sim, "dy_contact_inner_wheel_mm"]),
             "outer": -float(t2.loc[sim, "dy_contact_outer_wheel_mm"])}
        eta = {"inner": float("nan"), "outer": float("nan")}
        if sim == "I":  # Table 4: inner + (field side), outer − (gauge side)
            eta = {"inner": float(t4.loc["rail_lateral_contact_shift", "inner"]),
                   "outer": -float(t4.loc["rail_lateral_contact_shift", "outer"])}
        out[str(sim)] = {side: (s[side], eta[side]) for side in SIDES}
    return out


def _yaw_text(state: Mapping) -> str:
    return (f"ψ = {1e3 * _scalar(state, 'wheelset/yaw_angle'):+.2f} mrad, "
            f"y = {1e3 * _scalar(state, 'wheelset/lateral_shift'):+.2f} mm")


def contact_points_figure(states: Mapping[str, Mapping], plt=None):
    """Fig. 3 of the curving states ``{simulation id: curving state datasets}`` (see the module
    docstring).  The legend lies below the axes (it hides nothing); the title states the yaw
    of a single simulation, the legend that of each."""
    from railsqueal.geometry import profiles as P

    if plt is None:
        from railsqueal._plot import pyplot_into

        plt, _ = pyplot_into(".")
    s_w, f_w = P.s1002_outline(1e-4)
    order = np.argsort(s_w)
    s_w, f_w = s_w[order], f_w[order]
    y_r, z_r = P.uic60_head_outline(1e-4)
    paper = paper_points()

    def wheel_z(s_mm):
        return -1e3 * np.interp(1e-3 * s_mm, s_w, f_w)

    def rail_z(eta_mm):
        return -1e3 * float(P.uic60_head(abs(1e-3 * eta_mm))) - RAIL_OFFSET_MM

    fig, axes = plt.subplots(1, 2, figsize=(11, 5.6), layout="constrained")
    for ax, side in zip(axes, SIDES, strict=True):
        ax.plot(1e3 * s_w, -1e3 * f_w, "k-", lw=1, label="S1002 wheel (s, −F)")
        ax.plot(1e3 * y_r, -1e3 * z_r - RAIL_OFFSET_MM, color="0.45", lw=1,
                label=f"UIC60 rail, drawn {RAIL_OFFSET_MM:g} mm lower")
        ax.plot([0.0, 0.0], [wheel_z(0.0), rail_z(0.0)], "o", mfc="none", mec="k", ms=9,
                label="nominal point (taping line, rail centre line)")
        for k, (sim, state) in enumerate(states.items()):
            color = f"C{k}"
            s = 1e3 * _scalar(state, f"{side}/wheel_lateral_position")
            eta = 1e3 * _scalar(state, f"{side}/rail_lateral_position")
            ax.plot([s, eta], [wheel_z(s), rail_z(eta)], "s", color=color, ms=7,
                    label=f"Simulation {sim}, ours ({_yaw_text(state)})")
            base = str(sim).split("-")[0]
            if base in paper:
                ps, peta = paper[base][side]
                xs = [ps] + ([peta] if np.isfinite(peta) else [])
                zs = [wheel_z(ps)] + ([rail_z(peta)] if np.isfinite(peta) else [])
                ax.plot(xs, zs, "D", mfc="none", mec=color, ms=10, mew=1.5,
                        label=f"Simulation {base}, paper "
                              f"({'Tables 2 and 4' if np.isfinite(peta) else 'Table 2'})")
        ax.set_title(f"{side} wheel on the {side} rail (+: field side)", fontsize=10)
        ax.set_xlabel("lateral position on the profile [mm]")
        ax.set_ylabel("height [mm]")
        ax.set_xlim(-75, 65)
        ax.set_ylim(-RAIL_OFFSET_MM - 25.0, 8.0)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=8)
    if len(states) == 1:
        (sim, state), = states.items()
        yaw = f"Simulation {sim} at {_yaw_text(state)}"
    else:
        yaw = "each simulation at its own yaw ψ and shift y (legend)"
    fig.suptitle("Contact points of the leading wheelset in the quasi-static curving states "
                 f"(cf. the paper's Fig. 3): {yaw}", fontsize=10)
    return fig


def make_figures(states: Mapping[str, Mapping], out_dir) -> list[Path]:
    """``fig3_contact_points.png`` into ``out_dir`` (created); returns its path."""

    from railsqueal._plot import pyplot_into, save_atomic

    plt, out = pyplot_into(out_dir)
    fig = contact_points_figure(states, plt)
    try:
        return [save_atomic(fig, out / FIGURE_NAME, 130)]
    finally:
        plt.close(fig)
