"""Feasibility before flight (vsim.vss.feasibility, issue 24).

The pure checks against their stated thresholds, and two deliberately infeasible
target files refused by the run's setup before the first frame: a 12 rad/s short
period (the B-26's pitch crossover is 11.0 rad/s) and the Navion with the full
15 deg aileron of the real airplane (38 deg/s 2 s after full wheel against the
B-26's 17.8 deg/s at 176 ft/s).

The stall margin (V over the host's 1-g stall speed, 14 CFR 25.125's 1.23 V_SR) and
the roll mode (1/tau_r against the fastest roll subsidence the host's aileron servo
allows) against their closed forms and the B-26's lift table, and on the shipped
scenarios: the C-5A's draw neither, navion_step (176 ft/s) the stall warning,
navion_ils (the 0.119 s roll mode) the roll-mode one, and the Navion's pass at its
own 176 ft/s (which stalled the host at 50 s) is refused.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, SCENARIOS

from vsim.core.errors import VsimError
from vsim.sim.scenario import load_scenario
from vsim.targets.registry import lat_model
from vsim.vss.feasibility import (
    STALL_ERROR_RATIO,
    STALL_WARN_RATIO,
    check,
    roll_mode_limit_rad_s,
    roll_rate_after_step_deg_s,
)


def _limits(found) -> dict[str, str]:
    return {f.limit: f.severity for f in found}


def test_pitch_bandwidth_thresholds() -> None:
    nan = math.nan
    assert _limits(check(1.0, 11.0, nan, nan, -6.0, None)) == {}  # the C-5A's tenth
    assert _limits(check(6.0, 11.0, nan, nan, -6.0, None)) == {"pitch_bandwidth": "warning"}
    found = check(12.0, 11.0, nan, nan, -6.0, None)
    assert _limits(found) == {"pitch_bandwidth": "error"}
    assert "12 rad/s" in found[0].message and "11 rad/s" in found[0].message


def test_roll_power_and_trim_travel_thresholds() -> None:
    nan = math.nan
    assert _limits(check(nan, nan, 13.6, 17.8, -6.0, (-25.0, 15.0))) == {}
    assert _limits(check(nan, nan, 15.0, 17.8, -6.0, None)) == {}
    assert _limits(check(nan, nan, 20.0, 17.8, -6.0, None)) == {"roll_power": "warning"}
    assert _limits(check(nan, nan, 30.0, 17.8, -6.0, None)) == {"roll_power": "error"}
    assert _limits(check(nan, nan, nan, nan, 13.0, (-25.0, 15.0))) == {
        "surface_travel": "warning"}


def test_roll_rate_after_a_step_is_the_first_order_closed_form() -> None:
    """A pure roll mode p' = L_p p + L_da da: p(t) = -L_da/L_p da (1 - e^(L_p t))."""
    import control as ct

    lp, lda, da = -2.0, -5.0, 0.1
    sys = ct.ss([[lp]], [[lda]], [[1.0]], [[0.0]], inputs=["delta_a_rad"],
                outputs=["p_rad_s"])
    want = abs(lda / lp * da * (1 - math.exp(lp * 2.0))) * 180 / math.pi
    assert roll_rate_after_step_deg_s(sys, "delta_a_rad", da) == pytest.approx(want, rel=1e-9)


def _scenario(tmp_path: Path, target_text: str) -> Path:
    (tmp_path / "t.toml").write_text(target_text)
    text = (SCENARIOS / "navion_step.toml").read_text().replace('target = "navion"',
                                                                'target = "t.toml"')
    f = tmp_path / "s.toml"
    f.write_text(text.replace("duration_s = 15.0", "duration_s = 2.0"))
    return f


