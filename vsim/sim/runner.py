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
After a run with the response-feedback law, the lateral target model is computed
for the same inputs and the gust the host felt (``gust/``, logged a frame) and added
as ``model/`` and ``error/`` beta, p, r, phi (:mod:`vsim.targets.lateral_reference`).

The slots (:mod:`vsim.sim.slots`): the pilot slot (:class:`~vsim.sim.slots.PilotSlot`;
default :class:`~vsim.sim.slots.ScriptedPilot`, the ILS task's
:class:`~vsim.task.slot.IlsPilot` when the scenario has a task) and the lateral-law
slot (:class:`~vsim.sim.slots.LateralSlot`, built by a factory in :data:`LATERAL_LAWS`
called as ``factory(scenario, host, trim, dt_s)``; default ``direct``). The host fills
:class:`vsim.host.protocol.HostSlot`. One loop flies every run
(:mod:`vsim.sim.kernels.loop`).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

import vsim.core.lean_imports  # noqa: F401  (before scipy's first import: 0.4 s less)
from vsim import __version__
from vsim.core.errors import ConfigError, VsimError
from vsim.core.flight import MEASUREMENTS
from vsim.core.history import Event, TimeHistory
from vsim.core.run_meta import FeelMeta, RunMeta
from vsim.core.runfolder import pass_on, signals_held
from vsim.core.units import G_FPS2, RAD2DEG
from vsim.host.balanced_trim import trim_balanced
from vsim.host.jsbsim_host import Host as JsbsimHost
from vsim.host.protocol import ForceControlHost, HostSlot, missing_members
from vsim.sim.frame import (
    COMPUTER_EXTRA,
    MODEL_OUTPUTS,
    RAW,
    AnalogComputer,
    Setup,
    throttle_thrust_filter,
)
from vsim.sim.kernels import loop as kernel_loop
from vsim.sim.scenario import Scenario
from vsim.sim.slots import PilotSlot, ScriptedPilot, lateral_slot, wing_leveler_meta
from vsim.targets.lateral_reference import (
    CLOSED_LOOP_WINDOW_S,
    GUST_SIGNALS,
    lateral_reference,
    restart_frames,
)
from vsim.vss.direct import DirectLateralLaw
from vsim.vss.feedback import ResponseFeedback
from vsim.vss.feel import elevator_feel
from vsim.vss.following import (
    PitchFollowingLaw,
    design_pitch_gains,
    euler_pitch_rates,
    feedforward_matrices,
    pack_turn_table,
    turn_coupling_gains,
    turn_gains,
)
from vsim.vss.lateral_setup import feedback_law_factory
from vsim.vss.safety import SafetyPilot

log = logging.getLogger(__name__)

# ------------------------------------------------------------------ lateral slot

def _direct_lateral(scenario: Scenario, host: Any, trim: Any, dt_s: float) -> DirectLateralLaw:
    return DirectLateralLaw(trim)


def _feedback_lateral(scenario: Scenario, host: Any, trim: Any, dt_s: float) -> Any:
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
    from vsim.host.linear_host import LINEAR_AIRCRAFT, LinearHost

    if aircraft in LINEAR_AIRCRAFT:  # "linear_dlc": with force controls (six_dof mode)
        return LinearHost(aircraft, dt_s or 1.0 / 120.0)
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
    + ["host/theta_dot_deg_s"]  # the Euler pitch rate error/q_deg_s is judged against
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
    """The analog computer's model airplane: its key, stick gradients and model.

    ``name`` is the row's key (vsim.targets.registry); ``f_nsp_cps`` the model's
    short-period frequency; the stick gradients are the target's, or the
    scenario's for a target that gives none.
    """

    name: str
    stick_travel_in_per_g: float
    stick_force_lb_per_g: float
    f_nsp_cps: float
    model: Any = None
    zeta_sp: float = float("nan")


def _long_target(scenario: Scenario) -> LongTarget:
    """``[long] target``: any target file's longitudinal axis (docs/targets.md)."""
    from vsim.targets.registry import long_model_for_key

    lg = scenario.long
    m = long_model_for_key(lg.config, lg.derivatives, lg.target or lg.model)
    stick_in = m.stick_in_per_g if m.stick_in_per_g is not None else lg.stick_in_per_g
    stick_lb = m.stick_lb_per_g if m.stick_lb_per_g is not None else lg.stick_lb_per_g
    return LongTarget(m.key, stick_in, stick_lb, m.f_nsp_cps, m.matrices, m.zeta_sp)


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
        hz = TASK_FRAME_HZ if scenario.task is not None else host_hz
    if not _divides(hz, host_hz):
        raise VsimError(
            f"{scenario.path}: scenario.frame_hz = {hz:g}: must divide the host rate "
            f"{host_hz:g} Hz; allowed {', '.join(allowed_frame_rates(host_hz))} (the host "
            "rate over a whole number)"
        )
    return max(1, round(host_hz / hz))


def _divides(hz: float, host_hz: float) -> bool:
    """Whether ``hz`` is the host rate over a whole number (to 1e-6 of it)."""
    n = max(1, round(host_hz / hz))
    return abs(n * hz / host_hz - 1.0) <= 1e-6


