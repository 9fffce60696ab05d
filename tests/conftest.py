"""Settings and fixtures every test shares.

The user's calibrated gains (``vsim calibrate`` writes them to the user's cache, and runs
read them before the shipped ones) would make a developer's tests fly other gains than
CI's: the suite reads and writes its own empty gains folder instead, for itself and the
processes it starts. The compiled kernels' cache stays the user's (a new one would
recompile the loop in every session).

Fixtures (CONTRIBUTING.md, "Tests"): the project's folders (:data:`ROOT`,
:data:`SCENARIOS`, :data:`MODELS`, also as fixtures of those names in lower case), a
trimmed B-26 host for tests that only read it (``b26_trimmed``), and the standard ILS
approach flown once on the linear loop (``ils_standard_linear``), for tests that read its
time history. Session-scoped fixtures are shared by every test that asks: never re-trim,
set wind on or edit what they give; a test that flies ``b26_trimmed`` resets it first
(``Host.reset``: back to its trim).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

# One BLAS thread per test process, set before numpy loads OpenBLAS: the fast lane runs
# one worker a core, and OpenBLAS's own threads (one a core, spinning while they wait)
# only fought the other worker for it. The least-squares fits (identification, the gain
# designs) took 12.6 CPU-s in test_identify_hold and test_calibration_amplitude with them,
# 4.3 without, at the same results; the processes the tests start inherit it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

if TYPE_CHECKING:
    from vsim.core.history import TimeHistory
    from vsim.host.jsbsim_host import Host


#: The checkout: ``vsim/``, ``scenarios/``, ``models/`` and ``tests/`` are in it.
ROOT = Path(__file__).resolve().parents[1]
#: The shipped scenario files.
SCENARIOS = ROOT / "scenarios"
#: The shipped model data (aircraft, C-5A tables, gains): read-only.
MODELS = ROOT / "models"


#: This test process's gains folder (:func:`pytest_configure`); empty outside a session.
_gains_dir: list[str] = []


def pytest_configure(config: pytest.Config) -> None:
    """Give this test process's calibrations a gains folder of its own.

    The tests never touch the user's own gains. The folder is made here, not as this
    module is imported: a Dask worker the tests start imports it too (to unpickle a test
    module's function) and is killed at the end, which no clean-up survives; it uses its
    parent's folder, whose ``$VSIM_GAINS_DIR`` it inherits. An xdist worker is a session
    of its own and gets its own. Left behind, one a process piled up in the temporary
    folder: 2,143 of them on the machine this was found on.
    """
    _gains_dir.append(tempfile.mkdtemp(prefix="vsim-test-gains-"))
    os.environ["VSIM_GAINS_DIR"] = _gains_dir[-1]


def pytest_unconfigure(config: pytest.Config) -> None:
    """Remove this process's gains folder at its session's end, not by ``atexit``: a Dask
    worker that imported this module is killed and runs no exit hooks, so the folder
    is made and removed by sessions only."""
    while _gains_dir:
        shutil.rmtree(_gains_dir.pop(), ignore_errors=True)


def pytest_sessionstart(session: pytest.Session) -> None:
    """Detach the disks test_run_folder mounted in a session that never tore them down.

    Its tmpfs disks (a read-only one among them) are unmounted by its fixtures; a session
    killed before its teardown leaves them mounted inside a folder that pytest later moves
    to ``garbage-*`` and then cannot delete, warning in every session after. Only mounts
    in those folders are touched: pytest renames a folder to ``garbage-`` once no session
    holds it.
    """
    try:
        mounts = Path("/proc/self/mounts").read_text().splitlines()
    except OSError:
        return
    for line in mounts:
        fields = line.split()
        if len(fields) > 2 and fields[2] == "tmpfs" and "/pytest-of-" in fields[1] \
                and "/garbage-" in fields[1]:
            subprocess.run(["umount", "-l", fields[1]], capture_output=True, check=False)


#: A one-second pitch step on the linear host: the cheapest whole run.
STEP_SCENARIO = """
[scenario]
duration_s = 1.0
[host]
aircraft = "linear"
[long]
config = "BASE"
[inputs]
kind = "step"
computer_elevator_deg = { type = "step", amplitude = -2.0, t_s = 0.5 }
"""


def cache_with_own_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                          folder: str) -> Path:
    """A user cache (``VSIM_CACHE_DIR``) under ``tmp_path`` whose ``folder`` is the test's
    own and empty; every other folder (compiled loop, designs, host measurements) is the
    user's, linked, so that a run does not compile and measure everything again.
    Returns the cache's root."""
    from vsim.core.paths import user_cache_dir

    real = user_cache_dir()
    real.mkdir(parents=True, exist_ok=True)
    cache = tmp_path / "cache"
    cache.mkdir()
    for entry in real.iterdir():
        if entry.name != folder:
            (cache / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
    monkeypatch.setenv("VSIM_CACHE_DIR", str(cache))
    return cache


def write_scenario(folder: Path, text: str = STEP_SCENARIO, name: str = "step.toml") -> Path:
    """``text`` written as ``folder/name``; the file's path."""
    path = folder / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def flown_pair(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """:data:`STEP_SCENARIO` run by ``vsim run`` whole (``full``: history, report,
    recording, metrics) and without report or recording (``bare``), once a test file.

    For tests that need a finished run folder to read, damage or report again: they work
    on their own copy (:func:`copy_pair`) and never write into these.
    """
    from vsim.cli.main import main

    folder = tmp_path_factory.mktemp("flown_pair")
    full, bare = folder / "full", folder / "bare"
    assert main(["run", str(write_scenario(folder)), "--out", str(full)]) == 0
    bare_text = STEP_SCENARIO + "[outputs]\nreport = false\nrecording = false\n"
    assert main(["run", str(write_scenario(folder, bare_text, "bare.toml")), "--out",
                 str(bare)]) == 0
    return full, bare


def copy_pair(pair: tuple[Path, Path], parent: Path) -> tuple[Path, Path]:
    """The run folders of ``pair`` (:func:`flown_pair`) copied to ``parent/full`` and
    ``parent/bare``."""
    import shutil

    return (Path(shutil.copytree(pair[0], parent / "full")),
            Path(shutil.copytree(pair[1], parent / "bare")))


@pytest.fixture(scope="session")
def root() -> Path:
    """The checkout's folder (:data:`ROOT`)."""
    return ROOT


@pytest.fixture(scope="session")
def scenarios() -> Path:
    """The shipped scenarios' folder (:data:`SCENARIOS`)."""
    return SCENARIOS


@pytest.fixture(scope="session")
def models() -> Path:
    """The shipped models' folder (:data:`MODELS`), read-only."""
    return MODELS


@pytest.fixture(scope="module")
def b26_trimmed() -> Host:
    """The JSBSim B-26 trimmed at the default approach condition, one per test file.

    Not one per session: what a file's tests do to the host's engines is not all undone
    by ``reset()`` (test_b26's runs left test_host's throttle step without thrust).

    Its trim result and surface limits may be read, and it may be linearized or flown
    from a ``reset()`` (back to the trim); a test that re-trims it or sets wind or
    turbulence on it builds its own host (about a second).
    """
    from vsim.core.flight import FlightCondition
    from vsim.host.jsbsim_host import Host

    host = Host("B26")
    host.trim(FlightCondition())
    return host


@pytest.fixture(scope="session")
def ils_standard_linear() -> TimeHistory:
    """``ils_standard.toml`` as shipped, flown whole on the linear loop, once a session.

    Read its signals and events; do not write into them (every test gets the same
    arrays). About six minutes of simulated approach.
    """
    from vsim.sim.approach_linear import fly_linear_scenario
    from vsim.sim.scenario import load_scenario

    return fly_linear_scenario(load_scenario(SCENARIOS / "ils_standard.toml"))


class FaultyHost:
    """A host whose reads after the first ``after`` come through ``fault`` (a failed host).

    ``fault(m)`` returns what the read gives instead, or raises.
    """

    def __init__(self, host: Host, after: int, fault: Callable[[np.ndarray], np.ndarray]
                 ) -> None:
        self._host, self._left, self._fault = host, after, fault

    def __getattr__(self, name: str) -> object:
        return getattr(self._host, name)

    def read(self) -> np.ndarray:
        m = self._host.read()
        self._left -= 1
        return self._fault(m) if self._left < 0 else m


def follower_closed_loop(target, host, design) -> tuple[np.ndarray, np.ndarray]:
    """A lateral model and a known linear host flown together by an explicit follower.

    The closed form of docs/lateral_vss.md: the host ``x_dot = A x + G w + B u`` with
    its own gust response ``G`` (its aerodynamic columns), the follower's commands
    ``u = K_x x_m + K_w w + K_e (C_m x_m - x)`` from the model's state and inputs, flown
    from rest with a wheel doublet, a pedal step and a side gust over 20 s.

    Parameters
    ----------
    target : control.StateSpace
        The lateral model (beta, p, r, phi outputs, rad and rad/s).
    host : control.StateSpace
        The host, states beta, p, r, phi (rad, rad/s), inputs the follower's commands.
    design : vsim.vss.lateral_follow.LateralFollowDesign
        The follower's gains for that host and model.

    Returns
    -------
    err, model : numpy.ndarray
        The following errors (model less host: beta, p, r, phi) and the model's outputs,
        rows of 2,000 samples 0.01 s apart.
    """
    import control as ct

    from vsim.targets.lateral_reference import gust_inputs

    Am, Cm = np.asarray(target.A, float), np.asarray(target.C, float)
    Bw = np.hstack([np.asarray(target.B, float), gust_inputs(target)])
    Ah, Bh = np.asarray(host.A, float), np.asarray(host.B, float)
    Gh = np.zeros((4, 5))
    Gh[:3, 2] = Ah[:3, 0]
    Gh[1:3, 3] = Ah[1:3, 1]
    Gh[1:3, 4] = Ah[1:3, 2]
    nm = Am.shape[0]
    A = np.zeros((nm + 4, nm + 4))
    A[:nm, :nm] = Am
    A[nm:, :nm] = Bh @ (design.k_x + design.k_e @ Cm)
    A[nm:, nm:] = Ah - Bh @ design.k_e
    B = np.vstack([Bw, Gh + Bh @ design.k_w])
    C = np.hstack([Cm, -np.eye(4)])
    t = np.arange(0.0, 20.0, 0.01)
    w = np.zeros((5, t.size))
    w[0] = 0.05 * np.sin(1.5 * t) * (t < 6.0)  # model aileron, rad
    w[1] = 0.02 * (t > 3.0)  # model rudder, rad
    w[2] = 0.01 * np.sin(0.7 * t)  # side gust v_g/V
    err = ct.forced_response(ct.ss(A, B, C, np.zeros((4, 5))), t, w).outputs
    model = ct.forced_response(ct.ss(Am, Bw, Cm, np.zeros((4, 5))), t, w).outputs
    return err, model
