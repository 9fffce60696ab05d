"""Campaign files, the Dask fan-out, failure isolation and resume.

These tests use stand-in run functions so they check the campaign machinery
itself in seconds; which runs a pass reuses is checked on the plan, without a
cluster (tests/test_campaign_plan.py has the planning's pure functions);
tests/test_campaign_e2e.py runs real scenarios.
"""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from conftest import ROOT, SCENARIOS

from vsim.campaign.execute import (
    RunSpec,
    execute_run,
    load_campaign,
    plan_runs,
    read_status,
    run_campaign,
    split_plan,
)
from vsim.campaign.summary import write_summary
from vsim.core.errors import ConfigError

#: The smallest valid scenario file: the campaign loads each matrix scenario up front.
STAND_IN = "[scenario]\nname = 'stand-in'\n"


def write_campaign(folder: Path, body: str) -> Path:
    (folder / "scen.toml").write_text(STAND_IN)
    path = folder / "camp.toml"
    path.write_text(textwrap.dedent(body))
    return path


GOOD = """
[campaign]
name = "tiny"
seeds = 2

[[matrix]]
long = ["D", "F"]
lat = ["T"]
scenarios = ["scen.toml"]
"""


def fake_run(spec: RunSpec, run_dir: Path) -> dict:
    if spec.seed == 99:
        raise RuntimeError("deliberate failure")
    (run_dir / "metrics.json").write_text(json.dumps({"seed": spec.seed}))
    return {"complete": True, "gs_dev_rms_dots": 0.1 * spec.seed + (spec.long == "D")}


def test_matrix_expands_to_product(tmp_path):
    camp = load_campaign(write_campaign(tmp_path, GOOD))
    ids = [r.run_id for r in camp.runs]
    assert ids == ["D-T__scen__s1", "D-T__scen__s2", "F-T__scen__s1", "F-T__scen__s2"]


@pytest.mark.parametrize(
    "body, match",
    [
        (
            "[campaign]\nname='x'\nseeds=2\nfoo=1\n[[matrix]]\nlong=['F']\nlat=['T']\nscenarios=['scen.toml']\n",
            r"\[campaign.foo\] unknown key; allowed: aircraft, duration_s",
        ),
        (
            "[campaign]\nname='x'\nseeds=0\n[[matrix]]\nlong=['F']\nlat=['T']\nscenarios=['scen.toml']\n",
            r"\[campaign.seeds\] must be a positive count",
        ),
        (
            "[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['F']\nlat=['T']\nscenarios=['nope.toml']\n",
            r"scenario file 'nope.toml' not found",
        ),
        ("[campaign]\nname='x'\nseeds=1\n", r"\[matrix\] needs at least one"),
        (
            "[campaign]\nname='x'\nseeds=1\noutputs=['report','video']\n[[matrix]]\nlong=['F']\n"
            "lat=['T']\nscenarios=['scen.toml']\n",
            r"\[campaign.outputs\] must be a list of recording, report",
        ),
        ("[campaign\nname='x'", r"not valid TOML"),
        (
            "[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['F']\nlat=['Z']\nscenarios=['scen.toml']\n",
            r"\[matrix.lat\] configuration 'Z': its Table III row .* lost .*valid: C5A, N, O, P, "
            r"R, T, U, V, W, X$",
        ),
        (
            "[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['F']\nlat=['T']\nscenarios=['scen.toml']\nwind=3\n",
            r"\[matrix\[0\].wind\] unknown key",
        ),
    ],
)
def test_campaign_file_errors_are_one_line(tmp_path, body, match):
    path = write_campaign(tmp_path, body)
    with pytest.raises(ConfigError, match=match) as exc:
        load_campaign(path)
    assert "\n" not in str(exc.value)
    assert str(path) in str(exc.value)


def test_execute_run_records_failure_without_raising(tmp_path):
    spec = RunSpec("F-T__scen__s99", str(tmp_path / "scen.toml"), "F", "T", 99)
    outcome = execute_run(spec, str(tmp_path / spec.run_id), fake_run)
    assert outcome.status == "failed"
    assert "deliberate failure" in outcome.error
    assert read_status(tmp_path / spec.run_id).status == "failed"
    assert "RuntimeError" in (tmp_path / spec.run_id / "error.txt").read_text()


