"""MIL-F-8785C Class III Category C Levels (vsim.analysis.hq) and the `vsim hq` command.

Bounds used (public-data.md; choices in docs/handling_qualities.md):
short-period zeta L1 0.35-1.30, L2 0.25-2.00, L3 >= 0.15; CAP L1 0.16-3.6,
L2 0.096-10; phugoid zeta L1 >= 0.04, L2 >= 0, L3 T2 >= 55 s; roll tau
L1 <= 1.4, L2 <= 3.0, L3 <= 10 s; spiral T2 L1 >= 12, L2 >= 8, L3 >= 4 s;
Dutch roll zeta 0.08/0.02/0, zeta*omega 0.10/0.05/-, omega 0.4 rad/s;
time to bank 30 deg L1 2.5, L2 4.0, L3 6.0 s.
"""

from __future__ import annotations

import json
import math

import control as ct
import numpy as np
import pytest

from vsim.analysis import hq
from vsim.cli.main import main
from vsim.core.errors import VsimError
from vsim.targets import c5a

N_ALPHA = 206.0 / 32.2 * 0.3875  # seed 001 App. I: (V0/g)(-z_alpha) = 2.4790 g/rad


# --- Level logic on numbers ------------------------------------------------------------


@pytest.mark.parametrize(
    "name,value,level",
    [
        ("short_period_zeta", 0.70, 1),  # inside 0.35-1.30
        ("short_period_zeta", 0.30, 2),  # below 0.35, inside 0.25-2.0
        ("short_period_zeta", 2.10, 3),  # above 2.0, >= 0.15
        ("short_period_zeta", 0.10, 4),  # below Level 3's 0.15
        ("cap_s2", 0.16, 1),  # on the L1 boundary counts as inside
        ("cap_s2", 0.12, 2),
        ("cap_s2", 0.05, 3),  # below 0.096; Level 3 sets no CAP bound
        ("cap_s2", 12.0, 3),  # above 10
        ("roll_tau_s", 1.4, 1),
        ("roll_tau_s", 2.0, 2),
        ("roll_tau_s", 11.0, 4),
        ("spiral_t_double_s", math.inf, 1),  # convergent spiral
        ("spiral_t_double_s", 9.0, 2),  # seed 001's flown 8-10 s
        ("spiral_t_double_s", 5.0, 3),
        ("dutch_roll_zeta_omega_rad_s", 0.07, 2),
        ("dutch_roll_omega_rad_s", 0.3, 4),
        ("time_to_bank_30_s", 2.5, 1),
        ("time_to_bank_30_s", 4.5, 3),
        ("time_to_bank_30_s", 6.5, 4),
    ],
)
def test_level_of_value(name, value, level):
    assert hq.evaluate(name, value).level == level


def test_phugoid_levels():
    # zeta 0.05 >= 0.04: Level 1; zeta 0.01: Level 2; zeta -0.01 with T2 60 s >= 55: Level 3
    assert hq.phugoid_criterion(0.05).level == 1
    assert hq.phugoid_criterion(0.01).level == 2
    assert hq.phugoid_criterion(-0.01, 60.0).level == 3
    assert hq.phugoid_criterion(-0.01, 40.0).level == 4
    with pytest.raises(VsimError, match="time to double"):
        hq.phugoid_criterion(-0.01)
    # the JSON states Level 3's requirement (MIL-F-8785C 3.2.1.2: T2 >= 55 s), not
    # "no requirement" (null), which a review found it said
    bounds = hq.phugoid_criterion(0.05).bounds.as_dict()
    assert bounds["level3"] == {"t_double_min_s": hq.PHUGOID_L3_T_DOUBLE_MIN_S} == {
        "t_double_min_s": 55.0}


def test_overall_is_worst():
    c = hq.lat_criteria_from_modes(1.0, 9.0, 0.16, 0.757, 2.0)
    # spiral 9 s is Level 2, all else Level 1
    assert c["spiral_t_double_s"].level == 2
    assert hq.overall_level(c) == 2


