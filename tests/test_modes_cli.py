"""`vsim modes`: table, JSON fields, one-line errors with exit status 2."""

import json
import re

import pytest

from vsim.cli.main import main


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
    """The printed C5A rows against seed 001 Table I, CALCULATED column (reproducible to
    1 %, seed-notes.md): omega_nd .757, zeta_d .1578, T 8.4 s, tau_R 1.1 s, tau_s 32.6 s
    (divergent), T2 22.5 s, |phi/beta| 1.22, 68 deg, zeta_phi .274, omega_phi/omega_d .739."""
    assert main(["modes", "--lat", "C5A"]) == 0
    text = capsys.readouterr().out
    rows = {line.split()[0]: line.split()[1:] for line in text.splitlines()[2:]}
    dr, roll, spiral = rows["dutch_roll"], rows["roll"], rows["spiral"]
    assert float(dr[0]) == pytest.approx(0.757, rel=0.01)
    assert float(dr[1]) == pytest.approx(0.1578, rel=0.01)
    assert float(dr[2]) == pytest.approx(8.4, rel=0.01)
    assert float(roll[3]) == pytest.approx(1.1, rel=0.01)
    assert float(spiral[3]) == pytest.approx(-32.6, rel=0.01)
    assert float(spiral[5]) == pytest.approx(22.5, rel=0.01)
    extras = re.search(r"\|phi/beta\| ([\d.]+), phase ([\d.]+) deg, zeta_phi ([\d.]+), "
                       r"omega_phi/omega_d ([\d.]+)", text)
    assert extras, text
    for got, want in zip(extras.groups(), (1.22, 68.0, 0.274, 0.739), strict=True):
        assert float(got) == pytest.approx(want, rel=0.01)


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
