"""The loop's step rate as a ratio to bare JSBSim stepping of the same host (not a test).

For each kind of run the one loop flies, the scenario is prepared, flown once to warm
the caches, prepared again and flown; then the very host that flew it is reset and
stepped bare for as many steps, with the trim's commands held. The ratio is the run's
host steps per second of loop (``meta.wall_s``: the loop alone, no setup, no
outputs) over the bare steps per second; best of ``--repeat`` pairs, taken back to back
(the machine's speed drifts within minutes), and the range of the pairs' ratios (on a
shared machine a pair's two halves may meet different loads: the spread says how much).

- ``ils``: scenarios/ils_standard.toml, the pilot model and the ILS task, 30 Hz frames;
- ``forced``: scenarios/long_forced_case5.toml as shipped (the scripted stick applied
  every host step, so a frame each step);
- ``calibration``: the four calibration manoeuvres of configuration T (quarter-wheel
  pulse and doublet, rudder doublet, full-wheel step: 85 s) with the response feedback
  of scenarios/lat_calibration.toml, flown by ``vsim.analysis.calibration.fly_runner``.

``--clock cpu`` times both halves in the thread's CPU time instead of the wall clock
(the loop's: ``vsim.sim.kernels.loop.fly`` wrapped): on a loaded machine the time the
process waits for a core is left out of both, the caches shared with the others are not.

    python benchmarks/loop_rate.py [--aircraft B26] [--repeat 3] [--only ils,forced]
                                   [--clock wall|cpu]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The clock both halves of a pair are timed by (``--clock``), and the loop's last time.
CLOCK = {"now": time.perf_counter, "loop_s": 0.0}


def _time_the_loop() -> None:
    """Wrap the loop so that its time on ``CLOCK`` is kept (the CPU clock's case)."""
    from vsim.sim.kernels import loop

    fly = loop.fly

    def timed(*args: object, **kwargs: object) -> None:
        t0 = CLOCK["now"]()
        try:
            fly(*args, **kwargs)
        finally:
            CLOCK["loop_s"] = CLOCK["now"]() - t0

    loop.fly = timed


def loop_s(th: object) -> float:
    """The loop's time of the run just flown, s: ``meta.wall_s``, or on the CPU clock."""
    return float(th.meta.wall_s) if CLOCK["now"] is time.perf_counter else CLOCK["loop_s"]


def bare_rate(host: object, n_steps: int, trim: object) -> float:
    """Host steps per second of JSBSim alone, after a reset and 120 warm-up steps."""
    host.reset()
    host.command(trim.elevator_rad, trim.aileron_rad, trim.rudder_rad, trim.throttle)
    for _ in range(120):
        host.step()
    step = host.step
    now = CLOCK["now"]
    t0 = now()
    for _ in range(n_steps):
        step()
    return n_steps / (now() - t0)


def _scenario(kind: str, aircraft: str) -> object:
    from vsim.sim.scenario import load_scenario

    name = {"ils": "ils_standard.toml", "forced": "long_forced_case5.toml"}[kind]
    return load_scenario(ROOT / "scenarios" / name, aircraft=aircraft)


def scenario_pair(kind: str, aircraft: str) -> tuple[float, float, int]:
    """(loop steps/s, bare steps/s, steps) of one run of ``kind`` and its host bare."""
    from vsim.sim.runner import prepare, run

    sc = _scenario(kind, aircraft)
    st = prepare(sc)
    th = run(sc, setup=st)
    steps = int(round(float(th.t_s[-1]) / st.dt_s)) + 1
    return steps / loop_s(th), bare_rate(st.host, steps, st.trim), steps


def calibration_pair(aircraft: str) -> tuple[float, float, int]:
    """The same for the calibration set of configuration T, its four manoeuvres flown
    one after another (85 s, 10,000 host steps: a window four times the first alone's,
    whose 75 ms a load spike moved by a third); the bare half steps as many."""
    from vsim.analysis.calibration import default_manoeuvres, fly_runner
    from vsim.sim.scenario import load_scenario
    from vsim.vss.lateral_setup import feedback_law_factory

    sc = load_scenario(ROOT / "scenarios" / "lat_calibration.toml", aircraft=aircraft)
    fly, setup = fly_runner(sc)
    gains = feedback_law_factory(sc, setup.host, setup.trim, setup.dt_s).gains
    steps, loop_total_s = 0, 0.0
    for manoeuvre in default_manoeuvres():
        th = fly(manoeuvre, gains)
        steps += int(round(float(th.t_s[-1]) / setup.dt_s)) + 1
        loop_total_s += loop_s(th)
    return steps / loop_total_s, bare_rate(setup.host, steps, setup.trim), steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aircraft", default="B26")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", default="ils,forced,calibration")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    args = parser.parse_args()
    if args.clock == "cpu":
        CLOCK["now"] = time.thread_time
        _time_the_loop()
    kinds = args.only.split(",")
    for kind in kinds:
        pair = (lambda: calibration_pair(args.aircraft)) if kind == "calibration" else (
            lambda kind=kind: scenario_pair(kind, args.aircraft))
        pair()  # warm-up: the compiled loop loaded, the host's files cached
        pairs = [pair() for _ in range(args.repeat)]
        loop, bare, steps = max(pairs, key=lambda p: p[0] / p[1])
        ratios = sorted(p[0] / p[1] for p in pairs)
        print(f"{kind:12s} {loop:10,.0f} loop / {bare:10,.0f} bare steps/s = "
              f"{loop / bare:.2f}  ({steps} steps, best of {args.repeat}; "
              f"the pairs {ratios[0]:.2f}..{ratios[-1]:.2f})")


if __name__ == "__main__":
    main()
