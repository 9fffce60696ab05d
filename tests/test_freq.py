"""Frequency-domain validation (vsim.analysis.freq) on systems of known response."""

import math

import numpy as np
import pytest
from scipy import signal

from vsim.analysis.freq import (
    Response,
    estimate_response,
    fit_lag_delay,
    judge_muad,
    load_muad,
    phase_slope_delay_s,
)
from vsim.sim.inputs import Chirp, Multisine

DT_S = 1.0 / 120.0


def _known_pair(sweep, t_end_s, delay_s, lag_s, gain=1.0, noise=0.0, seed=0):
    """model = G u (a short-period-like 2nd order); host = model delayed and lagged.

    The delay is exact: the host's input is the signal evaluated at t - delay.
    """
    t = np.arange(0.0, t_end_s, DT_S)
    g_model = signal.lti([4.0], [1.0, 2.8, 4.0])
    host_tf = signal.lti(gain * np.array([4.0]), np.polymul([1.0, 2.8, 4.0], [lag_s, 1.0]))
    u = sweep.sample(t)
    _, model, _ = signal.lsim(g_model, u, t)
    _, host, _ = signal.lsim(host_tf, sweep.sample(t - delay_s), t)
    host = host + noise * np.random.default_rng(seed).standard_normal(t.size)
    return t, u, model, host


@pytest.mark.parametrize("lag_s", [0.0, 0.05])
def test_multisine_recovers_delay_and_lag(lag_s):
    ms = Multisine(1.0, w_min_rad_s=0.1, w_max_rad_s=10.0, n=25, period_s=125.0,
                   duration_s=4 * 125.0)
    t, _, model, host = _known_pair(ms, 500.0, 0.040, lag_s, gain=1.02, noise=1e-4)
    resp = estimate_response(model, host, DT_S, ms.tones_rad_s, period_s=125.0)
    s = 1j * ms.tones_rad_s
    truth = 1.02 * np.exp(-0.040 * s) / (lag_s * s + 1)
    assert np.max(np.abs(resp.gain_db - 20 * np.log10(np.abs(truth)))) < 0.2
    assert np.min(resp.coherence) > 0.99
    fit = fit_lag_delay(resp)
    assert fit.lag_s == pytest.approx(lag_s, abs=0.004)
    assert fit.gain_db == pytest.approx(20 * math.log10(1.02), abs=0.2)
    if lag_s > 0.0:
        assert fit.delay_s == pytest.approx(0.040, abs=0.002)
    else:  # a lag of a few ms droops 0.002 dB at 10 rad/s: only tau + T is determined
        assert fit.delay_s + fit.lag_s == pytest.approx(0.040, abs=0.002)
        # the phase slope is the delay itself
        assert phase_slope_delay_s(resp.w_rad_s, resp.phase_deg) == pytest.approx(0.040, abs=0.002)


def test_log_chirp_recovers_delay_and_lag():
    ch = Chirp(1.0, w0_rad_s=0.05, w1_rad_s=14.0, sweep="log", duration_s=600.0, fade_s=5.0)
    t, _, model, host = _known_pair(ch, 600.0, 0.040, 0.05, noise=1e-4)
    w = np.geomspace(0.3, 10.0, 30)
    resp = estimate_response(model, host, DT_S, w)
    s = 1j * w
    truth = np.exp(-0.040 * s) / (0.05 * s + 1)
    err_db = resp.gain_db - 20 * np.log10(np.abs(truth))
    assert np.max(np.abs(err_db)) < 0.2
    fit = fit_lag_delay(resp)
    assert fit.delay_s == pytest.approx(0.040, abs=0.002)
    assert abs(fit.gain_db) < 0.2


def test_noise_lowers_coherence():
    ms = Multisine(1.0, w_min_rad_s=0.5, w_max_rad_s=10.0, n=10, period_s=25.0,
                   duration_s=200.0)
    _, _, model, host = _known_pair(ms, 200.0, 0.0, 0.0, noise=0.3)
    resp = estimate_response(model, host, DT_S, ms.tones_rad_s, period_s=25.0)
    assert np.min(resp.coherence) < 0.95 < np.max(resp.coherence)


