"""Wheelset mode-shape figures like the paper's Fig. 8 (Giner-Navarro et al. 2018: (a) axial
(2,0,a) wheel mode, (b) axial (5,1,a) wheel mode), from the ``wheelset-modes`` datasets.

Each figure shows the deformed meridian section at θ = 0 (boundary outline; undeformed
dashed, deformed; for a 'cos' mode the section displacement at θ = 0 is (U_r, U_y),
DESIGN.md §5) and, for wheel modes, a 3D view of the +Y wheel (web centre line and rim
revolved) with the displacement field U_r cos nθ e_r + U_θ sin nθ e_θ + U_y cos nθ e_y.  Both
are coloured by the displacement that defines the mode's family, with a colour bar: the axial
U_y for axial (a) modes, the radial U_r for radial (r) ones, the circumferential U_θ for
torsional (t) ones (for axle modes, the axle's own motion).  The title gives our mode (index,
label, frequency), its twins (the same mode on the other wheel: same label and frequency),
and the paper's frequency from its Table 6 with the difference.  The mode shown is the one
the comparison tables name: for a target with a row of the paper's Table 6 the mode of
:func:`railsqueal.wheelset.report.table6_comparison`, for a squeal target the mode of the
squeal Table 6 (:func:`railsqueal.analysis.sim_figures.mode_figure_targets`).
Displacements are scaled for visibility (mode shapes are mass-normalised, so the absolute
amplitude has no meaning).  matplotlib Agg, PNG.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from railsqueal.wheelset.report import _get, mode_table

__all__ = ["make_mode_figures", "mode_figure", "select_mode", "resolve_target", "twin_modes",
           "DEFAULT_TARGETS", "COMPONENTS"]

#: Displacement component (index in (U_r, U_θ, U_y), symbol, name) of each mode family.
COMPONENTS = {"a": (2, "U_y", "axial"), "r": (0, "U_r", "radial"),
              "t": (1, "U_θ", "circumferential")}

#: (n, m, direction, part, title) — the paper's Fig. 8 (a), (b); (None, ...) = lowest mode of
#: that part.
DEFAULT_TARGETS = (
    (2, 0, "a", "wheel", "Fig. 8(a): axial (2,0,a) wheel mode"),
    (5, 1, "a", "wheel", "Fig. 8(b): axial (5,1,a) wheel mode"),
    (None, None, None, "axle", "lowest axle-dominated mode"),
    (None, None, "a", "axle", "lowest axle-dominated mode with axial axle motion"),
    (None, None, "r", "axle", "lowest axle-dominated mode with transverse (r) axle motion"),
)


def select_mode(datasets, n, m, direction, part) -> tuple[int, str]:
    """Index of the lowest elastic 'cos' (or n = 0) mode with the label (n, m, direction,
    part), and a note.  Fallbacks, stated in the note: same (n, m, part) any direction; then
    same (n, direction, part) with the nearest m; for n = None the lowest mode of ``part``
    (then the mode with the largest energy share of that part).  -1 if none.

    The labels are those of :func:`railsqueal.wheelset.modes.label_modes` (direction from the
    rim's rigid-section translation, so the one-nodal-circle web-bending modes with a rotating
    rim are (n, 1, a) and the paper's Fig. 8(b) (5,1,a) target is matched exactly when it lies
    below f_max)."""
    tab = mode_table(datasets)
    el = tab[(~tab["rigid"]) & ((tab["n"] == 0) | (tab["kind"] == "cos"))]
    el = el.sort_values("frequency_hz", kind="stable")
    same_part = el[el["part"] == part]
    if n is None:
        if direction is not None:
            c = same_part[same_part["part_direction"] == direction]
            return (int(c.iloc[0]["mode"]), "") if len(c) else (-1, f"no {part} mode with "
                                                                     f"{direction}-motion")
        if len(same_part):
            return int(same_part.iloc[0]["mode"]), ""
        col = {"axle": "energy_axle", "wheel": "energy_wheels", "disc": "energy_discs"}[part]
        if len(el) == 0:
            return -1, "no elastic mode"
        j = el[col].to_numpy().argmax()
        return int(el.iloc[j]["mode"]), f"no {part}-dominated mode; largest {part} share"
    want = f"({n},{m},{direction}) {part}"
    exact = same_part[(same_part["n"] == n) & (same_part["m"] == m)
                      & (same_part["direction"] == direction)]
    if len(exact):
        return int(exact.iloc[0]["mode"]), ""
    c = same_part[(same_part["n"] == n) & (same_part["m"] == m)]
    if len(c):
        return int(c.iloc[0]["mode"]), f"no {want} computed; shown: {c.iloc[0]['label']}"
    c = same_part[(same_part["n"] == n) & (same_part["direction"] == direction)]
    if len(c):
        k = int(np.argmin(np.abs(c["m"].to_numpy() - m)))
        return int(c.iloc[k]["mode"]), f"no {want} computed; shown: {c.iloc[k]['label']}"
    return -1, f"no {want} computed"


def _boundary_polylines(tri6):
    from railsqueal.fem.gmsh_tools import boundary_edges

    be = boundary_edges(np.asarray(tri6))
    return be[:, [0, 2, 1]]  # corner a, mid, corner b


def _save(fig, path: Path) -> Path:
    from railsqueal._plot import save_atomic

    return save_atomic(fig, path, 130)


def _meridian(ax, nodes, segs, shape, bbox, title, component=1):
    """Undeformed (dashed) and deformed boundary (U_r, U_y scaled), coloured by the amplitude
    of the displacement ``component`` (0 U_r, 1 U_θ, 2 U_y) over its maximum in view;
    horizontal y (axial), vertical r."""
    from matplotlib.collections import LineCollection

    y0, y1, r0, r1 = bbox
    P = nodes[segs]  # (e, 3, 2) (r, y)
    inside = ((P[..., 1] >= y0) & (P[..., 1] <= y1) & (P[..., 0] <= r1)).any(axis=1)
    U = shape[segs]  # (e, 3, 3) (U_r, U_θ, U_y)
    amp = np.abs(U[inside][..., [0, 2]]).max() if inside.any() else 0.0
    scale = 0.06 * (r1 - r0) / amp if amp > 0 else 0.0
    und = np.stack([P[..., 1], P[..., 0]], axis=-1)
    dfm = np.stack([P[..., 1] + scale * U[..., 2], P[..., 0] + scale * U[..., 0]], axis=-1)
    ut = np.abs(U[inside][..., component]).mean(axis=1)
    lim = np.abs(U[inside][..., component]).max() if inside.any() else 1.0
    ax.add_collection(LineCollection(und[inside], colors="0.6", linewidths=0.7,
                                     linestyles="dashed"))
    lc = LineCollection(dfm[inside], cmap="viridis", linewidths=1.6)
    lc.set_array(ut / (lim or 1.0))
    lc.set_clim(0.0, 1.0)
    ax.add_collection(lc)
    ax.set_xlim(y0, y1)
    ax.set_ylim(r0, r1)
    ax.set_aspect("equal")
    ax.set_xlabel("axial coordinate y [m]")
    ax.set_ylabel("radius r [m]")
    ax.set_title(title, fontsize=9)
    return lc


def _wheel_3d(ax, ry, web_u, n, component=2, n_theta=145):
    """Web centre line + rim of the +Y wheel revolved, deformed by the cos mode of order n,
    coloured by the signed displacement ``component`` (0 U_r cos nθ, 1 U_θ sin nθ,
    2 U_y cos nθ) over its maximum; returns the colour map (for the colour bar)."""
    import matplotlib as mpl

    th = np.linspace(0.0, 2 * np.pi, n_theta)
    r, y = ry[:, 0][:, None], ry[:, 1][:, None]
    ur, ut, uy = (web_u[:, c][:, None] for c in range(3))
    amp = np.abs(web_u[:, [0, 2]]).max()
    s = 0.2 * float(ry[:, 0].max()) / amp if amp > 0 else 0.0
    c, sn = np.cos(n * th)[None, :], np.sin(n * th)[None, :]
    rr = r + s * ur * c
    X = rr * np.cos(th) - s * ut * sn * np.sin(th)
    Z = rr * np.sin(th) + s * ut * sn * np.cos(th)
    Y = (y + s * uy * c) - float(ry[:, 1].mean())
    w = (ur * c, ut * sn, uy * c)[component]
    lim = np.abs(w).max() or 1.0
    cmap = mpl.colormaps["coolwarm"]
    col = cmap((w / lim + 1) / 2)
    ax.plot_surface(X, Y, Z, facecolors=col, rstride=1, cstride=1, linewidth=0,
                    antialiased=False, shade=False)
    R = float(ry[:, 0].max())
    ax.plot(R * np.cos(th), 0 * th, R * np.sin(th), color="0.5", lw=0.6)
    ax.set_xlim(-R, R)
    ax.set_zlim(-R, R)
    ax.set_ylim(-R, R)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=18, azim=-35)
    ax.set_axis_off()
    return cmap


def twin_modes(datasets, j: int) -> list[int]:
    """The other elastic modes with mode ``j``'s label and frequency (within 0.1 Hz: the same
    wheel mode on the two wheels, in and out of phase), as Table 6 counts them once."""
    tab = mode_table(datasets)
    el = tab[(~tab["rigid"]) & ((tab["n"] == 0) | (tab["kind"] == "cos"))]
    same = el[(el["label"] == tab.loc[j, "label"])
              & (np.abs(el["frequency_hz"] - tab.loc[j, "frequency_hz"]) < 0.1)]
    return [int(k) for k in same["mode"] if int(k) != j]


def _paper_row(comparison, n, m, direction, part):
    """The row of :func:`table6_comparison` whose paper label is (n, m, direction, part)."""
    from railsqueal.wheelset.report import parse_paper_label

    for _, row in comparison.iterrows():
        lab = parse_paper_label(row["paper_mode"])
        if n is not None and (lab["n"], lab["m"], lab["direction"], lab["part"]) == (
                n, m, direction, part):
            return row
    return None


def resolve_target(datasets, target, comparison=None) -> dict | None:
    """What a target draws: ``{"mode", "note", "paper_hz", "paper_label", "paper_source"}``.

    A target is ``(n, m, direction, part, title)``, optionally with a sixth element, a
    mapping that fixes ``mode`` (the index a comparison table names) and the paper's
    ``paper_hz``, ``paper_label`` and ``paper_source`` (``compare: False``: the paper's mode has
    another label, no difference is stated).  Without it, a label the paper's Table 6
    lists takes the mode and the paper frequency of :func:`table6_comparison` (so the figure
    shows the twin the comparison table names), any other label :func:`select_mode`.  None
    when no mode exists."""
    from railsqueal.wheelset.report import table6_comparison

    n, m, d, part = target[:4]
    extra = dict(target[5]) if len(target) > 5 and target[5] else {}
    out = {"mode": -1, "note": "", "paper_hz": float("nan"), "paper_label": "",
           "paper_source": ""}
    if "mode" in extra and int(extra["mode"]) >= 0:
        out.update(extra)
        out["mode"] = int(extra["mode"])
        return out
    comparison = table6_comparison(datasets) if comparison is None else comparison
    row = _paper_row(comparison, n, m, d, part)
    if row is not None and int(row["our_mode"]) >= 0:
        out.update({"mode": int(row["our_mode"]), "paper_hz": float(row[
            "paper_mode_frequency_hz"]), "paper_label": str(row["paper_mode"]),
            "paper_source": "the paper's Table 6 (as results/tables/wheelset/"
                            "table6_comparison)"})
        return out
    j, note = select_mode(datasets, n, m, d, part)
    if j < 0:
        return None
    out.update({"mode": j, "note": note})
    if row is not None:  # the paper's mode, but ours shown has another label: no difference
        out.update({"paper_hz": float(row["paper_mode_frequency_hz"]),
                    "paper_label": str(row["paper_mode"]), "paper_source": "the paper's "
                    "Table 6", "compare": False})
    out.update({k: v for k, v in extra.items() if k != "mode"})
    return out


def _paper_text(f_ours: float, info: Mapping) -> str:
    f_p = float(info.get("paper_hz", float("nan")))
    if not np.isfinite(f_p):
        return "paper: no row of its Table 6 to compare with"
    if info.get("compare", True) is False:
        return (f"paper: {f_p:.0f} Hz ('{info.get('paper_label', '')}', "
                f"{info.get('paper_source', '')}); not compared: no mode of ours with its label")
    d = f_ours - f_p
    return (f"paper: {f_p:.0f} Hz ('{info.get('paper_label', '')}', "
            f"{info.get('paper_source', '')}); ours − paper = {d:+.0f} Hz "
            f"({100.0 * d / f_p:+.1f} %)")


def _family(tab, j, part) -> str:
    """The mode's family letter a/r/t: its label's direction, for axle modes the axle's."""
    d = str(tab.loc[j, "part_direction"] if part == "axle" else tab.loc[j, "direction"])
    return d if d in COMPONENTS else "a"


