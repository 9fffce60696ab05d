"""Scenario files: one TOML file describes one run.

The schema (every table optional except ``[scenario]``; unknown tables and
keys are rejected with the file, key and allowed values named). It is
documented for users in docs/scenarios.md; this module is its one
implementation.

::

    [scenario]
    name = "long_step_case5"     # default: the file name
    description = "..."
    duration_s = 40.0            # run length, s
    seed = 1                     # seeds every random source of the run
    dt_s = 0.008333              # optional; default the host's 1/120 s
    frame_hz = 30.0              # optional: rate of the outer rate group (pilot, task,
                                 #   analog-computer inputs, safety pilot, logging); the
                                 #   VSS inner loop runs every host step. Default: 30 Hz
                                 #   with an ILS [task], else the host rate. Must divide
                                 #   the host rate (docs/architecture.md, "two rate groups")

    [host]
    aircraft = "B26"             # models/aircraft name, a stock JSBSim aircraft, or "linear"

    [condition]                  # vsim.core.flight.FlightCondition fields
    vt_fps = 206.0
    gamma_deg = -3.0
    h_ft = 1500.0
    flaps = "approach"
    gear_down = true

    [long]
    target = "c5a:BASE"          # the model airplane (docs/targets.md): a target's name or
                                 #   file, its row after ':' ("ryan92:IV", "navion",
                                 #   "my/airplane.toml"); `vsim targets` lists them
    model = "c5a"                # or, as before: a target's name, its row in config (the
    config = "BASE"              #   C-5A's Table II letter) or case (the Ryan's); a target
                                 #   that gives no stick gradients needs stick_in_per_g
                                 #   and stick_lb_per_g here
    derivatives = "synthesized"  # or "published"
    feedforward = true           # model-based feedforward through the host inverse
    integral = true              # integral of the theta error in the law
    turn_coupling = false        # turn feedforward's yaw-rate, sideslip-roll, p r terms
    turn_trims = false           # its steady part from the host's JSBSim turn trims
    feel = "spring"              # or "compliant" (vsim.vss.linkage)
    engage_s = 0.0               # VSS engaged from this time (at trim)
    max_crossover_rad_s = 25.0   # gain-design limits (vsim.vss.following)
    phase_margin_min_deg = 45.0
    gain_margin_min_db = 6.0
    direct_deg_per_in = -1.5     # host elevator per stick inch when disengaged

    [lat]
    law = "direct"               # the lateral-law slot (vsim.sim.runner.LATERAL_LAWS)
    target = "c5a:C5A"           # as [long]: or model with config / case; config is then
    config = "C5A"               #   the row's key ("T", "ryan92_IV", "navion")

    [inputs]                     # scripted pilot and synthetic inputs (vsim.sim.inputs)
    kind = "step"                # "step", "doublet" or "general": which bar applies
    computer_elevator_deg = {type = "step", amplitude = -2.0, t_s = 1.0}
    stick_in = ...               # or stick_lb = ... (through the spring), or stick_g = ...
                                 # (g of the model's steady n_z: x the feel's in/g, Table II)
    wheel_deg = ... ; pedal_in = ... ; throttle = ... (increment on trim) ; pitch_trim_deg = ...

    [safety]                     # vsim.vss.safety.SafetyLimits fields

    [vss]
    mode = "pitch"               # CAL's pitch-angle following (default), or "six_dof":
                                 #   explicit model following in six degrees of freedom
                                 #   (direct lift, throttle, side force), for a host
                                 #   fitted with force controls (docs/six_dof.md)
    lateral = "explicit"         # six_dof's aileron, rudder and side force: the lateral
                                 #   model in the loop, followed explicitly (default), or
                                 #   "response": response feedback, side force on Y_beta

    [outputs]
    recording = true ; report = true
    recording_rate_hz = 10.0     # the recording's time series; "full": every logged row
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from vsim.core.errors import ConfigError, table_number
from vsim.core.run_meta import RECORDING_RATE_HZ as RUN_RECORDING_RATE_HZ
from vsim.sim.inputs import SEED_MAX, Signal, Zero, signal_from_spec
from vsim.targets.target_file import check_keys as _check_keys
from vsim.vss.safety import SafetyLimits
from vsim.vss.wing_leveler import K_P_DEG_PER_DEG_S, K_PHI_DEG_PER_DEG, LEVELER_GAIN_MAX

INPUT_CHANNELS = (
    "computer_elevator_deg", "stick_in", "stick_lb", "stick_g", "wheel_deg", "pedal_in",
    "throttle", "pitch_trim_deg",
)
INPUT_KINDS = ("step", "doublet", "general", "none")
#: ``[vss] mode``: CAL's pitch-angle following, or six-degree-of-freedom explicit
#: model following on a host with force controls (docs/six_dof.md)
VSS_MODES = ("pitch", "six_dof")
#: ``[vss] lateral`` in six_dof with ``[lat] law = "feedback"``: the explicit lateral
#: follower (vsim.vss.lateral_follow) or the response feedback (docs/six_dof.md)
VSS_LATERAL = ("explicit", "response")
DERIVATIVE_SETS = ("synthesized", "published")
FEEL_KINDS = ("spring", "compliant")
#: where the lateral response-feedback gains come from (``[lat] gains``, docs/lateral_vss.md)
LAT_GAINS = ("cache", "design")
#: Longest run, s: ten 6-minute approaches. The history is held in memory (a 120 Hz
#: hour is about 0.5 GB); a run that long is a typo, not a test.
DURATION_MAX_S = 3600.0
#: ``[outputs] recording_rate_hz`` range, Hz: below it a recording is two points (a
#: run is at most an hour); above it, every row of the fastest host (dt_s = 1e-4 s).
#: It is checked with the scenario: a rate near zero gives a recording stride that
#: overflows, found only once the flight is over and history.parquet is written.
RECORDING_RATE_MIN_HZ = 0.01
RECORDING_RATE_MAX_HZ = 10000.0
#: Lowest crossover the pitch-gain design tries (vsim.vss.following.design_pitch_gains):
#: ``[long] max_crossover_rad_s`` must lie above it.
MIN_CROSSOVER_RAD_S = 0.3

_CONDITION_KEYS = {
    "vt_fps": float, "gamma_deg": float, "h_ft": float, "flaps": (str, float),
    "gear_down": bool, "psi_deg": float,
}

#: Default sample rate of the recording's time series, Hz (defined beside the run's
#: metadata, whose default it also is). The loop runs at 120 Hz; a
#: viewer needs far less, and a campaign of hundreds of 6-minute runs at the full rate
#: fills disks (about 53 MB a run). Samples are picked, not averaged; history.parquet
#: and every metric keep the full rate (docs/outputs.md).
RECORDING_RATE_HZ = RUN_RECORDING_RATE_HZ


@dataclass(frozen=True)
class LongSettings:
    """The ``[long]`` table."""

    config: str = "BASE"
    # model airplane (docs/targets.md): ``target`` a target's name or file, with its
    # row after ':' ("c5a:F", "ryan92:IV", "models/x.toml"); or ``model`` a target's
    # name and its row in ``config`` (C-5A: Table II letter) or ``case`` (Ryan 92).
    # Resolved: model = the target's name, config = the row's key ("F", "ryan92_IV",
    # "navion_cruise"), target = the target's name or file; stick gradients stated
    # here only for a target that gives none.
    target: str = ""
    model: str = "c5a"
    case: str = "IV"
    stick_in_per_g: float = 0.0
    stick_lb_per_g: float = 0.0
    derivatives: str = "synthesized"
    feedforward: bool = True
    integral: bool = True
    # the turn feedforward's roll-in couplings, yaw rate, sideslip roll (lagged) and p r
    # (vsim.vss.following.turn_coupling_gains); off: wings-level runs as before
    turn_coupling: bool = False
    # the turn feedforward's steady part from JSBSim turn trims of the host over bank
    # and airspeed (vsim.host.turn_trims, cached) instead of its linearization
    turn_trims: bool = False
    feel: str = "spring"
    engage_s: float = 0.0
    max_crossover_rad_s: float = 25.0
    phase_margin_min_deg: float = 45.0
    gain_margin_min_db: float = 6.0
    direct_deg_per_in: float = -1.5


@dataclass(frozen=True)
class LatSettings:
    """The ``[lat]`` table."""

    law: str = "direct"
    config: str = "C5A"
    # model airplane, as [long]'s: ``target`` ("c5a:T", "ryan92:IV", a file) or ``model``
    # with ``config`` / ``case``; resolved config = the row's key (the gains-cache key)
    target: str = ""
    model: str = "c5a"
    case: str = "IV"
    # response-feedback law (docs/lateral_vss.md): where its gains come from
    # ("cache" = models/gains/<aircraft>.toml, designing on a miss; "design" = on the
    # host's linearization at run start), sensor noise on/off, CAL's aileron lag in/out
    gains: str = "cache"
    sensor_noise: bool = True
    aileron_lag: bool = True
    # largest predicted mismatch the gain design accepts, in bar units
    # (vsim.vss.gain_design.BAR);
    # a target beyond the host's authority (the Ryan 92) is flown with its best gains
    design_tolerance_bars: float = 0.5
    # the scripted wing-leveler (vsim.vss.wing_leveler): a wheel that holds the bank at
    # bank_hold_deg; when the file does not say, on for a run with no [task] and no
    # wheel_deg or pedal_in input (load_scenario); its gains, wheel deg per deg of bank
    # error and per deg/s of roll rate (a loose hold for a wheel sweep: freq_roll.toml)
    wing_leveler: bool = True
    bank_hold_deg: float = 0.0
    leveler_k_phi_deg_per_deg: float = K_PHI_DEG_PER_DEG
    leveler_k_p_deg_per_deg_s: float = K_P_DEG_PER_DEG_S


@dataclass(frozen=True)
class Scenario:
    """One run, as read from a scenario file (see module docstring)."""

    path: str
    name: str
    description: str = ""
    duration_s: float = 30.0
    seed: int = 1
    dt_s: float | None = None
    frame_hz: float | None = None
    aircraft: str = "B26"
    condition: dict[str, Any] = field(default_factory=dict)
    long: LongSettings = field(default_factory=LongSettings)
    lat: LatSettings = field(default_factory=LatSettings)
    input_kind: str = "none"
    inputs: dict[str, Signal] = field(default_factory=dict)
    input_specs: dict[str, Any] = field(default_factory=dict)
    safety: SafetyLimits = field(default_factory=SafetyLimits)
    recording: bool = True
    report: bool = True
    recording_rate_hz: float | None = RECORDING_RATE_HZ  # None: every logged row
    vss_mode: str = "pitch"  # [vss] mode: one of VSS_MODES
    #: [vss] lateral: one of VSS_LATERAL; "" is the mode's default (:func:`vss_lateral_of`)
    vss_lateral: str = ""
    # --- ILS task tables (vsim.task.tables, docs/ils_task.md); task None: no ILS task
    ils: Any = None  # vsim.task.ils.IlsGeometry
    task: Any = None  # vsim.task.spec.TaskSpec
    wind: Any = None  # vsim.task.spec.WindSpec
    pilot_params: Any = None  # vsim.task.pilot.PilotParams
    # --- end ILS task tables

    def signal(self, channel: str) -> Signal:
        """The scripted signal of an input channel (zero if the file gives none)."""
        return self.inputs.get(channel, Zero())

    def input_end_s(self) -> float:
        """When the last scripted input stops changing, s."""
        ends = [s.end_s() for s in self.inputs.values()]
        return max(ends) if ends else 0.0

    def flight_condition(self) -> Any:
        """The ``[condition]`` table as a :class:`vsim.core.flight.FlightCondition`."""
        from vsim.core.flight import FlightCondition

        try:
            return FlightCondition(**self.condition)
        except Exception as exc:  # FlightCondition names field and allowed range
            raise ConfigError(f"{self.path}: [condition]: {exc}") from None


def _typed(value: Any, typ: Any, where: str, allowed: str = "") -> Any:
    types = typ if isinstance(typ, tuple) else (typ,)
    for t in types:
        if t is bool and isinstance(value, bool):
            return value
        if t is float and isinstance(value, int | float) and not isinstance(value, bool):
            return table_number(value, where, allowed)  # finite, within a float's range
        if t is int and isinstance(value, int) and not isinstance(value, bool):
            return value
        if t is str and isinstance(value, str):
            return value
    names = " or ".join({bool: "true/false", float: "a number", int: "an integer",
                         str: "a string"}[t] for t in types)
    raise ConfigError(f"{where}: expected {names}, got {value!r}")


def _choice(value: str, allowed: tuple[str, ...] | list[str], where: str) -> str:
    if value not in allowed:
        raise ConfigError(f"{where} = {value!r}: allowed {', '.join(allowed)}")
    return value


def _dataclass_table(cls: type, table: dict, where: str) -> Any:
    flds = {f.name: f for f in fields(cls)}
    _check_keys(table, list(flds), where)
    kwargs = {}
    for key, value in table.items():
        default = getattr(cls(), key)
        typ = type(default) if default is not None else float
        kwargs[key] = _typed(value, typ, f"{where}.{key}")
    return cls(**kwargs)


def _scenario_table(sc: Any, p: Path, where: str, frame_hz: float | None
                    ) -> tuple[str, str, float, int, float | None, float | None]:
    """``[scenario]``: (name, description, duration_s, seed, dt_s, frame_hz), checked.

    ``frame_hz`` given (the caller's override) wins over the file's.
    """
    sc = _check_keys(sc, ("name", "description", "duration_s", "seed", "dt_s", "frame_hz"),
                     f"{where}: [scenario]")
    name = _typed(sc.get("name", p.stem), str, f"{where}: scenario.name")
    description = _typed(sc.get("description", ""), str, f"{where}: scenario.description")
    dur = _typed(sc.get("duration_s", 30.0), float, f"{where}: scenario.duration_s",
                 f"> 0 and at most {DURATION_MAX_S:g} s")
    run_seed = _typed(sc.get("seed", 1), int, f"{where}: scenario.seed")
    dt_s = sc.get("dt_s")
    if dt_s is not None:
        dt_s = _typed(dt_s, float, f"{where}: scenario.dt_s")
        if not 1e-4 <= dt_s <= 0.05:  # the JSBSim host's lower limit (vsim.host.jsbsim_host.Host)
            raise ConfigError(f"{where}: scenario.dt_s = {dt_s}: allowed 1e-4 <= dt_s <= 0.05 s")
    if frame_hz is None:
        frame_hz = sc.get("frame_hz")
    if frame_hz is not None:
        frame_hz = _typed(frame_hz, float, f"{where}: scenario.frame_hz")
        if not 1.0 <= frame_hz <= 1000.0:
            raise ConfigError(
                f"{where}: scenario.frame_hz = {frame_hz}: allowed 1 to 1000 Hz, dividing the "
                "host rate"
            )

    return name, description, dur, run_seed, dt_s, frame_hz


def _inputs_table(inp: Any, where: str, run_seed: int
                  ) -> tuple[str, dict[str, Any], dict[str, Signal]]:
    """``[inputs]``: (kind, the channels' specs, their signals), checked."""
    inp = _check_keys(inp, ("kind",) + INPUT_CHANNELS, f"{where}: [inputs]")
    kind = _choice(_typed(inp.get("kind", "none"), str, f"{where}: inputs.kind"), INPUT_KINDS,
                   f"{where}: inputs.kind")
    sticks = [k for k in ("stick_in", "stick_lb", "stick_g") if k in inp]
    if len(sticks) > 1:
        raise ConfigError(f"{where}: [inputs]: give one of stick_in, stick_lb, stick_g, "
                          f"not {' and '.join(sticks)}")
    specs = {k: v for k, v in inp.items() if k != "kind"}
    signals = {
        k: signal_from_spec(v, f"{where}: inputs.{k}", seed=run_seed) for k, v in specs.items()
    }
    return kind, specs, signals


def load_scenario(
    path: str | Path,
    aircraft: str | None = None,
    long: str | None = None,
    lat: str | None = None,
    seed: int | None = None,
    duration_s: float | None = None,
    frame_hz: float | None = None,
    target: str | None = None,
    vss_mode: str | None = None,
    target_axes: tuple[str, ...] = ("long", "lat"),
) -> Scenario:
    """Read and check a scenario file; the keyword arguments override the file.

    ``target`` (a target's name or file, docs/targets.md) replaces the model airplane
    of each axis that target gives (its ``[long]`` / ``[lat]`` ``target``, ``model``,
    ``config`` and ``case``), on ``target_axes`` only; ``long`` and ``lat`` pick its rows.

    Raises
    ------
    ConfigError
        One line naming the file, the key and the allowed values.
    """
    from vsim.core.paths import parse_toml, read_text

    p = Path(path)
    where = str(p)
    text = read_text(p, "scenario file")  # missing, a folder, unreadable, not UTF-8
    raw = parse_toml(text, where)  # malformed, or nested too deep
    tables = ("scenario", "host", "condition", "long", "lat", "inputs", "safety", "outputs",
              "ils", "task", "wind", "pilot", "vss")
    _check_keys(raw, tables, f"{where}: top level")
    if "scenario" not in raw:
        raise ConfigError(f"{where}: missing table [scenario]")
    name, description, dur, run_seed, dt_s, frame_hz = _scenario_table(
        raw["scenario"], p, where, frame_hz)

    host = _check_keys(raw.get("host", {}), ("aircraft",), f"{where}: [host]")
    ac = _typed(host.get("aircraft", "B26"), str, f"{where}: host.aircraft")

    cond = _check_keys(raw.get("condition", {}), list(_CONDITION_KEYS), f"{where}: [condition]")
    condition = {
        k: _typed(v, _CONDITION_KEYS[k], f"{where}: condition.{k}") for k, v in cond.items()
    }

    lg = _dataclass_table(LongSettings, raw.get("long", {}), f"{where}: [long]")
    _choice(lg.derivatives, DERIVATIVE_SETS, f"{where}: long.derivatives")
    _choice(lg.feel, FEEL_KINDS, f"{where}: long.feel")
    lt = _dataclass_table(LatSettings, raw.get("lat", {}), f"{where}: [lat]")

    if seed is not None:
        run_seed = int(seed)
    check_seed(run_seed, f"{where}: scenario.seed")
    kind, specs, signals = _inputs_table(raw.get("inputs", {}), where, run_seed)
    safety = SafetyLimits.from_table(raw.get("safety", {}), f"{where}: [safety]")
    outs = _check_keys(raw.get("outputs", {}), ("recording", "report", "recording_rate_hz"),
                       f"{where}: [outputs]")
    rec_rate = _recording_rate(outs.get("recording_rate_hz", RECORDING_RATE_HZ),
                               f"{where}: outputs.recording_rate_hz")
    ils_tables = _ils_tables(raw, condition, specs, where)  # ILS task (vsim.task.tables)

    ac = ac if aircraft is None else aircraft
    dur = dur if duration_s is None else float(duration_s)
    if not (math.isfinite(dur) and 0 < dur <= DURATION_MAX_S):
        raise ConfigError(f"{where}: scenario.duration_s = {dur}: must be > 0 and at most "
                          f"{DURATION_MAX_S:g} s")
    _check_long_numbers(lg, dur, where)
    _check_lat_numbers(lt, where)
    lg, lt = _resolve_models(raw, lg, lt, where, p.parent, target, long, lat, target_axes)
    lt = _resolve_wing_leveler(lt, raw.get("lat", {}), specs, ils_tables.get("task"), where)
    return Scenario(
        path=where, name=name, description=description, duration_s=dur, seed=run_seed,
        dt_s=dt_s, frame_hz=frame_hz, aircraft=ac, condition=condition, long=lg, lat=lt,
        input_kind=kind, inputs=signals, input_specs=specs, safety=safety,
        recording=_typed(outs.get("recording", True), bool, f"{where}: outputs.recording"),
        report=_typed(outs.get("report", True), bool, f"{where}: outputs.report"),
        recording_rate_hz=rec_rate, **_vss(raw.get("vss", {}), vss_mode, where),
        **ils_tables,
    )


def _check_lat_numbers(lt: LatSettings, where: str) -> None:
    """``[lat] gains`` and ``design_tolerance_bars``: allowed values, or one line."""
    _choice(lt.gains, LAT_GAINS, f"{where}: lat.gains")
    if not lt.design_tolerance_bars > 0:
        raise ConfigError(f"{where}: lat.design_tolerance_bars = {lt.design_tolerance_bars}: "
                          "allowed > 0 (bar units)")


def _vss_mode(table: Any, override: str | None, where: str) -> str:
    """``[vss] mode`` (``override``, the command line's, wins): one of :data:`VSS_MODES`."""
    vss = _check_keys(table, ("mode", "lateral"), f"{where}: [vss]")
    mode = override if override is not None else vss.get("mode", "pitch")
    mode = _typed(mode, str, f"{where}: vss.mode")
    return _choice(mode, VSS_MODES, f"{where}: vss.mode")


def _vss(table: Any, override: str | None, where: str) -> dict[str, str]:
    """``[vss]``: the mode (``override`` wins) and the lateral law it flies."""
    mode = _vss_mode(table, override, where)
    return {"vss_mode": mode, "vss_lateral": _vss_lateral(table, mode, where)}


def _vss_lateral(table: Any, mode: str, where: str) -> str:
    """``[vss] lateral``: one of :data:`VSS_LATERAL`; absent, the mode's default
    (:func:`vss_lateral_of`: "explicit" in six_dof, "response" in pitch mode)."""
    if "lateral" not in table:
        return "explicit" if mode == "six_dof" else "response"
    lateral = _typed(table["lateral"], str, f"{where}: vss.lateral")
    return _choice(lateral, VSS_LATERAL, f"{where}: vss.lateral")


def vss_lateral_of(scenario: Scenario) -> str:
    """The lateral law the scenario's VSS mode flies: ``[vss] lateral`` as given, else
    ``"explicit"`` in six_dof and ``"response"`` (CAL's response feedback, the seed's
    system) in pitch mode."""
    if scenario.vss_lateral:
        return scenario.vss_lateral
    return "explicit" if scenario.vss_mode == "six_dof" else "response"


def _resolve_wing_leveler(lt: LatSettings, table: dict, specs: dict, task: Any,
                          where: str) -> LatSettings:
    """``[lat] wing_leveler``: as given, else on for a script with no wheel or pedals.

    CAL's pilots held the wings level through the longitudinal records; a scripted run
    that moves neither the wheel nor the pedals gets the scripted wing-leveler
    (vsim.vss.wing_leveler) unless the file turns it off. The ILS task's pilot flies
    his own wheel, so the leveler is not for a run with a ``[task]``.
    """
    if not -60.0 <= lt.bank_hold_deg <= 60.0:
        raise ConfigError(f"{where}: lat.bank_hold_deg = {lt.bank_hold_deg}: allowed -60 to "
                          "60 deg (right wing down positive)")
    for key in ("leveler_k_phi_deg_per_deg", "leveler_k_p_deg_per_deg_s"):
        k = getattr(lt, key)
        if not 0.0 <= k <= LEVELER_GAIN_MAX:
            raise ConfigError(f"{where}: lat.{key} = {k}: allowed 0 to {LEVELER_GAIN_MAX:g} "
                              "(wheel deg per deg of bank, or per deg/s of roll rate)")
    if "wing_leveler" in table:
        if lt.wing_leveler and task is not None:
            raise ConfigError(f"{where}: lat.wing_leveler = true: only for a scripted run "
                              "(the [task]'s pilot flies the wheel)")
        return lt
    scripted_lateral = "wheel_deg" in specs or "pedal_in" in specs
    return replace(lt, wing_leveler=task is None and not scripted_lateral)


def check_seed(seed: int, where: str) -> int:
    """A seed of a run: an integer 0 to :data:`SEED_MAX` (``where`` names it)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX:
        raise ConfigError(f"{where} = {seed!r}: allowed an integer 0 to {SEED_MAX} "
                          "(JSBSim's turbulence seed is a C int)")
    return seed


def _check_long_numbers(lg: LongSettings, duration_s: float, where: str) -> None:
    """The ``[long]`` numbers the run and the gain design take: in range, or one line."""
    if not 0.0 <= lg.engage_s < duration_s:
        raise ConfigError(f"{where}: long.engage_s = {lg.engage_s}: allowed 0 <= engage_s < "
                          f"scenario.duration_s ({duration_s:g} s)")
    if not lg.max_crossover_rad_s > MIN_CROSSOVER_RAD_S:
        raise ConfigError(f"{where}: long.max_crossover_rad_s = {lg.max_crossover_rad_s}: "
                          f"allowed above {MIN_CROSSOVER_RAD_S:g} rad/s (the design's lowest "
                          "crossover)")
    if not 0.0 <= lg.phase_margin_min_deg < 180.0:
        raise ConfigError(f"{where}: long.phase_margin_min_deg = {lg.phase_margin_min_deg}: "
                          "allowed 0 to 180 deg")
    if not lg.gain_margin_min_db >= 0.0:
        raise ConfigError(f"{where}: long.gain_margin_min_db = {lg.gain_margin_min_db}: "
                          "allowed >= 0 dB")


def _recording_rate(value: Any, where: str) -> float | None:
    """``outputs.recording_rate_hz``: a rate > 0 Hz, or ``"full"`` (None: every logged row)."""
    if value == "full":
        return None
    rate = _typed(value, float, where) if not isinstance(value, str) else math.nan
    if not RECORDING_RATE_MIN_HZ <= rate <= RECORDING_RATE_MAX_HZ:
        raise ConfigError(f"{where} = {value!r}: allowed a rate {RECORDING_RATE_MIN_HZ:g} to "
                          f"{RECORDING_RATE_MAX_HZ:g} Hz, or \"full\" (every logged row)")
    return rate


def _ils_tables(raw: dict, condition: dict, specs: dict, where: str) -> dict[str, Any]:
    """The ILS task's [ils], [task], [wind], [pilot] tables (docs/ils_task.md).

    The host is trimmed at the task's start, so [condition] must not set the
    keys the start fixes (vt_fps, gamma_deg, h_ft, psi_deg); they are added here.
    """
    names = ("ils", "task", "wind", "pilot")
    if not any(n in raw for n in names):
        return {}
    from vsim.task.slot import condition_defaults
    from vsim.task.tables import ils_from_table, pilot_from_table, task_from_table, wind_from_table

    if "task" not in raw:
        given = ", ".join(f"[{n}]" for n in names if n in raw)
        raise ConfigError(f"{where}: {given} given without a [task] table (the ILS task)")
    if specs:
        raise ConfigError(f"{where}: [inputs] channels and a [task] both given; the ILS pilot "
                          "flies the task: remove the [inputs] channels")
    for n in names:
        if n in raw and not isinstance(raw[n], dict):
            raise ConfigError(f"{where}: [{n}]: expected a table, got {raw[n]!r}")
    geom = ils_from_table(raw.get("ils", {}), f"{where}: [ils]")
    task = task_from_table(raw["task"], f"{where}: [task]")
    wind = wind_from_table(raw.get("wind", {}), f"{where}: [wind]")
    out = {
        "ils": geom, "task": task, "wind": wind,
        "pilot_params": pilot_from_table(raw.get("pilot", {}), f"{where}: [pilot]"),
    }
    for key, value in condition_defaults(geom, task, wind).items():
        if key in condition:
            raise ConfigError(f"{where}: condition.{key}: set by the [task] start; remove it "
                              "(move the start with [task] start_* keys)")
        condition[key] = value
    return out


def _axis_target(settings: Any, table: dict, kind: str, where: str, override: str | None,
                 base_dir: Path) -> tuple[Any, str | None]:
    """The target file an axis names and the row asked for (``override`` wins), checked.

    Generic over targets (vsim.targets.registry): which key names a row
    (``config`` or ``case``) and whether stick gradients are stated is the file's.
    """
    from vsim.targets import registry

    field = "target" if "target" in table else "model"
    if "target" in table and "model" in table:
        raise ConfigError(f"{where}: {kind}.target and {kind}.model: give one (the target's "
                          "name or file, with its row after ':')")
    ref = settings.target if field == "target" else settings.model
    name, row = registry.split_ref(ref)
    try:
        tf = registry.find_target(name, base_dir)
    except ConfigError as exc:
        why = str(exc) if name.endswith(".toml") else (
            f"allowed {', '.join(registry.target_names())}, or a target file's path")
        raise ConfigError(f"{where}: {kind}.{field} = {ref!r}: {why}") from None
    if tf.axis(kind) is not None and "use" in tf.axis(kind):  # the axis is another target's
        name, used_row = registry.split_ref(str(tf.axis(kind)["use"]))
        tf, row = registry.find_target(name), row if row is not None else used_row
    if tf.axis(kind) is None:
        raise ConfigError(f"{where}: {kind}.{field} = {ref!r}: target {tf.name!r} gives no "
                          f"{'longitudinal' if kind == 'long' else 'lateral'} axis; name a "
                          f"C-5A set for it ('c5a:{'BASE' if kind == 'long' else 'C5A'}')")
    key = tf.config_key
    other = "case" if key == "config" else "config"
    if other in table:
        users = [t.name for t in registry.shipped_targets() if t.config_key == other]
        raise ConfigError(f"{where}: {kind}.{other}: not with {kind}.{field} = {tf.name!r}; "
                          f"give {kind}.{key}{_rows_hint(tf, kind)} ({kind}.{other} is for "
                          f"{', '.join(users)})")
    if key in table and row is not None:
        raise ConfigError(f"{where}: {kind}.{key} and a row in {kind}.target ({ref!r}): give one")
    asked = override if override is not None else (row if row is not None else table.get(key))
    config = registry.check_config(tf, kind, asked, f"{where}: {kind}.{key}")
    return tf, config


def _resolve_models(raw: dict, lg: LongSettings, lt: LatSettings, where: str, base_dir: Path,
                    target: str | None, long: str | None, lat: str | None,
                    target_axes: tuple[str, ...] = ("long", "lat")
                    ) -> tuple[LongSettings, LatSettings]:
    """Both axes' model airplanes, ``--target`` (on ``target_axes``) and the rows applied."""
    long_t, lat_t = raw.get("long", {}), raw.get("lat", {})
    if target is not None:
        lg, long_t, lt, lat_t = _target_override(target, lg, long_t, lt, lat_t, where,
                                                 target_axes)
    return (_resolve_long_model(lg, long_t, where, long, base_dir),
            _resolve_lat_model(lt, lat_t, where, lat, base_dir))


def _target_override(target: str, lg: LongSettings, long_t: dict, lt: LatSettings,
                     lat_t: dict, where: str, axes: tuple[str, ...] = ("long", "lat")
                     ) -> tuple[LongSettings, dict, LatSettings, dict]:
    """``--target``: each axis the target gives flies it, whatever the file named.

    A row in the reference (``c5a:F``) goes to the axes it is a row of; the others
    fly the target's default row.
    """
    from vsim.targets import registry

    name, row = registry.split_ref(target)
    try:
        tf = registry.find_target(name)
    except ConfigError as exc:
        raise ConfigError(f"{where}: --target {target!r}: {exc}") from None
    drop = ("target", "model", "config", "case")
    refs = {}
    for kind in axes:
        if tf.axis(kind) is None:
            continue
        try:
            registry.check_config(tf, kind, row)
            refs[kind] = target
        except ConfigError:
            refs[kind] = name
    if not refs:
        raise ConfigError(f"{where}: --target {target!r}: target {tf.name!r} gives no "
                          f"{' or '.join(axes)} axis")
    if not any(r == target for r in refs.values()):
        registry.check_config(tf, next(iter(refs)), row)  # say why
    if "long" in refs:
        long_t = {**{k: v for k, v in long_t.items() if k not in drop}, "target": refs["long"]}
        lg = replace(lg, target=refs["long"])
    if "lat" in refs:
        lat_t = {**{k: v for k, v in lat_t.items() if k not in drop}, "target": refs["lat"]}
        lt = replace(lt, target=refs["lat"])
    return lg, long_t, lt, lat_t


def _rows_hint(tf: Any, kind: str) -> str:
    from vsim.targets import registry

    rows = registry.config_names(tf, kind)
    return f" ({', '.join(rows)})" if rows else ""


def _resolved(settings: Any, tf: Any, config: str | None) -> Any:
    """Settings naming the target (name, or file when not shipped) and the row's key."""
    from vsim.targets import registry

    shipped = any(t.name == tf.name for t in registry.shipped_targets())
    out = replace(settings, model=tf.name, target=tf.name if shipped else str(tf.path),
                  config=registry.key_of(tf, config))
    return replace(out, case=config) if tf.config_key == "case" else out


def _resolve_long_model(lg: LongSettings, table: dict, where: str,
                        override: str | None = None, base_dir: Path | None = None
                        ) -> LongSettings:
    """Check ``[long] target`` / ``model`` and its keys; set the resolved names (LongSettings)."""
    from vsim.targets import registry
    from vsim.targets.c5a import DERIVABLE

    tf, config = _axis_target(lg, table, "long", where, override, base_dir or Path("."))
    gives = registry.gives_stick_gradients(tf)
    # the ranges of a derived Table II row's gradients: what the stick's travel and force hold
    ranges = {"stick_in_per_g": DERIVABLE["stick_travel_in_per_g"],
              "stick_lb_per_g": DERIVABLE["stick_force_lb_per_g"]}
    for key, (lo, hi) in ranges.items():
        if gives and key in table:
            raise ConfigError(f"{where}: long.{key}: only for a target that gives no stick "
                              f"gradients ({tf.name!r} gives them; the C-5A's in its Table II "
                              "config)")
        if gives:
            continue
        value = getattr(lg, key)
        if not value > 0.0:
            raise ConfigError(f"{where}: long.{key}: required > 0 with long.model = "
                              f"{tf.name!r} (its target file gives no stick gradients; state "
                              "them)")
        if not lo <= value <= hi:
            raise ConfigError(f"{where}: long.{key} = {value:g}: allowed {lo:g} to {hi:g} "
                              "(the stick's +/-6 in and 150 lb, vsim.vss.feel)")
    return _resolved(lg, tf, config)


def _resolve_lat_model(lt: LatSettings, table: dict, where: str,
                       override: str | None = None, base_dir: Path | None = None
                       ) -> LatSettings:
    """Check ``[lat] target`` / ``model`` and its keys; config = the row's key (gains cache)."""
    tf, config = _axis_target(lt, table, "lat", where, override, base_dir or Path("."))
    return _resolved(lt, tf, config)
