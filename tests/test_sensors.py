"""Sideslip vane and rate gyro models (vsim/vss/sensors.py), and the law's noise stream."""

import math

import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.core.units import RAD2DEG
from vsim.vss.feedback import LateralGains, ResponseFeedback
from vsim.vss.sensors import (
    SEN_S_SIZE,
    SENSED,
    SensorSpec,
    sense,
    sensor_lags_s,
    sensor_parameters,
)

NO_NOISE = np.zeros(3)
SENSED_SIGNALS = ("vss/beta_sensed_deg", "vss/p_sensed_deg_s", "vss/r_sensed_deg_s")


def _sensors(spec: SensorSpec, dt: float):
    P, S = sensor_parameters(spec, dt), np.zeros(SEN_S_SIZE)
    return lambda x, z=NO_NOISE: np.array(sense(*x, P, S, z))


def test_first_order_lag_matches_closed_form():
    spec = SensorSpec(vane_tau_s=0.05, gyro_tau_s=0.02, vane_noise_rad=0.0, gyro_noise_rad_s=0.0)
    dt = 1.0 / 120.0
    step = _sensors(spec, dt)
    step((0.0, 0.0, 0.0))  # primes at trim
    out = np.array([step((1.0, 2.0, -3.0)) for _ in range(12)])
    # a unit step held from the priming sample: y_k = x (1 - exp(-k dt / tau))
    k = np.arange(1, 13)
    np.testing.assert_allclose(out[:, 0], 1.0 * (1 - np.exp(-k * dt / 0.05)), rtol=1e-12)
    np.testing.assert_allclose(out[:, 1], 2.0 * (1 - np.exp(-k * dt / 0.02)), rtol=1e-12)
    np.testing.assert_allclose(out[:, 2], -3.0 * (1 - np.exp(-k * dt / 0.02)), rtol=1e-12)
    # the time constant itself: 63.2 % of a step after tau (6 samples of the vane)
    assert out[5, 0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-12)


def test_first_sample_reads_the_trim_value_and_zero_tau_passes_through():
    step = _sensors(SensorSpec(0.0, 0.0, 0.0, 0.0), 0.01)
    np.testing.assert_allclose(step((0.1, 0.2, 0.3)), [0.1, 0.2, 0.3])
    np.testing.assert_allclose(step((0.4, 0.5, 0.6)), [0.4, 0.5, 0.6])
    lagged = _sensors(SensorSpec(vane_noise_rad=0.0, gyro_noise_rad_s=0.0), 0.01)
    np.testing.assert_allclose(lagged((0.05, 0.0, 0.0)), [0.05, 0.0, 0.0])
    # the noise adds sigma * z to the lagged value
    noisy = _sensors(SensorSpec(0.0, 0.0, 0.002, 0.003), 0.01)
    np.testing.assert_allclose(noisy((0.1, 0.2, 0.3), np.array([1.0, -2.0, 0.5])),
                               [0.102, 0.194, 0.3015], rtol=1e-12)


def _sensed(spec: SensorSpec, seed: int, n: int) -> np.ndarray:
    """The law's sensed values (rad), steady truth at zero, for ``n`` host steps."""
    law = ResponseFeedback(LateralGains(), 0.3, 0.4, 0.01, SENSED, sensors=spec, seed=seed)
    out = np.empty((n, 3))
    for k in range(n):
        law.step(np.zeros(3), {}, 0.0)
        out[k] = [law.signals[s] for s in SENSED_SIGNALS]
    return out / RAD2DEG


def test_noise_is_the_seeded_stream_with_the_stated_level():
    spec = SensorSpec(0.0, 0.0, vane_noise_rad=math.radians(0.03), gyro_noise_rad_s=0.001)
    n = 20000  # several of the law's 4096-row noise blocks
    xa = _sensed(spec, 3, n)
    # one standard normal triple per sample, row by row, from default_rng(seed)
    z = np.random.default_rng(3).standard_normal((n, 3))
    np.testing.assert_allclose(xa, z * [math.radians(0.03), 0.001, 0.001], rtol=1e-12,
                               atol=1e-18)
    np.testing.assert_array_equal(_sensed(spec, 3, n), xa)
    assert not np.allclose(_sensed(spec, 4, 10), xa[:10])
    assert np.std(xa[:, 0]) == pytest.approx(math.radians(0.03), rel=0.03)
    assert np.std(xa[:, 1]) == pytest.approx(0.001, rel=0.03)
    assert np.std(xa[:, 2]) == pytest.approx(0.001, rel=0.03)
    assert abs(np.mean(xa[:, 1])) < 4 * 0.001 / math.sqrt(n)
    # white: no correlation from one sample to the next
    assert abs(np.corrcoef(xa[:-1, 2], xa[1:, 2])[0, 1]) < 4 / math.sqrt(n)


def test_spec_checks_and_lag_order():
    assert SENSED == ("beta_rad", "p_rad_s", "r_rad_s")
    assert sensor_lags_s(SensorSpec(0.1, 0.03)) == (0.1, 0.03, 0.03)
    assert SensorSpec().quiet().vane_noise_rad == 0.0
    with pytest.raises(VsimError, match="vane_tau_s"):
        SensorSpec(vane_tau_s=-1.0)
    with pytest.raises(VsimError, match="dt_s"):
        sensor_parameters(SensorSpec(), 0.0)
    with pytest.raises(VsimError, match="dt_s"):
        ResponseFeedback(LateralGains(), 0.3, 0.4, 0.0, SENSED)
