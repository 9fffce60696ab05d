""".ci/run leaves nothing behind on the machine that runs it.

Each run builds a new virtual environment (1.5 GB with the project's dependencies) in a
temporary folder. Left there, every CI run on one machine kept its own, until the disk
was full and the next run's ``pip install`` failed with ``No space left on device``.
The test runs the real script with stand-in tools on ``PATH``: a ``python3`` whose venv
fails as it is activated (the script then stops, as on any failed step), and a
``chromium``, so the script installs nothing.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT

SCRIPT = ROOT / ".ci" / "run"

#: A python3 whose ``-m venv DIR`` makes a venv that fails as it is sourced.
FAKE_PYTHON3 = """#!/bin/sh
if [ "$1" = "-m" ] && [ "$2" = "venv" ]; then
  mkdir -p "$3/bin" && printf 'echo fake venv activated; return 3\\n' > "$3/bin/activate"
  : > "$3/big-file"
  exit 0
fi
exit 9
"""


def _stub(folder: Path, name: str, text: str) -> None:
    path = folder / name
    path.write_text(text)
    path.chmod(0o755)


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_ci_run_removes_its_venv_when_a_step_fails(tmp_path: Path) -> None:
    stubs = tmp_path / "bin"
    stubs.mkdir()
    _stub(stubs, "python3", FAKE_PYTHON3)
    _stub(stubs, "chromium", "#!/bin/sh\nexit 0\n")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = {"PATH": f"{stubs}:/usr/bin:/bin", "TMPDIR": str(scratch), "HOME": str(tmp_path)}
    run = subprocess.run(["bash", str(SCRIPT)], env=env, capture_output=True, text=True,
                         timeout=60, check=False)
    assert "fake venv activated" in run.stdout, run.stdout + run.stderr
    assert run.returncode == 3, run.stdout + run.stderr
    assert list(scratch.iterdir()) == [], "the venv's temporary folder is left behind"
