"""Model-following match metrics and their verdicts against published bars.

The mismatch of a quantity is ``error/<x> = model/<x> - host/<x>`` (the runner
logs it; if it did not, it is formed here from the model and host signals).
Over the engaged part of the run (``vss/engaged > 0.5`` where that signal
exists, the whole run otherwise) each followed quantity gets

- ``<x>_error_max_<unit>``: the largest absolute mismatch,
- ``<x>_error_rms_<unit>``: the root-mean-square mismatch (samples are
  uniformly spaced, so the sample mean is the time mean).

Verdicts compare the metrics with ``models/tolerances.toml``: CAL's achieved
values in flight (seed 001) and the 14 CFR Part 60 Table A2A tolerances. A
verdict row is a plain dict so that other analyses (lateral, ILS) append their
own rows with :func:`make_row`.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.errors import ConfigError, VsimError
from vsim.core.history import TimeHistory
from vsim.core.paths import models_dir

TOLERANCES_FILE = "tolerances.toml"

# (quantity, unit suffix of the signal name): the longitudinal quantities seed 001
# compares model and airplane on (Figs. 2-11), plus pitch rate (followed by the law).
FOLLOWED: tuple[tuple[str, str], ...] = (
    ("theta", "deg"),
    ("q", "deg_s"),
    ("alpha", "deg"),
    ("gamma", "deg"),
    ("h_dot", "fps"),
    ("n_z", "g"),
    ("vt", "fps"),
    # lateral-directional: present after open-loop runs of the response-feedback law
    # (vsim.targets.lateral_reference), compared as CAL did in Figs. 15-19
    ("beta", "deg"),
    ("p", "deg_s"),
    ("r", "deg_s"),
    ("phi", "deg"),
)

ENGAGED_SIGNAL = "vss/engaged"
#: Prefix of the metrics over the samples after the last engaged one (the VSS let go
#: before the run ended): what the host flew on its own, reported and never judged.
AFTER_DISENGAGE = "after_disengage"
#: scripted input channels that move the pitch axis: only they make a run one of CAL's cases
PITCH_CHANNELS = ("computer_elevator_deg", "stick_in", "stick_lb", "stick_g", "pitch_trim_deg")
#: scripted input channels that move the lateral-directional axes (the wheel, the pedals)
LATERAL_CHANNELS = ("wheel_deg", "pedal_in")
CASES = ("step", "doublet", "general")


def engaged_mask(th: TimeHistory) -> np.ndarray:
    """Samples where the VSS is engaged (all samples if the history has no engage signal).

    Parameters
    ----------
    th : TimeHistory

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    if ENGAGED_SIGNAL in th:
        return np.asarray(th[ENGAGED_SIGNAL] > 0.5)
    return np.ones(len(th), dtype=bool)


def mismatch(th: TimeHistory, name: str) -> np.ndarray | None:
    """Model minus host for ``name`` (``theta_deg``, ...), or None if not in the history.

    Parameters
    ----------
    th : TimeHistory
    name : str
        Signal name without its group, unit included.

    Returns
    -------
    ndarray or None
        ``error/<name>`` if logged, else ``model/<name> - host/<name>``, in the
        signal's unit.
    """
    if f"error/{name}" in th:
        return th[f"error/{name}"]
    if f"model/{name}" in th and f"host/{name}" in th:
        return th[f"model/{name}"] - th[f"host/{name}"]
    return None


def _max_rms(err: np.ndarray) -> tuple[float, float]:
    finite = err[np.isfinite(err)]
    if finite.size == 0:
        return math.nan, math.nan
    return float(np.max(np.abs(finite))), float(np.sqrt(np.mean(finite**2)))


def _span_metrics(th: TimeHistory, keep: np.ndarray) -> dict[str, float]:
    out: dict[str, float] = {}
    for quantity, unit in FOLLOWED:
        err = mismatch(th, f"{quantity}_{unit}")
        if err is None:
            continue
        e_max, e_rms = _max_rms(err[keep])
        out[f"{quantity}_error_max_{unit}"] = e_max
        out[f"{quantity}_error_rms_{unit}"] = e_rms
    return out


def following_metrics(
    th: TimeHistory, windows: Mapping[str, tuple[float, float]] | None = None
) -> dict[str, float]:
    """Max and rms model-minus-host mismatch of the followed quantities.

    Parameters
    ----------
    th : TimeHistory
        A run's history (signal names as in docs/outputs.md).
    windows : mapping of str to (t0_s, t1_s), optional
        Extra time windows, s (inclusive; ``math.inf`` allowed), e.g.
        ``{"after_input": (input_end_s, math.inf)}``. Each adds the same metrics,
        keyed ``"<window>/<metric>"``, over the engaged samples inside it.

    Returns
    -------
    dict of str to float
        ``theta_error_max_deg``, ``theta_error_rms_deg``, ``q_error_max_deg_s``,
        ``alpha_error_max_deg``, ``gamma_error_max_deg``, ``h_dot_error_max_fps``,
        ``n_z_error_max_g``, ``vt_error_max_fps``, the lateral ``beta_error_max_deg``,
        ``p_error_max_deg_s``, ``r_error_max_deg_s``, ``phi_error_max_deg`` and the
        matching ``_rms_`` keys (only for quantities the history has);
        ``engaged_s`` (engaged time, s), ``engaged_from_s`` and ``engaged_to_s``.
        NaN where no engaged sample exists. When the VSS disengaged before the run's
        last sample (a safety-pilot trip, the flare), the same metrics over the
        disengaged samples after the last engaged one, keyed
        ``"after_disengage/<metric>"``: information, never judged against a bar.
    """
    keep = engaged_mask(th)
    out = _span_metrics(th, keep)
    t_on = th.t_s[keep]
    dt_s = float(np.median(np.diff(th.t_s))) if len(th) > 1 else 0.0
    # each row holds until the next: the run's last row starts no interval of its own
    out["engaged_s"] = float(np.count_nonzero(keep[:-1]) * dt_s)
    out["engaged_from_s"] = float(t_on[0]) if t_on.size else math.nan
    out["engaged_to_s"] = float(t_on[-1]) if t_on.size else math.nan
    if t_on.size:  # what the host flew once the VSS let go: reported, never judged
        after = ~keep & (th.t_s > t_on[-1])
        if after.any():
            for key, value in _span_metrics(th, after).items():
                out[f"{AFTER_DISENGAGE}/{key}"] = value
    for wname, (t0_s, t1_s) in (windows or {}).items():
        if "/" in wname or not wname:
            raise VsimError(f"window name {wname!r} must be a non-empty word without '/'")
        inside = keep & (th.t_s >= t0_s) & (th.t_s <= t1_s)
        for key, value in _span_metrics(th, inside).items():
            out[f"{wname}/{key}"] = value
    return out


