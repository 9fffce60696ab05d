"""A run folder never lies: one run, whole or marked incomplete, never parts of two.

What each test guards against: a reused ``--out`` keeping an earlier run's report beside
the new history, a second vsim writing into a folder being written, a full disk hanging
or leaving cut files, a Ctrl-C while writing leaving no metrics, a rejected input leaving
an empty folder, a read-only folder called bad input.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT, STEP_SCENARIO, copy_pair, write_scenario

from vsim.cli.main import main

NO_OUTPUTS = STEP_SCENARIO + "[outputs]\nreport = false\nrecording = false\n"


def _leftovers(parent: Path) -> list[str]:
    """Staging, old, lock and .part entries under ``parent``: a run leaves none."""
    return sorted(p.name for p in parent.rglob("*") if ".vsim-" in p.name
                  or p.name.endswith(".part"))


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_reused_out_holds_only_the_new_run(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    assert (out / "report.html").exists() and (out / "recording.rrd").exists()
    capsys.readouterr()
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS, "bare.toml")), "--out",
                 str(out)]) == 0
    printed = capsys.readouterr().out
    # the earlier run's report and recording are gone, not listed as this run's own
    assert sorted(p.name for p in out.iterdir()) == ["history.parquet", "metrics.json"]
    assert "report.html" not in printed and "recording.rrd" not in printed
    assert _leftovers(tmp_path) == []


def test_metrics_json_lists_every_file_with_its_size_and_sha256(tmp_path, flown_pair):
    out, _ = copy_pair(flown_pair, tmp_path)
    files = json.loads((out / "metrics.json").read_text())["files"]
    on_disk = sorted(p.name for p in out.iterdir() if p.name != "metrics.json")
    assert sorted(files) == on_disk == ["history.parquet", "recording.rrd", "report.html"]
    for name, entry in files.items():
        data = (out / name).read_bytes()
        assert entry == {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}


@pytest.mark.parametrize("damage", ["extra report", "missing history", "changed history"])
def test_report_and_compare_refuse_a_folder_that_is_not_its_manifest(tmp_path, capsys, damage,
                                                                     flown_pair):
    full, bare = copy_pair(flown_pair, tmp_path)
    if damage == "extra report":  # another run's report beside this run's history
        shutil.copy(full / "report.html", bare / "report.html")
    elif damage == "missing history":
        (bare / "history.parquet").rename(tmp_path / "away.npz")
        shutil.copy(full / "history.parquet", tmp_path / "spare.npz")
    else:
        shutil.copy(full / "history.parquet", bare / "history.parquet")
    capsys.readouterr()
    assert main(["compare", str(full), str(bare)]) == 2
    line = _one_line(capsys)
    assert str(bare) in line and "not one whole run" in line
    if damage == "extra report":  # the advice works: report rewrites it from the history
        assert f"vsim report {bare} rewrites it" in line
        assert main(["report", str(bare)]) == 0
        assert main(["compare", str(full), str(bare)]) == 0
    elif damage == "changed history":  # the history is not this run's: no report can fix it
        assert "run the scenario again" in line and "vsim report" not in line
        before = {p.name: p.read_bytes() for p in bare.iterdir()}
        assert main(["report", str(bare)]) == 2
        line = _one_line(capsys)
        assert "not one whole run" in line and "run the scenario again" in line
        assert {p.name: p.read_bytes() for p in bare.iterdir()} == before


def test_vsim_report_that_fails_midway_keeps_the_old_run_whole(tmp_path, capsys, monkeypatch,
                                                               flown_pair):
    import errno

    import vsim.outputs.report

    out, _ = copy_pair(flown_pair, tmp_path)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(out / "report.html"))

    monkeypatch.setattr(vsim.outputs.report, "build_report", full_disk)
    capsys.readouterr()
    assert main(["report", str(out)]) == 1  # after the recording was rewritten
    assert "No space left on device" in _one_line(capsys)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _leftovers(tmp_path) == []
    monkeypatch.undo()
    assert main(["report", str(out)]) == 0
    assert main(["compare", str(out), str(out)]) == 0  # its fresh manifest matches


def test_a_second_vsim_into_a_folder_being_written_is_refused_before_it_flies(
        tmp_path, capsys, monkeypatch):
    import vsim.sim.runner
    from vsim.core.runfolder import staged

    out = tmp_path / "run"
    flown = []
    real_run = vsim.sim.runner.run
    monkeypatch.setattr(vsim.sim.runner, "run",
                        lambda *a, **k: flown.append(1) or real_run(*a, **k))
    with staged(out):  # another vsim holding the folder (flock: per open file, so in-process)
        assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 2
    line = _one_line(capsys)
    assert f"{out}: is being written by another vsim process (pid {os.getpid()})" in line
    assert flown == [] and not out.exists()
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0  # free again


def _tmpfs(where: Path, size: str) -> Path:
    where.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                          capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({done.stderr.decode().strip()})")
    return where


def _unmount(disk: Path) -> None:
    """Take ``disk`` away so that pytest can delete its folder later.

    A plain ``umount`` can meet a busy disk (a process of the run still holding a file
    there), and a disk left mounted read-only made every later session's clean-up of
    /tmp/pytest-of-<user> warn that it could not remove it: then detach it lazily (gone
    from the tree now, freed when its last user lets go). A disk still mounted fails the
    teardown: pytest could not remove its folder.
    """
    for cmd in (["umount", str(disk)], ["umount", "-l", str(disk)]):
        if subprocess.run(cmd, capture_output=True).returncode == 0:
            break
    assert not os.path.ismount(disk), f"{disk} is still mounted"


@pytest.fixture
def small_disk(tmp_path):
    disk = _tmpfs(tmp_path / "disk", "200k")
    yield disk
    _unmount(disk)


@pytest.mark.parametrize("checked", [True, False], ids=["free-space check", "writes fail"])
def test_a_full_disk_is_one_line_exit_1_and_leaves_nothing(small_disk, capsys, monkeypatch,
                                                           checked):
    four_s = STEP_SCENARIO.replace("duration_s = 1.0", "duration_s = 4.0")
    scen = write_scenario(small_disk.parent, four_s)
    if not checked:  # past the estimate: the writes themselves meet the full disk
        import vsim.core.runfolder

        monkeypatch.setattr(vsim.core.runfolder, "ensure_free_space", lambda folder, need: None)
    out = small_disk / "run"
    t0 = time.monotonic()
    assert main(["run", str(scen), "--out", str(out)]) == 1
    assert time.monotonic() - t0 < 60  # no hang in the SDK's flush
    line = _one_line(capsys)
    assert "No space left on device" in line and str(small_disk) in line
    assert list(small_disk.iterdir()) == []  # no folder, no .part, no cut recording


def test_a_run_folder_that_is_a_mount_point_is_written_and_rewritten(tmp_path, capsys):
    disk = _tmpfs(tmp_path / "mnt2", "16m")  # docker run -v host:/out: --out /out
    try:
        for text in (STEP_SCENARIO, NO_OUTPUTS):
            assert main(["run", str(write_scenario(tmp_path, text)), "--out", str(disk)]) == 0
        assert os.path.ismount(disk)
        assert sorted(p.name for p in disk.iterdir()) == ["history.parquet", "metrics.json"]
        assert main(["report", str(disk)]) == 0
    finally:
        _unmount(disk)


@pytest.fixture
def read_only_disk(tmp_path):
    disk = _tmpfs(tmp_path / "ro", "4m")
    yield disk
    _unmount(disk)


def _remount_ro(disk: Path) -> None:
    done = subprocess.run(["mount", "-o", "remount,ro", str(disk)], capture_output=True)
    if done.returncode != 0:
        pytest.skip("cannot remount read-only")


def test_a_read_only_out_is_the_machines_error_exit_1(tmp_path, read_only_disk, capsys):
    _remount_ro(read_only_disk)
    out = read_only_disk / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 1
    line = _one_line(capsys)
    assert str(read_only_disk) in line and "Traceback" not in line


def test_vsim_report_on_a_read_only_run_folder_is_one_line_exit_1(tmp_path, read_only_disk,
                                                                   capsys):
    out = read_only_disk / "run"
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS)), "--out", str(out)]) == 0
    _remount_ro(read_only_disk)
    capsys.readouterr()
    assert main(["report", str(out)]) == 1
    assert str(read_only_disk) in _one_line(capsys)


@pytest.mark.parametrize("how", ["frame_hz", "aircraft", "lat.law", "condition", "untrimmable"])
def test_a_rejected_input_leaves_no_folder(tmp_path, capsys, how):
    scen = (ROOT / "scenarios" / "ils_standard.toml").read_text()
    args: list[str] = []
    if how == "frame_hz":
        args = ["--frame-hz", "7"]
    elif how == "aircraft":
        args = ["--aircraft", "NOPE"]
    elif how == "lat.law":
        scen = scen.replace("[lat]", '[lat]\nlaw = "nope"', 1)
    elif how == "condition":
        scen = scen.replace("[host]", "[condition]\nvt_fps = 5.0\n[host]", 1)
    else:  # 100 ft/s is far below the B-26's stall: the trim fails inside the run
        scen = scen.replace('end = "touchdown"\n', 'end = "touchdown"\nvt_ref_fps = 100.0\n')
    path = write_scenario(tmp_path, scen, "bad.toml")
    out = tmp_path / "new" / "run"
    assert main(["run", str(path), "--out", str(out), "--duration", "2", *args]) == 2
    _one_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]  # not even new/


@pytest.mark.parametrize("apart", [False, True], ids=["recording_here", "recording_apart"])
def test_ctrl_c_while_the_outputs_are_written_marks_the_run_and_names_what_is_missing(
        tmp_path, capsys, monkeypatch, apart):
    import vsim.cli.run
    import vsim.outputs.report

    def ctrl_c(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(vsim.outputs.report, "build_report", ctrl_c)
    monkeypatch.setattr(vsim.cli.run, "RECORDING_APART", apart)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 130
    line = _one_line(capsys)
    assert str(out) in line and "report.html" in line and "metrics" in line
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is False and doc["metrics"]["complete"] is False
    assert "report.html" in doc["missing_outputs"]
    if apart:  # the child is ended with the stop: its recording is whole, or named missing
        assert "recording.rrd" in [*doc["files"], *doc["missing_outputs"]]
        assert ("recording.rrd" in doc["files"]) == (out / "recording.rrd").exists()
        doc["files"] = [f for f in doc["files"] if f != "recording.rrd"]
        assert sorted(doc["files"]) == ["history.parquet"]
    else:  # written before the report: kept
        assert sorted(doc["files"]) == ["history.parquet", "recording.rrd"]
    assert not (out / "report.html").exists() and _leftovers(tmp_path) == []
    monkeypatch.undo()
    capsys.readouterr()
    assert main(["report", str(out)]) == 0  # what was missing, written from the history


def test_ctrl_c_before_the_history_was_written_still_keeps_the_flight(
        tmp_path, capsys, monkeypatch):
    """The history is written once the recording's child has the run (it is no longer the
    first file): a stop that comes before it, as the verdicts are taken, still leaves
    the flight in the folder, and ``vsim report`` writes the rest from it."""
    import vsim.outputs.write

    def ctrl_c(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(vsim.outputs.write, "_metrics_and_verdicts", ctrl_c)
    _stopped_with_the_flight_alone(tmp_path, capsys, monkeypatch)


def _stopped_with_the_flight_alone(tmp_path, capsys, monkeypatch) -> None:
    """``vsim run`` stopped (exit 130) before any output but the history: the folder
    holds the flight and a metrics.json naming what is missing, and ``vsim report``
    writes the rest from it (the test's stop undone)."""
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 130
    line = _one_line(capsys)
    assert str(out) in line and "metrics" in line
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is False and sorted(doc["files"]) == ["history.parquet"]
    assert {"recording.rrd", "report.html"} <= set(doc["missing_outputs"])
    assert _leftovers(tmp_path) == []
    monkeypatch.undo()
    capsys.readouterr()
    assert main(["report", str(out)]) == 0
    assert (out / "report.html").exists() and (out / "recording.rrd").exists()


@pytest.mark.parametrize(("sig", "code"), [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_stop_as_the_flown_rows_become_the_history_keeps_the_flight(
        tmp_path, capsys, monkeypatch, sig, code):
    """Ctrl-C (or SIGTERM) in the 10-20 ms after the loop's end, while its rows become
    the history: held, the flight kept whole and marked stopped on its last frame, and
    the exit status the signal's."""
    import signal

    import vsim.sim.runner
    from vsim.core.history import TimeHistory

    real, sent = vsim.sim.runner._history, []

    def stopped(*args, **kwargs):
        if not sent:
            sent.append(signal.raise_signal(getattr(signal, sig)))
        return real(*args, **kwargs)

    monkeypatch.setattr(vsim.sim.runner, "_history", stopped)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out),
                 "--duration", "4"]) == code
    assert _one_line(capsys).endswith(f"what was flown is in {out} (incomplete)")
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is False
    th = TimeHistory.load(out)
    assert th.t_s[-1] == pytest.approx(4.0) and th.failure.startswith("interrupted at t = 4.0")
    assert [e.kind for e in th.events].count("failure") == 1 and _leftovers(tmp_path) == []


