"""The ILS task logic, written once: a ``@jit`` step over flat float64 arrays.

:class:`vsim.task.approach.IlsTask` packs its geometry, spec and gains into
``P`` and its state into ``S`` and calls :func:`task_step` from Python; the
compiled loop (:mod:`vsim.sim.kernels.loop`) calls the same function on a copy
taken by :func:`pack_task`. What the task does (phases, events, guidance) is
documented in :mod:`vsim.task.approach`.

Arrays
------
``P`` (float64, :data:`P_SIZE`), parameters, fixed for a run:

========================= ==========================================================
slot                      value
========================= ==========================================================
``P_START_N/E``           added to the measured north/east, ft: 0 for ``IlsTask.step``
                          (world frame), the trim point in :func:`pack_task` (the
                          compiled loop measures from it)
``P_THR_N/E``             threshold north/east, world, ft
``P_COS/P_SIN``           cos/sin of the runway heading
``P_ELEV``                runway elevation, ft
``P_GPIP``                glide-path intercept point past the threshold, ft
``P_TAN_GS_ILS``          ``tan(radians(gs_angle_deg))`` (the ILS reading's)
``P_GS_DEG``              glide-path angle, deg
``P_GS_PER_DOT``          glide-slope deg per dot
``P_LOC_ANT``             localizer antenna distance from the threshold, ft
``P_LOC_PER_DOT``         localizer deg per dot
``P_GV_A``                ground-velocity filter gain ``1 - exp(-dt/1 s)``
``P_TAN_GS``              ``tan(gs_angle_deg * DEG2RAD)`` (the guidance's; it may
                          differ from ``P_TAN_GS_ILS`` by an ulp, and both are kept)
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
``S_DONE``                the task ended (0/1): touchdown, or 10 s after a go-around
``S_DISENGAGE``           the safety pilot is asked to take over (0/1)
``S_TRACK``               ground track after the step, deg (NaN at the first step)
``S_HAVE_PREV``           1 once a position is kept
``S_PREV_N/E``            the last position, ft
``S_GV_N/E``              filtered ground velocity, ft/s (0, 0: none yet)
``S_WING``                wing-down state: 0 not started, 1 down, 2 pickup, 3 done
``S_WING_T``              when the wing-down state last changed, s
``S_T_END``               when a go-around ends the task, s (NaN: no go-around)
``S_X_PREV``              the last distance to go, ft (NaN: none yet)
``S_T_FLARE``             when the flare began, s
``S_TD_HAVE``             1 once touched down; ``S_TD_T``, ``S_TD_SINK``, ``S_TD_X``,
                          ``S_TD_Y``, ``S_TD_VT`` the touchdown's values
``S_SEEN + k``            1 when event kind ``KINDS[k]`` was raised
========================= ==========================================================

Events: :func:`task_step` writes the events it raised, in order, as a code
(``EV_*``: the kind and which message branch) and up to three values
(``ev_val[i, 0:3]``; further columns are not written); :func:`event_messages`
turns them into ``(kind, message)`` pairs.

``cmd`` (float64, :data:`CMD_SIZE`) is the :class:`vsim.task.pilot.Command` the
task gives the pilot, NaN for a field that is None (``CMD_*`` slots).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from vsim.core.compiled import jit
from vsim.core.flight import INDEX
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.task.command import (
    CMD_HDOT,
    CMD_PATH_GAIN,
    CMD_PHI,
    CMD_PITCH_BIAS,
    CMD_THROTTLE,
    CMD_TRACK,
    CMD_VT,
    CMD_WHEEL,
)
from vsim.task.spec import PHASES

# --- the measurements the task reads (vsim.core.flight.MEASUREMENTS; compile-time constants,
# and vsim.core.compiled.cache_dir hashes vsim/core/flight.py, so a reordering there re-compiles)
M_PHI = INDEX["phi_rad"]
M_VT = INDEX["vt_fps"]
M_H_DOT = INDEX["h_dot_fps"]
M_H = INDEX["h_ft"]
M_NORTH = INDEX["north_ft"]
M_EAST = INDEX["east_ft"]
#: the measurement names the step reads, with their slots
MEAS_READ: tuple[tuple[int, str], ...] = tuple(
    (INDEX[k], k) for k in ("phi_rad", "vt_fps", "h_dot_fps", "h_ft", "north_ft", "east_ft"))

# --- phases (vsim.task.spec.PHASES), as int globals numba freezes
PH_INTERCEPT = PHASES["intercept"]
PH_LOCALIZER = PHASES["localizer"]
PH_GLIDE_SLOPE = PHASES["glide_slope"]
PH_VISUAL = PHASES["visual"]
PH_FLARE = PHASES["flare"]
PH_TOUCHDOWN = PHASES["touchdown"]
PH_GO_AROUND = PHASES["go_around"]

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

# --- wing-down states (S_WING)
W_NONE = 0.0
W_DOWN = 1.0
W_PICKUP = 2.0
W_DONE = 3.0

# --- event codes: kind and message branch
EV_LOC_START = 0  # started established on the localizer
EV_LOC_ALIVE = 1  # (loc_dots, y)
EV_LOC_AT = 2  # (loc_dots,): unreachable (the localizer captures first), kept as written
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

_MESSAGES: dict[int, tuple[str, Callable[[list[float]], str]]] = {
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
    # a sink is positive down in every message (h_dot is climb positive, docs/conventions.md):
    # the flare's value is h_dot, the touchdown's already -h_dot
    EV_FLARE: ("flare", lambda v: f"sink {-v[0] + 0.0:.1f} ft/s, y {v[1]:+.0f} ft"),
    EV_DISENGAGE: ("disengage_request", lambda v: "safety pilot takes the airplane"),
    EV_TOUCHDOWN: ("touchdown", lambda v: (f"sink {v[0]:.1f} ft/s, {v[1]:.0f} ft past "
                                           f"threshold, y {v[2]:+.0f} ft")),
    EV_GO_AROUND: ("go_around", lambda v: f"low approach at {v[0]:.1f} ft"),
    EV_WING_DOWN: ("wing_down", lambda v: f"putting the wing down to {v[0]:+.0f} deg"),
    EV_PICKUP: ("wing_pickup", lambda v: f"picking up from {v[0]:+.1f} deg, full wheel"),
    EV_PICKUP_TIMEOUT: ("wing_pickup", lambda v: f"bank {v[0]:+.1f} deg not reached in 20 s"),
    EV_WINGS_LEVEL: ("wings_level", lambda v: f"bank {v[0]:+.1f} deg"),
}


def pack_task(ils_pilot: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(P, S)`` for the compiled loop: copies of ``ils_pilot.task``'s, start offsets in.

    The compiled loop measures north/east from the trim point (as ``IlsPilot.step``
    gets them), so the copy of ``P`` adds the trim point back inside the step.

    Parameters
    ----------
    ils_pilot : vsim.task.slot.IlsPilot
        Read only (``.task.P``, ``.task.S`` and ``.start``); not modified.

    Returns
    -------
    P, S : np.ndarray
        float64 arrays of :data:`P_SIZE` and :data:`S_SIZE` (module docstring).
    """
    task, start = ils_pilot.task, ils_pilot.start
    P = np.array(task.P, dtype=np.float64)
    P[P_START_N], P[P_START_E] = start.north_ft, start.east_ft
    return P, np.array(task.S, dtype=np.float64)


