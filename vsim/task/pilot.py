"""A pilot model that flies the emulated C-5A through its inceptors only.

The pilot moves the stick (inches, aft positive), the wheel (degrees, right
positive, +/-60 deg stops), the pedals (inches, right pedal forward positive)
and the throttle (0..1), as docs/conventions.md defines them. He sees what a
pilot of CAL's B-26 saw: attitude, heading, airspeed, vertical speed, ILS
needles, radar height and the ball (sideslip), all taken from the HOST
airplane's measurements.

Structure (McRuer's multiloop pilot)
------------------------------------
- Inner loops: pitch attitude -> stick and bank angle -> wheel. Each has the
  human's effective time delay ``delay_s`` (0.25 s: McRuer, Graham, Krendel
  and Reisener, AFFDL-TR-65-15, 1965, and McRuer & Krendel, AGARD-AG-188,
  1974, give tau_e = 0.2-0.3 s for compensatory attitude tracking) and a
  first-order neuromuscular lag ``nm_lag_s`` (0.1 s, same sources' T_N),
  a pilot lead ``T_L`` and gain ``K``:
  ``Y_p = K (T_L s + 1) exp(-tau s) / (T_N s + 1)``, plus a slow trim
  integrator (the pilot re-trimming, time constant ``trim_tau_s``).
- Outer loops (task guidance, :func:`guidance`): glide-slope deviation ->
  vertical-speed command -> pitch attitude; localizer deviation -> track
  command -> bank angle; airspeed -> throttle; sideslip (the ball) -> pedals.

Adaptation to the configuration (crossover model)
-------------------------------------------------
A pilot adapts so that near crossover the open loop looks like
``omega_c exp(-tau s)/s`` (McRuer's crossover model). :func:`design_loop`
does that numerically for each inner loop of the configuration flown: it
tries the leads a pilot can generate (0..``max_lead_s``), and for each the
highest gain whose loop keeps ``phase_margin_deg`` and ``gain_margin_db``
(checked with the delay as a 3rd-order Pade approximant) with crossover not
above ``max_crossover_rad_s``; it keeps the lead giving the highest
crossover, preferring the smaller lead within 10 %. Generating lead costs
effective delay (``lead_delay_s_per_s``), as McRuer and Jex found. A sluggish
configuration (low short-period frequency, long roll time constant) cannot
be crossed over high without excessive lead, so it is flown with a lower
crossover and tracks worse; it is not flown unstable. Outer loops are set
by bandwidth separation (a factor ``loop_separation`` below the loop
inside), the usual multiloop rule of thumb (McRuer et al. 1965).

Remnant (what makes light, sensitive sticks worse)
--------------------------------------------------
Seed 001, Section 5: "At too low a stick force gradient, the pilot's body
motions, during turbulence, become definite control inputs ... with higher
forces, the pilot's inadvertent inputs result in smaller airplane
responses." The pilot's stick output therefore carries, all seeded:
a force remnant (``remnant_force_lb`` rms, band-limited to
``remnant_band_rad_s``) plus a biodynamic force ``biodynamic_lb_per_g``
times the host's normal acceleration, both turned into stick travel by the
configuration's spring (lb/in); and a position remnant
``remnant_stick_in`` rms. A force disturbance of F lb gives F/(lb/g) g and a
position one x in gives x/(in/g) g, so 60 lb/g and 2 in/g sticks suffer
more, as the pilots said. The wheel gets the same kind of force remnant.
All remnant levels are stated estimates (EST), not seed data.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from vsim.core.errors import ConfigError, DesignError
from vsim.core.flight import MEASUREMENTS
from vsim.core.inceptors import PEDAL_MAX_IN, WHEEL_MAX_DEG, Inceptors
from vsim.core.units import DEG2RAD, G_FPS2, KT2FPS, RAD2DEG
from vsim.task import pilot_law as law
from vsim.task.command import CMD_SIZE

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct


@dataclass(frozen=True)
class PilotParams:
    """The pilot's fixed human properties and habits.

    Parameters
    ----------
    delay_s : float
        Effective time delay, s (McRuer: 0.2-0.3 s).
    nm_lag_s : float
        Neuromuscular first-order lag, s (about 0.1 s).
    phase_margin_deg, gain_margin_db : float
        Margins the pilot keeps on each inner loop (crossover-model
        regression: about 30-50 deg).
    max_crossover_pitch_rad_s, max_crossover_roll_rad_s : float
        Highest crossover the pilot attempts in attitude tracking, rad/s.
    max_lead_s : float
        Largest lead time constant the pilot generates, s.
    crossover_per_omega_sp : float
        Highest pitch crossover he attempts, as a multiple of the short-period
        frequency (an airplane much slower than the loop he wants is flown
        more loosely, not forced: forcing it saturates the stick; EST).
    lead_delay_s_per_s : float
        Extra effective delay per second of lead generated, s/s. McRuer and
        Jex (IEEE Trans. HFE-8, 1967) report tau_e about 0.2 s on K/s
        dynamics, where no lead is needed, and about 0.33 s on K/s^2, where
        lead is: generating lead costs delay (and attention).
    loop_separation : float
        Ratio of an inner loop's crossover to the next outer loop's (McRuer
        et al. 1965 multiloop rule: 3-5; 4 keeps the path loop clear of the
        pitch loop even on a host that lifts twice as fast as the C-5A).
    trim_tau_s : float
        Time constant of the pilot's trimming integrator, s.
    max_pitch_per_path : float
        Largest pitch change per unit flight-path error the pilot makes
        (deg/deg). The path crossover is about this over the path lag
        T_theta2, so a host that lifts twice as fast as the C-5A (the B-26,
        seed 001 Sec. 2) flies it twice as high: 1 keeps that below half the
        pitch crossover of the best configurations (EST).
    max_bank_per_track : float
        Largest bank per unit track error he flies (deg/deg; EST, the
        instrument rule of thumb: bank no more than the heading change wanted).
    pedal_in_per_deg_beta : float
        Pedal he pushes per degree of sideslip (the ball), in/deg (EST).
    pedal_in_per_deg_wheel : float
        Pedal he leads with per degree of wheel, against adverse yaw (EST; seed
        001 Sec. 5: pilots "use the rudder a great deal").
    min_dutch_roll_zeta : float
        Dutch-roll damping his ball loop leaves the airplane he flies: where
        ``pedal_in_per_deg_beta``, through his delay, would damp it less, he
        lowers his pedal gain until it leaves this much (:func:`ball_gain`).
        MIL-F-8785C's Level 1 floor for Category C, 0.08.
    bank_rate_limit_deg_s : float
        How fast he moves his bank target when turning onto a track, deg/s
        (a transport pilot rolls in gently, 3-5 deg/s; EST). Not applied to
        a deliberate wing-down.
    bank_cmd_lag_s : float
        Smoothing of his bank target, s: he sets a bank and holds it rather
        than following every wiggle of the track error (EST).
    drift_tau_s : float
        Time constant of his drift (track minus heading) estimate, s. He
        flies heading, smooth on the gyro, corrected by the drift he has seen
        over the last tens of seconds: the track loop's fast feedback is
        heading, not the gusty ground track (EST).
    target_lag_s : float
        Smoothing of his own attitude targets before he leads them, s.
    airspeed_crossover_rad_s : float
        Crossover of his airspeed-on-throttle loop, rad/s (EST): 0.12, 3.4x below
        the path loop he closes with pitch (0.41 rad/s on configuration F, inside
        McRuer's 3-5 separation) and below the phugoid's 0.19 rad/s. The standard he
        flies to is the FAA airline transport pilot test's +/-5 kt on a precision
        approach (FAA-S-8081-5D, Area V Task C; as recalled, the excerpt found did
        not show the number; the instrument rating's ACS asks +/-10 kt). The earlier
        0.05 rad/s with a 2 kt deadband let the speed he sees sit 8-13 kt fast for
        70 s at the intercept altitude of the turbulent standard pass
        (docs/ils_task.md, "The speed loop").
    throttle_authority : float
        Largest lever movement from trim he makes on the approach (EST).
    throttle_rate_limit_per_s : float
        Fastest he moves the lever in the speed loop, full travel per s (EST).
    power_for_path : float
        Fraction of the power a path change needs (T/W change = flight-path
        change) that he sets with the pitch change, before the airspeed
        moves: "attitude plus power", the way a transport is flown onto and
        off a glide slope; half of it (the lever-to-thrust slope he assumes is
        uncertain), the speed loop finds the rest (EST). Three quarters of it, with
        the 0.12 rad/s speed loop, pulled the lever to its 0.3 from trim at the
        glide-slope push-over of the turbulent standard pass; half keeps it within
        0.22 (docs/ils_task.md, "The speed loop").
    hdot_cmd_rate_fps2 : float
        Fastest he changes the vertical speed he aims at, ft/s^2 (0.1 g):
        he pushes over onto the glide slope, he does not jab the stick (EST).
    airspeed_deadband_kt : float
        Airspeed error he leaves alone, kt: 1 kt, a fifth of the +/-5 kt he holds;
        the integral on the mean error still trims it out slowly (EST).
    vsi_lag_s, airspeed_lag_s : float
        Lags of the vertical-speed and airspeed he perceives, s (instrument
        lag and his reacting to the mean airspeed, not the gusts: 5 s
        attenuates the Dryden u-gust, scale L_u/V about 3-8 s below 1000 ft,
        by 2-3x; EST). Higher up it passes most of it: at 2,000 ft L_u is
        1,750 ft (8.5 s), and on the standard pass's first 40 s the 7.3 ft/s
        rms of ``u_g`` reads as 4.5 ft/s rms (docs/ils_task.md, "The early
        six_dof trips").
    bank_limit_deg : float
        Largest bank the pilot commands on the approach, deg.
    max_wheel_per_bank : float
        Largest wheel he puts in per degree of bank error, deg/deg (default no
        limit: the crossover model alone sets the roll gain). An airplane whose
        ailerons are weak against its dihedral is flown at a gain that keeps the
        wheel off its stops for the corrections he makes, at the price of a looser
        localizer: ``WHEEL_MAX_DEG / bank_limit_deg`` (4 deg/deg) is full wheel for
        the largest bank he asks. The crossover model's 12.9 deg/deg on the 747's
        table (4.8 deg/s at full wheel; 4 deg of gust sideslip takes full wheel to
        hold) saturated the wheel 62 % of the time, a bang-bang roll loop the bare
        airframe's 0.095 Dutch roll could not take (scenarios/b747_ils.toml; EST).
    intercept_angle_deg : float
        Largest track angle to the localizer he flies when intercepting, deg.
    remnant_force_lb, remnant_stick_in, biodynamic_lb_per_g,
    remnant_wheel_lb, remnant_band_rad_s : float
        Remnant levels (EST, see module docstring).
    seed : int
        Seed of the remnant generator.
    """

    delay_s: float = 0.25
    nm_lag_s: float = 0.1
    phase_margin_deg: float = 50.0
    gain_margin_db: float = 6.0
    max_crossover_pitch_rad_s: float = 2.5
    max_crossover_roll_rad_s: float = 2.5
    max_lead_s: float = 1.5
    crossover_per_omega_sp: float = 2.0
    lead_delay_s_per_s: float = 0.08
    loop_separation: float = 4.0
    trim_tau_s: float = 8.0
    max_pitch_per_path: float = 1.0
    max_bank_per_track: float = 1.0
    vsi_lag_s: float = 1.0
    pedal_in_per_deg_beta: float = 0.2
    pedal_in_per_deg_wheel: float = 0.02
    min_dutch_roll_zeta: float = 0.08
    bank_rate_limit_deg_s: float = 4.0
    bank_cmd_lag_s: float = 1.5
    drift_tau_s: float = 15.0
    target_lag_s: float = 0.1
    airspeed_crossover_rad_s: float = 0.12
    throttle_authority: float = 0.3
    throttle_rate_limit_per_s: float = 0.1
    power_for_path: float = 0.5
    hdot_cmd_rate_fps2: float = 3.0
    airspeed_deadband_kt: float = 1.0
    airspeed_lag_s: float = 5.0
    bank_limit_deg: float = 15.0
    max_wheel_per_bank: float = math.inf
    intercept_angle_deg: float = 30.0
    remnant_force_lb: float = 1.0
    remnant_stick_in: float = 0.03
    biodynamic_lb_per_g: float = 5.0
    remnant_wheel_lb: float = 0.5
    remnant_band_rad_s: float = 3.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0.0 <= self.delay_s <= 1.0:
            raise ConfigError(f"pilot: delay_s = {self.delay_s} outside 0..1 s")
        if not 0.0 <= self.nm_lag_s <= 1.0:
            raise ConfigError(f"pilot: nm_lag_s = {self.nm_lag_s} outside 0..1 s")
        # every other number is a magnitude (a gain, a time, a margin, a limit): >= 0,
        # and those the loop design divides by or searches up to: > 0
        positive = ("loop_separation", "trim_tau_s", "max_crossover_pitch_rad_s",
                    "max_crossover_roll_rad_s", "crossover_per_omega_sp")
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "seed" or isinstance(value, bool) or not isinstance(value, int | float):
                continue
            if f.name in positive and not value > 0:
                raise ConfigError(f"pilot: {f.name} = {value} must be > 0")
            if not value >= 0:
                raise ConfigError(f"pilot: {f.name} = {value} must be >= 0")


@dataclass(frozen=True)
class LoopDesign:
    """One pilot loop ``K (T_L s + 1) e^{-tau s} / (T_N s + 1)`` and what it achieves."""

    gain: float
    lead_s: float
    crossover_rad_s: float
    phase_margin_deg: float
    gain_margin_db: float


@dataclass(frozen=True)
class PilotGains:
    """All loop gains of the pilot for one configuration.

    Units: ``pitch.gain`` in of stick per rad of pitch error;
    ``roll.gain`` deg of wheel per rad of bank error; ``k_hdot`` rad of
    pitch per (ft/s) of vertical-speed error; ``k_h`` (ft/s) of vertical
    speed per ft of path deviation; ``k_track`` rad of bank per rad of track
    error; ``k_y`` rad of track per ft of lateral deviation (÷ speed folded
    in); ``k_v`` throttle per ft/s; ``k_beta`` in of pedal per rad of
    sideslip.
    """

    pitch: LoopDesign
    roll: LoopDesign
    k_hdot_rad_per_fps: float
    k_h_per_s: float
    k_track: float
    k_y_per_s: float
    k_v_per_fps: float
    ki_v_per_fps_s: float
    k_beta_in_per_rad: float
    outer_gamma_rad_s: float
    outer_track_rad_s: float
    throttle_per_fps2: float = 0.1


FrequencyResponse = Callable[[np.ndarray], np.ndarray]


def effective_delay_s(params: PilotParams, lead_s: float) -> float:
    """The pilot's effective delay when he generates ``lead_s`` of lead, s."""
    return params.delay_s + params.lead_delay_s_per_s * lead_s


def _pilot_tf(gain: float, lead_s: float, params: PilotParams) -> ct.TransferFunction:
    import control as ct

    tau = effective_delay_s(params, lead_s)
    num, den = ct.pade(tau, 3) if tau > 0 else ([1.0], [1.0])
    delay = ct.ss(ct.tf(num, den))
    return gain * ct.ss(ct.tf([lead_s, 1.0], [params.nm_lag_s, 1.0])) * delay


def _siso_response(plant: ct.LTI, w: np.ndarray) -> np.ndarray:
    """``plant(1j w)`` of a SISO system, complex, one value per frequency.

    A state-space plant is solved at every frequency in one batched solve:
    the same LAPACK solve per frequency that python-control's own fallback
    loops over (without slycot), the same numbers, about five times faster.
    """
    import control as ct

    if isinstance(plant, ct.StateSpace) and plant.nstates > 1:
        a, b, c, d = (np.asarray(m) for m in (plant.A, plant.B, plant.C, plant.D))
        s = 1j * w
        x = np.linalg.solve(s[:, None, None] * np.eye(a.shape[0]) - a,
                            np.broadcast_to(b.astype(complex), (len(w), *b.shape)))
        return (c @ x + d)[:, 0, 0]
    return np.asarray(plant(1j * w)).reshape(-1)


class _LoopResponse:
    """A loop's frequency response with its gain factored out, for a search over the gain.

    ``gain * resp`` for a positive gain has the phase of ``resp`` at every
    frequency, so the phase, its unwrapping and its -180 deg crossings are
    formed once; only the magnitude is formed for each gain searched.
    """

    def __init__(self, resp: np.ndarray, w: np.ndarray) -> None:
        self.w = w
        self.resp = resp
        self.phase_deg = np.unwrap(np.angle(resp)) * RAD2DEG
        ph = self.phase_deg
        self.cross = np.nonzero((ph[:-1] > -180.0) & (ph[1:] <= -180.0))[0].tolist()

    def margins(self, gain: float) -> tuple[float, float, float]:
        """(highest crossover rad/s, phase margin deg there, gain margin dB) of ``gain`` x it."""
        w, phase = self.w, self.phase_deg
        mag = np.abs(gain * self.resp)
        above = np.flatnonzero(mag >= 1.0)
        if not above.size:
            return 0.0, 180.0, math.inf
        k = int(above[-1])
        if k == len(w) - 1:
            return w[-1], -180.0, 0.0
        m0, m1 = mag[k], mag[k + 1]
        f = (0.0 - math.log(m0)) / (math.log(m1) - math.log(m0))
        wc = math.exp(math.log(w[k]) + f * (math.log(w[k + 1]) - math.log(w[k])))
        ph = phase[k] + f * (phase[k + 1] - phase[k])
        pm = 180.0 + ph
        # gain margin: |L| where the phase crosses -180 deg above crossover
        pm_wrapped = ((pm + 180.0) % 360.0) - 180.0
        gm = math.inf
        for i in self.cross:
            if w[i] >= wc * 0.999:
                gm = -20.0 * math.log10(max(mag[i], 1e-12))
                break
        return wc, pm_wrapped, gm


def design_loop(
    plant: ct.LTI,
    params: PilotParams,
    max_crossover_rad_s: float,
    leads_s: Sequence[float] | None = None,
    max_gain: float = math.inf,
) -> LoopDesign:
    """Crossover-model design of one inner loop around ``plant``.

    Parameters
    ----------
    plant : ct.LTI
        SISO response of the controlled attitude to the inceptor (rad per
        inch or per deg), including feel gearing and actuator lags.
    params : PilotParams
        Delay, lag, margins, lead limit.
    max_crossover_rad_s : float
        Highest crossover the pilot attempts.
    leads_s : sequence of float, optional
        Leads to try (default 0..max_lead_s in 0.25 s steps).
    max_gain : float, optional
        Highest gain the pilot uses (inceptor units per rad; default none). A gain
        the margins would allow above it is not searched, so a limit above the
        crossover model's gain leaves the design exactly as without it.

    Returns
    -------
    LoopDesign

    Raises
    ------
    DesignError
        If no positive gain gives a stable loop with the margins (names the
        plant's poles).
    """
    import control as ct

    if leads_s is None:
        leads_s = np.arange(0.0, params.max_lead_s + 1e-9, 0.25)
    w = np.logspace(-2.5, 1.5, 600)
    best: LoopDesign | None = None
    plant_resp = _siso_response(plant, w)
    for lead in leads_s:
        cand = _lead_design(plant, plant_resp, w, float(lead), params, max_crossover_rad_s,
                            max_gain)
        if cand is None:
            continue
        if best is None or cand.crossover_rad_s > 1.1 * best.crossover_rad_s:
            best = cand
    if best is None:
        raise DesignError(
            f"pilot: no stable attitude loop with {params.phase_margin_deg} deg phase margin "
            f"around a plant with poles {np.round(ct.poles(plant), 3)}"
        )
    return best


def _lead_design(plant: ct.LTI, plant_resp: np.ndarray, w: np.ndarray, lead: float,
                 params: PilotParams, max_crossover_rad_s: float, max_gain: float = math.inf
                 ) -> LoopDesign | None:
    """The highest-gain loop with one pilot lead (s) that keeps the margins (None: none does).

    Gains above ``max_gain`` count as infeasible.

    ``plant_resp`` is the plant's frequency response at ``w`` (rad/s).
    """
    import control as ct

    base = _pilot_tf(1.0, float(lead), params) * plant
    # margins on the exact delay; closed-loop stability on its Pade approximant
    tau = effective_delay_s(params, float(lead))
    base_resp = plant_resp * (1.0 + 1j * w * lead) * np.exp(-1j * w * tau) / (
        1.0 + 1j * w * params.nm_lag_s)

    # closed loop with unity feedback around gain * base, from its matrices:
    # A - k B (1 + k D)^-1 C (what ct.feedback forms, without the objects)
    ss_base = ct.ss(base)
    a, b = np.asarray(ss_base.A), np.asarray(ss_base.B)
    c, d = np.asarray(ss_base.C), float(np.asarray(ss_base.D).squeeze())
    bc = b @ c

    loop = _LoopResponse(base_resp, w)

    def ok(gain: float) -> tuple[bool, tuple[float, float, float]]:
        wc, pm, gm = loop.margins(gain)
        if (gain > max_gain or wc > max_crossover_rad_s or pm < params.phase_margin_deg
                or gm < params.gain_margin_db):
            return False, (wc, pm, gm)
        poles = np.linalg.eigvals(a - (gain / (1.0 + gain * d)) * bc)
        stable = bool(np.all(poles.real < 0))
        return stable, (wc, pm, gm)
    # unstable plants (the C-5A's divergent spiral) are stable only above
    # some gain: scan a log grid for the highest feasible gain, then refine
    grid = np.logspace(-4, 5, 46)
    feas = [ok(float(k))[0] for k in grid]
    if not any(feas):
        return None
    i = max(j for j, f in enumerate(feas) if f)
    lo = float(grid[i])
    hi = float(grid[i + 1]) if i + 1 < len(grid) else lo * 10.0
    for _ in range(25):
        mid = 0.5 * (lo + hi)
        if ok(mid)[0]:
            lo = mid
        else:
            hi = mid
    _, (wc, pm, gm) = ok(lo)
    return LoopDesign(lo, float(lead), wc, pm, gm)


def adapt_gains(
    theta_per_stick: ct.LTI,
    phi_per_wheel: ct.LTI,
    vt_fps: float,
    params: PilotParams,
    gamma_lag_s: float,
    throttle_accel_fps2: float,
    omega_sp_rad_s: float | None = None,
    beta_per_pedal: ct.LTI | None = None,
) -> PilotGains:
    """The pilot's gains for one configuration (crossover-model adaptation).

    Parameters
    ----------
    theta_per_stick : ct.LTI
        Pitch attitude (rad) per inch of stick of the EMULATED airplane.
    phi_per_wheel : ct.LTI
        Bank angle (rad) per deg of wheel, aileron lag included.
    vt_fps : float
        Approach airspeed, ft/s.
    params : PilotParams
    gamma_lag_s : float
        Flight-path lag behind pitch attitude (T_theta2 = 1/(-z_alpha)), s.
    throttle_accel_fps2 : float
        Longitudinal acceleration per unit throttle, ft/s^2.
    omega_sp_rad_s : float, optional
        Short-period frequency of the airplane flown; the pilot does not try to
        cross the pitch loop over above ``crossover_per_omega_sp`` times it.
    beta_per_pedal : ct.LTI, optional
        Sideslip (rad) per inch of pedal of the emulated airplane
        (:func:`emulated_ball_plant`); his pedal gain is then :func:`ball_gain`'s,
        else ``pedal_in_per_deg_beta`` as it is.
    """
    wc_pitch = params.max_crossover_pitch_rad_s
    if omega_sp_rad_s is not None:
        wc_pitch = min(wc_pitch, params.crossover_per_omega_sp * omega_sp_rad_s)
    pitch = design_loop(theta_per_stick, params, wc_pitch)
    # phi_per_wheel is rad per deg of wheel: the gain is deg of wheel per rad of bank
    roll = design_loop(phi_per_wheel, params, params.max_crossover_roll_rad_s,
                       max_gain=params.max_wheel_per_bank * RAD2DEG)
    sep = params.loop_separation
    # flight path: gamma/theta ~ 1/(T s + 1); a pitch change K*dgamma gives a
    # path crossover about K/T (for w > 1/T): pick it a separation below pitch.
    w_gamma = pitch.crossover_rad_s / sep
    # at most a degree of pitch per degree of path error: the host's own path
    # lag (the B-26 lifts twice as fast, seed 001 Sec. 2) must not close this
    # loop onto the pitch loop
    k_gamma = min(max(w_gamma * gamma_lag_s, 0.3), params.max_pitch_per_path)
    w_gamma = k_gamma / max(gamma_lag_s, 1e-3)
    w_gamma = min(w_gamma, pitch.crossover_rad_s / sep)
    k_h = w_gamma / sep
    # heading: chi/phi = (g/V)/s, crossover K_track g/V
    w_track = roll.crossover_rad_s / sep
    k_track = min(w_track * vt_fps / G_FPS2, params.max_bank_per_track)
    w_track = k_track * G_FPS2 / vt_fps
    k_y = w_track / sep
    # airspeed on throttle: dV/dthrottle ~ a/s
    w_v = params.airspeed_crossover_rad_s
    k_v = w_v / max(throttle_accel_fps2, 1e-6)
    return PilotGains(
        pitch=pitch,
        roll=roll,
        k_hdot_rad_per_fps=k_gamma / vt_fps,
        k_h_per_s=k_h,
        k_track=k_track,
        k_y_per_s=k_y,
        k_v_per_fps=k_v,
        ki_v_per_fps_s=k_v * w_v / 4.0,
        k_beta_in_per_rad=(params.pedal_in_per_deg_beta / DEG2RAD if beta_per_pedal is None
                           else ball_gain(beta_per_pedal, params)),
        throttle_per_fps2=1.0 / max(throttle_accel_fps2, 1e-6),
        outer_gamma_rad_s=w_gamma,
        outer_track_rad_s=w_track,
    )


def _ball_loop_zeta(beta_per_pedal: ct.StateSpace, k_in_per_rad: float,
                    params: PilotParams) -> float:
    """Damping of the Dutch roll with his ball loop ``pedal = k beta`` closed (delay, lag).

    The Dutch roll is the closed loop's complex pair nearest the airplane's own (the
    delay's Pade poles lie far from it).
    """
    import control as ct

    open_poles = np.linalg.eigvals(np.asarray(beta_per_pedal.A))
    dutch = open_poles[np.argmax(np.abs(open_poles.imag))]
    num, den = ct.pade(params.delay_s, 3) if params.delay_s > 0 else ([1.0], [1.0])
    hand = ct.ss(ct.tf(num, den) * ct.tf([1.0], [params.nm_lag_s, 1.0]))
    loop = ct.feedback(beta_per_pedal, k_in_per_rad * hand, sign=1)
    poles = np.linalg.eigvals(np.asarray(loop.A))
    pole = poles[np.argmin(np.abs(poles - dutch))]
    return float(-pole.real / abs(pole))


def ball_gain(beta_per_pedal: ct.StateSpace, params: PilotParams) -> float:
    """His pedal gain on the ball, in per rad of sideslip: his habit, or less.

    A pedal that follows the ball through his 0.25 s delay is a yaw stiffness that
    lags the sideslip, and a lagging stiffness takes damping from the Dutch roll:
    about ``k sin(omega_d tau) / (2 omega_d^2)``. On the C-5A (0.76 rad/s, zeta
    0.157) his 0.2 in/deg takes about 0.05 and he keeps it; on the Navion (2.4 rad/s:
    48 deg of his lag) it took 0.17 of its 0.205 and on the 747 0.056 of its 0.095,
    and the Dutch roll he kept exciting rolled them past what the wheel could hold.
    A pilot feels that and eases off the rudder: here the gain is lowered (bisection)
    until the closed loop keeps ``params.min_dutch_roll_zeta``; 0 when the airplane
    alone has less.
    """
    k_habit = params.pedal_in_per_deg_beta / DEG2RAD
    zeta_min = params.min_dutch_roll_zeta
    if k_habit <= 0.0 or _ball_loop_zeta(beta_per_pedal, k_habit, params) >= zeta_min:
        return k_habit
    if _ball_loop_zeta(beta_per_pedal, 0.0, params) < zeta_min:
        return 0.0
    lo, hi = 0.0, k_habit
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if _ball_loop_zeta(beta_per_pedal, mid, params) >= zeta_min:
            lo = mid
        else:
            hi = mid
    return lo


@dataclass
class Command:
    """What the pilot is trying to do this instant (set by the task).

    ``h_dot_cmd_fps`` vertical speed wanted; ``track_cmd_deg`` ground track
    wanted (None: use ``phi_cmd_deg``); ``phi_cmd_deg`` bank wanted (overrides
    the track loop when not None); ``vt_cmd_fps`` airspeed; ``wheel_deg``
    an open-loop wheel input (overrides the bank loop: wing-down and rapid
    pick-up); ``throttle`` open-loop throttle (flare), None = speed loop;
    ``pitch_bias_deg`` a deliberate pitch change on top of the path loop (the
    flare's round-out); ``path_gain_scale`` multiplies the vertical-speed
    gain (1: the ILS task flies the deviation in feet at a constant gain).
    """

    h_dot_cmd_fps: float
    vt_cmd_fps: float
    track_cmd_deg: float | None = None
    phi_cmd_deg: float | None = None
    wheel_deg: float | None = None
    throttle: float | None = None
    pitch_bias_deg: float = 0.0
    path_gain_scale: float = 1.0


class Pilot:
    """The pilot: inner attitude loops with delay, lag and remnant; outer loops.

    A thin wrapper of :func:`vsim.task.pilot_law.pilot_step`: it checks its inputs,
    packs the law's parameters ``P`` and state ``S`` (float64 arrays, layout in
    :mod:`vsim.task.pilot_law`) once, and steps them from Python; the compiled loop
    steps a copy of the same arrays (:func:`vsim.task.pilot_law.pack_pilot`).

    Parameters
    ----------
    gains : PilotGains
        From :func:`adapt_gains` for the configuration flown.
    params : PilotParams
    dt_s : float
        Step, s.
    stick_lb_per_in : float
        The configuration's stick spring (Table II F_ES/delta_ES), lb/in.
    throttle_trim : float
        Trim throttle, 0..1.
    stick_limits_in : (float, float)
        Forward (negative) and aft stick stops, in.
    """

    def __init__(
        self,
        gains: PilotGains,
        params: PilotParams,
        dt_s: float,
        stick_lb_per_in: float,
        throttle_trim: float,
        stick_limits_in: tuple[float, float] = (-6.0, 6.0),
    ) -> None:
        self.gains = gains
        self.params = params
        self.dt_s = dt_s
        self.stick_lb_per_in = stick_lb_per_in
        self.throttle_trim = throttle_trim
        self.stick_limits_in = stick_limits_in
        self.rng = np.random.default_rng(params.seed)
        #: the remnant block being used, row ``S[S_CALLS]`` next; none before the first step
        self.remnant_rows = np.zeros((0, 3))
        self.P, self.S = _pack(gains, params, dt_s, stick_lb_per_in, throttle_trim,
                               stick_limits_in)
        self.signals: dict[str, float] = dict.fromkeys(law.SIGNAL_KEYS, math.nan)
        self._meas = np.zeros(len(MEASUREMENTS))
        self._cmd = np.empty(CMD_SIZE)
        self._inc = np.empty(law.INC_SIZE)
        self._sig = np.empty(law.SIG_SIZE)

    def step(self, obs: Mapping[str, float], cmd: Command) -> Inceptors:
        """One pilot step.

        Parameters
        ----------
        obs : mapping
            What the pilot perceives (the host airplane's): ``theta_rad``,
            ``phi_rad``, ``vt_fps``, ``h_dot_fps``, and, 0 when absent, ``beta_rad``,
            ``q_rad_s``, ``p_rad_s`` (rad/s), ``n_z_g``; ``psi_rad`` (NaN when absent)
            and ``track_deg`` (the task's ground track, NaN before it has one; read
            only when the track loop flies).
        cmd : Command
            What the task asks for.
        """
        m = self._meas
        m[law.M_THETA] = obs["theta_rad"]
        m[law.M_PHI] = obs["phi_rad"]
        m[law.M_VT] = obs["vt_fps"]
        m[law.M_HDOT] = obs["h_dot_fps"]
        m[law.M_Q] = obs.get("q_rad_s", 0.0)
        m[law.M_P] = obs.get("p_rad_s", 0.0)
        m[law.M_BETA] = obs.get("beta_rad", 0.0)
        m[law.M_NZ] = obs.get("n_z_g", 0.0)
        m[law.M_PSI] = obs.get("psi_rad", math.nan)
        track_loop = cmd.phi_cmd_deg is None and cmd.track_cmd_deg is not None
        track_deg = float(obs["track_deg"]) if track_loop else math.nan
        if self.S[law.S_CALLS] >= len(self.remnant_rows):
            # the next block of the one stream the compiled loop also draws from
            self.remnant_rows = self.rng.standard_normal((law.REMNANT_BLOCK, 3))
            self.S[law.S_CALLS] = 0.0
        law.pilot_step(m, track_deg, law.command_array(cmd, self._cmd), self.P, self.S,
                       self.remnant_rows, self._inc, self._sig)
        self.signals = dict(zip(law.SIGNAL_KEYS, self._sig.tolist(), strict=True))
        return Inceptors(*self._inc.tolist())


def _pack(
    gains: PilotGains,
    params: PilotParams,
    dt_s: float,
    stick_lb_per_in: float,
    throttle_trim: float,
    stick_limits_in: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """``(P, S)`` of :func:`vsim.task.pilot_law.pilot_step` for a pilot at rest.

    Products the step would form every time (``rate * dt``, limits in rad) are
    formed here once; the state starts with NaN where the first step sets it from
    what the pilot sees (his perceived vertical speed and airspeed, his drift).
    """
    g, p, dt = gains, params, dt_s
    # pure delays in whole steps; generating lead costs delay (effective_delay_s)
    n_delay = (round(effective_delay_s(p, g.pitch.lead_s) / dt),
               round(effective_delay_s(p, g.roll.lead_s) / dt), round(p.delay_s / dt))
    n_delay = tuple(max(n, 0) for n in n_delay)
    offs = (law.S_BUF, law.S_BUF + n_delay[0], law.S_BUF + n_delay[0] + n_delay[1])
    P = np.zeros(law.P_SIZE)
    P[law.P_DT], P[law.P_DEG2RAD], P[law.P_RAD2DEG] = dt, DEG2RAD, RAD2DEG
    P[law.P_HDOT_STEP] = p.hdot_cmd_rate_fps2 * dt
    P[law.P_K_HDOT] = g.k_hdot_rad_per_fps
    P[law.P_THETA_INT_MIN], P[law.P_THETA_INT_MAX] = law.THETA_INT_MIN, law.THETA_INT_MAX
    P[law.P_DTHETA_MIN], P[law.P_DTHETA_MAX] = law.DTHETA_MIN, law.DTHETA_MAX
    lags = ((law.P_HDOT_SEEN_A, p.vsi_lag_s), (law.P_VT_SEEN_A, p.airspeed_lag_s),
            (law.P_THETA_TGT_A, p.target_lag_s), (law.P_PHI_TGT_A, p.target_lag_s),
            (law.P_DRIFT_A, p.drift_tau_s), (law.P_PHI_SMOOTH_A, p.bank_cmd_lag_s),
            (law.P_PEDAL_LAG_A, p.nm_lag_s),
            (law.P_THROTTLE_LAG_A, 1.0))  # EST: the lever moved over ~1 s
    for slot, tau in lags:
        P[slot] = law.lag_factor(tau, dt)
    channels = ((law.P_PITCH_GAIN, g.pitch, max(abs(s) for s in stick_limits_in), offs[0],
                 n_delay[0]),
                (law.P_ROLL_GAIN, g.roll, WHEEL_MAX_DEG, offs[1], n_delay[1]))
    for base, design, limit, off, n in channels:
        P[base:base + 9] = (design.gain, design.lead_s, limit, 1.0, dt, p.trim_tau_s,
                            law.lag_factor(p.nm_lag_s, dt), off, n)
    P[law.P_PEDAL_DL_OFF], P[law.P_PEDAL_DL_N] = offs[2], n_delay[2]
    # band-limited remnant: first-order filtered white noise scaled to unit rms
    noise_a = 1.0 - math.exp(-p.remnant_band_rad_s * dt)
    P[law.P_NOISE_A], P[law.P_NOISE_SCALE] = noise_a, math.sqrt((2.0 - noise_a) / noise_a)
    P[law.P_REM_FORCE], P[law.P_BIODYN] = p.remnant_force_lb, p.biodynamic_lb_per_g
    P[law.P_STICK_LB_PER_IN], P[law.P_REM_STICK] = stick_lb_per_in, p.remnant_stick_in
    P[law.P_STICK_LO], P[law.P_STICK_HI] = stick_limits_in
    P[law.P_REM_WHEEL], P[law.P_WHEEL_FORCE_PER_DEG] = p.remnant_wheel_lb, law.WHEEL_FORCE_PER_DEG
    P[law.P_WHEEL_MAX] = WHEEL_MAX_DEG
    P[law.P_K_TRACK] = g.k_track
    P[law.P_BANK_LIM] = p.bank_limit_deg * DEG2RAD
    P[law.P_BANK_STEP] = p.bank_rate_limit_deg_s * DEG2RAD * dt
    P[law.P_K_BETA], P[law.P_PEDAL_PER_WHEEL] = g.k_beta_in_per_rad, p.pedal_in_per_deg_wheel
    P[law.P_PEDAL_MAX] = PEDAL_MAX_IN
    P[law.P_V_INT_LIM] = p.throttle_authority / max(g.ki_v_per_fps_s, 1e-9)
    P[law.P_BAND] = p.airspeed_deadband_kt * KT2FPS
    P[law.P_K_V], P[law.P_KI_V] = g.k_v_per_fps, g.ki_v_per_fps_s
    P[law.P_PFP_G] = p.power_for_path * G_FPS2
    P[law.P_THR_PER_FPS2], P[law.P_THR_AUTH] = g.throttle_per_fps2, p.throttle_authority
    P[law.P_THR_TRIM] = throttle_trim
    P[law.P_THR_STEP] = p.throttle_rate_limit_per_s * dt

    S = np.zeros(law.S_BUF + sum(n_delay))
    # set by the first step from what he sees: his vertical speed, airspeed and
    # attitude, the trim's vertical speed; the drift by the first ground track
    for slot in (law.S_HDOT_SEEN_Y, law.S_VT_SEEN_Y, law.S_THETA_TGT_Y, law.S_DRIFT_Y,
                 law.S_HDOT_TRIM):
        S[slot] = math.nan
    S[law.S_THROTTLE_LAG_Y] = S[law.S_THROTTLE_CMD] = throttle_trim
    return P, S


def with_seed(params: PilotParams, seed: int) -> PilotParams:
    """``params`` with another remnant seed."""
    return replace(params, seed=int(seed))


def aileron_lag_tf(f_n_cps: float = 2.23, zeta: float = 0.7) -> ct.TransferFunction:
    """Linear part of CAL's aileron lag circuit (seed 001 Sec. 3: 2.23 cps, zeta 0.7)."""
    import control as ct

    wn = 2.0 * math.pi * f_n_cps
    return ct.tf([wn * wn], [1.0, 2.0 * zeta * wn, wn * wn])


def emulated_plants(
    long_sys: ct.StateSpace,
    lat_sys: ct.StateSpace,
    stick_rad_per_in: float,
    delta_a_max_rad: float,
) -> tuple[ct.LTI, ct.LTI, float]:
    """What the pilot flies: theta per stick inch, phi per wheel degree, path lag.

    Parameters
    ----------
    long_sys, lat_sys : ct.StateSpace
        The C-5A models (vsim.targets.longitudinal / vsim.targets.lateral naming).
    stick_rad_per_in : float
        Model elevator per inch of stick (vsim.vss.feel, negative).
    delta_a_max_rad : float
        Model aileron at full wheel (60 deg), rad; aileron positive rolls left,
        wheel positive rolls right, so the gearing is negative.

    Returns
    -------
    theta_per_stick, phi_per_wheel, gamma_lag_s
        ``gamma_lag_s`` is T_theta2 = -1 / A[alpha, alpha] (flight path
        lags pitch attitude by it).
    """
    import control as ct

    it = long_sys.find_output("theta_rad")
    je = long_sys.find_input("delta_e_rad")
    theta = ct.ss(long_sys.A, long_sys.B[:, [je]], long_sys.C[[it], :], long_sys.D[[it], [je]])
    # (the short-period frequency for adapt_gains: vsim.core.modes.longitudinal_modes)
    ip = lat_sys.find_output("phi_rad")
    ja = lat_sys.find_input("delta_a_rad")
    # heading integrates the others and feeds nothing back: drop it (its pole
    # at the origin would only be cancelled numerically)
    keep = [i for i, n in enumerate(lat_sys.state_labels) if n != "psi_rad"]
    a_lat = np.asarray(lat_sys.A)[np.ix_(keep, keep)]
    phi = ct.ss(a_lat, np.asarray(lat_sys.B)[keep][:, [ja]],
                np.asarray(lat_sys.C)[[ip]][:, keep], np.asarray(lat_sys.D)[[ip]][:, [ja]])
    ia = long_sys.find_state("alpha_rad")
    a_aa = float(np.asarray(long_sys.A)[ia, ia])
    gamma_lag_s = -1.0 / a_aa if a_aa < 0 else 3.0
    wheel_gear = -delta_a_max_rad / WHEEL_MAX_DEG
    return (theta * stick_rad_per_in, phi * wheel_gear * ct.ss(aileron_lag_tf()),
            gamma_lag_s)


def emulated_ball_plant(lat_sys: ct.StateSpace, delta_r_max_rad: float) -> ct.StateSpace:
    """Sideslip (rad) per inch of pedal of the lateral model, heading dropped.

    Full pedal (``PEDAL_MAX_IN``) is ``delta_r_max_rad`` of model rudder, right pedal
    negative rudder (vsim.vss.feedback_law.model_commands).
    """
    import control as ct

    keep = [i for i, n in enumerate(lat_sys.state_labels) if n != "psi_rad"]
    ib = lat_sys.find_output("beta_rad")
    jr = lat_sys.find_input("delta_r_rad")
    a = np.asarray(lat_sys.A)[np.ix_(keep, keep)]
    b = np.asarray(lat_sys.B)[keep][:, [jr]] * (-delta_r_max_rad / PEDAL_MAX_IN)
    c = np.asarray(lat_sys.C)[[ib]][:, keep]
    return ct.ss(a, b, c, np.asarray(lat_sys.D)[[ib]][:, [jr]] * (-delta_r_max_rad / PEDAL_MAX_IN))
