"""Campaigns on a cluster given by address (``--scheduler``), and lost workers.

A Dask cluster the campaign did not start stands in for a user's own: a
scheduler and worker processes on loopback, started by the test. The runs are
stand-ins (tests/test_campaign.py's pattern); tests/test_campaign_e2e.py runs
real scenarios.
"""

import json
import os
import socket
import time
from pathlib import Path

import dask
import pytest
from distributed import Client, LocalCluster
from test_campaign import GOOD, write_campaign

from vsim import __version__
from vsim.campaign.execute import RunSpec, check_worker, load_campaign, read_status, run_campaign
from vsim.cli.main import main
from vsim.core.errors import VsimError


def stamped_run(spec: RunSpec, run_dir: Path) -> dict:
    t0 = time.time()
    time.sleep(0.3)
    (run_dir / "metrics.json").write_text(json.dumps({"seed": spec.seed}))
    return {"complete": True, "t0": t0, "t1": time.time(), "pid": os.getpid()}


def crashing_run(spec: RunSpec, run_dir: Path) -> dict:
    if spec.long == "D" and spec.seed == 2:
        os._exit(3)  # as a segfault in native code would: the worker process is gone
    return {"complete": True}


ONE_STRIKE = {"distributed.scheduler.allowed-failures": 0}  # no retries of a deadly run


@pytest.fixture(scope="module")
def cluster():
    """One worker process with two threads, as `dask worker ADDR --nthreads 2` would give."""
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", silence_logs=40) as c:
        yield c


# The tests on the module's cluster start and lose worker processes, 2-8 s each: the
# whole suite runs them; the fast lane keeps the address checks and test_campaign's run
# on a local cluster.
@pytest.mark.slow
def test_campaign_on_an_existing_cluster(cluster, tmp_path, monkeypatch):
    camp = load_campaign(write_campaign(tmp_path, GOOD))  # 4 runs
    monkeypatch.chdir(tmp_path)
    outcomes = run_campaign(camp, "out", scheduler=cluster.scheduler_address,
                            run_fn=stamped_run)
    assert [o.status for o in outcomes] == ["complete"] * 4
    for o in outcomes:  # the relative folder is the client's, made absolute for the workers
        assert read_status(tmp_path / "out" / o.run_id).status == "complete"
    # two threads, one worker: runs one after the other (pyplot is not thread-safe)
    spans = sorted((o.metrics["t0"], o.metrics["t1"]) for o in outcomes)
    assert all(a[1] <= b[0] for a, b in zip(spans, spans[1:], strict=False)), spans
    assert not list((tmp_path / "out").glob(".*probe*")), "the workers' check left files"
    # the campaign neither closed nor restarted the cluster it was given
    with Client(cluster.scheduler_address, set_as_default=False) as c:
        assert len(c.scheduler_info()["workers"]) == 1
    again = run_campaign(camp, tmp_path / "out", scheduler=cluster.scheduler_address,
                         run_fn=stamped_run)
    assert all(o.skipped for o in again)


def test_unreachable_scheduler_is_one_line(tmp_path):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    camp = load_campaign(write_campaign(tmp_path, GOOD))
    t0 = time.perf_counter()
    # the network's, not the input's: exit 1 (an OSError), and at once for a refused port
    with pytest.raises(ConnectionError) as err:
        run_campaign(camp, tmp_path / "out", scheduler=f"tcp://127.0.0.1:{port}",
                     run_fn=stamped_run)  # the default 10 s connect timeout
    assert time.perf_counter() - t0 < 5
    msg = str(err.value)
    assert "\n" not in msg and f"tcp://127.0.0.1:{port}" in msg and "no Dask scheduler" in msg
    assert not (tmp_path / "out").exists()


