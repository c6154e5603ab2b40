"""The stability analysis of the coupled system (railsqueal.stability.coupled) on the test
configuration's Simulation I: the structure's pole–residue form against dense eigenvalues and
direct receptances, the contact removed (the open-loop poles come back to 1e-9), the stage's
artifact and table from the shared pipeline run, and the cross-check of issue 13 — a time-domain
run started on a closed-loop eigenvector follows that eigenvalue."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railsqueal import io

TEST_RESULTS = "results/test"  # config/test.yaml results_dir

F_MAX = 1500.0  # Hz, as config/test.yaml's stability.f_max_hz


@pytest.fixture(scope="module")
def small(system_I, rail_truncator):
    """Simulation I with the rails cut to 8 |k| blocks (dense checks)."""
    from railsqueal.stability.coupled import structure_model

    system = rail_truncator(system_I[0], 8)
    return system, structure_model(system)


def _dense_structure(system):
    nw, nr = system.nw, system.nr
    Aw = np.block([[np.zeros((nw, nw)), np.eye(nw)], [-system.K_w, -system.C_w]])
    Ar = np.block([[np.zeros((nr, nr)), np.eye(nr)],
                   [-system.K_r.toarray(), -system.C_r.toarray()]])
    return Aw, Ar


def test_open_loop_poles_are_the_dense_eigenvalues(small):
    """Every flexible pole of the pole–residue form (wheelset with Ω, the frame rotation and
    modal damping; both rails in the moving frame) is an eigenvalue of the dense first-order
    matrices to 1e-9 relative, with the rails' twice (two rails); the rotating wheelset's
    (n ≥ 1) cosine/sine pairs are split (ω ± nΩ-like)."""
    system, model = small
    Aw, Ar = _dense_structure(system)
    ref = np.concatenate([np.linalg.eigvals(Aw), np.linalg.eigvals(Ar), np.linalg.eigvals(Ar)])
    poles = model.all_poles
    r = model.cluster_radius
    flex_p = np.sort_complex(poles[np.abs(poles) > r])
    flex_r = np.sort_complex(ref[np.abs(ref) > r])
    assert flex_p.size == flex_r.size
    for lam in flex_p:
        assert np.min(np.abs(flex_r - lam)) <= 1e-9 * abs(lam)
    # the rigid cluster has the 2 x 6 eigenvalues of the free body
    assert np.count_nonzero((np.abs(poles) <= r) & (model.owner == 0)) == 12
    fw = np.sort(np.abs(np.linalg.eigvals(Aw).imag[np.linalg.eigvals(Aw).imag > r]))
    assert np.min(np.diff(fw)[fw[1:] < 2 * math.pi * 1500]) < 2 * math.pi * 30  # pairs
    assert system.rotating


def test_receptance_equals_a_direct_solve(small):
    """G(s) of the pole–residue form (simple poles, the rigid-body cluster, the grouped
    near-coincident pairs) equals C (sI − A)⁻¹ B solved directly, at points across the band."""
    from railsqueal.stability.coupled import _channel_rows

    system, model = small
    Aw, Ar = _dense_structure(system)
    nw, nr = system.nw, system.nr
    rows = [_channel_rows(system, c) for c in system.contacts]
    for s in (1j * 2 * math.pi * 137.0, 30.0 + 1j * 2 * math.pi * 780.0,
              -20.0 + 1j * 2 * math.pi * 1900.0, 5.0 + 2j):
        G = np.zeros((6, 6), complex)
        Bw = np.vstack([np.zeros((nw, 6)), np.hstack([r[4] for r in rows])])
        Cw = np.vstack([np.hstack([r[0], r[1]]) for r in rows])
        G += Cw @ np.linalg.solve(s * np.eye(2 * nw) - Aw, Bw)
        for k, r in enumerate(rows):
            Br = np.vstack([np.zeros((nr, 3)), r[5]])
            Cr = np.hstack([r[2], r[3]])
            G[3 * k:3 * k + 3, 3 * k:3 * k + 3] += Cr @ np.linalg.solve(s * np.eye(2 * nr) - Ar,
                                                                        Br)
        np.testing.assert_allclose(model.G(s), G, rtol=1e-8, atol=1e-8 * np.abs(G).max())


def test_receptance_derivative_and_pole_trace(small):
    """The compiled sums of G_dG_trace: dG/ds equals a central difference of G (step h =
    1e-6|s|: truncation (h/d)² ≲ 1e-7 at a distance d ≳ 3 1/s from the nearest pole, round-off
    ε d/h ≲ 1e-11; tolerance 1e-5), and the trace
    Σ 1/(s − λ_k) equals the sum over the eigenvalues of the dense matrices — which checks the
    2 × 2 blocks' and the rigid cluster's tr (sI − T)⁻¹ too."""
    system, model = small
    Aw, Ar = _dense_structure(system)
    lam = np.concatenate([np.linalg.eigvals(Aw), np.linalg.eigvals(Ar), np.linalg.eigvals(Ar)])
    for s in (1j * 2 * math.pi * 137.0, 30.0 + 1j * 2 * math.pi * 780.0, 5.0 + 2j):
        g, dg, trace = model.G_dG_trace(s)
        ref = np.sum(1.0 / (s - lam))
        assert abs(trace - ref) <= 1e-9 * np.sum(np.abs(1.0 / (s - lam)))
        h = 1e-6 * abs(s)
        fd = (model.G(s + h) - model.G(s - h)) / (2 * h)
        np.testing.assert_allclose(dg, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
        np.testing.assert_allclose(g, model.G(s), rtol=0, atol=0)


def test_contact_removed_returns_the_open_loop_poles(small):
    """H = 0: the closed-loop eigenvalues found from the wheelset poles up to F_MAX are those
    poles, to 1e-9 (Newton–Maehly lands on them)."""
    from railsqueal.stability.roots import coupled_eigenvalues

    system, model = small
    poles = model.all_poles
    starts = np.nonzero((model.owner == 0) & (poles.imag > model.cluster_radius)
                        & (poles.imag < 2 * math.pi * F_MAX))[0]
    lam = coupled_eigenvalues(model, lambda s: np.zeros((6, 6)), starts,
                              dH=lambda s: np.zeros((6, 6)))
    ref = poles[starts]
    assert lam.size == ref.size
    for x in ref:
        assert np.min(np.abs(lam - x)) <= 1e-9 * abs(x)


def test_stage_artifact_and_table(pipeline_workdir):
    """The pipeline's stability artifacts: every eigenvalue with Im ≥ 0, the unstable flag its
    sign, rigid-body ones flagged; the table lists every simulation of `run` with the
    paper's Table 5 main frequency beside."""
    import pandas as pd

    for sim in ("I", "III", "III-norot"):
        art = io.read_artifact(pipeline_workdir / TEST_RESULTS / f"stability/{sim}.h5",
                               "railsqueal.stability/1")
        d = art.datasets
        re, im = io.dataset_array(d, "eigenvalue_real"), io.dataset_array(d, "eigenvalue_imag")
        assert np.all(im >= 0.0) and re.size > 50
        np.testing.assert_array_equal(io.dataset_array(d, "unstable"), (re > 0).astype(np.int8))
        assert 0 < int(np.sum(io.dataset_array(d, "rigid"))) <= 12
        np.testing.assert_allclose(io.dataset_array(d, "frequency_hz"), im / (2 * math.pi))
        assert art.attrs["simulation"] == sim
    table = pd.read_csv(pipeline_workdir / TEST_RESULTS / "tables/stability.csv",
                        keep_default_na=False)
    assert list(table["simulation"]) == ["I", "III", "III-norot"]
    assert float(table.loc[table.simulation == "I", "paper Table 5 main (Hz)"].iloc[0]) == 1600.0
    digests = [io.content_digest(pipeline_workdir / TEST_RESULTS / f"stability/{s}.h5")
               for s in table["simulation"]]
    assert list(table["input_content_digest"]) == digests  # provenance (issue 14, item 5)
    assert "Provenance:" in (pipeline_workdir / TEST_RESULTS / "tables/stability.md").read_text()


