"""A command makes its --out folder only once it has something to write into it."""

import pytest

from vsim.cli.main import main
from vsim.core.errors import VsimError
from vsim.core.paths import check_output_dir, scenarios_dir

CALIBRATION = (scenarios_dir() / "lat_calibration.toml").read_text()


@pytest.mark.parametrize(
    "edit, args, needle",
    [
        (None, ["--aircraft", "f104"], "aircraft 'f104'"),  # JSBSim cannot initialise it
        (("duration_s = 30.0", "duration_s = 30.0\nframe_hz = 7.0"), [], "scenario.frame_hz"),
        (("vt_fps = 206.0", "vt_fps = 60.0"), [], "cannot trim"),
    ],
)
def test_a_refused_calibration_leaves_no_folder(tmp_path, capsys, edit, args, needle):
    text = CALIBRATION if edit is None else CALIBRATION.replace(*edit)
    assert edit is None or edit[0] in CALIBRATION
    scen = tmp_path / "cal.toml"
    scen.write_text(text)
    top = tmp_path / "calx"
    rc = main(["calibrate", "--scenario", str(scen), "--no-write", "--out", str(top / "a"),
               *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and needle in err[-1], err
    assert not top.exists(), "the --out folder or its parent was made for nothing"


def test_check_output_dir_makes_nothing_and_refuses_files(tmp_path):
    assert check_output_dir(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert not (tmp_path / "a").exists()
    (tmp_path / "f").write_text("")
    with pytest.raises(VsimError, match="is an existing file"):
        check_output_dir(tmp_path / "f")
    with pytest.raises(VsimError, match="a parent of the output folder is an existing file"):
        check_output_dir(tmp_path / "f" / "sub")