def test_a_10_rad_s_short_period_is_refused_before_flight(tmp_path: Path) -> None:
    from vsim.sim.runner import prepare

    f = _scenario(tmp_path, """[target]
name = "too_fast"
title = "a 12 rad/s short period"
source = "tests"
[condition]
V0_fps = 176.0
source = "tests"
[long]
form = "transfer_function"
source = "tests"
[long.transfer_function]
omega_sp_rad_s = 12.0
zeta_sp = 0.7
T_theta2_s = 0.5
omega_p_rad_s = 0.2
zeta_p = 0.08
""")
    with pytest.raises(VsimError) as err:
        prepare(load_scenario(f))
    msg = str(err.value)
    assert "\n" not in msg and "pitch_bandwidth" in msg and "12 rad/s" in msg, msg


def test_the_navions_full_aileron_is_beyond_the_b26(tmp_path: Path) -> None:
    """Teper's Navion with its 15 deg aileron: 3 x the shipped file's 12.8 deg/s.

    The shipped 5 deg rolls at 12.8 deg/s 2 s after the step, below the pure roll
    mode's -L_da/L_p da = 28.984/8.402 x 5 deg = 17.2 deg/s: Table X-E's adverse yaw
    (N'_da) and the Dutch roll take the rest.
    """
    from vsim.sim.runner import prepare

    text = (ROOT / "models" / "targets" / "navion.toml").read_text()
    text = text.replace('name = "navion"', 'name = "navion_15"').replace(
        "delta_a_max_deg = 5.0", "delta_a_max_deg = 15.0")
    f = _scenario(tmp_path, text)
    f.write_text(f.read_text() + '\n[lat]\ntarget = "t.toml"\n')  # the step names none
    shipped = roll_rate_after_step_deg_s(lat_model("navion").system, "delta_a_rad",
                                         lat_model("navion").delta_a_max_rad)
    assert shipped == pytest.approx(12.8, abs=0.1)
    assert shipped < 28.984 / 8.402 * 5.0
    with pytest.raises(VsimError) as err:
        prepare(load_scenario(f))
    msg = str(err.value)
    assert "\n" not in msg and "roll_power" in msg and "delta_a_max_deg" in msg, msg


# ------------------------------------------------------------ stall margin, roll mode
NAN = math.nan


def test_stall_margin_thresholds_are_the_ratio_of_speeds() -> None:
    """V/Vs under 1.2 a warning (25.125's V_REF >= 1.23 V_SR), under 1.1 an error."""
    assert (STALL_WARN_RATIO, STALL_ERROR_RATIO) == (1.2, 1.1)
    vs = 160.0

    def at(v: float) -> dict[str, str]:
        return _limits(check(NAN, NAN, NAN, NAN, NAN, None, vt_fps=v, v_stall_fps=vs))

    assert at(1.25 * vs) == {}
    assert at(1.21 * vs) == {}
    assert at(1.19 * vs) == {"stall_margin": "warning"}
    assert at(1.11 * vs) == {"stall_margin": "warning"}
    assert at(1.09 * vs) == {"stall_margin": "error"}
    msg = check(NAN, NAN, NAN, NAN, NAN, None, vt_fps=176.0, v_stall_fps=vs)[0].message
    assert "176 ft/s" in msg and "160 ft/s" in msg and "1.100" in msg, msg
    assert _limits(check(NAN, NAN, NAN, NAN, NAN, None, vt_fps=100.0)) == {}  # no stall data


def test_roll_mode_threshold_names_both_bandwidths() -> None:
    def at(target: float, host: float):
        return check(NAN, NAN, NAN, NAN, NAN, None, roll_mode_rad_s=target,
                     host_roll_mode_max_rad_s=host)

    assert _limits(at(1.0 / 0.6, 4.97)) == {}  # the C-5A's fastest Table III row
    assert _limits(at(4.9, 4.97)) == {}
    found = at(1.0 / 0.119, 4.97)
    assert _limits(found) == {"roll_mode": "warning"}
    assert "8.4 rad/s" in found[0].message and "4.97 rad/s" in found[0].message


def _slow_root(a: float, lda: float, ws: float, k: float) -> float:
    """The slower closed-loop root's real part, 1/s: p' = -a p + L da, da' = ws(-k p - da)."""
    ev = np.linalg.eigvals(np.array([[-a, lda], [-ws * k, -ws]]))
    return float(-max(ev.real))