@pytest.mark.parametrize(
    "rating,level", [(1.0, 1), (3.44, 1), (3.5, 1), (4.11, 2), (6.5, 2), (6.88, 3), (10.0, 3)]
)
def test_rating_to_level(rating, level):
    assert hq.rating_to_level(rating) == level


def test_rating_out_of_scale():
    with pytest.raises(VsimError, match="allowed 1..10"):
        hq.rating_to_level(0.0)


# --- hand-made models --------------------------------------------------------------


def _long_model(omega_sp, zeta_sp, omega_p, zeta_p, n_alpha):
    """Decoupled 4-state model: short period in (alpha, q), phugoid in (dV, theta)."""
    # short period: alpha' = -a alpha + q ; q' = -b alpha - c q  -> s^2 + (a+c)s + (ac+b)
    a = 0.5
    c = 2 * zeta_sp * omega_sp - a
    b = omega_sp**2 - a * c
    # phugoid: dV' = -2 zeta_p omega_p dV - g theta ; theta' = (omega_p^2 / g) dV
    g = 32.2
    A = np.array(
        [
            [-2 * zeta_p * omega_p, 0.0, -g, 0.0],
            [0.0, -a, 0.0, 1.0],
            [omega_p**2 / g, 0.0, 0.0, 0.0],
            [0.0, -b, 0.0, -c],
        ]
    )
    C = np.zeros((2, 4))
    C[0, 1] = n_alpha
    C[1, 1] = 1.0
    return ct.ss(
        A, np.zeros((4, 1)), C, np.zeros((2, 1)),
        states=["dV_fps", "alpha_rad", "theta_rad", "q_rad_s"], inputs=["delta_e_rad"],
        outputs=["n_z_g", "alpha_rad"], name="hand_long",
    )  # fmt: skip


def test_long_criteria_hand_model():
    """omega_sp 0.5 rad/s, zeta 0.3, n/alpha 2.0 g/rad: CAP = 0.25/2.0 = 0.125 s^-2,
    below 0.16 but >= 0.096 -> Level 2; zeta 0.3 < 0.35 -> Level 2; phugoid zeta 0.03
    < 0.04 -> Level 2. Overall 2."""
    c = hq.longitudinal_criteria(_long_model(0.5, 0.3, 0.15, 0.03, 2.0))
    assert c["cap_s2"].value == pytest.approx(0.125, rel=1e-9)
    assert [c[k].level for k in ("short_period_zeta", "cap_s2", "phugoid")] == [2, 2, 2]
    assert c["phugoid"].value == pytest.approx(0.03, rel=1e-9)


def test_time_to_bank_pure_roll_closed_form():
    """Roll-only model p' = -p/tau + L da, phi' = p, ideal step: phi(t) = L tau [t - tau(1 -
    e^{-t/tau})]. tau 1 s, L tau = 0.3 rad/s (17.2 deg/s): 30 deg (0.5236 rad) needs
    t - (1 - e^-t) = 1.7453, t = 2.6765 s (2.6765 - 1 + 0.0688) -> Level 2."""
    tau, L = 1.0, 0.3
    A = np.array([[-1 / tau, 0.0], [1.0, 0.0]])
    sys = ct.ss(A, [[L], [0.0]], np.eye(2), 0, states=["p_rad_s", "phi_rad"],
                inputs=["delta_a_rad"], outputs=["p_rad_s", "phi_rad"])  # fmt: skip
    t = hq.time_to_bank_s(sys, 1.0, dt_s=0.001)
    assert t - (1 - math.exp(-t)) == pytest.approx(math.radians(30) / (L * tau), abs=1e-5)
    assert t == pytest.approx(2.6765, abs=1e-3)
    assert hq.evaluate("time_to_bank_30_s", t).level == 2


def test_spiral_classified_with_the_heading_state_present():
    """hq grades the spiral from vsim.core.modes on the full lateral model, psi included:
    Table I CALCULATED gives T2 = 22.5 s (seed 001), Table III holds it."""
    from vsim.targets.lateral import c5a_lateral

    sys = c5a_lateral("T")
    assert "psi_rad" in sys.state_labels
    r = hq.lateral_criteria(sys)
    assert r["spiral_t_double_s"].value == pytest.approx(22.5, rel=0.01)


