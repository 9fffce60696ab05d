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


def test_each_test_process_removes_its_own_gains_folder_as_it_ends(tmp_path):
    # conftest gives every test process (each xdist worker too) a gains folder of its own
    probe = ("import os, sys; sys.path.insert(0, 'tests'); import conftest; "
             "folder = os.environ['VSIM_GAINS_DIR']; open(folder + '/B26.toml', 'w').close(); "
             "print(folder)")
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    env.pop("VSIM_GAINS_DIR", None)
    run = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True, timeout=120)
    folder = Path(run.stdout.strip())
    assert folder.parent == tmp_path
    assert not folder.exists(), "the test gains folder outlived its process"
