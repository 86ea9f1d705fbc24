"""The gain-design rules and the claim families: one table every layer reads.

A core module of constants without imports, so that reading the table pulls in
neither the judge (paper_check, which reads it lazily) nor a study: a job whose code
is the table's does not rerun when the judge changes.

The paper gives no switching gains; the rule that sizes them is a declared fork
(:mod:`afhsm.study.gain_rules` runs each one).  Every rule has a ``gamma_from``
label, the name outside readers of ``resolution.csv`` know, and a short label the
report and README print.  The claims split into error claims and effort claims: under
the fair rule every effort verdict follows from one mechanism (AFHSM's smaller
switching gain), so they are counted as one finding, never as eight.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["GainRule", "GAIN_RULES", "GAMMA_FROM", "ERROR_CLAIMS", "EFFORT_CLAIMS"]


class GainRule(NamedTuple):
    gamma_from: str  # column gamma_from of resolution.csv
    label: str  # how the report and README name it
    description: str  # the report's legend


#: rule name -> its table row, in the order the report shows them (fair first: the headline)
GAIN_RULES = {
    "fair": GainRule("own", "fair (headline)", "each controller's own a priori stability condition (headline)"),
    "equal_sm": GainRule("sm", "equal γ, SM's", "both controllers at SM's fair gamma"),
    "equal_afhsm": GainRule("afhsm", "equal γ, AFHSM's", "both controllers at AFHSM's fair gamma"),
    "measured": GainRule(
        "measured",
        "measured",
        "each gamma sized in one shot from the gamma-free bound measured along its own fair run, with the gain margin",
    ),
    "sm_min": GainRule("sm_min", "SM at its minimum", "AFHSM fair; SM at the measured bound without the gain margin"),
    "afhsm_min": GainRule(
        "afhsm_min", "AFHSM at its minimum", "SM fair; AFHSM at the measured bound without the gain margin"
    ),
}
#: gain rule -> its ``gamma_from`` label
GAMMA_FROM = {name: r.gamma_from for name, r in GAIN_RULES.items()}

#: the claims whose metrics are errors, and those whose metrics are effort (claims.yaml ids)
ERROR_CLAIMS = ("errors-position", "errors-heading", "errors-bound")
EFFORT_CLAIMS = ("torque-rms", "torque-peak", "energy", "smoothness")
