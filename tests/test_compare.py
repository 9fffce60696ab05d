"""vsim compare: two runs' setup differences, verdicts and metrics side by side."""

import json
import re

import pytest

from vsim.analysis.compare import (
    compare_runs,
    format_comparison,
    load_run_metrics,
    setup_differences,
)
from vsim.cli.main import main
from vsim.core.paths import scenarios_dir
from vsim.outputs.run_folder import run_scenario_to_dir


def _metrics(value, passed, seed=1, gains=-10.0, extra=None):
    return {
        "vsim_version": "0.2.0", "complete": True, "failure": None,
        "verdicts": [
            {"metric": "theta_error_max_deg", "value": value, "unit": "deg", "bar_cal": None,
             "bar_part60": 1.5, "passed": passed},
            {"metric": "theta_error_rms_deg", "value": value / 4, "unit": "deg", "passed": None},
        ],
        "metrics": {"theta_error_max_deg": value, "theta_error_rms_deg": value / 4,
                    "standard_pass": True, "after_input/theta_error_max_deg": value,
                    **(extra or {})},
        "meta": {"scenario_name": "ils_standard", "long": "F", "lat": "T", "seed": seed,
                 "aircraft": "B26", "wall_s": 1.0 + seed, "gains": {"k_theta": gains}},
    }


def test_differences_verdicts_and_metrics():
    a, b = _metrics(1.2, True), _metrics(1.8, False, seed=2, gains=-12.0)
    c = compare_runs(a, b)
    # the setup: the seed and the nested gain, never the wall time
    assert setup_differences(a["meta"], b["meta"]) == c["setup"] == [
        {"key": "gains.k_theta", "a": -10.0, "b": -12.0}, {"key": "seed", "a": 1, "b": 2}]
    # a verdict with a bar, pass -> fail; the rms without a bar is not a verdict
    (v,) = c["verdicts"]
    assert (v["metric"], v["bar"], v["a_verdict"], v["b_verdict"], v["changed"]) == (
        "theta_error_max_deg", 1.5, "pass", "fail", True)
    m = {r["metric"]: r for r in c["metrics"]}
    assert m["theta_error_max_deg"]["delta"] == pytest.approx(0.6)
    assert m["theta_error_max_deg"]["relative"] == pytest.approx(0.5)
    assert "standard_pass" not in m  # equal facts are not listed
    assert "after_input/theta_error_max_deg" not in m  # windows only with all_metrics
    assert "after_input/theta_error_max_deg" in {
        r["metric"] for r in compare_runs(a, b, all_metrics=True)["metrics"]}
    text = format_comparison(c, "runs/a", "runs/b", changed_only=True)
    assert "pass -> fail  <-- changed" in text
    assert re.search(r"^  seed +1  ->  2$", text, re.M)
    assert "vsim 0.2.0, complete" in text
    assert "+0.6" in text and "+50.0 %" in text


def test_a_metric_only_one_run_has_and_a_zero_base():
    a = _metrics(0.0, True, extra={"gs_dev_rms_dots": 0.1})
    b = _metrics(0.3, True)
    m = {r["metric"]: r for r in compare_runs(a, b)["metrics"]}
    assert m["theta_error_max_deg"]["relative"] is None  # no percent of zero
    assert m["gs_dev_rms_dots"]["b"] is None and m["gs_dev_rms_dots"]["delta"] is None


