"""The pilot model compiled: :meth:`vsim.task.pilot.Pilot.step` over flat float64 arrays.

:func:`pilot_step` is the reference ``Pilot.step`` (with ``_Channel.step``, ``_Lag``,
``_Delay``, ``_remnant``, ``_rate`` and ``_wrap_deg``) as the ILS runner calls it through
:meth:`vsim.task.slot.IlsPilot.step`: the host's measurements, the task's ground track and
its :class:`~vsim.task.pilot.Command`. Every operation is the reference's, in its order and
association, so the results are the same bits (``tests/test_kernel_pilot.py`` holds it to
that). Products of constants the reference forms every step (``rate * dt`` and the like)
are formed once in :func:`pack_pilot`, with the same Python float operations: same bits.

Arrays
------
``P`` (parameters, never written), one float64 per ``P_*`` slot:

- ``P_DT`` step, s; ``P_DEG2RAD``, ``P_RAD2DEG`` the reference's unit factors.
- ``P_HDOT_STEP`` vertical-speed command rate limit per step, ft/s
  (``hdot_cmd_rate_fps2 * dt``); ``P_K_HDOT`` rad/(ft/s); ``P_THETA_INT_MIN/MAX``,
  ``P_DTHETA_MIN/MAX`` rad.
- ``P_*_A``: the step factors ``a`` of the lags (``hdot_seen``, ``vt_seen``,
  ``theta_tgt``, ``phi_tgt``, ``drift``, ``phi_smooth``, ``pedal_lag``, ``throttle_lag``).
- Channels (``PITCH`` stick in, ``ROLL`` wheel deg): ``_GAIN``, ``_LEAD`` s, ``_LIM``,
  ``_TRIM_GAIN``, ``_DT`` s, ``_TRIM_TAU`` s, ``_LAG_A``, and the delay ring buffer's
  offset in ``S`` (``_DL_OFF``) and length in samples (``_DL_N``, 0: no delay).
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

- ``S_CALLS`` steps taken since pack: the row of ``Z`` the next step uses.
- ``S_*_Y`` the lags' outputs (as ``P_*_A``), ``S_PITCH_LAG_Y``, ``S_ROLL_LAG_Y``,
  ``S_PITCH_TRIM``, ``S_ROLL_TRIM`` the channels' lag outputs and trims.
- ``S_HDOT_TRIM`` ft/s, ``S_THETA_INT`` rad, ``S_V_INT`` ft, ``S_THROTTLE_CMD``,
  ``S_NOISE0..2`` the remnant filters' states.
- ``self.prev`` entries: ``S_HAS_<NAME>`` 1.0 when the entry exists, ``S_PREV_<NAME>``
  its value (``HDOT_CMD``, ``THETA_REF``, ``PHI_CMD``, ``THETA_TGT``, ``PHI_TGT``).
- ``S_PITCH_DL_HEAD``, ``S_ROLL_DL_HEAD``, ``S_PEDAL_DL_HEAD``: the index (within its ring)
  of the oldest sample of each delay, the one the next step returns.
- From ``S_BUF`` on: the three rings (pitch, roll, pedal), at the ``*_DL_OFF`` of ``P``.

``Z`` (``n >= n_calls`` rows, 3 columns): row k holds the three standard normals the
k-th future ``_remnant`` call takes (stick force, stick position, wheel force).

Outputs: ``inc`` float64[5] = the returned :class:`~vsim.task.pilot.Inceptors` (``INC_*``);
``sig`` float64[5] = ``Pilot.signals`` after the step in its key order (``SIG_*``).
A ``None`` of the reference is NaN here (``Command``'s optional fields, per
``vsim.sim.kernels.CMD_*``); a command field that is NaN itself reads as None.
"""

from __future__ import annotations

import math

import numpy as np

