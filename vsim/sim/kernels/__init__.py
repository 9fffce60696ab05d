"""The emulation loop compiled: the ILS task, the pilot model and the VSS laws in numba.

The laws already written once (:func:`vsim.task.task_law.task_step`,
:func:`vsim.vss.safety.safety_check`, :func:`vsim.vss.following.pitch_command`,
:func:`vsim.targets.aileron_lag.lag_step`) are ``@jit`` step functions in their own
modules, which their classes and this package both call. For the rest the readable
classes (:class:`vsim.task.pilot.Pilot`, :class:`vsim.vss.feedback.ResponseFeedback`) are still
the reference: each module here holds the same arithmetic, in the same order, over flat
float64 arrays, so that a compiled run gives the same bits as the reference run;
``tests/test_kernel_*.py`` hold them to it.

Conventions shared by the modules:

- ``pack_*(obj, ...)`` (Python) reads a freshly built reference object and returns
  its parameters ``P`` and state ``S`` as 1-D float64 arrays (integers and flags
  stored as floats), plus any pre-drawn noise ``Z`` (2-D float64).
- The compiled functions take ``P`` and ``S`` (and ``Z``) and change ``S`` in place.
- Python's ``min``/``max`` and numba's agree, NaN included; ``math.hypot`` does not
  (CPython rounds its own way), so neither the reference nor a kernel uses it.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numba
import numpy as np

from vsim.core.compiled import cache_dir, jit
from vsim.task.task_law import (  # the command's layout is the task's (re-exported here)
    CMD_HDOT,
    CMD_PATH_GAIN,
    CMD_PHI,
    CMD_PITCH_BIAS,
    CMD_SIZE,
    CMD_THROTTLE,
    CMD_TRACK,
    CMD_VT,
    CMD_WHEEL,
)

__all__ = ["CMD_HDOT", "CMD_PATH_GAIN", "CMD_PHI", "CMD_PITCH_BIAS", "CMD_SIZE", "CMD_THROTTLE",
           "CMD_TRACK", "CMD_VT", "CMD_WHEEL", "cache_dir", "compiled_here", "jit",
           "upcoming_draws"]


def compiled_here() -> bool:
    """Whether this machine has the compiled loop cached (else its first use compiles it)."""
    return any(Path(numba.config.CACHE_DIR).rglob("loop.frame_kernel-*.nbi"))

def upcoming_draws(rng: Any, block: list | None, index: int, block_rows: int, n_rows: int
                   ) -> np.ndarray:
    """The next ``n_rows`` rows of standard normals a reference object would use.

    The pilot's remnant and the lateral sensors draw ``standard_normal((block_rows, 3))``
    blocks and take a row per call: the rows of the current ``block`` from ``index`` on,
    then whole blocks from a copy of ``rng`` (which is left unchanged).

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
