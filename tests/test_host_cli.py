"""`vsim host trim`: the trim, the modes and L_alpha against the C-5A, as text and JSON."""

from __future__ import annotations

import json
import math

import pytest

from vsim.cli.main import main


def test_host_trim_json(capsys):
    assert main(["host", "trim", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["trimmed"] is True
    assert report["aircraft"] == "B26"
    # seed 001 Sec. 2: the B-26 lift-curve slope is "twice that of the C-5A", whose
    # z_alpha is -0.3875 /sec-rad (Sec. 2 list of constants)
    assert report["c5a_z_alpha_per_s"] == -0.3875
    assert report["l_alpha_ratio_to_c5a"] == pytest.approx(
        report["l_alpha_per_s"] / 0.3875, rel=1e-12)
    assert 1.6 <= report["l_alpha_ratio_to_c5a"] <= 2.4
    assert abs(report["flaps_deg"] - 25.0) < 0.01
    # the trim itself: the seed's condition, theta - alpha = gamma, lift = W cos(gamma)
    assert report["vt_fps"] == pytest.approx(206.0, abs=0.01)
    assert report["gamma_deg"] == pytest.approx(-3.0, abs=0.01)
    assert report["theta_deg"] - report["alpha_deg"] == pytest.approx(-3.0, abs=0.05)
    cl = report["weight_lbf"] * math.cos(math.radians(-3.0)) / (report["qbar_psf"] * 540.0)
    assert report["cl"] == pytest.approx(cl, rel=0.03)
    # L_alpha = rho V S (CL_alpha + CD) / (2 m): the report's CL_alpha is CL_alpha + CD,
    # 5.36 /rad plus the build-up CD 0.024 + 0.025 + 0.020 + 0.045 CL^2 (docs/host.md)
    cd = 0.024 + 0.025 + 0.020 + 0.045 * report["cl"] ** 2
    assert report["cl_alpha_per_rad"] == pytest.approx(5.36 + cd, rel=0.03)
    names = {m["name"] for m in report["longitudinal_modes"] + report["lateral_modes"]}
    assert {"short_period", "phugoid", "dutch_roll", "roll", "spiral"} <= names
    for m in report["longitudinal_modes"] + report["lateral_modes"]:
        if m.get("period_s") is not None:  # oscillatory: period = 2 pi / (omega_n sqrt(1 - z^2))
            wd = m["omega_n_rad_s"] * math.sqrt(1.0 - m["zeta"] ** 2)
            assert m["period_s"] == pytest.approx(2.0 * math.pi / wd, rel=1e-9), m["name"]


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
