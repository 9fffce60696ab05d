"""Per-step cost of the VSS against the host's own step (not a test).

Three timings, each the best of ``--repeat`` runs of the same number of steps:

1. host alone: ``read``, ``command`` (trim), ``step`` -- what JSBSim costs;
2. VSS core: feel gearing, analog computer (C-5A model + throttle path +
   feedforward, one fused ZOH system) and the control law -- the work the
   variable-stability system adds to a step;
3. the full loop, ``vsim.runner.run``: 1 + 2 + pilot slot, lateral slot,
   safety pilot and logging.

    python benchmarks/step_cost.py [--aircraft B26] [--scenario scenarios/long_forced_case5.toml]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aircraft", default="B26")
    parser.add_argument("--scenario", default=str(ROOT / "scenarios/long_forced_case5.toml"))
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    from vsim.runner import AnalogComputer, prepare, run
    from vsim.scenario import load_scenario

    scenario = load_scenario(args.scenario, aircraft=args.aircraft, duration_s=args.duration)
    st = prepare(scenario)
    host, trim = st.host, st.trim
    n = int(round(scenario.duration_s / st.dt_s))

    def host_only() -> None:
        host.reset()
        for _ in range(n):
            host.read()
            host.command(trim.elevator_rad, trim.aileron_rad, trim.rudder_rad, trim.throttle)
            host.step()

    computer = AnalogComputer(st.model, st.engine, st.feedforward, host.mass_slug, st.dt_s)
    stick = np.sin(np.arange(n) * st.dt_s)

    def vss_core() -> None:
        computer.reset()
        for k in range(n):
            de = st.feel.model_elevator_rad(st.feel.clip_stick(float(stick[k])), 0.0)
            u = np.array([de, 0.0])
            y = computer.outputs(u)
            st.law.command(float(y[0]) * 1e-3, float(y[1]) * 1e-3, float(y[-1]))
            computer.step(u)

    def full() -> None:
        host.reset()
        run(scenario, setup=st)

    t_host = _best(host_only, args.repeat) / n
    t_core = _best(vss_core, args.repeat) / n
    t_full = _best(full, args.repeat) / (n + 1)
    print(f"aircraft {args.aircraft}, {n} steps of {st.dt_s:.5f} s, best of {args.repeat}")
    print(f"host alone (read+command+step):        {t_host * 1e6:7.1f} us/step")
    print(f"VSS core (feel + computer + law):      {t_core * 1e6:7.1f} us/step "
          f"({t_core / t_host:.2f} x the host step)")
    print(f"full loop (runner.run, with logging):  {t_full * 1e6:7.1f} us/step "
          f"({t_full / t_host:.2f} x the host step)")
    print(f"real-time factor of the full loop: {st.dt_s / t_full:.0f}x")


if __name__ == "__main__":
    main()
