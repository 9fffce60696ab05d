"""The C-5A data files: transcription checks against the seed's own sums, errors.

Averages quoted here are seed 001 Section 5 text; the loaded rows are
Table II / Table III. If a row were mistyped, the seed's averages would not
come out.
"""

import math
import shutil

import pytest

from vsim.core.errors import ConfigError, VsimError
from vsim.core.paths import models_dir
from vsim.targets import c5a


def _mean(values):
    return sum(values) / len(values)


def test_config_names_in_table_order():
    assert c5a.long_config_names() == ["D", "F", "H", "I", "J", "K", "L", "Q", "S", "BASE"]
    assert c5a.lat_config_names() == ["C5A", "N", "O", "P", "R", "T", "U", "V", "W", "X", "Z"]


def test_table_ii_reproduces_section5_longitudinal_averages():
    rows = [c5a.long_config(n) for n in c5a.long_config_names()]

    def avg(pred):
        return _mean([r.rating_mean for r in rows if pred(r)])

    # Seed 001 Sec. 5 a): 0.16 and 0.10 cps "both 4.83", 0.064 cps 6.43.
    assert avg(lambda r: r.f_nsp_cps == 0.10) == pytest.approx(4.83, abs=0.005)
    assert avg(lambda r: r.f_nsp_cps == 0.16) == pytest.approx(4.83, abs=0.03)
    assert avg(lambda r: r.f_nsp_cps == 0.064) == pytest.approx(6.43, abs=0.005)
    # b) 100 lb/g 5.12, 60 lb/g 5.82; c) 8 in/g 4.85, 2 in/g 6.4.
    assert avg(lambda r: r.stick_force_lb_per_g == 60) == pytest.approx(5.82, abs=0.005)
    assert avg(lambda r: r.stick_force_lb_per_g == 100) == pytest.approx(5.12, abs=0.015)
    assert avg(lambda r: r.stick_travel_in_per_g == 8) == pytest.approx(4.85, abs=0.015)
    assert avg(lambda r: r.stick_travel_in_per_g == 2) == pytest.approx(6.4, abs=0.005)
    # d) 100 lb/g with 8 in/g 4.4; 60 with 8: 5.30; 100 with 2: 6.2; 60 with 2: 6.6.
    for force, travel, want in ((100, 8, 4.4), (60, 8, 5.30), (100, 2, 6.2), (60, 2, 6.6)):
        got = avg(lambda r, f=force, t=travel: (r.stick_force_lb_per_g, r.stick_travel_in_per_g)
                  == (f, t))
        assert got == pytest.approx(want, abs=0.05)


def test_config_h_gradient_fault_is_corrected():
    # Table II prints F_ES/delta_ES = 12.5 lb/in for H, but 60 lb/g / 8 in/g = 7.5;
    # the Sec. 5 averages above need H at 60 lb/g and 8 in/g.
    h = c5a.long_config("H")
    assert (h.stick_force_lb_per_g, h.stick_travel_in_per_g) == (60.0, 8.0)
    assert h.force_per_travel_lb_per_in == 7.5
    for name in c5a.long_config_names():
        cfg = c5a.long_config(name)
        ratio = cfg.stick_force_lb_per_g / cfg.stick_travel_in_per_g
        assert cfg.force_per_travel_lb_per_in == pytest.approx(ratio)


def test_long_config_targets():
    f = c5a.long_config("f")  # case-insensitive
    assert f.name == "F"
    assert f.omega_sp_rad_s == pytest.approx(2 * math.pi * 0.16)
    assert (f.zeta_sp, f.omega_p_rad_s, f.zeta_p) == (0.7, 0.19, 0.05)
    # Table II: F rated 3.44 (range 2, sd 0.75, 9 ratings).
    assert (f.rating_mean, f.rating_range, f.rating_sd, f.n_ratings) == (3.44, 2.0, 0.75, 9)


