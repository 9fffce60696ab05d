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
"""

from __future__ import annotations

import math
from pathlib import Path

from vsim.core.errors import VsimError
from vsim.targets.c5a import LAT_FILE, load_toml, require_number, require_table

MAX_SUBSTEP_S = 1.0e-3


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
        self.rate_limit = rl * self.full_scale
        self.accel_limit = al * self.full_scale
        self.pos = 0.0
        self.rate = 0.0

    def reset(self, pos: float = 0.0) -> None:
        """At rest at ``pos``."""
        self.pos = float(pos)
        self.rate = 0.0

    def _linear_map(self, dt: float) -> tuple[float, ...]:
        """The ``n`` unlimited sub-steps for ``dt`` as one linear map, and its limit bounds.

        Without clipping, one sub-step maps the error ``e = pos - cmd`` and the
        rate linearly; ``n`` of them are the n-th power of that matrix, so the
        step is exact to rounding. The bounds are the largest coefficients of
        the acceleration and rate seen at any sub-step, so that
        ``ka_e |e| + ka_r |r| < a_max`` (and alike for the rate) proves no limit
        acts anywhere in the step.
        """
        n = max(1, math.ceil(dt / MAX_SUBSTEP_S - 1e-9))
        h = dt / n
        w2 = self.omega_n_rad_s**2
        c2 = 2.0 * self.zeta * self.omega_n_rad_s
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
        key = (dt, self.omega_n_rad_s, self.zeta)
        self._map = (key, n, h, w2, c2, a, b, c, d, ka_e, ka_r, kr_e, kr_r)
        return self._map

    def step(self, cmd: float, dt: float) -> float:
        """Advance ``dt`` seconds with ``cmd`` held; return the new position."""
        if dt <= 0.0:
            return self.pos
        m = getattr(self, "_map", None)
        if m is None or m[0] != (dt, self.omega_n_rad_s, self.zeta):
            m = self._linear_map(dt)
        _, n, h, w2, c2, a, b, c, d, ka_e, ka_r, kr_e, kr_r = m
        e, r = self.pos - cmd, self.rate
        ae, ar = abs(e), abs(r)
        # 1e-9 of margin: the bound is on exact arithmetic, the sub-steps round
        if (ka_e * ae + ka_r * ar < self.accel_limit * (1.0 - 1e-9)
                and kr_e * ae + kr_r * ar < self.rate_limit * (1.0 - 1e-9)):
            self.rate = c * e + d * r
            self.pos = cmd + (a * e + b * r)
            return self.pos
        # a limit may act in this step: the sub-steps themselves
        for _ in range(n):
            acc = w2 * (cmd - self.pos) - c2 * self.rate
            acc = min(max(acc, -self.accel_limit), self.accel_limit)
            self.rate = min(max(self.rate + acc * h, -self.rate_limit), self.rate_limit)
            self.pos += self.rate * h
        return self.pos