def test_a_sigterm_after_a_ctrl_c_held_as_the_history_is_made_is_exit_143(
        tmp_path, capsys, monkeypatch):
    """Ctrl-C and then SIGTERM (a supervisor's) while the flown rows become the history:
    both reach vsim's handler, which notes the SIGTERM, so the exit status is 143 as for
    a SIGTERM at any other moment of the run (the second one was dropped: 130)."""
    import signal

    import vsim.sim.runner

    real, sent = vsim.sim.runner._history, []

    def stopped(*args, **kwargs):
        if not sent:
            sent.append(signal.raise_signal(signal.SIGINT))
            signal.raise_signal(signal.SIGTERM)
        return real(*args, **kwargs)

    monkeypatch.setattr(vsim.sim.runner, "_history", stopped)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out),
                 "--duration", "2"]) == 143
    assert _one_line(capsys).endswith(f"what was flown is in {out} (incomplete)")


def test_a_stop_the_process_ignores_is_not_held_as_the_rows_become_the_history(
        tmp_path, monkeypatch):
    """A process that ignores Ctrl-C (a script's job started with ``&``: SIGINT is
    SIG_IGN) flies on through one, as it does in the loop: the hold over the history's
    assembly takes no signal the process would not have stopped for."""
    import signal

    th, sent = _flown_with_a_signal_as_its_history_is_made(
        tmp_path, monkeypatch, signal.SIGINT, signal.SIG_IGN)
    assert sent and th.complete and th.failure is None
    assert "failure" not in [e.kind for e in th.events]


