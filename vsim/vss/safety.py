"""The safety pilot: disengage the variable-stability system on limits.

CAL's B-26 carried a safety pilot who could take the airplane back; vsim's
stands in with fixed trips, checked every step while engaged:

* servo saturation for too long: the elevator servo fails to follow its
  command (|command - position| above ``servo_error_deg``) for longer than
  ``servo_saturation_s`` -- a position or rate limit is holding it;
* pitch attitude outside ``[theta_min_deg, theta_max_deg]``;
* bank angle beyond ``phi_max_deg``;
* airspeed outside ``[vt_min_fps, vt_max_fps]`` (defaults: 75 % and 130 %
  of the engage speed);
* following error |theta_m - theta_a| above ``theta_error_max_deg``.

The first trip is returned as a one-line reason; the runner records it as a
``disengage`` Event and flies on with the host at its trim plus the pilot's
inputs directly (see docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from vsim.core.compiled import jit
from vsim.core.errors import ConfigError, table_number
from vsim.core.units import RAD2DEG

# The law's parameters P (float64[SAFE_P_SIZE]; degrees, ft/s, s) ...
SAFE_P_THETA_MIN = 0
SAFE_P_THETA_MAX = 1
SAFE_P_PHI_MAX = 2
SAFE_P_VT_MIN = 3
SAFE_P_VT_MAX = 4
SAFE_P_THETA_ERR_MAX = 5
SAFE_P_SERVO_ERR = 6
SAFE_P_SERVO_SAT_S = 7
SAFE_P_DT = 8
SAFE_P_SIZE = 9
# ... and its state S (float64[SAFE_S_SIZE]): the saturation timer, s
SAFE_S_SATURATED_S = 0
SAFE_S_SIZE = 1

# Trip codes of safety_check, in the order the trips are checked
SAFE_NONE = 0
SAFE_SERVO = 1
SAFE_PITCH = 2
SAFE_BANK = 3
SAFE_AIRSPEED = 4
SAFE_FOLLOWING = 5

# a float global, which numba freezes into the machine code at compile time
_RAD2DEG = float(RAD2DEG)


@dataclass(frozen=True)
class SafetyLimits:
    """Trip limits (degrees, ft/s, s). ``None`` airspeed limits follow the engage speed."""

    theta_min_deg: float = -15.0
    theta_max_deg: float = 25.0
    phi_max_deg: float = 45.0
    vt_min_fps: float | None = None
    vt_max_fps: float | None = None
    theta_error_max_deg: float = 3.0
    servo_error_deg: float = 2.0
    servo_saturation_s: float = 0.5

    def for_speed(self, vt0_fps: float) -> SafetyLimits:
        """Limits with the airspeed bounds filled in from the engage speed."""
        return replace(
            self,
            vt_min_fps=self.vt_min_fps if self.vt_min_fps is not None else 0.75 * vt0_fps,
            vt_max_fps=self.vt_max_fps if self.vt_max_fps is not None else 1.30 * vt0_fps,
        )

    @classmethod
    def from_table(cls, table: dict[str, Any], where: str) -> SafetyLimits:
        """From a scenario ``[safety]`` table; unknown keys rejected."""
        allowed = [f.name for f in fields(cls)]
        kwargs = {}
        for key, value in table.items():
            if key not in allowed:
                raise ConfigError(
                    f"{where}: unknown key {key!r}; allowed: {', '.join(allowed)}"
                )
            kwargs[key] = table_number(value, f"{where}.{key}")
        limits = cls(**kwargs)
        limits.check(where)
        return limits

    def check(self, where: str) -> None:
        """One line naming the limit if the limits cannot all hold at once.

        The trip thresholds must be above zero and each band's low end below its
        high end; otherwise the safety pilot would trip at the engage (or never).
        """
        for key in ("phi_max_deg", "theta_error_max_deg", "servo_error_deg"):
            if not getattr(self, key) > 0.0:
                raise ConfigError(f"{where}.{key} = {getattr(self, key):g}: allowed > 0")
        if not self.servo_saturation_s >= 0.0:
            raise ConfigError(f"{where}.servo_saturation_s = {self.servo_saturation_s:g}: "
                              "allowed >= 0 s")
        if not self.theta_min_deg < self.theta_max_deg:
            raise ConfigError(
                f"{where}: theta_min_deg = {self.theta_min_deg:g}, theta_max_deg = "
                f"{self.theta_max_deg:g}: allowed theta_min_deg < theta_max_deg")
        lo, hi = self.vt_min_fps, self.vt_max_fps
        for key, value in (("vt_min_fps", lo), ("vt_max_fps", hi)):
            if value is not None and not value > 0.0:
                raise ConfigError(f"{where}.{key} = {value:g}: allowed > 0 ft/s")
        if lo is not None and hi is not None and not lo < hi:
            raise ConfigError(f"{where}: vt_min_fps = {lo:g}, vt_max_fps = {hi:g}: allowed "
                              "vt_min_fps < vt_max_fps")


def pack_safety(limits: SafetyLimits, dt_s: float) -> np.ndarray:
    """The parameters ``P`` of :func:`safety_check` (limits with airspeed bounds, step s)."""
    P = np.zeros(SAFE_P_SIZE)
    P[SAFE_P_THETA_MIN] = limits.theta_min_deg
    P[SAFE_P_THETA_MAX] = limits.theta_max_deg
    P[SAFE_P_PHI_MAX] = limits.phi_max_deg
    P[SAFE_P_VT_MIN] = limits.vt_min_fps
    P[SAFE_P_VT_MAX] = limits.vt_max_fps
    P[SAFE_P_THETA_ERR_MAX] = limits.theta_error_max_deg
    P[SAFE_P_SERVO_ERR] = limits.servo_error_deg
    P[SAFE_P_SERVO_SAT_S] = limits.servo_saturation_s
    P[SAFE_P_DT] = dt_s
    return P


@jit
def safety_check(theta_rad: float, phi_rad: float, vt_fps: float, theta_error_rad: float,
                 elevator_cmd_rad: float, elevator_rad: float, P: np.ndarray,
                 S: np.ndarray) -> int:
    """The first trip now as a code (rad, ft/s); advances the saturation timer ``S``.

    Parameters
    ----------
    theta_rad, phi_rad : float
        Host pitch and bank attitude, rad.
    vt_fps : float
        Host true airspeed, ft/s.
    theta_error_rad : float
        Following error theta_m - theta_a, rad.
    elevator_cmd_rad, elevator_rad : float
        Elevator servo command and position, rad.
    P, S : ndarray
        :func:`pack_safety`'s parameters; the state (``S[SAFE_S_SATURATED_S]``, s).

    Returns
    -------
    int
        SAFE_NONE (0, no trip) or the first trip: SAFE_SERVO, SAFE_PITCH, SAFE_BANK,
        SAFE_AIRSPEED, SAFE_FOLLOWING (:func:`safety_message` words it).
    """
    servo_err_deg = abs(elevator_cmd_rad - elevator_rad) * _RAD2DEG
    saturated = servo_err_deg > P[SAFE_P_SERVO_ERR]
    sat_s = S[SAFE_S_SATURATED_S] + P[SAFE_P_DT] if saturated else 0.0
    S[SAFE_S_SATURATED_S] = sat_s
    theta_deg = theta_rad * _RAD2DEG
    if sat_s > P[SAFE_P_SERVO_SAT_S] + 1e-9:
        return SAFE_SERVO
    if not P[SAFE_P_THETA_MIN] <= theta_deg <= P[SAFE_P_THETA_MAX]:
        return SAFE_PITCH
    if abs(phi_rad * _RAD2DEG) > P[SAFE_P_PHI_MAX]:
        return SAFE_BANK
    if not P[SAFE_P_VT_MIN] <= vt_fps <= P[SAFE_P_VT_MAX]:
        return SAFE_AIRSPEED
    if abs(theta_error_rad * _RAD2DEG) > P[SAFE_P_THETA_ERR_MAX]:
        return SAFE_FOLLOWING
    return SAFE_NONE


def safety_message(code: int, theta_rad: float, phi_rad: float, vt_fps: float,
                   theta_error_rad: float, elevator_cmd_rad: float, elevator_rad: float,
                   P: np.ndarray, S: np.ndarray) -> str:
    """The one-line reason for trip ``code`` (:func:`safety_check`'s inputs; ``S`` after it).

    Raises
    ------
    ValueError
        For SAFE_NONE or an unknown code (no trip, no message).
    """
    code = int(code)
    if code == SAFE_SERVO:
        servo_err_deg = abs(elevator_cmd_rad - elevator_rad) * RAD2DEG
        return (
            f"elevator servo saturated: command-position {servo_err_deg:.1f} deg "
            f"> {float(P[SAFE_P_SERVO_ERR]):g} deg for {float(S[SAFE_S_SATURATED_S]):.2f} s"
        )
    if code == SAFE_PITCH:
        theta_deg = theta_rad * RAD2DEG
        return (f"pitch {theta_deg:.1f} deg outside [{float(P[SAFE_P_THETA_MIN]):g}, "
                f"{float(P[SAFE_P_THETA_MAX]):g}]")
    if code == SAFE_BANK:
        return f"bank {phi_rad * RAD2DEG:.1f} deg beyond +/-{float(P[SAFE_P_PHI_MAX]):g}"
    if code == SAFE_AIRSPEED:
        return (f"airspeed {vt_fps:.1f} ft/s outside [{float(P[SAFE_P_VT_MIN]):.0f}, "
                f"{float(P[SAFE_P_VT_MAX]):.0f}]")
    if code == SAFE_FOLLOWING:
        return (f"following error {theta_error_rad * RAD2DEG:.2f} deg beyond "
                f"+/-{float(P[SAFE_P_THETA_ERR_MAX]):g}")
    raise ValueError(f"safety_message: code {code} is no trip")


class SafetyPilot:
    """Checks the trips every step; remembers nothing but the saturation timer.

    A thin wrapper of :func:`safety_check` (the one copy of the law, which the compiled
    loop calls too): it packs the limits and holds the timer.

    Parameters
    ----------
    limits : SafetyLimits
        With airspeed bounds filled in (:meth:`SafetyLimits.for_speed`).
    dt_s : float
        Step, s.
    """

    def __init__(self, limits: SafetyLimits, dt_s: float) -> None:
        if limits.vt_min_fps is None or limits.vt_max_fps is None:
            raise ValueError("SafetyPilot needs airspeed limits; use SafetyLimits.for_speed")
        self.limits = limits
        self.dt_s = dt_s
        self._P = pack_safety(limits, dt_s)
        self._S = np.zeros(SAFE_S_SIZE)

    @property
    def saturated_s(self) -> float:
        """How long the elevator servo has been failing to follow, s."""
        return float(self._S[SAFE_S_SATURATED_S])

    @saturated_s.setter
    def saturated_s(self, value: float) -> None:
        self._S[SAFE_S_SATURATED_S] = value

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the law's parameters and state, for the compiled loop."""
        return self._P.copy(), self._S.copy()

    def check(
        self,
        theta_rad: float,
        phi_rad: float,
        vt_fps: float,
        theta_error_rad: float,
        elevator_cmd_rad: float,
        elevator_rad: float,
    ) -> str | None:
        """The reason to disengage now, or None."""
        args = (float(theta_rad), float(phi_rad), float(vt_fps), float(theta_error_rad),
                float(elevator_cmd_rad), float(elevator_rad))
        code = safety_check(*args, self._P, self._S)
        return None if code == SAFE_NONE else safety_message(code, *args, self._P, self._S)
