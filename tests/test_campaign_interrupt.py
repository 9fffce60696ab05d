"""Ctrl-C on a campaign: the line counts what the folder holds once the workers are done."""

import logging
import sys
import time
from pathlib import Path

import pytest
from test_campaign import GOOD, write_campaign

from vsim.campaign.execute import RunSpec, load_campaign, read_status, run_campaign


def slow_run(spec: RunSpec, run_dir: Path) -> dict:
    time.sleep(1.5)  # long enough that a run is under way when the first one is heard of
    return {"complete": True}


@pytest.mark.slow  # a local Dask cluster, 6 s; the fast lane has test_campaign's
def test_the_interrupted_count_includes_the_run_a_worker_was_finishing(tmp_path):
    camp = load_campaign(write_campaign(tmp_path, GOOD))  # 4 runs
    out = tmp_path / "out"

    def ctrl_c_after_the_first(done, total, outcome):
        raise KeyboardInterrupt  # as the terminal's SIGINT reaches the client

    try:
        run_campaign(camp, out, workers=1, run_fn=slow_run, progress=ctrl_c_after_the_first)
    except KeyboardInterrupt as exc:
        message = str(exc)
    else:
        raise AssertionError("run_campaign did not stop")
    written = sum(read_status(out / s.run_id) is not None for s in camp.runs)
    assert written >= 1
    total = len(camp.runs)
    assert message == (f"interrupted; {written} of {total} runs written, resume with the "
                       "same command")


def _record_of(fn) -> logging.LogRecord:  # noqa: ANN001
    """The ERROR record tornado's loop logs for a callback ``fn`` that raises."""
    try:
        fn()
    except Exception:
        exc_info = sys.exc_info()
    return logging.LogRecord("tornado.application", logging.ERROR, __file__, 0,
                             "Exception in callback", None, exc_info)


def test_the_loops_tracebacks_of_distributeds_own_callbacks_are_dropped() -> None:
    """A Ctrl-C while the client waits on the loop can have distributed's ``sync`` cancel a
    future it has not made yet (a NameError inside distributed, logged by tornado as a
    16-line traceback under the campaign's one line, CI of 4a3e021): the campaign drops
    the loop's tracebacks raised inside distributed, and keeps every other."""
    from distributed import utils

    from vsim.campaign.execute import _DistributedCallbackErrors

    quiet = _DistributedCallbackErrors()
    assert not quiet.filter(_record_of(lambda: utils.sync(None, lambda: None)))

    def ours() -> None:
        raise RuntimeError("a callback of vsim's own")

    assert quiet.filter(_record_of(ours))
    assert quiet.filter(logging.LogRecord("tornado.application", logging.ERROR, __file__, 0,
                                          "no traceback", None, None))
