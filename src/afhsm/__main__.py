"""``python -m afhsm``: the package's command line (:mod:`afhsm.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
