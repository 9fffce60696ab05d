"""The VSS laws compiled: lateral response feedback, pitch following, the safety pilot.

Compiled counterparts of :class:`vsim.vss.feedback.ResponseFeedback` (``frame``/``inner``,
with :class:`vsim.vss.sensors.LateralSensors` and :class:`vsim.targets.aileron_lag.AileronLag`
inside), :meth:`vsim.vss.following.PitchFollowingLaw.command` and
:meth:`vsim.vss.safety.SafetyPilot.check`. Each kernel does the reference's arithmetic in
the reference's order, so the results are the same bits (``tests/test_kernel_vss.py``).

Lateral law (:func:`pack_lateral`, :func:`lat_frame`, :func:`lat_inner`)
-------------------------------------------------------------------------
``P`` (float64[LAT_P_SIZE]):

==================  ===========================================================
LAT_P_K + i         gain i in :data:`vsim.vss.feedback.GAIN_NAMES` order (i = 0..8)
LAT_P_DA_MAX        model aileron for full wheel, rad
LAT_P_DR_MAX        model rudder for full pedal, rad
LAT_P_DT            host step, s (the lag's step)
LAT_P_AIL_TRIM      host aileron trim, rad
LAT_P_RUD_TRIM      host rudder trim, rad
LAT_P_AIL_LIM       host aileron authority, rad
LAT_P_RUD_LIM       host rudder authority, rad
LAT_P_ALPHA + i     sensor lag step factor of beta, p, r (i = 0..2)
LAT_P_SIGMA + i     sensor noise standard deviation of beta, p, r (i = 0..2)
LAT_P_USE_LAG       1.0: the aileron lag is in the wheel path
LAT_P_LAG_N         lag sub-steps per host step (the ``n`` of ``_linear_map``)
LAT_P_LAG_H         lag sub-step, s
LAT_P_LAG_W2        omega_n^2, rad^2/s^2
LAT_P_LAG_C2        2 zeta omega_n, rad/s
LAT_P_LAG_A .. _D   the step's linear map: e' = a e + b r, r' = c e + d r
LAT_P_LAG_KA_E ..   the map's limit bounds ka_e, ka_r, kr_e, kr_r
LAT_P_LAG_ACC_LIM   acceleration limit, rad/s^2
LAT_P_LAG_RATE_LIM  rate limit, rad/s
LAT_P_N_IN          capacity of the per-step arrays in ``S`` (steps per frame)
==================  ===========================================================

``S`` (float64[LAT_S_ARR + 3 * n_in]):

==================  ===========================================================
LAT_S_Y + i         the sensors' lagged (clean) values of beta, p, r
LAT_S_PRIMED        1.0 once the first sample has initialized the lags
LAT_S_REF_SET       1.0 once the engage reference is taken
LAT_S_REF + i       engage reference of beta, p, r (rad, rad/s)
LAT_S_CALL          row of ``Z`` the next ``lat_inner`` uses
LAT_S_LAG_POS       aileron lag position, rad
LAT_S_LAG_RATE      aileron lag rate, rad/s
LAT_S_DR_M          the frame's model rudder command, rad
LAT_S_WHEEL_LB      the frame's wheel force, lb
LAT_S_PEDAL_LB      the frame's pedal force, lb
LAT_S_N_STEPS       steps in the current frame
LAT_S_ARR + 3 j     host step j of the frame: model aileron (after the lag), rad;
  + 1, + 2          then the aileron and rudder feed-forward, rad
==================  ===========================================================

``Z`` (float64[n, 3]): row k = the noise draws of the k-th ``inner`` call from pack on.

Pitch following (:func:`pack_pitch`, :func:`pitch_command`)
------------------------------------------------------------
``P``: PITCH_P_TRIM (elevator trim, rad), PITCH_P_DT (s), PITCH_P_K_THETA (rad/rad),
PITCH_P_K_Q (s), PITCH_P_K_I (1/s), PITCH_P_I_ON (1.0 if k_i is nonzero),
PITCH_P_I_LIM (integral bound, rad s). ``S``: PITCH_S_INTEGRAL (rad s),
PITCH_S_DELTA_I (integral elevator, rad).

Safety pilot (:func:`pack_safety`, :func:`safety_check`, :func:`safety_message`)
---------------------------------------------------------------------------------
``P``: SAFE_P_THETA_MIN, SAFE_P_THETA_MAX, SAFE_P_PHI_MAX, SAFE_P_THETA_ERR_MAX,
SAFE_P_SERVO_ERR (deg), SAFE_P_VT_MIN, SAFE_P_VT_MAX (ft/s), SAFE_P_SERVO_SAT_S,
SAFE_P_DT (s). ``S``: SAFE_S_SATURATED_S (s). Trip codes: :data:`SAFE_NONE` and
SAFE_SERVO, SAFE_PITCH, SAFE_BANK, SAFE_AIRSPEED, SAFE_FOLLOWING, the reference's
return branches in its order.
"""

