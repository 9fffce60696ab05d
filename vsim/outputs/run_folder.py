"""One scenario flown into its run folder: the history, the metrics and the outputs, whole.

What ``vsim run`` and every campaign run call. The folder is written through
:mod:`vsim.core.runfolder` (staged, locked, swapped in whole); the flight is
:func:`vsim.sim.runner.run`; the outputs :func:`vsim.outputs.write.write_outputs`.
"""

from __future__ import annotations

import contextlib
import functools
import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from vsim import __version__
from vsim.core.errors import VsimError
from vsim.core.history import TimeHistory
from vsim.sim import runner
from vsim.sim.runner import RunInterrupted, frame_steps
from vsim.sim.scenario import Scenario

log = logging.getLogger(__name__)


def run_scenario_to_dir(
    path: str | Path, out_dir: str | Path, overrides: Mapping[str, Any] | None = None,
    live: Any = None, recording_apart: bool = False,
) -> dict[str, Any]:
    """Load, run and write one scenario: ``history.parquet``, ``metrics.json`` and outputs.

    The run is written whole (:mod:`vsim.core.runfolder`): into a staging folder beside
    ``out_dir``, swapped in at the end, under a lock that keeps a second vsim out.
    A rejected input creates no folder.

    Parameters
    ----------
    path : path
        Scenario file.
    out_dir : path
        Run folder (created; an earlier run there is replaced whole).
    overrides : mapping, optional
        ``aircraft``, ``long``, ``lat``, ``seed``, ``duration_s``, ``frame_hz``, and
        ``recording``, ``report`` (bool: replace the scenario's ``[outputs]``); None
        values ignored.
    live : vsim.outputs.live.LiveView, optional
        A Rerun Viewer fed while the run flies and sent the rest once it is written.
    recording_apart : bool
        Write the recording in a child process beside the report
        (:func:`vsim.outputs.write.write_outputs`), started before the flight
        (:func:`vsim.outputs.recording_child.prestart`): a campaign worker's memory stays
        flat, and ``vsim run`` writes the recording on the second core.

    Returns
    -------
    dict
        Flat metrics, including ``complete``.

    Raises
    ------
    RunInterrupted
        Ctrl-C: what was flown is in ``out_dir``, marked incomplete (``missing``
        names the outputs a stop while writing them left out).
    OSError
        The machine's: a full disk, a read-only folder (the earlier run stays).
    """
    from vsim.core.runfolder import ensure_free_space, staged

    scenario = _scenario_with(path, overrides)
    log.debug(f"scenario {scenario.name!r} loaded from {path}: long {scenario.long.config}, "
              f"lat {scenario.lat.config}, host {scenario.aircraft}, {scenario.duration_s:g} s, "
              f"seed {scenario.seed}")
    if recording_apart and scenario.recording:  # its imports beside the flight
        from vsim.outputs.recording_child import prestart

        prestart(figures=scenario.report)  # and the report's, when it draws some
    out = Path(out_dir)
    need = _flight_bytes(scenario)
    with staged(out) as stage:  # a bad or busy --out fails before the flight, not after
        ensure_free_space(stage.target, need)  # not a 6-minute flight for a full disk
        try:
            th = runner.run(scenario, watch=live)
        except RunInterrupted as stop:  # what was flown stays readable, marked incomplete
            _write_run(stage, stop.history, scenario)
            stop.saved_to = out
            raise
        metrics = _write_run(stage, th, scenario, recording_apart)
    if live is not None:
        from vsim.analysis.metrics import read_run_verdicts

        live.finish(th, metrics, read_run_verdicts(out)[0], scenario.recording_rate_hz)
    from vsim.core.memory import release_freed_memory

    release_freed_memory()  # a campaign worker's next run starts from what it needs
    return metrics


def _scenario_with(path: str | Path, overrides: Mapping[str, Any] | None) -> Scenario:
    """The scenario file read with :func:`run_scenario_to_dir`'s overrides (None: ignored)."""
    from dataclasses import replace

    from vsim.sim.scenario import load_scenario

    ov = {k: v for k, v in (overrides or {}).items() if v is not None}
    outputs = {k: bool(ov.pop(k)) for k in ("recording", "report") if k in ov}
    unknown = set(ov) - {"aircraft", "target", "long", "lat", "seed", "duration_s", "frame_hz",
                         "vss_mode"}
    if unknown:
        raise VsimError(
            f"run overrides: unknown {sorted(unknown)[0]!r}; allowed aircraft, target, long, lat, "
            "seed, duration_s, frame_hz, vss_mode, recording, report"
        )
    scenario = load_scenario(path, **ov)
    return replace(scenario, **outputs) if outputs else scenario


def _flight_bytes(scenario: Scenario) -> int:
    """About how many bytes ``scenario``'s run will write (before it is flown), high side."""
    from vsim.outputs.write import estimate_flight_bytes

    dt_s = scenario.dt_s or 1.0 / 120.0  # the host's default step (vsim.host.jsbsim_host)
    return estimate_flight_bytes(
        scenario.duration_s, dt_s * frame_steps(scenario, dt_s), recording=scenario.recording,
        report=scenario.report, recording_rate_hz=scenario.recording_rate_hz)


