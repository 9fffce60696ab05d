"""A run's trim, its engines' balanced throttle measured on a host of its own, cached.

A piston host's first trim at a condition is two JSBSim trims with an engine balance
between them (:meth:`vsim.host.engines.EngineBalance._balance_engines`: the throttle
moved by secant steps, each 4 s of engine settling at the host's step, until the
settled thrust is the trim's), then one more settling from the throttle found. A trim
there again (a reset) is one JSBSim trim and the last settling. On a fresh B26 at the
main job's approach the first took 0.13 s and a reset 0.02 s, and every ``vsim run``
made a fresh host.

So the run's host starts its balance from the throttle a fresh host of the same
aircraft, step, terrain and steady wind balanced at, trimmed at the same condition,
kept in ``<user cache>/balanced_throttles``
(:func:`vsim.host.trim_schedule.measured_on_own_host`), and its first trim is as a
reset's. The run's host trims so whether the throttle was measured or read, so a run's
bits depend on neither (tests/test_balanced_trim.py). A host a caller passes to
:func:`vsim.sim.runner.prepare` trims so too, as a fresh one would, unless it balanced
its engines at the condition itself (then it keeps its own throttle, as its resets do).
The host measurements made on fresh hosts that must trim as the run's host
does (the linearization: :mod:`vsim.host.lin_cache`) trim so too.
"""

from __future__ import annotations

import math
from typing import Any

from vsim.core.flight import FlightCondition, Trim
from vsim.host.jsbsim_host import Host
from vsim.host.trim_schedule import measured_on_own_host

#: The folder of the user cache the balanced throttles are kept in
FOLDER = "balanced_throttles"


def trim_balanced(host: Any, cond: FlightCondition) -> Trim:
    """``host.trim(cond)``, its engine balance started from the cached throttle.

    A host that balances no engines (a jet, a turboprop; the linear host, which is not a
    JSBSim one), or that balanced its own at ``cond`` before, trims as ever.

    Parameters
    ----------
    host : Host or LinearHost
        The run's host, its steady wind set (it is in the key) before the trim.
    cond : FlightCondition
        Where to trim it.

    Returns
    -------
    Trim
        The host's trim (``host.trim(cond)``'s).

    Raises
    ------
    TrimError
        As :meth:`vsim.host.trim.Trimming.trim`: from the measuring host's trim on a miss.
    """
    if isinstance(host, Host) and host.balances_engines \
            and host.balanced_throttle(cond) is None:
        host.start_balance_at(cond, balanced_throttle(host, cond))
    return host.trim(cond)


def balanced_throttle(host: Host, cond: FlightCondition) -> float:
    """The throttle at which a fresh host like ``host`` balances its engines at ``cond``.

    Measured once on a host of its own (0.2 s, said in the debug log only), then read;
    ``host`` is not touched. The steady wind is in the key and given to the measuring
    host as a precaution: the trim and the balance run in still air
    (:meth:`vsim.host.trim.Trimming.trim`), so it should not move the throttle.

    Parameters
    ----------
    host : Host
        A JSBSim host whose engines balance (its aircraft, step, terrain, wind).
    cond : FlightCondition
        The condition.

    Returns
    -------
    float
        The throttle, 0..1.
    """
    wind_fps = host.wind_ned_fps

    def measure(own: Host) -> float:
        own.set_wind(*wind_fps)
        own.trim(cond)
        found = own.balanced_throttle(cond)
        if found is None:  # a host that balances its engines keeps the throttle it found
            raise RuntimeError(f"{own.aircraft}: trimmed, but no balanced throttle kept")
        return found

    return measured_on_own_host(host, cond, FOLDER, ("balanced_throttle", wind_fps),
                                measure, float, _throttle_from_json, announce=False)


def _throttle_from_json(doc: Any) -> float:
    """A cached throttle; a file that holds anything but one in 0..1 raises (a miss)."""
    if isinstance(doc, bool) or not isinstance(doc, float | int):
        raise TypeError(f"not a throttle: {doc!r}")
    if not (math.isfinite(doc) and 0.0 <= doc <= 1.0):
        raise ValueError(f"throttle {doc!r} outside 0..1")
    return float(doc)
