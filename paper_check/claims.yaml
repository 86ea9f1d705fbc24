# Claims of the AFHSM paper checked against the replication's summary tables.
#
# Read by `python -m paper_check` (see paper_check/__init__.py).  Each entry is
# evaluated in each of its scenarios on a summary table (one row per scenario x
# controller, metric columns of afhsm.physics.metrics.METRIC_NAMES) and gives one verdict row
# per (entry, scenario) with per-metric evidence in the JSON.
#
# Two kinds of entries, never counted together (paper_check/verdicts.py):
#   kind: claim        compares AFHSM with SM (relation rhs is a controller).  Status
#                      reproduced | not_reproduced | inconclusive (a tie: |ratio - 1|
#                      within tie_rule.safety_factor x the measured resolution of the
#                      ratio, results/tables/resolution.csv) | not_checkable.
#   kind: consistency  tests a limit (boundedness, saturation respected).  It can only
#                      show that nothing broke and is never a reproduced claim.  Status
#                      consistent | inconsistent | not_exercised (its exercised_by
#                      condition fails: the checked path was not active).
#
# Fields of an entry
#   id              unique short name
#   kind            claim | consistency
#   data            summary table judged: paper (results/tables/summary.csv, default) or
#                   saturation (results/tables/summary_saturation.csv: the runs with the
#                   wheel-torque limit of config saturation_check.tau_wheel_max)
#   title           one-line statement of what is checked
#   paper           list of {quote, where}: the paper's sentence(s), verbatim, with
#                   section / figures (../shared/paper/afhsm-paper.md)
#   interpretation  how the paper's words are mapped onto summary metrics
#   checkable       false when the words map onto no metric (then no metrics/relation;
#                   reason and evidence say why); default true
#   metrics         summary columns judged; a claim holds in a scenario only if the
#                   relation holds for every metric (each metric is recorded separately)
#   context_metrics summary columns reported next to the verdict, not judged
#   scenarios       scenarios the entry applies to
#   relation        {lhs, op, rhs[, unit]}: lhs is a controller or a list of them
#                   (the relation must hold for each); rhs is a controller (a claim), a
#                   number (a threshold stated here, with its `rationale`) or
#                   {config: dotted.key} (a threshold read from the config file given by
#                   --config); op is one of < <= > >=
#   exercised_by    {metric, op, value}: a consistency check is not_exercised unless
#                   this holds for every lhs controller
#   rationale       why a threshold has its value (required for threshold relations)
#   expected        the recorded status, one value or a mapping scenario -> value
#                   (scenarios left out take reproduced / consistent)
#   expected_practical  (claims only) the recorded status under the practical band (below):
#                   one value or a mapping scenario -> value; scenarios left out take the
#                   scenario's `expected`.  Values: those of `expected`, or equivalent
#   practical_reason    required for every scenario whose expected_practical differs from its
#                   expected: why (text or mapping scenario -> text)
#   finding         (claims only) the id of the finding the claim belongs to (`findings`)
#   reason          required for every scenario recorded with another status: why
#   evidence        required likewise: the numbers / figures that show it
#                   (`reason` and `evidence` may be mappings scenario -> text; a
#                   mapping may only name scenarios the entry judges)
#
# Practical band.  Beside the numerical tie rule, every comparative verdict has a second
# status under a practical-equivalence band b, declared in config/assumptions.yaml (entry
# verdicts.practical_band, with its reason; paper-check --assumptions names another file):
# a metric whose margin (the ratio lhs / rhs of the relation, AFHSM / SM) lies within
# [1 / (1 + b), 1 + b] is EQUIVALENT (a practical tie: not reproduced as lower / higher);
# outside it the relation decides, as under the numerical rule.  The band re-judges the
# comparisons the numerical rule resolves: a numerical tie stays inconclusive.  Per row:
# not_reproduced if a resolved metric fails outside the band, else inconclusive if a
# metric is a numerical tie, else equivalent if a metric lies inside the band, else
# reproduced.  The verdict's `margin` is its least
# favourable metric's ratio (the largest for <, <=; the smallest for >, >=).  The two
# statuses are reported side by side, never pooled.
#
# Findings.  The headline counts findings, not rows: the rows that share one mechanism
# are one finding (`findings` below, `finding:` per claim).  A finding's status, under
# each band apart: not_checkable if every member row is not_checkable; else, over its
# checkable member rows, holds if every one is reproduced, fails if none is, mixed
# otherwise (an equivalent or inconclusive row is not reproduced).
#
# The gate (`python -m paper_check --gate`) fails when a status differs from the one
# recorded here (outcome failed, xpass or changed), under the numerical rule against
# `expected` and under the practical band against `expected_practical`; --strict also
# fails on every claim that is not reproduced (numerical rule).
#
# Expected statuses are NOT decided in advance: every entry is recorded with the
# positive status until the full pipeline has run; a deviation is then recorded with
# its reason and evidence.  Never loosen a relation or a threshold to turn a failure
# into a pass (tests/test_claims_golden.py pins every relation and threshold).

