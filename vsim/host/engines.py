"""The engines: settling piston engines at the trim thrust, and thrust responses.

:class:`EngineBalance` is the part of :class:`vsim.host.jsbsim_host.Host` that runs the
engines alone with the airframe held (:meth:`EngineBalance._engine_settle`) or in free
flight (:meth:`EngineBalance._throttle_step`), for the trim and for the linearization.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from vsim.core.errors import TrimError, VsimError
from vsim.core.flight import FlightCondition
from vsim.host.model import _linear_state, _pin_values, find_aircraft

_SETTLE_S = 4.0  # engine settling time per throttle tried by Host._balance_engines, s


@dataclass(frozen=True)
class PropellerGeometry:
    """What :meth:`EngineBalance._hold_blades` needs of a native host's propeller file.

    Attributes
    ----------
    diameter_ft : float
        Propeller diameter, ft.
    min_rpm : float
        Governor's lowest setting (pitch lever 0), propeller rpm.
    min_pitch_deg, max_pitch_deg : float
        Blade-angle stops at 0.75 R, deg.
    """

    diameter_ft: float
    min_rpm: float
    min_pitch_deg: float
    max_pitch_deg: float


@functools.cache
def _propeller_geometry(aircraft: str) -> PropellerGeometry:
    """The first thruster of ``models/aircraft/<aircraft>``, read from its XML files."""
    folder, _ = find_aircraft(aircraft)
    root = ET.parse(folder / aircraft / f"{aircraft}.xml").getroot()
    thruster = root.find(".//thruster")
    if thruster is None:
        raise VsimError(f"{aircraft}.xml: no <thruster> to read a propeller from")
    prop = ET.parse(folder / aircraft / "Engines" / f"{thruster.get('file')}.xml").getroot()
    diameter = prop.find("diameter")
    scale = {"IN": 1.0 / 12.0, "FT": 1.0, "M": 3.28084}[diameter.get("unit", "FT").upper()]
    return PropellerGeometry(
        diameter_ft=float(diameter.text) * scale,
        min_rpm=float(prop.findtext("minrpm", "0")),
        min_pitch_deg=float(prop.findtext("minpitch", "0")),
        max_pitch_deg=float(prop.findtext("maxpitch", "90")),
    )


class EngineBalance:
    """Engine settling, a part of :class:`vsim.host.jsbsim_host.Host` (uses its nodes)."""

    @property
    def balances_engines(self) -> bool:
        """Whether its trim balances its engines (:meth:`_balance_engines`: piston engines)."""
        return bool(self._pistons)

    def balanced_throttle(self, cond: FlightCondition) -> float | None:
        """The throttle, 0..1, its engines settled at the trim thrust at ``cond``; None
        before it has trimmed there (or when it balances none)."""
        return self._throttle_trim.get(cond)

    def start_balance_at(self, cond: FlightCondition, throttle: float) -> None:
        """Start the engine balance of its trims at ``cond`` from ``throttle`` (0..1), as
        its own first trim there would have found it: its next trim there is then one
        JSBSim trim, not two (:meth:`trim`). A throttle it balanced at itself is kept."""
        if not 0.0 <= throttle <= 1.0:
            raise ValueError(f"throttle {throttle!r}: allowed 0..1")
        self._throttle_trim.setdefault(cond, float(throttle))

    def _balance_engines(self, cond: FlightCondition) -> None:
        """Piston hosts: move the throttle until the engines *settle* at the trim thrust.

        Native hosts too since issue 23: their governors are held through JSBSim's
        trim (:meth:`_hold_blades`) and take the rpm to their setting here.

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
        if abs(thrust - target) > tol:  # the last throttle tried counts too
            raise TrimError(
                f"cannot trim {self.aircraft} at {cond.describe()}: the engines do not settle "
                f"at the trim thrust {target:.0f} lbf (last {thrust:.0f} lbf, throttle {th:.3f})"
            )
        self._throttle_trim[cond] = th
        self._retrim_moments(x0)

    def _hold_blades(self, cond: FlightCondition) -> None:
        """Native hosts' propellers on a fixed blade angle while JSBSim trims.

        JSBSim starts the engines (``set-running``) and trims by marching each engine
        alone in 0.5 s steps (FGPropulsion::GetSteadyState), which a governor that acts
        within a second cannot survive (JSBSim's own, with B26's propeller, sent the rpm
        to NaN at 206 ft/s and to 0 at 530 ft/s). B26's governors are in its FCS
        (B26.xml, "Propeller governors"): ``vsim/governor-hold`` 1 holds the blades at
        ``vsim/governor-base-deg`` and resets the governors' integrals, so every trim
        starts from the same state. The angle is the one whose 0.75 R section meets the
        air at +1 deg at the governors' lowest rpm, atan(J / (0.75 pi)) + 1 deg (B26 at
        206 ft/s: 22.1 deg, governed 21.9 deg). :meth:`_release_blades` lets go after
        JSBSim's trim, and :meth:`_balance_engines` lets the governors take the rpm to
        their setting at the host's own step while it moves the throttle until the
        settled thrust is the trim's.
        """
        geo = _propeller_geometry(self.aircraft)
        j = cond.vt_fps / (geo.min_rpm / 60.0 * geo.diameter_ft)
        blade_deg = math.degrees(math.atan(j / (0.75 * math.pi))) + 1.0
        blade_deg = min(geo.max_pitch_deg, max(geo.min_pitch_deg, blade_deg))
        self._set("governor_base_deg", blade_deg)
        self._set("governor_hold", 1.0)
        for i in range(self._n_engines):
            self._set("blade_deg", blade_deg, i=i)

    def _release_blades(self) -> None:
        """The governors back on after JSBSim's trim (see :meth:`_hold_blades`)."""
        self._set("governor_hold", 0.0)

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

    def thrust_curve(self, throttles: np.ndarray) -> np.ndarray:
        """The engines' settled thrust at each throttle, the airframe held at its trim.

        Each throttle is run for ``_SETTLE_S`` at the host's step with the airplane
        pinned at the trimmed state (airspeed, altitude: only the engines move, as the
        trim's own balance does); the last 0.25 s's mean is taken. Leaves the host reset
        to the trim.

        Parameters
        ----------
        throttles : array_like, shape (n,)
            Throttle settings, 0..1.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Total thrust of the engines there, lbf.
        """
        self._require_trim()  # type: ignore[attr-defined]
        self.reset()  # type: ignore[attr-defined]
        x0 = _linear_state(self._body_state())  # type: ignore[attr-defined]
        tail = max(1, int(round(0.25 / self.dt_s)))
        out = np.array([float(self._engine_settle(x0, float(th), seconds=_SETTLE_S)[-tail:].mean())
                        for th in np.asarray(throttles, float)])
        self.reset()  # type: ignore[attr-defined]
        return out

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
        pinned = _pin_values(x)  # the same state every step: its writes computed once
        pin_at, run = self._pin_at, self._fdm.run
        for k in range(n):
            pin_at(pinned)
            run()
            thrust[k] = sum(nd.get_double_value() for nd in self._thrust_nodes)
        return thrust
