"""Tables 5 and 6 from the full runs of config/config.yaml (issue 12, ``make validate``).

The default suite builds Tables 5–6 from the test configuration's short runs
(tests/test_pipeline.py) and from synthetic spectra (test_squeal_tables.py). This module checks
the tables of the paper's own configuration: every simulation of Table 1 and the non-rotating
variants have a row built from their own artifacts, the paper's columns are the package data's,
and each row's verdict on the inner wheel's lateral force agrees with a *second* spectral
estimate made here from the time history alone (flat-top periodogram of scipy.signal, a
numpy running median for the floor), not with the spectrum stage's Hann spectrum and peak
finder.

``RAILSQUEAL_FULL_PIPELINE=DIR`` uses a finished ``snakemake --cores 2`` (``make run``) in DIR,
for example the checkout itself after ``make run`` (the test then takes seconds); without it
the whole reproduction runs here first, about an hour on 2 cores (README, "Reproduce").
"""

from __future__ import annotations

import importlib.util
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import signal

from railsqueal import io
from railsqueal.analysis import peaks as peak_options
from railsqueal.data import paper_table

_spec = importlib.util.spec_from_file_location(
    "railsqueal_tests_conftest", Path(__file__).parents[1] / "conftest.py")
_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_conftest)
PAPER_CONFIG, copy_workflow = _conftest.PAPER_CONFIG, _conftest.copy_workflow
results_dir, run_snakemake = _conftest.results_dir, _conftest.run_snakemake

pytestmark = pytest.mark.validate


@pytest.fixture(scope="module")
def full_results(tmp_path_factory) -> Path:
    reuse = os.environ.get("RAILSQUEAL_FULL_PIPELINE")
    if reuse:
        work = Path(reuse)
    else:
        work = copy_workflow(tmp_path_factory.mktemp("full"))
        proc = run_snakemake(work, timeout=4 * 3600)
        assert proc.returncode == 0, proc.stderr[-4000:]
    out = work / results_dir(work / "config" / "config.yaml")
    assert (out / "tables" / "table5_squeal_peaks.csv").exists(), (
        f"{out}: no Table 5; run `make run` there first or unset RAILSQUEAL_FULL_PIPELINE")
    return out


def _paper_run_ids() -> list[str]:
    from railsqueal import config

    return list(config.load(PAPER_CONFIG)["run"])


def _second_estimate(time_history: Path, t_start: float, t_end: float):
    """(frequency Hz, amplitude kN, height above the running median dB, resolution Hz,
    stationary) of the largest bin of the flat-top amplitude spectrum of the inner wheel's F2
    in [t_start, t_end]; ``stationary``: the rms of the two halves of the window within 20 %."""
    sim = io.read_artifact(time_history)
    t = np.asarray(sim["time_s"], dtype=float)
    f2 = np.asarray(sim["inner/F2"], dtype=float)
    m = (t >= t_start - 1e-12) & (t <= t_end + 1e-12)
    x = (f2[m] - f2[m].mean()) / 1e3  # kN
    fs = 1.0 / (t[1] - t[0])
    freq, spec = signal.periodogram(x, fs=fs, window="flattop", scaling="spectrum")
    amp = np.sqrt(2.0 * spec)  # single-sided amplitude of a sine, kN
    half = x.size // 2
    rms1, rms2 = np.std(x[:half]), np.std(x[half:])
    stationary = abs(rms1 - rms2) <= 0.2 * max(rms1, rms2, 1e-300)
    band = freq >= 20.0
    k = int(np.flatnonzero(band)[np.argmax(amp[band])])
    width = peak_options.DEFAULTS["floor_width_hz"]
    near = np.abs(freq - freq[k]) <= width / 2
    floor = float(np.median(amp[near]))
    level = math.inf if floor == 0.0 else 20.0 * math.log10(max(amp[k], 1e-300) / floor)
    return float(freq[k]), float(amp[k]), level, float(freq[1] - freq[0]), stationary


def test_table5_rows_are_the_runs_and_the_paper(full_results):
    t5 = pd.read_csv(full_results / "tables" / "table5_squeal_peaks.csv")
    rows = t5.set_index("simulation")
    runs = _paper_run_ids()
    assert set(runs) <= set(rows.index)
    for sim in runs:
        assert rows.loc[sim, "verdict"] != "not simulated", sim
        # the row came from this simulation's artifact (provenance column)
        sim_file = full_results / "spectra" / f"{sim}.h5"
        assert rows.loc[sim, "input_content_digest"] == io.content_digest(sim_file), sim
    paper = paper_table(5)
    main = paper[paper["main"] == "yes"].set_index("simulation")
    for sim in main.index:
        assert rows.loc[sim, "paper: main frequency [kHz]"] == main.loc[sim, "frequency_kHz"]
        assert rows.loc[sim, "paper: main amplitude [kN]"] == main.loc[sim, "amplitude_kN"]


