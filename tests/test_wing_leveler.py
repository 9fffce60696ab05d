"""The scripted wing-leveler (vsim.vss.wing_leveler) and when a scenario flies it."""

import math

import pytest
from conftest import SCENARIOS as SCEN

from vsim.core.errors import ConfigError
from vsim.sim.scenario import load_scenario
from vsim.vss.wing_leveler import (
    K_P_DEG_PER_DEG_S,
    K_PHI_DEG_PER_DEG,
    WHEEL_LIMIT_DEG,
    leveler_wheel_deg,
    pack_leveler,
)


def test_right_bank_gets_left_wheel_within_the_limit():
    P = pack_leveler(True)
    # right wing down 2 deg, rolling left 1 deg/s: -K_phi 2 + K_p 1 deg of wheel
    w = leveler_wheel_deg(math.radians(2.0), math.radians(-1.0), P)
    assert w == pytest.approx(-K_PHI_DEG_PER_DEG * 2.0 + K_P_DEG_PER_DEG_S * 1.0)
    assert leveler_wheel_deg(math.radians(60.0), 0.0, P) == -WHEEL_LIMIT_DEG
    assert leveler_wheel_deg(math.radians(60.0), 0.0, pack_leveler(False)) == 0.0
    # a bank hold: at the held bank and not rolling, no wheel
    held = leveler_wheel_deg(math.radians(30.0), 0.0, pack_leveler(True, 30.0))
    assert held == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name, on", [
    ("long_fig11.toml", True), ("long_step_case5.toml", True),
    ("long_doublet_case4.toml", True), ("long_forced_case6.toml", True),
    ("lat_fig15_17_aileron.toml", False), ("ryan92_case4_lateral.toml", False),
    ("ils_standard.toml", False),
])
def test_on_by_default_for_scripts_that_leave_the_wheel_alone(name, on):
    assert load_scenario(SCEN / name).lat.wing_leveler is on


def _scenario(tmp_path, lat, extra=""):
    p = tmp_path / "s.toml"
    p.write_text(f"[scenario]\nname = 's'\n[lat]\n{lat}\n{extra}", encoding="utf-8")
    return p


def test_the_file_says_otherwise(tmp_path):
    assert load_scenario(_scenario(tmp_path, "wing_leveler = false")).lat.wing_leveler is False
    s = load_scenario(_scenario(tmp_path, "wing_leveler = true\nbank_hold_deg = 45",
                                "[inputs]\nwheel_deg = 1.0\n"))
    assert s.lat.wing_leveler is True and s.lat.bank_hold_deg == 45.0


def test_bad_bank_hold_and_task_are_one_line(tmp_path):
    with pytest.raises(ConfigError, match=r"lat.bank_hold_deg = 75.0: allowed -60 to 60"):
        load_scenario(_scenario(tmp_path, "bank_hold_deg = 75"))
    text = (SCEN / "ils_standard.toml").read_text(encoding="utf-8")
    p = tmp_path / "ils.toml"
    p.write_text(text.replace("[lat]", "[lat]\nwing_leveler = true") if "[lat]" in text
                 else text + "\n[lat]\nwing_leveler = true\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="lat.wing_leveler = true: only for a scripted run"):
        load_scenario(p)


def test_a_loose_hold_is_the_files_gains(tmp_path):
    s = load_scenario(_scenario(tmp_path, "wing_leveler = true\nleveler_k_phi_deg_per_deg = 0.2"
                                "\nleveler_k_p_deg_per_deg_s = 0", "[inputs]\nwheel_deg = 1.0\n"))
    assert (s.lat.leveler_k_phi_deg_per_deg, s.lat.leveler_k_p_deg_per_deg_s) == (0.2, 0.0)
    P = pack_leveler(True, 0.0, 0.2, 0.0)
    assert leveler_wheel_deg(math.radians(2.0), math.radians(5.0), P) == pytest.approx(-0.4)
    assert load_scenario(SCEN / "freq_roll.toml").lat.leveler_k_phi_deg_per_deg == 0.2
    with pytest.raises(ConfigError, match=r"lat.leveler_k_p_deg_per_deg_s = -1.0: allowed 0 to 5"):
        load_scenario(_scenario(tmp_path, "leveler_k_p_deg_per_deg_s = -1.0"))
