"""The emulation loop, compiled: one loop for every run.

Each outer frame Python reads the host and calls :func:`frame_kernel` once: the pilot
slot (the ILS task and the pilot model compiled, or a row of inceptors given), the
feel, the analog computer's frame and its divergence check, the lateral law's frame,
the first host step's pitch law, lateral law and safety check, and the logged row.
Each further host step of the frame Python reads the six feedback signals and calls
:func:`inner_kernel` (the pitch law and the lateral law). Only the host's reads,
writes and steps stay in Python (they are JSBSim's), and the occupants of a slot that
are not compiled (:mod:`vsim.sim.slots`): a Python pilot's answer is written into the
frame's row of inceptors, a Python lateral law's commands replace the kernel's.

Layout: every part's parameters and state (the task, the pilot model, the lateral
law, the pitch law, the safety pilot) are packed one after another into one parameter
array ``P`` and one state array ``S`` (one argument each instead of a dozen: a numba
call costs about 85 ns an array argument); ``OFF`` holds where each part starts. The
loop's own part comes first: ``R_*`` slots in ``P`` (then the feel,
:meth:`vsim.vss.feel.ElevatorFeel.packed`), ``RS_*`` in ``S``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numba
import numpy as np

from vsim.core.flight import MEASUREMENTS
from vsim.core.inceptors import Inceptors
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.host import native as hn
from vsim.sim.kernels import COMPILE_COST_TEXT, compiled_here, jit, loop_cache_folder
from vsim.sim.kernels.borrow import borrowed
from vsim.sim.slots import INC_COLUMNS, StepOnlyLateral
from vsim.task import pilot_law as kp
from vsim.task import task_law as kt
from vsim.task.command import CMD_SIZE
from vsim.vss import feedback_law as kv
from vsim.vss import following as kf
from vsim.vss import lateral_follow as lf
from vsim.vss import safety as ks
from vsim.vss import six_dof_law as kx
from vsim.vss.direct import direct_commands
from vsim.vss.feel import FEEL_LB_PER_IN, FEEL_SIZE, gearing_rad_per_in, stick_position_in
from vsim.vss.wing_leveler import LEVEL_SIZE, leveler_wheel_deg

if TYPE_CHECKING:
    from vsim.sim.frame import AnalogComputer, Setup
    from vsim.sim.scenario import Scenario
    from vsim.vss.safety import SafetyPilot

# --- measurement indices (vsim.core.flight.MEASUREMENTS; compile-time constants)
I_THETA = MEASUREMENTS.index("theta_rad")
I_Q = MEASUREMENTS.index("q_rad_s")
I_ALPHA = MEASUREMENTS.index("alpha_rad")
I_BETA = MEASUREMENTS.index("beta_rad")
I_P = MEASUREMENTS.index("p_rad_s")
I_R = MEASUREMENTS.index("r_rad_s")
I_PHI = MEASUREMENTS.index("phi_rad")
I_VT = MEASUREMENTS.index("vt_fps")
I_GAMMA = MEASUREMENTS.index("gamma_rad")
I_HDOT = MEASUREMENTS.index("h_dot_fps")
I_H = MEASUREMENTS.index("h_ft")
I_ELEV = MEASUREMENTS.index("elevator_rad")
I_HAGL = MEASUREMENTS.index("h_agl_ft")
I_NZ = MEASUREMENTS.index("n_z_g")
I_THRUST = MEASUREMENTS.index("thrust_lbf")
N_MEAS = len(MEASUREMENTS)

# --- the pilot slot's and the lateral slot's occupants
PILOT_ILS = 0  # the ILS task and the pilot model, compiled
PILOT_GIVEN = 1  # a row of inceptors a frame (a script's table, or a Python pilot's answer)
LAT_FEEDBACK = 0  # the response feedback, compiled
LAT_DIRECT = 1  # the direct law, compiled
LAT_GIVEN = 2  # a Python law: its commands replace the kernel's

# --- the inceptor row's columns (vsim.sim.slots.INC_COLUMNS)
(C_STICK_IN, C_WHEEL, C_PEDAL, C_THROTTLE, C_STICK_LB, C_TRIM, C_COMP, C_BY_FORCE, C_DISENGAGE,
 C_DONE) = range(10)

# --- the loop's parameters, P[0:R_SIZE]: the loop's own, the feel's FEEL_SIZE, the
# wing-leveler's LEVEL_SIZE
R_NIN = 0  # host steps a frame
R_ENGAGE_S = 1  # engage time less 1e-9, s
R_DIRECT = 2  # direct elevator gearing, rad/in
R_ELEV_TRIM = 3  # host trim elevator, rad
R_THR_TRIM = 4  # trim throttle, 0..1
R_K_THETA = 5
R_K_Q = 6
R_NFIN = 7  # the measurements checked for finiteness
R_NX = 8  # analog computer states
R_NY = 9  # analog computer outputs at the frame's first step
R_PILOT = 10  # PILOT_*
R_LAT = 11  # LAT_*
R_AIL_TRIM = 12  # host aileron trim, rad (the direct law)
R_RUD_TRIM = 13  # host rudder trim, rad
R_COL_LAT = 14  # the lateral law's first signal column in the row
R_COL_PILOT = 15  # the task's and the pilot model's first signal column
R_STATE_LIMIT = 16  # largest |analog computer state| the run goes on with
R_FLOOR_FT = 17  # h_agl_ft at which the host is on the ground (vsim.sim.frame.GROUND_FLOOR_FT)
R_LAST_FRAME = 18  # the run's last frame index
R_SIX = 19  # 1.0: the six_dof mode's force controls fly (vsim.vss.six_dof_law)
R_COL_SIX = 20  # their signals' first column in the row (pitch mode: the follower's)
R_NU = 21  # analog computer inputs: 2 (model elevator, throttle); 5 in six_dof: the gust
# (u_g, alpha_g) and the bank's load factor 1/cos(phi) - 1 (vsim.sim.frame.AnalogComputer)
R_LATF = 22  # 1.0: the explicit lateral follower flies (vsim.vss.lateral_follow): six_dof's
# after its law's parts, or pitch mode's (aileron and rudder) in their place
R_FEEL = 23
R_LEVEL = R_FEEL + FEEL_SIZE  # the wing-leveler's LEVEL_SIZE (vsim.vss.wing_leveler)
R_SIZE = R_LEVEL + LEVEL_SIZE

# --- the logged row after the measurements and the computer's outputs: the loop's own
# values (vsim.sim.frame.RAW), then the lateral law's, the task's and the pilot's signals
N_LOOP_VALUES = 21
N_SIG_LAT = 13  # vsim.vss.feedback.SIGNAL_NAMES
N_SIG_TASK = 10  # vsim.task.spec.TASK_SIGNALS
N_SIG_PILOT = 5  # vsim.task.pilot.Pilot.signals
N_SIG_SIX = len(kx.SIGNAL_NAMES)  # the six_dof law's, then its POSITION_NAMES (Python's)
N_SIG_LATF = len(lf.SIGNAL_NAMES)  # then the lateral follower's
#: ``S[OFF[O_TRIP]]`` of a six_dof saturation trip: this plus the law's SAT_* code
TRIP_SIX = 100

# --- the loop's state, S[0:RS_SIZE + ...]
RS_ENGAGED = 0
RS_TRIPPED = 1
RS_REF = 2  # 5 slots: theta, alpha, gamma, vt, h_dot at engage (the perturbations' zero)
RS_DE = 7  # the elevator command held through the frame, rad
RS_SAFETY = 8  # 6 slots: the safety check's arguments when it tripped
RS_VT_MODEL = 14  # the model's airspeed at the last frame, ft/s (the compliant feel's)
RS_LATCMD = 15  # 2 slots: the direct law's commands held through the frame, rad
RS_FAULT = 17  # 2 slots: the model's largest |state| and theta when it faulted
RS_CMD = 19  # CMD_SIZE slots: the task's command this frame
RS_INC = RS_CMD + CMD_SIZE  # 5: stick_in, wheel_deg, pedal_in, throttle, stick_lb
RS_SIG_LAT = RS_INC + 5  # the lateral law's logged signals
RS_SIG_TASK = RS_SIG_LAT + N_SIG_LAT  # the task's
RS_SIG_PILOT = RS_SIG_TASK + N_SIG_TASK  # the pilot model's
RS_VALS = RS_SIG_PILOT + N_SIG_PILOT  # 16: the frame's loop values, before they are logged
RS_SIZE = RS_VALS + 16  # then 3 x n_in: theta, q, feedforward of each step; then xu

# --- OFF: where each part starts in P and S
(O_TP, O_TS, O_PP, O_PS, O_LP, O_LS, O_QP, O_QS, O_SP, O_SS, O_SEND, O_TH, O_XU, O_TRIP,
 O_XP, O_XS) = range(16)  # O_XP/O_XS: the six_dof law's, to the arrays' ends

# --- the flags frame_kernel returns (the loop's events, in the order they are emitted
# after the task's own)
F_ENGAGE, F_DISENGAGE_TASK, F_TRIP, F_DONE, F_FAULT = 1, 2, 4, 8, 16
F_NOT_FINITE, F_GROUND, F_EVENTS, F_LAST, F_SHORT_READ = 32, 64, 128, 256, 512


@jit
def _pilot_slot(k: int, t_s: float, m: np.ndarray, P: np.ndarray, S: np.ndarray,
                OFF: np.ndarray, ZP: np.ndarray, inc_row: np.ndarray, ev_code: np.ndarray,
                ev_val: np.ndarray) -> tuple[int, float, float, float, float, float, float,
                                             bool, bool]:
    """The frame's inceptors: the ILS task and pilot model, or ``inc_row`` (the given
    inceptors' row ``k``).

    Returns
    -------
    (n_events, stick_in, wheel_deg, pedal_in, throttle, trim_deg, computer_deg,
     disengage, done)
        The stick inside its stops (or where the force puts it), in; the throttle as
        asked (not yet clipped); the pitch-trim knob and the computer's synthetic
        elevator, deg; whether the task hands over to the safety pilot, whether it ended.
    """
    feel = P[R_FEEL:R_FEEL + FEEL_SIZE]
    if P[R_PILOT] == PILOT_ILS:
        TP, TS = P[OFF[O_TP]:OFF[O_PP]], S[OFF[O_TS]:OFF[O_PS]]
        PP, PS = P[OFF[O_PP]:OFF[O_LP]], S[OFF[O_PS]:OFF[O_LS]]
        cmd = S[RS_CMD:RS_CMD + CMD_SIZE]
        inc = S[RS_INC:RS_INC + 5]
        n_ev = kt.task_step(t_s, m, TP, TS, cmd, S[RS_SIG_TASK:RS_SIG_TASK + N_SIG_TASK],
                            ev_code, ev_val)
        kp.pilot_step(m, TS[kt.S_TRACK], cmd, PP, PS, ZP, inc,
                      S[RS_SIG_PILOT:RS_SIG_PILOT + N_SIG_PILOT])
        stick_in = stick_position_in(inc[0], 0.0, False, feel)
        # the ILS pilot has no pitch-trim knob nor computer input: their zeros still add,
        # and -0.0 + 0.0 is +0.0
        return (n_ev, stick_in, inc[1], inc[2], inc[3], 0.0, 0.0,
                TS[kt.S_DISENGAGE] != 0.0, TS[kt.S_DONE] != 0.0)
    row = inc_row
    stick_in = stick_position_in(row[C_STICK_IN], row[C_STICK_LB], row[C_BY_FORCE] != 0.0, feel)
    return (0, stick_in, row[C_WHEEL], row[C_PEDAL], row[C_THROTTLE], row[C_TRIM], row[C_COMP],
            row[C_DISENGAGE] != 0.0, row[C_DONE] != 0.0)


@jit
def _engage(k: int, t_s: float, m: np.ndarray, P: np.ndarray, S: np.ndarray, xu: np.ndarray,
            disengage: bool) -> tuple[bool, int]:
    """The VSS's engage (at trim, the computer reset) and the task's hand-over.

    Returns
    -------
    (engaged, flags)
    """
    flags = 0
    engaged = S[RS_ENGAGED] != 0.0
    tripped = S[RS_TRIPPED] != 0.0
    engage_s = P[R_ENGAGE_S]
    if k == 0 or (not engaged and not tripped and t_s >= engage_s):
        S[RS_REF] = m[I_THETA]
        S[RS_REF + 1] = m[I_ALPHA]
        S[RS_REF + 2] = m[I_GAMMA]
        S[RS_REF + 3] = m[I_VT]
        S[RS_REF + 4] = m[I_HDOT]
        if not engaged and not tripped and t_s >= engage_s:
            engaged = True
            for i in range(int(P[R_NX])):  # AnalogComputer.reset
                xu[i] = 0.0
            flags |= F_ENGAGE
    if engaged and disengage:
        engaged = False
        S[RS_TRIPPED] = 1.0
        flags |= F_DISENGAGE_TASK
    S[RS_ENGAGED] = 1.0 if engaged else 0.0
    return engaged, flags


@jit
def _computer_frame(P: np.ndarray, S: np.ndarray, OFF: np.ndarray, F: np.ndarray,
                    xu: np.ndarray, u0: float, throttle: float) -> tuple[np.ndarray, bool]:
    """The analog computer's frame: one product of ``F`` with ``[state; input]``.

    The per-step theta, q and feedforward go to ``S``; the state moves to the frame's
    end. Returns the product and whether the model had diverged (the state is then left
    as it was, and ``S[RS_FAULT:]`` holds its largest state and theta).
    """
    nx, ny, n_in = int(P[R_NX]), int(P[R_NY]), int(P[R_NIN])
    xu[nx] = u0
    xu[nx + 1] = throttle - P[R_THR_TRIM]
    r = np.dot(F, xu)
    x_max = 0.0
    for i in range(nx):  # NaN propagates, as in numpy's max
        a = abs(xu[i])
        if a > x_max or a != a:
            x_max = a
    theta_m = S[RS_REF] + r[0]
    if (not (math.isfinite(x_max) and math.isfinite(theta_m)) or x_max > P[R_STATE_LIMIT]
            or abs(theta_m) > math.pi):
        S[RS_FAULT] = x_max
        S[RS_FAULT + 1] = theta_m
        return r, True
    th0 = OFF[O_TH]
    for i in range(3 * n_in):
        S[th0 + i] = r[ny + i]
    for i in range(nx):
        xu[i] = r[ny + 3 * n_in + i]
    S[RS_VT_MODEL] = S[RS_REF + 3] + r[6]  # the model's dV: the compliant feel's next speed
    return r, False


@jit
def _lateral_frame(wheel_deg: float, pedal_in: float, m: np.ndarray, P: np.ndarray,
                   S: np.ndarray, OFF: np.ndarray, ZL: np.ndarray) -> tuple[float, float]:
    """The lateral law's frame and its first host step's commands (absolute, rad)."""
    mode = P[R_LAT]
    if mode == LAT_FEEDBACK:
        LP, LS = P[OFF[O_LP]:OFF[O_QP]], S[OFF[O_LS]:OFF[O_QS]]
        kv.lat_frame(wheel_deg, pedal_in, int(P[R_NIN]), LP, LS)
        return kv.lat_inner(0, m[I_BETA], m[I_P], m[I_R], LP, LS, ZL,
                            S[RS_SIG_LAT:RS_SIG_LAT + N_SIG_LAT])
    if mode == LAT_DIRECT:
        ail, rud = direct_commands(wheel_deg, pedal_in, P[R_AIL_TRIM], P[R_RUD_TRIM])
        S[RS_LATCMD] = ail
        S[RS_LATCMD + 1] = rud
        return ail, rud
    return 0.0, 0.0  # LAT_GIVEN: Python's law answers


@jit
def _safety(m: np.ndarray, th_err: float, de_cmd: float, P: np.ndarray, S: np.ndarray,
            OFF: np.ndarray) -> bool:
    """The safety pilot's look at the frame; True when he takes over."""
    SP, SS = P[OFF[O_SP]:OFF[O_SEND]], S[OFF[O_SS]:OFF[O_TRIP]]
    code = ks.safety_check(m[I_THETA], m[I_PHI], m[I_VT], th_err, de_cmd, m[I_ELEV], SP, SS)
    if code == 0:
        return False
    S[RS_SAFETY] = m[I_THETA]
    S[RS_SAFETY + 1] = m[I_PHI]
    S[RS_SAFETY + 2] = m[I_VT]
    S[RS_SAFETY + 3] = th_err
    S[RS_SAFETY + 4] = de_cmd
    S[RS_SAFETY + 5] = m[I_ELEV]
    S[OFF[O_TRIP]] = code  # the trip's branch, for its message
    return True


