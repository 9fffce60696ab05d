"""The lateral response-feedback law (vsim/vss/feedback.py, vsim/vss/feedback_law.py)."""

import math

import control as ct
import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.targets.aileron_lag import AileronLag
from vsim.vss import direct
from vsim.vss import feedback_law as fl
from vsim.vss.feedback import (
    GAIN_NAMES,
    PEDAL_MAX_IN,
    SIGNAL_NAMES,
    LateralGains,
    ResponseFeedback,
    pedal_force_lb,
    wheel_force_lb,
)
from vsim.vss.sensors import SensorSpec

NAMES = ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad")
DA_MAX = math.radians(20.0)
DR_MAX = math.radians(25.0)
DT = 1.0 / 120.0
QUIET = SensorSpec(0.0, 0.0, 0.0, 0.0)


def law(gains=None, lag=True, **kw):
    return ResponseFeedback(
        gains or LateralGains(),
        DA_MAX,
        DR_MAX,
        DT,
        NAMES,
        sensors=kw.pop("sensors", QUIET),
        aileron_lag=lag,
        **kw,
    )


def test_feel_gradients_are_the_seeds():
    # seed 001 Sec. 4/5: wheel stopped at +/-60 deg, 24 lb at full throw; pedals 82 lb/in
    assert wheel_force_lb(60.0) == pytest.approx(24.0)
    assert wheel_force_lb(-30.0) == pytest.approx(-12.0)
    assert pedal_force_lb(1.0) == pytest.approx(82.0)


def test_direct_path_signs_and_gearing():
    lw = law(LateralGains(ga=0.5, gr=0.4, gr_a=0.1), lag=False, aileron_trim_rad=0.01,
             rudder_trim_rad=-0.02)
    zero = np.zeros(4)
    a, r = lw.step(zero, {"wheel_deg": 30.0, "pedal_in": PEDAL_MAX_IN / 2}, 0.0)
    # right wheel rolls right: negative aileron (docs/conventions.md); half wheel = half model max
    assert a == pytest.approx(0.01 - 0.5 * 0.5 * DA_MAX)
    # right pedal yaws nose right: negative rudder
    # plus the aileron-rudder crossfeed on the model aileron command
    assert r == pytest.approx(-0.02 - 0.4 * 0.5 * DR_MAX + 0.1 * (-0.5 * DA_MAX))
    assert lw.signals["pilot/wheel_lb"] == pytest.approx(12.0)


def test_feedback_terms_act_on_perturbations_from_engage():
    g = LateralGains(
        ga=0.0, ka_beta=0.5, ka_p=0.2, ka_r=-0.1, gr=0.0, kr_beta=1.5, kr_p=0.3, kr_r=-0.7
    )
    lw = law(g, lag=False)
    trim = np.array([0.02, 0.0, 0.0, 0.0])  # engage with 0.02 rad trim sideslip
    a0, r0 = lw.step(trim, {}, 0.0)
    assert (a0, r0) == (pytest.approx(0.0), pytest.approx(0.0))
    x = np.array([0.02 + 0.01, 0.05, -0.02, 0.3])
    a, r = lw.step(x, {}, DT)
    assert a == pytest.approx(0.5 * 0.01 + 0.2 * 0.05 - 0.1 * -0.02)
    assert r == pytest.approx(1.5 * 0.01 + 0.3 * 0.05 - 0.7 * -0.02)
    # the runner passes a mapping: same answer
    lw2 = law(g, lag=False)
    lw2.step(dict(zip(NAMES, trim, strict=True)), {}, 0.0)
    assert lw2.step(dict(zip(NAMES, x, strict=True)), {}, DT) == (
        pytest.approx(a),
        pytest.approx(r),
    )


def test_signals_present_from_construction_and_saturation_flagged():
    lw = law(LateralGains(ga=2.0), lag=False, aileron_limit_rad=math.radians(10.0))
    assert set(lw.signals) == set(SIGNAL_NAMES)
    a, _ = lw.step(np.zeros(4), {"wheel_deg": 60.0}, 0.0)
    assert set(lw.signals) == set(SIGNAL_NAMES)
    assert a == pytest.approx(-math.radians(10.0))
    assert lw.signals["vss/aileron_saturated"] == 1.0


