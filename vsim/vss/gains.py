"""The lateral gains files: the shipped ``models/gains/<host>.toml`` and the user's.

A run reads a configuration's entry from the user's file first
(:func:`vsim.core.paths.user_gains_dir`), then the shipped one; ``vsim calibrate``
writes the user's (:func:`vsim.analysis.calibration.save_cached`). Shipped data is
read-only at run time. The entry's inputs say which flight condition, step and
sensors it was calibrated for (:func:`cache_mismatch`).
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vsim.core.errors import ConfigError, VsimError
from vsim.vss.feedback import LateralGains
from vsim.vss.sensors import SensorSpec


def shipped_gains_file(host: str) -> Path:
    """``models/gains/<host>.toml``: the calibrations shipped with vsim (read-only at run time)."""
    from vsim.core.paths import models_dir

    return models_dir() / "gains" / f"{host}.toml"


def user_gains_file(host: str) -> Path:
    """``<user gains folder>/<host>.toml`` (:func:`vsim.core.paths.user_gains_dir`): where
    ``vsim calibrate`` writes by default and where a run looks first."""
    from vsim.core.paths import user_gains_dir

    return user_gains_dir() / f"{host}.toml"


@dataclass(frozen=True)
class GainsSource:
    """Where one configuration's cached entry was read: the file and its text's sha256."""

    path: Path
    sha256: str

    def as_dict(self) -> dict[str, str]:
        return {"path": str(self.path), "sha256": self.sha256}


def _lookup(host: str, config: str) -> tuple[GainsSource, dict[str, Any]] | None:
    """The first of the user's and the shipped gains files with ``[config.<config>]``."""
    import hashlib
    import tomllib

    for path in (user_gains_file(host), shipped_gains_file(host)):
        if not path.is_file():
            continue
        text = path.read_text(encoding="utf-8")
        try:
            data = _parsed_gains(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc})") from None
        entry = data.get("config", {}).get(config)
        if entry is not None:
            return GainsSource(path, hashlib.sha256(text.encode("utf-8")).hexdigest()), entry
    return None


def gains_source(host: str, config: str) -> GainsSource | None:
    """The gains file a run of ``config`` on ``host`` reads, or None when neither has it."""
    found = _lookup(host, config)
    return None if found is None else found[0]


def gains_file(host: str, config: str | None = None) -> Path:
    """The gains file read for ``host`` (and ``config``): the user's calibration first.

    With ``config``: the first of :func:`user_gains_file`, :func:`shipped_gains_file`
    holding that entry; without it (or when neither does), the user's file if it
    exists, else the shipped one.
    """
    found = _lookup(host, config) if config is not None else None
    if found is not None:
        return found[0].path
    user = user_gains_file(host)
    return user if user.is_file() else shipped_gains_file(host)


def cached_entry(host: str, config: str) -> dict[str, Any] | None:
    """One configuration's entry (gains, inputs, modes) of the host's gains, or None.

    Looked up in the user's gains file, then the shipped one (:func:`gains_file`).
    A run's lateral-law factory asks for it three times (the condition check, the
    gains, Table I): the file is read each time, parsed once per content.
    """
    import copy

    found = _lookup(host, config)
    return None if found is None else copy.deepcopy(found[1])  # callers get their own


@functools.lru_cache(maxsize=8)
def _parsed_gains(text: str) -> dict[str, Any]:
    import tomllib

    return tomllib.loads(text)


def load_cached(host: str, config: str) -> LateralGains | None:
    """Cached gains of one host and configuration, or None."""
    entry = cached_entry(host, config)
    if entry is None:
        return None
    return LateralGains.from_mapping(entry.get("gains", {}),
                                     f"{gains_file(host, config)}: config.{config}.gains")


#: How far a run's condition may be from the one its cached gains were calibrated at:
#: airspeed (relative), flight-path angle (deg) and altitude (ft). The altitude band is
#: the one an ILS approach itself flies through with the same gains (from 2,500 ft to
#: the ground about the 1,500 ft calibration: 4.5 % in density at equal airspeed).
#: Flaps, gear, host step, sensor lags and the aileron lag must be the same.
CACHE_MATCH = {"vt_rel": 0.02, "gamma_deg": 0.5, "h_ft": 1500.0}


