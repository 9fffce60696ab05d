"""The ILS task logic compiled: :meth:`vsim.task.approach.IlsTask.step` over flat arrays.

The reference is :class:`vsim.task.approach.IlsTask` (``step``, ``_read_ils``,
``_ground_velocity``, ``_once``, ``_wing_down``) with the part of
:meth:`vsim.task.slot.IlsPilot.step` before the pilot model: the trim point's
``start.north_ft``/``east_ft`` added to the host's north/east. :func:`task_step`
does the same arithmetic in the same order, so it gives the same bits.

Arrays
------
``P`` (float64, :data:`P_SIZE`), parameters, fixed for a run:

========================= ==========================================================
slot                      value
========================= ==========================================================
``P_START_N/E``           ``IlsPilot.start.north_ft/east_ft``: trim point, world, ft
``P_THR_N/E``             threshold north/east, world, ft
``P_COS/P_SIN``           cos/sin of the runway heading (``IlsTask._ils_k``)
``P_ELEV``                runway elevation, ft
``P_GPIP``                glide-path intercept point past the threshold, ft
``P_TAN_GS_ILS``          ``tan(radians(gs_angle_deg))`` (the ILS reading's)
``P_GS_DEG``              glide-path angle, deg
``P_GS_PER_DOT``          glide-slope deg per dot
``P_LOC_ANT``             localizer antenna distance from the threshold, ft
``P_LOC_PER_DOT``         localizer deg per dot
``P_GV_A``                ground-velocity filter gain ``1 - exp(-dt/1 s)``
``P_TAN_GS``              ``tan(gs_angle_deg * DEG2RAD)`` (the step's, ``IlsTask._tan_gs``)
``P_DT``                  step, s
``P_K_H``, ``P_K_Y``      the pilot's path and lateral gains (``k_h_per_s``, ``k_y_per_s``)
``P_H_INT``               intercept altitude above the runway, ft
``P_COURSE``              runway heading, deg
``P_OM_X``                outer marker distance, ft
``P_DH``                  decision height, ft
``P_VT_REF`` ...          the :class:`~vsim.task.spec.TaskSpec` fields (flags 0/1;
                          ``P_END_GA`` 1 for ``end = "go_around"``; ``P_WING_ON`` 1 when
                          ``wing_down_height_ft`` is not None)
========================= ==========================================================

``S`` (float64, :data:`S_SIZE`), state, changed in place by :func:`task_step`:

========================= ==========================================================
slot                      value
========================= ==========================================================
``S_PHASE``               phase code (``vsim.task.spec.PHASES``)
``S_DONE``                task.done (0/1)
``S_DISENGAGE``           task.disengage_requested (0/1)
``S_TRACK``               task.track_deg after the step, deg (NaN at the first step)
``S_HAVE_PREV``           1 once a position is kept (``_prev_ne`` not None)
``S_PREV_N/E``            ``_prev_ne``, ft
``S_GV_N/E``              ``_gv``: filtered ground velocity, ft/s
``S_WING``                ``_wing``: 0 "", 1 "down", 2 "pickup", 3 "done"
``S_WING_T``              ``_wing_t``, s
``S_T_END``               ``_t_end``, s (NaN: None)
``S_X_PREV``              ``_x_prev``, ft (NaN: None)
``S_T_FLARE``             ``_t_flare``, s
``S_TD_HAVE``             1 once ``touchdown`` is filled; ``S_TD_T``, ``S_TD_SINK``,
                          ``S_TD_X``, ``S_TD_Y``, ``S_TD_VT`` its values
``S_SEEN + k``            1 when event kind ``KINDS[k]`` was raised (``_seen``)
========================= ==========================================================

Events: :func:`task_step` writes the events it raised, in order, as a code
(``EV_*``: the kind and which message branch) and up to three values
(``ev_val[i, 0:3]``; further columns are not written); :func:`event_messages`
turns them into the reference's ``(kind, message)`` pairs.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vsim.core.flight import INDEX
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.sim.kernels import (
    CMD_HDOT,
    CMD_PATH_GAIN,
    CMD_PHI,
    CMD_PITCH_BIAS,
    CMD_THROTTLE,
    CMD_TRACK,
    CMD_VT,
    CMD_WHEEL,
    jit,
)

# --- the measurements the task reads (vsim.core.flight.MEASUREMENTS; compile-time constants,
# and vsim.sim.kernels.cache_dir hashes vsim/core/flight.py, so a reordering there re-compiles)
M_PHI = INDEX["phi_rad"]
M_VT = INDEX["vt_fps"]
M_H_DOT = INDEX["h_dot_fps"]
M_H = INDEX["h_ft"]
M_NORTH = INDEX["north_ft"]
M_EAST = INDEX["east_ft"]

# --- phases (vsim.task.spec.PHASES)
PH_INTERCEPT = 0
PH_LOCALIZER = 1
PH_GLIDE_SLOPE = 2
PH_VISUAL = 3
PH_FLARE = 4
PH_TOUCHDOWN = 5
PH_GO_AROUND = 6

# --- P: parameters
P_START_N = 0
P_START_E = 1
P_THR_N = 2
P_THR_E = 3
P_COS = 4
P_SIN = 5
P_ELEV = 6
P_GPIP = 7
P_TAN_GS_ILS = 8
P_GS_DEG = 9
P_GS_PER_DOT = 10
P_LOC_ANT = 11
P_LOC_PER_DOT = 12
P_GV_A = 13
P_TAN_GS = 14
P_DT = 15
P_K_H = 16
P_K_Y = 17
P_H_INT = 18
P_COURSE = 19
P_OM_X = 20
P_DH = 21
P_VT_REF = 22
P_DESCENT = 23
P_ON_COURSE = 24
P_LAT_OFFSET = 25
P_OFFSET_X = 26
P_WING_ON = 27
P_WING_H = 28
P_WING_BANK = 29
P_WING_HOLD = 30
P_FLARE_H = 31
P_TD_SINK = 32
P_FLARE_PITCH = 33
P_FLARE_PITCH_T = 34
P_END_GA = 35
P_GA_H = 36
P_DISENGAGE_AT_FLARE = 37
P_GEAR_H = 38
P_HDG_OFFSET = 39
P_SIZE = 40

# --- S: state
S_PHASE = 0
S_DONE = 1
S_DISENGAGE = 2
S_TRACK = 3
S_HAVE_PREV = 4
S_PREV_N = 5
S_PREV_E = 6
S_GV_N = 7
S_GV_E = 8
S_WING = 9
S_WING_T = 10
S_T_END = 11
S_X_PREV = 12
S_T_FLARE = 13
S_TD_HAVE = 14
S_TD_T = 15
S_TD_SINK = 16
S_TD_X = 17
S_TD_Y = 18
S_TD_VT = 19
S_SEEN = 20  # S_SEEN + k: kind KINDS[k] raised

#: event kinds, the seen-set's slots (S_SEEN + index)
KINDS = ("loc_capture", "gs_capture", "outer_marker", "offset_start", "wing_down",
         "wing_pickup", "wings_level", "decision_height", "breakout", "flare",
         "disengage_request", "touchdown", "go_around")
K_LOC = 0
K_GS = 1
K_OM = 2
K_OFFSET = 3
K_WING_DOWN = 4
K_PICKUP = 5
K_LEVEL = 6
K_DH = 7
K_BREAKOUT = 8
K_FLARE = 9
K_DISENGAGE = 10
K_TOUCHDOWN = 11
K_GO_AROUND = 12
S_SIZE = S_SEEN + len(KINDS)

_WING_STATES = ("", "down", "pickup", "done")

# --- event codes: kind and message branch
EV_LOC_START = 0  # started established on the localizer
EV_LOC_ALIVE = 1  # (loc_dots, y)
EV_LOC_AT = 2  # (loc_dots,): unreachable in the reference (kept for its sake)
EV_GS_START = 3  # (x,)
EV_GS_AT = 4  # (gs_dots, x)
EV_OM = 5  # (height, gs_dots)
EV_OFFSET = 6  # (lateral_offset_ft,)
EV_DH = 7  # (gs_dots, loc_dots)
EV_BREAKOUT = 8  # (y,)
EV_FLARE = 9  # (h_dot, y)
EV_DISENGAGE = 10  # ()
EV_TOUCHDOWN = 11  # (-h_dot, -x, y)
EV_GO_AROUND = 12  # (wheel_height,)
EV_WING_DOWN = 13  # (wing_down_bank_deg,)
EV_PICKUP = 14  # (phi_deg,)
EV_PICKUP_TIMEOUT = 15  # (phi_deg,)
EV_WINGS_LEVEL = 16  # (phi_deg,)
#: most events one step can raise (every kind at most once, touchdown xor go-around)
EV_MAX = 16

_MESSAGES: dict[int, tuple[str, Any]] = {
    EV_LOC_START: ("loc_capture", lambda v: "started established on the localizer"),
    EV_LOC_ALIVE: ("loc_capture",
                   lambda v: f"localizer alive at {v[0]:+.2f} dots, y {v[1]:.0f} ft"),
    EV_LOC_AT: ("loc_capture", lambda v: f"localizer at {v[0]:+.2f} dots"),
    EV_GS_START: ("gs_capture", lambda v: f"started on the glide slope, {v[0]:.0f} ft to go"),
    EV_GS_AT: ("gs_capture", lambda v: f"glide slope at {v[0]:+.2f} dots, {v[1]:.0f} ft to go"),
    EV_OM: ("outer_marker", lambda v: f"height {v[0]:.0f} ft, gs {v[1]:+.2f} dots"),
    EV_OFFSET: ("offset_start", lambda v: f"flying {v[0]:+.0f} ft offset"),
    EV_DH: ("decision_height", lambda v: f"gs {v[0]:+.2f} dots, loc {v[1]:+.2f} dots"),
    EV_BREAKOUT: ("breakout", lambda v: f"VFR, {v[0]:+.0f} ft from centreline"),
    EV_FLARE: ("flare", lambda v: f"sink {v[0]:.1f} ft/s, y {v[1]:+.0f} ft"),
    EV_DISENGAGE: ("disengage_request", lambda v: "safety pilot takes the airplane"),
    EV_TOUCHDOWN: ("touchdown", lambda v: (f"sink {v[0]:.1f} ft/s, {v[1]:.0f} ft past "
                                           f"threshold, y {v[2]:+.0f} ft")),
    EV_GO_AROUND: ("go_around", lambda v: f"low approach at {v[0]:.1f} ft"),
    EV_WING_DOWN: ("wing_down", lambda v: f"putting the wing down to {v[0]:+.0f} deg"),
    EV_PICKUP: ("wing_pickup", lambda v: f"picking up from {v[0]:+.1f} deg, full wheel"),
    EV_PICKUP_TIMEOUT: ("wing_pickup", lambda v: f"bank {v[0]:+.1f} deg not reached in 20 s"),
    EV_WINGS_LEVEL: ("wings_level", lambda v: f"bank {v[0]:+.1f} deg"),
}


def _none_nan(value: float | None) -> float:
    return math.nan if value is None else float(value)


def pack_task(ils_pilot: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(P, S)`` for ``ils_pilot.task`` in its current state, with the pilot's start offsets.

    Parameters
    ----------
    ils_pilot : vsim.task.slot.IlsPilot
        Read only (``.task`` and ``.start``); not modified.

    Returns
    -------
    P, S : np.ndarray
        float64 arrays of :data:`P_SIZE` and :data:`S_SIZE` (module docstring).
    """
    task, start = ils_pilot.task, ils_pilot.start
    g, s = task.geom, task.spec
    tn, te, c, sn, elev, gpip, tan_gs, gs_deg, gs_per_dot, loc_ant, loc_per_dot = task._ils_k
    P = np.zeros(P_SIZE)
    P[P_START_N], P[P_START_E] = start.north_ft, start.east_ft
    P[P_THR_N], P[P_THR_E], P[P_COS], P[P_SIN] = tn, te, c, sn
    P[P_ELEV], P[P_GPIP], P[P_TAN_GS_ILS], P[P_GS_DEG] = elev, gpip, tan_gs, gs_deg
    P[P_GS_PER_DOT], P[P_LOC_ANT], P[P_LOC_PER_DOT] = gs_per_dot, loc_ant, loc_per_dot
    P[P_GV_A], P[P_TAN_GS], P[P_DT] = task._gv_a, task._tan_gs, task.dt_s
    P[P_K_H], P[P_K_Y], P[P_H_INT] = task.k_h_per_s, task.k_y_per_s, task.h_int_ft
    P[P_COURSE], P[P_OM_X], P[P_DH] = g.runway_heading_deg, g.om_distance_ft, g.decision_height_ft
    P[P_VT_REF], P[P_DESCENT] = s.vt_ref_fps, s.descent_rate_fps
    P[P_ON_COURSE] = 1.0 if s.start_on_course else 0.0
    P[P_LAT_OFFSET], P[P_OFFSET_X] = s.lateral_offset_ft, s.offset_start_x_ft
    P[P_WING_ON] = 0.0 if s.wing_down_height_ft is None else 1.0
    P[P_WING_H] = _none_nan(s.wing_down_height_ft)
    P[P_WING_BANK], P[P_WING_HOLD] = s.wing_down_bank_deg, s.wing_down_hold_s
    P[P_FLARE_H], P[P_TD_SINK] = s.flare_height_ft, s.touchdown_sink_fps
    P[P_FLARE_PITCH], P[P_FLARE_PITCH_T] = s.flare_pitch_deg, s.flare_pitch_time_s
    P[P_END_GA] = 1.0 if s.end == "go_around" else 0.0
    P[P_GA_H] = s.go_around_height_ft
    P[P_DISENGAGE_AT_FLARE] = 1.0 if s.disengage_at_flare else 0.0
    P[P_GEAR_H], P[P_HDG_OFFSET] = s.gear_height_ft, s.start_heading_offset_deg

    S = np.zeros(S_SIZE)
    S[S_PHASE] = task.phase
    S[S_DONE] = 1.0 if task.done else 0.0
    S[S_DISENGAGE] = 1.0 if task.disengage_requested else 0.0
    S[S_TRACK] = getattr(task, "track_deg", math.nan)  # set by the first step
    if task._prev_ne is not None:
        S[S_HAVE_PREV] = 1.0
        S[S_PREV_N], S[S_PREV_E] = task._prev_ne
    S[S_GV_N], S[S_GV_E] = task._gv
    S[S_WING] = _WING_STATES.index(task._wing)
    S[S_WING_T] = task._wing_t
    S[S_T_END] = _none_nan(task._t_end)
    S[S_X_PREV] = _none_nan(task._x_prev)
    S[S_T_FLARE] = task._t_flare
    if task.touchdown:
        td = task.touchdown
        S[S_TD_HAVE] = 1.0
        S[S_TD_T], S[S_TD_SINK], S[S_TD_X] = td["t_s"], td["sink_fps"], td["x_past_threshold_ft"]
        S[S_TD_Y], S[S_TD_VT] = td["y_ft"], td["vt_fps"]
    for kind in task._seen:
        S[S_SEEN + KINDS.index(kind)] = 1.0  # an unknown kind is a ValueError: say so
    return P, S


