"""The host airplane: a JSBSim aircraft behind one small interface.

This is the only module that knows JSBSim property names; they are all in
:data:`_P` (the table of named signals) and in :data:`_STOCK_SURFACES`.
Everything else in vsim sees :data:`vsim.core.flight.MEASUREMENTS` arrays and
servo commands in docs/conventions.md signs and units.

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

import ctypes
import io
import math
import os
import struct
import sys
import tempfile
from bisect import bisect_right
from collections.abc import Callable, Iterator
from contextlib import contextmanager, redirect_stdout
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.errors import TrimError, VsimError
from vsim.core.flight import FLAP_SETTINGS, INDEX, MEASUREMENTS, FlightCondition, Trim
from vsim.core.paths import models_dir
from vsim.core.units import DEG2RAD, RAD2DEG

# --- the table of named signals: JSBSim property strings live here only -------------
_P: dict[str, str] = {
    # measurements
    "theta_rad": "attitude/theta-rad",
    "phi_rad": "attitude/phi-rad",
    "psi_rad": "attitude/psi-rad",
    "q_rad_s": "velocities/q-rad_sec",
    "p_rad_s": "velocities/p-rad_sec",
    "r_rad_s": "velocities/r-rad_sec",
    "alpha_rad": "aero/alpha-rad",
    "beta_rad": "aero/beta-rad",
    "vt_fps": "velocities/vt-fps",
    "gamma_rad": "flight-path/gamma-rad",
    "h_dot_fps": "velocities/h-dot-fps",
    "nz": "accelerations/Nz",
    "ny": "accelerations/Ny",
    "h_ft": "position/h-sl-ft",
    "h_agl_ft": "position/h-agl-ft",
    "lat_rad": "position/lat-geod-rad",
    "lon_rad": "position/long-gc-rad",
    "earth_radius_ft": "inertial/sea-level-radius_ft",
    "q_dot": "accelerations/qdot-rad_sec2",
    "p_dot": "accelerations/pdot-rad_sec2",
    "r_dot": "accelerations/rdot-rad_sec2",
    "u_dot": "accelerations/udot-ft_sec2",
    "v_dot": "accelerations/vdot-ft_sec2",
    "w_dot": "accelerations/wdot-ft_sec2",
    "u_fps": "velocities/u-fps",
    "v_fps": "velocities/v-fps",
    "w_fps": "velocities/w-fps",
    "gravity": "accelerations/gravity-ft_sec2",
    "qbar_psf": "aero/qbar-psf",
    "rho": "atmosphere/rho-slugs_ft3",
    "cl_squared": "aero/cl-squared",
    "mass_slug": "inertia/mass-slugs",
    "weight_lbf": "inertia/weight-lbs",
    "wing_area_ft2": "metrics/Sw-sqft",
    "cg_z_in": "inertia/cg-z-in",
    "contact_units": "gear/num-units",
    "wheel_z_in": "gear/unit[{i}]/z-position",  # BOGEY contacts (wheels), structural frame
    "structure_z_in": "contact/unit[{i}]/z-position",  # STRUCTURE contacts (skids, tips)
    "thrust": "propulsion/engine[{i}]/thrust-lbs",
    "rpm": "propulsion/engine[{i}]/engine-rpm",
    "map_inhg": "propulsion/engine[{i}]/map-inhg",
    "throttle_cmd": "fcs/throttle-cmd-norm[{i}]",
    "throttle_pos": "fcs/throttle-pos-norm[{i}]",
    "mixture_cmd": "fcs/mixture-cmd-norm[{i}]",
    "advance_cmd": "fcs/advance-cmd-norm[{i}]",
    "flap_cmd": "fcs/flap-cmd-norm",
    "flap_deg": "fcs/flap-pos-deg",
    "gear_cmd": "gear/gear-cmd-norm",
    "fuel_freeze": "propulsion/fuel_freeze",
    "set_running": "propulsion/set-running",
    # JSBSim's own pilot/trim commands (FlightGear sense)
    "elevator_norm": "fcs/elevator-cmd-norm",
    "pitch_trim_norm": "fcs/pitch-trim-cmd-norm",
    "aileron_norm": "fcs/aileron-cmd-norm",
    "roll_trim_norm": "fcs/roll-trim-cmd-norm",
    "rudder_norm": "fcs/rudder-cmd-norm",
    "yaw_trim_norm": "fcs/yaw-trim-cmd-norm",
    # native (vsim servo interface) hosts
    "elevator_cmd_rad": "vsim/elevator-cmd-rad",
    "aileron_cmd_rad": "vsim/aileron-cmd-rad",
    "rudder_cmd_rad": "vsim/rudder-cmd-rad",
    "elevator_pilot_rad": "fcs/elevator-pilot-rad",
    "aileron_pilot_rad": "fcs/aileron-pilot-rad",
    "rudder_pilot_rad": "fcs/rudder-pilot-rad",
    "servo_bandwidth": "vsim/servo-bandwidth-rad_s",
    "flap_setting": "vsim/flap-{name}-norm",
    "elevator_pos_rad": "fcs/elevator-pos-rad",
    "aileron_pos_rad": "fcs/aileron-pos-rad",
    "rudder_pos_rad": "fcs/rudder-pos-rad",
    # atmosphere
    "wind_n": "atmosphere/wind-north-fps",
    "wind_e": "atmosphere/wind-east-fps",
    "wind_d": "atmosphere/wind-down-fps",
    "wind_psi": "atmosphere/psiw-rad",
    "ic_wind_mag": "ic/vw-mag-fps",
    "ic_wind_dir": "ic/vw-dir-deg",
    "turb_type": "atmosphere/turb-type",
    "turb_severity": "atmosphere/turbulence/milspec/severity",
    "turb_w20": "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
    "turb_seed": "atmosphere/randomseed",
    "terrain_ft": "position/terrain-elevation-asl-ft",
    # initial conditions
    "ic_h": "ic/h-sl-ft",
    "ic_vt": "ic/vt-fps",
    "ic_gamma": "ic/gamma-deg",
    "ic_psi": "ic/psi-true-deg",
    "ic_psi_rad": "ic/psi-true-rad",
    "ic_lat": "ic/lat-geod-deg",
    "ic_lon": "ic/long-gc-deg",
    "ic_terrain": "ic/terrain-elevation-ft",
    "ic_beta": "ic/beta-deg",
    "ic_phi": "ic/phi-deg",
    "ic_phi_rad": "ic/phi-rad",
    "ic_theta_rad": "ic/theta-rad",
    "ic_u": "ic/u-fps",
    "ic_v": "ic/v-fps",
    "ic_w": "ic/w-fps",
    "ic_p": "ic/p-rad_sec",
    "ic_q": "ic/q-rad_sec",
    "ic_r": "ic/r-rad_sec",
}

# Stock aircraft: the surface-position property per channel (vsim sign found by probing).
_STOCK_SURFACES: dict[str, tuple[str, str]] = {
    "elevator": ("fcs/elevator-cmd-norm", "fcs/elevator-pos-rad"),
    "aileron": ("fcs/aileron-cmd-norm", "fcs/left-aileron-pos-rad"),
    "rudder": ("fcs/rudder-cmd-norm", "fcs/rudder-pos-rad"),
}
# Stock flap settings when the aircraft does not publish vsim/flap-<name>-norm.
_STOCK_FLAPS = {"up": 0.0, "takeoff": 0.333, "approach": 0.333, "landing": 1.0}

# Where CAL flew: Buffalo, NY (the trim position; only the flat-earth origin matters).
_LAT0_DEG = 42.94
_LON0_DEG = -78.73

# What JSBSim's trim reports as untrimmable -> the control that ran out.
_TRIM_AXIS_CONTROL = {
    "udot": "throttle",
    "wdot": "angle of attack (lift)",
    "qdot": "elevator",
    "pdot": "aileron",
    "rdot": "rudder",
    "vdot": "bank angle / sideslip",
}

#: Turbulence severity names -> JSBSim's MIL-F-8785C probability-of-exceedance index
#: (FGWinds.h: 3 = light, 1e-2; 4 = moderate, 1e-3; 6 = severe, 1e-5).
TURBULENCE_SEVERITY: dict[str, int] = {"off": 0, "light": 3, "moderate": 4, "severe": 6}

_TWO_PI = 2.0 * math.pi
_SETTLE_S = 4.0  # engine settling time per throttle tried by Host._balance_engines, s

# JSBSim's full-trim axes in its own order, with the residual it reads and its tolerance.
_TRIM_RESIDUALS = {
    "wdot": ("w_dot", 1e-3), "udot": ("u_dot", 1e-3), "qdot": ("q_dot", 1e-4),
    "vdot": ("v_dot", 1e-3), "pdot": ("p_dot", 1e-4), "rdot": ("r_dot", 1e-4),
}

_LINEAR_STATES = (
    "vt_fps", "alpha_rad", "theta_rad", "q_rad_s", "h_ft",
    "beta_rad", "phi_rad", "p_rad_s", "r_rad_s", "psi_rad",
)
_FD_STEP = {
    "vt_fps": 0.5, "alpha_rad": 1e-3, "theta_rad": 1e-3, "q_rad_s": 1e-3, "h_ft": 10.0,
    "beta_rad": 1e-3, "phi_rad": 1e-3, "p_rad_s": 1e-3, "r_rad_s": 1e-3, "psi_rad": 1e-3,
}
_SURFACES = ("elevator", "aileron", "rudder")
LINEAR_INPUTS = ("elevator_cmd_rad", "aileron_cmd_rad", "rudder_cmd_rad", "throttle")
LINEAR_OUTPUTS = (
    "theta_rad", "q_rad_s", "alpha_rad", "beta_rad", "p_rad_s", "r_rad_s", "phi_rad",
    "psi_rad", "vt_fps", "gamma_rad", "h_dot_fps", "n_z_g", "h_ft", "thrust_lbf",
    "elevator_rad", "aileron_rad", "rudder_rad", "q_dot_rad_s2",
)


def _jsbsim():
    import jsbsim  # heavy: imported on first Host

    jsbsim.FGJSBBase().debug_lvl = 0  # no banner or load chatter on stdout (a global)
    return jsbsim


def _flush_c_stdout() -> None:
    """Flush C stdio (JSBSim's std::cout writes through it, buffered when not a tty)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library handle on this platform
        pass


@contextmanager
def captured_stdout() -> Iterator[list[str]]:
    """Collect what JSBSim prints (banner, model warnings, trim diagnostics).

    Wrap every load of a :class:`Host` in it (:func:`vsim.sim.runner.make_host`): a stock
    model's own output (``ball`` asks for a CSV file it cannot open, once per
    initialisation of the surface probe) would otherwise reach the user's terminal.
    Both of JSBSim's ways out are caught: its C++ code writes on fd 1, and from
    JSBSim 1.3 its default logger prints through Python's ``sys.stdout``, which need
    not be fd 1 (a test's capture, a redirected stream).

    Yields
    ------
    list of str
        Filled with the captured lines when the block ends.
    """
    lines: list[str] = []
    python_out = io.StringIO()
    try:
        fd = os.dup(1)
    except OSError:  # no fd 1 (embedded interpreter): the Python stream alone
        fd = -1
    if fd < 0:
        try:
            with redirect_stdout(python_out):
                yield lines
        finally:
            lines.extend(python_out.getvalue().splitlines())
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        sys.stdout.flush()
        _flush_c_stdout()
        os.dup2(tmp.fileno(), 1)
        try:
            with redirect_stdout(python_out):
                yield lines
        finally:
            _flush_c_stdout()
            os.dup2(fd, 1)
            os.close(fd)
            tmp.seek(0)
            lines.extend(tmp.read().decode(errors="replace").splitlines())
            lines.extend(python_out.getvalue().splitlines())


def _jsbsim_said(exc: BaseException, limit: int = 160) -> str:
    """JSBSim's message, as one short line (its exceptions carry newlines and long paths)."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


@contextmanager
def _jsbsim_faults(aircraft: str, stage: str) -> Iterator[None]:
    """Turn JSBSim's exceptions while loading or initialising a model into one VsimError.

    Several stock models (fokker50, f104, ...) refer to FlightGear properties that
    JSBSim alone never creates; JSBSim raises ``jsbsim.BaseError`` subclasses
    (``LogExceptionError`` from ``run_ic``) for them. Those are the model's fault,
    not vsim's, so the user gets the aircraft and what JSBSim said.
    """
    try:
        yield
    except _jsbsim().BaseError as exc:
        raise VsimError(
            f"aircraft {aircraft!r}: JSBSim cannot {stage} it: {_jsbsim_said(exc)}"
        ) from None


def _ned_to_body(phi: float, theta: float, psi: float) -> np.ndarray:
    """Direction-cosine matrix from local north-east-down to body axes (3-2-1 Euler angles)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array([
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
    ])


def find_aircraft(name: str) -> tuple[Path, bool]:
    """Return (aircraft folder holding ``<name>/<name>.xml``, native) for a model name.

    Looks in ``models/aircraft`` first (native vsim hosts), then JSBSim's bundled
    aircraft. Unknown names raise a one-line :class:`VsimError` listing both places.
    """
    if not name or "/" in name or "\\" in name or name.startswith("."):
        raise VsimError(f"aircraft name {name!r}: give a JSBSim model name such as B26 or c310")
    ours = models_dir() / "aircraft"
    stock = Path(_jsbsim().get_default_root_dir()) / "aircraft"
    for folder, native in ((ours, True), (stock, False)):
        if (folder / name / f"{name}.xml").is_file():
            return folder, native
    raise VsimError(
        f"unknown aircraft {name!r}: no {name}/{name}.xml in {ours} or in {stock}"
    )


class Host:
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
            n("h_dot_fps"), n("nz"), n("h_ft"), n("h_agl_ft"), n("lat_rad"), n("lon_rad"),
            n("q_dot"), n("ny"), n("p_dot"), n("r_dot"), n("throttle_pos", i=0),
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
        self._throttle_setters = [nd.set_double_value for nd in self._throttle_nodes]

    def _probe_surfaces(self) -> None:
        """Surface travel of each channel, and for stock FCSs the command-to-angle map.

        In JSBSim's trim mode (actuators pass straight through) at a benign flight state:

        * native hosts: the vsim command is driven to +/-1 rad; the clipped surface
          angles are :attr:`surface_limits_rad`;
        * stock hosts: the normalized command is swept over -1..1 (the pilot and trim
          inputs of a stock FCS are summed and clipped to +/-1 before the surface
          scaling, which is piecewise linear with a break at 0 when the surface's
          travel is asymmetric, e.g. the DHC6 elevator -0.454..0.244 rad). The map is
          kept as a broken line (``_stock_map``) and inverted exactly in
          :meth:`command`. Whether the trim input adds in normalized units is checked
          (``_stock_trim_summed``). The angular acceleration a deflection causes gives
          the sign that makes docs/conventions.md hold: +elevator pitches nose down,
          +aileron rolls left, +rudder yaws left.
        """
        fdm = self._fdm
        self._set("ic_h", 3000.0)
        self._set("ic_vt", 150.0)
        fdm.set_trim_status(True)
        try:
            with captured_stdout():
                fdm.run_ic()
            if self.native:
                for s, cmd, pos in zip(_SURFACES, self._command_nodes, self._surface_nodes,
                                       strict=True):
                    ends = []
                    for u in (-1.0, 1.0):
                        cmd.set_double_value(u)
                        fdm.run_ic()
                        ends.append(pos.get_double_value())
                    cmd.set_double_value(0.0)
                    self.surface_limits_rad[s] = (min(ends), max(ends))
                fdm.run_ic()
                return
            accel = {"elevator": "q_dot", "aileron": "p_dot", "rudder": "r_dot"}
            for i, s in enumerate(_SURFACES):
                cmd, pos = self._command_nodes[i], self._surface_nodes[i]
                grid = [k / 20.0 for k in range(-20, 21)]
                angles, moments = [], {}
                for u in grid:
                    cmd.set_double_value(u)
                    fdm.run_ic()
                    angles.append(pos.get_double_value())
                    if u in (-0.5, 0.5):
                        moments[u] = self._get(accel[s])
                summed = self._trim_sums_with_command(s, grid, angles)
                cmd.set_double_value(0.0)
                fdm.run_ic()
                steps = np.diff(angles)
                rising, falling = bool(np.all(steps > 0.0)), bool(np.all(steps < 0.0))
                if not (rising or falling) or moments[0.5] == moments[-0.5]:
                    raise VsimError(
                        f"aircraft {self.aircraft!r}: {_STOCK_SURFACES[s][1]} does not follow "
                        f"{_STOCK_SURFACES[s][0]} monotonically; it cannot be driven as a vsim host"
                    )
                # d(angular acceleration)/d(JSBSim surface angle): its sign fixes vsim's sign
                slope = (moments[0.5] - moments[-0.5]) / (angles[30] - angles[10])
                sign = -math.copysign(1.0, slope)
                xs, ys = _broken_line(grid, [sign * a for a in angles])
                if ys[0] > ys[-1]:  # ascending vsim angle for the inverse lookup
                    xs, ys = xs[::-1], ys[::-1]
                self._stock_sign[s] = sign
                self._stock_map[s] = (xs, ys)
                self._stock_trim_summed[s] = summed
                self.surface_limits_rad[s] = (ys[0], ys[-1])
            self._surface_signs = tuple(self._stock_sign[s] for s in _SURFACES)
        finally:
            fdm.set_trim_status(False)

    def _trim_sums_with_command(self, surface: str, grid: list[float],
                                angles: list[float]) -> bool:
        """True if the channel's trim input adds to its command before the surface scaling."""
        trim_key = {"elevator": "pitch_trim_norm", "aileron": "roll_trim_norm",
                    "rudder": "yaw_trim_norm"}[surface]
        if not self._has(trim_key):
            return False
        cmd = self._command_nodes[_SURFACES.index(surface)]
        pos = self._surface_nodes[_SURFACES.index(surface)]
        ok = True
        for u, trim in ((0.2, 0.3), (-0.4, 0.3), (0.1, -0.3), (-0.5, -0.3)):
            cmd.set_double_value(u)
            self._set(trim_key, trim)
            self._fdm.run_ic()
            want = float(np.interp(u + trim, grid, angles))
            ok = ok and abs(pos.get_double_value() - want) < 1e-6 + 1e-4 * abs(want)
        self._set(trim_key, 0.0)
        return ok

    # --- trim ------------------------------------------------------------------------
    def _flap_norm(self, flaps: str | float) -> float:
        if not isinstance(flaps, str):
            return float(flaps)
        if flaps not in FLAP_SETTINGS:
            raise VsimError(f"flaps {flaps!r}: allowed {', '.join(FLAP_SETTINGS)} or 0..1")
        if self._has("flap_setting", name=flaps):
            return self._get("flap_setting", name=flaps)
        return _STOCK_FLAPS[flaps]

    def trim(self, cond: FlightCondition | None = None) -> Trim:
        """Trim the host at ``cond`` (wings level, zero sideslip) and make it the reset state.

        Raises
        ------
        TrimError
            Naming the condition and the control that ran out.
        """
        cond = FlightCondition() if cond is None else cond
        fdm = self._fdm
        turbulence = self._turbulence
        # Turbulence off before the reset (JSBSim's turbulence filters give NaN at dt 0) and
        # its settings cleared, so that every run re-applies them from the same state.
        self._set("turb_type", 0)
        self._set("turb_severity", 0)
        self._set("turb_w20", 0.0)
        # Re-initialize every model (turbulence filters, actuators, engines) so that every
        # trim, the first one and each reset, starts from the same model state.
        self._set("ic_vt", cond.vt_fps)
        self._set("ic_h", cond.h_ft)
        with captured_stdout(), _jsbsim_faults(self.aircraft, "initialise"):
            fdm.reset_to_initial_conditions(0)
        self._apply_wind(calm=True)  # trim in still air; a steady wind is added after
        self._set("ic_h", cond.h_ft)
        self._set("ic_vt", cond.vt_fps)
        self._set("ic_gamma", cond.gamma_deg)
        # sideslip before heading: the initial condition still holds the body velocity of
        # the last run's windy start, and zeroing beta turns the body to that velocity
        self._set("ic_beta", 0.0)
        self._set("ic_psi", cond.psi_deg)
        self._set("ic_phi", 0.0)
        self._set("ic_lat", _LAT0_DEG)
        self._set("ic_lon", _LON0_DEG)
        self._set("ic_terrain", self.terrain_ft)
        self._set("ic_p", 0.0)
        self._set("ic_q", 0.0)
        self._set("ic_r", 0.0)
        self._set("flap_cmd", self._flap_norm(cond.flaps))
        self._set("gear_cmd", 1.0 if cond.gear_down else 0.0)
        self._set("fuel_freeze", 1.0)
        for key in ("elevator_norm", "pitch_trim_norm", "aileron_norm", "roll_trim_norm",
                    "rudder_norm", "yaw_trim_norm"):
            self._set(key, 0.0)
        if self.native:
            for node in self._command_nodes:
                node.set_double_value(0.0)
        for i in range(self._n_engines):
            self._set("mixture_cmd", 1.0, i=i)
            if self.native:  # pitch lever 0 is the native host's approach rpm
                self._set("advance_cmd", 0.0, i=i)
            self._set("throttle_cmd", 0.5, i=i)
        with captured_stdout() as out:
            # In JSBSim's trim mode flaps and gear jump to their commands (they would
            # otherwise be moving through the trim iterations).
            with _jsbsim_faults(self.aircraft, "initialise"):
                fdm.set_trim_status(True)
                fdm.run_ic()
                fdm.set_trim_status(False)
                self._set("set_running", -1)
                for _ in range(10):  # let the engines reach a running state before trimming
                    fdm.run()
            try:
                fdm.do_trim(1)  # JSBSim full trim: all six accelerations
                failed = False
            except _jsbsim().BaseError:  # TrimFailureError, or a model fault during trim
                failed = True
        if failed:
            raise TrimError(self._trim_failure(cond, out))
        if not self.native and self._pistons:
            self._balance_engines(cond)
        trim = self._after_trim(cond)
        if abs(trim.vt_fps - cond.vt_fps) > 0.5 or abs(trim.gamma_deg - cond.gamma_deg) > 0.1:
            raise TrimError(
                f"cannot trim {self.aircraft} at {cond.describe()}: JSBSim trim ended at "
                f"vt {trim.vt_fps:.1f} ft/s, gamma {trim.gamma_deg:.2f} deg"
            )
        self._trim = trim
        self._apply_wind()  # also clears the ~1e-13 ft/s that JSBSim's IC code leaves
        if any(self._wind):
            self._impose_wind()
        self._turbulence = turbulence
        self._apply_turbulence()
        return trim

    def _balance_engines(self, cond: FlightCondition) -> None:
        """Stock piston hosts: move the throttle until the engines *settle* at the trim thrust.

        JSBSim's trim finds each engine's steady state by time-marching it alone in
        0.5 s steps (FGPropulsion::GetSteadyState; a constant-speed governor moves its
        pitch by 0.5 deg per rpm of error per step there, and bangs between its stops).
        The result is not what the engine settles at when it runs at the host's step:
        c310 at throttle 0.625, 18.1 inHg and 104 hp an engine after the trim, 16.3 inHg
        and 75 hp settled, so the thrust fell from 726 to 340 lbf within a second of
        free flight. Here the
        airframe is held at the trimmed state while the engines run at the host's own
        step; the throttle is adjusted (secant) until the settled thrust is the trim
        thrust, and the engines stay in that settled state. Propeller levers stay
        where the stock model starts them (c310: governor at its 700 rpm minimum, so
        the blades sit on their coarse stop and the propeller acts as a fixed-pitch one).

        Not for turboprops: JSBSim's FGTurboProp restarts from idle N1 after every
        evaluation at dt 0 (its "trim finished" branch), so it cannot be held; the
        DHC6 loses about half its thrust for ~3 s after each trim (docs/host.md).
        """
        x0 = _linear_state(self._body_state())
        target = sum(nd.get_double_value() for nd in self._thrust_nodes)
        tol = max(1.0, 2e-3 * abs(target))
        tail = max(1, int(round(0.25 / self.dt_s)))

        def settled(throttle: float) -> float:
            return float(self._engine_settle(x0, throttle, seconds=_SETTLE_S)[-tail:].mean())

        th = self._throttle_trim.get(cond, self._get("throttle_cmd", i=0))
        thrust = settled(th)
        th_prev = thrust_prev = None
        for _ in range(12):
            if abs(thrust - target) <= tol:
                break
            if th_prev is None or thrust == thrust_prev:
                th_new = th + math.copysign(0.05, target - thrust)
            else:
                th_new = th + (target - thrust) * (th - th_prev) / (thrust - thrust_prev)
            th_new = min(1.0, max(0.0, th_new))
            if th_new == th:
                stop = "full" if th >= 1.0 else "idle"
                raise TrimError(
                    f"cannot trim {self.aircraft} at {cond.describe()}: the engines settle at "
                    f"{thrust:.0f} lbf with the throttle at {stop}, the trim needs {target:.0f} lbf"
                )
            th_prev, thrust_prev = th, thrust
            th = th_new
            thrust = settled(th)
        else:
            raise TrimError(
                f"cannot trim {self.aircraft} at {cond.describe()}: the engines do not settle "
                f"at the trim thrust {target:.0f} lbf (last {thrust:.0f} lbf, throttle {th:.3f})"
            )
        self._throttle_trim[cond] = th
        self._retrim_moments(x0)

    def _retrim_moments(self, x0: dict[str, float]) -> None:
        """Zero the angular accelerations again with the engines as they settled.

        The settled engines give the trim thrust at a different power, so a different
        propeller torque (c310: 104 -> 171 hp an engine, a rolling moment that banked it
        14 deg in a minute). With the airframe held at the trim state (JSBSim's model
        evaluated at dt 0: the engines' states do not move), Newton steps on the three
        normalized surface commands drive qdot, pdot, rdot to zero.
        """
        nodes = self._command_nodes
        keys = ("q_dot", "p_dot", "r_dot")

        def accelerations() -> np.ndarray:
            self._pin(x0)
            return np.array([self._get(k) for k in keys])

        self._fdm.set_trim_status(True)
        try:
            u = np.array([nd.get_double_value() for nd in nodes])
            f = accelerations()
            for _ in range(4):
                if np.max(np.abs(f)) < 1e-6:
                    break
                jac = np.zeros((3, 3))
                for j in range(3):
                    du = np.zeros(3)
                    du[j] = 1e-3
                    for node, value in zip(nodes, u + du, strict=True):
                        node.set_double_value(float(value))
                    jac[:, j] = (accelerations() - f) / 1e-3
                u = u - np.linalg.solve(jac, f)
                for node, value in zip(nodes, u, strict=True):
                    node.set_double_value(float(value))
                f = accelerations()
        finally:
            self._fdm.set_trim_status(False)
        self._pin(x0)  # the airframe at the trim; the engines keep their settled state

    def _trim_failure(self, cond: FlightCondition, jsbsim_output: list[str]) -> str:
        """One line: the condition, the axes JSBSim could not balance and what saturated."""
        said = [ax for ax in _TRIM_AXIS_CONTROL
                if any(f"{ax} doesn't" in line for line in jsbsim_output)]
        # JSBSim's own printout may be lost in a buffer; the residual accelerations are not.
        residual = {ax: abs(self._get(key)) / tol for ax, (key, tol) in _TRIM_RESIDUALS.items()}
        axes = said or [ax for ax in _TRIM_RESIDUALS if residual[ax] > 10.0]
        saturated = []
        throttle = self._get("throttle_cmd", i=0)
        if throttle >= 0.999:
            saturated.append("throttle at full")
        elif throttle <= 0.001:
            saturated.append("throttle at idle")
        for key, name in (("elevator_norm", "elevator"), ("pitch_trim_norm", "pitch trim"),
                          ("aileron_norm", "aileron"), ("rudder_norm", "rudder")):
            if abs(self._get(key)) >= 0.999:
                saturated.append(f"{name} at its stop")
        what = ", ".join(f"{ax} not trimmable ({_TRIM_AXIS_CONTROL[ax]})" for ax in axes[:2])
        parts = [p for p in (what, ", ".join(saturated)) if p]
        detail = "; ".join(parts) if parts else "JSBSim trim did not converge"
        return f"cannot trim {self.aircraft} at {cond.describe()}: {detail}"

    def _after_trim(self, cond: FlightCondition) -> Trim:
        """Hand the trim surface positions to the vsim commands and record the trim."""
        if self.native:
            # The servo inputs keep their values: the pilot channels' share moves to vsim.
            trims = (
                self._get("elevator_pilot_rad"),
                -self._get("aileron_pilot_rad"),
                -self._get("rudder_pilot_rad"),
            )
            for key in ("elevator_norm", "pitch_trim_norm", "aileron_norm", "roll_trim_norm",
                        "rudder_norm", "yaw_trim_norm"):
                self._set(key, 0.0)
            for node, value in zip(self._command_nodes, trims, strict=True):
                node.set_double_value(value)
        else:
            self._stock_inverse = [
                self._stock_inverse_at_trim(surface, node.get_double_value(), rad)
                for surface, node, rad in zip(_SURFACES, self._command_nodes,
                                              self._surfaces(), strict=True)
            ]
        throttle = self._get("throttle_cmd", i=0)
        for node in self._throttle_nodes:
            node.set_double_value(throttle)
        # no run_ic here: JSBSim's trim leaves the trimmed state in the model, not in its IC
        self._t0_s = self._fdm.get_sim_time()
        self._nz_trim = self._get("nz")
        self._lat0 = self._get("lat_rad")
        self._lon0 = self._get("lon_rad")
        self._radius_ft = self._get("earth_radius_ft")
        self._cos_lat0 = math.cos(self._lat0)
        self._psi_ref = cond.psi_deg * DEG2RAD
        self._command = np.array([*self._surfaces(), throttle])
        self._trim_state = self._body_state()
        surf = self._surfaces()
        extra = {
            "engine_rpm": [self._get("rpm", i=i) for i in range(self._n_engines)],
            "nz_trim": self._nz_trim,
            "terrain_ft": self.terrain_ft,
        }
        return Trim(
            condition=cond,
            aircraft=self.aircraft,
            alpha_deg=self._get("alpha_rad") * RAD2DEG,
            theta_deg=self._get("theta_rad") * RAD2DEG,
            beta_deg=self._get("beta_rad") * RAD2DEG,
            phi_deg=self._get("phi_rad") * RAD2DEG,
            gamma_deg=self._get("gamma_rad") * RAD2DEG,
            vt_fps=self._get("vt_fps"),
            elevator_rad=surf[0],
            aileron_rad=surf[1],
            rudder_rad=surf[2],
            throttle=throttle,
            thrust_lbf=sum(nd.get_double_value() for nd in self._thrust_nodes),
            mass_slug=self._get("mass_slug"),
            weight_lbf=self._get("weight_lbf"),
            flaps_deg=self._get("flap_deg") if self._has("flap_deg") else float("nan"),
            gear_down=cond.gear_down,
            qbar_psf=self._get("qbar_psf"),
            rho_slug_ft3=self._get("rho"),
            cl=math.sqrt(max(self._get("cl_squared"), 0.0)),
            extra=extra,
        )

    def _surfaces(self) -> tuple[float, float, float]:
        """Actual surface positions in vsim signs, rad."""
        if self.native:
            return tuple(nd.get_double_value() for nd in self._surface_nodes)  # type: ignore[return-value]
        return tuple(
            self._stock_sign[s] * nd.get_double_value()
            for s, nd in zip(_SURFACES, self._surface_nodes, strict=True)
        )  # type: ignore[return-value]

    def _stock_inverse_at_trim(self, surface: str, norm0: float, rad0: float) -> tuple:
        """The data :func:`_invert` maps a vsim angle with, about this trim.

        ``norm0`` is the normalized command and ``rad0`` the surface angle (vsim signs)
        JSBSim's trim left. Where the trim input sums with the command (every stock FCS
        probed so far), the trim's share is a normalized offset; otherwise it is taken
        as an angle added after the scaling.
        """
        xs, ys = self._stock_map[surface]
        slopes = [(xs[k + 1] - xs[k]) / (ys[k + 1] - ys[k]) for k in range(len(xs) - 1)]
        inverse = (ys, xs, slopes, ys[0], ys[-1], 0.0, 0.0)
        if self._stock_trim_summed[surface]:
            norm_shift = _invert(inverse, rad0) - norm0
            return (ys, xs, slopes, ys[0], ys[-1], 0.0, norm_shift)
        rad_shift = rad0 - float(np.interp(norm0, xs if xs[0] < xs[-1] else xs[::-1],
                                           ys if xs[0] < xs[-1] else ys[::-1]))
        return (ys, xs, slopes, ys[0], ys[-1], rad_shift, 0.0)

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
        (g_theta, g_q, g_alpha, g_beta, g_p, g_r, g_phi, g_psi, g_vt, g_gamma, g_hdot, g_nz,
         g_h, g_hagl, g_lat, g_lon, g_qdot, g_ny, g_pdot, g_rdot, g_throttle) = self._read_getters
        thrust = 0.0
        for get in self._thrust_getters:
            thrust += get()
        get_e, get_a, get_r = self._surface_getters
        sign_e, sign_a, sign_r = self._surface_signs
        psi_ref = self._psi_ref
        r_ft = self._radius_ft
        self._pack_into(
            self._buf, 0,
            g_theta(), g_q(), g_alpha(), g_beta(), g_p(), g_r(), g_phi(),
            psi_ref + math.remainder(g_psi() - psi_ref, _TWO_PI), g_vt(), g_gamma(), g_hdot(),
            g_nz() - self._nz_trim, g_h(), g_hagl(), (g_lat() - self._lat0) * r_ft,
            math.remainder(g_lon() - self._lon0, _TWO_PI) * r_ft * self._cos_lat0,
            thrust, sign_e * get_e(), sign_a * get_a(), sign_r * get_r(), g_qdot(),
            g_throttle(), g_ny(), g_pdot(), g_rdot(),
        )
        return self._buf

    def command(self, elevator_rad: float, aileron_rad: float, rudder_rad: float,
                throttle: float) -> None:
        """Set the absolute servo commands (rad, docs/conventions.md signs) and throttles (0..1).

        Stock hosts: each angle is clipped to :attr:`surface_limits_rad` and mapped
        through the inverse of the FCS's probed command-to-angle broken line, with the
        offsets JSBSim's trim left in the trim inputs kept where the trim put them.
        """
        self.command_surfaces(elevator_rad, aileron_rad, rudder_rad)
        th = 1.0 if throttle > 1.0 else (0.0 if throttle < 0.0 else throttle)
        for set_throttle in self._throttle_setters:
            set_throttle(th)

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

    def inner_io(self) -> tuple[Callable[[], tuple[float, ...]],
                                Callable[[float, float, float], None], Callable[[], Any]]:
        """The VSS inner loop's own path to the host: what it reads, writes and steps.

        The runner's inner rate group (every host step) needs only the pitch
        and lateral feedback signals and the three servo commands; the rest of
        :meth:`read` and the throttles belong to the outer frame.

        Returns
        -------
        read : callable
            ``read() -> (theta_rad, q_rad_s, beta_rad, p_rad_s, r_rad_s)``, now.
        command_surfaces : callable
            :meth:`command_surfaces`, bound.
        step : callable
            :meth:`step` (JSBSim's own, bound).
        """
        g = self._read_getters  # in _read_nodes order: theta, q, alpha, beta, p, r, ...
        g_theta, g_q, g_beta, g_p, g_r = g[0], g[1], g[3], g[4], g[5]

        def read() -> tuple[float, ...]:
            return g_theta(), g_q(), g_beta(), g_p(), g_r()

        return read, self.command_surfaces, self._fdm.run

    def step(self) -> None:
        """Advance one ``dt_s``."""
        self._fdm.run()

    # --- atmosphere ------------------------------------------------------------------
    def set_wind(self, north_fps: float = 0.0, east_fps: float = 0.0,
                 down_fps: float = 0.0) -> None:
        """Steady wind, ft/s: the velocity of the air (``north_fps`` > 0 blows toward north).

        Takes effect at the next :meth:`trim` or :meth:`reset`, which trim at the
        condition's airspeed and flight-path angle *relative to the air*: the airplane
        is trimmed in still air and the wind is then added to its ground velocity (a
        steady uniform wind changes nothing else).
        """
        self._wind = (float(north_fps), float(east_fps), float(down_fps))

    def _apply_wind(self, calm: bool = False) -> None:
        n, e, d = (0.0, 0.0, 0.0) if calm else self._wind
        # JSBSim's initial condition owns the horizontal wind (run_ic re-applies it); the
        # direction is where the air moves to.
        self._set("ic_wind_mag", math.hypot(n, e))
        self._set("ic_wind_dir", math.degrees(math.atan2(e, n)) if (n or e) else 0.0)
        self._set("wind_n", n)
        self._set("wind_e", e)
        self._set("wind_d", d)
        if n == 0.0 and e == 0.0:
            # JSBSim aligns its turbulence axes with the wind azimuth, which calm air leaves
            # to chance (its sign flips between runs); pin it to north.
            self._set("wind_psi", 0.0)

    def _impose_wind(self) -> None:
        """Add the steady wind to the trimmed airplane's ground velocity."""
        b = self._trim_state
        wind_body = _ned_to_body(b["phi_rad"], b["theta_rad"], b["psi_rad"]) @ np.array(self._wind)
        self._set("ic_phi_rad", b["phi_rad"])
        self._set("ic_theta_rad", b["theta_rad"])
        self._set("ic_psi_rad", b["psi_rad"])
        self._set("ic_u", b["u_fps"] + wind_body[0])
        self._set("ic_v", b["v_fps"] + wind_body[1])
        self._set("ic_w", b["w_fps"] + wind_body[2])
        self._set("ic_p", b["p_rad_s"])
        self._set("ic_q", b["q_rad_s"])
        self._set("ic_r", b["r_rad_s"])
        self._set("ic_h", b["h_ft"])
        self._fdm.set_trim_status(True)  # the servos stay where the trim put them
        try:
            self._fdm.run_ic()
        finally:
            self._fdm.set_trim_status(False)
        self._apply_wind()  # the vertical part (JSBSim's IC has none)
        self._t0_s = self._fdm.get_sim_time()
        self._lat0 = self._get("lat_rad")
        self._lon0 = self._get("lon_rad")
        vt = self._get("vt_fps")
        if abs(vt - self._trim.vt_fps) > 0.05:  # type: ignore[union-attr]
            raise VsimError(
                f"host {self.aircraft}: adding the wind {self._wind} ft/s changed the airspeed "
                f"to {vt:.2f} ft/s (JSBSim wind conventions changed?)"
            )

    def set_turbulence(self, severity: str | int, w20_fps: float, seed: int,
                       model: str = "tustin") -> None:
        """JSBSim's MIL-F-8785C / MIL-HDBK-1797 turbulence.

        Parameters
        ----------
        severity : str or int
            ``"light"``, ``"moderate"`` or ``"severe"`` (:data:`TURBULENCE_SEVERITY`:
            JSBSim indices 3, 4, 6), ``"off"``, or JSBSim's probability-of-exceedance
            index 0..7 itself (FGWinds.h: 0 off, 1 1e-1, 2 2e-2, 3 1e-2 light,
            4 1e-3 moderate, 5 1e-4, 6 1e-5 severe, 7 1e-6; MIL-F-8785C Fig. 7). It
            sets the intensity above 2000 ft; below 1000 ft ``w20_fps`` does.
        w20_fps : float
            Wind speed at 20 ft AGL, ft/s (sets the low-altitude intensity).
        seed : int
            Seed of JSBSim's turbulence random generator; the same seed and the same
            run give the same gusts. Re-applied at every :meth:`reset`.
        model : str
            ``"tustin"`` (JSBSim turb-type 4) or ``"milspec"`` (Dryden, turb-type 3).
        """
        types = {"milspec": 3, "tustin": 4}
        if model not in types:
            raise VsimError(f"turbulence model {model!r}: allowed {', '.join(types)}")
        index = _turbulence_index(severity)
        if w20_fps < 0:
            raise VsimError(f"turbulence w20_fps {w20_fps}: must be >= 0")
        self._turbulence = (index, float(w20_fps), int(seed), types[model])
        self._apply_turbulence()

    def _apply_turbulence(self) -> None:
        if self._turbulence is None:
            self._set("turb_type", 0)
            return
        severity, w20, seed, kind = self._turbulence
        self._set("turb_seed", seed)
        self._set("turb_type", kind if severity > 0 else 0)
        self._set("turb_severity", severity)
        self._set("turb_w20", w20)

    # --- linearization ---------------------------------------------------------------
    def _body_state(self) -> dict[str, float]:
        keys = ("u_fps", "v_fps", "w_fps", "phi_rad", "theta_rad", "psi_rad",
                "p_rad_s", "q_rad_s", "r_rad_s", "h_ft")
        return {k: self._get(k) for k in keys}

    def _pin(self, x: dict[str, float]) -> None:
        """Put the airplane at state x (vsim linear-state names) and evaluate the model."""
        vt, a, b = x["vt_fps"], x["alpha_rad"], x["beta_rad"]
        self._set("ic_phi_rad", x["phi_rad"])
        self._set("ic_theta_rad", x["theta_rad"])
        self._set("ic_psi_rad", x["psi_rad"])
        self._set("ic_u", vt * math.cos(a) * math.cos(b))
        self._set("ic_v", vt * math.sin(b))
        self._set("ic_w", vt * math.sin(a) * math.cos(b))
        self._set("ic_p", x["p_rad_s"])
        self._set("ic_q", x["q_rad_s"])
        self._set("ic_r", x["r_rad_s"])
        self._set("ic_h", x["h_ft"])
        # twice: JSBSim's alpha-dot terms use the previous pass's accelerations
        self._fdm.run_ic()
        self._fdm.run_ic()

    def _derivatives(self) -> np.ndarray:
        """d/dt of the linear states and the outputs at the pinned state."""
        u, v, w = self._get("u_fps"), self._get("v_fps"), self._get("w_fps")
        ud, vd, wd = self._get("u_dot"), self._get("v_dot"), self._get("w_dot")
        phi, th = self._get("phi_rad"), self._get("theta_rad")
        p, q, r = self._get("p_rad_s"), self._get("q_rad_s"), self._get("r_rad_s")
        vt = math.sqrt(u * u + v * v + w * w)
        vt_dot = (u * ud + v * vd + w * wd) / vt
        alpha_dot = (u * wd - w * ud) / (u * u + w * w)
        beta_dot = (vt * vd - v * vt_dot) / (vt * math.sqrt(u * u + w * w))
        phi_dot = p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(th)
        theta_dot = q * math.cos(phi) - r * math.sin(phi)
        psi_dot = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(th)
        xdot = [vt_dot, alpha_dot, theta_dot, self._get("q_dot"), self._get("h_dot_fps"),
                beta_dot, phi_dot, self._get("p_dot"), self._get("r_dot"), psi_dot]
        outputs = [self._get("gamma_rad"), self._get("h_dot_fps"), self._get("nz"),
                   self._get("q_dot"), sum(nd.get_double_value() for nd in self._thrust_nodes)]
        return np.array(xdot + outputs)

    def _set_surfaces(self, surfaces: np.ndarray) -> None:
        if self.native:
            for node, value in zip(self._command_nodes, surfaces, strict=True):
                node.set_double_value(float(value))
        else:
            self.command(*surfaces, throttle=self._command[3])

    def _throttle_step(self, throttle: float, seconds: float = 3.0) -> np.ndarray:
        """Total thrust after a throttle step from the trim, free flight, controls held."""
        self.reset()
        surf = self._command[:3]
        n = int(round(seconds / self.dt_s))
        thrust = np.empty(n)
        for k in range(n):
            self.command(*surf, throttle=throttle)
            self._fdm.run()
            thrust[k] = sum(nd.get_double_value() for nd in self._thrust_nodes)
        return thrust - self._trim.thrust_lbf  # type: ignore[union-attr]

    def _engine_settle(self, x: dict[str, float], throttle: float,
                       seconds: float = 3.0) -> np.ndarray:
        """Thrust time history with the airframe held at x: only the engines move."""
        for node in self._throttle_nodes:
            node.set_double_value(throttle)
        n = int(round(seconds / self.dt_s))
        thrust = np.empty(n)
        for k in range(n):
            self._pin(x)
            self._fdm.run()
            thrust[k] = sum(nd.get_double_value() for nd in self._thrust_nodes)
        return thrust

    def linearize(self):
        """Linear model about the trim: a named python-control StateSpace.

        Central differences of JSBSim's own state derivatives (each perturbed state
        is set through JSBSim's initial-condition interface and the full model is
        evaluated in trim mode, where actuators pass straight through), with the
        engines' internal states frozen. The engines and constant-speed propellers
        are two equal first-order lags on thrust, identified from the nonlinear model
        (free-flight throttle steps of +/-0.01; the steady thrust-speed slope with the
        airframe held at V +/- 2 ft/s); the instantaneous thrust-speed slope is in the
        airframe block. Native hosts add their first-order servo states. Leaves the
        host reset to the trim. Steady wind and turbulence are off while linearizing.

        Returns
        -------
        control.StateSpace
            States ``vt_fps, alpha_rad, theta_rad, q_rad_s, h_ft, beta_rad, phi_rad,
            p_rad_s, r_rad_s, psi_rad, engine_lag_lbf, thrust_lag_lbf`` (+ ``elevator_rad,
            aileron_rad, rudder_rad`` for native hosts); inputs
            :data:`LINEAR_INPUTS`; outputs :data:`LINEAR_OUTPUTS`.
        """
        import control as ct

        self._require_trim()
        saved_turb, saved_wind = self._turbulence, self._wind
        self._turbulence, self._wind = None, (0.0, 0.0, 0.0)
        self.reset()
        fdm = self._fdm
        x0 = _linear_state(self._trim_state)
        surf0 = np.array(self._command[:3]) if self.native else np.array(self._surfaces())
        th0 = float(self._command[3])
        nx, ns = len(_LINEAR_STATES), 3
        fdm.set_trim_status(True)
        try:
            a_rb = np.zeros((15, nx))
            for j, name in enumerate(_LINEAR_STATES):
                h = _FD_STEP[name]
                f = []
                for sgn in (1.0, -1.0):
                    xp = dict(x0)
                    xp[name] += sgn * h
                    self._pin(xp)
                    f.append(self._derivatives())
                a_rb[:, j] = (f[0] - f[1]) / (2.0 * h)
            b_s = np.zeros((15, ns))
            for j in range(ns):
                h = 1e-3
                f = []
                for sgn in (1.0, -1.0):
                    s = surf0.copy()
                    s[j] += sgn * h
                    self._set_surfaces(s)
                    self._pin(x0)
                    f.append(self._derivatives())
                self._set_surfaces(surf0)
                b_s[:, j] = (f[0] - f[1]) / (2.0 * h)
        finally:
            fdm.set_trim_status(False)
        # engines + governors: throttle gain and lag from free-flight throttle steps
        # (+/-0.01, 3 s: the airspeed moves < 0.1 ft/s), the steady thrust-speed slope
        # with the airframe held at V +/- 2 ft/s while only the engines run
        tail = max(1, int(round(1.0 / self.dt_s)))
        d_th = 0.01
        steps = [self._throttle_step(th0 + sgn * d_th) for sgn in (1.0, -1.0)]
        thrust_per_throttle = (steps[0][-tail:].mean() - steps[1][-tail:].mean()) / (2 * d_th)
        rise = (steps[0] - steps[1]) / (steps[0][-tail:].mean() - steps[1][-tail:].mean())
        tau_s = _two_lag_fit(rise, self.dt_s)
        dv = 2.0
        settled = []
        for sgn in (1.0, -1.0):
            xv = dict(x0)
            xv["vt_fps"] += sgn * dv
            self.reset()
            settled.append(self._engine_settle(xv, th0)[-tail:].mean())
        dthrust_dv_ss = (settled[0] - settled[1]) / (2 * dv)
        dthrust_dv_inst = a_rb[14, 0]
        # what a thrust change does to the airframe (moment arms, torque and all): the
        # derivatives with the engines settled at throttle +/-0.02, airframe held at x0
        f_thrust = []
        for sgn in (1.0, -1.0):
            self.reset()
            self._engine_settle(x0, th0 + sgn * 0.02)
            self._pin(x0)
            f_thrust.append(self._derivatives())
        b_t = (f_thrust[0] - f_thrust[1]) / (f_thrust[0][14] - f_thrust[1][14])

        # assemble
        names = list(_LINEAR_STATES) + ["engine_lag_lbf", "thrust_lag_lbf"]
        if self.native:
            names += [f"{s}_rad" for s in _SURFACES]
        n = len(names)
        iE, iT = nx, nx + 1
        i_srv = nx + 2
        A = np.zeros((n, n))
        B = np.zeros((n, 4))
        A[:nx, :nx] = a_rb[:nx]
        A[:nx, iT] = b_t[:nx]
        # two equal lags: the engines' and governors' thrust follows throttle and speed
        A[iE, 0] = (dthrust_dv_ss - dthrust_dv_inst) / tau_s
        A[iE, iE] = -1.0 / tau_s
        B[iE, 3] = thrust_per_throttle / tau_s
        A[iT, iE] = 1.0 / tau_s
        A[iT, iT] = -1.0 / tau_s
        if self.native:
            wb = self._get("servo_bandwidth")
            for j in range(ns):
                A[:nx, i_srv + j] = b_s[:nx, j]
                A[i_srv + j, i_srv + j] = -wb
                B[i_srv + j, j] = wb
        else:
            B[:nx, :3] = b_s[:nx]
        C = np.zeros((len(LINEAR_OUTPUTS), n))
        D = np.zeros((len(LINEAR_OUTPUTS), 4))
        row = {name: i for i, name in enumerate(LINEAR_OUTPUTS)}
        direct = {"theta_rad": 2, "q_rad_s": 3, "alpha_rad": 1, "beta_rad": 5, "p_rad_s": 7,
                  "r_rad_s": 8, "phi_rad": 6, "psi_rad": 9, "vt_fps": 0, "h_ft": 4}
        for out, j in direct.items():
            C[row[out], j] = 1.0
        for out, k in (("gamma_rad", 10), ("h_dot_fps", 11), ("n_z_g", 12),
                       ("q_dot_rad_s2", 13), ("thrust_lbf", 14)):
            C[row[out], :nx] = a_rb[k]
            if self.native:
                C[row[out], i_srv:i_srv + 3] = b_s[k]
            else:
                D[row[out], :3] = b_s[k]
        for out, k in (("gamma_rad", 10), ("h_dot_fps", 11), ("n_z_g", 12), ("q_dot_rad_s2", 13)):
            C[row[out], iT] = b_t[k]
        C[row["thrust_lbf"], iT] = 1.0
        for j, s in enumerate(_SURFACES):
            if self.native:
                C[row[f"{s}_rad"], i_srv + j] = 1.0
            else:
                D[row[f"{s}_rad"], j] = 1.0
        self._turbulence, self._wind = saved_turb, saved_wind
        self.reset()
        lin = ct.ss(A, B, C, D, states=names, inputs=list(LINEAR_INPUTS),
                    outputs=list(LINEAR_OUTPUTS), name=f"{self.aircraft}_linear")
        self.engine_model = {
            "thrust_per_throttle_lbf": float(thrust_per_throttle),
            "dthrust_dv_steady_lbf_per_fps": float(dthrust_dv_ss),
            "dthrust_dv_instant_lbf_per_fps": float(dthrust_dv_inst),
            "tau_s": tau_s,
        }
        return lin

    # --- misc ------------------------------------------------------------------------
    def signal(self, key: str) -> float:
        """A named signal of the host's property table (diagnostics and tests only)."""
        if key not in _P or "{" in _P[key]:
            allowed = ", ".join(k for k in _P if "{" not in _P[k])
            raise VsimError(f"host signal {key!r}: allowed {allowed}")
        return self._get(key)


def _linear_state(b: dict[str, float]) -> dict[str, float]:
    """The linear-state values (vsim names) of a body-axis state (:meth:`Host._body_state`)."""
    u, v, w = b["u_fps"], b["v_fps"], b["w_fps"]
    return {
        "vt_fps": math.sqrt(u * u + v * v + w * w), "alpha_rad": math.atan2(w, u),
        "theta_rad": b["theta_rad"], "q_rad_s": b["q_rad_s"], "h_ft": b["h_ft"],
        "beta_rad": math.atan2(v, math.hypot(u, w)), "phi_rad": b["phi_rad"],
        "p_rad_s": b["p_rad_s"], "r_rad_s": b["r_rad_s"], "psi_rad": b["psi_rad"],
    }


def _turbulence_index(severity: str | int) -> int:
    """JSBSim's probability-of-exceedance index for a severity name or index."""
    if isinstance(severity, str):
        if severity not in TURBULENCE_SEVERITY:
            raise VsimError(f"turbulence severity {severity!r}: allowed "
                            f"{', '.join(TURBULENCE_SEVERITY)} or an index 0..7")
        return TURBULENCE_SEVERITY[severity]
    if isinstance(severity, bool) or int(severity) != severity or not 0 <= severity <= 7:
        raise VsimError(f"turbulence severity {severity!r}: allowed "
                        f"{', '.join(TURBULENCE_SEVERITY)} or an index 0..7")
    return int(severity)


def _broken_line(xs: list[float], ys: list[float]) -> tuple[list[float], list[float]]:
    """The corners of a sampled piecewise-linear map (interior collinear points dropped)."""
    keep_x, keep_y = [xs[0]], [ys[0]]
    for k in range(1, len(xs) - 1):
        s_in = (ys[k] - keep_y[-1]) / (xs[k] - keep_x[-1])
        s_out = (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
        if abs(s_out - s_in) > 1e-6 * max(abs(s_in), abs(s_out), 1e-9):
            keep_x.append(xs[k])
            keep_y.append(ys[k])
    keep_x.append(xs[-1])
    keep_y.append(ys[-1])
    return keep_x, keep_y


def _invert(inverse: tuple, rad: float) -> float:
    """Normalized command for a vsim surface angle (see Host._stock_inverse_at_trim)."""
    ys, xs, slopes, lo, hi, rad_shift, norm_shift = inverse
    y = rad - rad_shift
    y = lo if y < lo else (hi if y > hi else y)
    k = bisect_right(ys, y, 1, len(ys) - 1) - 1
    return xs[k] + (y - ys[k]) * slopes[k] - norm_shift


def _two_lag_fit(rise: np.ndarray, dt_s: float) -> float:
    """Time constant tau of 1/(tau s + 1)^2 that best fits a unit step response, s."""
    t = np.arange(1, len(rise) + 1) * dt_s
    taus = np.linspace(0.02, 2.0, 397)
    errs = [np.sum((rise - (1.0 - (1.0 + t / tau) * np.exp(-t / tau))) ** 2) for tau in taus]
    return float(taus[int(np.argmin(errs))])


def l_alpha_per_s(model) -> float:
    """Lift-curve slope L_alpha, 1/s, of a linear model: minus its alpha-equation alpha term.

    This is the counterpart of the C-5A's ``z_alpha`` (seed 001 Appendix I:
    z_alpha = -0.3875 /s), i.e. rho V S (CL_alpha + CD) / (2 m) plus the small
    thrust term; CD adds about 2 % at the B-26 approach condition.
    """
    i = model.find_state("alpha_rad")
    return float(-model.A[i, i])


__all__ = ["Host", "find_aircraft", "l_alpha_per_s", "LINEAR_INPUTS", "LINEAR_OUTPUTS",
           "INDEX", "MEASUREMENTS", "TURBULENCE_SEVERITY"]
