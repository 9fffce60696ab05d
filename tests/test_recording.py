"""The Rerun recording: verifies with the rerun CLI and reads back the logged values."""

import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest
from conftest import ROOT, SCENARIOS

from vsim.core.history import Event, TimeHistory
from vsim.outputs.recording import attitude_quaternions_xyzw, write_recording

rr = pytest.importorskip("rerun")
DT_S = 1.0 / 120.0


def rerun_cli() -> list[str] | None:
    exe = shutil.which("rerun")
    if exe:
        return [exe]
    probe = subprocess.run([sys.executable, "-m", "rerun", "--version"], capture_output=True)
    return [sys.executable, "-m", "rerun"] if probe.returncode == 0 else None


def verify(path) -> None:
    cli = rerun_cli()
    if cli is None:
        pytest.skip(
            "rerun CLI absent from this rerun-sdk install (no `rerun`, no `python -m rerun`)"
        )
    proc = subprocess.run(
        [*cli, "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr[-2000:]


def approach_history(duration_s=12.0, n_extra=0):
    t = np.arange(0, duration_s, DT_S)
    theta_m = 2.0 * (1 - np.exp(-0.28 * t) * np.cos(0.286 * t))
    s = {
        "model/theta_deg": theta_m,
        "host/theta_deg": theta_m - 0.03 * np.sin(t),
        "error/theta_deg": 0.03 * np.sin(t),
        "host/phi_deg": 5.0 * np.sin(0.5 * t),
        "pilot/stick_in": 0.2 * np.sin(0.3 * t),
        "surfaces/elevator_deg": -np.sin(0.3 * t),
        "vss/engaged": (t > 1.0).astype(float),
        "ils/gs_dev_dots": 0.4 * np.sin(0.2 * t),
        "ils/loc_dev_dots": -0.2 * np.cos(0.2 * t),
        "world/north_ft": -20000 + 206.0 * t,
        "world/east_ft": 30.0 * np.sin(0.1 * t),
        "world/h_ft": 1100.0 - 10.8 * t,
        "world/psi_deg": np.full_like(t, 2.0),
    }
    for i in range(n_extra):
        s[f"host/extra_{i}_deg"] = np.sin(0.01 * i * t)
    events = [Event(1.0, "engage", "VSS engaged"), Event(6.0, "gs_capture", "glide slope")]
    meta = {
        "scenario": "scenarios/ils_standard.toml",
        "long": "D",
        "lat": "T",
        "aircraft": "B26",
        "seed": 3,
        "dt_s": DT_S,
        "vsim_version": "0.1.0",
        "duration_s": duration_s,
    }
    return TimeHistory(t, s, events, meta)


def read_back(path):
    """entity path -> list of record batches, plus the store entries (rerun 0.41 chunk API)."""
    reader = rr.chunk.RrdReader(path)
    by_entity = {}
    for chunk in reader.stream().to_chunks():
        by_entity.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())
    return reader, by_entity


def column(batches, name):
    import pyarrow as pa

    out = []
    for b in batches:
        if name in b.schema.names:
            col = b.column(name)
            if pa.types.is_duration(col.type):
                col = col.cast(pa.int64())  # ns; timedelta would lose the nanoseconds
            out += col.to_pylist()
    return out


def test_recording_verifies_and_reads_back_values(tmp_path):
    th = approach_history()
    path = write_recording(th, tmp_path, metrics={"theta_error_max_deg": 0.03})
    assert path == tmp_path / "recording.rrd" and not (tmp_path / "recording.rrd.part").exists()
    verify(path)
    reader, ents = read_back(path)
    assert reader.blueprints(), "default blueprint stored with the recording"

    # one entity, a component per signal (its archetype the group), one time column;
    # float32 on a grid within a thousandth of the signal's engaged span (under a pixel)
    from vsim.outputs.recording import RECORDING_GRID_SHARE
    from vsim.outputs.recording_layout import engaged_window

    t0, t1 = engaged_window(th)
    engaged = (th.t_s >= t0) & (th.t_s <= t1)

    def bar(name):
        return RECORDING_GRID_SHARE * np.ptp(th[name][engaged])

    got = np.array([v[0] for v in column(ents["/signals"], "host:theta_deg")])
    assert np.max(np.abs(got - th["host/theta_deg"])) <= bar("host/theta_deg")
    assert max(abs(got - th["host/theta_deg"])) > 0  # stored rounded, not float64
    field = next(b.schema.field("host:theta_deg") for b in ents["/signals"]
                 if "host:theta_deg" in b.schema.names)
    assert field.metadata[b"rerun:archetype"] == b"host"  # the Viewer groups by it
    times_ns = column(ents["/signals"], "sim_time")
    np.testing.assert_allclose(np.array(times_ns) / 1e9, th.t_s, atol=1e-9)
    static = {c.entity_path: c.to_record_batch() for c in
              rr.chunk.RrdReader(path).stream().to_chunks() if c.is_static}
    for name in th.names:
        group, quantity = name.split("/", 1)
        values = column(ents["/signals"], f"{group}:{quantity}")
        if np.all(th[name] == th[name][0]):  # one value over the run: once, static
            assert f"{group}:{quantity}" in static["/signals"].schema.names, name
        else:
            assert len(values) == len(th), name
    # world/north_ft: -20000 ft with a 2,500 ft swing, within its bar
    north = np.array([v[0] for v in column(ents["/signals"], "world:north_ft")])
    assert np.max(np.abs(north - th["world/north_ft"])) <= bar("world/north_ft")

    vss_events = column(ents["/vss/events"], "TextLog:text")
    assert vss_events == [["engage: VSS engaged"]]
    assert column(ents["/ils/events"], "TextLog:text") == [["gs_capture: glide slope"]]
    assert column(ents["/ils/limits/plus_1_dot"], "Scalars:scalars") == [[1.0], [1.0]]

    props = ents["/__properties/vsim"]
    assert column(props, "complete") == [[True]]
    assert column(props, "scenario") == [["scenarios/ils_standard.toml"]]
    assert column(props, "seed") == [[3]]
    assert column(ents["/__properties/metrics"], "theta_error_max_deg") == [[0.03]]

    # the host's attitude: one Transform3D per sample, at the flown position (x east, y north, z up)
    xyz = column(ents["/world/host"], "Transform3D:translation")
    assert len(xyz) == len(th)
    expected = [th["world/east_ft"][10], th["world/north_ft"][10], th["world/h_ft"][10]]
    assert xyz[10][0] == pytest.approx(expected, rel=1e-6)  # stored as float32
    assert (
        "/world/trajectory" in ents and "/world/runway" in ents and "/world/ils/glide_slope" in ents
    )


def test_attitude_quaternions_closed_form():
    from scipy.spatial.transform import Rotation

    # psi 90 deg (nose east), theta 10 deg up: body x points (east, north, up) = (cos 10, 0, sin 10)
    q = attitude_quaternions_xyzw(
        np.array([90.0, 0.0]), np.array([10.0, 0.0]), np.array([0.0, 30.0])
    )
    r = Rotation.from_quat(q)
    c, s = math.cos(math.radians(10)), math.sin(math.radians(10))
    np.testing.assert_allclose(r[0].apply([1, 0, 0]), [c, 0, s], atol=1e-12)
    # level heading north, 30 deg right bank: right wing (body y) points east and 30 deg down
    c30, s30 = math.cos(math.radians(30)), math.sin(math.radians(30))
    np.testing.assert_allclose(r[1].apply([0, 1, 0]), [c30, 0, -s30], atol=1e-12)
    np.testing.assert_allclose(r[1].apply([1, 0, 0]), [0, 1, 0], atol=1e-12)
    # and every attitude as scipy composes it (ENU from NED, then the 3-2-1 Euler angles)
    rng = np.random.default_rng(1)
    psi, theta, phi = rng.uniform(-180, 360, 500), rng.uniform(-89, 89, 500), rng.uniform(
        -180, 180, 500)
    ref = (Rotation.from_matrix([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]]) * Rotation.from_euler(
        "ZYX", np.column_stack([psi, theta, phi]), degrees=True)).as_quat()
    np.testing.assert_allclose(attitude_quaternions_xyzw(psi, theta, phi), ref, rtol=0,
                               atol=1e-15)


