"""The user's gains folder is worked out in one place: runs and the campaign digest agree."""

import pytest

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
