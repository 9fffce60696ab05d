"""CLI conventions (issue 25): --json on run and campaign, -q/-v through logging, help that
reads as text, lazy subcommand imports, files only where --out or a named path says."""

from __future__ import annotations

import json
import logging
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, STEP_SCENARIO, write_scenario

from vsim.cli.main import COMMANDS, main

NO_OUTPUTS = STEP_SCENARIO + "[outputs]\nreport = false\nrecording = false\n"
CAMPAIGN = """
[campaign]
name = "tiny"
seeds = 1

[[matrix]]
long = ["BASE"]
lat = ["C5A"]
scenarios = ["step.toml"]
"""


def _loaded_cli_modules(argv: list[str]) -> list[str]:
    """The ``vsim.cli.*`` command modules a new interpreter imports for ``main(argv)``."""
    code = (f"import sys\nfrom vsim.cli.main import main\ntry:\n    main({argv!r})\n"
            "except SystemExit:\n    pass\nprint('MODULES', sorted(m for m in sys.modules "
            "if m.startswith('vsim.cli.') and m != 'vsim.cli.main'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": ""})
    line = next(x for x in out.stdout.splitlines() if x.startswith("MODULES"))
    return eval(line.split(" ", 1)[1])  # noqa: S307 - our own print of a list of names


def test_help_imports_no_command_module_and_a_command_only_its_own():
    assert _loaded_cli_modules(["--help"]) == []
    assert _loaded_cli_modules(["linkage", "--help"]) == ["vsim.cli.linkage"]


@pytest.mark.parametrize("name", [None, *sorted(COMMANDS)])
def test_help_reads_as_text(name, capsys):
    with pytest.raises(SystemExit):
        main(["--help"] if name is None else [name, "--help"])
    text = capsys.readouterr().out
    assert "``" not in text, text
    for line in text.splitlines():  # an example is a line of its own, not run into others
        assert not re.search(r"vsim [a-z0-9]+[^\n]*, +vsim [a-z0-9]+", line), line
        assert not re.match(r"\s*examples?: +\S", line, re.IGNORECASE), line


def test_run_help_fits_a_terminal(capsys, monkeypatch):
    """``vsim run --help`` in an 80-column terminal: argparse wraps the options to it, and
    the description, kept as written (RawDescriptionHelpFormatter), is wrapped to match."""
    monkeypatch.setenv("COLUMNS", "80")
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = capsys.readouterr().out
    assert max(len(line) for line in text.splitlines()) <= 80, text


def test_top_level_help_shows_examples_one_a_line(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    lines = capsys.readouterr().out.split("examples:\n", 1)[1].splitlines()
    assert lines[0] == "  vsim run scenarios/ils_standard.toml --out runs/ils_standard"
    assert sum(line.startswith("  vsim ") for line in lines) >= 5


@pytest.mark.parametrize("argv, level", [([], logging.INFO), (["-q"], logging.WARNING),
                                         (["-v"], logging.DEBUG)])
def test_quiet_and_verbose_set_the_vsim_logger(tmp_path, argv, level, capsys):
    assert main([*argv, "run", str(write_scenario(tmp_path, NO_OUTPUTS)), "--out",
                 str(tmp_path / "a")]) == 0
    assert logging.getLogger("vsim").level == level
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS)), "--out",
                 str(tmp_path / "b"), *argv]) == 0  # after the command too
    assert logging.getLogger("vsim").level == level


def test_run_json_is_one_document_on_stdout(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)  # the whole of stdout: one document
    assert doc["exit_status"] == 0 and doc["status"] == "complete"
    assert doc["folder"] == str(out)
    assert sorted(Path(p).name for p in doc["files"]) == ["history.parquet", "metrics.json",
                                                          "recording.rrd", "report.html"]
    assert all(Path(p).is_file() for p in doc["files"])
    stored = json.loads((out / "metrics.json").read_text())
    assert doc["metrics"] == stored["metrics"]
    assert [r["metric"] for r in doc["verdicts"]] == [r["metric"] for r in stored["verdicts"]]
    assert doc["not_met"] == [r["metric"] for r in stored["verdicts"]
                              if r["status"] == "not met"]


def _serial_campaign(campaign, out, workers=1, scheduler=None, progress=None, **_):
    """run_campaign without Dask: each run in this process, as a worker runs it."""
    from vsim.campaign.execute import execute_run, plan_runs

    outcomes = []
    for i, planned in enumerate(plan_runs(campaign, out)):
        outcome = execute_run(planned.spec, str(Path(out) / planned.spec.run_id),
                              inputs=planned.inputs)
        outcomes.append(outcome)
        if progress:
            progress(i + 1, len(campaign.runs), outcome)
    return outcomes


@pytest.fixture
def campaign_file(tmp_path, monkeypatch):
    import vsim.campaign.execute as execute

    monkeypatch.setattr(execute, "run_campaign", _serial_campaign)
    write_scenario(tmp_path, NO_OUTPUTS)
    path = tmp_path / "camp.toml"
    path.write_text(CAMPAIGN)
    return path


