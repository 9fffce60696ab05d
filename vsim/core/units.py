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
