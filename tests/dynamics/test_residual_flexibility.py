"""Quasi-static residual flexibility (``dynamics.dynamic_f_max_hz``, docs/theory/dynamics.md §9)
on the test configuration (3 kHz basis: 103 wheelset, 2 × 793 rail modes): the modes above
2 kHz (rails 2.2 kHz) taken quasi-statically.

References: the full basis' receptance at the contacts (a second evaluation, every mode
dynamic), and the stability analysis of the same split system (an independent code: the
closed-loop eigenvalues of the linearised step) for the time loop's growth rate."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

F_DYNAMIC = 2000.0


@pytest.fixture(scope="module")
def split_III(pipeline_workdir, system_builder):
    from railsqueal.dynamics.system import quasi_static_split

    system, full, opts, axle = system_builder(pipeline_workdir, "III")
    split, _, _, _ = system_builder(pipeline_workdir, "III", dynamic_f_max_hz=F_DYNAMIC)
    again = quasi_static_split(system, F_DYNAMIC, float(full["track"]["frequency_margin"]))
    return system, split, again, full, opts, axle


def test_assembly_option_equals_the_split_function(split_III):
    system, split, again, *_ = split_III
    assert split.nw == again.nw < system.nw and split.nr == again.nr < system.nr
    np.testing.assert_array_equal(split.residual_G0, again.residual_G0)
    assert split.info["n_quasi_static_wheelset"] == system.nw - split.nw
    assert split.info["n_quasi_static_rail"] == system.nr - split.nr
    fw = np.sqrt(np.maximum(split.omega2_w[~split.rigid], 0)) / (2 * np.pi)
    assert fw.max() <= F_DYNAMIC


def test_quasi_static_modes_reproduce_the_full_basis_below_the_cut(split_III):
    """G(s) of the dynamic modes plus G₀ + sG₁ equals the full basis' G(s) at the contacts up to
    the dropped modes' inertia, O((f/f_d)²): every channel within (f/2 kHz)² of its row's
    largest entry (measured 3e-5 at 100 Hz, 6.7e-3 at 600 Hz), at least 10 times closer than
    the truncated basis without the residual (0.6-11 %)."""
    from railsqueal.stability.coupled import structure_model

    system, split, *_ = split_III
    bare = dataclasses.replace(split, residual_G0=np.zeros((6, 6)),
                               residual_G1=np.zeros((6, 6)))
    m_full, m_split, m_bare = (structure_model(x) for x in (system, split, bare))
    for f in (100.0, 300.0, 600.0):
        s = 2j * np.pi * f
        G = m_full.G(s)
        scale = np.abs(G).max(axis=1, keepdims=True)
        err = np.abs((m_split.G(s) - G) / scale).max()
        err_bare = np.abs((m_bare.G(s) - G) / scale).max()
        assert err <= (f / F_DYNAMIC) ** 2, (f, err)
        assert err_bare >= 10 * err, (f, err, err_bare)


def test_residual_flexibility_refused_with_a_single_pass_contact_model(split_III):
    from railsqueal.dynamics import simulate as dsim

    _, split, _, full, opts, axle = split_III
    with pytest.raises(ValueError, match="dynamic_f_max_hz.*fastsim"):
        dsim.prepare(split, dt=1e-5, duration=1e-4, axle_load=axle,
                     options=dict(opts, contact_model="fastsim"))


def test_cut_below_every_flexible_mode_is_refused(pipeline_workdir, system_builder):
    with pytest.raises(ValueError, match="dynamic_f_max_hz = 1.0 Hz leaves no flexible"):
        system_builder(pipeline_workdir, "III", dynamic_f_max_hz=1.0)


def test_time_loop_grows_at_the_eigenvalue_of_the_split_system(split_III):
    """A seeded run of Simulation III (0.01 N s lateral at the inner contact, 0.12 s, Kalker's
    non-steady contact solved again within each step until the residual's inputs are
    consistent): the (3,0,a) onset's growth rate (matrix pencil of the band-passed inner F2
    over 0.02-0.12 s) equals the split system's analysis within 0.15 1/s (measured +5.52
    against +5.45; over 0.3 s +5.451), and differs from the analysis without the residual
    (+5.15, the truncation alone) by more than that: the loop carries the residual."""
    from scipy import signal

    from railsqueal.analysis.pencil import matrix_pencil
    from railsqueal.dynamics import loop as L
    from railsqueal.dynamics import simulate as dsim
    from railsqueal.stability.coupled import analyse

    system, split, _, full, opts, axle = split_III
    dt = float(full["discretisation"]["time_step_s"])
    o = dict(opts, start_impulse_n_s=0.01, patch_window_s=0.0, energy_audit=False)
    run = dsim.prepare(split, dt=dt, duration=0.12, options=o, axle_load=axle)
    sigma = {}
    for name, sysm in (("split", split), ("full", system)):
        # the contacts' start states depend on the contact parameters only: shared
        res = analyse(sysm, run.states, dt, f_max_hz=1500.0)
        lam = res.eigenvalues[~res.rigid]
        j = np.argmin(np.abs(lam.imag / (2 * np.pi) - 998.0))
        assert abs(lam[j].imag / (2 * np.pi) - 998.0) < 5.0
        sigma[name] = lam[j].real
    code, _ = dsim._chunk(run, run.n_steps)
    assert code == L.OK
    stats = run.arrays["res_stats"]
    # the outer iteration of the residual flexibility: contact solves per step (measured 3.82:
    # the first solve, the corrections, the confirming one) and the most in one step
    # (measured 6): it must iterate (≥ 2 per step on average: the residual term moves the
    # inputs) and stay near the measured cost (≤ 1.6× of it; at most 10 solves in a step)
    assert 2.0 <= stats[0] / run.n_steps <= 6.0, stats[0] / run.n_steps
    assert stats[1] <= 10, stats[1]
    x = run.arrays["rec"][:, 0, L.R_F2]
    t = np.arange(x.size) * dt
    y = x[t > 0.02] - x[t > 0.02].mean()
    sos = signal.butter(4, [850.0, 1150.0], btype="band", fs=1 / dt, output="sos")
    y = signal.sosfiltfilt(sos, y)[1000:-1000][::5]
    fit, _ = matrix_pencil(y, 5 * dt, order=6)
    j = np.argmin(np.abs(fit.imag / (2 * np.pi) - 998.0))
    assert abs(fit[j].imag / (2 * np.pi) - 998.0) < 1.0
    assert abs(fit[j].real - sigma["split"]) < 0.15, (fit[j], sigma)
    assert abs(sigma["split"] - sigma["full"]) > 0.2, sigma
    assert abs(fit[j].real - sigma["full"]) > 0.15, (fit[j], sigma)


def test_stages_with_modes_taken_quasi_statically(pipeline_workdir, tmp_path):
    """`railsqueal simulate` and `railsqueal stability` with the overlay
    dynamics.dynamic_f_max_hz: 2000 on the pipeline's artifacts: the log reports the residual
    and its contact solves, the artifact maps its modal coordinates to the modes artifact's
    basis, the modal energy shares of the spectrum stage are laid out on that basis (zero on the
    quasi-static modes), and the analysis labels its eigenvalues with the dynamic modes'."""
    import subprocess
    import sys

    from railsqueal import config as rsconfig
    from railsqueal import io
    from railsqueal.analysis.stage import _modal_shares

    cfg = rsconfig.load(pipeline_workdir / "config/test.yaml")
    results = pipeline_workdir / cfg["results_dir"]
    overlay = tmp_path / "residual.yaml"
    overlay.write_text("discretisation: {duration_s: 0.004}\n"
                       f"dynamics: {{dynamic_f_max_hz: {F_DYNAMIC}, modal_window_s: 0.004,"
                       " patch_window_s: 0.0005}\n")
    common = ["--sim", "III", "--configfile", str(pipeline_workdir / "config/test.yaml"),
              "--configfile", str(overlay), "--wheelset", str(results / "wheelset/modes.h5"),
              "--rail", str(results / "track/rail_modes.h5"),
              "--curving", str(results / "curving/III.h5")]
    out = tmp_path / "III.h5"
    proc = subprocess.run([sys.executable, "-m", "railsqueal.cli", "simulate", *common,
                           "--output", str(out)], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "residual flexibility of 41 wheelset and 246 rail modes" in proc.stderr
    art = io.read_artifact(out)
    modes = io.read_artifact(results / "wheelset/modes.h5")
    n_basis = modes.datasets["omega2"].size
    idx = np.asarray(art.datasets["modal/wheelset_mode_index"])
    assert int(np.asarray(art.datasets["modal/wheelset_modes_in_basis"])) == n_basis
    assert idx.size == np.asarray(art.datasets["modal/wheelset_q"]).shape[1] == n_basis - 41
    f_basis = np.sqrt(np.maximum(np.asarray(modes.datasets["omega2"]), 0)) / (2 * np.pi)
    assert f_basis[idx].max() <= F_DYNAMIC < np.delete(f_basis, idx).min()
    shares = _modal_shares(art.datasets, 0.0, np.array([1000.0]), "hann")[
        "inner/F2/peaks/modal_energy_share"][0]
    assert shares.shape == (1, n_basis)
    np.testing.assert_allclose(shares.sum(), 1.0, rtol=1e-12)
    assert np.all(np.delete(shares, idx, axis=1) == 0.0)
    stab = tmp_path / "III-stability.h5"
    proc = subprocess.run([sys.executable, "-m", "railsqueal.cli", "stability", *common,
                           "--output", str(stab)], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    sa = io.read_artifact(stab)
    assert any("(3,0,a)" in str(x) for x in np.asarray(sa.datasets["wheel_mode_label"]))
