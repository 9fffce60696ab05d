"""The decorator every compiled law uses, and where numba caches their machine code.

A law is written once, as a ``@jit`` step function over float64 arrays, in its own
layer (``vsim/vss``, ``vsim/targets``, ...); its class calls it from Python and
``vsim.sim.kernels`` calls it from the compiled loop. This module sits in the lowest
layer so that every law can import :data:`jit` without importing ``vsim.sim``.
``NUMBA_DISABLE_JIT=1`` turns every such function back into the plain Python it is
written in. :func:`upcoming_draws` is here too: a law that draws noise in Python
blocks hands the compiled loop the same rows, and a law below ``sim`` packs them.
"""

from __future__ import annotations

import copy
import hashlib
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba import njit

from vsim.core.paths import user_cache_dir

#: The modules whose source the compiled code depends on (globs under ``vsim/``): the
#: kernels, the laws they call, and those they take constants from (numba freezes a
#: global's value into the machine code it caches).
_SOURCES = ("sim/kernels/*.py", "sim/frame.py", "core/compiled.py", "core/flight.py",
            "core/units.py", "core/inceptors.py", "task/pilot_law.py", "task/task_law.py",
            "task/command.py", "task/spec.py", "task/slot.py", "vss/feedback_law.py",
            "vss/sensors.py", "vss/following.py", "vss/safety.py", "targets/aileron_lag.py",
            "vss/feel.py", "vss/linkage.py", "vss/direct.py",
            "vss/wing_leveler.py", "vss/six_dof_law.py", "vss/lateral_follow.py",
            "host/protocol.py", "host/native.py", "host/read_math.py")


def cache_dir() -> Path:
    """Where the compiled code is cached: one folder per version of its sources.

    numba re-compiles a function when its own file changes, not when a constant it
    took from another module does, nor when a kernel it calls does; a folder named
    by the hash of every source the kernels read makes any such change a fresh
    compile instead of stale machine code. Under ``$VSIM_CACHE_DIR`` (else
    ``$XDG_CACHE_HOME/vsim``, else ``~/.cache/vsim``; the system's temporary folder
    when that cannot be written).
    """
    pkg = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256(numba.__version__.encode())
    for pattern in _SOURCES:
        for path in sorted(pkg.glob(pattern)):
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    folder = user_cache_dir() / "numba" / digest.hexdigest()[:16]
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = Path(tempfile.gettempdir()) / "vsim-numba" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    return folder


# before any law is decorated: numba picks a function's cache folder then
numba.config.CACHE_DIR = str(cache_dir())

#: The decorator of every compiled function: cached on disk (a process after the first
#: loads the machine code instead of compiling it), no fast-math (IEEE order kept).
jit = njit(cache=True, nogil=True)


def upcoming_draws(rng: Any, block: Sequence | np.ndarray | None, index: int, block_rows: int,
                   n_rows: int) -> np.ndarray:
    """The next ``n_rows`` rows of standard normals a law drawing in blocks would use.

    The pilot's remnant and the lateral sensors draw ``standard_normal((block_rows, 3))``
    blocks and take a row per call: the rows of the current ``block`` from ``index`` on,
    then whole blocks from a copy of ``rng`` (which is left unchanged).

    Parameters
    ----------
    rng : numpy.random.Generator
        The object's generator (copied, not advanced).
    block : list or ndarray or None
        The block of rows the object is taking rows from (None or empty: none yet).
    index : int
        The row of ``block`` the next call takes.
    block_rows : int
        Rows the object draws at a refill (> 0).
    n_rows : int
        Rows wanted.

    Returns
    -------
    ndarray, shape (n_rows, 3)
        Row k is the k-th future call's draws.
    """
    parts = [np.asarray(block[index:], dtype=float).reshape(-1, 3)] if (
        block is not None and index < block_rows) else []
    have = sum(len(z) for z in parts)
    rng = copy.deepcopy(rng)
    while have < n_rows:
        parts.append(rng.standard_normal((block_rows, 3)))
        have += block_rows
    rows = np.concatenate(parts) if parts else np.zeros((0, 3))
    return np.ascontiguousarray(rows[:n_rows])
