"""The ILS task's command to the pilot model, as the compiled laws lay it out.

The task (:mod:`vsim.task.task_law`) writes it each frame and the pilot
(:mod:`vsim.task.pilot_law`) reads it: a float64[``CMD_SIZE``] with a slot per field
of :class:`vsim.task.pilot.Command`, NaN where the field is None.
"""

from __future__ import annotations

CMD_HDOT = 0  # h_dot_cmd_fps
CMD_VT = 1  # vt_cmd_fps
CMD_TRACK = 2  # track_cmd_deg, NaN = None
CMD_PHI = 3  # phi_cmd_deg, NaN = None
CMD_WHEEL = 4  # wheel_deg, NaN = None
CMD_THROTTLE = 5  # throttle, NaN = None
CMD_PITCH_BIAS = 6  # pitch_bias_deg
CMD_PATH_GAIN = 7  # path_gain_scale
CMD_SIZE = 8
