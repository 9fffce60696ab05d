"""Self-contained HTML error report of one run: ``DIR/report.html``.

The verdict table comes first, then the figures an engineer expects from
seed 001: theta_m and theta_a overlaid with the error trace beneath
(Figures 2-10), alpha, gamma, h-dot, n_z and V of model and host (Figure 11),
sideslip, roll and yaw rate responses (Figures 15-19), the ILS deviations
against the +/-1 dot lines, and control activity. A section appears only when
its signals are in the history. Figures are matplotlib's, written as inline
SVG (vsim.core.figures.figure_html), so the file can be mailed or archived alone.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import html
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from vsim import __version__
from vsim.core.errors import VsimError
from vsim.core.figures import FIGURE_CSS, figure_html, legend_above, new_figure, svg_settings
from vsim.core.history import Event, TimeHistory
from vsim.core.labels import (
    FIG11_QUANTITIES,
    LATERAL_QUANTITIES,
    UNITS,
    VSS_LAWS,
    name_and_unit,
    readable,
    significant,
    split_unit,
)
from vsim.core.run_meta import DESIGNED_AT_START, RunMeta
from vsim.core.runfolder import REPORT_FILE, write_bytes_whole, written_whole

MODEL_STYLE = {"color": "#1f77b4", "lw": 1.4, "label": "model (C-5A computer)"}
#: the legend's name of each model airplane (``meta.long_model``, ``meta.lat_model``)
MODEL_NAMES = {"c5a": "C-5A", "ryan92": "Ryan 92"}
HOST_STYLE = {"color": "#d62728", "lw": 1.1, "ls": "--", "label": "host (airplane)"}
ERROR_STYLE = {"color": "#2ca02c", "lw": 1.1}

_FIG11 = tuple((q, f"{label}, {unit}") for label, q, unit in FIG11_QUANTITIES)
_LATERAL = tuple((q, f"{label}, {unit}", figs) for label, q, unit, figs in LATERAL_QUANTITIES)
DOTS_SHOWN = 3.0  # deviation plots span +/-3 dots: the 2-dot indicator and a margin
#: A bar is drawn to scale beside a trace when the trace reaches within this factor of
#: it; further off, drawn so it would flatten the trace: its value is written instead.
BAR_DRAWN_WITHIN = 5.0
_SURFACES = (("elevator", "elevator"), ("aileron", "aileron"), ("rudder", "rudder"),
             ("dlc", "direct-lift flap"), ("side_force", "side-force panels"),
             ("speed_brake", "drag petals"))
#: six_dof's force controls: their surface in the history, their servo in the design
#: (the drag petals' is the design's ``speed_brake``, beside ``force_servos``)
_FORCE_SERVOS = {"dlc": "dlc", "side_force": "sideforce", "speed_brake": "speed_brake"}

# Parameter labels of seed 001 Table I, in its row order.
TABLE_I_LABELS = (
    ("zeta_d", "zeta_d"),
    ("omega_nd_rad_s", "omega_nd, rad/s"),
    ("omega_d_rad_s", "omega_d, rad/s"),
    ("f_d_cps", "f, c/s"),
    ("period_d_s", "T, s"),
    ("tau_r_s", "tau_R, s"),
    ("tau_s_s", "tau_S, s"),
    ("t2_spiral_s", "time to double T2s, s"),
    ("phi_beta_ratio", "|phi/beta|"),
    ("phi_beta_phase_deg", "angle(phi/beta), deg"),
    ("zeta_phi", "zeta_phi"),
    ("omega_phi_over_omega_d", "omega_phi/omega_d"),
    ("pb2u_max", "(pb/2u)max (Table III)"),
)


# ---------------------------------------------------------------- figures


@contextlib.contextmanager
def _collector_held() -> Iterator[None]:
    """Keep the cyclic garbage collector off while figures are built; then free them.

    A figure is tens of thousands of objects in reference cycles, alive while it
    is built, so automatic collections promote them to the oldest generation,
    where only a full collection (of every object in the process: about 0.1 s
    after a run) frees them. Collecting the two young generations once at the
    end frees them for about a third of that. Another thread finishing its own
    hold first turns collection back on early: slower, never wrong. Inside a caller's
    own hold (the collector already off: the recording's child, until it has
    answered) it leaves the collection to the caller.
    """
    was_on = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_on:
            gc.enable()
            gc.collect(1)


def thin_for_plot(
    t: np.ndarray, y: np.ndarray, max_points: int = 2000
) -> tuple[np.ndarray, np.ndarray]:
    """Fewer points, same picture: the min and max of each bin, in time order.

    A 950-pixel-wide plot of 43,200 samples draws the same envelope from 2,000
    points (two a pixel column); peaks are kept exactly (the error maxima the
    verdicts quote stay visible).

    Parameters
    ----------
    t, y : ndarray, shape (n,)
        Times (s) and values.
    max_points : int
        Upper bound on the points returned.
    """
    n = len(t)
    if n <= max_points:
        return t, y
    k = int(math.ceil(n / (max_points // 2)))
    m = n // k * k
    tb, yb = t[:m].reshape(-1, k), y[:m].reshape(-1, k)
    lo = np.argmin(np.where(np.isnan(yb), np.inf, yb), axis=1)
    hi = np.argmax(np.where(np.isnan(yb), -np.inf, yb), axis=1)
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    rows = np.arange(tb.shape[0])
    idx = np.column_stack([first, second])
    t_out = tb[rows[:, None], idx].ravel()
    y_out = yb[rows[:, None], idx].ravel()
    return np.concatenate([t_out, t[m:]]), np.concatenate([y_out, y[m:]])


#: Points a trace of the full run keeps while its figure is laid out (:func:`thin_for_plot`):
#: two a pixel column of the widest panel (8.6 in at 100 dpi); :func:`fit_to_pixels` then
#: cuts every trace to its own panel's columns.
PLOT_POINTS = 1800


def _plot(ax: Any, t: np.ndarray, y: np.ndarray, **style: Any) -> None:
    """``y`` over ``t``, thinned; the line keeps the full samples for a zoom beside it."""
    y = np.asarray(y, dtype=float)
    (line,) = ax.plot(*thin_for_plot(t, y, PLOT_POINTS), **style)
    line.vsim_full = (t, y)  # what _add_zoom draws again, every sample of its window


def fit_to_pixels(fig: Any, dpi: float) -> None:
    """Each trace cut to what its panel's pixels show: a min and a max a pixel column.

    The rule: a panel ``w`` inches wide at ``dpi`` has ``ceil(w dpi)`` pixel columns;
    a trace keeps the samples inside the panel's time limits (and one either side, so
    the line still runs to the frame), thinned by :func:`thin_for_plot` to two points
    a column: bins of equal sample count, none wider than a column, each drawn by
    its smallest and largest sample in time order. Every peak (the error maxima the
    verdicts quote) is a vertex of the drawn line, exactly; within a column the line
    spans the same pixels as every sample would. For the report's SVG ``dpi`` is the
    figure's own (100: the page shows a 9.5 in figure about 950 CSS pixels wide), for
    an exported PNG its resolution. The main job's report: 1.25 MB to 1.10 MB.
    """
    width_in = fig.get_figwidth()
    cut: list[tuple[Any, np.ndarray, np.ndarray, float, float]] = []  # to simplify
    for ax in fig.axes:
        columns = int(math.ceil(ax.get_position().width * width_in * dpi))
        x0, x1 = sorted(ax.get_xlim())
        for line in ax.get_lines():
            full = getattr(line, "vsim_full", None)
            if full is None or columns < 1:
                continue
            t, y = full
            inside = np.flatnonzero((t >= x0) & (t <= x1))
            if not inside.size:
                continue
            lo, hi = max(inside[0] - 1, 0), min(inside[-1] + 2, len(t))
            tt, yy = thin_for_plot(t[lo:hi], y[lo:hi], 2 * columns)
            px_per_s = columns / (x1 - x0) if x1 > x0 else 0.0
            y0, y1 = sorted(ax.get_ylim())
            rows = ax.get_position().height * fig.get_figheight() * dpi
            px_per_unit = rows / (y1 - y0) if y1 > y0 else 0.0
            if px_per_s > 0 and px_per_unit > 0 and np.isfinite(yy).all():
                cut.append((line, tt, yy, px_per_s, px_per_unit))
            else:
                line.set_data(tt, yy)
    kept = simplified_together([(tt * sx, yy * sy) for _, tt, yy, sx, sy in cut], SIMPLIFY_PX)
    for (line, tt, yy, _, _), k in zip(cut, kept, strict=True):
        line.set_data(tt[k], yy[k])


def unlabelled_x_axes_as_lines(fig: Any) -> None:
    """Every x axis that shows no tick labels drawn as two lines: its tick marks and grid.

    In a stack sharing time only the bottom panel labels its ticks, yet matplotlib builds
    every panel's x ticks as artists (a Tick is five, the costliest thing a figure makes:
    four fifths of the report's drawing time). Such an axis is hidden and the same marks
    drawn instead as one line of tick markers and one line of grid segments, in the
    ticks' own style, at the ticks' places: the same picture (the Agg pixels of the
    report's figures equal to antialiasing, tests/test_report.py), for the main job's
    report 0.6 s less of SVG writing. Call it once the limits are final.
    """
    for ax in fig.axes:
        axis = ax.xaxis
        p = axis.get_tick_params(which="major")
        if (not axis.get_visible() or p.get("labelbottom", True) or p.get("labeltop")
                or p.get("top") or len(axis.get_minorticklocs()) or axis.label.get_text()):
            continue
        lo, hi = sorted(axis.get_view_interval())
        slack = 1e-9 * max(hi - lo, 1e-300)
        locs = np.asarray([x for x in axis.get_majorticklocs() if lo - slack <= x <= hi + slack])
        tick = axis.get_major_ticks(1)[0]  # the style every tick of this axis copies
        mark, grid = tick.tick1line, tick.gridline
        z = axis.get_zorder()  # drawn where the axis was: under the traces, grid first
        if p.get("gridOn") and locs.size:
            xs = np.repeat(locs, 3)
            xs[2::3] = np.nan
            ys = np.tile([0.0, 1.0, np.nan], locs.size)
            ax.add_line(type(grid)(
                xs, ys, transform=ax.get_xaxis_transform(which="grid"), color=grid.get_color(),
                lw=grid.get_linewidth(), ls=grid.get_linestyle(), alpha=grid.get_alpha(),
                zorder=z))
        if p.get("bottom", True) and mark.get_visible() and locs.size:
            ax.add_line(type(mark)(
                locs, np.zeros(locs.size), transform=ax.get_xaxis_transform(which="tick1"),
                ls="none", marker=mark.get_marker(), ms=mark.get_markersize(),
                mew=mark.get_markeredgewidth(), mec=mark.get_markeredgecolor(),
                color=mark.get_color(), zorder=z, clip_on=False))
        axis.set_visible(False)


#: How far, in pixels, a vertex left out may lie from the line drawn (:func:`simplified`).
SIMPLIFY_PX = 0.2


def simplified(x: np.ndarray, y: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the vertices of a polyline that draws within ``tol`` of ``(x, y)``.

    Douglas-Peucker: a segment keeps the vertex farthest from it (vertically, which is
    never less than the perpendicular distance; the first such) while that is over
    ``tol``. The first and last vertex and the largest and smallest ``y`` are always
    kept, so a peak is drawn where it is, exactly.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Vertices in pixels (``x`` increasing), finite.
    tol : float
        Pixels.
    """
    return simplified_together([(x, y)], tol)[0]


def simplified_together(lines: Sequence[tuple[np.ndarray, np.ndarray]], tol: float
                        ) -> list[np.ndarray]:
    """:func:`simplified` of each polyline, every line's segments of a level split at once.

    The segments of one line, and of different lines, split independently, so each
    line keeps the vertices it keeps alone; what is shared is numpy's per-call cost,
    paid once a level for a whole figure instead of once a level a line (the lines of
    the main job's figures need up to 40 levels). :func:`fit_to_pixels` of its five
    figures at 340 s (118 lines, 98,703 vertices): 110 ms line by line, 46 ms a figure
    at a time (at 100 s, 79 and 35 ms).
    """
    sizes = [len(x) for x, _ in lines]
    ends = np.cumsum(sizes)
    if not lines or not ends[-1]:
        return [np.arange(n) for n in sizes]
    x = np.concatenate([np.asarray(x, dtype=float) for x, _ in lines])
    y = np.concatenate([np.asarray(y, dtype=float) for _, y in lines])
    keep = np.zeros(len(x), dtype=bool)
    for start, (_, part) in zip(ends - sizes, lines, strict=True):
        if len(part):
            keep[[start, start + len(part) - 1, start + int(np.argmax(part)),
                  start + int(np.argmin(part))]] = True
    _split_levels(x, y, keep, tol)
    return [np.flatnonzero(keep[e - n:e]) for n, e in zip(sizes, ends, strict=True)]


def _split_levels(x: np.ndarray, y: np.ndarray, keep: np.ndarray, tol: float) -> None:
    """Mark in ``keep`` the vertices Douglas-Peucker adds between those already kept.

    Each level, every vertex not yet kept is measured against its segment (the kept
    vertices ``a`` before and ``b`` after it), and each segment whose farthest vertex
    is over ``tol`` keeps that vertex; only the vertices of the segments split go on.
    """
    kept = np.flatnonzero(keep)
    act = np.flatnonzero(~keep)
    seg = np.searchsorted(kept, act, side="right") - 1
    a, b = kept[seg], kept[seg + 1]
    while act.size:
        span = x[b] - x[a]
        frac = np.divide(x[act] - x[a], span, out=np.zeros(act.size), where=span > 0)
        dev = np.abs(y[act] - (y[a] + frac * (y[b] - y[a])))
        starts = np.r_[True, a[1:] != a[:-1]]  # a segment's vertices are contiguous
        gid = np.cumsum(starts) - 1
        worst = np.maximum.reduceat(dev, np.flatnonzero(starts))
        split = worst > tol
        if not split.any():
            return
        on = split[gid]
        hit = np.flatnonzero(on & (dev == worst[gid]))
        first = hit[np.r_[True, gid[hit[1:]] != gid[hit[:-1]]]]  # each segment's first
        keep[act[first]] = True
        at = np.zeros(len(worst), dtype=act.dtype)
        at[gid[first]] = act[first]
        m = at[gid]
        go = on & (act != m)
        act, a, b, m = act[go], a[go], b[go], m[go]
        right = act > m
        a, b = np.where(right, m, a), np.where(right, b, m)


def _words(name: str) -> str:
    """A signal's words without its unit (the panel's label gives it): ``elevator command``."""
    return readable(name).rsplit(", ", 1)[0] if split_unit(name.rsplit("/", 1)[-1])[1] \
        else readable(name)


def _ylabel(ax: Any, text: str, fontsize: float = 8) -> None:
    """A panel's label, broken onto two lines when longer than the panel is tall."""
    import textwrap

    ax.set_ylabel("\n".join(textwrap.wrap(text, 18)) if len(text) > 22 else text,
                  fontsize=fontsize)


#: The dashed line a signal is read against: its command, its beam, what the airplane flew.
REFERENCE_STYLE = {"color": "0.35", "lw": 0.9, "ls": "--"}


def _against(ax: Any, t: np.ndarray, y: np.ndarray, y_ref: np.ndarray, labels: tuple[str, str],
             style: Mapping[str, Any], ref_style: Mapping[str, Any] = REFERENCE_STYLE,
             fontsize: float = 8) -> None:
    """``y`` and the reference it is read against, each labelled, and their legend."""
    _plot(ax, t, y, label=labels[0], **style)
    _plot(ax, t, y_ref, label=labels[1], **ref_style)
    legend_above(ax, fontsize)


#: A run longer than this gets a zoomed window beside its overlays, s.
ZOOM_AFTER_S = 60.0
#: The zoomed window's width, s.
ZOOM_WIDTH_S = 20.0


def zoom_window(th: TimeHistory, quantity: str = "theta_deg"
                ) -> tuple[float, float] | None:
    """The span a long run's overlays are shown again beside themselves, s (None if short).

    :data:`ZOOM_WIDTH_S` around the largest error of ``quantity`` (``model/`` less
    ``host/``; theta for the longitudinal figures, bank for the lateral one) while
    engaged (where the emulation was worst on the figure's axis), kept inside the
    engaged span; a run without that error, the window around the middle of its
    engaged span.
    """
    err = None
    if f"model/{quantity}" in th and f"host/{quantity}" in th:
        err = np.asarray(th[f"model/{quantity}"]) - np.asarray(th[f"host/{quantity}"])
    return window_at_largest(th, err)


def window_at_largest(th: TimeHistory, value: np.ndarray | None,
                      where: np.ndarray | None = None) -> tuple[float, float] | None:
    """:data:`ZOOM_WIDTH_S` around the largest engaged ``|value|``, s (None if the run is short).

    Only the samples that are engaged and ``where`` (all of them when None) compete;
    the window is then kept inside their span (a zoom titled for the graded window
    stays inside it, as far as it is 20 s long). Without a finite such sample (``value``
    None), the window around the middle of the engaged span.
    """
    t = th.t_s
    if len(t) < 2 or t[-1] - t[0] <= ZOOM_AFTER_S:
        return None
    engaged = _engaged(th).copy()
    if not engaged.any():
        engaged[:] = True
    competing = engaged if where is None else engaged & where
    span = competing if competing.any() else engaged
    lo, hi = float(t[span][0]), float(t[span][-1])
    center = 0.5 * (lo + hi)
    if value is not None:
        size = np.abs(np.asarray(value, dtype=float))
        pick = competing & np.isfinite(size)
        if pick.any():
            center = float(t[int(np.argmax(np.where(pick, size, -1.0)))])
    half = 0.5 * min(ZOOM_WIDTH_S, hi - lo) if hi > lo else 0.5 * ZOOM_WIDTH_S
    center = min(max(center, lo + half), hi - half) if hi - lo >= 2 * half else center
    return center - half, center + half


#: The share of a panel's width its full-run trace keeps when a zoom sits beside it.
ZOOM_FULL_SHARE = 0.70
#: A zoom's title is wrapped at this many characters: wider, it runs off the figure.
ZOOM_TITLE_CHARS = 42


def _add_zoom(fig: Any, axes: Sequence[Any], th: TimeHistory,
              window: tuple[float, float] | None, why: str = "largest engaged theta error",
              only: Sequence[bool] | None = None) -> list[Any]:
    """Each panel's traces again over ``window``, in a column beside it, every sample drawn.

    The full run keeps :data:`ZOOM_FULL_SHARE` of the width; the window is outlined on
    it. The column's title gives the window and ``why`` it was chosen. With ``only``
    (a flag a panel) just the flagged panels get a zoom, every panel the narrower
    width (their time axes stay one above another): a figure of many single traces
    zooms its overlays, not each trace, at a fifth of the bytes a zoom costs (the main
    job's control activity: 6.7 kB each). Returns the zoom axes, one a zoomed panel
    (none when ``window`` is None).
    """
    if window is None:
        return []
    import textwrap

    t0, t1 = window
    zooms = []
    for ax, zoomed in zip(axes, only if only is not None else [True] * len(axes), strict=True):
        pos = ax.get_position()
        width = pos.x1 - pos.x0
        ax.set_position([pos.x0, pos.y0, ZOOM_FULL_SHARE * width, pos.height])
        if not zoomed:
            continue
        z = fig.add_axes([pos.x0 + (ZOOM_FULL_SHARE + 0.06) * width, pos.y0,
                          (0.94 - ZOOM_FULL_SHARE) * width, pos.height])
        for line in ax.get_lines():
            full = getattr(line, "vsim_full", None)
            if full is None:
                continue
            t, y = full
            keep = (t >= t0) & (t <= t1)
            (zline,) = z.plot(t[keep], y[keep], color=line.get_color(),
                              lw=line.get_linewidth(), ls=line.get_linestyle())
            zline.vsim_full = full
        z.set_xlim(t0, t1)
        z.yaxis.set_major_locator(_in_view_locator_class()(4))
        z.xaxis.set_major_locator(_in_view_locator_class()(3))
        z.tick_params(labelsize=7)
        z.yaxis.get_major_formatter().set_useOffset(False)
        ax.axvspan(t0, t1, fill=False, ec="0.3", lw=0.8, zorder=3)
        zooms.append(z)
    for z in zooms[:-1]:
        z.tick_params(labelbottom=False)
    title = f"zoom {t0:.0f}-{t1:.0f} s: {why}"
    zooms[0].set_title("\n".join(textwrap.wrap(title, ZOOM_TITLE_CHARS)), fontsize=7)
    zooms[-1].set_xlabel("time, s", fontsize=8)
    _decorate(zooms, th)
    return zooms


def restart_times(th: TimeHistory) -> np.ndarray:
    """When the lateral model formed after a closed-loop run restarted from the host's
    state, s (:attr:`vsim.core.run_meta.RunMeta.lateral_restart_s`; none: empty)."""
    every = th.meta.lateral_restart_s
    if not every or not len(th) or not math.isfinite(every) or every <= 0.0:
        return np.zeros(0)
    return np.arange(1, int(th.t_s[-1] / every + 1e-9) + 1) * every


def _mark_restarts(axes: Sequence[Any], th: TimeHistory) -> None:
    """A dotted line on each lateral panel where the model restarted from the host: the
    model trace jumps there by design, and its error starts again from zero."""
    from matplotlib.lines import Line2D

    times = restart_times(th)
    if not times.size:
        return
    # one line of NaN-separated verticals a panel: an axvline each cost 3 ms of a
    # 340-s approach's report per restart and panel, so each second flown cost more
    xs = np.repeat(times, 3)
    xs[2::3] = np.nan
    ys = np.tile([0.0, 1.0, np.nan], times.size)
    for ax in axes:
        ax.add_line(Line2D(xs, ys, transform=ax.get_xaxis_transform(), color="0.45",
                           lw=0.7, ls=(0, (1, 2)), zorder=1, gid="restart",
                           label="model restarted from the host"))


def _disengaged_spans(th: TimeHistory) -> list[tuple[float, float]]:
    """(start, end) times, s, of each stretch with the VSS off; a NaN reads as off."""
    if "vss/engaged" not in th or len(th) == 0:
        return []
    off = ~(np.asarray(th["vss/engaged"]) > 0.5)
    edges = np.diff(off.astype(np.int8), prepend=0, append=0)
    t = th.t_s
    # a span still open at the last sample ends there
    return [
        (t[i], t[min(j, len(t) - 1)])
        for i, j in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True)
    ]


