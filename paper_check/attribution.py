"""Attribution of a comparative verdict: the verdicts with both controllers at SM's and at
AFHSM's switching gain (the equal-gain table) and the one-line cause of the fair verdict (the
switching gain, the estimator, neither, or mixed)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .evidence import comparative_status, metric_evidence, practical_status_of, resolution_at_equal_gain
from .inputs import InputError


def index_equal_gain(rows: Iterable[Mapping], doc: Mapping) -> dict:
    """``{(scenario, gamma_from): {controller: row}}`` of the equal-gain table."""
    out: dict = {}
    for r in rows:
        try:
            key = (str(r["scenario"]), str(r["gamma_from"]))
            out.setdefault(key, {})[str(r["controller"])] = r
        except KeyError as exc:
            raise InputError(f"equal-gain table: missing column {exc}") from None
    return out


def attribute(
    claim: Mapping,
    scenario: str,
    verdict: Mapping,
    eq: Mapping,
    doc: Mapping,
    resolution: Mapping | None,
    safety: float,
    band: float | None = None,
) -> tuple[dict, str]:
    """Verdicts at equal switching gain and the one-line cause of the fair verdict.

    Returns ``({gamma_from: {"status", "ratios"}}, cause)``.  The cause reads:

    * *switching gain* -- at neither equal gain does the fair verdict persist (it
      reverses or becomes a tie);
    * *estimator* -- the verdict persists with both controllers at the same gain
      (each gain), so it comes from what differs then: the fuzzy estimator;
    * *neither* -- tie under the fair rule and at both equal gains;
    * *mixed* -- the verdict persists at one equal gain only.
    """
    out = {}
    for src in (doc["baseline"], doc["proposed"]):
        rows = eq.get((scenario, src))
        if rows is None or not all(c in rows for c in doc["controllers"]):
            raise InputError(f"equal-gain table: missing rows scenario={scenario!r}, gamma_from={src!r}")
        vals = {c: {} for c in doc["controllers"]}
        for m in claim["metrics"]:
            for c in doc["controllers"]:
                try:
                    vals[c][m] = float(rows[c][m])
                except (KeyError, TypeError, ValueError):
                    raise InputError(
                        f"equal-gain table: column {m!r} missing or not a number "
                        f"(scenario={scenario!r}, controller={c!r}, "
                        f"gamma_from={src!r})"
                    ) from None
        ev, sources = [], set()
        for m in claim["metrics"]:
            r, source = resolution_at_equal_gain(resolution, scenario, m, src)
            ev.append(metric_evidence(m, claim["relation"], vals, None, doc, r, safety))
            sources.add(source)
        out[src] = {"status": comparative_status(ev), "ratios": {e["metric"]: e["ratio"] for e in ev}}
        if band is not None:  # beside the numerical status, never in the cause (which is the numerical rule's)
            out[src]["practical_status"] = practical_status_of(ev, band)
        if resolution is not None:
            out[src]["tie_limits"] = {e["metric"]: e.get("tie_limit") for e in ev}
            out[src]["resolution_from"] = " / ".join(sorted(s for s in sources if s))
    fair = verdict["status"]
    eq_statuses = [o["status"] for o in out.values()]
    same = sum(st == fair for st in eq_statuses)
    listed = ", ".join(f"{st.replace('_', ' ')} at {src.upper()}'s γ" for src, st in zip(out, eq_statuses, strict=True))
    if fair == "inconclusive" and same == len(eq_statuses):
        cause = "neither: a tie under the fair rule and at equal gain"
    elif same == len(eq_statuses):
        cause = f"estimator: persists at equal gain ({listed})"
    elif same == 0:
        cause = f"switching gain: does not persist at equal gain ({listed})"
    else:
        cause = f"mixed: persists at one equal gain only ({listed})"
    return out, cause
