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


def test_flare_and_touchdown_say_sink_with_one_sign(ils_standard_linear):
    # the review: "flare: sink -8.8 ft/s" beside "touchdown: sink 1.4 ft/s"; a sink is
    # positive down (docs/conventions.md: h_dot climb positive), in both messages
    th = ils_standard_linear
    for kind in ("flare", "touchdown"):
        (event,) = th.events_of(kind)
        sink = float(event.message.split("sink ", 1)[1].split(" ft/s", 1)[0])
        i = int(np.searchsorted(th.t_s, event.t_s))
        h_dot = th["host/h_dot_fps"][max(i - 1, 0):i + 2]  # the rows about the event
        assert sink > 0.0, event.message
        assert np.min(np.abs(-h_dot - sink)) < 0.5, (event.message, h_dot)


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



# ------------------------------------------------------------------ task logic, open loop
#
# IlsTask (vsim.task.task_law.task_step) fed scripted positions, not flown: each
# expectation is the closed form or the gate of docs/ils_task.md computed by hand
# from the scripted inputs, so none of them reads the law's own arithmetic back.

V_FPS = 200.0  # scripted ground speed, along the centreline
DT_S = 0.1
TAN3 = math.tan(math.radians(3.0))


def _ils_task(geom: IlsGeometry | None = None, **spec_kw):
    from vsim.task.approach import IlsTask

    events: list[tuple[float, str, str]] = []
    task = IlsTask(geom or IlsGeometry(), TaskSpec(**spec_kw), DT_S, 0.1, 0.01,
                   lambda t, kind, msg: events.append((t, kind, msg)))
    return task, events


def _meas(geom: IlsGeometry, x: float, y: float, height: float, phi_deg: float = 0.0,
          h_dot: float = -V_FPS * TAN3) -> dict[str, float]:
    north, east = geom.world_position(x, y)
    return {"north_ft": north, "east_ft": east, "h_ft": geom.runway_elevation_ft + height,
            "phi_rad": math.radians(phi_deg), "psi_rad": 0.0, "vt_fps": 206.0,
            "h_dot_fps": h_dot}


def _straight_in(task, events, x0: float = 40000.0, y: float = 0.0, x_end: float = -1500.0,
                 phi=None):
    """Fly the script: level at the intercept altitude, then down the glide path.

    Returns per step ``(t_s, x, height, cmd, signals, kinds raised, done)``.
    """
    g, h_int = task.geom, task.h_int_ft
    out = []
    k = 0
    while True:
        t = k * DT_S
        x = x0 - V_FPS * t
        if x < x_end:
            return out
        height = min(h_int, (x + g.gpip_ft) * TAN3)
        n = len(events)
        cmd = task.step(t, _meas(g, x, y, height, phi(t) if phi else 0.0))
        out.append((t, x, height, cmd, dict(task.signals), [e[1] for e in events[n:]],
                    task.done))
        k += 1


def _first(rows, cond) -> int:
    return next(i for i, r in enumerate(rows) if cond(r))


def _raised(rows, kind: str) -> int:
    return _first(rows, lambda r: kind in r[5])


def test_task_reads_the_ils_as_the_closed_form():
    g = IlsGeometry(runway_heading_deg=90.0, threshold_north_ft=1000.0,
                    threshold_east_ft=-2000.0, runway_elevation_ft=100.0)
    task, _ = _ils_task(g)
    x, y = 15000.0, -150.0
    height = (x + g.gpip_ft) * TAN3 + 40.0  # 40 ft above the path, 150 ft left
    task.step(0.0, _meas(g, x, y, height))
    s = task.signals
    assert s["dist_to_threshold_ft"] == pytest.approx(x, abs=1e-9)
    assert s["loc_dev_ft"] == pytest.approx(y, abs=1e-9)
    assert s["height_ft"] == pytest.approx(height, abs=1e-9)
    assert s["gs_dev_ft"] == pytest.approx(40.0, abs=1e-9)
    # dots: the angle off the antenna over its degrees per dot (0.7/2 and 175 ft at the
    # threshold); both negative-left, positive-above
    gs_deg = math.degrees(math.atan2(height, x + 1050.0)) - 3.0
    assert s["gs_dev_dots"] == pytest.approx(gs_deg / 0.35, rel=1e-12)
    loc_deg = math.degrees(math.atan2(y, x + g.loc_antenna_ft))
    assert s["loc_dev_dots"] == pytest.approx(loc_deg / g.loc_deg_per_dot, rel=1e-12)
    assert s["loc_dev_dots"] < 0 < s["gs_dev_dots"]


