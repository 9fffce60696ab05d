"""The one time-history type that flows from a run to analysis and outputs.

Signals are named ``group/quantity_unit`` (``model/theta_deg``,
``host/q_deg_s``, ``error/theta_deg``, ``pilot/stick_in``). The group is the archetype of the
signal's component in the recording (``/signals``, ``host:theta_deg``), the suffix its unit.
"""

from __future__ import annotations

import json
import math
import zipfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.run_meta import RunMeta
from vsim.core.runfolder import HISTORY_FILE, LEGACY_HISTORY_FILE, written_whole
from vsim.core.units import unit_of


@dataclass(frozen=True)
class Event:
    """Something that happened at one instant of a run.

    Parameters
    ----------
    t_s : float
        Simulation time, s.
    kind : str
        Short machine name (``engage``, ``disengage``, ``gs_capture``, ...).
    message : str
        What a reader of the log should see.
    """

    t_s: float
    kind: str
    message: str = ""


@dataclass
class TimeHistory:
    """Sampled signals of one run, with its events and metadata.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample times, s.
    signals : dict of str to ndarray, shape (n,)
        Named signals, ``group/quantity_unit``.
    events : list of Event
        Events in time order.
    meta : RunMeta
        Scenario file, configurations, host, seed, vsim version, dt_s, ... A plain
        mapping (a script's, or an older vsim's) is read by :meth:`RunMeta.from_json_dict`.
    complete : bool
        False when the run stopped before its planned end.
    failure : str or None
        Why and where an incomplete run stopped.
    """

    t_s: np.ndarray
    signals: dict[str, np.ndarray]
    events: list[Event] = field(default_factory=list)
    meta: RunMeta = field(default_factory=RunMeta)
    complete: bool = True
    failure: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.meta, Mapping):
            self.meta = RunMeta.from_json_dict(self.meta)
        self.t_s = np.asarray(self.t_s, dtype=float)
        n = self.t_s.shape[0]
        for name, values in self.signals.items():
            arr = np.asarray(values, dtype=float)
            if arr.shape != (n,):
                raise ValueError(f"signal {name!r} has shape {arr.shape}, expected ({n},)")
            self.signals[name] = arr

    def __getstate__(self) -> dict[str, Any]:
        """Pickled (to the recording's process, a Dask worker's result) without
        :meth:`as_stored`'s narrow columns (:meth:`save` narrows again where needed);
        a history narrowed for saving sends each signal as its narrow column instead of
        its float64 copy (340 s of the main job: 3.8 MB, not 7.7), widened back on arrival
        (:meth:`__setstate__`) to the same values."""
        state = {k: v for k, v in self.__dict__.items() if k != "_narrow"}
        narrow = self.__dict__.get("_narrow", {})
        state["signals"] = {k: (narrow[k][1] if k in narrow and narrow[k][0] is v else v)
                            for k, v in self.signals.items()}
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """A pickled history back, each signal float64 as :meth:`as_stored` widened it."""
        state["signals"] = {k: np.asarray(v, dtype=float)
                            for k, v in state["signals"].items()}
        self.__dict__.update(state)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(
                f"no signal {name!r}; have {', '.join(sorted(self.signals))}"
            ) from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    def __repr__(self) -> str:
        """One line for a notebook (the arrays are what ``to_pandas()`` shows)."""
        span = f"{self.t_s[0]:g}-{self.t_s[-1]:g} s" if len(self) else "no rows"
        state = "complete" if self.complete else f"incomplete: {self.failure}"
        name = self.meta.scenario or "run"
        return (f"TimeHistory({name!s}, {len(self):,} rows, {span}, "
                f"{len(self.signals)} signals, {len(self.events)} events, {state})")

    @property
    def names(self) -> list[str]:
        """Signal names in insertion order."""
        return list(self.signals)

    def group(self, prefix: str) -> dict[str, np.ndarray]:
        """Signals whose name starts with ``prefix + '/'``, keyed by the rest."""
        head = prefix.rstrip("/") + "/"
        return {k[len(head):]: v for k, v in self.signals.items() if k.startswith(head)}

    def window(self, t0_s: float, t1_s: float) -> TimeHistory:
        """The part of the history with ``t0_s <= t <= t1_s``."""
        keep = (self.t_s >= t0_s) & (self.t_s <= t1_s)
        return TimeHistory(
            self.t_s[keep],
            {k: v[keep] for k, v in self.signals.items()},
            [e for e in self.events if t0_s <= e.t_s <= t1_s],
            self.meta,  # frozen: shared, not copied
            self.complete,
            self.failure,
        )

    def events_of(self, kind: str) -> list[Event]:
        """Events of one kind, in time order."""
        return [e for e in self.events if e.kind == kind]

    def as_stored(self, for_saving: bool = False) -> TimeHistory:
        """This history as :meth:`save` stores it and :meth:`load` reads it back.

        Each signal rounded through the type the file keeps it in (float32, an
        integer, or float64: :func:`stored_column`), so metrics computed from it equal
        those ``vsim report`` computes from the saved file.

        Parameters
        ----------
        for_saving : bool
            Also keep the narrow columns for :meth:`save` to write as they are (what a
            run folder does: the history narrowed once, not again when saved). Its
            signals are then read-only, so no write leaves the file behind them.
        """
        narrow = {k: stored_column(v) for k, v in self.signals.items()}
        th = TimeHistory(self.t_s, {k: v.astype(float) for k, v in narrow.items()},
                         list(self.events), self.meta, self.complete, self.failure)
        if for_saving:
            # each kept with the very array it was widened to (a signal replaced after
            # is narrowed again); narrowing twice may store a grid's whole numbers as
            # integers: the same values, another type than these metrics were taken from
            th._narrow = {k: _kept(th.signals[k], narrow[k]) for k in narrow}
        return th

    def save(self, path: str | Path) -> Path:
        """Write the history to ``path`` (a folder, or a ``.parquet`` file); the file.

        Parquet (docs/outputs.md, "The history"): one column per signal under its
        name, ``t_s`` first (float64), units in each field's metadata (``unit``),
        the run's meta, events and completeness in the file's metadata (``vsim.*``
        keys). Signals are float32 where that rounds them by under 1e-5 of their
        range and whole-number signals (flags, phases) integers; zstd over
        byte-stream-split floats. A 6-minute approach: 1.7 MB, written in 0.1 s
        (the float64 ``history.npz`` before was 8.3 MB). Written to a temporary
        name and renamed, so a reader never sees a half-written history.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        if path.suffix != ".parquet":
            path = path / HISTORY_FILE
        path.parent.mkdir(parents=True, exist_ok=True)
        table = self.to_arrow()
        floats = [f.name for f in table.schema if pa.types.is_floating(f.type)]
        with written_whole(path) as fh:  # a full disk: no cut file under either name
            pq.write_table(table, fh, compression="zstd", use_dictionary=False,
                           use_byte_stream_split=floats)
        return path

    def to_arrow(self) -> Any:
        """The history as a ``pyarrow.Table``: what :meth:`save` writes (its units, its meta)."""
        import pyarrow as pa

        fields = [pa.field(T_COLUMN, pa.float64(), metadata={"unit": "s"})]
        columns = [arrow_array(np.asarray(self.t_s, dtype=np.float64))]
        narrow = getattr(self, "_narrow", {})
        for name, values in self.signals.items():
            wide, stored = narrow.get(name, (None, None))
            if wide is not values:
                stored = stored_column(values)
            fields.append(pa.field(name, pa.from_numpy_dtype(stored.dtype),
                                   metadata={"unit": unit_of(name)}))
            columns.append(arrow_array(stored))
        header = {
            "vsim.format": HISTORY_FORMAT,
            "vsim.meta": self.meta.to_json_dict(),
            "vsim.events": [[e.t_s, e.kind, e.message] for e in self.events],
            "vsim.complete": self.complete,
            "vsim.failure": self.failure,
        }
        meta = {k: json.dumps(v, default=_json_default) for k, v in header.items()}
        return pa.Table.from_arrays(columns, schema=pa.schema(fields, metadata=meta))

    def units(self) -> dict[str, str]:
        """Each signal's unit, from its name (:func:`vsim.core.units.unit_of`), ``t_s`` first."""
        return {T_COLUMN: "s", **{name: unit_of(name) for name in self.signals}}

    def to_pandas(self) -> Any:
        """The history as a ``pandas.DataFrame``: a column per signal, indexed by ``t_s``.

        pandas is imported here, not with vsim (``pip install 'vsim[notebook]'``).

        Returns
        -------
        pandas.DataFrame
            Columns named as the signals (``host/theta_deg``), float64, index ``t_s``
            (s). ``df.attrs`` holds ``units`` (signal -> unit, :meth:`units`), ``meta``
            (the run's :class:`RunMeta` as a dict), ``events`` (dicts of ``t_s``,
            ``kind``, ``message``), ``complete`` and ``failure``.
        """
        pd = _optional("pandas", "TimeHistory.to_pandas")
        df = pd.DataFrame(dict(self.signals), index=pd.Index(self.t_s, name=T_COLUMN),
                          columns=self.names)
        df.attrs.update(units=self.units(), meta=self.meta.to_json_dict(),
                        events=[asdict(e) for e in self.events], complete=self.complete,
                        failure=self.failure)
        return df

    def to_xarray(self) -> Any:
        """The history as an ``xarray.Dataset`` on the coordinate ``t_s``, units in attrs.

        xarray is imported here, not with vsim (``pip install 'vsim[notebook]'``).

        Returns
        -------
        xarray.Dataset
            A data variable per signal under its name, each with ``attrs["units"]``
            (``""`` for a flag or a gain); ``t_s`` in s. The dataset's attrs: the run's
            scalar meta (``scenario``, ``long``, ``lat``, ``aircraft``, ``seed``, ...),
            ``complete`` (0 or 1), ``failure`` and, as JSON text, the whole meta
            (``vsim_meta``) and the events (``vsim_events``), so ``to_netcdf`` can
            write it (after renaming the variables: netCDF names take no ``/``).
        """
        xr = _optional("xarray", "TimeHistory.to_xarray")
        units = self.units()
        meta = self.meta.to_json_dict()
        attrs: dict[str, Any] = {k: v for k, v in meta.items()
                                 if isinstance(v, str | int | float) and not isinstance(v, bool)}
        attrs.update(complete=int(self.complete), failure=self.failure or "",
                     vsim_meta=json.dumps(meta, default=_json_default),
                     vsim_events=json.dumps([asdict(e) for e in self.events]))
        return xr.Dataset(
            {name: (T_COLUMN, values, {"units": units[name]})
             for name, values in self.signals.items()},
            coords={T_COLUMN: (T_COLUMN, self.t_s, {"units": "s",
                                                    "long_name": "time from the run's start"})},
            attrs=attrs,
        )

    @classmethod
    def load(cls, path: str | Path) -> TimeHistory:
        """Read a history written by :meth:`save` (a folder or the file).

        A folder's ``history.parquet``, else the ``history.npz`` an older vsim wrote.
        """
        path = Path(path)
        if path.is_dir():
            found = history_path(path)
            if found is None:
                raise VsimError(f"{path}: no saved time history here (expected {HISTORY_FILE})")
            path = found
        if not path.is_file():
            raise VsimError(f"{path}: no saved time history here (expected {HISTORY_FILE})")
        if path.suffix == ".npz":
            return _load_npz(cls, path)
        return _load_parquet(cls, path)


