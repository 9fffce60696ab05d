"""Configurations of the user's: a Table II row with fields changed, and sweeps of them.

A derived configuration ("BASE@zeta_sp=0.35,f_nsp_cps=0.25") keeps every
Table II field it does not change, is unrated, and its model is synthesized for
its own modes as the seed's rows are. Campaign files sweep them (``vary``) and
the summary lays them out on the short-period plane.
"""

import math

import numpy as np
import pytest
from conftest import SCENARIOS

from vsim.core.errors import ConfigError, VsimError
from vsim.targets.c5a import DERIVABLE, long_config
from vsim.targets.longitudinal import c5a_longitudinal, long_derivatives

# seed 001 Table II row BASE: f_nsp 0.10 cps, zeta_sp 0.7 (Sec. 2 list), 100 lb/g, 8 in/g;
# phugoid 0.19 rad/s, zeta 0.05 (Sec. 2 text)
BASE_F_NSP, BASE_ZETA, BASE_LB_G, BASE_IN_G = 0.10, 0.7, 100.0, 8.0
OMEGA_P, ZETA_P = 0.19, 0.05


def _quadratic_roots(omega: float, zeta: float) -> np.ndarray:
    return np.roots([1.0, 2.0 * zeta * omega, omega**2])


def test_a_derived_row_changes_only_what_it_names():
    base = long_config("BASE")
    cfg = long_config("BASE@zeta_sp=0.35")
    assert (base.f_nsp_cps, base.zeta_sp, base.stick_force_lb_per_g,
            base.stick_travel_in_per_g) == (BASE_F_NSP, BASE_ZETA, BASE_LB_G, BASE_IN_G)
    assert cfg.zeta_sp == 0.35 and cfg.f_nsp_cps == BASE_F_NSP
    assert cfg.omega_sp_rad_s == pytest.approx(2 * math.pi * BASE_F_NSP, rel=1e-15)
    assert (cfg.stick_force_lb_per_g, cfg.stick_travel_in_per_g) == (BASE_LB_G, BASE_IN_G)
    assert (cfg.omega_p_rad_s, cfg.zeta_p) == (OMEGA_P, ZETA_P)
    # nobody flew it: no rating; it says where it came from
    assert cfg.rating_mean is None and cfg.n_ratings == 0 and cfg.is_derived
    assert cfg.base == "BASE" and "zeta_sp 0.35 (row: 0.7)" in cfg.source
    assert not base.is_derived
    # the spring follows from the gradients: 50 lb/g over 8 in/g
    assert long_config("BASE@stick_force_lb_per_g=50").force_per_travel_lb_per_in == 6.25


def test_the_name_is_canonical_and_reads_back_as_the_same_configuration():
    cfg = long_config(" base@ zeta_sp = 0.1234567 , f_nsp_cps=0.25")
    assert cfg.name == "BASE@f_nsp_cps=0.25,zeta_sp=0.1234567"
    assert long_config(cfg.name) == cfg
    assert long_config("BASE@zeta_sp=1").name == "BASE@zeta_sp=1"


@pytest.mark.parametrize("f_nsp, zeta", [(0.25, 0.35), (0.4, 1.3), (0.064, 2.0), (0.5, 0.05)])
def test_the_model_has_the_modes_asked_for(f_nsp, zeta):
    """Off the p. 18 schedule (0.25, 0.4, 0.5 cps) and overdamped (1.3, 2.0) alike."""
    sys = c5a_longitudinal(f"BASE@f_nsp_cps={f_nsp},zeta_sp={zeta}")
    got = np.sort_complex(np.linalg.eigvals(sys.A))
    want = np.sort_complex(np.concatenate([_quadratic_roots(2 * math.pi * f_nsp, zeta),
                                           _quadratic_roots(OMEGA_P, ZETA_P)]))
    np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-9)


def test_an_f_nsp_off_the_schedule_starts_from_the_nearest_row():
    d = long_derivatives("BASE@f_nsp_cps=0.25")
    assert "row f_nsp 0.16 cps" in d.source and d.f_nsp_cps == 0.25
    assert "omega_sp 1.5708 rad/s" in d.source
    # the published set is only what p. 18 prints
    with pytest.raises(ConfigError, match=r"no \[\[schedule\]\] row for f_nsp_cps = 0.25"):
        long_derivatives("BASE@f_nsp_cps=0.25", "published")
    # on a printed frequency the published row is the row itself
    assert long_derivatives("BASE@zeta_sp=0.35", "published").f_nsp_cps == BASE_F_NSP