def default_windows(th: TimeHistory) -> dict[str, tuple[float, float]]:
    """Windows implied by the history's metadata.

    ``meta.input_end_s`` (when the test input stops changing, s) gives
    ``after_input``: CAL's "after the input is made" (seed 001 Sec. 2, Figs. 3, 6, 9).
    """
    end = th.meta.input_end_s
    if end is None or not math.isfinite(float(end)):
        return {}
    return {"after_input": (float(end), math.inf)}


# ---------------------------------------------------------------- tolerances and verdicts


def load_tolerances(path: str | Path | None = None) -> dict[str, Any]:
    """Read and check ``models/tolerances.toml``.

    Parameters
    ----------
    path : path, optional
        Another tolerances file (default: the models folder's).

    Returns
    -------
    dict
        The parsed file; ``["following"][metric]`` has ``unit`` and optionally
        ``part60``, ``part60_source``, ``cal`` (case -> bar), ``cal_source``, ``note``;
        or, for a quantity Part 60 gives no tolerance for, ``vsim``, ``vsim_source`` and
        ``vsim_label``: vsim's own bar derived from a Part 60 test, judged in the Part 60
        yardstick's column but never named a Part 60 bar (:func:`bar_name`).
    """
    path = Path(path) if path is not None else models_dir() / TOLERANCES_FILE
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read tolerances ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from None
    following = data.get("following")
    if not isinstance(following, dict) or not following:
        raise ConfigError(f"{path}: missing [following.<metric>] tables")
    allowed = {"unit", "part60", "part60_source", "cal", "cal_source", "note",
               "vsim", "vsim_source", "vsim_label"}
    for metric, spec in following.items():
        extra = set(spec) - allowed
        if extra:
            raise ConfigError(
                f"{path}: following.{metric}: unknown key {sorted(extra)[0]!r}; "
                f"allowed: {', '.join(sorted(allowed))}"
            )
        if "unit" not in spec:
            raise ConfigError(f"{path}: following.{metric}.unit is missing")
        if "part60" in spec and not spec.get("part60_source"):
            raise ConfigError(f"{path}: following.{metric}.part60 has no part60_source")
        _check_vsim_bar(path, metric, spec)
        for case in spec.get("cal", {}):
            if case not in CASES:
                raise ConfigError(
                    f"{path}: following.{metric}.cal.{case}: unknown case; "
                    f"allowed: {', '.join(CASES)}"
                )
            if case not in spec.get("cal_source", {}):
                raise ConfigError(f"{path}: following.{metric}.cal.{case} has no cal_source.{case}")
    return data


def _finite_or_none(value: float | None) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


#: A verdict row's ``status``: inside every bar / outside one / a quantity the run's VSS
#: mode does not follow (:data:`NOT_FOLLOWED_BY_DESIGN`: its bars shown, neither a pass nor
#: a failure of the emulation) / nothing to judge it by / a bar, but no finite value or not
#: the span the scenario asked for (never a pass).
STATUSES = ("met", "not met", "by design", "no bar", "not judged")
#: Share of the asked span a verdict must judge, else it is not judged.
MIN_JUDGED_SHARE = 0.95


@dataclass(frozen=True)
class ModeExceptions:
    """What a VSS mode leaves unfollowed by design, and why.

    Parameters
    ----------
    mode : str
        The mode's name as a run's metadata gives it (``meta.vss_mode``).
    title : str
        The mode in words, for a headline (``pitch-angle following``).
    quantities : tuple of str
        Followed quantities (:data:`FOLLOWED` names: ``alpha``, ``n_z``, ...) the mode
        cannot make the host match: their verdict rows keep their bars and values but
        are grouped as "by design", never "met" or "not met".
    reason : str
        Why, with its source; shown once in a report.
    """

    mode: str
    title: str
    quantities: tuple[str, ...]
    reason: str

    def covers(self, metric: str) -> bool:
        """True when ``metric`` (``alpha_error_max_deg``) measures one of :attr:`quantities`."""
        return metric.split("_error_")[0] in self.quantities if "_error_" in metric else False


#: The VSS mode of a run whose metadata names none: CAL's, pitch-angle model following.
DEFAULT_VSS_MODE = "pitch_following"
#: The one place that says what each VSS mode does not follow by design. Pitch-angle
#: following closes the loop on theta (and q) only: the host keeps its own lift-curve
#: slope, so its alpha, flight path, sink rate and transient n_z are its own, and its
#: speed its own drag, thrust and gust response. A mode that follows the model in all
#: six degrees of freedom (``six_dof``) is expected to meet those bars, so it lists none.
NOT_FOLLOWED_BY_DESIGN: dict[str, ModeExceptions] = {
    "pitch_following": ModeExceptions(
        "pitch_following", "pitch-angle following",
        ("alpha", "gamma", "h_dot", "n_z", "vt"),
        "only the airplane pitch angle follows the model; the B-26 lift-curve slope is "
        "about twice the C-5A's, so angle of attack, flight path, sink rate and transient "
        "n_z are the host's own (seed 001 Sec. 2 and Fig. 11), and so is its speed, which "
        "answers its own drag, thrust and gusts"),
    "six_dof": ModeExceptions("six_dof", "six-degree-of-freedom following", (), ""),
    # not a VSS mode: the lateral law's, on a run the pilot model flies (lateral_mode)
    "response_feedback_closed_loop": ModeExceptions(
        "response_feedback_closed_loop", "lateral response feedback on a pilot-flown run",
        ("beta", "p", "r", "phi"),
        "CAL's lateral system, response feedback, gives the host the model's "
        "lateral-directional modes (seed 001 Sec. 3 and Table I), not the model's "
        "response: its roll rate per unit wheel differs, and the gust rolls and yaws the "
        "host through its own damping, which the gyro feedback does not reshape; here "
        "the pilot closes the loop on the host and the model is flown beside it in 20-s "
        "windows. Part 60's roll-rate and bank bars are for a scripted test, which the "
        "scripted lateral runs judge; [vss] lateral = \"explicit\" follows these "
        "quantities (docs/lateral_vss.md)"),
}

#: The :data:`NOT_FOLLOWED_BY_DESIGN` entry of the lateral response feedback on a run the
#: pilot model flies (:func:`lateral_mode`).
LATERAL_CLOSED_LOOP = "response_feedback_closed_loop"


#: The scenario's ``[vss] mode`` names (vsim.sim.scenario.VSS_MODES, what a run's meta
#: records) that :data:`NOT_FOLLOWED_BY_DESIGN` knows under another name.
MODE_ALIASES = {"pitch": "pitch_following"}


def vss_mode(meta: Any) -> str:
    """The VSS mode a run flew: ``meta.vss_mode`` (or the same key kept in ``meta.extra``).

    :data:`DEFAULT_VSS_MODE` when the metadata names none (every run before modes
    were recorded flew pitch-angle following); a scenario's ``"pitch"`` is that mode
    (:data:`MODE_ALIASES`).
    """
    mode = getattr(meta, "vss_mode", None)
    if not mode and isinstance(getattr(meta, "extra", None), Mapping):
        mode = meta.extra.get("vss_mode")
    mode = str(mode) if mode else DEFAULT_VSS_MODE
    return MODE_ALIASES.get(mode, mode)


