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


#: Loads pyarrow's library as ``_PROBE`` does, then prints the kernel's huge-page flag
#: of this process and of a process it starts (``THP_enabled`` of /proc/<pid>/status).
_PROCESS_PROBE = (
    "import subprocess, sys\n"
    "if sys.argv[1] == 'off':\n"
    "    from vsim.cli.main import arrow_without_huge_pages; arrow_without_huge_pages()\n"
    "import pyarrow as pa\n"
    "pa.array([1.0, 2.0])\n"
    "def flag(text):\n"
    "    return [w.split()[1] for w in text.splitlines() if w.startswith('THP_enabled')]\n"
    "child = subprocess.run(['cat', '/proc/self/status'], capture_output=True, text=True)\n"
    "print(*flag(open('/proc/self/status').read()), *flag(child.stdout))\n"
)


def _huge_page_flags(mode: str) -> list[str]:
    """The kernel's THP_enabled of a fresh process and of its child ([] where not shown)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MIMALLOC_")}
    env.update(PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", _PROCESS_PROBE, mode], capture_output=True,
                          text=True, env=env, check=True, timeout=120)
    return done.stdout.split()


def test_the_whole_process_and_its_children_go_without_huge_pages():
    """Not pyarrow's memory alone: mimalloc told not to sets the process's own flag
    (prctl PR_SET_THP_DISABLE), which the processes it starts inherit, so numpy's
    arrays, the recording's child and Dask workers go without huge pages too."""
    backend, options = _allocator_options("default")
    default = _huge_page_flags("default")
    if backend != "mimalloc" or "'allow_thp'" not in options or len(default) != 2:
        pytest.skip("no mimalloc 3 under pyarrow, or no THP_enabled in /proc/self/status")
    assert default == ["1", "1"]
    assert _huge_page_flags("off") == ["0", "0"]