from vsim.core.flight import INDEX
from vsim.core.inceptors import PEDAL_MAX_IN, WHEEL_MAX_DEG
from vsim.core.units import DEG2RAD, G_FPS2, KT2FPS, RAD2DEG
from vsim.sim.kernels import (
    CMD_HDOT,
    CMD_PATH_GAIN,
    CMD_PHI,
    CMD_PITCH_BIAS,
    CMD_SIZE,
    CMD_THROTTLE,
    CMD_TRACK,
    CMD_VT,
    CMD_WHEEL,
    jit,
    upcoming_draws,
)
from vsim.task.pilot import (
    _DTHETA_MAX,
    _DTHETA_MIN,
    _THETA_INT_MAX,
    _THETA_INT_MIN,
    _WHEEL_FORCE_PER_DEG,
    Command,
    Pilot,
)

# --- the measurements the pilot reads (vsim.core.flight.MEASUREMENTS; compile-time constants,
# and vsim.sim.kernels.cache_dir hashes vsim/core/flight.py, so a reordering there re-compiles)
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
P_PITCH_GAIN = 17
P_PITCH_LEAD = 18
P_PITCH_LIM = 19
P_PITCH_TRIM_GAIN = 20
P_PITCH_DT = 21
P_PITCH_TRIM_TAU = 22
P_PITCH_LAG_A = 23
P_PITCH_DL_OFF = 24
P_PITCH_DL_N = 25
P_ROLL_GAIN = 26
P_ROLL_LEAD = 27
P_ROLL_LIM = 28
P_ROLL_TRIM_GAIN = 29
P_ROLL_DT = 30
P_ROLL_TRIM_TAU = 31
P_ROLL_LAG_A = 32
P_ROLL_DL_OFF = 33
P_ROLL_DL_N = 34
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

#: ``Pilot.prev`` keys -> (presence slot, value slot)
_PREV_SLOTS = {
    "hdot_cmd": (S_HAS_HDOT_CMD, S_PREV_HDOT_CMD),
    "theta_ref": (S_HAS_THETA_REF, S_PREV_THETA_REF),
    "phi_cmd": (S_HAS_PHI_CMD, S_PREV_PHI_CMD),
    "theta_tgt": (S_HAS_THETA_TGT, S_PREV_THETA_TGT),
    "phi_tgt": (S_HAS_PHI_TGT, S_PREV_PHI_TGT),
}


#: The pilot's first-order lags (``vsim.task.pilot._Lag`` attributes): their step factor's
#: slot in P and their output's in S.
_LAG_SLOTS = (
    ("hdot_seen", P_HDOT_SEEN_A, S_HDOT_SEEN_Y),
    ("vt_seen", P_VT_SEEN_A, S_VT_SEEN_Y),
    ("theta_tgt", P_THETA_TGT_A, S_THETA_TGT_Y),
    ("phi_tgt", P_PHI_TGT_A, S_PHI_TGT_Y),
    ("drift", P_DRIFT_A, S_DRIFT_Y),
    ("phi_smooth", P_PHI_SMOOTH_A, S_PHI_SMOOTH_Y),
    ("pedal_lag", P_PEDAL_LAG_A, S_PEDAL_LAG_Y),
    ("throttle_lag", P_THROTTLE_LAG_A, S_THROTTLE_LAG_Y),
)


