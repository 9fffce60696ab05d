"""Model-following metrics and verdicts, checked against closed forms and the published bars."""

import math

import numpy as np
import pytest

from vsim.analysis.metrics import (
    following_metrics,
    input_case,
    load_tolerances,
    make_row,
    mismatch,
    verdicts,
)
from vsim.core.errors import ConfigError, VsimError
from vsim.core.history import TimeHistory
from vsim.core.units import KT2FPS
from vsim.sim.scenario import load_scenario

DT_S = 1.0 / 120.0
# C-5A case 4 short period (seed 001 Sec. 2, Figs. 2-4: omega_sp 0.4 rad/s, zeta_sp 0.7)
OMEGA, ZETA, STEP_DEG = 0.4, 0.7, 2.0


def theta_step_deg(t):
    """Second-order pitch response to a step, deg (closed form)."""
    wd = OMEGA * math.sqrt(1 - ZETA**2)
    decay = np.exp(-ZETA * OMEGA * t)
    return STEP_DEG * (
        1 - decay * (np.cos(wd * t) + ZETA / math.sqrt(1 - ZETA**2) * np.sin(wd * t))
    )


def history(t, model_theta, host_theta, engaged=None, with_error=True, meta=None):
    s = {"model/theta_deg": model_theta, "host/theta_deg": host_theta}
    if with_error:
        s["error/theta_deg"] = model_theta - host_theta
    if engaged is not None:
        s["vss/engaged"] = engaged.astype(float)
    return TimeHistory(t, s, meta=meta or {})


def test_sinusoidal_error_gives_amplitude_and_amplitude_over_root2():
    # host = model - A sin(2 pi f t): over whole periods max |e| = A, rms = A / sqrt(2)
    t = np.arange(0, 60 + 1e-9, DT_S)
    amp = 0.05
    model = theta_step_deg(t)
    host = model - amp * np.sin(2 * np.pi * 0.2 * t)
    # engaged 5 s to 55 s: exactly 10 periods of 5 s, 600 samples each
    engaged = (t >= 5.0 - DT_S / 2) & (t < 55.0 - DT_S / 2)
    host = np.where(engaged, host, model - 3.0)  # a big error while disengaged must not count
    m = following_metrics(history(t, model, host, engaged))
    assert m["theta_error_max_deg"] == pytest.approx(amp, rel=1e-9)
    assert m["theta_error_rms_deg"] == pytest.approx(amp / math.sqrt(2), rel=1e-9)
    assert m["engaged_from_s"] == pytest.approx(5.0)
    assert m["engaged_s"] == pytest.approx(50.0, abs=DT_S)


def test_engaged_time_of_a_run_engaged_throughout_is_its_length():
    """0 to 20 s engaged: 20 s, not 20 s and one sample (each row holds to the next)."""
    t = np.arange(0, 20 + 1e-9, DT_S)
    model = theta_step_deg(t)
    m = following_metrics(history(t, model, model, np.ones(t.size, bool)))
    assert m["engaged_s"] == pytest.approx(20.0, abs=1e-9)
    assert (m["engaged_from_s"], m["engaged_to_s"]) == (0.0, pytest.approx(20.0))


def test_time_delay_error_peaks_at_delay_times_peak_rate():
    # host lags the model by tau: e(t) ~ tau * theta_dot(t); theta_dot peaks where
    # tan(omega_d t) = sqrt(1 - zeta^2) / zeta, at A * omega * exp(-zeta omega t*)
    tau_s = 0.05
    t = np.arange(0, 40 + 1e-9, DT_S)
    model = theta_step_deg(t)
    host = theta_step_deg(np.maximum(t - tau_s, 0.0))
    wd = OMEGA * math.sqrt(1 - ZETA**2)
    t_star = math.atan(math.sqrt(1 - ZETA**2) / ZETA) / wd
    rate_max = STEP_DEG * OMEGA * math.exp(-ZETA * OMEGA * t_star)  # deg/s
    m = following_metrics(history(t, model, host))
    assert m["theta_error_max_deg"] == pytest.approx(tau_s * rate_max, rel=0.02)


