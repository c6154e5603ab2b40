"""The spectrum runner on a synthetic simulation artifact (written and read back through
railsqueal.io), the table writer and the figures (PNG decodes at the expected size, axes
labelled), and the config schema's defaults."""

from __future__ import annotations

import numpy as np
import pytest

from railsqueal.analysis import sim_figures as sf
from railsqueal.analysis import stage
from railsqueal.io import Dataset, read_artifact, write_artifact


def _roundtrip(tmp_path, name, datasets, schema, attrs=None):
    wrapped = {k: v if isinstance(v, Dataset) else Dataset(*v) for k, v in datasets.items()}
    path = write_artifact(tmp_path / f"{name}.h5", schema, wrapped, config_digest="test",
                          attrs=attrs)
    return read_artifact(path, schema)


def _sim_datasets(ds):
    units = {"time_s": "s"}
    return {k: (v, units.get(k, "1"), f"synthetic {k}") for k, v in ds.items()}


def test_run_spectrum_layout_units_and_artifact(tmp_path, sim_I):
    ds, attrs = sim_I
    out = stage.run_spectrum(ds, attrs)
    for _name, (_arr, units, desc) in out.items():
        assert isinstance(units, str) and units and desc
    assert out["inner/F2/amplitude"][1] == "kN"
    assert out["inner/F2/psd"][1] == "kN^2/Hz"
    assert out["analysis/transient_detected"][0] == 1
    assert 0.005 <= float(out["analysis/transient_s"][0]) <= 0.05
    f = out["inner/F2/peaks/frequency_hz"][0]
    np.testing.assert_allclose(f, [1600.0, 3200.0, 4800.0], atol=0.5)
    np.testing.assert_allclose(out["inner/F2/peaks/amplitude"][0], [1.5, 0.4, 0.15], rtol=0.01)
    assert float(out["inner/stick_slip_cycle_hz"][0]) == pytest.approx(1600.0, rel=0.01)
    assert out["inner/F2/peaks/modal_energy_share"][0].shape == (3, 8)
    # harmonics: 3.2 and 4.8 kHz as multiples of 1.6 kHz and of the stick/slip rate
    base = out["inner/F2/harmonics/base"][0]
    assert set(base) == {0, -1}
    art = _roundtrip(tmp_path, "spectrum", out, stage.SCHEMA)
    assert art.units["inner/F2/amplitude"] == "kN"
    given = stage.run_spectrum(ds, attrs, {"transient_s": 0.05})
    assert float(given["analysis/transient_s"][0]) == 0.05
    assert given["analysis/transient_detected"][0] == 0
    with pytest.raises(ValueError, match="unknown option"):
        stage.run_spectrum(ds, attrs, {"prominence": 10})


def _check_png(path, figsize):
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.shape[:2] == (round(figsize[1] * sf.DPI), round(figsize[0] * sf.DPI))
    assert img.std() > 0.01  # not blank
    assert path.with_suffix(".pdf").read_bytes()[:4] == b"%PDF"


def _spy_axes(monkeypatch):
    """Collect the axes of every figure the writers close."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    seen = []
    real_close = plt.close

    def spy(fig=None):
        if fig is not None and hasattr(fig, "axes"):
            seen.extend(fig.axes)
        return real_close(fig)

    monkeypatch.setattr(plt, "close", spy)
    return seen


def _check_labels(axes):
    """Every axis carries a label with a unit in brackets."""
    assert axes
    for ax in axes:
        assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), ax.get_ylabel()
        if ax.get_xlabel():
            assert "[" in ax.get_xlabel() and "]" in ax.get_xlabel(), ax.get_xlabel()


def test_simulation_figures_from_read_back_artifacts(tmp_path, sim_I, monkeypatch):
    ds, attrs = sim_I
    sim_art = _roundtrip(tmp_path, "sim", _sim_datasets(ds), "railsqueal.simulation/1",
                         attrs=attrs)
    spec_art = _roundtrip(tmp_path, "spec", stage.run_spectrum(sim_art.datasets,
                                                               sim_art.attrs),
                          stage.SCHEMA)
    axes = _spy_axes(monkeypatch)
    paths = stage.make_simulation_figures("I", sim_art.datasets, spec_art.datasets,
                                          tmp_path / "fig")
    names = sorted(p.name for p in paths)
    assert names == sorted(f"{s}_I.{e}" for s in ("fig5_lateral_force", "fig6_stick_slip",
                                                   "fig7_spectrum") for e in ("png", "pdf"))
    for p in paths:
        if p.suffix == ".png":
            _check_png(p, sf.FIGSIZE[p.name[:4]])
    assert len(axes) == 2 + 4 + 2  # fig5: 2 panels; fig6: 2 traces + 2 patch maps; fig7: 2
    _check_labels(axes)


def test_comparison_figures_and_tables(tmp_path, spectra_runs, modes, monkeypatch):
    spectra, attrs, _ = spectra_runs
    axes = _spy_axes(monkeypatch)
    assert stage.nonrotating_pairs(attrs) == {"II": "II-norot"}
    assert stage.nonrotating_pairs(attrs, {"I": "III"}) == {"I": "III"}
    paths = stage.make_comparison_figures(spectra, attrs, tmp_path)
    assert sorted(p.name for p in paths) == ["fig9_rotating_vs_nonrotating.pdf",
                                            "fig9_rotating_vs_nonrotating.png",
                                            "squeal_overview.pdf", "squeal_overview.png"]
    w, h = sf.FIGSIZE["fig9"]
    _check_png(tmp_path / "fig9_rotating_vs_nonrotating.png", (w, h))  # one pair
    _check_png(tmp_path / "squeal_overview.png", sf.FIGSIZE["overview"])
    _check_labels(axes)
    written = stage.write_squeal_tables(spectra, attrs, modes, tmp_path / "tables")
    assert {p.name for p in written} == {f"{t}.{e}" for t in ("table5_squeal_peaks",
                                                               "table6_modes")
                                         for e in ("csv", "md", "html")}


def test_pick_snapshots_stick_and_slip(sim_I):
    ds, _ = sim_I
    i_stick, i_slip = sf.pick_snapshots(ds["patch/inner/status"], ds["patch/time_s"])
    st = ds["patch/inner/status"]
    share = [(s == 2).sum() / (s != 0).sum() for s in st]
    assert share[i_stick] == min(share) and share[i_slip] == max(share) == 1.0


def test_config_schema_defaults_are_the_stage_defaults():
    """The `analysis` section of the config schema holds the defaults once: they equal the
    kernels' DEFAULTS, and every key is described (units first, docs/theory/spectra.md)."""
    from railsqueal import config

    assert config.section_defaults("analysis") == stage.DEFAULTS
    props = config.schema()["properties"]["analysis"]["properties"]
    assert set(props) == set(stage.DEFAULTS)
    for key in props:
        assert props[key]["description"], key