schema_version: 2
controllers: [sm, afhsm]
proposed: afhsm          # `ratio` in the evidence is proposed / baseline
baseline: sm
scenarios:
  triangle: "paper scenario 1, triangle-shaped DT (Sec. 4.3.1, Tables 3-4, Figs 3-12)"
  convex: "paper scenario 2, convex-shaped DT (Sec. 4.3.2, Tables 5-6, Figs 13-22)"
tie_rule:
  safety_factor: 2.0
  rationale: >
    A comparison is a tie (INCONCLUSIVE) when |AFHSM/SM - 1| <= 2 x the numerical
    resolution of that ratio: its largest relative change when the plant RK4 substeps
    double or quadruple at the same control instants and gains, and, where measurement
    noise is on, its relative spread over noise seeds (results/tables/resolution.csv).
    For RK4 (order 4) the error of the base run is Delta / (1 - 2^-4) ~ 1.07 Delta
    (Richardson), so 2 x the change bounds the integration error of the ratio.  The
    control period is not a refinement: it defines the sampled-data controller (SM's
    errors scale with dt), so it is a ranged physical choice, reported in
    results/tables/control_rate.csv, never a tolerance.

findings:
  - id: errors-position
    sentence: AFHSM's x and y tracking errors are below SM's.
  - id: errors-heading
    sentence: AFHSM's heading error is below SM's.
  - id: errors-bound
    sentence: AFHSM keeps the post-transient position and heading errors within a narrower bound than SM.
  - id: heading-overshoot
    sentence: SM overshoots or oscillates during trajectory correction, AFHSM does not.
  - id: effort
    sentence: >-
      AFHSM needs less control effort than SM (lower RMS and peak torques, less control energy, less
      chattering); one mechanism: under the fair gain rule AFHSM's switching gain is about half of SM's.

