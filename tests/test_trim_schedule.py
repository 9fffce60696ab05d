"""The host's lateral trim over power and speed (vsim/host/trim_schedule.py).

The B26's two propellers turn the same way: their torque reaction rolls it against
their rotation, more at more power and less at more speed. These tests hold the
schedule to JSBSim's own trim at points it was not built from, its sign to the
physics, the law's inverse feed-forward to the law itself, and the lateral match of
a closed-loop run to the model fed the wheel less the host's trim.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from vsim.core.flight import FlightCondition
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.sim import runner
from vsim.targets.lateral_reference import LATERAL_SIGNALS, reference_signals
from vsim.vss.feedback import LateralGains, ResponseFeedback
from vsim.vss.gain_design import target_model
from vsim.vss.sensors import SensorSpec

#: A grid of four points for the cache's test: what it checks (the run's host never
#: re-trimmed, the file read back to the same bits) does not depend on the grid's size,
#: and it costs 4 JSBSim trims where the run's grid costs 65
SMALL_GRID = ((0.93, 1.0), (-1.0, 0.0))


@dataclass(frozen=True)
class Measured:
    """A schedule measured once for the module into an empty cache (on ``SMALL_GRID``),
    and the run's host around it."""

    host: object  # the run's B26: trimmed before the schedule was measured
    cond: FlightCondition
    schedule: object  # vsim.host.trim_schedule.LateralTrimSchedule
    state_before: np.ndarray  # its measurements before the schedule, and after
    state_after: np.ndarray
    cache: Path  # the user cache it was written into


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    from vsim.host import trim_schedule

    full_grid = trim_schedule.lateral_trim_schedule

    def small(own, cond):
        return full_grid(own, cond, *SMALL_GRID)

    cache = tmp_path_factory.mktemp("cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("VSIM_CACHE_DIR", str(cache))
        mp.setattr(trim_schedule, "lateral_trim_schedule", small)
        host = runner.make_host("B26", None)
        cond = FlightCondition()
        host.trim(cond)
        state_before = host.read().copy()
        schedule = trim_schedule.run_trim_schedule(host, cond)
        return Measured(host, cond, schedule, state_before, host.read().copy(), cache)


@pytest.fixture(scope="module")
def b26_schedule():
    """A B26 trimmed at the run's condition (to trim fresh points on), its trim, and the
    run's schedule on its own 65-point grid.

    The schedule is the one a run reads: from the user's cache when a run (or an earlier
    session) measured it for these host files and this code, else measured now (65 JSBSim
    trims, about 10 s) and kept there. A read one is the measured one to the bit
    (``test_run_schedule_is_cached_and_leaves_the_run_host_alone``).
    """
    from vsim.host.trim_schedule import run_trim_schedule

    host = runner.make_host("B26", None)
    cond = FlightCondition()
    trim = host.trim(cond)
    return host, cond, trim, run_trim_schedule(host, cond)


def test_schedule_gives_jsbsims_trim_between_its_points(b26_schedule):
    """Off the grid (its rows 175-241 ft/s, gamma -7..5 deg a degree apart) a fresh JSBSim trim's
    aileron and rudder are read back from the throttle and airspeed within 0.05 and
    0.02 deg, over a 3 deg span of aileron."""
    host, cond, _, sched = b26_schedule
    for vt, gam in ((190.0, -4.5), (225.0, 0.5), (215.0, 3.5)):
        tr = host.trim(replace(cond, vt_fps=vt, gamma_deg=gam))
        ail, rud = sched.surfaces(np.array([tr.throttle]), np.array([tr.vt_fps]))
        assert abs(ail[0] - tr.aileron_rad) * RAD2DEG < 0.05, (vt, gam)
        assert abs(rud[0] - tr.rudder_rad) * RAD2DEG < 0.02, (vt, gam)


def test_more_power_needs_right_aileron_and_more_speed_less(b26_schedule):
    """Propellers turning clockwise seen from behind (the B26's sense 1) roll it left: the
    trim aileron goes negative (right roll, docs/conventions.md) with power, by more than
    2 deg from idle descent to climb power, and a faster airplane needs less of it."""
    _, cond, _, sched = b26_schedule
    thr = np.array([0.4, 0.8, 0.8])
    vt = np.array([cond.vt_fps, cond.vt_fps, 1.15 * cond.vt_fps])
    ail, _ = sched.surfaces(thr, vt)
    assert ail[1] - ail[0] < -2.0 * DEG2RAD
    assert ail[1] < ail[2] < ail[0]


def _law(gains):
    return ResponseFeedback(gains, 20.0 * DEG2RAD, 25.0 * DEG2RAD, 1.0 / 120.0,
                            sensors=SensorSpec(vane_noise_rad=0.0, gyro_noise_rad_s=0.0),
                            target=target_model("T"))


def test_inceptors_for_surfaces_invert_the_feed_forward():
    """The wheel and pedal it returns, held, settle the law's commands at the asked
    surfaces from trim, with every feedback signal at its engage value."""
    gains = LateralGains(ga=0.57, ka_beta=-0.07, ka_p=-0.28, ka_r=-0.06, gr=0.26,
                         kr_beta=1.10, kr_p=-0.20, kr_r=-0.14, gr_a=0.07)
    law = _law(gains)
    wheel, pedal = law.inceptors_for_surfaces(-1.5 * DEG2RAD, -0.4 * DEG2RAD)
    meas = np.zeros(32)
    for k in range(600):  # 5 s: the aileron lag settles
        cmd = law.step(meas, {"wheel_deg": float(wheel), "pedal_in": float(pedal)}, k / 120)
    assert cmd[0] * RAD2DEG == pytest.approx(-1.5, abs=1e-6)
    assert cmd[1] * RAD2DEG == pytest.approx(-0.4, abs=1e-6)
    assert 7.0 < wheel < 9.0  # 1.5 deg of host aileron at 0.19 deg per wheel deg


def test_a_standing_trim_wheel_is_not_fed_to_the_model():
    """A host holding its trim with 8 deg of wheel, wings level: fed the wheel the model
    rolls away (tens of degrees in 20 s, the standing roll command), fed the wheel less
    the trim wheel it stays level."""
    law = _law(LateralGains(ga=0.57, gr=0.26))
    n, dt, rows = 4, 1.0 / 120.0, 600
    signals = {"pilot/wheel_deg": np.full(rows, 8.0), "pilot/pedal_in": np.zeros(rows),
               **{f"host/{q}": np.zeros(rows) for q in LATERAL_SIGNALS}}
    fed = reference_signals(signals, law, n, dt)
    trimmed = reference_signals(signals, law, n, dt,
                                trim_inceptors=(np.full(rows, 8.0), np.zeros(rows)))
    assert np.max(np.abs(fed["error/phi_deg"])) > 20.0
    for q in LATERAL_SIGNALS:
        assert np.max(np.abs(trimmed[f"error/{q}"])) < 1e-12, q


def test_run_schedule_is_cached_and_leaves_the_run_host_alone(measured, monkeypatch):
    """The run's schedule is trimmed on a host of its own (JSBSim's trim starts from the
    state it finds, so trimming the run's host over the grid would move the run's trim by
    1e-12) and read back from the cache to the same bits as measured."""
    from vsim.host.trim_schedule import run_trim_schedule

    monkeypatch.setenv("VSIM_CACHE_DIR", str(measured.cache))
    assert np.array_equal(measured.state_after, measured.state_before)  # never re-trimmed
    assert list((measured.cache / "trim_schedules").glob("*.json"))
    assert measured.schedule.throttle.shape == (2, 2)  # measured on the small grid
    read = run_trim_schedule(measured.host, measured.cond)
    for name in ("vt_fps", "throttle", "aileron_rad", "rudder_rad"):
        assert np.array_equal(getattr(read, name), getattr(measured.schedule, name)), name


def test_the_schedule_at_the_runs_condition_is_the_runs_own_trim(b26_schedule):
    """The run's schedule's aileron at the run's trim throttle and speed is the run's own
    trim's (same host file, same condition; fresh hosts agree to JSBSim's trim tolerance)."""
    _, cond, tr, sched = b26_schedule
    ail, _ = sched.surfaces(np.array([tr.throttle]), np.array([cond.vt_fps]))
    assert abs(ail[0] - tr.aileron_rad) * RAD2DEG < 0.05


def test_a_measurements_key_follows_the_engine_files_an_aircraft_borrows(tmp_path,
                                                                         monkeypatch):
    """B26-DLC reads its engines and propellers from the B26's folder
    (``file="../../B26/Engines/..."``): an edit there changes what its cached flap
    curve, turn trims and trim schedule measure, so it changes their key; an edit to a
    file it does not read (the B26's own airframe) does not."""
    import shutil
    from types import SimpleNamespace

    from vsim.core.flight import FlightCondition
    from vsim.core.paths import models_dir
    from vsim.host import trim_schedule

    shutil.copytree(models_dir() / "aircraft", tmp_path / "aircraft")
    monkeypatch.setattr(trim_schedule, "models_dir", lambda: tmp_path)
    host = SimpleNamespace(aircraft="B26-DLC", dt_s=1.0 / 120.0, terrain_ft=0.0)
    cond = FlightCondition()
    before = trim_schedule.host_digest(host, cond, "flap")
    airframe = tmp_path / "aircraft" / "B26" / "B26.xml"
    airframe.write_text(airframe.read_text() + "\n<!-- not B26-DLC's -->\n")
    assert trim_schedule.host_digest(host, cond, "flap") == before
    engine = tmp_path / "aircraft" / "B26" / "Engines" / "R-2800-79.xml"
    assert engine.is_file()
    engine.write_text(engine.read_text() + "\n<!-- an edited engine -->\n")
    assert trim_schedule.host_digest(host, cond, "flap") != before
