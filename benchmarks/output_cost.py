"""What a run costs with every output written, as whole processes (not a test).

Two parts:

1. **cost per second flown and fixed cost**: ``vsim run SCENARIO --duration D`` as a new
   process at two durations ``D1 < D2`` (best of ``--repeat`` each, wall clock), so
   ``(T2 - T1) / (D2 - D1)`` is what each further second of flight costs with the
   history, metrics, recording and report written, and ``T1 - D1 x that`` the fixed
   cost (process start and imports, trim, gain design, the report's and the recording's
   set-up). Issue 25's goals: under 1/700 s a second flown, under 2 s fixed. The
   machine may be loaded by others: beside each pair of runs, bare JSBSim stepping of
   the B26 at 120 Hz (no vsim, the issue's "about 1/1000") is timed in this process,
   and the per-second cost is also given as a ratio to it (goal: under 1000/700 =
   1.43 x bare), which load moves less than the seconds themselves. The scenario's
   own host stepped alone (its trim, wind and turbulence: JSBSim's work in the run)
   is timed too: the run's cost over it is vsim's.
2. **a campaign worker's memory** (``--memory N``): ``N`` runs of ``--memory-duration``
   seconds in one process through ``run_scenario_to_dir`` (what a Dask worker calls),
   the resident set after each; the slope (MiB a run, least squares over runs 2..N) is
   what a worker keeps per run. Flat is the goal. The recordings are written as a
   campaign worker writes them, by a child process (``--recording-in-process``: here),
   which keeps each recording's stream until it is replaced
   (``vsim.outputs.recording_child.RECORDINGS_PER_CHILD``): its resident set is shown.

    python benchmarks/output_cost.py [--scenario benchmarks/ils_long_approach.toml]
        [--durations 100 1100] [--repeat 1] [--memory 6] [--memory-duration 60]
        [--recording-in-process]

The default scenario is ``benchmarks/ils_long_approach.toml``, the main job's approach
from 33 NM out (1,145 s flown), at 100 and 1,100 s: a whole process's wall time varies
from run to run by 0.3-0.6 s even on a quiet machine, which the standard approach's
240 s between durations (``--scenario scenarios/ils_standard.toml --durations 100 340``)
turn into pair slopes from -4 to 5 times bare (quartiles -0.3..2.1 in 60 pairs); 1,000 s
between them narrow the quartiles to 0.9..1.7 (100 pairs), a median's standard error of
about 0.07. The machine's speed also changes in regimes of seconds: the best run of
each duration pairs a short run's luckiest regime with a long run's, so the median of
the pairs, each against the bare stepping timed beside it, is the figure to read.

The first run on a machine compiles the loop (docs/architecture.md): run once before.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


#: The line ``vsim -v run`` logs as its loop ends, with the loop's own wall time, s.
LOOP_ENDED = re.compile(r"loop ended at t = .* wall ([0-9.]+) s")


class ProcessTimes(NamedTuple):
    """One ``vsim run`` process's times, s."""

    wall_s: float
    #: user and system CPU, the recording's child included (it is waited for)
    cpu_s: float
    #: its flight loop's own wall time (its ``-v`` log; NaN if the line is missing)
    loop_s: float
    #: from its loop's end (the ``-v`` line's arrival here) to its exit: the history,
    #: metrics, recording and report (NaN if the line is missing)
    after_loop_s: float


def process_times(scenario: str, duration_s: float, out: Path) -> ProcessTimes:
    """The times of one ``vsim run`` process with every output written.

    The process may write its bytecode cache, as an installed vsim's does (pip compiles
    it; an editable install writes it on the first import): with
    ``PYTHONDONTWRITEBYTECODE`` set in the caller's environment, every run recompiled
    vsim's own modules from source, 0.5-0.6 s of each, which no user's run pays twice.
    """
    import resource

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "vsim", "-v", "run", scenario, "--out",
                             str(out), "--duration", f"{duration_s:g}"], env=env, cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    loop_s, loop_end = float("nan"), float("nan")
    for line in proc.stderr:  # each log line as it is written: the loop's end, timed
        found = LOOP_ENDED.search(line)
        if found:
            loop_s, loop_end = float(found.group(1)), time.perf_counter()
    if proc.wait():
        raise subprocess.CalledProcessError(proc.returncode, proc.args)
    end = time.perf_counter()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ProcessTimes(end - t0, after.ru_utime + after.ru_stime - before.ru_utime
                        - before.ru_stime, loop_s, end - loop_end)


def bare_jsbsim_s_per_s(seconds: float = 30.0, dt_s: float = 1.0 / 120.0) -> float:
    """Wall time of bare JSBSim stepping of the B26, s per second flown (best of 3).

    The issue's reference ("bare JSBSim stepping of the B26 is about 1/1000"): the
    model vsim flies, at the host's step, from a level 150-kt initial condition, with
    no reads, writes or laws.
    """
    sys.path.insert(0, str(ROOT))
    import jsbsim

    from vsim.host.model import find_aircraft

    folder, _ = find_aircraft("B26")
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(folder))
    fdm.load_model("B26")
    fdm.set_dt(dt_s)
    fdm.disable_output()
    best = float("inf")
    for _ in range(3):
        fdm["ic/h-sl-ft"], fdm["ic/vc-kts"], fdm["ic/gamma-deg"] = 3000.0, 150.0, 0.0
        fdm.run_ic()
        t0 = time.perf_counter()
        for _ in range(int(round(seconds / dt_s))):
            fdm.run()
        best = min(best, time.perf_counter() - t0)
    return best / seconds


