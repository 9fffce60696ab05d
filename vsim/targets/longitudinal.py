"""C-5A longitudinal analog-computer model (seed 001, Sec. 2 and Appendix I).

The mechanized perturbation equations of Appendix I, in radians (the report's
57.3 factors only convert its degree-scaled computer variables):

    dV'   = -D_V dV - D_alpha alpha - D_theta theta + a_T
    z_ad alpha' = z_V dV + z_alpha alpha + z_theta theta + z_td q
                  - z_Vdot dV' + z_de delta_e
    q'    = m_V dV + m_alpha alpha + m_theta theta + m_q q
            + m_Vdot dV' + m_alphadot alpha' + m_de delta_e

drag equation along the flight path, z-force along body z, pitching moment
about body y; ``a_T`` is the thrust acceleration (ft/s^2): the host's thrust
increment over the host's mass (Appendix I "Note"). The synthetic
``m_Vdot dV'`` and ``m_theta theta`` terms are CAL's device to hold the
phugoid while the short period is varied.

Two derivative sets: ``"published"`` is the p. 18 schedule as printed;
``"synthesized"`` (default) re-solves the five free pitching-moment terms so
each configuration hits its modal targets exactly (docs/theory.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vsim.core.errors import ConfigError, VsimError
from vsim.core.statespace import StateSpace
from vsim.targets.c5a import (
    LONG_FILE,
    LongConfig,
    load_toml,
    long_config,
    require_number,
    require_table,
)

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

STATES = ["dV_fps", "alpha_rad", "theta_rad", "q_rad_s"]
INPUTS = ["delta_e_rad", "thrust_accel_fps2"]
OUTPUTS = ["theta_rad", "q_rad_s", "n_z_g", "alpha_rad", "gamma_rad", "h_dot_fps", "dV_fps"]
DERIVATIVE_SETS = ("synthesized", "published")
FREE_TERMS = ("m_alpha", "m_alphadot", "m_theta", "m_Vdot", "m_V")

_CONSTANT_KEYS = {
    "V0_fps": "V0_fps",
    "g_fps2": "g_fps2",
    "alpha0_rad": "alpha0_rad",
    "D_V": "D_V_per_s",
    "D_alpha": "D_alpha_fps2_per_rad",
    "D_theta": "D_theta_fps2_per_rad",
    "z_Vdot": "z_Vdot_per_fps",
    "z_V": "z_V_per_ft",
    "z_alpha": "z_alpha_per_s",
    "z_theta": "z_theta_per_s",
    "z_alphadot": "z_alphadot",
    "z_thetadot": "z_thetadot",
    "z_de": "z_de_per_s",
    "m_q": "m_q_per_s",
}


@dataclass(frozen=True)
class LongDerivatives:
    """One complete derivative set of the Appendix I equations.

    Units (ft, s, rad): D_V, z_alpha, z_theta, z_de, m_q, m_alphadot in 1/s
    (z_de per rad); D_alpha, D_theta in ft/s^2 per rad; z_Vdot in s/ft... per
    (ft/s^2); z_V in 1/ft; m_alpha, m_theta, m_de in 1/s^2; m_Vdot in rad/s^2
    per ft/s^2; m_V in rad/s^2 per ft/s; z_alphadot, z_thetadot dimensionless.
    """

    set_name: str
    f_nsp_cps: float
    V0_fps: float
    g_fps2: float
    alpha0_rad: float
    D_V: float
    D_alpha: float
    D_theta: float
    z_Vdot: float
    z_V: float
    z_alpha: float
    z_theta: float
    z_alphadot: float
    z_thetadot: float
    z_de: float
    m_q: float
    m_alpha: float
    m_alphadot: float
    m_theta: float
    m_Vdot: float
    m_V: float
    m_de: float
    source: str

    def as_dict(self) -> dict[str, float | str]:
        """All fields, for docs and JSON."""
        return asdict(self)


def published_derivatives(
    config: str | LongConfig, path: str | Path | None = None, nearest: bool = False
) -> LongDerivatives:
    """The p. 18 schedule row for the configuration's f_nsp, as printed.

    ``nearest``: for a derived configuration whose f_nsp the schedule does not
    print, the row nearest in f_nsp (the starting point of the synthesis,
    which re-solves the pitch terms for the configuration's own modes).
    """
    cfg = long_config(config, path)
    file, data = load_toml(path, LONG_FILE)
    consts = require_table(data, "constants", str(file))
    values = {
        k: require_number(consts, key, f"{file} [constants]") for k, key in _CONSTANT_KEYS.items()
    }
    rows = data.get("schedule")
    if not isinstance(rows, list) or not rows:
        raise ConfigError(f"{file}: missing [[schedule]] rows (the p. 18 derivative schedule)")
    found = [
        r for r in rows if abs(require_number(r, "f_nsp_cps", str(file)) - cfg.f_nsp_cps) < 1e-9
    ]
    if not found and nearest and cfg.is_derived:
        found = [min(rows, key=lambda r: abs(require_number(r, "f_nsp_cps", str(file))
                                              - cfg.f_nsp_cps))]
    if not found:
        have = ", ".join(str(r.get("f_nsp_cps")) for r in rows)
        raise ConfigError(
            f"{file}: no [[schedule]] row for f_nsp_cps = {cfg.f_nsp_cps} "
            f"(configuration {cfg.name}); rows: {have}"
        )
    row = found[0]
    where = f"{file} [[schedule]] f_nsp_cps={row['f_nsp_cps']}"
    for term in (*FREE_TERMS, "m_de"):
        values[term] = require_number(row, term, where)
    return LongDerivatives(
        set_name="published",
        f_nsp_cps=float(row["f_nsp_cps"]),
        source=str(row.get("source", where)),
        **values,
    )


def long_matrices(d: LongDerivatives) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A, B, C, D of the Appendix I equations (states/inputs/outputs as STATES...).

    The implicit dV' and alpha' on the right-hand sides are substituted row
    by row, which is exact because dV' does not depend on alpha' or q'.
    """
    vdot_x = np.array([-d.D_V, -d.D_alpha, -d.D_theta, 0.0])
    vdot_u = np.array([0.0, 1.0])
    adot_x = (np.array([d.z_V, d.z_alpha, d.z_theta, d.z_thetadot]) - d.z_Vdot * vdot_x) / (
        d.z_alphadot
    )
    adot_u = (np.array([d.z_de, 0.0]) - d.z_Vdot * vdot_u) / d.z_alphadot
    qdot_x = (
        np.array([d.m_V, d.m_alpha, d.m_theta, d.m_q]) + d.m_Vdot * vdot_x + d.m_alphadot * adot_x
    )
    qdot_u = np.array([d.m_de, 0.0]) + d.m_Vdot * vdot_u + d.m_alphadot * adot_u
    A = np.vstack([vdot_x, adot_x, [0.0, 0.0, 0.0, 1.0], qdot_x])
    B = np.vstack([vdot_u, adot_u, [0.0, 0.0], qdot_u])
    # Seed 001's Delta n_z = (V0/g)(z_V dV + z_alpha alpha + z_de de) is positive
    # down (z_alpha < 0); docs/conventions.md wants the load factor increment
    # positive up, hence the minus sign.
    k = d.V0_fps / d.g_fps2
    C = np.array(
        [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k * d.z_V, -k * d.z_alpha, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, -1.0, 1.0, 0.0],
            [0.0, -d.V0_fps, d.V0_fps, 0.0],
            [1.0, 0.0, 0.0, 0.0],
        ]
    )
    D = np.zeros((len(OUTPUTS), len(INPUTS)))
    D[2, 0] = -k * d.z_de
    return A, B, C, D


