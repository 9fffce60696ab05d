"""The pilot model's step law, written once: :func:`pilot_step` over flat float64 arrays.

:class:`vsim.task.pilot.Pilot` builds the arrays and calls :func:`pilot_step` from
Python; the compiled loop (``vsim.sim.kernels.loop``) calls the same function on a copy
(:func:`pack_pilot`). The law is McRuer's multiloop pilot as the module docstring of
:mod:`vsim.task.pilot` describes it: per attitude channel
``K (T_L s + 1) e^{-tau s} / (T_N s + 1)`` (lead, a pure delay of whole steps, a
first-order neuromuscular lag) plus a trim integrator; the vertical-speed, bank,
sideslip and airspeed loops outside them; a band-limited, seeded remnant on the
stick and wheel. ``NUMBA_DISABLE_JIT=1`` runs it as plain Python.

Arrays
------
``P`` (parameters, never written), one float64 per ``P_*`` slot:

- ``P_DT`` step, s; ``P_DEG2RAD``, ``P_RAD2DEG`` unit factors.
- ``P_HDOT_STEP`` vertical-speed command rate limit per step, ft/s
  (``hdot_cmd_rate_fps2 * dt``); ``P_K_HDOT`` rad/(ft/s); ``P_THETA_INT_MIN/MAX``,
  ``P_DTHETA_MIN/MAX`` rad.
- ``P_*_A``: the step factors ``a = 1 - exp(-dt/T)`` of the first-order lags
  (``hdot_seen``, ``vt_seen``, ``theta_tgt``, ``phi_tgt``, ``drift``, ``phi_smooth``,
  ``pedal_lag``, ``throttle_lag``).
- Channels (``PITCH`` stick in, ``ROLL`` wheel deg): ``_GAIN``, ``_LEAD`` s, ``_LIM``,
  ``_TRIM_GAIN``, ``_DT`` s, ``_TRIM_TAU`` s, ``_LAG_A``, and the delay ring buffer's
  offset in ``S`` (``_DL_OFF``) and length in steps (``_DL_N``, 0: no delay).
- Remnant: ``P_NOISE_A``, ``P_NOISE_SCALE``; ``P_REM_FORCE`` lb, ``P_BIODYN`` lb/g,
  ``P_STICK_LB_PER_IN``, ``P_REM_STICK`` in, ``P_STICK_LO/HI`` in (the stops),
  ``P_REM_WHEEL`` lb, ``P_WHEEL_FORCE_PER_DEG`` lb/deg, ``P_WHEEL_MAX`` deg.
- Bank: ``P_K_TRACK``, ``P_BANK_LIM`` rad, ``P_BANK_STEP`` rad per step.
- Pedal: ``P_K_BETA`` in/rad, ``P_PEDAL_PER_WHEEL`` in/deg, ``P_PEDAL_MAX`` in, and its
  delay's ``P_PEDAL_DL_OFF``/``P_PEDAL_DL_N``.
- Throttle: ``P_V_INT_LIM`` ft (``throttle_authority / max(ki_v, 1e-9)``), ``P_BAND``
  ft/s (the deadband), ``P_K_V``, ``P_KI_V``, ``P_PFP_G`` (``power_for_path * G``),
  ``P_THR_PER_FPS2``, ``P_THR_AUTH``, ``P_THR_TRIM``, ``P_THR_STEP`` per step.

``S`` (state, changed in place by :func:`pilot_step`):

- ``S_CALLS`` the row of ``Z`` the next step uses.
- ``S_*_Y`` the lags' outputs (as ``P_*_A``), ``S_PITCH_LAG_Y``, ``S_ROLL_LAG_Y``,
  ``S_PITCH_TRIM``, ``S_ROLL_TRIM`` the channels' lag outputs and trims.
- ``S_HDOT_TRIM`` ft/s, ``S_THETA_INT`` rad, ``S_V_INT`` ft, ``S_THROTTLE_CMD``,
  ``S_NOISE0..2`` the remnant filters' states.
- Last step's values: ``S_HAS_<NAME>`` 1.0 once there is one, ``S_PREV_<NAME>`` the
  value (``HDOT_CMD``, ``THETA_REF``, ``PHI_CMD``, ``THETA_TGT``, ``PHI_TGT``).
- ``S_PITCH_DL_HEAD``, ``S_ROLL_DL_HEAD``, ``S_PEDAL_DL_HEAD``: the index (within its ring)
  of the oldest sample of each delay, the one the next step returns.
- From ``S_BUF`` on: the three rings (pitch, roll, pedal), at the ``*_DL_OFF`` of ``P``.

``Z`` (rows, 3 columns): row k holds the three standard normals step k takes (stick
force, stick position, wheel force), drawn ``standard_normal((REMNANT_BLOCK, 3))`` a
block at a time from the pilot's generator.

Inputs: ``meas`` in ``vsim.core.flight.MEASUREMENTS`` order, ``cmd`` a
:class:`~vsim.task.pilot.Command` as float64[CMD_SIZE] (``CMD_*``, NaN for None; a
command field that is NaN itself reads as None). Outputs: ``inc`` float64[INC_SIZE]
(the first five fields of :class:`~vsim.core.inceptors.Inceptors`, ``INC_*``), ``sig``
float64[SIG_SIZE] (``Pilot.signals`` in :data:`SIGNAL_KEYS` order).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vsim.core.compiled import jit, upcoming_draws
from vsim.core.flight import INDEX
from vsim.core.inceptors import WHEEL_FULL_LB, WHEEL_MAX_DEG
from vsim.core.units import DEG2RAD
from vsim.task.command import (
    CMD_HDOT,
    CMD_PATH_GAIN,
    CMD_PHI,
    CMD_PITCH_BIAS,
    CMD_SIZE,
    CMD_THROTTLE,
    CMD_TRACK,
    CMD_VT,
    CMD_WHEEL,
)

#: remnant rows drawn from the generator per refill: the same sequence as one
#: ``standard_normal(3)`` per step (the generator fills row by row), far cheaper
REMNANT_BLOCK = 4096

# the pilot's fixed limits on his own attitude targets, rad
THETA_INT_MIN, THETA_INT_MAX = -5 * DEG2RAD, 5 * DEG2RAD
DTHETA_MIN, DTHETA_MAX = -6 * DEG2RAD, 8 * DEG2RAD
#: wheel force per degree at the wheel's full throw, lb/deg (the remnant is a force)
WHEEL_FORCE_PER_DEG = WHEEL_FULL_LB / WHEEL_MAX_DEG

# --- the measurements the pilot reads (compile-time constants: vsim.core.compiled's
# cache folder hashes vsim/core/flight.py, so a reordering there re-compiles)
M_THETA = INDEX["theta_rad"]
M_Q = INDEX["q_rad_s"]
M_BETA = INDEX["beta_rad"]
M_P = INDEX["p_rad_s"]
M_PHI = INDEX["phi_rad"]
M_PSI = INDEX["psi_rad"]
M_VT = INDEX["vt_fps"]
M_HDOT = INDEX["h_dot_fps"]
M_NZ = INDEX["n_z_g"]

# --- outputs
INC_STICK = 0  # stick_in
INC_WHEEL = 1  # wheel_deg
INC_PEDAL = 2  # pedal_in
INC_THROTTLE = 3  # throttle, 0..1
INC_STICK_LB = 4  # stick_lb
INC_SIZE = 5
SIG_THETA_CMD = 0  # theta_cmd_deg
SIG_PHI_CMD = 1  # phi_cmd_deg
SIG_HDOT_CMD = 2  # h_dot_cmd_fps
SIG_TRACK_CMD = 3  # track_cmd_deg
SIG_REMNANT = 4  # remnant_lb
SIG_SIZE = 5
SIGNAL_KEYS = ("theta_cmd_deg", "phi_cmd_deg", "h_dot_cmd_fps", "track_cmd_deg", "remnant_lb")

# --- P: parameters
P_DT = 0
P_DEG2RAD = 1
P_RAD2DEG = 2
P_HDOT_STEP = 3
P_K_HDOT = 4
P_THETA_INT_MIN = 5
P_THETA_INT_MAX = 6
P_DTHETA_MIN = 7
P_DTHETA_MAX = 8
P_HDOT_SEEN_A = 9
P_VT_SEEN_A = 10
P_THETA_TGT_A = 11
P_PHI_TGT_A = 12
P_DRIFT_A = 13
P_PHI_SMOOTH_A = 14
P_PEDAL_LAG_A = 15
P_THROTTLE_LAG_A = 16
P_PITCH_GAIN = 17  # the pitch channel's 9 slots, in CH_* order
P_ROLL_GAIN = 26  # the roll channel's 9 slots, in CH_* order
P_NOISE_A = 35
P_NOISE_SCALE = 36
P_REM_FORCE = 37
P_BIODYN = 38
P_STICK_LB_PER_IN = 39
P_REM_STICK = 40
P_STICK_LO = 41
P_STICK_HI = 42
P_REM_WHEEL = 43
P_WHEEL_FORCE_PER_DEG = 44
P_WHEEL_MAX = 45
P_K_TRACK = 46
P_BANK_LIM = 47
P_BANK_STEP = 48
P_K_BETA = 49
P_PEDAL_PER_WHEEL = 50
P_PEDAL_MAX = 51
P_PEDAL_DL_OFF = 52
P_PEDAL_DL_N = 53
P_V_INT_LIM = 54
P_BAND = 55
P_K_V = 56
P_KI_V = 57
P_PFP_G = 58
P_THR_PER_FPS2 = 59
P_THR_AUTH = 60
P_THR_TRIM = 61
P_THR_STEP = 62
P_SIZE = 63
# a channel's slots, from its P_*_GAIN: gain, lead s, limit, trim gain, step s,
# trim time constant s, lag factor, delay ring offset in S, delay length in steps
CH_GAIN, CH_LEAD, CH_LIM, CH_TRIM_GAIN, CH_DT, CH_TRIM_TAU, CH_LAG_A, CH_DL_OFF, CH_DL_N = (
    range(9))
P_PITCH_DL_OFF = P_PITCH_GAIN + CH_DL_OFF
P_PITCH_DL_N = P_PITCH_GAIN + CH_DL_N
P_ROLL_DL_OFF = P_ROLL_GAIN + CH_DL_OFF
P_ROLL_DL_N = P_ROLL_GAIN + CH_DL_N

# --- S: state
S_CALLS = 0
S_HDOT_SEEN_Y = 1
S_VT_SEEN_Y = 2
S_THETA_TGT_Y = 3
S_PHI_TGT_Y = 4
S_DRIFT_Y = 5
S_PHI_SMOOTH_Y = 6
S_PEDAL_LAG_Y = 7
S_THROTTLE_LAG_Y = 8
S_HDOT_TRIM = 9
S_THETA_INT = 10
S_V_INT = 11
S_THROTTLE_CMD = 12
S_NOISE0 = 13
S_NOISE1 = 14
S_NOISE2 = 15
S_PITCH_TRIM = 16
S_PITCH_LAG_Y = 17
S_ROLL_TRIM = 18
S_ROLL_LAG_Y = 19
S_HAS_HDOT_CMD = 20
S_PREV_HDOT_CMD = 21
S_HAS_THETA_REF = 22
S_PREV_THETA_REF = 23
S_HAS_PHI_CMD = 24
S_PREV_PHI_CMD = 25
S_HAS_THETA_TGT = 26
S_PREV_THETA_TGT = 27
S_HAS_PHI_TGT = 28
S_PREV_PHI_TGT = 29
S_PITCH_DL_HEAD = 30
S_ROLL_DL_HEAD = 31
S_PEDAL_DL_HEAD = 32
S_BUF = 33


def lag_factor(tau_s: float, dt_s: float) -> float:
    """The step factor ``a`` of a first-order lag of ``tau_s`` s, exact for a held input.

    ``y += a (x - y)`` each step of ``dt_s`` s; ``tau_s <= 0`` passes the input through.
    """
    return 1.0 - math.exp(-dt_s / tau_s) if tau_s > 0 else 1.0


def command_array(cmd: Any, out: np.ndarray | None = None) -> np.ndarray:
    """A :class:`~vsim.task.pilot.Command` as float64[CMD_SIZE] (None -> NaN)."""
    a = np.empty(CMD_SIZE) if out is None else out
    nan = math.nan
    a[CMD_HDOT] = cmd.h_dot_cmd_fps
    a[CMD_VT] = cmd.vt_cmd_fps
    a[CMD_TRACK] = nan if cmd.track_cmd_deg is None else cmd.track_cmd_deg
    a[CMD_PHI] = nan if cmd.phi_cmd_deg is None else cmd.phi_cmd_deg
    a[CMD_WHEEL] = nan if cmd.wheel_deg is None else cmd.wheel_deg
    a[CMD_THROTTLE] = nan if cmd.throttle is None else cmd.throttle
    a[CMD_PITCH_BIAS] = cmd.pitch_bias_deg
    a[CMD_PATH_GAIN] = cmd.path_gain_scale
    return a


def pack_pilot(pilot: Any, n_calls: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Copies of a pilot's parameters and state, and its next remnant draws, for a run.

    Parameters
    ----------
    pilot : vsim.task.pilot.Pilot
        In any state; not modified (its generator neither).
    n_calls : int
        Steps the caller will take: ``Z`` gets at least this many rows.

    Returns
    -------
    P, S : np.ndarray
        float64[P_SIZE] and float64[S_BUF + ring lengths]; ``S[S_CALLS]`` is 0.
    Z : np.ndarray
        float64[n, 3], n >= n_calls: row k is what the k-th step from here draws.
    """
    S = pilot.S.copy()
    S[S_CALLS] = 0.0
    Z = upcoming_draws(pilot.rng, pilot.remnant_rows, int(pilot.S[S_CALLS]), REMNANT_BLOCK,
                       n_calls)
    return pilot.P.copy(), S, Z


