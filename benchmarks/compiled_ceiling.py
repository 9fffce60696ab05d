"""What a compiled core would leave of issue 8's step-rate bar (not a test, not vsim code).

The emulation loop runs at about 0.2 of bare JSBSim stepping because its
pilot, task and VSS laws are Python (docs/campaigns.md, "Cost"). This script
measures the loop a compiled core would have: the same host, the same host
traffic as ``vsim.runner.run`` (a full read and command every 30 Hz frame,
five reads and three writes every host step), with the per-frame and
per-step work done by two numba-compiled stand-ins of the laws' arithmetic
(a 6-state product and a logged row a frame; three sensor lags, a 2 x 3
gain matrix and a PI law a step). Their results are multiplied by zero, so
the host flies hands off at trim: what is timed is the cost, not the flying.

numba is not a vsim dependency; install it in a separate environment:

    python -m venv --system-site-packages /tmp/nb && /tmp/nb/bin/pip install numba
    /tmp/nb/bin/python benchmarks/compiled_ceiling.py

Prints the ratio of three back-to-back pairs (the loop, then bare stepping)
and the call cost of each stand-in.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _kernels():  # noqa: ANN202 - numba dispatchers
    import numba

    @numba.njit
    def frame_kernel(meas, s, row, log):  # noqa: ANN001, ANN202
        x = s[36:42].copy()
        y = s[0:36].reshape(6, 6) @ x
        acc = 0.0
        for i in range(meas.shape[0]):
            acc += 1e-4 * meas[i]
            log[row, i] = meas[i]
        for i in range(6):
            s[36 + i] = 0.999 * y[i] + 1e-3 * meas[i]
            log[row, meas.shape[0] + i] = s[36 + i]
        return acc

    @numba.njit
    def inner_kernel(theta, q, beta, p, r, s):  # noqa: ANN001, ANN202
        s[50] += 0.3 * (beta - s[50])
        s[51] += 0.5 * (p - s[51])
        s[52] += 0.5 * (r - s[52])
        s[53] += theta * 1e-3
        de = 0.5 * theta + 0.1 * q + 0.2 * s[53]
        da = 0.1 * s[50] + 0.2 * s[51] + 0.3 * s[52]
        dr = 0.3 * s[50] + 0.1 * s[51] + 0.2 * s[52]
        return de, da, dr

    return frame_kernel, inner_kernel


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="simulated s per timing")
    args = parser.parse_args()
    try:
        frame_kernel, inner_kernel = _kernels()
    except ImportError:
        print("numba is not installed (it is not a vsim dependency): see this file's docstring")
        return 2
    from vsim.runner import prepare
    from vsim.scenario import load_scenario

    st = prepare(load_scenario(ROOT / "scenarios" / "ils_standard.toml",
                               duration_s=args.duration))
    host, trim = st.host, st.trim
    n_frame = int(st.frame_steps)
    frames = int(round(args.duration / st.dt_s)) // n_frame
    read_inner, command_surfaces, step = host.inner_io()
    e, a, r, thr = trim.elevator_rad, trim.aileron_rad, trim.rudder_rad, trim.throttle
    state = np.zeros(64)
    state[0:36] = np.eye(6).ravel()
    log = np.zeros((frames + 1, 40))
    frame_kernel(host.read(), state, 0, log)  # compile before timing
    inner_kernel(0.0, 0.0, 0.0, 0.0, 0.0, state)

    def warm() -> None:
        host.reset()
        for _ in range(1200):
            host.step()

    def bare() -> float:
        warm()
        t0 = time.perf_counter()
        for _ in range(frames * n_frame):
            step()
        return frames * n_frame / (time.perf_counter() - t0)

    def compiled() -> float:
        warm()
        t0 = time.perf_counter()
        for f in range(frames):
            c = frame_kernel(host.read(), state, f, log)
            host.command(e + 0.0 * c, a, r, thr)
            step()
            for _ in range(1, n_frame):
                th, q, b, p, rr = read_inner()
                de, da, dr = inner_kernel(th, q, b, p, rr, state)
                command_surfaces(e + 0.0 * de, a + 0.0 * da, r + 0.0 * dr)
                step()
        return frames * n_frame / (time.perf_counter() - t0)

    pairs = sorted((c / b, c, b) for c, b in ((compiled(), bare()) for _ in range(3)))
    print(f"host {st.meta['aircraft']}, {n_frame} host steps a frame, {frames} frames a timing")
    for ratio, c, b in pairs:
        print(f"  compiled-core loop {c:9,.0f} steps/s, bare {b:9,.0f}: ratio {ratio:.2f}")
    print(f"  median ratio {pairs[1][0]:.2f} (issue 8's bar: 0.5)")
    mm = host.read()
    for name, call in (("per-frame stand-in", lambda: frame_kernel(mm, state, 0, log)),
                       ("per-step stand-in", lambda: inner_kernel(.1, .1, .1, .1, .1, state))):
        t0 = time.perf_counter()
        for _ in range(100_000):
            call()
        print(f"  {name} call {(time.perf_counter() - t0) * 10:.2f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
