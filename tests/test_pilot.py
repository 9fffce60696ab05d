"""The pilot model: crossover-model loop design, adaptation, delay, remnant."""

from __future__ import annotations

import math
from dataclasses import replace

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import lfilter

from vsim.core.flight import MEASUREMENTS
from vsim.core.inceptors import WHEEL_FULL_LB
from vsim.core.units import KT2FPS
from vsim.targets import c5a
from vsim.targets.lateral import c5a_lateral, delta_a_max_rad
from vsim.targets.longitudinal import c5a_longitudinal
from vsim.task import pilot_law as law
from vsim.task.pilot import (
    WHEEL_MAX_DEG,
    Command,
    LoopDesign,
    Pilot,
    PilotParams,
    adapt_gains,
    design_loop,
    effective_delay_s,
    emulated_plants,
)
from vsim.vss.feel import elevator_feel


def test_design_on_k_over_s_matches_the_closed_form_crossover():
    # McRuer's crossover model: on Y_c = K/s with no lead the open loop is
    # (gain K/s) e^{-tau s}/(T_N s + 1); a phase margin PM puts crossover where
    # 90 + w tau (deg) + atan(w T_N) = 180 - PM, and |L| = 1 there.
    p = PilotParams(delay_s=0.25, nm_lag_s=0.1, phase_margin_deg=40.0, gain_margin_db=0.0)
    k_plant = 2.0
    plant = ct.ss(ct.tf([k_plant], [1.0, 0.0]))
    d = design_loop(plant, p, max_crossover_rad_s=50.0, leads_s=[0.0])

    def phase_left(w: float) -> float:
        return 90.0 + math.degrees(w * 0.25 + math.atan(w * 0.1)) - (180.0 - 40.0)

    wc = brentq(phase_left, 0.1, 10.0)
    assert d.crossover_rad_s == pytest.approx(wc, rel=0.01)
    gain = wc * math.sqrt(1 + (wc * 0.1) ** 2) / k_plant
    assert d.gain == pytest.approx(gain, rel=0.02)
    assert d.phase_margin_deg == pytest.approx(40.0, abs=0.5)


def test_crossover_capped_by_the_pilots_limit():
    p = PilotParams()
    plant = ct.ss(ct.tf([1.0], [1.0, 0.0]))
    d = design_loop(plant, p, max_crossover_rad_s=1.0, leads_s=[0.0])
    assert d.crossover_rad_s <= 1.0 + 1e-6
    assert d.crossover_rad_s == pytest.approx(1.0, rel=0.02)


def _plants(long_name: str, lat_name: str = "T"):
    cfg = c5a.long_config(long_name)
    m = c5a_longitudinal(cfg)
    feel = elevator_feel(m, cfg.stick_travel_in_per_g, cfg.stick_force_lb_per_g)
    th, phi, lag = emulated_plants(m, c5a_lateral(lat_name), feel.rad_per_in, delta_a_max_rad())
    return th, phi, lag, feel


def test_sluggish_configuration_flown_at_lower_crossover_with_more_lead():
    # Table II: 0.064 cps (I) against 0.16 cps (F); the pilot cannot cross the slow
    # one over as high without more lead, and generating lead costs delay.
    p = PilotParams()
    th_f, phi_f, lag_f, _ = _plants("F")
    th_i, phi_i, lag_i, _ = _plants("I")
    g_f = adapt_gains(th_f, phi_f, 206.0, p, lag_f, 10.0)
    g_i = adapt_gains(th_i, phi_i, 206.0, p, lag_i, 10.0)
    assert g_i.pitch.crossover_rad_s < 0.8 * g_f.pitch.crossover_rad_s
    assert g_i.pitch.lead_s > g_f.pitch.lead_s
    for g in (g_f, g_i):
        assert g.pitch.phase_margin_deg >= p.phase_margin_deg - 1e-6
        assert g.roll.phase_margin_deg >= p.phase_margin_deg - 1e-6
        # outer loops a separation below the inner ones
        assert g.outer_gamma_rad_s <= g.pitch.crossover_rad_s / p.loop_separation + 1e-9
        assert g.outer_track_rad_s <= g.roll.crossover_rad_s / p.loop_separation + 1e-9


