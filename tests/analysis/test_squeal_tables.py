"""Tables 5 and 6 from synthetic spectrum datasets and wheelset modes: structure, units,
labels, the paper's values carried from the package data, and the verdicts."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from railsqueal.analysis import squeal_tables as st
from railsqueal.data import paper_table


def test_rotating_mode_frequencies_split_by_n_omega(modes):
    spin = 48.2
    el = st.rotating_mode_frequencies(modes, spin)
    assert list(el["label"]) == ["(2,0,a) wheel", "(4,0,a) wheel", "(0,0,r) axle",
                                 "(5,1,a) wheel"]
    split = spin / (2 * np.pi)
    for _, r in el.iterrows():
        n = 0 if r["n"] == 0 else r["n"]
        assert r["forward_hz"] == pytest.approx(r["frequency_hz"] + n * split, abs=1e-6)
        assert r["backward_hz"] == pytest.approx(r["frequency_hz"] - n * split, abs=1e-6)
    still = st.rotating_mode_frequencies(modes, 0.0)
    np.testing.assert_allclose(still["forward_hz"], still["frequency_hz"], atol=1e-6)


def test_degenerate_pairs_keep_one_forward_and_one_backward_wave(modes):
    """The same wheel mode on the two wheels gives two pairs at one frequency (the real
    modes.h5 has them for n >= 2): each pair still gets one forward and one backward wave."""
    m = {k: np.asarray(v) for k, v in modes.items()}
    extra = 4  # two more (3,0,a) wheel pairs at 1000 Hz, coupled to each other through A
    nm = m["frequency_hz"].size
    grow = {"frequency_hz": [1000.0] * 4, "order_n": [3] * 4, "kind": [0, 1, 0, 1],
            "partner": [nm + 1, nm, nm + 3, nm + 2], "rigid": [0] * 4, "label_m": [0] * 4,
            "label_direction": ["a"] * 4, "label_part": ["wheel"] * 4,
            "label_part_direction": ["a"] * 4}
    for k, v in grow.items():
        m[k] = np.concatenate([m[k], np.asarray(v, dtype=m[k].dtype)])
    m["omega2"] = (2 * np.pi * m["frequency_hz"]) ** 2
    m["energy_fraction"] = np.tile([0.1, 0.9, 0.0], (nm + extra, 1))
    A = np.zeros((nm + extra,) * 2)
    D = np.zeros_like(A)
    A[:nm, :nm], D[:nm, :nm] = m["A"], m["D"]
    for c, s_ in ((nm, nm + 1), (nm + 2, nm + 3)):
        A[c, s_], A[s_, c] = 6.0, -6.0
        D[c, c] = D[s_, s_] = -9.0
    m["A"], m["D"] = A, D
    spin = 48.2
    el = st.rotating_mode_frequencies(m, spin)
    three = el[el["n"] == 3]
    assert len(three) == 2
    np.testing.assert_allclose(three["forward_hz"], 1000.0 + 3 * spin / (2 * np.pi), atol=1e-6)
    np.testing.assert_allclose(three["backward_hz"], 1000.0 - 3 * spin / (2 * np.pi), atol=1e-6)


def test_paper_peaks_carry_table5():
    pp = st.paper_peaks()
    assert set(pp) == set(st.PAPER_ORDER)
    assert pp["I"]["main"] == (1600.0, 1.7)
    assert pp["I"]["secondary"] == [3200.0, 4800.0, 6400.0]
    assert pp["II"]["main"] is None and pp["II"]["secondary"] == []


def test_table5_structure_paper_values_and_verdicts(spectra_runs):
    spectra, attrs, _ = spectra_runs
    t5 = st.table5(spectra, attrs)
    assert list(t5["simulation"]) == ["V", "VI", "III", "IV", "VII", "II", "II-norot", "I",
                                      "VIII"]
    for col in ("ours_main_frequency_kHz", "ours_main_amplitude_kN", "paper_main_frequency_kHz",
                "paper_main_amplitude_kN", "main_frequency_difference_percent",
                "frequency_resolution_Hz", "agreement", "note"):
        assert col in t5
    paper = paper_table(5)
    main = paper[paper["main"] == "yes"].set_index("simulation")
    rows = t5.set_index("simulation")
    for sim in main.index:
        assert rows.loc[sim, "paper_main_frequency_kHz"] == main.loc[sim, "frequency_kHz"]
        assert rows.loc[sim, "paper_main_amplitude_kN"] == main.loc[sim, "amplitude_kN"]
    assert rows.loc["I", "ours_main_frequency_kHz"] == pytest.approx(1.6, abs=1e-3)
    assert rows.loc["I", "ours_main_amplitude_kN"] == pytest.approx(1.5, rel=0.01)
    assert rows.loc["I", "ours_secondary_kHz"] == "3.20; 4.80"
    assert rows.loc["I", "paper_secondary_kHz"] == "3.20; 4.80; 6.40"
    assert rows.loc["I", "paper_peaks_found"] == "3/4"
    assert rows.loc["I", "agreement"] == "main agrees, other peaks differ"
    assert "paper peaks we miss: 6.40" in rows.loc["I", "note"]
    assert "normalisation" in rows.loc["I", "note"]
    assert rows.loc["III", "agreement"] == "differs"  # ours 2.0 kHz, paper 4.5 kHz
    assert "DIFFERS" in rows.loc["III", "note"]
    assert rows.loc["V", "agreement"] == "not simulated"
    assert np.isnan(rows.loc["V", "ours_main_frequency_kHz"])
    assert "no main peak" in rows.loc["II", "note"]
    assert rows.loc["III", "radius_m"] == 120.0 and rows.loc["II", "friction"] == 0.32


def test_table6_modes_labels_carrier_and_paper(spectra_runs, modes):
    spectra, attrs, _ = spectra_runs
    t6 = st.table6(spectra, attrs, modes)
    ours = t6[t6["peak"] != "paper only"]
    first = ours[(ours["simulation"] == "I") & (ours["rank"] == 1)].set_index("peak",
                                                                             append=True)
    assert len(first) == 3  # the three peaks of I
    r = ours[(ours["simulation"] == "I") & (ours["rank"] == 1)].iloc[0]
    assert r["peak"] == "main" and r["label"] == "(2,0,a) wheel"
    spin = attrs["I"]["angular_velocity_rad_s"]
    assert r["forward_hz"] == pytest.approx(1590.0 + 2 * spin / (2 * np.pi), abs=1e-6)
    assert r["nearest_branch"] == "forward"
    assert r["difference_hz"] == pytest.approx(r["squeal_frequency_hz"] - r["forward_hz"])
    assert r["carrier_label"] == "(2,0,a) wheel" and r["carrier_energy_share"] > 0.9
    assert r["paper_squeal_frequency_hz"] == 1607.0
    assert r["paper_mode"] == "axial (2,0,a) wheel" and r["label_as_paper"] == "yes"
    labels = ours[(ours["simulation"] == "I") & (ours["rank"] == 1)]["carrier_label"]
    assert list(labels) == ["(2,0,a) wheel", "(4,0,a) wheel", "(5,1,a) wheel"]
    assert (ours.groupby(["simulation", "squeal_frequency_hz"]).size() == 3).all()
    # non-rotating variant: no split
    nr = ours[(ours["simulation"] == "II-norot") & (ours["rank"] == 1)].iloc[0]
    assert nr["forward_hz"] == pytest.approx(nr["backward_hz"])
    assert nr["nearest_branch"] == "standing"
    # III's peak is at none of the paper's Table 6 frequencies for III
    r3 = ours[(ours["simulation"] == "III") & (ours["rank"] == 1)].iloc[0]
    assert "no row of the paper's Table 6 for III" in r3["note"]
    # every paper row appears, beside one of ours or as 'paper only'
    paper = st.paper_table6()
    shown = set(t6["paper_squeal_frequency_hz"].dropna())
    assert shown == set(paper["squeal_frequency_Hz"])
    only = t6[t6["peak"] == "paper only"]
    assert "simulation not run by us" in set(only["note"])
    main_only = st.table6(spectra, attrs, modes, {"table6_peaks": "main"})
    assert set(main_only[main_only["peak"] != "paper only"]["peak"]) == {"main"}


def test_write_tables_csv_and_markdown(tmp_path, spectra_runs, modes):
    spectra, attrs, _ = spectra_runs
    frames = {"table5_squeal_peaks": st.table5(spectra, attrs),
              "table6_modes": st.table6(spectra, attrs, modes)}
    paths = st.write_tables(frames, tmp_path)
    assert sorted(p.name for p in paths) == sorted(f"{t}.{e}" for t in ("table5_squeal_peaks",
                                                                       "table6_modes")
                                                   for e in ("csv", "md", "html"))
    md = (tmp_path / "table5_squeal_peaks.md").read_text()
    assert "does not state its amplitude normalisation" in md
    assert md.count("\n| V ") == 1 and "| I " in md
    import pandas as pd

    back = pd.read_csv(tmp_path / "table6_modes.csv")
    assert len(back) == len(frames["table6_modes"])
    assert "forward wave at the contact [Hz]" in back and "paper: mode" in back


def test_tables_5_6_define_their_differences_and_flag_them(tmp_path, spectra_runs, modes):
    """Issue 14, item 10: sentence titles, the difference columns defined in their headers,
    units in every quantity's header, the stated tolerance, and flags that follow it (the
    synthetic I has the paper's 1.6 kHz, III a 2.0 kHz main peak against the paper's 4.5)."""
    from railsqueal import _tables as tf

    spectra, attrs, _ = spectra_runs
    t5 = st.table5(spectra, attrs).set_index("simulation")
    assert t5.loc["I", "main_frequency_flag"] == tf.WITHIN
    assert t5.loc["III", "main_frequency_flag"] == tf.BEYOND
    tol = t5.loc["III", "frequency_tolerance_Hz"]
    assert tol == pytest.approx(50.0 + t5.loc["III", "frequency_resolution_Hz"])
    assert t5.loc["VII", "main_frequency_flag"] == ""  # not simulated: nothing to flag
    t6 = st.table6(spectra, attrs, modes)
    ours = t6[t6["peak"] != "paper only"]
    assert len(ours)
    expected = np.where(np.abs(ours["difference_hz"]) > ours["tolerance_hz"], tf.BEYOND,
                        tf.WITHIN)
    assert list(ours["flag"]) == list(expected)
    st.write_tables({"table5_squeal_peaks": t5.reset_index(), "table6_modes": t6}, tmp_path)
    md5 = (tmp_path / "table5_squeal_peaks.md").read_text()
    assert md5.startswith("# Table 5 — Main squeal frequencies of the inner wheel's lateral")
    assert "**Tolerance.**" in md5 and "50 Hz" in md5
    head5 = list(pd.read_csv(tmp_path / "table5_squeal_peaks.csv", nrows=0).columns)
    assert "main frequency: (ours − paper)/|paper| [%, signed]" in head5
    assert "main amplitude: (ours − paper)/|paper| [%, signed]" in head5
    assert {"main frequency: flag", "frequency tolerance [Hz]"} <= set(head5)
    quantities = [h for h in head5 if h.startswith(("ours:", "paper:"))
                  and "secondary" not in h]
    assert quantities and all(h.endswith(("[kHz]", "[kN]")) for h in quantities), quantities
    head6 = list(pd.read_csv(tmp_path / "table6_modes.csv", nrows=0).columns)
    assert "squeal − nearest branch [Hz, signed]" in head6 and "flag" in head6
    assert "squeal frequency: (ours − paper)/|paper| [%, signed]" in head6
    assert all("[" in h for h in head6 if "frequency" in h and "paper: exact" not in h)
    html6 = (tmp_path / "table6_modes.html").read_text()
    assert "<h3>Table 6 — Wheelset modes nearest to the squeal peaks" in html6
    assert "<th>squeal − nearest branch [Hz, signed]</th>" in html6


def test_no_squeal_run_and_fig8_targets(spectra_runs, modes, sim_factory):
    from railsqueal.analysis.sim_figures import mode_figure_targets
    from railsqueal.analysis.stage import run_spectrum

    ds, attrs = sim_factory([], with_patch=False, seed=9)
    rng = np.random.default_rng(9)
    for side in ("inner", "outer"):
        ds[f"{side}/F2"] = 4000.0 + rng.normal(0.0, 10.0, ds["time_s"].size)
    quiet = run_spectrum(ds, attrs)
    assert quiet["inner/F2/peaks/frequency_hz"][0].size == 0
    assert quiet["inner/F2/peaks/modal_energy_share"][0].shape == (0, 8)
    spectra, sim_attrs, _ = spectra_runs
    t5 = st.table5({**spectra, "VIII": quiet}, {**sim_attrs, "VIII": attrs}).set_index(
        "simulation")
    assert t5.loc["VIII", "agreement"] == "differs"
    assert "no tonal peak above the floor" in t5.loc["VIII", "note"]
    t6 = st.table6(spectra, sim_attrs, modes)
    targets = mode_figure_targets(t6)
    assert (2, 0, "a", "wheel") in [t[:4] for t in targets]
    assert len({t[:4] for t in targets}) == len(targets)
    # each target names the mode index of its Table 6 row (carrier, else nearest) and the
    # paper's frequency of the matched row: the figure shows that mode, not another twin
    main = t6[(t6["peak"] == "main") & (t6["rank"] == 1)]
    for target in targets:
        info = target[5]
        row = main[(main["carrier_mode"] == info["mode"]) | (main["mode"] == info["mode"])]
        assert len(row), (target, main[["mode", "carrier_mode"]])
        r = row.iloc[0]
        want = (r["paper_mode_frequency_hz"] if np.isfinite(r["paper_mode_frequency_hz"])
                else r["paper_squeal_frequency_hz"])
        np.testing.assert_equal(info["paper_hz"], want)
