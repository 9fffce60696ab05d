"""The simulation loop: host, analog computer, VSS laws, pilot, safety pilot.

Two rate groups (docs/architecture.md): an outer frame every ``N`` host steps
(``Setup.frame_steps``; 30 Hz for an ILS task, every step for scripted
inputs) and the VSS inner loop every host step::

    every frame, t_k = k N dt:
        meas = host.read()                       # host airplane at t_k
        inc = pilot.step(t_k, obs)               # pilot slot: inceptors, held for the frame
        u = [feel(stick) + trim knob + synthetic elevator, throttle - trim throttle]
        y, theta_m[j], q_m[j], ff[j] = computer.frame(u, N)   # C-5A model for the frame
        lateral.frame(inc, N)                    # aileron lag and feed-forward
        safety pilot -> maybe a "disengage" Event; row at t_k logged
        every host step j = 0 .. N-1:
            elevator_cmd = law(theta_m[j] - theta_a, q_m[j] - q_a, ff[j])  (engaged)
                         | trim + direct stick gearing                     (disengaged)
            aileron_cmd, rudder_cmd = lateral.inner(j, beta, p, r)  # sensors, feedback
            servos commanded; host.step()
        computer.advance()

The model (analog computer) is engaged at the host's trim: its states are
perturbations about the engage condition (the host's measured state at
engage), and its outputs are logged as ``model/<x>`` = engage value + model
perturbation so that
``error/<x> = model/<x> - host/<x>`` is the mismatch of the perturbations.
After a run with scripted inceptors and the response-feedback law, the
lateral target model is computed for the same inputs and added as
``model/`` and ``error/`` beta, p, r, phi (:mod:`vsim.targets.lateral_reference`).

The two seams other modules fill:

* lateral-law slot: any object with ``frame(inceptors, n_steps)``,
  ``inner(j, beta_rad, p_rad_s, r_rad_s) -> (aileron_cmd_rad, rudder_cmd_rad)``
  and a ``signals`` dict (full signal names, e.g. ``model/beta_deg``) whose
  keys are all present from construction on; built by a factory in
  :data:`LATERAL_LAWS` called as ``factory(scenario, host, trim, dt_s)``.
  Default ``direct``. An object with only ``step(meas, inceptors, t_s)``
  runs in frames of one host step.
* pilot slot: any object with ``step(t_s, obs: Mapping[str, float])``
  returning an object with attributes ``stick_in``, ``stick_lb``,
  ``wheel_deg``, ``pedal_in``, ``throttle`` (absolute, 0..1) and optionally
  ``pitch_trim_deg``, ``computer_elevator_deg``, ``stick_by_force``; and a
  ``signals`` dict logged as ``pilot/<key>``. Default :class:`ScriptedPilot`.
"""

from __future__ import annotations

import math
import time
from array import array
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vsim import __version__
from vsim.core.errors import VsimError
from vsim.core.history import Event, TimeHistory
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.sim.frame import (
    GROUND_FLOOR_FT,
    MODEL_OUTPUTS,
    N_FINITE,
    RAW,
    AnalogComputer,
    Setup,
    ground_contact,
    inner_io,
    model_state_fault,
    throttle_thrust_filter,
)
from vsim.sim.scenario import Scenario
from vsim.targets.lateral_reference import lateral_reference
from vsim.vss.feel import elevator_feel
from vsim.vss.following import PitchFollowingLaw, design_feedforward, design_pitch_gains
from vsim.vss.safety import SafetyPilot

# ------------------------------------------------------------------ pilot slot


@dataclass
class Inceptors:
    """What the pilot (or the test script) does this step; docs/conventions.md signs.

    ``stick_by_force``: the stick position follows ``stick_lb`` through the
    spring instead of ``stick_in``. ``computer_elevator_deg`` is a synthetic
    input straight into the analog computer (not through the stick).
    """

    stick_in: float = 0.0
    stick_lb: float = 0.0
    wheel_deg: float = 0.0
    pedal_in: float = 0.0
    throttle: float = 0.0
    pitch_trim_deg: float = 0.0
    computer_elevator_deg: float = 0.0
    stick_by_force: bool = False


