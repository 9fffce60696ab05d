"""Modes of the Ryan 92 models in the report's conventions and the usual ones.

The report's conventions (seed 004, Tables 4.1 and 4.3, Symbols):

* ``P`` period = 1/f_n, with f_n = |lambda|/(2 pi) the UNDAMPED frequency in
  cycles per second (Table 4.3: 0.1929 +/- 0.8855j gives f_n = .144 cps,
  P = 6.93 s; the damped period 2 pi/omega_d would be 7.10 s);
* ``T_1/2`` = 0.693/|sigma|, printed NEGATIVE for a divergence, where it is
  the time to double (Table 4.3: .6529 gives -1.06 s);
* ``omega, cps`` = f_n.

The usual conventions (omega_n, zeta, damped period 2 pi/omega_d, time to
half or double) come from :mod:`vsim.core.modes` for the conventional-flight
models (C-5A state names); hover models, whose motions are not short period
or phugoid, get the same numbers from :func:`hover_modes` here with the
name ``"other"`` and ``extra["kind"]`` oscillation / convergence /
divergence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np

from vsim.core import modes as vmodes

LN2_REPORT = 0.693  # the report's rounded ln 2 (T_1/2 = .693/|sigma|)


@dataclass(frozen=True)
class ReportRoot:
    """One root (or conjugate pair) in the report's table form.

    Attributes
    ----------
    eigenvalue : complex
        The root; for a pair the one with positive imaginary part (1/s).
    period_s : float or None
        P = 1/f_n (s), undamped; None for a real root.
    t_half_s : float
        0.693/|sigma| (s), negative when the root is unstable (time to double).
    freq_cps : float or None
        f_n = |lambda|/(2 pi), cycles/s; None for a real root.
    """

    eigenvalue: complex
    period_s: float | None
    t_half_s: float
    freq_cps: float | None

    def as_dict(self) -> dict[str, Any]:
        return {
            "root": [self.eigenvalue.real, self.eigenvalue.imag],
            "P_s": self.period_s,
            "T_half_s": self.t_half_s,
            "omega_cps": self.freq_cps,
        }


def report_roots(eigenvalues: np.ndarray, zero_tol: float = 1e-9) -> list[ReportRoot]:
    """Roots in the report's table form, fastest first; zero roots left out.

    A zero root (the heading integrator) has no entry in Table 4.3 and an
    infinite T_1/2, so it is dropped here.
    """
    out: list[ReportRoot] = []
    for lam in np.asarray(eigenvalues, dtype=complex):
        if abs(lam) <= zero_tol or lam.imag < -zero_tol:
            continue
        sigma = float(lam.real)
        t_half = LN2_REPORT / -sigma if sigma != 0.0 else math.inf
        if abs(lam.imag) <= zero_tol:
            out.append(ReportRoot(complex(sigma, 0.0), None, float(t_half), None))
        else:
            f_n = abs(lam) / (2.0 * math.pi)
            out.append(ReportRoot(complex(lam), float(1.0 / f_n), float(t_half), float(f_n)))
    out.sort(key=lambda r: abs(r.eigenvalue), reverse=True)
    return out


def hover_modes(sys: ct.StateSpace, zero_tol: float = 1e-9) -> list[vmodes.Mode]:
    """Usual-convention modes of a hover model (name "other", kind in extra)."""
    evals = np.linalg.eigvals(np.asarray(sys.A, dtype=float))
    out: list[vmodes.Mode] = []
    for lam in evals:
        if abs(lam) <= zero_tol or lam.imag < -zero_tol:
            continue
        if abs(lam.imag) <= zero_tol:
            r = float(lam.real)
            kind = "convergence" if r < 0 else "divergence"
            eigs: tuple[complex, ...] = (complex(r, 0.0),)
            wn, zeta, period, tau = abs(r), -math.copysign(1.0, r), None, -1.0 / r
            sigma = -r
        else:
            kind = "oscillation"
            eigs = (complex(lam), complex(lam).conjugate())
            wn = abs(lam)
            sigma = -float(lam.real)
            zeta = sigma / wn
            period = float(2.0 * math.pi / abs(lam.imag))
            tau = 1.0 / sigma if sigma != 0.0 else math.inf
        out.append(vmodes.Mode(
            name="other", eigenvalues=eigs, omega_n_rad_s=float(wn), zeta=float(zeta),
            period_s=period, tau_s=float(tau),
            t_half_s=math.log(2.0) / sigma if sigma > 0 else None,
            t_double_s=math.log(2.0) / -sigma if sigma < 0 else None,
            extra={"kind": kind},
        ))
    out.sort(key=lambda m: m.omega_n_rad_s, reverse=True)
    return out


def usual_modes(sys: ct.StateSpace, axis: str, hover: bool) -> list[vmodes.Mode]:
    """Usual-convention modes: vsim.core.modes for conventional flight, hover_modes for hover.

    ``axis`` is "longitudinal" or "lateral". The conventional models carry
    the C-5A state names vsim.core.modes reads; the V_ref it scales speed with
    only weights eigenvector shares, so the Ryan V0 is passed.
    """
    if hover:
        return hover_modes(sys)
    v_ref = _v_ref(sys)
    if axis == "longitudinal":
        return vmodes.longitudinal_modes(sys, v_ref_fps=v_ref)
    return vmodes.lateral_modes(sys, v_ref_fps=v_ref)


def _v_ref(sys: ct.StateSpace) -> float:
    from vsim.targets.ryan92 import CASES, conventional_case

    name = str(sys.name)
    for case in CASES:
        if name.startswith(f"ryan92_{case}_"):
            return conventional_case(case).vt_fps
    return vmodes.V_REF_FPS


def mode_dict(mode: vmodes.Mode) -> dict[str, Any]:
    """vsim.core.modes.mode_as_dict plus the hover ``kind`` where present."""
    out = vmodes.mode_as_dict(mode)
    if "kind" in mode.extra:
        out["kind"] = mode.extra["kind"]
    return out
