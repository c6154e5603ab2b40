"""Stage edge: config section -> datasets (names, units, shapes) and figures."""

import numpy as np
import pytest

from railsqueal.geometry import stage

COARSE = {
    "lateral_shift_min_m": -0.008,
    "lateral_shift_max_m": 0.008,
    "lateral_shift_step_m": 1.0e-3,
    "yaw_angles_mrad": [0.0, -5.0],
    "conicity_amplitudes_m": [0.003],
}


@pytest.fixture(scope="module")
def datasets():
    return stage.compute(COARSE)


def test_datasets_have_units_descriptions_and_shapes(datasets):
    n_y = 17
    for name, (arr, units, desc) in datasets.items():
        assert isinstance(units, str) and units and isinstance(desc, str) and desc, name
        assert np.asarray(arr).dtype.kind in "fiu", name
    assert datasets["lateral_shift"][0].shape == (n_y,)
    for side in ("inner", "outer"):
        for key in (
            "rolling_radius",
            "contact_angle_track",
            "contact_angle_rail",
            "hertz_A",
            "hertz_B",
            "wheel_lateral_position",
            "rail_lateral_position",
            "secondary/gap",
            "two_point_contact",
            "jumps/lateral_shift",
        ):
            assert f"{side}/{key}" in datasets
        assert datasets[f"{side}/rolling_radius"][0].shape == (2, n_y)
    assert datasets["rolling_radius_difference"][1] == "m"
    assert datasets["inner/contact_angle_track"][1] == "rad"


def test_rolling_radius_difference_is_odd_and_consistent(datasets):
    # zero yaw row: the symmetric track makes Δr(y) odd; Δr = r_inner - r_outer by definition
    dr = datasets["rolling_radius_difference"][0][0]
    assert np.allclose(dr, -dr[::-1], atol=1e-12)
    r_in = datasets["inner/rolling_radius"][0][0]
    r_out = datasets["outer/rolling_radius"][0][0]
    assert np.allclose(dr, r_in - r_out)
    # contact angle in the rail frame = track-plane angle minus the 1:40 cant
    d = np.arctan(0.025)
    ga = datasets["inner/contact_angle_track"][0]
    assert np.allclose(datasets["inner/contact_angle_rail"][0], ga - d)
    # the jump to flange contact is located on both sides, mirror-symmetric
    ji = datasets["inner/jumps/lateral_shift"][0][datasets["inner/jumps/yaw_angle"][0] == 0]
    jo = datasets["outer/jumps/lateral_shift"][0][datasets["outer/jumps/yaw_angle"][0] == 0]
    assert np.allclose(np.sort(ji), np.sort(-jo), atol=2e-8)


def test_figures(datasets, tmp_path):
    paths = stage.make_figures(datasets, tmp_path)
    assert len(paths) == 3
    for p in paths:
        assert p.exists() and p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figures_state_the_yaw_and_their_legends_hide_nothing(datasets, tmp_path, monkeypatch):
    """Issue 14, item 11: every title names the yaw of its sweep, and every legend lies
    outside the axes it belongs to (it hides no curve, point or label)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kept = []
    monkeypatch.setattr(plt, "close", lambda fig=None: kept.append(fig))
    stage.make_figures(datasets, tmp_path)
    monkeypatch.undo()
    points, radius, angle = kept
    for fig in kept:
        fig.canvas.draw()
    renderer = points.canvas.get_renderer()
    titles = [ax.get_title() for ax in points.axes]
    assert titles == [f"{side} wheel/rail at yaw ψ = 0.0 mrad (s and η: + field side)"
                      for side in ("inner", "outer")]
    (legend,) = points.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels[:3] == ["S1002 wheel (s, -F)", "UIC60 rail (offset -35 mm)", "nominal (y = 0)"]
    assert "y = -6 mm" in labels and "y = +6 mm" in labels
    for ax in points.axes:
        assert not legend.get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))
        assert not legend.get_window_extent(renderer).overlaps(
            ax.xaxis.label.get_window_extent(renderer))
    (ax,) = radius.axes
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["yaw ψ = 0.0 mrad",
                                                                   "yaw ψ = -5.0 mrad"]
    (ax2,) = angle.axes
    assert "at yaw ψ = 0.0 mrad" in ax2.get_title()
    for fig, a in ((radius, ax), (angle, ax2)):
        r = fig.canvas.get_renderer()
        assert not a.get_legend().get_window_extent(r).overlaps(a.get_window_extent(r))
        plt.close(fig)
    plt.close(points)


@pytest.mark.parametrize(
    "cfg, match",
    [
        ({"gauge_mm": 1435}, "unknown keys"),
        ({"lateral_shift_step_m": -1e-4}, "lateral_shift_step_m"),
        ({"lateral_shift_min_m": 0.01, "lateral_shift_max_m": -0.01}, "lateral_shift_min_m"),
        ({"rail_inclination": 0.5}, "rail_inclination"),
        ({"yaw_angles_mrad": [200.0]}, "yaw_angles_mrad"),
        ({"nominal_rolling_radius_m": "0.46x"}, "nominal_rolling_radius_m"),
        ({"gauge_m": "1.435"}, "gauge_m"),
    ],
)
def test_bad_config(cfg, match):
    with pytest.raises(ValueError, match=match):
        stage.compute(cfg)