def lateral_mode(meta: Any) -> str | None:
    """The lateral law's :data:`NOT_FOLLOWED_BY_DESIGN` entry for a run, or None.

    :data:`LATERAL_CLOSED_LOOP` when the pilot model flew the run (``meta.pilot_flown``)
    and its lateral model was formed after it beside response feedback
    (``meta.lateral_restart_s`` set: restarted from the host every 20 s,
    vsim.targets.lateral_reference); None for a scripted run, a wing leveler's too (its
    inputs are the script's: its beta, p, r and phi are judged, as CAL compared seed 001
    Figs. 15-19), a lateral model flown in the loop (the explicit follower, six_dof), no
    lateral model, or a history that does not say who flew it.
    """
    restart = getattr(meta, "lateral_restart_s", None)
    formed = isinstance(restart, int | float) and restart > 0
    return LATERAL_CLOSED_LOOP if formed and getattr(meta, "pilot_flown", None) is True \
        else None


def mode_exceptions(mode: str | None) -> ModeExceptions:
    """What ``mode`` does not follow by design (a scenario's name for it too,
    :data:`MODE_ALIASES`); a mode not in the table exempts nothing."""
    mode = MODE_ALIASES.get(mode, mode) if mode else DEFAULT_VSS_MODE
    return NOT_FOLLOWED_BY_DESIGN.get(mode, ModeExceptions(mode, mode, (), ""))


def _s(seconds: float) -> str:
    """Seconds for a reason: one decimal, no trailing zero (40, 0.5, 13.8)."""
    return f"{seconds:.1f}".rstrip("0").rstrip(".")


@dataclass(frozen=True)
class VerdictWindow:
    """The span a verdict judged beside the span the scenario asked it to judge, s.

    Parameters
    ----------
    t0_s, t1_s : float
        First and last engaged sample judged, s (NaN: none).
    judged_s : float
        Engaged time judged, s.
    asked_t0_s, asked_t1_s : float
        The engaged span the scenario asked for: engage to the planned end (the
        duration, the task's end or its planned disengage at the flare), s.
    cut : str
        Why the engaged span ended before ``asked_t1_s`` (a safety-pilot trip, a
        stopped run, a test input over before the engage); empty if it did not.
    """

    t0_s: float
    t1_s: float
    judged_s: float
    asked_t0_s: float
    asked_t1_s: float
    cut: str = ""

    @property
    def asked_s(self) -> float:
        return self.asked_t1_s - self.asked_t0_s

    def shortfall(self) -> str:
        """Why this window cannot carry a verdict ("" if it can)."""
        judged = self.judged_s if math.isfinite(self.judged_s) else 0.0
        span = f"judged {_s(judged)} s of {_s(self.asked_s)} s asked"
        if self.cut and _s(judged) == _s(self.asked_s):  # the asked span itself was short
            span = f"judged {_s(judged)} s"
        if self.cut:
            return f"{span}: {self.cut}"
        if not judged >= MIN_JUDGED_SHARE * self.asked_s:
            return span
        return ""

    def as_dict(self) -> dict[str, float | str]:
        """The window as a row carries it: enough for :func:`judge_row` to judge it again."""
        return {"t0_s": self.t0_s, "t1_s": self.t1_s, "judged_s": self.judged_s,
                "asked_t0_s": self.asked_t0_s, "asked_t1_s": self.asked_t1_s,
                "asked_s": self.asked_s, "cut": self.cut}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> VerdictWindow | None:
        """The window a row carries, or None if it gives no finite asked span."""
        t = {k: _number(d.get(k)) for k in ("t0_s", "t1_s", "judged_s", "asked_t0_s",
                                             "asked_t1_s")}
        if t["asked_t0_s"] is None or t["asked_t1_s"] is None:
            return None
        return cls(*(math.nan if v is None else v for v in t.values()),
                   cut=str(d.get("cut") or ""))


def _finite_s(value: float | None, default: float) -> float:
    """A time the metadata recorded, s; ``default`` when it holds none (or not a number)."""
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
        return float(value)
    return default


def _cut(th: TimeHistory, engage_s: float, asked_t1_s: float) -> str:
    """Why the engaged span stops short of the asked end, or ""."""
    if not th.complete:
        return f"run incomplete ({th.failure or 'no reason recorded'})"
    planned = {e.t_s for e in th.events if e.kind == "disengage_request"}
    for e in th.events:  # a disengage the task did not plan is the safety pilot's trip
        if e.kind == "disengage" and e.t_s not in planned and e.t_s < asked_t1_s - 1e-9:
            trip = e.message.removeprefix("safety pilot:").strip()
            return f"safety pilot disengaged at {_s(e.t_s)} s" + (f" ({trip})" if trip else "")
    input_end_s = _finite_s(th.meta.input_end_s, 0.0)
    if 0.0 < input_end_s <= engage_s:
        return f"the test input was over at {_s(input_end_s)} s, before the engage"
    return ""


def verdict_window(th: TimeHistory, metrics: Mapping[str, Any]) -> VerdictWindow:
    """The engaged span the following verdicts judged, and the span the scenario asked for.

    Asked: ``meta.engage_s`` to the planned end, the earlier of ``meta.duration_s``,
    the end of a complete run (an ILS task ends at touchdown) and the task's planned
    disengage at the flare (a ``disengage_request`` event). A history without those
    meta entries is asked for its own span.

    Parameters
    ----------
    th : TimeHistory
    metrics : mapping
        :func:`following_metrics` of ``th`` (``engaged_s``, ``engaged_from_s``, ...).
    """
    t = th.t_s
    first = float(t[0]) if len(th) else 0.0
    last = float(t[-1]) if len(th) else 0.0
    engage_s = _finite_s(th.meta.engage_s, first)
    asked_t1 = _finite_s(th.meta.duration_s, last)
    if th.complete:
        asked_t1 = min(asked_t1, last)
    for e in th.events:
        if e.kind == "disengage_request":
            asked_t1 = min(asked_t1, e.t_s)

    def get(key: str) -> float:
        v = metrics.get(key)
        return float(v) if isinstance(v, int | float) else math.nan

    return VerdictWindow(get("engaged_from_s"), get("engaged_to_s"), get("engaged_s"),
                         engage_s, asked_t1, _cut(th, engage_s, asked_t1))


#: How far a judged span's first and last samples may lie inside the span asked and
#: still be called the whole of it, s: a frame (1/30 s) and the display's tenth.
WHOLE_SPAN_TOL_S = 0.1


def _whole(window: VerdictWindow) -> bool:
    """The window judged the span asked, to :data:`WHOLE_SPAN_TOL_S` at each end."""
    return (abs(window.t0_s - window.asked_t0_s) <= WHOLE_SPAN_TOL_S
            and abs(window.t1_s - window.asked_t1_s) <= WHOLE_SPAN_TOL_S)


