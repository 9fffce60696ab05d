"""Maneuver point, static and dynamic margin, CAP: seed 003's pitch-dynamics scales.

Seed 003 (Phillips et al., "Characteristic length and dynamic time scale
associated with aircraft pitching motion") shows that the short-period
frequency and the control anticipation parameter (CAP) scale with the
*dynamic margin* ``l_mp / r_yy`` -- the distance the stick-fixed maneuver
point lies aft of the c.g. over the pitch radius of gyration -- and not with
the static margin. This module writes its Eqs. (9), (11)-(12), (18)-(24),
(27)-(45) and (50)-(51) as functions.

Units are the seed's: ft, slug, s, lbf, rad; ``g = 32.2 ft/s^2``
(:data:`vsim.core.units.G_SEED_FPS2`, the value every derived row of seed 003's
Tables 1-3 reproduces with). Dimensional derivatives follow the seed's
notation: ``L_alpha`` lift per rad (lbf), ``m_alpha`` moment about the c.g.
per rad (ft lbf), ``m_q`` moment per rad/s (ft lbf s), ``L_q`` lift per rad/s
(lbf s), ``L_alphadot`` lift per rad/s of alpha rate (lbf s). Distances ``l``
are measured aft of the c.g.

:func:`short_period_estimate` applies the same estimators to any linear
longitudinal :class:`control.StateSpace` (states found by name), and
:func:`host_margins` to a host airplane's dimensional derivatives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vsim.core.errors import ConfigError, VsimError
from vsim.core.paths import models_dir, read_toml
from vsim.core.units import G_SEED_FPS2

# Speed of sound at sea level of the standard atmosphere, ft/s; with the
# troposphere lapse it gives seed 003's Mach rows (Tables 1-3) to 2 decimals.
_A0_FPS = 1116.45
_T0_R = 518.67
_LAPSE_R_FT = 0.00356616
_TROPOPAUSE_FT = 36089.24


# --- Eq. (29), (19), (20): the dynamic length and time scales -----------------------------


def pitch_radius_of_gyration_ft(
    Iyy_slug_ft2: float, W_lbf: float, g_fps2: float = G_SEED_FPS2
) -> float:
    """Eq. (29): ``r_yy = sqrt(Iyy / M)``, ft, with ``M = W / g`` (slug)."""
    return math.sqrt(Iyy_slug_ft2 * g_fps2 / W_lbf)


def dynamic_time_scale_s(vt_fps: float, g_fps2: float = G_SEED_FPS2) -> float:
    """Eq. (19): the dynamic time scale ``V_o / g``, s."""
    return vt_fps / g_fps2


def dynamic_pitch_rate(q_rad_s: float, vt_fps: float, g_fps2: float = G_SEED_FPS2) -> float:
    """Eq. (20): dimensionless dynamic pitch rate ``V_o q / g`` (centripetal over gravity)."""
    return vt_fps * q_rad_s / g_fps2


def traditional_time_scale_s(c_ref_ft: float, vt_fps: float) -> float:
    """Eq. (17): the traditional reference time ``c_ref / (2 V_o)``, s."""
    return c_ref_ft / (2.0 * vt_fps)


# --- coefficients -------------------------------------------------------------------------


def weight_coefficient(W_lbf: float, rho_slug_ft3: float, vt_fps: float, S_ft2: float) -> float:
    """``C_W = W / (rho V^2 S / 2)`` (equals C_L in level flight)."""
    return W_lbf / (0.5 * rho_slug_ft3 * vt_fps**2 * S_ft2)


def dynamic_cm_alpha(Cm_alpha: float, c_ref_ft: float, r_yy_ft: float) -> float:
    """Eq. (43): ``C_m(dyn),alpha = (c_ref / r_yy) C_m,alpha``, per rad.

    The dynamic moment coefficient of Eq. (41) uses ``r_yy`` as reference length.
    """
    return c_ref_ft / r_yy_ft * Cm_alpha


def dynamic_cm_q(
    Cm_qbar: float, c_ref_ft: float, r_yy_ft: float, vt_fps: float, g_fps2: float = G_SEED_FPS2
) -> float:
    """Eq. (44): ``C_m(dyn),q(dyn) = c_ref^2 g / (2 r_yy V^2) C_m,qbar``.

    ``Cm_qbar`` is per traditional dimensionless rate ``c_ref q / (2V)``; the
    result is per dynamic pitch rate ``V q / g`` (Eq. 20).
    """
    return c_ref_ft**2 * g_fps2 / (2.0 * r_yy_ft * vt_fps**2) * Cm_qbar


def dynamic_moment_coefficient(
    m_ftlbf: float, rho_slug_ft3: float, vt_fps: float, S_ft2: float, r_yy_ft: float
) -> float:
    """Eq. (41): ``C_m(dyn) = m / (rho V^2 S r_yy / 2)``."""
    return m_ftlbf / (0.5 * rho_slug_ft3 * vt_fps**2 * S_ft2 * r_yy_ft)


# --- Eq. (9), (18)-(24): maneuver point -----------------------------------------------


def elevator_per_g_rad(
    W_lbf: float,
    l_np_ft: float,
    m_q: float,
    m_de: float,
    L_de: float,
    vt_fps: float,
    L_q: float = 0.0,
    g_fps2: float = G_SEED_FPS2,
) -> float:
    """Eq. (9): elevator angle per g in a constant-speed pull-up, rad/g.

    ``m_de`` (ft lbf/rad) and ``L_de`` (lbf/rad) are the elevator moment and
    lift derivatives about the c.g.; ``l_np_ft`` the neutral point aft of the c.g.
    """
    return ((W_lbf - L_q * g_fps2 / vt_fps) * l_np_ft - m_q * g_fps2 / vt_fps) / (
        m_de + L_de * l_np_ft
    )


def neutral_point_ft(m_alpha: float, L_alpha: float) -> float:
    """Eq. (22) solved for ``l_np = -m_alpha / L_alpha``, ft aft of the c.g."""
    return -m_alpha / L_alpha


def maneuver_point_ft(
    m_alpha: float,
    L_alpha: float,
    m_q: float,
    W_lbf: float,
    vt_fps: float,
    L_q: float = 0.0,
    g_fps2: float = G_SEED_FPS2,
) -> float:
    """Eqs. (18), (21), (23): stick-fixed maneuver point aft of the c.g., ft.

    ``l_mp = -m_alpha/L_alpha - m_qdyn / (W - L_qdyn)`` with the dynamic-rate
    derivatives ``m_qdyn = m_q g / V`` and ``L_qdyn = L_q g / V``. With
    ``L_q = 0`` this is Eq. (24), the MIL-STD-1797A form.
    """
    m_qdyn = m_q * g_fps2 / vt_fps
    L_qdyn = L_q * g_fps2 / vt_fps
    return neutral_point_ft(m_alpha, L_alpha) - m_qdyn / (W_lbf - L_qdyn)


def static_margin(Cm_alpha: float, CL_alpha: float) -> float:
    """``l_np / c_ref = -C_m,alpha / C_L,alpha`` (the traditional static margin)."""
    return -Cm_alpha / CL_alpha


def maneuver_margin(
    Cm_alpha: float,
    CL_alpha: float,
    Cm_qbar: float,
    C_W: float,
    c_ref_ft: float,
    vt_fps: float,
    g_fps2: float = G_SEED_FPS2,
) -> float:
    """Eq. (45), left side: ``l_mp / c_ref = -Cm_a/CL_a - (c_ref g / 2V^2) Cm_qbar / C_W``."""
    return -Cm_alpha / CL_alpha - c_ref_ft * g_fps2 / (2.0 * vt_fps**2) * Cm_qbar / C_W


def dynamic_margin(Cm_dyn_alpha: float, CL_alpha: float, Cm_dyn_q: float, C_W: float) -> float:
    """Eqs. (32), (40), (42): ``l_mp / r_yy = -Cm(dyn)_a / CL_a - Cm(dyn)_q(dyn) / C_W``."""
    return -Cm_dyn_alpha / CL_alpha - Cm_dyn_q / C_W


def minimum_dynamic_margin(
    r_yy_ft: float,
    q_c_s2: float,
    g_fps2: float = G_SEED_FPS2,
    L_qdyn_over_W: float = 0.0,
    L_alphadotdyn_over_W: float = 0.0,
) -> float:
    """Eqs. (38)-(39): least ``l_mp / r_yy`` meeting a CAP minimum ``q_c`` (s^-2).

    ``r_yy q_c / g`` times ``(1 + L_adot_dyn/W) / (1 - L_q_dyn/W)`` (Eq. 38);
    both ratios default to 0, giving Eq. (39).
    """
    return r_yy_ft * q_c_s2 / g_fps2 * (1.0 + L_alphadotdyn_over_W) / (1.0 - L_qdyn_over_W)


def minimum_maneuver_margin(
    r_yy_ft: float, q_c_s2: float, c_ref_ft: float, g_fps2: float = G_SEED_FPS2
) -> float:
    """Eq. (45), right side: least ``l_mp / c_ref = r_yy^2 q_c / (c_ref g)``."""
    return r_yy_ft**2 * q_c_s2 / (c_ref_ft * g_fps2)


# --- Eq. (11)-(12), (27)-(37), (50)-(51): short period and CAP -------------------------


def short_period_omega_n_eq11(
    l_np_ft: float,
    m_q: float,
    L_alpha: float,
    Iyy_slug_ft2: float,
    mass_slug: float,
    vt_fps: float,
    L_q: float = 0.0,
    L_alphadot: float = 0.0,
) -> float:
    """Eq. (11): ``omega_n^2 = [l_np (M V - L_q) - m_q] L_alpha / (Iyy (M V + L_adot))``, rad/s."""
    MV = mass_slug * vt_fps
    w2 = (l_np_ft * (MV - L_q) - m_q) * L_alpha / (Iyy_slug_ft2 * (MV + L_alphadot))
    return _sqrt_or_error(w2, "Eq. (11)")


def short_period_zeta_eq12(
    omega_n_rad_s: float,
    m_q: float,
    m_alphadot: float,
    L_alpha: float,
    Iyy_slug_ft2: float,
    mass_slug: float,
    vt_fps: float,
    L_q: float = 0.0,
    L_alphadot: float = 0.0,
) -> float:
    """Eq. (12): short-period damping ratio from the constant-speed pitch equations."""
    MV = mass_slug * vt_fps
    return (
        (L_alpha - (MV - L_q) * m_alphadot / Iyy_slug_ft2) / (MV + L_alphadot) - m_q / Iyy_slug_ft2
    ) / (2.0 * omega_n_rad_s)


def short_period_omega_n_eq27(
    L_alpha: float,
    l_mp_ft: float,
    Iyy_slug_ft2: float,
    W_lbf: float,
    L_qdyn: float = 0.0,
    L_alphadotdyn: float = 0.0,
) -> float:
    """Eq. (27): ``omega_n = sqrt(L_a l_mp / Iyy (1 - L_qdyn/W) / (1 + L_adotdyn/W))``.

    The OCR prints the correction's numerator with ``L_adot``; Eq. (25) and
    Eq. (30)'s derivation make it ``L_qdyn`` (dynamic-rate derivatives, lbf).
    """
    w2 = L_alpha * l_mp_ft / Iyy_slug_ft2 * (1 - L_qdyn / W_lbf) / (1 + L_alphadotdyn / W_lbf)
    return _sqrt_or_error(w2, "Eq. (27)")


def short_period_omega_n_eq33(
    CL_alpha_over_CW: float, dynamic_margin_: float, r_yy_ft: float, g_fps2: float = G_SEED_FPS2
) -> float:
    """Eqs. (30)/(33): ``omega_n^2 = (L_a/W)(l_mp/r_yy)(g/r_yy)``, rad/s.

    ``L_alpha / W`` is the acceleration sensitivity (Eq. 31), equal to
    ``C_L,alpha / C_W``, g per rad.
    """
    w2 = CL_alpha_over_CW * dynamic_margin_ * g_fps2 / r_yy_ft
    return _sqrt_or_error(w2, "Eq. (33)")


def cap_eq34(omega_n_rad_s: float, n_alpha_g_rad: float) -> float:
    """Eq. (34): ``CAP = omega_n^2 / (L_alpha / W)``, s^-2 (per g per rad, as customary)."""
    return omega_n_rad_s**2 / n_alpha_g_rad


def cap_eq37(l_mp_ft: float, r_yy_ft: float, g_fps2: float = G_SEED_FPS2) -> float:
    """Eq. (37): ``CAP ~= l_mp g / r_yy^2``, s^-2 -- independent of ``L_alpha / W``."""
    return l_mp_ft * g_fps2 / r_yy_ft**2


def omega_n_eq50(
    m_q: float, Z_alpha: float, m_alpha: float, Iyy_slug_ft2: float, MV: float
) -> float:
    """Eq. (50): the traditional approximation ``sqrt(m_q Z_a / (Iyy M V) - m_a / Iyy)``.

    ``Z_alpha`` (lbf/rad, z down) includes drag: ``Z_a ~= -(L_a + D)``.
    """
    return _sqrt_or_error(m_q / Iyy_slug_ft2 * Z_alpha / MV - m_alpha / Iyy_slug_ft2, "Eq. (50)")


def omega_n_eq51(
    m_q: float,
    Z_alpha: float,
    m_alpha: float,
    Iyy_slug_ft2: float,
    MV: float,
    Z_q: float = 0.0,
    Z_alphadot: float = 0.0,
) -> float:
    """Eq. (51): Eq. (50) with the lift changes due to ``q`` and ``alpha-dot`` kept."""
    w2 = (m_q / Iyy_slug_ft2 * Z_alpha / MV - m_alpha / Iyy_slug_ft2 * (1 + Z_q / MV)) / (
        1 - Z_alphadot / MV
    )
    return _sqrt_or_error(w2, "Eq. (51)")


def cap_minimum_s2(category: str, level: int) -> float:
    """Eq. (36): minimum CAP ``q_c`` quoted by seed 003 (from models/seed003/cap_minimum.toml)."""
    table = _load_toml(models_dir() / "seed003" / "cap_minimum.toml")
    cat = category.upper()
    if cat not in ("A", "B", "C") or level not in (1, 2):
        raise VsimError(
            f"cap_minimum_s2: category {category!r} level {level!r}; allowed A/B/C and 1/2"
        )
    return float(table[cat][f"level{level}"])


# --- a seed-003 case (one column of Tables 1-3) ----------------------------------------


@dataclass(frozen=True)
class PitchCase:
    """One flight case of seed 003 Tables 1-3: the table's input rows.

    Parameters
    ----------
    airplane, label : str
        Names, e.g. ``"Boeing 747-100"``, ``"T2-I"``.
    category : str
        Flight-phase category (A, B, C) setting ``q_c_s2``.
    q_c_s2 : float
        Minimum CAP used for the minimum dynamic margin, s^-2 (Eq. 36).
    altitude_ft, rho_slug_ft3, vt_fps : float
        Flight condition.
    S_ft2, c_ref_ft : float
        Wing area and reference chord.
    W_lbf, Iyy_slug_ft2 : float
        Weight and pitch inertia.
    CL_alpha, Cm_alpha, Cm_qbar : float
        Per rad; ``Cm_qbar`` per ``c_ref q / 2V``.
    """

    airplane: str
    label: str
    category: str
    q_c_s2: float
    altitude_ft: float
    rho_slug_ft3: float
    vt_fps: float
    S_ft2: float
    c_ref_ft: float
    W_lbf: float
    Iyy_slug_ft2: float
    CL_alpha: float
    Cm_alpha: float
    Cm_qbar: float
    g_fps2: float = G_SEED_FPS2
    source: str = ""

    @property
    def mass_slug(self) -> float:
        return self.W_lbf / self.g_fps2

    @property
    def qbar_psf(self) -> float:
        return 0.5 * self.rho_slug_ft3 * self.vt_fps**2

    def dimensional(self) -> dict[str, float]:
        """Dimensional derivatives: L_alpha (lbf/rad), m_alpha (ft lbf/rad), m_q (ft lbf s/rad)."""
        qS = self.qbar_psf * self.S_ft2
        return {
            "L_alpha": qS * self.CL_alpha,
            "m_alpha": qS * self.c_ref_ft * self.Cm_alpha,
            "m_q": qS * self.c_ref_ft * self.c_ref_ft / (2.0 * self.vt_fps) * self.Cm_qbar,
        }


@dataclass(frozen=True)
class PitchMargins:
    """The derived rows of seed 003 Tables 1-3 plus the short-period estimates.

    All lengths ft, frequencies rad/s, CAP s^-2.
    """

    case: PitchCase
    mach: float
    r_yy_ft: float
    C_W: float
    Cm_dyn_alpha: float
    Cm_dyn_q: float
    static_margin: float  # l_np / c_ref
    maneuver_margin: float  # l_mp / c_ref
    dynamic_margin: float  # l_mp / r_yy
    min_dynamic_margin: float  # r_yy q_c / g
    l_np_ft: float
    l_mp_ft: float
    n_alpha_g_rad: float  # L_alpha / W
    omega_n_eq33_rad_s: float
    omega_n_eq11_rad_s: float
    cap_eq37_s2: float
    extra: dict = field(default_factory=dict)


def mach_number(vt_fps: float, altitude_ft: float) -> float:
    """Mach in the standard atmosphere (troposphere lapse, isothermal above 36,089 ft)."""
    t_ratio = 1.0 - _LAPSE_R_FT * min(altitude_ft, _TROPOPAUSE_FT) / _T0_R
    return vt_fps / (_A0_FPS * math.sqrt(t_ratio))


def pitch_margins(case: PitchCase) -> PitchMargins:
    """Every derived row of seed 003's tables for one case, and the Eq. (11)/(33) omega_n."""
    g = case.g_fps2
    r_yy = pitch_radius_of_gyration_ft(case.Iyy_slug_ft2, case.W_lbf, g)
    C_W = weight_coefficient(case.W_lbf, case.rho_slug_ft3, case.vt_fps, case.S_ft2)
    cma = dynamic_cm_alpha(case.Cm_alpha, case.c_ref_ft, r_yy)
    cmq = dynamic_cm_q(case.Cm_qbar, case.c_ref_ft, r_yy, case.vt_fps, g)
    dm = dynamic_margin(cma, case.CL_alpha, cmq, C_W)
    d = case.dimensional()
    l_np = neutral_point_ft(d["m_alpha"], d["L_alpha"])
    l_mp = maneuver_point_ft(d["m_alpha"], d["L_alpha"], d["m_q"], case.W_lbf, case.vt_fps, 0.0, g)
    n_alpha = case.CL_alpha / C_W
    return PitchMargins(
        case=case,
        mach=mach_number(case.vt_fps, case.altitude_ft),
        r_yy_ft=r_yy,
        C_W=C_W,
        Cm_dyn_alpha=cma,
        Cm_dyn_q=cmq,
        static_margin=static_margin(case.Cm_alpha, case.CL_alpha),
        maneuver_margin=maneuver_margin(
            case.Cm_alpha, case.CL_alpha, case.Cm_qbar, C_W, case.c_ref_ft, case.vt_fps, g
        ),
        dynamic_margin=dm,
        min_dynamic_margin=minimum_dynamic_margin(r_yy, case.q_c_s2, g),
        l_np_ft=l_np,
        l_mp_ft=l_mp,
        n_alpha_g_rad=n_alpha,
        omega_n_eq33_rad_s=short_period_omega_n_eq33(n_alpha, dm, r_yy, g),
        omega_n_eq11_rad_s=short_period_omega_n_eq11(
            l_np, d["m_q"], d["L_alpha"], case.Iyy_slug_ft2, case.mass_slug, case.vt_fps
        ),
        cap_eq37_s2=cap_eq37(l_mp, r_yy, g),
    )


