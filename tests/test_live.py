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
    """A port where no viewer answers: nothing listens (``absent``), or a listener closes
    each connection as it comes (``hangs up``)."""
    if request.param == "absent":
        yield _free_port()
        return
    srv = socket.create_server(("127.0.0.1", 0))
    # accept() times out (s) so that the thread sees the test's end: closing the socket
    # does not wake an accept() that waits on Linux
    srv.settimeout(0.05)
    done = threading.Event()

    def hang_up() -> None:
        while not done.is_set():
            try:
                conn, _ = srv.accept()
            except TimeoutError:
                continue
            conn.close()

    thread = threading.Thread(target=hang_up, daemon=True)
    thread.start()
    yield srv.getsockname()[1]
    done.set()
    thread.join(timeout=5.0)
    srv.close()


# "absent" in the slow lane: rerun's client retries the connection for 5 s at shutdown
# (12 s of the fast lane's wall, 1 s of CPU); "hangs up" holds the run to the same bars
# (completes, writes its folder, feeds its rows) in 2 s
@pytest.mark.parametrize(
    "viewer_port", ["hangs up", pytest.param("absent", marks=pytest.mark.slow)], indirect=True)
def test_run_streams_to_an_absent_viewer_without_hanging(tmp_path, viewer_port):
    from vsim.outputs.live import FLUSH_TIMEOUT_S, LiveView
    from vsim.outputs.run_folder import run_scenario_to_dir

    live = LiveView(url=f"rerun+http://127.0.0.1:{viewer_port}/proxy", rate_hz=10.0,
                    every_s=0.5)
    fed = []
    rows = live.rows
    live.rows = lambda t_s, signals: (fed.append(t_s.copy()), rows(t_s, signals))
    metrics = run_scenario_to_dir(SCENARIOS / "long_step_case5.toml", tmp_path / "run",
                                  {"duration_s": 3.0, "report": False}, live=live)
    assert metrics["complete"]
    assert (tmp_path / "run" / "recording.rrd").stat().st_size > 0
    # fed every 0.5 s of flight (60 rows at 120 Hz) while flying, in order, none twice
    t = np.concatenate(fed)
    assert len(fed) >= 5 and np.all(np.diff(t) > 0) and t[0] == 0.0
    assert all(len(block) == 60 for block in fed[1:])
    # every 12th row at 10 Hz from a 120 Hz log
    assert live.rows_sent == len(np.arange(0, len(t), 12))
    assert live.rec is None  # closed
    th = TimeHistory.load(tmp_path / "run")
    assert live.t_sent_s <= th.t_s[-1]
    assert FLUSH_TIMEOUT_S > 0  # the last flush is bounded: an absent viewer cannot hang it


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