#: The history file's column of sample times, s.
T_COLUMN = "t_s"
#: What the file's ``vsim.format`` says: the layout :meth:`TimeHistory.save` writes.
HISTORY_FORMAT = 1
#: Rounding float32 may add, as a fraction of a signal's range (peak to peak).
FLOAT32_REL_RANGE = 1e-5


#: The optional extra that brings pandas and xarray (pyproject.toml).
NOTEBOOK_EXTRA = "notebook"


def _optional(module: str, what: str) -> Any:
    """Import an optional dependency; an ImportError saying which extra brings it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{what} needs {module}, which vsim does not install by default: "
                          f"pip install 'vsim[{NOTEBOOK_EXTRA}]' (or pip install {module})"
                          ) from None


def history_path(folder: str | Path) -> Path | None:
    """The history file of a run folder: ``history.parquet``, else an old ``history.npz``."""
    for name in (HISTORY_FILE, LEGACY_HISTORY_FILE):
        if (Path(folder) / name).is_file():
            return Path(folder) / name
    return None


def arrow_array(values: np.ndarray) -> Any:
    """A 1-D numeric numpy array as a ``pyarrow.Array`` of its dtype, no nulls, same bytes.

    ``pa.array`` asks pandas first whether the object is a Series (pyarrow's shim
    imports pandas on its first question: 0.8 s of a ``vsim run``, issue 25), so the
    history and the recording hand numpy's buffer to arrow directly. The values are
    the same bytes: NaN stays a NaN value, not a null, as ``pa.array`` leaves it.
    """
    import pyarrow as pa

    v = np.ascontiguousarray(values)
    if v.ndim != 1 or v.dtype.kind not in "iuf":
        raise TypeError(f"arrow_array: a 1-D int or float array, not {v.dtype} {v.shape}")
    return pa.Array.from_buffers(pa.from_numpy_dtype(v.dtype), len(v), [None, pa.py_buffer(v)])


def stored_column(values: np.ndarray) -> np.ndarray:
    """``values`` in the type the history file keeps them: as narrow as loses nothing that matters.

    Whole numbers (flags, phases, a constant 0) as the smallest integer type that holds
    them; other signals as float32 when that rounds them by at most
    :data:`FLOAT32_REL_RANGE` of their range (every flight signal), on the binary grid
    of :func:`quantized` within that bar (a 65,000 ft distance to the threshold: a
    1 ft grid), else float64 (a constant gain, which compresses to nothing anyway).
    """
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    if not finite.any():
        return v.astype(np.float32)  # none, or NaN and infinities: float32 as they are
    if finite.all():  # every flight signal: its samples as they are, not a masked copy
        finite = None
        if np.array_equal(v, np.round(v)):
            for kind in (np.int8, np.int16, np.int32):
                info = np.iinfo(kind)
                if info.min <= v.min() and v.max() <= info.max:
                    return v.astype(kind)
    seen = v if finite is None else v[finite]
    low, high = float(seen.min()), float(seen.max())
    tol = FLOAT32_REL_RANGE * (high - low)
    single = v.astype(np.float32)
    if not (high > low and _max_error(single, v, finite) <= tol):
        return v
    grid = quantized(v, tol).astype(np.float32)
    return grid if _max_error(grid, v, finite) <= tol else single


def _kept(wide: np.ndarray, narrow: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(wide, what save writes for it)``, ``wide`` made read-only: a float64 column
    is ``wide`` itself (``stored_column`` hands a float64 input back as it is: the
    source history's array, which may still change)."""
    wide.setflags(write=False)
    return wide, (wide if narrow.dtype == np.float64 else narrow)


