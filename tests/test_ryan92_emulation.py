"""The Ryan 92 Case IV as the VSS's model airplane on the B-26 (docs/ryan92.md).

Bars: seed 001 Sec. 2 (pitch-angle following: |theta error| < 0.1 deg for the
synthetic step; < 1.0 deg during a pilot doublet, then "a small value", taken as
0.2 deg), and for
the lateral, the modes the B-26 can make inside its authority (the misses
measured and explained in docs/ryan92.md "Emulation on the B-26").
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from vsim.core.errors import ConfigError
from vsim.sim.scenario import load_scenario
from vsim.vss import gain_design as gd

SCEN = ROOT / "scenarios"


def _write(tmp_path: Path, long: str, lat: str = "") -> Path:
    p = tmp_path / "bad.toml"
    p.write_text(f'[scenario]\nname = "x"\n[long]\n{long}\n' + (f"[lat]\n{lat}\n" if lat else ""))
    return p


# ----------------------------------------------------------------- schema


def test_scenario_selects_ryan_case_and_names_it() -> None:
    sc = load_scenario(SCEN / "ryan92_case4_step.toml")
    assert (sc.long.model, sc.long.case, sc.long.config) == ("ryan92", "IV", "ryan92_IV")
    assert sc.lat.model == "c5a" and sc.lat.config == "C5A"
    lat = load_scenario(SCEN / "ryan92_case4_lateral.toml")
    assert (lat.lat.model, lat.lat.config) == ("ryan92", "ryan92_IV")
    # a C-5A scenario is unchanged by the new keys
    c5 = load_scenario(SCEN / "long_step_case5.toml")
    assert (c5.long.model, c5.long.config) == ("c5a", "BASE")


def test_override_sets_the_case_for_a_ryan_scenario() -> None:
    sc = load_scenario(SCEN / "ryan92_case4_step.toml", long="v")
    assert sc.long.config == "ryan92_V"


@pytest.mark.parametrize(
    ("long", "lat", "words"),
    [
        ('model = "ryan"', "", ["long.model", "c5a, ryan92"]),
        ('model = "ryan92"\ncase = "II"\nstick_in_per_g = 3.0\nstick_lb_per_g = 15.0', "",
         ["long.case", "III, IV, V"]),
        ('model = "ryan92"\ncase = "IV"', "", ["long.stick_in_per_g", "required"]),
        ('model = "ryan92"\nconfig = "K"\nstick_in_per_g = 3.0\nstick_lb_per_g = 15.0', "",
         ["long.config", "long.case"]),
        ('case = "IV"', "", ["long.case", "ryan92"]),
        ('config = "BASE"', 'model = "ryan92"\ncase = "I"', ["lat.case", "III, IV, V"]),
        ('config = "BASE"', 'model = "boeing"', ["lat.model", "c5a, ryan92"]),
    ],
)
def test_bad_model_or_case_is_one_clear_line(tmp_path: Path, long: str, lat: str,
                                             words: list[str]) -> None:
    p = _write(tmp_path, long, lat)
    with pytest.raises(ConfigError) as err:
        load_scenario(p)
    msg = str(err.value)
    assert "\n" not in msg and str(p) in msg
    for w in words:
        assert w in msg


def test_lateral_target_accepts_any_statespace_and_ryan_name() -> None:
    from vsim.targets.ryan92 import delta_a_max_rad, emulation_target

    lat = emulation_target("IV")[1]
    by_name = gd.target_model("ryan92_IV")
    by_sys = gd.target_model(lat, aileron_max_rad=0.1, rudder_max_rad=0.2)
    assert by_name.config == "ryan92_IV" and by_sys.config == lat.name
    np.testing.assert_allclose(by_name.A, by_sys.A)
    assert by_name.aileron_max_rad == pytest.approx(0.1 * delta_a_max_rad())
    # The report prints no Case IV lateral modes (Sec. 4.5.1.4's figures are lost; its text
    # gives only trends, held in test_ryan92.py): the target's characteristics are checked
    # against the eigen-decomposition of the Ryan's own state matrix, computed here.
    tgt = gd.target_characteristics(by_name)
    labels = list(lat.state_labels)
    w, vec = np.linalg.eig(np.asarray(lat.A))
    k = int(np.argmax(w.imag))
    dutch, mode = w[k], vec[:, k]
    fastest_real = min(w[np.abs(w.imag) < 1e-9].real)
    phi_beta = mode[labels.index("phi_rad")] / mode[labels.index("beta_rad")]
    assert tgt["zeta_d"] == pytest.approx(-dutch.real / abs(dutch), rel=1e-6)
    assert tgt["omega_n_d_rad_s"] == pytest.approx(abs(dutch), rel=1e-6)
    assert tgt["period_d_s"] == pytest.approx(2 * np.pi / dutch.imag, rel=1e-6)
    assert tgt["tau_r_s"] == pytest.approx(-1.0 / fastest_real, rel=1e-6)
    assert tgt["phi_beta_ratio"] == pytest.approx(abs(phi_beta), rel=1e-6)
    assert tgt["phi_beta_phase_deg"] == pytest.approx(np.degrees(np.angle(phi_beta)), abs=0.01)


# ----------------------------------------------------------------- runs on the B-26


@pytest.fixture(scope="module")
def step_setup():
    from vsim.sim.runner import prepare

    sc = load_scenario(SCEN / "ryan92_case4_step.toml")
    return sc, prepare(sc)


def _run(sc):
    from vsim.sim.runner import run

    th = run(sc)  # a fresh setup: the law's integrator is not reset between runs
    assert th.complete, th.failure
    return th


def test_step_follows_the_ryan_inside_seed_001_bar(step_setup) -> None:
    from vsim.analysis.metrics import following_metrics
    from vsim.targets.ryan92 import emulation_target

    sc, st = step_setup
    # the computer is the Ryan, not a C-5A: its short period is the Case IV model's
    # fastest pair, within 4 % of Table 4.1's |-3.71 +/- 3.54j| = 5.13 rad/s (test_ryan92.py)
    assert st.meta.long == "ryan92_IV"
    ev = np.linalg.eigvals(np.asarray(emulation_target("IV")[0].A))
    w_sp = max(abs(e) for e in ev if abs(e.imag) > 1e-9)
    assert st.meta.long_f_nsp_cps * 2 * np.pi == pytest.approx(w_sp, rel=1e-6)
    assert w_sp == pytest.approx(abs(complex(-3.71, 3.54)), rel=0.04)
    assert st.trim.vt_fps == pytest.approx(250.0, abs=0.5)
    assert abs(st.trim.gamma_deg if hasattr(st.trim, "gamma_deg") else 0.0) < 0.1
    np.testing.assert_allclose(st.model.A, emulation_target("IV")[0].A)
    th = _run(sc)
    m = following_metrics(th)
    assert [e.kind for e in th.events] == ["engage"]
    th_m = np.asarray(th["model/theta_deg"]) - th["model/theta_deg"][0]
    assert 9.0 < th_m.max() < 12.0  # 0.2 deg of Ryan elevator: ~10.6 deg of pitch
    # seed 001 Sec. 2: |theta_m - theta_a| < 0.1 deg; measured 0.029 max, 0.010 rms
    assert m["theta_error_max_deg"] < 0.1
    assert m["theta_error_rms_deg"] < 0.03
    # the 0.2 deg step already reaches the 60 deg/s servo rate limit (docs/host.md)
    rate = np.abs(np.diff(th["surfaces/elevator_deg"])) / th.meta.dt_s
    assert rate.max() > 55.0


def test_rate_limit_makes_the_error_grow_faster_than_the_input(step_setup) -> None:
    """Linear following would double the error for double the step; the rate limit does not."""
    from vsim.analysis.metrics import following_metrics
    from vsim.sim.inputs import signal_from_spec

    sc, st = step_setup
    small = replace(sc, inputs={"computer_elevator_deg": signal_from_spec(
        {"type": "step", "amplitude": -0.1, "t_s": 1.0}, "test")})
    th_small = _run(small)
    th_big = _run(sc)
    e_small = following_metrics(th_small)["theta_error_max_deg"]
    e_big = following_metrics(th_big)["theta_error_max_deg"]
    rate = np.abs(np.diff(th_small["surfaces/elevator_deg"])) / th_small.meta.dt_s
    assert rate.max() < 58.0  # the 0.1 deg step stays (just) under the limit
    assert e_big / e_small > 3.0  # measured 4.9


def test_pilot_doublet_follows_theta_but_not_n_z() -> None:
    from vsim.analysis.metrics import following_metrics
    from vsim.sim.runner import run

    sc = load_scenario(SCEN / "ryan92_case4_doublet.toml")
    th = run(sc)
    assert th.complete and [e.kind for e in th.events] == ["engage"]
    t = np.asarray(th.t_s)
    e = np.abs(np.asarray(th["error/theta_deg"]))
    end = sc.input_end_s()
    # seed 001 Sec. 2: doublet errors "approach 1.0 degree ... while the input is being
    # made", then recede "to a small value" (vsim's bar after: 0.2 deg); measured 0.029 / 0.020
    assert e[t <= end].max() < 0.1
    assert e[t > end].max() < 0.05
    assert following_metrics(th)["theta_error_rms_deg"] < 0.02
    # pitch-angle following cannot give the Ryan's flight path: its alpha_dot/alpha of
    # 2.54 /s against the B-26's L_alpha 0.94 /s leaves a third of the n_z unmatched
    nz_m = np.max(np.abs(th["model/n_z_g"]))
    assert np.max(np.abs(th["error/n_z_g"])) > 0.3 * nz_m


# 10 s of design, flight and identification; the fit itself is test_identify's, the
# design on the B-26 test_calibration's, both in the fast lane
@pytest.mark.slow
def test_lateral_modes_against_the_ryan_target() -> None:
    """Feedback gains designed for the Ryan on the B-26; modes identified from the flight."""
    from vsim.analysis import calibration as cal
    from vsim.core.identify import fit_lateral_model, modal_characteristics

    sc = load_scenario(SCEN / "ryan92_case4_lateral.toml")
    th, m = cal.run_lateral_scenario(sc)
    assert [e.kind for e in th.events] == ["engage"]
    assert not np.any(np.asarray(th["vss/aileron_saturated"]) > 0.5)
    fitted = fit_lateral_model([cal.record_of(th, "ryan92_lat")])
    ident = modal_characteristics(fitted)
    tgt = gd.target_characteristics(gd.target_model("ryan92_IV"))
    assert fitted.fit_fraction > 0.99
    # what the B-26 achieves (docs/ryan92.md): zeta .127 vs .143, period 3.53 vs 3.24 s,
    # tau_R .324 vs .298 s, phi/beta 1.70 vs 2.29 (authority-bound), phase 51 vs 54 deg
    assert ident["zeta_d"] == pytest.approx(tgt["zeta_d"], abs=0.03)
    assert ident["period_d_s"] == pytest.approx(tgt["period_d_s"], rel=0.12)
    assert ident["tau_r_s"] == pytest.approx(tgt["tau_r_s"], rel=0.12)
    assert ident["phi_beta_phase_deg"] == pytest.approx(tgt["phi_beta_phase_deg"], abs=8.0)
    # the miss: ka_beta at its authority bound holds phi/beta near 1.7 (B-26 alone 0.64)
    assert 1.5 < ident["phi_beta_ratio"] < 0.9 * tgt["phi_beta_ratio"]
    assert ident["spiral_t2_s"] < 0 and tgt["spiral_t2_s"] < 0
    # the pitch loop keeps holding the Ryan's attitude through the lateral manoeuvres
    assert np.max(np.abs(th["error/theta_deg"])) < 0.1
