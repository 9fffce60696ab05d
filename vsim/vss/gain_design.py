"""The lateral response-feedback gains designed on a linear plant (seed 001, Section 3).

The design library of the calibration (:mod:`vsim.analysis.calibration` flies and
identifies): the host's lateral plant from its linearization, the C-5A target, the
closed loop with servos and sensors, the modal characteristics and the bar, and
:func:`design_gains`, nonlinear least squares over the nine gains of
:mod:`vsim.vss.feedback` so the closed loop's modes equal the target's, each residual
scaled by its bar. Gains are bounded by servo authority (:func:`gain_bounds`); a
configuration that cannot be matched inside them raises
:class:`~vsim.core.errors.DesignError` naming the saturated gain or surface.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm

from vsim.core.errors import ConfigError, DesignError, VsimError
from vsim.core.identify import (
    C5A_SPAN_FT,
    C5A_V0_FPS,
    FAST_RAD_S,
    classify_modes,
    roll_power,
)
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.vss.feedback import GAIN_NAMES, SEED_GAIN_NAMES, LateralGains
from vsim.vss.sensors import SensorSpec, sensor_lags_s

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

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

    ``sys`` is :meth:`vsim.host.jsbsim_host.Host.linearize` (or the linear stand-in's):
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


def target_model(
    config: str | ct.StateSpace,
    aileron_max_rad: float | None = None,
    rudder_max_rad: float | None = None,
    target: str | None = None,
) -> TargetModel:
    """The lateral model the feedback must make the host fly like.

    Parameters
    ----------
    config : str or ct.StateSpace
        A lateral row's key (vsim.targets.registry: a Table III letter ``"T"``, the
        Ryan's ``"ryan92_IV"``, a target file's name), with its full-wheel and
        full-pedal surfaces from the target file; or any StateSpace with inputs
        ``delta_a_rad, delta_r_rad`` and beta, p, r, phi among its outputs or
        states (then named by ``sys.name``; its cache key).
    aileron_max_rad, rudder_max_rad : float, optional
        Model surfaces for full wheel / full pedal, rad; default the model's own.
    target : str, optional
        The target's name or file, when the key alone may not find it.
    """
    if not isinstance(config, str):  # a system (python-control's or vsim's StateSpace)
        sys, name = config, str(config.name)
        da_max, dr_max = model_surface_limits()
    else:
        from vsim.targets.registry import lat_model_for_key

        m = lat_model_for_key(str(config), target)
        sys, name, da_max, dr_max = m.matrices, m.key, m.delta_a_max_rad, m.delta_r_max_rad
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
    from vsim.targets import lateral

    da = getattr(lateral, "delta_a_max_rad", None)
    if callable(da):
        da = da()
    dr = getattr(lateral, "delta_r_max_rad", None)
    if callable(dr):
        dr = dr()
    if da is None:
        raise ConfigError("vsim.targets.lateral defines no delta_a_max_rad "
                          "(model aileron for full wheel)")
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
    from vsim.targets.aileron_lag import AileronLag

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
    fast_rad_s: float | None = None,
) -> dict[str, float]:
    """Modal parameters and step-response numbers of a lateral system.

    ``fast_rad_s``: roots at least this fast are servos, not modes
    (:func:`vsim.core.identify.classify_modes`).

    Keys: those of :meth:`vsim.core.identify.LateralModes.as_dict` plus
    ``pb2u_max`` (C-5A span and V0), ``phi_1s_deg`` (bank 1 s after the
    full-wheel step) and ``r_peak_rudder_deg_s`` (first yaw-rate peak for a
    fifth-pedal step; the rudder-gearing match).
    """
    out = classify_modes(A, B, C, fast_rad_s=fast_rad_s, lateral_states=lateral_states).as_dict()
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
    # the model has no servos: with its lateral states named, every root of theirs is a
    # mode, however fast (the Navion rolls at 8.4 rad/s, past the servo cut-off)
    fast_rad_s = np.inf if model.lateral_states is not None else None
    return characteristics(model.A, model.B, model.C, steps, model.lateral_states,
                           fast_rad_s=fast_rad_s)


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

    # a target rolling faster than the servo cut-off (the Navion: 8.4 rad/s) moves it
    fast_rad_s = max(FAST_RAD_S, 1.5 / target["tau_r_s"])

    def evaluate(k: np.ndarray) -> dict[str, float] | None:
        return _evaluate(plant, sensors, steps, k, fast_rad_s)

    beta_ref = np.asarray(aim["_beta_aileron"])
    # weak: the modes are the bar; a 25 % rms sideslip mismatch costs one bar unit
    beta_scale = 0.25 * max(float(np.max(np.abs(beta_ref))), 1e-4)

    def residual(k: np.ndarray) -> np.ndarray:
        return _residual(plant, evaluate(k), k, aim, beta_ref, beta_scale, span)

    guesses = [_initial_guess(plant, model, lo, hi)] if start is None else [start.as_array()]
    if start is None:
        rng = np.random.default_rng(5)
        guesses += [
            np.clip(guesses[0] + 0.1 * span * rng.standard_normal(span.size), lo, hi)
            for _ in range(1)
        ]
    k = _best_fit(residual, guesses, lo, hi, len(keys))
    ch = evaluate(k)
    gains = LateralGains.from_array(k)
    if ch is None:
        raise DesignError(
            f"configuration {model.config}: no stable gain set found on host {plant.name}"
        )
    errs = {n: bar_error(n, ch[n], aim[n]) for n in _MATCH_KEYS}
    worst = max(errs, key=lambda n: abs(errs[n]))
    _check_authority(plant, model, gains, sensors, steps, ch, errs[worst], worst, tolerance)
    if abs(errs[worst]) > tolerance:
        _raise_mismatch(plant, model, k, lo, hi, errs[worst], worst)
    return Design(gains, ch, aim, errs)


def _evaluate(plant: LateralPlant, sensors: SensorSpec, steps: StepInputs,
              k: np.ndarray, fast_rad_s: float = FAST_RAD_S) -> dict[str, float] | None:
    """The closed loop's characteristics with gains ``k`` (None: unstable or unmeasurable)."""
    A, B, C = closed_loop(plant, LateralGains.from_array(k), sensors)
    if np.max(np.linalg.eigvals(A).real) > 1.0:
        return None
    mask = None
    if plant.lateral_states is not None:
        mask = np.zeros(A.shape[0], bool)
        mask[: plant.A.shape[0]] = plant.lateral_states
    cmd = closed_loop_commands(plant, LateralGains.from_array(k), sensors)
    try:
        return characteristics(A, B, C, steps, mask, cmd, fast_rad_s)
    except VsimError:
        return None


