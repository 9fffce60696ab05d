"""Sensors of the lateral response-feedback system: sideslip vane and rate gyros.

CAL's B-26 sensed sideslip with a nose-boom vane and roll and yaw rate with
rate gyros (seed 001, Section 3). The report gives no sensor dynamics, so the
figures below are stated estimates (EST) typical of 1960s flight-test
instrumentation, not seed data:

- sideslip vane: first-order lag 0.05 s (vane plus its filter), white noise
  0.03 deg rms per sample;
- roll and yaw rate gyros: first-order lag 0.02 s, white noise 0.03 deg/s rms
  per sample.

Each sensor is a discrete first-order lag integrated exactly over one step
(``y += (1 - exp(-dt/tau)) * (x - y)``), plus Gaussian noise. The sample is
written once, :func:`sense` (compiled by numba), over the parameters
:func:`sensor_parameters` packs; the lateral law's compiled step calls it with
its seeded draws (:mod:`vsim.vss.feedback_law`). The same time constants enter
the linear design model (:func:`sensor_lags_s`) so the gain design sees the
lags the simulation has.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vsim.core.compiled import jit
from vsim.core.errors import VsimError
from vsim.core.units import DEG2RAD

#: names of the sensed quantities, in the order :func:`sense` returns them
SENSED = ("beta_rad", "p_rad_s", "r_rad_s")


@dataclass(frozen=True)
class SensorSpec:
    """Lag and noise of the three lateral sensors (EST, see module docstring).

    Parameters
    ----------
    vane_tau_s : float
        Sideslip vane first-order time constant, s (0 means no lag).
    gyro_tau_s : float
        Rate gyro first-order time constant, s (0 means no lag).
    vane_noise_rad : float
        Vane white-noise standard deviation per sample, rad.
    gyro_noise_rad_s : float
        Gyro white-noise standard deviation per sample, rad/s.
    """

    vane_tau_s: float = 0.05
    gyro_tau_s: float = 0.02
    vane_noise_rad: float = 0.03 * DEG2RAD
    gyro_noise_rad_s: float = 0.03 * DEG2RAD

    def __post_init__(self) -> None:
        for name in ("vane_tau_s", "gyro_tau_s", "vane_noise_rad", "gyro_noise_rad_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise VsimError(f"sensor spec field {name}={value!r}: must be finite and >= 0")

    def quiet(self) -> SensorSpec:
        """The same lags without noise (for the gain design and tests)."""
        return SensorSpec(self.vane_tau_s, self.gyro_tau_s, 0.0, 0.0)


def sensor_lags_s(spec: SensorSpec) -> tuple[float, float, float]:
    """Time constants of (beta, p, r) sensors, s, in :data:`SENSED` order."""
    return (spec.vane_tau_s, spec.gyro_tau_s, spec.gyro_tau_s)


#: the sensors' parameters, float64[SEN_P_SIZE] (in a law's own ``P``): the lag's
#: one-step factor of beta, p, r, then the noise standard deviation of each
SEN_P_ALPHA = 0  # 3
SEN_P_SIGMA = 3  # 3
SEN_P_SIZE = 6
#: the sensors' state, float64[SEN_S_SIZE]: the lagged (clean) values, then 1.0 once
#: the first sample has set them
SEN_S_Y = 0  # 3
SEN_S_PRIMED = 3
SEN_S_SIZE = 4


def sensor_parameters(spec: SensorSpec, dt_s: float) -> np.ndarray:
    """The sensors' ``P`` for samples every ``dt_s`` seconds (:func:`sense`'s layout).

    Parameters
    ----------
    spec : SensorSpec
        Lags and noise levels.
    dt_s : float
        Sample interval, s (the host step); finite and > 0.

    Returns
    -------
    ndarray, float64[SEN_P_SIZE]
        ``1 - exp(-dt/tau)`` of beta, p, r (1 for tau 0: no lag), then the noise
        standard deviations, rad and rad/s.
    """
    if not (dt_s > 0.0 and math.isfinite(dt_s)):
        raise VsimError(f"sensor dt_s={dt_s!r}: must be a positive number of seconds")
    taus = np.array(sensor_lags_s(spec))
    P = np.zeros(SEN_P_SIZE)
    # exact step response of a first-order lag over one sample; tau 0 -> pass-through
    P[SEN_P_ALPHA:SEN_P_ALPHA + 3] = np.where(
        taus > 0.0, 1.0 - np.exp(-dt_s / np.maximum(taus, 1e-12)), 1.0)
    P[SEN_P_SIGMA:SEN_P_SIGMA + 3] = (spec.vane_noise_rad, spec.gyro_noise_rad_s,
                                      spec.gyro_noise_rad_s)
    return P


@jit
def sense(beta_rad: float, p_rad_s: float, r_rad_s: float, P: np.ndarray, S: np.ndarray,
          z: np.ndarray) -> tuple[float, float, float]:
    """One sample of the vane and the two gyros.

    Parameters
    ----------
    beta_rad, p_rad_s, r_rad_s : float
        True sideslip (rad), roll and yaw rate (rad/s).
    P : ndarray, float64[SEN_P_SIZE]
        From :func:`sensor_parameters`.
    S : ndarray, float64[SEN_S_SIZE]
        The lags' state (zeros before the first sample); advanced in place.
    z : ndarray, float64[3]
        This sample's standard normal draws (beta, p, r).

    Returns
    -------
    (beta_rad, p_rad_s, r_rad_s) : (float, float, float)
        Sensed: lagged, plus noise.
    """
    if S[SEN_S_PRIMED] == 0.0:
        # a sensor that has been on before engage reads the trim value, not zero
        y0 = beta_rad
        y1 = p_rad_s
        y2 = r_rad_s
        S[SEN_S_PRIMED] = 1.0
    else:
        y0 = S[SEN_S_Y + 0]
        y1 = S[SEN_S_Y + 1]
        y2 = S[SEN_S_Y + 2]
        y0 = y0 + P[SEN_P_ALPHA + 0] * (beta_rad - y0)
        y1 = y1 + P[SEN_P_ALPHA + 1] * (p_rad_s - y1)
        y2 = y2 + P[SEN_P_ALPHA + 2] * (r_rad_s - y2)
    S[SEN_S_Y + 0] = y0
    S[SEN_S_Y + 1] = y1
    S[SEN_S_Y + 2] = y2
    return (y0 + P[SEN_P_SIGMA + 0] * z[0], y1 + P[SEN_P_SIGMA + 1] * z[1],
            y2 + P[SEN_P_SIGMA + 2] * z[2])
