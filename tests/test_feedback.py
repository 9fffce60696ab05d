"""The lateral response-feedback law (vsim/vss/feedback.py) and its aileron lag path."""

import math

import numpy as np
import pytest

from vsim.core.errors import VsimError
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
