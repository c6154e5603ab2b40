"""Fig. 4 (issue 12): the contact locations of Simulation I on the inner and outer rail with
their normal traction, from the curving state and the contact library.

A synthetic state (one point on the inner wheel, two on the outer) checks what is drawn: every
patch's pressure map peaks at p0 = 1.5 F3/(π a b) of its point, is centred at the state's
contact position (η, X_T), spans its semi-axes, and the wheel profile meets the rail at the
contact point at its roll; the files decode at their size with labelled axes. The pipeline's
own Simulation I state then goes through the `tables` stage.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from railsqueal.analysis import contact_patches as cp
from railsqueal.contact.hertz import combined_modulus, hertz_contact
from railsqueal.geometry import profiles as P

E, NU, INCLINATION = 2.1e11, 0.3, 0.025
ROLL = -0.68e-3


def _state():
    """Simulation I-like (paper scale): the outer wheel with a second, lighter point."""
    def a(*v):
        return np.asarray(v, dtype=float)

    return {
        "wheelset/lateral_shift": a(-6.15e-3), "wheelset/yaw_angle": a(-4.6e-3),
        "wheelset/roll_angle": a(ROLL),
        "inner/contact_position": a(2.3e-3, 0.758, -1.1e-5),
        "inner/contact_angle_track": a(0.0087),
        "inner/points/wheel_lateral_position": a(14.4e-3),
        "inner/points/rail_lateral_position": a(4.89e-3),
        "inner/points/normal_force": a(52.2e3),
        "inner/points/hertz_A": a(1.05), "inner/points/hertz_B": a(1.62),
        "outer/contact_position": a(-2.9e-3, -0.723, -4.7e-3),
        "outer/contact_angle_track": a(0.5725),
        "outer/points/wheel_lateral_position": a(-33.1e-3, -36.5e-3),
        "outer/points/rail_lateral_position": a(-29.8e-3, -31.5e-3),
        "outer/points/normal_force": a(50.0e3, 7.0e3),
        "outer/points/hertz_A": a(0.86, 0.9), "outer/points/hertz_B": a(2.9, 20.0),
    }


def _patches(state=None):
    return cp.contact_patches(_state() if state is None else state, youngs_modulus_pa=E,
                              poisson_ratio=NU, rail_inclination=INCLINATION)


def test_patches_are_the_hertz_ellipses_of_the_curving_points():
    patches = _patches()
    assert [len(patches[s]) for s in ("inner", "outer")] == [1, 2]
    state = _state()
    for side, ps in patches.items():
        for p in ps:
            F3 = state[f"{side}/points/normal_force"][p.point]
            assert p.F3 == F3
            hz = hertz_contact(p.A, p.B, F3, E=E, nu=NU)
            assert (p.a, p.b) == (hz.a, hz.b)
            assert p.p0 == pytest.approx(1.5 * F3 / (math.pi * p.a * p.b), rel=1e-12)
            assert p.eta == state[f"{side}/points/rail_lateral_position"][p.point]
            assert p.x_lead == state[f"{side}/contact_position"][0]
    # the wheel turned by its roll relative to the inclined rail (docs/conventions.md signs)
    assert patches["inner"][0].wheel_rotation == pytest.approx(ROLL - math.atan(INCLINATION))
    assert patches["outer"][0].wheel_rotation == pytest.approx(-ROLL - math.atan(INCLINATION))
    # tread contact: A < B, the long axis rolls (a > b)
    assert patches["inner"][0].a > patches["inner"][0].b
    # a circular contact has Hertz's closed form a = (3 F3 R / 4 E*)^(1/3), R = 1/(2A)
    circ = dict(_state(), **{"inner/points/hertz_B": np.asarray([1.05])})
    p = _patches(circ)["inner"][0]
    closed = (3.0 * 52.2e3 / (2.0 * 1.05) / (4.0 * combined_modulus(E, NU))) ** (1.0 / 3.0)
    assert p.a == pytest.approx(closed, rel=1e-9) and p.b == pytest.approx(closed, rel=1e-9)
    # an unloaded point draws no patch; a prescribed state (no F3, no curvatures) none at all
    lifted = dict(_state(), **{"outer/points/normal_force": np.asarray([57e3, 0.0])})
    assert len(_patches(lifted)["outer"]) == 1
    with pytest.raises(ValueError, match="prescribed"):
        _patches({"wheelset/roll_angle": np.asarray(0.0)})


def test_pressure_field_is_ellipsoidal():
    a, b, p0 = 6e-3, 4e-3, 1e9
    assert cp.hertz_pressure_field(0.0, 0.0, a, b, p0) == p0
    assert cp.hertz_pressure_field(a, 0.0, a, b, p0) == 0.0
    assert cp.hertz_pressure_field(0.0, 1.01 * b, a, b, p0) == 0.0
    np.testing.assert_allclose(cp.hertz_pressure_field(0.6 * a, 0.0, a, b, p0), 0.8 * p0)
    # its resultant is F3 = (2/3) π a b p0 (the p0 of Eq. H3)
    x1 = np.linspace(-a, a, 1601)[:, None]
    x2 = np.linspace(-b, b, 1601)[None, :]
    total = cp.hertz_pressure_field(x1, x2, a, b, p0).sum() * (x1[1, 0] - x1[0, 0]) * (
        x2[0, 1] - x2[0, 0])
    assert total == pytest.approx(2.0 / 3.0 * math.pi * a * b * p0, rel=2e-3)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def test_fig4_draws_each_patch_at_its_contact_with_its_peak_pressure():
    plt = _plt()
    state = _state()
    patches = _patches(state)
    fig = cp.contact_patches_figure(state, patches, "I", plt)
    try:
        axes = [ax for ax in fig.axes if ax.get_xlabel()]
        assert len(axes) == 4
        for ax in axes:
            assert ax.get_xlabel().endswith("[mm]") and ax.get_ylabel().endswith("[mm]")
        (cbar,) = [ax for ax in fig.axes if ax.get_ylabel() == "normal pressure p [MPa]"]
        assert cbar not in axes
        title = fig._suptitle.get_text()
        assert "y = -6.15 mm, ψ = -0.264°" in title  # ours
        assert "y = -6.2 mm, ψ = -0.264°" in title  # the paper's Table 3
        assert axes[0].get_title().startswith("(a) inner") and "(b) outer" in axes[1].get_title()
        meshes = {m.get_gid(): m for ax in fig.axes for m in ax.collections if m.get_gid()}
        assert set(meshes) == {"pressure_inner_0", "pressure_outer_0", "pressure_outer_1"}
        for side, ps in patches.items():
            for p in ps:
                mesh = meshes[f"pressure_{side}_{p.point}"]
                values = mesh.get_array()
                F3 = state[f"{side}/points/normal_force"][p.point]
                # the maximum drawn is p0 = 1.5 F3/(π a b) of the state's point
                assert values.max() == pytest.approx(1.5 * F3 / (math.pi * p.a * p.b) / 1e6,
                                                     rel=1e-6)
                c = np.asarray(mesh.get_coordinates())  # cell corners, (n1 + 1, n2 + 1, 2)
                xy = (0.25 * (c[:-1, :-1] + c[1:, :-1] + c[:-1, 1:] + c[1:, 1:])).reshape(-1, 2)
                flat = np.ma.getdata(values).reshape(-1)
                inside = ~np.ma.getmaskarray(values).reshape(-1)
                peak = xy[np.argmax(np.where(inside, flat, -1.0))]
                # the patch centre is the curving state's contact position (η, X_T), mm
                np.testing.assert_allclose(peak, [1e3 * p.eta, 1e3 * p.x_lead], atol=1e-9)
                ext = xy[inside]
                lat = np.abs(ext[:, 0] - 1e3 * p.eta).max()
                lon = np.abs(ext[:, 1] - 1e3 * p.x_lead).max()
                step = 1.01 * 2.2 / (cp.SAMPLES - 1)  # sample spacing / semi-axis
                assert 1e3 * p.b * (1 - step) <= lat <= 1e3 * p.b
                assert 1e3 * p.a * (1 - step) <= lon <= 1e3 * p.a
        # cross-sections: the contact point on the rail head, the wheel profile through it
        for ax, side in zip(axes[:2], ("inner", "outer"), strict=True):
            p = patches[side][0]
            eta_mm, h_mm = 1e3 * p.eta, -1e3 * P.uic60_head(abs(p.eta))
            (mark,) = [ln for ln in ax.get_lines()
                       if ln.get_label() == "contact point (curving state)"]
            np.testing.assert_allclose(np.c_[mark.get_xdata(), mark.get_ydata()][0],
                                       [eta_mm, h_mm])
            (wheel,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("S1002")]
            d = np.hypot(wheel.get_xdata() - eta_mm, wheel.get_ydata() - h_mm)
            assert d.min() < 0.06  # mm: the outline's sampling is 0.1 mm
    finally:
        plt.close(fig)


def test_make_figure_writes_png_and_pdf_only_for_a_computed_simulation_I(tmp_path):
    import matplotlib.image as mpimg

    cfg = {"materials": {"steel": {"youngs_modulus_pa": E, "poisson_ratio": NU}},
           "geometry": {"rail_inclination": INCLINATION}}
    paths = cp.make_figure({"I": _state()}, cfg, tmp_path)
    assert [p.name for p in paths] == ["fig4_contact_patches.png", "fig4_contact_patches.pdf"]
    img = mpimg.imread(paths[0])
    assert img.shape[:2] == (round(cp.FIGSIZE[1] * cp.DPI), round(cp.FIGSIZE[0] * cp.DPI))
    assert img.std() > 0.01
    assert paths[1].read_bytes()[:4] == b"%PDF"
    assert cp.make_figure({"III": _state()}, cfg, tmp_path / "no_I") == []
    from railsqueal.curving.stage import prescribed_state

    # Simulation I prescribed from the paper's Tables 3-4: no F3, no curvatures, no Fig. 4
    assert cp.make_figure({"I": prescribed_state("I")}, cfg, tmp_path / "prescribed") == []


def test_tables_stage_draws_fig4_from_the_pipeline_curving_state(pipeline_workdir, tmp_path,
                                                                 test_config):
    """The `tables` stage on the test pipeline's curving states writes Fig. 4 beside Fig. 3;
    the patches are those of Simulation I's state."""
    import matplotlib.image as mpimg

    from railsqueal import io, pipeline

    curving = pipeline_workdir / test_config["results_dir"] / "curving"
    written = pipeline.run_tables(test_config, curving, tmp_path / "tables",
                                  tmp_path / "figures")
    names = {p.name for p in written}
    assert {"fig3_contact_points.png", "fig4_contact_patches.png",
            "fig4_contact_patches.pdf"} <= names
    assert mpimg.imread(tmp_path / "figures/fig4_contact_patches.png").std() > 0.01
    state = io.read_artifact(curving / "I.h5", "railsqueal.curving_state/1").datasets
    steel = test_config["materials"]["steel"]
    patches = cp.contact_patches(state, youngs_modulus_pa=steel["youngs_modulus_pa"],
                                 poisson_ratio=steel["poisson_ratio"],
                                 rail_inclination=test_config["geometry"]["rail_inclination"])
    for side in ("inner", "outer"):
        ps = patches[side]
        assert sum(p.F3 for p in ps) == pytest.approx(float(state[f"{side}/normal_force"]))
        for p in ps:
            assert p.eta == state[f"{side}/points/rail_lateral_position"][p.point]
            assert 1e8 < p.p0 < 5e9  # Pa
    assert "contact/hertz.py" in pipeline.STAGE_SOURCES["tables"]
