"""Regression: NaN and infinity in a scenario file are one-line errors, never a traceback.

TOML accepts ``nan`` and ``inf``; before this test a ``duration_s = nan`` crashed
the runner with a ValueError and ``amplitude = nan`` ran silently.
"""

import subprocess
import sys

import pytest
from conftest import SCENARIOS

SCEN = SCENARIOS / "long_step_case5.toml"


@pytest.mark.parametrize(
    "old, new, key",
    [
        # each a `vsim run` process (about 2 s): the first in the fast lane, the rest in CI
        ("duration_s = 40.0", "duration_s = nan", "scenario.duration_s"),
        pytest.param("vt_fps = 206.0", "vt_fps = nan", "vt_fps", marks=pytest.mark.slow),
        pytest.param("amplitude = -2.0", "amplitude = inf", "amplitude", marks=pytest.mark.slow),
        pytest.param("t_s = 1.0", "t_s = -inf", "t_s", marks=pytest.mark.slow),
    ],
)
def test_non_finite_values_are_one_line_errors(tmp_path, old, new, key):
    text = SCEN.read_text()
    assert old in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "vsim.cli.main", "run", str(bad), "--out", str(out)],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0] and key in lines[0]
    assert not out.exists()
