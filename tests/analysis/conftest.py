"""Synthetic simulation artifacts (layout of schema railsqueal.simulation/1) and wheelset modes
for the post-processing tests: known tones, a decaying start-up transient, noise, a
stick/slip tangential force, modal coordinates and contact-patch snapshots."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.contact.types import ADHESION, OUTSIDE, SLIP

DT = 1.0e-5
DURATION = 0.2
R0 = 0.46


def _sines(t, tones):
    return sum(a * np.sin(2 * np.pi * f * t + ph) for f, a, ph in tones)


def make_sim(tones_inner, *, seed=0, friction=0.4, radius_m=500.0, speed_m_s=22.18,
             rotating=True, with_patch=True, tone_modes=None):
    """Datasets + attrs of a synthetic run.  ``tones_inner``: (f Hz, amplitude N, phase) of the
    inner F2; the outer F2 carries a 2.5 kHz tone; ``tone_modes``: {frequency: mode indices}
    for the modal coordinates (8 modes, see :func:`make_modes`)."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(DURATION / DT))) * DT
    transient = 3000.0 * np.exp(-t / 0.004) * np.cos(2 * np.pi * 700.0 * t)
    ds = {"time_s": t}
    f_main = tones_inner[0][0] if tones_inner else 1000.0
    for side, tones in (("inner", tones_inner), ("outer", [(2500.0, 800.0, 0.2)])):
        F2 = 4000.0 + transient + _sines(t, tones) + rng.normal(0.0, 5.0, t.size)
        F3 = 5.0e4 + 0.5 * transient + _sines(t, [(f_main, 300.0, 0.0)]) + rng.normal(0, 5.0,
                                                                                      t.size)
        bound = friction * F3
        # stick/slip: the tangential force reaches the bound once per cycle of the main tone
        ft = bound * np.minimum(1.0, 0.9 + 0.15 * np.sin(2 * np.pi * f_main * t))
        sat = ft >= bound
        ds |= {f"{side}/F1": 0.3 * F2, f"{side}/F2": F2, f"{side}/F3": F3,
               f"{side}/traction_bound": bound, f"{side}/tangential_force": ft,
               f"{side}/xi1": np.full(t.size, -1e-3), f"{side}/xi2": np.full(t.size, 4e-3),
               f"{side}/spin": np.full(t.size, 0.5),
               f"{side}/slip_fraction": np.where(sat, 1.0, 0.4),
               f"{side}/contact_loss": np.zeros(t.size, dtype=np.int8),
               f"{side}/iterations": np.full(t.size, 3, dtype=np.int32)}
    tm = t[::2]
    q = 1e-7 * rng.normal(size=(tm.size, 8))
    for f, idx in (tone_modes or {}).items():
        for k, j in enumerate(idx):
            q[:, j] += 1e-4 * np.sin(2 * np.pi * f * tm + k * np.pi / 2)
    ds |= {"modal/time_s": tm, "modal/wheelset_q": q}
    if with_patch:
        pt = np.linspace(0.19, 0.1999, 12)
        n1, n2 = 12, 8
        x1 = np.linspace(-6e-3, 6e-3, n1)
        x2 = np.linspace(-4e-3, 4e-3, n2)
        X1, X2 = np.meshgrid(x1, x2, indexing="ij")
        inside = (X1 / 6.5e-3) ** 2 + (X2 / 4.5e-3) ** 2 <= 1.0
        status = np.zeros((pt.size, n1, n2), dtype=np.int8)
        for j, tj in enumerate(pt):
            stick = np.sin(2 * np.pi * f_main * tj) < 0.6
            leading = X1 > -6e-3 + 12e-3 * (0.2 + 0.6 * (j % 3) / 2)
            st = np.where(inside, SLIP, OUTSIDE)
            if stick:
                st = np.where(inside & leading, ADHESION, st)
            status[j] = st
        for side in ("inner", "outer"):
            ds |= {f"patch/{side}/status": status,
                   f"patch/{side}/traction": np.zeros((pt.size, 2, n1, n2)),
                   f"patch/{side}/pressure": np.where(inside, 1e9, 0.0)[None].repeat(pt.size, 0),
                   f"patch/{side}/x1": x1, f"patch/{side}/x2": x2}
        ds["patch/time_s"] = pt
    attrs = {"simulation": "synthetic", "time_step_s": DT, "speed_m_s": speed_m_s,
             "angular_velocity_rad_s": speed_m_s / R0,  # the physical spin, also when the
             "friction": friction, "radius_m": radius_m,  # formulation is non-rotating
             "rotating_wheelset": int(rotating)}
    return ds, attrs


