"""The scripted wing-leveler: the wheel a pilot adds to hold the wings (or a bank).

CAL's pilots flew the longitudinal records with the wings held level by hand (seed
001, Section 2: the lateral VSS off, the pilot on the wheel); a scripted run has no
pilot on the wheel, so without this the host's spiral mode takes it into a bank
(about -17.6 deg by 60 s of ``long_fig11.toml`` on the B-26) and the pitch following
is judged in a turn. The leveler adds to the script's wheel::

    wheel_deg += clip(-K_phi (phi - phi_hold) - K_p p, -limit, +limit)

on the pilot's path (what the lateral law sees as the wheel, and what is logged as
``pilot/wheel_deg``), every outer frame. Signs per docs/conventions.md: right wheel
rolls right, so a right bank (phi > 0) needs left (negative) wheel.

The gains are a pilot's, not a design: 1 deg of wheel per deg of bank error and 0.5 deg
of wheel per deg/s of roll rate, limited to 15 deg of wheel (a quarter of the wheel's
travel). On the B-26 through the direct lateral law (1/3 deg aileron per deg of wheel)
this holds the bank within 0.1 deg of ``phi_hold`` after a roll-in, and rolls into a 45
deg bank from wings level in about 6 s (``tests/test_wing_leveler.py``).
"""

from __future__ import annotations

import numpy as np

from vsim.core.compiled import jit
from vsim.core.units import RAD2DEG

#: wheel per bank error, deg/deg
K_PHI_DEG_PER_DEG = 1.0
#: wheel per roll rate, deg/(deg/s)
K_P_DEG_PER_DEG_S = 0.5
#: the largest gain a scenario may give either term (``[lat] leveler_k_*``)
LEVELER_GAIN_MAX = 5.0
#: the leveler's wheel authority, deg (the wheel's travel is +/-60 deg)
WHEEL_LIMIT_DEG = 15.0

# The leveler's parameters P (float64[LEVEL_SIZE])
LEVEL_ON = 0  # 1.0: the leveler flies; 0.0: it adds nothing
LEVEL_K_PHI = 1  # deg wheel / deg bank
LEVEL_K_P = 2  # deg wheel / (deg/s) roll rate
LEVEL_LIMIT_DEG = 3  # |wheel| it may add, deg
LEVEL_PHI_HOLD_DEG = 4  # the bank it holds, deg (right wing down positive)
LEVEL_SIZE = 5


def pack_leveler(on: bool, phi_hold_deg: float = 0.0,
                 k_phi_deg_per_deg: float = K_PHI_DEG_PER_DEG,
                 k_p_deg_per_deg_s: float = K_P_DEG_PER_DEG_S) -> np.ndarray:
    """The leveler's parameters: on or off, holding ``phi_hold_deg`` (deg), its gains.

    Parameters
    ----------
    on : bool
        Whether it flies.
    phi_hold_deg : float
        The bank it holds, deg.
    k_phi_deg_per_deg, k_p_deg_per_deg_s : float
        Wheel per bank error (deg/deg) and per roll rate (deg/(deg/s)); a loose hold
        (``[lat] leveler_k_phi_deg_per_deg``) leaves a wheel sweep's band alone.
    """
    P = np.zeros(LEVEL_SIZE)
    P[LEVEL_ON] = 1.0 if on else 0.0
    P[LEVEL_K_PHI] = float(k_phi_deg_per_deg)
    P[LEVEL_K_P] = float(k_p_deg_per_deg_s)
    P[LEVEL_LIMIT_DEG] = WHEEL_LIMIT_DEG
    P[LEVEL_PHI_HOLD_DEG] = float(phi_hold_deg)
    return P


@jit
def leveler_wheel_deg(phi_rad: float, p_rad_s: float, P: np.ndarray) -> float:
    """The wheel the leveler adds now, deg (right positive; 0 when it is off).

    Parameters
    ----------
    phi_rad : float
        The host's bank angle, rad (right wing down positive).
    p_rad_s : float
        The host's body roll rate, rad/s (right roll positive).
    P : ndarray
        :func:`pack_leveler`'s parameters.
    """
    if P[LEVEL_ON] == 0.0:
        return 0.0
    err_deg = phi_rad * RAD2DEG - P[LEVEL_PHI_HOLD_DEG]
    wheel = -P[LEVEL_K_PHI] * err_deg - P[LEVEL_K_P] * p_rad_s * RAD2DEG
    lim = P[LEVEL_LIMIT_DEG]
    return min(max(wheel, -lim), lim)
