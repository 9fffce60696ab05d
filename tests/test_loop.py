"""The one loop (vsim.sim.kernels.loop): every slot occupant, every way a run stops.

The physics of each law is checked in its own test file; here: that the loop hands
each occupant what it should, that a setup flies again from the same start, and that
a failed host, a Ctrl-C or a short read ends the run with the rows flown.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, FaultyHost

from vsim.core.flight import MEASUREMENTS
from vsim.sim.runner import prepare, run
from vsim.sim.scenario import load_scenario
from vsim.sim.slots import ScriptedPilot

ILS = ROOT / "scenarios" / "ils_standard.toml"
STEP = ROOT / "scenarios" / "long_step_case4.toml"


def _same(a, b) -> None:  # noqa: ANN001
    """Two histories with the same rows, signals and events, bit for bit."""
    assert (a.complete, a.failure) == (b.complete, b.failure)
    assert np.array_equal(a.t_s, b.t_s)
    assert sorted(a.signals) == sorted(b.signals)
    for name, x in a.signals.items():
        assert np.array_equal(x, b.signals[name], equal_nan=True), name
    assert [(e.t_s, e.kind, e.message) for e in a.events] == \
        [(e.t_s, e.kind, e.message) for e in b.events]


def test_a_setup_flies_again_from_the_same_start() -> None:
    """The loop copies the compiled laws' state: nothing of one run leaks into the next
    (calibration flies one setup for every manoeuvre)."""
    sc = load_scenario(ILS, duration_s=20.0)
    st = prepare(sc)
    first = run(sc, setup=st)
    # a host trimmed anew (a reset one restores its state to 1e-14, not to the bit)
    _same(first, run(sc, setup=dataclasses.replace(st, host=prepare(sc).host)))


def test_a_setup_flown_again_starts_where_it_ended_and_a_reset_one_on_the_same_draws(
        ) -> None:
    """run's ``setup``: the host is left where the flight ended; after its reset the same
    turbulence and the same remnant are flown (the trim seeds JSBSim's turbulence again,
    the compiled pilot flies a copy of its draws), the bits off by the re-trim's."""
    sc = load_scenario(ILS, duration_s=20.0)
    st = prepare(sc)
    first = run(sc, setup=st)
    again = run(sc, setup=st)
    # the last row is logged before its frame is stepped: the next run reads that state
    assert again["world/h_agl_ft"][0] == first["world/h_agl_ft"][-1]
    assert first["world/h_agl_ft"][0] - again["world/h_agl_ft"][0] > 100.0  # 20 s descended
    st.host.reset()
    reset = run(sc, setup=st)
    assert len(reset.t_s) == len(first.t_s)
    # other draws would differ by their own size; the re-trim's last bits grow to ~1e-12
    for name in ("gust/v_fps", "pilot/remnant_lb", "host/theta_deg"):
        x, y = first[name], reset[name]
        assert np.max(np.abs(y - x)) <= 1e-9 * np.max(np.abs(x)), name


def test_safety_trip_hands_over_to_the_direct_elevator() -> None:
    """A bank limit the wing-down pass exceeds: the trip's event, and the VSS off after it."""
    sc = load_scenario(ROOT / "scenarios" / "ils_wing_down.toml")
    sc = dataclasses.replace(sc, safety=dataclasses.replace(sc.safety, phi_max_deg=4.0))
    th = run(sc)
    trips = [e for e in th.events if e.kind == "disengage"]
    assert trips and "safety pilot: bank" in trips[0].message
    after = th.t_s >= trips[0].t_s
    assert np.all(th["vss/engaged"][after] == 0.0)
    assert np.all(th["vss/engaged"][(th.t_s > 1.0) & ~after] == 1.0)
    phi = np.abs(th["host/phi_deg"])
    i = int(np.flatnonzero(after)[0])
    assert phi[i] > 4.0 and phi[i - 1] <= 4.0  # the frame the limit was passed


def _nan_theta(m: np.ndarray) -> np.ndarray:
    m = m.copy()
    m[0] = math.nan
    return m


def test_host_failure_keeps_the_rows_before_it() -> None:
    sc = load_scenario(ILS, duration_s=30.0)
    st = prepare(sc)
    th = run(sc, setup=dataclasses.replace(st, host=FaultyHost(st.host, 500, _nan_theta)))
    assert not th.complete and "not finite at t = 16.667 s" in th.failure
    assert len(th) == 500 and np.all(np.isfinite(th["host/theta_deg"]))


