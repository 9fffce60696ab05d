"""The user's gains folder is worked out in one place: runs and the campaign digest agree."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

from vsim.campaign.execute import models_digest
from vsim.cli.main import main
from vsim.vss.gains import user_gains_file


def test_the_campaign_digest_hashes_the_gains_runs_read(tmp_path, monkeypatch):
    gains = tmp_path / "gains"
    monkeypatch.setenv("VSIM_GAINS_DIR", str(gains))
    none_yet = models_digest()
    gains.mkdir()
    user_gains_file("B26").write_text("# a user's calibration\n")
    assert user_gains_file("B26").parent == gains
    calibrated = models_digest()
    assert calibrated != none_yet, "a run would read these gains; a resume must not reuse"
    user_gains_file("B26").write_text("# calibrated again\n")
    assert models_digest() not in (none_yet, calibrated)


def test_calibrate_help_names_the_gains_folder_variable(capsys):
    with pytest.raises(SystemExit):
        main(["calibrate", "--help"])
    assert "$VSIM_GAINS_DIR" in capsys.readouterr().out


def test_the_tests_calibrate_into_a_gains_folder_of_their_own():
    folder = Path(os.environ["VSIM_GAINS_DIR"])
    assert folder.name.startswith("vsim-test-gains-") and folder.is_dir()
    assert user_gains_file("B26").parent == folder


def _child_env(tmp: Path) -> dict[str, str]:
    env = {**os.environ, "TMPDIR": str(tmp)}
    env.pop("VSIM_GAINS_DIR", None)
    env.pop("PYTEST_XDIST_WORKER", None)
    return env


def test_a_test_session_removes_its_gains_folder_as_it_ends(tmp_path):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
         "--basetemp", str(tmp_path / "base"), "tests/test_gains_dir.py", "-k",
         "folder_of_their_own"], cwd=ROOT, env=_child_env(scratch), capture_output=True,
        text=True, timeout=300, check=False)
    assert run.returncode == 0 and "1 passed" in run.stdout, run.stdout + run.stderr
    assert list(scratch.iterdir()) == [], "the session's gains folder outlived it"


def test_a_process_that_imports_conftest_makes_no_gains_folder(tmp_path):
    # a Dask worker does, to unpickle a test module's function, and is killed at the end
    probe = "import sys; sys.path.insert(0, 'tests'); import conftest, os; os._exit(0)"
    subprocess.run([sys.executable, "-c", probe], cwd=ROOT, env=_child_env(tmp_path),
                   check=True, timeout=120)
    assert list(tmp_path.iterdir()) == []