def touchdown_of(S: np.ndarray) -> dict[str, float]:
    """``IlsTask.touchdown`` from the state: the touchdown's values, or {} before it."""
    if S[S_TD_HAVE] == 0.0:
        return {}
    return {"t_s": float(S[S_TD_T]), "sink_fps": float(S[S_TD_SINK]),
            "x_past_threshold_ft": float(S[S_TD_X]), "y_ft": float(S[S_TD_Y]),
            "vt_fps": float(S[S_TD_VT])}


def event_messages(ev_code: np.ndarray, ev_val: np.ndarray, n: int) -> list[tuple[str, str]]:
    """The ``(kind, message)`` pairs of the first ``n`` events, as the reference words them."""
    out = []
    for i in range(int(n)):
        kind, fmt = _MESSAGES[int(ev_code[i])]
        # Python floats, formatted as the reference formats its floats
        out.append((kind, fmt([float(v) for v in ev_val[i, :3]])))
    return out


@jit
def _once(S, kind, code, ev_code, ev_val, n, v0, v1, v2):
    """``IlsTask._once``: raise ``code`` unless ``kind`` was raised; the new event count."""
    if S[S_SEEN + kind] != 0.0:
        return n
    S[S_SEEN + kind] = 1.0
    ev_code[n] = code
    ev_val[n, 0] = v0
    ev_val[n, 1] = v1
    ev_val[n, 2] = v2
    return n + 1


