"""The textbook airplanes flown on the B-26 host (issue 24): Navion and 747 in the approach.

Bars are the C-5A's: seed 001 Sec. 2's |theta error| < 0.1 deg on a synthetic elevator
step (tests/test_long_vss.py), the pilot-flown ILS the same pitch-following bar as
tests/test_ils_e2e.py, CAL's calibration tolerance on the identified lateral modes
(tests/test_calibration.py), and CAP checked against the closed form omega_sp^2 /
(n/alpha) from each file's own derivatives.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import ROOT, SCENARIOS

from vsim.sim.scenario import load_scenario

#: Seed 001 Sec. 2: synthetic step, |theta_m - theta_a| "generally less than 0.1 degree".
BAR_STEP_MAX_DEG = 0.1


def _fly_step(name: str, duration_s: float):
    from vsim.sim.runner import run

    th = run(load_scenario(SCENARIOS / f"{name}.toml", duration_s=duration_s))
    assert th.complete, th.failure
    assert not th.events_of("disengage")
    return th


def test_b747_step_is_followed_on_the_b26_inside_seed_001s_bar() -> None:
    """scenarios/b747_step.toml, 8 s: |theta error| < 0.1 deg while the model pitches
    more than 3 deg (the 747's -2 deg step; a step the loop must actually follow)."""
    from vsim.analysis.metrics import following_metrics

    th = _fly_step("b747_step", 8.0)
    assert th.meta.long == "b747_approach" and th.meta.long_model == "b747_approach"
    theta_m = np.asarray(th["model/theta_deg"])
    assert theta_m.max() - theta_m[0] > 3.0
    assert following_metrics(th)["theta_error_max_deg"] < BAR_STEP_MAX_DEG


def test_b747_step_states_its_stick_gradients_inside_class_iii_wheel_limits() -> None:
    """The scenario's 30 lb/g (vsim's choice) lies inside MIL-F-8785C's Level 1 wheel
    band at the file's n/alpha: 35/(n/alpha - 1) .. 120/(n/alpha) lb/g."""
    from vsim.targets.target_file import load_target_file

    sc = load_scenario(SCENARIOS / "b747_step.toml")
    t = load_target_file(ROOT / "models" / "targets" / "b747_approach.toml")
    d, v0_fps, g = t.long["derivatives"], t.condition["V0_fps"], t.condition["g_fps2"]
    n_alpha = -v0_fps * d["Z_w"] / g
    assert 3.3 < n_alpha < 3.4
    assert 35.0 / (n_alpha - 1.0) < sc.long.stick_lb_per_g < 120.0 / n_alpha


# ------------------------------------------------------------------ ILS approach
#: Seed 001 Sec. 2, general pilot inputs: theta error "quite small", taken as < 0.3 deg
#: rms (tests/test_long_vss.py's BAR_FORCED_RMS_DEG).
BAR_PILOT_RMS_DEG = 0.3


def _fly_ils(name: str):
    """Fly ``name``: completed, engaged from the start to the flare (no early trip),
    inside the pitch-following bar. Returns the history, the approach and the following
    metrics, and the needles' misses (``ils_bar``: both inside 1 dot from the OM to
    200 ft)."""
    from vsim.analysis.metrics import following_metrics
    from vsim.sim import runner
    from vsim.task.metrics import approach_metrics, ils_bar

    th = runner.run(load_scenario(SCENARIOS / f"{name}.toml"))
    assert th.complete, th.failure
    a = approach_metrics(th)
    assert a["disengaged_before_flare"] is False
    assert a["phase_reached"] in ("flare", "touchdown")
    assert [e.message for e in th.events_of("disengage")] == [
        "safety pilot takes over at the flare (task)"]
    f = following_metrics(th)
    assert f["engaged_from_s"] == 0.0 and f["engaged_to_s"] >= a["events"]["flare"] - 0.1
    assert f["theta_error_rms_deg"] < BAR_PILOT_RMS_DEG
    return th, a, f, ils_bar(a)


@functools.cache
def _flown(name: str):
    return _fly_ils(name)


@pytest.mark.slow
def test_b747_ils_is_flown_to_touchdown_inside_the_pitch_following_bar() -> None:
    """scenarios/b747_ils.toml: the pilot's roll gain capped at full wheel for 15 deg
    of bank (the table's 4.8 deg/s ailerons), his ball loop eased to keep the Dutch
    roll's 0.08. On the rated engines (2026-12-23): flare at 317 s, no trip, theta
    error rms about 0.07 deg (bar 0.3). Before: the bank trip at 140.4 s (-45.2 deg)."""
    _flown("b747_ils")


@pytest.mark.slow
def test_navion_ils_is_flown_to_touchdown_inside_the_pitch_following_bar() -> None:
    """scenarios/navion_ils.toml at the B-26's 206 ft/s (at 176 ft/s the host stalled:
    alpha 22 deg, elevator on its stop at 50 s), the roll gain capped as the 747's.
    Flare at 344 s, no trip, theta error rms about 0.06 deg. The Navion's roll mode
    is flown about 0.27 s, not 0.119 (scenario's note)."""
    _flown("navion_ils")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["b747_ils", "navion_ils"])