def _decorate(axes: Sequence[Any], th: TimeHistory) -> None:
    """Disengaged spans shaded, the stop of an incomplete run marked, grids, readable scales."""
    spans = _disengaged_spans(th)
    for ax in axes:
        for t0, t1 in spans:
            ax.axvspan(t0, t1, color="0.85", lw=0, zorder=0)
        if not th.complete and len(th):
            ax.axvline(th.t_s[-1], color="k", lw=1.2, ls=":")
        ax.grid(True, lw=0.4, alpha=0.6)
        _widen_flat(ax)


def _widen_flat(ax: Any) -> None:
    """A trace constant to rounding gets a readable scale, not ticks 1e-13 apart.

    matplotlib scales a panel to its data: a constant -0.709 with 1e-13 of noise
    became ``1e-13-7.09e-1``. Below a millionth of its size the span is widened
    to 5 % of the value (at least 0.01) either side.
    """
    lo, hi = ax.get_ylim()
    size = max(abs(lo), abs(hi), 1.0)
    if hi - lo < 1e-6 * size:
        mid = 0.5 * (lo + hi)
        half = max(0.05 * abs(mid), 0.01)
        ax.set_ylim(mid - half, mid + half)


@functools.cache
def _in_view_locator_class() -> type:
    from matplotlib.ticker import MaxNLocator

    class InViewLocator(MaxNLocator):
        """A MaxNLocator that hands over only the ticks inside the view.

        MaxNLocator adds a tick beyond each end, which matplotlib builds (a Tick
        is five artists, the costliest thing a panel creates) and then drops
        unseen; those were about a third of the ticks a report made.
        """

        def __call__(self) -> np.ndarray:
            locs = np.asarray(super().__call__())
            lo, hi = sorted(self.axis.get_view_interval())
            # looser than matplotlib's own clip, which still decides the edge ticks
            slack = 1e-6 * (hi - lo)
            shown = locs[(locs >= lo - slack) & (locs <= hi + slack)]
            # with one tick the formatter picks its digits from the view instead
            return shown if len(shown) >= 2 else locs

    return InViewLocator


