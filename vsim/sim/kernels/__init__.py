"""The emulation loop compiled (:mod:`vsim.sim.kernels.loop`).

Every law is written once, as a ``@jit`` step function in its own layer's module, which
its class calls from Python and the loop calls compiled: the ILS task
(:func:`vsim.task.task_law.task_step`), the pilot model
(:func:`vsim.task.pilot_law.pilot_step`), the lateral response feedback and its
sensors (:mod:`vsim.vss.feedback_law`, :mod:`vsim.vss.sensors`), the direct law
(:func:`vsim.vss.direct.direct_commands`), the feel (:mod:`vsim.vss.feel`), the pitch-following law
(:func:`vsim.vss.following.pitch_command`), the safety pilot
(:func:`vsim.vss.safety.safety_check`) and the aileron lag
(:func:`vsim.targets.aileron_lag.lag_step`).

Conventions shared by the laws:

- ``pack_*(obj, ...)`` / ``obj.packed()`` (Python) return a law's parameters ``P`` and
  state ``S`` as 1-D float64 arrays (integers and flags stored as floats), plus any
  pre-drawn noise ``Z`` (2-D float64); the object is not changed.
- The compiled functions take ``P`` and ``S`` (and ``Z``) and change ``S`` in place.
- ``math.hypot`` is not used: CPython and numba round it their own ways.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numba
from numba.core.caching import UserProvidedCacheLocator

from vsim.core.compiled import jit

__all__ = ["compiled_here", "jit", "loop_cache_folder"]

#: What a first compile of the loop costs, as the notice says it: 58 s and 80 s with an
#: empty cache on the shared 2-core development machine (numba 0.68, 24 Dec 2026, README).
COMPILE_COST_TEXT = "about 1-1.5 min"


def loop_cache_folder() -> Path:
    """The folder this checkout's numba reads and writes the loop's machine code in.

    numba keeps one subfolder of its cache folder (``numba.config.CACHE_DIR``, which
    :mod:`vsim.core.compiled` names by the kernels' sources) per folder of source
    files: ``<folder name>_<sha1 of the folder's absolute path>``
    (``numba.core.caching._CacheLocator.get_suitable_cache_subpath``). Another
    checkout of the same sources has its own, which this one never reads.
    """
    # the path as imported, not resolved: numba hashes os.path.abspath of the code's file
    loop_py = os.path.join(os.path.dirname(os.path.abspath(__file__)), "loop.py")
    return Path(numba.config.CACHE_DIR) / UserProvidedCacheLocator.get_suitable_cache_subpath(
        loop_py)


def compiled_here() -> bool:
    """Whether this checkout's numba has the compiled loop cached (else its first use
    compiles it): the index of ``frame_step`` for this Python in :func:`loop_cache_folder`."""
    tag = f"py{sys.version_info[0]}{sys.version_info[1]}{getattr(sys, 'abiflags', '')}"
    return any(loop_cache_folder().glob(f"loop.frame_step-*.{tag}.nbi"))
