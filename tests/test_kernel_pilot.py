"""vsim.sim.kernels.pilot against the reference pilot (vsim.task.pilot.Pilot.step), bit for bit.

The reference pilot's inputs and outputs are recorded during full runs of the
reference loop on every shipped ILS scenario, then replayed through the compiled
``pilot_step``; every output must be ``==`` the recorded one (NaN == NaN). Which
reference branches ran is traced (the lines of ``Pilot.step`` that executed, and the
values that show a limit was reached); synthetic input sequences, fed to a reference
Pilot and the kernel alike, cover what no scenario reaches.
"""

from __future__ import annotations

import copy
import inspect
import math
import sys
from dataclasses import astuple, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vsim.core.flight import MEASUREMENTS
from vsim.core.inceptors import PEDAL_MAX_IN, WHEEL_MAX_DEG
from vsim.core.units import KT2FPS
from vsim.sim.kernels.pilot import (
    INC_SIZE,
    P_K_HDOT,
    S_BUF,
    S_CALLS,
    S_PEDAL_DL_HEAD,
    S_PITCH_DL_HEAD,
    S_ROLL_DL_HEAD,
    SIG_SIZE,
    SIGNAL_KEYS,
    command_array,
    pack_pilot,
    pilot_step,
)
from vsim.sim.runner import prepare, run
from vsim.sim.scenario import load_scenario
from vsim.task.pilot import _THETA_INT_MAX, Command, Inceptors, Pilot

pytestmark = pytest.mark.slow  # four full 120-420 s runs of the reference loop

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("ils_standard", "ils_offset_sturn", "ils_wing_down", "ils_flare")

# --- which branches of Pilot.step ran: the lines that only a branch executes
_BRANCH_LINES = {
    "first_step": "hdot_seen.y, self.vt_seen.y = h_dot, obs[\"vt_fps\"]",
    "phi_cmd_given": "phi_cmd = phi_cmd_deg * DEG2RAD",
    "track_ground": "track_deg = psi_deg + self.drift(d)",
    "drift_first_seen": "self.drift.y = d",
    "track_no_ground": "track_deg = psi_deg",
    "track_seen_only": "track_deg = seen",
    "no_track_no_phi": "phi_cmd = 0.0",
    "bank_smoothed": "phi_cmd = min(max(self.phi_smooth(phi_cmd), _lo), _hi)",
    "bank_deliberate": "self.phi_smooth.y = phi_cmd",
    "wheel_override": "self.roll.trim = 0.0",
    "speed_loop": "vt = obs[\"vt_fps\"]",
    "throttle_override": "thr_target = cmd.throttle",
}


def _branch_line_numbers() -> dict[int, str]:
    lines, first = inspect.getsourcelines(Pilot.step)
    found: dict[int, str] = {}
    for label, text in _BRANCH_LINES.items():
        hits = [first + i for i, s in enumerate(lines) if s.split("#")[0].strip() == text]
        assert len(hits) == 1, f"Pilot.step changed: {text!r} found {len(hits)} times"
        found[hits[0]] = label
    return found


_LINES = _branch_line_numbers()
_STEP_CODE = Pilot.step.__code__


@dataclass
class Call:
    """One reference Pilot.step: its inputs, outputs and what it showed of its state."""

    meas: dict[str, float]
    cmd: Command
    inc: tuple[float, ...]
    sig: tuple[float, ...]
    labels: set[str] = field(default_factory=set)


def _probe(pilot: Pilot, call: Call) -> None:
    """Labels for the limits and deadband sides this call reached (from its state)."""
    lab = call.labels
    stick, wheel, pedal = call.inc[0], call.inc[1], call.inc[2]
    if stick in pilot.stick_limits_in:
        lab.add("stick_stop")
    if abs(wheel) == WHEEL_MAX_DEG:
        lab.add("wheel_stop")
    if abs(pedal) == PEDAL_MAX_IN:
        lab.add("pedal_stop")
    if abs(pilot.theta_int) == _THETA_INT_MAX:
        lab.add("theta_int_limit")
    if abs(pilot.pitch.trim) == pilot.pitch.limit:
        lab.add("pitch_trim_limit")
    if abs(pilot.roll.trim) == pilot.roll.limit and "wheel_override" not in lab:
        lab.add("roll_trim_limit")
    if pilot.throttle_cmd in (0.0, 1.0):
        lab.add("throttle_cmd_limit")
    if call.sig[2] != call.cmd.h_dot_cmd_fps:
        lab.add("hdot_rate_limited")
    if "speed_loop" in lab:
        p, g = pilot.params, pilot.gains
        v_err = call.cmd.vt_cmd_fps - pilot.vt_seen.y  # the v_err this step used
        band = p.airspeed_deadband_kt * KT2FPS
        lab.add("deadband_above" if v_err > band else
                "deadband_below" if v_err < -band else "deadband_inside")
        if abs(pilot.v_int) == p.throttle_authority / max(g.ki_v_per_fps_s, 1e-9):
            lab.add("v_int_limit")