def _resp(w, m):
    return Response(w, m, np.ones_like(w))


def test_muad_judges_inside_outside_and_uncovered():
    env = load_muad()
    w = np.geomspace(0.1, 10.0, 30)
    assert judge_muad(_resp(w, np.ones(w.size, complex)), env)["verdict"] is True
    delayed = judge_muad(_resp(w, np.exp(-0.1j * w)), env)  # 100 ms: -57 deg at 10 rad/s
    assert delayed["verdict"] is False and delayed["margin_min"] < 0 and not delayed["inside"]
    half = judge_muad(_resp(w, np.exp(-0.025j * w)), env)  # 25 ms: -14 deg of -44 at 10
    assert half["inside"] and 0.0 < half["margin_min"] < 0.75
    narrow = w[w >= 0.3]
    short = judge_muad(_resp(narrow, np.ones(narrow.size, complex)), env)
    assert short["verdict"] is None and "not judged" in short["why"]
    nan = np.ones(w.size, complex)
    nan[5] = np.nan
    assert judge_muad(_resp(w, nan), env)["verdict"] is None
    low = Response(w, np.ones(w.size, complex), np.full(w.size, 0.9))
    assert judge_muad(low, env)["verdict"] is False


def test_muad_bounds_match_the_published_coefficients():
    env = load_muad()
    b = env.at(np.array([1.0]))
    assert b["gain_upper_db"][0] == pytest.approx(2.74, abs=0.01)
    assert b["gain_lower_db"][0] == pytest.approx(-1.65, abs=0.01)
    assert b["phase_upper_deg"][0] == pytest.approx(30.05, abs=0.05)
    assert b["phase_lower_deg"][0] == pytest.approx(-13.66 - math.degrees(0.0072), abs=0.05)
    assert env.band_rad_s == (0.1, 10.0) and env.margin_min == 0.5


def test_lateral_model_response_is_the_zoh_target():
    """The roll reference: config T's exact discrete response to its model aileron."""
    import control as ct

    from vsim.analysis.freq import lateral_model_response
    from vsim.core.run_meta import RunMeta
    from vsim.vss.gain_design import target_model

    w = np.array([0.1, 1.0, 10.0])
    meta = RunMeta(lat_law="feedback", lat="T", frame_steps=1)
    g = lateral_model_response(meta, w, DT_S)
    tm = target_model("T")
    sysd = ct.c2d(ct.ss(tm.A, tm.B[:, :1], tm.C, 0), DT_S, "zoh")
    ref = np.array([sysd(np.exp(1j * x * DT_S))[:, 0] for x in w])
    for i, q in enumerate(("beta_deg", "p_deg_s", "r_deg_s", "phi_deg")):
        np.testing.assert_allclose(g[q], ref[:, i], rtol=1e-9)
    assert lateral_model_response(RunMeta(lat_law="direct", lat="T"), w, DT_S) is None


def test_exact_model_reference_recovers_a_delay_on_an_unstable_target():
    """Host = config T's periodic steady state, delayed 6 host steps (50 ms)."""
    from vsim.analysis.freq import analyse_quantity_exact_model, lateral_model_response
    from vsim.core.run_meta import RunMeta

    ms = Multisine(1.0, w_min_rad_s=0.1, w_max_rad_s=10.0, n=20, period_s=63.0,
                   duration_s=3 * 63.0)
    n_per = round(ms.base_period_s() / DT_S)
    t = np.arange(3 * n_per) * DT_S
    u = ms.sample(t)
    aileron = -0.3 * u  # the model aileron: any fixed linear path of the wheel
    bins = 2 * np.pi * np.fft.rfftfreq(n_per, DT_S)[1:]  # no DC (the model integrates)
    g = lateral_model_response(RunMeta(lat_law="feedback", lat="T", frame_steps=1), bins, DT_S)
    spectrum = np.fft.rfft(aileron[:n_per])
    spectrum[1:] *= g["p_deg_s"] * np.exp(-1j * bins * 6 * DT_S)
    spectrum[0] = 0.0
    host = np.tile(np.fft.irfft(spectrum, n_per), 3)
    w = ms.tones_rad_s
    g_w = lateral_model_response(RunMeta(lat_law="feedback", lat="T", frame_steps=1), w, DT_S)
    res = analyse_quantity_exact_model(u, aileron, host, DT_S, w, ms.base_period_s(),
                                       g_w["p_deg_s"], load_muad())
    assert res["added_delay_ms"] == pytest.approx(50.0, abs=0.5)
    assert abs(res["gain_mismatch_max_db"]) < 0.01
    assert min(res["coherence"]) > 0.999


