"""Stage helpers of ``railsqueal stability`` and ``railsqueal stability-table``: the analysis
of one simulation id as artifact datasets, and the table of all of them beside the
time-domain main peaks and the paper's Table 5. HDF5 and the command line stay in
:mod:`railsqueal.pipeline`."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from railsqueal.stability.coupled import Stability, analyse

__all__ = ["options", "run_analysis", "datasets", "stability_table", "write_table",
           "wheel_mode_labels", "squeal_map_frame", "squeal_map_figure", "write_squeal_map"]

def options(section: Mapping | None) -> dict:
    """The ``stability`` section over its schema defaults (config.schema.json)."""
    from railsqueal.config import section_defaults

    return {**section_defaults("stability"), **(section or {})}


def wheel_mode_labels(ws: Mapping) -> list[str]:
    """'(n, m, d)' labels of the wheelset modes (order n, index m, direction a/r/t)."""
    from railsqueal.io import dataset_array as get

    n = get(ws, "order_n")
    m = get(ws, "label_m")
    d = np.char.decode(get(ws, "label_direction").astype("S"), "ascii")
    part = np.char.decode(get(ws, "label_part").astype("S"), "ascii")
    return [f"({int(a)},{int(b)},{c}){'' if p == 'wheel' else ' ' + p}"
            for a, b, c, p in zip(n, m, d, part, strict=True)]


def run_analysis(system, states, dt: float, opts: Mapping,
                 f_max_default: float) -> tuple[Stability, float]:
    """The analysis and its CPU time (s)."""
    o = options(opts)
    f_max = float(o["f_max_hz"] if o["f_max_hz"] is not None else f_max_default)
    t0 = time.process_time()
    res = analyse(system, states, dt, f_max_hz=f_max, rail_screen=float(o["rail_screen"]),
                  max_iterations=int(o["max_iterations"]),
                  describe=max(int(o["least_damped"]), 50))
    res.info["f_max_hz"] = f_max
    return res, time.process_time() - t0


def datasets(res: Stability, labels: list[str]) -> dict:
    """Artifact datasets: (array, unit, description) per name."""
    lam = res.eigenvalues
    wm = res.wheel_mode
    lab = np.array([labels[i] if i >= 0 else "" for i in wm], dtype="S")
    el = res.elements
    return {
        "eigenvalue_real": (lam.real, "1/s", "growth rate σ = Re s of each eigenvalue (Im ≥ 0)"),
        "eigenvalue_imag": (lam.imag, "rad/s", "Im s"),
        "frequency_hz": (res.frequency_hz, "Hz", "Im s / 2π"),
        "damping_ratio": (res.damping_ratio, "1", "−Re s / |s|"),
        "rigid": (res.rigid.astype(np.int8), "1",
                  "1: from the wheelset's rigid-body cluster (neutral under constant Q_s)"),
        "unstable": ((lam.real > 0).astype(np.int8), "1", "1: Re s > 0"),
        "wheel_mode": (wm, "1", "dominant wheelset mode of the eigenvector (index)"),
        "wheel_mode_label": (lab, "1", "its label (n, m, a/r/t)"),
        "wheel_mode_share": (res.wheel_share, "1", "its share of the wheelset's modal energy"),
        "wheel_energy_fraction": (res.wheel_energy_fraction, "1",
                                  "wheelset energy / total structural energy"),
        "rail_mode": (res.rail_mode, "1", "dominant rail mode (index)"),
        "rail_side": (res.rail_side, "1", "its rail (0 inner, 1 outer)"),
        "contact_power": (res.contact_power, "1",
                          "tangential power into the mode per contact [inner, outer], "
                          "normalised by the sum of magnitudes (> 0 drives it)"),
        "start_pole": (res.start_pole, "1", "open-loop pole the zero was found from (index "
                       "into open_loop; −1: added by the argument-principle completion)"),
        "open_loop_real": (res.open_loop.real, "1/s", "open-loop poles of the structure"),
        "open_loop_imag": (res.open_loop.imag, "rad/s", "Im of the open-loop poles"),
        "contact/n_elements": (np.array([e.n_elements for e in el]), "1",
                               "[inner, outer] elements in contact"),
        "contact/n_slip": (np.array([e.n_slip for e in el]), "1", "elements in slip"),
        "contact/slip_margin": (np.array([e.slip_margin for e in el]), "1",
                                "smallest slip velocity of a slip element / the largest "
                                "(how far the nearest element is from sticking)"),
        "contact/stick_margin": (np.array([e.stick_margin for e in el]), "1",
                                 "smallest 1 − |q|/μp of a stick element (1: none sticks)"),
        "contact/spectral_radius": (np.array([e.spectral_radius for e in el]), "1",
                                    "max |eig| of the contact recursion (memory)"),
        "contact/steady_jacobian": (np.stack([e.steady() for e in el]), "N",
                                    "z → 1 limit: ∂(F1, F2)/∂(ξ1, ξ2, F3) (F3 column: 1)"),
    }


def _paper_main() -> dict[str, float]:
    from railsqueal.data import paper_table

    t5 = paper_table(5)
    out = {}
    for _, row in t5.iterrows():
        if str(row.get("main", "")).strip().lower() == "yes":
            out[str(row["simulation"])] = float(row["frequency_kHz"]) * 1e3
    return out


def stability_table(results: Mapping[str, Mapping], peaks: Mapping[str, float | None],
                    least_damped: int = 3):
    """One row per simulation: the unstable flexible eigenvalues (frequency, σ, dominant
    wheel mode, driving contact), the least-damped stable one, the rigid-body maximum, the
    contact margins, beside the time-domain main peak and the paper's Table 5 main frequency.
    ``results``: simulation id → datasets of the stability artifact."""
    import pandas as pd

    paper = _paper_main()
    rows = []
    for sim, d in results.items():
        re, f = np.asarray(d["eigenvalue_real"]), np.asarray(d["frequency_hz"])
        rigid = np.asarray(d["rigid"]).astype(bool)
        lab = [x.decode() if isinstance(x, bytes) else str(x) for x in d["wheel_mode_label"]]
        power = np.asarray(d["contact_power"])
        flex = ~rigid
        uns = np.nonzero(flex & (re > 0))[0]
        uns = uns[np.argsort(-re[uns])]
        stable = np.nonzero(flex & (re <= 0))[0]
        stable = stable[np.argsort(-re[stable])][:least_damped]

        def desc(i, f=f, re=re, lab=lab, power=power):
            drive = "inner" if power[i, 0] >= power[i, 1] else "outer"
            return f"{f[i]:.1f} Hz, σ = {re[i]:+.2f} 1/s, {lab[i]}, {drive}"

        tp = peaks.get(sim)
        rows.append({
            "simulation": sim,
            "unstable flexible eigenvalues": int(uns.size),
            "most unstable: frequency (Hz)": round(float(f[uns[0]]), 1) if uns.size else "",
            "most unstable: σ (1/s)": round(float(re[uns[0]]), 3) if uns.size else "",
            "unstable (frequency, σ, wheel mode, driving contact)":
                "; ".join(desc(i) for i in uns[:6]),
            "least damped stable (frequency, σ, wheel mode, driving contact)":
                "; ".join(desc(i) for i in stable),
            "rigid body: max σ (1/s)": round(float(re[rigid].max()), 3) if rigid.any() else "",
            "slip margin [inner, outer]": ", ".join(f"{v:.3g}" for v in d["contact/slip_margin"]),
            "time domain main peak (Hz)": "" if tp is None or not math.isfinite(tp)
            else round(float(tp), 1),
            "paper Table 5 main (Hz)": paper.get(sim, ""),
        })
    return pd.DataFrame(rows)


CAPTION = ("Linear stability of each simulation about the time-domain model's own start state "
           "(issue 13): the closed-loop eigenvalues s of the wheelset, both rails and both "
           "linearised non-steady contacts; σ = Re s is the growth rate (> 0: unstable, the "
           "onset of squeal), the frequency Im s/2π. Rigid-body eigenvalues are listed "
           "apart (neutral or slowly drifting under the constant axlebox forces Q_s). The "
           "time-domain main peak is that of the inner wheel's lateral force (spectrum "
           "stage); the paper's main frequency is Table 5 of Giner-Navarro et al. (2018).")


def write_table(frame, out_dir: Path, provenance: Mapping[str, str] | None = None,
                row_inputs: Mapping[str, str] | None = None) -> list[Path]:
    """results/tables/stability.{csv,md} (atomic); ``provenance`` is listed under the caption,
    and with ``row_inputs`` (simulation id -> content digest of its stability artifact) gives
    the CSV's provenance columns (:func:`railsqueal._tables.with_provenance_columns`)."""
    from railsqueal._tables import atomic_write_text, provenance_markdown, with_provenance_columns

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    table = with_provenance_columns(frame, provenance, row_inputs)
    csv = atomic_write_text(out_dir / "stability.csv", table.to_csv(index=False))
    lines = ["# Stability — unstable eigenvalues per simulation", "", CAPTION, "",
             *provenance_markdown(provenance), frame.to_markdown(index=False)]
    md = atomic_write_text(out_dir / "stability.md", "\n".join(lines) + "\n")
    return [csv, md]


