"""What the ILS task is asked to fly: its tables' dataclasses, phases and start point.

:class:`TaskSpec` (``[task]``), :class:`WindSpec` (``[wind]``), the phase codes
(:data:`PHASES`, docs in :mod:`vsim.task.approach`), the signals the task logs
(:data:`TASK_SIGNALS`), and where a run starts (:func:`start_state`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from vsim.core.errors import ConfigError
from vsim.core.units import KT2FPS
from vsim.task.ils import IlsGeometry

PHASES: dict[str, int] = {
    "intercept": 0,
    "localizer": 1,
    "glide_slope": 2,
    "visual": 3,
    "flare": 4,
    "touchdown": 5,
    "go_around": 6,
}
PHASE_NAMES = {v: k for k, v in PHASES.items()}
END_MODES = ("touchdown", "go_around")

#: signals the task logs each step (``ils/<name>``)
TASK_SIGNALS = (
    "gs_dev_dots", "gs_dev_ft", "loc_dev_dots", "loc_dev_ft", "phase",
    "dist_to_threshold_ft", "height_ft", "groundspeed_fps", "track_deg", "vt_cmd_fps",
)


@dataclass(frozen=True)
class TaskSpec:
    """What the pilot is asked to fly (scenario ``[task]`` table).

    Parameters
    ----------
    start_x_ft, start_y_ft : float
        Start position in the runway frame (distance to go, right of
        centreline), ft. Default: the dogleg 9.9 NM out, 6000 ft left.
    start_height_above_intercept_ft : float
        Start height above the intercept altitude, ft (seed: about 1000).
    start_heading_offset_deg : float
        Start heading minus runway heading, deg (the dogleg; + is right).
    intercept_altitude_ft : float or None
        Height above the runway held until glide-slope capture, ft; None:
        the glide path's height at the outer marker (capture at the OM).
    vt_ref_fps : float
        Approach airspeed, ft/s (seed 001 App. I: V0 = 206 ft/s).
    descent_rate_fps : float
        Vertical speed while descending to the intercept altitude, ft/s.
    start_on_course : bool
        Start established on localizer and glide slope (the close-in VFR
        pass); then ``start_x_ft`` places him and y, heading, height follow.
    lateral_offset_ft : float
        Intentional offset from the centreline flown on the ILS, ft (+ right);
        removed at breakout, so the pilot S-turns to line up.
    offset_start_x_ft : float
        Distance to go at which the pilot starts flying the offset, ft.
    wing_down_height_ft : float or None
        Height at which the pilot puts a wing down (None: no wing-down).
    wing_down_bank_deg : float
        Bank he puts it down to, deg (sign: side).
    wing_down_hold_s : float
        Time held before picking it up rapidly (full wheel), s.
    flare_height_ft : float
        Height at which the flare starts, ft.
    touchdown_sink_fps : float
        Sink rate the flare aims at, ft/s.
    flare_pitch_deg, flare_pitch_time_s : float
        The round-out: a deliberate pitch-up of this much, made over this
        time from the flare height, on top of the sink-rate law (EST).
    end : str
        ``"touchdown"`` or ``"go_around"`` (a very low approach).
    go_around_height_ft : float
        Height at which a low approach ends, ft.
    disengage_at_flare : bool
        The safety pilot disengages the VSS at the flare (seed 001: the B-26's
        flare did not match the C-5A's; only the initial round-out counted).
    gear_height_ft : float or None
        Height of the wheels below the measured point (the CG) at touchdown, ft.
        None: the host's, from its contact points (:func:`resolve_gear_height`:
        ``Host.gear_height_ft``; the linear host states the B26's 7.5 ft); flown
        without a host (vsim.sim.approach_linear) 0, the measured point is the wheels.
    """

    start_x_ft: float = 60000.0
    start_y_ft: float = -6000.0
    start_height_above_intercept_ft: float = 1000.0
    start_heading_offset_deg: float = 30.0
    intercept_altitude_ft: float | None = None
    vt_ref_fps: float = 206.0
    descent_rate_fps: float = 15.0
    start_on_course: bool = False
    lateral_offset_ft: float = 0.0
    offset_start_x_ft: float = 27000.0
    wing_down_height_ft: float | None = None
    wing_down_bank_deg: float = 20.0
    wing_down_hold_s: float = 2.0
    flare_height_ft: float = 50.0
    touchdown_sink_fps: float = 2.0
    flare_pitch_deg: float = 3.0
    flare_pitch_time_s: float = 3.0
    end: str = "touchdown"
    go_around_height_ft: float = 10.0
    disengage_at_flare: bool = True
    gear_height_ft: float | None = None

    def __post_init__(self) -> None:
        if self.end not in END_MODES:
            raise ConfigError(f"task: end = {self.end!r}; allowed: {', '.join(END_MODES)}")
        if not 5.0 <= self.flare_height_ft <= 200.0:
            raise ConfigError(f"task: flare_height_ft = {self.flare_height_ft} outside 5..200")
        if not 100.0 <= self.vt_ref_fps <= 400.0:
            raise ConfigError(f"task: vt_ref_fps = {self.vt_ref_fps} outside 100..400")
        if self.descent_rate_fps <= 0:
            raise ConfigError("task: descent_rate_fps must be > 0")
        if not self.start_x_ft > 0:
            raise ConfigError(f"task: start_x_ft = {self.start_x_ft} must be > 0 (distance to "
                              "go to the threshold)")
        for name in ("intercept_altitude_ft", "wing_down_height_ft", "touchdown_sink_fps"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise ConfigError(f"task: {name} = {value} must be > 0")
        for name in ("wing_down_hold_s", "flare_pitch_time_s", "go_around_height_ft",
                     "gear_height_ft", "offset_start_x_ft"):
            if getattr(self, name) is not None and not getattr(self, name) >= 0:
                raise ConfigError(f"task: {name} = {getattr(self, name)} must be >= 0")


@dataclass(frozen=True)
class StartState:
    """Where the run starts, world frame: what the host is trimmed to."""

    north_ft: float
    east_ft: float
    h_ft: float
    psi_deg: float
    gamma_deg: float
    vt_fps: float


def start_state(geom: IlsGeometry, spec: TaskSpec, wind: WindSpec | None = None) -> StartState:
    """The trim point of the run: the dogleg start or a point on the ILS.

    Started on course, the heading carries the crab that holds the course in
    the steady wind (crosswind from the right: nose right).
    """
    h_int = intercept_altitude_ft(geom, spec)
    if spec.start_on_course:
        x = spec.start_x_ft
        north, east = geom.world_position(x, 0.0)
        h = geom.runway_elevation_ft + float(geom.gs_height_ft(x))
        # established: crabbed into the wind so the track is the course
        psi = geom.runway_heading_deg
        if wind is not None and wind.speed_kt > 0:
            rel = math.radians(wind.from_deg - geom.runway_heading_deg)
            cross = wind.speed_kt * KT2FPS * math.sin(rel)
            psi += math.degrees(math.asin(max(min(cross / spec.vt_ref_fps, 0.5), -0.5)))
        return StartState(north, east, h, psi % 360.0, -geom.gs_angle_deg, spec.vt_ref_fps)
    north, east = geom.world_position(spec.start_x_ft, spec.start_y_ft)
    h = geom.runway_elevation_ft + h_int + spec.start_height_above_intercept_ft
    psi = (geom.runway_heading_deg + spec.start_heading_offset_deg) % 360.0
    return StartState(north, east, h, psi, -geom.gs_angle_deg, spec.vt_ref_fps)


def intercept_altitude_ft(geom: IlsGeometry, spec: TaskSpec) -> float:
    """Height above the runway held before glide-slope capture, ft."""
    if spec.intercept_altitude_ft is not None:
        return float(spec.intercept_altitude_ft)
    return float(geom.om_height_ft)


def resolve_gear_height(spec: TaskSpec, host: Any = None) -> tuple[TaskSpec, str]:
    """``spec`` with its touchdown height set, and whose it is.

    The scenario's ``gear_height_ft`` if it gives one (``"scenario"``); else the
    host's, from its contact points (``Host.gear_height_ft``; the linear host states
    the B26's 7.5 ft) (``"host"``); with no host (vsim.sim.approach_linear, a bare
    :class:`IlsTask`) 0 ft, the measured point is the wheels (``"none"``). The host
    is asked only when the scenario leaves it open: a model without contact points
    refuses the question.
    """
    if spec.gear_height_ft is not None:
        return spec, "scenario"
    if host is not None:
        return replace(spec, gear_height_ft=float(host.gear_height_ft)), "host"
    return replace(spec, gear_height_ft=0.0), "none"


@dataclass(frozen=True)
class WindSpec:
    """Steady wind and JSBSim MIL-spec turbulence (scenario ``[wind]`` table).

    ``speed_kt`` from ``from_deg`` (deg true, where it blows from);
    ``gust_kt`` the peak the pilots quoted ("18 knots gusting to 30"), kept
    for the record and checked against the turbulence; ``turbulence``
    ``"none"``, ``"milspec"`` or ``"tustin"`` (JSBSim's MIL-F-8785C Dryden
    models, turb-type 3 and 4);
    ``severity`` one of ``light``, ``moderate``, ``severe`` (probability of
    exceedance above 2000 ft); ``w20_kt`` wind at 20 ft that sets the
    low-altitude intensity (sigma_w = 0.1 W20); None: ``speed_kt``.
    """

    speed_kt: float = 0.0
    from_deg: float = 0.0
    gust_kt: float | None = None
    turbulence: str = "none"
    severity: str = "moderate"
    w20_kt: float | None = None

    def __post_init__(self) -> None:
        if self.turbulence not in TURBULENCE_KINDS:
            raise ConfigError(
                f"wind: turbulence = {self.turbulence!r}; allowed: {', '.join(TURBULENCE_KINDS)}"
            )
        if self.severity not in SEVERITIES:
            raise ConfigError(
                f"wind: severity = {self.severity!r}; allowed: {', '.join(SEVERITIES)}"
            )
        if not 0.0 <= self.speed_kt <= 60.0:
            raise ConfigError(f"wind: speed_kt = {self.speed_kt} outside 0..60")
        if self.w20_kt is not None and not 0.0 <= self.w20_kt <= 60.0:
            raise ConfigError(f"wind: w20_kt = {self.w20_kt} outside 0..60")
        if self.gust_kt is not None and self.gust_kt < self.speed_kt:
            raise ConfigError(f"wind: gust_kt = {self.gust_kt} below speed_kt = {self.speed_kt}")

    @property
    def w20_fps(self) -> float:
        """Wind at 20 ft for the turbulence intensity, ft/s."""
        return (self.w20_kt if self.w20_kt is not None else self.speed_kt) * KT2FPS

    def wind_ned_fps(self) -> tuple[float, float, float]:
        """Steady wind velocity (toward north, east, down), ft/s."""
        to = math.radians(self.from_deg + 180.0)
        v = self.speed_kt * KT2FPS
        return v * math.cos(to), v * math.sin(to), 0.0


#: JSBSim's Dryden models: "milspec" (turb-type 3), "tustin" (4, Tustin-discretized)
TURBULENCE_KINDS = ("none", "milspec", "tustin")
#: severity name -> JSBSim probability-of-exceedance index (FGWinds.h: "3=light,
#: 4=moderate, 6=severe"; MIL-F-8785C Fig. 7 curves 1e-2, 1e-3, 1e-5)
SEVERITIES = {"light": 3, "moderate": 4, "severe": 6}
