"""The run's linearization, measured on a host of its own and cached (vsim/host/lin_cache.py).

A run's host that linearized itself would leave JSBSim 1e-12 away from where its trim
left it, and a cached linearization would skip that, so a run's bits would depend on
the cache. These tests hold the fresh host's matrices to those the run's host gives
itself (so every design keyed by them is the same), the run's host to its trim, a run
read from the cache to the one that measured, and the key to what it depends on.
"""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, cache_with_own_folder

from vsim.host.balanced_trim import trim_balanced
from vsim.host.lin_cache import FOLDER, linearization_digest, run_linearization, trim_digest
from vsim.sim import runner
from vsim.sim.scenario import load_scenario
from vsim.task.slot import apply_wind

ILS = ROOT / "scenarios" / "ils_standard.toml"


@pytest.fixture
def lin_cache(tmp_path, monkeypatch) -> Path:
    """A user cache whose linearizations folder is empty and the test's own; every other
    folder (compiled loop, designs, trim schedules) is the user's, linked, so that a run
    does not compile and trim everything again."""
    return cache_with_own_folder(tmp_path, monkeypatch, FOLDER)


def _trimmed(scenario):
    """A B26 as prepare makes it: the scenario's wind and turbulence, then the trim (its
    engine balance from the cached throttle)."""
    host = runner.make_host(scenario.aircraft, scenario.dt_s)
    apply_wind(host, scenario)
    trim_balanced(host, scenario.flight_condition())
    return host


def test_fresh_host_gives_the_run_hosts_own_matrices_and_leaves_it_alone(lin_cache):
    """The matrices and engine model measured on a fresh host (turbulence off, the steady
    wind set) are those the run's host, turbulence and all, gives itself, to the bit;
    read back from the cache they are the same again, and the run's host is never moved
    from its trim (its measurements, trim and clock)."""
    sc = load_scenario(ILS)
    own = _trimmed(sc)
    assert own.gusty and any(own.wind_ned_fps)  # the case that matters: wind and gusts
    expected = own.linearize_matrices()
    run_host = _trimmed(sc)
    state0, trim0, t0 = run_host.read().copy(), run_host.trim_result, run_host.t_s
    for _ in range(2):  # measured (a miss), then read (a hit)
        lin = run_linearization(run_host)
        for k in "ABCD":
            assert np.array_equal(getattr(lin, k), getattr(expected, k)), k
        assert (lin.states, lin.inputs, lin.outputs, lin.name) == \
            (expected.states, expected.inputs, expected.outputs, expected.name)
        assert run_host.engine_model == own.engine_model
        assert np.array_equal(run_host.read(), state0)
        assert run_host.trim_result == trim0 and run_host.t_s == t0
    assert len(list((lin_cache / FOLDER).glob("*.json"))) == 1


def test_a_run_flies_the_same_bits_measured_or_read(lin_cache):
    """A turbulent ILS run whose linearization was measured and one that read it from the
    cache: the same history, bit for bit (a run whose host linearized itself and one whose
    host did not differ here in 82 of 93 signals, by up to 1e-8 ft of height)."""
    from test_loop import _same

    sc = load_scenario(ILS, duration_s=10.0)
    first = runner.run(sc)
    assert len(list((lin_cache / FOLDER).glob("*.json"))) == 1
    _same(first, runner.run(sc))


def test_prepare_leaves_its_host_as_its_trim_left_it(lin_cache):
    """No re-trim after the linearization: the run's host reads as a host just trimmed
    alike; a host a caller passes in still linearizes itself (no cache file)."""
    sc = load_scenario(ILS, duration_s=10.0)
    st = runner.prepare(sc)
    assert np.array_equal(st.host.read(), _trimmed(sc).read())
    passed = runner.make_host(sc.aircraft, sc.dt_s)  # prepare gives it its wind and trim
    n_files = len(list((lin_cache / FOLDER).glob("*.json")))
    runner.prepare(sc, host=passed)
    # filled by its own linearization, from the same trim: the same bits as measured
    assert passed.engine_model == st.host.engine_model and passed.engine_model
    assert len(list((lin_cache / FOLDER).glob("*.json"))) == n_files


def test_the_key_changes_with_the_wind_the_trim_and_the_aircraft_file(tmp_path, monkeypatch):
    """Another steady wind, a trim result one bit off, or one byte more in the aircraft's
    XML: another key; the same host state: the same key."""
    sc = load_scenario(ILS)
    host = _trimmed(sc)
    key = linearization_digest(host)
    assert linearization_digest(_trimmed(sc)) == key
    n, e, d = host.wind_ned_fps
    host.set_wind(n + 1.0, e, d)
    assert linearization_digest(host) != key
    host.set_wind(n, e, d)
    assert linearization_digest(host) == key
    trim = host.trim_result
    assert trim_digest(replace(trim, thrust_lbf=trim.thrust_lbf * (1 + 1e-15))) != \
        trim_digest(trim)
    models = tmp_path / "models"
    shutil.copytree(ROOT / "models", models)
    xml = models / "aircraft" / "B26" / "B26.xml"
    xml.write_text(xml.read_text() + "\n<!-- -->\n")
    monkeypatch.setenv("VSIM_MODELS", str(models))
    assert linearization_digest(_trimmed(sc)) != key


def test_a_lateral_design_at_start_leaves_the_run_host_at_its_trim(lin_cache, monkeypatch):
    """``[lat] gains = "design"`` (or a gains-cache miss): the lateral gains are designed
    on prepare's linearization, so the run's host still reads as a host just trimmed and
    never linearizes itself (it did, and was re-trimmed, before: 0.35 s and other bits)."""
    from vsim.core.run_meta import DESIGNED_AT_START
    from vsim.host.jsbsim_host import Host

    sc = load_scenario(ILS, duration_s=10.0)
    sc = replace(sc, lat=replace(sc.lat, gains="design"))
    linearized = []
    own = Host.linearize_matrices

    def counted(self):
        linearized.append(self)
        return own(self)

    monkeypatch.setattr(Host, "linearize_matrices", counted)
    st = runner.prepare(sc)
    assert st.meta.lat_gains.startswith(DESIGNED_AT_START)
    assert not any(h is st.host for h in linearized)
    assert np.array_equal(st.host.read(), _trimmed(sc).read())
