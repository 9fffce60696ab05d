"""A campaign flown in more than one VSS mode: the modes side by side.

``[[matrix]] vss_mode = ["pitch", "six_dof"]`` flies each configuration, scenario and
seed in both modes (docs/six_dof.md). The campaign summary's tables stay the seed's
programme (the ``pitch`` runs, Tables II and III); this module adds two tables: for each
configuration pair and scenario, the mean of the pilot model's objective metrics and of
the following errors in each mode, and the change. Each other mode's runs get a summary
of their own in ``<out>/<mode>/``.

Only runs judged whole enter a mean: a run the safety pilot disengaged flew its end with
the host on its own, so its pilot metrics and errors are not the mode's; it is counted
beside the means (``whole@<mode>`` of ``runs@<mode>``) and its engaged time shown.
"""

from __future__ import annotations

import html
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.errors import finite_number
from vsim.core.labels import readable, significant

#: The mode of a run whose spec names none (its scenario's default).
DEFAULT_MODE = "pitch"
#: What the side-by-side table shows: the pilot model's objective metrics (seed 001
#: Sec. 4's task), then the mismatches six_dof is built to remove.
PILOT_METRICS = (
    "gs_dev_rms_dots", "loc_dev_rms_dots", "stick_rms_in", "stick_rate_rms_in_s",
    "pilot_nz_rms_g", "touchdown_sink_fps",
)
FOLLOWING_ERRORS = (
    "alpha_error_max_deg", "n_z_error_max_g", "vt_error_max_fps", "gamma_error_max_deg",
    "h_dot_error_max_fps", "theta_error_max_deg",
)
COMPARED = PILOT_METRICS + FOLLOWING_ERRORS
#: Quantities in one table of the page: three of (modes + change) columns fit 1,150 px.
PER_TABLE = 3


def mode_of(outcome: Any) -> str:
    """The VSS mode a campaign run was flown in (its spec's, else :data:`DEFAULT_MODE`)."""
    return str(outcome.spec.get("vss_mode") or DEFAULT_MODE)


def split_by_mode(outcomes: Sequence[Any]) -> dict[str, list[Any]]:
    """The runs by VSS mode, :data:`DEFAULT_MODE` first."""
    by: dict[str, list[Any]] = defaultdict(list)
    for o in outcomes:
        by[mode_of(o)].append(o)
    return dict(sorted(by.items(), key=lambda kv: (kv[0] != DEFAULT_MODE, kv[0])))


def partly_judged(outcome: Any) -> bool:
    """The run's verdicts judged only part of it (``judged_partly`` in its metrics).

    A safety-pilot trip, an engage after the test input, a stop: its verdicts are
    no pass, whatever its means (:func:`vsim.analysis.metrics.judged_span`).
    """
    return outcome.metrics.get("judged_partly") is True


def judged_whole(outcome: Any) -> bool:
    """A complete run whose verdicts judged all of it (the VSS engaged throughout)."""
    return outcome.status == "complete" and not partly_judged(outcome)


def _stem(outcome: Any) -> str:
    return Path(str(outcome.spec.get("scenario", ""))).stem


def mode_table(outcomes: Sequence[Any]) -> list[dict[str, Any]]:
    """One row per (long, lat, scenario): each :data:`COMPARED` metric's mean over the
    runs of each mode judged whole (``<metric>@<mode>``; :func:`judged_whole`) and, with
    two modes, the change from the first to the second (``<metric>@change``); the
    complete runs (``runs@<mode>``), those judged whole (``whole@<mode>``) and the
    shortest engaged time, s (``engaged_s@<mode>``)."""
    modes = list(split_by_mode(outcomes))
    groups: dict[tuple[str, str, str], dict[str, list[Any]]] = defaultdict(
        lambda: defaultdict(list))
    for o in outcomes:
        if o.status == "complete":
            key = (str(o.spec.get("long")), str(o.spec.get("lat")), _stem(o))
            groups[key][mode_of(o)].append(o)
    rows = []
    for (lo, la, stem), by in sorted(groups.items()):
        row: dict[str, Any] = {"long": lo, "lat": la, "scenario": stem}
        for m in modes:
            runs = by.get(m, [])
            row[f"runs@{m}"] = len(runs)
            row[f"whole@{m}"] = sum(judged_whole(o) for o in runs)
            engaged = [finite_number(o.metrics.get("engaged_s")) for o in runs]
            row[f"engaged_s@{m}"] = min((e for e in engaged if e is not None), default=None)
        for metric in COMPARED:
            means = {m: _mean([o for o in by.get(m, []) if judged_whole(o)], metric)
                     for m in modes}
            for m in modes:
                row[f"{metric}@{m}"] = means[m]
            if len(modes) == 2 and None not in means.values():
                row[f"{metric}@change"] = means[modes[1]] - means[modes[0]]
        rows.append(row)
    return rows


