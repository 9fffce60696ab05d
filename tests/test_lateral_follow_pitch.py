"""Pitch mode's explicit lateral follower, aileron and rudder (``[vss] lateral =
"explicit"``, vsim.vss.lateral_follow with two commands, docs/lateral_vss.md): the 2 x 2
inverse against the classic stand-in's closed forms, zero following error on a known
host, what the host's own side-force equation leaves, the compiled step, the scenario's
default and bad values, and the ILS lateral bars on the B26."""

from __future__ import annotations

from dataclasses import replace

import control as ct
import numpy as np
import pytest
from conftest import follower_closed_loop, write_scenario

from vsim.cli.main import main
from vsim.core.errors import ConfigError, VsimError
from vsim.core.flight import FlightCondition
from vsim.host.linear_host import LinearAirplane, LinearHost
from vsim.sim.scenario import load_scenario, vss_lateral_of
from vsim.vss import lateral_follow as lf
from vsim.vss.gain_design import target_model

DT_S = 1.0 / 120.0


def _classic() -> ct.StateSpace:
    host = LinearHost("linear")
    host.trim(FlightCondition())
    return host.linearize()


def test_the_two_command_inverse_is_the_stand_ins_p_and_r_control_matrix():
    """Rows p-dot, r-dot per aileron and rudder: the stand-in's own derivatives (its
    0.05 s servos residualized); no control sets beta-dot, so its column is zero."""
    inv = lf.lateral_inverse(_classic(), lf.TWO_COMMANDS)
    ap = LinearAirplane()
    b = np.array([[ap.L_da, ap.L_dr], [ap.N_da, ap.N_dr]])
    assert inv.n_commands == 2 and inv.rows == [1, 2]
    assert np.allclose(inv.b_eff[1:3], b, rtol=0.0, atol=1e-12)
    closed = np.linalg.inv(b)  # the 2 x 2's closed form
    assert np.allclose(inv.b_inv[:, 1:], closed, rtol=1e-12, atol=0.0)
    assert np.all(inv.b_inv[:, 0] == 0.0)
    assert inv.lead_s == pytest.approx([ap.servo_tau_s] * 2, rel=1e-9)
    assert inv.a_eff[0, 0] == pytest.approx(ap.Y_beta, abs=1e-12)


def _known_host(target, side_force_row: str) -> ct.StateSpace:
    """A host without servos or side force: the classic stand-in's moment rows, its bank
    kinematics the model's, and its side-force row the model's (``"model"``) or its own
    (``"own"``, Y_beta -0.2 against the C-5A's)."""
    inv = lf.lateral_inverse(_classic(), lf.TWO_COMMANDS)
    A = inv.a_eff.copy()
    C, Am = np.asarray(target.C, float), np.asarray(target.A, float)
    A[3] = (C[3] @ Am) @ C.T  # phi-dot = p + tan(theta0) r
    if side_force_row == "model":
        A[0] = (C[0] @ Am) @ C.T
    return ct.ss(A, inv.b_eff, np.eye(4), np.zeros((4, 2)), states=list(lf.HOST_STATES),
                 inputs=list(lf.TWO_COMMANDS), outputs=list(lf.HOST_STATES))


def _errors(side_force_row: str) -> tuple[np.ndarray, np.ndarray]:
    """Host and follower flown together from rest (closed form,
    :func:`conftest.follower_closed_loop`): the errors (beta, p, r, phi
    model less host, rad) and the model's outputs."""
    target = target_model("T")
    if side_force_row == "model":  # and no side force of the model's surfaces (Y_dr):
        B = np.array(target.B, float)  # the host's own surfaces give it none either
        B[int(np.argmax(np.abs(np.asarray(target.C, float)[0])))] = 0.0
        target = replace(target, B=B)
    host = _known_host(target, side_force_row)
    d = lf.design_lateral_follower(host, target, DT_S, DT_S, (0.0, 0.0), (1.0, 1.0), "T",
                                   lf.TWO_COMMANDS)
    assert np.allclose(d.inverse.lead_s, 0.0) and d.k_e.shape == (2, 4)
    return follower_closed_loop(target, host, d)


def test_two_commands_give_a_host_with_the_models_side_force_the_model_exactly():
    """The host's side-force row the model's (and the model's surfaces without side
    force, as the host's): the error dynamics have no input, and
    beta, p, r and phi follow to numerical precision (a feedforward wrong by one part in
    a thousand would leave errors of order 1e-5 rad)."""
    err, model = _errors("model")
    assert np.max(np.abs(model[3])) > 0.05 and np.max(np.abs(model[1])) > 0.02
    assert np.max(np.abs(err)) < 1e-9


