"""vsim.core.modes: closed-form mode numbers, classification, host-style state names."""

import json
import math

import control as ct
import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.core.modes import (
    find_mode,
    lateral_modes,
    longitudinal_modes,
    mode_as_dict,
    normalize_name,
)
from vsim.targets.lateral import c5a_lateral
from vsim.targets.longitudinal import c5a_longitudinal


def test_oscillatory_mode_numbers_closed_form():
    # alpha' = -alpha + q, q' = -4 alpha - q: lambda = -1 +/- 2j.
    sys = ct.ss([[-1.0, 1.0], [-4.0, -1.0]], [[0.0], [1.0]], np.eye(2), 0,
                states=["alpha_rad", "q_rad_s"])
    (sp,) = longitudinal_modes(sys)
    assert sp.name == "short_period"
    assert sp.omega_n_rad_s == pytest.approx(math.sqrt(5))
    assert sp.zeta == pytest.approx(1 / math.sqrt(5))
    assert sp.period_s == pytest.approx(math.pi)
    assert sp.tau_s == pytest.approx(1.0)
    assert sp.t_half_s == pytest.approx(math.log(2))
    assert sp.t_double_s is None


def test_overdamped_short_period_is_one_mode():
    sys = ct.ss([[-3.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]], np.eye(2), 0,
                states=["alpha", "q"])
    (sp,) = longitudinal_modes(sys)
    assert sp.name == "short_period" and sp.period_s is None
    assert sp.omega_n_rad_s == pytest.approx(math.sqrt(3))
    assert sp.zeta == pytest.approx(4 / (2 * math.sqrt(3)))
    assert sp.tau_s == pytest.approx(1.0)  # the slower root


def test_divergent_real_root_has_time_to_double():
    sp = find_mode(lateral_modes(c5a_lateral("C5A")), "spiral")
    lam = sp.eigenvalues[0].real
    assert lam > 0
    assert sp.tau_s == pytest.approx(-1 / lam)
    assert sp.t_double_s == pytest.approx(math.log(2) / lam)
    assert sp.t_half_s is None


def _host_style_long(sys):
    """The C-5A model seen as a host would log it: u, w (ft/s), q and theta in
    degrees, reordered, with a 20 rad/s elevator servo and an altitude state."""
    v0 = 206.0
    # z = T x, x = [dV, alpha, theta, q]; z = [u, w, q_deg, theta_deg]
    T = np.array(
        [[1.0, 0, 0, 0], [0, v0, 0, 0], [0, 0, 0, 180 / math.pi], [0, 0, 180 / math.pi, 0]]
    )
    Ti = np.linalg.inv(T)
    A = T @ sys.A @ Ti
    b = T @ sys.B[:, [0]]
    # add servo state s (s' = 20 (cmd - s)) feeding the elevator, and h' = V0 gamma
    n = 6
    Af = np.zeros((n, n))
    Af[:4, :4] = A
    Af[:4, 4] = b[:, 0]
    Af[4, 4] = -20.0
    gamma_row = np.array([0.0, -1.0 / v0, 0.0, math.pi / 180])  # theta - alpha from z
    Af[5, :4] = v0 * gamma_row
    Bf = np.zeros((n, 1))
    Bf[4, 0] = 20.0
    names = ["velocities/u-fps", "w_fps", "q_deg_s", "theta_deg", "elevator_servo", "h_ft"]
    return ct.ss(Af, Bf, np.eye(n), 0, states=names, inputs=["elevator_cmd_rad"])


def test_host_style_longitudinal_names_classified():
    ref = longitudinal_modes(c5a_longitudinal("K"))
    got = longitudinal_modes(_host_style_long(c5a_longitudinal("K")))
    for name in ("short_period", "phugoid"):
        a, b = find_mode(ref, name), find_mode(got, name)
        assert b.omega_n_rad_s == pytest.approx(a.omega_n_rad_s, rel=1e-9)
        assert b.zeta == pytest.approx(a.zeta, rel=1e-9)
    others = [m for m in got if m.name == "other"]
    assert sorted(round(m.omega_n_rad_s, 6) for m in others) == [0.0, 20.0]