def scenario_host_s_per_s(scenario: str, seconds: float = 30.0) -> float:
    """Wall time of the scenario's own host stepped alone, s per second flown (best of 3).

    JSBSim's share of what a run steps: the host vsim flies, trimmed at the
    scenario's condition, in its wind and turbulence (JSBSim's gust model runs every
    step), held at its trim's commands, with no reads or laws. The difference to
    :func:`bare_jsbsim_s_per_s` is JSBSim's own cost of the scenario's air and
    configuration; the difference to a run's per-second cost is vsim's.
    """
    sys.path.insert(0, str(ROOT))
    from loop_rate import bare_rate  # benchmarks/: the loop's own bare reference

    from vsim.sim.runner import prepare
    from vsim.sim.scenario import load_scenario

    st = prepare(load_scenario(ROOT / scenario))
    n_steps = int(round(seconds / st.dt_s))
    steps_per_s = max(bare_rate(st.host, n_steps, st.trim) for _ in range(3))
    return 1.0 / (steps_per_s * st.dt_s)


def folder_bytes(out: Path) -> dict[str, int]:
    """Bytes of each file of a run folder."""
    return {p.name: p.stat().st_size for p in sorted(out.iterdir()) if p.is_file()}


def cost_per_second(scenario: str, durations: tuple[float, float], repeat: int) -> None:
    """Print the per-second and fixed costs from two durations, and the files' sizes.

    Two estimates: from the best wall time of each duration, and the median over the
    pairs of each pair's own slope and its ratio to the bare stepping timed just before
    it. A pair's two runs may meet different loads or speed regimes, and the best-of
    slope is the difference of two lucky minima, the shorter run's luckier (a short run
    fits in one fast regime more often); the pairs' median and range say how far one
    can trust either. Each pair runs its two durations in alternating order, so a drift
    in the machine's speed does not lean every slope the same way.
    """
    best: dict[float, float] = {}
    walls: dict[float, list[float]] = {d: [] for d in durations}
    bare, own, pair_slopes = [], [], []
    (d1, d2) = durations
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeat):
            bare.append(bare_jsbsim_s_per_s())
            own.append(scenario_host_s_per_s(scenario))
            times: dict[float, ProcessTimes] = {}
            for d in (durations if i % 2 == 0 else durations[::-1]):
                out = Path(tmp) / f"run_{d:g}_{i}"
                times[d] = process_times(scenario, d, out)
                best[d] = min(best.get(d, float("inf")), times[d].wall_s)
                walls[d].append(times[d].wall_s)
                print(f"  {d:7.1f} s flown: {times[d].wall_s:6.2f} s wall; "
                      + ", ".join(f"{k} {v / 1e6:.2f} MB" for k, v in folder_bytes(out).items()),
                      flush=True)
            # each of the pair's times, s per further second flown
            pair_slopes.append((np.array(times[d2]) - np.array(times[d1])) / (d2 - d1))
    # columns as ProcessTimes' fields: wall, cpu, loop and after the loop
    slopes, cpu_slopes, loop_slopes, after_slopes = np.array(pair_slopes).T
    slope = (best[d2] - best[d1]) / (d2 - d1)
    fixed = best[d1] - d1 * slope
    ref = min(bare)
    print(f"bare JSBSim B26 stepping: {ref:.5f} s a second flown (1/{1.0 / ref:.0f}), "
          f"best of {len(bare)}")
    inverse = f"1/{1.0 / slope:.0f}" if slope > 0 else "no positive slope: load"
    print(f"each further second flown (best of each duration): {slope:.5f} s "
          f"({inverse}; goal under 1/700), {slope / ref:.2f} x bare JSBSim "
          "(goal under 1.43)")
    ratios = slopes / np.array(bare)
    print(f"each further second flown (median of {repeat} pairs): "
          f"{np.median(slopes):.5f} s, {_spread(ratios)} the pair's bare JSBSim; quartiles "
          f"{np.percentile(ratios, 25):.2f}..{np.percentile(ratios, 75):.2f}")
    print(f"the scenario's host stepped alone (its trim, wind and turbulence): "
          f"{min(own):.5f} s a second flown, {min(own) / ref:.2f} x bare; each further "
          f"second flown, median of pairs: {_spread(slopes / np.array(own))} it")
    loop_ratios = loop_slopes / np.array(bare)
    print(f"of which the flight loop (its own wall time, the -v log): median of pairs "
          f"{_spread(loop_ratios)} bare; the rest (the history, metrics, recording and "
          f"report after it): {_spread(ratios - loop_ratios)}. The goal leaves "
          f"{1000 / 700 - np.median(loop_ratios):.2f} x bare for everything after the loop")
    _print_without_the_start(ratios, loop_ratios, after_slopes / np.array(bare))
    print(f"CPU time (both processes, which a loaded machine moves less than wall time) "
          f"each further second flown, median of pairs: {np.median(cpu_slopes):.5f} s, "
          f"{_spread(cpu_slopes / np.array(bare))} the pair's bare JSBSim")
    print(f"fixed cost: {fixed:.2f} s from the best runs (goal under 2 s), "
          f"as long as bare JSBSim flies {fixed / ref:.0f} s")
    _print_fixed_typical(walls, durations, slopes)


