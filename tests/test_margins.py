"""Seed 003 (Phillips et al., dynamic margin): every derived row of Tables 1-3.

Expected values are the seed's printed numbers, quoted with their table.
Tolerance: half a unit in the last printed digit (the paper rounds), unless a
test says otherwise. g = 32.2 ft/s^2 (seed-notes: every derived row
reproduces with it).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vsim.analysis import margins as mg
from vsim.core.errors import ConfigError, VsimError

# Derived rows as printed: (r_yy ft, C_W, C_m(dyn),alpha, C_m(dyn),q(dyn), l_np/c, l_mp/c,
# l_mp/r_yy, r_yy q_c/g, Mach)
TABLE_1 = {  # seed 003 Table 1, Spitfire Mk XVIII, cases I-III
    "I": ("6.78", "1.4008", "-0.3424", "-0.04424", "0.078", "0.110", "0.107", "0.059", "0.12"),
    "II": ("6.22", "1.4735", "-0.3736", "-0.04162", "0.078", "0.104", "0.111", "0.054", "0.13"),
    "III": ("6.22", "0.1492", "-0.4033", "-0.00455", "0.078", "0.106", "0.113", "0.054", "0.39"),
}
TABLE_2_3 = {  # seed 003 Table 2 (747-100 cases I-III) and Table 3 (landing, three weights)
    "T2-I": ("42.94", "1.7667", "-0.9110", "-0.12128", "0.244", "0.352", "0.224", "0.200", "0.20"),
    "T2-II": ("40.92", "0.6808", "-0.7688", "-0.02263", "0.246", "0.296", "0.197", "0.108", "0.50"),
    "T2-III": (
        "40.92", "0.5196", "-1.0899", "-0.00978", "0.291", "0.319", "0.213", "0.108", "0.90",
    ),
    "T3-I": ("45.43", "1.5392", "-0.8611", "-0.11464", "0.244", "0.368", "0.221", "0.212", "0.20"),
    "T3-II": (
        "42.94", "1.7667", "-0.9110", "-0.12128", "0.244", "0.352", "0.224", "0.200", "0.20",
    ),
    "T3-III": (
        "40.92", "1.9941", "-0.9561", "-0.12729", "0.244", "0.339", "0.227", "0.191", "0.20",
    ),
}  # fmt: skip
FIELDS = (
    "r_yy_ft", "C_W", "Cm_dyn_alpha", "Cm_dyn_q", "static_margin", "maneuver_margin",
    "dynamic_margin", "min_dynamic_margin", "mach",
)  # fmt: skip


def half_unit(printed: str) -> float:
    """Half a unit in the last printed digit, plus rounding slack."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0**-decimals + 1e-12


def _cases() -> dict[str, mg.PitchCase]:
    out = {}
    for f in ("spitfire_mk18.toml", "boeing747_100.toml"):
        for c in mg.load_cases(f):
            out[c.label] = c
    return out


CASES = _cases()


@pytest.mark.parametrize(
    "label,printed", list(TABLE_1.items()) + list(TABLE_2_3.items()), ids=lambda x: str(x)[:8]
)
def test_every_derived_row_of_tables_1_to_3(label, printed):
    m = mg.pitch_margins(CASES[label])
    for name, text in zip(FIELDS, printed, strict=True):
        got = getattr(m, name)
        assert abs(got - float(text)) <= half_unit(text), f"{label} {name}: {got} vs printed {text}"


def test_text_claims_of_section_vii():
    """Seed 003 Sec. VII: Spitfire static margin 7.8 %, 1.6x the 5 % guideline;
    dynamic margin 1.8x its 5.9 % minimum; 747 static margin 'nearly 5' times
    5 %; 747 landing dynamic margin 'only 1.1' times its minimum."""
    sp = mg.pitch_margins(CASES["I"])
    assert sp.static_margin / 0.05 == pytest.approx(1.6, abs=0.05)
    assert sp.dynamic_margin / sp.min_dynamic_margin == pytest.approx(1.8, abs=0.05)
    b = mg.pitch_margins(CASES["T2-I"])
    assert 4.5 < b.static_margin / 0.05 < 5.0
    assert b.dynamic_margin / b.min_dynamic_margin == pytest.approx(1.1, abs=0.05)


def test_table_3_heaviest_landing_is_least_constrained():
    """Seed 003 Sec. VII: the minimum-weight case constrains (largest r_yy q_c/g)."""
    rows = [mg.pitch_margins(CASES[k]) for k in ("T3-I", "T3-II", "T3-III")]
    mins = [r.min_dynamic_margin for r in rows]
    assert mins == sorted(mins, reverse=True)
    spread = max(r.dynamic_margin for r in rows) - min(r.dynamic_margin for r in rows)
    assert spread < 0.01  # "very nearly independent of aircraft weight"


