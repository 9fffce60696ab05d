"""Pitch-angle model following: the law and its automatic gain design.

The law (seed 001, Section 2 and Figure 1, plus a model-based feedforward)::

    elevator_cmd = elevator_trim + delta_ff
                   + K_theta (theta_m - theta_a) + K_q (q_m - theta-dot_a)

``theta`` and ``q`` are perturbations from the engage condition; ``_m`` is
the model (analog computer), ``_a`` the host airplane. The model's ``q`` is its
theta-dot, so the host's rate is its Euler pitch rate
(:func:`euler_pitch_rate`), not its body q, which differs in a bank. Gains are negative
in docs/conventions.md signs: a nose-up error needs trailing-edge-up
elevator.

Gain design (:func:`design_pitch_gains`), from the host's own
linearization so that any host that trims can be used. The loop is broken
at the elevator command: ``L(s) = (K_theta G_theta(s) + K_q G_q(s)) D(s)``
with ``G_theta``, ``G_q`` the host's theta and q responses to
``elevator_cmd_rad`` (servo included) and ``D(s)`` a Pade approximation of
the loop's sampling delay (one step of computation delay plus half a step
of zero-order hold). The PD zero sits a fixed factor ``zero_ratio`` below
the crossover (``K_theta / K_q = omega_c / zero_ratio``) and ``K_q`` puts
``|L(j omega_c)| = 1``; the crossover is swept down from
``max_crossover_rad_s`` and the highest one whose gain and phase margins
(``control.stability_margins``) meet the minimums, with a stable closed
loop, is taken.

Feedforward (:func:`design_feedforward`): the elevator that makes the
host's linearized theta equal the model's theta, ``delta_ff = G_theta(s)^-1
P_theta(s) F(s) u_m``, where ``P_theta`` is the model's theta response to
its inputs ``u_m`` (elevator and thrust acceleration) and ``F`` a low-pass
of just enough order to make the inverse proper (the servo and the sampling
delay cannot be inverted). With it the feedback only corrects what the
linearization gets wrong, so the following error stays small over the
whole response instead of growing with the model's steady theta (PD
feedback alone leaves ``theta_m / (1 + L(0))``). Host zeros in the right
half plane (or on the axis) are reflected, giving the stable approximate
inverse.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.linalg import eig

from vsim.core.compiled import jit
from vsim.core.design_cache import cached_design
from vsim.core.errors import DesignError
from vsim.core.statespace import StateSpace, as_control

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

INTEGRAL_LIMIT_RAD = math.radians(5.0)
#: vsim's packages whose code the cached designs here come from (vsim.core.design_cache)
DESIGN_PACKAGES = ("core", "vss")

# The law's parameters P (float64[PITCH_P_SIZE]) ...
PITCH_P_TRIM = 0  # host trim elevator, rad
PITCH_P_DT = 1  # step, s
PITCH_P_K_THETA = 2  # rad/rad
PITCH_P_K_Q = 3  # rad/(rad/s)
PITCH_P_K_I = 4  # rad/(rad s)
PITCH_P_I_ON = 5  # 1.0 if k_i is nonzero (Python truth: NaN counts as on)
PITCH_P_I_LIM = 6  # the integral's bound, rad s
PITCH_P_TURN_Q = 7  # turn feedforward: elevator per body pitch rate of the turn, rad/(rad/s)
PITCH_P_TURN_G = 8  # ... per lost lift of gravity along z, rad/(rad/s) (turn_gains)
PITCH_P_G_OVER_V = 9  # g / V at engage, 1/s
PITCH_P_TURN_R = 10  # ... per body yaw rate (the host's own q-dot per r), rad/(rad/s)
PITCH_P_TURN_SLIP = 11  # ... per alpha-dot of rolling in a sideslip, rad/(rad/s)
PITCH_P_TURN_PR = 12  # ... per p r, the roll-in's inertial pitch coupling, rad/(rad/s)^2
# the steady turn's elevator from the host's turn trims (pack_turn_table), when
# PITCH_P_TT_NPHI > 0: it then replaces the linearized TURN_Q/TURN_G/TURN_R terms
PITCH_P_TT_PHI0 = 13  # first bank of the grid, rad
PITCH_P_TT_DPHI = 14  # its bank step, rad
PITCH_P_TT_NPHI = 15  # banks (0: no table)
PITCH_P_TT_VT0 = 16  # first equivalent airspeed, ft/s
PITCH_P_TT_DVT = 17  # its step, ft/s
PITCH_P_TT_NVT = 18  # equivalent airspeeds
PITCH_P_SLIP_LAG = 19  # the sideslip roll's lag, one host step over its time constant
PITCH_P_SIZE = 20  # ... then the table's n_vt x n_phi values, rad, row by row
# ... and its state S (float64[PITCH_S_SIZE])
PITCH_S_INTEGRAL = 0  # integrated pitch-angle error, rad s
PITCH_S_DELTA_I = 1  # the integral's elevator, rad
PITCH_S_VEAS = 2  # the host's equivalent airspeed at the frame, ft/s (the turn table's)
PITCH_S_SLIP = 3  # the sideslip roll's lagged elevator, rad
PITCH_S_SIZE = 4
THETA_NAMES = ("theta_rad", "theta")
Q_NAMES = ("q_rad_s", "q")
ELEVATOR_INPUTS = ("elevator_cmd_rad", "elevator_cmd", "delta_e_rad")


@dataclass(frozen=True)
class PitchGains:
    """Gains of the pitch-following loop and the margins they were designed to.

    Attributes
    ----------
    k_theta : float
        Elevator per pitch-angle error, rad/rad (negative).
    k_q : float
        Elevator per pitch-rate error, rad/(rad/s) (negative).
    k_i : float
        Elevator per integrated pitch-angle error, rad/(rad s) (negative; 0 = none).
    crossover_rad_s : float
        Gain crossover of the loop broken at the elevator, rad/s.
    gain_margin_db, phase_margin_deg : float
        Margins of that loop, sampling delay included.
    delay_s : float
        Delay modelled in the design, s.
    method : str
        How the gains were found.
    """

    k_theta: float
    k_q: float
    crossover_rad_s: float
    gain_margin_db: float
    phase_margin_deg: float
    delay_s: float
    method: str
    k_i: float = 0.0

    def as_dict(self) -> dict[str, float | str]:
        return {
            "k_theta": self.k_theta,
            "k_q": self.k_q,
            "k_i": self.k_i,
            "crossover_rad_s": self.crossover_rad_s,
            "gain_margin_db": self.gain_margin_db,
            "phase_margin_deg": self.phase_margin_deg,
            "delay_s": self.delay_s,
            "method": self.method,
        }


def _index(labels: list[str], names: tuple[str, ...]) -> int | None:
    for name in names:
        if name in labels:
            return labels.index(name)
    return None


#: States dropped from a host linearization before design: lateral-directional ones and
#: altitude. In symmetric flight the elevator couples to them only through numerical
#: noise of the linearization, and a near-cancelled unstable spiral (or the slow
#: density-altitude root) would otherwise defeat the closed-loop stability check and
#: leave pole-zero pairs in the feedforward that do not cancel exactly.
NON_PITCH_STATES = (
    "beta_rad", "phi_rad", "p_rad_s", "r_rad_s", "psi_rad", "aileron_rad", "rudder_rad",
    "h_ft",
)


def longitudinal_subsystem(host_lin: Any) -> StateSpace:
    """``host_lin`` without the :data:`NON_PITCH_STATES` (found by name), all inputs/outputs.

    Matrices and names (:class:`vsim.core.statespace.StateSpace`): the run reads them
    for the turn gains without python-control; ``.to_control()`` for its algebra.
    """
    keep = [i for i, n in enumerate(host_lin.state_labels) if n not in NON_PITCH_STATES]
    A = np.asarray(host_lin.A)[np.ix_(keep, keep)]
    return StateSpace(
        A, np.asarray(host_lin.B)[keep], np.asarray(host_lin.C)[:, keep], host_lin.D,
        tuple(host_lin.state_labels[i] for i in keep), tuple(host_lin.input_labels),
        tuple(host_lin.output_labels),
    )


def pitch_plant(host_lin: ct.StateSpace) -> ct.StateSpace:
    """The host's (theta, q) response to the elevator command, longitudinal states only.

    Outputs are found by name among the linearization's outputs, then its
    states (``theta_rad``/``theta``, ``q_rad_s``/``q``); the input is
    ``elevator_cmd_rad``; :data:`NON_PITCH_STATES` are dropped first.
    """
    import control as ct

    host_lin = longitudinal_subsystem(host_lin)
    j = _index(host_lin.input_labels, ELEVATOR_INPUTS)
    if j is None:
        raise DesignError(
            f"host linearization has no elevator command input {ELEVATOR_INPUTS}; "
            f"inputs {host_lin.input_labels}"
        )
    rows = []
    for names in (THETA_NAMES, Q_NAMES):
        k = _index(host_lin.output_labels, names)
        if k is not None:
            rows.append((np.asarray(host_lin.C)[k], float(np.asarray(host_lin.D)[k, j])))
            continue
        k = _index(host_lin.state_labels, names)
        if k is None:
            raise DesignError(
                f"host linearization has no output or state {names[0]!r}; "
                f"outputs {host_lin.output_labels} states {host_lin.state_labels}"
            )
        c = np.zeros(host_lin.nstates)
        c[k] = 1.0
        rows.append((c, 0.0))
    C = np.vstack([r[0] for r in rows])
    D = np.array([[rows[0][1]], [rows[1][1]]])
    return ct.ss(
        host_lin.A, np.asarray(host_lin.B)[:, [j]], C, D,
        inputs=["elevator_cmd_rad"], outputs=["theta_rad", "q_rad_s"],
    )


def delay_model(delay_s: float) -> ct.StateSpace:
    """Second-order Pade approximation of a pure delay (unity if ``delay_s`` is 0)."""
    import control as ct

    if delay_s <= 0:
        return ct.ss([], [], [], [[1.0]])
    num, den = ct.pade(delay_s, 2)
    return ct.ss(ct.tf(num, den))


def loop_at_elevator(
    plant: ct.StateSpace, k_theta: float, k_q: float, delay_s: float, k_i: float = 0.0
):
    """``L(s)`` of the loop broken at the elevator command (negative-feedback convention)."""
    import control as ct

    # u = K_theta (theta_m - theta_a) + ...: the feedback part is u = -K y with K = [K_theta, K_q]
    if k_i:
        law = ct.ss([[0.0]], [[1.0, 0.0]], [[k_i]], [[k_theta, k_q]])
    else:
        law = ct.ss([], [], [], [[k_theta, k_q]])
    return delay_model(delay_s) * law * plant


def _closed_loop_stable(L: ct.StateSpace) -> bool:
    """Whether closing ``L`` (:func:`loop_at_elevator`) leaves no unstable mode of its own."""
    import control as ct

    cl = ct.feedback(L, 1)
    ol = np.linalg.eigvals(np.asarray(L.A)) if L.nstates else np.array([])
    for p in np.linalg.eigvals(np.asarray(cl.A)):
        if p.real > 1e-9:
            # modes the elevator cannot move (e.g. a lateral spiral in a full
            # host linearization) keep their open-loop root; those are not ours
            if ol.size == 0 or np.min(np.abs(ol - p)) > 1e-6 * max(1.0, abs(p)):
                return False
    return True


def design_pitch_gains(
    host_lin: ct.StateSpace,
    dt_s: float,
    max_crossover_rad_s: float = 25.0,
    min_crossover_rad_s: float = 0.3,
    zero_ratio: float = 4.0,
    phase_margin_min_deg: float = 45.0,
    gain_margin_min_db: float = 6.0,
    integral_ratio: float | None = 4.0,
) -> PitchGains:
    """Pitch-following gains from the host's linearization (see module docstring).

    Parameters
    ----------
    host_lin : ct.StateSpace
        ``Host.linearize()``: input ``elevator_cmd_rad``, theta and q among
        its outputs or states (rad, rad/s), servo included.
    dt_s : float
        The loop's step, s; 1.5 steps of delay are modelled.
    max_crossover_rad_s, min_crossover_rad_s : float
        Crossover search range, rad/s.
    zero_ratio : float
        ``omega_c / (K_theta / K_q)``.
    phase_margin_min_deg, gain_margin_min_db : float
        Minimum margins.
    integral_ratio : float or None
        Integral action with its zero a further factor below the PD zero,
        ``K_i / K_theta = omega_c / (zero_ratio * integral_ratio)``; None: PD only.

    Raises
    ------
    DesignError
        If no crossover in the range meets the margins (names K_theta/K_q).

    Notes
    -----
    Kept in the design cache (:mod:`vsim.core.design_cache`) keyed by the
    linearization's matrices and names and every argument, so a run that was designed
    before imports no python-control.
    """
    settings = (dt_s, max_crossover_rad_s, min_crossover_rad_s, zero_ratio,
                phase_margin_min_deg, gain_margin_min_db, integral_ratio)
    return cached_design(
        "pitch_gains", (host_lin, settings), DESIGN_PACKAGES,
        lambda: sweep_gains(pitch_plant(host_lin), 1.5 * dt_s, max_crossover_rad_s,
                            min_crossover_rad_s, zero_ratio, phase_margin_min_deg,
                            gain_margin_min_db, integral_ratio),
        lambda g: g.as_dict(), lambda doc: PitchGains(**doc))


def sweep_gains(
    plant: ct.StateSpace,
    delay_s: float,
    max_crossover_rad_s: float,
    min_crossover_rad_s: float,
    zero_ratio: float,
    phase_margin_min_deg: float,
    gain_margin_min_db: float,
    integral_ratio: float | None,
    loop: str = "pitch following",
    names: tuple[str, str] = ("K_theta", "K_q"),
) -> PitchGains:
    """The crossover sweep of :func:`design_pitch_gains` on any ``plant`` (y, y-dot).

    ``plant`` has one input and two outputs, a quantity and its rate; the law is
    ``K_theta y + K_q y-dot (+ K_i integral y)`` (the :class:`PitchGains` fields) in
    the sign that meets the margins. ``loop`` and ``names`` word the error.
    """
    import control as ct

    last = "no candidate evaluated"
    for wc in np.geomspace(max_crossover_rad_s, min_crossover_rad_s, 60):
        wz = wc / zero_ratio
        wi = wz / integral_ratio if integral_ratio else 0.0
        unit = loop_at_elevator(plant, wz, 1.0, delay_s, wz * wi)
        mag = abs(complex(unit(1j * wc)))
        if not np.isfinite(mag) or mag == 0.0:
            continue
        for sign in (-1.0, 1.0):
            k_q = sign / mag
            k_theta = k_q * wz
            k_i = k_theta * wi
            L = loop_at_elevator(plant, k_theta, k_q, delay_s, k_i)
            with warnings.catch_warnings():  # control's margin search warns on NaN phases
                warnings.simplefilter("ignore", RuntimeWarning)
                gm, pm, _, _, _, _ = ct.stability_margins(L)
            gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
            if not _closed_loop_stable(L):
                last = f"closed loop unstable at crossover {wc:.2f} rad/s"
                continue
            if pm >= phase_margin_min_deg and gm_db >= gain_margin_min_db:
                kind = (f"PID, zeros at omega_c/{zero_ratio:g} and "
                        f"omega_c/{zero_ratio * integral_ratio:g}" if integral_ratio
                        else f"PD, zero at omega_c/{zero_ratio:g}")
                return PitchGains(
                    float(k_theta), float(k_q), float(wc), float(gm_db), float(pm),
                    delay_s,
                    f"{kind}, highest crossover <= {max_crossover_rad_s:g} rad/s with "
                    f"PM >= {phase_margin_min_deg:g} deg and GM >= {gain_margin_min_db:g} dB",
                    float(k_i),
                )
            last = f"crossover {wc:.2f} rad/s: PM {pm:.1f} deg, GM {gm_db:.1f} dB"
    raise DesignError(
        f"{loop}: no {names[0]}/{names[1]} with crossover in [{min_crossover_rad_s}, "
        f"{max_crossover_rad_s}] rad/s meets PM >= {phase_margin_min_deg} deg and "
        f"GM >= {gain_margin_min_db} dB (last: {last})"
    )


# --- feedforward ------------------------------------------------------------------------

def _zeros_poles_gain(
    sys: ct.StateSpace, w0: float = 1.0
) -> tuple[np.ndarray, np.ndarray, complex]:
    """Zeros, poles and gain of a SISO state-space model, common pole-zero pairs cancelled.

    Zeros are the finite generalized eigenvalues of the Rosenbrock pencil;
    modes the input cannot excite or the output cannot see show up as a
    zero on top of their pole and are cancelled here (no slycot needed).
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    poles = list(np.linalg.eigvals(A)) if n else []
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    zeros: list[complex] = []
    if n:
        with np.errstate(all="ignore"):
            ev = eig(M, N, right=False)
        zeros = [z for z in ev if np.isfinite(z) and abs(z) < 1e8]
    keep_z = []
    for z in zeros:
        if poles:
            d = np.abs(np.array(poles) - z)
            k = int(np.argmin(d))
            if d[k] <= 1e-5 * max(1.0, abs(z)):
                poles.pop(k)
                continue
        keep_z.append(z)
    z_arr, p_arr = np.array(keep_z, complex), np.array(poles, complex)
    s0 = 1j * w0
    value = complex(np.asarray(sys(s0)).squeeze())
    shape = np.prod(s0 - z_arr) / np.prod(s0 - p_arr)
    return z_arr, p_arr, value / shape


