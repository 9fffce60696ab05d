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
    from vsim.targets.lateral import c5a_lateral, delta_a_max_rad
    from vsim.targets.longitudinal import c5a_longitudinal
    from vsim.vss.feel import elevator_feel

    geom = geom or IlsGeometry()
    spec = spec or TaskSpec()
    wind = wind or WindSpec()
    params = params or PilotParams(seed=seed)
    lcfg = c5a.long_config(long_config)
    long_sys = c5a_longitudinal(lcfg)
    lat_sys = c5a_lateral(lat_config)
    feel = elevator_feel(long_sys, lcfg.stick_travel_in_per_g, lcfg.stick_force_lb_per_g)
    da_max = delta_a_max_rad()
    v0 = spec.vt_ref_fps
    ip = ils_pilot(geom, spec, params, long_sys, feel, lat_config, dt_s, THROTTLE_TRIM,
                   THROTTLE_ACCEL_FPS2, wind)
    gains, pilot, task = ip.gains, ip.pilot, ip.task

    # plants, discretized; gust inputs are the aerodynamic columns of A
    al, bl = np.asarray(long_sys.A), np.asarray(long_sys.B)
    iv, ia = long_sys.find_state("dV_fps"), long_sys.find_state("alpha_rad")
    ith, iq = long_sys.find_state("theta_rad"), long_sys.find_state("q_rad_s")
    gust_l = al[:, [iv, ia]].copy()
    gust_l[iv, 1] -= G_SEED_FPS2  # remove gravity's share of dV/dalpha (gamma = theta - alpha)
    phi_l, gam_l = _zoh(al, np.hstack([bl, gust_l]), dt_s)
    alat, blat = np.asarray(lat_sys.A), np.asarray(lat_sys.B)
    ib, ip_ = lat_sys.find_state("beta_rad"), lat_sys.find_state("p_rad_s")
    ir, iphi = lat_sys.find_state("r_rad_s"), lat_sys.find_state("phi_rad")
    ipsi = lat_sys.find_state("psi_rad")
    gust_y = alat[:, [ib]]
    phi_y, gam_y = _zoh(alat, np.hstack([blat, gust_y]), dt_s)
    ja, jr = lat_sys.find_input("delta_a_rad"), lat_sys.find_input("delta_r_rad")
    inz = long_sys.find_output("n_z_g")
    c_nz = np.asarray(long_sys.C)[inz]
    d_nz = np.asarray(long_sys.D)[inz]

    # aileron lag: the same second-order circuit, linear (vsim.targets.aileron_lag when present)
    try:
        from vsim.targets.aileron_lag import AileronLag

        lag = AileronLag()
        lag_step = lambda cmd: lag.step(cmd, dt_s)  # noqa: E731
    except ImportError:  # pragma: no cover - before vsim/targets/aileron_lag.py lands
        wn, z = 2.0 * math.pi * 2.23, 0.7
        a_lag = np.array([[0.0, 1.0], [-wn * wn, -2 * z * wn]])
        pa, ga = _zoh(a_lag, np.array([[0.0], [wn * wn]]), dt_s)
        xl = np.zeros(2)

        def lag_step(cmd: float) -> float:
            nonlocal xl
            xl = pa @ xl + ga[:, 0] * cmd
            return float(xl[0])

    st = start_state(geom, spec, wind)
    theta0 = lcfg_alpha0 = 0.139 + st.gamma_deg * DEG2RAD
    del lcfg_alpha0
    xl_state = np.zeros(al.shape[0])
    xy_state = np.zeros(alat.shape[0])
    north, east, h = st.north_ft, st.east_ft, st.h_ft
    psi0 = st.psi_deg * DEG2RAD
    wn_fps, we_fps, _ = wind.wind_ned_fps()
    rng = np.random.default_rng(seed)
    gusts = _Gusts(rng, wind.w20_fps if wind.turbulence != "none" else 0.0, dt_s)

    names = [
        "model/theta_deg", "model/q_deg_s", "model/alpha_deg", "model/n_z_g", "model/vt_fps",
        "model/gamma_deg", "model/h_dot_fps", "model/beta_deg", "model/p_deg_s",
        "model/r_deg_s", "model/phi_deg",
        "host/theta_deg", "host/phi_deg", "host/vt_fps", "host/h_dot_fps", "host/n_z_g",
        "world/north_ft", "world/east_ft", "world/h_ft", "world/psi_deg",
        "pilot/stick_in", "pilot/stick_lb", "pilot/wheel_deg", "pilot/pedal_in",
        "pilot/throttle", "pilot/theta_cmd_deg", "pilot/phi_cmd_deg", "pilot/h_dot_cmd_fps",
        "surfaces/aileron_deg",
        "gust/u_fps", "gust/v_fps", "gust/w_fps",
    ] + [f"ils/{k}" for k in ("gs_dev_dots", "gs_dev_ft", "loc_dev_dots", "loc_dev_ft", "phase",
                              "dist_to_threshold_ft", "height_ft", "groundspeed_fps",
                              "track_deg", "vt_cmd_fps")]
    n_steps = int(round(duration_s / dt_s)) + 1
    buf = HistoryBuffer(names, n_steps)
    ip.bind_events(buf.event)
    inc = None
    delta_a = 0.0
    t = 0.0
    for k in range(n_steps):
        t = k * dt_s
        ug, vg, wg = gusts.step(h - geom.runway_elevation_ft, v0)
        dv, alpha, dtheta, q = (xl_state[iv], xl_state[ia], xl_state[ith], xl_state[iq])
        beta, p, r, phi, dpsi = (xy_state[ib], xy_state[ip_], xy_state[ir], xy_state[iphi],
                                 xy_state[ipsi])
        gamma = st.gamma_deg * DEG2RAD + dtheta - alpha
        vt = v0 + dv
        psi = psi0 + dpsi
        x_aero = xl_state.copy()
        x_aero[iv] += ug
        x_aero[ia] += wg / v0
        u_prev = 0.0 if inc is None else feel.model_elevator_rad(inc.stick_in)
        n_z = float(c_nz @ x_aero + d_nz[0] * u_prev)
        h_dot = vt * math.sin(gamma)
        meas = {
            "theta_rad": theta0 + dtheta, "q_rad_s": q, "phi_rad": phi, "psi_rad": psi,
            "beta_rad": beta + vg / v0, "p_rad_s": p, "r_rad_s": r, "vt_fps": vt + ug,
            "h_dot_fps": h_dot, "n_z_g": n_z, "north_ft": north, "east_ft": east, "h_ft": h,
        }
        inc = ip.step(t, dict(meas, north_ft=north - st.north_ft, east_ft=east - st.east_ft))
        row = [
            (theta0 + dtheta) * RAD2DEG, q * RAD2DEG, alpha * RAD2DEG, n_z, vt + ug,
            gamma * RAD2DEG, h_dot, beta * RAD2DEG, p * RAD2DEG, r * RAD2DEG, phi * RAD2DEG,
            (theta0 + dtheta) * RAD2DEG, phi * RAD2DEG, vt + ug, h_dot, n_z,
            north, east, h, psi * RAD2DEG,
            inc.stick_in, inc.stick_lb, inc.wheel_deg, inc.pedal_in, inc.throttle,
            pilot.signals["theta_cmd_deg"], pilot.signals["phi_cmd_deg"],
            pilot.signals["h_dot_cmd_fps"],
            delta_a * RAD2DEG, ug, vg, wg,
        ] + [task.signals[k] for k in ("gs_dev_dots", "gs_dev_ft", "loc_dev_dots", "loc_dev_ft",
                                       "phase", "dist_to_threshold_ft", "height_ft",
                                       "groundspeed_fps", "track_deg", "vt_cmd_fps")]
        buf.append(t, row)
        if task.done:
            break
        # advance the plants one step
        delta_e = feel.model_elevator_rad(inc.stick_in)
        thrust = (inc.throttle - THROTTLE_TRIM) * THROTTLE_ACCEL_FPS2
        u_long = np.array([0.0, 0.0, ug, wg / v0])
        u_long[long_sys.find_input("delta_e_rad")] = delta_e
        u_long[long_sys.find_input("thrust_accel_fps2")] = thrust
        xl_state = phi_l @ xl_state + gam_l @ u_long
        delta_a = lag_step(-inc.wheel_deg / 60.0 * da_max)
        u_lat = np.zeros(3)
        u_lat[ja] = delta_a
        u_lat[jr] = RUDDER_RAD_PER_IN * inc.pedal_in
        u_lat[2] = vg / v0
        xy_state = phi_y @ xy_state + gam_y @ u_lat
        chi = psi + beta
        v_h = vt * math.cos(gamma)
        north += (v_h * math.cos(chi) + wn_fps) * dt_s
        east += (v_h * math.sin(chi) + we_fps) * dt_s
        h += h_dot * dt_s
    meta = RunMeta(
        scenario="linear", long=long_config, lat=lat_config, aircraft="linear-c5a",
        seed=seed, dt_s=dt_s, duration_s=t,
        pilot={
            "pitch_gain_in_per_rad": gains.pitch.gain, "pitch_lead_s": gains.pitch.lead_s,
            "pitch_crossover_rad_s": gains.pitch.crossover_rad_s,
            "roll_gain_deg_per_rad": gains.roll.gain, "roll_lead_s": gains.roll.lead_s,
            "roll_crossover_rad_s": gains.roll.crossover_rad_s,
            "path_crossover_rad_s": gains.outer_gamma_rad_s,
            "track_crossover_rad_s": gains.outer_track_rad_s,
        },
        touchdown=task.touchdown,
        ils=asdict(geom),
        task=asdict(spec),
    )
    return buf.finish(meta, complete=True)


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