def test_task_angles_are_taken_no_closer_than_100_ft_to_the_antennas():
    # past the glide-slope antenna (x + 1050 ft < 100 ft) the angle's range is held at
    # 100 ft, so the needle stays finite over the runway
    g = IlsGeometry()
    task, _ = _ils_task(g)
    task.step(0.0, _meas(g, -1500.0, 10.0, 20.0))
    gs_deg = math.degrees(math.atan2(20.0, 100.0)) - 3.0
    assert task.signals["gs_dev_dots"] == pytest.approx(gs_deg / 0.35, rel=1e-12)
    assert task.signals["gs_dev_ft"] == pytest.approx(20.0 - (-1500.0 + 1050.0) * TAN3)


def test_ground_velocity_is_filtered_with_a_1_s_lag():
    g = IlsGeometry()
    task, _ = _ils_task(g)
    base = _meas(g, 30000.0, 0.0, 1500.0)
    n0, e0 = base["north_ft"], base["east_ft"]
    task.step(0.0, base)
    task.step(DT_S, dict(base, north_ft=n0 + 15.0, east_ft=e0 + 9.0))  # 150, 90 ft/s
    task.step(2 * DT_S, dict(base, north_ft=n0 + 33.0, east_ft=e0 + 9.0))  # 180, 0 ft/s
    a = 1.0 - math.exp(-DT_S / 1.0)
    vn, ve = 150.0 + a * (180.0 - 150.0), 90.0 + a * (0.0 - 90.0)
    assert task.signals["groundspeed_fps"] == pytest.approx(math.hypot(vn, ve), rel=1e-9)
    assert task.track_deg == pytest.approx(math.degrees(math.atan2(ve, vn)), rel=1e-9)


def test_straight_in_events_phases_and_gates():
    task, events = _ils_task(gear_height_ft=7.5)
    g, om = task.geom, task.geom.om_distance_ft
    rows = _straight_in(task, events)
    kinds = [e[1] for e in events]
    assert kinds == ["loc_capture", "gs_capture", "outer_marker", "decision_height", "breakout",
                     "flare", "disengage_request", "touchdown"]
    assert rows[0][5] == ["loc_capture"]  # on the centreline from the first step
    assert events[0][2] == "localizer alive at +0.00 dots, y 0 ft"
    # glide slope: captured once the path is within 3 s of sink below him, i.e. 3 s of
    # ground distance before the outer marker (he holds the OM's height until there)
    assert _raised(rows, "gs_capture") == _first(rows, lambda r: r[1] < om + 3.0 * V_FPS)
    assert _raised(rows, "outer_marker") == _first(rows, lambda r: r[1] <= om)
    # 200 ft: decision height and breakout in the same step, the first at or below it
    k_dh = _first(rows, lambda r: r[2] <= g.decision_height_ft)
    assert rows[k_dh][5] == ["decision_height", "breakout"]
    # the flare at 50 ft of the wheels (7.5 ft below the measured point), and the
    # safety pilot asked to take over in the same step
    k_flare = _first(rows, lambda r: r[2] - 7.5 <= 50.0)
    assert rows[k_flare][5] == ["flare", "disengage_request"]
    assert task.disengage_requested
    # touchdown: the first step with the wheels on the runway
    k_td = _first(rows, lambda r: r[2] - 7.5 <= 0.0)
    assert rows[k_td][5] == ["touchdown"]
    t_td, x_td, h_td = rows[k_td][:3]
    assert task.done
    assert task.touchdown == pytest.approx({"t_s": t_td, "sink_fps": V_FPS * TAN3,
                                            "x_past_threshold_ft": -x_td, "y_ft": 0.0,
                                            "vt_fps": 206.0})
    assert events[-1][2] == (f"sink {V_FPS * TAN3:.1f} ft/s, {-x_td:.0f} ft past threshold, "
                             "y +0 ft")
    phases = [r[4]["phase"] for r in rows]
    assert phases == sorted(phases)  # never back
    assert [phases[k] for k in (0, _raised(rows, "gs_capture"), k_dh, k_flare, k_td)] == [
        1.0, 2.0, 3.0, 4.0, 5.0]
    # on the ground: no track loop, no sink asked for
    assert rows[-1][3].track_cmd_deg is None and rows[-1][3].h_dot_cmd_fps == 0.0