def test_two_commands_leave_the_hosts_own_side_force_equation():
    """With its own Y_beta the host's beta departs from the model's (nothing sets
    beta-dot), and through L_beta and N_beta p and r carry a residue the feedback
    holds small: what explicit following without side force leaves."""
    err, model = _errors("own")
    beta_peak = np.max(np.abs(model[0]))
    assert np.max(np.abs(err[0])) > 0.01 * beta_peak  # not followed exactly
    assert np.max(np.abs(err[1:])) > 1e-6
    assert np.max(np.abs(err[1])) < 0.2 * np.max(np.abs(model[1]))
    assert np.max(np.abs(err[3])) < 0.2 * np.max(np.abs(model[3]))


def test_the_compiled_step_flies_two_commands_with_no_side_force():
    target = target_model("T")
    d = lf.design_lateral_follower(_classic(), target, DT_S, 4 * DT_S, (0.01, -0.02),
                                   (3.0, 4.0), "T", lf.TWO_COMMANDS)
    assert np.max(d.closed_loop_poles.real) < 0.0
    P, S0 = lf.pack_follower(d)
    rng = np.random.default_rng(5)
    nx = d.phi.shape[0]
    x = rng.normal(0.0, 0.02, nx)
    host = rng.normal(0.0, 0.02, 5)  # beta, p, r, phi, q
    S0[lf.LF_S_X:lf.LF_S_X + nx] = x
    S0[lf.LF_S_W_PREV:lf.LF_S_W_PREV + 2] = (0.02, -0.012)  # the surfaces a step ago
    w = np.array([0.03, -0.01, 0.0, 0.0, 0.0])
    e = np.asarray(target.C, float) @ x - host[:4]
    u = d.k_x @ x + d.k_w @ w + d.k_q * host[4] + d.k_e @ e
    u += d.k_wd @ np.array([0.01, 0.002])  # the surfaces' direct terms led
    assert np.max(np.abs(d.k_wd)) > 0.0
    for step in (lf.follower_step, getattr(lf.follower_step, "py_func", lf.follower_step)):
        S = S0.copy()
        ail, rud, sf = step(True, *host, 0.03, -0.01, P, S)
        assert [ail, rud] == pytest.approx([0.01 + u[0], -0.02 + u[1]], abs=1e-12)
        assert sf == 0.0
        assert S[lf.LF_S_W_PREV:lf.LF_S_W_PREV + 2] == pytest.approx([0.03, -0.01])


def test_pitch_modes_default_is_still_response_feedback(tmp_path):
    path = write_scenario(tmp_path, '[scenario]\n[lat]\nlaw = "feedback"\n')
    sc = load_scenario(path)
    assert sc.vss_mode == "pitch" and sc.vss_lateral == "response"
    assert vss_lateral_of(sc) == "response"
    assert load_scenario(path, vss_mode="six_dof").vss_lateral == "explicit"
    from vsim.sim import runner

    st = runner.prepare(sc)
    assert st.lateral_follow is None and st.six_dof is None
    assert st.meta.lateral_follow is None and not st.meta.lateral_flown_in_loop


@pytest.mark.parametrize("value", ['"x"', "1"])
def test_a_bad_lateral_in_pitch_mode_is_one_line(tmp_path, value, capsys):
    path = write_scenario(tmp_path, f"[scenario]\n[vss]\nlateral = {value}\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and "vss.lateral" in msg
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    err_lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err_lines) == 1 and "vss.lateral" in err_lines[0]


def test_explicit_without_the_feedback_law_is_one_line(tmp_path):
    path = write_scenario(tmp_path, '[scenario]\n[lat]\nlaw = "direct"\n'
                          '[vss]\nlateral = "explicit"\n')
    from vsim.sim import runner

    with pytest.raises(VsimError) as err:
        runner.prepare(load_scenario(path))
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and 'lat.law = "feedback"' in msg


_WHEEL_RUN = """
[scenario]
duration_s = 10.0
[lat]
law = "feedback"
config = "T"
[inputs]
kind = "general"
wheel_deg = { type = "doublet", amplitude = 10.0, t_s = 1.0, width_s = 1.5 }
[vss]
lateral = "explicit"
"""


def test_the_classic_stand_in_follows_a_wheel_doublet_in_pitch_mode(tmp_path):
    """Flown in the one loop on the classic stand-in (no side force): the model flies
    in the loop (``model/`` logged), p and phi within a tenth of Part 60's bars."""
    from vsim.analysis.metrics import load_tolerances, mismatch
    from vsim.sim import runner

    th = runner.run(load_scenario(write_scenario(tmp_path, _WHEEL_RUN)))
    assert th.complete and "explicit lateral follower (pitch mode" in th.meta.lateral_reference
    assert th.meta.lateral_follow["commands"] == list(lf.TWO_COMMANDS)
    from vsim.outputs.report import lateral_in_loop

    assert th.meta.lateral_in_loop is True and lateral_in_loop(th)  # the report says so
    bars = load_tolerances()["following"]
    assert np.max(np.abs(th.signals["model/phi_deg"])) > 2.0  # the model banks
    assert np.max(np.abs(mismatch(th, "p_deg_s"))) < 0.1 * bars["p_error_max_deg_s"]["part60"]
    assert np.max(np.abs(mismatch(th, "phi_deg"))) < 0.1 * bars["phi_error_max_deg"]["part60"]