def test_mismatch_formed_from_model_and_host_when_no_error_signal():
    t = np.arange(0, 5, DT_S)
    model = theta_step_deg(t)
    th = history(t, model, model - 0.2, with_error=False)
    assert np.allclose(mismatch(th, "theta_deg"), 0.2)
    assert mismatch(th, "alpha_deg") is None
    m = following_metrics(th)
    assert m["theta_error_max_deg"] == pytest.approx(0.2)
    assert "alpha_error_max_deg" not in m  # absent quantity: absent key, not a made-up zero


def test_all_followed_quantities_get_unit_named_keys():
    t = np.arange(0, 2, DT_S)
    sig = {}
    # seed 001's longitudinal comparisons (Figs. 2-11) and the lateral ones (Figs. 15-19)
    for name in ("theta_deg", "q_deg_s", "alpha_deg", "gamma_deg", "h_dot_fps", "n_z_g", "vt_fps",
                 "beta_deg", "p_deg_s", "r_deg_s", "phi_deg"):
        sig[f"model/{name}"] = np.ones_like(t)
        sig[f"host/{name}"] = np.zeros_like(t)
    m = following_metrics(TimeHistory(t, sig))
    for key in (
        "theta_error_max_deg",
        "theta_error_rms_deg",
        "q_error_max_deg_s",
        "alpha_error_max_deg",
        "gamma_error_max_deg",
        "h_dot_error_max_fps",
        "n_z_error_max_g",
        "vt_error_max_fps",
        "vt_error_rms_fps",
        "beta_error_max_deg",
        "p_error_max_deg_s",
        "r_error_max_deg_s",
        "phi_error_max_deg",
        "phi_error_rms_deg",
    ):
        assert m[key] == pytest.approx(1.0)


def test_after_input_window_sees_only_the_residual():
    # doublet-like: 1 deg error while the input is made (t < 8 s), 0.02 deg after
    t = np.arange(0, 30, DT_S)
    err = np.where(t < 8.0, 1.0 * np.sin(np.pi * t / 4.0), 0.02)
    model = theta_step_deg(t)
    th = history(t, model, model - err, meta={"input_end_s": 8.0})
    m = following_metrics(th, {"after_input": (8.0, math.inf)})
    assert m["theta_error_max_deg"] == pytest.approx(1.0, abs=1e-3)
    assert m["after_input/theta_error_max_deg"] == pytest.approx(0.02)
    with pytest.raises(VsimError):
        following_metrics(th, {"bad/name": (0.0, 1.0)})


def test_never_engaged_gives_nan_not_zero():
    t = np.arange(0, 2, DT_S)
    model = theta_step_deg(t)
    m = following_metrics(history(t, model, model - 1.0, engaged=np.zeros_like(t, dtype=bool)))
    assert math.isnan(m["theta_error_max_deg"])
    rows = verdicts(m, "step")
    assert rows[0]["value"] is None and rows[0]["passed"] is None


def test_tolerances_carry_the_published_bars():
    tol = load_tolerances()["following"]
    theta = tol["theta_error_max_deg"]
    # seed 001 Sec. 2 (on Figs. 2, 5, 8): "generally less than 0.1 degree" for the synthetic step
    assert theta["cal"]["step"] == 0.1
    # seed 001 Sec. 2 (on Figs. 3, 6, 9): doublet errors "approach 1.0 degree"
    assert theta["cal"]["doublet"] == 1.0
    # 14 CFR Part 60 App. A Table A2A 2.c.10: +/-1.5 deg pitch, +/-2 deg/s, +/-0.10 g
    assert theta["part60"] == 1.5
    assert tol["q_error_max_deg_s"]["part60"] == 2.0
    assert tol["n_z_error_max_g"]["part60"] == 0.10
    # Table A2A 2.e.1: +/-1.5 deg angle of attack, +/-3 kt airspeed
    assert tol["alpha_error_max_deg"]["part60"] == 1.5
    assert tol["vt_error_max_fps"]["part60"] == pytest.approx(3.0 * KT2FPS, abs=0.01)
    for spec in tol.values():
        if "part60" in spec:
            assert "Part 60" in spec["part60_source"]
            assert "vsim's bar" not in spec["part60_source"]  # a derived bar is not Part 60's
    # gamma and h-dot: Part 60 gives no tolerance; vsim derives its own from 2.e.1
    for metric, bar in (("gamma_error_max_deg", 1.5), ("h_dot_error_max_fps", 5.39)):
        assert "part60" not in tol[metric] and tol[metric]["vsim"] == bar
        assert tol[metric]["vsim_label"] == "vsim's bar, derived from Part 60 2.e.1"
    # 206 ft/s x sin(1.5 deg): the gamma bar as a sink rate at the seed's V0
    assert tol["h_dot_error_max_fps"]["vsim"] == pytest.approx(206.0 * math.sin(math.radians(1.5)),
                                                              abs=0.005)


