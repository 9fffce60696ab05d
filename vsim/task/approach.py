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

The task's other jobs are in the modules named for them: :mod:`vsim.task.spec`
(the task's and wind's dataclasses, phase codes, start point), :mod:`vsim.task.tables`
(scenario tables), :mod:`vsim.task.metrics` (approach metrics and the ILS bar) and
:mod:`vsim.task.slot` (the runner's pilot slot: task logic + pilot model).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.task.ils import IlsGeometry
from vsim.task.pilot import Command
from vsim.task.spec import (
    PHASES,
    TaskSpec,
    intercept_altitude_ft,
    resolve_gear_height,
)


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

        One function of about 135 lines on purpose: :mod:`vsim.sim.kernels.task` mirrors
        it statement for statement and the kernel tests hold the two bit-equal; split
        alone, it would no longer read beside its compiled copy.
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
