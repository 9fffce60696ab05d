"""The host airplane: a JSBSim aircraft behind one small interface.

This module holds the :class:`Host` class and its I/O (construction, property
access, measurements, commands, stepping); its jobs are in the modules named for
them: :mod:`vsim.host.model` (loading, and the only table of JSBSim property names),
:mod:`vsim.host.probe` (surface probing), :mod:`vsim.host.trim`,
:mod:`vsim.host.engines` (engine balance), :mod:`vsim.host.atmosphere` (wind and
turbulence) and :mod:`vsim.host.linearize`.

Two kinds of aircraft load through :class:`Host`:

* *native* hosts (``models/aircraft/<name>/<name>.xml``, e.g. ``B26``) whose
  FCS implements the vsim servo interface: ``vsim/{elevator,aileron,rudder}-cmd-rad``
  in, ``fcs/{elevator,aileron,rudder}-pos-rad`` out, both in vsim signs, with
  electrohydraulic servo actuators in between (docs/host.md);
* *stock* JSBSim aircraft (``c310``, ``DHC6`` ...), driven through JSBSim's
  normalized ``fcs/*-cmd-norm`` commands. Their command-to-angle maps and surface
  signs are probed once at load (in JSBSim's trim mode, where actuators pass
  straight through); they have no vsim servo model. Piston engines are settled
  at the trim thrust after JSBSim's trim (:meth:`Host._balance_engines`).
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.flight import MEASUREMENTS, FlightCondition, Trim
from vsim.host import read_math
from vsim.host.atmosphere import Atmosphere
from vsim.host.engines import EngineBalance
from vsim.host.linearize import Linearization
from vsim.host.model import (
    _P,
    _PIN_KEYS,
    _STOCK_SURFACES,
    _SURFACES,
    FORCE_CONTROLS,
    _jsbsim,
    _jsbsim_faults,
    _pin_values,
    captured_stdout,
    find_aircraft,
)
from vsim.host.probe import SurfaceProbe, _invert
from vsim.host.protocol import ForceControls, ForceServo, LateralServos
from vsim.host.servos import jsbsim_lateral_servos
from vsim.host.trim import Trimming


def _thrust_sum(getters: list[Callable[[], float]]) -> Callable[[], float]:
    """The engines' thrust summed ``0.0 + t_0 + t_1 ...``, lbf (one or two written out:
    a loop costs a read as much as a getter)."""
    if len(getters) == 1:
        (t0,) = getters
        return lambda: 0.0 + t0()
    if len(getters) == 2:
        t0, t1 = getters
        return lambda: 0.0 + t0() + t1()
    every = tuple(getters)

    def thrust() -> float:
        total = 0.0
        for get in every:
            total += get()
        return total

    return thrust


def _throttle_writer(setters: tuple[Callable[[float], None], ...]
                     ) -> Callable[[float], None]:
    """The throttle written to every engine, clipped to 0..1: :meth:`Host.command`'s and
    :meth:`Host.servo_io`'s one writer."""

    clipped = read_math.clipped_throttle

    def set_throttle(throttle: float) -> None:
        th = clipped(throttle)
        for set_one in setters:
            set_one(th)

    return set_throttle


def _signed(get: Callable[[], float], sign: float) -> Callable[[], float]:
    """A stock host's surface getter in vsim signs."""
    return lambda: sign * get()


def _inverted(host: Host, i: int, put: Callable[[float], None]) -> Callable[[float], None]:
    """A stock host's surface ``i`` set in rad through its probed inverse (the inverse of
    the trim at the time of the call, as :meth:`Host.command_surfaces`)."""
    return lambda angle_rad: put(_invert(host._stock_inverse[i], angle_rad))