class _Geometry:
    """The mesh arrays the figures share, read once."""

    def __init__(self, datasets):
        self.nodes = _get(datasets, "mesh_nodes").astype(float)
        tri6 = _get(datasets, "mesh_tri6").astype(np.int64)
        part_el = _get(datasets, "mesh_part").astype(int)
        sn = _get(datasets, "surface_nodes").astype(np.int64)
        S = _get(datasets, "surface_shapes").astype(float)
        self.f = _get(datasets, "frequency_hz").astype(float)
        self.tab = mode_table(datasets)
        self.segs = _boundary_polylines(tri6)
        self.full = np.zeros((self.nodes.shape[0], 3, S.shape[2]))
        self.full[sn] = S
        src = datasets.datasets if hasattr(datasets, "datasets") else datasets
        self.has_web = "web_line_ry" in src and "web_line_shapes" in src
        if self.has_web:
            self.web_ry = _get(datasets, "web_line_ry").astype(float)
            self.web_U = _get(datasets, "web_line_shapes").astype(float)
        wn = np.unique(tri6[(part_el == 1)].ravel())
        self.wn = wn[self.nodes[wn, 1] > 0]
        if self.wn.size:
            self.wy0, self.wy1 = self.nodes[self.wn, 1].min(), self.nodes[self.wn, 1].max()
            self.wr1 = self.nodes[self.wn, 0].max()


