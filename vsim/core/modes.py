"""Modal analysis of linear airplane models: name every mode honestly.

Works on any ``control.StateSpace`` with named states: the C-5A models of
:mod:`vsim.targets.longitudinal` and :mod:`vsim.targets.lateral`, or blocks of a JSBSim host
linearization. States are found BY NAME; a name is lower-cased, anything
before the last ``/`` dropped, ``-`` read as ``_``, unit suffixes removed
(``_fps``, ``_fps2``, ``_rad_s``, ``_rad``, ``_deg_s``, ``_deg``, ``_ft``,
``_g``, ``_kt``) and a leading perturbation ``d`` or ``delta_`` dropped when
what is left is a known name. Accepted names (after that normalization):

- speed: v, vt, u, tas, vtrue, airspeed, speed, velocity (ft/s)
- alpha: alpha, aoa, a (rad); w (ft/s, read as w / V_ref)
- theta: theta, pitch;  q: q, pitch_rate
- beta: beta, sideslip (rad); v, v_side, vy (ft/s, read as v / V_ref; ``v``
  means side velocity only in lateral_modes)
- p: p, roll_rate;  r: r, yaw_rate;  phi: phi, bank, roll;
  psi: psi, heading, yaw
- aileron input (for zeta_phi): delta_a, da, aileron, aileron_cmd, ail,
  delta_a_cmd, with an optional _rad/_deg/_norm suffix

A ``_deg`` or ``_deg_s`` suffix means the state is in degrees; it is scaled
to radians for phi/beta. Every other state (altitude, servo and engine
states, ...) is kept in the eigen-analysis but belongs to no airplane mode, so
modes living mainly there come out as ``"other"``.

Classification uses modal participation factors |v_ki w_ik| (right times
left eigenvector), which do not depend on the units of any state; a mode
whose participation in the recognised airplane states is under one half is
``"other"``.

- longitudinal: the pair (or two real roots) participating most in alpha
  and q rather than speed and theta is the short period; the pair (or two
  real roots) participating most in speed and theta is the phugoid.
- lateral: the oscillatory mode with the largest sideslip share is the Dutch
  roll; of the real roots living in p/phi/beta/r, the fastest is the roll
  mode and the slowest (|lambda| < roll) the spiral; a pure heading
  integrator (psi) is ``other``.

Conventions: ``tau_s`` is -1/lambda for real roots (negative when
divergent) and 1/(zeta*omega_n) for oscillatory modes; ``t_half_s`` is
ln 2 / (zeta*omega_n) for stable modes, ``t_double_s`` the same for unstable
ones (the other is None). ``period_s`` is the damped period 2*pi/omega_d.
Dutch-roll extras: ``phi_beta_ratio`` and ``phi_beta_phase_deg`` from the
eigenvector (phase of phi relative to beta); ``zeta_phi`` and
``omega_phi_over_omega_d`` from the quadratic numerator of phi/delta_a,
where omega_d is the Dutch roll's UNDAMPED frequency omega_nd (the
MIL-F-8785 handling-qualities convention; seed 001 Table I's 0.739 is
omega_phi/omega_nd, see docs/theory.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg

from vsim.core.errors import VsimError

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

MODE_NAMES = ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "other")
V_REF_FPS = 206.0  # side velocity -> sideslip for |phi/beta| (C-5A V0, seed 001)

_ALIASES: dict[str, tuple[str, ...]] = {
    "speed": ("v", "vt", "u", "tas", "vtrue", "airspeed", "speed", "velocity"),
    "alpha": ("alpha", "aoa", "a"),
    "w": ("w",),
    "theta": ("theta", "pitch"),
    "q": ("q", "pitch_rate"),
    "beta": ("beta", "sideslip"),
    "v_side": ("v_side", "vy", "v"),
    "p": ("p", "roll_rate"),
    "r": ("r", "yaw_rate"),
    "phi": ("phi", "bank", "roll"),
    "psi": ("psi", "heading", "yaw"),
}
_AILERON_NAMES = ("delta_a", "da", "aileron", "aileron_cmd", "ail", "delta_a_cmd")
_SUFFIXES = ("_fps2", "_fps", "_rad_s", "_rad", "_deg_s", "_deg", "_ft", "_g", "_kt", "_cmd_rad")
_LONG_ROLES = ("speed", "alpha", "w", "theta", "q")
_LAT_ROLES = ("beta", "v_side", "p", "r", "phi", "psi")


@dataclass
class Mode:
    """One mode of a linear model.

    Attributes
    ----------
    name : str
        One of MODE_NAMES.
    eigenvalues : tuple of complex
        Both roots of a pair, or the one real root (1/s).
    omega_n_rad_s, zeta : float
        Undamped natural frequency (rad/s) and damping ratio; a real root
        lambda has omega_n = |lambda| and zeta = -sign(lambda).
    period_s : float or None
        Damped period 2*pi/omega_d (s); None for real roots.
    tau_s : float
        Time constant (s): -1/lambda for a real root (negative when
        divergent), 1/(zeta*omega_n) for a pair.
    t_half_s, t_double_s : float or None
        Time to half (stable) or double (unstable) amplitude (s).
    extra : dict
        Dutch roll: phi_beta_ratio, phi_beta_phase_deg, zeta_phi,
        omega_phi_over_omega_d (None where the model lacks the states or an
        aileron input).
    """

    name: str
    eigenvalues: tuple[complex, ...]
    omega_n_rad_s: float
    zeta: float
    period_s: float | None
    tau_s: float
    t_half_s: float | None
    t_double_s: float | None
    extra: dict[str, Any] = field(default_factory=dict)


def normalize_name(name: str) -> str:
    """Reduce a state name to its bare role word (see module docstring)."""
    n = name.strip().lower().split("/")[-1].replace("-", "_")
    changed = True
    while changed:
        changed = False
        for suf in _SUFFIXES:
            if n.endswith(suf) and len(n) > len(suf):
                n = n[: -len(suf)]
                changed = True
    known = {a for names in _ALIASES.values() for a in names}
    for prefix in ("delta_", "d"):
        if n.startswith(prefix) and n not in known and n[len(prefix) :] in known:
            n = n[len(prefix) :]
    return n


def _unit_scale(name: str, role: str, v_ref_fps: float) -> float:
    low = name.lower()
    if role in ("speed", "w", "v_side"):
        return 1.0 / v_ref_fps
    if "_deg" in low or "-deg" in low:
        return math.pi / 180.0
    return 1.0


def find_states(sys: ct.StateSpace, roles: tuple[str, ...]) -> dict[str, int]:
    """Map each role found among the system's states to its state index."""
    out: dict[str, int] = {}
    for i, name in enumerate(sys.state_labels):
        bare = normalize_name(name)
        for role in roles:
            if role not in out and bare in _ALIASES[role]:
                out[role] = i
                break
    return out