@jit
def _log_row(row: np.ndarray, m: np.ndarray, r: np.ndarray, P: np.ndarray, S: np.ndarray,
             vals: np.ndarray, XS: np.ndarray) -> None:
    """The frame's row: measurements, the computer's outputs, the loop's values, signals."""
    ny = int(P[R_NY])
    for i in range(N_MEAS):
        row[i] = m[i]
    for i in range(ny):
        row[N_MEAS + i] = r[i]
    c = N_MEAS + ny
    for i in range(16):
        row[c + i] = vals[i]
    for i in range(5):
        row[c + 16 + i] = S[RS_REF + i]
    if P[R_LAT] == LAT_FEEDBACK:
        c = int(P[R_COL_LAT])
        for i in range(N_SIG_LAT):
            row[c + i] = S[RS_SIG_LAT + i]
    if P[R_PILOT] == PILOT_ILS:
        c = int(P[R_COL_PILOT])
        for i in range(N_SIG_TASK + N_SIG_PILOT):
            row[c + i] = S[RS_SIG_TASK + i]
    if P[R_SIX] != 0.0:
        c = int(P[R_COL_SIX])
        for i in range(N_SIG_SIX):
            row[c + i] = XS[kx.X_S_SIG + i]
        if P[R_LATF] != 0.0:  # after the force controls' positions (Python's two)
            c += N_SIG_SIX + 2
            for i in range(N_SIG_LATF):
                row[c + i] = XS[kx.X_S_SIZE + lf.LF_S_SIG + i]
    elif P[R_LATF] != 0.0:  # pitch mode's follower: its signals in the six_dof's place
        c = int(P[R_COL_SIX])
        for i in range(N_SIG_LATF):
            row[c + i] = XS[lf.LF_S_SIG + i]


@jit
def _unflyable(m: np.ndarray, P: np.ndarray) -> int:
    """Why the host's read cannot be flown (``F_SHORT_READ``, ``F_NOT_FINITE``,
    ``F_GROUND``), or 0."""
    if m.shape[0] != N_MEAS:  # the kernels index the measurements unchecked
        return F_SHORT_READ
    acc = 0.0
    for i in range(int(P[R_NFIN])):  # a NaN or inf anywhere propagates
        acc += m[i]
    if not math.isfinite(acc):
        return F_NOT_FINITE
    if m[I_HAGL] <= P[R_FLOOR_FT]:  # flown into the ground: no flight to judge after
        return F_GROUND
    return 0