# --- C-5A configurations, checked by hand ----------------------------------------------


def test_c5a_F_long_level_1():
    """F: f_nsp 0.16 cps -> omega = 2 pi 0.16 = 1.0053 rad/s (synthesized set exact);
    CAP = 1.0106/2.4790 = 0.4077 in 0.16-3.6 -> L1; zeta 0.7 in 0.35-1.30 -> L1;
    zeta_p 0.05 >= 0.04 -> L1 (seed 001 Table II)."""
    r = hq.c5a_hq(long="F")
    assert r.criteria["cap_s2"].value == pytest.approx(
        (2 * math.pi * 0.16) ** 2 / N_ALPHA, rel=1e-6
    )
    assert r.criteria["short_period_zeta"].value == pytest.approx(0.7, rel=1e-6)
    assert r.level == 1


def test_c5a_H_long_level_2_on_cap():
    """H: 0.10 cps -> omega^2 = 0.39478; CAP = 0.39478/2.4790 = 0.15925 < 0.16 -> L2
    (it would be L1 against seed 003's rounded 0.15)."""
    r = hq.c5a_hq(long="H")
    assert r.criteria["cap_s2"].value == pytest.approx(0.15925, abs=5e-5)
    assert r.criteria["cap_s2"].level == 2
    assert r.level == 2


def test_c5a_I_long_level_3_on_cap():
    """I: 0.064 cps -> omega^2 = 0.16170; CAP = 0.06523 < 0.096 -> L3."""
    r = hq.c5a_hq(long="I")
    assert r.criteria["cap_s2"].value == pytest.approx(0.06523, abs=5e-5)
    assert r.level == 3


def _lag_delay_s(lat, t_with_lag_s):
    """How much later than an ideal full-aileron step the lagged one banks 30 deg, s.

    Seed 001 Sec. 3 (Figs. 12-14): CAL's lag turns a full-wheel step into a near-ramp
    reaching full aileron in 0.6 s; a linear airplane's response to a ramp of 0.6 s is
    its step response delayed by the ramp's centroid, 0.3 s. (The 2.23 cps, zeta 0.7
    lag without its rate limit would delay it 2 zeta / omega_n = 0.10 s; no lag, 0.)
    """
    from vsim.targets.lateral import c5a_lateral, lateral_derivatives

    da = float(lateral_derivatives(lat).delta_a_max_rad)
    return t_with_lag_s - hq.time_to_bank_s(c5a_lateral(lat), da)


def test_c5a_T_lateral():
    """T: tau_R 1.0 <= 1.4 -> L1; spiral T2 = ln2/0.0307 = 22.6 s >= 12 -> L1 (Table I: 22.5);
    Dutch roll zeta 0.157 >= 0.08, zeta*omega 0.119 >= 0.10, omega 0.757 >= 0.4 -> L1
    (Table I: .1578, .757). Time to bank: (pb/2u)max 0.22 -> p_max = 0.22*2*206/219
    = 0.414 rad/s = 23.7 deg/s; ~30/23.7 + tau_R/2 + lag ~ 1.3 + 0.5 + 0.3 = 2.1 s -> L1."""
    r = hq.c5a_hq(lat="T")
    c = r.criteria
    assert c["roll_tau_s"].value == pytest.approx(1.0, rel=1e-6)
    assert c["spiral_t_double_s"].value == pytest.approx(22.5, rel=0.01)
    assert c["dutch_roll_zeta"].value == pytest.approx(0.1578, rel=0.01)
    assert c["dutch_roll_omega_rad_s"].value == pytest.approx(0.757, rel=0.01)
    assert c["time_to_bank_30_s"].value == pytest.approx(2.1, abs=0.3)
    assert _lag_delay_s("T", c["time_to_bank_30_s"].value) == pytest.approx(0.3, abs=0.05)
    assert r.level == 1
    flown = hq.c5a_hq(lat="T", spiral_as_flown=True)
    assert flown.criteria["spiral_t_double_s"].value == 8.0  # Table III "8-10", worse end
    assert flown.level == 2


