"""Rate groups (docs/architecture.md): an outer frame of N host steps, the VSS inner loop per step.

The outer frame holds the pilot's inceptors for N host steps; everything that
depends only on them (the analog computer's solution, CAL's aileron lag, the
lateral feed-forward) is solved for the whole frame at once. These tests hold
that solution to stepping the same thing N times one step at a time, and the
runner to its bars at the ILS task's 30 Hz frame.
"""

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import SCENARIOS as SCEN

from vsim.core.errors import VsimError
from vsim.host.linear_host import LinearHost
from vsim.sim.frame import AnalogComputer, throttle_thrust_filter
from vsim.sim.runner import frame_steps, prepare, run
from vsim.sim.scenario import load_scenario
from vsim.targets.c5a import long_config
from vsim.targets.longitudinal import c5a_longitudinal
from vsim.task.spec import WindSpec
from vsim.vss.feedback import LateralGains, ResponseFeedback
from vsim.vss.following import design_feedforward
from vsim.vss.sensors import SensorSpec

DT = 1.0 / 120.0


@pytest.fixture(scope="module")
def computer_parts():
    host = LinearHost("linear", DT)
    sc = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear")
    host.trim(sc.flight_condition())
    lin = host.linearize()
    model = c5a_longitudinal(long_config("BASE"))
    return model, throttle_thrust_filter(lin), design_feedforward(model, lin), host.mass_slug


def test_frame_solution_is_n_single_steps(computer_parts):
    """The analog computer over a frame of 4 = four frames of 1 with the input held (ZOH)."""
    model, engine, ff, mass = computer_parts
    one = AnalogComputer(model, engine, ff, mass, DT)
    four = AnalogComputer(model, engine, ff, mass, DT)
    rng = np.random.default_rng(3)
    for _ in range(25):
        u = rng.normal(0.0, [0.02, 0.05])
        y4, th4, q4, ff4 = four.frame(u, 4)
        four.advance()
        th1, q1, ff1 = [], [], []
        for j in range(4):
            y1, t, q, f = one.frame(u, 1)
            if j == 0:
                assert np.allclose(y4, y1, rtol=1e-12, atol=1e-15)
            th1 += t
            q1 += q
            ff1 += f
            one.advance()
        assert np.allclose(th4, th1, rtol=1e-10, atol=1e-14)
        assert np.allclose(q4, q1, rtol=1e-10, atol=1e-14)
        assert np.allclose(ff4, ff1, rtol=1e-10, atol=1e-14)
    assert np.allclose(four.x, one.x, rtol=1e-9, atol=1e-13)
    assert np.max(np.abs(four.x)) > 1e-3  # the states moved: the comparison means something


def _law():
    g = LateralGains(ga=0.9, ka_beta=0.5, ka_p=0.2, ka_r=-0.1, gr=0.7, kr_beta=1.5, kr_p=0.3,
                     kr_r=-0.7, gr_a=0.2)
    return ResponseFeedback(g, math.radians(20.0), math.radians(25.0), DT,
                            ("beta_rad", "p_rad_s", "r_rad_s"), sensors=SensorSpec(), seed=4)


def test_lateral_frame_and_inner_equal_single_steps():
    """frame(inc, 4) then inner(0..3) = four step() calls: the lag, sensors and noise agree."""
    a, b = _law(), _law()
    rng = np.random.default_rng(5)
    for k in range(40):
        inc = {"wheel_deg": 60.0 * math.sin(0.3 * k), "pedal_in": 0.5 * math.cos(0.2 * k)}
        meas = rng.normal(0.0, 0.02, (4, 3))
        a.frame(inc, 4)
        for j in range(4):
            got = a.inner(j, *meas[j])
            want = b.step(meas[j], inc, 0.0)
            assert got == pytest.approx(want, rel=1e-12, abs=1e-15)
            if j == 0:
                assert a.signals == pytest.approx(b.signals, rel=1e-12, abs=1e-15)


