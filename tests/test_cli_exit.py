"""The console script's end: exit handlers run, the interpreter's teardown skipped (issue 25).

``vsim run``'s process spent 0.3-1.3 s after its command returned in Python's teardown
of numba, scipy, matplotlib and JSBSim (vsim.cli.main.exit_without_teardown).
"""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import ROOT

_SCRIPT = (
    "import atexit, sys, threading\n"
    "from vsim.cli.main import exit_without_teardown\n"
    "class Finalized:\n"
    "    def __del__(self):\n"
    "        print('teardown', flush=True)\n"
    "kept = Finalized()\n"
    "atexit.register(print, 'atexit ran')\n"
    "print('written', end=' ')\n"  # buffered: the exit must flush it
    "if sys.argv[1] == 'profiled':\n"
    "    sys.setprofile(lambda *a: None)\n"
    "if sys.argv[1] == 'thread':\n"
    "    threading.Thread(target=threading.Event().wait, args=(0.5,)).start()\n"
    "if sys.argv[1] != 'normal':\n"
    "    exit_without_teardown(3)\n"
    "sys.exit(4)\n"
)


def _run(mode: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", _SCRIPT, mode], capture_output=True,
                          text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT,
                          timeout=60)


def test_the_normal_exit_runs_the_teardown_the_check_looks_for():
    done = _run("normal")
    assert done.returncode == 4
    assert done.stdout.split() == ["written", "atexit", "ran", "teardown"], done.stdout


def test_exit_without_teardown_runs_exit_handlers_flushes_and_keeps_the_code():
    done = _run("fast")
    assert done.returncode == 3, done.stderr
    assert done.stdout.split() == ["written", "atexit", "ran"], done.stdout


def test_a_running_thread_leaves_the_normal_exit_to_join_it():
    done = _run("thread")
    assert done.returncode == 4, done.stderr
    assert "teardown" in done.stdout.split(), done.stdout



def test_a_profiled_process_exits_normally_so_the_profiler_writes_its_file():
    """``python -m cProfile -o F -m vsim run ...`` writes F after the command returns: the
    fast exit left no F (the review's 2-s long_step_case5 run, rc 0). With a profile
    function set the process takes the normal exit (its code 4 here; the fast one's 3)."""
    done = _run("profiled")
    assert done.returncode == 4, done
    assert "atexit ran" in done.stdout


def test_a_run_process_keeps_no_collector_and_a_call_in_process_keeps_its_own(tmp_path):
    """The console script's ``vsim run`` turns the cyclic collector off (its passes over
    the imports, the setup and the figures cost 0.15-0.25 s, and the exit frees the
    figures' cycles); ``main([...])`` in a notebook or a test leaves the caller's on."""
    from vsim.cli.main import main

    code = (
        "import gc, sys\n"
        "import vsim.cli.main as m\n"
        "real = m.exit_without_teardown\n"
        "def end(code):\n"
        "    print('collector', 'on' if gc.isenabled() else 'off', flush=True)\n"
        "    real(code)\n"
        "m.exit_without_teardown = end\n"
        "sys.exit(m.main())\n"
    )
    scenario = str(ROOT / "scenarios" / "ils_standard.toml")
    done = subprocess.run(
        [sys.executable, "-c", code, "run", scenario, "--out", str(tmp_path / "a"),
         "--duration", "1", "--no-recording"], capture_output=True, text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[-2:] == ["collector", "off"], done.stdout
    assert main(["run", scenario, "--out", str(tmp_path / "b"), "--duration", "1",
                 "--no-recording"]) == 0
    import gc

    assert gc.isenabled()


def test_the_recording_childs_imports_are_frozen_out_of_its_collections(monkeypatch):
    """The child's warm-up loads rerun, pyarrow and matplotlib with its collector
    off, then freezes them (``gc.freeze``): no pass scans them again. The collector is
    back on, and the warm-up's own figure, drawn after the freeze, is still collected."""
    import gc
    import weakref

    import vsim.core.figures
    from vsim.outputs import recording_child

    seen: list[bool] = []
    real_import, real_figure = recording_child._import_for, vsim.core.figures.new_figure
    figures: list[weakref.ref] = []

    def imports(with_figures: bool) -> None:
        seen.append(gc.isenabled())
        real_import(with_figures)

    def figure(*args):
        fig = real_figure(*args)
        figures.append(weakref.ref(fig))
        return fig

    monkeypatch.setattr(recording_child, "_import_for", imports)
    monkeypatch.setattr(vsim.core.figures, "new_figure", figure)
    gc.unfreeze()
    try:
        recording_child._warm_up(True)
        assert seen == [False] and gc.isenabled() and gc.get_freeze_count() > 0
        gc.collect()
        assert len(figures) == 1 and figures[0]() is None
    finally:
        gc.unfreeze()
