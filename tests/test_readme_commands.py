"""Every command the README shows runs: exit 0 and no traceback (issue 20).

The README's code blocks are read as they are, so an example that stops working, or a
new one, is tested without editing this file. Long commands are shortened only by a flag
the command itself offers (``vsim run --duration``, ``vsim campaign --dry-run``,
``vsim calibrate --iterations``); the commands run in order in one scratch folder where
``scenarios/`` is the project's, so ``vsim report runs/step5`` finds the run made before it.
"""

from __future__ import annotations

import hashlib
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

README = ROOT / "README.md"

#: Examples that need what a test machine does not have, with the reason.
NOT_RUN = {
    "--scheduler": "needs the user's own Dask cluster (tcp://head:8786)",
}

#: Flags that shorten a command without changing what it exercises.
SHORTER = {
    "run": ["--duration", "20"],
    "campaign": ["--dry-run"],
    "calibrate": ["--iterations", "1"],
}


def readme_commands() -> list[str]:
    """Each ``vsim ...`` command in the README's bash blocks, comments and pip steps dropped."""
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    commands = []
    for block in blocks:
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            for part in line.split("&&"):
                part = part.strip()
                if part.startswith("vsim "):
                    commands.append(part)
    return commands


def _argv(command: str) -> list[str]:
    words = shlex.split(command)[1:]
    if words[0] == "run" and words[1].endswith("ils_standard.toml") and words[-1] == (
            "runs/ils_standard"):
        return words  # the main job, whole: its recording and report are what it promises
    return words + SHORTER.get(words[0], [])


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory) -> dict[str, object]:
    work = tmp_path_factory.mktemp("readme")
    (work / "scenarios").symlink_to(ROOT / "scenarios")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = {"models before": _models_digest()}
    for command in readme_commands():
        if any(flag in command for flag in NOT_RUN):
            continue
        done[command] = subprocess.run(  # this checkout's vsim, not another installed one
            [sys.executable, "-m", "vsim", *_argv(command)], cwd=work, env=env,
            capture_output=True, text=True, timeout=900, stdin=subprocess.DEVNULL)
    done["models after"] = _models_digest()
    done["left in the folder"] = sorted(p.name for p in work.iterdir())
    return done


def _models_digest() -> dict[str, str]:
    return {str(p.relative_to(ROOT)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((ROOT / "models").rglob("*"))
            if p.is_file() and "__pycache__" not in p.parts}


def test_the_readme_shows_the_commands_a_user_meets():
    commands = readme_commands()
    assert commands[0].startswith("vsim run scenarios/ils_standard.toml")
    names = {shlex.split(c)[1] for c in commands}
    assert {"run", "campaign", "report", "compare", "hq", "modes", "calibrate"} <= names


@pytest.mark.slow
@pytest.mark.parametrize("command", readme_commands())
def test_readme_command_runs(command, outcomes):
    skip = [why for flag, why in NOT_RUN.items() if flag in command]
    if skip:
        pytest.skip(skip[0])
    done = outcomes[command]
    said = done.stdout + done.stderr
    assert done.returncode == 0, f"{command}: exit {done.returncode}\n{said[-2000:]}"
    assert "Traceback" not in said, said[-2000:]


@pytest.mark.slow
def test_the_main_job_leaves_a_recording_and_an_error_report(outcomes):
    main_job = readme_commands()[0]
    out = outcomes[main_job]
    assert out.returncode == 0
    folder = Path(shlex.split(main_job)[-1])
    printed = out.stdout
    for name in ("report.html", "recording.rrd", "metrics.json", "history.parquet"):
        assert str(folder / name) in printed


@pytest.mark.slow
def test_the_readme_commands_leave_the_shipped_data_as_it_was(outcomes):
    # models/ is read-only at run time: calibrated gains go to the user's cache
    assert outcomes["models after"] == outcomes["models before"]


@pytest.mark.slow
def test_the_readme_commands_write_only_under_the_folders_they_name(outcomes):
    # every README command names its output folder (runs/...): nothing lands in the
    # current folder by default (vsim linkage once wrote zero.png there)
    assert outcomes["left in the folder"] == ["runs", "scenarios"]
