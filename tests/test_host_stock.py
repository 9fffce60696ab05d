"""Stock JSBSim hosts (c310, DHC6) through vsim.host.jsbsim_host.Host.

Surface maps, engines after trim, turbulence severity names, public surface limits,
and the cost of read()/command().
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import SCENARIOS
from test_host import io_to_step_ratio

from vsim.core.errors import VsimError
from vsim.core.flight import INDEX, FlightCondition
from vsim.host.atmosphere import TURBULENCE_SEVERITY
from vsim.host.jsbsim_host import Host
from vsim.host.servos import jsbsim_lateral_servos
from vsim.task.spec import SEVERITIES

DEG = math.pi / 180.0
#: DHC6 Systems/Conventional Controls.xml ranges in vsim signs (aileron flipped: + rolls left)
DHC6_RANGES = {"elevator": (-0.454, 0.244), "aileron": (-0.33, 0.28), "rudder": (-0.28, 0.28)}
#: JSBSim's c310.xml <aerosurface_scale> ranges are in deg with <gain> 0.01745
C310_GAIN = 0.01745


@pytest.fixture(scope="module")
def dhc6() -> Host:
    host = Host("DHC6")
    host.trim(FlightCondition(flaps="up"))  # the DHC6 trims at the seed's condition flaps up
    return host


@pytest.fixture(scope="module")
def c310() -> Host:
    host = Host("c310")
    host.trim(FlightCondition())
    return host


def test_surface_limits_are_the_stock_fcs_ranges(dhc6, c310):
    """JSBSim's files: DHC6 Systems/Conventional Controls.xml elevator -0.454..0.244 rad,
    left aileron -0.28..0.33, rudder +/-0.28; c310.xml elevator -14..4 deg, left aileron
    -18..14 deg, rudder +/-27 deg. vsim signs flip the aileron (+ rolls left)."""
    expect = {
        "DHC6": DHC6_RANGES,
        "c310": {"elevator": (-14 * C310_GAIN, 4 * C310_GAIN),
                 "aileron": (-14 * C310_GAIN, 18 * C310_GAIN),
                 "rudder": (-27 * C310_GAIN, 27 * C310_GAIN)},
    }
    for host in (dhc6, c310):
        for name, (lo, hi) in expect[host.aircraft].items():
            got = host.surface_limits_rad[name]
            assert got == pytest.approx((lo, hi), abs=1e-9), (host.aircraft, name)


def test_native_surface_limits_are_the_servo_stops():
    """models/aircraft/B26/B26.xml actuator clipto: elevator -0.4363..0.2618, aileron
    +/-0.3142, rudder +/-0.4363 rad."""
    limits = Host("B26").surface_limits_rad
    assert limits["elevator"] == pytest.approx((-0.4363, 0.2618), abs=1e-9)
    assert limits["aileron"] == pytest.approx((-0.3142, 0.3142), abs=1e-9)
    assert limits["rudder"] == pytest.approx((-0.4363, 0.4363), abs=1e-9)


@pytest.mark.parametrize("surface", ["elevator", "aileron", "rudder"])
def test_dhc6_commands_map_to_the_commanded_angle_on_both_sides(dhc6, surface):
    """The DHC6's travel is asymmetric and JSBSim's trim offset sits in the pitch-trim input:
    every angle inside the travel must come out as commanded (its FCS has no actuator lag)."""
    t = dhc6.trim_result
    trim = {"elevator": t.elevator_rad, "aileron": t.aileron_rad, "rudder": t.rudder_rad}
    lo, hi = DHC6_RANGES[surface]
    for deg in (-12.0, -6.0, -2.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 13.0):
        want = deg * DEG
        if not lo <= want <= hi:
            continue
        cmd = dict(trim, **{surface: want})
        dhc6.reset()
        dhc6.command(cmd["elevator"], cmd["aileron"], cmd["rudder"], t.throttle)
        dhc6.step()
        got = dhc6.read()[INDEX[f"{surface}_rad"]]
        assert got == pytest.approx(want, abs=1e-6), f"{surface} {deg} deg"
    dhc6.reset()
    # beyond the stop: held at the stop (the summer clips the normalized input at +/-1)
    dhc6.command(hi + 0.2 if surface == "elevator" else trim["elevator"],
                 hi + 0.2 if surface == "aileron" else trim["aileron"],
                 hi + 0.2 if surface == "rudder" else trim["rudder"], t.throttle)
    dhc6.step()
    assert dhc6.read()[INDEX[f"{surface}_rad"]] == pytest.approx(hi, abs=1e-9)


def test_trim_commands_give_back_the_trim(dhc6):
    t = dhc6.trim_result
    dhc6.reset()
    dhc6.command(t.elevator_rad, t.aileron_rad, t.rudder_rad, t.throttle)
    dhc6.step()
    m = dhc6.read()
    assert m[INDEX["elevator_rad"]] == pytest.approx(t.elevator_rad, abs=1e-9)
    assert m[INDEX["aileron_rad"]] == pytest.approx(t.aileron_rad, abs=1e-9)
    assert m[INDEX["rudder_rad"]] == pytest.approx(t.rudder_rad, abs=1e-9)


def fly(host: Host, seconds: float) -> np.ndarray:
    host.reset()
    t = host.trim_result
    rows = [host.read().copy()]
    for _ in range(int(round(seconds / host.dt_s))):
        host.command(t.elevator_rad, t.aileron_rad, t.rudder_rad, t.throttle)
        host.step()
        rows.append(host.read().copy())
    return np.array(rows)


def test_c310_keeps_its_trim_thrust(c310):
    """Reported: 726 -> 340 lbf within a second of reset() at the trim throttle."""
    m = fly(c310, 2.0)
    thrust = m[:, INDEX["thrust_lbf"]]
    assert np.max(np.abs(thrust - c310.trim_result.thrust_lbf)) < 0.01 * c310.trim_result.thrust_lbf


def test_c310_flies_hands_off_sixty_seconds_after_trim(c310):
    """The B26's test: 60 s with the trim controls held, airspeed within 5 ft/s, pitch
    within 1 deg (and wings within 2 deg: the engine torque is trimmed out too)."""
    m = fly(c310, 60.0)
    t = c310.trim_result
    assert np.max(np.abs(m[:, INDEX["vt_fps"]] - t.vt_fps)) < 5.0
    assert np.max(np.abs(m[:, INDEX["theta_rad"]] - t.theta_deg * DEG)) < 1.0 * DEG
    assert np.max(np.abs(m[:, INDEX["phi_rad"]])) < 2.0 * DEG


def test_c310_reset_repeats_the_run(c310):
    a = fly(c310, 1.0)
    b = fly(c310, 1.0)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)


@pytest.mark.parametrize(("name", "index"), [("light", 3), ("moderate", 4), ("severe", 6)])
def test_turbulence_severity_names_are_jsbsims_exceedance_index(name, index):
    """FGWinds.h: 'allowable range: 0-7, 3=light, 4=moderate, 6=severe turbulence'."""
    host = Host("B26")
    host.trim(FlightCondition())
    host.set_turbulence(name, 15.0, 1)
    assert host.signal("turb_severity") == index
    host.set_turbulence(index, 15.0, 1)  # the index itself still works (vsim.task.spec.SEVERITIES)
    assert host.signal("turb_severity") == index
    assert SEVERITIES[name] == TURBULENCE_SEVERITY[name]  # the scenarios' names agree


def test_turbulence_severity_errors_name_the_allowed_values():
    host = Host("B26")
    with pytest.raises(VsimError, match="light, moderate, severe"):
        host.set_turbulence("strong", 15.0, 1)
    with pytest.raises(VsimError, match="0..7"):
        host.set_turbulence(2.5, 15.0, 1)


def test_lateral_servo_limits_are_the_smaller_probed_stops(c310):
    probed = {"aileron": (-0.2, 0.3), "rudder": (-0.4, 0.35)}
    assert jsbsim_lateral_servos("c310", False, probed).limit_rad == pytest.approx((0.2, 0.35))
    # c310: the smaller aileron stop (14 deg) and the rudder's 27 deg
    own = c310.lateral_servos()
    assert own.limit_rad == pytest.approx((14 * C310_GAIN, 27 * C310_GAIN))
    # a stock airplane has no servo model (its surfaces follow at once), JSBSim's step
    assert own.lag_s == (0.0, 0.0) and own.rate_limit_rad_s == (math.inf, math.inf)
    assert own.input_delay_steps == 1


def test_read_reuses_one_buffer(c310):
    a = c310.read()
    c310.step()
    b = c310.read()
    assert a is b  # documented: callers copy what they keep


@pytest.mark.parametrize("aircraft", ["B26", "c310"])
def test_read_and_command_cost_less_than_a_jsbsim_step(aircraft):
    """Before this change read()+command() was 0.65-0.8 of fdm.run() on the B26 (docs/host.md)."""
    host = Host(aircraft)
    t = host.trim(FlightCondition())
    assert io_to_step_ratio(host, t, 3000, 5) < 0.5


#: stock models in the jsbsim wheel that refer to FlightGear-only properties: JSBSim's
#: run_ic raises LogExceptionError for them (jsbsim 1.3.3)
UNLOADABLE = ("fokker50", "fokker100", "L17", "dr1", "f104", "Pterosaur")


def _one_line_exit_2(argv: list[str], capsys, aircraft: str) -> str:
    from vsim.cli.main import main

    assert main(argv) == 2  # in this process: a traceback would raise here
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert repr(aircraft) in err and "JSBSim" in err, err
    return err


@pytest.mark.parametrize("aircraft", UNLOADABLE)
def test_host_trim_of_a_model_jsbsim_cannot_initialise_is_one_line(aircraft, capsys):
    err = _one_line_exit_2(["host", "trim", "--aircraft", aircraft], capsys, aircraft)
    assert "does not exist" in err  # what JSBSim said: the missing property


def test_run_and_calibrate_on_a_model_jsbsim_cannot_initialise_are_one_line(tmp_path, capsys):
    scen = SCENARIOS / "ils_standard.toml"
    _one_line_exit_2(["run", str(scen), "--aircraft", "f104", "--out", str(tmp_path / "r")],
                     capsys, "f104")
    _one_line_exit_2(["calibrate", "--aircraft", "f104", "--no-write", "--iterations", "1",
                      "--out", str(tmp_path / "c")], capsys, "f104")


_IN_PER = {"IN": 1.0, "FT": 12.0, "M": 39.37007874}
_LB_PER = {"LBS": 1.0, "KG": 2.20462262}


def _xml_number(elem, tag: str, scale: dict[str, float], default_unit: str) -> float:
    node = elem.find(tag)
    return float(node.text) * scale[node.get("unit", default_unit)]


def _xml_z_in(location) -> float:
    return float(location.find("z").text) * _IN_PER[location.get("unit", "IN")]


def _xml_cg_above_lowest_wheel_ft(aircraft: str) -> float:
    """From the aircraft file alone: the loaded CG's z (empty weight at its CG, the point
    masses, the tanks' contents) minus the lowest BOGEY contact's z, inches -> ft."""
    import xml.etree.ElementTree as ET

    from vsim.host.model import find_aircraft

    folder, _ = find_aircraft(aircraft)
    root = ET.parse(folder / aircraft / f"{aircraft}.xml").getroot()
    mb = root.find("mass_balance")
    masses = [(_xml_number(mb, "emptywt", _LB_PER, "LBS"),
               _xml_z_in(mb.find("location[@name='CG']")))]
    masses += [(_xml_number(pm, "weight", _LB_PER, "LBS"), _xml_z_in(pm.find("location")))
               for pm in mb.findall("pointmass")]
    masses += [(_xml_number(t, "contents", _LB_PER, "LBS"), _xml_z_in(t.find("location")))
               for t in root.find("propulsion").findall("tank")]
    cg_z_in = sum(w * z for w, z in masses) / sum(w for w, _ in masses)
    wheels = [_xml_z_in(c.find("location"))
              for c in root.find("ground_reactions").findall("contact")
              if c.get("type") == "BOGEY"]
    return (cg_z_in - min(wheels)) / 12.0


@pytest.mark.parametrize("aircraft, about_ft", [("B26", 7.5), ("c310", 3.7)])
def test_gear_height_is_the_loaded_cg_above_the_lowest_wheel(aircraft, about_ft):
    """B26.xml: CG, crew point mass and fuel all at z 60 in, wheels at -30 in: 7.50 ft (the
    scenarios' old stated 7.5). c310.xml: empty CG z 8.6 in, but 760 lb of people and luggage
    at 24 in and 640 lb of fuel at 28.3/11.7 in lift the loaded CG to 13.46 in; mains at
    -31 in: 3.71 ft (3.30 from the empty CG alone)."""
    got = Host(aircraft).gear_height_ft
    assert got == pytest.approx(_xml_cg_above_lowest_wheel_ft(aircraft), abs=1e-9)
    assert got == pytest.approx(about_ft, abs=0.05)
