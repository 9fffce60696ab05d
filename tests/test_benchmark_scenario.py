"""benchmarks/ils_long_approach.toml is the main job's approach from farther out, and flies.

benchmarks/output_cost.py reads a run's cost per second flown from two durations of it;
the benchmark measures what the main job costs only while the two scenarios differ in
where the approach starts and how long it may last.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from vsim.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
LONG = ROOT / "benchmarks" / "ils_long_approach.toml"
STANDARD = ROOT / "scenarios" / "ils_standard.toml"


def test_the_long_approach_is_the_main_job_from_farther_out() -> None:
    std, long = load_scenario(STANDARD), load_scenario(LONG)
    assert dataclasses.replace(long.task, start_x_ft=std.task.start_x_ft) == std.task
    assert long.task.start_x_ft > std.task.start_x_ft
    same = {"path", "name", "description", "duration_s", "task"}
    for field in dataclasses.fields(std):
        if field.name not in same:
            assert getattr(long, field.name) == getattr(std, field.name), field.name


@pytest.mark.slow
def test_the_long_approach_flies_past_the_benchmarks_longer_duration() -> None:
    from vsim.sim.runner import run

    th = run(load_scenario(LONG))
    assert th.complete, th.failure
    assert th.t_s[-1] > 1100.0  # output_cost.py's default second duration is flown whole
