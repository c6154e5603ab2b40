"""Progress of the long stages (issue 14, item 8): one helper, a line per chunk when stderr is
not a terminal (logs, SLURM output), a tqdm bar on a terminal, and the convergence figures in
the log. The stage tests use small configurations and no numba kernel."""

from __future__ import annotations

import io as _io
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from railsqueal import config, progress

REPO_ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = REPO_ROOT / "config" / "test.yaml"


class _Terminal(_io.StringIO):
    def isatty(self):
        return True


@pytest.fixture(autouse=True)
def _auto_mode(monkeypatch):
    monkeypatch.delenv("RAILSQUEAL_PROGRESS", raising=False)
    monkeypatch.delenv("RAILSQUEAL_PROGRESS_INTERVAL", raising=False)


def test_lines_at_every_tenth_and_at_the_end_when_not_a_terminal():
    out = _io.StringIO()
    with progress.task("railsqueal demo: sweep", 200, "points", stream=out) as bar:
        for i in range(200):
            bar.update(1, f"item {i}")
        bar.note("railsqueal demo: converged to 1e-12")
    lines = out.getvalue().splitlines()
    counts = [int(m.group(1)) for m in (re.search(r"sweep\s+(\d+)/200 points", ln)
                                        for ln in lines) if m]
    assert counts == [1, 20, 40, 60, 80, 100, 120, 140, 160, 180, 200], lines
    assert "ETA" in lines[1] and lines[-1].endswith("done  item 199")
    assert "railsqueal demo: converged to 1e-12" in lines


def test_chunked_callers_get_a_line_per_update_and_unknown_totals_count():
    out = _io.StringIO()
    with progress.task("simulate X: time loop", 1000, "steps", stream=out, every_update=True,
                       initial=400) as bar:
        for _ in range(3):
            bar.update(200, "t = 1 ms")
    lines = out.getvalue().splitlines()
    assert [ln.split()[4] for ln in lines] == ["600/1000", "800/1000", "1000/1000"]
    out = _io.StringIO()
    with progress.task("eigen-solves", None, "orders", stream=out, interval_s=0.0) as bar:
        for n in range(4):
            bar.update(1, f"n = {n}: 3 modes")
    assert "4 orders done" in out.getvalue().splitlines()[-1]


def test_a_terminal_gets_a_bar_and_off_silences(monkeypatch):
    term = _Terminal()
    with progress.task("railsqueal demo", 50, "points", stream=term) as bar:
        bar.update(50)
    assert "\r" in term.getvalue() and "50/50" in term.getvalue()
    monkeypatch.setenv("RAILSQUEAL_PROGRESS", "off")
    out = _io.StringIO()
    with progress.task("railsqueal demo", 50, "points", stream=out) as bar:
        bar.update(50)
    assert out.getvalue() == ""


def test_geometry_sweep_reports_progress_and_the_jumps(capsys):
    from railsqueal.geometry import stage

    cfg = config.load(TEST_CONFIG)["geometry"]
    stage.compute({**cfg, "lateral_shift_step_m": 1.0e-3, "yaw_angles_mrad": [0.0, 5.0]})
    err = capsys.readouterr().err
    assert "railsqueal geometry: contact sweep  1/42 points" in err, err
    assert re.search(r"contact sweep 42/42 points \(100 %\).*done", err), err
    assert "contact jump(s) located by bisection" in err


def test_rail_eigen_solves_report_wavenumbers_and_residuals(capsys):
    from railsqueal.track import stage

    cfg = config.load(TEST_CONFIG)
    stage.compute(cfg["track"], 400.0, cfg["materials"]["steel"])
    err = capsys.readouterr().err
    assert "railsqueal rail-modes: eigen-solves up to 400 Hz" in err
    assert "j = 0:" in err
    match = re.search(r"wavenumbers done .*, done  (\d+) modes in .* eigen-residual (\S+)", err)
    assert match, err
    assert int(match.group(1)) > 0 and float(match.group(2)) < 1e-6


