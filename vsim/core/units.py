"""The one conversion layer: constants for the units vsim mixes.

Names say what they convert: ``value_deg * DEG2RAD`` is in radians.
"""

from __future__ import annotations

import math

DEG2RAD = math.pi / 180.0
RAD2DEG = 180.0 / math.pi
G_FPS2 = 32.174  # standard gravity, ft/s^2 (JSBSim's value)
G_SEED_FPS2 = 32.2  # gravity as seeds 001 and 003 use it, ft/s^2
KT2FPS = 6076.11549 / 3600.0  # knots to ft/s
FPS2KT = 1.0 / KT2FPS
FT2M = 0.3048
M2FT = 1.0 / FT2M
LBF2N = 4.4482216152605
KGF2N = 9.80665
SLUG2KG = 14.59390294

#: Every unit suffix of vsim's names (docs/conventions.md, "Units"): the suffix, the unit
#: as a report or a Viewer axis prints it, and the same as UDUNITS-style text for the tools
#: that read the history (pandas attrs, xarray, Parquet: ``lbf`` for a force, ``dot`` for
#: the ILS needle's unit). Longest first, so ``_deg_s`` is deg/s, not seconds.
SUFFIX_UNITS: tuple[tuple[str, str, str], ...] = tuple(sorted((
    ("_deg_per_deg_s", "deg/(deg/s)", "deg/(deg/s)"), ("_deg_per_deg", "deg/deg", "deg/deg"),
    ("_deg_per_in", "deg/in", "deg/in"), ("_in_per_rad", "in/rad", "in/rad"),
    ("_deg_per_rad", "deg/rad", "deg/rad"), ("_lb_per_g", "lb/g", "lbf/g"),
    ("_in_per_g", "in/g", "in/g"), ("_lb_per_in", "lb/in", "lbf/in"),
    ("_slug_ft3", "slug/ft^3", "slug/ft^3"), ("_deg_s", "deg/s", "deg/s"),
    ("_in_s", "in/s", "in/s"), ("_rad_s", "rad/s", "rad/s"), ("_per_s", "1/s", "1/s"),
    ("_ft_s", "ft/s", "ft/s"), ("_fps2", "ft/s^2", "ft/s^2"), ("_deg", "deg", "deg"),
    ("_rad", "rad", "rad"), ("_fps", "ft/s", "ft/s"), ("_ft", "ft", "ft"), ("_in", "in", "in"),
    ("_m", "m", "m"), ("_lbf", "lbf", "lbf"), ("_lb", "lb", "lbf"), ("_kgf", "kgf", "kgf"),
    ("_slug", "slug", "slug"), ("_psf", "lb/ft^2", "lbf/ft^2"), ("_dots", "dots", "dot"),
    ("_kt", "kt", "kt"), ("_cps", "c/s", "cycle/s"), ("_hz", "Hz", "Hz"), ("_db", "dB", "dB"),
    ("_ms", "ms", "ms"), ("_g", "g", "g"), ("_s", "s", "s"), ("_s2", "s^-2", "s^-2"),
    ("_pct", "%", "%"),
), key=lambda row: -len(row[0])))


def _suffix(quantity: str) -> tuple[str, str, str] | None:
    """The row of :data:`SUFFIX_UNITS` that ``quantity`` ends with (a whole word of it)."""
    for row in SUFFIX_UNITS:
        if quantity.endswith(row[0]) and len(quantity) > len(row[0]):
            return row
    return None


def split_unit(name: str) -> tuple[str, str]:
    """``("elevator_cmd", "deg")`` from ``elevator_cmd_deg``; ``(name, "")`` without a unit.

    The unit is as a report prints it (:data:`SUFFIX_UNITS`' second column).
    """
    row = _suffix(name)
    return (name, "") if row is None else (name[: -len(row[0])], row[1])


def unit_of(name: str) -> str:
    """The unit a signal's name carries, as UDUNITS-style text; "" if it says none.

    Parameters
    ----------
    name : str
        ``group/quantity_unit`` (``host/q_deg_s``) or a bare quantity (``t_s``).

    Returns
    -------
    str
        ``"deg/s"``, ``"ft/s"``, ``"lbf"``, ...; ``""`` for a flag, a gain or a
        fraction whose name has no unit suffix (``vss/engaged``, ``pilot/throttle``).
    """
    row = _suffix(name.rsplit("/", 1)[-1])
    return "" if row is None else row[2]
