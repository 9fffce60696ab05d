"""The emulation loop compiled: the ILS task, the pilot model and the VSS laws in numba.

The laws already written once (:func:`vsim.vss.safety.safety_check`,
:func:`vsim.vss.following.pitch_command`, :func:`vsim.targets.aileron_lag.lag_step`,
:mod:`vsim.vss.feedback_law`)
are ``@jit`` step functions in their own modules, which their classes and this
package both call. For the rest the readable classes (:class:`vsim.task.approach.IlsTask`,
:class:`vsim.task.pilot.Pilot`) are still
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

__all__ = ["cache_dir", "compiled_here", "jit", "upcoming_draws"]


def compiled_here() -> bool:
    """Whether this machine has the compiled loop cached (else its first use compiles it)."""
    return any(Path(numba.config.CACHE_DIR).rglob("loop.frame_kernel-*.nbi"))

# The task's command to the pilot (vsim.task.pilot.Command) as a float64[8]; NaN is None.
CMD_HDOT = 0  # h_dot_cmd_fps
CMD_VT = 1  # vt_cmd_fps
CMD_TRACK = 2  # track_cmd_deg, NaN = None
CMD_PHI = 3  # phi_cmd_deg, NaN = None
CMD_WHEEL = 4  # wheel_deg, NaN = None
CMD_THROTTLE = 5  # throttle, NaN = None
CMD_PITCH_BIAS = 6  # pitch_bias_deg
CMD_PATH_GAIN = 7  # path_gain_scale
CMD_SIZE = 8
