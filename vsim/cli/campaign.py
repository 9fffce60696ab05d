"""Run a campaign file (configurations x scenarios x seeds) on Dask.

Each run lands in its own folder under --out with its recording, report and
metrics; a run that fails is recorded and the others go on; running the same
command again skips every run already complete. The summary (summary.html,
summary.csv) lays the objective metrics beside the seed's pilot ratings.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

#: Progress and notes go to vsim's logger (stderr; -q keeps only warnings): stdout is the
#: result's, and with --json one JSON document.
log = logging.getLogger("vsim")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="campaign TOML file (e.g. scenarios/c5a_program.toml)")
    parser.add_argument(
        "--out", help="output folder (default: the file's [campaign] out; one of the two is "
        "needed)"
    )
    parser.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: one per core)"
    )
    parser.add_argument(
        "--scheduler",
        help="address of an existing Dask scheduler, e.g. tcp://10.0.0.5:8786; its workers "
        "must share --out and the scenario files (same paths) and run the same vsim",
    )
    parser.add_argument(
        "--dry-run", action="store_true", help="list the runs and which are already complete"
    )
    parser.add_argument("--no-recording", action="store_true", dest="no_recording",
                        help="write no recording.rrd in any run (the file's [outputs] "
                             "recording = false)")
    parser.add_argument(
        "--json", action="store_true",
        help="print one JSON document on stdout (each run's status and folder, the summary's "
        "files and correlations, exit status) and nothing else; progress stays on stderr",
    )


def campaign_plan_line(plan: list, where: str) -> str:
    """What the campaign will fly: ``47 runs, 12 complete already: 35 to fly on 2 local
    workers``, or ``47 runs, all complete already: none to fly (the summary is rewritten)``.

    ``plan``: :func:`vsim.campaign.execute.plan_runs`'s, each run reused or to fly.
    """
    total = len(plan)
    todo = sum(not p.reuse for p in plan)
    done = total - todo
    if not todo:
        return f"{total} runs, all complete already: none to fly (the summary is rewritten)"
    if not done:
        return f"{total} runs to fly on {where}"
    return f"{total} runs, {done} complete already: {todo} to fly on {where}"


def rerun_reasons(plan: list, out: Path) -> list[str]:
    """Why complete runs are flown again, one line per reason: other inputs (the scenario
    file, models, vsim changed), or an output now asked for that they did not write.

    ``plan``: :func:`vsim.campaign.execute.plan_runs`'s.
    """
    lines = []
    changed = sum(p.changed_inputs for p in plan)
    if changed:
        lines.append(f"campaign: {changed} runs in {out} were complete with other inputs "
                     "(scenario file, models or vsim version changed): running them again")
    missing: dict[tuple[str, ...], int] = {}
    for p in plan:
        if p.missing_outputs:
            missing[p.missing_outputs] = missing.get(p.missing_outputs, 0) + 1
    for outputs, n in missing.items():
        what = " and ".join(outputs)
        lines.append(f"campaign: {n} runs in {out} were complete without the {what} now "
                     "asked for (their inputs unchanged): running them again")
    return lines


def run(args: argparse.Namespace) -> int:
    from vsim.campaign.execute import default_workers, load_campaign, plan_runs
    from vsim.core.errors import VsimError

    campaign = load_campaign(args.file)
    if args.no_recording:
        from vsim.campaign.execute import without_recordings

        campaign = without_recordings(campaign)
    out = _out_folder(args, campaign)
    workers = args.workers if args.workers is not None else default_workers()
    if workers < 1:
        raise VsimError(f"--workers must be at least 1 (got {workers})")
    if not args.dry_run:
        from vsim.campaign.execute import check_address
        from vsim.core.paths import check_output_dir

        if args.scheduler:
            check_address(args.scheduler)  # before anything is written
        check_output_dir(out, "campaign folder")  # a bad --out before anything is said or started
    plan = plan_runs(campaign, out)
    if args.dry_run:
        if args.json:
            _print_json({"campaign": campaign.name, "folder": str(out), "dry_run": True,
                         "exit_status": 0, "runs": [
                             {"run_id": p.spec.run_id, "state": p.state,
                              "folder": str(out / p.spec.run_id)} for p in plan]})
            return 0
        for planned in plan:
            print(f"{planned.spec.run_id:45s} {planned.state}")
        return 0
    return _run_plan(args, campaign, out, workers, plan)


def _out_folder(args: argparse.Namespace, campaign: Any) -> Path:
    """--out, else the file's ``[campaign] out``; neither is a one-line error, not ./runs."""
    from vsim.core.errors import VsimError

    if args.out:
        return Path(args.out)
    if campaign.out is not None:
        return Path(campaign.out)
    raise VsimError(f"{args.file}: no output folder: give --out DIR (or out = \"DIR\" in its "
                    "[campaign] table); vsim writes nowhere it is not told to")