def test_stick_gradient_changes_gain_not_crossover():
    # J has F's dynamics with 2 in/g instead of 8 in/g (Table II): same loop, 4x less stick
    p = PilotParams()
    th_f, *_ = _plants("F")
    th_j, *_ = _plants("J")
    d_f = design_loop(th_f, p, p.max_crossover_pitch_rad_s)
    d_j = design_loop(th_j, p, p.max_crossover_pitch_rad_s)
    assert d_j.crossover_rad_s == pytest.approx(d_f.crossover_rad_s, rel=1e-3)
    assert d_j.gain == pytest.approx(d_f.gain / 4.0, rel=1e-3)


def test_long_roll_time_constant_flown_at_lower_roll_crossover():
    # Table III: N (tau_R 0.6 s) against O (1.4 s)
    p = PilotParams()
    _, phi_n, _, _ = _plants("F", "N")
    _, phi_o, _, _ = _plants("F", "O")
    d_n = design_loop(phi_n, p, p.max_crossover_roll_rad_s)
    d_o = design_loop(phi_o, p, p.max_crossover_roll_rad_s)
    assert d_o.crossover_rad_s < d_n.crossover_rad_s


def _pilot(seed: int = 0, **kw) -> Pilot:
    th, phi, lag, feel = _plants("F")
    p = PilotParams(seed=seed, **kw)
    g = adapt_gains(th, phi, 206.0, p, lag, 10.0)
    return Pilot(g, p, 0.01, feel.lb_per_in, 0.5)


def _obs(theta_deg: float = 5.0, phi_deg: float = 0.0) -> dict[str, float]:
    return {"theta_rad": math.radians(theta_deg), "phi_rad": math.radians(phi_deg),
            "beta_rad": 0.0, "vt_fps": 206.0, "h_dot_fps": 0.0, "n_z_g": 0.0,
            "track_deg": 0.0, "q_rad_s": 0.0, "p_rad_s": 0.0}


def test_pilot_acts_only_after_his_delay():
    quiet = dict(remnant_force_lb=0.0, remnant_stick_in=0.0, remnant_wheel_lb=0.0)
    pl = _pilot(**quiet)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=10.0)
    wheel = [pl.step(_obs(), cmd).wheel_deg for _ in range(60)]
    # effective delay 0.25 s + lead cost: nothing before 25 steps of 0.01 s
    assert np.all(np.abs(wheel[:25]) < 1e-12)
    assert wheel[-1] > 1.0  # then right wheel for a right bank command


def test_wheel_held_inside_its_stops():
    # seed 001 Sec. 5: the wheel "stopped at +/-60 deg throws"; a command past either stop
    # is held at that stop (the remnant cannot push it through)
    for sign in (1.0, -1.0):
        pl = _pilot()
        cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, wheel_deg=sign * 200.0)
        assert pl.step(_obs(), cmd).wheel_deg == sign * WHEEL_MAX_DEG
    assert WHEEL_MAX_DEG == 60.0


def test_pedals_stop_where_the_law_reads_full_pedal():
    """The pilot's feet stop at the travel the lateral law scales as full pedal
    (vsim.core.inceptors.PEDAL_MAX_IN): past it the law would see no more rudder while
    the logged pedal force still grew (it stopped at 4.0 in against the law's 3.5)."""
    from vsim.core.inceptors import PEDAL_LB_PER_IN, PEDAL_MAX_IN
    from vsim.vss.feedback import GAIN_NAMES, LateralGains, ResponseFeedback, pedal_force_lb

    for sign in (1.0, -1.0):
        pl = _pilot(remnant_force_lb=0.0, remnant_stick_in=0.0, remnant_wheel_lb=0.0)
        obs = {**_obs(), "beta_rad": sign * math.radians(60.0)}  # far past full pedal
        cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
        pedal = [pl.step(obs, cmd).pedal_in for _ in range(400)][-1]
        assert pedal == pytest.approx(sign * PEDAL_MAX_IN, abs=1e-9)
        assert pedal_force_lb(pedal) == pytest.approx(sign * PEDAL_LB_PER_IN * PEDAL_MAX_IN)
        law = ResponseFeedback(LateralGains.from_array([0.0] * len(GAIN_NAMES)), 0.3, 0.4,
                               1.0 / 120.0)
        assert law.model_commands(0.0, pedal)[1] == pytest.approx(-sign * 0.4)


