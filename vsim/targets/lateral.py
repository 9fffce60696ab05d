"""C-5A lateral-directional model (seed 001, Sec. 3, Appendix I, Tables I, III).

Appendix I's lateral matrix is written in body axes with the trim angle of
attack alpha0 and pitch attitude theta0 = alpha0 + gamma0 (small angles as
printed), with p = phi' - theta0 r:

    beta' = Y_beta beta + (Y_p + alpha0) p + (Y_r - 1) r + (g/V0) phi + Y_dr dr
    p'    = L'_beta beta + L'_p p + L'_r r + L'_da da + L'_dr dr
    r'    = N'_beta beta + N'_p p + N'_r r + N'_da da + N'_dr dr
    phi'  = p + theta0 r
    psi'  = r / cos(theta0)

The listed L and N derivatives are moments over Ix and Iz (Symbols list);
the matrix has no Ixz cross terms, so it needs the primed derivatives

    L' = (L + (Ixz/Ix) N) / (1 - Ixz^2/(Ix Iz)),  N' = (N + (Ixz/Iz) L) / (same)

formed here from the listed Ix, Iz, Ixz. This reading reproduces all of
Table I's CALCULATED column within 0.5 % (docs/theory.md gives the evidence
and the readings that do not).

Table III configurations keep the C5A's Dutch roll and spiral roots and
change roll damping and roll power: L'_p is re-solved (with the least
relative change of the other rotary and static derivatives that holds the
Dutch roll and spiral exactly) for the configuration's tau_R, and the
aileron derivatives are scaled so that the peak roll rate of a full-wheel
step through the aileron lag gives Table III's (pb/2u)_max.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.statespace import StateSpace
from vsim.core.stepper import DiscreteStepper
from vsim.targets.aileron_lag import AileronLag
from vsim.targets.c5a import (
    DERIVED_SEP,
    LAT_FILE,
    LOST_ROW,
    LatConfig,
    lat_config,
    load_toml,
    require_number,
    require_table,
)

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

STATES = ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad"]
INPUTS = ["delta_a_rad", "delta_r_rad"]
OUTPUTS = ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad", "psi_rad", "a_y_g"]

PB2U_DT_S = 1.0 / 200.0  # step for the (pb/2u)_max response
PB2U_WINDOW_S = 10.0  # search window for the first roll-rate peak
_SYNTH_TERMS = ("L_beta", "L_p", "L_r", "N_beta", "N_p", "N_r")
# Relative-change weights of the synthesis: L'_p is the parameter being set, so
# it is nearly free; the others move as little as possible.
_SYNTH_WEIGHTS = (1.0, 1.0e-4, 1.0, 1.0, 1.0, 1.0)


@dataclass(frozen=True)
class LatDerivatives:
    """A body-axis lateral derivative set with PRIMED moment derivatives.

    Y_beta, Y_dr in 1/s; Y_p, Y_r dimensionless; L_*, N_* (primed) in 1/s^2
    per rad (beta, controls) or 1/s per rad/s (p, r). theta0_rad = alpha0 +
    gamma0. delta_a_max_rad is the model aileron for full wheel.
    """

    config: str
    V0_fps: float
    g_fps2: float
    alpha0_rad: float
    theta0_rad: float
    b_ft: float
    delta_a_max_rad: float
    Y_beta: float
    Y_p: float
    Y_r: float
    Y_da: float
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
    source: str

    def as_dict(self) -> dict[str, float | str]:
        """All fields, for docs and JSON."""
        return asdict(self)


def listed_derivatives(path: str | Path | None = None) -> dict[str, float]:
    """Appendix I's lateral table as printed (unprimed), plus constants."""
    file, data = load_toml(path, LAT_FILE)
    der = require_table(data, "derivatives", str(file))
    con = require_table(data, "constants", str(file))
    ctl = require_table(data, "controls", str(file))
    out = {}
    for k in ("Y_beta", "Y_p", "Y_r", "Y_dr", "L_beta", "L_p", "L_r", "L_da", "L_dr",
              "N_beta", "N_p", "N_r", "N_da", "N_dr", "Ix_slugft2", "Iz_slugft2", "Ixz_slugft2"):
        out[k] = require_number(der, k, f"{file} [derivatives]")
    for k in ("V0_fps", "g_fps2", "alpha0_rad", "gamma0_deg", "b_ft"):
        out[k] = require_number(con, k, f"{file} [constants]")
    for k in ("delta_a_max_deg", "delta_r_max_deg"):
        out[k] = require_number(ctl, k, f"{file} [controls]")
    return out


