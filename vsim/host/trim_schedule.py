"""The host's lateral trim over power and airspeed: what holds its wings level.

The B26 (and any JSBSim airplane with propellers turning one way) needs aileron and
rudder to fly wings level that change with power and speed: the propellers' torque
reaction rolls it against their rotation, the yaw follows, and the surfaces' power to
hold it grows with dynamic pressure. Trimmed at 206 ft/s, -3 deg (B26, approach flaps,
gear down) the aileron is -0.73 deg; at full climb power (throttle 0.83) -2.9 deg, at
idle descent (0.34) +0.08 deg. A pilot flying the host holds the difference with a
standing wheel. The model airplane the host is made to fly like has no such moment:
trimmed wings level at every power, it needs no wheel. :class:`LateralTrimSchedule`
is the host's trim surfaces measured by JSBSim's own trim over a grid of airspeeds and
flight-path angles (so of throttles), interpolated at any throttle and airspeed; the
lateral reference (:mod:`vsim.targets.lateral_reference`) feeds the model the pilot's
wheel and pedal less what holds the host's trim there, as the model airplane would have
been trimmed.
"""

from __future__ import annotations

import hashlib
import json
import logging
import re
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from vsim.core.errors import TrimError, VsimError
from vsim.core.paths import models_dir, user_cache_dir, write_quietly

log = logging.getLogger(__name__)

#: Airspeeds of the grid, as fractions of the condition's (an ILS pass flies 0.9-1.17)
VT_FRACTIONS = (0.85, 0.93, 1.0, 1.08, 1.17)
#: Flight-path angles of the grid, deg from the condition's: idle descent to full power,
#: a degree apart (the trim aileron bends with throttle where the propellers' governors
#: reach their stops; 2 deg apart, linear interpolation is off by 0.1 deg of aileron)
GAMMA_OFFSETS_DEG = tuple(float(d) for d in range(-4, 9))

T = TypeVar("T")


