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

Each surface's feed-forward goes through a lead that inverts the host's servo on
that surface (``servo_tau_s``, :meth:`vsim.host.protocol.HostSlot.lateral_servos`;
:func:`vsim.vss.feedback_law.servo_lead`), as the pitch feedforward inverts the
elevator servo: the B26's 22 rad/s servos would add 45 ms to the roll.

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

from vsim.core.compiled import upcoming_draws
from vsim.core.errors import VsimError
from vsim.core.inceptors import PEDAL_MAX_IN, WHEEL_MAX_DEG
from vsim.core.units import RAD2DEG
from vsim.vss import feedback_law as fl
from vsim.vss.feedback_law import GAIN_NAMES, SIGNAL_NAMES, pedal_force_lb, wheel_force_lb
from vsim.vss.sensors import SENSED, SensorSpec, sensor_parameters

__all__ = [
    "GAIN_NAMES",
    "NOISE_BLOCK",
    "SEED_GAIN_NAMES",
    "SERVO_LEAD_TAU_F_STEPS",
    "SIGNAL_NAMES",
    "LateralGains",
    "ResponseFeedback",
    "pedal_force_lb",
    "wheel_force_lb",
]

#: rows of sensor noise drawn at a refill: the same sequence as one
#: ``standard_normal(3)`` per sample (the generator fills row by row), far cheaper
NOISE_BLOCK = 4096