def _started(system, full, opts, axle, duration):
    """The system prepared for the time loop with tight tangential solves, its analysis about
    the same start state, and an unperturbed reference run of ``duration``."""
    from railsqueal.dynamics import simulate as dsim
    from railsqueal.stability.coupled import analyse, structure_model

    dt = float(full["discretisation"]["time_step_s"])
    options = dict(opts, contact_model="kalker", tangential_tolerance=1e-7,
                   start_impulse_n_s=0.0, progress_interval_s=1.0)
    model = structure_model(system)
    ref = dsim.prepare(system, dt=dt, duration=duration, options=options, axle_load=axle)
    res = analyse(system, ref.states, dt, f_max_hz=F_MAX, model=model)
    dsim.run(ref, log=None)
    return system, options, dt, duration, axle, model, res, ref


def _departure_along(started, i):
    """A time-domain run (Kalker's non-steady contact, the nonlinear model) started from the
    equilibrium plus a small multiple of the closed-loop eigenvector of eigenvalue i: the inner
    lateral force's departure from the unperturbed run, and the matrix-pencil fit of it."""
    from railsqueal.analysis.pencil import matrix_pencil
    from railsqueal.contact.types import ADHESION, SLIP
    from railsqueal.dynamics import loop as L
    from railsqueal.dynamics import simulate as dsim
    from railsqueal.stability.coupled import eigen_state

    system, options, dt, duration, axle, model, res, ref = started
    s = res.eigenvalues[i]
    es = eigen_state(system, model, res.elements, s)
    run = dsim.prepare(system, dt=dt, duration=duration, options=options, axle_load=axle)
    # scale: the inner normal force moves by ~1e-4 of its static value (5 N: far above the
    # solver noise at tolerance 1e-7, far below a change of the active set)
    eps = 1e-4 * system.contacts[0].F3_bar / max(abs(es.forces[2]), 1e-300)
    a = run.arrays
    a["q"] += np.real(eps * es.q)
    a["vq"] += np.real(eps * s * es.q * np.exp(-0.5 * s * dt))
    a["vq_old"] += np.real(eps * s * es.q * np.exp(-1.5 * s * dt))
    a["p"] += np.real(eps * es.p)
    a["vp"] += np.real(eps * s * es.p * np.exp(-0.5 * s * dt))
    a["vp_old"] += np.real(eps * s * es.p * np.exp(-1.5 * s * dt))
    for st, dq in zip(run.states, es.traction, strict=True):
        mask = (st.status == ADHESION) | (st.status == SLIP)
        m = int(mask.sum())
        st.q1[mask] += np.real(eps * dq[:m])
        st.q2[mask] += np.real(eps * dq[m:])
    dsim.run(run, log=None)
    x = run.arrays["rec"][:, 0, L.R_F2] - ref.arrays["rec"][:, 0, L.R_F2]
    fit, _ = matrix_pencil(x, dt, order=8)
    return s, fit


