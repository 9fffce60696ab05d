"""The emulation loop compiled: the ILS task, the pilot model and the VSS laws in numba.

The laws already written once (:func:`vsim.vss.safety.safety_check`,
:func:`vsim.vss.following.pitch_command`, :func:`vsim.targets.aileron_lag.lag_step`,
:func:`vsim.task.pilot_law.pilot_step`) are ``@jit`` step functions in their own modules,
which their classes and this package both call. For the rest the readable classes
(:class:`vsim.task.approach.IlsTask`, :class:`vsim.vss.feedback.ResponseFeedback`) are still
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

from pathlib import Path

import numba

from vsim.core.compiled import cache_dir, jit, upcoming_draws

# the task's command to the pilot, as the pilot's law lays it out (NaN is None)
from vsim.task.pilot_law import (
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