class ScriptedPilot:
    """The scenario's ``[inputs]`` signals as a pilot (throttle is an increment on trim).

    Channels the scenario leaves out stay at their constant; the returned
    :class:`Inceptors` object is reused from step to step. ``stick_g`` is a
    stick input in g of the model's steady normal acceleration: the stick
    moves ``stick_g`` x ``in_per_g`` inches (the feel's Table II gradient), so
    one input file asks every configuration for the same manoeuvre.
    """

    CHANNELS = ("computer_elevator_deg", "stick_in", "stick_lb", "stick_g", "wheel_deg",
                "pedal_in", "throttle", "pitch_trim_deg")

    def __init__(self, scenario: Scenario, throttle_trim: float,
                 in_per_g: float | None = None) -> None:
        if "stick_g" in scenario.inputs and not (in_per_g and math.isfinite(in_per_g)):
            raise VsimError(f"{scenario.path}: inputs.stick_g needs the feel's in/g; "
                            f"got {in_per_g!r}")
        self.moving = [(ch, scenario.inputs[ch]) for ch in self.CHANNELS if ch in scenario.inputs]
        self.throttle_trim = throttle_trim
        self.in_per_g = in_per_g
        self.inc = Inceptors(throttle=throttle_trim, stick_by_force="stick_lb" in scenario.inputs)
        self.signals: dict[str, float] = {}

    def step(self, t_s: float, obs: Mapping[str, float]) -> Inceptors:
        inc = self.inc
        for ch, sig in self.moving:
            v = sig(t_s)
            if ch == "throttle":
                inc.throttle = self.throttle_trim + v
            elif ch == "stick_g":
                inc.stick_in = self.in_per_g * v
            else:
                setattr(inc, ch, v)
        return inc


# ------------------------------------------------------------------ lateral slot

WHEEL_TO_AILERON = 20.0 / 60.0  # deg aileron per deg wheel: full wheel (60 deg) -> 20 deg
PEDAL_TO_RUDDER_DEG_PER_IN = 20.0 / 3.5  # full pedal (3.5 in) -> 20 deg rudder


class DirectLateralLaw:
    """Wheel -> aileron, pedals -> rudder, about the host's trim; no feedback.

    Right wheel must roll right; a positive aileron rolls left
    (docs/conventions.md), so the aileron is the negated wheel. Right pedal
    forward must yaw nose right; a positive rudder yaws nose left, so the
    rudder is the negated pedal.
    """

    def __init__(self, trim: Any) -> None:
        self.aileron_trim_rad = trim.aileron_rad
        self.rudder_trim_rad = trim.rudder_rad
        self.signals: dict[str, float] = {}
        self._cmd = (self.aileron_trim_rad, self.rudder_trim_rad)

    def frame(self, inc: Any, n_steps: int) -> None:
        ail = self.aileron_trim_rad - WHEEL_TO_AILERON * inc.wheel_deg * DEG2RAD
        rud = self.rudder_trim_rad - PEDAL_TO_RUDDER_DEG_PER_IN * inc.pedal_in * DEG2RAD
        self._cmd = (ail, rud)

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]:
        return self._cmd

    def step(self, meas: Mapping[str, float], inc: Any, t_s: float) -> tuple[float, float]:
        self.frame(inc, 1)
        return self._cmd


def _direct_lateral(scenario: Scenario, host: Any, trim: Any, dt_s: float) -> DirectLateralLaw:
    return DirectLateralLaw(trim)


def _feedback_lateral(scenario: Scenario, host: Any, trim: Any, dt_s: float) -> Any:
    # imported here: the lateral response-feedback law is its own module (vsim/vss/feedback.py)
    from vsim.vss.lateral_setup import feedback_law_factory

    return feedback_law_factory(scenario, host, trim, dt_s)


#: name -> factory(scenario, host, trim, dt_s) of the lateral-law slot.
LATERAL_LAWS: dict[str, Callable[..., Any]] = {
    "direct": _direct_lateral,
    "feedback": _feedback_lateral,
}


# ------------------------------------------------------------------ the host

def make_host(aircraft: str, dt_s: float | None) -> Any:
    """``LinearHost`` for ``"linear"``, else the JSBSim :class:`vsim.host.jsbsim_host.Host`.

    What JSBSim prints while it loads the model is kept off the terminal
    (:func:`vsim.host.model.captured_stdout`); its errors still raise.
    """
    if aircraft == "linear":
        from vsim.host.linear_host import LinearHost

        return LinearHost("linear", dt_s or 1.0 / 120.0)
    from vsim.host.jsbsim_host import Host
    from vsim.host.model import captured_stdout

    with captured_stdout():
        return Host(aircraft, dt_s) if dt_s else Host(aircraft)


# ------------------------------------------------------------------ signals

_Q = ("theta_deg", "q_deg_s", "alpha_deg", "n_z_g", "vt_fps", "gamma_deg", "h_dot_fps")
_HOST_LAT = ("beta_deg", "p_deg_s", "r_deg_s", "phi_deg")
# MODEL_OUTPUTS positions and scales giving the _Q quantities, and the host measurements
# (vsim.core.flight.MEASUREMENTS names) giving _Q + _HOST_LAT
_MODEL_ORDER = np.array([0, 1, 3, 2, 6, 4, 5])
_MODEL_SCALE = np.array([RAD2DEG, RAD2DEG, RAD2DEG, 1.0, 1.0, RAD2DEG, 1.0])
_HOST_MEAS = ("theta_rad", "q_rad_s", "alpha_rad", "n_z_g", "vt_fps", "gamma_rad", "h_dot_fps",
              "beta_rad", "p_rad_s", "r_rad_s", "phi_rad")
