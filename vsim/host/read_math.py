"""What a host's read makes of JSBSim's raw values: written once, as plain Python that
numba compiles too.

:meth:`vsim.host.jsbsim_host.Host.read` and :meth:`vsim.host.atmosphere.Atmosphere.gust`
call these functions as they are; the compiled loop's reads (:mod:`vsim.host.native`)
call the same functions compiled (``njit`` of each), so both paths make the same sums in
the same order and give the same bits (tests/test_native_step.py). Nothing here imports
numba. Only what both languages run alike is used: ``math.cos``, ``math.sin``,
``math.copysign``, ``abs`` and ``%`` of non-negative floats (``fmod`` in both).
"""

from __future__ import annotations

import math

from vsim.core.units import G_FPS2

_TWO_PI = 2.0 * math.pi


def ieee_remainder(x: float, y: float) -> float:
    """``math.remainder(x, y)`` (which numba lacks): ``x - n y`` for the integer ``n``
    nearest ``x / y``, the even one on a tie; exact (an IEEE remainder is always
    representable), so the same bits as ``math.remainder`` for finite ``x`` and
    ``y != 0``; a NaN for an infinite ``x`` (``math.remainder`` raises)."""
    ax, ay = abs(x), abs(y)
    m = ax % ay  # non-negative operands: fmod, exact
    c = ay - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:  # a tie: the even multiple
        r = m - 2.0 * ((0.5 * (ax - m)) % ay)
    return math.copysign(1.0, x) * r


def heading_rad(psi_rad: float, psi_ref_rad: float) -> float:
    """The heading within half a turn of the trim's, rad (no jump at 0/360 deg)."""
    return psi_ref_rad + ieee_remainder(psi_rad - psi_ref_rad, _TWO_PI)


def load_factor_change_g(fz_lbf: float, mass_slug: float, n_z_trim_g: float) -> float:
    """Normal load factor less the trim's, g, from the body z force (up positive)."""
    return -fz_lbf / (mass_slug * G_FPS2) - n_z_trim_g


def north_ft(lat_rad: float, lat0_rad: float, radius_ft: float) -> float:
    """Distance north of the trim's place, ft."""
    return (lat_rad - lat0_rad) * radius_ft


def east_ft(lon_rad: float, lon0_rad: float, radius_ft: float, cos_lat0: float) -> float:
    """Distance east of the trim's place, ft (the longitude's change within half a turn)."""
    return ieee_remainder(lon_rad - lon0_rad, _TWO_PI) * radius_ft * cos_lat0


def clipped_throttle(throttle: float) -> float:
    """The throttle written to the engines, 0..1."""
    return 1.0 if throttle > 1.0 else (0.0 if throttle < 0.0 else throttle)


def side_gust(tn: float, te: float, td: float, wn: float, we: float, wd: float,
              p_turb: float, r_turb: float, phi: float, theta: float, psi: float
              ) -> tuple[float, float, float]:
    """The side gust and the turbulence rates as the aerodynamics feel them.

    Parameters
    ----------
    tn, te, td : float
        JSBSim's total wind, north, east and down, ft/s.
    wn, we, wd : float
        The steady wind, ft/s.
    p_turb, r_turb : float
        JSBSim's turbulence roll and yaw rates, rad/s.
    phi, theta, psi : float
        The attitude, rad.

    Returns
    -------
    (v_g_fps, p_g_rad_s, r_g_rad_s)
        As :meth:`vsim.host.atmosphere.Atmosphere.gust` gives them.
    """
    # the body y row of the NED-to-body direction cosines (3-2-1), in scalars: a 3x3
    # array there cost the ILS loop a fifth of its speed
    cf, sf = math.cos(phi), math.sin(phi)
    st_ = math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    w_y = ((sf * st_ * cp - cf * sp) * (tn - wn) + (sf * st_ * sp + cf * cp) * (te - we)
           + sf * math.cos(theta) * (td - wd))
    return -w_y, -p_turb, -r_turb
