"""The ILS task's scenario tables: ``[ils]``, ``[task]``, ``[wind]``, ``[pilot]``.

Each table becomes its frozen dataclass; unknown keys and bad types are one-line
:class:`vsim.core.errors.ConfigError` naming the table and key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from vsim.core.errors import ConfigError, table_number
from vsim.task.ils import IlsGeometry
from vsim.task.spec import (
    TaskSpec,
    WindSpec,
)


def _table_to(cls: type, table: Mapping[str, Any], where: str) -> Any:
    """A frozen dataclass from a TOML table; unknown keys and bad types are errors."""
    allowed = {f.name: f for f in fields(cls)}
    for key in table:
        if key not in allowed:
            raise ConfigError(
                f"{where}: unknown key {key!r}; allowed: {', '.join(sorted(allowed))}"
            )
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        default = allowed[key].default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise ConfigError(f"{where}.{key}: expected true or false, got {value!r}")
        elif isinstance(default, str):
            if not isinstance(value, str):
                raise ConfigError(f"{where}.{key}: expected a string, got {value!r}")
        else:
            value = table_number(value, f"{where}.{key}")
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def ils_from_table(table: Mapping[str, Any], where: str = "[ils]") -> IlsGeometry:
    """:class:`IlsGeometry` from a scenario's ``[ils]`` table (``om_distance_nm`` allowed)."""
    table = dict(table)
    if "om_distance_nm" in table:
        if "om_distance_ft" in table:
            raise ConfigError(f"{where}: give om_distance_nm or om_distance_ft, not both")
        nm = table_number(table.pop("om_distance_nm"), f"{where}.om_distance_nm")
        table["om_distance_ft"] = nm * 6076.11549
    return _table_to(IlsGeometry, table, where)


def task_from_table(table: Mapping[str, Any], where: str = "[task]") -> TaskSpec:
    """:class:`TaskSpec` from a scenario's ``[task]`` table."""
    return _table_to(TaskSpec, table, where)


def wind_from_table(table: Mapping[str, Any], where: str = "[wind]") -> WindSpec:
    """:class:`WindSpec` from a scenario's ``[wind]`` table."""
    allowed = {f.name for f in fields(WindSpec)}
    for key in table:
        if key not in allowed:
            raise ConfigError(
                f"{where}: unknown key {key!r}; allowed: {', '.join(sorted(allowed))}")
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        if key in ("turbulence", "severity"):
            if not isinstance(value, str):
                raise ConfigError(f"{where}.{key}: expected a string, got {value!r}")
            kwargs[key] = value
        else:
            kwargs[key] = table_number(value, f"{where}.{key}")
    try:
        return WindSpec(**kwargs)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def pilot_from_table(table: Mapping[str, Any], where: str = "[pilot]") -> Any:
    """:class:`vsim.task.pilot.PilotParams` from a scenario's ``[pilot]`` table (seed excluded)."""
    from vsim.task.pilot import PilotParams

    if "seed" in table:
        raise ConfigError(f"{where}: key 'seed' not allowed here; the pilot uses scenario.seed")
    return _table_to(PilotParams, table, where)
