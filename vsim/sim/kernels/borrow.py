"""Arrays the compiled loop reads and writes without counting references to them.

numba counts the references to every array a compiled function holds: each array
argument and each view made of one (``P = W[a:b]``) is an atomic increment of its
owner's count, and its end an atomic decrement. Its reference-count pruning removes the
pairs it can match, but not a decrement joined from two branches (an array last used
inside an ``if``), which every law has. On the ILS approach the loop made about 220
such pairs a frame, each increment a locked instruction (``lock incq``) that stalls
the core: 9 % of perf's samples of a 340-s run, and the loop 5-7 % faster without.

A borrowed array is the same array (data, shape, strides, numba type) with no owner:
the counting functions skip an array without one, and the views made of it have none
either. Safe where the caller keeps the array alive for the whole call and nothing made
of it outlives the call, as in the loop's kernels: Python holds their arrays across each
call, and they return numbers only. An array a kernel allocates (``np.dot``'s product)
keeps its owner and is counted as before. The arithmetic is untouched: the same bits.

Borrow only a function's arguments: an array the function made itself is freed after
its last use as numba sees it, and a borrowed copy would then point at freed memory.
"""

from __future__ import annotations

from typing import Any

from llvmlite import ir
from numba import types
from numba.extending import intrinsic, overload


def borrowed(arr: Any) -> Any:
    """``arr`` without an owner in compiled code (its views uncounted); in Python
    (``NUMBA_DISABLE_JIT=1``) ``arr`` itself."""
    return arr


@intrinsic
def _ownerless(typingctx: Any, arr: Any) -> Any:
    """The array struct of ``arr`` with its owner (meminfo) and its Python parent null."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        ary = context.make_array(arr)(context, builder, value=args[0])
        ary.meminfo = ir.Constant(ary.meminfo.type, None)
        ary.parent = ir.Constant(ary.parent.type, None)
        return ary._getvalue()

    return arr(arr), codegen


@overload(borrowed)
def _borrowed_compiled(arr: Any) -> Any:
    if not isinstance(arr, types.Array):
        return None

    def impl(arr: Any) -> Any:  # numba asks the typing's parameters, annotations included
        return _ownerless(arr)

    return impl