def _run_plan(args: argparse.Namespace, campaign: Any, out: Path, workers: int,
              plan: list[Any]) -> int:
    """Run what the plan leaves to run, write the summary, say the outcome; the exit status."""
    import json

    from vsim.campaign.execute import run_campaign, text_progress
    from vsim.campaign.summary import write_summary

    for line in rerun_reasons(plan, out):
        log.warning(line)
    if args.scheduler and args.workers is not None:
        log.warning("campaign: --workers is ignored with --scheduler (the cluster's workers run)")
    where = f"the cluster at {args.scheduler}" if args.scheduler else f"{workers} local workers"
    log.info(f"campaign {campaign.name}: {campaign_plan_line(plan, where)} -> {out}")
    from vsim.sim.kernels import COMPILE_COST_TEXT, compiled_here

    if any(not p.reuse for p in plan) and not args.scheduler and not compiled_here():
        log.info("campaign: each worker's first run compiles the emulation loop (numba), "
                 f"once for this checkout: {COMPILE_COST_TEXT}")
    progress = text_progress() if log.isEnabledFor(logging.INFO) else None  # -q: no bar
    outcomes = run_campaign(
        campaign, out, workers=workers, scheduler=args.scheduler, progress=progress
    )
    paths = write_summary(outcomes, out)
    bad = [o for o in outcomes if o.status != "complete"]
    code = 1 if bad else 0
    doc = json.loads(paths["json"].read_text())
    rhos = _correlations(doc)
    if args.json:
        _print_json({
            "campaign": campaign.name, "folder": str(out), "exit_status": code,
            "runs": [{"run_id": o.run_id, "status": o.status, "skipped": o.skipped,
                      "error": o.error, "folder": str(out / o.run_id)} for o in outcomes],
            "not_complete": [o.run_id for o in bad],
            "summary": {k: str(v) for k, v in paths.items()},
            "spearman": rhos,
        })
    else:
        print(f"summary: {paths['html']}  table: {paths['csv']}")
        for (section, metric, against), rho in rhos.items():
            print(f"Spearman rho, {section} section, {metric} vs {against}: {rho:+.2f}")
    for o in bad:
        log.warning(f"  {o.run_id}: {o.status}: {o.error or 'see its report'}")
    return code


def _correlations(doc: dict[str, Any]) -> dict[Any, float]:
    """The summary's Spearman rho of the headline metrics, keyed (section, metric, against)."""
    shown = (("gs_dev_rms_dots", "stick_force_rms_lb"), ("loc_dev_rms_dots", "wheel_force_rms_lb"))
    rhos: dict[Any, float] = {}
    for key, against, sections in (
            ("spearman_vs_rating_mean", "mean rating", ("longitudinal", "lateral")),
            ("spearman_vs_predicted_level", "predicted Level",
             ("longitudinal_sweep", "lateral_sweep"))):
        for section, metrics in zip(sections, shown, strict=True):
            for metric in metrics:
                rho = doc.get(key, {}).get(section, {}).get(metric)
                if rho is not None:
                    rhos[(section, metric, against)] = rho
    return rhos


def _print_json(doc: dict[str, Any]) -> None:
    """One JSON document on stdout; tuple keys (the correlations) as "section/metric/against"."""
    import json

    def keyed(value: Any) -> Any:
        if isinstance(value, dict):
            return {"/".join(k) if isinstance(k, tuple) else k: keyed(v)
                    for k, v in value.items()}
        return value

    print(json.dumps(keyed(doc), indent=2, default=str))