def test_incomplete_run_recording_is_readable_and_marked(tmp_path):
    full = approach_history()
    th = full.window(0.0, 7.5)
    th.complete = False
    th.failure = "host left the envelope: alpha 21.0 deg > 20 deg"
    path = write_recording(th, tmp_path)
    verify(path)
    _, ents = read_back(path)
    props = ents["/__properties/vsim"]
    assert column(props, "complete") == [[False]]
    assert column(props, "failure") == [[th.failure]]
    assert column(props, "stopped_at_s")[0][0] == pytest.approx(th.t_s[-1])
    texts = column(ents["/vss/events"], "TextLog:text")
    levels = column(ents["/vss/events"], "TextLog:level")
    assert texts[-1][0].startswith(f"run stopped at t = {th.t_s[-1]:.2f} s: host left the envelope")
    assert levels[-1] == ["ERROR"]


@pytest.mark.slow
def test_six_minute_history_at_full_rate_records_every_sample(tmp_path):
    # 6 minutes at 120 Hz (43,200 samples) by ~60 signals; its cost is the benchmarks'
    # (benchmarks/campaign_bench.py), not a test's
    th = approach_history(duration_s=360.0, n_extra=47)
    assert len(th) == 43200 and len(th.names) >= 60
    path = write_recording(th, tmp_path)
    verify(path)
    _, ents = read_back(path)
    assert len(column(ents["/signals"], "sim_time")) == 43200


