"""Safety-pilot disengage trips and the run going on after a trip."""

import dataclasses

import numpy as np
import pytest
from conftest import SCENARIOS as SCEN

from vsim.core.errors import ConfigError
from vsim.sim.runner import run
from vsim.sim.scenario import load_scenario
from vsim.vss.safety import SafetyLimits, SafetyPilot


def _pilot(**kw):
    return SafetyPilot(SafetyLimits(**kw).for_speed(206.0), 0.01)


def test_each_trip():
    ok = dict(theta_rad=0.0, phi_rad=0.0, vt_fps=206.0, theta_error_rad=0.0,
              elevator_cmd_rad=0.0, elevator_rad=0.0)
    assert _pilot().check(**ok) is None
    assert "pitch" in _pilot().check(**{**ok, "theta_rad": np.radians(30.0)})
    assert "bank" in _pilot().check(**{**ok, "phi_rad": np.radians(-50.0)})
    assert "airspeed" in _pilot().check(**{**ok, "vt_fps": 150.0})  # < 0.75 * 206
    assert "airspeed" in _pilot().check(**{**ok, "vt_fps": 270.0})  # > 1.30 * 206
    assert "following error" in _pilot().check(**{**ok, "theta_error_rad": np.radians(3.5)})


def test_servo_saturation_needs_duration():
    p = _pilot(servo_error_deg=2.0, servo_saturation_s=0.5)
    sat = dict(theta_rad=0.0, phi_rad=0.0, vt_fps=206.0, theta_error_rad=0.0,
               elevator_cmd_rad=np.radians(25.0), elevator_rad=np.radians(20.0))
    trips = [p.check(**sat) for _ in range(60)]
    first = next(i for i, r in enumerate(trips) if r)
    assert first == 50  # 0.51 s > 0.5 s at 0.01 s steps
    assert "servo saturated" in trips[first]
    p2 = _pilot(servo_error_deg=2.0, servo_saturation_s=0.5)
    for i in range(100):  # brief saturations that clear reset the timer
        sat2 = dict(sat, elevator_rad=sat["elevator_cmd_rad"] if i % 40 == 0 else np.radians(20.0))
        assert p2.check(**sat2) is None


def test_unknown_safety_key():
    with pytest.raises(ConfigError, match=r"x.toml: \[safety\]: unknown key 'pitch_max'"):
        SafetyLimits.from_table({"pitch_max": 3}, "x.toml: [safety]")


def test_disengage_event_and_run_continues():
    s = load_scenario(SCEN / "long_doublet_case6.toml", aircraft="linear", duration_s=12.0)
    # the linear host trims at theta = 1 deg and the doublet pitches it about 5 deg up
    s = dataclasses.replace(s, safety=dataclasses.replace(s.safety, theta_max_deg=3.0))
    th = run(s)
    assert th.complete
    ev = th.events_of("disengage")
    assert len(ev) == 1 and "pitch 3.0 deg outside [-15, 3]" in ev[0].message
    after = th.t_s > ev[0].t_s
    assert np.all(th["vss/engaged"][after] == 0.0)
    assert np.all(th["vss/engaged"][th.t_s < ev[0].t_s] == 1.0)
    # disengaged: host elevator = trim + direct stick gearing (-1.5 deg/in by default)
    trim_deg = np.degrees(th.meta.trim["elevator_rad"])
    expect = trim_deg - 1.5 * th["pilot/stick_in"][after]
    assert np.allclose(th["surfaces/elevator_cmd_deg"][after], expect)
    assert th.t_s[-1] == pytest.approx(12.0)


def test_limits_are_inclusive_and_the_first_trip_wins():
    """Each band holds at its edges; with every trip at once the servo's is reported."""
    lim = SafetyLimits().for_speed(200.0)  # 150 .. 260 ft/s
    # pitch and airspeed exactly at their edges; bank and error just inside theirs
    # (3 deg does not come back from radians as exactly 3)
    edge = dict(theta_rad=np.radians(lim.theta_max_deg),
                phi_rad=np.radians(-0.999 * lim.phi_max_deg), vt_fps=lim.vt_min_fps,
                theta_error_rad=np.radians(0.999 * lim.theta_error_max_deg),
                elevator_cmd_rad=np.radians(1.0), elevator_rad=0.0)
    assert np.degrees(edge["theta_rad"]) == lim.theta_max_deg  # the edge survives degrees
    assert SafetyPilot(lim, 0.01).check(**edge) is None
    assert SafetyPilot(lim, 0.01).check(**{**edge, "vt_fps": lim.vt_max_fps}) is None
    worst = dict(theta_rad=np.radians(40.0), phi_rad=np.radians(60.0), vt_fps=50.0,
                 theta_error_rad=np.radians(10.0), elevator_cmd_rad=np.radians(10.0),
                 elevator_rad=0.0)
    sp = SafetyPilot(lim, 0.1)
    reasons = [sp.check(**worst) for _ in range(7)]
    assert all(r.startswith("pitch 40.0 deg") for r in reasons[:5])  # 0.5 s: not yet
    assert reasons[5] == ("elevator servo saturated: command-position 10.0 deg > 2 deg "
                          "for 0.60 s")
    assert sp.saturated_s == pytest.approx(0.7)
    for key, start in (("phi_rad", "bank 60.0"), ("vt_fps", "airspeed 50.0"),
                       ("theta_error_rad", "following error 10.00")):
        args = {**edge, key: worst[key]}
        assert SafetyPilot(lim, 0.01).check(**args).startswith(start), key
    assert "nan" in SafetyPilot(lim, 0.01).check(**{**edge, "theta_rad": float("nan")})
