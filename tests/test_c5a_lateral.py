"""C-5A lateral model: Table I CALCULATED from Appendix I, Table III synthesis."""

import dataclasses
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.core.modes import find_mode, lateral_modes
from vsim.targets.c5a import lat_config
from vsim.targets.lateral import (
    INPUTS,
    OUTPUTS,
    STATES,
    c5a_derivatives,
    c5a_lateral,
    delta_a_max_rad,
    lat_matrices,
    lateral_derivatives,
    listed_derivatives,
    pb2u_max,
)

# Seed 001 Table I, CALCULATED column.
TABLE_I = {
    "zeta_d": 0.1578,
    "omega_nd": 0.757,
    "omega_d": 0.7475,
    "f_cps": 0.119,
    "period_s": 8.4,
    "tau_r_s": 1.1,
    "tau_s_s": -32.6,  # divergent
    "t2_s": 22.5,
    "phi_beta": 1.22,
    "phase_deg": 68.0,
    "zeta_phi": 0.274,
    "omega_phi_over_omega_d": 0.739,
}
# Seed 001 Table III, LATERAL CHARACTERISTICS: tau_R s, (pb/2u)_MAX (row Z is lost).
TABLE_III_ROWS = {
    "N": (0.6, 0.22),
    "O": (1.4, 0.105),
    "P": (1.0, 0.14),
    "R": (0.6, 0.07),
    "T": (1.0, 0.22),
    "U": (1.4, 0.22),
    "V": (1.4, 0.14),
    "W": (1.0, 0.08),
    "X": (0.6, 0.135),
}
TABLE_III = "".join(TABLE_III_ROWS)


def table_i_numbers(sys):
    modes = lateral_modes(sys)
    dr, roll, spiral = (find_mode(modes, n) for n in ("dutch_roll", "roll", "spiral"))
    omega_d = abs(dr.eigenvalues[0].imag)
    return {
        "zeta_d": dr.zeta,
        "omega_nd": dr.omega_n_rad_s,
        "omega_d": omega_d,
        "f_cps": omega_d / (2 * math.pi),
        "period_s": dr.period_s,
        "tau_r_s": roll.tau_s,
        "tau_s_s": spiral.tau_s,
        "t2_s": spiral.t_double_s,
        "phi_beta": dr.extra["phi_beta_ratio"],
        "phase_deg": dr.extra["phi_beta_phase_deg"],
        "zeta_phi": dr.extra["zeta_phi"],
        "omega_phi_over_omega_d": dr.extra["omega_phi_over_omega_d"],
    }


@pytest.mark.parametrize("row", sorted(TABLE_I))
def test_c5a_reproduces_table_i_calculated(row):
    got = table_i_numbers(c5a_lateral("C5A"))
    assert got[row] == pytest.approx(TABLE_I[row], rel=0.01)


def test_worst_table_i_residual_is_small():
    got = table_i_numbers(c5a_lateral("C5A"))
    worst = max(abs(got[k] / v - 1.0) for k, v in TABLE_I.items())
    assert worst < 0.005  # all eleven rows (and f) within 0.5 %


def _variant(**changes):
    """The C5A set read another way (for the evidence tests below)."""
    return replace(c5a_derivatives(), **changes)


def _unprimed():
    raw = listed_derivatives()
    keys = ("L_beta", "L_p", "L_r", "L_da", "L_dr", "N_beta", "N_p", "N_r", "N_da", "N_dr")
    return _variant(**{k: raw[k] for k in keys})


def _zeta_d(d):
    ev = np.linalg.eigvals(lat_matrices(d)[0][:4, :4])
    lam = [e for e in ev if e.imag > 0][0]
    return -lam.real / abs(lam)


def test_other_readings_do_not_reproduce_table_i():
    # Listed L, N taken as already primed: zeta_d 0.173, 10 % high.
    assert _zeta_d(_unprimed()) == pytest.approx(0.173, abs=0.002)
    # Stability-axis reading (alpha0 = theta0 = 0), as seed-notes warns: zeta_d ~0.11.
    assert _zeta_d(replace(_unprimed(), alpha0_rad=0.0, theta0_rad=0.0)) == pytest.approx(
        0.11, abs=0.005
    )
    # Ixz with the other sign: zeta_d 0.19.
    d = c5a_derivatives()
    raw = listed_derivatives()
    ix, iz, ixz = raw["Ix_slugft2"], raw["Iz_slugft2"], -raw["Ixz_slugft2"]
    den = 1 - ixz**2 / (ix * iz)
    flipped = replace(
        d,
        L_beta=(raw["L_beta"] + ixz / ix * raw["N_beta"]) / den,
        L_p=(raw["L_p"] + ixz / ix * raw["N_p"]) / den,
        L_r=(raw["L_r"] + ixz / ix * raw["N_r"]) / den,
        N_beta=(raw["N_beta"] + ixz / iz * raw["L_beta"]) / den,
        N_p=(raw["N_p"] + ixz / iz * raw["L_p"]) / den,
        N_r=(raw["N_r"] + ixz / iz * raw["L_r"]) / den,
    )
    assert _zeta_d(flipped) > 0.18