@jit
def frame_kernel(k: int, t_s: float, m: np.ndarray, P: np.ndarray, S: np.ndarray,
                 OFF: np.ndarray, ZP: np.ndarray, ZL: np.ndarray, F: np.ndarray,
                 inc_row: np.ndarray, log_row: np.ndarray, ev_code: np.ndarray,
                 ev_val: np.ndarray) -> tuple[int, int, float, float, float, float]:
    """One outer frame up to the first host step's commands.

    Long because it is the frame's one sequence, each part reading the locals of the
    parts before it (the inceptors, the engage, the computer's product, the pitch law);
    the parts that stand alone are helpers of their own.

    Parameters
    ----------
    k : int
        Frame index.
    t_s : float
        Frame time, ``k`` x frame step, s.
    m : ndarray
        The host's measurements now (``vsim.core.flight.MEASUREMENTS`` order and units).
    P, S, OFF : ndarray
        Parameters, state and part offsets (:func:`pack`); ``S`` changes.
    ZP, ZL : ndarray
        The pilot's remnant and the lateral sensors' noise draws, a row a call.
    F : ndarray
        The analog computer's frame product (:meth:`vsim.sim.frame.AnalogComputer.frame_product`).
    inc_row : ndarray
        The given inceptors' row ``k`` (:data:`vsim.sim.slots.INC_COLUMNS`; unread when
        the ILS pilot flies).
    log_row : ndarray
        Out: the logged row ``k`` (``vsim.sim.runner`` column order).
    ev_code, ev_val : ndarray
        Out: the task's events this frame (:func:`vsim.task.task_law.event_messages`).

    Returns
    -------
    (n_events, flags, elevator_rad, aileron_rad, rudder_rad, throttle)
        ``n_events`` the task's events; ``flags`` the F_* bits, 0 on most frames
        (``F_SHORT_READ``, ``F_NOT_FINITE``, ``F_GROUND``: the host's read cannot be
        flown, nothing is changed; ``F_FAULT``: the model diverged, no row logged;
        ``F_LAST``: the run's last frame); the servo commands (absolute, rad) and
        the throttle (0..1) for the frame's first host step.
    """
    stop = _unflyable(m, P)
    if stop:
        return 0, stop, 0.0, 0.0, 0.0, 0.0
    n_ev, stick_in, wheel, pedal, thr_in, trim_deg, comp_deg, disengage, done = _pilot_slot(
        k, t_s, m, P, S, OFF, ZP, inc_row, ev_code, ev_val)
    wheel += leveler_wheel_deg(m[I_PHI], m[I_P], P[R_LEVEL:R_LEVEL + LEVEL_SIZE])
    nx = int(P[R_NX])
    xu = S[OFF[O_XU]:OFF[O_XU] + nx + int(P[R_NU])]
    engaged, flags = _engage(k, t_s, m, P, S, xu, disengage)
    feel = P[R_FEEL:R_FEEL + FEEL_SIZE]
    gear = gearing_rad_per_in(S[RS_VT_MODEL], feel)
    de_model = gear * stick_in + (trim_deg + comp_deg) * DEG2RAD
    throttle = min(max(thr_in, 0.0), 1.0)
    u0 = de_model if engaged else 0.0
    if P[R_NU] > 4.0:  # six_dof: the model flies the host's bank (|phi| <= 80 deg)
        xu[nx + 4] = 1.0 / math.cos(min(abs(m[I_PHI]), 1.396)) - 1.0
    r, fault = _computer_frame(P, S, OFF, F, xu, u0, throttle)
    if fault:
        return n_ev, flags | F_FAULT, 0.0, 0.0, 0.0, 0.0
    ny = int(P[R_NY])
    if P[R_SIX] != 0.0:
        _six_dof_input_lead(r, u0, throttle - P[R_THR_TRIM], P, S, OFF)
    ff_rad = r[ny - 1]
    ail_cmd, rud_cmd = _lateral_frame(wheel, pedal, m, P, S, OFF, ZL)
    direct_cmd = P[R_ELEV_TRIM] + P[R_DIRECT] * stick_in
    th_err = r[ny] - (m[I_THETA] - S[RS_REF])
    q_err = r[ny + int(P[R_NIN])] - kf.euler_pitch_rate(m[I_Q], m[I_R], m[I_PHI])
    QP, QS = P[OFF[O_QP]:OFF[O_SP]], S[OFF[O_QS]:OFF[O_SS]]
    # the turn table's equivalent airspeed, also for the frame's inner steps
    QS[kf.PITCH_S_VEAS] = kf.equivalent_airspeed_fps(m[I_VT], m[I_H])
    turn_rad = kf.turn_elevator_rad(m[I_THETA], m[I_PHI], m[I_BETA], m[I_P], m[I_R],
                                    QS[kf.PITCH_S_VEAS], QP, QS)
    de_cmd = kf.pitch_command(th_err, q_err, ff_rad + turn_rad, QP, QS) if engaged else direct_cmd
    if engaged and _safety(m, th_err, de_cmd, P, S, OFF):
        engaged = False
        S[RS_ENGAGED] = 0.0
        S[RS_TRIPPED] = 1.0
        flags |= F_TRIP
        de_cmd = direct_cmd
    host_thr = throttle
    if P[R_SIX] != 0.0:
        rf_ail, rf_rud, sf_ff = ail_cmd, rud_cmd, 0.0
        if P[R_LATF] != 0.0:
            ail_cmd, rud_cmd, sf_ff = _lat_follow_frame(k, flags, m, ail_cmd, rud_cmd,
                                                        engaged, P, S, OFF)
        host_thr, engaged, trip = _six_dof(k, flags, m, r, throttle, engaged, P, S, OFF,
                                           sf_ff)
        if trip:
            flags |= F_TRIP
            de_cmd = direct_cmd
            ail_cmd, rud_cmd = rf_ail, rf_rud
        elif engaged:  # the elevator's share of the flap's curve (six_dof_law.flap_tables)
            de_cmd += S[OFF[O_XS] + kx.X_S_DE_FLAP]
    elif P[R_LATF] != 0.0:  # pitch mode: aileron and rudder follow explicitly
        ail_cmd, rud_cmd, _sf = _lat_follow_frame(k, flags, m, ail_cmd, rud_cmd, engaged, P,
                                                  S, OFF)
    S[RS_DE] = de_cmd
    vals = S[RS_VALS:RS_VALS + 16]  # scratch: no allocation a frame
    vals[0] = stick_in
    vals[1] = feel[FEEL_LB_PER_IN] * stick_in
    vals[2] = wheel
    vals[3] = pedal
    vals[4] = thr_in
    vals[5] = trim_deg
    vals[6] = comp_deg
    vals[7] = de_cmd
    vals[8] = ail_cmd
    vals[9] = rud_cmd
    vals[10] = 1.0 if engaged else 0.0
    vals[11] = ff_rad + turn_rad if engaged else 0.0
    vals[12] = P[R_K_THETA] * th_err + P[R_K_Q] * q_err if engaged else 0.0
    vals[13] = QS[kf.PITCH_S_DELTA_I] if engaged else 0.0
    vals[14] = u0
    vals[15] = host_thr
    _log_row(log_row, m, r, P, S, vals, S[OFF[O_XS]:])
    if done:
        flags |= F_DONE
    if n_ev:
        flags |= F_EVENTS
    if k == P[R_LAST_FRAME]:
        flags |= F_LAST
    return n_ev, flags, de_cmd, ail_cmd, rud_cmd, host_thr


@jit
def _six_dof_input_lead(r: np.ndarray, u0: float, dthr: float, P: np.ndarray, S: np.ndarray,
                        OFF: np.ndarray) -> None:
    """The six_dof feedforward's lead on the frame's input step
    (:func:`vsim.vss.six_dof_law.input_lead`), added to the frame's product ``r`` and to
    the elevator feedforward of each of its host steps."""
    ny, n_in = int(P[R_NY]), int(P[R_NIN])
    de, dd, dt = kx.input_lead(u0, dthr, P[OFF[O_XP] + kx.X_P_DT],
                               P[OFF[O_XP]:], S[OFF[O_XS]:])
    r[ny - 1] += de
    r[ny - 3] += dd
    r[ny - 2] += dt
    th0 = OFF[O_TH]
    for j in range(n_in):
        S[th0 + 2 * n_in + j] += de


@jit
def _six_dof_off(XS: np.ndarray) -> None:
    """The force controls back at their rigging, and logged so (the VSS disengaged)."""
    XS[kx.X_S_DLC] = 0.0
    XS[kx.X_S_SF] = 0.0
    XS[kx.X_S_SB] = 0.0
    XS[kx.X_S_DE_FLAP] = 0.0
    XS[kx.X_S_SIG] = 0.0  # surfaces/dlc_cmd_deg
    XS[kx.X_S_SIG + 2] = 0.0  # surfaces/side_force_cmd_deg
    XS[kx.X_S_SIG + 6] = 0.0  # surfaces/speed_brake_cmd_deg


