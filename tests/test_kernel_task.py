"""vsim.sim.kernels.task against its reference, vsim.task.approach.IlsTask, bit for bit.

The reference task is recorded during real runs of the reference loop (every
shipped ILS scenario, full duration); the kernel is then fed the same inputs and
must give the same command, signals, flags, track, events and touchdown at every
call (``==`` on every float, NaN equal to NaN, the sign of zero kept). Branches
no scenario reaches are fed synthetic inputs, identically to both.
"""

from __future__ import annotations

import copy
import inspect
import math
from dataclasses import dataclass, replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from vsim.core.flight import MEASUREMENTS
from vsim.sim.kernels import CMD_SIZE
from vsim.sim.kernels import task as kt
from vsim.sim.runner import prepare, run
from vsim.sim.scenario import load_scenario
from vsim.task.approach import IlsTask
from vsim.task.spec import TASK_SIGNALS

pytestmark = pytest.mark.slow  # five full runs of the reference loop: ~11 s

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
NAMES = ("ils_standard", "ils_offset_sturn", "ils_wing_down", "ils_flare")
CMD_FIELDS = ("h_dot_cmd_fps", "vt_cmd_fps", "track_cmd_deg", "phi_cmd_deg", "wheel_deg",
              "throttle", "pitch_bias_deg", "path_gain_scale")


@dataclass
class Call:
    """One reference ``IlsTask.step``: its input and everything it gave."""

    t_s: float
    obs: dict[str, float]  # what IlsPilot.step got (host frame)
    cmd: tuple[float, ...]  # the Command's fields, None as NaN
    sig: tuple[float, ...]
    done: bool
    disengage: bool
    track: float
    phase: int
    events: list[tuple[str, str]]


@dataclass
class Record:
    """A traced reference run: the kernel's arrays packed before it, and its calls."""

    P: np.ndarray
    S: np.ndarray
    calls: list[Call]
    touchdown: dict[str, float]
    task_args: tuple[Any, ...]  # geom, spec, dt_s, k_h_per_s, k_y_per_s (a fresh task)
    start: Any


def _nan(v: float | None) -> float:
    return math.nan if v is None else float(v)


def _outputs(task: IlsTask, cmd: Any) -> dict[str, Any]:
    assert tuple(task.signals) == TASK_SIGNALS
    return {"cmd": tuple(_nan(getattr(cmd, f)) for f in CMD_FIELDS),
            "sig": tuple(task.signals.values()), "done": task.done,
            "disengage": task.disengage_requested, "track": task.track_deg,
            "phase": task.phase}


def _trace(task: IlsTask, pending: list[tuple[str, str]], calls: list[Call]) -> None:
    """Record every ``task.step`` into ``calls``; ``task.event`` already feeds ``pending``."""
    step = task.step

    def traced(t_s: float, meas: Any) -> Any:
        cmd = step(t_s, meas)
        calls[-1].__dict__.update(_outputs(task, cmd), events=list(pending))
        pending.clear()
        return cmd

    task.step = traced


def _record_run(scenario: Any) -> Record:
    st = prepare(scenario)
    P, S = kt.pack_task(st.pilot)
    pilot, task = st.pilot, st.pilot.task
    calls: list[Call] = []
    pending: list[tuple[str, str]] = []
    event = task.event

    def traced_event(t_s: float, kind: str, message: str) -> None:
        pending.append((kind, message))
        event(t_s, kind, message)

    task.event = traced_event
    pilot_step = pilot.step

    def traced_pilot(t_s: float, obs: Any) -> Any:
        calls.append(Call(t_s, dict(obs), (), (), False, False, math.nan, -1, []))
        return pilot_step(t_s, obs)

    pilot.step = traced_pilot
    _trace(task, pending, calls)
    # the reference loop, not the compiled one the runner may fly by default
    kw = {"engine": "python"} if "engine" in inspect.signature(run).parameters else {}
    th = run(scenario, setup=st, **kw)
    assert th.complete, th.failure
    assert not pending
    args = (task.geom, task.spec, task.dt_s, task.k_h_per_s, task.k_y_per_s)
    return Record(P, S, calls, dict(task.touchdown), args, pilot.start)


def _open_loop(args: tuple[Any, ...], start: Any, inputs: list[tuple[float, dict[str, float]]],
               pack_after: int = 0) -> Record:
    """A fresh reference task fed ``inputs`` as IlsPilot.step feeds it (no pilot, no host).

    ``pack_after``: the kernel's arrays are packed after that many reference steps
    (the calls recorded are the later ones), to check that pack reads a task mid-run.
    """
    pending: list[tuple[str, str]] = []
    task = IlsTask(*args, lambda t, kind, msg: pending.append((kind, msg)))
    holder = SimpleNamespace(task=task, start=start)
    calls: list[Call] = []
    P = S = None
    for i, (t_s, obs) in enumerate(inputs):
        if i == pack_after:
            P, S = kt.pack_task(holder)
            pending.clear()
        meas = dict(obs)
        meas["north_ft"] = start.north_ft + obs["north_ft"]
        meas["east_ft"] = start.east_ft + obs["east_ft"]
        cmd = task.step(t_s, meas)
        if i >= pack_after:
            calls.append(Call(t_s, dict(obs), **_outputs(task, cmd), events=list(pending)))
        pending.clear()
    assert P is not None
    return Record(P, S, calls, dict(task.touchdown), args, start)