def test_a_signal_a_handler_only_notes_does_not_stop_the_run_as_its_history_is_made(
        tmp_path, monkeypatch):
    """A SIGTERM handler that notes the signal and lets the run finish (a batch script's
    "stop after this run"): held over the history's assembly, the signal reaches it once
    and the run ends as flown, as one in the loop does, not stopped on its last frame."""
    import signal

    noted: list[int] = []
    th, sent = _flown_with_a_signal_as_its_history_is_made(
        tmp_path, monkeypatch, signal.SIGTERM, lambda n, _f: noted.append(n))
    assert sent and noted == [signal.SIGTERM] and th.complete and th.failure is None


def _flown_with_a_signal_as_its_history_is_made(tmp_path, monkeypatch, signum: int,
                                                handler: object) -> tuple[object, bool]:
    """A 2-s run whose process has ``handler`` for ``signum`` and is sent ``signum`` once
    as the loop's rows become its history: its history, and whether it was sent. A
    RunInterrupted (a KeyboardInterrupt: pytest's own stop) fails the test."""
    import signal

    import vsim.sim.runner
    from vsim.sim.scenario import load_scenario

    real, sent = vsim.sim.runner._history, []

    def signalled(*args, **kwargs):
        if not sent:
            sent.append(signal.raise_signal(signum))
        return real(*args, **kwargs)

    monkeypatch.setattr(vsim.sim.runner, "_history", signalled)
    previous = signal.signal(signum, handler)
    try:
        th = vsim.sim.runner.run(load_scenario(write_scenario(tmp_path), duration_s=2.0))
    except vsim.sim.runner.RunInterrupted as stop:
        pytest.fail(f"signal {signum} stopped the run: {stop}")
    finally:
        signal.signal(signum, previous)
    return th, bool(sent)


