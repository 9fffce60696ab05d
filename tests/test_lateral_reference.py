"""The lateral model beside open-loop runs (vsim/targets/lateral_reference.py).

Seed 001 Sec. 3, on Figures 15-19: CAL computed the model's responses after the
flights "so that the input determined from the flight record could be used for
the computed responses". The runner does the same after a run with scripted
inceptors; these tests hold the replay to what the law fed the host, the model
to python-control's own discrete simulation, and the comparison to the physics
(a different Table III target is visibly worse).
"""

from __future__ import annotations

import re
from dataclasses import replace

import control as ct
import numpy as np
import pytest
from conftest import SCENARIOS

from vsim.core.units import RAD2DEG
from vsim.outputs.write import write_outputs
from vsim.sim import runner
from vsim.sim.scenario import load_scenario
from vsim.targets.lateral_reference import (
    CLOSED_LOOP_WINDOW_S,
    GUST_SIGNALS,
    LATERAL_SIGNALS,
    gust_inputs,
    reference_signals,
)
from vsim.task.spec import WindSpec
from vsim.vss.gain_design import target_model


@pytest.fixture(scope="module")
def aileron_run():
    """Seed 001 Figs. 15-17's quarter-wheel step on the B-26, lateral T, 30 Hz frames."""
    sc = load_scenario(SCENARIOS / "lat_fig15_17_aileron.toml", frame_hz=30.0)
    st = runner.prepare(replace(sc, recording=False, report=False))
    return st, runner.run(sc, setup=st)


def test_replayed_commands_are_the_ones_the_law_fed(aileron_run):
    st, th = aileron_run
    n = st.frame_steps
    assert n == 4  # 120 Hz host, 30 Hz frames: the lag moves within each frame
    u = st.lateral.replay_model_commands(th["pilot/wheel_deg"], th["pilot/pedal_in"], n)
    assert u.shape == (len(th) * n, 2)
    # the law logs each frame's first step: the replay reproduces it bit for bit
    assert np.array_equal(u[::n, 0] * RAD2DEG, th["vss/delta_a_model_deg"])
    assert np.array_equal(u[::n, 1] * RAD2DEG, th["vss/delta_r_model_deg"])
    # and the lag really moves inside a frame (a frame-rate replay would miss it)
    assert np.max(np.abs(np.diff(u[:, 0].reshape(-1, n), axis=1))) > 1e-4


def test_model_response_is_python_controls_zoh_simulation(aileron_run):
    st, th = aileron_run
    n = st.frame_steps
    u = st.lateral.replay_model_commands(th["pilot/wheel_deg"], th["pilot/pedal_in"], n)
    from vsim.targets.lateral import c5a_lateral

    sys = c5a_lateral("T")
    cols = [list(sys.input_labels).index(k) for k in ("delta_a_rad", "delta_r_rad")]
    sysd = ct.c2d(ct.ss(sys.A, sys.B[:, cols], np.eye(sys.nstates), 0.0), st.dt_s, "zoh")
    x = ct.forced_response(sysd, U=u.T).states[:, ::n]  # states at the frame starts
    labels = list(sys.state_labels)
    for q, state in zip(LATERAL_SIGNALS, ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad"),
                        strict=True):
        ref = x[labels.index(state)] * RAD2DEG
        mine = th[f"model/{q}"] - th[f"host/{q}"][0]
        assert np.max(np.abs(mine - ref)) < 1e-9 * max(1.0, np.max(np.abs(ref))), q
        assert np.array_equal(th[f"error/{q}"], th[f"model/{q}"] - th[f"host/{q}"])


def test_host_follows_its_target_better_than_another_configuration(aileron_run):
    """T (tau_R 1.0 s) flown; the comparison must tell it from N (tau_R 0.6 s, Table III)."""
    st, th = aileron_run
    assert th.meta.lateral_reference.startswith("target T")
    p_peak = np.max(np.abs(th["model/p_deg_s"] - th["model/p_deg_s"][0]))
    err_t = np.max(np.abs(th["error/p_deg_s"]))
    # Part 60 Table A2A 2.d.2: roll rate within 2 deg/s; the B-26 does it within a tenth of
    # the 6 deg/s peak
    assert p_peak > 5.0 and err_t < 0.1 * p_peak
    law_n = replace_target(st.lateral, target_model("N"))
    err_n = np.max(np.abs(reference_signals(th.signals, law_n, st.frame_steps,
                                            st.dt_s)["error/p_deg_s"]))
    assert err_n > 3.0 * err_t


def replace_target(law, target):
    """The same law object with another target (the replay does not touch its state)."""
    import copy

    other = copy.copy(law)
    other.target = target
    return other


