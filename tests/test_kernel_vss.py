"""The compiled VSS laws (vsim/sim/kernels/vss.py) give the reference's bits.

Each ILS scenario is run on the reference loop with the lateral law's ``frame``/``inner``
recorded; the recorded inputs are
replayed through the kernels (packed from the same objects before the run) and every
output compared with ``==`` (NaN with NaN, and the sign of zero too). Branches no
scenario reaches (the aileron lag's limited sub-steps at full wheel from rest, surface
saturation) get synthetic inputs fed to a fresh
reference object and the kernel alike.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import vsim.sim.runner
from vsim.sim.kernels import vss
from vsim.sim.scenario import load_scenario
from vsim.targets.aileron_lag import LAG_P_KA_E, LAG_P_KR_R
from vsim.vss.feedback import SIGNAL_NAMES, LateralGains, ResponseFeedback, _inceptor
from vsim.vss.sensors import SensorSpec

pytestmark = pytest.mark.slow  # four full approaches: ~15 s

SCENARIOS = ("ils_standard", "ils_offset_sturn", "ils_wing_down", "ils_flare")
ROOT = Path(__file__).resolve().parents[1]
#: run() on its Python loop (the reference), where it also has a compiled one
REFERENCE_LOOP = ({"engine": "python"}
                  if "engine" in inspect.signature(vsim.sim.runner.run).parameters else {})
def same(a: float, b: float) -> bool:
    """Bit-level agreement of two floats: ``==`` with the sign of zero, NaN equal NaN."""
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


class _Inc:
    """Inceptors with only the two attributes the lateral law reads."""

    def __init__(self, wheel_deg: float, pedal_in: float) -> None:
        self.wheel_deg, self.pedal_in = wheel_deg, pedal_in


def lag_branch_recorder(rf: ResponseFeedback, branches: list[bool]) -> None:
    """Wrap ``rf``'s aileron lag: append True for a step in the limited (sub-step) branch.

    The condition is AileronLag.step's own, on its map for ``rf.dt_s`` (bookkeeping only;
    the kernel's results are checked against the reference's, not against this).
    """
    lag = rf._lag
    ka_e, ka_r, kr_e, kr_r = lag.parameters(rf.dt_s)[LAG_P_KA_E:LAG_P_KR_R + 1]
    orig = lag.step

    def step(cmd: float, dt: float) -> float:
        ae, ar = abs(lag.pos - cmd), abs(lag.rate)
        linear = (ka_e * ae + ka_r * ar < lag.accel_limit * (1.0 - 1e-9)
                  and kr_e * ae + kr_r * ar < lag.rate_limit * (1.0 - 1e-9))
        branches.append(not linear)
        return orig(cmd, dt)

    lag.step = step


@dataclass
class Recording:
    """One reference run's VSS calls, in call order, and the kernels' arrays packed before it."""

    name: str
    lat: tuple[np.ndarray, np.ndarray, np.ndarray]
    events: list[tuple] = field(default_factory=list)
    lag_limited: list[bool] = field(default_factory=list)
    n_in: int = 1


def record(name: str) -> Recording:
    """Run scenario ``name`` on the reference loop, recording the VSS laws' calls."""
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    st = vsim.sim.runner.prepare(scenario)
    rf, n_in = st.lateral, int(st.frame_steps)
    n_frames = int(round(scenario.duration_s / (st.dt_s * n_in))) + 1
    rec = Recording(name, vss.pack_lateral(rf, n_frames * n_in, n_in), n_in=n_in)
    ev = rec.events
    lag_branch_recorder(rf, rec.lag_limited)
    frame0, inner0 = rf.frame, rf.inner

    def frame(inc: Any, n_steps: int) -> None:
        frame0(inc, n_steps)
        ev.append(("frame", _inceptor(inc, "wheel_deg"), _inceptor(inc, "pedal_in"), n_steps,
                   list(rf._da_m), list(rf._ff_a), list(rf._ff_r), rf._dr_m, rf._wheel_lb,
                   rf._pedal_lb))

    def inner(j: int, beta: float, p: float, r: float) -> tuple[float, float]:
        out = inner0(j, beta, p, r)
        sig = None
        if j == 0:
            assert tuple(rf.signals) == SIGNAL_NAMES
            sig = tuple(rf.signals.values())
        ev.append(("inner", j, beta, p, r, out, sig))
        return out

    rf.frame, rf.inner = frame, inner
    th = vsim.sim.runner.run(scenario, setup=st, **REFERENCE_LOOP)
    assert th.complete, th.failure
    return rec