def test_small_campaign_on_local_dask_with_a_failing_run(tmp_path):
    body = GOOD.replace("seeds = 2", "seeds = [1, 99]")
    camp = load_campaign(write_campaign(tmp_path, body))
    out = tmp_path / "out"
    seen = []
    outcomes = run_campaign(
        camp, out, workers=2, run_fn=fake_run, progress=lambda d, t, o: seen.append((d, t))
    )
    status = {o.run_id: o.status for o in outcomes}
    assert status == {
        "D-T__scen__s1": "complete",
        "D-T__scen__s99": "failed",
        "F-T__scen__s1": "complete",
        "F-T__scen__s99": "failed",
    }
    assert sorted(d for d, _ in seen) == [1, 2, 3, 4]
    paths = write_summary(outcomes, out)
    text = paths["csv"].read_text()
    assert "gs_dev_rms_dots" in text and "F" in text
    assert "deliberate failure" in paths["html"].read_text()
    # A second pass skips the complete runs and retries only the failed ones.
    again = run_campaign(camp, out, workers=1, run_fn=fake_run)
    assert [o.skipped for o in again] == [True, False, True, False]


FEASIBILITY = ("scen.toml: feasibility warning: roll_power: target rolls 23.8 deg/s 2 s after "
               "full wheel, the host 22.2 deg/s on full aileron")


def warning_run(spec: RunSpec, run_dir: Path) -> dict:
    """A run whose set-up warns as vsim.sim.runner's feasibility check does: the same
    line every run, a second one for D."""
    import logging

    logging.getLogger("vsim").warning(FEASIBILITY)
    if spec.long == "D":
        logging.getLogger("vsim").warning("scen.toml: feasibility warning: D's own")
    return fake_run(spec, run_dir)


def test_a_runs_warnings_are_kept_with_it(tmp_path):
    spec = RunSpec("D-T__scen__s1", "scen.toml", "D", "T", 1)
    outcome = execute_run(spec, str(tmp_path / spec.run_id), warning_run)
    assert outcome.warnings == [FEASIBILITY, "scen.toml: feasibility warning: D's own"]
    assert read_status(tmp_path / spec.run_id).warnings == outcome.warnings
    import logging

    assert not any(isinstance(h, logging.Handler) and type(h).__name__ == "_Caught"
                   for h in logging.getLogger("vsim").handlers)  # the run's handler is gone


def test_a_warning_every_run_gives_is_said_once_a_campaign(tmp_path, capfd, caplog):
    """A campaign's workers each printed the same feasibility warning, once a run (three
    lines for three runs of lat_fig20_roll_power on BASE-T); the command now says each
    distinct line once."""
    camp = load_campaign(write_campaign(tmp_path, GOOD.replace("seeds = 2", "seeds = 3")))
    with caplog.at_level("WARNING", logger="vsim"):
        outcomes = run_campaign(camp, tmp_path / "out", workers=2, run_fn=warning_run)
    assert all(o.warnings[0] == FEASIBILITY for o in outcomes)  # 6 runs, each warned
    said = [r.getMessage() for r in caplog.records if "feasibility warning" in r.getMessage()]
    assert len(said) == 2 and said[0].startswith(FEASIBILITY)
    assert sum(m.startswith("scen.toml: feasibility warning: D's own") for m in said) == 1
    # and no worker printed its own on stderr (the workers share this process's); the
    # command's one line is there too where a test before this one gave vsim's logger
    # its stderr handler (vsim.cli.main)
    assert capfd.readouterr().err.count(FEASIBILITY) <= 1


KILL_SCRIPT = """
import sys, time, json
from pathlib import Path
from vsim.campaign.execute import load_campaign, run_campaign

LOG = Path(sys.argv[3])

def slow_run(spec, run_dir):
    time.sleep(0.6)
    with open(LOG, "a") as fh:
        fh.write(spec.run_id + "\\n")
    return {"complete": True}

if __name__ == "__main__":
    run_campaign(load_campaign(sys.argv[1]), sys.argv[2], workers=1, run_fn=slow_run)
"""