@dataclass(frozen=True)
class LateralTrimSchedule:
    """The host's wings-level trim surfaces over throttle and airspeed.

    Parameters
    ----------
    vt_fps : ndarray, shape (n_vt,)
        Airspeeds of the grid's rows, ascending, ft/s.
    throttle : ndarray, shape (n_vt, n_gamma)
        Trim throttle of each point, ascending along a row, 0..1.
    aileron_rad, rudder_rad : ndarray, shape (n_vt, n_gamma)
        Trim aileron and rudder there, rad (docs/conventions.md signs).
    """

    vt_fps: np.ndarray
    throttle: np.ndarray
    aileron_rad: np.ndarray
    rudder_rad: np.ndarray

    def surfaces(self, throttle: np.ndarray, vt_fps: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Trim aileron and rudder at each (throttle, airspeed), rad.

        Linear along each row's throttles, then across the rows' airspeeds; held at the
        grid's edges (a throttle past the climb trims keeps the last one's surfaces).

        Parameters
        ----------
        throttle : array_like, shape (n,)
            Throttle lever, 0..1.
        vt_fps : array_like, shape (n,)
            True airspeed, ft/s.

        Returns
        -------
        (aileron_rad, rudder_rad) : tuple of ndarray, shape (n,)
        """
        x = np.asarray(throttle, float).reshape(-1)
        v = np.asarray(vt_fps, float).reshape(-1)
        out = []
        for table in (self.aileron_rad, self.rudder_rad):
            rows = np.array([np.interp(x, self.throttle[i], table[i])
                             for i in range(self.vt_fps.size)])  # (n_vt, n)
            j = np.clip(np.searchsorted(self.vt_fps, v) - 1, 0, max(self.vt_fps.size - 2, 0))
            if self.vt_fps.size == 1:
                out.append(rows[0])
                continue
            v0, v1 = self.vt_fps[j], self.vt_fps[j + 1]
            f = np.clip((v - v0) / (v1 - v0), 0.0, 1.0)
            n = np.arange(x.size)
            out.append(rows[j, n] * (1.0 - f) + rows[j + 1, n] * f)
        return out[0], out[1]

    def as_json_dict(self) -> dict[str, Any]:
        """The grid as lists (for the run's metadata)."""
        return {"vt_fps": self.vt_fps.tolist(), "throttle": self.throttle.tolist(),
                "aileron_deg": np.degrees(self.aileron_rad).tolist(),
                "rudder_deg": np.degrees(self.rudder_rad).tolist()}


def lateral_trim_schedule(host: Any, cond: Any,
                          vt_fractions: tuple[float, ...] = VT_FRACTIONS,
                          gamma_offsets_deg: tuple[float, ...] = GAMMA_OFFSETS_DEG
                          ) -> LateralTrimSchedule:
    """Trim ``host`` over a grid about ``cond`` and keep its lateral trim surfaces.

    Each point is JSBSim's full trim (wings level, zero sideslip) at the condition's
    altitude, flaps and gear, at ``cond.vt_fps * f`` and ``cond.gamma_deg + d``; a point
    that does not trim (a throttle past its stop; JSBSim's trim also misses an odd
    point, the B26's at 222 ft/s, -3 deg) is left out of its row. The host is
    left trimmed at the grid's last point: trim it at the run's condition afterwards.

    Parameters
    ----------
    host : Host
        A JSBSim host (its ``trim``).
    cond : FlightCondition
        The run's condition.
    vt_fractions, gamma_offsets_deg : tuple of float
        The grid: airspeed fractions of ``cond.vt_fps``, flight-path offsets, deg.

    Returns
    -------
    LateralTrimSchedule

    Raises
    ------
    VsimError
        When fewer than two airspeeds trim at two points or more (an airspeed that
        does not is left out: the schedule then holds its neighbours' trim there).
    """
    vts, thr, ail, rud = [], [], [], []
    for f in vt_fractions:
        row = []
        for d in gamma_offsets_deg:
            try:
                tr = host.trim(replace(cond, vt_fps=cond.vt_fps * f,
                                       gamma_deg=cond.gamma_deg + d))
            except TrimError:  # out of throttle, or JSBSim's trim missing one point
                continue
            row.append((tr.throttle, tr.aileron_rad, tr.rudder_rad))
        if len(row) < 2:  # an airspeed the host cannot hold over the grid's paths
            continue
        row.sort()
        vts.append(cond.vt_fps * f)
        # rows of unequal length (a point that did not trim): pad with the row's last
        # point, which np.interp then holds (a repeated abscissa adds nothing)
        thr.append([r[0] for r in row])
        ail.append([r[1] for r in row])
        rud.append([r[2] for r in row])
    if len(vts) < 2:
        raise VsimError(f"lateral trim schedule: {len(vts)} of {len(vt_fractions)} airspeeds "
                        f"about {cond.vt_fps:.0f} ft/s trim at two flight paths or more; need 2")
    n = max(len(r) for r in thr)
    arr = [np.array([r + [r[-1]] * (n - len(r)) for r in table]) for table in (thr, ail, rud)]
    order = np.argsort(vts)
    return LateralTrimSchedule(np.asarray(vts)[order], arr[0][order], arr[1][order],
                               arr[2][order])


def run_trim_schedule(host: Any, cond: Any) -> LateralTrimSchedule:
    """The schedule a run's lateral match uses, measured on a host of its own, cached.

    JSBSim's trim starts from the state it finds: a host trimmed over the grid and then
    at the run's condition trims 1e-12 away from a fresh one, so the run's host is never
    the one the grid is trimmed on (a run gives the same bits whether its schedule was
    measured or read). The schedule is kept in ``<user cache>/trim_schedules``
    (:func:`measured_on_own_host`), so a campaign pays its 65 trims (about 2 s) once per
    host and condition.

    Parameters
    ----------
    host : Host
        The run's JSBSim host (only its aircraft, step and terrain are used).
    cond : FlightCondition
        The run's condition.
    """
    return measured_on_own_host(
        host, cond, "trim_schedules", ("schedule", VT_FRACTIONS, GAMMA_OFFSETS_DEG),
        lambda own: lateral_trim_schedule(own, cond), _schedule_to_json, _schedule_from_json)


def measured_on_own_host(host: Any, cond: Any, folder: str, what: tuple[Any, ...],
                         measure: Callable[[Any], T], to_json: Callable[[T], Any],
                         from_json: Callable[[Any], T], announce: bool = True) -> T:
    """A measurement of ``host``'s airplane at ``cond``, flown on a fresh host, cached.

    Read from ``<user cache>/folder/<digest>.json`` (:func:`host_digest` of the host,
    ``cond`` and ``what``) when it is there and whole; else ``measure(own)`` on a new
    host of the same aircraft, step and terrain, written back (:func:`write_quietly`).
    The run's own host is never touched: JSBSim's next trim or step depends on the
    state it is left in, to 1e-12. ``announce``: a miss says so at the info level (a
    measurement of seconds), else only in the debug log.
    """
    path = user_cache_dir() / folder / f"{host_digest(host, cond, *what)}.json"
    try:
        found = from_json(json.loads(path.read_text()))
        log.debug(f"{folder}: cache hit, {path}")
        return found
    except (OSError, ValueError, KeyError, TypeError):
        pass
    # a first run's silent tens of seconds otherwise (the trim schedule: 65 JSBSim trims)
    log.log(logging.INFO if announce else logging.DEBUG,
            f"{folder}: measuring {host.aircraft} at this condition on a host of its own, "
            f"once (cached in {path.parent})")
    t0 = time.perf_counter()
    result = measure(type(host)(host.aircraft, host.dt_s, host.terrain_ft))
    write_quietly(path, json.dumps(to_json(result)))
    log.debug(f"{folder}: cache miss, measured in {time.perf_counter() - t0:.1f} s, "
              f"written {path}")
    return result


def host_digest(host: Any, cond: Any, *what: Any) -> str:
    """A digest of what a host measurement depends on: host class, files, step, condition,
    code (a measurement is flown on a fresh host of ``host``'s own class).

    ``what`` names the measurement and its own settings (a grid), so that two kinds of
    measurement at one condition never share a key.
    """
    import jsbsim

    h = hashlib.sha256()
    kind = f"{type(host).__module__}.{type(host).__qualname__}"  # the class measured on
    h.update(json.dumps([kind, host.aircraft, host.dt_s, host.terrain_ft, asdict(cond),
                         *what, jsbsim.__version__],
                        sort_keys=True, default=str).encode())
    folder = models_dir() / "aircraft" / host.aircraft
    code = Path(__file__).parent
    for f in [*aircraft_files(folder), *sorted(code.glob("*.py"))]:
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:24]


