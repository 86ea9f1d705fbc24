"""Captions of the scenario figures: the claims each figure bears on, the paper's sentences
about the figure (:func:`paper_quotes`, from paper_check/claims.yaml) and the one sentence
saying whether it agrees with the paper, read from the paper_check verdict of its metric
(:func:`agreement_sentence`)."""

from __future__ import annotations

import math
import re

import numpy as np

from ...numerics import _libm
from .catalog import AXES, AXIS_INDEX, AXIS_NAME, LABELS, TIE_REL
from .series import axis_error, error_unit, require, stats_rate_text, tau_limit, transient_of

#: the claims of paper_check/claims.yaml a figure of each kind (and axis) bears on
FIGURE_CLAIMS = {
    ("xy", None): ("errors-position", "errors-heading"),
    ("pose", "x"): ("errors-position",),
    ("pose", "y"): ("errors-position",),
    ("pose", "theta"): ("errors-heading",),
    ("error", "x"): ("errors-position", "errors-bound"),
    ("error", "y"): ("errors-position", "errors-bound"),
    ("error", "theta"): ("errors-heading", "errors-bound"),
    ("tau", "x"): ("torque-rms", "torque-peak", "smoothness"),
    ("tau", "y"): ("torque-rms", "torque-peak", "smoothness"),
    ("tau", "theta"): ("torque-rms", "torque-peak", "smoothness"),
    ("wheel", None): ("torque-saturation",),
}


#: "Figs 3-6", "Figs 3, 6, 9", "Fig 7" in a quote's ``where`` (claims.yaml)
_FIGS = re.compile(r"\bFigs?\.?\s+(\d+(?:\s*(?:[-–,]|and)\s*\d+)*)")


def _figure_numbers(where: str) -> set[int]:
    """The figure numbers a quote's ``where`` names (ranges expanded)."""
    out: set[int] = set()
    for m in _FIGS.finditer(where):
        for part in re.split(r"\s*(?:,|and)\s*", m.group(1)):
            ends = [int(x) for x in re.split(r"\s*[-–]\s*", part)]
            out.update(range(ends[0], ends[-1] + 1))
    return out


def paper_quotes(number: int | None, verdicts) -> list[dict]:
    """The paper's sentences about Figure ``number``: the ``{quote, where}`` of the ``paper_check.json``
    verdicts (the claims file's ``paper`` field, verbatim) whose ``where`` names the figure, each once,
    in the claims file's order; [] for an unnumbered figure or when none names it."""
    if not number:
        return []
    out, seen = [], set()
    for v in verdicts:
        for q in v.get("paper") or ():
            if q["quote"] not in seen and number in _figure_numbers(q["where"]):
                seen.add(q["quote"])
                out.append({"quote": q["quote"], "where": q["where"]})
    return out


def paper_says(number: int | None, verdicts) -> str | None:
    """What the paper says of Figure ``number``, both reports' words: its :func:`paper_quotes`,
    each quoted with where it is printed, or that no quoted sentence names it; None for an
    unnumbered figure (an addition) or without verdicts."""
    if not number or not verdicts:
        return None
    quotes = paper_quotes(number, verdicts)
    if not quotes:
        return f"no sentence quoted in paper_check/claims.yaml names Figure {number}."
    return "; ".join(f'"{q["quote"]}" ({q["where"]})' for q in quotes) + "."


def related_verdicts(kind: str, axis: str | None, verdicts) -> str:
    """ "claim: LABEL; ..." of the ``paper_check.json`` verdicts (one scenario's) of the claims a
    figure of ``kind`` / ``axis`` bears on (:data:`FIGURE_CLAIMS`); "" when there are none."""
    related = [v for c in FIGURE_CLAIMS.get((kind, axis), ()) for v in verdicts if v["claim"] == c]
    return "; ".join(f"{v['claim']}: {v['label']}" for v in related)


# ----------------------------------------------------------------------------- agreement


def _fmt_err(v: float, angular: bool) -> str:
    unit, f = error_unit(abs(v), angular)
    return f"{v * f:.3g} {unit}"


def _compare(name_sm: float, name_af: float, tie_rel: float) -> int:
    """-1 if AFHSM's value is lower, +1 if higher, 0 if within ``tie_rel`` of SM's."""
    sm, af = name_sm, name_af
    if abs(af - sm) <= tie_rel * max(abs(sm), abs(af)):
        return 0
    return -1 if af < sm else 1


#: every comparative sentence names the gain rule of the runs it reads (afhsm.plumbing.rules)
RULE_NOTE = ", both at their fair-rule gains"