def _scaled_modes(sys: ct.StateSpace, roles: tuple[str, ...], v_ref_fps: float):
    """Eigen-decomposition plus participation factors (unit-free shares)."""
    A = np.asarray(sys.A, dtype=float)
    found = find_states(sys, roles)
    scale = np.ones(A.shape[0])
    for role, i in found.items():
        scale[i] = _unit_scale(sys.state_labels[i], role, v_ref_fps)
    evals, evecs = np.linalg.eig(A)
    try:
        left = np.linalg.inv(evecs)
    except np.linalg.LinAlgError:
        left = np.linalg.pinv(evecs)
    # Participation of state k in mode i: |v_ki w_ik|. Invariant to the units
    # of each state, so altitude in ft or a servo in percent cannot swamp it.
    part = np.abs(evecs * left.T)
    vecs = evecs * scale[:, None]
    return A, found, scale, evals, vecs, part


def _mode_numbers(eigs: tuple[complex, ...]) -> dict[str, Any]:
    if len(eigs) == 1:
        lam = float(np.real(eigs[0]))
        wn = abs(lam)
        zeta = -math.copysign(1.0, lam) if lam != 0.0 else 0.0
        tau = -1.0 / lam if lam != 0.0 else math.inf
        sigma = -lam
        period = None
    else:
        lam1, lam2 = eigs
        if abs(np.imag(lam1)) > 0.0:
            wn = float(abs(lam1))
            sigma = float(-np.real(lam1))
            zeta = sigma / wn if wn > 0 else 0.0
            wd = float(abs(np.imag(lam1)))
            period = 2.0 * math.pi / wd
            tau = 1.0 / sigma if sigma != 0.0 else math.inf
        else:  # overdamped pair: characterised by its slower root
            r1, r2 = float(np.real(lam1)), float(np.real(lam2))
            wn = math.sqrt(abs(r1 * r2))
            zeta = -(r1 + r2) / (2.0 * wn) if wn > 0 else 0.0
            slow = max(r1, r2)
            sigma = -slow
            tau = -1.0 / slow if slow != 0.0 else math.inf
            period = None
    t_half = math.log(2.0) / sigma if sigma > 0 else None
    t_double = math.log(2.0) / -sigma if sigma < 0 else None
    return dict(
        omega_n_rad_s=wn, zeta=zeta, period_s=period, tau_s=tau, t_half_s=t_half,
        t_double_s=t_double,
    )


