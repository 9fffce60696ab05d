"""The simulation loop on the linear host: signals, determinism, partial history, slots."""

import json
import math

import numpy as np
import pytest
from conftest import SCENARIOS as SCEN

from vsim.core.history import TimeHistory
from vsim.core.inceptors import Inceptors
from vsim.host.linear_host import LinearHost
from vsim.outputs.run_folder import run_scenario_to_dir
from vsim.sim.runner import BASE_SIGNALS, run
from vsim.sim.scenario import load_scenario
from vsim.sim.slots import BasePilot


@pytest.fixture(scope="module")
def forced():
    s = load_scenario(SCEN / "long_forced_case5.toml", aircraft="linear", duration_s=10.0)
    return s, run(s)


def test_signals_and_meta(forced):
    s, th = forced
    assert th.complete and th.failure is None
    for name in BASE_SIGNALS:
        assert name in th and np.all(np.isfinite(th[name])), name
    # every host/ signal the run writes is listed (a slot's key is checked against them)
    assert {n for n in th.signals if n.startswith("host/")} <= set(BASE_SIGNALS)
    for key in ("scenario", "long", "lat", "aircraft", "seed", "dt_s", "vsim_version",
                "duration_s", "gains", "input_kind", "input_end_s"):
        assert th.meta.to_json_dict()[key] is not None, key
    assert th.meta.long == "BASE" and th.meta.aircraft == "linear"
    assert len(th) == 1201 and th.t_s[-1] == pytest.approx(10.0)
    # engaged at trim: model and host start equal; error = model - host everywhere
    assert th["error/theta_deg"][0] == pytest.approx(0.0, abs=1e-12)
    for q in ("theta_deg", "alpha_deg", "vt_fps", "gamma_deg", "h_dot_fps", "n_z_g"):
        assert np.allclose(th[f"error/{q}"], th[f"model/{q}"] - th[f"host/{q}"])
    assert th.events_of("engage")[0].t_s == 0.0


def test_model_elevator_is_stick_through_feel(forced):
    _, th = forced
    # BASE: 8 in/g, model short-period n_z per rad from the model: gearing is negative
    gear = th.meta.feel.model_elevator_deg_per_in
    assert gear < 0
    assert np.allclose(th["vss/model_elevator_deg"], gear * th["pilot/stick_in"])
    assert np.allclose(th["pilot/stick_lb"], 12.5 * th["pilot/stick_in"])  # 100/8 lb/in


def test_same_seed_same_numbers(forced):
    s, th = forced
    again = run(s)
    for name in th.names:
        assert np.array_equal(th[name], again[name]), name
    other = run(load_scenario(SCEN / "long_forced_case5.toml", aircraft="linear",
                              duration_s=10.0, seed=2))
    assert not np.allclose(th["pilot/stick_in"], other["pilot/stick_in"])


class _FailingHost(LinearHost):
    def step(self):
        if self.t_s > 1.0:
            raise RuntimeError("host blew up")
        super().step()


def test_failure_midway_keeps_partial_history(tmp_path):
    s = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear", duration_s=5.0)
    th = run(s, host=_FailingHost())
    assert not th.complete
    assert "host blew up" in th.failure and "t = 1.0" in th.failure
    assert 1.0 < th.t_s[-1] < 1.05
    assert th.events_of("failure")
    th.save(tmp_path)
    back = TimeHistory.load(tmp_path)
    assert not back.complete and back.failure == th.failure


class _ThrottlePilot(BasePilot):
    """A pilot-slot object: holds the stick, adds 0.1 throttle at t = 1 s."""

    def __init__(self, throttle0):
        self.throttle0 = throttle0
        self.signals = {"note": 0.0}

    def step(self, t_s, obs):
        self.signals["note"] = t_s
        return Inceptors(throttle=self.throttle0 + (0.1 if t_s >= 1.0 else 0.0))


def test_pilot_slot_and_throttle_path():
    s = load_scenario(SCEN / "long_step_case5.toml", aircraft="linear", duration_s=6.0)
    host = LinearHost()
    th = run(s, host=host, pilot=_ThrottlePilot(0.5))
    assert "pilot/note" in th and th["pilot/note"][-1] == pytest.approx(6.0)
    # Appendix I Note: the host's thrust increment over the host's mass drives the model
    thrust = th["vss/thrust_accel_fps2"][-1]
    assert thrust == pytest.approx(0.1 * host.ap.thrust_per_throttle_lbf / host.mass_slug,
                                   rel=0.01)
    # a thrust change does not change theta (following holds it) but changes the model speed
    assert th["model/vt_fps"][-1] - th["model/vt_fps"][0] > 1.0
    assert abs(th["error/theta_deg"]).max() < 0.01