def _write_run(stage: Any, th: TimeHistory, scenario: Scenario,
               recording_apart: bool = False) -> dict[str, Any]:
    """Write ``th`` and its outputs into the stage and swap it in; a stop midway is kept.

    A Ctrl-C while the outputs are written keeps what is whole (the history, written
    then if the stop came before it; any output finished), with a ``metrics.json``
    saying ``complete: false`` and which outputs are missing, and raises
    :class:`RunInterrupted` naming them. The history is written once the recording's
    child has the run (:func:`vsim.outputs.write.write_outputs`' ``save_history``).
    """
    from vsim.core.runfolder import ensure_free_space
    from vsim.outputs.write import estimate_output_bytes, write_outputs

    folder = stage.begin()
    save_history = functools.partial(_save_history, th, folder)  # a stop before it narrows
    try:
        # the metrics of the history as saved: vsim report gives the same
        th = th.as_stored(for_saving=True)
        save_history = functools.partial(_save_history, th, folder)
        ensure_free_space(folder, estimate_output_bytes(
            th, recording=scenario.recording, report=scenario.report,
            recording_rate_hz=scenario.recording_rate_hz))
        metrics = write_outputs(th, folder, recording=scenario.recording,
                                report=scenario.report,
                                recording_rate_hz=scenario.recording_rate_hz,
                                recording_apart=recording_apart, save_history=save_history)
    except KeyboardInterrupt:
        from vsim.core.runfolder import HISTORY_FILE, METRICS_FILE, signals_deferred

        if (folder / METRICS_FILE).exists():  # written last: the outputs are whole
            return _commit_whole(stage, folder)
        missing: tuple[str, ...] = ()
        # a second Ctrl-C, held over the marking and passed on after it, stops nothing
        # more: this stop's line below still says where the flight was kept
        with contextlib.suppress(KeyboardInterrupt), signals_deferred():
            if not (folder / HISTORY_FILE).exists():  # a stop before it: the flight kept
                save_history()
            missing = _mark_cut(folder, th, scenario)
            if (folder / HISTORY_FILE).exists():
                stage.commit()
        cut = _cut_history(th, "interrupted while writing the outputs (Ctrl-C)")
        raise RunInterrupted(cut, stage.shown if stage.committed else None, missing) from None
    _commit(stage)
    return metrics


def _save_history(th: TimeHistory, folder: Path) -> None:
    """Write ``th`` to ``folder``'s history file (whole or not at all), and log it.

    :func:`vsim.outputs.write.write_outputs` calls it once the recording's child has the
    run; a stop after the outputs are begun and before the file is there calls it too,
    so a folder cut then keeps its flight (a full disk then ends the run as the
    machine's error, exit 1, as the save itself does).
    """
    import time

    from vsim.core.runfolder import HISTORY_FILE
    from vsim.outputs.write import log_written

    t0 = time.perf_counter()
    th.save(folder)
    log_written(folder / HISTORY_FILE, t0)


def _commit_whole(stage: Any, folder: Path) -> dict[str, Any]:
    """Swap in a run whose outputs were all written before a stop; its flat metrics."""
    import json

    from vsim.core.runfolder import METRICS_FILE

    metrics = json.loads((folder / METRICS_FILE).read_text(encoding="utf-8"))["metrics"]
    _commit(stage)
    return metrics


def _commit(stage: Any) -> None:
    """Swap the staged run in; a Ctrl-C that lands after the swap is not a loss."""
    try:
        stage.commit()
    except KeyboardInterrupt:
        if not stage.committed:
            raise
        # the stop came as the run finished: it is written whole, nothing is lost


def _cut_history(th: TimeHistory, reason: str) -> TimeHistory:
    """``th`` marked incomplete for ``reason`` unless it already is (it keeps its own)."""
    from dataclasses import replace

    return th if not th.complete else replace(th, complete=False, failure=reason)


def _mark_cut(folder: Path, th: TimeHistory, scenario: Scenario) -> tuple[str, ...]:
    """Mark a run folder whose outputs a stop cut short; the outputs it lacks.

    Half-written ``.part`` files go; ``metrics.json`` says ``complete: false``,
    why, and which outputs are missing, and lists the whole files it has.
    """
    import json

    from vsim.core.runfolder import (
        HISTORY_FILE,
        METRICS_FILE,
        PART_SUFFIX,
        RECORDING_FILE,
        REPORT_FILE,
        file_manifest,
        write_bytes_whole,
    )

    for part in folder.glob(f"*{PART_SUFFIX}"):
        part.unlink(missing_ok=True)
    wanted = [HISTORY_FILE] + [RECORDING_FILE] * scenario.recording + [
        REPORT_FILE] * scenario.report
    missing = tuple(n for n in wanted if not (folder / n).exists())
    if not (folder / METRICS_FILE).exists():  # a stop before the outputs' metrics.json
        missing += ("metrics",)
    reason = ("interrupted while writing the outputs (Ctrl-C); missing "
              f"{', '.join(missing)}; vsim report DIR writes them from the history")
    doc = {"vsim_version": __version__, "complete": False, "failure": reason,
           "missing_outputs": list(missing), "flight_complete": bool(th.complete),
           "metrics": {"complete": False}, "verdicts": [], "meta": th.meta.to_json_dict(),
           "files": file_manifest(folder)}
    write_bytes_whole(folder / METRICS_FILE, json.dumps(doc, indent=2, default=str).encode())
    return missing
