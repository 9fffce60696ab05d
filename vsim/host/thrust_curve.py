"""The engines' thrust against the throttle at a run's condition, on a host of its own.

The explicit feedforward's throttle is the linearization's slope at the trim (B26-DLC at
206 ft/s: 12,264 lbf per unit throttle), while the B26's settled thrust is far from a
line: its slope at throttle 0.3 is 42 % of the trim's and the idle stop gives only -3,490
lbf about the trim's 1,678 (the propellers windmilling), not the line's -7,050.
:func:`run_thrust_curve` measures that curve with the airframe pinned at the trim
(:meth:`vsim.host.engines.EngineBalance.thrust_curve`), on a fresh host trimmed at the
same condition and cached as the flap's curve is (:mod:`vsim.host.flap_curve`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vsim.host.trim_schedule import measured_on_own_host

#: Throttle points from idle to full (0.05 apart), the trim and +/-0.02 about it added
N_POINTS = 21
#: The half-width about the trim over which the curve's local slope is taken, throttle
SLOPE_HALF_WIDTH = 0.02


@dataclass(frozen=True)
class ThrustCurve:
    """The engines' settled thrust at throttle settings, the airframe at its trim.

    Attributes
    ----------
    throttle : ndarray, shape (n,)
        Throttle settings, ascending, 0..1, the trim's among them.
    thrust_lbf : ndarray, shape (n,)
        Total thrust there, lbf.
    throttle_trim : float
        The trim's throttle.
    """

    throttle: np.ndarray
    thrust_lbf: np.ndarray
    throttle_trim: float


def run_thrust_curve(host: Any, cond: Any, throttle_trim: float) -> ThrustCurve:
    """The thrust curve of ``host``'s airplane trimmed at ``cond``, not touching ``host``.

    Parameters
    ----------
    host : Host
        The run's JSBSim host (its aircraft, step and terrain).
    cond : FlightCondition
        The run's condition.
    throttle_trim : float
        The run's trim throttle, 0..1.
    """
    th0 = float(throttle_trim)
    around = [th0 - SLOPE_HALF_WIDTH, th0, th0 + SLOPE_HALF_WIDTH]
    grid = np.unique(np.clip(np.concatenate([np.linspace(0.0, 1.0, N_POINTS), around]),
                             0.0, 1.0))

    def measure(own: Any) -> ThrustCurve:
        own.trim(cond)
        return ThrustCurve(grid, own.thrust_curve(grid), th0)

    def to_json(c: ThrustCurve) -> dict[str, Any]:
        return {"throttle": c.throttle.tolist(), "thrust_lbf": c.thrust_lbf.tolist(),
                "throttle_trim": c.throttle_trim}

    def from_json(doc: dict[str, Any]) -> ThrustCurve:
        return ThrustCurve(np.asarray(doc["throttle"], float),
                           np.asarray(doc["thrust_lbf"], float), float(doc["throttle_trim"]))

    return measured_on_own_host(host, cond, "thrust_curves", ("thrust", N_POINTS, th0),
                                measure, to_json, from_json)
