"""ILS geometry against the FAA/ICAO figures it encodes (vsim/task/ils.py docstring)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsim.core.errors import ConfigError
from vsim.task.ils import IlsGeometry, ft_per_dot_gs, ft_per_dot_loc, indicated_dots, read_ils


def test_threshold_crossing_height_is_the_aim_55_ft():
    # FAA AIM 1-1-9: glide slope sited for a 55 ft (+/-5 ft) threshold crossing height;
    # closed form 1050 ft * tan(3 deg) = 55.03 ft
    g = IlsGeometry()
    assert g.threshold_crossing_height_ft == pytest.approx(1050.0 * math.tan(math.radians(3.0)))
    assert 50.0 <= g.threshold_crossing_height_ft <= 60.0


def test_outer_marker_height_about_1400_ft():
    # AIM: the 3 deg path "intersects the outer marker at about 1,400 ft"; OM 4-7 NM out.
    # Closed form at 4.5 NM: (27342.5 + 1050) tan 3 deg = 1488 ft
    g = IlsGeometry()
    assert g.om_distance_ft == pytest.approx(4.5 * 6076.11549)
    assert g.om_height_ft == pytest.approx((4.5 * 6076.11549 + 1050.0) * math.tan(math.radians(3)))
    assert 1300.0 < g.om_height_ft < 1600.0


def test_localizer_full_scale_is_350_ft_at_threshold():
    # AIM 1-1-9: course width tailored to 700 ft at the threshold; full scale = 2 dots
    g = IlsGeometry()
    r = read_ils(g, 0.0, 350.0, 55.0)  # runway heading north: east is right
    assert float(r.loc_dev_dots) == pytest.approx(2.0, rel=1e-9)
    assert float(r.loc_dev_ft) == pytest.approx(350.0)
    # and the full course width is within the FAA's 3-6 deg
    assert 3.0 <= 2 * g.loc_full_scale_deg <= 6.0
    # dots are linear in angle: one dot is half the full-scale angle, 174.96 ft
    assert ft_per_dot_loc(g, 0.0) == pytest.approx(175.0, rel=1e-3)


def test_localizer_width_clipped_to_faa_limits():
    # a short runway would give more than 6 deg full width: clipped to 3 deg each side
    g = IlsGeometry(runway_length_ft=2000.0, loc_beyond_end_ft=0.0)
    assert g.loc_full_scale_deg == 3.0


def test_glide_slope_dots_and_feet():
    # 0.7 deg full scale = 2 dots (AIM 1-1-9 beam 1.4 deg thick; ICAO 0.12 theta = 0.36 deg/dot)
    g = IlsGeometry()
    x = 20000.0
    d = x + g.gpip_ft
    for dev_deg, dots in ((0.35, 1.0), (-0.7, -2.0)):
        h = d * math.tan(math.radians(3.0 + dev_deg))
        r = read_ils(g, -x, 0.0, h)  # x to go before a north-facing threshold is south
        assert float(r.gs_dev_dots) == pytest.approx(dots, rel=1e-9)
        assert float(r.gs_dev_ft) == pytest.approx(h - d * math.tan(math.radians(3.0)))
    assert ft_per_dot_gs(g, x) == pytest.approx(d * math.tan(math.radians(0.35)))


def test_signs_above_and_right_are_positive():
    g = IlsGeometry(runway_heading_deg=90.0)  # landing east: right of course is south
    north, east = g.world_position(10000.0, 0.0)
    assert (north, east) == pytest.approx((0.0, -10000.0), abs=1e-9)
    on = float(g.gs_height_ft(10000.0))
    r = read_ils(g, north - 100.0, east, on + 20.0)
    assert float(r.loc_dev_ft) == pytest.approx(100.0)
    assert float(r.loc_dev_dots) > 0
    assert float(r.gs_dev_ft) == pytest.approx(20.0)
    assert float(r.gs_dev_dots) > 0
    assert float(r.x_ft) == pytest.approx(10000.0)


def test_world_and_runway_frames_round_trip():
    g = IlsGeometry(runway_heading_deg=237.0, threshold_north_ft=1234.0, threshold_east_ft=-55.0)
    for x, y in ((30000.0, -4000.0), (-500.0, 20.0)):
        n, e = g.world_position(x, y)
        xr, yr = g.runway_frame(n, e)
        assert float(xr) == pytest.approx(x)
        assert float(yr) == pytest.approx(y)


def test_arrays_and_pegged_needle():
    g = IlsGeometry()
    r = read_ils(g, np.array([-30000.0, -30000.0]), np.array([0.0, 3000.0]), np.array([0.0, 0.0]))
    assert r.loc_dev_dots.shape == (2,)
    assert float(indicated_dots(r.loc_dev_dots[1])) == 2.5
    assert r.gs_dev_dots[0] < -2.5  # unclipped for the metrics


@pytest.mark.parametrize("field,value", [("gs_angle_deg", 12.0), ("decision_height_ft", 10.0),
                                         ("om_distance_ft", 1000.0)])
def test_bad_geometry_names_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        IlsGeometry(**{field: value})
