"""Composable test-input signals (vsim.sim.inputs)."""

import math

import numpy as np
import pytest

from vsim.core.errors import ConfigError
from vsim.sim.inputs import Doublet, Pulse, Ramp, Step, SumOfSines, signal_from_spec


def test_step_and_shift():
    s = Step(2.0, t_s=1.0)
    assert s(0.99) == 0.0 and s(1.0) == 2.0
    d = s.shifted(0.5)
    assert d(1.4) == 0.0 and d(1.5) == 2.0
    assert d.end_s() == pytest.approx(1.5)


def test_composition_add_mul_sub_neg():
    a, b = Step(1.0, 0.0), Pulse(3.0, 1.0, 1.0)
    assert (a + b)(1.5) == 4.0
    assert (a - b)(1.5) == -2.0
    assert (2.0 * a)(0.1) == 2.0
    assert (a * b)(1.5) == 3.0
    assert (-b)(1.5) == -3.0
    assert (a + 0.5)(-1.0) == 0.5


@pytest.mark.parametrize("rise_s", [0.0, 0.3])
def test_doublet_shape_and_zero_area(rise_s):
    d = Doublet(2.0, t_s=1.0, width_s=2.0, rise_s=rise_s)
    t = np.arange(0.0, 8.0, 1e-3)
    v = d.sample(t)
    assert v.max() == pytest.approx(2.0) and v.min() == pytest.approx(-2.0)
    assert np.sum(v) * 1e-3 == pytest.approx(0.0, abs=2e-3)  # a doublet returns to trim
    assert d(d.end_s() + 0.01) == 0.0


def test_ramp_limit():
    r = Ramp(rate=-0.5, t_s=1.0, limit=1.0)
    assert r(2.0) == pytest.approx(-0.5)
    assert r(10.0) == pytest.approx(-1.0)
    assert r.end_s() == pytest.approx(3.0)


def test_sum_of_sines_seeded_and_in_band():
    a = SumOfSines(1.0, 0.05, 0.8, n=6, seed=3, duration_s=60.0, fade_s=0.0)
    b = SumOfSines(1.0, 0.05, 0.8, n=6, seed=3, duration_s=60.0, fade_s=0.0)
    c = SumOfSines(1.0, 0.05, 0.8, n=6, seed=4, duration_s=60.0, fade_s=0.0)
    t = np.arange(0.0, 60.0, 0.01)
    va, vb, vc = a.sample(t), b.sample(t), c.sample(t)
    assert np.array_equal(va, vb)
    assert not np.allclose(va, vc)
    assert np.max(np.abs(va)) == pytest.approx(1.0, rel=0.02)
    spec = np.abs(np.fft.rfft(va))
    f = np.fft.rfftfreq(t.size, 0.01)
    energy_in_band = np.sum(spec[(f >= 0.04) & (f <= 0.85)] ** 2) / np.sum(spec**2)
    assert energy_in_band > 0.97


def test_sum_of_sines_fades_to_zero_at_ends():
    s = SumOfSines(1.0, 0.1, 0.5, n=4, seed=0, t_s=2.0, duration_s=10.0, fade_s=1.0)
    assert s(2.0) == 0.0 and abs(s(12.0)) < 1e-12 and s(13.0) == 0.0


def test_spec_builds_and_rejects():
    s = signal_from_spec({"type": "step", "amplitude": -2.0, "t_s": 1.0}, "f.toml: inputs.x")
    assert s(2.0) == -2.0
    summed = signal_from_spec(
        {"type": "sum", "terms": [{"type": "step", "amplitude": 1.0}, 0.5], "delay_s": 1.0}, "w"
    )
    assert summed(0.5) == 0.5 and summed(1.5) == 1.5
    with pytest.raises(ConfigError, match=r"f.toml: inputs.x: unknown signal type 'stap'.*allowed"):
        signal_from_spec({"type": "stap"}, "f.toml: inputs.x")
    with pytest.raises(ConfigError, match=r"unknown key 'amp'.*allowed: amplitude"):
        signal_from_spec({"type": "step", "amp": 1.0}, "f.toml: inputs.x")
    with pytest.raises(ConfigError, match=r"inputs.x.n: expected an integer"):
        signal_from_spec({"type": "sines", "amplitude": 1.0, "n": 2.5}, "inputs.x")
    assert math.isfinite(signal_from_spec({"type": "sines", "amplitude": 1.0}, "w", seed=7)(3.0))