def test_campaign_json_and_quiet(tmp_path, campaign_file, capsys):
    out = tmp_path / "out"
    assert main(["campaign", str(campaign_file), "--out", str(out), "--workers", "1",
                 "--json"]) == 0
    said = capsys.readouterr()
    doc = json.loads(said.out)
    assert doc["exit_status"] == 0 and doc["not_complete"] == []
    assert [r["status"] for r in doc["runs"]] == ["complete"]
    assert Path(doc["runs"][0]["folder"], "history.parquet").is_file()
    assert Path(doc["summary"]["html"]).is_file() and Path(doc["summary"]["csv"]).is_file()
    assert "campaign tiny: 1 runs to fly on 1 local workers" in said.err  # progress: stderr
    assert main(["-q", "campaign", str(campaign_file), "--out", str(out), "--workers", "1",
                 "--dry-run", "--json"]) == 0
    said = capsys.readouterr()
    assert json.loads(said.out)["runs"][0]["state"] == "complete" and said.err == ""
    assert main(["-q", "campaign", str(campaign_file), "--out", str(out), "--workers",
                 "1"]) == 0
    said = capsys.readouterr()
    assert said.err == "" and said.out.startswith("summary: ")  # -q: no progress, no notes


def test_campaign_without_an_out_folder_writes_nothing_here(tmp_path, campaign_file, capsys,
                                                            monkeypatch):
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["campaign", str(campaign_file), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no output folder: give --out DIR" in err
    assert list(work.iterdir()) == []


def test_linkage_writes_only_under_out(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["linkage"]) == 0
    assert list(tmp_path.iterdir()) == []  # printed, nothing written
    assert main(["linkage", "--out", "runs/linkage"]) == 0
    assert sorted(p.name for p in (tmp_path / "runs" / "linkage").iterdir()) == [
        "linkage.json", "linkage.png"]
    assert [p.name for p in tmp_path.iterdir()] == ["runs"]
    doc = json.loads((tmp_path / "runs" / "linkage" / "linkage.json").read_text())
    capsys.readouterr()
    assert main(["linkage", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == doc
    assert (tmp_path / "runs" / "linkage" / "linkage.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(("outputs", "started"), [
    ("[outputs]\nrecording = false\n", False), ("[outputs]\nreport = false\n", True), ("", True)])
def test_run_starts_a_recording_child_only_for_a_file_that_records(tmp_path, monkeypatch,
                                                                   outputs, started):
    """A file with ``recording = false`` starts no child (its imports cost about 1.2 s of
    CPU); the child is started before the scenario is loaded, from the file's own words."""
    from vsim.outputs import recording_child

    calls: list[bool] = []  # each start's figures flag (matplotlib in its warm-up)
    monkeypatch.setattr(recording_child, "prestart",
                        lambda figures=True, one_recording=False: calls.append(figures))
    path = write_scenario(tmp_path, STEP_SCENARIO + outputs)
    assert main(["run", str(path), "--out", str(tmp_path / "run"), "--duration", "0.5"]) == 0
    assert bool(calls) is started
    assert (tmp_path / "run" / "recording.rrd").exists() is started


#: What ``-v`` says of a run (issue 25): the stages that take time or decide something.
VERBOSE_LINES = ("scenario 'ils_standard' loaded from", "host B26 loaded in",
                 "host trimmed: vt ", "trim_schedules: cache ", "lateral gains T: cache ",
                 "pitch gains designed: k_theta ", "setup ready in", "loop started: up to ",
                 "loop ended at t = ", "wrote history.parquet (", "wrote report.html (",
                 "wrote recording.rrd (", "wrote metrics.json (")


# -q in the slow lane (a 2 s ILS run with its outputs, 3.5 CPU-s): the fast lane has the
# default's case here (no stage line without -v) and -q's logger level, WARNING, above
# the default's (test_quiet_and_verbose_set_the_vsim_logger)
@pytest.mark.parametrize("argv", [["-v"], [], pytest.param(["-q"], marks=pytest.mark.slow)])
def test_verbose_tells_the_stages_and_only_verbose(tmp_path, argv, capsys):
    """``-v`` puts a debug line on stderr for each stage of a short ILS run; the default
    and ``-q`` none of them."""
    assert main([*argv, "run", str(ROOT / "scenarios" / "ils_standard.toml"), "--duration",
                 "2", "--out", str(tmp_path / "run")]) == 0
    err = capsys.readouterr().err
    said = [line for line in VERBOSE_LINES if line in err]
    assert said == (list(VERBOSE_LINES) if argv == ["-v"] else []), err
    if argv == ["-v"]:  # with the numbers: trim values, sizes, seconds
        assert re.search(r"host trimmed: vt \d+\.\d ft/s, alpha -?\d+\.\d\d deg", err), err
        assert re.search(r"wrote metrics\.json \([\d,]+ kB\) in \d+\.\d\d s", err), err
        assert "loop machine code: cache hit" in err or "compiling the emulation loop" in err
    else:
        assert "loop machine code" not in err


def test_run_line_gives_the_runs_end_beside_the_judged_span(tmp_path, capsys):
    """``judged 0-340.3 s of 0-340.4 s`` never said the run flew to 366.1 s: the line now
    gives the run's first and last logged times and its rows, as its history holds them."""
    from vsim.core.history import TimeHistory

    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS)), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    th = TimeHistory.load(out)
    line = next(x for x in text.splitlines() if "the run flew" in x)
    assert line.startswith("  judged ")
    t0, t1 = (f"{t:.1f}".removesuffix(".0") for t in (th.t_s[0], th.t_s[-1]))
    assert line.endswith(f"; the run flew {t0}-{t1} s ({len(th):,} rows)"), line
    stored = json.loads((out / "metrics.json").read_text())["flown"]
    assert stored == {"t0_s": float(th.t_s[0]), "t1_s": float(th.t_s[-1]), "rows": len(th)}
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS)), "--out", str(out),
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["flown"] == stored
