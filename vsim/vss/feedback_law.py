"""The lateral laws' arithmetic, written once: compiled step functions over float64 arrays.

:class:`vsim.vss.feedback.ResponseFeedback` packs its parameters and state into the
arrays below and calls these functions from Python; the compiled loop
(:mod:`vsim.sim.kernels.loop`) calls the same functions on the arrays
:func:`pack_lateral` hands it. The sensors' sample is :func:`vsim.vss.sensors.sense`
and the aileron lag's step :func:`vsim.targets.aileron_lag.lag_step`, both called from
here.

Response feedback (:func:`lat_frame`, :func:`lat_inner`)
--------------------------------------------------------
``P`` (float64[LAT_P_SIZE]):

==================  ===========================================================
LAT_P_K + i         gain i in :data:`GAIN_NAMES` order (i = 0..8)
LAT_P_DA_MAX        model aileron for full wheel, rad
LAT_P_DR_MAX        model rudder for full pedal, rad
LAT_P_DT            host step, s (the lag's step)
LAT_P_AIL_TRIM      host aileron trim, rad
LAT_P_RUD_TRIM      host rudder trim, rad
LAT_P_AIL_LIM       host aileron authority, rad
LAT_P_RUD_LIM       host rudder authority, rad
LAT_P_SEN + i       the sensors' ``P`` (:func:`vsim.vss.sensors.sensor_parameters`):
                    lag step factors (LAT_P_ALPHA + i), noise (LAT_P_SIGMA + i)
LAT_P_USE_LAG       1.0: the aileron lag is in the wheel path
LAT_P_LAG + i       the aileron lag's :func:`vsim.targets.aileron_lag.lag_step` ``P``
                    for the host step (i = 0..13)
LAT_P_LEAD + 4 s    servo compensation of surface s (0 aileron, 1 rudder): the
  + 0, 1, 2         coefficients b0, b1, a1 of :func:`servo_lead` (identity: 1, 0, 0),
  + 3, 4            then the phase advance n, host steps (:func:`lead_step`; 0: none),
                    and its cap, rad (n steps of the servo's rate limit; inf: none)
LAT_P_N_IN          capacity of the per-step arrays in ``S`` (steps per frame)
==================  ===========================================================

``S`` (float64[LAT_S_ARR + 3 * n_in]):

==================  ===========================================================
LAT_S_SEN + i       the sensors' ``S``: lagged (clean) beta, p, r (LAT_S_Y + i),
                    then 1.0 once the first sample set them (LAT_S_PRIMED)
LAT_S_REF_SET       1.0 once the engage reference is taken
LAT_S_REF + i       engage reference of beta, p, r (rad, rad/s)
LAT_S_CALL          row of ``Z`` the next :func:`lat_inner` uses
LAT_S_LAG + i       the aileron lag's state (i = 0, 1: position rad, rate rad/s)
LAT_S_DR_M          the frame's model rudder command, rad
LAT_S_WHEEL_LB      the frame's wheel force, lb
LAT_S_PEDAL_LB      the frame's pedal force, lb
LAT_S_N_STEPS       steps in the current frame
LAT_S_LEAD + 2 s    the servo compensation of surface s: its last input and output, rad
  + 0, 1
LAT_S_ARR + 3 j     host step j of the frame: model aileron (after the lag), rad;
  + 1, + 2          then the aileron and rudder feed-forward (servo-compensated), rad
==================  ===========================================================

``Z`` (float64[n, 3]): standard normal draws of the sensors, a row a :func:`lat_inner`.

Signs follow docs/conventions.md: right wheel (positive) commands negative aileron,
right pedal (positive) negative rudder.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vsim.core.compiled import jit
from vsim.core.inceptors import PEDAL_LB_PER_IN, PEDAL_MAX_IN, WHEEL_FULL_LB, WHEEL_MAX_DEG
from vsim.core.units import DEG2RAD, RAD2DEG
from vsim.targets.aileron_lag import LAG_P_SIZE, LAG_S_POS, LAG_S_RATE, LAG_S_SIZE, lag_step
from vsim.vss.sensors import (
    SEN_P_ALPHA,
    SEN_P_SIGMA,
    SEN_P_SIZE,
    SEN_S_PRIMED,
    SEN_S_SIZE,
    SEN_S_Y,
    sense,
)

#: the response feedback's gains, in the order of ``P[LAT_P_K:]``
GAIN_NAMES = ("ga", "ka_beta", "ka_p", "ka_r", "gr", "kr_beta", "kr_p", "kr_r", "gr_a")

#: the response feedback's logged signals (TimeHistory names), in the order of
#: :func:`lat_inner`'s ``sig``
SIGNAL_NAMES = (
    "vss/delta_a_model_deg",
    "vss/delta_r_model_deg",
    "vss/aileron_ff_deg",
    "vss/aileron_fb_deg",
    "vss/rudder_ff_deg",
    "vss/rudder_fb_deg",
    "vss/beta_sensed_deg",
    "vss/p_sensed_deg_s",
    "vss/r_sensed_deg_s",
    "vss/aileron_saturated",
    "vss/rudder_saturated",
    "pilot/wheel_lb",
    "pilot/pedal_lb",
)
LAT_N_SIG = len(SIGNAL_NAMES)

# --- P --------------------------------------------------------------------------------
LAT_P_K = 0  # 9 gains, GAIN_NAMES order
LAT_P_DA_MAX = 9
LAT_P_DR_MAX = 10
LAT_P_DT = 11
LAT_P_AIL_TRIM = 12
LAT_P_RUD_TRIM = 13
LAT_P_AIL_LIM = 14
LAT_P_RUD_LIM = 15
LAT_P_SEN = 16  # SEN_P_SIZE: the sensors' P
LAT_P_ALPHA = LAT_P_SEN + SEN_P_ALPHA
LAT_P_SIGMA = LAT_P_SEN + SEN_P_SIGMA
LAT_P_USE_LAG = LAT_P_SEN + SEN_P_SIZE
LAT_P_LAG = LAT_P_USE_LAG + 1  # LAG_P_SIZE: the aileron lag's P
LAT_P_LAG_END = LAT_P_LAG + LAG_P_SIZE
LAT_P_LEAD = LAT_P_LAG_END  # 2 x 5: b0, b1, a1, advance n, its cap; aileron, rudder
LAT_P_LEAD_STRIDE = 5
LAT_P_N_IN = LAT_P_LEAD + 2 * LAT_P_LEAD_STRIDE
LAT_P_SIZE = LAT_P_N_IN + 1
assert len(GAIN_NAMES) == LAT_P_DA_MAX - LAT_P_K

# --- S --------------------------------------------------------------------------------
LAT_S_SEN = 0  # SEN_S_SIZE: the sensors' S
LAT_S_Y = LAT_S_SEN + SEN_S_Y
LAT_S_PRIMED = LAT_S_SEN + SEN_S_PRIMED
LAT_S_REF_SET = LAT_S_SEN + SEN_S_SIZE
LAT_S_REF = LAT_S_REF_SET + 1  # 3
LAT_S_CALL = LAT_S_REF + 3
LAT_S_LAG = LAT_S_CALL + 1  # LAG_S_SIZE: the aileron lag's S
LAT_S_LAG_POS = LAT_S_LAG + LAG_S_POS
LAT_S_LAG_RATE = LAT_S_LAG + LAG_S_RATE
LAT_S_DR_M = LAT_S_LAG + LAG_S_SIZE
LAT_S_WHEEL_LB = LAT_S_DR_M + 1
LAT_S_PEDAL_LB = LAT_S_DR_M + 2
LAT_S_N_STEPS = LAT_S_DR_M + 3
LAT_S_LEAD = LAT_S_N_STEPS + 1  # 2 x 2: the leads' last input and output
LAT_S_ARR = LAT_S_LEAD + 4  # then 3 per host step: da_m, ff_a, ff_r

# module constants as plain floats: numba freezes globals at compile time
_WHEEL_MAX_DEG = float(WHEEL_MAX_DEG)
_PEDAL_MAX_IN = float(PEDAL_MAX_IN)
_WHEEL_LB_PER_DEG = WHEEL_FULL_LB / WHEEL_MAX_DEG
_PEDAL_LB_PER_IN = float(PEDAL_LB_PER_IN)
_RAD2DEG = float(RAD2DEG)
_DEG2RAD = float(DEG2RAD)


@jit
def wheel_force_lb(wheel_deg: float) -> float:
    """Wheel force for a wheel angle (linear spring: 24 lb at 60 deg), lb, right positive."""
    return _WHEEL_LB_PER_DEG * wheel_deg


@jit
def pedal_force_lb(pedal_in: float) -> float:
    """Pedal force for a pedal displacement (torsion bar, 82 lb/in), lb, right positive."""
    return _PEDAL_LB_PER_IN * pedal_in


@jit
def model_commands(wheel_deg: float, pedal_in: float, da_max_rad: float,
                   dr_max_rad: float) -> tuple[float, float]:
    """The C-5A model's aileron (before the lag) and rudder commands for the inceptors.

    Parameters
    ----------
    wheel_deg, pedal_in : float
        Wheel (deg) and pedals (in), right positive; clipped at their stops.
    da_max_rad, dr_max_rad : float
        Model aileron for full wheel / rudder for full pedal, rad.

    Returns
    -------
    (delta_a_cmd_rad, delta_r_m_rad) : (float, float)
    """
    # conditional clips, not min/max: NaN goes to the upper stop
    wheel = wheel_deg if wheel_deg < _WHEEL_MAX_DEG else _WHEEL_MAX_DEG
    wheel = wheel if wheel > -_WHEEL_MAX_DEG else -_WHEEL_MAX_DEG
    pedal = pedal_in if pedal_in < _PEDAL_MAX_IN else _PEDAL_MAX_IN
    pedal = pedal if pedal > -_PEDAL_MAX_IN else -_PEDAL_MAX_IN
    return -wheel / _WHEEL_MAX_DEG * da_max_rad, -pedal / _PEDAL_MAX_IN * dr_max_rad


@jit
def model_aileron(da_cmd_rad: float, P: np.ndarray, lag_s: np.ndarray) -> float:
    """One host step of the model aileron with ``da_cmd_rad`` held, rad.

    Through CAL's aileron lag (advancing its state ``lag_s``) when ``P`` has it in
    the wheel path, else the command itself.
    """
    if P[LAT_P_USE_LAG] != 0.0:
        return lag_step(da_cmd_rad, P[LAT_P_LAG:LAT_P_LAG_END], lag_s)
    return da_cmd_rad


def servo_lead(tau_s: float, tau_f_s: float, dt_s: float) -> tuple[float, float, float]:
    """The servo compensation ``(tau s + 1) / (tau_f s + 1)``, Tustin at the host step.

    A host servo ``1 / (tau s + 1)`` stepped by Tustin's rule, as JSBSim's actuator
    ``<lag>`` is (``ca = dt C / (2 + dt C)``, ``cb = (2 - dt C) / (2 + dt C)``), times this
    lead is exactly the Tustin map of ``1 / (tau_f s + 1)``: the servo's lag is replaced by
    ``tau_f`` (docs/lateral_vss.md, "Servo compensation").

    Parameters
    ----------
    tau_s : float
        The servo's time constant, s (0: no servo, the identity).
    tau_f_s : float
        The lag left in its place, s (> 0).
    dt_s : float
        Host step, s.

    Returns
    -------
    (b0, b1, a1) : (float, float, float)
        ``y[k] = b0 x[k] + b1 x[k-1] - a1 y[k-1]`` (:func:`lead_step`).
    """
    if not (dt_s > 0.0 and tau_s >= 0.0 and tau_f_s > 0.0):
        raise ValueError(f"servo_lead: tau {tau_s} s, tau_f {tau_f_s} s, dt {dt_s} s: "
                         "need tau >= 0, tau_f > 0, dt > 0")
    if tau_s == 0.0:
        return 1.0, 0.0, 0.0
    c = 2.0 / dt_s
    den = tau_f_s * c + 1.0
    return (tau_s * c + 1.0) / den, (1.0 - tau_s * c) / den, (1.0 - tau_f_s * c) / den


@jit
def lead_step(x: float, P: np.ndarray, S: np.ndarray, ip: int, i_s: int) -> float:
    """One host step of a servo compensation: input ``x``, its output (rad).

    ``P[ip:ip + 3]`` are :func:`servo_lead`'s b0, b1, a1, ``P[ip + 3]`` the phase
    advance ``n`` (host steps) and ``P[ip + 4]`` its cap (rad); ``S[i_s]``, ``S[i_s + 1]``
    the lead's last input and output (advanced). The lead's output ``y`` is
    extrapolated ``n`` steps ahead, ``(1 + n) y[k] - n y[k-1]``: ``1 + n (1 - z^-1)``, a
    lead of ``n dt`` at low frequency (+0.11 dB at 10 rad/s for n = 1.5 at 120 Hz) that
    takes back the host's delays the lead cannot
    (``vsim.host.protocol.LateralServos.input_delay_steps``), with no state beyond the lead's
    own last output. The extrapolation is capped at ``n`` steps of the servo's rate
    limit: a command moving faster (a pedal step, held per frame) is one the servo
    cannot follow, and extrapolating it would only add a spike for the limiter to trim.
    """
    y_prev = S[i_s + 1]
    y = P[ip] * x + P[ip + 1] * S[i_s] - P[ip + 2] * y_prev
    S[i_s] = x
    S[i_s + 1] = y
    adv = P[ip + 3] * (y - y_prev)
    cap = P[ip + 4]
    adv = adv if adv < cap else cap
    adv = adv if adv > -cap else -cap
    return y + adv


@jit
def lat_frame(wheel_deg: float, pedal_in: float, n_steps: int, P: np.ndarray,
              S: np.ndarray) -> None:
    """Start an outer frame: the wheel path and feed-forward for ``n_steps`` host steps.

    They depend on the inceptors only, so the frame's are computed here, each
    surface's feed-forward through the lead that inverts its servo (:func:`servo_lead`);
    :func:`lat_inner` adds the feedback each step.

    Parameters
    ----------
    wheel_deg : float
        Wheel, deg, right positive.
    pedal_in : float
        Pedals, in, right forward positive.
    n_steps : int
        Host steps in the frame (<= ``P[LAT_P_N_IN]``).
    P, S : ndarray
        Module docstring layout; ``S`` takes the frame's arrays.
    """
    if n_steps > int(P[LAT_P_N_IN]):
        raise IndexError("lat_frame: n_steps exceeds the room packed for a frame")
    da_cmd, dr_m = model_commands(wheel_deg, pedal_in, P[LAT_P_DA_MAX], P[LAT_P_DR_MAX])
    k0 = P[LAT_P_K + 0]
    kr4 = P[LAT_P_K + 4] * dr_m  # the same product every step
    k8 = P[LAT_P_K + 8]
    lag_s = S[LAT_S_LAG:LAT_S_LAG + LAG_S_SIZE]
    for j in range(n_steps):
        a = model_aileron(da_cmd, P, lag_s)
        i = LAT_S_ARR + 3 * j
        S[i] = a
        # each surface's feed-forward through the lead that inverts its servo
        S[i + 1] = lead_step(k0 * a, P, S, LAT_P_LEAD, LAT_S_LEAD)
        S[i + 2] = lead_step(kr4 + k8 * a, P, S, LAT_P_LEAD + LAT_P_LEAD_STRIDE, LAT_S_LEAD + 2)
    S[LAT_S_DR_M] = dr_m
    S[LAT_S_WHEEL_LB] = wheel_force_lb(wheel_deg)
    S[LAT_S_PEDAL_LB] = pedal_force_lb(pedal_in)
    S[LAT_S_N_STEPS] = n_steps


@jit
def lat_inner(j: int, beta_rad: float, p_rad_s: float, r_rad_s: float, P: np.ndarray,
              S: np.ndarray, Z: np.ndarray, sig: np.ndarray) -> tuple[float, float]:
    """Host step ``j`` of the frame: sense, feed back, clip at the host's authority.

    Parameters
    ----------
    j : int
        Host step within the frame of the last :func:`lat_frame`.
    beta_rad, p_rad_s, r_rad_s : float
        The host's true sideslip (rad), roll and yaw rate (rad/s).
    P, S : ndarray
        Module docstring layout.
    Z : ndarray, float64[n, 3]
        Sensor noise; row ``S[LAT_S_CALL]`` is this step's.
    sig : ndarray, float64[LAT_N_SIG]
        Written when ``j == 0`` (the frame's logged sample): :data:`SIGNAL_NAMES`.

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
    s0, s1, s2 = sense(beta_rad, p_rad_s, r_rad_s, P[LAT_P_SEN:LAT_P_SEN + SEN_P_SIZE],
                       S[LAT_S_SEN:LAT_S_SEN + SEN_S_SIZE], Z[row])
    if S[LAT_S_REF_SET] == 0.0:
        # engage reference without the first sample's noise: a noisy reference
        # would be a standing bias that drives the divergent spiral
        S[LAT_S_REF + 0] = S[LAT_S_Y + 0]
        S[LAT_S_REF + 1] = S[LAT_S_Y + 1]
        S[LAT_S_REF + 2] = S[LAT_S_Y + 2]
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
    if j == 0:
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


@jit
def replay_model_commands(wheel_deg: np.ndarray, pedal_in: np.ndarray, n_steps: int,
                          P: np.ndarray) -> np.ndarray:
    """The model commands of every host step of a run, from its frames' inceptors.

    What :func:`lat_frame` fed forward, on a lag at rest: each frame's wheel and
    pedal held for ``n_steps`` host steps through the same wheel path.

    Parameters
    ----------
    wheel_deg, pedal_in : ndarray, float64[n]
        The inceptors of each outer frame, deg and in.
    n_steps : int
        Host steps per frame.
    P : ndarray
        The law's parameters (module docstring layout).

    Returns
    -------
    ndarray, shape (n * n_steps, 2)
        Model aileron (after the lag) and rudder, rad, one row per host step.
    """
    out = np.empty((wheel_deg.shape[0] * n_steps, 2))
    lag_s = np.zeros(LAG_S_SIZE)
    for k in range(wheel_deg.shape[0]):
        da_cmd, dr_m = model_commands(wheel_deg[k], pedal_in[k], P[LAT_P_DA_MAX],
                                      P[LAT_P_DR_MAX])
        for j in range(n_steps):
            out[k * n_steps + j, 0] = model_aileron(da_cmd, P, lag_s)
            out[k * n_steps + j, 1] = dr_m
    return out


def pack_lateral(rf: Any, n_steps_total: int, n_in: int
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A response-feedback law in its current state as the compiled loop's arrays.

    Parameters
    ----------
    rf : vsim.vss.feedback.ResponseFeedback
        The law (not changed).
    n_steps_total : int
        How many :func:`lat_inner` calls the noise ``Z`` must cover.
    n_in : int
        Most host steps per frame (room in ``S`` for the frame's arrays).

    Returns
    -------
    P, S : ndarray
        Parameters and state (module docstring layout), copies.
    Z : ndarray, shape (n_steps_total, 3)
        The sensor noise the law would draw next, row k for the k-th call.
    """
    return rf.packed(n_steps_total, n_in)


__all__ = [
    "GAIN_NAMES",
    "SIGNAL_NAMES",
    "lat_frame",
    "lat_inner",
    "lead_step",
    "model_commands",
    "pack_lateral",
    "pedal_force_lb",
    "replay_model_commands",
    "servo_lead",
    "wheel_force_lb",
]
