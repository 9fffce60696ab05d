"""HTML report, metrics.json and the report/view commands, from synthetic histories."""

import html
import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest

from vsim.cli.main import main
from vsim.core.history import Event, TimeHistory
from vsim.core.run_meta import DESIGNED_AT_START, RunMeta
from vsim.outputs.report import table_i_rows, thin_for_plot
from vsim.outputs.write import write_outputs

DT_S = 1.0 / 120.0
LONG_Q = ("theta_deg", "q_deg_s", "alpha_deg", "gamma_deg", "h_dot_fps", "n_z_g", "vt_fps")


def c5a_theta_step_deg(t, omega=0.4, zeta=0.7, amp=2.0):
    """Case 4 short period (seed 001 Figs. 2-4): second-order pitch step response, deg."""
    wd = omega * math.sqrt(1 - zeta**2)
    return amp * (
        1
        - np.exp(-zeta * omega * t)
        * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    )


def step_history(duration_s=20.0):
    """A synthetic-step run: host = model with a small perturbation (0.04 deg in theta)."""
    t = np.arange(0, duration_s, DT_S)
    theta = c5a_theta_step_deg(t)
    model = {
        "theta_deg": theta,
        "q_deg_s": np.gradient(theta, t),
        "alpha_deg": 0.6 * theta,
        "gamma_deg": 0.4 * theta,
        "h_dot_fps": 206.0 * np.radians(0.4 * theta),
        "n_z_g": 0.02 * np.gradient(theta, t),
        "vt_fps": -0.5 * theta,
    }
    host_err = {"theta_deg": 0.04 * np.sin(1.3 * t)}
    s = {}
    for q in LONG_Q:
        s[f"model/{q}"] = model[q]
        # B-26 lift-curve slope about twice the C-5A's: host alpha about half (seed 001 Sec. 2)
        s[f"host/{q}"] = 0.5 * model[q] if q == "alpha_deg" else model[q] - host_err.get(q, 0.0)
        s[f"error/{q}"] = s[f"model/{q}"] - s[f"host/{q}"]
    s["pilot/stick_in"] = np.zeros_like(t)
    s["surfaces/elevator_cmd_deg"] = -2.0 * (t > 1.0)
    s["surfaces/elevator_deg"] = -2.0 * (t > 1.05)
    s["vss/engaged"] = np.ones_like(t)
    meta = {
        "scenario": "scenarios/c5a_step_case4.toml",
        "long": "D",
        "lat": "T",
        "aircraft": "B26",
        "seed": 1,
        "dt_s": DT_S,
        "vsim_version": "0.1.0",
        "duration_s": duration_s,
        "input_kind": "step",
        "input_end_s": 1.0,
    }
    return TimeHistory(t, s, [Event(0.0, "engage", "VSS engaged")], meta)


def ils_history(duration_s=30.0):
    """An ILS-like run: lateral model vs host, deviations in dots, world track; no pitch set."""
    t = np.arange(0, duration_s, DT_S)
    s = {}
    for q, amp in (("beta_deg", 1.0), ("p_deg_s", 4.0), ("r_deg_s", 1.5), ("phi_deg", 8.0)):
        s[f"model/{q}"] = amp * np.sin(0.75 * t)
        s[f"host/{q}"] = 0.97 * amp * np.sin(0.75 * t - 0.02)
    s["surfaces/aileron_deg"] = 3.0 * np.sin(0.2 * t)
    s["surfaces/rudder_deg"] = 0.5 * np.sin(0.2 * t)
    s["ils/gs_dev_dots"] = 1.3 * np.sin(0.1 * t)
    s["ils/loc_dev_dots"] = 0.4 * np.cos(0.1 * t)
    s["world/north_ft"] = -15000.0 + 206.0 * t
    s["world/east_ft"] = np.zeros_like(t)
    s["world/h_ft"] = 800.0 - 10.8 * t
    s["world/psi_deg"] = np.zeros_like(t)
    meta = {
        "scenario": "scenarios/ils_standard.toml",
        "long": "BASE",
        "lat": "T",
        "seed": 2,
        "table_i": {
            "tau_r_target_s": 1.0,
            "vsim": {"zeta_d": 0.157, "period_d_s": 8.41, "tau_r_s": 1.02},
        },
    }
    return TimeHistory(t, s, [Event(5.0, "gs_capture", "glide slope captured")], meta)


def figures(html_text):
    return re.findall(r"<div class='figure' role='img' aria-label='([^']+)'><svg ", html_text)


def test_step_report_has_verdicts_first_and_the_pitch_figures(tmp_path):
    flat = write_outputs(step_history(), tmp_path)
    html_text = (tmp_path / "report.html").read_text()
    assert html_text.index('class="verdicts"') < html_text.index("<svg")
    assert "<code>theta_error_max_deg</code>" in html_text
    assert figures(html_text) == [
        "Pitch following",
        "Responses not followed (Fig. 11)",
        "Control activity",
    ]
    assert "ILS approach" not in html_text and "(as seed 001 Table I)" not in html_text
    assert "RUN INCOMPLETE" not in html_text
    assert "http://" not in html_text and "https://" not in html_text  # self-contained

    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["case"] == "step" and doc["complete"] is True
    rows = {r["metric"]: r for r in doc["verdicts"]}
    theta = rows["theta_error_max_deg"]
    assert theta["value"] == pytest.approx(0.04, rel=1e-3)  # amplitude of the perturbation
    assert theta["bar_cal"] == 0.1 and theta["bar_part60"] == 1.5 and theta["passed"] is True
    # host alpha is half the model's: the mismatch is half the model's peak
    alpha_peak = float(np.max(np.abs(step_history()["model/alpha_deg"])))
    assert rows["alpha_error_max_deg"]["value"] == pytest.approx(0.5 * alpha_peak, rel=1e-9)
    assert flat["theta_error_max_deg"] == theta["value"]
    assert "after_input/theta_error_max_deg" in flat
    assert (tmp_path / "recording.rrd").is_file()


def test_ils_report_shows_deviations_lateral_and_table_i(tmp_path):
    extra = [
        {
            "metric": "gs_dev_max_dots",
            "value": 1.3,
            "unit": "dots",
            "bar_cal": None,
            "bar_part60": None,
            "passed": None,
        }
    ]
    write_outputs(ils_history(), tmp_path, extra_rows=extra, recording=False)
    html_text = (tmp_path / "report.html").read_text()
    assert figures(html_text) == [
        "Lateral-directional responses",
        "ILS approach",
        "Control activity",
    ]
    assert "<code>gs_dev_max_dots</code>" in html_text
    assert "Lateral-directional match (as seed 001 Table I)" in html_text
    # each row: Table I's CALCULATED value, the run's (meta.table_i["vsim"]), and CAL's
    # MATCHED IN FLIGHT column for tau_R = 1.0 (seed 001 Table I: zeta_d .1578 / .16,
    # T 8.4 / 8.6 s, tau_R 1.1 / 1.0 s)
    assert "(tau_R = 1 s)" in html_text
    for row in ("<td>zeta_d</td><td>0.1578</td><td>0.157</td><td>0.16</td>",
                "<td>T, s</td><td>8.4</td><td>8.41</td><td>8.6</td>",
                "<td>tau_R, s</td><td>1.1</td><td>1.02</td><td>1</td>"):
        assert row in html_text, row
    assert not (tmp_path / "recording.rrd").exists()
    assert "id='turbulence'" not in html_text  # calm air (no wind in the meta)


def test_a_run_in_turbulence_says_what_the_mismatches_include(tmp_path):
    th = ils_history(5.0)
    th.meta = replace(th.meta, wind={"speed_kt": 18.0, "from_deg": 30.0, "gust_kt": 30.0,
                                     "turbulence": "milspec", "severity": "moderate",
                                     "w20_kt": 18.0})
    write_outputs(th, tmp_path, recording=False)
    html_text = (tmp_path / "report.html").read_text()
    note = html_text.split("id='turbulence'>")[1].split("</p>")[0]
    assert note.startswith("Flown in moderate milspec turbulence")
    assert "gusts the model does not see" in note
    # the run table: the wind record's entries, each number to its digits, no Python dict
    assert "<td>wind</td>" in html_text and "<b>gust</b> 30 kt</span>" in html_text
    assert "&#x27;gust_kt&#x27;" not in html_text


def test_table_i_rows_take_cal_column_for_the_nearest_tau_r():
    rows = {
        r["parameter"]: r for r in table_i_rows({"tau_r_target_s": 1.0, "vsim": {"zeta_d": 0.157}})
    }
    # seed 001 Table I, tau_R = 1.0 column: zeta_d .16, T 8.6 s, tau_R 1.0, angle 84 deg
    assert rows["zeta_d"] == {
        "parameter": "zeta_d",
        "label": "zeta_d",
        "calculated": 0.1578,
        "vsim": 0.157,
        "cal": 0.16,
    }
    assert rows["period_d_s"]["cal"] == 8.6 and rows["tau_r_s"]["cal"] == 1.0
    assert (
        rows["phi_beta_phase_deg"]["cal"] == 84.0
        and rows["phi_beta_phase_deg"]["calculated"] == 68.0
    )
    assert rows["t2_spiral_s"]["cal"] == "8-10"
    assert table_i_rows({"tau_r_target_s": 0.6, "vsim": {}})[0]["cal"] == 0.13


