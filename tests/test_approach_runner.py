"""The ILS task through the runner: pilot slot, wind, events, disengage, the bar on the B-26."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import SCENARIOS
from scipy.signal import lfilter

from vsim.cli.main import main
from vsim.core.units import KT2FPS
from vsim.sim import runner
from vsim.sim.scenario import load_scenario
from vsim.task.metrics import approach_metrics, ils_bar
from vsim.task.spec import WindSpec


def _feedback_law_registered() -> None:
    # the lateral response-feedback law fills the runner's lateral slot;
    # register it here too in case the registry line is not in yet
    from vsim.vss import lateral_setup

    runner.LATERAL_LAWS.setdefault("feedback", lateral_setup.feedback_law_factory)


def _linear(name: str, **kw):
    """A scenario on the python-control host: direct lateral law, steady wind only."""
    sc = load_scenario(SCENARIOS / name, aircraft="linear", **kw)
    return replace(sc, lat=replace(sc.lat, law="direct"),
                   wind=WindSpec(speed_kt=10.0, from_deg=20.0), recording=False, report=False)


def test_flare_pass_through_the_runner_on_the_linear_host():
    th = runner.run(_linear("ils_flare.toml"))
    assert th.complete, th.failure
    for name in ("ils/gs_dev_dots", "ils/loc_dev_dots", "ils/gs_dev_ft", "ils/loc_dev_ft",
                 "ils/phase", "ils/dist_to_threshold_ft", "pilot/theta_cmd_deg"):
        assert name in th
    kinds = [e.kind for e in th.events]
    assert "decision_height" in kinds and "flare" in kinds and "touchdown" in kinds
    assert th.t_s[-1] < 120.0  # the run ends at touchdown, not at duration_s
    assert th.meta.wind["speed_kt"] == 10.0 and th.meta.wind["turbulence"] == "none"
    m = approach_metrics(th)
    assert m["gs_dev_max_dots"] < 1.0 and m["loc_dev_max_dots"] < 1.0
    assert th.meta.pilot["pitch_crossover_rad_s"] > 0
    # configuration F's linear feel, seed 001 Table II: 100 lb/g over 8 in/g = 12.5 lb/in
    assert m["stick_rms_in"] > 0.01
    assert m["stick_force_rms_lb"] == pytest.approx(12.5 * m["stick_rms_in"], rel=1e-9)
    # held to the standard bar; an offset pass (seed 001 Sec. 4's S-turn) is not
    assert m["standard_pass"] is True
    th.meta.pilot["task"]["lateral_offset_ft"] = 250.0
    assert approach_metrics(th)["standard_pass"] is False
    # the logged world frame and the stored ILS agree: the run starts 2 NM out on course
    from vsim.task.ils import IlsGeometry, read_ils

    geom = IlsGeometry(**th.meta.ils)
    r = read_ils(geom, th["world/north_ft"][0], th["world/east_ft"][0], th["world/h_ft"][0])
    assert float(r.x_ft) == pytest.approx(12150.0, abs=5.0)
    assert abs(float(r.gs_dev_ft)) < 1.0


def test_safety_pilot_disengages_at_the_flare():
    sc = _linear("ils_flare.toml")
    sc = replace(sc, task=replace(sc.task, disengage_at_flare=True))
    th = runner.run(sc)
    flare = th.events_of("flare")[0].t_s
    dis = th.events_of("disengage")
    assert dis and dis[0].t_s == pytest.approx(flare)
    k = int(np.searchsorted(th.t_s, flare))
    assert th["vss/engaged"][k - 1] == 1.0 and th["vss/engaged"][k + 1] == 0.0
    assert approach_metrics(th)["disengaged_before_flare"] is False


def test_runner_is_deterministic_for_a_seed():
    a = approach_metrics(runner.run(_linear("ils_flare.toml", seed=3, duration_s=60.0)))
    b = approach_metrics(runner.run(_linear("ils_flare.toml", seed=3, duration_s=60.0)))
    assert a == b


def test_vsim_run_reports_a_schema_error_in_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[scenario]\n[task]\nflare_hight_ft = 40.0\n')
    assert main(["run", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "bad.toml" in err and "flare_hight_ft" in err and "allowed" in err
    assert len(err.splitlines()) == 1


@pytest.mark.slow
def test_standard_approach_on_the_b26_meets_the_bar(tmp_path):
    """Config F/T, 18 kt gusting 30: both needles within 1 dot OM to 200 ft, no early disengage."""
    _feedback_law_registered()
    sc = load_scenario(SCENARIOS / "ils_standard.toml")
    assert (sc.aircraft, sc.long.config, sc.lat.config) == ("B26", "F", "T")
    th = runner.run(replace(sc, recording=False, report=False))
    assert th.complete, th.failure
    # flown closed loop by the pilot model: the lateral model beside it restarts from the
    # host's state every 20 s and feels the gust the host felt (vsim.targets.lateral_reference;
    # 2026-12-24: side gust 6.7 ft/s rms, roll gust 2.8 deg/s rms)
    assert "closed loop" in th.meta.lateral_reference
    assert "gust the host felt" in th.meta.lateral_reference
    for q in ("beta_deg", "p_deg_s", "r_deg_s", "phi_deg"):
        assert f"model/{q}" in th and np.all(np.isfinite(th[f"error/{q}"])), q
    assert np.sqrt(np.mean(th["gust/v_fps"] ** 2)) > 2.0  # moderate MIL-F-8785C turbulence
    m = approach_metrics(th)
    assert ils_bar(m) == [], ils_bar(m)
    assert m["phase_reached"] in ("flare", "touchdown")
    assert 240.0 < m["events"]["decision_height"] < 420.0  # about six minutes of approach
    # flown like a transport pilot (docs/ils_task.md, "Smoothness"), OM to 200 ft.
    # Before the change (airspeed loop 0.15 rad/s, path loop 1.6x below pitch): model
    # theta rms about its mean 2.5 deg, lever rate rms 0.069 /s with the lever
    # saturating at trim +/-0.3, wheel rms 11.8 deg, bank 12.3 deg. After: 0.9-1.0 deg,
    # 0.012-0.014 /s, +/-0.15, 6.6-7.8 deg, 5.9-8.8 deg.
    t = th.t_s
    w = (t >= m["events"]["outer_marker"]) & (t <= m["events"]["decision_height"])
    theta = th["model/theta_deg"][w]
    assert float(np.std(theta)) < 1.5
    thr = th["pilot/throttle"][w]
    assert float(np.sqrt(np.mean((np.diff(thr) / np.diff(t[w])) ** 2))) < 0.03
    assert float(np.max(np.abs(thr - th.meta.trim["throttle"]))) < 0.25
    assert m["wheel_rms_deg"] < 10.0
    assert m["bank_max_deg"] < 11.0
    tc = th["pilot/track_cmd_deg"]
    tc = tc[np.isfinite(tc)]
    assert tc.min() >= -180.0 and tc.max() <= 180.0 and tc.min() < 0.0  # wrapped, not 0..360
    _holds_the_speed_within_the_atp_band(th, m)


def _holds_the_speed_within_the_atp_band(th, m) -> None:
    """The speed he holds meets the FAA ATP test's +/-5 kt on a precision approach
    (PilotParams.airspeed_crossover_rad_s): the airspeed he reads (the host's; in pitch
    mode the C-5A model's differs from it by the two airplanes' drag, by design) through
    a 10 s lag, the mean a pilot holds in moderate turbulence, not each gust. Inside the
    band for at least 95 % of OM to 200 ft and 90 % of the approach from the start to
    200 ft. Measured 2026-12-24: 100 % and 100 %; the earlier speed loop (0.05 rad/s, 2 kt
    deadband, 0.75 of the power for the path) 66 % and 53 %, 8-13 kt fast for 70 s at
    the intercept altitude."""
    t = th.t_s
    a = 1.0 - math.exp(-(t[1] - t[0]) / 10.0)
    err = lfilter([a], [1.0, a - 1.0], th["host/vt_fps"] - th["ils/vt_cmd_fps"])
    inside = np.abs(err) <= 5.0 * KT2FPS
    dh = m["events"]["decision_height"]
    om = (t >= m["events"]["outer_marker"]) & (t <= dh)
    assert float(np.mean(inside[om])) >= 0.95
    assert float(np.mean(inside[t <= dh])) >= 0.90


@pytest.mark.parametrize("aircraft", ["B26", "linear"])
def test_the_task_flies_the_hosts_gear_height_unless_the_scenario_gives_one(aircraft):
    """Touchdown is declared with the wheels at the runway: the CG height above them is the
    host's (B26 7.5 ft from its contact points; the linear host states 7.5), recorded in
    the run's meta; an explicit [task] gear_height_ft still wins."""
    from vsim.sim.runner import make_host

    def setup(gear_height_ft):
        sc = load_scenario(SCENARIOS / "ils_flare.toml", aircraft=aircraft)
        task = replace(sc.task, gear_height_ft=gear_height_ft)
        return runner.prepare(replace(sc, task=task, lat=replace(sc.lat, law="direct"),
                                      wind=WindSpec(), recording=False, report=False))

    host_ft = make_host(aircraft, None).gear_height_ft
    st = setup(None)
    assert st.pilot.task.spec.gear_height_ft == host_ft
    assert st.meta.pilot["gear_height_ft"] == host_ft
    assert st.meta.pilot["gear_height_from"] == "host"
    st = setup(3.25)
    assert st.pilot.task.spec.gear_height_ft == 3.25
    assert (st.meta.pilot["gear_height_ft"], st.meta.pilot["gear_height_from"]) == (
        3.25, "scenario")
