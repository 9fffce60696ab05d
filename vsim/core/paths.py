"""Where vsim finds its data: ``models/`` and ``scenarios/`` of the project.

The project is installed editable (``pip install -e .``), so the data folders
sit beside the package. ``VSIM_MODELS`` overrides the models folder.
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

from vsim.core.errors import VsimError

PROJECT_ROOT = Path(__file__).resolve().parents[2]


def models_dir() -> Path:
    """Return the folder holding the aircraft and linear-model data."""
    path = Path(os.environ.get("VSIM_MODELS", PROJECT_ROOT / "models"))
    if not path.is_dir():
        raise VsimError(
            f"models folder {path} not found; install vsim editable from its checkout "
            "(pip install -e .) or set VSIM_MODELS"
        )
    return path


def user_cache_dir() -> Path:
    """vsim's per-user cache folder (not created here): compiled kernels, calibrated gains.

    ``$VSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/vsim``, else ``~/.cache/vsim``:
    what vsim writes for itself at run time goes here, never into the shipped,
    tracked ``models/`` folder.
    """
    base = os.environ.get("VSIM_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "vsim")
    return Path(base)


def user_gains_dir() -> Path:
    """The folder of the user's calibrated gains (not created here).

    ``$VSIM_GAINS_DIR`` if set, else ``<user cache>/gains`` (:func:`user_cache_dir`).
    The variable moves the gains alone and keeps the compiled kernels' cache where
    it is (the test suite flies on the shipped gains so). Runs read their gains
    from it (:func:`vsim.vss.gains.user_gains_file`) and a campaign's resume
    digest hashes it (:func:`vsim.campaign.execute.models_digest`): both ask here.
    """
    folder = os.environ.get("VSIM_GAINS_DIR")
    return Path(folder) if folder else user_cache_dir() / "gains"


def write_quietly(path: Path, text: str) -> None:
    """Write a cache file whole (a temporary file renamed) or not at all: a cache that
    cannot be written (read-only home, full disk) costs the next run the measurement (the
    host's trims, a target's synthesis) again, no more.

    A write that fails after the temporary file was made (a full disk mid-write, text
    the encoding cannot take, Ctrl-C) removes it: no ``*.tmp`` is left beside the cache.
    Only an OSError is swallowed; anything else is raised once the file is gone.
    """
    tmp: str | None = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
        tmp = None  # renamed: nothing left to remove
    except OSError:
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:  # already gone, or the folder turned read-only: nothing to do
                pass


def scenarios_dir() -> Path:
    """Return the folder holding the shipped scenario and campaign files."""
    return PROJECT_ROOT / "scenarios"


def read_toml(path: str | Path, what: str = "data file") -> dict:
    """Read one TOML data file; a missing, unreadable or malformed file is a one-line ConfigError.

    Parameters
    ----------
    path : path
        The file.
    what : str
        What the file is, for the message (``"Ryan 92 data file"``).
    """
    import copy

    text = read_text(path, what)
    data = _PARSED.get(text)
    if data is None:
        data = _PARSED[text] = parse_toml(text, str(path), "malformed TOML")
    # a copy: callers may change what they are given; the parse is what costs
    return copy.deepcopy(data)


def parse_toml(text: str, where: str, malformed: str = "not valid TOML") -> dict:
    """Parse the text of a TOML file; malformed or nested too deep is one ConfigError line.

    Parameters
    ----------
    text : str
        The file's text.
    where : str
        The file, for the message.
    malformed : str
        What the message calls a file that does not parse.
    """
    import tomllib

    from vsim.core.errors import ConfigError

    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where}: {malformed} ({exc})") from None
    except ValueError as exc:  # int() of a literal past Python's 4300-digit limit
        raise ConfigError(f"{where}: {malformed} ({exc})") from None
    except RecursionError:  # the parser recurses once an array level: ~490 levels fill the stack
        raise ConfigError(f"{where}: {malformed} (arrays or tables nested too deep to "
                          "parse; no vsim file nests more than a few levels)") from None


#: Parsed data files by their text: a run's setup reads the C-5A files eight times, a
#: campaign worker hundreds (a parse is about 2.5 ms, reading the text a few us); an
#: edited file is parsed again.
_PARSED: dict[str, dict] = {}


def read_text(path: str | Path, what: str) -> str:
    """The text of a file the user named (a scenario, a campaign); one-line errors.

    A missing file, a folder, an unreadable file or one that is not UTF-8 text
    is a :class:`~vsim.core.errors.ConfigError` naming the file and what it should be.

    Parameters
    ----------
    path : path
        The file.
    what : str
        What the file is, for the message (``"scenario file"``).
    """
    import stat

    from vsim.core.errors import ConfigError

    file = Path(path)
    try:
        mode = file.stat().st_mode
        if not stat.S_ISREG(mode) and not stat.S_ISDIR(mode):
            # a FIFO or a device: opening or reading it can block for ever
            raise ConfigError(f"{file}: not a regular file; give the {what} (a .toml file)")
        return file.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{file}: {what} not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{file}: a folder; give the {what} (a .toml file)") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{file}: not a {what}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise ConfigError(f"{file}: cannot read the {what} ({exc.strerror or exc})") from None


def check_output_dir(path: str | Path, what: str = "output folder") -> Path:
    """Whether :func:`output_dir` could make the folder, without making it; one line if not.

    Called before the work, so a bad ``--out`` costs nothing; the folder itself is
    made (:func:`output_dir`) once there is something to write, so a refused input
    or an unreachable cluster leaves no empty folder (nor its parents) behind.

    Raises
    ------
    VsimError
        The folder, or the nearest of its parents that exists, is a file (exit 2).
    OSError
        That folder cannot be written into (the machine's: exit 1), naming it.
    """
    folder = Path(path)
    nearest = folder
    while not nearest.exists() and nearest != nearest.parent:
        nearest = nearest.parent
    if not nearest.is_dir():
        if nearest == folder:
            raise VsimError(f"{folder}: the {what} is an existing file; give a folder")
        raise VsimError(f"{folder}: a parent of the {what} is an existing file")
    if not os.access(nearest, os.W_OK | os.X_OK):
        what_it_is = f"the {what}" if nearest == folder else f"the parent {nearest} of the {what}"
        raise OSError(errno.EACCES, f"cannot write into {what_it_is} (read-only or no "
                      "permission)", str(folder))
    return folder


def output_dir(path: str | Path, what: str = "output folder") -> Path:
    """Create (if need be) a folder a command writes into; one line if it cannot.

    Called once there is something to write; :func:`check_output_dir` checks the
    place before the work.

    Raises
    ------
    VsimError
        The folder is an existing file (the input's fault: exit 2).
    OSError
        It cannot be created or written (the machine's: exit 1), naming it.
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise VsimError(f"{folder}: the {what} is an existing file; give a folder") from None
    except NotADirectoryError:
        raise VsimError(f"{folder}: a parent of the {what} is an existing file") from None
    except OSError as exc:  # the machine's (read-only, no permission, full): exit 1
        raise OSError(exc.errno, f"cannot create the {what} ({exc.strerror or exc})",
                      str(folder)) from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OSError(errno.EACCES, f"cannot write into the {what} (read-only or no "
                      "permission)", str(folder))
    return folder
