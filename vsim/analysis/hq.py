"""Handling-qualities Levels: MIL-F-8785C, Class III airplane, Category C (approach).

Each criterion is a value, a unit, and the bounds for Levels 1, 2 and 3; its
Level is the best whose bounds hold (``4`` means it misses even Level 3).
The overall Level is the worst criterion's. The criteria and their bounds
(table :data:`CLASS_III_CAT_C`) are those collected in
/shared/reference/public-data.md from MIL-F-8785C (1980) through secondary
sources; where those disagree the choice is stated beside the number and in
docs/handling_qualities.md.

Model-level functions take any python-control StateSpace with named states:
:func:`longitudinal_criteria` (short-period damping, CAP, phugoid) needs an
airspeed state and alpha/theta/q (modes by :mod:`vsim.core.modes`), and an
``n_z_g`` output for ``n/alpha``; :func:`lateral_criteria` (roll mode,
spiral, Dutch roll, time to bank 30 deg) needs beta/p/r/phi and a
``delta_a_rad`` input. Units: s, rad, ft inside; the JSON uses names with units.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from vsim.core.design_cache import cached_design
from vsim.core.errors import VsimError
from vsim.core.run_meta import RunMeta
from vsim.core.units import DEG2RAD, G_SEED_FPS2

LEVEL_BEYOND_3 = 4  # misses the Level 3 bound: "worse than Level 3"
INF = math.inf


@dataclass(frozen=True)
class Bounds:
    """Allowed interval ``[lo, hi]`` per Level (None: no requirement at that Level).

    ``levels[k]`` is the (lo, hi) tuple of Level ``k + 1``; ``-inf``/``inf`` for open ends.
    """

    levels: tuple[
        tuple[float, float] | None, tuple[float, float] | None, tuple[float, float] | None
    ]
    source: str
    note: str = ""
    #: A Level's requirement on another quantity than the value (the phugoid's Level 3:
    #: time to double), as its JSON shows it instead of "no requirement".
    other: tuple[tuple[int, dict[str, float]], ...] = ()

    def level_of(self, value: float) -> int:
        """The best Level whose interval holds ``value``; 4 when none does."""
        if value is None or (isinstance(value, float) and math.isnan(value)):
            raise VsimError("hq: criterion value is None/NaN; cannot assign a Level")
        for k, iv in enumerate(self.levels):
            if iv is None or iv[0] <= value <= iv[1]:
                return k + 1
        return LEVEL_BEYOND_3

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, iv in enumerate(self.levels):
            key = f"level{k + 1}"
            out[key] = None if iv is None else {"min": _jsonable(iv[0]), "max": _jsonable(iv[1])}
        for level, requirement in self.other:
            out[f"level{level}"] = dict(requirement)
        out["source"] = self.source
        if self.note:
            out["note"] = self.note
        return out


_MIL = "MIL-F-8785C (5 Nov 1980)"

#: MIL-F-8785C limits for a Class III airplane in Category C flight phases.
CLASS_III_CAT_C: dict[str, Bounds] = {
    "short_period_zeta": Bounds(
        ((0.35, 1.30), (0.25, 2.00), (0.15, INF)),
        f"{_MIL} 3.2.2.1.2, Table IV (Cat C); public-data.md",
    ),
    "cap_s2": Bounds(
        ((0.16, 3.6), (0.096, 10.0), None),
        f"{_MIL} 3.2.2.1.1, Fig. 7 (Cat C); public-data.md; seed 003 Eq. (36) and Sec. VI",
        "Level 1 minimum 0.16 (seed 003 quotes 0.15: rounded). Level 2 minimum 0.096 as "
        "seed 003 Eq. (36) quotes from MIL-F-8785C; one public script uses 0.05 and marks it "
        "unchecked. Upper limits 3.6 and 10 per seed 003 Sec. VI.",
    ),
    "phugoid": Bounds(
        ((0.04, INF), (0.0, INF), None),
        f"{_MIL} 3.2.1.2; public-data.md",
        "value is zeta_p; Level 3 needs time to double >= 55 s (checked separately).",
        ((3, {"t_double_min_s": 55.0}),),  # = PHUGOID_L3_T_DOUBLE_MIN_S (a test holds it)
    ),
    "roll_tau_s": Bounds(
        ((0.0, 1.4), (0.0, 3.0), (0.0, 10.0)),
        f"{_MIL} 3.3.1.2, Table VII (Class III, Cat C); public-data.md",
    ),
    "spiral_t_double_s": Bounds(
        ((12.0, INF), (8.0, INF), (4.0, INF)),
        f"{_MIL} 3.3.1.3, Table VIII (Cat C); public-data.md",
        "a stable (convergent) spiral meets every Level; value inf",
    ),
    "dutch_roll_zeta": Bounds(
        ((0.08, INF), (0.02, INF), (0.0, INF)),
        f"{_MIL} 3.3.1.1, Table VI (Class III, Cat C); public-data.md",
    ),
    "dutch_roll_zeta_omega_rad_s": Bounds(
        ((0.10, INF), (0.05, INF), None),
        f"{_MIL} 3.3.1.1, Table VI (Class III, Cat C); public-data.md",
        "no increase for omega_n^2 |phi/beta| > 20: the C-5A's is about 0.7",
    ),
    "dutch_roll_omega_rad_s": Bounds(
        ((0.4, INF), (0.4, INF), (0.4, INF)),
        f"{_MIL} 3.3.1.1, Table VI (Class III, Cat C); public-data.md",
    ),
    "time_to_bank_30_s": Bounds(
        ((0.0, 2.5), (0.0, 4.0), (0.0, 6.0)),
        f"{_MIL} 3.3.4, Table IX (Class III, Cat C); public-data.md",
        "full roll control as a step through the aileron actuator, pedals fixed",
    ),
}

PHUGOID_L3_T_DOUBLE_MIN_S = 55.0
LONG_CRITERIA = ("short_period_zeta", "cap_s2", "phugoid")
LAT_CRITERIA = (
    "roll_tau_s",
    "spiral_t_double_s",
    "dutch_roll_zeta",
    "dutch_roll_zeta_omega_rad_s",
    "dutch_roll_omega_rad_s",
    "time_to_bank_30_s",
)
UNITS = {
    "short_period_zeta": "",
    "cap_s2": "1/s^2 (g per rad)",
    "phugoid": "zeta_p",
    "roll_tau_s": "s",
    "spiral_t_double_s": "s",
    "dutch_roll_zeta": "",
    "dutch_roll_zeta_omega_rad_s": "rad/s",
    "dutch_roll_omega_rad_s": "rad/s",
    "time_to_bank_30_s": "s",
}


@dataclass(frozen=True)
class Criterion:
    """One evaluated requirement: value, its Level and the bounds used."""

    name: str
    value: float
    level: int
    bounds: Bounds
    unit: str = ""
    detail: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        out = {
            "value": _jsonable(self.value),
            "unit": self.unit,
            "level": self.level,
            "bounds": self.bounds.as_dict(),
        }
        if self.detail:
            out["detail"] = {k: _jsonable(v) for k, v in self.detail.items()}
        return out


def evaluate(
    name: str, value: float, table: dict[str, Bounds] | None = None, **detail
) -> Criterion:
    """Grade one criterion against ``table`` (default :data:`CLASS_III_CAT_C`)."""
    table = CLASS_III_CAT_C if table is None else table
    if name not in table:
        raise VsimError(f"hq: unknown criterion {name!r}; known: {', '.join(table)}")
    b = table[name]
    return Criterion(
        name, float(value), b.level_of(float(value)), b, UNITS.get(name, ""), dict(detail)
    )


def phugoid_criterion(zeta_p: float, t_double_s: float | None = None) -> Criterion:
    """Phugoid: Level 1 zeta >= 0.04, Level 2 zeta >= 0, Level 3 time to double >= 55 s.

    ``t_double_s`` is needed only for an unstable phugoid (zeta < 0).
    """
    c = evaluate("phugoid", zeta_p, t_double_s=t_double_s)
    if zeta_p < 0.0:
        if t_double_s is None:
            raise VsimError("hq: unstable phugoid needs its time to double for the Level 3 check")
        lvl = 3 if t_double_s >= PHUGOID_L3_T_DOUBLE_MIN_S else LEVEL_BEYOND_3
        c = Criterion(c.name, c.value, lvl, c.bounds, c.unit, c.detail)
    return c


def overall_level(criteria: dict[str, Criterion]) -> int:
    """The worst Level among ``criteria`` (1 best; 4 is worse than Level 3)."""
    if not criteria:
        raise VsimError("hq: no criteria to grade")
    return max(c.level for c in criteria.values())


def rating_to_level(rating: float) -> int:
    """Pilot rating to Level (public-data.md): <= 3.5 Level 1, <= 6.5 Level 2, else 3.

    The CAL ten-point scale of seed 001 is read like Cooper-Harper; a 10
    (unflyable) is still Level 3 here. Boundary ratings go to the better Level.
    """
    if not 1.0 <= rating <= 10.0:
        raise VsimError(f"hq: pilot rating {rating}; allowed 1..10")
    if rating <= 3.5:
        return 1
    if rating <= 6.5:
        return 2
    return 3


# --- from modal numbers --------------------------------------------------------------


def long_criteria_from_modes(
    zeta_sp: float,
    omega_sp_rad_s: float,
    n_alpha_g_rad: float,
    zeta_p: float,
    t_double_p_s: float | None = None,
) -> dict[str, Criterion]:
    """Short-period damping, CAP = omega_sp^2 / (n/alpha) (seed 003 Eq. 34), phugoid."""
    if n_alpha_g_rad <= 0:
        raise VsimError(f"hq: n/alpha = {n_alpha_g_rad} g/rad; must be > 0 for CAP")
    cap = omega_sp_rad_s**2 / n_alpha_g_rad
    return {
        "short_period_zeta": evaluate("short_period_zeta", zeta_sp, omega_sp_rad_s=omega_sp_rad_s),
        "cap_s2": evaluate(
            "cap_s2", cap, omega_sp_rad_s=omega_sp_rad_s, n_alpha_g_rad=n_alpha_g_rad
        ),
        "phugoid": phugoid_criterion(zeta_p, t_double_p_s),
    }


def lat_criteria_from_modes(
    tau_r_s: float,
    spiral_t_double_s: float,
    zeta_d: float,
    omega_d_rad_s: float,
    time_to_bank_30_s: float | None = None,
) -> dict[str, Criterion]:
    """Roll mode, spiral (``inf`` if convergent), Dutch roll and (if given) time to bank 30 deg."""
    out = {
        "roll_tau_s": evaluate("roll_tau_s", tau_r_s),
        "spiral_t_double_s": evaluate("spiral_t_double_s", spiral_t_double_s),
        "dutch_roll_zeta": evaluate("dutch_roll_zeta", zeta_d),
        "dutch_roll_zeta_omega_rad_s": evaluate(
            "dutch_roll_zeta_omega_rad_s", zeta_d * omega_d_rad_s
        ),
        "dutch_roll_omega_rad_s": evaluate("dutch_roll_omega_rad_s", omega_d_rad_s),
    }
    if time_to_bank_30_s is not None:
        out["time_to_bank_30_s"] = evaluate("time_to_bank_30_s", time_to_bank_30_s)
    return out


# --- from linear models --------------------------------------------------------------


def _mode(modes, name: str, what: str):
    found = [m for m in modes if m.name == name]
    if not found:
        raise VsimError(
            f"hq: {what} model has no {name} mode "
            f"(found {', '.join(m.name for m in modes) or 'none'})"
        )
    return found[0]


def n_alpha_g_rad(sys, vt_fps: float | None = None, g_fps2: float = G_SEED_FPS2) -> float:
    """Acceleration sensitivity ``n/alpha``, g/rad, from a longitudinal model.

    The ``n_z_g`` output's coefficient on the ``alpha_rad`` state (the lift
    per alpha at constant speed, which is what CAP divides by); without such
    an output, ``-(V/g) A[alpha, alpha]`` with ``vt_fps`` given.
    """
    states = list(sys.state_labels)
    outs = list(sys.output_labels)
    if "alpha_rad" not in states:
        raise VsimError(
            f"hq: longitudinal model {sys.name} has no alpha_rad state; states {states}"
        )
    ia = states.index("alpha_rad")
    if "n_z_g" in outs:
        value = abs(float(np.asarray(sys.C)[outs.index("n_z_g"), ia]))
        if value > 0:
            return value
    if vt_fps is None:
        raise VsimError(f"hq: model {sys.name} has no n_z_g output; give vt_fps for n/alpha")
    return -vt_fps / g_fps2 * float(np.asarray(sys.A)[ia, ia])


def longitudinal_criteria(sys, vt_fps: float | None = None) -> dict[str, Criterion]:
    """MIL-F-8785C longitudinal criteria of a linear model (modes by vsim.core.modes)."""
    from vsim.core.modes import longitudinal_modes

    modes = longitudinal_modes(sys)
    sp = _mode(modes, "short_period", "longitudinal")
    ph = _mode(modes, "phugoid", "longitudinal")
    return long_criteria_from_modes(
        sp.zeta,
        sp.omega_n_rad_s,
        n_alpha_g_rad(sys, vt_fps),
        ph.zeta,
        getattr(ph, "t_double_s", None),
    )


def spiral_t_double_s(mode) -> float:
    """Spiral time to double amplitude, s; ``inf`` for a convergent spiral."""
    lam = float(np.real(mode.eigenvalues[0]))
    return math.log(2.0) / lam if lam > 0 else INF


def time_to_bank_s(
    sys,
    delta_a_max_rad: float,
    phi_target_deg: float = 30.0,
    aileron_lag: Any = None,
    dt_s: float = 0.01,
    t_max_s: float = 15.0,
) -> float:
    """Time for ``|phi|`` to reach ``phi_target_deg`` after a full-aileron step, s.

    The model is discretized exactly (zero-order hold, ``dt_s``); the aileron
    command passes through ``aileron_lag`` (an object with ``step(cmd, dt)
    -> position`` and optionally ``reset()``, e.g. vsim.targets.aileron_lag.AileronLag)
    when given, else it is an ideal step. Rudder held at zero. Linear
    interpolation inside the crossing step. ``inf`` if not reached by ``t_max_s``.

    The roll direction is the one full *positive* aileron gives (left roll
    in vsim's signs); a linear model banks the same either way.
    """
    from scipy.linalg import expm

    states = list(sys.state_labels)
    inputs = list(sys.input_labels)
    if "phi_rad" not in states or "delta_a_rad" not in inputs:
        raise VsimError(
            f"hq: lateral model {sys.name} needs a phi_rad state and delta_a_rad input; "
            f"has states {states} inputs {inputs}"
        )
    iphi, ja = states.index("phi_rad"), inputs.index("delta_a_rad")
    A = np.asarray(sys.A, dtype=float)
    b = np.asarray(sys.B, dtype=float)[:, ja]
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A * dt_s, b * dt_s
    E = expm(M)
    Ad, bd = E[:n, :n], E[:n, n]
    if aileron_lag is not None and hasattr(aileron_lag, "reset"):
        aileron_lag.reset()
    x = np.zeros(n)
    target = abs(phi_target_deg) * DEG2RAD
    prev = 0.0
    for k in range(int(round(t_max_s / dt_s))):
        u = aileron_lag.step(delta_a_max_rad, dt_s) if aileron_lag is not None else delta_a_max_rad
        x = Ad @ x + bd * u
        phi = abs(x[iphi])
        if phi >= target:
            frac = (target - prev) / (phi - prev) if phi > prev else 1.0
            return (k + frac) * dt_s
        prev = phi
    return INF


def lateral_criteria(
    sys,
    delta_a_max_rad: float | None = None,
    aileron_lag: Any = None,
    spiral_t_double_override_s: float | None = None,
) -> dict[str, Criterion]:
    """MIL-F-8785C lateral-directional criteria of a linear model (modes by vsim.core.modes).

    ``delta_a_max_rad`` (full-wheel aileron) enables time to bank 30 deg.
    ``spiral_t_double_override_s`` grades a measured spiral instead of the
    model's (seed 001: 8-10 s flown against 22.5 s computed).
    """
    from vsim.core.modes import lateral_modes

    modes = lateral_modes(sys)
    roll = _mode(modes, "roll", "lateral")
    spiral = _mode(modes, "spiral", "lateral")
    dr = _mode(modes, "dutch_roll", "lateral")
    t2 = (
        spiral_t_double_s(spiral)
        if spiral_t_double_override_s is None
        else spiral_t_double_override_s
    )
    ttb = None
    if delta_a_max_rad is not None:
        ttb = time_to_bank_s(sys, delta_a_max_rad, 30.0, aileron_lag)
    out = lat_criteria_from_modes(roll.tau_s, t2, dr.zeta, dr.omega_n_rad_s, ttb)
    if spiral_t_double_override_s is not None:
        out["spiral_t_double_s"].detail["override"] = "measured, not the model's"
    if ttb is not None:
        out["time_to_bank_30_s"].detail.update(
            delta_a_max_deg=delta_a_max_rad / DEG2RAD,
            aileron_lag=type(aileron_lag).__name__ if aileron_lag is not None else "ideal step",
        )
    return out


# --- C-5A configurations (seed 001) ---------------------------------------------------


@dataclass(frozen=True)
class HqResult:
    """Criteria and Levels of one longitudinal and/or lateral configuration."""

    long_name: str | None
    lat_name: str | None
    criteria: dict[str, Criterion]
    notes: tuple[str, ...] = ()

    @property
    def level(self) -> int:
        return overall_level(self.criteria)

    def level_of(self, names: tuple[str, ...]) -> int:
        return overall_level({k: v for k, v in self.criteria.items() if k in names})

    def as_dict(self) -> dict[str, Any]:
        lv = {}
        if any(k in self.criteria for k in LONG_CRITERIA):
            lv["longitudinal"] = self.level_of(LONG_CRITERIA)
        if any(k in self.criteria for k in LAT_CRITERIA):
            lv["lateral"] = self.level_of(LAT_CRITERIA)
        return {
            "standard": "MIL-F-8785C",
            "airplane_class": "III",
            "flight_phase_category": "C",
            "long": self.long_name,
            "lat": self.lat_name,
            "criteria": {k: c.as_dict() for k, c in self.criteria.items()},
            "levels": lv,
            "overall_level": self.level,
            "notes": list(self.notes),
        }


def _c5a_lat_model(lat: str):
    """(StateSpace, delta_a_max_rad, aileron lag, note) for a C-5A lateral configuration."""
    from vsim.targets import lateral

    sys = lateral.c5a_lateral(lat)
    da = float(lateral.lateral_derivatives(lat).delta_a_max_rad)
    try:
        from vsim.targets.aileron_lag import AileronLag
    except ImportError:
        return (sys, da, None,
                "time to bank through an ideal aileron step (no vsim.targets.aileron_lag)")
    lag = AileronLag(full_scale=da)
    return (sys, da, lag,
            "time to bank through vsim.targets.aileron_lag.AileronLag (seed 001 lag circuit)")


def c5a_hq(
    long: str | None = None,
    lat: str | None = None,
    derivatives: str = "synthesized",
    spiral_as_flown: bool = False,
) -> HqResult:
    """Criteria and Levels of C-5A configurations (seed 001 Tables II and III).

    Parameters
    ----------
    long : str, optional
        Table II letter or ``BASE`` (vsim.targets.c5a.long_config_names()).
    lat : str, optional
        ``C5A`` or a Table III letter (vsim.targets.c5a.lat_config_names()).
    derivatives : {"synthesized", "published"}
        Which longitudinal derivative set (vsim.targets.longitudinal).
    spiral_as_flown : bool
        Grade the spiral at the flown 8 s time to double (seed 001 Table III,
        "8-10 s"; the worse end) instead of the model's.
    """
    if long is None and lat is None:
        raise VsimError("hq: give a longitudinal (--long) and/or lateral (--lat) configuration")
    criteria: dict[str, Criterion] = {}
    notes: list[str] = []
    long_name = lat_name = None
    if long is not None:
        from vsim.targets.c5a import long_config
        from vsim.targets.longitudinal import c5a_longitudinal

        cfg = long_config(long)
        long_name = cfg.name
        criteria.update(longitudinal_criteria(c5a_longitudinal(cfg, derivatives)))
        notes.append(f"longitudinal: C-5A {cfg.name}, {derivatives} derivatives ({cfg.source})")
    if lat is not None:
        from vsim.targets.c5a import lat_config

        lcfg = lat_config(lat)
        lat_name = lcfg.name
        sys, da, lag, note = _c5a_lat_model(lcfg.name)
        override = None
        if spiral_as_flown:
            flown = lcfg.t_double_spiral_flown_s or (8.0, 10.0)
            override = float(min(flown))
            notes.append(
                f"spiral graded as flown: time to double {override} s (seed 001 Table III)"
            )
        criteria.update(lateral_criteria(sys, da, lag, override))
        notes.append(f"lateral: C-5A {lcfg.name} ({lcfg.source})")
        notes.append(note)
    return HqResult(long_name, lat_name, criteria, tuple(notes))


def target_hq(target: str, long: str | None = None, lat: str | None = None,
              derivatives: str = "synthesized") -> HqResult:
    """Criteria and Levels of any target's axes (``vsim hq --target``; docs/targets.md).

    Every axis ``target`` gives is graded, ``long`` / ``lat`` naming its rows (a row in
    the reference goes to the axes it is a row of). The bounds are this module's
    Class III, Category C ones whatever the airplane (a light airplane is Class I:
    MIL-F-8785C asks a faster roll mode and time to bank of it; the notes say so).
    Time to bank is through an ideal aileron step at the file's full-wheel aileron;
    CAP uses the model's n_z output.
    """
    from vsim.targets import registry

    name, row = registry.split_ref(target)
    tf = registry.find_target(name)
    rows = _rows_for(tf, row, {"long": long, "lat": lat})
    criteria: dict[str, Criterion] = {}
    notes = [f"bounds: MIL-F-8785C Class III, Category C, for {tf.name} ({tf.title})"]
    names: dict[str, str | None] = {"long": None, "lat": None}
    if "long" in rows:
        m = registry.long_model(tf.name, rows["long"], derivatives)
        names["long"] = m.key
        criteria.update(longitudinal_criteria(m.system, m.V0_fps))
        notes.append(f"longitudinal: {tf.name} {m.key} ({m.source})")
    if "lat" in rows:
        lm = registry.lat_model(tf.name, rows["lat"])
        names["lat"] = lm.key
        criteria.update(lateral_criteria(lm.system, lm.delta_a_max_rad))
        notes.append(f"lateral: {tf.name} {lm.key} ({lm.source}); time to bank through an "
                     f"ideal step of {lm.delta_a_max_rad / DEG2RAD:g} deg aileron")
    return HqResult(names["long"], names["lat"], criteria, tuple(notes))


def _rows_for(tf: Any, row: str | None, asked: dict[str, str | None]) -> dict[str, str | None]:
    """The row each axis of ``tf`` is graded at: ``asked``, else the reference's, else default.

    A reference's row goes to the axes it is a row of (``c5a:F``: long only); an axis
    the target lacks is left out, and asking a row of it is one line.
    """
    from vsim.targets import registry

    out: dict[str, str | None] = {}
    for kind in ("long", "lat"):
        if tf.axis(kind) is None:
            if asked[kind] is not None:
                raise VsimError(f"hq: --{kind} {asked[kind]!r}: target {tf.name!r} gives no "
                                f"{'longitudinal' if kind == 'long' else 'lateral'} axis")
            continue
        out[kind] = asked[kind]
        if asked[kind] is None and row is not None:
            try:
                registry.check_config(tf, kind, row)
                out[kind] = row
            except VsimError:
                pass
    if row is not None and all(out.get(k) != row for k in out):
        registry.check_config(tf, next(iter(out)), row)  # says why the row is no row
    return out


@dataclass(frozen=True)
class Comparison:
    """Predicted Level against the pilots' mean rating for one seed-001 configuration."""

    axis: str  # "longitudinal" or "lateral"
    name: str
    predicted_level: int
    rating_mean: float
    rating_range: float
    rating_level: int
    worst: tuple[str, ...]  # criteria at the predicted Level
    predicted_level_spiral_flown: int | None = None

    @property
    def agrees(self) -> bool:
        return self.predicted_level == self.rating_level


def compare_with_ratings(derivatives: str = "synthesized") -> list[Comparison]:
    """Every Table II and Table III configuration: predicted Level vs mean pilot rating.

    Longitudinal configurations are graded on the longitudinal criteria only
    and lateral ones on the lateral criteria only: seed 001 Sec. 4 says the
    pilots rated each axis independently of the other's base configuration.
    Lateral rows also carry the Level with the spiral as flown (8 s).
    Configurations whose Table III row is lost (Z) are skipped.
    """
    from vsim.targets.c5a import lat_config, lat_config_names, long_config, long_config_names

    rows: list[Comparison] = []
    for name in long_config_names():
        cfg = long_config(name)
        res = c5a_hq(long=name, derivatives=derivatives)
        lvl = res.level
        rows.append(
            Comparison(
                "longitudinal",
                cfg.name,
                lvl,
                cfg.rating_mean,
                cfg.rating_range,
                rating_to_level(cfg.rating_mean),
                _limiting(res.criteria, lvl),
            )
        )
    for name in lat_config_names():
        cfg = lat_config(name)
        if cfg.rating_mean is None or cfg.is_lost:
            continue
        res = c5a_hq(lat=name)
        flown = c5a_hq(lat=name, spiral_as_flown=True)
        lvl = res.level
        rows.append(
            Comparison(
                "lateral",
                cfg.name,
                lvl,
                cfg.rating_mean,
                cfg.rating_range or 0.0,
                rating_to_level(cfg.rating_mean),
                _limiting(res.criteria, lvl),
                flown.level,
            )
        )
    return rows


def _limiting(criteria: dict[str, Criterion], level: int) -> tuple[str, ...]:
    """Criteria that set a Level worse than 1 (empty when everything is Level 1)."""
    if level == 1:
        return ()
    return tuple(k for k, c in criteria.items() if c.level == level)


def comparison_figure(rows: list[Comparison], path) -> None:
    """Mean pilot rating (with range) against predicted Level, one marker per configuration."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 5.2))
    for lo, hi, col, lab in (
        (1, 3.5, "#d8f0d8", "L1"),
        (3.5, 6.5, "#fbf1cc", "L2"),
        (6.5, 10, "#f6d5d5", "L3"),
    ):
        ax.axhspan(lo, hi, color=col, zorder=0)
        ax.text(
            len(rows) - 0.4, (lo + hi) / 2, f"rating {lab}", va="center", ha="right", fontsize=8
        )
    level_to_rating = {1: 2.25, 2: 5.0, 3: 8.0, 4: 9.6}
    x = np.arange(len(rows))
    for i, r in enumerate(rows):
        col = "tab:blue" if r.axis == "longitudinal" else "tab:purple"
        ax.errorbar(
            i, r.rating_mean, yerr=r.rating_range / 2, fmt="o", color=col, capsize=3, zorder=3
        )
        ax.scatter(
            i,
            level_to_rating[r.predicted_level],
            marker="s",
            s=60,
            facecolors="none",
            edgecolors="k",
            zorder=4,
        )
        if (
            r.predicted_level_spiral_flown is not None
            and r.predicted_level_spiral_flown != r.predicted_level
        ):
            ax.scatter(
                i, level_to_rating[r.predicted_level_spiral_flown], marker="x", color="k", zorder=4
            )
    ax.set_xticks(x, [f"{r.name}\n{'long' if r.axis == 'longitudinal' else 'lat'}" for r in rows])
    from matplotlib.lines import Line2D

    ax.legend(
        handles=[
            Line2D([], [], marker="o", ls="", color="tab:blue", label="mean rating, longitudinal"),
            Line2D([], [], marker="o", ls="", color="tab:purple", label="mean rating, lateral"),
            Line2D([], [], marker="s", ls="", mfc="none", mec="k", label="predicted Level (model)"),
            Line2D([], [], marker="x", ls="", color="k", label="predicted Level, spiral as flown"),
        ],
        loc="lower left",
        fontsize=7,
    )
    ax.set_ylim(10, 1)
    ax.set_ylabel("pilot rating (CAL 10-point; bars: range)")
    ax.set_title(
        "C-5A configurations (seed 001 Tables II, III): mean pilot rating (dots) vs "
        "MIL-F-8785C predicted Level (squares; x: spiral as flown)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _jsonable(v: Any) -> Any:
    if isinstance(v, float | np.floating):
        v = float(v)
        # JSON has no infinity: null means "unbounded" in bounds, "never" for times
        return None if not math.isfinite(v) else v
    if isinstance(v, np.integer):
        return int(v)
    return v


# ------------------------------------------------------------- the configurations a run flew

#: Seed characteristics shown beside a configuration's rating, by axis (Tables II, III).
_CONFIG_FIELDS = {
    "long": (("f_nsp_cps", "f_nsp {} cps"), ("zeta_sp", "zeta_sp {}"),
             ("stick_force_lb_per_g", "F_ES/g {} lb/g"),
             ("stick_travel_in_per_g", "delta_ES/g {} in/g")),
    "lat": (("tau_r_s", "tau_R {} s"), ("pb2u_max", "(pb/2u)max {}")),
}


@dataclass(frozen=True)
class FlownConfiguration:
    """One axis of a run's configuration, as text a report or a recording shows.

    Attributes
    ----------
    axis : str
        ``"longitudinal (Table II)"``, ``"lateral (Table III)"`` or
        ``"lateral (Table I, as supplied)"``.
    name : str
        The configuration (``F``, ``T``, ``BASE@zeta_sp=0.35``).
    characteristics : str
        Its seed 001 row: f_nsp, zeta_sp, stick per g; or tau_R, (pb/2u)max.
    rating : str
        Its pilots' mean rating R with range, sd and count; a derived row
        that equals a seed row reads that row's; else why there is none.
    level : int
        The MIL-F-8785C Level (Class III, Category C) :func:`c5a_hq` predicts.
    criteria : str
        Each criterion's value and Level.
    """

    axis: str
    name: str
    characteristics: str
    rating: str
    level: int
    criteria: str


def level_name(level: int) -> str:
    """``"Level 2"``; :data:`LEVEL_BEYOND_3` reads ``"worse than Level 3"``."""
    return "worse than Level 3" if level >= LEVEL_BEYOND_3 else f"Level {level}"


def _g(v: float | None, digits: int = 4) -> str:
    return "-" if v is None or not math.isfinite(v) else f"{v:.{digits}g}"


def _names_quantity(c: Criterion) -> bool:
    """Whether a criterion's unit is the quantity it grades (``phugoid``: ``zeta_p``)."""
    return c.unit.isidentifier() and not c.name.endswith("_" + c.unit)


@functools.lru_cache(maxsize=64)
def graded_configuration(kind: str, name: str) -> FlownConfiguration | None:
    """A C-5A configuration (``kind`` ``"long"`` or ``"lat"``) graded, once per process.

    None where it is no C-5A configuration vsim can grade (a Ryan 92 case, row Z).
    Kept in the design cache (:mod:`vsim.core.design_cache`) keyed by the
    configuration, the C-5A data files and the grading code: a run's report and
    recording name their configuration's Level without importing python-control.
    """
    from vsim.core.paths import models_dir
    from vsim.targets import c5a

    data = [(f, (models_dir() / f).read_bytes()) for f in (c5a.LONG_FILE, c5a.LAT_FILE)]
    found = cached_design(
        "graded_configuration", (kind, name, data), ("analysis", "core", "targets"),
        lambda: _graded(kind, name), lambda g: None if g is None else asdict(g),
        lambda doc: None if doc is None else FlownConfiguration(**doc))
    return found


def _graded(kind: str, name: str) -> FlownConfiguration | None:
    """:func:`graded_configuration`'s grading (python-control's criteria)."""
    from vsim.targets import c5a

    try:
        cfg = c5a.table_config(kind, name)
        result = c5a_hq(**{kind: name})
    except VsimError:  # not a C-5A configuration vsim can grade
        return None
    axis = {"long": "longitudinal (Table II)", "lat": "lateral (Table III)"}[kind]
    if kind == "lat" and name == "C5A":
        axis = "lateral (Table I, as supplied)"
    shown = [text.format(_g(getattr(cfg, f))) for f, text in _CONFIG_FIELDS[kind]
             if getattr(cfg, f, None) is not None]
    rated, equal = c5a.rating_row(cfg)  # a derived row may equal one of the seed's
    if rated.rating_mean is None:
        rating = "not flown by the seed's pilots" + (
            f" (derived from {cfg.base})" if cfg.base else "")
    else:
        rating = ((f"as row {equal}, which it equals: " if equal else "")
                  + f"R {_g(rated.rating_mean, 3)} (range {_g(rated.rating_range, 3)}, "
                  f"sd {_g(rated.rating_sd, 3)}, n {rated.n_ratings})")
    criteria = ", ".join(
        f"{c.name}{' ' + c.unit if _names_quantity(c) else ''} {_g(c.value, 3)} "
        f"({'beyond L3' if c.level >= LEVEL_BEYOND_3 else f'L{c.level}'})"
        for c in result.criteria.values())
    return FlownConfiguration(axis, name, ", ".join(shown), rating, int(result.level), criteria)


def flown_configurations(meta: RunMeta) -> list[FlownConfiguration]:
    """The C-5A configurations a run flew (``meta.long``, ``meta.lat``), graded.

    An axis whose model is not the C-5A's (``meta.long_model``: a Ryan 92
    case) or that vsim cannot grade is left out. Each configuration is graded
    once per process.
    """
    out = []
    for kind, name, model in (("long", meta.long, meta.long_model),
                              ("lat", meta.lat, meta.lat_model)):
        if name and model == "c5a":
            flown = graded_configuration(kind, str(name))
            if flown is not None:
                out.append(flown)
    return out