def test_remnant_is_seeded():
    cmd = Command(h_dot_cmd_fps=-10.0, vt_cmd_fps=206.0, track_cmd_deg=5.0)
    runs = []
    for seed in (7, 7, 8):
        pl = _pilot(seed=seed)
        runs.append([pl.step(_obs(), cmd).stick_in for _ in range(200)])
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


def test_lighter_spring_turns_the_same_force_remnant_into_more_stick():
    # seed 001 Sec. 5: with light forces body motions become control inputs.
    # Same force remnant, 7.5 lb/in (D) against 12.5 lb/in (F): 12.5/7.5 more stick.
    quiet_loop = dict(remnant_stick_in=0.0, biodynamic_lb_per_g=0.0)
    th, phi, lag, _ = _plants("F")
    p = PilotParams(seed=3, **quiet_loop)
    g = adapt_gains(th, phi, 206.0, p, lag, 10.0)
    sticks = []
    for lb_per_in in (12.5, 7.5):
        pl = Pilot(g, p, 0.01, lb_per_in, 0.5)
        obs = _obs(theta_deg=0.0)
        pl.S[law.S_HAS_THETA_REF], pl.S[law.S_PREV_THETA_REF] = 1.0, 0.0  # held at 0
        cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
        sticks.append(np.array([pl.step(obs, cmd).stick_in for _ in range(20)]))
    # before the delay has passed the loop adds nothing: the stick is remnant alone
    assert np.allclose(sticks[1][:20], sticks[0][:20] * 12.5 / 7.5)
    assert np.any(np.abs(sticks[0]) > 0)


def _quiet_pilot(**kw) -> Pilot:
    return _pilot(remnant_force_lb=0.0, remnant_stick_in=0.0, remnant_wheel_lb=0.0,
                  biodynamic_lb_per_g=0.0, **kw)


def test_throttle_ignores_a_speed_error_inside_his_deadband():
    # inside his deadband (a speed he sees from the first step, so no lag) the lever
    # moves only through the slow integral on the mean: at most ki * error * 20 s
    pl = _quiet_pilot()
    err_fps = pl.params.airspeed_deadband_kt * KT2FPS
    obs = dict(_obs(), vt_fps=206.0 - err_fps)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    thr = [pl.step(obs, cmd).throttle for _ in range(2000)]
    assert 0.0 < thr[-1] - 0.5 <= pl.gains.ki_v_per_fps_s * err_fps * 20.0 + 1e-12


def test_throttle_starts_taking_out_a_3_kt_error_within_20_s():
    """The FAA ATP test's +/-5 kt on a precision approach (PilotParams'
    airspeed_crossover_rad_s) needs a speed loop that answers a few knots: 3 kt slow
    (after his 5 s airspeed lag has seen it), the lever he sets asks an acceleration
    that would remove the error in under 20 s (0.12 rad/s through his 1 kt deadband:
    6 s; the earlier 0.05 rad/s with 2 kt: 32 s), and no more than his loop's
    closed form ``k_v (err - band) + ki int(err)`` asks."""
    pl = _quiet_pilot()
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    pl.step(_obs(), cmd)  # on speed at the first step: the lag then starts from 206
    err_fps, dt, accel_fps2 = 3.0 * KT2FPS, 0.01, 10.0  # _pilot's lever slope
    obs = dict(_obs(), vt_fps=206.0 - err_fps)
    thr = np.array([pl.step(obs, cmd).throttle for _ in range(3000)])
    t_s = dt * np.arange(1, 3001)
    seen = err_fps * (1.0 - np.exp(-t_s / pl.params.airspeed_lag_s))
    band = pl.params.airspeed_deadband_kt * KT2FPS
    asked_fps2 = (thr[-1] - 0.5) * accel_fps2
    assert err_fps / asked_fps2 < 20.0
    g = pl.gains
    assert thr[-1] - 0.5 <= g.k_v_per_fps * (seen[-1] - band) + g.ki_v_per_fps_s * seen.sum() * dt