def touchdown_of(S: np.ndarray) -> dict[str, float]:
    """The touchdown's values from the state, or {} before it.

    Keys ``t_s`` (s), ``sink_fps`` (ft/s, positive down), ``x_past_threshold_ft``,
    ``y_ft`` (right of centreline, ft) and ``vt_fps`` (airspeed, ft/s).
    """
    if S[S_TD_HAVE] == 0.0:
        return {}
    return {"t_s": float(S[S_TD_T]), "sink_fps": float(S[S_TD_SINK]),
            "x_past_threshold_ft": float(S[S_TD_X]), "y_ft": float(S[S_TD_Y]),
            "vt_fps": float(S[S_TD_VT])}


def event_messages(ev_code: np.ndarray, ev_val: np.ndarray, n: int) -> list[tuple[str, str]]:
    """The ``(kind, message)`` pairs of the first ``n`` events :func:`task_step` wrote."""
    out = []
    for i in range(int(n)):
        kind, fmt = _MESSAGES[int(ev_code[i])]
        # Python floats: an f-string formats a numpy float64 its own way
        out.append((kind, fmt([float(v) for v in ev_val[i, :3]])))
    return out


@jit
def _once(S: np.ndarray, kind: int, code: int, ev_code: np.ndarray, ev_val: np.ndarray,
          n: int, v0: float, v1: float, v2: float) -> int:
    """Raise event ``code`` with values ``v0..v2`` unless ``kind`` was raised; the new count."""
    if S[S_SEEN + kind] != 0.0:
        return n
    S[S_SEEN + kind] = 1.0
    ev_code[n] = code
    ev_val[n, 0] = v0
    ev_val[n, 1] = v1
    ev_val[n, 2] = v2
    return n + 1


