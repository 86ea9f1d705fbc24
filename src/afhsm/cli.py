"""Command line: ``afhsm run --scenario convex --controller afhsm --npz out.npz --json out.json``.

Outputs are written atomically (temporary file, then rename), so a failed or
interrupted run never leaves a partial NPZ or JSON behind.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from ._io import atomic_savez, atomic_write_text
from .config import default_config, load_config
from .controllers import CONTROLLERS
from .simulate import SimulationDiverged, simulate


def _run(args) -> int:
    record = "config" if args.record is None else ("all" if args.record == "all" else int(args.record))
    config = args.config
    if args.saturation_check:   # the saturation runs: the limit of config saturation_check
        config = load_config(args.config) if args.config else default_config()
        config["control"]["tau_wheel_max"] = float(config["saturation_check"]["tau_wheel_max"])
    res = simulate(args.scenario, args.controller, config, record=record)
    meta = res.meta()
    if args.npz:
        atomic_savez(args.npz, **res.series, meta=np.array(json.dumps(meta, sort_keys=True)))
    metrics = {k: v for k, v in res.metrics.items()}
    out = {"scenario": args.scenario, "controller": args.controller, "metrics": metrics, "meta": meta}
    if args.json:
        atomic_write_text(args.json, json.dumps(out, indent=2, sort_keys=True) + "\n")
    if not args.quiet:
        keys = ("rmse_x", "rmse_y", "rmse_theta", "max_pos", "tau_rms_x", "tau_rms_y", "tau_rms_theta",
                "energy", "sat_frac")
        print(f"{args.scenario} x {args.controller}: " + ", ".join(f"{k}={metrics[k]:.4g}" for k in keys))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="afhsm", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="simulate one scenario x controller and write NPZ / JSON")
    r.add_argument("--scenario", required=True, help="a key of config 'scenarios' (triangle, convex, ...)")
    r.add_argument("--controller", required=True, choices=sorted(CONTROLLERS),
                   help="sm, afhsm (the paper's); sm_tanh, sta, ct_lqr (baselines)")
    r.add_argument("--config", default=None,
                   help="YAML config (default: $AFHSM_CONFIG, else the repository's config/config.yaml)")
    r.add_argument("--npz", default=None, help="write the time series here (keys t, w, w_d, tau, tau_wheel, ...)")
    r.add_argument("--json", default=None, help="write the metrics here")
    r.add_argument("--record", default=None, help="'all' or every k-th step (default: simulation.record_every)")
    r.add_argument("--saturation-check", action="store_true",
                   help="use the wheel-torque limit of config saturation_check.tau_wheel_max "
                        "(the saturation runs judged by paper_check) instead of control.tau_wheel_max")
    r.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    try:
        return _run(args)
    except (ValueError, SimulationDiverged, FileNotFoundError) as exc:
        print(f"afhsm: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
