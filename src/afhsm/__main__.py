"""``python -m afhsm``: the package's command line (:mod:`afhsm.cli`)."""

import sys

from .cli import main

sys.exit(main())
