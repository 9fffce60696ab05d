"""Gain design ("calibration") of the lateral response-feedback system.

CAL's procedure (seed 001, Section 3): consult calibration grids for the gains
that give the C-5A's lumped constants, check them in flight, refine, fly
again until the match is good enough. vsim does the same in three steps:

1. **Design** on the host's linearization with servos and sensors
   (:func:`design_gains`): nonlinear least squares over the nine gains of
   :mod:`vsim.feedback` so the closed loop's Dutch roll (zeta, damped
   frequency), roll-mode tau_R, spiral root, Dutch roll |phi/beta| and phase,
   (pb/2u)_max of the lagged full-wheel step, the first yaw-rate peak of a
   rudder step and (weakly) the full-wheel sideslip history equal those of
   the C-5A model. Each residual is scaled by its bar, so 1.0 means "at the
   bar". Gains are bounded by servo authority (:func:`gain_bounds`); a
   configuration that cannot be matched inside them raises
   :class:`~vsim.errors.DesignError` naming the saturated gain or surface.
2. **Verify** by flying the calibration manoeuvres (aileron pulse, aileron
   doublet, rudder doublet, full-wheel step) on the host with the law in the
   loop and identifying the modal parameters from the records
   (:mod:`vsim.identify`).
3. **Refine**: shift the design aims by the identified-minus-target error
   and redesign, until every identified value is inside the bar
   (:func:`calibrate`). The result is cached per host and configuration in
   the user's ``<cache>/gains/<host>.toml`` (:func:`save_cached`); runs read
   it before the shipped ``models/gains/<host>.toml`` (:func:`load_cached`).

The bar (tracker issue 5): zeta_d +/-0.01, Dutch roll period 3 %, tau_R 5 %,
spiral time to double 15 %, |phi/beta| 5 %, phase 5 deg, (pb/2u)_max 5 %.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import control as ct
import numpy as np
from scipy.linalg import expm
from scipy.optimize import least_squares

from vsim.errors import ConfigError, DesignError, VsimError
from vsim.feedback import GAIN_NAMES, SEED_GAIN_NAMES, LateralGains
from vsim.identify import C5A_SPAN_FT, C5A_V0_FPS, classify_modes, roll_power
from vsim.paths import output_dir
from vsim.sensors import SensorSpec, sensor_lags_s
from vsim.units import DEG2RAD, RAD2DEG

LAT_OUTPUTS = ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad")
DESIGN_DT_S = 0.025
STEP_WINDOW_S = 6.0

#: the bar, per characteristic: (kind, size). "abs": |x - x_t| <= size; "rel": |x/x_t - 1| <= size
BAR: dict[str, tuple[str, float]] = {
    "zeta_d": ("abs", 0.01),
    "period_d_s": ("rel", 0.03),
    "tau_r_s": ("rel", 0.05),
    "spiral_t2_s": ("rel", 0.15),
    "phi_beta_ratio": ("rel", 0.05),
    "phi_beta_phase_deg": ("abs", 5.0),
    "pb2u_max": ("rel", 0.05),
}
#: how far over its stop the linear design may drive a surface during the full-wheel roll
#: (the servo clips it briefly; the calibration flight then judges the result)
SATURATION_ALLOWANCE = 1.10
#: reference excursions for the authority bounds of the feedback gains (EST, stated in docs)
AUTHORITY_REF = {"beta": 10.0 * DEG2RAD, "p": 20.0 * DEG2RAD, "r": 10.0 * DEG2RAD}


# --------------------------------------------------------------------------- plants
@dataclass(frozen=True)
class LateralPlant:
    """A host linearization reduced to what the lateral design needs.

    Attributes
    ----------
    A : ndarray (n, n)
        State matrix of the host with its servos (all states kept).
    B : ndarray (n, 2)
        Columns for the aileron and rudder servo commands, rad.
    C : ndarray (4, n)
        Rows beta_rad, p_rad_s, r_rad_s, phi_rad (perturbations).
    aileron_limit_rad, rudder_limit_rad : float
        Host surface authority about trim, rad.
    name : str
        Host name (cache key).
    lateral_states : ndarray of bool, optional
        Which states are beta, p, r, phi (for naming the closed-loop modes).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    aileron_limit_rad: float
    rudder_limit_rad: float
    name: str = "host"
    lateral_states: np.ndarray | None = None


def _row(sys: ct.StateSpace, name: str) -> np.ndarray:
    outs = list(sys.output_labels)
    if name in outs:
        k = outs.index(name)
        if np.any(sys.D[k] != 0.0):
            raise ConfigError(
                f"host linearization output {name} has a feedthrough; need a state output"
            )
        return np.asarray(sys.C[k], float)
    states = list(sys.state_labels)
    if name in states:
        row = np.zeros(sys.nstates)
        row[states.index(name)] = 1.0
        return row
    raise ConfigError(
        f"host linearization has no output or state {name}; outputs {', '.join(outs)}"
    )


def plant_from_linearization(
    sys: ct.StateSpace,
    aileron_limit_rad: float,
    rudder_limit_rad: float,
    name: str = "host",
) -> LateralPlant:
    """Pick the lateral inputs and outputs of a host linearization by name.

    ``sys`` is :meth:`vsim.host.Host.linearize` (or the linear stand-in's):
    inputs must include ``aileron_cmd_rad`` and ``rudder_cmd_rad``; beta, p,
    r, phi are taken from the outputs or, failing that, the states.
    """
    ins = list(sys.input_labels)
    try:
        cols = [ins.index("aileron_cmd_rad"), ins.index("rudder_cmd_rad")]
    except ValueError:
        raise ConfigError(
            f"host linearization inputs {', '.join(ins)}: need aileron_cmd_rad and rudder_cmd_rad"
        ) from None
    C = np.vstack([_row(sys, n) for n in LAT_OUTPUTS])
    states = list(sys.state_labels)
    mask = np.array([s in LAT_OUTPUTS for s in states])
    return LateralPlant(
        np.asarray(sys.A, float),
        np.asarray(sys.B, float)[:, cols],
        C,
        float(aileron_limit_rad),
        float(rudder_limit_rad),
        name,
        mask if mask.sum() == 4 else None,
    )


