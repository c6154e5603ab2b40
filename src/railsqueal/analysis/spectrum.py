"""Spectra of the contact forces after the start-up transient (issue 12; docs/theory/spectra.md).

Pure functions over arrays, no I/O.  Definitions (N samples x_n of the analysis window, sampling
rate f_s, window w_n from :func:`scipy.signal.get_window` (DFT-even, "periodic"), X_k the
real FFT of w_n (x_n − x̄)):

* **amplitude spectrum** A_k = 2 |X_k| / Σ w_n (k = 1 … N/2 − 1; 1 × for DC and Nyquist):
  a sine of amplitude a centred on bin k reads A_k = a ("amplitude-corrected", i.e. the
  coherent gain Σ w_n / N is divided out).  Frequencies f_k = k f_s / N.
* **interpolated tone estimate** (:func:`tone_estimate`): a tone between bins is read low by the
  window's scalloping (Hann: up to −15.1 % at half a bin).  The fractional bin offset δ is the
  one at which the window's own amplitude response W(δ) = |Σ w_n e^{−2πiδn/N}| / Σ w_n gives the
  measured ratio of the two largest bins, W(1 − δ)/W(δ) = A_{k±1}/A_k (solved with
  :func:`scipy.optimize.brentq`); the amplitude is A_k / W(δ).  For the Hann window this is
  Grandke's (1983) closed form δ = (2ρ − 1)/(ρ + 1) up to O(1/N²); it is exact for one tone and
  holds to well below 1 % for tones more than a few bins apart.
* **Welch PSD**: :func:`scipy.signal.welch`, one-sided density, same window, 50 % overlap.
* **transient**: either given (seconds from the start of the record) or detected by
  :func:`detect_transient` (rule in its docstring).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import fft as sfft
from scipy import interpolate, optimize, signal

__all__ = ["Spectrum", "uniform_rate", "detect_transient", "amplitude_spectrum",
           "window_response", "tone_estimate", "welch_psd", "analysis_window"]

#: Default block length of the transient detection, as a fraction of the record.
TRANSIENT_BLOCKS = 40
#: Default tolerance of the transient detection (relative to the stationary block RMS).
TRANSIENT_TOLERANCE = 0.25
#: The detected transient never exceeds this fraction of the record.
MAX_TRANSIENT_FRACTION = 0.5
#: Oscillations below this fraction of the signal's mean are round-off for the transient
#: detection: a contact force held at its equilibrium to 1e-15 of itself (an unperturbed run)
#: is settled from the start, instead of a transient end picked from the noise of its last
#: digits (seen: 0.025 s in one run, 0.45 s in a rerun with other rounding, the same physics).
TRANSIENT_NOISE_FLOOR = 1e-9


@dataclass(frozen=True)
class Spectrum:
    """Single-sided amplitude spectrum of one analysis window.

    ``frequency_hz`` (nf,), ``amplitude`` (nf, ...) in the units of the input times ``scale``;
    the window name and the number of samples let :func:`tone_estimate` undo the scalloping.
    """

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    window: str
    n_samples: int
    sample_rate_hz: float
    mean: np.ndarray

    @property
    def resolution_hz(self) -> float:
        return self.sample_rate_hz / self.n_samples

    def to_datasets(self, prefix: str, units: str, what: str) -> dict:
        """``{prefix}/…`` datasets ``{name: (array, units, description)}`` of this spectrum."""
        return {
            f"{prefix}/frequency_hz": (self.frequency_hz, "Hz", "frequencies of the bins"),
            f"{prefix}/amplitude": (self.amplitude, units, f"single-sided amplitude spectrum "
                                    f"of {what} ({self.window} window, amplitude-corrected)"),
            f"{prefix}/mean": (np.asarray(self.mean), units, f"mean of {what} (removed)"),
            f"{prefix}/window": (np.asarray(self.window, dtype=object), "1",
                                 "scipy.signal window name"),
            f"{prefix}/n_samples": (np.asarray(self.n_samples), "1", "samples analysed"),
            f"{prefix}/sample_rate_hz": (np.asarray(self.sample_rate_hz), "Hz",
                                         "sampling rate"),
        }

    @classmethod
    def from_datasets(cls, datasets, prefix: str) -> Spectrum:
        """Inverse of :meth:`to_datasets` (arrays or (array, units, description) values)."""
        from railsqueal.io import dataset_array

        def get(name):
            return dataset_array(datasets, f"{prefix}/{name}")

        window = get("window")
        window = window.reshape(-1)[0] if window.ndim else window.item()
        return cls(frequency_hz=get("frequency_hz").astype(float),
                   amplitude=get("amplitude").astype(float),
                   window=window.decode() if isinstance(window, bytes) else str(window),
                   n_samples=int(get("n_samples")), sample_rate_hz=float(get("sample_rate_hz")),
                   mean=get("mean").astype(float))


def uniform_rate(t: np.ndarray, rtol: float = 1e-6) -> float:
    """Sampling rate of a uniformly sampled time vector; ValueError otherwise."""
    t = np.asarray(t, dtype=float).reshape(-1)
    if t.size < 4:
        raise ValueError(f"time vector: {t.size} samples; expected at least 4")
    dt = np.diff(t)
    step = float(np.median(dt))
    if not step > 0 or np.max(np.abs(dt - step)) > rtol * step + 1e-15:
        raise ValueError(f"time vector: not uniformly sampled (steps {dt.min():.3g} … "
                         f"{dt.max():.3g} s); expected a constant time step")
    return 1.0 / step


def detect_transient(t: np.ndarray, x: np.ndarray, *, n_blocks: int = TRANSIENT_BLOCKS,
                     tolerance: float = TRANSIENT_TOLERANCE,
                     max_fraction: float = MAX_TRANSIENT_FRACTION) -> float:
    """End of the start-up transient, in seconds after ``t[0]``.

    Rule: the record is cut into ``n_blocks`` equal blocks; the stationary reference is the
    second half of the record (its mean x̄_ref and the median r_ref of the blocks' RMS about
    x̄_ref).  A block is *settled* when its RMS about x̄_ref lies within ``tolerance`` ·
    max(r_ref, TRANSIENT_NOISE_FLOOR |x̄_ref|) of r_ref and its mean within ``tolerance`` · s
    of x̄_ref, s = max(r_ref, 1e-3 |x̄_ref|): a signal constant to round-off is settled.
    The transient ends at the start of the first block from which every later block is settled
    — for a decaying start-up, when its envelope has fallen into the stationary band; for a
    growing limit cycle, when the envelope has saturated.  Capped at ``max_fraction`` of the
    record (a signal that never settles still leaves its second half for the spectrum).
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    x = np.asarray(x, dtype=float).reshape(-1)
    if t.size != x.size:
        raise ValueError(f"time ({t.size}) and signal ({x.size}): lengths differ")
    if not 4 <= n_blocks <= x.size // 4:
        raise ValueError(f"n_blocks={n_blocks}: expected 4 … {x.size // 4} for {x.size} "
                         "samples")
    blocks = np.array_split(np.arange(x.size), n_blocks)
    ref = x[x.size // 2:]
    mean_ref = float(ref.mean())
    rms = np.array([np.sqrt(np.mean((x[b] - mean_ref) ** 2)) for b in blocks])
    means = np.array([x[b].mean() for b in blocks])
    r_ref = float(np.median(rms[n_blocks // 2:]))
    s = max(r_ref, 1e-3 * abs(mean_ref), np.finfo(float).tiny)
    floor = max(r_ref, TRANSIENT_NOISE_FLOOR * abs(mean_ref), np.finfo(float).tiny)
    settled = (np.abs(rms - r_ref) <= tolerance * floor) & (
        np.abs(means - mean_ref) <= tolerance * s)
    unsettled = np.nonzero(~settled)[0]
    first = 0 if unsettled.size == 0 else int(unsettled[-1]) + 1
    start = t[blocks[first][0]] if first < n_blocks else t[-1]
    return float(min(start - t[0], max_fraction * (t[-1] - t[0])))


def analysis_window(t: np.ndarray, transient_s: float) -> np.ndarray:
    """Boolean mask of the samples at or after ``t[0] + transient_s``."""
    t = np.asarray(t, dtype=float).reshape(-1)
    if not 0.0 <= transient_s < t[-1] - t[0]:
        raise ValueError(f"transient_s={transient_s!r}: expected 0 <= transient < the record "
                         f"length {t[-1] - t[0]:.6g} s")
    return t >= t[0] + transient_s - 1e-12 * max(1.0, abs(t[0]))


@functools.lru_cache(maxsize=16)
def _window(name: str, n: int) -> np.ndarray:
    w = signal.get_window(name, n, fftbins=True)
    w.setflags(write=False)
    return w


def amplitude_spectrum(x: np.ndarray, sample_rate_hz: float, *, window: str = "hann",
                       scale: float = 1.0) -> Spectrum:
    """Single-sided, amplitude-corrected spectrum of ``x`` along axis 0 (mean removed).

    ``scale`` multiplies the result (1e-3 for N -> kN); ``mean`` is the removed mean (scaled).
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    if n < 8:
        raise ValueError(f"signal: {n} samples; expected at least 8 for a spectrum")
    w = _window(window, n)
    mean = x.mean(axis=0)
    shape = (n,) + (1,) * (x.ndim - 1)
    X = sfft.rfft((x - mean) * w.reshape(shape), axis=0)
    amp = 2.0 * np.abs(X) / w.sum()
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    f = sfft.rfftfreq(n, d=1.0 / sample_rate_hz)
    return Spectrum(frequency_hz=f, amplitude=scale * amp, window=window, n_samples=n,
                    sample_rate_hz=float(sample_rate_hz), mean=scale * np.asarray(mean))


def window_response(window: str, n: int, delta) -> np.ndarray:
    """W(δ) = |Σ w_n e^{−2πiδn/N}| / Σ w_n: the window's amplitude response at δ bins off."""
    w = _window(window, n)
    d = np.atleast_1d(np.asarray(delta, dtype=float))
    ph = np.exp(-2j * np.pi * np.outer(d, np.arange(n)) / n)
    return np.abs(ph @ w) / w.sum()


@functools.lru_cache(maxsize=16)
def _response_spline(window: str, n: int) -> interpolate.CubicSpline:
    """W(δ) on 0 <= δ <= 1.5 bins: chirp-z transform of the window (:func:`scipy.signal.
    zoom_fft`) on a 1/256-bin grid, cubic spline between (error < 1e-9)."""
    w = _window(window, n)
    d = np.linspace(0.0, 1.5, 385)
    W = np.abs(signal.zoom_fft(w, [0.0, 1.5], m=d.size, fs=n, endpoint=True)) / w.sum()
    return interpolate.CubicSpline(d, W)


def tone_estimate(spec: Spectrum, k: int, column: int | None = None) -> tuple[float, float,
                                                                                  float]:
    """(frequency_hz, amplitude, δ) of the tone whose largest bin is ``k``, with the
    fractional-bin interpolation of the module docstring (δ in bins, signed)."""
    a = spec.amplitude if column is None else spec.amplitude[:, column]
    if not 1 <= k < a.size - 1:
        return float(spec.frequency_hz[k]), float(a[k]), 0.0
    side = 1 if a[k + 1] >= a[k - 1] else -1
    if a[k] <= 0.0:
        return float(spec.frequency_hz[k]), 0.0, 0.0
    rho = a[k + side] / a[k]
    n = spec.n_samples

    W = _response_spline(spec.window, n)

    def ratio(d):
        return W(1.0 - d) / W(d) - rho

    lo, hi = ratio(0.0), ratio(0.5)  # ratio(δ) increases from W(1)/W(0) − ρ to 1 − ρ
    if lo >= 0.0:
        d = 0.0
    elif hi <= 0.0:
        d = 0.5
    else:
        d = optimize.brentq(ratio, 0.0, 0.5, xtol=1e-10)
    delta = side * d
    amp = float(a[k] / W(d))
    return float((k + delta) * spec.resolution_hz), amp, float(delta)


def welch_psd(x: np.ndarray, sample_rate_hz: float, *, segment_s: float, window: str = "hann",
              scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD along axis 0 (:func:`scipy.signal.welch`, 50 % overlap, mean of each
    segment removed); units of the input times ``scale``, squared, per Hz.  The segment is
    clipped to the record."""
    x = np.asarray(x, dtype=float)
    nper = int(min(x.shape[0], max(8, round(segment_s * sample_rate_hz))))
    f, p = signal.welch(scale * x, fs=sample_rate_hz, window=window, nperseg=nper,
                        noverlap=nper // 2, detrend="constant", scaling="density", axis=0)
    return f, p