def squeal_map_frame(results: Mapping[str, Mapping], entries: Mapping[str, Mapping]):
    """One row per map point: its operating values and the most unstable flexible eigenvalue
    (growth rate, frequency, wheel mode, driving contact), or the least-damped one when all are
    stable. ``results``: id → stability datasets; ``entries``: id → simulation entry."""
    import pandas as pd

    rows = []
    for sid, d in results.items():
        e = entries[sid]
        re, f = np.asarray(d["eigenvalue_real"]), np.asarray(d["frequency_hz"])
        flex = ~np.asarray(d["rigid"]).astype(bool)
        lab = [x.decode() if isinstance(x, bytes) else str(x) for x in d["wheel_mode_label"]]
        power = np.asarray(d["contact_power"])
        i = int(np.argmax(np.where(flex, re, -np.inf)))
        rows.append({
            "point": sid, "radius (m)": e["radius_m"], "friction (1)": e["friction"],
            "speed (km/h)": e["speed_kmh"],
            "added wheel axial damping ratio (1)": e.get("added_wheel_axial_damping", 0.0),
            "unstable flexible eigenvalues": int(np.count_nonzero(flex & (re > 0))),
            "max growth rate σ (1/s)": float(re[i]), "its frequency (Hz)": float(f[i]),
            "its wheel mode": lab[i],
            "driving contact": "inner" if power[i, 0] >= power[i, 1] else "outer",
        })
    return pd.DataFrame(rows)