def test_scenario_recording_rate_reaches_the_recording_and_its_rebuild(tmp_path):
    # a scripted run logs at the host rate (120 Hz): "full" records every row, the
    # default 30 Hz every 4th; `vsim report` rebuilds at the rate the scenario chose

    from vsim.cli.main import main
    from vsim.outputs.run_folder import run_scenario_to_dir

    src = SCENARIOS / "long_step_case5.toml"
    counts = {}
    for rate in ('"full"', "30.0"):
        scen = tmp_path / f"step_{len(counts)}.toml"
        scen.write_text(src.read_text() + f"\n[outputs]\nreport = false\nrecording_rate_hz = "
                        f"{rate}\n")
        out = tmp_path / f"run_{len(counts)}"
        run_scenario_to_dir(scen, out, {"duration_s": 2.0})
        th = TimeHistory.load(out)
        _, ents = read_back(out / "recording.rrd")
        counts[rate] = (len(th), len(column(ents["/signals"], "sim_time")))
    rows, full = counts['"full"']
    assert full == rows == 241  # 2 s at 120 Hz
    assert counts["30.0"][1] == 61  # every 4th row, and the last
    assert main(["report", str(tmp_path / "run_0")]) == 0
    _, ents = read_back(tmp_path / "run_0" / "recording.rrd")
    assert len(column(ents["/signals"], "sim_time")) == 241


def test_report_document_names_the_configurations_flown():
    """The recording's /report text carries the configuration beside the verdicts."""
    from vsim.outputs.recording import _rows_markdown

    t = np.linspace(0.0, 1.0, 11)
    th = TimeHistory(t, {"host/theta_deg": t}, [], {"long": "F", "lat": "T"})
    text = _rows_markdown(th, [])
    assert "## Configurations flown" in text
    # seed 001 Table II F: R 3.44 (range 2, sd 0.75, 9 ratings); Table III T: R 4.5
    assert ("- **longitudinal (Table II) F**: f_nsp 0.16 cps, zeta_sp 0.7, F_ES/g 100 lb/g, "
            "delta_ES/g 8 in/g. Pilots: R 3.44 (range 2, sd 0.75, n 9). Predicted Level 1") in text
    assert "- **lateral (Table III) T**: tau_R 1 s, (pb/2u)max 0.22. Pilots: R 4.5" in text
    assert "Configurations" not in _rows_markdown(TimeHistory(t, {}, [], {}), [])


def test_float32_only_where_it_draws_the_same():
    from vsim.outputs.recording import storage_dtype

    t = np.linspace(0.0, 10.0, 101)
    assert storage_dtype(2.0 * np.sin(t)) == np.float32
    # 200 ft/s swinging by 1e-3 ft/s: float32's ulp (1.5e-5) is 1.5 % of the swing
    assert storage_dtype(200.0 + 1e-3 * np.sin(t)) == np.float64
    assert storage_dtype(np.full(5, 0.1)) == np.float64  # a constant float32 cannot hold
    assert storage_dtype(np.full(5, 1.0)) == np.float32
    assert storage_dtype(np.full(5, np.nan)) == np.float32


def _flare_history():
    """Engaged 1-8 s (theta error 0.03 deg), then 'disengaged' with a 6 deg excursion."""
    th = approach_history(duration_s=12.0)
    t = th.t_s
    th.signals["vss/engaged"] = ((t > 1.0) & (t <= 8.0)).astype(float)
    th.signals["error/theta_deg"] = np.where(t <= 8.0, 0.03 * np.sin(t), 6.0)
    th.signals["pilot/stick_lb"] = 12.5 * th["pilot/stick_in"]
    th.signals["vss/k_theta"] = np.full_like(t, 3.0)
    return th


