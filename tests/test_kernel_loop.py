"""The compiled loop (vsim.sim.kernels.loop) against the reference loop: whole runs, bit for bit.

A run's numbers must not depend on which loop flew it: every logged signal, every
event and the run's outcome are compared with ``==`` (NaN equal to NaN), for each
ILS scenario shipped at its full length, a run the safety pilot stops, and a run
whose host goes non-finite midway.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from vsim.sim.runner import prepare, run
from vsim.sim.scenario import load_scenario

ILS = sorted(p.name for p in (ROOT / "scenarios").glob("ils_*.toml"))


def _both(scenario, host_wrapper=None):  # noqa: ANN001, ANN202
    out = []
    for engine in ("python", "auto"):
        st = prepare(scenario)
        if host_wrapper is not None:
            st = dataclasses.replace(st, host=host_wrapper(st.host))
        out.append(run(scenario, setup=st, engine=engine))
    return out


def assert_same_run(ref, fast) -> None:  # noqa: ANN001
    assert ref.meta["loop"] == "python"
    assert fast.meta["loop"] == "compiled"
    assert (ref.complete, ref.failure) == (fast.complete, fast.failure)
    assert np.array_equal(ref.t_s, fast.t_s)
    assert sorted(ref.signals) == sorted(fast.signals)
    for name, a in ref.signals.items():
        b = fast.signals[name]
        if not np.array_equal(a, b, equal_nan=True):
            i = int(np.flatnonzero(~((a == b) | (np.isnan(a) & np.isnan(b))))[0])
            pytest.fail(f"{name} differs first at row {i} (t = {ref.t_s[i]:.4f} s): "
                        f"{a[i]!r} reference, {b[i]!r} compiled")
    assert [(e.t_s, e.kind, e.message) for e in ref.events] == \
        [(e.t_s, e.kind, e.message) for e in fast.events]
    same = {k: v for k, v in ref.meta.items() if k not in ("wall_s", "loop")}
    assert same == {k: v for k, v in fast.meta.items() if k not in ("wall_s", "loop")}


@pytest.mark.slow
@pytest.mark.parametrize("name", ILS)
def test_ils_scenario_same_bits(name: str) -> None:
    """Each shipped ILS pass, to its end (touchdown or go-around), on both loops."""
    ref, fast = _both(load_scenario(ROOT / "scenarios" / name))
    assert len(ref) > 1000  # the whole approach, not a stub
    assert_same_run(ref, fast)


def test_safety_trip_same_bits() -> None:
    """A bank limit the wing-down pass exceeds: the trip, its message and after it."""
    sc = load_scenario(ROOT / "scenarios" / "ils_wing_down.toml")
    sc = dataclasses.replace(sc, safety=dataclasses.replace(sc.safety, phi_max_deg=4.0))
    ref, fast = _both(sc)
    trips = [e for e in ref.events if e.kind == "disengage"]
    assert trips and "safety pilot: bank" in trips[0].message
    assert_same_run(ref, fast)


class FaultyHost:
    """A host whose reads after the first ``after`` come through ``fault`` (a failed host).

    ``fault(m)`` returns what the read gives instead, or raises.
    """

    def __init__(self, host, after: int, fault) -> None:  # noqa: ANN001
        self._host, self._left, self._fault = host, after, fault

    def __getattr__(self, name: str):  # noqa: ANN204
        return getattr(self._host, name)

    def read(self) -> np.ndarray:
        m = self._host.read()
        self._left -= 1
        return self._fault(m) if self._left < 0 else m


def _nan_theta(m: np.ndarray) -> np.ndarray:
    m = m.copy()
    m[0] = math.nan
    return m


def test_host_failure_same_partial_history() -> None:
    """A host that goes NaN midway: the same partial history and failure on both loops."""
    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=30.0)
    ref, fast = _both(sc, lambda h: FaultyHost(h, 500, _nan_theta))
    assert not ref.complete and "not finite" in ref.failure
    assert len(ref) == 500
    assert_same_run(ref, fast)


def test_engine_refused() -> None:
    from vsim.core.errors import VsimError

    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=1.0)
    with pytest.raises(VsimError, match="engine 'fast': allowed auto, python"):
        run(sc, engine="fast")


def test_scripted_scenario_flies_reference_loop() -> None:
    """A scripted-input scenario is not the ILS task's: the reference loop flies it."""
    th = run(load_scenario(ROOT / "scenarios" / "long_step_case4.toml", duration_s=2.0))
    assert th.meta["loop"] == "python"


@pytest.mark.parametrize("aircraft", ["c310", "linear"])
def test_other_hosts_same_bits(aircraft: str) -> None:
    """A stock JSBSim host and the linear host: the compiled loop touches a host only
    through read/command/inner_io, so any host gives the same bits on both loops."""
    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=60.0)
    if aircraft == "linear":  # the linear host has no turbulence model
        sc = dataclasses.replace(sc, wind=dataclasses.replace(sc.wind, turbulence="none"))
    sc = dataclasses.replace(sc, aircraft=aircraft)
    ref, fast = _both(sc)
    assert ref.meta["aircraft"] == aircraft
    assert_same_run(ref, fast)


def test_other_frame_rate_late_engage_and_a_following_trip_same_bits() -> None:
    """A 60 Hz frame, the VSS engaged at 5 s, and a following-error bar it trips."""
    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=40.0,
                       frame_hz=60.0)
    sc = dataclasses.replace(
        sc, long=dataclasses.replace(sc.long, engage_s=5.0),
        safety=dataclasses.replace(sc.safety, theta_error_max_deg=0.05))
    ref, fast = _both(sc)
    kinds = [e.kind for e in ref.events]
    assert "engage" in kinds and ref.meta["frame_steps"] == 2
    assert any(e.message.startswith("safety pilot: following error") for e in ref.events)
    assert_same_run(ref, fast)


def test_a_setup_flies_the_compiled_loop_once() -> None:
    """The compiled loop leaves the setup's pilot and laws at their start, where the
    reference loop advances them: flying them again would part the loops, so it is refused."""
    from vsim.core.errors import VsimError

    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=2.0)
    st = prepare(sc)
    run(sc, setup=st)
    st.host.reset()
    with pytest.raises(VsimError, match="prepare\\(\\) a new setup"):
        run(sc, setup=st)


def test_a_host_reading_too_few_measurements_stops_the_run() -> None:
    """The kernels index the measurements unchecked: a short read is a clear failure."""

    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=2.0)
    st = prepare(sc)
    th = run(sc, setup=dataclasses.replace(st, host=FaultyHost(st.host, 0, lambda m: m[:21])))
    assert not th.complete and "the host reads 21 measurements" in th.failure


def test_run_interrupted_crosses_a_process() -> None:
    import pickle

    from vsim.sim.runner import RunInterrupted

    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=1.0)
    th = run(sc)
    back = pickle.loads(pickle.dumps(RunInterrupted(th, Path("/tmp/x"))))
    assert isinstance(back, KeyboardInterrupt)
    assert back.saved_to == Path("/tmp/x") and len(back.history) == len(th)
