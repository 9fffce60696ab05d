"""The ILS evaluation task of seed 001 (Section 4): phases, events, metrics.

The task (seed 001, Section 4): under the hood on a dogleg outside the outer
marker about 1,000 ft above the intercept altitude; descend and acquire the
localizer; capture the glide slope at the outer marker; a standard ILS down
to 200 ft; then VFR to a very low approach with at least the initial flare,
sometimes to touchdown. Second passes: an intentional lateral offset so
that at breakout the pilot must S-turn onto the centreline, and a wing put
down and picked up rapidly. Third passes: close in, VFR, for the flare.

:class:`IlsTask` is the pilot's task logic: it reads the ILS, decides the
phase, raises the events and gives the pilot (:mod:`vsim.task.pilot`) his
:class:`~vsim.task.pilot.Command` each step.

Phase codes (signal ``ils/phase``)
----------------------------------
===== ============ =====================================================
code  name         what the pilot is doing
===== ============ =====================================================
0     intercept    dogleg heading, descending to the intercept altitude
1     localizer    on the localizer, holding the intercept altitude
2     glide_slope  on localizer and glide slope, outer marker to 200 ft
3     visual       below 200 ft (breakout), VFR to the runway
4     flare        flare from ``flare_height_ft``
5     touchdown    on the ground (end of the run)
6     go_around    low approach ended, climbing away
===== ============ =====================================================

Events (``Event.kind``): ``loc_capture``, ``gs_capture``, ``outer_marker``,
``offset_start``, ``wing_down``, ``wing_pickup``, ``wings_level``,
``decision_height``, ``breakout``, ``flare``, ``disengage_request``,
``touchdown``, ``go_around``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

import numpy as np

from vsim.core.errors import ConfigError, table_number
from vsim.core.history import TimeHistory
from vsim.core.units import DEG2RAD, FPS2KT, KT2FPS, RAD2DEG
from vsim.task.ils import IlsGeometry
from vsim.task.pilot import Command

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


@dataclass
class IlsTask:
    """The task logic, stepped once per simulation step.

    Parameters
    ----------
    geom : IlsGeometry
    spec : TaskSpec
    dt_s : float
    k_h_per_s : float
        The pilot's path-deviation gain ((ft/s) per ft), from his gains.
    k_y_per_s : float
        The pilot's lateral-deviation gain (track rad per ft, times speed).
    event : callable (t_s, kind, message)
        Where events go (the runner's ``HistoryBuffer.event``).
    """

    geom: IlsGeometry
    spec: TaskSpec
    dt_s: float
    k_h_per_s: float
    k_y_per_s: float
    event: Callable[[float, str, str], None]
    phase: int = field(default=0, init=False)
    done: bool = field(default=False, init=False)
    disengage_requested: bool = field(default=False, init=False)
    signals: dict[str, float] = field(default_factory=dict, init=False)
    _seen: set[str] = field(default_factory=set, init=False)
    _gs_fps: float = field(default=math.nan, init=False)
    _gv: tuple[float, float] = field(default=(0.0, 0.0), init=False)
    _prev_ne: tuple[float, float] | None = field(default=None, init=False)
    _wing: str = field(default="", init=False)
    _wing_t: float = field(default=0.0, init=False)
    _t_end: float | None = field(default=None, init=False)
    _x_prev: float | None = field(default=None, init=False)
    _t_flare: float = field(default=0.0, init=False)
    touchdown: dict[str, float] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        self.spec, _ = resolve_gear_height(self.spec)  # unchanged if IlsPilot resolved it
        if self.spec.start_on_course:
            self.phase = PHASES["glide_slope"]
        self.h_int_ft = intercept_altitude_ft(self.geom, self.spec)
        # per-step constants of the ILS reading (vsim.task.ils.read_ils, scalar form)
        g = self.geom
        psi = math.radians(g.runway_heading_deg)
        self._ils_k = (g.threshold_north_ft, g.threshold_east_ft, math.cos(psi), math.sin(psi),
                       g.runway_elevation_ft, g.gpip_ft, math.tan(math.radians(g.gs_angle_deg)),
                       g.gs_angle_deg, g.gs_deg_per_dot, g.loc_antenna_ft, g.loc_deg_per_dot)
        self._gv_a = 1.0 - math.exp(-self.dt_s / 1.0)
        self._tan_gs = math.tan(g.gs_angle_deg * DEG2RAD)  # (as the step computed it)

    def _read_ils(self, north: float, east: float, h: float) -> tuple[float, ...]:
        """:func:`vsim.task.ils.read_ils` for one point, in plain floats (the per-step path).

        Returns ``(x_ft, y_ft, height_ft, gs_dev_dots, gs_dev_ft, loc_dev_dots)``.
        """
        tn, te, c, s, elev, gpip, tan_gs, gs_deg, gs_per_dot, loc_ant, loc_per_dot = self._ils_k
        dn, de = north - tn, east - te
        x = -(dn * c + de * s)
        y = -dn * s + de * c
        height = h - elev
        gs_dev_deg = math.degrees(math.atan2(height, max(x + gpip, 100.0))) - gs_deg
        gs_dev_ft = height - (x + gpip) * tan_gs
        loc_dev_deg = math.degrees(math.atan2(y, max(x + loc_ant, 100.0)))
        return x, y, height, gs_dev_deg / gs_per_dot, gs_dev_ft, loc_dev_deg / loc_per_dot

    def _once(self, t_s: float, kind: str, message: str) -> bool:
        if kind in self._seen:
            return False
        self._seen.add(kind)
        self.event(t_s, kind, message)
        return True

    def _ground_velocity(self, north: float, east: float) -> tuple[float, float] | None:
        """Ground velocity (north, east) ft/s: position differenced, 1 s filter.

        None at the first call: one position gives no velocity.
        """
        if self._prev_ne is None:
            self._prev_ne = (north, east)
            return None
        vn = (north - self._prev_ne[0]) / self.dt_s
        ve = (east - self._prev_ne[1]) / self.dt_s
        self._prev_ne = (north, east)
        a = self._gv_a
        if self._gv == (0.0, 0.0):
            self._gv = (vn, ve)
        else:
            self._gv = (self._gv[0] + a * (vn - self._gv[0]), self._gv[1] + a * (ve - self._gv[1]))
        return self._gv

    def step(self, t_s: float, meas: Mapping[str, float]) -> Command:
        """The pilot's command for this step, from the host's measurements.

        ``meas`` needs ``north_ft``, ``east_ft``, ``h_ft`` (world, ft),
        ``phi_rad``, ``psi_rad``, ``vt_fps``, ``h_dot_fps``.
        """
        g, s = self.geom, self.spec
        north, east, h = meas["north_ft"], meas["east_ft"], meas["h_ft"]
        x, y, height, gs_dots, gs_dev_ft, loc_dots = self._read_ils(north, east, h)
        ground = self._ground_velocity(north, east)
        if ground is None:
            # the first frame: the task's own logic takes the airspeed for the ground
            # speed; no ground speed or track is logged or shown to the pilot
            gs_fps, track = meas["vt_fps"], math.nan
        else:
            # sqrt of the sum, not math.hypot: CPython's hypot rounds its own way, and
            # the compiled loop (vsim.sim.kernels) must give the same bits
            gs_fps = math.sqrt(ground[0] * ground[0] + ground[1] * ground[1])
            track = math.degrees(math.atan2(ground[1], ground[0]))
        course = g.runway_heading_deg
        gs_rate = gs_fps * self._tan_gs
        wheel_height = height - s.gear_height_ft

        # --- phase transitions and events -----------------------------------
        if s.start_on_course:
            self._once(t_s, "loc_capture", "started established on the localizer")
            self._once(t_s, "gs_capture", f"started on the glide slope, {x:.0f} ft to go")
        if self.phase == PHASES["intercept"] and abs(loc_dots) < 2.0 and x > 0:
            self.phase = PHASES["localizer"]
            self._once(t_s, "loc_capture", f"localizer alive at {loc_dots:+.2f} dots, y {y:.0f} ft")
        if self.phase <= PHASES["localizer"] and x > 0:
            # capture when the path is close enough that it comes down to him
            lead_ft = gs_rate * 3.0
            if gs_dev_ft > -lead_ft and abs(loc_dots) < 2.0:
                if self.phase == PHASES["intercept"]:
                    self._once(t_s, "loc_capture", f"localizer at {loc_dots:+.2f} dots")
                self.phase = PHASES["glide_slope"]
                self._once(t_s, "gs_capture",
                           f"glide slope at {gs_dots:+.2f} dots, {x:.0f} ft to go")
        if self._x_prev is not None and self._x_prev > g.om_distance_ft >= x:
            self._once(t_s, "outer_marker", f"height {height:.0f} ft, gs {gs_dots:+.2f} dots")
        self._x_prev = x
        if s.lateral_offset_ft != 0 and x <= s.offset_start_x_ft:
            self._once(t_s, "offset_start", f"flying {s.lateral_offset_ft:+.0f} ft offset")
        if self.phase == PHASES["glide_slope"] and height <= g.decision_height_ft:
            self.phase = PHASES["visual"]
            self._once(t_s, "decision_height",
                       f"gs {gs_dots:+.2f} dots, loc {loc_dots:+.2f} dots")
            self._once(t_s, "breakout", f"VFR, {y:+.0f} ft from centreline")
        if self.phase == PHASES["visual"] and wheel_height <= s.flare_height_ft:
            self.phase = PHASES["flare"]
            self._t_flare = t_s
            self._once(t_s, "flare", f"sink {meas['h_dot_fps']:.1f} ft/s, y {y:+.0f} ft")
            if s.disengage_at_flare and not self.disengage_requested:
                self.disengage_requested = True
                self._once(t_s, "disengage_request", "safety pilot takes the airplane")
        if self.phase == PHASES["flare"]:
            if s.end == "go_around" and wheel_height <= s.go_around_height_ft:
                self.phase = PHASES["go_around"]
                self._once(t_s, "go_around", f"low approach at {wheel_height:.1f} ft")
                self._t_end = t_s + 10.0
            elif wheel_height <= 0.0:
                self.phase = PHASES["touchdown"]
                self.touchdown = {
                    "t_s": t_s,
                    "sink_fps": -meas["h_dot_fps"],
                    "x_past_threshold_ft": -x,
                    "y_ft": y,
                    "vt_fps": meas["vt_fps"],
                }
                self._once(t_s, "touchdown",
                           f"sink {-meas['h_dot_fps']:.1f} ft/s, {-x:.0f} ft past threshold, "
                           f"y {y:+.0f} ft")
                self.done = True
        if self._t_end is not None and t_s >= self._t_end:
            self.done = True

        # --- guidance: what the pilot aims at ---------------------------------
        cmd = Command(h_dot_cmd_fps=0.0, vt_cmd_fps=s.vt_ref_fps)
        ph = self.phase
        if ph == PHASES["intercept"] or ph == PHASES["localizer"]:
            dh = height - self.h_int_ft
            cmd.h_dot_cmd_fps = min(max(-self.k_h_per_s * dh, -s.descent_rate_fps),
                                    s.descent_rate_fps)
        elif ph in (PHASES["glide_slope"], PHASES["visual"]):
            # the needle the pilot sees is pegged; he flies its feet through it
            dev_ft = gs_dev_ft
            if ph == PHASES["glide_slope"]:
                peg = min(max(gs_dots, -2.5), 2.5)  # vsim.task.ils.indicated_dots, scalar
                dev_ft = dev_ft * (peg / gs_dots) if abs(gs_dots) > 1e-9 else dev_ft
            # beam-sensitivity compensation: the needle's feet per dot shrink
            # toward the runway (170 ft at the OM, 23 ft at 200 ft); he lowers
            # his gain on the needle as it narrows, i.e. flies the deviation in
            # feet at a constant gain (chasing dots there is what oscillates)
            cmd.h_dot_cmd_fps = -gs_rate - self.k_h_per_s * dev_ft
        elif ph == PHASES["flare"]:
            tau = s.flare_height_ft / max(gs_rate - s.touchdown_sink_fps, 1.0)
            cmd.h_dot_cmd_fps = -max(wheel_height, 0.0) / tau - s.touchdown_sink_fps
            ramp = min(max((t_s - self._t_flare) / max(s.flare_pitch_time_s, 1e-3), 0.0), 1.0)
            cmd.pitch_bias_deg = s.flare_pitch_deg * ramp
        elif ph == PHASES["go_around"]:
            cmd.h_dot_cmd_fps = 10.0
            cmd.throttle = 1.0
        else:
            cmd.h_dot_cmd_fps = 0.0

        if ph == PHASES["intercept"]:
            cmd.track_cmd_deg = (course + s.start_heading_offset_deg) % 360.0
        elif ph != PHASES["touchdown"]:
            offset = 0.0
            if ph in (PHASES["localizer"], PHASES["glide_slope"]) and x <= s.offset_start_x_ft:
                offset = s.lateral_offset_ft
            k_y = self.k_y_per_s * (3.0 if ph >= PHASES["visual"] else 1.0)
            dchi = -k_y * (y - offset) / max(gs_fps, 50.0)
            lim = s.start_heading_offset_deg if ph <= PHASES["localizer"] else 30.0
            lim = max(abs(lim), 5.0) * DEG2RAD
            dchi = min(max(dchi, -lim), lim)
            cmd.track_cmd_deg = (course + dchi * RAD2DEG) % 360.0

        self._wing_down(t_s, height, meas, cmd)

        self.signals = {
            "gs_dev_dots": gs_dots,
            "gs_dev_ft": gs_dev_ft,
            "loc_dev_dots": loc_dots,
            "loc_dev_ft": y,
            "phase": float(self.phase),
            "dist_to_threshold_ft": x,
            "height_ft": height,
            "groundspeed_fps": gs_fps if ground is not None else math.nan,
            "track_deg": track,
            "vt_cmd_fps": cmd.vt_cmd_fps,
        }
        self.track_deg = track
        return cmd

    def _wing_down(self, t_s: float, height: float, meas: Mapping[str, float],
                   cmd: Command) -> None:
        s = self.spec
        if s.wing_down_height_ft is None or self.phase not in (1, 2):
            return
        phi_deg = meas["phi_rad"] * RAD2DEG
        side = 1.0 if s.wing_down_bank_deg >= 0 else -1.0
        if self._wing == "" and height <= s.wing_down_height_ft:
            self._wing, self._wing_t = "down", t_s
            self._once(t_s, "wing_down",
                       f"putting the wing down to {s.wing_down_bank_deg:+.0f} deg")
        if self._wing == "down":
            cmd.phi_cmd_deg = s.wing_down_bank_deg
            reached = side * phi_deg >= 0.9 * abs(s.wing_down_bank_deg)
            if reached and t_s - self._wing_t >= s.wing_down_hold_s:
                self._wing, self._wing_t = "pickup", t_s
                self._once(t_s, "wing_pickup", f"picking up from {phi_deg:+.1f} deg, full wheel")
            elif reached is False and t_s - self._wing_t > 20.0:
                self._wing = "pickup"
                self._once(t_s, "wing_pickup", f"bank {phi_deg:+.1f} deg not reached in 20 s")
        if self._wing == "pickup":
            # full wheel against the bank until it is nearly level
            cmd.wheel_deg = -side * 60.0
            if side * phi_deg <= 0.3 * abs(s.wing_down_bank_deg):
                self._wing = "done"
                self._once(t_s, "wings_level", f"bank {phi_deg:+.1f} deg")


# --------------------------------------------------------------------------- schema


def _table_to(cls: type, table: Mapping[str, Any], where: str) -> Any:
    """A frozen dataclass from a TOML table; unknown keys and bad types are errors."""
    allowed = {f.name: f for f in fields(cls)}
    for key in table:
        if key not in allowed:
            raise ConfigError(
                f"{where}: unknown key {key!r}; allowed: {', '.join(sorted(allowed))}"
            )
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        default = allowed[key].default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise ConfigError(f"{where}.{key}: expected true or false, got {value!r}")
        elif isinstance(default, str):
            if not isinstance(value, str):
                raise ConfigError(f"{where}.{key}: expected a string, got {value!r}")
        else:
            value = table_number(value, f"{where}.{key}")
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def ils_from_table(table: Mapping[str, Any], where: str = "[ils]") -> IlsGeometry:
    """:class:`IlsGeometry` from a scenario's ``[ils]`` table (``om_distance_nm`` allowed)."""
    table = dict(table)
    if "om_distance_nm" in table:
        if "om_distance_ft" in table:
            raise ConfigError(f"{where}: give om_distance_nm or om_distance_ft, not both")
        nm = table_number(table.pop("om_distance_nm"), f"{where}.om_distance_nm")
        table["om_distance_ft"] = nm * 6076.11549
    return _table_to(IlsGeometry, table, where)


def task_from_table(table: Mapping[str, Any], where: str = "[task]") -> TaskSpec:
    """:class:`TaskSpec` from a scenario's ``[task]`` table."""
    return _table_to(TaskSpec, table, where)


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


def wind_from_table(table: Mapping[str, Any], where: str = "[wind]") -> WindSpec:
    """:class:`WindSpec` from a scenario's ``[wind]`` table."""
    allowed = {f.name for f in fields(WindSpec)}
    for key in table:
        if key not in allowed:
            raise ConfigError(
                f"{where}: unknown key {key!r}; allowed: {', '.join(sorted(allowed))}")
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        if key in ("turbulence", "severity"):
            if not isinstance(value, str):
                raise ConfigError(f"{where}.{key}: expected a string, got {value!r}")
            kwargs[key] = value
        else:
            kwargs[key] = table_number(value, f"{where}.{key}")
    try:
        return WindSpec(**kwargs)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


# --------------------------------------------------------------------------- metrics


def _window_mask(th: TimeHistory, start_kinds: tuple[str, ...], end_kinds: tuple[str, ...]
                 ) -> np.ndarray:
    t = th.t_s
    t0 = min((e.t_s for e in th.events if e.kind in start_kinds), default=None)
    t1 = min((e.t_s for e in th.events if e.kind in end_kinds), default=None)
    if t0 is None:
        return np.zeros_like(t, dtype=bool)
    if t1 is None:
        t1 = t[-1]
    return (t >= t0) & (t <= t1)


def _rms(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a * a))) if a.size else math.nan


