"""Where the compiled loop is cached, and the note a first compile gives."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path

from conftest import ROOT

import vsim.sim.kernels.loop as kernel_loop
from vsim.core.compiled import cache_dir
from vsim.sim.kernels import compiled_here, loop_cache_folder
from vsim.sim.runner import run
from vsim.sim.scenario import load_scenario


def _in_fresh_process(code: str, cache: Path) -> str:
    env = {**os.environ, "VSIM_CACHE_DIR": str(cache)}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, check=True)
    return done.stdout.strip()


def test_cache_folder_named_by_the_sources(tmp_path: Path) -> None:
    """Under $VSIM_CACHE_DIR, one folder per version of the kernels' sources."""
    folder = Path(_in_fresh_process(
        "import numba, vsim.sim.kernels as k; print(numba.config.CACHE_DIR)", tmp_path))
    assert folder.parent == tmp_path / "numba"
    assert len(folder.name) == 16 and int(folder.name, 16) >= 0
    assert folder.name == cache_dir().name  # the same sources here: the same name


def test_empty_cache_is_not_compiled(tmp_path: Path) -> None:
    assert _in_fresh_process(
        "from vsim.sim.kernels import compiled_here; print(compiled_here())", tmp_path) == "False"


def test_another_checkouts_cache_is_not_this_ones(tmp_path: Path) -> None:
    """numba keeps a subfolder per checkout path (``kernels_<sha1 of the folder>``): the
    loop another checkout compiled under the same cache folder is no cache of this one."""
    code = ("import numba, pathlib, vsim.sim.kernels as k; d = pathlib.Path(numba.config."
            "CACHE_DIR) / 'kernels_0123456789abcdef0123456789abcdef01234567'; "
            "d.mkdir(parents=True); (d / 'loop.frame_step-1082.py311.nbi').write_bytes(b''); "
            "print(k.compiled_here())")
    assert _in_fresh_process(code, tmp_path) == "False"


def test_compiled_here_reads_where_numba_writes() -> None:
    """The folder :func:`compiled_here` looks in is the one numba's own cache of
    ``frame_step`` names (its locator's path), and after a run it holds the index."""
    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=0.5)
    run(sc)  # compiled, or loaded from this checkout's cache
    numba_folder = Path(kernel_loop.frame_step._cache._cache_path)
    assert numba_folder == loop_cache_folder()
    assert numba_folder.parent == cache_dir()
    assert any(numba_folder.glob("loop.frame_step-*.nbi"))
    assert compiled_here()


def test_first_compile_is_announced(monkeypatch, caplog) -> None:  # noqa: ANN001
    """A run that will compile says so on the vsim logger (the CLI prints it); a cached one not."""
    sc = load_scenario(ROOT / "scenarios" / "ils_standard.toml", duration_s=1.0)
    run(sc)  # compiles here if nothing did before
    with caplog.at_level(logging.INFO, logger="vsim"):
        run(sc)
    assert "compiling" not in caplog.text  # this process has it cached by now
    monkeypatch.setattr(kernel_loop, "compiled_here", lambda: False)
    with caplog.at_level(logging.INFO, logger="vsim"):
        run(sc)
    assert "compiling the emulation loop (numba), once for this checkout" in caplog.text
