"""A run's report figures shared with the recording's child (issue 25's fixed cost).

The child, once its recording is written, draws figures from the last one back while the
run's process draws them from the first one on (vsim.outputs.report.FigureShare); the
page must be the one a single process draws, whoever drew which figure.
"""

from __future__ import annotations

import dataclasses
import threading

import pytest
from conftest import SCENARIOS

from vsim.outputs import recording_child
from vsim.outputs import report as rep
from vsim.outputs.recording_child import FigureClaims, RecordingChild
from vsim.outputs.write import run_metrics, write_outputs


@pytest.fixture(scope="module")
def short_approach():
    """The shipped ILS approach's first 4 s, flown: every figure of its report has data."""
    from vsim.sim.runner import run
    from vsim.sim.scenario import load_scenario

    sc = load_scenario(SCENARIOS / "ils_standard.toml")
    return run(dataclasses.replace(sc, duration_s=4.0))


@pytest.fixture()
def own_child(monkeypatch):
    """A recording child of this test's own (not one another test left running)."""
    monkeypatch.setattr(recording_child, "_threads", threading.local())
    yield
    recording_child.close()


@pytest.fixture(scope="module")
def alone(short_approach):
    """The figures as one process draws them all."""
    with rep._collector_held():
        return rep._figures(short_approach, rep._cal_bar_deg(None))


def test_the_childs_figures_are_the_ones_this_process_draws(short_approach, alone, tmp_path,
                                                           own_child):
    """Given every figure (this process takes none before it asks), the child's markup
    is byte for byte what this process draws: fonts, ids and numbers alike."""
    th = short_approach
    metrics, rows = run_metrics(th)
    child = RecordingChild(th, tmp_path, metrics=metrics, rows=rows, rate_hz=10.0,
                           figures_case=None)
    theirs = child.drawn()
    child.wait()
    assert sorted(theirs) == list(range(len(alone))) and len(alone) == 5
    assert [theirs[i] for i in range(len(alone))] == [m for _, m, _, _ in alone]
    assert all(m and m.startswith("<div class='figure'") for m in theirs.values())
    assert not child._claims  # its claims folder is gone with the answer


class _Split:
    """A share where the other process takes figures ``first_theirs`` on; ``fail``: it
    drew them but never sent them (it failed)."""

    def __init__(self, th, first_theirs: int, fail: bool = False) -> None:
        self.th, self.first, self.fail, self.asked = th, first_theirs, fail, 0

    def take(self, index: int) -> bool:
        return index < self.first

    def drawn(self):
        self.asked += 1
        if self.fail:
            return {}
        return rep.draw_taken(self.th, None, lambda i: i >= self.first)


@pytest.mark.parametrize(("first_theirs", "fail"),
                         [(0, False), (2, False), (5, False), (2, True)])
def test_every_split_of_the_figures_gives_the_page_one_process_draws(short_approach, alone,
                                                                     first_theirs, fail):
    th = short_approach
    share = _Split(th, first_theirs, fail)
    with rep._collector_held():
        shared = rep._figures(th, rep._cal_bar_deg(None), share)
    assert shared == alone
    assert share.asked == (first_theirs < 5)  # asked only when it took some


def test_this_process_frees_its_figures_before_it_waits_for_the_others(short_approach,
                                                                       monkeypatch):
    """The other's figures end a run's critical path: this process collects its own
    figures' cycles while it waits for them, not after; inside a caller's own hold (the
    child's, until it has answered) the collection is left to the caller."""
    import gc

    calls: list[str] = []
    real = gc.collect

    def collect(generation: int = 2) -> int:
        calls.append(f"collect({generation})")
        return real(generation)

    monkeypatch.setattr(gc, "collect", collect)

    class Waited(_Split):
        def drawn(self):
            calls.append(f"wait, collector {'on' if gc.isenabled() else 'off'}")
            return super().drawn()

    th = short_approach
    share = Waited(th, 3)
    assert gc.isenabled()
    figures = rep._figures(th, rep._cal_bar_deg(None), share)
    assert [m for _, m, _, _ in figures] == [m for _, m, _, _ in rep._figures(th, None)]
    assert calls[:2] == ["collect(1)", "wait, collector on"]
    calls.clear()
    gc.disable()
    try:
        rep.draw_taken(th, None, lambda i: i >= 4)
        assert calls == [] and not gc.isenabled()
    finally:
        gc.enable()