@pytest.mark.slow  # two campaign processes; the fast lane checks the plan (test_campaign_plan)
def test_killed_campaign_resumes_with_no_run_lost_or_repeated(tmp_path):
    body = GOOD.replace("seeds = 2", "seeds = 4")  # 8 runs, 0.6 s each on one worker
    camp_path = write_campaign(tmp_path, body)
    script = tmp_path / "drive.py"
    script.write_text(KILL_SCRIPT)
    out, log = tmp_path / "out", tmp_path / "done.log"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, str(script), str(camp_path), str(out), str(log)],
        env=env,
        start_new_session=True,
    )
    deadline = time.time() + 60
    while time.time() < deadline:
        if log.exists() and len(log.read_text().split()) >= 3:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = log.read_text().split()
    assert 3 <= len(first) < 8, "the campaign should have been killed midway"
    subprocess.run(
        [sys.executable, str(script), str(camp_path), str(out), str(log)],
        env=env,
        check=True,
        timeout=120,
    )
    done = log.read_text().split()
    assert sorted(set(done)) == sorted(r.run_id for r in load_campaign(camp_path).runs)
    # One worker: the kill can land after a run logged itself and before the campaign
    # recorded its result; that one run (the last logged) is flown again, none other.
    repeated = sorted({r for r in done if done.count(r) > 1})
    assert repeated in ([], [first[-1]]), repeated
    assert len(done) == 8 + len(repeated)


def pid_run(spec: RunSpec, run_dir: Path) -> dict:
    return {"complete": True, "pid": os.getpid()}


@pytest.mark.slow  # three worker starts; the fast lane checks batch_size (test_campaign_plan)
def test_workers_restarted_between_batches(tmp_path):
    """restart_every=2 on one worker: 6 runs in 3 batches, 3 worker processes, all complete."""
    body = GOOD.replace("seeds = 2", "seeds = 3")
    camp = load_campaign(write_campaign(tmp_path, body))
    outcomes = run_campaign(camp, tmp_path / "out", workers=1, run_fn=pid_run, restart_every=2)
    assert [o.status for o in outcomes] == ["complete"] * 6
    pids = [o.metrics["pid"] for o in outcomes]
    assert len(set(pids)) == 3, pids
    # without restarts one worker runs them all
    again = run_campaign(camp, tmp_path / "again", workers=1, run_fn=pid_run, restart_every=None)
    assert len({o.metrics["pid"] for o in again}) == 1


def fly_here(camp_path: Path, out: Path) -> list[bool]:
    """One pass of a campaign without a cluster: which runs its plan reuses (in spec order,
    as run_campaign's ``skipped``), the others executed here as a worker would."""
    plan = plan_runs(load_campaign(camp_path), out)
    _, todo, inputs = split_plan(plan)
    for spec in todo:
        assert execute_run(spec, str(out / spec.run_id), fake_run, inputs[spec.run_id]
                           ).status == "complete"
    return [p.reuse for p in plan]


def test_a_run_complete_with_other_inputs_is_run_again(tmp_path, capsys):
    from vsim.cli.main import main

    camp_path = write_campaign(tmp_path, GOOD)  # 4 runs of scen.toml
    out = tmp_path / "out"
    assert fly_here(camp_path, out) == [False] * 4
    assert fly_here(camp_path, out) == [True] * 4
    # the scenario is edited: its runs no longer stand for it
    (tmp_path / "scen.toml").write_text(STAND_IN + "# edited\n")
    assert main(["campaign", str(camp_path), "--out", str(out), "--dry-run"]) == 0
    listing = capsys.readouterr().out
    assert listing.count("complete with other inputs: to run again") == 4
    assert fly_here(camp_path, out) == [False] * 4
    assert all(read_status(out / r.run_id).status == "complete"
               for r in load_campaign(camp_path).runs)
    assert fly_here(camp_path, out) == [True] * 4
    # a status that records no inputs (written before they were recorded) is not reused
    status = out / "D-T__scen__s1" / "status.json"
    data = json.loads(status.read_text())
    data.pop("inputs")
    status.write_text(json.dumps(data))
    assert fly_here(camp_path, out) == [False, True, True, True]


def test_a_run_flown_without_its_recording_is_flown_again_for_it(tmp_path, capsys):
    """Flown with --no-recording, then without: the dry run and the command name the
    recording, not other inputs (nothing the numbers depend on changed)."""
    from vsim.campaign.execute import without_recordings
    from vsim.cli.campaign import rerun_reasons
    from vsim.cli.main import main

    camp_path = write_campaign(tmp_path, GOOD)  # 4 runs of scen.toml
    out = tmp_path / "out"
    _, todo, inputs = split_plan(plan_runs(without_recordings(load_campaign(camp_path)), out))
    for spec in todo:
        execute_run(spec, str(out / spec.run_id), fake_run, inputs[spec.run_id])
    assert main(["campaign", str(camp_path), "--out", str(out), "--dry-run",
                 "--no-recording"]) == 0
    assert capsys.readouterr().out.count(" complete\n") == 4
    assert main(["campaign", str(camp_path), "--out", str(out), "--dry-run"]) == 0
    listing = capsys.readouterr().out
    assert listing.count("complete without the recording now asked for: to run again") == 4
    assert "other inputs" not in listing
    assert rerun_reasons(plan_runs(load_campaign(camp_path), out), out) == [
        f"campaign: 4 runs in {out} were complete without the recording now asked for "
        "(their inputs unchanged): running them again"]