def _target_poly(cfg: LongConfig) -> np.ndarray:
    sp = [1.0, 2.0 * cfg.zeta_sp * cfg.omega_sp_rad_s, cfg.omega_sp_rad_s**2]
    ph = [1.0, 2.0 * cfg.zeta_p * cfg.omega_p_rad_s, cfg.omega_p_rad_s**2]
    return np.polymul(sp, ph)


def _char_poly(d: LongDerivatives) -> np.ndarray:
    return np.real(np.poly(long_matrices(d)[0]))


def synthesize_derivatives(
    published: LongDerivatives, cfg: LongConfig
) -> LongDerivatives:
    """Solve the free pitch terms so the modes hit the configuration's targets.

    The five free terms (FREE_TERMS) enter only the pitch row of A, so the
    characteristic polynomial's four coefficients are affine in them. Of the
    solutions of those four equations, take the one with the least change
    relative to the published row: minimize sum((dp_i / p_i)^2), the
    weighted minimum-norm solution dp = W J^T (J W J^T)^-1 r, W = diag(p_i^2).
    """
    p0 = np.array([getattr(published, t) for t in FREE_TERMS])

    def coeffs(p: np.ndarray) -> np.ndarray:
        return _char_poly(replace(published, **dict(zip(FREE_TERMS, p, strict=True))))[1:]

    target = _target_poly(cfg)[1:]
    c0 = coeffs(p0)
    # Affine, so unit-scaled differences give the Jacobian exactly (to rounding).
    J = np.column_stack([(coeffs(p0 + s * e) - c0) / s for e, s in zip(np.eye(5), p0, strict=True)])
    W = np.diag(p0**2)
    p = p0.copy()
    for _ in range(3):  # one step is exact; the rest polish rounding
        r = target - coeffs(p)
        p = p + W @ J.T @ np.linalg.solve(J @ W @ J.T, r)
    out = replace(
        published,
        set_name="synthesized",
        f_nsp_cps=cfg.f_nsp_cps,
        source=(
            f"synthesized from {published.source}: free pitch terms re-solved for "
            f"omega_sp {cfg.omega_sp_rad_s:.4f} rad/s, zeta_sp {cfg.zeta_sp}, "
            f"omega_p {cfg.omega_p_rad_s} rad/s, zeta_p {cfg.zeta_p}"
        ),
        **dict(zip(FREE_TERMS, (float(x) for x in p), strict=True)),
    )
    err = np.max(np.abs(_char_poly(out)[1:] - target))
    if err > 1e-10:
        raise VsimError(f"longitudinal synthesis for {cfg.name} did not converge (residual {err})")
    return out


