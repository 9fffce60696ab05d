"""The calibration flights fly the manoeuvre's inputs alone (vsim.analysis.calibration.fly_runner).

The calibration scenario (scenarios/lat_calibration.toml) has no wheel or pedal input,
so its file turns the scripted wing-leveler on (vsim.vss.wing_leveler): flown so, the
leveler takes up to 15 deg of wheel off the full-wheel step ((pb/2u)_max 0.173 in place
of 0.218 on the B26, configuration T, shipped gains) and closes a bank loop around
every identification record.
"""

import numpy as np
from conftest import SCENARIOS

from vsim.analysis import calibration as cal
from vsim.sim.inputs import Constant, Pulse
from vsim.sim.scenario import load_scenario
from vsim.vss.feedback import LateralGains


def test_calibration_flights_carry_the_manoeuvres_wheel_alone():
    sc = load_scenario(SCENARIOS / "lat_calibration.toml", aircraft="linear", lat="T")
    assert sc.lat.wing_leveler  # what the file alone would fly
    fly, _ = cal.fly_runner(sc)
    gains = LateralGains(ga=1.0, ka_beta=0.0, ka_p=0.0, ka_r=0.0, gr=1.0, kr_beta=0.0,
                         kr_p=0.0, kr_r=0.0)
    man = cal.Manoeuvre("pulse", Pulse(15.0, 0.5, 1.0), Constant(0.0), 4.0)
    th = fly(man, gains)
    wheel = np.array([man.wheel_deg(v) for v in np.asarray(th.t_s)])
    assert np.max(np.abs(th["host/phi_deg"] - th["host/phi_deg"][0])) > 2.0  # it banked
    np.testing.assert_allclose(th["pilot/wheel_deg"], wheel, atol=1e-9)
