"""A run's Rerun recording written by a child process, beside the report.

Why a process: the Rerun SDK (0.47) never drops a recording stream made from Python, only
disconnects it (rerun-io/rerun#2116), so a campaign worker that writes its recordings
itself keeps each one's stream, its threads and their heap for the rest of its life
(``benchmarks/output_cost.py --memory``: +3 MiB a run). A child writes them instead and
is replaced after :data:`RECORDINGS_PER_CHILD` of them, giving all of it back; the
worker never imports rerun. The child writes while the parent draws the report.

``vsim run`` writes its recording so too, for speed (issue 25's fixed cost): the child is
started as soon as the scenario is read (:func:`prestart`) and imports rerun and
matplotlib while the parent trims and flies; the recording is then written on the second
core while the parent draws the report, and the parent imports neither rerun nor pandas.
Once its recording is written, the child draws the report's figures from the last one
back while the parent draws them from the first on (:class:`FigureClaims`), so the
report's figures too are drawn on both cores.

Why one child for several recordings: a child's start (Python, numpy, pyarrow, rerun)
costs 1.2 s of CPU, as much as the recording; a child per run made a 60-s approach
cost 3.6-4.6 s of CPU instead of 2.3-3.0 (three runs, loaded machine).

The child is a plain ``python -m vsim.outputs.recording_child`` (not multiprocessing:
its spawn and forkserver start methods run the parent's ``__main__`` again, which for
``python -m vsim`` is the command line itself), one a thread (a Dask worker runs tasks
on several). It reads each recording's arguments on its standard input as two
:class:`Message` s (a pickle, its columns beside it; taken as they come, while it
imports: :class:`Inbox`): the run, whose flight it records at once, and then the
run's metrics and verdicts, which the parent works out meanwhile
(:meth:`RecordingChild.send_verdicts`) and which finish the recording
(:class:`vsim.outputs.recording.RecordingDraft`); it answers on its standard output.
The file holds what one written in the parent would (tests/test_recording.py).
"""

from __future__ import annotations

import contextlib
import errno
import gc
import os
import pickle
import queue
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the child reads its input before it imports anything heavy
    from vsim.core.history import TimeHistory


#: Recordings one child writes before it is replaced: its streams, kept for its life,
#: are at most this many (about 3 MiB each), its start shared by as many runs.
RECORDINGS_PER_CHILD = 20

_HEAD = 8  # bytes of each length at the head of a Message, little-endian


class Message:
    """What goes through the child's pipes (a recording's arguments in, its answer
    out): a pickle whose arrays travel beside it, out of band (pickle protocol 5), each
    written from its own memory.

    On the wire: the pickle's length, the arrays' count and each array's length (each
    :data:`_HEAD` bytes, little-endian), the pickle, then the arrays' bytes. In band, a
    340-s run's 3.8 MB of columns were copied into the pickle and again into the
    length-prefixed message before they were written, and the child read them into one
    more copy before unpickling them into their arrays.
    """

    def __init__(self, obj: Any) -> None:
        self.buffers: list[pickle.PickleBuffer] = []
        self.data = pickle.dumps(obj, protocol=5, buffer_callback=self.buffers.append)

    def write_to(self, stream: Any) -> None:
        """Write the message to ``stream`` (a binary file) and flush it."""
        views = [b.raw() for b in self.buffers]
        sizes = [len(self.data), len(views), *(v.nbytes for v in views)]
        # the head and the pickle in one write (the pickle is small: the arrays are apart)
        stream.write(b"".join(n.to_bytes(_HEAD, "little") for n in sizes) + self.data)
        for view in views:
            stream.write(view)
        stream.flush()


def read_message(stream: Any) -> Any:
    """The next :class:`Message`'s object from ``stream``; None at the input's end (or
    cut off midway: the other side went away)."""
    raw = read_raw_message(stream)
    return None if raw is None else pickle.loads(raw[0], buffers=raw[1])


#: A :class:`Message` as read, not unpickled: its pickle and its arrays' bytes.
_Raw = tuple[bytes, list[bytearray]]


def read_raw_message(stream: Any) -> _Raw | None:
    """The next :class:`Message`'s pickle and arrays' bytes from ``stream``, not unpickled
    (:func:`read_message`); None at the input's end or cut off midway."""
    head = stream.read(2 * _HEAD)
    if len(head) < 2 * _HEAD:
        return None
    size, count = (int.from_bytes(head[i:i + _HEAD], "little") for i in (0, _HEAD))
    sizes = stream.read(count * _HEAD)
    data = stream.read(size)
    buffers = [_read_exactly(stream, int.from_bytes(sizes[i:i + _HEAD], "little"))
               for i in range(0, count * _HEAD, _HEAD)]
    if len(sizes) < count * _HEAD or len(data) < size or None in buffers:
        return None
    return data, buffers