def aircraft_files(folder: Path) -> list[Path]:
    """The XML files a JSBSim aircraft folder is read from: its own, and those its files
    name with ``file="..."`` outside it (B26-DLC's engines and propellers are the B26's,
    ``../../B26/Engines/...``), each once, sorted.

    A reference is looked for as JSBSim does, beside the aircraft file and in its
    ``Engines`` and ``Systems`` folders, with ``.xml`` added; one that resolves to no
    file (JSBSim's own, a stock aircraft's) adds nothing.
    """
    own = sorted(folder.rglob("*.xml"))
    found = {f.resolve() for f in own}
    named = []
    for f in own:
        for ref in re.findall(r'\bfile\s*=\s*"([^"]+)"', f.read_text(errors="replace")):
            for base in (folder, folder / "Engines", folder / "Systems"):
                for cand in (base / ref, base / f"{ref}.xml"):
                    if cand.is_file() and cand.resolve() not in found:
                        found.add(cand.resolve())
                        named.append(cand.resolve())
    return own + sorted(named)


def _schedule_to_json(schedule: LateralTrimSchedule) -> dict[str, Any]:
    """The schedule's arrays as exact lists (JSON writes a float's shortest repr)."""
    return {k: getattr(schedule, k).tolist()
            for k in ("vt_fps", "throttle", "aileron_rad", "rudder_rad")}


def _schedule_from_json(doc: dict[str, Any]) -> LateralTrimSchedule:
    """The schedule back from :func:`_schedule_to_json`'s dict."""
    return LateralTrimSchedule(*(np.asarray(doc[k], dtype=float)
                                 for k in ("vt_fps", "throttle", "aileron_rad", "rudder_rad")))