@pytest.mark.parametrize("input_ends_after_s", [0.0, 2.0], ids=["ends", "stays_open"])
def test_the_child_answers_before_its_collector_runs(short_approach, tmp_path, monkeypatch,
                                                     input_ends_after_s):
    """The child's answer ends a run's critical path: its collector stays off until the
    answer is written (an automatic collection of its figures' objects as the answer was
    pickled took 50-110 ms). Its input ending right after (`vsim run`, which waits for
    the child to exit) it exits without collecting; its input still open past the
    grace (a campaign's worker flying its next run), it collects, with the collector on."""
    import gc
    import io
    import os
    import threading
    import time
    import types

    th = short_approach
    metrics, rows = run_metrics(th)
    # a run, then its verdicts (RecordingChild.send_verdicts)
    messages = [recording_child.Message({"th": th, "out_dir": str(tmp_path), "rate_hz": 10.0,
                                         "figures": None}),
                recording_child.Message({"metrics": metrics, "rows": rows, "flown": []})]
    answers: list[bool] = []

    class Out(io.BytesIO):
        def write(self, data):
            answers.append(gc.isenabled())
            return super().write(data)

    read_fd, write_fd = os.pipe()

    def parent() -> None:  # a pipe holds 64 KiB: written beside the child's reading
        with os.fdopen(write_fd, "wb") as w:
            for message in messages:
                message.write_to(w)
            deadline = time.monotonic() + 120.0  # a child that never answers fails the test
            while not answers and time.monotonic() < deadline:
                time.sleep(0.01)
            time.sleep(input_ends_after_s)

    out = Out()
    # its imports are this process's already; its warm-up would freeze the whole session
    monkeypatch.setattr(recording_child, "_warm_up",
                        lambda figures, without_pandas=False: None)
    monkeypatch.setattr(recording_child, "ANSWER_GRACE_S", 1.0)  # a loaded machine
    collected: list[bool] = []
    real = gc.collect
    monkeypatch.setattr(gc, "collect", lambda gen=2: collected.append(gc.isenabled())
                        or real(gen))
    writer = threading.Thread(target=parent)
    with os.fdopen(read_fd, "rb") as inp:
        monkeypatch.setattr(recording_child.sys, "stdin", types.SimpleNamespace(buffer=inp))
        monkeypatch.setattr(recording_child.sys, "stdout", types.SimpleNamespace(buffer=out))
        writer.start()
        try:
            assert recording_child.main() == 0
        finally:
            writer.join()
            gc_was_on = gc.isenabled()
            gc.enable()
    assert answers == [False]
    if input_ends_after_s:
        assert collected == [True] and gc_was_on
    else:
        assert collected == [] and not gc_was_on  # the exit frees it all
    reply = recording_child.read_message(io.BytesIO(out.getvalue()))
    assert reply[0] == "ok" and (tmp_path / "recording.rrd").stat().st_size > 0


def test_each_figure_is_taken_once_by_two_claimants(tmp_path):
    """Taken from both ends, as the run and its child do, every index goes to exactly one,
    and a claims folder removed (the run stopped sharing) takes nothing more."""
    a, b = FigureClaims(tmp_path), FigureClaims(tmp_path)
    got_a = [i for i in range(5) if a.take(i)]
    assert got_a == [0, 1, 2, 3, 4]
    assert not any(b.take(i) for i in range(5))
    c, d = FigureClaims(tmp_path / "x"), FigureClaims(tmp_path / "x")
    (tmp_path / "x").mkdir()
    assert c.take(0) and d.take(4) and not d.take(0) and c.take(1)
    (tmp_path / "x" / "0").unlink()
    for f in (tmp_path / "x").iterdir():
        f.unlink()
    (tmp_path / "x").rmdir()
    assert not c.take(2)


