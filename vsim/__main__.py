"""``python -m vsim``: the ``vsim`` command line, for an environment without the console script."""

import sys

from vsim.cli.main import main

sys.exit(main())
