"""``vsim``'s console runs keep pyarrow's allocator off huge pages
(vsim.cli.main.arrow_without_huge_pages)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import ROOT

from vsim.cli.main import arrow_without_huge_pages, main

#: Loads pyarrow's library, after ``arrow_without_huge_pages`` or not, with mimalloc
#: printing its options as it starts (to stderr).
_PROBE = (
    "import sys\n"
    "if sys.argv[1] == 'off':\n"
    "    from vsim.cli.main import arrow_without_huge_pages; arrow_without_huge_pages()\n"
    "import pyarrow as pa\n"
    "pa.array([1.0, 2.0]); print(pa.default_memory_pool().backend_name)\n"
)


def _allocator_options(mode: str) -> tuple[str, str]:
    """(pyarrow's memory backend, mimalloc's option lines) of a fresh process."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MIMALLOC_")}
    env.update(PYTHONPATH=str(ROOT), MIMALLOC_VERBOSE="1")
    done = subprocess.run([sys.executable, "-c", _PROBE, mode], capture_output=True,
                          text=True, env=env, check=True, timeout=120)
    return done.stdout.split()[-1], done.stderr


def test_it_is_set_unless_the_user_chose(monkeypatch):
    monkeypatch.delenv("MIMALLOC_ALLOW_THP", raising=False)
    arrow_without_huge_pages()
    assert os.environ["MIMALLOC_ALLOW_THP"] == "0"
    monkeypatch.setenv("MIMALLOC_ALLOW_THP", "1")
    arrow_without_huge_pages()
    assert os.environ["MIMALLOC_ALLOW_THP"] == "1"


def test_the_console_sets_it_first(monkeypatch, capsys):
    """``vsim`` with no command prints its help: it set the option before that."""
    monkeypatch.delenv("MIMALLOC_ALLOW_THP", raising=False)
    assert main([]) == 2
    assert os.environ["MIMALLOC_ALLOW_THP"] == "0"
    assert "usage" in capsys.readouterr().out


def test_pyarrows_allocator_reads_it():
    """mimalloc 3 (pyarrow's) allows huge pages unless told not to, and reads the setting
    as pyarrow's library loads: after the call, its own option line says 0."""
    backend, default = _allocator_options("default")
    if backend != "mimalloc" or "'allow_thp'" not in default:
        pytest.skip(f"pyarrow allocates through {backend}, without mimalloc 3's allow_thp")
    assert "option 'allow_thp': 1" in default
    assert "option 'allow_thp': 0" in _allocator_options("off")[1]