def test_throttle_moves_slowly_even_for_a_large_speed_error():
    # 20 kt slow: he adds power, but never faster than throttle_rate_limit_per_s
    pl = _quiet_pilot()
    p = pl.params
    obs = dict(_obs(), vt_fps=206.0 - 20.0 * KT2FPS)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    thr = np.array([pl.step(obs, cmd).throttle for _ in range(1500)])
    rate = np.diff(thr) / 0.01
    assert rate.max() <= p.throttle_rate_limit_per_s + 1e-9
    assert thr[-1] > 0.5 + 0.1  # he did add power
    assert thr.max() <= 0.5 + p.throttle_authority + 1e-9


def test_vertical_speed_target_changes_at_most_at_his_rate():
    pl = _quiet_pilot()
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    pl.step(_obs(), cmd)
    cmd.h_dot_cmd_fps = -15.0  # a glide-slope capture: 15 ft/s at once
    for _ in range(100):
        pl.step(_obs(), cmd)
    # 1 s later his target has moved hdot_cmd_rate_fps2 * 1 s, not 15 ft/s
    assert pl.signals["h_dot_cmd_fps"] == pytest.approx(-pl.params.hdot_cmd_rate_fps2, rel=0.02)


def test_first_vertical_speed_target_starts_from_the_vertical_speed_he_has():
    # the ILS standard pass engages 4 ft/s off its task's first command (-10.8 against
    # -15): his target must ramp from his own -10.8, not start at -15 and step his
    # attitude target at engage
    pl = _quiet_pilot()
    obs = dict(_obs(), h_dot_fps=-10.8)
    cmd = Command(h_dot_cmd_fps=-15.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    pl.step(obs, cmd)
    step = pl.params.hdot_cmd_rate_fps2 * 0.01
    assert pl.signals["h_dot_cmd_fps"] == pytest.approx(-10.8 - step, abs=1e-9)
    # so his attitude target moves no more than that step's worth of path gain
    d_theta_deg = pl.signals["theta_cmd_deg"] - 5.0
    assert abs(d_theta_deg) < math.degrees(pl.gains.k_hdot_rad_per_fps * 4.2) / 10.0


def test_track_command_logged_wrapped_to_plus_minus_180():
    pl = _quiet_pilot()
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, track_cmd_deg=355.0)
    pl.step(dict(_obs(), psi_rad=0.0), cmd)
    assert pl.signals["track_cmd_deg"] == pytest.approx(-5.0)


def test_bank_target_smoothed_and_rate_limited():
    # a 20 deg track error asks for the full 15 deg bank; he rolls toward it at
    # no more than bank_rate_limit_deg_s
    pl = _quiet_pilot()
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, track_cmd_deg=20.0)
    phi = []
    for _ in range(300):
        pl.step(dict(_obs(), psi_rad=0.0), cmd)
        phi.append(pl.signals["phi_cmd_deg"])
    rate = np.diff(phi) / 0.01
    assert rate.max() <= pl.params.bank_rate_limit_deg_s + 1e-6
    assert 0.0 < phi[-1] <= pl.params.bank_limit_deg


@pytest.mark.parametrize("name", c5a.long_config_names())
def test_path_loop_stays_below_pitch_loop_on_a_host_that_lifts_twice_as_fast(name):
    # seed 001 Sec. 2: the B-26 has about twice the C-5A's lift slope, so its path
    # lags pitch by about half T_theta2. The path crossover ~ K_gamma / T must stay at
    # least a factor 2 below the pitch crossover even then (it was 1.6 before: the
    # pitch oscillation of the B-26 runs).
    p = PilotParams()
    th, phi, lag, _ = _plants(name)
    cfg = c5a.long_config(name)
    m = c5a_longitudinal(cfg)
    from vsim.core.modes import longitudinal_modes

    w_sp = next(md.omega_n_rad_s for md in longitudinal_modes(m) if md.name == "short_period")
    g = adapt_gains(th, phi, 206.0, p, lag, 10.0, w_sp)
    k_gamma = g.k_hdot_rad_per_fps * 206.0
    assert k_gamma / (0.5 * lag) <= g.pitch.crossover_rad_s / 2.0 + 1e-9
    assert g.k_h_per_s <= g.outer_gamma_rad_s / p.loop_separation + 1e-12