@jit
def _six_dof(k: int, flags: int, m: np.ndarray, r: np.ndarray, throttle: float,
             engaged: bool, P: np.ndarray, S: np.ndarray, OFF: np.ndarray,
             sf_ff_rad: float) -> tuple[float, bool, bool]:
    """The six_dof mode's force controls and throttle for the frame (vsim.vss.six_dof_law).

    Their commands are left in the law's state (``X_S_DLC``, ``X_S_SF``) for Python to
    send; zero (the trim settings) and the pilot's throttle while disengaged.
    ``sf_ff_rad`` is the explicit lateral follower's side force (0 without it).

    Returns
    -------
    (host_throttle, engaged, tripped)
        The host's throttle (0..1); whether the VSS is still engaged; whether a force
        control's saturation tripped the safety pilot this frame.
    """
    XP, XS = P[OFF[O_XP]:], S[OFF[O_XS]:]
    if k == 0 or flags & F_ENGAGE:
        XS[kx.X_S_BETA0] = m[I_BETA]
    if not engaged:
        _six_dof_off(XS)
        return throttle, False, False
    ny = int(P[R_NY])
    ref = S[RS_REF:RS_REF + 5]
    # the model's flight path through the air (its gamma output is over the ground, as the
    # host's gamma_rad) against the host's, theta less its vane alpha
    alpha_g = S[int(OFF[O_XU]) + int(P[R_NX]) + 3] if int(P[R_NU]) >= 5 else 0.0
    gamma_err = (r[4] - alpha_g) - ((m[I_THETA] - m[I_ALPHA]) - (ref[0] - ref[1]))
    v_err = r[6] - (m[I_VT] - ref[3])
    _dlc, dthr, _sf, sat = kx.six_dof_step(gamma_err, r[2] - m[I_NZ], v_err, m[I_BETA],
                                           r[ny - 3], r[ny - 2], XP, XS, sf_ff_rad)
    if sat:  # the safety pilot takes over: force controls to trim, the pilot's throttle
        S[RS_ENGAGED] = 0.0
        S[RS_TRIPPED] = 1.0
        S[OFF[O_TRIP]] = TRIP_SIX + sat
        _six_dof_off(XS)
        return throttle, False, True
    if XP[kx.X_P_CURVE_N] > 0.0:  # the flap's curve: the elevator's share, every step
        n_in, th0 = int(P[R_NIN]), OFF[O_TH]
        for j in range(1, n_in):
            S[th0 + 2 * n_in + j] += XS[kx.X_S_DE_FLAP]
    return kx.throttle_limited(P[R_THR_TRIM], dthr, v_err, XP, XS, m[I_THRUST]), True, False


@jit
def _follower_at(P: np.ndarray, OFF: np.ndarray) -> tuple[int, int]:
    """Where the explicit lateral follower's parameters and state start in ``P``, ``S``:
    after the six_dof law's, or in their place in pitch mode."""
    if P[R_SIX] != 0.0:
        return OFF[O_XP] + kx.X_P_SIZE, OFF[O_XS] + kx.X_S_SIZE
    return OFF[O_XP], OFF[O_XS]


@jit
def _lat_follow_frame(k: int, flags: int, m: np.ndarray, ail_rad: float, rud_rad: float,
                      engaged: bool, P: np.ndarray, S: np.ndarray, OFF: np.ndarray
                      ) -> tuple[float, float, float]:
    """The explicit lateral follower's first host step of the frame
    (:func:`vsim.vss.lateral_follow.follower_step`), after the response feedback's
    frame: its wheel path gives the model's surfaces. Pitch mode's follower (aileron and
    rudder) returns no side force (its third command row is zero).

    Returns
    -------
    (aileron_rad, rudder_rad, side_force_rad)
        The follower's while engaged; else the response feedback's ``ail_rad``,
        ``rud_rad`` (the safety pilot's fallback) and no side force. Disengaged, the
        model is put on the host's state every frame: nothing follows it then, and the
        C-5A's divergent spiral fed the pilot's wheel open loop would run away (over
        minutes, to a range whose stored grid hides the engaged span's errors).
    """
    at_p, at_s = _follower_at(P, OFF)
    FP, FS = P[at_p:], S[at_s:]
    if k == 0 or flags & F_ENGAGE or not engaged:  # disengaged: the model on the host
        lf.follower_engage(m[I_BETA], m[I_P], m[I_R], m[I_PHI], m[I_Q], FS)
    LS = S[OFF[O_LS]:OFF[O_QS]]
    a, rr, sf = lf.follower_step(True, m[I_BETA], m[I_P], m[I_R], m[I_PHI], m[I_Q],
                                 LS[kv.LAT_S_ARR], LS[kv.LAT_S_DR_M], FP, FS)
    if not engaged:
        return ail_rad, rud_rad, 0.0
    return a, rr, sf


@jit
def _lat_follow_inner(j: int, beta: float, p: float, r: float, phi: float, q: float,
                      ail_rad: float, rud_rad: float, P: np.ndarray, S: np.ndarray,
                      OFF: np.ndarray) -> tuple[float, float]:
    """Host step ``j`` of the explicit lateral follower: its aileron and rudder while
    engaged (the side force is held through the frame), else the response feedback's."""
    at_p, at_s = _follower_at(P, OFF)
    FP, FS = P[at_p:], S[at_s:]
    LS = S[OFF[O_LS]:OFF[O_QS]]
    i = kv.LAT_S_ARR + 3 * j
    a, rr, _sf = lf.follower_step(False, beta, p, r, phi, q, LS[i], LS[kv.LAT_S_DR_M], FP,
                                  FS)
    if S[RS_ENGAGED] == 0.0:
        return ail_rad, rud_rad
    return a, rr


@jit
def inner_kernel(j: int, theta: float, q: float, beta: float, p: float, r: float,
                 phi: float, P: np.ndarray, S: np.ndarray, OFF: np.ndarray, ZL: np.ndarray
                 ) -> tuple[float, float, float]:
    """Host step ``j`` (1 .. n_in - 1) of the frame: the pitch law and the lateral law.

    Parameters
    ----------
    j : int
        Step within the frame.
    theta, q, beta, p, r, phi : float
        The host's theta_rad, q_rad_s, beta_rad, p_rad_s, r_rad_s, phi_rad now.
    P, S, OFF, ZL : ndarray
        As :func:`frame_kernel`'s.

    Returns
    -------
    (elevator_rad, aileron_rad, rudder_rad)
        The servo commands, absolute, rad (the lateral two are 0 for a Python law).
    """
    n_in = int(P[R_NIN])
    th0 = OFF[O_TH]
    de_cmd = S[RS_DE]
    if S[RS_ENGAGED] != 0.0:
        QP, QS = P[OFF[O_QP]:OFF[O_SP]], S[OFF[O_QS]:OFF[O_SS]]
        q_err = S[th0 + n_in + j] - kf.euler_pitch_rate(q, r, phi)
        ff = S[th0 + 2 * n_in + j] + kf.turn_elevator_rad(theta, phi, beta, p, r,
                                                             QS[kf.PITCH_S_VEAS], QP, QS)
        de_cmd = kf.pitch_command(S[th0 + j] - (theta - S[RS_REF]), q_err, ff, QP, QS)
        S[RS_DE] = de_cmd
    mode = P[R_LAT]
    if mode == LAT_FEEDBACK:
        LP, LS = P[OFF[O_LP]:OFF[O_QP]], S[OFF[O_LS]:OFF[O_QS]]
        ail_cmd, rud_cmd = kv.lat_inner(j, beta, p, r, LP, LS, ZL,
                                        S[RS_SIG_LAT:RS_SIG_LAT + N_SIG_LAT])
        if P[R_LATF] != 0.0:
            ail_cmd, rud_cmd = _lat_follow_inner(j, beta, p, r, phi, q, ail_cmd, rud_cmd, P,
                                                 S, OFF)
        return de_cmd, ail_cmd, rud_cmd
    if mode == LAT_DIRECT:
        return de_cmd, S[RS_LATCMD], S[RS_LATCMD + 1]
    return de_cmd, 0.0, 0.0


@numba.njit(cache=True)  # holding the GIL (not jit's nogil): JSBSim may log through Python
def native_inner_steps(n_in: int, W: np.ndarray, I: np.ndarray, H: np.ndarray) -> None:
    """A frame's host steps 1 .. ``n_in`` - 1, each JSBSim call made from here.

    What :func:`fly`'s inner loop does through Python (read the six feedback signals,
    :func:`inner_step`, write the three servo commands, step), with the same C++
    calls on the same objects (:mod:`vsim.host.native`; ``H`` its
    :func:`vsim.host.native.inner_handles`).
    """
    W, I, H = borrowed(W), borrowed(I), borrowed(H)  # Python holds them: uncounted
    get, put = H[hn.H_GET], H[hn.H_SET]
    r0, w0 = hn.H_READ, hn.H_WRITE
    for j in range(1, n_in):
        de, ail, rud = inner_step(
            j, hn.node_get(get, H[r0]), hn.node_get(get, H[r0 + 1]),
            hn.node_get(get, H[r0 + 2]), hn.node_get(get, H[r0 + 3]),
            hn.node_get(get, H[r0 + 4]), hn.node_get(get, H[r0 + 5]), W, I)
        hn.node_set(put, H[w0], de)
        hn.node_set(put, H[w0 + 1], ail)
        hn.node_set(put, H[w0 + 2], rud)
        hn.jsbsim_run(H[hn.H_RUN], H[hn.H_FDM])


@numba.njit(cache=True)  # holding the GIL, as native_inner_steps
def native_frame_rest(k_next: int, n_in: int, de: float, ail: float, rud: float, thr: float,
                      W: np.ndarray, I: np.ndarray, H: np.ndarray, R: np.ndarray,
                      m: np.ndarray, G: np.ndarray) -> None:
    """A frame after its kernel, and the next frame's reads, each JSBSim call made here.

    What :func:`fly` does through Python from the frame's commands on: the servo and
    throttle writes (:func:`vsim.host.native.command_frame`), the step, the inner steps
    (:func:`native_inner_steps`), then the next frame's measurements into the host's
    buffer ``m`` (:func:`vsim.host.native.read_measured`, ``R`` its references) and, when
    ``G`` has row ``k_next``, its gust there (:func:`vsim.host.native.read_side_gust`).
    ``H`` is :func:`vsim.host.native.frame_handles`'.
    """
    W, I, H, R = borrowed(W), borrowed(I), borrowed(H), borrowed(R)  # as native_frames
    m, G = borrowed(m), borrowed(G)
    hn.command_frame(H, de, ail, rud, thr)
    hn.jsbsim_run(H[hn.H_RUN], H[hn.H_FDM])
    native_inner_steps(n_in, W, I, H)
    hn.read_measured(H, R, m)
    if k_next < G.shape[0]:
        hn.read_side_gust(H, G[k_next])


