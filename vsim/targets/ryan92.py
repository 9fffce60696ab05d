"""Ryan Model 92 VTOL: linear models from Ryan Report 9220-2 (seed 004).

A second model airplane for vsim, with two flight regimes:

* conventional (wing-borne) flight, five speed cases I..V of Table 3.2
  (115, 150, 200, 250, 300 ft/s true airspeed, sea level, flaps up), stability
  axes, nondimensional derivatives made dimensional here;
* hover, Table 3.3 dimensional derivatives, body axes with x along the thrust
  axis, theta0 = 33 deg.

Every number comes from ``models/ryan92/*.toml``, which names its table. The
conventional models use the C-5A state, input and output names of
``vsim.targets.longitudinal`` / ``vsim.targets.lateral`` (``dV_fps, alpha_rad, ...``) so the VSS
can follow a Ryan case like a C-5A configuration (:func:`emulation_target`).

Units inside: ft, s, rad, lb, slug (the report's, with per-degree control
derivatives converted to per rad). Sign conventions are docs/conventions.md;
the one change from the report is the aileron: the report's positive slot-lip
aileron rolls right, vsim's ``delta_a`` positive rolls left.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np
from scipy.optimize import least_squares

from vsim.core.errors import ConfigError, VsimError
from vsim.core.paths import models_dir, read_toml
from vsim.core.units import DEG2RAD

CASES: tuple[str, ...] = ("I", "II", "III", "IV", "V")
# Cases a B-26 host can fly: Case I (68 kt) is below and Case II (150 ft/s =
# 89 kt) within 4 % of a B-26's landing-flap stall (about 86 kt, public-data.md).
EMULATION_CASES: tuple[str, ...] = ("III", "IV", "V")
PHUGOID_CLOSURES: tuple[str, ...] = ("table_4_1", "drag_estimate")

LONG_STATES = ["dV_fps", "alpha_rad", "theta_rad", "q_rad_s"]
LONG_INPUTS = ["delta_e_rad", "thrust_accel_fps2"]
LONG_OUTPUTS = ["theta_rad", "q_rad_s", "n_z_g", "alpha_rad", "gamma_rad", "h_dot_fps", "dV_fps"]
LAT_STATES = ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]
LAT_INPUTS = ["delta_a_rad", "delta_r_rad"]
LAT_OUTPUTS = ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad", "a_y_g"]
HOVER_LONG_STATES = ["u_fps", "w_fps", "q_rad_s", "theta_rad"]
HOVER_LONG_INPUTS = ["delta_pn_rad", "thrust_lbf"]
HOVER_LAT_STATES = ["v_fps", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]
HOVER_LAT_INPUTS = ["delta_yn_rad", "delta_beta_rad"]

_TABLE_ROWS = (
    "vt_fps", "alpha_deg", "Ix_slug_ft2", "Iy_slug_ft2", "Iz_slug_ft2", "Ixz_slug_ft2", "CL",
    "Cy_beta", "Cn_beta", "Cn_p", "Cn_r", "Cl_beta", "Cl_p", "Cl_r", "CL_alpha", "CL_alphadot",
    "CL_q", "CD_alpha", "Cy_delta_r", "Cl_delta_r", "Cl_delta_a", "Cn_delta_r", "Cn_delta_a",
    "CL_delta_e", "Cm_alpha", "Cm_alphadot", "Cm_q", "Cm_delta_e",
)


# --------------------------------------------------------------------------- data


def _load(name: str) -> dict[str, Any]:
    return read_toml(models_dir() / "ryan92" / f"{name}.toml", "Ryan 92 data file")


def _section(data: dict[str, Any], file: str, name: str, keys: tuple[str, ...]) -> dict[str, Any]:
    """Return ``data[name]`` after checking it has exactly ``keys`` (no typo passes)."""
    sec = data.get(name)
    if not isinstance(sec, dict):
        raise ConfigError(f"models/ryan92/{file}.toml: section [{name}] missing")
    missing = sorted(set(keys) - set(sec))
    extra = sorted(set(sec) - set(keys))
    if missing or extra:
        raise ConfigError(
            f"models/ryan92/{file}.toml [{name}]: missing {missing}, unknown {extra}; "
            f"allowed keys: {', '.join(keys)}"
        )
    return sec


@functools.cache
def conventional_data() -> dict[str, Any]:
    """The checked contents of ``models/ryan92/conventional.toml``."""
    data = _load("conventional")
    if tuple(data.get("cases", ())) != CASES:
        raise ConfigError(f"models/ryan92/conventional.toml: cases must be {list(CASES)}")
    table = _section(data, "conventional", "table_3_2", _TABLE_ROWS)
    for row, values in table.items():
        if len(values) != len(CASES):
            raise ConfigError(
                f"models/ryan92/conventional.toml [table_3_2] {row}: "
                f"{len(values)} values, need one per case {list(CASES)}"
            )
    _section(data, "conventional", "reference", (
        "S_ft2", "b_ft", "c_ft", "rho_slug_ft3", "m_slug", "g_fps2", "gamma0_rad",
        "thrust_incidence_deg"))
    _section(data, "conventional", "phugoid", ("CD0_est", "pi_A_e", "fit_case"))
    _section(data, "conventional", "table_4_1", (
        "case", "real_roots", "real_t_half_s", "complex_root", "complex_period_s",
        "complex_t_half_s", "complex_freq_cps", "cycles_to_half"))
    return data


@functools.cache
def hover_data() -> dict[str, Any]:
    """The checked contents of ``models/ryan92/hover.toml``."""
    data = _load("hover")
    _section(data, "hover", "constants", (
        "m_slug", "Ix_slug_ft2", "Iy_slug_ft2", "Iz_slug_ft2", "Ixz_slug_ft2", "theta0_deg",
        "R_over_T", "prop_rev_s", "g_fps2", "prop_pitch_lag_s"))
    _section(data, "hover", "longitudinal", (
        "X_u_per_s", "X_w_per_s", "X_T_fps2_per_lb", "Z_u_per_s", "Z_w_per_s",
        "Z_T_fps2_per_lb", "M_w_per_ft_s", "M_q_per_s", "M_u_over_Cm2", "M_T_over_Cm2",
        "Cm2_fit"))
    _section(data, "hover", "lateral", (
        "Y_v_per_s", "L_v_per_ft_s", "L_p_per_s", "L_r_per_s", "L_dbeta_per_deg_s2",
        "N_v_per_ft_s", "N_p_per_s", "N_r_per_s", "N_dbeta_per_deg_s2"))
    _section(data, "hover", "controls", (
        "delta_pn_max_deg", "delta_yn_max_deg", "delta_beta_max_deg", "pitch_moment_ft_lb",
        "yaw_moment_ft_lb", "roll_moment_ft_lb", "pitch_accel_rad_s2", "yaw_accel_rad_s2",
        "roll_accel_rad_s2", "nozzle_arm_ft"))
    return data


def check_case(case: str, allowed: tuple[str, ...] = CASES) -> str:
    """Return ``case`` (upper-cased) or raise naming the valid cases."""
    name = str(case).strip().upper()
    if name not in allowed:
        raise VsimError(f"Ryan 92 case {case!r} unknown; valid: {', '.join(allowed)}")
    return name


@dataclass(frozen=True)
class ConventionalCase:
    """One column of Table 3.2 plus the reference geometry (seed 004).

    Attributes are the table's rows (nondimensional, per rad) and the
    reference values: ``vt_fps`` true airspeed, ``alpha_deg`` trim angle of
    attack, inertias in slug ft^2 (stability axes), ``S_ft2``, ``b_ft``,
    ``c_ft``, ``rho_slug_ft3``, ``m_slug``, ``g_fps2``.
    """

    name: str
    rows: dict[str, float]
    S_ft2: float
    b_ft: float
    c_ft: float
    rho_slug_ft3: float
    m_slug: float
    g_fps2: float
    gamma0_rad: float
    thrust_incidence_deg: float

    @property
    def vt_fps(self) -> float:
        return self.rows["vt_fps"]

    @property
    def qbar_psf(self) -> float:
        """Dynamic pressure, lb/ft^2."""
        return 0.5 * self.rho_slug_ft3 * self.vt_fps**2

    def __getitem__(self, row: str) -> float:
        return self.rows[row]


def conventional_case(case: str) -> ConventionalCase:
    """Table 3.2 column ``case`` (one of I..V) with its reference geometry."""
    name = check_case(case)
    data = conventional_data()
    i = CASES.index(name)
    rows = {row: float(vals[i]) for row, vals in data["table_3_2"].items()}
    ref = data["reference"]
    return ConventionalCase(name=name, rows=rows, **{k: float(v) for k, v in ref.items()})


# ------------------------------------------------------------ conventional, longitudinal


@dataclass(frozen=True)
class LongDerivatives:
    """Dimensional stability-axis longitudinal derivatives of one case.

    X, Z in ft/s^2 per (ft/s) [per s], per rad/s or per rad; M in rad/s^2 per
    the same; ``Z_wdot`` and ``M_wdot`` per (ft/s^2). ``C_Xu`` and ``C_mu``
    are the nondimensional speed terms of the phugoid closure used;
    ``force_mass_slug`` the mass that divides the X and Z forces.
    """

    case: str
    vt_fps: float
    g_fps2: float
    gamma0_rad: float
    thrust_angle_rad: float
    X_u: float
    X_w: float
    Z_u: float
    Z_w: float
    Z_wdot: float
    Z_q: float
    Z_de: float
    M_u: float
    M_w: float
    M_wdot: float
    M_q: float
    M_de: float
    C_Xu: float
    C_mu: float
    closure: str
    force_mass_slug: float


def _long_derivatives(c: ConventionalCase, C_Xu: float, C_mu: float, closure: str,
                      CD: float, m: float) -> LongDerivatives:
    V = c.vt_fps
    qS = c.qbar_psf * c.S_ft2
    Iy, cb = c["Iy_slug_ft2"], c.c_ft
    force = qS / (m * V)  # (ft/s^2) per (ft/s) per unit coefficient
    return LongDerivatives(
        case=c.name, vt_fps=V, g_fps2=c.g_fps2, gamma0_rad=c.gamma0_rad,
        thrust_angle_rad=(c["alpha_deg"] + c.thrust_incidence_deg) * DEG2RAD,
        X_u=C_Xu * force,
        X_w=(c["CL"] - c["CD_alpha"]) * force,
        Z_u=-2.0 * c["CL"] * force,
        Z_w=-(c["CL_alpha"] + CD) * force,
        Z_wdot=-c["CL_alphadot"] * qS * cb / (2.0 * m * V * V),
        Z_q=-c["CL_q"] * qS * cb / (2.0 * m * V),
        Z_de=-c["CL_delta_e"] * qS / m,
        M_u=C_mu * qS * cb / (Iy * V),
        M_w=c["Cm_alpha"] * qS * cb / (Iy * V),
        M_wdot=c["Cm_alphadot"] * qS * cb * cb / (2.0 * Iy * V * V),
        M_q=c["Cm_q"] * qS * cb * cb / (2.0 * Iy * V),
        M_de=c["Cm_delta_e"] * qS * cb / Iy,
        C_Xu=C_Xu, C_mu=C_mu, closure=closure, force_mass_slug=m,
    )


def drag_estimate_CD(case: str) -> float:
    """Estimated drag coefficient C_D = CD0 + C_L^2/(pi A e) of ``case`` (EST CD0)."""
    ph = conventional_data()["phugoid"]
    CL = conventional_case(case)["CL"]
    return float(ph["CD0_est"]) + CL**2 / float(ph["pi_A_e"])


def empty_weight_mass_slug() -> float:
    """Mass at the weight-empty figure of Sec. 3.1.2 (1926.9 lb), slug.

    With it in the X and Z equations Case IV's short period is Table 4.1's
    -3.71 +/- 3.54j to 0.2 %; with Table 3.2's m = 71.5 it is -3.45 +/- 3.53j.
    The IBM 650 run behind Table 4.1 apparently used the empty weight; the
    default models keep the printed 71.5 slug (2308 lb, Sec. 3.4.5).
    """
    try:
        w_lb = float(_load("geometry")["mass"]["weight_empty_lb"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError("models/ryan92/geometry.toml [mass] weight_empty_lb: missing or "
                          "not a number") from exc
    return w_lb / float(conventional_data()["reference"]["g_fps2"])


@functools.cache
def table_4_1_closure(force_mass_slug: float | None = None) -> tuple[float, float]:
    """(C_Xu, C_mu) that give Case IV the two real roots of Table 4.1.

    Table 3.2 has no drag, thrust or C_m_u row, so the phugoid of Table 4.1
    (two convergences, -0.0652 and -0.166 /s) is not predictable from it.
    This closure solves the two speed terms so the characteristic polynomial
    vanishes at both printed roots, keeping Z_u = -2 C_L (from the C_L row)
    and C_D = 0 in Z_w (C_D is not printed); the short period is unchanged.
    """
    data = conventional_data()
    case = check_case(data["phugoid"]["fit_case"])
    s_roots = [float(s) for s in data["table_4_1"]["real_roots"]]
    c = conventional_case(case)
    m = c.m_slug if force_mass_slug is None else float(force_mass_slug)

    def char_poly(x_u: float, m_u: float) -> np.ndarray:
        """det(sI - A) at both printed roots, for the speed terms C_Xu = x_u, C_mu = m_u."""
        d = _long_derivatives(c, x_u, m_u, "table_4_1", 0.0, m)
        a = _long_matrices(d)[0]
        return np.array([np.linalg.det(s * np.eye(4) - a) for s in s_roots])

    # The speed terms fill only A's first column (X_u, M_u; E does not hold them), and a
    # determinant is linear in each column: det(sI - A) = p0(s) + p1(s) C_Xu + p2(s) C_mu
    # exactly, so the two roots are a 2x2 linear system, solved without a start or a tolerance.
    p0 = char_poly(0.0, 0.0)
    jac = np.column_stack([char_poly(1.0, 0.0) - p0, char_poly(0.0, 1.0) - p0])
    if not abs(np.linalg.det(jac)) > 1e-12 * np.abs(jac).max() ** 2:
        raise VsimError("Ryan 92 Table 4.1 phugoid closure: the printed roots do not fix "
                        "C_Xu and C_mu (singular system)")
    x = np.linalg.solve(jac, -p0)
    return float(x[0]), float(x[1])


def long_derivatives(case: str, phugoid: str = "table_4_1",
                     force_mass_slug: float | None = None) -> LongDerivatives:
    """Dimensional longitudinal derivatives of Table 3.2 ``case``.

    Parameters
    ----------
    case : str
        I..V (115, 150, 200, 250, 300 ft/s).
    phugoid : str
        ``"table_4_1"`` (speed terms solved to Table 4.1's roots at Case IV,
        applied as the same nondimensional C_Xu, C_mu to every case) or
        ``"drag_estimate"`` (estimated C_D, constant-power propeller
        ``dT/dV = -T/V``, so C_Xu = -3 C_D, and C_mu = 0).
    force_mass_slug : float, optional
        Mass dividing the X and Z forces; default Table 3.2's m (71.5 slug).
        :func:`empty_weight_mass_slug` reproduces Table 4.1's short period.
    """
    c = conventional_case(case)
    m = c.m_slug if force_mass_slug is None else float(force_mass_slug)
    if not m > 0.0:
        raise VsimError(f"Ryan 92 force_mass_slug {force_mass_slug} must be positive")
    if phugoid == "table_4_1":
        C_Xu, C_mu = table_4_1_closure(force_mass_slug)
        return _long_derivatives(c, C_Xu, C_mu, phugoid, 0.0, m)
    if phugoid == "drag_estimate":
        CD = drag_estimate_CD(c.name)
        return _long_derivatives(c, -3.0 * CD, 0.0, phugoid, CD, m)
    raise VsimError(f"Ryan 92 phugoid closure {phugoid!r} unknown; valid: "
                    f"{', '.join(PHUGOID_CLOSURES)}")


def _long_matrices(d: LongDerivatives) -> tuple[np.ndarray, np.ndarray]:
    """A, B for x = [dV, alpha, theta, q], u = [delta_e, thrust_accel] (eqs. 14-16)."""
    V, g = d.vt_fps, d.g_fps2
    # Thrust acts along the thrust axis, inclined thrust_angle to the x axis.
    cT, sT = math.cos(d.thrust_angle_rad), math.sin(d.thrust_angle_rad)
    E = np.eye(4)
    E[1, 1] = V * (1.0 - d.Z_wdot)      # V alpha_dot (1 - Z_wdot) = ...
    E[3, 1] = -d.M_wdot * V              # q_dot - M_wdot V alpha_dot = ...
    F = np.array([
        [d.X_u, d.X_w * V, -g * math.cos(d.gamma0_rad), 0.0],
        [d.Z_u, d.Z_w * V, -g * math.sin(d.gamma0_rad), V + d.Z_q],
        [0.0, 0.0, 0.0, 1.0],
        [d.M_u, d.M_w * V, 0.0, d.M_q],
    ])
    G = np.array([[0.0, cT], [d.Z_de, -sT], [0.0, 0.0], [d.M_de, 0.0]])
    return np.linalg.solve(E, F), np.linalg.solve(E, G)


def conventional_longitudinal(case: str, phugoid: str = "table_4_1",
                              force_mass_slug: float | None = None) -> ct.StateSpace:
    """Longitudinal StateSpace of Table 3.2 ``case``, C-5A names.

    States ``dV_fps, alpha_rad, theta_rad, q_rad_s``; inputs ``delta_e_rad``
    (trailing edge down positive) and ``thrust_accel_fps2`` (thrust increment
    over mass, along the thrust axis 9 deg below the wing chord); outputs
    ``theta_rad, q_rad_s, n_z_g, alpha_rad, gamma_rad, h_dot_fps, dV_fps``
    with ``n_z_g = (V/g)(q - alpha_dot)`` positive up. ``phugoid`` and
    ``force_mass_slug`` as in :func:`long_derivatives`.
    """
    d = long_derivatives(case, phugoid, force_mass_slug)
    A, B = _long_matrices(d)
    V, g = d.vt_fps, d.g_fps2
    C = np.zeros((7, 4))
    D = np.zeros((7, 2))
    C[0, 2] = 1.0
    C[1, 3] = 1.0
    C[2] = (V / g) * (np.array([0.0, 0.0, 0.0, 1.0]) - A[1])
    D[2] = -(V / g) * B[1]
    C[3, 1] = 1.0
    C[4] = [0.0, -1.0, 1.0, 0.0]
    C[5] = V * np.array([0.0, -1.0, 1.0, 0.0])
    C[6, 0] = 1.0
    return ct.ss(A, B, C, D, states=LONG_STATES, inputs=LONG_INPUTS, outputs=LONG_OUTPUTS,
                 name=f"ryan92_{d.case}_long")


# ---------------------------------------------------------------- conventional, lateral


@dataclass(frozen=True)
class LatDerivatives:
    """Dimensional stability-axis lateral derivatives of one case (eqs. 17-19).

    ``Y_v`` per s (on beta), ``Y_dr`` per s (on delta_r, beta_dot units);
    L per Ix and N per Iz in rad/s^2 per rad or per rad/s (unprimed: the
    I_xz coupling is kept explicit as in eqs. 18-19). ``L_da``, ``N_da`` are
    in vsim's aileron sign (positive rolls left).
    """

    case: str
    vt_fps: float
    g_fps2: float
    gamma0_rad: float
    Ix: float
    Iz: float
    Ixz: float
    Y_v: float
    Y_dr: float
    L_beta: float
    L_p: float
    L_r: float
    L_da: float
    L_dr: float
    N_beta: float
    N_p: float
    N_r: float
    N_da: float
    N_dr: float


def lat_derivatives(case: str) -> LatDerivatives:
    """Dimensional lateral derivatives of Table 3.2 ``case`` (I..V)."""
    c = conventional_case(case)
    V = c.vt_fps
    qS = c.qbar_psf * c.S_ft2
    b = c.b_ft
    Ix, Iz = c["Ix_slug_ft2"], c["Iz_slug_ft2"]
    rot = b / (2.0 * V)
    # The report's aileron (right slot-lip up) rolls right with C_l_da > 0;
    # vsim's delta_a positive rolls left, hence the minus signs.
    return LatDerivatives(
        case=c.name, vt_fps=V, g_fps2=c.g_fps2, gamma0_rad=c.gamma0_rad,
        Ix=Ix, Iz=Iz, Ixz=c["Ixz_slug_ft2"],
        Y_v=c["Cy_beta"] * qS / (c.m_slug * V),
        Y_dr=c["Cy_delta_r"] * qS / (c.m_slug * V),
        L_beta=c["Cl_beta"] * qS * b / Ix,
        L_p=c["Cl_p"] * qS * b * rot / Ix,
        L_r=c["Cl_r"] * qS * b * rot / Ix,
        L_da=-c["Cl_delta_a"] * qS * b / Ix,
        L_dr=c["Cl_delta_r"] * qS * b / Ix,
        N_beta=c["Cn_beta"] * qS * b / Iz,
        N_p=c["Cn_p"] * qS * b * rot / Iz,
        N_r=c["Cn_r"] * qS * b * rot / Iz,
        N_da=-c["Cn_delta_a"] * qS * b / Iz,
        N_dr=c["Cn_delta_r"] * qS * b / Iz,
    )


def conventional_lateral(case: str, ixz_coupling: bool = True) -> ct.StateSpace:
    """Lateral-directional StateSpace of Table 3.2 ``case``, C-5A names.

    States ``beta_rad, p_rad_s, r_rad_s, phi_rad, psi_rad``; inputs
    ``delta_a_rad`` (positive rolls left), ``delta_r_rad`` (trailing edge
    left positive); outputs the states and ``a_y_g`` (lateral specific force
    at the c.g., g). ``ixz_coupling=False`` drops the I_xz terms of eqs.
    18-19 (for the comparison the report makes in Sec. 4.5.1.4).
    """
    d = lat_derivatives(case)
    V, g = d.vt_fps, d.g_fps2
    E = np.eye(5)
    if ixz_coupling:
        E[1, 2] = -d.Ixz / d.Ix
        E[2, 1] = -d.Ixz / d.Iz
    F = np.array([
        [d.Y_v, 0.0, -1.0, (g / V) * math.cos(d.gamma0_rad), (g / V) * math.sin(d.gamma0_rad)],
        [d.L_beta, d.L_p, d.L_r, 0.0, 0.0],
        [d.N_beta, d.N_p, d.N_r, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0],
    ])
    G = np.array([[0.0, d.Y_dr], [d.L_da, d.L_dr], [d.N_da, d.N_dr], [0.0, 0.0], [0.0, 0.0]])
    A = np.linalg.solve(E, F)
    B = np.linalg.solve(E, G)
    C = np.vstack([np.eye(5), (V / g) * np.array([d.Y_v, 0.0, 0.0, 0.0, 0.0])])
    D = np.vstack([np.zeros((5, 2)), (V / g) * np.array([0.0, d.Y_dr])])
    return ct.ss(A, B, C, D, states=LAT_STATES, inputs=LAT_INPUTS, outputs=LAT_OUTPUTS,
                 name=f"ryan92_{d.case}_lat")


def delta_a_max_rad() -> float:
    """Full-stick aileron of the linear model, rad (vsim sign: magnitude).

    Sec. 4.5.1.3: full control deflection holds up to 115 kt, where
    pb/2V = .075; with eq. (13), pb/2V = -C_l/C_l_p, at Case III (200 ft/s =
    118 kt) that is .075 * .411/.038 = 0.81 rad (46 deg), beside the 50 deg
    up-travel of Sec. 3.1.1: the linear C_l_delta_a is the slot-lip
    aileron's effective slope over its travel.
    """
    c = conventional_case("III")
    return 0.075 * abs(c["Cl_p"]) / c["Cl_delta_a"]


def emulation_target(case: str = "IV") -> tuple[ct.StateSpace, ct.StateSpace]:
    """(longitudinal, lateral) Ryan 92 models for the VSS to follow.

    Same names as ``vsim.targets.longitudinal.c5a_longitudinal`` and
    ``vsim.targets.lateral.c5a_lateral``. Only cases inside the B-26 host's envelope
    are offered (:data:`EMULATION_CASES`, III 200 ft/s, IV 250 ft/s, V 300
    ft/s); Case IV is the one whose short period Table 4.1 checks. The model
    is a sea-level model (rho = .002378); what the scenario needs is in
    docs/ryan92.md.
    """
    name = check_case(case, EMULATION_CASES)
    return conventional_longitudinal(name), conventional_lateral(name)


# ------------------------------------------------------------------------ hover


def _hover_force_per_deg() -> float:
    """Nozzle normal force per degree (lb/deg): Table 4.2 moment / Table 3.1 arm / 30 deg."""
    k = hover_data()["controls"]
    return k["pitch_moment_ft_lb"] / k["nozzle_arm_ft"] / k["delta_pn_max_deg"]


def hover_pitch_control_per_rad() -> float:
    """M_delta_pn, rad/s^2 per rad of pitch nozzle (Table 4.2: 2210 ft lb at 30 deg)."""
    h = hover_data()
    k = h["controls"]
    per_deg = k["pitch_moment_ft_lb"] / h["constants"]["Iy_slug_ft2"] / k["delta_pn_max_deg"]
    return per_deg / DEG2RAD


def hover_longitudinal(cm2: float | None = None, delta_Mq_per_s: float = 0.0,
                       gravity_in_w: bool = True) -> ct.StateSpace:
    """Hover longitudinal StateSpace, body axes (eqs. 36-38, Table 3.3).

    States ``u_fps, w_fps, q_rad_s, theta_rad``; inputs ``delta_pn_rad``
    (pitch nozzle, positive nose up) and ``thrust_lbf`` (propeller thrust
    increment); outputs the states.

    Parameters
    ----------
    cm2 : float, optional
        The untrimmed slipstream pitching-moment coefficient C_m'' that
        multiplies Table 3.3's M_u and M_T. Default: the Table 4.3 fit stored
        in hover.toml (``Cm2_fit``). ``0.0`` gives the no-M_u model.
    delta_Mq_per_s : float
        Pitch-rate damping added by a damper, 1/s (negative damps).
    gravity_in_w : bool
        Keep the ``-g sin(theta0) theta`` term of w_dot (default); False is
        eq. (37) literally as printed, for comparison only.

    Notes
    -----
    Eq. (37) as printed (with v_dot on its left: the left sides of (37) and
    (39) are swapped) has no gravity term; linearizing ``g cos(theta)``
    about theta0 adds ``-g sin(theta0) theta`` to w_dot, kept here.
    """
    h = hover_data()
    k, lon = h["constants"], h["longitudinal"]
    cm2 = float(lon["Cm2_fit"]) if cm2 is None else float(cm2)
    g = k["g_fps2"]
    th0 = k["theta0_deg"] * DEG2RAD
    M_u = lon["M_u_over_Cm2"] * cm2
    M_T = lon["M_T_over_Cm2"] * cm2
    M_q = lon["M_q_per_s"] + delta_Mq_per_s
    A = np.array([
        [lon["X_u_per_s"], lon["X_w_per_s"], 0.0, -g * math.cos(th0)],
        [lon["Z_u_per_s"], lon["Z_w_per_s"], 0.0, -g * math.sin(th0) if gravity_in_w else 0.0],
        [M_u, lon["M_w_per_ft_s"], M_q, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ])
    # The tail nozzle (16 ft aft) pushes down (+z) to pitch nose up.
    z_dpn = _hover_force_per_deg() / k["m_slug"] / DEG2RAD
    B = np.array([
        [0.0, lon["X_T_fps2_per_lb"]],
        [z_dpn, lon["Z_T_fps2_per_lb"]],
        [hover_pitch_control_per_rad(), M_T],
        [0.0, 0.0],
    ])
    return ct.ss(A, B, np.eye(4), np.zeros((4, 2)), states=HOVER_LONG_STATES,
                 inputs=HOVER_LONG_INPUTS, outputs=HOVER_LONG_STATES, name="ryan92_hover_long")


def hover_lateral(ixz_coupling: bool = True) -> ct.StateSpace:
    """Hover lateral-directional StateSpace, body axes (eqs. 39-41, Table 3.3).

    States ``v_fps, p_rad_s, r_rad_s, phi_rad, psi_rad`` where phi and psi
    are small rotations about the body x (thrust) and z axes, so
    ``phi_dot = p`` and ``psi_dot = r`` (the report's L'_phidot, L'_psidot
    are L_p, L_r). Inputs ``delta_yn_rad`` (yaw nozzle, positive nose right)
    and ``delta_beta_rad`` (differential propeller pitch, positive rolls
    right, Table 3.3 L'_dbeta > 0); outputs the states. Eq. (39) is printed
    with w_dot on its left (the left sides of (37) and (39) are swapped); it
    is v_dot, gravity terms ``g cos(theta0) phi + g sin(theta0) psi`` as
    printed.
    """
    h = hover_data()
    k, lat = h["constants"], h["lateral"]
    g = k["g_fps2"]
    th0 = k["theta0_deg"] * DEG2RAD
    E = np.eye(5)
    if ixz_coupling:
        E[1, 2] = -k["Ixz_slug_ft2"] / k["Ix_slug_ft2"]
        E[2, 1] = -k["Ixz_slug_ft2"] / k["Iz_slug_ft2"]
    F = np.array([
        [lat["Y_v_per_s"], 0.0, 0.0, g * math.cos(th0), g * math.sin(th0)],
        [lat["L_v_per_ft_s"], lat["L_p_per_s"], lat["L_r_per_s"], 0.0, 0.0],
        [lat["N_v_per_ft_s"], lat["N_p_per_s"], lat["N_r_per_s"], 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0],
    ])
    c = h["controls"]
    # Nose-right yaw from the tail nozzle means a side force to the left (-y).
    y_dyn = -_hover_force_per_deg() / k["m_slug"] / DEG2RAD
    n_dyn = c["yaw_moment_ft_lb"] / k["Iz_slug_ft2"] / c["delta_yn_max_deg"] / DEG2RAD
    G = np.array([
        [y_dyn, 0.0],
        [0.0, lat["L_dbeta_per_deg_s2"] / DEG2RAD],  # L'_delta_yn: f(T_n), not given -> 0
        [n_dyn, lat["N_dbeta_per_deg_s2"] / DEG2RAD],
        [0.0, 0.0],
        [0.0, 0.0],
    ])
    A = np.linalg.solve(E, F)
    B = np.linalg.solve(E, G)
    return ct.ss(A, B, np.eye(5), np.zeros((5, 2)), states=HOVER_LAT_STATES,
                 inputs=HOVER_LAT_INPUTS, outputs=HOVER_LAT_STATES, name="ryan92_hover_lat")


def table_4_3_long_targets() -> np.ndarray:
    """Table 4.3 longitudinal roots as [real1, real2, sigma, omega_d] (1/s)."""
    t = hover_data()["table_4_3"]
    return np.array([*sorted(t["long_real_roots"]), *t["long_complex_root"]], dtype=float)


def _hover_long_features(cm2: float) -> np.ndarray | None:
    ev = np.linalg.eigvals(hover_longitudinal(cm2=cm2).A)
    real = np.sort(ev[np.abs(ev.imag) < 1e-9].real)
    cplx = ev[ev.imag > 1e-9]
    if len(real) != 2 or len(cplx) != 1:
        return None
    return np.array([real[0], real[1], cplx[0].real, cplx[0].imag])


def fit_cm2() -> float:
    """C_m'' that best fits Table 4.3's longitudinal roots (relative least squares)."""
    target = table_4_3_long_targets()

    def residual(x: np.ndarray) -> np.ndarray:
        f = _hover_long_features(float(x[0]))
        if f is None:  # root pattern changed: push the solver back
            return np.full(4, 10.0)
        return (f - target) / np.abs(target)

    return float(least_squares(residual, x0=[0.0], x_scale=0.01).x[0])