def test_table5_verdicts_agree_with_a_second_spectral_estimate(full_results):
    # The spectrum stage's main peak (Hann, scalloping undone, prominence over a running-median
    # floor) against the flat-top periodogram's largest bin: the same frequency within two bins
    # of the coarser resolution and the same amplitude within 5 % (flat-top: < 0.1 % scalloping;
    # Hann with the interpolated amplitude: within 1 %, test_spectrum.py). Where the stage
    # reports no tonal peak, the flat-top spectrum has none either: its largest bin is below the
    # stage's amplitude threshold or does not stand the prominence above the local median.
    # (Seeded III-norot, growing ×545 over its window: 1007.0 Hz here against the stage's
    # 1006.2 Hz, within the two bins; amplitudes 4.3 and 6.1 kN, so amplitudes are compared only
    # where the tone is stationary.)
    t5 = pd.read_csv(full_results / "tables" / "table5_squeal_peaks.csv").set_index(
        "simulation")
    prominence = peak_options.DEFAULTS["prominence_db"]
    min_amplitude = peak_options.DEFAULTS["min_amplitude_kn"]
    for sim in _paper_run_ids():
        spec = io.read_artifact(full_results / "spectra" / f"{sim}.h5", "railsqueal.spectrum/1")
        t0 = float(spec["analysis/t_start_s"])
        t1 = float(spec["analysis/t_end_s"])
        f, amp, level, res, stationary = _second_estimate(
            full_results / "simulate" / f"{sim}.h5", t0, t1)
        ours = t5.loc[sim, "ours: main frequency [kHz]"]
        if isinstance(ours, float) and math.isnan(ours):
            assert amp < min_amplitude or level < prominence, (sim, f, amp, level)
        else:
            stage_res = float(t5.loc[sim, "our frequency resolution [Hz]"])
            assert abs(f - 1e3 * float(ours)) <= 2 * max(res, stage_res), (sim, f, ours)
            if stationary:  # a growing tone has no window-independent amplitude
                assert amp == pytest.approx(float(t5.loc[sim, "ours: main amplitude [kN]"]),
                                            rel=0.05), sim


def test_table6_carries_every_paper_row(full_results):
    t6 = pd.read_csv(full_results / "tables" / "table6_modes.csv")
    paper = paper_table(6)
    shown = set(t6["paper: squeal frequency [Hz]"].dropna())
    assert shown == set(paper["squeal_frequency_Hz"])
    ours = t6[t6["peak"] != "paper only"]
    for _, r in ours.iterrows():
        # the labelled nearest mode is within the stated tolerance where flagged so
        if r["flag"] == "within":
            assert abs(r["squeal − nearest branch [Hz, signed]"]) <= r["tolerance [Hz]"]


#: lateral rigid motion below this is the accumulated round-off of an equilibrium (m)
ROUND_OFF_MOTION_M = 1e-10


def test_equilibrium_drift_grows_at_the_analysis_rigid_eigenvalue(full_results):
    """The unperturbed full runs start at their exact equilibrium, but the wheelset's slow
    rigid-body motion under the constant axlebox forces is unstable in several of them (full
    slip: the saturated creep forces neither restore nor damp it). Seeded by the tangential
    solver's stopping error (~1e-10 m), it grows out of the round-off within the 1 s: a second,
    independent estimate of the analysis' rigid-body eigenvalues. Where the lateral rigid motion
    grows by more than 100× over the run, the matrix pencil of it (0.2–1.0 s, order 4) has its
    pole that dominates at the end equal to the most unstable eigenvalue of the stability
    artifact: frequency within 0.05 Hz, growth rate within 2 % (measured on 2026-12-22:
    I 2.815 Hz, +7.702 1/s — which the search from the rigid poles had missed before the
    completion covered the rigid-body cluster —, II 2.45 Hz +7.78, VII 1.71 Hz +7.46 against
    +7.51, VIII 3.75 Hz +6.99, II-norot 2.26 Hz +8.23; the R = 120 m runs stay below 1e-11 m,
    ROUND_OFF_MOTION_M)."""
    from railsqueal.analysis.pencil import matrix_pencil

    checked = []
    for sim in _paper_run_ids():
        art = io.read_artifact(full_results / "simulate" / f"{sim}.h5")
        t = io.dataset_array(art.datasets, "time_s")
        y = io.dataset_array(art.datasets, "wheelset/rigid_motion")[:, 1]
        first, last = np.abs(y[t < 0.2]).max(), np.abs(y[t > t[-1] - 0.2]).max()
        # growing by 100× and out of the round-off scale: the R = 120 m runs' lateral rigid
        # motion wanders at 1e-15 … 6e-12 m (IV: 2.5e-14 → 6.1e-12 m in one run, 2.0e-15 →
        # 4.3e-14 m in another with other rounding), which no eigenvalue describes
        if not (t[-1] >= 0.9 and last > 100.0 * first and last > ROUND_OFF_MOTION_M):
            continue
        m = t >= 0.2
        dec = 40
        dt = (t[1] - t[0]) * dec
        s_fit, amp = matrix_pencil(y[m][::dec], dt, order=4)
        # the pole that dominates at the end of the run
        size_end = np.abs(amp) * np.exp(s_fit.real * (t[-1] - 0.2))
        s_td = s_fit[np.argmax(np.where(s_fit.imag >= 0, size_end, 0.0))]
        stab = io.read_artifact(full_results / "stability" / f"{sim}.h5",
                                "railsqueal.stability/1").datasets
        lam = (io.dataset_array(stab, "eigenvalue_real")
               + 1j * io.dataset_array(stab, "eigenvalue_imag"))
        s_an = lam[np.argmax(lam.real)]
        assert abs(abs(s_td.imag) - s_an.imag) / (2 * math.pi) <= 0.05, (sim, s_td, s_an)
        assert abs(s_td.real - s_an.real) <= 0.02 * abs(s_an.real), (sim, s_td, s_an)
        checked.append(sim)
    assert "I" in checked, checked
