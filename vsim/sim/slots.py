"""The loop's two seams: what fills the pilot slot and the lateral-law slot.

The loop (:mod:`vsim.sim.kernels.loop`) flies the shipped occupants compiled: the
ILS task's pilot (:class:`vsim.task.slot.IlsPilot`), the scenario's scripted inputs
(:class:`ScriptedPilot`, as a table of inceptors a frame), the response feedback
(:class:`vsim.vss.feedback.ResponseFeedback`) and the direct law
(:class:`vsim.vss.direct.DirectLateralLaw`). Any other object that meets
:class:`PilotSlot` or :class:`LateralSlot` is called from Python every frame (and,
for the lateral law, every host step): slower, the same loop.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Protocol, runtime_checkable

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.inceptors import Inceptors
from vsim.sim.scenario import Scenario

#: Columns of the inceptor table the compiled loop reads a row of each frame
#: (:meth:`ScriptedPilot.table`, or a Python pilot's answer written there).
INC_COLUMNS = ("stick_in", "wheel_deg", "pedal_in", "throttle", "stick_lb", "pitch_trim_deg",
               "computer_elevator_deg", "stick_by_force", "disengage", "done")


@runtime_checkable
class PilotSlot(Protocol):
    """The pilot slot: ``step`` answers the frame's inceptors; ``signals`` are logged.

    ``step(t_s, obs)`` gets the frame's time (s) and the host's measurements by name
    (``vsim.core.flight.MEASUREMENTS``) and returns :class:`vsim.core.inceptors.Inceptors`.
    ``done``: the task has ended (the run stops after the frame); ``disengage_requested``:
    the task hands the airplane to the safety pilot; ``bind_events(sink)`` sends the
    slot's events to ``sink(t_s, kind, message)``. ``signals`` keys are logged as
    ``pilot/<key>`` unless they name their own group (``ils/...``); ``meta`` (or None)
    goes into the run's metadata. :class:`BasePilot` gives the defaults.
    """

    signals: Mapping[str, float]

    @property
    def done(self) -> bool: ...

    @property
    def disengage_requested(self) -> bool: ...

    @property
    def meta(self) -> Mapping[str, Any] | None: ...

    def bind_events(self, sink: Callable[[float, str, str], None]) -> None: ...

    def step(self, t_s: float, obs: Mapping[str, float]) -> Inceptors: ...


class BasePilot:
    """A pilot-slot occupant's defaults: no task to end, no hand-over, no events."""

    signals: Mapping[str, float] = MappingProxyType({})
    done = False
    disengage_requested = False
    meta: Mapping[str, Any] | None = None

    def bind_events(self, sink: Callable[[float, str, str], None]) -> None:
        """No events of its own."""

    def step(self, t_s: float, obs: Mapping[str, float]) -> Inceptors:
        """Hands off: override."""
        return Inceptors()


@runtime_checkable
class LateralSlot(Protocol):
    """The lateral-law slot, in the loop's two rate groups.

    ``frame(inceptors, n_steps)`` once a frame; ``inner(j, beta_rad, p_rad_s,
    r_rad_s) -> (aileron_cmd_rad, rudder_cmd_rad)`` (absolute) at each of its host
    steps; ``signals`` (full names, e.g. ``vss/beta_sensed_deg``) present from
    construction on.
    """

    signals: Mapping[str, float]

    def frame(self, inceptors: Any, n_steps: int) -> None: ...

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]: ...


class StepOnlyLateral:
    """A lateral law with only ``step(meas, inc, t_s)``, in frames of one host step.

    The loop sets :attr:`obs` (the frame's measurements) and :attr:`t_s` before
    :meth:`frame`.
    """

    def __init__(self, law: Any) -> None:
        self.law = law
        self.obs: Mapping[str, float] = {}
        self.inc: Any = None
        self.t_s = 0.0

    @property
    def signals(self) -> Mapping[str, float]:
        return getattr(self.law, "signals", {})

    def frame(self, inc: Any, n_steps: int) -> None:
        self.inc = inc

    def inner(self, j: int, beta_rad: float, p_rad_s: float, r_rad_s: float
              ) -> tuple[float, float]:
        return self.law.step(self.obs, self.inc, self.t_s)


def lateral_slot(law: Any, frame_steps: int, where: str) -> LateralSlot:
    """``law`` as a :class:`LateralSlot` (a step-only law wrapped, if frames are 1 step).

    Raises
    ------
    VsimError
        A step-only law with frames of more than one host step; an object that is
        neither.
    """
    if isinstance(law, LateralSlot):
        return law
    if not callable(getattr(law, "step", None)):
        raise VsimError(f"{where}: the lateral law {type(law).__name__} has neither "
                        "frame()/inner() nor step()")
    if frame_steps != 1:
        raise VsimError(f"{where}: the lateral law {type(law).__name__} has no "
                        "frame()/inner(): it runs only with scenario.frame_hz = the host rate")
    return StepOnlyLateral(law)


