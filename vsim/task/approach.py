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
:class:`~vsim.task.pilot.Command` each step. The logic itself is written once,
as the compiled step :func:`vsim.task.task_law.task_step`; :class:`IlsTask` packs
its parameters and state for it and turns what it writes back into Python.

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

import numpy as np

from vsim.core.flight import MEASUREMENTS
from vsim.core.units import DEG2RAD
from vsim.task import task_law as law
from vsim.task.command import CMD_SIZE
from vsim.task.ils import IlsGeometry
from vsim.task.pilot import Command
from vsim.task.spec import (
    PHASES,
    TASK_SIGNALS,
    TaskSpec,
    intercept_altitude_ft,
    resolve_gear_height,
)


def _flag(value: bool) -> float:
    return 1.0 if value else 0.0


def _none(value: float) -> float | None:
    """A command slot back to the Command's field: NaN is None."""
    return None if math.isnan(value) else value


def pack_params(geom: IlsGeometry, spec: TaskSpec, dt_s: float, k_h_per_s: float,
                k_y_per_s: float, h_int_ft: float) -> np.ndarray:
    """The task law's parameters ``P`` (:mod:`vsim.task.task_law`), world frame.

    Parameters
    ----------
    geom, spec : IlsGeometry, TaskSpec
        ``spec`` with its gear height resolved (:func:`resolve_gear_height`).
    dt_s : float
        Step, s.
    k_h_per_s : float
        The pilot's path-deviation gain, (ft/s) per ft.
    k_y_per_s : float
        The pilot's lateral-deviation gain, (track rad per ft) times ft/s.
    h_int_ft : float
        Intercept altitude above the runway, ft.

    Returns
    -------
    np.ndarray
        float64[``task_law.P_SIZE``]; ``P_START_N/E`` 0 (``IlsTask.step`` is given
        world north/east).
    """
    g, s = geom, spec
    psi = math.radians(g.runway_heading_deg)
    P = np.zeros(law.P_SIZE)
    P[law.P_THR_N], P[law.P_THR_E] = g.threshold_north_ft, g.threshold_east_ft
    P[law.P_COS], P[law.P_SIN] = math.cos(psi), math.sin(psi)
    P[law.P_ELEV], P[law.P_GPIP] = g.runway_elevation_ft, g.gpip_ft
    # two tangents of the same angle, as two spellings computed them (an ulp apart)
    P[law.P_TAN_GS_ILS] = math.tan(math.radians(g.gs_angle_deg))
    P[law.P_TAN_GS] = math.tan(g.gs_angle_deg * DEG2RAD)
    P[law.P_GS_DEG], P[law.P_GS_PER_DOT] = g.gs_angle_deg, g.gs_deg_per_dot
    P[law.P_LOC_ANT], P[law.P_LOC_PER_DOT] = g.loc_antenna_ft, g.loc_deg_per_dot
    P[law.P_GV_A] = 1.0 - math.exp(-dt_s / 1.0)  # the ground velocity's 1 s filter
    P[law.P_DT], P[law.P_K_H], P[law.P_K_Y] = dt_s, k_h_per_s, k_y_per_s
    P[law.P_H_INT], P[law.P_COURSE] = h_int_ft, g.runway_heading_deg
    P[law.P_OM_X], P[law.P_DH] = g.om_distance_ft, g.decision_height_ft
    P[law.P_VT_REF], P[law.P_DESCENT] = s.vt_ref_fps, s.descent_rate_fps
    P[law.P_ON_COURSE] = _flag(s.start_on_course)
    P[law.P_LAT_OFFSET], P[law.P_OFFSET_X] = s.lateral_offset_ft, s.offset_start_x_ft
    P[law.P_WING_ON] = _flag(s.wing_down_height_ft is not None)
    P[law.P_WING_H] = math.nan if s.wing_down_height_ft is None else s.wing_down_height_ft
    P[law.P_WING_BANK], P[law.P_WING_HOLD] = s.wing_down_bank_deg, s.wing_down_hold_s
    P[law.P_FLARE_H], P[law.P_TD_SINK] = s.flare_height_ft, s.touchdown_sink_fps
    P[law.P_FLARE_PITCH], P[law.P_FLARE_PITCH_T] = s.flare_pitch_deg, s.flare_pitch_time_s
    P[law.P_END_GA] = _flag(s.end == "go_around")
    P[law.P_GA_H] = s.go_around_height_ft
    P[law.P_DISENGAGE_AT_FLARE] = _flag(s.disengage_at_flare)
    P[law.P_GEAR_H], P[law.P_HDG_OFFSET] = s.gear_height_ft, s.start_heading_offset_deg
    return P


