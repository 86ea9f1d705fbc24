"""The bits of the four paper runs and a small multiverse shard, written to one ``.npz``.

Run in-process (no subprocess: under qemu-user an arm64 Python cannot start arm64
programs), by ``.ci/aarch64.sh`` on aarch64 and on x86-64, and by ``.ci/determinism.sh
--quick`` under the libm and dispatch switches.  ``.ci/compare_outputs.py --probes A B``
compares two such files bit for bit.

Usage: ``python .ci/bits_probe.py OUT.npz`` (from the checkout's root).
The fronts' gamma scales are ``fronts/gamma_scales``; every float metric of each run is a 0-d array ``<scenario>/<controller>/metric/<name>``,
each recorded series ``<scenario>/<controller>/series/<name>``, each multiverse row
``mv/<point>/<scenario>/<controller>/<name>``; ``_info`` names the machine and libraries.
each run of a lane batch (``afhsm.simulate_batch``: the 8 corners of the uncertainty box and the
nominal plant, 9 runs on 16 lanes, so padded lanes run too) ``batch/<scenario>/<controller>/<b>/<name>``;
``AFHSM_PROBE_POINTS`` sets how many multiverse points (default 4); ``AFHSM_PROBE_DESIGN_FROM``
names an earlier probe whose Morris design is used instead of drawing one (SALib needs pandas,
which the aarch64 root does not have; the design is then an input, not a result compared).
"""

from __future__ import annotations

import json
import os
import platform
import sys

import numba
import numpy as np
import scipy

import afhsm
from afhsm.config import load_config
from afhsm.study.fronts.runs import box_factors, gamma_scales
from afhsm.study.multiverse.runs import load_choices, make_design, run_points


def main(out: str) -> None:
    arrays: dict[str, np.ndarray] = {}
    for sc in ("triangle", "convex"):
        for ctl in ("sm", "afhsm"):
            res = afhsm.simulate(sc, ctl, record="config")
            for k, v in res.metrics.items():
                if isinstance(v, float):
                    arrays[f"{sc}/{ctl}/metric/{k}"] = np.float64(v)
            for k, v in res.series.items():
                a = np.asarray(v)
                if a.dtype.kind in "fiub":
                    arrays[f"{sc}/{ctl}/series/{k}"] = a
    cfg = load_config("config/config.yaml")
    # the fronts' gamma scales (a sweep grid: np.logspace is NumPy's dispatched power today)
    arrays["fronts/gamma_scales"] = np.asarray(gamma_scales(cfg), dtype=float)
    choices = load_choices("config/assumptions.yaml", cfg)
    np.savez(out, **arrays)  # the paper runs are kept even if the shard fails
    given = os.environ.get("AFHSM_PROBE_DESIGN_FROM")
    if given:  # the design drawn elsewhere (the aarch64 root has no SALib/pandas): run its points
        with np.load(given) as z:
            design = z["mv/design"]
    else:
        design = make_design(choices, cfg["multiverse"])
    arrays["mv/design"] = np.asarray(design, dtype=float)
    # a small shard: AFHSM_PROBE_POINTS design points (default 4), every scenario x controller row
    points = range(0, 5 * int(os.environ.get("AFHSM_PROBE_POINTS", "4")), 5)
    for r in run_points(cfg, choices, design, points, int(cfg["multiverse"]["seed"])):
        for k, v in r.items():
            if isinstance(v, float):
                arrays[f"mv/{r['point']}/{r['scenario']}/{r['controller']}/{k}"] = np.float64(v)
    np.savez(out, **arrays)  # the shard is kept even if the batch fails
    # the lane kernel (afhsm.engine._lanes): its vector code is the one most likely to differ by CPU
    factors = box_factors(cfg) + [[1.0, 1.0, 1.0]]
    for ctl in ("sm", "afhsm"):
        b = afhsm.simulate_batch("triangle", ctl, factors, cfg)
        for i in range(len(factors)):
            arrays[f"batch/triangle/{ctl}/{i}/status"] = np.int64(b.status[i])
            arrays[f"batch/triangle/{ctl}/{i}/t_stop"] = np.float64(b.t_stop[i])
            for k, v in b.metrics.items():
                arrays[f"batch/triangle/{ctl}/{i}/{k}"] = np.float64(v[i])
    info = {
        "machine": platform.machine(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "numba_target": numba.config.CPU_NAME,
    }
    arrays["_info"] = np.array(json.dumps(info, sort_keys=True))
    np.savez(out, **arrays)
    print(json.dumps(info, sort_keys=True), file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1])