def _recorder(pilot: Pilot, calls: list[Call]) -> Any:
    """``pilot.step`` wrapped: each call's inputs, outputs, signals and branches kept."""
    step = pilot.step

    def traced(meas: Any, cmd: Command) -> Inceptors:
        call = Call(dict(meas), replace(cmd), (), ())

        def local(frame: Any, event: str, arg: Any) -> Any:
            if event == "line" and frame.f_lineno in _LINES:
                call.labels.add(_LINES[frame.f_lineno])
            return local

        def glob(frame: Any, event: str, arg: Any) -> Any:
            return local if frame.f_code is _STEP_CODE else None

        sys.settrace(glob)
        try:
            inc = step(meas, cmd)
        finally:
            sys.settrace(None)
        call.inc = astuple(inc)
        call.sig = tuple(pilot.signals[k] for k in SIGNAL_KEYS)
        _probe(pilot, call)
        calls.append(call)
        return inc

    return traced


@dataclass
class Recording:
    name: str
    P: np.ndarray
    S: np.ndarray
    Z: np.ndarray
    calls: list[Call]
    fresh: Pilot  # the pilot as packed (a copy made before the run)
    final: Pilot  # the pilot after the run

    @property
    def labels(self) -> set[str]:
        return set().union(*(c.labels for c in self.calls))


def _record(name: str) -> Recording:
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    st = prepare(scenario)
    pilot = st.pilot.pilot
    n_calls = int(round(scenario.duration_s / (st.dt_s * st.frame_steps))) + 10
    P, S, Z = pack_pilot(pilot, n_calls)
    fresh = copy.deepcopy(pilot)
    calls: list[Call] = []
    pilot.step = _recorder(pilot, calls)
    hist = run(scenario, setup=st, engine="python")  # the reference loop, not the compiled
    assert hist.complete, hist.failure
    del pilot.step
    return Recording(name, P, S, Z, calls, fresh, pilot)


@pytest.fixture(scope="module")
def recordings() -> dict[str, Recording]:
    return {name: _record(name) for name in SCENARIOS}


def _same(a: float, b: float) -> bool:
    return a == b or (a != a and b != b)


def _replay(calls: list[Call], P: np.ndarray, S: np.ndarray, Z: np.ndarray) -> str | None:
    """Feed the calls to pilot_step; None if all outputs are equal, else the first mismatch."""
    inc, sig = np.empty(INC_SIZE), np.empty(SIG_SIZE)
    cmd = np.empty(8)
    inc_names = [f.name for f in Inceptors.__dataclass_fields__.values()]
    for k, c in enumerate(calls):
        meas = np.array([c.meas[n] for n in MEASUREMENTS])
        pilot_step(meas, c.meas["track_deg"], command_array(c.cmd, cmd), P, S, Z, inc, sig)
        for names, got, want in ((inc_names, inc, c.inc), (SIGNAL_KEYS, sig, c.sig)):
            for name, x, y in zip(names, got.tolist(), want, strict=True):
                if not _same(x, y):
                    return f"call {k}: {name}: kernel {x!r}, reference {y!r}"
    return None


def _assert_state_equal(S: np.ndarray, pilot: Pilot) -> None:
    """The kernel's state equals the reference pilot's (packed afresh), rings rotated."""
    _, S_ref, _ = pack_pilot(pilot, 0)
    heads = (S_PITCH_DL_HEAD, S_ROLL_DL_HEAD, S_PEDAL_DL_HEAD)
    for i in range(S_BUF):
        if i not in (S_CALLS, *heads):
            assert _same(S[i], S_ref[i]), f"state slot {i}: kernel {S[i]!r}, ref {S_ref[i]!r}"
    off = S_BUF
    for head, b in zip(heads, (pilot.pitch.delay.buf, pilot.roll.delay.buf,
                               pilot.pedal_delay.buf), strict=True):
        n = len(b)
        ring = S[off:off + n]
        h = int(S[head])
        rotated = np.concatenate([ring[h:], ring[:h]]).tolist()
        assert all(_same(x, y) for x, y in zip(rotated, b, strict=True)), f"ring at {off}"
        off += n


