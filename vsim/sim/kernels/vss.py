"""The lateral response feedback compiled.

Compiled counterparts of :class:`vsim.vss.feedback.ResponseFeedback` (``frame``/``inner``,
with :class:`vsim.vss.sensors.LateralSensors` and :class:`vsim.targets.aileron_lag.AileronLag`
inside). Each kernel does the reference's arithmetic in the reference's order, so the
results are the same bits (``tests/test_kernel_vss.py``).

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
LAT_P_LAG + i       the aileron lag's parameters (i = 0..13): its
                    :func:`vsim.targets.aileron_lag.lag_step` ``P`` for the host step
LAT_P_N_IN          capacity of the per-step arrays in ``S`` (steps per frame)
==================  ===========================================================

``S`` (float64[LAT_S_ARR + 3 * n_in]):

==================  ===========================================================
LAT_S_Y + i         the sensors' lagged (clean) values of beta, p, r
LAT_S_PRIMED        1.0 once the first sample has initialized the lags
LAT_S_REF_SET       1.0 once the engage reference is taken
LAT_S_REF + i       engage reference of beta, p, r (rad, rad/s)
LAT_S_CALL          row of ``Z`` the next ``lat_inner`` uses
LAT_S_LAG + i       the aileron lag's state (i = 0, 1: position rad, rate rad/s)
LAT_S_DR_M          the frame's model rudder command, rad
LAT_S_WHEEL_LB      the frame's wheel force, lb
LAT_S_PEDAL_LB      the frame's pedal force, lb
LAT_S_N_STEPS       steps in the current frame
LAT_S_ARR + 3 j     host step j of the frame: model aileron (after the lag), rad;
  + 1, + 2          then the aileron and rudder feed-forward, rad
==================  ===========================================================

``Z`` (float64[n, 3]): row k = the noise draws of the k-th ``inner`` call from pack on.

The pitch-following law is written once, in :mod:`vsim.vss.following`
(``pitch_command``), which the loop calls directly.

The safety pilot's law is written once, in :mod:`vsim.vss.safety` (``safety_check``),
which the loop calls directly.
"""

from __future__ import annotations

import numpy as np

from vsim.core.compiled import jit, upcoming_draws
from vsim.core.inceptors import PEDAL_LB_PER_IN, PEDAL_MAX_IN, WHEEL_FULL_LB, WHEEL_MAX_DEG
from vsim.core.units import RAD2DEG
from vsim.targets.aileron_lag import LAG_P_SIZE, LAG_S_POS, LAG_S_RATE, LAG_S_SIZE, lag_step
from vsim.vss.feedback import GAIN_NAMES, SIGNAL_NAMES, ResponseFeedback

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
LAT_P_LAG = 23  # LAG_P_SIZE: the aileron lag's P
LAT_P_LAG_END = LAT_P_LAG + LAG_P_SIZE
LAT_P_N_IN = 37
LAT_P_SIZE = 38
assert LAT_P_LAG_END == LAT_P_N_IN  # the lag's block fills its slots

# --- lateral law: S ---------------------------------------------------------------------
LAT_S_Y = 0  # 3
LAT_S_PRIMED = 3
LAT_S_REF_SET = 4
LAT_S_REF = 5  # 3
LAT_S_CALL = 8
LAT_S_LAG = 9  # LAG_S_SIZE: the aileron lag's S
LAT_S_LAG_POS = LAT_S_LAG + LAG_S_POS
LAT_S_LAG_RATE = LAT_S_LAG + LAG_S_RATE
LAT_S_DR_M = 11
LAT_S_WHEEL_LB = 12
LAT_S_PEDAL_LB = 13
LAT_S_N_STEPS = 14
LAT_S_ARR = 15  # then 3 per host step: da_m, ff_a, ff_r

#: The number of logged lateral signals (``sig`` of :func:`lat_inner`).
LAT_N_SIG = len(SIGNAL_NAMES)
assert LAT_N_SIG == 13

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
    P[LAT_P_LAG:LAT_P_LAG_END] = lag.parameters(rf.dt_s)  # what step() would use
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
    lag_p = P[LAT_P_LAG:LAT_P_LAG_END]
    lag_s = S[LAT_S_LAG:LAT_S_LAG + LAG_S_SIZE]
    for j in range(n_steps):
        a = lag_step(da_cmd, lag_p, lag_s) if use_lag else da_cmd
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


__all__ = [
    "lat_frame",
    "lat_inner",
    "pack_lateral",
]
