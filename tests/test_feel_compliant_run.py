"""Seed 000's compliant linkage as the VSS feel option, flown end to end.

The compliant stick (vsim.vss.linkage.CompliantStick through vsim.vss.feel) must give
Table II's 8 in/g at the engage speed and keep the pitch-following bar of the
spring feel, since the feel only changes how stick inches become model
elevator (seed 001 Sec. 2: the stick drives the computer, not the elevator).
"""

import numpy as np
import pytest
from conftest import SCENARIOS

from vsim.sim.runner import prepare, run
from vsim.sim.scenario import load_scenario
from vsim.vss.feel import COMPLIANCE_FRACTION

SCEN = SCENARIOS / "long_doublet_case5.toml"


@pytest.fixture(scope="module")
def compliant_scenario(tmp_path_factory):
    text = SCEN.read_text().replace('feedforward = true', 'feedforward = true\nfeel = "compliant"')
    path = tmp_path_factory.mktemp("feel") / "long_doublet_case5_compliant.toml"
    path.write_text(text)
    return load_scenario(path, aircraft="linear", duration_s=20.0)


def test_compliant_feel_keeps_the_doublet_bar(compliant_scenario):
    th = run(compliant_scenario)
    assert th.complete
    err = np.abs(th["error/theta_deg"])
    # Seed 001 Sec. 2 (Figs. 3, 6, 9): doublet errors approach 1.0 deg while the input is made.
    assert err.max() < 1.0
    # The model's elevator per stick inch follows the compliant gearing at the model's speed
    # (the speed of the row before: the computer's output is used from the next frame).
    # Closed form of the linkage: in/g = 8 ((1 - c) (206/V)^2 + c), rigid part ~ 1/V^2, and
    # elevator per inch = 1 / (in/g x model short-period n_z per rad). While the stick is out
    # the model's speed spans over 3 ft/s, where the spring's fixed gearing is 2.5 % off.
    c = COMPLIANCE_FRACTION
    v_prev = np.r_[th["model/vt_fps"][0], th["model/vt_fps"][:-1]]
    in_per_g = 8.0 * ((1.0 - c) * (206.0 / v_prev) ** 2 + c)
    nz_per_rad = th.meta.feel.model_nz_g_per_rad_short_period
    stick = th["pilot/stick_in"]
    moved = np.abs(stick) > 0.5
    assert moved.sum() > 100 and np.ptp(v_prev[moved]) > 2.0
    want_deg = np.degrees(stick / (in_per_g * nz_per_rad))
    np.testing.assert_allclose(th["vss/model_elevator_deg"][moved], want_deg[moved], rtol=1e-6)
    st = prepare(compliant_scenario)
    assert st.feel.compliant is not None
    assert st.feel.in_per_g_at(206.0) == pytest.approx(8.0, rel=1e-9)  # Table II BASE: 8 in/g
    slow, fast = st.feel.in_per_g_at(150.0), st.feel.in_per_g_at(260.0)
    assert slow > st.feel.in_per_g_at(206.0) > fast
    # Seed 000: compliance flattens travel per g against speed; a rigid linkage goes as 1/V^2.
    assert slow / fast < (260.0 / 150.0) ** 2