#: A stack's width and its panels' left and right edges (figure fractions), and so the
#: panels' width, in.
STACK_WIDTH_IN, STACK_LEFT, STACK_RIGHT = 9.5, 0.1, 0.98
STACK_AXES_IN = STACK_WIDTH_IN * (STACK_RIGHT - STACK_LEFT)


def _stack(n: int, height_in: float = 1.9, top_in: float = 0.8) -> tuple[Any, Any]:
    """``n`` panels sharing time, ``height_in`` each, ``top_in`` above them for the title."""
    height = 0.1 + top_in + height_in * n
    fig = new_figure(STACK_WIDTH_IN, height)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    # fixed margins in inches: the constrained layout engine cost about half the
    # report's time (tick boxes of every axis measured before every draw)
    fig.subplots_adjust(left=STACK_LEFT, right=STACK_RIGHT, top=1.0 - top_in / height,
                        bottom=0.45 / height, hspace=0.25 * 1.9 / height_in)
    for ax in axes[:, 0]:  # ticks are most of the drawing time: a few per panel
        ax.yaxis.set_major_locator(_in_view_locator_class()(4))
        # a value read off the axis, not an offset to add to it ("1e-13-7.09e-1")
        ax.yaxis.get_major_formatter().set_useOffset(False)
    axes[0, 0].xaxis.set_major_locator(_in_view_locator_class()(6))  # shared by the stack
    return fig, axes[:, 0]


#: The figure title's top below the figure's top edge, in: a fixed distance, so that on
#: a tall stack it keeps clear of a note under it (matplotlib's default, 2 % of the
#: height, put the control-activity figure's title over its "not drawn" line)
TITLE_TOP_IN = 0.08
#: That note's top below the figure's top edge, in (under an 11-pt title line)
NOTE_TOP_IN = 0.36


def _finish(fig: Any, axes: Any, title: str) -> Any:
    axes[-1].set_xlabel("time, s")
    fig.suptitle(title, fontsize=11, y=1.0 - TITLE_TOP_IN / fig.get_figheight(), va="top")
    return fig


def lateral_in_loop(th: TimeHistory) -> bool:
    """Whether the lateral model flew in the loop (the explicit lateral follower, in
    six_dof or pitch mode: :attr:`vsim.core.run_meta.RunMeta.lateral_flown_in_loop`).

    Otherwise a lateral model is formed after the run for the same inputs, as CAL did.
    """
    return th.meta.lateral_flown_in_loop


def _model_style(th: TimeHistory, axis: str) -> dict[str, Any]:
    """:data:`MODEL_STYLE` labelled with the run's model airplane on that axis."""
    model = th.meta.long_model if axis == "long_model" else th.meta.lat_model
    name = MODEL_NAMES.get(model, model)
    computed = ("computer" if axis == "long_model" or lateral_in_loop(th)
                else "computed after the run")
    return {**MODEL_STYLE, "label": f"model ({name} {computed})"}


def _pairs(th: TimeHistory, names: Sequence[str]) -> list[str]:
    return [n for n in names if f"model/{n}" in th and f"host/{n}" in th]


def _engaged(th: TimeHistory) -> np.ndarray:
    """The samples the VSS was engaged (every sample without a ``vss/engaged`` signal)."""
    if "vss/engaged" not in th:
        return np.ones(len(th), bool)
    return np.asarray(th["vss/engaged"]) > 0.5


def _scale_to_engaged(ax: Any, traces: Sequence[np.ndarray], engaged: np.ndarray,
                      unit: str) -> float:
    """Scale a panel to its traces' engaged samples; say how far the rest went off it.

    The disengaged part (shaded) is clipped: after the safety pilot takes the
    airplane the theta error grows to degrees and the touchdown kicks n_z to 2.4 g,
    which drawn to scale hid the engaged 0.06 deg rms and the 0.37 g the n_z verdict
    quotes. The limits are the engaged samples' range of every trace and 12 % of it
    either side; a disengaged sample beyond them is named in a note, its value (the
    farthest above, below, or both). Returns the largest engaged |value|.
    """
    values = [np.asarray(y, dtype=float) for y in traces]
    inside = np.concatenate([y[engaged & np.isfinite(y)] for y in values])
    if not inside.size:
        return 0.0
    lo, hi = float(inside.min()), float(inside.max())
    pad = 0.12 * max(hi - lo, 1e-3)
    ax.set_ylim(lo - pad, hi + pad)
    outside = np.concatenate([y[~engaged & np.isfinite(y)] for y in values])
    above = outside.size and outside.max() > hi + pad
    below = outside.size and outside.min() < lo - pad
    if above or below:
        if above and below:
            reach = f"{outside.min():.3g} to {outside.max():.3g}"
        else:
            reach = f"up to {outside.max():.3g}" if above else f"down to {outside.min():.3g}"
        ax.text(0.99, 0.04, f"disengaged (shaded): {reach} {unit}, off scale",
                transform=ax.transAxes, fontsize=7, ha="right", va="bottom",
                bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})
    return float(np.abs(inside).max())


def draw_pitch_following(th: TimeHistory, bar_deg: float | None = None) -> Any | None:
    """theta_m and theta_a overlaid, the error beneath, the elevator below (seed 001 Figs. 2-10).

    The error panel is scaled to the engaged samples (:func:`_scale_to_engaged`); a
    run longer than :data:`ZOOM_AFTER_S` has every panel again over the window of
    its largest engaged error beside it (:func:`zoom_window`).
    """
    if not _pairs(th, ["theta_deg"]):
        return None
    from vsim.analysis.metrics import mismatch

    elev = [n for n in ("surfaces/elevator_cmd_deg", "surfaces/elevator_deg") if n in th]
    fig, axes = _stack(3 if elev else 2)
    t = th.t_s
    _plot(axes[0], t, th["model/theta_deg"], **_model_style(th, "long_model"))
    _plot(axes[0], t, th["host/theta_deg"], **HOST_STYLE)
    _ylabel(axes[0], "theta, deg")
    legend_above(axes[0])
    err = mismatch(th, "theta_deg")
    _plot(axes[1], t, err, **ERROR_STYLE)
    e_max = _scale_to_engaged(axes[1], [err], _engaged(th), "deg")
    _ylabel(axes[1], "theta_m - theta_a, deg")
    if bar_deg is not None and bar_deg <= BAR_DRAWN_WITHIN * e_max:
        for s in (1, -1):
            axes[1].axhline(s * bar_deg, color="0.4", lw=0.8, ls="--")
        lo, hi = axes[1].get_ylim()
        axes[1].set_ylim(min(lo, -1.1 * bar_deg), max(hi, 1.1 * bar_deg))
        axes[1].text(t[0], bar_deg, f" CAL bar +/-{bar_deg:g} deg", fontsize=7, va="bottom")
    elif bar_deg is not None:
        # a bar drawn to scale would flatten the trace; say where it is instead
        axes[1].text(0.01, 0.95,
                     f"CAL bar +/-{bar_deg:g} deg (off scale; max |error| engaged {e_max:.3g} "
                     "deg)", transform=axes[1].transAxes, fontsize=7, va="top")
    if elev:
        for n, style in zip(elev, ({"lw": 1.0}, {"lw": 1.0, "ls": "--"}), strict=False):
            _plot(axes[2], t, th[n], label="command" if n.endswith("_cmd_deg") else "position",
                  **style)
        _ylabel(axes[2], "elevator, deg")
        legend_above(axes[2])
    _decorate(axes, th)
    _add_zoom(fig, axes, th, zoom_window(th))
    return _finish(fig, axes, "Pitch-angle model following (as seed 001 Figs. 2-10)")


def draw_fig11(th: TimeHistory) -> Any | None:
    """alpha, gamma, h-dot, n_z, V (and theta) of model and host (seed 001 Fig. 11).

    Each panel is scaled to its engaged samples (:func:`_scale_to_engaged`), as the
    pitch figure's error: the touchdown after the disengage put 2.4 g on the n_z axis.
    """
    names = _pairs(th, [n for n, _ in _FIG11])
    if not names:
        return None
    labels = {"theta_deg": "theta, deg", **dict(_FIG11)}
    rows = (["theta_deg"] if _pairs(th, ["theta_deg"]) else []) + names
    fig, axes = _stack(len(rows), 1.5)
    engaged = _engaged(th)
    for ax, n in zip(axes, rows, strict=True):
        model, host = th[f"model/{n}"], th[f"host/{n}"]
        _plot(ax, th.t_s, model, **_model_style(th, "long_model"))
        _plot(ax, th.t_s, host, **HOST_STYLE)
        _scale_to_engaged(ax, [model, host], engaged, labels[n].rsplit(", ", 1)[-1])
        _ylabel(ax, labels[n])
    _decorate(axes, th)
    legend_above(axes[0])
    _add_zoom(fig, axes, th, zoom_window(th))
    title = ("Flight path and speed followed (six_dof): model vs host (seed 001 Fig. 11's)"
             if th.meta.vss_mode == "six_dof"
             else "Responses not followed: model vs host (as seed 001 Fig. 11)")
    return _finish(fig, axes, title)


def draw_lateral(th: TimeHistory) -> Any | None:
    """Sideslip, roll rate, yaw rate and bank of model and host, inputs beneath (Figs. 15-19)."""
    names = _pairs(th, [n for n, _, _ in _LATERAL])
    if not names:
        return None
    info = {n: (lab, fig) for n, lab, fig in _LATERAL}
    inputs = [n for n in ("surfaces/aileron_deg", "surfaces/rudder_deg") if n in th]
    fig, axes = _stack(len(names) + (1 if inputs else 0), 1.6)
    for ax, n in zip(axes, names, strict=False):
        _plot(ax, th.t_s, th[f"model/{n}"], **_model_style(th, "lat_model"))
        _plot(ax, th.t_s, th[f"host/{n}"], **HOST_STYLE)
        lab, seedfig = info[n]
        ax.set_ylabel(lab + (f"\n({seedfig})" if seedfig else ""), fontsize=8)
    if inputs:
        for n in inputs:
            _plot(axes[-1], th.t_s, th[n], lw=1.0, label=_words(n))
        axes[-1].set_ylabel("surface, deg", fontsize=8)
        legend_above(axes[-1])
    _decorate(axes, th)
    _mark_restarts(axes[:len(names)], th)
    legend_above(axes[0])
    zooms = _add_zoom(fig, axes, th, zoom_window(th, "phi_deg"), "largest engaged bank error")
    _mark_restarts(zooms[:len(names)], th)  # a jump inside the zoom is marked there too
    return _finish(
        fig, axes, "Lateral-directional responses: model vs host (as seed 001 Figs. 15-19)"
    )


