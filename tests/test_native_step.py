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


def _counting(monkeypatch: pytest.MonkeyPatch, kernel: str, calls: list[int]) -> None:
    """``calls`` gets one entry a frame whose kernel the compiled frames ran
    (``native_frames``: each call's frames flown whole, and the flagged one it returns),
    or whose inner steps the compiled inner steps flew (``native_inner_steps``).

    Only what Python calls is wrapped: a kernel the compiled code calls is left as it is
    (numba would compile the wrapper into its caller).
    """
    from vsim.sim.kernels import loop

    compiled = getattr(loop, kernel)

    def counted(*args: object) -> object:  # machine_code hands a plain function on as is
        out = compiled(*args)
        if kernel == "native_frames":
            calls.extend([1] * (out[0] - args[0] + (1 if out[1] else 0)))
        else:
            calls.append(1)
        return out

    monkeypatch.setattr(loop, kernel, counted)


def _flown(monkeypatch: pytest.MonkeyPatch, native_step: str, calls: list[int],
           counted_kernel: str = "native_frames", **overrides: object):
    """20 s of the ILS, ``calls`` counting as :func:`_counting` does."""
    _counting(monkeypatch, counted_kernel, calls)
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


@pytest.mark.parametrize("way", ["frame", "inner"])
def test_an_approach_flies_to_the_same_bits_through_python_or_compiled(monkeypatch, way
                                                                        ) -> None:
    """20 s of the turbulent ILS, every signal the same bit for bit: a whole frame's
    JSBSim calls (the servo and throttle writes, the steps, the next frame's
    measurements and gust) or the inner steps' alone (a host without the frame's way)
    are the same calls, and the reads the same sums, either way."""
    from vsim.host.jsbsim_host import Host

    kernel = "native_frames"
    if way == "inner":  # the frame's way withheld: the inner steps alone are compiled
        monkeypatch.setattr(Host, "native_frame_handles", lambda self: None)
        kernel = "native_inner_steps"
    calls_c: list[int] = []
    calls_p: list[int] = []
    _, compiled = _flown(monkeypatch, "1", calls_c, kernel)
    _, python = _flown(monkeypatch, "0", calls_p, kernel)
    # the compiled frames ran every row's kernel, the compiled inner steps flew every
    # frame's (the last row's frame steps none); the switched-off run neither
    assert len(calls_c) == len(compiled) - (way == "inner") and not calls_p
    assert compiled.complete and len(compiled) > 500
    _same(compiled, python)
    assert np.ptp(compiled["host/phi_deg"]) > 1.0  # a flown approach, not a held trim
    assert np.ptp(compiled["gust/v_fps"]) > 1.0  # the gust read and logged every frame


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


def test_the_compiled_remainder_is_pythons_to_the_bit() -> None:
    """numba has no ``math.remainder``; the frame's heading and east position need it
    exact: random values across many turns, the ties (odd and even halves, which an
    IEEE remainder rounds to the even multiple), signed zeros and multiples of 2 pi."""
    import math

    two_pi = 2.0 * math.pi
    rng = np.random.default_rng(25)
    xs = [*rng.normal(0.0, 40.0, 2000), *rng.uniform(-1e-9, 1e-9, 200), 0.0, -0.0,
          *(n * two_pi for n in range(-6, 7)), *((n + 0.5) * two_pi for n in range(-6, 7))]
    for x in xs:
        for y in (two_pi, 1.0, 0.75):
            want, got = math.remainder(x, y), native.remainder(x, y)
            assert got == want and math.copysign(1.0, got) == math.copysign(1.0, want), (x, y)
    assert native.remainder(2.5, 1.0) == 0.5 and native.remainder(3.5, 1.0) == -0.5
    assert math.isnan(native.remainder(math.nan, two_pi))


def test_the_compiled_reads_are_the_hosts_reads_to_the_bit() -> None:
    """:func:`vsim.host.native.read_measured` and ``read_side_gust`` read a turbulent
    host in a bank and a turn, away from its trim's heading and place, as ``Host.read``
    and ``Host.gust`` do: every measurement and gust component the same bits."""
    sc = load_scenario(ILS, duration_s=5.0)
    st = runner.prepare(sc)
    host = st.host
    io = host.native_frame_handles()
    assert io is not None
    H, R = io
    tr = st.trim
    host.command(tr.elevator_rad, tr.aileron_rad + 0.05, tr.rudder_rad, tr.throttle)
    m, g = np.empty(len(host.read())), np.empty(3)
    for k in range(600):
        host.step()
        if k % 50:
            continue
        want = host.read().copy()
        native.read_measured(H, R, m)
        assert m.tobytes() == want.tobytes(), k
        native.read_side_gust(H, g)
        assert g.tobytes() == np.array(host.gust()).tobytes(), k
    assert abs(host.read()[6]) > 0.1 and abs(host.read()[15]) > 1.0  # banked, moved east
    assert abs(g[0]) > 0.0  # a gust felt, not calm air


@pytest.mark.parametrize("name", ["read", "gust", "command", "command_surfaces"])
@pytest.mark.parametrize("on", ["class", "object"])
def test_a_host_whose_frame_io_is_replaced_gets_no_compiled_frame(monkeypatch, name, on
                                                                   ) -> None:
    """A host whose ``read``, ``gust``, ``command`` or the ``command_surfaces`` that
    ``command`` calls is not its class's own (a spy on the class or on the object) gets
    no compiled frame: the loop calls what it was given."""
    from vsim.host import jsbsim_host

    monkeypatch.delenv("VSIM_NATIVE_STEP", raising=False)
    st = runner.prepare(load_scenario(ILS, duration_s=2.0))
    assert st.host.native_frame_handles() is not None
    own = getattr(jsbsim_host.Host, name)
    calls: list[int] = []

    def spy(self, *args):  # noqa: ANN001, ANN202
        calls.append(1)
        return own(self, *args)

    if on == "class":
        monkeypatch.setattr(jsbsim_host.Host, name, spy)
    else:
        setattr(st.host, name, spy.__get__(st.host))
    assert st.host.native_frame_handles() is None
    runner.run(load_scenario(ILS, duration_s=2.0), setup=st)
    assert len(calls) >= 60  # a call every frame of the 2 s (30 Hz): through Python


