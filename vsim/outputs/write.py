"""Everything a run leaves behind besides its history: metrics, recording, report.

``write_outputs(th, DIR)`` writes ``DIR/metrics.json``, ``DIR/recording.rrd``
and ``DIR/report.html`` from a finished (or stopped) time history. ``vsim
run`` calls it with the writer of ``DIR/history.parquet`` (``save_history``: once the
recording's child has the run); ``vsim report DIR`` calls it again from the saved
history.
"""

from __future__ import annotations

import json
import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from vsim import __version__
from vsim.core.history import TimeHistory
from vsim.core.runfolder import METRICS_FILE, file_manifest, write_bytes_whole

log = logging.getLogger(__name__)


def log_written(path: Path, t0_s: float) -> None:
    """Say on the debug log that ``path`` was written: its size and the seconds since
    ``t0_s`` (a ``time.perf_counter()`` reading); nothing for a file that is not there."""
    try:
        size_kb = path.stat().st_size / 1024.0
    except OSError:
        return
    log.debug(f"wrote {path.name} ({size_kb:,.0f} kB) in {time.perf_counter() - t0_s:.2f} s")


def _clean(value: Any) -> Any:
    """JSON-safe copy: NaN and infinities become null, numpy scalars plain numbers."""
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _approach_metrics(th: TimeHistory) -> dict[str, Any]:
    """The ILS task's metrics (vsim.task.metrics) when the history flew the task."""
    if "ils/gs_dev_dots" not in th or len(th) < 2:
        return {}
    from vsim.task.metrics import approach_metrics

    return {k: v for k, v in approach_metrics(th).items() if k != "events"}


def _identified(th: TimeHistory) -> dict[str, float]:
    """The lateral modes the run's gains were calibrated to give the host (``meta.table_i``).

    As ``identified_<parameter>`` (``identified_tau_r_s``, ``identified_pb2u_max``, ...):
    what the campaign summary sets beside the seed's Table III design values.
    """
    ti = th.meta.table_i
    vals = ti.get("vsim") if isinstance(ti, Mapping) else None
    if not isinstance(vals, Mapping):
        return {}
    return {f"identified_{k}": float(v) for k, v in vals.items()
            if isinstance(v, int | float) and not isinstance(v, bool)}


def _off_beam_note(th: TimeHistory | None) -> str:
    """The localizer row's note on a pass flown off the beam on purpose, naming its
    manoeuvre (the ILS task's ``lateral_offset_ft`` / ``wing_down_height_ft``)."""
    pilot = th.meta.pilot if th is not None else None
    task = pilot.get("task") if isinstance(pilot, Mapping) else None
    task = task if isinstance(task, Mapping) else {}
    if task.get("lateral_offset_ft"):
        what = f"a {float(task['lateral_offset_ft']):g}-ft offset flown back in an S-turn"
    elif task.get("wing_down_height_ft") is not None:
        what = f"a wing put down at {float(task['wing_down_height_ft']):g} ft"
    else:
        what = "an offset or a wing put down"
    return (f"this pass leaves the localizer on purpose ({what}), so the standard "
            "approach's 1-dot bar is not its bar over the whole window")


def _window_start(events: Mapping[str, float]) -> float | None:
    """Where the needles' window starts, s: the first of the outer marker and the glide
    slope's capture (None: the run reached neither)."""
    from vsim.task.metrics import WINDOW_START_EVENTS

    starts = [float(events[k]) for k in WINDOW_START_EVENTS if k in events]
    return min(starts) if starts else None


def _needle_max(th: TimeHistory | None, column: str, t0_s: float, t1_s: float
                ) -> float | None:
    """The largest ``|column|`` over ``t0_s <= t < t1_s``, dots (None: no history, no such
    signal, no sample, or one not finite)."""
    import numpy as np

    if th is None or column not in th:
        return None
    t = th.t_s
    part = np.abs(th[column][(t >= t0_s - 1e-9) & (t < t1_s - 1e-9)])
    return float(part.max()) if part.size and np.isfinite(part).all() else None


