"""``vsim``'s console runs use one OpenBLAS thread (vsim.cli.main.one_blas_thread)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import ROOT

from vsim.cli.main import one_blas_thread

#: Imports numpy and scipy.linalg (each with its OpenBLAS) after ``one_blas_thread`` or
#: not, uses both, and prints the process's native threads.
_PROBE = (
    "import os, sys\n"
    "if sys.argv[1] == 'one':\n"
    "    from vsim.cli.main import one_blas_thread; one_blas_thread()\n"
    "import numpy as np, scipy.linalg as sl\n"
    "a = np.random.default_rng(1).normal(size=(300, 300)); (a @ a).sum(); sl.expm(a / 300)\n"
    "print(len(os.listdir('/proc/self/task')))\n"
)


#: What OpenBLAS reads for its thread count, in its order (a Dask test earlier in the same
#: worker may leave OMP_NUM_THREADS=1 in the environment, which OpenBLAS obeys too).
_BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def _threads(mode: str) -> int:
    env = {k: v for k, v in os.environ.items() if k not in _BLAS_THREAD_VARS}
    env["PYTHONPATH"] = str(ROOT)
    done = subprocess.run([sys.executable, "-c", _PROBE, mode], capture_output=True,
                          text=True, env=env, check=True, timeout=120)
    return int(done.stdout.split()[-1])


def test_one_blas_thread_is_set_unless_the_user_chose(monkeypatch):
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    one_blas_thread()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "3")
    one_blas_thread()
    assert os.environ["OPENBLAS_NUM_THREADS"] == "3"


@pytest.mark.skipif(not os.path.isdir("/proc/self/task") or (os.cpu_count() or 1) < 2,
                    reason="counts Linux's threads of a process on a machine of 2+ cores")
def test_a_console_process_starts_no_blas_threads():
    """OpenBLAS starts a thread a core at its load unless told one: with it, the process
    holds no more threads than Python's own."""
    assert _threads("one") < _threads("default")
