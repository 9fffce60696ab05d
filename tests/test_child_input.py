"""The recording child's input: read as it comes, while the child still imports
(vsim/outputs/recording_child.py's Inbox), through a widened pipe, without pandas, and
what the child does when its input cannot be read.

A ``vsim run`` child that is still importing rerun and matplotlib when a short run's
flight ends must not make the parent wait on a full pipe: its reader thread takes the
bytes though the child's main thread never asks for them yet.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from vsim.outputs import recording_child
from vsim.outputs.recording_child import PIPE_BYTES, Inbox, Message


def _write_in_thread(fd: int, messages: list[Message]) -> threading.Thread:
    def write() -> None:
        with os.fdopen(fd, "wb") as stream:
            for m in messages:
                m.write_to(stream)

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    return writer


def test_the_inbox_drains_the_pipe_before_anything_is_taken():
    """Two messages of 4 MB each (64 times the default pipe) are written whole while the
    taker takes nothing; then taken in order, the same columns, and the input's end is
    None from then on."""
    r, w = os.pipe()
    columns = [np.arange(500_000, dtype=float) * k for k in (1.0, -2.0)]
    writer = _write_in_thread(w, [Message({"k": k, "x": x}) for k, x in enumerate(columns)])
    inbox = Inbox(os.fdopen(r, "rb"))
    writer.join(timeout=60)
    assert not writer.is_alive(), "the writer waits on a full pipe: nothing drained it"
    for k, x in enumerate(columns):
        got = inbox.next()
        assert got["k"] == k and np.array_equal(got["x"], x)
    assert inbox.within(5.0)  # the end has come: within says so, next takes it
    assert inbox.next() is None and inbox.next() is None


def test_within_waits_for_a_message_and_keeps_it_next():
    """Nothing within the timeout: False; a message then: True, and next() gives it."""
    r, w = os.pipe()
    inbox = Inbox(os.fdopen(r, "rb"))
    assert not inbox.within(0.05)
    writer = _write_in_thread(w, [Message("run")])
    assert inbox.within(30.0)
    writer.join(timeout=30)
    assert inbox.next() == "run"
    assert inbox.next() is None  # the writer closed its end


def test_a_message_cut_off_midway_ends_the_input():
    """The parent gone halfway through a run: the rest never comes; no error, the end."""
    r, w = os.pipe()
    m = Message({"x": np.ones(10_000)})
    head = b"".join(n.to_bytes(8, "little") for n in (len(m.data), 1, 80_000))
    with os.fdopen(w, "wb") as stream:  # the head, the pickle, 100 of the 80,000 bytes
        stream.write(head + m.data + b"\0" * 100)
    inbox = Inbox(os.fdopen(r, "rb"))
    assert inbox.next() is None


def _pipe_max_bytes() -> int:
    try:
        return int(Path("/proc/sys/fs/pipe-max-size").read_text())
    except (OSError, ValueError):
        return 0


@pytest.mark.skipif(_pipe_max_bytes() < PIPE_BYTES,
                    reason="no F_SETPIPE_SZ here, or pipes capped under 1 MiB")
def test_the_childs_input_pipe_is_widened():
    """A pipe :func:`_widen` is given holds PIPE_BYTES (1 MiB), not the 64 KiB default;
    the child's input is one (the platform's cap allowing)."""
    import fcntl

    r, w = os.pipe()
    with os.fdopen(r, "rb"), os.fdopen(w, "wb") as ws:
        recording_child._widen(ws)
        assert fcntl.fcntl(ws.fileno(), fcntl.F_GETPIPE_SZ) == PIPE_BYTES
    proc = recording_child._Process()
    try:
        assert fcntl.fcntl(proc.proc.stdin.fileno(), fcntl.F_GETPIPE_SZ) == PIPE_BYTES
    finally:
        proc.discard()


def test_an_unreadable_message_is_the_childs_error_not_a_crash(tmp_path):
    """A message that is no pickle: the child prints its error and exits 1 (it used to
    abort at its shutdown, the reader thread holding its input's lock), and the parent
    names the error."""
    proc = recording_child._Process()
    try:
        bad = b"not a pickle"
        proc.proc.stdin.write(len(bad).to_bytes(8, "little") + (0).to_bytes(8, "little")
                              + bad)
        proc.proc.stdin.flush()
        with pytest.raises(OSError, match=r"\(exit 1\): .*UnpicklingError"):
            proc.receive(tmp_path / "recording.rrd")
    finally:
        proc.discard()


def test_a_reader_error_is_raised_where_the_message_is_taken():
    """The input breaking under the reader thread is not a quiet end: next() raises it."""

    class Broken:
        def read(self, n: int) -> bytes:
            raise OSError("the input went away")

    inbox = Inbox(Broken())
    with pytest.raises(OSError, match="the input went away"):
        inbox.next()
    assert inbox.next() is None


_NO_PANDAS = """\
import sys
from vsim.core.lean_imports import _Hidden
from vsim.outputs.recording_child import _warm_up
_warm_up(True{hide})
import numpy as np, pyarrow as pa
assert pa.array(np.arange(3.0)).to_pylist() == [0.0, 1.0, 2.0]
print("pandas" in sys.modules, any(isinstance(f, _Hidden) for f in sys.meta_path))
try:
    import pandas
except ModuleNotFoundError:
    print("hidden")
"""


@pytest.mark.parametrize("hidden", [True, False], ids=["hidden", "not hidden"])
def test_the_warm_up_hides_pandas_only_when_asked(hidden):
    """Asked (the child's main asks), the warm-up and pyarrow's first arrays leave pandas
    unimported, and an import of it fails as if it were not installed; not asked (a test
    that warms up in its own process), it hides nothing and pyarrow imports pandas."""
    if not hidden:
        pytest.importorskip("pandas")  # installed (the test extra): pyarrow then imports it
    code = _NO_PANDAS.format(hide=", without_pandas=True" if hidden else "")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.split("\n")
    assert lines[0] == ("False True" if hidden else "True False")
    assert (lines[1] == "hidden") == hidden


def test_the_childs_main_asks_its_warm_up_to_hide_pandas():
    """``python -m vsim.outputs.recording_child``'s main warms up without pandas (its
    warm-up stubbed here, its input empty: it then exits 0)."""
    code = (
        "import vsim.outputs.recording_child as rc\n"
        "rc._warm_up = lambda figures, without_pandas=False: print(without_pandas)\n"
        "raise SystemExit(rc.main())\n"
    )
    done = subprocess.run([sys.executable, "-c", code], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip().splitlines()[-1:] == ["True"]  # its stdout is the answers'