@pytest.mark.parametrize("a, lda, ws, k", [
    (1.652, 2.850, 22.0, 0.9),    # the B-26 at 206 ft/s: real roots
    (1.652, 2.850, 22.0, 0.2),    # little gain: near -a - k L
    (1.652, 2.850, 22.0, 10.0),   # past critical damping: a pair at -(a + ws)/2
    (3.0, 6.0, 20.0, 1.0),        # the linear stand-in's numbers
])
def test_roll_mode_limit_is_the_servo_loops_slow_root(a: float, lda: float, ws: float,
                                                     k: float) -> None:
    """The closed form against the eigenvalues of roll + first-order servo + p feedback."""
    got = roll_mode_limit_rad_s(-a, -lda, ws, k)  # L_da's sign does not matter
    assert got == pytest.approx(_slow_root(a, lda, ws, k), rel=1e-9)
    assert got <= (a + ws) / 2.0 + 1e-12
    assert roll_mode_limit_rad_s(-a, lda, math.inf, k) == pytest.approx(a + k * lda)
    # a fast servo tends to the lag-free a + K L
    assert roll_mode_limit_rad_s(-a, lda, 1e7, k) == pytest.approx(a + k * lda, rel=1e-4)


def test_b26_roll_mode_limit_is_the_closed_form_of_its_linearization() -> None:
    """4.97 rad/s at 206 ft/s from L_p, L_da and the 22 rad/s servo of its linearization."""
    from vsim.core.units import DEG2RAD
    from vsim.vss.feasibility import host_roll_mode_limit_rad_s

    host, trim, lin = _host_at(load_scenario(SCENARIOS / "ils_standard.toml"))
    st = list(lin.state_labels)
    ip, ia = st.index("p_rad_s"), st.index("aileron_rad")
    assert -lin.A[ia, ia] == pytest.approx(22.0)  # B26.xml's vsim/servo-bandwidth-rad_s
    a, lda = -lin.A[ip, ip], abs(lin.A[ip, ia])
    ail = min(abs(x) for x in host.surface_limits_rad["aileron"])
    k = ail / (20.0 * DEG2RAD)
    want = (a + 22.0) / 2 - math.sqrt(((22.0 - a) / 2) ** 2 - 22.0 * k * lda)
    got = host_roll_mode_limit_rad_s(lin, ail, 20.0 * DEG2RAD)
    assert got == pytest.approx(want, rel=1e-12)
    assert 4.5 < got < 5.5  # the 0.119 s Navion (8.4 rad/s) is beyond it


def test_b26_lift_limit_is_its_lift_tables_maximum() -> None:
    """CL_max at the approach flaps: the table's 25 deg column tops at 1.7683 (13 deg);
    the trim elevator takes CL_de x de = 0.333 x de_trim; V_s = sqrt(2 W/(rho S CL_max))."""
    import xml.etree.ElementTree as ET

    host, trim, _ = _host_at(load_scenario(SCENARIOS / "ils_standard.toml"))
    root = ET.parse(ROOT / "models" / "aircraft" / "B26" / "B26.xml").getroot()
    s_ft2 = float(root.find("metrics/wingarea").text)
    lift = next(f for f in root.iter("function")
                if f.get("name") == "aero/force/Lift_alpha_flap")
    rows = [ln.split() for ln in lift.find(".//tableData").text.strip().splitlines()]
    col = rows[0].index("25") + 1
    best = max(rows[1:], key=lambda r: float(r[col]))
    want = float(best[col]) + 0.333 * trim.elevator_rad
    ll = host.lift_limit()
    assert ll.cl_max == pytest.approx(want, abs=0.01)
    assert ll.alpha_cl_max_deg == pytest.approx(math.degrees(float(best[0])), abs=0.05)
    assert ll.flaps_deg == pytest.approx(25.0, abs=0.01)
    vs = math.sqrt(2 * trim.weight_lbf / (trim.rho_slug_ft3 * s_ft2 * ll.cl_max))
    assert ll.v_stall_fps == pytest.approx(vs, rel=1e-9)
    # ils_standard's 206 ft/s: about 1.28 V_s, above the warning
    assert 1.25 < trim.vt_fps / ll.v_stall_fps < 1.31
    assert host.reset().alpha_deg == pytest.approx(trim.alpha_deg, abs=1e-9)  # left at trim


