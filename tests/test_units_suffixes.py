"""The one table of unit suffixes (vsim.core.units.SUFFIX_UNITS) and its three readers:
the history's UDUNITS attrs, the report's words and units, the Viewer's axes."""

from __future__ import annotations

import pytest

from vsim.core.labels import name_and_unit
from vsim.core.units import SUFFIX_UNITS, split_unit, unit_of
from vsim.outputs.recording_layout import legend_label
from vsim.outputs.recording_layout import unit_of as axis_unit


def test_each_suffix_is_listed_once_and_longest_first():
    suffixes = [row[0] for row in SUFFIX_UNITS]
    assert len(suffixes) == len(set(suffixes))
    for i, longer in enumerate(suffixes):  # no suffix ends a longer one listed after it
        for shorter in suffixes[:i]:
            assert not (longer.endswith(shorter) and len(longer) > len(shorter))


@pytest.mark.parametrize(("name", "shown", "udunits"), [
    ("host/q_deg_s", "deg/s", "deg/s"),  # not seconds
    ("vss/k_rad_s", "rad/s", "rad/s"),
    ("vss/lag_per_s", "1/s", "1/s"),
    ("pilot/stick_lb", "lb", "lbf"),  # a force: lbf for the tools, lb as engineers print it
    ("ils/gs_dev_dots", "dots", "dot"),
    ("vss/k_deg_per_in", "deg/in", "deg/in"),
    ("host/n_z_g", "g", "g"),
    ("t_s", "s", "s"),
])
def test_the_report_the_viewer_and_the_history_read_a_suffix_alike(name, shown, udunits):
    quantity = name.rsplit("/", 1)[-1]
    assert split_unit(quantity)[1] == shown
    assert name_and_unit(quantity)[1] == shown
    assert axis_unit(name) == shown
    assert unit_of(name) == udunits


def test_a_name_without_a_suffix_has_no_unit_and_keeps_its_fallbacks():
    assert unit_of("vss/engaged") == "" and split_unit("engaged") == ("engaged", "")
    assert axis_unit("pilot/throttle") == "0..1"
    assert legend_label("surfaces/elevator_cmd_deg") == "elevator command"