from __future__ import annotations

import copy

import numpy as np

from vsim.core.inceptors import PEDAL_LB_PER_IN, PEDAL_MAX_IN, WHEEL_FULL_LB, WHEEL_MAX_DEG
from vsim.core.units import RAD2DEG
from vsim.sim.kernels import jit, upcoming_draws
from vsim.vss.feedback import GAIN_NAMES, SIGNAL_NAMES, ResponseFeedback
from vsim.vss.following import PitchFollowingLaw
from vsim.vss.safety import SafetyPilot

# --- lateral law: P ---------------------------------------------------------------------
LAT_P_K = 0  # 9 gains, GAIN_NAMES order
LAT_P_DA_MAX = 9
LAT_P_DR_MAX = 10
LAT_P_DT = 11
LAT_P_AIL_TRIM = 12
LAT_P_RUD_TRIM = 13
LAT_P_AIL_LIM = 14
LAT_P_RUD_LIM = 15
LAT_P_ALPHA = 16  # 3
LAT_P_SIGMA = 19  # 3
LAT_P_USE_LAG = 22
LAT_P_LAG_N = 23
LAT_P_LAG_H = 24
LAT_P_LAG_W2 = 25
LAT_P_LAG_C2 = 26
LAT_P_LAG_A = 27
LAT_P_LAG_B = 28
LAT_P_LAG_C = 29
LAT_P_LAG_D = 30
LAT_P_LAG_KA_E = 31
LAT_P_LAG_KA_R = 32
LAT_P_LAG_KR_E = 33
LAT_P_LAG_KR_R = 34
LAT_P_LAG_ACC_LIM = 35
LAT_P_LAG_RATE_LIM = 36
LAT_P_N_IN = 37
LAT_P_SIZE = 38

# --- lateral law: S ---------------------------------------------------------------------
LAT_S_Y = 0  # 3
LAT_S_PRIMED = 3
LAT_S_REF_SET = 4
LAT_S_REF = 5  # 3
LAT_S_CALL = 8
LAT_S_LAG_POS = 9
LAT_S_LAG_RATE = 10
LAT_S_DR_M = 11
LAT_S_WHEEL_LB = 12
LAT_S_PEDAL_LB = 13
LAT_S_N_STEPS = 14
LAT_S_ARR = 15  # then 3 per host step: da_m, ff_a, ff_r

#: The number of logged lateral signals (``sig`` of :func:`lat_inner`).
LAT_N_SIG = len(SIGNAL_NAMES)
assert LAT_N_SIG == 13

# --- pitch following --------------------------------------------------------------------
PITCH_P_TRIM = 0
PITCH_P_DT = 1
PITCH_P_K_THETA = 2
PITCH_P_K_Q = 3
PITCH_P_K_I = 4
PITCH_P_I_ON = 5
PITCH_P_I_LIM = 6
PITCH_P_SIZE = 7
PITCH_S_INTEGRAL = 0
PITCH_S_DELTA_I = 1
PITCH_S_SIZE = 2

# --- safety pilot -----------------------------------------------------------------------
SAFE_P_THETA_MIN = 0
SAFE_P_THETA_MAX = 1
SAFE_P_PHI_MAX = 2
SAFE_P_VT_MIN = 3
SAFE_P_VT_MAX = 4
SAFE_P_THETA_ERR_MAX = 5
SAFE_P_SERVO_ERR = 6
SAFE_P_SERVO_SAT_S = 7
SAFE_P_DT = 8
SAFE_P_SIZE = 9
SAFE_S_SATURATED_S = 0
SAFE_S_SIZE = 1

