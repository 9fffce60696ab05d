"""A JSBSim host's aileron and rudder servos, as the lateral laws are designed for them.

A native host (``models/aircraft``) states its servos in its aircraft file: each
surface's ``<actuator>`` has a ``<lag>`` (rad/s) and a ``<rate_limit>`` (rad/s). A stock
JSBSim airplane has none: its surfaces follow their commands at once. The travel is
the host's own, probed at load (:attr:`vsim.host.jsbsim_host.Host.surface_limits_rad`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

from vsim.host.model import find_aircraft
from vsim.host.protocol import LateralServos

#: A native host's aileron and rudder actuators (JSBSim properties), in that order.
_SERVOS = ("fcs/aileron-pos-rad", "fcs/rudder-pos-rad")

#: Host steps a JSBSim host's servo command waits beyond a zero-order hold, measured
#: on the B26 (tests/test_feedback.py): JSBSim's ``Run`` calls ``Propagate`` before the
#: FCS and the aerodynamics, so the surface a command moves at step k enters the rates'
#: (Euler) integration at step k + 1, where the exact hold the target model is stepped
#: with (vsim.targets.lateral_reference) responds at step k.
JSBSIM_INPUT_DELAY_STEPS = 1


def jsbsim_lateral_servos(aircraft: str, native: bool,
                          surface_limits_rad: dict[str, tuple[float, float]]
                          ) -> LateralServos:
    """A JSBSim host's :class:`LateralServos`.

    Parameters
    ----------
    aircraft : str
        The model's name (its aircraft file is read when ``native``).
    native : bool
        Whether the model is one of vsim's own (its actuators state lags and rates).
    surface_limits_rad : dict
        The host's probed travel, ``name -> (min, max)`` rad; the smaller stop of each
        surface is its limit.
    """
    limit = tuple(min(abs(v) for v in surface_limits_rad[s]) for s in ("aileron", "rudder"))
    lag, rate = (0.0, 0.0), (math.inf, math.inf)
    if native:
        acts = _actuators(aircraft)
        bandwidths = [_constant(acts.get(name), "lag") for name in _SERVOS]  # rad/s
        rates = [_constant(acts.get(name), "rate_limit") for name in _SERVOS]
        lag = tuple(1.0 / b if b > 0.0 else 0.0 for b in bandwidths)
        rate = tuple(r if r > 0.0 else math.inf for r in rates)
    return LateralServos(limit_rad=limit, lag_s=lag, rate_limit_rad_s=rate,
                         input_delay_steps=JSBSIM_INPUT_DELAY_STEPS)


def _actuators(aircraft: str) -> dict[str, Any]:
    """A native host's aileron and rudder ``<actuator>`` elements, by name (may be empty)."""
    folder, _ = find_aircraft(aircraft)
    path = folder / aircraft / f"{aircraft}.xml"
    if not path.is_file():
        return {}
    root = ET.parse(path).getroot()
    return {act.get("name", ""): act for act in root.iter("actuator")
            if act.get("name", "") in _SERVOS}


def _constant(act: Any, tag: str) -> float:
    """An actuator's ``<tag>`` as one number; 0 when it has none, or when it is not one
    constant (a property, a function, a sense-dependent pair): nothing to design for."""
    text = act.findtext(tag) if act is not None else None
    try:
        return float(text) if text is not None else 0.0
    except ValueError:
        return 0.0
