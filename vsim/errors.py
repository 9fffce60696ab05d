"""One error type for everything a user can get wrong, and the number check every table shares.

The CLI prints a :class:`VsimError` as one line and exits with status 2, and
the machine's errors (``OSError``: a full disk, no permission) as one line
with status 1; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations


class VsimError(Exception):
    """A user-facing error: bad input, unknown name, untrimmable condition.

    The message must be one line that names the file, the field and the
    allowed values where those apply.
    """


class ConfigError(VsimError):
    """A malformed or inconsistent data or scenario file."""


class TrimError(VsimError):
    """The host cannot be trimmed at the requested flight condition."""


class DesignError(VsimError):
    """A control-law gain design cannot meet its targets (names the gain)."""


def table_number(value: object, where: str) -> float:
    """A number from a scenario or data table, as a float; one line if it is none.

    TOML has ``nan`` and ``inf``, which no vsim quantity takes, and booleans,
    which Python counts as integers.

    Parameters
    ----------
    value : object
        The table's value.
    where : str
        The file and key, for the message (``"scen.toml: [safety].phi_max_deg"``).

    Raises
    ------
    ConfigError
        ``"<where>: expected a number, got ..."`` or ``"<where>: nan is not a finite number"``.
    """
    import math

    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where}: expected a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:  # a TOML integer has no bound; a float ends near 1.8e308
        raise ConfigError(f"{where}: an integer of {value.bit_length()} bits: too large "
                          "for any vsim quantity (a number below 1e308)") from None
    if not math.isfinite(value):
        raise ConfigError(f"{where}: {value!r} is not a finite number")
    return float(value)