def test_table_iii_reproduces_section5_lateral_averages():
    rows = [c5a.lat_config(n) for n in "NOPRTUVWX"]

    def avg(pred):
        return _mean([r.rating_mean for r in rows if pred(r)])

    # Seed 001 Sec. 5: (pb/2u)max 0.14 -> 6.59, lowest -> 8.3; tau_R 0.6 -> 5.93,
    # 1.0 -> 6.63, 1.4 -> 6.7.
    assert avg(lambda r: r.pb2u_max in (0.14, 0.135)) == pytest.approx(6.59, abs=0.005)
    assert avg(lambda r: r.pb2u_max in (0.07, 0.08, 0.105)) == pytest.approx(8.3, abs=0.05)
    # (the seed rounds its averages; 5.94 from the three means against its 5.93)
    assert avg(lambda r: r.tau_r_s == 0.6) == pytest.approx(5.93, abs=0.02)
    assert avg(lambda r: r.tau_r_s == 1.0) == pytest.approx(6.63, abs=0.005)
    assert avg(lambda r: r.tau_r_s == 1.4) == pytest.approx(6.7, abs=0.005)


def test_config_z_is_marked_lost():
    z = c5a.lat_config("Z")
    assert z.is_lost
    assert z.tau_r_s is None and z.pb2u_max is None and z.rating_mean is None
    # Last lateral pilot-comment table: A 6, B 7, C 6-1/2, D 5-1/2, E 6.
    assert z.ratings_recovered == (6.0, 7.0, 6.5, 5.5, 6.0)


def test_c5a_set_is_table_i():
    cfg = c5a.lat_config("C5A")
    assert cfg.tau_r_s == 1.1 and cfg.pb2u_max is None and not cfg.is_lost
    t1 = c5a.table_i()
    assert t1["calculated"]["omega_nd_rad_s"] == 0.757
    assert [m["tau_r_s"] for m in t1["matched"]] == [1.38, 1.0, 0.62]


@pytest.mark.parametrize("bad", ["A", "ZZ", ""])
def test_unknown_long_name_lists_valid(bad):
    with pytest.raises(VsimError, match=r"valid: D, F, H, I, J, K, L, Q, S, BASE"):
        c5a.long_config(bad)


def test_unknown_lat_name_lists_valid():
    # Z is a name (its ratings survive) but not a model: the list says so, as the refusal
    # of Z itself does (c5a.LOST_ROW)
    with pytest.raises(VsimError, match=r"valid: C5A, N, O, P, .*, X, Z \(ratings only: row "
                       r"lost\)$"):
        c5a.lat_config("Q")


def test_malformed_toml_is_one_line_config_error(tmp_path):
    bad = tmp_path / "longitudinal.toml"
    bad.write_text("[constants\nV0_fps = 206\n")
    with pytest.raises(ConfigError) as exc:
        c5a.long_config("F", path=bad)
    msg = str(exc.value)
    assert str(bad) in msg and "malformed TOML" in msg and "\n" not in msg


def test_missing_file_is_config_error(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        c5a.lat_config("T", path=tmp_path / "nope.toml")


def test_missing_field_names_file_and_field(tmp_path):
    src = models_dir() / "c5a" / "longitudinal.toml"
    text = src.read_text().replace("stick_force_lb_per_g = 100.0\nstick_travel_in_per_g = 8.0\n"
                                   "force_per_travel_lb_per_in = 12.5\nrating_mean = 3.44",
                                   "stick_travel_in_per_g = 8.0\n"
                                   "force_per_travel_lb_per_in = 12.5\nrating_mean = 3.44")
    assert text != src.read_text()
    f = tmp_path / "long.toml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=r"\]\] F: missing field 'stick_force_lb_per_g'"):
        c5a.long_config("F", path=f)


def test_non_number_field_is_rejected(tmp_path):
    f = tmp_path / "lat.toml"
    shutil.copy(models_dir() / "c5a" / "lateral.toml", f)
    f.write_text(f.read_text().replace("tau_r_s = 0.6\npb2u_max = 0.22", 'tau_r_s = "fast"\n'
                                       "pb2u_max = 0.22", 1))
    with pytest.raises(ConfigError, match="'tau_r_s' must be a finite number"):
        c5a.lat_config("N", path=f)


def test_missing_roll_power_is_an_error_not_a_lost_row(tmp_path):
    f = tmp_path / "lat.toml"
    text = (models_dir() / "c5a" / "lateral.toml").read_text()
    f.write_text(text.replace("tau_r_s = 1.0\npb2u_max = 0.22\n", "tau_r_s = 1.0\n", 1))
    with pytest.raises(ConfigError, match=r"\]\] T: missing field 'pb2u_max'"):
        c5a.lat_config("T", path=f)