_HOST_SCALE = np.array([RAD2DEG, RAD2DEG, RAD2DEG, 1.0, 1.0, RAD2DEG, 1.0, RAD2DEG, RAD2DEG,
                        RAD2DEG, RAD2DEG])
BASE_SIGNALS = (
    [f"model/{q}" for q in _Q]
    + [f"host/{q}" for q in _Q + _HOST_LAT]
    + [f"error/{q}" for q in _Q]
    + ["pilot/stick_in", "pilot/stick_lb", "pilot/wheel_deg", "pilot/pedal_in",
       "pilot/throttle", "pilot/pitch_trim_deg", "pilot/computer_elevator_deg"]
    + ["surfaces/elevator_cmd_deg", "surfaces/elevator_deg", "surfaces/aileron_cmd_deg",
       "surfaces/aileron_deg", "surfaces/rudder_cmd_deg", "surfaces/rudder_deg"]
    + ["vss/engaged", "vss/k_theta", "vss/k_q", "vss/k_i", "vss/elevator_i_deg",
       "vss/elevator_ff_deg", "vss/elevator_fb_deg",
       "vss/model_elevator_deg", "vss/thrust_accel_fps2", "vss/host_throttle"]
    + ["world/north_ft", "world/east_ft", "world/h_ft", "world/h_agl_ft", "world/psi_deg"]
)


@dataclass(frozen=True)
class LongTarget:
    """The analog computer's model airplane: its name, stick gradients and (Ryan) model.

    ``model`` is None for a C-5A configuration (built with the scenario's
    derivative set); ``f_nsp_cps`` is the model's short-period frequency.
    """

    name: str
    stick_travel_in_per_g: float
    stick_force_lb_per_g: float
    f_nsp_cps: float
    model: Any = None


def _long_target(scenario: Scenario) -> LongTarget:
    """``[long] model``: a Table II configuration or a Ryan 92 case (docs/ryan92.md)."""
    lg = scenario.long
    if getattr(lg, "model", "c5a") == "ryan92":
        from vsim.core.modes import longitudinal_modes
        from vsim.targets.ryan92 import emulation_target

        model = emulation_target(lg.case)[0]
        sp = [m for m in longitudinal_modes(model) if m.name == "short_period"]
        f_nsp = sp[0].omega_n_rad_s / (2.0 * math.pi) if sp else math.nan
        return LongTarget(lg.config, lg.stick_in_per_g, lg.stick_lb_per_g, f_nsp, model)
    from vsim.targets.c5a import long_config

    cfg = long_config(lg.config)
    return LongTarget(cfg.name, cfg.stick_travel_in_per_g, cfg.stick_force_lb_per_g,
                      cfg.f_nsp_cps)


#: Outer-frame rate of a scenario with an ILS task when its file names none, Hz: the
#: pilot and the task need no more (his delay is 0.25 s, his crossover under 2.5 rad/s).
TASK_FRAME_HZ = 30.0


def frame_steps(scenario: Scenario, dt_s: float) -> int:
    """Host steps per outer frame: ``[scenario] frame_hz`` against the host rate.

    Default: :data:`TASK_FRAME_HZ` with an ILS task, else every host step (scripted
    test inputs are applied at the host rate).
    """
    host_hz = 1.0 / dt_s
    hz = scenario.frame_hz
    if hz is None:
        hz = TASK_FRAME_HZ if getattr(scenario, "task", None) is not None else host_hz
    n = max(1, round(host_hz / hz))
    if abs(n * hz / host_hz - 1.0) > 1e-6:
        allowed = ", ".join(f"{host_hz / k:g}" for k in range(1, 13) if host_hz / k >= 1.0)
        raise VsimError(
            f"{scenario.path}: scenario.frame_hz = {hz:g}: must divide the host rate "
            f"{host_hz:g} Hz; allowed {allowed}"
        )
    return n