@dataclass(frozen=True)
class TargetModel:
    """The C-5A lateral model as the design sees it.

    Attributes
    ----------
    A, B, C : ndarray
        Model matrices; ``B`` columns delta_a_rad, delta_r_rad; ``C`` rows
        beta, p, r, phi.
    aileron_max_rad, rudder_max_rad : float
        Model surface for full wheel / full pedal, rad.
    config : str
        Table III configuration letter.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    aileron_max_rad: float
    rudder_max_rad: float
    config: str
    lateral_states: np.ndarray | None = None


#: prefix of the non-C-5A lateral targets' names (the gains-cache keys): "ryan92_IV" ...
RYAN92_PREFIX = "ryan92_"
#: Fraction of the Ryan 92's full aileron (``delta_a_max_rad()``) and 25 deg rudder that full
#: wheel and full pedal command. The linear Case IV model rolls at 234 deg/s peak for its full
#: aileron, the B-26 at 250 ft/s at 34 deg/s for its full 18 deg: the host can follow a tenth
#: of the Ryan's inceptor range (23 deg/s peak, about the C-5A's full-wheel 24 deg/s).
#: docs/ryan92.md "Emulation on the B-26".
RYAN92_INCEPTOR_FRACTION = 0.1


def target_model(
    config: str | ct.StateSpace,
    aileron_max_rad: float | None = None,
    rudder_max_rad: float | None = None,
) -> TargetModel:
    """The lateral model the feedback must make the host fly like.

    Parameters
    ----------
    config : str or ct.StateSpace
        A Table III letter (the C-5A, :mod:`vsim.lateral`), ``"ryan92_<case>"``
        (:func:`vsim.ryan92.emulation_target`, full wheel = its
        ``delta_a_max_rad()``, full pedal = the 25 deg rudder of seed 004 Sec.
        3.1.1), or any StateSpace with inputs ``delta_a_rad, delta_r_rad`` and
        beta, p, r, phi among its outputs or states (then named by
        ``sys.name``; its cache key).
    aileron_max_rad, rudder_max_rad : float, optional
        Model surfaces for full wheel / full pedal, rad; default the model's own.
    """
    from vsim import lateral

    if isinstance(config, ct.StateSpace):
        sys, name = config, str(config.name)
        da_max, dr_max = model_surface_limits()
    elif str(config).startswith(RYAN92_PREFIX):
        from vsim import ryan92

        case = ryan92.check_case(str(config)[len(RYAN92_PREFIX):], ryan92.EMULATION_CASES)
        sys, name = ryan92.emulation_target(case)[1], RYAN92_PREFIX + case
        da_max = RYAN92_INCEPTOR_FRACTION * ryan92.delta_a_max_rad()
        dr_max = RYAN92_INCEPTOR_FRACTION * 25.0 * DEG2RAD  # seed 004 Sec. 3.1.1 rudder
    else:
        sys, name = lateral.c5a_lateral(config), str(config)
        da_max, dr_max = model_surface_limits()
    da_max = da_max if aileron_max_rad is None else float(aileron_max_rad)
    dr_max = dr_max if rudder_max_rad is None else float(rudder_max_rad)
    ins = list(sys.input_labels)
    if "delta_a_rad" not in ins or "delta_r_rad" not in ins:
        raise ConfigError(f"lateral target {name}: inputs {', '.join(ins)}; need delta_a_rad "
                          "and delta_r_rad")
    cols = [ins.index("delta_a_rad"), ins.index("delta_r_rad")]
    C = np.vstack([_row(sys, n) for n in LAT_OUTPUTS])
    return TargetModel(
        np.asarray(sys.A, float),
        np.asarray(sys.B, float)[:, cols],
        C,
        da_max,
        dr_max,
        name,
        np.array([s in LAT_OUTPUTS for s in sys.state_labels]),
    )


def model_surface_limits() -> tuple[float, float]:
    """Model aileron (full wheel) and rudder (full pedal) deflections, rad."""
    from vsim import lateral

    da = getattr(lateral, "delta_a_max_rad", None)
    if callable(da):
        da = da()
    dr = getattr(lateral, "delta_r_max_rad", None)
    if callable(dr):
        dr = dr()
    if da is None:
        raise ConfigError("vsim.lateral defines no delta_a_max_rad (model aileron for full wheel)")
    # EST when the model does not say: 25 deg rudder for full pedal
    return float(da), float(dr) if dr is not None else 25.0 * DEG2RAD


# --------------------------------------------------------------------------- closed loop
def closed_loop(
    plant: LateralPlant, gains: LateralGains, sensors: SensorSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Host + sensors + feedback: matrices from model commands to beta, p, r, phi.

    Returns
    -------
    (A, B, C)
        ``B`` columns are the model aileron (lagged) and rudder commands, rad.
    """
    k = gains.as_array()
    Kfb = np.array([k[1:4], k[5:8]])
    Kff = np.array([[k[0], 0.0], [k[8], k[4]]])
    taus = sensor_lags_s(sensors)
    n = plant.A.shape[0]
    Cs = plant.C[:3]  # beta, p, r
    lagged = [i for i, tau in enumerate(taus) if tau > 0.0]
    direct = [i for i, tau in enumerate(taus) if tau <= 0.0]
    m = len(lagged)
    A = np.zeros((n + m, n + m))
    A[:n, :n] = plant.A
    if direct:
        A[:n, :n] += plant.B @ Kfb[:, direct] @ Cs[direct]
    for j, i in enumerate(lagged):
        A[:n, n + j] = plant.B @ Kfb[:, i]
        A[n + j, :n] = Cs[i] / taus[i]
        A[n + j, n + j] = -1.0 / taus[i]
    B = np.zeros((n + m, 2))
    B[:n] = plant.B @ Kff
    C = np.hstack([plant.C, np.zeros((4, m))])
    return A, B, C


def closed_loop_commands(
    plant: LateralPlant, gains: LateralGains, sensors: SensorSpec
) -> tuple[np.ndarray, np.ndarray]:
    """Host aileron and rudder commands of the closed loop: ``u = Cu x + Du v`` (rad).

    ``x`` is the state of :func:`closed_loop`, ``v`` the model commands.
    """
    k = gains.as_array()
    Kfb = np.array([k[1:4], k[5:8]])
    taus = sensor_lags_s(sensors)
    n = plant.A.shape[0]
    Cs = plant.C[:3]
    lagged = [i for i, tau in enumerate(taus) if tau > 0.0]
    Cu = np.zeros((2, n + len(lagged)))
    for i, tau in enumerate(taus):
        if tau <= 0.0:
            Cu[:, :n] += np.outer(Kfb[:, i], Cs[i])
    for j, i in enumerate(lagged):
        Cu[:, n + j] = Kfb[:, i]
    return Cu, np.array([[k[0], 0.0], [k[8], k[4]]])