def test_no_decision_height_without_the_glide_slope():
    # far off the localizer (over 2 dots) nothing is captured: descending through 200 ft
    # does not end an instrument approach that was never flown
    task, events = _ils_task()
    g = task.geom
    for k, height in enumerate((1000.0, 500.0, 199.0, 100.0)):
        task.step(k * DT_S, _meas(g, 20000.0 - 20.0 * k, 5000.0, height))
    assert events == [] and task.phase == PHASES["intercept"]


def test_decision_height_gate_is_at_or_below_200_ft():
    task, events = _ils_task(start_on_course=True)
    g = task.geom
    task.step(0.0, _meas(g, 3000.0, 0.0, 200.5))
    assert task.phase == PHASES["glide_slope"]
    assert [e[1] for e in events] == ["loc_capture", "gs_capture"]  # started on course
    task.step(DT_S, _meas(g, 2980.0, 0.0, 200.0))
    assert task.phase == PHASES["visual"]
    assert [e[1] for e in events[2:]] == ["decision_height", "breakout"]


def test_flare_command_is_the_exponential_to_touchdown_sink_and_the_pitch_ramp():
    task, events = _ils_task()
    rows = _straight_in(task, events, x0=3000.0)
    k_flare = _raised(rows, "flare")
    k = k_flare + 15  # 1.5 s into the flare
    t, _, height, cmd = rows[k][:4]
    assert t - rows[k_flare][0] == pytest.approx(1.5)
    gs_rate = V_FPS * TAN3  # the path's sink at this ground speed, 10.5 ft/s
    tau = 50.0 / (gs_rate - 2.0)
    assert cmd.h_dot_cmd_fps == pytest.approx(-height / tau - 2.0, rel=1e-6)
    assert cmd.pitch_bias_deg == pytest.approx(3.0 * 1.5 / 3.0, rel=1e-9)
    assert rows[k + 20][3].pitch_bias_deg == 3.0  # the round-out held once made
    assert cmd.throttle is None  # the speed loop keeps the throttle


def test_vertical_guidance_before_and_on_the_glide_slope():
    g = IlsGeometry()
    task, _ = _ils_task()
    h_int = task.h_int_ft
    # intercept: back to the intercept altitude at k_h (0.1 /s), at most 15 ft/s
    cmd = task.step(0.0, _meas(g, 50000.0, -6000.0, h_int + 50.0))
    assert cmd.h_dot_cmd_fps == pytest.approx(-5.0)
    cmd = task.step(DT_S, _meas(g, 49980.0, -6000.0, h_int + 1000.0))
    assert cmd.h_dot_cmd_fps == -15.0
    assert cmd.track_cmd_deg == pytest.approx(30.0)  # the dogleg heading
    # on the glide slope the needle pegs at 2.5 dots: he flies its feet, scaled by
    # the peg, on top of the path's sink rate
    task, _ = _ils_task(start_on_course=True)
    x = 20000.0
    base = _meas(g, x, 0.0, (x + 1050.0) * TAN3)
    task.step(0.0, base)
    high = (x - 20.0 + 1050.0) * TAN3 + 600.0
    cmd = task.step(DT_S, dict(_meas(g, x - 20.0, 0.0, high)))
    s = task.signals
    assert s["gs_dev_dots"] > 2.5
    gs_rate = s["groundspeed_fps"] * TAN3
    assert cmd.h_dot_cmd_fps == pytest.approx(
        -gs_rate - 0.1 * 600.0 * 2.5 / s["gs_dev_dots"], rel=1e-9)


