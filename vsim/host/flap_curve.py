"""The direct-lift flap's lift curve at a run's condition, measured on a host of its own.

B26-DLC's flap lift is a quadratic of its deflection in the aircraft file (from the
B26's flap tables: CL 1.127 d - 0.766 d^2, docs/host.md), so an inverse built on the
linearization's slope is wrong by the curvature at large deflections (13 % at 11 deg).
:func:`run_flap_curve` measures the flap's increments of V-dot, alpha-dot and q-dot over
its travel the way the linearization measures their slopes
(:meth:`vsim.host.linearize.Linearization.flap_curve`), on a fresh host trimmed at the
same condition and cached as the lift limit is (:mod:`vsim.host.lift_limit`): the run's
own host is never touched, so a run gives the same bits whether it was measured or read.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vsim.host.trim_schedule import measured_on_own_host

#: Points of the curve over the flap's travel (1 deg apart on B26-DLC's +/-20 deg)
N_POINTS = 41


@dataclass(frozen=True)
class FlapCurve:
    """The flap's own increments at its deflections, about its rigging.

    Attributes
    ----------
    deflection_rad : ndarray, shape (n,)
        Flap positions, rad, ascending, the rigging (0) among them.
    increments : ndarray, shape (n, 3)
        V-dot (ft/s^2), alpha-dot (rad/s), q-dot (rad/s^2) there, less the rigging's.
    """

    deflection_rad: np.ndarray
    increments: np.ndarray


def run_flap_curve(host: Any, cond: Any, travel_rad: tuple[float, float]) -> FlapCurve:
    """The flap curve of ``host``'s airplane trimmed at ``cond``, not touching ``host``.

    Parameters
    ----------
    host : Host
        The run's JSBSim host with a direct-lift flap (its aircraft, step and terrain).
    cond : FlightCondition
        The run's condition.
    travel_rad : (float, float)
        The flap's travel about its rigging, rad (``force_servos["dlc"].travel_rad``).
    """
    lo, hi = (float(v) for v in travel_rad)
    grid = np.unique(np.concatenate([np.linspace(lo, hi, N_POINTS), [0.0]]))

    def measure(own: Any) -> FlapCurve:
        own.trim(cond)
        return FlapCurve(grid, own.flap_curve(grid))

    def to_json(c: FlapCurve) -> dict[str, Any]:
        return {"deflection_rad": c.deflection_rad.tolist(), "increments": c.increments.tolist()}

    def from_json(doc: dict[str, Any]) -> FlapCurve:
        return FlapCurve(np.asarray(doc["deflection_rad"], float),
                         np.asarray(doc["increments"], float).reshape(-1, 3))

    return measured_on_own_host(host, cond, "flap_curves", ("flap", lo, hi, N_POINTS),
                                measure, to_json, from_json)