@pytest.mark.slow
def test_freq_pitch_on_the_b26_is_inside_muad():
    """scenarios/freq_pitch.toml flown on the B26 (190 s, three 63 s periods: the fewest
    the estimator judges, the first being the transient), as measured: theta 72 %, q 77 %
    of the MUAD margin left, coherence >= 0.995, |added delay| 4-6 ms."""
    from conftest import SCENARIOS

    from vsim.analysis.freq import analyse_history
    from vsim.sim.runner import run
    from vsim.sim.scenario import load_scenario

    th = run(load_scenario(SCENARIOS / "freq_pitch.toml"))
    assert th.complete and th.meta.wing_leveler["on"]
    res = analyse_history(th)
    assert res["problems"] == [] and res["verdict"] is True
    for name in ("theta_deg", "q_deg_s"):
        q = res["quantities"][name]
        assert q["muad"]["covered"] and q["muad"]["coherence_min"] >= 0.99
        assert q["muad"]["margin_min"] >= 0.65  # the bar is 0.5; a broken law is far below
        assert abs(q["added_delay_ms"]) < 15.0
        assert abs(q["gain_mismatch_max_db"]) < 1.2


def _roll_sweep_history(**meta_fields):
    """A roll multisine's history (model = host, the model aileron the wheel's): only the
    metadata says how the lateral model was formed."""
    from vsim.core.history import TimeHistory
    from vsim.core.run_meta import RunMeta

    spec = {"type": "multisine", "amplitude": 2.0, "w_min_rad_s": 0.1, "w_max_rad_s": 10.0,
            "n": 20, "period_s": 63.0, "duration_s": 189.0}
    ms = Multisine(2.0, w_min_rad_s=0.1, w_max_rad_s=10.0, n=20, period_s=63.0,
                   duration_s=189.0)
    t = np.arange(0.0, 189.0, 0.05)
    u = ms.sample(t)
    _, y, _ = signal.lsim(signal.lti([1.0], [1.0, 1.0]), u, t)
    sig = {"pilot/wheel_deg": u, "vss/delta_a_model_deg": -0.3 * u, "vss/engaged": t * 0 + 1}
    for q in ("phi_deg", "p_deg_s", "beta_deg", "r_deg_s"):
        sig[f"model/{q}"] = y
        sig[f"host/{q}"] = y
    meta = RunMeta(inputs={"wheel_deg": spec}, lat_law="feedback", lat="T", frame_steps=1,
                   **meta_fields)
    return TimeHistory(t, sig, meta=meta)


def test_a_roll_sweep_flown_in_the_loop_is_judged_on_the_typed_key():
    """``lateral_in_loop`` (RunMeta's typed key) sends the sweep to the model's logged
    history, whatever the reference's wording; a replayed model keeps the exact one."""
    from vsim.analysis.freq import analyse_history

    flown = analyse_history(_roll_sweep_history(lateral_in_loop=True,
                                                lateral_reference="target T"))
    assert "flown in the loop" in flown["model_reference"]
    assert flown["quantities"]["p_deg_s"]["gain_mismatch_max_db"] == pytest.approx(0.0,
                                                                                 abs=1e-6)
    replayed = analyse_history(_roll_sweep_history(lateral_reference="target T"))
    assert replayed["model_reference"].startswith("the lateral target's exact response")
