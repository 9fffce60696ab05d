"""Two runs side by side: what was flown differently, and what it changed.

An engineer who changes one thing (a configuration, a gain, the seed, a
version of vsim) wants the runs' verdicts and metrics next to each other
with their differences, and the setup differences that explain them. This
module reads two runs' ``metrics.json`` (``vsim run`` folders or campaign run
folders) and forms that comparison; ``vsim compare`` prints it.

The comparison is of what the runs wrote, so runs from different vsim
versions compare as long as their ``metrics.json`` parse.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from vsim.core.errors import VsimError
from vsim.core.run_meta import RunMeta
from vsim.core.runfolder import METRICS_FILE

#: Metadata that differs between any two runs, or says how a run was computed and not
#: what was flown: its wall time, and the loop's name that older vsim versions wrote.
_META_IGNORED = ("wall_s", "loop")

#: Setup entries that are the result of an iterative design or trim, not of an input: the
#: host's trim (JSBSim's trim), the pitch-following gains and margins, the ILS pilot's
#: adapted loops, the six_dof design and the lateral calibration. Two runs' values of these
#: count as the same when within :data:`DESIGN_REL_TOL`: the solvers stop at their own
#: tolerance, so a design that met the same target twice (the pilot's 50 deg phase margin:
#: 50.0000002402 and 50.0000001785) is not a setup difference.
_DESIGNED = ("trim", "gains", "pilot", "six_dof", "table_i", "thrust_per_throttle_lbf")

#: Relative tolerance of a designed setup number (of the larger magnitude; 1e-12 absolute
#: near zero): far below any change a user makes, far above the solvers' noise (1e-9).
DESIGN_REL_TOL = 1e-6

#: Metric windows shown only with ``--all``: the same metrics over part of the run.
_WINDOW_PREFIXES = ("after_input/", "approach/", "after_disengage/")


def load_run_metrics(path: str | Path) -> tuple[Path, dict[str, Any]]:
    """A run's ``metrics.json``, from its folder or the file itself.

    Returns
    -------
    (file, data)

    Raises
    ------
    VsimError
        If there is no metrics file there, or it is not a run's metrics.
    """
    target = Path(path)
    file = target if target.suffix == ".json" else target / METRICS_FILE
    if not file.is_file():
        raise VsimError(f"{file}: no {METRICS_FILE} here (a folder written by vsim run, "
                        "vsim report or a campaign run)")
    try:
        data = json.loads(file.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise VsimError(f"{file}: not readable as JSON ({exc})") from None
    except RecursionError:  # the decoder recurses once a level
        raise VsimError(f"{file}: not a run's metrics (nested too deep to read)") from None
    if not isinstance(data, dict) or not isinstance(data.get("metrics"), dict):
        raise VsimError(f"{file}: not a run's metrics (no 'metrics' table)")
    _check_tables(file, data)
    return file, data


def _check_tables(file: Path, data: dict[str, Any]) -> None:
    """The parts of a metrics file the comparison walks: of their kind, or one line."""
    meta = data.get("meta", {})
    if not isinstance(meta, dict):
        raise VsimError(f"{file}: not a run's metrics ('meta' is a {type(meta).__name__}, "
                        "allowed a table)")
    verdicts = data.get("verdicts", [])
    if not isinstance(verdicts, list) or not all(
            isinstance(v, dict) and isinstance(v.get("metric", ""), str) for v in verdicts):
        raise VsimError(f"{file}: not a run's metrics ('verdicts' allowed a list of tables, "
                        "each with a metric name)")


def _flatten(d: Any, prefix: str = "") -> dict[str, Any]:
    """Nested tables as ``a.b.c`` keys; lists kept whole."""
    if not isinstance(d, dict):
        return {prefix.rstrip("."): d}
    out: dict[str, Any] = {}
    for k, v in d.items():
        out.update(_flatten(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def _number(v: Any) -> float | None:
    """A metric's value as a float (booleans are facts, not numbers); None otherwise."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        return None
    return float(v)


def _same(a: Any, b: Any) -> bool:
    fa, fb = _number(a), _number(b)
    if fa is not None and fb is not None:
        return fa == fb or (math.isnan(fa) and math.isnan(fb))
    return a == b


def _same_design(a: Any, b: Any) -> bool:
    """Two designed setup numbers within :data:`DESIGN_REL_TOL` (else :func:`_same`)."""
    fa, fb = _number(a), _number(b)
    if fa is None or fb is None or not (math.isfinite(fa) and math.isfinite(fb)):
        return _same(a, b)
    return abs(fa - fb) <= max(DESIGN_REL_TOL * max(abs(fa), abs(fb)), 1e-12)


