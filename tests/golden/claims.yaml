# Golden record of every entry of paper_check/claims.yaml: id, kind, judged table,
# metrics, relation (operator and threshold), exercise condition and the recorded
# status per scenario.  tests/test_claims_golden.py fails on any difference, so
# loosening a relation or a threshold, or recording a new deviation, needs a visible
# edit here.  Add one line to `changes` with the date and the reason for every edit.
changes:
  - "2026-12-16: schema 2: claims and consistency checks apart (a check of the replication's own
    consistency is not a claim of the paper); errors-bound and
    heading-overshoot added; saturation judged on the saturation runs; statuses recorded after
    the default run with the 10 s hold."
tie_rule:
  safety_factor: 2.0
claims:
  errors-position:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - rmse_x
    - rmse_y
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: not_reproduced
      convex: not_reproduced
  errors-heading:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - rmse_theta
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: not_reproduced
      convex: reproduced
  errors-bound:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - maxss_pos
    - maxss_theta
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: not_reproduced
      convex: not_reproduced
  heading-overshoot:
    kind: claim
    data: paper
    checkable: false
    metrics: []
    relation:
      lhs: []
      op: <
      rhs: n/a
    exercised_by: null
    expected:
      triangle: not_checkable
      convex: not_checkable
  torque-rms:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - tau_rms_x
    - tau_rms_y
    - tau_rms_theta
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: reproduced
      convex: reproduced
  torque-peak:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - tau_peak_x
    - tau_peak_y
    - tau_peak_theta
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: reproduced
      convex: reproduced
  energy:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - energy
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: reproduced
      convex: reproduced
  smoothness:
    kind: claim
    data: paper
    checkable: true
    metrics:
    - tv_x
    - tv_y
    - tv_theta
    relation:
      lhs:
      - afhsm
      op: <
      rhs: sm
    exercised_by: null
    expected:
      triangle: reproduced
      convex: reproduced
  bounded-position:
    kind: consistency
    data: paper
    checkable: true
    metrics:
    - maxss_pos
    relation:
      lhs:
      - sm
      - afhsm
      op: <
      rhs: 0.5
      unit: m
    exercised_by: null
    expected:
      triangle: consistent
      convex: consistent
  bounded-heading:
    kind: consistency
    data: paper
    checkable: true
    metrics:
    - maxss_theta
    relation:
      lhs:
      - sm
      - afhsm
      op: <
      rhs: 0.35
      unit: rad
    exercised_by: null
    expected:
      triangle: consistent
      convex: consistent
  torque-saturation:
    kind: consistency
    data: paper
    checkable: true
    metrics:
    - tau_wheel_peak
    relation:
      lhs:
      - sm
      - afhsm
      op: <=
      rhs:
        config: control.tau_wheel_max
      unit: N m
    exercised_by:
      metric: sat_frac
      op: '>'
      value: 0.0
    expected:
      triangle: not_exercised
      convex: not_exercised
  torque-saturation-active:
    kind: consistency
    data: saturation
    checkable: true
    metrics:
    - tau_wheel_peak
    relation:
      lhs:
      - sm
      - afhsm
      op: <=
      rhs:
        config: saturation_check.tau_wheel_max
      unit: N m
    exercised_by:
      metric: sat_frac
      op: '>'
      value: 0.0
    expected:
      triangle: consistent
      convex: consistent
  bounded-position-saturated:
    kind: consistency
    data: saturation
    checkable: true
    metrics:
    - maxss_pos
    relation:
      lhs:
      - sm
      - afhsm
      op: <
      rhs: 0.5
      unit: m
    exercised_by:
      metric: sat_frac
      op: '>'
      value: 0.0
    expected:
      triangle: consistent
      convex: consistent
