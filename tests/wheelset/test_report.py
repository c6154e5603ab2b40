"""Mode table, Table 6 comparison and mode-shape figures (coarse: 40 mm mesh, 3 kHz, like
config/test.yaml)."""

import numpy as np
import pandas as pd
import pytest

from railsqueal.wheelset import figures, report, stage

STEEL = {"youngs_modulus_pa": 2.1e11, "poisson_ratio": 0.3, "density_kg_m3": 7800.0}

# The paper's Table 6, transcribed by hand from the manuscript text (Giner-Navarro et al. 2018,
# Table 6: frequency, closest wheelset mode, bracketed mode frequency) — independent of the
# package CSV: (squeal Hz, mode Hz or None, n, m, direction, part).
PAPER_TABLE6 = [
    (1361, None, 0, 0, "a", "wheel"),
    (1607, None, 2, 0, "a", "wheel"),
    (3213, None, 4, 0, "a", "wheel"),
    (3841, None, None, None, "r", "axle"),
    (4518, 4545, None, None, "a", "axle"),
    (4819, None, 5, 1, "a", "wheel"),
    (6053, 6078, 4, 0, "r", "wheel"),
    (6425, None, None, None, "a", "axle"),
    (7449, 7425, None, None, None, "combined"),
    (7680, None, None, None, "a", "axle"),
    (7958, 7980, None, None, None, "combined"),
]


@pytest.fixture(scope="module")
def out():
    return stage.compute({"mesh_size_m": 0.04, "corner_size_factor": 0.25}, 3000.0,
                         {"steel": STEEL})


def _raw(out, name):
    a = np.asarray(out[name][0])
    return np.array([x.decode() for x in a]) if a.dtype.kind == "S" else a


# ----------------------------------------------------------------------------- labels
def test_label_parser_on_every_table6_row():
    tab = report.paper_table6()
    assert len(tab) == len(PAPER_TABLE6)
    for (_, row), (fs, fm, n, m, d, part) in zip(tab.iterrows(), PAPER_TABLE6, strict=True):
        assert row["squeal_frequency_Hz"] == fs
        assert (np.isnan(row["mode_frequency_Hz"]) if fm is None
                else row["mode_frequency_Hz"] == fm)
        assert report.parse_paper_label(row["mode"]) == {"n": n, "m": m, "direction": d,
                                                         "part": part}, row["mode"]


@pytest.mark.parametrize("bad", ["axial (2,0,r) wheel", "wheel (2,0)", "axial combined",
                                 "", "(2,0,a)"])
def test_label_parser_refuses_bad_labels(bad):
    with pytest.raises(ValueError, match="label"):
        report.parse_paper_label(bad)


# ----------------------------------------------------------------------------- tables
def test_table_lists_every_mode(out):
    f = out["frequency_hz"][0]
    tab = report.mode_table(out)
    assert len(tab) == f.size and list(tab["mode"]) == list(range(f.size))
    np.testing.assert_array_equal(tab["frequency_hz"].to_numpy(), f)
    # independent count: the stage's number of 2D eigenpairs per order (each n >= 1 pair
    # gives a cos and a sin mode, n = 0 gives one mode per eigenpair)
    per = out["modes_per_order"][0]
    counts = tab.groupby("n").size().reindex(range(per.size), fill_value=0).to_numpy()
    np.testing.assert_array_equal(counts, np.where(np.arange(per.size) == 0, per, 2 * per))
    # partners share frequency and label
    p = tab["partner"].to_numpy()
    np.testing.assert_allclose(f[p], f, rtol=1e-12)
    assert (tab["label"].to_numpy()[p] == tab["label"].to_numpy()).all()
    assert int(tab["rigid"].sum()) == 6  # free body: 3 translations + 3 rotations


