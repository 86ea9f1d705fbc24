"""``python -m afhsm.study.reference``: the command line (:func:`afhsm.study.reference.main`)."""

import sys

from . import main

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
