"""Figures outside pyplot, and their HTML form: what every vsim figure is drawn on.

The run report (vsim.outputs.report), the campaign summary (vsim.campaign.summary) and a sweep's
plane (vsim.campaign.sweep) embed their figures in HTML as inline SVG. A figure made
without pyplot leaves no figure manager to create and close per figure, and
no global state for campaign workers to share; its Agg canvas serves the
callers that save a PNG file (``vsim hq --figure``).
"""

from __future__ import annotations

import functools
import html
import io
import re
from typing import Any

PNG_DPI = 100  # a PNG file's resolution: the report's 9.5 in are 950 pixels


def new_figure(width_in: float, height_in: float) -> Any:
    """An Agg figure of ``width_in`` x ``height_in`` inches at :data:`PNG_DPI`."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=PNG_DPI)
    FigureCanvasAgg(fig)
    return fig


def figure_path(path: str, option: str = "--figure", formats: tuple[str, ...] = ("png",)) -> str:
    """A figure file the user named, checked before any work: one line if it cannot be.

    Its suffix must be one of ``formats`` (matplotlib would otherwise append one, or
    refuse an unknown one only after the work), and its folder must exist.

    Raises
    ------
    VsimError
        Naming the option, the path and the allowed formats.
    """
    from pathlib import Path

    from vsim.core.errors import VsimError

    file = Path(path)
    dotted = [f".{f}" for f in formats]
    allowed = " or ".join([", ".join(dotted[:-1]), dotted[-1]] if len(dotted) > 1 else dotted)
    if path.endswith(("/", "\\")) or file.suffix.lower().lstrip(".") not in formats:
        raise VsimError(f"{option} {path}: allowed a {allowed} file")
    if file.is_dir():
        raise VsimError(f"{option} {path}: a folder; give a {allowed} file")
    if not file.parent.is_dir():
        raise VsimError(f"{option} {path}: no folder {file.parent} to write it into")
    return path


def legend_above(ax: Any, fontsize: float = 7.0) -> Any | None:
    """The panel's legend in one row just above it, left-aligned: it covers no trace.

    A legend inside the axes covered the traces where they ran (the lateral overlays'
    first seconds, the throttle's top, the ILS speed at the flare), and ``loc="best"``
    searches every vertex of a long trace for a place. Above the panel there is no data:
    a stack's panels have a gap between them (the shared time axis labels only the
    bottom one) and the first panel has the title's margin. Entries are side by side,
    without a frame; a panel without labelled artists gets none (None).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    fontsize : float
        Of the entries, pt.
    """
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return ax.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                     ncol=len(handles), fontsize=fontsize, frameon=False, borderaxespad=0.15,
                     borderpad=0.1, handlelength=1.8, handletextpad=0.5, columnspacing=1.2)


def figure_html(fig: Any, name: str) -> str:
    """The figure as inline SVG for an HTML page, in ``<div class='figure'>`` labelled ``name``.

    Vector, not raster: the figure stays sharp at any zoom and in print, and its
    labels are text the browser draws (so a page search finds them), in the
    font family matplotlib lays them out with, falling back to sans-serif.
    Writing it skips Agg's rasterization, glyph rendering and PNG encoding:
    the run report's four figures took 0.47-0.51 s instead of 0.82-0.93 s (the
    main job's 369 s ILS approach, 15 Dec 2026). The same figure gives the same
    markup: its clip-path and marker ids are hashed from ``name`` (so two
    figures of one page never share one), and matplotlib's other element ids,
    which every figure repeats and nothing refers to, are left out.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    name : str
        What the figure shows: its accessible label and its ids' salt.
    """
    buf = io.StringIO()
    with svg_settings(name):
        fig.savefig(buf, format="svg", metadata=dict.fromkeys(_SVG_METADATA))
    svg = buf.getvalue()
    # an XML declaration, a DOCTYPE and namespaces are XML's: HTML's parser knows <svg>
    svg = svg[svg.index("<svg"):].replace(f' xmlns:xlink="{_XLINK}"', "").replace(
        f' xmlns="{_SVG_NS}"', "").replace("xlink:href=", "href=")
    used = set(re.findall(r"url\(#([^)]+)\)", svg)) | set(re.findall(r'href="#([^"]+)"', svg))
    svg = re.sub(r' id="([^"]+)"', lambda m: m.group(0) if m.group(1) in used else "", svg)
    svg = re.sub(r' d="([^"]*)"', _short_path, svg)
    return f"<div class='figure' role='img' aria-label='{html.escape(name)}'>{svg}</div>"


def _short_path(m: re.Match[str]) -> str:
    """A path's ``d`` in fewer bytes, drawn the same: a tenth of a point, relative line-tos.

    matplotlib writes six decimals of a point (1/720000 in) and an absolute ``L`` before
    every vertex; a tenth of a point is a seventh of a pixel on screen. A path of lines
    alone is written as each subpath's ``M`` and then one ``l`` with the steps between
    the vertices as rounded (whole tenths, so the steps add up to the vertices exactly,
    no drift): a trace's neighbouring vertices are a few points apart, so a step is
    shorter than a position. The main job's report: 2.04 MB to 1.18 MB with rounding
    and implicit line-tos; 1.10 MB to 0.77 MB with the relative steps.
    """
    d = m.group(1)
    if set(_LETTERS.findall(d)) <= {"M", "L"}:
        return f' d="{_relative_lines(d)}"'
    return f' d="{_TO_TENTH.sub(_first_group, d)}"'


_LETTERS = re.compile(r"[A-Za-z]")
_TO_TENTH = re.compile(r"(\d+\.\d)\d+")


def _first_group(m: re.Match[str]) -> str:
    return m.group(1)


def _relative_lines(d: str) -> str:
    """An ``M``/``L`` path as ``M x y l dx dy ...`` per subpath, in tenths of a point.

    Each coordinate is cut (not rounded) to its tenth, as the decimal text is: in
    numpy, a whole figure's paths at once took 0.85 s in Python's loops (the five
    figures of a 300-s ILS report, a loaded machine). numpy's own parser reads the
    numbers and the steps' text is looked up a step at a time: the main job's
    biggest figure took 31 ms here with a regular expression and a call a number,
    10 ms so (340 s flown).
    """
    import numpy as np

    out = []
    for sub in d.split("M"):
        v = np.fromstring(sub.replace("L", " "), sep=" ")
        if len(v) < 2:
            continue
        v = v * 10.0
        # matplotlib writes at most six decimals, so 1e-7 of a tenth lifts a cut
        # that the binary product left a hair below its whole number, and no other
        nums = np.trunc(v + np.copysign(1e-7, v)).astype(np.int64)
        x, y = nums[0::2], nums[1::2]
        parts = [f"M{_tenths(int(x[0]))} {_tenths(int(y[0]))}"]
        if len(x) > 1:
            m = min(len(x), len(y))
            steps = np.column_stack([np.diff(x[:m]), np.diff(y[:m])]).ravel()
            parts.append("l" + _joined(steps))
        out.append("".join(parts))
    return "".join(out)


@functools.lru_cache(maxsize=8192)
def _tenths(n: int) -> str:
    """``n`` tenths as the shortest decimal: 15 -> ``1.5``, 4 -> ``.4``, -20 -> ``-2``.

    Cached: a trace's steps are a few hundred distinct small numbers, met thousands of
    times a figure.
    """
    sign, a = ("-" if n < 0 else ""), abs(n)
    whole, frac = divmod(a, 10)
    if not frac:
        return f"{sign}{whole}"
    return f"{sign}{whole if whole else ''}.{frac}"


def _spaced(n: int) -> str:
    """``n`` tenths as it follows another number: after a space, or after none if
    negative (the path grammar's minus ends the number before it)."""
    text = _tenths(n)
    return text if n < 0 else " " + text


#: The steps :func:`_step_texts` holds the text of, tenths of a point either way: a
#: trace's steps between neighbouring vertices are a few points (a figure is 500-700
#: points wide); a longer one is written by :func:`_spaced` itself.
_STEP_SPAN = 2048


@functools.cache
def _step_texts() -> Any:
    """Each step's :func:`_spaced` text, ``-_STEP_SPAN`` tenths first (an object array)."""
    import numpy as np

    return np.array([_spaced(n) for n in range(-_STEP_SPAN, _STEP_SPAN + 1)], dtype=object)


def _joined(steps: Any) -> str:
    """Numbers in tenths (an int64 array) joined as the path grammar allows: no space
    before a minus."""
    import numpy as np

    at = steps + _STEP_SPAN
    near = (at >= 0) & (at <= 2 * _STEP_SPAN)
    if near.all():
        texts = _step_texts()[at]
    else:
        texts = np.empty(len(steps), dtype=object)
        texts[near] = _step_texts()[at[near]]
        texts[~near] = [_spaced(n) for n in steps[~near].tolist()]
    joined = "".join(texts.tolist())
    return joined[1:] if joined.startswith(" ") else joined


def svg_settings(name: str) -> Any:
    """matplotlib's settings for vsim's SVG: text as text, ids hashed from ``name``.

    A context manager; the same figure then writes the same bytes.
    """
    import matplotlib

    return matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": f"vsim:{name}"})


_SVG_NS, _XLINK = "http://www.w3.org/2000/svg", "http://www.w3.org/1999/xlink"

#: matplotlib's default SVG metadata (creator, date, format, type), all left out.
_SVG_METADATA = ("Creator", "Date", "Format", "Type")

#: The page style a figure needs: as wide as the column, in proportion.
FIGURE_CSS = ".figure svg{display:block;max-width:100%;height:auto;border:1px solid #ddd;" \
             "margin:.4em 0}"