def _read_exactly(stream: Any, n: int) -> bytearray | None:
    """``n`` bytes of ``stream`` in a buffer of their own (an array's memory); None at its end."""
    buf = bytearray(n)
    view, got = memoryview(buf), 0
    while got < n:
        part = stream.readinto(view[got:])
        if not part:
            return None
        got += part
    return buf

_threads = threading.local()


#: The child's flag to import matplotlib and the report in its warm-up (:func:`prestart`).
FIGURES_FLAG = "--figures"


class _Process:
    """One child process and how many recordings it has written.

    ``figures``: it imports what drawing the report's figures needs in its warm-up too
    (matplotlib and the report: 0.3-0.45 s of CPU, about 27 MiB); else on its first
    figure (a child that never draws one, as a campaign's without reports, never does).
    ``one_recording``: it will write one recording and exit (:func:`prestart`'s).
    """

    def __init__(self, figures: bool = False, one_recording: bool = False) -> None:
        self.figures, self.one_recording = figures, one_recording
        self.err = tempfile.TemporaryFile()  # a file: a full pipe would stall the child
        self.proc = subprocess.Popen(
            [sys.executable, "-m", __name__, *([FIGURES_FLAG] if figures else [])],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.err,
            env=_child_env(one_recording))
        _widen(self.proc.stdin)
        self.written = 0

    def send(self, message: Message) -> None:
        message.write_to(self.proc.stdin)

    def receive(self, target: Path) -> dict[int, str | None]:
        """The child's answer: the report's figures it drew (by index); OSError naming
        ``target`` when it failed or died."""
        reply = read_message(self.proc.stdout)
        if reply is not None and reply[0] == "ok":
            return reply[2]
        if reply is None:  # it died: its exit status and its last line of error
            self.kill()
            self.err.seek(0)
            lines = self.err.read().decode(errors="replace").strip().splitlines()
            why = f"(exit {self.proc.returncode}): {(lines or ['no message'])[-1]}"
        else:
            why = f"(exit 1): {reply[1]}"
        # errno and file apart, as the in-process writer's errors are: the run folder's
        # stage then names the user's path, not its staging folder (vsim.core.runfolder)
        raise OSError(errno.EIO, f"the recording's process failed {why}", str(target))

    def close(self) -> None:
        """Let it finish: end of input, it exits."""
        with contextlib.suppress(OSError):
            self.proc.stdin.close()
        self.proc.wait()
        self.err.close()

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()

    def discard(self) -> None:
        """End it at once, its error file with it (nothing of it is read after)."""
        self.kill()
        self.err.close()


#: The child's input pipe's capacity asked for, bytes: Linux's most for a user
#: (/proc/sys/fs/pipe-max-size's default), sixteen times its default 64 KiB.
PIPE_BYTES = 1 << 20


def _widen(stream: Any) -> None:
    """Give the pipe behind ``stream`` :data:`PIPE_BYTES` where the platform lets it.

    The child's :class:`Inbox` takes a run's columns while its imports hold its GIL, a
    pipe's fill at a time, each after waiting up to the interpreter's switch interval
    (5 ms) for the GIL: a 100-s run's 2 MB were 32 fills at 64 KiB, 2 at 1 MiB. A
    platform without ``F_SETPIPE_SZ`` (not Linux), or a machine that refuses the size,
    keeps its own.
    """
    try:
        import fcntl
    except ImportError:
        return
    set_size = getattr(fcntl, "F_SETPIPE_SZ", None)
    if set_size is not None:
        with contextlib.suppress(OSError):
            fcntl.fcntl(stream.fileno(), set_size, PIPE_BYTES)


def _process(figures: bool = False, one_recording: bool = False) -> _Process:
    """This thread's child, started if it has none (the flags: :class:`_Process`'s).

    One that has died is replaced by one started as it was, or as asked where more:
    ``vsim run``'s prestarted child stays the one-recording child it was started as.
    """
    proc = getattr(_threads, "process", None)
    if proc is not None and proc.proc.poll() is not None:
        proc.discard()
        figures, one_recording = figures or proc.figures, one_recording or proc.one_recording
        proc = None
    if proc is None:
        proc = _threads.process = _Process(figures, one_recording)
    return proc