def _make(name: str, eigs: tuple[complex, ...], extra: dict | None = None) -> Mode:
    eigs = tuple(complex(e) for e in eigs)
    return Mode(name=name, eigenvalues=eigs, extra=extra or {}, **_mode_numbers(eigs))


def _group(evals: np.ndarray, tol: float = 1e-9) -> list[list[int]]:
    """Indices of each conjugate pair (upper root first) or real root."""
    groups: list[list[int]] = []
    used: set[int] = set()
    for i, lam in enumerate(evals):
        if i in used:
            continue
        if abs(lam.imag) <= tol * max(1.0, abs(lam)):
            groups.append([i])
            used.add(i)
            continue
        if lam.imag < 0:
            continue
        j = min(
            (k for k in range(len(evals)) if k not in used and k != i),
            key=lambda k: abs(evals[k] - np.conj(lam)),
        )
        groups.append([i, j])
        used.update((i, j))
    return groups


def _shares(part: np.ndarray, found: dict[str, int]) -> tuple[dict[str, float], float]:
    total = float(np.sum(part))
    if total == 0.0:
        return {}, 0.0
    share = {role: float(part[i]) / total for role, i in found.items()}
    return share, float(sum(share.values()))


def longitudinal_modes(sys: ct.StateSpace, v_ref_fps: float = V_REF_FPS) -> list[Mode]:
    """Classify the modes of a longitudinal model (see module docstring).

    Parameters
    ----------
    sys : control.StateSpace
        Named states including pitch attitude or rate and angle of attack (or
        w); speed optional.
    v_ref_fps : float
        Reference speed (ft/s); unused by the classification (participation
        factors are unit-free), kept for a common signature.

    Returns
    -------
    list of Mode
        Short period first, then phugoid, then anything else, fastest first.
    """
    A, found, _, evals, vecs, part = _scaled_modes(sys, _LONG_ROLES, v_ref_fps)
    if not ({"alpha", "w"} & found.keys()) or not ({"theta", "q"} & found.keys()):
        raise VsimError(
            f"longitudinal_modes: states {list(sys.state_labels)} lack an angle of attack "
            "(alpha/w) and a pitch (theta/q) state; see vsim.core.modes for accepted names"
        )
    # Participation in the fast pair (alpha, q) against the slow pair (speed,
    # theta): the short period lives in the first, the phugoid in the second.
    cands = []
    others = []
    for g in _group(evals):
        share, rigid = _shares(part[:, g[0]], found)
        fast = share.get("alpha", 0.0) + share.get("w", 0.0) + share.get("q", 0.0)
        slow = share.get("speed", 0.0) + share.get("theta", 0.0)
        if rigid < 0.5 or abs(evals[g[0]]) == 0.0:
            others.append(g)
        else:
            cands.append((g, fast - slow))
    modes: list[Mode] = []
    pairs = sorted((c for c in cands if len(c[0]) == 2), key=lambda c: c[1], reverse=True)
    reals = sorted((c for c in cands if len(c[0]) == 1), key=lambda c: c[1], reverse=True)
    sp = ph = None
    if pairs and pairs[0][1] > 0.0:
        sp = pairs.pop(0)[0]
    if pairs and pairs[-1][1] < 0.0:
        ph = pairs.pop()[0]
    others.extend(c[0] for c in pairs)
    # Overdamped short period / split phugoid: two real roots of the same kind.
    if sp is None and len(reals) >= 2 and reals[1][1] > 0.0:
        sp = [reals[0][0][0], reals[1][0][0]]
        reals = reals[2:]
    if ph is None and len(reals) >= 2 and reals[-2][1] < 0.0:
        ph = [reals[-2][0][0], reals[-1][0][0]]
        reals = reals[:-2]
    others.extend(c[0] for c in reals)
    if sp is not None:
        modes.append(_make("short_period", tuple(evals[i] for i in sp)))
    if ph is not None:
        modes.append(_make("phugoid", tuple(evals[i] for i in ph)))
    modes.extend(_others(evals, others))
    return modes


