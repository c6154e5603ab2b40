"""The command line: bad input gives one clear message and exit status 2, never a traceback."""

from __future__ import annotations

import argparse
import io as _io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railsqueal import cli, io

REPO_ROOT = Path(__file__).resolve().parents[1]


def _run(*args, cwd=REPO_ROOT):
    return subprocess.run(
        [sys.executable, "-m", "railsqueal.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_config_command_accepts_both_shipped_configs():
    for name in ("config.yaml", "test.yaml"):
        proc = _run("config", "--configfile", f"config/{name}")
        assert proc.returncode == 0, proc.stderr
        assert "configuration valid" in proc.stdout


def test_bad_config_reports_every_error_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "simulations:\n  - {id: I, radius_m: 0.0, speed_kmh: '79.86', friction: -0.4}\nrun: [IX]\n"
    )
    proc = _run("geometry", "--configfile", str(bad), "--output", str(tmp_path / "g.h5"))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    for key in (
        "simulations[0].radius_m",
        "simulations[0].speed_kmh",
        "simulations[0].friction",
        "run[0]",
    ):
        assert key in proc.stderr, proc.stderr
    assert not (tmp_path / "g.h5").exists()


def test_info_prints_provenance_and_refuses_garbage(tmp_path, capsys):
    path = io.write_artifact(
        tmp_path / "a.h5",
        "railsqueal.test/1",
        {"x": io.Dataset(np.arange(3.0), "m", "positions")},
        config_digest="d",
    )
    assert cli.main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "railsqueal.test/1" in out and "git_commit" in out and "positions" in out
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not an hdf5 file")
    assert cli.main(["info", str(junk)]) == 2
    err = capsys.readouterr().err
    assert "not an artifact (not an HDF5 file)" in err and "corrupted" not in err


def test_info_reports_every_file_and_fails_on_any_problem(tmp_path, capsys):
    """Issue 14 item 5: a file failing its integrity check makes the exit status non-zero, and
    every other file given is still described."""
    import h5py

    def artifact(name):
        return io.write_artifact(tmp_path / name, "railsqueal.test/1",
                                 {"x": io.Dataset(np.arange(3.0), "m", "positions")},
                                 config_digest="d")

    good, modified, other = artifact("good.h5"), artifact("modified.h5"), artifact("other.h5")
    with h5py.File(modified, "r+") as f:
        f["x"][1] = 7.0
    cut = tmp_path / "cut.h5"
    cut.write_bytes(good.read_bytes()[:1000])
    junk = tmp_path / "notes.txt"
    junk.write_text("hello\n")
    files = [good, modified, junk, cut, tmp_path / "missing.h5", other]
    assert cli.main(["info", *map(str, files)]) == 2
    cap = capsys.readouterr()
    assert cap.out.count("content digest verified") == 2  # good and other, both described
    assert str(other) in cap.out and "INTEGRITY PROBLEM" in cap.out  # modified is described
    assert f"{modified}: fails its integrity check" in cap.err
    assert f"{junk}: not an artifact" in cap.err
    assert f"{cut}: cannot be read as HDF5" in cap.err and "truncated or corrupted" in cap.err
    assert "missing.h5: no such artifact" in cap.err
    assert "4 of 6 file(s) failed" in cap.err
    assert cli.main(["info", str(good), str(other)]) == 0


def test_output_naming_a_folder_is_refused_before_any_work(tmp_path, capsys):
    figures = tmp_path / "figures"
    code = cli.main(["geometry", "--configfile", str(REPO_ROOT / "config/test.yaml"),
                     "--output", str(tmp_path), "--figures", str(figures)])
    assert code == 2
    err = capsys.readouterr().err
    assert f"--output: {tmp_path} is a folder; expected the path of the artifact file" in err
    assert not figures.exists()  # refused before the stage ran
    with pytest.raises(io.ArtifactError, match="is a folder"):
        io.write_artifact(tmp_path, "railsqueal.test/1",
                          {"x": io.Dataset(np.arange(3.0), "m", "positions")},
                          config_digest="d")
    # a file where a folder is expected
    (tmp_path / "tables").write_text("")
    code = cli.main(["tables", "--configfile", str(REPO_ROOT / "config/test.yaml"),
                     "--output", str(tmp_path / "tables")])
    assert code == 2 and "is a file; expected a folder" in capsys.readouterr().err
    # a folder that cannot be made: refused before the stage runs, a message, no traceback
    proc = _run("geometry", "--configfile", "config/test.yaml", "--output",
                "/proc/railsqueal/g.h5", "--figures", str(figures))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert "--output: cannot create the folder /proc/railsqueal" in proc.stderr
    assert not figures.exists()


def test_debug_is_accepted_after_the_sub_command_too(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("run: [IX]\n")
    assert cli.main(["config", "--configfile", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml is invalid" in err and "Traceback" not in err
    for argv in (["--debug", "config", "--configfile", str(bad)],
                 ["config", "--configfile", str(bad), "--debug"]):
        with pytest.raises(ValueError, match="bad.yaml is invalid"):
            cli.main(argv)


def _parsers(parser):
    yield parser.prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _parsers(sub)


def test_every_option_has_help_text():
    missing = []
    count = 0
    for prog, parser in _parsers(cli.build_parser()):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                continue
            count += 1
            if not action.help or action.help == argparse.SUPPRESS:
                missing.append(f"{prog} {'/'.join(action.option_strings) or action.dest}")
    assert count > 100 and not missing, missing
    # and every sub-command is described in the top-level help
    sub = next(a for a in cli.build_parser()._actions
               if isinstance(a, argparse._SubParsersAction))
    assert all(choice.help for choice in sub._choices_actions)


def test_a_closed_pipe_ends_quietly(tmp_path):
    """`railsqueal info ... | head` and `railsqueal config --show | head`: no traceback."""
    path = io.write_artifact(
        tmp_path / "big.h5", "railsqueal.test/1",
        {f"group/dataset_{i:04d}": io.Dataset(np.arange(2.0), "m", "a dataset " + "x" * 60)
         for i in range(1500)}, config_digest="d")
    for args in (["info", str(path)], ["config", "--configfile", "config/test.yaml", "--show"]):
        proc = subprocess.Popen([sys.executable, "-m", "railsqueal.cli", *args], cwd=REPO_ROOT,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        proc.stdout.read(20)
        proc.stdout.close()  # what `head` does once it has its lines
        err = proc.stderr.read().decode()
        proc.wait(timeout=120)
        assert "Traceback" not in err and "BrokenPipe" not in err, err
        if args[0] == "info":  # large enough to overflow the pipe: the writer saw EPIPE
            assert proc.returncode == 141, err


def test_broken_pipe_in_process_gives_status_141(monkeypatch):
    class ClosedPipe(_io.StringIO):
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def fileno(self):
            raise _io.UnsupportedOperation("fileno")

    monkeypatch.setattr(sys, "stdout", ClosedPipe())
    assert cli.main(["config", "--configfile", str(REPO_ROOT / "config/test.yaml"),
                     "--show"]) == 141


def test_threads_must_be_positive(capsys):
    assert (
        cli.main(["config", "--configfile", str(REPO_ROOT / "config/test.yaml"), "--threads", "0"])
        == 2
    )
    assert "--threads: value 0" in capsys.readouterr().err


def test_stage_config_subset_gives_the_same_digest_as_the_full_config():
    """What a Snakemake rule passes (--stage-config) is validated and digested like the CLI."""
    import json

    from railsqueal import config

    full = config.load(REPO_ROOT / "config/test.yaml")
    subset = config.stage_subset(full, "geometry")
    checked = config.validate_stage_subset(json.loads(config.canonical_json(subset)), "geometry")
    assert config.digest(checked, "geometry") == config.digest(full, "geometry")
    bad = json.loads(config.canonical_json(subset))
    bad["geometry"]["gauge_m"] = "1.435"
    proc = _run("geometry", "--stage-config", json.dumps(bad), "--output", "/nonexistent/x.h5")
    assert proc.returncode == 2 and "geometry.gauge_m: value '1.435'" in proc.stderr


def test_tables_refuse_foreign_curving_states_and_carry_provenance(tmp_path, capsys):
    """Issue 14 item 5: `railsqueal tables` checks the config digest of every curving state,
    like every other stage, and its CSV/Markdown tables say what they were made from."""
    import json

    import pandas as pd

    from railsqueal import config, pipeline
    from railsqueal.curving.stage import prescribed_state

    cfg = config.load(REPO_ROOT / "config/test.yaml", overrides={"run": ["I"]})
    curving = tmp_path / "curving"
    state = pipeline._write_stage("curving", curving / "I.h5", prescribed_state("I"), cfg, "I",
                                  attrs={"simulation": "I"})
    args = ["tables", "--configfile", str(REPO_ROOT / "config/test.yaml"), "--config-json",
            json.dumps({"run": ["I"]}), "--curving-dir", str(curving)]
    assert cli.main([*args, "--output", str(tmp_path / "tables")]) == 0
    digest = io.content_digest(state)
    t2 = pd.read_csv(tmp_path / "tables/table2_contact_creepage.csv")
    assert (t2["input_content_digest"] == digest).all()
    assert (t2["config_digest"] == config.digest(cfg, "tables")).all()
    assert t2["git_commit"].str.len().min() >= 7
    t3 = pd.read_csv(tmp_path / "tables/table3_sim1_wheelset.csv")
    assert (t3["input_content_digest"] == digest).all()
    md = (tmp_path / "tables/table4_sim1_wheels.md").read_text()
    assert f"`config_digest`: {config.digest(cfg, 'tables')}" in md
    assert f'"curving/I.h5": "{digest}"' in md and "`git_commit`:" in md
    capsys.readouterr()

    # a curving state of another configuration (friction of Simulation I) is refused
    other = config.load(REPO_ROOT / "config/test.yaml", overrides={"run": ["I"]})
    other["simulations"][0]["friction"] = 0.3
    pipeline._write_stage("curving", curving / "I.h5", prescribed_state("I"), other, "I",
                          attrs={"simulation": "I"})
    assert cli.main([*args, "--output", str(tmp_path / "tables2")]) == 2
    err = capsys.readouterr().err
    assert "I.h5: made for another curving configuration" in err and "Traceback" not in err
    assert not (tmp_path / "tables2").exists()
