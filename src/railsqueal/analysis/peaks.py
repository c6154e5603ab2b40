"""Tonal peaks of an amplitude spectrum, their harmonic relations, stick/slip phases (issue 12).

Pure functions, no I/O; the rules and the defaults are justified in docs/theory/spectra.md.

A *tonal peak* is a local maximum of the amplitude spectrum (:func:`scipy.signal.find_peaks`)
inside [``min_frequency_hz``, ``max_frequency_hz``] that

1. stands ``prominence_db`` above the broadband floor, the running median of the spectrum over
   ``floor_width_hz`` (:func:`scipy.ndimage.median_filter`); default 15 dB: on a pure-noise
   spectrum the amplitude of a bin is Rayleigh distributed, P(A > c·median) = 2^(−c²), so 15 dB
   (c = 5.62) gives 3e-10 false peaks per bin — none in a 10^6-bin spectrum;
2. stands ``leakage_margin_db`` above the window leakage of every stronger peak (the sum of
   A_j·W(|f − f_j|/Δf) over them, W the window's amplitude response, envelope over ±½ bin):
   without noise the side lobes of a strong tone are local maxima far above a numerical floor;
3. is within ``min_level_below_main_db`` of the main (largest) peak; at most ``max_peaks``
   (the strongest) are kept;
4. has an amplitude of at least ``min_amplitude_kn`` (in the spectrum's units: the stage's
   force spectra are in kN): a run that sits at its equilibrium has a spectrum of round-off
   (1e-15 kN) whose local structure passes the relative tests 1–3, and a tone of a
   millinewton is not squeal either (the paper's peaks are 0.5–2.2 kN).

Frequency and amplitude come from :func:`railsqueal.analysis.spectrum.tone_estimate`
(scalloping undone); the bandwidth is the −3 dB width (:func:`scipy.signal.peak_widths`, linear
interpolation between bins) — 1.44 bins for a stationary tone under a Hann window, wider for a
decaying or frequency-modulated one.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as sfft
from scipy import ndimage, signal

from railsqueal.analysis.spectrum import Spectrum, _window, tone_estimate

__all__ = ["DEFAULTS", "PeakSet", "merge_options", "broadband_floor", "find_tonal_peaks",
           "harmonic_relations", "slip_phases", "phase_intervals", "cycle_frequency"]

#: Default peak-detection options (the ``analysis`` config section; docs/theory/spectra.md).
DEFAULTS = {
    "prominence_db": 15.0,
    "floor_width_hz": 500.0,
    "min_floor_bins": 21,
    "leakage_margin_db": 6.0,
    "min_level_below_main_db": 40.0,
    "max_peaks": 8,
    "min_frequency_hz": 200.0,
    "max_frequency_hz": 10000.0,
    "harmonic_tolerance_bins": 1.0,
    "min_amplitude_kn": 1.0e-3,
}
_OVERSAMPLE = 16


@dataclass
class PeakSet:
    """Detected peaks, sorted by frequency; ``main`` indexes the largest (−1: no peak)."""

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    bin: np.ndarray
    level_db: np.ndarray  #: height above the broadband floor, dB
    bandwidth_hz: np.ndarray
    main: int
    floor: np.ndarray = field(repr=False)  #: broadband floor on the spectrum's grid (NaN
    #: away from the searched band)
    resolution_hz: float = 0.0

    def __len__(self) -> int:
        return int(self.frequency_hz.size)

    @property
    def is_main(self) -> np.ndarray:
        out = np.zeros(len(self), dtype=np.int8)
        if self.main >= 0:
            out[self.main] = 1
        return out

    _FIELDS = (("frequency_hz", "Hz", "frequency (interpolated between bins)"),
               ("amplitude", None, "amplitude (scalloping undone)"),
               ("bin", "1", "index of the largest bin"),
               ("level_db", "dB", "height above the broadband floor"),
               ("bandwidth_hz", "Hz", "-3 dB bandwidth"),
               ("is_main", "1", "1 for the main (largest) peak"))

    def to_datasets(self, prefix: str, units: str) -> dict:
        """``{prefix}/peaks/…`` and ``{prefix}/floor`` datasets (array, units, description)."""
        out = {f"{prefix}/peaks/{name}": (np.asarray(getattr(self, name)), u or units,
                                          f"tonal peaks: {d}") for name, u, d in self._FIELDS}
        out[f"{prefix}/peaks/resolution_hz"] = (np.asarray(self.resolution_hz), "Hz",
                                                "frequency resolution of the spectrum")
        out[f"{prefix}/floor"] = (self.floor, units, "broadband floor: running median of the "
                                                     "amplitude spectrum (NaN off the band)")
        return out

    @classmethod
    def from_datasets(cls, datasets, prefix: str) -> PeakSet:
        """Inverse of :meth:`to_datasets` (arrays or (array, units, description) values)."""
        from railsqueal.io import dataset_array

        def get(name):
            return dataset_array(datasets, f"{prefix}/{name}")

        is_main = get("peaks/is_main").astype(int).reshape(-1)
        src = datasets.datasets if hasattr(datasets, "datasets") else datasets
        floor = get("floor").astype(float) if f"{prefix}/floor" in src else np.zeros(0)
        return cls(frequency_hz=get("peaks/frequency_hz").astype(float).reshape(-1),
                   amplitude=get("peaks/amplitude").astype(float).reshape(-1),
                   bin=get("peaks/bin").astype(int).reshape(-1),
                   level_db=get("peaks/level_db").astype(float).reshape(-1),
                   bandwidth_hz=get("peaks/bandwidth_hz").astype(float).reshape(-1),
                   main=int(np.argmax(is_main)) if is_main.any() else -1, floor=floor,
                   resolution_hz=float(get("peaks/resolution_hz")))

    def to_frame(self):
        import pandas as pd

        return pd.DataFrame({"frequency_hz": self.frequency_hz, "amplitude": self.amplitude,
                             "level_db": self.level_db, "bandwidth_hz": self.bandwidth_hz,
                             "main": self.is_main.astype(bool)})


def merge_options(defaults: dict, opts, where: str) -> dict:
    """``defaults`` updated by ``opts``; ValueError naming ``where`` for an unknown key."""
    out = dict(defaults)
    for key, value in (opts or {}).items():
        if key not in defaults:
            raise ValueError(f"{where}{key}: unknown option; expected one of "
                             f"{', '.join(sorted(defaults))}")
        out[key] = value
    return out


def _db(a: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.maximum(a, np.finfo(float).tiny))


def broadband_floor(amplitude: np.ndarray, width_bins: int) -> np.ndarray:
    """Running median of ``amplitude`` over ``width_bins`` (odd, >= 3) bins."""
    width = max(3, int(width_bins) | 1)
    return ndimage.median_filter(np.asarray(amplitude, dtype=float), size=width,
                                 mode="nearest")


@functools.lru_cache(maxsize=8)
def _leakage_table(window: str, n: int) -> np.ndarray:
    """Envelope (max over ±½ bin) of the window response W(δ) on δ = j / _OVERSAMPLE."""
    w = _window(window, n)
    W = np.abs(sfft.rfft(w, n=n * _OVERSAMPLE)) / w.sum()
    env = ndimage.maximum_filter1d(W, size=_OVERSAMPLE + 1, mode="nearest")
    env.setflags(write=False)
    return env


def _leakage(spec: Spectrum, offsets_bins: np.ndarray) -> np.ndarray:
    env = _leakage_table(spec.window, spec.n_samples)
    j = np.minimum(np.rint(np.abs(offsets_bins) * _OVERSAMPLE).astype(int), env.size - 1)
    return env[j]


def _empty(floor, df) -> PeakSet:
    z = np.zeros(0)
    return PeakSet(z, z, np.zeros(0, dtype=int), z, z, -1, floor, df)


def find_tonal_peaks(spec: Spectrum, column: int | None = None, **options) -> PeakSet:
    """Tonal peaks of ``spec`` (of its ``column`` if the amplitude is 2-D); options: see
    :data:`DEFAULTS` and the module docstring."""
    o = merge_options(DEFAULTS, options, "peak option ")
    a = np.asarray(spec.amplitude if column is None else spec.amplitude[:, column], dtype=float)
    f = spec.frequency_hz
    df = spec.resolution_hz
    width = max(int(o["min_floor_bins"]), int(round(o["floor_width_hz"] / df)))
    band = (f >= o["min_frequency_hz"]) & (f <= o["max_frequency_hz"])
    floor = np.full(a.shape, np.nan)
    if band.any():  # the floor only where it is needed (median filters are slow)
        i0, i1 = np.flatnonzero(band)[[0, -1]]
        sl = slice(max(0, i0 - width), min(a.size, i1 + width + 1))
        floor[sl] = broadband_floor(a[sl], width)
    level = _db(a) - _db(floor)
    cand, _ = signal.find_peaks(np.where(band, _db(a), -np.inf),
                                height=np.where(band, _db(floor) + o["prominence_db"], np.inf))
    if cand.size == 0:
        return _empty(floor, df)
    est = np.array([tone_estimate(spec, int(k), column) for k in cand])
    loud = est[:, 1] >= float(o["min_amplitude_kn"])
    if not loud.any():
        return _empty(floor, df)
    cand, est = cand[loud], est[loud]
    order = np.argsort(-est[:, 1], kind="stable")
    margin = 10.0 ** (o["leakage_margin_db"] / 20.0)
    kept: list[int] = []
    for i in order:
        if kept:
            stronger = est[kept]
            leak = np.sum(stronger[:, 1] * _leakage(spec, (est[i, 0] - stronger[:, 0]) / df))
            if est[i, 1] <= margin * leak:
                continue
            if _db(est[i, 1]) < _db(est[kept[0], 1]) - o["min_level_below_main_db"] - 1e-3:
                continue
        kept.append(int(i))
        if len(kept) >= int(o["max_peaks"]):
            break
    keep = np.array(sorted(kept, key=lambda i: est[i, 0]), dtype=int)
    k = cand[keep]
    dba = _db(a)
    prom = signal.peak_prominences(dba, k)
    widths = signal.peak_widths(dba, k, rel_height=1.0,
                                prominence_data=(np.full(k.size, 3.0), prom[1], prom[2]))[0]
    amp = est[keep, 1]
    return PeakSet(frequency_hz=est[keep, 0], amplitude=amp, bin=k, level_db=level[k],
                   bandwidth_hz=widths * df, main=int(np.argmax(amp)), floor=floor,
                   resolution_hz=df)


def harmonic_relations(frequency_hz, resolution_hz: float, tolerance_bins: float = 1.0,
                       fundamentals=None) -> list[dict]:
    """Pairs (base, multiple) with f_multiple ≈ k f_base, k >= 2.

    ``fundamentals`` (optional, Hz) are extra bases that need not be peaks (e.g. the stick/slip
    cycle rate), reported with base index −1 − j.  Rule: each frequency is uncertain by ½ bin,
    so k f_base − f_multiple by (k + 1)/2 bins; a relation holds when |f_multiple − k f_base| <=
    ``tolerance_bins`` · (k + 1)/2 · Δf.  Returns dicts base, multiple, order, base_hz,
    multiple_hz, deviation_hz, tolerance_hz.
    """
    f = np.asarray(frequency_hz, dtype=float).reshape(-1)
    bases = [(i, float(fi)) for i, fi in enumerate(f)]
    bases += [(-1 - j, float(fj)) for j, fj in enumerate(np.atleast_1d(fundamentals or []))]
    out = []
    for ib, fb in bases:
        if not fb > 0:
            continue
        for im, fm in enumerate(f):
            k = int(round(fm / fb))
            if k < 2:
                continue
            tol = tolerance_bins * 0.5 * (k + 1) * resolution_hz
            dev = fm - k * fb
            if abs(dev) <= tol:
                out.append({"base": ib, "multiple": im, "order": k, "base_hz": fb,
                            "multiple_hz": float(fm), "deviation_hz": float(dev),
                            "tolerance_hz": float(tol)})
    return out


def slip_phases(tangential, bound, slip_fraction=None, tolerance: float = 0.01) -> np.ndarray:
    """Boolean mask of the *slip* phases: the tangential force at the traction bound,
    |F_t| >= (1 − ``tolerance``) μF3 (or, where given, slip fraction >= 1 − ``tolerance``);
    the rest is *stick* (part of the patch in adhesion)."""
    ft = np.asarray(tangential, dtype=float)
    mu_f3 = np.asarray(bound, dtype=float)
    mask = (mu_f3 > 0) & (ft >= (1.0 - tolerance) * mu_f3)
    if slip_fraction is not None:
        mask |= np.asarray(slip_fraction, dtype=float) >= 1.0 - tolerance
    return mask


def phase_intervals(t, mask) -> list[tuple[float, float]]:
    """(start, end) times of the runs of True in ``mask``."""
    t = np.asarray(t, dtype=float)
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return [(float(t[a]), float(t[min(b, t.size) - 1])) for a, b in zip(edges[::2],
                                                                      edges[1::2], strict=True)]


def cycle_frequency(t, mask) -> float:
    """Stick/slip cycle rate: number of stick -> slip transitions per second (0 if none)."""
    t = np.asarray(t, dtype=float)
    m = np.asarray(mask, dtype=bool)
    onsets = np.count_nonzero(~m[:-1] & m[1:])
    duration = float(t[-1] - t[0])
    return onsets / duration if duration > 0 else 0.0