@jit
def _read_ils(P: np.ndarray, north: float, east: float, h: float
              ) -> tuple[float, float, float, float, float, float]:
    """:func:`vsim.task.ils.read_ils` for one point (world ft): the runway frame and needles.

    Returns ``(x_ft, y_ft, height_ft, gs_dev_dots, gs_dev_ft, loc_dev_dots)``: distance
    to go, right of centreline, above the runway, and the raw (unpegged) deviations.
    """
    dn = north - P[P_THR_N]
    de = east - P[P_THR_E]
    c = P[P_COS]
    sn = P[P_SIN]
    x = -(dn * c + de * sn)
    y = -dn * sn + de * c
    height = h - P[P_ELEV]
    gpip = P[P_GPIP]
    # the 100 ft floor keeps the angles finite over and past the antennas
    gs_dev_deg = math.degrees(math.atan2(height, max(x + gpip, 100.0))) - P[P_GS_DEG]
    gs_dev_ft = height - (x + gpip) * P[P_TAN_GS_ILS]
    loc_dev_deg = math.degrees(math.atan2(y, max(x + P[P_LOC_ANT], 100.0)))
    return x, y, height, gs_dev_deg / P[P_GS_PER_DOT], gs_dev_ft, loc_dev_deg / P[P_LOC_PER_DOT]


@jit
def _ground_velocity(P: np.ndarray, S: np.ndarray, north: float, east: float, vt_fps: float
                     ) -> tuple[bool, float, float]:
    """Ground speed (ft/s) and track (deg): position differenced, 1 s first-order filter.

    Returns ``(have_ground, gs_fps, track_deg)``. One position gives no velocity: at
    the first call the airspeed stands in for the ground speed and the track is NaN.
    """
    if S[S_HAVE_PREV] == 0.0:
        S[S_HAVE_PREV] = 1.0
        S[S_PREV_N] = north
        S[S_PREV_E] = east
        return False, vt_fps, math.nan
    dt = P[P_DT]
    vn = (north - S[S_PREV_N]) / dt
    ve = (east - S[S_PREV_E]) / dt
    S[S_PREV_N] = north
    S[S_PREV_E] = east
    a = P[P_GV_A]
    gvn = S[S_GV_N]
    gve = S[S_GV_E]
    if gvn == 0.0 and gve == 0.0:  # the first difference starts the filter
        gvn = vn
        gve = ve
    else:
        gvn = gvn + a * (vn - gvn)
        gve = gve + a * (ve - gve)
    S[S_GV_N] = gvn
    S[S_GV_E] = gve
    # sqrt of the sum, not math.hypot: CPython's hypot rounds its own way, and the
    # same source must give the same bits compiled and under NUMBA_DISABLE_JIT
    return True, math.sqrt(gvn * gvn + gve * gve), math.degrees(math.atan2(gve, gvn))