def test_comparison_picks_nearest_mode_of_same_label(out):
    cmp_ = report.table6_comparison(out)
    n, m = _raw(out, "order_n"), _raw(out, "label_m")
    d, part = _raw(out, "label_direction"), _raw(out, "label_part")
    pdir, f = _raw(out, "label_part_direction"), _raw(out, "frequency_hz")
    rigid = _raw(out, "rigid").astype(bool)
    assert len(cmp_) == len(PAPER_TABLE6)
    matched = 0
    for (_, row), (fs, fm, pn, pm, pd_, pp) in zip(cmp_.iterrows(), PAPER_TABLE6, strict=True):
        f_paper = fm if fm is not None else fs
        assert row["paper_mode_frequency_hz"] == f_paper
        # brute force over the stage arrays: every elastic mode with the paper's label
        same = (part == pp) & ~rigid
        if pn is not None:
            same &= (n == pn) & (m == pm) & (d == pd_)
        elif pd_ is not None:
            same &= pdir == pd_
        if not same.any():
            assert row["our_mode"] == -1 and np.isnan(row["our_frequency_hz"])
            assert row["note"].startswith("no mode")
            continue
        matched += 1
        j = int(row["our_mode"])
        assert same[j], (row["paper_mode"], j)
        assert np.abs(f[j] - f_paper) == pytest.approx(np.abs(f[same] - f_paper).min(),
                                                       rel=1e-12)
        assert row["difference_percent"] == pytest.approx(100 * (f[j] - f_paper) / f_paper,
                                                          rel=1e-12)
        assert f"{f[j]:.0f} Hz" in row["note"] and f"{f_paper:.0f} Hz" in row["note"]
    # below 3 kHz the (0,0,a), (2,0,a), (4,0,a), (4,0,r) wheel and combined modes exist
    # (docs/validation/wheelset.md: (4,0,a) = 1832 Hz); (5,1,a) and axial axle modes do not
    assert matched >= 5
    lab = dict(zip(cmp_["paper_mode"], cmp_["our_label"], strict=False))
    assert lab["axial (2,0,a) wheel"] == "(2,0,a) wheel"
    assert lab["axial (4,0,a) wheel"] == "(4,0,a) wheel"


def _datasets(modes):
    """Minimal wheelset-modes datasets from (frequency, n, m, direction, part) rows, each
    n >= 1 row as a cos/sin pair (the report's input format)."""
    rows = []
    for f, n, m, d, p in modes:
        rows += [(f, n, 0, m, d, p)] + ([(f, n, 1, m, d, p)] if n else [])
    f, n, kind, m, d, p = (np.array(c) for c in zip(*rows, strict=True))
    partner = np.arange(f.size)
    for i in range(f.size):
        if n[i] and kind[i] == 0:
            partner[i], partner[i + 1] = i + 1, i
    ef = np.tile([0.1, 0.8, 0.1], (f.size, 1))
    return {"frequency_hz": f, "order_n": n, "kind": kind, "label_m": m,
            "label_direction": d.astype("S"), "label_part": p.astype("S"),
            "label_part_direction": d.astype("S"), "rigid": np.zeros(f.size, np.int8),
            "partner": partner, "energy_fraction": ef}


def test_comparison_matches_the_51a_row_by_label_not_frequency():
    # a (5,1,r) wheel mode 11 Hz from the paper's 4819 Hz and the (5,1,a) web-bending mode at
    # 5322.3 Hz (our 20 mm value): the (5,1,a) row must take the (5,1,a) mode, +10.44 %
    # (hand value: 100 × (5322.3 − 4819) / 4819 = 10.444 %)
    ds = _datasets([(370.2, 2, 0, "a", "wheel"), (4830.0, 5, 1, "r", "wheel"),
                    (5322.3, 5, 1, "a", "wheel"), (2757.3, 5, 0, "a", "wheel")])
    cmp_ = report.table6_comparison(ds)
    row = cmp_[cmp_["paper_mode"] == "axial (5,1,a) wheel"].iloc[0]
    assert row["our_frequency_hz"] == 5322.3 and row["our_label"] == "(5,1,a) wheel"
    assert row["difference_percent"] == pytest.approx(10.444, abs=1e-3)
    assert row["flag"] == "BEYOND"  # beyond the stated 5 % (issue 14, item 10)
    assert row["candidates"] == 1  # one cos mode per pair
    # the (2,0,a) row: the only (2,0,a) mode, whatever its distance from the paper's 1607 Hz
    row = cmp_[cmp_["paper_mode"] == "axial (2,0,a) wheel"].iloc[0]
    assert row["our_frequency_hz"] == 370.2
    # no (4,0,a) mode in the input: reported as missing, not replaced by another label
    row = cmp_[cmp_["paper_mode"] == "axial (4,0,a) wheel"].iloc[0]
    assert row["our_mode"] == -1 and row["note"].startswith("no mode '(4,0,a) wheel'")


