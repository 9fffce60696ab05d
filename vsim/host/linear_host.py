"""A linear stand-in for the JSBSim host: a B-26-like airplane in python-control.

:class:`LinearHost` implements the methods of :class:`vsim.host.jsbsim_host.Host` that
the runner uses (``trim``, ``reset``, ``read``, ``command``, ``step``,
``linearize``, ``t_s``, ``mass_slug``, ``trim_result``, ``set_wind``,
``set_turbulence``), so the model-following law, the safety trips and the
runner can be built and tested in milliseconds, and a test can check the
law against a plant whose dynamics are known exactly.

The airplane is *invented*, not a B-26 data set: stability-axis
small-perturbation derivatives of a 29,000 lb twin at 206 ft/s with flaps
down, chosen so that its lift slope is about twice the C-5A's at the same
speed (L_alpha = 0.75 /s against seed 001 Appendix I z_alpha = -0.3875 /s),
the property Figure 11 of seed 001 turns on. Surfaces are driven by
first-order servos (time constant 0.05 s, position limits +/-20 deg),
thrust by a first-order engine lag (0.3 s).

Signs follow docs/conventions.md (elevator trailing edge down positive,
nose down; aileron positive rolls left; rudder positive yaws nose left).

``LinearHost("linear_dlc")`` is the same airplane fitted with force controls
(:data:`DLC_AIRPLANE`): direct-lift flaps and side-force surfaces, each behind a
first-order servo, for the ``six_dof`` VSS mode (docs/six_dof.md). Their derivatives
are stated assumptions of the same invented kind, sized as TIFS-class force controls
(about +/-0.3 g of direct lift and +/-0.15 g of side force at full travel).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from operator import itemgetter
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.linalg import expm

from vsim.core.errors import TrimError, VsimError
from vsim.core.flight import INDEX, MEASUREMENTS, Trim
from vsim.core.statespace import StateSpace
from vsim.core.units import DEG2RAD, G_FPS2
from vsim.host.protocol import ForceControls, ForceServo, LateralServos

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

STATES = (
    "dV_fps", "alpha_rad", "theta_rad", "q_rad_s", "h_ft", "elevator_rad", "dthrust_lbf",
    "beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad", "aileron_rad", "rudder_rad",
)
INPUTS = ("elevator_cmd_rad", "aileron_cmd_rad", "rudder_cmd_rad", "throttle")
#: The force controls' servo states and command inputs (a host with force controls; the
#: names of vsim.host.linearize's FORCE_INPUTS, B26-DLC's)
FORCE_STATES = ("dlc_rad", "sideforce_rad")
FORCE_INPUTS = ("dlc_cmd_rad", "sideforce_cmd_rad")
#: The names :class:`LinearHost` answers to: the plain stand-in, and it with force controls
LINEAR_AIRCRAFT = ("linear", "linear_dlc")
OUTPUTS = (
    "theta_rad", "q_rad_s", "alpha_rad", "vt_fps", "gamma_rad", "h_dot_fps", "n_z_g",
    "beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "thrust_lbf",
)


@dataclass(frozen=True)
class LinearAirplane:
    """Derivatives of the linear stand-in (stability axes, ft, s, rad).

    ``L_*`` are flight-path-rate derivatives: ``gamma_dot = L_V dV + L_alpha
    alpha + L_de delta_e`` (1/s per unit), ``alpha_dot = q - gamma_dot``.
    """

    vt_fps: float = 206.0
    mass_slug: float = 900.0
    alpha0_deg: float = 4.0
    X_V: float = -0.045
    X_alpha: float = 12.0
    L_alpha: float = 0.75
    L_de: float = 0.05
    M_V: float = 0.0
    M_alpha: float = -2.0
    M_q: float = -1.6
    M_de: float = -3.0
    servo_tau_s: float = 0.05
    surface_limit_rad: float = 20.0 * DEG2RAD
    engine_tau_s: float = 0.3
    thrust_per_throttle_lbf: float = 6000.0
    throttle0: float = 0.5
    drag0_lbf: float = 2900.0
    elevator0_rad: float = -2.0 * DEG2RAD
    Y_beta: float = -0.2
    L_beta: float = -4.0
    L_p: float = -3.0
    L_r: float = 0.8
    L_da: float = -6.0
    L_dr: float = 0.3
    N_beta: float = 2.0
    N_p: float = -0.1
    N_r: float = -0.4
    N_da: float = 0.1
    N_dr: float = -1.5
    # --- force controls (none: no servos). Direct lift: flight-path rate, pitch and
    # speed derivatives per rad of flap about its approach setting; side force: sideslip
    # rate, roll and yaw accelerations per rad of surface (positive pushes right).
    force_servos: tuple[ForceServo, ...] = ()
    L_dlc: float = 0.0  # gamma-dot per rad, 1/s (0.15: 0.33 g at 20 deg and 206 ft/s)
    M_dlc: float = 0.0  # q-dot per rad, 1/s^2 (nose down: an aft flap's centre of lift)
    X_dlc: float = 0.0  # V-dot per rad, ft/s^2 (the flap's drag)
    Y_sf: float = 0.0  # beta-dot per rad, 1/s (0.08: 0.18 g at 20 deg)
    L_sf: float = 0.0  # p-dot per rad, 1/s^2 (surfaces below the wing: a small roll)
    N_sf: float = 0.0  # r-dot per rad, 1/s^2 (surfaces near the CG: a small yaw)


#: The stand-in with direct-lift flaps and side-force surfaces (stated assumptions:
#: +/-20 deg of each from the rigging, 60 deg/s, a 0.05 s servo like the other surfaces).
DLC_AIRPLANE = LinearAirplane(
    force_servos=tuple(ForceServo(name, (-20.0 * DEG2RAD, 20.0 * DEG2RAD), 20.0,
                                  60.0 * DEG2RAD) for name in ("dlc", "sideforce")),
    L_dlc=0.15, M_dlc=-0.3, X_dlc=-3.0, Y_sf=0.08, L_sf=0.05, N_sf=-0.1,
)


class LinearHost:
    """The linear airplane behind the :class:`vsim.host.jsbsim_host.Host` interface.

    Parameters
    ----------
    aircraft : str
        ``"linear"``, or ``"linear_dlc"`` (:data:`DLC_AIRPLANE`, force controls fitted).
    dt_s : float
        Step, s (exact zero-order-hold discretization).
    airplane : LinearAirplane
        Derivatives; the default is the B-26-like stand-in.
    """

    #: the stand-in has no drag petals (vsim.host.protocol.ForceControlHost)
    speed_brake: ForceServo | None = None
    #: nor inertial coupling: its pitch equation has no p r term
    inertia_ratio_pr: float = 0.0

    def __init__(
        self, aircraft: str = "linear", dt_s: float = 1.0 / 120.0,
        airplane: LinearAirplane | None = None,
    ) -> None:
        if aircraft not in LINEAR_AIRCRAFT:
            raise VsimError(f"LinearHost: aircraft must be one of {', '.join(LINEAR_AIRCRAFT)}, "
                            f"got {aircraft!r}")
        self.aircraft = aircraft
        self.dt_s = float(dt_s)
        self.ap = airplane or (DLC_AIRPLANE if aircraft == "linear_dlc" else LinearAirplane())
        #: the force controls' servos by name (B26-DLC's ``force_servos``); empty: none
        self.force_servos: dict[str, ForceServo] = {s.name: s for s in self.ap.force_servos}
        fc = self.has_force_controls
        self.states = STATES + (FORCE_STATES if fc else ())
        self.inputs = INPUTS + (FORCE_INPUTS if fc else ())
        self.mass_slug = self.ap.mass_slug
        #: CG above the wheels, ft: stated, the B26's (its gear 90 in below the CG,
        #: models/aircraft/B26/B26.xml); the linear airplane has no contact points
        self.gear_height_ft = 7.5
        self.trim_result: Trim | None = None
        self._gamma0 = 0.0
        self._sys: ct.StateSpace | None = None
        self.t_s = 0.0
        self._throttle = 0.0
        self._side_gust: Callable[[float], float] | None = None
        self._gust_beta = np.zeros(len(STATES))  # the state derivative per rad of v_g/V

    # --- Host interface -------------------------------------------------------------
    def trim(self, cond: Any) -> Trim:
        """Trim at ``cond`` (needs ``vt_fps``, ``gamma_deg``, ``h_ft``)."""
        if abs(cond.vt_fps - self.ap.vt_fps) > 0.2 * self.ap.vt_fps:
            raise TrimError(
                f"linear host: derivatives hold near {self.ap.vt_fps:.0f} ft/s only, "
                f"condition asks vt_fps={cond.vt_fps}"
            )
        self._gamma0 = cond.gamma_deg * DEG2RAD
        self._h0 = float(cond.h_ft)
        self._sys = self._build()
        n, m = len(self.states), len(self.inputs)
        self._phi = expm(
            np.block([[self._sys.A, self._sys.B], [np.zeros((m, n + m))]]) * self.dt_s
        )
        # the side gust's input: the beta column of A, all aerodynamic here (Y_beta,
        # L_beta, N_beta), held over a step as the commands are
        ib = STATES.index("beta_rad")
        col = np.zeros((n + 1, n + 1))
        col[:n, :n], col[:n, n] = self._sys.A, self._sys.A[:, ib]
        self._gust_beta = self._sys.A[:, ib].copy()
        self._gust_gamma = expm(col * self.dt_s)[:n, n]
        weight = self.ap.mass_slug * G_FPS2
        thrust0 = self.ap.drag0_lbf + weight * math.sin(self._gamma0)
        rho = 0.0023769 * (1.0 - 6.875e-6 * cond.h_ft) ** 4.256  # ISA troposphere
        qbar = 0.5 * rho * self.ap.vt_fps**2
        self.trim_result = Trim(
            condition=cond, aircraft="linear",
            alpha_deg=self.ap.alpha0_deg, theta_deg=self.ap.alpha0_deg + cond.gamma_deg,
            beta_deg=0.0, phi_deg=0.0, gamma_deg=cond.gamma_deg, vt_fps=self.ap.vt_fps,
            elevator_rad=self.ap.elevator0_rad, aileron_rad=0.0, rudder_rad=0.0,
            throttle=self.ap.throttle0, thrust_lbf=thrust0, mass_slug=self.ap.mass_slug,
            weight_lbf=weight, flaps_deg=30.0, gear_down=bool(cond.gear_down),
            qbar_psf=qbar, rho_slug_ft3=rho, cl=weight / (qbar * 540.0),
            extra={"note": "linear stand-in host (vsim.host.linear_host), invented derivatives"},
        )
        self.reset()
        return self.trim_result

    def reset(self) -> None:
        """Back to the trimmed state at t = 0."""
        self._need_trim()
        self.x = np.zeros(len(self.states))
        self.x[STATES.index("h_ft")] = self._h0
        self.u = np.zeros(len(self.inputs))
        self.t_s = 0.0
        self._north = 0.0
        self._east = 0.0

    def command(
        self, elevator_rad: float, aileron_rad: float, rudder_rad: float, throttle: float
    ) -> None:
        """Servo commands, absolute (rad, throttle 0..1), clipped at the surface limits."""
        tr = self._need_trim()
        lim = self.ap.surface_limit_rad
        self._throttle = throttle
        u = self.u
        u[0] = float(np.clip(elevator_rad, -lim, lim)) - tr.elevator_rad
        u[1] = float(np.clip(aileron_rad, -lim, lim)) - tr.aileron_rad
        u[2] = float(np.clip(rudder_rad, -lim, lim)) - tr.rudder_rad
        u[3] = float(np.clip(throttle, 0.0, 1.0)) - tr.throttle

    @property
    def has_force_controls(self) -> bool:
        """Whether the host has direct-lift flaps and side-force surfaces (linear_dlc)."""
        return bool(self.force_servos)

    def command_forces(self, dlc_rad: float, sideforce_rad: float,
                       speedbrake_rad: float = 0.0) -> None:
        """The force controls' commands (rad from their rigging), clipped at their travel;
        ``speedbrake_rad`` is ignored (the stand-in has no drag petals)."""
        self._need_force()
        for k, (name, value) in enumerate((("dlc", dlc_rad), ("sideforce", sideforce_rad))):
            lo, hi = self.force_servos[name].travel_rad
            self.u[4 + k] = float(np.clip(value, lo, hi))

    def speed_brake_drag_lbf(self) -> float:
        """0 lbf: the stand-in has no drag petals (:attr:`speed_brake` None)."""
        return 0.0

    def force_positions(self) -> ForceControls:
        """The direct-lift flap and side-force surface positions, rad."""
        if not self.has_force_controls:
            return ForceControls(0.0, 0.0)
        n = len(STATES)
        return ForceControls(float(self.x[n]), float(self.x[n + 1]))

    def inner_io(self) -> tuple[Callable[[], tuple[float, ...]],
                                Callable[[float, float, float], None], Callable[[], None]]:
        """The inner loop's reads (theta, q, beta, p, r, phi), servo writes and step.

        The surfaces are commanded with the last :meth:`command`'s throttle.
        """
        pick = itemgetter(*(INDEX[n] for n in ("theta_rad", "q_rad_s", "beta_rad", "p_rad_s",
                                               "r_rad_s", "phi_rad")))

        def read() -> tuple[float, ...]:
            return pick(self.read().tolist())

        def command_surfaces(elevator_rad: float, aileron_rad: float, rudder_rad: float
                             ) -> None:
            self.command(elevator_rad, aileron_rad, rudder_rad, self._throttle)

        return read, command_surfaces, self.step

    def servo_io(self) -> tuple[Callable[[float], None], Callable[[float], None],
                                Callable[[float], None], Callable[[float], None],
                                Callable[[], None]]:
        """The every-step loop's setters and step: the values are held and go to
        :meth:`command` together at the step (with the last throttle set)."""
        held = [0.0, 0.0, 0.0]

        def put(i: int) -> Callable[[float], None]:
            def set_one(value: float) -> None:
                held[i] = value
            return set_one

        def set_throttle(throttle: float) -> None:
            self._throttle = throttle

        def step() -> None:
            self.command(held[0], held[1], held[2], self._throttle)
            self.step()

        return put(0), put(1), put(2), set_throttle, step

    def step(self) -> None:
        """Advance one ``dt_s`` (exact for the linear dynamics with held commands)."""
        self._need_trim()
        v, gam, psi = self._speed_path_heading()
        n = len(self.states)
        self.x = self._phi[:n, :n] @ self.x + self._phi[:n, n:] @ self.u
        if self._side_gust is not None:  # held at the step's midpoint
            self.x += self._gust_gamma * (self._side_gust(self.t_s + 0.5 * self.dt_s)
                                          / self.ap.vt_fps)
        self.x[STATES.index("h_ft")] += self.dt_s * self.ap.vt_fps * math.sin(self._gamma0)
        self._north += self.dt_s * v * math.cos(gam) * math.cos(psi)
        self._east += self.dt_s * v * math.cos(gam) * math.sin(psi)
        self.t_s += self.dt_s

    def read(self) -> np.ndarray:
        """Measurements in :data:`MEASUREMENTS` order (absolute values, conventions' signs)."""
        tr = self._need_trim()
        x = dict(zip(self.states, self.x, strict=True))
        beta_g = self.gust()[0] / self.ap.vt_fps
        xdot = self._sys.A @ self.x + self._sys.B @ self.u + self._gust_beta * beta_g
        d = dict(zip(self.states, xdot, strict=True))
        v, gam, psi = self._speed_path_heading()
        gamma_dot = d["theta_rad"] - d["alpha_rad"]
        values = {
            "theta_rad": tr.theta_deg * DEG2RAD + x["theta_rad"],
            "q_rad_s": x["q_rad_s"],
            "alpha_rad": tr.alpha_deg * DEG2RAD + x["alpha_rad"],
            "beta_rad": x["beta_rad"] + beta_g,  # the vane's: air-relative
            "p_rad_s": x["p_rad_s"],
            "r_rad_s": x["r_rad_s"],
            "phi_rad": x["phi_rad"],
            "psi_rad": psi,
            "vt_fps": v,
            "gamma_rad": gam,
            "h_dot_fps": v * math.sin(gam),
            "n_z_g": self.ap.vt_fps / G_FPS2 * gamma_dot,
            "h_ft": x["h_ft"],
            "h_agl_ft": x["h_ft"],
            "north_ft": self._north,
            "east_ft": self._east,
            "thrust_lbf": tr.thrust_lbf + x["dthrust_lbf"],
            "elevator_rad": tr.elevator_rad + x["elevator_rad"],
            "aileron_rad": tr.aileron_rad + x["aileron_rad"],
            "rudder_rad": tr.rudder_rad + x["rudder_rad"],
            "q_dot_rad_s2": d["q_rad_s"],
            "throttle": tr.throttle + self.u[3],
            "p_dot_rad_s2": d["p_rad_s"],
            "r_dot_rad_s2": d["r_rad_s"],
        }
        return np.array([values.get(name, 0.0) for name in MEASUREMENTS])

    def linearize(self) -> ct.StateSpace:
        """The continuous linear model, perturbations about trim, named signals."""
        self._need_trim()
        return self._sys

    def linearize_matrices(self) -> StateSpace:
        """:meth:`linearize` as matrices and names (vsim.core.statespace)."""
        return StateSpace.of(self.linearize())

    def lateral_servos(self) -> LateralServos:
        """Its aileron and rudder servos: the airplane's one travel and lag for both, no
        rate limit, and no delay (its step is the exact zero-order hold of its commands)."""
        lim, tau = self.ap.surface_limit_rad, self.ap.servo_tau_s
        return LateralServos(limit_rad=(lim, lim), lag_s=(tau, tau),
                             rate_limit_rad_s=(math.inf, math.inf), input_delay_steps=0)

    def set_wind(self, north_fps: float, east_fps: float, down_fps: float) -> None:
        """Accepted and ignored: the linear host has no atmosphere."""

    def set_turbulence(self, severity: float, w20_fps: float = 0.0, seed: int = 0) -> None:
        """Only ``severity == 0`` (no turbulence model in the linear host; see
        :meth:`set_side_gust` for a known gust)."""
        if severity:
            raise VsimError("linear host: no turbulence model; set turbulence severity 0")

    def set_side_gust(self, v_g_fps: Callable[[float], float] | None) -> None:
        """A known side gust, for tests: ``v_g_fps(t_s)``, ft/s, or None (calm air).

        It enters as JSBSim's turbulence does, as an air-relative offset of the
        sideslip the aerodynamics act on, ``beta + v_g/V`` (the columns of Y_beta,
        L_beta, N_beta), held over each step at its midpoint; :meth:`read`'s
        ``beta_rad`` is the air-relative one, as a vane senses it.
        """
        self._side_gust = v_g_fps

    @property
    def gusty(self) -> bool:
        """Whether a side gust is set (:meth:`set_side_gust`)."""
        return self._side_gust is not None

    def gust(self) -> tuple[float, float, float]:
        """The gust now: ``(v_g_fps, p_g_rad_s, r_g_rad_s)`` (no gust rates here).

        Signs as :meth:`vsim.host.jsbsim_host.Host.gust`.
        """
        if self._side_gust is None:
            return 0.0, 0.0, 0.0
        return float(self._side_gust(self.t_s)), 0.0, 0.0

    def gust_longitudinal(self) -> tuple[float, float]:
        """No longitudinal gust here: ``(u_g_fps, w_g_fps) = (0, 0)``."""
        return 0.0, 0.0

    # --- internals -------------------------------------------------------------------
    def _need_trim(self) -> Trim:
        if self.trim_result is None:
            raise VsimError("linear host: call trim(condition) first")
        return self.trim_result

    def _need_force(self) -> None:
        if not self.has_force_controls:
            raise VsimError(f"linear host {self.aircraft!r}: no force controls "
                            "(aircraft \"linear_dlc\" has them)")

    def _speed_path_heading(self) -> tuple[float, float, float]:
        x = dict(zip(self.states, self.x, strict=True))
        v = self.ap.vt_fps + x["dV_fps"]
        gam = self._gamma0 + x["theta_rad"] - x["alpha_rad"]
        return v, gam, x["psi_rad"]

    def _build(self) -> ct.StateSpace:
        import control as ct

        ap = self.ap
        n = len(self.states)
        i = {s: k for k, s in enumerate(self.states)}
        A = np.zeros((n, n))
        B = np.zeros((n, len(self.inputs)))
        g, v0, g0 = G_FPS2, ap.vt_fps, self._gamma0
        L_V = 2.0 * g * math.cos(g0) / v0**2  # lift grows as V^2 at fixed alpha
        # flight-path rate row (gamma = theta - alpha), used in V-dot and alpha-dot
        gd = np.zeros(n)
        gd[i["dV_fps"]] = L_V
        gd[i["alpha_rad"]] = ap.L_alpha
        gd[i["elevator_rad"]] = ap.L_de
        if self.has_force_controls:
            self._force_rows(A, B, gd, i)
        # V-dot: drag, lift-tilt, gravity along the path, thrust
        A[i["dV_fps"], i["dV_fps"]] = ap.X_V
        A[i["dV_fps"], i["alpha_rad"]] = ap.X_alpha + g * math.cos(g0)
        A[i["dV_fps"], i["theta_rad"]] = -g * math.cos(g0)
        A[i["dV_fps"], i["dthrust_lbf"]] = 1.0 / ap.mass_slug
        # alpha-dot = q - gamma-dot
        A[i["alpha_rad"], :] = -gd
        A[i["alpha_rad"], i["q_rad_s"]] += 1.0
        A[i["theta_rad"], i["q_rad_s"]] = 1.0
        A[i["q_rad_s"], i["dV_fps"]] = ap.M_V
        A[i["q_rad_s"], i["alpha_rad"]] = ap.M_alpha
        A[i["q_rad_s"], i["q_rad_s"]] = ap.M_q
        A[i["q_rad_s"], i["elevator_rad"]] = ap.M_de
        # perturbation of h-dot = V0 cos(gamma0) * gamma; trim sink added in step()
        A[i["h_ft"], i["theta_rad"]] = v0 * math.cos(g0)
        A[i["h_ft"], i["alpha_rad"]] = -v0 * math.cos(g0)
        A[i["elevator_rad"], i["elevator_rad"]] = -1.0 / ap.servo_tau_s
        B[i["elevator_rad"], 0] = 1.0 / ap.servo_tau_s
        A[i["dthrust_lbf"], i["dthrust_lbf"]] = -1.0 / ap.engine_tau_s
        B[i["dthrust_lbf"], 3] = ap.thrust_per_throttle_lbf / ap.engine_tau_s
        # lateral-directional
        a0 = ap.alpha0_deg * DEG2RAD
        A[i["beta_rad"], i["beta_rad"]] = ap.Y_beta
        A[i["beta_rad"], i["p_rad_s"]] = math.sin(a0)
        A[i["beta_rad"], i["r_rad_s"]] = -math.cos(a0)
        A[i["beta_rad"], i["phi_rad"]] = g / v0
        for row, (lb, lp, lr, lda, ldr) in {
            "p_rad_s": (ap.L_beta, ap.L_p, ap.L_r, ap.L_da, ap.L_dr),
            "r_rad_s": (ap.N_beta, ap.N_p, ap.N_r, ap.N_da, ap.N_dr),
        }.items():
            A[i[row], i["beta_rad"]] = lb
            A[i[row], i["p_rad_s"]] = lp
            A[i[row], i["r_rad_s"]] = lr
            A[i[row], i["aileron_rad"]] = lda
            A[i[row], i["rudder_rad"]] = ldr
        A[i["phi_rad"], i["p_rad_s"]] = 1.0
        A[i["psi_rad"], i["r_rad_s"]] = 1.0
        for s, k in (("aileron_rad", 1), ("rudder_rad", 2)):
            A[i[s], i[s]] = -1.0 / ap.servo_tau_s
            B[i[s], k] = 1.0 / ap.servo_tau_s
        # outputs (perturbations)
        C = np.zeros((len(OUTPUTS), n))
        for k, name in enumerate(OUTPUTS):
            if name in i:
                C[k, i[name]] = 1.0
        o = {s: k for k, s in enumerate(OUTPUTS)}
        C[o["vt_fps"], i["dV_fps"]] = 1.0
        C[o["thrust_lbf"], i["dthrust_lbf"]] = 1.0
        C[o["gamma_rad"], i["theta_rad"]] = 1.0
        C[o["gamma_rad"], i["alpha_rad"]] = -1.0
        C[o["h_dot_fps"]] = v0 * (C[o["gamma_rad"]])
        # n_z = (V0/g) gamma_dot = (V0/g) (theta_dot - alpha_dot)
        C[o["n_z_g"]] = v0 / g * (A[i["theta_rad"]] - A[i["alpha_rad"]])
        D = np.zeros((len(OUTPUTS), len(self.inputs)))
        D[o["n_z_g"]] = v0 / g * (B[i["theta_rad"]] - B[i["alpha_rad"]])
        return ct.ss(A, B, C, D, states=list(self.states), inputs=list(self.inputs),
                     outputs=list(OUTPUTS))

    def _force_rows(self, A: np.ndarray, B: np.ndarray, gd: np.ndarray,
                    i: dict[str, int]) -> None:
        """The force controls' servos and derivatives into ``A``, ``B`` and the
        flight-path-rate row ``gd`` (which the alpha-dot row is built from)."""
        ap = self.ap
        gd[i["dlc_rad"]] = ap.L_dlc
        A[i["dV_fps"], i["dlc_rad"]] = ap.X_dlc
        A[i["q_rad_s"], i["dlc_rad"]] = ap.M_dlc
        A[i["beta_rad"], i["sideforce_rad"]] = ap.Y_sf
        A[i["p_rad_s"], i["sideforce_rad"]] = ap.L_sf
        A[i["r_rad_s"], i["sideforce_rad"]] = ap.N_sf
        for state, k in (("dlc_rad", 4), ("sideforce_rad", 5)):
            w = self.force_servos[state[:-4]].bandwidth_rad_s
            A[i[state], i[state]] = -w
            B[i[state], k] = w