@jit
def _captures(t_s: float, P: np.ndarray, S: np.ndarray, phase: int, x: float, y: float,
              height: float, gs_dots: float, gs_dev_ft: float, loc_dots: float,
              gs_rate: float, ev_code: np.ndarray, ev_val: np.ndarray, n: int
              ) -> tuple[int, int]:
    """Instrument phases: localizer and glide-slope capture, markers, the 200 ft gate.

    Returns the new ``(phase, n)``.
    """
    nan = math.nan
    if P[P_ON_COURSE] != 0.0:
        n = _once(S, K_LOC, EV_LOC_START, ev_code, ev_val, n, nan, nan, nan)
        n = _once(S, K_GS, EV_GS_START, ev_code, ev_val, n, x, nan, nan)
    if phase == PH_INTERCEPT and abs(loc_dots) < 2.0 and x > 0:
        phase = PH_LOCALIZER
        n = _once(S, K_LOC, EV_LOC_ALIVE, ev_code, ev_val, n, loc_dots, y, nan)
    if phase <= PH_LOCALIZER and x > 0:
        # capture when the path is close enough that it comes down to him in 3 s
        lead_ft = gs_rate * 3.0
        if gs_dev_ft > -lead_ft and abs(loc_dots) < 2.0:
            if phase == PH_INTERCEPT:
                n = _once(S, K_LOC, EV_LOC_AT, ev_code, ev_val, n, loc_dots, nan, nan)
            phase = PH_GLIDE_SLOPE
            n = _once(S, K_GS, EV_GS_AT, ev_code, ev_val, n, gs_dots, x, nan)
    x_prev = S[S_X_PREV]  # NaN (no previous step) compares false
    if x_prev > P[P_OM_X] and P[P_OM_X] >= x:
        n = _once(S, K_OM, EV_OM, ev_code, ev_val, n, height, gs_dots, nan)
    S[S_X_PREV] = x
    if P[P_LAT_OFFSET] != 0 and x <= P[P_OFFSET_X]:
        n = _once(S, K_OFFSET, EV_OFFSET, ev_code, ev_val, n, P[P_LAT_OFFSET], nan, nan)
    # the decision height ends only an instrument approach: not a dogleg never captured
    if phase == PH_GLIDE_SLOPE and height <= P[P_DH]:
        phase = PH_VISUAL
        n = _once(S, K_DH, EV_DH, ev_code, ev_val, n, gs_dots, loc_dots, nan)
        n = _once(S, K_BREAKOUT, EV_BREAKOUT, ev_code, ev_val, n, y, nan, nan)
    return phase, n


@jit
def _landing(t_s: float, meas: np.ndarray, P: np.ndarray, S: np.ndarray, phase: int,
             x: float, y: float, wheel_height: float, ev_code: np.ndarray,
             ev_val: np.ndarray, n: int) -> tuple[int, int]:
    """Visual phases: the flare (and disengage request), touchdown or go-around, the end.

    Heights are the wheels' above the runway, ft. Returns the new ``(phase, n)``.
    """
    nan = math.nan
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
            S[S_T_END] = t_s + 10.0  # the climb-away is flown 10 s, then the run ends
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
    if t_s >= S[S_T_END]:  # NaN (no go-around) compares false
        S[S_DONE] = 1.0
    return phase, n