def _print_fixed_typical(walls: dict[float, list[float]], durations: tuple[float, float],
                         slopes: np.ndarray) -> None:
    """The fixed cost at the machine's typical speed: from each duration's median wall
    time, and as the median of each pair's own (its short run less its own slope's
    share), s. The best runs' fixed cost is the fast regime's."""
    d1, d2 = durations
    short, long_ = np.array(walls[d1]), np.array(walls[d2])
    median_slope = (np.median(long_) - np.median(short)) / (d2 - d1)
    pairs = short - d1 * slopes
    print(f"fixed cost from the medians: {np.median(short) - d1 * median_slope:.2f} s "
          f"({d1:g}-s runs {np.median(short):.2f} s, quartiles "
          f"{np.percentile(short, 25):.2f}..{np.percentile(short, 75):.2f}; {d2:g}-s runs "
          f"{np.median(long_):.2f} s); median of the pairs' own {np.median(pairs):.2f} s "
          f"(quartiles {np.percentile(pairs, 25):.2f}..{np.percentile(pairs, 75):.2f})")


def _print_without_the_start(ratios: np.ndarray, loop_ratios: np.ndarray,
                             after_ratios: np.ndarray) -> None:
    """The per-second cost as the loop's and what follows it, each timed in the process.

    A pair's whole-process slope also carries the noise of the two processes' starts
    (imports, trim, gain design: about a second each, which does not grow with the
    duration flown); the loop's own wall time and the time from its end to the exit
    leave it out. Their sum, median of pairs, is the per-second cost with that noise
    left out; the start's own share (the whole slope less both) should be about zero.
    """
    start = ratios - loop_ratios - after_ratios
    print(f"from the loop's end to the exit, each further second flown: median of pairs "
          f"{_spread(after_ratios)} bare; the loop and it: "
          f"{_spread(loop_ratios + after_ratios)} bare (the process's start, which does not "
          f"grow with the duration, left out: its share {_spread(start)})")


def _spread(ratios: np.ndarray) -> str:
    """``ratios``' median and range, as the report prints each: ``1.39 x (pairs 0.4..2.1)``."""
    return (f"{np.median(ratios):.2f} x (pairs {np.min(ratios):.2f}.."
            f"{np.max(ratios):.2f})")


def rss_mib(pid: int | str = "self") -> float:
    """A process's resident set, MiB (Linux /proc); this one's by default."""
    with open(f"/proc/{pid}/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def recording_child_rss_mib() -> str:
    """This thread's recording child's resident set (it is replaced every few runs)."""
    from vsim.outputs import recording_child

    proc = getattr(recording_child._threads, "process", None)
    if proc is None or proc.proc.poll() is not None:
        return ""
    return f", its recording child {rss_mib(proc.proc.pid):.0f} MiB"


def worker_memory(scenario: str, runs: int, duration_s: float, in_process: bool = False) -> None:
    """Print the resident set after each of ``runs`` runs in this process, and its slope.

    As a campaign worker writes them: the recording by a child process
    (``vsim.campaign.execute.run_scenario_spec``); ``in_process``: in this process.
    """
    sys.path.insert(0, str(ROOT))
    from vsim.outputs.run_folder import run_scenario_to_dir

    rss = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            run_scenario_to_dir(scenario, Path(tmp) / f"run_{i}",
                                {"duration_s": duration_s, "seed": i + 1},
                                recording_apart=not in_process)
            rss.append(rss_mib())
            print(f"  run {i + 1}: RSS {rss[-1]:.0f} MiB{recording_child_rss_mib()}", flush=True)
    if runs >= 3:
        slope = np.polyfit(np.arange(1, runs), rss[1:], 1)[0]
        print(f"worker memory: {slope:+.2f} MiB a run over runs 2..{runs}, "
              f"peak {max(rss):.0f} MiB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="benchmarks/ils_long_approach.toml")
    ap.add_argument("--durations", type=float, nargs=2, default=(100.0, 1100.0))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--memory", type=int, default=0, help="runs in one process (0: skip)")
    ap.add_argument("--memory-duration", type=float, default=60.0)
    ap.add_argument("--skip-cost", action="store_true")
    ap.add_argument("--recording-in-process", action="store_true",
                    help="--memory: write each recording in this process, not a child")
    args = ap.parse_args()
    if not args.skip_cost:
        cost_per_second(args.scenario, tuple(args.durations), args.repeat)
    if args.memory:
        worker_memory(args.scenario, args.memory, args.memory_duration,
                      args.recording_in_process)


if __name__ == "__main__":
    main()