def allowed_frame_rates(host_hz: float, most: int = 12) -> list[str]:
    """The outer-frame rates to offer, Hz, as printed: ``host_hz / k`` for k = 1..``most``
    (at least 1 Hz) whose printed text is itself accepted (:func:`_divides`).

    120 Hz gives 120, 60, 40, 30, 24, 20, 15, 12, 10.9091, 10: 17.1429 (120/7) and 13.3333 (120/9)
    are left out, since those texts, typed back, miss the rate by more than 1e-6.
    """
    texts = (f"{host_hz / k:g}" for k in range(1, most + 1) if host_hz / k >= 1.0)
    return [t for t in texts if _divides(float(t), host_hz)]


def prepare(scenario: Scenario, host: Any = None, pilot: Any = None, lateral: Any = None) -> Setup:
    """Trim the host, build model, feel, gains, laws and pilot for ``scenario``."""
    t0 = time.perf_counter()
    own_host = host is None  # a caller's host (calibration, tests) linearizes itself
    if not own_host:  # what the set-up asks of it, before any is asked
        _check_host(host, str(scenario.path))
    else:
        if scenario.aircraft not in ("linear", "linear_dlc"):
            from vsim.host.model import find_aircraft

            try:  # an unknown name: say which file and field gave it
                find_aircraft(scenario.aircraft)
            except VsimError as exc:
                raise VsimError(f"{scenario.path}: host.aircraft = {scenario.aircraft!r}: "
                                f"{exc} (or \"linear\", \"linear_dlc\")") from None
        host = make_host(scenario.aircraft, scenario.dt_s)
        log.debug(f"host {scenario.aircraft} loaded in {time.perf_counter() - t0:.2f} s "
                  f"(step {host.dt_s:.6g} s)")
    if scenario.task is not None:  # ILS task: trim in its steady wind
        from vsim.task.slot import apply_wind

        apply_wind(host, scenario)
    # first: an untrimmable run says so. A caller's host too, as a fresh one would (the
    # same bits: tests/test_lin_cache.py), unless it balanced at this condition itself
    trim = trim_balanced(host, scenario.flight_condition())
    log.debug(f"host trimmed: {_trim_text(trim)}")
    lateral_trim = _lateral_trim(scenario, host, pilot, lateral)
    dt_s = host.dt_s
    n_frame = frame_steps(scenario, dt_s)
    cfg = _long_target(scenario)
    model = cfg.model
    feel = elevator_feel(model, cfg.stick_travel_in_per_g, cfg.stick_force_lb_per_g,
                         kind=scenario.long.feel, vt_ref_fps=trim.vt_fps)
    host_lin = _host_linearization(host, own_host)
    gains = design_pitch_gains(
        host_lin, dt_s,
        max_crossover_rad_s=scenario.long.max_crossover_rad_s,
        phase_margin_min_deg=scenario.long.phase_margin_min_deg,
        gain_margin_min_db=scenario.long.gain_margin_min_db,
        integral_ratio=4.0 if scenario.long.integral else None,
    )
    log.debug(f"pitch gains designed: {_gains_text(gains)}")
    _check_feasible(scenario, model, gains, host_lin, trim, host,
                    pilot is None and lateral is None)
    six = _six_dof_design(scenario, host, trim, host_lin, gains, dt_s * n_frame)
    # six_dof: the explicit feedforward (the analog computer's) replaces the pitch one
    ff = (feedforward_matrices(model, host_lin) if scenario.long.feedforward and six is None
          else None)
    engine = throttle_thrust_filter(host_lin)
    on = ff is not None or six is not None
    turn = (*turn_gains(host_lin), G_FPS2 / trim.vt_fps) if on else None
    coupling = (turn_coupling_gains(host_lin, host.inertia_ratio_pr)
                if turn is not None and scenario.long.turn_coupling else None)
    law = PitchFollowingLaw(gains, trim.elevator_rad, dt_s, turn, coupling,
                            _turn_table(scenario, host) if turn is not None else None)
    if lateral is None:
        lateral = _lateral_law(scenario, host, trim, dt_s, host_lin, six)
    follow = _explicit_follower(scenario, six, lateral, host_lin, dt_s, dt_s * n_frame)
    if six is not None and follow is not None:
        six = replace(six, lateral=follow)
    # the ILS task (vsim.task.slot)
    if pilot is None and scenario.task is not None:
        from vsim.task.slot import runner_pilot

        pilot = runner_pilot(scenario, host, trim, model, feel, dt_s * n_frame)
    pilot = pilot or ScriptedPilot(scenario, trim.throttle, feel.in_per_g)
    _check_slots(host, pilot, str(scenario.path))
    meta = _run_meta(scenario, cfg, trim, feel, gains, engine, ff, lateral, pilot, dt_s,
                     n_frame)
    if six is not None:
        meta = replace(meta, feedforward=True, six_dof=six.as_dict())
    elif follow is not None:  # pitch mode's explicit follower design, for the record
        meta = replace(meta, lateral_follow=follow.as_dict())
    if follow is not None:
        meta = replace(meta, lateral_in_loop=True)
    log.debug(f"setup ready in {time.perf_counter() - t0:.2f} s")
    return Setup(host, trim, model, feel, law, gains, engine, ff, lateral, pilot, dt_s, meta,
                 n_frame, lateral_trim=lateral_trim, six_dof=six,
                 lateral_follow=follow if six is None else None)