def setup_differences(meta_a: dict[str, Any], meta_b: dict[str, Any]) -> list[dict[str, Any]]:
    """The metadata entries that differ between two runs (``key``, ``a``, ``b``).

    A key one run lacks is listed with None on that side. Wall times and which loop
    flew the run (the same bits either way) are left out; a designed number
    (:data:`_DESIGNED`: trim, gains, the pilot's loops) differs only beyond
    :data:`DESIGN_REL_TOL` relative.
    """
    fa, fb = _flatten(meta_a), _flatten(meta_b)
    out = []
    for key in sorted(set(fa) | set(fb)):
        if key in _META_IGNORED:
            continue
        a, b = fa.get(key), fb.get(key)
        same = _same_design if key.split(".", 1)[0] in _DESIGNED else _same
        if not same(a, b):
            out.append({"key": key, "a": a, "b": b})
    return out


#: What the comparison shows for each status of :func:`vsim.analysis.metrics.judge_row`.
_VERDICT_WORDS = {"met": "pass", "not met": "fail", "by design": "by design",
                  "not judged": "not judged", "no bar": "-"}


def _verdict_state(v: dict[str, Any], failure: str | None) -> str:
    """A run's verdict on one row, judged again (``failure``: the run's, if it stopped)."""
    from vsim.analysis.metrics import row_status

    return _VERDICT_WORDS[row_status(v, failure)] if v else "absent"


def _failure(d: dict[str, Any]) -> str | None:
    """The run's failure line if its metrics.json says it stopped, else None."""
    if d.get("complete", d["metrics"].get("complete", True)) is not False:
        return None
    return str(d.get("failure") or "no reason recorded")


def compare_runs(a: dict[str, Any], b: dict[str, Any], all_metrics: bool = False
                 ) -> dict[str, Any]:
    """Two runs' metrics side by side.

    Parameters
    ----------
    a, b : dict
        The runs' ``metrics.json`` contents (:func:`load_run_metrics`).
    all_metrics : bool
        Also the metrics over the runs' windows (``after_input/``, ``approach/``).

    Returns
    -------
    dict
        ``runs`` (scenario, configurations, aircraft, VSS mode, seed, completeness of each),
        ``setup`` (:func:`setup_differences`), ``verdicts`` (each bar's metric with
        both values, its bar and both verdicts, ``changed`` when the verdict
        differs), ``metrics`` (every numeric metric either run has: ``a``, ``b``,
        ``delta`` = b - a and ``relative`` = delta / |a| where both are finite
        and a is not zero, ``differs`` when a and b are not the same).
    """
    def run_line(d: dict[str, Any]) -> dict[str, Any]:
        m = RunMeta.from_json_dict(d.get("meta", {}))
        return {
            "scenario_name": m.scenario_name, "long": m.long, "lat": m.lat,
            "aircraft": m.aircraft, "seed": m.seed, "vss_mode": m.vss_mode,
            # a metrics file whose meta lacks it still says at its top which vsim wrote it
            "vsim_version": m.vsim_version or d.get("vsim_version"),
            "complete": bool(d.get("complete", d["metrics"].get("complete", True))),
            "failure": d.get("failure"),
        }

    verdicts = []
    va = {v["metric"]: v for v in a.get("verdicts", []) if isinstance(v, dict) and "metric" in v}
    vb = {v["metric"]: v for v in b.get("verdicts", []) if isinstance(v, dict) and "metric" in v}
    for name in [*va, *(n for n in vb if n not in va)]:
        x, y = va.get(name, {}), vb.get(name, {})
        state_a, state_b = _verdict_state(x, _failure(a)), _verdict_state(y, _failure(b))
        if {state_a, state_b} <= {"-", "absent"}:
            continue  # a metric without a bar on either side is in ``metrics``
        bar = next((s.get(k) for s in (x, y) for k in ("bar_part60", "bar_cal")
                    if s.get(k) is not None), None)
        verdicts.append({
            "metric": name, "unit": x.get("unit") or y.get("unit") or "",
            "a": x.get("value"), "b": y.get("value"), "bar": bar,
            "a_verdict": state_a, "b_verdict": state_b, "changed": state_a != state_b,
        })
    ma, mb = a["metrics"], b["metrics"]
    metrics = []
    for name in [*ma, *(n for n in mb if n not in ma)]:
        if not all_metrics and name.startswith(_WINDOW_PREFIXES):
            continue
        x, y = _number(ma.get(name)), _number(mb.get(name))
        if x is None and y is None:
            if name in ma and name in mb and not _same(ma[name], mb[name]):
                metrics.append({"metric": name, "a": ma[name], "b": mb[name],
                                "delta": None, "relative": None, "differs": True})
            continue
        delta = rel = None
        if x is not None and y is not None and math.isfinite(x) and math.isfinite(y):
            delta = y - x
            rel = delta / abs(x) if x != 0.0 else None
        a_val = x if x is not None else ma.get(name)
        b_val = y if y is not None else mb.get(name)
        metrics.append({"metric": name, "a": a_val, "b": b_val, "delta": delta,
                        "relative": rel, "differs": not _same(a_val, b_val)})
    return {
        "runs": {"a": run_line(a), "b": run_line(b)},
        "setup": setup_differences(a.get("meta", {}), b.get("meta", {})),
        "verdicts": verdicts,
        "metrics": metrics,
    }


