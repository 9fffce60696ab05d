"""Explicit lateral model following: aileron, rudder and, with panels, side force.

The ``six_dof`` mode's lateral law by default (``[vss] lateral = "explicit"``,
docs/six_dof.md), after the Calspan/USAF TIFS, and the pitch mode's on a host without
side force when asked (``[vss] lateral = "explicit"``, docs/lateral_vss.md): with two
commands (:data:`TWO_COMMANDS`) the inverse is the 2 x 2 of the p-dot and r-dot rows
over aileron and rudder, and beta follows from the host's own side-force equation
(its Y_beta and its alpha0 kinematics, not the model's). The lateral target (beta, p, r, phi)
runs in the loop, every host step, from the same wheel path the response feedback
uses (CAL's aileron lag, :func:`vsim.vss.feedback_law.lat_frame`) and the gust the
host feels (as :func:`vsim.targets.lateral_reference.gust_inputs` forms it); the three
controls are

``u = B_eff^-1 (x_dot_m - A_eff x_m - G_h g - A_q q) + tau u_ff-dot + K e``

* ``A_eff``, ``B_eff``: the host's lateral linearization (``Host.linearize()``) with
  the aileron, rudder and side-force servos residualized (:func:`lateral_inverse`):
  rows beta-dot, p-dot, r-dot (rad/s, rad/s^2), columns beta, p, r, phi; ``B_eff``
  the three commands' columns (aileron, rudder, side force, rad): square;
* ``x_dot_m``: the model's own derivatives (its state, its surfaces, its gust);
  ``G_h g`` the host's own response to that gust (its ``A_eff`` columns) and
  ``A_q q`` its pitch-rate coupling (the propellers' gyroscopics), both taken off so
  the controls make only the difference of the two airplanes;
* ``tau``: each command's servo lag (the first moment of its residualized path, as
  :func:`vsim.vss.six_dof_law.explicit_inverse`), led exactly since ``x_dot_m`` is
  known: ``u_ff-dot = K_x x_dot_m``;
* ``K e``: feedback of the following errors ``e = (beta, p, r, phi)_model - host``,
  gains by LQR on the host's ``(A_eff, B_eff)`` with Bryson's weights
  (:func:`design_lateral_follower`), checked stable on the whole host with its servos
  and the loops' delays (1.5 host steps for aileron and rudder, 1.5 frames for the
  side force, which is commanded at the outer frame as the direct lift is).

Why explicit following here and not response feedback plus force following: response
feedback can give the host the model's modes, never the model's response to the
pilot's own wheel history in a closed loop (docs/lateral_vss.md: beta keeps a residue,
and the spiral diverges apart over minutes), and the lateral model was then formed
only after the run (:mod:`vsim.targets.lateral_reference`); with side force the
host's three lateral force and moment equations can all be set, so the inverse is
square and exact for a linear host, as TIFS's explicit model following was
(docs/host.md says what public TIFS material was found).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from vsim.core.compiled import jit
from vsim.core.errors import DesignError
from vsim.core.stepper import zoh_matrices
from vsim.targets.lateral_reference import gust_inputs

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

#: the host's lateral states the follower compares, in the target's output order
HOST_STATES = ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad")
#: the commands the inverse solves for, in this order
COMMANDS = ("aileron_cmd_rad", "rudder_cmd_rad", "sideforce_cmd_rad")
#: a host without side force (the classic B26): aileron and rudder set p-dot and r-dot
TWO_COMMANDS = COMMANDS[:2]
#: Bryson's weights of the feedback design: the errors and commands that cost alike
#: (beta rad, p rad/s, r rad/s, phi rad; aileron, rudder, side force rad). The errors
#: are a quarter of Part 60's roll bars (2 deg/s, 2 deg); the commands a fifth of
#: the host's travels (B26 aileron 20 deg, rudder 25, panels 25): the gains stay
#: under the servos' and the delays' bandwidth (the stability check below).
ERROR_SCALE = (math.radians(0.5), math.radians(0.5), math.radians(0.5), math.radians(0.5))
COMMAND_SCALE = (math.radians(4.0), math.radians(5.0), math.radians(5.0))
#: Most model states the compiled step holds (the C-5A's five: beta, p, r, phi, psi).
NX_MAX = 8
#: the model's inputs a step: model aileron and rudder (rad), gust beta_g, p_g, r_g
NW = 5

# The law's parameters P ...
LF_P_NX = 0
LF_P_AIL_TRIM = 1  # rad
LF_P_RUD_TRIM = 2
LF_P_AIL_LIM = 3  # host authority about trim, rad
LF_P_RUD_LIM = 4
LF_P_ROWS = 5  # 4: the model states that are beta, p, r, phi
LF_P_PHI = 9  # NX_MAX^2: the model's ZOH Phi at the host step (row-major, nx x nx used)
LF_P_GAM = LF_P_PHI + NX_MAX * NX_MAX  # NX_MAX x NW: its Gamma
LF_P_KX = LF_P_GAM + NX_MAX * NW  # 3 x NX_MAX: feedforward (lead included) per model state
LF_P_KW = LF_P_KX + 3 * NX_MAX  # 3 x NW: per model input
LF_P_KQ = LF_P_KW + 3 * NW  # 3: per host pitch rate (its coupling), rad per rad/s
LF_P_KE = LF_P_KQ + 3  # 3 x 4: feedback per error (beta, p, r, phi)
LF_P_KWD = LF_P_KE + 12  # 3 x 2: lead per model surface's change over a step (rad per rad)
LF_P_SIZE = LF_P_KWD + 6
# ... its state S ...
LF_S_X = 0  # NX_MAX: the model's state
LF_S_GUST = NX_MAX  # 3: the gust this frame, beta_g (rad), p_g, r_g (rad/s)
LF_S_REF = LF_S_GUST + 3  # 4: the host's beta, p, r, phi at engage
LF_S_Q0 = LF_S_REF + 4  # the host's q at engage
LF_S_W_PREV = LF_S_Q0 + 1  # 2: the model aileron and rudder a step ago, rad (NaN: none)
LF_S_SIG = LF_S_W_PREV + 2
#: the follower's logged signals: the model (absolute, as the lateral reference's
#: ``model/``; beta air-relative, as the host's vane), then its feedforward
SIGNAL_NAMES = (
    "model/beta_deg", "model/p_deg_s", "model/r_deg_s", "model/phi_deg",
    "vss/aileron_follow_ff_deg", "vss/rudder_follow_ff_deg", "vss/side_force_follow_ff_deg",
)
LF_S_SIZE = LF_S_SIG + len(SIGNAL_NAMES)
_RAD2DEG = 180.0 / math.pi


@dataclass(frozen=True)
class LateralInverse:
    """The host's lateral block, servos residualized (:func:`lateral_inverse`).

    Attributes
    ----------
    a_eff : ndarray (4, 4)
        Rows beta-dot, p-dot, r-dot, phi-dot; columns beta, p, r, phi (rad, rad/s).
    b_eff : ndarray (4, n)
        Those rows per command (aileron, rudder and, with three, side force, rad); the
        phi row is zero.
    a_q : ndarray (3,)
        Rows beta-dot, p-dot, r-dot per pitch rate (the host's coupling), 1/s.
    lead_s : ndarray (n,)
        Each command's servo lag, s.
    """

    a_eff: np.ndarray
    b_eff: np.ndarray
    a_q: np.ndarray
    lead_s: np.ndarray

    @property
    def n_commands(self) -> int:
        """3 (aileron, rudder, side force) or 2 (aileron, rudder)."""
        return int(self.b_eff.shape[1])

    @property
    def rows(self) -> list[int]:
        """The rows the commands set: beta-dot, p-dot, r-dot; p-dot and r-dot with two."""
        return [0, 1, 2] if self.n_commands == 3 else [1, 2]

    @property
    def b_inv(self) -> np.ndarray:
        """Commands per unit of beta-dot, p-dot, r-dot (n x 3); with two commands the
        beta-dot column is zero (no control sets it)."""
        out = np.zeros((self.n_commands, 3))
        out[:, self.rows] = np.linalg.inv(self.b_eff[self.rows])
        return out


def _index(labels: list[str], name: str, what: str) -> int:
    if name not in labels:
        raise DesignError(f"six_dof lateral: host linearization has no {what} {name!r}; has "
                          f"{', '.join(labels)}")
    return labels.index(name)


def lateral_inverse(host_lin: ct.StateSpace, commands: tuple[str, ...] = COMMANDS
                    ) -> LateralInverse:
    """The host's beta, p, r, phi block with its commands' servos residualized.

    The servo states (those the three commands drive) are set quasi-steady,
    ``x_f = -A_ff^-1 (A_fs x + B_f u)``; each command's path ``G(s)`` is then
    ``G(0) - s T + ...`` with ``T = A_sf A_ff^-2 B_f``, and ``T_j ~ tau_j G(0)_j``
    (least squares) is its lag.

    Parameters
    ----------
    host_lin : ct.StateSpace
        ``Host.linearize()``.
    commands : tuple of str
        :data:`COMMANDS` (three: square in beta-dot, p-dot, r-dot) or
        :data:`TWO_COMMANDS` (square in p-dot, r-dot).

    Raises
    ------
    DesignError
        A state or command missing, or commands that cannot set their rows
        independently.
    """
    labels, ins = list(host_lin.state_labels), list(host_lin.input_labels)
    slow = [_index(labels, n, "state") for n in HOST_STATES]
    cols = [_index(ins, n, "input") for n in commands]
    nc = len(cols)
    rows = [0, 1, 2] if nc == 3 else [1, 2]
    A, B = np.asarray(host_lin.A, float), np.asarray(host_lin.B, float)[:, cols]
    fast = [i for i in range(len(labels)) if i not in slow and np.any(B[i] != 0.0)]
    Asf, Aff, Bs, Bf = A[np.ix_(slow, fast)], A[np.ix_(fast, fast)], B[slow], B[fast]
    Affi = np.linalg.inv(Aff) if fast else np.zeros((0, 0))
    a_eff = A[np.ix_(slow, slow)] - Asf @ Affi @ A[np.ix_(fast, slow)]
    g0 = Bs - Asf @ Affi @ Bf
    t1 = Asf @ Affi @ Affi @ Bf
    cond = np.linalg.cond(g0[rows])
    if cond > 1e8:
        what = ("six_dof lateral: the host's aileron, rudder and side force cannot set "
                "beta-dot, p-dot and r-dot" if nc == 3 else
                "explicit lateral: the host's aileron and rudder cannot set p-dot and r-dot")
        raise DesignError(f"{what} independently (condition {cond:.3g})")
    iq = labels.index("q_rad_s") if "q_rad_s" in labels else None
    a_q = A[slow[:3], iq] if iq is not None else np.zeros(3)
    lead = np.array([float(g0[:, j] @ t1[:, j] / (g0[:, j] @ g0[:, j])) for j in range(nc)])
    return LateralInverse(a_eff, g0, np.asarray(a_q, float), np.maximum(lead, 0.0))


@dataclass(frozen=True)
class LateralFollowDesign:
    """The explicit lateral follower: its inverse, gains and the model it flies.

    ``k_x``, ``k_w`` give the feedforward (lead included) per model state and per model
    input (aileron, rudder, gust beta_g, p_g, r_g); ``k_q`` per host pitch rate;
    ``k_e`` (n x 4) the feedback per following error; a row per command (3, or 2 on a
    host without side force); ``closed_loop_poles`` of the whole host with the feedback
    and the delays closed (1/s).
    """

    inverse: LateralInverse
    k_x: np.ndarray
    k_w: np.ndarray
    k_q: np.ndarray
    k_e: np.ndarray
    phi: np.ndarray
    gamma: np.ndarray
    rows: tuple[int, int, int, int]
    trims_rad: tuple[float, float]
    limits_rad: tuple[float, float]
    closed_loop_poles: np.ndarray
    target: str
    #: lead per model surface's change over a host step (aileron, rudder), n x 2; zero
    #: in six_dof
    k_wd: np.ndarray | None = None

    def as_dict(self) -> dict[str, object]:
        slowest = float(np.max(self.closed_loop_poles.real))
        nc = self.inverse.n_commands
        return {
            "law": "explicit", "target": self.target, "commands": list(COMMANDS[:nc]),
            "b_eff": self.inverse.b_eff[:3].tolist(), "lead_s": self.inverse.lead_s.tolist(),
            "k_e": self.k_e.tolist(), "error_scale_rad": list(ERROR_SCALE),
            "command_scale_rad": list(COMMAND_SCALE[:nc]), "slowest_pole_1_s": slowest,
        }


def feedback_gains(inv: LateralInverse) -> np.ndarray:
    """LQR gains ``u_fb = K e`` on the error dynamics ``e_dot = A_eff e - B_eff u_fb``.

    Bryson's weights (:data:`ERROR_SCALE`, :data:`COMMAND_SCALE`, the inverse's
    commands' own).

    With two commands (no side force) the same weights: nothing sets beta-dot, and the
    LQR spreads the sideslip residue over p and r. Cancelling the sideslip error's
    moments instead (``K``'s beta column ``B^-1 A_eff[p, r; beta]``, beta unweighted)
    follows p and r exactly and leaves beta to the host: measured on the B26's Figs.
    15-17 pulse, beta error 3.51 deg against 0.72 with these weights (r 0.016 against
    0.63 deg/s, p and phi alike), so the weights stay (docs/lateral_vss.md).
    """
    import control as ct

    Q = np.diag(1.0 / np.square(ERROR_SCALE))
    R = np.diag(1.0 / np.square(COMMAND_SCALE[:inv.n_commands]))
    K, _, _ = ct.lqr(inv.a_eff, inv.b_eff, Q, R)
    return np.asarray(K, float)


def _closed_poles(host_lin: ct.StateSpace, k_e: np.ndarray, delays_s: tuple[float, ...]
                  ) -> np.ndarray:
    """Poles of the host's lateral block with servos, ``u = -K (beta, p, r, phi)``
    closed through a first-order Pade delay per command."""
    import control as ct

    labels, ins = list(host_lin.state_labels), list(host_lin.input_labels)
    nc = len(delays_s)
    cols = [_index(ins, n, "input") for n in COMMANDS[:nc]]
    B = np.asarray(host_lin.B, float)[:, cols]
    keep = [_index(labels, n, "state") for n in HOST_STATES]
    keep += [i for i in range(len(labels)) if i not in keep and np.any(B[i] != 0.0)]
    A = np.asarray(host_lin.A, float)[np.ix_(keep, keep)]
    n = len(keep)
    C = np.zeros((4, n))
    C[range(4), range(4)] = 1.0
    plant = ct.ss(A, B[keep], C, np.zeros((4, nc)))
    dl = [ct.ss(ct.tf(*ct.pade(d, 1))) if d > 0 else ct.ss([], [], [], [[1.0]])
          for d in delays_s]
    delay = ct.append(*dl)
    law = delay * ct.ss([], [], [], k_e)
    return np.asarray(ct.feedback(plant, law, sign=-1).poles())


def design_lateral_follower(host_lin: ct.StateSpace, target: object, dt_s: float,
                            dt_frame_s: float, trims_rad: tuple[float, float],
                            limits_rad: tuple[float, float], target_name: str = "",
                            commands: tuple[str, ...] = COMMANDS, advance_s: float = 0.0
                            ) -> LateralFollowDesign:
    """The explicit lateral follower for a host and a lateral target (module docstring).

    Parameters
    ----------
    host_lin : ct.StateSpace
        ``Host.linearize()`` with the states of :data:`HOST_STATES` and the inputs of
        :data:`COMMANDS`.
    target : TargetModel
        ``A``, ``B`` (model aileron, rudder, rad), ``C`` (rows beta, p, r, phi) of
        :func:`vsim.vss.gain_design.target_model`.
    dt_s, dt_frame_s : float
        Host step and outer frame, s (the delays of the stability check; the model's
        step).
    trims_rad, limits_rad : (float, float)
        The host's aileron and rudder trim and authority about it, rad.
    target_name : str
        The target's name, for the metadata.
    commands : tuple of str
        :data:`COMMANDS` (a host with side force) or :data:`TWO_COMMANDS` (aileron and
        rudder: beta is left to the host's own side-force equation).
    advance_s : float
        Time the feedforward is led beyond each servo's lag, s: the command computed at a
        host step acts over the next (half a step of hold) and a JSBSim host moves one
        step after that (``vsim.host.protocol.LateralServos.input_delay_steps``); pitch mode
        leads both (1.5 steps on the B26), as the response feedback's phase advance
        does. 0 (six_dof): the servo's lag alone.

    Raises
    ------
    DesignError
        A host whose commands the inverse cannot use, or a loop the design leaves
        unstable.
    """
    inv = lateral_inverse(host_lin, commands)
    nc = inv.n_commands
    A_m, B_m, C_m = (np.asarray(m, float) for m in (target.A, target.B, target.C))  # type: ignore[attr-defined]
    nx = A_m.shape[0]
    if nx > NX_MAX:
        raise DesignError(f"six_dof lateral: the target has {nx} states; the loop holds "
                          f"{NX_MAX}")
    B_w = np.hstack([B_m, gust_inputs(target)])
    g_host = np.zeros((3, 3))  # the host's own gust response, as the model's is formed
    g_host[:, 0] = inv.a_eff[:3, 0]
    for col, j in ((1, 1), (2, 2)):
        g_host[[1, 2], col] = inv.a_eff[[1, 2], j]
    b_inv = inv.b_inv
    k_x = b_inv @ (C_m[:3] @ A_m - inv.a_eff[:3] @ C_m)
    k_w = b_inv @ (C_m[:3] @ B_w - np.hstack([np.zeros((3, 2)), g_host]))
    tau = np.diag(inv.lead_s + advance_s)
    k_xl = k_x + tau @ k_x @ A_m  # u_ff + tau u_ff-dot, u_ff-dot = k_x x_dot_m
    k_wl = k_w + tau @ k_x @ B_w
    # two commands (pitch mode): also the lead of the model surfaces' own direct terms
    # (the C-5A's L_da, N_dr act on p-dot and r-dot at once), from their change over
    # the last step; six_dof's design leaves it out (0), as it was measured
    k_wd = tau @ k_w[:, :2] / dt_s if nc == 2 else np.zeros((nc, 2))
    k_e = feedback_gains(inv)
    poles = _closed_poles(host_lin, k_e, (1.5 * dt_s, 1.5 * dt_s, 1.5 * dt_frame_s)[:nc])
    if np.max(poles.real) >= 0.0:
        raise DesignError(f"{'six_dof' if nc == 3 else 'explicit'} lateral: the "
                          "following-error feedback leaves the host "
                          f"unstable (pole at {np.max(poles.real):.3g} 1/s)")
    phi, gam = zoh_matrices(A_m, B_w, dt_s)
    rows = tuple(int(np.argmax(np.abs(c))) for c in C_m)
    return LateralFollowDesign(inv, k_xl, k_wl, -b_inv @ inv.a_q, k_e, phi, gam,
                               rows, (float(trims_rad[0]), float(trims_rad[1])),
                               (float(limits_rad[0]), float(limits_rad[1])), poles,
                               target_name, k_wd)


def pack_follower(d: LateralFollowDesign) -> tuple[np.ndarray, np.ndarray]:
    """The follower's parameters and state (``LF_P_*``, ``LF_S_*``) for the compiled loop.

    Three command rows always: a two-command design's side-force row is zero, so the one
    compiled step flies both (its third command 0)."""
    P = np.zeros(LF_P_SIZE)
    nx = d.phi.shape[0]
    nc = d.k_e.shape[0]
    P[LF_P_NX] = nx
    P[LF_P_AIL_TRIM], P[LF_P_RUD_TRIM] = d.trims_rad
    P[LF_P_AIL_LIM], P[LF_P_RUD_LIM] = d.limits_rad
    P[LF_P_ROWS:LF_P_ROWS + 4] = d.rows
    phi = np.zeros((NX_MAX, NX_MAX))
    phi[:nx, :nx] = d.phi
    gam = np.zeros((NX_MAX, NW))
    gam[:nx] = d.gamma
    kx = np.zeros((3, NX_MAX))
    kx[:nc, :nx] = d.k_x
    kw, kq, ke, kwd = np.zeros((3, NW)), np.zeros(3), np.zeros((3, 4)), np.zeros((3, 2))
    kw[:nc], kq[:nc], ke[:nc] = d.k_w, d.k_q, d.k_e
    if d.k_wd is not None:
        kwd[:nc] = d.k_wd
    P[LF_P_PHI:LF_P_GAM] = phi.ravel()
    P[LF_P_GAM:LF_P_KX] = gam.ravel()
    P[LF_P_KX:LF_P_KW] = kx.ravel()
    P[LF_P_KW:LF_P_KQ] = kw.ravel()
    P[LF_P_KQ:LF_P_KE] = kq
    P[LF_P_KE:LF_P_KWD] = ke.ravel()
    P[LF_P_KWD:LF_P_SIZE] = kwd.ravel()
    S = np.zeros(LF_S_SIZE)
    S[LF_S_W_PREV:LF_S_W_PREV + 2] = np.nan  # no step before the first
    return P, S


@jit
def follower_engage(beta_rad: float, p_rad_s: float, r_rad_s: float, phi_rad: float,
                    q_rad_s: float, S: np.ndarray) -> None:
    """The model at rest and the host's state now as the perturbations' zero."""
    for i in range(NX_MAX):
        S[LF_S_X + i] = 0.0
    S[LF_S_REF] = beta_rad
    S[LF_S_REF + 1] = p_rad_s
    S[LF_S_REF + 2] = r_rad_s
    S[LF_S_REF + 3] = phi_rad
    S[LF_S_Q0] = q_rad_s
    S[LF_S_W_PREV] = np.nan  # the surfaces' change starts from the engage step
    S[LF_S_W_PREV + 1] = np.nan


@jit
def follower_step(log: bool, beta_rad: float, p_rad_s: float, r_rad_s: float,
                  phi_rad: float, q_rad_s: float, da_m_rad: float, dr_m_rad: float,
                  P: np.ndarray, S: np.ndarray) -> tuple[float, float, float]:
    """One host step: the three commands for the host's state now; the model stepped.

    Parameters
    ----------
    log : bool
        Write the logged signals (the frame's first step).
    beta_rad, p_rad_s, r_rad_s, phi_rad, q_rad_s : float
        The host's vane sideslip (rad), roll, yaw and pitch rates (rad/s), bank (rad).
    da_m_rad, dr_m_rad : float
        The model's aileron (after CAL's lag) and rudder this step, rad.
    P, S : ndarray
        The follower's parameters and state (``LF_P_*``, ``LF_S_*``).

    Returns
    -------
    (aileron_rad, rudder_rad, side_force_rad)
        Aileron and rudder absolute (trim plus the law, inside the authority); side
        force about its rigging (its limits are the six_dof law's).
    """
    nx = int(P[LF_P_NX])
    w = np.empty(NW)
    w[0] = da_m_rad
    w[1] = dr_m_rad
    w[2] = S[LF_S_GUST]
    w[3] = S[LF_S_GUST + 1]
    w[4] = S[LF_S_GUST + 2]
    ym = np.empty(4)  # the model's beta (air-relative), p, r, phi perturbations
    for i in range(4):
        ym[i] = S[LF_S_X + int(P[LF_P_ROWS + i])]
    ym[0] += w[2]
    e = np.empty(4)
    e[0] = ym[0] - (beta_rad - S[LF_S_REF])
    e[1] = ym[1] - (p_rad_s - S[LF_S_REF + 1])
    e[2] = ym[2] - (r_rad_s - S[LF_S_REF + 2])
    e[3] = ym[3] - (phi_rad - S[LF_S_REF + 3])
    dq = q_rad_s - S[LF_S_Q0]
    if math.isnan(S[LF_S_W_PREV]):
        S[LF_S_W_PREV] = da_m_rad
        S[LF_S_W_PREV + 1] = dr_m_rad
    dw0 = da_m_rad - S[LF_S_W_PREV]
    dw1 = dr_m_rad - S[LF_S_W_PREV + 1]
    S[LF_S_W_PREV] = da_m_rad
    S[LF_S_W_PREV + 1] = dr_m_rad
    u = np.empty(3)
    ff = np.empty(3)
    for c in range(3):
        acc = P[LF_P_KQ + c] * dq
        for i in range(nx):
            acc += P[LF_P_KX + c * NX_MAX + i] * S[LF_S_X + i]
        for i in range(NW):
            acc += P[LF_P_KW + c * NW + i] * w[i]
        acc += P[LF_P_KWD + 2 * c] * dw0 + P[LF_P_KWD + 2 * c + 1] * dw1
        ff[c] = acc
        fb = 0.0
        for i in range(4):
            fb += P[LF_P_KE + 4 * c + i] * e[i]
        u[c] = acc + fb
    if log:
        sig = LF_S_SIG
        for i in range(4):
            S[sig + i] = (S[LF_S_REF + i] + ym[i]) * _RAD2DEG
        for c in range(3):
            S[sig + 4 + c] = ff[c] * _RAD2DEG
    x_new = np.empty(nx)  # the model at the next step, the input held over this one
    for i in range(nx):
        acc = 0.0
        for k in range(nx):
            acc += P[LF_P_PHI + i * NX_MAX + k] * S[LF_S_X + k]
        for k in range(NW):
            acc += P[LF_P_GAM + i * NW + k] * w[k]
        x_new[i] = acc
    for i in range(nx):
        S[LF_S_X + i] = x_new[i]
    a_lim, r_lim = P[LF_P_AIL_LIM], P[LF_P_RUD_LIM]
    return (P[LF_P_AIL_TRIM] + min(max(u[0], -a_lim), a_lim),
            P[LF_P_RUD_TRIM] + min(max(u[1], -r_lim), r_lim), u[2])
