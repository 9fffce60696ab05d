"""Lateral-directional response feedback: the law in the runner's lateral slot.

Seed 001, Section 3: the pilot's wheel and pedals move the host's aileron and
rudder directly through gearings, and the sensed airplane responses (vane
sideslip, roll and yaw rate gyros) are fed back through preset gains to the
same surfaces, so the host's characteristic equation takes the C-5A's lumped
constants. The eight gains of the brief (the seed lists six and says
"additional signals ... exist in the B-26"; roll rate feedback is the usual
one) plus an aileron-to-rudder crossfeed ``Gr_a`` that sets the yaw due to
aileron ("slightly adverse to zero in the simulation", seed 001 Sec. 3), so
the sideslip response to the wheel follows the model's (Figures 15-17):

    delta_a = Ga * delta_a_m + ka_beta*beta + ka_p*p + ka_r*r                 (host aileron)
    delta_r = Gr * delta_r_m + Gr_a * delta_a_m + kr_beta*beta + kr_p*p + kr_r*r  (host rudder)

``delta_a_m`` is the C-5A model's aileron command: the wheel scaled so full
wheel is the model's full aileron, passed through CAL's aileron lag circuit
(seed 001 Section 3, Figure 12). ``delta_r_m`` is the model's rudder command
from the pedals. ``Ga`` and ``Gr`` are the seed's delta_a/delta_AS and
delta_r/delta_RP gearings, kept dimensionless here (host surface rad per model
surface rad); :meth:`LateralGains.seed_gearings_deg_per_deg` gives them per
wheel degree / pedal inch as the seed names them.

Feel (seed 001 Section 3 and Section 5): wheel stops at +/-60 deg with 24 lb at
full throw (springs, linear: 0.4 lb/deg); pedals 82 lb/in (torsion bar).

Signs follow docs/conventions.md: right wheel rolls right, so it commands
*negative* delta_a (L_delta_a < 0); right pedal yaws nose right, so it commands
negative delta_r (N_delta_r < 0). Feedback acts on perturbations from the
values sensed at engage (the first :meth:`ResponseFeedback.step`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.inceptors import PEDAL_LB_PER_IN, PEDAL_MAX_IN, WHEEL_FULL_LB, WHEEL_MAX_DEG
from vsim.core.units import RAD2DEG
from vsim.vss.sensors import SENSED, LateralSensors, SensorSpec

GAIN_NAMES = ("ga", "ka_beta", "ka_p", "ka_r", "gr", "kr_beta", "kr_p", "kr_r", "gr_a")
#: the seed's names for the eight gains (Section 3 block diagram list)
SEED_GAIN_NAMES = {
    "ga": "delta_a/delta_AS",
    "ka_beta": "delta_a/beta",
    "ka_p": "delta_a/p",
    "ka_r": "delta_a/r",
    "gr": "delta_r/delta_RP",
    "kr_beta": "delta_r/beta",
    "kr_p": "delta_r/p",
    "kr_r": "delta_r/r",
    "gr_a": "delta_r/delta_AS",
}


#: the law's logged signals (TimeHistory names)
SIGNAL_NAMES = (
    "vss/delta_a_model_deg",
    "vss/delta_r_model_deg",
    "vss/aileron_ff_deg",
    "vss/aileron_fb_deg",
    "vss/rudder_ff_deg",
    "vss/rudder_fb_deg",
    "vss/beta_sensed_deg",
    "vss/p_sensed_deg_s",
    "vss/r_sensed_deg_s",
    "vss/aileron_saturated",
    "vss/rudder_saturated",
    "pilot/wheel_lb",
    "pilot/pedal_lb",
)


def wheel_force_lb(wheel_deg: float) -> float:
    """Wheel force for a wheel angle (linear spring), lb, right positive."""
    return WHEEL_FULL_LB / WHEEL_MAX_DEG * float(wheel_deg)


def pedal_force_lb(pedal_in: float) -> float:
    """Pedal force for a pedal displacement (torsion bar), lb, right positive."""
    return PEDAL_LB_PER_IN * float(pedal_in)


@dataclass(frozen=True)
class LateralGains:
    """The eight response-feedback gains.

    Parameters
    ----------
    ga : float
        delta_a/delta_AS: host aileron per model aileron command, rad/rad.
    ka_beta : float
        Host aileron per sideslip, rad/rad.
    ka_p, ka_r : float
        Host aileron per roll / yaw rate, rad/(rad/s) = s.
    gr : float
        delta_r/delta_RP: host rudder per model rudder command, rad/rad.
    kr_beta : float
        Host rudder per sideslip, rad/rad.
    kr_p, kr_r : float
        Host rudder per roll / yaw rate, s.
    gr_a : float
        delta_r/delta_AS: host rudder per model aileron command (the
        aileron-rudder crossfeed that sets the yaw due to aileron), rad/rad.
    """

    ga: float = 1.0
    ka_beta: float = 0.0
    ka_p: float = 0.0
    ka_r: float = 0.0
    gr: float = 1.0
    kr_beta: float = 0.0
    kr_p: float = 0.0
    kr_r: float = 0.0
    gr_a: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            if not math.isfinite(getattr(self, f.name)):
                raise VsimError(f"lateral gain {f.name} is not finite")

    def as_array(self) -> np.ndarray:
        """Gains in :data:`GAIN_NAMES` order."""
        return np.array([getattr(self, n) for n in GAIN_NAMES], dtype=float)

    @classmethod
    def from_array(cls, values: Sequence[float]) -> LateralGains:
        """Inverse of :meth:`as_array`."""
        if len(values) != len(GAIN_NAMES):
            raise VsimError(f"need {len(GAIN_NAMES)} lateral gains ({', '.join(GAIN_NAMES)})")
        return cls(**{n: float(v) for n, v in zip(GAIN_NAMES, values, strict=True)})

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], where: str) -> LateralGains:
        """Build from a table; unknown or missing names raise one-line errors."""
        unknown = set(data) - set(GAIN_NAMES)
        if unknown:
            raise VsimError(
                f"{where}: unknown lateral gain(s) {sorted(unknown)}; "
                f"allowed {', '.join(GAIN_NAMES)}"
            )
        missing = [n for n in GAIN_NAMES if n not in data and n != "gr_a"]
        if missing:
            raise VsimError(f"{where}: missing lateral gain(s) {', '.join(missing)}")
        return cls(**{n: float(data.get(n, 0.0)) for n in GAIN_NAMES})

    def as_dict(self) -> dict[str, float]:
        """Name -> value."""
        return asdict(self)

    def seed_gearings_deg_per_deg(
        self, model_aileron_max_rad: float, model_rudder_max_rad: float
    ) -> dict[str, float]:
        """Gearings as the seed names them.

        Host aileron deg per wheel deg, host rudder deg per pedal inch.
        """
        return {
            "delta_a/delta_AS_deg_per_deg": self.ga
            * model_aileron_max_rad
            * RAD2DEG
            / WHEEL_MAX_DEG,
            "delta_r/delta_RP_deg_per_in": self.gr * model_rudder_max_rad * RAD2DEG / PEDAL_MAX_IN,
        }


_IS_MAPPING: dict[type, bool] = {}  # per inceptor class: the Mapping check is slow per step


def _inceptor(inceptors: Any, name: str) -> float:
    kind = type(inceptors)
    is_map = _IS_MAPPING.get(kind)
    if is_map is None:
        is_map = _IS_MAPPING[kind] = isinstance(inceptors, Mapping)
    if is_map:
        return float(inceptors.get(name, 0.0))
    return float(getattr(inceptors, name, 0.0))


class ResponseFeedback:
    """The lateral response-feedback law (runner lateral-slot object).

    Parameters
    ----------
    gains : LateralGains
        The eight gains (from :mod:`vsim.analysis.calibration` or its cache).
    model_aileron_max_rad, model_rudder_max_rad : float
        Model surface for full wheel (60 deg) / full pedal (:data:`PEDAL_MAX_IN`), rad.
    dt_s : float
        Step of the host, s.
    measurement_names : sequence of str, optional
        Names of the entries of ``meas`` (default ``vsim.core.flight.MEASUREMENTS``).
    aileron_trim_rad, rudder_trim_rad : float
        Host surface trim positions the commands are added to, rad.
    aileron_limit_rad, rudder_limit_rad : float
        Host surface authority (the command is clipped to trim +/- this), rad.
    sensors : SensorSpec, optional
        Sensor lags and noise (default :class:`SensorSpec`).
    seed : int
        Seed of the sensor noise.
    aileron_lag : bool
        Whether CAL's aileron lag circuit is in the wheel path (it was in
        every evaluation and calibration flight).
    target : TargetModel, optional
        The lateral model the gains were designed to make the host fly like
        (:func:`vsim.vss.gain_design.target_model`); kept so that an open-loop run
        can be compared with it afterwards (:mod:`vsim.targets.lateral_reference`).
    """

    def __init__(
        self,
        gains: LateralGains,
        model_aileron_max_rad: float,
        model_rudder_max_rad: float,
        dt_s: float,
        measurement_names: Sequence[str] | None = None,
        aileron_trim_rad: float = 0.0,
        rudder_trim_rad: float = 0.0,
        aileron_limit_rad: float = math.inf,
        rudder_limit_rad: float = math.inf,
        sensors: SensorSpec | None = None,
        seed: int = 0,
        aileron_lag: bool = True,
        target: Any = None,
    ) -> None:
        if measurement_names is None:
            from vsim.core.flight import MEASUREMENTS

            measurement_names = MEASUREMENTS
        names = list(measurement_names)
        try:
            self._idx = [names.index(n) for n in SENSED]
        except ValueError as exc:
            raise VsimError(
                f"lateral feedback needs beta_rad, p_rad_s, r_rad_s among measurements ({exc})"
            ) from None
        self.gains = gains
        self._k = gains.as_array()
        self._kf = self._k.tolist()
        self.model_aileron_max_rad = float(model_aileron_max_rad)
        self.model_rudder_max_rad = float(model_rudder_max_rad)
        self.dt_s = float(dt_s)
        self.aileron_trim_rad = float(aileron_trim_rad)
        self.rudder_trim_rad = float(rudder_trim_rad)
        self.aileron_limit_rad = float(aileron_limit_rad)
        self.rudder_limit_rad = float(rudder_limit_rad)
        self.sensor_spec = sensors if sensors is not None else SensorSpec()
        self.seed = int(seed)
        self.use_lag = bool(aileron_lag)
        self.target = target
        #: the cached calibration's Table I comparison (vsim.vss.gains.cached_table_i)
        self.table_i: dict[str, Any] | None = None
        #: where the gains came from (the cache entry, or why they were designed)
        self.gains_source: str | None = None
        #: the cached gains' file, {"path", "sha256"} of its text (None: designed, not read)
        self.gains_file: dict[str, str] | None = None
        self.signals: dict[str, float] = {}
        self.reset()

    def reset(self) -> None:
        """Back to the engage state: lag at rest, sensors re-primed."""
        from vsim.targets.aileron_lag import AileronLag

        self._lag = AileronLag(full_scale=self.model_aileron_max_rad)
        self._sensors = LateralSensors(self.sensor_spec, self.dt_s, self.seed)
        self._ref: list[float] | None = None
        # every key present from construction on (the runner sizes its columns from it)
        self.signals = dict.fromkeys(SIGNAL_NAMES, 0.0)

    def model_commands(self, wheel_deg: float, pedal_in: float) -> tuple[float, float]:
        """Model aileron (before the lag) and rudder commands for the inceptors, rad."""
        # max(lo, min(hi, x)) without the calls (the same result, NaN included)
        wheel = wheel_deg if wheel_deg < WHEEL_MAX_DEG else WHEEL_MAX_DEG
        wheel = wheel if wheel > -WHEEL_MAX_DEG else -WHEEL_MAX_DEG
        pedal = pedal_in if pedal_in < PEDAL_MAX_IN else PEDAL_MAX_IN
        pedal = pedal if pedal > -PEDAL_MAX_IN else -PEDAL_MAX_IN
        return (
            -wheel / WHEEL_MAX_DEG * self.model_aileron_max_rad,
            -pedal / PEDAL_MAX_IN * self.model_rudder_max_rad,
        )

    def replay_model_commands(self, wheel_deg: Sequence[float], pedal_in: Sequence[float],
                              n_steps: int) -> np.ndarray:
        """The model commands of every host step of a run, from its logged inceptors.

        What :meth:`frame` fed forward, replayed on a lag at rest (the state
        :meth:`reset` leaves): each frame's wheel and pedal held for
        ``n_steps`` host steps through the same wheel path.

        Parameters
        ----------
        wheel_deg, pedal_in : sequence of float
            The inceptors of each outer frame (the history's rows).
        n_steps : int
            Host steps per frame.

        Returns
        -------
        ndarray, shape (len(wheel_deg) * n_steps, 2)
            Model aileron (after the lag) and rudder, rad, one row per host step.
        """
        from vsim.targets.aileron_lag import AileronLag

        lag = AileronLag(full_scale=self.model_aileron_max_rad)
        out = np.empty((len(wheel_deg), n_steps, 2))
        for k, (wheel, pedal) in enumerate(zip(wheel_deg, pedal_in, strict=True)):
            da_cmd, out[k, :, 1] = self.model_commands(float(wheel), float(pedal))
            out[k, :, 0] = self._model_aileron(lag, da_cmd, n_steps)
        return out.reshape(-1, 2)

    def _model_aileron(self, lag: Any, da_cmd: float, n_steps: int) -> list[float]:
        """The model aileron at each of ``n_steps`` host steps with ``da_cmd`` held.

        Through CAL's aileron lag when the law has it (advancing ``lag``), else the
        command itself.
        """
        if not self.use_lag:
            return [da_cmd] * n_steps
        dt = self.dt_s
        return [lag.step(da_cmd, dt) for _ in range(n_steps)]

    def frame(self, inceptors: Any, n_steps: int) -> None:
        """Start an outer frame: the inceptors held for the next ``n_steps`` host steps.

        The wheel's path through CAL's aileron lag and the feed-forward terms
        depend on the inceptors only, so they are stepped here for the whole
        frame; :meth:`inner` adds the feedback of the sensed host each step.
        """
        wheel_deg = _inceptor(inceptors, "wheel_deg")
        pedal_in = _inceptor(inceptors, "pedal_in")
        da_cmd, dr_m = self.model_commands(wheel_deg, pedal_in)
        da_m = self._model_aileron(self._lag, da_cmd, n_steps)
        k = self._kf
        self._da_m, self._dr_m = da_m, dr_m
        self._ff_a = [k[0] * a for a in da_m]
        self._ff_r = [k[4] * dr_m + k[8] * a for a in da_m]
        self._wheel_lb = wheel_force_lb(wheel_deg)
        self._pedal_lb = pedal_force_lb(pedal_in)

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]:
        """Host step ``j`` of the frame: sense, feed back, clip at the host's authority.

        Parameters
        ----------
        j : int
            Step within the frame (0 .. n_steps - 1 of :meth:`frame`).
        beta_rad, p_rad_s, r_rad_s : float
            The host's true sideslip, roll and yaw rate now; the law applies its
            own sensor models.

        Returns
        -------
        (aileron_cmd_rad, rudder_cmd_rad)
            Absolute host servo commands, docs/conventions.md signs.
        """
        sensed = self._sensors.step_floats(beta_rad, p_rad_s, r_rad_s)
        if self._ref is None:
            # engage reference without the first sample's noise: a noisy reference
            # would be a standing bias that drives the divergent spiral
            self._ref = self._sensors.clean.tolist()
        r = self._ref
        x0, x1, x2 = sensed[0] - r[0], sensed[1] - r[1], sensed[2] - r[2]
        k = self._kf  # plain floats: this runs every host step
        da_ff, dr_ff = self._ff_a[j], self._ff_r[j]
        da_fb = k[1] * x0 + k[2] * x1 + k[3] * x2
        dr_fb = k[5] * x0 + k[6] * x1 + k[7] * x2
        da = da_ff + da_fb
        dr = dr_ff + dr_fb
        a_lim, r_lim = self.aileron_limit_rad, self.rudder_limit_rad
        da_c = min(max(da, -a_lim), a_lim)
        dr_c = min(max(dr, -r_lim), r_lim)
        if j == 0:  # the frame's logged sample
            self.signals = {
                "vss/delta_a_model_deg": self._da_m[0] * RAD2DEG,
                "vss/delta_r_model_deg": self._dr_m * RAD2DEG,
                "vss/aileron_ff_deg": da_ff * RAD2DEG,
                "vss/aileron_fb_deg": da_fb * RAD2DEG,
                "vss/rudder_ff_deg": dr_ff * RAD2DEG,
                "vss/rudder_fb_deg": dr_fb * RAD2DEG,
                "vss/beta_sensed_deg": sensed[0] * RAD2DEG,
                "vss/p_sensed_deg_s": sensed[1] * RAD2DEG,
                "vss/r_sensed_deg_s": sensed[2] * RAD2DEG,
                "vss/aileron_saturated": float(abs(da) > a_lim),
                "vss/rudder_saturated": float(abs(dr) > r_lim),
                "pilot/wheel_lb": self._wheel_lb,
                "pilot/pedal_lb": self._pedal_lb,
            }
        return self.aileron_trim_rad + da_c, self.rudder_trim_rad + dr_c

    def step(self, meas: np.ndarray, inceptors: Any, t_s: float) -> tuple[float, float]:
        """One host step as a frame of one: :meth:`frame` then :meth:`inner`.

        Parameters
        ----------
        meas : mapping or ndarray
            Host measurements by name (the runner's ``obs``) or an array in
            ``measurement_names`` order; true values.
        inceptors : mapping or object
            ``wheel_deg`` (right positive) and ``pedal_in`` (right forward positive).
        t_s : float
            Time, s (unused; the slot's signature).

        Returns
        -------
        (aileron_cmd_rad, rudder_cmd_rad)
        """
        self.frame(inceptors, 1)
        if isinstance(meas, Mapping):
            true = [float(meas[n]) for n in SENSED]
        else:
            true = [float(meas[i]) for i in self._idx]
        return self.inner(0, *true)


def host_surface_limits(host: Any) -> tuple[float, float]:
    """Aileron and rudder authority of a host, rad (each way).

    In order: the host's own ``aileron_limit_rad`` / ``rudder_limit_rad``;
    the linear stand-in's ``surface_limit_rad``; a JSBSim host's
    ``surface_limits_rad`` (the smaller stop of each surface, probed at load);
    a native model's actuator ``clipto`` in its aircraft XML; else EST 20 deg
    aileron and 25 deg rudder.
    """
    a = getattr(host, "aileron_limit_rad", None)
    r = getattr(host, "rudder_limit_rad", None)
    if a is not None and r is not None:
        return float(a), float(r)
    ap = getattr(host, "ap", None)
    if ap is not None and hasattr(ap, "surface_limit_rad"):
        return float(ap.surface_limit_rad), float(ap.surface_limit_rad)
    limits = getattr(host, "surface_limits_rad", None)
    if limits:  # vsim.host.jsbsim_host.Host: name -> (min, max) rad, probed at load
        return (min(abs(v) for v in limits["aileron"]), min(abs(v) for v in limits["rudder"]))
    if getattr(host, "native", False):
        lim = _native_actuator_limits(str(host.aircraft))
        if lim is not None:
            return lim
    return math.radians(20.0), math.radians(25.0)


def _native_actuator_limits(aircraft: str) -> tuple[float, float] | None:
    """``clipto`` of fcs/aileron-pos-rad and fcs/rudder-pos-rad in a native host's XML."""
    import xml.etree.ElementTree as ET

    from vsim.host.model import find_aircraft

    folder, _ = find_aircraft(aircraft)
    path = folder / aircraft / f"{aircraft}.xml"
    if not path.is_file():
        return None
    root = ET.parse(path).getroot()
    out = {}
    for act in root.iter("actuator"):
        name = act.get("name", "")
        clip = act.find("clipto")
        if clip is not None and name in ("fcs/aileron-pos-rad", "fcs/rudder-pos-rad"):
            out[name] = min(abs(float(clip.findtext("min"))), abs(float(clip.findtext("max"))))
    if len(out) != 2:
        return None
    return out["fcs/aileron-pos-rad"], out["fcs/rudder-pos-rad"]