@jit
def _vertical(t_s: float, P: np.ndarray, S: np.ndarray, ph: int, height: float,
              gs_dots: float, gs_dev_ft: float, gs_rate: float, wheel_height: float
              ) -> tuple[float, float, float]:
    """The vertical guidance: ``(h_dot_cmd_fps, throttle (NaN: speed loop), pitch_bias_deg)``."""
    k_h = P[P_K_H]
    if ph == PH_INTERCEPT or ph == PH_LOCALIZER:
        dh = height - P[P_H_INT]
        return min(max(-k_h * dh, -P[P_DESCENT]), P[P_DESCENT]), math.nan, 0.0
    if ph == PH_GLIDE_SLOPE or ph == PH_VISUAL:
        # the needle the pilot sees is pegged at 2.5 dots; he flies its feet through it
        dev_ft = gs_dev_ft
        if ph == PH_GLIDE_SLOPE:
            peg = min(max(gs_dots, -2.5), 2.5)
            if abs(gs_dots) > 1e-9:
                dev_ft = dev_ft * (peg / gs_dots)
        # the needle's feet per dot shrink toward the runway (170 ft at the OM, 23 ft at
        # 200 ft): flying feet at a constant gain lowers his gain on the needle as it
        # narrows (chasing dots there is what oscillates)
        return -gs_rate - k_h * dev_ft, math.nan, 0.0
    if ph == PH_FLARE:
        # an exponential flare to the touchdown sink, its time constant set so that
        # it starts at the approach's sink rate
        sink = P[P_TD_SINK]
        tau = P[P_FLARE_H] / max(gs_rate - sink, 1.0)
        h_dot = -max(wheel_height, 0.0) / tau - sink
        ramp = min(max((t_s - S[S_T_FLARE]) / max(P[P_FLARE_PITCH_T], 1e-3), 0.0), 1.0)
        return h_dot, math.nan, P[P_FLARE_PITCH] * ramp
    if ph == PH_GO_AROUND:
        return 10.0, 1.0, 0.0
    return 0.0, math.nan, 0.0


@jit
def _lateral(P: np.ndarray, ph: int, x: float, y: float, gs_fps: float) -> float:
    """The ground track wanted, deg (NaN on the ground: no track loop)."""
    course = P[P_COURSE]
    if ph == PH_INTERCEPT:
        return (course + P[P_HDG_OFFSET]) % 360.0
    if ph == PH_TOUCHDOWN:
        return math.nan
    offset = 0.0
    if (ph == PH_LOCALIZER or ph == PH_GLIDE_SLOPE) and x <= P[P_OFFSET_X]:
        offset = P[P_LAT_OFFSET]
    # VFR he lines up three times as firmly as on the needle
    k_y = P[P_K_Y] * (3.0 if ph >= PH_VISUAL else 1.0)
    dchi = -k_y * (y - offset) / max(gs_fps, 50.0)
    lim = P[P_HDG_OFFSET] if ph <= PH_LOCALIZER else 30.0
    lim = max(abs(lim), 5.0) * DEG2RAD
    dchi = min(max(dchi, -lim), lim)
    return (course + dchi * RAD2DEG) % 360.0


@jit
def _wing_down(t_s: float, meas: np.ndarray, P: np.ndarray, S: np.ndarray, ph: int,
               height: float, ev_code: np.ndarray, ev_val: np.ndarray, n: int
               ) -> tuple[float, float, int]:
    """The wing put down and picked up: ``(phi_cmd_deg, wheel_deg, n)``, NaN where not set."""
    phi_cmd = math.nan
    wheel_cmd = math.nan
    if P[P_WING_ON] == 0.0 or not (ph == PH_LOCALIZER or ph == PH_GLIDE_SLOPE):
        return phi_cmd, wheel_cmd, n
    nan = math.nan
    phi_deg = meas[M_PHI] * RAD2DEG
    bank = P[P_WING_BANK]
    side = 1.0 if bank >= 0 else -1.0
    wing = S[S_WING]
    if wing == W_NONE and height <= P[P_WING_H]:
        wing = W_DOWN
        S[S_WING_T] = t_s
        n = _once(S, K_WING_DOWN, EV_WING_DOWN, ev_code, ev_val, n, bank, nan, nan)
    if wing == W_DOWN:
        phi_cmd = bank
        reached = side * phi_deg >= 0.9 * abs(bank)
        if reached and t_s - S[S_WING_T] >= P[P_WING_HOLD]:
            wing = W_PICKUP
            S[S_WING_T] = t_s
            n = _once(S, K_PICKUP, EV_PICKUP, ev_code, ev_val, n, phi_deg, nan, nan)
        elif not reached and t_s - S[S_WING_T] > 20.0:
            # an airplane that will not bank that far is picked up anyway
            wing = W_PICKUP
            n = _once(S, K_PICKUP, EV_PICKUP_TIMEOUT, ev_code, ev_val, n, phi_deg, nan, nan)
    if wing == W_PICKUP:
        # full wheel against the bank until it is nearly level
        wheel_cmd = -side * 60.0
        if side * phi_deg <= 0.3 * abs(bank):
            wing = W_DONE
            n = _once(S, K_LEVEL, EV_WINGS_LEVEL, ev_code, ev_val, n, phi_deg, nan, nan)
    S[S_WING] = wing
    return phi_cmd, wheel_cmd, n