def squeal_map_figure(frame, out_dir: Path) -> list[Path]:
    """Per added-damping value, the map radius × friction of the maximum growth rate (colour;
    > 0 unstable, outlined in black) with its frequency and growth rate written in each cell;
    the panels grow with the grid so that the cells stay readable. PNG + PDF."""
    from matplotlib.patches import Rectangle

    from railsqueal._plot import pyplot_into, save_png_pdf

    plt, out_dir = pyplot_into(out_dir)
    damp = sorted(frame["added wheel axial damping ratio (1)"].unique())
    n_r = int(frame["radius (m)"].nunique())
    n_mu = int(frame["friction (1)"].nunique())
    width, height = max(5.2, 0.95 * n_r + 2.6), max(4.2, 0.55 * n_mu + 1.6)
    fig, axes = plt.subplots(1, len(damp), figsize=(width * len(damp), height), squeeze=False)
    vmax = max(float(np.abs(frame["max growth rate σ (1/s)"]).max()), 1e-9)
    for ax, z in zip(axes[0], damp, strict=True):
        sub = frame[frame["added wheel axial damping ratio (1)"] == z]
        R = sorted(sub["radius (m)"].unique())
        mu = sorted(sub["friction (1)"].unique())
        grid = np.full((len(mu), len(R)), np.nan)
        for _, r in sub.iterrows():
            grid[mu.index(r["friction (1)"]), R.index(r["radius (m)"])] = \
                r["max growth rate σ (1/s)"]
        im = ax.imshow(grid, origin="lower", cmap="coolwarm", vmin=-vmax, vmax=vmax,
                       aspect="auto")
        for _, r in sub.iterrows():
            x, y = R.index(r["radius (m)"]), mu.index(r["friction (1)"])
            sigma = r["max growth rate σ (1/s)"]
            ax.text(x, y, f"{r['its frequency (Hz)']:.0f} Hz\n{sigma:+.2f} 1/s", ha="center",
                    va="center", fontsize=7)
            if sigma > 0:
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1.0, 1.0, fill=False,
                                       edgecolor="black", linewidth=1.2))
        ax.set_xticks(range(len(R)), [f"{v:g}" for v in R])
        ax.set_yticks(range(len(mu)), [f"{v:g}" for v in mu])
        ax.set_xlabel("curve radius R (m)")
        ax.set_ylabel("friction coefficient μ (1)")
        ax.set_title(f"Squeal map: max growth rate, added axial damping ζ = {z:g}")
        fig.colorbar(im, ax=ax, label="max growth rate σ of the flexible eigenvalues (1/s)")
    fig.tight_layout()
    paths = save_png_pdf(fig, out_dir, "squeal_map", 120)
    plt.close(fig)
    return paths


def write_squeal_map(frame, out_dir: Path) -> list[Path]:
    from railsqueal._tables import atomic_write_text

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv = atomic_write_text(out_dir / "squeal_map.csv", frame.to_csv(index=False))
    return [csv, *squeal_map_figure(frame, out_dir)]