def test_equations_agree_with_each_other():
    """Eqs. (11), (27), (33) give one omega_n; Eqs. (34) and (37) one CAP (L_q = L_adot = 0)."""
    for c in CASES.values():
        m = mg.pitch_margins(c)
        d = c.dimensional()
        w27 = mg.short_period_omega_n_eq27(d["L_alpha"], m.l_mp_ft, c.Iyy_slug_ft2, c.W_lbf)
        assert m.omega_n_eq11_rad_s == pytest.approx(m.omega_n_eq33_rad_s, rel=1e-12)
        assert w27 == pytest.approx(m.omega_n_eq33_rad_s, rel=1e-12)
        cap34 = mg.cap_eq34(m.omega_n_eq33_rad_s, m.n_alpha_g_rad)
        assert cap34 == pytest.approx(m.cap_eq37_s2, rel=1e-12)
        # Eq. (45) = Eq. (42) times r_yy/c_ref: "mathematically identical"
        assert m.maneuver_margin == pytest.approx(m.dynamic_margin * m.r_yy_ft / c.c_ref_ft)
        assert m.l_mp_ft == pytest.approx(m.maneuver_margin * c.c_ref_ft)
        # Eq. (39)'s two sides in c_ref terms (Eq. 45 right side)
        lhs = mg.minimum_maneuver_margin(m.r_yy_ft, c.q_c_s2, c.c_ref_ft)
        assert lhs == pytest.approx(m.min_dynamic_margin * m.r_yy_ft / c.c_ref_ft)


def test_rate_lift_terms_enter_consistently():
    """With L_q and L_adot kept, Eq. (11) = Eq. (27) = Eq. (51) (Z = -L, m_a = -l_np L_a)."""
    c = CASES["T2-I"]
    d = c.dimensional()
    g, V, W = c.g_fps2, c.vt_fps, c.W_lbf
    L_q, L_ad = 0.02 * W * V / g, 0.03 * W * V / g  # 2 % and 3 % of W per dynamic rate
    l_np = mg.neutral_point_ft(d["m_alpha"], d["L_alpha"])
    l_mp = mg.maneuver_point_ft(d["m_alpha"], d["L_alpha"], d["m_q"], W, V, L_q)
    w11 = mg.short_period_omega_n_eq11(
        l_np, d["m_q"], d["L_alpha"], c.Iyy_slug_ft2, c.mass_slug, V, L_q, L_ad
    )
    w27 = mg.short_period_omega_n_eq27(
        d["L_alpha"], l_mp, c.Iyy_slug_ft2, W, L_q * g / V, L_ad * g / V
    )
    w51 = mg.omega_n_eq51(
        d["m_q"], -d["L_alpha"], d["m_alpha"], c.Iyy_slug_ft2, c.mass_slug * V, -L_q, -L_ad
    )
    assert w11 == pytest.approx(w27, rel=1e-12)
    assert w11 == pytest.approx(w51, rel=1e-12)
    # Eq. (50) is Eq. (51) without the rate terms
    w50 = mg.omega_n_eq50(d["m_q"], -d["L_alpha"], d["m_alpha"], c.Iyy_slug_ft2, c.mass_slug * V)
    assert w50 == pytest.approx(mg.pitch_margins(c).omega_n_eq33_rad_s, rel=1e-12)
    # Eq. (38) reduces to Eq. (39) without them
    r = mg.pitch_radius_of_gyration_ft(c.Iyy_slug_ft2, W)
    assert mg.minimum_dynamic_margin(r, 0.15) == pytest.approx(r * 0.15 / g)
    assert mg.minimum_dynamic_margin(r, 0.15, g, 0.02, 0.03) == pytest.approx(
        r * 0.15 / g * 1.03 / 0.98
    )


def test_maneuver_point_zeroes_elevator_per_g():
    """Sec. IV: with the c.g. at the stick-fixed maneuver point, Eq. (9) gives zero."""
    c = CASES["I"]
    d = c.dimensional()
    l_mp = mg.maneuver_point_ft(d["m_alpha"], d["L_alpha"], d["m_q"], c.W_lbf, c.vt_fps)
    l_np = mg.neutral_point_ft(d["m_alpha"], d["L_alpha"])
    # moving the c.g. aft by l_mp moves the neutral point to l_np - l_mp aft of it
    de = mg.elevator_per_g_rad(c.W_lbf, l_np - l_mp, d["m_q"], -5.0e4, 1.0e4, c.vt_fps)
    assert de == pytest.approx(0.0, abs=1e-15)
    # and a forward c.g. needs trailing-edge-up elevator per g (m_de < 0)
    assert mg.elevator_per_g_rad(c.W_lbf, l_np, d["m_q"], -5.0e4, 1.0e4, c.vt_fps) < 0


