"""The lateral model beside a run: what the host was made to fly like.

The response-feedback system makes the host's lateral-directional modes those
of the model; nothing in the loop computes the model's own response. CAL
checked the match the same way after the flights (seed 001, Sec. 3, on
Figures 15-19): "The responses were computed after the flight time histories
were obtained so that the input determined from the flight record could be
used for the computed responses." vsim does the same after a run, so the
report, the recording and the metrics show the lateral match beside the pitch
following:

- the model commands of every host step are replayed from the logged wheel
  and pedal through the law's own wheel path (CAL's aileron lag included,
  :meth:`vsim.vss.feedback.ResponseFeedback.replay_model_commands`);
- the gust the host felt (:data:`GUST_SIGNALS`, logged a frame from the host's
  ``gust()``: JSBSim's turbulence) drives the model too, as air-relative
  offsets (:func:`gust_inputs`): the aerodynamic columns act on ``beta +
  v_g/V``, and the moment rows on ``p + p_g`` and ``r + r_g``; the model's
  sideslip output is the air-relative one, ``beta + v_g/V``, as the host's
  vane and JSBSim's ``aero/beta-rad`` are;
- the target model (``law.target``, the C-5A Table III configuration or the
  Ryan 92 case) is stepped exactly (zero-order hold at the host step), from
  rest at the run start, when the law starts from rest too;
- ``model/<x>`` is the host's value at the run start plus the model's
  perturbation, and ``error/<x> = model/<x> - host/<x>``, for ``beta_deg``,
  ``p_deg_s``, ``r_deg_s`` and ``phi_deg``, sampled at the history's rows.

A run flown by the pilot model (the ILS approach) is closed loop: the pilot
steers the host, and a linear model with a divergent spiral (the C-5A's T2 is
22.6 s), fed the same wheel over minutes, drifts from it however well the modes
match. Its model is therefore flown in windows of :data:`CLOSED_LOOP_WINDOW_S`
(Part 60 2.d.4 judges the bank over 20 s): at each window's start the model is
put at the host's beta (less the gust's), p, r and phi, then flown open loop on
the logged inputs and gust; each window's error starts at zero. Its pilot also holds
the host's own trim, which moves with power and speed (the propellers' torque), with a
standing wheel and pedal the model airplane, trimmed at every power, does not need: the
runner passes them (``trim_inceptors``, from :mod:`vsim.host.trim_schedule`) and they
are subtracted before the replay.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np

from vsim.core.compiled import jit
from vsim.core.stepper import zoh_matrices
from vsim.core.units import DEG2RAD, RAD2DEG

#: compared quantities, in the order of the target's output rows (beta, p, r, phi)
LATERAL_SIGNALS = ("beta_deg", "p_deg_s", "r_deg_s", "phi_deg")
#: the gust the host felt, a sample a frame, as air-relative increments in body axes
#: (signs of vsim.sim.approach_linear: the aerodynamics act on beta + v_g/V, p + p_g,
#: r + r_g; vsim.host.jsbsim_host.Host.gust)
GUST_SIGNALS = ("gust/v_fps", "gust/p_deg_s", "gust/r_deg_s")
#: a closed-loop run's model restarts from the host's state this often, s (Part 60 App. A
#: Table A2A 2.d.4: the bank within 2 deg in 20 s)
CLOSED_LOOP_WINDOW_S = 20.0


def restart_frames(window_s: float, dt_frame_s: float) -> int:
    """Frames between a closed-loop model's restarts from the host (``window_s`` apart,
    to the nearest frame; at least one)."""
    return max(1, int(round(window_s / dt_frame_s)))


def _state_rows(C: np.ndarray) -> list[int]:
    """The states beta, p, r, phi are (the target's output rows pick one state each)."""
    rows = []
    for c in C:
        i = int(np.argmax(np.abs(c)))
        if c[i] != 1.0 or np.count_nonzero(c) != 1:
            raise ValueError("lateral target: an output of beta, p, r, phi is not one state")
        rows.append(i)
    return rows


def gust_inputs(target: Any) -> np.ndarray:
    """The target's input columns for the gust: beta_g = v_g/V (rad), p_g, r_g (rad/s).

    The sideslip column of ``A`` is all aerodynamic (Y_beta, L'_beta, N'_beta) and is
    taken whole. The rate columns also carry kinematics (``phi' = p + theta0 r``, the
    ``alpha0 p - r`` of the sideslip equation), so only their moment rows are taken:
    ``L'_p, N'_p`` and ``L'_r, N'_r``; the side force of a gust rate (Y_p, Y_r) is left out.

    Returns
    -------
    ndarray, shape (n_states, 3)
    """
    A = np.asarray(target.A, float)
    ib, ip, ir, _ = _state_rows(np.asarray(target.C, float))
    out = np.zeros((A.shape[0], 3))
    out[:, 0] = A[:, ib]
    for col, j in ((1, ip), (2, ir)):
        out[[ip, ir], col] = A[[ip, ir], j]
    return out


def _per_step(frames: np.ndarray, n_steps: int) -> np.ndarray:
    """A signal sampled at the frames' starts, at the middle of each host step.

    Linear between samples (the last frame holds its own): the replay knows the next
    frame's gust, which the host felt through the frame.
    """
    nxt = np.vstack([frames[1:], frames[-1:]])
    f = (np.arange(n_steps) + 0.5) / n_steps
    return (frames[:, None, :] + f[None, :, None] * (nxt - frames)[:, None, :]).reshape(
        -1, frames.shape[1])


def model_response(target: Any, u_steps: np.ndarray, n_steps: int, dt_s: float,
                   gust_steps: np.ndarray | None = None,
                   restarts: Mapping[int, np.ndarray] | None = None) -> np.ndarray:
    """The target's beta, p, r, phi at the start of every frame, from rest, rad.

    Parameters
    ----------
    target : TargetModel
        ``A``, ``B`` (columns delta_a_rad, delta_r_rad) and ``C`` (rows beta,
        p, r, phi) of :func:`vsim.vss.gain_design.target_model`.
    u_steps : ndarray, shape (n_frames * n_steps, 2)
        Model aileron and rudder of every host step, rad, held over the step.
    n_steps : int
        Host steps per frame.
    dt_s : float
        Host step, s.
    gust_steps : ndarray, shape (n_frames * n_steps, 3), optional
        The gust of every host step, held over it: ``v_g/V`` (rad), ``p_g``, ``r_g``
        (rad/s) through :func:`gust_inputs`. The returned beta is the model's own
        (inertial); the caller adds the gust's ``v_g/V`` for the air-relative one.
    restarts : mapping of int to ndarray, optional
        Frame index to the model's beta, p, r, phi there (rad, rad/s): the state is set
        to them (its other states to zero) before that frame's row is taken.

    Returns
    -------
    ndarray, shape (n_frames, 4)
        Row ``k`` is the response at ``k * n_steps * dt_s``: the inputs of the
        ``k`` frames before it, none of its own (the host row it is compared
        with was read before that frame's commands).
    """
    A, B, C = (np.asarray(m, float) for m in (target.A, target.B, target.C))
    if gust_steps is not None:
        B = np.hstack([B, gust_inputs(target)])
        u_steps = np.hstack([u_steps, gust_steps])
    ns, ni = B.shape
    phi, gam = zoh_matrices(A, B, dt_s)
    # a frame of n steps as one map: x' = phi^n x + sum_j phi^(n-1-j) gam u_j
    g = np.empty((n_steps, ns, ni))
    acc = gam
    for j in range(n_steps - 1, -1, -1):
        g[j] = acc
        acc = phi @ acc
    phi_n = np.linalg.matrix_power(phi, n_steps)
    n_frames = u_steps.shape[0] // n_steps
    # w[k] = sum_j g[j] @ u[k, j]: frame k's steps and inputs flattened into one axis
    # make the sum one BLAS product (an einsum over j took 20 times as long)
    u_frames = u_steps[: n_frames * n_steps].reshape(n_frames, n_steps * ni)
    w = u_frames @ g.transpose(0, 2, 1).reshape(n_steps * ni, ns)
    at = np.array(sorted(k for k in restarts or {} if 0 <= k < n_frames), dtype=np.int64)
    rows = np.array(_state_rows(C) if len(at) else [], dtype=np.int64)
    states = np.array([np.asarray(restarts[k], float) for k in at]).reshape(len(at), len(rows))
    return frame_states(phi_n, np.ascontiguousarray(w), at, states, rows) @ C.T


@jit
def frame_states(phi_n: np.ndarray, w: np.ndarray, at: np.ndarray, states: np.ndarray,
                 rows: np.ndarray) -> np.ndarray:
    """The model's state at the start of every frame, ``x' = phi_n x + w_k`` from rest.

    Parameters
    ----------
    phi_n : ndarray, shape (ns, ns)
        A frame's transition.
    w : ndarray, shape (n_frames, ns)
        Each frame's forced part.
    at : ndarray of int, increasing
        Frames where the state restarts: zero, but ``states[i]`` in ``rows``.
    states : ndarray, shape (len(at), len(rows))
    rows : ndarray of int

    Returns
    -------
    ndarray, shape (n_frames, ns)
        Row ``k``: the state before frame ``k``'s inputs.
    """
    n_frames, ns = w.shape
    xs = np.empty((n_frames, ns))
    x, nxt = np.zeros(ns), np.empty(ns)
    r = 0
    for k in range(n_frames):
        if r < len(at) and at[r] == k:
            x[:] = 0.0
            for i in range(len(rows)):
                x[rows[i]] = states[r, i]
            r += 1
        xs[k] = x
        for i in range(ns):
            acc = 0.0
            for j in range(ns):
                acc += phi_n[i, j] * x[j]
            nxt[i] = acc + w[k, i]
        x, nxt = nxt, x
    return xs
def reference_signals(signals: Mapping[str, np.ndarray], law: Any, n_steps: int,
                      dt_s: float, window_s: float | None = None,
                      trim_inceptors: tuple[np.ndarray, np.ndarray] | None = None
                      ) -> dict[str, np.ndarray]:
    """``model/<x>`` and ``error/<x>`` of the lateral quantities for a finished run.

    Parameters
    ----------
    signals : mapping
        The run's named signals: ``pilot/wheel_deg``, ``pilot/pedal_in`` and
        ``host/<x>`` for :data:`LATERAL_SIGNALS`, one sample per frame; with
        :data:`GUST_SIGNALS` and ``host/vt_fps``, the gust drives the model too.
    law : ResponseFeedback
        The run's lateral law, with its ``target``; it started the run at rest.
    n_steps, dt_s : int, float
        Host steps per frame; host step, s.
    window_s : float, optional
        Restart the model from the host's state every ``window_s`` (a closed-loop
        run, :data:`CLOSED_LOOP_WINDOW_S`); None: one flight from rest.
    trim_inceptors : (ndarray, ndarray), optional
        The wheel (deg) and pedal (in) of each row that hold the host's own trim there
        (:func:`vsim.sim.runner.trim_inceptors`): subtracted from the logged ones before
        the replay, since the model airplane, trimmed at every power, needs none.

    Returns
    -------
    dict of str to ndarray
        Eight signals, in the history's units (deg, deg/s); empty when the replayed
        model aileron is not the one the law logged (the law did not start at rest).
    """
    u = law.replay_model_commands(signals["pilot/wheel_deg"], signals["pilot/pedal_in"],
                                  n_steps)
    logged = signals.get("vss/delta_a_model_deg")
    if logged is not None and not np.allclose(u[::n_steps, 0] * RAD2DEG, logged, rtol=0.0,
                                              atol=1e-9):
        # a law that did not start the run at rest (reused without reset): the replay
        # would not be what the host was fed
        return {}
    if trim_inceptors is not None:
        wheel = np.asarray(signals["pilot/wheel_deg"], float) - trim_inceptors[0]
        pedal = np.asarray(signals["pilot/pedal_in"], float) - trim_inceptors[1]
        u = law.replay_model_commands(wheel, pedal, n_steps)
    n_frames = u.shape[0] // n_steps
    host = np.column_stack([np.asarray(signals[f"host/{n}"], float)[:n_frames]
                            for n in LATERAL_SIGNALS]).reshape(n_frames, len(LATERAL_SIGNALS))
    beta_g_deg = np.zeros(n_frames)  # the gust's air-relative sideslip, deg
    gust_steps = None
    if n_frames and all(k in signals for k in GUST_SIGNALS):
        vt = np.asarray(signals["host/vt_fps"], float)[:n_frames]
        gust = np.column_stack([np.asarray(signals[GUST_SIGNALS[0]], float)[:n_frames] / vt,
                                *(np.asarray(signals[k], float)[:n_frames] * DEG2RAD
                                  for k in GUST_SIGNALS[1:])])
        beta_g_deg = gust[:, 0] * RAD2DEG
        gust_steps = _per_step(gust, n_steps)
    # the perturbations' zero: the host at the run start, less the gust it felt then
    zero = host[0].copy() if n_frames else np.zeros(len(LATERAL_SIGNALS))
    if n_frames:
        zero[0] -= beta_g_deg[0]
    restarts = None
    if window_s and n_frames:
        every = restart_frames(window_s, n_steps * dt_s)
        own = host - zero
        own[:, 0] -= beta_g_deg  # the model's sideslip state is relative to the steady air
        restarts = {k: own[k] * DEG2RAD for k in range(every, n_frames, every)}
    y = model_response(law.target, u, n_steps, dt_s, gust_steps, restarts) * RAD2DEG
    y[:, 0] += beta_g_deg
    out: dict[str, np.ndarray] = {}
    for i, name in enumerate(LATERAL_SIGNALS):
        model = zero[i] + y[:, i]
        out[f"model/{name}"] = model
        out[f"error/{name}"] = model - host[:, i]
    return out


@runtime_checkable
class FollowsLateralModel(Protocol):
    """A lateral law that makes the host follow a lateral model airplane.

    ``target`` is the model (``control.StateSpace``, inputs model aileron and rudder,
    rad); ``replay_model_commands(wheel_deg, pedal_in, n_steps)`` gives the model's
    surface commands, one row a host step, for the logged inceptors.
    """

    target: Any

    def replay_model_commands(self, wheel_deg: Any, pedal_in: Any, n_steps: int
                              ) -> np.ndarray: ...


def why_no_reference(open_loop: bool, law: Any) -> str | None:
    """Why a run gets no lateral model comparison, or None when it does.

    Parameters
    ----------
    open_loop : bool
        The inceptors were scripted (no pilot model closing a loop on the host); a
        closed-loop run is compared in windows (:data:`CLOSED_LOOP_WINDOW_S`).
    law : object
        The run's lateral law.
    """
    del open_loop  # both are formed; the kind sets the windows (lateral_reference)
    if not isinstance(law, FollowsLateralModel) or law.target is None:
        return "no lateral model: the lateral law is not response feedback to a model"
    return None


def lateral_reference(signals: Mapping[str, np.ndarray], law: Any, open_loop: bool,
                      n_steps: int, dt_s: float,
                      trim_inceptors: tuple[np.ndarray, np.ndarray] | None = None
                      ) -> tuple[dict[str, np.ndarray], str]:
    """The lateral model signals a finished run gets, and the line its metadata keeps.

    Parameters
    ----------
    signals : mapping
        The run's named signals (:func:`reference_signals`); none when it logged no row.
    law : object
        The run's lateral law.
    open_loop : bool
        The inceptors were scripted: one flight of the model from rest; otherwise
        (the pilot model flies the host) windows of :data:`CLOSED_LOOP_WINDOW_S`.
    n_steps, dt_s : int, float
        Host steps per frame; host step, s.
    trim_inceptors : (ndarray, ndarray), optional
        The wheel and pedal holding the host's trim at each row (:func:`reference_signals`).

    Returns
    -------
    (signals, note)
        :func:`reference_signals` (empty when none is formed) and, for
        ``RunMeta.lateral_reference``, the target it was formed for or why not.
    """
    why = why_no_reference(open_loop, law)
    if why is not None:
        return {}, why
    if not len(signals.get("pilot/wheel_deg", ())):
        return {}, "not formed: the run logged no row"
    window = None if open_loop else CLOSED_LOOP_WINDOW_S
    out = reference_signals(signals, law, n_steps, dt_s, window, trim_inceptors)
    if not out:
        return {}, "not formed: the lateral law did not start the run at rest"
    gust = ("and the gust the host felt" if all(k in signals for k in GUST_SIGNALS)
            else "in calm air (the host logs no gust)")
    how = ("" if open_loop else
           f"; closed loop (the pilot flies the host), so restarted from the host's state "
           f"every {CLOSED_LOOP_WINDOW_S:g} s")
    if trim_inceptors is not None:
        w = np.asarray(trim_inceptors[0], float)
        how += (f"; the wheel and pedal less the host's trim at its throttle and airspeed "
                f"(wheel {w.min():.1f} to {w.max():.1f} deg)")
    return out, f"target {law.target.config}, driven by the replayed model commands {gust}{how}"