def test_edited_model_data_makes_complete_runs_run_again(tmp_path, monkeypatch):
    import shutil

    from vsim.core.paths import models_dir

    models = tmp_path / "models"
    shutil.copytree(models_dir(), models)
    monkeypatch.setenv("VSIM_MODELS", str(models))
    camp_path = write_campaign(tmp_path, GOOD)
    out = tmp_path / "out"
    fly_here(camp_path, out)
    assert all(fly_here(camp_path, out))
    gains = sorted(models.rglob("*.toml"))[0]  # e.g. a recalibrated gain cache
    gains.write_text(gains.read_text() + "\n# recalibrated\n")
    assert not any(fly_here(camp_path, out))


def test_edited_vsim_code_makes_complete_runs_run_again(tmp_path, monkeypatch):
    """An editable install changes its numbers without a new version: the code is an input."""
    import shutil

    import vsim
    from vsim.campaign import execute as campaign

    pkg = tmp_path / "pkg"
    shutil.copytree(Path(vsim.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = campaign.code_digest(str(pkg))
    assert before == campaign.code_digest(str(Path(vsim.__file__).parent))  # same files
    pilot = pkg / "task" / "pilot.py"
    pilot.write_text(pilot.read_text() + "\n# retuned\n")
    campaign.code_digest.cache_clear()
    assert campaign.code_digest(str(pkg)) != before
    camp_path = write_campaign(tmp_path, GOOD)
    out = tmp_path / "out"
    fly_here(camp_path, out)
    assert all(fly_here(camp_path, out))
    monkeypatch.setattr(campaign, "code_digest", lambda package=None: "edited-code")
    assert not any(fly_here(camp_path, out))


SWEEP = """
[campaign]
name = "sweep"
seeds = 1

[[matrix]]
long = ["BASE"]
vary = { zeta_sp = [0.35, 1.3], f_nsp_cps = [0.1, 0.25] }
lat = ["T"]
scenarios = ["scen.toml"]

[[matrix]]
long = ["F", "base@zeta_sp=1.3 , f_nsp_cps=0.25"]
lat = ["T"]
scenarios = ["scen.toml"]
"""


def test_a_vary_table_sweeps_derived_configurations(tmp_path):
    camp = load_campaign(write_campaign(tmp_path, SWEEP))
    longs = [r.long for r in camp.runs]
    # every combination, fields in vsim.targets.c5a.DERIVABLE order, values as given; a derived
    # name written by hand is made canonical, so the same configuration runs once
    assert longs == ["BASE@f_nsp_cps=0.1,zeta_sp=0.35", "BASE@f_nsp_cps=0.1,zeta_sp=1.3",
                     "BASE@f_nsp_cps=0.25,zeta_sp=0.35", "BASE@f_nsp_cps=0.25,zeta_sp=1.3", "F"]
    assert camp.runs[0].run_id == "BASE@f_nsp_cps=0.1,zeta_sp=0.35-T__scen__s1"


@pytest.mark.parametrize(
    "vary, match",
    [
        ("3", r"\[matrix\[0\].vary\] must be a table of Table II or III fields to sweep "
              r"\(f_nsp_cps, zeta_sp, stick_force_lb_per_g, stick_travel_in_per_g, tau_r_s, "
              r"pb2u_max\)"),
        ("{ omega = [1.0] }", r"\[matrix\[0\].vary.omega\] unknown field; allowed: f_nsp_cps"),
        ("{ zeta_sp = [] }", r"\[matrix\[0\].vary.zeta_sp\] must be a non-empty list of numbers"),
        ("{ zeta_sp = ['a'] }", r"\[matrix\[0\].vary.zeta_sp\] must be a non-empty list"),
        ("{ zeta_sp = [0.3, 0.3] }", r"\[matrix\[0\].vary.zeta_sp\] values must be distinct"),
        ("{ zeta_sp = [0.3, 9.0] }", r"\[matrix\[0\].vary\] configuration 'BASE@zeta_sp=9': "
                                     r"zeta_sp = 9 outside 0.05..2"),
    ],
)
def test_bad_sweeps_are_one_line(tmp_path, vary, match):
    body = ("[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['BASE']\n"
            f"vary = {vary}\nlat=['T']\nscenarios=['scen.toml']\n")
    path = write_campaign(tmp_path, body)
    with pytest.raises(ConfigError, match=match) as exc:
        load_campaign(path)
    assert "\n" not in str(exc.value) and str(path) in str(exc.value)


def test_a_derived_name_out_of_range_is_refused_before_any_run(tmp_path):
    body = ("[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['BASE@f_nsp_cps=2']\n"
            "lat=['T']\nscenarios=['scen.toml']\n")
    with pytest.raises(ConfigError, match=r"\[matrix\[0\].long\] configuration "
                                          r"'BASE@f_nsp_cps=2': f_nsp_cps = 2 outside"):
        load_campaign(write_campaign(tmp_path, body))


def test_table_iii_fields_sweep_the_lateral_rows(tmp_path):
    body = ("[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['BASE']\nlat=['T', 'N']\n"
            "vary = { pb2u_max = [0.1, 0.15], tau_r_s = [0.8], zeta_sp = [0.5] }\n"
            "scenarios=['scen.toml']\n")
    camp = load_campaign(write_campaign(tmp_path, body))
    pairs = [(r.long, r.lat) for r in camp.runs]
    # each axis swept by its own table's fields: 1 long x (2 rows x 2 x 1) lat
    assert pairs == [("BASE@zeta_sp=0.5", f"{row}@tau_r_s=0.8,pb2u_max={p}")
                     for row in ("T", "N") for p in (0.1, 0.15)]
    bad = body.replace("0.15]", "0.3]")
    with pytest.raises(ConfigError, match=r"\[matrix\[0\].vary\] configuration "
                                          r"'T@tau_r_s=0.8,pb2u_max=0.3': pb2u_max = 0.3 outside"):
        load_campaign(write_campaign(tmp_path, bad))


@pytest.mark.parametrize(
    "name, axis, field, seed_values, row, partner",
    [
        # around seed 001 Table II's three frequencies
        ("c5a_thumbprint.toml", "long", "f_nsp_cps", {0.064, 0.1, 0.16}, "BASE", ("lat", "T")),
        # seed 001 Table III's three roll-mode time constants on the grid
        ("c5a_roll_sweep.toml", "lat", "tau_r_s", {0.6, 1.0, 1.4}, "T", ("long", "BASE")),
    ],
)
def test_the_shipped_sweeps_cover_the_seed_values(name, axis, field, seed_values, row, partner):
    from vsim.targets.c5a import lat_config, long_config

    camp = load_campaign(SCENARIOS / name)
    read = long_config if axis == "long" else lat_config
    configs = {read(getattr(r, axis)) for r in camp.runs}
    assert len(camp.runs) == 40 and len(configs) == 20
    assert {getattr(c, field) for c in configs} >= seed_values
    assert {c.base for c in configs} == {row}
    assert {getattr(r, partner[0]) for r in camp.runs} == {partner[1]}


def test_a_rerun_leaves_nothing_of_the_earlier_attempt(tmp_path):
    """A rerun (after a failure, or with edited inputs) starts from an empty run folder:
    a review found the earlier report.html kept (and linked from the summary) when the
    rerun wrote none, and an earlier error.txt beside a run that then completed."""
    spec = RunSpec("F-T__scen__s99", str(tmp_path / "scen.toml"), "F", "T", 99)
    folder = tmp_path / spec.run_id
    assert execute_run(spec, str(folder), fake_run).status == "failed"
    assert (folder / "error.txt").is_file()
    (folder / "report.html").write_text("<p>an earlier attempt's report</p>")
    (folder / "recording.rrd").write_bytes(b"old")
    done = RunSpec("F-T__scen__s99", spec.scenario, "F", "T", 3)  # now it completes
    assert execute_run(done, str(folder), fake_run).status == "complete"
    assert sorted(p.name for p in folder.iterdir()) == ["metrics.json", "status.json"]
    write_summary([read_status(folder)], tmp_path)
    assert "report.html" not in (tmp_path / "summary.html").read_text()


def test_two_scenario_files_of_one_name_are_refused(tmp_path):
    # the run id names the scenario by its file name: a second file of that name was
    # silently dropped (its runs never flown)
    for sub in ("x", "y"):
        (tmp_path / sub).mkdir()
        (tmp_path / sub / "ils.toml").write_text(STAND_IN)
    path = write_campaign(tmp_path, GOOD.replace('scenarios = ["scen.toml"]',
                                                 'scenarios = ["x/ils.toml", "y/ils.toml"]'))
    with pytest.raises(ConfigError, match=r"\[matrix\[0\]\.scenarios\] two scenario files "
                                          r"named 'ils.toml' .*rename one"):
        load_campaign(path)


@pytest.mark.parametrize("scenario, match", [
    ("[scenario]\nname = 'x'\nduration_s = -1\n", r"duration_s"),
    ("[scenario\n", r"not valid TOML"),
    ("[scenario]\nname = 'x'\n[wind]\nspeed_kt = 'fast'\n", r"\[wind\]"),
])
def test_a_bad_scenario_file_is_refused_before_any_run(tmp_path, scenario, match):
    """Every run of a malformed scenario would fail alike: the campaign refuses it up front,
    in one line naming the campaign, the matrix entry, the scenario file and its error."""
    path = write_campaign(tmp_path, GOOD)
    (tmp_path / "scen.toml").write_text(scenario)
    with pytest.raises(ConfigError, match=match) as exc:
        load_campaign(path)
    text = str(exc.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: [matrix[0].scenarios] scen.toml: ")


def test_a_host_jsbsim_cannot_initialise_stops_the_campaign_at_load(tmp_path):
    """f104 is a stock file (the name check passes) whose run_ic raises in JSBSim."""
    path = write_campaign(tmp_path, GOOD.replace('seeds = 2', 'seeds = 2\naircraft = "f104"'))
    said = r"\[campaign.aircraft\] aircraft 'f104': JSBSim cannot"
    with pytest.raises(ConfigError, match=said) as exc:
        load_campaign(path)
    assert "\n" not in str(exc.value)
    assert str(path) in str(exc.value)


MINIMAL = ("[campaign]\nname='x'\nseeds=1\n[[matrix]]\nlong=['F']\nlat=['T']\n"
           "scenarios=['scen.toml']\n")


@pytest.mark.parametrize("table, match", [
    ("[outputs]\nrecording = 'no'\n", r"\[outputs.recording\] 'no': allowed true or false$"),
    ("[outputs]\nvideo = false\n", r"\[outputs.video\] unknown key; allowed: recording, report$"),
    ("outputs = 3\n", r"\[outputs\] must be a table"),
])
def test_campaign_outputs_table_rejects_in_one_line(tmp_path, table, match):
    with pytest.raises(ConfigError, match=match):
        load_campaign(write_campaign(tmp_path, table + MINIMAL if "=" in table.split("\n")[0]
                                     and not table.startswith("[") else MINIMAL + table))


def test_campaign_outputs_table_and_no_recording_turn_the_recording_off(tmp_path):
    from vsim.campaign.execute import without_recordings

    camp = load_campaign(write_campaign(tmp_path, MINIMAL + "[outputs]\nrecording = false\n"))
    assert [(r.recording, r.report) for r in camp.runs] == [(False, True)]
    camp = load_campaign(write_campaign(tmp_path, MINIMAL))
    assert camp.runs[0].recording
    assert [r.recording for r in without_recordings(camp).runs] == [False]


def test_a_run_with_its_recording_stands_for_one_asked_without(tmp_path):
    from dataclasses import replace

    from vsim.campaign.execute import RunOutcome, reusable, run_inputs

    scen = tmp_path / "scen.toml"
    scen.write_text(STAND_IN)
    spec = RunSpec("F-T-scen-s1", str(scen), "F", "T", 1)
    bare = replace(spec, recording=False)
    assert run_inputs(spec) == run_inputs(bare)  # no number depends on the outputs
    done = RunOutcome(spec.run_id, "complete", {"recording": True, "report": True},
                      inputs=run_inputs(spec))
    assert reusable(done, run_inputs(bare), bare)  # --no-recording reruns nothing
    done_bare = RunOutcome(spec.run_id, "complete", {"recording": False, "report": True},
                           inputs=run_inputs(bare))
    assert not reusable(done_bare, run_inputs(spec), spec)  # its recording is missing
