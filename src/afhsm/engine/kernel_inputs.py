"""What the compiled loop reads of one run: :class:`KernelInputs`, made once with each
:class:`~afhsm.engine.setup.Setup` (which re-exports it) and passed whole to
:func:`afhsm.engine._kernel.run_one` by :meth:`KernelInputs.arguments`."""

from __future__ import annotations

import inspect
import math
from typing import NamedTuple

import numpy as np

from ..physics.model import WHEEL_SPEED_MODES
from . import _kernel as K

__all__ = ["KernelInputs"]


class KernelInputs(NamedTuple):
    """Everything of one setup that the compiled loop (:func:`afhsm.engine._kernel.run_one`) reads,
    built once when the :class:`Setup` is made and read-only; only the run's own arrays (the record,
    the accumulator, the adaptive state, the noise generator) and the record stride are not in it
    (:meth:`arguments` adds them).

    The fields are named as the kernel's parameters and come in its order.  Every array is a
    read-only view: of the Setup's ``friction``, ``dist``, ``x0`` and ``wd``, and of arrays made for
    it from the frozen ``spec``, ``nominal`` and ``plant`` and the configuration.  A Setup is frozen
    (a field cannot be re-assigned) and ``dataclasses.replace`` makes a new one with its own
    KernelInputs, so a Setup's KernelInputs is always the one its fields give.

    Attributes
    ----------
    cp : ndarray, shape (CP_SIZE,)
        Controller parameters (:meth:`afhsm.physics.controllers.ControllerSpec.as_array`).
    p_nom, p_true : ndarray, shape (8,)
        Nominal plant (Table 2) and the plant driven, ``[r, l, d, m1, m2, I1, I2, psi]`` SI units, rad
        (:meth:`afhsm.physics.model.RobotParams.as_array`).
    f : ndarray, shape (4,)
        Friction coefficients.
    eps : float
        The friction's smoothing speed, m/s.
    ws_mode : int
        How the wheel speeds enter the friction (``WHEEL_SPEED_MODES``).
    dist : ndarray, shape (4, 3)
        Disturbance rows: bias, amplitude, omega (rad/s), phase (rad) per axis.
    x0 : ndarray, shape (6,)
        Initial state [w, w_dot].
    wd : ndarray, shape (N, 9)
        Desired trajectory at the N control instants.
    dt : float
        The control step, s.
    substeps : int
        Plant RK4 steps per control step.
    bound_pos : float
        Position error bound that stops a run, m.
    bound_th : float
        Heading error bound that stops a run, rad.
    real : ndarray, shape (RL_SIZE,)
        Realism options (:func:`afhsm.engine._kernel.realism_array`); its seed seeds the noise.

    See Also
    --------
    Setup.inputs : a Setup's KernelInputs.
    Setup.run : runs the kernel on them.

    Examples
    --------
    >>> import copy, dataclasses, afhsm
    >>> from afhsm.engine.simulate import Setup
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> s = Setup.build("triangle", "afhsm", cfg)
    >>> k = s.inputs()
    >>> k.wd.shape[1], k.x0.shape, k.p_true.shape, k.dist.shape, k.dt, k.substeps
    (9, (6,), (8,), (4, 3), 0.001, 1)
    >>> k.wd.flags.writeable
    False
    >>> s2 = dataclasses.replace(s, plant=s.nominal)  # a new Setup: its own KernelInputs
    >>> bool((s2.inputs().p_true == s.nominal.as_array()).all()), s.inputs() is k
    (True, True)
    """

    cp: np.ndarray
    p_nom: np.ndarray
    p_true: np.ndarray
    f: np.ndarray
    eps: float
    ws_mode: int
    dist: np.ndarray
    x0: np.ndarray
    wd: np.ndarray
    dt: float
    substeps: int
    bound_pos: float
    bound_th: float
    real: np.ndarray

    @classmethod
    def of(cls, setup) -> KernelInputs:
        """Build them from the fields of ``setup``, a :class:`~afhsm.engine.setup.Setup` (done once, when
        it is made)."""
        cfg = setup.config
        fr = cfg["friction"]
        sim = cfg["simulation"]
        return cls(
            cp=_read_only(setup.spec.as_array()),
            p_nom=_read_only(setup.nominal.as_array()),
            p_true=_read_only(setup.plant.as_array()),
            f=_read_only(setup.friction),
            eps=float(fr["smoothing_speed"]),
            ws_mode=WHEEL_SPEED_MODES[fr["wheel_speed"]],
            dist=_read_only(setup.dist),
            x0=_read_only(setup.x0),
            wd=_read_only(setup.wd),
            dt=setup.dt,
            substeps=int(cfg["control"]["substeps"]),
            bound_pos=float(sim["position_error_bound"]),
            bound_th=math.radians(float(sim["heading_error_bound_deg"])),
            real=_read_only(K.realism_array(cfg.get("realism"))),
        )

    def arguments(self, kernel, **own) -> tuple:
        """``kernel``'s positional arguments: each parameter named as a field is that field, the
        others come from ``own`` (the run's own arrays).  The one place a kernel's order is spelled:
        its own signature.  A parameter that is neither, or an ``own`` entry that is no parameter (or is a
        field), raises ``TypeError``."""
        params = _parameters(kernel)
        wrong = sorted(
            (set(params) - set(own) - set(self._fields)) | (set(own) - set(params)) | (set(own) & set(self._fields))
        )
        if wrong:
            raise TypeError(f"{getattr(kernel, '__name__', kernel)}: not given or not its own: {wrong}")
        return tuple(own[p] if p in own else getattr(self, p) for p in params)


def _read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (``a`` itself keeps its flags)."""
    v = np.asarray(a).view()
    v.flags.writeable = False
    return v


def _parameters(kernel) -> tuple:
    """The parameter names of a compiled kernel (its Python function's), in order."""
    try:
        return _PARAMETERS[kernel]
    except KeyError:
        names = tuple(inspect.signature(getattr(kernel, "py_func", kernel)).parameters)
        return _PARAMETERS.setdefault(kernel, names)


_PARAMETERS: dict = {}
