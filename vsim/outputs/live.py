"""A run streamed to a Rerun Viewer while it flies (``vsim run --spawn`` / ``--connect``).

The runner feeds :class:`LiveView` the rows logged every :attr:`LiveView.every_s` seconds
of flight (:func:`vsim.sim.runner.run`, ``watch=``); it sends them at the recording's
rate, in the recording's entities (one per group, docs/outputs.md). When the run is
written, :meth:`LiveView.finish` sends the rest: the rows after the last feed, the
signals only the finished history has (the lateral model, the gust), the events, the
3D scene, the report text and the layout. ``recording.rrd`` is written as without a
viewer. A viewer that is not there costs the run one line on stderr: the address is
probed first (:data:`PROBE_TIMEOUT_S`), as the SDK's own client would retry it 5 s on
connecting and 5 s more on closing, whatever flush timeout it is given (rerun-sdk 0.47).
One that goes away or stops answering costs one line and at most the last flush
(:data:`FLUSH_TIMEOUT_S`) and the close (:data:`CLOSE_TIMEOUT_S`).
"""

from __future__ import annotations

import logging
import math
import os
import socket
import sys
import threading
import uuid
from collections.abc import Mapping, Sequence
from typing import Any
from urllib.parse import urlsplit

import numpy as np

from vsim.core.history import TimeHistory
from vsim.core.memory import purge_native_heap_promptly
from vsim.core.run_meta import RECORDING_RATE_HZ

purge_native_heap_promptly()  # before this module's rerun import: each recording's leftovers

#: Bound on the live stream's last flush, s: a viewer that does not answer is given up.
FLUSH_TIMEOUT_S = 3.0
#: Bound on closing the live stream, s: the SDK's close waits without end on a peer that
#: took the connection and never answers (a Viewer stopped, a port something else holds).
CLOSE_TIMEOUT_S = 2.0
#: Bound on the check that something listens at ``--connect``'s address, s: a local
#: Viewer accepts in well under a millisecond; a remote one across a WAN in ~0.3 s.
PROBE_TIMEOUT_S = 1.0
#: Where the SDK streams when given no address (a Viewer started with ``rerun``).
DEFAULT_VIEWER_URL = "rerun+http://127.0.0.1:9876/proxy"


def listening(url: str, timeout_s: float = PROBE_TIMEOUT_S) -> str | None:
    """Why nothing can be streamed to ``url``, or None when something accepts there.

    Parameters
    ----------
    url : str
        A Viewer's gRPC address (``rerun+http://127.0.0.1:9876/proxy``; empty: that one).
        One without a port is not probed (its scheme's default is the SDK's to choose).
    timeout_s : float
        Longest wait for the TCP connection, s.

    Returns
    -------
    str or None
        One clause for the user (no Viewer listens, the name does not resolve), else None.
    """
    parts = urlsplit(url or DEFAULT_VIEWER_URL)
    try:
        port = parts.port
    except ValueError:  # not a number: the SDK's connect says what is wrong with it
        return None
    if port is None or not parts.hostname:  # the SDK's default for its scheme: not guessed
        return None
    host = parts.hostname
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return None
    except OSError as exc:  # refused, timed out, no such host
        return f"no Rerun Viewer listens at {host}:{port} ({exc.strerror or exc})"


def close(rec: Any, timeout_s: float = CLOSE_TIMEOUT_S) -> bool:
    """Disconnect a recording stream, waiting at most ``timeout_s`` (s).

    Returns
    -------
    bool
        True if closed. False if the SDK still waits on its peer: the disconnect is left
        to a daemon thread, and the SDK's exit hook, which would wait on the same peer at
        the interpreter's exit, is dropped (the run's files are written by then).
    """
    closer = threading.Thread(target=rec.disconnect, name="vsim-live-close", daemon=True)
    closer.start()
    closer.join(timeout_s)
    if not closer.is_alive():
        return True
    import rerun

    rerun.unregister_shutdown()
    return False


def import_rerun_quietly() -> Any:
    """``rerun``, its Rust log (WARN/ERROR lines with colour escapes) off unless -v.

    The SDK reads RUST_LOG once, when its bindings load; vsim says what went wrong in its
    own line. A RUST_LOG the user set stands, and vsim's ``-v`` (the ``vsim`` logger at
    DEBUG) leaves the SDK's default. The variable is put back after the import, so that
    a spawned Viewer and any other child inherit the user's environment.
    """
    if "rerun" in sys.modules or "RUST_LOG" in os.environ or \
            logging.getLogger("vsim").isEnabledFor(logging.DEBUG):
        import rerun
        return rerun
    os.environ["RUST_LOG"] = "off"
    try:
        import rerun
    finally:
        del os.environ["RUST_LOG"]
    return rerun