#: ILS signals the figure leaves out: the phase is in the events marked on every
#: panel, the distance to go in their messages, and the glide-slope deviation in feet
#: is the height panel's gap between the airplane and the beam.
_ILS_NOT_DRAWN = ("ils/phase", "ils/dist_to_threshold_ft", "ils/gs_dev_ft", "ils/vt_cmd_fps")
ILS_STYLE = {"color": "#17becf", "lw": 1.2}
PILOT_STYLE = {"color": "#9467bd", "lw": 1.0}
_ILS_ORDER = ("ils/height_ft", "host/vt_fps", "ils/loc_dev_ft", "ils/track_deg",
              "ils/groundspeed_fps")


def _event_labels(events: Sequence[Event], t_s: np.ndarray) -> list[tuple[float, list[str]]]:
    """Events close in time as one label: (time of the first, s; their kinds).

    The flare, the safety pilot's request and the disengage fall in one frame;
    their names written one over another could not be read. Closer than 1 % of
    the plotted span (9 pixels of the 950) counts as together.
    """
    span = float(t_s[-1] - t_s[0]) if len(t_s) > 1 else 0.0
    labels: list[tuple[float, list[str]]] = []
    for ev in sorted(events, key=lambda e: e.t_s):
        if labels and ev.t_s - labels[-1][0] <= 0.01 * span:
            labels[-1][1].append(ev.kind)
        else:
            labels.append((ev.t_s, [ev.kind]))
    return labels


#: Event labels' size (pt), their row's height (in), and a character's width (in, high side).
EVENT_FONT_PT = 6.5
EVENT_ROW_IN = 0.13
_EVENT_CHAR_IN = 0.62 * EVENT_FONT_PT / 72.0


def _event_text(kinds: Sequence[str]) -> str:
    """The label's words and room for its arrow (:func:`_pointed`)."""
    return ", ".join(k.replace("_", " ") for k in kinds) + "  "


def _pointed(text: str, right: bool) -> str:
    """The label with an arrow at the end that touches its event's line: a label right of
    its line starts with one pointing left, a label ending at its line (at the panel's
    right end) ends with one pointing right, so two labels near one line never read as
    the other's."""
    words = text.rstrip()
    return f"{words} \u2192" if right else f"\u2190 {words}"


def _label_span(t_s: float, text: str, t0: float, t1: float, axes_in: float
                ) -> tuple[float, float]:
    """The time span a label covers, s: right of its event, or left of it at the right end."""
    width = (len(text) * _EVENT_CHAR_IN + 0.06) * (t1 - t0) / axes_in
    return (t_s, t_s + width) if t_s + width <= t1 else (t_s - width, t_s)


def _label_levels(labels: Sequence[tuple[float, list[str]]], t_s: np.ndarray,
                  axes_in: float) -> list[int]:
    """Each label's row above the panel: the lowest where it overlaps no label placed.

    Labels are laid out along time by their text's width (a character at most
    :data:`_EVENT_CHAR_IN` wide), so no two ever overlap, however close the events.
    """
    if len(t_s) < 2:
        return [0] * len(labels)
    # the panel's view: the data and matplotlib's 5 % margin either side
    margin = 0.05 * float(t_s[-1] - t_s[0])
    t0, t1 = float(t_s[0]) - margin, float(t_s[-1]) + margin
    rows: list[list[tuple[float, float]]] = []
    levels = []
    for t_ev, kinds in labels:
        a, b = _label_span(t_ev, _event_text(kinds), t0, t1, axes_in)
        for k, row in enumerate(rows):
            if all(b < c or a > d for c, d in row):
                row.append((a, b))
                levels.append(k)
                break
        else:
            rows.append([(a, b)])
            levels.append(len(rows) - 1)
    return levels


def _place_event_labels(ax: Any, labels: Sequence[tuple[float, list[str]]],
                        levels: Sequence[int]) -> None:
    """The labels in their rows (:func:`_label_levels`) above ``ax``, horizontal."""
    if not labels:
        return
    from matplotlib.transforms import blended_transform_factory, offset_copy

    fig = ax.figure
    t0, t1 = ax.get_xlim()
    axes_in = ax.get_position().width * fig.get_figwidth()
    base = blended_transform_factory(ax.transData, ax.transAxes)
    for (t_ev, kinds), k in zip(labels, levels, strict=True):
        text = _event_text(kinds)
        a, b = _label_span(t_ev, text, t0, t1, axes_in)
        right = b == t_ev
        where = offset_copy(base, fig=fig, x=-0.03 if right else 0.03,
                            y=0.03 + EVENT_ROW_IN * k, units="inches")
        ax.text(t_ev, 1.0, _pointed(text, right), transform=where, fontsize=EVENT_FONT_PT,
                ha="right" if right else "left", va="bottom", color="0.25", clip_on=False)


#: The deviation signals an ILS zoom is chosen by, in order, and their words.
_ILS_ZOOM_ON = (("ils/gs_dev_dots", "glide-slope"), ("ils/loc_dev_dots", "localizer"))


#: The least span of a needle's zoom, dots: a steady needle's last hundredths unmagnified.
DOT_ZOOM_SPAN = 0.2


def _dot_lines(z: Any) -> None:
    """A needle's zoom read against its +/-1 dot lines, drawn to scale where its trace
    comes within :data:`BAR_DRAWN_WITHIN` of them (as the pitch error's CAL bar); else
    scaled to the trace (at least :data:`DOT_ZOOM_SPAN`, the beam's centre in view) and
    the lines written: drawn, a 0.1-dot localizer would read as a flat line."""
    dev = [np.asarray(line.get_ydata(), float) for line in z.get_lines()]
    finite = np.concatenate([d[np.isfinite(d)] for d in dev]) if dev else np.empty(0)
    reach = float(np.abs(finite).max()) if finite.size else 0.0
    z.axhline(0, color="0.6", lw=0.5)
    if BAR_DRAWN_WITHIN * reach >= 1.0:
        for s in (1, -1):
            z.axhline(s, color="0.3", lw=0.8, ls="--")
        return
    lo, hi = z.get_ylim()
    if hi - lo < DOT_ZOOM_SPAN:
        mid = 0.5 * (lo + hi)
        z.set_ylim(mid - 0.5 * DOT_ZOOM_SPAN, mid + 0.5 * DOT_ZOOM_SPAN)
    # above the panel, in the gap to the one above: inside, it would lie on the trace
    z.text(0.0, 1.02, f"+/-1 dot off scale (max {reach:.2g} dots)", transform=z.transAxes,
           fontsize=6, va="bottom")


def ils_zoom(th: TimeHistory, dots: Sequence[str]) -> tuple[tuple[float, float] | None, str]:
    """The ILS figure's zoom window, s, and why it is there (the window None if short).

    Around the largest engaged glide-slope deviation (the localizer's in a run
    without one) over the window the approach is graded in, outer marker to 200 ft
    (:func:`vsim.task.metrics.graded_window`): the peak the ILS verdict quotes. Before
    the capture the airplane flies to the beam, 3 dots off it by design; a run that
    never reached the outer marker has the largest engaged deviation instead.
    """
    from vsim.task.metrics import graded_window

    name, words = next(((n, w) for n, w in _ILS_ZOOM_ON if n in dots), (None, ""))
    if name is None:
        return window_at_largest(th, None), "middle of the engaged run"
    graded = graded_window(th)
    if graded.any():
        return (window_at_largest(th, th[name], graded),
                f"largest {words} deviation, outer marker to 200 ft")
    return window_at_largest(th, th[name]), f"largest engaged {words} deviation"


def draw_ils(th: TimeHistory) -> Any | None:
    """ILS deviations in dots against the +/-1 dot lines, then the path flown.

    Beneath the needles: the height against the glide-slope beam's (the
    deviation in feet is their gap), the airspeed against the task's command,
    and the other task signals (localizer offset in feet, ground speed, track).
    """
    dots = [n for n in th.names if n.startswith("ils/") and n.endswith("_dots")]
    if not dots:
        return None
    others = [n for n in th.names if n.startswith("ils/") and n not in dots
              and n not in _ILS_NOT_DRAWN]
    if "ils/vt_cmd_fps" in th and "host/vt_fps" in th:  # airspeed against the command
        others.append("host/vt_fps")
    # the vertical path and the speed first, then the lateral path
    others.sort(key=lambda n: _ILS_ORDER.index(n) if n in _ILS_ORDER else len(_ILS_ORDER))
    window, why = ils_zoom(th, dots)
    labels = _event_labels(th.events, th.t_s)
    # laid out on the width the full run keeps beside a zoom
    levels = _label_levels(labels, th.t_s,
                           STACK_AXES_IN * (ZOOM_FULL_SHARE if window else 1.0))
    # a row of labels above the first panel for each level the events need
    fig, axes = _stack(len(dots) + len(others), 1.6,
                       top_in=0.8 + EVENT_ROW_IN * (max(levels, default=-1) + 1))
    t = th.t_s
    for ax, n in zip(axes, dots + others, strict=True):
        label = readable(n)
        if n == "ils/height_ft" and "ils/gs_dev_ft" in th:
            _against(ax, t, th[n], th[n] - th["ils/gs_dev_ft"], ("airplane", "glide-slope beam"),
                     ILS_STYLE)
            label = "height, ft"
        elif n == "host/vt_fps":
            _against(ax, t, th[n], th["ils/vt_cmd_fps"], ("airspeed", "commanded"), ILS_STYLE)
            label = "airspeed, ft/s"
        else:
            _plot(ax, t, th[n], **ILS_STYLE)
        if n in dots:
            for s in (1, -1):
                ax.axhline(s, color="0.3", lw=0.8, ls="--")
            ax.axhline(0, color="0.6", lw=0.5)
            # the indicator's range (full scale is 2 dots); far-off values before
            # capture or in the flare would flatten the part that matters
            ax.set_ylim(-DOTS_SHOWN, DOTS_SHOWN)
        _ylabel(ax, label)
    _decorate(axes, th)
    # the needles and what is read against a reference (the beam, the command)
    zoomed = [n in dots or n in ("ils/height_ft", "host/vt_fps") for n in dots + others]
    zooms = _add_zoom(fig, axes, th, window, why, only=zoomed)
    zoomed_names = [n for n, on in zip(dots + others, zoomed, strict=True) if on]
    for z, n in zip(zooms, zoomed_names, strict=False):  # no zooms in a short run
        if n in dots:
            _dot_lines(z)
    if th.events:
        # one collection a panel, not a Line2D an event a panel (a hundred artists);
        # zorder of a line, so the markers still lie over the traces
        t_ev = [ev.t_s for ev in th.events]
        for ax in axes:
            ax.vlines(t_ev, 0.0, 1.0, transform=ax.get_xaxis_transform(), colors="0.5",
                      lw=0.6, linestyles="-.", zorder=2)
        in_window = [t for t in t_ev if window and window[0] <= t <= window[1]]
        for z in zooms if in_window else ():
            z.vlines(in_window, 0.0, 1.0, transform=z.get_xaxis_transform(), colors="0.5",
                     lw=0.6, linestyles="-.", zorder=2)
    _place_event_labels(axes[0], labels, levels)
    return _finish(
        fig, axes, f"ILS approach: deviations against +/-1 dot (shown to +/-{DOTS_SHOWN:g})"
    )


