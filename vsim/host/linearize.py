"""Linearizing the host about its trim: a named python-control state-space model.

:class:`Linearization` is the part of :class:`vsim.host.jsbsim_host.Host` that
differentiates JSBSim's own state derivatives and identifies the engines' lags.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.statespace import StateSpace
from vsim.host.model import _SURFACES, FORCE_CONTROLS, _linear_state

_LINEAR_STATES = (
    "vt_fps", "alpha_rad", "theta_rad", "q_rad_s", "h_ft",
    "beta_rad", "phi_rad", "p_rad_s", "r_rad_s", "psi_rad",
)
_FD_STEP = {
    "vt_fps": 0.5, "alpha_rad": 1e-3, "theta_rad": 1e-3, "q_rad_s": 1e-3, "h_ft": 10.0,
    "beta_rad": 1e-3, "phi_rad": 1e-3, "p_rad_s": 1e-3, "r_rad_s": 1e-3, "psi_rad": 1e-3,
}


LINEAR_INPUTS = ("elevator_cmd_rad", "aileron_cmd_rad", "rudder_cmd_rad", "throttle")
LINEAR_OUTPUTS = (
    "theta_rad", "q_rad_s", "alpha_rad", "beta_rad", "p_rad_s", "r_rad_s", "phi_rad",
    "psi_rad", "vt_fps", "gamma_rad", "h_dot_fps", "n_z_g", "h_ft", "thrust_lbf",
    "elevator_rad", "aileron_rad", "rudder_rad", "q_dot_rad_s2",
)
#: A host with force controls (B26-DLC) has these inputs after :data:`LINEAR_INPUTS`,
#: these outputs after :data:`LINEAR_OUTPUTS`, and their servo states after the surfaces'.
FORCE_INPUTS = tuple(f"{f}_cmd_rad" for f in FORCE_CONTROLS)
FORCE_OUTPUTS = (*(f"{f}_rad" for f in FORCE_CONTROLS), "n_y_g")
# rows of Linearization._derivatives after the ten state derivatives
_ROW = {"gamma_rad": 10, "h_dot_fps": 11, "n_z_g": 12, "q_dot_rad_s2": 13, "thrust_lbf": 14,
        "n_y_g": 15}


class Linearization:
    """Linearization, a part of :class:`vsim.host.jsbsim_host.Host` (uses its nodes)."""

    def linearize(self):
        """:meth:`linearize_matrices` as a named python-control StateSpace (for analysis)."""
        return self.linearize_matrices().to_control()

    def linearize_matrices(self) -> StateSpace:
        """Linear model about the trim: a named :class:`vsim.core.statespace.StateSpace`.

        Central differences of JSBSim's own state derivatives (each perturbed state
        is set through JSBSim's initial-condition interface and the full model is
        evaluated in trim mode, where actuators pass straight through), with the
        engines' internal states frozen. The engines and constant-speed propellers
        are two equal first-order lags on thrust, identified from the nonlinear model
        (free-flight throttle steps of +/-0.01; the steady thrust-speed slope with the
        airframe held at V +/- 2 ft/s); the instantaneous thrust-speed slope is in the
        airframe block. Native hosts add their first-order servo states. Leaves the
        host reset to the trim. Steady wind and turbulence are off while linearizing.

        Returns
        -------
        vsim.core.statespace.StateSpace
            States ``vt_fps, alpha_rad, theta_rad, q_rad_s, h_ft, beta_rad, phi_rad,
            p_rad_s, r_rad_s, psi_rad, engine_lag_lbf, thrust_lag_lbf`` (+ ``elevator_rad,
            aileron_rad, rudder_rad`` for native hosts, then ``dlc_rad, sideforce_rad``
            for a host with force controls); inputs :data:`LINEAR_INPUTS` (+
            :data:`FORCE_INPUTS`); outputs :data:`LINEAR_OUTPUTS` (+ :data:`FORCE_OUTPUTS`).
        """
        self._require_trim()
        saved_turb, saved_wind = self._turbulence, self._wind
        self._turbulence, self._wind = None, (0.0, 0.0, 0.0)
        self.reset()
        x0 = _linear_state(self._trim_state)
        surf0 = np.array(self._command[:3]) if self.native else np.array(self._surfaces())
        surf0 = np.concatenate([surf0, np.zeros(len(self._force_command_nodes))])
        th0 = float(self._command[3])
        a_rb, b_s = self._airframe_jacobians(x0, surf0)
        engines = self._engine_lags(x0, th0)
        engines["dthrust_dv_instant_lbf_per_fps"] = a_rb[14, 0]
        b_t = engines.pop("b_t")
        names, A, B, C, D = self._assemble(a_rb, b_s, b_t, engines)
        self._turbulence, self._wind = saved_turb, saved_wind
        self.reset()
        forces = bool(self._force_command_nodes)
        lin = StateSpace(A, B, C, D, tuple(names),
                         (*LINEAR_INPUTS, *(FORCE_INPUTS if forces else ())),
                         (*LINEAR_OUTPUTS, *(FORCE_OUTPUTS if forces else ())),
                         f"{self.aircraft}_linear")
        self.engine_model = {
            "thrust_per_throttle_lbf": float(engines["thrust_per_throttle_lbf"]),
            "dthrust_dv_steady_lbf_per_fps": float(engines["dthrust_dv_steady_lbf_per_fps"]),
            "dthrust_dv_instant_lbf_per_fps": float(engines["dthrust_dv_instant_lbf_per_fps"]),
            "tau_s": engines["tau_s"],
        }
        return lin

    def flap_curve(self, deflections_rad: np.ndarray) -> np.ndarray:
        """The direct-lift flap's own increments over its travel, as :meth:`linearize`
        sees them.

        The airplane is pinned at its trim (wind and turbulence off) with the flap at each
        deflection, the other surfaces at trim, and JSBSim's derivatives evaluated in trim
        mode, as the linearization's central differences are, so the curve's slope at the
        rigging is the linearization's ``dlc`` column. Leaves the host reset to the trim.

        Parameters
        ----------
        deflections_rad : array_like, shape (n,)
            Flap positions about its rigging, rad (positive trailing edge down).

        Returns
        -------
        numpy.ndarray, shape (n, 3)
            V-dot (ft/s^2), alpha-dot (rad/s) and q-dot (rad/s^2) at each deflection, less
            their values at the rigging.
        """
        self._require_trim()
        if not self._force_command_nodes:
            raise VsimError(f"host {self.aircraft!r} has no direct-lift flap")
        saved_turb, saved_wind = self._turbulence, self._wind
        self._turbulence, self._wind = None, (0.0, 0.0, 0.0)
        self.reset()
        x0 = _linear_state(self._trim_state)
        surf0 = np.concatenate([np.array(self._command[:3]),
                                np.zeros(len(self._force_command_nodes))])
        rows = []
        self._fdm.set_trim_status(True)
        try:
            for d in [0.0, *np.asarray(deflections_rad, float)]:
                s = surf0.copy()
                s[3] = d  # FORCE_CONTROLS[0], the flap
                self._set_surfaces(s)
                self._pin(x0)
                rows.append(self._derivatives()[[0, 1, 3]])
            self._set_surfaces(surf0)
        finally:
            self._fdm.set_trim_status(False)
            self._turbulence, self._wind = saved_turb, saved_wind
            self.reset()
        out = np.array(rows)
        return out[1:] - out[0]

    def _airframe_jacobians(self, x0: dict[str, float], surf0: np.ndarray
                            ) -> tuple[np.ndarray, np.ndarray]:
        """Central differences of :meth:`_derivatives` in the states and the surfaces.

        In JSBSim's trim mode (actuators pass straight through, engines frozen).

        Returns
        -------
        a_rb : numpy.ndarray
            (16, 10): d(derivatives)/d(state), per unit of each :data:`_LINEAR_STATES`.
        b_s : numpy.ndarray
            (16, 3): d(derivatives)/d(surface command), per rad (16, 5 with force controls).
        """
        fdm = self._fdm
        nx, ns = len(_LINEAR_STATES), len(surf0)
        fdm.set_trim_status(True)
        try:
            a_rb = np.zeros((len(_ROW) + nx, nx))
            for j, name in enumerate(_LINEAR_STATES):
                h = _FD_STEP[name]
                f = []
                for sgn in (1.0, -1.0):
                    xp = dict(x0)
                    xp[name] += sgn * h
                    self._pin(xp)
                    f.append(self._derivatives())
                a_rb[:, j] = (f[0] - f[1]) / (2.0 * h)
            b_s = np.zeros((len(_ROW) + nx, ns))
            for j in range(ns):
                h = 1e-3
                f = []
                for sgn in (1.0, -1.0):
                    s = surf0.copy()
                    s[j] += sgn * h
                    self._set_surfaces(s)
                    self._pin(x0)
                    f.append(self._derivatives())
                self._set_surfaces(surf0)
                b_s[:, j] = (f[0] - f[1]) / (2.0 * h)
        finally:
            fdm.set_trim_status(False)
        return a_rb, b_s

    def _engine_lags(self, x0: dict[str, float], th0: float) -> dict[str, Any]:
        """The engines and governors identified from the nonlinear model.

        Throttle gain and lag from free-flight throttle steps (+/-0.01, 3 s: the airspeed
        moves < 0.1 ft/s), the steady thrust-speed slope with the airframe held at
        V +/- 2 ft/s while only the engines run, and what a thrust change does to the
        airframe (moment arms, torque and all): the derivatives with the engines settled
        at throttle +/-0.02, airframe held at x0.

        Returns
        -------
        dict
            ``thrust_per_throttle_lbf``, ``tau_s`` (s), ``dthrust_dv_steady_lbf_per_fps``
            and ``b_t`` (16,): d(derivatives)/d(thrust), per lbf.
        """
        tail = max(1, int(round(1.0 / self.dt_s)))
        d_th = 0.01
        steps = [self._throttle_step(th0 + sgn * d_th) for sgn in (1.0, -1.0)]
        thrust_per_throttle = (steps[0][-tail:].mean() - steps[1][-tail:].mean()) / (2 * d_th)
        rise = (steps[0] - steps[1]) / (steps[0][-tail:].mean() - steps[1][-tail:].mean())
        tau_s = _two_lag_fit(rise, self.dt_s)
        dv = 2.0
        settled = []
        for sgn in (1.0, -1.0):
            xv = dict(x0)
            xv["vt_fps"] += sgn * dv
            self.reset()
            settled.append(self._engine_settle(xv, th0)[-tail:].mean())
        dthrust_dv_ss = (settled[0] - settled[1]) / (2 * dv)
        f_thrust = []
        for sgn in (1.0, -1.0):
            self.reset()
            self._engine_settle(x0, th0 + sgn * 0.02)
            self._pin(x0)
            f_thrust.append(self._derivatives())
        b_t = (f_thrust[0] - f_thrust[1]) / (f_thrust[0][14] - f_thrust[1][14])
        return {"thrust_per_throttle_lbf": thrust_per_throttle, "tau_s": tau_s,
                "dthrust_dv_steady_lbf_per_fps": dthrust_dv_ss, "b_t": b_t}

    def _assemble(self, a_rb: np.ndarray, b_s: np.ndarray, b_t: np.ndarray,
                  engines: dict[str, Any]) -> tuple[list[str], np.ndarray, np.ndarray,
                                                    np.ndarray, np.ndarray]:
        """The state names and A, B, C, D of :meth:`linearize` from its pieces."""
        nx, nf = len(_LINEAR_STATES), len(self._force_command_nodes)
        tau_s = engines["tau_s"]
        names = list(_LINEAR_STATES) + ["engine_lag_lbf", "thrust_lag_lbf"]
        if self.native:
            names += [f"{s}_rad" for s in (*_SURFACES, *FORCE_CONTROLS[:nf])]
        n = len(names)
        iE, iT = nx, nx + 1
        i_srv = nx + 2
        A = np.zeros((n, n))
        B = np.zeros((n, 4 + nf))
        A[:nx, :nx] = a_rb[:nx]
        A[:nx, iT] = b_t[:nx]
        # two equal lags: the engines' and governors' thrust follows throttle and speed
        A[iE, 0] = (engines["dthrust_dv_steady_lbf_per_fps"]
                    - engines["dthrust_dv_instant_lbf_per_fps"]) / tau_s
        A[iE, iE] = -1.0 / tau_s
        B[iE, 3] = engines["thrust_per_throttle_lbf"] / tau_s
        A[iT, iE] = 1.0 / tau_s
        A[iT, iT] = -1.0 / tau_s
        if self.native:
            wb = self._get("servo_bandwidth")
            for j in range(3):
                A[:nx, i_srv + j] = b_s[:nx, j]
                A[i_srv + j, i_srv + j] = -wb
                B[i_srv + j, j] = wb
            for j, f in enumerate(FORCE_CONTROLS[:nf]):  # inputs after the throttle
                wf = self.force_servos[f].bandwidth_rad_s
                A[:nx, i_srv + 3 + j] = b_s[:nx, 3 + j]
                A[i_srv + 3 + j, i_srv + 3 + j] = -wf
                B[i_srv + 3 + j, 4 + j] = wf
        else:
            B[:nx, :3] = b_s[:nx]
        C, D = self._output_matrices(a_rb, b_s, b_t, n, i_srv, iT)
        return names, A, B, C, D

    def _output_matrices(self, a_rb: np.ndarray, b_s: np.ndarray, b_t: np.ndarray, n: int,
                         i_srv: int, iT: int) -> tuple[np.ndarray, np.ndarray]:
        """C and D of :meth:`linearize`: :data:`LINEAR_OUTPUTS` (+ :data:`FORCE_OUTPUTS`)."""
        nx, ns = len(_LINEAR_STATES), b_s.shape[1]
        outputs = LINEAR_OUTPUTS + (FORCE_OUTPUTS if ns > 3 else ())
        C = np.zeros((len(outputs), n))
        D = np.zeros((len(outputs), 4 + ns - 3))
        row = {name: i for i, name in enumerate(outputs)}
        direct = {"theta_rad": 2, "q_rad_s": 3, "alpha_rad": 1, "beta_rad": 5, "p_rad_s": 7,
                  "r_rad_s": 8, "phi_rad": 6, "psi_rad": 9, "vt_fps": 0, "h_ft": 4}
        for out, j in direct.items():
            C[row[out], j] = 1.0
        for out, k in _ROW.items():
            if out not in row:
                continue
            C[row[out], :nx] = a_rb[k]
            if self.native:
                C[row[out], i_srv:i_srv + ns] = b_s[k]
            else:
                D[row[out], :3] = b_s[k]
            if out != "thrust_lbf":
                C[row[out], iT] = b_t[k]
        C[row["thrust_lbf"], iT] = 1.0
        for j, s in enumerate(_SURFACES + FORCE_CONTROLS[:ns - 3]):
            if self.native:
                C[row[f"{s}_rad"], i_srv + j] = 1.0
            else:
                D[row[f"{s}_rad"], j] = 1.0
        return C, D

    def _derivatives(self) -> np.ndarray:
        """d/dt of the linear states and the outputs at the pinned state."""
        u, v, w = self._get("u_fps"), self._get("v_fps"), self._get("w_fps")
        ud, vd, wd = self._get("u_dot"), self._get("v_dot"), self._get("w_dot")
        phi, th = self._get("phi_rad"), self._get("theta_rad")
        p, q, r = self._get("p_rad_s"), self._get("q_rad_s"), self._get("r_rad_s")
        vt = math.sqrt(u * u + v * v + w * w)
        vt_dot = (u * ud + v * vd + w * wd) / vt
        alpha_dot = (u * wd - w * ud) / (u * u + w * w)
        beta_dot = (vt * vd - v * vt_dot) / (vt * math.sqrt(u * u + w * w))
        phi_dot = p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(th)
        theta_dot = q * math.cos(phi) - r * math.sin(phi)
        psi_dot = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(th)
        xdot = [vt_dot, alpha_dot, theta_dot, self._get("q_dot"), self._get("h_dot_fps"),
                beta_dot, phi_dot, self._get("p_dot"), self._get("r_dot"), psi_dot]
        outputs = [self._get("gamma_rad"), self._get("h_dot_fps"), self._get("nz"),
                   self._get("q_dot"), sum(nd.get_double_value() for nd in self._thrust_nodes),
                   self._get("ny")]
        return np.array(xdot + outputs)

    def _set_surfaces(self, surfaces: np.ndarray) -> None:
        if self.native:
            nodes = self._command_nodes + self._force_command_nodes
            for node, value in zip(nodes, surfaces, strict=True):
                node.set_double_value(float(value))
        else:
            self.command(*surfaces, throttle=self._command[3])


def _two_lag_fit(rise: np.ndarray, dt_s: float) -> float:
    """Time constant tau of 1/(tau s + 1)^2 that best fits a unit step response, s."""
    t = np.arange(1, len(rise) + 1) * dt_s
    taus = np.linspace(0.02, 2.0, 397)
    errs = [np.sum((rise - (1.0 - (1.0 + t / tau) * np.exp(-t / tau))) ** 2) for tau in taus]
    return float(taus[int(np.argmin(errs))])


def l_alpha_per_s(model) -> float:
    """Lift-curve slope L_alpha, 1/s, of a linear model: minus its alpha-equation alpha term.

    This is the counterpart of the C-5A's ``z_alpha`` (seed 001 Appendix I:
    z_alpha = -0.3875 /s), i.e. rho V S (CL_alpha + CD) / (2 m) plus the small
    thrust term; CD adds about 2 % at the B-26 approach condition.
    """
    i = model.find_state("alpha_rad")
    return float(-model.A[i, i])
