"""one_change.json and its sentences: the one source of README's, the report's and the variant's text."""

from __future__ import annotations

#: where the minimal variant ships (the sentences name it)
SHIPPED_VARIANT = "config/variants/all_claims_hold.yaml"


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def one_change_summary(cfg, choices, result: dict, pairs, start: dict | None, grid: int, bisections: int) -> dict:
    """The content of one_change.json: the one source of every sentence about the band and the variant.

    Parameters
    ----------
    cfg : dict
        Validated base configuration.
    choices : list of Choice
        The multiverse's choices.
    result : dict
        :func:`one_change`'s result.
    pairs : list of (claim, scenario)
        The comparative claim rows.
    start : dict or None
        The minimisation's start (``design_point``, ``distance``), None without one.
    grid, bisections : int
        The band search's settings, recorded.

    Returns
    -------
    dict
        ``band``, ``evaluations``, ``grid``, ``bisections``, ``n_pairs``, ``variant`` (the
        shipped path) and ``minimal`` (changes, reverted, greedy_kept, inert, start, steps,
        verdicts, y, n_hold; None without an all-hold point).
    """
    out = {
        "band": result["band_rows"],
        "evaluations": result["evaluations"],
        "grid": int(grid),
        "bisections": int(bisections),
        "n_pairs": len(pairs),
        "variant": SHIPPED_VARIANT,
        "minimal": None,
    }
    m = result["minimal"]
    if m is not None:
        v = result["minimal_point"]["verdicts"]
        out["minimal"] = {
            "changes": {k: m["levels"][k] for k in m["kept"]},
            "reverted": [k for k in m["start_changes"] if k not in m["kept"]],
            "greedy_kept": m["greedy_kept"],
            "inert": m["inert"],
            "start": start,
            "start_changes": m["start_changes"],
            "steps": m["steps"],
            "verdicts": {f"{c}/{s}": v[(c, s)]["status"] for c, s in pairs},
            "y": {f"{c}/{s}": float(v[(c, s)]["y"]) for c, s in pairs},
            "n_hold": sum(bool(v[p]["holds"]) for p in pairs),
        }
    return out


def _known(r: dict) -> str:
    bits = []
    if r.get("low_holds_at", "") != "":
        bits.append(f"holds at {_fmt(r['low_holds_at'])}, not at {_fmt(r['low_fails_at'])}")
    if r.get("high_holds_at", "") != "":
        bits.append(f"holds at {_fmt(r['high_holds_at'])}, not at {_fmt(r['high_fails_at'])}")
    return f" ({'; '.join(bits)})" if bits else ""


def band_sentence(summary: dict) -> str:
    """One sentence per searched choice: where every comparative claim holds, from one_change.json.

    Parameters
    ----------
    summary : dict
        :func:`one_change_summary` (or one_change.json read back).

    Returns
    -------
    str
        The sentence ("" without a searched choice).
    """
    parts = []
    by_choice: dict = {}
    for r in summary["band"]:
        by_choice.setdefault(r["choice"], []).append(r)
    n = summary["n_pairs"]
    printed_hold = {}
    for e in summary["evaluations"]:
        printed_hold.setdefault(e["choice"], {})[_fmt(e["level"])] = e["n_hold"]
    for name, rows in by_choice.items():
        r0 = rows[0]
        at = printed_hold.get(name, {}).get(_fmt(r0["printed"]))
        tail = f" (at the printed {_fmt(r0['printed'])}: {at} of {n})" if at is not None else ""
        rng = f"its declared range [{_fmt(r0['range_low'])}, {_fmt(r0['range_high'])}]"
        if r0["band_low"] == "":
            parts.append(f"no single value of {name} in {rng} makes all {n} comparative claims hold{tail}")
            continue
        ivs = " and ".join(f"[{_fmt(r['band_low'])}, {_fmt(r['band_high'])}]{_known(r)}" for r in rows)
        edge = " (up to the top of the range: the band may go on beyond it)" if rows[-1]["at_range_high"] else ""
        parts.append(
            f"changing only {name} makes all {n} comparative claims hold for {name} in {ivs} of {rng}{edge}{tail}"
        )
    if not parts:
        return ""
    return "At the printed setting, " + "; ".join(parts) + "."


def variant_sentence(summary: dict) -> str:
    """What the shipped all-claims variant changes and what it does, from one_change.json.

    Parameters
    ----------
    summary : dict
        :func:`one_change_summary` (or one_change.json read back).

    Returns
    -------
    str
        The text: its first sentence says what the variant changes and how many claims hold
        there; the rest how it was found (the greedy set, the single change, inert keys).
    """
    m = summary.get("minimal")
    if m is None:
        return f"No design point has every comparative claim holding: {summary['variant']} ships no setting."
    ch = ", ".join(f"{k} = {_fmt(v['level'])} (printed {_fmt(v['printed'])})" for k, v in m["changes"].items())
    st = m["start"] or {}
    y = m.get("y") or {}
    tight = max(y, key=y.get) if y else None
    text = (
        f"{summary['variant']} is the minimal all-claims variant: {len(m['changes'])} "
        f"change{'s' if len(m['changes']) != 1 else ''} from the printed "
        f"setting, {ch}; {m['n_hold']} of {summary['n_pairs']} comparative claims reproduce there"
    )
    if tight is not None:
        text += f" (tightest {tight}, ln(AFHSM/SM) = {y[tight]:+.3f})"
    gk = m.get("greedy_kept", list(m["changes"]))
    text += (
        f". From the most central all-hold design point (point {st.get('design_point', '?')}, "
        f"{len(m['start_changes'])} changes), reverting every change not needed, one at a time, kept {len(gk)} "
        f"({', '.join(gk)})"
    )
    if sorted(gk) != sorted(m["changes"]):
        text += f"; tried alone, {', '.join(m['changes'])} makes every claim hold by itself"
    if m["inert"]:
        text += f"; inert there (its revert changed no run): {', '.join(m['inert'])}"
    return text + "."
