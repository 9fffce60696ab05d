"""The lateral model beside an open-loop run: what the host was made to fly like.

The response-feedback system makes the host's lateral-directional modes those
of the model; nothing in the loop computes the model's own response. CAL
checked the match the same way after the flights (seed 001, Sec. 3, on
Figures 15-19): "The responses were computed after the flight time histories
were obtained so that the input determined from the flight record could be
used for the computed responses." vsim does the same after a run whose
inceptors are scripted, so the report, the recording and the metrics show the
lateral match beside the pitch following:

- the model commands of every host step are replayed from the logged wheel
  and pedal through the law's own wheel path (CAL's aileron lag included,
  :meth:`vsim.vss.feedback.ResponseFeedback.replay_model_commands`);
- the target model (``law.target``, the C-5A Table III configuration or the
  Ryan 92 case) is stepped exactly (zero-order hold at the host step), from
  rest at the run start, when the law starts from rest too;
- ``model/<x>`` is the host's value at the run start plus the model's
  perturbation, and ``error/<x> = model/<x> - host/<x>``, for ``beta_deg``,
  ``p_deg_s``, ``r_deg_s`` and ``phi_deg``, sampled at the history's rows.

A run flown by the pilot model is closed loop: the pilot steers the host, and
the model, fed the same wheel but seeing none of the host's gusts or of its
own divergent spiral corrected, drifts away from it within seconds. No
comparison is formed for such runs (``RunMeta.lateral_reference`` says why);
the calm-air lateral scenarios (scenarios/lat_fig*.toml) are the evidence.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np

from vsim.core.stepper import zoh_matrices
from vsim.core.units import RAD2DEG

#: compared quantities, in the order of the target's output rows (beta, p, r, phi)
LATERAL_SIGNALS = ("beta_deg", "p_deg_s", "r_deg_s", "phi_deg")


def model_response(target: Any, u_steps: np.ndarray, n_steps: int, dt_s: float) -> np.ndarray:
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

    Returns
    -------
    ndarray, shape (n_frames, 4)
        Row ``k`` is the response at ``k * n_steps * dt_s``: the inputs of the
        ``k`` frames before it, none of its own (the host row it is compared
        with was read before that frame's commands).
    """
    A, B, C = (np.asarray(m, float) for m in (target.A, target.B, target.C))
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
    w = np.einsum("jsi,kji->ks", g, u_steps[: n_frames * n_steps].reshape(n_frames, n_steps, ni))
    x = np.zeros(ns)
    xs = np.empty((n_frames, ns))
    for k in range(n_frames):
        xs[k] = x
        x = phi_n @ x + w[k]
    return xs @ C.T


def reference_signals(signals: Mapping[str, np.ndarray], law: Any, n_steps: int,
                      dt_s: float) -> dict[str, np.ndarray]:
    """``model/<x>`` and ``error/<x>`` of the lateral quantities for a finished run.

    Parameters
    ----------
    signals : mapping
        The run's named signals: ``pilot/wheel_deg``, ``pilot/pedal_in`` and
        ``host/<x>`` for :data:`LATERAL_SIGNALS`, one sample per frame.
    law : ResponseFeedback
        The run's lateral law, with its ``target``; it started the run at rest.
    n_steps, dt_s : int, float
        Host steps per frame; host step, s.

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
    y = model_response(law.target, u, n_steps, dt_s) * RAD2DEG
    out: dict[str, np.ndarray] = {}
    for i, name in enumerate(LATERAL_SIGNALS):
        host = np.asarray(signals[f"host/{name}"], float)
        model = host[0] + y[:, i] if host.size else y[:, i]
        out[f"model/{name}"] = model
        out[f"error/{name}"] = model - host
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
        The inceptors were scripted (no pilot model closing a loop on the host).
    law : object
        The run's lateral law.
    """
    if not isinstance(law, FollowsLateralModel) or law.target is None:
        return "no lateral model: the lateral law is not response feedback to a model"
    if not open_loop:
        return ("not formed: the pilot model flies the host closed loop, so the model, fed the "
                "same wheel without the host's gusts, drifts from it (see the lat_fig scenarios)")
    return None


def lateral_reference(signals: Mapping[str, np.ndarray], law: Any, open_loop: bool,
                      n_steps: int, dt_s: float) -> tuple[dict[str, np.ndarray], str]:
    """The lateral model signals a finished run gets, and the line its metadata keeps.

    Parameters
    ----------
    signals : mapping
        The run's named signals (:func:`reference_signals`); none when it logged no row.
    law : object
        The run's lateral law.
    open_loop : bool
        The inceptors were scripted.
    n_steps, dt_s : int, float
        Host steps per frame; host step, s.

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
    out = reference_signals(signals, law, n_steps, dt_s)
    if not out:
        return {}, "not formed: the lateral law did not start the run at rest"
    return out, f"target {law.target.config}, driven by the replayed model commands"
