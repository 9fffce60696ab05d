"""The host slot is asked, typed, never probed: what each host states of itself.

Every host states its lateral servos (``HostSlot.lateral_servos``), its linear model as
matrices, its inertial coupling and its force controls; what only a JSBSim host gives
(trim schedules, turn trims, the cached linearization, lift, flap and thrust curves:
vsim.sim.runner) is asked of ``vsim.host.jsbsim_host.Host`` alone. A host that lacks a
member of the slot is refused in one line that names it, before anything is asked.
"""

import math

import pytest
from conftest import SCENARIOS, FaultyHost

from vsim.core.errors import VsimError
from vsim.core.flight import FlightCondition
from vsim.host import servos
from vsim.host.linear_host import LinearHost
from vsim.host.protocol import ForceControlHost, HostSlot, LateralServos, missing_members


def test_the_linear_stand_in_states_what_it_lacks():
    lin = LinearHost()
    lin.trim(FlightCondition())
    assert missing_members(lin, HostSlot) == []
    assert lin.force_servos == {} and lin.speed_brake is None  # no force controls
    assert lin.inertia_ratio_pr == 0.0  # its pitch equation has no p r term
    assert lin.lateral_servos() == LateralServos(
        limit_rad=(math.radians(20.0), math.radians(20.0)), lag_s=(0.05, 0.05),
        rate_limit_rad_s=(math.inf, math.inf), input_delay_steps=0)
    assert lin.linearize_matrices().A.tolist() == lin.linearize().A.tolist()
    dlc = LinearHost("linear_dlc")
    assert missing_members(dlc, ForceControlHost) == []
    assert {"dlc", "sideforce"} <= set(dlc.force_servos)


def test_the_b26_fills_the_slot_and_so_does_a_wrapper_of_it(b26_trimmed):
    assert missing_members(b26_trimmed, HostSlot) == []
    # a wrapper that hands the members through its __getattr__ (a test's faulty host)
    assert missing_members(FaultyHost(b26_trimmed, 10, lambda m: m), HostSlot) == []
    servos_b26 = b26_trimmed.lateral_servos()
    # models/aircraft/B26/B26.xml: aileron and rudder clipto +/-0.3142 and +/-0.4363 rad
    assert servos_b26.limit_rad == pytest.approx((0.3142, 0.4363))
    # JSBSim's Run propagates before the FCS: one step (tests/test_feedback.py measures it)
    assert servos_b26.input_delay_steps == 1
    # (I_zz - I_xx) / I_yy of the B26's mass balance: positive, under one
    assert 0.0 < b26_trimmed.inertia_ratio_pr < 1.0


def _stand_in_without(*names: str, **extra: object) -> type:
    """A class with the linear stand-in's members but ``names`` (not inheriting them)."""
    members = {n: v for cls in reversed(LinearHost.__mro__[:-1]) for n, v in vars(cls).items()
               if n not in names and not (n.startswith("__") and n != "__init__")}
    return type("OldHost", (), {**members, **extra})


def test_a_host_without_a_member_of_the_slot_is_one_line_naming_it():
    from vsim.sim.runner import prepare
    from vsim.sim.scenario import load_scenario

    def trim(self, cond):  # noqa: ANN001, ANN202
        raise AssertionError("the host was asked to trim before it was checked")

    # a host written before the slot asked for its servos
    host = _stand_in_without("lateral_servos", trim=trim)()
    assert missing_members(host, HostSlot) == ["lateral_servos"]
    sc = load_scenario(SCENARIOS / "long_step_case4.toml", aircraft="linear")
    with pytest.raises(VsimError) as err:
        prepare(sc, host=host)
    msg = str(err.value)
    assert "\n" not in msg and "long_step_case4.toml" in msg
    assert "OldHost" in msg and "HostSlot" in msg and "lateral_servos" in msg


def test_missing_members_reads_attributes_and_runs_no_property():
    ran = []

    class Wheelless(LinearHost):
        @property
        def gear_height_ft(self) -> float:  # an airplane without contact points
            ran.append("gear_height_ft")
            raise VsimError("no ground contact points")

        @gear_height_ft.setter
        def gear_height_ft(self, value: float) -> None:  # LinearHost.__init__ sets it
            pass

    host = Wheelless()
    assert missing_members(host, HostSlot) == [] and ran == []
    del host.dt_s  # an attribute the slot annotates, set in __init__
    assert missing_members(host, HostSlot) == ["dt_s"]
    # through a wrapper: what the wrapped host lacks is missing, what raises is there
    short = _stand_in_without("lateral_servos", "inertia_ratio_pr")()
    assert missing_members(FaultyHost(short, 10, lambda m: m), HostSlot) == [
        "inertia_ratio_pr", "lateral_servos"]
    assert missing_members(FaultyHost(Wheelless(), 10, lambda m: m), HostSlot) == []


def test_a_native_hosts_servos_are_read_per_surface(tmp_path, monkeypatch):
    # an aircraft file whose aileron and rudder servos differ: each is read as its own
    (tmp_path / "X").mkdir()
    (tmp_path / "X" / "X.xml").write_text(
        "<fdm_config><flight_control>"
        "<actuator name='fcs/aileron-pos-rad'><lag>20.0</lag><rate_limit>1.0</rate_limit>"
        "</actuator>"
        "<actuator name='fcs/rudder-pos-rad'><lag>40.0</lag><rate_limit>2.0</rate_limit>"
        "</actuator>"
        "</flight_control></fdm_config>")
    monkeypatch.setattr(servos, "find_aircraft", lambda name: (tmp_path, True))
    got = servos.jsbsim_lateral_servos("X", True, {"aileron": (-0.3, 0.2),
                                                   "rudder": (-0.4, 0.5)})
    assert got.limit_rad == (0.2, 0.4)  # the smaller stop of each
    assert got.lag_s == (1.0 / 20.0, 1.0 / 40.0)
    assert got.rate_limit_rad_s == (1.0, 2.0)
    assert got.input_delay_steps == 1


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
