"""No function in vsim/ over 80 lines without its reason in the docstring (issue 21)."""

from __future__ import annotations

import subprocess
import sys

from conftest import ROOT


def test_no_function_is_too_long_without_a_reason() -> None:
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "long_functions.py")],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