def load_cases(filename: str) -> list[PitchCase]:
    """Cases of one seed-003 airplane file in models/seed003 (e.g. ``"boeing747_100.toml"``)."""
    path = models_dir() / "seed003" / filename
    data = _load_toml(path)
    need = (
        "category",
        "q_c_s2",
        "altitude_ft",
        "rho_slug_ft3",
        "vt_fps",
        "W_lbf",
        "Iyy_slug_ft2",
        "CL_alpha",
        "Cm_alpha",
        "Cm_qbar",
    )
    cases = []
    for i, row in enumerate(data.get("case", [])):
        missing = [k for k in need if k not in row]
        if missing:
            raise ConfigError(f"{path}: case[{i}] lacks {', '.join(missing)}; required: {need}")
        cases.append(
            PitchCase(
                airplane=data["name"],
                label=str(row.get("label", i)),
                category=row["category"],
                q_c_s2=float(row["q_c_s2"]),
                altitude_ft=float(row["altitude_ft"]),
                rho_slug_ft3=float(row["rho_slug_ft3"]),
                vt_fps=float(row["vt_fps"]),
                S_ft2=float(data["S_ft2"]),
                c_ref_ft=float(data["c_ref_ft"]),
                W_lbf=float(row["W_lbf"]),
                Iyy_slug_ft2=float(row["Iyy_slug_ft2"]),
                CL_alpha=float(row["CL_alpha"]),
                Cm_alpha=float(row["Cm_alpha"]),
                Cm_qbar=float(row["Cm_qbar"]),
                source=f"{data.get('source', path.name)} {row.get('table', '')}".strip(),
            )
        )
    if not cases:
        raise ConfigError(f"{path}: no [[case]] tables")
    return cases