@jit
def _wrap_deg(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


@jit
def _lag(P: np.ndarray, S: np.ndarray, a_slot: int, y_slot: int, x: float) -> float:
    """First-order lag step: ``y += a (x - y)``; the new output."""
    y = S[y_slot]
    y += P[a_slot] * (x - y)
    S[y_slot] = y
    return y


@jit
def _rate(S: np.ndarray, has_slot: int, prev_slot: int, value: float, dt: float) -> float:
    """Backward difference of ``value`` over the step, 1/s (0 on its first step)."""
    rate = (value - S[prev_slot]) / dt if S[has_slot] != 0.0 else 0.0
    S[has_slot] = 1.0
    S[prev_slot] = value
    return rate


@jit
def _delay(S: np.ndarray, x: float, off: int, n: int, head_slot: int) -> float:
    """Pure delay of ``n`` steps: x in, the sample n steps old out (x itself when n = 0)."""
    if n == 0:
        return x
    h = int(S[head_slot])
    i = off + h
    y = S[i]
    S[i] = x  # the newest now sits where the oldest was: the ring's last
    h += 1
    S[head_slot] = 0.0 if h == n else float(h)
    return y


@jit
def _channel(P: np.ndarray, S: np.ndarray, err: float, err_rate: float, base_p: int,
             trim_slot: int, lag_slot: int, head_slot: int) -> float:
    """One attitude loop ``K (T_L s + 1) e^{-tau s} / (T_N s + 1)`` plus its trim.

    ``err`` (rad) and ``err_rate`` (rad/s) in; the inceptor (stick in or wheel deg),
    inside the channel's limit, out. The channel's P slots start at ``base_p``.
    """
    gain = P[base_p + CH_GAIN]
    lim = P[base_p + CH_LIM]
    central = gain * (err + P[base_p + CH_LEAD] * err_rate)
    # the trim integrator moves the inceptor's zero toward where it is held
    trim = (S[trim_slot] + P[base_p + CH_TRIM_GAIN] * central * P[base_p + CH_DT]
            / P[base_p + CH_TRIM_TAU])
    trim = min(max(trim, -lim), lim)
    S[trim_slot] = trim
    x = _delay(S, central + trim, int(P[base_p + CH_DL_OFF]), int(P[base_p + CH_DL_N]),
               head_slot)
    y = _lag(P, S, base_p + CH_LAG_A, lag_slot, x)
    return min(max(y, -lim), lim)


@jit
def _pitch(meas: np.ndarray, cmd: np.ndarray, P: np.ndarray, S: np.ndarray
           ) -> tuple[float, float, float]:
    """Vertical speed -> pitch attitude -> stick, before the remnant.

    Returns
    -------
    stick_in, hdot_cmd_fps, theta_cmd_rad
        The channel's stick, the rate-limited vertical speed he aims at and his
        attitude target.
    """
    dt = P[P_DT]
    theta = meas[M_THETA]
    h_dot = meas[M_HDOT]
    if math.isnan(S[S_HDOT_SEEN_Y]):  # the first step: what he sees is where he starts
        S[S_HDOT_SEEN_Y] = h_dot
        S[S_VT_SEEN_Y] = meas[M_VT]
        S[S_THETA_TGT_Y] = theta
        S[S_HDOT_TRIM] = h_dot
    # the rate limit starts from the vertical speed he has: starting it from the
    # task's command stepped the attitude target at engage (a 30 lb push at 0.4 s
    # on the standard pass, 4 ft/s off the trim's descent)
    hdot_prev = S[S_PREV_HDOT_CMD] if S[S_HAS_HDOT_CMD] != 0.0 else S[S_HDOT_TRIM]
    step = P[P_HDOT_STEP]
    hdot_cmd = min(max(cmd[CMD_HDOT], hdot_prev - step), hdot_prev + step)
    S[S_HAS_HDOT_CMD] = 1.0
    S[S_PREV_HDOT_CMD] = hdot_cmd
    hdot_err = hdot_cmd - _lag(P, S, P_HDOT_SEEN_A, S_HDOT_SEEN_Y, h_dot)
    # a slow integral: the pilot finding the attitude that holds the path
    k_hdot = P[P_K_HDOT] * cmd[CMD_PATH_GAIN]
    ti = S[S_THETA_INT] + hdot_err * k_hdot * dt / 10.0
    ti = min(max(ti, P[P_THETA_INT_MIN]), P[P_THETA_INT_MAX])
    S[S_THETA_INT] = ti
    dtheta_cmd = k_hdot * hdot_err + ti + cmd[CMD_PITCH_BIAS] * P[P_DEG2RAD]
    dtheta_cmd = min(max(dtheta_cmd, P[P_DTHETA_MIN]), P[P_DTHETA_MAX])
    if S[S_HAS_THETA_REF] == 0.0:
        S[S_HAS_THETA_REF] = 1.0
        S[S_PREV_THETA_REF] = theta
    theta_ref = S[S_PREV_THETA_REF]
    theta_err = theta_ref + dtheta_cmd - theta
    # lead on the error he sees: the attitude rate, and the rate of his own
    # (smoothed) attitude target
    tgt = _lag(P, S, P_THETA_TGT_A, S_THETA_TGT_Y, theta_ref + dtheta_cmd)
    rate = _rate(S, S_HAS_THETA_TGT, S_PREV_THETA_TGT, tgt, dt)
    stick = _channel(P, S, theta_err, rate - meas[M_Q], P_PITCH_GAIN, S_PITCH_TRIM,
                     S_PITCH_LAG_Y, S_PITCH_DL_HEAD)
    return stick, hdot_cmd, theta_ref + dtheta_cmd


@jit
def _remnant(P: np.ndarray, S: np.ndarray, Z: np.ndarray) -> tuple[float, float, float]:
    """This step's three remnants, unit rms: row ``S[S_CALLS]`` of ``Z``, first-order filtered.

    ``n += a (z - n)`` has variance ``a / (2 - a)`` for unit white ``z``: the scale
    ``sqrt((2 - a) / a)`` makes it unit rms, band-limited to ``remnant_band_rad_s``.
    """
    k = int(S[S_CALLS])
    if k >= Z.shape[0]:
        raise IndexError("pilot_step: out of remnant draws (pack_pilot's n_calls)")
    S[S_CALLS] = k + 1.0
    a = P[P_NOISE_A]
    c = P[P_NOISE_SCALE]
    n0 = S[S_NOISE0] + a * (Z[k, 0] - S[S_NOISE0])
    n1 = S[S_NOISE1] + a * (Z[k, 1] - S[S_NOISE1])
    n2 = S[S_NOISE2] + a * (Z[k, 2] - S[S_NOISE2])
    S[S_NOISE0] = n0
    S[S_NOISE1] = n1
    S[S_NOISE2] = n2
    return n0 * c, n1 * c, n2 * c


@jit
def _track(meas: np.ndarray, track_deg: float, P: np.ndarray, S: np.ndarray) -> float:
    """The ground track he flies by, deg: heading plus the drift he has seen.

    Heading is smooth (the gyro); the drift (track minus heading) is averaged over
    tens of seconds, so the track loop's fast feedback is not the gusty ground track.
    """
    psi_deg = meas[M_PSI] * P[P_RAD2DEG]
    if math.isfinite(psi_deg) and math.isfinite(track_deg):
        d = _wrap_deg(track_deg - psi_deg)
        if math.isnan(S[S_DRIFT_Y]):  # the drift he first sees, not zero
            S[S_DRIFT_Y] = d
        return psi_deg + _lag(P, S, P_DRIFT_A, S_DRIFT_Y, d)
    if math.isfinite(psi_deg):  # no ground track yet (the task's first frame)
        return psi_deg
    return track_deg


@jit
def _bank_command(meas: np.ndarray, track_deg: float, cmd: np.ndarray, P: np.ndarray,
                  S: np.ndarray) -> float:
    """The bank he aims at, rad: the task's bank, or from the track error, limited."""
    phi_cmd_deg = cmd[CMD_PHI]
    track_cmd_deg = cmd[CMD_TRACK]
    has_phi_cmd = not math.isnan(phi_cmd_deg)
    if has_phi_cmd:
        phi_cmd = phi_cmd_deg * P[P_DEG2RAD]
    elif not math.isnan(track_cmd_deg):
        err = _wrap_deg(track_cmd_deg - _track(meas, track_deg, P, S)) * P[P_DEG2RAD]
        phi_cmd = P[P_K_TRACK] * err
    else:
        phi_cmd = 0.0
    lim = P[P_BANK_LIM]
    phi_cmd = min(max(phi_cmd, -lim), lim)
    if not has_phi_cmd:
        # he sets a bank and holds it, and rolls onto it gently
        phi_prev = S[S_PREV_PHI_CMD] if S[S_HAS_PHI_CMD] != 0.0 else meas[M_PHI]
        step = P[P_BANK_STEP]
        smooth = _lag(P, S, P_PHI_SMOOTH_A, S_PHI_SMOOTH_Y, phi_cmd)
        phi_cmd = min(max(smooth, phi_prev - step), phi_prev + step)
    else:
        S[S_PHI_SMOOTH_Y] = phi_cmd  # a deliberate bank: no smoothing after it
    S[S_HAS_PHI_CMD] = 1.0
    S[S_PREV_PHI_CMD] = phi_cmd
    return phi_cmd


@jit
def _throttle(meas: np.ndarray, cmd: np.ndarray, hdot_cmd: float, P: np.ndarray,
              S: np.ndarray) -> float:
    """The lever, 0..1: the airspeed loop with power for the path, or the task's lever."""
    if math.isnan(cmd[CMD_THROTTLE]):
        vt = meas[M_VT]
        v_err = cmd[CMD_VT] - _lag(P, S, P_VT_SEEN_A, S_VT_SEEN_Y, vt)
        # integral on the mean error; proportional only outside the deadband
        lim = P[P_V_INT_LIM]
        v_int = min(max(S[S_V_INT] + v_err * P[P_DT], -lim), lim)
        S[S_V_INT] = v_int
        band = P[P_BAND]
        v_prop = v_err - band if v_err > band else (v_err + band if v_err < -band else 0.0)
        # power for the path he is asking for: dT/W = d(gamma)
        dgamma = (hdot_cmd - S[S_HDOT_TRIM]) / max(vt, 50.0)
        dthr = (P[P_K_V] * v_prop + P[P_KI_V] * v_int
                + P[P_PFP_G] * dgamma * P[P_THR_PER_FPS2])
        auth = P[P_THR_AUTH]
        dthr = min(max(dthr, -auth), auth)
        step = P[P_THR_STEP]
        thr_target = min(max(P[P_THR_TRIM] + dthr, S[S_THROTTLE_CMD] - step),
                         S[S_THROTTLE_CMD] + step)
    else:
        thr_target = cmd[CMD_THROTTLE]
    thr_cmd = min(max(thr_target, 0.0), 1.0)
    S[S_THROTTLE_CMD] = thr_cmd
    return _lag(P, S, P_THROTTLE_LAG_A, S_THROTTLE_LAG_Y, thr_cmd)


@jit
def pilot_step(meas: np.ndarray, track_deg: float, cmd: np.ndarray, P: np.ndarray,
               S: np.ndarray, Z: np.ndarray, inc: np.ndarray, sig: np.ndarray) -> None:
    """One pilot step; ``S`` advanced in place, results in ``inc`` and ``sig``.

    Parameters
    ----------
    meas : float64[:]
        What the pilot perceives (the host's measurements), ``MEASUREMENTS`` order:
        theta, phi, psi, beta rad, q, p rad/s, vt, h_dot ft/s, n_z g.
    track_deg : float
        The task's ground track, deg (NaN before it has one).
    cmd : float64[CMD_SIZE]
        The task's command, ``CMD_*`` layout, NaN for None.
    P, S, Z : np.ndarray
        Parameters, state and remnant draws (module docstring); row ``S[S_CALLS]``
        of ``Z`` is used.
    inc : float64[INC_SIZE]
        Out: stick in, wheel deg, pedal in, throttle 0..1, stick lb.
    sig : float64[SIG_SIZE]
        Out: theta_cmd_deg, phi_cmd_deg, h_dot_cmd_fps, track_cmd_deg, remnant_lb.
    """
    stick, hdot_cmd, theta_cmd = _pitch(meas, cmd, P, S)
    # remnant and biodynamic force through the spring; position remnant
    rem0, rem1, rem2 = _remnant(P, S, Z)
    force_dist_lb = P[P_REM_FORCE] * rem0 + P[P_BIODYN] * meas[M_NZ]
    stick += force_dist_lb / P[P_STICK_LB_PER_IN] + P[P_REM_STICK] * rem1
    stick = min(max(stick, P[P_STICK_LO]), P[P_STICK_HI])

    # roll: track -> bank -> wheel
    phi_cmd = _bank_command(meas, track_deg, cmd, P, S)
    tgt = _lag(P, S, P_PHI_TGT_A, S_PHI_TGT_Y, phi_cmd)
    rate = _rate(S, S_HAS_PHI_TGT, S_PREV_PHI_TGT, tgt, P[P_DT])
    wheel = _channel(P, S, phi_cmd - meas[M_PHI], rate - meas[M_P], P_ROLL_GAIN, S_ROLL_TRIM,
                     S_ROLL_LAG_Y, S_ROLL_DL_HEAD)
    if not math.isnan(cmd[CMD_WHEEL]):  # an open-loop wheel: wing-down, pick-up
        wheel = cmd[CMD_WHEEL]
        S[S_ROLL_TRIM] = 0.0
    wheel += P[P_REM_WHEEL] * rem2 / P[P_WHEEL_FORCE_PER_DEG]
    wmax = P[P_WHEEL_MAX]
    wheel = min(max(wheel, -wmax), wmax)

    # pedals: centre the ball (beta positive -> right pedal), lead against adverse yaw
    x = _delay(S, P[P_K_BETA] * meas[M_BETA] + P[P_PEDAL_PER_WHEEL] * wheel,
               int(P[P_PEDAL_DL_OFF]), int(P[P_PEDAL_DL_N]), S_PEDAL_DL_HEAD)
    pmax = P[P_PEDAL_MAX]
    pedal = min(max(_lag(P, S, P_PEDAL_LAG_A, S_PEDAL_LAG_Y, x), -pmax), pmax)

    throttle = _throttle(meas, cmd, hdot_cmd, P, S)

    rad2deg = P[P_RAD2DEG]
    track_cmd_deg = cmd[CMD_TRACK]
    sig[SIG_THETA_CMD] = theta_cmd * rad2deg
    sig[SIG_PHI_CMD] = phi_cmd * rad2deg
    sig[SIG_HDOT_CMD] = hdot_cmd
    sig[SIG_TRACK_CMD] = math.nan if math.isnan(track_cmd_deg) else _wrap_deg(track_cmd_deg)
    sig[SIG_REMNANT] = force_dist_lb
    inc[INC_STICK] = stick
    inc[INC_WHEEL] = wheel
    inc[INC_PEDAL] = pedal
    inc[INC_THROTTLE] = throttle
    inc[INC_STICK_LB] = stick * P[P_STICK_LB_PER_IN]
