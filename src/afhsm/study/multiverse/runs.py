"""The multiverse over every unstated choice: design and runs.

Every configuration value the paper leaves open carries a declared range in
``config/assumptions.yaml`` (its ``range:`` field, with the reason).  A *choice*
is one ranged value; a *design point* is a vector ``u`` in the unit cube, one
coordinate per choice, mapped onto the configuration by :meth:`Choice.apply`:

=============  ==============================================================
range kind     value at unit coordinate u
=============  ==============================================================
``value``      ``low + u (high - low)``
``log_value``  ``low (high / low)^u``
``factor``     the configured vector times ``low + u (high - low)``
``log_factor`` the configured vector times ``low (high / low)^u``
``offset``     the configured vector plus ``low + u (high - low)``
``span``       ``ref`` times ``low + u (high - low)``
``choice``     ``values[min(floor(u n), n - 1)]``
=============  ==============================================================

``per_key`` splits a mapping (``uncertainty_direction``) into one choice per key.
A range whose key is not in the configuration (declared ahead of it, ``pending``)
is skipped.  Each choice has a default coordinate ``u0`` that reproduces the
configured value (the replication's default).

Design (:func:`make_design`): Morris trajectories (SALib, ``multiverse.method:
morris``) or Saltelli/Sobol samples (``sobol``) in the unit cube.  Point ``i``
draws its measurement noise from ``SeedSequence([multiverse.seed, i])``, so a
point's result does not depend on how the design is sharded (:func:`run_points`).

Each point runs every scenario with SM and AFHSM (metrics only); every Setup of a
point (both controllers, every gain rule and seed) shares the point's one trajectory
sampling and a priori design (:func:`afhsm.engine.setup.prepare`,
``Setup.build(prepared=...)``), and a point next to another (a Morris step, a flip-search
step) recomputes only what its move reaches (:func:`point_runs`).
A run that diverges is recorded with its status and the metrics up to its stop.

The analysis of the runs is :mod:`afhsm.study.multiverse.analysis` (which imports
this module); the command line over both is :mod:`afhsm.study.multiverse.cli`
(``afhsm multiverse ...``).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from itertools import pairwise
from typing import NamedTuple

import numpy as np

from ...config import ValidatedConfig, get_key, set_key, validate_config, with_seed
from ...engine import _kernel as K
from ...engine.setup import prepare
from ...engine.simulate import Setup, run_metrics
from ...numerics import detmath
from ...physics.metrics import METRIC_NAMES
from ...physics.trajectory import run_seconds
from ...plumbing._io import atomic_write_text, csv_text, reading
from ...plumbing.strict_yaml import load_yaml
from ...plumbing.tables_io import read_keyed_rows

__all__ = [
    "Choice",
    "load_choices",
    "make_design",
    "point_config",
    "point_steps",
    "balanced_bounds",
    "shard_indices",
    "run_point",
    "point_runs",
    "PointRuns",
    "run_points",
]

CONTROLLERS = ("sm", "afhsm")
#: controller label of a point's seed-spread row (run_point with noise_seeds > 1)
SPREAD_ROW = "afhsm/sm"
STATUS = {K.OK: "ok", K.NONFINITE: "nonfinite", K.ERROR_BOUND: "error_bound"}
FLIP_HEADER = (
    "gain_rule,claim,scenario,choice,kind,default,holds_at_default,y_default,flip_value,flip_u,changes_on_grid,"
    "crossings,flip_band_low,flip_band_high,resolution_u\n"
)
KINDS = ("value", "log_value", "factor", "log_factor", "offset", "span", "choice")


@dataclass(frozen=True)
class Choice:
    """One ranged configuration value (a row of ``config/assumptions.yaml`` with ``range:``).

    ``name`` is the dotted config key (``uncertainty_direction.d`` for a per-key
    split); ``u0`` the unit coordinate of the configured default.
    """

    name: str
    kind: str
    low: float
    high: float
    values: tuple
    ref: tuple
    base: object  # configured value (vector kinds scale / shift it)
    u0: float
    reason: str

    def level(self, u: float):
        """The scalar level at unit coordinate u (factor, value, offset or chosen value)."""
        if not (0.0 <= u <= 1.0) or not math.isfinite(u):
            raise ValueError(f"choice {self.name!r}: unit coordinate u={u!r} outside [0, 1]")
        if u == self.u0 and self.kind in ("value", "log_value") and self.base is not None:
            return self.base  # the configured value exactly (no round trip through log/exp)
        if self.kind == "choice":
            return self.values[min(int(math.floor(u * len(self.values))), len(self.values) - 1)]
        if self.kind in ("log_value", "log_factor"):
            # detmath's pow, not ``**`` (libm's pow differs between libms by an ulp)
            return float(self.low * detmath.pow(self.high / self.low, u))
        return float(self.low + u * (self.high - self.low))

    def value(self, u: float):
        """The configuration value at u."""
        lv = self.level(u)
        if self.kind in ("factor", "log_factor"):
            return [float(b) * lv for b in self.base]
        if self.kind == "offset":
            return [float(b) + lv for b in self.base]
        if self.kind == "span":
            return [float(r) * lv for r in self.ref]
        return lv

    def unit(self, level) -> float:
        """Inverse of :meth:`level` (the unit coordinate of a scalar level)."""
        if self.kind == "choice":
            i = list(self.values).index(level)
            return (i + 0.5) / len(self.values)
        if self.kind in ("log_value", "log_factor"):
            return detmath.log(level / self.low) / detmath.log(self.high / self.low)
        return (level - self.low) / (self.high - self.low)

    def apply(self, cfg: dict, u: float) -> None:
        set_key(cfg, self.name, self.value(u))


def _default_level(kind, base, ref):
    if kind in ("factor", "log_factor"):
        return 1.0
    if kind == "offset":
        return 0.0
    if kind == "span":
        nz = [b / r for b, r in zip(base, ref, strict=True) if r]
        return float(nz[0]) if nz else 0.0
    return base


def load_choices(assumptions, cfg: dict) -> list[Choice]:
    """The multiverse's choices: every ``range:`` of kind != none whose key is in ``cfg``."""
    with reading(assumptions, "assumptions YAML"):
        entries = load_yaml(assumptions)  # names the file and the line
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise ValueError("must be a list of entries {key, range, ...}")
    out = []
    for e in entries:
        rng = e.get("range")
        if not rng or rng.get("kind") == "none":
            continue
        kind = rng.get("kind")
        if kind not in KINDS:
            raise ValueError(f"{assumptions}: {e['key']}: range kind {kind!r}; expected one of {KINDS} or none")
        keys = [f"{e['key']}.{k}" for k in rng["per_key"]] if "per_key" in rng else [e["key"]]
        for key in keys:
            try:
                base = get_key(cfg, key)
            except KeyError:
                if e.get("pending"):
                    continue  # declared ahead of its key
                raise ValueError(f"{assumptions}: range for {key!r}, which the configuration does not have") from None
            values = tuple(rng.get("values", ()))
            ref = tuple(float(x) for x in rng.get("ref", ()))
            low = float(rng.get("low", 0.0))
            high = float(rng.get("high", 1.0))
            if kind != "choice" and not (high > low):
                raise ValueError(f"{assumptions}: {key}: range low={low!r} must be below high={high!r}")
            if kind in ("log_value", "log_factor") and low <= 0:
                raise ValueError(f"{assumptions}: {key}: a log range needs low > 0, got {low!r}")
            if kind == "choice" and base not in values:
                raise ValueError(f"{assumptions}: {key}: default {base!r} not among the choices {values!r}")
            c = Choice(
                key, kind, low, high, values, ref, copy.deepcopy(base), 0.0, " ".join(str(rng["reason"]).split())
            )
            lvl = _default_level(kind, base, ref)
            u0 = c.unit(lvl)
            if kind != "choice" and not (-1e-12 <= u0 <= 1 + 1e-12):
                raise ValueError(f"{assumptions}: {key}: the default {base!r} lies outside its range [{low}, {high}]")
            out.append(Choice(key, kind, low, high, values, ref, copy.deepcopy(base), min(max(u0, 0.0), 1.0), c.reason))
    return out


