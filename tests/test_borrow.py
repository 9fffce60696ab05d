"""The compiled loop's borrowed arrays (vsim.sim.kernels.borrow): the same data, uncounted."""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from vsim.sim.kernels.borrow import borrowed


def _law(P: np.ndarray, S: np.ndarray, x: float) -> float:
    """A law's shape: a parameter read only inside a branch (numba's pruning misses its
    reference), a state written in place."""
    pos = S[0]
    if P[0] * pos < P[1]:
        pos = x + P[2] * pos
    S[0] = pos
    return pos


law = njit(_law)


def _workspace_step(W: np.ndarray, I: np.ndarray, x: float) -> float:
    """Views of a workspace passed to the law, as the loop's kernels make them."""
    P, S = W[I[0]:I[0] + I[1]], W[I[2]:I[2] + I[3]]
    Z = W[I[4]:I[4] + 4].reshape((2, 2))
    Z[1, 0] = law(P, S, x)
    return Z[0, 1]


counted = njit(_workspace_step)


@njit
def uncounted(W: np.ndarray, I: np.ndarray, x: float) -> float:
    return counted(borrowed(W), borrowed(I), x)


def _workspace() -> tuple[np.ndarray, np.ndarray]:
    W = np.array([1.0, 0.5, 2.0, 0.25, 7.0, 8.0, 9.0, 10.0])
    return W, np.array([0, 3, 3, 1, 4], dtype=np.int64)


def test_a_borrowed_workspace_reads_and_writes_the_callers_array() -> None:
    W, I = _workspace()
    W2, I2 = _workspace()
    assert uncounted(W, I, 3.0) == counted(W2, I2, 3.0) == 8.0
    # the law's state and the 2-D view's cell are written into the caller's array
    np.testing.assert_array_equal(W, W2)
    assert W[3] == 3.0 + 2.0 * 0.25 and W[6] == W[3]
    assert uncounted(W, I, 3.0) == 8.0  # again, with the state the first call left


def test_borrowed_is_the_array_itself_in_python() -> None:
    W, _ = _workspace()
    assert borrowed(W) is W


@intrinsic
def _owner(typingctx, arr):
    """The address of ``arr``'s owner (its meminfo), 0 for none."""

    def codegen(context, builder, signature, args):
        ary = context.make_array(arr)(context, builder, value=args[0])
        return builder.ptrtoint(ary.meminfo, ir.IntType(64))

    return types.int64(arr), codegen


@njit
def _owners(W: np.ndarray) -> tuple[int, int, int, int]:
    """The owners of ``W``, of its borrowed self, a slice and a 2-D view of that."""
    B = borrowed(W)
    return _owner(W), _owner(B), _owner(B[2:5]), _owner(B[4:8].reshape((2, 2)))


def test_a_borrowed_array_and_its_views_have_no_owner() -> None:
    W, _ = _workspace()
    own, mine, view, view2 = _owners(W)
    assert own != 0, "an array from Python has an owner in compiled code"
    assert mine == view == view2 == 0
