"""The evaluation cockpit's wheel and rudder pedals: travel and forces.

One place for the numbers the pilot model (vsim.task.pilot: where his hands and
feet stop) and the lateral response-feedback law (vsim.vss.feedback: full wheel
and full pedal scale the model's surfaces; the logged forces) must share.
Seed 001 Sec. 4 lists the lateral-directional feel: "delta_AS = +/-60 deg,
F_AS = +/-24 lb at full throw, F_RP/delta_RP = 82 lb/in" (Sec. 5 repeats the
wheel's stops and force). The pedals' travel is not given.
"""

from __future__ import annotations

from dataclasses import dataclass

WHEEL_MAX_DEG = 60.0  # seed 001 Sec. 4: aileron wheel stops at +/-60 deg
WHEEL_FULL_LB = 24.0  # seed 001 Sec. 4: 24 lb at full throw
PEDAL_LB_PER_IN = 82.0  # seed 001 Sec. 4: rudder pedal gradient 82 lb/in
#: EST pedal travel each way (the seed gives the force gradient only): full pedal
PEDAL_MAX_IN = 3.5


@dataclass
class Inceptors:
    """What the pilot (or a test script) does in a frame; docs/conventions.md signs.

    The first five are every pilot's: stick aft (in, pull positive), wheel (deg, right
    positive), pedals (in, right forward positive), throttle (0..1, absolute) and the
    stick force (lb, pull positive). The last three are a script's: the pitch-trim
    knob (deg of model elevator), a synthetic elevator straight into the analog
    computer (deg, not through the stick), and ``stick_by_force`` (the stick sits
    where ``stick_lb`` puts it through the spring, instead of at ``stick_in``). The
    field order is the compiled loop's inceptor row (``vsim.sim.slots.INC_COLUMNS``).
    """

    stick_in: float = 0.0
    wheel_deg: float = 0.0
    pedal_in: float = 0.0
    throttle: float = 0.0
    stick_lb: float = 0.0
    pitch_trim_deg: float = 0.0
    computer_elevator_deg: float = 0.0
    stick_by_force: bool = False
