"""Amplitude spectrum, interpolated tone estimate, Welch PSD and transient detection against
synthetic signals of known tones (issue 12, "Verified by")."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.analysis import spectrum as sp

FS = 100_000.0
N = 2**15
DF = FS / N


def _tones(t, tones):
    return sum(a * np.sin(2 * np.pi * f * t + ph) for f, a, ph in tones)


def _estimate(spec, f):
    """Tone estimate at the largest bin within ±2 bins of f."""
    k0 = int(round(f / spec.resolution_hz))
    k = k0 - 2 + int(np.argmax(spec.amplitude[k0 - 2:k0 + 3]))
    return k, sp.tone_estimate(spec, k)


def test_spectrum_equals_an_independent_numpy_fft():
    """Window (periodic Hann) and scaling regression: 2|FFT(w·(x − x̄))|/Σw, DC and Nyquist
    once, computed with numpy only."""
    rng = np.random.default_rng(7)
    x = 3.0e3 + rng.normal(0.0, 1.0e3, 4096)
    spec = sp.amplitude_spectrum(x, 2.0e5, scale=1e-3)
    w = np.hanning(x.size + 1)[:-1]
    ref = np.abs(np.fft.rfft((x - x.mean()) * w)) / w.sum() * 2.0
    ref[0] /= 2.0
    ref[-1] /= 2.0
    np.testing.assert_allclose(spec.amplitude, 1e-3 * ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(spec.frequency_hz, np.fft.rfftfreq(x.size, 1 / 2.0e5))
    assert spec.mean == pytest.approx(1e-3 * x.mean())


@pytest.mark.parametrize("window", ["hann", "flattop"])
def test_bin_centred_tones_frequency_and_amplitude(window):
    t = np.arange(N) / FS
    tones = [(300 * DF, 2.0, 0.1), (1000 * DF, 1.0, 1.2), (2500 * DF, 0.3, 2.0)]
    spec = sp.amplitude_spectrum(_tones(t, tones), FS, window=window)
    for f, a, _ in tones:
        k, (fe, ae, _) = _estimate(spec, f)
        assert spec.amplitude[k] == pytest.approx(a, rel=0.01)  # the bin itself
        assert ae == pytest.approx(a, rel=0.01)
        assert abs(fe - f) <= DF


@pytest.mark.parametrize("window", ["hann", "flattop"])
def test_between_bin_tones_with_noise_and_transient(window):
    """Tones at fractional bins, white noise and a decaying start-up transient: the transient
    is detected, the frequencies are within one bin and the interpolated amplitudes within 1 %
    (the plain Hann bin loses up to 15 %)."""
    rng = np.random.default_rng(3)
    n = int(0.5 * FS)
    t = np.arange(n) / FS
    tones = [(1607.3, 1.5, 0.3), (3214.1, 0.4, 1.1), (4821.77, 0.15, 2.2), (7449.5, 0.5, 0.0)]
    transient = 4.0 * np.exp(-t / 0.005) * np.cos(2 * np.pi * 900.0 * t)
    x = 2.0 + _tones(t, tones) + transient + rng.normal(0.0, 0.02, n)
    t_tr = sp.detect_transient(t, x)
    assert 0.01 <= t_tr <= 0.25  # > 2 time constants, well before the cap
    keep = sp.analysis_window(t, t_tr)
    spec = sp.amplitude_spectrum(x[keep], FS, window=window)
    scalloping = []
    for f, a, _ in tones:
        k, (fe, ae, delta) = _estimate(spec, f)
        assert abs(fe - f) <= spec.resolution_hz
        assert ae == pytest.approx(a, rel=0.01)
        scalloping.append(spec.amplitude[k] / a)
    if window == "hann":
        assert min(scalloping) < 0.95  # some tone really lies between bins


def test_half_bin_tone_hann_scalloping_and_grandke():
    t = np.arange(N) / FS
    f = 1000.5 * DF
    spec = sp.amplitude_spectrum(np.sin(2 * np.pi * f * t), FS)
    k = int(np.argmax(spec.amplitude))
    assert spec.amplitude[k] == pytest.approx(0.8488, abs=2e-3)  # −15.1 %: Hann scalloping
    fe, ae, delta = sp.tone_estimate(spec, k)
    assert ae == pytest.approx(1.0, rel=1e-4)
    assert fe == pytest.approx(f, abs=1e-3 * DF)
    # Grandke's closed form for the Hann window
    side = 1 if spec.amplitude[k + 1] > spec.amplitude[k - 1] else -1
    rho = spec.amplitude[k + side] / spec.amplitude[k]
    assert abs(delta) == pytest.approx((2 * rho - 1) / (rho + 1), abs=1e-6)


def test_window_response_spline_matches_the_exact_sum():
    d = np.linspace(0.0, 1.5, 301)
    for window, n in (("hann", 1000), ("flattop", 4097)):
        exact = sp.window_response(window, n, d)
        np.testing.assert_allclose(sp._response_spline(window, n)(d), exact, atol=1e-9)


def test_welch_psd_parseval_and_units():
    rng = np.random.default_rng(11)
    n = int(0.5 * FS)
    t = np.arange(n) / FS
    x = 500.0 * np.sin(2 * np.pi * 2000.0 * t) + rng.normal(0.0, 100.0, n)
    f, p = sp.welch_psd(x, FS, segment_s=0.02, scale=1e-3)
    area = np.trapezoid(p, f)
    assert area == pytest.approx(np.var(1e-3 * x), rel=0.03)  # kN² in total
    assert f[np.argmax(p)] == pytest.approx(2000.0, abs=FS / round(0.02 * FS))


def test_transient_given_and_errors():
    t = np.arange(1000) / FS
    assert sp.analysis_window(t, 0.002).sum() == 800
    with pytest.raises(ValueError, match="transient_s"):
        sp.analysis_window(t, 1.0)
    with pytest.raises(ValueError, match="uniformly"):
        sp.uniform_rate(np.r_[t[:500], t[501:]])
    assert sp.uniform_rate(t) == pytest.approx(FS)


def test_transient_of_a_stationary_signal_is_zero_and_capped_when_never_settling():
    rng = np.random.default_rng(0)
    t = np.arange(20000) / FS
    x = np.sin(2 * np.pi * 1234.0 * t) + 0.01 * rng.normal(size=t.size)
    assert sp.detect_transient(t, x) == 0.0
    ramp = t * np.sin(2 * np.pi * 1234.0 * t)  # grows all the time
    assert sp.detect_transient(t, ramp) == pytest.approx(0.5 * (t[-1] - t[0]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_force_constant_to_round_off_has_no_transient(seed):
    # an unperturbed run's contact force: −17 869.34 N with last-digit noise (≈ 1e-15 of it)
    # and a round-off-level "decay" at the start — settled from the start whatever the noise,
    # where the block RMS test alone picked the transient's end from the noise (0.025 s in one
    # run, 0.45 s in another of the same physics); a real decay of 1e-6 of the mean still counts
    rng = np.random.default_rng(seed)
    t = np.arange(20000) / FS
    x = -17869.34 * (1.0 + 2e-15 * rng.normal(size=t.size) + 1e-14 * np.exp(-t / 0.05))
    assert sp.detect_transient(t, x) == 0.0
    decay = x + 1e-6 * 17869.34 * np.exp(-t / 0.05) * np.sin(2 * np.pi * 800.0 * t)
    assert sp.detect_transient(t, decay) > 0.05  # (capped at half the record here)