def test_tolerances_carry_table_i():
    ti = load_tolerances()["table_i"]
    # seed 001 Table I CALCULATED column and MATCHED IN FLIGHT columns (tau_R 1.4, 1.0, 0.6)
    assert ti["calculated"]["zeta_d"] == 0.1578
    assert ti["calculated"]["period_d_s"] == 8.4
    assert ti["calculated"]["t2_spiral_s"] == 22.5
    assert ti["columns_tau_r_s"] == [1.4, 1.0, 0.6]
    assert ti["matched"]["zeta_d"] == [0.16, 0.16, 0.13]
    assert ti["matched"]["tau_r_s"] == [1.38, 1.0, 0.62]
    assert ti["matched"]["phi_beta_phase_deg"] == [92.0, 84.0, 89.0]


def test_verdicts_step_case_against_cal_and_part60():
    t = np.arange(0, 20, DT_S)
    model = theta_step_deg(t)
    good = following_metrics(history(t, model, model - 0.05 * np.sin(t)))
    row = verdicts(good, "step")[0]
    assert row["metric"] == "theta_error_max_deg"
    assert (row["bar_cal"], row["bar_part60"]) == (0.1, 1.5)
    assert row["passed_cal"] and row["passed_part60"] and row["passed"]
    loose = following_metrics(history(t, model, model - 0.3 * np.sin(t)))
    row = verdicts(loose, "step")[0]
    assert row["passed_cal"] is False and row["passed_part60"] is True and row["passed"] is False
    assert verdicts(loose, "doublet")[0]["passed"] is True  # 0.3 deg is inside CAL's 1.0 deg
    assert verdicts(loose, None)[0]["bar_cal"] is None  # no case: no CAL bar
    with pytest.raises(VsimError, match="allowed: step, doublet, general"):
        verdicts(loose, "ramp")


def test_make_row_for_other_analyses():
    row = make_row("loc_dev_max_dots", -0.8, "dots", bar_cal=None, bar_part60=1.0)
    assert row["passed"] is True and row["passed_cal"] is None
    assert make_row("x", 1.0, "u")["passed"] is None  # no bar: information only
    assert make_row("x", float("nan"), "u", bar_cal=1.0)["value"] is None


def test_input_case_from_meta_or_argument():
    th = TimeHistory(np.arange(3.0), {}, meta={"input_kind": "doublet"})
    assert input_case(th) == "doublet"
    assert input_case(th, "step") == "step"
    assert input_case(TimeHistory(np.arange(3.0), {}, meta={"input_kind": "sweep"})) is None


def test_a_lateral_input_is_not_one_of_cals_pitch_cases():
    """Seed 001's step/doublet bars are for elevator inputs (Figs. 2-10), not a wheel step.

    A run's metadata carries the scenario's own ``input_kind`` and ``inputs`` (checked on
    one prepared run, the pitch step's); the four files are judged from those. (A prepare
    of each cost 5-7 s of CPU: the lateral files design their gains on the linear host.)
    """
    from vsim.core.paths import scenarios_dir
    from vsim.core.run_meta import RunMeta
    from vsim.sim.runner import prepare

    def scenario(name):
        return load_scenario(scenarios_dir() / name, aircraft="linear", lat="C5A")

    step = scenario("long_step_case5.toml")
    meta = prepare(step).meta
    assert (meta.input_kind, meta.inputs) == (step.input_kind, step.input_specs)
    assert input_case(TimeHistory(np.arange(3.0), {}, meta=meta)) == "step"
    for name, case in (("lat_fig15_17_aileron.toml", None), ("lat_fig18_19_rudder.toml", None),
                       ("long_step_case5.toml", "step"), ("long_doublet_case5.toml", "doublet")):
        sc = scenario(name)
        meta = RunMeta(input_kind=sc.input_kind, inputs=sc.input_specs)
        assert input_case(TimeHistory(np.arange(3.0), {}, meta=meta)) == case, name