def _no_bar(row: dict[str, Any], th: TimeHistory | None) -> dict[str, Any]:
    """The localizer row of an off-beam pass without the standard bar, saying why."""
    return {**row, "bar_cal": None, "source_cal": "", "note": _off_beam_note(th)}


def _wing_down_part(row: dict[str, Any], start_s: float, down_s: float,
                    th: TimeHistory) -> dict[str, Any]:
    """A wing-down pass's localizer row: the standard bar over the window's part before
    the wing goes down (``start_s`` to ``down_s``, s), the whole window's max reported."""
    whole = row.get("value")
    after = "" if whole is None else f"; {float(whole):.2f} dots over the whole window"
    return {**row, "value": _needle_max(th, "ils/loc_dev_dots", start_s, down_s),
            "note": f"judged over {start_s:.1f}-{down_s:.1f} s, the outer marker to the "
                    f"wing going down; {_off_beam_note(th)}{after}"}


def _approach_rows(flat: Mapping[str, Any], events: Mapping[str, float],
                   th: TimeHistory | None = None) -> list[dict[str, Any]]:
    """Verdicts of the ILS task: both needles within one dot, outer marker to 200 ft.

    ``events`` is the run's first time of each event kind, s
    (:func:`vsim.task.metrics.first_events`; ``flat`` has none). With the run's history
    ``th``, a disengage before 200 ft judges each needle's max over the part of the
    window still engaged.
    """
    from vsim.analysis.metrics import make_row

    if "gs_dev_max_dots" not in flat:
        return []
    src = "ILS task bar: within +/-1 dot from the outer marker to 200 ft (seed 001 Sec. 4 task)"
    rows = [
        make_row("gs_dev_max_dots", flat.get("gs_dev_max_dots"), "dots", 1.0, None, src),
        make_row("loc_dev_max_dots", flat.get("loc_dev_max_dots"), "dots", 1.0, None, src),
    ]
    if flat.get("standard_pass") is False:  # an offset S-turn or a wing-down pass
        rows[1] = _off_beam_row(rows[1], events, th)
    # the window the metrics have (vsim.task.metrics.approach_metrics), from the events the
    # run reached: a run that ended before it, or inside it, is not judged on it
    window = "outer marker to 200 ft"
    if _window_start(events) is None:
        rows = [{**r, "window_not_flown": window} for r in rows]
    elif "decision_height" not in events:
        rows = [{**r, "window_cut": window} for r in rows]
    elif _disengaged_before(events, "decision_height"):
        rows = [_engaged_part(r, events, th) for r in rows]
    return rows


def _off_beam_row(row: dict[str, Any], events: Mapping[str, float],
                  th: TimeHistory | None) -> dict[str, Any]:
    """The localizer row of a pass that leaves the beam on purpose (vsim.task.metrics
    ``standard_pass`` false): an offset pass's has no bar (its offset starts at the outer
    marker), a wing-down pass's is judged up to the wing going down."""
    start, down = _window_start(events), events.get("wing_down")
    if ("offset_start" in events or down is None or start is None or th is None
            or "ils/loc_dev_dots" not in th or float(down) <= start):
        return _no_bar(row, th)
    return _wing_down_part(row, start, float(down), th)


def _engaged_part(row: dict[str, Any], events: Mapping[str, float],
                  th: TimeHistory | None) -> dict[str, Any]:
    """A needle row judged over the window's part before the first disengage.

    After it the needles are the pilot's on the host's own airplane, not on the model the
    run simulates: the row's value is the max over the engaged part (outside its bar:
    not met; inside: not judged, the rest of the window not flown on the model), the
    whole window's max in its note. Before the window, or without the history, there is
    no engaged part: no value.
    """
    dis = float(events["disengage"])
    start = _window_start(events)
    if start is None:  # _approach_rows calls it only once the window was reached
        raise ValueError("_engaged_part: the run reached no outer marker or capture")
    column = f"ils/{row['metric'].split('_')[0]}_dev_dots"
    value = _needle_max(th, column, start, dis) if dis > start else None
    where = (f"before its outer marker to 200 ft window ({start:.1f} s)" if dis <= start
             else f"inside its outer marker to 200 ft window: judged over {start:.1f}-"
                  f"{dis:.1f} s")
    whole = row.get("value")
    note = "" if whole is None else f"{float(whole):.2f} dots over the whole window"
    return {**row, "value": value, "note": note,
            "window_disengaged": f"the VSS disengaged at {dis:.1f} s, {where}; the host "
                                 "flew the rest on its own"}


