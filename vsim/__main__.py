"""``python -m vsim``: the ``vsim`` command line, for an environment without the console script."""

import sys

from vsim.cli import main

sys.exit(main())
