"""Giving the C heap's freed memory back to the system between runs (Linux, glibc).

A campaign worker flies run after run in one process. The native libraries a run uses
(the Rerun SDK's batcher threads, JSBSim, Arrow) free what they allocate, but glibc keeps
the freed pages of each thread's arena for reuse: measured, a worker's resident set grew
8.8 MiB a run (a 60-s ILS approach with every output) though Python's own heap stayed
flat (tracemalloc), and 2.7 MiB for each recording of 90 signals x 3,690 rows written and
dropped; ``malloc_trim(0)`` after each recording gave back all but 0.9 MiB of it
(benchmarks/output_cost.py ``--memory``).

The Rerun SDK allocates through its own mimalloc, which glibc's trim cannot reach, and
the SDK (0.47) never drops a Python-made recording stream, only disconnects it
(rerun-io/rerun#2116): each recording leaves its stream and its blueprint's stream,
two threads each, alive for the process's life. mimalloc keeps what those threads freed
for 10 ms before handing pages back, and an idle thread never gets round to it:
measured, +7.1 MiB a recording (92 signals, 100 s at 10 Hz, written 12 times in one
process), +2.6 MiB with the purge at once (:func:`purge_native_heap_promptly`).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import os
import sys
from collections.abc import Callable


@functools.cache
def _malloc_trim() -> Callable[[int], int] | None:
    """glibc's ``malloc_trim``, or None (another C library, another system)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        trim = libc.malloc_trim
    except (OSError, AttributeError):  # musl and others have no malloc_trim
        return None
    trim.argtypes, trim.restype = [ctypes.c_size_t], ctypes.c_int
    return trim


def release_freed_memory() -> bool:
    """Return the C heap's free pages to the system; whether it could (glibc only)."""
    trim = _malloc_trim()
    if trim is None:
        return False
    trim(0)
    return True


#: mimalloc's option, read when the Rerun SDK's library loads: purge freed pages at once.
MIMALLOC_PURGE_ENV = "MIMALLOC_PURGE_DELAY"
#: Its value that never purges: for a process that exits after one recording
#: (:func:`vsim.outputs.recording_child.prestart`).
PURGE_NEVER = "-1"


#: The value :func:`purge_native_heap_promptly` set in this process's environment, if it
#: set one (then not the user's).
_set_here: list[str] = []


def purge_native_heap_promptly() -> None:
    """Have the Rerun SDK's mimalloc give freed pages back at once (before rerun loads).

    Called where vsim first imports rerun; a user's own ``MIMALLOC_PURGE_DELAY`` wins,
    and once the SDK's library is loaded the setting no longer changes anything.
    """
    if MIMALLOC_PURGE_ENV not in os.environ:
        os.environ[MIMALLOC_PURGE_ENV] = "0"
        _set_here[:] = ["0"]


def users_purge_delay() -> str | None:
    """The user's own ``MIMALLOC_PURGE_DELAY``, or None: unset, or the one
    :func:`purge_native_heap_promptly` set here (an earlier recording in this process)."""
    value = os.environ.get(MIMALLOC_PURGE_ENV)
    return None if value is None or _set_here == [value] else value