@jit
def task_step(t_s, meas, P, S, cmd, sig, ev_code, ev_val):
    """One task step: ``IlsPilot.step``'s offsets, then ``IlsTask.step``.

    Parameters
    ----------
    t_s : float
        Time, s.
    meas : float64[:]
        The host's measurements (``vsim.core.flight.MEASUREMENTS`` order; north/east from
        the trim point, ft), as ``IlsPilot.step`` gets them.
    P, S : float64[:]
        Parameters and state (module docstring); ``S`` changes in place.
    cmd : float64[8]
        Out: the :class:`vsim.task.pilot.Command` (``CMD_*`` slots, NaN for None).
    sig : float64[10]
        Out: ``task.signals`` in ``vsim.task.spec.TASK_SIGNALS`` order.
    ev_code : int64[16]
        Out: codes (``EV_*``) of the events raised this step, in order.
    ev_val : float64[16, 6]
        Out: their values (columns 0..2).

    Returns
    -------
    int
        How many events were raised.
    """
    n = 0
    nan = math.nan
    north = P[P_START_N] + meas[M_NORTH]
    east = P[P_START_E] + meas[M_EAST]
    h = meas[M_H]

    # --- _read_ils
    dn = north - P[P_THR_N]
    de = east - P[P_THR_E]
    c = P[P_COS]
    sn = P[P_SIN]
    x = -(dn * c + de * sn)
    y = -dn * sn + de * c
    height = h - P[P_ELEV]
    gpip = P[P_GPIP]
    gs_dev_deg = math.degrees(math.atan2(height, max(x + gpip, 100.0))) - P[P_GS_DEG]
    gs_dev_ft = height - (x + gpip) * P[P_TAN_GS_ILS]
    loc_dev_deg = math.degrees(math.atan2(y, max(x + P[P_LOC_ANT], 100.0)))
    gs_dots = gs_dev_deg / P[P_GS_PER_DOT]
    loc_dots = loc_dev_deg / P[P_LOC_PER_DOT]

    # --- _ground_velocity
    if S[S_HAVE_PREV] == 0.0:
        S[S_HAVE_PREV] = 1.0
        S[S_PREV_N] = north
        S[S_PREV_E] = east
        have_ground = False
        gs_fps = meas[M_VT]
        track = nan
    else:
        dt = P[P_DT]
        vn = (north - S[S_PREV_N]) / dt
        ve = (east - S[S_PREV_E]) / dt
        S[S_PREV_N] = north
        S[S_PREV_E] = east
        a = P[P_GV_A]
        gvn = S[S_GV_N]
        gve = S[S_GV_E]
        if gvn == 0.0 and gve == 0.0:
            gvn = vn
            gve = ve
        else:
            gvn = gvn + a * (vn - gvn)
            gve = gve + a * (ve - gve)
        S[S_GV_N] = gvn
        S[S_GV_E] = gve
        have_ground = True
        gs_fps = math.sqrt(gvn * gvn + gve * gve)
        track = math.degrees(math.atan2(gve, gvn))
    course = P[P_COURSE]
    gs_rate = gs_fps * P[P_TAN_GS]
    wheel_height = height - P[P_GEAR_H]

    # --- phase transitions and events
    phase = int(S[S_PHASE])
    if P[P_ON_COURSE] != 0.0:
        n = _once(S, K_LOC, EV_LOC_START, ev_code, ev_val, n, nan, nan, nan)
        n = _once(S, K_GS, EV_GS_START, ev_code, ev_val, n, x, nan, nan)
    if phase == PH_INTERCEPT and abs(loc_dots) < 2.0 and x > 0:
        phase = PH_LOCALIZER
        n = _once(S, K_LOC, EV_LOC_ALIVE, ev_code, ev_val, n, loc_dots, y, nan)
    if phase <= PH_LOCALIZER and x > 0:
        lead_ft = gs_rate * 3.0
        if gs_dev_ft > -lead_ft and abs(loc_dots) < 2.0:
            if phase == PH_INTERCEPT:
                n = _once(S, K_LOC, EV_LOC_AT, ev_code, ev_val, n, loc_dots, nan, nan)
            phase = PH_GLIDE_SLOPE
            n = _once(S, K_GS, EV_GS_AT, ev_code, ev_val, n, gs_dots, x, nan)
    x_prev = S[S_X_PREV]  # NaN (None) compares false
    if x_prev > P[P_OM_X] and P[P_OM_X] >= x:
        n = _once(S, K_OM, EV_OM, ev_code, ev_val, n, height, gs_dots, nan)
    S[S_X_PREV] = x
    if P[P_LAT_OFFSET] != 0 and x <= P[P_OFFSET_X]:
        n = _once(S, K_OFFSET, EV_OFFSET, ev_code, ev_val, n, P[P_LAT_OFFSET], nan, nan)
    if phase == PH_GLIDE_SLOPE and height <= P[P_DH]:
        phase = PH_VISUAL
        n = _once(S, K_DH, EV_DH, ev_code, ev_val, n, gs_dots, loc_dots, nan)
        n = _once(S, K_BREAKOUT, EV_BREAKOUT, ev_code, ev_val, n, y, nan, nan)
    if phase == PH_VISUAL and wheel_height <= P[P_FLARE_H]:
        phase = PH_FLARE
        S[S_T_FLARE] = t_s
        n = _once(S, K_FLARE, EV_FLARE, ev_code, ev_val, n, meas[M_H_DOT], y, nan)
        if P[P_DISENGAGE_AT_FLARE] != 0.0 and S[S_DISENGAGE] == 0.0:
            S[S_DISENGAGE] = 1.0
            n = _once(S, K_DISENGAGE, EV_DISENGAGE, ev_code, ev_val, n, nan, nan, nan)
    if phase == PH_FLARE:
        if P[P_END_GA] != 0.0 and wheel_height <= P[P_GA_H]:
            phase = PH_GO_AROUND
            n = _once(S, K_GO_AROUND, EV_GO_AROUND, ev_code, ev_val, n, wheel_height, nan, nan)
            S[S_T_END] = t_s + 10.0
        elif wheel_height <= 0.0:
            phase = PH_TOUCHDOWN
            S[S_TD_HAVE] = 1.0
            S[S_TD_T] = t_s
            S[S_TD_SINK] = -meas[M_H_DOT]
            S[S_TD_X] = -x
            S[S_TD_Y] = y
            S[S_TD_VT] = meas[M_VT]
            n = _once(S, K_TOUCHDOWN, EV_TOUCHDOWN, ev_code, ev_val, n, -meas[M_H_DOT], -x, y)
            S[S_DONE] = 1.0
    if t_s >= S[S_T_END]:  # NaN (None) compares false
        S[S_DONE] = 1.0
    S[S_PHASE] = phase

    # --- guidance: what the pilot aims at
    vt_cmd = P[P_VT_REF]
    h_dot_cmd = 0.0
    track_cmd = nan
    phi_cmd = nan
    wheel_cmd = nan
    throttle_cmd = nan
    pitch_bias = 0.0
    ph = phase
    k_h = P[P_K_H]
    if ph == PH_INTERCEPT or ph == PH_LOCALIZER:
        dh = height - P[P_H_INT]
        h_dot_cmd = min(max(-k_h * dh, -P[P_DESCENT]), P[P_DESCENT])
    elif ph == PH_GLIDE_SLOPE or ph == PH_VISUAL:
        dev_ft = gs_dev_ft
        if ph == PH_GLIDE_SLOPE:
            peg = min(max(gs_dots, -2.5), 2.5)
            if abs(gs_dots) > 1e-9:
                dev_ft = dev_ft * (peg / gs_dots)
        h_dot_cmd = -gs_rate - k_h * dev_ft
    elif ph == PH_FLARE:
        sink = P[P_TD_SINK]
        tau = P[P_FLARE_H] / max(gs_rate - sink, 1.0)
        h_dot_cmd = -max(wheel_height, 0.0) / tau - sink
        ramp = min(max((t_s - S[S_T_FLARE]) / max(P[P_FLARE_PITCH_T], 1e-3), 0.0), 1.0)
        pitch_bias = P[P_FLARE_PITCH] * ramp
    elif ph == PH_GO_AROUND:
        h_dot_cmd = 10.0
        throttle_cmd = 1.0
    else:
        h_dot_cmd = 0.0

    if ph == PH_INTERCEPT:
        track_cmd = (course + P[P_HDG_OFFSET]) % 360.0
    elif ph != PH_TOUCHDOWN:
        offset = 0.0
        if (ph == PH_LOCALIZER or ph == PH_GLIDE_SLOPE) and x <= P[P_OFFSET_X]:
            offset = P[P_LAT_OFFSET]
        k_y = P[P_K_Y] * (3.0 if ph >= PH_VISUAL else 1.0)
        dchi = -k_y * (y - offset) / max(gs_fps, 50.0)
        lim = P[P_HDG_OFFSET] if ph <= PH_LOCALIZER else 30.0
        lim = max(abs(lim), 5.0) * DEG2RAD
        dchi = min(max(dchi, -lim), lim)
        track_cmd = (course + dchi * RAD2DEG) % 360.0

    # --- _wing_down
    if P[P_WING_ON] != 0.0 and (ph == PH_LOCALIZER or ph == PH_GLIDE_SLOPE):
        phi_deg = meas[M_PHI] * RAD2DEG
        bank = P[P_WING_BANK]
        side = 1.0 if bank >= 0 else -1.0
        wing = S[S_WING]
        if wing == 0.0 and height <= P[P_WING_H]:
            wing = 1.0
            S[S_WING_T] = t_s
            n = _once(S, K_WING_DOWN, EV_WING_DOWN, ev_code, ev_val, n, bank, nan, nan)
        if wing == 1.0:
            phi_cmd = bank
            reached = side * phi_deg >= 0.9 * abs(bank)
            if reached and t_s - S[S_WING_T] >= P[P_WING_HOLD]:
                wing = 2.0
                S[S_WING_T] = t_s
                n = _once(S, K_PICKUP, EV_PICKUP, ev_code, ev_val, n, phi_deg, nan, nan)
            elif not reached and t_s - S[S_WING_T] > 20.0:
                wing = 2.0
                n = _once(S, K_PICKUP, EV_PICKUP_TIMEOUT, ev_code, ev_val, n, phi_deg, nan,
                          nan)
        if wing == 2.0:
            wheel_cmd = -side * 60.0
            if side * phi_deg <= 0.3 * abs(bank):
                wing = 3.0
                n = _once(S, K_LEVEL, EV_WINGS_LEVEL, ev_code, ev_val, n, phi_deg, nan, nan)
        S[S_WING] = wing

    cmd[CMD_HDOT] = h_dot_cmd
    cmd[CMD_VT] = vt_cmd
    cmd[CMD_TRACK] = track_cmd
    cmd[CMD_PHI] = phi_cmd
    cmd[CMD_WHEEL] = wheel_cmd
    cmd[CMD_THROTTLE] = throttle_cmd
    cmd[CMD_PITCH_BIAS] = pitch_bias
    cmd[CMD_PATH_GAIN] = 1.0

    sig[0] = gs_dots
    sig[1] = gs_dev_ft
    sig[2] = loc_dots
    sig[3] = y
    sig[4] = float(phase)
    sig[5] = x
    sig[6] = height
    sig[7] = gs_fps if have_ground else nan
    sig[8] = track
    sig[9] = vt_cmd
    S[S_TRACK] = track
    return n