def test_layout_opens_on_the_engaged_run_one_unit_a_view():
    import rerun.blueprint as rrb

    from vsim.outputs.recording_layout import blueprint, engaged_window, unit_of, y_range

    th = _flare_history()
    t0, t1 = engaged_window(th)
    assert t0 == pytest.approx(th.t_s[np.argmax(th.t_s > 1.0)]) and t1 == pytest.approx(8.0)
    # the error view is scaled by the engaged 0.03 deg, not the 6 deg after the disengage
    lo, hi = y_range(th, ["error/theta_deg"], (t0, t1))
    assert -0.04 < lo < -0.029 and 0.029 < hi < 0.04
    made = []
    bp = blueprint(th, report=True, layout=made)
    assert isinstance(bp, rrb.Blueprint)
    views = made[0].made
    assert views, "time-series views made"
    for title, names in views:
        units = {unit_of(n, np.asarray(th[n])) for n in names}
        assert len(units) == 1, (title, names)
    titles = [title for title, _ in views]
    assert "pilot (in)" in titles and "pilot (lb)" in titles  # stick_in and stick_lb apart
    assert "VSS (on/off)" in titles  # the engage flag on an axis of its own
    assert not any("vss/k_theta" in names for _, names in views)  # a constant gain: not drawn


def test_every_signal_a_run_logs_is_in_a_view_of_one_quantity_kind_and_unit(tmp_path):
    """An ILS approach in turbulence: each signal that moves is drawn (the 3D view draws
    the world position and heading; the Fig. 11 errors are the gap between the model and
    host lines), each view one unit, the pilot's inceptors apart
    from its commands and the VSS's laws apart (the report's Control activity split)."""
    from vsim.outputs.recording_layout import FIG11, blueprint, unit_of, vss_part
    from vsim.outputs.run_folder import run_scenario_to_dir

    run_scenario_to_dir(SCENARIOS / "ils_standard.toml", tmp_path / "run",
                        {"duration_s": 4.0, "report": False, "recording": False})
    th = TimeHistory.load(tmp_path / "run")
    made = []
    blueprint(th, report=True, layout=made)
    lay = made[0]
    drawn = {n for _, names in lay.made for n in names}
    in_3d = {"world/north_ft", "world/east_ft", "world/h_ft", "world/psi_deg"}
    fig11_errors = {f"error/{q}" for _, q, _ in FIG11}  # its model and host lines show them
    assert {"gust/v_fps", "gust/p_deg_s", "gust/r_deg_s"} <= lay.have  # it flew in turbulence
    assert lay.have - in_3d - fig11_errors - drawn == set()
    assert {f"model/{q}" for _, q, _ in FIG11} <= drawn
    for title, names in lay.made:
        assert len({unit_of(n, np.asarray(th[n])) for n in names}) == 1, (title, names)
        pilot = [n for n in names if n.startswith("pilot/")]
        assert len({"_cmd" in n for n in pilot}) <= 1, (title, names)
        assert len({vss_part(n) for n in names if n.startswith("vss/")}) <= 1, (title, names)
    titles = [title for title, _ in lay.made]
    for title in ("VSS pitch law (deg)", "VSS lateral law (deg)", "pilot (deg)",
                  "pilot commands (deg)", "turbulence (ft/s)", "turbulence (deg/s)"):
        assert title in titles, titles



def test_the_recording_groups_the_vss_as_the_report_draws_it():
    """The Controls tab's VSS views are the report's Control activity panels, by the same
    names: each panel's signals one family (``VSS <family>``), and the signals no panel
    draws (the host's throttle, the thrust's pull) in the family their names say."""
    from vsim.core.labels import VSS_LAWS
    from vsim.outputs import report
    from vsim.outputs.recording_layout import vss_part

    for (family, unit, names), (label, drawn) in zip(VSS_LAWS, report._VSS_PANELS,
                                                     strict=True):
        assert label == f"{family}, {unit}" and drawn == names
        assert {vss_part(n) for n in names} == {f"VSS {family}"}, family
    assert vss_part("vss/host_throttle") == vss_part("vss/thrust_accel_fps2") == (
        "VSS throttle law")
    assert vss_part("vss/dlc_cmd_deg") == "VSS direct-lift law"
    assert vss_part("vss/elevator_cmd_deg") == "VSS pitch law"

def test_recording_states_its_viewer_and_has_the_report_tab(tmp_path):
    from vsim.analysis.metrics import make_row

    th = _flare_history()
    rows = [make_row("theta_error_max_deg", 0.03, "deg", bar_part60=1.5)]
    path = write_recording(th, tmp_path, rows=rows)
    verify(path)
    reader, ents = read_back(path)
    needed = column(ents["/__properties/vsim"], "viewer_needed")[0][0]
    assert needed.startswith(f"Rerun Viewer {'.'.join(rr.__version__.split('.')[:2])}.x")
    text = column(ents["/report"], "TextDocument:text")[0][0]
    assert "theta_error_max_deg" in text and "Rerun Viewer" in text