def test_drift_estimate_starts_from_the_first_ground_track_he_sees():
    # the task has no ground track on its first frame (NaN): he flies the heading and
    # learns nothing; the first track seen sets the drift at once (it had been set to
    # zero by a first "track" that was the heading)
    pl = _quiet_pilot()
    obs = dict(_obs(), psi_rad=math.radians(30.0), track_deg=math.nan)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, track_cmd_deg=30.0)
    pl.step(obs, cmd)
    assert math.isnan(pl.S[law.S_DRIFT_Y])
    assert math.isfinite(pl.signals["phi_cmd_deg"])
    pl.step(dict(obs, track_deg=25.0), cmd)
    assert pl.S[law.S_DRIFT_Y] == pytest.approx(-5.0)


# ------------------------------------------------- the step law against closed forms

_QUIET = dict(remnant_force_lb=0.0, remnant_stick_in=0.0, remnant_wheel_lb=0.0,
              biodynamic_lb_per_g=0.0)


def _law_pilot(lead_s: float = 0.5, **kw) -> Pilot:
    """A quiet pilot with a hand-set roll and pitch loop (gain, lead) and no trim drift.

    ``trim_tau_s`` 1e300 s keeps the trim integrator's share below one ulp, and
    ``target_lag_s`` 0 holds the lead's target rate at 0, so each channel is the bare
    ``K (T_L s + 1) e^{-tau s} / (T_N s + 1)`` on the error it sees.
    """
    th, phi, lag, feel = _plants("F")
    p = PilotParams(**{**_QUIET, "trim_tau_s": 1e300, "target_lag_s": 0.0, **kw})
    g = adapt_gains(th, phi, 206.0, p, lag, 10.0)
    g = replace(g, roll=LoopDesign(40.0, lead_s, 2.0, 50.0, 6.0),
                pitch=LoopDesign(8.0, lead_s, 2.0, 50.0, 6.0))
    return Pilot(g, p, 0.01, feel.lb_per_in, 0.5)


def _lag_step(t_s: np.ndarray, tau_s: float) -> np.ndarray:
    """Unit step response of ``1 / (tau s + 1)`` at ``t_s`` (0 before the step)."""
    return np.where(t_s >= 0.0, 1.0 - np.exp(-np.maximum(t_s, 0.0) / tau_s), 0.0)


@pytest.mark.parametrize("delay_s", [0.25, 0.0])
def test_each_delay_is_the_effective_delay_in_whole_steps(delay_s):
    # nothing reaches the wheel or pedal before tau / dt steps, and then at once;
    # generating lead costs lead_delay_s_per_s of delay in the attitude loops only
    pl = _law_pilot(delay_s=delay_s)
    dt = pl.dt_s
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=2.0)
    obs = dict(_obs(), beta_rad=math.radians(2.0))
    wheel, pedal = [], []
    for _ in range(80):
        inc = pl.step(obs, cmd)
        wheel.append(inc.wheel_deg)
        pedal.append(inc.pedal_in)
    tau_roll = effective_delay_s(pl.params, 0.5)
    assert tau_roll == pytest.approx(delay_s + 0.04)
    # the ball loop generates no lead: the pedal's delay is delay_s itself
    for series, tau in ((wheel, tau_roll), (pedal, delay_s)):
        first = int(np.flatnonzero(series)[0])
        assert abs(first * dt - tau) <= dt / 2 + 1e-12
        assert np.all(np.asarray(series[:first]) == 0.0)


