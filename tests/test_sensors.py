"""Sideslip vane and rate gyro models (vsim/vss/sensors.py)."""

import math

import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.vss.sensors import SENSED, LateralSensors, SensorSpec, sensor_lags_s


def test_first_order_lag_matches_closed_form():
    spec = SensorSpec(vane_tau_s=0.05, gyro_tau_s=0.02, vane_noise_rad=0.0, gyro_noise_rad_s=0.0)
    dt = 1.0 / 120.0
    s = LateralSensors(spec, dt)
    s.step(0.0, 0.0, 0.0)  # primes at trim
    out = np.array([s.step(1.0, 2.0, -3.0) for _ in range(12)])
    # a unit step held from the priming sample: y_k = x (1 - exp(-k dt / tau))
    k = np.arange(1, 13)
    np.testing.assert_allclose(out[:, 0], 1.0 * (1 - np.exp(-k * dt / 0.05)), rtol=1e-12)
    np.testing.assert_allclose(out[:, 1], 2.0 * (1 - np.exp(-k * dt / 0.02)), rtol=1e-12)
    np.testing.assert_allclose(out[:, 2], -3.0 * (1 - np.exp(-k * dt / 0.02)), rtol=1e-12)


def test_first_sample_reads_the_trim_value_and_zero_tau_passes_through():
    s = LateralSensors(SensorSpec(0.0, 0.0, 0.0, 0.0), 0.01)
    np.testing.assert_allclose(s.step(0.1, 0.2, 0.3), [0.1, 0.2, 0.3])
    np.testing.assert_allclose(s.step(0.4, 0.5, 0.6), [0.4, 0.5, 0.6])
    lagged = LateralSensors(SensorSpec(vane_noise_rad=0.0, gyro_noise_rad_s=0.0), 0.01)
    np.testing.assert_allclose(lagged.step(0.05, 0.0, 0.0), [0.05, 0.0, 0.0])


def test_noise_is_seeded_and_has_the_stated_level():
    spec = SensorSpec(0.0, 0.0, vane_noise_rad=math.radians(0.03), gyro_noise_rad_s=0.001)
    a = LateralSensors(spec, 0.01, seed=3)
    b = LateralSensors(spec, 0.01, seed=3)
    c = LateralSensors(spec, 0.01, seed=4)
    xa = np.array([a.step(0, 0, 0) for _ in range(20000)])
    xb = np.array([b.step(0, 0, 0) for _ in range(20000)])
    xc = np.array([c.step(0, 0, 0) for _ in range(10)])
    np.testing.assert_array_equal(xa, xb)
    assert not np.allclose(xa[:10], xc)
    assert np.std(xa[:, 0]) == pytest.approx(math.radians(0.03), rel=0.03)
    assert np.std(xa[:, 1]) == pytest.approx(0.001, rel=0.03)
    a.reset()
    np.testing.assert_array_equal(a.step(0, 0, 0), xa[0])


def test_spec_checks_and_lag_order():
    assert SENSED == ("beta_rad", "p_rad_s", "r_rad_s")
    assert sensor_lags_s(SensorSpec(0.1, 0.03)) == (0.1, 0.03, 0.03)
    assert SensorSpec().quiet().vane_noise_rad == 0.0
    with pytest.raises(VsimError, match="vane_tau_s"):
        SensorSpec(vane_tau_s=-1.0)
    with pytest.raises(VsimError, match="dt_s"):
        LateralSensors(SensorSpec(), 0.0)