def _lag_history(wheel_of_t, duration_s=1.5):
    lw = law(LateralGains(ga=1.0))
    out = []
    for k in range(int(duration_s / DT)):
        t = k * DT
        lw.step(np.zeros(4), {"wheel_deg": wheel_of_t(t)}, t)
        out.append((t + DT, -lw.signals["vss/delta_a_model_deg"] / 20.0))
    return np.array(out)


def test_aileron_lag_full_step_is_a_near_ramp_reaching_full_in_0_6_s():
    # seed 001 Sec. 3: "sudden full aileron wheel deflection produces an essentially ramp
    # type of aileron deflection which reaches maximum displacement in 0.6 second"
    h = _lag_history(lambda t: 60.0)
    frac = lambda t: float(np.interp(t, h[:, 0], h[:, 1]))  # noqa: E731
    assert frac(0.62) >= 0.98
    assert frac(0.5) < 0.95
    # ramp-like: the middle of the travel is passed near the middle of the time
    assert 0.35 < frac(0.3) < 0.65
    assert np.all(np.diff(h[h[:, 0] < 0.55, 1]) > 0)


def test_aileron_lag_grows_with_input_size():
    # seed 001 Sec. 3: "the lag is proportional to the size of the aileron wheel input"
    def t_half(amplitude):
        h = _lag_history(lambda t: amplitude)
        return h[np.argmax(h[:, 1] >= 0.5 * amplitude / 60.0), 0]

    assert t_half(6.0) < t_half(30.0) < t_half(60.0)


def test_aileron_lag_pilot_ramp_input():
    # seed 001 Fig. 14 and Sec. 5: a pilot's full-wheel "step" is a ramp; with the lag the
    # aileron reaches full in about 0.8 s, always behind the wheel
    h = _lag_history(lambda t: min(60.0, 60.0 * t / 0.3))
    wheel = np.minimum(1.0, h[:, 0] / 0.3)
    assert np.all(h[:, 1] <= wheel + 0.02)  # 2nd order, zeta 0.7: a trace of overshoot
    t98 = h[np.argmax(h[:, 1] >= 0.98), 0]
    assert 0.6 < t98 <= 0.85


def test_gain_tables():
    g = LateralGains.from_array(np.arange(9.0))
    assert list(g.as_dict()) == list(GAIN_NAMES)
    assert LateralGains.from_mapping(g.as_dict(), "x") == g
    with pytest.raises(VsimError, match="unknown lateral gain"):
        LateralGains.from_mapping({**g.as_dict(), "k_phi": 1.0}, "file.toml")
    with pytest.raises(VsimError, match="missing lateral gain"):
        LateralGains.from_mapping({"ga": 1.0}, "file.toml")
    # caches written before the crossfeed existed read with gr_a = 0
    old = {k: v for k, v in g.as_dict().items() if k != "gr_a"}
    assert LateralGains.from_mapping(old, "x").gr_a == 0.0
    with pytest.raises(VsimError, match="beta_rad"):
        ResponseFeedback(g, DA_MAX, DR_MAX, DT, ("p_rad_s",))


def test_direct_law_gearing_and_signs():
    # full wheel (60 deg) -> 20 deg aileron, full pedal (3.5 in) -> 20 deg rudder; right
    # wheel rolls right and right pedal yaws nose right, so both surfaces go negative
    # (docs/conventions.md: +delta_a rolls left, +delta_r yaws nose left)
    assert direct.WHEEL_TO_AILERON == 20.0 / 60.0
    assert direct.PEDAL_TO_RUDDER_DEG_PER_IN == 20.0 / 3.5
    a, r = direct.direct_commands(60.0, 0.0, 0.01, -0.02)
    assert (a, r) == (pytest.approx(0.01 - math.radians(20.0), rel=1e-14), -0.02)
    a, r = direct.direct_commands(0.0, 3.5, 0.01, -0.02)
    assert (a, r) == (0.01, pytest.approx(-0.02 - math.radians(20.0), rel=1e-14))
    a, r = direct.direct_commands(-15.0, -1.0, 0.0, 0.0)
    assert a == pytest.approx(math.radians(5.0)) and r == pytest.approx(math.radians(20 / 3.5))


