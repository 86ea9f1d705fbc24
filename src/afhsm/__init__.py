"""Replication of the AFHSM trajectory-tracking study for a four-Mecanum-wheel AMR.

Public entry points: :func:`simulate`, :func:`simulate_batch`, :class:`RobotParams`,
:class:`DesiredTrajectory`, :func:`load_config`.  See README.md.
"""

from .config import default_config, load_config, validate_config
from .engine.simulate import SimulationDiverged, simulate, simulate_batch
from .numerics import _numba_cache  # noqa: F401  first: fixes numba's target and keyed cache folder before any @njit
from .physics.model import RobotParams
from .physics.trajectory import DesiredTrajectory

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
