"""Frequency-domain validation: the host's response against the model's, in a band.

A run with a sweep input (``chirp`` or ``multisine``, vsim.sim.inputs) excites the
host and the analog computer's model together. For each followed quantity ``x``
(theta, q, phi, p, beta, r) this module estimates

- the **mismatch** ``M(jw) = host/x over model/x`` (rad/s), with the model's
  ``model/x`` as the reference: ``M = S_mh / S_mm`` (Welch cross and auto spectra,
  scipy.signal) and its coherence ``|S_mh|^2 / (S_mm S_hh)``; the model is the
  analog computer's noise-free solution, so this is the H1 estimate of the ratio
  (host + VSS response) / (model response) that MIL-STD-1797A's MUAD envelopes bound;
- the host's and the model's responses to the swept input itself (for the Bode plot);
- the **equivalent added delay**: the least-squares slope of the mismatch's phase
  over the band (``phase = phase_0 - w tau``, weighted by coherence), s;
- a **low-order equivalent system** of the mismatch, ``M(s) = K e^{-tau s} / (T s + 1)``
  (gain ``K``, lag ``T`` s, delay ``tau`` s), fitted by least squares on the gain error
  in dB and the phase error in deg weighted 0.01745 (the usual equivalent-system
  mismatch cost, public-data.md), and that cost for the fit and for ``M`` against 1
  (a lag of a few ms droops the gain by thousandths of a dB below 10 rad/s and is not
  told apart from delay: there ``tau + T`` is what the fit determines);
- the **MUAD verdict** (models/muad.toml): the mismatch's gain and phase inside the
  envelopes over the judged band, the margin left as a fraction of the envelope's
  (1: a perfect match, 0: on a bound, < 0: outside).

Spectra: a multisine is judged at its tones, on whole periods (boxcar segments of one
period, the first period left out as the transient); any other input on a log grid,
each frequency from the shortest Hann-windowed segment length (of several) that
holds :data:`MIN_CYCLES` cycles of it (CIFER's composite windows, simplified). A
frequency no segment resolves is NaN, and NaN is never judged a pass: a band the
measurement does not cover is "not judged".
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vsim.core.errors import finite_number
from vsim.core.run_meta import RunMeta

#: The followed quantities, by the axis a swept input excites (model/x against host/x).
AXES: dict[str, tuple[str, ...]] = {
    "pitch": ("theta_deg", "q_deg_s"),
    "roll": ("phi_deg", "p_deg_s", "beta_deg", "r_deg_s"),
    "yaw": ("beta_deg", "r_deg_s", "phi_deg", "p_deg_s"),
}
#: The quantities each axis's bar is judged on (the others are reported).
BAR_QUANTITIES = {"pitch": ("theta_deg", "q_deg_s"), "roll": ("phi_deg", "p_deg_s"),
                  "yaw": ("beta_deg", "r_deg_s")}
#: A scenario input channel -> (its logged signal, the axis it excites).
INPUT_CHANNELS = {
    "stick_in": ("pilot/stick_in", "pitch"),
    "stick_lb": ("pilot/stick_lb", "pitch"),
    "stick_g": ("pilot/stick_in", "pitch"),
    "computer_elevator_deg": ("pilot/computer_elevator_deg", "pitch"),
    "pitch_trim_deg": ("pilot/pitch_trim_deg", "pitch"),
    "wheel_deg": ("pilot/wheel_deg", "roll"),
    "pedal_in": ("pilot/pedal_in", "yaw"),
}
#: The host signal a followed quantity is judged against where it is not ``host/<q>``: the
#: model's q is its theta-dot, so it is compared with the host's Euler pitch rate
#: q cos(phi) - r sin(phi), as ``error/q_deg_s`` and the pitch law compare it
#: (docs/longitudinal_vss.md); a history logged before that signal falls back to body q.
HOST_SIGNALS = {"q_deg_s": "host/theta_dot_deg_s"}
SWEEP_TYPES = ("chirp", "multisine")
#: The model aileron the lateral target was replayed from (after CAL's lag), deg.
MODEL_AILERON = "vss/delta_a_model_deg"
#: Fewest cycles of a frequency a Hann segment must hold to estimate it.
MIN_CYCLES = 3.0
#: Shortest Hann segment, s: a delay tau between reference and output biases a segment's
#: H1 gain by about 1 - tau/T (Bendat and Piersol); 10 s keeps 40 ms to 0.035 dB.
MIN_SEGMENT_S = 10.0
#: Points of the log grid a non-periodic sweep is estimated on.
GRID_POINTS = 40
#: Weight of the phase error (deg) against the gain error (dB) in the mismatch cost.
PHASE_WEIGHT = 0.01745


@dataclass(frozen=True)
class Response:
    """A frequency response estimate on a grid.

    Parameters
    ----------
    w_rad_s : ndarray
        Frequencies, rad/s, ascending.
    h : ndarray of complex
        Output over input at each frequency (NaN where not resolved).
    coherence : ndarray
        Ordinary coherence, 0..1 (NaN where not resolved).
    """

    w_rad_s: np.ndarray
    h: np.ndarray
    coherence: np.ndarray

    @property
    def gain_db(self) -> np.ndarray:
        """20 log10 |h|, dB."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 20.0 * np.log10(np.abs(self.h))

    @property
    def phase_deg(self) -> np.ndarray:
        """The phase of ``h``, deg, unwrapped along the grid, its first point in +/-180."""
        return unwrapped_phase_deg(self.h)


