"""A run folder written whole: staged inside itself, locked, swapped in, and checkable.

``vsim run --out DIR`` and ``vsim report DIR`` keep the folder ``DIR`` itself (its inode,
mount, mode, owner, ACLs, a shell's cwd in it) and never write a run file in place:

- ``DIR`` (a symlink resolved to its target) is checked, created with its parents
  just before the flight if new, and locked: ``DIR/.vsim-lock`` (``fcntl.flock``,
  non-blocking, holding the pid) keeps a second vsim out. Only ``DIR`` need be
  writable, not its parent. A run that writes nothing removes what was created for it.
- The run is written into ``DIR/.vsim-staging-<pid>/``, each file through a ``.part``
  beside it (:func:`written_whole`: fsynced, size-checked, renamed).
- The swap (:meth:`Stage.commit`, Ctrl-C and SIGTERM held over it) first writes
  ``DIR/.vsim-incomplete`` (the pid, "being replaced"), removes the old run's entries,
  renames the staged ones in, ``metrics.json`` and a campaign's ``status.json`` last,
  and then removes the marker. A folder that still holds the marker (a vsim killed
  mid-swap) is incomplete: :func:`check_manifest` refuses it, and the next writer,
  under the lock, replaces it whole.
- ``metrics.json["files"]`` names every file of the run with its size and sha256
  (:func:`file_manifest`); :func:`check_manifest` refuses a folder that does not match.

Hidden files a user keeps in ``DIR`` (``.gitkeep``, ``.DS_Store``) are left alone.
docs/outputs.md, "A run folder's life".
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import secrets
import shutil
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from vsim.core.errors import VsimError

HISTORY_FILE = "history.parquet"
#: The history an older vsim wrote (float64 arrays ``s0 ...``, names in a JSON header):
#: still read, never written; a run folder holding one is still a run folder.
LEGACY_HISTORY_FILE = "history.npz"
METRICS_FILE = "metrics.json"
RECORDING_FILE = "recording.rrd"
REPORT_FILE = "report.html"
STATUS_FILE = "status.json"
ERROR_FILE = "error.txt"
FIGURES_DIR = "figures"
FREQ_FILE = "freq.json"  # vsim freq's analysis of a sweep run (vsim.analysis.freq)
#: The files of a run the manifest lists (metrics.json, which holds it, is not one).
RUN_FILES = (HISTORY_FILE, LEGACY_HISTORY_FILE, RECORDING_FILE, REPORT_FILE)
#: What else a run folder may hold: a campaign's status and error, exported figures.
OTHER_ENTRIES = (METRICS_FILE, STATUS_FILE, ERROR_FILE, FIGURES_DIR, FREQ_FILE)
STAGING_PREFIX = ".vsim-staging-"
LOCK_NAME = ".vsim-lock"
#: Written first and removed last by a swap: a folder holding it is not one whole run.
MARKER_NAME = ".vsim-incomplete"
PART_SUFFIX = ".part"
#: Renamed in last by a swap, in this order: a reader trusts the folder by them.
_LAST = (METRICS_FILE, STATUS_FILE)


class RunFolderBusyError(VsimError):
    """Another vsim process is writing the run folder (exit 2: choose another ``--out``)."""


def sha256_file(path: Path) -> str:
    """The file's sha256, hex."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def file_manifest(folder: str | Path) -> dict[str, dict[str, Any]]:
    """``{name: {"bytes": size, "sha256": hex}}`` of the run files (:data:`RUN_FILES`) present."""
    out: dict[str, dict[str, Any]] = {}
    for name in RUN_FILES:
        path = Path(folder) / name
        if path.is_file():
            out[name] = {"bytes": path.stat().st_size, "sha256": sha256_file(path)}
    return out


def incomplete_swap(folder: str | Path) -> str | None:
    """What the marker of a swap a killed vsim left in ``folder`` says (None: no marker)."""
    try:
        return (Path(folder) / MARKER_NAME).read_text(encoding="utf-8", errors="replace").strip()
    except OSError:
        return None


