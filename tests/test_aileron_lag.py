"""The aileron lag circuit against seed 001 Sec. 3 (Figures 12-14)."""

import math

import numpy as np
import pytest

from vsim.targets.aileron_lag import AileronLag, lag_parameters

DT = 1.0 / 1000.0


def _response(lag, cmd_of_t, duration_s=2.0, dt=DT):
    lag.reset()
    t = np.arange(1, int(round(duration_s / dt)) + 1) * dt
    x = np.array([lag.step(cmd_of_t(tk - dt), dt) for tk in t])
    return t, x


def _t_reach(t, x, level):
    return float(t[np.argmax(x >= level)])


def test_seed_parameters():
    p = lag_parameters()
    # Sec. 3: "second-order system with an undamped natural frequency of 2.23 cps
    # and a damping ratio of 0.7"; full deflection "in 0.6 second".
    assert (p["f_n_cps"], p["zeta"], p["full_travel_time_s"]) == (2.23, 0.7, 0.6)
    lag = AileronLag()
    assert lag.omega_n_rad_s == pytest.approx(2 * math.pi * 2.23)


def test_full_step_is_a_ramp_reaching_full_in_0p6_s():
    t, x = _response(AileronLag(), lambda _t: 1.0)
    assert _t_reach(t, x, 0.98) == pytest.approx(0.6, abs=0.01)
    # "essentially ramp": straight between 10 % and 90 % to within 2 % of full
    m = (x > 0.1) & (x < 0.9)
    fit = np.polyfit(t[m], x[m], 1)
    assert np.max(np.abs(np.polyval(fit, t[m]) - x[m])) < 0.02
    assert fit[0] == pytest.approx(1.815, rel=0.01)  # the rate limit, full/s
    assert x.max() < 1.02  # no visible overshoot
    assert x[-1] == pytest.approx(1.0, abs=1e-3)


def test_lag_grows_with_input_size():
    # Sec. 3: "the lag is proportional to the size of the aileron wheel input".
    times = []
    for amp in (0.25, 0.5, 1.0):
        t, x = _response(AileronLag(), lambda _t, a=amp: a)
        times.append(_t_reach(t, x, 0.9 * amp))
    assert times[0] < times[1] < times[2]
    assert times[2] / times[1] == pytest.approx(2.0, rel=0.25)


def test_small_step_is_the_linear_second_order():
    # Below the limits: 2.23 cps, zeta 0.7 step response (closed form).
    amp = 0.01
    t, x = _response(AileronLag(), lambda _t: amp, duration_s=1.0, dt=1e-4)
    wn, z = 2 * math.pi * 2.23, 0.7
    wd = wn * math.sqrt(1 - z * z)
    ref = amp * (1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z)
                                            * np.sin(wd * t)))
    assert np.max(np.abs(x - ref)) < 2e-3 * amp * 10
    overshoot = x.max() / amp - 1
    assert overshoot == pytest.approx(math.exp(-z * math.pi / math.sqrt(1 - z * z)), abs=0.005)


def test_pilot_ramp_input_takes_longer_than_a_step():
    # Fig. 14 / Sec. 5: the pilot's imperfect step (here a 0.25 s ramp to full
    # wheel) gives a longer effective lag; with the servo lags about 0.8 s.
    t, x = _response(AileronLag(), lambda tk: min(1.0, tk / 0.25))
    t_full = _t_reach(t, x, 0.98)
    assert 0.6 < t_full < 0.8


def test_full_scale_scales_everything():
    da = math.radians(20)
    t1, x1 = _response(AileronLag(), lambda _t: -1.0)
    t2, x2 = _response(AileronLag(full_scale=da), lambda _t: -da)
    np.testing.assert_allclose(x2, x1 * da, rtol=1e-9, atol=1e-12)


def test_step_size_independence():
    _, a = _response(AileronLag(), lambda _t: 1.0, duration_s=1.2, dt=1 / 120)
    _, b = _response(AileronLag(), lambda _t: 1.0, duration_s=1.2, dt=1 / 1200)
    np.testing.assert_allclose(a, b[9::10], atol=0.01)
