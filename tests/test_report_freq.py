"""The report's frequency-response section (vsim.outputs.report.frequency_section_html)."""

import numpy as np
from scipy import signal

from vsim.core.history import TimeHistory
from vsim.core.run_meta import RunMeta
from vsim.outputs.report import build_report, frequency_section_html
from vsim.sim.inputs import Multisine

DT_S = 1.0 / 30.0
SPEC = {"type": "multisine", "amplitude": 0.5, "w_min_rad_s": 0.1, "w_max_rad_s": 10.0,
        "n": 12, "period_s": 63.0, "t_s": 0.0, "duration_s": 189.0}


def _run(t_end_s=190.0, delay_steps=1, engaged=True):
    """A synthetic pitch sweep: host = model delayed ``delay_steps`` rows."""
    ms = Multisine(0.5, w_min_rad_s=0.1, w_max_rad_s=10.0, n=12, period_s=63.0,
                   duration_s=189.0)
    t = np.arange(0.0, t_end_s, DT_S)
    u = ms.sample(t)
    _, theta, _ = signal.lsim(signal.lti([4.0], [1.0, 2.8, 4.0, 0.0]), u, t)
    _, q, _ = signal.lsim(signal.lti([4.0], [1.0, 2.8, 4.0]), u, t)
    sig = {"pilot/computer_elevator_deg": u, "vss/engaged": np.ones_like(t) * engaged}
    for name, y in (("theta_deg", theta), ("q_deg_s", q)):
        sig[f"model/{name}"] = y
        sig[f"host/{name}"] = np.concatenate((np.zeros(delay_steps), y[:-delay_steps]))
    sig["host/theta_dot_deg_s"] = sig["host/q_deg_s"]  # wings level: the Euler rate is q
    meta = RunMeta(scenario="synthetic_sweep.toml", dt_s=DT_S,
                   inputs={"computer_elevator_deg": SPEC})
    return TimeHistory(t, sig, [], meta, True, None)


def test_a_sweep_gets_the_section_with_its_numbers():
    text = frequency_section_html(_run())
    assert "<h2 id='frequency-response'>Frequency response</h2>" in text
    assert "MUAD bar (theta, theta-dot): PASS" in text
    assert text.count('<td class="pass">PASS</td>') == 2
    assert "<svg" in text and "MUAD envelope (MIL-STD-1797A)" in text
    assert ">33.3<" in text  # a row of 30 Hz: 33.3 ms of added delay, as measured


def test_a_run_cut_short_is_not_judged():
    text = frequency_section_html(_run(t_end_s=150.0))
    assert "MUAD bar (theta, theta-dot): not judged" in text
    assert "PASS" not in text
    assert text.count('<td class="na">not judged</td>') == 2


def test_no_sweep_no_section(tmp_path):
    th = _run()
    th.meta = RunMeta(scenario="x.toml", dt_s=DT_S, inputs={"computer_elevator_deg": 1.0})
    assert frequency_section_html(th) == ""
    page = build_report(_run(), tmp_path, metrics={}, rows=[]).read_text(encoding="utf-8")
    assert "id='freq-table'" in page


def _written(tmp_path, th):
    """``th`` written as a run folder (no recording): its report and its judged rows."""
    from vsim.analysis.metrics import read_verdict_rows
    from vsim.outputs.write import write_outputs

    write_outputs(th, tmp_path, recording=False)
    return (tmp_path / "report.html").read_text(), read_verdict_rows(tmp_path)


def _banner(html):
    return html.split("id='overall'>", 1)[1].split("</div>", 1)[0]


def test_a_sweep_cut_short_is_not_every_bar_met(tmp_path):
    # the review's `vsim run freq_pitch.toml --duration 30`: the time-domain bars met,
    # the MUAD bars not judged (record 0-189 s); the banner said "every bar met (2 of 2)"
    html, rows = _written(tmp_path, _run(t_end_s=30.0))
    muad = {r["metric"]: r for r in rows if r["metric"].endswith("_muad")}
    assert set(muad) == {"theta_muad", "q_muad"}
    assert {r["status"] for r in muad.values()} == {"not judged"}
    assert all("before the sweep's record" in r["reason"] for r in muad.values())
    banner = _banner(html)
    assert "every bar met" not in banner and "banner ok" not in html.split("id='overall'")[0]
    assert "2 not judged" in banner
    assert "not judged: theta_muad, q_muad (the run ends at 30.0 s" in banner
    from vsim.analysis.metrics import verdict_counts

    assert verdict_counts(rows)["not judged"] == 2
    # the flat counts a campaign summary reads hold them too
    import json

    flat = json.loads((tmp_path / "metrics.json").read_text())["metrics"]
    time_domain = [r for r in rows if not r["metric"].endswith("_muad")]
    assert flat["verdicts_unjudged"] == verdict_counts(time_domain)["not judged"] + 2
    assert flat["verdicts_failed"] == verdict_counts(rows)["not met"]


def test_a_whole_sweep_counts_its_muad_bars_as_met(tmp_path):
    html, rows = _written(tmp_path, _run())
    from vsim.analysis.metrics import verdict_counts

    muad = [r for r in rows if r["metric"].endswith("_muad")]
    assert [r["status"] for r in muad] == ["met", "met"]
    time_domain = [r for r in rows if not r["metric"].endswith("_muad")]
    assert verdict_counts(rows)["met"] == verdict_counts(time_domain)["met"] + 2
    assert _banner(html).startswith("Verdict: every bar met")
