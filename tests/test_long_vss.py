"""End to end: the shipped longitudinal scenarios meet CAL's following bars (seed 001 Sec. 2).

Bars (seed 001, Section 2, on Figs. 2-10): synthetic 2 deg elevator step, |theta_m -
theta_a| "generally less than 0.1 degree"; pilot doublet, maximum errors "approach 1.0
degree ... while the input is being made", then small (taken as < 0.2 deg after the
input ends); general pilot inputs, "quite small" (taken as < 0.3 deg rms).
"""

import dataclasses

import numpy as np
import pytest
from conftest import SCENARIOS as SCEN

from vsim.sim.runner import run
from vsim.sim.scenario import load_scenario

BAR_STEP_MAX_DEG = 0.1
BAR_DOUBLET_MAX_DEG = 1.0
BAR_DOUBLET_AFTER_DEG = 0.2
BAR_FORCED_RMS_DEG = 0.3


def _errors(th):
    e = np.abs(th["error/theta_deg"][th["vss/engaged"] > 0.5])
    t = th.t_s[th["vss/engaged"] > 0.5]
    after = e[t > th.meta.input_end_s]
    return float(e.max()), float(np.sqrt(np.mean(e**2))), float(after.max()) if after.size else 0.0


def _check(th, kind, scale=1.0):
    assert th.complete, th.failure
    assert not th.events_of("disengage")
    e_max, e_rms, e_after = _errors(th)
    if kind == "step":
        assert e_max < scale * BAR_STEP_MAX_DEG
    elif kind == "doublet":
        assert e_max < scale * BAR_DOUBLET_MAX_DEG
        assert e_after < scale * BAR_DOUBLET_AFTER_DEG
    else:
        assert e_rms < scale * BAR_FORCED_RMS_DEG
    return e_max, e_rms, e_after


@pytest.mark.parametrize("kind", ["step", "doublet", "forced"])
@pytest.mark.parametrize("case", [4, 5, 6])
def test_linear_host_meets_a_tenth_of_the_bar(kind, case):
    s = load_scenario(SCEN / f"long_{kind}_case{case}.toml", aircraft="linear", duration_s=25.0)
    th = run(s)
    _check(th, {"forced": "general"}.get(kind, kind), scale=0.1)


def _fig11_deltas(th, t_end_s=15.0):
    n = int(t_end_s / th.meta.dt_s)
    return {
        q: (th[f"model/{q}"][:n] - th[f"model/{q}"][0], th[f"host/{q}"][:n] - th[f"host/{q}"][0])
        for q in ("theta_deg", "vt_fps", "alpha_deg", "gamma_deg", "h_dot_fps")
    }


def fig11_finding(th, lift_ratio_range):
    """Seed 001 Fig. 11: theta and V match; the host's alpha change is smaller by about the
    ratio of lift slopes and its gamma and h-dot changes are larger."""
    d = _fig11_deltas(th)
    peak = {q: (np.abs(m).max(), np.abs(h).max(), np.abs(m - h).max()) for q, (m, h) in d.items()}
    assert peak["theta_deg"][2] < 0.02 * peak["theta_deg"][0]
    assert peak["vt_fps"][2] < 0.25 * peak["vt_fps"][0]
    lo, hi = lift_ratio_range
    assert lo < peak["alpha_deg"][0] / peak["alpha_deg"][1] < hi
    assert peak["gamma_deg"][1] > 1.2 * peak["gamma_deg"][0]
    assert peak["h_dot_fps"][1] > 1.2 * peak["h_dot_fps"][0]
    return peak


def test_fig11_theta_and_speed_match_path_does_not():
    s = load_scenario(SCEN / "long_fig11.toml", aircraft="linear")
    # the linear host's lift slope is 0.75 /s against the C-5A's 0.3875 /s (ratio 1.9)
    fig11_finding(run(s), (1.5, 2.5))


def _host(aircraft):
    try:
        from vsim.host.jsbsim_host import Host
    except ImportError:
        pytest.skip("vsim.host.jsbsim_host not available")
    return Host


@pytest.mark.parametrize("kind", ["step", "doublet", "forced"])
@pytest.mark.parametrize("case", [4, 5, 6])
def test_b26_meets_cal_bar_all_cases(kind, case):
    _host("B26")
    th = run(load_scenario(SCEN / f"long_{kind}_case{case}.toml"))
    kind = {"forced": "general"}.get(kind, kind)
    _check(th, kind)
    if kind != "doublet":  # the aim: a tenth of CAL's bar (doublets: see test below)
        _check(th, kind, scale=0.1)
    if kind == "step":  # issue 22: wings held, rate term in Euler axes
        assert _errors(th)[0] < 0.01


@pytest.mark.parametrize("case", [4, 5, 6])
def test_b26_doublet_peak_a_tenth_of_cal(case):
    _host("B26")
    th = run(load_scenario(SCEN / f"long_doublet_case{case}.toml"))
    e_max, _, e_after = _errors(th)
    assert e_max < 0.1 * BAR_DOUBLET_MAX_DEG
    assert e_after < 0.1 * BAR_DOUBLET_AFTER_DEG


#: stock JSBSim airplanes tried in order, with the flap setting each trims with at the
#: seed's condition; the first that trims is the stock host of the test
STOCK_HOSTS = (("c310", "approach"), ("DHC6", "up"))


