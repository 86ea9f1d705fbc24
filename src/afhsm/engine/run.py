"""``afhsm run``: simulate one scenario x controller and write its NPZ / JSON.

    afhsm run --scenario convex --controller afhsm --out-npz out.npz --out-json out.json

The NPZ holds the time series at the record instants plus the full-rate torque
statistics (:mod:`afhsm.physics.fullrate`); the JSON holds the metrics and the run's
settings.  Both are written atomically.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from ..config import resolve_config
from ..physics.controllers import CONTROLLERS
from ..physics.fullrate import full_rate_stats
from ..physics.metrics import WINDOW_AXES
from ..plumbing._cli import command, output
from ..plumbing._io import atomic_savez, atomic_write_text, check_output
from .simulate import add_lyapunov, record_stride, simulate


def _decimate(series: dict, every: int, n_full: int, spec) -> dict:
    """The series as ``simulate(record=every)`` returns them, from a full-rate record.

    Rows are taken at steps 0, every, 2 every, ... (the kernel's record instants);
    Lambda*, e_d and V are recomputed from the decimated rows so that every
    existing NPZ key is identical to a run recorded at ``every``.
    """
    out = {
        k: (
            v[::every].copy()
            if isinstance(v, np.ndarray)
            and v.ndim >= 1
            and v.shape[0] == n_full
            and k not in ("Lambda_star", "Lambda_final")
            else v
        )
        for k, v in series.items()
    }
    if every > 1 and len(out["t"]):
        add_lyapunov(out, spec)
    return out


def _run(args) -> int:
    for out in (args.npz, args.json):  # before the simulation, not after it
        if out:
            check_output(out)
    record = "config" if args.record is None else ("all" if args.record == "all" else int(args.record))
    config = args.config
    if args.saturation_check:  # the saturation runs: the limit of config saturation_check
        config = resolve_config(args.config or None)
        config["control"]["tau_wheel_max"] = float(config["saturation_check"]["tau_wheel_max"])
    # full-rate record, so that means / envelopes of the 1 kHz torques never alias (afhsm.physics.fullrate)
    res = simulate(args.scenario, args.controller, config, record="all" if args.npz else record)
    meta = res.meta()
    if args.npz:
        cfg = res.setup.config
        every = record_stride(record, int(cfg["simulation"]["record_every"]))
        full = res.series
        transient = float(cfg["metrics"]["transient_s"])
        zoom_at = args.zoom_at if args.zoom_at is not None else 0.5 * (transient + float(full["t"][-1]))
        stats = full_rate_stats(full["t"], full["tau"], full["tau_wheel"], every, zoom_at=zoom_at)
        series = _decimate(full, every, len(full["t"]), res.setup.spec)
        atomic_savez(
            args.npz,
            **series,
            **stats,
            transient_s=np.array(transient),
            settled=np.array(
                [[res.metrics[f"{k}_{a}"] for k in ("t_settle", "t_maxss", "maxss")] for a in WINDOW_AXES]
            ),
            meta=np.array(json.dumps(meta, sort_keys=True)),
        )
    metrics = {k: v for k, v in res.metrics.items()}
    out = {"scenario": args.scenario, "controller": args.controller, "metrics": metrics, "meta": meta}
    if args.json:
        atomic_write_text(args.json, json.dumps(out, indent=2, sort_keys=True) + "\n")
    if not args.quiet:
        keys = (
            "rmse_x",
            "rmse_y",
            "rmse_theta",
            "max_pos",
            "tau_rms_x",
            "tau_rms_y",
            "tau_rms_theta",
            "energy",
            "sat_frac",
        )
        print(f"{args.scenario} x {args.controller}: " + ", ".join(f"{k}={metrics[k]:.4g}" for k in keys))
    return 0


def _record_arg(text: str) -> str:
    """``--record``: 'all' or a positive integer (checked before any run)."""
    if text != "all" and not (text.isdigit() and int(text) >= 1):
        raise argparse.ArgumentTypeError(f"expected 'all' or a positive integer, got {text!r}")
    return text


def cli_parser() -> argparse.ArgumentParser:
    """The parser of ``afhsm run``."""
    ap = argparse.ArgumentParser(
        prog="afhsm run",
        description=(
            "Reads the config; simulates one scenario x controller; writes the time series (NPZ, with "
            "full-rate torque statistics) and the metrics (JSON)."
        ),
    )
    r = ap
    r.add_argument("--scenario", required=True, help="a key of config 'scenarios' (triangle, convex, ...)")
    r.add_argument(
        "--controller",
        required=True,
        choices=sorted(CONTROLLERS),
        help="sm, afhsm (the paper's); sm_tanh, sta, ct_lqr, sm_int (baselines)",
    )
    r.add_argument(
        "--config", default=None, help="YAML config (default: $AFHSM_CONFIG, else the repository's config/config.yaml)"
    )
    output(
        r,
        "--out-npz",
        dest="npz",
        default=None,
        help="write the time series here (keys t, w, w_d, tau, tau_wheel, ...)",
    )
    output(r, "--out-json", dest="json", default=None, help="write the metrics here")
    r.add_argument(
        "--record", type=_record_arg, default=None, help="'all' or every k-th step (default: simulation.record_every)"
    )
    r.add_argument(
        "--saturation-check",
        action="store_true",
        help="use the wheel-torque limit of config saturation_check.tau_wheel_max "
        "(the saturation runs judged by paper_check) instead of control.tau_wheel_max",
    )
    r.add_argument(
        "--zoom-at",
        type=float,
        default=None,
        help="centre (s) of the full-rate zoom window stored in the NPZ (default: the middle "
        "of the run after metrics.transient_s)",
    )
    r.add_argument("--quiet", action="store_true")
    return ap


@command("afhsm run")
def main(argv=None) -> int:
    return _run(cli_parser().parse_args(argv))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