def problem(choices: list[Choice]) -> dict:
    """SALib problem over the unit cube (one dimension per choice)."""
    return {"num_vars": len(choices), "names": [c.name for c in choices], "bounds": [[0.0, 1.0]] * len(choices)}


def make_design(choices: list[Choice], mv: dict) -> np.ndarray:
    """Unit-cube design (n_points, n_choices) of the configured method (seeded)."""
    prob = problem(choices)
    if mv["method"] == "morris":
        from SALib.sample import morris

        return morris.sample(
            prob, int(mv["morris_trajectories"]), num_levels=int(mv["morris_levels"]), seed=int(mv["seed"])
        )
    from SALib.sample import sobol

    return sobol.sample(prob, int(mv["sobol_n"]), calc_second_order=False, seed=int(mv["seed"]))


def point_seed(seed: int, index: int) -> int:
    """A noise seed drawn from ``[seed, index]`` (independent of sharding)."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1)[0])


def crn_seed(seed: int) -> int:
    """The one noise seed of every design point: common random numbers.

    SM and AFHSM at a point, the two points of an elementary effect and every
    one-at-a-time run of the flip search read the same noise sequence, so that a
    difference between two configurations is the configuration's, never a new draw.
    """
    return point_seed(seed, 2**31)


def point_config(base: dict, choices: list[Choice], u, seed: int) -> dict:
    """The configuration of one design point (a deep copy of ``base``)."""
    cfg = copy.deepcopy(base)
    for c, ui in zip(choices, u, strict=True):
        c.apply(cfg, float(ui))
    cfg.setdefault("realism", {})["seed"] = int(seed)
    return cfg


def _nan_row(scenario: str, controller: str, rule: str, status: str) -> dict:
    return {
        "gain_rule": rule,
        "scenario": scenario,
        "controller": controller,
        "status": status,
        "t_stop": 0.0,
        **{m: float("nan") for m in METRIC_NAMES},
    }


def _kernel_row(s: Setup, rule: str) -> dict:
    met, st, stop = run_metrics(s)
    return {
        "gain_rule": rule,
        "scenario": s.scenario,
        "controller": s.controller,
        "status": STATUS[int(st)],
        "t_stop": stop * s.dt,
        **{m: met.get(m, float("nan")) for m in METRIC_NAMES},  # the windows' times stay in the run's own record
    }


def _seed_spread_row(
    cfg: ValidatedConfig, scenario: str, rule: str, g: dict, design: dict, base: dict, n_seeds: int, prepared=None
) -> dict:
    """The seed-to-seed spread of each AFHSM/SM ratio at a noisy point (one row).

    ``base``: the two runs at the point's own (common) seed.  Seeds ``seed + 1 ...
    seed + n_seeds - 1`` rerun both controllers with the same gains (and the point's one
    :class:`~afhsm.engine.setup.Prepared`: the seed enters neither); the spread of a
    metric is the sample standard deviation of its ratio over the ``n_seeds`` seeds
    over |ratio at the point's seed| (as ``resolution.csv``'s ``seed_spread``).  A
    seed whose run diverges, or a ratio undefined at some seed, gives an infinite
    spread: every comparison of that metric is then a tie, because the verdict
    depends on the draw.
    """
    from ..resolution import ratio_or_none, seed_spread

    ratios = [{m: ratio_or_none(base["afhsm"][m], base["sm"][m]) for m in METRIC_NAMES}]
    ok = all(base[c]["status"] == "ok" for c in CONTROLLERS)
    for k in range(1, n_seeds):
        ck = with_seed(cfg, int(cfg["realism"]["seed"]) + k)  # still validated: only the seed changes
        runs = {
            c: _kernel_row(Setup.build(scenario, c, ck, design=design, prepared=prepared, gamma=tuple(g[c])), rule)
            for c in CONTROLLERS
        }
        ok = ok and all(runs[c]["status"] == "ok" for c in CONTROLLERS)
        ratios.append({m: ratio_or_none(runs["afhsm"][m], runs["sm"][m]) for m in METRIC_NAMES})
    spread = {}
    for m in METRIC_NAMES:
        s = seed_spread([r[m] for r in ratios]) if ok else None
        spread[m] = s if s is not None and math.isfinite(s) else math.inf
    return {
        "gain_rule": rule,
        "scenario": scenario,
        "controller": SPREAD_ROW,
        "status": f"seed_spread: {n_seeds} seeds",
        "t_stop": 0.0,
        **spread,
    }


def run_point(cfg: dict, scenarios=None, rules=("fair",), noise_seeds: int = 1, *, near=None) -> list[dict]:
    """SM and AFHSM in every scenario of ``cfg`` (metrics only) under each gain rule, one row per run.

    Rows: ``gain_rule, scenario, controller, status`` ("ok", "nonfinite",
    "error_bound", "setup_error: ..." when no design exists, or "undefined: ..." when
    the gain rule has no gains at this point: :mod:`afhsm.study.gain_rules`),
    ``t_stop`` s and every metric.  Every rule starts from the point's one a priori
    design; a controller whose gamma under a rule equals its fair gamma reuses the fair
    run (the same Setup, so the same numbers).

    Each scenario's trajectory samples and a priori design are computed once for the point
    (:func:`afhsm.engine.setup.prepare`) and passed to each of its Setups; ``near`` (scenario ->
    :class:`~afhsm.engine.setup.Prepared` of a neighbouring point, :func:`point_runs`) lends the
    steps whose inputs the move between the points left unchanged.

    ``noise_seeds`` > 1 at a point whose controllers read a noisy state: one more row
    per rule and scenario, controller ``afhsm/sm``, with the seed spread of each ratio
    (:func:`_seed_spread_row`), which the judge adds to the tie limit of that point.

    Parameters
    ----------
    cfg : dict
        The point's configuration (:func:`point_config`).
    scenarios : sequence of str, optional
        Scenarios to run; None for every scenario of ``cfg``.
    rules : sequence of str
        Gain rules (:mod:`afhsm.study.gain_rules`).
    noise_seeds : int
        Seeds per noisy point (>= 1).
    near : dict, optional
        ``{scenario: Prepared}`` of a neighbouring point (the same numbers as without it).

    Returns
    -------
    list of dict
        The rows above, one per rule x scenario x controller.

    See Also
    --------
    point_runs : the rows and the point's Prepared objects; run_points : a shard of points;
    afhsm.study.multiverse.analysis.judge : the verdicts.

    Examples
    --------
    A point whose configuration holds one 12 s L-shaped scenario (then the 10 s hold):

    >>> import copy, afhsm
    >>> cfg = copy.deepcopy(afhsm.default_config())
    >>> cfg["scenarios"] = {"short": {"waypoints": [[0, 0], [4, 0], [4, 4]],
    ...                               "initial_pose": [0.3, -0.2, 10.0], "duration": 12.0}}
    >>> rows = run_point(cfg)
    >>> [(r["gain_rule"], r["controller"], r["status"], r["t_stop"], round(r["rmse_x"], 4)) for r in rows]
    [('fair', 'sm', 'ok', 22.0, 0.0537), ('fair', 'afhsm', 'ok', 22.0, 0.0553)]
    """
    return point_runs(cfg, scenarios, rules, noise_seeds, near=near).rows


class PointRuns(NamedTuple):
    """What :func:`point_runs` returns: the rows of :func:`run_point` and, per scenario, the point's
    :class:`~afhsm.engine.setup.Prepared` (absent where it has no a priori design), which the next point of a
    search passes back as ``near``."""

    rows: list
    prepared: dict


def point_runs(cfg: dict, scenarios=None, rules=("fair",), noise_seeds: int = 1, *, near=None) -> PointRuns:
    """:func:`run_point`, with the point's Prepared objects (:class:`PointRuns`): a search that moves one
    choice at a time passes them as ``near`` to the next point, which then recomputes only the steps
    the move reaches (a move of ``control.adaptation_rate`` reaches neither the samples nor the design)."""
    from ...engine.simulate import SimulationDiverged
    from ..gain_rules import NoFixedPoint, rule_gains
    from ..resolution import noise_on

    near = near or {}
    rules = tuple(rules)
    if rules[:1] != ("fair",):
        raise ValueError(f"gain rules {list(rules)!r}: the fair rule comes first (the headline)")
    try:
        cfg = validate_config(cfg)  # once per point, not per Setup
    except ValueError as exc:
        rows = [
            _nan_row(s, c, rule, f"setup_error: {exc}")
            for rule in rules
            for s in (scenarios or list(cfg["scenarios"]))
            for c in CONTROLLERS
        ]
        return PointRuns(rows, {})
    spread = int(noise_seeds) > 1 and noise_on(cfg)
    rows, preps = [], {}
    for scenario in scenarios or list(cfg["scenarios"]):
        try:
            p = preps[scenario] = prepare(scenario, cfg, near=near.get(scenario))
        except ValueError:
            p = None  # no a priori design: each Setup.build below says why, as it always did
        design, fair = None, {}
        for ctl in CONTROLLERS:
            try:
                s = Setup.build(scenario, ctl, cfg, design=design, prepared=p)
            except ValueError as exc:
                fair[ctl] = _nan_row(scenario, ctl, "fair", f"setup_error: {exc}")
                continue
            design = s.design
            fair[ctl] = _kernel_row(s, "fair")
        rows += [fair[c] for c in CONTROLLERS]
        if design is None:  # no a priori design: no rule has gains here
            rows += [{**fair[c], "gain_rule": rule} for rule in rules[1:] for c in CONTROLLERS]
            continue
        if spread:
            g = {c: tuple(design[c]) for c in CONTROLLERS}
            rows.append(_seed_spread_row(cfg, scenario, "fair", g, design, fair, int(noise_seeds), p))
        for rule in rules[1:]:
            try:
                g = rule_gains(cfg, scenario, rule, design=design, prepared=p)
            except (NoFixedPoint, SimulationDiverged) as exc:
                rows += [_nan_row(scenario, c, rule, f"undefined: {exc}") for c in CONTROLLERS]
                continue
            mine = {}
            for ctl in CONTROLLERS:
                if np.array_equal(np.asarray(g[ctl], dtype=np.float64), np.asarray(design[ctl], dtype=np.float64)):
                    mine[ctl] = {**fair[ctl], "gain_rule": rule}
                else:
                    s = Setup.build(scenario, ctl, cfg, design=design, prepared=p, gamma=tuple(g[ctl]))
                    mine[ctl] = _kernel_row(s, rule)
            rows += [mine[c] for c in CONTROLLERS]
            if spread:
                rows.append(_seed_spread_row(cfg, scenario, rule, g, design, mine, int(noise_seeds), p))
    return PointRuns(rows, preps)


def point_steps(base: dict, choices: list[Choice], design: np.ndarray) -> np.ndarray:
    """Plant RK4 steps of one run per scenario at each design point, shape (n_points,).

    The run length by the trajectory's own rule (:func:`afhsm.physics.trajectory.run_seconds`) times
    the control rate and substeps of the point's configuration (:func:`point_config`): the
    points of a Morris or Sobol design differ up to 6x in it (speed 0.5 m/s, 2 kHz, long holds),
    and the kernel's and the a priori pass's time is proportional to it.
    """
    out = np.empty(len(design))
    for i, u in enumerate(design):
        cfg = point_config(base, choices, u, 0)  # the seed does not reach the length
        ctl = cfg["control"]
        out[i] = sum(run_seconds(cfg, n) for n in cfg["scenarios"]) * float(ctl["rate_hz"]) * int(ctl["substeps"])
    return out


def balanced_bounds(weights, shards: int) -> list[int]:
    """Boundaries ``b_0 = 0 <= b_1 <= ... <= b_S = n`` of ``shards`` contiguous blocks of equal weight.

    Point ``i`` goes to the block in which the middle of its weight falls, so a block's
    weight exceeds ``total / shards`` by less than the largest single weight.  Contiguous
    blocks keep consecutive points (a Morris trajectory moves one choice per step) in one
    process, where each point lends its trajectory samples and a priori design to the next (:func:`run_points`).
    """
    w = np.asarray(weights, dtype=np.float64)
    if shards < 1:
        raise ValueError(f"shards={shards!r} must be >= 1")
    if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError(f"weights must be a 1-d array of finite numbers >= 0, got {w!r}")
    total = float(w.sum())
    if total <= 0.0:  # no work to balance: equal counts
        return [len(w) * j // shards for j in range(shards + 1)]
    mid = np.cumsum(w) - 0.5 * w
    inner = [int(np.searchsorted(mid, total * j / shards, side="left")) for j in range(1, shards)]
    return [0, *inner, len(w)]


def shard_indices(n: int, shard: int, shards: int, bounds=None) -> range:
    """Contiguous block of point indices of shard ``shard`` (0-based) of ``shards``.

    Equal counts, or the blocks of ``bounds`` (:func:`balanced_bounds`) when given.
    """
    if not (0 <= shard < shards):
        raise ValueError(f"shard={shard!r} must be in [0, shards={shards!r})")
    if bounds is None:
        return range(n * shard // shards, n * (shard + 1) // shards)
    b = list(bounds)
    if len(b) != shards + 1 or b[0] != 0 or b[-1] != n or any(x > y for x, y in pairwise(b)):
        raise ValueError(f"bounds={b!r} are not {shards} contiguous blocks covering {n} points")
    return range(b[shard], b[shard + 1])


def run_points(
    base: dict, choices: list[Choice], design: np.ndarray, indices, seed: int, rules=("fair",), noise_seeds: int = 1
) -> list[dict]:
    """Rows of :func:`run_point` for the design points ``indices``, tagged with ``point``.

    Consecutive points of a Morris trajectory differ in one choice: each point lends its
    Prepared objects to the next (:func:`point_runs`), which recomputes only what the move reaches.
    """
    out, near = [], {}
    for i in indices:
        cfg = point_config(base, choices, design[i], crn_seed(seed))
        rows, near = point_runs(cfg, rules=rules, noise_seeds=noise_seeds, near=near)
        for row in rows:
            out.append({"point": int(i), **row})
    return out


# ---------------------------------------------------------------- files
def design_rows(choices: list[Choice], design: np.ndarray, seed: int) -> list[dict]:
    """Rows of design.csv: point, seed, then per choice its unit coordinate and level."""
    rows = []
    for i, u in enumerate(design):
        row = {"point": i, "seed": crn_seed(seed)}
        for c, ui in zip(choices, u, strict=True):
            row[f"u:{c.name}"] = repr(float(ui))
            row[c.name] = c.level(float(ui))
        rows.append(row)
    return rows


def write_csv(path, rows: list[dict]) -> None:
    if not rows:
        raise ValueError(f"no rows to write to {path}")
    atomic_write_text(path, csv_text(rows, list(rows[0])))


def read_design(path, choices: list[Choice]) -> np.ndarray:
    """The unit-cube design from design.csv (columns ``u:<choice>``, exact floats).

    Row ``i`` is point ``i``: a point twice, missing or out of order is refused (the runs and
    the analysis index the design by it).
    """
    rows = read_keyed_rows(path, ("point",), what="design CSV", empty=True)
    for i, r in enumerate(rows):
        if r["point"] != str(i):
            raise ValueError(
                f"{path}: design CSV: row {i + 1} is point {r['point']!r}, expected {i} (points 0, 1, ... in order)"
            )
    missing = [c.name for c in choices if f"u:{c.name}" not in (rows[0] if rows else {})]
    if missing:
        raise ValueError(f"{path}: no design column for choice(s) {missing}")
    return np.array([[float(r[f"u:{c.name}"]) for c in choices] for r in rows])
