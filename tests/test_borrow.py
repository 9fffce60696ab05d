"""The compiled loop's borrowed arrays (vsim.sim.kernels.borrow): the same data, uncounted."""

from __future__ import annotations

import ast
import inspect

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core.registry import CPUDispatcher
from numba.extending import intrinsic

from vsim.sim.kernels import loop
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


#: The loop's kernels Python calls every frame or host step, which borrow their arrays.
ENTRY_POINTS = ("frame_step", "inner_step", "native_inner_steps", "native_frame_rest",
                "native_frames")
#: Called from Python too, once a frame on a Python pilot's path: two arrays read, no view
#: made of them, so nothing counted to save.
UNBORROWED = ("_unflyable",)


def _loop_functions() -> dict[str, ast.FunctionDef]:
    tree = ast.parse(inspect.getsource(loop))
    return {f.name: f for f in tree.body if isinstance(f, ast.FunctionDef)}


def _borrowed_names(stmt: ast.stmt) -> list[str]:
    """The names ``stmt`` rebinds each to its own borrowed self (``W, I = borrowed(W),
    borrowed(I)``); empty for any other statement."""
    if not (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1):
        return []
    target, value = stmt.targets[0], stmt.value
    names = target.elts if isinstance(target, ast.Tuple) else [target]
    calls = value.elts if isinstance(value, ast.Tuple) else [value]
    pairs = list(zip(names, calls, strict=False))
    ok = len(names) == len(calls) and all(
        isinstance(n, ast.Name) and isinstance(c, ast.Call) and isinstance(c.func, ast.Name)
        and c.func.id == "borrowed" and len(c.args) == 1 and isinstance(c.args[0], ast.Name)
        and c.args[0].id == n.id for n, c in pairs)
    return [n.id for n, _ in pairs] if ok else []


def test_the_kernels_python_calls_are_the_ones_that_borrow() -> None:
    """Every compiled function the loop's Python side names is listed here: a new one
    must borrow its arrays or say why not."""
    funcs = _loop_functions()
    kernels = {n for n, v in vars(loop).items() if isinstance(v, CPUDispatcher)}
    called = {n.id for name, f in funcs.items() if name not in kernels
              for n in ast.walk(f) if isinstance(n, ast.Name) and n.id in kernels}
    assert called == set(ENTRY_POINTS) | set(UNBORROWED)


def test_the_entry_points_borrow_every_array_first_and_only_arguments() -> None:
    """Each entry point rebinds each array argument to its borrowed self before anything
    else; ``borrowed`` is called nowhere else in the loop (an array a function made is
    freed after its last use: a borrowed copy of it would outlive it)."""
    funcs = _loop_functions()
    for name, f in funcs.items():
        body = f.body[1:] if isinstance(f.body[0], ast.Expr) else f.body  # the docstring
        lead: list[str] = []
        for stmt in body:
            names = _borrowed_names(stmt)
            if not names:
                break
            lead += names
        params = {a.arg for a in f.args.args}
        arrays = {a.arg for a in f.args.args if a.annotation is not None
                  and ast.unparse(a.annotation) == "np.ndarray"}
        calls = sum(isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
                    and n.func.id == "borrowed" for n in ast.walk(f))
        assert calls == len(lead) and set(lead) <= params, name
        if name in ENTRY_POINTS:
            assert arrays and sorted(lead) == sorted(arrays), name


def _holds_array(ty: types.Type) -> bool:
    if isinstance(ty, types.Array):
        return True
    return isinstance(ty, types.BaseTuple) and any(_holds_array(t) for t in ty.types)


def test_the_entry_points_return_no_array() -> None:
    """A borrowed array returned to Python would be one without an owner: its memory
    freed under it once the caller's is. The entry points, typed as the loop calls them
    (:func:`vsim.sim.kernels.loop.machine_code`), return numbers only."""
    f1, i1, f2 = np.zeros(3), np.zeros(3, dtype=np.int64), np.zeros((0, 3))
    args = {"frame_step": (0, 0.0, f1, f1, i1),
            "inner_step": (1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, f1, i1),
            "native_inner_steps": (2, f1, i1, i1),
            "native_frame_rest": (1, 2, 0.0, 0.0, 0.0, 0.0, f1, i1, i1, f1, f1, f2),
            "native_frames": (0, 1, 0.1, 2, f1, i1, i1, f1, f1, f2)}
    assert sorted(args) == sorted(ENTRY_POINTS)
    for name, a in args.items():
        kernel = getattr(loop, name)
        sig = tuple(numba.typeof(x) for x in a)
        kernel.compile(sig)
        ret = kernel.overloads[sig].signature.return_type
        assert not _holds_array(ret), (name, ret)


def test_the_workspace_holds_given_parts_and_makes_a_shape_its_own_zeros() -> None:
    from vsim.sim.kernels import loop

    given = {name: np.arange(1.0, 7.0).reshape(2, 3) for name in loop.W_PARTS}
    given["log"] = (4, 5)  # the log: zeros of W's own
    given["OFF"] = np.arange(16, dtype=np.int64)
    given["ev_code"] = np.ones(loop.L_SIZE - loop.L_EVC, dtype=np.int64)
    ws = loop.workspace(given)
    assert ws["log"].shape == (4, 5) and not ws["log"].any()
    assert np.shares_memory(ws["log"], ws["W"]) and ws["log"].flags.writeable
    for name in set(loop.W_PARTS) - {"log"}:
        np.testing.assert_array_equal(ws[name], np.arange(1.0, 7.0).reshape(2, 3))
        assert np.shares_memory(ws[name], ws["W"])
    assert ws["W"].size == 6 * (len(loop.W_PARTS) - 1) + 20
    ws["log"][3, 4] = 2.5  # what the loop logs is what Python reads
    assert ws["W"][int(ws["I"][loop.L_LOG]) + 19] == 2.5
