"""A run's trim, its engine balance started from a cached throttle (vsim/host/balanced_trim.py).

The throttle is measured on a fresh host, so the run's host trims alike whether it was
measured or read; the trim it reaches is a trim (the accelerations JSBSim's trim zeroes,
the engines settled at the trim thrust), and it is the two-trim path's trim to the
round-off of JSBSim's iterations.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, cache_with_own_folder

from vsim.host.balanced_trim import FOLDER, balanced_throttle, trim_balanced
from vsim.sim import runner
from vsim.sim.scenario import load_scenario
from vsim.task.slot import apply_wind

ILS = ROOT / "scenarios" / "ils_standard.toml"


@pytest.fixture
def throttle_cache(tmp_path, monkeypatch) -> Path:
    """A user cache whose balanced-throttle folder is the test's own and empty; the
    others (compiled loop, designs, schedules) are the user's, linked."""
    return cache_with_own_folder(tmp_path, monkeypatch, FOLDER) / FOLDER


def _host(scenario):
    """A fresh B26 with the scenario's wind and turbulence, untrimmed (as prepare makes it)."""
    host = runner.make_host(scenario.aircraft, scenario.dt_s)
    apply_wind(host, scenario)
    return host


def _trim_fields(trim) -> dict:
    return {f.name: getattr(trim, f.name) for f in dataclasses.fields(trim)
            if isinstance(getattr(trim, f.name), float)}


def test_the_run_host_trims_alike_measured_or_read(throttle_cache, caplog):
    """The first host measures the throttle (one file), the second reads it (the log
    says a hit): both trim to the same bits, read the same, and fly the same first
    second; the throttle is the one a fresh host balances at on its own."""
    sc = load_scenario(ILS)
    cond = sc.flight_condition()
    own = _host(sc)
    own.trim(cond)
    hosts, trims = [], []
    for said in ("cache miss", "cache hit"):
        host = _host(sc)
        caplog.clear()
        with caplog.at_level(logging.DEBUG, logger="vsim.host.trim_schedule"):
            trims.append(trim_balanced(host, cond))
        assert any(f"{FOLDER}: {said}" in r.getMessage() for r in caplog.records), said
        hosts.append(host)
        assert host.balanced_throttle(cond) == own.balanced_throttle(cond)
    assert len(list(throttle_cache.glob("*.json"))) == 1
    assert trims[0] == trims[1]
    rows = []
    for host in hosts:
        flown = []
        for _ in range(120):
            host.step()
            flown.append(host.read().copy())
        rows.append(np.array(flown))
    assert np.array_equal(rows[0], rows[1])


def test_the_trim_from_the_cached_throttle_is_the_two_trim_paths_trim(throttle_cache):
    """The angular accelerations are inside JSBSim's trim tolerance (1e-4 rad/s^2:
    vsim.host.trim._TRIM_RESIDUALS; the balance's moment re-trim zeroes them), the
    linear ones (the settled engines' thrust is the trim's to 2e-3) are the two-trim
    path's to 1e-6 ft/s^2, and every field of the trim is the two-trim path's to 1e-9
    (relative; at least 1e-9 absolute): the same trim, in one JSBSim trim."""
    sc = load_scenario(ILS)
    cond = sc.flight_condition()
    two = _host(sc)
    expected = two.trim(cond)
    host = _host(sc)
    trim = trim_balanced(host, cond)
    for key in ("q_dot", "p_dot", "r_dot"):
        assert abs(host._get(key)) < 1e-4, key
    for key in ("u_dot", "v_dot", "w_dot"):
        assert host._get(key) == pytest.approx(two._get(key), abs=1e-6), key
    got, want = _trim_fields(trim), _trim_fields(expected)
    for name, value in want.items():
        assert got[name] == pytest.approx(value, rel=1e-9, abs=1e-9), name
    assert trim.extra["engine_rpm"] == pytest.approx(expected.extra["engine_rpm"], rel=1e-9)


def test_a_torn_or_impossible_throttle_is_measured_again(throttle_cache):
    """A file that does not hold a throttle in 0..1 is a miss: measured and rewritten."""
    sc = load_scenario(ILS)
    cond = sc.flight_condition()
    balanced_throttle(_host(sc), cond)
    (path,) = throttle_cache.glob("*.json")
    good = json.loads(path.read_text())
    assert 0.0 < good < 1.0
    for bad in ("1.5", "NaN", '"0.5"', "true", "{", ""):
        path.write_text(bad)
        assert balanced_throttle(_host(sc), cond) == good, bad
        assert json.loads(path.read_text()) == good


def test_a_host_that_balanced_itself_keeps_its_throttle(throttle_cache):
    """Its own balance is kept (a reset is as it was); a throttle outside 0..1 is refused;
    a host without piston engines (the linear host) trims as ever, with no file."""
    sc = load_scenario(ILS)
    cond = sc.flight_condition()
    host = _host(sc)
    host.trim(cond)
    own = host.balanced_throttle(cond)
    host.start_balance_at(cond, 0.25)
    assert host.balanced_throttle(cond) == own
    trim_balanced(host, cond)  # a reset: its own throttle, no cache read or written
    assert host.balanced_throttle(cond) == own
    assert not list(throttle_cache.glob("*.json"))
    with pytest.raises(ValueError, match="allowed 0..1"):
        _host(sc).start_balance_at(cond, 1.5)
    linear = runner.make_host("linear", None)
    trim_balanced(linear, cond)
    assert not list(throttle_cache.glob("*.json"))


def test_the_key_holds_the_host_class():
    """A measurement is flown on a fresh host of the run host's class: two classes at
    the same aircraft, step, terrain and condition never share an entry."""
    from vsim.core.flight import FlightCondition
    from vsim.host.trim_schedule import host_digest

    class Host:
        aircraft, dt_s, terrain_ft = "B26", 1.0 / 120.0, 0.0

    class Other(Host):
        pass

    cond = FlightCondition()
    assert host_digest(Host(), cond, "x") == host_digest(Host(), cond, "x")
    assert host_digest(Host(), cond, "x") != host_digest(Other(), cond, "x")
