"""Ctrl-C during a run: what was flown is kept, marked incomplete, and the stop goes on."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import ROOT, FaultyHost

from vsim.cli import main as cli
from vsim.core.history import TimeHistory
from vsim.host.jsbsim_host import Host
from vsim.sim.runner import RunInterrupted, prepare, run
from vsim.sim.scenario import load_scenario

ILS = ROOT / "scenarios" / "ils_standard.toml"


def _ctrl_c(m: np.ndarray) -> np.ndarray:
    raise KeyboardInterrupt


def test_run_keeps_the_rows_flown() -> None:
    sc = load_scenario(ILS, duration_s=20.0)
    st = prepare(sc)
    st = dataclasses.replace(st, host=FaultyHost(st.host, 90, _ctrl_c))  # the 91st read
    with pytest.raises(RunInterrupted) as stop:
        run(sc, setup=st)
    assert isinstance(stop.value, KeyboardInterrupt)  # callers that stop on Ctrl-C still do
    th = stop.value.history
    assert len(th) == 90 and not th.complete
    assert th.failure == "interrupted at t = 3.000 s (Ctrl-C)"  # frame 90 at 30 Hz
    assert th.events[-1].kind == "failure"


def test_vsim_run_writes_the_partial_run_and_exits_130(tmp_path, monkeypatch, capsys) -> None:
    calls = {"n": 0}
    real_read = Host.read

    def read(self):  # noqa: ANN001, ANN202
        calls["n"] += 1
        if calls["n"] > 150:
            raise KeyboardInterrupt
        return real_read(self)

    monkeypatch.setattr(Host, "read", read)
    out = tmp_path / "run"
    code = cli.main(["run", str(ILS), "--out", str(out), "--duration", "20"])
    assert code == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("vsim run: interrupted at t = ")
    assert err[-1].endswith(f"what was flown is in {out} (incomplete)")
    th = TimeHistory.load(out)
    assert not th.complete and 0 < len(th) < 600
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["metrics"]["complete"] is False
    assert (out / "report.html").exists()
