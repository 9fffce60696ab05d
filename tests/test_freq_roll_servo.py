"""The lateral servo compensation, flown: host roll rate against the model's (issue 22).

A wheel multisine (2 deg, 20 tones over 0.5-10 rad/s on a 25 s period, three periods,
the first the transient) on the B26, configuration T, its wings held level, judged by
vsim.analysis.freq. docs/lateral_vss.md, "Servo compensation".
"""

import numpy as np
import pytest

SCENARIO = """
[scenario]
name = "freq_roll_servo"
duration_s = 77.0
seed = 1
[host]
aircraft = "B26"
[condition]
vt_fps = 206.0
gamma_deg = 0.0
h_ft = 3000.0
flaps = "approach"
gear_down = true
[long]
config = "BASE"
[lat]
law = "feedback"
config = "T"
gains = "cache"
wing_leveler = true
bank_hold_deg = 0.0
[inputs]
kind = "general"
""" + ('wheel_deg = { type = "multisine", amplitude = 2.0, w_min_rad_s = 0.5, '
       'w_max_rad_s = 10.0, n = 20, period_s = 25.0, t_s = 1.0, duration_s = 75.0 }\n')


def _roll_rate_mismatch(path):
    from vsim.analysis.freq import analyse_history
    from vsim.sim import runner
    from vsim.sim.scenario import load_scenario

    th = runner.run(load_scenario(path))
    assert th.complete
    q = analyse_history(th)["quantities"]["p_deg_s"]
    w = np.asarray(q["w_rad_s"], float)
    phase = np.asarray(q["mismatch_phase_deg"], float)
    return q["added_delay_ms"], q["loes"]["delay_ms"] + q["loes"]["lag_ms"], w, phase


@pytest.mark.slow
def test_roll_rate_follows_with_the_servos_compensated(tmp_path, monkeypatch):
    # Measured (this commit): added delay 53.2 -> 2.3 ms (phase slope over the band), the
    # LOES's lag + delay 51.4 -> -2.1 ms; max phase mismatch 1-8 rad/s -20.7 -> 1.1 deg.
    # Expected: the lead leaves the two-step average (4.2 ms) and JSBSim's one step of
    # input delay (8.3 ms), 12.5 ms, which the 1.5-step advance takes back (14.5 ms and
    # 10.3 ms measured with the lead alone). The bar (issue 22): <= 10 ms, within 5 deg up
    # to 8 rad/s. Not met below 1 rad/s: at the Dutch roll (0.75 rad/s) the mismatch is
    # +6.5 deg compensated, +4.2 not, the modes' residues (the gains match the modes,
    # not the numerator of p to aileron), which no servo compensation removes. (Before
    # issue 23's propeller tables, +8.0 and +5.9: the gains here are designed at the
    # run's start, and the design's frozen-engine yaw damping, which the governors take
    # back in flight, grew fourfold with the tables' scale; docs/host.md.)
    path = tmp_path / "freq_roll_servo.toml"
    path.write_text(SCENARIO)
    comp = _roll_rate_mismatch(path)
    import dataclasses

    from vsim.host.jsbsim_host import Host

    servos = Host.lateral_servos
    monkeypatch.setattr(Host, "lateral_servos",
                        lambda host: dataclasses.replace(servos(host), lag_s=(0.0, 0.0)))
    plain = _roll_rate_mismatch(path)
    assert plain[0] > 45.0 and plain[1] > 45.0
    assert abs(comp[0]) <= 10.0 and abs(comp[1]) <= 10.0  # the bar
    w, phase = comp[2], comp[3]
    band = (w >= 1.0) & (w <= 8.0)  # above the Dutch roll's residue
    assert np.max(np.abs(phase[band])) < 5.0  # the bar
    assert np.max(np.abs(plain[3][band])) > 18.0
    # the limit below 1 rad/s is the Dutch roll's residue, there without the servos too
    dutch = np.argmin(np.abs(w - 0.75))
    assert 5.0 < phase[dutch] < 12.0 and 3.0 < plain[3][dutch] < 12.0


@pytest.mark.slow
def test_roll_rate_follows_within_the_bar_down_to_the_dutch_roll_when_explicit(tmp_path):
    # The same sweep with pitch mode's explicit lateral follower ([vss] lateral =
    # "explicit"), judged against the model it flew. Measured 24 Dec 2026: added delay
    # -2.9 ms (LOES -1.9), max phase mismatch 0.96 deg up to 8 rad/s, 0.96 at the Dutch
    # roll (0.75 rad/s), where response feedback's residue leaves +8.0 deg (above).
    path = tmp_path / "freq_roll_explicit.toml"
    path.write_text(SCENARIO + '[vss]\nlateral = "explicit"\n')
    delay, loes, w, phase = _roll_rate_mismatch(path)
    assert abs(delay) <= 10.0 and abs(loes) <= 10.0  # the bar
    assert np.max(np.abs(phase[w <= 8.0])) < 5.0  # the bar, the Dutch roll included