def _absmax(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.max(np.abs(a))) if a.size else math.nan


def _rate_rms(t: np.ndarray, a: np.ndarray) -> float:
    if a.size < 3:
        return math.nan
    return _rms(np.diff(a) / np.diff(t))


def approach_metrics(th: TimeHistory) -> dict[str, Any]:
    """Approach metrics of one run, for ``metrics.json``.

    Window "OM to 200 ft": from the ``outer_marker`` (or ``gs_capture`` for a
    run started inside it) event to the ``decision_height`` event.

    Returns
    -------
    dict
        ``gs_dev_rms_dots``, ``gs_dev_max_dots``, ``gs_dev_rms_ft``,
        ``gs_dev_max_ft``, the same for ``loc_``; ``vt_error_rms_kt``,
        ``vt_error_max_kt``; ``bank_max_deg`` (OM to flare),
        ``bank_max_visual_deg``; ``stick_rate_rms_in_s``,
        ``wheel_rate_rms_deg_s``, ``stick_rms_in``, ``wheel_rms_deg``,
        ``pedal_rms_in``, ``stick_force_rms_lb``, ``wheel_force_rms_lb`` (OM to
        200 ft); ``theta_error_rms_deg``,
        ``theta_error_max_deg`` (OM to 200 ft, model - host);
        ``nz_rms_g`` (host), ``pilot_nz_rms_g`` (the model's, driven by the
        pilot's inputs only: runner histories); ``lineup_error_ft`` at the flare; touchdown
        ``touchdown_sink_fps``, ``touchdown_x_ft`` (past the threshold),
        ``touchdown_y_ft``; ``wing_pickup_s``; ``disengaged_before_flare``;
        ``phase_reached``; ``standard_pass`` (no intentional offset or wing-down:
        :func:`ils_bar` applies) and ``events`` (kind -> first time, s).
    """
    out: dict[str, Any] = {}
    t = th.t_s
    ils_win = _window_mask(th, ("outer_marker", "gs_capture"), ("decision_height",))
    if not ils_win.any():
        ils_win = np.zeros_like(t, dtype=bool)
    for axis in ("gs", "loc"):
        for unit in ("dots", "ft"):
            name = f"ils/{axis}_dev_{unit}"
            if name in th and ils_win.any():
                v = th[name][ils_win]
                out[f"{axis}_dev_rms_{unit}"] = _rms(v)
                out[f"{axis}_dev_max_{unit}"] = _absmax(v)
            else:
                out[f"{axis}_dev_rms_{unit}"] = math.nan
                out[f"{axis}_dev_max_{unit}"] = math.nan
    vt_name = "host/vt_fps" if "host/vt_fps" in th else "model/vt_fps"
    if vt_name in th and "ils/vt_cmd_fps" in th and ils_win.any():
        err = (th[vt_name] - th["ils/vt_cmd_fps"])[ils_win] * FPS2KT
        out["vt_error_rms_kt"] = _rms(err)
        out["vt_error_max_kt"] = _absmax(err)
    flare_win = _window_mask(th, ("outer_marker", "gs_capture"), ("flare", "touchdown"))
    vis_win = _window_mask(th, ("breakout",), ("flare", "touchdown"))
    phi_name = "host/phi_deg" if "host/phi_deg" in th else "model/phi_deg"
    if phi_name in th:
        out["bank_max_deg"] = _absmax(th[phi_name][flare_win]) if flare_win.any() else math.nan
        out["bank_max_visual_deg"] = _absmax(th[phi_name][vis_win]) if vis_win.any() else math.nan
    for name, key, unit in (("pilot/stick_in", "stick", "in"),
                            ("pilot/wheel_deg", "wheel", "deg"),
                            ("pilot/pedal_in", "pedal", "in")):
        if name in th and ils_win.any():
            out[f"{key}_rms_{unit}"] = _rms(th[name][ils_win])
            if key != "pedal":
                out[f"{key}_rate_rms_{unit}_s"] = _rate_rms(t[ils_win], th[name][ils_win])
    for name, key in (("pilot/stick_lb", "stick"), ("pilot/wheel_lb", "wheel")):
        # what the pilot feels: with a stiff feel a small travel is a large force
        if name in th and ils_win.any():
            out[f"{key}_force_rms_lb"] = _rms(th[name][ils_win])
    if "error/theta_deg" in th and ils_win.any():
        out["theta_error_rms_deg"] = _rms(th["error/theta_deg"][ils_win])
        out["theta_error_max_deg"] = _absmax(th["error/theta_deg"][ils_win])
    nz_name = "host/n_z_g" if "host/n_z_g" in th else "model/n_z_g"
    if nz_name in th and ils_win.any():
        out["nz_rms_g"] = _rms(th[nz_name][ils_win])
    if "model/n_z_g" in th and "vss/engaged" in th and ils_win.any():
        # the analog computer sees only the pilot's inputs: what he commands
        out["pilot_nz_rms_g"] = _rms(th["model/n_z_g"][ils_win])
    flare = th.events_of("flare")
    if flare and "ils/loc_dev_ft" in th:
        k = int(np.searchsorted(t, flare[0].t_s))
        out["lineup_error_ft"] = float(th["ils/loc_dev_ft"][min(k, len(t) - 1)])
    td = th.events_of("touchdown")
    if td and "ils/dist_to_threshold_ft" in th:
        k = min(int(np.searchsorted(t, td[0].t_s)), len(t) - 1)
        hd = "host/h_dot_fps" if "host/h_dot_fps" in th else "model/h_dot_fps"
        if hd in th:
            out["touchdown_sink_fps"] = float(-th[hd][k])
        out["touchdown_x_ft"] = float(-th["ils/dist_to_threshold_ft"][k])
        out["touchdown_y_ft"] = float(th["ils/loc_dev_ft"][k])
    up, lvl = th.events_of("wing_pickup"), th.events_of("wings_level")
    if up and lvl:
        out["wing_pickup_s"] = lvl[0].t_s - up[0].t_s
    dis = [e.t_s for e in th.events if e.kind == "disengage"]
    t_flare = flare[0].t_s if flare else math.inf
    out["disengaged_before_flare"] = bool(dis and min(dis) < t_flare - 1e-9)
    if "ils/phase" in th:
        out["phase_reached"] = PHASE_NAMES.get(int(np.nanmax(th["ils/phase"])), "unknown")
    pilot_meta = th.meta.get("pilot")
    task = pilot_meta.get("task") if isinstance(pilot_meta, dict) else None
    if isinstance(task, dict):
        # the offset and wing-down passes leave the localizer on purpose: ils_bar is the
        # standard approach's bar only
        out["standard_pass"] = (not task.get("lateral_offset_ft")
                                and task.get("wing_down_height_ft") is None)
    first: dict[str, float] = {}
    for e in th.events:
        first.setdefault(e.kind, e.t_s)
    out["events"] = first
    return out