def full_model(
    case: PitchCase, CD: float, CD_alpha: float, Cm_alphadot: float = 0.0
):  # -> control.StateSpace
    """Four-state stability-axis model of a seed-003 case, for checking the estimators.

    Level flight, thrust equal to drag and independent of speed, no Mach or
    speed derivatives (``C_L,u = C_D,u = C_m,u = 0``), no ``C_L,q`` or
    ``C_L,alphadot``. ``CD`` and ``CD_alpha`` are NOT in seed 003's tables;
    callers must state their source (tests use a parabolic-polar estimate).

    Returns a StateSpace with states ``dV_fps, alpha_rad, theta_rad, q_rad_s``
    and input ``delta_e_rad`` (zero column: the tables give no elevator power).
    """
    import control as ct

    g, V, m = case.g_fps2, case.vt_fps, case.mass_slug
    qS = case.qbar_psf * case.S_ft2
    CL = weight_coefficient(case.W_lbf, case.rho_slug_ft3, V, case.S_ft2)
    X_u = -2.0 * qS * CD / (m * V)
    X_a = qS * (CL - CD_alpha) / m
    Z_u = -2.0 * qS * CL / (m * V)
    Z_a = -qS * (case.CL_alpha + CD) / m
    c = case.c_ref_ft
    M_a = qS * c * case.Cm_alpha / case.Iyy_slug_ft2
    M_q = qS * c * c / (2 * V) * case.Cm_qbar / case.Iyy_slug_ft2
    M_ad = qS * c * c / (2 * V) * Cm_alphadot / case.Iyy_slug_ft2
    a_row = np.array([Z_u / V, Z_a / V, 0.0, 1.0])
    A = np.array(
        [
            [X_u, X_a, -g, 0.0],
            a_row,
            [0.0, 0.0, 0.0, 1.0],
            [M_ad * a_row[0], M_a + M_ad * a_row[1], 0.0, M_q + M_ad],
        ]
    )
    return ct.ss(
        A,
        np.zeros((4, 1)),
        np.eye(4),
        np.zeros((4, 1)),
        states=["dV_fps", "alpha_rad", "theta_rad", "q_rad_s"],
        inputs=["delta_e_rad"],
        outputs=["dV_fps", "alpha_rad", "theta_rad", "q_rad_s"],
    )


