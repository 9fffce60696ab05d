"""The evaluation cockpit's wheel and rudder pedals: travel and forces.

One place for the numbers the pilot model (vsim.task.pilot: where his hands and
feet stop) and the lateral response-feedback law (vsim.vss.feedback: full wheel
and full pedal scale the model's surfaces; the logged forces) must share.
Seed 001 Sec. 4 lists the lateral-directional feel: "delta_AS = +/-60 deg,
F_AS = +/-24 lb at full throw, F_RP/delta_RP = 82 lb/in" (Sec. 5 repeats the
wheel's stops and force). The pedals' travel is not given.
"""

from __future__ import annotations

WHEEL_MAX_DEG = 60.0  # seed 001 Sec. 4: aileron wheel stops at +/-60 deg
WHEEL_FULL_LB = 24.0  # seed 001 Sec. 4: 24 lb at full throw
PEDAL_LB_PER_IN = 82.0  # seed 001 Sec. 4: rudder pedal gradient 82 lb/in
#: EST pedal travel each way (the seed gives the force gradient only): full pedal
PEDAL_MAX_IN = 3.5
