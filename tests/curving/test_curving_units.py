"""Building blocks: contact table, creep laws, vehicle data, prescribed state, errors."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from importlib import resources

import numpy as np
import pytest

from railsqueal.curving.contact_table import ConicalGeometry, build_contact_table
from railsqueal.curving.creep import Material, get_law, linear_law, shen_law
from railsqueal.curving.solver import CurvingError, CurvingOptions, Operating, solve_curving
from railsqueal.curving.stage import prescribed_state
from railsqueal.curving.vehicle import manchester_vehicle, vehicle_from_config
from railsqueal.geometry.contact import TrackWheelset, solve_contact


def test_table_reproduces_solve_contact(coarse_table):
    # at a node the table returns solve_contact's own point; between nodes on a smooth branch
    # (inner tread) linear interpolation is within h^2/8 * max|s''| ~ 0.1 mm of the direct solve
    geom = TrackWheelset(profile_spacing=2.0e-4)
    y, psi = coarse_table.y[20], coarse_table.psi[3]
    z, roll, c = coarse_table.evaluate(y, psi)
    ref = solve_contact(geom, float(y), float(psi))
    assert z == pytest.approx(ref.z, abs=1e-12)
    assert c[1][0][1][0] == pytest.approx(ref.primary[1].s, abs=1e-12)
    ym = 0.5 * (coarse_table.y[40] + coarse_table.y[41])
    _, _, c = coarse_table.evaluate(ym, psi)
    ref = solve_contact(geom, float(ym), float(psi))
    assert c[0][0][1][0] == pytest.approx(ref.primary[0].s, abs=1e-4)


def test_table_roundtrip(coarse_table):
    from railsqueal.curving.contact_table import ContactTable

    t2 = ContactTable.from_datasets(coarse_table.to_datasets())
    a = coarse_table.evaluate(-6.03e-3, -4.0e-3)
    b = t2.evaluate(-6.03e-3, -4.0e-3)
    assert a[0] == b[0] and a[1] == b[1]
    np.testing.assert_array_equal(a[2][1][0][1], b[2][1][0][1])


def test_table_two_point_branches():
    # across a contact jump the load passes linearly between the two points
    geom = TrackWheelset(profile_spacing=2.0e-4)
    tab = build_contact_table(geom, np.array([-6.5e-3, -6.0e-3]), np.array([0.0]))
    _, _, c = tab.evaluate(-6.125e-3, 0.0)
    w = sorted(b[0] for b in c[1])
    assert len(c[1]) == 2 and w == pytest.approx([0.25, 0.75])
    with pytest.raises(ValueError, match="outside the contact table"):
        tab.evaluate(-7.0e-3, 0.0)


def test_shen_saturation_limits():
    m = Material()
    lin = linear_law(1e-6, 0.0, 0.0, 5e4, 1.1, 3.0, 0.4, m)
    sh = shen_law(1e-6, 0.0, 0.0, 5e4, 1.1, 3.0, 0.4, m)
    assert sh[0] == pytest.approx(lin[0], rel=1e-3)  # linear at small creepage
    sat = shen_law(0.1, 0.0, 0.0, 5e4, 1.1, 3.0, 0.4, m)
    assert sat[0] == pytest.approx(-0.4 * 5e4, rel=1e-12)  # |F| = mu N at full slip
    with pytest.raises(ValueError, match="creep law"):
        get_law("nope")


def test_custom_law_is_used():
    # strategy: a callable law replaces the built-in one (here: linear scaled by 2 -> the
    # steady-state angle of attack changes, the solver honours the callable)
    v = replace(manchester_vehicle(), secondary_semi_spacing=0.0, primary_kz=0.0)
    geo = ConicalGeometry(contact_angle=0.0)
    op = Operating(2000.0, 20.0, 0.4)

    def doubled(*args):
        f = linear_law(*args)
        return 2 * f[0], 2 * f[1], 0.0

    base = solve_curving(v, geo, op, options=CurvingOptions(final_law="linear",
                                                            continuation_law="linear"))
    dbl = solve_curving(v, geo, op, options=CurvingOptions(final_law=doubled,
                                                           continuation_law=doubled))
    assert abs(dbl.u[2]) < abs(base.u[2])


def test_vehicle_data_and_validation():
    v = manchester_vehicle()
    # Iwnicki 1998 masses: 32000 + 2*2615 + 4*1813 kg; axle load 109.09 kN at g = 9.81
    assert v.total_mass == pytest.approx(44482.0)
    assert v.axle_load() == pytest.approx(44482.0 * 9.81 / 4)
    with pytest.raises(ValueError, match="primary_kx"):
        vehicle_from_config({"primary_kx_n_m": -1.0})
    with pytest.raises(ValueError, match="unknown keys"):
        vehicle_from_config({"primary_kq": 1.0})
    assert vehicle_from_config({"primary_kz_n_m": 1.2e6}).primary_kz == 1.2e6
    with pytest.raises(ValueError, match="radius_m"):
        Operating(-1.0, 10.0, 0.3)


def test_prescribed_state_matches_paper_tables():
    # the shipped prescribed state vs. the package's transcription of Table 3 (conventions.md:
    # same signs for y, z, angle of attack)
    text = resources.files("railsqueal.data").joinpath("paper_table3_sim1_wheelset.csv")
    t3 = {r["quantity"]: float(r["value"]) for r in csv.DictReader(text.read_text().splitlines())}
    d = prescribed_state("I")
    assert int(d["prescribed"][0]) == 1
    assert d["wheelset/lateral_shift"][0] == pytest.approx(1e-3 * t3["lateral_displacement"])
    assert d["wheelset/yaw_angle"][0] == pytest.approx(math.radians(t3["angle_of_attack"]))
    assert d["wheelset/suspension_force_resultant"][0][2] == t3["vertical_force"]
    with pytest.raises(ValueError, match="prescribed"):
        prescribed_state("III")


def test_nonconvergence_is_reported():
    # a table too narrow for the flanging state: the error names the radius reached
    geom = TrackWheelset(profile_spacing=2.0e-4)
    tab = build_contact_table(geom, np.linspace(-2e-3, 2e-3, 9), np.array([-5e-3, 0.0, 5e-3]))
    with pytest.raises(CurvingError, match="no equilibrium at R ="):
        solve_curving(manchester_vehicle(), tab, Operating(500.0, 22.2, 0.4),
                      options=CurvingOptions(max_halvings=2, continuation_steps=2))


def test_stage_compute_with_test_config(test_config, coarse_table):
    # the stage edge: computed state from the config (table given, FASTSIM for speed) and the
    # prescribed state of Sim. I; the computed leading wheelset equals the direct solve's
    from railsqueal.curving.stage import compute

    cfg = dict(test_config)
    cfg["curving"] = {"final_creep_law": "fastsim", "prescribed_simulations": ["I"]}
    pres = compute(cfg, "I")
    assert int(pres["prescribed"][0]) == 1
    d = compute(cfg, "III", table=coarse_table)
    assert int(d["prescribed"][0]) == 0
    sol = solve_curving(manchester_vehicle(), coarse_table, Operating(120.0, 39.13 / 3.6, 0.4),
                        options=CurvingOptions(final_law="fastsim"))
    assert d["wheelset/yaw_angle"][0] == pytest.approx(sol.u[2] * 1e-3, rel=1e-9)
    for name, (arr, unit, desc) in d.items():
        assert isinstance(arr, np.ndarray) and isinstance(unit, str) and desc, name
    with pytest.raises(ValueError, match="unknown keys"):
        compute({**cfg, "curving": {"final_law": "kalker"}}, "III", table=coarse_table)
    with pytest.raises(ValueError, match="not in the config"):
        compute(cfg, "VIII", table=coarse_table)


class _KinkedTable:
    """A stand-in for a contact table (``points``, 1 mm lateral cells) under a residual that is
    u − u* (u* = 1 for the normal forces, else 0) except for wheelset 1's lateral shift x (mm),
    where it is piecewise linear with kinks at x = 1 and 3: f = 1 − 0.9x, 0.1 + 5(x − 1),
    10.1 − 10(x − 3). |f| has a local minimum 0.1 on the kink at x = 1, where Newton's steps from
    the two sides point at each other; the only root is x = 3 + 10.1/10 = 4.01."""

    y = np.arange(-7.0, 7.5, 1.0) * 1e-3
    points = None
    root = 4.01

    def __init__(self, tabulated=True):
        from types import SimpleNamespace

        from railsqueal.curving import solver

        self.geo = self if tabulated else SimpleNamespace(y=self.y)  # analytic: no points
        self.index = solver._Y_INDEX[1]
        self.target = np.zeros(solver.N_UNKNOWNS)
        self.target[solver._N_INDEX] = 1.0

    def _f(self, x):
        if x < 1.0:
            return 1.0 - 0.9 * x, -0.9
        if x < 3.0:
            return 0.1 + 5.0 * (x - 1.0), 5.0
        return 10.1 - 10.0 * (x - 3.0), -10.0

    def residual(self, u):
        r = np.array(u, dtype=float) - self.target
        r[self.index] = self._f(u[self.index])[0]
        return r

    def jacobian(self, u):
        J = np.eye(len(u))
        J[self.index, self.index] = self._f(u[self.index])[1]
        return J


def test_stalled_solve_is_restarted_a_few_table_cells_away():
    """MINPACK's dogleg stalls on the kink (the failure of the R = 250 m, mu = 0.35–0.5 map
    points); restarted with the stalled wheelset moved 3 cells it finds the closed-form root."""
    from railsqueal.curving import solver

    model = _KinkedTable()
    u0 = np.zeros(solver.N_UNKNOWNS)
    ok, u, rmax, _, _ = solver._solve_once(model, u0, 1e-10)
    assert not ok and rmax > 0.05  # stalled at the kink's local minimum
    ok, u, rmax, _, _, restart = solver._first_solution(solver._solutions(
        lambda v: solver._solve_once(model, v, 1e-10), model, u0, (3, -3, 6)))
    assert ok and restart == (1, 3)
    assert u[model.index] == pytest.approx(model.root, abs=1e-9)
    # an analytic geometry (no table cells) is not restarted: the plain failure comes back
    model = _KinkedTable(tabulated=False)
    assert solver._table_cell(model.geo) is None
    ok, *_ = solver._first_solution(solver._solutions(
        lambda v: solver._solve_once(model, v, 1e-10), model, u0, (3,)))
    assert not ok
