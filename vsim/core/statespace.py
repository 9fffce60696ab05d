"""A named linear system as the run path needs it: matrices and signal names, no algebra.

A run reads its linear systems (the target's model, the host's linearization, the
engine's throttle-to-thrust path, a cached feedforward) only as ``A, B, C, D`` and
the names of their states, inputs and outputs. python-control's ``StateSpace`` holds
the same, but importing it costs 2-3 s of a run (scipy.signal, scipy.stats and
matplotlib.pyplot come with it; docs/outputs.md, "A run's fixed cost"), so the run
path carries this container and analysis converts with :meth:`StateSpace.to_control`.
Continuous time only (the run's models all are).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def _matrix(m: Any, rows: int | None, cols: int | None) -> np.ndarray:
    """``m`` as a 2-D float array; an empty one shaped (rows, cols) as python-control does."""
    a = np.asarray(m, dtype=float)
    if a.size == 0:
        return np.zeros((rows or 0, cols or 0))
    return np.atleast_2d(a)


@dataclass(frozen=True, eq=False)
class StateSpace:
    """``x' = A x + B u``, ``y = C x + D u`` with named signals (continuous time).

    Parameters
    ----------
    A, B, C, D : array_like
        State (n x n), input (n x m), output (p x n) and feedthrough (p x m)
        matrices, in the units the names carry.
    states, inputs, outputs : sequence of str
        Signal names (units in the names, docs/conventions.md).
    name : str
        The system's name (python-control's ``name`` on :meth:`to_control`).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...] = field(default=())
    inputs: tuple[str, ...] = field(default=())
    outputs: tuple[str, ...] = field(default=())
    name: str = ""

    def __post_init__(self) -> None:
        D = np.atleast_2d(np.asarray(self.D, dtype=float))
        p, m = D.shape
        n = int(np.asarray(self.A).shape[0]) if np.asarray(self.A).size else 0
        object.__setattr__(self, "A", _matrix(self.A, n, n))
        object.__setattr__(self, "B", _matrix(self.B, n, m))
        object.__setattr__(self, "C", _matrix(self.C, p, n))
        object.__setattr__(self, "D", D)
        for attr, count, prefix in (("states", n, "x"), ("inputs", m, "u"),
                                    ("outputs", p, "y")):
            names = tuple(str(s) for s in getattr(self, attr)) or tuple(
                f"{prefix}[{i}]" for i in range(count))
            if len(names) != count:
                raise ValueError(f"StateSpace {self.name!r}: {len(names)} {attr} names for "
                                 f"{count} {attr}")
            object.__setattr__(self, attr, names)

    # python-control's names for the same, so code reading either needs no branch
    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        return self.D.shape[1]

    @property
    def noutputs(self) -> int:
        return self.D.shape[0]

    @property
    def state_labels(self) -> list[str]:
        return list(self.states)

    @property
    def input_labels(self) -> list[str]:
        return list(self.inputs)

    @property
    def output_labels(self) -> list[str]:
        return list(self.outputs)

    @property
    def dt(self) -> float:
        """0: continuous time (python-control's convention)."""
        return 0.0

    def find_input(self, name: str) -> int | None:
        """Index of input ``name``, None when there is none (as python-control's)."""
        return self.inputs.index(name) if name in self.inputs else None

    def find_output(self, name: str) -> int | None:
        """Index of output ``name``, None when there is none."""
        return self.outputs.index(name) if name in self.outputs else None

    def find_state(self, name: str) -> int | None:
        """Index of state ``name``, None when there is none."""
        return self.states.index(name) if name in self.states else None

    def dcgain(self) -> np.ndarray:
        """The zero-frequency gain ``D - C A^-1 B``, (noutputs, ninputs).

        Evaluated as python-control 0.10 evaluates ``sys(0)`` without slycot (``solve``
        of the complex ``0 I - A``, a one-state system divided out, the real part kept
        when the imaginary is zero), so a run's metadata reads the same bits either way.
        A system of two or more states whose ``A`` is singular (a pure integrator) has no
        finite gain: this raises :class:`numpy.linalg.LinAlgError` where python-control
        returns inf; the run path's only caller, the engines' first-order thrust filter,
        has one state.
        """
        x = np.complex128(0.0)
        n = self.nstates
        if n == 0:
            out = self.D.astype(complex)
        elif n == 1:
            with np.errstate(divide="ignore", invalid="ignore"):
                out = self.C / (x - self.A[0, 0]) * self.B + self.D
            out[np.isnan(out)] = complex(np.inf, np.nan)
        else:
            out = self.C @ np.linalg.solve(x * np.eye(n) - self.A, self.B) + self.D
        if np.all(np.logical_or(np.isreal(out), np.isnan(out.imag))):
            return out.real
        return out

    def to_control(self) -> Any:
        """The same system as a python-control ``StateSpace`` (imports python-control)."""
        import control as ct

        kw: dict[str, Any] = {"states": list(self.states), "inputs": list(self.inputs),
                              "outputs": list(self.outputs)}
        if self.name:
            kw["name"] = self.name
        return ct.ss(self.A, self.B, self.C, self.D, **kw)

    @classmethod
    def of(cls, sys: Any, name: str | None = None) -> StateSpace:
        """The matrices and names of any system that has them (python-control's, or ours)."""
        if isinstance(sys, StateSpace):
            return sys
        return cls(np.asarray(sys.A, float), np.asarray(sys.B, float),
                   np.asarray(sys.C, float), np.asarray(sys.D, float),
                   tuple(sys.state_labels), tuple(sys.input_labels), tuple(sys.output_labels),
                   name if name is not None else str(getattr(sys, "name", "") or ""))

    def as_json(self) -> dict[str, Any]:
        """Matrices as exact lists (JSON writes a float's shortest repr) and names."""
        return {"shape": [self.nstates, self.ninputs, self.noutputs],
                "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
                "D": self.D.tolist(), "states": list(self.states),
                "inputs": list(self.inputs), "outputs": list(self.outputs), "name": self.name}

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> StateSpace:
        """The system back from :meth:`as_json`'s dict (bit for bit)."""
        n, m, p = (int(k) for k in doc["shape"])
        shaped = [np.asarray(doc[k], dtype=float).reshape(r, c) for k, r, c in
                  (("A", n, n), ("B", n, m), ("C", p, n), ("D", p, m))]
        return cls(*shaped, tuple(doc["states"]), tuple(doc["inputs"]),
                   tuple(doc["outputs"]), str(doc.get("name", "")))


def as_control(sys: Any) -> Any:
    """``sys`` as a python-control system: a :class:`StateSpace` converted, any other as is."""
    return sys.to_control() if isinstance(sys, StateSpace) else sys


def named(A: Any, B: Any, C: Any, D: Any, states: Sequence[str] = (),
          inputs: Sequence[str] = (), outputs: Sequence[str] = (), name: str = "") -> StateSpace:
    """:class:`StateSpace` from matrices and name lists (``ct.ss``'s argument order)."""
    return StateSpace(A, B, C, D, tuple(states), tuple(inputs), tuple(outputs), name)
