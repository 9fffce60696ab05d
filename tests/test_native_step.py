"""The compiled inner steps' own way into JSBSim (vsim.host.native).

The loop's inner host steps call JSBSim's C++ from machine code instead of through the
``jsbsim`` module's Python methods. They must be the same calls on the same objects: a
run gives the same bits either way, its every host step included, and where the way
cannot be found (another object, a disabled switch) the loop flies through Python.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT
from test_loop import _same

from vsim.host import native
from vsim.sim import runner
from vsim.sim.scenario import load_scenario

ILS = ROOT / "scenarios" / "ils_standard.toml"


def _flown(monkeypatch: pytest.MonkeyPatch, native_step: str, calls: list[int],
           **overrides: object):
    """20 s of the ILS; ``calls`` gets one entry a frame the compiled inner steps flew."""
    from vsim.sim.kernels import loop

    compiled = loop.native_inner_steps

    def counted(*args: object) -> None:  # machine_code hands a plain function on as it is
        calls.append(1)
        compiled(*args)

    monkeypatch.setattr(loop, "native_inner_steps", counted)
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
    calls_c: list[int] = []
    calls_p: list[int] = []
    _, compiled = _flown(monkeypatch, "1", calls_c)
    _, python = _flown(monkeypatch, "0", calls_p)
    # the compiled way took every frame's inner steps (the last row's frame steps none);
    # the switched-off run never
    assert len(calls_c) == len(compiled) - 1 and not calls_p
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


def test_a_subclass_of_the_modules_executive_gets_no_handles() -> None:
    """A Python subclass of ``FGFDMExec`` holds the same C++ object, but its own ``run``
    would be skipped by the compiled steps: only the module's own classes get handles."""
    import jsbsim

    class Overriding(jsbsim.FGFDMExec):
        def run(self) -> bool:
            return super().run()

    plain, sub = jsbsim.FGFDMExec(None), Overriding(None)
    nodes = [plain.get_property_manager().get_node(f"vsim/test-{i}", True) for i in range(9)]
    assert native.inner_handles(plain, nodes[:6], nodes[6:]) is not None
    assert native.inner_handles(sub, nodes[:6], nodes[6:]) is None


def test_a_mapped_file_with_a_non_ascii_name_leaves_the_ranges_readable(tmp_path) -> None:
    """``/proc/self/maps`` names every mapped file in its own bytes: a path outside ASCII
    (a home folder ``jörg``) neither stops the reading nor drops the other mappings."""
    import mmap

    folder = tmp_path / "jörg"
    folder.mkdir()
    path = folder / "f.bin"
    path.write_bytes(b"\0" * 4096)
    with path.open("rb") as f, mmap.mmap(f.fileno(), 4096, access=mmap.ACCESS_READ):
        assert "jörg" in Path("/proc/self/maps").read_bytes().decode("utf-8", "replace")
        ranges = native._readable_ranges()
    assert ranges and any(lo <= id(native) < hi for lo, hi in ranges)


@pytest.mark.parametrize("on", ["class", "object"])
def test_a_host_whose_inner_io_is_replaced_is_stepped_through_it(monkeypatch, on) -> None:
    """A host whose ``inner_io`` is not the class's own (a subclass's, a test's spy on the
    class or on the one object) gets no compiled steps: every host step goes through
    what its ``inner_io`` hands on."""
    from vsim.host import jsbsim_host

    own = jsbsim_host.Host.inner_io
    steps: list[int] = []

    def counting_inner_io(self):  # noqa: ANN001, ANN202
        read, command, step = own(self)

        def counted() -> None:
            steps.append(1)
            step()

        return read, command, counted

    monkeypatch.delenv("VSIM_NATIVE_STEP", raising=False)
    sc = load_scenario(ILS, duration_s=2.0)
    st = runner.prepare(sc)
    if on == "class":
        monkeypatch.setattr(jsbsim_host.Host, "inner_io", counting_inner_io)
    else:
        st.host.inner_io = counting_inner_io.__get__(st.host)
    assert st.host.native_inner_handles() is None
    th = runner.run(sc, setup=st)
    # every host step of the frames flown (the last row's frame steps none): the frames'
    # first steps and their inner ones alike (compiled inner steps would leave 60 of 240)
    assert len(steps) == (len(th) - 1) * int(th.meta.frame_steps)


#: What a logical function of a native host may take as operands: JSBSim throws inside
#: ``Run`` (through the compiled steps: the process ends) when one is not 0 or 1.
_LOGIC = {"and", "or", "not"}
_ZERO_OR_ONE = _LOGIC | {"lt", "le", "gt", "ge", "eq", "ne"}


def _native_models() -> list:
    models = ROOT / "models" / "aircraft"
    return sorted(p for p in models.glob("*/*.xml")
                  if p.stem == p.parent.name and "vsim/elevator-cmd-rad" in p.read_text())


@pytest.mark.parametrize("model", _native_models(), ids=lambda p: p.stem)
def test_a_native_hosts_logic_gives_jsbsim_nothing_to_throw_in_its_step(model) -> None:
    """docs/host.md: a native host's logical functions take comparisons or logic only
    (always 0 or 1, a NaN state included), and it has no waypoint component, the places
    where JSBSim's ``Run`` throws on the flight state."""
    import xml.etree.ElementTree as ET

    files = [model, *model.parent.glob("Systems/*.xml"), *model.parent.glob("systems/*.xml")]
    logic = 0
    for path in files:
        for el in ET.parse(path).iter():
            children = [c.tag for c in el]
            if el.tag in _LOGIC:
                logic += 1
                assert set(children) <= _ZERO_OR_ONE, f"{path.name}: <{el.tag}> of {children}"
            if el.tag == "ifthen":
                assert children and children[0] in _ZERO_OR_ONE, f"{path.name}: <ifthen>"
            assert not el.tag.startswith("waypoint"), f"{path.name}: <{el.tag}>"
    assert logic > 0 or model.stem not in ("B26", "B26-DLC")  # the checker saw their or's