# --- any linear longitudinal model ---------------------------------------------------

_ALPHA_NAMES = ("alpha_rad", "alpha", "dalpha_rad", "w_fps")
_Q_NAMES = ("q_rad_s", "q", "dq_rad_s")
_NZ_NAMES = ("n_z_g", "nz_g", "n_z")


@dataclass(frozen=True)
class ShortPeriodEstimate:
    """Seed 003's estimators applied to one linear longitudinal model.

    Attributes
    ----------
    omega_est_rad_s, zeta_est : float
        From the constant-speed (alpha, q) partition of A: Eq. (51) form,
        ``omega^2 = a_aa a_qq - a_aq a_qa`` (Z_q, Z_alphadot and M_alphadot kept).
    omega_full_rad_s, zeta_full : float
        From the full model's eigenvalues (the higher-frequency pair).
    error_pct : float
        ``100 (omega_est / omega_full - 1)``; seed 003 reports -1.4 .. +1.9 %
        over 70 airplanes (Fig. 7a).
    n_alpha_g_rad : float
        Acceleration sensitivity ``L_alpha / W`` (output ``n_z_g`` per alpha if
        the model has that output, else ``-(V/g) a_aa``).
    cap_s2 : float
        Eq. (34) with the FULL-model omega.
    l_mp_ft, dynamic_margin : float or None
        Eq. (37) inverted, ``l_mp = CAP r_yy^2 / g``; None without ``r_yy_ft``.
    """

    omega_est_rad_s: float
    zeta_est: float
    omega_full_rad_s: float
    zeta_full: float
    error_pct: float
    n_alpha_g_rad: float
    cap_s2: float
    l_mp_ft: float | None
    dynamic_margin: float | None


