"""A run folder written whole: staged beside its target, locked, swapped in, and checkable.

``vsim run --out DIR`` and ``vsim report DIR`` never write into ``DIR`` itself: they
write into ``DIR.vsim-staging-<pid>`` beside it (the same file system), then move the
old ``DIR`` aside, rename the staging folder to ``DIR`` and delete the old one, so
``DIR`` always holds one run, never the files of two. ``DIR.vsim-lock`` (an
``fcntl.flock``, non-blocking) keeps a second vsim process out of ``DIR`` while one
writes it. ``metrics.json["files"]`` names every file of the run with its size and
sha256 (:func:`file_manifest`); :func:`check_manifest` refuses a folder that does not
match it. docs/outputs.md, "A run folder's life".
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import shutil
import signal
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vsim.errors import VsimError

HISTORY_FILE = "history.npz"
METRICS_FILE = "metrics.json"
RECORDING_FILE = "recording.rrd"
REPORT_FILE = "report.html"
#: The files of a run the manifest lists (metrics.json, which holds it, is not one).
RUN_FILES = (HISTORY_FILE, RECORDING_FILE, REPORT_FILE)
#: What else a run folder may hold: a campaign's status and error, exported figures.
OTHER_ENTRIES = (METRICS_FILE, "status.json", "error.txt", "figures")
STAGING_TAG = ".vsim-staging-"
OLD_TAG = ".vsim-old-"
LOCK_SUFFIX = ".vsim-lock"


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


def check_manifest(folder: str | Path) -> None:
    """Refuse a run folder whose files are not the ones its ``metrics.json`` lists.

    A folder without ``metrics.json``, or whose ``metrics.json`` has no ``files``
    manifest (vsim before the manifest), is not checked.

    Raises
    ------
    VsimError
        Naming the folder and the first file that differs (extra, missing, changed).
    """
    folder = Path(folder)
    try:
        doc = json.loads((folder / METRICS_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return  # no readable metrics: whoever reads the folder says so in its own words
    listed = doc.get("files") if isinstance(doc, dict) else None
    if not isinstance(listed, dict):
        return
    found = {n for n in RUN_FILES if (folder / n).is_file()}
    why = None
    for name in RUN_FILES:
        entry = listed.get(name)
        if name in found and not isinstance(entry, dict):
            why = f"{name} is not one of the run's files (metrics.json does not list it)"
        elif name not in found and entry is not None:
            why = f"{name} is missing"
        elif name in found:
            path = folder / name
            if path.stat().st_size != entry.get("bytes") or sha256_file(path) != entry.get(
                    "sha256"):
                why = f"{name} was changed since the run wrote it (size or sha256)"
        if why:
            raise VsimError(f"{folder}: not one whole run: {why}; run it again "
                            "(or vsim report it from its history)")


def write_bytes_whole(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through ``path.part``, checked, and rename it into place.

    A failure (a full disk) removes the ``.part`` and raises an OSError naming ``path``:
    a final name never holds a cut file.
    """
    tmp = path.with_name(path.name + ".part")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
        if tmp.stat().st_size != len(data):  # a short write the OS did not report
            raise OSError(errno.EIO, f"wrote {tmp.stat().st_size} of {len(data)} bytes")
        tmp.replace(path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
    return path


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
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    sigs = (signal.SIGINT, signal.SIGTERM)
    old = {s: signal.signal(s, lambda n, _f: caught.append(n)) for s in sigs}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        if caught:
            raise KeyboardInterrupt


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


def _check_target(target: Path) -> None:
    """A target that is a file, or a folder of someone else's files, is refused (exit 2)."""
    if target.exists() and not target.is_dir():
        raise VsimError(f"{target}: the run folder is an existing file; give a folder")
    above = next(p for p in target.parents if p.exists())
    if not above.is_dir():
        raise VsimError(f"{target}: the run folder cannot be made: {above} is an existing file")
    if target.is_dir():
        known = set(RUN_FILES) | set(OTHER_ENTRIES)
        strange = sorted(p.name for p in target.iterdir()
                         if p.name not in known and not p.name.endswith(".part"))
        if strange:
            raise VsimError(f"{target}: holds files that are not a vsim run's ({strange[0]}); "
                            "give a new or empty folder, or a run folder")


def _lock(path: Path, target: Path) -> int:
    """Take the lock file ``path`` (non-blocking); its fd (RunFolderBusyError if held)."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise RunFolderBusyError(f"{target}: is being written by another vsim "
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


def _remove_tree(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)  # the same bytes, no copy; nothing writes a run file in place
    except OSError:
        shutil.copy2(src, dst)


class Stage:
    """A run being written: ``path`` (the staging folder) becomes ``target`` on :meth:`commit`."""

    def __init__(self, target: Path) -> None:
        self.target = target
        self.path = target.with_name(f"{target.name}{STAGING_TAG}{os.getpid()}")
        self.committed = False

    def begin(self, keep: Iterable[str] = ()) -> Path:
        """Create the staging folder, with the entries ``keep`` of the target linked in."""
        _remove_tree(self.path)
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
        """Swap the staging folder in as the target; the old target goes."""
        old = self.target.with_name(f"{self.target.name}{OLD_TAG}{os.getpid()}")
        with signals_deferred():  # the two renames are never split by a Ctrl-C
            moved = self.target.exists()
            if moved:
                os.rename(self.target, old)
            try:
                os.rename(self.path, self.target)
            except OSError:
                if moved:
                    os.rename(old, self.target)
                raise
            self.committed = True
        if moved:
            _remove_tree(old)


@contextmanager
def staged(target: str | Path) -> Iterator[Stage]:
    """Lock ``target`` and give a :class:`Stage` to write it; nothing is left if not committed.

    The target is checked (a file, or a folder of non-run files, is a VsimError),
    its parent created if need be and checked writable (an OSError naming it: the
    machine's error), the lock taken (:class:`RunFolderBusyError`), and staging or old
    folders a killed vsim left beside it removed. On leaving without a commit
    (an error, a rejected input) the staging folder, and any parent created for
    it, are removed: no folder appears.
    """
    target = Path(target).absolute()
    _check_target(target)
    created = _make_parents(target.parent)
    lock = target.with_name(target.name + LOCK_SUFFIX)
    fd = None
    stage = Stage(target)
    try:
        for folder in (target.parent, target):  # the old run is moved aside, then deleted
            if folder.exists() and not os.access(folder, os.W_OK | os.X_OK):
                raise OSError(errno.EROFS if _read_only(folder) else errno.EACCES,
                              "cannot write the run folder (read-only or no permission)",
                              str(folder))
        try:
            fd = _lock(lock, target)
        except OSError as exc:
            raise OSError(exc.errno, exc.strerror or str(exc), str(lock)) from None
        for stale in target.parent.glob(f"{target.name}.vsim-*-*"):
            if STAGING_TAG in stale.name or OLD_TAG in stale.name:
                _remove_tree(stale)  # a vsim killed outright left it; we hold the lock
        yield stage
    finally:
        if not stage.committed:
            _remove_tree(stage.path)
        if fd is not None:
            lock.unlink(missing_ok=True)  # while holding it: a waiter re-checks the inode
            os.close(fd)
        if not target.exists():
            for p in reversed(created):
                try:
                    p.rmdir()
                except OSError:
                    break


def _read_only(folder: Path) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except OSError:
        return False