def _span_s(t0_s: float, t1_s: float) -> str:
    """``0-13.8 s`` (``nothing`` when the span has no finite end)."""
    if not (math.isfinite(t0_s) and math.isfinite(t1_s)):
        return "nothing"
    return f"{_s(t0_s)}-{_s(t1_s)} s"


def _after_text(metrics: Mapping[str, Any]) -> str:
    """What the host did once the VSS let go: its largest pitch (or first) error after."""
    prefix = f"{AFTER_DISENGAGE}/"
    keys = [f"{prefix}theta_error_max_deg"] + sorted(
        k for k in metrics if k.startswith(prefix) and "_error_max_" in k)
    for key in keys:
        value = _number(metrics.get(key))
        if value is not None:
            quantity, unit = key.removeprefix(prefix).split("_error_max_")
            unit = unit.replace("_s", "/s")
            return (f"after it the host flew on its own: {quantity} error up to "
                    f"{value:.3g} {unit} (not judged)")
    return ""


@dataclass(frozen=True)
class JudgedSpan:
    """The span a run's following verdicts judged, against the span intended, in words.

    Parameters
    ----------
    window : VerdictWindow
        The span judged and the span asked for (engage to the planned end).
    partly : bool
        The span judged falls short of the one asked (a late engage after the test
        input, a safety-pilot trip, ground contact or another stop, a short run): no
        "every bar met" can be said of the run.
    headline : str
        ``judged 0-60 s of 0-60 s`` or ``partly judged: 0-13.8 s of 0-60 s; safety
        pilot disengaged at 13.8 s (bank 45 deg ...); after it the host flew on its
        own: theta error up to 1.29 deg (not judged)``.
    """

    window: VerdictWindow
    partly: bool
    headline: str

    def as_dict(self) -> dict[str, Any]:
        """As ``metrics.json["judged"]`` holds it: the window, ``partly``, ``headline``."""
        return {**self.window.as_dict(), "partly": self.partly, "headline": self.headline}


def judged_span(rows: Sequence[Mapping[str, Any]],
                metrics: Mapping[str, Any]) -> JudgedSpan | None:
    """What part of the run the verdicts judged and what happened after it.

    Worked out from the first row with a ``window`` (the following verdicts) and the
    run's failure line on it (``run_incomplete``), never from a stored headline.

    Parameters
    ----------
    rows : sequence of dict
        Verdict rows (:func:`make_row`, :func:`settle_rows`).
    metrics : mapping
        The run's flat metrics (``after_disengage/...`` from :func:`following_metrics`).

    Returns
    -------
    JudgedSpan or None
        None when no row carries a window.
    """
    for row in rows:
        w = row.get("window")
        window = VerdictWindow.from_dict(w) if isinstance(w, Mapping) else None
        if window is not None:
            break
    else:
        return None
    failure = str(row.get("run_incomplete") or "")
    why = window.cut or window.shortfall() or (f"run incomplete ({failure})" if failure else "")
    judged, asked = (_span_s(window.t0_s, window.t1_s),
                     _span_s(window.asked_t0_s, window.asked_t1_s))
    if not why:
        if _whole(window):  # its last sample a frame before the planned end is still whole
            return JudgedSpan(window, False, f"judged {asked}, the whole span asked")
        return JudgedSpan(window, False, f"judged {judged} of {asked}")
    span = judged if judged == asked else f"{judged} of {asked}"
    text = "; ".join(t for t in (f"partly judged: {span}", why, _after_text(metrics)) if t)
    return JudgedSpan(window, True, text)


def _quantity_word(metric: str) -> str:
    """A following row's quantity in a headline's words (``h_dot_error_max_fps`` -> h-dot)."""
    quantity = metric.split("_error_")[0]
    return {"h_dot": "h-dot", "vt": "airspeed"}.get(quantity, quantity)


def _held_over_span(row: Mapping[str, Any]) -> bool:
    """A row not judged only because its span was short: its value is inside its bars."""
    return (row["status"] == "not judged" and isinstance(row.get("window"), Mapping)
            and _number(row.get("value")) is not None
            and not str(row.get("reason", "")).startswith(("run incomplete", "bar_")))


def _outside_words(row: Mapping[str, Any]) -> str:
    """``n_z_error_max_g 0.119 g, outside the Part 60 bar 0.1``: :func:`_outside` without
    its parentheses, for a list that sits in parentheses."""
    text = _outside(row)
    head, _, bars = text.rpartition(" (")
    return f"{head}, {_outside_phrase(bars.removesuffix(')'))}" if head else text


def _partly_text(judged: Sequence[Mapping[str, Any]], span: JudgedSpan) -> str:
    """``of 11 bars: 2 met (...), 1 not met (n_z_error_max_g 0.119 g, outside the Part 60
    bar 0.1), 8 not judged as the run was cut short, though inside their bar over
    0-39.2 s (theta, q, ...)``: one tally of a partly judged run.

    Every barred row in exactly one group (the groups sum to the bars), each named; the
    rows held over the span judged are told apart from those not judged for another
    reason (a NaN, a run that stopped), whose reasons :func:`not_judged_text` gives.
    """
    barred = [r for r in judged if r["status"] != "no bar"]
    met = [r["metric"] for r in barred if r["status"] == "met"]
    held = [r for r in barred if _held_over_span(r)]
    other = [r for r in barred if r["status"] == "not judged" and not _held_over_span(r)]
    short = "cut short" if span.window.cut else "judged over less than the span asked"
    parts = [f"{len(met)} met" + (f" ({', '.join(met)})" if met else "")]
    not_met = [r for r in barred if r["status"] == "not met"]
    parts.append(f"{len(not_met)} not met" + (
        f" ({'; '.join(_outside_words(r) for r in not_met)})" if not_met else ""))
    if held:
        words = ", ".join(dict.fromkeys(_quantity_word(r["metric"]) for r in held))
        within = _span_s(span.window.t0_s, span.window.t1_s)
        parts.append(f"{len(held)} not judged as the run was {short}, though inside their "
                     f"bar over {within} ({words})")
    if other:  # their own reason: the span's shortfall is the lead's to say, once
        shortfall = span.window.shortfall()
        own = [{**r, "reason": next((c for c in _withheld(r, _number(r.get("value")), str(
            r.get("run_incomplete") or "")) if c != shortfall), r.get("reason"))} for r in other]
        parts.append(f"{len(other)} {_not_judged_named(own)}")
    by_design = [r for r in barred if r["status"] == "by design"]
    if by_design:
        parts.append(f"{len(by_design)} {by_design_text(by_design, bars=False)}")
    return f"of {len(barred)} bars: " + ", ".join(parts)