def _host_linearization(host: Any, own_host: bool) -> Any:
    """The host's linear model about its trim, as matrices and names.

    A JSBSim host that :func:`prepare` made is linearized on a fresh host of its own,
    cached (:func:`vsim.host.lin_cache.run_linearization`): the run's host stays as its
    trim left it, so a run flies the same bits whether the matrices were measured or
    read, and needs no reset (a re-trim) after. A host a caller passed in linearizes
    itself and is reset, as before (calibration and tests hold to those bits).
    Matrices and names (vsim.core.statespace): the run's designs are cached, so a run
    designed before never imports python-control (docs/outputs.md, fixed cost).
    """
    if own_host and isinstance(host, JsbsimHost):  # not the linear stand-in
        from vsim.host.lin_cache import run_linearization

        return run_linearization(host)
    host_lin = host.linearize_matrices()
    host.reset()
    return host_lin


def _trim_text(trim: Any) -> str:
    """The trim's values a reader checks, in one line (docs/conventions.md signs)."""
    return (f"vt {trim.vt_fps:.1f} ft/s, alpha {trim.alpha_deg:.2f} deg, theta "
            f"{trim.theta_deg:.2f} deg, gamma {trim.gamma_deg:.2f} deg, elevator "
            f"{trim.elevator_rad * RAD2DEG:.2f} deg, throttle {trim.throttle:.3f}, thrust "
            f"{trim.thrust_lbf:.0f} lbf, flaps {trim.flaps_deg:g} deg")


def _gains_text(gains: Any) -> str:
    """The pitch-following gains and their margins, in one line."""
    return (f"k_theta {gains.k_theta:.4g}, k_q {gains.k_q:.4g}, k_i {gains.k_i:.4g}, "
            f"crossover {gains.crossover_rad_s:.2f} rad/s, phase margin "
            f"{gains.phase_margin_deg:.1f} deg, gain margin {gains.gain_margin_db:.1f} dB "
            f"({gains.method})")


def _turn_table(scenario: Scenario, host: Any) -> np.ndarray | None:
    """``[long] turn_trims``: the host's steady-turn elevator table, packed for the law.

    Measured by JSBSim's turn trim on a host of its own and cached
    (:func:`vsim.host.turn_trims.run_turn_trims`); None when the scenario does not ask.
    """
    if not scenario.long.turn_trims:
        return None
    if not isinstance(host, JsbsimHost):
        raise ConfigError(f"{scenario.path}: long.turn_trims = true: needs a JSBSim host "
                          f"(host.aircraft = {scenario.aircraft!r} has no turn trim)")
    from vsim.host.turn_trims import run_turn_trims

    try:
        table = run_turn_trims(host, scenario.flight_condition())
    except VsimError as exc:  # a speed of the grid the host does not trim at: the option's
        raise ConfigError(f"{scenario.path}: long.turn_trims = true: {exc}; allowed where "
                          "the host trims wings level over the grid's speeds, or "
                          "long.turn_trims = false") from None
    return pack_turn_table(np.radians(table.phi_deg), table.vt_fps, table.elevator_rad)


def _lateral_trim(scenario: Scenario, host: Any, pilot: Any, lateral: Any) -> Any:
    """The host's lateral trim schedule for a run whose lateral match is closed loop.

    Measured (65 JSBSim trims, about 2 s) when the scenario's ILS pilot model flies a
    JSBSim host through the response-feedback law: the pilot holds the host's own trim
    with a standing wheel that the model airplane must not be fed
    (:mod:`vsim.host.trim_schedule`). None otherwise (pitch mode's explicit follower
    flies the model in the loop; no replay to correct): a scripted run's inputs are the
    manoeuvre's, and the linear stand-in's trim does not move with power.
    """
    from vsim.sim.scenario import vss_lateral_of

    if (scenario.task is None or pilot is not None or lateral is not None
            or scenario.lat.law != "feedback" or not isinstance(host, JsbsimHost)):
        return None
    if scenario.vss_mode != "six_dof" and vss_lateral_of(scenario) == "explicit":
        return None  # the model flies in the loop, trimmed with the host (not replayed)
    from vsim.host.trim_schedule import run_trim_schedule

    try:
        return run_trim_schedule(host, scenario.flight_condition())
    except VsimError as exc:  # a host that trims at its condition but not across the grid
        log.warning(
            f"{scenario.path}: the lateral match is fed the pilot's whole wheel and pedal: "
            f"{exc}")
        return None


