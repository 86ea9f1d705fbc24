"""``python -m afhsm.report``: the command ``afhsm report render``."""

import sys

from .page import main

if __name__ == "__main__":
    sys.exit(main())