def _disengaged_before(events: Mapping[str, Any], kind: str) -> bool:
    """The run's first disengage came before its first ``kind`` event (times in s)."""
    dis, at = events.get("disengage"), events.get(kind)
    return isinstance(dis, int | float) and isinstance(at, int | float) and dis < at - 1e-9


def _merge(flat: dict[str, Any], more: Mapping[str, Any] | None, source: str) -> None:
    """Add ``more`` to ``flat`` without overwriting: a clashing key goes in as ``source/key``.

    The approach task's ``theta_error_max_deg`` (outer marker to 200 ft) must not
    replace the engaged-span value the verdicts judge.
    """
    if not isinstance(more, Mapping):
        return
    for key, value in more.items():
        flat[f"{source}/{key}" if key in flat else key] = value


def write_outputs(
    th: TimeHistory,
    out_dir: str | Path,
    *,
    case: str | None = None,
    windows: Mapping[str, tuple[float, float]] | None = None,
    extra_rows: Sequence[Mapping[str, Any]] = (),
    extra_metrics: Mapping[str, Any] | None = None,
    table_i: Mapping[str, Any] | None = None,
    recording: bool = True,
    report: bool = True,
    recording_rate_hz: float | None | str = "default",
    recording_apart: bool = False,
    save_history: Callable[[], object] | None = None,
) -> dict[str, Any]:
    """Write metrics.json, recording.rrd and report.html for one run.

    Parameters
    ----------
    th : TimeHistory
        The run.
    out_dir : path
        The run folder.
    case : {"step", "doublet", "general"}, optional
        Test input, selecting CAL's bars; default ``th.meta.input_kind``.
    windows : mapping, optional
        Extra metric windows (:func:`vsim.analysis.metrics.following_metrics`); the
        ``after_input`` window from ``th.meta.input_end_s`` is added by default.
    extra_rows : sequence of dict
        Verdict rows from other analyses (lateral, ILS), made with
        :func:`vsim.analysis.metrics.make_row`; rows stored in ``th.meta.verdicts`` are
        added too, so ``vsim report`` rebuilds them from the history.
    extra_metrics : mapping, optional
        Further flat metrics, merged into the result, as are ``th.meta.metrics``
        and, for an ILS run, :func:`vsim.task.metrics.approach_metrics` (``gs_dev_rms_dots``,
        ...). A key already present is kept; the newcomer goes in as
        ``extra/<key>``, ``meta/<key>`` or ``approach/<key>``.
    table_i : mapping, optional
        Lateral Table I summary (:func:`vsim.outputs.report.table_i_rows`); default
        ``th.meta.table_i``.
    recording, report : bool
        Write the Rerun recording / the HTML report.
    recording_rate_hz : float or None
        Sample rate of the recording's time series, Hz; default
        :data:`vsim.sim.scenario.RECORDING_RATE_HZ` (10 Hz), None for every sample.
        The metrics, the report and ``history.parquet`` use the full rate.
    recording_apart : bool
        Write the recording in a child process while this one draws the report
        (:mod:`vsim.outputs.recording_child`): the same file, and this process never
        holds a Rerun stream (what a campaign worker, flying run after run, asks).
    save_history : callable, optional
        Writes the run's history file (a run folder's): called once the recording's child
        has the run and its verdicts (it records while this process saves), else first.

    Returns
    -------
    dict
        Flat metrics (numbers only, plus ``complete``), the same as
        ``metrics.json["metrics"]``: what the campaign summary averages.
    """
    from vsim.analysis.metrics import input_case

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    chosen = input_case(th, case)
    child = _recording_child(th, out, recording and recording_apart, recording_rate_hz,
                             chosen if report else False)
    try:
        chosen, wins, flat, rows, span = _metrics_and_verdicts(th, case, windows, extra_rows,
                                                               extra_metrics)
        freq_rows = _counted_frequency_rows(th, flat)
        timings = _write_views(th, out, flat, rows + freq_rows, chosen, table_i,
                               recording=recording, report=report,
                               recording_rate_hz=recording_rate_hz, child=child,
                               save_history=save_history)
    finally:  # a stop or an error: the child goes (it would read the next run as verdicts)
        if child is not None:  # once it has answered, there is nothing to end
            child.stop()
    _write_metrics_file(th, out, chosen, rows, flat, wins, timings, span, freq_rows)
    return _clean(flat)