def test_bad_inputs_are_one_line_errors(tmp_path, capsys):
    assert main(["compare", str(tmp_path / "nowhere"), str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "nowhere/metrics.json: no metrics.json here" in err
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "metrics.json").write_text("{not json")
    assert main(["compare", str(bad), str(bad)]) == 2
    assert "not readable as JSON" in capsys.readouterr().err
    (bad / "metrics.json").write_text("[1, 2]")
    with pytest.raises(Exception, match="not a run's metrics"):
        load_run_metrics(bad)


@pytest.mark.slow
def test_two_real_runs_differ_in_the_seed_alone(tmp_path, capsys):
    """Two runs of the same short scenario, seeds 1 and 2: the setup differs in the seed
    (and what the seed draws) and nothing of the configuration; every delta is B - A."""
    path = scenarios_dir() / "ils_standard.toml"
    for seed in (1, 2):
        run_scenario_to_dir(path, tmp_path / f"s{seed}",
                            {"seed": seed, "duration_s": 8.0, "recording": False,
                             "report": False})
    assert main(["compare", str(tmp_path / "s1"), str(tmp_path / "s2"), "--json"]) == 0
    c = json.loads(capsys.readouterr().out)
    keys = {d["key"] for d in c["setup"]}
    assert "seed" in keys and not keys & {"long", "lat", "aircraft", "scenario_name"}
    a = json.loads((tmp_path / "s1" / "metrics.json").read_text())["metrics"]
    b = json.loads((tmp_path / "s2" / "metrics.json").read_text())["metrics"]
    for m in c["metrics"]:
        if m["delta"] is not None:
            assert m["delta"] == pytest.approx(b[m["metric"]] - a[m["metric"]], abs=1e-12)
    assert any(m["delta"] for m in c["metrics"])  # turbulence and remnant differ


def test_which_loop_flew_a_run_is_no_setup_difference():
    """The compiled and the Python loop give the same bits: not a difference to list."""
    a = {"seed": 1, "loop": "python", "wall_s": 1.0}
    b = {"seed": 1, "loop": "compiled", "wall_s": 0.3}
    assert setup_differences(a, b) == []
    assert setup_differences(a, {**b, "seed": 2}) == [{"key": "seed", "a": 1, "b": 2}]


def test_a_designed_number_differs_only_beyond_its_tolerance():
    """Solver noise in a design (the pilot's phase margin met to 1e-9) is no setup
    difference; a real change of the same number, or of an input, is (DESIGN_REL_TOL)."""
    from vsim.analysis.compare import DESIGN_REL_TOL

    a = {"pilot": {"pitch_phase_margin_deg": 50.0000002402, "pitch_gain": 0.5},
         "gains": {"phase_margin_deg": 45.0}, "duration_s": 366.0}
    b = {"pilot": {"pitch_phase_margin_deg": 50.0000001785, "pitch_gain": 0.5},
         "gains": {"phase_margin_deg": 45.0 * (1 + 0.5 * DESIGN_REL_TOL)},
         "duration_s": 366.0 * (1 + 0.5 * DESIGN_REL_TOL)}  # an input: exact
    assert setup_differences(a, b) == [{"key": "duration_s", "a": 366.0,
                                        "b": b["duration_s"]}]
    b["pilot"]["pitch_gain"] = 0.5 * (1 + 3 * DESIGN_REL_TOL)  # a gain the pilot adapted
    assert [d["key"] for d in setup_differences(a, b)] == ["duration_s", "pilot.pitch_gain"]
    text = format_comparison(compare_runs({"meta": a, "metrics": {}},
                                          {"meta": b, "metrics": {}}), "A", "B")
    assert f"within {DESIGN_REL_TOL:g} relative count as the same" in text


def test_a_derived_rows_fields_are_recorded_and_compared():
    """``BASE@zeta_sp=0.35``: the run's metadata holds the row's zeta_sp, stick gradients
    and frequency, so vsim compare shows ``long_zeta_sp  0.7 -> 0.35`` (seed 001 Table II)."""
    from vsim.sim.runner import prepare
    from vsim.sim.scenario import load_scenario
    from vsim.targets.c5a import long_config

    base = long_config("BASE")
    metas = [prepare(load_scenario(scenarios_dir() / "long_step_case5.toml", aircraft="linear",
                                   long=name)).meta.to_json_dict()
             for name in ("BASE", "BASE@zeta_sp=0.35")]
    assert metas[0]["long_zeta_sp"] == base.zeta_sp
    assert metas[0]["long_stick_force_lb_per_g"] == base.stick_force_lb_per_g
    assert metas[0]["long_stick_travel_in_per_g"] == base.stick_travel_in_per_g
    diff = {d["key"]: (d["a"], d["b"]) for d in setup_differences(*metas)}
    assert diff["long_zeta_sp"] == (base.zeta_sp, 0.35)
    assert "long_f_nsp_cps" not in diff and "long_stick_force_lb_per_g" not in diff