def ils_bar(metrics: Mapping[str, Any], dots: float = 1.0) -> list[str]:
    """Failures of the standard-approach bar (empty list: passed).

    The bar: glide slope and localizer within +/-``dots`` from the outer
    marker to 200 ft, no VSS disengage before the flare, the flare reached
    (a ``flare`` event, or, in metrics.json where the events are left out, a
    ``phase_reached`` at or past the flare).
    """
    bad = []
    worst = {axis: metrics.get(f"{axis}_dev_max_dots") for axis in ("gs", "loc")}
    flown = {axis: v is not None and math.isfinite(v) for axis, v in worst.items()}
    if not any(flown.values()):  # the run ended before the outer marker, or never got there
        bad.append("outer marker to 200 ft not flown")
    for axis, v in worst.items():
        if flown[axis] and v > dots:
            bad.append(f"{axis}_dev_max_dots = {v:.2f} > {dots}")
        elif not flown[axis] and any(flown.values()):
            bad.append(f"{axis}_dev_max_dots not measured")
    if metrics.get("disengaged_before_flare", True):
        bad.append("VSS disengaged before the flare")
    phase = PHASES.get(str(metrics.get("phase_reached")), -1)
    if "flare" not in metrics.get("events", {}) and phase < PHASES["flare"]:
        bad.append("no flare reached")
    return bad