# slow lane (6 s, two run folders written): the fast lane's child-markup and split tests
# above check the same page, figure by figure
@pytest.mark.slow
def test_a_run_written_with_its_child_has_the_report_a_lone_process_writes(
        short_approach, tmp_path, own_child):
    th = short_approach
    write_outputs(th, tmp_path / "shared", recording_apart=True)
    write_outputs(th, tmp_path / "alone", recording=False)
    shared, alone = ((tmp_path / f / "report.html").read_bytes() for f in ("shared", "alone"))
    assert shared == alone
    assert (tmp_path / "shared" / "recording.rrd").stat().st_size > 0


def test_a_child_whose_recording_fails_leaves_the_report_whole_and_says_so(
        short_approach, tmp_path, own_child):
    """The recording fails (its folder is a file); the child then takes no figure, this
    process draws them all, and the error names the recording."""
    th = short_approach
    metrics, rows = run_metrics(th)
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("")
    child = RecordingChild(th, not_a_folder, metrics=metrics, rows=rows, rate_hz=10.0,
                           figures_case=None)
    rep.build_report(th, tmp_path / "out", metrics=metrics, rows=rows, share=child)
    with pytest.raises(OSError, match=r"the recording's process failed \(exit 1\)"):
        child.wait()
    page = (tmp_path / "out" / "report.html").read_text()
    assert page.count("<div class='figure'") == 5


def test_a_wait_interrupted_ends_the_child_so_the_next_run_reads_its_own_answer(
        short_approach, tmp_path, own_child, monkeypatch):
    """Ctrl-C while this process waits for the child's answer (a notebook, which then runs
    again on the same thread): the child is ended, not kept with that answer unread in its
    pipe, which the next recording would read as its own (and put the interrupted run's
    figures in the next report)."""
    th = short_approach
    metrics, rows = run_metrics(th)
    child = RecordingChild(th, tmp_path / "a", metrics=metrics, rows=rows, rate_hz=10.0,
                           figures_case=None)
    proc = recording_child._threads.process

    def interrupted(self, target):
        raise KeyboardInterrupt

    with monkeypatch.context() as mp:
        mp.setattr(recording_child._Process, "receive", interrupted)
        with pytest.raises(KeyboardInterrupt):
            child.drawn()
    assert proc.proc.poll() is not None  # ended, its answer with it
    assert getattr(recording_child._threads, "process", None) is None
    child.stop()
    assert recording_child._process() is not proc  # the next recording's is a new one


def test_a_child_that_cannot_start_leaves_no_claims_folder(short_approach, tmp_path,
                                                           monkeypatch, own_child):
    """Popen failing (no memory, no such interpreter) is the caller's OSError, and the
    figures' claims folder made for the child is not left in the temporary folder."""
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))

    def no_child():
        raise OSError(12, "Cannot allocate memory")

    monkeypatch.setattr(recording_child, "_process", no_child)
    metrics, rows = run_metrics(short_approach)
    with pytest.raises(OSError, match="Cannot allocate memory"):
        RecordingChild(short_approach, tmp_path / "out", metrics=metrics, rows=rows,
                       rate_hz=10.0, figures_case=None)
    assert not list(tmp_path.glob("vsim-figures-*"))


def test_only_a_child_started_for_a_report_imports_matplotlib_before_its_first_figure(
        own_child):
    """``vsim run`` prestarts its child to draw figures (matplotlib in its warm-up); a child
    started by a recording alone (a campaign's without reports, a test's) imports it on its
    first figure, if any: the figures it draws then are checked above."""
    recording_child.prestart()
    assert recording_child.FIGURES_FLAG in recording_child._threads.process.proc.args
    recording_child.close()
    recording_child.prestart(figures=False)
    assert recording_child.FIGURES_FLAG not in recording_child._threads.process.proc.args