def test_attitude_channel_is_gain_lead_delay_and_first_order_lag():
    # constant bank error e and roll rate p: the wheel is K (e - T_L p) through the
    # delay and the neuromuscular lag, w(t) = K (e - T_L p) (1 - exp(-(t - tau)/T_N))
    pl = _law_pilot(nm_lag_s=0.1)
    dt, k, lead = pl.dt_s, pl.gains.roll.gain, pl.gains.roll.lead_s
    e, p = math.radians(3.0), math.radians(2.0)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=3.0)
    obs = dict(_obs(phi_deg=0.0), p_rad_s=p)
    wheel = np.array([pl.step(obs, cmd).wheel_deg for _ in range(150)])
    n = round((pl.params.delay_s + pl.params.lead_delay_s_per_s * lead) / dt)
    # a sample held over the step: the output at step j has had (j - n + 1) steps of it
    t = (np.arange(150) - n + 1) * dt
    want = k * (e - lead * p) * _lag_step(t - 1e-12, 0.1)
    np.testing.assert_allclose(wheel, want, rtol=1e-9, atol=1e-12)
    # 63 % of the final value one T_N after the delay
    assert wheel[n + 9] / (k * (e - lead * p)) == pytest.approx(1.0 - math.exp(-1.0), rel=1e-9)


def test_pitch_channel_answers_an_attitude_error_the_same_way():
    # held 1 deg below the attitude he engaged at, with no path error: the stick is
    # K_theta e through the delay and the lag (and aft for nose-up)
    pl = _law_pilot(lead_s=0.0)
    dt, k = pl.dt_s, pl.gains.pitch.gain
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    stick = [pl.step(_obs(theta_deg=5.0), cmd).stick_in]
    stick += [pl.step(_obs(theta_deg=4.0), cmd).stick_in for _ in range(99)]
    n = round(pl.params.delay_s / dt)
    t = (np.arange(100) - 1 - n + 1) * dt  # the error starts at step 1
    want = k * math.radians(1.0) * _lag_step(t - 1e-12, pl.params.nm_lag_s)
    np.testing.assert_allclose(stick, want, rtol=1e-9, atol=1e-12)