def prepare(scenario: Scenario, host: Any = None, pilot: Any = None, lateral: Any = None) -> Setup:
    """Trim the host, build model, feel, gains, laws and pilot for ``scenario``."""
    from vsim.targets.c5a import long_config
    from vsim.targets.longitudinal import c5a_longitudinal

    if host is None:
        if scenario.aircraft != "linear":
            from vsim.host.model import find_aircraft

            try:  # an unknown name: say which file and field gave it
                find_aircraft(scenario.aircraft)
            except VsimError as exc:
                raise VsimError(f"{scenario.path}: host.aircraft = {scenario.aircraft!r}: "
                                f"{exc} (or \"linear\")") from None
        host = make_host(scenario.aircraft, scenario.dt_s)
    if getattr(scenario, "task", None) is not None:  # ILS task: trim in its steady wind
        from vsim.task.slot import apply_wind

        apply_wind(host, scenario)
    trim = host.trim(scenario.flight_condition())
    dt_s = host.dt_s
    n_frame = frame_steps(scenario, dt_s)
    cfg = _long_target(scenario)
    model = cfg.model or c5a_longitudinal(long_config(cfg.name),
                                          derivatives=scenario.long.derivatives)
    feel = elevator_feel(model, cfg.stick_travel_in_per_g, cfg.stick_force_lb_per_g,
                         kind=scenario.long.feel, vt_ref_fps=trim.vt_fps)
    host_lin = host.linearize()
    host.reset()
    gains = design_pitch_gains(
        host_lin, dt_s,
        max_crossover_rad_s=scenario.long.max_crossover_rad_s,
        phase_margin_min_deg=scenario.long.phase_margin_min_deg,
        gain_margin_min_db=scenario.long.gain_margin_min_db,
        integral_ratio=4.0 if scenario.long.integral else None,
    )
    ff = design_feedforward(model, host_lin) if scenario.long.feedforward else None
    engine = throttle_thrust_filter(host_lin)
    law = PitchFollowingLaw(gains, trim.elevator_rad, dt_s)
    if lateral is None:
        if scenario.lat.law not in LATERAL_LAWS:
            raise VsimError(
                f"{scenario.path}: lat.law = {scenario.lat.law!r}: allowed "
                f"{', '.join(LATERAL_LAWS)}"
            )
        lateral = LATERAL_LAWS[scenario.lat.law](scenario, host, trim, dt_s)
    # the ILS task (vsim.task.slot)
    if pilot is None and getattr(scenario, "task", None) is not None:
        from vsim.task.slot import runner_pilot

        pilot = runner_pilot(scenario, host, trim, model, feel, dt_s * n_frame)
    pilot = pilot or ScriptedPilot(scenario, trim.throttle, feel.in_per_g)
    trim_dict = trim.as_dict() if hasattr(trim, "as_dict") else dict(vars(trim))
    meta = {
        "scenario": scenario.path,
        "scenario_name": scenario.name,
        "long": cfg.name,
        "long_f_nsp_cps": cfg.f_nsp_cps,
        "long_derivatives": scenario.long.derivatives,
        "long_model": getattr(scenario.long, "model", "c5a"),
        "lat_model": getattr(scenario.lat, "model", "c5a"),
        "lat": scenario.lat.config,
        "lat_law": scenario.lat.law,
        "aircraft": scenario.aircraft,
        "seed": scenario.seed,
        "dt_s": dt_s,
        "frame_steps": n_frame,
        "log_dt_s": dt_s * n_frame,
        "vsim_version": __version__,
        "duration_s": scenario.duration_s,
        "input_kind": scenario.input_kind,
        "input_end_s": scenario.input_end_s(),
        "inputs": scenario.input_specs,
        "gains": gains.as_dict(),
        "feedforward": bool(ff is not None),
        "feel": {
            "kind": feel.kind, "in_per_g": feel.in_per_g, "lb_per_g": feel.lb_per_g,
            "lb_per_in": feel.lb_per_in, "model_elevator_deg_per_in": feel.rad_per_in * RAD2DEG,
            "model_nz_g_per_rad_short_period": feel.nz_per_rad,
        },
        "trim": {k: v for k, v in trim_dict.items() if isinstance(v, int | float | str | bool)},
        "engage_s": scenario.long.engage_s,
        # so that `vsim report` rebuilds the recording at the scenario's rate
        "recording_rate_hz": scenario.recording_rate_hz,
    }
    if getattr(lateral, "gains_source", None):
        meta["lat_gains"] = lateral.gains_source
    if getattr(lateral, "gains_file", None):  # the gains file read: path, sha256 of its text
        meta["lat_gains_file"] = lateral.gains_file
    if getattr(lateral, "table_i", None):  # the lateral gains' calibration (report Table I)
        meta["table_i"] = lateral.table_i
    if getattr(scenario, "task", None) is not None:  # the air the ILS task is flown in
        from dataclasses import asdict

        from vsim.task.spec import WindSpec

        meta["wind"] = asdict(scenario.wind or WindSpec())
    if hasattr(pilot, "meta"):  # the ILS pilot's adapted gains and the task
        meta["pilot"] = pilot.meta
        if "ils" in pilot.meta:  # runway and beams in the logged world frame
            meta["ils"] = pilot.meta["ils"]
    meta["thrust_per_throttle_lbf"] = float(np.asarray(engine.dcgain()).squeeze())
    return Setup(host, trim, model, feel, law, gains, engine, ff, lateral, pilot, dt_s, meta,
                 n_frame)


