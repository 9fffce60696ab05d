"""A run's linearization, measured on a host of its own, cached (issue 25's fixed cost).

:meth:`vsim.host.linearize.Linearization.linearize_matrices` perturbs the host's states
and surfaces, steps its engines and resets it (each reset a JSBSim trim) about 0.35 s
of every run, though every design made from its matrices is cached. A plain memo of
the matrices on the run's host would be wrong: JSBSim's trim starts from the state it
finds, so a run whose host skipped the perturbations (a hit) would fly other bits,
1e-8 in a turbulent approach, than one whose host went through them (a miss). So the
run's host never linearizes: a fresh host of the same aircraft, step and terrain, given
the same steady wind and trimmed at the same condition, does, and its matrices (JSON
writes a float's shortest repr, which reads back as the same float) and
``engine_model`` are kept in ``<user cache>/linearizations``
(:func:`vsim.host.trim_schedule.measured_on_own_host`). The run's bits then depend on
neither the cache nor the measurement; the matrices are those the run's host gave
when it linearized itself (the linearization turns the wind and turbulence off and
starts from a reset, so a fresh host trimmed alike reaches the same bits:
tests/test_lin_cache.py).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from typing import Any

import numpy as np

from vsim.core.statespace import StateSpace
from vsim.host.balanced_trim import trim_balanced
from vsim.host.trim_schedule import host_digest, measured_on_own_host

#: The folder of the user cache the linearizations are kept in
FOLDER = "linearizations"
_MATRICES = ("A", "B", "C", "D")
_NAMES = ("states", "inputs", "outputs")


def trim_digest(trim: Any) -> str:
    """A digest of a :class:`vsim.core.flight.Trim`'s every field, to the float's bits.

    In the key so that a host whose trim came out otherwise (another JSBSim build, a
    host state this module does not know of) never reads another's linearization.
    """
    text = json.dumps(asdict(trim), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def linearization_digest(host: Any) -> str:
    """The key :func:`run_linearization` files ``host``'s linearization under."""
    return host_digest(host, host.trim_result.condition, *_what(host))


def _what(host: Any) -> tuple[Any, ...]:
    """The measurement's name and what the key adds to the host's files and condition."""
    return ("linearization", host.wind_ned_fps, trim_digest(host.trim_result))


def run_linearization(host: Any) -> StateSpace:
    """``host.linearize_matrices()`` at its trim, flown on a fresh host, cached.

    The run's ``host`` is not touched except that it is given the measured host's
    ``engine_model`` (:meth:`linearize_matrices` leaves it there, for whoever reads the
    host's engine identification, as ``vsim host`` does).

    Parameters
    ----------
    host : Host
        The run's JSBSim host, trimmed at the run's condition with its steady wind set
        (:func:`vsim.task.slot.apply_wind`) before the trim. Its aircraft, step,
        terrain, wind and trim make the key (with the host files and code, the
        condition and JSBSim's version: :func:`vsim.host.trim_schedule.host_digest`).

    Returns
    -------
    vsim.core.statespace.StateSpace
        The same matrices and names as ``host.linearize_matrices()`` would give.
    """
    trim = host.trim_result
    cond = trim.condition
    wind_fps = host.wind_ned_fps

    def measure(own: Any) -> tuple[StateSpace, dict[str, Any]]:
        # the run's host had its wind before its trim; its turbulence is off while it
        # linearizes and leaves the matrices alone (tests/test_lin_cache.py)
        own.set_wind(*wind_fps)
        trim_balanced(own, cond)  # as the run's host trimmed
        return own.linearize_matrices(), dict(own.engine_model)

    lin, engine = measured_on_own_host(host, cond, FOLDER, _what(host), measure,
                                       _to_json, _from_json)
    host.engine_model = dict(engine)
    return lin


def _to_json(found: tuple[StateSpace, dict[str, Any]]) -> dict[str, Any]:
    """The matrices as exact lists, the names, and the engine model."""
    lin, engine = found
    doc: dict[str, Any] = {k: np.asarray(getattr(lin, k)).tolist() for k in _MATRICES}
    doc.update({k: list(getattr(lin, k)) for k in _NAMES})
    doc["name"] = lin.name
    doc["shapes"] = {k: list(np.shape(getattr(lin, k))) for k in _MATRICES}
    doc["engine_model"] = engine
    return doc


def _from_json(doc: dict[str, Any]) -> tuple[StateSpace, dict[str, Any]]:
    """:func:`_to_json`'s dict back; a file of another layout raises KeyError/ValueError."""
    mats = [np.asarray(doc[k], dtype=float).reshape(doc["shapes"][k]) for k in _MATRICES]
    lin = StateSpace(*mats, *(tuple(doc[k]) for k in _NAMES), str(doc["name"]))
    engine = dict(doc["engine_model"])
    if not engine:
        raise ValueError("no engine model")
    return lin, engine