SAFE_NONE = 0  # the reference returns None
SAFE_SERVO = 1
SAFE_PITCH = 2
SAFE_BANK = 3
SAFE_AIRSPEED = 4
SAFE_FOLLOWING = 5

# the reference's module constants, as globals numba freezes at compile time
_WHEEL_MAX_DEG = float(WHEEL_MAX_DEG)
_PEDAL_MAX_IN = float(PEDAL_MAX_IN)
_WHEEL_LB_PER_DEG = WHEEL_FULL_LB / WHEEL_MAX_DEG  # wheel_force_lb's first product
_PEDAL_LB_PER_IN = float(PEDAL_LB_PER_IN)
_RAD2DEG = float(RAD2DEG)


# --- lateral law ------------------------------------------------------------------------

def pack_lateral(rf: ResponseFeedback, n_steps_total: int, n_in: int
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lateral law in its current state as kernel arrays (``rf`` is not changed).

    Parameters
    ----------
    rf : ResponseFeedback
        The law (normally as :func:`vsim.sim.runner.prepare` built it).
    n_steps_total : int
        How many :func:`lat_inner` calls the noise ``Z`` must cover.
    n_in : int
        Most host steps per frame (room in ``S`` for the frame's arrays).

    Returns
    -------
    P, S : ndarray
        Parameters and state (module docstring layout).
    Z : ndarray, shape (n_steps_total, 3)
        Sensor noise draws, row k for the k-th call.
    """
    n_in = int(n_in)
    if n_in < 1:
        raise ValueError(f"pack_lateral: n_in = {n_in}: need >= 1")
    P = np.zeros(LAT_P_SIZE)
    S = np.zeros(LAT_S_ARR + 3 * n_in)
    P[LAT_P_K:LAT_P_K + len(GAIN_NAMES)] = rf._kf
    P[LAT_P_DA_MAX] = rf.model_aileron_max_rad
    P[LAT_P_DR_MAX] = rf.model_rudder_max_rad
    P[LAT_P_DT] = rf.dt_s
    P[LAT_P_AIL_TRIM] = rf.aileron_trim_rad
    P[LAT_P_RUD_TRIM] = rf.rudder_trim_rad
    P[LAT_P_AIL_LIM] = rf.aileron_limit_rad
    P[LAT_P_RUD_LIM] = rf.rudder_limit_rad
    sen = rf._sensors
    P[LAT_P_ALPHA:LAT_P_ALPHA + 3] = sen._al
    P[LAT_P_SIGMA:LAT_P_SIGMA + 3] = sen._sl
    P[LAT_P_USE_LAG] = 1.0 if rf.use_lag else 0.0
    lag = rf._lag
    if not rf.dt_s > 0.0:  # AileronLag.step's dt <= 0 branch; LateralSensors refuses it too
        raise ValueError(f"pack_lateral: dt_s = {rf.dt_s!r}: need > 0")
    # the same tuple step() would use, computed on a copy (its _map cache is not touched)
    _, n, h, w2, c2, a, b, c, d, ka_e, ka_r, kr_e, kr_r = copy.deepcopy(lag)._linear_map(
        rf.dt_s)
    P[LAT_P_LAG_N] = n
    P[LAT_P_LAG_H:LAT_P_LAG_KR_R + 1] = (h, w2, c2, a, b, c, d, ka_e, ka_r, kr_e, kr_r)
    P[LAT_P_LAG_ACC_LIM] = lag.accel_limit
    P[LAT_P_LAG_RATE_LIM] = lag.rate_limit
    P[LAT_P_N_IN] = n_in

    S[LAT_S_Y:LAT_S_Y + 3] = sen._yl
    S[LAT_S_PRIMED] = 1.0 if sen._primed else 0.0
    if rf._ref is not None:
        S[LAT_S_REF_SET] = 1.0
        S[LAT_S_REF:LAT_S_REF + 3] = rf._ref
    S[LAT_S_LAG_POS] = lag.pos
    S[LAT_S_LAG_RATE] = lag.rate
    da_m = getattr(rf, "_da_m", None)
    if da_m is not None:  # packed after a frame(): carry that frame on
        if len(da_m) > n_in:
            raise ValueError(f"pack_lateral: the current frame has {len(da_m)} steps > n_in")
        for j, (am, fa, fr) in enumerate(zip(da_m, rf._ff_a, rf._ff_r, strict=True)):
            S[LAT_S_ARR + 3 * j:LAT_S_ARR + 3 * j + 3] = (am, fa, fr)
        S[LAT_S_N_STEPS] = len(da_m)
        S[LAT_S_DR_M] = rf._dr_m
        S[LAT_S_WHEEL_LB] = rf._wheel_lb
        S[LAT_S_PEDAL_LB] = rf._pedal_lb
    Z = upcoming_draws(sen._rng, sen._z, int(sen._z_i), int(sen._NOISE_BLOCK),
                       int(n_steps_total))
    return P, S, Z


@jit
def _lag_step(cmd: float, P: np.ndarray, S: np.ndarray) -> float:
    """:meth:`AileronLag.step` for ``dt = P[LAT_P_DT]`` (> 0, checked in pack)."""
    pos = S[LAT_S_LAG_POS]
    rate = S[LAT_S_LAG_RATE]
    e = pos - cmd
    r = rate
    ae = abs(e)
    ar = abs(r)
    acc_lim = P[LAT_P_LAG_ACC_LIM]
    rate_lim = P[LAT_P_LAG_RATE_LIM]
    if (P[LAT_P_LAG_KA_E] * ae + P[LAT_P_LAG_KA_R] * ar < acc_lim * (1.0 - 1e-9)
            and P[LAT_P_LAG_KR_E] * ae + P[LAT_P_LAG_KR_R] * ar < rate_lim * (1.0 - 1e-9)):
        rate = P[LAT_P_LAG_C] * e + P[LAT_P_LAG_D] * r
        pos = cmd + (P[LAT_P_LAG_A] * e + P[LAT_P_LAG_B] * r)
    else:
        # a limit may act in this step: the sub-steps themselves
        h = P[LAT_P_LAG_H]
        w2 = P[LAT_P_LAG_W2]
        c2 = P[LAT_P_LAG_C2]
        for _ in range(int(P[LAT_P_LAG_N])):
            acc = w2 * (cmd - pos) - c2 * rate
            acc = min(max(acc, -acc_lim), acc_lim)
            rate = min(max(rate + acc * h, -rate_lim), rate_lim)
            pos += rate * h
    S[LAT_S_LAG_POS] = pos
    S[LAT_S_LAG_RATE] = rate
    return pos


@jit
def lat_frame(wheel_deg: float, pedal_in: float, n_steps: int, P: np.ndarray,
              S: np.ndarray) -> None:
    """:meth:`ResponseFeedback.frame` for inceptors at ``wheel_deg``, ``pedal_in``.

    Parameters
    ----------
    wheel_deg : float
        Wheel, deg, right positive (``float(inceptors.wheel_deg)``).
    pedal_in : float
        Pedals, in, right forward positive.
    n_steps : int
        Host steps in the frame (<= ``P[LAT_P_N_IN]``).
    P, S : ndarray
        From :func:`pack_lateral`; ``S`` takes the frame's arrays.
    """
    if n_steps > int(P[LAT_P_N_IN]):
        raise IndexError("lat_frame: n_steps exceeds the n_in given to pack_lateral")
    # model_commands: the same conditional clip (NaN goes to the upper stop)
    wheel = wheel_deg if wheel_deg < _WHEEL_MAX_DEG else _WHEEL_MAX_DEG
    wheel = wheel if wheel > -_WHEEL_MAX_DEG else -_WHEEL_MAX_DEG
    pedal = pedal_in if pedal_in < _PEDAL_MAX_IN else _PEDAL_MAX_IN
    pedal = pedal if pedal > -_PEDAL_MAX_IN else -_PEDAL_MAX_IN
    da_cmd = -wheel / _WHEEL_MAX_DEG * P[LAT_P_DA_MAX]
    dr_m = -pedal / _PEDAL_MAX_IN * P[LAT_P_DR_MAX]
    k0 = P[LAT_P_K + 0]
    kr4 = P[LAT_P_K + 4] * dr_m  # k[4] * dr_m, the same product for every step
    k8 = P[LAT_P_K + 8]
    use_lag = P[LAT_P_USE_LAG] != 0.0
    for j in range(n_steps):
        a = _lag_step(da_cmd, P, S) if use_lag else da_cmd
        i = LAT_S_ARR + 3 * j
        S[i] = a
        S[i + 1] = k0 * a
        S[i + 2] = kr4 + k8 * a
    S[LAT_S_DR_M] = dr_m
    S[LAT_S_WHEEL_LB] = _WHEEL_LB_PER_DEG * wheel_deg
    S[LAT_S_PEDAL_LB] = _PEDAL_LB_PER_IN * pedal_in
    S[LAT_S_N_STEPS] = n_steps


@jit
def lat_inner(j: int, beta_rad: float, p_rad_s: float, r_rad_s: float, P: np.ndarray,
              S: np.ndarray, Z: np.ndarray, sig: np.ndarray) -> tuple[float, float]:
    """:meth:`ResponseFeedback.inner`: sense, feed back, clip at the host's authority.

    Parameters
    ----------
    j : int
        Host step within the frame of the last :func:`lat_frame`.
    beta_rad, p_rad_s, r_rad_s : float
        The host's true sideslip (rad), roll and yaw rate (rad/s).
    P, S, Z : ndarray
        From :func:`pack_lateral`.
    sig : ndarray, float64[13]
        Written when ``j == 0``: the reference's ``signals`` values in
        :data:`vsim.vss.feedback.SIGNAL_NAMES` order.

    Returns
    -------
    (aileron_cmd_rad, rudder_cmd_rad) : (float, float)
        Absolute host servo commands, rad.
    """
    if j < 0 or j >= int(S[LAT_S_N_STEPS]):
        raise IndexError("lat_inner: j outside the current frame")
    row = int(S[LAT_S_CALL])
    if row >= Z.shape[0]:
        raise IndexError("lat_inner: the pre-drawn sensor noise is used up")
    S[LAT_S_CALL] = row + 1
    # LateralSensors.step_floats
    if S[LAT_S_PRIMED] == 0.0:
        y0 = beta_rad
        y1 = p_rad_s
        y2 = r_rad_s
        S[LAT_S_PRIMED] = 1.0
    else:
        y0 = S[LAT_S_Y + 0]
        y1 = S[LAT_S_Y + 1]
        y2 = S[LAT_S_Y + 2]
        y0 = y0 + P[LAT_P_ALPHA + 0] * (beta_rad - y0)
        y1 = y1 + P[LAT_P_ALPHA + 1] * (p_rad_s - y1)
        y2 = y2 + P[LAT_P_ALPHA + 2] * (r_rad_s - y2)
    S[LAT_S_Y + 0] = y0
    S[LAT_S_Y + 1] = y1
    S[LAT_S_Y + 2] = y2
    s0 = y0 + P[LAT_P_SIGMA + 0] * Z[row, 0]
    s1 = y1 + P[LAT_P_SIGMA + 1] * Z[row, 1]
    s2 = y2 + P[LAT_P_SIGMA + 2] * Z[row, 2]
    if S[LAT_S_REF_SET] == 0.0:
        # engage reference without the first sample's noise (the clean lagged values)
        S[LAT_S_REF + 0] = y0
        S[LAT_S_REF + 1] = y1
        S[LAT_S_REF + 2] = y2
        S[LAT_S_REF_SET] = 1.0
    x0 = s0 - S[LAT_S_REF + 0]
    x1 = s1 - S[LAT_S_REF + 1]
    x2 = s2 - S[LAT_S_REF + 2]
    i = LAT_S_ARR + 3 * j
    da_ff = S[i + 1]
    dr_ff = S[i + 2]
    da_fb = P[LAT_P_K + 1] * x0 + P[LAT_P_K + 2] * x1 + P[LAT_P_K + 3] * x2
    dr_fb = P[LAT_P_K + 5] * x0 + P[LAT_P_K + 6] * x1 + P[LAT_P_K + 7] * x2
    da = da_ff + da_fb
    dr = dr_ff + dr_fb
    a_lim = P[LAT_P_AIL_LIM]
    r_lim = P[LAT_P_RUD_LIM]
    da_c = min(max(da, -a_lim), a_lim)
    dr_c = min(max(dr, -r_lim), r_lim)
    if j == 0:  # the frame's logged sample
        sig[0] = S[LAT_S_ARR] * _RAD2DEG
        sig[1] = S[LAT_S_DR_M] * _RAD2DEG
        sig[2] = da_ff * _RAD2DEG
        sig[3] = da_fb * _RAD2DEG
        sig[4] = dr_ff * _RAD2DEG
        sig[5] = dr_fb * _RAD2DEG
        sig[6] = s0 * _RAD2DEG
        sig[7] = s1 * _RAD2DEG
        sig[8] = s2 * _RAD2DEG
        sig[9] = 1.0 if abs(da) > a_lim else 0.0
        sig[10] = 1.0 if abs(dr) > r_lim else 0.0
        sig[11] = S[LAT_S_WHEEL_LB]
        sig[12] = S[LAT_S_PEDAL_LB]
    return P[LAT_P_AIL_TRIM] + da_c, P[LAT_P_RUD_TRIM] + dr_c


# --- pitch following --------------------------------------------------------------------

def pack_pitch(law: PitchFollowingLaw) -> tuple[np.ndarray, np.ndarray]:
    """The pitch-following law in its current state (``law`` is not changed)."""
    g = law.gains
    P = np.zeros(PITCH_P_SIZE)
    P[PITCH_P_TRIM] = law.elevator_trim_rad
    P[PITCH_P_DT] = law.dt_s
    P[PITCH_P_K_THETA] = g.k_theta
    P[PITCH_P_K_Q] = g.k_q
    P[PITCH_P_K_I] = g.k_i
    P[PITCH_P_I_ON] = 1.0 if g.k_i else 0.0  # Python truth: NaN counts as on
    P[PITCH_P_I_LIM] = law._i_lim
    S = np.zeros(PITCH_S_SIZE)
    S[PITCH_S_INTEGRAL] = law.integral_rad_s
    S[PITCH_S_DELTA_I] = law.delta_i_rad
    return P, S


@jit
def pitch_command(theta_err_rad: float, q_err_rad_s: float, delta_ff_rad: float,
                  P: np.ndarray, S: np.ndarray) -> float:
    """:meth:`PitchFollowingLaw.command`: elevator command, rad; advances the integral.

    ``theta_err_rad`` = theta_m - theta_a (rad), ``q_err_rad_s`` = q_m - q_a (rad/s),
    ``delta_ff_rad`` the feedforward elevator (rad).
    """
    if P[PITCH_P_I_ON] != 0.0:
        integral = S[PITCH_S_INTEGRAL] + theta_err_rad * P[PITCH_P_DT]
        lim = P[PITCH_P_I_LIM]
        integral = min(max(integral, -lim), lim)
        S[PITCH_S_INTEGRAL] = integral
        S[PITCH_S_DELTA_I] = P[PITCH_P_K_I] * integral
    return (
        P[PITCH_P_TRIM]
        + delta_ff_rad
        + S[PITCH_S_DELTA_I]
        + P[PITCH_P_K_THETA] * theta_err_rad
        + P[PITCH_P_K_Q] * q_err_rad_s
    )


# --- safety pilot -----------------------------------------------------------------------

def pack_safety(sp: SafetyPilot) -> tuple[np.ndarray, np.ndarray]:
    """The safety pilot in its current state (``sp`` is not changed)."""
    lim = sp.limits
    P = np.zeros(SAFE_P_SIZE)
    P[SAFE_P_THETA_MIN] = lim.theta_min_deg
    P[SAFE_P_THETA_MAX] = lim.theta_max_deg
    P[SAFE_P_PHI_MAX] = lim.phi_max_deg
    P[SAFE_P_VT_MIN] = lim.vt_min_fps
    P[SAFE_P_VT_MAX] = lim.vt_max_fps
    P[SAFE_P_THETA_ERR_MAX] = lim.theta_error_max_deg
    P[SAFE_P_SERVO_ERR] = lim.servo_error_deg
    P[SAFE_P_SERVO_SAT_S] = lim.servo_saturation_s
    P[SAFE_P_DT] = sp.dt_s
    S = np.zeros(SAFE_S_SIZE)
    S[SAFE_S_SATURATED_S] = sp.saturated_s
    return P, S


@jit
def safety_check(theta_rad: float, phi_rad: float, vt_fps: float, theta_error_rad: float,
                 elevator_cmd_rad: float, elevator_rad: float, P: np.ndarray,
                 S: np.ndarray) -> int:
    """:meth:`SafetyPilot.check` as a trip code (rad, ft/s; advances the saturation timer).

    Returns
    -------
    int
        SAFE_NONE (0, no trip) or the first trip: SAFE_SERVO, SAFE_PITCH, SAFE_BANK,
        SAFE_AIRSPEED, SAFE_FOLLOWING (:func:`safety_message` words it).
    """
    servo_err_deg = abs(elevator_cmd_rad - elevator_rad) * _RAD2DEG
    saturated = servo_err_deg > P[SAFE_P_SERVO_ERR]
    sat_s = S[SAFE_S_SATURATED_S] + P[SAFE_P_DT] if saturated else 0.0
    S[SAFE_S_SATURATED_S] = sat_s
    theta_deg = theta_rad * _RAD2DEG
    if sat_s > P[SAFE_P_SERVO_SAT_S] + 1e-9:
        return SAFE_SERVO
    if not P[SAFE_P_THETA_MIN] <= theta_deg <= P[SAFE_P_THETA_MAX]:
        return SAFE_PITCH
    if abs(phi_rad * _RAD2DEG) > P[SAFE_P_PHI_MAX]:
        return SAFE_BANK
    if not P[SAFE_P_VT_MIN] <= vt_fps <= P[SAFE_P_VT_MAX]:
        return SAFE_AIRSPEED
    if abs(theta_error_rad * _RAD2DEG) > P[SAFE_P_THETA_ERR_MAX]:
        return SAFE_FOLLOWING
    return SAFE_NONE


def safety_message(code: int, theta_rad: float, phi_rad: float, vt_fps: float,
                   theta_error_rad: float, elevator_cmd_rad: float, elevator_rad: float,
                   P: np.ndarray, S: np.ndarray) -> str:
    """The reference's reason for trip ``code`` (the same inputs; ``S`` after the check).

    Raises
    ------
    ValueError
        For SAFE_NONE or an unknown code (the reference returns no message then).
    """
    code = int(code)
    if code == SAFE_SERVO:
        servo_err_deg = abs(elevator_cmd_rad - elevator_rad) * RAD2DEG
        return (
            f"elevator servo saturated: command-position {servo_err_deg:.1f} deg "
            f"> {float(P[SAFE_P_SERVO_ERR]):g} deg for {float(S[SAFE_S_SATURATED_S]):.2f} s"
        )
    if code == SAFE_PITCH:
        theta_deg = theta_rad * RAD2DEG
        return (f"pitch {theta_deg:.1f} deg outside [{float(P[SAFE_P_THETA_MIN]):g}, "
                f"{float(P[SAFE_P_THETA_MAX]):g}]")
    if code == SAFE_BANK:
        return f"bank {phi_rad * RAD2DEG:.1f} deg beyond +/-{float(P[SAFE_P_PHI_MAX]):g}"
    if code == SAFE_AIRSPEED:
        return (f"airspeed {vt_fps:.1f} ft/s outside [{float(P[SAFE_P_VT_MIN]):.0f}, "
                f"{float(P[SAFE_P_VT_MAX]):.0f}]")
    if code == SAFE_FOLLOWING:
        return (f"following error {theta_error_rad * RAD2DEG:.2f} deg beyond "
                f"+/-{float(P[SAFE_P_THETA_ERR_MAX]):g}")
    raise ValueError(f"safety_message: code {code} is no trip")


__all__ = [
    "PITCH_S_DELTA_I",
    "lat_frame",
    "lat_inner",
    "pack_lateral",
    "pack_pitch",
    "pack_safety",
    "pitch_command",
    "safety_check",
    "safety_message",
]
