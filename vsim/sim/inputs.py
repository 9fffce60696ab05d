"""Test-input signals: small composable functions of time.

A :class:`Signal` maps a time in seconds to a value in whatever unit the
caller feeds it to (inches of stick, degrees of computer elevator, throttle
fraction). Signals compose: ``a + b``, ``a - b``, ``a * b``, ``2.0 * a``,
``-a`` and ``a.shifted(t_s)`` (delay by ``t_s`` seconds) are signals again,
so a scenario builds its inputs from a handful of primitives.

Primitives
----------
Constant, Step, Pulse, Doublet, Ramp, SumOfSines (seeded random phases),
Chirp and Multisine (frequency sweeps, for vsim.analysis.freq) and Zero.
:func:`signal_from_spec` builds one from a scenario-file table.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vsim.core.errors import ConfigError, table_number


class Signal:
    """A function of time, s -> value. Subclasses implement :meth:`value`."""

    def value(self, t_s: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def __call__(self, t_s: float) -> float:
        return float(self.value(float(t_s)))

    def sample(self, t_s: np.ndarray) -> np.ndarray:
        """The signal at every time of ``t_s`` (s)."""
        return np.array([self(t) for t in np.asarray(t_s, dtype=float)])

    def end_s(self) -> float:
        """Time after which the signal is constant (s); ``inf`` if never."""
        return math.inf

    def shifted(self, delay_s: float) -> Signal:
        """This signal delayed by ``delay_s`` seconds."""
        return _Shifted(self, float(delay_s))

    def __add__(self, other: Signal | float) -> Signal:
        return _Combined(self, _as_signal(other), lambda a, b: a + b)

    __radd__ = __add__

    def __sub__(self, other: Signal | float) -> Signal:
        return _Combined(self, _as_signal(other), lambda a, b: a - b)

    def __rsub__(self, other: Signal | float) -> Signal:
        return _Combined(_as_signal(other), self, lambda a, b: a - b)

    def __mul__(self, other: Signal | float) -> Signal:
        return _Combined(self, _as_signal(other), lambda a, b: a * b)

    __rmul__ = __mul__

    def __neg__(self) -> Signal:
        return -1.0 * self


def _as_signal(x: Signal | float) -> Signal:
    return x if isinstance(x, Signal) else Constant(float(x))


@dataclass(frozen=True)
class _Shifted(Signal):
    inner: Signal
    delay_s: float

    def value(self, t_s: float) -> float:
        return self.inner(t_s - self.delay_s)

    def end_s(self) -> float:
        return self.inner.end_s() + self.delay_s


@dataclass(frozen=True)
class _Combined(Signal):
    a: Signal
    b: Signal
    op: Callable[[float, float], float]

    def value(self, t_s: float) -> float:
        return self.op(self.a(t_s), self.b(t_s))

    def end_s(self) -> float:
        return max(self.a.end_s(), self.b.end_s())


@dataclass(frozen=True)
class _Sum(Signal):
    """The sum of ``terms``, added in order from 0.0 (a list of signals in a scenario).

    A loop, not a chain of ``a + b``: a chain of n terms evaluates n frames deep, and a
    list of a few hundred would exhaust Python's stack at the run's first step.
    """

    terms: tuple[Signal, ...]

    def value(self, t_s: float) -> float:
        total = 0.0
        for term in self.terms:
            total = total + term(t_s)
        return total

    def end_s(self) -> float:
        return max([0.0, *(term.end_s() for term in self.terms)])


@dataclass(frozen=True)
class Constant(Signal):
    """A constant ``level``."""

    level: float = 0.0

    def value(self, t_s: float) -> float:
        return self.level

    def end_s(self) -> float:
        return 0.0


def Zero() -> Signal:  # noqa: N802 - reads like the other primitives
    """The zero signal."""
    return Constant(0.0)


@dataclass(frozen=True)
class Step(Signal):
    """0 before ``t_s``, ``amplitude`` from ``t_s`` on."""

    amplitude: float
    t_s: float = 0.0

    def value(self, t_s: float) -> float:
        return self.amplitude if t_s >= self.t_s else 0.0

    def end_s(self) -> float:
        return self.t_s


@dataclass(frozen=True)
class Pulse(Signal):
    """``amplitude`` for ``t_s <= t < t_s + width_s``, else 0."""

    amplitude: float
    t_s: float = 0.0
    width_s: float = 1.0

    def value(self, t_s: float) -> float:
        return self.amplitude if self.t_s <= t_s < self.t_s + self.width_s else 0.0

    def end_s(self) -> float:
        return self.t_s + self.width_s


@dataclass(frozen=True)
class Doublet(Signal):
    """``+amplitude`` for ``width_s``, then ``-amplitude`` for ``width_s``, from ``t_s``.

    A pilot never makes a square doublet: ``rise_s`` > 0 replaces each
    corner by a linear ramp of that duration (the total area stays zero).
    """

    amplitude: float
    t_s: float = 0.0
    width_s: float = 1.0
    rise_s: float = 0.0

    def value(self, t_s: float) -> float:
        t = t_s - self.t_s
        w, r, a = self.width_s, self.rise_s, self.amplitude
        if t < 0.0 or t >= 2.0 * w + r:
            return 0.0
        if r <= 0.0:
            return a if t < w else -a
        # corners at 0, w, 2w (ramped over r): up, down through zero, back to zero
        if t < r:
            return a * t / r
        if t < w:
            return a
        if t < w + r:
            return a * (1.0 - 2.0 * (t - w) / r)
        if t < 2.0 * w:
            return -a
        return -a * (1.0 - (t - 2.0 * w) / r)

    def end_s(self) -> float:
        return self.t_s + 2.0 * self.width_s + self.rise_s


@dataclass(frozen=True)
class Ramp(Signal):
    """0 before ``t_s``, rising at ``rate`` per second, held once it reaches ``limit``."""

    rate: float
    t_s: float = 0.0
    limit: float = math.inf

    def value(self, t_s: float) -> float:
        if t_s < self.t_s:
            return 0.0
        v = self.rate * (t_s - self.t_s)
        return math.copysign(min(abs(v), abs(self.limit)), v) if v else 0.0

    def end_s(self) -> float:
        if math.isinf(self.limit) or self.rate == 0.0:
            return math.inf if self.rate else self.t_s
        return self.t_s + abs(self.limit / self.rate)


@dataclass(frozen=True)
class SumOfSines(Signal):
    """Seeded sum of sines: "general pilot inputs" in a stated band.

    ``n`` components log-spaced from ``f_min_hz`` to ``f_max_hz``, amplitudes
    falling as 1/f (a pilot makes small fast inputs and large slow ones),
    scaled so the peak of the sum over its duration is about ``amplitude``;
    phases drawn from ``numpy.random.default_rng(seed)``. On from ``t_s`` for
    ``duration_s`` seconds, faded in and out over ``fade_s`` so there is no
    step at either end.
    """

    amplitude: float
    f_min_hz: float = 0.05
    f_max_hz: float = 0.5
    n: int = 6
    seed: int = 0
    t_s: float = 0.0
    duration_s: float = 20.0
    fade_s: float = 1.0
    _freqs_hz: np.ndarray = field(init=False, repr=False, compare=False)
    _amps: np.ndarray = field(init=False, repr=False, compare=False)
    _phases: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not 0.0 < self.f_min_hz <= self.f_max_hz:
            raise ConfigError(
                f"SumOfSines: need 0 < f_min_hz <= f_max_hz, got {self.f_min_hz}, {self.f_max_hz}"
            )
        if self.n < 1:
            raise ConfigError(f"SumOfSines: n must be >= 1, got {self.n}")
        rng = np.random.default_rng(self.seed)
        freqs = np.geomspace(self.f_min_hz, self.f_max_hz, self.n)
        phases = rng.uniform(0.0, 2.0 * math.pi, self.n)
        amps = 1.0 / freqs
        t = np.linspace(0.0, self.duration_s, 2001)
        peak = float(np.max(np.abs(np.sin(2 * np.pi * np.outer(t, freqs) + phases) @ amps)))
        object.__setattr__(self, "_freqs_hz", freqs)
        object.__setattr__(self, "_phases", phases)
        object.__setattr__(self, "_amps", amps * self.amplitude / peak)

    def value(self, t_s: float) -> float:
        t = t_s - self.t_s
        if t < 0.0 or t > self.duration_s:
            return 0.0
        s = np.sin(2.0 * math.pi * self._freqs_hz * t + self._phases)
        return _fade(t, self.duration_s, self.fade_s) * float(self._amps @ s)

    def end_s(self) -> float:
        return self.t_s + self.duration_s


def _fade(t: float, duration_s: float, fade_s: float) -> float:
    """Linear fade in over the first and out over the last ``fade_s`` of ``duration_s`` (0..1)."""
    if fade_s <= 0.0:
        return 1.0
    return max(0.0, min(1.0, t / fade_s, (duration_s - t) / fade_s))


SWEEPS = ("linear", "log")


@dataclass(frozen=True)
class Chirp(Signal):
    """A frequency sweep: ``amplitude sin(phi(t))`` from ``w0_rad_s`` to ``w1_rad_s``.

    The instantaneous frequency ``w(t) = dphi/dt`` (rad/s) goes from ``w0_rad_s`` at
    ``t_s`` to ``w1_rad_s`` at ``t_s + duration_s``: linearly (``sweep = "linear"``,
    ``w = w0 + (w1 - w0) t / T``) or exponentially (``"log"``, ``w = w0 (w1/w0)^(t/T)``,
    the same time in every decade). ``phi(0) = 0``; faded in and out linearly over
    ``fade_s`` s. Zero outside ``[t_s, t_s + duration_s]``.
    """

    amplitude: float
    w0_rad_s: float = 0.1
    w1_rad_s: float = 10.0
    sweep: str = "log"
    t_s: float = 0.0
    duration_s: float = 60.0
    fade_s: float = 0.0

    def __post_init__(self) -> None:
        if not (self.w0_rad_s > 0.0 and self.w1_rad_s > 0.0):
            raise ConfigError(f"Chirp: need w0_rad_s, w1_rad_s > 0, got {self.w0_rad_s}, "
                              f"{self.w1_rad_s}")
        if self.sweep not in SWEEPS:
            raise ConfigError(f"Chirp: sweep {self.sweep!r}; allowed {', '.join(SWEEPS)}")
        if self.sweep == "log" and self.w0_rad_s == self.w1_rad_s:
            raise ConfigError("Chirp: a log sweep needs w0_rad_s != w1_rad_s")

    def frequency_rad_s(self, t_s: float) -> float:
        """The instantaneous frequency at ``t_s`` (rad/s), held at the ends outside the sweep."""
        x = min(max((t_s - self.t_s) / self.duration_s, 0.0), 1.0)
        w0, w1 = self.w0_rad_s, self.w1_rad_s
        return w0 + (w1 - w0) * x if self.sweep == "linear" else w0 * (w1 / w0) ** x

    def phase_rad(self, t_s: float) -> float:
        """The sweep's phase ``phi(t)`` (rad), the integral of its frequency from ``t_s``."""
        t, big_t = t_s - self.t_s, self.duration_s
        w0, w1 = self.w0_rad_s, self.w1_rad_s
        if self.sweep == "linear":
            return w0 * t + 0.5 * (w1 - w0) * t * t / big_t
        k = math.log(w1 / w0)
        return w0 * big_t / k * (math.exp(k * t / big_t) - 1.0)

    def value(self, t_s: float) -> float:
        t = t_s - self.t_s
        if t < 0.0 or t > self.duration_s:
            return 0.0
        fade = _fade(t, self.duration_s, self.fade_s)
        return fade * self.amplitude * math.sin(self.phase_rad(t_s))

    def end_s(self) -> float:
        return self.t_s + self.duration_s


