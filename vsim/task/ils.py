"""Runway and ILS geometry: glide slope, localizer, outer marker, decision height.

Frames
------
World positions are ``north_ft``, ``east_ft`` (flat earth) and height ``h_ft``
above sea level. The *runway frame* has its origin at the landing threshold on
the centreline: ``x_ft`` is the distance to go to the threshold along the
extended centreline (positive on the approach side, before the threshold) and
``y_ft`` the lateral offset, positive right of the centreline as seen by a
pilot landing.

Deviation signs (what the needles say)
--------------------------------------
- ``gs_dev`` positive: aircraft ABOVE the glide path (needle low, fly down).
- ``loc_dev`` positive: aircraft RIGHT of the course (needle left, fly left).

Standard sensitivities (the FAA/ICAO convention vsim uses)
----------------------------------------------------------
- Glide path 3 deg. FAA AIM 1-1-9: the glide-slope beam is 1.4 deg thick,
  0.7 deg above and below the path; that is full-scale deflection. ICAO Annex
  10 Vol. I 3.1.5.6: nominal sensitivity DDM 0.0875 at 0.12 theta (0.36 deg
  at 3 deg), and full scale is DDM 0.175, i.e. 0.72 deg. With the two-dot
  deviation scale of the ILS indicator (full scale, 150 uA = DDM 0.175, at
  the second dot; one dot 75 uA), one glide-slope dot is 0.35 deg.
- Localizer. FAA AIM 1-1-9: course width 3-6 deg, tailored to 700 ft at the
  threshold (full scale each side 350 ft there). ICAO Annex 10 3.1.3.7:
  half-course sector DDM 0.155 (150 uA, full scale = two dots). The
  antenna stands beyond the stop end, so full scale each side is
  atan(350 ft / antenna distance) clipped to 1.5..3 deg; one dot is half of it.
- Glide-slope antenna abeam the glide-path intercept point 750-1250 ft past
  the threshold (AIM 1-1-9); 1050 ft gives a 55 ft threshold crossing
  height (AIM: 55 ft +/- 5 ft).
- Outer marker 4-7 NM from the threshold (AIM 1-1-9); vsim's default 4.5 NM
  puts the glide path there at about 1490 ft, the "about 1,400 ft" of the
  AIM and the host's default trim height of 1500 ft.
- Decision height 200 ft above the threshold (Category I; seed 001,
  Section 4: "ILS approach to 200 feet breakout").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vsim.core.errors import ConfigError

NM2FT = 6076.11549


@dataclass(frozen=True)
class IlsGeometry:
    """One runway with its ILS.

    Parameters
    ----------
    runway_heading_deg : float
        Landing direction, deg true (0 north, 90 east).
    threshold_north_ft, threshold_east_ft : float
        Threshold position in the world frame, ft.
    runway_elevation_ft : float
        Threshold elevation above sea level, ft.
    runway_length_ft : float
        Threshold to stop end, ft.
    loc_beyond_end_ft : float
        Localizer antenna distance past the stop end, ft.
    loc_width_at_threshold_ft : float
        Full course width at the threshold (fly-left to fly-right full
        scale), ft. FAA: 700 ft.
    gs_angle_deg : float
        Glide-path angle, deg.
    gpip_ft : float
        Glide-path intercept point (glide-slope antenna abeam) past the
        threshold, ft.
    gs_full_scale_deg : float
        Angular deviation from the path at full-scale deflection, deg (0.7).
    full_scale_dots : float
        Dots at full-scale deflection (2, the ILS indicator's scale).
    om_distance_ft : float
        Outer marker distance before the threshold, ft.
    decision_height_ft : float
        Decision height above the threshold, ft.
    """

    runway_heading_deg: float = 0.0
    threshold_north_ft: float = 0.0
    threshold_east_ft: float = 0.0
    runway_elevation_ft: float = 0.0
    runway_length_ft: float = 10000.0
    loc_beyond_end_ft: float = 1000.0
    loc_width_at_threshold_ft: float = 700.0
    gs_angle_deg: float = 3.0
    gpip_ft: float = 1050.0
    gs_full_scale_deg: float = 0.7
    full_scale_dots: float = 2.0
    om_distance_ft: float = 4.5 * NM2FT
    decision_height_ft: float = 200.0

    def __post_init__(self) -> None:
        checks = {
            "runway_length_ft": (self.runway_length_ft, 1000.0, 20000.0),
            "loc_beyond_end_ft": (self.loc_beyond_end_ft, 0.0, 5000.0),
            "loc_width_at_threshold_ft": (self.loc_width_at_threshold_ft, 100.0, 2000.0),
            "gs_angle_deg": (self.gs_angle_deg, 2.0, 6.0),
            "gpip_ft": (self.gpip_ft, 0.0, 3000.0),
            "gs_full_scale_deg": (self.gs_full_scale_deg, 0.1, 2.0),
            "full_scale_dots": (self.full_scale_dots, 1.0, 5.0),
            "om_distance_ft": (self.om_distance_ft, 5000.0, 60000.0),
            "decision_height_ft": (self.decision_height_ft, 50.0, 1000.0),
        }
        for name, (value, lo, hi) in checks.items():
            if not lo <= value <= hi:
                raise ConfigError(f"ILS geometry: {name} = {value} outside {lo}..{hi}")

    @property
    def loc_antenna_ft(self) -> float:
        """Localizer antenna distance from the threshold, ft."""
        return self.runway_length_ft + self.loc_beyond_end_ft

    @property
    def loc_full_scale_deg(self) -> float:
        """Localizer angle off course at full-scale deflection, deg.

        Half the course width: atan(width/2 / antenna distance), kept within
        the FAA's 3-6 deg full width (1.5-3 deg each side).
        """
        half = math.degrees(math.atan2(0.5 * self.loc_width_at_threshold_ft, self.loc_antenna_ft))
        return min(max(half, 1.5), 3.0)

    @property
    def gs_deg_per_dot(self) -> float:
        """Glide-slope deviation of one dot, deg."""
        return self.gs_full_scale_deg / self.full_scale_dots

    @property
    def loc_deg_per_dot(self) -> float:
        """Localizer deviation of one dot, deg."""
        return self.loc_full_scale_deg / self.full_scale_dots

    @property
    def threshold_crossing_height_ft(self) -> float:
        """Glide-path height over the threshold, ft."""
        return self.gpip_ft * math.tan(math.radians(self.gs_angle_deg))

    @property
    def om_height_ft(self) -> float:
        """Glide-path height above the threshold at the outer marker, ft."""
        return self.gs_height_ft(self.om_distance_ft)

    def gs_height_ft(self, x_ft: float | np.ndarray) -> float | np.ndarray:
        """Glide-path height above the threshold at distance ``x_ft`` to go, ft."""
        return (np.asarray(x_ft) + self.gpip_ft) * math.tan(math.radians(self.gs_angle_deg))

    def runway_frame(
        self, north_ft: float | np.ndarray, east_ft: float | np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """World position to runway frame (``x_ft`` to go, ``y_ft`` right)."""
        psi = math.radians(self.runway_heading_deg)
        dn = np.asarray(north_ft, dtype=float) - self.threshold_north_ft
        de = np.asarray(east_ft, dtype=float) - self.threshold_east_ft
        x = -(dn * math.cos(psi) + de * math.sin(psi))
        y = -dn * math.sin(psi) + de * math.cos(psi)
        return x, y

    def world_position(self, x_ft: float, y_ft: float) -> tuple[float, float]:
        """Runway frame to world ``(north_ft, east_ft)``; inverse of :meth:`runway_frame`."""
        psi = math.radians(self.runway_heading_deg)
        north = self.threshold_north_ft - x_ft * math.cos(psi) - y_ft * math.sin(psi)
        east = self.threshold_east_ft - x_ft * math.sin(psi) + y_ft * math.cos(psi)
        return north, east


@dataclass(frozen=True)
class IlsReading:
    """What the ILS receiver and radio altimeter say at one point (or arrays).

    Attributes
    ----------
    x_ft, y_ft : runway-frame position, ft (``x_ft`` is the distance to go to
        the threshold, ``dist_to_threshold_ft`` in the logs).
    height_ft : height above the threshold elevation, ft.
    gs_dev_deg, gs_dev_dots, gs_dev_ft : glide-slope deviation, positive above.
    loc_dev_deg, loc_dev_dots, loc_dev_ft : localizer deviation, positive right.
    """

    x_ft: np.ndarray
    y_ft: np.ndarray
    height_ft: np.ndarray
    gs_dev_deg: np.ndarray
    gs_dev_dots: np.ndarray
    gs_dev_ft: np.ndarray
    loc_dev_deg: np.ndarray
    loc_dev_dots: np.ndarray
    loc_dev_ft: np.ndarray


def read_ils(
    geom: IlsGeometry,
    north_ft: float | np.ndarray,
    east_ft: float | np.ndarray,
    h_ft: float | np.ndarray,
) -> IlsReading:
    """ILS deviations at world positions (scalars or arrays).

    Dots are NOT clipped at full scale (metrics need the true excursion); an
    instrument display pegs at about 2.5 dots, see :func:`indicated_dots`.
    Past the glide-slope antenna the angle is meaningless; the glide-slope
    deviation there is computed against the glide path extended, in feet, and
    the dots at 100 ft from the antenna's abeam point.
    """
    x, y = geom.runway_frame(north_ft, east_ft)
    height = np.asarray(h_ft, dtype=float) - geom.runway_elevation_ft
    d_gs = np.maximum(x + geom.gpip_ft, 100.0)
    gs_dev_deg = np.degrees(np.arctan2(height, d_gs)) - geom.gs_angle_deg
    gs_dev_ft = height - geom.gs_height_ft(x)
    d_loc = np.maximum(x + geom.loc_antenna_ft, 100.0)
    loc_dev_deg = np.degrees(np.arctan2(y, d_loc))
    return IlsReading(
        x_ft=x,
        y_ft=y,
        height_ft=height,
        gs_dev_deg=gs_dev_deg,
        gs_dev_dots=gs_dev_deg / geom.gs_deg_per_dot,
        gs_dev_ft=gs_dev_ft,
        loc_dev_deg=loc_dev_deg,
        loc_dev_dots=loc_dev_deg / geom.loc_deg_per_dot,
        loc_dev_ft=np.asarray(y, dtype=float),
    )


def indicated_dots(dots: float | np.ndarray, peg_dots: float = 2.5) -> float | np.ndarray:
    """Deviation as a needle shows it: pegged at ``+/-peg_dots``."""
    return np.clip(dots, -peg_dots, peg_dots)


def ft_per_dot_gs(geom: IlsGeometry, x_ft: float) -> float:
    """Vertical size of one glide-slope dot at distance ``x_ft`` to go, ft."""
    return (x_ft + geom.gpip_ft) * math.tan(math.radians(geom.gs_deg_per_dot))


def ft_per_dot_loc(geom: IlsGeometry, x_ft: float) -> float:
    """Lateral size of one localizer dot at distance ``x_ft`` to go, ft."""
    return (x_ft + geom.loc_antenna_ft) * math.tan(math.radians(geom.loc_deg_per_dot))