@jit
def task_step(t_s: float, meas: np.ndarray, P: np.ndarray, S: np.ndarray, cmd: np.ndarray,
              sig: np.ndarray, ev_code: np.ndarray, ev_val: np.ndarray) -> int:
    """One step of the task: read the ILS, change phase, raise events, command the pilot.

    Parameters
    ----------
    t_s : float
        Time, s.
    meas : float64[:]
        The host's measurements (``vsim.core.flight.MEASUREMENTS`` order; only
        :data:`MEAS_READ` are read). North/east, ft, are from ``P_START_N/E``.
    P, S : float64[:]
        Parameters and state (module docstring); ``S`` changes in place.
    cmd : float64[CMD_SIZE]
        Out: the pilot's :class:`vsim.task.pilot.Command` (``CMD_*`` slots, NaN for None).
    sig : float64[10]
        Out: the task's signals in ``vsim.task.spec.TASK_SIGNALS`` order.
    ev_code : int64[EV_MAX]
        Out: codes (``EV_*``) of the events raised this step, in order.
    ev_val : float64[EV_MAX, >=3]
        Out: their values (columns 0..2).

    Returns
    -------
    int
        How many events were raised.
    """
    north = P[P_START_N] + meas[M_NORTH]
    east = P[P_START_E] + meas[M_EAST]
    x, y, height, gs_dots, gs_dev_ft, loc_dots = _read_ils(P, north, east, meas[M_H])
    have_ground, gs_fps, track = _ground_velocity(P, S, north, east, meas[M_VT])
    gs_rate = gs_fps * P[P_TAN_GS]  # the glide path's sink rate at this ground speed, ft/s
    wheel_height = height - P[P_GEAR_H]

    phase, n = _captures(t_s, P, S, int(S[S_PHASE]), x, y, height, gs_dots, gs_dev_ft,
                         loc_dots, gs_rate, ev_code, ev_val, 0)
    phase, n = _landing(t_s, meas, P, S, phase, x, y, wheel_height, ev_code, ev_val, n)
    S[S_PHASE] = phase

    h_dot_cmd, throttle, pitch_bias = _vertical(t_s, P, S, phase, height, gs_dots, gs_dev_ft,
                                                gs_rate, wheel_height)
    track_cmd = _lateral(P, phase, x, y, gs_fps)
    phi_cmd, wheel_cmd, n = _wing_down(t_s, meas, P, S, phase, height, ev_code, ev_val, n)

    cmd[CMD_HDOT] = h_dot_cmd
    cmd[CMD_VT] = P[P_VT_REF]
    cmd[CMD_TRACK] = track_cmd
    cmd[CMD_PHI] = phi_cmd
    cmd[CMD_WHEEL] = wheel_cmd
    cmd[CMD_THROTTLE] = throttle
    cmd[CMD_PITCH_BIAS] = pitch_bias
    cmd[CMD_PATH_GAIN] = 1.0

    sig[0] = gs_dots
    sig[1] = gs_dev_ft
    sig[2] = loc_dots
    sig[3] = y
    sig[4] = float(phase)
    sig[5] = x
    sig[6] = height
    sig[7] = gs_fps if have_ground else math.nan  # the first frame's stand-in is not logged
    sig[8] = track
    sig[9] = P[P_VT_REF]
    S[S_TRACK] = track
    return n
