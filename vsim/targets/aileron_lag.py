"""The seed's aileron lag circuit (seed 001, Sec. 3, Figures 12-14).

CAL put a lag between the wheel and the aileron "to simulate the time
required to displace the lateral controls": a second-order system of
2.23 cps and damping ratio 0.7 with acceleration and rate limiting, so that
a sudden full wheel gives an essentially ramp aileron reaching maximum in
0.6 s, and the lag grows with the size of the input. Figure 12's limiter
values are not in the OCR; vsim's limits (models/c5a/lateral.toml) are chosen
so a full step reaches 98 % of full in 0.60 s.

    a = clip(omega_n^2 (cmd - pos) - 2 zeta omega_n rate, +-a_max)
    rate = clip(rate + a h, +-r_max);  pos = pos + rate h

integrated semi-implicitly with internal substeps of at most 1 ms. While no
limit can act within a step, the substeps are applied as one precomputed
linear map (the same scheme, exact to rounding).

The step is written once, :func:`lag_step` (compiled by numba), over a parameter
array ``P`` (float64[LAG_P_SIZE]: the step's map, :func:`linear_map`, then the
limits) and a state array ``S`` (float64[LAG_S_SIZE]: position and rate);
:class:`AileronLag` packs them, and the lateral law's compiled frame calls the same
function on its own copies.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vsim.core.compiled import jit
from vsim.core.errors import VsimError
from vsim.targets.c5a import LAT_FILE, load_toml, require_number, require_table

MAX_SUBSTEP_S = 1.0e-3

# P: the map linear_map() returns, in its order, then the limits (full_scale units)
LAG_P_N = 0  # sub-steps per step
LAG_P_H = 1  # sub-step, s
LAG_P_W2 = 2  # omega_n^2, rad^2/s^2
LAG_P_C2 = 3  # 2 zeta omega_n, rad/s
LAG_P_A = 4  # the step's map: e' = a e + b r, r' = c e + d r
LAG_P_B = 5
LAG_P_C = 6
LAG_P_D = 7
LAG_P_KA_E = 8  # the map's limit bounds ka_e, ka_r, kr_e, kr_r
LAG_P_KA_R = 9
LAG_P_KR_E = 10
LAG_P_KR_R = 11
LAG_P_ACC_LIM = 12  # acceleration limit, per s^2
LAG_P_RATE_LIM = 13  # rate limit, per s
LAG_P_SIZE = 14
# S: the lag's state
LAG_S_POS = 0
LAG_S_RATE = 1
LAG_S_SIZE = 2


def lag_parameters(path: str | Path | None = None) -> dict[str, float]:
    """The [aileron_lag] table of models/c5a/lateral.toml, checked."""
    file, data = load_toml(path, LAT_FILE)
    t = require_table(data, "aileron_lag", str(file))
    where = f"{file} [aileron_lag]"
    return {
        k: require_number(t, k, where)
        for k in ("f_n_cps", "zeta", "full_travel_time_s", "rate_limit_full_per_s",
                  "accel_limit_full_per_s2")
    }


class AileronLag:
    """Rate- and acceleration-limited second-order aileron lag.

    A thin wrapper of :func:`lag_step`: construction, the seed's defaults, packing.

    Parameters
    ----------
    full_scale : float
        Full deflection in the units of ``cmd`` and the returned position
        (e.g. the model's delta_a_max_rad, or 1.0 for fractions of full).
        The limits scale with it.
    omega_n_rad_s, zeta, rate_limit_full_per_s, accel_limit_full_per_s2 : float, optional
        Override the seed/TOML values (2*pi*2.23 rad/s, 0.7, and the limits in
        full deflections per s and per s^2).
    path : path, optional
        Another lateral TOML file to read the defaults from.
    """

    def __init__(
        self,
        full_scale: float = 1.0,
        omega_n_rad_s: float | None = None,
        zeta: float | None = None,
        rate_limit_full_per_s: float | None = None,
        accel_limit_full_per_s2: float | None = None,
        path: str | Path | None = None,
    ) -> None:
        if not (full_scale > 0.0):
            raise VsimError(f"AileronLag: full_scale must be > 0, got {full_scale}")
        need = (omega_n_rad_s, zeta, rate_limit_full_per_s, accel_limit_full_per_s2)
        p = lag_parameters(path) if any(v is None for v in need) else {}
        self.full_scale = float(full_scale)
        self.omega_n_rad_s = (
            omega_n_rad_s if omega_n_rad_s is not None else 2.0 * math.pi * p["f_n_cps"]
        )
        self.zeta = zeta if zeta is not None else p["zeta"]
        rl = rate_limit_full_per_s if rate_limit_full_per_s is not None else p[
            "rate_limit_full_per_s"]
        al = accel_limit_full_per_s2 if accel_limit_full_per_s2 is not None else p[
            "accel_limit_full_per_s2"]
        self._P = np.zeros(LAG_P_SIZE)
        self._S = np.zeros(LAG_S_SIZE)
        self._key: tuple[float, float, float] | None = None  # the (dt, omega_n, zeta) of _P
        self.rate_limit = rl * self.full_scale
        self.accel_limit = al * self.full_scale

    def reset(self, pos: float = 0.0) -> None:
        """At rest at ``pos``."""
        self.pos = float(pos)
        self.rate = 0.0

    @property
    def pos(self) -> float:
        """Position, in the units of ``full_scale``."""
        return float(self._S[LAG_S_POS])

    @pos.setter
    def pos(self, value: float) -> None:
        self._S[LAG_S_POS] = value

    @property
    def rate(self) -> float:
        """Rate, ``full_scale`` units per s."""
        return float(self._S[LAG_S_RATE])

    @rate.setter
    def rate(self, value: float) -> None:
        self._S[LAG_S_RATE] = value

    @property
    def accel_limit(self) -> float:
        """Acceleration limit, ``full_scale`` units per s^2."""
        return float(self._P[LAG_P_ACC_LIM])

    @accel_limit.setter
    def accel_limit(self, value: float) -> None:
        self._P[LAG_P_ACC_LIM] = value

    @property
    def rate_limit(self) -> float:
        """Rate limit, ``full_scale`` units per s."""
        return float(self._P[LAG_P_RATE_LIM])

    @rate_limit.setter
    def rate_limit(self, value: float) -> None:
        self._P[LAG_P_RATE_LIM] = value

    def parameters(self, dt: float) -> np.ndarray:
        """:func:`lag_step`'s ``P`` for steps of ``dt`` > 0 s (a new array; self unchanged)."""
        P = self._P.copy()
        P[:LAG_P_ACC_LIM] = linear_map(self.omega_n_rad_s, self.zeta, dt)
        return P

    def step(self, cmd: float, dt: float) -> float:
        """Advance ``dt`` seconds with ``cmd`` held; return the new position."""
        if dt <= 0.0:
            return self.pos
        key = (dt, self.omega_n_rad_s, self.zeta)
        if key != self._key:  # the map for this step, computed once
            self._P[:LAG_P_ACC_LIM] = linear_map(self.omega_n_rad_s, self.zeta, dt)
            self._key = key
        return lag_step(float(cmd), self._P, self._S)


def linear_map(omega_n_rad_s: float, zeta: float, dt: float) -> tuple[float, ...]:
    """The ``n`` unlimited sub-steps for ``dt`` as one linear map, and its limit bounds.

    Without clipping, one sub-step maps the error ``e = pos - cmd`` and the
    rate linearly; ``n`` of them are the n-th power of that matrix, so the
    step is exact to rounding. The bounds are the largest coefficients of
    the acceleration and rate seen at any sub-step, so that
    ``ka_e |e| + ka_r |r| < a_max`` (and alike for the rate) proves no limit
    acts anywhere in the step.

    Returns
    -------
    tuple of float
        ``(n, h, w2, c2, a, b, c, d, ka_e, ka_r, kr_e, kr_r)``: :data:`LAG_P_N` ..
        :data:`LAG_P_KR_R` of ``P``.
    """
    n = max(1, math.ceil(dt / MAX_SUBSTEP_S - 1e-9))
    h = dt / n
    w2 = omega_n_rad_s**2
    c2 = 2.0 * zeta * omega_n_rad_s
    # rows of the state map after k sub-steps: e_k = a e + b r, r_k = c e + d r
    a, b, c, d = 1.0, 0.0, 0.0, 1.0
    ka_e = ka_r = kr_e = kr_r = 0.0
    for _ in range(n):
        # acceleration at this sub-step from the state before it
        acc_e, acc_r = -w2 * a - c2 * c, -w2 * b - c2 * d
        ka_e, ka_r = max(ka_e, abs(acc_e)), max(ka_r, abs(acc_r))
        c, d = c + acc_e * h, d + acc_r * h
        kr_e, kr_r = max(kr_e, abs(c)), max(kr_r, abs(d))
        a, b = a + c * h, b + d * h
    return (float(n), h, w2, c2, a, b, c, d, ka_e, ka_r, kr_e, kr_r)


@jit
def lag_step(cmd: float, P: np.ndarray, S: np.ndarray) -> float:
    """Advance the lag one step with ``cmd`` held; return the new position.

    Parameters
    ----------
    cmd : float
        Commanded position, ``full_scale`` units.
    P : ndarray, float64[LAG_P_SIZE]
        The step's map (:func:`linear_map`, for the step ``dt`` > 0) and the limits.
    S : ndarray, float64[LAG_S_SIZE]
        Position and rate; advanced in place.
    """
    pos = S[LAG_S_POS]
    rate = S[LAG_S_RATE]
    e = pos - cmd
    r = rate
    ae = abs(e)
    ar = abs(r)
    acc_lim = P[LAG_P_ACC_LIM]
    rate_lim = P[LAG_P_RATE_LIM]
    # 1e-9 of margin: the bound is on exact arithmetic, the sub-steps round
    if (P[LAG_P_KA_E] * ae + P[LAG_P_KA_R] * ar < acc_lim * (1.0 - 1e-9)
            and P[LAG_P_KR_E] * ae + P[LAG_P_KR_R] * ar < rate_lim * (1.0 - 1e-9)):
        rate = P[LAG_P_C] * e + P[LAG_P_D] * r
        pos = cmd + (P[LAG_P_A] * e + P[LAG_P_B] * r)
    else:
        # a limit may act in this step: the sub-steps themselves
        h = P[LAG_P_H]
        w2 = P[LAG_P_W2]
        c2 = P[LAG_P_C2]
        for _ in range(int(P[LAG_P_N])):
            acc = w2 * (cmd - pos) - c2 * rate
            acc = min(max(acc, -acc_lim), acc_lim)
            rate = min(max(rate + acc * h, -rate_lim), rate_lim)
            pos += rate * h
    S[LAG_S_POS] = pos
    S[LAG_S_RATE] = rate
    return pos
