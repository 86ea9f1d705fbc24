"""The NPZ series contract of a run (keys, shapes, checks) and the per-controller styles:
what :func:`load_series` accepts and the drawing can rely on."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...render.style import CONTROLLER_STYLE
from .catalog import (
    AXIS_INDEX,
    CONTROLLER_ORDER,
    FALLBACK_COLOURS,
    FALLBACK_LINESTYLES,
    FALLBACK_MARKERS,
    N_MARKERS,
    OPTIONAL_OTHER,
    OPTIONAL_SERIES,
    REQUIRED_KEYS,
)

# ----------------------------------------------------------------------------- input


def load_series(path, controller: str | None = None, scenario: str | None = None) -> dict:
    """Read and validate one simulation NPZ; returns ``t, w, w_d, tau`` and ``meta``.

    Raises ``ValueError`` naming the file (and the key) if the file is missing or
    unreadable, a required key is missing, shapes or values are invalid, or the
    embedded ``meta`` names another scenario / controller than expected.
    """
    path = Path(path)
    who = f"{controller} " if controller else ""
    if not path.is_file():
        raise ValueError(f"{who}time series file '{path}' does not exist")
    try:
        npz = np.load(path, allow_pickle=False)
    except Exception as exc:  # zipfile / pickle errors of a corrupt file
        raise ValueError(f"{who}time series file '{path}' is not a readable NPZ file: {exc}") from exc
    with npz:
        files = set(npz.files)
        out = {}
        for key in REQUIRED_KEYS:
            if key not in files:
                raise ValueError(
                    f"{who}time series file '{path}' has no key '{key}' "
                    f"(needed: {', '.join(REQUIRED_KEYS)}; found: {', '.join(sorted(files)) or 'none'})"
                )
            try:
                out[key] = np.asarray(npz[key], dtype=float)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{who}time series file '{path}': key '{key}' is not numeric") from exc
        for key in OPTIONAL_SERIES:
            if key in files:
                out[key] = np.asarray(npz[key], dtype=float)
        for key in OPTIONAL_OTHER:
            if key in files:
                out[key] = np.asarray(npz[key], dtype=float)
        meta = {}
        if "meta" in files:
            try:
                meta = json.loads(str(npz["meta"][()]))
            except Exception as exc:
                raise ValueError(f"{who}time series file '{path}': key 'meta' is not a JSON string") from exc
    t = out["t"]
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"{who}time series file '{path}': key 't' must have shape (n,), n >= 2, got {t.shape}")
    n = t.size
    for key, tail in REQUIRED_KEYS.items():
        if out[key].shape != (n, *tail):
            raise ValueError(
                f"{who}time series file '{path}': key '{key}' has shape {out[key].shape}, expected {(n, *tail)}"
            )
        if not np.all(np.isfinite(out[key])):
            raise ValueError(f"{who}time series file '{path}': key '{key}' has non-finite values")
    for key, tail in OPTIONAL_SERIES.items():
        if key in out and out[key].shape != (n, *tail):
            raise ValueError(
                f"{who}time series file '{path}': key '{key}' has shape {out[key].shape}, expected {(n, *tail)}"
            )
    for key, shape in OPTIONAL_OTHER.items():
        if key in out:
            v = out[key]
            ok = v.ndim == len(shape) and all(
                want is None or got == want for got, want in zip(v.shape, shape, strict=True)
            )
            if not ok:
                raise ValueError(
                    f"{who}time series file '{path}': key '{key}' has shape {v.shape}, "
                    f"expected {tuple('m' if x is None else x for x in shape)}"
                )
    for key in (*OPTIONAL_SERIES, *OPTIONAL_OTHER):
        if key in out and not np.all(np.isfinite(out[key])):
            raise ValueError(f"{who}time series file '{path}': key '{key}' has non-finite values")
    if "zoom_t" in out and "zoom_tau" in out and out["zoom_tau"].shape[0] != out["zoom_t"].shape[0]:
        raise ValueError(f"{who}time series file '{path}': keys 'zoom_t' and 'zoom_tau' differ in length")
    if not np.all(np.diff(t) > 0):
        raise ValueError(f"{who}time series file '{path}': key 't' is not strictly increasing")
    if isinstance(meta, dict):
        for field, expected in (("scenario", scenario), ("controller", controller)):
            if expected is not None and field in meta and meta[field] != expected:
                raise ValueError(
                    f"time series file '{path}': key 'meta' says {field} '{meta[field]}', expected '{expected}'"
                )
    out["meta"] = meta if isinstance(meta, dict) else {}
    out["path"] = str(path)
    return out


def require(d: dict, keys, what: str) -> None:
    """Raise ``ValueError`` naming the file and the first missing key ``what`` needs."""
    for key in keys:
        if key not in d:
            raise ValueError(
                f"time series file '{d.get('path', '?')}' has no key '{key}', needed for {what} "
                "(full-rate statistics written by 'afhsm run'; rerun the simulation)"
            )


def controller_order(controllers) -> list[str]:
    known = [c for c in CONTROLLER_ORDER if c in controllers]
    return known + sorted(c for c in controllers if c not in CONTROLLER_ORDER)


def style_of(controllers: list[str]) -> dict:
    """Controller -> ``{"color", "ls", "marker", "mfc", "label"}``: colour, line style and marker differ."""
    styles, k = {}, 0
    for c in controllers:
        if c in CONTROLLER_STYLE:
            styles[c] = dict(CONTROLLER_STYLE[c])
            continue
        colour = FALLBACK_COLOURS[k % len(FALLBACK_COLOURS)]
        styles[c] = {
            "color": colour,
            "ls": FALLBACK_LINESTYLES[k % len(FALLBACK_LINESTYLES)],
            "marker": FALLBACK_MARKERS[k % len(FALLBACK_MARKERS)],
            "mfc": colour,
            "label": c,
        }
        k += 1
    return styles


def sparse_marks(st: dict, n: int, k: int, n_ctrl: int) -> dict:
    """Line2D keywords of sparse markers for controller ``k`` of ``n_ctrl`` on a line of ``n`` points:
    :data:`N_MARKERS` per line, staggered between the controllers so that they never coincide."""
    step = max(n // N_MARKERS, 1)
    start = min(int(step * (k + 0.5) / max(n_ctrl, 1)), n - 1)
    return {
        "marker": st["marker"],
        "markevery": slice(start, None, step),
        "ms": 5.5,
        "mfc": st["mfc"],
        "mec": "0.15" if st["mfc"] != "white" else st["color"],
        "mew": 0.9,
    }


def grey_value(colour) -> float:
    """Luma (ITU-R BT.601: 0.299 R + 0.587 G + 0.114 B, in [0, 1]) of a Matplotlib colour.

    What a greyscale printout or ``PIL.Image.convert("L")`` shows of that colour.
    """
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return 0.299 * r + 0.587 * g + 0.114 * b


def check_same_desired(data: dict, paths: dict) -> None:
    names = list(data)
    ref = data[names[0]]
    scale = max(1.0, float(np.max(np.abs(ref["w_d"]))))
    for c in names[1:]:
        d = data[c]
        m = min(ref["t"].size, d["t"].size)
        if not (
            np.allclose(ref["t"][:m], d["t"][:m], rtol=0, atol=1e-9)
            and np.allclose(ref["w_d"][:m], d["w_d"][:m], rtol=0, atol=1e-9 * scale)
        ):
            raise ValueError(
                f"key 'w_d' differs between '{paths[names[0]]}' and '{paths[c]}': "
                "the runs do not follow the same desired trajectory (different scenario or config?)"
            )


def error_unit(peak: float, angular: bool):
    """(unit label, factor from m or deg) giving readable numbers for ``peak``."""
    if angular:  # always deg: Figs 9 and 19 (and every caption) in one unit, whatever the peak
        return "deg", 1.0
    if peak >= 0.1:
        return "m", 1.0
    if peak >= 1e-4:
        return "mm", 1e3
    return "µm", 1e6


def axis_series(d: dict, axis: str):
    """(actual, desired) of one axis in plot units (m, deg)."""
    j = AXIS_INDEX[axis]
    w, wd = d["w"][:, j], d["w_d"][:, j]
    if axis == "theta":
        return np.degrees(w), np.degrees(wd)
    return w, wd


def axis_error(d: dict, axis: str) -> np.ndarray:
    j = AXIS_INDEX[axis]
    e = d["w"][:, j] - d["w_d"][:, j]
    return _wrap_deg(np.degrees(e)) if axis == "theta" else e


def transient_of(data: dict) -> float:
    vals = [float(d["transient_s"]) for d in data.values() if "transient_s" in d]
    return vals[0] if vals else 0.0


def stats_rate_text(data) -> str:
    """``"1 kHz"`` (or ``"500 Hz"`` ...): the rate the NPZ statistics were computed at."""
    dts = [float(d["stats_dt"]) for d in data.values() if "stats_dt" in d]
    if not dts:
        return "full rate"
    hz = round(1.0 / dts[0], 6)
    return f"{hz / 1e3:.4g} kHz" if hz >= 1e3 else f"{hz:.4g} Hz"


def tau_limit(data) -> float:
    vals = {c: d.get("meta", {}).get("tau_wheel_max") for c, d in data.items()}
    got = {c: v for c, v in vals.items() if v is not None}
    if not got:
        raise ValueError("no run's meta has 'tau_wheel_max' (control.tau_wheel_max of the run's config)")
    if len({float(v) for v in got.values()}) > 1:
        raise ValueError(f"the runs have different tau_wheel_max: {got}")
    return float(next(iter(got.values())))


def _wrap_deg(a):
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


def figure_series(simdir, sc: str) -> dict | None:
    """The SM and AFHSM series of a scenario for the agreement sentences, or None if absent."""
    if simdir is None:
        return None
    paths = {c: Path(simdir) / f"{sc}_{c}.npz" for c in ("sm", "afhsm")}
    if not all(p.is_file() for p in paths.values()):
        return None
    return {c: load_series(p, controller=c, scenario=sc) for c, p in paths.items()}
