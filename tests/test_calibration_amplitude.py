"""Lateral calibration across input sizes (vsim/analysis/calibration.py, issue 22).

The modes are identified from each input size's records apart (small, quarter, full
wheel and pedal) and their spread is reported against the target. On an exact linear
plant every size identifies the same modes; a plant whose roll damping grows with the
input is named as failing at the size it fails at.
"""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from vsim.analysis import calibration as cal
from vsim.core.history import TimeHistory
from vsim.core.run_meta import RunMeta
from vsim.vss.gain_design import target_characteristics, target_model

DT = 0.02


def _fly_model(A, B, man):
    """The model's own response to a manoeuvre (inputs straight to the surfaces, no lag)."""
    n = int(round(man.duration_s / DT)) + 1
    t = np.arange(n) * DT
    da = np.array([man.wheel_deg(v) for v in t]) / 3.0  # 60 deg wheel: 20 deg aileron
    dr = np.array([man.pedal_in(v) for v in t]) * 25.0 / 3.5
    u = np.column_stack([da, dr]) * math.pi / 180.0
    Ad = expm(A * DT)
    Bd = np.linalg.solve(A, (Ad - np.eye(4)) @ B)
    x = np.zeros((n, 4))
    for k in range(n - 1):
        x[k + 1] = Ad @ x[k] + Bd @ u[k]
    x *= 180.0 / math.pi
    sig = {"host/beta_deg": x[:, 0], "host/p_deg_s": x[:, 1], "host/r_deg_s": x[:, 2],
           "host/phi_deg": x[:, 3], "vss/delta_a_model_deg": da, "vss/delta_r_model_deg": dr}
    return TimeHistory(t, sig, meta=RunMeta(manoeuvre=man.name, dt_s=DT))


def _histories(scale_roll_damping_full=1.0):
    model = target_model("T")
    A = np.asarray(model.A)[:4, :4]
    B = np.asarray(model.B)[:4, :]
    mans = [m for m in cal.default_manoeuvres() if m.use_for == "modes"]
    mans += cal.amplitude_manoeuvres()
    hist = {}
    for m in mans:
        Am = A.copy()
        if m.size == "full":
            Am[1, 1] *= scale_roll_damping_full
        hist[m.name] = _fly_model(Am, B, m)
    return hist, mans, target_characteristics(model)


def test_every_size_identifies_the_modes_of_a_linear_plant():
    hist, mans, target = _histories()
    amp = cal.identify_sizes(hist, mans, target)
    assert list(amp["sizes"]) == ["small", "quarter", "full"]
    assert amp["sizes"]["full"]["manoeuvres"] == ["aileron_doublet_full", "rudder_doublet_full"]
    assert amp["passed"] and amp["failures"] == []
    for size in amp["sizes"].values():
        assert size["within_bar"]
        assert all(abs(v) < 0.2 for v in size["bar_errors"].values())
    sp = amp["spread"]
    assert set(sp) == set(cal.SPREAD_KEYS)
    for k in ("spiral_t2_s", "tau_r_s", "omega_n_d_rad_s", "zeta_d"):
        assert sp[k]["min"] <= sp[k]["max"]
        assert sp[k]["min"] == pytest.approx(sp[k]["target"], rel=0.03)
        assert sp[k]["max"] == pytest.approx(sp[k]["target"], rel=0.03)
    lines = cal.spread_lines(amp)
    assert "small, quarter, full" in lines[0] and any("spiral_t2_s" in v for v in lines)


def test_a_size_outside_the_bar_is_named():
    # roll damping 30 % stronger at full size: tau_R about 23 % short there alone
    hist, mans, target = _histories(scale_roll_damping_full=1.3)
    amp = cal.identify_sizes(hist, mans, target)
    assert not amp["passed"]
    assert amp["sizes"]["small"]["within_bar"] and amp["sizes"]["quarter"]["within_bar"]
    assert not amp["sizes"]["full"]["within_bar"]
    assert any(f.startswith("full: tau_r_s") for f in amp["failures"])
    assert amp["spread"]["tau_r_s"]["min"] < 0.85 * target["tau_r_s"]
    assert any("outside the bar: full: tau_r_s" in v for v in cal.spread_lines(amp))


def test_amplitude_sizes_are_checked():
    assert [m.size for m in cal.amplitude_manoeuvres(("full",))] == ["full", "full"]
    assert cal.amplitude_manoeuvres(("quarter",)) == []
    with pytest.raises(Exception, match="allowed small, quarter, full"):
        cal.amplitude_manoeuvres(("huge",))
