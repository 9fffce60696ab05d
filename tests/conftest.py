"""Settings every test shares.

The user's calibrated gains (``vsim calibrate`` writes them to the user's cache, and runs
read them before the shipped ones) would make a developer's tests fly other gains than
CI's: the suite reads and writes its own empty gains folder instead, for itself and the
processes it starts. The compiled kernels' cache stays the user's (a new one would
recompile the loop in every session).
"""

from __future__ import annotations

import os
import tempfile

os.environ["VSIM_GAINS_DIR"] = tempfile.mkdtemp(prefix="vsim-test-gains-")
