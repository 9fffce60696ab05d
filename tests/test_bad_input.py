"""Bad input on every command: one line naming the file, the field and what is allowed.

Broken inputs tried on each command (the standard: no traceback, no hang, no
half-written output; exit status 2 for a user error). What a case guards against:
a traceback, a silent run, a hang, or a message that names neither the file nor
the field.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

import vsim.sim.runner  # noqa: F401  (its imports, ~1.5 s, at collection: not in the first test)
from vsim.cli.main import main
from vsim.core.errors import ConfigError, VsimError
from vsim.sim.scenario import load_scenario

SCEN = ROOT / "scenarios"
GOOD = """
[scenario]
duration_s = 3.0
[host]
aircraft = "linear"
[long]
config = "BASE"
[inputs]
kind = "step"
computer_elevator_deg = { type = "step", amplitude = -2.0, t_s = 1.0 }
"""
ILS = (SCEN / "ils_standard.toml").read_text().replace("duration_s = 420.0", "duration_s = 3.0")
RYAN = (SCEN / "ryan92_case4_step.toml").read_text()


def _write(tmp_path: Path, text: str, name: str = "bad.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _one_line_exit_2(argv: list[str], capsys, *needles: str) -> str:
    """Run the CLI in this process (a traceback would raise); exit 2, one stderr line."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err
    return err


# ------------------------------------------------------------------ scenario files


def test_scenario_that_is_a_folder_or_not_text(tmp_path, capsys):
    folder = tmp_path / "scen.toml"
    folder.mkdir()
    _one_line_exit_2(["run", str(folder), "--out", str(tmp_path / "o")], capsys,
                     str(folder), "a folder")
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe[scenario]\n")
    _one_line_exit_2(["run", str(binary), "--out", str(tmp_path / "o")], capsys,
                     str(binary), "not UTF-8")


@pytest.mark.parametrize("out", ["file", "file/sub"])
def test_out_that_cannot_be_a_folder_fails_before_the_flight(tmp_path, capsys, out):
    scen = _write(tmp_path, GOOD)
    (tmp_path / "file").write_text("not a folder")
    target = tmp_path / out
    _one_line_exit_2(["run", str(scen), "--out", str(target)], capsys, str(target),
                     "run folder")
    assert (tmp_path / "file").read_text() == "not a folder"


@pytest.mark.parametrize(
    "edit, pattern",
    [
        # a negative seed crashed numpy's generator mid-setup; one past 2**31 - 1 reaches
        # JSBSim's turbulence as -2**31, the same gusts as every other large seed
        (("duration_s = 3.0", "duration_s = 3.0\nseed = -1"), r"scenario.seed = -1: allowed"),
        (("duration_s = 3.0", "duration_s = 3.0\nseed = 2147483648"),
         r"scenario.seed = 2147483648: allowed an integer 0 to 2147483647"),
        # a huge duration ran for ever
        (("duration_s = 3.0", "duration_s = 1e12"),
         r"scenario.duration_s = 1000000000000.0: .*3600"),
        # below the JSBSim host's 1e-4 s the message named host.aircraft, not dt_s
        (("duration_s = 3.0", "duration_s = 3.0\ndt_s = 1e-6"), r"scenario.dt_s = 1e-06"),
        # engaged never (after the end) or before the start: the run was judged on nothing
        (("[long]", "[long]\nengage_s = 100.0"), r"long.engage_s = 100.0: allowed 0 <= "),
        (("[long]", "[long]\nengage_s = -1.0"), r"long.engage_s = -1.0"),
        # 0 crashed numpy.geomspace; below 0.3 the message named no file or field
        (("[long]", "[long]\nmax_crossover_rad_s = 0.0"),
         r"long.max_crossover_rad_s = 0.0: allowed above 0.3"),
        (("[long]", "[long]\nphase_margin_min_deg = -10.0"), r"long.phase_margin_min_deg"),
        (("[long]", "[long]\ngain_margin_min_db = -1.0"), r"long.gain_margin_min_db"),
        # an unknown gains source ran silently with the direct lateral law
        (("[long]", '[lat]\ngains = "magic"\n[long]'), r"lat.gains = 'magic': allowed cache"),
        (("[long]", "[lat]\ndesign_tolerance_bars = 0.0\n[long]"),
         r"lat.design_tolerance_bars = 0.0: allowed > 0"),
    ],
)
def test_scenario_values_out_of_range(tmp_path, edit, pattern):
    p = _write(tmp_path, GOOD.replace(*edit))
    with pytest.raises(ConfigError, match=r"bad.toml: " + pattern) as exc:
        load_scenario(p)
    assert "\n" not in str(exc.value)


