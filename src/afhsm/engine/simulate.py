"""Closed-loop simulation: ``afhsm.simulate(scenario, controller, config=None)``.

A :class:`Setup` turns a validated configuration, a scenario name and a
controller name into the arrays the compiled kernel (:mod:`afhsm.engine._kernel`)
needs: nominal and true parameters, the desired trajectory sampled at the
control instants, the disturbance, and a :class:`~afhsm.physics.controllers.ControllerSpec`
whose switching gain comes from :func:`~afhsm.engine.design.design_switching_gains`.
The baselines "sm_tanh", "sta", "ct_lqr" and "sm_int" get their documented gains the same
way (:mod:`afhsm.engine.design`: boundary layer, super-twisting gains, LQR gain, integral gain);
every designed number is in ``Setup.gains``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import typed

from ..config import ValidatedConfig, config_hash, resolve_config
from ..physics.controllers import CONTROLLERS, ControllerSpec
from ..physics.metrics import Window, accumulated, finalize, new_acc
from ..physics.model import UNCERTAIN_PARAMS, WHEEL_SPEED_MODES, RobotParams
from ..physics.trajectory import DesiredTrajectory
from ..plumbing._io import atomic_savez
from . import _kernel as K
from . import _lanes
from ._design import sample_trajectory
from .design import corner_bounds, design_boundary_layer, design_integral_gain, design_lqr_gain, switching_gains

__all__ = [
    "Setup",
    "SimulationResult",
    "BatchResult",
    "SimulationDiverged",
    "simulate",
    "simulate_batch",
    "run_metrics",
]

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


class SimulationDiverged(RuntimeError):
    """A run whose state became non-finite or whose tracking error left its bound."""


# Setup.build memoises the two deterministic, input-keyed steps of its setup: the
# trajectory sampled on the control grid (keyed by the scenario and
# trajectory sections, dt and the step count) and the a priori design: its pass over the
# samples (corner_bounds, keyed by those plus every input of it) and the gains from that
# pass and the margin (switching_gains).  A hit returns the very object computed
# before -- the same numbers, bit for bit -- so Setup.wd and Setup.design are shared
# between Setups and must be treated as read-only.  The multiverse's points repeat both
# often (SM and AFHSM, the other scenario's choices, Morris steps along choices that do
# not enter them).  A few entries only: a sampled trajectory is 72 bytes per step.
_WD_CACHE: dict = {}
_BOUNDS_CACHE: dict = {}
_DESIGN_CACHE: dict = {}
_CACHE_SIZE = {id(_WD_CACHE): 2, id(_BOUNDS_CACHE): 8, id(_DESIGN_CACHE): 8}


def _cached(cache: dict, key, compute):
    """``cache[key]``, computed by ``compute()`` on a miss (oldest entry dropped when full)."""
    try:
        value = cache.pop(key)
    except KeyError:
        value = compute()
        while len(cache) >= _CACHE_SIZE[id(cache)]:
            cache.pop(next(iter(cache)))
    cache[key] = value  # most recently used last
    return value


def clear_setup_caches() -> None:
    """Forget the memoised trajectory samples and a priori designs of :meth:`Setup.build`."""
    _WD_CACHE.clear()
    _BOUNDS_CACHE.clear()
    _DESIGN_CACHE.clear()


class KernelInputs(NamedTuple):
    """What the compiled loop (:func:`afhsm.engine._kernel.run_one`) reads of one setup, built by
    :meth:`Setup.inputs`; the plant, the disturbance, the record, the accumulator and the
    adaptive state are the run's own (:meth:`Setup.kernel_args`).

    Attributes
    ----------
    cp : (CP_SIZE,) controller parameters (:meth:`afhsm.physics.controllers.ControllerSpec.as_array`)
    p_nom : (8,) nominal plant, Table 2 (:meth:`afhsm.physics.model.RobotParams.as_array`)
    f : (4,) friction coefficients; eps : float, m/s, the friction's smoothing speed
    ws_mode : int, how the wheel speeds enter the friction (``WHEEL_SPEED_MODES``)
    x0 : (6,) initial state [w, w_dot]; wd : (N, 9) desired trajectory at the control instants
    dt : float, s, the control step; substeps : int, plant RK4 steps per control step
    bound_pos : float, m, and bound_th : float, rad, the error bounds that stop a run
    real : (RL_SIZE,) realism options (:func:`afhsm.engine._kernel.realism_array`)

    See Also
    --------
    Setup.inputs : builds it.
    Setup.kernel_args : adds the run's own arrays, in the kernel's order.

    Examples
    --------
    >>> import copy, afhsm
    >>> from afhsm.engine.simulate import Setup
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> k = Setup.build("triangle", "afhsm", cfg).inputs()
    >>> k.wd.shape[1], k.x0.shape, k.dt, k.substeps
    (9, (6,), 0.001, 1)
    """

    cp: np.ndarray
    p_nom: np.ndarray
    f: np.ndarray
    eps: float
    ws_mode: int
    x0: np.ndarray
    wd: np.ndarray
    dt: float
    substeps: int
    bound_pos: float
    bound_th: float
    real: np.ndarray


@dataclass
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

    @classmethod
    def build(cls, scenario: str, controller: str, config=None, *, design=None, **overrides) -> Setup:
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
        **overrides
            Controller-spec entries (``SPEC_OVERRIDES``) and, for "ct_lqr", ``lqr_q``
            and ``lqr_r`` (``LQR_OVERRIDES``), as above.

        Returns
        -------
        Setup
            Ready to :meth:`run`; its ``wd`` and ``design`` may be shared with other
            Setups (memoised) and are read-only.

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
        traj = DesiredTrajectory.from_config(cfg, scenario)
        nominal = RobotParams.from_config(cfg["robot"])
        u = float(cfg["uncertainty"])
        dirs = cfg["uncertainty_direction"]
        plant = nominal.perturbed({k: 1.0 + u * float(dirs.get(k, 1.0)) for k in UNCERTAIN_PARAMS})
        ctl = cfg["control"]
        dt = 1.0 / float(ctl["rate_hz"])
        n_steps = int(round(traj.t_final / dt))  # motion, then the hold
        if n_steps < 2:
            raise ValueError(f"control.rate_hz={ctl['rate_hz']!r} gives fewer than 2 steps")
        times = np.arange(n_steps) * dt
        traj_key = (repr(cfg["scenarios"][scenario]), repr(cfg["trajectory"]), dt, n_steps)
        wd = _cached(_WD_CACHE, traj_key, lambda: sample_trajectory(traj, times))  # = traj.sample(times)
        dcfg = cfg["disturbance"]
        dist = np.array(
            [dcfg["bias"], dcfg["amplitude"], dcfg["omega"], np.radians(dcfg["phase_deg"])], dtype=np.float64
        )
        fr = cfg["friction"]
        friction = np.asarray(fr["f"], dtype=np.float64)
        pose = cfg["scenarios"][scenario]["initial_pose"]
        x0 = np.array([pose[0], pose[1], math.radians(pose[2]), 0.0, 0.0, 0.0])
        # a priori gains from each controller's stability condition
        if design is None:
            dkw = dict(
                friction=friction,
                smoothing_speed=float(fr["smoothing_speed"]),
                wheel_speed_mode=WHEEL_SPEED_MODES[fr["wheel_speed"]],
                dist=dist,
                sigma=float(ctl["sigma"]),
                tau_wheel_max=float(ctl["tau_wheel_max"]),
                # the start of the hold: w_d_ddot jumps there (afhsm.engine.design.corner_bounds)
                breaks=_hold_break(wd, traj, dt),
            )
            margin = float(ctl["gain_margin"])
            sta_rb = str(cfg["robustness"]["baseline_settings"]["sta_rate_bound"])
            key = (
                traj_key,
                nominal,
                u,
                repr({k: (v.tobytes() if isinstance(v, np.ndarray) else v) for k, v in dkw.items()}),
            )
            # the pass over the samples does not see the margin: a new margin alone reuses it
            bounds = _cached(_BOUNDS_CACHE, key, lambda: corner_bounds(nominal, u, wd, times, **dkw))
            design = _cached(_DESIGN_CACHE, (key, margin, sta_rb), lambda: switching_gains(bounds, margin, sta_rb))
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
            gains.update(
                {"ct_lqr_K": lqr["K"], "ct_lqr_Q": lqr["Q"], "ct_lqr_R": lqr["R"], "ct_lqr_poles": lqr["poles"]}
            )
            kw["lqr_gain"] = tuple(lqr["K"])
        kw.update(overrides)
        spec = ControllerSpec(controller, **kw)
        return cls(
            scenario, controller, cfg, nominal, plant, traj, spec, dt, n_steps, wd, x0, dist, friction, gains, design
        )

    def inputs(self) -> KernelInputs:
        """What the compiled loop reads of this setup, single and batch runs alike (:class:`KernelInputs`)."""
        cfg = self.config
        fr = cfg["friction"]
        sim = cfg["simulation"]
        return KernelInputs(
            cp=self.spec.as_array(),
            p_nom=self.nominal.as_array(),
            f=self.friction,
            eps=float(fr["smoothing_speed"]),
            ws_mode=WHEEL_SPEED_MODES[fr["wheel_speed"]],
            x0=self.x0,
            wd=self.wd,
            dt=self.dt,
            substeps=int(cfg["control"]["substeps"]),
            bound_pos=float(sim["position_error_bound"]),
            bound_th=math.radians(float(sim["heading_error_bound_deg"])),
            real=K.realism_array(cfg.get("realism")),
        )

    def kernel_args(self, rec, acc, Lam, every: int = 1) -> tuple:
        """The arguments of :func:`afhsm.engine._kernel.run_one` for this setup, in its order.

        ``rec`` (ceil(N/every), NREC) or (0, NREC) receives the record, ``acc``
        the metric accumulator (:meth:`new_acc`), ``Lam`` (3, 7) the adaptive parameters (in and out).
        The noise generator is a fresh one of ``realism.seed`` (:func:`afhsm.engine._kernel.noise_generator`):
        the same arguments give the same run.
        """
        k = self.inputs()
        return (
            k.cp,
            k.p_nom,
            self.plant.as_array(),
            k.f,
            k.eps,
            k.ws_mode,
            self.dist,
            k.x0,
            k.wd,
            k.dt,
            k.substeps,
            every,
            rec,
            acc,
            k.bound_pos,
            k.bound_th,
            Lam,
            k.real,
            K.noise_generator(k.real[K.RL_SEED]),
        )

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


def record_stride(record, default: int) -> int:
    """Every how many control steps a run records: 0 for ``None``/``False`` (no record),
    ``default`` (the config's ``simulation.record_every``) for ``"config"``/``True``, 1 for
    ``"all"``, else ``record`` itself (a positive int); ``ValueError`` for anything else.

    Examples
    --------
    >>> [record_stride(r, 10) for r in (None, "config", "all", 5)]
    [0, 10, 1, 5]
    >>> record_stride(0, 10)
    Traceback (most recent call last):
    ...
    ValueError: record=0; expected 'all', 'config', a positive int or None
    """
    if record is None or record is False:
        return 0
    if record is True or record == "config":
        return default
    if record == "all":
        return 1
    if isinstance(record, (int, np.integer)) and not isinstance(record, bool) and record >= 1:
        return int(record)
    raise ValueError(f"record={record!r}; expected 'all', 'config', a positive int or None")


@dataclass
class SimulationResult:
    """Time series and metrics of one closed-loop run (what :func:`simulate` returns).

    Arrays (n = recorded samples): ``t (n,)`` s; ``w, w_dot, w_d, w_d_dot (n, 3)``;
    ``tau (n, 3)`` generalised force applied (N, N, N m); ``tau_wheel (n, 4)`` N m;
    ``zeta_dot (n, 4)`` wheel speeds, rad/s;
    ``S1, S2, lambda_hat, lambda_o, tau_w, delta_tau (n, 3)``; ``psi (n, 7)``;
    ``Lambda (n, 3, 7)``; ``saturated (n,)``; ``sta_v (n, 3)`` the super-twisting
    integrator v ("sta"), the integral of S2 ("sm_int"; zeros otherwise); ``V (n,)`` of Eq (46) and ``e_d (n, 3)``
    (Eq 40) with Lambda* of Eq (38) over constant-output parameters (see :func:`add_lyapunov`).

    Attributes
    ----------
    setup : Setup
        The run's setup (configuration, plant, gains).
    metrics : dict
        Every name of :data:`afhsm.physics.metrics.METRIC_NAMES` (units there), ``status`` (0 = ran
        to the end) and ``t_stop`` (s).
    series : dict of str to ndarray
        The arrays above, each also an attribute (``result.tau``), plus ``Lambda_final``
        (3, 7) and, with a record, ``Lambda_star`` (3, 7).
    scenario, controller : str
        ``setup.scenario`` and ``setup.controller``.

    See Also
    --------
    simulate : makes it.
    BatchResult : the metrics of many plants, without series.

    Examples
    --------
    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> r = afhsm.simulate("short", "afhsm", cfg)
    >>> r.scenario, r.controller, r.t[:3].tolist(), r.psi.shape, r.V.shape, r.saturated.dtype
    ('short', 'afhsm', [0.0, 0.01, 0.02], (2200, 7), (2200,), dtype('bool'))
    >>> m = r.meta()
    >>> m["dt"], m["t_final"], [round(g, 4) for g in m["gamma"]]
    (0.001, 22.0, [0.2965, 0.3808, 1.6584])
    """

    setup: Setup
    metrics: dict
    series: dict

    def __getattr__(self, name):
        series = self.__dict__.get("series", {})
        if name in series:
            return series[name]
        raise AttributeError(name)

    @property
    def scenario(self):
        return self.setup.scenario

    @property
    def controller(self):
        return self.setup.controller

    def meta(self) -> dict:
        """The run's settings as JSON-ready values: scenario, controller, ``dt`` (s), the
        trajectory's ``duration``, ``hold_s`` and ``t_final`` (s), the controller's gains and
        options, ``plant`` and ``nominal`` (Table 2 names, SI units), the a priori bounds
        ``lambda_o_sup`` and ``e_d_sup`` (m/s^2, m/s^2, rad/s^2) and ``config_hash``; a
        baseline's own settings too."""
        s = self.setup
        return {
            "scenario": s.scenario,
            "controller": s.controller,
            "dt": s.dt,
            "duration": s.trajectory.duration,
            "hold_s": s.trajectory.hold_s,
            "t_final": s.trajectory.t_final,
            "gamma": list(s.spec.gamma),
            "eta": s.spec.eta,
            "sigma": s.spec.sigma,
            "tau_wheel_max": s.spec.tau_wheel_max,
            "surface": s.spec.surface,
            "adaptation": s.spec.adaptation,
            "plant": s.plant.to_dict(),
            "nominal": s.nominal.to_dict(),
            "lambda_o_sup": s.gains["lambda_o_sup"].tolist(),
            "e_d_sup": s.gains["e_d_sup"].tolist(),
            "config_hash": config_hash(s.config),
            **self._extra_meta(),
        }

    def _extra_meta(self) -> dict:
        """Settings of the baselines and anti-windup options (absent for the defaults)."""
        sp, out = self.setup.spec, {}
        if sp.name == "sm_tanh" or sp.boundary_layer != 0.0:
            out["boundary_layer"] = np.broadcast_to(np.asarray(sp.boundary_layer, float), (3,)).tolist()
        if sp.name == "sta":
            out["sta_k1"], out["sta_k2"] = list(sp.sta_k1), list(sp.sta_k2)
            out["lambda_o_rate_sup"] = self.setup.gains["lambda_o_rate_sup"].tolist()
        if sp.name == "ct_lqr":
            out["lqr_gain"] = list(sp.lqr_gain)
        if sp.name == "sm_int":
            out["int_gain"] = list(sp.int_gain)
        if sp.projection > 0.0:
            out["projection"] = sp.projection
        if sp.freeze_on_saturation:
            out["freeze_on_saturation"] = True
        if any(v != 1.0 for v in sp.input_scale):
            out["membership_input_scale"] = list(sp.input_scale)
        return out

    def save_npz(self, path) -> None:
        """Write the series to ``path`` atomically (temp file, then rename)."""
        atomic_savez(path, **self.series)


def add_lyapunov(series: dict, spec: ControllerSpec) -> None:
    """Add Lambda*, e_d (Eqs 38-40) and V (Eq 46) to a recorded series.

    Eq (38) leaves the set phi_Lambda open, and over a run psi_d varies so little
    that an unrestricted least-squares Lambda* is ill-posed (singular values of
    the recorded psi span ~10 decades).  phi_Lambda is taken as the constant-output
    parameters Lambda_i = c_i 1 (psi_d Lambda_i = c_i since sum psi = 1); the
    sup-norm minimiser is the mid-range c_i = (max lambda_o,i + min lambda_o,i) / 2,
    the same Lambda* the a priori gain rule uses, so Eq (55) reads
    gamma_i > |e_d,i(t)| with e_d = lambda_o - c.  V of Eq (46) weights the trace
    term by 1/eta (= 1/2 for the paper's eta = 2).

    Controllers without the estimator have V = S1'S1 + S2'S2, Lambda* = 0 and
    ``e_d = lambda_o`` (their condition is gamma_i > |lambda_o,i|).
    """
    S1, S2, lam_o = series["S1"], series["S2"], series["lambda_o"]
    V = np.sum(S1 * S1, axis=1) + np.sum(S2 * S2, axis=1)
    if spec.name == "afhsm":
        c = 0.5 * (lam_o.max(axis=0) + lam_o.min(axis=0))
        lam_star = np.repeat(c[:, None], 7, axis=1)
        e_d = lam_o - c
        tilde = series["Lambda"] - lam_star[None]
        V = V + np.sum(tilde * tilde, axis=(1, 2)) / spec.eta
    else:
        lam_star = np.zeros((3, 7))
        e_d = lam_o.copy()
    series["Lambda_star"] = lam_star
    series["e_d"] = e_d
    series["V"] = V


def simulate(
    scenario: str, controller: str, config=None, *, record="config", plant=None, on_divergence="raise", **overrides
) -> SimulationResult:
    """Run one scenario x controller closed loop.

    Parameters
    ----------
    scenario : str
        A key of ``config['scenarios']`` (``"triangle"``, ``"convex"`` by default).
    controller : {"sm", "afhsm", "sm_tanh", "sta", "ct_lqr", "sm_int"}
        Classical SM and AFHSM of the paper, and the baselines (boundary-layer SM,
        super-twisting SM, computed torque with LQR gain), see :mod:`afhsm.physics.controllers`.
    config : dict, path or None
        Configuration; None reads ``config/config.yaml`` (the pipeline's file).
    record : "config", "all", int or None
        Record every ``simulation.record_every``-th step, every step, every k-th
        step, or nothing (metrics only).
    plant : RobotParams, optional
        Replaces the perturbed plant built from ``uncertainty``.
    on_divergence : {"raise", "return"}
        Raise :class:`SimulationDiverged` (naming scenario, controller, time) or
        return the partial result with ``metrics['status']`` set.
    **overrides
        ``gamma``, ``eta``, ``surface``, ``adaptation``, ``boundary_layer``, ``sta_k1``,
        ``sta_k2``, ``lqr_gain`` (``lqr_q``, ``lqr_r`` for "ct_lqr"), and for AFHSM the
        anti-windup options ``projection`` (> 0: box bound on every Lambda_il) and
        ``freeze_on_saturation`` (see :meth:`Setup.build`).

    Returns
    -------
    SimulationResult
        ``metrics``: every name of :data:`afhsm.physics.metrics.METRIC_NAMES` (an empty set of
        them when the run stopped before its first judged sample) plus ``status`` (0 =
        ran to the end) and ``t_stop`` (s); ``series``: the recorded arrays, shape (n, ...)
        for n recorded samples (see :class:`SimulationResult`; empty with ``record=None``),
        also readable as attributes (``result.t``, ``result.tau``).

    Raises
    ------
    SimulationDiverged
        With ``on_divergence="raise"``, when the state became non-finite or the tracking
        error left ``simulation.position_error_bound`` / ``heading_error_bound_deg``.
    ValueError
        An unknown scenario, controller, override or ``record`` (see :meth:`Setup.build`).

    See Also
    --------
    simulate_batch : B plants at once, metrics only.
    Setup.build : the assembly step, for repeated runs of one setup.
    afhsm.physics.metrics.finalize : the metric definitions.

    Examples
    --------
    A 12 s L-shaped path (then the hold), metrics only:

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> r = afhsm.simulate("short", "afhsm", cfg, record=None)
    >>> r.metrics["status"], r.metrics["t_stop"]
    (0, 22.0)
    >>> round(r.metrics["rmse_x"], 4)
    0.0553...

    With the configured record (every ``simulation.record_every``-th step):

    >>> r = afhsm.simulate("short", "sm", cfg)
    >>> r.t.shape, r.tau.shape, r.Lambda.shape
    ((2200,), (2200, 3), (2200, 3, 7))
    """
    setup = Setup.build(scenario, controller, config, **overrides)
    if plant is not None:
        setup.plant = plant
    every = record_stride(record, int(setup.config["simulation"]["record_every"]))
    n_rec = -(-setup.n_steps // every) if every else 0
    rec = np.zeros((n_rec, K.NREC))
    status, stop, acc, Lam = setup.run(rec, max(every, 1))
    if status != K.OK and on_divergence == "raise":
        raise SimulationDiverged(setup.describe_stop(status, stop))
    if every:
        rec = rec[: -(-stop // every)] if stop < setup.n_steps else rec
    series = {name: rec[:, c0 : c0 + w].copy() for name, (c0, w) in K.REC_LAYOUT.items()}
    series["t"] = series["t"][:, 0]
    series["saturated"] = series["saturated"][:, 0] > 0.5
    series["Lambda"] = series["Lambda"].reshape(-1, 3, 7)
    if every and len(series["t"]):
        add_lyapunov(series, setup.spec)
    metrics = finalize(acc, setup.dt) if accumulated(acc) else {}
    metrics["status"] = int(status)
    metrics["t_stop"] = stop * setup.dt
    series["Lambda_final"] = Lam
    return SimulationResult(setup, metrics, series)


def _batch_realism(real: np.ndarray, B: int) -> np.ndarray:
    """Realism vector per robot; robot b draws its noise from seed + b."""
    out = np.repeat(real[None], B, axis=0)
    out[:, K.RL_SEED] += np.arange(B)
    return out


class BatchArgs(NamedTuple):
    """The arguments of the batch kernels (:func:`afhsm.engine._lanes.run_batch`, and of its scalar
    reference in the tests) for B robots of one setup, metrics only, in the kernels' order, less the
    noise generators (:func:`noise_generators`, the last argument).  Built by :func:`batch_args`; the
    kernels write ``acc``, ``Lam``, ``status`` and ``stop``."""

    cp: np.ndarray
    p_nom: np.ndarray
    p_true: np.ndarray  # (B, 8)
    f: np.ndarray
    eps: float
    ws_mode: int
    dist: np.ndarray  # (B, 4, 3)
    x0: np.ndarray
    wd: np.ndarray
    dt: float
    substeps: int
    every: int
    rec: np.ndarray  # (B, 0, NREC): no record
    acc: np.ndarray  # (B, len)
    bound_pos: float
    bound_th: float
    Lam: np.ndarray  # (B, 3, 7)
    status: np.ndarray  # (B,)
    stop: np.ndarray  # (B,)
    real: np.ndarray  # (B, RL_SIZE)


def batch_args(setup: Setup, factors, phases=None) -> BatchArgs:
    """The batch kernels' arguments (:class:`BatchArgs`) for B robots of ``setup``, no record.

    Robot b's plant is the nominal one with (d, m2, I2) times ``factors[b]`` ((B, 3), as given: checked
    by the caller), its disturbance the configured one with the phases ``phases[b]`` rad ((B, 3); None:
    the configured phases), its noise seeded ``realism.seed + b``; zeroed accumulators, Lambda,
    status and stop receive the results.  The one packing of :func:`simulate_batch` and
    ``benchmarks/bench_lanes.py``.
    """
    factors = np.asarray(factors, dtype=np.float64)
    B = factors.shape[0]
    plants = np.stack(
        [setup.nominal.perturbed(dict(zip(UNCERTAIN_PARAMS, row, strict=True))).as_array() for row in factors]
    )
    dist = np.repeat(setup.dist[None], B, axis=0)
    if phases is not None:
        dist[:, 3, :] = np.asarray(phases, dtype=np.float64).reshape(B, 3)
    k = setup.inputs()
    real = _batch_realism(k.real, B)
    return BatchArgs(
        k.cp,
        k.p_nom,
        plants,
        k.f,
        k.eps,
        k.ws_mode,
        dist,
        k.x0,
        k.wd,
        k.dt,
        k.substeps,
        1,
        np.zeros((B, 0, K.NREC)),
        setup.new_acc(batch=B),
        k.bound_pos,
        k.bound_th,
        np.zeros((B, 3, 7)),
        np.zeros(B, dtype=np.int64),
        np.zeros(B, dtype=np.int64),
        real,
    )


def noise_generators(real: np.ndarray) -> typed.List:
    """The batch kernels' last argument: a fresh generator per robot, of its seed (``real`` (B, RL_SIZE))."""
    return typed.List([K.noise_generator(s) for s in real[:, K.RL_SEED]])


@dataclass
class BatchResult:
    """Metrics of a batch of robots: ``metrics[name]`` has shape (B,).

    Attributes
    ----------
    setup : Setup
        The batch's setup (its ``plant`` is unused: each robot has its own).
    metrics : dict of str to ndarray, shape (B,)
        Every name of :data:`afhsm.physics.metrics.METRIC_NAMES` (units there).
    status : ndarray of int, shape (B,)
        0 = ran to the end; else the kernel's ``NONFINITE`` or ``ERROR_BOUND``.
    t_stop : ndarray, shape (B,)
        Simulated time at which each robot stopped, s.
    plants : ndarray, shape (B, 8)
        Each robot's parameter vector ``[r, l, d, m1, m2, I1, I2, psi]`` (SI units, rad).

    See Also
    --------
    simulate_batch : makes it.

    Examples
    --------
    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> b = afhsm.simulate_batch("short", "sm", [[1, 1, 1], [1.6, 1.6, 1.6]], cfg)
    >>> b.setup.controller, b.metrics["rmse_x"].shape, b.plants[:, 2].tolist()
    ('sm', (2,), [0.25, 0.4])
    """

    setup: Setup
    metrics: dict
    status: np.ndarray
    t_stop: np.ndarray
    plants: np.ndarray  # (B, 8)


def run_metrics(setup: Setup) -> tuple[dict, int, int]:
    """The metrics of one run of ``setup`` without a record: ``(metrics, status, stop)``;
    ``metrics`` is ``{}`` when the run stopped before its first judged sample.

    Parameters
    ----------
    setup : Setup
        A built setup (:meth:`Setup.build`); it may be run again.

    Returns
    -------
    metrics : dict
        As :func:`afhsm.physics.metrics.finalize`, without ``status`` and ``t_stop``.
    status : int
        The kernel's status (``_kernel.OK`` = 0, ``NONFINITE``, ``ERROR_BOUND``); never raises.
    stop : int
        The control step it stopped at (``setup.n_steps`` when it ran to the end).

    See Also
    --------
    simulate : the same run with a record and :class:`SimulationDiverged`.

    Examples
    --------
    >>> import copy, afhsm
    >>> from afhsm.engine.simulate import Setup, run_metrics
    >>> cfg = copy.deepcopy(afhsm.default_config())  # a plain dict: validated by build
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> m, status, stop = run_metrics(Setup.build("short", "sm", cfg))
    >>> status, stop, round(m["rmse_x"], 3)
    (0, 22000, 0.054)
    """
    status, stop, acc, _ = setup.run()
    return (finalize(acc, setup.dt) if accumulated(acc) else {}), status, stop


def simulate_batch(scenario: str, controller: str, factors, config=None, *, phases=None, **overrides) -> BatchResult:
    """Simulate B robots in parallel, metrics computed on the fly (no histories).

    The robots advance together on the lanes of :func:`afhsm.engine._lanes.run_batch`; each robot's numbers
    are those of its single run (:meth:`Setup.run` with that plant, phases and noise seed), bit for bit.

    Parameters
    ----------
    scenario : str
        A key of ``config['scenarios']``.
    controller : {"sm", "afhsm", "sm_tanh", "sta", "ct_lqr", "sm_int"}
        As :func:`simulate`.
    factors : array_like, shape (B, 3)
        Multipliers of the nominal (d, m2, I2) for each robot's plant.
    config : ValidatedConfig, dict, path or None
        As :func:`afhsm.config.resolve_config`; None is the default configuration.
    phases : array_like, shape (B, 3), optional
        Disturbance phases in rad per robot (default: the configured phases).
    **overrides
        As :meth:`Setup.build`.

    Returns
    -------
    BatchResult
        ``metrics[name]`` shape (B,) for every name of :data:`afhsm.physics.metrics.METRIC_NAMES`;
        ``status`` (B,) int (0 = ran to the end); ``t_stop`` (B,) s; ``plants`` (B, 8).
        Robot b draws its measurement noise from ``realism.seed + b``.  A diverged robot
        does not raise: its ``status`` says so.

    Raises
    ------
    ValueError
        ``factors`` not a (B, 3) array of positive finite numbers, or as :meth:`Setup.build`.

    See Also
    --------
    simulate : one robot, with a record.

    Examples
    --------
    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"]["short"] = {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                              "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}
    >>> b = afhsm.simulate_batch("short", "afhsm", [[1, 1, 1], [1.1, 0.9, 1.2]], cfg)
    >>> b.status, b.t_stop, b.plants.shape
    (array([0, 0]), array([22., 22.]), (2, 8))
    >>> [round(float(v), 3) for v in b.metrics["rmse_x"]]
    [0.055, 0.055]
    """
    setup = Setup.build(scenario, controller, config, **overrides)
    factors = np.asarray(factors, dtype=np.float64)
    if factors.ndim != 2 or factors.shape[1] != 3 or not np.all(np.isfinite(factors)) or np.any(factors <= 0):
        raise ValueError(f"factors must be a (B, 3) array of positive finite numbers, got shape {factors.shape}")
    a = batch_args(setup, factors, phases)
    _lanes.run_batch(*a, noise_generators(a.real))  # the runs on lanes, each bit-identical to the single-run kernel
    rows = [finalize(acc, setup.dt) for acc in a.acc]
    metrics = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return BatchResult(setup, metrics, a.status, a.stop * setup.dt, a.p_true)