def replay(rec: Recording, lat: tuple | None = None) -> str | None:
    """Feed the recorded calls to the kernels; the first disagreement, or None."""
    P, S, Z = (a.copy() for a in (lat or rec.lat))
    sig = np.zeros(vss.LAT_N_SIG)
    counts = dict.fromkeys(("frame", "inner"), 0)

    def bad(kind: str, what: str, got: Any, want: Any) -> str:
        return f"{rec.name}: {kind} call {counts[kind]}: {what}: kernel {got!r} != ref {want!r}"

    for e in rec.events:
        kind = e[0]
        if kind == "frame":
            _, wheel, pedal, n, da_m, ff_a, ff_r, dr_m, wheel_lb, pedal_lb = e
            vss.lat_frame(wheel, pedal, n, P, S)
            for j in range(n):
                i = vss.LAT_S_ARR + 3 * j
                for k, (what, want) in enumerate((("da_m", da_m), ("ff_a", ff_a),
                                                  ("ff_r", ff_r))):
                    if not same(S[i + k], want[j]):
                        return bad(kind, f"{what}[{j}]", S[i + k], want[j])
            for what, slot, want in (("dr_m", vss.LAT_S_DR_M, dr_m),
                                     ("wheel_lb", vss.LAT_S_WHEEL_LB, wheel_lb),
                                     ("pedal_lb", vss.LAT_S_PEDAL_LB, pedal_lb)):
                if not same(S[slot], want):
                    return bad(kind, what, S[slot], want)
        else:
            _, j, beta, p, r, out, want_sig = e
            got = vss.lat_inner(j, beta, p, r, P, S, Z, sig)
            for what, g, w in zip(("aileron_cmd", "rudder_cmd"), got, out, strict=True):
                if not same(g, w):
                    return bad(kind, what, g, w)
            if want_sig is not None:
                for what, g, w in zip(SIGNAL_NAMES, sig, want_sig, strict=True):
                    if not same(g, w):
                        return bad(kind, what, float(g), w)
        counts[kind] += 1
    return None


@pytest.fixture(scope="module")
def recordings() -> dict[str, Recording]:
    return {name: record(name) for name in SCENARIOS}


@pytest.mark.parametrize("name", SCENARIOS)
def test_ils_runs_replay_bit_for_bit(recordings: dict[str, Recording], name: str) -> None:
    rec = recordings[name]
    kinds = {e[0] for e in rec.events}
    assert kinds == {"frame", "inner"}
    assert replay(rec) is None


def test_ils_runs_branches(recordings: dict[str, Recording]) -> None:
    """What the four approaches reach (the synthetic cases below cover the rest)."""
    n_in = recordings["ils_standard"].n_in
    for rec in recordings.values():
        inner = [e for e in rec.events if e[0] == "inner"]
        assert {e[1] for e in inner} == set(range(n_in))  # j == 0 (signals) and j > 0
        assert len(inner) > 2 * 4096  # the sensor noise refilled across blocks
        # the lag's one-map step, and its limited sub-steps (large wheel moves)
        assert any(rec.lag_limited) and not all(rec.lag_limited)


def test_one_ulp_in_p_is_seen(recordings: dict[str, Recording]) -> None:
    """The comparison is sharp: one ulp in one parameter of the law shows."""
    rec = recordings["ils_standard"]
    P, S, Z = rec.lat
    k = vss.LAT_P_K + 1  # ka_beta, a feedback gain every inner() uses
    assert P[k] != 0.0
    P2 = P.copy()
    P2[k] = np.nextafter(P[k], np.inf)
    miss = replay(rec, lat=(P2, S, Z))
    assert miss is not None and "inner call" in miss


# --- synthetic cases ----------------------------------------------------------------------

GAINS = LateralGains(ga=0.9, ka_beta=0.3, ka_p=0.08, ka_r=-0.2, gr=1.1, kr_beta=-0.5,
                     kr_p=0.02, kr_r=0.6, gr_a=0.15)
WHEEL_STEPS = (0.0, 60.0, 60.0, 60.0, -60.0, -60.0, 90.0, 15.0, -0.0, float("nan"), -75.0,
               30.0, 0.0, 0.0)
PEDAL_STEPS = (0.0, 0.0, 3.5, -2.0, -5.0, 1.0, 0.0, float("nan"), 0.5, 0.0, 0.0, -3.5, 0.0,
               0.0)


def _lateral_case(rf: ResponseFeedback, frames: list[tuple[float, float, int]],
                  seed: int, warm_frames: int = 0) -> list[bool]:
    """Frames of ``(wheel, pedal, n)`` through ``rf`` and the kernel; lag branches taken.

    ``warm_frames`` of them go through the reference alone first (the kernel is packed
    after them: mid-block noise, a primed sensor, a frame under way).
    """
    rng = np.random.default_rng(seed)
    truth = rng.normal(0.0, 0.05, (sum(n for _, _, n in frames), 3))
    t = 0
    branches: list[bool] = []
    lag_branch_recorder(rf, branches)
    n_in = max(n for _, _, n in frames)
    for wheel, pedal, n in frames[:warm_frames]:
        rf.frame(_Inc(wheel, pedal), n)
        for j in range(n):
            rf.inner(j, *truth[t])
            t += 1
    P, S, Z = vss.pack_lateral(rf, truth.shape[0] - t, n_in)
    sig = np.zeros(vss.LAT_N_SIG)
    for f, (wheel, pedal, n) in enumerate(frames[warm_frames:]):
        rf.frame(_Inc(wheel, pedal), n)
        vss.lat_frame(wheel, pedal, n, P, S)
        for j in range(n):
            beta, p, r = truth[t]
            t += 1
            want = rf.inner(j, beta, p, r)
            got = vss.lat_inner(j, beta, p, r, P, S, Z, sig)
            where = f"frame {f} step {j}"
            assert all(same(g, w) for g, w in zip(got, want, strict=True)), (where, got, want)
            if j == 0:
                for nm, g in zip(SIGNAL_NAMES, sig, strict=True):
                    assert same(g, rf.signals[nm]), (where, nm, float(g), rf.signals[nm])
    assert same(S[vss.LAT_S_LAG_POS], rf._lag.pos) and same(S[vss.LAT_S_LAG_RATE], rf._lag.rate)
    return branches