def _simulate(A: np.ndarray, B: np.ndarray, C: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """ZOH simulation from rest; ``u`` shape (n, 2); outputs (n, 4) sampled before each step."""
    ns = A.shape[0]
    M = np.zeros((ns + 2, ns + 2))
    M[:ns, :ns] = A
    M[:ns, ns:] = B
    E = expm(M * dt)
    Phi, Gam = E[:ns, :ns], E[:ns, ns:]
    # outputs only: propagate y-relevant state with one mat-vec per sample
    x = np.zeros(ns)
    y = np.empty((u.shape[0], C.shape[0]))
    for k in range(u.shape[0]):
        y[k] = C @ x
        x = Phi @ x + Gam @ u[k]
    return y


def lagged_full_wheel(
    aileron_max_rad: float, dt_s: float = DESIGN_DT_S, duration_s: float = STEP_WINDOW_S
) -> np.ndarray:
    """Model aileron command after CAL's lag for a full right-wheel step at t = 0, rad."""
    from vsim.aileron_lag import AileronLag

    lag = AileronLag(full_scale=aileron_max_rad)
    n = int(round(duration_s / dt_s))
    return np.array([lag.step(-aileron_max_rad, dt_s) for _ in range(n)])


@dataclass(frozen=True)
class StepInputs:
    """Input histories the design evaluates responses to (dt :data:`DESIGN_DT_S`)."""

    aileron: np.ndarray  # (n, 2): lagged full wheel, no rudder
    rudder: np.ndarray  # (n, 2): no aileron, unit-fraction full pedal step (right pedal)

    @classmethod
    def for_model(cls, aileron_max_rad: float, rudder_max_rad: float) -> StepInputs:
        da = lagged_full_wheel(aileron_max_rad)
        n = da.size
        a = np.column_stack([da, np.zeros(n)])
        nr = int(round(5.0 / DESIGN_DT_S))
        r = np.column_stack([np.zeros(nr), np.full(nr, -0.2 * rudder_max_rad)])
        return cls(a, r)


def characteristics(
    A: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    steps: StepInputs,
    lateral_states: np.ndarray | None = None,
    commands: tuple[np.ndarray, np.ndarray] | None = None,
) -> dict[str, float]:
    """Modal parameters and step-response numbers of a lateral system.

    Keys: those of :meth:`vsim.identify.LateralModes.as_dict` plus
    ``pb2u_max`` (C-5A span and V0), ``phi_1s_deg`` (bank 1 s after the
    full-wheel step) and ``r_peak_rudder_deg_s`` (first yaw-rate peak for a
    fifth-pedal step; the rudder-gearing match).
    """
    out = classify_modes(A, B, C, lateral_states=lateral_states).as_dict()
    t = np.arange(steps.aileron.shape[0]) * DESIGN_DT_S
    Cx = C if commands is None else np.vstack([C, commands[0]])
    ya = _simulate(A, B, Cx, steps.aileron, DESIGN_DT_S)
    out["pb2u_max"] = roll_power(t, ya[:, 1], 0.0, window_s=6.0)
    if commands is not None:
        # surface commands until the roll-rate peak that defines (pb/2u)_max
        p_max = out["pb2u_max"] * 2.0 * C5A_V0_FPS / C5A_SPAN_FT
        k_peak = int(np.argmax(np.abs(ya[:, 1]) >= p_max * (1.0 - 1e-9)))
        u = ya[: k_peak + 1, 4:6] + steps.aileron[: k_peak + 1] @ commands[1].T
        out["aileron_peak_rad"] = float(np.max(np.abs(u[:, 0])))
        out["rudder_peak_rad"] = float(np.max(np.abs(u[:, 1])))
    out["phi_1s_deg"] = float(np.interp(1.0, t, ya[:, 3])) * RAD2DEG
    # sideslip of the full-wheel roll over its first 4 s: the yaw-due-to-aileron match
    out["_beta_aileron"] = ya[: int(round(4.0 / DESIGN_DT_S)), 0].copy()
    yr = _simulate(A, B, C, steps.rudder, DESIGN_DT_S)
    r = yr[:, 2]
    k = int(np.argmax(np.abs(r)))
    out["r_peak_rudder_deg_s"] = float(r[k]) * RAD2DEG
    out["phi_20s_deg"] = float("nan")
    return out


def target_characteristics(model: TargetModel) -> dict[str, float]:
    """The model's own characteristics (what the host must reproduce)."""
    steps = StepInputs.for_model(model.aileron_max_rad, model.rudder_max_rad)
    return characteristics(model.A, model.B, model.C, steps, model.lateral_states)


# --------------------------------------------------------------------------- bar checks
def bar_error(name: str, value: float, target: float) -> float:
    """Mismatch in units of the bar (|result| <= 1 is inside)."""
    kind, size = BAR[name]
    if name == "phi_beta_phase_deg":
        d = (value - target + 180.0) % 360.0 - 180.0
        return d / size
    if name == "spiral_t2_s":
        # compare the roots (1/T2), so a neutral spiral is not an infinity
        return (1.0 / value - 1.0 / target) * target / size if kind == "rel" else 0.0
    if kind == "abs":
        return (value - target) / size
    return (value / target - 1.0) / size


def within_bar(identified: dict[str, float], target: dict[str, float]) -> dict[str, bool]:
    """Per characteristic: identified inside the bar of the target."""
    return {k: abs(bar_error(k, identified[k], target[k])) <= 1.0 for k in BAR}


# --------------------------------------------------------------------------- design
def gain_bounds(plant: LateralPlant, model: TargetModel) -> tuple[np.ndarray, np.ndarray]:
    """Servo-authority bounds on the nine gains (GAIN_NAMES order).

    Gearings: full wheel / full pedal may use the whole host surface, no
    more (ga <= aileron_limit / model aileron max); the aileron-rudder
    crossfeed half the rudder for full wheel. Feedback gains: one
    feedback alone may not use more than the whole surface at the reference
    excursions :data:`AUTHORITY_REF` (10 deg sideslip, 20 deg/s roll rate,
    10 deg/s yaw rate).
    """
    a, r = plant.aileron_limit_rad, plant.rudder_limit_rad
    ref = AUTHORITY_REF
    hi = np.array(
        [
            a / model.aileron_max_rad,
            a / ref["beta"],
            a / ref["p"],
            a / ref["r"],
            r / model.rudder_max_rad,
            r / ref["beta"],
            r / ref["p"],
            r / ref["r"],
            0.5 * r / model.aileron_max_rad,
        ]
    )
    lo = -hi
    lo[0] = lo[4] = 0.0
    return lo, hi


_MATCH_KEYS = (
    "zeta_d",
    "period_d_s",
    "tau_r_s",
    "spiral_t2_s",
    "phi_beta_ratio",
    "phi_beta_phase_deg",
    "pb2u_max",
)


@dataclass
class Design:
    """Result of :func:`design_gains`.

    Attributes
    ----------
    gains : LateralGains
    predicted : dict
        Characteristics of the designed closed loop (linear model).
    aim : dict
        Values the design aimed at (the target, shifted by refinement).
    bar_errors : dict
        Predicted minus aim in bar units.
    """

    gains: LateralGains
    predicted: dict[str, float]
    aim: dict[str, float]
    bar_errors: dict[str, float] = field(default_factory=dict)


def design_gains(
    plant: LateralPlant,
    model: TargetModel,
    sensors: SensorSpec | None = None,
    aim: dict[str, float] | None = None,
    start: LateralGains | None = None,
    tolerance: float = 0.5,
) -> Design:
    """Choose the nine gains so the closed loop matches the model.

    Parameters
    ----------
    plant : LateralPlant
        Host linearization with servos.
    model : TargetModel
        The C-5A configuration.
    sensors : SensorSpec, optional
        Sensor lags in the loop (noise ignored).
    aim : dict, optional
        Characteristics to aim at (default: the model's own).
    start : LateralGains, optional
        Initial guess (a cached or previous design).
    tolerance : float
        Largest accepted predicted mismatch, in bar units.

    Raises
    ------
    DesignError
        When the best gains inside the authority bounds leave a mismatch
        above ``tolerance`` of the bar; the message names the characteristic
        and the gain(s) at their bound.
    """
    sensors = (sensors or SensorSpec()).quiet()
    target = target_characteristics(model)
    aim = dict(target if aim is None else aim)
    steps = StepInputs.for_model(model.aileron_max_rad, model.rudder_max_rad)
    lo, hi = gain_bounds(plant, model)
    span = hi - lo
    keys = _MATCH_KEYS + ("r_peak_rudder_deg_s",)

    def evaluate(k: np.ndarray) -> dict[str, float] | None:
        A, B, C = closed_loop(plant, LateralGains.from_array(k), sensors)
        if np.max(np.linalg.eigvals(A).real) > 1.0:
            return None
        mask = None
        if plant.lateral_states is not None:
            mask = np.zeros(A.shape[0], bool)
            mask[: plant.A.shape[0]] = plant.lateral_states
        cmd = closed_loop_commands(plant, LateralGains.from_array(k), sensors)
        try:
            return characteristics(A, B, C, steps, mask, cmd)
        except VsimError:
            return None

    beta_ref = np.asarray(aim["_beta_aileron"])
    # weak: the modes are the bar; a 25 % rms sideslip mismatch costs one bar unit
    beta_scale = 0.25 * max(float(np.max(np.abs(beta_ref))), 1e-4)
    n_res = len(_MATCH_KEYS) + 4 + len(GAIN_NAMES)

    def residual(k: np.ndarray) -> np.ndarray:
        ch = evaluate(k)
        if ch is None:
            return np.full(n_res, 50.0)
        res = [bar_error(n, ch[n], aim[n]) for n in _MATCH_KEYS]
        res.append((ch["r_peak_rudder_deg_s"] / aim["r_peak_rudder_deg_s"] - 1.0) / 0.05)
        e_beta = ch["_beta_aileron"] - beta_ref
        res.append(float(np.sqrt(np.mean(e_beta**2))) / beta_scale)
        # the full-wheel roll must fit the surface authority: the linear loop may ask for
        # up to SATURATION_ALLOWANCE over the stop (a brief clip the flight check judges)
        wall = SATURATION_ALLOWANCE - 0.02
        res.append(max(0.0, ch["aileron_peak_rad"] / plant.aileron_limit_rad - wall) / 0.02)
        res.append(max(0.0, ch["rudder_peak_rad"] / plant.rudder_limit_rad - wall) / 0.02)
        # a whisper of gain size, to pick the gentlest of equally good solutions
        res.extend(1e-3 * k / span)
        return np.array(res)

    guesses = [_initial_guess(plant, model, lo, hi)] if start is None else [start.as_array()]
    if start is None:
        rng = np.random.default_rng(5)
        guesses += [
            np.clip(guesses[0] + 0.1 * span * rng.standard_normal(span.size), lo, hi)
            for _ in range(1)
        ]
    best = None
    for g in guesses:
        g = np.clip(g, lo + 1e-9 * span, hi - 1e-9 * span)
        sol = least_squares(
            residual, g, bounds=(lo, hi), x_scale=span, diff_step=1e-6, max_nfev=120
        )
        if best is None or sol.cost < best.cost:
            best = sol
        if np.max(np.abs(sol.fun[: len(keys)])) < 0.05:
            break
    k = best.x
    ch = evaluate(k)
    gains = LateralGains.from_array(k)
    if ch is None:
        raise DesignError(
            f"configuration {model.config}: no stable gain set found on host {plant.name}"
        )
    errs = {n: bar_error(n, ch[n], aim[n]) for n in _MATCH_KEYS}
    worst = max(errs, key=lambda n: abs(errs[n]))
    for surf, lim in (("aileron", plant.aileron_limit_rad), ("rudder", plant.rudder_limit_rad)):
        peak = ch[f"{surf}_peak_rad"]
        if peak > lim * SATURATION_ALLOWANCE or (
            abs(errs[worst]) > tolerance and peak > lim * (SATURATION_ALLOWANCE - 0.03)
        ):
            terms = _surface_terms(plant, gains, sensors, steps, 0 if surf == "aileron" else 1)
            order = sorted(terms, key=lambda n: -abs(terms[n]))
            which = ", ".join(
                f"{n} ({SEED_GAIN_NAMES[n]}) {terms[n] * RAD2DEG:+.1f} deg"
                for n in order
                if abs(terms[n]) > 0.05 * peak
            )
            raise DesignError(
                f"configuration {model.config} on host {plant.name}: {worst} misses by "
                f"{errs[worst]:+.2f} bars; the full-wheel roll needs {peak * RAD2DEG:.1f} deg of "
                f"{surf} against the host's {lim * RAD2DEG:.1f} deg: {surf} saturated by "
                f"gain {which} (servo authority)"
            )
    if abs(errs[worst]) > tolerance:
        at_bound = [
            GAIN_NAMES[i]
            for i in range(len(GAIN_NAMES))
            if min(k[i] - lo[i], hi[i] - k[i]) < 1e-4 * span[i]
        ]
        if at_bound:
            which = ", ".join(
                f"{n} ({SEED_GAIN_NAMES[n]}) = {k[GAIN_NAMES.index(n)]:.4g} at its bound "
                f"[{lo[GAIN_NAMES.index(n)]:.4g}, {hi[GAIN_NAMES.index(n)]:.4g}]"
                for n in at_bound
            )
            raise DesignError(
                f"configuration {model.config} on host {plant.name}: {worst} misses the target by "
                f"{errs[worst]:+.2f} bars with gain saturated: {which} (servo authority)"
            )
        raise DesignError(
            f"configuration {model.config} on host {plant.name}: {worst} misses the target by "
            f"{errs[worst]:+.2f} bars; no gain is at its authority bound"
        )
    return Design(gains, ch, aim, errs)


def _surface_terms(
    plant: LateralPlant, gains: LateralGains, sensors: SensorSpec, steps: StepInputs, surface: int
) -> dict[str, float]:
    """Each gain's share of one host surface command when it peaks in the full-wheel roll, rad."""
    A, B, _ = closed_loop(plant, gains, sensors)
    Cu, Du = closed_loop_commands(plant, gains, sensors)
    n = plant.A.shape[0]
    taus = sensor_lags_s(sensors)
    # sensed beta, p, r: the sensor states, or the plant outputs for lag-free sensors
    Cs = np.zeros((3, A.shape[0]))
    j = 0
    for i, tau in enumerate(taus):
        if tau > 0.0:
            Cs[i, n + j] = 1.0
            j += 1
        else:
            Cs[i, :n] = plant.C[i]
    y = _simulate(A, B, np.vstack([Cs, Cu]), steps.aileron, DESIGN_DT_S)
    u = y[:, 3 + surface] + steps.aileron @ Du[surface]
    k = int(np.argmax(np.abs(u)))
    g = gains.as_dict()
    sensed = ("beta", "p", "r")
    pre = "ka" if surface == 0 else "kr"
    out = {f"{pre}_{q}": g[f"{pre}_{q}"] * y[k, i] for i, q in enumerate(sensed)}
    if surface == 0:
        out["ga"] = g["ga"] * steps.aileron[k, 0]
    else:
        out["gr"] = g["gr"] * steps.aileron[k, 1]
        out["gr_a"] = g["gr_a"] * steps.aileron[k, 0]
    return out


def _initial_guess(
    plant: LateralPlant, model: TargetModel, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """Gains that make the host's rolling and yawing derivatives the model's.

    The host's (beta, p, r) -> (p', r') rows and its surface effectiveness
    come from the linearization's DC behaviour of the servo (the servo
    states are invisible here, so effectiveness is read from A @ x for a
    held command).
    """
    A, B, C = plant.A, plant.B, plant.C
    # effectiveness: response rate of p, r to a held servo command, at steady servo position
    try:
        n = A.shape[0]
        # servo states: driven directly by a command and not themselves an output
        # (a stock host without servo states has its surfaces act in B directly)
        servo = [i for i in range(n) if np.any(B[i] != 0.0) and not np.any(C[:, i] != 0.0)]
        x_servo = np.zeros((n, 2))
        for j in range(2):
            for i in servo:
                if B[i, j] != 0.0 and A[i, i] != 0.0:
                    x_servo[i, j] = -B[i, j] / A[i, i]
        direct = B.copy()
        direct[servo] = 0.0
        eff = C[1:3] @ (A @ x_servo + direct)  # rows p', r'; columns aileron, rudder
        # host derivative rows (dp/dbeta ...) by pseudo-inverse of C on beta, p, r
        Cinv = np.linalg.pinv(C[:3])
        host_LN = C[1:3] @ A @ Cinv  # 2 x 3
        model_LN = model.C[1:3] @ model.A @ np.linalg.pinv(model.C[:3])
        Kfb = np.linalg.solve(eff, model_LN - host_LN)
        m_eff = model.C[1:3] @ model.B
        ga = abs(m_eff[0, 0] / eff[0, 0])
        gr = abs(m_eff[1, 1] / eff[1, 1])
        # crossfeed: the model's yawing moment per aileron command (N'_da)
        gr_a = (m_eff[1, 0] - eff[1, 0] * ga) / eff[1, 1]
        k = np.array([ga, *Kfb[0], gr, *Kfb[1], gr_a])
        if not np.all(np.isfinite(k)):
            raise ValueError
    except (ValueError, np.linalg.LinAlgError):
        k = np.array([0.5 * hi[0], 0, 0, 0, 0.5 * hi[4], 0, 0, 0, 0])
    return np.clip(k, lo, hi)


# --------------------------------------------------------------------------- manoeuvres
@dataclass(frozen=True)
class Manoeuvre:
    """One calibration manoeuvre: wheel and pedal inputs over a record length.

    Attributes
    ----------
    name : str
        ``aileron_pulse``, ``aileron_doublet``, ``rudder_doublet``, ``full_wheel_step`` ...
    wheel_deg, pedal_in : vsim.inputs.Signal
        Inceptor histories (right positive).
    duration_s : float
        Record length, s.
    use_for : str
        ``modes`` (fed to the model fit) or ``roll_power`` (full-wheel step).
    t_input_s : float
        Start of the input, s.
    """

    name: str
    wheel_deg: Any
    pedal_in: Any
    duration_s: float
    use_for: str = "modes"
    t_input_s: float = 1.0


def default_manoeuvres() -> list[Manoeuvre]:
    """CAL-style calibration set (seed 001 Figures 15-20): small inputs for the modes.

    Aileron pulse (quarter wheel for 2 s), aileron doublet (quarter wheel,
    1.5 s each way) and rudder doublet (1 in, 2 s each way: half the Dutch
    roll period, to excite it) each followed by 25 s of free response, and a
    full-wheel step held 4 s for (pb/2u)_max and the bank reached in 1 s.
    """
    from vsim.inputs import Constant, Doublet, Pulse, Step

    zero = Constant(0.0)
    return [
        Manoeuvre("aileron_pulse", Pulse(15.0, 1.0, 2.0), zero, 26.0),
        Manoeuvre("aileron_doublet", Doublet(15.0, 1.0, 1.5, 0.2), zero, 26.0),
        Manoeuvre("rudder_doublet", zero, Doublet(1.0, 1.0, 2.0, 0.2), 28.0),
        Manoeuvre("full_wheel_step", Step(60.0, 1.0), zero, 5.0, use_for="roll_power"),
    ]


FlyFn = Callable[[Manoeuvre, LateralGains], Any]


def fly_direct(
    host: Any,
    make_law: Callable[[LateralGains], Any],
) -> FlyFn:
    """A flyer that steps ``host`` with the lateral law and the longitudinal controls at trim.

    Used on the linear stand-in (whose longitudinal motion is decoupled) and
    when no runner is available. Records the TimeHistory signals the runner
    logs (``host/beta_deg`` ...) plus the law's ``vss/*`` signals.
    """
    from vsim.history import HistoryBuffer

    def fly(man: Manoeuvre, gains: LateralGains) -> Any:
        trim = host.trim_result
        host.reset()
        law = make_law(gains)
        law.reset()
        from vsim.flight import MEASUREMENTS

        meas_names = list(getattr(host, "measurement_names", MEASUREMENTS))
        idx = {n: meas_names.index(n) for n in ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad")}
        n = int(round(man.duration_s / host.dt_s))
        buf = None
        for _ in range(n + 1):
            t = host.t_s
            meas = host.read()
            inc = {"wheel_deg": man.wheel_deg(t), "pedal_in": man.pedal_in(t)}
            a_cmd, r_cmd = law.step(meas, inc, t)
            row = {
                "host/beta_deg": meas[idx["beta_rad"]] * RAD2DEG,
                "host/p_deg_s": meas[idx["p_rad_s"]] * RAD2DEG,
                "host/r_deg_s": meas[idx["r_rad_s"]] * RAD2DEG,
                "host/phi_deg": meas[idx["phi_rad"]] * RAD2DEG,
                "pilot/wheel_deg": inc["wheel_deg"],
                "pilot/pedal_in": inc["pedal_in"],
                "surfaces/aileron_cmd_deg": a_cmd * RAD2DEG,
                "surfaces/rudder_cmd_deg": r_cmd * RAD2DEG,
                **law.signals,
            }
            if buf is None:
                buf = HistoryBuffer(list(row), capacity=n + 1)
            buf.append(t, [row[k] for k in buf.names])
            host.command(trim.elevator_rad, a_cmd, r_cmd, trim.throttle)
            host.step()
        return buf.finish({"manoeuvre": man.name, "dt_s": host.dt_s})

    return fly


def record_of(th: Any, name: str = "") -> Any:
    """An identification :class:`~vsim.identify.Record` from a calibration TimeHistory."""
    from vsim.identify import Record

    x = (
        np.column_stack(
            [th["host/beta_deg"], th["host/p_deg_s"], th["host/r_deg_s"], th["host/phi_deg"]]
        )
        * DEG2RAD
    )
    x = x - x[0]
    u = np.column_stack([th["vss/delta_a_model_deg"], th["vss/delta_r_model_deg"]]) * DEG2RAD
    return Record(np.asarray(th.t_s, float), x, u, name)


def identify_histories(
    histories: dict[str, Any], manoeuvres: Sequence[Manoeuvre]
) -> tuple[dict[str, float], Any]:
    """Identified characteristics from the calibration records.

    Returns
    -------
    (identified, fitted)
        ``identified`` has the keys of :data:`BAR` plus ``omega_n_d_rad_s``,
        ``phi_1s_deg``, ``fit_fraction``; ``fitted`` is the
        :class:`~vsim.identify.FittedModel`.
    """
    from vsim.identify import fit_lateral_model, modal_characteristics

    recs = [record_of(histories[m.name], m.name) for m in manoeuvres if m.use_for == "modes"]
    if not recs:
        raise VsimError(
            "calibration: no manoeuvre with use_for = 'modes' to identify the modes from"
        )
    fitted = fit_lateral_model(recs)
    out = modal_characteristics(fitted)
    out["fit_fraction"] = fitted.fit_fraction
    steps = [m for m in manoeuvres if m.use_for == "roll_power"]
    if steps:
        m = steps[0]
        th = histories[m.name]
        t = np.asarray(th.t_s, float)
        p = np.asarray(th["host/p_deg_s"]) * DEG2RAD
        phi = np.asarray(th["host/phi_deg"]) * DEG2RAD
        out["pb2u_max"] = roll_power(t, p - p[0], m.t_input_s, window_s=m.duration_s - m.t_input_s)
        out["phi_1s_deg"] = float(np.interp(m.t_input_s + 1.0, t, phi - phi[0])) * RAD2DEG
    return out, fitted


# --------------------------------------------------------------------------- refinement
def _refined_aim(
    aim: dict[str, float], ident: dict[str, float], target: dict[str, float]
) -> dict[str, float]:
    """Shift the aims by the identified error (what a calibration flight tells CAL)."""
    new = dict(aim)
    for k, (kind, _) in BAR.items():
        if k == "spiral_t2_s":
            lam = 1.0 / aim[k] + (1.0 / target[k] - 1.0 / ident[k])
            new[k] = 1.0 / lam if lam != 0.0 else math.inf
        elif kind == "abs":
            new[k] = aim[k] + (target[k] - ident[k])
        else:
            new[k] = aim[k] * target[k] / ident[k]
    return new


@dataclass
class Calibration:
    """Outcome of :func:`calibrate` for one host and configuration.

    Attributes
    ----------
    config, host : str
    gains : LateralGains
    target : dict
        The C-5A model's characteristics.
    identified : dict
        Characteristics identified from the last set of calibration records.
    predicted : dict
        The designed linear closed loop's characteristics.
    bar_errors : dict
        identified vs target in bar units.
    iterations : int
        Design-fly-identify rounds flown.
    passed : bool
        Every characteristic inside the bar.
    histories : dict
        Last calibration records by manoeuvre name.
    fitted : FittedModel
    """

    config: str
    host: str
    gains: LateralGains
    target: dict[str, float]
    identified: dict[str, float]
    predicted: dict[str, float]
    bar_errors: dict[str, float]
    iterations: int
    passed: bool
    histories: dict[str, Any] = field(default_factory=dict)
    fitted: Any = None
    aim: dict[str, float] = field(default_factory=dict)
    sensors: SensorSpec = field(default_factory=SensorSpec)
    limit: str | None = None


def calibrate(
    plant: LateralPlant,
    model: TargetModel,
    fly: FlyFn,
    sensors: SensorSpec | None = None,
    manoeuvres: Sequence[Manoeuvre] | None = None,
    max_iterations: int = 4,
    margin: float = 0.5,
    start: LateralGains | None = None,
    log: Callable[[str], None] | None = None,
) -> Calibration:
    """Design, fly the calibration manoeuvres, identify, refine until inside the bar.

    Parameters
    ----------
    plant : LateralPlant
        Host linearization (design model).
    model : TargetModel
        The configuration to reproduce.
    fly : callable
        ``fly(manoeuvre, gains) -> TimeHistory`` on the host (``fly_direct``
        or the runner-based flyer).
    sensors : SensorSpec, optional
        Sensors in the design loop (their lags; the flyer's law has its own).
    manoeuvres : sequence of Manoeuvre, optional
        Default :func:`default_manoeuvres`.
    max_iterations : int
        Rounds of design and flight.
    margin : float
        Stop refining once every identified error is within this fraction of the bar.
    start : LateralGains, optional
        Initial gains (e.g. from the cache).
    log : callable, optional
        Progress lines.
    """
    sensors = sensors or SensorSpec()
    mans = list(manoeuvres or default_manoeuvres())
    target = target_characteristics(model)
    aim = dict(target)
    best: Calibration | None = None
    gains = start
    limit: str | None = None
    for it in range(1, max_iterations + 1):
        try:
            design = design_gains(plant, model, sensors, aim=aim, start=gains)
        except DesignError as exc:
            if best is None:
                raise
            # the refined aim is out of reach (usually roll power at the aileron stop):
            # keep refining the rest with the roll-power aim of the last flown design
            try:
                aim = dict(aim, pb2u_max=best.aim["pb2u_max"])
                design = design_gains(plant, model, sensors, aim=aim, start=gains)
                limit = f"roll-power refinement held: {exc}"
            except DesignError as exc2:
                limit = str(exc2)
                if log:
                    log(f"  round {it}: refinement stopped: {exc2}")
                break
        gains = design.gains
        histories = {m.name: fly(m, gains) for m in mans}
        ident, fitted = identify_histories(histories, mans)
        errs = {k: bar_error(k, ident[k], target[k]) for k in BAR}
        worst = max(abs(v) for v in errs.values())
        if log:
            log(
                f"  round {it}: worst {worst:.2f} bar ("
                + ", ".join(f"{k} {v:+.2f}" for k, v in errs.items())
                + ")"
            )
        cal = Calibration(
            model.config,
            plant.name,
            gains,
            target,
            ident,
            design.predicted,
            errs,
            it,
            worst <= 1.0,
            histories,
            fitted,
            dict(aim),
            sensors,
        )
        if best is None or worst < max(abs(v) for v in best.bar_errors.values()):
            best = cal
        if worst <= margin:
            break
        aim = _refined_aim(aim, ident, target)
    assert best is not None
    best.iterations = it
    best.limit = limit
    if not best.passed:
        sat = saturation_report(best)
        if sat:
            best.limit = sat
    return best


def saturation_report(cal: Calibration) -> str | None:
    """Which surface clipped in the calibration flights, and each gain's share at that time.

    None when no surface command reached the host's stop.
    """
    from vsim.feedback import GAIN_NAMES

    parts = []
    for name, th in cal.histories.items():
        for surf, flag, ff_key, terms in (
            ("aileron", "vss/aileron_saturated", "vss/aileron_ff_deg", GAIN_NAMES[1:4]),
            ("rudder", "vss/rudder_saturated", "vss/rudder_ff_deg", GAIN_NAMES[5:8]),
        ):
            if flag not in th.signals:
                continue
            sat = np.asarray(th[flag]) > 0.5
            if not sat.any():
                continue
            k = int(np.argmax(sat))
            dt = float(th.t_s[1] - th.t_s[0])
            sensed = [th[f"vss/{q}"] - th[f"vss/{q}"][0]
                      for q in ("beta_sensed_deg", "p_sensed_deg_s", "r_sensed_deg_s")]
            g = cal.gains.as_dict()
            ff_name = "ga" if surf == "aileron" else "gr_a"
            share = {ff_name: float(th[ff_key][k])}
            share.update({n: g[n] * float(sensed[i][k]) for i, n in enumerate(terms)})
            order = sorted(share, key=lambda n: -abs(share[n]))
            parts.append(
                f"{surf} saturated for {sat.sum() * dt:.1f} s in {name} from t = {th.t_s[k]:.2f} s "
                "by gain " + ", ".join(f"{n} ({SEED_GAIN_NAMES[n]}) {share[n]:+.1f} deg"
                                       for n in order if abs(share[n]) > 0.5)
            )
    return "; ".join(parts) + " (servo authority)" if parts else None


# --------------------------------------------------------------------------- Part 60
def part60_verdicts(
    identified: dict[str, float],
    target: dict[str, float],
    fitted_A: np.ndarray | None = None,
    target_A: np.ndarray | None = None,
) -> dict[str, dict[str, Any]]:
    """14 CFR Part 60 App. A Table A2A verdicts for the lateral tests.

    2.d.7 Dutch roll (period, damping or time to half, bank-sideslip peak
    spacing), 2.d.2 roll response (roll rate), 2.d.4 spiral (trend, bank in
    20 s from a 10 deg release, when both matrices are given). Tolerances
    from models/tolerances.toml ``[part60_other]``.
    """
    tol = _part60_tolerances()
    out: dict[str, dict[str, Any]] = {}
    dT = abs(identified["period_d_s"] - target["period_d_s"])
    out["2.d.7_dutch_roll_period"] = {
        "error_s": dT,
        "pass": dT
        <= max(tol["dutch_roll_period_s"], tol["dutch_roll_period_frac"] * target["period_d_s"]),
        "tolerance": "+/-0.5 s or +/-10 % period",
    }
    dz = abs(identified["zeta_d"] - target["zeta_d"])

    def t_half(ch: dict[str, float]) -> float:
        return math.log(2.0) / (ch["zeta_d"] * ch["omega_n_d_rad_s"])

    dth = abs(t_half(identified) / t_half(target) - 1.0)
    out["2.d.7_dutch_roll_damping"] = {
        "zeta_error": dz,
        "t_half_error_frac": dth,
        "pass": dz <= tol["dutch_roll_zeta_abs"] or dth <= tol["dutch_roll_t_half_frac"],
        "tolerance": "+/-10 % time to half or +/-0.02 damping ratio",
    }

    def peak_dt(ch: dict[str, float]) -> float:
        w_d = 2.0 * math.pi / ch["period_d_s"]
        return math.radians(ch["phi_beta_phase_deg"]) / w_d

    ddt = abs(peak_dt(identified) - peak_dt(target))
    out["2.d.7_bank_sideslip_peak_spacing"] = {
        "error_s": ddt,
        "pass": ddt
        <= max(tol["dutch_roll_peak_dt_s"], tol["dutch_roll_peak_dt_frac"] * abs(peak_dt(target))),
        "tolerance": "+/-20 % or +/-1 s time between bank and sideslip peaks",
    }
    p_err = abs(identified["pb2u_max"] - target["pb2u_max"]) * 2.0 * C5A_V0_FPS / C5A_SPAN_FT
    out["2.d.2_roll_rate"] = {
        "error_deg_s": p_err * RAD2DEG,
        "pass": p_err * RAD2DEG <= tol["roll_rate_deg_s"]
        or abs(identified["pb2u_max"] / target["pb2u_max"] - 1.0) <= tol["roll_rate_frac"],
        "tolerance": "+/-10 % or +/-2 deg/s roll rate",
    }
    if fitted_A is not None and target_A is not None:

        def bank20(A: np.ndarray) -> float:
            x0 = np.zeros(A.shape[0])
            x0[3] = 10.0
            return float((expm(A * 20.0) @ x0)[3])

        b_i, b_t = bank20(fitted_A), bank20(target_A[:4, :4])
        trend = (identified["spiral_t2_s"] > 0) == (target["spiral_t2_s"] > 0)
        out["2.d.4_spiral"] = {
            "bank_20s_deg": b_i,
            "target_bank_20s_deg": b_t,
            "pass": trend
            and (
                abs(b_i - b_t) <= tol["spiral_bank_deg"]
                or abs(b_i / b_t - 1.0) <= tol["spiral_bank_frac"]
            ),
            "tolerance": "correct trend and +/-2 deg or +/-10 % bank in 20 s (from 10 deg)",
        }
    return out


def _part60_tolerances() -> dict[str, float]:
    import tomllib

    from vsim.paths import models_dir

    path = models_dir() / "tolerances.toml"
    with open(path, "rb") as f:
        data = tomllib.load(f)
    try:
        return {k: float(v) for k, v in data["part60_other"].items() if isinstance(v, int | float)}
    except KeyError:
        raise ConfigError(f"{path}: missing table [part60_other]") from None


# --------------------------------------------------------------------------- cache
def shipped_gains_file(host: str) -> Path:
    """``models/gains/<host>.toml``: the calibrations shipped with vsim (read-only at run time)."""
    from vsim.paths import models_dir

    return models_dir() / "gains" / f"{host}.toml"


def user_gains_file(host: str) -> Path:
    """``<user gains folder>/<host>.toml`` (:func:`vsim.paths.user_gains_dir`): where
    ``vsim calibrate`` writes by default and where a run looks first."""
    from vsim.paths import user_gains_dir

    return user_gains_dir() / f"{host}.toml"


@dataclass(frozen=True)
class GainsSource:
    """Where one configuration's cached entry was read: the file and its text's sha256."""

    path: Path
    sha256: str

    def as_dict(self) -> dict[str, str]:
        return {"path": str(self.path), "sha256": self.sha256}


def _lookup(host: str, config: str) -> tuple[GainsSource, dict[str, Any]] | None:
    """The first of the user's and the shipped gains files with ``[config.<config>]``."""
    import hashlib
    import tomllib

    for path in (user_gains_file(host), shipped_gains_file(host)):
        if not path.is_file():
            continue
        text = path.read_text(encoding="utf-8")
        try:
            data = _parsed_gains(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc})") from None
        entry = data.get("config", {}).get(config)
        if entry is not None:
            return GainsSource(path, hashlib.sha256(text.encode("utf-8")).hexdigest()), entry
    return None


def gains_source(host: str, config: str) -> GainsSource | None:
    """The gains file a run of ``config`` on ``host`` reads, or None when neither has it."""
    found = _lookup(host, config)
    return None if found is None else found[0]


def gains_file(host: str, config: str | None = None) -> Path:
    """The gains file read for ``host`` (and ``config``): the user's calibration first.

    With ``config``: the first of :func:`user_gains_file`, :func:`shipped_gains_file`
    holding that entry; without it (or when neither does), the user's file if it
    exists, else the shipped one.
    """
    found = _lookup(host, config) if config is not None else None
    if found is not None:
        return found[0].path
    user = user_gains_file(host)
    return user if user.is_file() else shipped_gains_file(host)


def cached_entry(host: str, config: str) -> dict[str, Any] | None:
    """One configuration's entry (gains, inputs, modes) of the host's gains, or None.

    Looked up in the user's gains file, then the shipped one (:func:`gains_file`).
    A run's lateral-law factory asks for it three times (the condition check, the
    gains, Table I): the file is read each time, parsed once per content.
    """
    import copy

    found = _lookup(host, config)
    return None if found is None else copy.deepcopy(found[1])  # callers get their own


@functools.lru_cache(maxsize=8)
def _parsed_gains(text: str) -> dict[str, Any]:
    import tomllib

    return tomllib.loads(text)


def load_cached(host: str, config: str) -> LateralGains | None:
    """Cached gains of one host and configuration, or None."""
    entry = cached_entry(host, config)
    if entry is None:
        return None
    return LateralGains.from_mapping(entry.get("gains", {}),
                                     f"{gains_file(host, config)}: config.{config}.gains")


#: How far a run's condition may be from the one its cached gains were calibrated at:
#: airspeed (relative), flight-path angle (deg) and altitude (ft). The altitude band is
#: the one an ILS approach itself flies through with the same gains (from 2,500 ft to
#: the ground about the 1,500 ft calibration: 4.5 % in density at equal airspeed).
#: Flaps, gear, host step, sensor lags and the aileron lag must be the same.
CACHE_MATCH = {"vt_rel": 0.02, "gamma_deg": 0.5, "h_ft": 1500.0}


def cache_mismatch(host: str, config: str, condition: Any, dt_s: float, sensors: SensorSpec,
                   aileron_lag: bool) -> str | None:
    """Why the cached gains of ``config`` do not fit this run, or None when they do.

    The gains were designed and flight-verified on the host at one condition,
    host step and sensor set (the entry's ``inputs``); elsewhere the host's
    lateral dynamics differ and the gains would not give the target's modes.

    Parameters
    ----------
    host, config : str
        Gains-cache key (models/gains/<host>.toml ``[config.<config>]``).
    condition : FlightCondition
        The run's trim condition.
    dt_s : float
        The run's host step, s.
    sensors : SensorSpec
        The run's sensor lags (noise does not enter the design).
    aileron_lag : bool
        Whether the run has CAL's aileron lag.

    Returns
    -------
    str or None
        A short reason naming the first mismatch ("no cache entry" included).
    """
    from vsim.flight import FlightCondition

    path = gains_file(host, config)
    entry = cached_entry(host, config)
    if not entry or "gains" not in entry:
        return f"no entry for {config} in {path.name}"
    inp = entry.get("inputs", {})
    try:
        cached = FlightCondition(**inp.get("condition", {}))
    except (TypeError, VsimError):
        return f"{path.name} [config.{config}.inputs.condition] is not a flight condition"
    if abs(condition.vt_fps - cached.vt_fps) > CACHE_MATCH["vt_rel"] * cached.vt_fps:
        return f"calibrated at vt {cached.vt_fps:g} ft/s, run at {condition.vt_fps:g}"
    if abs(condition.gamma_deg - cached.gamma_deg) > CACHE_MATCH["gamma_deg"]:
        return f"calibrated at gamma {cached.gamma_deg:g} deg, run at {condition.gamma_deg:g}"
    if abs(condition.h_ft - cached.h_ft) > CACHE_MATCH["h_ft"]:
        return f"calibrated at {cached.h_ft:g} ft, run at {condition.h_ft:g}"
    if condition.flaps != cached.flaps or bool(condition.gear_down) != bool(cached.gear_down):
        return (f"calibrated with flaps {cached.flaps}, gear {'down' if cached.gear_down else 'up'}"
                f"; run with flaps {condition.flaps}, gear "
                f"{'down' if condition.gear_down else 'up'}")
    checks = (("dt_s", dt_s, "host step"), ("sensor_vane_tau_s", sensors.vane_tau_s, "vane lag"),
              ("sensor_gyro_tau_s", sensors.gyro_tau_s, "gyro lag"))
    for key, value, what in checks:
        if key in inp and abs(float(inp[key]) - float(value)) > 1e-9:
            return f"calibrated with {what} {float(inp[key]):g} s, run with {float(value):g}"
    if "aileron_lag" in inp and bool(inp["aileron_lag"]) != bool(aileron_lag):
        return f"calibrated with the aileron lag {'in' if inp['aileron_lag'] else 'out'}"
    return None


#: cache keys (``target`` / ``identified``) -> report Table I parameter names
_TABLE_I_KEYS = {"zeta_d": "zeta_d", "period_d_s": "period_d_s", "tau_r_s": "tau_r_s",
                 "spiral_t2_s": "t2_spiral_s", "phi_beta_ratio": "phi_beta_ratio",
                 "phi_beta_phase_deg": "phi_beta_phase_deg", "pb2u_max": "pb2u_max"}


def cached_table_i(host: str, config: str) -> dict[str, Any] | None:
    """The Table I comparison of a cached calibration, for a run flown with its gains.

    ``vsim calibrate`` stores, beside the gains, the target model's modal
    values and those identified from the host's calibration manoeuvres
    (models/gains/<host>.toml). A run flown with those gains reports them as
    seed 001 Table I does: calculated (the configuration's model), matched
    (vsim's host), and CAL's in flight for the nearest tau_R.

    Returns
    -------
    dict or None
        ``{"config", "tau_r_target_s", "calculated", "vsim", "source"}`` in the
        report's parameter names (:func:`vsim.report.table_i_rows`), or None
        when the entry has no identified values or ``config`` is no Table III letter.
    """
    from vsim.c5a import lat_config

    path = gains_file(host, config)
    entry = cached_entry(host, config)
    try:
        tau_r = lat_config(config).tau_r_s
    except VsimError:  # a target with no Table III row (a Ryan 92 case)
        return None
    if not entry or "identified" not in entry or "target" not in entry or tau_r is None:
        return None

    def renamed(values: dict[str, Any]) -> dict[str, float]:
        return {_TABLE_I_KEYS[k]: float(v) for k, v in values.items() if k in _TABLE_I_KEYS}

    return {
        "config": config,
        "tau_r_target_s": float(tau_r),
        "calculated": renamed(entry["target"]),
        "vsim": renamed(entry["identified"]),
        "source": f"{path.parent.name}/{path.name} [config.{config}], calibrated "
                  f"{entry.get('date', '?')}",
    }


def save_cached(cal: Calibration, inputs: dict[str, Any], path: str | Path | None = None
                ) -> Path:
    """Write (or replace) one configuration's entry in a gains file; return the file.

    Parameters
    ----------
    cal : Calibration
    inputs : dict
        What the calibration was made at (the entry's ``inputs``).
    path : path, optional
        The file to write (``vsim calibrate --gains-out``). Default the user's
        :func:`user_gains_file`, which runs read before the shipped
        ``models/gains`` file: shipped data is never rewritten at run time.
        Written whole (a temporary file renamed over it): never half a file.
    """
    import datetime
    import tomllib

    path = user_gains_file(cal.host) if path is None else Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data: dict[str, Any] = {}
    if path.is_file():
        with open(path, "rb") as f:
            data = tomllib.load(f)
    configs = data.get("config", {})
    configs[cal.config] = {
        "date": datetime.date.today().isoformat(),
        "passed": bool(cal.passed),
        "iterations": int(cal.iterations),
        "gains": cal.gains.as_dict(),
        "inputs": inputs,
        "target": {k: float(cal.target[k]) for k in BAR},
        "identified": {k: float(cal.identified[k]) for k in BAR},
    }
    header = (
        f"# Lateral response-feedback gains for host {cal.host!r}, per Table III configuration.\n"
        "# Written by vsim.calibration (vsim calibrate); gains in the units of vsim/feedback.py\n"
        "# (ga, gr host surface rad per model surface rad; k*_beta rad/rad; k*_p, k*_r s).\n"
        "# 'target' is the C-5A model (vsim.lateral), 'identified' from the simulated calibration\n"
        "# manoeuvres on the host. Regenerate: vsim calibrate --aircraft <host> --lat <config>\n"
    )
    from vsim.runfolder import write_bytes_whole

    text = header + _dump_toml({"config": dict(sorted(configs.items()))})
    return write_bytes_whole(path, text.encode("utf-8"))


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key: str) -> str:
    """A bare key where TOML allows one, else a quoted one (a derived configuration's
    name, ``T@tau_r_s=0.8``, has characters a bare key may not)."""
    return key if _BARE_KEY.fullmatch(key) else _toml_value(key)


def _dump_toml(data: dict[str, Any], prefix: str = "") -> str:
    lines: list[str] = []
    tables = []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        else:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v in tables:
        name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
        body = _dump_toml(v, name)
        if any(not isinstance(x, dict) for x in v.values()):
            out += f"\n[{name}]\n"
        out += body
    return out


# --------------------------------------------------------------------------- runner glue
def fly_runner(scenario: Any, host: Any = None) -> tuple[FlyFn, Any]:
    """A flyer that runs each manoeuvre through :func:`vsim.runner.run`.

    The longitudinal VSS holds the C-5A pitch attitude during the lateral
    manoeuvres, as on CAL's calibration flights. The host is trimmed once
    (:func:`vsim.runner.prepare`) and reset before every manoeuvre.

    Returns
    -------
    (fly, setup)
    """
    from dataclasses import replace as dc_replace

    from vsim import runner
    from vsim.feedback import ResponseFeedback, host_surface_limits

    model = target_model(scenario.lat.config)
    spec = SensorSpec() if scenario.lat.sensor_noise else SensorSpec().quiet()
    placeholder = _PlaceholderLaw()
    setup = runner.prepare(scenario, host=host, lateral=placeholder)
    a_lim, r_lim = host_surface_limits(setup.host)

    def fly(man: Manoeuvre, gains: LateralGains) -> Any:
        law = ResponseFeedback(
            gains,
            model.aileron_max_rad,
            model.rudder_max_rad,
            setup.dt_s,
            aileron_trim_rad=setup.trim.aileron_rad,
            rudder_trim_rad=setup.trim.rudder_rad,
            aileron_limit_rad=a_lim,
            rudder_limit_rad=r_lim,
            sensors=spec,
            seed=scenario.seed,
            aileron_lag=scenario.lat.aileron_lag,
        )
        sc = dc_replace(
            scenario,
            duration_s=man.duration_s,
            input_kind="none",
            inputs={"wheel_deg": man.wheel_deg, "pedal_in": man.pedal_in},
            input_specs={"manoeuvre": man.name},
        )
        setup.host.reset()
        st = dc_replace(setup, lateral=law, pilot=runner.ScriptedPilot(sc, setup.trim.throttle))
        th = runner.run(sc, setup=st)
        if not th.complete:
            raise VsimError(
                f"calibration manoeuvre {man.name} failed on {scenario.aircraft}: {th.failure}"
            )
        th.meta["manoeuvre"] = man.name
        return th

    return fly, setup


class _PlaceholderLaw:
    """Holds the lateral slot while :func:`vsim.runner.prepare` trims (never stepped)."""

    signals: dict[str, float] = {}

    def step(self, meas: Any, inc: Any, t_s: float) -> tuple[float, float]:  # pragma: no cover
        raise VsimError("placeholder lateral law stepped")


def table_i_comparison(
    config: str, target: dict[str, float], identified: dict[str, float]
) -> dict[str, Any]:
    """Table I's three columns for one configuration: calculated, matched by vsim, by CAL in flight.

    CAL's columns are per tau_R (1.4, 1.0, 0.6 s); the configuration's
    tau_R picks one. From models/c5a/lateral.toml (seed 001 Table I).
    """
    from vsim.c5a import lat_config, table_i

    t1 = table_i()
    calc = t1["calculated"]
    tau = lat_config(config).tau_r_s
    cal_col = None
    for col in t1["matched"]:
        if tau is not None and abs(col["tau_r_target_s"] - tau) < 1e-6:
            cal_col = col
    rows = {}
    for key, tkey in (
        ("zeta_d", "zeta_d"),
        ("period_d_s", "period_d_s"),
        ("tau_r_s", "tau_r_s"),
        ("spiral_t2_s", "t_double_spiral_s"),
        ("phi_beta_ratio", "phi_beta_ratio"),
        ("phi_beta_phase_deg", "phi_beta_phase_deg"),
    ):
        rows[key] = {
            "calculated_table_i": calc.get(tkey),
            "target_vsim_model": target[key],
            "matched_by_vsim": identified[key],
            "matched_by_cal_in_flight": None if cal_col is None else cal_col.get(tkey),
        }
    return {
        "config": config,
        "cal_column_tau_r_s": None if cal_col is None else cal_col["tau_r_target_s"],
        "rows": rows,
        "note": "calculated_table_i is the as-supplied C-5A (tau_R 1.1 s); Table III "
        "configurations change tau_R and roll power and hold the Dutch roll and spiral",
    }


def run_calibration(
    scenario: Any,
    out_dir: Any = None,
    host: Any = None,
    use_cache: bool = True,
    write_cache: bool = True,
    max_iterations: int = 4,
    log: Callable[[str], None] | None = None,
    gains_out: str | Path | None = None,
) -> dict[str, Any]:
    """Calibrate the scenario's ``lat.config`` on its host; write metrics.json.

    The scenario (``scenarios/lat_calibration.toml``) gives host, condition,
    seed and the ``[lat]`` settings; the manoeuvres are
    :func:`default_manoeuvres`. ``out_dir`` (optional) receives
    ``metrics.json`` and one ``<manoeuvre>/history.npz`` per manoeuvre.
    With ``write_cache`` a passed calibration's gains go to ``gains_out``, by
    default the user's gains file (:func:`save_cached`).

    Returns
    -------
    dict
        The metrics: ``identified``, ``target``, ``bar_errors``, ``within_bar``,
        ``passed``, ``table_I``, ``part60``, ``gains``, ``predicted``, ...
    """
    import json

    from vsim.feedback import host_surface_limits

    fly, setup = fly_runner(scenario, host)
    a_lim, r_lim = host_surface_limits(setup.host)
    plant = plant_from_linearization(setup.host.linearize(), a_lim, r_lim, scenario.aircraft)
    setup.host.reset()
    model = target_model(scenario.lat.config)
    spec = SensorSpec() if scenario.lat.sensor_noise else SensorSpec().quiet()
    start = load_cached(scenario.aircraft, model.config) if use_cache else None
    cal = calibrate(plant, model, fly, spec, max_iterations=max_iterations, start=start, log=log)
    inputs = {
        "host": scenario.aircraft,
        "condition": {k: v for k, v in scenario.condition.items()},
        "aileron_limit_deg": a_lim * RAD2DEG,
        "rudder_limit_deg": r_lim * RAD2DEG,
        "model_aileron_max_deg": model.aileron_max_rad * RAD2DEG,
        "model_rudder_max_deg": model.rudder_max_rad * RAD2DEG,
        "sensor_vane_tau_s": spec.vane_tau_s,
        "sensor_gyro_tau_s": spec.gyro_tau_s,
        "sensor_noise": bool(scenario.lat.sensor_noise),
        "aileron_lag": bool(scenario.lat.aileron_lag),
        "seed": scenario.seed,
        "dt_s": setup.dt_s,
        "aim": {k: float(cal.aim[k]) for k in BAR},
    }
    metrics = calibration_metrics(cal, model)
    metrics["inputs"] = inputs
    if write_cache and cal.passed:
        metrics["gains_file"] = str(save_cached(cal, inputs, gains_out))
    if out_dir is not None:
        out = output_dir(out_dir)
        for name, th in cal.histories.items():
            th.save(out / name)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=_json_default))
    if not cal.passed and cal.limit and "servo authority" in cal.limit:
        worst = max(cal.bar_errors, key=lambda n: abs(cal.bar_errors[n]))
        raise DesignError(
            f"configuration {model.config} on host {scenario.aircraft}: {worst} identified "
            f"{cal.identified[worst]:.4g} against {cal.target[worst]:.4g} "
            f"({cal.bar_errors[worst]:+.2f} bars) after {cal.iterations} rounds: {cal.limit}"
        )
    return metrics