def _signal_names(setup: Setup) -> list[str]:
    names = list(BASE_SIGNALS)
    for key in getattr(setup.lateral, "signals", {}):
        if key not in names:
            names.append(key)
    for key in getattr(setup.pilot, "signals", {}):
        full = key if "/" in key else f"pilot/{key}"
        if full not in names:
            names.append(full)
    return names


_COMPUTER_OUT = MODEL_OUTPUTS + ("thrust_accel_fps2", "elevator_ff_rad")


def _signals_from_raw(
    raw: np.ndarray, meas_names: tuple[str, ...], extra: list[str], gains: Any
) -> dict[str, np.ndarray]:
    """Named signals (docs/architecture.md) from the raw per-step rows."""
    nm, nc = len(meas_names), len(_COMPUTER_OUT)
    h = {n: raw[:, i] for i, n in enumerate(meas_names)}
    c = {n: raw[:, nm + i] for i, n in enumerate(_COMPUTER_OUT)}
    r = {n: raw[:, nm + nc + i] for i, n in enumerate(RAW)}
    model = {
        "theta_deg": (r["theta0_rad"] + c["theta_rad"]) * RAD2DEG,
        "q_deg_s": c["q_rad_s"] * RAD2DEG,
        "alpha_deg": (r["alpha0_rad"] + c["alpha_rad"]) * RAD2DEG,
        "n_z_g": c["n_z_g"],
        "vt_fps": r["vt0_fps"] + c["dV_fps"],
        "gamma_deg": (r["gamma0_rad"] + c["gamma_rad"]) * RAD2DEG,
        "h_dot_fps": r["hdot0_fps"] + c["h_dot_fps"],
    }
    host = {
        "theta_deg": h["theta_rad"] * RAD2DEG, "q_deg_s": h["q_rad_s"] * RAD2DEG,
        "alpha_deg": h["alpha_rad"] * RAD2DEG, "n_z_g": h["n_z_g"], "vt_fps": h["vt_fps"],
        "gamma_deg": h["gamma_rad"] * RAD2DEG, "h_dot_fps": h["h_dot_fps"],
        "beta_deg": h["beta_rad"] * RAD2DEG, "p_deg_s": h["p_rad_s"] * RAD2DEG,
        "r_deg_s": h["r_rad_s"] * RAD2DEG, "phi_deg": h["phi_rad"] * RAD2DEG,
    }
    ones = np.ones(raw.shape[0])
    out: dict[str, np.ndarray] = {}
    out.update({f"model/{q}": model[q] for q in _Q})
    out.update({f"host/{q}": host[q] for q in _Q + _HOST_LAT})
    out.update({f"error/{q}": model[q] - host[q] for q in _Q})
    for q in ("stick_in", "stick_lb", "wheel_deg", "pedal_in", "throttle", "pitch_trim_deg",
              "computer_elevator_deg"):
        out[f"pilot/{q}"] = r[q]
    for s in ("elevator", "aileron", "rudder"):
        out[f"surfaces/{s}_cmd_deg"] = r[f"{s}_cmd_rad"] * RAD2DEG
        out[f"surfaces/{s}_deg"] = h[f"{s}_rad"] * RAD2DEG
    out["vss/engaged"] = r["engaged"]
    out["vss/k_theta"] = gains.k_theta * ones
    out["vss/k_q"] = gains.k_q * ones
    out["vss/k_i"] = gains.k_i * ones
    out["vss/elevator_i_deg"] = r["i_rad"] * RAD2DEG
    out["vss/elevator_ff_deg"] = r["ff_rad"] * RAD2DEG
    out["vss/elevator_fb_deg"] = r["fb_rad"] * RAD2DEG
    out["vss/model_elevator_deg"] = r["model_elevator_rad"] * RAD2DEG
    out["vss/thrust_accel_fps2"] = c["thrust_accel_fps2"]
    out["vss/host_throttle"] = r["host_throttle"]
    out["world/north_ft"] = h["north_ft"]
    out["world/east_ft"] = h["east_ft"]
    out["world/h_ft"] = h["h_ft"]
    out["world/h_agl_ft"] = h["h_agl_ft"]
    out["world/psi_deg"] = h["psi_rad"] * RAD2DEG
    for i, name in enumerate(extra):
        out[name] = raw[:, nm + nc + len(RAW) + i]
    return out