def _assert_follows(s, fit):
    """Issue 13's criterion: frequency within 1 %, growth rate within 0.1|σ| + 2 1/s."""
    j = np.argmin(np.abs(fit - s))
    f_td, f_pred = fit[j].imag / (2 * math.pi), s.imag / (2 * math.pi)
    assert abs(abs(f_td) - f_pred) <= 0.01 * f_pred, (fit, s)
    assert abs(fit[j].real - s.real) <= 0.1 * abs(s.real) + 2.0, (fit, s)


@pytest.fixture(scope="module")
def started_run(system_I):
    """Simulation I, 12 ms (see :func:`_started`)."""
    system, full, opts, axle = system_I
    return _started(system, full, opts, axle, 0.012)


@pytest.mark.validate  # an analysis and two 1200-step runs of the nonlinear loop: ~40 s
def test_time_domain_run_follows_the_eigenvalue(started_run):
    """Issue 13's cross-check for a decaying mode: a time-domain run started from the
    equilibrium plus a small multiple of a closed-loop eigenvector follows e^{st} (matrix-pencil
    fit of the inner lateral force's departure from the unperturbed run). The mode: the
    least-damped wheel-dominated flexible one below F_MAX among those decaying by 20–400 1/s
    (measurable in 12 ms: 'where all eigenvalues are stable the response decays at the
    eigenvalue's rate')."""
    lam, res = started_run[6].eigenvalues, started_run[6]
    cand = np.nonzero(~res.rigid & (lam.real < -20) & (lam.real > -400)
                      & (res.frequency_hz > 150) & (res.frequency_hz < F_MAX)
                      & (res.wheel_energy_fraction > 0.5))[0]
    assert cand.size > 0
    _assert_follows(*_departure_along(started_run, cand[np.argmax(lam[cand].real)]))


@pytest.mark.validate  # an analysis and two 4000-step runs of the nonlinear loop: ~1-2 min
def test_time_domain_run_grows_at_the_unstable_eigenvalue(pipeline_workdir, system_builder):
    """Issue 13's cross-check proper: Simulation III-norot of the test configuration (R = 120 m,
    μ = 0.4, the wheelset not rotating) has an unstable wheel-dominated eigenvalue near 1 kHz
    (σ ≈ +11 1/s, from the search and confirmed by the argument-principle count); a run
    started on its eigenvector grows at that rate and frequency over 40 ms (the departure
    grows by e^{0.45}, far inside the linear range)."""
    system, full, opts, axle = system_builder(pipeline_workdir, "III-norot")
    started = _started(system, full, opts, axle, 0.040)
    res = started[6]
    lam = res.eigenvalues
    cand = np.nonzero(~res.rigid & (lam.real > 0) & (res.frequency_hz > 150)
                      & (res.wheel_energy_fraction > 0.5))[0]
    assert cand.size > 0
    assert res.info["completeness"]["count"] == int(np.count_nonzero(
        (lam.real > res.info["completeness"]["box"][0]) & (lam.imag > res.info["completeness"]
                                                           ["box"][2])))
    i = cand[np.argmax(lam[cand].real)]
    assert lam[i].real > 2.0
    _assert_follows(*_departure_along(started, i))


def test_added_wheel_axial_damping_acts_on_the_axial_modes_only(pipeline_workdir, system_I,
                                                                system_builder):
    """The squeal map's damping knob: simulation key added_wheel_axial_damping = ζ_a adds
    2 ζ_a ω_j to the modal damping of exactly the wheel's axial modes (labels of the wheelset
    stage), and nothing else of the system changes."""
    from railsqueal.dynamics.system import WHEEL_FAMILIES

    base = system_I[0]
    added = system_builder(pipeline_workdir, "I",
                           sim_overrides={"added_wheel_axial_damping": 0.002})[0]
    axial = base.family_w == WHEEL_FAMILIES.index("wheel_axial")
    assert axial.sum() > 5
    d = np.diag(added.C_w - base.C_w)
    w = np.sqrt(np.maximum(base.omega2_w, 0.0))
    np.testing.assert_allclose(d[axial], 2 * 0.002 * w[axial], rtol=1e-12)
    assert np.all(d[~axial] == 0.0)
    off = (added.C_w - base.C_w) - np.diag(d)
    assert np.all(off == 0.0)
    np.testing.assert_array_equal(added.K_w, base.K_w)