def test_inceptor_stops_limit_the_model_commands():
    lw = law()
    assert lw.model_commands(60.0, PEDAL_MAX_IN) == (pytest.approx(-DA_MAX), pytest.approx(-DR_MAX))
    assert lw.model_commands(90.0, 2 * PEDAL_MAX_IN) == lw.model_commands(60.0, PEDAL_MAX_IN)
    assert lw.model_commands(-75.0, -9.0) == (pytest.approx(DA_MAX), pytest.approx(DR_MAX))
    assert lw.model_commands(-15.0, 0.25 * PEDAL_MAX_IN) == (
        pytest.approx(0.25 * DA_MAX), pytest.approx(-0.25 * DR_MAX))


def test_commands_clip_at_trim_plus_authority_each_way():
    g = LateralGains(ga=1.0, gr=1.0)
    a_lim, r_lim = 0.05, 0.04
    for sign in (1.0, -1.0):
        lw = law(g, lag=False, aileron_trim_rad=0.01, rudder_trim_rad=-0.02,
                 aileron_limit_rad=a_lim, rudder_limit_rad=r_lim)
        a, r = lw.step(np.zeros(4), {"wheel_deg": sign * 60.0, "pedal_in": sign * 3.5}, 0.0)
        # full wheel / pedal ask for 20 / 25 deg: beyond the authority, so the stop
        assert (a, r) == (0.01 - sign * a_lim, -0.02 - sign * r_lim)
        assert lw.signals["vss/aileron_saturated"] == lw.signals["vss/rudder_saturated"] == 1.0
        # the logged feed-forward is the demand, not the clipped command
        assert lw.signals["vss/aileron_ff_deg"] == pytest.approx(-sign * 20.0)
        a, r = lw.step(np.zeros(4), {"wheel_deg": sign * 6.0, "pedal_in": 0.0}, 0.0)
        assert a == pytest.approx(0.01 - sign * 0.1 * DA_MAX) and r == -0.02
        assert lw.signals["vss/aileron_saturated"] == lw.signals["vss/rudder_saturated"] == 0.0


def test_feedback_sees_the_lagged_sensors():
    # engaged at rest, then a sideslip step: the first feedback is the vane's one-step
    # response, ka_beta * 0.01 * (1 - exp(-dt / tau)), and the gyros' alike
    spec = SensorSpec(vane_tau_s=0.05, gyro_tau_s=0.02, vane_noise_rad=0.0, gyro_noise_rad_s=0.0)
    lw = law(LateralGains(ga=0.0, gr=0.0, ka_beta=2.0, kr_r=-3.0), lag=False, sensors=spec)
    lw.step(np.zeros(4), {}, 0.0)
    a, r = lw.step(np.array([0.01, 0.0, 0.02, 0.0]), {}, DT)
    assert a == pytest.approx(2.0 * 0.01 * (1.0 - math.exp(-DT / 0.05)), rel=1e-12)
    assert r == pytest.approx(-3.0 * 0.02 * (1.0 - math.exp(-DT / 0.02)), rel=1e-12)


def test_a_host_gone_nan_is_not_hidden_by_the_clip():
    lw = law(LateralGains(ka_p=0.1, kr_p=0.1), aileron_limit_rad=0.2, rudder_limit_rad=0.2)
    lw.step(np.zeros(4), {}, 0.0)
    a, r = lw.step(np.array([0.0, math.nan, 0.0, 0.0]), {}, DT)
    assert math.isnan(a) and math.isnan(r)


def test_wheel_path_is_the_lags_transfer_function():
    # a 1 % wheel step stays inside the rate and acceleration limits: the model aileron
    # is then the lag's omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2) step response
    lag = AileronLag()
    wn, zeta = lag.omega_n_rad_s, lag.zeta
    lw = law(LateralGains(ga=1.0))
    n = 120
    da = np.empty(n)
    for k in range(n):
        lw.step(np.zeros(4), {"wheel_deg": 0.6}, k * DT)
        da[k] = lw.signals["vss/delta_a_model_deg"]
    t = DT * np.arange(n + 1)
    _, y = ct.step_response(ct.tf([wn * wn], [1.0, 2.0 * zeta * wn, wn * wn]), T=t)
    y = np.asarray(y)[1:]  # the lag steps before the frame's sample is logged
    full = -0.01 * math.degrees(DA_MAX)
    assert np.max(np.abs(da - full * y)) < 0.01 * abs(full)
    assert da[-1] == pytest.approx(full, rel=2e-3)