#: the paper_check metrics an agreement sentence reads: (claim, metric) per figure kind and axis
SENTENCE_METRICS = {
    ("xy", None): (("errors-position", "rmse_x"), ("errors-position", "rmse_y")),
    **{(k, a): (("errors-position", f"rmse_{a}"),) for k in ("pose", "error") for a in ("x", "y")},
    **{(k, "theta"): (("errors-heading", "rmse_theta"),) for k in ("pose", "error")},
    **{("tau", a): (("torque-rms", f"tau_rms_{a}"), ("smoothness", f"tv_{a}")) for a in AXES},
}
_OPS = {"<": float.__lt__, "<=": float.__le__, ">": float.__gt__, ">=": float.__ge__}


def _judged(ratio: float, tie_limit: float, op: str) -> str:
    """paper_check's rule for one ratio AFHSM/SM (``paper_check.verdicts.judge_ratio``): a tie when
    ``|ratio - 1| <= tie_limit``, else reproduced when ``ratio op 1`` holds."""
    if abs(ratio - 1.0) <= tie_limit:
        return "inconclusive"
    return "reproduced" if _OPS[op](float(ratio), 1.0) else "not_reproduced"


def _metric_status(m: dict) -> str:
    """The status paper_check gave one metric of a verdict (its recorded ``tie`` and ``holds``)."""
    if m.get("tie"):
        return "inconclusive"
    return "reproduced" if m.get("holds") else "not_reproduced"


def _opening(statuses) -> str:
    """The sentence's verdict from the statuses of the figure's metrics (paper_check's)."""
    s = set(statuses)
    if s == {"reproduced"}:
        return "Agrees with the paper"
    if "not_reproduced" in s:
        return "Agrees only in part with the paper" if "reproduced" in s else "Disagrees with the paper"
    return "Inconclusive (a tie within paper_check's tie limit, twice the measured resolution)"


def _verdict_metrics(kind: str, axis: str | None, verdicts) -> list[tuple[dict, dict]] | None:
    """``[(verdict, metric), ...]`` of :data:`SENTENCE_METRICS` found in ``verdicts``, or None if any is missing."""
    out = []
    for claim, metric in SENTENCE_METRICS.get((kind, axis), ()):
        found = [
            (v, m) for v in verdicts if v.get("claim") == claim for m in v.get("metrics", []) if m["metric"] == metric
        ]
        if not found or not {"sm", "afhsm"} <= set(found[0][1].get("values") or {}):
            return None
        out.append(found[0])
    return out or None


def _tie_note(m: dict) -> str:
    if not m.get("tie"):
        return ""
    return f" (a tie: |AFHSM/SM − 1| = {abs(m['ratio'] - 1):.2g} ≤ tie limit {m['tie_limit']:.2g})"


def _claims_said(pairs) -> str:
    """`` paper_check: claim errors-position NOT REPRODUCED.`` for the verdicts the sentence read."""
    rows = list({v["claim"]: v for v, _ in pairs}.values())
    return " paper_check: " + "; ".join(f"claim {v['claim']} {v['label']}" for v in rows) + "."


def _error_sentence(kind: str, pairs) -> str:
    phrases = []
    for _v, m in pairs:
        a = m["metric"].rsplit("_", 1)[1]
        angular = a == "theta"
        val = {c: math.degrees(m["values"][c]) if angular else m["values"][c] for c in ("sm", "afhsm")}
        st = _metric_status(m)
        rel = {"reproduced": "below", "not_reproduced": "above", "inconclusive": "level with"}[st]
        if st == "not_reproduced" and m["values"]["afhsm"] < m["values"]["sm"]:
            rel = "not below"  # a relation other than "<" (never in the claims file)
        phrases.append(
            f"AFHSM's RMS {AXIS_NAME[a]} error over the run, {_fmt_err(val['afhsm'], angular)}, is {rel} SM's "
            f"{_fmt_err(val['sm'], angular)}{_tie_note(m)}"
        )
    opening = _opening(_metric_status(m) for _, m in pairs)
    return f"{opening}: {'; '.join(phrases)}{RULE_NOTE}." + _claims_said(pairs)


def _pct(r: float) -> str:
    """A ratio near 1 as a percentage with the digits that show how near (99.96 %, 102.2 %)."""
    return f"{100 * r:.4g} %" if abs(r - 1) < 0.1 else f"{100 * r:.3g} %"