def test_unreachable_scheduler_exits_1_with_nothing_written(tmp_path, capsys):
    path = write_campaign(tmp_path, GOOD)
    t0 = time.perf_counter()
    rc = main(["campaign", str(path), "--out", str(tmp_path / "out"), "--scheduler",
               "tcp://127.0.0.1:1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and time.perf_counter() - t0 < 5
    assert err[-1].startswith("vsim campaign: error: --scheduler tcp://127.0.0.1:1: no Dask")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("address", ["nonsense", "tcp://host-without-port", "inproc://x",
                                     "tcp://127.0.0.1:99999", "tcp://127.0.0.1:0",
                                     "tcp://host:notaport"])
def test_bad_address_is_refused_before_anything_is_written(tmp_path, capsys, address):
    path = write_campaign(tmp_path, GOOD)
    rc = main(["campaign", str(path), "--out", str(tmp_path / "out"), "--scheduler", address])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert err[-1].startswith("vsim campaign: error: --scheduler") and "tcp://HOST:PORT" in err[-1]
    assert not (tmp_path / "out").exists()


def test_scheduler_without_workers_is_one_line(tmp_path):
    with LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", silence_logs=40) as empty:
        camp = load_campaign(write_campaign(tmp_path, GOOD))
        with pytest.raises(VsimError, match="has no worker after 1 s"):
            run_campaign(camp, tmp_path / "out", scheduler=empty.scheduler_address,
                         run_fn=stamped_run, connect_timeout_s=1.0)
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_cluster_whose_workers_died_is_said_and_given_up(tmp_path, capfd):
    """Its runs stay pending on the scheduler: the campaign waited on them without a word."""
    import signal
    import subprocess
    import sys

    with LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", silence_logs=40) as empty:
        here = Path(__file__).resolve().parent
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(here.parent), str(here)])}
        worker = subprocess.Popen(  # a user's `dask worker ADDR`, no nanny to bring it back
            [sys.executable, "-m", "distributed.cli.dask_worker", empty.scheduler_address,
             "--no-nanny", "--nthreads", "1"], env=env, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        try:
            camp = load_campaign(write_campaign(tmp_path, GOOD))  # 4 runs

            def kill_after_the_first(done, total, outcome):
                worker.send_signal(signal.SIGKILL)
                worker.wait()

            t0 = time.perf_counter()
            with pytest.raises(ConnectionError, match=r"no worker connected to the cluster "
                                                      r"for \d+ s; 3 runs left"):
                run_campaign(camp, tmp_path / "out", scheduler=empty.scheduler_address,
                             run_fn=stamped_run, progress=kill_after_the_first,
                             connect_timeout_s=30.0, workerless_note_s=0.5,
                             workerless_timeout_s=2.0)
            assert time.perf_counter() - t0 < 30
        finally:
            worker.kill()
            worker.wait()
    notes = [line for line in capfd.readouterr().err.splitlines()
             if line.startswith("vsim campaign: waiting for workers")]
    assert notes and notes[0] == "vsim campaign: waiting for workers: 0 connected, 3 runs left"
    assert sum(read_status(tmp_path / "out" / o.run_id) is not None
               for o in camp.runs) == 1  # the one written stays; a rerun resumes from it


def test_worker_check_names_what_is_wrong(tmp_path):
    scen = tmp_path / "scen.toml"
    scen.write_text("[scenario]\nname = 'stand-in'\n")
    (tmp_path / ".probe").write_text("token")
    ok = check_worker(str(tmp_path), ".probe", "token", [str(scen)], __version__)
    assert ok is None
    assert "0.0.0-other" in check_worker(str(tmp_path), ".probe", "token", [], "0.0.0-other")
    # the same version with edited source files computes other numbers
    from vsim.campaign.execute import code_digest

    assert check_worker(str(tmp_path), ".probe", "token", [str(scen)], __version__,
                        code_digest()) is None
    msg = check_worker(str(tmp_path), ".probe", "token", [], __version__, "0123456789abcdef")
    assert "other vsim" in msg and "0123456789abcdef" in msg
    # another filesystem: the client's probe is not there, or is another client's
    for probe, token in ((".missing", "token"), (".probe", "another client")):
        msg = check_worker(str(tmp_path), probe, token, [], __version__)
        assert "does not see the campaign folder" in msg and str(tmp_path) in msg
    msg = check_worker(str(tmp_path), ".probe", "token", [str(tmp_path / "gone.toml")],
                       __version__)
    assert "cannot read the scenario file" in msg and "gone.toml" in msg


@pytest.mark.slow
def test_a_run_that_kills_its_worker_is_failed_and_the_others_go_on(tmp_path):
    body = GOOD.replace("seeds = 2", "seeds = 3")  # 6 runs, D s2 kills its worker
    camp = load_campaign(write_campaign(tmp_path, body))
    with dask.config.set(ONE_STRIKE):
        outcomes = run_campaign(camp, tmp_path / "out", workers=2, run_fn=crashing_run)
    status = {o.run_id: o.status for o in outcomes}
    assert status["D-T__scen__s2"] == "failed"
    # a run waiting on the same worker is charged with the death too: failed, not lost
    failed = [o for o in outcomes if o.status == "failed"]
    assert all(o.error.startswith("worker lost: KilledWorker") for o in failed)
    assert len(failed) < len(outcomes) - 1, status
    assert read_status(tmp_path / "out" / "D-T__scen__s2").status == "failed"
    # the next pass runs exactly the failed ones again
    again = run_campaign(camp, tmp_path / "out", workers=1, run_fn=stamped_run)
    assert [o.status for o in again] == ["complete"] * 6
    assert [not o.skipped for o in again] == [o.status == "failed" for o in outcomes]


@pytest.mark.slow
def test_closing_a_cluster_of_our_own_silences_its_workers_not_a_given_one(cluster):
    """The heartbeat traceback a closing worker may log (dask/distributed#7192) is kept
    off the terminal for the campaign's own cluster; a given cluster keeps its logging."""
    import logging

    from vsim.campaign.execute import _quiet_workers

    def level():
        return logging.getLogger("distributed").getEffectiveLevel()

    with LocalCluster(n_workers=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", silence_logs=40) as own, \
            Client(own, set_as_default=False) as client:
        assert logging.CRITICAL not in set(client.run(level).values())
        _quiet_workers(client)
        assert set(client.run(level).values()) == {logging.CRITICAL}
    with Client(cluster.scheduler_address, set_as_default=False) as client:
        # run_campaign on a given cluster (test above) left its workers as they were
        assert logging.CRITICAL not in set(client.run(level).values())


def profiler_run(spec: RunSpec, run_dir: Path) -> dict:
    """A stand-in run that reports whether its worker's statistical profiler is on."""
    from vsim.campaign.execute import PROFILER_KEY

    return {"complete": True, "profiler_on": float(bool(dask.config.get(PROFILER_KEY))),
            "pid": os.getpid()}


@pytest.mark.slow
def test_own_cluster_runs_without_the_worker_profiler_a_given_one_keeps_it(cluster, tmp_path):
    # Dask samples a running task's stack every 10 ms; on a CPU-bound run that cost
    # about 3 % (vsim.campaign.execute.PROFILER_KEY). Off on our own workers, restarted ones too.
    camp = load_campaign(write_campaign(tmp_path, GOOD))  # 4 runs
    own = run_campaign(camp, tmp_path / "own", workers=1, run_fn=profiler_run,
                       restart_every=2)
    assert [o.metrics["profiler_on"] for o in own] == [0.0] * 4
    assert len({o.metrics["pid"] for o in own}) == 2  # a restart between the two batches
    given = run_campaign(camp, tmp_path / "given", scheduler=cluster.scheduler_address,
                         run_fn=profiler_run)
    assert [o.metrics["profiler_on"] for o in given] == [1.0] * 4