def test_zeta_eq12_matches_two_by_two_eigenvalues():
    """Eq. (12) is -(l1 + l2)/(2 omega_n) of the Eq. (4) system (L_q = L_adot = 0)."""
    c = CASES["T2-II"]
    d = c.dimensional()
    MV, Iyy = c.mass_slug * c.vt_fps, c.Iyy_slug_ft2
    m_ad = -0.1 * d["m_q"]  # an alpha-dot moment, to exercise the term
    A = np.array(
        [
            [-d["L_alpha"] / MV, 1.0],
            [(d["m_alpha"] - m_ad * d["L_alpha"] / MV) / Iyy, (d["m_q"] + m_ad) / Iyy],
        ]
    )
    lam = np.linalg.eigvals(A)
    w = math.sqrt((lam[0] * lam[1]).real)
    z = -(lam[0] + lam[1]).real / (2 * w)
    m = mg.pitch_margins(c)
    assert w == pytest.approx(m.omega_n_eq11_rad_s, rel=1e-12)
    zeta = mg.short_period_zeta_eq12(w, d["m_q"], m_ad, d["L_alpha"], Iyy, c.mass_slug, c.vt_fps)
    assert zeta == pytest.approx(z, rel=1e-12)


# --- estimator vs full eigenvalues --------------------------------------------------

# Four-state models need drag, which seed 003's tables do not give. EST: parabolic
# polar C_D = C_D0 + C_L^2/(pi e A), e = 0.8; C_D0 0.021 (Spitfire), 0.017 (747 clean),
# 0.10 (747 flaps 30 + gear); spans 36.83 ft (Spitfire XVIII) and 195.7 ft (747-100).
_AR = {"Spitfire Mk XVIII": 36.83**2 / 244.0, "Boeing 747-100": 195.7**2 / 5500.0}


def _full(c: mg.PitchCase):
    CL = mg.weight_coefficient(c.W_lbf, c.rho_slug_ft3, c.vt_fps, c.S_ft2)
    A = _AR[c.airplane]
    cd0 = 0.021 if c.airplane.startswith("Spitfire") else (0.10 if c.category == "C" else 0.017)
    CD = cd0 + CL**2 / (math.pi * 0.8 * A)
    CDa = 2 * CL * c.CL_alpha / (math.pi * 0.8 * A)
    return mg.full_model(c, CD, CDa), CD


@pytest.mark.parametrize("label", sorted(CASES))
def test_estimators_within_two_percent_of_full_eigenvalues(label):
    """Seed 003 Fig. 7: Eqs. (24)+(33) within -1.38..+1.90 %, Eq. (51) -1.66..+0.49 %
    of the full 3-DOF roots over 70 airplanes. Eq. (51)-type (A-matrix partition,
    drag kept) is within 2 % for every case here; Eq. (33) too, except the 747
    landing cases with our estimated drag (C_D about 0.24-0.33), where it is low
    by 2.0-2.3 %: the drag this EST polar puts in is what Eq. (33) neglects."""
    c = CASES[label]
    sys, CD = _full(c)
    est = mg.short_period_estimate(sys, c.vt_fps)
    assert abs(est.error_pct) < 2.0
    e33 = 100 * (mg.pitch_margins(c).omega_n_eq33_rad_s / est.omega_full_rad_s - 1)
    assert abs(e33) < (2.0 if CD < 0.2 else 2.5), f"Eq. 33 error {e33:.2f} % (C_D {CD:.3f})"


def test_c5a_fast_short_period_estimate_and_cap():
    """C-5A (seed 001) at 0.16 cps: the estimator is within 2 % of the full roots and
    n/alpha = (V0/g)(-z_alpha) = 206/32.2 * 0.3875 = 2.4790 g/rad (App. I), so
    CAP = (2 pi 0.16)^2 / 2.4790 = 0.4077 s^-2 (synthesized set hits 0.16 cps exactly)."""
    from vsim.targets.longitudinal import c5a_longitudinal

    est = mg.short_period_estimate(c5a_longitudinal("F"), 206.0)
    assert abs(est.error_pct) < 2.0
    assert est.n_alpha_g_rad == pytest.approx(206.0 / 32.2 * 0.3875, rel=1e-9)
    assert est.cap_s2 == pytest.approx((2 * math.pi * 0.16) ** 2 / 2.4790, rel=1e-4)
    # with a radius of gyration, Eq. (37) gives the maneuver point: l_mp = CAP r^2/g
    est_r = mg.short_period_estimate(c5a_longitudinal("F"), 206.0, r_yy_ft=40.0)
    assert est_r.l_mp_ft == pytest.approx(est.cap_s2 * 1600.0 / 32.2)