def unwrapped_phase_deg(h: np.ndarray) -> np.ndarray:
    """The phase of ``h`` (deg) unwrapped over its finite points, the first in (-180, 180]."""
    out = np.full(h.shape, np.nan)
    ok = np.isfinite(h)
    if ok.any():
        out[ok] = np.degrees(np.unwrap(np.angle(h[ok])))
    return out


def _spectra(x: np.ndarray, y: np.ndarray, fs_hz: float, nperseg: int, window: str,
             noverlap: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Welch spectra of one segmenting: (w rad/s, S_xx, S_yy, S_xy)."""
    from scipy import signal

    kw = {"fs": fs_hz, "window": window, "nperseg": nperseg, "noverlap": noverlap,
          "detrend": "constant" if window == "boxcar" else "linear"}
    f, sxx = signal.welch(x, **kw)
    _, syy = signal.welch(y, **kw)
    _, sxy = signal.csd(x, y, **kw)
    return 2.0 * math.pi * f, sxx, syy, sxy


def _at(w: np.ndarray, w_grid: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` (complex or real) linearly interpolated at ``w_grid``."""
    if np.iscomplexobj(values):
        return np.interp(w_grid, w, values.real) + 1j * np.interp(w_grid, w, values.imag)
    return np.interp(w_grid, w, values)


def estimate_response(x: np.ndarray, y: np.ndarray, dt_s: float, w_rad_s: np.ndarray,
                      period_s: float | None = None) -> Response:
    """The frequency response ``y / x`` with coherence, ``S_xy / S_xx`` (H1).

    Parameters
    ----------
    x, y : ndarray
        The reference (input) and the output, sampled every ``dt_s`` s.
    dt_s : float
        Sample interval, s.
    w_rad_s : ndarray
        Frequencies to estimate at, rad/s.
    period_s : float, optional
        A periodic input's period, s: segments of one whole period, boxcar, no
        overlap, the first period left out (its transient); ``w_rad_s`` should be the
        input's tones. Without it, Hann segments (50 % overlap) of several lengths
        (half the record, a quarter, ...): each frequency from the shortest (the most
        averaged) that holds :data:`MIN_CYCLES` of its cycles.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    fs = 1.0 / dt_s
    w_grid = np.asarray(w_rad_s, float)
    if period_s is not None:
        n_per = int(round(period_s / dt_s))
        x, y = x[n_per:], y[n_per:]
        if x.size < 2 * n_per:
            return _unresolved(w_grid)
        plans = [(n_per, "boxcar", 0)]
    else:
        shortest = max(256, int(MIN_SEGMENT_S / dt_s))
        plans = [(n, "hann", n // 2) for n in _segment_lengths(x.size, shortest)]
    best = _unresolved(w_grid)
    h, coh = best.h.copy(), best.coherence.copy()
    for nperseg, window, noverlap in plans:
        w, sxx, syy, sxy = _spectra(x, y, fs, nperseg, window, noverlap)
        seg_s = nperseg * dt_s
        resolved = w_grid * seg_s / (2.0 * math.pi) >= (1.0 - 1e-6 if period_s else MIN_CYCLES)
        resolved &= w_grid <= w[-1]
        sxx_g, syy_g, sxy_g = _at(w, w_grid, sxx), _at(w, w_grid, syy), _at(w, w_grid, sxy)
        with np.errstate(divide="ignore", invalid="ignore"):
            h_try = sxy_g / sxx_g
            coh_try = np.abs(sxy_g) ** 2 / (sxx_g * syy_g)
        better = resolved & np.isfinite(h_try)  # longest first: the shortest resolving wins
        h[better], coh[better] = h_try[better], coh_try[better]
    return Response(w_grid, h, np.clip(coh, 0.0, 1.0))


def _unresolved(w_grid: np.ndarray) -> Response:
    nan = np.full(w_grid.shape, np.nan)
    return Response(w_grid, nan.astype(complex), nan)


def _segment_lengths(n: int, shortest: int) -> list[int]:
    """Hann segment lengths: half the record, a quarter, ... down to ``shortest`` samples."""
    out, m = [], n // 2
    while m >= shortest:
        out.append(m)
        m //= 2
    return out or [n]


def phase_slope_delay_s(w_rad_s: np.ndarray, phase_deg: np.ndarray,
                        weight: np.ndarray | None = None) -> float:
    """The equivalent added delay: ``-d phase / d w`` fitted over the points given, s.

    The weighted least-squares line ``phase = phase_0 - w tau`` (phase in rad); NaN
    points are left out, and fewer than two finite points give NaN.
    """
    w = np.asarray(w_rad_s, float)
    ph = np.radians(np.asarray(phase_deg, float))
    wt = np.ones_like(w) if weight is None else np.asarray(weight, float)
    ok = np.isfinite(w) & np.isfinite(ph) & np.isfinite(wt) & (wt > 0)
    if ok.sum() < 2:
        return math.nan
    slope, _ = np.polyfit(w[ok], ph[ok], 1, w=np.sqrt(wt[ok]))
    return float(-slope)


@dataclass(frozen=True)
class LagDelayFit:
    """The mismatch as ``K e^{-tau s} / (T s + 1)``.

    Parameters
    ----------
    gain_db : float
        ``20 log10 K``, dB.
    lag_s : float
        ``T``, s (>= 0).
    delay_s : float
        ``tau``, s.
    cost : float
        Mismatch cost of the fit, ``(20/n) sum (dB^2 + 0.01745 deg^2)``.
    """

    gain_db: float
    lag_s: float
    delay_s: float
    cost: float

    def response(self, w_rad_s: np.ndarray) -> np.ndarray:
        """The fitted system at ``w_rad_s`` (complex)."""
        s = 1j * np.asarray(w_rad_s, float)
        return 10.0 ** (self.gain_db / 20.0) * np.exp(-self.delay_s * s) / (self.lag_s * s + 1)


def mismatch_cost(gain_err_db: np.ndarray, phase_err_deg: np.ndarray) -> float:
    """The equivalent-system mismatch ``(20/n) sum (dB^2 + 0.01745 deg^2)`` (public-data.md)."""
    g, p = np.asarray(gain_err_db, float), np.asarray(phase_err_deg, float)
    ok = np.isfinite(g) & np.isfinite(p)
    if not ok.any():
        return math.nan
    return float(20.0 / ok.sum() * np.sum(g[ok] ** 2 + PHASE_WEIGHT * p[ok] ** 2))


def fit_lag_delay(resp: Response, keep: np.ndarray | None = None) -> LagDelayFit:
    """Fit ``K e^{-tau s} / (T s + 1)`` to a mismatch on its finite points (``keep``)."""
    from scipy.optimize import least_squares

    ok = np.isfinite(resp.h) & (np.ones(resp.h.shape, bool) if keep is None else keep)
    if ok.sum() < 3:
        return LagDelayFit(math.nan, math.nan, math.nan, math.nan)
    w, g_db, ph_deg = resp.w_rad_s[ok], resp.gain_db[ok], resp.phase_deg[ok]
    root_w = math.sqrt(PHASE_WEIGHT)

    def residual(p: np.ndarray) -> np.ndarray:
        k_db, lag, tau = p
        model_db = k_db - 10.0 * np.log10(1.0 + (w * lag) ** 2)
        model_deg = -np.degrees(w * tau + np.arctan(w * lag))
        return np.concatenate((g_db - model_db, root_w * (ph_deg - model_deg)))

    tau0 = phase_slope_delay_s(w, ph_deg)
    start = [float(np.median(g_db)), 0.0, tau0 if math.isfinite(tau0) else 0.0]
    # below 1/T a lag's phase is nearly a delay's: only its small gain droop tells them
    # apart, so the fit runs to tight tolerances on scaled parameters
    sol = least_squares(residual, start, bounds=([-60.0, 0.0, -1.0], [60.0, 10.0, 1.0]),
                        x_scale=[1.0, 0.01, 0.01], xtol=1e-12, ftol=1e-12, gtol=1e-12)
    k_db, lag, tau = (float(v) for v in sol.x)
    r = residual(sol.x)
    n = w.size
    cost = mismatch_cost(r[:n], r[n:] / root_w)
    return LagDelayFit(k_db, lag, tau, cost)


@dataclass(frozen=True)
class MuadEnvelope:
    """MIL-STD-1797A's MUAD bounds (models/muad.toml) and the bars judged on them."""

    bounds: Mapping[str, tuple[np.ndarray, np.ndarray, float]]
    band_rad_s: tuple[float, float]
    margin_min: float
    coherence_min: float
    band_cover_tolerance: float

    def at(self, w_rad_s: np.ndarray) -> dict[str, np.ndarray]:
        """The four bounds at ``w_rad_s``: gain_upper/lower_db, phase_upper/lower_deg."""
        s = 1j * np.asarray(w_rad_s, float)
        out = {}
        for name, (num, den, delay_s) in self.bounds.items():
            g = np.polyval(num, s) / np.polyval(den, s) * np.exp(-delay_s * s)
            key = f"{name}_db" if name.startswith("gain") else f"{name}_deg"
            out[key] = (20.0 * np.log10(np.abs(g)) if name.startswith("gain")
                        else np.degrees(np.unwrap(np.angle(g))))
        return out


def load_muad(path: Any = None) -> MuadEnvelope:
    """The MUAD envelopes and bars from ``models/muad.toml`` (or ``path``)."""
    from vsim.core.paths import models_dir, read_toml

    file = models_dir() / "muad.toml" if path is None else path
    data = read_toml(file, "MUAD envelope file")
    bounds = {name: (np.asarray(data[name]["num"], float), np.asarray(data[name]["den"], float),
                     float(data[name].get("delay_s", 0.0)))
              for name in ("gain_upper", "gain_lower", "phase_upper", "phase_lower")}
    j = data["judge"]
    lo, hi = (float(v) for v in j["band_rad_s"])
    return MuadEnvelope(bounds, (lo, hi), float(j["margin_min"]), float(j["coherence_min"]),
                        float(j["band_cover_tolerance"]))


def envelope_margin(value: np.ndarray, upper: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """The envelope's margin left at each point: 1 - value/upper above 0, 1 - value/lower below.

    1 is a perfect match (0 dB, 0 deg), 0 on the bound, negative outside; NaN stays NaN.
    """
    v = np.asarray(value, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(v >= 0.0, 1.0 - v / upper, 1.0 - v / lower)


def judge_muad(resp: Response, env: MuadEnvelope) -> dict[str, Any]:
    """The mismatch judged against the MUAD envelopes over the band (models/muad.toml).

    Returns the window judged (rad/s: the grid's points inside the band), the least
    margin left in gain and in phase (fractions of the envelope), the least coherence,
    whether the grid covers the band, and ``verdict``: True only when the band is
    covered, every point in it is finite with coherence >= the bar, and the least
    margin is at least ``env.margin_min``; None when the band is not covered or not
    measured; False otherwise. ``why`` says which.
    """
    lo, hi = env.band_rad_s
    tol = env.band_cover_tolerance
    inside = (resp.w_rad_s >= lo * (1 - tol)) & (resp.w_rad_s <= hi * (1 + tol))
    w = resp.w_rad_s[inside]
    g, ph, coh = resp.gain_db[inside], resp.phase_deg[inside], resp.coherence[inside]
    finite = np.isfinite(g) & np.isfinite(ph) & np.isfinite(coh)
    out: dict[str, Any] = {"band_rad_s": [lo, hi], "points": int(w.size),
                           "window_rad_s": ([float(w[finite].min()), float(w[finite].max())]
                                            if finite.any() else None)}
    covered = bool(finite.any()) and finite.all() and w[finite].min() <= lo * (1 + tol) \
        and w[finite].max() >= hi * (1 - tol)
    b = env.at(w)
    gm = envelope_margin(g, b["gain_upper_db"], b["gain_lower_db"])
    pm = envelope_margin(ph, b["phase_upper_deg"], b["phase_lower_deg"])
    out["gain_margin_min"] = float(np.min(gm[finite])) if finite.any() else math.nan
    out["phase_margin_min"] = float(np.min(pm[finite])) if finite.any() else math.nan
    out["coherence_min"] = float(np.min(coh[finite])) if finite.any() else math.nan
    out["covered"] = bool(covered)
    margin = min(out["gain_margin_min"], out["phase_margin_min"])
    out["margin_min"] = margin
    out["inside"] = bool(covered and margin >= 0.0)
    if not covered:
        out["verdict"], out["why"] = None, (
            f"not judged: the measurement covers {_window(out['window_rad_s'])}, not "
            f"{lo:g}-{hi:g} rad/s with finite values at every point")
    elif out["coherence_min"] < env.coherence_min:
        out["verdict"], out["why"] = False, (
            f"coherence {out['coherence_min']:.3f} < {env.coherence_min:g} in the band")
    elif margin < env.margin_min:
        out["verdict"], out["why"] = False, (
            f"{'inside' if margin >= 0 else 'OUTSIDE'} MUAD with {margin:.0%} of the "
            f"envelope's margin left (bar {env.margin_min:.0%})")
    else:
        out["verdict"], out["why"] = True, (
            f"inside MUAD with {margin:.0%} of the envelope's margin left "
            f"(bar {env.margin_min:.0%}), coherence >= {env.coherence_min:g}")
    return out


def _window(window: Sequence[float] | None) -> str:
    return "nothing" if window is None else f"{window[0]:.3g}-{window[1]:.3g} rad/s"


def sweep_of(meta: RunMeta) -> tuple[str, Any] | None:
    """The run's swept input channel and its signal (vsim.sim.inputs), or None.

    The first channel of ``meta.inputs`` (the scenario's specs) whose table, or a
    table in its list or ``sum``, is a ``chirp`` or ``multisine``.
    """
    from vsim.sim.inputs import signal_from_spec

    def find(spec: Any) -> Any:
        if isinstance(spec, list):
            return next((f for f in map(find, spec) if f is not None), None)
        if isinstance(spec, Mapping):
            if spec.get("type") in SWEEP_TYPES:
                return spec
            if spec.get("type") == "sum":
                return find(spec.get("terms"))
        return None

    for channel, spec in dict(meta.inputs or {}).items():
        found = find(spec)
        if found is not None and channel in INPUT_CHANNELS:
            return channel, signal_from_spec(found, f"run meta: inputs.{channel}")
    return None


def _record(sweep: Any, dt_s: float) -> tuple[float, float, float | None]:
    """The time window (s) a sweep is analysed over, and a multisine's period (s)."""
    from vsim.sim.inputs import Multisine

    inner = getattr(sweep, "inner", sweep)  # a delayed table (delay_s)
    start = sweep.end_s() - inner.duration_s
    if isinstance(inner, Multisine):
        period = round(inner.base_period_s() / dt_s) * dt_s
        whole = math.floor((inner.duration_s - inner.fade_s) / period + 1e-9)
        return start, start + whole * period, period
    return start, sweep.end_s(), None


def _grid(sweep: Any, band_rad_s: tuple[float, float]) -> np.ndarray:
    """A multisine's tones, or a log grid over the band and the chirp's sweep."""
    inner = getattr(sweep, "inner", sweep)
    if hasattr(inner, "tones_rad_s"):
        return inner.tones_rad_s
    lo = min(band_rad_s[0], inner.w0_rad_s, inner.w1_rad_s)
    hi = max(band_rad_s[1], inner.w0_rad_s, inner.w1_rad_s)
    return np.geomspace(lo, hi, GRID_POINTS)


def analyse_quantity(u: np.ndarray, model: np.ndarray, host: np.ndarray, dt_s: float,
                     w_rad_s: np.ndarray, period_s: float | None,
                     env: MuadEnvelope) -> dict[str, Any]:
    """One followed quantity: the mismatch host/model, the two Bodes, delay, fit, MUAD."""
    mis = estimate_response(model, host, dt_s, w_rad_s, period_s)
    h_model = estimate_response(u, model, dt_s, w_rad_s, period_s)
    h_host = estimate_response(u, host, dt_s, w_rad_s, period_s)
    return _judged(mis, h_model, h_host, env)


def analyse_quantity_exact_model(u: np.ndarray, model_input: np.ndarray, host: np.ndarray,
                                 dt_s: float, w_rad_s: np.ndarray, period_s: float | None,
                                 g_model: np.ndarray, env: MuadEnvelope) -> dict[str, Any]:
    """One quantity against a linear model's exact response to its own logged input.

    For a model whose time history cannot be the reference (the lateral target replayed
    after the run: an unstable spiral, +0.031 1/s for config T, makes it drift from the
    slow part of any wheel): ``model = G(z) model_input`` with ``G`` known, so the model's
    response is ``G`` times the measured ``model_input/u`` and the mismatch is
    ``(host/model_input) / G`` (H1 on ``model_input``, a noise-free function of the swept
    input), its coherence that of ``host`` with ``model_input``.

    Parameters
    ----------
    u, model_input, host : ndarray
        The swept input, the model's own input (the model aileron after CAL's lag, deg)
        and the host's quantity, one sample a host step.
    g_model : ndarray of complex
        The model's discrete frequency response from ``model_input`` to the quantity at
        ``w_rad_s`` (:func:`lateral_model_response`).
    """
    h_in = estimate_response(u, model_input, dt_s, w_rad_s, period_s)
    h_dh = estimate_response(model_input, host, dt_s, w_rad_s, period_s)
    mis = Response(w_rad_s, h_dh.h / g_model, h_dh.coherence)
    h_model = Response(w_rad_s, h_in.h * g_model, h_in.coherence)
    h_host = estimate_response(u, host, dt_s, w_rad_s, period_s)
    return _judged(mis, h_model, h_host, env)


def lateral_model_response(meta: RunMeta, w_rad_s: np.ndarray, dt_s: float
                           ) -> dict[str, np.ndarray] | None:
    """The lateral target's response to its aileron at ``w_rad_s``, per quantity (deg/deg).

    The target the run's response feedback followed (``meta.lat``), stepped as
    :func:`vsim.targets.lateral_reference.model_response` steps it: zero-order hold at
    the host step ``dt_s``, row ``k`` the state before step ``k``'s aileron, so
    ``G(z) = C (z I - Phi)^-1 Gamma`` at ``z = e^{j w dt}``. None for a run with no
    lateral model (another law, or rows not one a host step).
    """
    from vsim.core.stepper import zoh_matrices
    from vsim.targets.lateral_reference import LATERAL_SIGNALS
    from vsim.vss.gain_design import target_model

    if meta.lat_law != "feedback" or not meta.lat or int(meta.frame_steps or 1) != 1:
        return None
    tm = target_model(str(meta.lat), target=meta.lat_model or None)
    phi, gam = zoh_matrices(np.asarray(tm.A, float), np.asarray(tm.B, float), dt_s)
    C = np.asarray(tm.C, float)
    eye = np.eye(phi.shape[0])
    g = np.array([C @ np.linalg.solve(np.exp(1j * w * dt_s) * eye - phi, gam[:, 0])
                  for w in np.asarray(w_rad_s, float)])
    return {q: g[:, i] for i, q in enumerate(LATERAL_SIGNALS)}


def _judged(mis: Response, h_model: Response, h_host: Response,
            env: MuadEnvelope) -> dict[str, Any]:
    """The JSON-ready result of one quantity from its three estimates."""
    w_rad_s = mis.w_rad_s
    lo, hi = env.band_rad_s
    band = (w_rad_s >= lo * (1 - env.band_cover_tolerance)) & (
        w_rad_s <= hi * (1 + env.band_cover_tolerance))
    good = band & np.isfinite(mis.coherence) & (mis.coherence >= env.coherence_min)
    delay = phase_slope_delay_s(w_rad_s[good], mis.phase_deg[good], mis.coherence[good])
    fit = fit_lag_delay(mis, keep=good)
    g_band, p_band = mis.gain_db[band], mis.phase_deg[band]
    finite = np.isfinite(g_band) & np.isfinite(p_band)
    return {
        "w_rad_s": w_rad_s.tolist(),
        "mismatch_gain_db": mis.gain_db.tolist(), "mismatch_phase_deg": mis.phase_deg.tolist(),
        "coherence": mis.coherence.tolist(),
        "model_gain_db": h_model.gain_db.tolist(), "model_phase_deg": h_model.phase_deg.tolist(),
        "host_gain_db": h_host.gain_db.tolist(), "host_phase_deg": h_host.phase_deg.tolist(),
        "input_coherence_host": h_host.coherence.tolist(),
        "coherence_mean": float(np.nanmean(mis.coherence[band])) if finite.any() else math.nan,
        "added_delay_ms": 1e3 * delay,
        "gain_mismatch_max_db": _max_abs(g_band[finite]),
        "phase_mismatch_max_deg": _max_abs(p_band[finite]),
        "mismatch_cost": mismatch_cost(g_band, p_band),
        "loes": {"form": "K exp(-tau s) / (T s + 1)", "gain_db": fit.gain_db,
                 "lag_ms": 1e3 * fit.lag_s, "delay_ms": 1e3 * fit.delay_s, "cost": fit.cost},
        "muad": judge_muad(mis, env),
    }


def _max_abs(v: np.ndarray) -> float:
    """The value of largest magnitude, with its sign (NaN if none)."""
    return float(v[np.argmax(np.abs(v))]) if v.size else math.nan


def analyse_history(th: Any, env: MuadEnvelope | None = None) -> dict[str, Any]:
    """A run's frequency-domain validation (``vsim freq``), JSON-ready.

    Raises
    ------
    VsimError
        The run had no chirp or multisine input.
    """
    from vsim.core.errors import VsimError

    env = load_muad() if env is None else env
    found = sweep_of(th.meta)
    if found is None:
        raise VsimError("the run had no chirp or multisine input (docs/scenarios.md, "
                        "Signals): nothing to analyse in frequency")
    channel, sweep = found
    u_name, axis = INPUT_CHANNELS[channel]
    dt_s = float(np.median(np.diff(th.t_s)))
    t0, t1, period = _record(sweep, dt_s)
    keep = (th.t_s >= t0 - 0.5 * dt_s) & (th.t_s < t1 - 0.5 * dt_s)
    w = _grid(sweep, env.band_rad_s)
    out: dict[str, Any] = {"channel": channel, "input_signal": u_name, "axis": axis,
                           "record_s": [t0, t1], "period_s": period, "dt_s": dt_s,
                           "bar_quantities": list(BAR_QUANTITIES[axis]),
                           "problems": _problems(th, t0, t1), "quantities": {}}
    no_rudder = "vss/delta_r_model_deg" not in th or np.ptp(th["vss/delta_r_model_deg"]) == 0
    # an explicit follower flew the model in the loop: the host followed that history
    # (its spiral's drift too), which is the reference; a replay is not what it followed
    in_loop = bool(getattr(th.meta, "lateral_flown_in_loop", False))
    exact = (lateral_model_response(th.meta, w, dt_s)
             if axis == "roll" and MODEL_AILERON in th and no_rudder and not in_loop
             else None)
    out["model_reference"] = (
        "the lateral target's exact response to the logged model aileron (its replayed "
        "time history drifts in the unstable spiral)" if exact is not None
        else "the model's logged time history" + (
            " (flown in the loop by the explicit lateral follower)" if in_loop else ""))
    for q in AXES[axis]:
        m_name, h_name = f"model/{q}", HOST_SIGNALS.get(q, f"host/{q}")
        if h_name not in th:
            h_name = f"host/{q}"
        if m_name not in th or h_name not in th or u_name not in th:
            continue
        if exact is not None:
            res = analyse_quantity_exact_model(th[u_name][keep], th[MODEL_AILERON][keep],
                                               th[h_name][keep], dt_s, w, period, exact[q], env)
        else:
            res = analyse_quantity(th[u_name][keep], th[m_name][keep], th[h_name][keep], dt_s,
                                   w, period, env)
        if out["problems"]:
            res["muad"]["verdict"] = None
            res["muad"]["why"] = "not judged: " + "; ".join(out["problems"])
        res["host_signal"] = h_name
        out["quantities"][q] = res
    bars = [out["quantities"].get(q, {}).get("muad", {}).get("verdict")
            for q in BAR_QUANTITIES[axis]]
    out["verdict"] = (None if any(b is None for b in bars)
                      else all(bars))
    return out


def _problems(th: Any, t0: float, t1: float) -> list[str]:
    """What makes a record unfit to judge: short, incomplete, disengaged inside it."""
    found = []
    if th.t_s[-1] < t1 - 1e-6 or not th.complete:
        found.append(f"the run ends at {th.t_s[-1]:.1f} s, before the sweep's record "
                     f"{t0:.1f}-{t1:.1f} s is whole")
    if "vss/engaged" in th:
        eng = th["vss/engaged"][(th.t_s >= t0) & (th.t_s <= t1)]
        if eng.size and np.any(eng < 0.5):
            found.append("the VSS was disengaged during the sweep")
    return found


def muad_rows(result: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The MUAD bars of :func:`analyse_history`'s result as verdict rows, one per bar quantity.

    What lets a sweep run's headline and summary count its frequency-domain bars with
    the time-domain ones (:func:`vsim.analysis.metrics.frequency_row`): a record cut
    short is "not judged" there too, never hidden behind "every bar met". A bar
    quantity the history lacks is a row not judged.
    """
    from vsim.analysis.metrics import frequency_row

    rows = []
    for name in result.get("bar_quantities", ()):
        q = result.get("quantities", {}).get(name)
        if q is None:
            rows.append(frequency_row(name, None, None, "not in the history"))
            continue
        m = q["muad"]
        margin = m.get("margin_min")
        rows.append(frequency_row(name, finite_number(margin), m["verdict"],
                                  str(m.get("why") or "")))
    return rows