@dataclass(frozen=True)
class Multisine(Signal):
    """Schroeder-phased sum of ``n`` equal sines, log-spaced over a band, periodic.

    The tones are harmonics of ``w_base = 2 pi / period_s`` (rad/s): the ``n`` log-spaced
    frequencies from ``w_min_rad_s`` to ``w_max_rad_s`` rounded to the nearest harmonic,
    a tone that falls on a harmonic already taken moved to the next free one. So every
    whole period holds each tone a whole number of cycles and a spectrum over whole
    periods has lines at the tones only. ``period_s`` (default ``0``: ``4 pi /
    w_min_rad_s``, the lowest tone the second harmonic) must give ``w_base <=
    w_min_rad_s``. Schroeder's phases for equal powers (Schroeder 1970) keep the crest
    factor (peak over rms) low: each tone's group delay is the power below it times the
    period, ``phi_k = phi_(k-1) - (w_k - w_(k-1)) period_s (k - 1) / n`` (k = 1..n), which
    for consecutive harmonics is his ``phi_k = -pi k (k - 1) / n`` (crest factor about
    1.7 against ``sqrt(2 n)`` for equal phases; log-spaced tones reach about 3). Scaled
    so the peak over a period is ``amplitude``; on from ``t_s`` for ``duration_s``,
    faded in and out linearly over ``fade_s``.
    """

    amplitude: float
    w_min_rad_s: float = 0.1
    w_max_rad_s: float = 10.0
    n: int = 20
    period_s: float = 0.0
    t_s: float = 0.0
    duration_s: float = 120.0
    fade_s: float = 0.0
    _tones_rad_s: np.ndarray = field(init=False, repr=False, compare=False)
    _phases: np.ndarray = field(init=False, repr=False, compare=False)
    _scale: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not 0.0 < self.w_min_rad_s < self.w_max_rad_s:
            raise ConfigError(f"Multisine: need 0 < w_min_rad_s < w_max_rad_s, got "
                              f"{self.w_min_rad_s}, {self.w_max_rad_s}")
        if self.n < 1:
            raise ConfigError(f"Multisine: n must be >= 1, got {self.n}")
        period = self.base_period_s()
        w_base = 2.0 * math.pi / period
        if w_base > self.w_min_rad_s * (1.0 + 1e-9):
            raise ConfigError(f"Multisine: period_s = {period:g} s is shorter than the lowest "
                              f"tone's period {2.0 * math.pi / self.w_min_rad_s:g} s")
        harmonics: list[int] = []
        for w in np.geomspace(self.w_min_rad_s, self.w_max_rad_s, self.n):
            k = max(1, round(w / w_base))
            while k in harmonics:
                k += 1
            harmonics.append(k)
        tones = w_base * np.array(harmonics, dtype=float)
        steps = -np.diff(tones) * period * np.arange(1, self.n) / self.n
        phases = np.concatenate(([0.0], np.cumsum(steps)))
        t = np.linspace(0.0, period, 4096 + 64 * self.n, endpoint=False)
        peak = float(np.max(np.abs(np.sin(np.outer(t, tones) + phases).sum(axis=1))))
        object.__setattr__(self, "_tones_rad_s", tones)
        object.__setattr__(self, "_phases", phases)
        object.__setattr__(self, "_scale", self.amplitude / peak)

    def base_period_s(self) -> float:
        """The period the tones repeat in (s): ``period_s``, or ``4 pi / w_min_rad_s``."""
        return self.period_s if self.period_s > 0.0 else 4.0 * math.pi / self.w_min_rad_s

    @property
    def tones_rad_s(self) -> np.ndarray:
        """The tones' frequencies (rad/s), ascending."""
        return self._tones_rad_s.copy()

    @property
    def tone_amplitude(self) -> float:
        """Each tone's amplitude (the signal's unit)."""
        return self._scale

    def crest_factor(self) -> float:
        """Peak over rms of one period (the sum of equal sines: rms ``sqrt(n / 2)``)."""
        return 1.0 / (self._scale * math.sqrt(0.5 * self.n))

    def value(self, t_s: float) -> float:
        t = t_s - self.t_s
        if t < 0.0 or t > self.duration_s:
            return 0.0
        fade = _fade(t, self.duration_s, self.fade_s)
        return fade * self._scale * float(np.sin(self._tones_rad_s * t + self._phases).sum())

    def end_s(self) -> float:
        return self.t_s + self.duration_s


