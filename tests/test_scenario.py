"""Scenario schema: shipped files load; bad files fail with file, key and allowed values."""

import re
import subprocess
import sys

import pytest
from conftest import SCENARIOS as SCEN

from vsim.core.errors import ConfigError
from vsim.sim.scenario import load_scenario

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
    from vsim.targets.c5a import long_config

    s = load_scenario(path)
    assert s.aircraft == "B26" and s.long.config in ("K", "BASE", "F")
    assert s.input_kind in ("step", "doublet", "general")
    # seed 001 Figs. 2-10 captions: case 4 omega_sp 0.4, case 5 0.628, case 6 1 rad/s; the
    # first figure of each case a step, the second a doublet, the third forced inputs
    case = re.search(r"_case(\d)\.toml$", path.name)
    if case:
        omega = {"4": 0.4, "5": 0.628, "6": 1.0}[case.group(1)]
        assert long_config(s.long.config).omega_sp_rad_s == pytest.approx(omega, rel=0.01)
        kind = path.name.split("_")[1]
        assert s.input_kind == {"step": "step", "doublet": "doublet", "forced": "general"}[kind]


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
        # seed 001 Table III row Z: only its ratings survive the OCR
        (("[host]", '[lat]\nconfig = "Z"\n[host]'),
         r"bad.toml: lat.config = 'Z': its Table III row .* lost .*; allowed C5A, N, .*, X, or"),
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


@pytest.mark.slow  # a `vsim run` process, 2.8 s; tests/test_bad_input.py calls main() in-process
def test_cli_bad_scenario_one_line_exit_2(tmp_path):
    p = _write(tmp_path, GOOD.replace("[long]", "[long]\nfeedfwd = true"))
    r = subprocess.run([sys.executable, "-m", "vsim.cli.main", "run", str(p), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.toml" in lines[0] and "feedfwd" in lines[0]


def test_stick_g_asks_every_feel_for_the_same_manoeuvre():
    """stick_g x the feel's in/g: seed 001 Table II, D 8 in/g and J 2 in/g (both 0.16 cps)."""
    import numpy as np

    from vsim.sim.runner import run

    runs = {c: run(load_scenario(SCEN / "long_doublet_quarter_g.toml", aircraft="linear",
                                 long=c, duration_s=8.0)) for c in ("D", "J")}
    d, j = runs["D"], runs["J"]
    # 1/4 g: 2 in of stick at 8 in/g, 0.5 in at 2 in/g
    assert np.max(d["pilot/stick_in"]) == pytest.approx(2.0)
    assert np.max(j["pilot/stick_in"]) == pytest.approx(0.5)
    # the same short period, the same g asked: the same model response
    np.testing.assert_allclose(d["model/n_z_g"], j["model/n_z_g"], atol=1e-12)
    assert 0.15 < np.max(d["model/n_z_g"]) < 0.35


def test_one_stick_channel_at_a_time(tmp_path):
    bad = tmp_path / "two.toml"
    bad.write_text(GOOD + 'stick_in = 1.0\nstick_g = { type = "step", amplitude = 0.1 }\n')
    with pytest.raises(ConfigError, match="give one of stick_in, stick_lb, stick_g, not "
                                          "stick_in and stick_g"):
        load_scenario(bad)


@pytest.mark.parametrize("value, expected", [("10.0", 10.0), ("60", 60.0), ('"full"', None)])
def test_recording_rate_is_a_rate_or_full(tmp_path, value, expected):
    p = _write(tmp_path, GOOD + f"\n[outputs]\nrecording_rate_hz = {value}\n")
    assert load_scenario(p).recording_rate_hz == expected


@pytest.mark.parametrize("value", ["0.0", "-30", "nan", '"fast"', "true"])
def test_recording_rate_errors_name_the_field_and_the_choices(tmp_path, value):
    p = _write(tmp_path, GOOD + f"\n[outputs]\nrecording_rate_hz = {value}\n")
    with pytest.raises(ConfigError, match=r"bad.toml: outputs.recording_rate_hz") as exc:
        load_scenario(p)
    assert "\n" not in str(exc.value)