class LiveView:
    """A live Rerun stream of one run: spawned Viewer (``spawn``) or one at ``url``.

    Parameters
    ----------
    spawn : bool
        Start a Viewer (``rerun``, from the rerun-sdk install) and stream to it.
    url : str, optional
        A running Viewer's gRPC address (``rerun+http://127.0.0.1:9876/proxy``).
    rate_hz : float or None
        Rows a second sent while flying (None: every logged row).
    every_s : float
        Seconds of flight between the runner's feeds.
    """

    def __init__(self, spawn: bool = False, url: str | None = None,
                 rate_hz: float | None = RECORDING_RATE_HZ, every_s: float = 1.0) -> None:
        self.every_s = float(every_s)
        self.rate_hz = rate_hz
        self.rows_sent = 0
        self.t_sent_s = -math.inf
        self.names_sent: set[str] = set()
        self._next_row = 0  # index of the next logged row, across feeds
        self._k: int | None = None  # rows between rows sent
        self.rec: Any = None
        absent = None if spawn else listening(url or "")
        if absent:  # before the SDK's import (~1 s): the run owes it nothing
            self._fail(absent)
            return
        rr = import_rerun_quietly()
        from vsim.outputs.recording import APPLICATION_ID

        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=str(uuid.uuid4()))
        try:
            if spawn:
                self.rec.spawn(connect=True, detach_process=True)
            else:
                self.rec.connect_grpc(url)
        except Exception as exc:  # no viewer binary, a bad address: the run flies on
            self._fail(f"cannot stream to a Rerun Viewer ({exc})")

    def _fail(self, why: str) -> None:
        print(f"vsim run: {why}; recording.rrd is still written", file=sys.stderr)
        self.rec = None

    def _stride(self, t_s: np.ndarray) -> int:
        if self.rate_hz is None or t_s.size < 2:
            return 1
        return max(1, int(round(1.0 / (float(t_s[1] - t_s[0]) * self.rate_hz))))

    def rows(self, t_s: np.ndarray, signals: Mapping[str, np.ndarray]) -> None:
        """Send the rows logged since the last feed (every stride-th row of the run)."""
        if self.rec is None or not t_s.size:
            return
        from vsim.outputs.recording import send_signals

        if self._k is None:  # the log's spacing, from the first feed
            self._k = self._stride(t_s)
        stride = self._k
        index = self._next_row + np.arange(t_s.size)
        self._next_row += t_s.size
        keep = index % stride == 0
        if not keep.any():
            return
        block = TimeHistory(t_s[keep], {k: np.asarray(v)[keep] for k, v in signals.items()},
                            [], {})
        send_signals(self.rec, block, limits=False)
        self.rows_sent += int(keep.sum())
        self.t_sent_s = float(t_s[keep][-1])
        self.names_sent.update(signals)

    def finish(self, th: TimeHistory, metrics: Mapping[str, Any] | None = None,
               rows: Sequence[Mapping[str, Any]] | None = None,
               rate_hz: float | None = RECORDING_RATE_HZ) -> None:
        """Send what the feeds did not (see the module), flush (bounded) and close."""
        if self.rec is None:
            return
        from vsim.outputs.recording import decimated, send_run, send_signals

        dec, stride = decimated(th, rate_hz)
        rec = self.rec
        try:
            send_run(self.rec, dec, th, metrics=metrics, rows=rows, stride=stride,
                     signals=False)
            later = dec.t_s > self.t_sent_s
            fresh = {k: v for k, v in dec.signals.items() if k not in self.names_sent}
            seen = {k: np.asarray(v)[later] for k, v in dec.signals.items()
                    if k in self.names_sent}
            if later.any() and seen:
                send_signals(self.rec, TimeHistory(dec.t_s[later], seen, [], {}), limits=False)
            send_signals(self.rec, TimeHistory(dec.t_s, fresh, [], {}), limits=True)
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
        except Exception as exc:  # the SDK's: a viewer that never answered
            self._fail(f"the live stream did not finish ({exc})")
        finally:
            said = self.rec is None
            self.rec = None
            if not close(rec) and not said:
                self._fail(f"the Rerun Viewer did not answer in {CLOSE_TIMEOUT_S:g} s")