def _others(evals: np.ndarray, groups: list[list[int]]) -> list[Mode]:
    groups = sorted(groups, key=lambda g: abs(evals[g[0]]), reverse=True)
    return [_make("other", tuple(evals[i] for i in g)) for g in groups]


def _aileron_input(sys: ct.StateSpace) -> int | None:
    for j, name in enumerate(sys.input_labels):
        n = name.strip().lower().split("/")[-1].replace("-", "_")
        for suf in ("_rad", "_deg", "_norm"):
            if n.endswith(suf):
                n = n[: -len(suf)]
        if n in _AILERON_NAMES:
            return j
    return None


def siso_zeros(A: np.ndarray, b: np.ndarray, c: np.ndarray, d: float = 0.0) -> np.ndarray:
    """Finite transmission zeros of (A, b, c, d) from the Rosenbrock pencil."""
    n = A.shape[0]
    M = np.block([[A, b.reshape(n, 1)], [c.reshape(1, n), np.array([[d]])]])
    N = np.zeros((n + 1, n + 1))
    N[:n, :n] = np.eye(n)
    z = scipy.linalg.eigvals(M, N)
    return z[np.isfinite(z)]


def _dutch_extras(
    sys: ct.StateSpace, found: dict[str, int], scale: np.ndarray, vec: np.ndarray, wn: float
) -> dict[str, Any]:
    extra: dict[str, Any] = {
        "phi_beta_ratio": None,
        "phi_beta_phase_deg": None,
        "zeta_phi": None,
        "omega_phi_over_omega_d": None,
    }
    ib = found.get("beta", found.get("v_side"))
    ip = found.get("phi")
    if ib is not None and ip is not None and abs(vec[ib]) > 0:
        ratio = vec[ip] / vec[ib]  # vec is already scaled to rad
        extra["phi_beta_ratio"] = float(abs(ratio))
        extra["phi_beta_phase_deg"] = float(np.degrees(np.angle(ratio)))
    ja = _aileron_input(sys)
    if ip is not None and ja is not None:
        A = np.asarray(sys.A, dtype=float)
        b = np.asarray(sys.B, dtype=float)[:, ja]
        c = np.zeros(A.shape[0])
        c[ip] = 1.0
        z = siso_zeros(A, b, c)
        cz = [x for x in z if x.imag > 1e-9]
        if cz:
            zz = min(cz, key=lambda x: abs(abs(x) - wn))
            wphi = float(abs(zz))
            extra["zeta_phi"] = float(-zz.real / wphi)
            extra["omega_phi_over_omega_d"] = wphi / wn
    return extra