def test_bode_data_on_the_log_frequency_timeline(tmp_path):
    from vsim.outputs.recording import _send_bode

    w = np.array([0.1, 1.0, 10.0])
    res = {f: [0.5, -1.0, None] for f in (
        "host_gain_db", "model_gain_db", "host_phase_deg", "model_phase_deg",
        "mismatch_gain_db", "mismatch_phase_deg", "coherence")}
    res["w_rad_s"] = list(w)
    rec = rr.RecordingStream("vsim-test", send_properties=False)
    memory = rec.memory_recording()
    _send_bode(rec, {"quantities": {"theta_deg": res}})
    rec.flush(timeout_sec=30)
    (tmp_path / "bode.rrd").write_bytes(memory.drain_as_bytes())
    rec.disconnect()
    _, ents = read_back(tmp_path / "bode.rrd")
    assert column(ents["/freq/theta_deg"], "log10_w") == [-1000, 0, 1000]  # 1000 log10(w)
    gain = column(ents["/freq/theta_deg"], "freq:mismatch_gain_db")
    assert gain[:2] == [[0.5], [-1.0]] and math.isnan(gain[2][0])
    assert len(column(ents["/freq/muad"], "freq:gain_upper_db")) == 200


def test_a_written_recording_leaves_no_stream_behind(tmp_path):
    """A campaign worker writes hundreds: none may keep its stream (or its native buffers)."""
    import gc

    from vsim.core.memory import release_freed_memory

    def streams():
        gc.collect()
        return sum(isinstance(o, rr.RecordingStream) for o in gc.get_objects())

    before = streams()
    for i in range(3):
        write_recording(approach_history(duration_s=3.0), tmp_path / f"r{i}")
    assert streams() == before
    if sys.platform.startswith("linux"):
        import platform

        if platform.libc_ver()[0] == "glibc":
            assert release_freed_memory()  # glibc's arenas give the freed pages back


def _content(path):
    """Every entity's columns, values in order, without Rerun's row ids (time-based TUIDs,
    which make two writes of one run differ in bytes though not in what they hold)."""
    _, by_entity = read_back(path)
    out = {}
    for entity, batches in by_entity.items():
        cols = out.setdefault(entity, {})
        for b in batches:
            for name in b.schema.names:
                if name != "rerun.controls.RowId":
                    cols.setdefault(name, []).extend(b.column(name).to_pylist())
    return out


def test_a_recording_written_apart_holds_the_same_and_leaves_rerun_unloaded(tmp_path):
    """The child process of a campaign worker's run writes what the worker would have."""
    th = approach_history(duration_s=8.0)
    code = (
        "import pickle, sys\n"
        "from vsim.outputs.write import write_outputs\n"
        "th = pickle.load(open(sys.argv[1], 'rb'))\n"
        "write_outputs(th, sys.argv[2], report=False, recording_apart=True)\n"
        "assert 'rerun' not in sys.modules, 'the parent imported rerun'\n"
    )
    import pickle

    from vsim.outputs.write import write_outputs

    (tmp_path / "th.pkl").write_bytes(pickle.dumps(th))
    subprocess.run([sys.executable, "-c", code, str(tmp_path / "th.pkl"), str(tmp_path / "apart")],
                   check=True, cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)})
    write_outputs(th, tmp_path / "here", report=False)
    apart, here = (tmp_path / f / "recording.rrd" for f in ("apart", "here"))
    verify(apart)
    held = _content(apart)
    assert "/report" in held and "host:theta_deg" in held["/signals"]  # text, signals
    assert held == _content(here)


def test_a_recording_child_that_fails_says_so_naming_the_file(tmp_path, monkeypatch):
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "__name__", "vsim.outputs.no_such_module")
    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    child = recording_child.RecordingChild(approach_history(duration_s=2.0), tmp_path,
                                           metrics={}, rows=[], rate_hz=None)
    with pytest.raises(OSError, match=r"the recording's process failed \(exit 1\)"
                       r": .*No module named vsim\.outputs\.no_such_module") as err:
        child.wait()
    assert err.value.filename == str(tmp_path / "recording.rrd")
    child.stop()