@pytest.mark.parametrize("name", SCENARIOS)
def test_kernel_replays_the_reference_pilot_bit_for_bit(recordings, name):
    rec = recordings[name]
    P, S, Z = rec.P.copy(), rec.S.copy(), rec.Z
    assert rec.calls, "the pilot never ran"
    assert len(rec.calls) <= len(Z)
    mismatch = _replay(rec.calls, P, S, Z)
    assert mismatch is None, f"{name}: {mismatch}"
    assert S[S_CALLS] == len(rec.calls)
    _assert_state_equal(S, rec.final)


def test_the_scenarios_reach_the_task_branches(recordings):
    hit = {name: rec.labels for name, rec in recordings.items()}
    union = set().union(*hit.values())
    # each scenario: the first step's initialisation, the track loop on the ground
    # track, the task's first frame without one, the speed loop
    for name, labels in hit.items():
        for label in ("first_step", "track_ground", "drift_first_seen", "track_no_ground",
                      "bank_smoothed", "speed_loop", "hdot_rate_limited"):
            assert label in labels, f"{name}: {label} never ran"
    # the wing-down's bank and full wheel, the go-around's throttle
    for label in ("phi_cmd_given", "bank_deliberate", "wheel_override", "throttle_override",
                  "wheel_stop"):
        assert label in hit["ils_wing_down"], f"ils_wing_down: {label} never ran"
    assert "no_track_no_phi" in union  # the touchdown frame: no track, no bank asked
    # long runs cross the 4096-row remnant block
    assert max(len(r.calls) for r in recordings.values()) > Pilot._REMNANT_BLOCK


def test_pack_does_not_touch_the_pilot(recordings):
    pilot = copy.deepcopy(recordings["ils_flare"].final)
    state = pilot.rng.bit_generator.state
    z_i, prev = pilot._z_i, dict(pilot.prev)
    bufs = list(pilot.pitch.delay.buf)
    pack_pilot(pilot, 10_000)
    assert pilot.rng.bit_generator.state == state
    assert (pilot._z_i, pilot.prev, list(pilot.pitch.delay.buf)) == (z_i, prev, bufs)


def test_one_ulp_in_a_gain_is_caught(recordings):
    rec = recordings["ils_flare"]
    P = rec.P.copy()
    P[P_K_HDOT] = np.nextafter(P[P_K_HDOT], np.inf)
    mismatch = _replay(rec.calls, P, rec.S.copy(), rec.Z)
    assert mismatch is not None and "kernel" in mismatch


# --------------------------------------------------------------------------- synthetic


def _synthetic_calls(n: int, seed: int, vt0: float) -> list[tuple[dict[str, float], Command]]:
    """Hand-made measurement and command sequences that push every branch and limit.

    Blocks of 200 steps, each with its own kind of command (bank, track, none, wheel,
    throttle) and its own measurement trouble (no ground track, no heading, neither,
    big normal load for the stick stops, big sideslip for the pedal stops, airspeed far
    above and below the command).
    """
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        block, j = divmod(k, 200)
        kind = block % 7
        meas = {name: 0.0 for name in MEASUREMENTS}
        meas.update(
            theta_rad=0.05 * math.sin(0.05 * k) + 0.01 * rng.standard_normal(),
            q_rad_s=0.02 * rng.standard_normal(),
            phi_rad=0.3 * math.sin(0.02 * k),
            p_rad_s=0.05 * rng.standard_normal(),
            psi_rad=0.5 + 0.1 * math.sin(0.01 * k),
            vt_fps=vt0 + 15.0 * math.sin(0.004 * k) + rng.standard_normal(),
            h_dot_fps=-10.0 + 3.0 * rng.standard_normal(),
            n_z_g=1.0 + 0.1 * rng.standard_normal(),
            beta_rad=0.01 * rng.standard_normal(),
        )
        track = math.degrees(meas["psi_rad"]) + 5.0 + rng.standard_normal()
        cmd = Command(h_dot_cmd_fps=-11.0 + 20.0 * math.sin(0.03 * k), vt_cmd_fps=vt0)
        if kind == 0:  # a bank asked for, then wheel with it
            cmd.phi_cmd_deg = 25.0 * math.sin(0.01 * j)
            if j >= 100:
                cmd.wheel_deg = 70.0 * math.sin(0.05 * j)  # beyond the stops
        elif kind == 1:  # track loop; the ground track missing, then the heading
            cmd.track_cmd_deg = 400.0 * math.sin(0.003 * k)  # wraps, beyond +-180
            if j < 100:
                track = math.nan
            else:
                meas["psi_rad"] = math.nan
        elif kind == 2:  # no track, no bank: wings level; stick to the stops
            meas["n_z_g"] = 30.0 * math.sin(0.1 * j)
            meas["theta_rad"] = -0.8 if j < 150 else 0.8  # held off: the trim to its limit
        elif kind == 3:  # the open-loop throttle, beyond 0..1
            cmd.track_cmd_deg = 10.0
            cmd.throttle = 1.5 * math.sin(0.05 * j)
            cmd.pitch_bias_deg = 5.0
            cmd.path_gain_scale = 0.5
        elif kind == 4:  # speed far below then far above the command (the integral to its
            # limit, the speed below the 50 ft/s floor); big sideslip
            cmd.track_cmd_deg = 350.0
            meas["vt_fps"] = vt0 + (-3000.0 if j < 100 else 3000.0) + rng.standard_normal()
            meas["beta_rad"] = 0.5 * math.sin(0.05 * j)
        elif kind == 5:  # vertical speed far off the command: theta integrator to its limit
            cmd.h_dot_cmd_fps = 200.0 if j < 100 else -200.0
            meas["h_dot_fps"] = -300.0 if j < 100 else 300.0
            cmd.track_cmd_deg = 0.0
        else:  # the track loop with a steady drift, the speed at the command
            cmd.track_cmd_deg = math.degrees(meas["psi_rad"]) + 30.0
            meas["vt_fps"] = vt0
        meas["track_deg"] = track
        out.append((meas, cmd))
    return out