def test_incomplete_run_says_where_and_why_at_the_top(tmp_path):
    th = step_history().window(0.0, 12.34)
    th.complete = False
    th.failure = "trim lost: elevator saturated at 20 deg"
    flat = write_outputs(th, tmp_path)
    html_text = (tmp_path / "report.html").read_text()
    banner = html_text.index("RUN INCOMPLETE: stopped at t = 12.33 s")  # last sample of the window
    assert banner < html_text.index("Verdicts")
    assert "trim lost: elevator saturated at 20 deg" in html_text[banner : banner + 300]
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["complete"] is False and doc["stopped_at_s"] == pytest.approx(th.t_s[-1])
    assert doc["failure"] == th.failure and flat["complete"] is False
    assert len(figures(html_text)) == 3  # partial outputs still carry the figures up to the stop


def test_thinning_keeps_the_peaks():
    t = np.arange(0, 360, DT_S)
    y = np.sin(0.3 * t)
    y[12345] = 7.0
    tt, yy = thin_for_plot(t, y, 4000)
    assert len(tt) <= 4000 + 200 and yy.max() == 7.0 and yy.min() == pytest.approx(-1.0, abs=1e-6)
    assert np.all(np.diff(tt) > 0)


def test_report_command_rebuilds_from_history(tmp_path, capsys):
    step_history().save(tmp_path)
    assert main(["report", str(tmp_path), "--case", "doublet", "--no-recording"]) == 0
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["case"] == "doublet" and doc["verdicts"][0]["bar_cal"] == 1.0
    assert "report.html" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "nowhere")]) == 2  # one-line VsimError


