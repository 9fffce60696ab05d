"""Ryan Model 92 linear models against Ryan Report 9220-2 (seed 004).

Every expected value below is printed in the report (table named) or is a
closed form of printed numbers; tolerances are stated per check.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from vsim.core.errors import ConfigError, VsimError
from vsim.targets import ryan92
from vsim.targets.ryan92_modes import report_roots, usual_modes

# ----------------------------------------------------------------- the data files


def test_cases_are_ft_per_s_by_the_CL_row():
    # Table 3.2: C_L = W/(qS) with m = 71.5 slug, rho = .002378, S = 125 only
    # if V_T is in ft/s (in knots C_L would be 2.9 times smaller). 5 %: the
    # report rounds C_L to two digits.
    for case in ryan92.CASES:
        c = ryan92.conventional_case(case)
        cl = c.m_slug * c.g_fps2 / (c.qbar_psf * c.S_ft2)
        assert cl == pytest.approx(c["CL"], rel=0.05), case


def test_CD_alpha_row_is_induced_drag_slope():
    # Table 3.2 C_D_alpha = 2 C_L C_L_alpha/(pi A e) with one pi A e (12.55,
    # A e = 4.0 against Sec. 3.1.1 A = 4.40): within 1 % on every case.
    for case in ryan92.CASES:
        c = ryan92.conventional_case(case)
        assert 2 * c["CL"] * c["CL_alpha"] / 12.55 == pytest.approx(c["CD_alpha"], rel=0.01)


def test_Cm_alpha_reading_gives_the_static_margin_of_sec_4_5_1_1():
    # Reading the garbled "C_m_alphadot -.561" as C_m_alpha: dC_m/dC_L =
    # C_m_alpha/C_L_alpha = -.114, Sec. 4.5.1.1 "a stable slope of
    # dC_m/dC_L = -.11" (5 %).
    c = ryan92.conventional_case("IV")
    assert c["Cm_alpha"] / c["CL_alpha"] == pytest.approx(-0.11, rel=0.05)


def test_hover_M_T_factor_is_slipstream_q_on_two_disks():
    # Table 3.3 M_T = .00253 C_m'': dM/dT = C_m'' S c / (I_y * disk area) with
    # q'' = q + T/(2 pi D^2/4) (Symbols), D = 9 ft 2 in (Sec. 3.1.3.2).
    h = ryan92.hover_data()
    disk_ft2 = 2 * math.pi / 4 * (9 + 2 / 12) ** 2
    factor = 125.0 * 5.34 / (h["constants"]["Iy_slug_ft2"] * disk_ft2)
    assert factor == pytest.approx(h["longitudinal"]["M_T_over_Cm2"], rel=0.01)


def test_hover_thrust_resultant_is_vertical_and_up():
    # Table 3.3: X_T/|Z_T| = tan(33 deg) and m*|(X_T, Z_T)| ~ R/T = .78 (3 %);
    # this fixes the sign chosen for Z_T (z down: up is negative).
    h = ryan92.hover_data()
    xt, zt = h["longitudinal"]["X_T_fps2_per_lb"], h["longitudinal"]["Z_T_fps2_per_lb"]
    assert xt / abs(zt) == pytest.approx(math.tan(math.radians(33.0)), rel=0.01)
    assert zt < 0
    assert h["constants"]["m_slug"] * math.hypot(xt, zt) == pytest.approx(0.78, rel=0.03)


def test_table_4_2_accelerations_follow_from_moments_and_inertias():
    # Table 4.2: 2060/I_x = 1.35, 2210/I_y = 1.10, 2210/I_z = .81 rad/s^2 (1 %).
    h = ryan92.hover_data()
    k, c = h["constants"], h["controls"]
    assert c["roll_moment_ft_lb"] / k["Ix_slug_ft2"] == pytest.approx(1.35, rel=0.01)
    assert c["pitch_moment_ft_lb"] / k["Iy_slug_ft2"] == pytest.approx(1.10, rel=0.01)
    assert c["yaw_moment_ft_lb"] / k["Iz_slug_ft2"] == pytest.approx(0.81, rel=0.01)
    # Table 3.3 L'_dbeta = .675 per deg is the 1.35 rad/s^2 of 2 deg.
    assert 2 * h["lateral"]["L_dbeta_per_deg_s2"] == pytest.approx(1.35, rel=1e-6)


def test_unknown_key_in_data_file_is_a_one_line_error(tmp_path, monkeypatch):
    shutil.copytree(ryan92.models_dir() / "ryan92", tmp_path / "ryan92")
    path = tmp_path / "ryan92" / "hover.toml"
    path.write_text(path.read_text().replace("[lateral]\n", "[lateral]\nY_w_per_s = 1.0\n"))
    monkeypatch.setenv("VSIM_MODELS", str(tmp_path))
    ryan92.hover_data.cache_clear()
    try:
        with pytest.raises(ConfigError) as exc:
            ryan92.hover_data()
        msg = str(exc.value)
        assert "\n" not in msg and "hover.toml" in msg and "Y_w_per_s" in msg
    finally:
        monkeypatch.undo()
        ryan92.hover_data.cache_clear()


def test_unknown_case_lists_valid_ones():
    with pytest.raises(VsimError, match="valid: I, II, III, IV, V"):
        ryan92.conventional_longitudinal("VI")
    with pytest.raises(VsimError, match="valid: III, IV, V"):
        ryan92.emulation_target("I")


# ------------------------------------------------------------- report conventions

# (root, P s, T1/2 s, cps) as printed in Tables 4.1 and 4.3.
PRINTED_ROWS = [
    ("4.1", complex(-0.0652, 0), None, 10.60, None),
    ("4.1", complex(-0.166, 0), None, 4.18, None),
    ("4.1", complex(-3.71, 3.54), 1.23, 0.187, 0.815),
    ("4.3 long", complex(-0.1456, 0), None, 4.75, None),
    ("4.3 long", complex(-1.496, 0), None, 0.463, None),
    ("4.3 long", complex(0.1929, 0.8855), 6.93, -3.60, 0.144),
    ("4.3 lat", complex(-0.159, 0), None, 4.36, None),
    ("4.3 lat", complex(0.6529, 0), None, -1.06, None),
    ("4.3 lat", complex(-1.214, 0.488), 4.80, 0.570, 0.207),
]


@pytest.mark.parametrize("table,root,period,t_half,cps", PRINTED_ROWS)
def test_report_conventions_reproduce_printed_columns(table, root, period, t_half, cps):
    # P = 1/f_n (undamped), T1/2 = .693/|sigma| negative when divergent: the
    # printed columns from the printed roots to print rounding (0.5 % or one
    # unit in the last digit).
    r = report_roots(np.array([root, root.conjugate()] if root.imag else [root]))[0]
    assert r.t_half_s == pytest.approx(t_half, rel=0.005, abs=0.002)
    if period is None:
        assert r.period_s is None and r.freq_cps is None
    else:
        assert r.period_s == pytest.approx(period, rel=0.005)
        assert r.freq_cps == pytest.approx(cps, rel=0.005, abs=0.0015)


# ----------------------------------------------------------- Table 4.3, hover


def _sorted_features(ev: np.ndarray) -> np.ndarray:
    ev = ev[np.abs(ev) > 1e-9]
    real = np.sort(ev[np.abs(ev.imag) < 1e-9].real)
    pair = ev[ev.imag > 1e-9]
    assert len(pair) == 1
    return np.array([*real, pair[0].real, pair[0].imag])


def test_table_4_3_lateral_roots_reproduce():
    # Table 4.3 lateral-directional: -.159, .6529, -1.214 +/- .488j from
    # Table 3.3 with theta0 = 33 deg and the I_xz coupling of eqs. 40-41.
    # Tolerance 0.002 /s (the printed roots' last digits).
    got = _sorted_features(ryan92.hover_lateral().poles())
    assert got == pytest.approx([-0.159, 0.6529, -1.214, 0.488], abs=0.002)


def test_table_4_3_lateral_needs_the_ixz_coupling():
    # Without I_xz the divergence is .633 and the pair -1.194 +/- .434j:
    # outside the tolerance above, so the coupling is what reproduces.
    got = _sorted_features(ryan92.hover_lateral(ixz_coupling=False).poles())
    assert np.max(np.abs(got - [-0.159, 0.6529, -1.214, 0.488])) > 0.01


# Table 4.3 longitudinal roots as printed: -1.496, -.1456, .1929 +/- .8855j
# ([real1, real2, sigma, omega_d] in the order of _sorted_features).
TABLE_4_3_LONG = np.array([-1.496, -0.1456, 0.1929, 0.8855])


def test_stored_table_4_3_longitudinal_targets_are_the_printed_ones():
    # the C_m'' fit aims at the data file's copy of the table: hold it to the report
    assert ryan92.table_4_3_long_targets() == pytest.approx(TABLE_4_3_LONG, abs=0.0)


def test_table_4_3_longitudinal_without_Cm2_is_a_tolerance_match():
    # C_m'' (the multiplier of Table 3.3's M_u) unknown: with M_u = 0 the
    # pitch oscillation and the fast convergence match within 3 %, the slow
    # convergence (-.1456) only within 15 %. Stated tolerances, not a
    # reproduction (seed-notes "004").
    got = _sorted_features(ryan92.hover_longitudinal(cm2=0.0).poles())
    want = TABLE_4_3_LONG
    rel = np.abs(got - want) / np.abs(want)
    assert rel[0] < 0.01  # -1.496
    assert rel[1] < 0.15  # -.1456
    assert rel[2] < 0.04  # sigma .1929
    assert rel[3] < 0.01  # omega_d .8855


def test_table_4_3_longitudinal_with_fitted_Cm2_within_3_percent():
    # Stored C_m'' is the least-squares fit (recomputed here); with it all
    # four numbers are within 3 % and the printed P, T1/2 within 4 %.
    cm2 = ryan92.fit_cm2()
    assert cm2 == pytest.approx(ryan92.hover_data()["longitudinal"]["Cm2_fit"], abs=0.002)
    sys = ryan92.hover_longitudinal()
    got = _sorted_features(sys.poles())
    want = TABLE_4_3_LONG
    assert np.all(np.abs(got - want) / np.abs(want) < 0.03)
    osc = [r for r in report_roots(sys.poles()) if r.period_s is not None][0]
    assert osc.period_s == pytest.approx(6.93, rel=0.04)
    assert osc.t_half_s == pytest.approx(-3.60, rel=0.04)


def test_hover_readings_of_the_ocr_are_needed():
    want = TABLE_4_3_LONG
    # Eq. (37) literally (no -g sin(theta0) theta in w_dot): no longer two
    # real roots and a pair near the table's.
    ev = ryan92.hover_longitudinal(cm2=0.0, gravity_in_w=False).poles()
    pair = ev[ev.imag > 1e-9]
    assert len(pair) != 1 or abs(pair[0] - complex(want[2], want[3])) > 0.2
    # M_q = +.42 as printed: the oscillation doubles in under 2.5 s (Table 4.3 3.60 s).
    ev = ryan92.hover_longitudinal(cm2=0.0, delta_Mq_per_s=0.84).poles()
    assert max(ev.real) > 0.693 / 2.5


# -------------------------------------------------------- Table 4.1, Case IV


def _short_period(case: str, phugoid: str = "table_4_1") -> complex:
    ev = ryan92.conventional_longitudinal(case, phugoid).poles()
    return complex(max(ev, key=lambda e: abs(e.imag) + 10 * (abs(e) > 1)))


def test_table_4_1_short_period_case_IV():
    # Table 4.1 (V = 150 kt = Case IV, 250 ft/s): -3.71 +/- 3.54j, P 1.23 s,
    # T1/2 .187 s, .815 cps, .152 cycles to half. From Table 3.2 alone:
    # omega_d within 1 %, sigma within 8 %, f_n and P within 4 %, T1/2 within
    # 8 %, cycles to half within 6 %. (The next test closes the gap.)
    lam = _short_period("IV")
    assert abs(lam.imag) == pytest.approx(3.54, rel=0.01)
    assert lam.real == pytest.approx(-3.71, rel=0.08)
    r = [x for x in report_roots(np.array([lam, lam.conjugate()]))][0]
    assert r.freq_cps == pytest.approx(0.815, rel=0.04)
    assert r.period_s == pytest.approx(1.23, rel=0.04)
    assert r.t_half_s == pytest.approx(0.187, rel=0.08)
    assert r.t_half_s / r.period_s == pytest.approx(0.152, rel=0.06)


def test_table_4_1_short_period_with_the_empty_weight_mass():
    # With m = 1926.9 lb / g (Sec. 3.1.2 weight empty) in the X, Z equations
    # the short period is Table 4.1's to 0.5 % in sigma and omega_d and 1 %
    # in P, T1/2, cps: the likeliest explanation of the 7 % above.
    m = ryan92.empty_weight_mass_slug()
    assert m == pytest.approx(1926.9 / 32.2)
    ev = ryan92.conventional_longitudinal("IV", force_mass_slug=m).poles()
    lam = complex(ev[np.argmax(ev.imag)])
    assert lam.real == pytest.approx(-3.71, rel=0.005)
    assert lam.imag == pytest.approx(3.54, rel=0.005)
    r = report_roots(np.array([lam, lam.conjugate()]))[0]
    assert r.period_s == pytest.approx(1.23, rel=0.01)
    assert r.t_half_s == pytest.approx(0.187, rel=0.01)
    assert r.freq_cps == pytest.approx(0.815, rel=0.01)
    slow = np.sort(ev[np.abs(ev) < 1.0].real)
    assert slow == pytest.approx([-0.166, -0.0652], abs=1e-4)


def test_table_4_1_is_case_IV_not_case_II():
    # "V = 150 Knots" against the 150 ft/s column: every other case misses
    # Table 4.1's short-period frequency by more than 15 %.
    for case in ("I", "II", "III", "V"):
        assert abs(abs(_short_period(case)) - abs(complex(-3.71, 3.54))) / 5.128 > 0.15


def test_table_4_1_phugoid_closure():
    # Table 3.2 has no drag/thrust/C_m_u rows: the drag-estimate closure
    # gives an oscillatory phugoid (not Table 4.1's two convergences); the
    # table_4_1 closure places -.0652 and -.166 (1e-4) without moving the
    # short period (0.5 %), and its X_u is close to the roots' sum (10 %),
    # as for any well-separated phugoid.
    est = ryan92.conventional_longitudinal("IV", "drag_estimate").poles()
    slow = est[np.abs(est) < 1.0]
    assert np.all(np.abs(slow.imag) > 0.05)
    ev = ryan92.conventional_longitudinal("IV").poles()
    slow = np.sort(ev[np.abs(ev) < 1.0].real)
    assert slow == pytest.approx([-0.166, -0.0652], abs=1e-4)
    assert _short_period("IV") == pytest.approx(_short_period("IV", "drag_estimate"), rel=0.005)
    d = ryan92.long_derivatives("IV")
    assert d.X_u == pytest.approx(-0.166 - 0.0652, rel=0.10)


# ------------------------------------------------- conventional lateral (text)


def _dutch(case: str, ixz: bool = True) -> complex:
    ev = ryan92.conventional_lateral(case, ixz_coupling=ixz).poles()
    return complex(ev[np.argmax(ev.imag)])


def test_lateral_text_of_section_4_5_1_4():
    # Sec. 4.5.1.4 / Fig. 8.95: average frequency .286 cps (10 %); T1/2
    # "increases rapidly with decreasing airspeed"; phi/beta "increases ...
    # with increasing airspeed" (Fig. 8.96); the large I_xz "adversely
    # affects" the damping (T1/2 longer with the coupling, every case).
    f_n = [abs(_dutch(c)) / (2 * math.pi) for c in ryan92.CASES]
    assert np.mean(f_n) == pytest.approx(0.286, rel=0.10)
    t_half = [0.693 / -_dutch(c).real for c in ryan92.CASES]
    assert all(a > b for a, b in zip(t_half, t_half[1:], strict=False))
    assert t_half[0] > 2.5 * t_half[-1]
    for c in ryan92.CASES:
        assert 0.693 / -_dutch(c).real > 0.693 / -_dutch(c, ixz=False).real
    modes = [usual_modes(ryan92.conventional_lateral(c), "lateral", False) for c in ryan92.CASES]
    ratio = [next(m for m in ms if m.name == "dutch_roll").extra["phi_beta_ratio"] for ms in modes]
    assert all(a < b for a, b in zip(ratio, ratio[1:], strict=False))


def test_vsim_modes_names_every_conventional_mode():
    for case in ryan92.CASES:
        lon = {m.name for m in usual_modes(ryan92.conventional_longitudinal(case),
                                           "longitudinal", False)}
        lat = {m.name for m in usual_modes(ryan92.conventional_lateral(case), "lateral", False)}
        assert {"short_period", "phugoid"} <= lon, case
        assert {"dutch_roll", "roll", "spiral"} <= lat, case
    sp = next(m for m in usual_modes(ryan92.conventional_longitudinal("IV"), "longitudinal",
                                     False) if m.name == "short_period")
    lam = sp.eigenvalues[0]
    assert sp.omega_n_rad_s == pytest.approx(abs(lam), rel=1e-9)
    assert sp.period_s == pytest.approx(2 * math.pi / abs(lam.imag), rel=1e-9)


# --------------------------------------------------------- emulation target


def test_emulation_target_has_the_c5a_names():
    lon, lat = ryan92.emulation_target("IV")
    assert list(lon.state_labels) == ["dV_fps", "alpha_rad", "theta_rad", "q_rad_s"]
    assert list(lon.input_labels) == ["delta_e_rad", "thrust_accel_fps2"]
    assert list(lon.output_labels) == ["theta_rad", "q_rad_s", "n_z_g", "alpha_rad",
                                       "gamma_rad", "h_dot_fps", "dV_fps"]
    assert list(lat.state_labels) == ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]
    assert list(lat.input_labels) == ["delta_a_rad", "delta_r_rad"]
    assert lat.output_labels[:5] == lat.state_labels


def test_emulation_target_signs_follow_conventions():
    # docs/conventions.md: delta_e TE down -> nose down; delta_a positive ->
    # left roll; delta_r TE left -> nose left (and a right side force).
    lon, lat = ryan92.emulation_target("V")
    B = np.asarray(lon.B)
    assert B[lon.find_state("q_rad_s"), 0] < 0
    Bl = np.asarray(lat.B)
    assert Bl[lat.find_state("p_rad_s"), 0] < 0
    assert Bl[lat.find_state("r_rad_s"), 1] < 0
    assert np.asarray(lat.D)[lat.find_output("a_y_g"), 1] > 0


def test_emulation_outputs_are_flight_path_quantities():
    # gamma = theta - alpha, h_dot = V gamma (gamma0 = 0), n_z = (V/g)(q - alpha_dot).
    lon, _ = ryan92.emulation_target("IV")
    V, g = 250.0, 32.2
    rng = np.random.default_rng(92)
    A, B, C, D = (np.asarray(m) for m in (lon.A, lon.B, lon.C, lon.D))
    for _ in range(5):
        x, u = rng.normal(size=4) * [5, 0.02, 0.02, 0.05], rng.normal(size=2) * [0.02, 1.0]
        y = C @ x + D @ u
        xdot = A @ x + B @ u
        out = dict(zip(lon.output_labels, y, strict=True))
        assert out["gamma_rad"] == pytest.approx(x[2] - x[1])
        assert out["h_dot_fps"] == pytest.approx(V * (x[2] - x[1]))
        assert out["n_z_g"] == pytest.approx(V / g * (x[3] - xdot[1]))


def test_elevator_step_steady_state_n_z_matches_closed_form():
    # Classical two-state short period (alpha, q; Z_q, Z_wdot, M_wdot
    # dropped) steady state per unit elevator: n_z = (V/g) q_ss. The 4-state
    # model after 1.5 s (short period settled, e^-5; phugoid barely started)
    # must be within 10 % of it.
    d = ryan92.long_derivatives("IV")
    V, g = d.vt_fps, d.g_fps2
    Zw, Mw, Mq = d.Z_w, d.M_w * V, d.M_q
    Zde, Mde = d.Z_de / V, d.M_de
    # alpha_dot = Zw a + q + Zde de ; q_dot = Mw a + Mq q + Mde de (Z_q, Z_wdot, M_wdot small)
    a_ss, q_ss = np.linalg.solve([[Zw, 1.0], [Mw, Mq]], [-Zde, -Mde])
    nz_ss = V / g * (q_ss - 0.0)  # alpha_dot = 0 in the steady state
    lon, _ = ryan92.emulation_target("IV")
    import control as ct

    t = np.linspace(0.0, 1.5, 301)
    resp = ct.forced_response(lon, t, np.vstack([np.ones_like(t), np.zeros_like(t)]))
    nz = resp.outputs[lon.find_output("n_z_g")][-1]
    assert nz == pytest.approx(nz_ss, rel=0.10)


def test_emulation_cases_are_inside_the_b26_envelope():
    # public-data.md: B-26 stall about 86 kt with 45 deg flap, 104 kt clean;
    # max 355 mph. Cases III-V: 118-178 kt.
    for case in ryan92.EMULATION_CASES:
        kt = ryan92.conventional_case(case).vt_fps / 1.68781
        assert 86.0 * 1.3 < kt < 355 / 1.1508


def test_full_aileron_matches_the_printed_travel():
    # pb/2V = .075 at 115 kt (Sec. 4.5.1.3) with Table 3.2 Case III gives
    # the full-stick aileron; it must be within 10 % of the 50 deg up-travel
    # of Sec. 3.1.1 (the slot-lip aileron works upward).
    assert math.degrees(ryan92.delta_a_max_rad()) == pytest.approx(50.0, rel=0.10)


def test_emulation_target_names_equal_the_c5a_models():
    # the contract is "follow it like a C-5A configuration": same labels as
    # the C-5A models actually built.
    from vsim.targets.lateral import c5a_lateral
    from vsim.targets.longitudinal import c5a_longitudinal

    lon, lat = ryan92.emulation_target("IV")
    c_lon, c_lat = c5a_longitudinal("BASE"), c5a_lateral("C5A")
    for mine, theirs in ((lon, c_lon), (lat, c_lat)):
        assert mine.state_labels == theirs.state_labels
        assert mine.input_labels == theirs.input_labels
        assert mine.output_labels == theirs.output_labels
