"""The direct lateral law: wheel to aileron, pedals to rudder, about the host's trim.

No feedback: what the B-26 flies with the lateral VSS off. Right wheel must roll
right and a positive aileron rolls left (docs/conventions.md), so the aileron is
the negated wheel; right pedal forward must yaw nose right and a positive rudder
yaws nose left, so the rudder is the negated pedal.
"""

from __future__ import annotations

from typing import Any

from vsim.core.compiled import jit
from vsim.core.units import DEG2RAD

#: deg aileron per deg wheel: full wheel (60 deg) -> 20 deg.
WHEEL_TO_AILERON = 20.0 / 60.0
#: deg rudder per inch of pedal: full pedal (3.5 in) -> 20 deg.
PEDAL_TO_RUDDER_DEG_PER_IN = 20.0 / 3.5


@jit
def direct_commands(wheel_deg: float, pedal_in: float, aileron_trim_rad: float,
                    rudder_trim_rad: float) -> tuple[float, float]:
    """Aileron and rudder commands (absolute, rad) for the wheel (deg) and pedals (in)."""
    ail = aileron_trim_rad - WHEEL_TO_AILERON * wheel_deg * DEG2RAD
    rud = rudder_trim_rad - PEDAL_TO_RUDDER_DEG_PER_IN * pedal_in * DEG2RAD
    return ail, rud


class DirectLateralLaw:
    """:func:`direct_commands` in the lateral-law slot (the loop flies it compiled).

    Parameters
    ----------
    trim : vsim.core.flight.Trim
        The host's trim (``aileron_rad``, ``rudder_rad``).
    """

    def __init__(self, trim: Any) -> None:
        self.aileron_trim_rad = float(trim.aileron_rad)
        self.rudder_trim_rad = float(trim.rudder_rad)
        self.signals: dict[str, float] = {}
        self._cmd = (self.aileron_trim_rad, self.rudder_trim_rad)

    def frame(self, inc: Any, n_steps: int) -> None:
        """Hold the commands for the frame's inceptors (``wheel_deg``, ``pedal_in``)."""
        self._cmd = direct_commands(float(inc.wheel_deg), float(inc.pedal_in),
                                    self.aileron_trim_rad, self.rudder_trim_rad)

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]:
        """The frame's commands, at every host step of it."""
        return self._cmd