def test_seed_override_out_of_range(tmp_path):
    with pytest.raises(ConfigError, match=r"bad.toml: scenario.seed = -1"):
        load_scenario(_write(tmp_path, GOOD), seed=-1)


@pytest.mark.parametrize(
    "signal, pattern",
    [
        ('{ type = "pulse", amplitude = 1.0, width_s = -1.0 }', r"\.width_s = -1.0: allowed > 0"),
        ('{ type = "doublet", amplitude = 1.0, width_s = 1.0, rise_s = 5.0 }',
         r"\.rise_s = 5.0: allowed 0 s to width_s"),
        # 0 components named neither file nor channel; 10**9 ran out of memory
        ('{ type = "sines", amplitude = 1.0, n = 0 }', r"\.n = 0: allowed 1 to 1000"),
        ('{ type = "sines", amplitude = 1.0, n = 1000000000 }', r"\.n = 1000000000"),
        ('{ type = "sines", amplitude = 1.0, seed = -1 }', r"\.seed = -1: allowed an integer"),
        ('{ type = "sines", amplitude = 1.0, duration_s = -2.0 }', r"\.duration_s = -2.0"),
        ('{ type = "sines", amplitude = 1.0, duration_s = 2.0, fade_s = 5.0 }',
         r"\.fade_s = 5.0: allowed 0 s to half of duration_s"),
        ('{ type = "sines", amplitude = 1.0, f_min_hz = 0.0 }', r": SumOfSines: need 0 < f_min"),
    ],
)
def test_input_signal_fields_out_of_range(tmp_path, signal, pattern):
    text = GOOD.replace('{ type = "step", amplitude = -2.0, t_s = 1.0 }', signal)
    with pytest.raises(ConfigError,
                       match=r"bad.toml: inputs.computer_elevator_deg" + pattern) as exc:
        load_scenario(_write(tmp_path, text))
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize(
    "table, pattern",
    [
        ("phi_max_deg = nan", r"\[safety\].phi_max_deg: nan is not a finite number"),
        ("theta_min_deg = 40.0", r"\[safety\]: theta_min_deg = 40, theta_max_deg = 25"),
        ("theta_error_max_deg = 0.0", r"\[safety\].theta_error_max_deg = 0: allowed > 0"),
        ("servo_saturation_s = -1.0", r"\[safety\].servo_saturation_s = -1"),
        ("vt_min_fps = 300.0\nvt_max_fps = 200.0",
         r"\[safety\]: vt_min_fps = 300, vt_max_fps = 200"),
    ],
)
def test_safety_limits_that_cannot_hold(tmp_path, table, pattern):
    with pytest.raises(ConfigError, match=r"bad.toml: " + pattern):
        load_scenario(_write(tmp_path, GOOD + f"\n[safety]\n{table}\n"))


def test_ryan92_stick_gradients_in_the_stick_range(tmp_path):
    text = RYAN.replace("stick_in_per_g = 3.0", "stick_in_per_g = 1e6")
    with pytest.raises(ConfigError, match=r"bad.toml: long.stick_in_per_g = 1e\+06: allowed "
                                          r"0.25 to 12"):
        load_scenario(_write(tmp_path, text))


