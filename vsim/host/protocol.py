"""What the loop asks of a host airplane: the host slot, as a Protocol.

:class:`vsim.host.jsbsim_host.Host` (JSBSim) and :class:`vsim.host.linear_host.LinearHost`
(its linearization, for fast tests) fill it; docs/extending.md says how to add one.
:class:`ForceControlHost` is the slot of a host with force controls (direct-lift flaps
and a side-force generator, ``B26-DLC``), with their values and servos as dataclasses.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from vsim.core.flight import FlightCondition, Trim


@dataclass(frozen=True)
class LateralServos:
    """A host's aileron and rudder servos, as the lateral laws are designed for them.

    Attributes
    ----------
    limit_rad : tuple of float
        (aileron, rudder) travel each way from neutral, rad: the smaller stop of each.
    lag_s : tuple of float
        (aileron, rudder) first-order lag time constants, s (0: no servo to invert).
    rate_limit_rad_s : tuple of float
        (aileron, rudder) rate limits, rad/s (inf: none).
    input_delay_steps : int
        Host steps a servo command waits beyond a zero-order hold before it moves the
        rates (a JSBSim host: 1, vsim.host.jsbsim_host.Host.lateral_servos).
    """

    limit_rad: tuple[float, float]
    lag_s: tuple[float, float]
    rate_limit_rad_s: tuple[float, float]
    input_delay_steps: int


@runtime_checkable
class HostSlot(Protocol):
    """A host airplane the VSS flies.

    Attributes
    ----------
    aircraft : str
        Its name.
    dt_s : float
        Its integration step, s.
    mass_slug : float
        Its mass, slug (the analog computer's thrust acceleration).
    gear_height_ft : float
        Wheels below the CG on the ground, ft (the ILS task's touchdown height).
    force_servos : dict
        Its force controls' servos by name (:class:`ForceServo`); empty: none.
    """

    aircraft: str
    dt_s: float
    force_servos: dict[str, ForceServo]

    @property
    def mass_slug(self) -> float: ...

    @property
    def t_s(self) -> float:
        """Time since the trim or the last reset, s."""

    @property
    def trim_result(self) -> Trim:
        """The last trim (:meth:`trim`'s answer)."""

    @property
    def gear_height_ft(self) -> float: ...

    def trim(self, cond: FlightCondition) -> Trim:
        """Trim at the flight condition; later resets return here."""

    def reset(self) -> Any:
        """Back to the trim state."""

    def linearize(self) -> Any:
        """The linear model about the trim (a ``control.StateSpace``)."""

    def linearize_matrices(self) -> Any:
        """:meth:`linearize` as a :class:`vsim.core.statespace.StateSpace` (no
        python-control: what the designs read)."""

    def lateral_servos(self) -> LateralServos:
        """Its aileron and rudder servos (the lateral laws' limits, lags, delay)."""

    @property
    def inertia_ratio_pr(self) -> float:
        """``(I_zz - I_xx) / I_yy``: the rigid body's q-dot per p r, 1 (0: none modelled)."""

    def read(self) -> np.ndarray:
        """The measurements now, ``vsim.core.flight.MEASUREMENTS`` order and units."""

    def command(self, elevator_rad: float, aileron_rad: float, rudder_rad: float,
                throttle: float) -> None:
        """Servo commands (absolute, rad) and the throttle (0..1)."""

    def step(self) -> None:
        """Advance one ``dt_s``."""

    def inner_io(self) -> tuple[Callable[[], tuple[float, ...]],
                                Callable[[float, float, float], None], Callable[[], Any]]:
        """The inner loop's path: read theta, q, beta, p, r, phi; command the surfaces; step."""

    def servo_io(self) -> tuple[Callable[[float], None], Callable[[float], None],
                                Callable[[float], None], Callable[[float], None],
                                Callable[[], Any]]:
        """The every-step loop's path: set the elevator, aileron, rudder (absolute, rad)
        and throttle (0..1) one value a call, then step (the commands as :meth:`command`
        leaves them once all four are set)."""

    def set_wind(self, north_fps: float, east_fps: float, down_fps: float) -> None:
        """A steady wind, ft/s (from the north is negative north_fps)."""

    def set_turbulence(self, severity: Any, w20_fps: float, seed: int) -> None:
        """MIL-F-8785C turbulence of a severity, or off."""

    @property
    def gusty(self) -> bool:
        """Whether the air moves other than steadily (then :meth:`gust` is logged)."""

    def gust(self) -> tuple[float, float, float]:
        """The gust felt now: side gust ft/s, roll and yaw gust rates rad/s (air-relative)."""

    def gust_longitudinal(self) -> tuple[float, float]:
        """The gust felt now along body x and z, ft/s (air-relative: ``u + u_g``,
        ``alpha + w_g/V``)."""


@dataclass(frozen=True)
class ForceControls:
    """The two force controls' values: commands or positions.

    Attributes
    ----------
    dlc_rad : float
        Direct-lift flap, rad from its rigging at the approach flap setting; positive
        trailing edge down (more lift, nose-down pitching moment).
    sideforce_rad : float
        Side-force panels, rad; positive gives side force to the right (+y body).
    """

    dlc_rad: float
    sideforce_rad: float


@dataclass(frozen=True)
class ForceServo:
    """One force control's servo as the aircraft file states it.

    Attributes
    ----------
    name : str
        ``"dlc"`` or ``"sideforce"``.
    travel_rad : tuple of float
        (min, max) position, rad (probed at load, as the surfaces' stops are).
    bandwidth_rad_s : float
        First-order lag of the servo, rad/s.
    rate_limit_rad_s : float
        Rate limit, rad/s.
    """

    name: str
    travel_rad: tuple[float, float]
    bandwidth_rad_s: float
    rate_limit_rad_s: float


@dataclass(frozen=True)
class LiftLimit:
    """A host's maximum lift at its trim, from its own aerodynamics (a host may publish it).

    Attributes
    ----------
    cl_max : float
        Largest lift coefficient over angle of attack at the trim's flaps, gear and
        surfaces, q = 0 (what :meth:`vsim.host.jsbsim_host.Host.lift_limit` finds).
    alpha_cl_max_deg : float
        Angle of attack at ``cl_max``, deg.
    alpha_trim_deg : float
        Angle of attack at the trim, deg.
    flaps_deg : float
        Flap deflection the lift was taken at, deg.
    v_stall_fps : float
        1-g stall speed at the trim's weight and air density, true airspeed, ft/s:
        sqrt(2 W / (rho S cl_max)).
    """

    cl_max: float
    alpha_cl_max_deg: float
    alpha_trim_deg: float
    flaps_deg: float
    v_stall_fps: float


@runtime_checkable
class ForceControlHost(HostSlot, Protocol):
    """A host fitted with direct-lift flaps and a side-force generator (B26-DLC).

    Attributes
    ----------
    force_servos : dict
        ``{"dlc": ForceServo, "sideforce": ForceServo}``; empty on a host without them.
    speed_brake : ForceServo or None
        Its drag petals (B26-DLC's), None without them.
    """

    force_servos: dict[str, ForceServo]
    speed_brake: ForceServo | None

    def command_forces(self, dlc_rad: float, sideforce_rad: float,
                       speedbrake_rad: float = 0.0) -> None:
        """Absolute force-control commands, rad (held until the next call); the drag
        petals' opening is ignored by a host without them."""

    def force_positions(self) -> ForceControls:
        """The force controls' positions now, rad."""

    def speed_brake_drag_lbf(self) -> float:
        """The drag petals' drag per unit ``sin`` of their opening now, lbf (0 without)."""


_ABSENT = object()


@functools.cache
def _members(slot: type) -> tuple[str, ...]:
    """A Protocol's public members, its bases' with them, sorted (a class's are fixed)."""
    names: set[str] = set()
    for base in slot.__mro__:
        if base is Protocol or not getattr(base, "_is_protocol", False):
            continue
        names |= set(getattr(base, "__annotations__", {}))
        names |= {n for n in vars(base) if not n.startswith("_")}
    return tuple(sorted(names))


def missing_members(obj: object, slot: type) -> list[str]:
    """The members of the Protocol ``slot`` (and its bases) that ``obj`` lacks, sorted.

    Looked up without running a property (a host's ``gear_height_ft`` may raise for an
    airplane without wheels). A wrapper whose ``__getattr__`` hands members through
    (tests/conftest.py's ``FaultyHost``) has them: what it does not find statically is
    fetched through it, and a member whose fetch raises anything but AttributeError is
    there (its error is for whoever reads it).
    """
    missing = []
    for name in _members(slot):
        if inspect.getattr_static(obj, name, _ABSENT) is not _ABSENT:
            continue
        if callable(getattr(type(obj), "__getattr__", None)):
            try:
                getattr(obj, name)
                continue
            except AttributeError:
                pass
            except Exception:  # noqa: BLE001  (present: it answered, with an error)
                continue
        missing.append(name)
    return missing