def test_run_to_dir_writes_history_and_metrics(tmp_path):
    m = run_scenario_to_dir(SCEN / "long_step_case5.toml", tmp_path,
                            {"aircraft": "linear", "duration_s": 4.0})
    assert m["complete"] is True
    doc = json.loads((tmp_path / "metrics.json").read_text())
    for key in ("theta_error_max_deg", "theta_error_rms_deg", "alpha_error_max_deg",
                "gamma_error_rms_deg", "h_dot_error_max_fps", "n_z_error_rms_g",
                "vt_error_max_fps"):
        assert math.isfinite(doc["metrics"][key]), key
    assert TimeHistory.load(tmp_path).meta.aircraft == "linear"


def test_a_real_run_records_the_scenarios_values_in_its_run_meta(tmp_path):
    from vsim.core.run_meta import FeelMeta, RunMeta

    s = load_scenario(SCEN / "long_step_case4.toml", duration_s=2.0)
    th = run(s)
    meta = th.meta
    assert isinstance(meta, RunMeta) and isinstance(meta.feel, FeelMeta)
    assert s.dt_s is None and meta.dt_s == pytest.approx(1 / 120)  # the host's own step
    assert (meta.aircraft, meta.seed) == ("B26", 1) == (s.aircraft, s.seed)
    assert meta.frame_steps == 1 and meta.log_dt_s == meta.dt_s  # scripted: every step
    assert (meta.long, meta.input_kind, meta.duration_s) == ("K", "step", 2.0)
    assert meta.wall_s > 0 and meta.lateral_reference
    th.save(tmp_path)
    assert TimeHistory.load(tmp_path).meta == meta


def test_pitch_rate_is_compared_as_the_hosts_euler_rate(forced):
    """The model's q is its theta-dot (a wings-level linear model), so ``error/q_deg_s``
    is model q less the host's theta-dot = q cos(phi) - r sin(phi), logged as
    ``host/theta_dot_deg_s``; ``host/q_deg_s`` stays the body rate."""
    from vsim.sim.runner import host_theta_dot_deg_s

    _, th = forced
    assert np.array_equal(th["error/q_deg_s"], th["model/q_deg_s"] - th["host/theta_dot_deg_s"])
    # a coordinated turn at constant theta: body q and r are the turn rate's share,
    # psi-dot cos(theta) (sin(phi), cos(phi)); theta-dot is zero (Etkin's Euler rates)
    phi = np.radians([0.0, 15.0, 30.0, 45.0, -45.0])
    theta, psi_dot = math.radians(4.0), math.radians(9.0)
    q = psi_dot * math.cos(theta) * np.sin(phi)
    r = psi_dot * math.cos(theta) * np.cos(phi)
    assert np.allclose(host_theta_dot_deg_s(q, r, phi), 0.0, atol=1e-12)
    # wings level it is the body q itself
    assert host_theta_dot_deg_s(np.array([0.1]), np.array([0.3]), np.array([0.0]))[0] == (
        pytest.approx(math.degrees(0.1), rel=1e-15))
    # sample by sample the law's own rate, to the bit (the loop's law compares the same),
    # on the strided columns a history is cut from
    from vsim.core.units import RAD2DEG
    from vsim.vss.following import euler_pitch_rate

    raw = np.random.default_rng(3).normal(0.0, 0.4, (500, 4))
    q, r, phi = raw[:, 0], raw[:, 1], raw[:, 3]
    want = np.array([euler_pitch_rate(a, b, c) for a, b, c in zip(q, r, phi, strict=True)])
    assert np.array_equal(host_theta_dot_deg_s(q, r, phi), want * RAD2DEG)
    assert host_theta_dot_deg_s(q[:0], r[:0], phi[:0]).shape == (0,)
    with pytest.raises(ValueError, match="different lengths"):
        host_theta_dot_deg_s(q, r[:2], phi[:1])
