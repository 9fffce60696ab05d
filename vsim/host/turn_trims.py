"""The host's steady-turn elevator, measured by JSBSim's own turn trim.

The pitch law's turn feedforward (vsim.vss.following.turn_gains) solves the host's
wings-level linearization for the elevator of a turn at constant theta. The turn is not
small: at 45 deg of bank on the B-26 the linearized steady gains ask 1.3 deg more trailing
edge up elevator than the host holds, and the pitch integral has to wind it out through
the roll-in (issue 22, docs/longitudinal_vss.md). What the host needs is in its own
equations: JSBSim's turn trim (mode 5, a coordinated turn at a given bank, the ball
centred) gives the elevator of the steady turn with every nonlinearity the model has
(lift curve, propeller gyroscopics, the turn's sideslip). Trimmed over a grid of banks
and airspeeds about the run's condition, :class:`TurnTrimTable` is that elevator less
the wings-level trim at the condition: the turn's share and the speed's together
(B-26, 206 ft/s approach: -0.07 deg at 15 deg of bank, -1.31 at 30, -4.13 at 45;
the wings-level trim at 216 ft/s is +0.74 deg from 206's), interpolated bilinearly.

The grid is measured on a host of its own and cached
(:func:`vsim.host.trim_schedule.measured_on_own_host`): the run's host is never trimmed
in a bank, so its own trim and every later step stay what they were.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from vsim.core.errors import TrimError, VsimError
from vsim.host.trim_schedule import measured_on_own_host

#: Banks of the grid, deg (right wing down positive): both turn directions, since the
#: B-26's propellers all turn one way and a right turn's gyroscopic moment is nose up
PHI_GRID_DEG = tuple(float(d) for d in range(-50, 51, 5))
#: Airspeeds of the grid, fractions of the condition's (the 45 deg turn at constant theta
#: and throttle gains about 5 %); uniform, as the law's lookup assumes
VT_FRACTIONS = (0.92, 1.0, 1.08, 1.16)


@dataclass(frozen=True)
class TurnTrimTable:
    """Steady-turn elevator over bank and airspeed, less the wings-level trim at engage.

    Parameters
    ----------
    phi_deg : ndarray, shape (n_phi,)
        Banks of the columns, uniform and ascending, deg.
    vt_fps : ndarray, shape (n_vt,)
        Equivalent airspeeds of the rows (true airspeed times the square root of the
        density ratio at the condition's altitude), uniform and ascending, ft/s.
    elevator_rad : ndarray, shape (n_vt, n_phi)
        The turn trim's elevator less the condition's wings-level trim elevator, rad
        (docs/conventions.md signs: negative is trailing edge up).
    """

    phi_deg: np.ndarray
    vt_fps: np.ndarray
    elevator_rad: np.ndarray

    def as_json_dict(self) -> dict[str, Any]:
        """The grid as exact lists (JSON writes a float's shortest repr)."""
        return {"phi_deg": self.phi_deg.tolist(), "vt_fps": self.vt_fps.tolist(),
                "elevator_rad": self.elevator_rad.tolist()}

    @classmethod
    def from_json_dict(cls, doc: dict[str, Any]) -> TurnTrimTable:
        """The table back from :meth:`as_json_dict`'s dict."""
        return cls(*(np.asarray(doc[k], dtype=float)
                     for k in ("phi_deg", "vt_fps", "elevator_rad")))


def turn_trim_table(host: Any, cond: Any, phi_grid_deg: tuple[float, ...] = PHI_GRID_DEG,
                    vt_fractions: tuple[float, ...] = VT_FRACTIONS) -> TurnTrimTable:
    """Trim ``host`` in turns over a grid about ``cond`` and keep the elevator.

    Each point is JSBSim's turn trim (``host.trim(cond, phi_deg)``) at the condition's
    altitude, flight path, flaps and gear, at ``cond.vt_fps * f`` and bank ``phi``; the
    throttle is the trim's (the steady turn's elevator moves 0.02 deg per 0.1 of
    throttle on the B-26, so the run's fixed throttle is not tabulated). A bank that does
    not trim at a speed (the lift runs out near 50 deg at 184 ft/s) holds the elevator
    of the steepest one that did on its side: the table is then low, not wrong in sign.
    ``host`` is left trimmed in a bank: measure on a host of its own.

    Raises
    ------
    VsimError
        When a speed of the grid does not trim wings level.
    """
    phis = np.asarray(phi_grid_deg, float)
    i0 = int(np.argmin(np.abs(phis)))
    if phis[i0] != 0.0:
        raise VsimError(f"turn trims: the bank grid {phi_grid_deg} has no 0")
    ref = None
    rows = []
    for f in vt_fractions:
        at = replace(cond, vt_fps=cond.vt_fps * f)
        row = np.full(phis.size, math.nan)
        for j in [i0, *range(i0 + 1, phis.size), *range(i0 - 1, -1, -1)]:
            try:
                row[j] = host.trim(at, float(phis[j])).elevator_rad
            except TrimError as exc:
                if j == i0:
                    raise VsimError(f"turn trims: {exc}") from None
                row[j] = row[j - 1] if j > i0 else row[j + 1]  # hold the steepest trim
        if f == 1.0:
            ref = row[i0]
        rows.append(row)
    if ref is None:
        raise VsimError(f"turn trims: the airspeed grid {vt_fractions} has no 1.0")
    root_sigma = math.sqrt((1.0 - 6.87559e-6 * cond.h_ft) ** 4.25588)  # ISA, as the law's
    vts = np.array([cond.vt_fps * f * root_sigma for f in vt_fractions])
    return TurnTrimTable(phis, vts, np.array(rows) - ref)


def run_turn_trims(host: Any, cond: Any) -> TurnTrimTable:
    """The table a run's turn feedforward uses, measured on a host of its own, cached.

    84 JSBSim turn trims (about 20 s on the B-26) the first time for a host and
    condition, then read from ``<user cache>/turn_trims``.

    Parameters
    ----------
    host : Host
        The run's JSBSim host (only its aircraft, step and terrain are used).
    cond : FlightCondition
        The run's condition.
    """
    return measured_on_own_host(
        host, cond, "turn_trims", ("turn_trims", PHI_GRID_DEG, VT_FRACTIONS),
        lambda own: turn_trim_table(own, cond), TurnTrimTable.as_json_dict,
        TurnTrimTable.from_json_dict)
