"""The post-processing stages wired into the pipeline (issue 12): `railsqueal spectrum`,
`simulation-figures` and `squeal-tables` on small synthetic simulation artifacts written with
railsqueal.io (schema railsqueal.simulation/1), their exit codes and outputs, clear errors
without a traceback for a missing, wrong-schema or wrong-simulation input, and the config
validation of the `analysis` section. (`squeal-figures` needs a real wheelset-modes artifact
with its mesh: tests/test_pipeline.py checks it on the pipeline run.)"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from railsqueal import cli, io, pipeline
from railsqueal import config as rsconfig

SIMS = {  # id -> keyword arguments of the synthetic run (tests/analysis/conftest.py)
    "I": {"tones": [(1600.0, 1500.0, 0.3), (3200.0, 400.0, 1.0)], "seed": 1},
    "III-norot": {"tones": [(2000.0, 900.0, 0.0)], "seed": 2, "radius_m": 120.0,
                  "speed_m_s": 10.87, "rotating": False},
}


def _write_sim(path, sim_id, sim_factory, **override):
    kw = {**SIMS[sim_id], **override}
    ds, attrs = sim_factory(kw.pop("tones"), **kw)
    attrs["simulation"] = sim_id
    datasets = {k: io.Dataset(v, "s" if k.endswith("time_s") else "1", f"synthetic {k}")
                for k, v in ds.items()}
    return io.write_artifact(path, pipeline.STAGE_SCHEMAS["simulate"], datasets,
                             config_digest="synthetic", attrs=attrs)


def _write_modes(path, modes):
    datasets = {k: io.Dataset(np.asarray(v), "1", f"synthetic {k}") for k, v in modes.items()}
    return io.write_artifact(path, pipeline.STAGE_SCHEMAS["wheelset-modes"], datasets,
                             config_digest="synthetic")


@pytest.fixture(scope="module")
def runs(tmp_path_factory, sim_factory, modes):
    """Synthetic simulations of I and III-norot and their spectra made by the CLI."""
    root = tmp_path_factory.mktemp("wiring")
    sims = {s: _write_sim(root / "simulate" / f"{s}.h5", s, sim_factory) for s in SIMS}
    codes = {}
    for sim_id, path in sims.items():
        codes[sim_id] = cli.main(["spectrum", "--sim", sim_id, "--configfile", str(TEST_CONFIG),
                                  "--config-json", json.dumps(_RUN), "--simulation", str(path),
                                  "--output", str(root / "spectra" / f"{sim_id}.h5")])
    return {"root": root, "sims": sims, "codes": codes,
            "modes": _write_modes(root / "modes.h5", modes)}


TEST_CONFIG = Path(__file__).resolve().parents[2] / "config" / "test.yaml"
_RUN = {"run": list(SIMS)}  # the test config's ids that have a synthetic run here


def _config():
    return rsconfig.load(TEST_CONFIG, overrides=_RUN)


def test_spectrum_command_writes_the_artifact_with_its_provenance(runs):
    assert runs["codes"] == {s: 0 for s in SIMS}
    cfg = _config()
    for sim_id, sim_path in runs["sims"].items():
        art = io.read_artifact(runs["root"] / "spectra" / f"{sim_id}.h5", "railsqueal.spectrum/1")
        assert art.units["inner/F2/amplitude"] == "kN"
        assert art.attrs["simulation"] == sim_id
        assert art.attrs["config_digest"] == rsconfig.digest(cfg, "spectrum", sim_id)
        assert json.loads(art.attrs["input_digests"]) == {"simulation": io.content_digest(sim_path)}
        # the simulation attributes Tables 5-6 and Fig. 9 read from the spectrum
        assert art.attrs["rotating_wheelset"] == (0 if sim_id.endswith("norot") else 1)
        assert art.attrs["radius_m"] == SIMS[sim_id].get("radius_m", 500.0)
    peaks = io.read_artifact(runs["root"] / "spectra/I.h5")["inner/F2/peaks/frequency_hz"]
    np.testing.assert_allclose(peaks, [1600.0, 3200.0], atol=0.5)


def test_stage_config_gives_the_digest_of_the_full_config(runs, tmp_path):
    """What the Snakemake rule passes (--stage-config) is validated and digested like the CLI."""
    cfg = _config()
    subset = json.loads(rsconfig.canonical_json(rsconfig.stage_subset(cfg, "spectrum", "I")))
    assert set(subset) == {"analysis", "simulation"}
    out = tmp_path / "I.h5"
    code = cli.main(["spectrum", "--sim", "I", "--stage-config", json.dumps(subset),
                     "--simulation", str(runs["sims"]["I"]), "--output", str(out)])
    assert code == 0
    assert io.read_artifact(out).attrs["config_digest"] == rsconfig.digest(cfg, "spectrum", "I")


def test_squeal_tables_and_simulation_figures_commands(runs, tmp_path, capsys):
    spectra = runs["root"] / "spectra"
    args = ["--configfile", str(TEST_CONFIG), "--config-json", json.dumps(_RUN)]
    code = cli.main(["squeal-tables", *args, "--spectra-dir", str(spectra), "--wheelset",
                     str(runs["modes"]), "--output", str(tmp_path / "tables")])
    assert code == 0, capsys.readouterr().err
    names = sorted(p.name for p in (tmp_path / "tables").iterdir())
    assert names == sorted(f"{t}.{e}" for t in ("table5_squeal_peaks", "table6_modes")
                           for e in ("csv", "md", "html"))
    import pandas as pd

    t5 = pd.read_csv(tmp_path / "tables/table5_squeal_peaks.csv")
    row = t5.set_index("simulation").loc["I"]
    assert row["ours: main frequency [kHz]"] == pytest.approx(1.6, abs=1e-3)
    assert row["paper: main frequency [kHz]"] == pytest.approx(1.6, abs=0.05)  # the paper's I
    assert row["main frequency: flag"] == "within"
    # provenance (issue 14, item 5): each row names the spectrum it was made from, every row
    # the stage's config digest; the Markdown lists the inputs
    assert row["input_content_digest"] == io.content_digest(spectra / "I.h5")
    assert set(t5["config_digest"]) == {rsconfig.digest(_config(), "squeal-tables")}
    md = (tmp_path / "tables/table6_modes.md").read_text()
    assert "Provenance:" in md and io.content_digest(runs["modes"]) in md
    assert "<table" in (tmp_path / "tables/table5_squeal_peaks.html").read_text()
    out = capsys.readouterr().out
    assert "railsqueal squeal-tables: wrote" in out

    code = cli.main(["simulation-figures", "--sim", "I", *args, "--simulation",
                     str(runs["sims"]["I"]), "--spectrum", str(spectra / "I.h5"),
                     "--output", str(tmp_path / "fig")])
    assert code == 0, capsys.readouterr().err
    pngs = sorted(p.name for p in (tmp_path / "fig").glob("*.png"))
    assert pngs == ["fig5_lateral_force_I.png", "fig6_stick_slip_I.png", "fig7_spectrum_I.png"]
    import matplotlib.image as mpimg

    for name in pngs:
        assert mpimg.imread(tmp_path / "fig" / name).std() > 0.01


def _error(capsys, argv) -> str:
    code = cli.main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    return err


def test_bad_inputs_are_clear_errors(runs, tmp_path, capsys, sim_factory):
    args = ["--configfile", str(TEST_CONFIG), "--config-json", json.dumps(_RUN)]
    sim_i, spec_i = runs["sims"]["I"], runs["root"] / "spectra/I.h5"
    out = ["--output", str(tmp_path / "x.h5")]
    # missing simulation artifact
    err = _error(capsys, ["spectrum", "--sim", "I", *args, "--simulation",
                          str(tmp_path / "none.h5"), *out])
    assert "none.h5: no such artifact" in err
    # an artifact of another schema (a spectrum given as the simulation)
    err = _error(capsys, ["spectrum", "--sim", "I", *args, "--simulation", str(spec_i), *out])
    assert "schema mismatch: expected 'railsqueal.simulation/1'" in err
    # the artifact of another simulation
    err = _error(capsys, ["spectrum", "--sim", "III-norot", *args, "--simulation", str(sim_i),
                          *out])
    assert "simulation 'I', expected 'III-norot'" in err
    # an id the configuration does not define
    err = _error(capsys, ["spectrum", "--sim", "IX", *args, "--simulation", str(sim_i), *out])
    assert "simulation id: value 'IX'" in err
    # figures: a spectrum made from another simulation artifact of the same id
    other = _write_sim(tmp_path / "other_I.h5", "I", sim_factory, seed=7)
    err = _error(capsys, ["simulation-figures", "--sim", "I", *args, "--simulation", str(other),
                          "--spectrum", str(spec_i), "--output", str(tmp_path / "f")])
    assert "made from another simulation artifact" in err
    assert not (tmp_path / "f").exists()
    # tables: a spectrum missing for a simulation in `run`
    err = _error(capsys, ["squeal-tables", "--configfile", str(TEST_CONFIG),
                          "--spectra-dir", str(runs["root"] / "spectra"),
                          "--wheelset", str(runs["modes"]), "--output", str(tmp_path / "t")])
    assert "spectra/III.h5: no such artifact" in err
    # tables: the wheelset modes of the wrong schema
    err = _error(capsys, ["squeal-tables", *args, "--spectra-dir", str(runs["root"] / "spectra"),
                          "--wheelset", str(sim_i), "--output", str(tmp_path / "t")])
    assert "schema mismatch: expected 'railsqueal.wheelset_modes/1'" in err


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"prominence_db": -3.0}, "analysis.prominence_db: value -3.0; expected a number > 0.0"),
        ({"window": "boxcar"}, "analysis.window: value 'boxcar'; expected one of 'hann'"),
        ({"signals": ["F3"]}, "analysis.signals: value ['F3']"),
        ({"signals": ["F2", "F4"]}, "analysis.signals[1]: value 'F4'"),
        ({"max_transient_fraction": 1.0}, "analysis.max_transient_fraction: value 1.0; "
                                          "expected a number < 1.0"),
        ({"transient_s": "0.1"}, "analysis.transient_s: value '0.1'; expected a number or null"),
        ({"table6_peaks": "some"}, "analysis.table6_peaks: value 'some'"),
        ({"nonrotating_pairs": {"II": 3}}, "analysis.nonrotating_pairs.II: value 3"),
        ({"prominence": 15.0}, "analysis.prominence: unknown key"),
    ],
)
def test_bad_analysis_values_name_the_key(values, message):
    with pytest.raises(rsconfig.ConfigError) as info:
        rsconfig.load(TEST_CONFIG, overrides={"analysis": values})
    assert any(message in e for e in info.value.errors), info.value.errors


def test_bad_analysis_value_through_the_stage_config(runs, capsys):
    subset = json.loads(rsconfig.canonical_json(
        rsconfig.stage_subset(_config(), "squeal-tables")))
    subset["analysis"]["nearest_modes"] = 0
    err = _error(capsys, ["squeal-tables", "--stage-config", json.dumps(subset),
                          "--spectra-dir", str(runs["root"] / "spectra"),
                          "--wheelset", str(runs["modes"]), "--output", "/nonexistent/t"])
    assert "analysis.nearest_modes: value 0; expected a number >= 1" in err


def test_table6_keeps_its_columns_without_any_peak(spectra_runs, modes, sim_factory):
    """Short runs (the test config's) may have no tonal peak: Table 6 then lists the paper's
    rows only, with every column, and Fig. 8 has no target (the pipeline run failed here)."""
    from railsqueal.analysis import sim_figures, squeal_tables
    from railsqueal.analysis.stage import run_spectrum

    spectra, attrs, _ = spectra_runs
    assert list(squeal_tables.table6(spectra, attrs, modes).columns) == \
        squeal_tables.TABLE6_COLUMNS
    ds, a = sim_factory([], seed=11)
    quiet = {"I": run_spectrum(ds, a)}
    assert quiet["I"]["inner/F2/peaks/frequency_hz"][0].size == 0
    t6 = squeal_tables.table6(quiet, {"I": a}, modes)
    assert list(t6.columns) == squeal_tables.TABLE6_COLUMNS
    assert set(t6["peak"]) == {"paper only"}
    assert sim_figures.mode_figure_targets(t6) == ()