def make_modes():
    """Eight modes: rigid spin; (2,0,a) wheel pair 1590 Hz; (4,0,a) wheel pair 3210 Hz; n = 0
    axle mode 3840 Hz with radial axle motion; (5,1,a) wheel pair 4830 Hz.  A and D of a thin
    ring's axial modes (A_cs = 2n, D = −n²): the spinning pair splits into f0 ± nΩ/2π."""
    f = np.array([0.0, 1590.0, 1590.0, 3210.0, 3210.0, 3840.0, 4830.0, 4830.0])
    n = np.array([0, 2, 2, 4, 4, 0, 5, 5])
    kind = np.array([1, 0, 1, 0, 1, 0, 0, 1])
    partner = np.array([0, 2, 1, 4, 3, 5, 7, 6])
    A = np.zeros((8, 8))
    D = np.zeros((8, 8))
    for c, s in ((1, 2), (3, 4), (6, 7)):
        A[c, s], A[s, c] = 2.0 * n[c], -2.0 * n[c]
        D[c, c] = D[s, s] = -float(n[c]) ** 2
    part = np.array(["wheel", "wheel", "wheel", "wheel", "wheel", "axle", "wheel", "wheel"])
    return {"frequency_hz": f, "omega2": (2 * np.pi * f) ** 2, "order_n": n, "kind": kind,
            "partner": partner, "rigid": np.array([1, 0, 0, 0, 0, 0, 0, 0], dtype=np.int8),
            "label_m": np.array([0, 0, 0, 0, 0, 0, 1, 1]),
            "label_direction": np.array(["t", "a", "a", "a", "a", "r", "a", "a"], dtype=object),
            "label_part": part.astype(object),
            "label_part_direction": np.array(["t", "a", "a", "a", "a", "r", "a", "a"],
                                             dtype=object),
            "energy_fraction": np.tile([0.1, 0.9, 0.0], (8, 1)), "A": A, "D": D}


SIM_I_TONES = [(1600.0, 1500.0, 0.3), (3200.0, 400.0, 1.0), (4800.0, 150.0, 2.0)]


@pytest.fixture(scope="session")
def sim_factory():
    return make_sim


@pytest.fixture(scope="session")
def modes():
    return make_modes()


@pytest.fixture(scope="session")
def sim_I():
    return make_sim(SIM_I_TONES, tone_modes={1600.0: (1, 2), 3200.0: (3, 4), 4800.0: (6, 7)})


@pytest.fixture(scope="session")
def spectra_runs():
    """spectrum datasets and attrs of I (as the paper's), III (main peak off the paper's),
    II and II-norot (a rotating/non-rotating pair)."""
    from railsqueal.analysis.stage import run_spectrum

    cases = {
        "I": make_sim(SIM_I_TONES, tone_modes={1600.0: (1, 2), 3200.0: (3, 4),
                                               4800.0: (6, 7)}),
        "III": make_sim([(2000.0, 1200.0, 0.0)], seed=3, radius_m=120.0, speed_m_s=10.87),
        "II": make_sim([(1610.0, 900.0, 0.0), (3840.0, 300.0, 0.0)], seed=4, friction=0.32),
        "II-norot": make_sim([(1590.0, 700.0, 0.0), (3840.0, 300.0, 0.0)], seed=5,
                             friction=0.32, rotating=False),
    }
    spectra = {k: run_spectrum(ds, attrs) for k, (ds, attrs) in cases.items()}
    attrs = {k: a for k, (_, a) in cases.items()}
    return spectra, attrs, cases