def _residual(plant: LateralPlant, ch: dict[str, float] | None, k: np.ndarray,
              aim: dict[str, float], beta_ref: np.ndarray, beta_scale: float,
              span: np.ndarray) -> np.ndarray:
    """The least-squares residual of gains ``k`` with characteristics ``ch``, bar units.

    One term per matched characteristic, the rudder-step yaw rate peak, the sideslip
    history's rms, the two surfaces' overshoot past the allowance, and a whisper of
    each gain's size; 50 everywhere for an unstable loop.
    """
    n_res = len(_MATCH_KEYS) + 4 + len(GAIN_NAMES)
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


def _best_fit(residual: Callable[[np.ndarray], np.ndarray], guesses: list[np.ndarray],
              lo: np.ndarray, hi: np.ndarray, n_keys: int) -> np.ndarray:
    """The gains of the lowest-cost fit from the guesses, stopping at a near-exact one."""
    from scipy.optimize import least_squares  # 0.3-0.7 s to import: only when designing

    span = hi - lo
    best = None
    for g in guesses:
        g = np.clip(g, lo + 1e-9 * span, hi - 1e-9 * span)
        sol = least_squares(
            residual, g, bounds=(lo, hi), x_scale=span, diff_step=1e-6, max_nfev=120
        )
        if best is None or sol.cost < best.cost:
            best = sol
        if np.max(np.abs(sol.fun[:n_keys])) < 0.05:
            break
    return best.x


def _check_authority(plant: LateralPlant, model: TargetModel, gains: LateralGains,
                     sensors: SensorSpec, steps: StepInputs, ch: dict[str, float],
                     worst_err: float, worst: str, tolerance: float) -> None:
    """Raise DesignError when the full-wheel roll saturates a surface, naming the gains.

    Saturation past the allowance always fails; near it, only when the worst
    characteristic (``worst``, ``worst_err`` bars) also misses by more than ``tolerance``.
    """
    for surf, lim in (("aileron", plant.aileron_limit_rad), ("rudder", plant.rudder_limit_rad)):
        peak = ch[f"{surf}_peak_rad"]
        if peak > lim * SATURATION_ALLOWANCE or (
            abs(worst_err) > tolerance and peak > lim * (SATURATION_ALLOWANCE - 0.03)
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
                f"{worst_err:+.2f} bars; the full-wheel roll needs {peak * RAD2DEG:.1f} deg of "
                f"{surf} against the host's {lim * RAD2DEG:.1f} deg: {surf} saturated by "
                f"gain {which} (servo authority)"
            )


def _raise_mismatch(plant: LateralPlant, model: TargetModel, k: np.ndarray, lo: np.ndarray,
                    hi: np.ndarray, worst_err: float, worst: str) -> None:
    """Raise DesignError for a mismatch over the tolerance, naming any gain at its bound."""
    span = hi - lo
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
            f"{worst_err:+.2f} bars with gain saturated: {which} (servo authority)"
        )
    raise DesignError(
        f"configuration {model.config} on host {plant.name}: {worst} misses the target by "
        f"{worst_err:+.2f} bars; no gain is at its authority bound"
    )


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