def test_a_host_reading_too_few_measurements_stops_the_run() -> None:
    """The kernels index the measurements unchecked: a short read is a clear failure."""
    sc = load_scenario(ILS, duration_s=2.0)
    st = prepare(sc)
    th = run(sc, setup=dataclasses.replace(st, host=FaultyHost(st.host, 0, lambda m: m[:21])))
    assert not th.complete and "the host reads 21 measurements" in th.failure


# the c310 flies 60 s of JSBSim (about 11 s); the linear host flies the same task in the fast
# lane, and tests/test_host_stock.py flies the c310 itself
@pytest.mark.parametrize("aircraft", [pytest.param("c310", marks=pytest.mark.slow), "linear"])
def test_other_hosts_fly_the_approach(aircraft: str) -> None:
    """A stock JSBSim host and the linear host fly the ILS task to its gates."""
    sc = load_scenario(ILS, duration_s=60.0)
    if aircraft == "linear":  # the linear host has no turbulence model
        sc = dataclasses.replace(sc, wind=dataclasses.replace(sc.wind, turbulence="none"))
    th = run(dataclasses.replace(sc, aircraft=aircraft))
    assert th.complete and th.meta.aircraft == aircraft and len(th) == 1801
    # the VSS makes the host follow the model's pitch: the error a twentieth of the motion
    # (c310 0.25 deg rms of 7.7 deg; the linear host 0.0002 of 1.4)
    theta_m = th["model/theta_deg"]
    assert np.ptp(theta_m) > 1.0
    assert np.sqrt(np.mean(th["error/theta_deg"] ** 2)) < 0.05 * np.ptp(theta_m)


def test_other_frame_rate_late_engage_and_a_following_trip() -> None:
    """A 60 Hz frame, the VSS engaged at 5 s, and a following-error bar it trips."""
    sc = load_scenario(ILS, duration_s=40.0, frame_hz=60.0)
    sc = dataclasses.replace(
        sc, long=dataclasses.replace(sc.long, engage_s=5.0),
        safety=dataclasses.replace(sc.safety, theta_error_max_deg=0.05))
    th = run(sc)
    engage = [e.t_s for e in th.events if e.kind == "engage"]
    assert engage == [5.0] and th.meta.frame_steps == 2
    trip = [e for e in th.events if e.message.startswith("safety pilot: following error")]
    assert trip and trip[0].t_s > 5.0
    assert np.all(th["vss/engaged"][th.t_s < 5.0] == 0.0)


class _PythonScript(ScriptedPilot):
    """The scenario's script, answered frame by frame from Python (not as a table)."""

    def __init__(self, inner: ScriptedPilot) -> None:
        self.__dict__.update(inner.__dict__)
        self.signals = {"echo_stick_in": 0.0}

    def step(self, t_s: float, obs):  # noqa: ANN001, ANN201
        inc = super().step(t_s, obs)
        self.signals["echo_stick_in"] = inc.stick_in
        return inc


def test_a_python_pilot_is_asked_every_frame() -> None:
    """The same script as a table and as a Python pilot: the same flight, his signals logged."""
    sc = load_scenario(STEP, duration_s=6.0)
    table = run(sc)
    st = prepare(sc)
    slot = _PythonScript(st.pilot)
    asked = run(sc, setup=dataclasses.replace(st, pilot=slot))
    for name in table.signals:
        assert np.array_equal(table[name], asked[name], equal_nan=True), name
    assert np.array_equal(asked["pilot/echo_stick_in"], table["pilot/stick_in"])
    assert np.ptp(table["pilot/computer_elevator_deg"]) == 2.0  # the script's step


def test_run_interrupted_crosses_a_process() -> None:
    import pickle

    from vsim.sim.runner import RunInterrupted

    sc = load_scenario(ILS, duration_s=1.0)
    th = run(sc)
    back = pickle.loads(pickle.dumps(RunInterrupted(th, Path("/tmp/x"))))
    assert isinstance(back, KeyboardInterrupt)
    assert back.saved_to == Path("/tmp/x") and len(back.history) == len(th)


class _WheelRecorder:
    """A Python lateral law that holds the trim and records the wheel it is handed."""

    def __init__(self, trim) -> None:  # noqa: ANN001
        self.trim, self.wheels = trim, []
        self.signals: dict[str, float] = {}

    def frame(self, inc, n_steps: int) -> None:  # noqa: ANN001
        self.wheels.append(inc.wheel_deg)

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float):  # noqa: ANN201
        return self.trim.aileron_rad, self.trim.rudder_rad


