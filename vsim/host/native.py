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
from numba import njit, types
from numba.extending import intrinsic, register_jitable

# first: it names numba's cache folder by the loop's sources, this file's among them,
# before any function here is decorated (vsim.core.compiled)
import vsim.core.compiled  # noqa: F401
from vsim.host import read_math as rm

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
#: :func:`frame_handles`' layout after :func:`inner_handles`': the engines' count, the
#: measured nodes (:meth:`vsim.host.jsbsim_host.Host.read`'s 22, in its order), the
#: three surface positions, the gust's eleven (:meth:`vsim.host.atmosphere.Atmosphere.gust`'s,
#: in its order), then each engine's thrust and, after them, each engine's throttle command.
H_ENGINES, H_MEASURED, H_SURFACES, H_GUST, H_THRUST = 13, 14, 36, 39, 50
#: How many nodes each part of :func:`frame_handles` takes.
N_MEASURED, N_SURFACES, N_GUST = 22, 3, 11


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
    if len(reads) != 6 or len(writes) != 3:
        return None
    return _handles(fdm, [*reads, *writes])


def frame_handles(fdm: Any, reads: Sequence[Any], writes: Sequence[Any],
                  measured: Sequence[Any], surfaces: Sequence[Any], gust: Sequence[Any],
                  thrust: Sequence[Any], throttles: Sequence[Any]) -> np.ndarray | None:
    """:func:`inner_handles` and the rest of a frame's nodes: what the compiled loop needs
    to make a whole frame's JSBSim calls (its outer step's writes and step, its inner
    steps, the next frame's measurements and gust), or None (the Python path then).

    Parameters
    ----------
    fdm, reads, writes
        As :func:`inner_handles`'.
    measured : sequence of jsbsim.FGPropertyNode
        :meth:`vsim.host.jsbsim_host.Host.read`'s 22 nodes, in its order.
    surfaces : sequence of jsbsim.FGPropertyNode
        The elevator, aileron and rudder positions, rad (a native host's: vsim's signs).
    gust : sequence of jsbsim.FGPropertyNode
        :meth:`vsim.host.atmosphere.Atmosphere.gust`'s eleven nodes, in its order.
    thrust, throttles : sequence of jsbsim.FGPropertyNode
        Each engine's thrust, lbf, and throttle command, 0..1 (as many of each).

    Returns
    -------
    ndarray of int64, or None
        Addresses in the :data:`H_RUN` ... :data:`H_THRUST` layout, valid as
        :func:`inner_handles`' are.
    """
    if (len(reads), len(writes), len(measured), len(surfaces), len(gust)) != (
            6, 3, N_MEASURED, N_SURFACES, N_GUST) or len(thrust) != len(throttles):
        return None
    nodes = [*reads, *writes, *measured, *surfaces, *gust, *thrust, *throttles]
    handles = _handles(fdm, nodes)
    if handles is None:
        return None
    return np.concatenate([handles[:H_SIZE], [len(thrust)], handles[H_SIZE:]]).astype(np.int64)


def _handles(fdm: Any, nodes: Sequence[Any]) -> np.ndarray | None:
    """The three functions' addresses, the executive's and every node's, or None."""
    if os.environ.get("VSIM_NATIVE_STEP", "1") == "0":
        return None
    import jsbsim
    from numba import config

    lib = _library()
    if lib is None or config.DISABLE_JIT:
        return None
    # the module's own classes only: a subclass's override (its run, say) would be skipped
    if type(fdm) is not jsbsim.FGFDMExec or any(
            type(n) is not jsbsim.FGPropertyNode for n in nodes):
        return None
    run, get, put, vt_fdm, vt_node = lib
    ranges = _readable_ranges()
    objects = [wrapped_pointer(fdm, vt_fdm, ranges)]
    objects += [wrapped_pointer(node, vt_node, ranges) for node in nodes]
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


#: :func:`read_measured`'s references, as :meth:`vsim.host.jsbsim_host.Host.read` holds
#: them: the trim's heading (rad), the earth's radius (ft), the trim's load factor, its
#: latitude and longitude (rad) and the latitude's cosine.
R_PSI, R_RADIUS, R_NZ, R_LAT, R_LON, R_COS_LAT, R_SIZE = range(7)

