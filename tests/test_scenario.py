"""Scenario schema: shipped files load; bad files fail with file, key and allowed values."""

import subprocess
import sys
from pathlib import Path

import pytest

from vsim.errors import ConfigError
from vsim.scenario import load_scenario

SCEN = Path(__file__).resolve().parent.parent / "scenarios"
GOOD = """
[scenario]
duration_s = 5.0
[host]
aircraft = "linear"
[long]
config = "BASE"
[inputs]
kind = "step"
computer_elevator_deg = { type = "step", amplitude = -2.0, t_s = 1.0 }
"""


@pytest.mark.parametrize("path", sorted(SCEN.glob("long_*.toml")), ids=lambda p: p.name)
def test_shipped_scenarios_load(path):
    s = load_scenario(path)
    assert s.aircraft == "B26" and s.long.config in ("K", "BASE", "F")
    assert s.input_kind in ("step", "doublet", "general")


def _write(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "edit, pattern",
    [
        (("[long]", "[long]\nfeedfwd = true"),
         r"bad.toml: \[long\]: unknown key 'feedfwd'; allowed: config"),
        (('config = "BASE"', 'config = "Y"'), r"long.config = 'Y': allowed D, F"),
        (("duration_s = 5.0", 'duration_s = "long"'), r"scenario.duration_s: expected a number"),
        (("[host]", "[hots]"), r"top level: unknown key 'hots'; allowed: scenario, host"),
        (('type = "step"', 'type = "stair"'),
         r"inputs.computer_elevator_deg: unknown signal type 'stair'"),
        (('kind = "step"', 'kind = "ramp"'),
         r"inputs.kind = 'ramp': allowed step, doublet, general"),
        (("[long]", '[long]\nderivatives = "guessed"'),
         r"long.derivatives = 'guessed': allowed synthesized"),
        (("[host]", "[condition]\nvt_fps = 5.0\n[host]"), r"\[condition\]: .*vt_fps"),
    ],
)
def test_schema_errors_name_file_key_allowed(tmp_path, edit, pattern):
    p = _write(tmp_path, GOOD.replace(*edit))
    with pytest.raises(ConfigError, match=pattern):
        s = load_scenario(p)
        s.flight_condition()


def test_overrides(tmp_path):
    s = load_scenario(_write(tmp_path, GOOD), long="F", seed=9, duration_s=2.0, aircraft="x")
    assert (s.long.config, s.seed, s.duration_s, s.aircraft) == ("F", 9, 2.0, "x")


def test_cli_bad_scenario_one_line_exit_2(tmp_path):
    p = _write(tmp_path, GOOD.replace("[long]", "[long]\nfeedfwd = true"))
    r = subprocess.run([sys.executable, "-m", "vsim.cli", "run", str(p), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.toml" in lines[0] and "feedfwd" in lines[0]
