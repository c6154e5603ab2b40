"""The coupled time-domain simulation on the test configuration (coarse, short).

References: the rigid-body kinematics of the curving stage (docs/theory/curving.md §3, closed
form), the wheelset stage's own mode-shape evaluation, the exact solution of the linearised
system (matrix exponential) and the observed order of the scheme, the equilibrium (nothing
moves), and bit-identical restarts.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import scipy.linalg

from railsqueal import io
from railsqueal.dynamics import loop as L
from railsqueal.dynamics import simulate as dsim

# ----------------------------------------------------------------------------- the pipeline


def test_pipeline_writes_every_simulation(pipeline_results):
    for sim in ("I", "III", "III-norot"):
        art = io.read_artifact(pipeline_results / f"simulate/{sim}.h5",
                               "railsqueal.simulation/1")
        assert art.attrs["simulation"] == sim
        assert all(art.units[n] for n in art.datasets), "every dataset has units"
        t = art.datasets["time_s"]
        assert t.size == 1000 and t[1] - t[0] == pytest.approx(1e-5)
        for side in ("inner", "outer"):
            F3 = art.datasets[f"{side}/F3"]
            assert np.all(np.isfinite(F3)) and F3.min() > 0
    assert io.read_artifact(pipeline_results / "simulate/III-norot.h5").attrs[
        "rotating_wheelset"] == 0


def test_equilibrium_start_has_no_shock(pipeline_results):
    """Started from the equilibrium, a stable case shows nothing beyond round-off: over the
    10 ms of the test run the normal forces stay within 1e-6 of their start value and the
    tangential forces within the solver tolerance (1e-5 relative)."""
    art = io.read_artifact(pipeline_results / "simulate/I.h5")
    for side in ("inner", "outer"):
        F3 = art.datasets[f"{side}/F3"]
        assert np.ptp(F3) < 1e-6 * F3[0]
        F2 = art.datasets[f"{side}/F2"]
        assert np.ptp(F2) < 1e-5 * F3[0]
    corr = art.datasets["equilibrium/axlebox_correction"]
    assert np.abs(corr).max() < 0.01 * 9.81 * 1.8e4  # below 1 % of the axle load


# ----------------------------------------------------------------------------- kinematics


def _rigid_coordinates(system, motion):
    """Rigid modal coordinates producing the rigid motion (x, y, z, roll, yaw, spin)."""
    M = dsim._rigid_map(system)[:, system.rigid]
    q = np.zeros(system.nw)
    q[system.rigid] = np.linalg.solve(M, motion)
    return q


def _arm(system, c):
    """p − C of the contact in the wheelset frame: r e_r(θ_c) + y e_Y."""
    from railsqueal.geometry.profiles import s1002_offset

    sgn = 1.0 if c.side == "inner" else -1.0
    r = 0.46 + float(s1002_offset(np.array([c.wheel_s]))[0])
    y = sgn * (1.36 / 2 + 0.070 + c.wheel_s)
    th = c.wheel_theta
    return np.array([-r * math.sin(th), y, -r * math.cos(th)])


def test_creepage_jacobian_equals_rigid_kinematics(system_I):
    """Δξ of the assembled model per unit rigid yaw, lateral velocity and spin rate equals the
    rigid kinematics of the curving stage, Δv = Ω δe_a × (p − C) (yaw), ẏ e_Y, δΩ e_Y × (p − C)
    (docs/theory/curving.md §3), to 1e-6; the spin angle itself changes nothing."""
    system, *_ = system_I
    V, Om = system.speed, system.spin
    for c in system.contacts:
        arm = _arm(system, c)
        q_yaw = _rigid_coordinates(system, [0, 0, 0, 0, 1e-3, 0])
        dv = Om * (c.dphi_w @ q_yaw)
        expect = Om * np.cross(np.array([-1e-3, 0.0, 0.0]), arm)
        np.testing.assert_allclose(c.frame[:2] @ dv / V, c.frame[:2] @ expect / V,
                                   rtol=1e-6, atol=1e-12)
        q_lat = _rigid_coordinates(system, [0, 1e-2, 0, 0, 0, 0])  # as a velocity, m/s
        np.testing.assert_allclose(c.frame[:2] @ (c.phi_w @ q_lat), c.frame[:2] @ [0, 1e-2, 0],
                                   rtol=1e-6, atol=1e-12)
        q_spin = _rigid_coordinates(system, [0, 0, 0, 0, 0, 0.1])  # as a rate, rad/s
        np.testing.assert_allclose(c.phi_w @ q_spin, 0.1 * np.cross([0, 1.0, 0], arm),
                                   rtol=1e-6, atol=1e-12)
        # the spin angle has no convective effect: Φ,θ − JΦ of the rigid spin mode vanishes
        # (no special case in the code: the radial Φ,θ is cancelled by −JΦ)
        np.testing.assert_allclose(c.dphi_w[:, system.spin_mode], 0.0, atol=1e-12)


def test_wheel_shapes_rotated_with_partners_match_the_fe_evaluation():
    """Φ, Φ,θ at (s, θ_c) from the θ = 0 tread data equal the wheelset stage's direct
    evaluation of the FE modes at that point (coarse mesh, f_max 600 Hz)."""
    from railsqueal.dynamics import kinematics as kin
    from railsqueal.fem import axisymmetric as ax
    from railsqueal.pipeline import wheelset_section
    from railsqueal.wheelset import modes as wmod
    from railsqueal.wheelset import stage
    from railsqueal.wheelset.geometry import WheelsetGeometry
    from railsqueal.wheelset.mesh import mesh_wheelset

    cfg = {"geometry": {"nominal_rolling_radius_m": 0.46, "flange_back_distance_m": 1.36},
           "wheelset": {}}
    sec = wheelset_section(cfg)
    geom = WheelsetGeometry.from_dict(sec)
    wm = mesh_wheelset(geom, 0.04, corner_size_factor=1.0)
    mats = ax.assemble(wm.nodes, wm.tri6, wm.E, wm.nu, wm.rho)
    basis = wmod.compute_modes(mats, 600.0, symmetry=stage.half_symmetry(wm))
    s_grid = np.arange(-0.02, 0.02 + 1e-12, 1e-3)
    pts = wmod.tread_points(geom, s_grid, +1)
    phi0, _ = wmod.mode_shapes_at(basis, wm.tri6, pts, 0.0)
    s, theta = 0.0051, 0.021  # between samples, 10 mm ahead of the bottom
    ref_phi, ref_dphi = wmod.mode_shapes_at(basis, wm.tri6, wmod.tread_points(geom, [s], +1),
                                            theta)
    phi, dphi = kin.wheel_shapes_at(s_grid, phi0, basis.n, basis.kind, basis.partner, s, theta)
    scale = np.abs(ref_phi).max()
    # cubic interpolation over 1 mm samples: relative error ~ (1 mm)^4 f'''' / f
    np.testing.assert_allclose(phi, ref_phi[0], atol=1e-5 * scale)
    np.testing.assert_allclose(dphi, ref_dphi[0], atol=1e-5 * np.abs(ref_dphi).max())


def test_assembled_contact_points_equal_the_curving_positions(pipeline_results, system_I):
    """The wheel point (s, θ_c) placed with the wheelset's shift, height, roll and yaw, and the
    rail point (η on the inclined, placed rail) equal the curving stage's contact position to
    0.1 mm (a wrong mirror or side would be off by metres or by the profile offset)."""
    from railsqueal.geometry.contact import _place_rail
    from railsqueal.geometry.stage import geometry_from_config

    system, full, *_ = system_I
    cv = io.read_artifact(pipeline_results / "curving/I.h5").datasets
    geom = geometry_from_config(full["geometry"])
    rail = _place_rail(geom)
    from railsqueal.geometry.profiles import uic60_head

    for c in system.contacts:
        sgn = 1.0 if c.side == "inner" else -1.0
        pos = cv[f"{c.side}/contact_position"]
        eta = float(cv[f"{c.side}/rail_lateral_position"])
        zeta = float(uic60_head(eta))
        y_r = sgn * (rail.U + eta * rail.c + zeta * rail.s)
        z_r = rail.H + eta * rail.s - zeta * rail.c
        assert abs(y_r - pos[1]) < 1e-4, (c.side, y_r, pos)
        if c.side == "inner":  # tread: a plane patch, the centroid lies on the surface
            assert abs(z_r - pos[2]) < 1e-4, (c.side, z_r, pos)
        else:
            # gauge corner (R13): the curving position is the pressure-weighted centroid of
            # the patch's points, which lies inside the curved head by the chord sagitta
            # (≈ (4 mm)²/(2·13 mm) = 0.6 mm); the rail point at η is on the surface
            assert 0.0 < z_r - pos[2] < 1e-3, (c.side, z_r, pos)
        # section coordinate of the rail basis: the mirror puts the outer contact at −η
        assert c.rail_section_yz[0] == pytest.approx(sgn * eta, abs=c.rail_inset + 1e-12)


# ----------------------------------------------------------------------------- integrator


def _linear_state_matrix(system, cpar):
    """Continuous state matrix of the perturbation (y, v) with the linearised contact."""
    nw, nr = system.nw, system.nr
    n = nw + 2 * nr
    C = np.zeros((n, n))
    K = np.zeros((n, n))
    C[:nw, :nw], K[:nw, :nw] = system.C_w, system.K_w
    for s in range(2):
        sl = slice(nw + s * nr, nw + (s + 1) * nr)
        C[sl, sl] = system.C_r.toarray()
        K[sl, sl] = system.K_r.toarray()
    V, Om = system.speed, system.spin
    Fy = np.zeros((n, n))  # generalised force per displacement
    Fv = np.zeros((n, n))  # per velocity
    for s, c in enumerate(system.contacts):
        sl = slice(nw + s * nr, nw + (s + 1) * nr)
        B = np.zeros((n, 3))
        B[:nw], B[sl] = c.phi_w.T, -c.theta_r.T
        Dx = np.zeros((3, n))  # relative displacement r − w
        Dx[:, :nw], Dx[:, sl] = -c.phi_w, c.theta_r
        Gx = np.zeros((3, n))  # relative velocity from displacements
        Gx[:, :nw], Gx[:, sl] = Om * c.dphi_w, V * c.dtheta_r
        Gv = np.zeros((3, n))
        Gv[:, :nw], Gv[:, sl] = c.phi_w, -c.theta_r
        x1, x2, x3 = c.frame
        k_n = cpar[s, L.C_LIN_K]
        c11, c22 = cpar[s, L.C_LIN_C11], cpar[s, L.C_LIN_C22]
        dF_y = (np.outer(x3, k_n * (x3 @ Dx)) - np.outer(x1, c11 / V * (x1 @ Gx))
                - np.outer(x2, c22 / V * (x2 @ Gx)))
        dF_v = -np.outer(x1, c11 / V * (x1 @ Gv)) - np.outer(x2, c22 / V * (x2 @ Gv))
        Fy += B @ dF_y
        Fv += B @ dF_v
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -K + Fy
    A[n:, n:] = -C + Fv
    return A


def _linear_run(system, full, opts, axle_load, dt, t_end, v0):
    o = dict(opts, contact_model="linear", patch_window_s=0.0)
    run = dsim.prepare(system, dt=dt, duration=t_end, options=o, axle_load=axle_load)
    A = _linear_state_matrix(system, run.arrays["cpar"])
    n = A.shape[0] // 2
    a0 = A[n:, n:] @ v0
    nw, nr = system.nw, system.nr
    for key, shift in (("vq", 0.5), ("vq_old", 1.5)):
        run.arrays[key][:] = (v0 - shift * dt * a0)[:nw]
    for key, shift in (("vp", 0.5), ("vp_old", 1.5)):
        run.arrays[key][:] = (v0 - shift * dt * a0)[nw:].reshape(2, nr)
    code, _ = dsim._chunk(run, run.n_steps)
    assert code == L.OK
    y = np.concatenate([run.arrays["q"] - run.eq.q_bar, (run.arrays["p"] - run.eq.p_bar).ravel()])
    return y, A


def test_integrator_matches_the_exact_linear_solution_with_second_order(system_I,
                                                                       rail_truncator):
    """With Hertz linearised and Kalker's linear creep law, the response to a lateral impulse
    at the inner contact equals the matrix-exponential solution of the same linear system,
    and the error falls like dt² (observed order 2 ± 0.3)."""
    system, full, opts, axle_load = system_I
    small = rail_truncator(system, 4)
    n = small.nw + 2 * small.nr
    v0 = np.zeros(n)
    v0[:small.nw] = small.contacts[0].phi_w.T @ np.array([0.0, 0.02, 0.0])  # 0.02 N s
    t_end = 2e-3
    errs = []
    for dt in (1e-5, 5e-6, 2.5e-6):
        y, A = _linear_run(small, full, opts, axle_load, dt, t_end, v0)
        exact = scipy.linalg.expm(A * (round(t_end / dt) * dt)) @ np.concatenate([np.zeros(n), v0])
        errs.append(np.abs(y - exact[:n]).max() / np.abs(exact[:n]).max())
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    assert errs[-1] < 1e-3, errs
    assert all(1.7 < o < 2.3 for o in order), (errs, order)


# ----------------------------------------------------------------------------- restart


def _simulate_cmd(workdir, overlay, output):
    from railsqueal import config as rsconfig

    results = workdir / rsconfig.load(workdir / "config/test.yaml")["results_dir"]
    return [sys.executable, "-m", "railsqueal.cli", "simulate", "--sim", "I",
            "--configfile", str(workdir / "config/test.yaml"), "--configfile", str(overlay),
            "--wheelset", str(results / "wheelset/modes.h5"),
            "--rail", str(results / "track/rail_modes.h5"),
            "--curving", str(results / "curving/I.h5"), "--output", str(output)]


def test_kill_and_resume_gives_a_bit_identical_artifact(pipeline_workdir, tmp_path):
    """kill -9 after the first checkpoint, rerun: the artifact equals an uninterrupted run's
    (datasets and attributes but the creation time and the run cost)."""
    from railsqueal.pipeline import checkpoint_path

    overlay = tmp_path / "short.yaml"
    overlay.write_text("discretisation: {duration_s: 0.006}\n"
                       "dynamics: {checkpoint_interval_s: 0.001, progress_interval_s: 0.0005,"
                       " patch_window_s: 0.0005, modal_window_s: 0.001}\n")
    out = tmp_path / "I.h5"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = _simulate_cmd(pipeline_workdir, overlay, out)
    ref = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert ref.returncode == 0, ref.stderr[-3000:]
    reference = tmp_path / "reference.h5"
    out.rename(reference)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    ckpt = checkpoint_path(out)
    t0 = time.time()
    while not ckpt.exists() and proc.poll() is None and time.time() - t0 < 300:
        time.sleep(0.05)
    assert ckpt.exists(), "no checkpoint written"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists()
    again = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "resuming from" in again.stderr
    assert io.compare_artifacts(out, reference) == []
    assert not ckpt.exists()


# ----------------------------------------------------------------------------- bad input


def test_time_step_the_scheme_cannot_hold_is_refused(system_I):
    system, full, opts, axle_load = system_I
    with pytest.raises(ValueError, match="time_step_s"):
        dsim.prepare(system, dt=1e-3, duration=0.01, options=opts, axle_load=axle_load)


def test_contact_outside_the_tread_data_is_refused(pipeline_workdir, system_builder):
    with pytest.raises(ValueError, match="outside the tread data"):
        system_builder(pipeline_workdir, "I",
                       curving_overrides={"inner/wheel_lateral_position": np.array(0.09)})


def test_artifacts_of_another_configuration_are_refused(pipeline_workdir, tmp_path):
    overlay = tmp_path / "other.yaml"
    overlay.write_text("track: {rail_length_m: 40.0}\n")
    proc = subprocess.run(_simulate_cmd(pipeline_workdir, overlay, tmp_path / "x.h5"),
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2
    assert "made for another rail-modes configuration" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "x.h5").exists()


def test_run_without_checkpoint_callback_passes_checkpoint_intervals(system_I):
    """dsim.run with no checkpoint callback (the API, tests, the stability cross-check) goes on
    past a checkpoint interval: 30 steps with a checkpoint every 7 reach the end (a run used
    to stop advancing at the first interval boundary and loop there)."""
    from railsqueal.dynamics import simulate as dsim

    system, full, opts, axle = system_I
    dt = float(full["discretisation"]["time_step_s"])
    run = dsim.prepare(system, dt=dt, duration=30 * dt,
                       options=dict(opts, checkpoint_interval_s=7 * dt, start_impulse_n_s=0.0),
                       axle_load=axle)
    dsim.run(run, log=None)
    assert run.step == run.n_steps == 30
    assert np.all(run.arrays["rec"][:, 0, 2] > 0)  # F3 recorded at every step