# --- scenario-file construction -------------------------------------------------------

_KINDS: dict[str, tuple[type, dict[str, type]]] = {
    "constant": (Constant, {"level": float}),
    "step": (Step, {"amplitude": float, "t_s": float}),
    "pulse": (Pulse, {"amplitude": float, "t_s": float, "width_s": float}),
    "doublet": (Doublet, {"amplitude": float, "t_s": float, "width_s": float, "rise_s": float}),
    "ramp": (Ramp, {"rate": float, "t_s": float, "limit": float}),
    "sines": (
        SumOfSines,
        {
            "amplitude": float,
            "f_min_hz": float,
            "f_max_hz": float,
            "n": int,
            "seed": int,
            "t_s": float,
            "duration_s": float,
            "fade_s": float,
        },
    ),
    "chirp": (
        Chirp,
        {
            "amplitude": float,
            "w0_rad_s": float,
            "w1_rad_s": float,
            "sweep": str,
            "t_s": float,
            "duration_s": float,
            "fade_s": float,
        },
    ),
    "multisine": (
        Multisine,
        {
            "amplitude": float,
            "w_min_rad_s": float,
            "w_max_rad_s": float,
            "n": int,
            "period_s": float,
            "t_s": float,
            "duration_s": float,
            "fade_s": float,
        },
    ),
}
#: The kinds that sweep a band (vsim.analysis.freq estimates a frequency response from them).
SWEEP_KINDS = ("chirp", "multisine")
SIGNAL_KINDS = tuple(_KINDS) + ("sum",)
#: Most levels a scenario's signal may nest (lists and ``sum`` terms inside each other).
#: Each level is a few frames of Python's stack at every step; the input checks and
#: the flight must never meet its limit, and no useful input nests more than a few.
SIGNAL_DEPTH_MAX = 16

