"""vsim: emulate a variable-stability in-flight simulator.

A JSBSim airplane (the host) is made to fly like a linear model airplane
(the C-5A analog computer of CAL's 1965 B-26 programme, or any other model)
by pitch-angle model following and lateral-directional response feedback.
"""

__version__ = "0.2.0"