def test_remnant_is_the_seeded_stream_band_limited():
    # each step takes the next row of standard_normal((4096, 3)) blocks of the
    # pilot's seed (stick force, stick position, wheel force), through
    # n_k = n_{k-1} + a (z_k - n_{k-1}), a = 1 - exp(-w_b dt), scaled to unit rms
    p_kw = dict(remnant_force_lb=1.5, remnant_stick_in=0.03, remnant_wheel_lb=0.5,
                biodynamic_lb_per_g=0.0, seed=11)
    pl = _pilot(**p_kw)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    n = 6000  # across a block
    force, wheel = np.empty(n), np.empty(n)
    for i in range(n):
        wheel[i] = pl.step(_obs(), cmd).wheel_deg
        force[i] = pl.signals["remnant_lb"]
    z = np.random.default_rng(11).standard_normal((8192, 3))[:n]
    a = 1.0 - math.exp(-pl.params.remnant_band_rad_s * pl.dt_s)
    unit = lfilter([a], [1.0, a - 1.0], z, axis=0) * math.sqrt((2.0 - a) / a)
    np.testing.assert_allclose(force, 1.5 * unit[:, 0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(wheel, 0.5 * unit[:, 2] / (WHEEL_FULL_LB / WHEEL_MAX_DEG),
                               rtol=1e-9, atol=1e-12)


def test_remnant_statistics_rms_and_bandwidth():
    # the force remnant has the stated rms and the autocorrelation exp(-w_b |t|) of
    # first-order noise of bandwidth w_b; the stick adds the position remnant to the
    # force over the spring, independent, so their powers add
    pl = _pilot(remnant_force_lb=2.0, remnant_stick_in=0.05, biodynamic_lb_per_g=0.0,
                seed=4)
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    n = 60000
    force, stick = np.empty(n), np.empty(n)
    for i in range(n):
        stick[i] = pl.step(_obs(), cmd).stick_in
        force[i] = pl.signals["remnant_lb"]
    rms = math.sqrt(np.mean(force**2))
    assert rms == pytest.approx(2.0, rel=0.08)
    assert abs(force.mean()) < 0.15 * rms
    lag = round(1.0 / (pl.params.remnant_band_rad_s * pl.dt_s))  # one correlation time
    rho = np.mean(force[:-lag] * force[lag:]) / np.mean(force**2)
    assert rho == pytest.approx(math.exp(-lag * pl.dt_s * pl.params.remnant_band_rad_s),
                                abs=0.08)
    want = math.hypot(2.0 / pl.stick_lb_per_in, 0.05)
    assert math.sqrt(np.mean(stick**2)) == pytest.approx(want, rel=0.08)


@pytest.mark.parametrize("n_z_g", [40.0, -40.0])
def test_stick_held_at_its_stops_and_its_force_is_the_spring_times_travel(n_z_g):
    # a biodynamic push far past the stops: the stick sits on the stop, exactly
    th, phi, lag, feel = _plants("F")
    p = PilotParams(**{**_QUIET, "biodynamic_lb_per_g": 50.0})
    g = adapt_gains(th, phi, 206.0, p, lag, 10.0)
    pl = Pilot(g, p, 0.01, feel.lb_per_in, 0.5, stick_limits_in=(-5.0, 7.0))
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    inc = pl.step(dict(_obs(), n_z_g=n_z_g), cmd)
    assert inc.stick_in == (7.0 if n_z_g > 0 else -5.0)
    assert inc.stick_lb == inc.stick_in * feel.lb_per_in
    assert pl.signals["remnant_lb"] == 50.0 * n_z_g


@pytest.mark.parametrize(("lever", "held"), [(1.5, 1.0), (-0.5, 0.0), (0.8, 0.8)])
def test_open_loop_lever_is_a_one_second_lag_inside_its_travel(lever, held):
    # the task's lever, clipped to 0..1, reaches the throttle through a 1 s lag
    pl = _quiet_pilot()
    cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=206.0, phi_cmd_deg=0.0, throttle=lever)
    thr = np.array([pl.step(_obs(), cmd).throttle for _ in range(300)])
    t = np.arange(1, 301) * pl.dt_s
    np.testing.assert_allclose(thr, held + (0.5 - held) * np.exp(-t / 1.0), rtol=1e-9)


@pytest.mark.parametrize(("h_dot_cmd", "limit_deg"), [(200.0, 8.0), (-200.0, -6.0)])
def test_attitude_target_limited_to_plus_8_minus_6_deg(h_dot_cmd, limit_deg):
    # a vertical-speed error that would ask for tens of degrees: he pitches at most
    # 8 deg up or 6 deg down from the attitude he started at
    pl = _quiet_pilot()
    cmd = Command(h_dot_cmd_fps=h_dot_cmd, vt_cmd_fps=206.0, phi_cmd_deg=0.0)
    for _ in range(3000):
        pl.step(_obs(theta_deg=5.0), cmd)
    assert pl.signals["theta_cmd_deg"] == pytest.approx(5.0 + limit_deg, abs=1e-9)


def test_packed_arrays_continue_the_pilot_where_it_is():
    # the compiled loop steps a copy (pack_pilot): from mid-block it must give what the
    # pilot itself gives next, and packing must leave the pilot and its generator alone
    pl = _pilot(seed=2)
    cmd = Command(h_dot_cmd_fps=-10.0, vt_cmd_fps=200.0, track_cmd_deg=8.0)
    obs = dict(_obs(), psi_rad=0.1, track_deg=4.0, n_z_g=1.0)
    for _ in range(4090):  # six rows left in the first remnant block
        pl.step(obs, cmd)
    state, S0 = pl.rng.bit_generator.state, pl.S.copy()
    P, S, Z = law.pack_pilot(pl, 20)
    assert pl.rng.bit_generator.state == state and np.array_equal(pl.S, S0, equal_nan=True)
    meas = np.array([obs.get(name, 0.0) for name in MEASUREMENTS])
    inc, sig = np.empty(law.INC_SIZE), np.empty(law.SIG_SIZE)
    for _ in range(20):
        want = pl.step(obs, cmd)
        law.pilot_step(meas, 4.0, law.command_array(cmd), P, S, Z, inc, sig)
        assert inc.tolist() == [want.stick_in, want.wheel_deg, want.pedal_in, want.throttle,
                                want.stick_lb]
        assert sig.tolist() == list(pl.signals.values())
    with pytest.raises(IndexError):  # no more draws than were packed
        law.pilot_step(meas, 4.0, law.command_array(cmd), P, S, Z, inc, sig)


# ------------------------------------------------------------------ adapting to the target
def _ball_plant(ref: str, config: str | None = None):
    from vsim.targets.registry import lat_model
    from vsim.task.pilot import emulated_ball_plant

    la = lat_model(ref, config) if config else lat_model(ref)
    return emulated_ball_plant(la.system, la.delta_r_max_rad)


def test_ball_loop_takes_the_dutch_roll_damping_of_a_lagging_stiffness():
    """The C-5A's Dutch roll (0.76 rad/s, zeta 0.157) with his 0.2 in/deg ball loop
    through 0.25 s and 0.1 s: the closed form of a stiffness lagging by
    phi = omega tau + atan(omega T_N), delta zeta = k sin(phi) / (2 omega^2), with
    k = |N_dr| x rudder per rad of sideslip, within 15 % of the closed loop's."""
    from vsim.targets.registry import lat_model
    from vsim.task.pilot import _ball_loop_zeta

    p = PilotParams()
    g = _ball_plant("c5a", "T")
    la = lat_model("c5a", "T")
    sys = la.system
    n_dr = float(np.asarray(sys.B)[sys.state_labels.index("r_rad_s"),
                                    sys.input_labels.index("delta_r_rad")])
    w = 0.76
    # rudder (deg) per deg of sideslip: 0.2 in/deg on full pedal's 3.5 in
    k = abs(n_dr) * p.pedal_in_per_deg_beta * math.degrees(la.delta_r_max_rad) / 3.5
    phase = w * p.delay_s + math.atan(w * p.nm_lag_s)
    dz_closed_form = k * math.sin(phase) / (2 * w * w)
    z0 = _ball_loop_zeta(g, 0.0, p)
    z1 = _ball_loop_zeta(g, p.pedal_in_per_deg_beta * 180.0 / math.pi, p)
    assert z0 == pytest.approx(0.157, abs=0.002)
    assert z0 - z1 == pytest.approx(dz_closed_form, rel=0.15)


@pytest.mark.parametrize("config", ["N", "R", "T", "W", "X"])
def test_ball_gain_keeps_the_habit_on_the_c5a(config: str) -> None:
    """Every C-5A Table III row keeps zeta_d about 0.10 > 0.08 with 0.2 in/deg: the
    gain is the habit's, exactly (the C-5A runs do not change)."""
    from vsim.task.pilot import ball_gain

    p = PilotParams()
    assert ball_gain(_ball_plant("c5a", config), p) == p.pedal_in_per_deg_beta * 180.0 / math.pi


@pytest.mark.parametrize("ref", ["navion", "b747_approach"])
def test_ball_gain_eases_off_to_keep_the_level_1_dutch_roll_damping(ref: str) -> None:
    """The Navion (2.4 rad/s: 48 deg of his lag) and the 747 (zeta 0.095) lose most
    of their Dutch roll damping to the habit's ball loop (below 0.08); the adapted
    gain is lower and leaves 0.08 (MIL-F-8785C Level 1, Cat C)."""
    from vsim.task.pilot import _ball_loop_zeta, ball_gain

    p = PilotParams()
    g = _ball_plant(ref)
    habit = p.pedal_in_per_deg_beta * 180.0 / math.pi
    assert _ball_loop_zeta(g, habit, p) < 0.07
    k = ball_gain(g, p)
    assert 0.0 < k < 0.8 * habit
    assert _ball_loop_zeta(g, k, p) == pytest.approx(p.min_dutch_roll_zeta, abs=1e-3)


def test_wheel_per_bank_limit_caps_the_roll_gain_only_when_below_it():
    """max_wheel_per_bank: above the crossover model's gain the design is the same
    to the bit; below it the gain is the limit and the margins still hold."""
    _, phi, _, _ = _plants("F", "T")
    p = PilotParams()
    free = design_loop(phi, p, p.max_crossover_roll_rad_s)
    same = design_loop(phi, p, p.max_crossover_roll_rad_s, max_gain=2.0 * free.gain)
    assert same == free
    cap = 0.5 * free.gain
    capped = design_loop(phi, p, p.max_crossover_roll_rad_s, max_gain=cap)
    assert capped.gain == pytest.approx(cap, rel=1e-6) and capped.gain <= cap
    assert capped.phase_margin_deg >= p.phase_margin_deg - 1e-6
    assert capped.gain_margin_db >= p.gain_margin_db - 1e-6