def lateral_modes(sys: ct.StateSpace, v_ref_fps: float = V_REF_FPS) -> list[Mode]:
    """Classify the modes of a lateral-directional model (module docstring).

    Parameters
    ----------
    sys : control.StateSpace
        Named states including sideslip (beta or side velocity), roll rate
        and yaw rate; bank angle needed for phi/beta and the roll numerator;
        an aileron input (delta_a..., aileron...) for zeta_phi.
    v_ref_fps : float
        Reference speed (ft/s) turning a side-velocity state into sideslip
        for |phi/beta| (default the C-5A's V0, 206 ft/s).

    Returns
    -------
    list of Mode
        Dutch roll, roll, spiral (those found), then "other" fastest first.
    """
    A, found, scale, evals, vecs, part = _scaled_modes(sys, _LAT_ROLES, v_ref_fps)
    if not ({"beta", "v_side"} & found.keys()) or not {"p", "r"} <= found.keys():
        raise VsimError(
            f"lateral_modes: states {list(sys.state_labels)} lack sideslip (beta/v), "
            "roll rate (p) and yaw rate (r); see vsim.core.modes for accepted names"
        )
    pairs, reals, others = [], [], []
    for g in _group(evals):
        share, rigid = _shares(part[:, g[0]], found)
        # The heading integrator (psi alone, lambda = 0) is no airplane mode; the
        # spiral, though mostly phi and psi, has a finite root.
        if rigid < 0.5 or share.get("psi", 0.0) > 0.999 or abs(evals[g[0]]) < 1e-12:
            others.append(g)
        elif len(g) == 2:
            pairs.append((g, share.get("beta", 0.0) + share.get("v_side", 0.0)))
        else:
            reals.append(g)
    modes: list[Mode] = []
    if pairs:
        pairs.sort(key=lambda c: c[1], reverse=True)
        g = pairs[0][0]
        lam = evals[g[0]]
        extra = _dutch_extras(sys, found, scale, vecs[:, g[0]], float(abs(lam)))
        modes.append(_make("dutch_roll", (lam, evals[g[1]]), extra))
        others.extend(c[0] for c in pairs[1:])
    if reals:
        reals.sort(key=lambda g: abs(evals[g[0]]), reverse=True)
        modes.append(_make("roll", (evals[reals[0][0]],)))
        if len(reals) > 1:
            modes.append(_make("spiral", (evals[reals[-1][0]],)))
            others.extend(reals[1:-1])
    modes.extend(_others(evals, others))
    return modes


def mode_as_dict(mode: Mode) -> dict[str, Any]:
    """The JSON fields of ``vsim modes --json`` for one mode.

    Keys: name, omega_n_rad_s, zeta, period_s, tau_s, and t_half_s (stable)
    or t_double_s (unstable); Dutch roll adds phi_beta_ratio,
    phi_beta_phase_deg, zeta_phi, omega_phi_over_omega_d; eigenvalues as
    [real, imag] pairs.
    """
    out: dict[str, Any] = {
        "name": mode.name,
        "eigenvalues": [[float(e.real), float(e.imag)] for e in mode.eigenvalues],
        "omega_n_rad_s": mode.omega_n_rad_s,
        "zeta": mode.zeta,
        "period_s": mode.period_s,
        "tau_s": mode.tau_s if math.isfinite(mode.tau_s) else None,
    }
    if mode.t_double_s is not None:
        out["t_double_s"] = mode.t_double_s
    else:
        out["t_half_s"] = mode.t_half_s
    if mode.name == "dutch_roll":
        for k in ("phi_beta_ratio", "phi_beta_phase_deg", "zeta_phi", "omega_phi_over_omega_d"):
            out[k] = mode.extra.get(k)
    return out


#: Below this |lambda|, 1/s, a real root reads as neutral (a heading integrator's 1e-17).
NEUTRAL_PER_S = 1e-9


def mode_text(eigenvalues: Any) -> str:
    """A mode as a reader wants it: a pair's omega_n and zeta, a real root's time constant.

    A real root has no frequency and no damping ratio (its ``omega_n = |lambda|`` and
    ``zeta = +/-1`` of :class:`Mode` are bookkeeping): it is ``T = -1/lambda`` s with its
    time to half, or, unstable, its time to double. An overdamped pair is its two real
    roots. What ``vsim ryan92 modes`` prints for each mode.

    Parameters
    ----------
    eigenvalues : sequence of complex or of [real, imag]
        The mode's roots, 1/s (:attr:`Mode.eigenvalues`, or ``mode_as_dict``'s pairs).

    Returns
    -------
    str
        ``omega_n 4.941 rad/s, zeta 0.699, period 1.78 s, time to half 0.201 s``;
        ``T = 0.2985 s (time to half 0.207 s)``; ``unstable: time to double 1.062 s
        (lambda +0.6527 1/s)``; ``two real roots: T = 6.024 s (...); T = 15.34 s (...)``.
    """
    roots = [complex(*e) if isinstance(e, list | tuple) else complex(e) for e in eigenvalues]
    pair = next((r for r in roots if abs(r.imag) > 0.0), None)
    if pair is not None:
        wn, sigma = abs(pair), -pair.real
        text = (f"omega_n {wn:.4g} rad/s, zeta {sigma / wn:.3g}, "
                f"period {2.0 * math.pi / abs(pair.imag):.3g} s")
        return f"{text}, {_amplitude_text(sigma)}"
    parts = [_real_root_text(r.real) for r in sorted(roots, key=lambda r: -r.real)]
    return parts[0] if len(parts) == 1 else f"{len(parts)} real roots: " + "; ".join(parts)