def pack_pilot(pilot: Pilot, n_calls: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pilot's parameters, state and next remnant draws as arrays.

    Parameters
    ----------
    pilot : vsim.task.pilot.Pilot
        In any state (normally fresh from :func:`vsim.sim.runner.prepare`); not modified.
    n_calls : int
        Steps the kernel will take: ``Z`` gets at least this many rows.

    Returns
    -------
    P, S : np.ndarray
        float64[P_SIZE] and float64[S_BUF + ring lengths], layout in the module docstring.
    Z : np.ndarray
        float64[n, 3], n >= n_calls: row k is what the k-th future ``_remnant`` uses.
    """
    g, p, dt = pilot.gains, pilot.params, pilot.dt_s
    unknown = set(pilot.prev) - set(_PREV_SLOTS)
    if unknown:
        raise ValueError(f"pack_pilot: Pilot.prev has entries the kernel lacks: {sorted(unknown)}")
    bufs = (pilot.pitch.delay.buf, pilot.roll.delay.buf, pilot.pedal_delay.buf)
    offs = [S_BUF]
    for b in bufs[:-1]:
        offs.append(offs[-1] + len(b))
    P = np.zeros(P_SIZE)
    P[P_DT] = dt
    P[P_DEG2RAD] = DEG2RAD
    P[P_RAD2DEG] = RAD2DEG
    P[P_HDOT_STEP] = p.hdot_cmd_rate_fps2 * dt
    P[P_K_HDOT] = g.k_hdot_rad_per_fps
    P[P_THETA_INT_MIN] = _THETA_INT_MIN
    P[P_THETA_INT_MAX] = _THETA_INT_MAX
    P[P_DTHETA_MIN] = _DTHETA_MIN
    P[P_DTHETA_MAX] = _DTHETA_MAX
    lags = [(getattr(pilot, name), a_slot, y_slot) for name, a_slot, y_slot in _LAG_SLOTS]
    for lag, a_slot, _ in lags:
        P[a_slot] = lag.a
    for ch, base in ((pilot.pitch, P_PITCH_GAIN), (pilot.roll, P_ROLL_GAIN)):
        # the same order of slots for both channels: GAIN, LEAD, LIM, TRIM_GAIN, DT,
        # TRIM_TAU, LAG_A, DL_OFF, DL_N
        P[base:base + 7] = (ch.design.gain, ch.design.lead_s, ch.limit, ch.trim_gain,
                            ch.dt_s, ch.params.trim_tau_s, ch.lag.a)
    P[P_PITCH_DL_OFF], P[P_PITCH_DL_N] = offs[0], len(bufs[0])
    P[P_ROLL_DL_OFF], P[P_ROLL_DL_N] = offs[1], len(bufs[1])
    P[P_PEDAL_DL_OFF], P[P_PEDAL_DL_N] = offs[2], len(bufs[2])
    P[P_NOISE_A] = pilot.noise_a
    P[P_NOISE_SCALE] = pilot.noise_scale
    P[P_REM_FORCE] = p.remnant_force_lb
    P[P_BIODYN] = p.biodynamic_lb_per_g
    P[P_STICK_LB_PER_IN] = pilot.stick_lb_per_in
    P[P_REM_STICK] = p.remnant_stick_in
    P[P_STICK_LO], P[P_STICK_HI] = pilot.stick_limits_in
    P[P_REM_WHEEL] = p.remnant_wheel_lb
    P[P_WHEEL_FORCE_PER_DEG] = _WHEEL_FORCE_PER_DEG
    P[P_WHEEL_MAX] = WHEEL_MAX_DEG
    P[P_K_TRACK] = g.k_track
    P[P_BANK_LIM] = p.bank_limit_deg * DEG2RAD
    P[P_BANK_STEP] = p.bank_rate_limit_deg_s * DEG2RAD * dt
    P[P_K_BETA] = g.k_beta_in_per_rad
    P[P_PEDAL_PER_WHEEL] = p.pedal_in_per_deg_wheel
    P[P_PEDAL_MAX] = PEDAL_MAX_IN
    P[P_V_INT_LIM] = p.throttle_authority / max(g.ki_v_per_fps_s, 1e-9)
    P[P_BAND] = p.airspeed_deadband_kt * KT2FPS
    P[P_K_V] = g.k_v_per_fps
    P[P_KI_V] = g.ki_v_per_fps_s
    P[P_PFP_G] = p.power_for_path * G_FPS2
    P[P_THR_PER_FPS2] = g.throttle_per_fps2
    P[P_THR_AUTH] = p.throttle_authority
    P[P_THR_TRIM] = pilot.throttle_trim
    P[P_THR_STEP] = p.throttle_rate_limit_per_s * dt

    S = np.zeros(S_BUF + sum(len(b) for b in bufs))
    for lag, _, y_slot in lags:
        S[y_slot] = lag.y
    S[S_HDOT_TRIM] = pilot.hdot_trim
    S[S_THETA_INT] = pilot.theta_int
    S[S_V_INT] = pilot.v_int
    S[S_THROTTLE_CMD] = pilot.throttle_cmd
    S[S_NOISE0:S_NOISE2 + 1] = pilot.noise
    S[S_PITCH_TRIM] = pilot.pitch.trim
    S[S_PITCH_LAG_Y] = pilot.pitch.lag.y
    S[S_ROLL_TRIM] = pilot.roll.trim
    S[S_ROLL_LAG_Y] = pilot.roll.lag.y
    for key, value in pilot.prev.items():
        has, slot = _PREV_SLOTS[key]
        S[has], S[slot] = 1.0, value
    for off, b in zip(offs, bufs, strict=True):
        # oldest (the deque's left, the next popped) at the ring's index 0: heads stay 0
        S[off:off + len(b)] = list(b)

    block = Pilot._REMNANT_BLOCK  # the pilot takes no block before its first step
    Z = upcoming_draws(pilot.rng, getattr(pilot, "_z", None), getattr(pilot, "_z_i", block),
                       block, n_calls)
    return P, S, Z


def command_array(cmd: Command, out: np.ndarray | None = None) -> np.ndarray:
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


@jit
def _wrap_deg(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


@jit
def _delay(S: np.ndarray, x: float, off: int, n: int, head_slot: int) -> float:
    """``_Delay.__call__``: x in, the sample n steps old out (x itself when n = 0)."""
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
    """``_Channel.step`` of the channel whose P slots start at ``base_p``."""
    gain = P[base_p]
    lead = P[base_p + 1]
    lim = P[base_p + 2]
    central = gain * (err + lead * err_rate)
    trim = S[trim_slot] + P[base_p + 3] * central * P[base_p + 4] / P[base_p + 5]
    trim = min(max(trim, -lim), lim)
    S[trim_slot] = trim
    x = _delay(S, central + trim, int(P[base_p + 7]), int(P[base_p + 8]), head_slot)
    y = S[lag_slot]
    y += P[base_p + 6] * (x - y)
    S[lag_slot] = y
    return min(max(y, -lim), lim)


@jit
def pilot_step(meas: np.ndarray, track_deg: float, cmd: np.ndarray, P: np.ndarray,
               S: np.ndarray, Z: np.ndarray, inc: np.ndarray, sig: np.ndarray) -> None:
    """One ``Pilot.step``; ``S`` advanced in place, results in ``inc`` and ``sig``.

    Parameters
    ----------
    meas : float64[:]
        The host's measurements, ``vsim.core.flight.MEASUREMENTS`` order.
    track_deg : float
        The task's ground track, deg (NaN before it has one): ``obs["track_deg"]``.
    cmd : float64[CMD_SIZE]
        The task's command, ``vsim.sim.kernels.CMD_*`` layout, NaN for None.
    P, S, Z : np.ndarray
        From :func:`pack_pilot`; the step uses row ``S[S_CALLS]`` of ``Z``.
    inc : float64[INC_SIZE]
        Out: stick in, wheel deg, pedal in, throttle, stick lb.
    sig : float64[SIG_SIZE]
        Out: ``Pilot.signals`` (theta_cmd_deg, phi_cmd_deg, h_dot_cmd_fps,
        track_cmd_deg, remnant_lb).
    """
    dt = P[P_DT]
    deg2rad = P[P_DEG2RAD]
    theta = meas[M_THETA]
    h_dot = meas[M_HDOT]
    # pitch: vertical-speed error -> pitch attitude command
    if math.isnan(S[S_HDOT_SEEN_Y]):
        S[S_HDOT_SEEN_Y] = h_dot
        S[S_VT_SEEN_Y] = meas[M_VT]
        S[S_THETA_TGT_Y] = theta
        S[S_HDOT_TRIM] = h_dot
    hdot_prev = S[S_PREV_HDOT_CMD] if S[S_HAS_HDOT_CMD] != 0.0 else S[S_HDOT_TRIM]
    step = P[P_HDOT_STEP]
    _lo = hdot_prev - step
    _hi = hdot_prev + step
    hdot_cmd = min(max(cmd[CMD_HDOT], _lo), _hi)
    S[S_HAS_HDOT_CMD] = 1.0
    S[S_PREV_HDOT_CMD] = hdot_cmd
    y = S[S_HDOT_SEEN_Y]
    y += P[P_HDOT_SEEN_A] * (h_dot - y)
    S[S_HDOT_SEEN_Y] = y
    hdot_err = hdot_cmd - y
    k_hdot = P[P_K_HDOT] * cmd[CMD_PATH_GAIN]
    ti = S[S_THETA_INT] + hdot_err * k_hdot * dt / 10.0
    ti = min(max(ti, P[P_THETA_INT_MIN]), P[P_THETA_INT_MAX])
    S[S_THETA_INT] = ti
    dtheta_cmd = k_hdot * hdot_err + ti + cmd[CMD_PITCH_BIAS] * deg2rad
    dtheta_cmd = min(max(dtheta_cmd, P[P_DTHETA_MIN]), P[P_DTHETA_MAX])
    if S[S_HAS_THETA_REF] == 0.0:
        S[S_HAS_THETA_REF] = 1.0
        S[S_PREV_THETA_REF] = theta
    theta_ref = S[S_PREV_THETA_REF]
    theta_err = theta_ref + dtheta_cmd - theta
    y = S[S_THETA_TGT_Y]
    y += P[P_THETA_TGT_A] * ((theta_ref + dtheta_cmd) - y)
    S[S_THETA_TGT_Y] = y
    # _rate("theta_tgt", ...)
    rate = (y - S[S_PREV_THETA_TGT]) / dt if S[S_HAS_THETA_TGT] != 0.0 else 0.0
    S[S_HAS_THETA_TGT] = 1.0
    S[S_PREV_THETA_TGT] = y
    stick = _channel(P, S, theta_err, rate - meas[M_Q], P_PITCH_GAIN, S_PITCH_TRIM,
                     S_PITCH_LAG_Y, S_PITCH_DL_HEAD)
    # remnant (_remnant): the row of this call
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
    rem0 = n0 * c
    rem1 = n1 * c
    rem2 = n2 * c
    force_dist_lb = P[P_REM_FORCE] * rem0 + P[P_BIODYN] * meas[M_NZ]
    stick += force_dist_lb / P[P_STICK_LB_PER_IN] + P[P_REM_STICK] * rem1
    stick = min(max(stick, P[P_STICK_LO]), P[P_STICK_HI])

    # roll: track -> bank -> wheel
    phi = meas[M_PHI]
    phi_cmd_deg = cmd[CMD_PHI]
    track_cmd_deg = cmd[CMD_TRACK]
    has_phi_cmd = not math.isnan(phi_cmd_deg)
    if has_phi_cmd:
        phi_cmd = phi_cmd_deg * deg2rad
    elif not math.isnan(track_cmd_deg):
        psi_deg = meas[M_PSI] * P[P_RAD2DEG]
        seen = track_deg
        if math.isfinite(psi_deg) and math.isfinite(seen):
            d = _wrap_deg(seen - psi_deg)
            y = S[S_DRIFT_Y]
            if math.isnan(y):
                y = d
            y += P[P_DRIFT_A] * (d - y)
            S[S_DRIFT_Y] = y
            track = psi_deg + y
        elif math.isfinite(psi_deg):
            track = psi_deg
        else:
            track = seen
        err = _wrap_deg(track_cmd_deg - track) * deg2rad
        phi_cmd = P[P_K_TRACK] * err
    else:
        phi_cmd = 0.0
    lim = P[P_BANK_LIM]
    phi_cmd = min(max(phi_cmd, -lim), lim)
    if not has_phi_cmd:
        phi_prev = S[S_PREV_PHI_CMD] if S[S_HAS_PHI_CMD] != 0.0 else phi
        step = P[P_BANK_STEP]
        _lo = phi_prev - step
        _hi = phi_prev + step
        y = S[S_PHI_SMOOTH_Y]
        y += P[P_PHI_SMOOTH_A] * (phi_cmd - y)
        S[S_PHI_SMOOTH_Y] = y
        phi_cmd = min(max(y, _lo), _hi)
    else:
        S[S_PHI_SMOOTH_Y] = phi_cmd  # a deliberate bank: no smoothing after it
    S[S_HAS_PHI_CMD] = 1.0
    S[S_PREV_PHI_CMD] = phi_cmd
    phi_err = phi_cmd - phi
    y = S[S_PHI_TGT_Y]
    y += P[P_PHI_TGT_A] * (phi_cmd - y)
    S[S_PHI_TGT_Y] = y
    rate = (y - S[S_PREV_PHI_TGT]) / dt if S[S_HAS_PHI_TGT] != 0.0 else 0.0
    S[S_HAS_PHI_TGT] = 1.0
    S[S_PREV_PHI_TGT] = y
    wheel = _channel(P, S, phi_err, rate - meas[M_P], P_ROLL_GAIN, S_ROLL_TRIM, S_ROLL_LAG_Y,
                     S_ROLL_DL_HEAD)
    if not math.isnan(cmd[CMD_WHEEL]):
        wheel = cmd[CMD_WHEEL]
        S[S_ROLL_TRIM] = 0.0
    wheel += P[P_REM_WHEEL] * rem2 / P[P_WHEEL_FORCE_PER_DEG]
    wmax = P[P_WHEEL_MAX]
    wheel = min(max(wheel, -wmax), wmax)

    # pedals: centre the ball
    x = _delay(S, P[P_K_BETA] * meas[M_BETA] + P[P_PEDAL_PER_WHEEL] * wheel,
               int(P[P_PEDAL_DL_OFF]), int(P[P_PEDAL_DL_N]), S_PEDAL_DL_HEAD)
    y = S[S_PEDAL_LAG_Y]
    y += P[P_PEDAL_LAG_A] * (x - y)
    S[S_PEDAL_LAG_Y] = y
    pmax = P[P_PEDAL_MAX]
    pedal = min(max(y, -pmax), pmax)

    # throttle: airspeed loop, or the task's open-loop lever
    if math.isnan(cmd[CMD_THROTTLE]):
        vt = meas[M_VT]
        y = S[S_VT_SEEN_Y]
        y += P[P_VT_SEEN_A] * (vt - y)
        S[S_VT_SEEN_Y] = y
        v_err = cmd[CMD_VT] - y
        lim = P[P_V_INT_LIM]
        v_int = min(max(S[S_V_INT] + v_err * dt, -lim), lim)
        S[S_V_INT] = v_int
        band = P[P_BAND]
        v_prop = v_err - band if v_err > band else (v_err + band if v_err < -band else 0.0)
        dgamma = (hdot_cmd - S[S_HDOT_TRIM]) / max(vt, 50.0)
        dthr = (P[P_K_V] * v_prop + P[P_KI_V] * v_int
                + P[P_PFP_G] * dgamma * P[P_THR_PER_FPS2])
        auth = P[P_THR_AUTH]
        dthr = min(max(dthr, -auth), auth)
        thr_target = P[P_THR_TRIM] + dthr
        step = P[P_THR_STEP]
        _lo = S[S_THROTTLE_CMD] - step
        _hi = S[S_THROTTLE_CMD] + step
        thr_target = min(max(thr_target, _lo), _hi)
    else:
        thr_target = cmd[CMD_THROTTLE]
    thr_cmd = min(max(thr_target, 0.0), 1.0)
    S[S_THROTTLE_CMD] = thr_cmd
    y = S[S_THROTTLE_LAG_Y]
    y += P[P_THROTTLE_LAG_A] * (thr_cmd - y)
    S[S_THROTTLE_LAG_Y] = y

    rad2deg = P[P_RAD2DEG]
    sig[SIG_THETA_CMD] = (theta_ref + dtheta_cmd) * rad2deg
    sig[SIG_PHI_CMD] = phi_cmd * rad2deg
    sig[SIG_HDOT_CMD] = hdot_cmd
    sig[SIG_TRACK_CMD] = math.nan if math.isnan(track_cmd_deg) else _wrap_deg(track_cmd_deg)
    sig[SIG_REMNANT] = force_dist_lb
    inc[INC_STICK] = stick
    inc[INC_WHEEL] = wheel
    inc[INC_PEDAL] = pedal
    inc[INC_THROTTLE] = y
    inc[INC_STICK_LB] = stick * P[P_STICK_LB_PER_IN]
