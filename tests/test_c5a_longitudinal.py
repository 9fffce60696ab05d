"""C-5A longitudinal model: the published schedule, the synthesis, signs, outputs."""

import math

import control as ct
import numpy as np
import pytest

from vsim.core.errors import ConfigError, VsimError
from vsim.core.modes import find_mode, longitudinal_modes
from vsim.core.paths import models_dir
from vsim.targets.c5a import long_config, long_config_names
from vsim.targets.longitudinal import (
    FREE_TERMS,
    INPUTS,
    OUTPUTS,
    STATES,
    c5a_longitudinal,
    long_derivatives,
)

# seed-notes.md (checked from seed 001's Sec. 2 constants and p. 18 schedule):
# f_nsp cps -> omega_sp, zeta_sp, omega_p, zeta_p of the published set, taken literally.
PUBLISHED = {
    "K": (0.409, 0.695, 0.189, 0.048),  # 0.064 cps
    "BASE": (0.638, 0.707, 0.186, 0.014),  # 0.10 cps
    "F": (1.048, 0.708, 0.187, -0.003),  # 0.16 cps
}


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_published_set_reproduces_seed_notes_table(name):
    modes = longitudinal_modes(c5a_longitudinal(name, "published"))
    sp, ph = find_mode(modes, "short_period"), find_mode(modes, "phugoid")
    got = (sp.omega_n_rad_s, sp.zeta, ph.omega_n_rad_s, ph.zeta)
    for g, want in zip(got, PUBLISHED[name], strict=True):
        assert round(g, 3) == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("name", long_config_names())
def test_synthesized_hits_table_ii_targets(name):
    cfg = long_config(name)
    modes = longitudinal_modes(c5a_longitudinal(name))
    sp, ph = find_mode(modes, "short_period"), find_mode(modes, "phugoid")
    # Table II: f_nsp (cps), zeta_sp 0.7; Sec. 2 text: phugoid 0.19 rad/s, zeta_p 0.05.
    assert sp.omega_n_rad_s == pytest.approx(2 * math.pi * cfg.f_nsp_cps, abs=1e-6)
    assert sp.zeta == pytest.approx(0.7, abs=1e-6)
    assert ph.omega_n_rad_s == pytest.approx(0.19, abs=1e-6)
    assert ph.zeta == pytest.approx(0.05, abs=1e-6)
    assert len(modes) == 2


def test_synthesis_changes_only_free_pitch_terms_and_stays_near_published():
    for name in ("F", "BASE", "K"):
        pub = long_derivatives(name, "published").as_dict()
        syn = long_derivatives(name, "synthesized").as_dict()
        for k, v in pub.items():
            if k in FREE_TERMS:
                assert syn[k] != v
                # the printed row is already close; the least change stays close
                assert abs(syn[k] - v) <= 0.8 * abs(v)
            elif k not in ("set_name", "source"):
                assert syn[k] == v, k
        assert syn["m_de"] == pub["m_de"]


def test_names_and_shapes():
    sys = c5a_longitudinal("BASE")
    assert list(sys.state_labels) == STATES
    assert list(sys.input_labels) == INPUTS
    assert list(sys.output_labels) == OUTPUTS
    assert sys.find_state("theta_rad") == 2


def test_elevator_sign_nose_down_and_load_factor_sign():
    # docs/conventions.md: delta_e positive trailing edge down -> nose down,
    # n_z positive up.
    sys = c5a_longitudinal("F")
    t = np.linspace(0, 5, 501)
    r = ct.forced_response(sys, t, np.vstack([np.full_like(t, 0.01), 0 * t]))
    y = dict(zip(OUTPUTS, r.outputs, strict=True))
    assert y["theta_rad"][-1] < 0 and y["q_rad_s"][50] < 0
    # Tail lift acts first (z_de < 0: upward force), then the nose-down pitch unloads.
    assert y["n_z_g"][1] > 0
    assert y["n_z_g"][-1] < 0


def test_load_factor_matches_the_z_force_equation():
    """n_z from the output row equals -(V0/g)(z_ad alpha' - z_td q - z_th th + z_Vd V')."""
    d = long_derivatives("H")
    sys = c5a_longitudinal("H")
    rng = np.random.default_rng(7)
    for _ in range(5):
        x = rng.normal(size=4) * np.array([5.0, 0.02, 0.02, 0.01])
        u = rng.normal(size=2) * np.array([0.02, 1.0])
        xdot = sys.A @ x + sys.B @ u
        nz = (sys.C @ x + sys.D @ u)[OUTPUTS.index("n_z_g")]
        rhs = d.z_alphadot * xdot[1] - d.z_thetadot * x[3] - d.z_theta * x[2] + d.z_Vdot * xdot[0]
        assert nz == pytest.approx(-(d.V0_fps / d.g_fps2) * rhs, rel=1e-12, abs=1e-15)


def test_kinematic_outputs():
    sys = c5a_longitudinal("BASE")
    x = np.array([3.0, 0.01, 0.03, 0.002])
    y = dict(zip(OUTPUTS, sys.C @ x, strict=True))
    assert y["gamma_rad"] == pytest.approx(0.02)
    assert y["h_dot_fps"] == pytest.approx(206.0 * 0.02)  # V0 = 206 ft/s (seed 001 Sec. 2)
    assert y["dV_fps"] == 3.0


def test_thrust_accelerates_along_path():
    sys = c5a_longitudinal("BASE")
    assert sys.B[0, 1] == 1.0  # dV' = ... + a_T (App. I "Note")


def test_bad_derivative_set_name():
    with pytest.raises(VsimError, match="valid: synthesized, published"):
        c5a_longitudinal("F", "literal")


def test_unknown_config_via_model_builder():
    with pytest.raises(VsimError, match="valid: D, F"):
        c5a_longitudinal("Y")


def test_missing_schedule_row_is_config_error(tmp_path):
    text = (models_dir() / "c5a" / "longitudinal.toml").read_text()
    text = text.replace("f_nsp_cps = 0.16\nm_alpha = -0.972", "f_nsp_cps = 0.17\nm_alpha = -0.972")
    f = tmp_path / "long.toml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=r"no \[\[schedule\]\] row for f_nsp_cps = 0.16"):
        c5a_longitudinal("F", path=f)


def test_missing_constant_is_config_error(tmp_path):
    text = (models_dir() / "c5a" / "longitudinal.toml").read_text()
    f = tmp_path / "long.toml"
    f.write_text(text.replace("m_q_per_s = -0.284", "# m_q lost"))
    with pytest.raises(ConfigError, match=r"\[constants\]: missing field 'm_q_per_s'"):
        c5a_longitudinal("F", path=f)
