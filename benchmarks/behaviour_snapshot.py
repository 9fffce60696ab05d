"""What vsim computes, recorded and compared across a refactoring (not a test).

``record`` flies every shipped scenario (each ``scenarios/*.toml`` that is not a
campaign) and ``vsim calibrate --lat T --no-write``, and writes each run's flat
metrics (``metrics.json["metrics"]``) into one JSON file. ``compare`` reads two such
files and prints, per run, the metrics that differ: bit for bit (``same``), within
``--rel`` (default 1e-9 relative: a changed arithmetic order) or beyond it. It exits 1
when any metric is beyond ``--rel``, appears in one file only, or a run is missing.

    python benchmarks/behaviour_snapshot.py record before.json
    ... refactor ...
    python benchmarks/behaviour_snapshot.py record after.json
    python benchmarks/behaviour_snapshot.py compare before.json after.json

While iterating, ``--only`` flies (or compares) the named runs alone, e.g. ``--only
long_forced_case5.toml,"calibrate --lat T"``: ``compare --only`` leaves the other runs
of a full recording out.

A run's wall time and the output phase's cost are left out: they are the machine's.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: Metrics that measure the machine, not the physics.
MACHINE_KEYS = ("wall_s", "output_cost", "realtime", "_cost_s")
#: The calibration run's name in a recording.
CALIBRATION = "calibrate --lat T"


def run_scenarios() -> list[Path]:
    """The shipped scenario files a single ``vsim run`` flies (campaign files left out)."""
    files = sorted((ROOT / "scenarios").glob("*.toml"))
    return [f for f in files if "campaign" not in tomllib.loads(f.read_text(encoding="utf-8"))]


def _vsim(args: list[str]) -> None:
    done = subprocess.run([sys.executable, "-m", "vsim", *args], capture_output=True,
                          text=True, stdin=subprocess.DEVNULL)
    if done.returncode not in (0, 1):  # 1: a run that ended incomplete is still a result
        raise SystemExit(f"vsim {' '.join(args)}: exit {done.returncode}\n{done.stderr}")


def _metrics(folder: Path) -> dict:
    doc = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    flat = doc.get("metrics", doc)
    return {k: v for k, v in flat.items()
            if not any(m in k for m in MACHINE_KEYS) and not isinstance(v, dict | list)}


def record(path: Path, only: set[str] | None = None) -> None:
    """Fly every run (or those named in ``only``) and write their metrics to ``path``."""
    out: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for scen in run_scenarios():
            if only is not None and scen.name not in only:
                continue
            folder = Path(tmp) / scen.stem
            _vsim(["run", str(scen), "--out", str(folder)])
            out[scen.name] = _metrics(folder)
            print(f"{scen.name}: {len(out[scen.name])} metrics", flush=True)
        folder = Path(tmp) / "calibrate_T"
        if only is not None and CALIBRATION not in only:
            path.write_text(json.dumps(out, indent=1, sort_keys=True), encoding="utf-8")
            print(f"{len(out)} runs -> {path}")
            return
        _vsim(["calibrate", "--lat", "T", "--no-write", "--out", str(folder)])
        out[CALIBRATION] = _metrics(folder)
    path.write_text(json.dumps(out, indent=1, sort_keys=True), encoding="utf-8")
    print(f"{len(out)} runs -> {path}")


def _differs(a: object, b: object, rel: float) -> str:
    if a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a)
                  and math.isnan(b)):
        return "same"
    if isinstance(a, int | float) and isinstance(b, int | float) and not isinstance(a, bool):
        scale = max(abs(a), abs(b))
        return "within" if abs(a - b) <= rel * scale else "beyond"
    return "beyond"


def compare(a_path: Path, b_path: Path, rel: float, only: set[str] | None = None) -> int:
    """Print what differs between two recordings (of the runs in ``only``, if given); 1
    if anything is beyond ``rel``."""
    a = json.loads(a_path.read_text(encoding="utf-8"))
    b = json.loads(b_path.read_text(encoding="utf-8"))
    if only is not None:
        a = {k: v for k, v in a.items() if k in only}
        b = {k: v for k, v in b.items() if k in only}
    bad = 0
    for run in sorted(set(a) | set(b)):
        if run not in a or run not in b:
            print(f"{run}: only in {'B' if run not in a else 'A'}")
            bad += 1
            continue
        counts = {"same": 0, "within": 0, "beyond": 0}
        for key in sorted(set(a[run]) | set(b[run])):
            if key not in a[run] or key not in b[run]:
                print(f"  {run}: {key} only in {'B' if key not in a[run] else 'A'}")
                bad += 1
                continue
            verdict = _differs(a[run][key], b[run][key], rel)
            counts[verdict] += 1
            if verdict != "same":
                print(f"  {run}: {key} {a[run][key]!r} -> {b[run][key]!r} ({verdict})")
            bad += verdict == "beyond"
        print(f"{run}: {counts['same']} same, {counts['within']} within {rel:g}, "
              f"{counts['beyond']} beyond")
    return 1 if bad else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="fly every shipped run and write its metrics")
    rec.add_argument("out", type=Path)
    rec.add_argument("--only", help="comma-separated runs (scenario file names, "
                     f"{CALIBRATION!r}); default every run")
    cmp_ = sub.add_parser("compare", help="what differs between two recordings")
    cmp_.add_argument("a", type=Path)
    cmp_.add_argument("b", type=Path)
    cmp_.add_argument("--rel", type=float, default=1e-9)
    cmp_.add_argument("--only", help="comma-separated runs to compare; default every run")
    args = parser.parse_args()
    only = set(args.only.split(",")) if args.only else None
    if args.command == "record":
        record(args.out, only)
        return 0
    return compare(args.a, args.b, args.rel, only)


if __name__ == "__main__":
    sys.exit(main())