def _getter(keys: list[str]) -> Callable[[Mapping[str, float]], tuple] | None:
    """The slot signals ``keys`` as a tuple, in one C call per step (None: no keys)."""
    from operator import itemgetter

    if not keys:
        return None
    if len(keys) == 1:
        key = keys[0]
        return lambda d: (d[key],)
    return itemgetter(*keys)


class _StepOnlyLateral:
    """A lateral-slot object with only ``step(meas, inc, t_s)``, in frames of one step."""

    def __init__(self, law: Any) -> None:
        self.law = law
        self.obs: Mapping[str, float] = {}
        self.inc: Any = None
        self.t_s = 0.0

    @property
    def signals(self) -> dict[str, float]:
        return getattr(self.law, "signals", {})

    def frame(self, inc: Any, n_steps: int) -> None:
        self.inc = inc

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]:
        return self.law.step(self.obs, self.inc, self.t_s)


#: The loops :func:`run` can fly: ``auto`` (compiled where supported) and ``python``.
ENGINES = ("auto", "python")

def run(
    scenario: Scenario, host: Any = None, pilot: Any = None, lateral: Any = None,
    setup: Setup | None = None, engine: str = "auto",
) -> TimeHistory:
    """Run ``scenario``; a failure inside the loop returns the partial history, incomplete.

    Two rate groups (docs/architecture.md, "two rate groups"): every outer frame
    (``Setup.frame_steps`` host steps) the host is read in full, the pilot
    moves the inceptors, the analog computer is solved for the frame, the
    safety pilot looks and a row is logged; every host step the VSS inner loop
    (pitch-following law, lateral response feedback) reads the host's
    feedback signals and commands the servos.

    Parameters
    ----------
    scenario : Scenario
    host, pilot, lateral : optional
        Objects for the host, pilot and lateral-law slots (default from the scenario).
    setup : Setup, optional
        A prepared setup (:func:`prepare`), e.g. to reuse a trimmed host.
    engine : {"auto", "python"}
        ``"auto"`` flies the ILS task's setups on the compiled loop
        (:mod:`vsim.sim.kernels.loop`, the same bits) and every other on this
        function's own; ``"python"`` flies every setup here (the reference).
    """
    if engine not in ENGINES:
        raise VsimError(f"run: engine {engine!r}: allowed {', '.join(ENGINES)}")
    from vsim.core.flight import MEASUREMENTS

    st = setup or prepare(scenario, host, pilot, lateral)
    host, trim, feel, law, dt_s = st.host, st.trim, st.feel, st.law, st.dt_s
    pilot_slot, lateral_slot = st.pilot, st.lateral
    n_in = int(st.frame_steps)
    if not (hasattr(lateral_slot, "frame") and hasattr(lateral_slot, "inner")):
        if n_in != 1:
            raise VsimError(
                f"{scenario.path}: the lateral law {type(lateral_slot).__name__} has no "
                "frame()/inner(): it runs only with scenario.frame_hz = the host rate"
            )
        lateral_slot = _StepOnlyLateral(lateral_slot)
    step_only = isinstance(lateral_slot, _StepOnlyLateral)
    dt_frame = dt_s * n_in
    n_frames = int(round(scenario.duration_s / dt_frame)) + 1
    lat_keys = list(getattr(lateral_slot, "signals", {}))
    pilot_keys = list(getattr(pilot_slot, "signals", {}))
    extra = [*lat_keys, *(k if "/" in k else f"pilot/{k}" for k in pilot_keys)]
    nm, nc = len(MEASUREMENTS), len(_COMPUTER_OUT)
    n_fin = min(nm, N_FINITE)
    n_cols = nm + nc + len(RAW) + len(extra)
    # the rows' values as raw doubles, not a list of float objects per frame: a 420 s
    # approach's 11,000 rows grew the process by 41 MiB as lists, 10 MiB as doubles
    rows = array("d")  # t_log gets a time when a row is complete
    t_log: list[float] = []
    events: list[Event] = []

    def event(t: float, kind: str, message: str = "") -> None:
        events.append(Event(float(t), kind, message))

    if hasattr(pilot_slot, "bind_events"):  # the ILS task's events go to the log
        pilot_slot.bind_events(event)
    computer = AnalogComputer(st.model, st.engine, st.feedforward, host.mass_slug, dt_s)
    u_m = np.zeros(2)
    throttle_cell = [trim.throttle]
    read_inner, command_surfaces, host_step = inner_io(host, throttle_cell)
    lat_frame, lat_inner = lateral_slot.frame, lateral_slot.inner
    lat_get, pilot_get = _getter(lat_keys), _getter(pilot_keys)
    inc_type: type | None = None
    inc_opt = (False, False, False)
    safety = SafetyPilot(scenario.safety.for_speed(trim.vt_fps), dt_frame)
    i_theta, i_q = MEASUREMENTS.index("theta_rad"), MEASUREMENTS.index("q_rad_s")
    i_beta, i_p, i_r = (MEASUREMENTS.index(n) for n in ("beta_rad", "p_rad_s", "r_rad_s"))
    i_phi, i_vt = MEASUREMENTS.index("phi_rad"), MEASUREMENTS.index("vt_fps")
    i_elev = MEASUREMENTS.index("elevator_rad")
    i_hagl, floor_ft = MEASUREMENTS.index("h_agl_ft"), GROUND_FLOOR_FT
    engage_s = scenario.long.engage_s - 1e-9
    direct_rad_per_in = scenario.long.direct_deg_per_in * DEG2RAD
    elev_trim, thr_trim = trim.elevator_rad, trim.throttle
    compliant = feel.compliant is not None
    rad_per_in, lb_per_in = feel.rad_per_in, feel.lb_per_in
    lo_in, hi_in = feel.fwd_limit_in, feel.aft_limit_in
    k_theta, k_q = st.gains.k_theta, st.gains.k_q
    law_command = law.command
    engaged = tripped = False
    ref = [0.0] * 5  # engage condition: theta, alpha, gamma, vt, h_dot of the host
    vt_model_fps = trim.vt_fps
    has_done = hasattr(pilot_slot, "done")
    has_disengage = hasattr(pilot_slot, "disengage_requested")
    t_s = 0.0
    compiled = None
    if engine == "auto":  # (a step-only lateral law is not one the kernels mirror)
        from vsim.sim.kernels import loop as kernel_loop

        if kernel_loop.supported(st, lateral_slot):
            compiled = kernel_loop.pack(st, scenario, computer, safety, n_frames, n_cols)
    clock = [0.0]
    wall0 = time.perf_counter()
    failure: str | None = None
    interrupted = False
    try:
        if compiled is not None:
            kernel_loop.fly(st, compiled, n_frames, dt_frame, event, t_log, clock,
                            str(st.meta["long"]), floor_ft)
        else:
            for k in range(n_frames):
                t_s = k * dt_frame
                m = host.read()
                ml = m.tolist()
                if not math.isfinite(sum(ml[:n_fin])):  # a NaN or inf anywhere propagates
                    raise VsimError(f"host state not finite at t = {t_s:.3f} s")
                if ml[i_hagl] <= floor_ft:  # flown into the ground: no flight to judge after
                    crash = ground_contact(t_s, ml[i_hagl], floor_ft)
                    event(t_s, "ground_contact", crash)
                    raise VsimError(crash)
                obs = dict(zip(MEASUREMENTS, ml, strict=False))
                inc = pilot_slot.step(t_s, obs)
                if type(inc) is not inc_type:  # optional attributes looked up once per class
                    inc_type = type(inc)
                    inc_opt = tuple(hasattr(inc, a) for a in
                                    ("stick_by_force", "pitch_trim_deg", "computer_elevator_deg"))
                if inc_opt[0] and inc.stick_by_force:
                    stick_in = feel.stick_from_force(inc.stick_lb)
                else:
                    stick_in = min(max(float(inc.stick_in), lo_in), hi_in)
                if k == 0 or (not engaged and not tripped and t_s >= engage_s):
                    ref = [obs["theta_rad"], obs["alpha_rad"], obs["gamma_rad"], obs["vt_fps"],
                           obs["h_dot_fps"]]
                    if not engaged and not tripped and t_s >= engage_s:
                        engaged = True
                        computer.reset()
                        event(t_s, "engage",
                              f"VSS engaged at trim, configuration {st.meta['long']}")
                if engaged and has_disengage and pilot_slot.disengage_requested:  # ILS task flare
                    engaged, tripped = False, True
                    event(t_s, "disengage", "safety pilot takes over at the flare (task)")
                trim_deg = inc.pitch_trim_deg if inc_opt[1] else 0.0
                comp_deg = inc.computer_elevator_deg if inc_opt[2] else 0.0
                gear = feel.rad_per_in_at(vt_model_fps) if compliant else rad_per_in
                de_model = gear * stick_in + (trim_deg + comp_deg) * DEG2RAD
                throttle = min(max(float(inc.throttle), 0.0), 1.0)
                throttle_cell[0] = throttle
                u0 = de_model if engaged else 0.0
                u_m[0] = u0
                u_m[1] = throttle - thr_trim
                y, th_js, q_js, ff_js = computer.frame(u_m, n_in)
                fault = model_state_fault(t_s, float(np.max(np.abs(computer.x))), ref[0] + y[0])
                if fault:  # the row is not logged: the run stops at its last good frame
                    raise VsimError(fault)
                dv_m, ff_rad = y[6], y[-1]
                vt_model_fps = ref[3] + dv_m  # the compliant feel's speed, used from the next frame
                if step_only:
                    lateral_slot.obs, lateral_slot.t_s = obs, t_s
                lat_frame(inc, n_in)
                theta0 = ref[0]
                direct_cmd = elev_trim + direct_rad_per_in * stick_in
                # --- first host step of the frame: logged, checked by the safety pilot
                th_err = th_js[0] - (ml[i_theta] - theta0)
                q_err = q_js[0] - ml[i_q]
                de_cmd = law_command(th_err, q_err, ff_rad) if engaged else direct_cmd
                ail_cmd, rud_cmd = lat_inner(0, ml[i_beta], ml[i_p], ml[i_r])
                if engaged:
                    reason = safety.check(ml[i_theta], ml[i_phi], ml[i_vt], th_err, de_cmd,
                                          ml[i_elev])
                    if reason:
                        engaged, tripped = False, True
                        event(t_s, "disengage", f"safety pilot: {reason}")
                        de_cmd = direct_cmd
                vals = [
                    stick_in, lb_per_in * stick_in, inc.wheel_deg, inc.pedal_in, inc.throttle,
                    trim_deg, comp_deg, de_cmd, ail_cmd, rud_cmd, 1.0 if engaged else 0.0,
                    ff_rad if engaged else 0.0,
                    k_theta * th_err + k_q * q_err if engaged else 0.0,
                    law.delta_i_rad if engaged else 0.0, u0, throttle, *ref,
                ]
                if lat_get is not None:
                    vals += lat_get(lateral_slot.signals)
                if pilot_get is not None:
                    vals += pilot_get(pilot_slot.signals)
                rows.extend(ml + y + vals)
                t_log.append(t_s)
                if has_done and pilot_slot.done:  # the ILS task ended (touchdown, go-around)
                    break
                if k == n_frames - 1:
                    break
                host.command(de_cmd, ail_cmd, rud_cmd, throttle)
                host_step()
                # --- the rest of the frame: the inner loop alone
                for j in range(1, n_in):
                    theta, q, beta, p, r = read_inner()
                    if engaged:
                        de_cmd = law_command(th_js[j] - (theta - theta0), q_js[j] - q, ff_js[j])
                    ail_cmd, rud_cmd = lat_inner(j, beta, p, r)
                    command_surfaces(de_cmd, ail_cmd, rud_cmd)
                    host_step()
                computer.advance()
    except (KeyboardInterrupt, Exception) as exc:  # the partial history is the evidence
        if compiled is not None:
            t_s = clock[0]
        interrupted = isinstance(exc, KeyboardInterrupt)  # the user's stop: passed on below
        failure = (f"interrupted at t = {t_s:.3f} s (Ctrl-C)" if interrupted
                   else f"stopped at t = {t_s:.3f} s: {type(exc).__name__}: {exc}")
        event(t_s, "failure", failure)
    meta = dict(st.meta)
    meta["wall_s"] = time.perf_counter() - wall0
    meta["loop"] = "compiled" if compiled is not None else "python"  # vsim.sim.kernels.loop or here
    n_rows = len(t_log)
    if compiled is not None:
        raw = compiled["log"][:n_rows]
    else:
        del rows[n_rows * n_cols:]  # a row cut short by an error is not kept
        raw = np.frombuffer(rows, dtype=float).reshape(n_rows, n_cols)
    signals = _signals_from_raw(raw, MEASUREMENTS, extra, st.gains)
    # the lateral model for the same inputs, as CAL computed it for seed 001 Figs. 15-19
    ref, meta["lateral_reference"] = lateral_reference(
        signals, lateral_slot, isinstance(pilot_slot, ScriptedPilot), n_in, dt_s)
    signals.update(ref)
    th = TimeHistory(np.array(t_log, dtype=float), signals, events, meta, failure is None,
                     failure)
    if interrupted:
        raise RunInterrupted(th)
    return th


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run`: still a KeyboardInterrupt, carrying the history so far.

    ``history`` is marked incomplete (its ``failure`` says when); ``saved_to`` is the
    run folder :func:`vsim.outputs.run_folder.run_scenario_to_dir` wrote it into before
    passing the stop on, ``missing`` the outputs a second stop, while they were written, left out.
    """

    def __init__(self, history: TimeHistory, saved_to: Path | None = None,
                 missing: tuple[str, ...] = ()) -> None:
        super().__init__(history.failure or "interrupted while writing the outputs (Ctrl-C)")
        self.history = history
        self.saved_to = saved_to
        self.missing = tuple(missing)

    def __reduce__(self) -> tuple:  # across a process (a Dask worker): rebuilt from all three
        return (type(self), (self.history, self.saved_to, self.missing))