class _ReaderRef:
    """A reference :meth:`Host.read` subtracts or scales by (the trim's heading, load
    factor, position; a stock host's surface signs), kept in the instance; setting it
    binds a new reader, so the reader holds the references as locals instead of looking
    six attributes up every host step, and whoever sets one (the trim, the wind, the
    probe) needs to know nothing of it."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.key = "_ref" + name

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        return obj.__dict__[self.key]

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__[self.key] = value
        if "_read_now" in obj.__dict__:  # the nodes are bound: bind the reader anew
            obj._read_now = obj._bound_read = obj._reader()


class Host(SurfaceProbe, Trimming, EngineBalance, Atmosphere, Linearization):
    """A JSBSim airplane trimmed at a flight condition and stepped at a fixed rate.

    Parameters
    ----------
    aircraft : str
        JSBSim model name: ``B26`` (models/aircraft) or a stock model (``c310``, ...).
    dt_s : float
        Integration step, s (120 Hz by default).
    terrain_ft : float
        Terrain elevation above sea level under the whole flight, ft; ``h_agl_ft``
        is measured from it. Default 0 (sea level).

    Notes
    -----
    Call :meth:`trim` before anything else. ``read`` returns the host's reused
    array in :data:`vsim.core.flight.MEASUREMENTS` order (copy to keep it); ``command``
    sets absolute servo
    commands (rad, docs/conventions.md signs) and both throttles, held until
    the next call; ``step`` advances ``dt_s``.
    """

    _psi_ref = _ReaderRef()
    _nz_trim = _ReaderRef()
    _lat0 = _ReaderRef()
    _lon0 = _ReaderRef()
    _radius_ft = _ReaderRef()
    _cos_lat0 = _ReaderRef()
    _surface_signs = _ReaderRef()

    def __init__(self, aircraft: str = "B26", dt_s: float = 1.0 / 120.0, terrain_ft: float = 0.0):
        if not 1e-4 <= dt_s <= 0.1:
            raise VsimError(f"Host dt_s = {dt_s}: allowed 1e-4..0.1 s")
        jsbsim = _jsbsim()
        folder, native = find_aircraft(aircraft)
        self.aircraft = aircraft
        self.native = native
        self.dt_s = float(dt_s)
        self.terrain_ft = float(terrain_ft)
        with captured_stdout():
            fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
            fdm.set_debug_level(0)
            fdm.set_aircraft_path(str(folder))
            with _jsbsim_faults(aircraft, "load"):
                ok = fdm.load_model(aircraft)
        if not ok:
            raise VsimError(f"aircraft {aircraft!r}: JSBSim could not load {folder / aircraft}")
        fdm.set_dt(self.dt_s)
        fdm.disable_output()  # stock models may ask for CSV logs in JSBSim's install folder
        self._fdm = fdm
        self._pm = fdm.get_property_manager()
        self._n_engines = fdm.get_propulsion().get_num_engines()
        # JSBSim piston engines (FGPiston: the only kind with a manifold pressure); their
        # state survives an evaluation at dt 0, which Host._balance_engines relies on
        self._pistons = self._n_engines > 0 and all(
            self._has("map_inhg", i=i) for i in range(self._n_engines))
        self._trim: Trim | None = None
        self._t0_s = 0.0
        self._wind = (0.0, 0.0, 0.0)
        self._turbulence: tuple[int, float, int, int] | None = None
        self._nz_trim = 0.0
        self._lat0 = self._lon0 = 0.0
        self._radius_ft = 20925646.0
        self._cos_lat0 = 1.0
        self._psi_ref = 0.0
        #: Surface travel in vsim signs, rad: name -> (min, max) (the stops of the
        #: servo, or of a stock FCS's normalized command at -1..1, probed at load).
        self.surface_limits_rad: dict[str, tuple[float, float]] = {}
        #: Force controls (direct-lift flap, side-force generator) of a native host that
        #: has them (B26-DLC): name -> servo; empty otherwise (:meth:`command_forces`).
        self.force_servos: dict[str, ForceServo] = {}
        #: The drag petals (speed brake) of a native host that has them (B26-DLC), else
        #: None: outside ``force_servos``, trim and the linearization (it is closed there)
        self.speed_brake: ForceServo | None = None
        self._stock_sign: dict[str, float] = {}
        self._stock_map: dict[str, tuple[list[float], list[float]]] = {}
        self._stock_trim_summed: dict[str, bool] = {}
        self._stock_inverse: list[tuple] = []  # per surface, rebuilt at each trim
        self._throttle_trim: dict[FlightCondition, float] = {}  # engine-balanced throttles
        self.engine_model: dict[str, float] = {}  # filled by linearize()
        self._build_nodes()
        with _jsbsim_faults(aircraft, "initialise"):
            self._probe_surfaces()

    # --- property access -------------------------------------------------------------
    def _node(self, key: str, **fmt: object):
        path = _P[key].format(**fmt) if fmt else _P[key]
        node = self._pm.get_node(path, True)
        if node is None:
            raise VsimError(f"aircraft {self.aircraft!r}: JSBSim property {path} unavailable")
        return node

    def _get(self, key: str, **fmt: object) -> float:
        return self._node(key, **fmt).get_double_value()

    def _set(self, key: str, value: float, **fmt: object) -> None:
        self._node(key, **fmt).set_double_value(float(value))

    def _has(self, key: str, **fmt: object) -> bool:
        path = _P[key].format(**fmt) if fmt else _P[key]
        return self._pm.get_node(path, False) is not None

    def _build_nodes(self) -> None:
        """Cache every node read or written per step (the hot path does no lookups)."""
        n = self._node
        self._read_nodes = [
            n("theta_rad"), n("q_rad_s"), n("alpha_rad"), n("beta_rad"), n("p_rad_s"),
            n("r_rad_s"), n("phi_rad"), n("psi_rad"), n("vt_fps"), n("gamma_rad"),
            n("h_dot_fps"), n("h_ft"), n("h_agl_ft"), n("lat_rad"), n("lon_rad"),
            n("q_dot"), n("ny"), n("p_dot"), n("r_dot"), n("throttle_pos", i=0),
            # n_z from this step's body force, not accelerations/Nz: JSBSim's FGAuxiliary
            # forms Nz before the step's aerodynamics, so after a step it is the step
            # before's (the same to 4e-6 g a step later), 0.012 g rms and 0.063 g at worst
            # of the gust's one-step change in moderate turbulence (ils_standard F/T,
            # B26-DLC); the alpha, attitude and gust read with it are this step's
            n("fbz_total_lbf"), n("mass_slug"),
        ]
        self._thrust_nodes = [n("thrust", i=i) for i in range(self._n_engines)]
        self._throttle_nodes = [n("throttle_cmd", i=i) for i in range(self._n_engines)]
        if self.native:
            self._surface_nodes = [n(f"{s}_pos_rad") for s in _SURFACES]
            self._command_nodes = [n(f"{s}_cmd_rad") for s in _SURFACES]
        else:
            self._surface_nodes = [
                self._pm.get_node(_STOCK_SURFACES[s][1], True) for s in _SURFACES
            ]
            self._command_nodes = [
                self._pm.get_node(_STOCK_SURFACES[s][0], True) for s in _SURFACES
            ]
        present = [self.native and self._has(f"{f}_cmd_rad") for f in FORCE_CONTROLS]
        if any(present) and not all(present):
            raise VsimError(f"aircraft {self.aircraft!r}: has only some of the force controls "
                            f"vsim/{{{','.join(FORCE_CONTROLS)}}}-cmd-rad; give all or none")
        forces = FORCE_CONTROLS if all(present) else ()
        self._force_command_nodes = [n(f"{f}_cmd_rad") for f in forces]
        self._force_position_nodes = [n(f"{f}_pos_rad") for f in forces]
        self._speed_brake_nodes = ((n("speedbrake_cmd_rad"), n("speedbrake_pos_rad"))
                                   if forces and self._has("speedbrake_cmd_rad") else ())
        self._buf = np.zeros(len(MEASUREMENTS))
        # one C-level write of all values into the reused buffer (a numpy slice assignment
        # from a tuple costs three times as much)
        self._pack_into = struct.Struct(f"{len(MEASUREMENTS)}d").pack_into
        self._surface_signs = (1.0, 1.0, 1.0)  # stock hosts: set by the probe
        # bound methods: the per-step path makes no lookups
        self._read_getters = [nd.get_double_value for nd in self._read_nodes]
        self._thrust_getters = [nd.get_double_value for nd in self._thrust_nodes]
        self._surface_getters = [nd.get_double_value for nd in self._surface_nodes]
        self._command_setters = [nd.set_double_value for nd in self._command_nodes]
        # each also kept as bound here: native_frame_handles stands in for these, not
        # for a replacement set on the object
        self._set_throttle = self._bound_throttle = _throttle_writer(
            tuple(nd.set_double_value for nd in self._throttle_nodes))
        self._read_now = self._bound_read = self._reader()
        # _pin's ten initial-condition writes, in its order: the engine balance pins the
        # airframe at every one of its steps (about 9,000 a run), where a lookup by name
        # cost as much as JSBSim's own work
        self._pin_setters = tuple(n(k).set_double_value for k in _PIN_KEYS)

    def _surfaces(self) -> tuple[float, float, float]:
        """Actual surface positions in vsim signs, rad."""
        if self.native:
            return tuple(nd.get_double_value() for nd in self._surface_nodes)  # type: ignore[return-value]
        return tuple(
            self._stock_sign[s] * nd.get_double_value()
            for s, nd in zip(_SURFACES, self._surface_nodes, strict=True)
        )  # type: ignore[return-value]

    # --- running ---------------------------------------------------------------------
    def _require_trim(self) -> Trim:
        if self._trim is None:
            raise VsimError("Host: call trim(condition) before reset/read/step/linearize")
        return self._trim

    @property
    def trim_result(self) -> Trim:
        """The last successful :class:`Trim`."""
        return self._require_trim()

    @property
    def mass_slug(self) -> float:
        """Airplane mass, slug (fuel is frozen, so constant)."""
        return self._get("mass_slug")

    def lateral_servos(self) -> LateralServos:
        """Its aileron and rudder servos: the travel probed at load, a native host's
        actuator lags and rate limits from its aircraft file (a stock host's surfaces
        have none), and JSBSim's one step of input delay (:mod:`vsim.host.servos`)."""
        return jsbsim_lateral_servos(self.aircraft, self.native, self.surface_limits_rad)

    @property
    def inertia_ratio_pr(self) -> float:
        """``(I_zz - I_xx) / I_yy``: the rigid body's q-dot per p r, 1 (JSBSim's inertias)."""
        ixx, iyy, izz = (self._fdm.get_property_value(f"inertia/i{a}{a}-slugs_ft2")
                         for a in "xyz")
        return (izz - ixx) / iyy

    @property
    def gear_height_ft(self) -> float:
        """Height of the CG above the lowest wheel, the airplane level, gear extended, ft.

        From JSBSim's ground reactions as loaded: each wheel's (BOGEY contact's)
        ``z`` in the structural frame, ``gear/unit[i]/z-position``, against the
        whole airplane's CG, ``inertia/cg-z-in`` (empty weight, point masses and
        fuel; fuel is frozen, so it is the CG at every trim). JSBSim's properties,
        not the XML, so units, included files and the loading are JSBSim's own.
        Level, not at the trim attitude: on the glide path the nose is down (c310
        -3.1 deg), which would put the nose wheel lowest, and the flare's pitch-up
        is not known at trim; the main wheels' offset from the CG changes the
        height by ``dx sin(theta)`` (B26: 2.3 ft aft, 0.1 ft per 2.5 deg). Struts
        unloaded (contact points as given: touchdown is first contact). A model
        without wheels uses its structure contact points.

        Raises
        ------
        VsimError
            If the model has no contact points at all.
        """
        cg_z_in = self._get("cg_z_in")
        heights = []
        for key in ("wheel_z_in", "structure_z_in"):
            for i in range(int(self._get("contact_units"))):
                if self._has(key, i=i):
                    heights.append(cg_z_in - self._get(key, i=i))
            if heights:
                return max(heights) / 12.0
        raise VsimError(f"aircraft {self.aircraft!r}: no ground contact points, so no height "
                        "of the wheels below the CG; set [task] gear_height_ft")

    @property
    def t_s(self) -> float:
        """Time since the trim or the last reset, s."""
        return self._fdm.get_sim_time() - self._t0_s

    def reset(self) -> Trim:
        """Back to the trimmed state (re-trims at the same condition: deterministic, ~ms)."""
        return self.trim(self._require_trim().condition)

    def read(self) -> np.ndarray:
        """Measurements now, in :data:`vsim.core.flight.MEASUREMENTS` order.

        Returns
        -------
        numpy.ndarray
            The host's own buffer, overwritten by the next ``read``: copy it
            (``m.copy()``, ``m.tolist()``) to keep values across steps.
        """
        return self._read_now()

    def _reader(self) -> Callable[[], np.ndarray]:
        """:meth:`read`'s body, its getters and the trim's references bound once (it runs
        every host step).

        The references (heading, load factor, position, a stock host's surface signs)
        are bound as they are now: setting any of them (a trim, a wind, the probe)
        binds a new reader (:class:`_ReaderRef`), so a read never sees stale ones and
        never looks them up. A native host's surfaces are read as they are (its signs
        are vsim's); a stock host's through the probed signs. The thrust is summed as
        ``0.0 + t_0 + t_1 ...`` as it always was (one or two engines written out).
        """
        (g_theta, g_q, g_alpha, g_beta, g_p, g_r, g_phi, g_psi, g_vt, g_gamma, g_hdot,
         g_h, g_hagl, g_lat, g_lon, g_qdot, g_ny, g_pdot, g_rdot, g_throttle, g_fz,
         g_m) = self._read_getters
        thrust = _thrust_sum(self._thrust_getters)
        get_e, get_a, get_r = self._surface_getters
        if not self.native:
            get_e, get_a, get_r = (_signed(g, sign) for g, sign in zip(
                self._surface_getters, self._surface_signs, strict=True))
        buf = self._buf
        view = memoryview(buf)  # pack_into reaches a memoryview's memory faster than numpy's
        pack_into = self._pack_into
        heading, load_factor, north, east = (
            read_math.heading_rad, read_math.load_factor_change_g, read_math.north_ft,
            read_math.east_ft)
        psi_ref, r_ft, nz_trim = self._psi_ref, self._radius_ft, self._nz_trim
        lat0, lon0, cos_lat0 = self._lat0, self._lon0, self._cos_lat0

        def read() -> np.ndarray:
            pack_into(
                view, 0,
                g_theta(), g_q(), g_alpha(), g_beta(), g_p(), g_r(), g_phi(),
                heading(g_psi(), psi_ref), g_vt(), g_gamma(), g_hdot(),
                load_factor(g_fz(), g_m(), nz_trim), g_h(), g_hagl(),
                north(g_lat(), lat0, r_ft), east(g_lon(), lon0, r_ft, cos_lat0),
                thrust(), get_e(), get_a(), get_r(), g_qdot(), g_throttle(), g_ny(), g_pdot(),
                g_rdot(),
            )
            return buf

        return read

    def command(self, elevator_rad: float, aileron_rad: float, rudder_rad: float,
                throttle: float) -> None:
        """Set the absolute servo commands (rad, docs/conventions.md signs) and throttles (0..1).

        Stock hosts: each angle is clipped to :attr:`surface_limits_rad` and mapped
        through the inverse of the FCS's probed command-to-angle broken line, with the
        offsets JSBSim's trim left in the trim inputs kept where the trim put them.
        """
        self.command_surfaces(elevator_rad, aileron_rad, rudder_rad)
        self._set_throttle(throttle)

    def command_surfaces(self, elevator_rad: float, aileron_rad: float,
                         rudder_rad: float) -> None:
        """:meth:`command` without the throttles (the VSS inner loop's servo write)."""
        set_e, set_a, set_r = self._command_setters
        if self.native:
            set_e(elevator_rad)
            set_a(aileron_rad)
            set_r(rudder_rad)
        else:
            inv_e, inv_a, inv_r = self._stock_inverse
            set_e(_invert(inv_e, elevator_rad))
            set_a(_invert(inv_a, aileron_rad))
            set_r(_invert(inv_r, rudder_rad))

    @property
    def has_force_controls(self) -> bool:
        """Whether the host has direct-lift flaps and a side-force generator."""
        return bool(self._force_command_nodes)

    def command_forces(self, dlc_rad: float, sideforce_rad: float,
                       speedbrake_rad: float = 0.0) -> None:
        """Set the absolute force-control commands, rad (docs/host.md, "B26-DLC").

        Parameters
        ----------
        dlc_rad : float
            Direct-lift flap from its rigging, positive trailing edge down (more lift).
        sideforce_rad : float
            Side-force panels, positive gives side force to the right.
        speedbrake_rad : float
            Drag petals' opening, 0 (closed) to their travel; ignored on a host
            without them (:attr:`speed_brake` None).

        Raises
        ------
        VsimError
            On a host without force controls.
        """
        if not self._force_command_nodes:
            raise VsimError(f"aircraft {self.aircraft!r} has no force controls "
                            "(direct-lift flaps, side force): use B26-DLC")
        set_dlc, set_sf = (nd.set_double_value for nd in self._force_command_nodes)
        set_dlc(dlc_rad)
        set_sf(sideforce_rad)
        if self._speed_brake_nodes:
            self._speed_brake_nodes[0].set_double_value(speedbrake_rad)

    def speed_brake_position_rad(self) -> float:
        """The drag petals' opening now, rad (0 on a host without them)."""
        return self._speed_brake_nodes[1].get_double_value() if self._speed_brake_nodes else 0.0

    def speed_brake_drag_lbf(self) -> float:
        """The drag petals' drag per unit ``sin`` of their opening at the host's state
        now, lbf (``qbar S CD_sb``; 0 without petals): the throttle law's inverse."""
        if not self._speed_brake_nodes:
            return 0.0
        return self._get("qbar_psf") * self._get("wing_area_ft2") * self._get("speedbrake_cd")

    def force_positions(self) -> ForceControls:
        """The force controls' positions now, rad (zeros on a host without them)."""
        if not self._force_position_nodes:
            return ForceControls(0.0, 0.0)
        dlc, sf = (nd.get_double_value() for nd in self._force_position_nodes)
        return ForceControls(dlc_rad=dlc, sideforce_rad=sf)

    def inner_io(self) -> tuple[Callable[[], tuple[float, ...]],
                                Callable[[float, float, float], None], Callable[[], Any]]:
        """The VSS inner loop's own path to the host: what it reads, writes and steps.

        The runner's inner rate group (every host step) needs only the pitch
        and lateral feedback signals and the three servo commands; the rest of
        :meth:`read` and the throttles belong to the outer frame.

        Returns
        -------
        read : callable
            ``read() -> (theta_rad, q_rad_s, beta_rad, p_rad_s, r_rad_s, phi_rad)``, now
            (phi for the pitch law's Euler pitch rate).
        command_surfaces : callable
            :meth:`command_surfaces`, bound (a native host's: its three writes, the
            setters bound once; no sign, no map).
        step : callable
            :meth:`step` (JSBSim's own, bound).
        """
        g = self._read_getters  # in _read_nodes order: theta, q, alpha, beta, p, r, ...
        g_theta, g_q, g_beta, g_p, g_r, g_phi = g[0], g[1], g[3], g[4], g[5], g[6]

        def read() -> tuple[float, ...]:
            return g_theta(), g_q(), g_beta(), g_p(), g_r(), g_phi()

        if not self.native:  # the probed maps: command_surfaces inverts them
            return read, self.command_surfaces, self._fdm.run
        set_e, set_a, set_r = self._command_setters

        def command_surfaces(elevator_rad: float, aileron_rad: float, rudder_rad: float
                             ) -> None:  # a native host's command_surfaces, bound once
            set_e(elevator_rad)
            set_a(aileron_rad)
            set_r(rudder_rad)

        return read, command_surfaces, self._fdm.run

    def native_inner_handles(self) -> np.ndarray | None:
        """:meth:`inner_io`'s reads, servo writes and step as addresses the compiled loop
        calls JSBSim's C++ at (:func:`vsim.host.native.inner_handles`), or None: a stock
        host (its commands go through the probed maps), an :meth:`inner_io` that is not
        this class's own, replaced on a subclass or on the object (what it hands the
        loop is then what the loop calls), or no such way on this machine. The
        addresses keep nothing alive: only for the loop that flies this host.
        """
        if not self._own_native_inner_io():
            return None
        from vsim.host.native import inner_handles

        return inner_handles(self._fdm, self._inner_read_nodes(), self._command_nodes)

    def _own_native_inner_io(self) -> bool:
        """A native host whose :meth:`inner_io` is this class's own: the bound one the
        loop would call, replaced on the class or the instance, hands on what the loop
        must call."""
        return self.native and getattr(self.inner_io, "__func__", None) is _OWN_INNER_IO

    def _inner_read_nodes(self) -> list[Any]:
        """:meth:`inner_io`'s six read nodes: theta, q, beta, p, r, phi."""
        g = self._read_nodes  # theta, q, alpha, beta, p, r, phi, ...
        return [g[0], g[1], g[3], g[4], g[5], g[6]]

    def native_frame_handles(self) -> tuple[np.ndarray, np.ndarray] | None:
        """A whole frame's JSBSim calls as addresses for the compiled loop, and the read's
        references (:func:`vsim.host.native.frame_handles`, its ``R_*`` layout), or None.

        What :meth:`native_inner_handles` gives, and :meth:`read`'s, :meth:`gust`'s and
        :meth:`command`'s nodes: the frame's outer step, its measurements and its gust
        made from compiled code too. None where the inner handles are None, or where
        anything those three go through is not this class's own as bound
        (:func:`_own_frame_io`). The references are the reader's now: a trim, a wind or
        a probe after this call is not seen (none comes while the loop flies).
        """
        if not (self._own_native_inner_io() and _own_frame_io(self)):
            return None
        from vsim.host.native import frame_handles

        gust = tuple(get.__self__ for get in self._gust_getters())
        handles = frame_handles(self._fdm, self._inner_read_nodes(), self._command_nodes,
                                self._read_nodes, self._surface_nodes, gust,
                                self._thrust_nodes, self._throttle_nodes)
        if handles is None:
            return None
        refs = np.array([self._psi_ref, self._radius_ft, self._nz_trim, self._lat0,
                         self._lon0, self._cos_lat0])
        return handles, refs

    def servo_io(self) -> tuple[Callable[[float], None], Callable[[float], None],
                                Callable[[float], None], Callable[[float], None],
                                Callable[[], Any]]:
        """The every-step loop's writes and step: one call a value, nothing between.

        Returns
        -------
        (set_elevator, set_aileron, set_rudder, set_throttle, step)
            Each setter takes what :meth:`command` takes for it (absolute rad, vsim
            signs; the throttle 0..1, clipped, to every engine); a native host's servo
            setters are JSBSim's own, bound; a stock host's map through the probed
            inverse as :meth:`command_surfaces` does. ``step`` is :meth:`step`'s JSBSim
            call, bound.
        """
        set_throttle = self._set_throttle
        if self.native:
            set_e, set_a, set_r = self._command_setters
            return set_e, set_a, set_r, set_throttle, self._fdm.run
        setters = tuple(_inverted(self, i, put) for i, put in enumerate(self._command_setters))
        return (*setters, set_throttle, self._fdm.run)

    def step(self) -> None:
        """Advance one ``dt_s``."""
        self._fdm.run()

    # --- state ---------------------------------------------------------------------
    def _body_state(self) -> dict[str, float]:
        keys = ("u_fps", "v_fps", "w_fps", "phi_rad", "theta_rad", "psi_rad",
                "p_rad_s", "q_rad_s", "r_rad_s", "h_ft")
        return {k: self._get(k) for k in keys}

    def _pin(self, x: dict[str, float]) -> None:
        """Put the airplane at state x (vsim linear-state names) and evaluate the model."""
        self._pin_at(_pin_values(x))

    def _pin_at(self, values: tuple[float, ...]) -> None:
        """:meth:`_pin` at :func:`_pin_values`' values (a state pinned many times: once)."""
        for set_value, value in zip(self._pin_setters, values, strict=True):
            set_value(value)
        # twice: JSBSim's alpha-dot terms use the previous pass's accelerations
        self._fdm.run_ic()
        self._fdm.run_ic()

    # --- misc ------------------------------------------------------------------------
    def signal(self, key: str) -> float:
        """A named signal of the host's property table (diagnostics and tests only)."""
        if key not in _P or "{" in _P[key]:
            allowed = ", ".join(k for k in _P if "{" not in _P[k])
            raise VsimError(f"host signal {key!r}: allowed {allowed}")
        return self._get(key)