def _run_both(pilot: Pilot, seq: list[tuple[dict[str, float], Command]],
              warmup: int = 0) -> tuple[set[str], Pilot]:
    """``warmup`` steps on the reference alone, then pack and run both; assert equality."""
    ref = copy.deepcopy(pilot)
    for meas, cmd in seq[:warmup]:
        ref.step(meas, cmd)
    P, S, Z = pack_pilot(ref, len(seq) - warmup)
    calls: list[Call] = []
    ref.step = _recorder(ref, calls)
    for meas, cmd in seq[warmup:]:
        ref.step(meas, cmd)
    del ref.step
    mismatch = _replay(calls, P, S, Z)
    assert mismatch is None, mismatch
    _assert_state_equal(S, ref)
    return set().union(*(c.labels for c in calls)), ref


def test_synthetic_inputs_reach_every_branch_and_limit(recordings):
    rec = recordings["ils_standard"]
    vt0 = rec.calls[0].cmd.vt_cmd_fps
    labels, _ = _run_both(rec.fresh, _synthetic_calls(7 * 200 * 3, 5, vt0))
    wanted = set(_BRANCH_LINES) - {"track_seen_only"} | {
        "stick_stop", "wheel_stop", "pedal_stop", "theta_int_limit", "pitch_trim_limit",
        "roll_trim_limit", "throttle_cmd_limit", "hdot_rate_limited", "deadband_above",
        "deadband_below", "deadband_inside", "v_int_limit",
    }
    assert wanted <= labels, f"never reached: {sorted(wanted - labels)}"


def test_pack_mid_run_continues_the_reference(recordings):
    # packed after 4090 steps: 6 rows left of the pilot's remnant block, then a new one;
    # the prev entries, drift, trims and delay rings all mid-flight
    rec = recordings["ils_standard"]
    seq = _synthetic_calls(4400, 7, rec.calls[0].cmd.vt_cmd_fps)
    _, ref = _run_both(rec.fresh, seq, warmup=4090)
    assert ref._z_i < 4096 - 6


def test_no_delay_pilot(recordings):
    # a pilot with no transport delay: the delays pass their input straight through
    rec = recordings["ils_flare"]
    fresh = rec.fresh
    params = replace(fresh.params, delay_s=0.0, lead_delay_s_per_s=0.0)
    pilot = Pilot(fresh.gains, params, fresh.dt_s, fresh.stick_lb_per_in, fresh.throttle_trim,
                  fresh.stick_limits_in)
    assert not (pilot.pitch.delay.buf or pilot.roll.delay.buf or pilot.pedal_delay.buf)
    _run_both(pilot, _synthetic_calls(1400, 9, rec.calls[0].cmd.vt_cmd_fps))


def test_no_heading_and_no_ground_track(recordings):
    # neither heading nor ground track: the reference flies the NaN it sees (and keeps
    # it in its lags from then on); the kernel follows it, NaN for NaN
    rec = recordings["ils_standard"]
    seq = _synthetic_calls(230, 11, rec.calls[0].cmd.vt_cmd_fps)
    for meas, cmd in seq[-10:]:
        cmd.track_cmd_deg, cmd.phi_cmd_deg, cmd.wheel_deg = 20.0, None, None
        meas["psi_rad"] = meas["track_deg"] = math.nan
    labels, ref = _run_both(rec.fresh, seq)
    assert "track_seen_only" in labels and math.isnan(ref.phi_smooth.y)