@numba.njit(cache=True)  # holding the GIL, as native_inner_steps
def native_frames(k: int, stop: int, dt_frame: float, n_in: int, W: np.ndarray,
                  I: np.ndarray, H: np.ndarray, R: np.ndarray, m: np.ndarray, G: np.ndarray
                  ) -> tuple[int, int, float, float, float, float]:
    """Frames ``k`` .. ``stop`` - 1 flown whole, each :func:`frame_step` then
    :func:`native_frame_rest`, until one raises a flag (an event, a stop).

    Returns
    -------
    (k, flags, elevator_rad, aileron_rad, rudder_rad, throttle)
        ``flags`` 0: frames up to ``stop`` flown, ``k == stop``. Otherwise frame ``k``'s
        kernel has run (its row logged, its flags and commands returned) and the frame
        is not yet stepped: Python takes its events and steps it.
    """
    # Python holds every array over the call: the frames count no references
    W, I, H, R = borrowed(W), borrowed(I), borrowed(H), borrowed(R)
    m, G = borrowed(m), borrowed(G)
    while k < stop:
        flags, de, ail, rud, thr = frame_step(k, k * dt_frame, m, W, I)
        if flags:
            return k, flags, de, ail, rud, thr
        native_frame_rest(k + 1, n_in, de, ail, rud, thr, W, I, H, R, m, G)
        k += 1
    return k, 0, 0.0, 0.0, 0.0, 0.0


# --- the workspace: every float array the kernels run on is a view of one array ``W``,
# every int array a view of one array ``I`` (a numba call costs about 85 ns an array
# argument; the loop calls a kernel every host step). ``I`` starts with the layout: per
# float part its start in ``W``, rows and columns (1-D parts: rows 1).
W_PARTS = ("P", "S", "ZP", "ZL", "F", "INC", "log", "ev_val")
(L_P, L_S, L_ZP, L_ZL, L_F, L_INC, L_LOG, L_EVV) = range(0, 3 * len(W_PARTS), 3)
L_NEV = 3 * len(W_PARTS)  # out: the task's events this frame (frame_step's n_events)
L_OFF = L_NEV + 1  # OFF's 16 slots
L_EVC = L_OFF + 16  # ev_code's EV_MAX
L_SIZE = L_EVC + kt.EV_MAX


@jit
def _part(W: np.ndarray, I: np.ndarray, at: int) -> np.ndarray:
    """A 1-D part of the workspace (a view)."""
    a = I[at]
    return W[a:a + I[at + 2]]


@jit
def _part2(W: np.ndarray, I: np.ndarray, at: int) -> np.ndarray:
    """A 2-D part of the workspace (a view)."""
    a = I[at]
    return W[a:a + I[at + 1] * I[at + 2]].reshape((I[at + 1], I[at + 2]))


@jit
def _row(W: np.ndarray, I: np.ndarray, at: int, k: int) -> np.ndarray:
    """Row ``k`` of a 2-D part of the workspace (a view; one slice, not two)."""
    cols = I[at + 2]
    a = I[at] + k * cols
    return W[a:a + cols]


@jit
def frame_step(k: int, t_s: float, m: np.ndarray, W: np.ndarray, I: np.ndarray
               ) -> tuple[int, float, float, float, float]:
    """:func:`frame_kernel` on the workspace (:func:`workspace`): five arguments, not 13.

    Returns
    -------
    (flags, elevator_rad, aileron_rad, rudder_rad, throttle)
        As :func:`frame_kernel`'s; its ``n_events`` goes to ``I[L_NEV]``.
    """
    m, W, I = borrowed(m), borrowed(W), borrowed(I)  # Python holds them: uncounted
    P = _part(W, I, L_P)
    ZL = _part2(W, I, L_ZL)
    if P[R_PILOT] == PILOT_ILS:  # the task's and the pilot's arrays; no given inceptors
        ZP, ev_val, inc_row = _part2(W, I, L_ZP), _part2(W, I, L_EVV), P[0:0]
    else:  # a given row: ZL stands in for the ILS pilot's arrays, unread
        ZP, ev_val, inc_row = ZL, ZL, _row(W, I, L_INC, k)
    n_ev, flags, de, ail, rud, thr = frame_kernel(
        k, t_s, m, P, _part(W, I, L_S), I[L_OFF:L_OFF + 16], ZP, ZL, _part2(W, I, L_F),
        inc_row, _row(W, I, L_LOG, k), I[L_EVC:L_EVC + kt.EV_MAX], ev_val)
    I[L_NEV] = n_ev
    return flags, de, ail, rud, thr


@jit
def inner_step(j: int, theta: float, q: float, beta: float, p: float, r: float, phi: float,
               W: np.ndarray, I: np.ndarray) -> tuple[float, float, float]:
    """:func:`inner_kernel` on the workspace (:func:`workspace`)."""
    W, I = borrowed(W), borrowed(I)  # Python holds them: uncounted
    return inner_kernel(j, theta, q, beta, p, r, phi, _part(W, I, L_P), _part(W, I, L_S),
                        I[L_OFF:L_OFF + 16], _part2(W, I, L_ZL))


def workspace(arrays: dict[str, Any]) -> dict[str, Any]:
    """``arrays`` with its float parts moved into one array ``W`` and its int parts
    (``OFF``, ``ev_code``) into one ``I``: each entry becomes a view of them, with the
    same values, so Python reads and writes the very memory the kernels do.

    A float part given as its shape, ``(rows, cols)``, is zeros: ``W``'s own, untouched
    pages until the loop writes them. The log is one (22 MB for a 1,100-s approach):
    as an array of zeros copied in, a fresh process read and wrote all of it before
    the loop's first frame.
    """
    shapes = {name for name in W_PARTS if isinstance(arrays[name], tuple)}
    parts = [_float_part(arrays[name]) for name in W_PARTS]
    W = np.zeros(sum(a.size for a in parts))
    I = np.zeros(L_SIZE, dtype=np.int64)
    out = dict(arrays)
    at = 0
    for i, (name, a) in enumerate(zip(W_PARTS, parts, strict=True)):
        rows, cols = (1, a.shape[0]) if a.ndim == 1 else a.shape
        I[3 * i:3 * i + 3] = at, rows, cols
        view = W[at:at + a.size]
        if name not in shapes:  # a shape's zeros are W's already
            view[:] = a.ravel()
        out[name] = view if a.ndim == 1 else view.reshape(rows, cols)
        at += a.size
    I[L_OFF:L_OFF + 16] = arrays["OFF"]
    I[L_EVC:L_SIZE] = arrays["ev_code"]
    out["OFF"], out["ev_code"] = I[L_OFF:L_OFF + 16], I[L_EVC:L_SIZE]
    out["W"], out["I"] = W, I
    return out


def _float_part(part: np.ndarray | tuple[int, ...]) -> np.ndarray:
    """A float part of :func:`workspace`: an array as float64, or a shape as zeros that
    take no memory (every stride 0)."""
    if isinstance(part, tuple):
        return np.broadcast_to(np.float64(0.0), part)
    return np.asarray(part, dtype=np.float64)


def machine_code(kernel: Callable[..., Any], args: tuple) -> Callable[..., Any]:
    """``kernel``'s compiled code for the types of ``args``, called without numba's dispatch.

    numba's dispatcher types every argument of every call to find the code (about
    0.25 us a call of five arguments); the loop calls its kernels with arguments of the
    same types every host step, so it looks the code up once (compiling it, or loading
    it from the cache, as a first call would). The code takes its arguments as the
    types it was compiled for, unchecked: the loop gives it only its own arrays, Python
    numbers, and a host buffer whose type was looked at (:func:`_fly_every_step`).
    Under ``NUMBA_DISABLE_JIT=1`` the kernel is a plain function, returned as it is.
    """
    compile_ = getattr(kernel, "compile", None)  # a numba dispatcher's; a function has none
    if compile_ is None:
        return kernel
    return compile_(tuple(numba.typeof(a) for a in args))


# ------------------------------------------------------------------ Python's side


@dataclass
class Slots:
    """The slots' occupants as the loop flies them, and where their signals are logged.

    ``pilot_mode``/``lat_mode`` are the ``PILOT_*``/``LAT_*`` codes; ``pilot`` and
    ``lateral`` are the Python objects called every frame (None when compiled);
    ``col_lat``/``col_pilot`` the rows' first columns of the lateral and pilot signals.
    """

    pilot_mode: int
    lat_mode: int
    pilot: Any = None
    lateral: Any = None
    col_lat: int = 0
    col_pilot: int = 0
    lat_keys: list[str] = field(default_factory=list)
    pilot_keys: list[str] = field(default_factory=list)
    #: the six_dof law's signals' first column (its positions follow), -1: pitch mode
    col_six: int = -1
    #: pitch mode's explicit lateral follower's signals' first column, -1: none flies
    col_follow: int = -1


def slot_modes(st: Setup) -> tuple[int, int]:
    """Which occupants of the setup's slots the kernels fly compiled (``PILOT_*``, ``LAT_*``)."""
    from vsim.task.pilot import Pilot
    from vsim.task.slot import IlsPilot
    from vsim.vss.direct import DirectLateralLaw
    from vsim.vss.feedback import ResponseFeedback

    ils = type(st.pilot) is IlsPilot and type(st.pilot.pilot) is Pilot
    pilot_mode = PILOT_ILS if ils else PILOT_GIVEN
    lat_mode = {ResponseFeedback: LAT_FEEDBACK, DirectLateralLaw: LAT_DIRECT}.get(
        type(st.lateral), LAT_GIVEN)
    return pilot_mode, lat_mode


def scripted(pilot: Any) -> bool:
    """Whether the pilot slot holds a script the loop reads as a table."""
    from vsim.sim.slots import ScriptedPilot

    return type(pilot) is ScriptedPilot


