"""Campaign planning as pure functions: run ids, matrix expansion, reuse, batches, digests.

No Dask cluster starts here (tests/test_campaign.py and tests/test_campaign_scheduler.py
keep the end-to-end cluster passes); each function is given its inputs and checked
against the rule its docstring states.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import pytest

from vsim.campaign.execute import (
    PlannedRun,
    RunOutcome,
    RunSpec,
    batch_size,
    expand_runs,
    make_run_id,
    reusable,
    run_inputs,
    split_plan,
)


def test_a_run_id_names_the_configurations_the_file_stem_and_the_seed():
    assert make_run_id("F", "T", Path("/a/b/ils_standard.toml"), 2) == "F-T__ils_standard__s2"
    # the folder is not in the id: two files of one name collide (load_campaign refuses)
    assert make_run_id("D", "W", Path("/x/s.toml"), 0) == make_run_id("D", "W", Path("s.toml"), 0)


def test_a_block_expands_long_by_lat_by_seed_in_that_order():
    scen = Path("/c/scen.toml")
    runs = expand_runs(["D", "F"], ["T", "W"], scen, [3, 1], aircraft="linear",
                       duration_s=30.0, recording=False, report=True)
    assert [(r.long, r.lat, r.seed) for r in runs] == [
        ("D", "T", 3), ("D", "T", 1), ("D", "W", 3), ("D", "W", 1),
        ("F", "T", 3), ("F", "T", 1), ("F", "W", 3), ("F", "W", 1)]
    assert [r.run_id for r in runs] == [make_run_id(r.long, r.lat, scen, r.seed) for r in runs]
    assert all(r.scenario == str(scen) and r.aircraft == "linear" and r.duration_s == 30.0
               and r.recording is False and r.report is True for r in runs)
    # the defaults of a spec when the campaign gives none
    (only,) = expand_runs(["F"], ["T"], scen, [1])
    assert (only.aircraft, only.duration_s, only.recording, only.report) == (
        None, None, True, True)


def _spec(run_id: str) -> RunSpec:
    return RunSpec(run_id, "/c/scen.toml", "F", "T", 1)


def _prior(run_id: str, status: str, inputs: str) -> RunOutcome:
    return RunOutcome(run_id, status, asdict(_spec(run_id)), {"complete": status == "complete"},
                      inputs=inputs)


PRIORS = {  # run id -> (what its folder holds, the reuse rule's answer, the dry run's word)
    "new": (None, False, "to run"),
    "same": (_prior("same", "complete", "abc"), True, "complete"),
    "edited": (_prior("edited", "complete", "old"), False,
               "complete with other inputs: to run again"),
    "failed": (_prior("failed", "failed", "abc"), False, "failed: to run again"),
    "cut": (_prior("cut", "incomplete", "abc"), False, "incomplete: to run again"),
    "unrecorded": (_prior("unrecorded", "complete", ""), False,
                   "complete with other inputs: to run again"),
}


def _bare(run_id: str, inputs: str = "abc", **outputs: bool) -> RunOutcome:
    """A complete run written without the outputs given False (``--no-recording``)."""
    prior = _prior(run_id, "complete", inputs)
    prior.spec.update(outputs)
    return prior


#: run id -> (its folder, changed_inputs, missing_outputs, the dry run's word), all of them
#: complete and to run again (the spec asks for the recording and the report)
RERUNS = {
    "edited": (PRIORS["edited"][0], True, (), "complete with other inputs: to run again"),
    "bare": (_bare("bare", recording=False), False, ("recording",),
             "complete without the recording now asked for: to run again"),
    "bare_both": (_bare("bare_both", recording=False, report=False), False,
                  ("recording", "report"),
                  "complete without the recording and report now asked for: to run again"),
    # other inputs too: flown again for them whatever its outputs
    "bare_edited": (_bare("bare_edited", "old", recording=False), True, (),
                    "complete with other inputs: to run again"),
}


@pytest.mark.parametrize("run_id", list(RERUNS))
def test_a_complete_run_flown_again_says_why(run_id):
    prior, changed, missing, state = RERUNS[run_id]
    planned = PlannedRun(_spec(run_id), prior, "abc")
    assert not planned.reuse and planned.stale
    assert planned.changed_inputs is changed
    assert planned.missing_outputs == missing
    assert planned.state == state


def test_the_command_says_why_complete_runs_fly_again(tmp_path):
    """An output now asked for is no change of inputs (a review found the recording's
    absence reported as 'scenario file, models or vsim version changed')."""
    from vsim.cli.campaign import rerun_reasons

    plan = [PlannedRun(_spec(k), prior, "abc") for k, (prior, *_) in RERUNS.items()]
    plan += [PlannedRun(_spec(k), prior, "abc") for k, (prior, *_) in PRIORS.items()
             if k != "edited"]
    assert rerun_reasons(plan, tmp_path) == [
        # edited, bare_edited, unrecorded (no inputs recorded)
        f"campaign: 3 runs in {tmp_path} were complete with other inputs (scenario file, "
        "models or vsim version changed): running them again",
        f"campaign: 1 runs in {tmp_path} were complete without the recording now asked for "
        "(their inputs unchanged): running them again",
        f"campaign: 1 runs in {tmp_path} were complete without the recording and report now "
        "asked for (their inputs unchanged): running them again"]
    assert rerun_reasons([PlannedRun(_spec("same"), PRIORS["same"][0], "abc")], tmp_path) == []


@pytest.mark.parametrize("run_id", list(PRIORS))
def test_only_a_complete_run_of_the_same_inputs_is_reused(run_id):
    prior, reuse, state = PRIORS[run_id]
    planned = PlannedRun(_spec(run_id), prior, "abc")
    assert reusable(prior, "abc") is reuse
    assert planned.reuse is reuse
    assert planned.stale is (prior is not None and prior.status == "complete" and not reuse)
    assert planned.state == state


def test_a_warning_is_new_until_another_run_of_this_pass_gave_it():
    from vsim.campaign.execute import SaidWarnings

    def said(run_id: str, *lines: str, skipped: bool = False) -> RunOutcome:
        o = _prior(run_id, "complete", "abc")
        o.warnings, o.skipped = list(lines), skipped
        return o

    pass_ = SaidWarnings()
    # a run reused from an earlier pass said its warnings then, not in this one
    assert pass_.new(said("c", "w3", skipped=True)) == []
    assert pass_.new(said("a", "w1", "w1", "w2")) == ["w1", "w2"]  # repeated in a run: once
    assert pass_.new(said("b", "w1", "w3")) == ["w3"]
    assert pass_.new(said("d", "w2", "w3", "w1")) == []
    assert SaidWarnings().new(said("b", "w1", "w3")) == ["w1", "w3"]  # a new pass: anew


def test_a_plan_splits_into_reused_outcomes_and_runs_left_in_order():
    plan = [PlannedRun(_spec(k), prior, "abc") for k, (prior, _, _) in PRIORS.items()]
    outcomes, todo, inputs = split_plan(plan)
    assert list(outcomes) == ["same"] and outcomes["same"].skipped is True
    assert [s.run_id for s in todo] == ["new", "edited", "failed", "cut", "unrecorded"]
    assert inputs == {k: "abc" for k in PRIORS}
    assert split_plan([]) == ({}, [], {})


@pytest.mark.parametrize(("todo", "workers", "restart_every", "want"), [
    (120, 2, 50, 100),  # 50 runs per worker between restarts
    (7, 3, 2, 6),
    (7, 0, 2, 2),  # at least one worker's worth
    (7, 2, None, 7),  # never restarted (or a cluster the campaign did not start): one batch
    (7, 2, 0, 7),
])
def test_runs_are_given_out_restart_every_per_worker(todo, workers, restart_every, want):
    assert batch_size(todo, workers, restart_every) == want


def test_the_inputs_digest_follows_the_spec_the_scenario_and_the_models(tmp_path):
    scen = tmp_path / "scen.toml"
    scen.write_text("[scenario]\n")
    spec = RunSpec("F-T__scen__s1", str(scen), "F", "T", 1)
    base = run_inputs(spec, "models-1")
    assert run_inputs(spec, "models-1") == base  # a digest, not a stamp
    assert run_inputs(RunSpec(**{**asdict(spec), "seed": 2}), "models-1") != base
    assert run_inputs(RunSpec(**{**asdict(spec), "duration_s": 5.0}), "models-1") != base
    assert run_inputs(spec, "models-2") != base
    # the scenario's bytes count, not where the file lies
    moved = tmp_path / "elsewhere.toml"
    moved.write_text("[scenario]\n")
    assert run_inputs(RunSpec(**{**asdict(spec), "scenario": str(moved)}), "models-1") == base
    scen.write_text("[scenario]\n# edited\n")
    assert run_inputs(spec, "models-1") != base
    scen.unlink()  # an unreadable scenario is an input of its own, not an error
    assert run_inputs(spec, "models-1") not in (base, "")


def test_the_campaign_says_what_it_will_fly_not_how_many_runs_it_has():
    """A resume of a finished campaign flew none but printed "47 runs on 2 workers"."""
    from types import SimpleNamespace

    from vsim.cli.campaign import campaign_plan_line

    def plan(done, todo):
        return [SimpleNamespace(reuse=True)] * done + [SimpleNamespace(reuse=False)] * todo

    where = "2 local workers"
    assert campaign_plan_line(plan(47, 0), where) == (
        "47 runs, all complete already: none to fly (the summary is rewritten)")
    assert campaign_plan_line(plan(12, 35), where) == (
        "47 runs, 12 complete already: 35 to fly on 2 local workers")
    assert campaign_plan_line(plan(0, 47), where) == "47 runs to fly on 2 local workers"


def test_the_dask_dashboard_address_is_given_with_what_its_pages_need(monkeypatch):
    import importlib.util
    from types import SimpleNamespace

    from vsim.campaign.execute import dashboard_note

    client = SimpleNamespace(dashboard_link="http://127.0.0.1:40123/status")
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "bokeh" else real(name, *a))
    assert dashboard_note(client) == (
        "Dask dashboard at http://127.0.0.1:40123/status (its pages need bokeh, vsim's "
        "dashboard extra: pip install -e '.[dashboard]' in vsim's checkout, or pip install "
        "'bokeh>=3.1')")
    # the extra the line names is vsim's, and installs bokeh no older than distributed's floor
    import tomllib

    from conftest import ROOT
    from distributed.versions import BOKEH_REQUIREMENT
    from packaging.requirements import Requirement

    from vsim.campaign.execute import DASHBOARD_EXTRA

    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    (bokeh,) = [Requirement(r) for r in extras[DASHBOARD_EXTRA]]
    assert bokeh.name == "bokeh"
    assert bokeh.specifier.contains("3.9.2")  # checked with distributed 2026.11
    for version in ("2.4.3", "3.0.3", "3.1.0"):  # never one distributed's dashboard refuses
        assert bokeh.specifier.contains(version) <= BOKEH_REQUIREMENT.specifier.contains(version)
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: object())
    assert dashboard_note(client) == "Dask dashboard at http://127.0.0.1:40123/status"

    class NoServer:
        @property
        def dashboard_link(self):  # noqa: ANN202
            raise KeyError("dashboard")

    assert dashboard_note(NoServer()) == ""