def test_part_direction_of_rigid_modes(out):
    # rigid axial translation: pure U_y -> 'a'; torsion family (n = 0, sin) -> 't';
    # rigid n = 1 modes (lateral translation, tilt) move the axle transversally -> 'r'
    n, kind = _raw(out, "order_n"), _raw(out, "kind")
    rigid = _raw(out, "rigid").astype(bool)
    pdir = _raw(out, "label_part_direction")
    assert (pdir[rigid & (n == 0) & (kind == 0)] == "a").all()
    assert (pdir[(n == 0) & (kind == 1)] == "t").all()
    assert (pdir[rigid & (n == 1)] == "r").all()


def test_web_line_reproduces_rigid_translation(out):
    # the rigid axial translation is U_y = 1/sqrt(M) everywhere: the tri6 interpolation on the
    # web line must reproduce the constant and equal the journal-centre value (to round-off)
    n, kind = _raw(out, "order_n"), _raw(out, "kind")
    rigid = _raw(out, "rigid").astype(bool)
    j = np.nonzero(rigid & (n == 0) & (kind == 0))[0][0]
    uy = out["web_line_shapes"][0][:, 2, j]
    np.testing.assert_allclose(uy, out["axlebox_phi"][0][0, 1, j], rtol=1e-9)
    ry = out["web_line_ry"][0]
    assert ry.shape == (out["web_line_shapes"][0].shape[0], 2) and (ry[:, 1] > 0).all()


def test_write_report(out, tmp_path):
    paths = report.write_report(out, tmp_path / "tables")
    names = sorted(p.name for p in paths)
    assert names == ["modes.csv", "modes.md", "table6_comparison.csv"]
    assert len(pd.read_csv(tmp_path / "tables" / "modes.csv")) == out["frequency_hz"][0].size
    cmp_ = pd.read_csv(tmp_path / "tables" / "table6_comparison.csv")
    assert len(cmp_) == 11
    assert {"(ours − paper)/|paper| [%, signed]", "ours − paper [Hz, signed]",
            "flag (tolerance 5 %)", "ours: mode frequency [Hz]"} <= set(cmp_.columns)
    assert set(cmp_["flag (tolerance 5 %)"].dropna()) <= {"BEYOND", "within"}
    md = (tmp_path / "tables" / "modes.md").read_text()
    for fs, *_ in PAPER_TABLE6:
        assert f"| {fs:.1f} |" in md
    assert not list((tmp_path / "tables").glob(".*tmp"))  # temporaries renamed away
    with pytest.raises(ValueError, match="datasets"):
        report.write_report([1, 2], tmp_path)


# ----------------------------------------------------------------------------- figures
def test_figures_written(out, tmp_path):
    import matplotlib.image as mpimg

    paths = figures.make_mode_figures(out, tmp_path / "fig")
    names = {p.name for p in paths}
    assert {"wheelset_mode_2_0_a_wheel.png", "wheelset_mode_5_1_a_wheel.png",
            "wheelset_mode_lowest_axle.png"} <= names
    for p in paths:
        img = mpimg.imread(p)
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600
        assert img[..., :3].std() > 0.01  # not a blank canvas
    assert not list((tmp_path / "fig").glob(".*tmp*"))


def test_select_mode_and_fallback(out):
    n, m = _raw(out, "order_n"), _raw(out, "label_m")
    d, part = _raw(out, "label_direction"), _raw(out, "label_part")
    j, note = figures.select_mode(out, 2, 0, "a", "wheel")
    assert (n[j], m[j], d[j], part[j]) == (2, 0, "a", "wheel") and note == ""
    # no (5,1,*) wheel mode below 3 kHz: the nearest-m (5,m,a) wheel mode, said in the note
    j, note = figures.select_mode(out, 5, 1, "a", "wheel")
    assert (n[j], d[j], part[j]) == (5, "a", "wheel") and "no (5,1,a) wheel" in note
    assert figures.select_mode(out, 40, 0, "a", "wheel")[0] == -1
    # the (2,1,a) web-bending wheel mode (rim rotating, web with one nodal circle; 2990 Hz
    # on this mesh, 2978 Hz on the 20 mm mesh) is labelled as such: found without fallback
    j, note = figures.select_mode(out, 2, 1, "a", "wheel")
    assert (n[j], m[j], d[j], part[j]) == (2, 1, "a", "wheel") and note == ""
    assert 2900 < _raw(out, "frequency_hz")[j] < 3000


