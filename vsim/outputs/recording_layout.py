"""The recording's default Viewer layout (a Rerun blueprint), stored in ``recording.rrd``.

The layout opens where the story is: every time-series view shows the engaged run
(first to last engaged sample; the whole run when nothing was engaged), its vertical
axis fitted to the data of that window, so the flare or a safety-pilot trip after the
disengage neither takes the view nor sets its scale. Each view plots one unit (deg,
deg/s, ft/s, in, lb, on/off, ...), its name saying which. The report text (verdicts,
the judged span, the configurations flown) is a tab of its own, and a run with a
sweep input has a Bode tab on the ``log10_w`` timeline.

The signals are stored as one entity (``/signals``) with one component per signal
(``host:theta_deg``, its archetype the group), so every row shares one time column;
each series of a view is a ``SeriesLines`` visualizer whose ``Scalars:scalars`` input
is mapped to that component (Rerun's component mappings, rerun-sdk 0.47).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vsim.core.history import TimeHistory
from vsim.core.labels import FIG11_QUANTITIES, LATERAL_QUANTITIES, VSS_LAWS
from vsim.core.memory import purge_native_heap_promptly
from vsim.core.units import split_unit

purge_native_heap_promptly()  # before this module's rerun import: each recording's leftovers

#: The timeline of the recording's time series, s from the start of the run.
TIMELINE = "sim_time"
#: The Bode data's timeline: ``round(1000 log10(w / 1 rad/s))`` (0 is 1 rad/s, 1000 10 rad/s).
FREQ_TIMELINE = "log10_w"
FREQ_TIMELINE_SCALE = 1000.0

GROUP_COLORS: dict[str, tuple[int, int, int]] = {
    "model": (31, 119, 180),
    "host": (214, 39, 40),
    "error": (44, 160, 44),
    "pilot": (148, 103, 189),
    "surfaces": (255, 127, 14),
    "vss": (127, 127, 127),
    "ils": (23, 190, 207),
    "gust": (140, 86, 75),
}
#: colours of the series of one view that share a group (matplotlib's tab10 order)
PALETTE: tuple[tuple[int, int, int], ...] = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207))

#: vertical-axis margin beyond the window's data, as a share of its span
Y_MARGIN = 0.08


def unit_of(name: str, values: np.ndarray | None = None) -> str:
    """The unit a signal is plotted in: from its name's suffix, else ``on/off`` for a
    flag (every finite value 0 or 1), ``0..1`` for a throttle, else its own name (a
    quantity of no known unit is never put on another's axis)."""
    unit = split_unit(name.rsplit("/", 1)[-1])[1]
    if unit:
        return unit
    if "throttle" in name:
        return "0..1"
    if values is not None:
        finite = values[np.isfinite(values)]
        if finite.size and np.all((finite == 0.0) | (finite == 1.0)):
            return "on/off"
    return name


#: The one entity every history signal is a component of (``/signals``, ``host:theta_deg``).
SIGNALS_ENTITY = "signals"


def split_name(name: str) -> tuple[str, str]:
    """(entity, component) of a signal: ``host/theta_deg`` -> ``signals``, ``host:theta_deg``.

    One entity for every signal, not one per group: each entity's chunk carries its own
    time column and a 16-byte row id per row, so the main job's eight groups cost
    0.33 MB more (1.93 against 1.60 MB of signals at 10 Hz), and every view of two groups
    a second entry in the layout. The group stays in the component's name and is its
    archetype, which the Viewer groups the components by.
    """
    group, _, quantity = name.partition("/")
    if not quantity:
        group, quantity = SIGNALS_ENTITY, name
    return SIGNALS_ENTITY, f"{group}:{quantity}"


def engaged_window(th: TimeHistory) -> tuple[float, float]:
    """First and last engaged sample, s; the whole run when none (or no ``vss/engaged``)."""
    t = th.t_s
    if not len(t):
        return 0.0, 0.0
    whole = (float(t[0]), float(t[-1]))
    if "vss/engaged" not in th:
        return whole
    on = np.flatnonzero(np.asarray(th["vss/engaged"]) > 0.5)
    if on.size == 0 or t[on[-1]] <= t[on[0]]:
        return whole
    return float(t[on[0]]), float(t[on[-1]])


def legend_label(name: str) -> str:
    """A legend entry in words: the quantity without its unit (the view's title has it),
    ``_cmd`` as "command" (a surface's other line its "position"), the model/host/error
    side kept: ``surfaces/elevator_cmd_deg`` -> ``elevator command``, ``error/theta_deg``
    -> ``error theta``."""
    group, _, quantity = name.rpartition("/")
    quantity = split_unit(quantity)[0]
    words = quantity.replace("_cmd", " command").replace("_", " ").strip()
    if group == "surfaces" and "command" not in words:
        return f"{words} position"
    return f"{group} {words}" if group in ("model", "host", "error") else words


@dataclass(frozen=True)
class Series:
    """One line of a view: a history signal, its legend label and colour."""

    name: str
    label: str
    color: tuple[int, int, int]


def y_range(th: TimeHistory, names: Iterable[str], window: tuple[float, float]
            ) -> tuple[float, float] | None:
    """The vertical range that shows ``names`` over ``window``, with a margin; None: no data."""
    keep = (th.t_s >= window[0]) & (th.t_s <= window[1])
    parts = [np.asarray(th[n])[keep] for n in names if n in th]
    vals = np.concatenate(parts) if parts else np.array([])
    vals = vals[np.isfinite(vals)]
    if not vals.size:
        return None
    lo, hi = float(vals.min()), float(vals.max())
    pad = Y_MARGIN * (hi - lo) if hi > lo else max(abs(hi) * Y_MARGIN, 1e-3)
    return lo - pad, hi + pad


class Layout:
    """Builds the views of one run's blueprint (the window and the signals it has)."""

    def __init__(self, th: TimeHistory, rrb: Any, rr: Any) -> None:
        self.th, self.rrb, self.rr = th, rrb, rr
        self.window = engaged_window(th)
        # a signal of one value over the run is drawn nowhere: it is one static value
        # in the recording (a gain, a trim knob left alone), and a flat line says no more
        self.have = {n for n in th.names
                     if not (len(th) > 1 and np.all(np.asarray(th[n]) == th[n][0]))}
        self.made: list[tuple[str, list[str]]] = []  # (title, signals) of each view, in order

    def series(self, names: Sequence[str], label: str | None = None) -> list[Series]:
        """The named signals the run has, coloured by group (or by order within one)."""
        got = [n for n in names if n in self.have]
        groups = {n.split("/", 1)[0] for n in got}
        out = []
        for i, n in enumerate(got):
            group, quantity = n.split("/", 1) if "/" in n else ("signals", n)
            color = (GROUP_COLORS.get(group, PALETTE[i % len(PALETTE)]) if len(groups) == len(got)
                     else PALETTE[i % len(PALETTE)])
            text = label or (group if len(groups) == len(got) > 1 else legend_label(n))
            out.append(Series(n, text, color))
        return out

    def view(self, title: str, lines: Sequence[Series], extra: Sequence[str] = ()) -> Any | None:
        """A time-series view of ``lines`` (one unit: the caller's), over the engaged window.

        ``extra`` are whole entities drawn as logged (the +/-1 dot lines)."""
        if not lines:
            return None
        from rerun.blueprint.encodings import ComponentSourceKind, VisualizerComponentMapping

        rr, rrb = self.rr, self.rrb
        overrides: dict[str, list[Any]] = {}
        for line in lines:
            entity, component = split_name(line.name)
            mapping = VisualizerComponentMapping(
                "Scalars:scalars", ComponentSourceKind.SourceComponent, source_component=component)
            overrides.setdefault(f"/{entity}", []).append(
                rr.SeriesLines(names=line.label, colors=line.color).visualizer(
                    mappings=[mapping]))
        t0, t1 = self.window
        kwargs: dict[str, Any] = {}
        names = [line.name for line in lines]
        self.made.append((title, names))
        span = y_range(self.th, names, self.window)
        whole = y_range(self.th, names, (-np.inf, np.inf))
        # only where the rest of the run would take the scale: each property is a
        # blueprint entity of its own (a few kB in the file)
        if span is not None and whole is not None and (
                whole[1] - whole[0] > (1.0 + 2.0 * Y_MARGIN) * (span[1] - span[0])):
            kwargs["axis_y"] = rrb.ScalarAxis(range=span, zoom_lock=False)
        # always, the whole run included: without a range a Viewer 0.47 opens a view on
        # the last ~50 s before the time cursor (seen in the web Viewer, 120 s run)
        if t1 > t0:
            kwargs["axis_x"] = rrb.TimeAxis(view_range=rr.TimeRange(
                start=rrb.TimeRangeBoundary.absolute(seconds=t0),
                end=rrb.TimeRangeBoundary.absolute(seconds=t1)), link="Independent",
                zoom_lock=False)
        return rrb.TimeSeriesView(origin="/", contents=[*overrides, *extra], name=title,
                                  overrides=overrides, **kwargs)

    def by_unit(self, title: str, names: Sequence[str]) -> list[Any]:
        """One view per unit of ``names`` (the run's), titled ``title: unit``."""
        units: dict[str, list[str]] = {}
        for n in names:
            if n in self.have:
                units.setdefault(unit_of(n, np.asarray(self.th[n])), []).append(n)
        views = [self.view(f"{title} ({unit})", self.series(group))
                 for unit, group in units.items()]
        return [v for v in views if v is not None]


def blueprint(th: TimeHistory, *, report: bool = False, bode: Sequence[str] = (),
              layout: list[Layout] | None = None) -> Any:
    """The default Viewer layout: pitch following first, the report text, lateral,
    controls, ILS, the Bode data of a sweep run, 3D. Only tabs whose signals exist.

    Parameters
    ----------
    th : TimeHistory
        The run (decimated as recorded: the layout reads its names, values and window).
    report : bool
        Whether the recording has the ``/report`` text document (its tab).
    bode : sequence of str
        The followed quantities with Bode data under ``/freq/<quantity>``.
    layout : list, optional
        Out: the :class:`Layout` used is appended (its ``made`` lists every view).
    """
    import rerun as rr
    import rerun.blueprint as rrb

    lay = Layout(th, rrb, rr)
    if layout is not None:
        layout.append(lay)
    tabs: list[Any] = []
    tabs += _pitch_tab(lay)
    if report:
        tabs.append(rrb.TextDocumentView(origin="/report", name="Report"))
    tabs += _lateral_tab(lay)
    tabs += _controls_tab(lay)
    tabs += _ils_tab(lay)
    if bode:
        tabs.append(_bode_tab(lay, bode))
    if {"world/north_ft", "world/east_ft", "world/h_ft"} <= set(lay.th.names):
        tabs.append(rrb.Spatial3DView(origin="/world", name="3D approach"))
    t0, t1 = lay.window
    from rerun.encodings import AbsoluteTimeRange, TimeInt

    panel = rrb.TimePanel(timeline=TIMELINE, time_selection=AbsoluteTimeRange(
        TimeInt(seconds=t0), TimeInt(seconds=t1))) if t1 > t0 else None
    parts = [rrb.Tabs(*tabs, active_tab=0)] if tabs else []
    if panel is not None:
        parts.append(panel)
    return rrb.Blueprint(*parts, collapse_panels=False)


def _keep(views: Iterable[Any | None]) -> list[Any]:
    return [v for v in views if v is not None]


#: The Fig. 11 quantities: (title, quantity, unit), model vs host in one view. Their
#: errors (``error/alpha_deg``, ...) get no view: pitch following does not hold these
#: (seed 001 Fig. 11), so the gap is plain between the two lines, and each view costs
#: the file 12 kB and each line 6.5 kB (the metrics give the errors' peaks).
FIG11 = FIG11_QUANTITIES


def _pitch_tab(lay: Layout) -> list[Any]:
    """Pitch following (theta, q, their errors, the elevator) beside the Fig. 11
    quantities."""
    pair = ("model/{}", "host/{}")
    pitch = _keep([
        lay.view("theta: model vs host (deg)", lay.series([p.format("theta_deg") for p in pair])),
        lay.view("theta error, model - host (deg)", lay.series(["error/theta_deg"])),
        # the error is model q less the host's Euler pitch rate (vsim.sim.runner)
        lay.view("pitch rate: model q, host q and theta-dot (deg/s)",
                 lay.series(["model/q_deg_s", "host/q_deg_s", "host/theta_dot_deg_s"])),
        lay.view("q error, model q - host theta-dot (deg/s)", lay.series(["error/q_deg_s"])),
        lay.view("elevator: command and position (deg)",
                 lay.series(["surfaces/elevator_cmd_deg", "surfaces/elevator_deg"])),
    ])
    fig11 = _keep([lay.view(f"{label} ({unit})", lay.series([p.format(q) for p in pair]))
                   for label, q, unit in FIG11])
    if not (pitch or fig11):
        return []
    rrb = lay.rrb
    cols = [rrb.Vertical(*pitch, name="pitch following")] if pitch else []
    if fig11:
        cols.append(rrb.Vertical(*fig11, name="Fig. 11 quantities"))
    return [rrb.Horizontal(*cols, name="Pitch following")]


def _lateral_tab(lay: Layout) -> list[Any]:
    """beta, p, r and phi: model and host in one view, the error in the next (same unit);
    the turbulence (``gust/``: side gust, ft/s; roll and yaw gust rates, deg/s)."""
    views = []
    for label, q, unit, _ in LATERAL_QUANTITIES:
        views.append(lay.view(f"{label}: model vs host ({unit})",
                              lay.series([f"model/{q}", f"host/{q}"])))
        views.append(lay.view(f"{label} error ({unit})", lay.series([f"error/{q}"])))
    views = _keep(views)
    views += lay.by_unit("turbulence", [n for n in lay.th.names if n.startswith("gust/")])
    return [lay.rrb.Grid(*views, name="Lateral")] if views else []


def vss_part(name: str) -> str:
    """The view family of a ``vss/`` signal: the report's Control activity panel it is
    drawn in (:data:`vsim.core.labels.VSS_LAWS`), else the law or part its name says (the
    sensors, the saturation flags, the host's throttle and the thrust's pull)."""
    for family, _, names in VSS_LAWS:
        if name in names:
            return f"VSS {family}"
    quantity = name.split("/", 1)[-1]
    if "model" in quantity:
        return "VSS model surfaces"
    if quantity.endswith(("_sensed_deg", "_sensed_deg_s")):
        return "VSS sensed"
    if quantity.startswith("elevator_"):
        return "VSS pitch law"
    if quantity.startswith("dlc_"):
        return "VSS direct-lift law"
    if quantity.startswith(("aileron_", "rudder_")):
        return "VSS lateral law"
    if "throttle" in quantity or "thrust" in quantity:
        return "VSS throttle law"
    return "VSS"


def _controls_tab(lay: Layout) -> list[Any]:
    """The pilot's inceptors apart from its attitude and path commands (``_cmd``), the
    surfaces, the VSS by law, one view per unit; the events log.

    The gains (``vss/k_*``) are constant over a run and each of its own unit: they are in
    the data and the ``vsim`` properties, not drawn."""
    th = lay.th
    pilot = [n for n in th.names if n.startswith("pilot/")]
    commands = [n for n in pilot if "_cmd" in n]
    views = lay.by_unit("pilot", [n for n in pilot if n not in commands])
    views += lay.by_unit("pilot commands", commands)
    views += _keep([
        lay.view("aileron: command and position (deg)",
                 lay.series(["surfaces/aileron_cmd_deg", "surfaces/aileron_deg"])),
        lay.view("rudder: command and position (deg)",
                 lay.series(["surfaces/rudder_cmd_deg", "surfaces/rudder_deg"]))])
    parts: dict[str, list[str]] = {}
    for n in th.names:
        if n.startswith("vss/") and not n.startswith("vss/k_"):
            parts.setdefault(vss_part(n), []).append(n)
    for title, names in parts.items():
        views += lay.by_unit(title, names)
    if any(n.startswith(("vss/", "ils/")) for n in lay.have) or th.events or not th.complete:
        views.append(lay.rrb.TextLogView(
            origin="/", contents=["/vss/events/**", "/ils/events/**"], name="events"))
    return [lay.rrb.Grid(*views, name="Controls and VSS")] if views else []


def _ils_tab(lay: Layout) -> list[Any]:
    """The needles together with their limits (dots), then one view per other ``ils/``
    signal (its unit in the name)."""
    ils = [n for n in lay.th.names if n.startswith("ils/") and n in lay.have]
    # the CG's height above the ground (the 3D view draws the rest of world/)
    ils += [n for n in ("world/h_agl_ft",) if n in lay.have]
    dots = [n for n in ils if n.endswith("_dots")]
    views = [lay.view("deviations (dots)", lay.series(dots), ["/ils/limits/**"])] if dots else []
    for n in (n for n in ils if n not in dots):
        unit = unit_of(n, np.asarray(lay.th[n]))
        title = legend_label(n) + (f" ({unit})" if unit != n else "")  # words, unit apart
        views.append(lay.view(title, lay.series([n])))
    views = _keep(views)
    return [lay.rrb.Grid(*views, name="ILS")] if views else []


def _bode_tab(lay: Layout, quantities: Sequence[str]) -> Any:
    """Per followed quantity: gain (dB) and phase (deg) of host and model, the mismatch with
    the MUAD bounds, the coherence; on the ``log10_w`` timeline (1000 log10 w)."""
    import rerun.blueprint as rrb
    from rerun.blueprint.encodings import ComponentSourceKind, VisualizerComponentMapping

    rr = lay.rr

    def view(title: str, entity: str, parts: Sequence[tuple[str, str, tuple[int, int, int]]]
             ) -> Any:
        overrides: dict[str, list[Any]] = {}
        for ent, comp, color in parts:
            label = comp.split(":", 1)[1]
            mapping = VisualizerComponentMapping(
                "Scalars:scalars", ComponentSourceKind.SourceComponent, source_component=comp)
            overrides.setdefault(ent, []).append(
                rr.SeriesLines(names=label, colors=color).visualizer(
                    mappings=[mapping]))
        return rrb.TimeSeriesView(origin="/", contents=list(overrides), name=title,
                                  overrides=overrides)

    red, blue, black, green = (214, 39, 40), (31, 119, 180), (20, 20, 20), (44, 160, 44)
    cols = []
    for q in quantities:
        e, env = f"/freq/{q}", "/freq/muad"
        cols.append(rrb.Vertical(
            view(f"{q}: gain over the input (dB)", e,
                 [(e, "freq:host_gain_db", red), (e, "freq:model_gain_db", blue)]),
            view(f"{q}: phase over the input (deg)", e,
                 [(e, "freq:host_phase_deg", red), (e, "freq:model_phase_deg", blue)]),
            view(f"{q}: mismatch gain, host/model (dB)", e,
                 [(e, "freq:mismatch_gain_db", black), (env, "freq:gain_upper_db", green),
                  (env, "freq:gain_lower_db", green)]),
            view(f"{q}: mismatch phase (deg)", e,
                 [(e, "freq:mismatch_phase_deg", black), (env, "freq:phase_upper_deg", green),
                  (env, "freq:phase_lower_deg", green)]),
            view(f"{q}: coherence (0..1)", e,
                 [(e, "freq:coherence", black), (env, "freq:coherence_min", green)]),
            name=q))
    return rrb.Horizontal(*cols, name=f"Bode (timeline {FREQ_TIMELINE})")