def _amplitude_text(sigma_per_s: float) -> str:
    """Time to half (``sigma > 0``) or to double an amplitude, s; neutral at 0."""
    if abs(sigma_per_s) < NEUTRAL_PER_S:
        return "neutral"
    t = math.log(2.0) / abs(sigma_per_s)
    return f"time to half {t:.3g} s" if sigma_per_s > 0 else f"unstable: time to double {t:.4g} s"


def _real_root_text(lam_per_s: float) -> str:
    """One real root ``lambda``, 1/s: its time constant, or how fast it diverges."""
    if abs(lam_per_s) < NEUTRAL_PER_S:
        return "root at 0: neutral (no time constant)"
    if lam_per_s > 0:
        return f"{_amplitude_text(-lam_per_s)} (lambda {lam_per_s:+.4g} 1/s)"
    return f"T = {-1.0 / lam_per_s:.4g} s ({_amplitude_text(-lam_per_s)})"


def find_mode(modes: list[Mode], name: str) -> Mode:
    """The first mode called ``name``; VsimError if absent."""
    for m in modes:
        if m.name == name:
            return m
    raise VsimError(f"no {name} mode among {[m.name for m in modes]}")



def coupled_modes(sys: ct.StateSpace, long_states: tuple[str, ...],
                  lat_states: tuple[str, ...], steps: int = 50) -> list[tuple[Mode, Mode]]:
    """Each decoupled mode beside the same mode of the coupled model.

    The decoupled modes are :func:`longitudinal_modes` and :func:`lateral_modes` of the
    two diagonal blocks (the states named in ``long_states`` and ``lat_states`` that
    ``sys`` has); the coupled model is the same states with the cross blocks kept
    (e.g. the propellers' gyroscopic pitch-yaw terms of a host linearization). Each
    root is followed from the block-diagonal matrix to the full one while the cross
    blocks grow from 0 to 1 in ``steps`` steps, matched step to step by least total
    distance, so a mode keeps its name however much it moves.

    Returns
    -------
    list of (Mode, Mode)
        (decoupled, coupled) per named mode, longitudinal first; ``"other"`` modes left
        out. The coupled Mode carries no Dutch-roll extras.
    """
    import control as ct
    from scipy.optimize import linear_sum_assignment

    labels = list(sys.state_labels)
    li = [labels.index(n) for n in long_states if n in labels]
    ri = [labels.index(n) for n in lat_states if n in labels]
    keep = li + ri
    full = np.asarray(sys.A, dtype=float)[np.ix_(keep, keep)]
    nl = len(li)
    block = full.copy()
    block[:nl, nl:] = 0.0
    block[nl:, :nl] = 0.0
    B = np.asarray(sys.B)[keep]
    C = np.asarray(sys.C)[:, keep]
    names = [labels[i] for i in keep]

    def sub(rows: slice) -> ct.StateSpace:
        return ct.ss(block[rows, rows], B[rows], C[:, rows], sys.D, states=names[rows],
                     inputs=sys.input_labels, outputs=sys.output_labels)

    decoupled = [m for m in (longitudinal_modes(sub(slice(0, nl)))
                             + lateral_modes(sub(slice(nl, None)))) if m.name != "other"]
    roots = np.linalg.eigvals(block)
    track = roots.copy()
    for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
        new = np.linalg.eigvals(block + s * (full - block))
        rows, cols = linear_sum_assignment(np.abs(track[:, None] - new[None, :]))
        track = new[cols[np.argsort(rows)]]
    out = []
    for mode in decoupled:
        idx = [int(np.argmin(np.abs(roots - lam))) for lam in mode.eigenvalues]
        out.append((mode, _make(mode.name, tuple(track[i] for i in idx))))
    return out
