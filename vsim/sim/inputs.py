"""Test-input signals: small composable functions of time.

A :class:`Signal` maps a time in seconds to a value in whatever unit the
caller feeds it to (inches of stick, degrees of computer elevator, throttle
fraction). Signals compose: ``a + b``, ``a - b``, ``a * b``, ``2.0 * a``,
``-a`` and ``a.shifted(t_s)`` (delay by ``t_s`` seconds) are signals again,
so a scenario builds its inputs from a handful of primitives.

Primitives
----------
Constant, Step, Pulse, Doublet, Ramp, SumOfSines (seeded random phases)
and Zero. :func:`signal_from_spec` builds one from a scenario-file table.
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
        fade = 1.0
        if self.fade_s > 0.0:
            fade = min(1.0, t / self.fade_s, (self.duration_s - t) / self.fade_s)
        s = np.sin(2.0 * math.pi * self._freqs_hz * t + self._phases)
        return fade * float(self._amps @ s)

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
}
SIGNAL_KINDS = tuple(_KINDS) + ("sum",)
#: Most levels a scenario's signal may nest (lists and ``sum`` terms inside each other).
#: Each level is a few frames of Python's stack at every step; the input checks and
#: the flight must never meet its limit, and no useful input nests more than a few.
SIGNAL_DEPTH_MAX = 16

#: Most components of a ``sines`` signal: its peak is scaled on a 2001 x n table.
SINES_MAX_N = 1000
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
    if kind != "sines":
        return
    if "n" in kw and not 1 <= kw["n"] <= SINES_MAX_N:
        raise bad("n", f"1 to {SINES_MAX_N} components")
    if not 0 <= kw["seed"] <= SEED_MAX:
        raise bad("seed", f"an integer 0 to {SEED_MAX}")
    if "duration_s" in kw and not kw["duration_s"] > 0.0:
        raise bad("duration_s", "> 0 s")
    if "fade_s" in kw and not 0.0 <= kw["fade_s"] <= 0.5 * kw.get("duration_s", 20.0):
        raise bad("fade_s", "0 s to half of duration_s (faded in and out)")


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
