"""Feel system: stick gearing and spring from Table II gradients (seed 001)."""

import control as ct
import numpy as np
import pytest

from vsim.core.errors import ConfigError
from vsim.core.units import G_SEED_FPS2
from vsim.targets.c5a import long_config
from vsim.targets.longitudinal import c5a_longitudinal
from vsim.vss.feel import COMPLIANCE_FRACTION, elevator_feel, short_period_steady_state


def _speed_held(model: ct.StateSpace) -> ct.StateSpace:
    """The model with dV frozen and the slow theta terms removed (the 'per g' definition)."""
    A = np.array(model.A, dtype=float)
    B = np.array(model.B, dtype=float)
    iv, ith = model.find_state("dV_fps"), model.find_state("theta_rad")
    A[iv, :] = 0.0
    B[iv, :] = 0.0
    A[:, iv] = 0.0
    A[:, ith] = 0.0
    return ct.ss(A, B, model.C, model.D, states=model.state_labels,
                 inputs=model.input_labels, outputs=model.output_labels)


@pytest.mark.parametrize("name", ["K", "BASE", "F", "S", "I"])
def test_steady_pull_gives_table_ii_gradients(name):
    # Table II (seed 001, Sec. 5): K, BASE, F 100 lb/g & 8 in/g; S 100 lb/g & 2 in/g;
    # I 60 lb/g & 2 in/g
    table_ii = {"K": (100, 8), "BASE": (100, 8), "F": (100, 8), "S": (100, 2), "I": (60, 2)}
    lb_g, in_g = table_ii[name]
    cfg = long_config(name)
    assert (cfg.stick_force_lb_per_g, cfg.stick_travel_in_per_g) == (lb_g, in_g)
    model = c5a_longitudinal(cfg)
    feel = elevator_feel(model, cfg.stick_travel_in_per_g, cfg.stick_force_lb_per_g)
    # time simulation of the speed-held model: a steady pull of in_g/2 inches settles at
    # 0.5 g (a full g at 8 in/g is beyond the 6 in stick travel)
    held = _speed_held(model)
    t = np.arange(0.0, 60.0 / cfg.omega_sp_rad_s, 0.01)
    de = feel.model_elevator_rad(0.5 * in_g) * np.ones_like(t)
    y = ct.forced_response(held, t, np.vstack([de, 0 * t])).outputs
    nz = y[model.output_labels.index("n_z_g")]
    assert nz[-1] == pytest.approx(0.5, rel=1e-3)
    # and through seed 001's own n_z equation (Sec. 2): dn_z = -(V0/g)(z_alpha alpha + z_de de)
    # with z_alpha = -0.3875 /s, z_de = -0.0228 (Sec. 2 list), speed held; exact (1e-14
    # here), so a model z_alpha off the seed's by a few per cent fails
    alpha = y[model.output_labels.index("alpha_rad")][-1]
    nz_seed = -(206.0 / G_SEED_FPS2) * (-0.3875 * alpha - 0.0228 * de[-1])
    assert nz_seed == pytest.approx(0.5, rel=1e-9)
    assert feel.force_at(0.5 * in_g) == pytest.approx(0.5 * lb_g)
    assert feel.lb_per_in == pytest.approx(lb_g / in_g)


def test_phugoid_washes_out_the_full_model_n_z():
    # why 'per g' is the short-period steady state: with speed free the full model's
    # n_z peaks below 1 g and decays (seed 001 Fig. 11 text: steady n_z takes very long)
    cfg = long_config("F")
    model = c5a_longitudinal(cfg)
    feel = elevator_feel(model, 8.0, 100.0)
    t = np.arange(0.0, 20.0, 0.01)
    de = feel.model_elevator_rad(4.0) * np.ones_like(t)  # 0.5 g pull
    nz = 2.0 * ct.forced_response(model, t, np.vstack([de, 0 * t])).outputs[2]
    assert 0.6 < nz.max() < 1.0
    assert nz[-1] < nz.max() - 0.2


def test_pull_is_nose_up_and_limits():
    model = c5a_longitudinal("BASE")
    feel = elevator_feel(model, 8.0, 100.0)
    assert feel.rad_per_in < 0  # pull -> trailing edge up (docs/conventions.md)
    assert feel.clip_stick(9.0) == 6.0 and feel.clip_stick(-9.0) == -6.0
    assert feel.stick_from_force(25.0) == pytest.approx(2.0)
    assert feel.stick_from_force(1000.0) == pytest.approx(6.0)  # travel stop
    stiff = elevator_feel(model, 2.0, 100.0)  # 50 lb/in: the 150 lb force limit binds first
    assert stiff.stick_from_force(1000.0) == pytest.approx(3.0)
    assert feel.model_elevator_rad(0.0, trim_deg=1.0) == pytest.approx(np.radians(1.0))


def test_short_period_steady_state_closed_form():
    # 2-state alpha/q: q_ss/de = (M_a Z_de - M_de Z_a) / (M_q Z_a - M_a)
    A = np.array([[-0.5, 1.0], [-2.0, -1.0]])
    B = np.array([[-0.05], [-3.0]])
    sys = ct.ss(A, B, [[0, 1]], [[0]], states=["alpha_rad", "q_rad_s"],
                inputs=["delta_e_rad"], outputs=["q_rad_s"])
    za, ma, mq, zd, md = -0.5, -2.0, -1.0, -0.05, -3.0
    expect = (ma * zd - md * za) / (mq * za - ma)
    assert short_period_steady_state(sys)["q_rad_s"] == pytest.approx(expect)


def test_bad_feel_kind():
    with pytest.raises(ConfigError, match="allowed: spring, compliant"):
        elevator_feel(c5a_longitudinal("BASE"), 8.0, 100.0, kind="bungee")


def test_compliant_feel_hook():
    # seed 000 linkage: Table II gradient at the engage speed; travel per g grows
    # when slower (rigid part ~ 1/V^2), force per g unchanged. The compliant share is
    # seed 000's at E = 0.535, 50 m/s (seed-notes.md, Eqs. 4, 6-7 with Table 1): rigid
    # 72.7 mm/g of 95.9, so (95.9 - 72.7) / 95.9 = 0.242; vsim rounds it to 0.24.
    share = (95.9 - 72.7) / 95.9
    assert COMPLIANCE_FRACTION == pytest.approx(share, abs=0.005)
    c = COMPLIANCE_FRACTION
    model = c5a_longitudinal("BASE")
    feel = elevator_feel(model, 8.0, 100.0, kind="compliant", vt_ref_fps=206.0)
    assert feel.in_per_g_at(206.0) == pytest.approx(8.0)
    slow = feel.in_per_g_at(180.0)
    assert slow == pytest.approx(8.0 * ((1.0 - c) * (206.0 / 180.0) ** 2 + c))
    assert feel.model_elevator_rad(2.0, vt_fps=206.0) == pytest.approx(
        elevator_feel(model, 8.0, 100.0).model_elevator_rad(2.0))
