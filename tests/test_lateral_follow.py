"""The explicit lateral follower of the six_dof mode (vsim.vss.lateral_follow, docs/six_dof.md):
its inverse against the linear stand-in's closed forms, zero following error on a known
host, the compiled step against the design's matrices, and the scenario's bad values."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from conftest import follower_closed_loop, write_scenario

from vsim.cli.main import main
from vsim.core.errors import ConfigError
from vsim.core.flight import FlightCondition
from vsim.host.linear_host import DLC_AIRPLANE, LinearHost
from vsim.sim.scenario import load_scenario
from vsim.vss import lateral_follow as lf
from vsim.vss.gain_design import target_model

DT_S = 1.0 / 120.0


def _stand_in() -> ct.StateSpace:
    host = LinearHost("linear_dlc")
    host.trim(FlightCondition())
    return host.linearize()


def test_the_inverse_is_the_stand_ins_lateral_control_matrix():
    """Rows beta-dot, p-dot, r-dot per aileron, rudder, side force (the stand-in's own
    derivatives, its 0.05 s servos residualized), and each command's lag."""
    inv = lf.lateral_inverse(_stand_in())
    ap = DLC_AIRPLANE
    b = np.array([[0.0, 0.0, ap.Y_sf], [ap.L_da, ap.L_dr, ap.L_sf], [ap.N_da, ap.N_dr, ap.N_sf]])
    assert np.allclose(inv.b_eff[:3], b, rtol=0.0, atol=1e-12)
    assert np.allclose(inv.b_inv @ b, np.eye(3), atol=1e-12)
    assert inv.lead_s == pytest.approx([ap.servo_tau_s] * 3, rel=1e-9)
    assert inv.a_eff[0, 0] == pytest.approx(ap.Y_beta, abs=1e-12)


def _known_host(target) -> ct.StateSpace:
    """A host without servos whose lateral block is the stand-in's, its bank kinematics
    the model's (phi-dot is not one of the rows the inverse sets)."""
    inv = lf.lateral_inverse(_stand_in())
    A = inv.a_eff.copy()
    C = np.asarray(target.C, float)
    A[3] = (C[3] @ np.asarray(target.A, float)) @ C.T  # phi-dot = p + tan(theta0) r
    return ct.ss(A, inv.b_eff, np.eye(4), np.zeros((4, 3)), states=list(lf.HOST_STATES),
                 inputs=list(lf.COMMANDS), outputs=list(lf.HOST_STATES))


def test_the_follower_gives_a_known_host_the_model_to_numerical_precision():
    """Closed form: host ``x_dot = A x + G g + B u`` and the model flown together, the
    follower's commands from the model's state and inputs; from rest, with a wheel
    doublet, a pedal step and a side gust, the following error stays at zero, since its
    dynamics ``e_dot = (A - B K) e`` have no input. A feedforward wrong by one part in a
    thousand would leave errors of order 1e-5 rad here."""
    target = target_model("T")
    host = _known_host(target)
    d = lf.design_lateral_follower(host, target, DT_S, DT_S, (0.0, 0.0), (1.0, 1.0), "T")
    assert np.allclose(d.inverse.lead_s, 0.0)  # no servos: no lead
    err, model = follower_closed_loop(target, host, d)
    assert np.max(np.abs(model[3])) > 0.05  # the model banks (rad): a real test
    assert np.max(np.abs(err)) < 1e-9


def test_the_compiled_step_is_the_designs_law():
    """``follower_step`` (compiled, and as plain Python) against the design's matrices:
    ``u = K_x x + K_w w + K_q dq + K_e e`` and the model's ZOH step."""
    target = target_model("T")
    d = lf.design_lateral_follower(_stand_in(), target, DT_S, 4 * DT_S, (0.01, -0.02),
                                   (3.0, 4.0), "T")
    rng = np.random.default_rng(3)
    P, S0 = lf.pack_follower(d)
    nx = d.phi.shape[0]
    x = rng.normal(0.0, 0.02, nx)
    ref = rng.normal(0.0, 0.01, 4)
    gust = rng.normal(0.0, 0.01, 3)
    host = rng.normal(0.0, 0.02, 5)  # beta, p, r, phi, q
    da, dr = 0.03, -0.01
    S0[lf.LF_S_X:lf.LF_S_X + nx] = x
    S0[lf.LF_S_GUST:lf.LF_S_GUST + 3] = gust
    S0[lf.LF_S_REF:lf.LF_S_REF + 4] = ref
    S0[lf.LF_S_Q0] = 0.004
    w = np.array([da, dr, *gust])
    ym = np.asarray(target.C, float) @ x
    ym[0] += gust[0]  # the model's sideslip through the air, as the host's vane
    e = ym - (host[:4] - ref)
    u = d.k_x @ x + d.k_w @ w + d.k_q * (host[4] - 0.004) + d.k_e @ e
    for step in (lf.follower_step, getattr(lf.follower_step, "py_func", lf.follower_step)):
        S = S0.copy()
        ail, rud, sf = step(True, *host, da, dr, P, S)
        assert [ail, rud, sf] == pytest.approx([0.01 + u[0], -0.02 + u[1], u[2]], abs=1e-12)
        assert S[:nx] == pytest.approx(d.phi @ x + d.gamma @ w, abs=1e-12)
        logged = S[lf.LF_S_SIG:lf.LF_S_SIG + 4]
        assert logged == pytest.approx(np.degrees(ref + ym), abs=1e-10)