def _equal_gain_note(axis: str, pairs) -> str:
    """What the runs at equal switching gain found for the figure's metrics (the verdicts' ``equal_gain``,
    from results/tables/equal_gain.csv), or "" when the verdicts carry none."""
    at = {}
    for v, m in pairs:
        for c, e in (v.get("equal_gain") or {}).items():
            r, lim = (e.get("ratios") or {}).get(m["metric"]), (e.get("tie_limits") or {}).get(m["metric"])
            if r is None or lim is None:
                return ""
            op = (m.get("checks") or [{}])[0].get("op", "<")
            at.setdefault(c, []).append((float(r), _judged(float(r), float(lim), op)))
    if not at or any(len(vals) != 2 for vals in at.values()):
        return ""
    statuses = {s for vals in at.values() for _, s in vals}
    if statuses == {"reproduced"}:
        verb = "stays lower"
    elif "reproduced" in statuses:
        verb = "stays lower only in part"
    else:
        verb = "is no longer lower"
    sym = {"x": "τ_X", "y": "τ_Y", "theta": "τ_θ"}[axis]
    parts = [f"{_pct(vals[0][0])} and {_pct(vals[1][0])} at {LABELS.get(c, c)}'s γ" for c, vals in at.items()]
    return (
        f" At equal switching gain (results/tables/equal_gain.csv) AFHSM {verb}: its RMS {sym} and total "
        f"variation are, as shares of SM's, {' and '.join(parts)}."
    )


def _tau_sentence(axis: str, pairs, stats_rate: str) -> str:
    (_v_rms, m_rms), (_v_tv, m_tv) = pairs
    sym = {"x": "τ_X", "y": "τ_Y", "theta": "τ_θ"}[axis]
    facts = (
        f"AFHSM's RMS generalised force {sym} is {100 * m_rms['ratio']:.0f} % of SM's{_tie_note(m_rms)} and its "
        f"total variation (at {stats_rate}) {100 * m_tv['ratio']:.0f} % of SM's{_tie_note(m_tv)}{RULE_NOTE}"
    )
    opening = _opening(_metric_status(m) for _, m in pairs)
    return f"{opening}: {facts}." + _claims_said(pairs) + _equal_gain_note(axis, pairs)


def agreement_sentence(
    kind: str,
    axis: str | None,
    sm: dict,
    afhsm: dict,
    *,
    transient_s: float | None = None,
    tie_rel: float = TIE_REL,
    verdicts=None,
) -> str:
    """One sentence: does the figure agree with what the paper says of it (Sec 4.3)?

    The paper says SM has the larger tracking errors (Figs 4-9 / 14-19: AFHSM
    "outperforms ... accuracy", SM "substantial deviations") and AFHSM the lower and
    smoother torques (Figs 10-12 / 20-22).

    With ``verdicts`` (the ``paper_check.json`` verdicts of the figure's scenario, as the
    report passes them) the sentence reads the verdict of the figure's metrics
    (:data:`SENTENCE_METRICS`): their values, and their status under paper_check's tie
    rule (REPRODUCED, NOT REPRODUCED, or INCONCLUSIVE: a tie within twice the measured
    resolution), so that caption and verdict cannot disagree; it names the claim's
    verdict, and under a torque figure what the runs at equal switching gain found:

    * ``xy``: ``rmse_x`` and ``rmse_y`` of claim errors-position;
    * ``pose`` / ``error``: ``rmse_<axis>`` of errors-position (x, y) or errors-heading (θ);
    * ``tau``: ``tau_rms_<axis>`` of torque-rms and ``tv_<axis>`` of smoothness;
    * ``wheel`` (no paper counterpart): peak |tau_wheel| against the limit, and the
      torque-saturation check.

    Without ``verdicts``, or when they lack a metric, the sentence is the figure's own
    comparison from the two runs' series (:func:`load_series` dicts) and says so: RMS
    error after ``transient_s`` (default the NPZ's ``transient_s``, else 0), the
    full-rate RMS and total variation of the generalised force (NPZ ``tau_rms``,
    ``tau_tv``); values within ``tie_rel`` (relative) are a tie.
    """
    if kind not in ("xy", "pose", "error", "tau", "wheel"):
        raise ValueError(f"unknown figure kind {kind!r}")
    if kind in ("pose", "error", "tau") and axis not in AXIS_INDEX:
        raise ValueError(f"figure kind {kind!r} needs an axis x, y or theta, got {axis!r}")
    data = {"sm": sm, "afhsm": afhsm}
    if kind == "wheel":
        for c, d in data.items():
            require(d, ("tau_wheel_peak",), f"the wheel-torque sentence of {c}")
        tmax = tau_limit(data)
        p = {c: float(np.max(d["tau_wheel_peak"])) for c, d in data.items()}
        checks = [v for v in verdicts or () if v.get("claim") == "torque-saturation"]
        said = f" paper_check: check torque-saturation {checks[0]['label']}." if checks else ""
        return (
            f"Not in the paper (an addition): peak |τ_wheel| is {p['sm']:.3g} N·m for SM and "
            f"{p['afhsm']:.3g} N·m for AFHSM, {100 * max(p.values()) / tmax:.0f} % of the limit "
            f"{tmax:g} N·m at most." + said
        )
    pairs = _verdict_metrics(kind, axis, verdicts) if verdicts is not None else None
    if pairs is not None:
        if kind == "tau":
            return _tau_sentence(axis, pairs, stats_rate_text(data))
        return _error_sentence(kind, pairs)
    own = "" if verdicts is None else " (no paper_check verdict of this figure's metrics: the figure's own comparison)"
    return _own_sentence(kind, axis, data, transient_s, tie_rel) + own


