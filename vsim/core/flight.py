"""Flight conditions, trim results and the host's measurement vector.

These are plain data shared by the host wrapper (:mod:`vsim.host.jsbsim_host`), the runner
and the analysis code; nothing here knows JSBSim.

The default :class:`FlightCondition` is the condition CAL simulated in seed 001
(Appendix I): V0 = 206 ft/s true airspeed, flight-path angle about -3 deg
(an ILS glide slope), about 1,500 ft, approach flaps, gear down.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from vsim.core.errors import VsimError

# Named flap settings every host understands; the host maps them to its own
# deflections (docs/host.md lists the B-26's).
FLAP_SETTINGS: tuple[str, ...] = ("up", "takeoff", "approach", "landing")

#: Names of the entries of :meth:`vsim.host.jsbsim_host.Host.read`, in order.
#: Units are in the names; signs follow docs/conventions.md. ``n_z_g`` is the
#: load-factor increment positive up (0 in the trimmed flight). Surfaces are
#: the actual positions after the servos. ``north_ft``/``east_ft`` are flat-earth
#: distances from the position at trim; ``h_agl_ft`` is above the host's
#: stated terrain elevation.
MEASUREMENTS: tuple[str, ...] = (
    "theta_rad",
    "q_rad_s",
    "alpha_rad",
    "beta_rad",
    "p_rad_s",
    "r_rad_s",
    "phi_rad",
    "psi_rad",
    "vt_fps",
    "gamma_rad",
    "h_dot_fps",
    "n_z_g",
    "h_ft",
    "h_agl_ft",
    "north_ft",
    "east_ft",
    "thrust_lbf",
    "elevator_rad",
    "aileron_rad",
    "rudder_rad",
    "q_dot_rad_s2",
    "throttle",
    "n_y_g",
    "p_dot_rad_s2",
    "r_dot_rad_s2",
)

#: Index of each measurement in the array :meth:`vsim.host.jsbsim_host.Host.read` returns.
INDEX: dict[str, int] = {name: i for i, name in enumerate(MEASUREMENTS)}


@dataclass(frozen=True)
class FlightCondition:
    """A steady flight condition to trim the host at.

    Parameters
    ----------
    vt_fps : float
        True airspeed, ft/s (seed 001: V0 = 206 ft/s).
    gamma_deg : float
        Flight-path angle, deg, climb positive (seed 001: about -3 deg).
    h_ft : float
        Altitude above sea level, ft (seed 001: about 1,500 ft).
    flaps : str or float
        One of :data:`FLAP_SETTINGS`, or a normalized flap command 0..1.
    gear_down : bool
        Landing gear extended.
    psi_deg : float
        Heading, deg, nose right positive from north.
    """

    vt_fps: float = 206.0
    gamma_deg: float = -3.0
    h_ft: float = 1500.0
    flaps: str | float = "approach"
    gear_down: bool = True
    psi_deg: float = 0.0

    def __post_init__(self) -> None:
        if not 30.0 <= self.vt_fps <= 2000.0:
            raise VsimError(
                f"FlightCondition.vt_fps = {self.vt_fps}: allowed 30..2000 ft/s"
            )
        if not -30.0 <= self.gamma_deg <= 30.0:
            raise VsimError(
                f"FlightCondition.gamma_deg = {self.gamma_deg}: allowed -30..30 deg"
            )
        if not 0.0 <= self.h_ft <= 60000.0:
            raise VsimError(f"FlightCondition.h_ft = {self.h_ft}: allowed 0..60000 ft")
        if isinstance(self.flaps, str):
            if self.flaps not in FLAP_SETTINGS:
                raise VsimError(
                    f"FlightCondition.flaps = {self.flaps!r}: allowed {', '.join(FLAP_SETTINGS)}"
                    " or a number 0..1"
                )
        elif not 0.0 <= float(self.flaps) <= 1.0:
            raise VsimError(
                f"FlightCondition.flaps = {self.flaps}: allowed {', '.join(FLAP_SETTINGS)}"
                " or a number 0..1"
            )

    def describe(self) -> str:
        """One line for error messages and logs."""
        gear = "gear down" if self.gear_down else "gear up"
        return (
            f"vt {self.vt_fps:g} ft/s, gamma {self.gamma_deg:g} deg, h {self.h_ft:g} ft, "
            f"flaps {self.flaps}, {gear}"
        )


@dataclass(frozen=True)
class Trim:
    """The host's trimmed state at a :class:`FlightCondition`.

    Surface angles are in docs/conventions.md signs: elevator positive
    trailing edge down, aileron positive for a left rolling moment, rudder
    positive trailing edge left.

    Parameters
    ----------
    condition : FlightCondition
        What was asked for.
    aircraft : str
        JSBSim model name.
    alpha_deg, theta_deg, beta_deg, phi_deg : float
        Body angle of attack, pitch attitude, sideslip and bank at trim, deg.
    gamma_deg : float
        Achieved flight-path angle, deg.
    vt_fps : float
        Achieved true airspeed, ft/s.
    elevator_rad, aileron_rad, rudder_rad : float
        Trim surface positions, rad.
    throttle : float
        Throttle lever, 0..1 (both engines alike).
    thrust_lbf : float
        Total thrust, lbf.
    mass_slug, weight_lbf : float
        Mass and weight at the trim loading.
    flaps_deg : float
        Flap deflection, deg.
    gear_down : bool
        Landing gear extended.
    qbar_psf, rho_slug_ft3 : float
        Dynamic pressure and air density.
    cl : float
        Lift coefficient at trim.
    extra : dict
        Host-specific diagnostics (rpm, manifold pressure, ...).
    """

    condition: FlightCondition
    aircraft: str
    alpha_deg: float
    theta_deg: float
    beta_deg: float
    phi_deg: float
    gamma_deg: float
    vt_fps: float
    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    throttle: float
    thrust_lbf: float
    mass_slug: float
    weight_lbf: float
    flaps_deg: float
    gear_down: bool
    qbar_psf: float
    rho_slug_ft3: float
    cl: float
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready fields (the condition flattened under ``condition``)."""
        return asdict(self)