def test_c5a_W_lateral_time_to_bank_level_3():
    """W: (pb/2u)max 0.08 -> p_max = 0.08*2*206/219 = 0.1505 rad/s = 8.62 deg/s;
    30/8.62 + tau_R (1.0) + lag ~ 3.5 + 1.0 + 0.3 = 4.8 s: over 4.0, under 6.0 -> L3."""
    c = hq.c5a_hq(lat="W").criteria["time_to_bank_30_s"]
    assert c.value == pytest.approx(4.8, abs=0.3)
    assert _lag_delay_s("W", c.value) == pytest.approx(0.3, abs=0.05)
    assert c.level == 3


# --- CLI -------------------------------------------------------------------------------


def test_cli_json_schema(capsys):
    assert main(["hq", "--long", "F", "--lat", "T", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["standard"] == "MIL-F-8785C" and d["flight_phase_category"] == "C"
    assert set(d["criteria"]) == set(hq.LONG_CRITERIA) | set(hq.LAT_CRITERIA)
    for name, c in d["criteria"].items():
        assert set(c) >= {"value", "unit", "level", "bounds"}, name
        assert set(c["bounds"]) >= {"level1", "level2", "level3", "source"}, name
        assert c["level"] in (1, 2, 3, 4)
        assert "MIL-F-8785C" in c["bounds"]["source"]
    assert d["overall_level"] == max(c["level"] for c in d["criteria"].values())
    assert d["levels"] == {"longitudinal": 1, "lateral": 1}
    assert d["criteria"]["cap_s2"]["bounds"]["level1"] == {"min": 0.16, "max": 3.6}
    assert d["criteria"]["dutch_roll_zeta"]["bounds"]["level1"]["max"] is None  # unbounded


def test_cli_unknown_configuration_is_one_line(capsys):
    assert main(["hq", "--long", "ZZ"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "unknown longitudinal configuration 'ZZ'" in err
    assert "BASE" in err  # lists the valid names
    assert main(["hq", "--lat", "Z"]) == 2
    assert "lost" in capsys.readouterr().err


def test_cli_needs_a_configuration(capsys):
    assert main(["hq"]) == 2
    assert "--compare" in capsys.readouterr().err
    assert main(["hq", "--long", "F", "--figure", "x.png"]) == 2


def test_cli_compare_and_figure(tmp_path, capsys):
    png = tmp_path / "hq.png"
    assert main(["hq", "--compare", "--json", "--figure", str(png)]) == 0
    rows = json.loads(capsys.readouterr().out)
    names = {(r["axis"], r["config"]) for r in rows}
    for n in ("D", "F", "H", "I", "J", "K", "L", "Q", "S", "BASE"):  # seed 001 Table II
        assert ("longitudinal", n) in names
    for n in ("N", "O", "P", "R", "T", "U", "V", "W", "X"):  # seed 001 Table III (Z lost)
        assert ("lateral", n) in names
    by = {(r["axis"], r["config"]): r for r in rows}
    assert by[("longitudinal", "F")]["rating_level"] == 1  # 3.44
    assert by[("longitudinal", "Q")]["rating_level"] == 2  # 6.5 on the boundary
    assert by[("lateral", "O")]["rating_level"] == 3  # 8.9
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["hq", "--compare"]) == 0
    assert "agreement:" in capsys.readouterr().out


@pytest.mark.parametrize("long_name", c5a.long_config_names())
def test_cli_text_lists_every_bound_for_every_longitudinal_configuration(long_name, capsys):
    # The phugoid's Level 3 is a time-to-double requirement (MIL-F-8785C 3.2.1.2: T2 >= 55 s),
    # not an interval: the text shows it by name instead of failing on it.
    assert main(["hq", "--long", long_name, "--lat", "T"]) == 0
    lines = capsys.readouterr().out.splitlines()
    phugoid = next(line for line in lines if line.strip().startswith("phugoid"))
    assert "3: t_double_min_s 55" in phugoid
    criteria = [line for line in lines if "Level" in line and "[" in line]
    assert len(criteria) == len(hq.LONG_CRITERIA) + len(hq.LAT_CRITERIA)