def test_textbook_ils_needles_stay_inside_one_dot(name: str) -> None:
    """Both needles inside 1 dot from the OM to 200 ft. On the B26's rated engines
    (2026-12-23) the 747's localizer reached 1.60 dots and the Navion's glide slope 1.29
    with the pilot's loose speed loop (0.05 rad/s, 2 kt deadband); with his speed held to
    the ATP test's +/-5 kt (vsim.task.pilot, 2026-12-24) loc 0.41 / gs 0.41 dots (747)
    and gs 0.81 / loc 0.14 dots (Navion)."""
    misses = _flown(name)[3]
    assert misses == [], misses


def test_navion_ils_flies_the_b26_above_its_approach_stall_margin() -> None:
    """The scenario's speed against the B-26's approach-flap lift (models/aircraft/B26:
    the lift table's 25 deg column tops at CLmax 1.77): at the 27,000 lb approach
    loading and the pass's start altitude CL = W/(q S) leaves V/Vs >= 1.25; the
    Navion's own 176 ft/s left 1.10 (the stall the 2026-12-23 run met at 50 s)."""
    import math
    import xml.etree.ElementTree as ET

    root = ET.parse(ROOT / "models" / "aircraft" / "B26" / "B26.xml").getroot()
    s_ft2 = float(root.find("metrics/wingarea").text)
    lift = next(f for f in root.iter("function") if f.get("name") == "aero/force/Lift_alpha_flap")
    rows = [line.split() for line in lift.find(".//tableData").text.strip().splitlines()]
    col = rows[0].index("25") + 1  # the first row names the flap columns; rows lead with alpha
    clmax = max(float(r[col]) for r in rows[1:])
    assert 1.7 < clmax < 1.8
    sc = load_scenario(SCENARIOS / "navion_ils.toml")
    w_lb = 27000.0  # B26.xml's approach loading: 22,370 empty + 1,100 crew/VSS + 3,530 fuel
    rho = 0.0023769 * (1.0 - 6.8756e-6 * 2488.0) ** 4.2559  # ISA at the start, slug/ft^3

    def v_over_vs(vt_fps: float) -> float:
        return math.sqrt(clmax * 0.5 * rho * vt_fps**2 * s_ft2 / w_lb)

    assert v_over_vs(176.0) < 1.12
    assert v_over_vs(sc.task.vt_ref_fps) >= 1.25