def long_derivatives(
    config: str | LongConfig, derivatives: str = "synthesized", path: str | Path | None = None
) -> LongDerivatives:
    """The derivative set used for a configuration (see module docstring)."""
    if derivatives not in DERIVATIVE_SETS:
        raise VsimError(
            f"unknown derivative set '{derivatives}'; valid: {', '.join(DERIVATIVE_SETS)}"
        )
    cfg = long_config(config, path)
    pub = published_derivatives(cfg, path, nearest=derivatives == "synthesized")
    return pub if derivatives == "published" else synthesize_derivatives(pub, cfg)


def c5a_longitudinal(
    config: str | LongConfig, derivatives: str = "synthesized", path: str | Path | None = None
) -> ct.StateSpace:
    """The C-5A longitudinal model of one Table II configuration.

    Parameters
    ----------
    config : str or LongConfig
        Table II letter or ``BASE``.
    derivatives : {"synthesized", "published"}
        ``synthesized`` (default) hits the configuration's modal targets
        exactly; ``published`` is the p. 18 schedule as printed.
    path : path, optional
        Another longitudinal TOML file.

    Returns
    -------
    control.StateSpace
        States dV_fps, alpha_rad, theta_rad, q_rad_s; inputs delta_e_rad
        (elevator, trailing edge down positive) and thrust_accel_fps2;
        outputs theta_rad, q_rad_s, n_z_g (load factor increment, positive
        up), alpha_rad, gamma_rad (= theta - alpha), h_dot_fps (= V0 gamma,
        climb positive), dV_fps. All perturbations from trim.
    """
    return c5a_longitudinal_matrices(config, derivatives, path).to_control()


def c5a_longitudinal_matrices(
    config: str | LongConfig, derivatives: str = "synthesized", path: str | Path | None = None
) -> StateSpace:
    """:func:`c5a_longitudinal` as the run path carries it (:mod:`vsim.core.statespace`)."""
    d = long_derivatives(config, derivatives, path)
    A, B, C, D = long_matrices(d)
    # python-control refuses '.' in a system name (a derived configuration's numbers)
    name = long_config(config, path).name.replace(".", "p")
    return StateSpace(A, B, C, D, STATES, INPUTS, OUTPUTS, f"c5a_long_{name}")
