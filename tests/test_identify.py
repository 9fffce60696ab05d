"""Modal parameters from time histories (vsim/core/identify.py)."""

import math

import control as ct
import numpy as np
import pytest

from vsim.core.identify import (
    Record,
    classify_modes,
    fit_damped_sinusoid,
    fit_lateral_model,
    modal_characteristics,
    roll_power,
)
from vsim.targets.lateral import c5a_lateral

LAT = ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad"]


def _lat_matrices(sys):
    idx = [list(sys.state_labels).index(n) for n in LAT]
    return sys.A[np.ix_(idx, idx)], sys.B[idx, :]


def test_modes_of_the_c5a_reproduce_table_i_calculated():
    # seed 001 Table I, CALCULATED column: zeta_d .1578, omega_nd .757 rad/s, T 8.4 s,
    # tau_R 1.1 s, spiral T2 22.5 s, |phi/beta| 1.22, angle 68 deg
    sys = c5a_lateral("C5A")
    m = classify_modes(
        np.asarray(sys.A),
        np.asarray(sys.B),
        np.asarray(sys.C)[[list(sys.output_labels).index(n) for n in LAT]],
    )
    assert m.zeta_d == pytest.approx(0.1578, abs=0.003)
    assert m.omega_n_d_rad_s == pytest.approx(0.757, rel=0.01)
    assert m.period_d_s == pytest.approx(8.4, rel=0.01)
    assert m.tau_r_s == pytest.approx(1.1, rel=0.01)
    assert m.spiral_t2_s == pytest.approx(22.5, rel=0.01)
    assert m.phi_beta_ratio == pytest.approx(1.22, rel=0.01)
    assert m.phi_beta_phase_deg == pytest.approx(68.0, abs=1.0)


def _records(A, B, tau_u, noise, seed=0):
    """Records of the true system simulated by python-control, inputs through a lag."""
    rng = np.random.default_rng(seed)
    lag = ct.ss(-1 / tau_u * np.eye(2), 1 / tau_u * np.eye(2), np.eye(2), 0)
    plant = ct.series(lag, ct.ss(A, B, np.eye(4), 0))
    t = np.arange(0, 25.0, 0.01)
    da = math.radians(20.0)
    inputs = [
        np.vstack([np.where((t >= 1) & (t < 3), -0.25 * da, 0.0), 0 * t]),
        np.vstack(
            [0 * t, np.where((t >= 1) & (t < 3), 0.05, np.where((t >= 3) & (t < 5), -0.05, 0))]
        ),
    ]
    recs = []
    for u in inputs:
        y = ct.forced_response(plant, t, u).outputs.T
        recs.append(Record(t, y + noise * rng.standard_normal(y.shape), u.T))
    return recs


def test_fit_recovers_the_modes_of_a_known_system():
    A, B = _lat_matrices(c5a_lateral("T"))
    truth = classify_modes(A, B, np.eye(4)).as_dict()
    fitted = fit_lateral_model(_records(A, B, 0.03, noise=math.radians(0.02)))
    got = modal_characteristics(fitted)
    assert got["zeta_d"] == pytest.approx(truth["zeta_d"], abs=0.003)
    assert got["period_d_s"] == pytest.approx(truth["period_d_s"], rel=0.005)
    assert got["tau_r_s"] == pytest.approx(truth["tau_r_s"], rel=0.02)
    assert got["spiral_t2_s"] == pytest.approx(truth["spiral_t2_s"], rel=0.05)
    assert got["phi_beta_ratio"] == pytest.approx(truth["phi_beta_ratio"], rel=0.01)
    assert got["phi_beta_phase_deg"] == pytest.approx(truth["phi_beta_phase_deg"], abs=1.0)
    assert fitted.fit_fraction > 0.99
    assert fitted.tau_u_s[0] == pytest.approx(0.03, abs=0.01)


def test_damped_sinusoid_on_a_drifting_mean():
    t = np.arange(0, 30, 0.02)
    zeta, period = 0.16, 8.4
    wd = 2 * math.pi / period
    sigma = -zeta * wd / math.sqrt(1 - zeta**2)
    y = 2.0 * np.exp(sigma * t) * np.cos(wd * t + 0.4) + 0.3 + 0.02 * t
    z, T = fit_damped_sinusoid(t, y)
    assert z == pytest.approx(zeta, abs=1e-4)
    assert T == pytest.approx(period, rel=1e-4)


def test_roll_power_first_peak_and_first_order_rise():
    t = np.arange(0, 8, 0.01)
    # first-order roll: no peak in the window -> its largest value; C-5A span and V0
    p = 0.4 * (1 - np.exp(-t / 1.0))
    assert roll_power(t, p, 0.0, window_s=6.0) == pytest.approx(
        0.4 * (1 - math.exp(-6.0)) * 219.0 / (2 * 206.0), rel=1e-3
    )
    # a hump from the Dutch roll: the first peak counts, not the later spiral growth
    p2 = 0.3 * np.sin(np.minimum(t, 2.0) * math.pi / 2.0) ** 2 + 0.1 * np.maximum(t - 4.0, 0)
    assert roll_power(t, p2, 0.0, window_s=8.0) == pytest.approx(0.3 * 219 / 412, rel=1e-3)
