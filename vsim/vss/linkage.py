"""Compliant elevator linkage: seed 000's reduced-stiffness control system (Zero fighter).

Horikoshi's idea: a deliberately soft elevator control run adds a stick
travel proportional to stick force. Stick force per g is nearly independent of
speed, while the rigid-linkage travel per g falls as ``1/V^2``; so the
compliant part flattens the travel-per-g curve and raises it at high speed.

Everything here is in the seed's units: m, kgf, s (rho in kgf s^2/m^4),
elevator and stick angles in rad unless a name says ``_deg``. Seed signs:
stick travel ``s`` and force ``P`` positive FORWARD (push), elevator positive
trailing edge down; a pull-up therefore has negative ``ds/dn`` and ``dP/dn``.
:class:`CompliantStick` converts to vsim's inceptor convention (pull
positive, inches and pounds) for the feel system.

Symbols (seed 000 nomenclature): ``G`` elevator gearing (elevator rad per
metre of grip travel), ``K1 = 1/(57.3 G)`` (m per elevator degree), ``K2``
stick travel per kgf from the linkage compliance (m/kgf), ``E`` stiffness
ratio (stick deflection under 60 kgf with the elevator held, over the stick
stroke; ``K2 = 6.62e-3 E`` for the A6M1, ``E = 0`` is rigid), ``l_s`` stick
length (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from vsim.core.compiled import jit
from vsim.core.errors import VsimError
from vsim.core.paths import models_dir, read_toml
from vsim.core.units import RAD2DEG

KGF2LBF = 2.2046226218  # 1 kgf in lbf (kgf = 9.80665 N)
M2IN = 1.0 / 0.0254

ZERO_FILE = "zero_a6m1.toml"


@lru_cache(maxsize=4)
def _load(filename: str = ZERO_FILE) -> dict:
    return read_toml(models_dir() / "seed000" / filename, "seed 000 data file")


def zero_data(filename: str = ZERO_FILE) -> dict:
    """The seed-000 data (Tables 1 and 2) as loaded from models/seed000."""
    return _load(filename)


# --- Eq. (1)-(2): linkage constants ------------------------------------------------------


def K1_m_per_deg(G_rad_per_m: float) -> float:
    """Nomenclature: ``K1 = 1/(57.3 G)``, stick travel per elevator degree, m/deg."""
    return 1.0 / (57.3 * G_rad_per_m)


def K2_m_per_kgf(E: float, K2_per_E: float = 6.62e-3) -> float:
    """Table 1 footnote: ``K2 = 6.62e-3 E`` m/kgf for the A6M1 (E = 0 rigid)."""
    if E < 0:
        raise VsimError(f"stiffness ratio E = {E}; allowed E >= 0 (0 is a rigid linkage)")
    return K2_per_E * E


@dataclass(frozen=True)
class LinkageConstants:
    """Eq. (2) groups and Table 2's derived rows for one stiffness (m, kgf, rad).

    ``k r^2 = 1/(G^2 K2)`` (kgf m/rad at the elevator), ``k l^2 = l_s^2/K2``,
    ``k r l = l_s/(G K2)``; also ``l_s/K2`` and ``l_s/(G^2 K2^2)`` (Table 2's
    "l_s/GK2^2", an OCR fault). Infinite for a rigid linkage (K2 = 0).
    """

    E: float
    K2_m_per_kgf: float
    ls_over_K2: float
    ls_over_GK2: float
    inv_G2K2: float
    ls_over_G2K22: float


def linkage_constants(
    E: float, G_rad_per_m: float, l_s_m: float, K2_per_E: float
) -> LinkageConstants:
    """Eq. (2) and the derived rows of Table 2 for stiffness ratio ``E``."""
    K2 = K2_m_per_kgf(E, K2_per_E)
    if K2 == 0:
        inf = math.inf
        return LinkageConstants(E, 0.0, inf, inf, inf, inf)
    G = G_rad_per_m
    return LinkageConstants(
        E=E,
        K2_m_per_kgf=K2,
        ls_over_K2=l_s_m / K2,
        ls_over_GK2=l_s_m / (G * K2),
        inv_G2K2=1.0 / (G * G * K2),
        ls_over_G2K22=l_s_m / (G * G * K2 * K2),
    )


# --- Eq. (3)-(7): steady pull-up ---------------------------------------------------------


def elevator_per_g_deg(vt_mps: float, d: dict) -> float:
    """Eq. (6): ``d delta_e / dn`` in a steady pull-up, deg/g (negative: trailing edge up).

    ``-(1/V^2) [2 (W/S) / (rho Cm_delta) (dCm/dCL)_fixed + 1.1 * 57.3 g l_t / tau_e]``
    with Table 1's per-degree ``Cm_delta``.
    """
    ws = d["W_kgf"] / d["S_m2"]
    bracket = 2.0 * ws / (d["rho_kgf_s2_m4"] * d["Cm_delta_per_deg"]) * d["dCm_dCL_fixed"]
    bracket += 1.1 * 57.3 * d["g_mps2"] * d["l_t_m"] / d["tau_e"]
    return -bracket / vt_mps**2


def elevator_increment_deg(vt_mps: float, n: float, d: dict) -> float:
    """Eq. (5): ``delta_e - delta_e0`` at load factor ``n``, deg (delta_e0: trim at C_L = 0)."""
    ws = d["W_kgf"] / d["S_m2"]
    term1 = 2.0 * n * ws / (d["rho_kgf_s2_m4"] * d["Cm_delta_per_deg"]) * d["dCm_dCL_fixed"]
    term2 = 1.1 * 57.3 * d["g_mps2"] * d["l_t_m"] / d["tau_e"] * (n - 1.0)
    return -(term1 + term2) / vt_mps**2


def stick_force_per_g_kgf(d: dict) -> float:
    """Eq. (7): ``dP/dn``, kgf/g (negative: a pull), independent of speed and of E.

    ``G eta_t S_e c_e [(W/S)(Ch_delta/Cm_delta)(dCm/dCL)_free
    - 57.3 g l_t (rho/2)(Ch_alpha_t - 1.1 Ch_delta / tau_e)]`` with Table 1's
    per-degree hinge-moment slopes; ``G`` in rad/m turns hinge moment into grip force.
    """
    ws = d["W_kgf"] / d["S_m2"]
    chd, cha, cmd = d["Ch_delta_per_deg"], d["Ch_alpha_t_per_deg"], d["Cm_delta_per_deg"]
    bracket = ws * chd / cmd * d["dCm_dCL_free"]
    bracket -= (
        57.3 * d["g_mps2"] * d["l_t_m"] * d["rho_kgf_s2_m4"] / 2.0 * (cha - 1.1 * chd / d["tau_e"])
    )
    return d["G_rad_per_m"] * d["eta_t"] * d["S_e_m2"] * d["c_e_m"] * bracket


def stick_travel_per_g_m(vt_mps: float, E: float, d: dict) -> float:
    """Eq. (4): ``ds/dn = K1 d(delta_e)/dn + K2 dP/dn``, m/g (negative: aft)."""
    K1 = K1_m_per_deg(d["G_rad_per_m"])
    K2 = K2_m_per_kgf(E, d["K2_per_E_m_per_kgf"])
    return K1 * elevator_per_g_deg(vt_mps, d) + K2 * stick_force_per_g_kgf(d)


def stick_travel_m(vt_mps: float, n: float, E: float, d: dict) -> float:
    """Eq. (3): ``s = K1 (delta_e - delta_e1) + K2 P`` at load factor ``n``, m from 1-g trim.

    ``delta_e1`` is the trim elevator at n = 1, so ``s(n=1) = 0``; ``P`` is the
    force increment from trim, ``(n - 1) dP/dn``.
    """
    K1 = K1_m_per_deg(d["G_rad_per_m"])
    K2 = K2_m_per_kgf(E, d["K2_per_E_m_per_kgf"])
    de = elevator_increment_deg(vt_mps, n, d) - elevator_increment_deg(vt_mps, 1.0, d)
    return K1 * de + K2 * (n - 1.0) * stick_force_per_g_kgf(d)


# --- Eq. (8)-(29): control-system dynamics --------------------------------------------


@dataclass(frozen=True)
class DynamicCase:
    """Seed 000 Table 2 at one speed, with its derived rows (m, kgf, s, rad).

    ``tau_s = m/(rho S V)`` is Perkins and Hage's time unit, ``mu = m/(rho S c)``,
    ``h = 2 k_y^2/(mu c^2)``; ``Cm_dalpha`` and ``Cm_dtheta`` the tail damping
    derivatives per ``d/d(t/tau)`` (Table 2's formulas, with ``S_t l_t/(S c)``).
    """

    vt_mps: float
    mass_kgf_s2_m: float
    tau_s: float
    mu: float
    h: float
    lt_over_muc: float
    Cm_dalpha: float
    Cm_dtheta: float
    qbar_kgf_m2: float
    q_eta_Se_ce: float
    CL: float
    CD: float
    CD_alpha: float
    Ch_deltadot_s: float


def dynamic_case(vt_mps: float, filename: str = ZERO_FILE) -> DynamicCase:
    """Table 2's airplane data at 50 or 150 m/s, derived rows recomputed from Table 1."""
    data = _load(filename)
    st, dy = data["steady"], data["dynamic"]
    speeds = dy["speed"]
    key = f"{vt_mps:g}"
    if key not in speeds:
        raise VsimError(
            f"models/seed000/{filename}: no [dynamic.speed.{key}]; allowed speeds "
            f"{', '.join(sorted(speeds, key=float))} m/s"
        )
    sp = speeds[key]
    m = st["W_kgf"] / st["g_mps2"]
    rho, S, c = st["rho_kgf_s2_m4"], st["S_m2"], st["c_m"]
    mu = m / (rho * S * c)
    lt_muc = st["l_t_m"] / (mu * c)
    vh = st["St_lt_over_Sc"]
    q = 0.5 * rho * vt_mps**2
    return DynamicCase(
        vt_mps=vt_mps,
        mass_kgf_s2_m=m,
        tau_s=m / (rho * S * vt_mps),
        mu=mu,
        h=2.0 * dy["k_y2_m2"] / (mu * c * c),
        lt_over_muc=lt_muc,
        Cm_dalpha=-dy["a_t"] * vh * st["eta_t"] * lt_muc * dy["deps_dalpha"],
        Cm_dtheta=-1.1 * dy["a_t"] * vh * st["eta_t"] * lt_muc,
        qbar_kgf_m2=q,
        q_eta_Se_ce=q * st["eta_t"] * st["S_e_m2"] * st["c_e_m"],
        CL=sp["CL"],
        CD=sp["CD"],
        CD_alpha=sp["CD_alpha"],
        Ch_deltadot_s=sp["Ch_deltadot_s"],
    )


def airplane_response(omega_rad_s: np.ndarray, case: DynamicCase, filename: str = ZERO_FILE):
    """Eqs. (13)-(18): ``alpha/delta_e`` and ``theta/delta_e`` (rad/rad, complex) at ``omega``.

    Solves Perkins and Hage's three nondimensional equations with
    ``d = i omega tau`` directly (Eq. 19's closed form is garbled by the OCR;
    its legible numerators F1, F2 are checked in the tests).
    """
    dy = _load(filename)["dynamic"]
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    alpha = np.empty(w.shape, dtype=complex)
    theta = np.empty(w.shape, dtype=complex)
    CL, CD, CDa = case.CL, case.CD, case.CD_alpha
    CLa, Cma, Cmd = dy["CL_alpha"], dy["Cm_alpha"], dy["Cm_delta"]
    for i, wi in enumerate(w):
        d = 1j * wi * case.tau_s
        # unknowns u, alpha, theta; right side from delta_e = 1 (Eq. 15's Cm_delta delta_e)
        A = np.array(
            [
                [CD + d, 0.5 * (CDa - CL), 0.5 * CL],
                [CL, 0.5 * CLa + d, -d],
                [0.0, Cma + case.Cm_dalpha * d, case.Cm_dtheta * d - case.h * d * d],
            ],
            dtype=complex,
        )
        x = np.linalg.solve(A, np.array([0.0, 0.0, -Cmd], dtype=complex))
        alpha[i], theta[i] = x[1], x[2]
    return alpha, theta


@dataclass(frozen=True)
class ControlResponse:
    """Frequency responses of the elevator control system to stick angle (seed 000 Eqs. 22-28).

    Attributes
    ----------
    omega_rad_s : ndarray
    de_ds : ndarray of complex
        ``delta_e / delta_s``, rad of elevator per rad of stick (Eq. 22, 25).
    P_ds : ndarray of complex
        ``P / delta_s``, kgf per rad of stick (Eq. 23, 26); positive pushes.
    alpha_ds, theta_ds : ndarray of complex
        Airplane response to stick, rad/rad (Eqs. 27-28).
    """

    omega_rad_s: np.ndarray
    E: float
    vt_mps: float
    de_ds: np.ndarray
    P_ds: np.ndarray
    alpha_ds: np.ndarray
    theta_ds: np.ndarray

    @staticmethod
    def phase_lag_deg(z: np.ndarray) -> np.ndarray:
        """The seed's phase lag ``phi`` of ``z = |z| exp(-i phi)``, deg."""
        return -np.angle(z) * RAD2DEG


def control_response(
    omega_rad_s, E: float, vt_mps: float, filename: str = ZERO_FILE
) -> ControlResponse:
    """Eqs. (10)-(12), (22)-(28): stick-to-elevator and stick-to-force frequency responses.

    Written in a form valid for the rigid linkage too: with ``X = omega^2 I_e + H``
    (``H`` the aerodynamic hinge moment per elevator rad, Eq. 24's bracket times
    ``q eta_t S_e c_e``), ``delta_e/delta_s = G l_s / (1 - G^2 K2 X)`` and
    ``P/delta_s = -omega^2 I_c/l_s - l_s G^2 X / (1 - G^2 K2 X)`` -- Eqs. (22)-(23)
    multiplied through by ``G^2 K2``.
    """
    data = _load(filename)
    st, dy = data["steady"], data["dynamic"]
    case = dynamic_case(vt_mps, filename)
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    a_de, th_de = airplane_response(w, case, filename)
    G, l_s = st["G_rad_per_m"], dy["l_s_m"]
    K2 = K2_m_per_kgf(E, st["K2_per_E_m_per_kgf"])
    alpha_s_de = (1.0 - dy["deps_dalpha"]) * a_de + 1j * w * st["l_t_m"] / vt_mps * th_de
    H = case.q_eta_Se_ce * (
        dy["Ch_delta"] + 1j * w * case.Ch_deltadot_s + dy["Ch_alpha_t"] * alpha_s_de
    )
    X = w**2 * dy["I_e_kgf_m_s2"] + H
    denom = 1.0 - G * G * K2 * X
    de_ds = G * l_s / denom
    P_ds = -(w**2) * dy["I_c_kgf_m_s2"] / l_s - l_s * G * G * X / denom
    return ControlResponse(w, E, vt_mps, de_ds, P_ds, a_de * de_ds, th_de * de_ds)


def stick_fixed_ch_delta_increment(E: float, vt_mps: float, filename: str = ZERO_FILE) -> float:
    """Eq. (29), Table 3: ``-1/(G^2 K2 q eta_t S_e c_e)``, added to ``C_h_delta`` (per rad).

    A stick held fixed behind a compliant linkage restrains the elevator
    like an extra (negative) hinge-moment slope. Rigid (E = 0) gives -inf.
    """
    st = _load(filename)["steady"]
    K2 = K2_m_per_kgf(E, st["K2_per_E_m_per_kgf"])
    q_sc = dynamic_case(vt_mps, filename).q_eta_Se_ce
    if K2 == 0:
        return -math.inf
    return -1.0 / (st["G_rad_per_m"] ** 2 * K2 * q_sc)


# --- the feel-system option ------------------------------------------------------------


@dataclass(frozen=True)
class StickPerG:
    """Stick gradients at one airspeed, in vsim's inceptor convention (pull positive).

    Attributes
    ----------
    travel_m_per_g : float
        Aft stick travel per g (positive for a pull-up), m/g.
    force_kgf_per_g : float
        Pull force per g, kgf/g.
    rigid_travel_m_per_g : float
        The part from elevator deflection through a rigid linkage, m/g.
    """

    travel_m_per_g: float
    force_kgf_per_g: float
    rigid_travel_m_per_g: float

    @property
    def travel_in_per_g(self) -> float:
        return self.travel_m_per_g * M2IN

    @property
    def force_lb_per_g(self) -> float:
        return self.force_kgf_per_g * KGF2LBF

    @property
    def travel_mm_per_g(self) -> float:
        return self.travel_m_per_g * 1000.0


@jit
def travel_m_per_g_at(vt_mps: float, rigid_ref_m_per_g: float, vt_ref_mps: float,
                      compliance_m_per_kgf: float, force_kgf_per_g: float
                      ) -> tuple[float, float]:
    """Eq. (4) at one airspeed: the rigid part ``~ 1/V^2`` and the whole travel per g.

    Parameters
    ----------
    vt_mps : float
        True airspeed, m/s (> 0).
    rigid_ref_m_per_g, vt_ref_mps : float
        The rigid linkage's travel per g at the reference airspeed, m/g; that speed, m/s.
    compliance_m_per_kgf, force_kgf_per_g : float
        ``K2``, m/kgf; the (speed-independent) force per g, kgf/g.

    Returns
    -------
    (rigid_m_per_g, travel_m_per_g)
    """
    rigid = rigid_ref_m_per_g * (vt_ref_mps / vt_mps) ** 2
    return rigid, rigid + compliance_m_per_kgf * force_kgf_per_g


@dataclass(frozen=True)
class CompliantStick:
    """Stick travel and force per g behind a compliant linkage (seed 000, Eqs. 4, 6, 7).

    The structure of Eq. (4): travel per g is a rigid-linkage part that
    scales as ``1/V^2`` (Eq. 6) plus ``K2`` times a speed-independent force
    per g (Eq. 7)::

        travel(V) = rigid_travel_ref * (V_ref / V)^2 + compliance * force

    so a larger compliance raises and flattens travel per g against speed.

    Parameters
    ----------
    rigid_travel_m_per_g_ref : float
        Aft stick travel per g with a rigid linkage at ``vt_ref_mps``, m/g (> 0).
    vt_ref_mps : float
        Reference true airspeed, m/s.
    force_kgf_per_g : float
        Pull force per g, kgf/g (> 0), taken independent of speed (Eq. 7).
    compliance_m_per_kgf : float
        ``K2``: extra stick travel per kgf of stick force, m/kgf (>= 0).

    Use :meth:`zero_fighter` for the A6M1 of seed 000, :meth:`from_inches`
    for a vsim airplane (e.g. the C-5A's 8 in/g and 60 lb/g at 206 ft/s), and
    :meth:`per_g` / :meth:`per_g_fps` to evaluate at an airspeed.
    """

    rigid_travel_m_per_g_ref: float
    vt_ref_mps: float
    force_kgf_per_g: float
    compliance_m_per_kgf: float = 0.0

    def __post_init__(self) -> None:
        if not (
            self.rigid_travel_m_per_g_ref > 0 and self.vt_ref_mps > 0 and self.force_kgf_per_g > 0
        ):
            raise VsimError(
                "CompliantStick: rigid_travel_m_per_g_ref, vt_ref_mps and force_kgf_per_g "
                "must be > 0 (pull-positive magnitudes)"
            )
        if self.compliance_m_per_kgf < 0:
            raise VsimError("CompliantStick: compliance_m_per_kgf must be >= 0 (0 is rigid)")

    @classmethod
    def zero_fighter(cls, E: float = 0.535, filename: str = ZERO_FILE) -> CompliantStick:
        """The A6M1 linkage of seed 000 with stiffness ratio ``E`` (0.535 as flown; 0 rigid)."""
        st = _load(filename)["steady"]
        v_ref = 50.0
        rigid = -K1_m_per_deg(st["G_rad_per_m"]) * elevator_per_g_deg(v_ref, st)
        return cls(
            rigid_travel_m_per_g_ref=rigid,
            vt_ref_mps=v_ref,
            force_kgf_per_g=-stick_force_per_g_kgf(st),
            compliance_m_per_kgf=K2_m_per_kgf(E, st["K2_per_E_m_per_kgf"]),
        )

    @classmethod
    def from_inches(
        cls,
        travel_in_per_g: float,
        force_lb_per_g: float,
        vt_ref_fps: float,
        compliance_fraction: float,
    ) -> CompliantStick:
        """A compliant stick giving ``travel_in_per_g`` and ``force_lb_per_g`` at ``vt_ref_fps``.

        ``compliance_fraction`` (0..1) is the share of the travel at the
        reference speed that comes from the linkage compliance (the A6M1 with
        E = 0.535 has 0.24 at 50 m/s). 0 reproduces a rigid linkage whose
        travel per g goes as ``1/V^2``.
        """
        if not 0.0 <= compliance_fraction < 1.0:
            raise VsimError(
                f"CompliantStick.from_inches: compliance_fraction {compliance_fraction}; "
                "allowed 0 <= f < 1"
            )
        travel_m = travel_in_per_g / M2IN
        force_kgf = force_lb_per_g / KGF2LBF
        return cls(
            rigid_travel_m_per_g_ref=travel_m * (1.0 - compliance_fraction),
            vt_ref_mps=vt_ref_fps * 0.3048,
            force_kgf_per_g=force_kgf,
            compliance_m_per_kgf=travel_m * compliance_fraction / force_kgf,
        )

    def per_g(self, vt_mps: float) -> StickPerG:
        """Stick gradients at true airspeed ``vt_mps`` (m/s); pull positive, m/g and kgf/g."""
        if vt_mps <= 0:
            raise VsimError(f"CompliantStick.per_g: airspeed {vt_mps} m/s; must be > 0")
        rigid, travel = travel_m_per_g_at(vt_mps, self.rigid_travel_m_per_g_ref,
                                          self.vt_ref_mps, self.compliance_m_per_kgf,
                                          self.force_kgf_per_g)
        return StickPerG(travel_m_per_g=travel, force_kgf_per_g=self.force_kgf_per_g,
                         rigid_travel_m_per_g=rigid)

    def per_g_fps(self, vt_fps: float) -> StickPerG:
        """:meth:`per_g` for an airspeed in ft/s (use ``.travel_in_per_g``, ``.force_lb_per_g``)."""
        return self.per_g(vt_fps * 0.3048)

    def stick_travel_m(self, force_kgf: float, elevator_travel_m: float) -> float:
        """Grip position from the two parts of Eq. (3): linkage travel plus ``K2 P``, m."""
        return elevator_travel_m + self.compliance_m_per_kgf * force_kgf
