"""Run one scenario file: the host flying the C-5A model through the VSS.

Writes DIR/history.parquet (the time history, named signals with units),
DIR/metrics.json (following errors and CAL's bars), DIR/recording.rrd and
DIR/report.html (``--figures png`` or ``svg`` adds each figure as
DIR/figures/<section>). A bad scenario is reported as one line naming the
file and key (exit 2); a run that stops midway keeps its partial history,
marked incomplete (exit 1).
"""

from __future__ import annotations

import argparse
from typing import Any

#: Write the recording in a child process beside the report (vsim.outputs.recording_child):
#: its imports and its writing on the second core, off the run's fixed cost (issue 25).
#: A live view streams from this process, so it writes the recording here too.
RECORDING_APART = True
#: Where a Rerun Viewer started with ``rerun`` listens (rerun-sdk 0.47).
DEFAULT_VIEWER_URL = "rerun+http://127.0.0.1:9876/proxy"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario TOML file (e.g. scenarios/long_step_case5.toml)")
    parser.add_argument("--out", required=True, help="output folder of the run")
    parser.add_argument("--aircraft", help="host aircraft (B26; B26-DLC, with the force "
                        "controls six_dof needs; a stock JSBSim model; linear or linear_dlc)")
    parser.add_argument("--long",
                        help="longitudinal configuration letter (Table II), e.g. BASE, or "
                        "a row with fields changed: BASE@zeta_sp=0.35,f_nsp_cps=0.25")
    parser.add_argument("--lat", help="lateral configuration (Table III letter or C5A)")
    parser.add_argument("--target",
                        help="model airplane for every axis it gives: a target's name or file, "
                             "with its row after ':' (c5a:F, ryan92:IV, navion; vsim targets)")
    parser.add_argument("--seed", type=int, help="seed of every random source of the run")
    parser.add_argument("--duration", type=float, help="run length, s")
    parser.add_argument("--frame-hz", type=float, dest="frame_hz",
                        help="outer-frame rate (pilot, task, logged rows), Hz; must divide the "
                             "host rate (120, 60, 40, 30, ...)")
    parser.add_argument("--vss-mode", dest="vss_mode",
                        help="VSS mode, overriding the scenario's [vss] mode: pitch (CAL's "
                             "pitch-angle following) or six_dof (a host with force controls)")
    parser.add_argument("--no-recording", action="store_true", dest="no_recording",
                        help="write no recording.rrd (the scenario's [outputs] recording = false)")
    live = parser.add_mutually_exclusive_group()
    live.add_argument("--spawn", action="store_true",
                      help="start a Rerun Viewer and stream the run to it while it flies "
                           "(recording.rrd is still written)")
    live.add_argument("--connect", nargs="?", const=DEFAULT_VIEWER_URL, metavar="ADDR",
                      help="stream the run while it flies to a running Rerun Viewer (default "
                           f"{DEFAULT_VIEWER_URL}; start one with: rerun)")
    parser.add_argument("--figures", choices=("png", "svg"),
                        help="also write each report figure as DIR/figures/<section>.<format>")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON document on stdout (status, exit status, metrics, "
                        "verdicts, the files written) and nothing else")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vsim.outputs import recording_child

    apart = RECORDING_APART and not (args.spawn or args.connect)
    try:  # the child ended whatever stops this, its imports too (a Ctrl-C in a notebook)
        if apart and not args.no_recording and _file_records(args.scenario):
            # first: its imports beside this process's; ended after this run's recording
            recording_child.prestart(one_recording=True)
        from vsim.analysis.metrics import judged_span, read_run_verdicts
        from vsim.outputs.run_folder import run_scenario_to_dir

        live = _live(args)
        metrics = run_scenario_to_dir(
            args.scenario,
            args.out,
            {"aircraft": args.aircraft, "target": args.target, "long": args.long,
             "lat": args.lat, "seed": args.seed, "duration_s": args.duration,
             "frame_hz": args.frame_hz, "vss_mode": args.vss_mode,
             "recording": False if args.no_recording else None},
            live=live, recording_apart=apart,
        )
    finally:
        recording_child.close()  # its one recording written (or the run stopped): it exits
    out = Path(args.out)
    rows, stored = read_run_verdicts(out)
    span = judged_span(rows, stored)
    files = [out / name for name in ("report.html", "recording.rrd", "metrics.json",
                                     "history.parquet") if (out / name).exists()]
    if args.figures:
        from vsim.core.history import TimeHistory
        from vsim.outputs.report import export_figures

        files += export_figures(TimeHistory.load(out), out, args.figures)
    code = 0 if metrics.get("complete") else 1
    if args.json:
        _print_json(args, out, metrics, rows, span, files, code)
    else:
        _print_text(args, out, metrics, rows, span, files)
    return code


