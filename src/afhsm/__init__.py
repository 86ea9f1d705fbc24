"""Replication of the AFHSM trajectory-tracking study for a four-Mecanum-wheel AMR.

Public entry points: :func:`simulate`, :func:`simulate_batch`, :class:`RobotParams`,
:class:`DesiredTrajectory`, :func:`load_config`.  See README.md.
"""

from . import _numba_cache

_numba_cache.configure()  # before any cached numba function is defined (stale-kernel guard)

from .config import default_config, load_config, validate_config  # noqa: E402
from .model import RobotParams  # noqa: E402
from .simulate import SimulationDiverged, simulate, simulate_batch  # noqa: E402
from .trajectory import DesiredTrajectory  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "RobotParams",
    "DesiredTrajectory",
    "SimulationDiverged",
    "default_config",
    "load_config",
    "simulate",
    "simulate_batch",
    "validate_config",
]