def delta_a_max_rad(path: str | Path | None = None) -> float:
    """Model aileron (rad) for full wheel: 20 deg, vsim's stated choice."""
    return math.radians(listed_derivatives(path)["delta_a_max_deg"])


def delta_r_max_rad(path: str | Path | None = None) -> float:
    """Model rudder (rad) for full pedal: 25 deg, vsim's stated choice."""
    return math.radians(listed_derivatives(path)["delta_r_max_deg"])


def c5a_derivatives(path: str | Path | None = None) -> LatDerivatives:
    """The as-supplied set ``C5A``: listed derivatives primed with Ixz."""
    raw = listed_derivatives(path)
    ix, iz, ixz = raw["Ix_slugft2"], raw["Iz_slugft2"], raw["Ixz_slugft2"]
    den = 1.0 - ixz**2 / (ix * iz)
    primed = {}
    for s in ("beta", "p", "r", "da", "dr"):
        L, N = raw[f"L_{s}"], raw[f"N_{s}"]
        primed[f"L_{s}"] = (L + ixz / ix * N) / den
        primed[f"N_{s}"] = (N + ixz / iz * L) / den
    return LatDerivatives(
        config="C5A",
        V0_fps=raw["V0_fps"],
        g_fps2=raw["g_fps2"],
        alpha0_rad=raw["alpha0_rad"],
        theta0_rad=raw["alpha0_rad"] + math.radians(raw["gamma0_deg"]),
        b_ft=raw["b_ft"],
        delta_a_max_rad=math.radians(raw["delta_a_max_deg"]),
        Y_beta=raw["Y_beta"],
        Y_p=raw["Y_p"],
        Y_r=raw["Y_r"],
        Y_da=0.0,
        Y_dr=raw["Y_dr"],
        source="seed 001 App. I last table, primed with Ixz (docs/theory.md)",
        **primed,
    )