def test_wheelset_eigen_solves_report_orders_and_residuals(capsys):
    from railsqueal.pipeline import wheelset_section
    from railsqueal.wheelset import stage

    cfg = config.load(TEST_CONFIG)
    stage.compute(wheelset_section(cfg), 800.0, cfg["materials"]["steel"])
    err = capsys.readouterr().err
    orders = re.findall(r"eigen-solves up to 800 Hz (\d+) orders done .* n = (\d+): ", err)
    assert orders and [int(a) - 1 for a, _ in orders] == [int(b) for _, b in orders], err
    match = re.search(r"done  \d+ modes in orders 0\.\.\d+, max relative eigen-residual (\S+)",
                      err)
    assert match and float(match.group(1)) < 1e-6, err


def test_curving_table_reports_rows(capsys):
    from railsqueal.curving import stage

    cfg = config.load(TEST_CONFIG)
    cfg["curving"] = {**cfg["curving"], "contact_model": "rigid",
                      "table_lateral_shift_min_m": -0.002, "table_lateral_shift_max_m": 0.002,
                      "table_lateral_shift_step_m": 0.001, "table_yaw_min_mrad": -5.0,
                      "table_yaw_max_mrad": 5.0, "table_yaw_step_mrad": 5.0}
    stage.table_from_config(cfg)
    err = capsys.readouterr().err
    rows = re.findall(r"shifts per yaw row (\d)/3 rows", err)
    assert rows == ["1", "2", "3"], err
    assert "ETA" in err and "15 table nodes" in err


def test_curving_solve_reports_continuation_steps_and_residuals():
    from railsqueal.curving.contact_table import ConicalGeometry
    from railsqueal.curving.solver import CurvingOptions, Operating, solve_curving
    from railsqueal.curving.vehicle import manchester_vehicle

    def law(xi1, xi2, phi, N, A, B, mu, material):  # linear creep, no numba kernel
        return -8.0e6 * xi1, -7.0e6 * xi2, 0.0

    v = replace(manchester_vehicle(), secondary_semi_spacing=0.0, primary_kz=0.0)
    out = _io.StringIO()
    opts = CurvingOptions(final_law=law, continuation_law=law, gyroscopic=False,
                          continuation_steps=3)
    with progress.task("railsqueal curving T: solve", None, "solves", stream=out,
                       every_update=True) as bar:
        sol = solve_curving(v, ConicalGeometry(conicity=0.15, contact_angle=0.0),
                            Operating(1500.0, 20.0, 0.4), options=opts, progress=bar)
    lines = out.getvalue().splitlines()
    steps = [ln for ln in lines if "continuation" in ln]
    assert len(steps) >= 3, lines
    assert re.search(r"R = 1500\.0 m: \d+ evaluations, max residual \d\.\d\de-\d+", steps[-1])
    assert "final" in lines[-2] and lines[-1].endswith("done  " + lines[-2].split("  ")[-1])
    assert np.isfinite(sol.residual_max)


def test_time_loop_reports_a_line_per_chunk_with_solver_sweeps(monkeypatch):
    """simulate's loop through the helper (the chunk kernel replaced: no numba compile)."""
    from types import SimpleNamespace

    from railsqueal.dynamics import loop as L
    from railsqueal.dynamics import simulate as dsim

    def fake_chunk(run, k1):
        run.arrays["rec"][run.step:k1, :, L.R_ITER] = 3 + (run.step // 100)
        return L.OK, k1

    monkeypatch.setattr(dsim, "_chunk", fake_chunk)
    run = SimpleNamespace(options={"progress_interval_s": 1e-3, "checkpoint_interval_s": 1.0},
                          dt=1e-5, step=200, n_steps=500, cost={},
                          arrays={"rec": np.zeros((500, 2, L.N_REC))},
                          system=SimpleNamespace(sim_id="T"))
    out = _io.StringIO()
    dsim.run(run, log=out)  # resumed at step 200: chunks of 100 steps
    lines = out.getvalue().splitlines()
    assert [ln.split()[4] for ln in lines] == ["300/500", "400/500", "500/500"], lines
    assert "t = 3.000 ms" in lines[0] and "max 5 solver sweeps" in lines[0]
    assert "ETA" in lines[1] and lines[-1].split("  ")[-2].endswith("done")
