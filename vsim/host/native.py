"""JSBSim's step and property reads and writes called from the compiled loop.

Through Python, each host step the VSS inner loop makes ten calls into JSBSim's module
(six reads, three servo writes, the step), about 1 us of Python's own work a step against
JSBSim's 8-12 us. The compiled loop makes the same C++ calls itself instead
(:func:`vsim.sim.kernels.loop.native_inner_steps`): ``JSBSim::FGFDMExec::Run``,
``SGPropertyNode::getDoubleValue`` and ``setDoubleValue``, which are what the
``jsbsim`` module's ``run``, ``get_double_value`` and ``set_double_value`` call
(its ``jsbsim.pyx``), on the same objects, so a run's bits are the same either way
(tests/test_native_step.py).

The functions are the module's own exported symbols (Itanium C++ names, Linux); the
objects' addresses are read from the module's Python wrappers, each accepted only where
it points to an object whose first word is its class's virtual-table address, and only
after that word was found inside a readable mapping of this process
(``/proc/self/maps``). Anything else, a platform without those symbols, or a wrapper
laid out otherwise, gives None and the loop keeps the Python path; so does
``VSIM_NATIVE_STEP=0`` and numba's ``NUMBA_DISABLE_JIT=1``.

A C++ exception thrown by ``Run`` through the compiled loop ends the process (the Python
path turns it into a Python error): docs/architecture.md says where JSBSim throws
inside ``Run`` and why vsim's own hosts never reach those places (docs/host.md says
what a new native host must avoid, or set ``VSIM_NATIVE_STEP=0`` for).
"""

from __future__ import annotations

import ctypes
import functools
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

#: JSBSim's exported C++ functions and virtual tables the compiled loop calls or checks.
_RUN = "_ZN6JSBSim9FGFDMExec3RunEv"  # bool JSBSim::FGFDMExec::Run()
_GET = "_ZNK14SGPropertyNode14getDoubleValueEv"  # double SGPropertyNode::getDoubleValue() const
_SET = "_ZN14SGPropertyNode14setDoubleValueEd"  # bool SGPropertyNode::setDoubleValue(double)
_VTABLE_FDM = "_ZTVN6JSBSim9FGFDMExecE"
_VTABLE_NODE = "_ZTV14SGPropertyNode"
#: Where an object's first word points in its class's virtual table: past the
#: offset-to-top and the type-info pointer (Itanium C++ ABI, a class without virtual bases).
_VPTR_OFFSET = 2 * ctypes.sizeof(ctypes.c_void_p)

#: :func:`inner_handles`' layout: the three functions, the executive, the six reads
#: (theta, q, beta, p, r, phi) and the three servo commands (elevator, aileron, rudder).
H_RUN, H_GET, H_SET, H_FDM, H_READ, H_WRITE, H_SIZE = 0, 1, 2, 3, 4, 10, 13


@functools.lru_cache(maxsize=1)
def _library() -> tuple[int, int, int, int, int] | None:
    """The addresses of Run, the getter, the setter and the two virtual tables' address
    points in the loaded ``jsbsim`` module; None where any is missing."""
    try:
        from jsbsim import _jsbsim

        lib = ctypes.CDLL(_jsbsim.__file__)  # the module already loaded: the same copy
        funcs = [ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
                 for name in (_RUN, _GET, _SET)]
        tables = [ctypes.addressof(ctypes.c_char.in_dll(lib, name)) + _VPTR_OFFSET
                  for name in (_VTABLE_FDM, _VTABLE_NODE)]
    except (ImportError, OSError, AttributeError, ValueError):
        return None
    return (*funcs, *tables)  # type: ignore[return-value]


def _readable_ranges() -> list[tuple[int, int]]:
    """This process's readable mappings, ``(start, end)`` addresses (empty off Linux)."""
    try:  # bytes: a mapped file's path may be in any encoding; only the first two fields
        with open("/proc/self/maps", "rb") as f:
            lines = f.read().splitlines()
    except OSError:
        return []
    ranges = []
    for line in lines:
        fields = line.split(maxsplit=2)
        if len(fields) >= 2 and fields[1].startswith(b"r"):
            lo, _, hi = fields[0].partition(b"-")
            ranges.append((int(lo, 16), int(hi, 16)))
    return ranges