def test_a_child_that_answers_an_error_is_ended_not_left_running(tmp_path, monkeypatch):
    """A write the child fails (its folder is a file: what a full disk answers too) is
    the parent's OSError, and the child, forgotten, has exited rather than left waiting
    on its input (a campaign worker would keep one per failed recording)."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("")
    child = recording_child.RecordingChild(approach_history(duration_s=2.0), not_a_folder,
                                           metrics={}, rows=[], rate_hz=None)
    proc = child._proc
    with pytest.raises(OSError, match=r"the recording's process failed \(exit 1\)"):
        child.wait()
    assert proc.proc.returncode is not None and proc.err.closed
    assert getattr(recording_child._threads, "process", None) is None


def test_a_run_whose_flight_the_child_failed_is_answered_once_its_verdicts_come(
        tmp_path, monkeypatch):
    """The child records a run's flight as it comes and reads its verdicts after, also
    when the flight's part failed (its folder is a file): the answer is that failure,
    and the next run goes to a new child and is recorded whole."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("")
    th = approach_history(duration_s=2.0)
    first = recording_child.RecordingChild(th, not_a_folder, rate_hz=None, verdicts_later=True)
    proc = first._proc
    first.send_verdicts({"theta_error_max_deg": 0.5}, [])
    with pytest.raises(OSError, match=r"the recording's process failed \(exit 1\): "
                       r"FileExistsError"):
        first.wait()
    second = recording_child.RecordingChild(th, tmp_path / "b", rate_hz=None,
                                            verdicts_later=True)
    assert second._proc is not proc
    second.send_verdicts({"theta_error_max_deg": 0.5}, [])
    verify(second.wait())
    recording_child.close()


def test_a_run_whose_verdicts_never_come_ends_its_child_not_a_hang(tmp_path, monkeypatch):
    """Waiting for a recording whose verdicts were not sent would wait for ever (the child
    for them, this process for its answer): it raises and ends the child. A child whose
    input ends between a run and its verdicts (its parent gone) exits."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    th = approach_history(duration_s=2.0)
    child = recording_child.RecordingChild(th, tmp_path / "a", rate_hz=None,
                                           verdicts_later=True)
    proc = child._proc.proc
    with pytest.raises(RuntimeError, match="send_verdicts"):
        child.wait()
    assert proc.poll() is not None and recording_child._threads.process is None
    orphan = recording_child.RecordingChild(th, tmp_path / "b", rate_hz=None,
                                            verdicts_later=True)._proc
    orphan.proc.stdin.close()
    assert orphan.proc.wait(timeout=60) == 0
    assert not (tmp_path / "b" / "recording.rrd").exists()
    orphan.discard()


def test_a_stop_before_the_verdicts_are_sent_ends_the_child(tmp_path, monkeypatch):
    """write_outputs sends its child the run before the metrics; a Ctrl-C landing after
    them and before the verdicts go (as _write_views is entered) ends the child, which
    would otherwise wait for them and read the next run in their place."""
    from vsim.outputs import recording_child, write

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())

    def stopped(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(write, "_write_views", stopped)
    with pytest.raises(KeyboardInterrupt):
        write.write_outputs(approach_history(duration_s=2.0), tmp_path / "a", report=False,
                            recording_apart=True)
    assert getattr(recording_child._threads, "process", None) is None


def test_verdicts_that_cannot_be_sent_end_the_child(tmp_path, monkeypatch):
    """The verdicts' grading (or pickling) failing after the run was sent ends the
    child: left, it would wait for them and read the next run in their place."""
    import vsim.analysis.hq
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())

    def unknown(meta):
        raise ValueError("no such configuration")

    monkeypatch.setattr(vsim.analysis.hq, "flown_configurations", unknown)
    with pytest.raises(ValueError, match="no such configuration"):
        recording_child.RecordingChild(approach_history(duration_s=2.0), tmp_path / "a",
                                       metrics={}, rows=[], rate_hz=None)
    assert getattr(recording_child._threads, "process", None) is None


def test_one_recording_child_writes_several_then_gives_way_to_a_new_one(tmp_path, monkeypatch):
    """Its start is shared by RECORDINGS_PER_CHILD runs; then it exits, its streams with it."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "RECORDINGS_PER_CHILD", 2)
    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    procs = []
    for i in range(3):
        child = recording_child.RecordingChild(approach_history(duration_s=2.0), tmp_path / str(i),
                                               metrics={}, rows=[], rate_hz=None)
        procs.append(child._proc.proc)
        verify(child.wait())
    assert procs[0] is procs[1] and procs[2] is not procs[0]
    assert procs[0].returncode == 0  # it exited once its two were written
    recording_child._threads.process.close()


def test_legends_name_the_line_not_the_column():
    """Legends read as words (the unit is in the view's title): model and host side by
    side, a surface's command and position, never ``surfaces elevator_cmd_deg``."""
    import rerun as rr
    import rerun.blueprint as rrb

    from vsim.outputs.recording_layout import Layout, legend_label

    assert legend_label("surfaces/elevator_cmd_deg") == "elevator command"
    assert legend_label("surfaces/elevator_deg") == "elevator position"
    assert legend_label("error/theta_deg") == "error theta"
    assert legend_label("pilot/stick_in") == "stick"
    assert legend_label("host/q_deg_s") == "host q"
    lay = Layout(_flare_history(), rrb, rr)
    assert [s.label for s in lay.series(["model/theta_deg", "host/theta_deg"])] == [
        "model", "host"]