def test_replayed_commands_follow_the_frames():
    lw = law(LateralGains(ga=1.0))
    wheel, pedal, n = [0.0, 30.0, 30.0, -10.0], [0.0, 0.0, 1.0, -1.0], 4
    u = lw.replay_model_commands(wheel, pedal, n)
    assert u.shape == (len(wheel) * n, 2)
    for k, (w, p) in enumerate(zip(wheel, pedal, strict=True)):
        lw.frame({"wheel_deg": w, "pedal_in": p}, n)
        for j in range(n):
            lw.inner(j, 0.0, 0.0, 0.0)
            if j == 0:
                assert u[k * n, 0] == pytest.approx(math.radians(
                    lw.signals["vss/delta_a_model_deg"]), rel=1e-15, abs=0.0)
        assert np.all(u[k * n:(k + 1) * n, 1] == lw.model_commands(w, p)[1])
    assert np.all(np.diff(u[n:2 * n, 0]) < 0.0)  # the lag moves within a frame
    with pytest.raises(ValueError, match="pedal"):
        lw.replay_model_commands(wheel, pedal[:2], n)


def _inputs(k: int) -> tuple[float, float, float, float, float]:
    return 40.0 * math.sin(0.07 * k), 0.5 * math.cos(0.05 * k), 0.01 * math.sin(0.3 * k), \
        0.02 * math.cos(0.2 * k), -0.01 * math.sin(0.1 * k)


def test_packed_arrays_carry_the_law_on():
    """The compiled loop's arrays, packed mid-run, continue the law where it stands."""
    lw = law(LateralGains(ga=0.9, ka_beta=0.3, ka_p=0.08, ka_r=-0.2, gr=1.1, kr_beta=-0.5,
                          kr_p=0.02, kr_r=0.6, gr_a=0.15), sensors=SensorSpec(), seed=5)
    n = 4
    for k in range(1100):  # across a noise block (4096 samples), the lag moving
        w, p, *x = _inputs(k)
        lw.frame({"wheel_deg": w, "pedal_in": p}, n)
        for j in range(n):
            lw.inner(j, *x)
    lw.frame({"wheel_deg": 12.0, "pedal_in": 0.2}, n)
    lw.inner(0, 0.0, 0.0, 0.0)
    state = (lw._S.copy(), lw._rng.bit_generator.state)
    P, S, Z = fl.pack_lateral(lw, 3 + 400 * n, n)
    assert np.array_equal(lw._S, state[0]) and lw._rng.bit_generator.state == state[1]
    sig = np.zeros(fl.LAT_N_SIG)
    for j in range(1, n):  # the frame under way
        assert fl.lat_inner(j, 0.0, 0.0, 0.0, P, S, Z, sig) == lw.inner(j, 0.0, 0.0, 0.0)
    for k in range(400):
        w, p, *x = _inputs(k)
        lw.frame({"wheel_deg": w, "pedal_in": p}, n)
        fl.lat_frame(w, p, n, P, S)
        for j in range(n):
            assert fl.lat_inner(j, *x, P, S, Z, sig) == lw.inner(j, *x)
        assert np.array_equal(sig, list(lw.signals.values()))


def test_compiled_step_guards():
    P, S, Z = fl.pack_lateral(law(), 2, 2)
    sig = np.zeros(fl.LAT_N_SIG)
    with pytest.raises(IndexError):
        fl.lat_frame(0.0, 0.0, 3, P, S)  # more steps than packed room
    fl.lat_frame(0.0, 0.0, 2, P, S)
    with pytest.raises(IndexError):
        fl.lat_inner(2, 0.0, 0.0, 0.0, P, S, Z, sig)  # beyond the frame
    fl.lat_inner(0, 0.0, 0.0, 0.0, P, S, Z, sig)
    fl.lat_inner(1, 0.0, 0.0, 0.0, P, S, Z, sig)
    fl.lat_frame(0.0, 0.0, 2, P, S)
    with pytest.raises(IndexError):
        fl.lat_inner(0, 0.0, 0.0, 0.0, P, S, Z, sig)  # the noise is used up
    lw = law()
    lw.frame({}, 3)
    with pytest.raises(ValueError, match="3 steps"):
        fl.pack_lateral(lw, 1, 2)


