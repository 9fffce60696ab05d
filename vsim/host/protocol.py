"""What the loop asks of a host airplane: the host slot, as a Protocol.

:class:`vsim.host.jsbsim_host.Host` (JSBSim) and :class:`vsim.host.linear_host.LinearHost`
(its linearization, for fast tests) fill it; docs/extending.md says how to add one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

from vsim.core.flight import FlightCondition, Trim


@runtime_checkable
class HostSlot(Protocol):
    """A host airplane the VSS flies.

    Attributes
    ----------
    aircraft : str
        Its name.
    dt_s : float
        Its integration step, s.
    mass_slug : float
        Its mass, slug (the analog computer's thrust acceleration).
    gear_height_ft : float
        Wheels below the CG on the ground, ft (the ILS task's touchdown height).
    """

    aircraft: str
    dt_s: float

    @property
    def mass_slug(self) -> float: ...

    @property
    def gear_height_ft(self) -> float: ...

    def trim(self, cond: FlightCondition) -> Trim:
        """Trim at the flight condition; later resets return here."""

    def reset(self) -> Any:
        """Back to the trim state."""

    def linearize(self) -> Any:
        """The linear model about the trim (a ``control.StateSpace``)."""

    def read(self) -> np.ndarray:
        """The measurements now, ``vsim.core.flight.MEASUREMENTS`` order and units."""

    def command(self, elevator_rad: float, aileron_rad: float, rudder_rad: float,
                throttle: float) -> None:
        """Servo commands (absolute, rad) and the throttle (0..1)."""

    def step(self) -> None:
        """Advance one ``dt_s``."""

    def inner_io(self) -> tuple[Callable[[], tuple[float, ...]],
                                Callable[[float, float, float], None], Callable[[], Any]]:
        """The inner loop's path: read theta, q, beta, p, r, phi; command the surfaces; step."""

    def set_wind(self, north_fps: float, east_fps: float, down_fps: float) -> None:
        """A steady wind, ft/s (from the north is negative north_fps)."""

    def set_turbulence(self, severity: Any, w20_fps: float, seed: int) -> None:
        """MIL-F-8785C turbulence of a severity, or off."""

    @property
    def gusty(self) -> bool:
        """Whether the air moves other than steadily (then :meth:`gust` is logged)."""

    def gust(self) -> tuple[float, float, float]:
        """The gust felt now: side gust ft/s, roll and yaw gust rates rad/s (air-relative)."""