def test_lateral_guidance_and_the_offset():
    task, events = _ils_task(start_on_course=True, lateral_offset_ft=250.0,
                             offset_start_x_ft=27000.0)
    g = task.geom
    task.step(0.0, _meas(g, 28000.0, 100.0, (28000.0 + 1050.0) * TAN3))
    task.step(DT_S, _meas(g, 27980.0, 100.0, (27980.0 + 1050.0) * TAN3))
    cmd = task.step(2 * DT_S, _meas(g, 27960.0, 100.0, (27960.0 + 1050.0) * TAN3))
    # not yet at the offset's start: back to the centreline at k_y/V rad per ft
    assert "offset_start" not in [e[1] for e in events]
    v = task.signals["groundspeed_fps"]
    assert v == pytest.approx(V_FPS, rel=1e-9)
    assert cmd.track_cmd_deg == pytest.approx(360.0 + math.degrees(-0.01 * 100.0 / v))
    cmd = task.step(3 * DT_S, _meas(g, 26990.0, 100.0, (26990.0 + 1050.0) * TAN3))
    assert [e[1] for e in events][-1] == "offset_start"
    assert events[-1][2] == "flying +250 ft offset"
    assert cmd.track_cmd_deg == pytest.approx(math.degrees(0.01 * 150.0 / task.signals[
        "groundspeed_fps"]), rel=1e-6)


def test_go_around_ends_the_task_10_s_later():
    task, events = _ils_task(end="go_around", go_around_height_ft=10.0)
    rows = _straight_in(task, events, x0=3000.0, x_end=-4000.0)
    k_ga = _raised(rows, "go_around")
    assert k_ga == _first(rows, lambda r: r[2] <= 10.0)  # gear height 0: the CG's height
    assert "touchdown" not in [e[1] for e in events] and not task.touchdown
    t_ga = rows[k_ga][0]
    cmd = rows[k_ga][3]
    assert (cmd.h_dot_cmd_fps, cmd.throttle) == (10.0, 1.0)  # climb away at full power
    t_done = next(r[0] for r in rows if r[6])
    assert t_done == pytest.approx(t_ga + 10.0, abs=DT_S / 2)
    assert t_done >= t_ga + 10.0


def test_no_disengage_request_when_the_pass_keeps_the_vss():
    task, events = _ils_task(disengage_at_flare=False)
    _straight_in(task, events, x0=3000.0)
    kinds = [e[1] for e in events]
    assert "flare" in kinds and "disengage_request" not in kinds
    assert not task.disengage_requested


def _wing_pass(bank_deg: float, phi):
    task, events = _ils_task(start_on_course=True, wing_down_height_ft=1000.0,
                             wing_down_bank_deg=bank_deg, wing_down_hold_s=2.0)
    rows = _straight_in(task, events, x0=20000.0, x_end=5000.0, phi=phi)
    return rows, events


