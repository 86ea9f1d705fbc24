"""The setup of a run: a :class:`Setup` turns a validated configuration, a scenario name and a
controller name into the arrays the compiled kernel (:mod:`afhsm.engine._kernel`) needs: nominal and
true parameters, the desired trajectory sampled at the control instants, the disturbance, and a
:class:`~afhsm.physics.controllers.ControllerSpec` whose switching gain comes from
:func:`~afhsm.engine.design.design_switching_gains`.  The baselines "sm_tanh", "sta", "ct_lqr" and
"sm_int" get their documented gains the same way (:mod:`afhsm.engine.design`: boundary layer,
super-twisting gains, LQR gain, integral gain); every designed number is in ``Setup.gains``.
:meth:`Setup.run` is the one entry point to the compiled loop (:func:`afhsm.engine._kernel.run_one`);
:mod:`afhsm.engine.simulate` re-exports every name.
"""

from __future__ import annotations

import copy
import math
import struct
from dataclasses import astuple, dataclass, field

import numpy as np

from ..config import ValidatedConfig, resolve_config
from ..physics.controllers import CONTROLLERS, ControllerSpec
from ..physics.metrics import Window, new_acc
from ..physics.model import UNCERTAIN_PARAMS, WHEEL_SPEED_MODES, RobotParams
from ..physics.trajectory import DesiredTrajectory
from . import _kernel as K
from ._design import sample_trajectory
from .design import corner_bounds, design_boundary_layer, design_integral_gain, design_lqr_gain, switching_gains
from .kernel_inputs import KernelInputs

__all__ = ["Setup", "KernelInputs", "Prepared", "prepare", "SPEC_OVERRIDES", "LQR_OVERRIDES"]


#: overrides accepted by Setup.build / simulate / simulate_batch
SPEC_OVERRIDES = frozenset(
    {
        "gamma",
        "eta",
        "surface",
        "adaptation",
        "boundary_layer",
        "sta_k1",
        "sta_k2",
        "lqr_gain",
        "projection",
        "freeze_on_saturation",
        "int_gain",
    }
)


LQR_OVERRIDES = frozenset({"lqr_q", "lqr_r"})


def _hold_break(wd: np.ndarray, traj, dt: float) -> tuple:
    """``(k,)``: the first sample of the hold, where w_d_ddot jumps; ``()`` without a hold.

    Which sample of ``t = duration`` still belongs to the motion depends on the
    rounding of ``duration / dt``: the break is the sample within two of it where
    w_d_ddot changes most."""
    n = wd.shape[0]
    if not (0 < traj.duration < traj.t_final) or n < 3:
        return ()
    k0 = int(round(traj.duration / dt))
    ks = [k for k in range(k0 - 2, k0 + 3) if 1 <= k < n]
    if not ks:
        return ()
    return (max(ks, key=lambda k: float(np.abs(wd[k, 6:9] - wd[k - 1, 6:9]).sum())),)