def check_manifest(folder: str | Path, files: Iterable[str] = RUN_FILES) -> None:
    """Refuse a run folder whose ``files`` are not the ones its ``metrics.json`` lists.

    A folder a vsim was killed in while replacing its run (:data:`MARKER_NAME`) is
    refused whatever it holds. A folder without ``metrics.json``, or whose
    ``metrics.json`` has no ``files`` manifest (vsim before the manifest), is not checked.

    Parameters
    ----------
    folder : path
        The run folder.
    files : iterable of str
        The run files to check (default all of :data:`RUN_FILES`); ``vsim report``
        checks only those it keeps, as it rewrites the others from the history.

    Raises
    ------
    VsimError
        Naming the folder and the first file that differs (extra, missing, changed),
        and what makes the folder whole again.
    """
    folder = Path(folder)
    marker = incomplete_swap(folder)
    if marker is not None:
        raise VsimError(f"{folder}: incomplete: a vsim was stopped while replacing its run "
                        f"({marker or 'no details'}); run the scenario again into it")
    try:
        doc = json.loads((folder / METRICS_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return  # no readable metrics: whoever reads the folder says so in its own words
    listed = doc.get("files") if isinstance(doc, dict) else None
    if not isinstance(listed, dict):
        return
    for name in files:
        why = _manifest_mismatch(folder, name, listed.get(name))
        if why:
            fix = ("run the scenario again into it" if name in (HISTORY_FILE, LEGACY_HISTORY_FILE)
                   else f"vsim report {folder} rewrites it from the history")
            raise VsimError(f"{folder}: not one whole run: {why}; {fix}")


def _manifest_mismatch(folder: Path, name: str, entry: Any) -> str | None:
    """Why ``folder/name`` is not what the manifest's ``entry`` says (None: it is)."""
    path = folder / name
    found = path.is_file()
    if found and not isinstance(entry, dict):
        return f"{name} is not one of the run's files (metrics.json does not list it)"
    if not found:
        return f"{name} is missing" if entry is not None else None
    if path.stat().st_size != entry.get("bytes") or sha256_file(path) != entry.get("sha256"):
        return f"{name} was changed since the run wrote it (size or sha256)"
    return None


def part_path(path: Path) -> Path:
    """The temporary name :func:`written_whole` writes ``path`` under: beside it, unique."""
    return path.with_name(f"{path.name}.{os.getpid()}-{secrets.token_hex(3)}{PART_SUFFIX}")


@contextmanager
def written_whole(path: str | Path, check: Callable[[Path], None] | None = None
                  ) -> Iterator[IO[bytes]]:
    """A binary file handle whose bytes go to ``path`` whole or not at all.

    Written to a ``.part`` beside ``path`` (the same file system), flushed, fsynced,
    its size checked against what was written, ``check(part)`` run on it if given
    (it raises OSError if the bytes are not right), then renamed to ``path``. Any
    failure removes the ``.part``; an OSError names ``path``, never the ``.part``.
    """
    path = Path(path)
    tmp = part_path(path)
    try:
        with open(tmp, "wb") as fh:
            yield fh
            fh.flush()
            size = fh.tell()
            os.fsync(fh.fileno())
        on_disk = tmp.stat().st_size
        if on_disk != size:  # a short write the OS did not report
            raise OSError(errno.EIO, f"wrote {on_disk} of {size} bytes")
        if check is not None:
            check(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes_whole(path: str | Path, data: bytes,
                      check: Callable[[Path], None] | None = None) -> Path:
    """Write ``data`` to ``path`` through :func:`written_whole`; ``path``."""
    with written_whole(path, check) as fh:
        fh.write(data)
    return Path(path)


def ensure_free_space(folder: Path, need_bytes: int) -> None:
    """Raise OSError(ENOSPC) naming ``folder`` if its file system has less than ``need_bytes``."""
    free = shutil.disk_usage(folder).free
    if free < need_bytes:
        raise OSError(errno.ENOSPC, f"No space left on device (the run's outputs need about "
                      f"{need_bytes / 1e6:.1f} MB, {free / 1e6:.1f} MB free)", str(folder))


@contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM over a short step (a commit) and pass them on after it.

    Only the main thread handles signals; elsewhere (a campaign worker) a no-op.
    """
    caught: list[int] = []
    try:
        with signals_held() as caught:
            yield
    finally:  # a step that failed keeps the stop held over it: raised, the failure its context
        pass_on(caught)


@contextmanager
def signals_held() -> Iterator[list[int]]:
    """Hold Ctrl-C and SIGTERM over a short step; the list of those that came, for the
    caller to :func:`pass_on` once it has kept what the step made.

    Only the main thread handles signals; elsewhere (a campaign worker) none come. One
    the process ignores (SIG_IGN: a script's job started with ``&`` ignores Ctrl-C) is
    left ignored: held, it would stop a run that the same signal in its loop does not.
    """
    caught: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield caught
        return
    sigs = [s for s in (signal.SIGINT, signal.SIGTERM)
            if signal.getsignal(s) is not signal.SIG_IGN]
    old = {s: signal.signal(s, lambda n, _f: caught.append(n)) for s in sigs}
    try:
        yield caught
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def pass_on(caught: list[int]) -> None:
    """Deliver the signals :func:`signals_held` held, now, each once and in the order
    they came, to the handlers it held them from: Python's for Ctrl-C and ``vsim``'s for
    both raise KeyboardInterrupt (``vsim``'s noting a SIGTERM, for its exit status); one
    ignored stays ignored. Each is delivered though the one before raised: a SIGTERM
    after a Ctrl-C is still noted (exit 143), or, left to its default, ends the process."""
    _deliver(list(dict.fromkeys(caught)))


def _deliver(signums: list[int]) -> None:
    """Raise each of ``signums`` in turn, the rest after one whose handler raised."""
    if signums:
        try:
            signal.raise_signal(signums[0])
        finally:
            _deliver(signums[1:])


def _make_parents(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; the ones created, outermost first."""
    missing = [p for p in (folder, *folder.parents) if not p.exists()][::-1]
    for p in missing:
        try:
            p.mkdir()
        except FileExistsError:
            if not p.is_dir():
                raise VsimError(f"{p}: an existing file, not a folder") from None
        except NotADirectoryError:
            raise VsimError(f"{p}: a parent is an existing file, not a folder") from None
    return missing


def _ours(name: str) -> bool:
    """An entry a vsim writer makes in a run folder and removes (lock, staging, marker, part)."""
    return name.startswith(".vsim-") or name.endswith(PART_SUFFIX)


def _check_target(target: Path, shown: Path) -> None:
    """A target that is a file, or a folder of someone else's files, is refused (exit 2).

    Hidden files (``.gitkeep``, ``.DS_Store``) are allowed, and kept.
    """
    if target.exists() and not target.is_dir():
        raise VsimError(f"{shown}: the run folder is an existing file; give a folder")
    above = next(p for p in target.parents if p.exists())
    if not above.is_dir():
        raise VsimError(f"{shown}: the run folder cannot be made: {above} is an existing file")
    if target.is_dir():
        known = set(RUN_FILES) | set(OTHER_ENTRIES)
        strange = sorted(p.name for p in target.iterdir()
                         if p.name not in known and not p.name.startswith(".")
                         and not _ours(p.name))
        if strange:
            raise VsimError(f"{shown}: holds files that are not a vsim run's ({strange[0]}); "
                            "give a new or empty folder, or a run folder")


def _check_writable(target: Path, shown: Path) -> None:
    """The folder to be written (or the one it is to be made in): an OSError if not writable."""
    folder = next(p for p in (target, *target.parents) if p.exists())
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OSError(errno.EROFS if _read_only(folder) else errno.EACCES,
                      "cannot write the run folder (read-only or no permission)",
                      str(shown if folder == target else folder))


def _lock(path: Path, shown: Path) -> int:
    """Take the lock file ``path`` (non-blocking); its fd (RunFolderBusyError if held)."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise RunFolderBusyError(f"{shown}: is being written by another vsim "
                                     f"process (pid {pid}); wait for it or give another folder"
                                     ) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:  # not a lock file its last holder removed while we waited to open it
            os.ftruncate(fd, 0)
            os.pwrite(fd, str(os.getpid()).encode(), 0)
            return fd
        os.close(fd)


def _remove(path: Path) -> None:
    """Remove a file, link or folder tree; a symlink itself, never what it points to."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)  # the same bytes, no copy; nothing writes a run file in place
    except OSError:
        shutil.copy2(src, dst)


class Stage:
    """A run being written: ``path`` (inside ``target``) swapped in on :meth:`commit`."""

    def __init__(self, target: Path, shown: Path | None = None) -> None:
        self.target = target
        self.shown = shown or target
        self.path = target / f"{STAGING_PREFIX}{os.getpid()}"
        self.committed = False

    def begin(self, keep: Iterable[str] = ()) -> Path:
        """Create the staging folder, with the entries ``keep`` of the target linked in."""
        if self.path.exists():
            _remove(self.path)
        self.path.mkdir()
        for name in keep:
            src = self.target / name
            if src.is_dir():
                shutil.copytree(src, self.path / name, copy_function=_link_or_copy)
            elif src.is_file():
                _link_or_copy(str(src), str(self.path / name))
        return self.path

    @property
    def begun(self) -> bool:
        return self.path.is_dir()

    def commit(self) -> None:
        """Swap the staged run in for the target's; marked incomplete until it is done."""
        with signals_deferred():  # the swap is never split by a Ctrl-C
            write_bytes_whole(self.target / MARKER_NAME,
                              f"pid {os.getpid()}: being replaced\n".encode())
            old = [self.target / n for n in (*reversed(_LAST), *RUN_FILES, *OTHER_ENTRIES)]
            old += [p for p in self.target.iterdir() if p.name.endswith(PART_SUFFIX)]
            for path in old:
                if path.exists() or path.is_symlink():
                    _remove(path)
            staged = sorted(self.path.iterdir(),
                            key=lambda p: _LAST.index(p.name) + 1 if p.name in _LAST else 0)
            for path in staged:
                os.rename(path, self.target / path.name)
            self.path.rmdir()
            (self.target / MARKER_NAME).unlink()
            self.committed = True


def _named(exc: OSError, stage: Stage) -> OSError:
    """``exc`` naming the user's path (``DIR/recording.rrd``), not the staging folder."""
    name = exc.filename
    if isinstance(name, str):
        for inside in (stage.path, stage.target):
            try:
                rel = Path(name).relative_to(inside)
            except ValueError:
                continue
            if rel.name.endswith(PART_SUFFIX):
                rel = rel.with_name(rel.name.rsplit(".", 2)[0])
            name = str(stage.shown / rel if str(rel) != "." else stage.shown)
            break
    return OSError(exc.errno, exc.strerror or str(exc), name)


@contextmanager
def staged(target: str | Path) -> Iterator[Stage]:
    """Lock ``target`` and give a :class:`Stage` to write it; nothing is left if not committed.

    The target (a symlink resolved: the lock is on the real folder) is checked (a file,
    or a folder of non-run files, is a VsimError) and checked writable (an OSError
    naming it: the machine's error), created with its parents if need be, locked
    (:class:`RunFolderBusyError`), and staging folders a killed vsim left in it removed.
    On leaving without a commit (an error, a rejected input) the staging folder goes,
    and the target and parents created for it: no folder appears. An OSError inside
    names the user's path, never the staging folder.
    """
    shown = Path(target)
    real = Path(os.path.realpath(shown))
    _check_target(real, shown)
    _check_writable(real, shown)
    created = _make_parents(real)
    lock = real / LOCK_NAME
    fd = None
    stage = Stage(real, shown)
    try:
        try:
            fd = _lock(lock, shown)
        except OSError as exc:
            raise OSError(exc.errno, exc.strerror or str(exc), str(shown / LOCK_NAME)) from None
        for stale in real.iterdir():
            if stale.name.startswith(STAGING_PREFIX):
                _remove(stale)  # a vsim killed outright left it; we hold the lock
        yield stage
    except OSError as exc:
        raise _named(exc, stage) from None
    finally:
        if not stage.committed and stage.path.exists():
            _remove(stage.path)
        if fd is not None:
            lock.unlink(missing_ok=True)  # while holding it: a waiter re-checks the inode
            os.close(fd)
        for p in reversed(created):  # made for a run that wrote nothing: gone again
            try:
                p.rmdir()
            except OSError:
                break


def _read_only(folder: Path) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except OSError:
        return False