_FORCE_OF = {"pilot/stick_lb": "pilot/stick_in", "pilot/wheel_lb": "pilot/wheel_deg",
             "pilot/pedal_lb": "pilot/pedal_in"}
#: The pilot model's commands, each drawn with what the airplane flew (same units).
_PILOT_FLOWN = {"pilot/theta_cmd_deg": "host/theta_deg", "pilot/phi_cmd_deg": "host/phi_deg",
                "pilot/h_dot_cmd_fps": "host/h_dot_fps", "pilot/track_cmd_deg": "ils/track_deg"}


def _moves(y: np.ndarray) -> tuple[bool, float]:
    """Whether a signal changes at all, and its first finite value (NaN if none)."""
    y = np.asarray(y, dtype=float)
    fin = y[np.isfinite(y)]
    return bool(fin.size and np.ptp(fin) > 0.0), (float(fin[0]) if fin.size else math.nan)


def _spring_gradient(th: TimeHistory, name: str) -> float | None:
    """The constant ratio of an inceptor force to its position, if it is one (else None)."""
    pos = _FORCE_OF.get(name)
    if pos is None or pos not in th:
        return None
    f, x = np.asarray(th[name], dtype=float), np.asarray(th[pos], dtype=float)
    ok = np.isfinite(f) & np.isfinite(x) & (np.abs(x) > 1e-9)
    if ok.sum() < 2:
        return None
    k = float(np.median(f[ok] / x[ok]))
    return k if np.allclose(f[np.isfinite(f)], k * x[np.isfinite(f)], rtol=1e-9,
                            atol=1e-9 * max(1.0, float(np.max(np.abs(f[ok]))))) else None


#: The VSS panels of the control figure: (y label, signals), drawn where they move.
_VSS_PANELS = tuple((f"{family}, {unit}", names) for family, unit, names in VSS_LAWS)


def _force_travel_deg(th: TimeHistory, surface: str) -> tuple[float, float] | None:
    """A six_dof force control's travel, deg, from the run's design (None for the
    elevator, aileron and rudder, or a run without it)."""
    servo = _FORCE_SERVOS.get(surface)
    design = getattr(th.meta, "six_dof", None) if servo else None
    servos = dict((design or {}).get("force_servos") or {})
    if isinstance((design or {}).get("speed_brake"), dict):
        servos["speed_brake"] = design["speed_brake"]
    travel = servos.get(servo, {}).get("travel_rad")
    if not isinstance(travel, list | tuple) or len(travel) != 2:
        return None
    return math.degrees(float(travel[0])), math.degrees(float(travel[1]))


def _draw_surface(ax: Any, th: TimeHistory, surface: str) -> None:
    """A surface's command and position, deg; a force control's travel as dotted lines
    (the safety pilot trips when it sits there for 0.5 s, docs/six_dof.md)."""
    for suffix, style in (
        ("_cmd_deg", {"lw": 1.0, "label": "command"}),
        ("_deg", {"lw": 1.0, "ls": "--", "label": "position"}),
    ):
        if f"surfaces/{surface}{suffix}" in th:
            _plot(ax, th.t_s, th[f"surfaces/{surface}{suffix}"], **style)
    travel = _force_travel_deg(th, surface)
    if travel is not None:
        for k, stop in enumerate(travel):
            ax.axhline(stop, color="0.4", lw=0.8, ls=":", label="travel" if k == 0 else None)
    ax.set_ylabel(f"{dict(_SURFACES)[surface]}, deg", fontsize=8)
    legend_above(ax)


def controls_zoom(th: TimeHistory, surfaces: Sequence[str]
                  ) -> tuple[tuple[float, float] | None, str]:
    """The control-activity figure's zoom window, s, and why it is there (None if short).

    Around the largest engaged gap between a surface's command and its position, deg,
    of any surface drawn (where a servo's lag or rate limit showed most, the surface
    named); a run without a command and position of one, around the largest engaged
    theta error (:func:`zoom_window`), as the pitch figure's.
    """
    gaps = {s: np.abs(np.asarray(th[f"surfaces/{s}_cmd_deg"], dtype=float)
                      - np.asarray(th[f"surfaces/{s}_deg"], dtype=float))
            for s in surfaces if f"surfaces/{s}_cmd_deg" in th and f"surfaces/{s}_deg" in th}
    engaged = _engaged(th)
    shown = {s: np.where(engaged, g, np.nan) for s, g in gaps.items()}
    peaks = {s: float(np.nanmax(g)) for s, g in shown.items() if np.isfinite(g).any()}
    if not peaks:
        return zoom_window(th), "largest engaged theta error"
    worst = max(peaks, key=peaks.__getitem__)
    return (window_at_largest(th, gaps[worst]),
            f"largest engaged {dict(_SURFACES)[worst]} command - position")


def draw_controls(th: TimeHistory) -> Any | None:
    """Pilot inceptors, surface commands and positions, VSS state."""
    # a panel for every inceptor and pilot signal that moves; the constant ones
    # (e.g. the pitch trim an ILS pilot never touches) are named in the title
    # a force that is its inceptor's position times the spring gradient is named, not drawn
    pilot, still = [], []
    for n in th.names:
        if n.startswith("pilot/"):
            short = n.split("/", 1)[1]
            spring = _spring_gradient(th, n)
            moves, value = _moves(th[n])
            if spring is not None:
                still.append(f"{short} = {spring:.4g} x {_FORCE_OF[n].split('/', 1)[1]}")
            elif moves:
                pilot.append(n)
            else:
                still.append(f"{short} {value:.4g}" if math.isfinite(value)
                             else f"{short} (none)")
    surf = [s for s, _ in _SURFACES if f"surfaces/{s}_deg" in th or f"surfaces/{s}_cmd_deg" in th]
    if "speed_brake" in surf and not _moves(th["surfaces/speed_brake_cmd_deg"])[0]:
        surf.remove("speed_brake")  # the drag petals drawn only where they opened
    moving = set()
    for n in th.names:
        if n.startswith("vss/"):
            moves, value = _moves(th[n])
            if moves:
                moving.add(n)
            elif math.isfinite(value):
                still.append(f"{n} {value:.4g}")  # a gain to 4 digits, a flag as 0 or 1
    # the laws' parts in a panel each (what makes up each surface command); the sensors,
    # the engage state (the grey spans) and the rest stay in the recording
    vss = [(label, [n for n in names if n in moving]) for label, names in _VSS_PANELS]
    vss = [(label, names) for label, names in vss if names]
    host_throttle = "vss/host_throttle" if "vss/host_throttle" in moving else None
    n_axes = len(pilot) + len(surf) + len(vss)
    if n_axes == 0:
        return None
    fig, axes = _stack(n_axes, 1.3)
    i = 0
    t = th.t_s
    paired = []  # the panels of a signal and what it is read against: zoomed
    for n in pilot:
        flown = _PILOT_FLOWN.get(n)
        if flown is not None and flown in th:  # the pilot's aim and what the airplane did
            _against(axes[i], t, th[n], th[flown], ("pilot's command", "airplane"),
                     PILOT_STYLE, fontsize=7)
        elif n == "pilot/throttle" and host_throttle:  # the lever and what the host was given
            _against(axes[i], t, th[n], th[host_throttle], ("pilot lever", "host throttle"),
                     PILOT_STYLE, {"lw": 1.0, "ls": "--", "color": "C1"}, fontsize=7)
        else:
            _plot(axes[i], t, th[n], **PILOT_STYLE)
        paired.append(len(axes[i].get_lines()) > 1)
        _ylabel(axes[i], readable(n))
        i += 1
    for s in surf:
        _draw_surface(axes[i], th, s)
        paired.append(f"surfaces/{s}_cmd_deg" in th and f"surfaces/{s}_deg" in th)
        i += 1
    for label, names in vss:
        for n in names:
            _plot(axes[i], th.t_s, th[n], lw=1.0, label=_words(n))
        axes[i].set_ylabel(label, fontsize=8)
        legend_above(axes[i], 6.5)
        paired.append(False)
        i += 1
    _decorate(axes, th)
    if still:
        h_in = fig.get_figheight()
        fig.subplots_adjust(top=1.0 - 1.05 / h_in)  # room for two lines under the title
        fig.text(0.5, 1.0 - NOTE_TOP_IN / h_in, "not drawn: " + ", ".join(still),
                 ha="center", va="top", fontsize=7, wrap=True)
    if any(paired):  # after the panels' last move: the zoom narrows them
        _add_zoom(fig, axes, th, *controls_zoom(th, surf), only=paired)
    return _finish(fig, axes, "Control activity")


# ---------------------------------------------------------------- HTML


def _fmt(v: Any, digits: int = 4) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, bool):  # a fact (standard_pass, feedforward); verdicts are _verdict_cell's
        return "yes" if v else "no"
    if isinstance(v, float):
        return "&ndash;" if not math.isfinite(v) else f"{v:.{digits}g}"
    return html.escape(str(v))


def _verdict_cell(v: bool | None) -> str:
    if v is None:
        return '<td class="na">&ndash;</td>'
    return '<td class="pass">pass</td>' if v else '<td class="fail">FAIL</td>'


def _status_cell(row: Mapping[str, Any]) -> str:
    """The row's verdict: met / not met / no bar / not judged (with its reason).

    ``row`` as :func:`vsim.analysis.metrics.judge_row` returns it.
    """
    status = row["status"]
    after = row.get("value_after_disengage")
    unit = html.escape(str(row.get("unit") or ""))
    after = (f"<br><span class='after'>after the disengage: {_fmt(after)} {unit} (not judged)"
             "</span>" if isinstance(after, int | float) and not isinstance(after, bool) else "")
    if status == "not judged":  # no verdict given: styled apart from a FAIL, never red
        why = html.escape(str(row.get("reason") or "no reason recorded"))
        return f'<td class="unjudged">not judged: {why}{after}</td>'
    if status == "by design":
        return f'<td class="design">not followed by design{after}</td>'
    cell = _verdict_cell({"met": True, "not met": False}.get(status))
    return cell.replace("</td>", f"{after}</td>") if after else cell


#: The verdict table's groups, in order: what needs a look first, the pass, the exceptions.
_GROUPS = (("not met", "Not met"), ("not judged", "Not judged"), ("met", "Met"),
           ("by design", "Not followed by design in {title}: the bars are kept and shown, the "
                         "rows counted neither as met nor as not met (why: the verdict above)"),
           ("no bar", "No bar: reported for information"))


def verdict_table_html(rows: Sequence[Mapping[str, Any]]) -> str:
    """The verdict table: metric, value, unit, CAL bar, Part 60 bar, verdicts, sources.

    Rows grouped by status (:data:`_GROUPS`), each group under a header row naming it
    and counting its rows; a "by design" row's note is its mode's reason, said once in
    the headline instead.
    """
    from vsim.analysis.metrics import by_design_groups, judge_row, mode_exceptions

    if not rows:
        return '<p class="na">No verdicts: the history has no model-following signals.</p>'
    out = [
        '<table class="verdicts"><thead><tr><th>metric</th><th>value</th><th>unit</th>'
        "<th>CAL bar</th><th>vs CAL</th><th>Part 60 bar</th><th>vs Part 60</th>"
        "<th>verdict</th><th>sources and notes</th></tr></thead><tbody>"
    ]
    judged = [judge_row(r) for r in rows]  # every cell from the one verdict, never a stored one
    for status, heading in _GROUPS:
        group = [r for r in judged if r["status"] == status]
        if not group:
            continue
        # the "by design" rows: one group for each entry that sets them apart (the VSS
        # mode's, the lateral law's), each under its own title
        parts = by_design_groups(group) if status == "by design" else {"": group}
        for key, part in parts.items():
            title = mode_exceptions(key).title
            out.append(f"<tr class='group'><th colspan='9'>"
                       f"{html.escape(heading.format(title=title))} ({len(part)})</th></tr>")
            out += [_verdict_row_html(r) for r in part]
    out.append("</tbody></table>")
    return "".join(out)


