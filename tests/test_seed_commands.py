"""``vsim linkage`` (seed 000) and ``vsim margins`` (seed 003): numbers a user reads.

Expected values are the seeds' printed numbers, quoted with their table or the
reference note that checked them; closed-form checks where the seed gives none.
"""

from __future__ import annotations

import json
import math

import pytest

from vsim.cli.main import main


def _status(argv):
    """Exit status of ``vsim argv``: argparse's usage errors exit, vsim's return."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def _json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


# ------------------------------------------------------------------- vsim linkage


def test_linkage_travel_and_force_per_g_are_the_seeds(capsys):
    r = _json(capsys, "linkage", "--json", "--E", "0", "0.535", "--speeds", "50", "150")
    travel = r["stick_travel_mm_per_g"]
    # seed 000 Eq. (4) and (6)-(7) with Table 1's data (its Fig. 3 curves are lost to the
    # OCR; the reference note seed-notes.md computed them): rigid 72.7 and 8.1 mm/g,
    # E = 0.535 95.9 and 31.3 mm/g at 50 and 150 m/s
    assert travel["0"] == pytest.approx([72.7, 8.1], abs=0.05)
    assert travel["0.535"] == pytest.approx([95.9, 31.3], abs=0.05)
    assert r["rigid_travel_mm_per_g"] == pytest.approx(travel["0"])
    # Eq. (7): about 6.55 kgf/g whatever the speed and stiffness (pull positive here)
    assert r["stick_force_kgf_per_g"] == pytest.approx(6.55, abs=0.005)
    # 1 kgf = 9.80665 N, 1 lbf = 4.4482216152605 N (exact definitions)
    assert r["stick_force_lb_per_g"] == pytest.approx(
        r["stick_force_kgf_per_g"] * 9.80665 / 4.4482216152605, rel=1e-9)
    # Eq. (4): the compliant part is K2 times that force at every speed
    k2_force_mm = 0.535 * r["K2_per_E_m_per_kgf"] * r["stick_force_kgf_per_g"] * 1000.0
    assert [a - b for a, b in zip(travel["0.535"], travel["0"], strict=True)] == pytest.approx(
        [k2_force_mm, k2_force_mm], rel=1e-12)


def test_linkage_table_3_and_the_rigid_control_system(capsys):
    r = _json(capsys, "linkage", "--json", "--at", "150", "--omega", "1", "10")
    ch = r["ch_delta_increment_per_rad"]
    assert "0" not in ch  # a rigid linkage adds no finite stick-fixed increment
    # seed 000 Table 3, -1/(G^2 K2 q eta S_e c_e): 50 m/s -1.50, -3.06, -6.40 and
    # 150 m/s -0.167, -0.340, -0.712 for E = 0.535, 0.262, 0.125 (0.5 %: Table 3's q
    # implies a rho of about 0.0929 against Table 1's 0.0927)
    for E, at50, at150 in (("0.535", -1.50, -0.167), ("0.262", -3.06, -0.340),
                           ("0.125", -6.40, -0.712)):
        assert ch[E]["50"] == pytest.approx(at50, rel=5e-3)
        assert ch[E]["150"] == pytest.approx(at150, rel=5e-3)
    rigid = r["response"]["0"]
    # E = 0: delta_e/delta_s = G l_s = 2.56 x 0.670 = 1.7152 at every frequency, no lag
    assert rigid["de_ds_mag"] == pytest.approx([2.56 * 0.670] * 2, rel=1e-12)
    assert rigid["de_ds_phase_lag_deg"] == pytest.approx([0.0, 0.0], abs=1e-9)
    # the softer the linkage, the less elevator per stick (seed 000: |delta_e/delta_s| falls
    # as E rises, the more so at high speed)
    mags = [r["response"][e]["de_ds_mag"][0] for e in ("0", "0.125", "0.262", "0.535")]
    assert mags == sorted(mags, reverse=True)


def test_linkage_figure_and_text(tmp_path, capsys):
    png = tmp_path / "zero.png"
    assert main(["linkage", "--figure", str(png)]) == 0
    out = capsys.readouterr().out
    assert "6.55 kgf/g (14.4 lb/g) pull" in out and f"figure written: {png}" in out
    assert "-0.0 " not in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv,message", [
    (["--E", "1.5"], "--E 1.5: allowed stiffness ratios 0 (rigid) to 1"),
    (["--E", "nan"], "--E nan: allowed stiffness ratios"),
    (["--speeds", "0"], "--speeds 0: allowed airspeeds above 0 m/s"),
    (["--omega", "-1"], "--omega -1: allowed frequencies above 0 rad/s"),
    (["--figure", "zero.svg"], "--figure zero.svg: allowed a .png file"),
    (["--at", "100"], "invalid choice: 100.0 (choose from 50.0, 150.0)"),
])
def test_linkage_bad_options_are_one_line(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    assert _status(["linkage", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err
    assert not list(tmp_path.iterdir())  # nothing written


# ------------------------------------------------------------------- vsim margins


def test_margins_recompute_seed_003_tables(capsys):
    r = _json(capsys, "margins", "--json")
    spit = {c["label"]: c["derived"] for c in r["seed003"]["spitfire"]["cases"]}
    b747 = {c["label"]: c["derived"] for c in r["seed003"]["747"]["cases"]}
    assert set(spit) == {"I", "II", "III"} and len(b747) == 6
    # seed 003 Table 1, Spitfire case I: r_yy 6.78 ft, C_W 1.4008, C_m(dyn),alpha -0.3424,
    # l_mp/r_yy 0.107, r_yy q_c/g 0.059
    assert spit["I"]["r_yy_ft"] == pytest.approx(6.78, abs=0.005)
    assert spit["I"]["C_W"] == pytest.approx(1.4008, abs=5e-5)
    assert spit["I"]["Cm_dyn_alpha"] == pytest.approx(-0.3424, abs=5e-5)
    assert spit["I"]["dynamic_margin"] == pytest.approx(0.107, abs=5e-4)
    assert spit["I"]["min_dynamic_margin"] == pytest.approx(0.059, abs=5e-4)
    # Eq. (37) and Eq. (33) agree with each other: CAP = omega_n^2 / (n/alpha)
    for row in (*spit.values(), *b747.values()):
        assert row["cap_eq37_s2"] == pytest.approx(
            row["omega_n_eq33_rad_s"] ** 2 / row["n_alpha_g_rad"], rel=1e-9)
    one = _json(capsys, "margins", "--json", "--airplane", "747")
    assert list(one["seed003"]) == ["747"]


def test_margins_of_a_c5a_configuration_match_vsim_hq(capsys):
    from vsim.analysis.hq import c5a_hq

    r = _json(capsys, "margins", "--json", "--long", "F")["long"]
    assert r["config"] == "F" and "seed003" not in r
    # seed 001 Table II, F: f_nsp 0.16 cps (1.005 rad/s), zeta_sp 0.7; n/alpha = V0/g x z_alpha
    assert r["omega_sp_full_rad_s"] == pytest.approx(0.16 * 2 * math.pi, rel=1e-3)
    assert r["zeta_sp_full"] == pytest.approx(0.7, abs=1e-3)
    assert r["n_alpha_g_rad"] == pytest.approx(206.0 / 32.2 * 0.3875, rel=1e-3)
    assert r["cap_s2"] == pytest.approx(r["omega_sp_full_rad_s"] ** 2 / r["n_alpha_g_rad"])
    hq_cap = c5a_hq(long="F").criteria["cap_s2"].value
    assert r["cap_s2"] == pytest.approx(hq_cap, rel=1e-9)
    # seed 003 Eq. (36), Category C: 0.15 Level 1, 0.096 Level 2
    assert (r["cap_min_level1_s2"], r["cap_min_level2_s2"], r["cap_above_minimum"]) == (
        0.15, 0.096, "level1")
    assert r["cap_level_mil_f_8785c"] == 1
    assert r["l_mp_ft"] is None and r["dynamic_margin"] is None
    with_r = _json(capsys, "margins", "--json", "--long", "F", "--ryy-ft", "40")["long"]
    assert with_r["l_mp_ft"] == pytest.approx(r["cap_s2"] * 40.0**2 / 32.2)  # Eq. (37)
    assert with_r["dynamic_margin"] == pytest.approx(with_r["l_mp_ft"] / 40.0)
    assert with_r["min_dynamic_margin_level1"] == pytest.approx(40.0 * 0.15 / 32.2)  # Eq. (39)


@pytest.mark.slow
def test_margins_of_the_b26_host(capsys):
    """docs/handling_qualities.md: omega_sp 1.72 rad/s, n/alpha 5.24 g/rad, CAP 0.565."""
    r = _json(capsys, "margins", "--json", "--host", "B26", "--ryy-ft", "8.8")["host"]
    assert r["omega_sp_full_rad_s"] == pytest.approx(1.72, abs=0.01)
    assert r["n_alpha_g_rad"] == pytest.approx(5.24, abs=0.01)
    assert r["cap_s2"] == pytest.approx(0.565, abs=0.005)
    assert abs(r["estimate_error_pct"]) < 2.0  # seed 003's estimator claim
    assert r["dynamic_margin"] == pytest.approx(r["cap_s2"] * 8.8 / 32.2)


@pytest.mark.parametrize("argv,message", [
    (["--ryy-ft", "8"], "--ryy-ft needs --long or --host"),
    (["--long", "F", "--ryy-ft", "0"], "--ryy-ft 0.0: allowed a radius of gyration > 0 ft"),
    (["--long", "F", "--ryy-ft", "nan"], "allowed a radius of gyration > 0 ft"),
    (["--long", "ZZ"], "unknown longitudinal configuration 'ZZ'"),
    (["--airplane", "zero"], "invalid choice: 'zero'"),
    (["--host", "nope"], "unknown aircraft 'nope'"),
])
def test_margins_bad_options_are_one_line(capsys, argv, message):
    assert _status(["margins", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err


def test_margins_grade_a_cap_above_mil_f_8785c_upper_limit(capsys):
    """Seed 003 Eq. (36) gives minimums only; MIL-F-8785C Cat C caps Level 1 at 3.6."""
    import control as ct
    import numpy as np

    from vsim.cli.margins import estimate
    from vsim.targets.longitudinal import c5a_longitudinal

    # F's short period (1.005 rad/s) over a tenth of its n/alpha: CAP 10 x 0.408 = 4.08
    f = c5a_longitudinal("F")
    c = np.array(f.C, dtype=float)
    c[list(f.output_labels).index("n_z_g")] *= 0.1
    light = ct.ss(f.A, f.B, c, f.D, states=f.state_labels, inputs=f.input_labels,
                  outputs=f.output_labels, name="light")
    e = estimate(light, 206.0, None, "C")
    assert e["cap_s2"] == pytest.approx(4.08, abs=0.01)
    assert e["cap_above_minimum"] == "level1" and e["cap_level_mil_f_8785c"] == 2
    assert estimate(c5a_longitudinal("F"), 206.0, None, "A")["cap_level_mil_f_8785c"] is None