def verdict_headline(rows: Sequence[Mapping[str, Any]], metrics: Mapping[str, Any]) -> str:
    """The run's verdict in one sentence: the lead, the one count, each group named.

    The lead: ``every bar met`` only when every row with a bar is met (the rows the
    VSS mode does not follow by design set apart, :func:`by_design_text`) and the span
    asked was judged whole; ``one or more bars not met``; ``not every bar judged``
    (none missed, one or more not judged); ``no bar to judge by``. A span short of
    the one asked (:func:`judged_span`) leads instead: ``partly judged: 0-13.8 s of
    0-60 s; <why>; <after>``, then one tally of every bar (:func:`_partly_text`: met,
    not met, not judged as the run was cut short though inside its bar over the span
    judged, not judged for another reason). Else the count (:func:`counts_text`: met,
    not met, not followed by design, not judged, as the CLI's line and the verdict
    table name them), every row not met, not followed by design and not judged by
    name, and the span (``judged 0-60 s of 0-60 s``).
    """
    judged = [judge_row(r) for r in rows]
    counts = verdict_counts(judged)
    span = judged_span(judged, metrics)
    if span is not None and span.partly:
        return f"{span.headline}; {_partly_text(judged, span)}"
    named = [t for t in (not_met_text(judged), by_design_text(judged, bars=False),
                         not_judged_text(judged)) if t]
    if counts["not met"]:
        lead = "one or more bars not met"
    elif counts["not judged"]:
        lead = "not every bar judged"
    elif counts["met"]:  # and of the rest, those set apart are the host's own, not met
        lead = ("every bar met of the quantities followed" if counts["by design"]
                else "every bar met")
    else:
        lead = "no bar to judge by"
    return "; ".join([f"{lead}: {counts_text(judged)}", *named,
                      *([span.headline] if span else [])])


def by_design_text(rows: Sequence[Mapping[str, Any]], bars: bool = True,
                   outside_only: bool = False) -> str:
    """``not followed by design in pitch-angle following: alpha_error_max_deg 4.07 deg
    (outside the Part 60 bar 1.5); vt_error_max_fps 0.13 ft/s (inside its bar)`` ("" if
    no row is "by design").

    Every such row, judged again (:func:`judge_row`), named with its value and (with
    ``bars``) each bar it is outside, or "inside its bar" / "no bar"; without ``bars`` by
    its quantity alone (``alpha 4.07 deg, h-dot 18.7 ft/s``); with ``outside_only`` only
    those outside a bar. Rows set apart by different entries (the VSS mode's, the lateral
    law's: :func:`lateral_mode`) are one group each, in the order their first row comes.
    The reasons are :func:`by_design_reasons`'.
    """
    groups = by_design_groups(map(judge_row, rows))
    if outside_only:
        groups = {key: kept for key, group in groups.items() if (kept := [
            r for r in group if False in (r.get("passed_cal"), r.get("passed_part60"))])}
    return "; ".join(
        f"not followed by design in {mode_exceptions(key).title}: "
        + ("; ".join(_by_design_named(r, True) for r in group) if bars
           else _by_design_words(group))
        for key, group in groups.items())


def _inside(r: Mapping[str, Any]) -> bool:
    """A judged row inside a bar and outside none."""
    cells = [r.get(f"passed_{key}") for key in ("cal", "part60")]
    return True in cells and False not in cells


def _by_design_words(group: Sequence[Mapping[str, Any]]) -> str:
    """A headline's group: each quantity and value; those inside their bars said so, once
    for the group when every one is (``alpha 0.682 deg, gamma 0.681 deg, each inside its
    bar``), else each (so a reader never takes one inside for an exception missed)."""
    inside = [_inside(r) for r in group]
    if all(inside):
        return ", ".join(_by_design_named(r, False) for r in group) + ", each inside its bar"
    return ", ".join(_by_design_named(r, False) + (" (inside its bar)" if ok else "")
                     for r, ok in zip(group, inside, strict=True))


def _by_design_named(r: Mapping[str, Any], bars: bool) -> str:
    """One "by design" row in :func:`by_design_text`: its value and the bars it misses."""
    value = _number(r.get("value"))
    shown = "?" if value is None else f"{value:.3g}"
    if not bars:  # a headline's: the quantity and its value, the rest in the verdict table
        return f"{_quantity_word(r['metric'])} {shown} {r.get('unit', '')}"
    missed = [outside_text(r, key) for key in ("cal", "part60")
              if r.get(f"passed_{key}") is False]
    held = ", ".join(missed) or ("inside its bar" if _inside(r) else "no bar")
    return f"{r['metric']} {shown} {r.get('unit', '')} ({held})"


def by_design_reasons(rows: Sequence[Mapping[str, Any]]) -> list[tuple[str, str]]:
    """Why the "by design" rows are not followed: (title, reason) of each entry they name
    (the VSS mode's, the lateral law's), in the order their first row comes."""
    found = [mode_exceptions(k) for k in by_design_groups(map(judge_row, rows))]
    return [(e.title, e.reason) for e in found if e.reason]