def cache_mismatch(host: str, config: str, condition: Any, dt_s: float, sensors: SensorSpec,
                   aileron_lag: bool) -> str | None:
    """Why the cached gains of ``config`` do not fit this run, or None when they do.

    The gains were designed and flight-verified on the host at one condition,
    host step and sensor set (the entry's ``inputs``); elsewhere the host's
    lateral dynamics differ and the gains would not give the target's modes.

    Parameters
    ----------
    host, config : str
        Gains-cache key (models/gains/<host>.toml ``[config.<config>]``).
    condition : FlightCondition
        The run's trim condition.
    dt_s : float
        The run's host step, s.
    sensors : SensorSpec
        The run's sensor lags (noise does not enter the design).
    aileron_lag : bool
        Whether the run has CAL's aileron lag.

    Returns
    -------
    str or None
        A short reason naming the first mismatch ("no cache entry" included).
    """
    from vsim.core.flight import FlightCondition

    path = gains_file(host, config)
    entry = cached_entry(host, config)
    if not entry or "gains" not in entry:
        return f"no entry for {config} in {path.name}"
    inp = entry.get("inputs", {})
    try:
        cached = FlightCondition(**inp.get("condition", {}))
    except (TypeError, VsimError):
        return f"{path.name} [config.{config}.inputs.condition] is not a flight condition"
    if abs(condition.vt_fps - cached.vt_fps) > CACHE_MATCH["vt_rel"] * cached.vt_fps:
        return f"calibrated at vt {cached.vt_fps:g} ft/s, run at {condition.vt_fps:g}"
    if abs(condition.gamma_deg - cached.gamma_deg) > CACHE_MATCH["gamma_deg"]:
        return f"calibrated at gamma {cached.gamma_deg:g} deg, run at {condition.gamma_deg:g}"
    if abs(condition.h_ft - cached.h_ft) > CACHE_MATCH["h_ft"]:
        return f"calibrated at {cached.h_ft:g} ft, run at {condition.h_ft:g}"
    if condition.flaps != cached.flaps or bool(condition.gear_down) != bool(cached.gear_down):
        return (f"calibrated with flaps {cached.flaps}, gear {'down' if cached.gear_down else 'up'}"
                f"; run with flaps {condition.flaps}, gear "
                f"{'down' if condition.gear_down else 'up'}")
    checks = (("dt_s", dt_s, "host step"), ("sensor_vane_tau_s", sensors.vane_tau_s, "vane lag"),
              ("sensor_gyro_tau_s", sensors.gyro_tau_s, "gyro lag"))
    for key, value, what in checks:
        if key in inp and abs(float(inp[key]) - float(value)) > 1e-9:
            return f"calibrated with {what} {float(inp[key]):g} s, run with {float(value):g}"
    if "aileron_lag" in inp and bool(inp["aileron_lag"]) != bool(aileron_lag):
        return f"calibrated with the aileron lag {'in' if inp['aileron_lag'] else 'out'}"
    return None


#: cache keys (``target`` / ``identified``) -> report Table I parameter names
_TABLE_I_KEYS = {"zeta_d": "zeta_d", "period_d_s": "period_d_s", "tau_r_s": "tau_r_s",
                 "spiral_t2_s": "t2_spiral_s", "phi_beta_ratio": "phi_beta_ratio",
                 "phi_beta_phase_deg": "phi_beta_phase_deg", "pb2u_max": "pb2u_max"}


def cached_table_i(host: str, config: str) -> dict[str, Any] | None:
    """The Table I comparison of a cached calibration, for a run flown with its gains.

    ``vsim calibrate`` stores, beside the gains, the target model's modal
    values and those identified from the host's calibration manoeuvres
    (models/gains/<host>.toml). A run flown with those gains reports them as
    seed 001 Table I does: calculated (the configuration's model), matched
    (vsim's host), and CAL's in flight for the nearest tau_R.

    Returns
    -------
    dict or None
        ``{"config", "tau_r_target_s", "calculated", "vsim", "source"}`` in the
        report's parameter names (:func:`vsim.outputs.report.table_i_rows`), or None
        when the entry has no identified values or ``config`` is no Table III letter.
    """
    from vsim.targets.c5a import lat_config

    path = gains_file(host, config)
    entry = cached_entry(host, config)
    try:
        tau_r = lat_config(config).tau_r_s
    except VsimError:  # a target with no Table III row (a Ryan 92 case)
        return None
    if not entry or "identified" not in entry or "target" not in entry or tau_r is None:
        return None

    def renamed(values: dict[str, Any]) -> dict[str, float]:
        return {_TABLE_I_KEYS[k]: float(v) for k, v in values.items() if k in _TABLE_I_KEYS}

    return {
        "config": config,
        "tau_r_target_s": float(tau_r),
        "calculated": renamed(entry["target"]),
        "vsim": renamed(entry["identified"]),
        "source": f"{path.parent.name}/{path.name} [config.{config}], calibrated "
                  f"{entry.get('date', '?')}",
    }


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key: str) -> str:
    """A bare key where TOML allows one, else a quoted one (a derived configuration's
    name, ``T@tau_r_s=0.8``, has characters a bare key may not)."""
    return key if _BARE_KEY.fullmatch(key) else _toml_value(key)


def dump_toml(data: dict[str, Any], prefix: str = "") -> str:
    lines: list[str] = []
    tables = []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        else:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v in tables:
        name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
        body = dump_toml(v, name)
        if any(not isinstance(x, dict) for x in v.values()):
            out += f"\n[{name}]\n"
        out += body
    return out