def figure_name(target) -> str:
    n, m, d, part = target[:4]
    return (f"wheelset_mode_{n}_{m}_{d}_{part}.png" if n is not None
            else f"wheelset_mode_lowest_{part}{'_' + d if d else ''}.png")


def mode_figure(datasets, target, plt, geometry=None, comparison=None):
    """The figure of one target (see :func:`resolve_target`), or None when no mode exists.
    Not saved, not closed."""
    import matplotlib as mpl

    g = _Geometry(datasets) if geometry is None else geometry
    info = resolve_target(datasets, target, comparison)
    if info is None:
        return None
    n, m, d, part, title = target[:5]
    j = info["mode"]
    tab = g.tab
    lab = tab.loc[j, "label"]
    twins = twin_modes(datasets, j)
    twin = (f" (twin{'s' if len(twins) > 1 else ''} {', '.join(map(str, twins))}: the same "
            "mode on the other wheel)" if twins else "")
    note = f" — {info['note']}" if info["note"] else ""
    head = (f"{title}\nours: mode {j}{twin}, {lab}, {g.f[j]:.0f} Hz{note}\n"
            f"{_paper_text(g.f[j], info)}")
    idx, symbol, word = COMPONENTS[_family(tab, j, part)]
    is_wheel = part == "wheel" and g.wn.size > 0
    if is_wheel:
        fig = plt.figure(figsize=(11, 5.2), layout="constrained")
        ax1 = fig.add_subplot(1, 2, 1)
        pad = 0.1 * (g.wy1 - g.wy0)
        bbox = (g.wy0 - 3 * pad, g.wy1 + 2 * pad, 0.0, g.wr1 * 1.08)
    else:
        fig = plt.figure(figsize=(12, 4.6), layout="constrained")
        ax1 = fig.add_subplot(1, 1, 1)
        y = g.nodes[:, 1]
        bbox = (y.min() - 0.03, y.max() + 0.03, 0.0, g.nodes[:, 0].max() * 1.1)
    lc = _meridian(ax1, g.nodes, g.segs, g.full[:, :, j], bbox, "meridian section θ = 0 "
                   "(dashed undeformed; deformed, scaled)", component=idx)
    fig.colorbar(lc, ax=ax1, shrink=0.7, label=f"|{symbol}| ({word}) / max")
    if is_wheel and g.has_web:
        ax2 = fig.add_subplot(1, 2, 2, projection="3d")
        cmap = _wheel_3d(ax2, g.web_ry, g.web_U[:, :, j], int(tab.loc[j, "n"]), component=idx)
        ax2.set_title(f"+Y wheel (web + rim), colour: {word} displacement {symbol}", fontsize=9)
        sm = mpl.cm.ScalarMappable(norm=mpl.colors.Normalize(-1.0, 1.0), cmap=cmap)
        fig.colorbar(sm, ax=ax2, shrink=0.6, label=f"{symbol} ({word}) / max, signed")
    fig.suptitle(head, fontsize=9)
    return fig


def make_mode_figures(datasets, out_dir, targets=DEFAULT_TARGETS) -> list[Path]:
    """PNG per target (see :data:`DEFAULT_TARGETS` and :func:`resolve_target`) into
    ``out_dir`` (created): files ``wheelset_mode_<n>_<m>_<d>_<part>.png`` or
    ``wheelset_mode_lowest_<part>.png``.  A target with no mode at all is skipped (nothing
    written); a fallback is named in the title."""
    from railsqueal._plot import pyplot_into
    from railsqueal.wheelset.report import table6_comparison

    plt, out_dir = pyplot_into(out_dir)
    geometry = _Geometry(datasets)
    comparison = table6_comparison(datasets)
    paths = []
    for target in targets:
        fig = mode_figure(datasets, target, plt, geometry, comparison)
        if fig is None:
            continue
        paths.append(_save(fig, out_dir / figure_name(target)))
        plt.close(fig)
    return paths