# --------------------------------------------------------------------------- runner slot


def pilot_from_table(table: Mapping[str, Any], where: str = "[pilot]") -> Any:
    """:class:`vsim.task.pilot.PilotParams` from a scenario's ``[pilot]`` table (seed excluded)."""
    from vsim.task.pilot import PilotParams

    if "seed" in table:
        raise ConfigError(f"{where}: key 'seed' not allowed here; the pilot uses scenario.seed")
    return _table_to(PilotParams, table, where)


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
) -> IlsPilot:
    """Build the ILS pilot for one configuration (gains adapted to it).

    Parameters
    ----------
    geom, spec : IlsGeometry, TaskSpec
    params : vsim.task.pilot.PilotParams
    long_model : ct.StateSpace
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
    """
    from vsim.core.modes import longitudinal_modes
    from vsim.targets.lateral import c5a_lateral, delta_a_max_rad
    from vsim.task.pilot import Pilot, adapt_gains, emulated_plants

    lat = c5a_lateral(lat_config)
    th_p, phi_p, lag = emulated_plants(long_model, lat, feel.rad_per_in, delta_a_max_rad())
    w_sp = next((m.omega_n_rad_s for m in longitudinal_modes(long_model)
                 if m.name == "short_period"), None)
    gains = adapt_gains(th_p, phi_p, spec.vt_ref_fps, params, lag, throttle_accel_fps2, w_sp)
    pilot = Pilot(gains, params, dt_s, feel.lb_per_in, throttle_trim,
                  (feel.fwd_limit_in, feel.aft_limit_in))
    return IlsPilot(geom, spec, pilot, gains, dt_s, start_state(geom, spec, wind), host)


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
    mass = float(getattr(host, "mass_slug", 0.0) or 0.0)
    thr = float(getattr(trim, "throttle", 0.5))
    thrust = float(getattr(trim, "thrust_lbf", 0.0))
    # thrust roughly proportional to lever at approach power: accel per unit lever
    accel = thrust / max(thr, 0.05) / mass if mass > 0 and thrust > 0 else 10.0
    accel = min(max(accel, 2.0), 40.0)
    return ils_pilot(geom, spec, params, model, feel, scenario.lat.config, dt_s, thr, accel,
                     wind, host)


def condition_defaults(geom: IlsGeometry, spec: TaskSpec, wind: WindSpec | None = None
                       ) -> dict[str, float]:
    """``[condition]`` keys the task sets: the host is trimmed at the task's start."""
    st = start_state(geom, spec, wind)
    return {"vt_fps": st.vt_fps, "gamma_deg": st.gamma_deg, "h_ft": st.h_ft,
            "psi_deg": st.psi_deg}
