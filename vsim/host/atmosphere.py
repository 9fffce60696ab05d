"""The air the host flies in: a steady wind and JSBSim's turbulence.

:class:`Atmosphere` is the part of :class:`vsim.host.jsbsim_host.Host` that sets them;
both take effect at the next trim or reset.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from vsim.core.errors import VsimError
from vsim.host import read_math

#: Turbulence severity names -> JSBSim's MIL-F-8785C probability-of-exceedance index
#: (FGWinds.h: 3 = light, 1e-2; 4 = moderate, 1e-3; 6 = severe, 1e-5).
TURBULENCE_SEVERITY: dict[str, int] = {"off": 0, "light": 3, "moderate": 4, "severe": 6}


class Atmosphere:
    """Wind and turbulence, a part of :class:`vsim.host.jsbsim_host.Host` (uses its nodes)."""

    def set_wind(self, north_fps: float = 0.0, east_fps: float = 0.0,
                 down_fps: float = 0.0) -> None:
        """Steady wind, ft/s: the velocity of the air (``north_fps`` > 0 blows toward north).

        Takes effect at the next :meth:`trim` or :meth:`reset`, which trim at the
        condition's airspeed and flight-path angle *relative to the air*: the airplane
        is trimmed in still air and the wind is then added to its ground velocity (a
        steady uniform wind changes nothing else).
        """
        self._wind = (float(north_fps), float(east_fps), float(down_fps))

    @property
    def wind_ned_fps(self) -> tuple[float, float, float]:
        """The steady wind :meth:`set_wind` gave (north, east, down), ft/s."""
        return self._wind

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

    @property
    def gusty(self) -> bool:
        """Whether the air moves other than steadily: turbulence is on."""
        return self._turbulence is not None and self._turbulence[0] > 0

    def gust(self) -> tuple[float, float, float]:
        """The gust the airplane feels now, as air-relative increments in body axes.

        JSBSim's total wind less the steady wind (:meth:`set_wind`): its turbulence and
        any discrete gust, the part of the air's motion that is not uniform and steady,
        turned into body axes, and its turbulence rotation rates. Signs are those of
        :mod:`vsim.sim.approach_linear`: the aerodynamics act on ``beta + v_g/V``,
        ``p + p_g``, ``r + r_g`` (JSBSim: ``velocities/p-aero-rad_sec = p - p_turb``,
        so ``p_g = -p_turb``; the air moving toward the right wing at ``w_y`` gives
        ``v_g = -w_y``).

        Returns
        -------
        (v_g_fps, p_g_rad_s, r_g_rad_s)
            Side gust, ft/s; roll and yaw gust rates, rad/s.
        """
        read = getattr(self, "_gust_side", None)
        if read is None:  # bound once: it is read every frame (and kept as bound)
            read = self._gust_side = self._bound_gust_side = _side_gust_reader(
                self._gust_getters())
        return read()

    def _gust_getters(self) -> tuple[Callable[[], float], ...]:
        """The winds', turbulence rates' and attitude's getters the gusts are read from."""
        nodes = getattr(self, "_gust_nodes", None)
        if nodes is None:
            nodes = self._gust_nodes = tuple(
                self._pm.get_node(path, True).get_double_value for path in (
                    "atmosphere/total-wind-north-fps", "atmosphere/total-wind-east-fps",
                    "atmosphere/total-wind-down-fps", "atmosphere/wind-north-fps",
                    "atmosphere/wind-east-fps", "atmosphere/wind-down-fps",
                    "atmosphere/p-turb-rad_sec", "atmosphere/r-turb-rad_sec",
                    "attitude/phi-rad", "attitude/theta-rad", "attitude/psi-rad"))
        return nodes

    def gust_longitudinal(self) -> tuple[float, float]:
        """The gust's air-relative increments along body x and z, ft/s.

        The same gust as :meth:`gust` (JSBSim's total wind less the steady wind, into
        body axes): the aerodynamics act on ``u + u_g`` and ``alpha + w_g/V``
        (the air moving toward the nose at ``w_x`` gives ``u_g = -w_x``; an updraft,
        air moving up the body z axis, raises the vane's alpha). The six_dof mode flies
        the analog computer's model in it (docs/six_dof.md).

        Returns
        -------
        (u_g_fps, w_g_fps)
        """
        tn, te, td, wn, we, wd, _p, _r, phi, theta, psi = (g() for g in self._gust_getters())
        dn, de, dd = tn - wn, te - we, td - wd
        cf, sf = math.cos(phi), math.sin(phi)
        ct_, st_ = math.cos(theta), math.sin(theta)
        cp, sp = math.cos(psi), math.sin(psi)
        w_x = ct_ * cp * dn + ct_ * sp * de - st_ * dd
        w_z = ((cf * st_ * cp + sf * sp) * dn + (cf * st_ * sp - sf * cp) * de
               + cf * ct_ * dd)
        return -w_x, -w_z


def _side_gust_reader(getters: tuple[Callable[[], float], ...]
                      ) -> Callable[[], tuple[float, float, float]]:
    """:meth:`Atmosphere.gust`'s body with its eleven getters bound as locals.

    Read every frame of a turbulent run: unpacked once here, the read took 0.59 us
    against 0.96 us with the getters called through a generator each time.
    """
    g_tn, g_te, g_td, g_wn, g_we, g_wd, g_p, g_r, g_phi, g_theta, g_psi = getters
    side_gust = read_math.side_gust

    def read() -> tuple[float, float, float]:
        return side_gust(g_tn(), g_te(), g_td(), g_wn(), g_we(), g_wd(), g_p(), g_r(),
                         g_phi(), g_theta(), g_psi())

    return read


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