def lat_matrices(d: LatDerivatives) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A, B, C, D for states STATES, inputs INPUTS, outputs OUTPUTS."""
    th = d.theta0_rad
    A = np.array(
        [
            [d.Y_beta, d.Y_p + d.alpha0_rad, d.Y_r - 1.0, d.g_fps2 / d.V0_fps, 0.0],
            [d.L_beta, d.L_p, d.L_r, 0.0, 0.0],
            [d.N_beta, d.N_p, d.N_r, 0.0, 0.0],
            [0.0, 1.0, th, 0.0, 0.0],
            [0.0, 0.0, 1.0 / math.cos(th), 0.0, 0.0],
        ]
    )
    B = np.array(
        [[d.Y_da, d.Y_dr], [d.L_da, d.L_dr], [d.N_da, d.N_dr], [0.0, 0.0], [0.0, 0.0]]
    )
    C = np.vstack([np.eye(5), np.zeros((1, 5))])
    D = np.zeros((6, 2))
    # Lateral specific force at the c.g. (what an accelerometer reads), in g:
    # the aerodynamic side force over weight.
    k = d.V0_fps / d.g_fps2
    C[5, :3] = k * np.array([d.Y_beta, d.Y_p, d.Y_r])
    D[5] = k * np.array([d.Y_da, d.Y_dr])
    return A, B, C, D


def _ss(d: LatDerivatives) -> StateSpace:
    A, B, C, D = lat_matrices(d)
    return StateSpace(A, B, C, D, STATES, INPUTS, OUTPUTS,
                      f"c5a_lat_{d.config.replace('.', 'p')}")


def _char4(d: LatDerivatives) -> np.ndarray:
    """Characteristic polynomial of the beta, p, r, phi block (psi adds s)."""
    return np.real(np.poly(lat_matrices(d)[0][:4, :4]))


def _roots(d: LatDerivatives) -> dict[str, complex | float]:
    ev = np.linalg.eigvals(lat_matrices(d)[0][:4, :4])
    dr = [e for e in ev if e.imag > 1e-9]
    real = sorted((e.real for e in ev if abs(e.imag) <= 1e-9), key=abs)
    if len(dr) != 1 or len(real) != 2:
        raise VsimError(f"lateral model {d.config}: expected a Dutch roll pair and two real roots")
    return {"dutch": complex(dr[0]), "spiral": real[0], "roll": real[1]}


def synthesize_roll_damping(base: LatDerivatives, tau_r_s: float, name: str) -> LatDerivatives:
    """Re-solve L'_p for roll time constant tau_r_s, Dutch roll and spiral held.

    The target characteristic polynomial has the base set's Dutch-roll and
    spiral roots and the roll root -1/tau_r_s. Unknowns: L'_beta, L'_p, L'_r,
    N'_beta, N'_p, N'_r; the solution minimizes the weighted relative change
    sum(w_i (dx_i/x_i)^2) (L'_p nearly free) subject to the four polynomial
    equations, by Gauss-Newton steps of the weighted minimum-norm solution.
    """
    if not (tau_r_s > 0.0):
        raise VsimError(f"lateral configuration {name}: tau_r_s must be > 0, got {tau_r_s}")
    r = _roots(base)
    dr = r["dutch"]
    target = np.real(np.poly([-1.0 / tau_r_s, r["spiral"], dr, np.conj(dr)]))[1:]
    x0 = np.array([getattr(base, t) for t in _SYNTH_TERMS])
    Winv = np.diag(x0**2 / np.array(_SYNTH_WEIGHTS))

    def F(x: np.ndarray) -> np.ndarray:
        return _char4(replace(base, **dict(zip(_SYNTH_TERMS, x, strict=True))))[1:] - target

    x = x0.copy()
    for _ in range(50):
        f = F(x)
        h = 1e-6 * np.maximum(np.abs(x), 1e-3)
        J = np.column_stack([(F(x + hi * e) - F(x - hi * e)) / (2 * hi)
                             for e, hi in zip(np.eye(len(x)), h, strict=True)])
        x_new = x0 + Winv @ J.T @ np.linalg.solve(J @ Winv @ J.T, J @ (x - x0) - f)
        if np.max(np.abs(x_new - x) / np.abs(x0)) < 1e-13:
            x = x_new
            break
        x = x_new
    if np.max(np.abs(F(x))) > 1e-10:
        raise VsimError(f"lateral synthesis for {name} (tau_R {tau_r_s} s) did not converge")
    return replace(base, config=name, **dict(zip(_SYNTH_TERMS, (float(v) for v in x), strict=True)))


def full_wheel_roll_rate(
    d: LatDerivatives, duration_s: float = PB2U_WINDOW_S, dt_s: float = PB2U_DT_S
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll rate for a full right-wheel step through the aileron lag.

    Returns (t_s, p_rad_s, delta_a_rad). Right wheel rolls right, which in
    docs/conventions.md signs is negative aileron (L'_da < 0).
    """
    lag = AileronLag(full_scale=d.delta_a_max_rad)
    stepper = DiscreteStepper(_ss(d), dt_s)
    n = int(round(duration_s / dt_s))
    t = np.arange(1, n + 1) * dt_s
    p = np.empty(n)
    da = np.empty(n)
    cmd = -d.delta_a_max_rad
    for k in range(n):
        # Hold the lag's mid-step position (its own substeps are much finer).
        before = lag.pos
        after = lag.step(cmd, dt_s)
        da[k] = after
        y = stepper.step(np.array([0.5 * (before + after), 0.0]))
        p[k] = y[1]
    return t, p, da


def pb2u_max(d: LatDerivatives) -> float:
    """(pb/2u)_max: first peak of p for a full-wheel step, times b/(2 V0).

    Seed 001 Fig. 20: p_max includes the Dutch roll in the response, with the
    aileron lag in; u = V0 = 206 ft/s, b = 219 ft (C-5A dimensions). The
    peak is the first local maximum of p (or p at the end of the 10 s window
    if p is still rising).
    """
    _, p, _ = full_wheel_roll_rate(d)
    rising = np.diff(p) > 0
    peaks = np.nonzero(rising[:-1] & ~rising[1:])[0]
    p_max = p[peaks[0] + 1] if peaks.size else p[-1]
    return float(p_max * d.b_ft / (2.0 * d.V0_fps))


def lateral_derivatives(config: str | LatConfig, path: str | Path | None = None) -> LatDerivatives:
    """The derivative set of one lateral configuration (module docstring).

    Results for named configurations are cached per (name, path), in the
    process and in the user cache (:func:`_stored_derivatives`): the synthesis
    and the (pb/2u) response take about 0.13 s.
    """
    if isinstance(config, str):
        # one cache entry per configuration: a derived name is made canonical first
        key = lat_config(config, path).name if DERIVED_SEP in config else config.strip().upper()
        return _cached_derivatives(key, _cache_path(path))
    return _derive(config, path)


def _cache_path(path: str | Path | None) -> str | None:
    """``path`` as the cache keys it: None for the shipped file however it is named.

    A run's target names the shipped file by its path and the HQ grading by None: keyed
    apart, the same configuration was synthesized twice a run (0.13 s each, T).
    """
    if path is None:
        return None
    from vsim.core.paths import models_dir

    resolved = Path(path).resolve()
    return None if resolved == (models_dir() / LAT_FILE).resolve() else str(resolved)


@functools.lru_cache(maxsize=64)
def _cached_derivatives(name: str, path: str | None) -> LatDerivatives:
    return _stored_derivatives(name, path)


#: The user cache's folder of synthesized derivative sets (:func:`_stored_derivatives`).
STORE_FOLDER = "lat_derivatives"


def _stored_derivatives(name: str, path: str | None) -> LatDerivatives:
    """:func:`_derive` of a named configuration, kept in the user cache between processes.

    The synthesis and the full-wheel response (about 0.13 s of every run's set-up with a
    lateral target) give the same floats for the same inputs, so they are read from
    ``<user cache>/lat_derivatives/<digest>.json`` (:func:`_store_digest`: the name, the
    data file's bytes, the code and the libraries that compute them), written as JSON
    (a float's shortest repr reads back as the same float), never from ``models/``.
    A missing, partial or unreadable file is computed again and rewritten.
    """
    import json

    from vsim.core.paths import user_cache_dir, write_quietly

    try:
        file = user_cache_dir() / STORE_FOLDER / f"{_store_digest(name, path)}.json"
    except OSError:  # the data file unreadable: _derive says which, in one line
        return _derive(name, path)
    try:
        return LatDerivatives(**json.loads(file.read_text()))
    except (OSError, ValueError, TypeError):
        pass
    d = _derive(name, path)
    write_quietly(file, json.dumps(asdict(d)))
    return d


def _store_digest(name: str, path: str | None) -> str:
    """What a stored derivative set depends on: its name, the data file, code, libraries."""
    import hashlib
    from importlib import metadata  # python-control's version without its 2-s import

    import scipy

    from vsim.core.paths import models_dir

    h = hashlib.sha256(repr((name, path, np.__version__, scipy.__version__,
                             metadata.version("control"))).encode())
    data = Path(path) if path is not None else models_dir() / LAT_FILE
    code = sorted(Path(__file__).parent.glob("*.py")) + [
        Path(__file__).parents[1] / "core" / "stepper.py"]
    for f in [data, *code]:
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:24]