#: :meth:`Host.inner_io` as written: what :meth:`Host.native_inner_handles` stands in for.
_OWN_INNER_IO = Host.inner_io
#: What :meth:`Host.native_frame_handles` stands in for, as written: the methods
#: :meth:`Host.read`, :meth:`Host.gust` and :meth:`Host.command` are and call.
_OWN_FRAME_IO = {"read": Host.read, "_reader": Host._reader, "gust": Host.gust,
                 "_gust_getters": Host._gust_getters, "command": Host.command,
                 "command_surfaces": Host.command_surfaces}


def _own_frame_io(host: Host) -> bool:
    """Whether ``host`` reads, feels its gust and takes commands through this class's own
    code: each of :data:`_OWN_FRAME_IO` this class's function bound to ``host`` (not a
    subclass's, not one set on the object or bound to another host), and its reader
    and throttle writer the ones it bound itself."""
    for name, own in _OWN_FRAME_IO.items():
        bound = getattr(host, name)
        if (getattr(bound, "__func__", None) is not own
                or getattr(bound, "__self__", None) is not host):
            return False
    d = host.__dict__
    return (d.get("_read_now") is d.get("_bound_read") is not None
            and d.get("_set_throttle") is d.get("_bound_throttle") is not None
            and d.get("_gust_side") is d.get("_bound_gust_side"))