def calibration_metrics(cal: Calibration, model: TargetModel) -> dict[str, Any]:
    """The JSON-ready summary of a :class:`Calibration`."""
    keys = list(BAR) + ["phi_1s_deg"]
    ident = {k: float(cal.identified[k]) for k in keys if k in cal.identified}
    target = {k: float(cal.target[k]) for k in keys}
    fitted_A = cal.fitted.A if cal.fitted is not None else None
    return {
        "config": cal.config,
        "host": cal.host,
        "identified": ident,
        "target": target,
        "predicted_linear": {k: float(cal.predicted[k]) for k in keys},
        "bar": {k: {"kind": v[0], "size": v[1]} for k, v in BAR.items()},
        "bar_errors": {k: float(v) for k, v in cal.bar_errors.items()},
        "within_bar": within_bar(cal.identified, cal.target),
        "passed": bool(cal.passed),
        "iterations": cal.iterations,
        "refinement_limit": cal.limit,
        "fit_fraction": float(cal.identified.get("fit_fraction", float("nan"))),
        "gains": cal.gains.as_dict(),
        "gains_seed_units": cal.gains.seed_gearings_deg_per_deg(
            model.aileron_max_rad, model.rudder_max_rad
        ),
        # Table I is the C-5A's; other targets have no such column
        "table_I": None if cal.config.startswith(RYAN92_PREFIX)
        else table_i_comparison(cal.config, cal.target, cal.identified),
        "part60": part60_verdicts(cal.identified, cal.target, fitted_A, model.A),
    }


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