def _find(names: list[str], candidates: tuple[str, ...], what: str, sysname: str) -> int:
    for cand in candidates:
        if cand in names:
            return names.index(cand)
    raise VsimError(
        f"model {sysname}: no {what} state/output among {names}; expected one of {candidates}"
    )


def short_period_pair(eigs: np.ndarray) -> tuple[float, float]:
    """(omega_n, zeta) of the higher-frequency pair of a longitudinal model's eigenvalues.

    A complex pair is taken as the short period when its ``|lambda|`` is the
    largest; an overdamped short period (two real roots larger than every
    complex pair) gives ``zeta >= 1`` from the two largest real roots.
    """
    eigs = np.asarray(eigs, dtype=complex)
    order = np.argsort(-np.abs(eigs))
    top = eigs[order[:2]]
    if abs(top[0].imag) > 1e-9:
        lam = top[0]
        w = abs(lam)
        return float(w), float(-lam.real / w)
    w = math.sqrt(abs(top[0].real * top[1].real))
    return float(w), float(-(top[0].real + top[1].real) / (2 * w))


def _full_short_period(sys, A: np.ndarray) -> tuple[float, float]:
    """Short period of the full model: vsim.core.modes' classification (servo, altitude and
    engine states are then no trouble), else the higher-frequency pair."""
    try:
        from vsim.core.modes import longitudinal_modes
    except ImportError:
        return short_period_pair(np.linalg.eigvals(A))
    sp = [m for m in longitudinal_modes(sys) if m.name == "short_period"]
    if not sp:
        raise VsimError(f"model {sys.name}: vsim.core.modes finds no short-period mode")
    return float(sp[0].omega_n_rad_s), float(sp[0].zeta)


