"""The loop's pieces outside the kernels: the analog computer, the setup, the frame's checks.

:func:`vsim.sim.runner.run` flies a :class:`Setup` built by
:func:`vsim.sim.runner.prepare` on the one loop (:mod:`vsim.sim.kernels.loop`), which
multiplies the analog computer's frame product and words its stops with the messages here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vsim.core.run_meta import RunMeta
from vsim.core.statespace import StateSpace
from vsim.core.units import G_FPS2, G_SEED_FPS2, RAD2DEG
from vsim.vss.feel import ElevatorFeel
from vsim.vss.following import PitchFollowingLaw

# ------------------------------------------------------------------ the analog computer

MODEL_OUTPUTS = ("theta_rad", "q_rad_s", "n_z_g", "alpha_rad", "gamma_rad", "h_dot_fps", "dV_fps")
#: The analog computer's outputs after :data:`MODEL_OUTPUTS`: the model's thrust
#: acceleration, the six_dof mode's direct-lift and throttle feedforward (zero in pitch
#: mode) and the elevator feedforward (last: the inner loop's per-step row).
COMPUTER_EXTRA = ("thrust_accel_fps2", "dlc_ff_rad", "throttle_ff", "elevator_ff_rad")
#: The model's (dV, alpha, theta, q) among MODEL_OUTPUTS: the explicit inverse's state
_EXPLICIT_STATE = tuple(MODEL_OUTPUTS.index(n) for n in ("dV_fps", "alpha_rad", "theta_rad",
                                                          "q_rad_s"))


#: States of a host linearization that are the airframe's or a surface servo's; what is
#: left are the engine (thrust-lag) states.
AIRFRAME_STATES = (
    "vt_fps", "dV_fps", "alpha_rad", "theta_rad", "q_rad_s", "h_ft", "beta_rad", "phi_rad",
    "p_rad_s", "r_rad_s", "psi_rad", "elevator_rad", "aileron_rad", "rudder_rad",
)


def throttle_thrust_filter(host_lin: Any) -> StateSpace:
    """The host's thrust increment per throttle increment with the airframe held still, lbf.

    Seed 001, Appendix I Note: the model's thrust acceleration is
    ``Delta T_B26 / m_B26`` with ``Delta T_B26 = (dT/d delta_T)_B26 Delta delta_T``:
    the thrust the pilot commands with the throttle, not the thrust change that
    comes with the host's own speed changes (the model's D_V already holds the
    C-5A's dT/dV). Built from the linearization's engine states (all states but
    :data:`AIRFRAME_STATES`), its ``throttle`` input and ``thrust_lbf`` output.
    """
    from vsim.core.errors import DesignError

    if "throttle" not in host_lin.input_labels or "thrust_lbf" not in host_lin.output_labels:
        raise DesignError(
            "throttle path: host linearization needs input 'throttle' and output 'thrust_lbf'; "
            f"has inputs {host_lin.input_labels}, outputs {host_lin.output_labels}"
        )
    j = host_lin.input_labels.index("throttle")
    k = host_lin.output_labels.index("thrust_lbf")
    eng = [i for i, n in enumerate(host_lin.state_labels) if n not in AIRFRAME_STATES]
    A = np.asarray(host_lin.A)[np.ix_(eng, eng)]
    B = np.asarray(host_lin.B)[eng][:, [j]]
    C = np.asarray(host_lin.C)[[k]][:, eng]
    D = np.asarray(host_lin.D)[[k]][:, [j]]
    return StateSpace(A, B, C, D, inputs=("throttle",), outputs=("thrust_lbf",))


class AnalogComputer:
    """The analog computer: C-5A model, throttle-to-thrust path and feedforward, fused.

    One linear system with exact ZOH at the host step
    (:func:`vsim.core.stepper.zoh_matrices`): states = engine filter, model,
    feedforward; inputs ``u = [model elevator (rad), host throttle increment]``;
    outputs = :data:`MODEL_OUTPUTS`, the model's thrust acceleration
    (throttle-commanded host thrust / host mass, ft/s^2) and the feedforward
    elevator (rad). :meth:`frame` solves a whole outer frame of host steps
    with the input held in one product. Perturbations about the engage
    condition; :meth:`reset` at engage.

    Parameters
    ----------
    model : ct.StateSpace
        C-5A model (inputs ``delta_e_rad``, ``thrust_accel_fps2``).
    engine : ct.StateSpace
        :func:`throttle_thrust_filter` of the host (throttle -> lbf).
    feedforward : ct.StateSpace or None
        :func:`vsim.vss.following.design_feedforward` (inputs elevator, thrust
        acceleration, host throttle), or None.
    mass_slug : float
        Host mass.
    dt_s : float
        Step, s.
    explicit : vsim.vss.six_dof_law.ExplicitInverse, optional
        The six_dof mode's explicit feedforward (then ``feedforward`` is None): the
        elevator, direct-lift and throttle commands ``B_eff^-1 (x_dot_m - A_eff x_m)``
        with each command's lead, from the model's state and derivative.
    air_vt_fps : float, optional
        The host's trim airspeed, ft/s, to fly the model in the host's air and bank
        (six_dof, docs/six_dof.md): three more inputs, the host's gust ``u_g`` (ft/s)
        and ``alpha_g = w_g/V`` (rad) on the model's aerodynamic columns
        (:func:`gust_columns`), and the bank's load factor ``1/cos(phi) - 1`` on its
        alpha-dot as gravity (``g/V`` per unit: a wings-level model in the host's bank).
        Its alpha, gamma, n_z and dV outputs are then the air-relative ones the host's
        vane and airspeed read; the explicit feedforward takes off the host's own
        gust response and bank. None (pitch mode): two inputs.
    """

    def __init__(
        self, model: Any, engine: Any, feedforward: Any, mass_slug: float, dt_s: float,
        explicit: Any = None, air_vt_fps: float | None = None,
    ) -> None:
        from vsim.core.stepper import zoh_matrices

        Ae, Be, Ce, De = (np.atleast_2d(np.asarray(m, float)) for m in
                          (engine.A, engine.B, engine.C, engine.D))
        Am, Bm, Cm, Dm = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))
        ne, nm = Ae.shape[0] if engine.nstates else 0, Am.shape[0]
        je, jt = model.find_input("delta_e_rad"), model.find_input("thrust_accel_fps2")
        # thrust acceleration = Cta x_e + Dta u (u = [de, dthr])
        Cta = np.zeros(ne + nm)
        Cta[:ne] = (Ce[0, :ne] if ne else 0.0) / mass_slug
        Dta = np.array([0.0, De[0, 0] / mass_slug])
        if feedforward is not None:
            Af, Bf, Cf, Df = (np.atleast_2d(np.asarray(m, float)) for m in
                              (feedforward.A, feedforward.B, feedforward.C, feedforward.D))
            nf = feedforward.nstates
        else:
            nf = 0
        n = ne + nm + nf
        A = np.zeros((n, n))
        B = np.zeros((n, 2))
        if ne:
            A[:ne, :ne] = Ae
            B[:ne, 1] = Be[:, 0]
        sm = slice(ne, ne + nm)
        A[sm, sm] = Am
        A[sm, : ne + nm] += np.outer(Bm[:, jt], Cta)
        B[sm, 0] = Bm[:, je]
        B[sm] += np.outer(Bm[:, jt], Dta)
        rows = [idx for idx in (model.output_labels.index(o) for o in MODEL_OUTPUTS)]
        C = np.zeros((len(MODEL_OUTPUTS) + len(COMPUTER_EXTRA), n))
        D = np.zeros((len(MODEL_OUTPUTS) + len(COMPUTER_EXTRA), 2))
        C[: len(rows), sm] = Cm[rows]
        C[: len(rows), : ne + nm] += np.outer(Dm[rows, jt], Cta)
        D[: len(rows), 0] = Dm[rows, je]
        D[: len(rows)] += np.outer(Dm[rows, jt], Dta)
        C[len(rows), : ne + nm] = Cta
        D[len(rows)] = Dta
        if nf:
            # feedforward inputs: (de, thrust accel, dthr)
            sf = slice(ne + nm, n)
            A[sf, sf] = Af
            A[sf, : ne + nm] += np.outer(Bf[:, 1], Cta)
            B[sf, 0] = Bf[:, 0]
            B[sf] += np.outer(Bf[:, 1], Dta)
            B[sf, 1] += Bf[:, 2]
            C[-1, sf] = Cf[0]
            C[-1, : ne + nm] += Df[0, 1] * Cta
            D[-1] = [Df[0, 0] + Df[0, 1] * Dta[0], Df[0, 2] + Df[0, 1] * Dta[1]]
        #: the explicit feedforward's lead on the input's own change, (elevator, dlc,
        #: throttle) x (model elevator, host throttle): ``tau Ku`` (the loop applies it
        #: to each frame's input step, which the held input's rows cannot see)
        self.explicit_input_lead = np.zeros((3, 2))
        n_lead = 2  # the pilot's inputs; the gust and the bank are not led
        if air_vt_fps is not None:
            B, D = _gust_inputs(model, A, B, C, D, sm, rows)
            B, D = _turn_input(model, B, D, sm, G_FPS2 / air_vt_fps)
        self._turn_g_over_v = G_FPS2 / air_vt_fps if air_vt_fps is not None else 0.0
        if explicit is not None:
            self.explicit_input_lead = _explicit_rows(A, B, C, D, explicit,
                                                      self._turn_g_over_v)[:, :n_lead]
        self.n_inputs = B.shape[1]
        self.Phi, self.Gamma = zoh_matrices(A, B, dt_s)
        self.C, self.D = C, D
        self._ny = C.shape[0]
        self._n_frame = 0
        self._x_next: np.ndarray | None = None
        self.x = np.zeros(n)
        self._xu = np.zeros(n + self.n_inputs)  # [state; input], refilled every frame

    def _frame_matrix(self, n_steps: int) -> None:
        """One product for a frame of ``n_steps`` with the input held (exact ZOH).

        Rows: every output at the frame's first step; theta, q and the
        feedforward elevator at each of its steps (what the inner loop needs);
        the state after the frame. With ``x_j = Phi^j x + G_j u``,
        ``G_j = sum_{i<j} Phi^i Gamma``, the rows are ``[C Phi^j, C G_j + D]``.
        """
        Phi, Gam, C, D = self.Phi, self.Gamma, self.C, self.D
        nx = Phi.shape[0]
        inner = [0, 1, self._ny - 1]  # theta_rad, q_rad_s, elevator_ff_rad
        blocks = [np.hstack([C, D])]
        P, G = np.eye(nx), np.zeros_like(Gam)
        per_step = []
        for _ in range(n_steps):
            per_step.append(np.hstack([C[inner] @ P, C[inner] @ G + D[inner]]))
            G = Phi @ G + Gam
            P = Phi @ P
        # theta rows for every step, then q rows, then feedforward rows
        blocks += [np.vstack([r[i] for r in per_step]) for i in range(3)]
        blocks.append(np.hstack([P, G]))
        self._F = np.vstack(blocks)
        self._n_frame = n_steps

    def frame_product(self, n_steps: int) -> tuple[np.ndarray, int]:
        """The matrix :meth:`frame` multiplies ``[x; u]`` by, and how many outputs lead it.

        Rows: the ``ny`` outputs at the frame's first step, then theta, q and the
        feedforward elevator at each of its ``n_steps`` steps, then the state after
        it (what the compiled loop, :mod:`vsim.sim.kernels.loop`, multiplies itself).
        """
        if n_steps != self._n_frame:
            self._frame_matrix(n_steps)
        return self._F, self._ny

    def frame(
        self, u: np.ndarray, n_steps: int
    ) -> tuple[list[float], list[float], list[float], list[float]]:
        """Outputs for a frame of ``n_steps`` host steps with ``u`` held.

        Returns
        -------
        (y0, theta_rad, q_rad_s, elevator_ff_rad)
            ``y0`` = ``[MODEL_OUTPUTS..., thrust_accel_fps2, elevator_ff_rad]`` at
            the frame's first step; then the inner loop's three signals at each
            step of the frame (lists of ``n_steps``). :meth:`advance` moves the
            state to the frame's end.
        """
        if n_steps != self._n_frame:
            self._frame_matrix(n_steps)
        nx, ny, n = self.x.shape[0], self._ny, n_steps
        xu = self._xu
        xu[:nx] = self.x
        xu[nx:] = u
        r = self._F @ xu
        self._x_next = r[ny + 3 * n:]
        y = r[:ny + 3 * n].tolist()
        return (y[:ny], y[ny:ny + n], y[ny + n:ny + 2 * n], y[ny + 2 * n:])

    def advance(self) -> None:
        """The state at the end of the frame :meth:`frame` last computed."""
        if self._x_next is not None:
            self.x = self._x_next
            self._x_next = None

    def reset(self) -> None:
        self.x = np.zeros_like(self.x)
        self._x_next = None


def gust_columns(A: np.ndarray, i_v: int, i_alpha: int) -> np.ndarray:
    """An airplane's derivatives per air-relative gust ``(u_g ft/s, alpha_g rad)``.

    The aerodynamic columns of its state matrix (``dV`` and ``alpha``), less gravity's
    share of the speed equation's alpha column (+g, from ``gamma = theta - alpha``: a
    gust tilts the air, not the flight path), as vsim.sim.approach_linear's models
    take the gust. ``cos(gamma_0)`` of gravity's share is taken as 1 (0.14 % at -3 deg).
    """
    cols = np.asarray(A, float)[:, [i_v, i_alpha]].copy()
    cols[i_v, 1] -= G_SEED_FPS2
    return cols


def _gust_inputs(model: Any, A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                 sm: slice, rows: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """``B``, ``D`` with the gust's two inputs (u_g ft/s, alpha_g rad) appended.

    The model's states stay inertial; its outputs are what the host's sensors read in
    the same air: ``dV + u_g``, ``alpha + alpha_g``, and n_z from the air-relative
    (dV, alpha). Theta, q, gamma and h-dot take no gust: the host's ``gamma_rad``
    (JSBSim's ``flight-path/gamma-rad``) and h-dot are over the ground, and the
    model's are compared with them (the direct-lift loop's flight path through the air,
    ``gamma - alpha_g``, is formed in the loop, vsim.sim.kernels.loop).
    """
    iv, ia = model.find_state("dV_fps"), model.find_state("alpha_rad")
    Am, Cm = np.asarray(model.A, float), np.asarray(model.C, float)
    Bg = np.zeros((A.shape[0], 2))
    Bg[sm] = gust_columns(Am, iv, ia)
    Dg = np.zeros((C.shape[0], 2))
    Dg[: len(rows)] = Cm[rows][:, [iv, ia]]  # outputs of the air-relative (dV, alpha)
    for name in ("theta_rad", "q_rad_s", "gamma_rad", "h_dot_fps"):  # inertial: no gust
        Dg[MODEL_OUTPUTS.index(name)] = 0.0
    return np.hstack([B, Bg]), np.hstack([D, Dg])


def _turn_input(model: Any, B: np.ndarray, D: np.ndarray, sm: slice, g_over_v: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """``B``, ``D`` with the bank's input appended: ``n_turn = 1/cos(phi) - 1``.

    A banked airplane's lift holds its flight path only past ``1/cos(phi)``: its
    gamma-dot is ``(g/V)(Delta n_z - n_turn)`` to first order, so ``alpha-dot`` (with
    theta-dot = q) gains ``(g/V) n_turn``. The wings-level C-5A model so flies the
    host's bank: the pilot's pull for the turn raises both airplanes' n_z by
    ``n_turn`` and neither climbs, and the flap is not asked to cancel the turn.
    (The share in q-dot through ``M_alpha-dot`` is left out.)
    """
    ia = model.find_state("alpha_rad")
    Bt = np.zeros((B.shape[0], 1))
    Bt[sm.start + ia, 0] = g_over_v
    return np.hstack([B, Bt]), np.hstack([D, np.zeros((D.shape[0], 1))])


def _explicit_rows(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                   explicit: Any, turn_g_over_v: float = 0.0) -> np.ndarray:
    """The explicit feedforward's rows into ``C``, ``D`` (the last three outputs).

    ``u_ff = B_eff^-1 (x_dot_m - A_eff x_m)``, ``x_m`` the model's (dV, alpha, theta,
    q) = ``Cy x + Dy u`` and its derivative ``Cy (A x + B u)`` (the input held over the
    step), each command led by its lag: ``u_ff + tau d/dt u_ff`` with
    ``d/dt u_ff = Kx (A x + B u)``. Returns ``tau Ku``: the lead's share of the input's
    own rate, ``tau Ku u-dot``, which the loop adds for each frame's step of the input.
    (A lead of the hold's half step as well measured no better on the linear stand-in:
    n_z error of a case 6 doublet 0.0109 g with it, 0.0107 g without.)
    """
    Cy, Dy = C[list(_EXPLICIT_STATE)], D[list(_EXPLICIT_STATE)].copy()
    dCy = Cy[[0, 1, 3]]  # dV-dot, alpha-dot, q-dot
    Kx = explicit.b_inv @ (dCy @ A - explicit.a_eff @ Cy)
    if B.shape[1] > 2:
        # the model's state is inertial (its air-relative outputs' gust part left out),
        # and the host's own gust response is taken off: the flap and throttle make
        # only the difference of the two airplanes' gust responses
        Dy[:, 2:] = 0.0
    Ku = explicit.b_inv @ (dCy @ B - explicit.a_eff @ Dy)
    if B.shape[1] > 2:
        Ku[:, 2:4] -= explicit.b_inv @ gust_columns(explicit.a_eff, 0, 1)
        # the host feels the bank's gravity in its alpha-dot as the model does
        Ku[:, 4] -= explicit.b_inv @ np.array([0.0, turn_g_over_v, 0.0])
    tau = np.asarray(explicit.lead_s, float)[:, None]
    Kx_led, Ku_led = Kx + tau * (Kx @ A), Ku + tau * (Kx @ B)
    ny = C.shape[0]
    for row, k in ((ny - 1, 0), (ny - 3, 1), (ny - 2, 2)):  # elevator, dlc, throttle
        C[row], D[row] = Kx_led[k], Ku_led[k]
    return tau * Ku


@dataclass
class Setup:
    """Everything the loop needs, built before it starts (errors here are the user's)."""

    host: Any
    trim: Any
    model: Any
    feel: ElevatorFeel
    law: PitchFollowingLaw
    gains: Any
    engine: Any
    feedforward: Any
    lateral: Any
    pilot: Any
    dt_s: float
    meta: RunMeta
    frame_steps: int = 1
    #: the host's wings-level trim over throttle and airspeed, for the lateral match of a
    #: closed-loop run (vsim.host.trim_schedule); None: none measured
    lateral_trim: Any = None
    #: the six_dof mode's design (vsim.vss.six_dof_law.SixDofDesign); None: pitch mode
    six_dof: Any = None
    #: pitch mode's explicit lateral follower, aileron and rudder
    #: (vsim.vss.lateral_follow.LateralFollowDesign, ``[vss] lateral = "explicit"``);
    #: None: the response feedback flies alone (six_dof's follower is ``six_dof.lateral``)
    lateral_follow: Any = None


#: Per-step scalars the loop stores raw (beside the host measurements and the computer
#: outputs); the named signals are formed from them after the loop, vectorized.
RAW = (
    "stick_in", "stick_lb", "wheel_deg", "pedal_in", "throttle", "pitch_trim_deg",
    "computer_elevator_deg", "elevator_cmd_rad", "aileron_cmd_rad", "rudder_cmd_rad",
    "engaged", "ff_rad", "fb_rad", "i_rad", "model_elevator_rad", "host_throttle",
    "theta0_rad", "alpha0_rad", "gamma0_rad", "vt0_fps", "hdot0_fps",
)


#: The leading measurements every host provides, checked for finiteness each frame.
N_FINITE = 21

#: Largest absolute analog-computer state a run goes on with: a model that diverges
#: (an unstable target, an overflow to 1e300) is no flight, and its run stops there.
MODEL_STATE_LIMIT = 1e6


#: ``h_agl_ft`` (the CG's) at or below which the host has flown into the ground. Not the
#: gear's height: the wing-down pass's low approach brushes its wheels (CG 7.21 ft, gear
#: 7.5 ft EST) after the flare's planned disengage, and that is the safety pilot's flight.
GROUND_FLOOR_FT = 0.0


def ground_contact(t_s: float, h_agl_ft: float, floor_ft: float) -> str:
    """The ground-contact failure at ``t_s`` ("" while ``h_agl_ft`` is above ``floor_ft``)."""
    if h_agl_ft > floor_ft:
        return ""
    return (f"ground contact at t = {t_s:.3f} s: {h_agl_ft:.1f} ft above ground "
            f"(on the ground at {floor_ft:g} ft)")


def model_state_fault(t_s: float, x_max: float, theta_rad: float) -> str:
    """Why the analog computer's model cannot fly on ("" if it can), in words.

    Parameters
    ----------
    t_s : float
        Frame time, s.
    x_max : float
        Largest absolute state of the analog computer at the frame's start.
    theta_rad : float
        The model's pitch attitude then (engage value + perturbation), rad.
    """
    if not (math.isfinite(x_max) and math.isfinite(theta_rad)):
        return f"model state not finite at t = {t_s:.3f} s"
    if x_max > MODEL_STATE_LIMIT:
        return (f"model state diverged at t = {t_s:.3f} s: |x| = {x_max:.3g} > "
                f"{MODEL_STATE_LIMIT:g}")
    if abs(theta_rad) > math.pi:
        return (f"model theta {theta_rad * RAD2DEG:.1f} deg beyond +/-180 deg at "
                f"t = {t_s:.3f} s")
    return ""