def _own_sentence(kind, axis, data, transient_s, tie_rel) -> str:
    """The agreement sentence from the runs' series alone (no verdict): see :func:`agreement_sentence`."""
    if kind == "tau":
        j = AXIS_INDEX[axis]
        for c, d in data.items():
            require(d, ("tau_rms", "tau_tv"), f"the torque sentence of {c}")
        rms = {c: float(d["tau_rms"][j]) for c, d in data.items()}
        tv = {c: float(d["tau_tv"][j]) for c, d in data.items()}
        c_rms, c_tv = _compare(rms["sm"], rms["afhsm"], tie_rel), _compare(tv["sm"], tv["afhsm"], tie_rel)
        sym = {"x": "τ_X", "y": "τ_Y", "theta": "τ_θ"}[axis]
        pr = f"{100 * rms['afhsm'] / rms['sm']:.0f} %" if rms["sm"] > 0 else "n/a"
        pt = f"{100 * tv['afhsm'] / tv['sm']:.0f} %" if tv["sm"] > 0 else "n/a"
        facts = (
            f"AFHSM's RMS generalised force {sym} is {pr} of SM's and its total variation "
            f"(at {stats_rate_text(data)}) {pt} of SM's{RULE_NOTE}"
        )
        if c_rms < 0 and c_tv < 0:
            return f"Agrees with the paper: {facts}."
        if c_rms > 0 and c_tv > 0:
            return f"Disagrees with the paper: {facts}."
        if c_rms == 0 and c_tv == 0:
            return f"Inconclusive (a tie within {100 * tie_rel:g} %): {facts}."
        return f"Agrees only in part with the paper: {facts}."
    if transient_s is None:
        transient_s = transient_of(data)

    def rms_err(d):
        m = d["t"] >= transient_s
        if np.count_nonzero(m) < 2:
            m = np.ones_like(d["t"], dtype=bool)
        if kind == "xy":
            e = _libm.hypot(*(d["w"][m, :2] - d["w_d"][m, :2]).T)
        else:
            e = axis_error(d, axis)[m]
            if axis == "theta":
                e = np.radians(e)  # back to rad, _fmt_err shows deg
        return float(np.sqrt(np.mean(e * e)))

    r = {c: rms_err(d) for c, d in data.items()}
    angular = axis == "theta" and kind != "xy"
    if angular:
        r_disp = {c: math.degrees(v) for c, v in r.items()}
    else:
        r_disp = r
    what = "position error" if kind == "xy" else f"{AXIS_NAME[axis]} error"
    after = f" after {transient_s:g} s" if transient_s > 0 else ""
    sm_t, af_t = _fmt_err(r_disp["sm"], angular), _fmt_err(r_disp["afhsm"], angular)
    cmp_ = _compare(r["sm"], r["afhsm"], tie_rel)
    if cmp_ < 0:
        return f"Agrees with the paper: AFHSM's RMS {what}{after}, {af_t}, is below SM's {sm_t}{RULE_NOTE}."
    if cmp_ > 0:
        return f"Disagrees with the paper: AFHSM's RMS {what}{after}, {af_t}, is above SM's {sm_t}{RULE_NOTE}."
    return (
        f"Inconclusive (a tie within {100 * tie_rel:g} %): AFHSM's RMS {what}{after} is {af_t}, SM's {sm_t}{RULE_NOTE}."
    )