def frequency_rows(th: TimeHistory) -> list[dict[str, Any]]:
    """The MUAD verdict rows of a run flown with a sweep input (docs/frequency.md), else [].

    Stored in ``metrics.json["frequency_verdicts"]``; a stopped run's are never met.
    """
    from vsim.analysis.freq import analyse_history, muad_rows, sweep_of
    from vsim.analysis.metrics import settle_rows

    if not len(th) or sweep_of(th.meta) is None:
        return []
    return settle_rows(muad_rows(analyse_history(th)), th)


def run_metrics(th: TimeHistory, case: str | None = None
                ) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """A run's flat metrics and verdict rows, as :func:`write_outputs` finds them; no file.

    What ``vsim.run`` (docs/python_api.md) returns for a run flown without ``out=``.

    Parameters
    ----------
    th : TimeHistory
        The run.
    case : {"step", "doublet", "general"}, optional
        Test input, selecting CAL's bars; default ``th.meta.input_kind``.

    Returns
    -------
    (dict, list of dict)
        ``metrics.json``'s ``metrics`` and ``verdicts``, JSON-safe (NaN as None).
    """
    _, _, flat, rows, _ = _metrics_and_verdicts(th, case, None, (), None)
    freq_rows = _counted_frequency_rows(th, flat)
    return _clean(flat), _clean(rows + freq_rows)


def _counted_frequency_rows(th: TimeHistory, flat: dict[str, Any]) -> list[dict[str, Any]]:
    """A sweep's MUAD rows (:func:`frequency_rows`), counted into ``flat``'s verdict counts.

    They count with the rows in every view and in the flat counts; the verdicts list
    stays the time domain's (metrics.json keeps them apart).
    """
    freq_rows = frequency_rows(th)
    _count_frequency_rows(flat, freq_rows)
    return freq_rows


def _count_frequency_rows(flat: dict[str, Any], freq_rows: Sequence[Mapping[str, Any]]
                          ) -> None:
    """Add a sweep's MUAD rows to the flat verdict counts, so that a campaign summary
    (which reads ``verdicts_failed``) and the banner count the same bars."""
    from vsim.analysis import metrics as vm

    if not freq_rows:
        return
    counts = vm.verdict_counts(list(freq_rows))
    flat["verdicts_failed"] += counts["not met"]
    flat["verdicts_unjudged"] += counts["not judged"]
    flat["verdicts_by_design"] += counts["by design"]


def _metrics_and_verdicts(
    th: TimeHistory,
    case: str | None,
    windows: Mapping[str, tuple[float, float]] | None,
    extra_rows: Sequence[Mapping[str, Any]],
    extra_metrics: Mapping[str, Any] | None,
) -> tuple[str | None, dict[str, tuple[float, float]], dict[str, Any], list[dict[str, Any]],
           Any]:
    """(input case, windows in s, flat metrics, verdict rows, judged span) of one run, settled.

    The span is :func:`vsim.analysis.metrics.judged_span`'s (None: nothing judged).

    The arguments are :func:`write_outputs`'s.
    """
    from vsim.analysis import metrics as vm

    chosen = vm.input_case(th, case)
    wins = {**vm.default_windows(th), **(windows or {})}
    flat: dict[str, Any] = vm.following_metrics(th, wins)
    for source, more in (
        ("approach", _approach_metrics(th)),
        ("meta", th.meta.metrics),
        ("extra", extra_metrics),
        ("table_i", _identified(th)),
    ):
        _merge(flat, more, source)
    rows = vm.verdicts(flat, chosen, window=vm.verdict_window(th, flat),
                       mode=vm.vss_mode(th.meta),  # what the mode does not follow: by design
                       lateral=vm.lateral_mode(th.meta))  # and the lateral law, pilot-flown
    from vsim.task.metrics import first_events

    # the run's events, not flat's: the approach's metrics leave theirs out of metrics.json
    rows += _approach_rows(flat, first_events(th), th)
    rows += [dict(r) for r in th.meta.verdicts or []]
    rows += [dict(r) for r in extra_rows]
    rows = vm.settle_rows(rows, th)  # NaN, a short span, a stopped run: never a pass
    flat["complete"] = bool(th.complete)
    counts = vm.verdict_counts(rows)
    flat["verdicts_failed"] = counts["not met"]
    flat["verdicts_unjudged"] = counts["not judged"]
    flat["verdicts_by_design"] = counts["by design"]
    span = vm.judged_span(rows, flat)  # a trip, a late engage, a stop: partly judged
    flat["judged_partly"] = bool(span is not None and span.partly)
    return chosen, wins, flat, rows, span


