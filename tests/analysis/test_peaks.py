"""Tonal peaks above the broadband floor, harmonic relations, stick/slip phases (issue 12)."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.analysis import peaks as pk
from railsqueal.analysis import spectrum as sp

FS = 100_000.0


def _signal(tones, n, noise=0.0, seed=0):
    t = np.arange(n) / FS
    x = sum(a * np.sin(2 * np.pi * f * t + ph) for f, a, ph in tones)
    return t, x + np.random.default_rng(seed).normal(0.0, noise, n) if noise else x


def test_several_tones_in_noise_found_with_harmonics():
    tones = [(1607.3, 1500.0, 0.0), (3214.6, 400.0, 1.0), (4821.9, 150.0, 2.0),
             (7449.2, 300.0, 0.5)]
    _, x = _signal(tones, 60000, noise=20.0)
    spec = sp.amplitude_spectrum(x, FS, scale=1e-3)
    peaks = pk.find_tonal_peaks(spec)
    assert len(peaks) == len(tones)
    for (f, a, _), fe, ae in zip(sorted(tones), peaks.frequency_hz, peaks.amplitude,
                                 strict=True):
        assert abs(fe - f) <= spec.resolution_hz
        assert ae == pytest.approx(1e-3 * a, rel=0.01)
    assert peaks.frequency_hz[peaks.main] == pytest.approx(1607.3, abs=spec.resolution_hz)
    assert (peaks.level_db >= pk.DEFAULTS["prominence_db"]).all()
    rel = pk.harmonic_relations(peaks.frequency_hz, peaks.resolution_hz)
    pairs = {(r["base"], r["multiple"], r["order"]) for r in rel}
    assert pairs == {(0, 1, 2), (0, 2, 3)}  # 7449.2 Hz is not a multiple of anything


@pytest.mark.parametrize("seed", range(4))
def test_no_peak_in_pure_noise(seed):
    rng = np.random.default_rng(seed)
    white = rng.normal(0.0, 1.0, 2**17)
    assert len(pk.find_tonal_peaks(sp.amplitude_spectrum(white, FS))) == 0
    # coloured (integrated, ~1/f²) noise: the running-median floor follows the slope
    red = np.cumsum(rng.normal(0.0, 1.0, 2**17))
    assert len(pk.find_tonal_peaks(sp.amplitude_spectrum(red, FS))) == 0


@pytest.mark.parametrize("window", ["hann", "hamming", "blackmanharris"])
def test_no_side_lobe_peaks_without_noise(window):
    """A noise-free strong tone: the side lobes of the Hamming and Blackman-Harris windows
    give local maxima far above the numerical floor (found when the leakage test is
    disabled); they are leakage, not tones.  A genuine weak tone 80 dB down, 100 bins off, is
    kept (Hann, Blackman-Harris)."""
    _, x = _signal([(2345.6, 1000.0, 0.0)], 40000, noise=1e-9)
    spec = sp.amplitude_spectrum(x, FS, window=window)
    loose = pk.find_tonal_peaks(spec, min_level_below_main_db=300.0, leakage_margin_db=-300.0)
    strict = pk.find_tonal_peaks(spec, min_level_below_main_db=300.0)
    assert len(strict) == 1 and len(loose) >= (1 if window == "hann" else 2)
    if window == "hamming":
        return  # its 6 dB/octave skirt buries a tone 80 dB down 100 bins away
    _, x = _signal([(2345.6, 1000.0, 0.0), (2600.0, 0.1, 0.0)], 40000, noise=1e-9)
    peaks = pk.find_tonal_peaks(sp.amplitude_spectrum(x, FS, window=window),
                                min_level_below_main_db=100.0)
    assert len(peaks) == 2
    assert peaks.frequency_hz[peaks.main] == pytest.approx(2345.6, abs=0.01)


def test_relative_level_and_max_peaks_limits():
    tones = [(1000.0 + 500.0 * j, 10.0 ** (-j / 2), 0.0) for j in range(6)]  # -10 dB steps
    _, x = _signal(tones, 40000, noise=1e-5)
    spec = sp.amplitude_spectrum(x, FS)
    assert len(pk.find_tonal_peaks(spec)) == 5  # 0 … −40 dB
    assert len(pk.find_tonal_peaks(spec, max_peaks=2)) == 2
    with pytest.raises(ValueError, match="unknown option"):
        pk.find_tonal_peaks(spec, prominence=3)


def test_bandwidth_of_a_line_and_of_a_modulated_tone():
    n = 50000
    t, x = _signal([(3000.0, 1.0, 0.0)], n)
    spec = sp.amplitude_spectrum(x, FS)
    line = pk.find_tonal_peaks(spec)
    assert 0.9 <= line.bandwidth_hz[0] / spec.resolution_hz <= 1.6  # resolution-limited
    tau = 0.02  # a decaying tone: Lorentzian line, −3 dB width 1/(πτ) = 16 Hz = 8 bins
    decaying = np.exp(-t / tau) * np.sin(2 * np.pi * 3000.0 * t)
    wide = pk.find_tonal_peaks(sp.amplitude_spectrum(decaying, FS), max_peaks=1)
    assert wide.bandwidth_hz[0] > 3 * spec.resolution_hz


def test_harmonics_of_a_given_fundamental_and_the_tolerance():
    f = np.array([3200.4, 4799.0, 5000.0])
    rel = pk.harmonic_relations(f, resolution_hz=1.0, fundamentals=[1600.0])
    assert [(r["base"], r["multiple"], r["order"]) for r in rel] == [(-1, 0, 2), (-1, 1, 3)]
    assert pk.harmonic_relations([1000.0, 2003.0], resolution_hz=1.0) == []  # > 1.5 bins


def test_slip_phases_and_cycle_rate():
    t = np.arange(10000) / FS
    bound = np.full(t.size, 20e3)
    ft = bound * np.minimum(1.0, 0.9 + 0.15 * np.sin(2 * np.pi * 1600.0 * t))
    slip = pk.slip_phases(ft, bound)
    assert pk.cycle_frequency(t, slip) == pytest.approx(1600.0, rel=0.02)
    iv = pk.phase_intervals(t, slip)
    assert len(iv) == pytest.approx(160, abs=1) and all(b > a for a, b in iv)
    # |F_t| >= 0.99 μF3  <=>  sin >= 0.6
    assert slip.mean() == pytest.approx(np.mean(np.sin(2 * np.pi * 1600 * t) >= 0.6), abs=0.01)
    sf = np.where(slip, 1.0, 0.3)
    np.testing.assert_array_equal(pk.slip_phases(0.5 * ft, bound, sf), slip)


def test_peakset_round_trip_through_datasets():
    _, x = _signal([(1500.0, 2.0, 0.0), (3000.0, 0.5, 0.0)], 20000, noise=1e-3)
    spec = sp.amplitude_spectrum(x, FS)
    peaks = pk.find_tonal_peaks(spec)
    ds = peaks.to_datasets("inner/F2", "kN")
    assert ds["inner/F2/peaks/amplitude"][1] == "kN"
    assert ds["inner/F2/peaks/frequency_hz"][1] == "Hz"
    back = pk.PeakSet.from_datasets({k: v[0] for k, v in ds.items()}, "inner/F2")
    np.testing.assert_array_equal(back.frequency_hz, peaks.frequency_hz)
    assert back.main == peaks.main and back.resolution_hz == peaks.resolution_hz
    specback = sp.Spectrum.from_datasets(spec.to_datasets("p", "kN", "x"), "p")
    np.testing.assert_array_equal(specback.amplitude, spec.amplitude)
    assert specback.window == "hann" and specback.n_samples == spec.n_samples


def test_round_off_of_a_run_at_its_equilibrium_is_no_peak():
    """A simulation that stays at its equilibrium: a constant −15.4 kN lateral force with
    round-off structure (a 2e-12 N tone, as the paper-scale runs from the exact equilibrium
    give). The relative tests alone report that tone (min_amplitude_kn = 0); the default
    absolute floor of 1 N does not, and keeps a 2 N tone."""
    t, tiny = _signal([(252.0, 2e-12, 0.0), (1250.0, 1e-12, 0.3)], 2**16)
    spec = sp.amplitude_spectrum(-15405.2 + tiny, FS, scale=1e-3)
    assert len(pk.find_tonal_peaks(spec, min_amplitude_kn=0.0)) >= 1
    assert len(pk.find_tonal_peaks(spec)) == 0
    _, tone = _signal([(997.0, 2.0, 0.0)], 2**16)
    found = pk.find_tonal_peaks(sp.amplitude_spectrum(-15405.2 + tone + tiny, FS, scale=1e-3))
    assert len(found) == 1 and found.amplitude[0] == pytest.approx(2e-3, rel=0.01)
