"""Frequency-sweep inputs (vsim.sim.inputs.Chirp, Multisine) against closed forms."""

import math

import numpy as np
import pytest

from vsim.core.errors import ConfigError
from vsim.sim.inputs import Chirp, Multisine, signal_from_spec


@pytest.mark.parametrize("sweep", ["linear", "log"])
def test_chirp_instantaneous_frequency_is_the_phase_slope(sweep):
    c = Chirp(2.0, w0_rad_s=0.2, w1_rad_s=8.0, sweep=sweep, t_s=1.0, duration_s=50.0)
    assert c.frequency_rad_s(1.0) == pytest.approx(0.2)
    assert c.frequency_rad_s(51.0) == pytest.approx(8.0)
    mid = 0.5 * (0.2 + 8.0) if sweep == "linear" else math.sqrt(0.2 * 8.0)
    assert c.frequency_rad_s(26.0) == pytest.approx(mid)
    for t in (3.0, 20.0, 45.0):  # dphi/dt by central difference
        h = 1e-5
        slope = (c.phase_rad(t + h) - c.phase_rad(t - h)) / (2 * h)
        assert slope == pytest.approx(c.frequency_rad_s(t), rel=1e-6)
    assert c(1.0) == 0.0 and c(0.5) == 0.0 and c(51.5) == 0.0
    t = np.arange(1.0, 51.0, 1e-3)
    assert np.max(np.abs(c.sample(t))) == pytest.approx(2.0, rel=1e-3)


def test_chirp_zero_crossings_follow_the_log_law():
    c = Chirp(1.0, w0_rad_s=1.0, w1_rad_s=10.0, sweep="log", duration_s=30.0)
    # phi(t) = w0 T / ln(k) (k^(t/T) - 1): the time of the m-th half cycle in closed form
    k, big_t = 10.0, 30.0
    for m in (5, 40, 150):
        t_m = big_t / math.log(k) * math.log(1.0 + m * math.pi * math.log(k) / big_t)
        assert abs(c(t_m)) < 1e-9


def test_chirp_fades_in_and_out():
    c = Chirp(1.0, w0_rad_s=5.0, w1_rad_s=5.0, sweep="linear", duration_s=10.0, fade_s=2.0)
    t = 1.0
    assert c(t) == pytest.approx(0.5 * math.sin(5.0 * t))
    assert c(9.5) == pytest.approx(0.25 * math.sin(5.0 * 9.5))


def test_multisine_lines_at_its_tones_only():
    m = Multisine(1.5, w_min_rad_s=0.2, w_max_rad_s=12.0, n=15, duration_s=400.0)
    period = m.base_period_s()
    assert period == pytest.approx(4 * math.pi / 0.2)
    tones = m.tones_rad_s
    assert tones.size == 15 and np.all(np.diff(tones) > 0)
    assert tones[0] == pytest.approx(0.2) and tones[-1] == pytest.approx(12.0)
    dt = period / 8192
    t = np.arange(8192) * dt  # one whole period
    x = m.sample(t)
    spec = np.abs(np.fft.rfft(x)) * 2 / t.size
    w = 2 * np.pi * np.fft.rfftfreq(t.size, dt)
    on = np.isin(np.rint(w / w[1]), np.rint(tones / w[1]))
    assert np.allclose(spec[on], m.tone_amplitude, rtol=1e-9)  # flat: equal tones
    assert np.max(spec[~on]) < 1e-9 * m.tone_amplitude
    assert np.max(np.abs(x)) == pytest.approx(1.5, rel=1e-3)
    assert m(period + 3.0) == pytest.approx(m(3.0))  # periodic


def test_multisine_crest_factor_schroeder():
    n, w_base = 20, 0.5
    m = Multisine(1.0, w_min_rad_s=w_base, w_max_rad_s=n * w_base, n=n,
                  period_s=2 * math.pi / w_base)
    assert np.allclose(m.tones_rad_s / w_base, np.arange(1, n + 1))  # consecutive harmonics
    t = np.linspace(0.0, m.base_period_s(), 20000, endpoint=False)
    x = m.sample(t)
    crest = np.max(np.abs(x)) / np.sqrt(np.mean(x**2))
    assert crest == pytest.approx(m.crest_factor(), rel=2e-3)
    assert crest < 2.0 < math.sqrt(2 * n)  # equal phases would peak at sqrt(2 n) = 6.3


@pytest.mark.parametrize(("spec", "message"), [
    ({"type": "chirp", "amplitude": 1.0, "sweep": "lin"}, 'sweep = \'lin\': allowed "linear"'),
    ({"type": "chirp", "amplitude": 1.0, "sweep": 2}, "sweep: expected a string"),
    ({"type": "chirp", "amplitude": 1.0, "w0_rad_s": 0.0}, "w0_rad_s = 0.0: allowed 0.001 to"),
    ({"type": "chirp", "amplitude": 1.0, "w0_rad_s": 1.0, "w1_rad_s": 1.0},
     "w1_rad_s != w0_rad_s"),
    ({"type": "chirp", "amplitude": 1.0, "duration_s": 10.0, "fade_s": 6.0}, "fade_s = 6.0"),
    ({"type": "multisine", "amplitude": 1.0, "w_min_rad_s": 5.0, "w_max_rad_s": 2.0},
     "w_max_rad_s = 2.0: allowed w_min_rad_s < w_max_rad_s"),
    ({"type": "multisine", "amplitude": 1.0, "n": 0}, "n = 0: allowed 1 to 200 tones"),
    ({"type": "multisine", "amplitude": 1.0, "period_s": 10.0}, "period_s = 10.0: allowed"),
    ({"type": "multisine", "amplitude": 1.0, "tones": 3}, "unknown key 'tones'"),
])
def test_sweep_specs_are_refused_in_one_line(spec, message):
    with pytest.raises(ConfigError) as err:
        signal_from_spec(spec, "f.toml: inputs.stick_in")
    text = str(err.value)
    assert text.startswith("f.toml: inputs.stick_in") and message in text and "\n" not in text


def test_sweep_specs_build():
    s = signal_from_spec({"type": "multisine", "amplitude": 0.5, "w_min_rad_s": 0.1,
                          "w_max_rad_s": 10.0, "n": 12, "duration_s": 300.0, "t_s": 2.0},
                         "f.toml: inputs.wheel_deg")
    assert isinstance(s, Multisine) and s.end_s() == pytest.approx(302.0)
    c = signal_from_spec({"type": "chirp", "amplitude": 1.0, "sweep": "linear", "delay_s": 1.0},
                         "f.toml: inputs.stick_in")
    assert c.end_s() == pytest.approx(61.0)