def _derive(config: str | LatConfig, path: str | Path | None) -> LatDerivatives:
    cfg = lat_config(config, path)
    base = c5a_derivatives(path)
    if cfg.name.upper() == "C5A":
        return base
    if cfg.is_lost or cfg.tau_r_s is None or cfg.pb2u_max is None:
        raise VsimError(
            f"lateral configuration {cfg.name}: {LOST_ROW} (only pilot ratings survive)"
        )
    d = synthesize_roll_damping(base, cfg.tau_r_s, cfg.name)
    # Roll power scales the whole aileron (both moments), as CAL's wheel-to-
    # aileron gain did; the response is linear in that scale for the fixed
    # full-wheel lag trajectory, so one evaluation fixes it.
    k = cfg.pb2u_max / pb2u_max(d)
    return replace(
        d,
        L_da=d.L_da * k,
        N_da=d.N_da * k,
        source=(
            f"synthesized from C5A for {cfg.source}: tau_R {cfg.tau_r_s} s, "
            f"(pb/2u)_max {cfg.pb2u_max}, Dutch roll and spiral of C5A held"
        ),
    )


def c5a_lateral(config: str | LatConfig = "C5A", path: str | Path | None = None) -> ct.StateSpace:
    """The C-5A lateral-directional model of one configuration.

    Parameters
    ----------
    config : str or LatConfig
        ``C5A`` (as supplied, Table I) or a Table III letter; ``Z`` raises
        VsimError (its row is lost).
    path : path, optional
        Another lateral TOML file.

    Returns
    -------
    control.StateSpace
        States beta_rad, p_rad_s, r_rad_s, phi_rad, psi_rad (body axes);
        inputs delta_a_rad (positive rolls left, L'_da < 0) and delta_r_rad
        (positive yaws left); outputs the states and a_y_g (lateral specific
        force, g). Full wheel is delta_a_max_rad() of aileron.
    """
    return c5a_lateral_matrices(config, path).to_control()


def c5a_lateral_matrices(config: str | LatConfig = "C5A", path: str | Path | None = None
                         ) -> StateSpace:
    """:func:`c5a_lateral` as the run path carries it (:mod:`vsim.core.statespace`)."""
    return _ss(lateral_derivatives(config, path))