def _check_layout(st: Setup, slots: Slots) -> None:
    """The kernels' row layout must be the loop's (a bug if not)."""
    from vsim.sim.frame import RAW
    from vsim.task.spec import TASK_SIGNALS
    from vsim.vss.feedback import SIGNAL_NAMES

    if len(RAW) != N_LOOP_VALUES or len(SIGNAL_NAMES) != N_SIG_LAT or len(TASK_SIGNALS) != (
            N_SIG_TASK):
        raise RuntimeError("vsim.sim.kernels.loop: the logged values have changed; "
                           "frame_kernel's row has not followed")
    if slots.pilot_mode == PILOT_ILS and len(slots.pilot_keys) != N_SIG_TASK + N_SIG_PILOT:
        raise RuntimeError("vsim.sim.kernels.loop: the ILS pilot logs "
                           f"{len(slots.pilot_keys)} signals; the kernels write "
                           f"{N_SIG_TASK + N_SIG_PILOT}")


def pack(st: Setup, scenario: Scenario, computer: AnalogComputer, safety: SafetyPilot,
         slots: Slots, n_frames: int, n_cols: int, dt_frame: float) -> dict[str, Any]:
    """The arrays :func:`frame_kernel` and :func:`inner_kernel` run on, from the setup.

    The compiled occupants (the ILS pilot, the response feedback, the pitch law) are
    copied, not changed: a setup flies again from the same start (reset its host).

    Parameters
    ----------
    st : vsim.sim.frame.Setup
        The setup.
    scenario : vsim.sim.scenario.Scenario
        Its scenario (the engage time, the direct gearing).
    computer, safety : AnalogComputer, SafetyPilot
        The run's own, freshly built.
    slots : Slots
        The occupants and the signal columns.
    n_frames : int
        Frames the run may fly.
    n_cols : int
        The logged columns (the log's width).
    dt_frame : float
        Frame step, s (a script's inceptors are tabled at ``k`` x ``dt_frame``).
    """
    from vsim.sim.frame import GROUND_FLOOR_FT, MODEL_STATE_LIMIT, N_FINITE

    _check_layout(st, slots)
    if not compiled_here():
        logging.getLogger("vsim").info(
            f"compiling the emulation loop (numba), once for this checkout: "
            f"{COMPILE_COST_TEXT}; later runs read it from {loop_cache_folder()}")
    else:
        logging.getLogger(__name__).debug(f"loop machine code: cache hit, {loop_cache_folder()}")
    n_in = int(st.frame_steps)
    F, ny = computer.frame_product(n_in)
    nx = computer.x.shape[0]
    R = _loop_parameters(st, scenario, slots, n_in, nx, ny)
    R[R_NU] = computer.n_inputs
    R[R_NFIN] = min(N_MEAS, N_FINITE)
    R[R_STATE_LIMIT] = MODEL_STATE_LIMIT
    R[R_FLOOR_FT] = GROUND_FLOOR_FT
    R[R_LAST_FRAME] = n_frames - 1
    empty = np.zeros(0)
    TP = TS = PP = PS = LP = LS = empty
    ZP = ZL = np.zeros((1, 3))
    INC = np.zeros((1, len(INC_COLUMNS)))
    if slots.pilot_mode == PILOT_ILS:
        TP, TS = kt.pack_task(st.pilot)
        PP, PS, ZP = kp.pack_pilot(st.pilot.pilot, n_frames)
    else:
        INC = _inceptor_table(st, slots, n_frames, dt_frame)
    if slots.lat_mode == LAT_FEEDBACK:
        LP, LS, ZL = kv.pack_lateral(st.lateral, n_frames * n_in, n_in)
    QP, QS = st.law.packed()
    SP, SS = safety.packed()
    XP, XS = _six_dof_parts(st, computer, R)
    RS = np.zeros(RS_SIZE + 3 * n_in + nx + computer.n_inputs)
    RS[RS_CMD:RS_CMD + CMD_SIZE] = np.nan
    RS[RS_VT_MODEL] = st.trim.vt_fps
    RS[_xu_start(n_in):_xu_start(n_in) + nx] = computer.x
    parts_p = [R, TP, PP, LP, QP, SP, XP]
    # after the safety pilot's: the trip's branch, then the six_dof law's state
    parts_s = [RS, TS, PS, LS, QS, SS, np.zeros(1), XS]
    op = np.cumsum([0] + [len(a) for a in parts_p])
    os_ = np.cumsum([0] + [len(a) for a in parts_s])
    OFF = np.zeros(16, dtype=np.int64)
    OFF[O_TP], OFF[O_PP], OFF[O_LP], OFF[O_QP], OFF[O_SP], OFF[O_SEND] = op[1:7]
    OFF[O_TS], OFF[O_PS], OFF[O_LS], OFF[O_QS], OFF[O_SS], OFF[O_TRIP] = os_[1:7]
    OFF[O_XP], OFF[O_XS] = op[6], os_[7]
    OFF[O_TH] = RS_SIZE
    OFF[O_XU] = _xu_start(n_in)
    return workspace({
        "P": np.concatenate(parts_p), "S": np.concatenate(parts_s), "OFF": OFF,
        "ZP": ZP, "ZL": ZL, "F": F, "INC": INC,
        "log": (n_frames, n_cols),
        "ev_code": np.zeros(kt.EV_MAX, dtype=np.int64), "ev_val": np.zeros((kt.EV_MAX, 3)),
    })


