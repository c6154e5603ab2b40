"""The paper's Tables 5 and 6 regenerated from our spectra, ours beside the paper's (issue 12).

Pure functions over already-read datasets (no file reading; :func:`write_tables` writes the
CSV and Markdown files).  Inputs:

* ``spectra``: simulation id -> the ``spectrum`` stage datasets (:func:`railsqueal.analysis.
  stage.run_spectrum`, as returned or as read back), of which the inner wheel's lateral force
  peaks ``inner/F2/peaks/…`` and their modal energy shares ``inner/F2/peaks/modal_energy_share``
  are used;
* ``sim_info``: simulation id -> root attributes of the simulation artifact (``radius_m``,
  ``friction``, ``angular_velocity_rad_s``, ``rotating_wheelset``: a non-rotating run's modes
  are not split, whatever its Ω);
* ``modes``: the ``wheelset-modes`` datasets (``results/wheelset/modes.h5``).

**Table 5** (one row per simulation of the paper's Table 5, ours where run): the main squeal
frequency of the inner wheel's F2 and its amplitude, the secondary peaks, the paper's values,
the differences and a verdict.  Frequencies agree when within the paper's rounding (Table 5 is
given in kHz to one decimal: ±``paper_rounding_hz`` = 50 Hz) plus one bin of our resolution.
Amplitudes are compared with the caveat that the paper does not state its normalisation.

**Table 6** (one row per (simulation, peak of ours, rank of the nearest wheelset modes)): each
mode's label (n, m, a/r/t), its frequency on the non-rotating wheelset, its forward and
backward frequencies *as seen at the contact* of the wheelset spinning at the simulation's Ω
(:func:`railsqueal.wheelset.rotation.spin_eigenvalues`, solved per circumferential order n, the
block structure of A and D), the branch nearest to the peak and the difference; the mode that
*carries* the peak (largest share of the modal kinetic energy at the peak frequency, cos/sin
partners summed); the paper's Table 6 row of that simulation within the tolerance, and whether
our label is the paper's.  Paper rows no peak of ours matches are listed at the end.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from railsqueal import _tables as tf
from railsqueal.analysis.peaks import PeakSet
from railsqueal.analysis.tables import _relative
from railsqueal.data import paper_table
from railsqueal.io import dataset_array
from railsqueal.wheelset.report import mode_table, paper_table6, parse_paper_label
from railsqueal.wheelset.rotation import spin_eigenvalues

__all__ = ["DEFAULTS", "PAPER_ORDER", "rotating_mode_frequencies", "table5", "table6",
           "write_tables", "paper_peaks", "CAPTIONS", "SPECS", "AMPLITUDE_TOLERANCE_PERCENT"]

#: Table options (the ``analysis`` config section).
DEFAULTS = {"paper_rounding_hz": 50.0, "nearest_modes": 3, "table6_peaks": "all"}
#: Row order of the paper's Table 5 (R = 120 m, then 500 m; μ increasing).
PAPER_ORDER = ("V", "VI", "III", "IV", "VII", "II", "I", "VIII")
PEAK_PREFIX = "inner/F2"
#: Tolerance of the amplitude flag of Table 5, % of the paper's (indicative only: the paper
#: does not state its normalisation).
AMPLITUDE_TOLERANCE_PERCENT = 50.0
AMPLITUDE_CAVEAT = ("the paper does not state its amplitude normalisation; ours: single-sided "
                    "amplitude spectrum, Hann, amplitude-corrected (docs/theory/spectra.md)")
CAPTIONS = {
    "table5_squeal_peaks": (
        "Main squeal frequencies of the inner wheel's lateral contact force F2 (contact frame) "
        "per simulation, ours beside the paper's Table 5 (Giner-Navarro et al. 2018). "
        "Frequencies agree within the paper's 0.1 kHz rounding plus one bin of ours. "
        f"Amplitudes: {AMPLITUDE_CAVEAT}."),
    "table6_modes": (
        "Wheelset modes nearest to our squeal peaks (inner F2), ours beside the paper's Table 6. "
        "forward/backward: frequencies seen at the contact of the wheelset spinning at the "
        "simulation's Ω (free spinning wheelset, Eq. (2) without yaw; "
        "railsqueal.wheelset.rotation.spin_eigenvalues); difference = squeal − nearest branch. "
        "carrier: the mode with the largest share of the modal kinetic energy at the peak. "
        "Our (n,0,a) wheel series differs from the paper's labels (docs/validation/wheelset.md), "
        "so label differences are expected."),
}


def _options(opts) -> dict:
    out = dict(DEFAULTS)
    for key, value in (opts or {}).items():
        if key in DEFAULTS:
            out[key] = value
    if out["table6_peaks"] not in ("all", "main"):
        raise ValueError(f"table6_peaks={out['table6_peaks']!r}: expected 'all' or 'main'")
    return out


def _base(sim_id: str) -> str:
    return str(sim_id).split("-")[0]


def _tolerance(o, resolution_hz: float) -> float:
    return float(o["paper_rounding_hz"]) + float(resolution_hz)


def _khz(values) -> str:
    return "; ".join(f"{v / 1e3:.2f}" for v in values)


def paper_peaks() -> dict[str, dict]:
    """The paper's Table 5 per simulation: radius_m, friction, main (Hz, kN) or None, and the
    secondary frequencies (Hz)."""
    out: dict[str, dict] = {}
    for _, r in paper_table(5).iterrows():
        d = out.setdefault(str(r["simulation"]), {"radius_m": float(r["radius_m"]),
                                                  "friction": float(r["friction"]),
                                                  "main": None, "secondary": []})
        if not np.isfinite(r["frequency_kHz"]):
            continue
        f = 1e3 * float(r["frequency_kHz"])
        if str(r["main"]).strip() == "yes":
            d["main"] = (f, float(r["amplitude_kN"]))
        else:
            d["secondary"].append(f)
    return out


def _peaks(spectrum) -> PeakSet:
    return PeakSet.from_datasets(spectrum, PEAK_PREFIX)


def _paper_found(paper_f, ours_f, tol) -> tuple[list, list, list]:
    ours_f = np.asarray(ours_f, dtype=float)
    found = [f for f in paper_f if ours_f.size and np.min(np.abs(ours_f - f)) <= tol]
    missed = [f for f in paper_f if f not in found]
    extra = [f for f in ours_f if not any(abs(f - p) <= tol for p in paper_f)]
    return found, missed, extra


def table5(spectra: Mapping[str, Mapping], sim_info: Mapping[str, Mapping],
           options: Mapping | None = None) -> pd.DataFrame:
    """Table 5: one row per simulation (the paper's eight in its order, then variants)."""
    o = _options(options)
    paper = paper_peaks()
    ids = [s for s in PAPER_ORDER if s not in spectra] + list(spectra)
    ids = sorted(ids, key=lambda s: (PAPER_ORDER.index(_base(s)) if _base(s) in PAPER_ORDER
                                     else len(PAPER_ORDER), s))
    rows = []
    for sim in ids:
        pp = paper.get(_base(sim), {"radius_m": np.nan, "friction": np.nan, "main": None,
                                    "secondary": []})
        info = sim_info.get(sim, {})
        row = {"simulation": sim,
               "radius_m": float(info.get("radius_m", pp["radius_m"])),
               "friction": float(info.get("friction", pp["friction"])),
               "ours_main_frequency_kHz": np.nan, "ours_main_amplitude_kN": np.nan,
               "ours_secondary_kHz": "",
               "paper_main_frequency_kHz": pp["main"][0] / 1e3 if pp["main"] else np.nan,
               "paper_main_amplitude_kN": pp["main"][1] if pp["main"] else np.nan,
               "paper_secondary_kHz": _khz(pp["secondary"]),
               "main_frequency_difference_percent": np.nan, "frequency_tolerance_Hz": np.nan,
               "main_frequency_flag": "",
               "main_amplitude_difference_percent": np.nan, "main_amplitude_flag": "",
               "paper_peaks_found": "", "frequency_resolution_Hz": np.nan,
               "agreement": "", "note": ""}
        paper_all = ([pp["main"][0]] if pp["main"] else []) + list(pp["secondary"])
        if sim not in spectra:
            row["agreement"] = "not simulated"
            row["note"] = "no simulation of ours with this id"
            rows.append(row)
            continue
        pk = _peaks(spectra[sim])
        tol = _tolerance(o, pk.resolution_hz)
        row["frequency_resolution_Hz"] = pk.resolution_hz
        row["frequency_tolerance_Hz"] = tol
        notes = []
        if len(pk) == 0:
            row["agreement"] = "differs" if paper_all else "agrees"
            notes.append("ours: no tonal peak above the floor (no squeal)")
            if paper_all:
                notes.append(f"paper: {_khz(paper_all)} kHz")
            row["note"] = "; ".join(notes)
            rows.append(row)
            continue
        fm, am = float(pk.frequency_hz[pk.main]), float(pk.amplitude[pk.main])
        sec = [f for i, f in enumerate(pk.frequency_hz) if i != pk.main]
        row.update({"ours_main_frequency_kHz": fm / 1e3, "ours_main_amplitude_kN": am,
                    "ours_secondary_kHz": _khz(sec)})
        found, missed, extra = _paper_found(paper_all, pk.frequency_hz, tol)
        row["paper_peaks_found"] = f"{len(found)}/{len(paper_all)}"
        if pp["main"] is None:
            main_ok = None
            notes.append("paper: no main peak given (the manuscript lost this cell)")
        else:
            fp, ap = pp["main"]
            main_ok = abs(fm - fp) <= tol
            row["main_frequency_difference_percent"] = _relative(fm, fp)
            row["main_frequency_flag"] = tf.flag(fm - fp, tol)
            row["main_amplitude_difference_percent"] = _relative(am, ap)
            row["main_amplitude_flag"] = tf.flag(_relative(am, ap), AMPLITUDE_TOLERANCE_PERCENT)
            notes.append(f"main: ours {fm / 1e3:.2f} kHz vs paper {fp / 1e3:.1f} kHz "
                         f"({'within' if main_ok else 'DIFFERS beyond'} ±{tol:.0f} Hz)")
            notes.append(f"amplitude ours {am:.3g} kN vs paper {ap:.3g} kN "
                         f"({_relative(am, ap):+.0f} %; normalisation of the paper not stated)")
        if missed:
            notes.append(f"paper peaks we miss: {_khz(missed)} kHz")
        if extra:
            notes.append(f"peaks only ours: {_khz(extra)} kHz")
        if main_ok is False:
            row["agreement"] = "differs"
        elif missed or extra:
            row["agreement"] = "main agrees, other peaks differ" if main_ok else "peaks differ"
        else:
            row["agreement"] = "agrees"
        row["note"] = "; ".join(notes)
        rows.append(row)
    return pd.DataFrame.from_records(rows)


def rotating_mode_frequencies(modes, spin_rad_s: float) -> pd.DataFrame:
    """One row per elastic mode (n = 0 modes, and the cos partner of each n >= 1 pair): the
    label columns of :func:`railsqueal.wheelset.report.mode_table`, ``frequency_hz`` (non-
    rotating) and ``forward_hz`` >= ``backward_hz``, the frequencies seen at the contact
    (non-rotating frame) of the wheelset spinning at ``spin_rad_s``.

    :func:`spin_eigenvalues` is solved per order n (A and D are block-diagonal by n).  The
    block's m frequencies |Im s|/2π are assigned to its m modes by a minimum-cost matching
    (:func:`scipy.optimize.linear_sum_assignment`, cost |f_seen − f_mode|): of a cos/sin pair
    one member takes a frequency at or below the pair's (backward wave), the other one at or
    above (forward wave); n = 0 modes take one each.  This keeps the two waves of a pair apart
    also where pairs are degenerate (the same wheel mode on the two wheels)."""
    from scipy.optimize import linear_sum_assignment

    tab = mode_table(modes)
    omega2 = dataset_array(modes, "omega2").astype(float)
    A = dataset_array(modes, "A").astype(float)
    D = dataset_array(modes, "D").astype(float)
    f0 = tab["frequency_hz"].to_numpy()
    partner = tab["partner"].to_numpy()
    # slot side of each mode: −1 backward, +1 forward (members of a pair), 0 single
    side = np.zeros(f0.size, dtype=int)
    for j in range(f0.size):
        p = int(partner[j])
        if tab.loc[j, "n"] > 0 and p != j and tab.loc[j, "kind"] == "cos":
            side[j], side[p] = -1, 1
    seen = np.full(f0.size, np.nan)
    for n in np.unique(tab["n"]):
        idx = np.flatnonzero(tab["n"].to_numpy() == n)
        ix = np.ix_(idx, idx)
        s = spin_eigenvalues(omega2[idx], A[ix], D[ix], float(spin_rad_s))
        fr = np.sort(np.abs(s.imag))[::2] / (2 * np.pi)
        gap = fr[None, :] - f0[idx, None]  # seen − non-rotating, (mode, frequency)
        tol = 1e-9 * (1.0 + np.abs(f0[idx, None]))
        wrong = np.maximum(0.0, side[idx, None] * -gap - tol)  # backward above / forward below
        rows, cols = linear_sum_assignment(np.abs(gap) + 1e3 * wrong)
        seen[idx[rows]] = fr[cols]
    el_mask = (~tab["rigid"]) & ((tab["n"] == 0) | (tab["kind"] == "cos"))
    el = tab[el_mask].copy()
    mine, other = seen[el_mask.to_numpy()], seen[partner[el_mask.to_numpy()]]
    el["forward_hz"] = np.maximum(mine, other)
    el["backward_hz"] = np.minimum(mine, other)
    return el.reset_index(drop=True)


def _label_matches(paper_label: str, mode_row) -> bool:
    lab = parse_paper_label(paper_label)
    if lab["part"] != mode_row["part"]:
        return False
    if lab["n"] is not None:
        return (int(mode_row["n"]), int(mode_row["m"]), str(mode_row["direction"])) == (
            lab["n"], lab["m"], lab["direction"])
    return lab["direction"] is None or str(mode_row["part_direction"]) == lab["direction"]


def _pair_shares(shares: np.ndarray, tab: pd.DataFrame) -> np.ndarray:
    """Energy shares with the cos/sin partners summed onto the cos partner."""
    out = np.array(shares, dtype=float)
    partner = tab["partner"].to_numpy()
    sin = (tab["n"].to_numpy() > 0) & (tab["kind"].to_numpy() == "sin")
    for j in np.flatnonzero(sin):
        out[..., partner[j]] += out[..., j]
        out[..., j] = 0.0
    return out


def _nearest_distinct(el: pd.DataFrame, k: int) -> pd.DataFrame:
    """The ``k`` rows of smallest ``distance``, modes of the same label and frequency (within
    0.1 Hz: the same wheel mode on the two wheels, in and out of phase) counted once and
    listed in ``twin_modes``."""
    el = el.sort_values("distance", kind="stable")
    rows, twins = [], []
    for _, r in el.iterrows():
        for i, kept in enumerate(rows):
            if kept["label"] == r["label"] and abs(kept["frequency_hz"] - r["frequency_hz"]) < 0.1:
                twins[i].append(str(int(r["mode"])))
                break
        else:
            if len(rows) == k:
                continue
            rows.append(r)
            twins.append([])
    out = pd.DataFrame(rows)
    out["twin_modes"] = [" ".join(t) for t in twins]
    return out


#: Columns of Table 6, in order (rows of the paper only leave ours empty).
TABLE6_COLUMNS = ["simulation", "peak", "squeal_frequency_hz", "rank", "mode", "label",
                  "twin_modes", "n", "mode_frequency_hz", "forward_hz", "backward_hz",
                  "nearest_branch", "difference_hz", "tolerance_hz", "flag", "carrier_mode",
                  "carrier_label", "carrier_frequency_hz", "carrier_energy_share",
                  "paper_squeal_frequency_hz", "paper_difference_percent",
                  "paper_mode_frequency_hz", "paper_mode", "paper_exact_mode", "label_as_paper",
                  "note"]


def table6(spectra: Mapping[str, Mapping], sim_info: Mapping[str, Mapping], modes,
           options: Mapping | None = None) -> pd.DataFrame:
    """Table 6 (see the module docstring)."""
    o = _options(options)
    paper = paper_table6()
    paper_sims = [set(s.strip() for s in str(v).split(",")) for v in paper["simulations"]]
    tab = mode_table(modes)
    used_paper: set[int] = set()
    rows = []
    k_near = int(o["nearest_modes"])
    for sim in spectra:
        pk = _peaks(spectra[sim])
        if len(pk) == 0:
            continue
        tol = _tolerance(o, pk.resolution_hz)
        info = sim_info.get(sim, {})
        rotating = info.get("rotating_wheelset", True) not in (False, 0)
        spin = float(info.get("angular_velocity_rad_s", 0.0)) if rotating else 0.0
        el = rotating_mode_frequencies(modes, spin)
        src = spectra[sim].datasets if hasattr(spectra[sim], "datasets") else spectra[sim]
        key = f"{PEAK_PREFIX}/peaks/modal_energy_share"
        shares = _pair_shares(dataset_array(spectra[sim], key), tab) if key in src else None
        cand_paper = [i for i, ss in enumerate(paper_sims) if _base(sim) in ss]
        for ip, f in enumerate(pk.frequency_hz):
            is_main = ip == pk.main
            if o["table6_peaks"] == "main" and not is_main:
                continue
            dist = np.minimum(np.abs(el["forward_hz"] - f), np.abs(el["backward_hz"] - f))
            near = _nearest_distinct(el.assign(distance=dist), k_near)
            pmatch = [i for i in cand_paper
                      if abs(paper.loc[i, "squeal_frequency_Hz"] - f) <= tol]
            pi = min(pmatch, key=lambda i: abs(paper.loc[i, "squeal_frequency_Hz"] - f),
                     default=None)
            if pi is not None:
                used_paper.add(pi)
            carrier = {"carrier_mode": -1, "carrier_label": "", "carrier_frequency_hz": np.nan,
                       "carrier_energy_share": np.nan}
            if shares is not None and shares.shape[0] > ip and np.isfinite(shares[ip]).any():
                j = int(np.nanargmax(shares[ip]))
                carrier = {"carrier_mode": j, "carrier_label": tab.loc[j, "label"],
                           "carrier_frequency_hz": float(tab.loc[j, "frequency_hz"]),
                           "carrier_energy_share": float(shares[ip, j])}
            for rank, (_, m) in enumerate(near.iterrows(), start=1):
                fwd, bwd = float(m["forward_hz"]), float(m["backward_hz"])
                branch = ("standing" if int(m["n"]) == 0 or fwd - bwd <= 1e-9 * fwd else
                          "forward" if abs(f - fwd) <= abs(f - bwd) else "backward")
                f_seen = fwd if branch != "backward" else bwd
                row = {"simulation": sim, "peak": "main" if is_main else "secondary",
                       "squeal_frequency_hz": float(f), "rank": rank, "mode": int(m["mode"]),
                       "label": m["label"], "twin_modes": m["twin_modes"], "n": int(m["n"]),
                       "mode_frequency_hz": float(m["frequency_hz"]),
                       "forward_hz": fwd, "backward_hz": bwd, "nearest_branch": branch,
                       "difference_hz": float(f - f_seen), "tolerance_hz": tol,
                       "flag": tf.flag(float(f - f_seen), tol), **carrier,
                       "paper_squeal_frequency_hz": np.nan, "paper_difference_percent": np.nan,
                       "paper_mode_frequency_hz": np.nan,
                       "paper_mode": "", "paper_exact_mode": "", "label_as_paper": "",
                       "note": ""}
                if pi is not None:
                    pr = paper.loc[pi]
                    same = _label_matches(pr["mode"], m)
                    row.update({"paper_squeal_frequency_hz": float(pr["squeal_frequency_Hz"]),
                                "paper_difference_percent": _relative(
                                    float(f), float(pr["squeal_frequency_Hz"])),
                                "paper_mode_frequency_hz": float(pr["mode_frequency_Hz"]),
                                "paper_mode": pr["mode"], "paper_exact_mode": pr["exact_mode"],
                                "label_as_paper": "yes" if same else "no"})
                    if rank == 1:
                        row["note"] = (f"paper {pr['squeal_frequency_Hz']:.0f} Hz "
                                       f"'{pr['mode']}'; ours nearest {m['label']} "
                                       f"({branch} {f_seen:.0f} Hz): label "
                                       f"{'as the paper' if same else 'DIFFERS'}")
                elif rank == 1:
                    fs = ", ".join(f"{paper.loc[i, 'squeal_frequency_Hz']:.0f}"
                                   for i in cand_paper) or "none"
                    row["note"] = (f"no row of the paper's Table 6 for {_base(sim)} within "
                                   f"±{tol:.0f} Hz (paper's for {_base(sim)}: {fs} Hz)")
                if rank == 1 and carrier["carrier_mode"] >= 0:
                    row["note"] += (f"; carried by mode {carrier['carrier_mode']} "
                                    f"{carrier['carrier_label']} "
                                    f"({100 * carrier['carrier_energy_share']:.0f} % of the "
                                    "modal energy at the peak)")
                rows.append(row)
    for i, pr in paper.iterrows():
        if i in used_paper:
            continue
        sims = sorted(paper_sims[i])
        ours = [s for s in spectra if _base(s) in paper_sims[i]]
        rows.append({"simulation": ",".join(sims), "peak": "paper only",
                     "paper_squeal_frequency_hz": float(pr["squeal_frequency_Hz"]),
                     "paper_mode_frequency_hz": float(pr["mode_frequency_Hz"]),
                     "paper_mode": pr["mode"], "paper_exact_mode": pr["exact_mode"],
                     "note": (f"no peak of ours within tolerance in {', '.join(ours)}" if ours
                              else "simulation not run by us")})
    # every column always (the first row may be a "paper only" one, or there may be no peak)
    frame = pd.DataFrame.from_records(rows, columns=TABLE6_COLUMNS)
    for col in ("rank", "mode", "n", "carrier_mode"):
        if col in frame:
            frame[col] = frame[col].astype("Int64")
    return frame


_T5 = ("Table 5 — Main squeal frequencies of the inner wheel's lateral contact force F2 per "
       "simulation")
_T6 = "Table 6 — Wheelset modes nearest to the squeal peaks of the inner wheel's F2"
_FREQ_TOL = ("the paper's rounding (Table 5 in kHz to one decimal: ±paper_rounding_hz, "
             "default 50 Hz) plus one frequency bin of ours")

#: Title, caption, tolerance and column headers of Tables 5 and 6.
SPECS = {
    "table5_squeal_peaks": tf.TableSpec(
        title=_T5, caption=CAPTIONS["table5_squeal_peaks"],
        tolerance=(f"main frequency: flagged BEYOND when |ours − paper| exceeds {_FREQ_TOL} "
                   "(column 'frequency tolerance'); main amplitude: flagged BEYOND beyond "
                   f"±{AMPLITUDE_TOLERANCE_PERCENT:g} % of the paper's, indicative only (the "
                   "paper does not state its normalisation); empty: no paper value or no peak "
                   "of ours."),
        columns={
            "simulation": tf.Column("simulation"),
            "radius_m": tf.Column("curve radius R [m]"),
            "friction": tf.Column("friction coefficient μ [1]"),
            "ours_main_frequency_kHz": tf.Column("ours: main frequency [kHz]"),
            "paper_main_frequency_kHz": tf.Column("paper: main frequency [kHz]"),
            "main_frequency_difference_percent": tf.Column(
                f"main frequency: {tf.RELATIVE_DIFFERENCE}"),
            "frequency_tolerance_Hz": tf.Column("frequency tolerance [Hz]", _FREQ_TOL),
            "main_frequency_flag": tf.Column("main frequency: flag",
                                             "BEYOND when |ours − paper| exceeds the "
                                             "frequency tolerance, within when not"),
            "ours_main_amplitude_kN": tf.Column("ours: main amplitude [kN]", AMPLITUDE_CAVEAT),
            "paper_main_amplitude_kN": tf.Column("paper: main amplitude [kN]"),
            "main_amplitude_difference_percent": tf.Column(
                f"main amplitude: {tf.RELATIVE_DIFFERENCE}"),
            "main_amplitude_flag": tf.Column(
                f"main amplitude: flag (tolerance {AMPLITUDE_TOLERANCE_PERCENT:g} %)",
                "indicative only: the paper does not state its amplitude normalisation"),
            "ours_secondary_kHz": tf.Column("ours: secondary peaks [kHz]"),
            "paper_secondary_kHz": tf.Column("paper: secondary peaks [kHz]"),
            "paper_peaks_found": tf.Column("paper's peaks found by ours [found/all]"),
            "frequency_resolution_Hz": tf.Column("our frequency resolution [Hz]"),
            "agreement": tf.Column("verdict"),
            "note": tf.Column("note"),
        }),
    "table6_modes": tf.TableSpec(
        title=_T6, caption=CAPTIONS["table6_modes"],
        tolerance=(f"a row is flagged BEYOND when |squeal − nearest branch| exceeds {_FREQ_TOL} "
                   "(column 'tolerance'), within when not; a paper row is matched to a peak "
                   "of ours within the same tolerance."),
        columns={
            "simulation": tf.Column("simulation(s)"),
            "peak": tf.Column("peak", "main or secondary peak of ours; 'paper only': a row of "
                              "the paper's Table 6 no peak of ours matches"),
            "squeal_frequency_hz": tf.Column("ours: squeal frequency [Hz]"),
            "rank": tf.Column("rank by nearness [1]"),
            "mode": tf.Column("mode index"),
            "label": tf.Column("label (n,m,a/r/t) part"),
            "twin_modes": tf.Column("twin modes", "modes of the same label and frequency "
                                    "(the same wheel mode on the two wheels), counted once"),
            "n": tf.Column("nodal diameters n [1]"),
            "mode_frequency_hz": tf.Column("mode frequency, non-rotating [Hz]"),
            "forward_hz": tf.Column("forward wave at the contact [Hz]"),
            "backward_hz": tf.Column("backward wave at the contact [Hz]"),
            "nearest_branch": tf.Column("branch nearest to the peak"),
            "difference_hz": tf.Column("squeal − nearest branch [Hz, signed]",
                                       "our squeal frequency minus the frequency of the "
                                       "nearest branch (forward, backward or standing)"),
            "tolerance_hz": tf.Column("tolerance [Hz]", _FREQ_TOL),
            "flag": tf.Column("flag", "BEYOND when |squeal − nearest branch| exceeds the "
                              "tolerance: no mode of ours explains the peak"),
            "carrier_mode": tf.Column("carrier: mode index"),
            "carrier_label": tf.Column("carrier: label"),
            "carrier_frequency_hz": tf.Column("carrier: mode frequency [Hz]"),
            "carrier_energy_share": tf.Column("carrier: share of the modal kinetic energy [1]"),
            "paper_squeal_frequency_hz": tf.Column("paper: squeal frequency [Hz]"),
            "paper_difference_percent": tf.Column(f"squeal frequency: {tf.RELATIVE_DIFFERENCE}"),
            "paper_mode_frequency_hz": tf.Column("paper: mode frequency [Hz]",
                                                 "the paper's bracketed mode frequency (empty: "
                                                 "the squeal frequency is the mode's)"),
            "paper_mode": tf.Column("paper: mode"),
            "paper_exact_mode": tf.Column("paper: exact mode (bold in the paper)"),
            "label_as_paper": tf.Column("our label as the paper's"),
            "note": tf.Column("note"),
        }),
}


def write_tables(frames: Mapping[str, pd.DataFrame], out_dir: Path,
                 captions: Mapping[str, str] | None = None,
                 formats=("csv", "md", "html"), provenance: Mapping[str, str] | None = None,
                 row_inputs: Mapping[str, str] | None = None) -> list[Path]:
    """Each table as ``{name}.csv``, ``.md`` and ``.html`` (title, caption, tolerance and the
    headers of :data:`SPECS`), written atomically; ``provenance`` and ``row_inputs`` (simulation
    id -> content digest of its spectrum) as in :func:`railsqueal._tables.with_provenance_columns`
    and under the caption."""
    from dataclasses import replace

    written = []
    for name, frame in frames.items():
        spec = SPECS[name]
        if captions and name in captions:
            spec = replace(spec, caption=captions[name])
        written += tf.write_table(tf.with_provenance_columns(frame, provenance, row_inputs),
                                  spec, out_dir, name, formats, provenance=provenance)
    return written
