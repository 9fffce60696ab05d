"""A fast closed loop for the ILS task: pilot + C-5A linear models + kinematics.

This is the loop the host (through the VSS) is made to follow, flown with
perfect following: the C-5A longitudinal and lateral linear models
(vsim.targets.longitudinal, vsim.targets.lateral) driven by the pilot's inceptors through
the feel gearing (vsim.vss.feel) and the aileron lag, plus flat-earth point-mass
kinematics for the position relative to the runway. A whole approach runs
in about a second, so the pilot and task logic can be tested without JSBSim.

Wind and turbulence (stated simplifications)
--------------------------------------------
- The steady wind adds to the ground velocity only (the models are
  air-relative perturbations about the trimmed approach).
- Turbulence is MIL-F-8785C low-altitude Dryden intensity and scale
  (sigma_w = 0.1 W20; sigma_u = sigma_v = sigma_w / (0.177 +
  0.000823 h)^0.4; L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, h in
  ft, 10..1000 ft; above 1000 ft the 1000-ft values), each component shaped
  by a first-order filter of time constant L/V (the Dryden forms' dominant
  pole). Gusts enter the models as air-relative offsets: the aerodynamic
  columns of the state matrices act on alpha + w_g/V, beta + v_g/V and
  dV + u_g; the gravity part of the speed equation's alpha column
  (+g, from gamma = theta - alpha) is not a gust force and is removed.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy.linalg import expm

from vsim.core.history import HistoryBuffer, TimeHistory
from vsim.core.run_meta import RunMeta
from vsim.core.units import DEG2RAD, G_SEED_FPS2, RAD2DEG
from vsim.task.ils import IlsGeometry
from vsim.task.pilot import PilotParams
from vsim.task.slot import ils_pilot
from vsim.task.spec import TaskSpec, WindSpec, start_state

#: longitudinal acceleration per unit throttle, ft/s^2 (EST: B-26 about 8,500 lbf
#: total thrust at 122 kt over 840 slug; the App. I "Note" applies host thrust/mass)
THROTTLE_ACCEL_FPS2 = 10.0
THROTTLE_TRIM = 0.45  # EST, only the increment matters in the linear loop
RUDDER_RAD_PER_IN = -5.0 * DEG2RAD  # EST: 5 deg of model rudder per inch, pedal right = nose right


def _zoh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    n, m = a.shape[0], b.shape[1]
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = a, b
    e = expm(big * dt)
    return e[:n, :n], e[:n, n:]


def dryden_sigma_scale(h_ft: float, w20_fps: float) -> tuple[float, float, float, float]:
    """(sigma_u, sigma_w, L_u, L_w) of MIL-F-8785C low-altitude turbulence (ft/s, ft)."""
    h = min(max(h_ft, 10.0), 1000.0)
    sw = 0.1 * w20_fps
    k = 0.177 + 0.000823 * h
    return sw / k**0.4, sw, h / k**1.2, h


@dataclass
class _Gusts:
    rng: np.random.Generator
    w20_fps: float
    dt_s: float
    u: float = 0.0
    v: float = 0.0
    w: float = 0.0

    def step(self, h_ft: float, v_fps: float) -> tuple[float, float, float]:
        if self.w20_fps <= 0:
            return 0.0, 0.0, 0.0
        su, sw, lu, lw = dryden_sigma_scale(h_ft, self.w20_fps)
        out = []
        for name, sigma, scale in (("u", su, lu), ("v", su, lu), ("w", sw, lw)):
            a = math.exp(-self.dt_s * v_fps / scale)
            x = getattr(self, name)
            x = a * x + sigma * math.sqrt(1.0 - a * a) * self.rng.standard_normal()
            setattr(self, name, x)
            out.append(x)
        return out[0], out[1], out[2]


@dataclass
class _Plants:
    """The C-5A models discretized at the loop's step, gust inputs appended (ZOH).

    The gust columns are the aerodynamic columns of A: ``dV`` and ``alpha`` for the
    longitudinal model (less gravity's share of dV/dalpha, since gamma = theta - alpha),
    ``beta`` for the lateral one.
    """

    long_sys: Any
    lat_sys: Any
    phi_l: np.ndarray
    gam_l: np.ndarray
    phi_y: np.ndarray
    gam_y: np.ndarray
    c_nz: np.ndarray
    d_nz: np.ndarray

    @classmethod
    def build(cls, long_sys: Any, lat_sys: Any, dt_s: float) -> _Plants:
        al, bl = np.asarray(long_sys.A), np.asarray(long_sys.B)
        iv, ia = long_sys.find_state("dV_fps"), long_sys.find_state("alpha_rad")
        gust_l = al[:, [iv, ia]].copy()
        gust_l[iv, 1] -= G_SEED_FPS2  # gravity's share of dV/dalpha (gamma = theta - alpha)
        phi_l, gam_l = _zoh(al, np.hstack([bl, gust_l]), dt_s)
        alat, blat = np.asarray(lat_sys.A), np.asarray(lat_sys.B)
        gust_y = alat[:, [lat_sys.find_state("beta_rad")]]
        phi_y, gam_y = _zoh(alat, np.hstack([blat, gust_y]), dt_s)
        inz = long_sys.find_output("n_z_g")
        return cls(long_sys, lat_sys, phi_l, gam_l, phi_y, gam_y,
                   np.asarray(long_sys.C)[inz], np.asarray(long_sys.D)[inz])

    def index(self, name: str) -> int:
        """A state's index, longitudinal or lateral."""
        sys = self.long_sys if name in self.long_sys.state_labels else self.lat_sys
        return sys.find_state(name)


#: The fast loop's logged signals, in its rows' order.
_NAMES = [
    "model/theta_deg", "model/q_deg_s", "model/alpha_deg", "model/n_z_g", "model/vt_fps",
    "model/gamma_deg", "model/h_dot_fps", "model/beta_deg", "model/p_deg_s",
    "model/r_deg_s", "model/phi_deg",
    "host/theta_deg", "host/phi_deg", "host/vt_fps", "host/h_dot_fps", "host/n_z_g",
    "world/north_ft", "world/east_ft", "world/h_ft", "world/psi_deg",
    "pilot/stick_in", "pilot/stick_lb", "pilot/wheel_deg", "pilot/pedal_in",
    "pilot/throttle", "pilot/theta_cmd_deg", "pilot/phi_cmd_deg", "pilot/h_dot_cmd_fps",
    "surfaces/aileron_deg",
    "gust/u_fps", "gust/v_fps", "gust/w_fps",
]
_ILS_KEYS = ("gs_dev_dots", "gs_dev_ft", "loc_dev_dots", "loc_dev_ft", "phase",
             "dist_to_threshold_ft", "height_ft", "groundspeed_fps", "track_deg", "vt_cmd_fps")


@dataclass
class _Flight:
    """The fast loop's state: the models' perturbations, the position and the gusts."""

    xl: np.ndarray
    xy: np.ndarray
    north_ft: float
    east_ft: float
    h_ft: float
    delta_a_rad: float = 0.0


def fly_linear(
    long_config: str = "F",
    lat_config: str = "T",
    geom: IlsGeometry | None = None,
    spec: TaskSpec | None = None,
    wind: WindSpec | None = None,
    params: PilotParams | None = None,
    seed: int = 1,
    dt_s: float = 0.05,
    duration_s: float = 420.0,
) -> TimeHistory:
    """Fly the ILS task with the pilot on the C-5A linear models.

    Returns
    -------
    TimeHistory
        Signals ``model/*`` (= ``host/*``: perfect following), ``world/*``,
        ``pilot/*``, ``ils/*``; the task's events; meta with the pilot's
        gains.
    """
    from vsim.targets import c5a
    from vsim.targets.aileron_lag import AileronLag
    from vsim.targets.lateral import c5a_lateral, delta_a_max_rad
    from vsim.targets.longitudinal import c5a_longitudinal
    from vsim.vss.feel import elevator_feel

    geom, spec, wind = geom or IlsGeometry(), spec or TaskSpec(), wind or WindSpec()
    params = params or PilotParams(seed=seed)
    lcfg = c5a.long_config(long_config)
    long_sys = c5a_longitudinal(lcfg)
    feel = elevator_feel(long_sys, lcfg.stick_travel_in_per_g, lcfg.stick_force_lb_per_g)
    ip = ils_pilot(geom, spec, params, long_sys, feel, lat_config, dt_s, THROTTLE_TRIM,
                   THROTTLE_ACCEL_FPS2, wind)
    plants = _Plants.build(long_sys, c5a_lateral(lat_config), dt_s)
    lag = AileronLag()
    st = start_state(geom, spec, wind)
    fl = _Flight(np.zeros(plants.phi_l.shape[0]), np.zeros(plants.phi_y.shape[0]),
                 st.north_ft, st.east_ft, st.h_ft)
    gusts = _Gusts(np.random.default_rng(seed),
                   wind.w20_fps if wind.turbulence != "none" else 0.0, dt_s)
    n_steps = int(round(duration_s / dt_s)) + 1
    buf = HistoryBuffer(_NAMES + [f"ils/{k}" for k in _ILS_KEYS], n_steps)
    ip.bind_events(buf.event)
    inc = None
    t = 0.0
    da_max = delta_a_max_rad()
    for k in range(n_steps):
        t = k * dt_s
        g = gusts.step(fl.h_ft - geom.runway_elevation_ft, spec.vt_ref_fps)
        meas, row, kin = _measure(fl, plants, st, spec, feel, inc, g)
        inc = ip.step(t, dict(meas, north_ft=fl.north_ft - st.north_ft,
                              east_ft=fl.east_ft - st.east_ft))
        buf.append(t, row + _pilot_row(inc, ip, fl, g))
        if ip.task.done:
            break
        fl.delta_a_rad = lag.step(-inc.wheel_deg / 60.0 * da_max, dt_s)
        _advance(fl, plants, kin, meas["h_dot_fps"], inc, feel, g, spec.vt_ref_fps, wind, dt_s)
    return buf.finish(_linear_meta(long_config, lat_config, seed, dt_s, t, ip, geom, spec),
                      complete=True)


def _measure(fl: _Flight, plants: _Plants, st: Any, spec: TaskSpec, feel: Any, inc: Any,
             gust: tuple[float, float, float]
             ) -> tuple[dict[str, float], list[float], tuple[float, float, float, float]]:
    """What the pilot sees (the air-relative beta, speed; theta absolute), the row's
    model and host part (perfect following: the host is the model), and the kinematics
    the position moves by (gamma rad, airspeed ft/s, psi rad, body beta rad)."""
    ug, vg, wg = gust
    v0 = spec.vt_ref_fps
    ix = plants.index
    dv, alpha = fl.xl[ix("dV_fps")], fl.xl[ix("alpha_rad")]
    dtheta, q = fl.xl[ix("theta_rad")], fl.xl[ix("q_rad_s")]
    beta, p, r = fl.xy[ix("beta_rad")], fl.xy[ix("p_rad_s")], fl.xy[ix("r_rad_s")]
    phi, dpsi = fl.xy[ix("phi_rad")], fl.xy[ix("psi_rad")]
    theta0 = 0.139 + st.gamma_deg * DEG2RAD
    gamma = st.gamma_deg * DEG2RAD + dtheta - alpha
    vt = v0 + dv
    psi = st.psi_deg * DEG2RAD + dpsi
    x_aero = fl.xl.copy()
    x_aero[ix("dV_fps")] += ug
    x_aero[ix("alpha_rad")] += wg / v0
    u_prev = 0.0 if inc is None else feel.model_elevator_rad(inc.stick_in)
    n_z = float(plants.c_nz @ x_aero + plants.d_nz[0] * u_prev)
    h_dot = vt * math.sin(gamma)
    meas = {
        "theta_rad": theta0 + dtheta, "q_rad_s": q, "phi_rad": phi, "psi_rad": psi,
        "beta_rad": beta + vg / v0, "p_rad_s": p, "r_rad_s": r, "vt_fps": vt + ug,
        "h_dot_fps": h_dot, "n_z_g": n_z, "north_ft": fl.north_ft, "east_ft": fl.east_ft,
        "h_ft": fl.h_ft,
    }
    row = [
        (theta0 + dtheta) * RAD2DEG, q * RAD2DEG, alpha * RAD2DEG, n_z, vt + ug,
        gamma * RAD2DEG, h_dot, beta * RAD2DEG, p * RAD2DEG, r * RAD2DEG, phi * RAD2DEG,
        (theta0 + dtheta) * RAD2DEG, phi * RAD2DEG, vt + ug, h_dot, n_z,
        fl.north_ft, fl.east_ft, fl.h_ft, psi * RAD2DEG,
    ]
    return meas, row, (gamma, vt, psi, beta)


def _pilot_row(inc: Any, ip: Any, fl: _Flight, gust: tuple[float, float, float]
               ) -> list[float]:
    """The row's pilot, surface, gust and task part."""
    sig = ip.pilot.signals
    return [
        inc.stick_in, inc.stick_lb, inc.wheel_deg, inc.pedal_in, inc.throttle,
        sig["theta_cmd_deg"], sig["phi_cmd_deg"], sig["h_dot_cmd_fps"],
        fl.delta_a_rad * RAD2DEG, *gust,
    ] + [ip.task.signals[k] for k in _ILS_KEYS]


def _advance(fl: _Flight, plants: _Plants, kin: tuple[float, float, float, float],
             h_dot_fps: float, inc: Any, feel: Any, gust: tuple[float, float, float],
             v0: float, wind: WindSpec, dt_s: float) -> None:
    """The models and the position one step on, the inceptors and gusts held."""
    ug, vg, wg = gust
    long_sys, lat_sys = plants.long_sys, plants.lat_sys
    u_long = np.array([0.0, 0.0, ug, wg / v0])
    u_long[long_sys.find_input("delta_e_rad")] = feel.model_elevator_rad(inc.stick_in)
    u_long[long_sys.find_input("thrust_accel_fps2")] = (
        (inc.throttle - THROTTLE_TRIM) * THROTTLE_ACCEL_FPS2)
    fl.xl = plants.phi_l @ fl.xl + plants.gam_l @ u_long
    u_lat = np.zeros(3)
    u_lat[lat_sys.find_input("delta_a_rad")] = fl.delta_a_rad
    u_lat[lat_sys.find_input("delta_r_rad")] = RUDDER_RAD_PER_IN * inc.pedal_in
    u_lat[2] = vg / v0
    fl.xy = plants.phi_y @ fl.xy + plants.gam_y @ u_lat
    wn_fps, we_fps, _ = wind.wind_ned_fps()
    gamma, vt, psi, beta = kin
    chi = psi + beta
    v_h = vt * math.cos(gamma)
    fl.north_ft += (v_h * math.cos(chi) + wn_fps) * dt_s
    fl.east_ft += (v_h * math.sin(chi) + we_fps) * dt_s
    fl.h_ft += h_dot_fps * dt_s


def _linear_meta(long_config: str, lat_config: str, seed: int, dt_s: float, t_s: float,
                 ip: Any, geom: IlsGeometry, spec: TaskSpec) -> RunMeta:
    """The fast loop's run metadata: the pilot's gains, the touchdown, the task."""
    gains = ip.gains
    return RunMeta(
        scenario="linear", long=long_config, lat=lat_config, aircraft="linear-c5a",
        seed=seed, dt_s=dt_s, duration_s=t_s,
        pilot={
            "pitch_gain_in_per_rad": gains.pitch.gain, "pitch_lead_s": gains.pitch.lead_s,
            "pitch_crossover_rad_s": gains.pitch.crossover_rad_s,
            "roll_gain_deg_per_rad": gains.roll.gain, "roll_lead_s": gains.roll.lead_s,
            "roll_crossover_rad_s": gains.roll.crossover_rad_s,
            "path_crossover_rad_s": gains.outer_gamma_rad_s,
            "track_crossover_rad_s": gains.outer_track_rad_s,
        },
        touchdown=ip.task.touchdown,
        ils=asdict(geom),
        task=asdict(spec),
    )


def fly_linear_scenario(scenario: object, duration_s: float | None = None,
                        dt_s: float = 0.05) -> TimeHistory:
    """:func:`fly_linear` with a loaded scenario's configurations, ILS, task, wind, seed."""
    from dataclasses import replace

    params = scenario.pilot_params or PilotParams()
    params = replace(params, seed=int(scenario.seed))
    th = fly_linear(
        scenario.long.config, scenario.lat.config, scenario.ils, scenario.task, scenario.wind,
        params, seed=int(scenario.seed), dt_s=dt_s,
        duration_s=duration_s if duration_s is not None else scenario.duration_s,
    )
    th.meta = replace(th.meta, scenario=None if scenario.path is None else str(scenario.path))
    return th
