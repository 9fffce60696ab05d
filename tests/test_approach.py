"""The ILS task: metrics, schema, scenario files, and the task flown on the linear loop."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import SCENARIOS

from vsim.core.errors import ConfigError
from vsim.core.history import Event, TimeHistory
from vsim.core.units import KT2FPS
from vsim.sim.approach_linear import dryden_sigma_scale, fly_linear_scenario
from vsim.sim.scenario import load_scenario
from vsim.task.ils import IlsGeometry
from vsim.task.metrics import approach_metrics, ils_bar
from vsim.task.spec import PHASES, TaskSpec, WindSpec, start_state
from vsim.task.tables import task_from_table, wind_from_table

ILS_FILES = ("ils_standard.toml", "ils_offset_sturn.toml", "ils_wing_down.toml", "ils_flare.toml")


# ------------------------------------------------------------------ metrics


def _synthetic() -> TimeHistory:
    t = np.arange(0.0, 100.0, 0.01)
    win = (t >= 20.0) & (t <= 80.0)
    gs = np.where(win, 0.5 * np.sin(2 * np.pi * 0.1 * t), 5.0)  # outside the window: large
    loc = np.where(win, 0.2, -3.0)
    sig = {
        "ils/gs_dev_dots": gs, "ils/loc_dev_dots": loc, "ils/gs_dev_ft": 10 * gs,
        "ils/loc_dev_ft": 100 * loc, "ils/phase": np.where(t > 90, 4.0, 2.0),
        "ils/dist_to_threshold_ft": 20000.0 - 200.0 * t, "ils/vt_cmd_fps": np.full_like(t, 206.0),
        "host/vt_fps": 206.0 + np.where(win, 2.0 * KT2FPS, 0.0), "host/phi_deg": 3.0 * np.sin(t),
        "pilot/stick_in": 0.1 * t, "pilot/wheel_deg": np.zeros_like(t),
        "pilot/pedal_in": np.zeros_like(t), "host/h_dot_fps": np.full_like(t, -10.0),
    }
    ev = [Event(20.0, "outer_marker"), Event(80.0, "decision_height"), Event(90.0, "flare"),
          Event(95.0, "disengage", "at the flare")]
    return TimeHistory(t, sig, ev)


def test_metrics_window_outer_marker_to_200_ft():
    m = approach_metrics(_synthetic())
    # a sine of 0.5 dots over 6 whole periods: rms 0.5/sqrt(2), max 0.5
    assert m["gs_dev_rms_dots"] == pytest.approx(0.5 / math.sqrt(2), rel=2e-3)
    assert m["gs_dev_max_dots"] == pytest.approx(0.5, rel=1e-3)
    assert m["gs_dev_rms_ft"] == pytest.approx(5.0 / math.sqrt(2), rel=2e-3)
    assert m["loc_dev_rms_dots"] == pytest.approx(0.2)
    assert m["loc_dev_max_ft"] == pytest.approx(20.0)
    assert m["vt_error_rms_kt"] == pytest.approx(2.0)
    assert m["stick_rate_rms_in_s"] == pytest.approx(0.1)
    assert m["disengaged_before_flare"] is False
    assert m["phase_reached"] == "flare"
    assert m["events"]["decision_height"] == 80.0
    assert ils_bar(m) == []


def test_bar_fails_on_a_big_deviation_or_an_early_disengage():
    th = _synthetic()
    th.signals["ils/loc_dev_dots"][3000] = 1.5
    th.events.insert(1, Event(50.0, "disengage", "safety pilot: theta error"))
    bad = ils_bar(approach_metrics(th))
    assert any("loc_dev_max_dots" in b for b in bad)
    assert any("disengaged" in b for b in bad)


def test_bar_of_a_run_that_never_reached_the_outer_marker_says_so():
    """A short run has no window: the bar names that, not 'none > 1.0' per needle."""
    short = {"gs_dev_max_dots": None, "loc_dev_max_dots": math.nan,
             "disengaged_before_flare": False, "phase_reached": "intercept", "events": {}}
    assert ils_bar(short) == ["outer marker to 200 ft not flown", "no flare reached"]
    # one needle measured, the other not (a history without the localizer signal)
    half = {**short, "gs_dev_max_dots": 0.4, "phase_reached": "flare"}
    assert ils_bar(half) == ["loc_dev_max_dots not measured"]
    assert ils_bar({**half, "gs_dev_max_dots": 1.3}) == [
        "gs_dev_max_dots = 1.30 > 1.0", "loc_dev_max_dots not measured"]


# ------------------------------------------------------------------ schema


def _write(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "s.toml"
    p.write_text('[scenario]\nduration_s = 10.0\n[long]\nconfig = "F"\n' + body)
    return p


@pytest.mark.parametrize("body,needle", [
    ('[task]\nflare_hieght_ft = 40.0\n', "flare_hieght_ft"),
    ('[task]\nend = "crash"\n', "end"),
    ('[task]\nflare_height_ft = "low"\n', "flare_height_ft"),
    ('[task]\n[wind]\nseverity = "awful"\n', "severity"),
    ('[task]\n[wind]\ngusts_kt = 30.0\n', "gusts_kt"),
    ('[task]\n[ils]\nglide_slope_deg = 3.0\n', "glide_slope_deg"),
    ('[task]\n[pilot]\nseed = 3\n', "seed"),
    ('[wind]\nspeed_kt = 10.0\n', "[task]"),
    ('[task]\n[condition]\nh_ft = 3000.0\n', "condition.h_ft"),
    ('[task]\n[wind]\nspeed_kt = 18.0\ngust_kt = 10.0\n', "gust_kt"),
])
def test_schema_errors_name_file_and_key(tmp_path, body, needle):
    p = _write(tmp_path, body)
    with pytest.raises(ConfigError) as exc:
        load_scenario(p)
    msg = str(exc.value)
    assert str(p) in msg
    assert needle in msg
    assert "\n" not in msg


def test_unknown_task_key_lists_the_allowed_ones():
    with pytest.raises(ConfigError, match="allowed: .*flare_height_ft"):
        task_from_table({"flare": 1.0})
    with pytest.raises(ConfigError, match="allowed: .*light, moderate, severe"):
        wind_from_table({"severity": "heavy"})


@pytest.mark.parametrize("name", ILS_FILES)
def test_scenario_files_load(name):
    sc = load_scenario(SCENARIOS / name)
    assert sc.task is not None and sc.ils is not None and sc.wind is not None
    # the host is trimmed where the task starts
    st = start_state(sc.ils, sc.task, sc.wind)
    assert sc.condition["h_ft"] == pytest.approx(st.h_ft)
    assert sc.condition["psi_deg"] == pytest.approx(st.psi_deg)
    # seed 001 Sec. 5: "winds 18 knots gusting to 30"
    assert sc.wind.speed_kt == 18.0 and sc.wind.gust_kt == 30.0


def test_cli_style_overrides_apply():
    sc = load_scenario(SCENARIOS / "ils_standard.toml", long="I", lat="W", seed=9)
    assert (sc.long.config, sc.lat.config, sc.seed) == ("I", "W", 9)


def test_dogleg_start_is_1000_ft_above_intercept():
    # seed 001 Sec. 4: "approximately 1000 feet above outer-marker intercept altitude"
    g, s = IlsGeometry(), TaskSpec()
    st = start_state(g, s)
    assert st.h_ft - g.om_height_ft == pytest.approx(1000.0)
    x, _ = g.runway_frame(st.north_ft, st.east_ft)
    assert float(x) > g.om_distance_ft


def test_gusts_to_30_are_about_three_sigma_of_the_milspec_intensity():
    # MIL-F-8785C low altitude: sigma_w = 0.1 W20, sigma_u = sigma_w/(0.177+0.000823h)^0.4.
    # W20 = 18 kt at 100 ft: sigma_u = 3.1 kt, so 18 + 3 sigma = 27 kt, "gusting to 30".
    su, sw, lu, lw = dryden_sigma_scale(100.0, 18.0 * KT2FPS)
    assert sw == pytest.approx(1.8 * KT2FPS)
    assert su / KT2FPS == pytest.approx(1.8 / (0.177 + 0.0823) ** 0.4, rel=1e-9)
    assert 25.0 < 18.0 + 3.0 * su / KT2FPS < 32.0
    assert lw == 100.0


def test_wind_vector_points_downwind():
    n, e, d = WindSpec(speed_kt=10.0, from_deg=90.0).wind_ned_fps()
    assert (n, e, d) == pytest.approx((0.0, -10.0 * KT2FPS, 0.0), abs=1e-9)


# ------------------------------------------------------------------ flown (linear loop)


def test_standard_approach_meets_the_bar_on_the_linear_loop(ils_standard_linear):
    th = ils_standard_linear
    m = approach_metrics(th)
    assert ils_bar(m) == [], ils_bar(m)
    kinds = [e.kind for e in th.events]
    order = ["loc_capture", "gs_capture", "outer_marker", "decision_height", "breakout", "flare",
             "touchdown"]
    assert [k for k in kinds if k in order] == order
    # glide slope captured at the outer marker (seed 001 Sec. 4), within 10 s of it
    assert abs(m["events"]["gs_capture"] - m["events"]["outer_marker"]) < 10.0
    # the whole approach takes about six minutes of simulated time
    assert 240.0 < th.t_s[-1] < 420.0
    assert m["touchdown_sink_fps"] < 10.0
    assert m["vt_error_max_kt"] < 10.0
    assert set(np.unique(th["ils/phase"])) >= {0.0, 1.0, 2.0, 3.0, 4.0, 5.0}
    assert PHASES["touchdown"] == 5


def test_standard_approach_is_flown_with_small_slow_power_changes(ils_standard_linear):
    # a heavy-transport pilot: small, slow throttle changes, no chasing of gusts.
    # OM to 200 ft on the linear loop the lever's rate rms was 0.012 /s with the
    # airspeed loop at 0.15 rad/s, and it is about 0.006 /s now; the lever
    # stays well inside its +/-throttle_authority from trim.
    th = ils_standard_linear
    m = approach_metrics(th)
    t = th.t_s
    w = (t >= m["events"]["outer_marker"]) & (t <= m["events"]["decision_height"])
    thr = th["pilot/throttle"][w]
    rate = np.diff(thr) / np.diff(t[w])
    assert float(np.sqrt(np.mean(rate**2))) < 0.009
    assert float(np.max(np.abs(rate))) <= 0.1 + 1e-9  # PilotParams.throttle_rate_limit_per_s
    assert float(np.max(np.abs(thr - np.median(thr)))) < 0.2
    assert m["vt_error_max_kt"] < 10.0  # and still holds the speed within 10 kt


def test_same_seed_same_metrics():
    sc = load_scenario(SCENARIOS / "ils_flare.toml")
    a = approach_metrics(fly_linear_scenario(sc, duration_s=60.0))
    b = approach_metrics(fly_linear_scenario(sc, duration_s=60.0))
    c = approach_metrics(fly_linear_scenario(load_scenario(SCENARIOS / "ils_flare.toml", seed=5),
                                             duration_s=60.0))
    assert a == b
    assert a["gs_dev_rms_dots"] != c["gs_dev_rms_dots"]


def test_flare_pass_touches_down():
    th = fly_linear_scenario(load_scenario(SCENARIOS / "ils_flare.toml"))
    m = approach_metrics(th)
    assert m["phase_reached"] == "touchdown"
    assert 0.0 < m["touchdown_sink_fps"] < 10.0
    assert 0.0 < m["touchdown_x_ft"] < 3000.0  # on the runway, past the threshold
    assert abs(m["touchdown_y_ft"]) < 75.0
    assert not th.events_of("disengage_request")  # this pass keeps the VSS engaged


def test_offset_pass_s_turns_at_breakout():
    th = fly_linear_scenario(load_scenario(SCENARIOS / "ils_offset_sturn.toml"))
    m = approach_metrics(th)
    t_bo = m["events"]["breakout"]
    k = int(np.searchsorted(th.t_s, t_bo))
    assert th["ils/loc_dev_ft"][k] == pytest.approx(250.0, abs=60.0)  # flown offset
    assert abs(m["lineup_error_ft"]) < 0.5 * 250.0  # most of it removed by the flare
    phi = th["host/phi_deg"][k:]
    # left turn then right: an S-turn, flown with a transport pilot's gentle
    # bank (bank target rate-limited to 4 deg/s and smoothed, docs/ils_task.md)
    assert phi.min() < -4.0 and phi.max() > 4.0
    assert int(np.argmin(phi)) < int(np.argmax(phi))


def test_wing_down_and_pick_up():
    th = fly_linear_scenario(load_scenario(SCENARIOS / "ils_wing_down.toml"))
    m = approach_metrics(th)
    assert "wing_down" in m["events"] and "wings_level" in m["events"]
    assert m["bank_max_deg"] >= 18.0  # the 20 deg wing-down
    # full wheel with (pb/2u)max 0.22 (config T) rolls at up to 24 deg/s: picked up in seconds
    assert 0.5 < m["wing_pickup_s"] < 5.0
    assert m["phase_reached"] == "go_around"


def test_first_frame_logs_no_ground_speed_or_track_and_the_next_one_does():
    # one position gives no velocity: the first frame's ground speed used to be logged
    # as the airspeed (206 against 175 ft/s into the standard pass's wind) and its
    # track as the heading, which also set the pilot's drift estimate to zero
    from vsim.task.approach import IlsTask

    geom, spec, dt = IlsGeometry(), TaskSpec(), 1.0 / 30.0
    task = IlsTask(geom, spec, dt, 0.1, 0.01, lambda *a: None)
    st = start_state(geom, spec)
    meas = {"north_ft": st.north_ft, "east_ft": st.east_ft, "h_ft": st.h_ft, "phi_rad": 0.0,
            "psi_rad": math.radians(st.psi_deg), "vt_fps": 206.0, "h_dot_fps": -11.0}
    task.step(0.0, meas)
    assert math.isnan(task.signals["groundspeed_fps"])
    assert math.isnan(task.signals["track_deg"]) and math.isnan(task.track_deg)
    # 1/30 s later, 5.0 ft north and 3.0 ft east: 175 ft/s on a track of 31 deg
    task.step(dt, dict(meas, north_ft=st.north_ft + 5.0, east_ft=st.east_ft + 3.0))
    assert task.signals["groundspeed_fps"] == pytest.approx(math.hypot(150.0, 90.0))
    assert task.signals["track_deg"] == pytest.approx(math.degrees(math.atan2(3.0, 5.0)))

