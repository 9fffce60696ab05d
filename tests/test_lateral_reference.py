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
from vsim.targets.lateral_reference import LATERAL_SIGNALS, reference_signals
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
def test_closed_loop_and_direct_runs_get_no_lateral_model(tmp_path):
    """An ILS pass is flown by the pilot model: the report says why no model is shown."""
    sc = load_scenario(SCENARIOS / "ils_flare.toml", aircraft="linear", duration_s=5.0,
                       lat="T")
    sc = replace(sc, lat=replace(sc.lat, law="feedback", gains="design"), recording=False,
                 wind=WindSpec(speed_kt=10.0, from_deg=20.0))  # the linear host has no gusts
    th = runner.run(sc)
    assert "model/beta_deg" not in th and "closed loop" in th.meta.lateral_reference
    write_outputs(th, tmp_path, recording=False, report=True)
    html = (tmp_path / "report.html").read_text()
    assert "Model vs host not formed: the pilot model flies the host closed loop" in html
    direct = runner.run(load_scenario(SCENARIOS / "long_step_case5.toml", aircraft="linear",
                                      duration_s=2.0))
    assert "model/p_deg_s" not in direct
    assert direct.meta.lateral_reference.startswith("no lateral model")


def test_a_law_flown_again_starts_at_rest_and_is_compared():
    """The loop flies a copy of the law's state: a second run starts it at rest again, so
    its replay is what the host was fed and the comparison is formed, the same as the first."""
    sc = load_scenario(SCENARIOS / "lat_fig15_17_aileron.toml", frame_hz=30.0, duration_s=3.0)
    st = runner.prepare(sc)
    first = runner.run(sc, setup=st)  # stops at 3 s, the wheel held since 1 s: lag moving
    assert "model/beta_deg" in first
    st.host.reset()
    th = runner.run(sc, setup=st)  # the same law object
    assert "model/beta_deg" in th
    assert np.array_equal(th["vss/delta_a_model_deg"], first["vss/delta_a_model_deg"])
    assert np.ptp(th["vss/delta_a_model_deg"]) > 1.0


def test_the_legend_names_the_model_airplane():
    from vsim.core.history import TimeHistory
    from vsim.outputs.report import _model_style

    th = TimeHistory(np.arange(2.0), {}, meta={"long_model": "ryan92", "lat_model": "ryan92"})
    assert _model_style(th, "lat_model")["label"] == "model (Ryan 92 computed after the run)"
    assert _model_style(th, "long_model")["label"] == "model (Ryan 92 computer)"
    assert _model_style(TimeHistory(np.arange(2.0), {}), "long_model")["label"] == (
        "model (C-5A computer)")


def test_vsim_run_prints_the_lateral_match(tmp_path, capsys):
    from vsim.cli.main import main

    code = main(["run", str(SCENARIOS / "lat_fig18_19_rudder.toml"), "--out",
                 str(tmp_path / "run"), "--duration", "6"])
    assert code == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "complete;" in first and "p_error_max_deg_s" in first and "phi_error_max_deg" in first
    assert (tmp_path / "run" / "report.html").is_file()  # the figure scenarios now report


def test_a_run_on_cached_gains_reports_their_calibration_as_table_i(aileron_run, tmp_path):
    """Seed 001 Table I's columns for the run's configuration: model, vsim's host, CAL."""
    import tomllib

    from vsim.vss.gains import cached_table_i, gains_file

    _, th = aileron_run
    ti = th.meta.table_i
    entry = tomllib.loads(gains_file("B26").read_text())["config"]["T"]
    assert ti["config"] == "T" and ti["tau_r_target_s"] == 1.0  # seed 001 Table III: T 1.0 s
    assert ti["vsim"]["tau_r_s"] == entry["identified"]["tau_r_s"]
    assert ti["vsim"]["t2_spiral_s"] == entry["identified"]["spiral_t2_s"]  # report's name
    assert ti["calculated"]["phi_beta_ratio"] == entry["target"]["phi_beta_ratio"]
    assert cached_table_i("B26", "ryan92_IV") is None  # no Table III row, no CAL column
    assert cached_table_i("no_such_host", "T") is None
    flat = write_outputs(th, tmp_path, recording=False, report=True)
    # the campaign summary sets these beside Table III's design tau_R and roll power
    assert flat["identified_tau_r_s"] == entry["identified"]["tau_r_s"]
    assert flat["identified_pb2u_max"] == entry["identified"]["pb2u_max"]
    html = (tmp_path / "report.html").read_text()
    table = html.split("Lateral-directional match (as seed 001 Table I)")[1].split("</table>")[0]
    assert "calculated (configuration T model)" in table
    assert "zeta_phi" not in table  # the as-supplied C-5A's Table I values are not mixed in
    # a run whose gains are designed at its start has no calibration to report
    sc = load_scenario(SCENARIOS / "lat_fig20_roll_power.toml", aircraft="linear", lat="P")
    st = runner.prepare(replace(sc, lat=replace(sc.lat, gains="design")))
    assert st.meta.table_i is None
    assert st.meta.lat_gains == "designed at the run's start (lat.gains = design)"
    assert th.meta.lat_gains == "B26.toml [config.T]"


def test_cached_gains_are_used_only_where_they_were_calibrated():
    """models/gains/B26.toml [config.T]: 206 ft/s, -3 deg, 1,500 ft, approach flaps, gear down."""
    from vsim.core.flight import FlightCondition
    from vsim.vss.gains import cache_mismatch
    from vsim.vss.sensors import SensorSpec

    dt, spec = 1.0 / 120.0, SensorSpec()
    assert cache_mismatch("B26", "T", FlightCondition(), dt, spec, True) is None
    assert cache_mismatch("B26", "T", FlightCondition(h_ft=2488.0), dt, spec, True) is None
    for cond, dt_s, sensors, lag, word in (
        (FlightCondition(vt_fps=250.0), dt, spec, True, "vt 206"),
        (FlightCondition(h_ft=5000.0), dt, spec, True, "1500 ft"),
        (FlightCondition(flaps="up", gear_down=False), dt, spec, True, "flaps"),
        (FlightCondition(), 1.0 / 60.0, spec, True, "host step"),
        (FlightCondition(), dt, SensorSpec(vane_tau_s=0.1), True, "vane lag"),
        (FlightCondition(), dt, spec, False, "aileron lag"),
    ):
        assert word in cache_mismatch("B26", "T", cond, dt_s, sensors, lag)
    assert "no entry" in cache_mismatch("B26", "ryan92_IV", FlightCondition(), dt, spec, True)