def _mean(runs: Sequence[Any], metric: str) -> float | None:
    vals = [float(r.metrics[metric]) for r in runs
            if isinstance(r.metrics.get(metric), int | float)
            and math.isfinite(float(r.metrics[metric]))]
    return float(np.mean(vals)) if vals else None


def mode_table_html(rows: Sequence[dict[str, Any]], modes: Sequence[str]) -> list[str]:
    """The side-by-side section of the summary page (empty without rows): the pilot
    model's metrics and the following errors, three quantities a table (each still
    scrolls in its box if wider than the page), the runs judged whole in each mode first."""
    if not rows or len(modes) < 2:
        return []
    out = ["<h2 id='vss-modes'>VSS modes side by side</h2>",
           "<p class='note'>The same configurations, scenarios and seeds flown in each VSS "
           f"mode ({', '.join(modes)}; docs/six_dof.md): mean over the runs judged whole, "
           "the VSS engaged throughout. A run the safety pilot disengaged is counted under "
           "'judged whole' with its engaged time, and left out of the means: its end was "
           "flown by the host on its own. The tables above are the first mode's; each other "
           "mode's runs have their own summary in its folder.</p>"]
    for title, metrics in (("The pilot model's objective metrics", PILOT_METRICS),
                           ("The following errors", FOLLOWING_ERRORS)):
        shown = [m for m in metrics if any(r.get(f"{m}@{x}") is not None
                                           for r in rows for x in modes)]
        if shown:  # three quantities a table: it fits the page and its print
            out.append(f"<h3>{html.escape(title)}</h3>")
            for k in range(0, len(shown), PER_TABLE):
                out += _table(rows, modes, shown[k:k + PER_TABLE])
    return out


def _table(rows: Sequence[dict[str, Any]], modes: Sequence[str], shown: Sequence[str]
           ) -> list[str]:
    cols = (*modes, "change")
    head = (f"<th colspan='{len(modes)}'>judged whole (engaged, s)</th>"
            + "".join(f"<th colspan='{len(cols)}' title='{html.escape(m)}'>"
                      f"{html.escape(readable(m))}</th>" for m in shown))
    sub = "".join(f"<th>{html.escape(m)}</th>" for m in modes) + "".join(
        f"<th>{html.escape(x)}</th>" for _ in shown for x in cols)
    out = ["<div class='scroll'><table>",
           f"<tr><th rowspan='2'>long / lat</th><th rowspan='2'>scenario</th>{head}</tr>",
           f"<tr>{sub}</tr>"]
    for r in rows:
        whole = "".join(_whole_cell(r, m) for m in modes)
        cells = "".join(_cell(r.get(f"{m}@{x}")) for m in shown for x in cols)
        out.append(f"<tr><td>{html.escape(r['long'])} / {html.escape(r['lat'])}</td>"
                   f"<td>{html.escape(r['scenario'])}</td>{whole}{cells}</tr>")
    out.append("</table></div>")
    return out


def _whole_cell(row: dict[str, Any], mode: str) -> str:
    whole, runs = row.get(f"whole@{mode}", 0), row.get(f"runs@{mode}", 0)
    text = f"{whole} of {runs}"
    engaged = row.get(f"engaged_s@{mode}")
    if whole < runs and engaged is not None:
        text += f" ({significant(engaged)})"
    style = "" if whole == runs else " class='amber'"
    return f"<td{style}>{html.escape(text)}</td>"


def _cell(v: Any) -> str:
    return "<td>-</td>" if v is None else f"<td>{html.escape(significant(float(v)))}</td>"
