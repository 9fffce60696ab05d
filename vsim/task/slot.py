"""The runner's pilot slot for the ILS task: the task logic and the pilot model together.

:class:`IlsPilot` is what :func:`vsim.sim.runner.prepare` steps; :func:`runner_pilot`
builds it for a scenario, :func:`apply_wind` gives the host the scenario's air.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, replace
from typing import Any

from vsim.core.design_cache import cached_design
from vsim.core.statespace import as_control
from vsim.task.approach import IlsTask
from vsim.task.ils import IlsGeometry
from vsim.task.spec import (
    SEVERITIES,
    TASK_SIGNALS,
    StartState,
    TaskSpec,
    WindSpec,
    resolve_gear_height,
    start_state,
)


class IlsPilot:
    """The runner's pilot slot for the ILS task: task logic + pilot model.

    ``step(t_s, obs)`` takes the host's measurements (``vsim.core.flight.MEASUREMENTS``
    names; ``north_ft``/``east_ft`` from the trim point) and returns the
    inceptors. ``signals`` (logged: ``ils/*`` and ``pilot/*``), ``events``
    (the task's :class:`~vsim.core.history.Event` list, or sent to a bound
    buffer), ``done`` (the task ended: touchdown, or after a go-around) and
    ``disengage_requested`` (the safety pilot takes over at the flare) are
    what the runner reads.

    Parameters
    ----------
    geom, spec : IlsGeometry, TaskSpec
    pilot : vsim.task.pilot.Pilot
    gains : vsim.task.pilot.PilotGains
    dt_s : float
    start : StartState
        Where the host was trimmed (world frame of the ILS).
    """

    SIGNAL_KEYS = tuple(f"ils/{k}" for k in TASK_SIGNALS) + (
        "pilot/theta_cmd_deg", "pilot/phi_cmd_deg", "pilot/h_dot_cmd_fps", "pilot/track_cmd_deg",
        "pilot/remnant_lb",
    )

    def __init__(self, geom: IlsGeometry, spec: TaskSpec, pilot: Any, gains: Any, dt_s: float,
                 start: StartState, host: Any = None) -> None:
        from vsim.core.history import Event

        self._Event = Event
        self.events: list[Any] = []
        self._sink: Callable[[float, str, str], None] | None = None
        #: whose gear_height_ft the task flies: "scenario", "host" or "none" (no host:
        #: the measured point is the wheels); :func:`resolve_gear_height`
        spec, self.gear_height_from = resolve_gear_height(spec, host)
        self.task = IlsTask(geom, spec, dt_s, gains.k_h_per_s, gains.k_y_per_s, self._event)
        self.pilot = pilot
        self.gains = gains
        self.start = start
        #: the ILS in the host's world frame (north/east from the trim point), as logged
        self.host_geom = replace(
            geom, threshold_north_ft=geom.threshold_north_ft - start.north_ft,
            threshold_east_ft=geom.threshold_east_ft - start.east_ft)
        self.signals: dict[str, float] = {k: math.nan for k in self.SIGNAL_KEYS}
        self._names: dict[tuple[str, tuple[str, ...]], tuple[str, ...]] = {}

    def _event(self, t_s: float, kind: str, message: str) -> None:
        if self._sink is not None:
            self._sink(t_s, kind, message)
        else:
            self.events.append(self._Event(float(t_s), kind, message))

    def bind_events(self, sink: Callable[[float, str, str], None]) -> None:
        """Send events straight to ``sink(t_s, kind, message)`` (a HistoryBuffer.event)."""
        self._sink = sink
        for e in self.events:
            sink(e.t_s, e.kind, e.message)
        self.events = []

    @property
    def done(self) -> bool:
        return self.task.done

    @property
    def meta(self) -> dict[str, Any]:
        """The adapted gains and the task, for the run's metadata."""
        g = self.gains
        return {
            "pitch_gain_in_per_rad": g.pitch.gain, "pitch_lead_s": g.pitch.lead_s,
            "pitch_crossover_rad_s": g.pitch.crossover_rad_s,
            "pitch_phase_margin_deg": float(g.pitch.phase_margin_deg),
            "roll_gain_deg_per_rad": g.roll.gain, "roll_lead_s": g.roll.lead_s,
            "roll_crossover_rad_s": g.roll.crossover_rad_s,
            "roll_phase_margin_deg": float(g.roll.phase_margin_deg),
            "path_crossover_rad_s": g.outer_gamma_rad_s,
            "track_crossover_rad_s": g.outer_track_rad_s,
            "delay_s": self.pilot.params.delay_s, "nm_lag_s": self.pilot.params.nm_lag_s,
            "start": vars(self.start),
            "ils": asdict(self.host_geom),
            "task": asdict(self.task.spec),
            # the touchdown height the task used, and whose it is
            "gear_height_ft": self.task.spec.gear_height_ft,
            "gear_height_from": self.gear_height_from,
        }

    @property
    def disengage_requested(self) -> bool:
        return self.task.disengage_requested

    def step(self, t_s: float, obs: Mapping[str, float]) -> Any:
        meas = dict(obs)
        meas["north_ft"] = self.start.north_ft + obs["north_ft"]
        meas["east_ft"] = self.start.east_ft + obs["east_ft"]
        cmd = self.task.step(t_s, meas)
        meas["track_deg"] = self.task.track_deg
        inc = self.pilot.step(meas, cmd)
        sig, names = self.signals, self._names
        for prefix, part in (("ils/", self.task.signals), ("pilot/", self.pilot.signals)):
            keys = tuple(part)
            full = names.get((prefix, keys))
            if full is None:  # the prefixed names built once per key set, not every step
                full = names[(prefix, keys)] = tuple(prefix + k for k in keys)
            sig.update(zip(full, part.values(), strict=True))
        return inc


def ils_pilot(
    geom: IlsGeometry,
    spec: TaskSpec,
    params: Any,
    long_model: Any,
    feel: Any,
    lat_config: str,
    dt_s: float,
    throttle_trim: float,
    throttle_accel_fps2: float,
    wind: WindSpec | None = None,
    host: Any = None,
    lat_target: str | None = None,
) -> IlsPilot:
    """Build the ILS pilot for one configuration (gains adapted to it).

    Parameters
    ----------
    geom, spec : IlsGeometry, TaskSpec
    params : vsim.task.pilot.PilotParams
    long_model : vsim.core.statespace.StateSpace or control.StateSpace
        The C-5A longitudinal model the VSS makes the host follow.
    feel : vsim.vss.feel.ElevatorFeel
    lat_config : str
        Lateral configuration (the model the lateral VSS emulates).
    dt_s : float
    throttle_trim : float
        Host trim throttle, 0..1.
    throttle_accel_fps2 : float
        Host longitudinal acceleration per unit throttle, ft/s^2.
    wind : WindSpec, optional
    host : vsim.host.jsbsim_host.Host, optional
        Gives the touchdown height when the task leaves it open (:func:`resolve_gear_height`).
    lat_target : str, optional
        The lateral target's name or file (vsim.targets.registry), when the key alone
        may not find it.
    """
    from vsim.targets.registry import lat_model_for_key
    from vsim.task.pilot import Pilot

    lat = lat_model_for_key(lat_config, lat_target)
    gains = pilot_gains(long_model, lat, feel.rad_per_in, spec.vt_ref_fps, params,
                        throttle_accel_fps2)
    pilot = Pilot(gains, params, dt_s, feel.lb_per_in, throttle_trim,
                  (feel.fwd_limit_in, feel.aft_limit_in))
    return IlsPilot(geom, spec, pilot, gains, dt_s, start_state(geom, spec, wind), host)


def pilot_gains(long_model: Any, lat: Any, stick_rad_per_in: float, vt_fps: float,
                params: Any, throttle_accel_fps2: float) -> Any:
    """The pilot's gains adapted to the airplane he flies, from the design cache.

    :func:`vsim.task.pilot.adapt_gains` on the emulated plants (the model's pitch per
    stick, its bank per wheel through the aileron lag, its ball per pedal), kept in
    :mod:`vsim.core.design_cache` keyed by both models' matrices, the gearing, the
    speed, the pilot's parameters and the throttle's authority: a run designed before
    imports no python-control.

    Parameters
    ----------
    long_model : StateSpace
        The longitudinal model (``theta_rad`` per ``delta_e_rad``).
    lat : vsim.targets.registry.LatModel
        The lateral target (its matrices and full-wheel and full-pedal surfaces).
    stick_rad_per_in : float
        Elevator per inch of stick, rad/in (the feel's gearing).
    vt_fps : float
        The task's reference airspeed, ft/s.
    params : vsim.task.pilot.PilotParams
        The pilot's parameters; its ``seed`` (his remnant's draws only) is left out of
        the key, so runs that differ in seed share one design.
    throttle_accel_fps2 : float
        Host acceleration per unit throttle, ft/s^2.

    Returns
    -------
    vsim.task.pilot.PilotGains
    """
    from vsim.task.pilot import LoopDesign, PilotGains

    def design() -> Any:
        from vsim.core.modes import longitudinal_modes
        from vsim.task.pilot import adapt_gains, emulated_ball_plant, emulated_plants

        lat_sys = lat.matrices.to_control()
        th_p, phi_p, lag = emulated_plants(as_control(long_model), lat_sys,
                                           stick_rad_per_in, lat.delta_a_max_rad)
        w_sp = next((m.omega_n_rad_s for m in longitudinal_modes(long_model)
                     if m.name == "short_period"), None)
        # his pedal gain on the ball adapted to the target's Dutch roll (pilot.ball_gain)
        ball = emulated_ball_plant(lat_sys, lat.delta_r_max_rad)
        return adapt_gains(th_p, phi_p, vt_fps, params, lag, throttle_accel_fps2, w_sp, ball)

    def from_json(doc: dict[str, Any]) -> Any:
        loops = {k: LoopDesign(**doc.pop(k)) for k in ("pitch", "roll")}
        return PilotGains(**loops, **doc)

    inputs = (long_model, lat.matrices, lat.delta_a_max_rad, lat.delta_r_max_rad,
              stick_rad_per_in, vt_fps, replace(params, seed=0), throttle_accel_fps2)
    return cached_design("pilot_gains", inputs, ("core", "targets", "task"), design,
                         asdict, from_json)


def apply_wind(host: Any, scenario: Any) -> None:
    """Give the host the scenario's steady wind and turbulence, before it is trimmed.

    The host trims in the steady wind (airspeed ``vt_fps`` through the moving
    air) and re-applies both at every reset; turbulence starts with the run.
    """
    wind = scenario.wind or WindSpec()
    if wind.speed_kt > 0:
        host.set_wind(*wind.wind_ned_fps())
    if wind.turbulence != "none":
        import inspect

        kw = {}
        if "model" in inspect.signature(host.set_turbulence).parameters:
            kw["model"] = wind.turbulence
        host.set_turbulence(SEVERITIES[wind.severity], wind.w20_fps, int(scenario.seed), **kw)


def runner_pilot(scenario: Any, host: Any, trim: Any, model: Any, feel: Any, dt_s: float
                 ) -> IlsPilot:
    """The ILS pilot for a scenario with a ``[task]``.

    Called by :func:`vsim.sim.runner.prepare` after the host is trimmed at the
    task's start (the scenario's ``[condition]`` defaults come from
    :func:`start_state`; the wind from :func:`apply_wind`, before the trim).
    """
    from vsim.task.pilot import PilotParams

    geom = scenario.ils or IlsGeometry()
    spec = scenario.task
    wind = scenario.wind or WindSpec()
    params = scenario.pilot_params or PilotParams()
    params = PilotParams(**{**vars(params), "seed": int(scenario.seed)})
    mass = float(host.mass_slug)
    thr = float(trim.throttle)
    thrust = float(trim.thrust_lbf)
    # thrust roughly proportional to lever at approach power: accel per unit lever
    accel = thrust / max(thr, 0.05) / mass if mass > 0 and thrust > 0 else 10.0
    accel = min(max(accel, 2.0), 40.0)
    return ils_pilot(geom, spec, params, model, feel, scenario.lat.config, dt_s, thr, accel,
                     wind, host, scenario.lat.target or scenario.lat.model)


def condition_defaults(geom: IlsGeometry, spec: TaskSpec, wind: WindSpec | None = None
                       ) -> dict[str, float]:
    """``[condition]`` keys the task sets: the host is trimmed at the task's start."""
    st = start_state(geom, spec, wind)
    return {"vt_fps": st.vt_fps, "gamma_deg": st.gamma_deg, "h_ft": st.h_ft,
            "psi_deg": st.psi_deg}
