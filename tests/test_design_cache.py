"""vsim.core.design_cache: a run's designs read back exactly, and missed when an input changes."""

import json

import numpy as np
import pytest

from vsim.core import design_cache
from vsim.core.flight import FlightCondition
from vsim.core.statespace import StateSpace
from vsim.host.linear_host import LinearHost
from vsim.targets.longitudinal import c5a_longitudinal_matrices
from vsim.vss import following


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    """An empty design cache (the compiled kernels' cache is not read by these tests)."""
    monkeypatch.setenv("VSIM_CACHE_DIR", str(tmp_path))
    return tmp_path / "designs"


@pytest.fixture(scope="module")
def host_lin():
    h = LinearHost()
    h.trim(FlightCondition())
    return StateSpace.of(h.linearize())


def _count(folder):
    return len(list(folder.rglob("*.json"))) if folder.exists() else 0


def test_cached_pitch_gains_are_the_designed_gains_exactly(cache, host_lin):
    dt = 1.0 / 120.0
    designed = following.sweep_gains(following.pitch_plant(host_lin), 1.5 * dt, 25.0, 0.3,
                                     4.0, 45.0, 6.0, 4.0)
    first = following.design_pitch_gains(host_lin, dt)  # a miss: designed, written
    assert _count(cache / "pitch_gains") == 1
    second = following.design_pitch_gains(host_lin, dt)  # a hit: read back
    assert first == designed and second == designed  # every float, the method's text
    assert second.gain_margin_db == designed.gain_margin_db


def test_a_hit_does_not_design_and_a_changed_input_does(cache):
    calls = []

    def design():
        calls.append(1)
        return {"k": 0.1 + 0.2}

    def get(inputs):
        return design_cache.cached_design("probe", inputs, ("core",), design,
                                          lambda d: d, lambda d: d)

    a = np.array([[1.0, 2.0], [3.0, 4.0]])
    assert get((a, 0.5)) == {"k": 0.1 + 0.2} and len(calls) == 1
    assert get((a.copy(), 0.5))["k"] == 0.1 + 0.2 and len(calls) == 1  # the same bits: hit
    b = a.copy()
    b[1, 1] = np.nextafter(4.0, 5.0)  # one ulp of one element
    get((b, 0.5))
    get((a, np.nextafter(0.5, 1.0)))
    get((a.T.copy(), 0.5))  # the same numbers in another place
    assert len(calls) == 4


def test_the_key_holds_the_code_and_the_libraries(cache, tmp_path, monkeypatch):
    inputs = (np.eye(2), "x")
    before = design_cache.design_digest("probe", inputs, ("core",))
    assert design_cache.design_digest("probe", inputs, ("vss",)) != before
    assert design_cache.design_digest("other", inputs, ("core",)) != before
    monkeypatch.setattr(design_cache, "_version", lambda dist: "0.0-" + dist)
    assert design_cache.design_digest("probe", inputs, ("core",)) != before
    monkeypatch.undo()
    fake = tmp_path / "vsim_copy"
    (fake / "core").mkdir(parents=True)
    for f in (design_cache._VSIM / "core").glob("*.py"):
        (fake / "core" / f.name).write_bytes(f.read_bytes())
    monkeypatch.setattr(design_cache, "_VSIM", fake)
    assert design_cache.design_digest("probe", inputs, ("core",)) == before
    with open(fake / "core" / "stepper.py", "a") as fh:
        fh.write("\n# an edit\n")
    assert design_cache.design_digest("probe", inputs, ("core",)) != before


def test_a_torn_cache_file_is_designed_again(cache, host_lin):
    good = following.design_pitch_gains(host_lin, 1.0 / 120.0)
    (path,) = (cache / "pitch_gains").glob("*.json")
    path.write_text(path.read_text()[:20])
    assert following.design_pitch_gains(host_lin, 1.0 / 120.0) == good
    assert json.loads(path.read_text())["k_q"] == good.k_q  # written whole again


