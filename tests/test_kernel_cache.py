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
    assert "compiling the emulation loop for this machine, once" in caplog.text