#: Most components of a ``sines`` signal: its peak is scaled on a 2001 x n table.
SINES_MAX_N = 1000
#: Most tones of a ``multisine``: its peak is scaled on a table of (4096 + 64 n) x n.
MULTISINE_MAX_N = 200
#: Band a sweep may span (rad/s): below, a period outlasts a run; above, the host's 60 Hz
#: Nyquist frequency (377 rad/s) at its 120 Hz step.
SWEEP_W_MIN_RAD_S, SWEEP_W_MAX_RAD_S = 1e-3, 300.0

#: Largest seed of a run and of a ``sines`` signal: JSBSim's turbulence seed
#: (``atmosphere/randomseed``) is a C int, and every larger seed reaches it as -2**31,
#: so they would all fly the same gusts.
SEED_MAX = 2**31 - 1


def _check_ranges(kind: str, kw: dict[str, Any], where: str) -> None:
    """The fields of a scenario-file signal that have a range: in it, or one line."""
    def bad(key: str, allowed: str) -> ConfigError:
        return ConfigError(f"{where}.{key} = {kw[key]!r}: allowed {allowed}")

    if "width_s" in kw and not kw["width_s"] > 0.0:
        raise bad("width_s", "> 0 s")
    if "rise_s" in kw and not 0.0 <= kw["rise_s"] <= kw.get("width_s", 1.0):
        raise bad("rise_s", "0 s to width_s (each corner ramps inside its half)")
    if kind in SWEEP_KINDS:
        _check_sweep(kind, kw, bad)
        return
    if kind != "sines":
        return
    if "n" in kw and not 1 <= kw["n"] <= SINES_MAX_N:
        raise bad("n", f"1 to {SINES_MAX_N} components")
    if not 0 <= kw["seed"] <= SEED_MAX:
        raise bad("seed", f"an integer 0 to {SEED_MAX}")
    _check_span(kw, 20.0, bad)