def test_engage_reference_is_the_clean_sample():
    # a noisy reference would be a standing bias that drives the divergent spiral: the
    # first sample's feedback is its noise alone, ka_beta * sigma * z0
    lw = law(LateralGains(ga=0.0, gr=0.0, ka_beta=2.0), lag=False,
             sensors=SensorSpec(0.0, 0.0, 1e-3, 0.0), seed=3)
    z0 = np.random.default_rng(3).standard_normal(3)
    a, _ = lw.step(np.array([0.02, 0.0, 0.0, 0.0]), {}, 0.0)
    assert a == pytest.approx(2.0 * 1e-3 * z0[0], rel=1e-12)
    a, _ = lw.step(np.array([0.02, 0.0, 0.0, 0.0]), {}, DT)  # steady: noise only again
    assert abs(a) < 2.0 * 1e-3 * 5.0


# --------------------------------------------------------------------------- servo compensation
TAU_SERVO = 1.0 / 22.0  # the B26's aileron and rudder servos (B26.xml <lag> 22)


def _lead_response(tau, tau_f, x, advance_steps=0.0, cap=math.inf):
    P = np.zeros(5)
    P[:3] = fl.servo_lead(tau, tau_f, DT)
    P[3] = advance_steps
    P[4] = cap
    S = np.zeros(2)
    return np.array([fl.lead_step(v, P, S, 0, 0) for v in x])


def _jsbsim_lag(x, bandwidth=22.0):
    # JSBSim's FGActuator lag: Tustin, ca = dt C / (2 + dt C), cb = (2 - dt C) / (2 + dt C)
    ca = DT * bandwidth / (2.0 + DT * bandwidth)
    cb = (2.0 - DT * bandwidth) / (2.0 + DT * bandwidth)
    y, prev_x, prev_y = np.empty(x.size), 0.0, 0.0
    for k, v in enumerate(x):
        prev_y = ca * (v + prev_x) + cb * prev_y
        prev_x = v
        y[k] = prev_y
    return y


@pytest.mark.parametrize("tau_f", [0.5 * DT, 0.01])
def test_servo_lead_is_the_tustin_map_of_the_continuous_lead(tau_f):
    # (tau s + 1) / (tau_f s + 1): python-control's Tustin discretization, sample for sample,
    # and the continuous closed form at the prewarped frequency (2/dt) tan(w dt / 2)
    rng = np.random.default_rng(3)
    x = rng.standard_normal(400)
    lead = ct.tf([TAU_SERVO, 1.0], [tau_f, 1.0])
    ref = ct.forced_response(ct.c2d(lead, DT, "tustin"), U=x).outputs
    got = _lead_response(TAU_SERVO, tau_f, x)
    assert np.max(np.abs(got - ref)) < 1e-10 * np.max(np.abs(ref))
    b0, b1, a1 = fl.servo_lead(TAU_SERVO, tau_f, DT)
    for w in (0.5, 3.0, 8.0, 50.0):
        z = np.exp(1j * w * DT)
        h_disc = (b0 + b1 / z) / (1.0 + a1 / z)
        warped = 2.0 / DT * math.tan(w * DT / 2.0)
        h_cont = (1j * warped * TAU_SERVO + 1.0) / (1j * warped * tau_f + 1.0)
        assert h_disc == pytest.approx(h_cont, rel=1e-12)


