"""The host slot is asked, typed, never probed: which hosts fill which Protocol.

What a JSBSim host alone gives (trim schedules, turn trims, the cached linearization,
lift, flap and thrust curves: vsim.sim.runner) is asked of the hosts that fill
``JsbsimSlot``; every host states its lateral servos (``HostSlot.lateral_servos``).
"""

import math

import pytest
from conftest import FaultyHost

from vsim.core.flight import FlightCondition
from vsim.host.linear_host import LinearHost
from vsim.host.protocol import ForceControlHost, HostSlot, JsbsimSlot, LateralServos


def test_the_linear_stand_in_is_a_host_but_not_a_jsbsim_one():
    lin = LinearHost()
    lin.trim(FlightCondition())
    assert isinstance(lin, HostSlot)
    assert not isinstance(lin, JsbsimSlot)
    assert not isinstance(lin, ForceControlHost) or lin.force_servos == {}
    # the stand-in states what it lacks: no drag petals, no inertial coupling, no delay
    assert lin.speed_brake is None and lin.inertia_ratio_pr == 0.0
    assert lin.lateral_servos() == LateralServos(
        limit_rad=(math.radians(20.0), math.radians(20.0)), lag_s=(0.05, 0.05),
        rate_limit_rad_s=(math.inf, math.inf), input_delay_steps=0)
    assert lin.linearize_matrices().A.tolist() == lin.linearize().A.tolist()


def test_the_b26_is_a_jsbsim_host_and_so_is_a_wrapper_of_it(b26_trimmed):
    assert isinstance(b26_trimmed, JsbsimSlot)
    wrapped = FaultyHost(b26_trimmed, 10, lambda m: m)
    assert isinstance(wrapped, JsbsimSlot)  # a wrapper hands the members through
    servos = b26_trimmed.lateral_servos()
    # models/aircraft/B26/B26.xml: aileron and rudder clipto +/-0.3142 and +/-0.4363 rad
    assert servos.limit_rad == pytest.approx((0.3142, 0.4363))
    # JSBSim's Run propagates before the FCS: one step (tests/test_feedback.py measures it)
    assert servos.input_delay_steps == 1
    # (I_zz - I_xx) / I_yy of the B26's mass balance: positive, under one
    assert 0.0 < b26_trimmed.inertia_ratio_pr < 1.0


def test_the_dlc_stand_in_fills_the_force_control_slot():
    dlc = LinearHost("linear_dlc")
    assert isinstance(dlc, ForceControlHost)
    assert {"dlc", "sideforce"} <= set(dlc.force_servos)
    assert not isinstance(dlc, JsbsimSlot)


def test_turn_trims_on_a_host_that_is_not_jsbsim_are_one_line(tmp_path):
    from vsim.core.errors import ConfigError
    from vsim.sim import runner
    from vsim.sim.scenario import load_scenario

    path = tmp_path / "s.toml"
    path.write_text('[scenario]\n[host]\naircraft = "linear"\n[long]\nturn_trims = true\n')
    lin = LinearHost()
    lin.trim(FlightCondition())
    with pytest.raises(ConfigError) as err:
        runner._turn_table(load_scenario(path), lin)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and "long.turn_trims" in msg
    assert "needs a JSBSim host" in msg
