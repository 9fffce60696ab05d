"""Lateral-directional modal parameters from time histories.

What CAL did with its calibration records (seed 001, Section 3 and Table I),
done numerically: fly aileron and rudder manoeuvres, fit a low-order linear
model to the recorded responses, read the Dutch roll, roll and spiral modes
off the fitted model, and read the roll power straight off the full-wheel
record.

The fitted model has the four lateral states (beta, p, r, phi) driven by the
two model surface commands the response-feedback system receives (the lagged
aileron and the rudder command, rad), with a first-order lag on each input to
absorb the fast servo and sensor dynamics the four states cannot represent:

    beta' = Y . [beta p r phi] + Yu . u_lagged
    p'    = L . [beta p r phi] + Lu . u_lagged
    r'    = N . [beta p r phi] + Nu . u_lagged
    phi'  = p + c r                   (body-axis kinematics, c = tan theta0)
    u_lagged' = (u - u_lagged) / tau_u

An equation-error least-squares fit (derivatives by Savitzky-Golay
smoothing) starts an output-error fit (:func:`scipy.optimize.least_squares`
on the simulated responses of all records at once). The modes of the fitted
matrix give zeta_d, period, tau_R, spiral time to double and the Dutch roll
phi/beta ratio and phase (:func:`modal_characteristics`).

:func:`fit_damped_sinusoid` is the classic free-response reading (Prony-like
nonlinear fit of a decaying cosine on a drifting mean) used as a cross-check
of the Dutch roll on a rudder-doublet record.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from vsim.core.errors import VsimError

STATE_NAMES = ("beta_rad", "p_rad_s", "r_rad_s", "phi_rad")
#: C-5A span (seed 001 Appendix I) and reference speed (V0, seed 001 Appendix I)
C5A_SPAN_FT = 219.0
C5A_V0_FPS = 206.0


@dataclass(frozen=True)
class Record:
    """One manoeuvre: sampled responses (perturbations from trim) and inputs.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample times, s, uniform.
    x : ndarray, shape (n, 4)
        beta_rad, p_rad_s, r_rad_s, phi_rad, perturbations from t = 0.
    u : ndarray, shape (n, 2)
        Lagged model aileron and model rudder commands, rad.
    name : str
        Manoeuvre name for messages.
    """

    t_s: np.ndarray
    x: np.ndarray
    u: np.ndarray
    name: str = ""

    def resampled(self, dt_s: float) -> Record:
        """The record on a uniform grid of ``dt_s``: states sampled, inputs step means.

        The states are interpolated linearly at the grid's instants. Each input
        sample becomes the input's mean over the step it starts (the trapezoid
        integral of the record, differenced), which is what the fit's zero-order
        hold must carry over that step: the value at the step's start delays a
        smooth input by half a step (25 ms at 0.05 s), which the fitted input lags
        (at least 1 ms) cannot take back, and identified tau_R 4-6 % short on an
        exact C-5A plant; a step at a grid instant keeps its value.
        """
        t = np.arange(self.t_s[0], self.t_s[-1] + 1e-9, dt_s)
        x = np.column_stack([np.interp(t, self.t_s, self.x[:, k]) for k in range(4)])
        area = np.vstack([np.zeros((1, 2)), np.cumsum(
            0.5 * (self.u[1:] + self.u[:-1]) * np.diff(self.t_s)[:, None], axis=0)])
        at = np.column_stack([np.interp(t, self.t_s, area[:, k]) for k in range(2)])
        last = np.array([[np.interp(t[-1], self.t_s, self.u[:, k]) for k in range(2)]])
        u = np.vstack([np.diff(at, axis=0) / np.diff(t)[:, None], last])
        return Record(t, x, u, self.name)


@dataclass(frozen=True)
class FittedModel:
    """The identified four-state model with input lags.

    Attributes
    ----------
    A : ndarray (4, 4)
        State matrix in (beta, p, r, phi), 1/s.
    B : ndarray (4, 2)
        Input matrix for (aileron, rudder) model commands.
    tau_u_s : tuple of float
        Identified input lags (aileron, rudder), s.
    fit_rms : tuple of float
        Output-error rms per state (rad, rad/s), all records.
    fit_fraction : float
        1 - (residual energy / signal energy), 1 is a perfect fit.
    """

    A: np.ndarray
    B: np.ndarray
    tau_u_s: tuple[float, float]
    fit_rms: tuple[float, ...]
    fit_fraction: float


def _theta_to_matrices(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
    A = np.zeros((4, 4))
    B = np.zeros((4, 2))
    A[:3, :] = theta[:12].reshape(3, 4)
    B[:3, :] = theta[12:18].reshape(3, 2)
    A[3, 1] = 1.0
    A[3, 2] = theta[18]
    return A, B, float(theta[19]), float(theta[20])


def _simulate(A: np.ndarray, B: np.ndarray, tau_a: float, tau_r: float, rec: Record) -> np.ndarray:
    """Responses of the 4-state model with input lags to a record's inputs (ZOH).

    Each ``u[k]`` is held over step k; :meth:`Record.resampled` makes it the
    input's mean over that step.
    """
    dt = float(rec.t_s[1] - rec.t_s[0])
    n = 6
    F = np.zeros((n, n))
    G = np.zeros((n, 2))
    F[:4, :4] = A
    F[:4, 4:] = B
    for k, tau in enumerate((tau_a, tau_r)):
        tau = max(tau, 1e-3)
        F[4 + k, 4 + k] = -1.0 / tau
        G[4 + k, k] = 1.0 / tau
    M = np.zeros((n + 2, n + 2))
    M[:n, :n] = F
    M[:n, n:] = G
    E = expm(M * dt)
    return _zoh_response(E[:n, :n], E[:n, n:], rec.u)[:, :4]


def _zoh_response(Phi: np.ndarray, Gam: np.ndarray, u: np.ndarray) -> np.ndarray:
    """States of ``z[k+1] = Phi z[k] + Gam u[k]`` from rest, sampled before each step.

    Diagonalizes ``Phi`` and runs one first-order recursion per mode
    (:func:`scipy.signal.lfilter`), falling back to the plain loop when the
    eigenvectors are ill-conditioned.
    """
    from scipy.signal import lfilter  # 1.3 s to import: only where a response is fitted

    mu, V = np.linalg.eig(Phi)
    if np.linalg.cond(V) < 1e8:
        w = np.linalg.solve(V, Gam @ u.T)  # modes x samples
        xi = np.empty_like(w)
        for m in range(mu.size):
            xi[m] = lfilter([0.0, 1.0], [1.0, -mu[m]], w[m])
        return np.real(V @ xi).T
    z = np.zeros(Phi.shape[0])
    out = np.empty((u.shape[0], Phi.shape[0]))
    for k in range(u.shape[0]):
        out[k] = z
        z = Phi @ z + Gam @ u[k]
    return out


def _equation_error(records: Sequence[Record]) -> np.ndarray:
    from scipy.signal import savgol_filter  # 1.3 s to import: only where a fit is started

    rows_x, rows_d = [], []
    for rec in records:
        dt = float(rec.t_s[1] - rec.t_s[0])
        win = max(5, int(round(0.5 / dt)) | 1)
        if win >= len(rec.t_s):
            continue
        xs = savgol_filter(rec.x, win, 3, axis=0)
        xd = savgol_filter(rec.x, win, 3, deriv=1, delta=dt, axis=0)
        rows_x.append(np.hstack([xs, rec.u]))
        rows_d.append(xd)
    reg = np.vstack(rows_x)
    der = np.vstack(rows_d)
    sol, *_ = np.linalg.lstsq(reg, der[:, :3], rcond=None)
    theta = np.zeros(21)
    theta[:12] = sol[:4, :].T.reshape(-1)
    theta[12:18] = sol[4:, :].T.reshape(-1)
    # kinematics: phi' - p = c r
    r = reg[:, 2]
    theta[18] = float(np.dot(r, der[:, 3] - reg[:, 1]) / max(np.dot(r, r), 1e-12))
    theta[19] = theta[20] = 0.05
    return theta


def fit_lateral_model(records: Sequence[Record], dt_fit_s: float = 0.05) -> FittedModel:
    """Fit the four-state lateral model to one or more manoeuvre records.

    Parameters
    ----------
    records : sequence of Record
        Manoeuvres starting from trim (perturbations zero at t = 0).
    dt_fit_s : float
        Resampling step of the fit, s.

    Returns
    -------
    FittedModel
    """
    if not records:
        raise VsimError("identification needs at least one manoeuvre record")
    recs = [r.resampled(dt_fit_s) for r in records]
    scale = np.sqrt(np.mean(np.vstack([r.x for r in recs]) ** 2, axis=0)) + 1e-9
    theta0 = _equation_error(recs)

    def residual(theta: np.ndarray) -> np.ndarray:
        A, B, ta, tr = _theta_to_matrices(theta)
        res = [((_simulate(A, B, ta, tr, r) - r.x) / scale).ravel() for r in recs]
        return np.concatenate(res)

    lo = np.full(21, -np.inf)
    hi = np.full(21, np.inf)
    lo[19:] = 1e-3
    hi[19:] = 0.5
    theta0[19:] = np.clip(theta0[19:], 1e-3, 0.5)
    from scipy.optimize import least_squares  # 0.3-0.7 s to import: only when fitting

    sol = least_squares(residual, theta0, bounds=(lo, hi), x_scale="jac", max_nfev=400)
    A, B, ta, tr = _theta_to_matrices(sol.x)
    err = np.vstack([_simulate(A, B, ta, tr, r) - r.x for r in recs])
    sig = np.vstack([r.x for r in recs])
    frac = 1.0 - float(np.sum(err**2 / scale**2) / max(np.sum(sig**2 / scale**2), 1e-30))
    rms = tuple(float(v) for v in np.sqrt(np.mean(err**2, axis=0)))
    return FittedModel(A, B, (ta, tr), rms, frac)


@dataclass(frozen=True)
class LateralModes:
    """Dutch roll, roll and spiral of a lateral state matrix.

    ``spiral_t2_s`` is ln 2 / lambda_s: positive (time to double) for a
    divergent spiral, negative (minus the time to half) for a convergent one.
    ``phi_beta_phase_deg`` is the angle of phi/beta in the Dutch roll
    eigenvector of the root with positive imaginary part (seed 001 Table I
    reads 68 deg for the C-5A).
    """

    dutch_roll: complex
    roll: float
    spiral: float
    phi_beta: complex

    @property
    def omega_n_d_rad_s(self) -> float:
        return abs(self.dutch_roll)

    @property
    def zeta_d(self) -> float:
        return -self.dutch_roll.real / abs(self.dutch_roll)

    @property
    def period_d_s(self) -> float:
        return 2.0 * math.pi / abs(self.dutch_roll.imag)

    @property
    def tau_r_s(self) -> float:
        return -1.0 / self.roll

    @property
    def spiral_t2_s(self) -> float:
        return math.log(2.0) / self.spiral if self.spiral != 0.0 else math.inf

    @property
    def phi_beta_ratio(self) -> float:
        return abs(self.phi_beta)

    @property
    def phi_beta_phase_deg(self) -> float:
        return math.degrees(np.angle(self.phi_beta))

    def as_dict(self) -> dict[str, float]:
        """The JSON fields shared by targets and identified values."""
        return {
            "zeta_d": self.zeta_d,
            "omega_n_d_rad_s": self.omega_n_d_rad_s,
            "period_d_s": self.period_d_s,
            "tau_r_s": self.tau_r_s,
            "spiral_t2_s": self.spiral_t2_s,
            "phi_beta_ratio": self.phi_beta_ratio,
            "phi_beta_phase_deg": self.phi_beta_phase_deg,
        }


#: Roots at least this fast (rad/s) in a system with servo or sensor states are taken
#: for those, not for a mode (the C-5A's fastest roll mode is 1/0.4 s = 2.5 rad/s).
FAST_RAD_S = 8.0


def classify_modes(
    A: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    i_beta: int = 0,
    i_phi: int = 3,
    fast_rad_s: float | None = None,
    lateral_states: np.ndarray | None = None,
) -> LateralModes:
    """Find the Dutch roll, roll and spiral roots of any lateral system.

    The system may carry extra states (servos, sensors, longitudinal and
    heading states): a mode counts only if its residue from the inputs ``B``
    to the outputs ``C`` is significant and it is slower than ``fast_rad_s``.

    Parameters
    ----------
    A, B, C : ndarray
        State-space matrices; ``C`` rows are the lateral outputs with beta at
        row ``i_beta`` and phi at row ``i_phi``.
    fast_rad_s : float, optional
        Roots at least this fast (rad/s) are servos or sensors, not modes. Default
        :data:`FAST_RAD_S` when ``A`` has more than the four lateral states, none for
        a bare four-state model (its every root is a mode: the Navion's roll mode is
        8.4 rad/s).
    lateral_states : ndarray of bool, optional
        Which states are beta, p, r, phi. When given, a mode counts only if
        at least half of its participation (|v_ik w_ik|, left eigenvectors
        scaled so w^H v = 1) lies in those states: this keeps the heading
        and altitude integrators and the phugoid of a full host
        linearization out, however weakly they couple.

    Raises
    ------
    VsimError
        When no oscillatory mode or fewer than two real lateral modes exist.
    """
    from scipy.linalg import eig

    lam, W, V = eig(A, left=True, right=True)
    cv = C @ V
    wb = W.conj().T @ B
    norm = np.abs(np.sum(W.conj() * V, axis=0)) + 1e-300
    residue = np.linalg.norm(cv, axis=0) * np.linalg.norm(wb, axis=1) / norm
    if fast_rad_s is None:
        fast_rad_s = FAST_RAD_S if A.shape[0] > 4 else np.inf
    keep = (residue > 1e-6 * residue.max()) & (np.abs(lam) < fast_rad_s)
    if lateral_states is not None:
        part = np.abs(V * (W / np.conj(np.sum(W.conj() * V, axis=0))).conj())
        share = part[np.asarray(lateral_states, bool)].sum(axis=0) / part.sum(axis=0)
        keep &= share >= 0.5
    cplx = [k for k in np.flatnonzero(keep) if lam[k].imag > 1e-3]
    real = [k for k in np.flatnonzero(keep) if abs(lam[k].imag) <= 1e-3]
    if not cplx or len(real) < 2:
        raise VsimError(
            "no Dutch roll / roll / spiral set among the roots "
            + ", ".join(f"{z:.3g}" for z in lam[keep])
        )
    kd = max(cplx, key=lambda k: residue[k])
    real.sort(key=lambda k: abs(lam[k]))
    ks = real[0]
    kr = max(real[1:], key=lambda k: residue[k])
    phi_beta = complex(cv[i_phi, kd] / cv[i_beta, kd])
    return LateralModes(complex(lam[kd]), float(lam[kr].real), float(lam[ks].real), phi_beta)


def modal_characteristics(model: FittedModel) -> dict[str, float]:
    """Modal parameters of an identified model (see :class:`LateralModes`)."""
    return classify_modes(model.A, model.B, np.eye(4)).as_dict()


def roll_power(
    t_s: np.ndarray,
    p_rad_s: np.ndarray,
    t_input_s: float = 0.0,
    window_s: float = 6.0,
    span_ft: float = C5A_SPAN_FT,
    u_fps: float = C5A_V0_FPS,
) -> float:
    """(pb/2u)_max of a wheel-step record: first peak of p after the input.

    The seed's Figure 20 inset (lost in the OCR) defines p_max on the step
    response, which includes the Dutch roll. Here p_max is the first local
    maximum of |p| within ``window_s`` of the input, or the largest |p| in
    the window when |p| rises throughout it. The span and speed are the
    C-5A's (219 ft, 206 ft/s): the host must match the model's roll rate.
    """
    t = np.asarray(t_s, float)
    p = np.abs(np.asarray(p_rad_s, float))
    sel = (t >= t_input_s) & (t <= t_input_s + window_s)
    seg = p[sel]
    if seg.size < 3:
        raise VsimError("roll_power: record too short after the input")
    peaks = np.flatnonzero(
        (seg[1:-1] >= seg[:-2]) & (seg[1:-1] > seg[2:]) & (seg[1:-1] > 0.2 * seg.max())
    )
    p_max = seg[peaks[0] + 1] if peaks.size else seg.max()
    return float(p_max * span_ft / (2.0 * u_fps))


def value_at(t_s: np.ndarray, y: np.ndarray, t_query_s: float) -> float:
    """Linear interpolation of a record at one time."""
    return float(np.interp(t_query_s, np.asarray(t_s, float), np.asarray(y, float)))


def fit_damped_sinusoid(t_s: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Damping ratio and damped period of a free oscillation on a drifting mean.

    Fits ``y = a exp(sigma t) cos(omega t + phase) + c0 + c1 t + c2 t^2`` by
    nonlinear least squares, started from the dominant FFT frequency.

    Returns
    -------
    (zeta, period_s)
    """
    t = np.asarray(t_s, float) - float(t_s[0])
    y = np.asarray(y, float)
    if t.size < 20:
        raise VsimError("fit_damped_sinusoid: need at least 20 samples")
    dt = t[1] - t[0]
    yd = y - np.polyval(np.polyfit(t, y, 2), t)
    spec = np.abs(np.fft.rfft(yd * np.hanning(yd.size), n=8 * yd.size))
    freqs = np.fft.rfftfreq(8 * yd.size, dt)
    spec[freqs < 1.5 / t[-1]] = 0.0
    w0 = 2 * math.pi * freqs[int(np.argmax(spec))]

    def model(th: np.ndarray) -> np.ndarray:
        a, sig, w, ph, c0, c1, c2 = th
        return a * np.exp(sig * t) * np.cos(w * t + ph) + c0 + c1 * t + c2 * t**2

    from scipy.optimize import least_squares

    amp = float(np.max(np.abs(yd))) or 1.0
    best = None
    for ph0 in (0.0, math.pi / 2, math.pi, -math.pi / 2):
        th0 = np.array([amp, -0.1, w0, ph0, 0.0, 0.0, 0.0])
        sol = least_squares(lambda th: model(th) - y, th0)
        if best is None or sol.cost < best.cost:
            best = sol
    _, sig, w, *_ = best.x
    w = abs(w)
    return float(-sig / math.hypot(sig, w)), float(2 * math.pi / w)