def _check_span(kw: dict[str, Any], default_s: float,
                bad: Callable[[str, str], ConfigError]) -> None:
    """A faded signal's ``duration_s`` (> 0) and ``fade_s`` (at most half of it; the
    duration defaults to ``default_s``)."""
    if "duration_s" in kw and not kw["duration_s"] > 0.0:
        raise bad("duration_s", "> 0 s")
    if "fade_s" in kw and not 0.0 <= kw["fade_s"] <= 0.5 * kw.get("duration_s", default_s):
        raise bad("fade_s", "0 s to half of duration_s (faded in and out)")


def _check_sweep(kind: str, kw: dict[str, Any], bad: Callable[[str, str], ConfigError]) -> None:
    """The ranges of a ``chirp`` or ``multisine`` table's fields (``bad`` makes the line)."""
    band = f"{SWEEP_W_MIN_RAD_S:g} to {SWEEP_W_MAX_RAD_S:g} rad/s"
    lo, hi = ("w0_rad_s", "w1_rad_s") if kind == "chirp" else ("w_min_rad_s", "w_max_rad_s")
    for key in (lo, hi):
        if key in kw and not SWEEP_W_MIN_RAD_S <= kw[key] <= SWEEP_W_MAX_RAD_S:
            raise bad(key, band)
    if kind == "multisine" and kw.get(lo, 0.1) >= kw.get(hi, 10.0):
        raise bad(hi if hi in kw else lo, f"w_min_rad_s < w_max_rad_s, each {band}")
    if kind == "chirp" and "sweep" in kw and kw["sweep"] not in SWEEPS:
        raise bad("sweep", " or ".join(f'"{s}"' for s in SWEEPS))
    if kind == "chirp" and kw.get("sweep", "log") == "log" and kw.get(lo, 0.1) == kw.get(hi, 10.0):
        raise bad(hi if hi in kw else lo, "w1_rad_s != w0_rad_s for a log sweep")
    _check_span(kw, 60.0 if kind == "chirp" else 120.0, bad)
    if kind == "multisine":
        if "n" in kw and not 1 <= kw["n"] <= MULTISINE_MAX_N:
            raise bad("n", f"1 to {MULTISINE_MAX_N} tones")
        period = kw.get("period_s", 0.0)
        if period and not period >= 2.0 * math.pi / kw.get(lo, 0.1) * (1.0 - 1e-9):
            raise bad("period_s", "0 (the default, 4 pi / w_min_rad_s) or at least the "
                      "lowest tone's period 2 pi / w_min_rad_s")
        if not 0.0 <= period <= 3600.0:
            raise bad("period_s", "0 to 3600 s")


