"""Where a frame of the emulation loop goes (not a test).

The loop runs in two rate groups (docs/architecture.md): every outer frame
(30 Hz on the ILS task, 4 host steps) the host is read in full, the pilot
and the task move the inceptors, the analog computer is solved for the frame
and a row is logged; every host step the VSS inner loop reads the feedback
signals and commands the servos. This script times the parts of one frame
apart, each on the objects ``vsim.sim.runner.prepare`` builds for the scenario,
best of ``--repeat``:

1. bare: JSBSim's own step, ``n`` times;
2. host traffic: 1 plus the loop's reads and writes at their rates, no law;
3. VSS: the analog computer's frame, the pitch-following law every step and
   the lateral response feedback (frame and every step), fed the trim state;
4. pilot and task: the ILS pilot model's step, fed the trim state;
5. the full loop, ``vsim.sim.runner.run`` (its own ``wall_s``), logging included.

    python benchmarks/step_cost.py [--aircraft B26] [--scenario scenarios/ils_standard.toml]

Microseconds per frame; the parts need not add up to the full loop (their
inputs are frozen, caches are warmer). ``benchmarks/campaign_bench.py``
gives the issue 8 ratios.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _best_us(fn, frames: int, repeat: int) -> float:
    """Best of ``repeat`` timings of ``fn()``, us per frame."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best / frames * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--aircraft", default="B26")
    parser.add_argument("--scenario", default=str(ROOT / "scenarios/ils_standard.toml"))
    parser.add_argument("--duration", type=float, default=120.0, help="s of flight timed")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    from vsim.core.flight import MEASUREMENTS
    from vsim.sim.frame import AnalogComputer
    from vsim.sim.runner import prepare, run
    from vsim.sim.scenario import load_scenario

    scenario = load_scenario(args.scenario, aircraft=args.aircraft, duration_s=args.duration)
    run(load_scenario(args.scenario, aircraft=args.aircraft, duration_s=10.0))  # warm-up
    st = prepare(scenario)
    host, trim, n_in = st.host, st.trim, int(st.frame_steps)
    frames = int(round(scenario.duration_s / (st.dt_s * n_in)))
    e, a, r, thr = trim.elevator_rad, trim.aileron_rad, trim.rudder_rad, trim.throttle
    read_inner, command_surfaces, host_step = host.inner_io()
    host.reset()
    obs = dict(zip(MEASUREMENTS, host.read().tolist(), strict=False))

    def bare() -> None:
        host.reset()
        for _ in range(frames * n_in):
            host_step()

    def traffic() -> None:
        host.reset()
        for _ in range(frames):
            host.read().tolist()
            host.command(e, a, r, thr)
            host_step()
            for _ in range(1, n_in):
                read_inner()
                command_surfaces(e, a, r)
                host_step()

    computer = AnalogComputer(st.model, st.engine, st.feedforward, host.mass_slug, st.dt_s)
    law, lateral = st.law, st.lateral
    u = np.array([0.01, 0.0])
    beta, p, rr = obs["beta_rad"], obs["p_rad_s"], obs["r_rad_s"]

    class _Stick:  # the inceptors the lateral law's frame reads
        wheel_deg, pedal_in = 1.0, 0.0

    def vss() -> None:
        computer.reset()
        for _ in range(frames):
            _, th_js, q_js, ff_js = computer.frame(u, n_in)
            lateral.frame(_Stick, n_in)
            for j in range(n_in):
                law.command(th_js[j] * 1e-3, q_js[j] * 1e-3, ff_js[j])
                lateral.inner(j, beta, p, rr)
            computer.advance()

    dt_frame = st.dt_s * n_in

    def pilot_and_task() -> None:
        for k in range(frames):
            st.pilot.step(k * dt_frame, obs)

    t_bare = _best_us(bare, frames, args.repeat)
    t_traffic = _best_us(traffic, frames, args.repeat)
    t_vss = _best_us(vss, frames, args.repeat)
    t_pilot = _best_us(pilot_and_task, frames, args.repeat)
    loops = []
    for _ in range(args.repeat):
        th = run(scenario, setup=prepare(scenario))
        loops.append(float(th.meta.wall_s) / len(th) * 1e6)
    t_full = min(loops)
    print(f"{args.aircraft}, {Path(args.scenario).name}: {frames} frames of {n_in} host steps "
          f"({1.0 / dt_frame:g} Hz), best of {args.repeat}, us per frame")
    rows = [
        ("bare JSBSim steps", t_bare),
        ("host traffic (reads, writes, steps)", t_traffic),
        ("VSS: computer, pitch law, lateral law", t_vss),
        ("pilot model and ILS task", t_pilot),
        ("full loop (vsim.sim.runner.run)", t_full),
    ]
    for name, us in rows:
        print(f"  {name:40s} {us:7.1f}  ({us / t_bare:4.2f} x bare)")
    print(f"  step-rate ratio to bare: {t_bare / t_full:.2f} (the 0.5 bar leaves "
          f"{2.0 * t_bare - t_traffic:.1f} us a frame beyond the host traffic)")


if __name__ == "__main__":
    main()
