"""`vsim host trim`: the trim, the modes and L_alpha against the C-5A, as text and JSON."""

from __future__ import annotations

import json

from vsim.cli import main


def test_host_trim_json(capsys):
    assert main(["host", "trim", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["trimmed"] is True
    assert report["aircraft"] == "B26"
    # seed 001: the B-26 lift-curve slope is about twice the C-5A's (z_alpha -0.3875 /s)
    assert report["c5a_z_alpha_per_s"] == -0.3875
    assert 1.6 <= report["l_alpha_ratio_to_c5a"] <= 2.4
    assert report["flaps_deg"] == 25.002 or abs(report["flaps_deg"] - 25.0) < 0.01
    names = {m["name"] for m in report["longitudinal_modes"] + report["lateral_modes"]}
    assert {"short_period", "phugoid", "dutch_roll", "roll", "spiral"} <= names
    for key in ("alpha_deg", "theta_deg", "elevator_deg", "throttle", "thrust_lbf"):
        assert isinstance(report[key], float)


def test_host_trim_text(capsys):
    assert main(["host", "trim"]) == 0
    out = capsys.readouterr().out
    assert "L_alpha" in out and "short_period" in out and "dutch_roll" in out


def test_host_trim_errors_are_one_line(capsys):
    assert main(["host", "trim", "--aircraft", "NoSuchPlane"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "unknown aircraft" in err
    assert main(["host", "trim", "--vt-fps", "120"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err.splitlines()[-1] and "cannot trim B26" in err
