"""A run folder is replaced inside itself: the folder, its place and its neighbours stay.

Its inode, mount, symlink, mode and hidden files are kept, its parent is not written, a
swap cut short is marked and refused until a writer replaces it, a full or read-only disk
(monkeypatched, no root needed) is one line naming the user's file, and a recording is
read back before it goes under its name.
"""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, STEP_SCENARIO, copy_pair, write_scenario

from vsim.cli.main import main

BARE = STEP_SCENARIO + "[outputs]\nreport = false\nrecording = false\n"


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def _vsim_entries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if ".vsim-" in p.name
                  or p.name.endswith(".part"))


def test_a_rerun_keeps_the_folder_its_mode_and_never_writes_the_parent(tmp_path, capsys):
    out = tmp_path / "parent" / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    out.chmod(0o2751)  # setgid and a mode of the user's choosing
    ino, parent_mtime = out.stat().st_ino, out.parent.stat().st_mtime_ns
    assert main(["run", str(write_scenario(tmp_path, BARE, "bare.toml")), "--out", str(out)]) == 0
    assert out.stat().st_ino == ino and (out.stat().st_mode & 0o7777) == 0o2751
    assert out.parent.stat().st_mtime_ns == parent_mtime  # nothing made or renamed beside it
    assert sorted(p.name for p in out.iterdir()) == ["history.parquet", "metrics.json"]
    assert _vsim_entries(tmp_path) == []


def test_vsim_report_from_inside_the_folder_leaves_the_shell_in_it(tmp_path, capsys,
                                                                  monkeypatch, flown_pair):
    out, _ = copy_pair(flown_pair, tmp_path)
    monkeypatch.chdir(out)
    assert main(["report", ".", "--no-recording"]) == 0
    assert Path(os.getcwd()).samefile(out) and (Path(".") / "report.html").is_file()
    assert main(["compare", ".", str(out)]) == 0


def test_a_symlinked_out_writes_its_target_and_stays_a_link(tmp_path, capsys):
    real, link = tmp_path / "real4", tmp_path / "link4"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(real)]) == 0
    link.symlink_to(real)
    assert main(["run", str(write_scenario(tmp_path, BARE, "bare.toml")), "--out", str(link)]) == 0
    assert link.is_symlink() and link.resolve() == real
    assert sorted(p.name for p in real.iterdir()) == ["history.parquet", "metrics.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bare.toml", "link4", "real4",
                                                          "step.toml"]


def test_a_glob_character_in_out_leaves_other_folders_alone(tmp_path, capsys):
    other = tmp_path / "a1.vsim-staging-999"  # matched by the pattern a[1].vsim-*-*
    other.mkdir()
    (other / "keep.txt").write_text("not vsim's to delete")
    assert main(["run", str(write_scenario(tmp_path, BARE)), "--out", str(tmp_path / "a[1]")]) == 0
    assert (other / "keep.txt").is_file()


def test_hidden_files_in_a_run_folder_are_allowed_and_kept(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / ".gitkeep").write_text("")
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    (out / ".DS_Store").write_bytes(b"\0finder")
    assert main(["run", str(write_scenario(tmp_path, BARE, "bare.toml")), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [".DS_Store", ".gitkeep", "history.parquet",
                                                     "metrics.json"]


def test_a_swap_cut_short_is_refused_everywhere_until_a_run_replaces_it(tmp_path, capsys,
                                                                       monkeypatch):
    import vsim.core.runfolder

    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    real_rename, calls = os.rename, []

    def dies_midway(src, dst):  # as a vsim killed between two renames of the swap
        calls.append(src)
        if len(calls) == 2:
            raise OSError(errno.EIO, "Input/output error", str(dst))
        real_rename(src, dst)

    monkeypatch.setattr(vsim.core.runfolder.os, "rename", dies_midway)
    assert main(["run", str(write_scenario(tmp_path, BARE, "bare.toml")), "--out", str(out)]) == 1
    monkeypatch.undo()
    capsys.readouterr()
    for argv in (["report", str(out)], ["compare", str(out), str(out)], ["view", str(out)]):
        assert main(argv) == 2, argv
        line = _one_line(capsys)
        assert f"{out}: incomplete" in line and "being replaced" in line, argv
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    assert main(["compare", str(out), str(out)]) == 0
    assert _vsim_entries(tmp_path) == []


def test_vsim_view_refuses_another_runs_recording(tmp_path, capsys, monkeypatch, flown_pair):
    full, bare = copy_pair(flown_pair, tmp_path)
    (bare / "recording.rrd").write_bytes((full / "recording.rrd").read_bytes())
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    capsys.readouterr()
    assert main(["view", str(bare)]) == 2
    assert "not one whole run: recording.rrd" in _one_line(capsys)
    assert main(["view", str(full)]) == 0


def _fail_at_the_write(monkeypatch, code: int) -> None:
    """Every whole-file write fails as a full (ENOSPC) or read-only (EROFS) disk would."""
    import vsim.core.runfolder

    def fails(fd):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(vsim.core.runfolder.os, "fsync", fails)


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS], ids=["full", "read-only"])
def test_a_failing_disk_names_the_users_file_and_leaves_nothing(tmp_path, capsys,
                                                               monkeypatch, code):
    out = tmp_path / "new" / "run"
    _fail_at_the_write(monkeypatch, code)
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 1
    line = _one_line(capsys)
    assert os.strerror(code) in line and line.endswith(f": {out / 'history.parquet'}")
    assert "staging" not in line and "Traceback" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["step.toml"]


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS], ids=["full", "read-only"])
def test_vsim_report_on_a_failing_disk_keeps_the_run(tmp_path, capsys, monkeypatch, code,
                                                      flown_pair):
    out, _ = copy_pair(flown_pair, tmp_path)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    _fail_at_the_write(monkeypatch, code)
    capsys.readouterr()
    assert main(["report", str(out)]) == 1
    line = _one_line(capsys)
    assert os.strerror(code) in line and str(out / "recording.rrd") in line
    assert "staging" not in line
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_a_disk_too_small_is_refused_before_the_flight(tmp_path, capsys, monkeypatch):
    import shutil

    import vsim.core.runfolder
    import vsim.sim.runner

    flown = []
    real_run = vsim.sim.runner.run
    monkeypatch.setattr(vsim.sim.runner, "run",
                        lambda *a, **k: flown.append(1) or real_run(*a, **k))
    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(vsim.core.runfolder.shutil, "disk_usage",
                        lambda p: usage._replace(free=200_000))
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 1
    line = _one_line(capsys)
    assert "No space left on device" in line and line.endswith(f": {out}")
    assert flown == [] and not out.exists()