def _recording_child(th: TimeHistory, out: Path, apart: bool,
                     recording_rate_hz: float | None | str,
                     figures_case: str | None | bool) -> Any:
    """The recording's child, sent the run, if it is to be written ``apart`` (else None):
    it records the flight while this process works out the metrics, which follow."""
    if not apart:
        return None
    from vsim.outputs.recording_child import RecordingChild

    return RecordingChild(th, out, rate_hz=_rate_hz(recording_rate_hz),
                          figures_case=figures_case, verdicts_later=True)


def _write_views(th: TimeHistory, out: Path, flat: dict[str, Any], rows: list[dict[str, Any]],
                 chosen: str | None, table_i: Mapping[str, Any] | None, *, recording: bool,
                 report: bool, recording_rate_hz: float | None | str,
                 child: Any = None,
                 save_history: Callable[[], object] | None = None) -> dict[str, float]:
    """Write the recording and the report as asked; their wall times, s, by file.

    ``child``: the recording's child process (:func:`_recording_child`), sent the run
    before its metrics were worked out, here sent its verdicts and waited for after the
    report (its time is then from its start to its end, beside the report's); with a
    report too, the child then draws some of its figures while this process draws the
    others (:class:`vsim.outputs.report.FigureShare`); the caller ends it on a stop or an
    error. Without it, the recording is written here. ``save_history``
    (:func:`write_outputs`') runs once the child has its verdicts, else first.
    """
    timings: dict[str, float] = {}
    if child is not None:
        child.send_verdicts(flat, rows)
    if save_history is not None:
        save_history()
    if recording and child is None:
        from vsim.outputs.recording import write_recording

        t_rec = time.perf_counter()  # the recording's own time, not the history's
        write_recording(th, out, metrics=flat, rows=rows, rate_hz=_rate_hz(recording_rate_hz))
        from vsim.core.memory import release_freed_memory

        release_freed_memory()  # the SDK's freed buffers, kept by glibc's arenas otherwise
        timings["recording_s"] = time.perf_counter() - t_rec
        log_written(out / "recording.rrd", t_rec)
    if report:
        from vsim.outputs.report import build_report

        t0 = time.perf_counter()
        build_report(th, out, metrics=flat, rows=rows, case=chosen, table_i=table_i,
                     share=child)
        timings["report_s"] = time.perf_counter() - t0
        log_written(out / "report.html", t0)
    if child is not None:
        child.wait()
        timings["recording_s"] = time.perf_counter() - child.started_s
        log_written(out / "recording.rrd", child.started_s)
    return timings


