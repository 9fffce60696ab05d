"""The C-5A configurations of seed 001 (CAL report, Tables I-III, Appendix I).

Data live in ``models/c5a/longitudinal.toml`` and ``models/c5a/lateral.toml``
with the seed table beside every number; this module only loads and checks
them. Every loader takes an optional ``path`` so tests (and users) can point
it at another file.

Units: ft, s, rad inside; stick gradients in lb/g and in/g as Table II prints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from vsim.core.errors import ConfigError, VsimError
from vsim.core.paths import models_dir, read_toml

LONG_FILE = "c5a/longitudinal.toml"
LAT_FILE = "c5a/lateral.toml"


@dataclass(frozen=True)
class LongConfig:
    """One Table II configuration (seed 001) and its modal targets.

    omega_sp_rad_s is 2*pi*f_nsp_cps; omega_p_rad_s is the Sec. 2 text's
    0.19 rad/s (Table II's 0.03 cps is the same to its one digit). A derived
    configuration (``base`` set, :func:`derive_long`) has no ratings (None,
    ``n_ratings`` 0).
    """

    name: str
    f_nsp_cps: float
    omega_sp_rad_s: float
    zeta_sp: float
    omega_p_rad_s: float
    zeta_p: float
    stick_force_lb_per_g: float
    stick_travel_in_per_g: float
    force_per_travel_lb_per_in: float
    rating_mean: float | None
    rating_range: float | None
    rating_sd: float | None
    n_ratings: int
    source: str
    base: str | None = None  # the Table II row a derived configuration changes

    @property
    def is_derived(self) -> bool:
        """True for a configuration of the user's (:func:`derive_long`), unrated."""
        return self.base is not None


@dataclass(frozen=True)
class LatConfig:
    """One lateral-directional configuration: ``C5A`` (Table I) or Table III.

    ``tau_r_s`` roll-mode time constant (s); ``pb2u_max`` peak p*b/(2*V0) for
    a full-wheel step through the aileron lag (None for ``C5A``, which is the
    as-supplied roll power). Fields listed in ``lost`` are None because the
    seed's row is lost (configuration Z).
    """

    name: str
    tau_r_s: float | None
    pb2u_max: float | None
    rating_mean: float | None
    rating_range: float | None
    rating_sd: float | None
    n_ratings: int | None
    source: str
    lost: tuple[str, ...] = ()
    ratings_recovered: tuple[float, ...] = ()
    dutch_roll_f_cps: float | None = None
    dutch_roll_zeta: float | None = None
    t_double_spiral_flown_s: tuple[float, float] | None = None
    base: str | None = None  # the Table III row a derived configuration changes

    @property
    def is_derived(self) -> bool:
        """True for a configuration of the user's (:func:`derive_lat`), unrated."""
        return self.base is not None

    @property
    def is_lost(self) -> bool:
        """True when the seed's defining numbers for this row are lost."""
        return "tau_r_s" in self.lost or "pb2u_max" in self.lost


def _resolve(path: str | Path | None, default: str) -> Path:
    return Path(path) if path is not None else models_dir() / default


def load_toml(path: str | Path | None, default: str) -> tuple[Path, dict[str, Any]]:
    """Read one C-5A data file; malformed or missing files raise ConfigError."""
    file = _resolve(path, default)
    return file, read_toml(file, "C-5A data file")


def require_number(table: dict[str, Any], key: str, where: str) -> float:
    """``table[key]`` as a finite float, else a one-line ConfigError naming it."""
    if key not in table:
        raise ConfigError(f"{where}: missing field '{key}'")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{where}: field '{key}' must be a finite number, got {value!r}")
    return float(value)


def require_table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    """``data[key]`` as a TOML table, else a one-line ConfigError."""
    value = data.get(key)
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: missing table [{key}]")
    return value


def _config_list(data: dict[str, Any], file: Path) -> list[dict[str, Any]]:
    configs = data.get("config")
    if not isinstance(configs, list) or not configs:
        raise ConfigError(f"{file}: missing [[config]] entries")
    for i, c in enumerate(configs):
        if not isinstance(c.get("name"), str):
            raise ConfigError(f"{file}: [[config]] entry {i + 1} has no string field 'name'")
    return configs


def _unknown(kind: str, name: str, valid: list[str]) -> VsimError:
    return VsimError(f"unknown {kind} configuration '{name}'; valid: {', '.join(valid)}")


# ---------------------------------------------------------------- longitudinal


def long_config_names(path: str | Path | None = None) -> list[str]:
    """Table II configuration letters in table order (``BASE`` last)."""
    file, data = load_toml(path, LONG_FILE)
    return [c["name"] for c in _config_list(data, file)]


def long_config(name: str | LongConfig, path: str | Path | None = None) -> LongConfig:
    """One Table II configuration with its modal targets.

    Parameters
    ----------
    name : str or LongConfig
        A letter of Table II (case-insensitive) or ``BASE``; a LongConfig is
        returned unchanged.
    path : path, optional
        Another longitudinal TOML file (default ``models/c5a/longitudinal.toml``).
    """
    if isinstance(name, LongConfig):
        return name
    if DERIVED_SEP in str(name):
        base, changes = parse_derived(str(name), "long")
        return derive_long(long_config(base, path), changes)
    file, data = load_toml(path, LONG_FILE)
    consts = require_table(data, "constants", str(file))
    configs = _config_list(data, file)
    names = [c["name"] for c in configs]
    key = str(name).strip().upper()
    match = [c for c in configs if c["name"].upper() == key]
    if not match:
        raise _unknown("longitudinal", str(name), names)
    c = match[0]
    where = f"{file} [[config]] {c['name']}"
    f_nsp = require_number(c, "f_nsp_cps", where)
    n = require_number(c, "n_ratings", where)
    return LongConfig(
        name=c["name"],
        f_nsp_cps=f_nsp,
        omega_sp_rad_s=2.0 * math.pi * f_nsp,
        zeta_sp=require_number(consts, "zeta_sp", f"{file} [constants]"),
        omega_p_rad_s=require_number(consts, "omega_p_rad_s", f"{file} [constants]"),
        zeta_p=require_number(consts, "zeta_p", f"{file} [constants]"),
        stick_force_lb_per_g=require_number(c, "stick_force_lb_per_g", where),
        stick_travel_in_per_g=require_number(c, "stick_travel_in_per_g", where),
        force_per_travel_lb_per_in=require_number(c, "force_per_travel_lb_per_in", where),
        rating_mean=require_number(c, "rating_mean", where),
        rating_range=require_number(c, "rating_range", where),
        rating_sd=require_number(c, "rating_sd", where),
        n_ratings=int(n),
        source=str(c.get("source", f"seed 001 Table II row {c['name']}")),
    )


# ------------------------------------------------- derived configurations

#: Separates a table row from the fields a derived configuration changes.
DERIVED_SEP = "@"
#: Table II fields a derived configuration may change, and the closed range allowed.
#: f_nsp: from Table II's lowest (below it an overdamped short period's slow root
#: meets the 0.19 rad/s phugoid and the modes no longer separate) to 0.5 cps, well
#: inside the B-26 pitch loop's 11 rad/s crossover (docs/longitudinal_vss.md);
#: zeta_sp: a stable short period, up to MIL-F-8785C's Level 2 upper bound; the
#: stick gradients within the stick's +/-6 in and 150 lb (vsim.vss.feel).
DERIVABLE: dict[str, tuple[float, float]] = {
    "f_nsp_cps": (0.064, 0.5),
    "zeta_sp": (0.05, 2.0),
    "stick_force_lb_per_g": (5.0, 300.0),
    "stick_travel_in_per_g": (0.25, 12.0),
}
#: Table III fields a derived lateral configuration may change, and their range:
#: Table III's own span of tau_R, and of roll power down to 0.05. Inside it the
#: gains designed at a run's start (no calibration is cached for a derived name)
#: hold the B-26 within Part 60's roll-rate bar; outside it the design misses
#: (tau_R 0.4 s: the phi/beta phase) or the sideslip runs away (2 s at 0.25:
#: 16 deg of beta error on seed 001 Fig. 20's full-wheel step). docs/lateral_vss.md.
DERIVABLE_LAT: dict[str, tuple[float, float]] = {
    "tau_r_s": (0.6, 1.4),
    "pb2u_max": (0.05, 0.22),
}
_TABLES = {"long": ("Table II", DERIVABLE, "BASE@zeta_sp=0.35"),
           "lat": ("Table III", DERIVABLE_LAT, "T@tau_r_s=0.8")}


def _derivable_text(kind: str) -> str:
    return ", ".join(f"{k} {lo:g}..{hi:g}" for k, (lo, hi) in _TABLES[kind][1].items())


def parse_derived(name: str, kind: str = "long") -> tuple[str, dict[str, float]]:
    """``"BASE@zeta_sp=0.35,f_nsp_cps=0.25"`` -> ``("BASE", {"zeta_sp": 0.35, ...})``.

    Parameters
    ----------
    name : str
        A row, ``@``, then ``field=value`` pairs separated by commas.
    kind : {"long", "lat"}
        Table II fields (:data:`DERIVABLE`) or Table III's (:data:`DERIVABLE_LAT`).

    Raises
    ------
    ConfigError
        One line naming the configuration, the field and the allowed values.
    """
    table, derivable, example = _TABLES[kind]
    base, _, rest = name.partition(DERIVED_SEP)
    base = base.strip()
    changes: dict[str, float] = {}
    for part in (p.strip() for p in rest.split(",")):
        if not part:
            continue
        key, eq, text = (x.strip() for x in part.partition("="))
        if key not in derivable:
            raise ConfigError(f"configuration {name!r}: unknown field {key!r}; allowed: "
                              f"{_derivable_text(kind)}")
        if not eq:
            raise ConfigError(f"configuration {name!r}: {key} needs a value ({key}=...)")
        try:
            value = float(text)
        except ValueError:
            raise ConfigError(f"configuration {name!r}: {key} = {text!r} is not a number"
                              ) from None
        if key in changes:
            raise ConfigError(f"configuration {name!r}: {key} given twice")
        changes[key] = value
    if not base or not changes:
        raise ConfigError(f"configuration {name!r}: give a {table} row and at least one "
                          f"field, e.g. '{example}'; fields: {_derivable_text(kind)}")
    return base, changes


def _exact(value: float) -> str:
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def derived_name(base: str, changes: dict[str, float], kind: str = "long") -> str:
    """The canonical name: fields in the table's order, each number exactly.

    Exactly (shortest repr), so the name read back is the same configuration.
    """
    derivable = _TABLES[kind][1]
    fields = ",".join(f"{k}={_exact(changes[k])}" for k in derivable if k in changes)
    return f"{base}{DERIVED_SEP}{fields}"


def _check_changes(base_name: str, changes: dict[str, float], kind: str) -> None:
    """``changes`` within their fields' ranges, else a one-line ConfigError."""
    derivable = _TABLES[kind][1]
    for key, value in changes.items():
        if key not in derivable:
            raise ConfigError(f"derived configuration: unknown field {key!r}; allowed: "
                              f"{_derivable_text(kind)}")
        lo, hi = derivable[key]
        if not math.isfinite(value) or not lo <= value <= hi:
            raise ConfigError(f"configuration {derived_name(base_name, changes, kind)!r}: "
                              f"{key} = {value:g} outside {lo:g}..{hi:g}")


def derive_long(base: LongConfig, changes: dict[str, float]) -> LongConfig:
    """A configuration of the user's: a Table II row with some fields changed.

    What is not changed keeps the row's value (the phugoid of Sec. 2 always);
    the stick's lb/in follows from lb/g over in/g. The pilots never flew it, so
    it has no ratings. The model is synthesized for its modes like every row
    (vsim.targets.longitudinal.synthesize_derivatives).

    Parameters
    ----------
    base : LongConfig
        A Table II row (not itself derived).
    changes : dict
        :data:`DERIVABLE` fields and their new values (cps, -, lb/g, in/g).
    """
    if base.is_derived:
        raise ConfigError(f"configuration {base.name!r} is derived already; derive from its "
                          f"Table II row {base.base!r}")
    _check_changes(base.name, changes, "long")
    f = changes.get("f_nsp_cps", base.f_nsp_cps)
    lb_g = changes.get("stick_force_lb_per_g", base.stick_force_lb_per_g)
    in_g = changes.get("stick_travel_in_per_g", base.stick_travel_in_per_g)
    # what is not changed (the phugoid always) is the row's
    return replace(
        base,
        name=derived_name(base.name, changes),
        f_nsp_cps=f,
        omega_sp_rad_s=2.0 * math.pi * f,
        zeta_sp=changes.get("zeta_sp", base.zeta_sp),
        stick_force_lb_per_g=lb_g,
        stick_travel_in_per_g=in_g,
        force_per_travel_lb_per_in=lb_g / in_g,
        rating_mean=None, rating_range=None, rating_sd=None, n_ratings=0,
        source=f"derived from {base.source}: {_changed(base, changes, DERIVABLE)}; not rated",
        base=base.name,
    )


def table_config(kind: str, name: str) -> LongConfig | LatConfig:
    """:func:`long_config` for ``kind = "long"``, else :func:`lat_config`."""
    return long_config(name) if kind == "long" else lat_config(name)


def seed_row_of(cfg: LongConfig | LatConfig) -> str | None:
    """The seed's row a derived configuration equals in every derivable field, if any.

    ``BASE@f_nsp_cps=0.16`` is Table II's F (same frequency, damping and stick);
    ``T@tau_r_s=0.6`` is Table III's N. A sweep's point there can be read
    against that row's pilot rating.
    """
    if not cfg.is_derived:
        return None
    if isinstance(cfg, LongConfig):
        rows, fields = [long_config(n) for n in long_config_names()], DERIVABLE
    else:
        rows = [c for c in (lat_config(n) for n in lat_config_names())
                if c.tau_r_s is not None and c.pb2u_max is not None]
        fields = DERIVABLE_LAT
    for row in rows:
        if all(getattr(row, f) == getattr(cfg, f) for f in fields):
            return row.name
    return None


def rating_row(cfg: LongConfig | LatConfig) -> tuple[LongConfig | LatConfig, str | None]:
    """The row whose pilots' ratings apply to ``cfg``, and its name if it is another row.

    A seed row rates itself; a derived configuration equal to a seed row
    (:func:`seed_row_of`) takes that row's ratings; any other derived one is
    unrated (itself, ``rating_mean`` None).
    """
    equal = seed_row_of(cfg)
    return (table_config("long" if isinstance(cfg, LongConfig) else "lat", equal)
            if equal else cfg), equal


def _changed(base: Any, changes: dict[str, float], derivable: dict[str, Any]) -> str:
    return ", ".join(f"{k} {_exact(changes[k])} (row: {getattr(base, k):g})"
                     for k in derivable if k in changes)


# --------------------------------------------------------------------- lateral


def lat_config_names(path: str | Path | None = None) -> list[str]:
    """``C5A`` (Table I) then the Table III letters, Z (row lost) last."""
    file, data = load_toml(path, LAT_FILE)
    return [c["name"] for c in _config_list(data, file)]


#: Why configuration Z cannot be flown, in every message that refuses it.
LOST_ROW = ("its Table III row (tau_R, (pb/2u)_max) is lost in the seed 001 OCR, so no "
            "model can be built")


def flyable_lat_config_names(path: str | Path | None = None) -> list[str]:
    """:func:`lat_config_names` whose model can be built: all but Z (row lost in the OCR)."""
    return [n for n in lat_config_names(path) if not lat_config(n, path).is_lost]


def _opt_number(c: dict[str, Any], key: str, where: str) -> float | None:
    """A required number, or None when the row declares it lost."""
    if key in c.get("lost", ()):
        return None
    return require_number(c, key, where)


def lat_config(name: str | LatConfig, path: str | Path | None = None) -> LatConfig:
    """One lateral configuration: ``C5A``, a Table III letter, or one derived from it.

    Configuration Z is returned with its lost fields None (see ``lost``); the
    model builder refuses it. ``"T@tau_r_s=0.8,pb2u_max=0.15"`` is row T with
    those fields changed (:func:`derive_lat`).
    """
    if isinstance(name, LatConfig):
        return name
    if DERIVED_SEP in str(name):
        base, changes = parse_derived(str(name), "lat")
        return derive_lat(lat_config(base, path), changes)
    file, data = load_toml(path, LAT_FILE)
    configs = _config_list(data, file)
    names = [c["name"] for c in configs]
    key = str(name).strip().upper()
    match = [c for c in configs if c["name"].upper() == key]
    if not match:
        lost_rows = {c["name"] for c in configs if c.get("lost")}
        raise _unknown("lateral", str(name),
                       [f"{n} (ratings only: row lost)" if n in lost_rows else n for n in names])
    c = match[0]
    where = f"{file} [[config]] {c['name']}"
    lost = tuple(str(x) for x in c.get("lost", ()))
    t3 = data.get("table_III", {})
    is_table_iii = c["name"].upper() != "C5A"
    rating_keys = ("rating_mean", "rating_range", "rating_sd", "n_ratings")
    ratings: dict[str, float | None] = {}
    for k in rating_keys:
        ratings[k] = None if (k in lost or not is_table_iii) else require_number(c, k, where)
    t2 = t3.get("t_double_spiral_flown_s") if is_table_iii else None
    return LatConfig(
        name=c["name"],
        tau_r_s=_opt_number(c, "tau_r_s", where),
        pb2u_max=None if not is_table_iii else _opt_number(c, "pb2u_max", where),
        rating_mean=ratings["rating_mean"],
        rating_range=ratings["rating_range"],
        rating_sd=ratings["rating_sd"],
        n_ratings=None if ratings["n_ratings"] is None else int(ratings["n_ratings"]),
        source=str(c.get("source", f"seed 001 config {c['name']}")),
        lost=lost,
        ratings_recovered=tuple(float(x) for x in c.get("ratings_recovered", ())),
        dutch_roll_f_cps=t3.get("f_d_cps") if is_table_iii else None,
        dutch_roll_zeta=t3.get("zeta_d") if is_table_iii else None,
        t_double_spiral_flown_s=tuple(t2) if t2 else None,
    )


def derive_lat(base: LatConfig, changes: dict[str, float]) -> LatConfig:
    """A lateral configuration of the user's: a Table III row with tau_R or roll power changed.

    The Dutch roll and spiral are the row's (the C-5A's, as for every Table III
    row: vsim.targets.lateral). Unrated; its response-feedback gains are designed at
    the run's start, since no calibration of them is cached.

    Parameters
    ----------
    base : LatConfig
        A Table III row (not C5A, not lost, not itself derived).
    changes : dict
        :data:`DERIVABLE_LAT` fields and their new values (s, -).
    """
    if base.is_derived or base.tau_r_s is None or base.pb2u_max is None:
        why = "is derived already" if base.is_derived else "has no Table III tau_R and roll power"
        rows = " ".join(n for n in flyable_lat_config_names() if n != "C5A")
        raise ConfigError(f"lateral configuration {base.name!r} {why}; derive from a Table III "
                          f"row ({rows})")
    _check_changes(base.name, changes, "lat")
    return replace(
        base,
        name=derived_name(base.name, changes, "lat"),
        tau_r_s=changes.get("tau_r_s", base.tau_r_s),
        pb2u_max=changes.get("pb2u_max", base.pb2u_max),
        rating_mean=None, rating_range=None, rating_sd=None, n_ratings=0,
        ratings_recovered=(),
        source=(f"derived from {base.source}: {_changed(base, changes, DERIVABLE_LAT)}; "
                "not rated"),
        base=base.name,
    )


def table_i(path: str | Path | None = None) -> dict[str, Any]:
    """Table I: ``{"calculated": {...}, "matched": [{...}, ...]}`` as in the TOML."""
    file, data = load_toml(path, LAT_FILE)
    t = require_table(data, "table_I", str(file))
    if not isinstance(t.get("calculated"), dict):
        raise ConfigError(f"{file}: missing table [table_I.calculated]")
    return {"calculated": dict(t["calculated"]), "matched": list(t.get("matched", []))}