def prestart(figures: bool = True, one_recording: bool = False) -> None:
    """Start this thread's child now, if it has none, so that its imports (Python, numpy,
    pyarrow, rerun: about 1.2 s of CPU; with ``figures``, matplotlib and the report too)
    run beside the parent's trim and flight instead of after them: ``vsim run`` calls it
    as soon as its scenario is read.

    ``one_recording``: the caller ends the child (:func:`close`) after one recording, as
    ``vsim run`` does. Such a child keeps the pages the Rerun SDK frees (mimalloc's
    ``MIMALLOC_PURGE_DELAY=-1``, unless set) where one that writes recording after
    recording hands them back at once (:func:`vsim.core.memory.purge_native_heap_promptly`):
    handed back, each was faulted in again as the SDK reused it: the main job's
    ``vsim run`` took 84,100 page faults (both processes) at 100 s and 93,900 at 340 s,
    with them kept 78,000 and 85,100 (at about 3 us each here). Its exit gives them back.
    """
    _process(figures, one_recording)


def close() -> None:
    """End this thread's child, if it has one: let it finish (end of its input) and wait,
    or, if it was never sent a recording (a rejected input, a stop, a run without one),
    end it at once rather than wait for its imports."""
    proc = getattr(_threads, "process", None)
    if proc is not None:
        _forget(proc)
        if proc.written:
            proc.close()
        else:
            proc.discard()


def _forget(proc: _Process) -> None:
    if getattr(_threads, "process", None) is proc:
        _threads.process = None


