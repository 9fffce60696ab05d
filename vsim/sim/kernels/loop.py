"""The runner's loop for the ILS task, compiled: the same frames, the same bits.

:func:`vsim.sim.runner.run` flies this loop when the setup is the ILS task's (an
:class:`~vsim.task.slot.IlsPilot` with its :class:`~vsim.task.pilot.Pilot`, the
:class:`~vsim.vss.feedback.ResponseFeedback` lateral law, the
:class:`~vsim.vss.following.PitchFollowingLaw` and a spring feel). Each 30 Hz frame
Python reads the host and calls :func:`frame_kernel` once: the task, the pilot
model, the analog computer's frame, the lateral law's frame, the first host
step's pitch law, lateral feedback and safety check, and the logged row. Each
further host step of the frame Python reads the five feedback signals and calls
:func:`inner_kernel` (the pitch law and the lateral feedback). Only the host's
reads, writes and steps stay in Python: they are JSBSim's.

The reference is ``vsim.sim.runner.run(..., engine="python")``: its loop, statement
by statement, is what these kernels compute, and ``tests/test_kernel_loop.py``
holds a whole run of each shipped ILS scenario to it bit for bit.

Layout: every component's parameters and state (``vsim.sim.kernels.task``,
``pilot``, ``vss``) are packed one after another into one parameter array ``P``
and one state array ``S`` (one argument each instead of a dozen: a numba call
costs about 85 ns an array argument); ``OFF`` holds where each part starts.
The runner's own part comes first: ``R_*`` slots in ``P``, ``RS_*`` in ``S``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from vsim.core.flight import MEASUREMENTS
from vsim.core.units import DEG2RAD
from vsim.sim.kernels import CMD_SIZE, compiled_here, jit
from vsim.sim.kernels import pilot as kp
from vsim.sim.kernels import task as kt
from vsim.vss import feedback_law as kv
from vsim.vss import following as kf
from vsim.vss import safety as ks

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
I_ELEV = MEASUREMENTS.index("elevator_rad")
I_HAGL = MEASUREMENTS.index("h_agl_ft")
N_MEAS = len(MEASUREMENTS)

# --- the runner's parameters, P[0:R_SIZE]
R_NIN = 0  # host steps a frame
R_ENGAGE_S = 1  # engage time less 1e-9, s
R_DIRECT = 2  # direct elevator gearing, rad/in
R_ELEV_TRIM = 3  # host trim elevator, rad
R_THR_TRIM = 4  # trim throttle, 0..1
R_RAD_PER_IN = 5  # the model's elevator gearing, rad/in
R_LB_PER_IN = 6  # the stick spring, lb/in
R_LO_IN = 7  # forward stick stop, in
R_HI_IN = 8  # aft stick stop, in
R_K_THETA = 9
R_K_Q = 10
R_NFIN = 11  # the measurements checked for finiteness
R_NX = 12  # analog computer states
R_NY = 13  # analog computer outputs at the frame's first step
R_SIZE = 14

# --- the logged row after the measurements and the computer's outputs: the loop's own
# values (vsim.sim.frame.RAW), then the lateral law's, the task's and the pilot's signals
N_LOOP_VALUES = 21
N_SIG_LAT = 13  # vsim.vss.feedback.SIGNAL_NAMES
N_SIG_TASK = 10  # vsim.task.spec.TASK_SIGNALS
N_SIG_PILOT = 5  # vsim.task.pilot.Pilot.signals

# --- the runner's state, S[0:RS_SIZE + ...]
RS_ENGAGED = 0
RS_TRIPPED = 1
RS_REF = 2  # 5 slots: theta, alpha, gamma, vt, h_dot at engage (the perturbations' zero)
RS_DE = 7  # the elevator command held through the frame, rad
RS_SAFETY = 8  # 6 slots: the safety check's arguments when it tripped
RS_CMD = 14  # CMD_SIZE slots: the task's command this frame
RS_INC = RS_CMD + CMD_SIZE  # 5: stick_in, wheel_deg, pedal_in, throttle, stick_lb
RS_SIG_LAT = RS_INC + 5  # the lateral law's logged signals
RS_SIG_TASK = RS_SIG_LAT + N_SIG_LAT  # the task's
RS_SIG_PILOT = RS_SIG_TASK + N_SIG_TASK  # the pilot model's
RS_SIZE = RS_SIG_PILOT + N_SIG_PILOT  # then 3 x n_in: theta, q, feedforward of each step; then xu

# --- OFF: where each part starts in P and S
O_TP, O_TS, O_PP, O_PS, O_LP, O_LS, O_QP, O_QS, O_SP, O_SS, O_SEND, O_TH, O_XU, O_TRIP = range(14)

# --- the flags frame_kernel returns (the runner's events, in the order the reference
# emits them after the task's own)
F_ENGAGE, F_DISENGAGE_TASK, F_TRIP, F_DONE = 1, 2, 4, 8


@jit
def frame_kernel(k: int, t_s: float, m: np.ndarray, P: np.ndarray, S: np.ndarray,
                 OFF: np.ndarray, ZP: np.ndarray, ZL: np.ndarray, F: np.ndarray,
                 log: np.ndarray, ev_code: np.ndarray, ev_val: np.ndarray
                 ) -> tuple[int, int, float, float, float, float]:
    """One outer frame up to the first host step's commands (vsim.sim.runner.run's body).

    Parameters
    ----------
    k : int
        Frame index; its row of ``log``.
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
    log : ndarray
        The logged rows (``vsim.sim.runner`` column order); row ``k`` is written.
    ev_code, ev_val : ndarray
        Out: the task's events this frame (:func:`vsim.sim.kernels.task.event_messages`).

    Returns
    -------
    (n_events, flags, elevator_rad, aileron_rad, rudder_rad, throttle)
        ``n_events`` the task's events, -1 when the host state is not finite
        (nothing is changed then); ``flags`` the F_* bits; the servo commands
        (absolute, rad) and the throttle (0..1) for the frame's first host step.
    """
    n_fin = int(P[R_NFIN])
    acc = 0.0
    for i in range(n_fin):  # sum() of the reference: a NaN or inf anywhere propagates
        acc += m[i]
    if not math.isfinite(acc):
        return -1, 0, 0.0, 0.0, 0.0, 0.0
    n_in = int(P[R_NIN])
    TP, TS = P[OFF[O_TP]:OFF[O_PP]], S[OFF[O_TS]:OFF[O_PS]]
    PP, PS = P[OFF[O_PP]:OFF[O_LP]], S[OFF[O_PS]:OFF[O_LS]]
    LP, LS = P[OFF[O_LP]:OFF[O_QP]], S[OFF[O_LS]:OFF[O_QS]]
    QP, QS = P[OFF[O_QP]:OFF[O_SP]], S[OFF[O_QS]:OFF[O_SS]]
    SP, SS = P[OFF[O_SP]:OFF[O_SEND]], S[OFF[O_SS]:OFF[O_TRIP]]
    cmd = S[RS_CMD:RS_CMD + CMD_SIZE]
    inc = S[RS_INC:RS_INC + 5]
    sig_lat = S[RS_SIG_LAT:RS_SIG_LAT + N_SIG_LAT]
    sig_task = S[RS_SIG_TASK:RS_SIG_TASK + N_SIG_TASK]
    sig_pilot = S[RS_SIG_PILOT:RS_SIG_PILOT + N_SIG_PILOT]

    # the pilot slot: the task, then the pilot model on the task's command
    n_ev = kt.task_step(t_s, m, TP, TS, cmd, sig_task, ev_code, ev_val)
    kp.pilot_step(m, TS[kt.S_TRACK], cmd, PP, PS, ZP, inc, sig_pilot)
    stick_in = min(max(inc[0], P[R_LO_IN]), P[R_HI_IN])

    flags = 0
    engaged = S[RS_ENGAGED] != 0.0
    tripped = S[RS_TRIPPED] != 0.0
    engage_s = P[R_ENGAGE_S]
    nx = int(P[R_NX])
    xu = S[OFF[O_XU]:OFF[O_XU] + nx + 2]
    if k == 0 or (not engaged and not tripped and t_s >= engage_s):
        S[RS_REF] = m[I_THETA]
        S[RS_REF + 1] = m[I_ALPHA]
        S[RS_REF + 2] = m[I_GAMMA]
        S[RS_REF + 3] = m[I_VT]
        S[RS_REF + 4] = m[I_HDOT]
        if not engaged and not tripped and t_s >= engage_s:
            engaged = True
            for i in range(nx):  # AnalogComputer.reset
                xu[i] = 0.0
            flags |= F_ENGAGE
    if engaged and TS[kt.S_DISENGAGE] != 0.0:
        engaged, tripped = False, True
        flags |= F_DISENGAGE_TASK
    # the ILS pilot has no pitch-trim knob nor computer input; the reference still adds
    # their zeros, and -0.0 + 0.0 is +0.0: kept for the bits
    trim_deg = 0.0
    comp_deg = 0.0
    de_model = P[R_RAD_PER_IN] * stick_in + (trim_deg + comp_deg) * DEG2RAD
    throttle = min(max(inc[3], 0.0), 1.0)
    u0 = de_model if engaged else 0.0

    # the analog computer's frame (AnalogComputer.frame), its state moved to the end
    ny = int(P[R_NY])
    xu[nx] = u0
    xu[nx + 1] = throttle - P[R_THR_TRIM]
    r = np.dot(F, xu)
    th0 = OFF[O_TH]
    for i in range(3 * n_in):
        S[th0 + i] = r[ny + i]
    for i in range(nx):
        xu[i] = r[ny + 3 * n_in + i]
    ff_rad = r[ny - 1]

    kv.lat_frame(inc[1], inc[2], n_in, LP, LS)
    theta0 = S[RS_REF]
    direct_cmd = P[R_ELEV_TRIM] + P[R_DIRECT] * stick_in
    th_err = r[ny] - (m[I_THETA] - theta0)
    q_err = r[ny + n_in] - m[I_Q]
    de_cmd = kf.pitch_command(th_err, q_err, ff_rad, QP, QS) if engaged else direct_cmd
    ail_cmd, rud_cmd = kv.lat_inner(0, m[I_BETA], m[I_P], m[I_R], LP, LS, ZL, sig_lat)
    if engaged:
        code = ks.safety_check(m[I_THETA], m[I_PHI], m[I_VT], th_err, de_cmd, m[I_ELEV], SP, SS)
        if code != 0:
            S[RS_SAFETY] = m[I_THETA]
            S[RS_SAFETY + 1] = m[I_PHI]
            S[RS_SAFETY + 2] = m[I_VT]
            S[RS_SAFETY + 3] = th_err
            S[RS_SAFETY + 4] = de_cmd
            S[RS_SAFETY + 5] = m[I_ELEV]
            S[OFF[O_TRIP]] = code  # the trip's branch, for its message
            engaged, tripped = False, True
            flags |= F_TRIP
            de_cmd = direct_cmd
    S[RS_ENGAGED] = 1.0 if engaged else 0.0
    S[RS_TRIPPED] = 1.0 if tripped else 0.0
    S[RS_DE] = de_cmd

    # the logged row: measurements, the computer's outputs, the loop's values, signals
    row = log[k]
    for i in range(N_MEAS):
        row[i] = m[i]
    for i in range(ny):
        row[N_MEAS + i] = r[i]
    c = N_MEAS + ny
    row[c] = stick_in
    row[c + 1] = P[R_LB_PER_IN] * stick_in
    row[c + 2] = inc[1]
    row[c + 3] = inc[2]
    row[c + 4] = inc[3]
    row[c + 5] = trim_deg
    row[c + 6] = comp_deg
    row[c + 7] = de_cmd
    row[c + 8] = ail_cmd
    row[c + 9] = rud_cmd
    row[c + 10] = 1.0 if engaged else 0.0
    row[c + 11] = ff_rad if engaged else 0.0
    row[c + 12] = P[R_K_THETA] * th_err + P[R_K_Q] * q_err if engaged else 0.0
    row[c + 13] = QS[kf.PITCH_S_DELTA_I] if engaged else 0.0
    row[c + 14] = u0
    row[c + 15] = throttle
    for i in range(5):
        row[c + 16 + i] = S[RS_REF + i]
    c += N_LOOP_VALUES
    for i in range(N_SIG_LAT):
        row[c + i] = sig_lat[i]
    c += N_SIG_LAT
    for i in range(N_SIG_TASK):
        row[c + i] = sig_task[i]
    c += N_SIG_TASK
    for i in range(N_SIG_PILOT):
        row[c + i] = sig_pilot[i]
    if TS[kt.S_DONE] != 0.0:
        flags |= F_DONE
    return n_ev, flags, de_cmd, ail_cmd, rud_cmd, throttle


@jit
def inner_kernel(j: int, theta: float, q: float, beta: float, p: float, r: float,
                 P: np.ndarray, S: np.ndarray, OFF: np.ndarray, ZL: np.ndarray
                 ) -> tuple[float, float, float]:
    """Host step ``j`` (1 .. n_in - 1) of the frame: the pitch law and the lateral feedback.

    Parameters
    ----------
    j : int
        Step within the frame.
    theta, q, beta, p, r : float
        The host's theta_rad, q_rad_s, beta_rad, p_rad_s, r_rad_s now.
    P, S, OFF, ZL : ndarray
        As :func:`frame_kernel`'s.

    Returns
    -------
    (elevator_rad, aileron_rad, rudder_rad)
        The servo commands, absolute, rad.
    """
    n_in = int(P[R_NIN])
    th0 = OFF[O_TH]
    de_cmd = S[RS_DE]
    if S[RS_ENGAGED] != 0.0:
        QP, QS = P[OFF[O_QP]:OFF[O_SP]], S[OFF[O_QS]:OFF[O_SS]]
        de_cmd = kf.pitch_command(S[th0 + j] - (theta - S[RS_REF]), S[th0 + n_in + j] - q,
                                  S[th0 + 2 * n_in + j], QP, QS)
        S[RS_DE] = de_cmd
    LP, LS = P[OFF[O_LP]:OFF[O_QP]], S[OFF[O_LS]:OFF[O_QS]]
    sig_lat = S[RS_SIG_LAT:RS_SIG_LAT + N_SIG_LAT]
    ail_cmd, rud_cmd = kv.lat_inner(j, beta, p, r, LP, LS, ZL, sig_lat)
    return de_cmd, ail_cmd, rud_cmd


def supported(st: Any, lateral_slot: Any) -> bool:
    """Whether the compiled loop flies this setup (else the reference loop does)."""
    from vsim.task.pilot import Pilot
    from vsim.task.slot import IlsPilot
    from vsim.vss.feedback import ResponseFeedback
    from vsim.vss.following import PitchFollowingLaw

    return (type(st.pilot) is IlsPilot and type(st.pilot.pilot) is Pilot
            and type(lateral_slot) is ResponseFeedback and type(st.law) is PitchFollowingLaw
            and st.feel.compliant is None)


def pack(st: Setup, scenario: Scenario, computer: AnalogComputer, safety: SafetyPilot,
         n_frames: int, n_cols: int) -> dict[str, Any]:
    """The arrays :func:`frame_kernel` and :func:`inner_kernel` run on, from the setup.

    The reference objects are read, not changed, and the compiled loop leaves them as
    they are where the reference loop would advance them; so a setup's pilot and laws
    fly the compiled loop once (a second run of them is refused: prepare() anew).

    Parameters
    ----------
    st : vsim.sim.frame.Setup
        A setup :func:`supported` accepts.
    scenario : vsim.sim.scenario.Scenario
        Its scenario (the engage time, the direct gearing).
    computer, safety : AnalogComputer, SafetyPilot
        The run's own, freshly built.
    n_frames : int
        Frames the run may fly.
    n_cols : int
        The reference loop's logged columns (the log's width).

    Raises
    ------
    VsimError
        The setup's pilot and laws have flown the compiled loop already.
    """
    from vsim.core.errors import VsimError
    from vsim.sim.frame import N_FINITE, RAW
    from vsim.task.spec import TASK_SIGNALS
    from vsim.vss.feedback import SIGNAL_NAMES

    # the row layout is frame_kernel's own: it must be the reference's (a bug if not)
    parts = (len(RAW), len(SIGNAL_NAMES), len(TASK_SIGNALS), len(st.pilot.pilot.signals))
    if parts != (N_LOOP_VALUES, N_SIG_LAT, N_SIG_TASK, N_SIG_PILOT):
        raise RuntimeError(f"vsim.sim.kernels.loop: the reference logs {parts} loop values and "
                           "lateral, task and pilot signals; frame_kernel's row has not followed")

    if any(getattr(obj, "_flown_by_kernels", False) for obj in (st.pilot, st.lateral, st.law)):
        raise VsimError("run: this setup's pilot and laws have flown the compiled loop, which "
                        "leaves them at their start; prepare() a new setup, or fly both runs "
                        "with engine='python'")
    if not compiled_here():
        logging.getLogger("vsim").info(
            "compiling the emulation loop for this machine, once (about 10 s)")
    n_in = int(st.frame_steps)
    feel, trim = st.feel, st.trim
    F, ny = computer.frame_product(n_in)
    nx = computer.x.shape[0]
    R = np.zeros(R_SIZE)
    R[R_NIN] = n_in
    R[R_DIRECT] = scenario.long.direct_deg_per_in * DEG2RAD
    R[R_ENGAGE_S] = scenario.long.engage_s - 1e-9
    R[R_ELEV_TRIM] = trim.elevator_rad
    R[R_THR_TRIM] = trim.throttle
    R[R_RAD_PER_IN] = feel.rad_per_in
    R[R_LB_PER_IN] = feel.lb_per_in
    R[R_LO_IN] = feel.fwd_limit_in
    R[R_HI_IN] = feel.aft_limit_in
    R[R_K_THETA] = st.gains.k_theta
    R[R_K_Q] = st.gains.k_q
    R[R_NFIN] = min(N_MEAS, N_FINITE)
    R[R_NX] = nx
    R[R_NY] = ny
    TP, TS = kt.pack_task(st.pilot)
    PP, PS, ZP = kp.pack_pilot(st.pilot.pilot, n_frames)
    LP, LS, ZL = kv.pack_lateral(st.lateral, n_frames * n_in, n_in)
    QP, QS = st.law.packed()
    SP, SS = safety.packed()
    RS = np.zeros(RS_SIZE + 3 * n_in + nx + 2)
    RS[RS_CMD:RS_CMD + CMD_SIZE] = np.nan
    RS[_xu_start(n_in):_xu_start(n_in) + nx] = computer.x
    parts_p = [R, TP, PP, LP, QP, SP]
    parts_s = [RS, TS, PS, LS, QS, SS, np.zeros(1)]  # the last: the safety trip's branch
    op = np.cumsum([0] + [len(a) for a in parts_p])
    os_ = np.cumsum([0] + [len(a) for a in parts_s])
    OFF = np.zeros(14, dtype=np.int64)
    OFF[O_TP], OFF[O_PP], OFF[O_LP], OFF[O_QP], OFF[O_SP], OFF[O_SEND] = op[1:]
    OFF[O_TS], OFF[O_PS], OFF[O_LS], OFF[O_QS], OFF[O_SS], OFF[O_TRIP] = os_[1:7]
    OFF[O_TH] = RS_SIZE
    OFF[O_XU] = _xu_start(n_in)
    return {
        "P": np.concatenate(parts_p), "S": np.concatenate(parts_s), "OFF": OFF,
        "ZP": ZP, "ZL": ZL, "F": F,
        "log": np.zeros((n_frames, n_cols)),
        "ev_code": np.zeros(kt.EV_MAX, dtype=np.int64), "ev_val": np.zeros((kt.EV_MAX, 3)),
    }


def _xu_start(n_in: int) -> int:
    """Where the analog computer's [state; input] starts in the runner's state."""
    return RS_SIZE + 3 * n_in


def fly(st: Setup, arrays: dict[str, Any], n_frames: int, dt_frame: float,
        event: Callable[[float, str, str], None], t_log: list[float], clock: list[float],
        meta_long: str, floor_ft: float = -math.inf) -> None:
    """Fly the frames; rows are logged in ``arrays["log"]``, their times in ``t_log``.

    Parameters
    ----------
    st : vsim.sim.frame.Setup
        The setup :func:`pack` packed (its host is flown).
    arrays : dict
        :func:`pack`'s.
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
    floor_ft : float
        ``h_agl_ft`` at which the host is on the ground
        (:data:`vsim.sim.frame.GROUND_FLOOR_FT`): the run stops there.

    An exception from the host leaves ``t_log`` as long as the rows that are complete.
    """
    for obj in (st.pilot, st.lateral, st.law):
        obj._flown_by_kernels = True  # noqa: SLF001 - see pack()
    from vsim.core.errors import VsimError
    from vsim.sim.frame import ground_contact, model_state_fault

    host = st.host
    n_in = int(st.frame_steps)
    throttle_cell = [float(st.trim.throttle)]  # a host without inner_io() commands it too
    read_inner, command_surfaces, host_step = _host_io(host, throttle_cell)
    host_read, host_command = host.read, host.command
    P, S, OFF, ZP, ZL = (arrays[k] for k in ("P", "S", "OFF", "ZP", "ZL"))
    F, log, ev_code, ev_val = arrays["F"], arrays["log"], arrays["ev_code"], arrays["ev_val"]
    inner = inner_kernel
    steps = range(1, n_in)
    x_model = S[OFF[O_XU]:OFF[O_XU] + int(P[R_NX])]  # a view: the computer's state now
    i_theta_m = N_MEAS  # the model's theta perturbation in the row, then its engage value
    i_theta0 = N_MEAS + int(P[R_NY]) + 16
    for k in range(n_frames):
        t_s = k * dt_frame
        clock[0] = t_s
        m = host_read()
        if k == 0 and len(m) != N_MEAS:  # the kernels index it unchecked
            raise VsimError(f"the host reads {len(m)} measurements; the compiled loop needs "
                            f"the {N_MEAS} of vsim.core.flight.MEASUREMENTS")
        x_max = float(np.max(np.abs(x_model)))  # before the frame moves it on
        n_ev, flags, de, ail, rud, thr = frame_kernel(k, t_s, m, P, S, OFF, ZP, ZL, F, log,
                                                      ev_code, ev_val)
        if n_ev < 0:
            raise VsimError(f"host state not finite at t = {t_s:.3f} s")
        if m[I_HAGL] <= floor_ft:  # as the reference: before the task sees the frame
            crash = ground_contact(t_s, float(m[I_HAGL]), floor_ft)
            event(t_s, "ground_contact", crash)
            raise VsimError(crash)
        if flags & F_ENGAGE:  # the engage reset the computer before its frame
            x_max = 0.0
        fault = model_state_fault(t_s, x_max, log[k, i_theta_m] + log[k, i_theta0])
        if fault:  # as the reference: the frame's events up to the computer's, no row
            _events(t_s, n_ev, flags & ~F_TRIP, arrays, event, meta_long)
            raise VsimError(fault)
        if n_ev or flags & (F_ENGAGE | F_DISENGAGE_TASK | F_TRIP):
            _events(t_s, n_ev, flags, arrays, event, meta_long)
        t_log.append(t_s)
        if flags & F_DONE or k == n_frames - 1:
            break
        throttle_cell[0] = thr
        host_command(de, ail, rud, thr)
        host_step()
        for j in steps:
            theta, q, beta, p, r = read_inner()
            de, ail, rud = inner(j, theta, q, beta, p, r, P, S, OFF, ZL)
            command_surfaces(de, ail, rud)
            host_step()


def _host_io(host: Any, throttle_cell: list[float]) -> tuple[Any, Any, Any]:
    """The host's inner-loop reads, servo writes and step, as the reference loop takes them."""
    from vsim.sim.frame import inner_io

    return inner_io(host, throttle_cell)


def _events(t_s: float, n_ev: int, flags: int, arrays: dict[str, Any], event: Any,
            meta_long: str) -> None:
    """The frame's events, as the reference loop emits them and in its order."""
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
        SP, SS = P[OFF[O_SP]:OFF[O_SEND]], S[OFF[O_SS]:OFF[O_TRIP]]
        event(t_s, "disengage", f"safety pilot: {ks.safety_message(code, *args, SP, SS)}")
