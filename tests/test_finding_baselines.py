"""Where AFHSM stands among the baselines, as README and the report's first screen say it
(afhsm.study.multiverse.finding.baselines_sentence): every number from the matched-effort table, the practical
tie judged by the run's declared band, a baseline that cannot reach AFHSM's effort said so."""

import csv
import json

from afhsm.study.matched_effort import COLUMNS
from afhsm.study.multiverse.finding import baselines_sentence


def _table(tmp_path, ratios: dict, band=0.05):
    """A matched-effort table: ``ratios[controller]`` is the rms-error ratio of every matched axis,
    or None for a controller whose gain cannot reach AFHSM's effort (status 'no crossing')."""
    (tmp_path / "tables").mkdir(exist_ok=True)
    rows = []
    for sc in ("triangle", "convex"):
        for ctl, ratio in ratios.items():
            for ax in ("x", "y", "theta"):
                base = dict.fromkeys(COLUMNS, "")
                rows.append({**base, "scenario": sc, "controller": ctl, "quantity": "fair", "axis": ax,
                             "status": "fair gains, not matched", "scale": "1.0", "ratio_rmse": "3.0"})  # fmt: skip
                matched = ratio is not None
                rows.append({**base, "scenario": sc, "controller": ctl, "quantity": "tau_rms", "axis": ax,
                             "status": "matched" if matched else "no crossing",
                             "scale": "0.5" if matched else "nan",
                             "ratio_rmse": repr(ratio) if matched else "nan"})  # fmt: skip
    with open(tmp_path / "tables" / "matched_effort.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    (tmp_path / "paper_check.json").write_text(json.dumps({"practical_band": {"value": band}}))
    return tmp_path


def test_a_baseline_inside_the_band_is_called_a_practical_tie(tmp_path):
    text = baselines_sentence(_table(tmp_path, {"sm_int": 1.01, "sm": 1.3}))
    sm_int, sm = text.split("; ")
    assert "1.01× AFHSM's rms error" in sm_int and "adds nothing measurable" in sm_int
    assert "1.3× AFHSM's rms error" in sm and "adds nothing" not in sm


def test_outside_the_band_it_is_not(tmp_path):
    text = baselines_sentence(_table(tmp_path, {"sm_int": 1.06}))
    assert "1.06×" in text and "adds nothing" not in text
    # the band is the run's own: widened, the same ratio becomes a tie
    assert "adds nothing measurable" in baselines_sentence(_table(tmp_path, {"sm_int": 1.06}, band=0.1))


def test_a_baseline_that_cannot_reach_the_effort_is_said_so(tmp_path):
    text = baselines_sentence(_table(tmp_path, {"sm_tanh": None}))
    assert "boundary-layer SM cannot be brought to AFHSM's torque rms" in text
    assert "3× AFHSM's rms error" in text  # its own fair gains' ratio instead


def test_no_table_no_sentence(tmp_path):
    assert baselines_sentence(tmp_path) is None