def _fmt(v: Any, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.{digits}g}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_fmt(x, digits) for x in v) + "]"
    return str(v)


def format_comparison(c: dict[str, Any], label_a: str, label_b: str,
                      changed_only: bool = False) -> str:
    """The comparison as text: the runs, what differs in their setup, verdicts, metrics.

    ``changed_only`` leaves out the metrics equal in both runs.
    """
    lines = []
    for tag, label in (("a", label_a), ("b", label_b)):
        r = c["runs"][tag]
        state = "complete" if r["complete"] else f"INCOMPLETE ({r['failure']})"
        lines.append(f"{tag.upper()}  {label}: {_fmt(r['scenario_name'])}, long {_fmt(r['long'])}"
                     f", lat {_fmt(r['lat'])}, {_fmt(r['aircraft'])}, "
                     f"VSS {_fmt(r.get('vss_mode'))}, seed {_fmt(r['seed'])}, "
                     f"vsim {_fmt(r['vsim_version'])}, {state}")
    lines.append("")
    if c["setup"]:
        lines.append(f"Setup differences ({len(c['setup'])}; designed numbers, such as the "
                     f"trim, gains and the pilot's loops, within {DESIGN_REL_TOL:g} relative "
                     "count as the same):")
        width = max(len(d["key"]) for d in c["setup"])
        for d in c["setup"]:
            a, b = _fmt(d["a"]), _fmt(d["b"])
            if a == b:  # different beyond four digits: show where
                a, b = _fmt(d["a"], 12), _fmt(d["b"], 12)
            lines.append(f"  {d['key']:<{width}}  {a}  ->  {b}")
    else:
        lines.append("Setup: the same in every recorded entry (scenario, configurations, "
                     "seed, gains, trim).")
    if c["verdicts"]:
        lines.append("")
        lines.append("Verdicts (bar: Part 60, else CAL's):")
        width = max(len(v["metric"]) for v in c["verdicts"])
        lines.append(f"  {'metric':<{width}}  {'A':>10}  {'B':>10}  {'bar':>7}  verdict A -> B")
        for v in c["verdicts"]:
            mark = "  <-- changed" if v["changed"] else ""
            lines.append(f"  {v['metric']:<{width}}  {_fmt(v['a']):>10}  {_fmt(v['b']):>10}  "
                         f"{_fmt(v['bar']):>7}  {v['a_verdict']} -> {v['b_verdict']}{mark}")
    rows = [m for m in c["metrics"] if m["differs"] or not changed_only]
    lines.append("")
    if rows:
        lines.append("Metrics:" if not changed_only else "Metrics that differ:")
        width = max(len(m["metric"]) for m in rows)
        lines.append(f"  {'metric':<{width}}  {'A':>10}  {'B':>10}  {'B - A':>10}  {'change':>8}")
        for m in rows:
            rel = "" if m["relative"] is None else f"{100.0 * m['relative']:+.1f} %"
            delta = "" if m["delta"] is None else f"{m['delta']:+.4g}"
            lines.append(f"  {m['metric']:<{width}}  {_fmt(m['a']):>10}  {_fmt(m['b']):>10}  "
                         f"{delta:>10}  {rel:>8}")
    else:
        lines.append("Metrics: all equal." if changed_only else "Metrics: none.")
    return "\n".join(lines)