def _file_records(path: str) -> bool:
    """Whether the scenario file asks for a recording (``[outputs] recording``, default
    true), read before the run's heavy imports so that a run without one starts no child.

    A file that cannot be read or parsed here, or is not a regular file (a FIFO would
    block the open), answers true: the scenario's own loading reports it (one line,
    exit 2), and the child is ended then.
    """
    import os
    import stat
    import tomllib

    try:
        if not stat.S_ISREG(os.stat(path).st_mode):  # a FIFO's open would block
            return True
        with open(path, "rb") as f:
            outputs = tomllib.load(f).get("outputs", {})
    except (OSError, ValueError):  # no file, a folder, not text, not TOML
        return True
    return not (isinstance(outputs, dict) and outputs.get("recording") is False)


def _print_text(args: argparse.Namespace, out: Any, metrics: dict[str, Any],
                rows: list[dict[str, Any]], span: Any, files: list[Any]) -> None:
    """The run's lines for a person: state, headline metrics, verdicts, files."""
    from vsim.analysis.metrics import verdict_line

    if "gs_dev_max_dots" in metrics:  # an ILS approach: the task first
        keys = ("gs_dev_rms_dots", "gs_dev_max_dots", "loc_dev_rms_dots", "loc_dev_max_dots",
                "theta_error_rms_deg", "touchdown_sink_fps")
    else:
        keys = ("theta_error_max_deg", "theta_error_rms_deg", "after_input/theta_error_max_deg")
        if "p_error_max_deg_s" in metrics:  # the lateral model beside the host (open loop)
            keys += ("beta_error_max_deg", "p_error_max_deg_s", "r_error_max_deg_s",
                     "phi_error_max_deg")
    shown = ", ".join(f"{k} {metrics[k]:.4f}" for k in keys if _is_number(metrics.get(k)))
    state = "complete" if metrics.get("complete") else "INCOMPLETE"
    if span is not None and span.partly:  # a trip, a late engage, a stop: say so first
        state += ", PARTLY JUDGED"
    print(f"{args.scenario}: {state}; {shown}")
    flown = _flown_text(out)
    if span is not None or flown:
        print("  " + "; ".join(x for x in (span.headline if span else "", flown) if x))
    print(f"  {verdict_line(rows)} (see the verdict table in the report)")
    for path in files:
        print(f"  {path}")
    if (out / "recording.rrd").exists():
        print(f"  open the recording: rerun {out / 'recording.rrd'}  (or: vsim view {out})")


def _flown(out: Any) -> dict[str, Any] | None:
    """``metrics.json["flown"]`` of the run folder (its first and last times, its rows);
    None for a file without it (an older vsim's)."""
    import json
    from pathlib import Path

    try:
        flown = json.loads((Path(out) / "metrics.json").read_text()).get("flown")
    except (OSError, ValueError, AttributeError):
        return None
    return flown if isinstance(flown, dict) else None


def _flown_text(out: Any) -> str:
    """``the run flew 0-366.1 s (10,985 rows)``; "" when the folder does not say."""
    flown = _flown(out)
    try:  # as the judged span writes its times: a tenth of a second, "0" not "0.0"
        t0, t1 = (f"{float(flown[k]):.1f}".removesuffix(".0") for k in ("t0_s", "t1_s"))
        return f"the run flew {t0}-{t1} s ({int(flown['rows']):,} rows)"
    except (KeyError, TypeError, ValueError):
        return ""


def _print_json(args: argparse.Namespace, out: Any, metrics: dict[str, Any],
                rows: list[dict[str, Any]], span: Any, files: list[Any], code: int) -> None:
    """The run as one JSON document on stdout (``--json``): what a script reads."""
    import json

    doc = {
        "scenario": str(args.scenario),
        "folder": str(out),
        "status": "complete" if metrics.get("complete") else "incomplete",
        "exit_status": code,
        "judged": None if span is None else span.as_dict(),
        "flown": _flown(out),
        "not_met": [r.get("metric") for r in rows if r.get("status") == "not met"],
        "verdicts": rows,
        "metrics": metrics,
        "files": [str(p) for p in files],
    }
    print(json.dumps(doc, indent=2, default=str, allow_nan=False))


def _live(args: argparse.Namespace) -> object | None:
    """The live stream ``--spawn`` or ``--connect`` asks for (None: neither)."""
    if not (args.spawn or args.connect):
        return None
    from vsim.outputs.live import LiveView

    return LiveView(spawn=bool(args.spawn), url=args.connect)


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)