# the host's read math (vsim.host.read_math), compiled: the Python reads call the same
# functions as they are; the one they call among themselves is made callable here
register_jitable(rm.ieee_remainder)
remainder = njit(cache=True)(rm.ieee_remainder)
_heading = njit(cache=True)(rm.heading_rad)
_load_factor = njit(cache=True)(rm.load_factor_change_g)
_north = njit(cache=True)(rm.north_ft)
_east = njit(cache=True)(rm.east_ft)
_throttle = njit(cache=True)(rm.clipped_throttle)
_side_gust = njit(cache=True)(rm.side_gust)


@njit(cache=True)
def read_measured(H: np.ndarray, R: np.ndarray, m: np.ndarray) -> None:
    """:meth:`vsim.host.jsbsim_host.Host.read` made from the compiled loop: the same
    nodes (:func:`frame_handles`), the same :mod:`vsim.host.read_math`, into ``m`` (the
    host's buffer)."""
    get, a = H[H_GET], H_MEASURED
    for i in range(7):  # theta, q, alpha, beta, p, r, phi
        m[i] = node_get(get, H[a + i])
    m[7] = _heading(node_get(get, H[a + 7]), R[R_PSI])
    for i in range(8, 11):  # vt, gamma, h-dot
        m[i] = node_get(get, H[a + i])
    m[11] = _load_factor(node_get(get, H[a + 20]), node_get(get, H[a + 21]), R[R_NZ])
    m[12] = node_get(get, H[a + 11])  # h
    m[13] = node_get(get, H[a + 12])  # h above ground
    m[14] = _north(node_get(get, H[a + 13]), R[R_LAT], R[R_RADIUS])
    m[15] = _east(node_get(get, H[a + 14]), R[R_LON], R[R_RADIUS], R[R_COS_LAT])
    n_eng = H[H_ENGINES]
    thrust = 0.0
    for i in range(n_eng):
        thrust += node_get(get, H[H_THRUST + i])
    m[16] = thrust
    for i in range(N_SURFACES):
        m[17 + i] = node_get(get, H[H_SURFACES + i])
    m[20] = node_get(get, H[a + 15])  # q-dot
    m[21] = node_get(get, H[a + 19])  # throttle position
    for i in range(3):  # n_y, p-dot, r-dot
        m[22 + i] = node_get(get, H[a + 16 + i])


@njit(cache=True)
def read_side_gust(H: np.ndarray, g: np.ndarray) -> None:
    """:meth:`vsim.host.atmosphere.Atmosphere.gust` made from the compiled loop, into
    ``g`` (v_g ft/s, p_g, r_g rad/s): the same nodes, :func:`vsim.host.read_math.side_gust`."""
    get, a = H[H_GET], H_GUST
    tn, te, td = node_get(get, H[a]), node_get(get, H[a + 1]), node_get(get, H[a + 2])
    wn, we, wd = node_get(get, H[a + 3]), node_get(get, H[a + 4]), node_get(get, H[a + 5])
    p_turb, r_turb = node_get(get, H[a + 6]), node_get(get, H[a + 7])
    phi, theta, psi = node_get(get, H[a + 8]), node_get(get, H[a + 9]), node_get(get, H[a + 10])
    g[0], g[1], g[2] = _side_gust(tn, te, td, wn, we, wd, p_turb, r_turb, phi, theta, psi)


@njit(cache=True)
def command_frame(H: np.ndarray, elevator_rad: float, aileron_rad: float, rudder_rad: float,
                  throttle: float) -> None:
    """A native host's :meth:`vsim.host.jsbsim_host.Host.command` made from the compiled
    loop: the three servo commands, then the throttle, clipped to 0..1, to every engine."""
    put, w = H[H_SET], H_WRITE
    node_set(put, H[w], elevator_rad)
    node_set(put, H[w + 1], aileron_rad)
    node_set(put, H[w + 2], rudder_rad)
    th = _throttle(throttle)
    n_eng = H[H_ENGINES]
    for i in range(n_eng):
        node_set(put, H[H_THRUST + n_eng + i], th)