def quantized(values: np.ndarray, tol: float) -> np.ndarray:
    """``values`` rounded to a multiple of the largest power of two not over ``2 tol``.

    Off by at most ``tol``, the rounding :func:`stored_column` allows in any case, but
    on a binary grid: float32 then holds every sample with its low mantissa bits zero,
    which zstd over the byte-stream-split columns packs away (the main job's history:
    2.74 MB as plain float32, 1.69 MB on the grid of 1e-5 of each signal's range).
    NaN and infinities stay as they are.
    """
    step = 2.0 ** math.floor(math.log2(2.0 * tol))
    with np.errstate(invalid="ignore"):
        return np.round(values / step) * step


def _max_error(stored: np.ndarray, values: np.ndarray, finite: np.ndarray | None) -> float:
    """The largest ``|stored - values|`` over the finite samples (``finite`` None: all)."""
    if finite is None:
        return float(np.max(np.abs(stored.astype(float) - values)))
    return float(np.max(np.abs(stored[finite].astype(float) - values[finite])))


def _load_parquet(cls: type[TimeHistory], path: Path) -> TimeHistory:
    """Read a Parquet history (:meth:`TimeHistory.save`); a VsimError naming the file if not."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
        meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
        if "vsim.meta" not in meta:
            raise ValueError("no vsim metadata in its schema")
        header = {k: json.loads(meta[k]) for k in
                  ("vsim.meta", "vsim.events", "vsim.complete", "vsim.failure")}
        if not isinstance(header["vsim.meta"], dict):
            raise ValueError("its meta is not vsim's")
        t_s = table.column(T_COLUMN).to_numpy().astype(float)
        signals = {name: table.column(name).to_numpy().astype(float)
                   for name in table.column_names if name != T_COLUMN}
        return cls(
            t_s, signals,
            [Event(float(t), str(k), str(m)) for t, k, m in header["vsim.events"]],
            RunMeta.from_json_dict(header["vsim.meta"]),
            bool(header["vsim.complete"]), header["vsim.failure"],
        )
    except (OSError, ValueError, KeyError, TypeError, pa.ArrowException) as exc:
        raise VsimError(f"{path}: not a readable vsim time history ({exc})") from None


def _load_npz(cls: type[TimeHistory], path: Path) -> TimeHistory:
    """Read the ``history.npz`` an older vsim wrote; a VsimError naming the file if not."""
    if not zipfile.is_zipfile(path):  # cut short, or another file under this name
        raise VsimError(f"{path}: not a readable vsim time history (not an .npz archive; "
                        "truncated or not written by vsim)")
    try:
        with np.load(path) as data:
            header = json.loads(bytes(data["header"]).decode())
            if not isinstance(header, dict) or not isinstance(header.get("meta"), dict):
                raise ValueError("its header is not vsim's")
            names = header["names"]
            if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
                raise ValueError("its signal names are not a list of names")
            signals = {n: data[f"s{i}"] for i, n in enumerate(names)}
            t_s = data["t_s"]
            if t_s.ndim != 1:
                raise ValueError(f"t_s has shape {t_s.shape}")
            return cls(
                t_s,
                signals,
                [Event(float(t), str(k), str(m)) for t, k, m in header["events"]],
                RunMeta.from_json_dict(header["meta"]),
                bool(header["complete"]),
                header["failure"],
            )
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile) as exc:
        raise VsimError(f"{path}: not a readable vsim time history ({exc})") from None


class HistoryBuffer:
    """Preallocated storage the simulation loop writes one row per step into.

    Writing a row is one numpy assignment, so logging costs little next to
    the flight-dynamics step.

    Parameters
    ----------
    names : sequence of str
        Signal names, in the column order rows are written.
    capacity : int
        Largest number of samples the run can produce.
    """

    def __init__(self, names: Sequence[str], capacity: int) -> None:
        if len(set(names)) != len(names):
            raise ValueError("duplicate signal names")
        self.names = list(names)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.data = np.full((capacity, len(self.names)), np.nan)
        self.t_s = np.full(capacity, np.nan)
        self.n = 0
        self.events: list[Event] = []

    def append(self, t_s: float, row: Iterable[float] | np.ndarray) -> None:
        """Store one sample (``row`` in the order of :attr:`names`)."""
        self.t_s[self.n] = t_s
        self.data[self.n, :] = row
        self.n += 1

    def event(self, t_s: float, kind: str, message: str = "") -> None:
        """Record an event."""
        self.events.append(Event(float(t_s), kind, message))

    def finish(
        self, meta: RunMeta | Mapping[str, Any], complete: bool = True,
        failure: str | None = None,
    ) -> TimeHistory:
        """The samples written so far as a :class:`TimeHistory`."""
        n = self.n
        return TimeHistory(
            self.t_s[:n].copy(),
            {name: self.data[:n, i].copy() for i, name in enumerate(self.names)},
            list(self.events),
            meta,
            complete,
            failure,
        )


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot store {type(obj).__name__} in history metadata")
