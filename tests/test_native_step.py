"""The compiled inner steps' own way into JSBSim (vsim.host.native).

The loop's inner host steps call JSBSim's C++ from machine code instead of through the
``jsbsim`` module's Python methods. They must be the same calls on the same objects: a
run gives the same bits either way, its every host step included, and where the way
cannot be found (another object, a disabled switch) the loop flies through Python.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT
from test_loop import _same

from vsim.host import native
from vsim.sim import runner
from vsim.sim.scenario import load_scenario

ILS = ROOT / "scenarios" / "ils_standard.toml"


def _flown(monkeypatch: pytest.MonkeyPatch, native_step: str, **overrides: object):
    monkeypatch.setenv("VSIM_NATIVE_STEP", native_step)
    sc = load_scenario(ILS, duration_s=20.0, **overrides)
    st = runner.prepare(sc)
    return st, runner.run(sc, setup=st)


def test_the_b26_host_gives_the_compiled_loop_its_way_into_jsbsim(monkeypatch) -> None:
    """The executive and the nine nodes found, each the object the wrapper holds: a value
    written through the compiled code's node is what the module's own getter reads."""
    monkeypatch.delenv("VSIM_NATIVE_STEP", raising=False)
    st = runner.prepare(load_scenario(ILS, duration_s=5.0))
    handles = st.host.native_inner_handles()
    assert handles is not None and handles.shape == (native.H_SIZE,)
    assert len(set(handles[native.H_FDM:].tolist())) == native.H_SIZE - native.H_FDM
    node = st.host._command_nodes[1]  # the aileron command
    put = _setter(handles)
    put(int(handles[native.H_WRITE + 1]), 0.0123)
    assert node.get_double_value() == 0.0123


def _setter(handles: np.ndarray):
    import ctypes

    fn = ctypes.CFUNCTYPE(ctypes.c_bool, ctypes.c_void_p, ctypes.c_double)
    return fn(int(handles[native.H_SET]))


def test_an_approach_flies_to_the_same_bits_through_python_or_compiled(monkeypatch) -> None:
    """20 s of the turbulent ILS, every signal the same bit for bit: the inner steps'
    reads, laws, servo writes and JSBSim steps are the same calls either way."""
    st_c, compiled = _flown(monkeypatch, "1")
    assert st_c.host.native_inner_handles() is not None  # this run took the compiled way
    st_p, python = _flown(monkeypatch, "0")
    assert st_p.host.native_inner_handles() is None
    assert compiled.complete and len(compiled) > 500
    _same(compiled, python)
    assert np.ptp(compiled["host/phi_deg"]) > 1.0  # a flown approach, not a held trim


def test_an_object_that_is_not_the_class_it_claims_gives_no_pointer() -> None:
    """The executive's address is accepted only where its virtual table is FGFDMExec's:
    a node, a plain object or a number gives None (the loop then flies through Python)."""
    import jsbsim

    lib = native._library()
    assert lib is not None
    vt_fdm, vt_node = lib[3], lib[4]
    ranges = native._readable_ranges()
    fdm = jsbsim.FGFDMExec(None)
    node = fdm.get_property_manager().get_node("simulation/sim-time-sec", True)
    assert native.wrapped_pointer(fdm, vt_fdm, ranges) is not None
    assert native.wrapped_pointer(node, vt_node, ranges) is not None
    assert native.wrapped_pointer(node, vt_fdm, ranges) is None
    assert native.wrapped_pointer(fdm, vt_node, ranges) is None
    assert native.wrapped_pointer(object(), vt_fdm, ranges) is None
    assert native.wrapped_pointer([1, 2, 3], vt_fdm, ranges) is None


def test_a_host_whose_inner_io_is_replaced_is_stepped_through_it(monkeypatch) -> None:
    """A class whose ``inner_io`` is not the host's own (a subclass's, a test's spy) gets
    no compiled steps: every host step goes through what its ``inner_io`` hands on."""
    from vsim.host import jsbsim_host

    own = jsbsim_host.Host.inner_io
    steps: list[int] = []

    def counting_inner_io(self):  # noqa: ANN001, ANN202
        read, command, step = own(self)

        def counted() -> None:
            steps.append(1)
            step()

        return read, command, counted

    monkeypatch.setattr(jsbsim_host.Host, "inner_io", counting_inner_io)
    monkeypatch.delenv("VSIM_NATIVE_STEP", raising=False)
    sc = load_scenario(ILS, duration_s=2.0)
    st = runner.prepare(sc)
    assert st.host.native_inner_handles() is None
    th = runner.run(sc, setup=st)
    # every host step of the frames flown (the last row's frame steps none): the frames'
    # first steps and their inner ones alike (compiled inner steps would leave 60 of 240)
    assert len(steps) == (len(th) - 1) * int(th.meta.frame_steps)
