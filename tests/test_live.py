"""Live viewing (vsim run --spawn / --connect): the sink set-up, without a viewer.

Nothing listens at the address the run streams to, or what listens hangs up at once: the
run must neither hang nor fail, its folder is written as without a viewer, and the feed
saw the rows as they flew.
"""

import socket
import threading
from collections.abc import Iterator

import numpy as np
import pytest
from conftest import SCENARIOS

from vsim.core.history import TimeHistory

pytest.importorskip("rerun")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def viewer_port(request) -> Iterator[int]:
    """A port where no viewer answers: nothing listens (``absent``), a listener closes each
    connection as it comes (``hangs up``), or keeps it and never answers (``holds``: a
    stopped Viewer, a port something else owns)."""
    if request.param == "absent":
        yield _free_port()
        return
    srv = socket.create_server(("127.0.0.1", 0))
    # accept() times out (s) so that the thread sees the test's end: closing the socket
    # does not wake an accept() that waits on Linux
    srv.settimeout(0.05)
    done = threading.Event()
    held = []

    def answer_none() -> None:
        while not done.is_set():
            try:
                conn, _ = srv.accept()
            except TimeoutError:
                continue
            if request.param == "holds":
                held.append(conn)
            else:
                conn.close()

    thread = threading.Thread(target=answer_none, daemon=True)
    thread.start()
    yield srv.getsockname()[1]
    done.set()
    thread.join(timeout=5.0)
    for conn in held:
        conn.close()
    srv.close()


def _fly_live(tmp_path, port: int):
    """A 3-s run streamed to ``port``, fed every 0.5 s: (LiveView, the feeds' times)."""
    from vsim.outputs.live import LiveView
    from vsim.outputs.run_folder import run_scenario_to_dir

    live = LiveView(url=f"rerun+http://127.0.0.1:{port}/proxy", rate_hz=10.0, every_s=0.5)
    fed = []
    rows = live.rows
    live.rows = lambda t_s, signals: (fed.append(t_s.copy()), rows(t_s, signals))
    metrics = run_scenario_to_dir(SCENARIOS / "long_step_case5.toml", tmp_path / "run",
                                  {"duration_s": 3.0, "report": False}, live=live)
    assert metrics["complete"]
    assert (tmp_path / "run" / "recording.rrd").stat().st_size > 0
    assert live.rec is None  # closed
    return live, fed


# "holds" in the slow lane: it waits out the last flush and the close (5 s)
@pytest.mark.parametrize(
    "viewer_port", ["hangs up", pytest.param("holds", marks=pytest.mark.slow)], indirect=True)
def test_run_streams_to_a_viewer_that_never_answers_without_hanging(tmp_path, viewer_port):
    import time

    from vsim.outputs import live as live_module

    finish = live_module.LiveView.finish
    took = []

    def timed(self, *args, **kwargs):
        t0 = time.perf_counter()
        finish(self, *args, **kwargs)
        took.append(time.perf_counter() - t0)

    live_module.LiveView.finish = timed
    try:
        live, fed = _fly_live(tmp_path, viewer_port)
    finally:
        live_module.LiveView.finish = finish
    # fed every 0.5 s of flight (60 rows at 120 Hz) while flying, in order, none twice
    t = np.concatenate(fed)
    assert len(fed) >= 5 and np.all(np.diff(t) > 0) and t[0] == 0.0
    assert all(len(block) == 60 for block in fed[1:])
    # every 12th row at 10 Hz from a 120 Hz log
    assert live.rows_sent == len(np.arange(0, len(t), 12))
    th = TimeHistory.load(tmp_path / "run")
    assert live.t_sent_s <= th.t_s[-1]
    # the SDK's close waits without end on a peer that holds the connection: bounded
    bound_s = live_module.FLUSH_TIMEOUT_S + live_module.CLOSE_TIMEOUT_S
    assert took[0] < bound_s + 2.0, took