def test_the_feedback_is_stable_on_the_stand_in_with_its_servos_and_delays():
    d = lf.design_lateral_follower(_stand_in(), target_model("T"), DT_S, 4 * DT_S,
                                   (0.0, 0.0), (1.0, 1.0), "T")
    assert np.max(d.closed_loop_poles.real) < -0.5  # 1/s: no slow error left
    assert d.as_dict()["law"] == "explicit"


@pytest.mark.parametrize("value", ['"x"', "1"])
def test_a_bad_lateral_is_one_line_naming_the_file_and_the_allowed_values(tmp_path, value,
                                                                          capsys):
    path = write_scenario(tmp_path, f'[scenario]\n[vss]\nmode = "six_dof"\nlateral = {value}\n')
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and "vss.lateral" in msg
    if value == '"x"':
        assert "explicit, response" in msg
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    err_lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err_lines) == 1 and "vss.lateral" in err_lines[0]


def test_the_default_is_explicit_and_response_is_kept(tmp_path):
    path = write_scenario(tmp_path, '[scenario]\n[vss]\nmode = "six_dof"\n')
    assert load_scenario(path).vss_lateral == "explicit"
    path = write_scenario(tmp_path, '[scenario]\n[vss]\nlateral = "response"\n', "r.toml")
    assert load_scenario(path).vss_lateral == "response"
    assert math.isfinite(lf.ERROR_SCALE[0])


_WHEEL_RUN = """
[scenario]
duration_s = 10.0
[host]
aircraft = "linear_dlc"
[long]
config = "F"
[lat]
law = "feedback"
config = "T"
[inputs]
kind = "general"
wheel_deg = { type = "doublet", amplitude = 20.0, t_s = 1.0, width_s = 1.5 }
pedal_in = { type = "step", amplitude = 0.5, t_s = 5.0 }
[vss]
mode = "six_dof"
lateral = "LATERAL"
"""


def _part60(metric: str) -> float:
    from vsim.analysis.metrics import load_tolerances

    return float(load_tolerances()["following"][metric]["part60"])


# slow: two 10 s flights with the lateral gain design (about 10 s); the closed-form
# test above checks the same law's algebra
@pytest.mark.slow
def test_the_stand_in_follows_a_wheel_doublet_and_a_pedal_step(tmp_path):
    """On linear_dlc, 20 deg of wheel doublet then half a pedal: the explicit follower
    holds p and phi within a tenth of Part 60 (its servos' 0.05 s lag led), and beta and
    r within a tenth of what the response feedback with Y_beta matching leaves."""
    from vsim.analysis.metrics import mismatch
    from vsim.sim import runner

    err = {}
    for law in ("explicit", "response"):
        path = write_scenario(tmp_path, _WHEEL_RUN.replace("LATERAL", law), f"{law}.toml")
        th = runner.run(load_scenario(path))
        assert th.complete
        err[law] = {q: float(np.max(np.abs(mismatch(th, q)))) for q in
                    ("beta_deg", "p_deg_s", "r_deg_s", "phi_deg")}
        assert ("explicit lateral follower" in th.meta.lateral_reference) == (law == "explicit")
    ex, rs = err["explicit"], err["response"]
    assert ex["p_deg_s"] < 0.1 * _part60("p_error_max_deg_s")
    assert ex["phi_deg"] < 0.1 * _part60("phi_error_max_deg")
    assert ex["beta_deg"] < 0.1 * rs["beta_deg"] and ex["r_deg_s"] < 0.1 * rs["r_deg_s"]
