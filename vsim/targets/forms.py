"""The generic forms of a target file's axis, each built as the loop's linear model.

Every form ends as a python-control ``StateSpace`` with the names the VSS wires
by (vsim.targets.longitudinal.STATES/INPUTS/OUTPUTS, vsim.targets.lateral's):

- ``derivatives``: dimensional stability derivatives. Longitudinal either in
  seed 001's Appendix I form (``axes = "appendix_i"``: D_V ... m_de, solved by
  :func:`vsim.targets.longitudinal.long_matrices`) or in the textbooks' stability
  axes (``axes = "stability"``: X_u, X_w, Z_u, Z_w, Z_wdot, Z_q, M_u, M_w, M_wdot,
  M_q, X_de, Z_de, M_de per ft/s of u and w); lateral in body or stability axes,
  the moment derivatives primed or not (``primed``; unprimed ones need Ix, Iz, Ixz).
- ``state_space``: A, B (and optionally C, D) with named states and inputs.
- ``transfer_function``: low-order equivalent systems: theta/Fes's short period,
  1/T_theta2 and equivalent delay with the phugoid; p/Fas's roll mode with the
  Dutch roll and spiral; realized as the classical approximations with the free
  derivatives solved so the characteristic polynomial is the stated one exactly.

Units: ft, s, rad, as docs/conventions.md; every form's docstring says its keys'.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from vsim.core.errors import ConfigError, VsimError
from vsim.core.statespace import StateSpace
from vsim.targets import lateral as lat_mod
from vsim.targets import longitudinal as long_mod
from vsim.targets.target_file import check_keys, matrix, names, number

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

_APPENDIX_I = ("D_V", "D_alpha", "D_theta", "z_Vdot", "z_V", "z_alpha", "z_theta",
               "z_alphadot", "z_thetadot", "z_de", "m_q", "m_alpha", "m_alphadot", "m_theta",
               "m_Vdot", "m_V", "m_de")
_STABILITY_LONG = ("X_u", "X_w", "Z_u", "Z_w", "Z_wdot", "Z_q", "M_u", "M_w", "M_wdot", "M_q",
                   "X_de", "Z_de", "M_de")
_OPTIONAL_ZERO = ("Z_wdot", "Z_q", "X_de", "M_u", "Y_p", "Y_r", "Y_da", "L_dr", "N_da")
_LAT = ("Y_beta", "Y_p", "Y_r", "Y_da", "Y_dr", "L_beta", "L_p", "L_r", "L_da", "L_dr",
        "N_beta", "N_p", "N_r", "N_da", "N_dr")
_INERTIAS = ("Ix_slugft2", "Iz_slugft2", "Ixz_slugft2")
_LOES_LONG = ("omega_sp_rad_s", "zeta_sp", "T_theta2_s", "tau_e_s", "omega_p_rad_s", "zeta_p",
              "M_de_per_s2", "pade_order", "source")
_LOES_LAT = ("tau_r_s", "omega_d_rad_s", "zeta_d", "T_s_s", "Y_beta_per_s", "L_da_per_s2",
             "N_dr_per_s2", "Y_dr_per_s", "tau_p_s", "pade_order", "source")


def _ss_long(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, states: list[str],
             name: str) -> StateSpace:
    return StateSpace(A, B, C, D, tuple(states), long_mod.INPUTS, long_mod.OUTPUTS,
                      name.replace(".", "p").replace("-", "_"))


def long_outputs(A: np.ndarray, B: np.ndarray, states: list[str], V0_fps: float,
                 g_fps2: float, theta0_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """C, D of the standard longitudinal outputs from any A, B over named states.

    n_z (g, positive up) is the aerodynamic normal force over weight, from the
    kinematics of the stability-axis model: ``(V0/g)(q - alpha') - sin(theta0) theta``
    (w' = Z/m + V0 q - g sin(theta0) theta); gamma = theta - alpha, h_dot = V0 gamma.
    """
    n = len(states)
    e = {s: np.eye(n)[states.index(s)] for s in long_mod.STATES}
    ia, iq = states.index("alpha_rad"), states.index("q_rad_s")
    k = V0_fps / g_fps2
    nz_x = k * (e["q_rad_s"] - A[ia]) - math.sin(theta0_rad) * e["theta_rad"]
    C = np.vstack([e["theta_rad"], e["q_rad_s"], nz_x, e["alpha_rad"],
                   e["theta_rad"] - e["alpha_rad"], V0_fps * (e["theta_rad"] - e["alpha_rad"]),
                   e["dV_fps"]])
    D = np.zeros((len(long_mod.OUTPUTS), B.shape[1]))
    D[2] = -k * B[ia]
    del iq
    return C, D


def _numbers(table: dict[str, Any], keys: tuple[str, ...], where: str) -> dict[str, float]:
    return {k: number(table, k, where, 0.0 if k in _OPTIONAL_ZERO else None) for k in keys}


# ------------------------------------------------------------------- derivatives


def long_from_derivatives(t: dict[str, Any], cond: dict[str, float], name: str, where: str
                          ) -> StateSpace:
    """``form = "derivatives"``, longitudinal (module docstring; ``axes`` chooses the set).

    ``appendix_i``: seed 001's equations and units (vsim.targets.longitudinal).
    ``stability``: u = dV (ft/s), w = V0 alpha (ft/s); X_u, X_w, Z_u, Z_w, M_q in 1/s,
    M_u, M_w in 1/(ft s), Z_wdot dimensionless, M_wdot 1/ft, Z_q ft/s per rad/s,
    X_de, Z_de ft/s^2 per rad, M_de 1/s^2. Thrust acceleration enters u' (along the
    flight path). theta0 = gamma0 (stability axes).
    """
    axes = t.get("axes", "stability")
    keys = (_APPENDIX_I if axes == "appendix_i" else _STABILITY_LONG) + ("axes", "source")
    if axes not in ("appendix_i", "stability"):
        raise ConfigError(f"{where}.axes = {axes!r}: allowed appendix_i, stability")
    check_keys(t, keys, where)
    v = _numbers(t, keys[:-2], where)
    V0, g = cond["V0_fps"], cond.get("g_fps2", 32.2)
    if axes == "appendix_i":
        d = long_mod.LongDerivatives(set_name="file", f_nsp_cps=math.nan, V0_fps=V0, g_fps2=g,
                                     alpha0_rad=math.radians(cond.get("alpha0_deg", 0.0)),
                                     source=where, **v)
        A, B, C, D = long_mod.long_matrices(d)
        return _ss_long(A, B, C, D, long_mod.STATES, name)
    th0 = math.radians(cond.get("gamma0_deg", 0.0))
    u_x = np.array([v["X_u"], v["X_w"] * V0, -g * math.cos(th0), 0.0])
    u_u = np.array([v["X_de"], 1.0])
    m = 1.0 - v["Z_wdot"]
    w_x = np.array([v["Z_u"], v["Z_w"] * V0, -g * math.sin(th0), V0 + v["Z_q"]]) / m
    w_u = np.array([v["Z_de"], 0.0]) / m
    q_x = np.array([v["M_u"], v["M_w"] * V0, 0.0, v["M_q"]]) + v["M_wdot"] * w_x
    q_u = np.array([v["M_de"], 0.0]) + v["M_wdot"] * w_u
    A = np.vstack([u_x, w_x / V0, [0.0, 0.0, 0.0, 1.0], q_x])
    B = np.vstack([u_u, w_u / V0, [0.0, 0.0], q_u])
    C, D = long_outputs(A, B, long_mod.STATES, V0, g, th0)
    return _ss_long(A, B, C, D, long_mod.STATES, name)


def lat_derivatives(t: dict[str, Any], cond: dict[str, float], name: str, where: str,
                    delta_a_max_rad: float, b_ft: float) -> lat_mod.LatDerivatives:
    """``form = "derivatives"``, lateral: a :class:`vsim.targets.lateral.LatDerivatives`.

    Units as seed 001's Appendix I: Y_beta, Y_dr, Y_da in 1/s (side force over m V0:
    a textbook's Y_v, or Y_beta/u0); Y_p, Y_r dimensionless (over V0); L_*, N_* in
    1/s^2 per rad or 1/s per rad/s. ``primed = false`` forms the primed moments with
    Ix, Iz, Ixz (slug ft^2) as vsim.targets.lateral.c5a_derivatives does.
    ``axes = "body"`` (default) puts alpha0 in the beta' row and theta0 = alpha0 +
    gamma0; ``"stability"`` takes alpha0 = 0 there (theta0 = gamma0).
    """
    axes = t.get("axes", "body")
    if axes not in ("body", "stability"):
        raise ConfigError(f"{where}.axes = {axes!r}: allowed body, stability")
    primed = t.get("primed")
    if not isinstance(primed, bool):
        raise ConfigError(f"{where}.primed: required, true or false (are L and N the primed "
                          "derivatives, with the Ixz coupling in them?)")
    keys = _LAT + ("axes", "primed", "source") + (() if primed else _INERTIAS)
    check_keys(t, keys, where)
    v = _numbers(t, _LAT, where)
    if not primed:
        ix, iz, ixz = (number(t, k, where) for k in _INERTIAS)
        den = 1.0 - ixz**2 / (ix * iz)
        for s in ("beta", "p", "r", "da", "dr"):
            L, N = v[f"L_{s}"], v[f"N_{s}"]
            v[f"L_{s}"], v[f"N_{s}"] = (L + ixz / ix * N) / den, (N + ixz / iz * L) / den
    a0 = math.radians(cond.get("alpha0_deg", 0.0)) if axes == "body" else 0.0
    return lat_mod.LatDerivatives(
        config=name, V0_fps=cond["V0_fps"], g_fps2=cond.get("g_fps2", 32.2), alpha0_rad=a0,
        theta0_rad=a0 + math.radians(cond.get("gamma0_deg", 0.0)), b_ft=b_ft,
        delta_a_max_rad=delta_a_max_rad, source=where, **v)


def lat_ss(d: lat_mod.LatDerivatives, name: str) -> StateSpace:
    """The lateral system of a derivative set (vsim.targets.lateral.lat_matrices), as the
    run carries it (:mod:`vsim.core.statespace`; ``.to_control()`` for analysis)."""
    A, B, C, D = lat_mod.lat_matrices(d)
    return StateSpace(A, B, C, D, lat_mod.STATES, lat_mod.INPUTS, lat_mod.OUTPUTS,
                      name.replace(".", "p").replace("-", "_"))


# ------------------------------------------------------------------- state space


def _state_space(t: dict[str, Any], kind: str, where: str) -> tuple[np.ndarray, np.ndarray,
                                                                    list[str], list[str]]:
    check_keys(t, ("states", "inputs", "A", "B", "outputs", "C", "D", "source"), where)
    std_states = long_mod.STATES if kind == "long" else lat_mod.STATES[:4]
    std_inputs = long_mod.INPUTS if kind == "long" else lat_mod.INPUTS
    states, inputs = names(t, "states", where), names(t, "inputs", where)
    missing = [s for s in std_states if s not in states]
    if missing:
        raise ConfigError(f"{where}.states: missing {', '.join(missing)} (the loop wires by "
                          f"{', '.join(std_states)})")
    unknown = [u for u in inputs if u not in std_inputs]
    if unknown or std_inputs[0] not in inputs:
        raise ConfigError(f"{where}.inputs = {inputs}: allowed {', '.join(std_inputs)} "
                          f"({std_inputs[0]} required)")
    n = len(states)
    A = np.array(matrix(t, "A", n, n, where))
    Bg = np.array(matrix(t, "B", n, len(inputs), where))
    B = np.zeros((n, len(std_inputs)))
    for j, u in enumerate(inputs):
        B[:, std_inputs.index(u)] = Bg[:, j]
    return A, B, states, inputs


def _override_rows(t: dict[str, Any], C: np.ndarray, D: np.ndarray, outputs: list[str],
                   states: list[str], inputs: list[str], where: str) -> None:
    """The file's own C, D rows replace the computed ones of the outputs it names."""
    if "outputs" not in t:
        if "C" in t or "D" in t:
            raise ConfigError(f"{where}: C or D given without 'outputs' (their rows' names)")
        return
    outs = names(t, "outputs", where)
    bad = [o for o in outs if o not in outputs]
    if bad:
        raise ConfigError(f"{where}.outputs: {bad[0]!r} unknown; allowed {', '.join(outputs)}")
    Cg = np.array(matrix(t, "C", len(outs), len(states), where))
    Dg = (np.array(matrix(t, "D", len(outs), len(inputs), where)) if "D" in t
          else np.zeros((len(outs), len(inputs))))
    for i, o in enumerate(outs):
        C[outputs.index(o)] = Cg[i]
        D[outputs.index(o)] = Dg[i]


def long_from_state_space(t: dict[str, Any], cond: dict[str, float], name: str, where: str
                          ) -> StateSpace:
    """``form = "state_space"``, longitudinal: states include dV_fps, alpha_rad, theta_rad,
    q_rad_s (others allowed: a delay, an actuator); inputs delta_e_rad and optionally
    thrust_accel_fps2. Outputs not given as C, D rows are computed (:func:`long_outputs`).
    """
    A, B, states, inputs = _state_space(t, "long", where)
    th0 = math.radians(cond.get("alpha0_deg", 0.0) + cond.get("gamma0_deg", 0.0))
    C, D = long_outputs(A, B, states, cond["V0_fps"], cond.get("g_fps2", 32.2), th0)
    _override_rows(t, C, D, long_mod.OUTPUTS, states, long_mod.INPUTS, where)
    return StateSpace(A, B, C, D, tuple(states), long_mod.INPUTS, long_mod.OUTPUTS,
                      name.replace(".", "p").replace("-", "_"))


def lat_from_state_space(t: dict[str, Any], cond: dict[str, float], name: str, where: str
                         ) -> StateSpace:
    """``form = "state_space"``, lateral: states include beta_rad, p_rad_s, r_rad_s,
    phi_rad (psi_rad added as r/cos(theta0) when absent); inputs delta_a_rad and
    optionally delta_r_rad. a_y_g is computed from the beta' row (side force).
    """
    A, B, states, _ = _state_space(t, "lat", where)
    if "psi_rad" not in states:
        th0 = math.radians(cond.get("alpha0_deg", 0.0) + cond.get("gamma0_deg", 0.0))
        row = np.zeros(len(states) + 1)
        row[states.index("r_rad_s")] = 1.0 / math.cos(th0)
        A = np.vstack([np.hstack([A, np.zeros((len(states), 1))]), row])
        B = np.vstack([B, np.zeros((1, B.shape[1]))])
        states = [*states, "psi_rad"]
    n = len(states)
    C = np.zeros((len(lat_mod.OUTPUTS), n))
    for i, o in enumerate(lat_mod.OUTPUTS[:5]):
        C[i, states.index(o)] = 1.0
    D = np.zeros((len(lat_mod.OUTPUTS), 2))
    # side force over weight: the beta' row less its kinematic terms (alpha0 p - r and
    # the gravity in phi), as vsim.targets.lateral.lat_matrices forms it.
    k = cond["V0_fps"] / cond.get("g_fps2", 32.2)
    ib = states.index("beta_rad")
    a0 = math.radians(cond.get("alpha0_deg", 0.0))
    for s, extra in (("beta_rad", 0.0), ("p_rad_s", -a0), ("r_rad_s", 1.0)):
        C[5, states.index(s)] = k * (A[ib, states.index(s)] + extra)
    D[5] = k * B[ib]
    _override_rows(t, C, D, lat_mod.OUTPUTS, states, lat_mod.INPUTS, where)
    return StateSpace(A, B, C, D, tuple(states), lat_mod.INPUTS, lat_mod.OUTPUTS,
                      name.replace(".", "p").replace("-", "_"))


# ------------------------------------------------------- low-order equivalent systems


def solve_for_poly(build: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
                   target: np.ndarray, what: str,
                   extra: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """Free parameters ``x`` with ``charpoly(build(x))[1:] == target``, least change from x0.

    ``extra(x)``: further residuals to zero (a numerator's root). Gauss-Newton steps of
    the minimum-norm solution in relative units (the method of
    vsim.targets.longitudinal.synthesize_derivatives and lateral.synthesize_roll_damping).
    """
    scale = max(1.0, float(np.max(np.abs(target))))

    def F(x: np.ndarray) -> np.ndarray:
        f = np.real(np.poly(build(x)))[1:] - target
        return f if extra is None else np.concatenate([f, extra(x)])

    W = np.diag(np.maximum(np.abs(x0), 1e-3) ** 2)
    x = x0.copy()
    for _ in range(60):
        f = F(x)
        if np.max(np.abs(f)) < 1e-14 * scale:
            break
        h = 1e-7 * np.maximum(np.abs(x), 1e-3)
        J = np.column_stack([(F(x + hi * e) - F(x - hi * e)) / (2 * hi)
                             for e, hi in zip(np.eye(len(x)), h, strict=True)])
        x = x - W @ J.T @ np.linalg.solve(J @ W @ J.T, f)
    if np.max(np.abs(F(x))) > 1e-9 * scale:
        raise VsimError(f"{what}: no derivative set has these modes (the realization did not "
                        "converge); check the modes' values")
    return x


def pade(tau_s: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State-space Pade approximation of e^(-tau s) (order 1 or 2)."""
    import control as ct

    num, den = ct.pade(tau_s, order)
    sys = ct.ss(ct.tf(num, den))
    return (np.asarray(sys.A, float), np.asarray(sys.B, float), np.asarray(sys.C, float),
            np.asarray(sys.D, float))


def _with_input_delay(A: np.ndarray, B: np.ndarray, col: int, tau_s: float, order: int,
                      prefix: str) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """A, B with a Pade delay on input ``col``: the delay's states appended."""
    if tau_s <= 0.0:
        return A, B, []
    Ad, Bd, Cd, Dd = pade(tau_s, order)
    n, m, k = A.shape[0], B.shape[1], Ad.shape[0]
    A2 = np.zeros((n + k, n + k))
    A2[:n, :n] = A
    A2[:n, n:] = np.outer(B[:, col], Cd[0])
    A2[n:, n:] = Ad
    B2 = np.zeros((n + k, m))
    B2[:n] = B
    B2[:n, col] = B[:, col] * Dd[0, 0]
    B2[n:, col] = Bd[:, 0]
    return A2, B2, [f"{prefix}_delay_{i}" for i in range(k)]


def long_from_loes(t: dict[str, Any], cond: dict[str, float], name: str, where: str
                   ) -> ct.StateSpace:
    """``form = "transfer_function"``, longitudinal: theta/Fes as a LOES.

    theta/de = M_de (s + 1/T_theta2) e^(-tau_e s) / (s (s^2 + 2 zeta_sp w_sp s + w_sp^2))
    over the short period, with the phugoid (w_p, zeta_p) beside it. Realized as the
    classical approximation in stability axes: alpha' = Z_u dV + Z_alpha alpha + q,
    q' = M_alpha alpha + M_q q + M_de de, dV' = X_u dV - g (theta - alpha) + a_T, with
    (X_u, Z_u, Z_alpha, M_alpha, M_q) solved so the four roots are exactly the stated
    ones and theta/de has its zero exactly at -1/T_theta2;
    tau_e is a Pade delay (``pade_order``, default 2) on the elevator. Keys: s, rad/s;
    M_de_per_s2 default -1 (the feel scales the stick to the stick gradients anyway).
    """
    import control as ct

    check_keys(t, _LOES_LONG, where)
    v = {k: number(t, k, where) for k in ("omega_sp_rad_s", "zeta_sp", "T_theta2_s",
                                          "omega_p_rad_s", "zeta_p")}
    tau = number(t, "tau_e_s", where, 0.0)
    m_de = number(t, "M_de_per_s2", where, -1.0)
    order = int(number(t, "pade_order", where, 2.0))
    if order not in (1, 2) or tau < 0.0 or v["T_theta2_s"] <= 0.0:
        raise ConfigError(f"{where}: pade_order 1 or 2, tau_e_s >= 0, T_theta2_s > 0")
    V0, g = cond["V0_fps"], cond.get("g_fps2", 32.2)
    inv_t2 = 1.0 / v["T_theta2_s"]

    def build(x: np.ndarray) -> np.ndarray:
        xu, zu, za, ma, mq = x
        return np.array([[xu, g, -g, 0.0], [zu, za, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0],
                         [0.0, ma, 0.0, mq]])

    def zero_at_t2(x: np.ndarray) -> np.ndarray:
        # theta/de's numerator is M_de ((s - X_u)(s - Z_alpha) - g Z_u): a root at -1/T_theta2
        xu, zu, za = x[:3]
        return np.array([((-inv_t2 - xu) * (-inv_t2 - za) - g * zu) / inv_t2**2])

    ws, zs, wp, zp = v["omega_sp_rad_s"], v["zeta_sp"], v["omega_p_rad_s"], v["zeta_p"]
    target = np.polymul([1.0, 2 * zs * ws, ws**2], [1.0, 2 * zp * wp, wp**2])[1:]
    mq0 = -2 * zs * ws + inv_t2
    x0 = np.array([-2 * zp * wp, -wp**2 / g, -inv_t2, -inv_t2 * mq0 - ws**2, mq0])
    x = solve_for_poly(build, x0, target, f"{where}", zero_at_t2)
    A = build(x)
    B = np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [m_de, 0.0]])
    A, B, extra = _with_input_delay(A, B, 0, tau, order, "elevator")
    states = [*long_mod.STATES, *extra]
    C, D = long_outputs(A, B, states, V0, g, math.radians(cond.get("gamma0_deg", 0.0)))
    return ct.ss(A, B, C, D, states=states, inputs=long_mod.INPUTS, outputs=long_mod.OUTPUTS,
                 name=name.replace(".", "p").replace("-", "_"))


def lat_from_loes(t: dict[str, Any], cond: dict[str, float], name: str, where: str,
                  delta_a_max_rad: float, b_ft: float) -> ct.StateSpace:
    """``form = "transfer_function"``, lateral: p/Fas and beta/Frp as a LOES.

    p/da = L_da e^(-tau_p s) / (s + 1/tau_r) with the Dutch roll (w_d, zeta_d) and the
    spiral (time constant T_s_s, negative: divergent) as the other roots. Realized
    in stability axes with Y_beta (default -0.1 /s), Y_dr and N_dr as given and
    (L_beta, L_p, L_r, N_beta, N_r) solved so the four roots are the stated ones.
    """
    import control as ct

    check_keys(t, _LOES_LAT, where)
    tau_r, wd, zd, ts = (number(t, k, where) for k in ("tau_r_s", "omega_d_rad_s", "zeta_d",
                                                       "T_s_s"))
    if tau_r <= 0.0 or wd <= 0.0 or ts == 0.0:
        raise ConfigError(f"{where}: tau_r_s > 0, omega_d_rad_s > 0, T_s_s nonzero")
    y_b = number(t, "Y_beta_per_s", where, -0.1)
    base = lat_mod.LatDerivatives(
        config=name, V0_fps=cond["V0_fps"], g_fps2=cond.get("g_fps2", 32.2), alpha0_rad=0.0,
        theta0_rad=math.radians(cond.get("gamma0_deg", 0.0)), b_ft=b_ft,
        delta_a_max_rad=delta_a_max_rad, Y_beta=y_b, Y_p=0.0, Y_r=0.0, Y_da=0.0,
        Y_dr=number(t, "Y_dr_per_s", where, 0.0), L_beta=-0.1 * wd**2, L_p=-1.0 / tau_r,
        L_r=0.1 / tau_r, L_da=number(t, "L_da_per_s2", where), L_dr=0.0, N_beta=wd**2,
        N_p=0.0, N_r=-(2 * zd * wd + y_b), N_da=0.0, N_dr=number(t, "N_dr_per_s2", where),
        source=where)
    free = ("L_beta", "L_p", "L_r", "N_beta", "N_r")

    def derivs(x: np.ndarray) -> lat_mod.LatDerivatives:
        from dataclasses import replace

        return replace(base, **dict(zip(free, (float(a) for a in x), strict=True)))

    def build(x: np.ndarray) -> np.ndarray:
        return lat_mod.lat_matrices(derivs(x))[0][:4, :4]

    target = np.real(np.poly([-1.0 / tau_r, -1.0 / ts, complex(-zd * wd, wd * math.sqrt(
        max(0.0, 1 - zd**2))), complex(-zd * wd, -wd * math.sqrt(max(0.0, 1 - zd**2)))]))[1:]
    x = solve_for_poly(build, np.array([getattr(base, f) for f in free]), target, where)
    A, B, C, D = lat_mod.lat_matrices(derivs(x))
    tau_p = number(t, "tau_p_s", where, 0.0)
    order = int(number(t, "pade_order", where, 2.0))
    A, B, extra = _with_input_delay(A, B, 0, tau_p, order, "aileron")
    C = np.hstack([C, np.zeros((C.shape[0], len(extra)))])
    return ct.ss(A, B, C, D, states=[*lat_mod.STATES, *extra], inputs=lat_mod.INPUTS,
                 outputs=lat_mod.OUTPUTS, name=name.replace(".", "p").replace("-", "_"))