@pytest.mark.parametrize("viewer_port", ["absent"], indirect=True)
def test_an_absent_viewer_is_given_up_before_the_flight(tmp_path, viewer_port, capsys):
    live, fed = _fly_live(tmp_path, viewer_port)
    assert live.rows_sent == 0 and len(fed) >= 5  # the feeds come, nothing is sent
    err = capsys.readouterr().err.splitlines()
    assert err == [f"vsim run: no Rerun Viewer listens at 127.0.0.1:{viewer_port} "
                   "(Connection refused); recording.rrd is still written"], err


def test_the_probe_says_nothing_listens_only_where_it_knows():
    from vsim.outputs.live import listening

    port = _free_port()
    said = listening(f"rerun+http://127.0.0.1:{port}/proxy")
    assert said is not None and f"127.0.0.1:{port}" in said and "Connection refused" in said
    with socket.create_server(("127.0.0.1", 0)) as srv:
        assert listening(f"rerun+http://127.0.0.1:{srv.getsockname()[1]}/proxy") is None
    # no port named: the SDK's default for the scheme (https: 443?) is not guessed
    assert listening("rerun+https://viewer.example/proxy") is None


def test_the_sdk_log_is_off_for_its_import_only():
    """RUST_LOG=off while rerun loads (its Rust log reads it then), unset after: a spawned
    Viewer or any other child gets the user's environment."""
    import os
    import subprocess
    import sys

    from conftest import ROOT

    code = ("import os, sys\nfrom vsim.outputs.live import import_rerun_quietly\n"
            "import_rerun_quietly()\nprint('rerun' in sys.modules, os.environ.get('RUST_LOG'))")
    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, env=env, check=True, timeout=120)
    assert out.stdout.split() == ["True", "None"], out


def _cli_run(out, *extra: str) -> tuple[float, str]:
    """``python -m vsim -q run`` of a 3-s step in a new interpreter: (wall s, stderr)."""
    import os
    import subprocess
    import sys
    import time

    from conftest import ROOT

    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "vsim", "-q", "run", str(SCENARIOS / "long_step_case5.toml"),
         "--out", str(out), "--duration", "3", "--json", *extra],
        capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    return time.perf_counter() - t0, done.stderr


@pytest.mark.slow
@pytest.mark.parametrize("viewer_port", ["absent", "hangs up"], indirect=True)
def test_cli_connect_without_a_viewer_costs_one_line_and_no_wait(tmp_path, viewer_port):
    plain_s, plain_err = _cli_run(tmp_path / "plain")
    live_s, err = _cli_run(tmp_path / "live", "--connect",
                           f"rerun+http://127.0.0.1:{viewer_port}/proxy")
    # rerun-sdk 0.47 retried an absent viewer 5 s on connecting and 5 s on closing
    # (+12 s); the SDK's import and a last flush into a closed socket are all it may add
    assert live_s < plain_s + 5.0, (plain_s, live_s)
    lines = [x for x in err.splitlines() if x not in plain_err.splitlines()]
    assert len(lines) == 1 and lines[0].startswith("vsim run: "), err
    assert "\x1b[" not in err and "WARN" not in err and "ERROR" not in err, err


def test_cli_live_flags_are_exclusive(capsys):
    from vsim.cli.main import main

    with pytest.raises(SystemExit) as exc:
        main(["run", "x.toml", "--out", "o", "--spawn", "--connect"])
    assert exc.value.code == 2
    assert "not allowed with" in capsys.readouterr().err


def test_run_no_recording_writes_the_rest(tmp_path, capsys):
    from vsim.cli.main import main

    out = tmp_path / "run"
    assert main(["run", str(SCENARIOS / "long_step_case5.toml"), "--out", str(out),
                 "--duration", "1.0", "--no-recording"]) == 0
    assert not (out / "recording.rrd").exists()
    assert (out / "report.html").exists() and (out / "metrics.json").exists()
    assert "recording.rrd" not in capsys.readouterr().out
