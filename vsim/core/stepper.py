"""Exact zero-order-hold stepping of a linear model at the simulation rate.

The runner advances the C-5A model once per host step (1/120 s by default).
:class:`DiscreteStepper` discretizes the continuous model once, exactly for
inputs held constant over each step (matrix exponential of the augmented
[[A, B], [0, 0]] matrix), so a step costs two small matrix-vector products.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from vsim.core.errors import VsimError

DEFAULT_DT_S = 1.0 / 120.0


def zoh_matrices(A: np.ndarray, B: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Phi = exp(A dt) and Gamma = int_0^dt exp(A s) ds B, exactly.

    Parameters
    ----------
    A, B : ndarray
        Continuous state and input matrices (n x n, n x m).
    dt_s : float
        Step (s), > 0.
    """
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    E = scipy.linalg.expm(M * dt_s)
    return E[:n, :n], E[:n, n:]


class DiscreteStepper:
    """Step a continuous named system with exact ZOH.

    Timing convention: :meth:`step` takes the input u held over
    [t, t + dt), advances the state to t + dt and returns the outputs AT
    t + dt, y = C x(t+dt) + D u (D applied with the same held input). The
    first call after :meth:`reset` therefore returns the response one step
    after the initial state; :meth:`output` gives y at the current time for
    a given u without advancing.

    Parameters
    ----------
    sys : control.StateSpace or vsim.core.statespace.StateSpace
        Continuous-time model (dt = 0).
    dt_s : float
        Step (s); default 1/120 s, the host's rate.
    """

    def __init__(self, sys: Any, dt_s: float = DEFAULT_DT_S) -> None:
        if getattr(sys, "dt", None) != 0:  # python-control's isctime(strict=True)
            raise VsimError(f"DiscreteStepper: system {sys.name} must be continuous-time")
        if not (dt_s > 0.0):
            raise VsimError(f"DiscreteStepper: dt_s must be > 0, got {dt_s}")
        self.sys = sys
        self.dt_s = float(dt_s)
        A = np.asarray(sys.A, dtype=float)
        B = np.asarray(sys.B, dtype=float)
        self.Phi, self.Gamma = zoh_matrices(A, B, self.dt_s)
        self.C = np.asarray(sys.C, dtype=float)
        self.D = np.asarray(sys.D, dtype=float)
        self.n_states = A.shape[0]
        self.n_inputs = B.shape[1]
        self.state_labels = list(sys.state_labels)
        self.input_labels = list(sys.input_labels)
        self.output_labels = list(sys.output_labels)
        self.x = np.zeros(self.n_states)

    def reset(self, x0: np.ndarray | None = None) -> None:
        """Set the state (default zeros: trim)."""
        if x0 is None:
            self.x = np.zeros(self.n_states)
            return
        x0 = np.asarray(x0, dtype=float).reshape(-1)
        if x0.shape != (self.n_states,):
            raise VsimError(
                f"DiscreteStepper.reset: x0 needs {self.n_states} values "
                f"({', '.join(self.state_labels)}), got {x0.size}"
            )
        self.x = x0.copy()

    def step(self, u: np.ndarray) -> np.ndarray:
        """Advance one dt with u held; return y at the end of the step."""
        u = np.asarray(u, dtype=float).reshape(-1)
        self.x = self.Phi @ self.x + self.Gamma @ u
        return self.C @ self.x + self.D @ u

    def output(self, u: np.ndarray) -> np.ndarray:
        """y at the current state for input u, without advancing."""
        return self.C @ self.x + self.D @ np.asarray(u, dtype=float).reshape(-1)

    def index(self, output_name: str) -> int:
        """Position of a named output in the vector :meth:`step` returns."""
        try:
            return self.output_labels.index(output_name)
        except ValueError:
            raise VsimError(
                f"DiscreteStepper: no output '{output_name}'; outputs: "
                f"{', '.join(self.output_labels)}"
            ) from None

    def simulate(self, u: np.ndarray) -> np.ndarray:
        """Outputs for a sequence of held inputs (rows), one row per step."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        out = np.empty((u.shape[0], self.C.shape[0]))
        for k in range(u.shape[0]):
            out[k] = self.step(u[k])
        return out