def test_a_prestarted_child_is_used_by_the_next_recording_and_ended_by_close(tmp_path,
                                                                             monkeypatch):
    """vsim run starts the child before the flight; close() ends it, sent a recording or not."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    recording_child.prestart()
    early = recording_child._threads.process.proc
    child = recording_child.RecordingChild(approach_history(duration_s=2.0), tmp_path,
                                           metrics={}, rows=[], rate_hz=None)
    assert child._proc.proc is early  # the recording went to the child started before
    verify(child.wait())
    recording_child.close()
    assert early.returncode == 0 and recording_child._threads.process is None
    recording_child.prestart()  # a run that never sends one (a rejected input): ended at once
    unused = recording_child._threads.process.proc
    recording_child.close()
    assert unused.returncode is not None


def test_a_dead_child_is_replaced_by_one_started_as_it_was(tmp_path, monkeypatch):
    """vsim run's prestarted child (figures, one recording) dies before its recording (a
    Ctrl-C reached it, say): the one that writes it is started as it was, and the dead
    one's error file is closed. So too when it dies between the check and the send."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    recording_child.prestart(figures=True, one_recording=True)
    dead = recording_child._threads.process
    dead.proc.kill()
    dead.proc.wait()
    again = recording_child._process()
    assert again is not dead and dead.err.closed
    assert (again.figures, again.one_recording) == (True, True)
    assert recording_child.FIGURES_FLAG in again.proc.args

    real, failed = recording_child._Process.send, []

    def broken_once(self, message):
        if not failed:
            failed.append(self)
            raise BrokenPipeError(32, "Broken pipe")
        real(self, message)

    monkeypatch.setattr(recording_child._Process, "send", broken_once)
    child = recording_child.RecordingChild(approach_history(duration_s=2.0), tmp_path,
                                           metrics={}, rows=[], rate_hz=None)
    assert failed == [again] and again.err.closed and again.proc.poll() is not None
    assert (child._proc.figures, child._proc.one_recording) == (True, True)
    verify(child.wait())
    recording_child.close()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_only_a_one_recording_child_keeps_the_pages_the_sdk_frees(monkeypatch):
    """vsim run's child writes one recording and exits: mimalloc's purge off in it (its
    pages were faulted in again as the SDK reused them). A child that writes recording
    after recording (a campaign's, a notebook's) purges them at once; a user's own
    setting goes to both."""
    from vsim.core.memory import MIMALLOC_PURGE_ENV
    from vsim.outputs import recording_child

    def child_purge(**kw) -> str | None:
        monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
        recording_child.prestart(figures=False, **kw)
        pid = recording_child._threads.process.proc.pid
        for _ in range(500):  # until the child has exec'd (before, the environ is ours)
            if b"recording_child" in open(f"/proc/{pid}/cmdline", "rb").read():
                break
            time.sleep(0.01)
        env = dict(v.split(b"=", 1) for v in
                   open(f"/proc/{pid}/environ", "rb").read().split(b"\0") if b"=" in v)
        recording_child.close()
        value = env.get(MIMALLOC_PURGE_ENV.encode())
        return None if value is None else value.decode()

    from vsim.core import memory

    monkeypatch.delenv(MIMALLOC_PURGE_ENV, raising=False)
    monkeypatch.setattr(memory, "_set_here", [])
    assert child_purge(one_recording=True) == "-1"
    assert child_purge() is None  # its warm-up sets 0 before rerun loads
    memory.purge_native_heap_promptly()  # a recording written here first (a notebook's)
    assert child_purge(one_recording=True) == "-1" and child_purge() == "0"
    monkeypatch.setenv(MIMALLOC_PURGE_ENV, "25")
    assert child_purge(one_recording=True) == child_purge() == "25"
    monkeypatch.setattr(memory, "_set_here", [])  # a process the user started with 0
    monkeypatch.setenv(MIMALLOC_PURGE_ENV, "0")
    assert child_purge(one_recording=True) == "0"


