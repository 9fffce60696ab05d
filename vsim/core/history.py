"""The one time-history type that flows from a run to analysis and outputs.

Signals are named ``group/quantity_unit`` (``model/theta_deg``,
``host/q_deg_s``, ``error/theta_deg``, ``pilot/stick_in``). The group is the
Rerun entity path the recording logs it under, the suffix its unit.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.run_meta import RunMeta
from vsim.core.runfolder import HISTORY_FILE, written_whole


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

    def save(self, path: str | Path) -> Path:
        """Write the history to ``path`` (a folder or an ``.npz`` file).

        The file is written to a temporary name and renamed, so a reader
        never sees a half-written history. It is not compressed: float64
        flight signals deflate by only about a fifth, and deflating a 420 s
        approach's 7 MB took 0.19 s against 0.01 s to store it.
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path / HISTORY_FILE
        path.parent.mkdir(parents=True, exist_ok=True)
        header = {
            "names": self.names,
            "events": [[e.t_s, e.kind, e.message] for e in self.events],
            "meta": self.meta.to_json_dict(),
            "complete": self.complete,
            "failure": self.failure,
        }
        arrays = {f"s{i}": v for i, v in enumerate(self.signals.values())}
        with written_whole(path) as fh:  # a full disk: no cut file under either name
            np.savez(
                fh,
                t_s=self.t_s,
                header=np.frombuffer(json.dumps(header, default=_json_default).encode(),
                                     np.uint8),
                **arrays,
            )
        return path

    @classmethod
    def load(cls, path: str | Path) -> TimeHistory:
        """Read a history written by :meth:`save` (folder or file path)."""
        path = Path(path)
        if path.is_dir():
            path = path / HISTORY_FILE
        if not path.is_file():
            raise VsimError(f"{path}: no saved time history here (expected {HISTORY_FILE})")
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
                th = cls(
                    t_s,
                    signals,
                    [Event(float(t), str(k), str(m)) for t, k, m in header["events"]],
                    RunMeta.from_json_dict(header["meta"]),
                    bool(header["complete"]),
                    header["failure"],
                )
        except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile) as exc:
            raise VsimError(f"{path}: not a readable vsim time history ({exc})") from None
        return th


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