def _same(a, b) -> bool:
    """Whether two inputs of a setup step are the same, bit for bit: same types, same keys, the
    same float bits (so ``-0.0`` is not ``0.0``), arrays of the same dtype, shape and bytes."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float):
        return struct.pack("<d", a) == struct.pack("<d", b)
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, RobotParams):
        return _same(astuple(a), astuple(b))
    return a == b


@dataclass(frozen=True, eq=False)
class Prepared:
    """What :meth:`Setup.build` derives from a configuration and a scenario before any controller:
    the desired trajectory sampled on the control grid and the a priori design (:func:`prepare`).

    Built once for a point and passed to every Setup of it (``Setup.build(prepared=...)``: SM and
    AFHSM, every gain rule, every seed); the next point of a search that moves one choice is
    ``prepare(scenario, cfg, near=...)``, which recomputes only the steps whose inputs the move
    changed.  ``wd`` (n_steps, 9), ``bounds`` (:func:`afhsm.engine.design.corner_bounds`) and ``design``
    (:func:`afhsm.engine.design.switching_gains`, ``Setup.design``) each keep the inputs they were
    computed from (``samples_from``, ``bounds_from``, ``design_from``; :meth:`check`).  Read-only: shared.
    """

    scenario: str
    samples_from: tuple
    wd: np.ndarray
    bounds_from: tuple
    bounds: dict
    design_from: tuple
    design: dict

    def check(self, config, scenario: str) -> None:
        """Raise ValueError unless this is what :func:`prepare` computes for ``config`` and ``scenario``."""
        self._check(_Steps(resolve_config(config), scenario), scenario)

    def _check(self, steps: _Steps, scenario: str) -> None:
        if not (
            scenario == self.scenario
            and _same(steps.samples_from, self.samples_from)
            and _same(steps.bounds_from(self.wd), self.bounds_from)
            and _same(steps.design_from, self.design_from)
        ):
            raise ValueError(
                f"Setup.build(prepared=...): prepared for scenario {self.scenario!r} of another configuration, "
                f"not for {scenario!r} of this one"
            )


class _Steps:
    """The inputs of the sampling and the a priori design of ``cfg`` and ``scenario``: the one place that reads them."""

    def __init__(self, cfg, scenario: str):
        self.cfg = cfg
        self.traj = DesiredTrajectory.from_config(cfg, scenario)
        self.nominal = RobotParams.from_config(cfg["robot"])
        self.u = u = float(cfg["uncertainty"])
        dirs = cfg["uncertainty_direction"]
        self.plant = self.nominal.perturbed({k: 1.0 + u * float(dirs.get(k, 1.0)) for k in UNCERTAIN_PARAMS})
        ctl = cfg["control"]
        self.dt = 1.0 / float(ctl["rate_hz"])
        self.n_steps = int(round(self.traj.t_final / self.dt))  # motion, then the hold
        if self.n_steps < 2:
            raise ValueError(f"control.rate_hz={ctl['rate_hz']!r} gives fewer than 2 steps")
        self.times = np.arange(self.n_steps) * self.dt
        # copies: a configuration changed in place later cannot change what a Prepared was built from
        sections = copy.deepcopy((cfg["scenarios"][scenario], cfg["trajectory"]))
        self.samples_from = (*sections, self.dt, self.n_steps)
        dcfg = cfg["disturbance"]  # (4, 3): bias, amplitude, omega, phase (rad)
        self.dist = np.array(
            [dcfg["bias"], dcfg["amplitude"], dcfg["omega"], np.radians(dcfg["phase_deg"])], dtype=np.float64
        )
        self.friction = np.asarray(cfg["friction"]["f"], dtype=np.float64)
        sta_rb = cfg["robustness"]["baseline_settings"]["sta_rate_bound"]
        self.design_from = (float(ctl["gain_margin"]), str(sta_rb))

    def pass_kwargs(self, wd) -> dict:
        """The keyword arguments of :func:`corner_bounds` besides the plant, the box and the samples."""
        fr, ctl = self.cfg["friction"], self.cfg["control"]
        return dict(
            friction=self.friction,
            smoothing_speed=float(fr["smoothing_speed"]),
            wheel_speed_mode=WHEEL_SPEED_MODES[fr["wheel_speed"]],
            dist=self.dist,
            sigma=float(ctl["sigma"]),
            tau_wheel_max=float(ctl["tau_wheel_max"]),
            # the start of the hold: w_d_ddot jumps there (afhsm.engine.design.corner_bounds)
            breaks=_hold_break(wd, self.traj, self.dt),
        )

    def bounds_from(self, wd) -> tuple:
        return (self.nominal, self.u, self.pass_kwargs(wd))


def prepare(scenario: str, config=None, *, near: Prepared | None = None) -> Prepared:
    """The sampled trajectory and the a priori design of ``scenario`` under ``config`` (:class:`Prepared`).

    Parameters
    ----------
    scenario : str
        A key of ``config['scenarios']``.
    config : ValidatedConfig, dict, path or None
        As :func:`afhsm.config.resolve_config`.
    near : Prepared, optional
        Of a neighbouring configuration: each step whose inputs equal its inputs bit for bit is
        taken from it (the same objects), the others computed; the same numbers as without it.

    Returns
    -------
    Prepared
        For ``Setup.build(scenario, controller, config, prepared=...)``.

    Raises
    ------
    ValueError
        An unknown scenario, a rate giving fewer than 2 steps, or no a priori design (as
        :meth:`Setup.build`).

    Examples
    --------
    >>> import afhsm
    >>> from afhsm.config import resolve_config
    >>> cfg = resolve_config(None)
    >>> p = prepare("triangle", cfg)
    >>> s = Setup.build("triangle", "afhsm", cfg, prepared=p)
    >>> s.wd is p.wd, s.design is p.design
    (True, True)
    """
    cfg = resolve_config(config)
    steps = _Steps(cfg, scenario)
    # each step is lent only when its own inputs and every earlier step's are the same
    same = near is not None and near.scenario == scenario and _same(steps.samples_from, near.samples_from)
    wd = near.wd if same else sample_trajectory(steps.traj, steps.times)  # = traj.sample(times)
    bounds_from = steps.bounds_from(wd)
    same = same and _same(bounds_from, near.bounds_from)
    bounds = near.bounds if same else corner_bounds(steps.nominal, steps.u, wd, steps.times, **bounds_from[2])
    same = same and _same(steps.design_from, near.design_from)  # the pass does not see the margin
    design = near.design if same else switching_gains(bounds, *steps.design_from)
    return Prepared(scenario, steps.samples_from, wd, bounds_from, bounds, steps.design_from, design)


@dataclass(frozen=True)
class Setup:
    """Everything one scenario x controller run needs (built by :meth:`build`).

    Attributes
    ----------
    scenario, controller : str
        The run's scenario (a key of ``config['scenarios']``) and controller.
    config : ValidatedConfig
        The configuration it was built from.
    nominal, plant : RobotParams
        The controller's model (Table 2) and the perturbed plant it drives.
    trajectory : DesiredTrajectory
        The scenario's desired motion.
    spec : ControllerSpec
        The controller's settings, gains included.
    dt : float
        Control step, s (``1 / control.rate_hz``).
    n_steps : int
        Control steps of the run (motion, then the hold).
    wd : ndarray, shape (n_steps, 9)
        Desired trajectory at the control instants (read-only: shared between Setups).
    x0 : ndarray, shape (6,)
        Initial state [x m, y m, theta rad, and their rates].
    dist : ndarray, shape (4, 3)
        Disturbance rows: bias, amplitude, omega (rad/s), phase (rad) per axis.
    friction : ndarray, shape (4,)
        Friction coefficients.
    gains : dict
        Every designed number (switching gains per controller, boundary layer, LQR, ...).
    design : dict
        The ``design_switching_gains`` result, reusable by another :meth:`build`.
    kernel : KernelInputs
        What the compiled loop reads of it, made with the Setup (:meth:`inputs`).

    A Setup is frozen: ``dataclasses.replace(setup, plant=...)`` makes a modified one, with its own
    :class:`KernelInputs`.  The configuration is read when the Setup is made; changing it afterwards
    changes nothing of the Setup (build another).

    See Also
    --------
    simulate : builds a Setup and runs it with a record.
    simulate_batch : builds a Setup and runs it for B plants.

    Examples
    --------
    >>> import copy, afhsm
    >>> from afhsm.engine.simulate import Setup
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> s = Setup.build("short", "afhsm", cfg)
    >>> s.n_steps, s.wd.shape, s.dt
    (22000, (22000, 9), 0.001)
    >>> status, stop, acc, Lam = s.run()
    >>> status, stop, Lam.shape
    (0, 22000, (3, 7))
    """

    scenario: str
    controller: str
    config: ValidatedConfig
    nominal: RobotParams
    plant: RobotParams
    trajectory: DesiredTrajectory
    spec: ControllerSpec
    dt: float
    n_steps: int
    wd: np.ndarray  # (n_steps, 9)
    x0: np.ndarray  # (6,)
    dist: np.ndarray  # (4, 3): bias, amplitude, omega, phase (rad)
    friction: np.ndarray  # (4,)
    gains: dict = field(default_factory=dict)
    design: dict = field(default_factory=dict, repr=False)  # design_switching_gains output (reusable)
    kernel: KernelInputs = field(init=False, repr=False, compare=False)  # made from the fields above

    def __post_init__(self):
        # once per Setup, dataclasses.replace included (a frozen Setup cannot change after it)
        object.__setattr__(self, "kernel", KernelInputs.of(self))

    @classmethod
    def build(cls, scenario: str, controller: str, config=None, *, design=None, prepared=None, **overrides) -> Setup:
        """Assemble a run from the configuration.

        ``overrides`` may replace ``gamma`` (3,), ``eta``, ``surface``,
        ``adaptation``, ``boundary_layer`` (scalar or (3,)), ``sta_k1``, ``sta_k2``
        (3,), ``lqr_gain`` (2,), ``projection`` or ``freeze_on_saturation`` of the
        controller spec; for "ct_lqr" also the LQR weights ``lqr_q`` (diagonal (2,)
        or (2, 2)) and ``lqr_r``, from which K is redesigned (``lqr_gain`` wins).  For
        "sm_tanh" the boundary layer follows the gamma in use (factor x gamma x dt) unless
        ``boundary_layer`` is given.

        ``design``: the ``design_switching_gains`` result of an earlier Setup of the
        same config and scenario (``setup.design``); reusing it skips the a priori
        evaluation, which does not depend on the controller (the multiverse builds
        SM and AFHSM of a point from one design).  ``config``: as
        :func:`afhsm.config.resolve_config` (a dict, a path or None = the default); a
        :class:`afhsm.config.ValidatedConfig` is used as is (validation walks the whole
        configuration with JSON Schema and checks every scenario's run: the multiverse
        validates each point once, not once per run of it).

        Parameters
        ----------
        scenario : str
            A key of ``config['scenarios']``.
        controller : {"sm", "afhsm", "sm_tanh", "sta", "ct_lqr", "sm_int"}
            The controller (:data:`afhsm.physics.controllers.CONTROLLERS`).
        config : ValidatedConfig, dict, path or None
            As :func:`afhsm.config.resolve_config`; None is the default configuration.
        design : dict, optional
            ``setup.design`` of an earlier Setup of the same config and scenario.
        prepared : Prepared, optional
            This config's and scenario's :func:`prepare`, shared by every Setup of a point; checked
            (a Prepared of another configuration raises ValueError).  ``design`` wins over its design.
        **overrides
            Controller-spec entries (``SPEC_OVERRIDES``) and, for "ct_lqr", ``lqr_q``
            and ``lqr_r`` (``LQR_OVERRIDES``), as above.

        Returns
        -------
        Setup
            Ready to :meth:`run`; its ``wd`` and ``design`` may be shared with other
            Setups (``design`` and ``prepared``) and are read-only.

        Raises
        ------
        ValueError
            An unknown scenario, controller or override, an LQR override for another
            controller, a rate giving fewer than 2 steps, or a configuration the schema
            rejects.

        See Also
        --------
        afhsm.config.resolve_config, afhsm.engine.design.switching_gains

        Examples
        --------
        >>> import afhsm
        >>> from afhsm.engine.simulate import Setup
        >>> s = Setup.build("triangle", "sm", afhsm.default_config(), gamma=(1.0, 1.0, 2.0))
        >>> s.spec.gamma
        (1.0, 1.0, 2.0)
        >>> Setup.build("triangle", "pid")
        Traceback (most recent call last):
        ...
        ValueError: unknown controller 'pid'; expected one of [...]
        """
        cfg = resolve_config(config)
        if controller not in CONTROLLERS:
            raise ValueError(f"unknown controller {controller!r}; expected one of {sorted(CONTROLLERS)}")
        steps = _Steps(cfg, scenario)
        traj, nominal, plant, dt, n_steps = steps.traj, steps.nominal, steps.plant, steps.dt, steps.n_steps
        ctl = cfg["control"]
        if prepared is not None:  # the point's one sampling and a priori design
            prepared._check(steps, scenario)
        elif design is None:  # a caller without one: this Setup's own
            prepared = prepare(scenario, cfg)
        if prepared is not None:
            wd = prepared.wd
            design = prepared.design if design is None else design
        else:  # a design given without its Prepared: the samples only
            wd = sample_trajectory(traj, steps.times)  # = traj.sample(times)
        dist, friction = steps.dist, steps.friction
        pose = cfg["scenarios"][scenario]["initial_pose"]
        x0 = np.array([pose[0], pose[1], math.radians(pose[2]), 0.0, 0.0, 0.0])
        gains = dict(design)
        # settings of the baselines and of the anti-windup bound (config robustness.*)
        rb = cfg["robustness"]
        bset = rb["baseline_settings"]
        gains["boundary_layer"] = design_boundary_layer(
            gains["sm_tanh"], dt, factor=float(bset["boundary_layer_factor"])
        )
        gains["projection_suggested"] = float(rb["saturation"]["projection_factor"]) * float(
            gains["lambda_o_sup"].max()
        )
        unknown = set(overrides) - SPEC_OVERRIDES - LQR_OVERRIDES
        if unknown:
            raise ValueError(f"unknown override(s) {sorted(unknown)}")
        lqr_w = {k: overrides.pop(k) for k in LQR_OVERRIDES & set(overrides)}
        if lqr_w and controller != "ct_lqr":
            raise ValueError(f"override(s) {sorted(lqr_w)} apply to 'ct_lqr' only, not {controller!r}")
        # sm_int: SM + integral action, designed as AFHSM (afhsm.engine.design.design_integral_gain)
        gains["sm_int"] = np.asarray(gains["afhsm"], dtype=np.float64).copy()
        gains["sm_int_ki"] = design_integral_gain(float(ctl["adaptation_rate"]), ctl["fuzzy_centres"])
        kw = _spec_settings(controller, cfg, gains, overrides, lqr_w, dt)
        spec = ControllerSpec(controller, **kw)
        return cls(  # and its KernelInputs (__post_init__)
            scenario, controller, cfg, nominal, plant, traj, spec, dt, n_steps, wd, x0, dist, friction, gains, design
        )

    def inputs(self) -> KernelInputs:
        """What the compiled loop reads of this setup, single and batch runs alike (:class:`KernelInputs`,
        made with the Setup: ``self.kernel``)."""
        return self.kernel

    def kernel_args(self, rec, acc, Lam, every: int = 1) -> tuple:
        """The arguments of :func:`afhsm.engine._kernel.run_one` for this setup, in its order.

        ``rec`` (ceil(N/every), NREC) or (0, NREC) receives the record, ``acc``
        the metric accumulator (:meth:`new_acc`), ``Lam`` (3, 7) the adaptive parameters (in and out).
        The noise generator is a fresh one of ``realism.seed`` (:func:`afhsm.engine._kernel.noise_generator`):
        the same arguments give the same run.
        """
        k = self.kernel
        rng = K.noise_generator(k.real[K.RL_SEED])
        return k.arguments(K.run_one, every=every, rec=rec, acc=acc, Lam=Lam, rng=rng)

    def new_acc(self, batch: int | None = None) -> np.ndarray:
        """A zeroed metric accumulator for this setup's runs (:func:`afhsm.physics.metrics.new_acc`,
        the settled-window rule of ``metrics`` in the configuration)."""
        return new_acc(self.n_steps, self.dt, Window.of(self.config), batch)

    def run(self, rec=None, every: int = 1) -> tuple[int, int, np.ndarray, np.ndarray]:
        """Run the compiled closed loop once: the one entry point to :func:`afhsm.engine._kernel.run_one`.

        Parameters
        ----------
        rec : ndarray, shape (ceil(n_steps / every), NREC), optional
            Filled with every ``every``-th step (columns: ``_kernel.REC_LAYOUT``); None
            records nothing (metrics only).
        every : int
            Record stride, control steps.

        Returns
        -------
        status : int
            The kernel's status: ``_kernel.OK`` (0), ``NONFINITE`` or ``ERROR_BOUND``.
        stop : int
            The control step it stopped at (``n_steps`` when it ran to the end).
        acc : ndarray, shape (NACC + NBLK nb,)
            The metric accumulator (:meth:`new_acc`; :func:`afhsm.physics.metrics.finalize` reads it).
        Lam : ndarray, shape (3, 7)
            The final adaptive parameters.

        See Also
        --------
        run_metrics : the metrics of one run; simulate : with a record.
        """
        rec = np.zeros((0, K.NREC)) if rec is None else rec
        acc, Lam = self.new_acc(), np.zeros((3, 7))
        status, stop = K.run_one(*self.kernel_args(rec, acc, Lam, every))
        return int(status), int(stop), acc, Lam

    def describe_stop(self, status: int, step: int) -> str:
        what = "state became non-finite" if status == K.NONFINITE else "tracking error left its bound"
        sim = self.config["simulation"]
        return (
            f"scenario={self.scenario!r} controller={self.controller!r} (surface={self.spec.surface}, "
            f"adaptation={self.spec.adaptation}): {what} at t={step * self.dt:.3f} s "
            f"(bounds: position {sim['position_error_bound']} m, heading "
            f"{sim['heading_error_bound_deg']} deg)"
        )


def _spec_settings(controller: str, cfg, gains: dict, overrides: dict, lqr_w: dict, dt: float) -> dict:
    """:meth:`Setup.build`'s controller-spec entries: the configured settings, the designed gains of
    ``controller`` (for "ct_lqr" the LQR design, which it adds to ``gains``), then ``overrides``."""
    ctl = cfg["control"]
    fr = cfg["friction"]
    bset = cfg["robustness"]["baseline_settings"]
    gamma = gains[controller] if controller in ("sm", "afhsm", "sm_tanh", "sm_int") else np.zeros(3)
    kw = dict(
        gamma=tuple(gamma),
        eta=float(ctl["adaptation_rate"]),
        sigma=float(ctl["sigma"]),
        tau_wheel_max=float(ctl["tau_wheel_max"]),
        centres=tuple(ctl["fuzzy_centres"]),
        surface=ctl["surface"],
        adaptation=ctl["adaptation"],
        wheel_speed=fr["wheel_speed"],
    )  # p of Eq 18 as the plant
    if controller == "afhsm" and ctl["membership_scaling"] == "error_scale":
        kw["input_scale"] = tuple(ctl["membership_input_scale"])  # afhsm.physics.fuzzy: mu(e_j / s_j)
    if controller == "sm_tanh":
        # the layer is factor x gamma x dt of the gamma in use, so a gamma override scales it too
        g_used = overrides.get("gamma", gains["sm_tanh"])
        kw["boundary_layer"] = tuple(design_boundary_layer(g_used, dt, factor=float(bset["boundary_layer_factor"])))
    elif controller == "sta":
        kw["sta_k1"], kw["sta_k2"] = tuple(gains["sta_k1"]), tuple(gains["sta_k2"])
    elif controller == "sm_int":
        kw["int_gain"] = tuple(gains["sm_int_ki"])
    elif controller == "ct_lqr":
        lqr = design_lqr_gain(lqr_w.get("lqr_q", tuple(bset["lqr_q"])), lqr_w.get("lqr_r", float(bset["lqr_r"])))
        gains.update({"ct_lqr_K": lqr["K"], "ct_lqr_Q": lqr["Q"], "ct_lqr_R": lqr["R"], "ct_lqr_poles": lqr["poles"]})
        kw["lqr_gain"] = tuple(lqr["K"])
    kw.update(overrides)
    return kw
