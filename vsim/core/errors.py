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


def finite_number(value: object) -> float | None:
    """``value`` as a float if it is a finite number, else None: the one check of a TOML number.

    TOML has ``nan`` and ``inf``, which no vsim quantity takes; booleans, which
    Python counts as integers; and integers without bound, which ``float()``
    refuses with ``OverflowError`` past about 1.8e308.
    """
    import math

    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


def table_number(value: object, where: str, allowed: str = "") -> float:
    """A number from a scenario or data table, as a float; one line if it is none.

    Parameters
    ----------
    value : object
        The table's value.
    where : str
        The file and key, for the message (``"scen.toml: [safety].phi_max_deg"``).
    allowed : str
        The key's allowed values, for the message of an integer too large for a
        float (default ``"a number below 1e308"``).

    Raises
    ------
    ConfigError
        ``"<where>: expected a number, got ..."``, ``"<where>: nan is not a finite
        number"`` or ``"<where> = an integer of N bits: too large; allowed ..."``
        (:func:`finite_number` is None).
    """
    number = finite_number(value)
    if number is not None:
        return number
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where}: expected a number, got {value!r}")
    if isinstance(value, int):
        raise ConfigError(f"{where} = an integer of {value.bit_length()} bits: too large; "
                          f"allowed {allowed or 'a number below 1e308'}")
    raise ConfigError(f"{where}: {value!r} is not a finite number")