def test_report_and_verdicts_carry_the_lateral_match(aileron_run, tmp_path):
    _, th = aileron_run
    flat = write_outputs(th, tmp_path, recording=False, report=True)
    assert flat["p_error_max_deg_s"] == pytest.approx(np.max(np.abs(th["error/p_deg_s"])))
    import json

    rows = {r["metric"]: r for r in json.loads((tmp_path / "metrics.json").read_text())
            ["verdicts"]}
    # 14 CFR Part 60 Table A2A 2.d.2 (roll rate +/-2 deg/s) and 2.d.4 (bank +/-2 deg in 20 s)
    assert rows["p_error_max_deg_s"]["bar_part60"] == 2.0
    assert rows["p_error_max_deg_s"]["passed"] is True
    assert rows["phi_error_max_deg"]["bar_part60"] == 2.0
    assert rows["beta_error_max_deg"]["passed"] is None  # no bar: reported only
    html = (tmp_path / "report.html").read_text()
    m = re.search(r"aria-label='Lateral-directional responses'><svg .*?</svg>", html, re.S)
    assert m and "model vs host (as seed 001 Figs. 15-19)</text>" in m.group(0)


@pytest.mark.slow  # two flights with gains designed at their start, 2.2 s
def test_closed_loop_runs_are_compared_in_windows_and_direct_runs_not(tmp_path):
    """An ILS pass is flown by the pilot model: its model restarts from the host every 20 s."""
    sc = load_scenario(SCENARIOS / "ils_flare.toml", aircraft="linear", duration_s=25.0,
                       lat="T")
    sc = replace(sc, lat=replace(sc.lat, law="feedback", gains="design"), recording=False,
                 wind=WindSpec(speed_kt=10.0, from_deg=20.0))  # the linear host has no gusts
    th = runner.run(sc)
    assert "closed loop" in th.meta.lateral_reference
    assert "every 20 s" in th.meta.lateral_reference
    assert th.meta.pilot_flown is True  # the ILS pilot model: its lateral rows by design
    k = int(np.searchsorted(th.t_s, CLOSED_LOOP_WINDOW_S - 1e-9))
    for q in LATERAL_SIGNALS:
        err = th[f"error/{q}"]
        assert err[k] == pytest.approx(0.0, abs=1e-9), q  # put at the host's state
        assert np.max(np.abs(err[k - 30:k])) > 0.0, q  # and left to fly before it
    assert not any(g in th for g in GUST_SIGNALS)  # calm air on the linear host: none read
    flat = write_outputs(th, tmp_path, recording=False, report=True)
    assert flat["phi_error_max_deg"] == pytest.approx(np.max(np.abs(th["error/phi_deg"])))
    # response feedback gives the modes, not a pilot-flown run's response: its barred
    # lateral rows are set apart by design (the scripted aileron run's are judged, above)
    import json

    rows = {r["metric"]: r for r in json.loads((tmp_path / "metrics.json").read_text())
            ["verdicts"]}
    for metric in ("p_error_max_deg_s", "phi_error_max_deg"):
        assert rows[metric]["status"] == "by design", metric
        assert rows[metric]["by_design"] == "response_feedback_closed_loop"
        assert rows[metric]["bar_part60"] == 2.0  # the bar kept and shown
    assert rows["beta_error_max_deg"]["status"] == "no bar"  # no bar: reported, as before
    html = (tmp_path / "report.html").read_text()
    assert "Not followed by design in lateral response feedback on a pilot-flown run:" in html
    assert "Model vs host not formed" not in html
    m = re.search(r"aria-label='Lateral-directional responses'><svg .*?</svg>", html, re.S)
    assert m and "model vs host" in m.group(0)
    direct = runner.run(load_scenario(SCENARIOS / "long_step_case5.toml", aircraft="linear",
                                      duration_s=2.0))
    assert "model/p_deg_s" not in direct
    assert direct.meta.lateral_reference.startswith("no lateral model")
    assert direct.meta.pilot_flown is False  # a script: whatever closes a loop, judged


class _Replay:
    """A law stub: the target and the model commands it fed (one row a host step)."""

    def __init__(self, target, u):
        self.target, self._u = target, u

    def replay_model_commands(self, wheel_deg, pedal_in, n_steps):
        return self._u


def _side_gust(t_s):
    """A known side gust, ft/s: 6 ft/s at the Dutch roll's period (8.4 s) and a slower swell."""
    return 6.0 * np.sin(2.0 * np.pi * t_s / 8.4) + 3.0 * np.sin(0.3 * t_s + 1.0)


