"""Runners of the post-processing stages (issue 12): spectra, Tables 5–6, Section 5 figures.

Thin: each takes already-read datasets (``{name: array}`` from
:func:`railsqueal.io.read_artifact`, or a stage's ``{name: (array, units, description)}``) and
the ``analysis`` options (defaults :data:`DEFAULTS`, equal to the ``analysis`` section of the
config schema); :mod:`railsqueal.pipeline` reads and writes the artifacts.

* :func:`run_spectrum` — datasets of ``results/spectra/{S}.h5`` from one simulation artifact
  (layout in its docstring);
* :func:`write_squeal_tables` — Tables 5 and 6 (CSV, Markdown, HTML) from the spectra of all runs;
* :func:`make_simulation_figures` — Figs. 5, 6, 7 of one simulation;
* :func:`make_comparison_figures` — Fig. 9 (rotating vs non-rotating pairs) and the overview;
* :func:`make_mode_figures` — Fig. 8: the wheelset stage's mode-shape figures of the modes
  carrying the main peaks.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from railsqueal.analysis import peaks as pk
from railsqueal.analysis import sim_figures as figs
from railsqueal.analysis import spectrum as sp
from railsqueal.analysis import squeal_tables as st
from railsqueal.io import dataset_array

__all__ = ["DEFAULTS", "SCHEMA", "options", "run_spectrum", "write_squeal_tables",
           "make_simulation_figures", "make_comparison_figures", "make_mode_figures",
           "nonrotating_pairs"]

SCHEMA = "railsqueal.spectrum/1"
SIDES = ("inner", "outer")
#: Defaults of the ``analysis`` config section (schemas/config.schema.json; tested equal).
DEFAULTS = {
    "transient_s": None,
    "transient_blocks": sp.TRANSIENT_BLOCKS,
    "transient_tolerance": sp.TRANSIENT_TOLERANCE,
    "max_transient_fraction": sp.MAX_TRANSIENT_FRACTION,
    "window": "hann",
    "welch_segment_s": 0.05,
    "signals": ["F2", "F3"],
    **pk.DEFAULTS,
    "stick_slip_tolerance": 0.01,
    "zoom_duration_s": 0.005,
    "zoom_start_s": None,
    **st.DEFAULTS,
    "nonrotating_pairs": {},
}
_PEAK_KEYS = tuple(pk.DEFAULTS)


def options(opts: Mapping | None) -> dict:
    """The ``analysis`` options with defaults; ValueError for an unknown key."""
    return pk.merge_options(DEFAULTS, opts, "analysis.")


def _has(ds, name) -> bool:
    src = ds.datasets if hasattr(ds, "datasets") else ds
    return name in src


def _transient(t, sim, o) -> tuple[float, bool]:
    if o["transient_s"] is not None:
        return float(o["transient_s"]), False
    ends = [sp.detect_transient(t, dataset_array(sim, f"{side}/{sig}"),
                                n_blocks=int(o["transient_blocks"]),
                                tolerance=float(o["transient_tolerance"]),
                                max_fraction=float(o["max_transient_fraction"]))
            for side in SIDES for sig in o["signals"]]
    return max(ends), True


def _modal_shares(sim, t_start: float, freqs: np.ndarray, window: str) -> dict:
    """Modal kinetic-energy shares of the wheelset modes at the given frequencies (the modal
    coordinates are mass-normalised, so at one frequency the energy of mode j is ∝ |Q_j|²;
    summed over the three bins around the frequency to be insensitive to scalloping)."""
    tq = dataset_array(sim, "modal/time_s").astype(float)
    q = dataset_array(sim, "modal/wheelset_q").astype(float)
    keep = tq >= t_start - 1e-12
    if keep.sum() < 8:
        keep = np.ones_like(tq, dtype=bool)
    spec = sp.amplitude_spectrum(q[keep], sp.uniform_rate(tq[keep]), window=window)
    power = spec.amplitude**2
    shares = np.full((freqs.size, q.shape[1]), np.nan)
    for i, f in enumerate(freqs):
        k = int(round(f / spec.resolution_hz))
        if 1 <= k < power.shape[0] - 1:
            e = power[k - 1:k + 2].sum(axis=0)
            shares[i] = e / e.sum() if e.sum() > 0 else np.nan
    src = getattr(sim, "datasets", sim)
    if "modal/wheelset_mode_index" in src and "modal/wheelset_modes_in_basis" in src:
        # the dynamic modes' columns in the modes artifact's basis (dynamics.dynamic_f_max_hz:
        # the quasi-static ones have no dynamic coordinate and get share 0)
        idx = dataset_array(sim, "modal/wheelset_mode_index").astype(np.int64)
        n_basis = int(dataset_array(sim, "modal/wheelset_modes_in_basis"))
        if n_basis != q.shape[1]:
            full = np.where(np.isfinite(shares).all(axis=1, keepdims=True), 0.0, np.nan)
            full = np.repeat(full, n_basis, axis=1)
            full[:, idx] = shares
            shares = full
    return {
        "inner/F2/peaks/modal_energy_share": (shares, "1", "share of each wheelset mode in "
                                              "the modal kinetic energy at each inner F2 peak"),
        "modal/rms": (np.sqrt(np.mean((q[keep] - q[keep].mean(axis=0)) ** 2, axis=0)),
                      "kg^0.5 m", "RMS of each modal coordinate over the analysis window"),
    }


def run_spectrum(sim_datasets: Mapping, attrs: Mapping, opts: Mapping | None = None) -> dict:
    """Spectra, Welch PSDs, tonal peaks, harmonic relations and stick/slip statistics of one
    simulation artifact (schema ``railsqueal.simulation/1``); returns ``{name: (array, units,
    description)}`` for ``results/spectra/{S}.h5`` (schema :data:`SCHEMA`).

    Layout, for each side in (inner, outer) and signal X in ``signals`` (default F2, F3):
    ``{side}/{X}/frequency_hz|amplitude|mean|window|n_samples|sample_rate_hz`` (amplitude
    spectrum, kN), ``{side}/{X}/psd_frequency_hz|psd`` (Welch, kN²/Hz), ``{side}/{X}/floor`` and
    ``{side}/{X}/peaks/frequency_hz|amplitude|bin|level_db|bandwidth_hz|is_main|resolution_hz``,
    ``{side}/{X}/harmonics/base|multiple|order|deviation_hz`` (base −1: the stick/slip cycle
    rate), ``{side}/slip_time_fraction``, ``{side}/stick_slip_cycle_hz``;
    ``analysis/transient_s|transient_detected|t_start_s|t_end_s``; with modal data
    ``inner/F2/peaks/modal_energy_share`` (n_peaks, n_modes) and ``modal/rms``.
    """
    o = options(opts)
    t = dataset_array(sim_datasets, "time_s").astype(float)
    fs = sp.uniform_rate(t)
    transient, detected = _transient(t, sim_datasets, o)
    mask = sp.analysis_window(t, transient)
    tw = t[mask]
    out: dict = {
        "analysis/transient_s": (np.asarray(transient), "s", "start-up transient excluded "
                                 "from the spectra (from the start of the record)"),
        "analysis/transient_detected": (np.asarray(int(detected), dtype=np.int8), "1",
                                        "1: detected (spectrum.detect_transient), 0: given"),
        "analysis/t_start_s": (np.asarray(tw[0]), "s", "first sample analysed"),
        "analysis/t_end_s": (np.asarray(tw[-1]), "s", "last sample analysed"),
    }
    peak_opts = {k: o[k] for k in _PEAK_KEYS}
    peak_opts["max_frequency_hz"] = min(float(o["max_frequency_hz"]), 0.5 * fs)
    main_peaks = None
    for side in SIDES:
        slip = pk.slip_phases(
            dataset_array(sim_datasets, f"{side}/tangential_force")[mask],
            dataset_array(sim_datasets, f"{side}/traction_bound")[mask],
            dataset_array(sim_datasets, f"{side}/slip_fraction")[mask]
            if _has(sim_datasets, f"{side}/slip_fraction") else None,
            float(o["stick_slip_tolerance"]))
        if _has(sim_datasets, f"{side}/in_contact"):
            slip &= dataset_array(sim_datasets, f"{side}/in_contact")[mask] != 0
        if _has(sim_datasets, f"{side}/contact_loss"):  # the simulation stage's name
            slip &= dataset_array(sim_datasets, f"{side}/contact_loss")[mask] == 0
        cycle = pk.cycle_frequency(tw, slip)
        out[f"{side}/slip_time_fraction"] = (np.asarray(slip.mean()), "1", "share of the "
                                             "analysis window in slip (|F_t| at μF3)")
        out[f"{side}/stick_slip_cycle_hz"] = (np.asarray(cycle), "Hz", "stick->slip "
                                              "transitions per second in the analysis window")
        for sig in o["signals"]:
            prefix = f"{side}/{sig}"
            x = dataset_array(sim_datasets, prefix).astype(float)[mask]
            spec = sp.amplitude_spectrum(x, fs, window=o["window"], scale=1e-3)
            out.update(spec.to_datasets(prefix, "kN", f"{sig} on the {side} wheel"))
            fw, pw = sp.welch_psd(x, fs, segment_s=float(o["welch_segment_s"]),
                                  window=o["window"], scale=1e-3)
            out[f"{prefix}/psd_frequency_hz"] = (fw, "Hz", "Welch PSD frequencies")
            out[f"{prefix}/psd"] = (pw, "kN^2/Hz", f"Welch PSD of {sig} on the {side} wheel")
            peaks = pk.find_tonal_peaks(spec, **peak_opts)
            out.update(peaks.to_datasets(prefix, "kN"))
            rel = pk.harmonic_relations(peaks.frequency_hz, peaks.resolution_hz,
                                        float(o["harmonic_tolerance_bins"]),
                                        fundamentals=[cycle] if cycle > 0 else None)
            for name, units in (("base", "1"), ("multiple", "1"), ("order", "1"),
                                ("deviation_hz", "Hz")):
                out[f"{prefix}/harmonics/{name}"] = (
                    np.asarray([r[name] for r in rel], dtype=float if units == "Hz" else int),
                    units, f"harmonic relations f_multiple ≈ order · f_base: {name}")
            if prefix == st.PEAK_PREFIX:
                main_peaks = peaks
    if main_peaks is not None and _has(sim_datasets, "modal/wheelset_q"):
        out.update(_modal_shares(sim_datasets, float(tw[0]), main_peaks.frequency_hz,
                                 o["window"]))
    return out


def _harmonics(ds, prefix) -> list[dict]:
    if not _has(ds, f"{prefix}/harmonics/base"):
        return []
    cols = {n: dataset_array(ds, f"{prefix}/harmonics/{n}").reshape(-1)
            for n in ("base", "multiple", "order")}
    f = dataset_array(ds, f"{prefix}/peaks/frequency_hz").reshape(-1)
    return [{"base": int(b), "multiple": int(m), "order": int(k),
             "base_hz": float(f[int(b)]) if b >= 0 else float("nan")}
            for b, m, k in zip(cols["base"], cols["multiple"], cols["order"], strict=True)]


def write_squeal_tables(spectra: Mapping[str, Mapping], sim_attrs: Mapping[str, Mapping],
                        modes: Mapping, out_dir, opts: Mapping | None = None,
                        provenance: Mapping[str, str] | None = None,
                        row_inputs: Mapping[str, str] | None = None) -> list[Path]:
    """Tables 5 and 6 (``table5_squeal_peaks``, ``table6_modes``; CSV, Markdown, HTML) into
    ``out_dir`` from the spectra (simulation id -> :func:`run_spectrum` datasets), the
    simulations' root attributes and the wheelset-modes datasets; ``provenance`` and
    ``row_inputs`` (simulation id -> its spectrum's content digest) are recorded in them."""
    o = options(opts)
    tab_opts = {k: o[k] for k in st.DEFAULTS}
    frames = {"table5_squeal_peaks": st.table5(spectra, sim_attrs, tab_opts),
              "table6_modes": st.table6(spectra, sim_attrs, modes, tab_opts)}
    return st.write_tables(frames, Path(out_dir), provenance=provenance, row_inputs=row_inputs)


def make_simulation_figures(sim_id: str, sim_datasets: Mapping, spectrum_datasets: Mapping,
                            out_dir, opts: Mapping | None = None) -> list[Path]:
    """Figs. 5, 6 and 7 of one simulation (PNG + PDF) into ``out_dir``."""
    o = options(opts)
    transient = float(dataset_array(spectrum_datasets, "analysis/transient_s"))
    paths = figs.fig5_lateral_force(sim_datasets, out_dir, sim_id, transient_s=transient)
    paths += figs.fig6_stick_slip(sim_datasets, out_dir, sim_id, start_s=o["zoom_start_s"],
                                  duration_s=float(o["zoom_duration_s"]),
                                  tolerance=float(o["stick_slip_tolerance"]))
    prefix = st.PEAK_PREFIX
    paths += figs.fig7_spectrum(sp.Spectrum.from_datasets(spectrum_datasets, prefix),
                                pk.PeakSet.from_datasets(spectrum_datasets, prefix), out_dir,
                                sim_id, max_frequency_hz=float(o["max_frequency_hz"]),
                                harmonics=_harmonics(spectrum_datasets, prefix),
                                prominence_db=float(o["prominence_db"]))
    return paths


def nonrotating_pairs(sim_attrs: Mapping[str, Mapping], explicit: Mapping | None = None
                      ) -> dict[str, str]:
    """rotating id -> non-rotating id: ``explicit`` pairs, else every variant ``X-…`` whose
    attributes say ``rotating_wheelset`` is false (or whose suffix is ``norot``) with its base
    ``X``, when both were run."""
    if explicit:
        return {str(k): str(v) for k, v in explicit.items()
                if k in sim_attrs and v in sim_attrs}
    out = {}
    for sim, attrs in sim_attrs.items():
        base, _, suffix = str(sim).partition("-")
        still = attrs.get("rotating_wheelset") in (False, 0) or suffix == "norot"
        if suffix and still and base in sim_attrs:
            out[base] = sim
    return out


def make_comparison_figures(spectra: Mapping[str, Mapping], sim_attrs: Mapping[str, Mapping],
                            out_dir, opts: Mapping | None = None) -> list[Path]:
    """Fig. 9 (for the rotating/non-rotating pairs, if any) and the squeal overview."""
    o = options(opts)
    paths = []
    pairs = nonrotating_pairs(sim_attrs, o["nonrotating_pairs"])
    pairs = {a: b for a, b in pairs.items() if a in spectra and b in spectra}
    if pairs:
        spec = {a: (sp.Spectrum.from_datasets(spectra[a], st.PEAK_PREFIX),
                    sp.Spectrum.from_datasets(spectra[b], st.PEAK_PREFIX))
                for a, b in pairs.items()}
        paths += figs.fig9_rotating(spec, out_dir,
                                    max_frequency_hz=float(o["max_frequency_hz"]))
    t5 = st.table5(spectra, sim_attrs, {k: o[k] for k in st.DEFAULTS})
    paths += figs.squeal_overview(t5, out_dir)
    return paths


def make_mode_figures(spectra: Mapping[str, Mapping], sim_attrs: Mapping[str, Mapping],
                      modes: Mapping, out_dir, opts: Mapping | None = None) -> list[Path]:
    """Fig. 8: :func:`railsqueal.wheelset.figures.make_mode_figures` (PNG) for the modes that
    carry (or are nearest to) the main squeal peaks of Table 6."""
    from railsqueal.wheelset.figures import make_mode_figures as draw

    o = options(opts)
    t6 = st.table6(spectra, sim_attrs, modes, {k: o[k] for k in st.DEFAULTS})
    targets = figs.mode_figure_targets(t6)
    return draw(modes, out_dir, targets) if targets else []
