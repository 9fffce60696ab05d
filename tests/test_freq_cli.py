"""vsim freq: a run folder's sweep analysed, and bad input refused in one line (exit 2)."""

import json

import numpy as np

from vsim.cli.main import main
from vsim.core.history import TimeHistory
from vsim.sim.inputs import Multisine


def _sweep_run(tmp_path, delay_steps=0, t_end_s=190.0):
    ms = {"type": "multisine", "amplitude": 1.0, "w_min_rad_s": 0.1, "w_max_rad_s": 10.0,
          "n": 12, "period_s": 63.0, "duration_s": 189.0}
    sig = Multisine(1.0, 0.1, 10.0, n=12, period_s=63.0, duration_s=189.0)
    t = np.arange(0.0, t_end_s, 1 / 120)
    u = sig.sample(t)
    model = np.cumsum(u) / 120
    host = np.concatenate((np.zeros(delay_steps), model[: t.size - delay_steps]))
    th = TimeHistory(t, {"pilot/computer_elevator_deg": u, "model/theta_deg": model,
                         "host/theta_deg": host, "vss/engaged": np.ones(t.size)},
                     meta={"inputs": {"computer_elevator_deg": ms}})
    th.save(tmp_path)
    return tmp_path


def test_freq_writes_json_and_figure(tmp_path, capsys):
    run = _sweep_run(tmp_path, delay_steps=3)  # 25 ms
    assert main(["freq", str(run), "--figure", "svg"]) == 0
    out = capsys.readouterr().out
    data = json.loads((run / "freq.json").read_text())
    theta = data["quantities"]["theta_deg"]
    assert abs(theta["added_delay_ms"] - 25.0) < 2.0
    assert theta["muad"]["covered"] and theta["muad"]["coherence_min"] > 0.99
    assert (run / "figures" / "freq_bode.svg").is_file()
    assert "theta_deg" in out and "MUAD bar" in out


def test_freq_refuses_a_run_without_a_sweep(tmp_path, capsys):
    t = np.arange(0.0, 10.0, 0.1)
    TimeHistory(t, {"host/theta_deg": t}, meta={"inputs": {"stick_in": 1.0}}).save(tmp_path)
    assert main(["freq", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no chirp or multisine input" in err


def test_freq_refuses_a_folder_without_history(tmp_path, capsys):
    assert main(["freq", str(tmp_path)]) == 2
    assert "no history.parquet" in capsys.readouterr().err


def test_freq_on_a_run_cut_short_says_why_once_and_draws_a_note(tmp_path, capsys):
    # the review: "NOT JUDGED: not judged: the run ends at ..." on every line, NaN figures
    # and a Bode figure of empty panels on matplotlib's default axes
    run = _sweep_run(tmp_path, t_end_s=30.0)
    assert main(["freq", str(run), "--figure", "svg"]) == 0  # a verdict, not an error
    out = capsys.readouterr().out
    assert out.count("the run ends at 30.0 s") == 1
    assert "not judged: not judged" not in out.lower() and "nan" not in out
    assert "theta_deg  no estimate  NOT JUDGED: the note above" in out
    assert out.strip().splitlines()[-1] == "MUAD bar (theta_deg, q_deg_s): NOT JUDGED"
    from vsim.analysis.freq import analyse_history
    from vsim.outputs.freq_figures import draw_bode

    fig = draw_bode(analyse_history(TimeHistory.load(run)))
    notes = [[t.get_text() for t in ax.texts] for ax in fig.axes]
    assert notes[0] and notes[0][0].replace("\n", " ").startswith(
        "not judged: the run ends at 30.0 s")
    assert all(n == ["no estimate"] for n in notes[1:])  # phase, mismatch, coherence
    assert len(fig.axes[0].get_yticks()) == 0  # no default +/-0.04 scale on nothing