class FigureClaims:
    """Who draws each of a report's figures, when two processes share them: the first to
    create figure ``i``'s file in ``folder`` (``O_EXCL``: one of two creations fails)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def take(self, index: int) -> bool:
        """True when this process is the first to take figure ``index``."""
        try:
            os.close(os.open(self.folder / str(index), os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except (FileExistsError, FileNotFoundError):  # taken, or the sharing has ended
            return False
        return True


class RecordingChild:
    """One run's recording, sent to this thread's child: then :meth:`wait` ed for.

    With ``figures_case`` (not ``False``), the child also draws some of the run's report
    figures once the recording is written (:func:`vsim.outputs.report.draw_taken`), while
    this process draws the others: the object is the report's
    :class:`vsim.outputs.report.FigureShare`.

    Parameters
    ----------
    th : TimeHistory
        The run.
    out_dir : path
        Its folder (the file is ``out_dir/recording.rrd``).
    metrics, rows, rate_hz :
        :func:`vsim.outputs.recording.write_recording`'s.
    figures_case : str or None or False
        The report's test-input case (:func:`vsim.outputs.report.build_report`'s
        ``case``) when the child shares its figures; False: it draws none.
    verdicts_later : bool
        Send only the run now (the child records its flight at once) and ``metrics``
        and ``rows`` by :meth:`send_verdicts`, before :meth:`wait`; else both now.

    Attributes
    ----------
    started_s : float
        When it was made (``time.perf_counter``), s: the recording's time runs from it.
    """

    def __init__(self, th: TimeHistory, out_dir: str | Path, *,
                 metrics: Mapping[str, Any] | None = None,
                 rows: Sequence[Mapping[str, Any]] | None = None,
                 rate_hz: float | None, figures_case: str | None | bool = False,
                 verdicts_later: bool = False) -> None:
        self.started_s = time.perf_counter()
        self._claims = (None if figures_case is False else
                        FigureClaims(tempfile.mkdtemp(prefix="vsim-figures-")))
        figures = (None if self._claims is None else
                   {"claims": str(self._claims.folder), "case": figures_case})
        self.target = Path(out_dir) / "recording.rrd"
        self._meta = th.meta
        self._answer: dict[int, str | None] | OSError | None = None
        self._proc: _Process | None = None
        self._verdicts_sent = False
        try:
            self._send(Message({"th": th, "out_dir": str(out_dir), "rate_hz": rate_hz,
                                "figures": figures}))
        except BaseException:
            # no child to share with (its claims folder goes now), or a stop midway
            # (Ctrl-C, the child still importing and the pipe full), which leaves part of
            # the message in its input: the next run's would be read as its rest, its
            # columns' bytes unchecked (the stopped run's recording written with them,
            # answered as the next run's), or the child wait for bytes that never come
            self.stop()
            raise
        if not verdicts_later:
            self.send_verdicts(metrics, rows)

    def send_verdicts(self, metrics: Mapping[str, Any] | None,
                      rows: Sequence[Mapping[str, Any]] | None) -> None:
        """Send the run's metrics and verdict rows, which finish its recording.

        With ``verdicts_later``, the child records the flight while this process works
        them out (:class:`vsim.outputs.recording.RecordingDraft`). A child that died
        since it was sent the run is found by :meth:`wait`, which says why.
        """
        from vsim.analysis.hq import flown_configurations

        if self._verdicts_sent:
            raise RuntimeError(f"{self.target}: its verdicts were sent already")
        self._verdicts_sent = True
        if self._proc is None:  # stopped: nothing waits for them
            return
        # graded here, where the report grades them too (cached): the child would
        # otherwise import python-control and design the model airplanes to grade them
        try:
            flown = flown_configurations(self._meta)
            message = Message({"metrics": dict(metrics or {}),
                               "rows": [dict(r) for r in rows or []], "flown": list(flown)})
        except BaseException:  # never sent: the child, sent the run, would wait for them
            self.stop()
            raise
        try:
            self._proc.send(message)
        except OSError:  # it died after the run came: wait() says how
            pass
        except BaseException:  # a stop midway: the child's input is cut, so it goes
            self.stop()
            raise

    def _send(self, message: Message) -> None:
        """Send ``message`` to this thread's child; once more to a new one if it had died."""
        self._proc = _process()
        try:
            self._proc.send(message)
        except OSError:  # it died since its last recording (a Ctrl-C reached it): anew
            dead = self._proc
            dead.discard()
            _forget(dead)
            self._proc = _process(dead.figures, dead.one_recording)
            with contextlib.suppress(OSError):  # dead at its start too: wait() says why
                self._proc.send(message)

    def take(self, index: int) -> bool:
        """Whether this process draws report figure ``index`` (the child did not take it)."""
        return self._claims is None or self._claims.take(index)

    def drawn(self) -> dict[int, str | None]:
        """The figures the child drew, once it has answered; ``{}`` if it failed (its
        error is raised by :meth:`wait`)."""
        answer = self._receive()
        return {} if isinstance(answer, OSError) else answer

    def wait(self) -> Path:
        """The recording, once the child has written it.

        Raises
        ------
        OSError
            The child failed (the machine's error, as a full disk is), naming the file:
            its error, or its exit status and last line of error if it died.
        RuntimeError
            Made with ``verdicts_later`` and :meth:`send_verdicts` not called: the child,
            which would wait for them, is ended.
        """
        answer = self._receive()
        if isinstance(answer, OSError):
            raise answer
        return self.target

    def _receive(self) -> dict[int, str | None] | OSError:
        """The child's one answer, read once (the figures, or its error)."""
        if self._answer is not None:
            return self._answer
        if self._proc is not None and not self._verdicts_sent:
            # the child would wait for them and this process for its answer; the child
            # goes, or it would read the next run as this one's verdicts
            self.stop()
            raise RuntimeError(f"{self.target}: send_verdicts before the answer is read")
        proc, self._proc = self._proc, None
        if proc is None:
            self._drop_claims()
            self._answer = OSError(f"{self.target}: the recording was stopped")
            return self._answer
        try:
            self._answer = proc.receive(self.target)
        except BaseException as exc:
            # an error answered leaves the child alive, reading: ended here, not left
            # running, its pipes and error file open, until the collector finds it. A
            # read interrupted (Ctrl-C in a notebook, which then runs again) would leave
            # this answer in the pipe, read as the next recording's: its figures in the
            # next run's report. Ended so too.
            _forget(proc)
            proc.discard()
            if not isinstance(exc, OSError):
                raise
            self._answer = exc
            return exc
        finally:  # answered (or dead): it takes no more
            self._drop_claims()
        proc.written += 1
        if proc.written >= RECORDINGS_PER_CHILD:  # its streams given back, a new one next
            _forget(proc)
            proc.close()
        return self._answer

    def stop(self) -> None:
        """End the child if this recording is still being written (Ctrl-C, an error)."""
        if self._proc is not None:
            self._proc.discard()
            _forget(self._proc)
            self._proc = None
        self._drop_claims()

    def _drop_claims(self) -> None:
        if self._claims is not None:
            shutil.rmtree(self._claims.folder, ignore_errors=True)
            self._claims = None


def _child_env(one_recording: bool = False) -> dict[str, str]:
    """The parent's environment, with this vsim first on the child's import path (and,
    for a child of ``one_recording``, mimalloc's purge off unless the user set it)."""
    from vsim.core.memory import MIMALLOC_PURGE_ENV, PURGE_NEVER, users_purge_delay

    root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    if one_recording:  # the user's setting, not the one an earlier recording here left
        env[MIMALLOC_PURGE_ENV] = users_purge_delay() or PURGE_NEVER
    return env