def test_a_python_lateral_law_is_handed_the_wing_levelers_wheel() -> None:
    """The leveler adds its wheel in the frame: a Python law flies the total the log shows."""
    sc = load_scenario(STEP, duration_s=6.0)
    st = prepare(sc)
    law = _WheelRecorder(st.trim)
    th = run(sc, setup=dataclasses.replace(st, pilot=_PythonScript(st.pilot), lateral=law))
    assert th.meta.wing_leveler["on"]
    assert np.array_equal(np.array(law.wheels), th["pilot/wheel_deg"])
    assert np.ptp(th["pilot/wheel_deg"]) > 0.0  # the leveler moved it


def test_a_pilot_signal_named_like_the_loops_own_is_refused() -> None:
    from vsim.core.errors import VsimError

    sc = load_scenario(STEP, duration_s=1.0)
    st = prepare(sc)
    slot = _PythonScript(st.pilot)
    slot.signals = {"stick_in": 0.0}
    with pytest.raises(VsimError, match="pilot/stick_in are the loop's own names"):
        run(sc, setup=dataclasses.replace(st, pilot=slot))


def _scripted(tmp_path: Path, inputs: str, duration_s: float = 3.0) -> object:
    """long_step_case4 with its ``[inputs]`` replaced (a frame every host step)."""
    text = STEP.read_text(encoding="utf-8")
    head = text[:text.index("[inputs]")]
    path = tmp_path / "scripted.toml"
    path.write_text(f"{head}[inputs]\nkind = \"step\"\n{inputs}\n", encoding="utf-8")
    return load_scenario(path, duration_s=duration_s)


class _ThrottleLog:
    """A host that keeps every throttle its ``command`` or its ``servo_io`` throttle
    setter (the every-step loop's) was given."""

    def __init__(self, host: object) -> None:
        self._host, self.throttles = host, []

    def __getattr__(self, name: str) -> object:
        return getattr(self._host, name)

    def command(self, elevator_rad: float, aileron_rad: float, rudder_rad: float,
                throttle: float) -> None:
        self.throttles.append(throttle)
        self._host.command(elevator_rad, aileron_rad, rudder_rad, throttle)

    def servo_io(self) -> tuple:
        set_e, set_a, set_r, set_throttle, step = self._host.servo_io()

        def logged(throttle: float) -> None:
            self.throttles.append(throttle)
            set_throttle(throttle)

        return set_e, set_a, set_r, logged, step


def test_a_scripted_throttle_reaches_the_host_at_each_change(tmp_path: Path) -> None:
    """The every-step loop writes the throttle only when it changes: once at the start,
    then at each step of the script (0.1 up at 1 s, 0.2 down at 2 s), and the host's
    lever then reads the script's throttle on every later row."""
    sc = _scripted(tmp_path, "throttle = { type = \"sum\", terms = ["
                   "{ type = \"step\", amplitude = 0.1, t_s = 1.0 },"
                   "{ type = \"step\", amplitude = -0.2, t_s = 2.0 }] }")
    st = prepare(sc)
    assert st.frame_steps == 1
    host = _ThrottleLog(st.host)
    th = run(sc, setup=dataclasses.replace(st, host=host))
    assert th.complete and len(th) == 361
    asked = th["pilot/throttle"]
    trim = st.trim.throttle
    assert np.allclose(np.unique(asked), [trim - 0.1, trim, trim + 0.1], atol=1e-12)
    changes = [float(asked[0])] + [float(asked[i + 1]) for i in np.flatnonzero(np.diff(asked))]
    assert host.throttles == changes and len(changes) == 3
    # the lever (fcs/throttle-pos-norm) a step after each write: the last row's throttle
    assert abs(host.read()[MEASUREMENTS.index("throttle")] - asked[-1]) < 1e-12


def test_a_scripted_run_stops_at_the_frame_its_host_fails(tmp_path: Path) -> None:
    """The every-step loop keeps the rows before a failed read, names its time, and a
    host that hands back a new array (the kernel's code was typed for the first) still
    gets the clear short-read failure."""
    sc = _scripted(tmp_path, "computer_elevator_deg = { type = \"step\", amplitude = -2.0, "
                   "t_s = 0.5 }")
    st = prepare(sc)
    th = run(sc, setup=dataclasses.replace(st, host=FaultyHost(st.host, 100, _nan_theta)))
    assert len(th) == 100 and np.all(np.isfinite(th["host/theta_deg"]))
    assert th.failure.startswith("stopped at t = 0.833 s") and "not finite" in th.failure
    th = run(sc, setup=dataclasses.replace(st, host=FaultyHost(st.host, 50, lambda m: m[:21])))
    assert len(th) == 50 and "the host reads 21 measurements" in th.failure