# ----------------------------------------------------------------------------- Fig. 8 content
def test_fig8_shows_the_twin_the_comparison_table_names():
    """Issue 14, item 11: of two (2,0,a) wheel modes 0.05 Hz apart (the same mode on the two
    wheels) the comparison table names the one nearer to the paper's 1607 Hz; the figure
    shows that one (the label search alone would take the lower), names its twin and the
    paper's frequency; a target that fixes the mode (a squeal Table 6 row) keeps it."""
    ds = _datasets([(1600.00, 2, 0, "a", "wheel"), (1600.05, 2, 0, "a", "wheel"),
                    (2757.3, 5, 0, "a", "wheel")])
    cmp_ = report.table6_comparison(ds)
    named = int(cmp_[cmp_["paper_mode"] == "axial (2,0,a) wheel"].iloc[0]["our_mode"])
    lowest, _ = figures.select_mode(ds, 2, 0, "a", "wheel")
    assert named != lowest  # the two rules differ here: the figure must follow the table
    info = figures.resolve_target(ds, figures.DEFAULT_TARGETS[0])
    assert info["mode"] == named
    assert info["paper_hz"] == 1607.0 and info["paper_label"] == "axial (2,0,a) wheel"
    assert figures.twin_modes(ds, named) == [lowest]
    fixed = (*figures.DEFAULT_TARGETS[0], {"mode": lowest, "paper_hz": 1607.0})
    assert figures.resolve_target(ds, fixed)["mode"] == lowest


def test_fig8_titles_and_colours_by_the_family_of_the_mode(out):
    """The Fig. 8(a) figure states ours and the paper's frequency and their difference, and
    colours by the axial displacement (colour bars on both panels); an axle mode with radial
    axle motion is coloured by U_r."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cmp_ = report.table6_comparison(out)
    row = cmp_[cmp_["paper_mode"] == "axial (2,0,a) wheel"].iloc[0]
    j, f_ours = int(row["our_mode"]), float(row["our_frequency_hz"])
    fig = figures.mode_figure(out, figures.DEFAULT_TARGETS[0], plt)
    title = fig._suptitle.get_text()
    assert title.startswith("Fig. 8(a): axial (2,0,a) wheel mode\n")
    assert f"ours: mode {j}" in title and f"{f_ours:.0f} Hz" in title
    d = f_ours - 1607.0
    assert "paper: 1607 Hz ('axial (2,0,a) wheel'" in title
    assert f"ours − paper = {d:+.0f} Hz ({100 * d / 1607.0:+.1f} %)" in title
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "|U_y| (axial) / max" in labels and "U_y (axial) / max, signed" in labels
    meridian = fig.axes[0]
    coloured = [c for c in meridian.collections if c.get_array() is not None]
    assert len(coloured) == 1 and coloured[0].colorbar is not None
    assert coloured[0].get_array().max() == pytest.approx(1.0, abs=0.05)
    assert "+Y wheel (web + rim), colour: axial displacement U_y" in [
        ax.get_title() for ax in fig.axes]
    plt.close(fig)
    # Fig. 8(b): no (5,1,a) mode below 3 kHz; the fallback's frequency is not compared
    fig = figures.mode_figure(out, figures.DEFAULT_TARGETS[1], plt)
    title = fig._suptitle.get_text()
    assert "paper: 4819 Hz ('axial (5,1,a) wheel'" in title
    assert "not compared: no mode of ours with its label" in title and "ours − paper" not in title
    plt.close(fig)
    # the lowest axle mode: coloured by the axle's own motion (a -> U_y, r -> U_r)
    axle = figures.DEFAULT_TARGETS[2]
    k = figures.resolve_target(out, axle)["mode"]
    family = str(report.mode_table(out).loc[k, "part_direction"])
    _, symbol, word = figures.COMPONENTS[family]
    fig = figures.mode_figure(out, axle, plt)
    assert f"|{symbol}| ({word}) / max" in [ax.get_ylabel() for ax in fig.axes]
    assert "paper:" in fig._suptitle.get_text()
    plt.close(fig)