def short_period_estimate(
    sys, vt_fps: float, r_yy_ft: float | None = None, g_fps2: float = G_SEED_FPS2
) -> ShortPeriodEstimate:
    """Seed 003's short-period estimators on any linear longitudinal StateSpace.

    Parameters
    ----------
    sys : control.StateSpace
        States named per docs/conventions.md (``alpha_rad`` and ``q_rad_s``
        required; airspeed and theta states allowed, they are what the
        estimator leaves out). Time in s, angles in rad.
    vt_fps : float
        Trim true airspeed, ft/s, for ``n/alpha``.
    r_yy_ft : float, optional
        Pitch radius of gyration; gives the maneuver point and dynamic margin.
    g_fps2 : float
        Gravity, ft/s^2 (seed 003 and seed 001 use 32.2).
    """
    names = list(sys.state_labels)
    ia = _find(names, _ALPHA_NAMES, "alpha", sys.name)
    iq = _find(names, _Q_NAMES, "pitch-rate", sys.name)
    A = np.asarray(sys.A, dtype=float)
    a_aa, a_aq, a_qa, a_qq = A[ia, ia], A[ia, iq], A[iq, ia], A[iq, iq]
    w2 = a_aa * a_qq - a_aq * a_qa
    w_est = _sqrt_or_error(w2, f"short-period partition of {sys.name}")
    z_est = -(a_aa + a_qq) / (2 * w_est)
    w_full, z_full = _full_short_period(sys, A)
    outs = list(sys.output_labels)
    n_alpha = None
    for cand in _NZ_NAMES:
        if cand in outs:
            n_alpha = abs(float(np.asarray(sys.C)[outs.index(cand), ia]))
            break
    if not n_alpha:
        n_alpha = -vt_fps / g_fps2 * a_aa
    cap = w_full**2 / n_alpha
    l_mp = dm = None
    if r_yy_ft is not None:
        l_mp = cap * r_yy_ft**2 / g_fps2
        dm = l_mp / r_yy_ft
    return ShortPeriodEstimate(
        omega_est_rad_s=w_est,
        zeta_est=float(z_est),
        omega_full_rad_s=w_full,
        zeta_full=z_full,
        error_pct=100.0 * (w_est / w_full - 1.0),
        n_alpha_g_rad=float(n_alpha),
        cap_s2=float(cap),
        l_mp_ft=l_mp,
        dynamic_margin=dm,
    )