def _stepped(host, n: int = 240) -> np.ndarray:
    for _ in range(n):
        host.step()
    return host.read().copy()


def test_the_stall_check_leaves_the_runs_host_as_its_trim_left_it(tmp_path, monkeypatch
                                                                   ) -> None:
    """Two hosts trimmed alike fly the same bits for 2 s, whether or not one of them
    was checked for its stall (measured on a host of its own, then read from the cache),
    and the measured and the cached limits are the same numbers."""
    from vsim.host.lift_limit import run_lift_limit

    monkeypatch.setenv("VSIM_CACHE_DIR", str(tmp_path))
    sc = load_scenario(SCENARIOS / "ils_standard.toml")
    checked, _, _ = _host_at(sc)
    plain, _, _ = _host_at(sc)
    measured = run_lift_limit(checked, sc.flight_condition())
    cached = run_lift_limit(checked, sc.flight_condition())
    assert list((tmp_path).rglob("lift_limits/*.json"))
    assert cached == measured
    assert 1.25 < sc.flight_condition().vt_fps / measured.v_stall_fps < 1.31
    np.testing.assert_array_equal(_stepped(checked), _stepped(plain))


# ------------------------------------------------------------ the shipped scenarios
def _host_at(scenario):
    """The scenario's host trimmed as prepare() trims it, and its linearization."""
    from vsim.sim.runner import make_host
    from vsim.task.slot import apply_wind

    host = make_host(scenario.aircraft, scenario.dt_s)
    if scenario.task is not None:
        apply_wind(host, scenario)
    trim = host.trim(scenario.flight_condition())
    lin = host.linearize()
    host.reset()
    return host, trim, lin


def _new_findings(names: list[str]) -> dict[str, dict[str, str]]:
    """The stall and roll-mode findings prepare() makes on each scenario (one host per
    flight condition)."""
    from vsim.sim.runner import _long_target, feasibility_findings
    from vsim.vss.following import design_pitch_gains

    hosts: dict = {}
    out = {}
    for name in names:
        sc = load_scenario(SCENARIOS / f"{name}.toml")
        key = (sc.aircraft, sc.flight_condition(), sc.task is not None)
        if key not in hosts:
            hosts[key] = _host_at(sc)
        host, trim, lin = hosts[key]
        gains = design_pitch_gains(lin, host.dt_s)
        found = feasibility_findings(sc, _long_target(sc).model, gains, lin, trim, host)
        out[name] = {f.limit: f.severity for f in found
                     if f.limit in ("stall_margin", "roll_mode")}
    return out


def _shipped_c5a_scenarios() -> list[str]:
    from vsim.sim.scenario import load_scenario as load

    names = []
    for f in sorted(SCENARIOS.glob("*.toml")):
        try:
            sc = load(f)
        except VsimError:  # a campaign file, not a scenario
            continue
        if sc.long.target in ("c5a", "ryan92") and sc.lat.target in ("c5a", "ryan92"):
            names.append(f.stem)
    return names


def test_shipped_c5a_scenarios_draw_no_stall_or_roll_mode_finding() -> None:
    names = _shipped_c5a_scenarios()
    assert {"ils_standard", "lat_calibration", "ryan92_case4_lateral"} <= set(names)
    assert _new_findings(names) == {n: {} for n in names}


def test_the_navion_scenarios_draw_the_stall_and_roll_mode_warnings() -> None:
    """navion_step at the Navion's 176 ft/s: 1.10 V_s; navion_ils at 206 ft/s (1.28 V_s)
    asks the 0.119 s roll mode of the feedback law."""
    assert _new_findings(["navion_step", "navion_ils"]) == {
        "navion_step": {"stall_margin": "warning"},
        "navion_ils": {"roll_mode": "warning"},
    }