#: What a bar vsim derived itself is called before its source ("derived from ...").
_DERIVED = "vsim's bar"


def _verdict_row_html(r: Mapping[str, Any]) -> str:
    """One judged row of :func:`verdict_table_html`."""
    notes = "; ".join(
        html.escape(s)
        for s in (
            f"CAL: {r.get('source_cal')}" if r.get("source_cal") else "",
            # a derived bar's source says "derived from ...": its label would say it twice
            f"{_DERIVED if r.get('bar_part60_label') else 'Part 60'}: {r.get('source_part60')}"
            if r.get("source_part60") else "",
            "" if r.get("by_design") else r.get("note", ""),
        )
        if s
    )
    return (
        f"<tr><td><code>{html.escape(r['metric'])}</code></td><td>{_fmt(r['value'])}</td>"
        f"<td>{html.escape(str(r['unit']))}</td><td>{_fmt(r['bar_cal'])}</td>"
        f"{_bar_cell(r, 'cal')}<td>{_part60_bar_cell(r)}</td>"
        f"{_bar_cell(r, 'part60')}{_status_cell(r)}"
        f'<td class="src">{notes}</td></tr>'
    )


def _bar_cell(r: Mapping[str, Any], key: str) -> str:
    """The "vs CAL" or "vs Part 60" cell: pass / FAIL, or, for a row not followed by design,
    inside / outside in the group's colour (its bar is shown, but missing it is no failure
    of the emulation, so it is never a red FAIL beside "not followed by design")."""
    v = r.get(f"passed_{key}")
    if r.get("status") == "by design" and v is not None:
        return f'<td class="design">{"inside" if v else "outside"}</td>'
    return _verdict_cell(v)


def _part60_bar_cell(r: Mapping[str, Any]) -> str:
    """The Part 60 column's bar; one vsim derived itself says so (never "Part 60 bar")."""
    label = r.get("bar_part60_label")
    if not label or r.get("bar_part60") is None:
        return _fmt(r.get("bar_part60"))
    return f"{_fmt(r['bar_part60'])}<br><small>{html.escape(str(label))}</small>"


def _other_metrics_html(metrics: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]) -> str:
    """Every metric without a verdict row: its name in words, value, unit, and its key.

    The unit is the key's suffix (:func:`vsim.core.labels.name_and_unit`), the value to
    three significant digits (:func:`metric_value_html`): an rms of 0.04245 deg is read as
    0.0425, not to the sixteen digits metrics.json keeps; the key is how to find it there.
    """
    judged = {r["metric"] for r in rows}
    skip = {"complete", "verdicts_failed"}
    others = {
        k: v
        for k, v in metrics.items()
        if k not in judged and k not in skip and not isinstance(v, Mapping | list)
    }
    if not others:
        return ""
    body = []
    for k, v in others.items():
        words, unit = name_and_unit(k)
        body.append(f"<tr><td>{html.escape(words)}</td><td class='num'>{metric_value_html(v)}"
                    f"</td><td>{html.escape(unit)}</td><td><code>{html.escape(k)}</code></td>"
                    "</tr>")
    return ("<h2>All metrics</h2><p class='caption'>Every metric of metrics.json without a "
            "verdict row above, to three significant digits; &ndash;: not flown or not "
            "defined for this run.</p><table class='plain' id='all-metrics'><thead><tr>"
            "<th>metric</th><th>value</th><th>unit</th><th>key in metrics.json</th></tr>"
            "</thead><tbody>" + "".join(body) + "</tbody></table>")