def trim_inceptors(schedule: Any, law: Any, signals: dict[str, np.ndarray]
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """The wheel and pedal of each row that hold the host's trim at its throttle and speed.

    The host's trim surfaces (``schedule``) at the row's throttle and airspeed, less
    those at the first row (where the law engaged, the model's trim), through the law's
    feed-forward inverted (:meth:`vsim.vss.feedback.ResponseFeedback.inceptors_for_surfaces`).

    Returns
    -------
    (wheel_deg, pedal_in) or None
        None without a schedule, a law that inverts its feed-forward, or rows.
    """
    if schedule is None or not isinstance(law, ResponseFeedback):
        return None
    thr = np.asarray(signals.get("pilot/throttle", ()), float)
    if not thr.size:
        return None
    ail, rud = schedule.surfaces(thr, signals["host/vt_fps"])
    return law.inceptors_for_surfaces(ail - ail[0], rud - rud[0])


def _six_dof_design(scenario: Scenario, host: Any, trim: Any, host_lin: Any, gains: Any,
                    dt_frame_s: float) -> Any:
    """``[vss] mode = "six_dof"``: the force controls' design (None in pitch mode).

    Raises
    ------
    VsimError
        One line when the host has no force controls.
    """
    if scenario.vss_mode != "six_dof":
        return None
    from vsim.vss import gain_design
    from vsim.vss.six_dof_law import design_six_dof

    limits = dict(host.force_servos)
    if not {"dlc", "sideforce"} <= set(limits) or missing_members(host, ForceControlHost):
        raise VsimError(
            f"{scenario.path}: vss.mode = \"six_dof\": host {scenario.aircraft!r} has no "
            "force controls (direct-lift flaps, side-force surfaces); allowed with a host "
            "that has them (linear_dlc, B26-DLC), or vss.mode = \"pitch\"")
    lat = scenario.lat
    y_beta_model = float(gain_design.target_model(lat.config, target=lat.target or None).A[0, 0])
    curve = thrust = None  # the linear stand-in's flap and thrust are linear
    if isinstance(host, JsbsimHost):  # a JSBSim host's are not: measured, cached
        from vsim.host.flap_curve import run_flap_curve
        from vsim.host.thrust_curve import run_thrust_curve

        c = run_flap_curve(host, scenario.flight_condition(), limits["dlc"].travel_rad)
        curve = (c.deflection_rad, c.increments)
        tc = run_thrust_curve(host, scenario.flight_condition(), trim.throttle)
        thrust = (tc.throttle, tc.thrust_lbf, tc.throttle_trim)
    brake = host.speed_brake  # B26-DLC's drag petals, else None
    if brake is not None:  # their drag at the trim (the host is trimmed at the run's)
        brake = (brake, host.speed_brake_drag_lbf())
    return design_six_dof(host_lin, gains, trim.vt_fps, dt_frame_s, limits, y_beta_model,
                          flap_curve=curve, thrust_curve=thrust, speed_brake=brake)


def _lateral_law(scenario: Scenario, host: Any, trim: Any, dt_s: float, host_lin: Any,
                 six: Any) -> Any:
    """The scenario's lateral law; in six_dof the response feedback is designed on the
    host with its side-force loop closed (vsim.vss.six_dof_law.side_force_closed)."""
    if scenario.lat.law not in LATERAL_LAWS:
        raise VsimError(
            f"{scenario.path}: lat.law = {scenario.lat.law!r}: allowed "
            f"{', '.join(LATERAL_LAWS)}"
        )
    factory = LATERAL_LAWS[scenario.lat.law]
    if factory is not _feedback_lateral:
        return factory(scenario, host, trim, dt_s)
    closed = None
    if six is not None:
        from vsim.vss.six_dof_law import side_force_closed

        closed = side_force_closed(host_lin, six.k_side_force)
    # a design at the run's start is made on prepare's linearization, not the host's again
    return feedback_law_factory(scenario, host, trim, dt_s, host_lin=closed,
                                design_lin=host_lin)


def _explicit_follower(scenario: Scenario, six: Any, lateral: Any, host_lin: Any,
                       dt_s: float, dt_frame_s: float) -> Any:
    """``[vss] lateral = "explicit"``: the explicit lateral follower
    (vsim.vss.lateral_follow), flown around the response feedback's wheel path; None
    with ``"response"`` (pitch mode's default).

    six_dof's commands aileron, rudder and side force; pitch mode's (a host without side
    force, the classic B26) aileron and rudder, the inverse the 2 x 2 of p-dot and r-dot.
    Only for the compiled response feedback (``[lat] law = "feedback"``): its wheel path
    and target are the model's. In six_dof another lateral law keeps its own commands;
    in pitch mode asking for the follower with another law is the user's error.

    Raises
    ------
    VsimError
        One line: a design the host cannot fly, or (pitch mode) no feedback law.
    """
    from vsim.sim.scenario import vss_lateral_of
    from vsim.vss.feedback import ResponseFeedback

    if vss_lateral_of(scenario) != "explicit":
        return None
    if type(lateral) is not ResponseFeedback or lateral.target is None:
        if six is None:
            raise VsimError(f"{scenario.path}: vss.lateral = \"explicit\": flies the "
                            f"feedback law's wheel path (lat.law = {scenario.lat.law!r}); "
                            "allowed with lat.law = \"feedback\", or vss.lateral = "
                            "\"response\"")
        return None
    from vsim.core.errors import DesignError
    from vsim.vss.lateral_follow import COMMANDS, TWO_COMMANDS, design_lateral_follower

    try:
        return design_lateral_follower(
            host_lin, lateral.target, dt_s, dt_frame_s,
            (lateral.aileron_trim_rad, lateral.rudder_trim_rad),
            (lateral.aileron_limit_rad, lateral.rudder_limit_rad),
            str(lateral.target.config),
            COMMANDS if six is not None else TWO_COMMANDS,
            # pitch mode: the hold's half step and the host's input delay led as well
            0.0 if six is not None else (lateral.input_delay_steps + 0.5) * dt_s)
    except DesignError as exc:
        raise VsimError(f"{scenario.path}: vss.lateral = \"explicit\": {exc}; or "
                        "vss.lateral = \"response\"") from None


def wheel_reach(scenario: Scenario, scripted: bool = True) -> float:
    """The largest share of full wheel the run can put in, 0..1.

    The ILS task's pilot can put in full wheel (his wing pickup), and so can a run
    whose pilot or lateral law is given to :func:`prepare` (``scripted`` false: e.g. a
    calibration's manoeuvres, which bring their own wheel); a script puts in its wheel
    input's largest value (sampled every 10 ms over the run) plus the scripted
    wing-leveler's authority when the leveler flies
    (:data:`vsim.vss.wing_leveler.WHEEL_LIMIT_DEG`).
    """
    from vsim.core.inceptors import WHEEL_MAX_DEG
    from vsim.vss.wing_leveler import WHEEL_LIMIT_DEG

    if scenario.task is not None or not scripted:
        return 1.0
    wheel = scenario.inputs.get("wheel_deg")
    peak_deg = 0.0
    if wheel is not None:
        n = int(math.ceil(scenario.duration_s / 0.01)) + 1
        peak_deg = max(abs(float(wheel(k * 0.01))) for k in range(n))
    if scenario.lat.wing_leveler:
        peak_deg += WHEEL_LIMIT_DEG
    return min(peak_deg / WHEEL_MAX_DEG, 1.0)


def feasibility_findings(scenario: Scenario, model: Any, gains: Any, host_lin: Any,
                         trim: Any, host: Any, scripted: bool = True) -> list[Any]:
    """What :func:`prepare` checks before the flight (vsim.vss.feasibility), unraised.

    A JSBSim host is checked for its stall margin and against its probed surface
    stops, its lift measured on a host of its own (:mod:`vsim.host.lift_limit`: the
    run's host is left as its trim left it); the linear stand-in has no stall. The
    roll-mode check is made for the response-feedback lateral law, which gives the
    target its roll mode. The roll-power check judges the largest wheel the run can
    put in (:func:`wheel_reach`; ``scripted``: the scenario's own pilot flies), not
    full wheel a script never reaches.
    """
    from vsim.targets.registry import lat_model_for_key
    from vsim.vss.feasibility import findings_for

    lt = scenario.lat
    try:
        lat = lat_model_for_key(lt.config, lt.target or lt.model)
    except VsimError:  # a lateral slot with no target model: no roll check
        lat = None
    lift = limits = None  # the linear stand-in: no stall, no probed stops to judge
    if isinstance(host, JsbsimHost):
        from vsim.host.lift_limit import run_lift_limit

        lift = run_lift_limit(host, scenario.flight_condition())
        limits = host.surface_limits_rad
    return findings_for(model, lat, gains, host_lin, trim, limits, lift=lift,
                        roll_feedback=lt.law == "feedback",
                        wheel_reach=wheel_reach(scenario, scripted))


def _check_feasible(scenario: Scenario, model: Any, gains: Any, host_lin: Any, trim: Any,
                    host: Any, scripted: bool = True) -> None:
    """Before the flight: can the host follow the target (:func:`feasibility_findings`)?

    An impossibility is a one-line error (exit 2); a limit near is one warning line
    on vsim's logger each.
    """
    import logging

    from vsim.vss.feasibility import enforce

    where = str(scenario.path) if scenario.path is not None else scenario.name
    found = feasibility_findings(scenario, model, gains, host_lin, trim, host, scripted)
    for line in enforce(found, where):
        logging.getLogger("vsim").warning(line)


def _run_meta(scenario: Scenario, cfg: Any, trim: Any, feel: Any, gains: Any, engine: Any,
              ff: Any, lateral: Any, pilot: Any, dt_s: float, n_frame: int) -> RunMeta:
    """What :func:`prepare` built, as the run's metadata (``history.parquet``'s ``meta``)."""
    trim_dict = trim.as_dict()
    wind = None
    if scenario.task is not None:  # the air the ILS task is flown in
        from dataclasses import asdict

        from vsim.task.spec import WindSpec

        wind = asdict(scenario.wind or WindSpec())
    # the ILS pilot's adapted gains and the task; its runway and beams in the world frame
    pilot_meta = pilot.meta
    # the response feedback's gains: which file or design, the file read, its calibration
    lat_gains, gains_file, table_i = ((lateral.gains_source, lateral.gains_file, lateral.table_i)
                                      if isinstance(lateral, ResponseFeedback) else (None,) * 3)
    return RunMeta(
        scenario=None if scenario.path is None else str(scenario.path),
        scenario_name=scenario.name,
        long=cfg.name,
        long_f_nsp_cps=cfg.f_nsp_cps,
        # every field a derived row may change (``BASE@zeta_sp=0.35``), for vsim compare
        long_zeta_sp=cfg.zeta_sp,
        long_stick_force_lb_per_g=cfg.stick_force_lb_per_g,
        long_stick_travel_in_per_g=cfg.stick_travel_in_per_g,
        long_derivatives=scenario.long.derivatives,
        long_model=scenario.long.model,
        lat_model=scenario.lat.model,
        lat=scenario.lat.config,
        lat_law=scenario.lat.law,
        vss_mode=scenario.vss_mode,
        aircraft=scenario.aircraft,
        seed=scenario.seed,
        dt_s=dt_s,
        frame_steps=n_frame,
        log_dt_s=dt_s * n_frame,
        vsim_version=__version__,
        duration_s=scenario.duration_s,
        input_kind=scenario.input_kind,
        input_end_s=scenario.input_end_s(),
        inputs=scenario.input_specs,
        gains=gains.as_dict(),
        feedforward=bool(ff is not None),
        feel=FeelMeta(
            kind=feel.kind, in_per_g=feel.in_per_g, lb_per_g=feel.lb_per_g,
            lb_per_in=feel.lb_per_in, model_elevator_deg_per_in=feel.rad_per_in * RAD2DEG,
            model_nz_g_per_rad_short_period=feel.nz_per_rad),
        trim={k: v for k, v in trim_dict.items() if isinstance(v, int | float | str | bool)},
        engage_s=scenario.long.engage_s,
        # so that `vsim report` rebuilds the recording at the scenario's rate
        recording_rate_hz=scenario.recording_rate_hz,
        lat_gains=lat_gains or None,
        # the gains file read (path, sha256 of its text); their calibration (report Table I)
        lat_gains_file=gains_file or None,
        table_i=table_i or None,
        wind=wind,
        pilot=pilot_meta,
        ils=pilot_meta.get("ils") if pilot_meta is not None else None,
        thrust_per_throttle_lbf=float(np.asarray(engine.dcgain()).squeeze()),
        wing_leveler=wing_leveler_meta(scenario, pilot),
    )


_COMPUTER_OUT = MODEL_OUTPUTS + COMPUTER_EXTRA


def host_theta_dot_deg_s(q_rad_s: np.ndarray, r_rad_s: np.ndarray, phi_rad: np.ndarray
                         ) -> np.ndarray:
    """The host's Euler pitch rate, deg/s, sample by sample: the pitch law's own
    :func:`vsim.vss.following.euler_pitch_rate` (body rates rad/s, bank rad), what a
    wings-level linear model's q is."""
    return euler_pitch_rates(q_rad_s, r_rad_s, phi_rad) * RAD2DEG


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
    # the model's q is its theta-dot (a wings-level linear model): the host's is compared
    # in the same terms, theta-dot = q cos(phi) - r sin(phi), not its body q, which in a
    # bank holds the turn's rate too (docs/longitudinal_vss.md, "Consistent axes")
    theta_dot = host_theta_dot_deg_s(h["q_rad_s"], h["r_rad_s"], h["phi_rad"])
    out["host/theta_dot_deg_s"] = theta_dot
    out["error/q_deg_s"] = model["q_deg_s"] - theta_dot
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


def _check_host(host: Any, where: str) -> None:
    """The host must fill its slot: one line naming what it lacks."""
    missing = missing_members(host, HostSlot)
    if missing:
        raise VsimError(f"{where}: the host {type(host).__name__} is not a host slot "
                        f"(vsim.host.protocol.HostSlot): it has no {', '.join(missing)}")


def _check_slots(host: Any, pilot: Any, where: str) -> None:
    """The host and the pilot must fill their slots (the lateral law is adapted)."""
    _check_host(host, where)
    if not isinstance(pilot, PilotSlot):
        raise VsimError(f"{where}: the pilot {type(pilot).__name__} is not a pilot slot "
                        "(vsim.sim.slots.PilotSlot: step, signals, done, "
                        "disengage_requested, meta, bind_events; BasePilot has the defaults)")


def _slots(st: Setup) -> kernel_loop.Slots:
    """The setup's slot occupants as the loop flies them, and the logged signal columns."""
    where = str(st.meta.scenario)
    _check_slots(st.host, st.pilot, where)
    pilot_mode, lat_mode = kernel_loop.slot_modes(st)
    lateral = st.lateral
    if lat_mode == kernel_loop.LAT_GIVEN:
        lateral = lateral_slot(lateral, int(st.frame_steps), where)
    lat_keys = list(lateral.signals)
    pilot_keys = [k if "/" in k else f"pilot/{k}" for k in st.pilot.signals]
    col_lat = len(MEASUREMENTS) + len(_COMPUTER_OUT) + len(RAW)
    clash = sorted(set(pilot_keys) & {*BASE_SIGNALS, *lat_keys})
    if clash:  # its column would overwrite the loop's own
        raise VsimError(f"{where}: the pilot's signals {', '.join(clash)} are the loop's own "
                        "names; give them other keys")
    python_pilot = pilot_mode == kernel_loop.PILOT_GIVEN and not kernel_loop.scripted(st.pilot)
    col_pilot = col_lat + len(lat_keys)
    return kernel_loop.Slots(
        pilot_mode, lat_mode,
        pilot=st.pilot if python_pilot else None,
        lateral=lateral if lat_mode == kernel_loop.LAT_GIVEN else None,
        col_lat=col_lat, col_pilot=col_pilot,
        lat_keys=lat_keys, pilot_keys=pilot_keys,
        col_six=col_pilot + len(pilot_keys) if st.six_dof is not None else -1,
        col_follow=(col_pilot + len(pilot_keys) if st.six_dof is None
                    and kernel_loop.follower(st) is not None else -1))


def _six_keys(st: Setup) -> list[str]:
    """The six_dof law's logged signals and its force controls' positions, the explicit
    lateral follower's after them (pitch mode: the follower's alone, or none)."""
    if st.six_dof is None:
        if kernel_loop.follower(st) is None:
            return []
        from vsim.vss import lateral_follow

        return list(lateral_follow.SIGNAL_NAMES)
    from vsim.vss.six_dof_law import POSITION_NAMES, SIGNAL_NAMES

    if kernel_loop.follower(st) is None:
        return [*SIGNAL_NAMES, *POSITION_NAMES]
    from vsim.vss import lateral_follow

    return [*SIGNAL_NAMES, *POSITION_NAMES, *lateral_follow.SIGNAL_NAMES]


def run(scenario: Scenario, host: Any = None, pilot: Any = None, lateral: Any = None,
        setup: Setup | None = None, watch: Any = None) -> TimeHistory:
    """Run ``scenario``; a failure inside the loop returns the partial history, incomplete.

    Two rate groups (docs/architecture.md, "two rate groups"): every outer frame
    (``Setup.frame_steps`` host steps) the host is read in full, the pilot
    moves the inceptors, the analog computer is solved for the frame, the
    safety pilot looks and a row is logged; every host step the VSS inner loop
    (pitch-following law, lateral law) reads the host's feedback signals and
    commands the servos. One loop flies every run (:mod:`vsim.sim.kernels.loop`).

    Parameters
    ----------
    scenario : Scenario
    host, pilot, lateral : optional
        Objects for the host, pilot and lateral-law slots (default from the scenario;
        :class:`vsim.sim.slots.PilotSlot`, :class:`vsim.sim.slots.LateralSlot`).
    setup : Setup, optional
        A prepared setup (:func:`prepare`), e.g. one whose parts were replaced. The run
        leaves its host where the flight ended; the compiled laws fly copies of their
        objects' state and draws, which stay as they were. Another run of it starts
        where this one ended; after ``setup.host.reset()`` it starts trimmed, on the
        same draws (a trim seeds the turbulence again), off this run's bits by the
        re-trim's round-off (4e-11 relative at most over 60 s of the ILS approach); with
        a host trimmed anew (``prepare(scenario).host``) it flies this run's bits.
    watch : optional
        A live feed while the run flies (``vsim run --spawn``): an object with
        ``every_s`` (float, s of flight between feeds) and ``rows(t_s, signals)``, given
        the rows logged since the last feed (the raw loop's named signals). Its errors
        are its own: one that raises is fed no more, and the run goes on.

    Raises
    ------
    RunInterrupted
        Ctrl-C: the history so far rides on it.
    """
    st = setup or prepare(scenario, host, pilot, lateral)
    slots = _slots(st)
    dt_frame = st.dt_s * int(st.frame_steps)
    n_frames = int(round(scenario.duration_s / dt_frame)) + 1
    n_cols = slots.col_pilot + len(slots.pilot_keys) + len(_six_keys(st))
    events: list[Event] = []

    def event(t: float, kind: str, message: str = "") -> None:
        events.append(Event(float(t), kind, message))

    st.pilot.bind_events(event)  # the ILS task's events go to the log
    computer = AnalogComputer(st.model, st.engine, st.feedforward, st.host.mass_slug, st.dt_s,
                              st.six_dof.inverse if st.six_dof is not None else None,
                              st.trim.vt_fps if st.six_dof is not None else None)
    safety = SafetyPilot(scenario.safety.for_speed(st.trim.vt_fps), dt_frame)
    arrays = kernel_loop.pack(st, scenario, computer, safety, slots, n_frames, n_cols, dt_frame)
    if st.host.gusty:  # the gust the host felt, a row a frame (calm air: none to read)
        arrays["gust"] = np.zeros((n_frames, len(GUST_SIGNALS)))
    t_log: list[float] = []
    clock = [0.0]
    wall0 = time.perf_counter()
    failure: str | None = None
    interrupted = False
    tap, tap_every = _tap(watch, st, slots, arrays, t_log, dt_frame)
    log.debug(f"loop started: up to {n_frames} frames of {st.frame_steps} host steps "
              f"({scenario.duration_s:g} s)")
    try:
        kernel_loop.fly(st, arrays, slots, n_frames, dt_frame, event, t_log, clock,
                        str(st.meta.long), tap, tap_every)
    except (KeyboardInterrupt, Exception) as exc:  # the partial history is the evidence
        interrupted = isinstance(exc, KeyboardInterrupt)  # the user's stop: passed on below
        failure = (_interrupted_at(clock[0]) if interrupted
                   else f"stopped at t = {clock[0]:.3f} s: {type(exc).__name__}: {exc}")
        event(clock[0], "failure", failure)
    wall_s = time.perf_counter() - wall0  # the loop's, not the history's assembly
    log.debug(f"loop ended at t = {clock[0]:.2f} s: {len(t_log)} frames logged, "
              f"wall {wall_s:.3f} s"
              + (f" ({failure})" if failure else ""))
    th, stopped = _history_held(st, slots, arrays, t_log, events, failure, clock[0])
    th.meta = replace(th.meta, wall_s=wall_s)
    if interrupted or stopped:
        raise RunInterrupted(th)
    return th


def _interrupted_at(t_s: float) -> str:
    """The failure of a run the user stopped at ``t_s``, s (a Ctrl-C, or a SIGTERM, which
    vsim's handler turns into the same KeyboardInterrupt)."""
    return f"interrupted at t = {t_s:.3f} s (Ctrl-C)"


def _history_held(st: Setup, slots: kernel_loop.Slots, arrays: dict[str, Any],
                  t_log: list[float], events: list[Event], failure: str | None, t_s: float
                  ) -> tuple[TimeHistory, bool]:
    """:func:`_history` of the flown rows, Ctrl-C and SIGTERM held while it is made (10-20
    ms, which a stop would lose the flight in), and whether one stopped the run.

    A held signal is passed on to its handler after: one that stops (raises
    KeyboardInterrupt, vsim's noting a SIGTERM) makes it a run stopped on its last frame
    (at ``t_s``, s); one that does not (a handler that only notes it, as in the loop)
    lets the run end as flown.
    """
    gust = arrays["gust"][:len(t_log)] if "gust" in arrays else None
    with signals_held() as caught:
        th = _history(st, slots, arrays["log"][:len(t_log)], t_log, events, failure, gust)
        if failure is None:  # the same rows as a stopped run, ready before the stop is
            why = _interrupted_at(t_s)
            cut = replace(th, events=[*th.events, Event(float(t_s), "failure", why)],
                          complete=False, failure=why)
        else:
            cut = th
    try:
        pass_on(caught)
    except KeyboardInterrupt:
        return cut, True
    return th, False


def _tap(watch: Any, st: Setup, slots: kernel_loop.Slots, arrays: dict[str, Any],
         t_log: list[float], dt_frame: float) -> tuple[Any, int]:
    """The loop's tap feeding ``watch`` the rows logged since its last feed, and how
    many frames apart; (None, 0) without a watcher."""
    if watch is None:
        return None, 0
    extra = [*slots.lat_keys, *slots.pilot_keys]
    sent = [0]

    def tap() -> None:
        a, b = sent[0], len(t_log)
        if b <= a or sent[0] < 0:
            return
        try:
            watch.rows(np.array(t_log[a:b]),
                       _signals_from_raw(arrays["log"][a:b], MEASUREMENTS, extra, st.gains))
            sent[0] = b
        except Exception:  # a viewer gone away must not stop the flight
            sent[0] = -1

    return tap, max(1, int(round(float(watch.every_s) / dt_frame)))


def _open_loop(st: Setup) -> bool:
    """Whether the run's inceptors were scripted with nothing closing a loop on the host:
    a script, and no wing-leveler holding its bank."""
    leveler_on = bool((st.meta.wing_leveler or {}).get("on", False))
    return isinstance(st.pilot, ScriptedPilot) and not leveler_on


def _history(st: Setup, slots: kernel_loop.Slots, raw: np.ndarray, t_log: list[float],
             events: list[Event], failure: str | None, gust: np.ndarray | None = None
             ) -> TimeHistory:
    """The run's time history: named signals, the gust, the lateral reference, metadata."""
    extra = [*slots.lat_keys, *slots.pilot_keys, *_six_keys(st)]
    signals = _signals_from_raw(raw, MEASUREMENTS, extra, st.gains)
    if gust is not None:  # (v_g ft/s, p_g rad/s, r_g rad/s) -> GUST_SIGNALS' units
        signals.update(zip(GUST_SIGNALS, (gust[:, 0], gust[:, 1] * RAD2DEG,
                                          gust[:, 2] * RAD2DEG), strict=True))
    # the lateral model for the same inputs, as CAL computed it for seed 001 Figs. 15-19;
    # six_dof's explicit follower flew it in the loop (its model/ signals are logged)
    lat = slots.lateral if slots.lateral is not None else st.lateral
    if kernel_loop.follower(st) is not None:
        mode = "six_dof" if st.six_dof is not None else "pitch mode, aileron and rudder"
        ref, why = _followed_lateral(signals, kernel_loop.follower(st).target, mode)
    else:
        ref, why = lateral_reference(
            signals, lat, _open_loop(st), int(st.frame_steps), st.dt_s,
            trim_inceptors(st.lateral_trim, lat, signals))
    signals.update(ref)
    meta = replace(st.meta, lateral_reference=why, lateral_restart_s=_restart_s(st, ref),
                   pilot_flown=not isinstance(st.pilot, ScriptedPilot))
    return TimeHistory(np.array(t_log, dtype=float), signals, events, meta, failure is None,
                       failure)


def _restart_s(st: Setup, ref: dict[str, np.ndarray]) -> float | None:
    """How often the lateral model formed after the run restarts from the host, s (None:
    none formed, flown in the loop, or open loop, which runs from the start alone)."""
    if not ref or kernel_loop.follower(st) is not None or _open_loop(st):
        return None
    dt_frame = st.dt_s * int(st.frame_steps)
    return restart_frames(CLOSED_LOOP_WINDOW_S, dt_frame) * dt_frame


def _followed_lateral(signals: dict[str, np.ndarray], target: str, mode: str
                      ) -> tuple[dict[str, np.ndarray], str]:
    """``error/`` beta, p, r, phi of the explicit lateral follower's model, flown in the
    loop, against the host; and the line the metadata keeps."""
    from vsim.targets.lateral_reference import LATERAL_SIGNALS

    out = {f"error/{n}": signals[f"model/{n}"] - signals[f"host/{n}"] for n in LATERAL_SIGNALS}
    return out, (f"target {target}, flown in the loop by the explicit lateral follower "
                 f"({mode}, vss.lateral = \"explicit\") from the wheel, pedal and the gust "
                 "the host felt")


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