def test_vsim_run_prestarts_a_child_for_its_one_recording(tmp_path, monkeypatch):
    """The command's child is told it writes one recording (and is ended after it)."""
    from vsim.cli.main import main
    from vsim.outputs import recording_child

    asked = []
    monkeypatch.setattr(recording_child, "prestart", lambda **kw: asked.append(kw))
    assert main(["run", str(SCENARIOS / "ils_standard.toml"), "--out", str(tmp_path / "r"),
                 "--duration", "1"]) == 0
    assert asked[0] == {"one_recording": True}  # first; the run folder asks again: a no-op
    assert (tmp_path / "r" / "recording.rrd").stat().st_size > 0


def test_a_message_to_the_recording_child_carries_its_columns_out_of_band():
    """The recording's child gets a run's columns beside the pickle, each written from
    its own memory and read into a buffer of its own (the pickle holds none of their
    bytes; a strided column, in band): the same values and types on arrival; a message cut
    off midway (the parent gone) reads as the input's end, not as an error."""
    import io

    from vsim.outputs.recording_child import Message, read_message

    n = 100_000
    columns = {"f32": np.linspace(0.0, 1.0, n, dtype=np.float32),
               "i8": (np.arange(n) % 3).astype(np.int8),
               "f64": np.sin(np.arange(n, dtype=float)),
               "strided": np.arange(2.0 * n)[::2]}
    message = Message({"columns": columns, "name": "run"})
    assert len(message.buffers) == 3  # the contiguous ones; a strided one goes in band
    assert len(message.data) < 4096 + columns["strided"].nbytes
    wire = io.BytesIO()
    message.write_to(wire)
    wire.seek(0)
    got = read_message(wire)
    assert got["name"] == "run" and read_message(wire) is None
    for key, value in columns.items():
        assert got["columns"][key].dtype == value.dtype
        assert got["columns"][key].tobytes() == value.tobytes()
    for cut in (5, 20, len(wire.getvalue()) - 1):
        assert read_message(io.BytesIO(wire.getvalue()[:cut])) is None


def test_a_stop_midway_through_sending_a_run_ends_the_child(tmp_path, monkeypatch):
    """Ctrl-C while a run is being written to the child (a notebook's; the child still
    importing, the pipe full) leaves part of a message in its input: the child is ended
    then, and the thread's next recording goes to a new one, not read as the rest of the
    cut message (its columns' bytes are not checked: a recording of the stopped run, in
    its folder, with the next run's bytes, answered as the next run's)."""
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())

    class Cut:  # the pipe, written until a Ctrl-C arrives midway through the columns
        def __init__(self, stream, after: int) -> None:
            self.stream, self.left = stream, after

        def write(self, data) -> int:
            data = memoryview(data).cast("B")
            if len(data) >= self.left:
                self.stream.write(data[:self.left])
                self.stream.flush()
                raise KeyboardInterrupt
            self.left -= len(data)
            return self.stream.write(data)

        def flush(self) -> None:
            self.stream.flush()

    send = recording_child._Process.send
    monkeypatch.setattr(recording_child._Process, "send",
                        lambda self, message: message.write_to(Cut(self.proc.stdin, 60_000)))
    before = set(os.listdir(tempfile.gettempdir()))
    with pytest.raises(KeyboardInterrupt):
        recording_child.RecordingChild(approach_history(duration_s=20.0), tmp_path / "a",
                                       metrics={}, rows=[], rate_hz=None, figures_case=None)
    assert getattr(recording_child._threads, "process", None) is None  # ended, forgotten
    assert not {n for n in set(os.listdir(tempfile.gettempdir())) - before
                if n.startswith("vsim-figures-")}  # its figures' claims folder gone too
    monkeypatch.setattr(recording_child._Process, "send", send)
    child = recording_child.RecordingChild(approach_history(duration_s=20.0), tmp_path / "b",
                                           metrics={}, rows=[], rate_hz=None)
    verify(child.wait())
    assert not (tmp_path / "a").exists()
    recording_child.close()


def test_vsim_run_ends_its_one_recording_child_whatever_stops_it_after_its_start(
        tmp_path, monkeypatch):
    """A stop between the child's start and the run (the run's imports: a Ctrl-C in a
    notebook, which then runs on) ends the child: else the notebook's next recordings
    went to it, its freed pages never handed back (MIMALLOC_PURGE_DELAY=-1)."""
    from vsim.cli.main import main
    from vsim.outputs import recording_child

    monkeypatch.setattr(recording_child, "_threads", __import__("threading").local())
    monkeypatch.setitem(sys.modules, "vsim.outputs.run_folder", None)  # its import fails
    try:
        with pytest.raises(ImportError):
            main(["run", str(SCENARIOS / "ils_standard.toml"), "--out", str(tmp_path / "r")])
        assert getattr(recording_child._threads, "process", None) is None
    finally:
        recording_child.close()
