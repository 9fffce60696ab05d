"""A run as a notebook sees it: fly a scenario (:func:`run`), read a folder (:func:`load_run`).

What ``import vsim; vsim.run(...)`` and ``vsim.load_run(DIR)`` are (docs/python_api.md).
Both give a :class:`RunResult`: the time history with the metrics and verdicts that
``metrics.json`` holds, and pandas / xarray views of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vsim.core.errors import VsimError
from vsim.core.history import Event, TimeHistory
from vsim.core.run_meta import RunMeta


@dataclass
class RunResult:
    """One run: its time history, metrics, verdicts and (if written) its folder.

    Reads like the history it holds: ``result["host/theta_deg"]``, ``result.t_s``,
    ``result.names``, ``len(result)``.

    Parameters
    ----------
    history : TimeHistory
        The signals, events and meta.
    metrics : dict
        Flat metrics (``theta_error_rms_deg``, ``gs_dev_rms_dots``, ..., ``complete``),
        as ``metrics.json["metrics"]``.
    verdicts : list of dict
        The verdict rows (metric, value, unit, bar, status, source), as
        ``metrics.json["verdicts"]``.
    folder : Path or None
        The run folder, when the run was written (``out=``) or read from one.
    """

    history: TimeHistory
    metrics: dict[str, Any] = field(default_factory=dict)
    verdicts: list[dict[str, Any]] = field(default_factory=list)
    folder: Path | None = None

    @property
    def meta(self) -> RunMeta:
        """The run's metadata (scenario, configurations, host, gains, trim, ...)."""
        return self.history.meta

    @property
    def events(self) -> list[Event]:
        """The run's events in time order (engage, disengage, gs_capture, ...)."""
        return self.history.events

    @property
    def complete(self) -> bool:
        """False when the run stopped before its planned end (:attr:`failure` says why)."""
        return self.history.complete

    @property
    def failure(self) -> str | None:
        """Why and where an incomplete run stopped."""
        return self.history.failure

    @property
    def t_s(self) -> Any:
        """Sample times, s (ndarray)."""
        return self.history.t_s

    @property
    def names(self) -> list[str]:
        """Signal names, ``group/quantity_unit``."""
        return self.history.names

    def units(self) -> dict[str, str]:
        """Each signal's unit (``deg``, ``ft/s``, ...), from its name."""
        return self.history.units()

    def __getitem__(self, name: str) -> Any:
        return self.history[name]

    def __contains__(self, name: str) -> bool:
        return name in self.history

    def __len__(self) -> int:
        return len(self.history)

    def not_met(self) -> list[str]:
        """The metrics of the verdicts outside their bar (status ``not met``)."""
        return [str(r.get("metric")) for r in self.verdicts if r.get("status") == "not met"]

    def to_pandas(self) -> Any:
        """The history as a DataFrame indexed by ``t_s`` (:meth:`TimeHistory.to_pandas`);
        ``df.attrs`` also holds the run's ``metrics``."""
        df = self.history.to_pandas()
        df.attrs["metrics"] = dict(self.metrics)
        return df

    def to_xarray(self) -> Any:
        """The history as an xarray Dataset (:meth:`TimeHistory.to_xarray`)."""
        return self.history.to_xarray()

    def __repr__(self) -> str:
        span = f"{self.t_s[0]:.1f}-{self.t_s[-1]:.1f} s" if len(self) else "no rows"
        state = "complete" if self.complete else f"INCOMPLETE ({self.failure})"
        where = f", folder={str(self.folder)!r}" if self.folder else ""
        return (f"RunResult({self.meta.scenario_name or self.meta.scenario!r}, long="
                f"{self.meta.long!r}, lat={self.meta.lat!r}: {len(self.names)} signals, "
                f"{len(self)} rows, {span}, {state}; {len(self.not_met())} verdicts not met"
                f"{where})")


def run(scenario: str | Path, *, long: str | None = None, lat: str | None = None,
        out: str | Path | None = None, **overrides: Any) -> RunResult:
    """Fly one scenario file and return the run; its folder is written only with ``out``.

    Parameters
    ----------
    scenario : path
        Scenario file (docs/scenarios.md), e.g. ``"scenarios/ils_standard.toml"``.
    long, lat : str, optional
        Longitudinal / lateral configuration (Table II / III letter, as ``vsim run
        --long/--lat``); default the file's.
    out : path, optional
        Run folder to write (``history.parquet``, ``metrics.json`` and the recording
        and report the scenario's ``[outputs]`` ask), as ``vsim run --out``. Without
        it nothing is written.
    **overrides
        ``aircraft``, ``seed``, ``duration_s`` (s), ``frame_hz`` (Hz), and with
        ``out`` also ``recording``, ``report`` (bool).

    Returns
    -------
    RunResult
        History, metrics and verdicts; with ``out``, as read back from the folder;
        without, the history rounded as a folder stores it (its float32 columns), so
        the metrics are those a run folder of the same run holds.

    Raises
    ------
    VsimError
        Bad input (the scenario, an override): one line naming the file and field.
    """
    from vsim.outputs.run_folder import run_scenario_to_dir

    args = {"long": long, "lat": lat, **overrides}
    if out is not None:
        run_scenario_to_dir(scenario, out, args)
        return load_run(out)
    from vsim.outputs.write import run_metrics
    from vsim.sim import runner
    from vsim.sim.scenario import load_scenario

    allowed = ("aircraft", "seed", "duration_s", "frame_hz")
    unknown = sorted(set(overrides) - set(allowed))
    if unknown:
        raise VsimError(f"vsim.run: unknown argument {unknown[0]!r}; allowed long, lat, out, "
                        f"{', '.join(allowed)} (recording, report with out=)")
    # as a run folder stores it (float32 where the file does): the same metrics, to the
    # bit, as vsim run --out and load_run give for the same scenario and seed
    th = runner.run(load_scenario(scenario, **{k: v for k, v in args.items() if v is not None})
                    ).as_stored()
    metrics, verdicts = run_metrics(th)
    return RunResult(th, metrics, verdicts)


def load_run(folder: str | Path) -> RunResult:
    """Read a run folder back: its history, metrics, verdicts, meta and events.

    Parameters
    ----------
    folder : path
        A folder ``vsim run --out`` (or a campaign, or :func:`run` with ``out``) wrote;
        ``history.parquet``, or the ``history.npz`` of an older vsim.

    Returns
    -------
    RunResult
        Metrics and verdicts from ``metrics.json`` (empty when the folder has none),
        each verdict judged again with the file's completeness.

    Raises
    ------
    VsimError
        No history in the folder, a damaged one, or a folder a vsim was stopped in
        while replacing its run: one line naming it.
    """
    from vsim.analysis.metrics import read_run_verdicts
    from vsim.core.runfolder import check_manifest

    path = Path(folder)
    if not path.is_dir():
        raise VsimError(f"{path}: not a run folder (give the folder vsim run --out wrote)")
    check_manifest(path)  # not parts of two runs, nor files changed since
    th = TimeHistory.load(path)
    verdicts, metrics = read_run_verdicts(path)  # judged again: a stopped run's never met
    return RunResult(th, dict(metrics), verdicts, path)
