"""Campaign summary: objective metrics beside the seed's pilot ratings.

Rows are laid out like seed 001's Tables II and III: one section for the
longitudinal configurations (flown with a lateral base) and one for the
lateral configurations (flown with longitudinal BASE). Each row averages a
configuration pair's runs over scenarios and seeds.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vsim.campaign import RunOutcome

# The approach metric plotted against pilot rating in each section, first found wins.
PRIMARY_LONG = ("gs_dev_rms_dots", "theta_error_rms_deg")
PRIMARY_LAT = ("loc_dev_rms_dots", "bank_max_deg", "theta_error_rms_deg")


def _numeric(metrics: dict[str, Any]) -> dict[str, float]:
    out = {}
    for k, v in metrics.items():
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if math.isfinite(v):
            out[k] = float(v)
    return out


def aggregate(outcomes: Sequence[RunOutcome]) -> list[dict[str, Any]]:
    """One row per (long, lat) pair: run counts and mean of each numeric metric."""
    groups: dict[tuple[str, str], list[RunOutcome]] = defaultdict(list)
    for o in outcomes:
        groups[(str(o.spec.get("long")), str(o.spec.get("lat")))].append(o)
    rows = []
    for (lo, la), runs in sorted(groups.items()):
        ok = [r for r in runs if r.status == "complete"]
        values: dict[str, list[float]] = defaultdict(list)
        for r in ok:
            for k, v in _numeric(r.metrics).items():
                values[k].append(v)
        row: dict[str, Any] = {
            "long": lo,
            "lat": la,
            "runs": len(runs),
            "complete": len(ok),
            "failed": sum(r.status == "failed" for r in runs),
        }
        for k in sorted(values):
            if k in {"complete", "seed"}:
                continue
            row[k] = float(np.mean(values[k]))
        rows.append(row)
    return rows


def _sections(rows: list[dict[str, Any]]) -> tuple[list[dict], list[dict]]:
    longs_per_lat: dict[str, set[str]] = defaultdict(set)
    lats_per_long: dict[str, set[str]] = defaultdict(set)
    for r in rows:
        longs_per_lat[r["lat"]].add(r["long"])
        lats_per_long[r["long"]].add(r["lat"])
    table2 = [r for r in rows if len(longs_per_lat[r["lat"]]) > 1 or len(rows) == 1]
    table3 = [r for r in rows if len(lats_per_long[r["long"]]) > 1]
    return table2, table3


def _ratings(kind: str, name: str) -> dict[str, Any]:
    try:
        from vsim import c5a

        cfg = c5a.long_config(name) if kind == "long" else c5a.lat_config(name)
    except Exception:  # a configuration without seed ratings (e.g. a Ryan 92 target)
        return {}
    out = {
        "rating_mean": getattr(cfg, "rating_mean", None),
        "rating_range": getattr(cfg, "rating_range", None),
        "rating_sd": getattr(cfg, "rating_sd", None),
    }
    if kind == "long":
        out["f_nsp_cps"] = getattr(cfg, "f_nsp_cps", None)
        out["stick_force_lb_per_g"] = getattr(cfg, "stick_force_lb_per_g", None)
        out["stick_travel_in_per_g"] = getattr(cfg, "stick_travel_in_per_g", None)
    else:
        out["tau_r_s"] = getattr(cfg, "tau_r_s", None)
        out["pb2u_max"] = getattr(cfg, "pb2u_max", None)
    return out


def summary_tables(outcomes: Sequence[RunOutcome]) -> dict[str, list[dict[str, Any]]]:
    """The Table II and Table III style sections, ratings merged in."""
    rows = aggregate(outcomes)
    t2, t3 = _sections(rows)
    return {
        "longitudinal": [{**_ratings("long", r["long"]), **r} for r in t2],
        "lateral": [{**_ratings("lat", r["lat"]), **r} for r in t3],
    }


def rank_correlation(rows: list[dict[str, Any]], metric: str) -> float | None:
    """Spearman rank correlation between ``metric`` and the mean pilot rating."""
    pairs = [
        (r[metric], r["rating_mean"])
        for r in rows
        if r.get(metric) is not None and r.get("rating_mean") is not None
    ]
    if len(pairs) < 3:
        return None
    from scipy.stats import spearmanr

    x, y = zip(*pairs, strict=True)
    rho = spearmanr(x, y).statistic
    return None if not np.isfinite(rho) else float(rho)


def _primary(rows: list[dict[str, Any]], choices: Sequence[str]) -> str | None:
    for c in choices:
        if any(c in r for r in rows):
            return c
    return None


def write_summary(outcomes: Sequence[RunOutcome], out_dir: str | Path) -> dict[str, Path]:
    """Write ``summary.csv`` and ``summary.html`` into ``out_dir``.

    Returns
    -------
    dict
        Paths written, keyed ``csv`` and ``html``.
    """
    out = Path(out_dir)
    tables = summary_tables(outcomes)
    every = [dict(section=name, **row) for name, rows in tables.items() for row in rows]
    columns: list[str] = []
    for row in every:
        for k in row:
            if k not in columns:
                columns.append(k)
    csv_path = out / "summary.csv"
    with open(csv_path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in every:
            writer.writerow({k: _fmt(row.get(k)) for k in columns})
    html_path = out / "summary.html"
    html_path.write_text(_html(outcomes, tables))
    return {"csv": csv_path, "html": html_path}


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return f"{v:.6g}"
    return "" if v is None else v


def _figure(tables: dict[str, list[dict[str, Any]]]) -> tuple[str, dict[str, float | None]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    rhos: dict[str, float | None] = {}
    for ax, (name, choices) in zip(
        axes, (("longitudinal", PRIMARY_LONG), ("lateral", PRIMARY_LAT)), strict=True
    ):
        rows = tables[name]
        metric = _primary(rows, choices)
        ax.set_title(f"{name} configurations")
        ax.set_xlabel("mean pilot rating (seed 001)")
        if metric is None:
            ax.text(0.5, 0.5, "no runs", ha="center", transform=ax.transAxes)
            continue
        pts = [
            (r["rating_mean"], r[metric], r["long"] if name == "longitudinal" else r["lat"])
            for r in rows
            if r.get("rating_mean") is not None and r.get(metric) is not None
        ]
        for x, y, label in pts:
            ax.plot(x, y, "o", color="C0")
            ax.annotate(label, (x, y), textcoords="offset points", xytext=(4, 4))
        rho = rank_correlation(rows, metric)
        rhos[name] = rho
        ax.set_ylabel(metric)
        ax.grid(True, alpha=0.3)
        if rho is not None:
            ax.text(0.02, 0.95, f"Spearman rho = {rho:+.2f}", transform=ax.transAxes, va="top")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode(), rhos


def _html(outcomes: Sequence[RunOutcome], tables: dict[str, list[dict[str, Any]]]) -> str:
    png, rhos = _figure(tables)
    n_ok = sum(o.status == "complete" for o in outcomes)
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>vsim campaign summary</title>",
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
        "td,th{border:1px solid #999;padding:3px 6px;text-align:right}th{background:#eee}"
        ".bad{color:#b00}</style></head><body>",
        "<h1>Campaign summary</h1>",
        f"<p>{n_ok} of {len(outcomes)} runs complete.</p>",
    ]
    for name, title in (
        ("longitudinal", "Longitudinal configurations (Table II layout)"),
        ("lateral", "Lateral-directional configurations (Table III layout)"),
    ):
        rows = tables[name]
        if not rows:
            continue
        parts.append(f"<h2>{title}</h2>")
        cols: list[str] = []
        for r in rows:
            cols += [k for k in r if k not in cols]
        parts.append("<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>")
        for r in rows:
            parts.append(
                "<tr>"
                + "".join(f"<td>{html.escape(str(_fmt(r.get(c))))}</td>" for c in cols)
                + "</tr>"
            )
        parts.append("</table>")
        if rhos.get(name) is not None:
            parts.append(
                f"<p>Spearman rank correlation of the plotted metric with mean pilot rating: "
                f"{rhos[name]:+.2f}</p>"
            )
    parts.append(
        f"<h2>Approach metric against pilot rating</h2><img src='data:image/png;base64,{png}'>"
    )
    bad = [o for o in outcomes if o.status != "complete"]
    if bad:
        parts.append(
            "<h2>Runs not complete</h2><table><tr><th>run</th><th>status</th><th>error</th></tr>"
        )
        for o in bad:
            parts.append(
                f"<tr class='bad'><td>{html.escape(o.run_id)}</td><td>{o.status}</td>"
                f"<td>{html.escape(str(o.error or ''))}</td></tr>"
            )
        parts.append("</table>")
    parts.append("</body></html>")
    return "\n".join(parts)