def test_servo_after_its_lead_is_the_half_step_average():
    # the lead and JSBSim's Tustin servo: exactly Tustin(1 / (tau_f s + 1)) at tau_f = dt/2,
    # the two-step average, 4.2 ms of delay in place of the servo's 45.5 ms
    rng = np.random.default_rng(4)
    x = rng.standard_normal(300)
    y = _jsbsim_lag(_lead_response(TAU_SERVO, 0.5 * DT, x))
    avg = 0.5 * (x + np.concatenate([[0.0], x[:-1]]))
    assert np.max(np.abs(y - avg)) < 1e-10
    # at 8 rad/s: phase -w dt/2 = -1.9 deg where the servo alone lags 20 deg
    z = np.exp(1j * 8.0 * DT)
    b0, b1, a1 = fl.servo_lead(TAU_SERVO, 0.5 * DT, DT)
    assert a1 == pytest.approx(0.0, abs=1e-15)
    ca = DT * 22.0 / (2.0 + DT * 22.0)
    cb = (2.0 - DT * 22.0) / (2.0 + DT * 22.0)
    servo = ca * (1.0 + 1.0 / z) / (1.0 - cb / z)
    assert math.degrees(np.angle(servo)) == pytest.approx(-20.0, abs=0.5)
    assert np.angle(servo * (b0 + b1 / z)) == pytest.approx(-4.0 * DT, rel=1e-9)
    assert fl.servo_lead(0.0, 0.5 * DT, DT) == (1.0, 0.0, 0.0)  # no servo: identity


def test_feed_forward_goes_through_each_surfaces_lead():
    g = LateralGains(ga=1.3, gr=0.8, gr_a=0.2)
    taus = (TAU_SERVO, 0.03)
    plain, comp = law(g), law(g, servo_tau_s=taus)
    n = 90
    wheel = 5.0 * np.sin(np.arange(n) * DT * 6.0)
    pedal = np.where(np.arange(n) > 30, 0.5, 0.0)
    ff = np.empty((n, 2))
    ref = np.empty((n, 2))
    for k in range(n):
        inc = {"wheel_deg": wheel[k], "pedal_in": pedal[k]}
        plain.step(np.zeros(4), inc, k * DT)
        comp.step(np.zeros(4), inc, k * DT)
        ref[k] = plain.signals["vss/aileron_ff_deg"], plain.signals["vss/rudder_ff_deg"]
        ff[k] = comp.signals["vss/aileron_ff_deg"], comp.signals["vss/rudder_ff_deg"]
    for s in (0, 1):
        # no host input delay given: the advance is the lead's half step alone
        assert comp.servo_advance_steps(taus[s]) == 0.5
        want = _lead_response(taus[s], 0.5 * DT, ref[:, s], 0.5)
        assert np.max(np.abs(ff[:, s] - want)) < 1e-9
    # the model commands are the model's, not compensated
    assert comp.signals["vss/delta_a_model_deg"] == plain.signals["vss/delta_a_model_deg"]
    # the packed state carries the leads on: a copy flies the same next step
    P, S, Z = comp.packed(4, 1)
    fl.lat_frame(1.0, 0.2, 1, P, S)
    comp.frame({"wheel_deg": 1.0, "pedal_in": 0.2}, 1)
    assert S[fl.LAT_S_ARR + 1] == comp._S[fl.LAT_S_ARR + 1]


def test_lateral_servo_lags_read_the_servo_models(b26_trimmed):
    from vsim.host.linear_host import LinearHost
    from vsim.host.servos import jsbsim_lateral_servos

    # B26.xml's actuators: <lag> 22.0 </lag> (rad/s) on the aileron and the rudder
    assert b26_trimmed.lateral_servos().lag_s == pytest.approx((1.0 / 22.0, 1.0 / 22.0))
    assert LinearHost().lateral_servos().lag_s == (0.05, 0.05)  # LinearAirplane.servo_tau_s
    stock = jsbsim_lateral_servos("c310", False, {"aileron": (-0.2, 0.3), "rudder": (-0.4, 0.35)})
    assert stock.lag_s == (0.0, 0.0)  # a stock airplane's surfaces follow at once
    assert stock.rate_limit_rad_s == (math.inf, math.inf)