# ------------------------------------------------------------------ HQ and CAP
def _cap_closed_form(name: str) -> float:
    """CAP = omega_sp^2 / (n/alpha) from the file's derivatives, 1/s^2 per g.

    Short-period approximation of (1 - Z_wdot) w' = Z_w w + (V0 + Z_q) q,
    q' = M_w w + M_wdot w' + M_q q: omega_sp^2 = (Z_w M_q - (V0 + Z_q) M_w)/(1 - Z_wdot);
    n/alpha = -V0 Z_w / ((1 - Z_wdot) g) (docs/targets.md's n_z with the w' row).
    """
    from vsim.targets.target_file import load_target_file

    t = load_target_file(ROOT / "models" / "targets" / f"{name}.toml")
    d, v0, g = t.long["derivatives"], t.condition["V0_fps"], t.condition.get("g_fps2", 32.2)
    zwd, zq = d.get("Z_wdot", 0.0), d.get("Z_q", 0.0)
    omega2 = (d["Z_w"] * d["M_q"] - (v0 + zq) * d["M_w"]) / (1.0 - zwd)
    n_alpha = -v0 * d["Z_w"] / ((1.0 - zwd) * g)
    return omega2 / n_alpha


@pytest.mark.parametrize(("name", "cap_s2", "level"), [
    # Navion (Teper Table X-D): (2.0244 x 2.0767 + 176 x 0.04997)/(176 x 2.0244/32.2)
    # = 13.00/11.07 = 1.175
    ("navion", 1.175, 1),
    # 747 (CR-2144 FC 1): (0.17478 + 214.71 x 0.0017679)/0.9666 / 3.479 = 0.5735/3.479
    # = 0.165 (Z_wdot +0.0334: Table IX-4's sign, which the old Roskam file had negative)
    ("b747_approach", 0.165, 1),
])
def test_hq_target_cap_is_the_closed_form(name: str, cap_s2: float, level: int,
                                          capsys) -> None:
    """vsim hq --target: CAP within 5 % of omega_sp^2/(n/alpha) (the approximation
    leaves out the phugoid's coupling) and its MIL-F-8785C Cat C Level."""
    import json

    from vsim.cli.main import main

    closed = _cap_closed_form(name)
    assert closed == pytest.approx(cap_s2, rel=0.01)
    assert main(["hq", "--target", name, "--json"]) == 0
    c = json.loads(capsys.readouterr().out)["criteria"]["cap_s2"]
    assert c["value"] == pytest.approx(closed, rel=0.05)
    assert c["level"] == level


# ------------------------------------------------------------------ lateral calibration
@pytest.mark.slow
def test_b747_lateral_calibration_identifies_the_files_modes(tmp_path) -> None:
    """vsim calibrate --target b747_approach: the roll mode and Dutch roll identified from
    the flights inside CAL's Table I bar (vsim.vss.gain_design.BAR: tau_r 5 %, period
    3 %, zeta_d 0.01) of the file's own modes (vsim modes --target: tau_r 0.902 s, Dutch
    roll 0.734 rad/s, zeta 0.0881; NASA CR-2144's). 2026-12-23: two rounds, worst 0.30
    bar (tau_r 0.915 s)."""
    import json

    from vsim.cli.main import main
    from vsim.core.modes import lateral_modes
    from vsim.targets.registry import lat_model
    from vsim.vss.gain_design import bar_error

    out = tmp_path / "cal"
    assert main(["calibrate", "--target", "b747_approach", "--out", str(out),
                 "--no-write"]) == 0
    ident = json.loads((out / "metrics.json").read_text())["identified"]
    modes = {m.name: m for m in lateral_modes(lat_model("b747_approach").system)}
    dr = modes["dutch_roll"]
    file_modes = {"tau_r_s": modes["roll"].tau_s, "zeta_d": dr.zeta,
                  "period_d_s": 2 * np.pi / (dr.omega_n_rad_s * np.sqrt(1 - dr.zeta**2))}
    for key, value in file_modes.items():
        assert abs(bar_error(key, ident[key], value)) <= 1.0, (key, ident[key], value)