def by_design_groups(judged: Iterable[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Judged rows (:func:`judge_row`) "by design", grouped by the entry that sets them
    apart (:func:`mode_exceptions`' key: the VSS mode's, the lateral law's), in the order
    their first row comes."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in judged:
        if r["status"] == "by design":
            groups.setdefault(str(r["by_design"]), []).append(r)
    return groups


def make_row(
    metric: str,
    value: float | None,
    unit: str,
    bar_cal: float | None = None,
    bar_part60: float | None = None,
    source_cal: str = "",
    source_part60: str = "",
    note: str = "",
    window: VerdictWindow | None = None,
    by_design: str = "",
) -> dict[str, Any]:
    """One verdict-table row; ``status`` "met" when the value is inside every bar given.

    Parameters
    ----------
    metric : str
        Metric name, unit in it (``theta_error_max_deg``, ``loc_dev_max_dots``).
    value : float or None
        The measured mismatch (absolute value compared; NaN treated as missing).
    unit : str
        Display unit.
    bar_cal, bar_part60 : float, optional
        Largest allowed value: CAL's achieved figure, Part 60's tolerance.
    source_cal, source_part60, note : str
        Where each bar comes from; a remark for the reader.
    window : VerdictWindow, optional
        The span the value was measured over beside the span asked for; a
        shortfall (:meth:`VerdictWindow.shortfall`) leaves a value inside its bars
        "not judged" (one outside them is "not met" all the same).
    by_design : str
        The VSS mode that does not follow this quantity by design
        (:data:`NOT_FOLLOWED_BY_DESIGN`), "" if it does: the row is then "by design",
        its bars and their pass/fail cells kept.

    Returns
    -------
    dict
        ``metric, value, unit, bar_cal, bar_part60, passed_cal, passed_part60,
        passed, status, reason, source_cal, source_part60, note`` and, with a
        window, ``window`` (:meth:`VerdictWindow.as_dict`). ``status`` is one of
        :data:`STATUSES`; ``passed`` is True (met), False (not met) or None (no
        bar, not judged); ``reason`` says why a row is not judged. Judged by
        :func:`judge_row`, as every row is again when outputs are written.
    """
    row: dict[str, Any] = {
        "metric": metric,
        "value": _finite_or_none(value),
        "unit": unit,
        "bar_cal": bar_cal,
        "bar_part60": bar_part60,
        # judge_row fills these in; here so that metrics.json lists them in this order
        "passed_cal": None,
        "passed_part60": None,
        "passed": None,
        "status": "",
        "reason": "",
        "source_cal": source_cal,
        "source_part60": source_part60,
        "note": note,
    }
    if by_design:
        row["by_design"] = by_design
    if window is not None:
        row["window"] = window.as_dict()
    return judge_row(row)


#: The reason of a row whose value is NaN or missing.
NAN_REASON = "NaN: no finite value"


def _number(value: Any) -> float | None:
    """``value`` as a finite float; None if it is none (NaN, missing, text, a bool, huge)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        return None
    try:
        f = float(value)
    except OverflowError:  # an int beyond the float range, e.g. from an edited history
        return None
    return f if math.isfinite(f) else None


def _withheld(row: Mapping[str, Any], value: float | None, failure: str) -> list[str]:
    """Why a row with a bar cannot be met, first cause first (empty: nothing withholds it).

    The order is what the reason names: the run stopped, then the span judged was
    short of the one asked (a safety-pilot trip among its causes), then the run ended
    inside (``window_cut``) or before (``window_not_flown``) the window the metric
    has (the ILS task's "outer marker to 200 ft"), or the VSS disengaged inside it
    (``window_disengaged``, the reason itself), then no value.
    """
    causes = [f"run incomplete ({failure})"] if failure else []
    window = row.get("window")
    if window is not None:
        w = VerdictWindow.from_dict(window) if isinstance(window, Mapping) else None
        short = "window gives no asked span" if w is None else w.shortfall()
        if short:
            causes.append(short)
    if row.get("window_cut"):  # the run ended inside the window the metric has
        causes.append(f"the run ended inside its {row['window_cut']} window")
    if row.get("window_disengaged"):  # the VSS let go inside it: the host's own after
        causes.append(str(row["window_disengaged"]))
    unflown = row.get("window_not_flown")
    if value is None and unflown:  # no value because the run never reached its window
        causes.append(f"not flown: the run ended before its {unflown} window")
    elif value is None:
        causes.append(NAN_REASON)
    for key in ("bar_cal", "bar_part60"):
        if row.get(key) is not None and _number(row[key]) is None:
            causes.append(f"{key} {row[key]!r} is not a finite number")
    return causes


def judge_row(row: Mapping[str, Any], failure: str | None = None) -> dict[str, Any]:
    """The row judged afresh from its value, bars and window: the one verdict of every output.

    A stored ``status``, ``passed``, ``passed_cal``, ``passed_part60`` or ``reason``
    is never trusted: each is worked out again. A value outside a bar is "not met";
    else a stopped run, a span short of the one asked (``window``,
    :meth:`VerdictWindow.as_dict`) or a NaN/missing value leaves it "not judged",
    ``reason`` naming the first of these; a row without a bar is "no bar".

    Parameters
    ----------
    row : mapping
        ``metric, value, bar_cal, bar_part60`` and optionally ``window`` and
        ``run_incomplete`` (the run's failure line, set by :func:`settle_rows`).
    failure : str, optional
        The run's failure line if it ended early; default the row's ``run_incomplete``.

    Returns
    -------
    dict
        A copy of ``row`` with ``status`` (one of :data:`STATUSES`), ``passed``
        (True met, False not met, None otherwise), ``passed_cal``, ``passed_part60``
        and ``reason``.
    """
    out = dict(row)
    failure = str(failure if failure is not None else row.get("run_incomplete") or "")
    if failure:  # kept on the row: judged again without the run at hand, it says the same
        out["run_incomplete"] = failure
    if FREQUENCY_VERDICT in row:
        return _judged_frequency(out, failure)
    if row.get("by_design"):
        by_design = _judged_by_design(dict(out), failure)
        if by_design is not None:
            return by_design
    if row.get("bar_cal") is None and row.get("bar_part60") is None:
        out.update(status="no bar", passed=None, passed_cal=None, passed_part60=None,
                   reason="")
        return out
    value = _number(row.get("value"))
    causes = _withheld(row, value, failure)
    judged = _bar_cells(row, value)
    if False in judged.values():  # a max can only grow: outside its bar over any span
        status, passed = "not met", False
    elif causes:
        status, passed = "not judged", None
        judged = dict.fromkeys(judged)  # no "pass" cell beside a verdict not given
    else:
        status, passed = "met", True
    out.update(status=status, passed=passed, passed_cal=judged["cal"],
               passed_part60=judged["part60"], reason=causes[0] if causes else "")
    return out


#: The key of a frequency-domain row (:func:`frequency_row`): the MUAD verdict of
#: ``vsim.analysis.freq.judge_muad``, True, False or None (not judged).
FREQUENCY_VERDICT = "muad_verdict"


def frequency_row(quantity: str, margin_left: float | None, verdict: bool | None,
                  why: str) -> dict[str, Any]:
    """A verdict row for one followed quantity's MUAD bar (docs/frequency.md).

    Counted, named and grouped with the time-domain rows (:func:`verdict_counts`,
    :func:`verdict_headline`, :func:`verdict_line`); judged again by :func:`judge_row`
    from its MUAD verdict, which only the frequency analysis of the history can
    work out again (a stopped run's is never met).

    Parameters
    ----------
    quantity : str
        The followed quantity as the analysis names it (``theta_deg``, ``p_deg_s``); the
        row is ``theta_muad``, ``p_muad``.
    margin_left : float or None
        The least share of the MUAD envelope's margin left over the band, fraction
        (1 a perfect match; shown as a percentage).
    verdict : bool or None
        True inside the bar, False outside, None not judged.
    why : str
        The analysis's reason, without a leading "not judged: ".
    """
    value = None if margin_left is None else 100.0 * margin_left
    return judge_row({
        "metric": f"{quantity.split('_')[0]}_muad", "value": _finite_or_none(value),
        "unit": "% MUAD margin left", "bar_cal": None, "bar_part60": None,
        "passed_cal": None, "passed_part60": None, "passed": None, "status": "",
        "reason": "", "source_cal": "", "source_part60": "",
        "note": "MIL-STD-1797A MUAD envelopes, models/muad.toml (the Frequency response "
                "section)",
        FREQUENCY_VERDICT: verdict, "muad_why": why.removeprefix("not judged: "),
    })


def _judged_frequency(out: dict[str, Any], failure: str) -> dict[str, Any]:
    """A frequency-domain row judged: outside MUAD is "not met" over any record; a stopped
    run or the analysis's "not judged" leaves it not judged; else "met"."""
    verdict = out.get(FREQUENCY_VERDICT)
    why = str(out.get("muad_why") or "")
    if verdict is False:
        status, passed, reason = "not met", False, ""
    elif failure:
        status, passed, reason = "not judged", None, f"run incomplete ({failure})"
    elif verdict is True:
        status, passed, reason = "met", True, ""
    else:
        status, passed, reason = "not judged", None, why or "no reason recorded"
    out.update(status=status, passed=passed, passed_cal=None, passed_part60=None,
               reason=reason)
    return out


def _bar_cells(row: Mapping[str, Any], value: float | None) -> dict[str, bool | None]:
    """Each bar's cell (``cal``, ``part60``): inside it, outside, or None (no bar or
    no value)."""
    cells: dict[str, bool | None] = {}
    for key in ("cal", "part60"):
        bar = _number(row.get(f"bar_{key}"))
        cells[key] = None if bar is None or value is None else bool(abs(value) <= bar)
    return cells


def _judged_by_design(out: dict[str, Any], failure: str) -> dict[str, Any] | None:
    """A row its VSS mode does not follow: "by design", each bar's cell still judged.

    None when the run cannot carry a verdict on it (a stop, a short span, no value)
    and no bar is already missed: it is then judged like any other row ("not
    judged", or "no bar"), never set aside as by design where nothing was measured;
    and None for a row with no bar at all: it stays "no bar", reported for information.
    """
    if out.get("bar_cal") is None and out.get("bar_part60") is None:
        return None
    value = _number(out.get("value"))
    causes = _withheld(out, value, failure)
    judged = _bar_cells(out, value)
    if causes and False not in judged.values():
        return None
    out.update(status="by design", passed=None, passed_cal=judged["cal"],
               passed_part60=judged["part60"], reason="")
    return out


def row_status(row: Mapping[str, Any], failure: str | None = None) -> str:
    """The row's status as :func:`judge_row` judges it (a stored one is not read)."""
    return str(judge_row(row, failure)["status"])


def settle_rows(rows: Iterable[Mapping[str, Any]], th: TimeHistory) -> list[dict[str, Any]]:
    """Every row judged (:func:`judge_row`) for the run ``th``; in a stopped run none is "met".

    Rows from other analyses (``meta.verdicts``, ``extra_rows``) are judged
    like the run's own. A stopped run's rows keep its failure line as
    ``run_incomplete``, so a row read back from ``metrics.json`` is judged the same.
    """
    failure = None if th.complete else (th.failure or "no reason recorded")
    out = []
    for r in rows:
        row = {k: v for k, v in r.items() if k != "run_incomplete"}
        if failure is not None:
            row["run_incomplete"] = failure
        out.append(judge_row(row))
    return out


def verdict_counts(rows: Iterable[Mapping[str, Any]]) -> dict[str, int]:
    """How many rows have each status (:func:`row_status`), keyed by :data:`STATUSES`."""
    counts = dict.fromkeys(STATUSES, 0)
    for r in rows:
        counts[row_status(r)] += 1
    return counts


def read_run_verdicts(run_dir: str | Path) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The verdict rows of a run folder's ``metrics.json``, judged again, and its metrics.

    The rows are ``verdicts`` and, for a sweep run, ``frequency_verdicts`` (the MUAD bars).

    Each row is judged (:func:`judge_row`) with the file's ``complete`` and
    ``failure``: a stopped run's rows are never met, whatever they say. Empty
    rows and metrics if the file is missing or holds none.
    """
    import json

    try:
        doc = json.loads((Path(run_dir) / "metrics.json").read_text())
    except (OSError, ValueError):
        return [], {}
    if not isinstance(doc, dict):
        return [], {}
    rows = doc.get("verdicts")
    metrics = doc.get("metrics") if isinstance(doc.get("metrics"), dict) else {}
    if not isinstance(rows, list):
        return [], metrics
    more = doc.get("frequency_verdicts")  # a sweep's MUAD bars, counted with the rest
    rows = rows + (more if isinstance(more, list) else [])
    failure = None if doc.get("complete") is not False else str(
        doc.get("failure") or "no reason recorded")
    return [judge_row(r, failure) for r in rows if isinstance(r, dict)], metrics


def read_verdict_rows(run_dir: str | Path) -> list[dict[str, Any]]:
    """The verdict rows of a run folder's ``metrics.json``, judged again (empty if none).

    As :func:`read_run_verdicts`, without the metrics.
    """
    return read_run_verdicts(run_dir)[0]


def _check_vsim_bar(path: Path, metric: str, spec: Mapping[str, Any]) -> None:
    """A ``vsim`` bar has its source and label, and stands in no real Part 60 bar's place."""
    if "vsim" not in spec:
        return
    if "part60" in spec:
        raise ConfigError(f"{path}: following.{metric}: both part60 and vsim; allowed: one")
    for key in ("vsim_source", "vsim_label"):
        if not spec.get(key):
            raise ConfigError(f"{path}: following.{metric}.vsim has no {key}")


def bar_name(row: Mapping[str, Any], key: str) -> str:
    """What a row's bar is called: ``CAL bar``, ``Part 60 bar``, or, for a bar vsim
    derived itself (the row's ``bar_part60_label``), that label (``vsim's bar, derived
    from Part 60 2.e.1``)."""
    if key == "cal":
        return "CAL bar"
    return str(row.get("bar_part60_label") or "Part 60 bar")


def bar_text(row: Mapping[str, Any], key: str) -> str:
    """``CAL bar 0.1 deg``, ``Part 60 bar 1.5 deg`` or ``vsim's bar, derived from Part 60
    2.e.1: 1.5 deg``: a row's bar with its name and the row's unit."""
    name = bar_name(row, key)
    sep = ": " if row.get("bar_part60_label") and key == "part60" else " "
    unit = f" {row['unit']}" if row.get("unit") else ""
    return f"{name}{sep}{row[f'bar_{key}']:g}{unit}"


def outside_text(row: Mapping[str, Any], key: str) -> str:
    """``outside the Part 60 bar 1.5 deg``, ``outside vsim's bar, derived from ...``: a
    row's missed bar after "outside" (:func:`_outside_phrase`)."""
    return _outside_phrase(bar_text(row, key))


def _outside_phrase(bars: str) -> str:
    """``outside the <bars>``, or ``outside vsim's ...``: a possessive takes no article."""
    return f"outside {bars}" if bars.startswith("vsim's") else f"outside the {bars}"


def _outside(row: Mapping[str, Any]) -> str:
    """``theta_error_max_deg 0.312 deg (CAL bar 0.1)``: a row outside its bar, and which."""
    bars = [bar_text(row, key) for key in ("cal", "part60")
            if row.get(f"passed_{key}") is False]
    value = _number(row.get("value"))
    shown = "?" if value is None else f"{value:.3g}"
    if FREQUENCY_VERDICT in row:  # its bar is the MUAD envelope's: the analysis says how
        shown = "?" if value is None else f"{value:.0f} %"
        return f"{row['metric']} {shown} margin left ({row.get('muad_why', '')})"
    return f"{row['metric']} {shown} {row.get('unit', '')} ({', '.join(bars)})"


def not_met_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """``not met: theta_error_max_deg 0.312 deg (CAL bar 0.1); ...`` ("" if none is).

    Every row outside its bar, judged again (:func:`judge_row`): a reader is told
    which, not how many.
    """
    out = [r for r in map(judge_row, rows) if r["status"] == "not met"]
    if not out:
        return ""
    return "not met: " + "; ".join(_outside(r) for r in out)


#: The groups every verdict is counted in, in the words every output uses (the CLI's
#: line, the report's banner and its table): :data:`STATUSES` by name, "no bar" left out.
GROUP_NAMES = {"met": "met", "not met": "not met", "by design": "not followed by design",
               "not judged": "not judged"}


def counts_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """``2 met, 1 not met, 5 not followed by design, 2 not judged``: the one count.

    Met and not met always; the other groups when they hold a row. Rows judged
    again (:func:`judge_row`); "no bar" rows are information, not verdicts.
    """
    counts = verdict_counts(rows)
    return ", ".join(f"{counts[k]} {name}" for k, name in GROUP_NAMES.items()
                     if counts[k] or k in ("met", "not met"))


def not_judged_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """``not judged: gs_dev_max_dots, loc_dev_max_dots (not flown: ...)`` ("" if none).

    Every row not judged, named, grouped by its reason (first seen first).
    """
    return _not_judged_named(list(map(judge_row, rows)))


def _not_judged_named(judged: Sequence[Mapping[str, Any]]) -> str:
    """:func:`not_judged_text` of rows judged already, by the ``reason`` they carry."""
    named: dict[str, list[str]] = {}
    for r in judged:
        if r["status"] == "not judged":
            named.setdefault(str(r["reason"] or "no reason recorded"), []).append(r["metric"])
    return "not judged: " + "; ".join(f"{', '.join(m)} ({why})" for why, m in named.items()) \
        if named else ""


def verdict_line(rows: Sequence[Mapping[str, Any]]) -> str:
    """``verdicts: 2 met, 1 not met, 5 not followed by design, 2 not judged; not met: ...``.

    The one count (:func:`counts_text`), then every row of each group but "met" named:
    outside its bar with the bar (:func:`not_met_text`), not followed by design with
    its value and bars (:func:`by_design_text`), not judged with its reason
    (:func:`not_judged_text`). The report's banner says the same (:func:`verdict_headline`).
    """
    judged = [judge_row(r) for r in rows]
    named = (not_met_text(judged), by_design_text(judged), not_judged_text(judged))
    return "; ".join([f"verdicts: {counts_text(judged)}", *(t for t in named if t)])


def verdicts(
    metrics: Mapping[str, float],
    case: str | None = None,
    tolerances: Mapping[str, Any] | None = None,
    window: VerdictWindow | None = None,
    mode: str | None = None,
    lateral: str | None = None,
) -> list[dict[str, Any]]:
    """Verdict rows for the following metrics that have an entry in the tolerances.

    Parameters
    ----------
    metrics : mapping
        From :func:`following_metrics` (window keys are not judged).
    case : {"step", "doublet", "general"}, optional
        The test input, which selects CAL's bar; None: no CAL bar applies.
    tolerances : mapping, optional
        From :func:`load_tolerances` (default: the shipped file).
    window : VerdictWindow, optional
        The engaged span the metrics cover beside the one asked for
        (:func:`verdict_window`); without it the span is not checked.
    mode : str, optional
        The run's VSS mode (:func:`vss_mode`; default :data:`DEFAULT_VSS_MODE`): the
        rows of the quantities it does not follow by design are marked ``by_design``.
    lateral : str, optional
        The lateral law's entry (:func:`lateral_mode`): the lateral rows it covers are
        marked ``by_design`` with it.

    Returns
    -------
    list of dict
        Rows as :func:`make_row`, in the order of the tolerances file; when the VSS
        disengaged before the run's end, each with ``value_after_disengage``, the
        metric over the disengaged samples after it (information, never judged).
    """
    if case is not None and case not in CASES:
        raise VsimError(f"unknown test case {case!r}; allowed: {', '.join(CASES)}")
    tol = tolerances if tolerances is not None else load_tolerances()
    exempts = [mode_exceptions(mode), *([mode_exceptions(lateral)] if lateral else [])]
    rows = []
    for metric, spec in tol["following"].items():
        if metric not in metrics:
            continue
        cal = spec.get("cal", {})
        bar_cal = cal.get(case) if case else None
        rows.append(
            make_row(
                metric,
                metrics[metric],
                spec["unit"],
                bar_cal=bar_cal,
                bar_part60=spec.get("part60", spec.get("vsim")),
                source_cal=spec.get("cal_source", {}).get(case, "") if bar_cal is not None else "",
                source_part60=spec.get("part60_source", spec.get("vsim_source", "")),
                note=spec.get("note", ""),
                window=window,
                by_design=next((e.mode for e in exempts if e.covers(metric)), ""),
            )
        )
        if "vsim" in spec:  # judged beside Part 60's, named as vsim's own
            rows[-1]["bar_part60_label"] = spec["vsim_label"]
        after = metrics.get(f"{AFTER_DISENGAGE}/{metric}")
        if after is not None:  # what the host flew once the VSS let go: shown, not judged
            rows[-1]["value_after_disengage"] = _finite_or_none(after)
    return rows


def all_passed(rows: Iterable[Mapping[str, Any]]) -> bool | None:
    """True if every row with a bar met it, False if any did not, else None.

    None: no row has a bar, or one could not be judged (NaN, a short window): that
    is no pass.
    """
    counts = verdict_counts(rows)
    if counts["not met"]:
        return False
    if counts["not judged"] or not counts["met"]:
        return None
    return True


def input_case(th: TimeHistory, case: str | None = None) -> str | None:
    """The test-input case: ``case`` if given, else ``meta.input_kind`` if it is a case.

    A run whose scripted inputs (``meta.inputs``) move no pitch channel
    (:data:`PITCH_CHANNELS`), a lateral figure run, is no case: CAL's bars are
    for elevator inputs.

    Parameters
    ----------
    th : TimeHistory
    case : str, optional
        Explicit choice (``step``, ``doublet``, ``general``).
    """
    if case is not None:
        if case not in CASES:
            raise VsimError(f"unknown test case {case!r}; allowed: {', '.join(CASES)}")
        return case
    kind = th.meta.input_kind
    inputs = th.meta.inputs
    if isinstance(inputs, Mapping) and inputs and not set(inputs) & set(PITCH_CHANNELS):
        # CAL's step and doublet bars are for elevator inputs (seed 001 Figs. 2-10); a wheel
        # step or a rudder doublet is not their case
        return None
    return kind if kind in CASES else None