@pytest.mark.parametrize(
    "name, match",
    [
        ("BASE@", r"give a Table II row and at least one field"),
        ("@zeta_sp=0.3", r"give a Table II row"),
        ("BASE@omega=1", r"unknown field 'omega'; allowed: f_nsp_cps 0.064..0.5, zeta_sp"),
        ("BASE@zeta_sp", r"zeta_sp needs a value"),
        ("BASE@zeta_sp=x", r"zeta_sp = 'x' is not a number"),
        ("BASE@zeta_sp=0.3,zeta_sp=0.4", r"zeta_sp given twice"),
        ("BASE@zeta_sp=2.5", r"zeta_sp = 2.5 outside 0.05..2"),
        ("BASE@f_nsp_cps=0.03", r"f_nsp_cps = 0.03 outside 0.064..0.5"),
        ("BASE@zeta_sp=nan", r"zeta_sp = nan outside"),
        ("BASE@stick_travel_in_per_g=0", r"stick_travel_in_per_g = 0 outside 0.25..12"),
    ],
)
def test_bad_derived_names_are_one_line_errors(name, match):
    with pytest.raises(ConfigError, match=match) as err:
        long_config(name)
    assert "\n" not in str(err.value)


def test_an_unknown_row_names_the_rows():
    with pytest.raises(VsimError, match=r"unknown longitudinal configuration 'QQ'; valid: D, F"):
        long_config("QQ@zeta_sp=0.5")


def test_every_derivable_range_is_graded_by_the_hq_criteria():
    """The range's corners have a short period and a phugoid that vsim.analysis.hq can tell apart.

    At zeta_sp 0.05 both modes have the phugoid's damping: only their frequencies,
    seen in CAP = omega_sp^2 / (n/alpha), tell them apart.
    """
    from vsim.analysis.hq import c5a_hq

    n_alpha = 206.0 / 32.2 * 0.3875  # seed 001 App. I: (V0/g)(-z_alpha), g/rad
    (f_lo, f_hi), (z_lo, z_hi) = DERIVABLE["f_nsp_cps"], DERIVABLE["zeta_sp"]
    for f in (f_lo, f_hi):
        for z in (z_lo, 1.0, z_hi):
            r = c5a_hq(long=f"BASE@f_nsp_cps={f},zeta_sp={z}")
            assert r.criteria["short_period_zeta"].value == pytest.approx(z, abs=1e-9)
            assert r.criteria["cap_s2"].value == pytest.approx(
                (2 * math.pi * f) ** 2 / n_alpha, rel=1e-6)
            assert r.criteria["phugoid"].value == pytest.approx(ZETA_P, abs=1e-9)


def test_predicted_levels_follow_the_mil_f_8785c_bounds():
    """Cat C short-period damping: Level 1 0.35-1.30, 2 from 0.25, 3 from 0.15 (hq table).

    CAP = omega_sp^2 / (n/alpha): BASE (0.628 rad/s) is just under Level 1's 0.16; at
    0.25 cps (1.571 rad/s) CAP is 0.16 x (0.25 / 0.10)^2 = 6.25 times BASE's.
    """
    from vsim.analysis.hq import c5a_hq

    def level(name, criterion):
        return c5a_hq(long=name).criteria[criterion]

    assert level("BASE@zeta_sp=0.5", "short_period_zeta").level == 1
    assert level("BASE@zeta_sp=0.3", "short_period_zeta").level == 2
    assert level("BASE@zeta_sp=0.2", "short_period_zeta").level == 3
    assert level("BASE@zeta_sp=0.1", "short_period_zeta").level == 4
    cap_base = level("BASE", "cap_s2").value
    cap = level("BASE@f_nsp_cps=0.25", "cap_s2")
    assert cap.value == pytest.approx(cap_base * (0.25 / 0.10) ** 2, rel=1e-9)
    assert level("BASE", "cap_s2").level == 2 and cap.level == 1


def test_a_scenario_takes_a_derived_configuration(tmp_path):
    from vsim.sim.scenario import load_scenario

    sc = load_scenario(SCENARIOS / "long_step_case5.toml", long="BASE@zeta_sp=0.35")
    assert sc.long.config == "BASE@zeta_sp=0.35"
    with pytest.raises(ConfigError, match=r"long_step_case5.toml: long.config: configuration "
                                          r"'BASE@zeta_sp=9': zeta_sp = 9 outside 0.05..2"):
        load_scenario(SCENARIOS / "long_step_case5.toml", long="BASE@zeta_sp=9")
    with pytest.raises(ConfigError, match=r"allowed D, F, .* or a row with fields changed"):
        load_scenario(SCENARIOS / "long_step_case5.toml", long="QQ")