def test_a_model_in_the_same_gust_follows_an_exact_host_and_without_it_drifts():
    """The host is the target itself, flown by python-control in a known side gust (the
    aerodynamics on beta + v_g/V): the gust-driven model follows it to rounding, the model
    without the gust (the old replay) drifts by degrees. Fails if the gust were dropped."""
    tm = target_model("T")
    n, dt, v_fps = 4, 1.0 / 120.0, 206.0
    t_steps = np.arange(30 * 40 * n) * dt  # 40 s
    u = np.column_stack([0.05 * np.sin(0.7 * t_steps), 0.02 * np.sin(0.4 * t_steps)])
    v_g = _side_gust(t_steps + 0.5 * dt)  # held over each step at its middle
    A = np.asarray(tm.A)
    ib = int(np.argmax(np.asarray(tm.C)[0]))
    sysd = ct.c2d(ct.ss(A, np.column_stack([tm.B, A[:, ib]]), np.eye(A.shape[0]), 0.0), dt,
                  "zoh")
    x = ct.forced_response(sysd, U=np.vstack([u.T, v_g / v_fps])).states[:, ::n]
    y = (np.asarray(tm.C) @ x).T * RAD2DEG
    t = t_steps[::n]
    signals = {"pilot/wheel_deg": np.zeros(len(t)), "pilot/pedal_in": np.zeros(len(t)),
               "host/vt_fps": np.full(len(t), v_fps)}
    for i, q in enumerate(LATERAL_SIGNALS):
        signals[f"host/{q}"] = y[:, i]
    signals["host/beta_deg"] = y[:, 0] + _side_gust(t) / v_fps * RAD2DEG  # the vane's: air
    law = _Replay(tm, u)
    calm = reference_signals(signals, law, n, dt)  # no gust logged: the old replay
    signals.update({GUST_SIGNALS[0]: _side_gust(t), GUST_SIGNALS[1]: np.zeros(len(t)),
                    GUST_SIGNALS[2]: np.zeros(len(t))})
    gusty = reference_signals(signals, law, n, dt)
    # the frame-rate samples interpolated to the steps' middles: a 30 Hz replay of a
    # 0.12 Hz gust is within a thousandth of a degree
    for q, tol, drift in (("beta_deg", 2e-3, 1.0), ("p_deg_s", 2e-3, 0.5),
                          ("r_deg_s", 2e-3, 0.5), ("phi_deg", 5e-3, 2.0)):
        assert np.max(np.abs(gusty[f"error/{q}"])) < tol, q
        assert np.max(np.abs(calm[f"error/{q}"])) > drift, q
    # zero gust logged: the same model as with none, bit for bit
    signals.update({g: np.zeros(len(t)) for g in GUST_SIGNALS})
    still = reference_signals(signals, law, n, dt)
    signals["host/beta_deg"] = y[:, 0]
    for k, v in reference_signals({k: v for k, v in signals.items()
                                   if k not in GUST_SIGNALS}, law, n, dt).items():
        assert np.array_equal(v, reference_signals(signals, law, n, dt)[k]), k
    assert set(still) == set(calm)


def test_the_gust_enters_the_moment_rows_and_the_whole_sideslip_column():
    tm = target_model("T")
    g = gust_inputs(tm)
    A = np.asarray(tm.A)
    ib, ip, ir, iphi = (int(np.argmax(c)) for c in np.asarray(tm.C))
    assert np.array_equal(g[:, 0], A[:, ib])
    assert g[ip, 1] == A[ip, ip] and g[ir, 2] == A[ir, ir]  # L'_p, N'_r
    assert g[ib, 1] == 0.0 and g[iphi, 1] == 0.0 and g[iphi, 2] == 0.0  # no kinematics


def test_a_calm_air_run_reads_no_gust_and_keeps_the_old_replay(aileron_run):
    """Turbulence off on the B-26: no gust is read, and the model is the calm replay."""
    st, th = aileron_run
    assert not st.host.gusty
    assert not any(g in th for g in GUST_SIGNALS)
    old = reference_signals(th.signals, st.lateral, st.frame_steps, st.dt_s)
    for k, v in old.items():
        assert np.array_equal(th[k], v), k


def _dutch_roll_gust(t_s):
    """3 ft/s of side gust at the Dutch roll's period (8.4 s), ft/s."""
    return 3.0 * np.sin(2.0 * np.pi * np.asarray(t_s) / 8.4)


@pytest.mark.slow  # a 20 s linear-host flight with gains designed at its start, 2 s
def test_on_the_linear_host_the_gust_driven_model_follows_a_side_gust():
    """The linear stand-in in a known side gust (LinearHost.set_side_gust), the rudder doublet
    of Figs. 18-19 scripted: the host logs the gust it felt, and the model in the same air
    keeps the calm-air residue (0.24 deg of bank rms, 2026-12-24), where the calm replay is
    off by 0.96 deg. (A larger, slower gust over 40 s rolls this host past 60 deg and the
    spiral's divergence swamps both.)"""
    from vsim.host.linear_host import LinearHost

    sc = load_scenario(SCENARIOS / "lat_fig18_19_rudder.toml", aircraft="linear",
                       duration_s=20.0)
    sc = replace(sc, lat=replace(sc.lat, gains="design"), recording=False, report=False)
    host = LinearHost()
    host.set_side_gust(_dutch_roll_gust)
    st = runner.prepare(sc, host=host)
    th = runner.run(sc, setup=st)
    assert np.allclose(th[GUST_SIGNALS[0]], _dutch_roll_gust(th.t_s), atol=1e-9)
    calm = reference_signals({k: v for k, v in th.signals.items() if k not in GUST_SIGNALS},
                             st.lateral, st.frame_steps, st.dt_s)
    for q in LATERAL_SIGNALS:
        gusty = np.sqrt(np.mean(th[f"error/{q}"] ** 2))
        assert gusty < 0.5 * np.sqrt(np.mean(calm[f"error/{q}"] ** 2)), q
        assert gusty < 0.3, q  # the calm-air residue of this host (0.12-0.24)
