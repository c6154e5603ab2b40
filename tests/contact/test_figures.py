"""The contact figures' layout (issue 14, item 11): the adhesion/slip legend and the colour
bar sit outside the axes and hide no axis label. The Kalker solutions are replaced by small
fakes (no numba compilation): what is tested is the drawing, not the contact mechanics."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from railsqueal.contact import figures
from railsqueal.contact.types import ADHESION, SLIP


def _fake_solution(*_, **__):
    x1, x2 = np.linspace(-6e-3, 6e-3, 13), np.linspace(-4e-3, 4e-3, 9)
    status = np.full((x1.size, x2.size), ADHESION)
    status[:5] = SLIP
    pressure = np.maximum(0.0, 1.0 - (x1[:, None] / 6e-3) ** 2 - (x2[None, :] / 4e-3) ** 2)
    traction = np.stack([0.3 * pressure, 0.1 * pressure])
    return SimpleNamespace(x1=x1, x2=x2, status=status, slip_fraction=5 / 13,
                           traction=traction, pressure=pressure, F1=1e3, F2=2e3)


class _FakeNonSteady:
    def __init__(self, *_, **__):
        pass

    def step(self, **_):
        return _fake_solution()


def test_contact_figure_legends_hide_no_axis_label(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.setattr(figures, "hertz_contact", lambda *a, **k: SimpleNamespace(a=6e-3,
                                                                                  b=4e-3))
    monkeypatch.setattr(figures, "grid_for_ellipse", lambda *a, **k: None)
    monkeypatch.setattr(figures, "solve_steady", _fake_solution)
    monkeypatch.setattr(figures, "NonSteadyKalker", _FakeNonSteady)
    kept = []
    monkeypatch.setattr(plt, "close", lambda fig=None: kept.append(fig))
    patch = figures.FigurePatch(simulation="I", wheel="inner", F3=52e3, A=1.075, B=1.649,
                                xi1=0.0037, xi2=0.0046, spin=0.021, mu=0.4, speed=22.18,
                                E=2.1e11, nu=0.3, dx=2.5e-4, dy=1e-3, dt=5e-6)
    paths = figures.make_figures(tmp_path, patch)
    assert [p.name for p in paths] == ["kalker_steady.png", "kalker_nonsteady.png"]
    assert len(kept) == 2
    monkeypatch.undo()
    for fig in kept:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        (legend,) = fig.legends
        assert [t.get_text() for t in legend.get_texts()] == ["adhesion", "slip"]
        box = legend.get_window_extent(renderer)
        labelled = [ax for ax in fig.axes if ax.get_xlabel()]
        assert len(labelled) == 4
        for ax in fig.axes:  # no axis label, (drawn) tick label or title under the legend
            (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
            ticks = [t for t in ax.get_xticklabels() if x0 <= t.get_position()[0] <= x1]
            ticks += [t for t in ax.get_yticklabels() if y0 <= t.get_position()[1] <= y1]
            for artist in (ax.xaxis.label, ax.yaxis.label, ax.title, *ticks):
                if artist.get_text():
                    assert not box.overlaps(artist.get_window_extent(renderer)), (
                        artist.get_text())
        colorbars = [ax for ax in fig.axes if ax.get_ylabel() == "|q|/(μ p0) [1]"]
        assert len(colorbars) == 1
        plt.close(fig)