claims:
  # ------------------------------------------------------------------ tracking errors
  - id: errors-position
    kind: claim
    finding: errors-position
    title: AFHSM x and y tracking errors are below SM's
    paper:
      - where: Abstract
        quote: "The AFHSM control consistently achieves lower trajectory and heading errors while generating smoother control signals with reduced torque demand."
      - where: "Sec. 4.3.2 (scenario 2), Figs 17-19"
        quote: "In contrast, the AFHSM control method demonstrates superior performance, consistently achieving lower tracking and heading angle errors."
    interpretation: >
      "Lower trajectory errors" = lower RMS tracking error over the whole run on each
      position axis separately (the quantities of Figs 7-8 and 17-18), m.
    metrics: [rmse_x, rmse_y]
    context_metrics: [rmse_pos, max_pos]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: not_reproduced
    reason: >
      The size of the deviation depends on the plant: in the Monte Carlo of the report
      (results/robustness/hold_fractions.csv) the claim holds in a fraction of the draws
      on scenario 2 and in almost none on scenario 1, and the headline runs use the
      all-heavier corner of the 60 % box (uncertainty_direction +1, an assumption).
      Under the documented fair setting each controller's switching gain follows its
      own stability condition (SM: gamma bounds |lambda_o|; AFHSM, Eq 55: gamma bounds
      only |e_d|, the residual after the best constant estimate).  SM therefore keeps a
      sliding mode from the start and tracks to the discrete sliding band (~0.1 mm),
      while the AFHSM gain is about half as large and its fuzzy estimate, driven by S2
      at the paper's rate (Eq 53, factor 2), learns the total disturbance only slowly:
      AFHSM tracks to millimetres.  At equal gamma (report: equal-gain experiment, judged
      against the resolution measured at equal gain) AFHSM's errors are below SM's, so
      the estimator works but cannot make up for the smaller gain within these runs.
    evidence:
      triangle: >
        rmse_x 0.135 mm (SM) vs 0.991 mm (AFHSM), ratio 7.3; rmse_y 0.145 mm vs 1.80 mm,
        ratio 12.5, each far beyond its tie limit (1.4e-5, 2.2e-5: results/tables/resolution.csv)
        (results/tables/summary.csv, default config, 10 s hold included); gamma_x,y SM 0.62,
        0.71 vs AFHSM 0.32, 0.32 m/s^2.  At equal gamma AFHSM's errors are below SM's: ratios
        0.978, 0.989 at SM's gamma and 0.73, 0.67 at AFHSM's gamma, each beyond its limit
        (at most 1.5e-5) (results/tables/equal_gain.csv).  Under the measured gain rule the
        claim holds (ratios 0.988, 0.981: results/tables/verdicts_by_rule.csv).
      convex: >
        rmse_x 0.136 mm vs 0.144 mm (ratio 1.056, beyond its tie limit 1.3e-4); rmse_y 0.146 mm
        (SM) vs 3.21 mm (AFHSM), ratio 22; gamma_y SM 0.67 vs AFHSM 0.33 m/s^2.  At equal gamma
        the ratios are 0.993, 0.987 at SM's gamma (limits 1.3e-4, 1.7e-4) and 0.966, 0.79 at
        AFHSM's gamma (limits 4.7e-6, 1.2e-9): AFHSM below SM.  Under the measured rule rmse_y
        still fails (ratio 21: results/tables/verdicts_by_rule.csv).

  - id: errors-heading
    kind: claim
    finding: errors-heading
    title: AFHSM heading error is below SM's
    paper:
      - where: Abstract
        quote: "The AFHSM control consistently achieves lower trajectory and heading errors while generating smoother control signals with reduced torque demand."
      - where: "Sec. 4.3.2 (scenario 2), Figs 17-19"
        quote: "In contrast, the AFHSM control method demonstrates superior performance, consistently achieving lower tracking and heading angle errors."
    interpretation: >
      "Lower heading (angle) errors" = lower RMS heading error theta - theta_d over the
      whole run (Figs 9 and 19), rad.  Kept apart from errors-position so that a
      deviation on one of them can be recorded without hiding the other.
    metrics: [rmse_theta]
    context_metrics: [max_theta]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: {triangle: not_reproduced, convex: reproduced}
    expected_practical: {convex: equivalent}
    practical_reason:
      convex: >
        AFHSM's heading RMS is 1.9 % below SM's (ratio 0.981: 0.241 vs 0.246 mrad), beyond the
        numerical tie limit but inside the 5 % practical band (config/assumptions.yaml
        verdicts.practical_band): a practical tie, not a lower heading error.  On the triangle the
        ratio, 1.052, lies just outside the band, so it stays not reproduced under both rules.
    reason:
      triangle: >
        The heading RMS of scenario 1 is dominated by the 45 deg initial heading error
        (Table 4 starts at theta = 0, the path leaves at 45 deg), which both controllers
        remove with the same linear terms of Eq (44); after it, SM's larger switching gain
        keeps the heading slightly closer.
    evidence:
      triangle: >
        rmse_theta 0.0494 rad (SM) vs 0.0520 rad (AFHSM), ratio 1.052, beyond its tie limit
        8e-8 (the heading RMS is the initial error's decay, independent of the control rate:
        dt slope 0.00, results/tables/control_rate.csv); max |e_theta| after the transient
        0.442 mrad vs 0.471 mrad (results/tables/summary.csv).  At equal gamma AFHSM's heading RMS
        is 0.02 % and 0.08 % below SM's (ratios 0.9998 at SM's gamma, 0.9992 at AFHSM's, each
        beyond its equal-gain tie limit, below 3e-8): the order flips with the gain, so the
        difference is the switching gain's.

  - id: errors-bound
    kind: claim
    finding: errors-bound
    title: AFHSM keeps the post-transient error within a narrower bound than SM
    paper:
      - where: "Sec. 4.3.1 (scenario 1), Figs 7-9"
        quote: "Under 60% uncertainty, the SM controller exhibited substantial deviations from the desired path, particularly around turning points, where rapid changes in direction exacerbate heading instability."
      - where: "Sec. 4.3.1 (scenario 1), Figs 7-9"
        quote: "In stark contrast, the AFHSM controller maintains tracking errors within a narrow bound and ensures stable heading regulation even during aggressive trajectory segments."
      - where: "Sec. 4.3.2 (scenario 2), Figs 17-19"
        quote: "While the level of model uncertainty was relatively moderate compared to more extreme test cases, the SM control method still exhibited noticeable tracking and orientation deviations, particularly at turning points."
    interpretation: >
      "Within a narrow bound ... in stark contrast" to SM's "substantial deviations":
      the bound of an error is its maximum, so AFHSM's maximum position error
      ||(e_x, e_y)|| and maximum heading error |e_theta| after the transient are below
      SM's, m and rad.  "After the transient" is each run's settled window (afhsm.physics.metrics:
      from the first t >= metrics.transient_s at which the rest of the run comes back to
      the error's level, the hold at the end included), so a maximum is never the tail of
      the initial transient.
      The turning points are not windowed separately: the paper defines no window, and
      on these paths both controllers' post-transient maxima occur at the turns or at
      the final stop (the error figures show where).
    metrics: [maxss_pos, maxss_theta]
    context_metrics: [max_pos, max_theta]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: not_reproduced
    reason: >
      The opposite holds: SM, whose switching gain bounds the whole lumped uncertainty
      |lambda_o|, stays in its discrete sliding band (~0.3 mm) after the transient, while
      AFHSM's gain bounds only |e_d| (Eq 55, about half of SM's gamma) and its slowly adapting
      estimate leaves |lambda_o - lambda_hat| above gamma at the turns and at the final stop,
      where its error grows to tens of millimetres.  At equal gamma AFHSM's post-transient
      position maximum is the lower one (ratios 0.98-1.00 at SM's gamma, 0.74, 0.83 at
      AFHSM's), so the position difference is the switching gain's.  The heading maxima
      differ by 3-7 % and AFHSM's stays the higher one at equal gamma on the triangle.
    evidence:
      triangle: >
        max ||e_xy|| after the transient 0.281 mm (SM) vs 16.6 mm (AFHSM), ratio 59; max
        |e_theta| 0.442 mrad vs 0.471 mrad, ratio 1.065 (tie limit 2e-9), both at 100.3 s in
        windows settled from 7.3 s (results/tables/summary.csv: t_settle_*, t_maxss_*; a
        fixed window from 5 s read 5.72 vs 6.13 mrad, the tail of the 45 deg initial
        transient); equal gamma: maxss_pos 0.996, maxss_theta 1.021 at SM's gamma and 0.74,
        1.10 at AFHSM's gamma (limits below 1e-8: position lower, heading higher).
      convex: >
        max ||e_xy|| after the transient 0.295 mm (SM) vs 25.6 mm (AFHSM), ratio 87; max
        |e_theta| 0.403 vs 0.414 mrad, ratio 1.026 (limit 3e-9); equal gamma: 0.979, 0.998 at
        SM's gamma (AFHSM lower); 0.83, 1.04 at AFHSM's gamma (limits below 1e-7: position
        lower, heading higher).

  - id: heading-overshoot
    kind: claim
    finding: heading-overshoot
    checkable: false
    title: SM overshoots or oscillates during trajectory correction, AFHSM does not
    paper:
      - where: "Sec. 4.3.1 (scenario 1), Figs 3, 6, 9"
        quote: "A closer inspection of Figures 3, 6 and 9 reveals that the SM-controlled AMR frequently overshoots or oscillates during trajectory correction, especially in segments with a sharp curvature."
      - where: "Sec. 4.3.2 (scenario 2), Figs 13, 16, 19"
        quote: "A detailed inspection of Figures 13, 16 and 19 highlights the AFHSM controller’s effectiveness in maintaining smooth trajectory adherence and heading stability, whereas the SM-controlled AMR experiences transient oscillations during directional transitions."
    interpretation: >
      Not mapped onto a metric; see reason.
    scenarios: [triangle, convex]
    reason: >
      The paper defines neither overshoot nor oscillation, and its figures are not in the
      paper copy to read them off.  The DTs have no step to overshoot, and inside the
      discrete sliding band a sign() law makes the error change sign at up to the control
      rate, so a sign-change or peak count measures chattering (judged by the smoothness
      claim) rather than the slow oscillation the sentence describes.  Any threshold that
      separated the two would be chosen here, not taken from the paper.
    evidence: >
      The heading errors of both runs are drawn in Figs 9 and 19 (results/report.html);
      SM's post-transient maximum heading error is compared with AFHSM's by errors-bound.

  # ------------------------------------------------------------------ torque demand
  - id: torque-rms
    kind: claim
    finding: effort
    title: AFHSM RMS control torques are below SM's
    paper:
      - where: "Sec. 4.3.1 (scenario 1), Figs 10-12"
        quote: "Despite achieving higher tracking accuracy, the AFHSM controller consistently requires lower control torque magnitudes compared to the SM method."
      - where: Abstract
        quote: "The AFHSM control consistently achieves lower trajectory and heading errors while generating smoother control signals with reduced torque demand."
      - where: "Sec. 4.3.2 (scenario 2), Figs 20-22"
        quote: "The AFHSM controller produces smoother and more energy-efficient torque profiles, indicating not only improved tracking precision but also a reduced actuator workload."
    interpretation: >
      Judged, like every claim, with each controller at its own designed switching gain
      (the paper's comparison); the report's equal-gain experiment shows how much of the
      difference is the gain's and how much the estimator's.
      "Lower control torque magnitudes" read as a lower RMS of the applied generalised
      force tau = T(w)' tau_wheel / r on each axis (the quantities of Figs 10-12 and
      20-22), N, N, N m.
    metrics: [tau_rms_x, tau_rms_y, tau_rms_theta]
    context_metrics: [tau_wheel_rms]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: reproduced

  - id: torque-peak
    kind: claim
    finding: effort
    title: AFHSM peak control torques are below SM's
    paper:
      - where: "Sec. 4.3.1 (scenario 1), Figs 10-12"
        quote: "Despite achieving higher tracking accuracy, the AFHSM controller consistently requires lower control torque magnitudes compared to the SM method."
    interpretation: >
      Judged, like every claim, with each controller at its own designed switching gain
      (the paper's comparison); the report's equal-gain experiment shows how much of the
      difference is the gain's and how much the estimator's.
      "Consistently ... lower control torque magnitudes" read as a lower peak |tau| on
      each axis over the run, N, N, N m.  A separate claim from torque-rms: a lower
      average demand does not imply lower peaks (e.g. at the start or in the turns).
    metrics: [tau_peak_x, tau_peak_y, tau_peak_theta]
    context_metrics: [tau_wheel_peak]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: reproduced

  - id: energy
    kind: claim
    finding: effort
    title: AFHSM control energy (integral of squared wheel torques) is below SM's
    paper:
      - where: Abstract
        quote: "This improvement enhances tracking precision, suppresses chattering, and significantly increases energy efficiency."
      - where: "Sec. 4.3.1 (scenario 1), Figs 10-12"
        quote: "This observation underscores the energy efficiency of the AFHSM approach, as it reduces unnecessary control efforts while maintaining system stability."
      - where: "Sec. 4.3.2 (scenario 2), Figs 20-22"
        quote: "The AFHSM controller produces smoother and more energy-efficient torque profiles, indicating not only improved tracking precision but also a reduced actuator workload."
    interpretation: >
      Judged, like every claim, with each controller at its own designed switching gain
      (the paper's comparison); the report's equal-gain experiment shows how much of the
      difference is the gain's and how much the estimator's.
      The paper has no motor model, so "energy efficiency" is measured as the control
      energy sum_n ||tau_wheel||^2 dt (N^2 m^2 s), the integral of the squared wheel
      torques, the one unit-consistent norm over the four wheels.  The mechanical
      motor work is reported as context.
    metrics: [energy]
    context_metrics: [work, energy_x, energy_y, energy_theta]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: reproduced

  # ------------------------------------------------------------------ smoothness
  - id: smoothness
    kind: claim
    finding: effort
    title: AFHSM torques chatter less than SM's (lower total variation)
    paper:
      - where: Abstract
        quote: "This improvement enhances tracking precision, suppresses chattering, and significantly increases energy efficiency."
      - where: "Sec. 4.3.1 (scenario 1), summary"
        quote: "The AFHSM method effectively minimizes tracking and heading errors, suppresses chattering effects, and delivers smooth control actions with reduced torque demands."
      - where: "Sec. 4.3.2 (scenario 2), Figs 20-22"
        quote: "The AFHSM controller produces smoother and more energy-efficient torque profiles, indicating not only improved tracking precision but also a reduced actuator workload."
    interpretation: >
      Judged, like every claim, with each controller at its own designed switching gain
      (the paper's comparison); the report's equal-gain experiment shows how much of the
      difference is the gain's and how much the estimator's.
      Chattering index = total variation sum_n |tau_a(t_n) - tau_a(t_n-1)| of the
      applied generalised force on each axis.  It grows like 1/dt for a sign() law and
      is comparable here because both controllers run at the same control rate
      (config control.rate_hz).
    metrics: [tv_x, tv_y, tv_theta]
    scenarios: [triangle, convex]
    relation: {lhs: afhsm, op: "<", rhs: sm}
    expected: reproduced

  # ------------------------------------------------------------------ boundedness
  - id: bounded-position
    kind: consistency
    title: Both controllers keep the position error bounded after the transient
    paper:
      - where: "Sec. 4.3.1 (scenario 1), Figs 3-6"
        quote: "The comparative results clearly demonstrate that while both controllers enable the AMR to follow the desired path, the AFHSM controller significantly outperforms the SM controller in terms of robustness, accuracy, and energy efficiency."
    interpretation: >
      "Follow the desired path" = the position error ||(e_x, e_y)|| stays below a
      fixed bound over the settled window (afhsm.physics.metrics, the window the summary
      producer applies; it starts at or after metrics.transient_s, 5 s in
      config/config.yaml).  This checks boundedness (stability), not
      accuracy, which errors-position compares; asymptotic convergence is not tested
      (the disturbance delta(t) of the config never vanishes).
    metrics: [maxss_pos]
    context_metrics: [max_pos]
    scenarios: [triangle, convex]
    relation: {lhs: [sm, afhsm], op: "<", rhs: 0.5, unit: m}
    rationale: >
      The paper gives no number.  0.5 m is 2 d, the wheel-to-wheel width of the
      platform (Table 2: d = 0.25 m): an error below one robot width keeps the robot
      inside a lane of its own width around the DT.  It is also 10 % of the shortest
      waypoint spacing (5 m, Table 5), so the corners of scenario 2 stay resolved, and
      20 x below the run-abort bound simulation.position_error_bound = 10 m, so merely
      finishing a run does not pass.
    expected: consistent

  - id: bounded-heading
    kind: consistency
    title: Both controllers keep the heading error bounded after the transient
    paper:
      - where: Conclusions
        quote: "Furthermore, the method demonstrates the robustness of the AMR trajectory-tracking system, ensuring stable operation despite various model uncertainties and external disturbances, highlighting its superior disturbance rejection capabilities."
    interpretation: >
      "Stable heading regulation" = |theta - theta_d| stays below a fixed bound over
      the settled window (afhsm.physics.metrics, from metrics.transient_s on at the earliest).  Applied to both controllers: Sec. 4.3.1 says both
      follow the path; SM's larger error is judged by errors-heading, not here.
    metrics: [maxss_theta]
    context_metrics: [max_theta]
    scenarios: [triangle, convex]
    relation: {lhs: [sm, afhsm], op: "<", rhs: 0.35, unit: rad}
    rationale: >
      The paper gives no number.  0.35 rad (20 deg) is below a quarter of the 90 deg
      turns of both DTs (the apex of scenario 1, slope +1 to -1, and the four corners
      of scenario 2), so the heading visibly follows every turn of Figs 6 and 16; at
      20 deg the body frame is still in the small-angle regime (sin 0.35 = 0.343, 2 %
      from linear).  It is 18 x below the run-abort bound
      simulation.heading_error_bound_deg = 360 deg.
    expected: consistent

  # ------------------------------------------------------------------ saturation
  - id: torque-saturation
    kind: consistency
    title: Wheel torques stay within the saturation limit
    paper:
      - where: Abstract
        quote: "In addition, a saturation handling mechanism is incorporated to ensure that the control signals remain within feasible limits, thereby preserving actuator integrity and improving practical applicability."
      - where: "Sec. 3, saturation (Eqs 27-29)"
        quote: "In this study, saturation limits are incorporated into each control law and torque input to constrain the applied force, ensuring that the system operates within a safe range while enhancing its stability and efficiency."
    interpretation: >
      The peak applied wheel-motor torque max_n max_i |tau_wheel,i| (N m) does not
      exceed the wheel torque limit.  The limit is read from the config file passed
      with --config (key control.tau_wheel_max), not written here, so the check
      follows the limit the simulations were configured with.  The replication clips
      each wheel torque (Eq 27) before it is applied, so this is a consistency check
      of the saturation path (it fails if the clip is bypassed or the summary was made
      with another limit); sat_frac shows how often the limit is active.
    metrics: [tau_wheel_peak]
    context_metrics: [sat_frac, tau_wheel_rms]
    scenarios: [triangle, convex]
    relation: {lhs: [sm, afhsm], op: "<=", rhs: {config: control.tau_wheel_max}, unit: N m}
    rationale: >
      A physical limit, not a tolerance: the motor torque limit of the configuration
      (config/config.yaml control.tau_wheel_max), compared with <= because a clipped
      torque equals the limit exactly.
    exercised_by: {metric: sat_frac, op: ">", value: 0.0}
    expected: not_exercised
    reason: >
      At the default limit (control.tau_wheel_max = 1 N m) no wheel torque is ever clipped, so
      this check cannot tell a working saturation path from a missing one.  The saturation
      path is judged on the saturation runs (torque-saturation-active,
      bounded-position-saturated).
    evidence: >
      sat_frac 0 in all four default runs; peak wheel torque 0.165 N m (SM) and 0.101 N m
      (AFHSM) on the triangle, 0.188 and 0.128 N m on the convex path
      (results/tables/summary.csv).

  - id: torque-saturation-active
    kind: consistency
    data: saturation
    title: With the limit active, wheel torques stay within it
    paper:
      - where: Abstract
        quote: "In addition, a saturation handling mechanism is incorporated to ensure that the control signals remain within feasible limits, thereby preserving actuator integrity and improving practical applicability."
    interpretation: >
      The same check as torque-saturation, on the saturation runs: both controllers with
      the wheel-torque limit of config saturation_check.tau_wheel_max, low enough that
      every run clips (see its rationale), so the saturation path is exercised.
    metrics: [tau_wheel_peak]
    context_metrics: [sat_frac, tau_wheel_rms]
    scenarios: [triangle, convex]
    relation: {lhs: [sm, afhsm], op: "<=", rhs: {config: saturation_check.tau_wheel_max}, unit: N m}
    rationale: >
      The limit the saturation runs were configured with (config saturation_check.tau_wheel_max),
      compared with <= because a clipped torque equals the limit exactly.
    exercised_by: {metric: sat_frac, op: ">", value: 0.0}

  - id: bounded-position-saturated
    kind: consistency
    data: saturation
    title: With the limit active, both controllers keep the position error bounded
    paper:
      - where: "Sec. 3, saturation (Eqs 27-29)"
        quote: "In this study, saturation limits are incorporated into each control law and torque input to constrain the applied force, ensuring that the system operates within a safe range while enhancing its stability and efficiency."
    interpretation: >
      "Operates within a safe range while enhancing its stability" with saturation
      active: the position error after the transient stays below the bound of
      bounded-position on the saturation runs.
    metrics: [maxss_pos]
    context_metrics: [sat_frac, max_pos]
    scenarios: [triangle, convex]
    relation: {lhs: [sm, afhsm], op: "<", rhs: 0.5, unit: m}
    rationale: >
      The bound of bounded-position (2 d, one robot width), so that the saturated and the
      default runs are held to the same limit.
    exercised_by: {metric: sat_frac, op: ">", value: 0.0}