def test_servo_lead_and_advance_take_back_the_half_step_and_the_hosts_step():
    # JSBSim's Tustin servo after the lead and the 1.5-step advance, then the host's one
    # step of input delay: against the exact hold the target model is stepped with, no
    # delay left to first order; the advance's gain 1 + n (1 - z^-1) stays small
    n = 1.5
    rng = np.random.default_rng(5)
    x = rng.standard_normal(300)
    y = _jsbsim_lag(_lead_response(TAU_SERVO, 0.5 * DT, x, n))
    avg = 0.5 * (x + np.concatenate([[0.0], x[:-1]]))
    want = (1.0 + n) * avg - n * np.concatenate([[0.0], avg[:-1]])
    assert np.max(np.abs(y - want)) < 1e-10
    for w in (1.0, 4.0, 8.0, 10.0):
        z = np.exp(1j * w * DT)
        chain = 0.5 * (1.0 + 1.0 / z) * (1.0 + n * (1.0 - 1.0 / z)) / z
        delay_ms = -1e3 * np.angle(chain) / w
        # third order in w dt: 0.09 ms at 10 rad/s; the lead alone leaves 12.5 ms
        assert abs(delay_ms) < 0.2
        assert abs(20.0 * math.log10(abs(chain))) < 0.12


def test_host_input_delay_is_one_step_on_jsbsim(b26_trimmed):
    # a servo command set before step k moves the B26's aileron in step k but its roll
    # rate only in step k + 1 (Propagate runs before the FCS and the aerodynamics); the
    # linear stand-in, an exact hold, moves p in step k
    from vsim.core.flight import MEASUREMENTS
    from vsim.host.linear_host import LinearHost

    def first_p_step(host):
        host.reset()
        m = host.read().copy()
        ie, ia, ir = (MEASUREMENTS.index(k) for k in ("elevator_rad", "aileron_rad",
                                                       "rudder_rad"))
        ip, it = MEASUREMENTS.index("p_rad_s"), MEASUREMENTS.index("throttle")
        p0 = m[ip]
        for k in range(6):
            host.command(m[ie], m[ia] + (0.05 if k >= 2 else 0.0), m[ir], m[it])
            host.step()
            if abs(host.read()[ip] - p0) > 1e-6:
                return k - 2
        return None

    assert b26_trimmed.lateral_servos().input_delay_steps == 1
    assert first_p_step(b26_trimmed) == 1
    lin = LinearHost()
    from vsim.core.flight import FlightCondition

    lin.trim(FlightCondition())
    assert lin.lateral_servos().input_delay_steps == 0
    assert first_p_step(lin) == 0


def test_advance_is_capped_at_the_servos_rate_limit():
    # a pedal step (5 deg of rudder) moves the lead's output 30 deg in one step: its
    # extrapolation is held to 1.5 steps of 60 deg/s (0.75 deg); a slow ramp is not capped
    from vsim.host.linear_host import LinearHost

    n, rate = 1.5, math.radians(60.0)
    cap = n * DT * rate
    step = np.where(np.arange(10) >= 2, math.radians(5.0), 0.0)
    free = _lead_response(TAU_SERVO, 0.5 * DT, step)
    capped = _lead_response(TAU_SERVO, 0.5 * DT, step, n, cap)
    assert np.max(np.abs(capped - free)) == pytest.approx(cap, rel=1e-12)
    ramp = math.radians(10.0) * DT * np.arange(50)  # 10 deg/s
    assert np.allclose(_lead_response(TAU_SERVO, 0.5 * DT, ramp, n, cap),
                       _lead_response(TAU_SERVO, 0.5 * DT, ramp, n), atol=1e-15)
    lw = law(LateralGains(), servo_tau_s=(TAU_SERVO, TAU_SERVO), input_delay_steps=1,
             servo_rate_limit_rad_s=(rate, 2.0 * rate))
    i = fl.LAT_P_LEAD + fl.LAT_P_LEAD_STRIDE
    assert lw._P[i + 3] == n and lw._P[i + 4] == pytest.approx(2.0 * cap)
    assert LinearHost().lateral_servos().rate_limit_rad_s == (math.inf, math.inf)


def test_lateral_servo_rate_limits_read_the_b26_actuators(b26_trimmed):
    rates = b26_trimmed.lateral_servos().rate_limit_rad_s
    assert rates == pytest.approx((1.0472, 1.0472))  # B26.xml <rate_limit>