def stock_scenario(path):
    """The scenario on the first stock host that trims (its own gains are designed)."""
    from vsim.core.errors import TrimError
    from vsim.core.flight import FlightCondition

    Host = _host("stock")
    for aircraft, flaps in STOCK_HOSTS:
        try:
            Host(aircraft).trim(FlightCondition(flaps=flaps))
        except TrimError:
            continue
        s = load_scenario(path, aircraft=aircraft)
        return dataclasses.replace(s, condition={**s.condition, "flaps": flaps})
    pytest.fail(f"no stock host of {STOCK_HOSTS} trims at the seed's condition")


# the step in the fast lane; the doublet and the forced input fly the same host and gains
@pytest.mark.parametrize("kind", ["step", pytest.param("doublet", marks=pytest.mark.slow),
                                  pytest.param("forced", marks=pytest.mark.slow)])
def test_stock_host_meets_cal_bar_with_its_own_gains(kind):
    s = stock_scenario(SCEN / f"long_{kind}_case6.toml")
    th = run(s)
    _check(th, {"forced": "general"}.get(kind, kind))
    b26 = run(load_scenario(SCEN / f"long_{kind}_case6.toml"))
    assert th.meta.gains["k_q"] != pytest.approx(b26.meta.gains["k_q"], rel=0.1)


def _alpha_from_path(th, who, l_alpha, l_v):
    """alpha from alpha_dot = q - L_alpha alpha - L_V dV along the logged q and V."""
    dt = th.meta.dt_s
    q = np.radians(th[f"{who}/q_deg_s"])
    dv = th[f"{who}/vt_fps"] - th[f"{who}/vt_fps"][0]
    a, out = 0.0, np.empty(q.size)
    for k in range(q.size):
        out[k] = a
        a += dt * (q[k] - l_alpha * a - l_v * dv[k])
    return np.degrees(out)


def test_b26_fig11_explained_by_lift_slopes():
    _host("B26")
    from vsim.sim.runner import prepare

    s = load_scenario(SCEN / "long_fig11.toml", duration_s=20.0)
    st = prepare(s)
    lin = st.host.linearize()
    st.host.reset()
    ia, iv = lin.find_state("alpha_rad"), lin.find_state("vt_fps")
    ja, jv = st.model.find_state("alpha_rad"), st.model.find_state("dV_fps")
    la_host, la_model = -lin.A[ia, ia], -st.model.A[ja, ja]
    # seed 001 Sec. 2: "the B-26 lift curve slope (L_alpha) is twice that of the C-5A"
    assert 1.7 < la_host / la_model < 2.4
    th = run(s, setup=st)
    fig11_finding(th, (1.3, 2.4))
    # the alpha each airplane needs for the same theta is what its own lift slope gives
    paths = (("model", la_model, -st.model.A[ja, jv]), ("host", la_host, -lin.A[ia, iv]))
    for who, la, lv in paths:
        a = th[f"{who}/alpha_deg"] - th[f"{who}/alpha_deg"][0]
        pred = _alpha_from_path(th, who, la, lv)
        assert np.abs(a - pred).max() < 0.2 * np.abs(a).max()


def test_b26_same_seed_same_numbers():
    _host("B26")
    s = load_scenario(SCEN / "long_forced_case5.toml", duration_s=8.0)
    a, b = run(s), run(s)
    for name in a.names:
        assert np.array_equal(a[name], b[name]), name


def test_b26_fig11_wings_held_by_the_scripted_leveler():
    """Without the leveler the B-26 spirals to -17.6 deg of bank by 60 s of Figure 11."""
    _host("B26")
    th = run(load_scenario(SCEN / "long_fig11.toml"))
    assert th.complete, th.failure
    assert th.meta.wing_leveler["on"] is True
    assert np.abs(th["host/phi_deg"]).max() < 1.0


TURN_45 = """
[scenario]
name = "turn45"
duration_s = 40.0
[long]
config = "BASE"
turn_coupling = true
turn_trims = true
[lat]
wing_leveler = true
bank_hold_deg = 45.0
[safety]
phi_max_deg = 60.0
"""


def test_b26_follows_theta_through_a_45_deg_banked_turn(tmp_path):
    """The bank hold rolls to 45 deg and holds it 30 s; theta is followed in Euler axes.

    The old law's rate term compared the model's q with the host's body q (6 deg/s of
    it in this turn at constant theta): 2.06 deg of theta error held. Issue 22's bar,
    0.02 deg, is judged on the held turn and on the whole run from the wheel input on
    (the leveler's wheel, t = 0), roll-in included: with the steady turn's elevator
    from the host's turn trims and the roll-in's couplings (``turn_trims``,
    ``turn_coupling``, docs/longitudinal_vss.md) the integral has little left to wind.
    The roll-in must still be the leveler's: 44 deg within 10 s.
    """
    _host("B26")
    p = tmp_path / "turn45.toml"
    p.write_text(TURN_45, encoding="utf-8")
    th = run(load_scenario(p))
    assert th.complete, th.failure
    assert not th.events_of("disengage")
    phi = th["host/phi_deg"]
    held = th.t_s >= th.t_s[np.argmax(phi > 44.0)]
    assert th.t_s[held][0] < 10.0
    assert th.t_s[held][-1] - th.t_s[held][0] > 30.0
    assert np.all(np.abs(phi[held] - 45.0) < 3.0)
    err = np.abs(th["error/theta_deg"])
    assert err[held].max() < 0.02
    assert err[th.t_s >= 0.0].max() < 0.02