def main() -> int:
    """The child: write each recording its input asks for, answer each; exit at its end."""
    inbox = Inbox(sys.stdin.buffer)  # read from now on, while the imports run
    out = sys.stdout.buffer
    sys.stdout = sys.stderr  # the answers own standard output
    _warm_up(FIGURES_FLAG in sys.argv[1:], without_pandas=True)
    while (args := inbox.next()) is not None:
        if not gc.isenabled():  # a run came within the grace: the last one's garbage now
            _collect()
        # The collector stays off until the parent has its answer: the figures' objects
        # (a hundred thousand, in cycles) are freed after it, not by an automatic
        # collection as the answer is pickled (50-110 ms on the run's critical path).
        gc.disable()
        answer = _write(args, inbox)
        if answer is None:  # its parent went away between the run and its verdicts
            break
        Message(answer).write_to(out)
        del args, answer
        # ... nor before the input ends, when the exit frees them: `vsim run` waits for
        # this process to exit, and the collection took 60-86 ms. Idle past the grace
        # (a campaign worker flying its next run), it collects.
        if not inbox.within(ANSWER_GRACE_S):
            _collect()
    return 0


class Inbox:
    """The child's input, read by a thread of its own as it comes, unpickled when taken.

    Why a thread: the parent's write of a run (its columns: 2 MB for 100 s flown, 22 MB
    for 1,100 s) waits, once the pipe is full, until the child reads it, and ``vsim
    run``'s child is still importing (rerun, matplotlib: :func:`_warm_up`) when a short
    run's flight ends: the parent waited 0.06-0.53 s there for the imports to finish
    (three 100-s runs of the long approach) instead of working out the metrics and
    drawing its figures. The thread takes the bytes while the imports run; what they
    are is unpickled in the child's main thread, after them (so no class is imported
    from the reader's thread).
    """

    def __init__(self, stream: Any) -> None:
        self._queue: queue.SimpleQueue[_Raw | BaseException | None] = queue.SimpleQueue()
        self._held: list[_Raw | BaseException | None] = []
        self._ended = False
        threading.Thread(target=self._read, args=(stream,), name="vsim-inbox",
                         daemon=True).start()

    def _read(self, stream: Any) -> None:
        try:
            while (raw := read_raw_message(stream)) is not None:
                self._queue.put(raw)
        except BaseException as exc:  # noqa: BLE001 - raised where the message is taken
            self._queue.put(exc)
        else:
            self._queue.put(None)

    def next(self) -> Any:
        """The next message's object (waiting for it); None at the input's end.

        Raises
        ------
        BaseException
            What the reader met instead of the next message (a broken input, a length
            no memory holds): raised here, in the child's main thread, which exits 1.
        """
        if self._ended:
            return None
        raw = self._held.pop() if self._held else self._queue.get()
        if raw is None or isinstance(raw, BaseException):
            self._ended = True
            if raw is not None:
                raise raw
            return None
        return pickle.loads(raw[0], buffers=raw[1])

    def within(self, timeout_s: float) -> bool:
        """Whether a message, or the input's end, comes within ``timeout_s``, s (it is
        then the next one :meth:`next` takes)."""
        if self._ended or self._held:
            return True
        try:
            self._held.append(self._queue.get(timeout=timeout_s))
        except queue.Empty:
            return False
        return True


#: How long the child waits, its answer sent, for its input to end (or a next run to
#: come) before it collects that run's garbage, s: a `vsim run`'s parent closes it
#: 15-20 ms after the answer.
ANSWER_GRACE_S = 0.25


def _collect() -> None:
    """Free the last run's garbage: the collector on, the young generations collected,
    the native heap's freed pages given back."""
    from vsim.core.memory import release_freed_memory

    gc.enable()
    gc.collect(1)
    release_freed_memory()