def _write_metrics_file(th: TimeHistory, out: Path, chosen: str | None,
                        rows: list[dict[str, Any]], flat: dict[str, Any],
                        wins: dict[str, tuple[float, float]], timings: dict[str, float],
                        span: Any, freq_rows: Sequence[Mapping[str, Any]] = ()) -> None:
    """Write ``metrics.json``, last: its file list names every file the folder holds."""
    stop_s = float(th.t_s[-1]) if len(th) else 0.0
    doc = {
        "vsim_version": __version__,
        "complete": bool(th.complete),
        "failure": th.failure,
        "stopped_at_s": None if th.complete else stop_s,
        "case": chosen,
        "verdicts": rows,
        "frequency_verdicts": list(freq_rows),
        "judged": None if span is None else span.as_dict(),
        "flown": flown_span(th),
        "metrics": flat,
        "windows": {k: list(v) for k, v in wins.items()},
        "meta": th.meta.to_json_dict(),
        "output_cost_s": timings,
    }
    doc["files"] = file_manifest(out)  # last: what vsim report / compare check the folder by
    t0 = time.perf_counter()
    write_bytes_whole(out / METRICS_FILE, json.dumps(_clean(doc), indent=2, default=str).encode())
    log_written(out / METRICS_FILE, t0)


def flown_span(th: TimeHistory) -> dict[str, Any]:
    """What the run flew, beside what its verdicts judged (``metrics.json["flown"]``):
    its first and last logged times, s, and its rows (an ILS approach flies on past the
    disengage to its touchdown)."""
    n = len(th)
    return {"t0_s": float(th.t_s[0]) if n else None,
            "t1_s": float(th.t_s[-1]) if n else None, "rows": n}


def estimate_output_bytes(th: TimeHistory, *, recording: bool = True, report: bool = True,
                          recording_rate_hz: float | None | str = "default") -> int:
    """About how many bytes a run's files take (history, metrics, recording, report), high side.

    What :func:`vsim.core.runfolder.ensure_free_space` checks a disk against before writing.
    A 6-minute ILS approach: history 7 MB, recording 3.3 MB at 10 Hz (docs/outputs.md).
    """
    history = th.t_s.nbytes + sum(v.nbytes for v in th.signals.values())
    dt_s = float(th.t_s[1] - th.t_s[0]) if len(th) > 1 else 1.0
    return estimate_bytes(history, dt_s, recording=recording, report=report,
                          recording_rate_hz=recording_rate_hz)


#: Signals a run logs, high side (a 6-minute ILS approach logs 81): for the estimate
#: of a run's outputs before it is flown (:func:`estimate_flight_bytes`).
SIGNALS_HIGH = 120


def estimate_flight_bytes(duration_s: float, log_dt_s: float, *, recording: bool = True,
                          report: bool = True,
                          recording_rate_hz: float | None | str = "default") -> int:
    """About how many bytes a run of ``duration_s`` logged every ``log_dt_s`` will write.

    Before the flight: :data:`SIGNALS_HIGH` float64 signals and the time, a row each
    ``log_dt_s`` seconds (:func:`estimate_bytes`).
    """
    rows = int(duration_s / log_dt_s) + 2
    return estimate_bytes(rows * (SIGNALS_HIGH + 1) * 8, log_dt_s, recording=recording,
                          report=report, recording_rate_hz=recording_rate_hz)


def estimate_bytes(history_bytes: int, log_dt_s: float, *, recording: bool = True,
                   report: bool = True, recording_rate_hz: float | None | str = "default") -> int:
    """Bytes of a run's files for a history of ``history_bytes`` logged every ``log_dt_s``.

    About 2x the history (history.parquet, metrics.json, headroom), 3.5x it for the
    recording at its share of the rows, 4 MB for the report's figures.
    """
    need = 2 * history_bytes + 1_000_000  # history.parquet, metrics.json and headroom
    if recording:
        rate = _rate_hz(recording_rate_hz)
        share = 1.0 if rate is None else min(1.0, float(rate) * log_dt_s * 1.5)
        need += int(3.5 * history_bytes * share) + 1_000_000
    if report:
        need += 4_000_000  # inline SVG figures
    return need


def _rate_hz(recording_rate_hz: float | None | str) -> float | None:
    """The recording's sample rate, Hz: ``"default"`` is the scenario default's
    (:data:`vsim.sim.scenario.RECORDING_RATE_HZ`), None every logged row."""
    from vsim.sim.scenario import RECORDING_RATE_HZ

    return RECORDING_RATE_HZ if recording_rate_hz == "default" else recording_rate_hz