def test_theta0_is_alpha0_plus_glide_path():
    d = c5a_derivatives()
    assert d.theta0_rad == pytest.approx(0.139 - math.radians(3.0))


@pytest.mark.parametrize("name", TABLE_III)
def test_table_iii_tau_r_and_roll_power(name):
    # against the printed table, not the data file the synthesis reads its targets from
    tau_r, pb2u = TABLE_III_ROWS[name]
    cfg = lat_config(name)
    assert (cfg.tau_r_s, cfg.pb2u_max) == (tau_r, pb2u)
    d = lateral_derivatives(name)
    roll = find_mode(lateral_modes(c5a_lateral(name)), "roll")
    assert roll.tau_s == pytest.approx(tau_r, rel=0.02)
    assert pb2u_max(d) == pytest.approx(pb2u, rel=0.02)


@pytest.mark.parametrize("name", TABLE_III)
def test_table_iii_holds_dutch_roll_and_spiral(name):
    base = table_i_numbers(c5a_lateral("C5A"))
    got = table_i_numbers(c5a_lateral(name))
    for k in ("zeta_d", "omega_nd", "tau_s_s"):
        assert got[k] == pytest.approx(base[k], rel=1e-6)
    # Table III: f_d 0.12 cps, zeta_d 0.16 for every configuration.
    assert got["f_cps"] == pytest.approx(0.12, abs=0.005)
    assert got["zeta_d"] == pytest.approx(0.16, abs=0.005)


def test_roll_power_scales_both_aileron_moments():
    c = c5a_derivatives()
    t = lateral_derivatives("T")
    assert t.N_da / t.L_da == pytest.approx(c.N_da / c.L_da)
    # More roll power for (pb/2u)max 0.22 than the as-supplied set gives.
    assert pb2u_max(c) < 0.1 < pb2u_max(t)


def test_full_wheel_rolls_right_with_negative_aileron():
    # docs/conventions.md: L_da < 0, so right roll needs delta_a < 0.
    d = c5a_derivatives()
    assert d.L_da < 0
    assert pb2u_max(d) > 0


def test_config_z_refused():
    with pytest.raises(VsimError, match="Z: its Table III row .* is lost"):
        c5a_lateral("Z")


def test_unknown_config_lists_valid():
    with pytest.raises(VsimError, match="valid: C5A, N, O"):
        c5a_lateral("B")


def test_names_and_delta_a_max():
    sys = c5a_lateral("C5A")
    assert list(sys.state_labels) == STATES
    assert list(sys.input_labels) == INPUTS
    assert list(sys.output_labels) == OUTPUTS
    assert delta_a_max_rad() == pytest.approx(math.radians(20.0))


def test_side_force_output():
    d = c5a_derivatives()
    sys = c5a_lateral("C5A")
    y = sys.C @ np.array([0.01, 0, 0, 0, 0]) + sys.D @ np.zeros(2)
    # a_y/g = (V0/g) Y_beta beta, Y_beta = -0.0913 /s (App. I).
    assert y[5] == pytest.approx(206 / 32.2 * -0.0913 * 0.01)
    assert d.Y_dr == 0.0219


def test_the_shipped_file_named_by_its_path_hits_the_cache_the_default_fills():
    """A run's target names models/c5a/lateral.toml; the HQ grading names none: one synthesis."""
    from vsim.core.paths import models_dir
    from vsim.targets.c5a import LAT_FILE

    by_default = lateral_derivatives("T")
    assert lateral_derivatives("T", models_dir() / LAT_FILE) is by_default
    assert lateral_derivatives("t", str(models_dir() / "c5a" / ".." / LAT_FILE)) is by_default


def test_a_synthesized_set_read_from_the_user_cache_is_the_computed_one(tmp_path, monkeypatch):
    """The disk store of a synthesized set gives back the very floats the synthesis gives,
    is read instead of synthesizing again, and a damaged file is computed anew."""
    from vsim.targets import lateral

    monkeypatch.setenv("VSIM_CACHE_DIR", str(tmp_path))
    computed = lateral._derive("T", None)
    first = lateral._stored_derivatives("T", None)  # computed and written
    files = list((tmp_path / lateral.STORE_FOLDER).glob("*.json"))
    assert len(files) == 1
    assert first == computed

    def no_synthesis(*args):
        raise AssertionError("synthesized again though stored")

    monkeypatch.setattr(lateral, "_derive", no_synthesis)
    read = lateral._stored_derivatives("T", None)
    assert read == computed
    for f in dataclasses.fields(read):  # bit for bit, not within rounding
        a, b = getattr(read, f.name), getattr(computed, f.name)
        assert type(a) is type(b) and (a == b if isinstance(a, str) else a.hex() == b.hex())

    monkeypatch.setattr(lateral, "_derive", lambda *a: computed)
    files[0].write_text('{"config": "T", "V0_fps": ')  # a write cut short
    assert lateral._stored_derivatives("T", None) == computed
    assert lateral.LatDerivatives(**json.loads(files[0].read_text())) == computed