# --- host airplane ---------------------------------------------------------------------


@dataclass(frozen=True)
class HostMargins:
    """Seed 003 margins of a host airplane from its dimensional derivatives (ft, lbf, s)."""

    l_np_ft: float
    l_mp_ft: float
    r_yy_ft: float
    dynamic_margin: float
    omega_n_eq11_rad_s: float
    omega_n_eq33_rad_s: float
    n_alpha_g_rad: float
    cap_eq37_s2: float


def host_margins(
    W_lbf: float,
    Iyy_slug_ft2: float,
    vt_fps: float,
    L_alpha: float,
    m_alpha: float,
    m_q: float,
    L_q: float = 0.0,
    L_alphadot: float = 0.0,
    g_fps2: float = G_SEED_FPS2,
) -> HostMargins:
    """Maneuver point, dynamic margin, omega_n and CAP of any airplane (e.g. the B-26 host).

    Parameters are dimensional derivatives about the c.g. in the seed's
    notation (see module docstring): lbf/rad, ft lbf/rad, ft lbf s/rad, lbf s/rad.
    """
    r_yy = pitch_radius_of_gyration_ft(Iyy_slug_ft2, W_lbf, g_fps2)
    l_np = neutral_point_ft(m_alpha, L_alpha)
    l_mp = maneuver_point_ft(m_alpha, L_alpha, m_q, W_lbf, vt_fps, L_q, g_fps2)
    n_alpha = L_alpha / W_lbf
    mass = W_lbf / g_fps2
    return HostMargins(
        l_np_ft=l_np,
        l_mp_ft=l_mp,
        r_yy_ft=r_yy,
        dynamic_margin=l_mp / r_yy,
        omega_n_eq11_rad_s=short_period_omega_n_eq11(
            l_np, m_q, L_alpha, Iyy_slug_ft2, mass, vt_fps, L_q, L_alphadot
        ),
        omega_n_eq33_rad_s=short_period_omega_n_eq33(n_alpha, l_mp / r_yy, r_yy, g_fps2),
        n_alpha_g_rad=n_alpha,
        cap_eq37_s2=cap_eq37(l_mp, r_yy, g_fps2),
    )


# --- helpers ---------------------------------------------------------------------------


def _sqrt_or_error(w2: float, where: str) -> float:
    if not np.isfinite(w2) or w2 <= 0.0:
        raise VsimError(
            f"{where}: omega_n^2 = {w2:.4g} <= 0 (maneuver point ahead of the c.g.: "
            "no oscillatory short period)"
        )
    return math.sqrt(w2)


def _load_toml(path: Path) -> dict:
    return read_toml(path, "seed 003 data file")