def initial_state(spec: TaskSpec) -> np.ndarray:
    """The task law's state ``S`` before the first step (:mod:`vsim.task.task_law`)."""
    S = np.zeros(law.S_SIZE)
    S[law.S_PHASE] = PHASES["glide_slope"] if spec.start_on_course else PHASES["intercept"]
    S[law.S_TRACK] = math.nan
    S[law.S_T_END] = math.nan  # no go-around yet
    S[law.S_X_PREV] = math.nan  # no previous step
    return S


@dataclass
class IlsTask:
    """The task logic, stepped once per simulation step.

    Parameters
    ----------
    geom : IlsGeometry
    spec : TaskSpec
    dt_s : float
        Step, s.
    k_h_per_s : float
        The pilot's path-deviation gain ((ft/s) per ft), from his gains.
    k_y_per_s : float
        The pilot's lateral-deviation gain (track rad per ft, times speed).
    event : callable (t_s, kind, message)
        Where events go (the runner's ``HistoryBuffer.event``).

    Attributes
    ----------
    P, S : np.ndarray
        The task law's parameters and state (:mod:`vsim.task.task_law`); ``S``
        changes with every step, and ``phase``, ``done``, ``disengage_requested``,
        ``track_deg`` and ``touchdown`` read it.
    signals : dict
        The last step's ``TASK_SIGNALS`` (ft, dots, deg, ft/s); empty before it.
    """

    geom: IlsGeometry
    spec: TaskSpec
    dt_s: float
    k_h_per_s: float
    k_y_per_s: float
    event: Callable[[float, str, str], None]
    signals: dict[str, float] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        self.spec, _ = resolve_gear_height(self.spec)  # unchanged if IlsPilot resolved it
        self.h_int_ft = intercept_altitude_ft(self.geom, self.spec)
        self.P = pack_params(self.geom, self.spec, self.dt_s, self.k_h_per_s, self.k_y_per_s,
                             self.h_int_ft)
        self.S = initial_state(self.spec)
        # the step's in and out arrays, allocated once
        self._meas = np.zeros(len(MEASUREMENTS))
        self._cmd = np.empty(CMD_SIZE)
        self._sig = np.empty(len(TASK_SIGNALS))
        self._ev_code = np.zeros(law.EV_MAX, dtype=np.int64)
        self._ev_val = np.zeros((law.EV_MAX, 3))

    @property
    def phase(self) -> int:
        """The phase code (:data:`vsim.task.spec.PHASES`)."""
        return int(self.S[law.S_PHASE])

    @property
    def done(self) -> bool:
        """The task ended: touchdown, or 10 s after a go-around."""
        return bool(self.S[law.S_DONE] != 0.0)

    @property
    def disengage_requested(self) -> bool:
        """The task asked the safety pilot to take the airplane (at the flare)."""
        return bool(self.S[law.S_DISENGAGE] != 0.0)

    @property
    def track_deg(self) -> float:
        """The ground track after the last step, deg (NaN before a second position)."""
        return float(self.S[law.S_TRACK])

    @property
    def touchdown(self) -> dict[str, float]:
        """The touchdown (:func:`vsim.task.task_law.touchdown_of`), or {} before it."""
        return law.touchdown_of(self.S)

    def step(self, t_s: float, meas: Mapping[str, float]) -> Command:
        """The pilot's command for this step, from the host's measurements.

        ``meas`` needs ``north_ft``, ``east_ft``, ``h_ft`` (world, ft), ``phi_rad``,
        ``vt_fps`` and ``h_dot_fps``. The events go to ``event`` before it returns.
        """
        m = self._meas
        for i, name in law.MEAS_READ:
            m[i] = meas[name]
        cmd, code, val = self._cmd, self._ev_code, self._ev_val
        n = law.task_step(float(t_s), m, self.P, self.S, cmd, self._sig, code, val)
        for kind, message in law.event_messages(code, val, n):
            self.event(t_s, kind, message)
        self.signals = dict(zip(TASK_SIGNALS, self._sig.tolist(), strict=True))
        h_dot, vt, track, phi, wheel, throttle, bias, gain = cmd.tolist()
        return Command(h_dot_cmd_fps=h_dot, vt_cmd_fps=vt, track_cmd_deg=_none(track),
                       phi_cmd_deg=_none(phi), wheel_deg=_none(wheel), throttle=_none(throttle),
                       pitch_bias_deg=bias, path_gain_scale=gain)
