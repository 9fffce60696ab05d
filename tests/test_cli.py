"""The command line: help for every subcommand, one-line errors, exit status 2."""

import subprocess
import sys

import pytest

from vsim.cli.main import COMMANDS, build_parser, main


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_subcommand_explains_itself(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    assert "usage: vsim " + name in capsys.readouterr().out


def test_unknown_command_is_one_line_exit_2():
    proc = subprocess.run(
        [sys.executable, "-m", "vsim.cli.main", "no-such-command"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "invalid choice" in proc.stderr


def test_parser_builds():
    assert build_parser().prog == "vsim"


def test_a_reader_that_goes_away_gets_no_traceback():
    """``vsim linkage | head -1``: the pipe closes early; exit 141, nothing on stderr."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-c", "import sys; from vsim.cli.main import main; "
                             "sys.exit(main(['linkage']))"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # gone before the command prints anything
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141
    assert "Traceback" not in err and "BrokenPipeError" not in err, err


def test_a_full_disk_is_one_line_not_a_traceback(monkeypatch, capsys):
    """The machine's errors (a full disk, no permission) end a command with one line
    naming the file, exit 1; a campaign whose status write met a full disk printed a
    worker traceback."""
    import errno

    import vsim.cli.compare as cmd

    def full(args):
        raise OSError(errno.ENOSPC, "No space left on device", "/runs/F-T__s1/status.json")

    monkeypatch.setattr(cmd, "run", full)
    assert main(["compare", "a", "b"]) == 1
    err = capsys.readouterr().err
    assert err == ("vsim compare: error: No space left on device: "
                   "/runs/F-T__s1/status.json\n")