def test_cached_feedforward_is_the_designed_system_exactly(cache, host_lin):
    model = c5a_longitudinal_matrices("F")
    designed = following.design_feedforward(model.to_control(), host_lin.to_control())
    for _ in range(2):  # the miss, then the hit
        got = following.feedforward_matrices(model, host_lin)
        for m in "ABCD":
            assert np.array_equal(getattr(got, m), np.asarray(getattr(designed, m)))
        assert got.input_labels == designed.input_labels
        assert got.output_labels == designed.output_labels
    assert _count(cache / "feedforward") == 1


def test_cached_pilot_gains_are_adapt_gains_exactly(cache):
    from vsim.core.modes import longitudinal_modes
    from vsim.targets.registry import lat_model_for_key
    from vsim.task.pilot import PilotParams, adapt_gains, emulated_ball_plant, emulated_plants
    from vsim.task.slot import pilot_gains

    model, lat = c5a_longitudinal_matrices("F"), lat_model_for_key("T")
    params = PilotParams(seed=3)
    th_p, phi_p, lag = emulated_plants(model.to_control(), lat.system, 0.05,
                                       lat.delta_a_max_rad)
    w_sp = next(m.omega_n_rad_s for m in longitudinal_modes(model) if m.name == "short_period")
    designed = adapt_gains(th_p, phi_p, 220.0, params, lag, 12.0, w_sp,
                           emulated_ball_plant(lat.system, lat.delta_r_max_rad))
    assert pilot_gains(model, lat, 0.05, 220.0, params, 12.0) == designed  # miss
    assert pilot_gains(model, lat, 0.05, 220.0, PilotParams(seed=9), 12.0) == designed  # hit
    assert _count(cache / "pilot_gains") == 1  # the remnant's seed is no input of the design
    pilot_gains(model, lat, 0.05, 221.0, params, 12.0)
    assert _count(cache / "pilot_gains") == 2


@pytest.mark.parametrize("text", ["0", "null", '"pitch"', "[]"])
def test_a_cache_file_of_another_layout_is_designed_again(cache, text):
    """A file that parses but is no record (a scalar, a list where the pilot's gains'
    dict belongs: hand-edited, another tool's) is a miss, not a crash of the run."""
    calls = []

    def design():
        calls.append(1)
        return {"pitch": {"gain": 0.5}, "k": 0.25}

    def from_json(doc):  # as vsim.task.slot.pilot_gains reads its record
        return {"pitch": dict(doc.pop("pitch")), **doc}

    def get():
        return design_cache.cached_design("probe", (1.0,), ("core",), design,
                                          lambda d: d, from_json)

    get()
    (path,) = (cache / "probe").glob("*.json")
    path.write_text(text)
    assert get() == {"pitch": {"gain": 0.5}, "k": 0.25} and len(calls) == 2
    assert json.loads(path.read_text())["k"] == 0.25  # written whole again


def test_a_cache_folder_that_cannot_be_written_still_gives_the_design(tmp_path, monkeypatch):
    """A read-only or impossible cache (here under a regular file: a root process ignores
    a folder's permissions) costs the design each run, no more: no error, no file."""
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    monkeypatch.setenv("VSIM_CACHE_DIR", str(blocker / "cache"))
    calls = []

    def design():
        calls.append(1)
        return [0.1 + 0.2]

    for _ in range(2):
        got = design_cache.cached_design("probe", (2.0,), ("core",), design,
                                         lambda d: d, lambda d: d)
        assert got == [0.1 + 0.2]
    assert len(calls) == 2 and blocker.read_text() == ""


def test_installing_slycot_is_a_miss(cache, monkeypatch):
    """python-control's frequency response (the pitch gains' margin sweep) runs on
    slycot's tb05ad when slycot imports, on numpy's solve when not: other bits, so a
    design made without it is not the one a run with it would make."""
    inputs = (np.eye(2), 0.5)
    before = design_cache.design_digest("probe", inputs, ("core",))
    real = design_cache._version
    monkeypatch.setattr(design_cache, "_version",
                        lambda dist: "0.6.0" if dist == "slycot" else real(dist))
    assert design_cache.design_digest("probe", inputs, ("core",)) != before
