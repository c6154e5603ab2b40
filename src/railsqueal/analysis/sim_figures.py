"""Figures of the paper's Section 5 from the simulation and spectrum datasets (issue 12).

Each function takes already-read arrays (no artifact reading), draws with the headless
matplotlib of :func:`railsqueal._plot.pyplot_into` and writes PNG and PDF (atomically) of a
fixed size (``FIGSIZE`` inches at ``DPI``), returning the paths:

* :func:`fig5_lateral_force` — Fig. 5: F2 of the inner and outer wheel over the run;
* :func:`fig6_stick_slip` — Fig. 6: a few ms of |F_t| and μF3 per wheel with the slip phases
  shaded, and the adhesion/slip maps of the inner patch at one stick and one slip snapshot;
* :func:`fig7_spectrum` — Fig. 7: the amplitude spectrum of the inner wheel's F2, peaks
  annotated;
* :func:`fig9_rotating` — Fig. 9: rotating against non-rotating spectra, one panel per pair;
* :func:`squeal_overview` — Table 5 as a picture: main frequency and amplitude against μ for
  both radii, ours and the paper's;
* :func:`mode_figure_targets` — for Fig. 8, the targets of
  :func:`railsqueal.wheelset.figures.make_mode_figures` (which draws the mode shapes): the modes
  carrying, or nearest to, the main squeal peaks of Table 6.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from railsqueal._plot import pyplot_into, save_png_pdf
from railsqueal.analysis.peaks import PeakSet, phase_intervals, slip_phases
from railsqueal.analysis.spectrum import Spectrum
from railsqueal.contact.types import ADHESION, OUTSIDE, SLIP
from railsqueal.io import dataset_array

__all__ = ["FIGSIZE", "DPI", "fig5_lateral_force", "fig6_stick_slip", "fig7_spectrum",
           "fig9_rotating", "squeal_overview", "pick_snapshots", "mode_figure_targets"]

DPI = 120
FIGSIZE = {"fig5": (9.0, 5.0), "fig6": (10.0, 8.0), "fig7": (9.0, 6.5), "fig9": (9.0, 3.2),
           "overview": (10.0, 4.2)}
SIDES = ("inner", "outer")


def _save(fig, out_dir: Path, stem: str) -> list[Path]:
    """``stem``.png and ``stem``.pdf at the figures' DPI (:func:`railsqueal._plot.save_png_pdf`)."""
    return save_png_pdf(fig, out_dir, stem, DPI)


def _get(ds, name) -> np.ndarray:
    return dataset_array(ds, name)