# --------------------------------------------------------------------------- lateral figure runs
def table_iii_configs() -> list[str]:
    """Table III configurations whose defining row survives (Z is lost in the OCR)."""
    from vsim.c5a import flyable_lat_config_names

    return [n for n in flyable_lat_config_names() if n != "C5A"]


def model_response(th: Any) -> dict[str, np.ndarray]:
    """The lateral model's beta, p, r, phi perturbations (deg, deg/s) beside the host.

    What CAL's digital computer did for Figures 15-19: the computed response
    to the inputs read from the flight record. The runner forms it after an
    open-loop run (:mod:`vsim.lateral_reference`, exact at the host step); here
    it is taken from the history as perturbations from the run start.
    """
    from vsim.lateral_reference import LATERAL_SIGNALS

    missing = [n for n in LATERAL_SIGNALS if f"model/{n}" not in th]
    if missing:
        why = th.meta.get("lateral_reference") or "the run has no lateral model signals"
        raise VsimError(f"no lateral model response in this history ({why})")
    return {n: np.asarray(th[f"model/{n}"]) - th[f"host/{n}"][0] for n in LATERAL_SIGNALS}


def lateral_run_metrics(th: Any, config: str, t_input_s: float | None = None) -> dict[str, Any]:
    """Host-versus-model mismatch of one lateral run, and its roll-power numbers."""
    ref = model_response(th)
    t = np.asarray(th.t_s, float)
    out: dict[str, Any] = {"config": config}
    for n, y_m in ref.items():
        y_h = np.asarray(th[f"host/{n}"]) - th[f"host/{n}"][0]
        e = y_m - y_h
        out[f"lat_{n}_error_max"] = float(np.max(np.abs(e)))
        out[f"lat_{n}_error_rms"] = float(np.sqrt(np.mean(e**2)))
        out[f"model_{n}_peak"] = float(y_m[np.argmax(np.abs(y_m))])
        out[f"host_{n}_peak"] = float(y_h[np.argmax(np.abs(y_h))])
    if t_input_s is not None:
        p_h = (np.asarray(th["host/p_deg_s"]) - th["host/p_deg_s"][0]) * DEG2RAD
        win = float(t[-1] - t_input_s)
        out["host_pb2u_max"] = roll_power(t, p_h, t_input_s, window_s=win)
        out["model_pb2u_max"] = roll_power(t, ref["p_deg_s"] * DEG2RAD, t_input_s, window_s=win)
        out["host_phi_1s_deg"] = float(
            np.interp(t_input_s + 1.0, t, th["host/phi_deg"] - th["host/phi_deg"][0])
        )
        out["model_phi_1s_deg"] = float(np.interp(t_input_s + 1.0, t, ref["phi_deg"]))
    return out