def test_bad_tolerances_file_names_file_and_field(tmp_path):
    bad = tmp_path / "tol.toml"
    bad.write_text('[following.theta_error_max_deg]\nunit = "deg"\nbarr = 1.0\n')
    with pytest.raises(
        ConfigError, match=r"tol\.toml: following\.theta_error_max_deg: unknown key 'barr'"
    ):
        load_tolerances(bad)
    bad.write_text('[following.theta_error_max_deg]\nunit = "deg"\npart60 = 1.5\n')
    with pytest.raises(ConfigError, match="part60_source"):
        load_tolerances(bad)


# ---------------------------------------------------------------- by design, per VSS mode

#: A pitch-following approach's following maxima, shaped like the main job's (the
#: ILS approach on F/T): theta and q inside Part 60; alpha, n_z and airspeed outside it,
#: as seed 001 Sec. 2 says pitch-angle following leaves them; p outside its bar too.
APPROACH_MAXIMA = {"theta_error_max_deg": 0.18, "q_error_max_deg_s": 0.78,
                   "alpha_error_max_deg": 4.07, "gamma_error_max_deg": 5.69,
                   "h_dot_error_max_fps": 18.7, "n_z_error_max_g": 0.361,
                   "vt_error_max_fps": 19.7, "p_error_max_deg_s": 5.73,
                   "phi_error_max_deg": 3.1}


def test_pitch_following_sets_alpha_nz_airspeed_aside_as_gamma_and_h_dot():
    from vsim.analysis.metrics import NOT_FOLLOWED_BY_DESIGN, verdict_counts

    rows = {r["metric"]: r for r in verdicts(APPROACH_MAXIMA, mode="pitch_following")}
    for name in ("alpha_error_max_deg", "gamma_error_max_deg", "h_dot_error_max_fps",
                 "n_z_error_max_g", "vt_error_max_fps"):
        assert rows[name]["status"] == "by design" and rows[name]["passed"] is None
    # the bars stay, judged: alpha 4.07 deg is outside Part 60's 1.5 deg, and says so
    assert rows["alpha_error_max_deg"]["bar_part60"] == 1.5
    assert rows["alpha_error_max_deg"]["passed_part60"] is False
    assert rows["n_z_error_max_g"]["passed_part60"] is False  # 0.361 g > 0.10 g
    # what the mode does follow is judged as ever
    assert rows["theta_error_max_deg"]["status"] == "met"
    assert rows["p_error_max_deg_s"]["status"] == "not met"  # 5.73 > 2 deg/s
    assert rows["phi_error_max_deg"]["status"] == "not met"  # 3.1 > 2 deg
    assert verdict_counts(rows.values())["by design"] == 5
    assert NOT_FOLLOWED_BY_DESIGN["pitch_following"].covers("alpha_error_rms_deg")


def test_a_six_dof_mode_judges_every_followed_quantity():
    rows = {r["metric"]: r for r in verdicts(APPROACH_MAXIMA, mode="six_dof")}
    assert not any(r["status"] == "by design" for r in rows.values())
    assert rows["alpha_error_max_deg"]["status"] == "not met"
    assert rows["vt_error_max_fps"]["status"] == "not met"  # 19.7 > 5.06 ft/s (3 kt)
    # vsim's bars derived from Part 60 2.e.1 (models/tolerances.toml): 1.5 deg, 5.39 ft/s
    assert rows["gamma_error_max_deg"]["status"] == "not met"  # 5.69 > 1.5 deg
    assert rows["h_dot_error_max_fps"]["status"] == "not met"  # 18.7 > 5.39 ft/s
    # the report's table names them vsim's bars, in the Part 60 column, their source so too
    from vsim.outputs.report import verdict_table_html

    table = verdict_table_html(list(rows.values()))
    gamma = table.split("<code>gamma_error_max_deg</code>", 1)[1].split("</tr>", 1)[0]
    assert "1.5<br><small>vsim&#x27;s bar, derived from Part 60 2.e.1</small>" in gamma
    assert "vsim&#x27;s bar: derived from 14 CFR" in gamma
    assert "2.e.1: derived" not in gamma  # the label and the source each say it once
    assert "Part 60: " not in gamma
    alpha = table.split("<code>alpha_error_max_deg</code>", 1)[1].split("</tr>", 1)[0]
    assert "Part 60: 14 CFR" in alpha and "vsim&#x27;s bar" not in alpha