def _stable(roots: np.ndarray, min_real: float = 0.02) -> np.ndarray:
    """Reflect right-half-plane roots and push near-axis ones to ``-min_real``."""
    out = roots.copy()
    for k, r in enumerate(out):
        re = -abs(r.real)
        out[k] = complex(min(re, -min_real), r.imag)
    return out


def _real_zpk(z: np.ndarray, p: np.ndarray, k: complex) -> ct.StateSpace:
    import control as ct

    num = np.real_if_close(np.poly(z) * k, tol=1e6) if z.size else np.array([k])
    den = np.real_if_close(np.poly(p), tol=1e6) if p.size else np.array([1.0])
    return ct.ss(ct.tf(np.real(num), np.real(den)))


def design_feedforward(
    model: ct.StateSpace,
    host_lin: ct.StateSpace,
    filter_tau_s: float = 0.01,
    model_inputs: tuple[str, ...] = ("delta_e_rad", "thrust_accel_fps2"),
    host_throttle: bool = True,
) -> ct.StateSpace:
    """Model-based feedforward ``delta_ff = G_theta^-1 (P_theta u_m - G_thr dthr) F``.

    The first part makes the host's linearized theta follow the model's
    theta (see module docstring). The second cancels the host's own pitch
    response to the pilot's throttle (``G_thr``: host theta per throttle):
    the throttle moves the host throttles directly (seed 001 App. I Note),
    and without it the host's speed change would pitch it away from the
    model until the feedback caught up.

    Parameters
    ----------
    model : ct.StateSpace
        The model (analog computer), output ``theta_rad``.
    host_lin : ct.StateSpace
        The host linearization (see :func:`pitch_plant`); input ``throttle``
        needed when ``host_throttle``.
    filter_tau_s : float
        Time constant of each pole of the properness filter ``F``, s. The
        default 0.01 s puts it at 100 rad/s: far above the loop crossover
        (about 11 rad/s on the B26), below the 377 rad/s Nyquist frequency of
        a 120 Hz loop.
    model_inputs : tuple of str
        Model inputs the feedforward is driven by (in this order).
    host_throttle : bool
        Add the last input ``host_throttle`` (perturbation from trim, 0..1 units).

    Returns
    -------
    ct.StateSpace
        Inputs ``model_inputs`` (+ ``host_throttle``), output ``elevator_ff_rad``
        (perturbation, rad).
    """
    import control as ct

    g = pitch_plant(host_lin)[0, 0]
    zg, pg, kg = _zeros_poles_gain(g)
    zg = _stable(zg)
    reldeg_g = len(pg) - len(zg)
    paths, names = _feedforward_paths(model, host_lin, model_inputs, host_throttle)
    parts = [_path_feedforward(sys, sign, zg, pg, kg, reldeg_g, filter_tau_s)
             for _, sys, sign in paths]
    ff = parts[0]
    for part in parts[1:]:
        ff = ct.append(ff, part)
    summed = ct.ss([], [], [], np.ones((1, len(parts)))) * ff
    return ct.ss(
        summed.A, summed.B, summed.C, summed.D, inputs=names, outputs=["elevator_ff_rad"],
    )