def test_vsim_report_checks_free_space_first(tmp_path, capsys, monkeypatch, flown_pair):
    import shutil

    import vsim.core.runfolder
    import vsim.outputs.recording

    out, _ = copy_pair(flown_pair, tmp_path)
    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(vsim.core.runfolder.shutil, "disk_usage",
                        lambda p: usage._replace(free=200_000))
    written = []
    monkeypatch.setattr(vsim.outputs.recording, "write_recording",
                        lambda *a, **k: written.append(1))
    capsys.readouterr()
    assert main(["report", str(out)]) == 1
    assert "No space left on device" in _one_line(capsys) and written == []


def test_a_cut_recording_never_goes_under_its_name(tmp_path, capsys, monkeypatch):
    from rerun._memory import MemoryRecording

    import vsim.cli.run

    # the SDK patched in this process: vsim run writes the recording here, not apart
    monkeypatch.setattr(vsim.cli.run, "RECORDING_APART", False)
    real_drain = MemoryRecording.drain_as_bytes
    monkeypatch.setattr(MemoryRecording, "drain_as_bytes",
                        lambda self: real_drain(self)[:-64])  # the stream's end lost
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 1
    line = _one_line(capsys)
    assert "did not read back whole" in line and line.endswith(f": {out / 'recording.rrd'}")
    assert not out.exists()


def test_a_flush_that_fails_is_one_line_naming_the_recording(tmp_path, capsys, monkeypatch):
    import rerun as rr

    def times_out(self, *, timeout_sec=0.0):
        raise RuntimeError("flush timed out")

    import vsim.cli.run

    monkeypatch.setattr(vsim.cli.run, "RECORDING_APART", False)  # the SDK patched here
    monkeypatch.setattr(rr.RecordingStream, "flush", times_out)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 1
    line = _one_line(capsys)
    assert "flush timed out" in line and line.endswith(f": {out / 'recording.rrd'}")


def test_the_sdks_memory_sink_warning_is_silenced():
    code = ("import vsim.outputs.recording, rerun as rr\n"
            "rec = rr.RecordingStream('x', send_properties=False)\n"
            "m = rec.memory_recording()\n"
            "rec.log('a', rr.Scalars(1.0)); rec.flush(timeout_sec=5)\n"
            "del m; rec.disconnect(); del rec\n")
    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    env["PYTHONPATH"] = str(ROOT)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert b"Dropping data" not in done.stderr, done.stderr


def test_the_users_rust_log_is_kept():
    from vsim.outputs.recording import SDK_LOG_FILTER, _quiet_sdk_log

    env = {"RUST_LOG": "debug"}
    _quiet_sdk_log(env)
    assert env["RUST_LOG"] == f"debug,{SDK_LOG_FILTER}"


def test_a_stop_after_the_outputs_were_written_loses_nothing(tmp_path, capsys, monkeypatch):
    import vsim.outputs.write

    real = vsim.outputs.write.write_outputs

    def then_ctrl_c(*args, **kwargs):
        real(*args, **kwargs)
        raise KeyboardInterrupt  # metrics.json is on disk: nothing is missing

    monkeypatch.setattr(vsim.outputs.write, "write_outputs", then_ctrl_c)
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is True and "missing_outputs" not in doc
    assert main(["compare", str(out), str(out)]) == 0