def test_the_b26_follows_a_derived_model_within_cal_bar():
    """Seed 001 Fig. 5's 2 deg computer step, on a faster, lightly damped short period.

    The run's model is the derived one: its pitch rate is python-control's
    response of that model (ZOH at the host step, the input held), and not
    BASE's. CAL's step bar (Sec. 2): |theta_m - theta_a| < 0.1 deg throughout.
    """
    import control as ct

    from vsim.sim.runner import run
    from vsim.sim.scenario import load_scenario

    name = "BASE@f_nsp_cps=0.25,zeta_sp=0.35"
    th = run(load_scenario(SCENARIOS / "long_step_case5.toml", long=name, duration_s=12.0))
    assert th.complete and th.meta.long == name
    assert np.abs(th["model/theta_deg"] - th["host/theta_deg"]).max() < 0.1
    dt = th.meta.dt_s
    n = int(round(th.t_s[-1] / dt)) + 1
    t = np.arange(n) * dt
    # scenarios/long_step_case5.toml: -2 deg (nose up) into the computer from t = 1 s
    de = np.where(t >= 1.0 - 1e-9, math.radians(-2.0), 0.0)
    u = np.vstack([de, np.zeros(n)])
    frames = np.round(th.t_s / dt).astype(int)

    def q_deg_s(config):
        sys = ct.c2d(c5a_longitudinal(config)[1, :], dt)  # output q_rad_s, ZOH
        return np.degrees(np.ravel(ct.forced_response(sys, T=t, U=u).outputs)[frames])

    want, base = q_deg_s(name), q_deg_s("BASE")
    np.testing.assert_allclose(th["model/q_deg_s"], want, atol=1e-6)
    assert np.abs(want - base).max() > 0.1  # BASE's model would not pass


# ------------------------------------------------------------------ lateral

def test_a_derived_lateral_row_changes_tau_r_or_roll_power():
    from vsim.targets.c5a import lat_config

    t = lat_config("T")  # seed 001 Table III row T: tau_R 1.0 s, (pb/2u)max 0.22
    assert (t.tau_r_s, t.pb2u_max) == (1.0, 0.22)
    cfg = lat_config("t@pb2u_max=0.1, tau_r_s=0.8")
    assert cfg.name == "T@tau_r_s=0.8,pb2u_max=0.1" and lat_config(cfg.name) == cfg
    assert (cfg.tau_r_s, cfg.pb2u_max, cfg.base, cfg.rating_mean) == (0.8, 0.1, "T", None)
    assert cfg.dutch_roll_zeta == t.dutch_roll_zeta and cfg.is_derived and not t.is_derived


@pytest.mark.parametrize(
    "name, match",
    [
        ("C5A@tau_r_s=1", r"'C5A' has no Table III tau_R and roll power; derive from a Table III"),
        ("Z@tau_r_s=1", r"'Z' has no Table III tau_R"),
        ("T@zeta_sp=0.5", r"unknown field 'zeta_sp'; allowed: tau_r_s 0.6..1.4, pb2u_max"),
        ("T@tau_r_s=0.4", r"tau_r_s = 0.4 outside 0.6..1.4"),
        ("T@pb2u_max=0.3", r"pb2u_max = 0.3 outside 0.05..0.22"),
    ],
)
def test_bad_derived_lateral_names_are_one_line_errors(name, match):
    from vsim.targets.c5a import lat_config

    with pytest.raises(ConfigError, match=match):
        lat_config(name)


def test_the_lateral_model_has_the_roll_mode_and_power_asked_for():
    """Roll root -1/tau_R; (pb/2u)max of the full-wheel step through CAL's lag; Dutch
    roll and spiral those of every Table III row (the C-5A's, seed 001 Table I)."""
    from vsim.core.modes import lateral_modes
    from vsim.targets.lateral import c5a_lateral, lateral_derivatives, pb2u_max

    def modes(name):
        return {m.name: m for m in lateral_modes(c5a_lateral(name))}

    got, row = modes("T@tau_r_s=0.8,pb2u_max=0.1"), modes("T")
    assert got["roll"].tau_s == pytest.approx(0.8, rel=1e-9)
    assert pb2u_max(lateral_derivatives("T@tau_r_s=0.8,pb2u_max=0.1")) == pytest.approx(0.1,
                                                                                      rel=1e-9)
    for mode in ("dutch_roll", "spiral"):
        np.testing.assert_allclose(sorted(got[mode].eigenvalues, key=lambda e: e.imag),
                                   sorted(row[mode].eigenvalues, key=lambda e: e.imag),
                                   rtol=1e-8)