def _same(a: float, b: float) -> bool:
    """Bitwise-equal floats but for NaN payloads: NaN == NaN, 0.0 != -0.0."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


def _replay(rec: Record, P: np.ndarray | None = None) -> tuple[str | None, set[str]]:
    """Feed the recorded inputs to the kernel: the first mismatch (None) and branches hit."""
    P = rec.P.copy() if P is None else P
    S = rec.S.copy()
    cmd, sig = np.empty(CMD_SIZE), np.empty(len(TASK_SIGNALS))
    ev_code, ev_val = np.zeros(kt.EV_MAX, dtype=np.int64), np.zeros((kt.EV_MAX, 6))
    hit: set[str] = set()
    for i, c in enumerate(rec.calls):
        m = np.array([c.obs[k] for k in MEASUREMENTS], dtype=float)
        n = kt.task_step(c.t_s, m, P, S, cmd, sig, ev_code, ev_val)
        where = f"call {i} (t_s = {c.t_s!r})"
        for name, got, want in (("cmd", cmd, c.cmd), ("sig", sig, c.sig)):
            labels = CMD_FIELDS if name == "cmd" else TASK_SIGNALS
            for j, (a, b) in enumerate(zip(got.tolist(), want, strict=True)):
                if not _same(a, b):
                    return f"{where}: {name} {labels[j]}: kernel {a!r}, reference {b!r}", hit
        flags = (("done", S[kt.S_DONE] == 1.0, c.done),
                 ("disengage", S[kt.S_DISENGAGE] == 1.0, c.disengage),
                 ("phase", int(S[kt.S_PHASE]), c.phase))
        for name, a, b in flags:
            if a != b:
                return f"{where}: {name}: kernel {a!r}, reference {b!r}", hit
        if not _same(float(S[kt.S_TRACK]), c.track):
            return f"{where}: track: kernel {S[kt.S_TRACK]!r}, reference {c.track!r}", hit
        events = kt.event_messages(ev_code, ev_val, n)
        if events != c.events:
            return f"{where}: events: kernel {events!r}, reference {c.events!r}", hit
        hit.update(f"ev:{int(code)}" for code in ev_code[:n])
        hit.add(f"phase:{c.phase}")
        if c.phase == kt.PH_GLIDE_SLOPE and abs(c.sig[0]) > 2.5:
            hit.add("gs_peg")
        if c.phase == kt.PH_GLIDE_SLOPE and abs(c.sig[0]) <= 1e-9:
            hit.add("gs_on_path")
        if c.done:
            hit.add(f"done:{c.phase}")
        if not math.isnan(c.cmd[3]) and c.cmd[3] < 0:
            hit.add("wing_left")
    td = kt.touchdown_of(S)
    if td != rec.touchdown:
        return f"touchdown: kernel {td!r}, reference {rec.touchdown!r}", hit
    return None, hit


@pytest.fixture(scope="module")
def runs() -> dict[str, Record]:
    return {name: _record_run(load_scenario(SCENARIOS / f"{name}.toml")) for name in NAMES}


@pytest.fixture(scope="module")
def hit_by_run(runs: dict[str, Record]) -> dict[str, set[str]]:
    out = {}
    for name, rec in runs.items():
        bad, hit = _replay(rec)
        assert bad is None, f"{name}: {bad}"
        out[name] = hit
    return out


@pytest.mark.parametrize("name", NAMES)
def test_scenario_bit_identical(runs: dict[str, Record], name: str) -> None:
    rec = runs[name]
    assert len(rec.calls) > 1000
    bad, _ = _replay(rec)
    assert bad is None, f"{name}: {bad}"


def test_scenarios_reach_the_branches(hit_by_run: dict[str, set[str]]) -> None:
    hit = set().union(*hit_by_run.values())
    want = {
        "phase:0", "phase:1", "phase:2", "phase:3", "phase:4", "phase:5", "phase:6",
        "done:5", "done:6",  # touchdown; 10 s after the go-around
        *(f"ev:{c}" for c in (kt.EV_LOC_START, kt.EV_LOC_ALIVE, kt.EV_GS_START, kt.EV_GS_AT,
                              kt.EV_OM, kt.EV_OFFSET, kt.EV_DH, kt.EV_BREAKOUT, kt.EV_FLARE,
                              kt.EV_DISENGAGE, kt.EV_TOUCHDOWN, kt.EV_GO_AROUND,
                              kt.EV_WING_DOWN, kt.EV_PICKUP, kt.EV_WINGS_LEVEL)),
    }
    assert want <= hit, sorted(want - hit)
    assert f"ev:{kt.EV_DISENGAGE}" not in hit_by_run["ils_flare"]  # disengage_at_flare false


def _inputs(rec: Record) -> list[tuple[float, dict[str, float]]]:
    return [(c.t_s, dict(c.obs)) for c in rec.calls]


def test_synthetic_glide_slope_peg_and_on_path(runs: dict[str, Record]) -> None:
    """The pegged needle (|dots| > 2.5) and the on-path guard (|dots| <= 1e-9)."""
    rec = runs["ils_flare"]  # starts on the glide slope
    task = IlsTask(*rec.task_args, lambda *a: None)
    tan_gs, gpip, elev = task._ils_k[6], task._ils_k[5], task._ils_k[4]
    inputs = _inputs(rec)
    for i, (t_s, obs) in enumerate(inputs[:900]):
        if 100 <= i < 400:  # well above, then well below the path
            obs["h_ft"] += 800.0 * math.sin(2 * math.pi * t_s / 10.0)
        elif 500 <= i < 600:  # exactly on it
            x = task._read_ils(rec.start.north_ft + obs["north_ft"],
                               rec.start.east_ft + obs["east_ft"], 0.0)[0]
            obs["h_ft"] = elev + (x + gpip) * tan_gs
    syn = _open_loop(rec.task_args, rec.start, inputs)
    bad, hit = _replay(syn)
    assert bad is None, bad
    assert {"gs_peg", "gs_on_path"} <= hit, sorted(hit)


def test_synthetic_wing_down_timeout(runs: dict[str, Record]) -> None:
    """The bank never reached: picked up after 20 s."""
    rec = runs["ils_wing_down"]
    inputs = _inputs(rec)
    for _, obs in inputs:
        obs["phi_rad"] = 0.0
    bad, hit = _replay(_open_loop(rec.task_args, rec.start, inputs))
    assert bad is None, bad
    assert {f"ev:{kt.EV_PICKUP_TIMEOUT}", f"ev:{kt.EV_WINGS_LEVEL}"} <= hit, sorted(hit)
    assert f"ev:{kt.EV_PICKUP}" not in hit


def test_synthetic_wing_down_left(runs: dict[str, Record]) -> None:
    """A wing put down to the left (side -1): the mirror image of the shipped pass."""
    rec = runs["ils_wing_down"]
    geom, spec, *rest = rec.task_args
    spec = replace(spec, wing_down_bank_deg=-spec.wing_down_bank_deg)
    inputs = _inputs(rec)
    for _, obs in inputs:
        obs["phi_rad"] = -obs["phi_rad"]
    bad, hit = _replay(_open_loop((geom, spec, *rest), rec.start, inputs))
    assert bad is None, bad
    assert {"wing_left", f"ev:{kt.EV_PICKUP}", f"ev:{kt.EV_WINGS_LEVEL}"} <= hit, sorted(hit)


@pytest.mark.parametrize("name", ("ils_standard", "ils_wing_down"))
def test_pack_mid_run(runs: dict[str, Record], name: str) -> None:
    """Packed from a task part way through (wing down held, events seen): continues the same."""
    rec = runs[name]
    inputs = _inputs(rec)
    k = len(inputs) // 2
    if name == "ils_wing_down":  # 5 steps into the held bank
        k = 5 + next(i for i, c in enumerate(rec.calls)
                     if any(kind == "wing_down" for kind, _ in c.events))
    syn = _open_loop(rec.task_args, rec.start, inputs, pack_after=k)
    bad, _ = _replay(syn)
    assert bad is None, bad
    assert syn.touchdown == rec.touchdown


def test_pack_does_not_touch_the_task(runs: dict[str, Record]) -> None:
    rec = runs["ils_standard"]
    task = IlsTask(*rec.task_args, lambda *a: None)
    start = rec.start
    for c in rec.calls[:6000]:  # part way: a position kept, events seen
        meas = {**c.obs, "north_ft": start.north_ft + c.obs["north_ft"],
                "east_ft": start.east_ft + c.obs["east_ft"]}
        task.step(c.t_s, meas)
    before = copy.deepcopy(vars(task))
    kt.pack_task(SimpleNamespace(task=task, start=start))
    assert vars(task) == before


def test_one_ulp_is_caught(runs: dict[str, Record]) -> None:
    """The comparison is sharp: one constant moved by 1 ulp shows."""
    rec = runs["ils_flare"]
    P = rec.P.copy()
    P[kt.P_TAN_GS] = np.nextafter(P[kt.P_TAN_GS], np.inf)
    bad, _ = _replay(rec, P)
    assert bad is not None and "kernel" in bad
