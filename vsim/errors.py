"""One error type for everything a user can get wrong.

The CLI prints a :class:`VsimError` as one line and exits with status 2;
anything else is a bug and keeps its traceback.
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