def test_frame_steps_defaults_and_errors(tmp_path):
    step = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear")
    ils = load_scenario(SCEN / "ils_standard.toml", aircraft="linear")
    assert frame_steps(step, DT) == 1  # scripted inputs: every host step
    assert frame_steps(ils, DT) == 4  # the ILS files say 30 Hz
    assert frame_steps(replace(ils, frame_hz=None), DT) == 4  # and so does the task default
    assert frame_steps(replace(ils, frame_hz=120.0), DT) == 1
    assert frame_steps(replace(step, frame_hz=40.0), DT) == 3
    with pytest.raises(VsimError) as err:
        frame_steps(replace(step, frame_hz=50.0), DT)
    msg = str(err.value)
    assert "frame_hz = 50" in msg and "120, 60, 40, 30" in msg and "\n" not in msg

    bad = tmp_path / "bad.toml"
    bad.write_text('[scenario]\nframe_hz = 0.5\n')
    with pytest.raises(VsimError, match="bad.toml: scenario.frame_hz = 0.5: allowed"):
        load_scenario(bad)
    bad.write_text('[scenario]\nframe_hz = "fast"\n')
    with pytest.raises(VsimError, match="scenario.frame_hz: expected a number"):
        load_scenario(bad)



def test_every_frame_rate_offered_is_accepted_as_printed():
    """The review: --frame-hz 7 offered 17.1429, which --frame-hz 17.1429 then refused."""
    from vsim.sim.runner import allowed_frame_rates

    step = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear")
    with pytest.raises(VsimError) as err:
        frame_steps(replace(step, frame_hz=7.0), DT)
    offered = str(err.value).split("allowed ", 1)[1].split(" (", 1)[0].split(", ")
    assert offered == allowed_frame_rates(1.0 / DT)
    assert "17.1429" not in offered and "13.3333" not in offered
    for text in offered:  # each, typed back, flies at a whole number of host steps
        n = frame_steps(replace(step, frame_hz=float(text)), DT)
        assert n * float(text) == pytest.approx(1.0 / DT, rel=1e-6)
    # 120/11 prints as 10.9091, within 1e-6 of it: accepted as printed, so offered
    assert offered == ["120", "60", "40", "30", "24", "20", "15", "12", "10.9091", "10"]


def test_step_only_lateral_law_refused_in_frames_of_more_than_one():
    class StepOnly:
        signals: dict = {}

        def step(self, meas, inc, t_s):
            return 0.0, 0.0

    sc = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear", duration_s=1.0)
    th = run(sc, lateral=StepOnly())  # a frame of one step: accepted
    assert th.complete
    with pytest.raises(VsimError, match="frame_hz = the host rate"):
        run(replace(sc, frame_hz=30.0), lateral=StepOnly())


def test_scripted_step_at_30_hz_frame_still_follows():
    """Seed 001 Sec. 2 bar (0.1 deg after a step, Figs. 2, 5, 8), stick sampled at 30 Hz.

    The inner loop still closes every host step; only the inceptors and the
    logged rows are at the frame rate (rows every 1/30 s).
    """
    sc = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear", duration_s=20.0)
    th120 = run(sc)
    th30 = run(replace(sc, frame_hz=30.0))
    assert th30.meta.frame_steps == 4 and th30.meta.log_dt_s == pytest.approx(4 * DT)
    assert np.diff(th30.t_s) == pytest.approx(np.full(len(th30) - 1, 4 * DT))
    e30 = np.max(np.abs(th30["error/theta_deg"]))
    e120 = np.max(np.abs(th120["error/theta_deg"]))
    assert e30 < 0.1 and e120 < 0.1
    # the same airplane flown: model pitch at the common instants agrees closely
    common = th120["model/theta_deg"][::4][: len(th30)]
    assert np.max(np.abs(common - th30["model/theta_deg"][: len(common)])) < 0.05


def test_ils_setup_runs_its_pilot_at_the_frame_rate():
    sc = load_scenario(SCEN / "ils_flare.toml", aircraft="linear")
    sc = replace(sc, lat=replace(sc.lat, law="direct"), wind=WindSpec(speed_kt=10.0),
                 recording=False, report=False)
    st = prepare(sc)
    assert st.frame_steps == 4
    assert st.pilot.pilot.dt_s == pytest.approx(4 * DT)


def test_vsim_run_frame_hz_override(tmp_path, capsys):
    from vsim.cli.main import main

    scen = str(SCEN / "long_step_case5.toml")
    code = main(["run", scen, "--aircraft", "linear", "--duration", "2", "--frame-hz", "50",
                 "--out", str(tmp_path / "bad")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "frame_hz = 50" in err and "allowed 120, 60, 40, 30" in err
    assert not (tmp_path / "bad" / "history.parquet").exists()
    out = tmp_path / "ok"
    assert main(["run", scen, "--aircraft", "linear", "--duration", "2", "--frame-hz", "40",
                 "--out", str(out)]) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["meta"]["frame_steps"] == 3
