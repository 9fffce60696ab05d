"""Campaign benchmark (not a test): the four numbers issue 8 asks for, in one run.

(a) emulation step rate as a ratio to bare JSBSim stepping of the same host;
(b) one ILS approach's wall time and its real-time factor;
(c) campaign throughput with 1 and 2 workers, and the scaling efficiency;
(d) peak memory per worker.

    python benchmarks/campaign_bench.py [--aircraft B26] [--runs 4] [--duration 420]

Prints a table; numbers depend on the machine, so they are reported, never
asserted.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ILS = ROOT / "scenarios" / "ils_standard.toml"


def bare_step_rate(aircraft: str, n: int) -> float:
    """Steps per second of the host alone: JSBSim's own step, trimmed, hands off."""
    from vsim.flight import FlightCondition
    from vsim.host import Host

    host = Host(aircraft)
    host.trim(FlightCondition())
    t0 = time.perf_counter()
    for _ in range(n):
        host.step()
    return n / (time.perf_counter() - t0)


def emulation(aircraft: str, duration_s: float) -> dict[str, float]:
    """One approach: loop-only step rate, and wall time with all outputs written."""
    from vsim.outputs import write_outputs
    from vsim.runner import run
    from vsim.scenario import load_scenario

    scenario = load_scenario(ILS, aircraft=aircraft, duration_s=duration_s)
    t0 = time.perf_counter()
    th = run(scenario)
    t_run = time.perf_counter() - t0
    out = Path(tempfile.mkdtemp(prefix="vsim-bench-"))
    try:
        t1 = time.perf_counter()
        th.save(out)
        write_outputs(th, out, recording=True, report=True)
        t_out = time.perf_counter() - t1
    finally:
        shutil.rmtree(out, ignore_errors=True)
    sim_s = float(th.t_s[-1] - th.t_s[0])
    return {
        "steps": len(th),
        "sim_s": sim_s,
        "run_wall_s": t_run,
        "outputs_wall_s": t_out,
        "step_rate": len(th) / t_run,
        "rt_factor": sim_s / (t_run + t_out),
        "rt_factor_loop": sim_s / t_run,
    }


def campaign_throughput(
    aircraft: str, runs: int, duration_s: float, workers: int
) -> dict[str, float]:
    """Runs per minute of a campaign of ``runs`` approaches on a local cluster."""
    from vsim.campaign import load_campaign, run_campaign

    work = Path(tempfile.mkdtemp(prefix="vsim-bench-camp-"))
    try:
        shutil.copy(ILS, work / "ils_standard.toml")
        (work / "camp.toml").write_text(
            "[campaign]\n"
            f'name = "bench"\nseeds = {runs}\naircraft = "{aircraft}"\nduration_s = {duration_s}\n'
            '[[matrix]]\nlong = ["F"]\nlat = ["T"]\nscenarios = ["ils_standard.toml"]\n'
        )
        camp = load_campaign(work / "camp.toml")
        t0 = time.perf_counter()
        outcomes = run_campaign(camp, work / "out", workers=workers)
        wall = time.perf_counter() - t0
    finally:
        shutil.rmtree(work, ignore_errors=True)
    ok = sum(o.status == "complete" for o in outcomes)
    return {
        "wall_s": wall,
        "runs_per_min": 60.0 * ok / wall,
        "complete": ok,
        "peak_rss_mb": max(o.peak_rss_mb for o in outcomes),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aircraft", default="B26")
    parser.add_argument("--runs", type=int, default=4, help="approaches per campaign timing")
    parser.add_argument("--duration", type=float, default=420.0, help="approach length, s")
    parser.add_argument("--bare-steps", type=int, default=20000)
    args = parser.parse_args()

    bare = bare_step_rate(args.aircraft, args.bare_steps)
    emu = emulation(args.aircraft, args.duration)
    one = campaign_throughput(args.aircraft, args.runs, args.duration, 1)
    two = campaign_throughput(args.aircraft, args.runs, args.duration, 2)
    eff = two["runs_per_min"] / (2.0 * one["runs_per_min"])
    rows = [
        ("(a) bare JSBSim step rate", f"{bare:,.0f} steps/s"),
        ("(a) emulation step rate (ILS, full loop)", f"{emu['step_rate']:,.0f} steps/s"),
        ("(a) ratio emulation / bare", f"{emu['step_rate'] / bare:.2f}  (bar >= 0.5)"),
        ("(b) approach simulated time", f"{emu['sim_s']:.0f} s"),
        (
            "(b) approach wall: loop + outputs",
            f"{emu['run_wall_s']:.2f} + {emu['outputs_wall_s']:.2f} s",
        ),
        ("(b) real-time factor (with outputs)", f"{emu['rt_factor']:.0f}x  (bar >= 200x)"),
        ("(b) real-time factor (loop only)", f"{emu['rt_factor_loop']:.0f}x"),
        (
            f"(c) campaign, 1 worker, {args.runs} runs",
            f"{one['runs_per_min']:.2f} runs/min ({one['wall_s']:.1f} s)",
        ),
        (
            f"(c) campaign, 2 workers, {args.runs} runs",
            f"{two['runs_per_min']:.2f} runs/min ({two['wall_s']:.1f} s)",
        ),
        (
            "(c) throughput ratio 2/1 workers",
            f"{two['runs_per_min'] / one['runs_per_min']:.2f}  (bar >= 1.8)",
        ),
        ("(c) scaling efficiency", f"{eff:.0%}"),
        ("(d) peak memory per worker", f"{max(one['peak_rss_mb'], two['peak_rss_mb']):.0f} MiB"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"vsim campaign benchmark, host {args.aircraft}")
    for name, value in rows:
        print(f"  {name:<{width}}  {value}")


if __name__ == "__main__":
    main()