@pytest.mark.parametrize(
    "old, new, pattern",
    [
        # NaN in these tables ran silently (or failed the trim with no file named)
        ("runway_heading_deg = 0.0", "runway_heading_deg = nan",
         r"\[ils\].runway_heading_deg: nan is not a finite number"),
        ("om_distance_nm = 4.5", "om_distance_nm = nan", r"\[ils\].om_distance_nm"),
        ("start_x_ft = 60000.0", "start_x_ft = nan", r"\[task\].start_x_ft: nan"),
        ("gust_kt = 30.0", "gust_kt = inf", r"\[wind\].gust_kt: inf is not a finite number"),
        ("[outputs]", "[pilot]\nphase_margin_deg = nan\n[outputs]",
         r"\[pilot\].phase_margin_deg: nan"),
        # named neither file nor field (it came from the host's turbulence setter)
        ("w20_kt = 18.0", "w20_kt = -5.0", r"\[wind\]: wind: w20_kt = -5.0 outside 0..60"),
        # a ZeroDivisionError traceback; an incomplete run
        ("[outputs]", "[pilot]\nloop_separation = 0.0\n[outputs]",
         r"\[pilot\]: pilot: loop_separation = 0.0 must be > 0"),
        ("[outputs]", "[pilot]\ntrim_tau_s = 0.0\n[outputs]",
         r"\[pilot\]: pilot: trim_tau_s = 0.0"),
        ("flare_height_ft = 50.0", "flare_height_ft = 50.0\ngear_height_ft = -10.0",
         r"\[task\]: task: gear_height_ft = -10.0 must be >= 0"),
        ("start_x_ft = 60000.0", "start_x_ft = -60000.0", r"\[task\]: task: start_x_ft = -60000.0"),
    ],
)
def test_ils_task_tables(tmp_path, old, new, pattern):
    assert old in ILS
    with pytest.raises(ConfigError, match=r"bad.toml: " + pattern) as exc:
        load_scenario(_write(tmp_path, ILS.replace(old, new, 1)))
    assert "\n" not in str(exc.value)


def test_unknown_aircraft_names_file_and_field(tmp_path, capsys):
    scen = _write(tmp_path, GOOD.replace('aircraft = "linear"', 'aircraft = "NOPE"'))
    _one_line_exit_2(["run", str(scen), "--out", str(tmp_path / "o")], capsys,
                     f"{scen}: host.aircraft = 'NOPE': unknown aircraft", "linear_dlc")


# ------------------------------------------------------------------ vsim report


def _history(tmp_path: Path, name: str, header: object, **arrays: np.ndarray) -> Path:
    folder = tmp_path / name
    folder.mkdir()
    arrays.setdefault("t_s", np.arange(3.0))
    with open(folder / "history.npz", "wb") as fh:
        np.savez(fh, header=np.frombuffer(json.dumps(header).encode(), np.uint8), **arrays)
    return folder


def test_report_on_corrupt_histories(tmp_path, capsys):
    from vsim.core.history import TimeHistory

    good = {"names": ["host/theta_deg"], "events": [], "meta": {}, "complete": True,
            "failure": None}
    folders = [
        _history(tmp_path, "keys", {"names": []}),
        _history(tmp_path, "shape", good, s0=np.arange(4.0)),
        _history(tmp_path, "list", [1, 2]),
        _history(tmp_path, "names", {**good, "names": [1]}, s0=np.arange(3.0)),
    ]
    TimeHistory(np.arange(3.0), {"host/theta_deg": np.zeros(3)}).save(tmp_path / "cut")
    cut = tmp_path / "cut" / "history.parquet"
    cut.write_bytes(cut.read_bytes()[:200])  # a copy cut short
    assert not cut.read_bytes().endswith(b"PAR1")  # Parquet's closing magic is gone
    (tmp_path / "other").mkdir()  # a Parquet file, but not a vsim history
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"t_s": [0.0, 1.0]}), tmp_path / "other" / "history.parquet")
    for folder in folders:  # an older vsim's history.npz, damaged
        _one_line_exit_2(["report", str(folder)], capsys, str(folder / "history.npz"),
                         "not a readable vsim time history")
        assert not (folder / "metrics.json").exists()
    for folder in (tmp_path / "cut", tmp_path / "other"):
        _one_line_exit_2(["report", str(folder)], capsys, str(folder / "history.parquet"),
                         "not a readable vsim time history")
        assert not (folder / "metrics.json").exists()


def test_report_on_the_history_file_itself(tmp_path, capsys):
    from vsim.core.history import TimeHistory

    TimeHistory(np.arange(3.0), {"host/theta_deg": np.zeros(3)}).save(tmp_path / "run")
    npz = tmp_path / "run" / "history.parquet"
    _one_line_exit_2(["report", str(npz)], capsys, "give the run folder",
                     f"vsim report {tmp_path / 'run'}")


def test_figures_folder_that_is_a_file(tmp_path):
    from vsim.core.history import TimeHistory
    from vsim.outputs.report import export_figures

    (tmp_path / "figures").write_text("")
    th = TimeHistory(np.arange(3.0), {"host/theta_deg": np.zeros(3)})
    with pytest.raises(VsimError, match=r"figures: the figures folder is an existing file"):
        export_figures(th, tmp_path, "png")


# ------------------------------------------------------------------ vsim campaign

