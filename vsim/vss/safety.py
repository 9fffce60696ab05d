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

from vsim.core.errors import ConfigError, table_number
from vsim.core.units import RAD2DEG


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


class SafetyPilot:
    """Checks the trips every step; remembers nothing but the saturation timer.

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
        self.saturated_s = 0.0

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
        lim = self.limits
        servo_err_deg = abs(elevator_cmd_rad - elevator_rad) * RAD2DEG
        saturated = servo_err_deg > lim.servo_error_deg
        self.saturated_s = self.saturated_s + self.dt_s if saturated else 0.0
        theta_deg = theta_rad * RAD2DEG
        if self.saturated_s > lim.servo_saturation_s + 1e-9:
            return (
                f"elevator servo saturated: command-position {servo_err_deg:.1f} deg "
                f"> {lim.servo_error_deg:g} deg for {self.saturated_s:.2f} s"
            )
        if not lim.theta_min_deg <= theta_deg <= lim.theta_max_deg:
            return (
                f"pitch {theta_deg:.1f} deg outside [{lim.theta_min_deg:g}, {lim.theta_max_deg:g}]"
            )
        if abs(phi_rad * RAD2DEG) > lim.phi_max_deg:
            return f"bank {phi_rad * RAD2DEG:.1f} deg beyond +/-{lim.phi_max_deg:g}"
        if not lim.vt_min_fps <= vt_fps <= lim.vt_max_fps:
            return (
                f"airspeed {vt_fps:.1f} ft/s outside [{lim.vt_min_fps:.0f}, {lim.vt_max_fps:.0f}]"
            )
        if abs(theta_error_rad * RAD2DEG) > lim.theta_error_max_deg:
            return (
                f"following error {theta_error_rad * RAD2DEG:.2f} deg beyond "
                f"+/-{lim.theta_error_max_deg:g}"
            )
        return None