def metric_value_html(v: Any, digits: int = 3) -> str:
    """A metric's value for a table: a count whole, a fact yes or no, a measurement to
    ``digits`` significant digits (:func:`vsim.core.labels.significant`), none as a dash."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "&ndash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return html.escape(significant(v, digits))
    return html.escape(str(v))


def _configurations_html(meta: RunMeta) -> str:
    """The C-5A configurations flown (:func:`vsim.analysis.hq.flown_configurations`) as a table.

    What a flying-qualities engineer reads a run against: the seed 001 row, its
    pilots' rating and the MIL-F-8785C Level predicted from its model. Empty
    when neither axis flew a C-5A model (a Ryan 92 target).
    """
    from vsim.analysis.hq import flown_configurations, level_name

    rows = [f"<tr><td>{html.escape(f.axis)}</td><td>{html.escape(f.name)}</td>"
            f"<td>{html.escape(f.characteristics)}</td><td>{html.escape(f.rating)}</td>"
            f"<td><b>{level_name(f.level)}</b>: {html.escape(f.criteria)}</td></tr>"
            for f in flown_configurations(meta)]
    if not rows:
        return ""
    return ("<h2>Configurations flown</h2><p class='caption'>Seed 001 Tables II and III: the "
            "configuration's characteristics and its pilots' mean rating R (Cooper scale); the "
            "MIL-F-8785C Level (Class III, Category C) that <code>vsim hq</code> predicts from "
            "its model, with each criterion's own.</p><table class='plain'><thead><tr><th>axis"
            "</th><th>configuration</th><th>seed characteristics</th><th>pilot rating</th>"
            "<th>predicted</th></tr></thead><tbody>" + "".join(rows) + "</tbody></table>")


def table_i_rows(
    table_i: Mapping[str, Any], tolerances: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """Rows of a seed 001 Table I style comparison: calculated, matched by vsim, by CAL.

    Parameters
    ----------
    table_i : mapping
        ``{"vsim": {param: value}, "tau_r_target_s": 1.4 | 1.0 | 0.6,
        "calculated": {param: value} (optional: the model's values, replacing Table
        I's calculated column of the as-supplied C-5A)}``; parameter
        names as in ``models/tolerances.toml`` ``[table_i.calculated]``.
    tolerances : mapping, optional
        From :func:`vsim.analysis.metrics.load_tolerances`.

    Returns
    -------
    list of dict
        ``parameter, label, calculated, vsim, cal`` (None where not given).
    """
    from vsim.analysis.metrics import load_tolerances

    tol = tolerances if tolerances is not None else load_tolerances()
    ref = tol.get("table_i", {})
    # the model's own values when given (a Table III configuration's target), else Table
    # I's calculated column (the as-supplied C-5A); never a mix of the two airplanes
    calculated = dict(table_i.get("calculated") or ref.get("calculated", {}))
    vsim_vals = table_i.get("vsim", {}) or {}
    cal: dict[str, Any] = {}
    target = table_i.get("tau_r_target_s")
    cols = ref.get("columns_tau_r_s", [])
    if target is not None and cols:
        j = int(np.argmin([abs(float(target) - c) for c in cols]))
        for k, vals in ref.get("matched", {}).items():
            cal[k] = vals[j]
        if "t2_spiral_s_min" in cal:
            cal["t2_spiral_s"] = f"{cal.pop('t2_spiral_s_min'):g}-{cal.pop('t2_spiral_s_max'):g}"
    rows = []
    for key, label in TABLE_I_LABELS:
        if key in calculated or key in vsim_vals or key in cal:
            rows.append(
                {
                    "parameter": key,
                    "label": label,
                    "calculated": calculated.get(key),
                    "vsim": vsim_vals.get(key),
                    "cal": cal.get(key),
                }
            )
    return rows


def _table_i_html(rows: Sequence[Mapping[str, Any]], target: Any,
                  ti: Mapping[str, Any] | None = None) -> str:
    ti = ti or {}
    model = (f"configuration {html.escape(str(ti['config']))} model" if ti.get("config")
             else "C-5A model")
    source = (f" matched by vsim: identified in the calibration of the run's gains "
              f"({html.escape(str(ti['source']))})." if ti.get("source") else "")
    head = (
        "<h2>Lateral-directional match (as seed 001 Table I)</h2>"
        f"<table class='verdicts'><thead><tr><th>parameter</th><th>calculated ({model})</th>"
        "<th>matched by vsim</th>"
        f"<th>matched by CAL in flight (tau_R = {_fmt(target)} s)</th></tr></thead><tbody>"
    )
    body = "".join(
        f"<tr><td>{html.escape(r['label'])}</td><td>{_fmt(r['calculated'])}</td>"
        f"<td>{_fmt(r['vsim'])}</td><td>{_fmt(r['cal'])}</td></tr>"
        for r in rows
    )
    return (head + body + "</tbody></table><p class='src'>CAL columns: seed 001 Table I."
            f"{source}</p>")


_CSS = """
body{font-family:system-ui,Helvetica,Arial,sans-serif;margin:1.5em auto;max-width:1100px;color:#222}
h1{font-size:1.4em} h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0;font-size:.88em}
td,th{border:1px solid #bbb;padding:.25em .5em;vertical-align:top}
th{background:#eee} td.pass{background:#dff0d8;color:#1d5e1d;font-weight:bold}
td.fail{background:#f2dede;color:#a12020;font-weight:bold} td.na{color:#888}
td.design{background:#e8eef7;color:#2b4a75} tr.group th{text-align:left;background:#f7f7f7}
td.unjudged{background:#fcf4dc;color:#7a5a00;font-style:italic}
.why{font-weight:normal;font-size:.85em;margin-top:.4em}
td.src{font-size:.8em;color:#555;max-width:30em} td.num{text-align:right}
.after{font-size:.85em;font-weight:normal;color:#555} .banner{padding:.8em 1em;margin:1em 0;
border:2px solid #a12020;background:#f9e3e3;font-weight:bold}
.ok{border-color:#1d5e1d;background:#e4f3e4} .unjudged{border-color:#b8860b;background:#fcf4dc}
.caption{font-size:.85em;color:#555}
span.kv{white-space:nowrap;margin-right:.9em} span.kv b,div.sub b{font-weight:600;color:#444}
div.sub{margin:.15em 0 .15em .8em}
""" + FIGURE_CSS


def frequency_section_html(th: TimeHistory) -> str:
    """The frequency-domain section of a run flown with a sweep input, else "".

    The Bode figure (:func:`vsim.outputs.freq_figures.draw_bode`: host and model gain
    and phase, the mismatch with the MUAD envelope, coherence) and a table per followed
    quantity: band judged, coherence, added delay, largest gain and phase mismatch,
    MUAD margin left and verdict (docs/frequency.md). A record cut short, a band not
    covered or a VSS disengaged in the sweep is "not judged", never a pass.
    """
    from vsim.analysis.freq import analyse_history, load_muad, sweep_of
    from vsim.outputs.freq_figures import VERDICT_WORDS, draw_bode, label

    if not len(th) or sweep_of(th.meta) is None:
        return ""
    result = analyse_history(th)
    env = load_muad()
    words = {True: '<td class="pass">PASS</td>', False: '<td class="fail">FAIL</td>'}
    rows = []
    for name, q in result["quantities"].items():
        m = q["muad"]
        window = m["window_rad_s"]
        band = f"{window[0]:.3g}&ndash;{window[1]:.3g}" if window else "&ndash;"
        bar = "yes" if name in result["bar_quantities"] else "reported"
        verdict = words.get(m["verdict"], '<td class="na">not judged</td>')
        rows.append(
            f"<tr><td>{html.escape(label(name, q.get('host_signal')))}</td><td>{bar}</td>"
            f"<td>{band}</td>"
            f"<td>{_fmt(m['coherence_min'], 3)}</td><td>{_fmt(q['coherence_mean'], 3)}</td>"
            f"<td>{_fmt(q['added_delay_ms'], 3)}</td><td>{_fmt(q['gain_mismatch_max_db'], 3)}"
            f"</td><td>{_fmt(q['phase_mismatch_max_deg'], 3)}</td>"
            f"<td>{_fmt(100.0 * m['margin_min'], 3)}</td>{verdict}"
            f"<td class='src'>{html.escape(m['why'])}</td></tr>")
    lo, hi = env.band_rad_s
    overall = VERDICT_WORDS[result["verdict"]]
    cls = "banner ok" if result["verdict"] else "banner"
    quantities = result["quantities"]
    bars = ", ".join(label(q, quantities.get(q, {}).get("host_signal")).split(", ")[0]
                     for q in result["bar_quantities"])
    with _collector_held():
        figure = figure_html(draw_bode(result), "Frequency response")
    notes = "".join(f"<li>{html.escape(p)}</li>" for p in result["problems"])
    return (
        "<h2 id='frequency-response'>Frequency response</h2><p class='caption'>"
        f"{html.escape(label(result['channel']))} sweep ({html.escape(result['axis'])} axis), "
        f"record {result['record_s'][0]:.1f}&ndash;{result['record_s'][1]:.1f} s; the mismatch "
        f"is host over model ({html.escape(result.get('model_reference', 'the model'))}). "
        f"Bars (issue 22): inside the MIL-STD-1797A MUAD envelopes over {lo:g}&ndash;{hi:g} "
        f"rad/s with at least {env.margin_min:.0%} of the envelope's margin left, coherence "
        f">= {env.coherence_min:g} at every point (models/muad.toml, docs/frequency.md)."
        f"{_pitch_rate_note(quantities)}</p>"
        f"<div class='{cls}' id='freq-verdict'>MUAD bar ({html.escape(bars)}): {overall}.</div>"
        + (f"<ul class='caption'>{notes}</ul>" if notes else "")
        + "<table class='verdicts' id='freq-table'><thead><tr><th>quantity</th><th>bar</th>"
        "<th>band judged, rad/s</th><th>coherence min</th><th>coherence mean</th>"
        "<th>added delay, ms</th><th>max gain mismatch, dB</th><th>max phase mismatch, deg</th>"
        "<th>MUAD margin left, %</th><th>verdict</th><th>why</th></tr></thead><tbody>"
        + "".join(rows) + "</tbody></table>" + figure)


def _pitch_rate_note(quantities: Mapping[str, Any]) -> str:
    """What the sweep's pitch rate compares: what the run's pitch-rate error is judged on."""
    q = quantities.get("q_deg_s")
    if q is None:
        return ""
    if q.get("host_signal") == "host/q_deg_s":
        return (" The pitch rate compares the model's q with the host's body q: this history, "
                "from an older vsim, has no host/theta_dot_deg_s, so a bank's turn rate "
                "counts in it.")
    return (" The pitch rate is judged as the run's pitch-rate error is: the model's q (its "
            "theta-dot) against the host's Euler pitch rate theta-dot = q cos(phi) - r "
            "sin(phi) (host/theta_dot_deg_s); the host's body q, the same at wings level, "
            "is left to the recording.")


def _sections(
    th: TimeHistory, bar_deg: float | None
) -> tuple[tuple[str, Callable[[], Any | None], str, str | None], ...]:
    """(section name, its figure's draw call, caption, why absent) of every figure, in order.

    ``draw()`` gives None where the run has no signals for the figure; ``why
    absent`` is the line a missing figure still gets: the response-feedback law
    flew the run, but no lateral model was formed beside it (closed loop).
    """
    lateral_why = (f"Model vs host {th.meta.lateral_reference}."
                   if th.meta.lat_law == "feedback" and th.meta.lateral_reference
                   else None)
    fig11 = (("Flight path and speed (Fig. 11)",
              "Followed in six_dof: the direct-lift flap follows the flight path and the "
              "throttle the airspeed (docs/six_dof.md); pitch-angle following leaves these to "
              "the host's own lift-curve slope (seed 001 Sec. 2).")
             if th.meta.vss_mode == "six_dof" else
             ("Responses not followed (Fig. 11)",
              "Pitch-angle following leaves alpha, gamma, h-dot and transient n_z to the "
              "host's own lift-curve slope (seed 001 Sec. 2)."))
    lateral = ("Model (the lateral target flown in the loop by the explicit lateral "
               "follower, from the same wheel, pedal and gust) vs host, surfaces beneath."
               if lateral_in_loop(th) else
               "Model (the lateral target computed after the run for the same inputs, as CAL "
               "did for seed 001 Figs. 15-19) vs host, surfaces beneath."
               + (f" The pilot closes the loop, so the model is restarted from the host's "
                  f"state every {th.meta.lateral_restart_s:g} s (dotted lines): its trace "
                  "jumps there and its error starts again from zero."
                  if th.meta.lateral_restart_s else ""))
    return (
        ("Pitch following", lambda: draw_pitch_following(th, bar_deg),
         "theta_m (model) and theta_a (host) overlaid, error beneath; grey: VSS disengaged.",
         None),
        (fig11[0], lambda: draw_fig11(th), fig11[1], None),
        ("Lateral-directional responses", lambda: draw_lateral(th), lateral, lateral_why),
        ("ILS approach", lambda: draw_ils(th),
         "Dashed: +/-1 dot; beneath, the height against the glide-slope beam and the airspeed "
         "against the task's command. Dash-dot: the task's events (their list below).", None),
        ("Control activity", lambda: draw_controls(th),
         "Pilot inceptors, surface command and position, VSS.", None),
    )


def section_slug(name: str) -> str:
    """A report section's anchor and its exported figure's file name: ``pitch-following``."""
    return name.split(" (")[0].lower().replace(" ", "-")


class FigureShare(Protocol):
    """Another process drawing some of a report's figures while this one draws the rest.

    :class:`vsim.outputs.recording_child.RecordingChild` is one: the recording's child,
    once its recording is written, takes figures from the last one back while this
    process takes them from the first one on (:func:`draw_taken`), each figure once.
    """

    def take(self, index: int) -> bool:
        """Whether this process draws figure ``index`` (False: the other took it)."""
        ...

    def drawn(self) -> Mapping[int, str | None]:
        """The other's figures' markup by index, once drawn; ``{}`` if it failed."""
        ...


def _figures(
    th: TimeHistory, bar_deg: float | None, share: FigureShare | None = None
) -> tuple[tuple[str, str | None, str, str | None], ...]:
    """(section name, figure markup or None, caption, why absent) of every figure, in order.

    The markup is :func:`vsim.core.figures.figure_html`'s inline SVG (see :func:`_sections`).
    With ``share``, this process draws figures from the first on while the other takes
    them from the last back (they meet where one finds the next one taken); any the other
    took but did not send (it failed) are drawn here, so its error is raised here too.
    This process's figures are freed (:func:`_collector_held`) before it waits for the
    other's, which end a run's critical path.
    """
    sections = _sections(th, bar_deg)
    mine: dict[int, str | None] = {}
    with _collector_held():
        for i, section in enumerate(sections):
            if share is not None and not share.take(i):
                break
            mine[i] = _markup(section)
    theirs = share.drawn() if share is not None and len(mine) < len(sections) else {}
    unsent = [i for i in range(len(sections)) if i not in mine and i not in theirs]
    drawn = {**mine, **theirs}
    if unsent:
        with _collector_held():
            drawn.update({i: _markup(sections[i]) for i in unsent})
    return tuple((name, drawn[i], caption, why_absent)
                 for i, (name, _, caption, why_absent) in enumerate(sections))


def draw_taken(th: TimeHistory, case: str | None, take: Callable[[int], bool]
               ) -> dict[int, str | None]:
    """The report's figures this process takes, from the last one back (the other side of
    :func:`_figures`' ``share``): markup (None: no figure) by index.

    Parameters
    ----------
    th : TimeHistory
    case : str, optional
        The test-input case, as :func:`build_report`'s.
    take : callable
        ``take(index)``: True when this process draws that figure; the first False ends.
    """
    sections = _sections(th, _cal_bar_deg(case))
    out: dict[int, str | None] = {}
    with _collector_held():
        for i in reversed(range(len(sections))):
            if not take(i):
                break
            out[i] = _markup(sections[i])
    return out


def _markup(section: tuple[str, Callable[[], Any], str, str | None]) -> str | None:
    """One section's figure as inline SVG markup; None when it has none."""
    fig = _drawn(section[1])
    return None if fig is None else figure_html(fig, section[0])


def _drawn(draw: Callable[[], Any], dpi: float | None = None) -> Any:
    """A section's figure drawn and fitted to ``dpi``'s pixels (default the figure's own:
    the report's), its unlabelled time axes as lines; None when it has none."""
    fig = draw()
    if fig is not None:
        fit_to_pixels(fig, fig.dpi if dpi is None else dpi)
        unlabelled_x_axes_as_lines(fig)
    return fig


def _cal_bar_deg(case: str | None) -> float | None:
    """CAL's theta-error bar for a test-input case (models/tolerances.toml), deg."""
    from vsim.analysis.metrics import load_tolerances

    if not case:
        return None
    return load_tolerances()["following"].get("theta_error_max_deg", {}).get("cal", {}).get(case)


#: File formats :func:`export_figures` writes, and the PNG's resolution.
EXPORT_FORMATS = ("png", "svg")
EXPORT_PNG_DPI = 150


def export_figures(th: TimeHistory, out_dir: str | Path, fmt: str = "png",
                   case: str | None = None) -> list[Path]:
    """The report's figures as files of their own, for slides and memos.

    Writes ``out_dir/figures/<section>.<fmt>`` (``pitch-following.png``,
    ``ils-approach.png``, ...) for every figure the run's report draws; PNG at
    :data:`EXPORT_PNG_DPI` dpi, SVG with its text as text.

    Parameters
    ----------
    th : TimeHistory
    out_dir : path
        The run folder.
    fmt : {"png", "svg"}
    case : str, optional
        Test-input case (selects CAL's bar line in the pitch-following figure),
        as for :func:`build_report`.

    Returns
    -------
    list of Path
        The files written, in the report's order.
    """
    from vsim.analysis.metrics import input_case

    if fmt not in EXPORT_FORMATS:
        raise VsimError(f"figure format {fmt!r}: allowed {', '.join(EXPORT_FORMATS)}")
    from vsim.core.paths import output_dir

    folder = output_dir(Path(out_dir) / "figures", "figures folder")  # one line if a file
    written = []
    with _collector_held():
        for name, draw, _, _ in _sections(th, _cal_bar_deg(input_case(th, case))):
            fig = _drawn(draw, EXPORT_PNG_DPI)
            if fig is None:
                continue
            path = folder / f"{section_slug(name)}.{fmt}"
            with svg_settings(name), written_whole(path) as fh:
                fig.savefig(fh, format=fmt, dpi=EXPORT_PNG_DPI,
                            metadata={"Software": None} if fmt == "png" else {"Date": None})
            written.append(path)
    return written


def build_report(
    th: TimeHistory,
    out_dir: str | Path,
    *,
    metrics: Mapping[str, Any],
    rows: Sequence[Mapping[str, Any]],
    case: str | None = None,
    table_i: Mapping[str, Any] | None = None,
    path: str | Path | None = None,
    share: FigureShare | None = None,
) -> Path:
    """Write the self-contained HTML report of one run.

    Parameters
    ----------
    th : TimeHistory
        The run (complete or stopped).
    out_dir : path
        Folder; the file is ``out_dir/report.html`` unless ``path`` is given.
    metrics : mapping
        Flat metrics (:func:`vsim.analysis.metrics.following_metrics` and others).
    rows : sequence of dict
        Verdict rows (:func:`vsim.analysis.metrics.make_row`), shown first.
    case : str, optional
        Test-input case the CAL bars were chosen for.
    table_i : mapping, optional
        Lateral match summary for the Table I section (:func:`table_i_rows`);
        default ``th.meta.table_i``.
    path : path, optional
        Exact file to write.
    share : FigureShare, optional
        Another process that draws some of the figures meanwhile (the recording's
        child): the same page, sooner on two cores.

    Returns
    -------
    Path
    """
    from vsim.analysis.metrics import load_tolerances

    target = Path(path) if path is not None else Path(out_dir) / REPORT_FILE
    target.parent.mkdir(parents=True, exist_ok=True)
    tol = load_tolerances()
    stop_s = float(th.t_s[-1]) if len(th) else 0.0
    parts = _head_html(th, rows, metrics, stop_s)
    parts += _verdicts_html(th, metrics, rows, case)
    parts += _lateral_match_html(th, table_i, tol)
    parts += _figure_sections_html(th, case, share)
    parts.append(frequency_section_html(th))  # a sweep's Bode figure and MUAD verdicts
    parts += _events_html(th, stop_s)
    parts += _run_html(th, stop_s)
    return write_bytes_whole(target, "".join(parts).encode("utf-8"))


def _head_html(th: TimeHistory, rows: Sequence[Mapping[str, Any]], metrics: Mapping[str, Any],
               stop_s: float) -> list[str]:
    """The page's head, title and banners: the run incomplete (at ``stop_s``, s), the verdict."""
    from vsim.analysis.metrics import (
        all_passed,
        by_design_reasons,
        verdict_counts,
        verdict_headline,
    )

    title = html.escape(Path(str(th.meta.scenario or "run")).stem)
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>vsim report: {title}</title>"
        f"<style>{_CSS}</style></head><body>"
    ]
    parts.append(f"<h1>vsim model-following report: {title}</h1>")
    if not th.complete:
        parts.append(
            f"<div class='banner' id='incomplete'>RUN INCOMPLETE: stopped at t = {stop_s:.2f} s"
            f" &mdash; {html.escape(th.failure or 'no reason recorded')}. "
            "Figures and metrics cover "
            f"0 to {stop_s:.2f} s only.</div>"
        )
    headline = verdict_headline(rows, metrics)  # the bars, and the part of the run judged
    if all_passed(rows) is not None or verdict_counts(rows)["not judged"]:
        # green only for every bar met; amber where none is missed but some are not judged
        cls = ("banner ok" if headline.startswith("every bar met") and th.complete else
               "banner unjudged" if headline.startswith("not every bar judged") else "banner")
        reasons = by_design_reasons(rows)  # said once, here
        why = "".join(
            f"<div class='why'{' id=' + repr('by-design') if i == 0 else ''}>"  # the anchor
            f"Not followed by design in {html.escape(title)}: {html.escape(reason)}.</div>"
            for i, (title, reason) in enumerate(reasons))
        parts.append(f"<div class='{cls}' id='overall'>Verdict: {html.escape(headline)}.{why}"
                     "</div>")
    return parts


def _verdicts_html(th: TimeHistory, metrics: Mapping[str, Any],
                   rows: Sequence[Mapping[str, Any]], case: str | None) -> list[str]:
    """The verdicts section: its caption, the turbulence note, the table, configurations."""
    parts = []
    # CAL's bars are per test input case (seed 001's step, doublet and forced cases); a
    # run without one (an ILS approach, a sweep) is judged against Part 60 and vsim's bars
    bar_of = (f"Test input case: <b>{html.escape(case)}</b> (selects CAL's bar). " if case
              else "No CAL bar: CAL's bars are for its test input cases (seed 001's steps, "
              "doublets and forced responses), and this run flies none. ")
    parts.append(
        f"<h2>Verdicts</h2><p class='caption'>{bar_of}Bars: models/tolerances.toml. Mismatch = "
        "model minus host over the engaged part of the run "
        f"({_fmt(metrics.get('engaged_from_s'))} to {_fmt(metrics.get('engaged_to_s'))} s).</p>"
    )
    wind = th.meta.wind
    if isinstance(wind, Mapping) and wind.get("turbulence", "none") != "none":
        parts.append(
            "<p class='caption' id='turbulence'>Flown in "
            f"{html.escape(str(wind.get('severity')))} {html.escape(str(wind['turbulence']))} "
            f"turbulence: {_gust_note(th.meta)}</p>")
    parts.append(verdict_table_html(rows))
    parts.append(_configurations_html(th.meta))  # what the verdicts were flown on
    parts.append(_other_metrics_html(metrics, rows))
    return parts


def _gust_note(meta: Any) -> str:
    """What the model saw of the host's gusts, by VSS mode (docs/six_dof.md)."""
    if getattr(meta, "vss_mode", "pitch") == "six_dof":
        return ("the model flies the host's air (six_dof: the analog computer takes the "
                "host's measured u_g and alpha_g), so alpha, n_z and airspeed are compared "
                "in the same gusts.")
    return ("the host's alpha, n_z and airspeed answer gusts the model does not see (in "
            "pitch-angle following the analog computer has no gust input), so their "
            "mismatches include the host's gust response; pitch attitude is followed "
            "through it.")


def _lateral_match_html(th: TimeHistory, table_i: Mapping[str, Any] | None,
                        tol: Mapping[str, Any]) -> list[str]:
    """The Table I section, or how to get it when the gains were designed at the start."""
    parts = []
    ti = table_i if table_i is not None else th.meta.table_i
    if isinstance(ti, Mapping) and ti.get("vsim"):
        parts.append(_table_i_html(table_i_rows(ti, tol), ti.get("tau_r_target_s"), ti))
    elif lateral_in_loop(th):
        parts.append(
            "<h2>Lateral-directional match (as seed 001 Table I)</h2><p class='caption'>Not "
            "identified: in six_dof the lateral model is followed explicitly in the loop "
            "(<code>vss.lateral = \"explicit\"</code>, docs/six_dof.md), so the host's own "
            "modes are not the model's to identify; the following is in the lateral figure "
            "below. Table I applies to CAL's response feedback "
            "(<code>vss.lateral = \"response\"</code> or pitch mode).</p>")
    elif (th.meta.lat_gains or "").startswith(DESIGNED_AT_START):
        # response feedback on gains no calibration flew: say how to get the comparison
        lat = html.escape(th.meta.lat or "")
        parts.append(
            "<h2>Lateral-directional match (as seed 001 Table I)</h2><p class='caption'>Not "
            f"identified: the response-feedback gains were {html.escape(th.meta.lat_gains)}, "
            "without the calibration flights. <code>vsim calibrate --lat "
            f"{lat} --out DIR</code> flies CAL's calibration manoeuvres, identifies the host's "
            "modes and caches the gains; later runs then show this table.</p>")
    return parts


def _figure_sections_html(th: TimeHistory, case: str | None,
                          share: FigureShare | None = None) -> list[str]:
    """One section per figure, with its caption, or why it is absent."""
    parts = []
    for name, markup, caption, why_absent in _figures(th, _cal_bar_deg(case), share):
        slug = section_slug(name)
        if markup is None:
            if why_absent:
                parts.append(f"<h2 id='{slug}'>{html.escape(name)}</h2>"
                             f"<p class='caption'>{html.escape(why_absent)}</p>")
            continue
        parts.append(
            f"<h2 id='{slug}'>{html.escape(name)}</h2><p class='caption'>{html.escape(caption)}</p>"
            + markup
        )
    return parts



def _events_html(th: TimeHistory, stop_s: float) -> list[str]:
    """The events table, ending with the stop (at ``stop_s``, s) of an incomplete run."""
    parts = []
    if th.events or not th.complete:
        parts.append(
            "<h2>Events</h2><table class='plain'><thead><tr><th>t, s</th><th>kind</th>"
            "<th>message</th></tr></thead><tbody>"
        )
        parts += [
            f"<tr><td>{e.t_s:.2f}</td><td>{html.escape(e.kind)}</td><td>{html.escape(e.message)}</td></tr>"
            for e in th.events
        ]
        if not th.complete:
            parts.append(
                f"<tr><td>{stop_s:.2f}</td><td>stopped</td>"
                f"<td>{html.escape(th.failure or '')}</td></tr>"
            )
        parts.append("</tbody></table>")
    return parts


def _run_html(th: TimeHistory, stop_s: float) -> list[str]:
    """The run's metadata table, a field a row with its unit, and the page's end.

    Angles are in degrees (:func:`in_degrees`: the trim's surfaces were radians); a
    field's unit is its name's suffix, a record's entries each carry their own.
    """
    parts = []
    parts.append("<h2>Run</h2><table class='plain' id='run'><thead><tr><th>field</th>"
                 "<th>value</th><th>unit</th></tr></thead><tbody>")
    meta_rows = in_degrees(th.meta.to_json_dict())
    meta_rows.update(
        {
            "complete": th.complete,
            "samples": len(th),
            "end_s": stop_s,
            "report_written_by": f"vsim {__version__}",
        }
    )
    for k, v in meta_rows.items():
        unit = "" if isinstance(v, Mapping) else split_unit(str(k))[1]
        parts.append(f"<tr><td>{html.escape(str(k))}</td><td>{meta_value_html(v)}</td>"
                     f"<td>{html.escape(unit)}</td></tr>")
    parts.append("</tbody></table></body></html>")
    return parts


def in_degrees(v: Any) -> Any:
    """``v`` with every angle named ``*_rad`` given as ``*_deg`` in degrees, at any depth.

    The trim record keeps JSBSim's radians (``elevator_rad -0.06184``); a test report
    reads degrees (-3.543). A gain per radian (``*_per_rad``) is not an angle and keeps
    its name and value.
    """
    if isinstance(v, Mapping):
        out = {}
        for k, x in v.items():
            key = str(k)
            if (key.endswith("_rad") and not key.endswith("_per_rad")
                    and isinstance(x, int | float) and not isinstance(x, bool)):
                out[key.removesuffix("_rad") + "_deg"] = math.degrees(x)
            else:
                out[k] = in_degrees(x)
        return out
    if isinstance(v, list | tuple):
        return [in_degrees(x) for x in v]
    return v


def meta_value_html(v: Any, digits: int = 4) -> str:
    """A metadata value as a reader wants it: numbers to ``digits`` significant digits,
    a record as its entries, each with its unit (``k_theta -10.46  crossover 10.96 rad/s
    ...``), nested records indented under their name, lists comma-separated; never a
    Python repr.
    """
    if isinstance(v, Mapping):
        if not v:
            return "&ndash;"
        items = []
        for k, x in v.items():
            inner = meta_value_html(x, digits)
            if isinstance(x, Mapping) and x:
                items.append(f"<div class='sub'><b>{html.escape(str(k))}</b>: {inner}</div>")
                continue
            # a name that is all unit (the feel's ``in_per_g``) keeps its name
            whole = dict(UNITS).get(f"_{k}")
            stem, unit = (str(k), whole) if whole else split_unit(str(k))
            if unit and isinstance(x, int | float) and not isinstance(x, bool):
                items.append(f"<span class='kv'><b>{html.escape(stem)}</b> {inner} "
                             f"{html.escape(unit)}</span>")
            else:
                items.append(f"<span class='kv'><b>{html.escape(str(k))}</b> {inner}</span>")
        return " ".join(items)
    if isinstance(v, list | tuple):
        return ", ".join(meta_value_html(x, digits) for x in v) if v else "&ndash;"
    if isinstance(v, float) and math.isfinite(v) and (v == int(v) or abs(v) >= 10**digits) \
            and abs(v) < 1e15:
        return f"{v:.0f}"  # 420.0 reads 420, 27342.52 reads 27343 (not 2.734e+04)
    return _fmt(v, digits)