def _readable(address: int, ranges: Sequence[tuple[int, int]]) -> bool:
    size = ctypes.sizeof(ctypes.c_void_p)
    return address % size == 0 and any(lo <= address and address + size <= hi
                                        for lo, hi in ranges)


def wrapped_pointer(wrapper: Any, vptr: int, ranges: Sequence[tuple[int, int]]) -> int | None:
    """The address of the C++ object a ``jsbsim`` wrapper holds, or None.

    The wrapper's words after Python's object header are tried in turn: the first that
    points, inside a readable mapping, to a word equal to ``vptr`` (the class's
    virtual-table address point) is the object.
    """
    size = ctypes.sizeof(ctypes.c_void_p)
    base = type(wrapper).__basicsize__
    if base <= 2 * size:
        return None
    words = np.frombuffer(ctypes.string_at(id(wrapper), base), dtype=np.uintp)
    for word in (int(w) for w in words[2:]):
        if word and _readable(word, ranges) and ctypes.c_void_p.from_address(word).value == vptr:
            return word
    return None


def inner_handles(fdm: Any, reads: Sequence[Any], writes: Sequence[Any]) -> np.ndarray | None:
    """The compiled inner loop's way into JSBSim, or None (the Python path then).

    Parameters
    ----------
    fdm : jsbsim.FGFDMExec
        The host's executive.
    reads : sequence of jsbsim.FGPropertyNode
        theta_rad, q_rad_s, beta_rad, p_rad_s, r_rad_s, phi_rad, in that order.
    writes : sequence of jsbsim.FGPropertyNode
        The elevator, aileron and rudder commands, rad.

    Returns
    -------
    ndarray of int64, shape (H_SIZE,), or None
        Addresses in the :data:`H_RUN` ... :data:`H_WRITE` layout. They are valid while
        ``fdm`` and the nodes live and keep neither alive: use them while the host
        that holds them flies, never after.
    """
    if os.environ.get("VSIM_NATIVE_STEP", "1") == "0" or len(reads) != 6 or len(writes) != 3:
        return None
    import jsbsim
    from numba import config

    lib = _library()
    if lib is None or config.DISABLE_JIT:
        return None
    # the module's own classes only: a subclass's override (its run, say) would be skipped
    if type(fdm) is not jsbsim.FGFDMExec or any(
            type(n) is not jsbsim.FGPropertyNode for n in (*reads, *writes)):
        return None
    run, get, put, vt_fdm, vt_node = lib
    ranges = _readable_ranges()
    objects = [wrapped_pointer(fdm, vt_fdm, ranges)]
    objects += [wrapped_pointer(node, vt_node, ranges) for node in (*reads, *writes)]
    if any(p is None for p in objects):
        return None
    return np.array([run, get, put, *objects], dtype=np.int64)


def _call_at(ret: Any, params: list[Any]) -> Any:
    """An intrinsic's code: call the function at address ``args[0]`` with the object at
    address ``args[1]`` as ``this`` and any further arguments as they are."""
    byte_ptr = ir.IntType(8).as_pointer()
    fnty = ir.FunctionType(ret, [byte_ptr, *params])

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(fn, [builder.inttoptr(args[1], byte_ptr), *args[2:]])

    return codegen


@intrinsic
def jsbsim_run(typingctx: Any, fn: Any, this: Any) -> Any:
    """``FGFDMExec::Run()`` at address ``fn`` on the executive at ``this`` (int64s)."""
    return types.uint8(types.int64, types.int64), _call_at(ir.IntType(8), [])


@intrinsic
def node_get(typingctx: Any, fn: Any, this: Any) -> Any:
    """``SGPropertyNode::getDoubleValue()`` at ``fn`` on the node at ``this``."""
    return types.float64(types.int64, types.int64), _call_at(ir.DoubleType(), [])


@intrinsic
def node_set(typingctx: Any, fn: Any, this: Any, value: Any) -> Any:
    """``SGPropertyNode::setDoubleValue(value)`` at ``fn`` on the node at ``this``."""
    return (types.uint8(types.int64, types.int64, types.float64),
            _call_at(ir.IntType(8), [ir.DoubleType()]))