def _write(args: dict[str, Any], inbox: Inbox) -> tuple[str, str, dict[int, str | None]] | None:
    """One recording, then the report figures it takes: ("ok", "", figures) or
    ("error", why, {}) (then it takes none: the parent draws them all); None when the
    input ends before the run's verdicts come (:meth:`RecordingChild.send_verdicts`).

    The flight is recorded as soon as the run comes; the verdicts, taken from ``inbox``
    after it, finish the recording. They are read even when the flight's part failed,
    so that the next message read is the next run's.
    """
    from vsim.outputs.recording import RecordingDraft

    draft, error = None, None
    try:
        draft = RecordingDraft(args["th"], args["out_dir"], rate_hz=args["rate_hz"])
    except Exception as exc:  # noqa: BLE001 - the parent raises it, naming the file
        traceback.print_exc()
        error = exc
    verdicts = inbox.next()
    if verdicts is None:
        return None
    if draft is not None:
        try:
            draft.finish(metrics=verdicts["metrics"], rows=verdicts["rows"],
                         flown=verdicts["flown"])
        except Exception as exc:  # noqa: BLE001 - as above
            traceback.print_exc()
            error = exc
        del draft
    if error is not None:
        return ("error", f"{type(error).__name__}: {error}", {})
    figures = args.get("figures")
    if figures is None:
        return ("ok", "", {})
    from vsim.outputs.report import draw_taken

    try:
        return ("ok", "", draw_taken(args["th"], figures["case"],
                                     FigureClaims(figures["claims"]).take))
    except Exception:  # noqa: BLE001 - the parent draws what was taken, raising it there
        traceback.print_exc()
        return ("ok", "", {})


def _exit_now(code: int) -> None:
    """Exit without the interpreter's teardown, once the input has ended.

    Every recording was written whole by plain file I/O and answered before its input
    ended, so nothing is left to flush but the error stream; the teardown (rerun's
    threads, pyarrow's and matplotlib's modules) took 0.3-0.5 s, for which ``vsim run`` waited
    at its end (:func:`close`).
    """
    sys.stderr.flush()
    os._exit(code)


def _warm_up(figures: bool, without_pandas: bool = False) -> None:
    """Import what a recording needs before the first one arrives (and with ``figures``
    what the report's figures need): the child is started early (:func:`prestart`), so
    this runs while the parent still flies. ``without_pandas`` (the child's own, not a
    caller's in its process): pandas is hidden first
    (:func:`vsim.core.lean_imports.hide_pandas`: pyarrow's first ``pa.array`` would
    import it, unused).

    The modules' objects live as long as the child: its collector is off while they
    load, and they are then frozen out of its collections (``gc.freeze``). Its full
    passes over them as they loaded took 110 ms (a run's child that was still warming
    up when its run arrived), and each later pass would scan them again. What the
    imports left in cycles is frozen with them, once a child (about 9,000 objects,
    found by a collection after ``gc.unfreeze``); the first figure, drawn after, is
    the collector's as any other.
    """
    gc.disable()
    try:
        if without_pandas:
            from vsim.core.lean_imports import hide_pandas

            hide_pandas()
        _import_for(figures)
    finally:
        gc.freeze()
        gc.enable()
    if figures:  # matplotlib's first figure (its fonts, its caches), beside the flight
        from vsim.core.figures import new_figure

        new_figure(1.0, 1.0)


def _import_for(figures: bool) -> None:
    """The imports of :func:`_warm_up`."""
    import numpy as np
    import pyarrow as pa

    import vsim.outputs.recording  # noqa: F401
    from vsim.core.memory import purge_native_heap_promptly

    purge_native_heap_promptly()  # before rerun loads, as vsim.outputs.recording_layout does
    import rerun  # noqa: F401
    import rerun.blueprint  # noqa: F401

    import vsim.outputs.recording_layout  # noqa: F401

    # rerun's archetypes build their arrays with pa.array: its first call's own set-up
    pa.array(np.zeros(1))
    if not figures:
        return
    # the report's figures it will share (RecordingChild's figures_case): matplotlib too
    import vsim.core.figures  # noqa: F401
    import vsim.outputs.report  # noqa: F401


def _run_main() -> int:
    """:func:`main`'s exit status; an error that escapes it printed, and exit 1 (130 for
    a Ctrl-C, as a shell reports it).

    Every end goes through :func:`_exit_now`: the interpreter's own shutdown, with the
    :class:`Inbox` thread blocked in a read of standard input (holding its buffer's
    lock), aborted the child ("could not acquire lock for <stdin> at interpreter
    shutdown"), and the parent read that signal instead of the error.
    """
    try:
        return main()
    except KeyboardInterrupt:
        print("KeyboardInterrupt", file=sys.stderr)  # the parent's last line, not an older
        return 130
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 1
    except BaseException:  # noqa: BLE001 - its last line is what the parent reports
        traceback.print_exc()
        return 1


if __name__ == "__main__":
    _exit_now(_run_main())