def feedforward_matrices(model: Any, host_lin: Any, filter_tau_s: float = 0.01,
                         model_inputs: tuple[str, ...] = ("delta_e_rad", "thrust_accel_fps2"),
                         host_throttle: bool = True) -> StateSpace:
    """:func:`design_feedforward`'s system as matrices, from the design cache.

    The run's analog computer reads only its matrices and names; kept in
    :mod:`vsim.core.design_cache` keyed by both systems and every argument, the
    design (and python-control's import) is done once per model and host condition.
    """
    settings = (filter_tau_s, tuple(model_inputs), host_throttle)
    return cached_design(
        "feedforward", (model, host_lin, settings), DESIGN_PACKAGES,
        lambda: StateSpace.of(design_feedforward(
            as_control(model), as_control(host_lin), filter_tau_s, model_inputs,
            host_throttle)),
        StateSpace.as_json, StateSpace.from_json)


def _feedforward_paths(model: ct.StateSpace, host_lin: ct.StateSpace,
                       model_inputs: tuple[str, ...], host_throttle: bool
                       ) -> tuple[list[tuple[str, ct.StateSpace, float]], list[str]]:
    """The paths the feedforward inverts, (input, theta per input, sign), and input names.

    One per model input (the model's theta), and with ``host_throttle`` the host's
    own theta per throttle, negated: it is cancelled.
    """
    import control as ct

    i_theta = model.output_labels.index("theta_rad")
    paths = []
    for name in model_inputs:
        j = model.find_input(name)
        if j is None:
            raise DesignError(
                f"feedforward: model has no input {name!r}; has {model.input_labels}"
            )
        paths.append((name, model[i_theta, j], 1.0))
    names = list(model_inputs)
    if host_throttle:
        if "throttle" not in host_lin.input_labels:
            raise DesignError(
                "feedforward: host linearization has no 'throttle' input; "
                f"has {host_lin.input_labels}"
            )
        jt = host_lin.input_labels.index("throttle")
        lon = longitudinal_subsystem(host_lin)
        thr = ct.ss(lon.A, np.asarray(lon.B)[:, [jt]],
                    np.asarray(pitch_plant(host_lin).C)[[0]], [[0.0]])
        paths.append(("host_throttle", thr, -1.0))
        names.append("host_throttle")
    return paths, names


