"""Honest verdicts (issues 20, 22): NaN, a short window or a stopped run is never a pass."""

import json
import math

import numpy as np
import pytest
from conftest import ROOT

import vsim.analysis.metrics as vm
from vsim.cli.main import main
from vsim.core.history import Event, TimeHistory
from vsim.outputs.write import write_outputs

DT_S = 1.0 / 120.0
LONG_Q = ("theta_deg", "q_deg_s", "alpha_deg", "gamma_deg", "h_dot_fps", "n_z_g", "vt_fps")


def run_history(duration_s=40.0, engaged_from_s=0.0, engaged_to_s=None, events=(),
                complete=True, failure=None, meta=None):
    """A run's history: host = model less a small pitch mismatch (0.04 deg), engaged as asked.

    Samples 0 .. duration_s inclusive, as the runner logs them; ``meta`` as the runner's
    (``duration_s``, ``engage_s`` 0, a step input).
    """
    t = np.arange(int(round(duration_s / DT_S)) + 1) * DT_S
    theta = 2.0 * (1.0 - np.exp(-0.5 * t))
    s = {}
    for i, q in enumerate(LONG_Q):
        s[f"model/{q}"] = (0.1 + 0.05 * i) * theta
        s[f"host/{q}"] = s[f"model/{q}"] - (0.04 * np.sin(1.3 * t) if q == "theta_deg" else 0.0)
        s[f"error/{q}"] = s[f"model/{q}"] - s[f"host/{q}"]
    end = math.inf if engaged_to_s is None else engaged_to_s
    s["vss/engaged"] = ((t >= engaged_from_s - 1e-9) & (t < end - 1e-9)).astype(float)
    base = {"duration_s": duration_s, "engage_s": 0.0, "input_kind": "step",
            "input_end_s": 1.0, "long": "BASE", "scenario": "scenarios/long_step_case5.toml"}
    base.update(meta or {})
    evs = [Event(engaged_from_s, "engage", "VSS engaged"), *events]
    return TimeHistory(t, s, evs, base, complete, failure)


def nan_history():
    th = run_history(10.0)
    for name in th.names:
        if name != "vss/engaged":
            th.signals[name] = np.full(len(th), np.nan)
    return th


def rows_of(tmp_path):
    doc = json.loads((tmp_path / "metrics.json").read_text())
    return {r["metric"]: r for r in doc["verdicts"]}, doc["metrics"]


# ---------------------------------------------------------------- 1. NaN is no pass


def test_a_history_of_nan_is_not_judged_and_counted(tmp_path):
    flat = write_outputs(nan_history(), tmp_path, recording=False, report=False)
    rows, metrics = rows_of(tmp_path)
    barred = [r for r in rows.values() if r["bar_cal"] is not None or r["bar_part60"] is not None]
    assert barred and all(r["status"] == "not judged" and r["passed"] is None for r in barred)
    assert all(r["reason"].startswith("NaN") for r in barred)
    assert flat["verdicts_failed"] == 0 and flat["verdicts_unjudged"] == len(barred)
    assert metrics["verdicts_unjudged"] == len(barred)
    assert vm.all_passed(list(rows.values())) is None  # no pass
    # a row without a bar is information only: "no bar", not "not judged"
    assert rows["theta_error_rms_deg"]["status"] == "no bar"


