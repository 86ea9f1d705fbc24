"""The bits of the four paper runs and a small multiverse shard, written to one ``.npz``.

Run in-process (no subprocess: under qemu-user an arm64 Python cannot start arm64
programs), by ``.ci/aarch64.sh`` on aarch64 and on x86-64, and by ``.ci/determinism.sh
--quick`` under the libm and dispatch switches.  ``.ci/compare_outputs.py --probes A B``
compares two such files bit for bit.

Usage: ``python .ci/bits_probe.py OUT.npz`` (from the checkout's root).
The fronts' gamma scales are ``fronts/gamma_scales``; every float metric of each run is a 0-d array ``<scenario>/<controller>/metric/<name>``,
each recorded series ``<scenario>/<controller>/series/<name>``, each multiverse row
``mv/<point>/<scenario>/<controller>/<name>``; ``_info`` names the machine and libraries.
"""

from __future__ import annotations

import json
import platform
import sys

import numba
import numpy as np
import scipy

import afhsm
from afhsm.config import load_config
from afhsm.study.fronts import gamma_scales
from afhsm.study.multiverse import load_choices, make_design, run_points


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
    design = make_design(choices, cfg["multiverse"])
    arrays["mv/design"] = np.asarray(design, dtype=float)
    # a small shard: 4 design points, every scenario x controller row of each
    for r in run_points(cfg, choices, design, range(0, 20, 5), int(cfg["multiverse"]["seed"])):
        for k, v in r.items():
            if isinstance(v, float):
                arrays[f"mv/{r['point']}/{r['scenario']}/{r['controller']}/{k}"] = np.float64(v)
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