def test_close_short_period_and_phugoid_still_separated():
    # 0.064 cps: short period 0.40 rad/s, phugoid 0.19 rad/s.
    modes = longitudinal_modes(c5a_longitudinal("I"))
    assert find_mode(modes, "short_period").omega_n_rad_s == pytest.approx(0.402, abs=1e-3)
    assert find_mode(modes, "phugoid").omega_n_rad_s == pytest.approx(0.19, abs=1e-6)


def test_host_style_lateral_names_and_dutch_extras():
    sys = c5a_lateral("C5A")
    v0 = 206.0
    # states [v_fps, p_deg_s, r_rad_s, phi_deg] (heading dropped), aileron named like the host's
    T = np.diag([v0, 180 / math.pi, 1.0, 180 / math.pi])
    A = T @ sys.A[:4, :4] @ np.linalg.inv(T)
    B = T @ sys.B[:4, :]
    host = ct.ss(A, B, np.eye(4), 0, states=["v_fps", "p_deg_s", "r_rad_s", "phi_deg"],
                 inputs=["aileron_cmd_rad", "rudder_cmd_rad"])
    a = find_mode(lateral_modes(sys), "dutch_roll")
    b = find_mode(lateral_modes(host), "dutch_roll")
    for k in ("phi_beta_ratio", "phi_beta_phase_deg", "zeta_phi", "omega_phi_over_omega_d"):
        assert b.extra[k] == pytest.approx(a.extra[k], rel=1e-8)
    names = [m.name for m in lateral_modes(host)]
    assert names == ["dutch_roll", "roll", "spiral"]


def test_heading_integrator_is_other():
    modes = lateral_modes(c5a_lateral("C5A"))
    assert [m.name for m in modes] == ["dutch_roll", "roll", "spiral", "other"]
    assert modes[-1].omega_n_rad_s == 0.0


def test_missing_states_is_clear_error():
    sys = ct.ss([[-1.0]], [[1.0]], [[1.0]], 0, states=["x"])
    with pytest.raises(VsimError, match="lack an angle of attack"):
        longitudinal_modes(sys)
    with pytest.raises(VsimError, match="lack sideslip"):
        lateral_modes(sys)


def test_no_aileron_input_leaves_numerator_extras_none():
    sys = c5a_lateral("C5A")
    bare = ct.ss(sys.A, sys.B[:, [1]], sys.C, sys.D[:, [1]], states=list(sys.state_labels),
                 inputs=["rudder"])
    dr = find_mode(lateral_modes(bare), "dutch_roll")
    assert dr.extra["zeta_phi"] is None and dr.extra["phi_beta_ratio"] is not None


@pytest.mark.parametrize(
    "raw,bare",
    [("dV_fps", "v"), ("velocities/vt-fps", "vt"), ("alpha_deg", "alpha"), ("q_rad_s", "q"),
     ("dtheta", "theta"), ("delta_phi_rad", "phi"), ("beta", "beta"), ("h_ft", "h")],
)
def test_normalize_name(raw, bare):
    assert normalize_name(raw) == bare


def test_mode_as_dict_fields_json():
    modes = lateral_modes(c5a_lateral("T")) + longitudinal_modes(c5a_longitudinal("F"))
    out = [mode_as_dict(m) for m in modes]
    json.dumps(out)
    dr = out[0]
    assert dr["name"] == "dutch_roll"
    for k in ("omega_n_rad_s", "zeta", "period_s", "tau_s", "t_half_s", "phi_beta_ratio",
              "phi_beta_phase_deg", "zeta_phi", "omega_phi_over_omega_d"):
        assert k in dr
    spiral = [d for d in out if d["name"] == "spiral"][0]
    assert "t_double_s" in spiral and "t_half_s" not in spiral
    sp = [d for d in out if d["name"] == "short_period"][0]
    assert "phi_beta_ratio" not in sp
