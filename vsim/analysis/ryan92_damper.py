"""The Ryan 92 hover pitch-rate damper (seed 004, Sec. 4.5.2.3 and conclusion 7).

The hover pitch oscillation (Table 4.3: 0.1929 +/- 0.8855j, doubling in
3.6 s) is unstable; the report found that "increases in the pitch damping
readily stabilized the pitch oscillation". Here that is made quantitative:
the root locus of the hover longitudinal model against an added pitch-rate
damping dM_q (1/s), the dM_q that makes the oscillation neutral, the dM_q
that gives it a stated damping ratio, and the pitch-nozzle gain each implies
when the damping is made by the nozzle:

    delta_pn = -K_q q,   dM_q = -M_delta_pn K_q,

with M_delta_pn = 2210 ft lb / I_y / 30 deg (Table 4.2) = 2.11 rad/s^2 per
rad. K_q is in deg of nozzle per deg/s of pitch rate (= rad per rad/s). The
nozzle's +/-30 deg travel (Table 3.3) then saturates at a pitch rate of
30/K_q deg/s. Units: s, rad (deg where named).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from vsim.core.errors import DesignError, VsimError
from vsim.targets.ryan92 import hover_data, hover_longitudinal, hover_pitch_control_per_rad

DEFAULT_ZETA = 0.35  # stated target: MIL-F-8785C Level 1 short-period minimum, Cat. C


@dataclass(frozen=True)
class LocusPoint:
    """One row of the damper root locus.

    Attributes
    ----------
    delta_Mq_per_s : float
        Added pitch-rate damping (1/s, negative damps).
    Mq_total_per_s : float
        Table 3.3 M_q (-0.42) plus the added damping (1/s).
    nozzle_gain_deg_per_deg_s : float
        K_q, deg of pitch nozzle per deg/s of pitch rate.
    q_saturation_deg_s : float or None
        Pitch rate (deg/s) at which K_q q reaches the +/-30 deg nozzle limit.
    roots : tuple of complex
        All four hover longitudinal roots (1/s).
    sigma_osc_per_s, omega_d_osc_rad_s, zeta_osc : float
        Real part, damped frequency and damping ratio of the pitch oscillation
        (the complex pair); NaN where the pair has split into real roots.
    """

    delta_Mq_per_s: float
    Mq_total_per_s: float
    nozzle_gain_deg_per_deg_s: float
    q_saturation_deg_s: float | None
    roots: tuple[complex, ...]
    sigma_osc_per_s: float
    omega_d_osc_rad_s: float
    zeta_osc: float

    def as_dict(self) -> dict[str, Any]:
        return {
            "delta_Mq_per_s": self.delta_Mq_per_s,
            "Mq_total_per_s": self.Mq_total_per_s,
            "nozzle_gain_deg_per_deg_s": self.nozzle_gain_deg_per_deg_s,
            "q_saturation_deg_s": self.q_saturation_deg_s,
            "roots": [[r.real, r.imag] for r in self.roots],
            "sigma_osc_per_s": _nan_none(self.sigma_osc_per_s),
            "omega_d_osc_rad_s": _nan_none(self.omega_d_osc_rad_s),
            "zeta_osc": _nan_none(self.zeta_osc),
        }


def _nan_none(x: float) -> float | None:
    return None if math.isnan(x) else x


def nozzle_gain(delta_Mq_per_s: float) -> float:
    """K_q (deg nozzle per deg/s pitch rate) that adds ``delta_Mq_per_s`` damping."""
    return -delta_Mq_per_s / hover_pitch_control_per_rad() + 0.0  # no "-0.0" at zero


def _oscillation(roots: np.ndarray) -> tuple[float, float, float]:
    pair = roots[roots.imag > 1e-9]
    if len(pair) == 0:
        return math.nan, math.nan, math.nan
    lam = pair[np.argmax(pair.real)]  # the least-damped pair if ever two
    return float(lam.real), float(lam.imag), float(-lam.real / abs(lam))


def locus_point(delta_Mq_per_s: float, cm2: float | None = None) -> LocusPoint:
    """The hover longitudinal roots with ``delta_Mq_per_s`` added to M_q."""
    roots = np.linalg.eigvals(hover_longitudinal(cm2=cm2, delta_Mq_per_s=delta_Mq_per_s).A)
    roots = roots[np.lexsort((roots.imag, roots.real))]
    sigma, wd, zeta = _oscillation(roots)
    mq = float(hover_data()["longitudinal"]["M_q_per_s"]) + delta_Mq_per_s
    k = nozzle_gain(delta_Mq_per_s)
    limit = float(hover_data()["controls"]["delta_pn_max_deg"])
    return LocusPoint(
        delta_Mq_per_s=float(delta_Mq_per_s), Mq_total_per_s=mq,
        nozzle_gain_deg_per_deg_s=k, q_saturation_deg_s=limit / k if k > 0 else None,
        roots=tuple(complex(r) for r in roots), sigma_osc_per_s=sigma,
        omega_d_osc_rad_s=wd, zeta_osc=zeta,
    )


def root_locus(delta_Mq_per_s: np.ndarray | None = None,
               cm2: float | None = None) -> list[LocusPoint]:
    """Locus rows for each added damping (default 0 to -4 /s in 0.25 steps)."""
    grid = np.arange(0.0, -4.0001, -0.25) if delta_Mq_per_s is None else delta_Mq_per_s
    return [locus_point(float(d), cm2) for d in grid]


def neutral_delta_Mq(cm2: float | None = None) -> float:
    """Added M_q (1/s) at which the pitch oscillation is neutrally stable."""
    def sigma(d: float) -> float:
        return locus_point(d, cm2).sigma_osc_per_s
    if not sigma(0.0) > 0.0:
        raise DesignError("Ryan 92 hover: pitch oscillation already stable at dM_q = 0")
    return float(brentq(sigma, -4.0, 0.0, xtol=1e-10))


def delta_Mq_for_zeta(zeta: float = DEFAULT_ZETA, cm2: float | None = None) -> float:
    """Smallest added M_q (1/s) that gives the pitch oscillation damping ratio ``zeta``."""
    if not 0.0 < zeta < 1.0:
        raise VsimError(f"Ryan 92 damper: zeta {zeta} out of range; allowed 0 < zeta < 1")
    grid = np.arange(0.0, -20.0001, -0.05)
    zetas = [locus_point(float(d), cm2).zeta_osc for d in grid]
    for i in range(1, len(grid)):
        z0, z1 = zetas[i - 1], zetas[i]
        if not (math.isnan(z0) or math.isnan(z1)) and z0 < zeta <= z1:
            return float(brentq(lambda d: locus_point(d, cm2).zeta_osc - zeta,
                                grid[i], grid[i - 1], xtol=1e-10))
    raise DesignError(
        f"Ryan 92 damper: no added M_q in 0..-20 /s gives zeta {zeta}; "
        f"largest reached {np.nanmax(zetas):.3f}"
    )


def nozzle_closed_loop_roots(k_q: float, cm2: float | None = None) -> np.ndarray:
    """Roots with delta_pn = -k_q q through the whole nozzle column (moment AND z force).

    The locus above adds only the moment (-M_delta_pn k_q to M_q), as the
    report's "increases in the pitch damping"; the nozzle's 138 lb normal
    force at 30 deg also pushes on w, which this keeps.
    """
    sys = hover_longitudinal(cm2=cm2)
    iq = list(sys.state_labels).index("q_rad_s")
    b = np.asarray(sys.B, dtype=float)[:, list(sys.input_labels).index("delta_pn_rad")]
    a = np.asarray(sys.A, dtype=float).copy()
    a[:, iq] -= b * k_q
    return np.linalg.eigvals(a)


def damper_summary(zeta: float = DEFAULT_ZETA, cm2: float | None = None) -> dict[str, Any]:
    """Everything `vsim ryan92 damper` prints: neutral and target rows, the locus."""
    neutral = locus_point(neutral_delta_Mq(cm2), cm2)
    target = locus_point(delta_Mq_for_zeta(zeta, cm2), cm2)
    return {
        "M_delta_pn_rad_s2_per_rad": hover_pitch_control_per_rad(),
        "delta_pn_limit_deg": float(hover_data()["controls"]["delta_pn_max_deg"]),
        "open_loop": locus_point(0.0, cm2),
        "neutral": neutral,
        "target_zeta": zeta,
        "target": target,
        "locus": root_locus(cm2=cm2),
    }


def plot_locus(path: str, zeta: float = DEFAULT_ZETA, cm2: float | None = None) -> None:
    """Write the root-locus figure (roots against added M_q; zeta against K_q) to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = damper_summary(zeta, cm2)
    fine = root_locus(np.linspace(0.0, -4.0, 161), cm2)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    roots = np.array([p.roots for p in fine])
    dmq = np.array([p.delta_Mq_per_s for p in fine])
    for j in range(roots.shape[1]):
        sc = ax1.scatter(roots[:, j].real, roots[:, j].imag, c=-dmq, s=6, cmap="viridis")
    for key, mark in (("open_loop", "x"), ("neutral", "s"), ("target", "o")):
        p = summary[key]
        r = np.array(p.roots)
        ax1.plot(r.real, r.imag, mark, mfc="none", color="k", ms=9,
                 label=f"{key}: dM_q = {p.delta_Mq_per_s:.2f} /s")
    ax1.axvline(0.0, color="grey", lw=0.8)
    ax1.set_xlabel("real part, 1/s")
    ax1.set_ylabel("imaginary part, rad/s")
    ax1.set_title("Ryan 92 hover longitudinal roots vs added pitch damping")
    ax1.legend(fontsize=8, loc="upper left")
    fig.colorbar(sc, ax=ax1, label="-dM_q, 1/s")
    k = np.array([p.nozzle_gain_deg_per_deg_s for p in fine])
    ax2.plot(k, [p.zeta_osc for p in fine], color="C0")
    ax2.axhline(0.0, color="grey", lw=0.8)
    ax2.axhline(zeta, color="C0", ls=":", lw=0.8)
    ax2.set_xlabel("pitch nozzle gain K_q, deg per deg/s")
    ax2.set_ylabel("pitch oscillation damping ratio", color="C0")
    ax3 = ax2.twinx()
    ax3.plot(k[1:], 30.0 / k[1:], color="C1")
    ax3.set_ylim(0.0, 150.0)
    ax3.set_ylabel("pitch rate saturating the +/-30 deg nozzle, deg/s", color="C1")
    ax2.set_title("Damping and nozzle authority")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