#: The lag the compensated servos keep, in host steps: half a step, the least whose
#: Tustin lead has no negative (ringing) pole; servo and lead are then the two-step
#: average ``(x[k] + x[k-1]) / 2``, 4.2 ms of delay at 120 Hz (docs/lateral_vss.md)
SERVO_LEAD_TAU_F_STEPS = 0.5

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

    A thin wrapper of the compiled law (:mod:`vsim.vss.feedback_law`): it checks and
    packs its parameters and state into float64 arrays, draws the sensor noise, and
    names the logged signals; :meth:`frame` and :meth:`inner` are the compiled
    :func:`~vsim.vss.feedback_law.lat_frame` and :func:`~vsim.vss.feedback_law.lat_inner`
    the compiled loop calls too.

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
        Seed of the sensor noise (``numpy.random.default_rng``).
    aileron_lag : bool
        Whether CAL's aileron lag circuit is in the wheel path (it was in
        every evaluation and calibration flight).
    target : TargetModel, optional
        The lateral model the gains were designed to make the host fly like
        (:func:`vsim.vss.gain_design.target_model`); kept so that an open-loop run
        can be compared with it afterwards (:mod:`vsim.targets.lateral_reference`).
    servo_tau_s : (float, float)
        Time constants of the host's aileron and rudder servos, s (the host's
        :class:`vsim.host.protocol.LateralServos`); each surface's feed-forward goes
        through the lead that inverts its servo (:func:`vsim.vss.feedback_law.servo_lead`). 0: no
        servo, no lead (the default).
    servo_lead_tau_f_s : float, optional
        The lag the compensated servo keeps, s (default :data:`SERVO_LEAD_TAU_F_STEPS`
        host steps).
    input_delay_steps : int
        Host steps between a servo command and its first effect on the host's rates
        beyond a zero-order hold (the host's ``LateralServos.input_delay_steps``: 1 on a
        JSBSim host).
        With a lead on, the feed-forward is advanced by it plus ``servo_lead_tau_f_s``
        (:meth:`servo_advance_steps`).
    servo_rate_limit_rad_s : (float, float)
        The aileron and rudder servos' rate limits, rad/s (the host's
        ``LateralServos``; inf: none); the advance is capped at its steps of them.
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
        servo_tau_s: tuple[float, float] = (0.0, 0.0),
        servo_lead_tau_f_s: float | None = None,
        input_delay_steps: int = 0,
        servo_rate_limit_rad_s: tuple[float, float] = (math.inf, math.inf),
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
        self.servo_tau_s = (float(servo_tau_s[0]), float(servo_tau_s[1]))
        self.servo_lead_tau_f_s = (SERVO_LEAD_TAU_F_STEPS * self.dt_s
                                   if servo_lead_tau_f_s is None else float(servo_lead_tau_f_s))
        if input_delay_steps < 0:
            raise VsimError(f"lateral feedback: input_delay_steps {input_delay_steps}: "
                            "need a whole number of host steps >= 0")
        self.input_delay_steps = int(input_delay_steps)
        self.servo_rate_limit_rad_s = (float(servo_rate_limit_rad_s[0]),
                                       float(servo_rate_limit_rad_s[1]))
        #: the cached calibration's Table I comparison (vsim.vss.gains.cached_table_i)
        self.table_i: dict[str, Any] | None = None
        #: where the gains came from (the cache entry, or why they were designed)
        self.gains_source: str | None = None
        #: the cached gains' file, {"path", "sha256"} of its text (None: designed, not read)
        self.gains_file: dict[str, str] | None = None
        self._P = self._parameters()
        self.signals: dict[str, float] = {}
        self.reset()

    def _parameters(self) -> np.ndarray:
        """The compiled law's ``P`` (room for frames of one step; :meth:`frame` grows it)."""
        from vsim.targets.aileron_lag import AileronLag

        P = np.zeros(fl.LAT_P_SIZE)
        P[fl.LAT_P_K:fl.LAT_P_K + len(GAIN_NAMES)] = self.gains.as_array()
        P[fl.LAT_P_DA_MAX] = self.model_aileron_max_rad
        P[fl.LAT_P_DR_MAX] = self.model_rudder_max_rad
        P[fl.LAT_P_DT] = self.dt_s
        P[fl.LAT_P_AIL_TRIM] = self.aileron_trim_rad
        P[fl.LAT_P_RUD_TRIM] = self.rudder_trim_rad
        P[fl.LAT_P_AIL_LIM] = self.aileron_limit_rad
        P[fl.LAT_P_RUD_LIM] = self.rudder_limit_rad
        # checks dt_s > 0 too, which the lag's map needs
        P[fl.LAT_P_SEN:fl.LAT_P_USE_LAG] = sensor_parameters(self.sensor_spec, self.dt_s)
        P[fl.LAT_P_USE_LAG] = 1.0 if self.use_lag else 0.0
        lag = AileronLag(full_scale=self.model_aileron_max_rad)
        P[fl.LAT_P_LAG:fl.LAT_P_LAG_END] = lag.parameters(self.dt_s)
        for k, tau in enumerate(self.servo_tau_s):
            i = fl.LAT_P_LEAD + fl.LAT_P_LEAD_STRIDE * k
            P[i:i + 3] = fl.servo_lead(tau, self.servo_lead_tau_f_s, self.dt_s)
            n = self.servo_advance_steps(tau)
            P[i + 3] = n
            # no advance, no cap (0 x inf would be NaN)
            P[i + 4] = n * self.dt_s * self.servo_rate_limit_rad_s[k] if n > 0.0 else 0.0
        P[fl.LAT_P_N_IN] = 1
        return P

    def servo_advance_steps(self, tau_s: float) -> float:
        """The phase advance of a surface's feed-forward after its lead, host steps.

        What is left between the model command and the host's response once the lead
        has inverted the servo: the lag the lead keeps (``servo_lead_tau_f_s``, half a
        step: the two-step average) and the host's input delay (one step on JSBSim,
        whose ``Propagate`` integrates the accelerations of the step before the FCS
        moves the surface). 0 on a surface with no servo model (no lead).
        """
        if tau_s <= 0.0:
            return 0.0
        return self.input_delay_steps + self.servo_lead_tau_f_s / self.dt_s

    def reset(self) -> None:
        """Back to the engage state: lag at rest, sensors re-primed, noise restarted."""
        self._S = np.zeros(fl.LAT_S_ARR + 3 * int(self._P[fl.LAT_P_N_IN]))
        self._rng = np.random.default_rng(self.seed)
        # the noise block rows are taken from (S[LAT_S_CALL] the next); drawn when needed
        self._z = np.zeros((0, 3))
        self._sig = np.zeros(fl.LAT_N_SIG)
        # every key present from construction on (the runner sizes its columns from it)
        self.signals = dict.fromkeys(SIGNAL_NAMES, 0.0)

    def packed(self, n_steps_total: int, n_in: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The law now as the compiled loop's ``P``, ``S``, ``Z`` (the law is not changed).

        Parameters
        ----------
        n_steps_total : int
            How many :func:`~vsim.vss.feedback_law.lat_inner` calls ``Z`` must cover.
        n_in : int
            Most host steps per frame (room in ``S`` for the frame's arrays).
        """
        n_in = int(n_in)
        if n_in < 1:
            raise ValueError(f"pack_lateral: n_in = {n_in}: need >= 1")
        n_cur = int(self._S[fl.LAT_S_N_STEPS])
        if n_cur > n_in:
            raise ValueError(f"pack_lateral: the current frame has {n_cur} steps > n_in")
        P = self._P.copy()
        P[fl.LAT_P_N_IN] = n_in
        S = np.zeros(fl.LAT_S_ARR + 3 * n_in)
        used = fl.LAT_S_ARR + 3 * n_cur
        S[:used] = self._S[:used]
        S[fl.LAT_S_CALL] = 0.0  # Z starts at the next row
        Z = upcoming_draws(self._rng, self._z, int(self._S[fl.LAT_S_CALL]), NOISE_BLOCK,
                           int(n_steps_total))
        return P, S, Z

    def model_commands(self, wheel_deg: float, pedal_in: float) -> tuple[float, float]:
        """Model aileron (before the lag) and rudder commands for the inceptors, rad."""
        return fl.model_commands(float(wheel_deg), float(pedal_in), self.model_aileron_max_rad,
                                 self.model_rudder_max_rad)

    def replay_model_commands(self, wheel_deg: Sequence[float], pedal_in: Sequence[float],
                              n_steps: int) -> np.ndarray:
        """The model commands of every host step of a run, from its logged inceptors.

        What :meth:`frame` fed forward, replayed on a lag at rest (the state
        :meth:`reset` leaves): each frame's wheel and pedal held for
        ``n_steps`` host steps through the same wheel path.

        Parameters
        ----------
        wheel_deg, pedal_in : sequence of float
            The inceptors of each outer frame (the history's rows), deg and in.
        n_steps : int
            Host steps per frame.

        Returns
        -------
        ndarray, shape (len(wheel_deg) * n_steps, 2)
            Model aileron (after the lag) and rudder, rad, one row per host step.
        """
        wheel = np.ascontiguousarray(wheel_deg, dtype=float).reshape(-1)
        pedal = np.ascontiguousarray(pedal_in, dtype=float).reshape(-1)
        if wheel.shape != pedal.shape:
            raise ValueError(f"replay_model_commands: {wheel.size} wheel and {pedal.size} "
                             "pedal samples")
        return fl.replay_model_commands(wheel, pedal, int(n_steps), self._P)

    def inceptors_for_surfaces(self, d_aileron_rad: Any, d_rudder_rad: Any
                               ) -> tuple[np.ndarray, np.ndarray]:
        """The wheel and pedal whose feed-forward moves the host's surfaces by these.

        The law's steady state with the feedback signals at their engage values
        (wings level, no rates, the engage sideslip): host aileron ``Ga delta_a_m``,
        rudder ``Gr delta_r_m + Gr_a delta_a_m`` from trim; the aileron lag and the servo
        leads pass a steady command unchanged. Not clipped at the inceptors' stops.

        Parameters
        ----------
        d_aileron_rad, d_rudder_rad : array_like
            Host aileron and rudder from their trim, rad (docs/conventions.md signs).

        Returns
        -------
        (wheel_deg, pedal_in) : tuple of ndarray
        """
        g = self.gains
        da_m = np.asarray(d_aileron_rad, float) / g.ga
        dr_m = (np.asarray(d_rudder_rad, float) - g.gr_a * da_m) / g.gr
        return (-da_m / self.model_aileron_max_rad * WHEEL_MAX_DEG,
                -dr_m / self.model_rudder_max_rad * PEDAL_MAX_IN)

    def frame(self, inceptors: Any, n_steps: int) -> None:
        """Start an outer frame: the inceptors held for the next ``n_steps`` host steps.

        The wheel's path through CAL's aileron lag and the feed-forward terms
        depend on the inceptors only, so they are stepped here for the whole
        frame; :meth:`inner` adds the feedback of the sensed host each step.
        """
        if n_steps > self._P[fl.LAT_P_N_IN]:  # room for a longer frame; the state stays
            S = np.zeros(fl.LAT_S_ARR + 3 * int(n_steps))
            S[:fl.LAT_S_ARR] = self._S[:fl.LAT_S_ARR]
            self._S = S
            self._P[fl.LAT_P_N_IN] = n_steps
        fl.lat_frame(_inceptor(inceptors, "wheel_deg"), _inceptor(inceptors, "pedal_in"),
                     n_steps, self._P, self._S)

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]:
        """Host step ``j`` of the frame: sense, feed back, clip at the host's authority.

        Parameters
        ----------
        j : int
            Step within the frame (0 .. n_steps - 1 of :meth:`frame`).
        beta_rad, p_rad_s, r_rad_s : float
            The host's true sideslip (rad), roll and yaw rate (rad/s) now; the law
            applies its own sensor models.

        Returns
        -------
        (aileron_cmd_rad, rudder_cmd_rad)
            Absolute host servo commands, rad, docs/conventions.md signs.
        """
        S = self._S
        if S[fl.LAT_S_CALL] >= self._z.shape[0]:
            self._z = self._rng.standard_normal((NOISE_BLOCK, 3))
            S[fl.LAT_S_CALL] = 0.0
        out = fl.lat_inner(j, beta_rad, p_rad_s, r_rad_s, self._P, S, self._z, self._sig)
        if j == 0:  # the frame's logged sample
            self.signals = dict(zip(SIGNAL_NAMES, self._sig.tolist(), strict=True))
        return out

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