def test_a_stop_as_the_history_is_narrowed_keeps_the_flight(tmp_path, capsys, monkeypatch):
    """Ctrl-C before the outputs' first file, as the history is rounded to what the file
    keeps: the flight is written and the run marked, as a stop among the outputs is."""
    from vsim.core.history import TimeHistory

    real, stops = TimeHistory.as_stored, []

    def ctrl_c(self, *args, **kwargs):
        if not stops:
            stops.append(1)
            raise KeyboardInterrupt
        return real(self, *args, **kwargs)

    monkeypatch.setattr(TimeHistory, "as_stored", ctrl_c)
    _stopped_with_the_flight_alone(tmp_path, capsys, monkeypatch)


def test_the_recording_time_written_here_is_the_recordings_not_the_historys(
        tmp_path, monkeypatch):
    """With the recording written in this process (a live view's run), the history is
    saved first; metrics.json's recording time starts after it."""
    import vsim.cli.run
    from vsim.core.history import TimeHistory

    real = TimeHistory.save

    def slow_save(self, path):
        time.sleep(1.5)
        return real(self, path)

    monkeypatch.setattr(TimeHistory, "save", slow_save)
    monkeypatch.setattr(vsim.cli.run, "RECORDING_APART", False)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    cost = json.loads((out / "metrics.json").read_text())["output_cost_s"]
    assert 0.0 < cost["recording_s"] < 1.5