# slow: 120 s of the shipped ILS approach on the B26 with its trims and designs (about
# 60 s); the closed-form tests above check the same law's algebra
@pytest.mark.slow
def test_the_b26_ils_approach_meets_the_lateral_bars_with_explicit_following():
    """scenarios/ils_standard.toml (F/T, moderate turbulence) in pitch mode with
    ``[vss] lateral = "explicit"``, its first 120 s: the model flown in the loop, roll
    rate and bank within Part 60's bars (the response feedback misses both there: 3.72
    deg/s and 11.9 deg over the pass, docs/lateral_vss.md)."""
    from vsim.analysis.metrics import load_tolerances, mismatch
    from vsim.core.paths import scenarios_dir
    from vsim.sim import runner

    sc = load_scenario(scenarios_dir() / "ils_standard.toml")
    assert vss_lateral_of(sc) == "response"  # as shipped
    th = runner.run(replace(sc, vss_lateral="explicit", duration_s=120.0))
    assert th.complete and "explicit lateral follower (pitch mode" in th.meta.lateral_reference
    engaged = th.signals["vss/engaged"] > 0.5
    assert engaged.sum() > 0.8 * engaged.size
    bars = load_tolerances()["following"]
    for q, bar in (("p_deg_s", "p_error_max_deg_s"), ("phi_deg", "phi_error_max_deg")):
        err = np.max(np.abs(mismatch(th, q)[engaged]))
        assert err < bars[bar]["part60"], (q, err)
    assert np.max(np.abs(th.signals["host/phi_deg"][engaged])) > 5.0  # a real approach


# slow: scenarios/freq_roll.toml flown on the B26 (189 s: three 63 s periods of a 20-tone
# wheel multisine), about 90 s; the closed forms above check the law itself
@pytest.mark.slow
def test_freq_roll_with_explicit_following_is_inside_muad_with_half_its_margin():
    """Issue 22's roll bar: inside MUAD over 0.1-10 rad/s with at least 50 % of the
    envelope's margin left. Measured 24 Dec 2026 against the model flown in the loop
    (the reference the host followed, its spiral's drift included): phi 95 %, p 89 %;
    with CAL's response feedback p 52 %, phi -13 %."""
    import dataclasses

    from conftest import SCENARIOS

    from vsim.analysis.freq import analyse_history
    from vsim.sim import runner

    sc = load_scenario(SCENARIOS / "freq_roll.toml")
    assert sc.vss_mode == "pitch" and sc.vss_lateral == "response"  # shipped: CAL's law
    th = runner.run(dataclasses.replace(sc, vss_lateral="explicit"))
    assert th.complete and th.meta.lateral_flown_in_loop
    res = analyse_history(th)
    assert "flown in the loop" in res["model_reference"]
    for name in ("phi_deg", "p_deg_s"):
        muad = res["quantities"][name]["muad"]
        assert muad["covered"] and muad["coherence_min"] >= 0.95, name
        assert muad["margin_min"] >= 0.5, (name, muad["margin_min"])


# slow: Figs. 15-17's pulse flown on the B26 (25 s), about 20 s
@pytest.mark.slow
def test_figs_15_17_at_full_size_keep_the_bank_within_part_60_when_explicit():
    """Issue 22: Figs. 15-17 at full size (CAL's 15 deg wheel pulse, the bank near
    30 deg) within Part 60 2.d.4's 2 deg of bank. CAL's response feedback misses it
    (3.77 deg: it matches the modes, not the response); the explicit follower measured
    0.49 deg on 24 Dec 2026, roll rate 0.50 deg/s (2.d.2: 2 deg/s)."""
    import dataclasses

    from conftest import SCENARIOS

    from vsim.sim import runner

    sc = load_scenario(SCENARIOS / "lat_fig15_17_aileron.toml")
    th = runner.run(dataclasses.replace(sc, vss_lateral="explicit"))
    assert th.complete and th.meta.lateral_flown_in_loop and not th.events_of("disengage")
    phi_m = np.asarray(th["model/phi_deg"])
    assert np.max(np.abs(phi_m - phi_m[0])) > 25.0  # full size: the model banks ~30 deg
    assert np.max(np.abs(th["error/phi_deg"])) < 2.0
    assert np.max(np.abs(th["error/p_deg_s"])) < 2.0