class ScriptedPilot(BasePilot):
    """The scenario's ``[inputs]`` signals as a pilot (throttle is an increment on trim).

    Channels the scenario leaves out stay at their constant. ``stick_g`` is a stick
    input in g of the model's steady normal acceleration: the stick moves
    ``stick_g`` x ``in_per_g`` inches (the feel's Table II gradient), so one input
    file asks every configuration for the same manoeuvre. The loop reads
    :meth:`table`; :meth:`step` gives one frame's row as :class:`Inceptors`.
    """

    CHANNELS = ("computer_elevator_deg", "stick_in", "stick_lb", "stick_g", "wheel_deg",
                "pedal_in", "throttle", "pitch_trim_deg")

    def __init__(self, scenario: Scenario, throttle_trim: float,
                 in_per_g: float | None = None) -> None:
        if "stick_g" in scenario.inputs and not (in_per_g and math.isfinite(in_per_g)):
            raise VsimError(f"{scenario.path}: inputs.stick_g needs the feel's in/g; "
                            f"got {in_per_g!r}")
        self.moving = [(ch, scenario.inputs[ch]) for ch in self.CHANNELS if ch in scenario.inputs]
        self.throttle_trim = throttle_trim
        self.in_per_g = in_per_g
        self.by_force = "stick_lb" in scenario.inputs
        self.signals: dict[str, float] = {}

    def table(self, t_s: np.ndarray) -> np.ndarray:
        """The inceptors at the frame times ``t_s`` (s), one row each, :data:`INC_COLUMNS`."""
        out = np.zeros((len(t_s), len(INC_COLUMNS)))
        col = {name: i for i, name in enumerate(INC_COLUMNS)}
        out[:, col["throttle"]] = self.throttle_trim
        out[:, col["stick_by_force"]] = 1.0 if self.by_force else 0.0
        times = [float(t) for t in t_s]
        for ch, sig in self.moving:
            v = np.array([sig(t) for t in times], dtype=float)
            if ch == "throttle":
                out[:, col["throttle"]] = self.throttle_trim + v
            elif ch == "stick_g":
                out[:, col["stick_in"]] = self.in_per_g * v
            else:
                out[:, col[ch]] = v
        return out

    def step(self, t_s: float, obs: Mapping[str, float]) -> Inceptors:
        """The inceptors at ``t_s`` (``obs`` is not read: the script does not look)."""
        row = dict(zip(INC_COLUMNS, self.table(np.array([t_s]))[0].tolist(), strict=True))
        row.pop("disengage")
        row.pop("done")
        row["stick_by_force"] = bool(row["stick_by_force"])
        return Inceptors(**row)


def wing_leveler_on(scenario: Scenario, pilot: Any) -> bool:
    """Whether the scripted wing-leveler flies: the scenario asks and a script holds the slot.

    The leveler (:mod:`vsim.vss.wing_leveler`) is what a pilot holding the wings adds to
    a script (a :class:`ScriptedPilot`, or a subclass answering from Python); a pilot
    model or any other Python pilot flies his own wheel.
    """
    return bool(scenario.lat.wing_leveler) and isinstance(pilot, ScriptedPilot)


def wing_leveler_meta(scenario: Scenario, pilot: Any) -> dict[str, Any]:
    """The run metadata's ``wing_leveler``: on or off, the bank it holds, its gains."""
    from vsim.vss import wing_leveler as wl

    return {"on": wing_leveler_on(scenario, pilot),
            "bank_hold_deg": float(scenario.lat.bank_hold_deg),
            "k_phi_deg_per_deg": float(scenario.lat.leveler_k_phi_deg_per_deg),
            "k_p_deg_per_deg_s": float(scenario.lat.leveler_k_p_deg_per_deg_s),
            "wheel_limit_deg": wl.WHEEL_LIMIT_DEG}


def read_inceptors(inc: Inceptors) -> list[float]:
    """A pilot's answer as the first eight :data:`INC_COLUMNS`."""
    return [float(inc.stick_in), float(inc.wheel_deg), float(inc.pedal_in),
            float(inc.throttle), float(inc.stick_lb), float(inc.pitch_trim_deg),
            float(inc.computer_elevator_deg), 1.0 if inc.stick_by_force else 0.0]
