"""The Python API (docs/python_api.md): ``vsim.run``, ``vsim.load_run``, the pandas and
xarray views, and a lazy ``import vsim``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, write_scenario

import vsim
from vsim.core.errors import VsimError
from vsim.core.history import TimeHistory

HEAVY = ("numba", "jsbsim", "matplotlib", "rerun", "scipy", "pyarrow", "dask")


def test_import_vsim_loads_nothing_heavy():
    """``import vsim`` (and listing its names) imports none of the heavy dependencies."""
    code = ("import sys, vsim; names = dir(vsim); assert 'run' in names, names; "
            f"print([m for m in {HEAVY!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": ""})
    assert out.stdout.strip() == "[]", out.stdout


def test_public_names_resolve_and_all_is_the_lazy_table():
    assert sorted(vsim.__all__) == sorted(["__version__", *vsim._LAZY])
    for name in vsim.__all__:
        assert getattr(vsim, name) is not None
    assert vsim.TimeHistory is TimeHistory and vsim.VsimError is VsimError
    assert set(vsim.__all__) <= set(dir(vsim))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        vsim.nope  # noqa: B018 - the attribute access is the test


def test_run_without_out_writes_nothing_and_matches_the_cli_run(tmp_path, monkeypatch):
    from vsim.cli.main import main

    scen = write_scenario(tmp_path)
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    result = vsim.run(scen)
    assert list(work.iterdir()) == []  # no folder, no file
    assert result.folder is None and result.complete
    assert isinstance(result.history, TimeHistory) and len(result) == len(result.t_s) > 10
    assert result.meta.long == "BASE" and result.meta.aircraft == "linear"
    assert main(["run", str(scen), "--out", str(tmp_path / "cli")]) == 0
    doc = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    assert [r["metric"] for r in result.verdicts] == [r["metric"] for r in doc["verdicts"]]
    # both judge the history as a folder stores it (float32): the same numbers, to the bit
    # (the review's notebook differed in 93 of 111: theta_error_max_deg 0.17321266 against
    # the folder's 0.17321777)
    differ = {k for k, v in doc["metrics"].items()
              if isinstance(v, float) and result.metrics.get(k) != v}
    assert not differ, sorted(differ)
    assert "rows" in repr(result.history) and len(repr(result.history)) < 200


def test_run_with_out_then_load_run_reads_the_folder(tmp_path):
    scen = write_scenario(tmp_path)
    out = tmp_path / "run"
    result = vsim.run(scen, out=out, recording=False, report=False, seed=7)
    assert sorted(p.name for p in out.iterdir()) == ["history.parquet", "metrics.json"]
    back = vsim.load_run(out)
    assert back.folder == out and result.folder == out
    assert back.meta.seed == 7
    assert back.names == result.names == TimeHistory.load(out).names
    np.testing.assert_array_equal(back["host/theta_deg"], TimeHistory.load(out)["host/theta_deg"])
    doc = json.loads((out / "metrics.json").read_text())
    assert back.metrics == doc["metrics"]
    assert [r["status"] for r in back.verdicts] == [r["status"] for r in doc["verdicts"]]
    assert [e.kind for e in back.events] == [e.kind for e in TimeHistory.load(out).events]
    assert back.not_met() == [r["metric"] for r in doc["verdicts"] if r["status"] == "not met"]


def test_bad_arguments_and_folders_are_one_line_errors(tmp_path):
    scen = write_scenario(tmp_path)
    with pytest.raises(VsimError, match="unknown argument 'sed'; allowed long, lat, out"):
        vsim.run(scen, sed=3)
    with pytest.raises(VsimError, match="not a run folder"):
        vsim.load_run(tmp_path / "nowhere")
    with pytest.raises(VsimError, match="no saved time history"):
        vsim.load_run(tmp_path)


def _history() -> TimeHistory:
    t = np.arange(0.0, 2.0, 0.5)
    return TimeHistory(t, {"host/q_deg_s": np.sin(t), "vss/engaged": np.ones(4)},
                       meta={"scenario": "x.toml", "long": "F", "seed": 2})


def test_to_pandas_has_the_signals_and_their_units():
    pd = pytest.importorskip("pandas")
    th = _history()
    df = th.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == th.names and df.index.name == "t_s"
    np.testing.assert_array_equal(df.index.to_numpy(), th.t_s)
    np.testing.assert_array_equal(df["host/q_deg_s"].to_numpy(), th["host/q_deg_s"])
    assert df.attrs["units"] == {"t_s": "s", "host/q_deg_s": "deg/s", "vss/engaged": ""}
    assert df.attrs["meta"]["long"] == "F" and df.attrs["complete"] is True


def test_to_xarray_has_units_in_attrs():
    pytest.importorskip("xarray")
    th = _history()
    ds = th.to_xarray()
    assert ds["host/q_deg_s"].attrs["units"] == "deg/s"
    assert ds["t_s"].attrs["units"] == "s"
    np.testing.assert_array_equal(ds["host/q_deg_s"].values, th["host/q_deg_s"])
    assert ds.attrs["long"] == "F" and ds.attrs["seed"] == 2 and ds.attrs["complete"] == 1
    assert json.loads(ds.attrs["vsim_meta"])["scenario"] == "x.toml"


@pytest.mark.parametrize("method, module", [("to_pandas", "pandas"), ("to_xarray", "xarray")])
def test_a_missing_extra_says_which_to_install(monkeypatch, method, module):
    monkeypatch.setitem(sys.modules, module, None)  # import of it fails, as if not installed
    with pytest.raises(ImportError, match=rf"needs {module}.*pip install 'vsim\[notebook\]'"):
        getattr(_history(), method)()