def _path_feedforward(sys: ct.StateSpace, sign: float, zg: np.ndarray, pg: np.ndarray,
                      kg: complex, reldeg_g: int, filter_tau_s: float) -> ct.StateSpace:
    """One path's ``sign P F / G``, with ``G``'s (stabilized) zeros, poles and gain given.

    ``F`` has as many poles at ``-1/filter_tau_s`` (1/s) as make the path proper.
    """
    import control as ct

    zp, pp, kp = _zeros_poles_gain(sys)
    if abs(kp) < 1e-14 or not np.isfinite(kp):
        return ct.ss([], [], [], [[0.0]])
    order = max(reldeg_g - (len(pp) - len(zp)), 0)
    pf = np.full(order, -1.0 / filter_tau_s, complex)
    kf = (1.0 / filter_tau_s) ** order
    # FF = P F / G: zeros = P zeros + G poles, poles = P poles + F poles + G zeros;
    # pole-zero pairs common to both (modes of the host both paths share) cancel
    zz, pz = _cancel(np.concatenate([zp, pg]), np.concatenate([pp, pf, zg]))
    return _real_zpk(zz, pz, sign * kp * kf / kg)


def _cancel(
    zeros: np.ndarray, poles: np.ndarray, tol: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """Remove zero/pole pairs that coincide (relative ``tol``)."""
    z, p = list(zeros), list(poles)
    keep = []
    for zz in z:
        if p:
            d = np.abs(np.array(p) - zz)
            k = int(np.argmin(d))
            if d[k] <= tol * max(1.0, abs(zz)):
                p.pop(k)
                continue
        keep.append(zz)
    return np.array(keep, complex), np.array(p, complex)


def turn_gains(host_lin: ct.StateSpace) -> tuple[float, float]:
    """The steady elevator of a level turn, per its body pitch rate and per its lift.

    A turn at bank phi and constant theta asks of the host a body pitch rate
    ``q_turn = r tan(phi)`` and the lift that gravity's share along its z axis no
    longer gives, ``f_turn = (g/V) cos(theta) (cos(phi) - 1)`` in the alpha equation
    (rad/s). Neither is in the model (wings level) nor in the linearized feedforward,
    so without this the integral carries it (theta error 0.08 deg held at 45 deg of
    bank on the B-26, 0.017 with it). The gains solve the host's longitudinal linearization,
    speed and theta held, for the steady elevator command with q forced to
    ``q_turn`` and ``f_turn`` added to alpha-dot.

    Returns
    -------
    (k_q, k_f) : tuple of float
        Elevator command per ``q_turn``, rad/(rad/s), and per ``f_turn``, rad/(rad/s).
    """
    lon = longitudinal_subsystem(host_lin)
    M, a_q = _turn_system(lon)
    names = [n for n in lon.state_labels if n not in ("vt_fps", "theta_rad")]
    rhs_f = np.zeros(len(names))
    rhs_f[_index(names, ("alpha_rad", "alpha"))] = -1.0
    k_q = float(np.linalg.solve(M, -a_q)[-1])
    k_f = float(np.linalg.solve(M, rhs_f)[-1])
    return k_q, k_f


def turn_coupling_gains(host_lin: ct.StateSpace, inertia_ratio: float = 0.0
                        ) -> tuple[float, float, float, float]:
    """The roll-in's couplings into pitch the steady turn gains leave out.

    Measured on the B-26 through a 45 deg roll-in (15 deg of wheel, direct lateral law,
    sideslip up to 4.8 deg): 4.5 s in, :func:`turn_gains` asked 1.6 deg more trailing
    edge up elevator than the host needed, and in the held turn the integral carried
    1.9 deg. Two first causes, both in the host's equations, neither in the wings-level
    pitch plant:

    - the host's q-dot per body yaw rate, the linearization's own ``A[q, r]``
      (0.42 rad/s^2 per rad/s on the B-26: its propellers' gyroscopic moment, two
      120 slug ft^2 propellers turning the same way), nose up in a right turn;
    - rolling about the body x axis in a sideslip trades alpha for beta,
      ``alpha-dot = q - tan(beta) (p cos(alpha) + r sin(alpha)) + ...``: 0.5 deg of
      alpha lost 3 s into the roll-in.

    Both are solved as :func:`turn_gains`'s are: the steady elevator of the host's
    longitudinal linearization with speed, theta and q held, for ``A[:, r]`` added to
    the state derivatives, and for a unit forcing of alpha-dot (``k_f``).

    A third, second order (so not in any linearization at wings level): the rigid body's
    own ``q-dot = (I_zz - I_xx) p r / I_yy`` (B-26: 0.955 p r; its I_xz is 0, and the
    product of inertia's ``I_xz (r^2 - p^2)`` is not added), nose up while rolling right
    and yawing right: about 0.15 deg of elevator at 6.5 deg/s of p and 4.4 of r, 4.5 s
    into that roll-in, and nothing once the bank is held (p ~ 0). Its gain is the
    steady elevator for a unit q-dot forcing, speed, theta and q held, times the
    inertia ratio.

    The sideslip roll's elevator is steady only once the alpha it moves has settled:
    with theta held by the loop (so q held at ``q_turn``), the elevator solves the q-dot
    row and alpha is left with one mode,
    ``alpha-dot = (Z_alpha - Z_de M_alpha / M_de) alpha + ...`` (B-26:
    -0.790 /s, tau 1.27 s), through which a forcing of alpha-dot reaches the elevator. So
    ``k_slip`` is applied through a first-order lag of that ``tau`` (applied at once, it
    asked 0.3 deg of trailing edge down 2 s into the roll-in, before alpha had fallen,
    and too little 3 s later). The yaw rate's and p r's forcings are of q-dot, which
    the elevator meets at once.

    Parameters
    ----------
    host_lin : ct.StateSpace
        ``Host.linearize()`` at wings level.
    inertia_ratio : float
        ``(I_zz - I_xx) / I_yy`` of the host (0: no inertial term).

    Returns
    -------
    (k_r, k_slip, k_pr, tau_s) : tuple of float
        Elevator command per body yaw rate, rad/(rad/s) (0 when the linearization has
        no ``r_rad_s``), per ``-tan(beta) p``, rad/(rad/s), and per ``p r``,
        rad/(rad/s)^2; the alpha mode's time constant, s.

    Raises
    ------
    DesignError
        When that alpha mode is not stable (no lag can be given).
    """
    lon = longitudinal_subsystem(host_lin)
    labels = list(lon.state_labels)
    keep = [n for n in labels if n not in ("vt_fps", "theta_rad")]
    full = list(host_lin.state_labels)
    M, _ = _turn_system(lon)
    e_q = np.zeros(len(keep))
    e_q[_index(keep, Q_NAMES)] = 1.0
    k_pr = float(np.linalg.solve(M, -e_q)[-1]) * float(inertia_ratio)
    tau_s = alpha_lag_s(lon)
    if "r_rad_s" not in full:
        return 0.0, turn_gains(host_lin)[1], k_pr, tau_s
    a_r = np.asarray(host_lin.A)[[full.index(n) for n in keep], full.index("r_rad_s")]
    return float(np.linalg.solve(M, -a_r)[-1]), turn_gains(host_lin)[1], k_pr, tau_s


def alpha_lag_s(lon: ct.StateSpace) -> float:
    """Time constant of alpha with q held and the elevator meeting the q-dot row, s.

    ``-1 / (Z_alpha - Z_de M_alpha / M_de)`` of the longitudinal subsystem ``lon``
    (:func:`longitudinal_subsystem`), ``Z``/``M`` its alpha and q rows; the elevator's
    column is the servo state ``elevator_rad`` when it has one (the servo is fast next
    to this mode), else the command input (see :func:`turn_coupling_gains`).
    """
    labels = list(lon.state_labels)
    A = np.asarray(lon.A)
    i_a, i_q = _index(labels, ("alpha_rad", "alpha")), _index(labels, Q_NAMES)
    if "elevator_rad" in labels:
        col = A[:, labels.index("elevator_rad")]
    else:
        col = np.asarray(lon.B)[:, _index(list(lon.input_labels), ELEVATOR_INPUTS)]
    lam = A[i_a, i_a] - col[i_a] * A[i_q, i_a] / col[i_q]
    if not lam < 0.0:
        raise DesignError(f"turn coupling: alpha with q held is not stable ({lam:.3g} /s)")
    return float(-1.0 / lam)


def _turn_system(lon: ct.StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """:func:`turn_gains`' matrix (the states but q, and the command) and A's q column.

    ``lon`` is the longitudinal subsystem; speed and theta are held (their rows and
    columns dropped).
    """
    labels = list(lon.state_labels)
    held = [n for n in ("vt_fps", "theta_rad") if n in labels]
    keep = [i for i, n in enumerate(labels) if n not in held]
    A = np.asarray(lon.A)[np.ix_(keep, keep)]
    names = [labels[i] for i in keep]
    j_e = _index(list(lon.input_labels), ELEVATOR_INPUTS)
    i_q, i_a = _index(names, Q_NAMES), _index(names, ("alpha_rad", "alpha"))
    if j_e is None or i_q is None or i_a is None:
        raise DesignError(f"turn feedforward: host linearization needs alpha, q and an "
                          f"elevator command; states {labels}, inputs {lon.input_labels}")
    b = np.asarray(lon.B)[keep, j_e]
    unknown = [i for i in range(len(keep)) if i != i_q]
    return np.column_stack([A[:, unknown], b]), A[:, i_q]


def pack_turn_table(phi_rad: np.ndarray, vt_fps: np.ndarray,
                    elevator_rad: np.ndarray) -> np.ndarray:
    """The ``PITCH_P_TT_*`` header and values of a steady-turn elevator table.

    Parameters
    ----------
    phi_rad : ndarray, shape (n_phi,)
        Banks, uniform and ascending, rad.
    vt_fps : ndarray, shape (n_vt,)
        Equivalent airspeeds, uniform and ascending, ft/s.
    elevator_rad : ndarray, shape (n_vt, n_phi)
        Elevator command less the engage trim, rad (vsim.host.turn_trims).

    Returns
    -------
    ndarray
        The six ``PITCH_P_TT_*`` values, then the ``n_vt * n_phi`` of the table (the
        law puts them at ``PITCH_P_SIZE``).
    """
    phi, vt = np.asarray(phi_rad, float), np.asarray(vt_fps, float)
    table = np.asarray(elevator_rad, float)
    if phi.size < 2 or vt.size < 2 or table.shape != (vt.size, phi.size):
        raise DesignError(f"turn table: {vt.size} x {phi.size} grid, values {table.shape}")
    for name, axis in (("bank", phi), ("airspeed", vt)):  # the lookup takes a step, not a list
        steps = np.diff(axis)
        if not np.all(steps > 0.0) or np.ptp(steps) > 1e-9 * abs(axis).max():
            raise DesignError(f"turn table: the {name} grid {axis.tolist()} is not uniform "
                              "and ascending")
    head = [phi[0], (phi[-1] - phi[0]) / (phi.size - 1), phi.size,
            vt[0], (vt[-1] - vt[0]) / (vt.size - 1), vt.size]
    return np.concatenate([head, table.reshape(-1)])


@jit
def _grid_at(x: float, x0: float, dx: float, n: int) -> tuple[int, float]:
    """Cell and fraction of ``x`` on a uniform grid, held at its ends."""
    u = min(max((x - x0) / dx, 0.0), n - 1.0)
    i = min(int(u), n - 2)
    return i, u - i


@jit
def equivalent_airspeed_fps(vt_fps: float, h_ft: float) -> float:
    """``vt sqrt(sigma)``, sigma the ISA troposphere's density ratio at ``h_ft``, ft/s.

    The turn table's speed axis: the 45 deg turn at constant theta descends 850 ft in
    40 s, and the elevator of a load factor follows the dynamic pressure, not the true
    airspeed (2.6 % more density there: 0.2 deg less alpha). The ISA formula matches
    JSBSim's ``atmosphere/sigma`` to 1e-5 from 650 to 3000 ft.
    """
    return vt_fps * math.sqrt((1.0 - 6.87559e-6 * h_ft) ** 4.25588)


@jit
def turn_table_rad(phi_rad: float, veas_fps: float, P: np.ndarray) -> float:
    """The steady turn's elevator from the host's turn trims (:func:`pack_turn_table`), rad.

    Bilinear in bank and equivalent airspeed (:func:`equivalent_airspeed_fps`), held at
    the grid's edges.
    """
    n_phi, n_vt = int(P[PITCH_P_TT_NPHI]), int(P[PITCH_P_TT_NVT])
    j, fp = _grid_at(phi_rad, P[PITCH_P_TT_PHI0], P[PITCH_P_TT_DPHI], n_phi)
    i, fv = _grid_at(veas_fps, P[PITCH_P_TT_VT0], P[PITCH_P_TT_DVT], n_vt)
    k = PITCH_P_SIZE + i * n_phi + j
    lo = P[k] * (1.0 - fp) + P[k + 1] * fp
    hi = P[k + n_phi] * (1.0 - fp) + P[k + n_phi + 1] * fp
    return lo * (1.0 - fv) + hi * fv


@jit
def turn_elevator_rad(theta_rad: float, phi_rad: float, beta_rad: float, p_rad_s: float,
                      r_rad_s: float, veas_fps: float, P: np.ndarray, S: np.ndarray
                      ) -> float:
    """The turn's steady elevator (:func:`turn_gains`) at the host's attitude now, rad.

    With ``PITCH_P_TURN_R`` and ``PITCH_P_TURN_SLIP`` set (:func:`turn_coupling_gains`,
    ``[long] turn_coupling``) also the yaw rate's and the sideslip roll's, and with
    ``PITCH_P_TURN_PR`` the roll-in's inertial coupling; with a turn table
    (``PITCH_P_TT_NPHI`` > 0, ``[long] turn_trims``) the steady part is the host's
    turn trims' instead of the linearized gains'. When all of those are 0 the sum is
    the steady gains' bit for bit.

    Parameters
    ----------
    theta_rad, phi_rad, beta_rad : float
        The host's pitch, bank and sideslip, rad.
    p_rad_s, r_rad_s : float
        The host's body roll and yaw rates, rad/s (right roll, nose right positive).
    veas_fps : float
        The host's equivalent airspeed, ft/s (:func:`equivalent_airspeed_fps`; read by
        the turn table only).
    P : ndarray
        The law's parameters (``PITCH_P_TURN_*``, ``PITCH_P_G_OVER_V``, ``PITCH_P_TT_*``).
    """
    # alpha-dot's roll-in-sideslip share, alpha ~ 0: -tan(beta) p (turn_coupling_gains),
    # through the lag of the alpha it moves (turn_coupling_gains' tau)
    slip = -(P[PITCH_P_TURN_SLIP] * math.tan(beta_rad) * p_rad_s)
    if P[PITCH_P_SLIP_LAG] > 0.0:
        S[PITCH_S_SLIP] += (slip - S[PITCH_S_SLIP]) * P[PITCH_P_SLIP_LAG]
        slip = S[PITCH_S_SLIP]
    if P[PITCH_P_TT_NPHI] > 0.0:
        # the trims hold the steady turn's yaw rate share (k_r r) too
        return turn_table_rad(phi_rad, veas_fps, P) + slip + P[PITCH_P_TURN_PR] * p_rad_s * r_rad_s
    c = math.cos(phi_rad)
    q_turn = r_rad_s * math.sin(phi_rad) / c
    f_turn = P[PITCH_P_G_OVER_V] * math.cos(theta_rad) * (c - 1.0)
    steady = P[PITCH_P_TURN_Q] * q_turn + P[PITCH_P_TURN_G] * f_turn
    coupling = P[PITCH_P_TURN_R] * r_rad_s + slip
    if P[PITCH_P_TURN_PR] != 0.0:
        coupling += P[PITCH_P_TURN_PR] * p_rad_s * r_rad_s
    return steady + coupling


@jit
def euler_pitch_rate(q_rad_s: float, r_rad_s: float, phi_rad: float) -> float:
    """The host's Euler pitch rate, theta-dot = q cos(phi) - r sin(phi), rad/s.

    The model's q is its theta-dot (a wings-level linear model); the host's body q
    is not in a bank: ``q = theta-dot cos(phi) + psi-dot cos(theta) sin(phi)``, so a
    turn at 45 deg of bank on the B-26 (psi-dot 9 deg/s) puts 6 deg/s of body q on a
    constant theta. The law's rate term compares like with like
    (docs/longitudinal_vss.md, "Axes of the rate term").

    Parameters
    ----------
    q_rad_s, r_rad_s : float
        The host's body pitch and yaw rates, rad/s (nose up, nose right positive).
    phi_rad : float
        The host's bank, rad (right wing down positive).
    """
    return q_rad_s * math.cos(phi_rad) - r_rad_s * math.sin(phi_rad)


@jit
def euler_pitch_rates(q_rad_s: np.ndarray, r_rad_s: np.ndarray, phi_rad: np.ndarray
                      ) -> np.ndarray:
    """:func:`euler_pitch_rate` sample by sample (a run's history), rad/s; arrays of
    one length (a ValueError otherwise)."""
    if len(r_rad_s) != len(q_rad_s) or len(phi_rad) != len(q_rad_s):
        raise ValueError("euler_pitch_rates: q, r and phi of different lengths")
    out = np.empty(len(q_rad_s))
    for i in range(len(out)):
        out[i] = euler_pitch_rate(q_rad_s[i], r_rad_s[i], phi_rad[i])
    return out


@jit
def pitch_command(theta_err_rad: float, q_err_rad_s: float, delta_ff_rad: float,
                  P: np.ndarray, S: np.ndarray) -> float:
    """Elevator command (absolute, rad) for this step; advances the integral in ``S``.

    Parameters
    ----------
    theta_err_rad : float
        theta_m - theta_a (perturbations), rad.
    q_err_rad_s : float
        q_m - theta-dot_a (:func:`euler_pitch_rate`), rad/s.
    delta_ff_rad : float
        The feedforward elevator, rad.
    P, S : ndarray
        The law's parameters and state (module constants ``PITCH_P_*``, ``PITCH_S_*``).
    """
    if P[PITCH_P_I_ON] != 0.0:
        # forward-Euler integral, held to INTEGRAL_LIMIT_RAD of elevator (anti-windup)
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


class PitchFollowingLaw:
    """The law, evaluated once per host step: a thin wrapper of :func:`pitch_command`.

    The feedforward elevator is computed by the analog computer
    (:class:`vsim.sim.frame.AnalogComputer`, which steps the filter of
    :func:`design_feedforward` with the model) and passed in.

    Parameters
    ----------
    gains : PitchGains
    elevator_trim_rad : float
        Host trim elevator, rad.
    dt_s : float
        Step, s (for the integral).
    turn : (k_q, k_f, g_over_v_1_s), optional
        The turn feedforward's gains (:func:`turn_gains`) and g/V at engage, 1/s;
        None: no turn feedforward.
    coupling : (k_r, k_slip[, k_pr, tau_s]), optional
        With ``turn``: the roll-in's couplings and the sideslip roll's lag
        (:func:`turn_coupling_gains`); None: 0.
    turn_table : ndarray, optional
        With ``turn``: :func:`pack_turn_table`'s values, the steady turn's elevator from
        the host's turn trims, in place of ``turn``'s linearized gains (``k_r`` is then
        dropped too: the trims hold the steady yaw rate's share); None: no table.
    """

    def __init__(self, gains: PitchGains, elevator_trim_rad: float, dt_s: float,
                 turn: tuple[float, float, float] | None = None,
                 coupling: tuple[float, ...] | None = None,
                 turn_table: np.ndarray | None = None) -> None:
        self.gains = gains
        self.elevator_trim_rad = float(elevator_trim_rad)
        self.dt_s = float(dt_s)
        self._i_lim = INTEGRAL_LIMIT_RAD / abs(gains.k_i) if gains.k_i else 0.0
        table = turn_table if turn is not None and turn_table is not None else np.zeros(0)
        P = np.zeros(PITCH_P_SIZE + max(table.size - 6, 0))
        P[PITCH_P_TRIM] = self.elevator_trim_rad
        P[PITCH_P_DT] = self.dt_s
        P[PITCH_P_K_THETA] = gains.k_theta
        P[PITCH_P_K_Q] = gains.k_q
        P[PITCH_P_K_I] = gains.k_i
        P[PITCH_P_I_ON] = 1.0 if gains.k_i else 0.0
        P[PITCH_P_I_LIM] = self._i_lim
        if turn is not None:  # (k_q, k_f) of turn_gains and g/V at engage, 1/s
            P[PITCH_P_TURN_Q], P[PITCH_P_TURN_G], P[PITCH_P_G_OVER_V] = turn
            if coupling is not None:
                P[PITCH_P_TURN_R], P[PITCH_P_TURN_SLIP] = coupling[:2]
                if len(coupling) > 3:  # the pr gain, and the alpha lag's time constant
                    P[PITCH_P_TURN_PR] = coupling[2]
                    P[PITCH_P_SLIP_LAG] = self.dt_s / coupling[3]
            if table.size:
                P[PITCH_P_TT_PHI0:PITCH_P_TT_NVT + 1] = table[:6]
                P[PITCH_P_SIZE:] = table[6:]
        self._P = P
        self._S = np.zeros(PITCH_S_SIZE)

    @property
    def integral_rad_s(self) -> float:
        """Integrated pitch-angle error, rad s."""
        return float(self._S[PITCH_S_INTEGRAL])

    @property
    def delta_i_rad(self) -> float:
        """The integral's share of the elevator command, rad."""
        return float(self._S[PITCH_S_DELTA_I])

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the law's parameters and state, for the compiled loop."""
        return self._P.copy(), self._S.copy()

    def command(
        self, theta_err_rad: float, q_err_rad_s: float, delta_ff_rad: float = 0.0
    ) -> float:
        """Elevator command (absolute, rad) for this step; advances the integral.

        ``theta_err_rad`` = theta_m - theta_a, ``q_err_rad_s`` = q_m - theta-dot_a
        (the host's Euler pitch rate, :func:`euler_pitch_rate`; perturbations),
        ``delta_ff_rad`` the feedforward elevator.
        """
        return pitch_command(float(theta_err_rad), float(q_err_rad_s), float(delta_ff_rad),
                             self._P, self._S)