def test_wing_down_held_then_picked_up_with_full_wheel():
    # bank reaches 19 deg (past 0.9 x 20) 1 s after the wing goes down at 1000 ft
    t_down = (20000.0 - (1000.0 / TAN3 - 1050.0)) / V_FPS  # where the path is 1000 ft up

    def phi(t):
        return 0.0 if t < t_down + 1.0 else (19.0 if t < t_down + 4.0 else 5.0)

    rows, events = _wing_pass(20.0, phi)
    k_down = _raised(rows, "wing_down")
    assert k_down == _first(rows, lambda r: r[2] <= 1000.0)
    assert rows[k_down][3].phi_cmd_deg == 20.0
    # picked up once held 2 s from the wing-down (the bank is reached by then)
    k_pick = _raised(rows, "wing_pickup")
    assert rows[k_pick][0] - rows[k_down][0] == pytest.approx(2.0, abs=DT_S / 2)
    assert rows[k_pick][3].wheel_deg == -60.0  # the wheel, not the bank loop
    assert rows[k_pick + 1][3].phi_cmd_deg is None
    # level once the bank is under 0.3 x 20 deg: the wheel is let go
    k_level = _raised(rows, "wings_level")
    assert rows[k_level][0] >= t_down + 4.0 and rows[k_level - 1][0] < t_down + 4.0 + DT_S
    assert rows[k_level + 1][3].wheel_deg is None
    assert [e[1] for e in events if e[1].startswith("wing")] == [
        "wing_down", "wing_pickup", "wings_level"]
    assert events[3][2] == "picking up from +19.0 deg, full wheel"


def test_wing_down_to_the_left_and_a_bank_never_reached():
    rows, events = _wing_pass(-20.0, lambda t: 0.0)  # never banks: picked up after 20 s
    k_down, k_pick = _raised(rows, "wing_down"), _raised(rows, "wing_pickup")
    assert rows[k_down][3].phi_cmd_deg == -20.0
    assert rows[k_pick][0] - rows[k_down][0] == pytest.approx(20.0, abs=DT_S * 1.5)
    assert rows[k_pick][0] - rows[k_down][0] > 20.0
    assert [e[2] for e in events if e[1] == "wing_pickup"] == [
        "bank +0.0 deg not reached in 20 s"]
    assert rows[k_pick][3].wheel_deg == 60.0  # against a left bank: right wheel
    assert "wings_level" in rows[k_pick][5]  # already level


def test_visual_lineup_is_three_times_as_firm_and_limited_to_30_deg():
    task, _ = _ils_task(start_on_course=True)
    g = task.geom
    task.step(0.0, _meas(g, 2000.0, 20.0, 150.0))  # below 200 ft: visual
    cmd = task.step(DT_S, _meas(g, 1980.0, 20.0, 149.0))
    assert task.phase == PHASES["visual"]
    v = task.signals["groundspeed_fps"]
    assert cmd.track_cmd_deg == pytest.approx(360.0 + math.degrees(-3 * 0.01 * 20.0 / v))
    task, _ = _ils_task(start_on_course=True)  # 5000 ft left: 0.75 rad wanted
    task.step(0.0, _meas(g, 2000.0, -5000.0, 150.0))
    cmd = task.step(DT_S, _meas(g, 1980.0, -5000.0, 149.0))
    assert cmd.track_cmd_deg == pytest.approx(30.0)


def test_pack_task_copies_the_state_and_adds_the_trim_point():
    # the compiled loop measures north/east from the trim point; the task, the world's
    from types import SimpleNamespace

    from vsim.task import task_law

    task, _ = _ils_task()
    task.step(0.0, _meas(task.geom, 30000.0, -100.0, 1400.0))
    start = SimpleNamespace(north_ft=-31000.0, east_ft=-200.0)
    P, S = task_law.pack_task(SimpleNamespace(task=task, start=start))
    assert (P[task_law.P_START_N], P[task_law.P_START_E]) == (-31000.0, -200.0)
    assert task.P[task_law.P_START_N] == 0.0 and task.P[task_law.P_START_E] == 0.0
    assert np.array_equal(S, task.S, equal_nan=True) and S is not task.S
    S[task_law.S_PHASE] = 6.0
    assert task.phase == PHASES["localizer"]