class _Watcher:
    """A live viewer's side of the loop's tap: every row sent, in order."""

    every_s = 0.25

    def __init__(self) -> None:
        self.t: list[np.ndarray] = []
        self.theta: list[np.ndarray] = []

    def rows(self, t_s: np.ndarray, signals: dict) -> None:
        self.t.append(t_s)
        self.theta.append(signals["host/theta_deg"])


def test_a_watched_approach_is_fed_every_row_through_the_compiled_frames(monkeypatch
                                                                        ) -> None:
    """A live viewer's tap every 0.25 s (7.5 frames: between the compiled frames'
    calls): the viewer gets every row once, in order, as it was logged, and the run's
    bits are those of the same watched run through Python."""
    calls: list[int] = []
    _counting(monkeypatch, "native_frames", calls)
    flown = {}
    for switch in ("1", "0"):
        monkeypatch.setenv("VSIM_NATIVE_STEP", switch)
        watch = _Watcher()
        flown[switch] = (runner.run(load_scenario(ILS, duration_s=20.0), watch=watch), watch)
    (th, watch), (th_py, _) = flown["1"], flown["0"]
    _same(th, th_py)
    # the compiled frames ran every row's kernel but the taps' (Python runs those)
    assert len(calls) == len(th) - len(watch.t)
    sent = np.concatenate(watch.t)
    assert len(watch.t) > 70 and np.array_equal(sent, th.t_s[:len(sent)])
    assert len(th) - len(sent) < 8  # all but the rows after the last tap
    assert np.array_equal(np.concatenate(watch.theta), th["host/theta_deg"][:len(sent)])


@pytest.mark.parametrize("name", ["_read_now", "_set_throttle", "_gust_side"])
def test_a_host_whose_bound_reader_or_writer_is_replaced_gets_no_compiled_frame(
        monkeypatch, name) -> None:
    """``read`` calls the reader the host bound, ``command`` its throttle writer and
    ``gust`` its side-gust reader: one replaced on the object is what the loop calls,
    every frame, and the compiled frame stands in for none of them."""
    monkeypatch.delenv("VSIM_NATIVE_STEP", raising=False)
    sc = load_scenario(ILS, duration_s=2.0)
    st = runner.prepare(sc)
    st.host.gust()  # the side-gust reader bound, as the first frame would
    own = getattr(st.host, name)
    calls: list[int] = []

    def spy(*args):  # noqa: ANN002, ANN202
        calls.append(1)
        return own(*args)

    setattr(st.host, name, spy)
    assert st.host.native_frame_handles() is None
    runner.run(sc, setup=st)
    assert len(calls) >= 60  # every frame of the 2 s (30 Hz): through Python


def test_a_subclass_with_its_own_reader_gets_no_compiled_frame(monkeypatch) -> None:
    """A subclass's ``_reader`` (what binds ``read``'s body) is not the class's own: no
    compiled frame, whose reads are the class's."""
    from vsim.host import jsbsim_host

    monkeypatch.delenv("VSIM_NATIVE_STEP", raising=False)
    st = runner.prepare(load_scenario(ILS, duration_s=2.0))
    assert st.host.native_frame_handles() is not None

    class Offset(jsbsim_host.Host):
        def _reader(self):  # noqa: ANN202
            return super()._reader()

    st.host.__class__ = Offset
    assert st.host.native_frame_handles() is None


def test_a_run_stopped_by_the_ground_ends_alike_across_the_compiled_batches(monkeypatch
                                                                            ) -> None:
    """The ground floor raised to 2,000 ft (the approach starts 2,488 ft above the
    ground and passes 2,000 ft about 34 s in): a flagged frame stops the run mid-batch
    (batches of 7 frames here, so a hundred batch ends come before it).
    The compiled and the Python run stop at the same frame with the same failure and
    events, every row the same bits."""
    from vsim.sim.kernels import loop

    pack = loop.pack

    def high_floor(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        arrays = pack(*args, **kwargs)
        arrays["P"][loop.R_FLOOR_FT] = 2000.0
        return arrays

    monkeypatch.setattr(loop, "pack", high_floor)
    monkeypatch.setattr(loop, "BATCH_FRAMES", 7)
    calls: list[int] = []
    _counting(monkeypatch, "native_frames", calls)
    flown = {}
    for switch in ("1", "0"):
        monkeypatch.setenv("VSIM_NATIVE_STEP", switch)
        flown[switch] = runner.run(load_scenario(ILS, duration_s=60.0))
    th, th_py = flown["1"], flown["0"]
    assert not th.complete and th.failure == th_py.failure
    assert "ground_contact" in [e.kind for e in th.events]
    assert [(e.t_s, e.kind) for e in th.events] == [(e.t_s, e.kind) for e in th_py.events]
    _same(th, th_py)
    assert 900 < len(th) < 1200  # stopped at 30-40 s
    # the compiled frames ran every row's kernel, and the stopping frame's (no row)
    assert len(calls) == len(th) + 1
