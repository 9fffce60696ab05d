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
(``y += (1 - exp(-dt/tau)) * (x - y)``), plus seeded Gaussian noise. The same
time constants enter the linear design model (:func:`sensor_lags_s`) so the
gain design sees the lags the simulation has.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.units import DEG2RAD

#: names of the sensed quantities, in the order :class:`LateralSensors` returns them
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


@dataclass
class LateralSensors:
    """Vane and gyros sampled once per host step.

    Parameters
    ----------
    spec : SensorSpec
        Lags and noise levels.
    dt_s : float
        Sample interval, s (the host step).
    seed : int
        Seed of the noise generator (``numpy.random.default_rng``).
    """

    spec: SensorSpec
    dt_s: float
    seed: int = 0
    _yl: list[float] = field(init=False, repr=False)
    _alpha: np.ndarray = field(init=False, repr=False)
    _sigma: np.ndarray = field(init=False, repr=False)
    _rng: np.random.Generator = field(init=False, repr=False)
    _primed: bool = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (self.dt_s > 0.0 and math.isfinite(self.dt_s)):
            raise VsimError(f"sensor dt_s={self.dt_s!r}: must be a positive number of seconds")
        taus = np.array(sensor_lags_s(self.spec))
        # exact step response of a first-order lag over one sample; tau 0 -> pass-through
        self._alpha = np.where(taus > 0.0, 1.0 - np.exp(-self.dt_s / np.maximum(taus, 1e-12)), 1.0)
        self._sigma = np.array(
            [self.spec.vane_noise_rad, self.spec.gyro_noise_rad_s, self.spec.gyro_noise_rad_s]
        )
        self.reset()

    #: noise draws taken from the generator per refill: the same sequence as one
    #: ``standard_normal(3)`` per sample (the generator fills row by row), far cheaper
    _NOISE_BLOCK = 4096

    def reset(self) -> None:
        """Restart the noise sequence and let the first sample initialize the lags."""
        self._rng = np.random.default_rng(self.seed)
        self._yl = [0.0, 0.0, 0.0]
        self._al = self._alpha.tolist()
        self._sl = self._sigma.tolist()
        self._z: list[list[float]] = []
        self._z_i = self._NOISE_BLOCK
        self._primed = False

    def step_floats(self, beta_rad: float, p_rad_s: float, r_rad_s: float) -> list[float]:
        """:meth:`step` in plain floats (the per-step path of the lateral law)."""
        y = self._yl
        if not self._primed:
            # a sensor that has been on before engage reads the trim value, not zero
            y[0], y[1], y[2] = float(beta_rad), float(p_rad_s), float(r_rad_s)
            self._primed = True
        else:
            a = self._al
            y[0] = y[0] + a[0] * (beta_rad - y[0])
            y[1] = y[1] + a[1] * (p_rad_s - y[1])
            y[2] = y[2] + a[2] * (r_rad_s - y[2])
        i = self._z_i
        if i >= self._NOISE_BLOCK:
            self._z = self._rng.standard_normal((self._NOISE_BLOCK, 3)).tolist()
            i = 0
        self._z_i = i + 1
        z, sg = self._z[i], self._sl
        return [y[0] + sg[0] * z[0], y[1] + sg[1] * z[1], y[2] + sg[2] * z[2]]

    def step(self, beta_rad: float, p_rad_s: float, r_rad_s: float) -> np.ndarray:
        """Sense one sample of the true values.

        Returns
        -------
        ndarray, shape (3,)
            Sensed (beta_rad, p_rad_s, r_rad_s), lagged and noisy.
        """
        return np.array(self.step_floats(beta_rad, p_rad_s, r_rad_s))

    @property
    def clean(self) -> np.ndarray:
        """The lagged values without the noise of the last sample (beta, p, r)."""
        return np.array(self._yl)