def test_a_vsim_bar_is_never_also_a_part60_bar(tmp_path):
    bad = tmp_path / "tol.toml"
    bad.write_text('[following.gamma_error_max_deg]\nunit = "deg"\npart60 = 1.5\n'
                   'part60_source = "x"\nvsim = 1.5\nvsim_source = "y"\nvsim_label = "z"\n')
    with pytest.raises(ConfigError, match="both part60 and vsim"):
        load_tolerances(bad)
    bad.write_text('[following.gamma_error_max_deg]\nunit = "deg"\nvsim = 1.5\n'
                   'vsim_source = "y"\n')
    with pytest.raises(ConfigError, match="vsim has no vsim_label"):
        load_tolerances(bad)


def test_the_mode_comes_from_the_run_meta_and_defaults_to_pitch_following():
    from vsim.analysis.metrics import DEFAULT_VSS_MODE, vss_mode
    from vsim.core.run_meta import RunMeta

    assert DEFAULT_VSS_MODE == "pitch_following"
    assert vss_mode(RunMeta()) == "pitch_following"
    assert vss_mode(RunMeta.from_json_dict({"vss_mode": "six_dof"})) == "six_dof"


def test_the_headline_groups_met_not_met_and_by_design():
    from vsim.analysis.metrics import by_design_reasons, verdict_headline, verdict_line

    rows = verdicts(APPROACH_MAXIMA, mode="pitch_following")
    head = verdict_headline(rows, {})
    assert head.startswith("one or more bars not met: 2 met, 2 not met, 5 not followed by "
                           "design; not met: "
                           "p_error_max_deg_s 5.73 deg/s (Part 60 bar 2 deg/s); "
                           "phi_error_max_deg 3.1 deg (Part 60 bar 2 deg); "
                           "not followed by design in pitch-angle following: "
                           "alpha 4.07 deg, gamma 5.69 deg, h-dot 18.7 ft/s, n_z 0.361 g, "
                           "airspeed 19.7 ft/s")
    # the line: the same count as the headline, then every verdict outside its bar named,
    # those set aside by design in their own group with the bar each misses
    line = verdict_line(rows)
    assert line.startswith("verdicts: 2 met, 2 not met, 5 not followed by design; not met: "
                           "p_error_max_deg_s ")
    for name in ("alpha_error_max_deg 4.07 deg (outside the Part 60 bar 1.5 deg)",
                 "n_z_error_max_g 0.361 g (outside the Part 60 bar 0.1 g)",
                 "vt_error_max_fps 19.7 ft/s (outside the Part 60 bar 5.06 ft/s)"):
        assert name in line
    # vsim's own bar, in the Part 60 column, never called a Part 60 bar
    assert ("gamma_error_max_deg 5.69 deg (outside vsim's bar, derived from Part 60 "
            "2.e.1: 1.5 deg)") in line
    assert ("h_dot_error_max_fps 18.7 ft/s (outside vsim's bar, derived from Part 60 "
            "2.e.1: 5.39 ft/s)") in line
    [(_, reason)] = by_design_reasons(rows)
    assert "seed 001 Sec. 2" in reason and "lift-curve slope" in reason
    # followed quantities only: every bar met reads so, with the exceptions named
    ok = verdicts({**APPROACH_MAXIMA, "p_error_max_deg_s": 1.0, "phi_error_max_deg": 1.0},
                  mode="pitch_following")
    assert verdict_headline(ok, {}).startswith(
        "every bar met of the quantities followed: 4 met, 0 not met, 5 not followed by "
        "design; not followed by design in "
        "pitch-angle following: alpha")