def fig5_lateral_force(sim: Mapping, out_dir, sim_id: str,
                       transient_s: float | None = None) -> list[Path]:
    """Fig. 5: lateral contact force F2 (contact frame, rail on wheel) of both wheels, kN."""
    plt, out = pyplot_into(out_dir)
    t = _get(sim, "time_s").astype(float)
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=FIGSIZE["fig5"], layout="constrained")
    for ax, side in zip(axes, SIDES, strict=True):
        ax.plot(t, 1e-3 * _get(sim, f"{side}/F2"), lw=0.6)
        if transient_s is not None:
            ax.axvspan(t[0], t[0] + transient_s, color="0.85", label="transient (excluded)")
            ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel(f"F2 {side} wheel [kN]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(f"Simulation {sim_id}: lateral contact force (cf. the paper's Fig. 5)")
    paths = _save(fig, out, f"fig5_lateral_force_{sim_id}")
    plt.close(fig)
    return paths


def pick_snapshots(patch_status: np.ndarray, patch_t: np.ndarray,
                   window: tuple[float, float] | None = None) -> tuple[int, int]:
    """(stick, slip) snapshot indices: the snapshots with the smallest and the largest slip
    share of the contact area (inside ``window`` if any snapshot lies there)."""
    st = np.asarray(patch_status)
    area = (st != OUTSIDE).sum(axis=(1, 2)).astype(float)
    share = np.where(area > 0, (st == SLIP).sum(axis=(1, 2)) / np.maximum(area, 1), np.nan)
    idx = np.arange(st.shape[0])
    if window is not None:
        inside = (patch_t >= window[0]) & (patch_t <= window[1]) & np.isfinite(share)
        if inside.any():
            idx = idx[inside]
    valid = idx[np.isfinite(share[idx])]
    if valid.size == 0:
        return 0, 0
    return int(valid[np.argmin(share[valid])]), int(valid[np.argmax(share[valid])])


def _patch_map(ax, x1, x2, status, title):
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    cmap = ListedColormap(["white", "tab:blue", "tab:red"])
    norm = BoundaryNorm([OUTSIDE - 0.5, ADHESION - 0.5, SLIP - 0.5, SLIP + 0.5], cmap.N)
    ax.pcolormesh(1e3 * x1, 1e3 * x2, np.asarray(status).T, cmap=cmap, norm=norm,
                  shading="nearest")
    ax.set_xlabel("x1 rolling [mm]")
    ax.set_ylabel("x2 lateral [mm]")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.legend(handles=[Patch(color="tab:blue", label="adhesion"),
                       Patch(color="tab:red", label="slip")], fontsize=7, loc="upper right")


def _patch_axis(sim, side, name, j):
    x = _get(sim, f"patch/{side}/{name}").astype(float)
    return x[j] if x.ndim == 2 else x


def fig6_stick_slip(sim: Mapping, out_dir, sim_id: str, *, start_s: float | None = None,
                    duration_s: float = 0.005, tolerance: float = 0.01) -> list[Path]:
    """Fig. 6: |F_t| and μF3 of both wheels over ``duration_s`` from ``start_s`` (default: the
    last ``duration_s`` of the record), slip phases (|F_t| at the bound, see
    :func:`railsqueal.analysis.peaks.slip_phases`) shaded, and the inner patch's adhesion/slip
    map at a stick and a slip snapshot (the paper's steps 1 and 2), if patch data exist."""
    plt, out = pyplot_into(out_dir)
    t = _get(sim, "time_s").astype(float)
    t0 = float(t[-1] - duration_s) if start_s is None else float(start_s)
    t0 = max(t0, float(t[0]))
    win = (t >= t0) & (t <= t0 + duration_s)
    src = sim.datasets if hasattr(sim, "datasets") else sim
    has_patch = "patch/time_s" in src and "patch/inner/status" in src
    fig = plt.figure(figsize=FIGSIZE["fig6"], layout="constrained")
    grid = fig.add_gridspec(3 if has_patch else 2, 2)
    snaps = None
    if has_patch:
        pt = _get(sim, "patch/time_s").astype(float)
        status = _get(sim, "patch/inner/status")
        snaps = pick_snapshots(status, pt, (t0, t0 + duration_s))
    # the paper's step 1 is a stick snapshot; a run in full slip (a saturated wheel) has none
    stick_name = ("stick" if snaps is None or (np.asarray(status[snaps[0]]) == ADHESION).any()
                  else "least slip (no adhesion in any snapshot)")
    for row, side in enumerate(SIDES):
        ax = fig.add_subplot(grid[row, :])
        ft = _get(sim, f"{side}/tangential_force").astype(float)
        bound = _get(sim, f"{side}/traction_bound").astype(float)
        sf = _get(sim, f"{side}/slip_fraction") if f"{side}/slip_fraction" in src else None
        slip = slip_phases(ft[win], bound[win], None if sf is None else sf[win], tolerance)
        tm = 1e3 * t[win]
        for k, (a, b) in enumerate(phase_intervals(tm, slip)):
            ax.axvspan(a, b, color="tab:red", alpha=0.15, lw=0,
                       label="slip phase" if k == 0 else None)
        ax.plot(tm, 1e-3 * ft[win], lw=1.0, label="|F_t|")
        ax.plot(tm, 1e-3 * bound[win], lw=1.0, ls="--", label="μF3 (traction bound)")
        if snaps is not None and side == "inner":
            names = ("1 (stick)", "2 (slip)") if snaps[0] != snaps[1] else ("1, 2", "")
            for j, name in zip(snaps, names, strict=True):
                ax.axvline(1e3 * pt[j], color="k", lw=0.8, ls=":")
                ax.annotate(name, (1e3 * pt[j], 1.0), xycoords=("data", "axes fraction"),
                            fontsize=8, va="top", ha="left")
        ax.set_xlabel("time t [ms]")
        ax.set_ylabel(f"{side} wheel force [kN]")
        ax.legend(fontsize=7, loc="lower right", ncols=3)
        ax.grid(alpha=0.3)
    if snaps is not None:
        for col, (j, name) in enumerate(zip(snaps, (f"step 1: {stick_name}", "step 2: slip"),
                                            strict=True)):
            ax = fig.add_subplot(grid[2, col])
            _patch_map(ax, _patch_axis(sim, "inner", "x1", j), _patch_axis(sim, "inner", "x2", j),
                       status[j], f"inner patch, {name}, t = {1e3 * pt[j]:.3f} ms")
    fig.suptitle(f"Simulation {sim_id}: stick/slip of the tangential force "
                 "(cf. the paper's Fig. 6)")
    paths = _save(fig, out, f"fig6_stick_slip_{sim_id}")
    plt.close(fig)
    return paths


def _spectrum_axes(ax, spec: Spectrum, label: str, max_frequency_hz: float, **kw):
    sel = spec.frequency_hz <= max_frequency_hz
    ax.plot(1e-3 * spec.frequency_hz[sel], spec.amplitude[sel], lw=0.8, label=label, **kw)
    ax.set_xlabel("frequency f [kHz]")
    ax.set_ylabel("amplitude [kN]")
    ax.set_xlim(0.0, 1e-3 * max_frequency_hz)
    ax.grid(alpha=0.3)


def fig7_spectrum(spec: Spectrum, peaks: PeakSet, out_dir, sim_id: str, *,
                  max_frequency_hz: float = 10000.0, harmonics=(),
                  prominence_db: float | None = None) -> list[Path]:
    """Fig. 7: amplitude spectrum of the inner wheel's F2 with the tonal peaks annotated (kHz,
    kN; the main peak bold), linear as the paper's and in dB re 1 kN with the broadband floor
    (and the detection threshold floor + ``prominence_db``); ``harmonics`` (dicts of
    :func:`railsqueal.analysis.peaks.harmonic_relations`) mark multiples as "×k"."""
    plt, out = pyplot_into(out_dir)
    fig, (ax, ax_db) = plt.subplots(2, 1, sharex=True, figsize=FIGSIZE["fig7"],
                                    layout="constrained")
    _spectrum_axes(ax, spec, "F2 inner wheel", max_frequency_hz)
    sel = spec.frequency_hz <= max_frequency_hz
    fk = 1e-3 * spec.frequency_hz[sel]
    tiny = np.finfo(float).tiny
    ax_db.plot(fk, 20 * np.log10(np.maximum(spec.amplitude[sel], tiny)), lw=0.6,
               label="F2 inner wheel")
    if peaks.floor.size == spec.frequency_hz.size:
        floor_db = 20 * np.log10(np.maximum(peaks.floor[sel], tiny))
        ax_db.plot(fk, floor_db, lw=0.8, color="0.4", label="broadband floor (running median)")
        if prominence_db is not None:
            ax_db.plot(fk, floor_db + prominence_db, lw=0.6, ls=":", color="0.4",
                       label=f"floor + {prominence_db:g} dB (detection threshold)")
    # at most 120 dB below the strongest line: a (numerically) constant force has bins at the
    # round-off level, hundreds of dB down, which would flatten the rest of the panel
    levels = 20 * np.log10(np.maximum(spec.amplitude[sel], tiny))
    if levels.size:
        lo, hi = ax_db.get_ylim()
        ax_db.set_ylim(max(lo, float(levels.max()) - 120.0), hi)
    ax_db.set_xlabel("frequency f [kHz]")
    ax_db.set_ylabel("amplitude [dB re 1 kN]")
    ax_db.grid(alpha=0.3)
    mult = {h["multiple"]: h for h in harmonics if h["base"] >= 0}
    for i, (f, a) in enumerate(zip(peaks.frequency_hz, peaks.amplitude, strict=True)):
        text = f"{f / 1e3:.2f} kHz\n{a:.3g} kN"
        if i in mult:
            text += f"\n×{mult[i]['order']} of {mult[i]['base_hz'] / 1e3:.2f}"
        ax.annotate(text, (f / 1e3, a), xytext=(4, 4), textcoords="offset points", fontsize=7,
                    fontweight="bold" if i == peaks.main else "normal")
        color = "tab:red" if i == peaks.main else "tab:orange"
        ax.plot(f / 1e3, a, "v", color=color, ms=5)
        ax_db.plot(f / 1e3, 20 * np.log10(max(a, tiny)), "v", color=color, ms=5)
    if len(peaks):
        ax.set_ylim(0.0, 1.3 * float(np.max(peaks.amplitude)))
    ax.legend(fontsize=8, loc="upper right")
    ax_db.legend(fontsize=7, loc="upper right")
    ax.set_title(f"Simulation {sim_id}: spectrum of the inner wheel's lateral force "
                 "(cf. the paper's Fig. 7)", fontsize=10)
    paths = _save(fig, out, f"fig7_spectrum_{sim_id}")
    plt.close(fig)
    return paths


def fig9_rotating(pairs: Mapping[str, tuple[Spectrum, Spectrum]], out_dir, *,
                  max_frequency_hz: float = 10000.0) -> list[Path]:
    """Fig. 9: for each ``label -> (rotating, non-rotating)`` pair of inner-F2 spectra one panel
    with both."""
    plt, out = pyplot_into(out_dir)
    n = max(1, len(pairs))
    w, h = FIGSIZE["fig9"]
    fig, axes = plt.subplots(n, 1, figsize=(w, h * n), layout="constrained", squeeze=False)
    for ax, (label, (rot, still)) in zip(axes[:, 0], pairs.items(), strict=False):
        _spectrum_axes(ax, rot, "rotating wheelset", max_frequency_hz)
        _spectrum_axes(ax, still, "non-rotating wheelset", max_frequency_hz, alpha=0.8)
        ax.set_title(f"Simulation {label}: inner wheel F2", fontsize=9)
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle("Rotating against non-rotating wheelset (cf. the paper's Fig. 9)")
    paths = _save(fig, out, "fig9_rotating_vs_nonrotating")
    plt.close(fig)
    return paths


def squeal_overview(table5, out_dir) -> list[Path]:
    """Main squeal frequency and amplitude against μ for both radii, ours (filled) and the
    paper's (open), from the Table 5 frame of :func:`railsqueal.analysis.squeal_tables.table5`."""
    plt, out = pyplot_into(out_dir)
    fig, (ax_f, ax_a) = plt.subplots(1, 2, figsize=FIGSIZE["overview"], layout="constrained")
    base = table5[~table5["simulation"].astype(str).str.contains("-")]  # no variants
    for k, (radius, grp) in enumerate(base.groupby("radius_m")):
        grp = grp.sort_values("friction")
        color = f"C{k}"
        for ax, what in ((ax_f, "main_frequency_kHz"), (ax_a, "main_amplitude_kN")):
            ax.plot(grp["friction"], grp[f"ours_{what}"], "o-", color=color,
                    label=f"ours, R = {radius:.0f} m")
            ax.plot(grp["friction"], grp[f"paper_{what}"], "s--", color=color, mfc="none",
                    label=f"paper, R = {radius:.0f} m")
    ax_f.set_ylabel("main squeal frequency [kHz]")
    ax_a.set_ylabel("main peak amplitude [kN]")
    for ax in (ax_f, ax_a):
        ax.set_xlabel("friction coefficient μ [1]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax_a.set_title("amplitudes: the paper's normalisation is not stated", fontsize=9)
    fig.suptitle("Squeal across the simulations: inner wheel F2 (Table 5 as a picture)")
    paths = _save(fig, out, "squeal_overview")
    plt.close(fig)
    return paths


def mode_figure_targets(table6) -> tuple:
    """Fig. 8 targets ``(n, m, direction, part, title, info)`` for
    :func:`railsqueal.wheelset.figures.make_mode_figures`: per main peak of the Table 6 frame
    (:func:`railsqueal.analysis.squeal_tables.table6`) the carrier mode, else the nearest one;
    each label once.  ``info`` fixes the mode index Table 6 names (so that the figure shows the
    same one of a twin pair) and carries the paper's frequency of the matched Table 6 row (its
    bracketed mode frequency, else its squeal frequency) and label."""
    import pandas as pd

    from railsqueal.wheelset.report import parse_paper_label

    rows = table6[(table6["peak"] == "main") & (table6["rank"] == 1)]
    out, seen = [], set()
    for _, r in rows.iterrows():
        carrier = isinstance(r["carrier_label"], str) and r["carrier_label"] not in ("",
                                                                                  "rigid")
        label = r["carrier_label"] if carrier else r["label"]
        mode = r["carrier_mode"] if carrier else r["mode"]
        try:
            lab = parse_paper_label(label)
        except ValueError:
            continue
        if lab["n"] is None or label in seen:
            continue
        seen.add(label)
        paper_hz = r["paper_mode_frequency_hz"]
        if not np.isfinite(paper_hz):
            paper_hz = r["paper_squeal_frequency_hz"]
        info = {"mode": int(mode) if pd.notna(mode) else -1,
                "paper_hz": float(paper_hz),
                "paper_label": str(r["paper_mode"]) if np.isfinite(paper_hz) else "",
                "paper_source": "the paper's Table 6 row of this peak (table6_modes)"}
        out.append((lab["n"], lab["m"], lab["direction"], lab["part"],
                    f"Fig. 8: {label}, main squeal peak {r['squeal_frequency_hz']:.0f} Hz of "
                    f"Simulation {r['simulation']} ({'carrier' if carrier else 'nearest'} "
                    "mode of Table 6)", info))
    return tuple(out)
