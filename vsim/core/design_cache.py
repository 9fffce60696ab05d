"""Designs kept on disk, keyed by everything they depend on (issue 25's fixed cost).

A run's designs (the pitch gains' margin sweep, the feedforward's inversion, the
pilot model's loop adaptation) are python-control computations on a few small
matrices, and python-control's import alone (scipy.signal, scipy.stats,
matplotlib.pyplot with it) is 2-3 s of a run. The same inputs give the same design
bit for bit, so :func:`cached_design` keeps each result in
``<user cache>/designs/<folder>/<digest>.json``, as
:func:`vsim.host.trim_schedule.measured_on_own_host` keeps the trim schedule: the
digest is of every input (the matrices' bytes, names, settings), the code of the
packages that compute the design, and the numerical libraries' versions (slycot's
presence among them); JSON writes a float's shortest repr, which reads back as the
same float. A file that is missing, torn or of another layout is a miss: the design is
computed (importing python-control then) and written whole (:func:`vsim.core.paths.write_quietly`).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import logging
from collections.abc import Callable, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from vsim.core.paths import user_cache_dir, write_quietly

log = logging.getLogger(__name__)

T = TypeVar("T")
#: The libraries a design's numbers come from (their versions are in every key). slycot
#: too, "absent" when it is not installed: python-control evaluates a frequency response
#: with slycot's tb05ad when it can import it (StateSpace.horner), else with numpy's
#: solve, so the same inputs give other bits once slycot is installed or removed.
LIBRARIES = ("numpy", "scipy", "control", "slycot")
_VSIM = Path(__file__).resolve().parents[1]


@functools.cache
def _version(dist: str) -> str:
    """``dist``'s installed version, read once a process (a metadata read is 1-2 ms, and a
    run's three designs read four each). A library upgraded while a notebook's process
    lives keys its designs by the version read first, until the process restarts."""
    try:  # the installed metadata: no import of the library itself
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "absent"


def _feed(h: Any, value: Any) -> None:
    """Hash ``value`` exactly: arrays by dtype, shape and bytes; containers recursively."""
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        h.update(f"nd{a.dtype.str}{a.shape}".encode() + a.tobytes())
    elif hasattr(value, "A") and hasattr(value, "state_labels"):  # a named linear system
        h.update(b"ss")
        for part in (value.A, value.B, value.C, value.D):
            _feed(h, np.asarray(part, dtype=float))
        _feed(h, [list(value.state_labels), list(value.input_labels),
                  list(value.output_labels)])
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        h.update(type(value).__name__.encode())
        _feed(h, [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)])
    elif isinstance(value, dict):
        h.update(b"{")
        for k in sorted(value, key=str):
            _feed(h, (str(k), value[k]))
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(b"(")
        for v in value:
            _feed(h, v)
        h.update(b")")
    elif isinstance(value, (float, np.floating)):
        h.update(b"f" + float(value).hex().encode())  # exact: every bit of the float
    else:
        h.update(f"{type(value).__name__}:{value!r}".encode())
    h.update(b"\0")


def design_digest(what: str, inputs: Any, packages: Sequence[str]) -> str:
    """A digest of a design's name, its inputs, its code and the libraries' versions.

    Parameters
    ----------
    what : str
        The design's name (two designs never share a key).
    inputs : object
        Everything the design reads: arrays, named systems, dataclasses, numbers.
    packages : sequence of str
        vsim's sub-packages whose code computes it (``"vss"``, ``"core"``): every
        ``.py`` file in them is hashed, so an edit there is a miss.
    """
    h = hashlib.sha256(what.encode() + b"\0")
    _feed(h, inputs)
    _feed(h, [(lib, _version(lib)) for lib in LIBRARIES])
    for pkg in sorted(set(packages)):
        for f in sorted((_VSIM / pkg).glob("*.py")):
            h.update(f"{pkg}/{f.name}".encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:24]


def cached_design(what: str, inputs: Any, packages: Sequence[str], design: Callable[[], T],
                  to_json: Callable[[T], Any], from_json: Callable[[Any], T]) -> T:
    """``design()``'s result, read from the cache when its inputs were designed before.

    Parameters
    ----------
    what, inputs, packages
        The key (:func:`design_digest`).
    design : callable
        Computes the result on a miss (it may import python-control).
    to_json, from_json : callable
        The result to a JSON-ready object and back, exactly.
    """
    path = user_cache_dir() / "designs" / what / f"{design_digest(what, inputs, packages)}.json"
    try:
        found = from_json(json.loads(path.read_text()))
        log.debug(f"design {what}: cache hit, {path}")
        return found
    # a file missing, torn (ValueError) or of another layout: a scalar where a record
    # belongs has no .pop or keys (AttributeError), a list no names (TypeError)
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError):
        pass
    result = design()
    write_quietly(path, json.dumps(to_json(result)))
    log.debug(f"design {what}: cache miss, written {path}")
    return result