def test_a_pilot_flown_response_feedback_run_sets_its_lateral_rows_apart():
    """Response feedback gives the host the model's modes (seed 001 Sec. 3, Table I), not
    its response in a closed loop through the pilot: p and phi keep Part 60's bars
    (2.d.2, 2.d.4) and values, grouped by design in their own group and reason."""
    from types import SimpleNamespace

    from vsim.analysis.metrics import (
        LATERAL_CLOSED_LOOP,
        by_design_reasons,
        lateral_mode,
        verdict_headline,
    )

    flown = SimpleNamespace(lateral_restart_s=20.0, pilot_flown=True)
    assert lateral_mode(flown) == LATERAL_CLOSED_LOOP
    # scripted: one flight from rest, or a script beside a wing leveler (freq_roll's sweep,
    # restarted in windows as a closed loop): its inputs are the script's, judged
    for scripted in (SimpleNamespace(lateral_restart_s=None, pilot_flown=False),
                     SimpleNamespace(lateral_restart_s=20.0, pilot_flown=False),
                     SimpleNamespace(lateral_restart_s=20.0), SimpleNamespace()):
        assert lateral_mode(scripted) is None
    rows = {r["metric"]: r for r in verdicts(APPROACH_MAXIMA, mode="pitch_following",
                                              lateral=LATERAL_CLOSED_LOOP)}
    for metric in ("p_error_max_deg_s", "phi_error_max_deg"):
        assert rows[metric]["status"] == "by design"
        assert rows[metric]["passed_part60"] is False  # 5.73 > 2 deg/s, 3.1 > 2 deg: shown
    assert rows["theta_error_max_deg"]["status"] == "met"  # followed: judged as ever
    head = verdict_headline(list(rows.values()), {})
    assert head.startswith("every bar met of the quantities followed: 2 met, 0 not met, "
                           "7 not followed by design; "
                           "not followed by design in pitch-angle following: alpha 4.07 deg")
    assert head.endswith("; not followed by design in lateral response feedback on a "
                         "pilot-flown run: p 5.73 deg/s, phi 3.1 deg")
    titles = [t for t, _ in by_design_reasons(list(rows.values()))]
    assert titles == ["pitch-angle following", "lateral response feedback on a pilot-flown run"]


def test_a_headline_says_when_a_quantity_set_apart_is_inside_its_bar():
    """The review's long_step_case5 banner named alpha 0.682 deg among the exceptions of
    an 'every bar met' run without saying it was inside its 1.5-deg bar."""
    from vsim.analysis.metrics import verdict_headline

    small = {**APPROACH_MAXIMA, "alpha_error_max_deg": 0.682, "gamma_error_max_deg": 0.681,
             "h_dot_error_max_fps": 1.0, "n_z_error_max_g": 0.05, "vt_error_max_fps": 1.0,
             "p_error_max_deg_s": 1.0, "phi_error_max_deg": 1.0}
    head = verdict_headline(verdicts(small, mode="pitch_following"), {})
    assert head.endswith("alpha 0.682 deg, gamma 0.681 deg, h-dot 1 ft/s, n_z 0.05 g, "
                         "airspeed 1 ft/s, each inside its bar")
    mixed = verdict_headline(verdicts({**small, "n_z_error_max_g": 0.361},
                                      mode="pitch_following"), {})
    assert "alpha 0.682 deg (inside its bar), " in mixed
    assert ", n_z 0.361 g, airspeed 1 ft/s (inside its bar)" in mixed  # 0.361 > 0.1 g


def test_more_than_three_failures_are_all_named():
    from vsim.analysis.metrics import verdict_line

    many = {**APPROACH_MAXIMA, "theta_error_max_deg": 9.0, "q_error_max_deg_s": 9.0}
    line = verdict_line(verdicts(many, mode="six_dof"))
    for name in ("theta_error_max_deg", "q_error_max_deg_s", "alpha_error_max_deg",
                 "n_z_error_max_g", "vt_error_max_fps", "p_error_max_deg_s",
                 "phi_error_max_deg"):
        assert name in line
    assert "more" not in line