def _rf(**kw: Any) -> ResponseFeedback:
    return ResponseFeedback(GAINS, math.radians(20.0), math.radians(25.0), 1.0 / 120.0,
                            **{"aileron_trim_rad": 0.01, "rudder_trim_rad": -0.02,
                               "aileron_limit_rad": 0.2, "rudder_limit_rad": 0.25,
                               "seed": 7, **kw})


def test_lateral_full_wheel_steps_limited_lag_and_saturation() -> None:
    frames = [(w, p, 4) for w, p in zip(WHEEL_STEPS, PEDAL_STEPS, strict=True)] * 3
    rf = _rf(aileron_limit_rad=0.05, rudder_limit_rad=0.04)
    sats = []
    inner0 = rf.inner

    def inner(j: int, *a: float) -> tuple[float, float]:
        out = inner0(j, *a)
        if j == 0:
            sats.append((rf.signals["vss/aileron_saturated"], rf.signals["vss/rudder_saturated"]))
        return out

    rf.inner = inner
    branches = _lateral_case(rf, frames, seed=1)
    assert any(branches) and not all(branches)  # both of the lag's branches ran
    assert {a for a, _ in sats} == {0.0, 1.0} and {r for _, r in sats} == {0.0, 1.0}


def test_lateral_without_lag_quiet_and_long_frames() -> None:
    frames = [(w, p, 7) for w, p in zip(WHEEL_STEPS, PEDAL_STEPS, strict=True)]
    branches = _lateral_case(_rf(aileron_lag=False), frames, seed=2)
    assert branches == []  # the lag is not in the path
    _lateral_case(_rf(sensors=SensorSpec().quiet()), frames, seed=3)
    _lateral_case(_rf(sensors=SensorSpec(0.0, 0.0, 1e-3, 2e-3)), frames, seed=4)


def test_lateral_packed_mid_run_continues() -> None:
    """Packed after 1200 steps (mid noise block, lag moving, frame in S) it carries on."""
    frames = [(w, p, 4) for w, p in zip(WHEEL_STEPS, PEDAL_STEPS, strict=True)] * 25
    branches = _lateral_case(_rf(), frames, seed=5, warm_frames=300)
    assert any(branches)
    # across a noise-block boundary: 4096 = 1024 frames of 4, packed just before it
    frames = [(20.0 * math.sin(0.05 * k), 0.1, 4) for k in range(1100)]
    _lateral_case(_rf(), frames, seed=6, warm_frames=1020)


def test_lateral_nan_host_state() -> None:
    frames = [(10.0, 0.0, 4)] * 3
    rf = _rf()
    P, S, Z = vss.pack_lateral(rf, 12, 4)
    sig = np.zeros(vss.LAT_N_SIG)
    for f, (wheel, pedal, n) in enumerate(frames):
        rf.frame(_Inc(wheel, pedal), n)
        vss.lat_frame(wheel, pedal, n, P, S)
        for j in range(n):
            x = (0.01, float("nan") if f == 1 else 0.02, 0.0)
            want = rf.inner(j, *x)
            got = vss.lat_inner(j, *x, P, S, Z, sig)
            assert all(same(g, w) for g, w in zip(got, want, strict=True)), (f, j, got, want)


def test_lateral_kernel_guards() -> None:
    rf = _rf()
    P, S, Z = vss.pack_lateral(rf, 2, 2)
    sig = np.zeros(vss.LAT_N_SIG)
    with pytest.raises(IndexError):
        vss.lat_frame(0.0, 0.0, 3, P, S)  # more steps than packed room
    vss.lat_frame(0.0, 0.0, 2, P, S)
    with pytest.raises(IndexError):
        vss.lat_inner(2, 0.0, 0.0, 0.0, P, S, Z, sig)  # beyond the frame
    vss.lat_inner(0, 0.0, 0.0, 0.0, P, S, Z, sig)
    vss.lat_inner(1, 0.0, 0.0, 0.0, P, S, Z, sig)
    vss.lat_frame(0.0, 0.0, 2, P, S)
    with pytest.raises(IndexError):
        vss.lat_inner(0, 0.0, 0.0, 0.0, P, S, Z, sig)  # the noise is used up
    before = (rf._sensors._z_i, rf._lag.pos, rf._lag._key)
    vss.pack_lateral(rf, 10_000, 4)
    assert (rf._sensors._z_i, rf._lag.pos, rf._lag._key) == before