CAMPAIGN = """
[campaign]
name = "tiny"
seeds = 1

[[matrix]]
long = ["BASE"]
lat = ["C5A"]
scenarios = ["scen.toml"]
"""


@pytest.mark.parametrize(
    "edit, pattern",
    [
        (("seeds = 1", "seeds = 100000000000"), r"\[campaign.seeds\] 100000000000 seeds: "
                                                 r"allowed a count 1 to 10000"),  # MemoryError
        (("seeds = 1", "seeds = [-1]"), r"\[campaign.seeds\] seed -1: allowed 0 to 2147483647"),
        (("seeds = 1", "seeds = 1\nout = 5"), r"\[campaign.out\] must be a folder name"),
        (("seeds = 1", "seeds = 1\nduration_s = 1e12"), r"\[campaign.duration_s\] .*3600"),
        (("seeds = 1", 'seeds = 1\naircraft = "NOPE"'),
         r"\[campaign.aircraft\] unknown aircraft 'NOPE'"),  # each run failed, exit 1
        # a TypeError traceback: a [[matrix]] entry that is not a table
        ((CAMPAIGN.split("[[matrix]]")[1], ""), r"\[matrix\[0\]\] must be a \[\[matrix\]\]"),
    ],
)
def test_campaign_file_values(tmp_path, edit, pattern):
    from vsim.campaign.execute import load_campaign

    (tmp_path / "scen.toml").write_text(GOOD)
    text = CAMPAIGN.replace(*edit)
    if "[[matrix]]" in text and "long" not in text:  # matrix = [1]: before the first table
        text = "matrix = [1]\n" + text.replace("[[matrix]]", "")
    camp = _write(tmp_path, text, "camp.toml")
    with pytest.raises(ConfigError, match=re.escape(str(camp)) + ": " + pattern) as exc:
        load_campaign(camp)
    assert "\n" not in str(exc.value)


def test_campaign_file_not_text(tmp_path, capsys):
    camp = tmp_path / "camp.toml"
    camp.write_bytes(b"\xff\xfe[campaign]\n")
    _one_line_exit_2(["campaign", str(camp), "--dry-run"], capsys, str(camp), "not UTF-8")


def test_campaign_out_that_is_a_file(tmp_path, capsys):
    (tmp_path / "scen.toml").write_text(GOOD)
    camp = _write(tmp_path, CAMPAIGN, "camp.toml")
    (tmp_path / "out").write_text("")
    _one_line_exit_2(["campaign", str(camp), "--out", str(tmp_path / "out"), "--workers", "1"],
                     capsys, "campaign folder is an existing file")


# ------------------------------------------------------------------ figures, calibrate


@pytest.mark.parametrize("name", ["missing/x.png", "folder", "noext", "x.gif"])
def test_hq_figure_path_checked_before_the_comparison(tmp_path, capsys, name):
    (tmp_path / "folder").mkdir()
    path = str(tmp_path / name)
    _one_line_exit_2(["hq", "--compare", "--figure", path], capsys, f"--figure {path}")
    assert not Path(path + ".png").exists()  # matplotlib appended .png to these


def test_linkage_figure_into_a_missing_folder(tmp_path, capsys):
    path = str(tmp_path / "missing" / "x.png")
    _one_line_exit_2(["linkage", "--figure", path], capsys, f"--figure {path}", "no folder")


def test_ryan92_damper_figure_format(tmp_path, capsys):
    path = str(tmp_path / "x.xyz")
    _one_line_exit_2(["ryan92", "damper", "--figure", path], capsys,
                     "allowed a .png, .svg or .pdf file")


def test_calibrate_iterations_and_out(tmp_path, capsys):
    out = tmp_path / "cal"
    _one_line_exit_2(["calibrate", "--out", str(out), "--no-write", "--iterations", "0",
                      "--lat", "T"], capsys, "--iterations 0: allowed 1 or more")
    (tmp_path / "file").write_text("")
    _one_line_exit_2(["calibrate", "--out", str(tmp_path / "file"), "--no-write", "--lat", "T"],
                     capsys, "output folder is an existing file")


def test_calibrate_sizes(tmp_path, capsys):
    out = tmp_path / "cal"
    _one_line_exit_2(["calibrate", "--out", str(out), "--no-write", "--lat", "T",
                      "--sizes", "small,huge"], capsys,
                     "--sizes small,huge: allowed a comma-separated list of small, quarter, full")
    assert not out.exists()  # refused before any flight
