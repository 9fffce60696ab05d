"""Ctrl-C on a campaign: the line counts what the folder holds once the workers are done."""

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