@pytest.mark.parametrize("apart", [False, True], ids=["recording_here", "recording_apart"])
def test_the_history_is_written_while_the_recordings_child_records(tmp_path, monkeypatch,
                                                                   apart):
    """The child's recording and figures end a run's critical path: the child is sent the
    run before this process spends its time writing the history file (with the
    recording written here, the history still comes first)."""
    import vsim.cli.run
    import vsim.outputs.recording
    import vsim.outputs.recording_child
    from vsim.core.history import TimeHistory

    order: list[str] = []

    def spy(name, real):
        def call(*args, **kwargs):
            order.append(name)
            return real(*args, **kwargs)
        return call

    monkeypatch.setattr(TimeHistory, "save", spy("history", TimeHistory.save))
    child = vsim.outputs.recording_child.RecordingChild
    monkeypatch.setattr(child, "__init__", spy("child", child.__init__))
    monkeypatch.setattr(vsim.outputs.recording, "write_recording",
                        spy("recording", vsim.outputs.recording.write_recording))
    monkeypatch.setattr(vsim.cli.run, "RECORDING_APART", apart)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    assert order == (["child", "history"] if apart else ["history", "recording"])
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is True
    assert {"history.parquet", "recording.rrd", "report.html"} <= set(doc["files"])


@pytest.mark.slow  # a `vsim run` process, 4.5 s; Ctrl-C's path is test_interrupt's
def test_sigterm_stops_a_run_like_ctrl_c_and_exits_143(tmp_path):
    scen = (ROOT / "scenarios" / "ils_standard.toml")
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    # the process sends itself SIGTERM in mid-flight (its 150th read of the host): where
    # the stop lands does not hang on the machine's speed
    code = (
        "import os, signal, sys\n"
        "from vsim.host.jsbsim_host import Host\n"
        "real, n = Host.read, [0]\n"
        "def read(self):\n"
        "    n[0] += 1\n"
        "    if n[0] == 150:\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "    return real(self)\n"
        "Host.read = read\n"
        "from vsim.cli.main import main\n"
        "sys.exit(main())\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, "run", str(scen), "--out", str(out),
                             "--duration", "120"], env=env, stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL)
    try:
        rc = proc.wait(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    err = proc.stderr.read().decode()
    assert rc == 143, err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert err.strip().splitlines()[-1].endswith(f"what was flown is in {out} (incomplete)")
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is False and _leftovers(tmp_path) == []


def _as_old_npz(folder: Path) -> None:
    """Turn a run folder into one an older vsim wrote: history.npz (s0 ...), no manifest."""
    import numpy as np

    from vsim.core.history import TimeHistory

    th = TimeHistory.load(folder)
    header = {"names": th.names, "events": [[e.t_s, e.kind, e.message] for e in th.events],
              "meta": th.meta.to_json_dict(), "complete": th.complete, "failure": th.failure}
    np.savez(folder / "history.npz", t_s=th.t_s,
             header=np.frombuffer(json.dumps(header, default=str).encode(), np.uint8),
             **{f"s{i}": v for i, v in enumerate(th.signals.values())})
    for name in ("history.parquet", "metrics.json"):
        (folder / name).unlink()


def test_report_rebuilds_an_old_npz_folder_and_keeps_its_history(tmp_path, capsys):
    out = tmp_path / "old"
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS, "bare.toml")), "--out",
                 str(out)]) == 0
    first = json.loads((out / "metrics.json").read_text())["metrics"]
    _as_old_npz(out)
    assert main(["report", str(out), "--no-recording"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["history.npz", "metrics.json",
                                                     "report.html"]
    doc = json.loads((out / "metrics.json").read_text())
    assert sorted(doc["files"]) == ["history.npz", "report.html"]  # the manifest checks it
    assert doc["metrics"]["theta_error_max_deg"] == first["theta_error_max_deg"]
    capsys.readouterr()
    assert main(["run", str(write_scenario(tmp_path, NO_OUTPUTS, "bare.toml")), "--out",
                 str(out)]) == 0  # a new run replaces the old one whole: no npz beside it
    assert sorted(p.name for p in out.iterdir()) == ["history.parquet", "metrics.json"]


def test_a_stop_held_over_a_step_that_fails_is_still_passed_on():
    """Ctrl-C held over a commit whose step then fails (a rename refused): the stop is
    still the user's, raised with the failure as its context, not lost with the step."""
    import signal

    from vsim.core.runfolder import signals_deferred

    # Python's own Ctrl-C handler: a process started in the background by a shell
    # script (a CI job under `&`) inherits SIGINT ignored, which the hold leaves alone
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt) as stop:
            with signals_deferred():
                signal.raise_signal(signal.SIGINT)
                raise OSError("the rename was refused")
    finally:
        signal.signal(signal.SIGINT, previous)
    assert isinstance(stop.value.__context__, OSError)


def test_a_second_stop_as_a_cut_run_is_marked_still_names_its_folder(
        tmp_path, capsys, monkeypatch):
    """Ctrl-C before the outputs, then a second one while the cut run is marked: held
    over the marking, it stops nothing more, and the line still says where the flight
    is (it said only "interrupted", the folder written all the same)."""
    import signal

    import vsim.outputs.run_folder
    from vsim.core.history import TimeHistory

    real_stored, real_mark, stops = TimeHistory.as_stored, vsim.outputs.run_folder._mark_cut, []

    def ctrl_c(self, *args, **kwargs):
        if not stops:
            stops.append(1)
            raise KeyboardInterrupt
        return real_stored(self, *args, **kwargs)

    def again(*args, **kwargs):
        signal.raise_signal(signal.SIGINT)
        return real_mark(*args, **kwargs)

    monkeypatch.setattr(TimeHistory, "as_stored", ctrl_c)
    monkeypatch.setattr(vsim.outputs.run_folder, "_mark_cut", again)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 130
    assert f"what was flown is in {out} (incomplete: missing" in _one_line(capsys)
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is False and sorted(doc["files"]) == ["history.parquet"]
    assert _leftovers(tmp_path) == []


def test_a_hold_leaves_an_ignored_signal_ignored():
    """signals_held lists only signals the process would have acted on: under SIG_IGN
    its handler is not put in, so a caller that reads the list (runner.run did) never
    takes an ignored Ctrl-C for a stop."""
    import signal

    from vsim.core.runfolder import signals_held

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with signals_held() as caught:
            held_from = signal.getsignal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)
        after = signal.getsignal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert caught == [] and held_from is signal.SIG_IGN and after is signal.SIG_IGN