def test_c5a_slow_short_period_breaks_the_constant_speed_assumption():
    """At 0.064 cps the C-5A short period (0.40 rad/s) is only twice the phugoid
    (0.19 rad/s) and CAL's synthetic m_theta, m_Vdot terms couple them: the
    constant-speed estimate is >5 % low, so vsim.analysis.hq grades CAP on full roots."""
    from vsim.targets.longitudinal import c5a_longitudinal

    est = mg.short_period_estimate(c5a_longitudinal("I"), 206.0)
    assert est.error_pct < -5.0
    assert est.omega_full_rad_s == pytest.approx(2 * math.pi * 0.064, rel=1e-6)


def test_host_margins_equal_table_case():
    """host_margins on a case's dimensional derivatives reproduces pitch_margins."""
    c = CASES["T2-III"]
    d = c.dimensional()
    h = mg.host_margins(c.W_lbf, c.Iyy_slug_ft2, c.vt_fps, d["L_alpha"], d["m_alpha"], d["m_q"])
    m = mg.pitch_margins(c)
    assert h.dynamic_margin == pytest.approx(m.dynamic_margin, rel=1e-12)
    assert h.omega_n_eq11_rad_s == pytest.approx(m.omega_n_eq33_rad_s, rel=1e-12)
    assert h.cap_eq37_s2 == pytest.approx(m.cap_eq37_s2, rel=1e-12)


def test_cap_minimums_of_eq_36():
    """Seed 003 Eq. (36): A 0.28/0.15, B 0.085/0.038, C 0.15/0.096 s^-2."""
    assert mg.cap_minimum_s2("A", 1) == 0.28
    assert mg.cap_minimum_s2("b", 2) == 0.038
    assert mg.cap_minimum_s2("C", 2) == 0.096
    with pytest.raises(VsimError, match="allowed A/B/C"):
        mg.cap_minimum_s2("D", 1)


def test_unstable_short_period_is_a_clear_error():
    with pytest.raises(VsimError, match="maneuver point ahead"):
        mg.short_period_omega_n_eq33(5.0, -0.01, 40.0)


def test_bad_case_file_names_field(tmp_path, monkeypatch):
    (tmp_path / "seed003").mkdir()
    (tmp_path / "seed003" / "bad.toml").write_text(
        'name = "x"\nS_ft2 = 1.0\nc_ref_ft = 1.0\n[[case]]\ncategory = "C"\n'
    )
    monkeypatch.setenv("VSIM_MODELS", str(tmp_path))
    with pytest.raises(ConfigError, match=r"bad.toml: case\[0\] lacks q_c_s2"):
        mg.load_cases("bad.toml")


def test_estimator_and_hq_on_a_host_linearization():
    """Any linear model: the 14-state linear host stand-in (servo, engine, altitude states
    in the eigen-analysis) -- estimate within 2 % of its full short period, and CAP from
    hq equals omega_sp^2 / (n/alpha) of the same model."""
    from vsim.analysis import hq
    from vsim.core.flight import FlightCondition
    from vsim.host.linear_host import LinearHost

    host = LinearHost()
    host.trim(FlightCondition())
    sys = host.linearize()
    est = mg.short_period_estimate(sys, 206.0)
    assert abs(est.error_pct) < 2.0
    cap = hq.longitudinal_criteria(sys)["cap_s2"].value
    assert cap == pytest.approx(est.omega_full_rad_s**2 / est.n_alpha_g_rad, rel=1e-9)


@pytest.mark.slow
def test_b26_host_linearization():
    """Seed 003's estimator on the JSBSim B-26 host at the approach condition: within 2 %
    of the full short period, and n/alpha about twice the C-5A's 2.479 g/rad (seed 001
    Sec. 2: the B-26 lift-curve slope is about twice the C-5A's)."""
    from vsim.core.flight import FlightCondition
    from vsim.host.jsbsim_host import Host

    host = Host("B26")
    host.trim(FlightCondition())
    est = mg.short_period_estimate(host.linearize(), 206.0)
    assert abs(est.error_pct) < 2.0
    assert 1.6 < est.n_alpha_g_rad / (206.0 / 32.2 * 0.3875) < 2.5