def test_the_navion_pass_at_its_own_176_fps_is_refused_before_flight(tmp_path: Path) -> None:
    """The 2026-12-23 pass that stalled the B-26 at 50 s: under 1.1 V_s, an error."""
    from vsim.sim.runner import prepare

    text = (SCENARIOS / "navion_ils.toml").read_text()
    assert "vt_ref_fps = 206.0" in text
    f = tmp_path / "navion_ils_176.toml"
    f.write_text(text.replace("vt_ref_fps = 206.0", "vt_ref_fps = 176.0"))
    with pytest.raises(VsimError) as err:
        prepare(load_scenario(f))
    msg = str(err.value)
    assert "\n" not in msg and "stall_margin" in msg and "176 ft/s" in msg, msg


def test_wheel_reach_is_the_largest_wheel_a_run_can_put_in() -> None:
    """The roll-power check's wheel: full wheel for the ILS pilot (his wing pickup) and
    for a script that steps it (Fig. 20's 60 deg); a script's largest wheel plus the
    wing-leveler's 15 deg otherwise (seed 001 Sec. 4: the wheel stops at 60 deg)."""
    from vsim.core.inceptors import WHEEL_MAX_DEG
    from vsim.sim.runner import wheel_reach
    from vsim.vss.wing_leveler import WHEEL_LIMIT_DEG

    def reach(name: str) -> float:
        return wheel_reach(load_scenario(SCENARIOS / name))

    assert reach("ils_standard.toml") == 1.0
    assert reach("lat_fig20_roll_power.toml") == 1.0
    pitch = load_scenario(SCENARIOS / "freq_pitch.toml")
    assert "wheel_deg" not in pitch.inputs
    assert wheel_reach(pitch) == (WHEEL_LIMIT_DEG / WHEEL_MAX_DEG
                                  if pitch.lat.wing_leveler else 0.0)
    roll = load_scenario(SCENARIOS / "freq_roll.toml")  # a multisine scaled to 2 deg peak
    assert roll.lat.wing_leveler
    assert wheel_reach(roll) == pytest.approx((2.0 + WHEEL_LIMIT_DEG) / WHEEL_MAX_DEG,
                                              abs=0.05 / WHEEL_MAX_DEG)
    assert wheel_reach(roll, scripted=False) == 1.0  # a given pilot may use it all


def test_roll_power_is_judged_at_the_wheel_the_run_reaches() -> None:
    """configuration T's target rolls faster at full wheel than the B26 on full aileron
    (ratio 1.08): the ILS approach is warned, a pitch sweep that never moves the wheel
    past the leveler's quarter is not (the models are linear in the wheel)."""
    from vsim.sim.runner import _long_target, feasibility_findings
    from vsim.vss.following import design_pitch_gains

    found = {}
    for name in ("ils_standard", "freq_pitch"):
        sc = load_scenario(SCENARIOS / f"{name}.toml")
        host, trim, lin = _host_at(sc)
        gains = design_pitch_gains(lin, host.dt_s)
        found[name] = [f for f in feasibility_findings(
            sc, _long_target(sc).model, gains, lin, trim, host) if f.limit == "roll_power"]
    assert [f.severity for f in found["ils_standard"]] == ["warning"]
    assert "after full wheel" in found["ils_standard"][0].message
    assert found["freq_pitch"] == []
    assert check(math.nan, math.nan, 23.8, 22.1, -6.0, None, wheel_reach=0.26) == []
    full = check(math.nan, math.nan, 23.8, 22.1, -6.0, None)
    assert "full wheel" in full[0].message
    share = check(math.nan, math.nan, 30.0, 22.1, -6.0, None, wheel_reach=0.9)
    assert share[0].severity == "warning" and "90 % of full" in share[0].message
    assert "27 deg/s" in share[0].message  # the target's rate at that wheel
    # beyond the host at full wheel stays an error whatever the run's wheel
    assert _limits(check(math.nan, math.nan, 60.0, 22.1, -6.0, None, wheel_reach=0.1)) == {
        "roll_power": "error"}