def test_vsim_report_does_not_call_a_nan_run_a_pass(tmp_path, capsys):
    nan_history().save(tmp_path)
    assert main(["report", str(tmp_path), "--no-recording"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "0 verdict(s) failed" not in last
    assert "verdicts: 0 met, 0 not met, " in last and "not judged: theta_error_max_deg" in last
    assert "(NaN" in last
    html = (tmp_path / "report.html").read_text()
    assert "every bar met" not in html and "not judged" in html


def test_an_edited_meta_row_with_a_bar_and_no_value_is_not_judged(tmp_path):
    th = run_history(10.0, meta={"verdicts": [
        {"metric": "gs_dev_max_dots", "value": None, "unit": "dots", "bar_cal": 1.0,
         "bar_part60": None, "passed": None}]})
    flat = write_outputs(th, tmp_path, recording=False, report=False)
    rows, _ = rows_of(tmp_path)
    assert rows["gs_dev_max_dots"]["status"] == "not judged"
    assert flat["verdicts_unjudged"] == 1 and flat["verdicts_failed"] == 0


def test_a_good_run_is_met_and_says_so(tmp_path):
    flat = write_outputs(run_history(), tmp_path, recording=False, report=True)
    rows, _ = rows_of(tmp_path)
    theta = rows["theta_error_max_deg"]
    assert theta["status"] == "met" and theta["passed"] is True and theta["reason"] == ""
    assert theta["window"]["judged_s"] == pytest.approx(40.0)
    assert theta["window"]["asked_s"] == pytest.approx(40.0)
    assert flat["verdicts_unjudged"] == 0
    assert "every bar met" in (tmp_path / "report.html").read_text()


# ---------------------------------------------------------------- 2. a short window is no pass


def test_engaging_at_39_5_s_of_40_s_judges_nothing(tmp_path):
    th = run_history(40.0, engaged_from_s=39.5)
    flat = write_outputs(th, tmp_path, recording=False, report=True)
    rows, _ = rows_of(tmp_path)
    theta = rows["theta_error_max_deg"]
    assert theta["status"] == "not judged" and theta["passed"] is None
    assert theta["reason"] == "judged 0.5 s of 40 s asked"
    assert theta["window"]["t0_s"] == pytest.approx(39.5)
    assert theta["window"]["judged_s"] == pytest.approx(0.5)
    assert flat["verdicts_unjudged"] >= 1
    assert "every bar met" not in (tmp_path / "report.html").read_text()


def test_a_safety_trip_before_the_end_is_not_judged(tmp_path):
    trip = Event(13.8, "disengage", "safety pilot: pitch attitude error 5.1 deg > 5 deg")
    th = run_history(40.0, engaged_to_s=13.8, events=[trip])
    write_outputs(th, tmp_path, recording=False, report=True)
    rows, _ = rows_of(tmp_path)
    theta = rows["theta_error_max_deg"]
    assert theta["status"] == "not judged"
    assert "safety pilot disengaged at 13.8 s" in theta["reason"]
    assert "Verdict: every bar met" not in (tmp_path / "report.html").read_text()


def test_a_late_trip_inside_95_percent_is_still_not_judged():
    trip = Event(39.0, "disengage", "safety pilot: bank 61 deg > 60 deg")
    th = run_history(40.0, engaged_to_s=39.0, events=[trip])
    m = vm.following_metrics(th)
    row = vm.verdicts(m, "step", window=vm.verdict_window(th, m))[0]
    assert row["status"] == "not judged" and "safety pilot" in row["reason"]


def test_the_tasks_planned_disengage_at_the_flare_ends_the_asked_span():
    """An ILS pass hands over at the flare by plan: what was flown to it is judged."""
    flare = [Event(30.0, "disengage_request", "safety pilot takes the airplane"),
             Event(30.0, "disengage", "safety pilot takes over at the flare (task)")]
    th = run_history(35.0, engaged_to_s=30.0, events=flare, meta={"duration_s": 420.0})
    m = vm.following_metrics(th)
    w = vm.verdict_window(th, m)
    assert w.asked_t1_s == pytest.approx(30.0) and w.shortfall() == ""
    assert vm.verdicts(m, "step", window=w)[0]["status"] == "met"


def test_a_stopped_run_is_never_met(tmp_path):
    th = run_history(40.0, complete=False, failure="stopped at t = 39.9 s: host state not finite")
    flat = write_outputs(th, tmp_path, recording=False, report=False)
    rows, _ = rows_of(tmp_path)
    assert all(r["status"] in ("not judged", "not met", "no bar") for r in rows.values())
    assert "run incomplete" in rows["theta_error_max_deg"]["reason"]
    assert flat["verdicts_unjudged"] >= 1


def test_the_verdict_line_names_the_reasons():
    th = run_history(40.0, engaged_from_s=39.5)
    m = vm.following_metrics(th)
    line = vm.verdict_line(vm.verdicts(m, "step", window=vm.verdict_window(th, m)))
    assert line.startswith("verdicts: 0 met, 0 not met, ")
    assert "not judged: theta_error_max_deg" in line and "(judged 0.5 s of 40 s asked)" in line


# ---------------------------------------------------- 3. a diverging model stops the run



@pytest.fixture
def diverging_model(monkeypatch):
    """The analog computer's transition matrix 1 % too large a host step: the model diverges."""
    from vsim.sim import runner

    built = runner.AnalogComputer.__init__

    def init(self, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        built(self, *args, **kwargs)
        self.Phi = self.Phi * 1.01

    monkeypatch.setattr(runner.AnalogComputer, "__init__", init)


@pytest.fixture(scope="module")
def diverged_run(tmp_path_factory):
    """``vsim run`` of the step on a diverging model (:func:`diverging_model`), once a
    module: its exit code, what it printed on stdout and its run folder (read, never
    written)."""
    import contextlib
    import io

    from vsim.sim import runner

    built = runner.AnalogComputer.__init__

    def init(self, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        built(self, *args, **kwargs)
        self.Phi = self.Phi * 1.01

    out = tmp_path_factory.mktemp("diverged") / "run"
    printed = io.StringIO()
    with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(printed):
        mp.setattr(runner.AnalogComputer, "__init__", init)
        rc = main(["run", str(ROOT / "scenarios" / "long_step_case5.toml"), "--out",
                   str(out), "--aircraft", "linear", "--duration", "40"])
    return rc, printed.getvalue(), out


def test_a_diverging_model_ends_the_run_incomplete_exit_1(diverged_run):
    rc, printed, out = diverged_run
    assert rc == 1
    assert "INCOMPLETE" in printed
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["complete"] is False and doc["metrics"]["complete"] is False
    assert "model " in doc["failure"] and doc["stopped_at_s"] < 40.0
    th = TimeHistory.load(out)
    # no logged row holds the diverged model: every kept row is a flight
    assert np.all(np.abs(th["model/theta_deg"]) <= 180.0)
    assert any(e.kind == "failure" for e in th.events)


@pytest.mark.slow  # an ILS flight, 3.4 s; the step run's divergence above is the fast one
def test_a_diverging_model_stops_the_ils_run(diverging_model):
    """The ILS task's run on a diverging model: stopped at the fault, no row after it."""
    import dataclasses

    from vsim.sim.runner import run
    from vsim.sim.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", aircraft="linear",
                       duration_s=10.0)
    sc = dataclasses.replace(sc, wind=dataclasses.replace(sc.wind, turbulence="none"))
    th = run(sc)
    assert not th.complete and "model " in th.failure and th.t_s[-1] < 10.0
    assert th.events[-1].kind == "failure"
    theta_m = np.asarray(th["model/theta_deg"])
    assert np.all(np.isfinite(theta_m)) and np.all(np.abs(theta_m) <= 180.0)


def test_model_state_fault_names_each_way_a_model_goes_wrong():
    from vsim.sim.frame import MODEL_STATE_LIMIT, model_state_fault

    assert model_state_fault(1.0, 10.0, 0.1) == ""
    assert model_state_fault(2.5, math.inf, 0.1) == "model state not finite at t = 2.500 s"
    assert model_state_fault(2.5, 1.0, math.nan) == "model state not finite at t = 2.500 s"
    assert "diverged" in model_state_fault(3.0, 2 * MODEL_STATE_LIMIT, 0.1)
    assert "beyond +/-180 deg" in model_state_fault(3.0, 1.0, -3.2)


# ---------------------------------------------------- 4. flown into the ground is no complete run


class SinkingHost:
    """A host whose height above ground reads ``h_agl_ft`` after its first ``after`` reads."""

    def __init__(self, host, after: int, h_agl_ft: float) -> None:  # noqa: ANN001
        self._host, self._left, self._h = host, after, h_agl_ft

    def __getattr__(self, name: str):  # noqa: ANN204
        return getattr(self._host, name)

    def read(self) -> np.ndarray:
        from vsim.core.flight import MEASUREMENTS

        m = self._host.read()
        self._left -= 1
        if self._left < 0:
            m = m.copy()
            m[MEASUREMENTS.index("h_agl_ft")] = self._h
        return m


def _flown(sc, after, h_agl_ft):  # noqa: ANN001, ANN202
    import dataclasses

    from vsim.sim.runner import prepare, run

    st = prepare(sc)
    st = dataclasses.replace(st, host=SinkingHost(st.host, after, h_agl_ft))
    return run(sc, setup=st)


def test_a_scripted_run_into_the_ground_ends_incomplete_with_an_event():
    from vsim.sim.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "long_step_case5.toml", aircraft="linear",
                       duration_s=5.0)
    th = _flown(sc, 300, -0.5)
    assert not th.complete and "ground contact" in th.failure
    assert [e.kind for e in th.events if e.kind == "ground_contact"] == ["ground_contact"]
    assert len(th) == 300 and th.t_s[-1] < 5.0


@pytest.mark.slow  # an ILS flight, 3.7 s; the scripted run into the ground is the fast one
def test_an_ils_run_into_the_ground_ends_incomplete_with_an_event():
    """The ILS task's run: the same check, the same stop and event as a scripted run's."""
    import dataclasses

    from vsim.sim.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "ils_wing_down.toml", aircraft="linear",
                       duration_s=5.0)
    sc = dataclasses.replace(sc, wind=dataclasses.replace(sc.wind, turbulence="none"))
    th = _flown(sc, 60, -1.0)
    assert not th.complete and "ground contact" in th.failure and th.t_s[-1] < 5.0
    assert len(th) == 60
    assert [e.kind for e in th.events if e.kind == "ground_contact"] == ["ground_contact"]


# ---------------------------------------------------- 5. a stored verdict is judged again


RECURSION = "stopped at t = 0.00 s: RecursionError: maximum recursion depth exceeded"


def _stored_rows():
    """Rows as an edited history or metrics.json may hold them: each claims a pass."""
    claim = {"passed": True, "passed_cal": True, "passed_part60": True, "status": "met",
             "reason": "", "unit": "deg"}
    return [
        {**claim, "metric": "far_max_deg", "value": 99.0, "bar_cal": 1.0, "bar_part60": None},
        {**claim, "metric": "nan_max_deg", "value": math.nan, "bar_cal": None,
         "bar_part60": 1.0},
        {**claim, "metric": "none_max_deg", "value": None, "bar_cal": 1.0, "bar_part60": None},
        {**claim, "metric": "info_deg", "value": math.nan, "bar_cal": None, "bar_part60": None},
    ]


def test_meta_rows_claiming_a_pass_are_judged_from_value_and_bar(tmp_path, capsys):
    """The review's history: value 99 against a bar of 1, and NaN, each saved as a pass."""
    th = run_history(10.0, meta={"verdicts": _stored_rows()})
    flat = write_outputs(th, tmp_path, recording=False, report=True)
    rows, _ = rows_of(tmp_path)
    far = rows["far_max_deg"]
    assert (far["status"], far["passed"], far["passed_cal"]) == ("not met", False, False)
    for name in ("nan_max_deg", "none_max_deg"):
        assert rows[name]["status"] == "not judged" and rows[name]["passed"] is None
        assert rows[name]["passed_cal"] is None and rows[name]["passed_part60"] is None
        assert rows[name]["reason"] == vm.NAN_REASON
    assert rows["info_deg"]["status"] == "no bar" and rows["info_deg"]["passed"] is None
    assert flat["verdicts_failed"] == 1 and flat["verdicts_unjudged"] == 2
    html = (tmp_path / "report.html").read_text()
    assert "every bar met" not in html and "one or more bars not met" in html
    th.save(tmp_path / "saved")
    assert main(["report", str(tmp_path / "saved"), "--no-recording"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "; not met: far_max_deg 99 deg (CAL bar 1 deg); " in last
    assert last.endswith("; not judged: nan_max_deg, none_max_deg (NaN: no finite value)")


def test_extra_rows_claiming_a_pass_are_judged_too(tmp_path):
    write_outputs(run_history(10.0), tmp_path, extra_rows=_stored_rows(), recording=False,
                  report=False)
    rows, _ = rows_of(tmp_path)
    assert rows["far_max_deg"]["status"] == "not met"
    assert rows["nan_max_deg"]["status"] == "not judged"


def test_an_edited_metrics_json_is_judged_again_when_read(tmp_path):
    """vsim run and vsim report print their line from metrics.json: not from its claims."""
    (tmp_path / "metrics.json").write_text(json.dumps(
        {"complete": True, "verdicts": _stored_rows()}, allow_nan=True))
    assert [r["status"] for r in vm.read_verdict_rows(tmp_path)] == [
        "not met", "not judged", "not judged", "no bar"]
    line = vm.verdict_line(_stored_rows())
    assert line == ("verdicts: 0 met, 1 not met, 2 not judged; not met: far_max_deg 99 deg "
                    "(CAL bar 1 deg); not judged: nan_max_deg, none_max_deg (NaN: no finite value)")
    assert vm.all_passed(_stored_rows()) is False


def test_a_stored_not_judged_inside_a_long_enough_window_is_judged_again():
    """The stored status is never read: nor one withholding a pass it cannot justify."""
    th = run_history(40.0)
    m = vm.following_metrics(th)
    row = vm.verdicts(m, "step", window=vm.verdict_window(th, m))[0]
    assert row["status"] == "met"
    edited = {**row, "status": "not judged", "passed": None, "reason": "NaN: no finite value"}
    assert vm.judge_row(edited)["status"] == "met"
    # a short window is judged from the row's own window, cut included
    trip = Event(13.8, "disengage", "safety pilot: pitch attitude error 5.1 deg > 5 deg")
    short = run_history(40.0, engaged_to_s=13.8, events=[trip])
    m = vm.following_metrics(short)
    row = vm.verdicts(m, "step", window=vm.verdict_window(short, m))[0]
    claimed = {**row, "status": "met", "passed": True, "reason": ""}
    judged = vm.judge_row(claimed)
    assert judged["status"] == "not judged" and "safety pilot disengaged" in judged["reason"]



def test_a_stopped_runs_metrics_json_claiming_a_pass_is_read_as_not_judged(tmp_path):
    """The line vsim run and vsim report print: from metrics.json's complete and failure."""
    inside = {**_stored_rows()[0], "value": 0.5}  # inside its bar, saved as met
    (tmp_path / "metrics.json").write_text(json.dumps(
        {"complete": False, "failure": RECURSION, "verdicts": [inside]}))
    (row,) = vm.read_verdict_rows(tmp_path)
    assert row["status"] == "not judged" and row["reason"] == f"run incomplete ({RECURSION})"
    assert vm.verdict_line(vm.read_verdict_rows(tmp_path)) == (
        f"verdicts: 0 met, 0 not met, 1 not judged; not judged: far_max_deg (run incomplete "
        f"({RECURSION}))")

# ------------------------------------------- 6. a not-judged reason names its first cause


def test_a_stopped_run_of_nan_names_the_stop_not_the_nan(tmp_path, capsys):
    """The review's RecursionError run printed "not judged: 5 (NaN: no finite value)"."""
    th = nan_history()
    th = TimeHistory(th.t_s, th.signals, th.events, th.meta, False, RECURSION)
    write_outputs(th, tmp_path, recording=False, report=False)
    rows, _ = rows_of(tmp_path)
    barred = [r for r in rows.values() if r["status"] != "no bar"]
    assert barred and {r["reason"] for r in barred} == {f"run incomplete ({RECURSION})"}
    th.save(tmp_path / "saved")
    assert main(["report", str(tmp_path / "saved"), "--no-recording"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert f"{len(barred)} not judged; not judged: " in last
    assert last.endswith(f"{barred[-1]['metric']} (run incomplete ({RECURSION}))")


def test_a_short_window_is_named_before_a_nan_value():
    th = run_history(40.0, engaged_from_s=39.5)
    for name in th.names:
        if name.startswith(("model/", "host/", "error/")):
            th.signals[name] = np.full(len(th), np.nan)
    m = vm.following_metrics(th)
    rows = vm.verdicts(m, "step", window=vm.verdict_window(th, m))
    barred = [r for r in rows if r["status"] != "no bar"]
    assert barred and {r["reason"] for r in barred} == {"judged 0.5 s of 40 s asked"}


def test_the_verdict_line_counts_each_reason_when_there_are_several():
    th = run_history(40.0, engaged_from_s=39.5)
    m = vm.following_metrics(th)
    short = [r for r in vm.verdicts(m, "step", window=vm.verdict_window(th, m))
             if r["status"] == "not judged"]
    nan = [vm.make_row("gs_dev_max_dots", math.nan, "dots", 1.0)]
    line = vm.verdict_line(short + nan + nan)
    names = ", ".join(r["metric"] for r in short)
    assert line == (f"verdicts: 0 met, 0 not met, {len(short) + 2} not judged; not judged: "
                    f"{names} (judged 0.5 s of 40 s asked); gs_dev_max_dots, gs_dev_max_dots "
                    "(NaN: no finite value)")


def test_vsim_run_prints_the_stop_as_the_reason(diverged_run):
    rc, printed, out = diverged_run
    assert rc == 1
    doc = json.loads((out / "metrics.json").read_text())
    line = next(s for s in printed.splitlines() if "verdicts: " in s)
    assert f"(run incomplete ({doc['failure']}))" in line


# ------------------------------- 7. every output shows the one verdict, not a stored passed


def test_the_report_table_judges_each_row_again():
    from vsim.outputs.report import verdict_table_html

    html = verdict_table_html(_stored_rows())
    far, nan, none, info = html.split("<tr>")[2:]
    assert '<td class="pass">' not in far and far.count('<td class="fail">FAIL</td>') == 2
    for row in (nan, none):
        assert '<td class="pass">' not in row and "not judged: NaN: no finite value" in row
    assert '<td class="pass">' not in info


def test_the_recording_document_judges_each_row_again():
    from vsim.outputs.recording import _rows_markdown

    th = run_history(1.0)
    text = _rows_markdown(th, _stored_rows())
    lines = {ln.split(" | ")[0].lstrip("| "): ln for ln in text.splitlines() if " | " in ln}
    assert lines["far_max_deg"].endswith("| not met |")
    assert lines["nan_max_deg"].endswith("| not judged: NaN: no finite value |")
    assert lines["info_deg"].endswith("| no bar |")


def _compared_doc(rows, complete=True, failure=None):
    return {"complete": complete, "failure": failure, "verdicts": rows,
            "metrics": {"complete": complete}, "meta": {}}


def test_compare_judges_each_run_again():
    from vsim.analysis.compare import compare_runs

    stored = _stored_rows()
    inside = {**stored[0], "metric": "in_max_deg", "value": 0.5}
    a = _compared_doc([*stored, inside])
    b = _compared_doc([*stored, inside], complete=False, failure=RECURSION)
    v = {r["metric"]: r for r in compare_runs(a, b)["verdicts"]}
    assert (v["far_max_deg"]["a_verdict"], v["far_max_deg"]["b_verdict"]) == ("fail", "fail")
    # a NaN row on both sides is listed, not dropped as if it had no bar
    assert (v["nan_max_deg"]["a_verdict"], v["nan_max_deg"]["b_verdict"]) == (
        "not judged", "not judged")
    # inside its bar: a pass in the complete run, none in the stopped one
    assert (v["in_max_deg"]["a_verdict"], v["in_max_deg"]["b_verdict"]) == (
        "pass", "not judged")
    assert v["in_max_deg"]["changed"] and "info_deg" not in v


# ------------------- 8. the verdicts say which part of the run they judged (issue 22)


def _tripped(after_err_deg=1.29, trip_s=13.8):
    """The issue's run: the safety pilot let go at 13.8 s; the pitch error grew after it."""
    trip = Event(trip_s, "disengage", "safety pilot: bank 45.2 deg > 45 deg")
    th = run_history(40.0, engaged_to_s=trip_s, events=[trip])
    after = th.t_s >= trip_s
    ramp_deg = after_err_deg * np.clip((th.t_s - trip_s) / 10.0, 0.0, 1.0)
    th.signals["host/theta_deg"] = np.where(after, th["model/theta_deg"] - ramp_deg,
                                            th["host/theta_deg"])
    th.signals["error/theta_deg"] = th["model/theta_deg"] - th["host/theta_deg"]
    return th


def test_a_tripped_run_says_what_was_judged_and_what_came_after(tmp_path):
    flat = write_outputs(_tripped(), tmp_path, recording=False, report=True)
    rows, metrics = rows_of(tmp_path)
    doc = json.loads((tmp_path / "metrics.json").read_text())
    # the error after the trip is reported, beside the verdict, and not judged
    assert metrics["after_disengage/theta_error_max_deg"] == pytest.approx(1.29, abs=1e-9)
    theta = rows["theta_error_max_deg"]
    assert theta["value"] < 0.05 and theta["status"] == "not judged"
    assert theta["value_after_disengage"] == pytest.approx(1.29)
    assert theta["window"]["t1_s"] < 13.8 and theta["window"]["asked_t1_s"] == 40.0
    assert flat["judged_partly"] is True and doc["judged"]["partly"] is True
    headline = doc["judged"]["headline"]
    assert headline.startswith("partly judged: 0-13.8 s of 0-40 s; safety pilot disengaged "
                               "at 13.8 s (bank 45.2 deg > 45 deg)")
    assert "after it the host flew on its own: theta error up to 1.29 deg (not judged)" in headline
    html = (tmp_path / "report.html").read_text()
    banner = html.split("id='overall'>", 1)[1].split("</div>", 1)[0]
    assert banner.startswith("Verdict: partly judged: 0-13.8 s of 0-40 s")
    # every barred row inside its bar: theta, q, alpha, n_z, V (Part 60's bars) and gamma,
    # h-dot (vsim's, derived from Part 60 2.e.1); none is set aside by design on a span cut
    # short (vsim.analysis.metrics._judged_by_design)
    assert ("; of 7 bars: 0 met, 0 not met, 7 not judged as the run was cut short, though "
            "inside their bar over 0-13.8 s (theta, q, alpha, gamma, h-dot, n_z, airspeed)."
            in banner)
    assert "every bar met" not in html and "after the disengage: 1.29 deg (not judged)" in html


def test_a_tripped_runs_headline_gives_one_tally_that_adds_up():
    """The review's six_dof BASE/T run, tripped at 39.3 s: "2 met, 1 not met, 8 not
    judged; inside their bar over the span judged: 10 of 11" read as two verdicts, and
    the cause was said twice. Now: one tally of the 11 bars, each group named."""
    cut = "safety pilot disengaged at 39.3 s (direct-lift flap at its travel)"
    w = vm.VerdictWindow(0.0, 39.2, 39.27, 0.0, 340.7, cut)
    rows = [vm.make_row("theta_error_max_deg", 0.21, "deg", None, 1.5, window=w),
            vm.make_row("q_error_max_deg_s", 0.62, "deg/s", None, 2.0, window=w),
            vm.make_row("h_dot_error_max_fps", 1.2, "ft/s", None, 5.39, window=w),
            vm.make_row("n_z_error_max_g", 0.119, "g", None, 0.1, window=w),
            vm.make_row("beta_error_max_deg", 0.24, "deg", window=w),  # no bar: no verdict
            vm.make_row("gs_dev_max_dots", 0.63, "dots", 1.0),
            vm.make_row("loc_dev_max_dots", 0.13, "dots", 1.0),
            vm.make_row("vt_error_max_fps", math.nan, "ft/s", None, 5.06, window=w)]
    head = vm.verdict_headline(rows, {})
    assert head.startswith("partly judged: 0-39.2 s of 0-340.7 s; " + cut + "; of 7 bars: ")
    assert head.count(cut) == 1  # the cause once, not again in each group's reason
    assert "2 met (gs_dev_max_dots, loc_dev_max_dots)" in head
    assert "1 not met (n_z_error_max_g 0.119 g, outside the Part 60 bar 0.1 g)" in head
    assert ("3 not judged as the run was cut short, though inside their bar over 0-39.2 s "
            "(theta, q, h-dot)") in head
    assert "1 not judged: vt_error_max_fps (" in head  # no value: a reason of its own
    assert "of the span judged" not in head and " of 11" not in head
    tally = [int(g.split()[0]) for g in head.split("of 7 bars: ")[1].split("), ")]
    assert sum(tally) == 7 == sum(r["status"] != "no bar" for r in map(vm.judge_row, rows))


def test_a_late_engage_is_partly_judged_in_the_report_line(tmp_path, capsys):
    th = run_history(40.0, engaged_from_s=39.5, meta={"engage_s": 39.5})
    th.save(tmp_path)
    assert main(["report", str(tmp_path), "--no-recording"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("run complete, partly judged: 39.5-40 s; the test input was over "
                           "at 1 s, before the engage; verdicts: 0 met, 0 not met, ")
    assert "(judged 0.5 s: the test input was over at 1 s, before the engage)" in last
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["metrics"]["judged_partly"] is True
    assert "every bar met" not in (tmp_path / "report.html").read_text()


def test_a_whole_run_judged_says_so(tmp_path):
    flat = write_outputs(run_history(), tmp_path, recording=False, report=True)
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert flat["judged_partly"] is False
    assert doc["judged"]["headline"] == "judged 0-40 s, the whole span asked"
    assert not any(k.startswith("after_disengage/") for k in flat)
    html = (tmp_path / "report.html").read_text()
    # the met bars counted, then what pitch-angle following leaves to the host, named
    assert ("Verdict: every bar met of the quantities followed: 2 met, 0 not met, 5 not "
            "followed by design; not followed"
            " by design in pitch-angle ") in html
    assert "; judged 0-40 s, the whole span asked." in html


def test_vsim_run_into_the_ground_says_partly_judged(monkeypatch, tmp_path, capsys):
    import dataclasses

    from vsim.sim import runner

    prepare = runner.prepare

    def sinking(sc, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        st = prepare(sc, *args, **kwargs)
        return dataclasses.replace(st, host=SinkingHost(st.host, 300, -0.5))

    monkeypatch.setattr(runner, "prepare", sinking)
    out = tmp_path / "run"
    rc = main(["run", str(ROOT / "scenarios" / "long_step_case5.toml"), "--out", str(out),
               "--aircraft", "linear", "--duration", "5"])
    lines = capsys.readouterr().out.splitlines()
    assert rc == 1 and "INCOMPLETE, PARTLY JUDGED" in lines[0]
    assert lines[1].startswith("  partly judged: 0-2.5 s of 0-5 s; run incomplete (")
    assert "ground contact" in lines[1]
    html = (out / "report.html").read_text()
    assert "Verdict: partly judged: 0-2.5 s of 0-5 s" in html


def test_the_verdict_line_names_the_bars_missed(tmp_path, capsys):
    th = run_history(40.0)
    th.signals["error/theta_deg"] = th["error/theta_deg"] * 8.0  # 0.32 deg: past CAL's 0.1
    th.save(tmp_path)
    assert main(["report", str(tmp_path), "--no-recording"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("run complete; verdicts: 1 met, 1 not met, 5 not followed by "
                           "design; not met: theta_error_max_deg 0.32 deg (CAL bar 0.1 deg); not "
                           "followed by design in pitch-angle following: alpha_error_max_deg ")
    assert last.endswith("vt_error_max_fps 0 ft/s (inside its bar)")
    html = (tmp_path / "report.html").read_text()
    # the banner counts and names the groups as the CLI's line does
    assert ("Verdict: one or more bars not met: 1 met, 1 not met, 5 not followed by design; "
            "not met: theta_error_max_deg 0.32 deg (CAL bar 0.1 deg); not followed by design in "
            "pitch-angle following: ") in html
    assert "; judged 0-40 s, the whole span asked." in html


# ------------------------ 8. a row not judged says why from its window, and is named


def test_an_approach_ended_before_its_window_is_not_flown_and_named():
    """The review's ils_standard --duration 30: "not judged: 2 (NaN: no finite value)"."""
    from vsim.outputs.report import verdict_table_html
    from vsim.outputs.write import _approach_rows

    flat = {"gs_dev_max_dots": math.nan, "loc_dev_max_dots": math.nan,
            "events": {"engage": 0.0}}
    rows = vm.settle_rows(_approach_rows(flat, flat["events"]), run_history(30.0))
    why = "not flown: the run ended before its outer marker to 200 ft window"
    assert [(r["status"], r["reason"]) for r in rows] == [("not judged", why)] * 2
    line = vm.verdict_line(rows)
    assert line == f"verdicts: 0 met, 0 not met, 2 not judged; not judged: gs_dev_max_dots, " \
                   f"loc_dev_max_dots ({why})"
    head = vm.verdict_headline(rows, {})
    assert head.startswith("not every bar judged: 0 met, 0 not met, 2 not judged; not judged: "
                           "gs_dev_max_dots, loc_dev_max_dots")
    # styled apart from a FAIL: no red cell for a verdict not given
    table = verdict_table_html(rows)
    assert 'class="fail"' not in table and table.count('<td class="unjudged">not judged') == 2


def test_an_approach_ended_inside_its_window_is_not_judged_unless_already_missed():
    from vsim.outputs.write import _approach_rows

    flat = {"gs_dev_max_dots": 0.4, "loc_dev_max_dots": 1.7,
            "events": {"outer_marker": 20.0}}  # no decision_height: the window not whole
    gs, loc = vm.settle_rows(_approach_rows(flat, flat["events"]), run_history(30.0))
    assert (gs["status"], gs["reason"]) == (
        "not judged", "the run ended inside its outer marker to 200 ft window")
    assert loc["status"] == "not met"  # a max can only grow: outside its bar over any span
    whole = {**flat, "events": {"outer_marker": 20.0, "decision_height": 80.0}}
    assert [r["status"] for r in vm.settle_rows(_approach_rows(whole, whole["events"]),
                                                 run_history(30.0))] \
        == ["met", "not met"]


def test_an_off_beam_pass_judges_its_localizer_only_where_it_flies_the_beam():
    """The review's ils_wing_down: 'loc_dev_max_dots 1.81 dots (CAL bar 1)' FAIL on a pass
    that puts a wing down at 800 ft on purpose, and ils_offset_sturn's 1.18 dots on a pass
    flown offset from the outer marker on. The wing-down pass is judged up to its wing
    going down (review37: 76 s of normal tracking), the offset one has no bar; the glide
    slope of both is judged as any approach's."""
    from vsim.outputs.write import _approach_rows

    th = run_history(30.0, meta={"pilot": {"task": {"wing_down_height_ft": 800.0}}})
    t = th.t_s  # on the beam to 0.1 dot until the wing goes down at 20 s, then 1.8 dots
    th.signals["ils/loc_dev_dots"] = np.where(t < 20.0, 0.1 * np.sin(t), 1.8 * (t - 20) / 10)
    events = {"outer_marker": 5.0, "wing_down": 20.0, "decision_height": 28.0}
    flat = {"gs_dev_max_dots": 0.53, "loc_dev_max_dots": 1.8, "standard_pass": False}
    gs, loc = vm.settle_rows(_approach_rows(flat, events, th), th)
    assert gs["status"] == "met" and gs["bar_cal"] == 1.0
    assert loc["status"] == "met" and loc["bar_cal"] == 1.0
    assert loc["value"] == pytest.approx(np.max(np.abs(th["ils/loc_dev_dots"][(t >= 5.0)
                                                                          & (t < 20.0)])))
    assert "judged over 5.0-20.0 s" in loc["note"] and "wing put down at 800 ft" in loc["note"]
    assert "1.80 dots over the whole window" in loc["note"]
    offset = run_history(30.0, meta={"pilot": {"task": {"lateral_offset_ft": 250.0}}})
    events = {"outer_marker": 5.0, "offset_start": 5.0, "decision_height": 28.0}
    gs, loc = vm.settle_rows(_approach_rows(flat, events, offset), offset)
    assert (loc["status"], loc["bar_cal"]) == ("no bar", None)
    assert "250-ft offset flown back in an S-turn" in loc["note"]
    standard = vm.settle_rows(_approach_rows({**flat, "standard_pass": True}, events, th), th)
    assert [r["status"] for r in standard] == ["met", "not met"]  # 1.8 > 1 dot


def test_a_span_judged_to_a_frame_of_its_end_is_the_whole_span():
    """The review's wing-down line 'judged 0-341.8 s of 0-341.9 s' with no cut: its last
    engaged sample one 1/30-s frame before the planned end."""
    def head(t1_s):
        w = vm.VerdictWindow(0.0, t1_s, 341.867, 0.0, 341.867)
        return vm.judged_span([{"window": w.as_dict()}], {}).headline

    assert head(341.833) == "judged 0-341.9 s, the whole span asked"
    assert head(330.0) == "judged 0-330 s of 0-341.9 s"  # 96.5 %: judged, but not whole


def test_a_not_judged_banner_is_neither_green_nor_red(tmp_path):
    th = run_history(40.0, engaged_from_s=39.5, meta={"engage_s": 39.5})
    write_outputs(th, tmp_path, recording=False, report=True,
                  extra_rows=[vm.make_row("gs_dev_max_dots", math.nan, "dots", 1.0)])
    html = (tmp_path / "report.html").read_text()
    assert "<div class='banner' id='overall'>" in html  # partly judged: a span cut short
    write_outputs(run_history(40.0), tmp_path / "b", recording=False, report=True,
                  extra_rows=[vm.make_row("gs_dev_max_dots", math.nan, "dots", 1.0)])
    html = (tmp_path / "b" / "report.html").read_text()
    assert "<div class='banner unjudged' id='overall'>Verdict: not every bar judged: " in html


def test_needles_after_a_disengage_are_judged_over_the_engaged_part_only():
    """A six_dof run tripped at 39 s flew on to the flare with the pilot on the bare host:
    its needles within a dot were the B-26's, and were counted "met" for the model. Now
    each needle is judged over the window's engaged part: a miss there is not met, a max
    inside its bar is not judged, and what the host flew after is in the note only."""
    from vsim.outputs.write import _approach_rows

    th = run_history(60.0)
    t = th.t_s
    # glide slope: 0.5 dots engaged, 1.8 after the trip; localizer: 1.3 while engaged
    th.signals["ils/gs_dev_dots"] = np.where(t < 39.3, 0.5, 1.8)
    th.signals["ils/loc_dev_dots"] = np.where((t > 25.0) & (t < 30.0), -1.3, 0.2)
    events = {"outer_marker": 20.0, "disengage": 39.3, "decision_height": 55.0}
    flat = {"gs_dev_max_dots": 1.8, "loc_dev_max_dots": 1.3}
    gs, loc = vm.settle_rows(_approach_rows(flat, events, th), th)
    assert (gs["status"], gs["value"]) == ("not judged", 0.5)
    assert gs["reason"] == ("the VSS disengaged at 39.3 s, inside its outer marker to 200 ft "
                            "window: judged over 20.0-39.3 s; the host flew the rest on its own")
    assert "1.80 dots over the whole window" in gs["note"]
    assert (loc["status"], loc["value"]) == ("not met", 1.3)  # missed on the model itself
    # a disengage before the window leaves nothing engaged in it: no value, not judged
    early = {**events, "disengage": 10.0}
    rows = vm.settle_rows(_approach_rows(flat, early, th), th)
    assert [r["status"] for r in rows] == ["not judged"] * 2
    assert rows[0]["reason"].startswith("the VSS disengaged at 10.0 s, before its outer marker")
    # a disengage at or after 200 ft (the flare's hand-over) leaves the window whole
    late = {**events, "disengage": 55.0}
    assert [r["status"] for r in vm.settle_rows(_approach_rows(flat, late, th), th)] \
        == ["not met", "not met"]


def test_a_run_s_own_events_reach_the_needle_rows():
    """The needle rows were given the flat metrics' events, which the approach's metrics
    leave out: in a real run every row read "not flown", and a trip inside the window, or
    a run cut inside it, was never seen. The written verdicts now see the history's."""
    from vsim.outputs.write import _metrics_and_verdicts

    th = run_history(30.0, events=(Event(5.0, "outer_marker", ""), Event(12.0, "disengage", ""),
                                   Event(25.0, "decision_height", "")))
    dots = np.full(len(th), 0.3)
    th.signals.update({"ils/gs_dev_dots": dots, "ils/loc_dev_dots": dots,
                       "ils/phase": np.full(len(th), 3.0)})
    rows = _metrics_and_verdicts(th, None, None, (), None)[3]
    needles = [r for r in rows if r["metric"] in ("gs_dev_max_dots", "loc_dev_max_dots")]
    assert len(needles) == 2
    for row in needles:
        assert row["status"] == "not judged", row
        assert row["reason"].startswith("the VSS disengaged at 12.0 s, inside"), row
        assert row["value"] == 0.3