# a B-26 flight with gains designed at its start, 2.9 s: the derived model's roll power is
# test_the_lateral_model_has_the_roll_mode_and_power_asked_for's, the roll followed within
# the bar tests/test_calibration_figures.py's Fig. 20 run
@pytest.mark.slow
def test_the_b26_rolls_like_a_derived_lateral_target(tmp_path):
    """Seed 001 Fig. 20's full-wheel step on T with half its roll power, real run.

    No calibration is cached for a derived name: the gains are designed at the
    run's start. The target's own peak roll rate is the (pb/2u)max asked for,
    and the host follows it within Part 60's 2 deg/s (Table A2A 2.d.2).
    """
    from vsim.sim.runner import run
    from vsim.sim.scenario import load_scenario
    from vsim.targets.lateral import lateral_derivatives

    name = "T@pb2u_max=0.11"
    th = run(load_scenario(SCENARIOS / "lat_fig20_roll_power.toml", lat=name, duration_s=6.0))
    assert th.complete and th.meta.lat == name
    assert th.meta.lat_gains.startswith("designed at the run's start")
    assert th.meta.lateral_reference.startswith(f"target {name}")
    d = lateral_derivatives(name)
    p_max = np.abs(th["model/p_deg_s"]).max()
    assert math.radians(p_max) * d.b_ft / (2 * d.V0_fps) == pytest.approx(0.11, rel=0.03)
    assert np.abs(th["error/p_deg_s"]).max() < 2.0
    # no calibration identified the host's modes: the report says how to get them
    from vsim.outputs.write import write_outputs

    write_outputs(th, tmp_path, recording=False, report=True)
    page = (tmp_path / "report.html").read_text()
    section = page.split("Lateral-directional match (as seed 001 Table I)")[1]
    assert "Not identified" in section and f"vsim calibrate --lat {name}" in section


@pytest.mark.parametrize("row, derived", [
    # seed 001 Table II: F is BASE at 0.16 cps; K is BASE at 0.064 cps; D is F at 60 lb/g
    ("F", "BASE@f_nsp_cps=0.16"), ("K", "BASE@f_nsp_cps=0.064"),
    ("D", "F@stick_force_lb_per_g=60"),
])
def test_a_table_ii_row_rebuilt_from_another_is_the_same_airplane(row, derived):
    """Same model matrices and feel; flown, the same numbers to the last bit."""
    from vsim.sim.runner import run
    from vsim.sim.scenario import load_scenario

    a, b = long_config(row), long_config(derived)
    assert (a.f_nsp_cps, a.zeta_sp, a.stick_force_lb_per_g, a.stick_travel_in_per_g,
            a.force_per_travel_lb_per_in) == (b.f_nsp_cps, b.zeta_sp, b.stick_force_lb_per_g,
                                              b.stick_travel_in_per_g,
                                              b.force_per_travel_lb_per_in)
    sa, sb = c5a_longitudinal(row), c5a_longitudinal(derived)
    for m in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(sa, m), getattr(sb, m))
    runs = [run(load_scenario(SCENARIOS / "ils_standard.toml", long=c, duration_s=15.0))
            for c in (row, derived)]
    assert runs[0].names == runs[1].names
    for n in runs[0].names:
        np.testing.assert_array_equal(runs[0][n], runs[1][n], err_msg=n)


def test_a_table_iii_row_rebuilt_from_another_is_the_same_model():
    """Seed 001 Table III: T (tau_R 1.0 s, 0.22) is P (1.0 s, 0.14) with T's roll power;
    N (0.6 s, 0.22) is X (0.6 s, 0.135) with it."""
    from vsim.targets.lateral import c5a_lateral

    for row, derived in (("T", "P@pb2u_max=0.22"), ("N", "X@pb2u_max=0.22")):
        a, b = c5a_lateral(row), c5a_lateral(derived)
        for m in ("A", "B", "C", "D"):
            np.testing.assert_allclose(getattr(a, m), getattr(b, m), rtol=1e-12, atol=1e-15)


def test_a_derived_point_on_a_seed_row_is_named_for_it():
    from vsim.targets.c5a import lat_config, seed_row_of

    # seed 001 Table II: F = BASE at 0.16 cps, K = BASE at 0.064 cps, D = F at 60 lb/g
    assert [seed_row_of(long_config(n)) for n in (
        "BASE@f_nsp_cps=0.16", "BASE@f_nsp_cps=0.064", "F@stick_force_lb_per_g=60",
        "BASE@zeta_sp=0.35")] == ["F", "K", "D", None]
    # Table III: N = (0.6 s, 0.22), V = (1.4 s, 0.14); nothing at (1.0 s, 0.05)
    assert [seed_row_of(lat_config(n)) for n in (
        "T@tau_r_s=0.6", "T@tau_r_s=1.4,pb2u_max=0.14", "T@pb2u_max=0.05")] == ["N", "V", None]
    assert seed_row_of(long_config("F")) is None  # a seed row is no derived point
