"""Seed 000 (Horikoshi, Zero fighter compliant elevator linkage): Eqs. 3-7, 10-29, Tables 1-3.

Units are the seed's: m, kgf, s. Expected values are printed seed numbers
(table quoted) or the seed-notes' checked figures; tolerances say why.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.vss import linkage as lk

ST = lk.zero_data()["steady"]
DY = lk.zero_data()["dynamic"]


# --- steady pull-up: Eqs. (4), (6), (7) ------------------------------------------------


@pytest.mark.parametrize(
    "E,v_mps,mm_per_g",
    [(0.0, 50.0, 72.7), (0.0, 150.0, 8.1), (0.535, 50.0, 95.9), (0.535, 150.0, 31.3)],
)
def test_stick_travel_per_g_seed_notes(E, v_mps, mm_per_g):
    """seed-notes.md (000): Eq. 4 and 6-7 with Table 1 give these mm/g (aft, so negative
    in the seed's push-positive sign); half a unit of the last digit."""
    got = -1000.0 * lk.stick_travel_per_g_m(v_mps, E, ST)
    assert got == pytest.approx(mm_per_g, abs=0.05)


def test_stick_force_per_g_independent_of_speed_and_E():
    """seed-notes.md (000): about -6.55 kgf/g (a pull), independent of speed and E."""
    assert lk.stick_force_per_g_kgf(ST) == pytest.approx(-6.55, abs=0.005)
    s1 = lk.CompliantStick.zero_fighter(0.0)
    s2 = lk.CompliantStick.zero_fighter(0.535)
    for v in (50.0, 100.0, 150.0):
        assert s1.per_g(v).force_kgf_per_g == s2.per_g(v).force_kgf_per_g


def test_compliance_raises_and_flattens_travel_per_g():
    """Seed 000 summary: reduced stiffness 'shifts upward and flattens' travel per g vs speed.
    Rigid: 72.7/8.1 = 9.0 (the 1/V^2 law, (150/50)^2 = 9); E = 0.535: 95.9/31.3 = 3.06."""
    ratios = {}
    for E in (0.0, 0.262, 0.535):
        t50 = lk.stick_travel_per_g_m(50.0, E, ST)
        t150 = lk.stick_travel_per_g_m(150.0, E, ST)
        ratios[E] = t50 / t150
    assert ratios[0.0] == pytest.approx(9.0, rel=1e-12)
    assert ratios[0.535] == pytest.approx(95.9 / 31.3, rel=0.005)
    assert ratios[0.0] > ratios[0.262] > ratios[0.535]


def test_eq3_stick_travel_is_linear_in_load_factor():
    """Eq. 3 with Eq. 5: s(n) - s(1) = (n - 1) ds/dn; s(1) = 0 at trim."""
    for E in (0.0, 0.535):
        assert lk.stick_travel_m(80.0, 1.0, E, ST) == pytest.approx(0.0, abs=1e-15)
        assert lk.stick_travel_m(80.0, 3.5, E, ST) == pytest.approx(
            2.5 * lk.stick_travel_per_g_m(80.0, E, ST), rel=1e-12
        )


def test_table_1_cross_checks():
    """Table 1: K1 = 6.81e-3 m/deg = 1/(57.3 G) with G = 2.56 (6.817e-3: the print
    truncates, 0.15 %); S_t l_t/(S c) printed 0.443 vs 0.441 from its rows (0.5 %);
    S_e/S_t 0.250; (dCm/dCL)_fixed -0.140 = Cm_alpha/CL_alpha of Table 2 (-0.647/4.62);
    Table 2's per-rad hinge slopes are Table 1's per-degree ones times 57.3."""
    assert lk.K1_m_per_deg(ST["G_rad_per_m"]) == pytest.approx(ST["K1_m_per_deg"], rel=0.0015)
    vh = ST["S_t_m2"] * ST["l_t_m"] / (ST["S_m2"] * ST["c_m"])
    assert vh == pytest.approx(ST["St_lt_over_Sc"], rel=0.005)
    assert ST["S_e_m2"] / ST["S_t_m2"] == pytest.approx(0.250, abs=0.005)
    assert DY["Cm_alpha"] / DY["CL_alpha"] == pytest.approx(ST["dCm_dCL_fixed"], abs=0.0005)
    assert ST["Ch_delta_per_deg"] * 57.3 == pytest.approx(DY["Ch_delta"], abs=0.0005)
    assert ST["Ch_alpha_t_per_deg"] * 57.3 == pytest.approx(DY["Ch_alpha_t"], abs=0.005)
    # Table 1 prints E = 0.260; the text and Table 2 use 0.262 (OCR fault, seed-notes)
    assert 0.262 in ST["E_values"] and 0.260 not in ST["E_values"]


# --- Table 2 derived rows ------------------------------------------------------------

TABLE_2_LINKAGE = {  # seed 000 Table 2 columns E = 0.535, 0.262, 0.125 (same at both speeds)
    "ls_over_K2": (189.2, 386, 810),
    "ls_over_GK2": (74.0, 150.9, 316),
    "inv_G2K2": (43.1, 88.0, 184.3),
    "ls_over_G2K22": (8160, 34060, 149400),  # printed "l_s/GK2^2": it is l_s/(G^2 K2^2)
}


@pytest.mark.parametrize("row", sorted(TABLE_2_LINKAGE))
def test_table_2_linkage_rows(row):
    """Eq. 2 groups of Table 2. Tolerance 0.3 %: the last row prints 8160/34060/149400
    against 8150/33984/149300 from the other rows' own K2 (the print used rounded K2)."""
    for E, printed in zip((0.535, 0.262, 0.125), TABLE_2_LINKAGE[row], strict=True):
        c = lk.linkage_constants(E, ST["G_rad_per_m"], DY["l_s_m"], ST["K2_per_E_m_per_kgf"])
        assert getattr(c, row) == pytest.approx(printed, rel=0.003), (row, E)


@pytest.mark.parametrize("v,tau_printed", [(50.0, 2.295), (150.0, 0.765)])
def test_table_2_airplane_rows(v, tau_printed):
    """Table 2: m 239.0, tau 2.295/0.765 s, mu 59.5, h 0.0235, l_t/(mu c) 0.0418,
    C_mdalpha -0.0283, C_mdtheta -0.0700, I_c/l_s 0.0239; C_L 0.90/0.10 = W/(q S).
    tau within 0.2 % (the print is 0.15 % below m/(rho S V) with Table 1's rho)."""
    c = lk.dynamic_case(v)
    assert c.mass_kgf_s2_m == pytest.approx(239.0, abs=0.1)
    assert c.tau_s == pytest.approx(tau_printed, rel=0.002)
    assert c.mu == pytest.approx(59.5, abs=0.1)
    assert c.h == pytest.approx(0.0235, abs=0.00005)
    assert c.lt_over_muc == pytest.approx(0.0418, abs=0.00005)
    assert c.Cm_dalpha == pytest.approx(-0.0283, abs=0.00005)
    assert c.Cm_dtheta == pytest.approx(-0.0700, abs=0.00005)
    assert DY["I_c_kgf_m_s2"] / DY["l_s_m"] == pytest.approx(0.0239, abs=0.00005)
    cl = ST["W_kgf"] / (c.qbar_kgf_m2 * ST["S_m2"])
    assert cl == pytest.approx(c.CL, abs=0.005)


# --- Table 3 / Eq. (29) --------------------------------------------------------------

TABLE_3 = {  # seed 000 Table 3: q eta S_e c_e, and -1/(G^2 K2 q eta S_e c_e) for E = .535 .262 .125
    50.0: (28.75, (-1.50, -3.06, -6.40)),
    150.0: (259.0, (-0.167, -0.340, -0.712)),
}


@pytest.mark.parametrize("v", sorted(TABLE_3))
def test_table_3_stick_fixed_hinge_moment(v):
    """Eq. 29. Tolerance 0.5 %: Table 3's q eta S_e c_e (28.75, 259.0) is 0.24-0.35 %
    above rho V^2/2 S_e c_e with Table 1's rho = 0.0927 (it implies rho ~ 0.0929-0.0930)."""
    q_sc, row = TABLE_3[v]
    assert lk.dynamic_case(v).q_eta_Se_ce == pytest.approx(q_sc, rel=0.005)
    for E, printed in zip((0.535, 0.262, 0.125), row, strict=True):
        assert lk.stick_fixed_ch_delta_increment(E, v) == pytest.approx(printed, rel=0.005)
    assert lk.stick_fixed_ch_delta_increment(0.0, v) == -math.inf


# --- frequency responses: Eqs. (13)-(28) -----------------------------------------------


def test_airplane_response_matches_eq_19_numerators():
    """Eq. 19's legible numerators: alpha/theta = F1/F2 with
    F1 = Cm_d[(w tau)^2 - C_L^2/2 - i w tau C_D],
    F2 = Cm_d[(w tau)^2 - (C_L^2 - C_L C_Da + C_D C_La)/2 - i w tau (C_D + C_La/2)]."""
    for v in (50.0, 150.0):
        c = lk.dynamic_case(v)
        w = np.array([0.3, 1.0, 4.0, 12.0])
        a, th = lk.airplane_response(w, c)
        wt = w * c.tau_s
        CL, CD, CDa, CLa = c.CL, c.CD, c.CD_alpha, DY["CL_alpha"]
        F1 = wt**2 - 0.5 * CL**2 - 1j * wt * CD
        F2 = wt**2 - 0.5 * (CL**2 - CL * CDa + CD * CLa) - 1j * wt * (CD + 0.5 * CLa)
        np.testing.assert_allclose(a / th, F1 / F2, rtol=1e-10)


def test_static_alpha_per_elevator():
    """Eq. 15 at d -> 0: C_m_alpha alpha + C_m_delta delta_e = 0 -> alpha/delta_e = -0.90/0.647."""
    a, _ = lk.airplane_response(np.array([1e-5]), lk.dynamic_case(50.0))
    assert a[0].real == pytest.approx(-DY["Cm_delta"] / DY["Cm_alpha"], rel=1e-4)


def test_rigid_linkage_gears_elevator_exactly():
    """E = 0: delta_e/delta_s = G l_s = 2.56 * 0.670 = 1.7152 at every frequency (Eq. 22)."""
    r = lk.control_response(np.linspace(0.1, 20, 9), 0.0, 150.0)
    np.testing.assert_allclose(r.de_ds, 2.56 * 0.670, rtol=1e-12)


def test_static_responses_satisfy_linkage_statics():
    """Eq. 10 with no inertia: P = (l_s/K2) delta_s - delta_e/(G K2), for every E and speed."""
    for v in (50.0, 150.0):
        for E in (0.125, 0.262, 0.535):
            r = lk.control_response(np.array([1e-6]), E, v)
            K2 = lk.K2_m_per_kgf(E)
            P = DY["l_s_m"] / K2 - r.de_ds[0] / (ST["G_rad_per_m"] * K2)
            assert r.P_ds[0] == pytest.approx(P, rel=1e-8)


def test_stiffness_effect_grows_with_speed():
    """Seed 000: 'the effect of stiffness is marked, and more so with increase of speed';
    |delta_e/delta_s| and |P/delta_s| fall as E rises (Figs. 8-9)."""
    w = np.array([2.0])
    drop = {}
    for v in (50.0, 150.0):
        de = [abs(lk.control_response(w, E, v).de_ds[0]) for E in (0.0, 0.125, 0.262, 0.535)]
        P = [abs(lk.control_response(w, E, v).P_ds[0]) for E in (0.0, 0.125, 0.262, 0.535)]
        assert de == sorted(de, reverse=True) and P == sorted(P, reverse=True)
        drop[v] = de[-1] / de[0]
    assert drop[150.0] < drop[50.0] < 1.0


def test_unknown_speed_names_allowed_ones():
    with pytest.raises(VsimError, match=r"allowed speeds 50, 150 m/s"):
        lk.dynamic_case(100.0)


def test_negative_stiffness_ratio_rejected():
    with pytest.raises(VsimError, match="E >= 0"):
        lk.K2_m_per_kgf(-0.1)


# --- CompliantStick (feel-system option) ----------------------------------------------


def test_compliant_stick_zero_fighter_numbers_and_units():
    """zero_fighter(0.535): 95.9 / 31.3 mm/g at 50 / 150 m/s, 6.55 kgf/g pull;
    in vsim units 95.9 mm = 3.775 in, 6.548 kgf = 14.44 lb."""
    s = lk.CompliantStick.zero_fighter(0.535)
    g50, g150 = s.per_g(50.0), s.per_g(150.0)
    assert g50.travel_mm_per_g == pytest.approx(95.9, abs=0.05)
    assert g150.travel_mm_per_g == pytest.approx(31.3, abs=0.05)
    assert g50.travel_in_per_g == pytest.approx(g50.travel_mm_per_g / 25.4, rel=1e-12)
    assert g50.force_lb_per_g == pytest.approx(6.548 * 2.20462, rel=1e-4)
    assert s.per_g_fps(150.0 / 0.3048).travel_m_per_g == pytest.approx(g150.travel_m_per_g)
    rigid = lk.CompliantStick.zero_fighter(0.0)
    assert rigid.per_g(150.0).travel_mm_per_g == pytest.approx(8.1, abs=0.05)


def test_compliant_stick_from_inches():
    """8 in/g and 60 lb/g at 206 ft/s with a quarter from compliance: at 412 ft/s the
    rigid 6 in/g falls to 1.5 and the compliant 2 in/g stays: 3.5 in/g."""
    s = lk.CompliantStick.from_inches(8.0, 60.0, 206.0, 0.25)
    assert s.per_g_fps(206.0).travel_in_per_g == pytest.approx(8.0, rel=1e-12)
    assert s.per_g_fps(206.0).force_lb_per_g == pytest.approx(60.0, rel=1e-12)
    assert s.per_g_fps(412.0).travel_in_per_g == pytest.approx(3.5, rel=1e-12)
    with pytest.raises(VsimError, match="compliance_fraction"):
        lk.CompliantStick.from_inches(8.0, 60.0, 206.0, 1.0)
    with pytest.raises(VsimError, match="> 0"):
        s.per_g(0.0)