def _six_dof_parts(st: Setup, computer: AnalogComputer, R: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The six_dof law's parameters and state, the explicit lateral follower's after them
    (then ``R[R_LATF]`` is set); in pitch mode the follower's alone, or empty."""
    if st.six_dof is None:
        if follower(st) is None:
            return np.zeros(0), np.zeros(0)
        R[R_LATF] = 1.0
        return lf.pack_follower(follower(st))
    XP, XS = kx.pack_six_dof(st.six_dof, st.trim.vt_fps, computer.explicit_input_lead)
    if follower(st) is None:
        return XP, XS
    FP, FS = lf.pack_follower(follower(st))
    XP[kx.X_P_K_SF] = 0.0  # the side force is the follower's
    R[R_LATF] = 1.0
    return np.concatenate([XP, FP]), np.concatenate([XS, FS])


def _loop_parameters(st: Setup, scenario: Scenario, slots: Slots, n_in: int, nx: int,
                     ny: int) -> np.ndarray:
    """The loop's own ``R_*`` parameters and the feel."""
    trim = st.trim
    R = np.zeros(R_SIZE)
    R[R_NIN] = n_in
    R[R_DIRECT] = scenario.long.direct_deg_per_in * DEG2RAD
    R[R_ENGAGE_S] = scenario.long.engage_s - 1e-9
    R[R_ELEV_TRIM] = trim.elevator_rad
    R[R_THR_TRIM] = trim.throttle
    R[R_K_THETA] = st.gains.k_theta
    R[R_K_Q] = st.gains.k_q
    R[R_NX] = nx
    R[R_NU] = 2
    R[R_NY] = ny
    R[R_PILOT] = slots.pilot_mode
    R[R_LAT] = slots.lat_mode
    if slots.lat_mode == LAT_DIRECT:
        R[R_AIL_TRIM] = st.lateral.aileron_trim_rad
        R[R_RUD_TRIM] = st.lateral.rudder_trim_rad
    R[R_COL_LAT] = slots.col_lat
    R[R_COL_PILOT] = slots.col_pilot
    R[R_SIX] = 1.0 if st.six_dof is not None else 0.0
    # six_dof's signals, or in pitch mode the explicit lateral follower's (its only ones)
    R[R_COL_SIX] = slots.col_six if slots.col_six >= 0 else slots.col_follow
    R[R_FEEL:R_FEEL + FEEL_SIZE] = st.feel.packed()
    R[R_LEVEL:R_LEVEL + LEVEL_SIZE] = leveler_parameters(st, scenario)
    return R


def leveler_parameters(st: Setup, scenario: Scenario) -> np.ndarray:
    """The wing-leveler's parameters (:func:`vsim.vss.wing_leveler.pack_leveler`)."""
    from vsim.sim.slots import wing_leveler_on
    from vsim.vss.wing_leveler import pack_leveler

    lt = scenario.lat
    return pack_leveler(wing_leveler_on(scenario, st.pilot), lt.bank_hold_deg,
                        lt.leveler_k_phi_deg_per_deg, lt.leveler_k_p_deg_per_deg_s)


def _inceptor_table(st: Setup, slots: Slots, n_frames: int, dt_frame: float) -> np.ndarray:
    """A script's inceptors at every frame; zeros a Python pilot's answers overwrite."""
    if slots.pilot is None and scripted(st.pilot):
        return st.pilot.table(np.array([k * dt_frame for k in range(n_frames)]))
    return np.zeros((n_frames, len(INC_COLUMNS)))


def _xu_start(n_in: int) -> int:
    """Where the analog computer's [state; input] starts in the loop's state."""
    return RS_SIZE + 3 * n_in


def _model_gust(st: Setup, arrays: dict[str, Any], gusty: bool) -> Callable[[], None] | None:
    """What puts the host's gust into the analog computer's gust inputs each frame
    (``u_g`` ft/s, ``alpha_g = w_g/V`` rad; six_dof, vsim.sim.frame.AnalogComputer's
    ``gust``), or None: pitch mode, or calm air (the inputs stay zero)."""
    P, S, OFF = arrays["P"], arrays["S"], arrays["OFF"]
    if int(P[R_NU]) < 5 or not gusty:
        return None
    at = int(OFF[O_XU]) + int(P[R_NX]) + 2
    xg = S[at:at + 2]  # a view: written in place
    read = st.host.gust_longitudinal
    inv_v = 1.0 / st.trim.vt_fps

    def put() -> None:
        u_g, w_g = read()
        xg[0] = u_g
        xg[1] = w_g * inv_v

    return put


def fly(st: Setup, arrays: dict[str, Any], slots: Slots, n_frames: int, dt_frame: float,
        event: Callable[[float, str, str], None], t_log: list[float], clock: list[float],
        meta_long: str, tap: Callable[[], None] | None = None, tap_every: int = 0) -> None:
    """Fly the frames; rows are logged in ``arrays["log"]``, their times in ``t_log``.

    Parameters
    ----------
    st : vsim.sim.frame.Setup
        The setup :func:`pack` packed (its host is flown).
    arrays : dict
        :func:`pack`'s.
    slots : Slots
        The occupants; ``slots.pilot``/``slots.lateral`` are called from Python.
    n_frames : int
        Frames at most (the task may end the run sooner).
    dt_frame : float
        Frame step, s.
    event : callable
        ``event(t_s, kind, message)``: where the run's events go.
    t_log : list of float
        Out: each complete row's time, s.
    clock : list of float
        Out: ``clock[0]`` the frame's time, s (the failure message's).
    meta_long : str
        The longitudinal configuration, for the engage event.
    tap : callable, optional
        Called after every ``tap_every``-th frame's row (a live viewer's feed); one
        integer test a frame when absent.

    An exception from the host or a Python occupant leaves ``t_log`` as long as the
    rows that are complete.

    Long because it is the loop every host step runs through: its locals are bound
    once, and a helper called a frame would cost the run a Python call a frame.
    """
    host = st.host
    n_in = int(st.frame_steps)
    read_inner, command_surfaces, host_step = host.inner_io()
    host_read, host_command = host.read, host.command
    P, INC, log, W, I = (arrays[k] for k in ("P", "INC", "log", "W", "I"))
    ask_pilot = _python_pilot(slots, INC, log, P)
    lat_frame, lat_inner = _python_lateral(slots, log, n_in, int(P[R_NY]))
    gust_log = arrays.get("gust")  # the host's gust a frame (vsim.sim.runner.GUST_SIGNALS)
    host_gust = _follower_gust(st, arrays, host.gust) if gust_log is not None else None
    model_gust = _model_gust(st, arrays, gust_log is not None)
    forces, positions, x_dlc, c_pos = _python_forces(host, slots, arrays["OFF"])
    tap_at = tap_every if tap is not None and tap_every > 0 else -1
    if n_in == 1 and all(f is None for f in (ask_pilot, lat_frame, host_gust, model_gust,
                                             forces)):
        _fly_every_step(host, arrays, n_frames, dt_frame, event, t_log, clock, meta_long,
                        tap, tap_every)
        return
    io = _native_frame(host, n_in, (ask_pilot, lat_frame, lat_inner, model_gust, forces),
                       host_gust)
    if io is not None:
        _fly_native(host, arrays, n_frames, dt_frame, event, t_log, clock, meta_long, tap,
                    tap_every, n_in, io)
        return
    S = arrays["S"]
    inner = machine_code(inner_step, (1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, W, I))
    steps = range(1, n_in)
    handles = _native_handles(host) if lat_inner is None and n_in > 1 else None
    if handles is not None:  # the inner steps' JSBSim calls made by the compiled code
        native_steps = machine_code(native_inner_steps, (n_in, W, I, handles))
        steps = range(0)
    m_typed, frame = None, frame_step
    for k in range(n_frames):
        t_s = k * dt_frame
        clock[0] = t_s
        m = host_read()
        if m is not m_typed:  # the host's buffer: typed once (a new one: the dispatcher)
            frame = machine_code(frame_step, (k, t_s, m, W, I)) if m_typed is None else (
                frame_step)
            m_typed = m
        if host_gust is not None:
            gust_log[k] = host_gust()
        if model_gust is not None:
            model_gust()
        if positions is not None:
            log[k, c_pos:c_pos + 2] = positions()
        if ask_pilot is not None:
            ask_pilot(k, t_s, m)
        flags, de, ail, rud, thr = frame(k, t_s, m, W, I)
        if flags:  # the rare frame: events, a stop
            _frame_events(t_s, m, flags, arrays, event, meta_long)
        if lat_frame is not None:
            ail, rud = lat_frame(k, t_s, m)
        t_log.append(t_s)
        if k == tap_at:
            tap()
            tap_at += tap_every
        if flags & (F_DONE | F_LAST):
            break
        if forces is not None:
            forces(S[x_dlc], S[x_dlc + 1], S[x_dlc + 2])
        host_command(de, ail, rud, thr)
        host_step()
        if handles is not None:
            native_steps(n_in, W, I, handles)
        for j in steps:
            theta, q, beta, p, r, phi = read_inner()
            de, ail, rud = inner(j, theta, q, beta, p, r, phi, W, I)
            if lat_inner is not None:
                ail, rud = lat_inner(j, beta, p, r)
            command_surfaces(de, ail, rud)
            host_step()


def _native_frame(host: Any, n_in: int, python_parts: tuple[Any, ...], host_gust: Any
                  ) -> tuple[np.ndarray, np.ndarray] | None:
    """The host's way for a whole frame's JSBSim calls from compiled code
    (:meth:`vsim.host.jsbsim_host.Host.native_frame_handles`), or None: an occupant or
    a force control called from Python, a gust fed to a follower, a frame of one step,
    or a host without that way (then :func:`_native_handles` may still take the inner
    steps)."""
    if n_in < 2 or any(part is not None for part in python_parts):
        return None
    if host_gust is not None and host_gust != getattr(host, "gust", None):
        return None
    handles = getattr(type(host), "native_frame_handles", None)
    return handles(host) if callable(handles) else None


#: Frames :func:`native_frames` flies at most before Python runs again (30 s flown at
#: 30 Hz, 25-35 ms on the ILS approach): a Ctrl-C, which Python sees only between its
#: own operations, stops the run within that.
BATCH_FRAMES = 900


def _fly_native(host: Any, arrays: dict[str, Any], n_frames: int, dt_frame: float,
                event: Callable[[float, str, str], None], t_log: list[float],
                clock: list[float], meta_long: str, tap: Callable[[], None] | None,
                tap_every: int, n_in: int, io: tuple[np.ndarray, np.ndarray]) -> None:
    """:func:`fly`'s loop when every occupant is compiled and the host's frames are made
    from compiled code (``io``: :func:`_native_frame`'s): :func:`native_frames` flies
    them up to a flagged frame or the tap's, which Python finishes; the same rows,
    events and stops as :func:`fly`.

    The first frame's measurements and gust are read through Python; every later
    frame's by the frame before, after its steps, where :func:`fly` reads them (nothing
    changes the host between). The rows' times go to ``t_log`` as ``k * dt_frame``
    (the values the kernel was given), those complete whatever raises.
    """
    H, R = io
    W, I = arrays["W"], arrays["I"]
    gust_log = arrays.get("gust")
    G = gust_log if gust_log is not None else np.empty((0, 3))
    m = host.read()
    if gust_log is not None and n_frames > 0:
        gust_log[0] = host.gust()
    frame = machine_code(frame_step, (0, 0.0, m, W, I))
    frames = machine_code(native_frames, (0, 1, dt_frame, n_in, W, I, H, R, m, G))
    rest = machine_code(native_frame_rest, (1, n_in, 0.0, 0.0, 0.0, 0.0, W, I, H, R, m, G))
    tap_at = tap_every if tap is not None and tap_every > 0 else -1
    k = rows = 0  # rows: those complete (logged), whatever raises
    try:
        while k < n_frames:
            stop = min(tap_at if 0 <= tap_at < n_frames else n_frames, k + BATCH_FRAMES)
            k, flags, de, ail, rud, thr = frames(k, stop, dt_frame, n_in, W, I, H, R, m, G)
            rows = k
            if k >= n_frames:
                break
            if not flags and k != tap_at:  # a batch's end: the next one flies frame k
                continue
            t_s = k * dt_frame
            if not flags:  # the tap's frame: its kernel here
                flags, de, ail, rud, thr = frame(k, t_s, m, W, I)
            if flags:  # the rare frame: events, a stop
                _frame_events(t_s, m, flags, arrays, event, meta_long)
            rows = k + 1
            if k == tap_at:  # the tap reads t_log: the times so far first
                _times_up_to(t_log, rows, dt_frame)
                tap()
                tap_at += tap_every
            if flags & (F_DONE | F_LAST):
                break
            rest(k + 1, n_in, de, ail, rud, thr, W, I, H, R, m, G)
            k += 1
    finally:
        _times_up_to(t_log, rows, dt_frame)
        clock[0] = k * dt_frame


def _native_handles(host: Any) -> np.ndarray | None:
    """The host's way for the compiled inner steps into JSBSim
    (:meth:`vsim.host.jsbsim_host.Host.native_inner_handles`), or None: a host without
    one (linear, stock) is stepped through Python, as is one wrapped by an object whose
    own class does not have it (a wrapper may change what its ``inner_io`` hands on)."""
    handles = getattr(type(host), "native_inner_handles", None)
    return handles(host) if callable(handles) else None


def _fly_every_step(host: Any, arrays: dict[str, Any], n_frames: int, dt_frame: float,
                    event: Callable[[float, str, str], None], t_log: list[float],
                    clock: list[float], meta_long: str, tap: Callable[[], None] | None,
                    tap_every: int) -> None:
    """:func:`fly`'s loop when a frame is a host step and every occupant is compiled
    (scripted inputs, calibration manoeuvres): a read, one kernel call, the commands and
    the step a row, nothing else (the same rows, events and stops as :func:`fly`).

    Each Python operation here costs every host step (about 50 ns a call), so: the
    servos are set through the host's own setters (:meth:`servo_io`, no wrapper call
    between); the throttle is written only when it changes (a script holds it for most
    of a run; writing the same throttle again changes nothing in the host); the rows'
    times go to ``t_log`` after the loop, as ``k * dt_frame`` (the values the kernel was
    given); ``clock[0]`` is set only at the end.
    """
    host_read = host.read
    set_e, set_a, set_r, set_throttle, host_step = host.servo_io()
    W, I = arrays["W"], arrays["I"]
    m_typed, frame = None, frame_step
    tap_at = tap_every if tap is not None and tap_every > 0 else -1
    thr_held = math.nan  # never equal: the first row writes the throttle
    k = rows = 0  # rows: those complete (logged), whatever raises
    try:
        for k in range(n_frames):
            t_s = k * dt_frame
            m = host_read()
            if m is not m_typed:  # the host's buffer: typed once (a new one: the dispatcher)
                frame = machine_code(frame_step, (k, t_s, m, W, I)) if m_typed is None else (
                    frame_step)
                m_typed = m
            flags, de, ail, rud, thr = frame(k, t_s, m, W, I)
            if flags:  # the rare frame: events, a stop
                _frame_events(t_s, m, flags, arrays, event, meta_long)
                if flags & (F_DONE | F_LAST):
                    rows = k + 1
                    if k == tap_at:
                        _times_up_to(t_log, rows, dt_frame)
                        tap()
                    break
            rows = k + 1
            if k == tap_at:  # the tap reads t_log: the times so far first
                _times_up_to(t_log, rows, dt_frame)
                tap()
                tap_at += tap_every
            set_e(de)
            set_a(ail)
            set_r(rud)
            if thr != thr_held:
                set_throttle(thr)
                thr_held = thr
            host_step()
    finally:
        _times_up_to(t_log, rows, dt_frame)
        clock[0] = k * dt_frame


def _times_up_to(t_log: list[float], rows: int, dt_frame: float) -> None:
    """``t_log`` made ``rows`` long: row ``j``'s time is ``j * dt_frame``, s."""
    t_log.extend([j * dt_frame for j in range(len(t_log), rows)])


def follower(st: Setup) -> Any:
    """The setup's explicit lateral follower design (vsim.vss.lateral_follow), or None:
    six_dof's (``st.six_dof.lateral``) or pitch mode's (``st.lateral_follow``)."""
    if st.six_dof is not None:
        return st.six_dof.lateral
    return st.lateral_follow


def _follower_gust(st: Setup, arrays: dict[str, Any], read: Callable[[], Any]
                   ) -> Callable[[], Any]:
    """``read`` (the host's lateral gust), also putting it into the explicit lateral
    follower's gust inputs (``v_g/V`` rad, ``p_g``, ``r_g`` rad/s); ``read`` itself
    without a follower."""
    if follower(st) is None:
        return read
    P, S, OFF = arrays["P"], arrays["S"], arrays["OFF"]
    if P[R_LATF] == 0.0:
        return read
    at = int(OFF[O_XS]) + (kx.X_S_SIZE if P[R_SIX] != 0.0 else 0) + lf.LF_S_GUST
    xg = S[at:at + 3]  # a view: written in place
    inv_v = 1.0 / st.trim.vt_fps

    def put() -> Any:
        g = read()
        xg[0] = g[0] * inv_v
        xg[1] = g[1]
        xg[2] = g[2]
        return g

    return put


def _python_forces(host: Any, slots: Slots, OFF: np.ndarray
                   ) -> tuple[Callable[..., Any] | None, Callable[[], Any] | None, int, int]:
    """The six_dof mode's force-control writes and position reads, the index of the dlc
    command in ``S`` (the side force's and the drag petals' follow it) and the positions'
    log column."""
    if slots.col_six < 0:
        return None, None, 0, 0
    assert kx.X_S_SF == kx.X_S_DLC + 1 and kx.X_S_SB == kx.X_S_DLC + 2  # one slice of S
    read = host.force_positions

    def positions() -> tuple[float, float]:
        f = read()  # vsim.host.protocol.ForceControls
        return f.dlc_rad * RAD2DEG, f.sideforce_rad * RAD2DEG

    return (host.command_forces, positions, int(OFF[O_XS]) + kx.X_S_DLC,
            slots.col_six + N_SIG_SIX)


def _frame_events(t_s: float, m: np.ndarray, flags: int, arrays: dict[str, Any],
                  event: Callable[[float, str, str], None], meta_long: str) -> None:
    """A frame's events; raises where the frame stops the run (no row logged then)."""
    from vsim.core.errors import VsimError
    from vsim.sim.frame import GROUND_FLOOR_FT, ground_contact, model_state_fault

    if flags & F_SHORT_READ:
        raise VsimError(f"the host reads {len(m)} measurements; the loop needs "
                        f"the {N_MEAS} of vsim.core.flight.MEASUREMENTS")
    if flags & F_NOT_FINITE:
        raise VsimError(f"host state not finite at t = {t_s:.3f} s")
    if flags & F_GROUND:
        crash = ground_contact(t_s, float(m[I_HAGL]), GROUND_FLOOR_FT)
        event(t_s, "ground_contact", crash)
        raise VsimError(crash)
    if flags & ~(F_DONE | F_LAST):
        _events(t_s, int(arrays["I"][L_NEV]), flags, arrays, event, meta_long)
    if flags & F_FAULT:  # the frame's events up to the computer's, then the stop
        S = arrays["S"]
        raise VsimError(model_state_fault(t_s, float(S[RS_FAULT]), float(S[RS_FAULT + 1])))


def _python_pilot(slots: Slots, INC: np.ndarray, log: np.ndarray, P: np.ndarray
                  ) -> Callable[..., Any] | None:
    """``ask(k, t_s, m)``: a Python pilot's answer, written into row ``k`` of ``INC``.

    His signals go straight into row ``k`` of the log (the kernel leaves those columns).
    A read the kernel will refuse (:func:`_unflyable`) is not shown to him.
    """
    pilot = slots.pilot
    if pilot is None:
        return None
    from vsim.sim.slots import read_inceptors

    get = _getter(list(pilot.signals)) if slots.pilot_keys else None
    c0, c1 = slots.col_pilot, slots.col_pilot + len(slots.pilot_keys)

    def ask(k: int, t_s: float, m: np.ndarray) -> Any:
        if _unflyable(m, P):
            return None
        inc = pilot.step(t_s, dict(zip(MEASUREMENTS, m.tolist(), strict=False)))
        row = INC[k]
        row[:C_DISENGAGE] = read_inceptors(inc)
        row[C_DISENGAGE] = 1.0 if pilot.disengage_requested else 0.0
        row[C_DONE] = 1.0 if pilot.done else 0.0
        if get is not None:
            log[k, c0:c1] = get(pilot.signals)
        return inc

    return ask


def _python_lateral(slots: Slots, log: np.ndarray, n_in: int, ny: int
                    ) -> tuple[Callable[..., Any] | None, Callable[..., Any] | None]:
    """A Python lateral law's frame (``(k, t_s, m) -> commands``) and inner steps."""
    law = slots.lateral
    if law is None:
        return None, None
    needs_obs = isinstance(law, StepOnlyLateral)
    get = _getter(slots.lat_keys)
    c_lat, c_loop = slots.col_lat, N_MEAS + ny  # the loop's values: vsim.sim.frame.RAW
    law_frame, law_inner = law.frame, law.inner

    def frame(k: int, t_s: float, m: np.ndarray) -> tuple[float, float]:
        row = log[k]
        # the inceptors the frame flew, as logged: the stick where the feel put it, the
        # wheel with the wing-leveler's share, whoever the pilot was
        inc = Inceptors(stick_in=row[c_loop], stick_lb=row[c_loop + 1],
                        wheel_deg=row[c_loop + 2], pedal_in=row[c_loop + 3],
                        throttle=row[c_loop + 4], pitch_trim_deg=row[c_loop + 5],
                        computer_elevator_deg=row[c_loop + 6])
        if needs_obs:
            law.obs, law.t_s = dict(zip(MEASUREMENTS, m.tolist(), strict=False)), t_s
        law_frame(inc, n_in)
        ail, rud = law_inner(0, float(m[I_BETA]), float(m[I_P]), float(m[I_R]))
        row[c_loop + 8], row[c_loop + 9] = ail, rud
        if get is not None:
            row[c_lat:c_lat + len(slots.lat_keys)] = get(law.signals)
        return ail, rud

    return frame, law_inner


def _getter(keys: list[str]) -> Callable[[Any], tuple] | None:
    """The signals ``keys`` of a mapping as a tuple, in one C call (None: no keys)."""
    from operator import itemgetter

    if not keys:
        return None
    if len(keys) == 1:
        key = keys[0]
        return lambda d: (d[key],)
    return itemgetter(*keys)


def _events(t_s: float, n_ev: int, flags: int, arrays: dict[str, Any], event: Any,
            meta_long: str) -> None:
    """The frame's events in the order they happened: the task's, engage, hand-over, trip."""
    for kind, message in kt.event_messages(arrays["ev_code"], arrays["ev_val"], n_ev):
        event(t_s, kind, message)
    if flags & F_ENGAGE:
        event(t_s, "engage", f"VSS engaged at trim, configuration {meta_long}")
    if flags & F_DISENGAGE_TASK:
        event(t_s, "disengage", "safety pilot takes over at the flare (task)")
    if flags & F_TRIP:
        P, S, OFF = arrays["P"], arrays["S"], arrays["OFF"]
        args = [float(v) for v in S[RS_SAFETY:RS_SAFETY + 6]]
        code = int(S[OFF[O_TRIP]])
        if code > TRIP_SIX:  # a force control at its travel (vsim.vss.six_dof_law)
            msg = kx.saturation_message(code - TRIP_SIX, P[OFF[O_XP]:])
            event(t_s, "disengage", f"safety pilot: {msg}")
            return
        SP, SS = P[OFF[O_SP]:OFF[O_SEND]], S[OFF[O_SS]:OFF[O_TRIP]]
        event(t_s, "disengage", f"safety pilot: {ks.safety_message(code, *args, SP, SS)}")
