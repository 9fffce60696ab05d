"""``NUMBA_DISABLE_JIT=1`` runs the laws' one source as plain Python, to the same metrics."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: metrics that measure the machine (wall time, output cost), not the flight
MACHINE_KEYS = ("wall_s", "output_cost", "realtime", "_cost_s")

pytestmark = pytest.mark.slow  # two short approaches, one of them uncompiled: ~20 s


def _metrics(out: Path, disable_jit: bool, scenario: Path | None = None,
             duration: str = "8") -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("NUMBA_DISABLE_JIT", None)
    if disable_jit:
        env["NUMBA_DISABLE_JIT"] = "1"
    code = "import sys; from vsim.cli.main import main; sys.exit(main())"
    scenario = scenario or ROOT / "scenarios" / "ils_standard.toml"
    subprocess.run([sys.executable, "-c", code, "run", str(scenario), "--out", str(out),
                    "--duration", duration, "--no-recording"], env=env, check=True,
                   capture_output=True, timeout=600)
    return json.loads((out / "metrics.json").read_text(encoding="utf-8"))


#: six_dof with the explicit lateral follower on the linear stand-in: a wheel doublet
SIX_DOF_WHEEL = """
[scenario]
duration_s = 3.0
[host]
aircraft = "linear_dlc"
[lat]
law = "feedback"
config = "T"
[inputs]
kind = "general"
wheel_deg = { type = "doublet", amplitude = 20.0, t_s = 0.5, width_s = 1.0 }
[vss]
mode = "six_dof"
"""


#: pitch mode's explicit lateral follower (aileron and rudder) on the classic stand-in
PITCH_EXPLICIT_WHEEL = (SIX_DOF_WHEEL.replace('"linear_dlc"', '"linear"')
                        .replace('mode = "six_dof"', 'lateral = "explicit"'))


@pytest.mark.parametrize("six_dof", [False, True, "pitch"],
                         ids=["pitch_ils", "six_dof_lateral", "pitch_explicit_lateral"])
def test_plain_python_gives_the_compiled_metrics(tmp_path: Path, six_dof: bool | str) -> None:
    scenario, duration = None, "8"
    if six_dof:
        scenario, duration = tmp_path / "six.toml", "3"
        scenario.write_text(PITCH_EXPLICIT_WHEEL if six_dof == "pitch" else SIX_DOF_WHEEL)
    compiled = _metrics(tmp_path / "jit", False, scenario, duration)
    plain = _metrics(tmp_path / "nojit", True, scenario, duration)
    assert compiled["complete"] and plain["complete"]
    a, b = compiled["metrics"], plain["metrics"]
    assert set(a) == set(b)
    # the VSS was engaged: the laws ran (and the lateral follower)
    assert a["phi_error_max_deg" if six_dof else "theta_error_max_deg"] > 0.0
    checked = 0
    for key in sorted(a):
        if any(m in key for m in MACHINE_KEYS) or not isinstance(a[key], (int, float)):
            continue
        x, y = float(a[key]), float(b[key])
        if math.isnan(x) or math.isnan(y):
            assert math.isnan(x) and math.isnan(y), key
            continue
        assert y == pytest.approx(x, rel=1e-9, abs=1e-300), key
        checked += 1
    assert checked > (10 if six_dof else 20)