def test_view_command_without_display_prints_how(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    (tmp_path / "recording.rrd").write_bytes(b"")
    assert main(["view", str(tmp_path)]) == 0
    assert f"rerun {tmp_path / 'recording.rrd'}" in capsys.readouterr().out


def test_view_command_with_display_starts_viewer(tmp_path, monkeypatch):
    import subprocess

    started = []
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setattr(subprocess, "Popen", lambda cmd, **kw: started.append(cmd))
    (tmp_path / "recording.rrd").write_bytes(b"")
    assert main(["view", str(tmp_path)]) == 0
    assert started and started[0][-1] == str(tmp_path / "recording.rrd")
    assert main(["view", str(tmp_path / "missing")]) == 2


def test_run_stopped_before_its_first_sample_still_gets_outputs(tmp_path):
    # regression: an empty history (stopped at trim) used to crash the recording's summary
    th = step_history().window(-1.0, -1.0)
    th.complete, th.failure = False, "trim failed: elevator saturated"
    flat = write_outputs(th, tmp_path)
    assert flat["complete"] is False and flat["theta_error_max_deg"] is None
    assert "RUN INCOMPLETE: stopped at t = 0.00 s" in (tmp_path / "report.html").read_text()
    assert (tmp_path / "recording.rrd").stat().st_size > 0


def test_control_panels_skip_what_does_not_move_and_spring_forces():
    """A linear-spring force (Table II F_ES/delta_ES, BASE 12.5 lb/in) is named, not drawn."""
    from vsim.outputs.report import _spring_gradient

    t = np.linspace(0.0, 10.0, 501)
    stick = 0.5 * np.sin(t)
    sig = {"pilot/stick_in": stick, "pilot/stick_lb": 12.5 * stick,
           "pilot/wheel_deg": 10.0 * np.cos(t), "pilot/wheel_lb": 3.0 + 0.4 * np.cos(t)}
    th = TimeHistory(t, sig, [], {})
    assert _spring_gradient(th, "pilot/stick_lb") == pytest.approx(12.5)
    assert _spring_gradient(th, "pilot/wheel_lb") is None  # an offset: not a spring
    assert _spring_gradient(th, "pilot/stick_in") is None  # not a force


def test_vss_signals_are_drawn_as_the_parts_of_each_law():
    """Pitch law, lateral law and model surfaces a panel each; sensors left to the recording."""
    from vsim.outputs.report import draw_controls

    t = np.linspace(0.0, 10.0, 301)
    sig = {"pilot/throttle": 0.6 + 0.01 * np.sin(t), "vss/host_throttle": 0.6 + 0.01 * np.sin(t),
           "vss/elevator_ff_deg": np.sin(t), "vss/elevator_fb_deg": np.cos(t),
           "vss/aileron_ff_deg": np.sin(2 * t), "vss/rudder_fb_deg": np.cos(2 * t),
           "vss/delta_a_model_deg": np.sin(3 * t), "vss/beta_sensed_deg": np.sin(t),
           "vss/engaged": np.ones_like(t), "vss/elevator_i_deg": np.zeros_like(t)}
    fig = draw_controls(TimeHistory(t, sig, [], {}))
    panels = {ax.get_ylabel(): [ln.get_label() for ln in ax.lines if not
                                ln.get_label().startswith("_")] for ax in fig.axes}
    # legends in words, the unit on the panel's label
    assert panels["pitch law, deg"] == ["elevator feedforward", "elevator feedback"]  # i: constant
    assert panels["lateral law, deg"] == ["aileron feedforward", "rudder feedback"]
    assert panels["model surfaces, deg"] == ["delta_a model"]
    assert panels["throttle, 0-1"] == ["pilot lever", "host throttle"]
    assert len(fig.axes) == 4  # no panel for the sensors or the engage state
    assert any("vss/elevator_i_deg 0" in tx.get_text() for tx in fig.texts)  # named, not drawn


def test_the_constants_not_drawn_are_named_to_four_digits():
    """The control figure's "not drawn" note gave a gain to six digits (vss/k_theta
    -10.4618, throttle 0.664508): four are what a gain or a lever is read to."""
    from vsim.outputs.report import draw_controls

    t = np.linspace(0.0, 10.0, 301)
    sig = {"pilot/wheel_deg": np.sin(t), "pilot/throttle": np.full_like(t, 0.664508),
           "vss/k_theta": np.full_like(t, -10.4618), "vss/elevator_ff_deg": np.sin(t)}
    note = " ".join(tx.get_text() for tx in draw_controls(TimeHistory(t, sig, [], {})).texts
                    if tx.get_text().startswith("not drawn"))
    assert "throttle 0.6645" in note and "vss/k_theta -10.46" in note
    assert "0.664508" not in note and "10.4618" not in note


def test_ils_figure_marks_every_event_on_every_panel():
    """One dash-dot line an event across each panel's full height, its name on the top one."""
    from matplotlib.collections import LineCollection

    from vsim.outputs.report import draw_ils

    base = ils_history()
    times = [0.0, 4.0, 9.5, 12.25, 20.0, 29.0]
    kinds = ["engage", "loc_capture", "gs_capture", "outer_marker", "decision_height", "flare"]
    events = [Event(t, k, k) for t, k in zip(times, kinds, strict=True)]
    th = TimeHistory(base.t_s, {n: base[n] for n in base.names}, events, base.meta)
    fig = draw_ils(th)
    assert len(fig.axes) == 2  # gs and loc deviations
    for ax in fig.axes:
        lines = [c for c in ax.collections if isinstance(c, LineCollection)]
        segs = [s for c in lines for s in c.get_segments()]
        assert sorted(s[0, 0] for s in segs) == pytest.approx(times)
        assert all(s[0, 0] == s[1, 0] and {s[0, 1], s[1, 1]} == {0.0, 1.0} for s in segs)
    assert [a.get_text().strip("\u2190\u2192 ") for a in fig.axes[0].texts] == [
        k.replace("_", " ") for k in kinds]
    assert not fig.axes[1].texts


def test_events_of_one_instant_share_one_label_their_names_side_by_side():
    # the standard pass's flare, disengage request and disengage fall in one frame
    from vsim.outputs.report import draw_ils

    base = ils_history()
    events = [Event(20.0, "flare", ""), Event(20.0, "disengage_request", ""),
              Event(20.2, "disengage", ""), Event(5.0, "gs_capture", ""),
              Event(29.0, "touchdown", "")]
    th = TimeHistory(base.t_s, {n: base[n] for n in base.names}, events, base.meta)
    texts = draw_ils(th).axes[0].texts
    assert [a.get_text().strip("\u2190\u2192 ") for a in texts] == [
        "gs capture", "flare, disengage request, disengage", "touchdown"]
    assert [a.get_position()[0] for a in texts] == [5.0, 20.0, 29.0]
    # each label's arrow touches its own line: left of a label drawn right of its line,
    # right of one that ends at its line (the panel's right end, where touchdown sits)
    for a in texts:
        right = a.get_horizontalalignment() == "right"
        assert a.get_text().endswith("\u2192") if right else a.get_text().startswith("\u2190")
    assert texts[-1].get_horizontalalignment() == "right"


def test_event_labels_never_overlap_however_close_the_events():
    """The main job's events (seed 001 task: ten in 369 s, five within 16 s at the end)
    and a burst of six in 3 s: every label's drawn box clear of every other's."""
    from vsim.outputs.report import draw_ils

    base = ils_history(369.0)
    main_job = [(0.0, "engage"), (45.4, "loc_capture"), (180.1, "gs_capture"),
                (184.8, "outer_marker"), (326.9, "decision_height"), (326.9, "breakout"),
                (342.3, "flare"), (342.3, "disengage_request"), (342.3, "disengage"),
                (368.8, "touchdown")]
    burst = [(100.0 + 0.6 * i, f"event_{i}") for i in range(6)]
    for events in (main_job, main_job + burst):
        th = TimeHistory(base.t_s, {n: base[n] for n in base.names},
                         [Event(t, k, "") for t, k in events], base.meta)
        fig = draw_ils(th)
        renderer = fig.canvas.get_renderer()
        boxes = [tx.get_window_extent(renderer) for tx in fig.axes[0].texts]
        assert len(boxes) >= 6
        # the zoom's title beside them (its panel narrowed to make room)
        zoom_titles = [ax.title for ax in fig.axes if ax.get_title().startswith("zoom")]
        assert len(zoom_titles) == 1
        boxes += [zoom_titles[0].get_window_extent(renderer)]
        for i, a in enumerate(boxes):
            assert a.x0 >= 0 and a.x1 <= fig.bbox.width  # on the figure
            for b in boxes[i + 1:]:
                assert not a.overlaps(b), (a, b)
        title = fig._suptitle.get_window_extent(renderer)
        assert all(b.y1 < title.y0 for b in boxes)  # under the title


def test_disengaged_spans_shade_every_panel_including_an_open_one_and_nan():
    from matplotlib.patches import Rectangle

    from vsim.outputs.report import _disengaged_spans, draw_pitch_following

    th = step_history(10.0)
    t = th.t_s
    engaged = np.ones_like(t)
    engaged[240:480] = 0.0
    engaged[720] = np.nan  # a lost sample reads as off
    engaged[960:] = 0.0  # still off at the end of the run
    signals = {**{n: th[n] for n in th.names}, "vss/engaged": engaged}
    th = TimeHistory(t, signals, th.events, th.meta)
    want = [(t[240], t[480]), (t[720], t[721]), (t[960], t[-1])]
    assert _disengaged_spans(th) == want
    fig = draw_pitch_following(th)
    assert len(fig.axes) == 3
    for ax in fig.axes:
        rects = [p for p in ax.patches if isinstance(p, Rectangle)]
        spans = [(r.get_x(), r.get_x() + r.get_width()) for r in rects]
        assert np.asarray(spans) == pytest.approx(np.asarray(want))


def _svg_of(markup):
    """The <svg> element inside figure_html's markup, parsed."""
    import xml.etree.ElementTree as ET

    m = re.fullmatch(r"<div class='figure' role='img' aria-label='([^']*)'>"
                     r"(<svg .*</svg>)\s*</div>", markup, re.S)
    assert m, markup[:200]
    # HTML's parser puts <svg> in its namespace; an XML parser must be told
    return m.group(1), ET.fromstring(
        m.group(2).replace("<svg ", '<svg xmlns="http://www.w3.org/2000/svg" ', 1))


def test_figure_html_is_inline_svg_with_text_as_text_and_ids_of_its_own():
    from vsim.core.figures import figure_html
    from vsim.outputs.report import _stack

    def fig_a():
        fig, axes = _stack(2, 1.0)
        axes[0].plot([0.0, 1.0, 2.0], [0.0, 1.0, 0.5], label="theta_m")
        axes[0].legend()
        axes[1].plot([0.0, 2.0], [3.0, 3.5], marker="o")
        axes[1].axvspan(0.5, 1.0, color="0.85")
        axes[1].set_ylabel("q, deg/s")
        return fig

    one = figure_html(fig_a(), "Pitch <following>")
    assert one == figure_html(fig_a(), "Pitch <following>")  # same figure, same markup
    assert not one.count("<?xml") and "DOCTYPE" not in one and "Matplotlib v" not in one
    label, svg = _svg_of(one)
    assert label == "Pitch &lt;following&gt;"
    ns = "{http://www.w3.org/2000/svg}"
    assert svg.get("viewBox") == "0 0 684 208.8"  # 9.5 x 2.9 in, in points
    texts = ["".join(t.itertext()) for t in svg.iter(ns + "text")]
    assert "theta_m" in texts and "q, deg/s" in texts and "time, s" not in texts
    # every reference resolves inside this svg; no id that nothing refers to is left
    ids = [e.get("id") for e in svg.iter() if e.get("id")]
    refs = set(re.findall(r"url\(#([^)]+)\)", one)) | set(re.findall(r'href="#([^"]+)"', one))
    assert ids and set(ids) == refs and len(ids) == len(set(ids))
    # another figure on the same page never reuses them, even one drawn the same
    _, other = _svg_of(figure_html(fig_a(), "Control activity"))
    assert not set(ids) & {e.get("id") for e in other.iter() if e.get("id")}


def test_stack_builds_only_the_ticks_it_shows_and_draws_what_maxnlocator_draws():
    from matplotlib.ticker import MaxNLocator

    from vsim.outputs.report import _stack

    t = np.linspace(0.0, 368.77, 500)

    def render(plain):
        fig, axes = _stack(2, 1.0)
        axes[0].plot(t, 1.3 * np.sin(0.05 * t) + 0.4)
        axes[1].plot(t, 206.0 + 0.01 * t)
        if plain:
            for ax in axes:
                ax.yaxis.set_major_locator(MaxNLocator(4))
            axes[0].xaxis.set_major_locator(MaxNLocator(6))
        fig.canvas.draw()
        built = sum(len(a.majorTicks) for ax in axes for a in (ax.xaxis, ax.yaxis))
        return np.asarray(fig.canvas.buffer_rgba()).copy(), built

    ours, built = render(plain=False)
    theirs, built_plain = render(plain=True)
    assert np.array_equal(ours, theirs)
    assert built < built_plain


def test_unlabelled_x_axes_drawn_as_lines_give_the_same_pixels_from_fewer_ticks():
    from vsim.outputs.report import draw_pitch_following, fit_to_pixels, unlabelled_x_axes_as_lines

    def render(as_lines):
        fig = draw_pitch_following(_approach_like())  # three panels, their zooms, spans, grid
        fit_to_pixels(fig, fig.dpi)
        if as_lines:
            unlabelled_x_axes_as_lines(fig)
        fig.canvas.draw()
        built = sum(len(a.majorTicks) for ax in fig.axes for a in (ax.xaxis, ax.yaxis)
                    if a.get_visible())
        hidden = sum(not ax.xaxis.get_visible() for ax in fig.axes)
        return np.asarray(fig.canvas.buffer_rgba()).copy(), built, hidden

    ours, built, hidden = render(as_lines=True)
    theirs, built_plain, hidden_plain = render(as_lines=False)
    assert np.array_equal(ours, theirs)  # the same picture, to the pixel
    # the two upper panels and the two upper zooms: their x axes hidden, the bottom ones kept
    assert (hidden, hidden_plain) == (4, 0)
    assert built < 0.7 * built_plain


def test_report_leaves_the_garbage_collector_as_it_found_it(tmp_path):
    import gc

    th = ils_history(5.0)
    gc.disable()
    try:
        write_outputs(th, tmp_path, recording=False)
        assert not gc.isenabled()
    finally:
        gc.enable()
    write_outputs(th, tmp_path, recording=False)
    assert gc.isenabled()


def test_ils_figure_draws_the_path_against_the_beam_and_the_speed_against_its_command():
    """Height with the glide-slope beam (height minus the deviation in feet), the airspeed
    with the task's command; the phase and the distance to go are not panels."""
    base = ils_history(10.0)
    t = base.t_s
    extra = {"ils/height_ft": 800.0 - 10.8 * t, "ils/gs_dev_ft": 20.0 * np.sin(0.3 * t),
             "ils/phase": np.minimum(t // 4, 2), "ils/dist_to_threshold_ft": 15000 - 180 * t,
             "ils/loc_dev_ft": 50.0 * np.cos(0.1 * t), "ils/vt_cmd_fps": np.full_like(t, 206.0),
             "host/vt_fps": 206.0 + 3.0 * np.sin(t)}
    th = TimeHistory(t, {**{n: base[n] for n in base.names}, **extra}, base.events, base.meta)
    from vsim.outputs.report import draw_ils

    fig = draw_ils(th)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["glide-slope\ndeviation, dots", "localizer\ndeviation, dots",
                      "height, ft", "airspeed, ft/s", "localizer\ndeviation, ft"]
    airplane, beam = fig.axes[2].get_lines()[:2]
    np.testing.assert_allclose(beam.get_ydata(), extra["ils/height_ft"] - extra["ils/gs_dev_ft"])
    np.testing.assert_allclose(airplane.get_ydata(), extra["ils/height_ft"])
    speed, command = fig.axes[3].get_lines()[:2]
    np.testing.assert_allclose(command.get_ydata(), 206.0)
    np.testing.assert_allclose(speed.get_ydata(), extra["host/vt_fps"])


def test_the_pilot_models_commands_are_drawn_with_what_the_airplane_flew():
    from vsim.outputs.report import draw_controls

    t = np.linspace(0.0, 10.0, 301)
    sig = {"pilot/phi_cmd_deg": 5.0 * np.sin(t), "host/phi_deg": 4.0 * np.sin(t - 0.3),
           "pilot/remnant_lb": np.cos(7 * t)}  # no airplane signal to pair with
    fig = draw_controls(TimeHistory(t, sig, [], {}))
    panels = {ax.get_ylabel(): ax for ax in fig.axes}
    cmd, flown = panels["phi command, deg"].get_lines()[:2]
    assert (cmd.get_label(), flown.get_label()) == ("pilot's command", "airplane")
    np.testing.assert_allclose(flown.get_ydata(), sig["host/phi_deg"])
    assert len(panels["remnant, lb"].get_lines()) == 1


def test_a_six_dof_report_draws_its_force_controls_and_their_travel():
    """The direct-lift flap and the side-force panels (a trip's cause: "direct-lift flap at
    its travel for more than 0.5 s") are drawn with their command, position and travel,
    the travel from the run's design (+/-0.3491 rad = +/-20.0 deg for the flap); the
    direct-lift and throttle laws' parts have their panels."""
    from vsim.outputs.report import draw_controls

    t = np.linspace(0.0, 10.0, 301)
    sig = {"surfaces/dlc_cmd_deg": 19.0 * np.sin(t), "surfaces/dlc_deg": 18.0 * np.sin(t),
           "surfaces/side_force_deg": 3.0 * np.cos(t), "vss/dlc_ff_deg": 9.0 * np.sin(t),
           "vss/throttle_ff": 0.1 * np.sin(t), "vss/throttle_fb": 0.05 * np.cos(t)}
    design = {"force_servos": {"dlc": {"travel_rad": [-0.3491, 0.3491]},
                               "sideforce": {"travel_rad": [-0.4363, 0.4363]}}}
    fig = draw_controls(TimeHistory(t, sig, [], {"vss_mode": "six_dof", "six_dof": design}))
    panels = {ax.get_ylabel(): ax for ax in fig.axes}
    flap = panels["direct-lift flap, deg"]
    stops = sorted(line.get_ydata()[0] for line in flap.get_lines()
                   if line.get_linestyle() == ":")
    assert stops == pytest.approx([-20.0, 20.0], abs=0.01)
    side = [line.get_ydata()[0] for line in panels["side-force panels, deg"].get_lines()
            if line.get_linestyle() == ":"]
    assert sorted(side) == pytest.approx([-25.0, 25.0], abs=0.01)
    assert "direct-lift law, deg" in panels and "throttle law, 0-1" in panels


def test_the_drag_petals_are_drawn_only_where_they_opened():
    """The speed brake's command has a force-control panel with its travel (0..60 deg,
    the design's ``speed_brake``) when it opened; a run where it stayed closed (every
    calm one) has no flat panel for it."""
    from vsim.outputs.report import draw_controls

    t = np.linspace(0.0, 10.0, 301)
    design = {"force_servos": {"dlc": {"travel_rad": [-0.3491, 0.3491]}},
              "speed_brake": {"travel_rad": [0.0, 1.0472]}}
    base = {"surfaces/dlc_cmd_deg": 5.0 * np.sin(t)}
    opened = {**base, "surfaces/speed_brake_cmd_deg": np.clip(20.0 * np.sin(t), 0.0, None)}
    meta = {"vss_mode": "six_dof", "six_dof": design}
    panels = {ax.get_ylabel(): ax for ax in draw_controls(TimeHistory(t, opened, [], meta)).axes}
    stops = sorted(line.get_ydata()[0] for line in panels["drag petals, deg"].get_lines()
                   if line.get_linestyle() == ":")
    assert stops == pytest.approx([0.0, 60.0], abs=0.01)
    closed = {**base, "surfaces/speed_brake_cmd_deg": np.zeros_like(t)}
    fig = draw_controls(TimeHistory(t, closed, [], meta))
    assert "drag petals, deg" not in {ax.get_ylabel() for ax in fig.axes}


def test_a_run_without_a_test_input_case_says_why_it_has_no_cal_bar(tmp_path):
    """An ILS approach flies none of seed 001's test input cases: the caption says CAL's
    bars are for those, not "Test input case: not stated", which read as a setup error."""
    from vsim.outputs.report import build_report

    build_report(step_history(), tmp_path, rows=[], metrics={})
    page = (tmp_path / "report.html").read_text()
    assert "not stated" not in page
    assert "No CAL bar: CAL's bars are for its test input cases" in page


def test_facts_read_yes_or_no_and_only_verdicts_read_pass_or_fail(tmp_path):
    # standard_pass and disengaged_before_flare are facts about a pass, not bars: a
    # flare handed to the safety pilot on time used to read "disengaged_before_flare FAIL"
    from vsim.outputs.report import build_report

    th = step_history()
    th.meta = replace(th.meta, feedforward=True)
    row = {"metric": "theta_error_max_deg", "value": 0.2, "unit": "deg", "bar_cal": 0.1,
           "passed_cal": False, "bar_part60": 1.5, "passed_part60": True, "passed": False}
    build_report(th, tmp_path, rows=[row],
                 metrics={"standard_pass": True, "disengaged_before_flare": False})
    text = (tmp_path / "report.html").read_text()
    assert "<td>standard pass</td><td class='num'>yes</td>" in text
    assert "<td>disengaged before flare</td><td class='num'>no</td>" in text
    assert "<td>feedforward</td><td>yes</td>" in text
    assert "<td class='fail'>FAIL</td>" in text.replace('"', "'")
    assert "<td class='pass'>pass</td>" in text.replace('"', "'")


def test_report_names_the_configurations_flown_with_their_ratings_and_levels(tmp_path):
    from vsim.analysis.hq import c5a_hq
    from vsim.outputs.report import _configurations_html

    th = step_history()
    th.meta = replace(th.meta, long="F", lat="T")
    write_outputs(th, tmp_path, recording=False)
    page = (tmp_path / "report.html").read_text()
    section = page[page.index("<h2>Configurations flown</h2>"):]
    # right after the verdicts: what they were flown on
    assert page.index('class="verdicts"') < page.index("<h2>Configurations flown</h2>")
    assert page.index("<h2>Configurations flown</h2>") < page.index("<h2>All metrics</h2>")
    section = section[:section.index("</table>")]
    # seed 001 Table II row F: f_nsp 0.16 cps, zeta_sp 0.7, 100 lb/g, 8 in/g; R 3.44, range 2,
    # sd 0.75, 9 ratings. Table III row T: tau_R 1.0 s, (pb/2u)max 0.22; R 4.5, range 1, 4 ratings
    assert "f_nsp 0.16 cps, zeta_sp 0.7, F_ES/g 100 lb/g, delta_ES/g 8 in/g" in section
    assert "R 3.44 (range 2, sd 0.75, n 9)" in section
    assert "tau_R 1 s, (pb/2u)max 0.22" in section and "R 4.5 (range 1, sd 0.57, n 4)" in section
    cap = c5a_hq(long="F").criteria["cap_s2"]
    assert f"cap_s2 {cap.value:.3g} (L{cap.level})" in section
    assert section.count("<b>Level 1</b>") == 2  # vsim hq: F and T both Level 1
    # a Table II row changed to equal row F reads F's rating; one that equals none has none
    same = _configurations_html(RunMeta(long="BASE@f_nsp_cps=0.16"))
    assert "as row F, which it equals: R 3.44" in same
    assert "not flown by the seed's pilots (derived from BASE)" in html.unescape(
        _configurations_html(RunMeta(long="BASE@zeta_sp=0.35")))
    assert "<b>Level 3</b>" in _configurations_html(RunMeta(long="I"))  # CAP 0.065 (Table II I)
    # 30 deg of bank in 8.5 s misses even Level 3's 6 s (MIL-F-8785C Table IX, Class III Cat C)
    weak = _configurations_html(RunMeta(lat="T@tau_r_s=1.4,pb2u_max=0.05"))
    assert "<b>worse than Level 3</b>" in weak and "(beyond L3)" in weak
    # another model airplane (a Ryan 92 case) has no C-5A row to show
    assert _configurations_html(RunMeta(long="F", long_model="ryan92")) == ""


def test_figures_export_as_files_of_their_own(tmp_path, capsys):
    """``vsim report DIR --figures png``: each figure of the report as DIR/figures/<section>."""
    import xml.etree.ElementTree as ET

    from PIL import Image

    from vsim.core.errors import VsimError
    from vsim.outputs.report import EXPORT_PNG_DPI, export_figures, section_slug

    th = step_history()
    th.save(tmp_path)
    assert main(["report", str(tmp_path), "--no-recording", "--figures", "png"]) == 0
    printed = capsys.readouterr().out.split()
    shown = figures((tmp_path / "report.html").read_text())
    want = [tmp_path / "figures" / f"{section_slug(n)}.png" for n in shown]
    assert [p.name for p in want] == ["pitch-following.png", "responses-not-followed.png",
                                      "control-activity.png"]
    assert [str(p) for p in want] == [w for w in printed if w.endswith(".png")]
    with Image.open(want[0]) as im:  # the report's 9.5 in at 150 dpi
        assert im.format == "PNG" and im.size[0] == round(9.5 * EXPORT_PNG_DPI)
    svgs = export_figures(th, tmp_path, "svg")
    assert [p.suffix for p in svgs] == [".svg"] * 3
    root = ET.parse(svgs[-1]).getroot()
    texts = ["".join(t.itertext()) for t in root.iter("{http://www.w3.org/2000/svg}text")]
    assert "Control activity" in texts  # text as text
    assert not list((tmp_path / "figures").glob("*.part"))
    with pytest.raises(VsimError, match="figure format 'jpg': allowed png, svg"):
        export_figures(th, tmp_path, "jpg")


@pytest.mark.slow  # 2.4 s; the export itself is in the fast lane (the test above)
def test_vsim_run_writes_the_figures_when_asked(tmp_path, capsys):
    from vsim.core.paths import scenarios_dir

    out = tmp_path / "run"
    assert main(["run", str(scenarios_dir() / "long_step_case5.toml"), "--out", str(out),
                 "--aircraft", "linear", "--duration", "3", "--figures", "svg"]) == 0
    names = sorted(p.name for p in (out / "figures").iterdir())
    assert names == ["control-activity.svg", "pitch-following.svg", "responses-not-followed.svg"]
    assert str(out / "figures" / "pitch-following.svg") in capsys.readouterr().out


def test_the_report_groups_verdicts_and_says_the_reason_by_design_once(tmp_path):
    th = step_history()
    th.signals["error/alpha_deg"] = th["error/alpha_deg"] + 3.0  # past Part 60's 1.5 deg
    write_outputs(th, tmp_path, recording=False)
    text = (tmp_path / "report.html").read_text()
    banner = re.search(r"<div class='banner[^']*' id='overall'>(.*?)</div></div>", text).group(1)
    # the host's alpha is its own under pitch following: set aside, not a failure
    assert "not followed by design in pitch-angle following: alpha 3.63 deg, " in banner
    assert "one or more bars not met" not in banner
    reason = "the B-26 lift-curve slope is about twice the C-5A"
    assert text.count(reason) == 1 and "seed 001 Sec. 2 and Fig. 11" in banner
    # the table: one group each, named as the banner counts them
    assert banner.startswith("Verdict: every bar met of the quantities followed: 2 met, 0 "
                             "not met, 5 not followed by design")
    groups = re.findall(r"<tr class='group'><th colspan='9'>([^<(]+)", text)
    assert [g.split(":")[0].strip() for g in groups] == [
        "Met", "Not followed by design in pitch-angle following", "No bar"]
    # the alpha bar still shown and missed, but in the group's colour: no red FAIL beside
    # "not followed by design" (the review's table had both in one row)
    alpha = re.search(r"<code>alpha_error_max_deg</code>.*?</tr>", text).group(0)
    assert "<td>1.5</td>" in alpha and '<td class="design">outside</td>' in alpha
    assert "FAIL" not in alpha and 'class="fail"' not in alpha
    assert "not followed by design" in alpha


def _approach_like(duration_s=120.0, disengage_s=100.0, spike_s=40.0):
    """theta followed to 0.05 deg while engaged, a 0.2 deg spike at ``spike_s``, then
    the VSS let go at ``disengage_s`` and the error grows to 6 deg (as the main job's)."""
    t = np.arange(0.0, duration_s, 1.0 / 30.0)
    model = 2.0 * np.sin(0.2 * t)
    err = 0.05 * np.sin(1.7 * t) + 0.2 * np.exp(-((t - spike_s) / 0.5) ** 2)
    err = np.where(t < disengage_s, err, 6.0 * (t - disengage_s) / (duration_s - disengage_s))
    sig = {"model/theta_deg": model, "host/theta_deg": model - err,
           "error/theta_deg": err, "vss/engaged": (t < disengage_s).astype(float),
           "surfaces/elevator_cmd_deg": -3.0 + 0.0 * t + 1e-13 * np.sin(t),
           "surfaces/elevator_deg": -3.0 + 0.1 * np.sin(t)}
    return TimeHistory(t, sig, [], {})


def test_the_error_panel_is_scaled_to_the_engaged_part_and_says_what_it_clips():
    from vsim.outputs.report import draw_pitch_following

    th = _approach_like()
    fig = draw_pitch_following(th)
    err_ax = fig.axes[1]
    lo, hi = err_ax.get_ylim()
    engaged = th["error/theta_deg"][th["vss/engaged"] > 0.5]
    # the engaged error (-0.05 .. 0.16 deg) fills the panel; the 6 deg after it is clipped
    assert lo < engaged.min() and hi > engaged.max()
    assert hi - lo < 1.3 * np.ptp(engaged)
    note = [tx.get_text() for tx in err_ax.texts if "off scale" in tx.get_text()]
    assert note == ["disengaged (shaded): up to 5.99 deg, off scale"]  # the last sample, 6 deg


def test_a_long_run_has_a_zoom_beside_each_panel_on_its_largest_engaged_error():
    from vsim.outputs.report import ZOOM_WIDTH_S, draw_pitch_following

    fig = draw_pitch_following(_approach_like(spike_s=40.0))
    assert len(fig.axes) == 6  # theta, error, elevator, and each one's zoom
    zooms = fig.axes[3:]
    for z, full in zip(zooms, fig.axes[:3], strict=True):
        t0, t1 = z.get_xlim()
        assert t1 - t0 == pytest.approx(ZOOM_WIDTH_S) and 0.5 * (t0 + t1) == pytest.approx(
            40.0, abs=0.05)  # the spike: the largest engaged error, not the 6 deg after
        assert z.get_position().x0 > full.get_position().x1  # beside, not over
        # every sample of the window drawn, not the thinned trace
        assert len(z.get_lines()[0].get_xdata()) == pytest.approx(ZOOM_WIDTH_S * 30, abs=2)
    short = draw_pitch_following(_approach_like(50.0, 45.0, 20.0))
    assert len(short.axes) == 3  # 50 s: no zoom needed


def test_no_panel_reads_in_offset_notation_even_on_a_constant_trace():
    from vsim.outputs.report import draw_pitch_following

    fig = draw_pitch_following(_approach_like())
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.yaxis.get_offset_text().get_text() == ""
        labels = [tx.get_text() for tx in ax.get_yticklabels()]
        assert not any("e-" in lab or "e+" in lab for lab in labels), labels


def test_inline_svg_paths_keep_every_vertex_to_a_tenth_of_a_point():
    from vsim.core.figures import figure_html, new_figure

    fig = new_figure(4, 2)
    ax = fig.add_subplot()
    x = np.linspace(0.0, 10.0, 400)
    ax.plot(x, np.sin(x))
    import io

    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    full = max(re.findall(r' d="([^"]*)"', buf.getvalue()), key=len)
    short = max(re.findall(r' d="([^"]*)"', figure_html(fig, "sine")), key=len)
    a = np.array(re.findall(r"-?\d+\.?\d*", full), float)
    assert short.startswith("M") and short.count("l") == 1 and "L" not in short
    # relative steps after the first vertex: their running sum is every vertex
    b = np.array(re.findall(r"-?(?:\d+\.?\d*|\.\d+)", short), float).reshape(-1, 2)
    b = np.cumsum(b, axis=0).ravel()
    assert a.size == b.size > 100  # every vertex kept (of what matplotlib simplified to)
    np.testing.assert_allclose(b, a, atol=0.1 + 1e-9)
    assert len(short) < 0.45 * len(full)


def test_a_six_dof_run_in_turbulence_says_the_model_flew_the_hosts_air(tmp_path):
    """six_dof feeds the host's measured gust to the model (docs/six_dof.md): its report
    must not say the model does not see the gusts, as pitch-angle following's does."""
    th = ils_history(5.0)
    th.meta = replace(th.meta, vss_mode="six_dof",
                      wind={"speed_kt": 18.0, "from_deg": 30.0, "gust_kt": 30.0,
                            "turbulence": "milspec", "severity": "moderate", "w20_kt": 18.0})
    write_outputs(th, tmp_path, recording=False)
    note = (tmp_path / "report.html").read_text().split("id='turbulence'>")[1].split("</p>")[0]
    assert "the model flies the host's air" in note
    assert "does not see" not in note


def test_a_six_dof_report_says_what_its_axes_followed(tmp_path):
    """In six_dof the flap and throttle follow Fig. 11's quantities and the lateral model
    flies in the loop (docs/six_dof.md): the report must not call them "not followed" or
    "computed after the run", nor send the user to calibrate for Table I; pitch mode
    keeps CAL's wording."""
    th = ils_history(5.0)
    for side, k in (("model", 1.0), ("host", 0.98)):  # Fig. 11's pair: its section drawn
        th.signals[f"{side}/alpha_deg"] = k * 2.0 * np.sin(0.75 * th.t_s)
    lat = {"law": "explicit", "target": "T"}
    six = replace(th.meta, vss_mode="six_dof", six_dof={"lateral": lat}, table_i=None,
                  lat_law="feedback", lat="T", lat_gains=f"{DESIGNED_AT_START} (x)")
    for meta, out in ((six, tmp_path / "six"), (th.meta, tmp_path / "pitch")):
        th.meta = meta
        write_outputs(th, out, recording=False)
    six_html = (tmp_path / "six" / "report.html").read_text()
    pitch_html = (tmp_path / "pitch" / "report.html").read_text()
    assert "Responses not followed" not in six_html
    assert "Flight path and speed (Fig. 11)" in six_html
    assert "computed after the run" not in six_html
    assert "flies CAL's calibration manoeuvres" not in six_html
    assert "followed explicitly in the loop" in six_html
    assert "Responses not followed (Fig. 11)" in pitch_html
    assert "Flight path and speed" not in pitch_html
    assert "computed after the run" in pitch_html


def test_the_lateral_figures_zoom_is_on_its_largest_engaged_bank_error():
    """The lateral overlays zoom where the bank was followed worst, not where theta was
    (a new user's review: the failing lateral verdicts are p and phi)."""
    from vsim.outputs.report import ZOOM_WIDTH_S, draw_lateral, zoom_window

    th = _approach_like(spike_s=40.0)  # the theta spike at 40 s
    t = th.t_s
    phi_m = 5.0 * np.sin(0.1 * t)
    phi_err = 0.1 * np.sin(t) + 3.0 * np.exp(-((t - 80.0) / 0.5) ** 2)  # bank's at 80 s
    for q, m, e in (("phi_deg", phi_m, phi_err), ("p_deg_s", np.cos(t), 0.0 * t),
                    ("beta_deg", 0.0 * t, 0.0 * t), ("r_deg_s", 0.0 * t, 0.0 * t)):
        th.signals[f"model/{q}"], th.signals[f"host/{q}"] = m, m - e
    assert 0.5 * sum(zoom_window(th)) == pytest.approx(40.0, abs=0.05)
    assert 0.5 * sum(zoom_window(th, "phi_deg")) == pytest.approx(80.0, abs=0.05)
    fig = draw_lateral(th)
    zooms = [ax for ax in fig.axes if ax.get_title().startswith("zoom")]
    assert zooms and "bank" in zooms[0].get_title()
    t0, t1 = zooms[0].get_xlim()
    assert t1 - t0 == pytest.approx(ZOOM_WIDTH_S) and 0.5 * (t0 + t1) == pytest.approx(
        80.0, abs=0.05)


def _fig11_with_a_touchdown_spike(duration_s=120.0, disengage_s=100.0):
    """Fig. 11's quantities followed loosely while engaged; after the disengage the host's
    n_z kicks to 2.4 g at a touchdown and every other quantity runs off, as the main job's
    (its engaged n_z mismatch 0.37 g drawn on a 0-2.4 g axis was a flat line)."""
    t = np.arange(0.0, duration_s, 1.0 / 30.0)
    on = t < disengage_s
    wave = np.sin(0.7 * t)
    base = {"theta_deg": 2.0, "alpha_deg": 3.0, "gamma_deg": -3.0, "h_dot_fps": -11.0,
            "n_z_g": 0.0, "vt_fps": 206.0}
    amp = {"theta_deg": 2.0, "alpha_deg": 1.5, "gamma_deg": 1.0, "h_dot_fps": 4.0,
           "n_z_g": 0.15, "vt_fps": 8.0}
    after = {"theta_deg": 6.0, "alpha_deg": 12.0, "gamma_deg": 9.0, "h_dot_fps": 40.0,
             "n_z_g": 2.4, "vt_fps": 60.0}  # each far beyond its engaged range
    sig = {"vss/engaged": on.astype(float)}
    spike = np.exp(-((t - 110.0) / 0.3) ** 2)
    for q in base:
        model = base[q] + amp[q] * wave
        host = base[q] + 1.2 * amp[q] * np.sin(0.7 * t - 0.3)
        sig[f"model/{q}"], sig[f"host/{q}"] = model, np.where(on, host, host + after[q] * spike)
    return TimeHistory(t, sig, [], {})


def test_fig11s_panels_are_scaled_to_the_engaged_part_and_say_what_they_clip():
    """Each Fig. 11 panel's limits hold every engaged sample of model and host, and not the
    touchdown after the disengage; the note says how far that went (as the pitch error)."""
    from vsim.outputs.report import draw_fig11

    th = _fig11_with_a_touchdown_spike()
    fig = draw_fig11(th)
    on = th["vss/engaged"] > 0.5
    panels = [ax for ax in fig.axes if not ax.get_title().startswith("zoom")][:6]
    labels = [ax.get_ylabel() for ax in panels]
    # the model's n_z and the host's (less its trim) are increments from 1 g
    assert labels == ["theta, deg", "alpha, deg", "gamma, deg", "h-dot, ft/s",
                      "Delta n_z, g", "V, ft/s"]
    for ax, q in zip(panels, ("theta_deg", "alpha_deg", "gamma_deg", "h_dot_fps", "n_z_g",
                              "vt_fps"), strict=True):
        both = np.concatenate([th[f"model/{q}"][on], th[f"host/{q}"][on]])
        lo, hi = ax.get_ylim()
        assert lo < both.min() and hi > both.max(), q
        assert hi - lo < 1.3 * np.ptp(both), q  # filled by the engaged range
        peak = th[f"host/{q}"][~on].max()
        assert hi < peak, q  # the spike clipped, not drawn to scale
        note = [tx.get_text() for tx in ax.texts if "off scale" in tx.get_text()]
        unit = ax.get_ylabel().rsplit(", ", 1)[1]
        assert note == [f"disengaged (shaded): up to {peak:.3g} {unit}, off scale"], q


def _ils_approach(duration_s=120.0):
    """A long ILS run flown to the beam from 3 dots below (its largest deviation, 10 s),
    graded from the outer marker (30 s) to 200 ft (90 s) with its largest deviation, 0.7
    dots, at 60 s; 1.5 dots after 200 ft (100 s), outside the graded window."""
    base = ils_history(duration_s)
    t = base.t_s
    gs = (-3.0 * np.exp(-((t - 10.0) / 4.0) ** 2) + 0.7 * np.exp(-((t - 60.0) / 2.0) ** 2)
          + 1.5 * np.exp(-((t - 100.0) / 2.0) ** 2))
    extra = {"ils/gs_dev_dots": gs, "ils/height_ft": 1500.0 - 11.0 * t,
             "ils/gs_dev_ft": 20.0 * gs, "ils/vt_cmd_fps": np.full_like(t, 206.0),
             "host/vt_fps": 206.0 + 3.0 * np.sin(t), "ils/track_deg": np.sin(0.1 * t),
             "vss/engaged": (t < 110.0).astype(float)}
    events = [Event(0.0, "engage", ""), Event(30.0, "outer_marker", ""),
              Event(30.0, "gs_capture", ""), Event(90.0, "decision_height", ""),
              Event(110.0, "flare", ""), Event(110.0, "disengage", "")]
    return TimeHistory(t, {**{n: base[n] for n in base.names}, **extra}, events, base.meta)


def test_the_ils_figure_zooms_its_needles_and_overlays_on_the_graded_peak():
    """Beside the deviations and the height and speed overlays, a zoom on the largest
    glide-slope deviation of the window the ILS verdict grades (outer marker to 200 ft),
    not the capture from 3 dots below nor the 1.5 dots after 200 ft; the single traces
    keep the narrower width, so every panel's time axis stays under the one above."""
    from vsim.outputs.report import ZOOM_WIDTH_S, draw_ils

    fig = draw_ils(_ils_approach())
    zooms = [ax for ax in fig.axes if ax.get_xlim()[1] - ax.get_xlim()[0] < 2 * ZOOM_WIDTH_S]
    panels = [ax for ax in fig.axes if ax not in zooms]
    assert [ax.get_ylabel() for ax in panels][:5] == [
        "glide-slope\ndeviation, dots", "localizer\ndeviation, dots", "height, ft",
        "airspeed, ft/s", "track, deg"]
    assert len(zooms) == 4  # the two needles, height vs beam, airspeed vs command
    assert "glide-slope" in zooms[0].get_title() and "outer marker to 200 ft" in \
        zooms[0].get_title().replace("\n", " ")
    for z, ax in zip(zooms, panels, strict=False):
        t0, t1 = z.get_xlim()
        assert t1 - t0 == pytest.approx(ZOOM_WIDTH_S) and 0.5 * (t0 + t1) == pytest.approx(
            60.0, abs=0.05)
        box, full = z.get_position(), ax.get_position()
        assert box.x0 > full.x1 and box.y0 == pytest.approx(full.y0)  # beside its panel
    assert len({round(ax.get_position().x1, 6) for ax in panels}) == 1
    lo, hi = zooms[0].get_ylim()
    assert lo <= -1.0 and hi >= 1.0  # the needle's zoom read against its +/-1 dot lines


def test_a_needle_zoom_far_inside_its_dot_lines_is_scaled_to_its_trace():
    """A localizer held within 0.1 dot (the main job's: 0.11 dot max): drawn against its
    +/-1 dot lines its zoom was a flat line. Under a fifth of a dot (the pitch error's
    rule for the CAL bar) the zoom is scaled to the trace and the lines are written;
    the glide slope's 0.7 dots keeps them drawn."""
    from vsim.outputs.report import ZOOM_WIDTH_S, draw_ils

    th = _ils_approach()
    th.signals["ils/loc_dev_dots"] = 0.1 * np.cos(0.3 * th.t_s)
    fig = draw_ils(th)
    zooms = [ax for ax in fig.axes if ax.get_xlim()[1] - ax.get_xlim()[0] < 2 * ZOOM_WIDTH_S]
    gs, loc = zooms[:2]

    def dot_lines(z):
        return [ln for ln in z.get_lines() if list(ln.get_ydata()) in ([1, 1], [-1, -1])]

    assert len(dot_lines(gs)) == 2 and gs.get_ylim()[0] <= -1.0 <= 1.0 <= gs.get_ylim()[1]
    lo, hi = loc.get_ylim()
    assert not dot_lines(loc) and -0.2 < lo < -0.09 and 0.09 < hi < 0.2
    notes = [t.get_text() for t in loc.texts]
    assert notes == ["+/-1 dot off scale (max 0.1 dots)"], notes


def test_the_ils_zoom_stays_inside_the_graded_window_it_is_titled_for():
    """review37: the main job's peak sat at 200 ft (326.9 s), so the zoom ran 317-337 s and
    showed the needle at 0.97 dot below 200 ft under the title 'outer marker to 200 ft'.
    A peak at the graded window's end now has its zoom end there."""
    from vsim.outputs.report import ZOOM_WIDTH_S, ils_zoom

    th = _ils_approach()
    t = th.t_s
    th.signals["ils/gs_dev_dots"] = th["ils/gs_dev_dots"] + 0.9 * np.exp(
        -((t - 89.5) / 1.0) ** 2)  # the graded peak half a second before 200 ft (90 s)
    (t0, t1), why = ils_zoom(th, ["ils/gs_dev_dots"])
    assert "outer marker to 200 ft" in why
    assert t1 == pytest.approx(90.0, abs=0.05) and t1 - t0 == pytest.approx(ZOOM_WIDTH_S)


def test_the_control_figure_zooms_its_overlays_on_the_largest_servo_gap():
    """The pilot's commands with what the airplane flew and each surface's command with
    its position get a zoom, on the largest engaged command-minus-position gap (the
    rudder's at 70 s, not the 5 deg after the disengage), the surface named; a single
    trace does not, its panel as narrow as the others."""
    from vsim.outputs.report import ZOOM_WIDTH_S, draw_controls

    t = np.arange(0.0, 120.0, 1.0 / 30.0)
    on = t < 100.0
    wave = np.sin(0.9 * t)
    sig = {"vss/engaged": on.astype(float), "pilot/remnant_lb": np.cos(7.0 * t),
           "pilot/theta_cmd_deg": 2.0 * wave, "host/theta_deg": 1.9 * np.sin(0.9 * t - 0.2)}
    for s, k in (("elevator", -3.0), ("aileron", 4.0), ("rudder", 2.0)):
        sig[f"surfaces/{s}_cmd_deg"] = k * wave
        sig[f"surfaces/{s}_deg"] = k * 0.98 * wave
    sig["surfaces/rudder_deg"] = (sig["surfaces/rudder_deg"]
                                  - 1.5 * np.exp(-((t - 70.0) / 0.5) ** 2)
                                  - 5.0 * np.exp(-((t - 110.0) / 0.5) ** 2))
    fig = draw_controls(TimeHistory(t, sig, [], {}))
    zooms = [ax for ax in fig.axes if ax.get_xlim()[1] - ax.get_xlim()[0] < 2 * ZOOM_WIDTH_S]
    panels = [ax for ax in fig.axes if ax not in zooms]
    by_y = {round(ax.get_position().y0, 6): ax.get_ylabel() for ax in panels}
    assert sorted(by_y[round(z.get_position().y0, 6)] for z in zooms) == [
        "aileron, deg", "elevator, deg", "rudder, deg", "theta command, deg"]
    assert "remnant, lb" in by_y.values()  # drawn, not zoomed
    title = zooms[0].get_title().replace("\n", " ")
    assert title.startswith("zoom 60-80 s:") and "rudder command - position" in title
    for z in zooms:
        t0, t1 = z.get_xlim()
        assert 0.5 * (t0 + t1) == pytest.approx(70.0, abs=0.05)
    assert len({round(ax.get_position().x1, 6) for ax in panels}) == 1


@pytest.mark.parametrize("height_in", [4.0, 20.0])
def test_a_figure_title_keeps_clear_of_the_note_under_it(height_in):
    """The title sits a fixed distance below the figure's top, the control activity's
    "not drawn" note under it, on a short figure and on a tall one alike (on a 20 in
    stack matplotlib's default title, 2 % of the height down, covered the note)."""
    from vsim.core.figures import new_figure
    from vsim.outputs.report import NOTE_TOP_IN, _finish

    fig = new_figure(9.5, height_in)
    ax = fig.subplots(1, 1)
    note = fig.text(0.5, 1.0 - NOTE_TOP_IN / height_in, "not drawn: x 0, y 1", ha="center",
                    va="top", fontsize=7)
    _finish(fig, [ax], "Control activity")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    title_box = fig._suptitle.get_window_extent(renderer)
    note_box = note.get_window_extent(renderer)
    assert title_box.y0 > note_box.y1  # the title wholly above the note
    assert fig.bbox.y1 - title_box.y1 < 0.15 * fig.dpi  # near the top on either height


def test_the_lateral_zoom_marks_a_restart_inside_its_window():
    """The zoom beside a long closed-loop run's lateral panels shows the model's jump at a
    restart as the full panel does: with its dotted line (the main job's bank zoom,
    88-108 s, holds the restart at 100 s)."""
    from dataclasses import replace as dc_replace

    from vsim.outputs.report import draw_lateral

    th = _approach_like(duration_s=120.0, disengage_s=110.0)
    t = th.t_s
    for q in ("phi_deg", "p_deg_s", "beta_deg", "r_deg_s"):
        th.signals[f"model/{q}"] = np.sin(t) + 3.0 * np.exp(-((t - 70.0) / 2.0) ** 2)
        th.signals[f"host/{q}"] = np.sin(t)
    th.meta = dc_replace(th.meta, lateral_restart_s=20.0, lat_law="feedback")
    fig = draw_lateral(th)
    zooms = [ax for ax in fig.axes if ax.get_xlim()[1] - ax.get_xlim()[0] < 30.0]
    assert len(zooms) == 4  # the four lateral panels' (no surfaces in this history)
    for z in zooms:
        lo, hi = z.get_xlim()
        (line,) = (ln for ln in z.get_lines() if ln.get_gid() == "restart")
        x = np.asarray(line.get_xdata())
        inside = sorted({v for v in x[np.isfinite(x)] if lo <= v <= hi})
        assert inside == pytest.approx([60.0, 80.0])


def test_the_lateral_figure_marks_where_the_model_restarted_from_the_host():
    """A closed-loop run's lateral model restarts from the host every 20 s (its trace
    jumps there by design): each lateral panel gets a dotted line at 20, 40, ... s, the
    legend and the caption say why (a new user's review took the jumps for a fault)."""
    from dataclasses import replace as dc_replace

    from vsim.outputs.report import _sections, draw_lateral, restart_times

    th = _approach_like(duration_s=60.0, disengage_s=59.0)
    t = th.t_s
    for q in ("phi_deg", "p_deg_s", "beta_deg", "r_deg_s"):
        th.signals[f"model/{q}"], th.signals[f"host/{q}"] = np.sin(t), np.sin(t) + 0.01
    th.meta = dc_replace(th.meta, lateral_restart_s=20.0, lat_law="feedback",
                         lateral_reference="target T, ...")
    assert list(restart_times(th)) == pytest.approx([20.0, 40.0])  # 60 s: t ends at 59.97
    fig = draw_lateral(th)
    panels = [ax for ax in fig.axes if not ax.get_title().startswith("zoom")][:4]
    for ax in panels:
        (line,) = (line for line in ax.get_lines() if line.get_gid() == "restart")
        x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        drawn = np.isfinite(x) & np.isfinite(y)
        assert sorted(set(x[drawn])) == pytest.approx([20.0, 40.0])
        assert line.get_transform() == ax.get_xaxis_transform()  # the panel's whole height
        assert sorted(set(y[drawn])) == [0.0, 1.0]
        assert np.isnan(x[2::3]).all()  # each vertical apart: none joined to the next
    labels = panels[0].get_legend_handles_labels()[1]
    assert "model restarted from the host" in labels
    caption = next(c for name, _, c, _ in _sections(th, None) if name.startswith("Lateral"))
    assert "every 20 s (dotted lines)" in caption
    th.meta = dc_replace(th.meta, lateral_restart_s=None)  # open loop: no line, no words
    assert len(restart_times(th)) == 0
    caption = next(c for name, _, c, _ in _sections(th, None) if name.startswith("Lateral"))
    assert "dotted" not in caption


def _every_figure_history(duration_s=90.0):
    """A run that draws every report figure with a legend, each trace sweeping its panel's
    whole height all the time (a legend inside any panel would lie on it): pitch with the
    elevator, Fig. 11, lateral with the restarts, the ILS's height and speed against
    their references, the control activity's pairs and VSS parts."""
    from dataclasses import replace as dc_replace

    t = np.arange(0.0, duration_s, 1.0 / 30.0)
    wave = np.sin(2.3 * t) * (1.0 + 0.2 * np.sin(0.05 * t))
    sig = {"vss/engaged": (t < duration_s - 10.0).astype(float)}
    for i, q in enumerate(LONG_Q + ("beta_deg", "p_deg_s", "r_deg_s", "phi_deg")):
        model = (1.0 + i) * wave
        sig[f"model/{q}"], sig[f"host/{q}"] = model, 0.97 * model + 0.01 * np.cos(t)
    sig.update({
        "surfaces/elevator_cmd_deg": wave, "surfaces/elevator_deg": 0.98 * wave,
        "surfaces/aileron_cmd_deg": wave, "surfaces/aileron_deg": 0.9 * wave,
        "surfaces/rudder_deg": -0.5 * wave,
        "ils/gs_dev_dots": 1.5 * wave, "ils/height_ft": 800.0 + 30.0 * wave,
        "ils/gs_dev_ft": 30.0 * np.cos(2.3 * t), "ils/vt_cmd_fps": 206.0 + 0.0 * t,
        "pilot/throttle": 0.6 + 0.1 * wave, "vss/host_throttle": 0.6 + 0.09 * wave,
        "pilot/theta_cmd_deg": 1.02 * sig["host/theta_deg"],
        "vss/elevator_ff_deg": wave, "vss/elevator_fb_deg": -wave,
        "vss/aileron_ff_deg": wave, "vss/rudder_fb_deg": -wave,
    })
    th = TimeHistory(t, sig, [Event(5.0, "gs_capture", "glide slope captured")], {})
    th.meta = dc_replace(th.meta, lateral_restart_s=20.0, lat_law="feedback",
                         lateral_reference="target T, ...")
    return th


def _legend_boxes(fig):
    """(legend, its box in pixels) of every axes' and figure legend of a drawn figure."""
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    return [(leg, leg.get_window_extent(renderer)) for leg in legends + list(fig.legends)]


def _assert_legends_cover_no_trace(fig, what):
    """Each legend lies outside every panel, or where a panel has no data point of its
    traces (every vertex drawn, in pixels), and inside the figure."""
    fig.canvas.draw()
    boxes = _legend_boxes(fig)
    assert boxes, f"{what}: no legend to check"
    for leg, box in boxes:
        texts = [tx.get_text() for tx in leg.get_texts()]
        assert fig.bbox.x0 - 1 <= box.x0 and box.x1 <= fig.bbox.x1 + 1, (what, texts)
        assert fig.bbox.y0 - 1 <= box.y0 and box.y1 <= fig.bbox.y1 + 1, (what, texts)
        for ax in fig.axes:
            if not box.overlaps(ax.bbox):
                continue
            for line in ax.get_lines():
                xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
                xy = xy[np.isfinite(xy).all(axis=1)]
                shown = ((xy[:, 0] >= ax.bbox.x0) & (xy[:, 0] <= ax.bbox.x1)
                         & (xy[:, 1] >= ax.bbox.y0) & (xy[:, 1] <= ax.bbox.y1))
                under = ((xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1)
                         & (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1))
                assert not (shown & under).any(), (
                    f"{what}: legend {texts} covers {int((shown & under).sum())} points of "
                    f"{line.get_label()!r} in the panel {ax.get_ylabel()!r}")


def test_no_legend_of_the_report_covers_a_trace():
    """Every report figure's legends sit outside the panels (above each, in the gap a
    shared time axis leaves), never on the data (the review: the lateral legend over
    beta's first seconds, control activity's over the throttle)."""
    from vsim.outputs.report import _sections, fit_to_pixels, unlabelled_x_axes_as_lines

    th = _every_figure_history()
    drawn = 0
    for name, draw, _, _ in _sections(th, 0.5):
        fig = draw()
        if fig is None:
            continue
        fit_to_pixels(fig, fig.dpi)  # as the report draws it
        unlabelled_x_axes_as_lines(fig)
        _assert_legends_cover_no_trace(fig, name)
        drawn += 1
    assert drawn == 5  # pitch, Fig. 11, lateral, ILS, controls: each with its legends


def test_the_bode_figure_has_one_legend_clear_of_its_panels():
    from test_freq import _roll_sweep_history

    from vsim.analysis.freq import analyse_history
    from vsim.outputs.freq_figures import draw_bode

    fig = draw_bode(analyse_history(_roll_sweep_history(lateral_in_loop=True)))
    _assert_legends_cover_no_trace(fig, "Bode")
    assert len(_legend_boxes(fig)) == 1  # one for the figure, every entry once
    for _, box in _legend_boxes(fig):
        assert not any(box.overlaps(ax.bbox) for ax in fig.axes)


def _table_rows(text, table_id):
    """The cells of each body row of the report's table ``table_id``, tags stripped."""
    table = text.split(f"id='{table_id}'")[1].split("</table>")[0]
    body = table.split("<tbody>")[1]
    return [[html.unescape(re.sub(r"<[^>]+>", "", c)).strip()
             for c in re.findall(r"<td[^>]*>(.*?)</td>", row, re.S)]
            for row in re.findall(r"<tr>(.*?)</tr>", body, re.S)]


def test_all_metrics_gives_each_its_words_unit_and_the_digits_that_matter(tmp_path):
    """The "All metrics" table: the name in words (its group said first), the value to
    three significant digits, the unit from the name's suffix, the key beside it."""
    from vsim.outputs.report import build_report

    metrics = {"theta_error_rms_deg": 0.0424531, "after_disengage/q_error_max_deg_s": 7.03187,
               "stick_rate_rms_in_s": 1.99961, "touchdown_x_ft": 4766.21,
               "gs_dev_rms_dots": 0.116812, "engaged_to_s": 340.333, "verdicts_unjudged": 2,
               "identified_tau_r_s": 1.002, "standard_pass": True, "bank_max_deg": None,
               "identified_phi_beta_ratio": 1.18623}
    build_report(step_history(), tmp_path, rows=[], metrics=metrics)
    rows = {r[3]: r[:3] for r in _table_rows((tmp_path / "report.html").read_text(),
                                             "all-metrics")}
    assert set(rows) == set(metrics)
    assert rows["theta_error_rms_deg"] == ["theta error rms", "0.0425", "deg"]
    assert rows["after_disengage/q_error_max_deg_s"] == [
        "after the disengage: q error max", "7.03", "deg/s"]
    assert rows["stick_rate_rms_in_s"] == ["stick rate rms", "2.00", "in/s"]  # not seconds
    assert rows["touchdown_x_ft"] == ["touchdown x", "4,766", "ft"]
    assert rows["gs_dev_rms_dots"] == ["glide-slope deviation rms", "0.117", "dots"]
    assert rows["engaged_to_s"] == ["engaged to", "340", "s"]
    assert rows["verdicts_unjudged"] == ["verdicts unjudged", "2", ""]  # a count, whole
    assert rows["identified_tau_r_s"] == ["identified tau_R", "1.00", "s"]
    assert rows["standard_pass"] == ["standard pass", "yes", ""]
    assert rows["bank_max_deg"] == ["bank max", "\u2013", "deg"]  # not flown
    assert rows["identified_phi_beta_ratio"] == ["identified phi/beta ratio", "1.19", ""]


def test_the_run_table_gives_angles_in_degrees_and_each_fields_unit(tmp_path):
    """The trim's surfaces were printed in JSBSim's radians (elevator_rad -0.06184): the
    Run table gives degrees, a field's unit in its own column, a record's with each entry."""
    from vsim.outputs.report import build_report

    th = step_history()
    trim = {"alpha_deg": 2.483, "elevator_rad": -0.06184, "aileron_rad": -0.01107,
            "throttle": 0.5707, "thrust_lbf": 1620.0, "gear_down": True}
    pilot = {"pitch_gain_in_per_rad": 27.21, "roll_gain_deg_per_rad": 104.8,
             "start": {"h_ft": 2488.0, "gamma_rad": -0.05236}}
    feel = {"in_per_g": 8.0, "lb_per_in": 12.5}
    th.meta = replace(th.meta, trim=trim, pilot=pilot, feel=feel)
    build_report(th, tmp_path, rows=[], metrics={})
    text = (tmp_path / "report.html").read_text()
    rows = {r[0]: r[1:] for r in _table_rows(text, "run")}
    assert all(len(r) == 2 for r in rows.values())  # value and unit in every row
    assert rows["dt_s"][1] == "s" and rows["duration_s"] == ["20", "s"]
    assert rows["samples"][1] == "" and rows["seed"] == ["1", ""]
    got = rows["trim"][0]
    assert "_rad" not in got and "rad" not in got.split()
    assert f"elevator {math.degrees(-0.06184):.4g} deg" in got  # -3.543 deg
    assert f"aileron {math.degrees(-0.01107):.4g} deg" in got
    assert "alpha 2.483 deg" in got and "thrust 1620 lbf" in got and "gear_down yes" in got
    # a gain per radian is no angle: its name and value stay; a nested angle converts
    assert "pitch_gain 27.21 in/rad" in rows["pilot"][0]
    assert "roll_gain 104.8 deg/rad" in rows["pilot"][0]
    assert "in_per_g 8 in/g" in rows["feel"][0] and "lb_per_in 12.5 lb/in" in rows["feel"][0]
    assert f"gamma {math.degrees(-0.05236):.4g} deg" in rows["pilot"][0]
