"""Gain design ("calibration") of the lateral response-feedback system.

CAL's procedure (seed 001, Section 3): consult calibration grids for the gains
that give the C-5A's lumped constants, check them in flight, refine, fly
again until the match is good enough. vsim does the same in three steps:

1. **Design** on the host's linearization with servos and sensors
   (:func:`design_gains`): nonlinear least squares over the nine gains of
   :mod:`vsim.vss.feedback` so the closed loop's Dutch roll (zeta, damped
   frequency), roll-mode tau_R, spiral root, Dutch roll |phi/beta| and phase,
   (pb/2u)_max of the lagged full-wheel step, the first yaw-rate peak of a
   rudder step and (weakly) the full-wheel sideslip history equal those of
   the C-5A model. Each residual is scaled by its bar, so 1.0 means "at the
   bar". Gains are bounded by servo authority (:func:`gain_bounds`); a
   configuration that cannot be matched inside them raises
   :class:`~vsim.core.errors.DesignError` naming the saturated gain or surface.
2. **Verify** by flying the calibration manoeuvres (aileron pulse, aileron
   doublet, rudder doublet, full-wheel step) on the host with the law in the
   loop and identifying the modal parameters from the records
   (:mod:`vsim.core.identify`).
3. **Refine**: shift the design aims by the identified-minus-target error
   and redesign, until every identified value is inside the bar
   (:func:`calibrate`). The result is cached per host and configuration in
   the user's ``<cache>/gains/<host>.toml`` (:func:`save_cached`); runs read
   it before the shipped ``models/gains/<host>.toml`` (:func:`load_cached`).

The bar (tracker issue 5): zeta_d +/-0.01, Dutch roll period 3 %, tau_R 5 %,
spiral time to double 15 %, |phi/beta| 5 %, phase 5 deg, (pb/2u)_max 5 %.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.linalg import expm

from vsim.core.errors import ConfigError, DesignError, VsimError
from vsim.core.identify import C5A_SPAN_FT, C5A_V0_FPS, roll_power
from vsim.core.paths import output_dir
from vsim.core.run_meta import RunMeta
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.vss.feedback import GAIN_NAMES, SEED_GAIN_NAMES, LateralGains
from vsim.vss.gain_design import (
    BAR,
    Design,
    LateralPlant,
    TargetModel,
    bar_error,
    design_gains,
    plant_from_linearization,
    target_characteristics,
    target_model,
    within_bar,
)
from vsim.vss.gains import dump_toml, load_cached, user_gains_file
from vsim.vss.sensors import SensorSpec


# --------------------------------------------------------------------------- manoeuvres
@dataclass(frozen=True)
class Manoeuvre:
    """One calibration manoeuvre: wheel and pedal inputs over a record length.

    Attributes
    ----------
    name : str
        ``aileron_pulse``, ``aileron_doublet``, ``rudder_doublet``, ``full_wheel_step`` ...
    wheel_deg, pedal_in : vsim.sim.inputs.Signal
        Inceptor histories (right positive).
    duration_s : float
        Record length, s.
    use_for : str
        ``modes`` (fed to the refinement's model fit), ``roll_power`` (full-wheel
        step) or ``amplitude`` (flown once on the final gains, identified by size).
    t_input_s : float
        Start of the input, s.
    size : str
        Input size, one of :data:`SIZES`: the amplitude check identifies the
        modes from each size's records apart.
    """

    name: str
    wheel_deg: Any
    pedal_in: Any
    duration_s: float
    use_for: str = "modes"
    t_input_s: float = 1.0
    size: str = "quarter"


def default_manoeuvres() -> list[Manoeuvre]:
    """CAL-style calibration set (seed 001 Figures 15-20): small inputs for the modes.

    Aileron pulse (quarter wheel for 2 s), aileron doublet (quarter wheel,
    1.5 s each way) and rudder doublet (1 in, 2 s each way: half the Dutch
    roll period, to excite it) each followed by 25 s of free response, and a
    full-wheel step held 4 s for (pb/2u)_max and the bank reached in 1 s.
    """
    from vsim.sim.inputs import Constant, Doublet, Pulse, Step

    zero = Constant(0.0)
    return [
        Manoeuvre("aileron_pulse", Pulse(15.0, 1.0, 2.0), zero, 26.0),
        Manoeuvre("aileron_doublet", Doublet(15.0, 1.0, 1.5, 0.2), zero, 26.0),
        Manoeuvre("rudder_doublet", zero, Doublet(1.0, 1.0, 2.0, 0.2), 28.0),
        Manoeuvre("full_wheel_step", Step(60.0, 1.0), zero, 5.0, use_for="roll_power",
                  size="full"),
    ]


#: Input sizes of the amplitude check (:func:`amplitude_manoeuvres`), smallest first
SIZES = ("small", "quarter", "full")
#: The mode parameters whose spread over the sizes is reported (:func:`mode_spread`)
SPREAD_KEYS = ("spiral_t2_s", "tau_r_s", "omega_n_d_rad_s", "omega_d_rad_s", "zeta_d",
               "period_d_s", "phi_beta_ratio", "phi_beta_phase_deg")


def amplitude_manoeuvres(sizes: Sequence[str] = SIZES) -> list[Manoeuvre]:
    """The mode manoeuvres of each input size besides the quarter set (``use_for = amplitude``).

    ``quarter`` is :func:`default_manoeuvres`' set (quarter wheel, 15 deg; 1 in of
    pedal, 0.29 of its 3.5 in), whose records the refinement already has.
    ``small`` is a third of it (5 deg of wheel, Figs. 15-17's small pulse; 0.3 in).
    ``full`` is full wheel (60 deg) and full pedal (3.5 in) as doublets, 1 s and
    2 s each way: a full-wheel pulse banks past the safety pilot's 45 deg within
    the record (the full-wheel step's bank passes 45 deg 2.8 s after the input),
    a doublet returns the wings near level. Each record is 26-28 s, as the
    quarter set's.
    """
    from vsim.sim.inputs import Constant, Doublet, Pulse

    zero = Constant(0.0)
    sets = {
        "small": [
            Manoeuvre("aileron_pulse_small", Pulse(5.0, 1.0, 2.0), zero, 26.0,
                      use_for="amplitude", size="small"),
            Manoeuvre("aileron_doublet_small", Doublet(5.0, 1.0, 1.5, 0.2), zero, 26.0,
                      use_for="amplitude", size="small"),
            Manoeuvre("rudder_doublet_small", zero, Doublet(0.3, 1.0, 2.0, 0.2), 28.0,
                      use_for="amplitude", size="small"),
        ],
        "quarter": [],
        "full": [
            Manoeuvre("aileron_doublet_full", Doublet(60.0, 1.0, 1.0, 0.2), zero, 26.0,
                      use_for="amplitude", size="full"),
            Manoeuvre("rudder_doublet_full", zero, Doublet(3.5, 1.0, 2.0, 0.2), 28.0,
                      use_for="amplitude", size="full"),
        ],
    }
    bad = [z for z in sizes if z not in sets]
    if bad:
        raise ConfigError(f"calibration sizes {', '.join(bad)}: allowed {', '.join(SIZES)}")
    return [m for z in SIZES if z in sizes for m in sets[z]]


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
    from vsim.core.history import HistoryBuffer

    def fly(man: Manoeuvre, gains: LateralGains) -> Any:
        trim = host.trim_result
        host.reset()
        law = make_law(gains)
        law.reset()
        from vsim.core.flight import MEASUREMENTS

        # HostSlot.read: the measurements in MEASUREMENTS order
        idx = {n: MEASUREMENTS.index(n) for n in ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad")}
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
        return buf.finish(RunMeta(manoeuvre=man.name, dt_s=host.dt_s))

    return fly


def record_of(th: Any, name: str = "") -> Any:
    """An identification :class:`~vsim.core.identify.Record` from a calibration TimeHistory."""
    from vsim.core.identify import Record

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
        :class:`~vsim.core.identify.FittedModel`.
    """
    from vsim.core.identify import fit_lateral_model, modal_characteristics

    recs = [record_of(histories[m.name], m.name) for m in manoeuvres if m.use_for == "modes"]
    if not recs:
        raise VsimError(
            "calibration: no manoeuvre with use_for = 'modes' to identify the modes from"
        )
    fitted = fit_lateral_model(recs)
    out = modal_characteristics(fitted)
    out["omega_d_rad_s"] = 2.0 * math.pi / out["period_d_s"]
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


def identify_sizes(
    histories: dict[str, Any], manoeuvres: Sequence[Manoeuvre], target: dict[str, float]
) -> dict[str, Any]:
    """The modes identified from each input size's records apart, and their spread.

    ``manoeuvres`` are the quarter set (``use_for = modes``) and
    :func:`amplitude_manoeuvres`; each size's mode records (aileron and rudder)
    are fitted together (:func:`vsim.core.identify.fit_lateral_model`).

    Returns
    -------
    dict
        ``sizes``: per size its ``manoeuvres``, ``identified`` (:data:`SPREAD_KEYS`,
        ``fit_fraction``), ``bar_errors`` and ``within_bar`` (the Table I-style bars
        of :data:`~vsim.vss.gain_design.BAR` but roll power, which only the
        full-wheel step gives); ``spread``: per :data:`SPREAD_KEYS` parameter its
        ``min``, ``max`` and ``target``; ``failures``: one line per size and
        parameter outside its bar; ``passed``.
    """
    from vsim.core.identify import fit_lateral_model, modal_characteristics

    sizes: dict[str, Any] = {}
    failures = []
    for size in SIZES:
        mans = [m for m in manoeuvres if m.size == size and m.use_for in ("modes", "amplitude")]
        if not mans:
            continue
        fitted = fit_lateral_model([record_of(histories[m.name], m.name) for m in mans])
        ident = modal_characteristics(fitted)
        ident["omega_d_rad_s"] = 2.0 * math.pi / ident["period_d_s"]
        errs = {k: bar_error(k, ident[k], target[k]) for k in BAR if k != "pb2u_max"}
        bad = [k for k, v in errs.items() if abs(v) > 1.0]
        failures += [f"{size}: {k} {ident[k]:.4g} against {target[k]:.4g} ({errs[k]:+.2f} bars)"
                     for k in bad]
        sizes[size] = {
            "manoeuvres": [m.name for m in mans],
            "identified": {k: float(ident[k]) for k in SPREAD_KEYS},
            "fit_fraction": float(fitted.fit_fraction),
            "bar_errors": {k: float(v) for k, v in errs.items()},
            "within_bar": not bad,
        }
    tgt = dict(target)
    tgt["omega_d_rad_s"] = 2.0 * math.pi / target["period_d_s"]
    spread = {
        k: {
            "min": min(z["identified"][k] for z in sizes.values()),
            "max": max(z["identified"][k] for z in sizes.values()),
            "target": float(tgt[k]) if k in tgt else None,
        }
        for k in SPREAD_KEYS
    }
    return {"sizes": sizes, "spread": spread, "failures": failures, "passed": not failures}


def spread_lines(amplitude: dict[str, Any]) -> list[str]:
    """The amplitude check for a terminal: one line per parameter, then the failures."""
    names = ", ".join(amplitude["sizes"])
    out = [f"  modes across input sizes ({names}): min - max (target)"]
    for k, v in amplitude["spread"].items():
        tgt = "" if v["target"] is None else f" ({v['target']:.4g})"
        out.append(f"    {k:20s} {v['min']:.4g} - {v['max']:.4g}{tgt}")
    out += [f"    outside the bar: {f}" for f in amplitude["failures"]]
    return out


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
    start_aim: dict[str, float] | None = None,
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
    start_aim : dict, optional
        The first round's aims (characteristic -> value) instead of the target's:
        the refined aims a cached calibration's gains were designed for
        (:func:`cached_aim`), so that its first round designs those gains again.
    """
    sensors = sensors or SensorSpec()
    mans = list(manoeuvres or default_manoeuvres())
    target = target_characteristics(model)
    aim = dict(target)
    aim.update({k: float(v) for k, v in (start_aim or {}).items() if k in BAR})
    best: Calibration | None = None
    gains = start
    limit: str | None = None
    for it in range(1, max_iterations + 1):
        design, aim, note = _design_round(plant, model, sensors, aim, gains, best, it, log)
        if note is not None:
            limit = note
        if design is None:
            break
        gains = design.gains
        cal = _flown_round(plant, model, target, fly, sensors, mans, design, aim, it, log)
        worst = max(abs(v) for v in cal.bar_errors.values())
        if best is None or worst < max(abs(v) for v in best.bar_errors.values()):
            best = cal
        if worst <= margin:
            break
        aim = _refined_aim(aim, cal.identified, target)
    assert best is not None
    best.iterations = it
    best.limit = limit
    if not best.passed:
        sat = saturation_report(best)
        if sat:
            best.limit = sat
    return best


def _design_round(plant: LateralPlant, model: TargetModel, sensors: SensorSpec,
                  aim: dict[str, float], gains: LateralGains | None,
                  best: Calibration | None, it: int, log: Callable[[str], None] | None
                  ) -> tuple[Design | None, dict[str, float], str | None]:
    """One round's design: (design, or None to stop refining; the aim; a limit note or None).

    A refined aim out of reach after a flown round is retried with that round's
    roll-power aim; the first round's DesignError propagates.
    """
    try:
        return design_gains(plant, model, sensors, aim=aim, start=gains), aim, None
    except DesignError as exc:
        if best is None:
            raise
        # the refined aim is out of reach (usually roll power at the aileron stop):
        # keep refining the rest with the roll-power aim of the last flown design
        try:
            aim = dict(aim, pb2u_max=best.aim["pb2u_max"])
            design = design_gains(plant, model, sensors, aim=aim, start=gains)
            return design, aim, f"roll-power refinement held: {exc}"
        except DesignError as exc2:
            if log:
                log(f"  round {it}: refinement stopped: {exc2}")
            return None, aim, str(exc2)


def _flown_round(plant: LateralPlant, model: TargetModel, target: dict[str, float], fly: FlyFn,
                 sensors: SensorSpec, mans: Sequence[Manoeuvre], design: Design,
                 aim: dict[str, float], it: int, log: Callable[[str], None] | None
                 ) -> Calibration:
    """Fly the manoeuvres on the design's gains and identify; the round's calibration.

    ``target`` is the model's characteristics the identified ones are judged against.
    """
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
    return Calibration(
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


def saturation_report(cal: Calibration) -> str | None:
    """Which surface clipped in the calibration flights, and each gain's share at that time.

    None when no surface command reached the host's stop.
    """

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

    from vsim.core.paths import models_dir

    path = models_dir() / "tolerances.toml"
    with open(path, "rb") as f:
        data = tomllib.load(f)
    try:
        return {k: float(v) for k, v in data["part60_other"].items() if isinstance(v, int | float)}
    except KeyError:
        raise ConfigError(f"{path}: missing table [part60_other]") from None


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
        "# Written by vsim.analysis.calibration (vsim calibrate); gains in the units of\n"
        "# vsim/vss/feedback.py"
        " (ga, gr host surface rad per model surface rad; k*_beta rad/rad; k*_p, k*_r s).\n"
        "# 'target' is the C-5A model (vsim.targets.lateral), 'identified' from the simulated\n"
        "# calibration manoeuvres on the host.\n"
        "# Regenerate: vsim calibrate --aircraft <host> --lat <config>\n"
    )
    from vsim.core.runfolder import write_bytes_whole

    text = header + dump_toml({"config": dict(sorted(configs.items()))})
    return write_bytes_whole(path, text.encode("utf-8"))


# --------------------------------------------------------------------------- runner glue
def fly_runner(scenario: Any, host: Any = None) -> tuple[FlyFn, Any]:
    """A flyer that runs each manoeuvre through :func:`vsim.sim.runner.run`.

    The longitudinal VSS holds the C-5A pitch attitude during the lateral
    manoeuvres, as on CAL's calibration flights; the wheel and pedals are the
    manoeuvre's alone (no scripted wing-leveler). The host is trimmed once
    (:func:`vsim.sim.runner.prepare`) and reset before every manoeuvre.

    Returns
    -------
    (fly, setup)
    """
    from dataclasses import replace as dc_replace

    from vsim.sim import runner
    from vsim.sim.slots import ScriptedPilot
    from vsim.vss.feedback import ResponseFeedback

    model = target_model(scenario.lat.config, target=scenario.lat.target or None)
    spec = SensorSpec() if scenario.lat.sensor_noise else SensorSpec().quiet()
    placeholder = _PlaceholderLaw()
    setup = runner.prepare(scenario, host=host, lateral=placeholder)
    servos = setup.host.lateral_servos()
    (a_lim, r_lim), servo_tau_s = servos.limit_rad, servos.lag_s
    delay_steps, rate_limits = servos.input_delay_steps, servos.rate_limit_rad_s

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
            servo_tau_s=servo_tau_s,
            input_delay_steps=delay_steps,
            servo_rate_limit_rad_s=rate_limits,
        )
        # the manoeuvre is the whole wheel: no scripted wing-leveler adds to it (the
        # calibration scenario has no wheel input, so its file would turn one on)
        sc = dc_replace(
            scenario,
            duration_s=man.duration_s,
            input_kind="none",
            inputs={"wheel_deg": man.wheel_deg, "pedal_in": man.pedal_in},
            input_specs={"manoeuvre": man.name},
            lat=dc_replace(scenario.lat, wing_leveler=False),
        )
        setup.host.reset()
        st = dc_replace(setup, lateral=law, pilot=ScriptedPilot(sc, setup.trim.throttle))
        th = runner.run(sc, setup=st)
        if not th.complete:
            raise VsimError(
                f"calibration manoeuvre {man.name} failed on {scenario.aircraft}: {th.failure}"
            )
        th.meta = dc_replace(th.meta, manoeuvre=man.name)
        return th

    return fly, setup


class _PlaceholderLaw:
    """Holds the lateral slot while :func:`vsim.sim.runner.prepare` trims (never stepped)."""

    signals: dict[str, float] = {}

    def step(self, meas: Any, inc: Any, t_s: float) -> tuple[float, float]:  # pragma: no cover
        raise VsimError("placeholder lateral law stepped")


def has_table_i(config: str) -> bool:
    """True when ``config`` is a row of a target whose data hold seed 001's Table I."""
    from vsim.targets.registry import table_i_applies

    return table_i_applies(config)


def table_i_comparison(
    config: str, target: dict[str, float], identified: dict[str, float]
) -> dict[str, Any]:
    """Table I's three columns for one configuration: calculated, matched by vsim, by CAL in flight.

    CAL's columns are per tau_R (1.4, 1.0, 0.6 s); the configuration's
    tau_R picks one. From models/c5a/lateral.toml (seed 001 Table I).
    """
    from vsim.targets.c5a import lat_config, table_i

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
    sizes: Sequence[str] = SIZES,
) -> dict[str, Any]:
    """Calibrate the scenario's ``lat.config`` on its host; write metrics.json.

    The scenario (``scenarios/lat_calibration.toml``) gives host, condition,
    seed and the ``[lat]`` settings; the manoeuvres are
    :func:`default_manoeuvres`. ``out_dir`` (optional) receives
    ``metrics.json`` and one ``<manoeuvre>/history.parquet`` per manoeuvre.
    With ``write_cache`` a passed calibration's gains go to ``gains_out``, by
    default the user's gains file (:func:`save_cached`). With more than one of
    :data:`SIZES` in ``sizes`` the final gains fly :func:`amplitude_manoeuvres` too
    and ``amplitude`` holds the modes identified per size (:func:`identify_sizes`).

    Returns
    -------
    dict
        The metrics: ``identified``, ``target``, ``bar_errors``, ``within_bar``,
        ``passed``, ``table_I``, ``part60``, ``gains``, ``predicted``, ...
    """
    import json

    fly, setup = fly_runner(scenario, host)
    a_lim, r_lim = setup.host.lateral_servos().limit_rad
    plant = plant_from_linearization(setup.host.linearize(), a_lim, r_lim, scenario.aircraft)
    setup.host.reset()
    model = target_model(scenario.lat.config, target=scenario.lat.target or None)
    spec = SensorSpec() if scenario.lat.sensor_noise else SensorSpec().quiet()
    start = load_cached(scenario.aircraft, model.config) if use_cache else None
    start_aim = cached_aim(scenario, model.config, setup, spec) if start is not None else None
    cal = calibrate(plant, model, fly, spec, max_iterations=max_iterations, start=start, log=log,
                    start_aim=start_aim)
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
    if len(set(sizes)) > 1:
        metrics["amplitude"] = _amplitude_check(cal, fly, sizes, log)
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


def cached_aim(scenario: Any, config: str, setup: Any, sensors: SensorSpec
               ) -> dict[str, float] | None:
    """The refined aims of the cached calibration of ``config``, or None.

    A calibration's first round aims at the target and its flights show how far the
    host flies from the linear design (on the B26 the Dutch-roll damping comes out
    about 0.02 low: ~2 bars); the refinement shifts the aims until the flights hit
    the target, and the cache keeps the final aims beside the gains
    (``inputs.aim``). Starting there, the first round designs the cached gains again
    instead of re-learning the shift. Only when the cache fits this run
    (:func:`vsim.vss.gains.cache_mismatch`: condition, host step, sensors, lag).
    """
    from vsim.vss.gains import cache_mismatch, cached_entry

    lag = bool(scenario.lat.aileron_lag)
    if cache_mismatch(scenario.aircraft, config, setup.trim.condition, setup.dt_s, sensors,
                      lag) is not None:
        return None
    entry = cached_entry(scenario.aircraft, config) or {}
    aim = entry.get("inputs", {}).get("aim")
    return {k: float(aim[k]) for k in BAR if k in aim} if isinstance(aim, dict) else None


def _amplitude_check(cal: Calibration, fly: FlyFn, sizes: Sequence[str],
                     log: Callable[[str], None] | None) -> dict[str, Any]:
    """Fly the other sizes' manoeuvres on the calibrated gains; the modes per size.

    The records join ``cal.histories`` (so ``run_calibration`` saves them).
    """
    extra = amplitude_manoeuvres(sizes)
    for m in extra:
        cal.histories[m.name] = fly(m, cal.gains)
    quarter = [m for m in default_manoeuvres() if m.use_for == "modes" and "quarter" in sizes]
    amp = identify_sizes(cal.histories, quarter + extra, cal.target)
    if log:
        for line in spread_lines(amp):
            log(line)
    return amp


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
        "table_I": table_i_comparison(cal.config, cal.target, cal.identified)
        if has_table_i(cal.config) else None,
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
    from vsim.targets.c5a import flyable_lat_config_names

    return [n for n in flyable_lat_config_names() if n != "C5A"]


def model_response(th: Any) -> dict[str, np.ndarray]:
    """The lateral model's beta, p, r, phi perturbations (deg, deg/s) beside the host.

    What CAL's digital computer did for Figures 15-19: the computed response
    to the inputs read from the flight record. The runner forms it after an
    open-loop run (:mod:`vsim.targets.lateral_reference`, exact at the host step); here
    it is taken from the history as perturbations from the run start.
    """
    from vsim.targets.lateral_reference import LATERAL_SIGNALS

    missing = [n for n in LATERAL_SIGNALS if f"model/{n}" not in th]
    if missing:
        why = th.meta.lateral_reference or "the run has no lateral model signals"
        raise VsimError(f"no lateral model response in this history ({why})")
    return {n: np.asarray(th[f"model/{n}"]) - th[f"host/{n}"][0] for n in LATERAL_SIGNALS}


def lateral_run_metrics(th: Any, config: str, t_input_s: float | None = None,
                        model_alpha0_deg: float | None = None) -> dict[str, Any]:
    """Host-versus-model mismatch of one lateral run, and its roll-power numbers.

    p and r are compared in each airplane's body axes, as CAL compared its gyros
    with the computed responses. With ``model_alpha0_deg`` (the model's trim angle
    of attack) and ``host/alpha_deg`` logged, the rate perturbations are also
    compared in each airplane's stability axes (rotated by its own trim alpha):
    ``lat_p_stab_deg_s_error_max``, ``lat_r_stab_deg_s_error_max`` and the model's
    peaks. Rolling at p through an angle of attack difference d_alpha puts
    p sin(d_alpha) into the body yaw rate of one airplane and not the other.
    """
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
    if model_alpha0_deg is not None and "host/alpha_deg" in th:
        a_h = float(th["host/alpha_deg"][0]) * DEG2RAD
        a_m = model_alpha0_deg * DEG2RAD
        p_h, r_h = (np.asarray(th[f"host/{n}"]) - th[f"host/{n}"][0]
                    for n in ("p_deg_s", "r_deg_s"))
        stab_h = _stability_axes(p_h, r_h, a_h)
        stab_m = _stability_axes(ref["p_deg_s"], ref["r_deg_s"], a_m)
        out["host_alpha0_deg"] = a_h * RAD2DEG
        out["model_alpha0_deg"] = float(model_alpha0_deg)
        for n, y_m, y_h in zip(("p_stab_deg_s", "r_stab_deg_s"), stab_m, stab_h, strict=True):
            out[f"lat_{n}_error_max"] = float(np.max(np.abs(y_m - y_h)))
            out[f"model_{n}_peak"] = float(y_m[np.argmax(np.abs(y_m))])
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


def _stability_axes(p: np.ndarray, r: np.ndarray, alpha_rad: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Body-axis roll and yaw rates rotated into stability axes at ``alpha_rad``."""
    c, s = math.cos(alpha_rad), math.sin(alpha_rad)
    return p * c + r * s, -p * s + r * c


def run_lateral_scenario(
    scenario: Any, out_dir: Any = None, host: Any = None
) -> tuple[Any, dict[str, Any]]:
    """Run a ``lat_*`` scenario with the response-feedback law and compare with the model.

    Adds ``lat_model/<x>`` and ``lat_error/<x>`` signals (model minus host
    perturbation) to the history, writes ``history.parquet`` and ``metrics.json``
    to ``out_dir`` when given.
    """
    import json

    from vsim.sim import runner
    from vsim.vss.lateral_setup import feedback_law_factory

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
    from vsim.targets.registry import lat_model_for_key

    # the target's body-axis trim alpha, when its rates are body-axis ones
    alpha0_rad = lat_model_for_key(scenario.lat.config, scenario.lat.target or None).alpha0_rad
    a0 = None if alpha0_rad is None else alpha0_rad * RAD2DEG
    metrics = lateral_run_metrics(th, scenario.lat.config, t_in, model_alpha0_deg=a0)
    metrics["gains"] = law.gains.as_dict()
    for n, y in model_response(th).items():
        th.signals[f"lat_model/{n}"] = y
        th.signals[f"lat_error/{n}"] = y - (np.asarray(th[f"host/{n}"]) - th[f"host/{n}"][0])
    if out_dir is not None:
        out = output_dir(out_dir)
        th.save(out)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=_json_default))
    return th, metrics
