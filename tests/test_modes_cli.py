"""`vsim modes`: table, JSON fields, one-line errors with exit status 2."""

import json

import pytest

from vsim.cli import main


def test_json_long_and_lat(capsys):
    assert main(["modes", "--long", "F", "--lat", "T", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["long"]["config"] == "F" and out["lat"]["config"] == "T"
    names = [m["name"] for m in out["long"]["modes"]]
    assert names == ["short_period", "phugoid"]
    sp = out["long"]["modes"][0]
    assert sp["omega_n_rad_s"] == pytest.approx(1.0053, abs=1e-4)  # 2 pi 0.16 cps (Table II)
    dr = out["lat"]["modes"][0]
    assert dr["name"] == "dutch_roll"
    for k in ("omega_n_rad_s", "zeta", "period_s", "tau_s", "t_half_s", "phi_beta_ratio",
              "phi_beta_phase_deg", "zeta_phi", "omega_phi_over_omega_d"):
        assert k in dr
    roll = [m for m in out["lat"]["modes"] if m["name"] == "roll"][0]
    assert roll["tau_s"] == pytest.approx(1.0, rel=1e-6)  # Table III T: tau_R 1.0 s


def test_published_derivatives_flag(capsys):
    assert main(["modes", "--long", "BASE", "--derivatives", "published", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert "lat" not in out
    ph = out["long"]["modes"][1]
    assert round(ph["zeta"], 3) == 0.014  # seed-notes: 0.10 cps published, zeta_p 0.014


def test_readable_table(capsys):
    assert main(["modes", "--lat", "C5A"]) == 0
    text = capsys.readouterr().out
    assert "dutch_roll" in text and "spiral" in text and "|phi/beta| 1.221" in text


def test_default_prints_base_and_c5a(capsys):
    assert main(["modes"]) == 0
    text = capsys.readouterr().out
    assert "Longitudinal BASE" in text and "Lateral-directional C5A" in text


@pytest.mark.parametrize(
    "argv,valid",
    [(["--long", "Y"], "D, F, H, I, J, K, L, Q, S, BASE"), (["--lat", "Q"], "C5A, N, O, P")],
)
def test_unknown_letter_is_one_line_exit_2(argv, valid, capsys):
    assert main(["modes", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and valid in err


def test_lost_config_z_is_one_line_exit_2(capsys):
    assert main(["modes", "--lat", "Z"]) == 2
    err = capsys.readouterr().err
    assert "lost" in err and err.count("\n") == 1
