"""JSBSim's turn trim (Host.trim with a bank) and the steady-turn elevator table."""

import math

import numpy as np
import pytest

from vsim.core.flight import FlightCondition
from vsim.core.units import G_FPS2


def _host():
    try:
        from vsim.host.jsbsim_host import Host
    except ImportError:
        pytest.skip("vsim.host.jsbsim_host not available")
    return Host("B26", 1.0 / 120.0)


def test_a_banked_trim_is_a_level_coordinated_turn():
    """At 30 deg of bank: load factor 1/cos(phi), psi-dot g tan(phi)/V, the ball centred;
    and back wings level the trim is the wings-level one."""
    host = _host()
    cond = FlightCondition()
    level = host.trim(cond)
    tr = host.trim(cond, 30.0)
    phi = math.radians(30.0)
    assert host._get("phi_rad") == pytest.approx(phi, abs=1e-6)
    assert host._get("nz") == pytest.approx(1.0 / math.cos(phi), rel=0.01)
    psi_dot = G_FPS2 * math.tan(phi) / cond.vt_fps
    r = host._get("r_rad_s")
    q = host._get("q_rad_s")
    theta = math.radians(tr.theta_deg)
    assert (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta) == pytest.approx(
        psi_dot, rel=0.01)
    assert abs(host._get("ny")) < 0.01  # ball centred
    assert tr.elevator_rad < level.elevator_rad  # more trailing edge up in the turn
    # to JSBSim's trim tolerance only (1e-8 rad here: why the runs' own host is never
    # trimmed in a bank, vsim.host.turn_trims)
    again = host.trim(cond)
    assert again.elevator_rad == pytest.approx(level.elevator_rad, abs=1e-6)


def test_the_table_is_zero_at_the_condition_and_grows_with_bank():
    from vsim.host.turn_trims import turn_trim_table

    host = _host()
    cond = FlightCondition()
    t = turn_trim_table(host, cond, (-30.0, 0.0, 30.0, 45.0), (1.0, 1.08))
    i0 = list(t.phi_deg).index(0.0)
    assert t.elevator_rad[0, i0] == 0.0
    assert t.vt_fps[1] / t.vt_fps[0] == pytest.approx(1.08)
    # trailing edge up grows with bank, less at the higher speed
    row = t.elevator_rad[0]
    assert row[3] < row[2] < row[1] and row[0] < row[1]
    assert np.all(t.elevator_rad[1, 2:] - t.elevator_rad[1, i0]
                  > t.elevator_rad[0, 2:] - t.elevator_rad[0, i0])
    back = type(t).from_json_dict(t.as_json_dict())
    assert np.array_equal(back.elevator_rad, t.elevator_rad)


def test_equivalent_airspeed_uses_jsbsims_density():
    from vsim.vss.following import equivalent_airspeed_fps

    host = _host()
    for h in (700.0, 2500.0):
        host.trim(FlightCondition(h_ft=h))
        sigma = host._fdm.get_property_value("atmosphere/sigma")
        assert equivalent_airspeed_fps(200.0, h) == (
            pytest.approx(200.0 * math.sqrt(sigma), rel=2e-5))


def test_turn_trims_that_cannot_be_measured_are_one_line_naming_the_file_and_field(
        tmp_path, monkeypatch, b26_trimmed):
    """A grid speed the host does not trim at (near the stall) is the option's failure:
    a ConfigError naming the scenario file, ``long.turn_trims`` and the way out."""
    from vsim.core.errors import ConfigError, VsimError
    from vsim.host import turn_trims
    from vsim.sim import runner
    from vsim.sim.scenario import load_scenario

    path = tmp_path / "s.toml"
    path.write_text("[scenario]\n[long]\nturn_trims = true\n")
    scenario = load_scenario(path)

    def no_trim(host, cond):
        raise VsimError("turn trims: cannot trim B26 at vt 140.0 ft/s: the elevator ran out")

    monkeypatch.setattr(turn_trims, "run_turn_trims", no_trim)
    with pytest.raises(ConfigError) as err:
        runner._turn_table(scenario, b26_trimmed)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and "long.turn_trims" in msg
    assert "vt 140.0" in msg and "long.turn_trims = false" in msg