def run_lateral_scenario(
    scenario: Any, out_dir: Any = None, host: Any = None
) -> tuple[Any, dict[str, Any]]:
    """Run a ``lat_*`` scenario with the response-feedback law and compare with the model.

    Adds ``lat_model/<x>`` and ``lat_error/<x>`` signals (model minus host
    perturbation) to the history, writes ``history.npz`` and ``metrics.json``
    to ``out_dir`` when given.
    """
    import json

    from vsim import runner
    from vsim.feedback import feedback_law_factory

    setup = runner.prepare(scenario, host=host, lateral=_PlaceholderLaw())
    setup.host.reset()
    law = feedback_law_factory(scenario, setup.host, setup.trim, setup.dt_s)
    setup.host.reset()
    from dataclasses import replace as dc_replace

    th = runner.run(scenario, setup=dc_replace(setup, lateral=law))
    if not th.complete:
        raise VsimError(f"{scenario.path}: run incomplete: {th.failure}")
    wheel = np.asarray(th["pilot/wheel_deg"])
    moving = np.flatnonzero(np.abs(wheel) > 1e-9)
    t_in = float(th.t_s[moving[0]]) if moving.size else None
    metrics = lateral_run_metrics(th, scenario.lat.config, t_in)
    metrics["gains"] = law.gains.as_dict()
    for n, y in model_response(th).items():
        th.signals[f"lat_model/{n}"] = y
        th.signals[f"lat_error/{n}"] = y - (np.asarray(th[f"host/{n}"]) - th[f"host/{n}"][0])
    if out_dir is not None:
        out = output_dir(out_dir)
        th.save(out)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=_json_default))
    return th, metrics