def signal_from_spec(spec: Any, where: str, seed: int = 0, depth: int = 0) -> Signal:
    """Build a signal from a scenario-file value.

    Parameters
    ----------
    spec : float or dict or list
        A number (constant), a table ``{type = "step", amplitude = 2.0, t_s = 1.0}``
        (``type`` one of :data:`SIGNAL_KINDS`; ``sum`` takes ``terms = [...]``;
        every table may add ``delay_s``), or a list of such (summed).
    where : str
        ``file: key`` used in error messages.
    seed : int
        Default seed of ``sines`` signals that give none (the run's seed).
    depth : int
        How many lists and ``sum`` tables hold ``spec`` (at most :data:`SIGNAL_DEPTH_MAX`).

    Raises
    ------
    ConfigError
        One line naming ``where``: an unknown type or key, a bad number, nested too deep.
    """
    if depth > SIGNAL_DEPTH_MAX:
        raise ConfigError(f"{where}: signal nested more than {SIGNAL_DEPTH_MAX} levels deep; "
                          f"allowed at most {SIGNAL_DEPTH_MAX} levels of lists and sum terms")
    if isinstance(spec, bool):
        raise ConfigError(f"{where}: expected a number or a signal table, got {spec!r}")
    if isinstance(spec, int | float):
        return Constant(table_number(spec, where))  # finite, and within a float's range
    if isinstance(spec, list):
        return _Sum(tuple(signal_from_spec(item, f"{where}[{i}]", seed, depth + 1)
                          for i, item in enumerate(spec)))
    if not isinstance(spec, Mapping):
        raise ConfigError(f"{where}: expected a number or a signal table, got {spec!r}")
    spec = dict(spec)
    kind = spec.pop("type", None)
    delay_s = spec.pop("delay_s", 0.0)
    if kind == "sum":
        terms = spec.pop("terms", None)
        if spec:
            raise ConfigError(f"{where}: unknown key {sorted(spec)[0]!r}; allowed: terms, delay_s")
        if not isinstance(terms, list):
            raise ConfigError(f"{where}.terms: expected a list of signal tables")
        sig = signal_from_spec(terms, f"{where}.terms", seed, depth)  # the list adds a level
    elif kind in _KINDS:
        cls, fields = _KINDS[kind]
        kwargs: dict[str, Any] = {}
        for key, value in spec.items():
            if key not in fields:
                raise ConfigError(
                    f"{where}: unknown key {key!r} for type {kind!r}; allowed: "
                    f"{', '.join(list(fields) + ['delay_s'])}"
                )
            typ = fields[key]
            if typ is str:  # a choice (a chirp's sweep): checked by _check_ranges
                if not isinstance(value, str):
                    raise ConfigError(f"{where}.{key}: expected a string, got {value!r}")
                kwargs[key] = value
                continue
            table_number(value, f"{where}.{key}")
            if typ is int and not float(value).is_integer():
                raise ConfigError(f"{where}.{key}: expected an integer, got {value!r}")
            kwargs[key] = typ(value)
        if kind == "sines":
            kwargs.setdefault("seed", seed)
        _check_ranges(kind, kwargs, where)
        try:
            sig = cls(**kwargs)
        except TypeError as exc:
            raise ConfigError(f"{where}: type {kind!r} is missing a field ({exc})") from None
        except ConfigError as exc:  # the class's own check: name the file and channel
            raise ConfigError(f"{where}: {exc}") from None
    else:
        raise ConfigError(
            f"{where}: unknown signal type {kind!r}; allowed: {', '.join(SIGNAL_KINDS)}"
        )
    if isinstance(delay_s, bool) or not isinstance(delay_s, int | float):
        raise ConfigError(f"{where}.delay_s: expected a finite number, got {delay_s!r}")
    delay_s = table_number(delay_s, f"{where}.delay_s")  # finite, within a float's range
    return sig.shifted(delay_s) if delay_s else sig
