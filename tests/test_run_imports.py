"""What ``vsim run`` imports: only what its outputs need (issue 25's fixed cost).

The recording is written by a child process started before the flight
(vsim.outputs.recording_child), so the run's own process never imports rerun, nor
pandas (which pyarrow's ``pa.array`` imports on its first call).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT, SCENARIOS

from vsim.cli.main import main

#: Printed by the child script: the heavy modules the run's process holds at its end.
_PROBE = (
    "import sys, json\n"
    "from vsim.cli.main import main\n"
    "code = main(sys.argv[1:])\n"
    "print(json.dumps({'code': code, 'loaded': sorted(m for m in ('rerun', 'pandas', 'control',"
    " 'scipy.signal', 'scipy.stats', 'matplotlib.pyplot') if m in sys.modules)}))\n"
)


def _run_probe(*args: str) -> dict:
    done = subprocess.run([sys.executable, "-c", _PROBE, *args], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT, timeout=600)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.slow  # a vsim process (about 5 s); tests/test_recording.py checks the child's file
def test_vsim_run_writes_every_output_without_rerun_or_pandas_in_its_process(tmp_path):
    out = tmp_path / "run"
    got = _run_probe("run", str(SCENARIOS / "ils_standard.toml"), "--duration", "2",
                     "--out", str(out), "-q")
    assert got["code"] == 0
    assert "rerun" not in got["loaded"] and "pandas" not in got["loaded"], got["loaded"]
    for name in ("history.parquet", "metrics.json", "recording.rrd", "report.html"):
        assert (out / name).stat().st_size > 0
    from test_recording import verify

    verify(out / "recording.rrd")


@pytest.mark.slow  # two vsim processes (about 10 s); tests/test_design_cache.py checks the cache
def test_vsim_run_of_a_designed_scenario_imports_no_python_control(tmp_path):
    """Issue 25: python-control (2-3 s with scipy.signal and scipy.stats) is off the run
    path once a scenario's designs are cached: the first run may design, the second
    reads them (vsim.core.design_cache) and writes every output without it."""
    for n in (1, 2):
        out = tmp_path / f"run{n}"
        got = _run_probe("run", str(SCENARIOS / "ils_standard.toml"), "--duration", "2",
                         "--out", str(out), "-q")
        assert got["code"] == 0
    for m in ("control", "scipy.signal", "scipy.stats"):
        assert m not in got["loaded"], got["loaded"]
    for name in ("history.parquet", "metrics.json", "recording.rrd", "report.html"):
        assert (out / name).stat().st_size > 0
    assert "MIL-F-8785C Level" in (out / "report.html").read_text()  # graded, from the cache


def test_a_recording_child_that_fails_in_vsim_run_is_one_line_naming_the_file(
        tmp_path, capsys, monkeypatch):
    from conftest import write_scenario

    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "__name__", "vsim.outputs.no_such_module")
    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    out = tmp_path / "run"
    assert main(["run", str(write_scenario(tmp_path)), "--out", str(out)]) == 1
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and "the recording's process failed (exit 1)" in err[0], err
    assert err[0].endswith(f": {out / 'recording.rrd'}")  # the user's path, not the stage's
    assert not out.exists()  # nothing half-written under the run's name
