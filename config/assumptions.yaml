# Where every value of config/config.yaml comes from.  The values themselves live
# only in config.yaml; this file gives, per key, its source and the reason for it.
# The report's "Assumptions" table is built from it (with the values of the run),
# and tests/test_config.py checks that every key of config.yaml is listed here.
#   source: paper  -> equation / table / section of the paper
#   source: assumption -> the paper is silent; `reason` says why this value
- key: uncertainty
  source: paper
  ref: Sec 4.1
  reason: "\"model uncertainties were assumed to be 60% of d, m2 and I2\"."
- key: uncertainty_direction
  source: assumption
  reason: >-
    The paper gives the size of the perturbation, not its sign. +1 (heavier, larger robot)
    follows its motivation "the AMR carries different loads". The robustness sweep draws both signs.
  range:
    kind: value
    low: -1.0
    high: 1.0
    per_key: [d, m2, I2]
    reason: >-
      Each of d, m2, I2 of the true plant anywhere inside the paper's 60 % box (factor 1 + 0.6 t, t in [-1, 1]):
      the paper gives the box, not the plant in it, so both the direction and the size of the deviation are open.
      The controllers stay designed for the whole box.
- key: robot.r
  source: paper
  ref: Table 2
- key: robot.l
  source: paper
  ref: Table 2
- key: robot.d
  source: paper
  ref: Table 2
- key: robot.m1
  source: paper
  ref: Table 2
- key: robot.m2
  source: paper
  ref: Table 2
- key: robot.I1
  source: paper
  ref: Table 2
- key: robot.I2
  source: paper
  ref: Table 2
- key: robot.psi_deg
  source: assumption
  ref: Eqs (3), (5), (7)
  reason: >-
    Never given. psi = 45 deg (the roller angle named in Sec 2) zeroes the third column of T(w):
    rank 2, heading uncontrollable (see errata). psi = 0 makes the lever arm sqrt(2) d sin(pi/4 - psi)
    equal to d, the "distance from W to each wheel" of Table 2.
  range:
    kind: value
    low: 0.0
    high: 30.0
    reason: >-
      Rotational lever arm sqrt(2) d sin(45 deg - psi) from d (psi = 0) down to 0.37 d (psi = 30 deg); 45 deg, the
      roller angle named in Sec 2, is excluded because it makes T(w) rank 2 (heading uncontrollable).
- key: friction.f
  source: assumption
  ref: Eqs (6)-(8)
  reason: >-
    No values given. 0.2 N per wheel at the rim = rolling resistance of ~1.8 % of the static
    load per wheel (4.5 kg robot).
  range:
    kind: factor
    low: 0.0
    high: 3.0
    reason: >-
      From no friction (the paper's equations allow f = 0) to 0.6 N per wheel, ~5 % rolling resistance: rubber
      Mecanum rollers on carpet.
- key: friction.smoothing_speed
  source: assumption
  ref: Eq (6)
  reason: >-
    sgn(zeta_dot) regularised as zeta_dot / sqrt(zeta_dot^2 + eps^2), eps = 0.1 rad/s (5 mm/s at the
    rim): keeps the plant Lipschitz so that RK4 converges at 4th order (tested); 0 gives the exact sign.
  range:
    kind: log_value
    low: 0.01
    high: 1.0
    reason: >-
      Regularisation of sgn(zeta_dot) from 0.5 mm/s to 5 cm/s at the rim; below 0.01 rad/s the friction Jacobian
      (~3/eps) exceeds what RK4 at 1 kHz integrates stably.
- key: friction.wheel_speed
  source: paper (corrected)
  ref: Eq (7)
  reason: Eq (7) multiplies positions; wheel speeds need velocities (erratum eq7_positions). The chosen form is used by the plant and by the controller's nominal friction term in p (Eq 18), so eq7_printed adds no controller-plant mismatch.
- key: disturbance.bias
  source: assumption
  ref: Eq (10)
  reason: >-
    delta is never given. A constant push of 1 N (about a 1 deg floor slope for this robot) and
    0.1 N m: a bias is what an adaptive estimator is for, and what a real floor gives.
  range:
    kind: factor
    low: 0.0
    high: 3.0
    reason: >-
      Multiple of the configured push (1, 1 N, 0.1 N m): 0 = a level floor with no constant load (the paper's
      simulation may have had none), 3 = ~3 N, a floor slope of ~4 deg (the steepest ramp indoor robots are
      usually rated for).
- key: disturbance.amplitude
  source: assumption
  ref: Eq (10)
  reason: Half the bias, a slowly varying component on top of it.
  range:
    kind: factor
    low: 0.0
    high: 3.0
    reason: Multiple of the configured sine (0.5, 0.5 N, 0.05 N m), from none to 1.5 N, the size of the largest bias.
- key: disturbance.omega
  source: assumption
  ref: Eq (10)
  reason: 0.5-0.9 rad/s, slower than the error dynamics (decay rate 1/s), different per axis.
  range:
    kind: log_factor
    low: 0.2
    high: 5.0
    reason: >-
      Multiple of (0.5, 0.7, 0.9) rad/s: from quasi-static (0.1 rad/s) to 4.5 rad/s, above the error dynamics'
      bandwidth (decay rate 1/s), where an adaptive estimate can no longer follow.
- key: disturbance.phase_deg
  source: assumption
  reason: Zero; the robustness sweep draws random phases.
  range:
    kind: offset
    low: 0.0
    high: 360.0
    reason: A common phase offset added to every axis; any phase is as plausible as zero.
- key: trajectory.speed
  source: assumption
  ref: Sec 4.3
  reason: >-
    No timing is given. Waypoints are reached at times proportional to the chord length at 1 m/s,
    a typical indoor AMR speed (convex path: 100 s; triangle: 141 s).
  range:
    kind: log_value
    low: 0.5
    high: 2.0
    reason: Mean speed from a slow 0.5 m/s to 2 m/s, the upper end of indoor AMR speeds (convex path 200 s to 50 s).
- key: trajectory.heading
  source: assumption
  ref: Eq (12)
  reason: >-
    theta_d is never given. "tangent": a C2 clamped spline through the path-tangent heading at each
    waypoint, so heading errors appear "around turning points" as the paper discusses.
  range:
    kind: choice
    values: [tangent, constant]
    reason: theta_d is never given; the tangent heading and a constant heading are the two readings of Figs 6, 16.
- key: trajectory.heading_deg
  source: assumption
  reason: Used only with heading = constant.
  range:
    kind: value
    low: 0.0
    high: 45.0
    reason: >-
      Used only with heading = constant: from Table 4's initial theta = 0 to 45 deg, the direction the triangle path
      leaves in.
- key: trajectory.hold_s
  source: assumption
  reason: >-
    The paper's runs end at the last waypoint. A 10 s rest there (10 time constants of the nominal
    error dynamics, decay rate 1/s) lets the robot settle before it is judged: the post-transient
    maxima include the settled error, and the report shows whether an error still grows at the end.
  range:
    kind: value
    low: 0.0
    high: 20.0
    reason: No hold (the paper's figures end at the last waypoint) to 20 s, long enough for the estimator to settle.
- key: scenarios.triangle.waypoints
  source: paper
  ref: Table 3
- key: scenarios.triangle.initial_pose
  source: paper
  ref: Table 4
  reason: >-
    (0, 0, 0 deg); with the tangent heading theta_d(0) = 45 deg, so scenario 1 starts with a 45 deg
    heading error.
- key: scenarios.triangle.first_figure
  source: paper
  ref: Figs 3-12
- key: scenarios.convex.waypoints
  source: paper
  ref: Table 5
- key: scenarios.convex.initial_pose
  source: paper
  ref: Table 6
- key: scenarios.convex.first_figure
  source: paper
  ref: Figs 13-22
- key: controllers
  source: paper
  ref: Sec 4
  reason: Classical SM against AFHSM.
- key: control.rate_hz
  source: assumption
  reason: >-
    MATLAB-like fixed-step model: 1 kHz control with zero-order hold. Chattering (total variation)
    scales with this rate; both controllers use the same.
  range:
    kind: log_value
    low: 500.0
    high: 2000.0
    reason: Fixed-step MATLAB models are commonly run at 0.5-2 ms; embedded motor-control loops run at 0.5-2 kHz.
- key: control.substeps
  source: assumption
  reason: One RK4 step per control period; the plant error is then far below the ZOH error (tested).
  range:
    kind: none
    reason: >-
      A numerical resolution, not a modelling choice: the plant error is far below the ZOH error at 1 step (tested);
      the resolution study varies it. Not part of the multiverse.
- key: control.sigma
  source: assumption
  ref: Eq (29)
  reason: >-
    "a tunable positive parameter"; 0.1 (10 %). Its effect enters lambda_o (Eq 31 corrected) and both
    controllers' gain bounds.
  range:
    kind: value
    low: 0.0
    high: 0.5
    reason: '"a tunable positive parameter" (Eq 29): from no range reduction to a 50 % margin.'
- key: control.tau_wheel_max
  source: assumption
  ref: Eq (27)
  reason: >-
    The saturation limit must be physical: a wheel-motor torque of 1 N m (geared DC motors on ~5 kg
    Mecanum platforms). The nominal runs need ~0.2 N m; tighter limits are a stress test.
  range:
    kind: log_value
    low: 0.3
    high: 3.0
    reason: >-
      Geared DC wheel motors of ~5 kg platforms, 0.3-3 N m stall torque; below 0.3 N m the nominal demand (~0.2 N m)
      is at the limit (the saturation study covers tighter limits).
- key: control.gain_margin
  source: assumption
  ref: Eq (55)
  reason: >-
    20 % above each controller's a priori bound (SM: sup |lambda_o|; AFHSM: sup |e_d|, Eq 55), computed
    along the desired trajectory over the 8 corners of the uncertainty box and divided through the input
    gain B (the plant applies B tau_w, B = I_p^-1 diag(1, 1, h_p/h_n) I_n / (1 + sigma), down to 0.61 at 60 %).
  range:
    kind: value
    low: 1.05
    high: 2.0
    reason: From a bare 5 % above each a priori bound to twice it, both controllers alike.
- key: control.adaptation_rate
  source: paper
  ref: Eq (53)
  reason: The factor 2 of the printed update law; with it V of Eq (46) (1/2 trace term) is the Lyapunov function.
  range:
    kind: log_value
    low: 0.5
    high: 128.0
    reason: >-
      eta is the literal factor 2 of Eq (53), but the paper calls the update law's gain tunable in spirit (Eq 46 weights
      the trace term); a factor 4 below to 64 above, the span of the gain map (robustness.gain_map).
- key: control.fuzzy_centres
  source: paper
  ref: Eq (64)
- key: control.surface
  source: paper (corrected)
  ref: Eqs (26), (48)
  reason: S2 = S1_dot + S1 as Eqs (48)-(50) use; Eq (26) prints a minus (erratum eq26_surface).
- key: control.adaptation
  source: paper (corrected)
  ref: Eqs (45), (53)
  reason: Sign of the update law for which V decreases (erratum eq45_eq53_sign).
- key: metrics.transient_s
  source: assumption
  reason: >-
    The settled window's earliest start (afhsm.physics.metrics): five time constants of the nominal error dynamics
    e'' + 2e' + 2e = 0 (decay rate 1/s). The window itself starts per run and axis where the error has stopped
    falling from its transient (metrics.settle_s), so this minimum only keeps the first seconds out.
  range:
    kind: none
    reason: >-
      Enters only the after-transient maxima maxss_* (errors-bound and the bounded-* checks); with the settled window
      a later minimum changes them only where the window starts before it. Not part of the multiverse. Plausible span
      2-10 s (2-10 time constants).
- key: metrics.settle_s
  source: assumption
  reason: >-
    One time constant of the nominal error dynamics (decay rate 1/s): the settled window starts at the first t at
    which the rest of the run, from t + settle_s on, reaches the largest |e| of [t, t + settle_s), so a maximum
    after the transient is never the tail of the transient itself (on the triangle a fixed 5 s start read the
    heading error at 5.72 mrad, still falling from its 45 deg start, where it settles near 0.44 mrad).
  range:
    kind: none
    reason: >-
      Enters only maxss_*; a longer span starts the window later and can only lower or keep maxss (the maximum lies
      in the rest of the run), a shorter one can catch a slow transient. Not part of the multiverse. Plausible span
      0.5-3 s.
- key: metrics.grid_s
  source: assumption
  reason: >-
    Candidate window starts every 0.1 s, a tenth of settle_s; the maxima are exact at the control rate (block maxima
    of every sample), only the start is rounded up to this grid.
  range:
    kind: none
    reason: >-
      A resolution setting of the window start, not a physical one: the maximum lies at least settle_s after the
      start, so a finer grid moves the start, not maxss; a grid as coarse as settle_s can step past a peak
      (tests/test_settled_window.py).
- key: control.membership_scaling
  source: assumption
  ref: Eqs (57)-(64)
  reason: >-
    Not in the paper; off ("none") by default. With the printed unit-width memberships centred at
    k c_j (c = 0.1-0.2) the millimetre errors leave every rule activation nearly constant, so the
    estimator is an integral of S2 (afhsm.study.estimator). "error_scale" divides each input by s_j so the
    errors span the +-3 c_j range and the rules discriminate; reported beside the paper's rule base.
  range:
    kind: choice
    values: [none, error_scale]
    reason: The paper's rule base on the raw errors, or the inputs scaled so the rules discriminate (afhsm.study.estimator).
- key: control.membership_input_scale
  source: assumption
  reason: >-
    s_j = E_j / (3 c_j), E_j the largest post-transient |e_j| of the two default AFHSM runs with the
    paper's memberships (10 mm, 26 mm, 6 mrad, 21 mm/s, 33 mm/s, 2 mrad/s), one significant figure.
    Chosen from the error magnitudes only, not from any claim metric. Used only with error_scale.
  range:
    kind: log_factor
    low: 0.25
    high: 4.0
    reason: >-
      A factor 4 either side of s_j (used only with error_scale): from memberships that saturate on the errors to
      ones that barely vary, the span between "rules discriminate" and the paper's near-constant activations.
- key: estimator.eq55_merge_gap_s
  source: assumption
  ref: Eq (55)
  reason: >-
    Failures of gamma_i > |lambda_o,i - lambda_hat_i| closer than 0.5 s form one listed interval: the
    1 kHz switching makes the gap cross gamma many times within one episode; half the 1 s time constant
    of the nominal error dynamics.
  range:
    kind: none
    reason: Bookkeeping of the Eq (55) diagnostics (which intervals are listed), not a modelling choice.
- key: simulation.position_error_bound
  source: assumption
  reason: A run beyond 10 m of position error has failed; it stops with an error naming the time.
  range:
    kind: none
    reason: A stop criterion, not a modelling choice; a stopped run is recorded with its status.
- key: simulation.heading_error_bound_deg
  source: assumption
  reason: One full turn of heading error.
  range:
    kind: none
    reason: A stop criterion, not a modelling choice.
- key: simulation.record_every
  source: assumption
  reason: Time series for the figures every 10 ms; metrics use every control step.
  range:
    kind: none
    reason: Recording only; metrics use every control step.
- key: saturation_check.tau_wheel_max
  source: assumption
  ref: Eq (27)
  reason: >-
    The default limit (1 N m) is never reached (saturated fraction 0), so the saturation claims are
    judged on separate runs of both controllers with this limit: 80 % of the smallest peak wheel torque
    any run needs at the default limit (AFHSM, triangle: 0.10 N m), rounded down to 0.01 N m, so every
    run clips (measured: SM saturated 99 % of the time, AFHSM 0.5 % on the triangle and 21 % on the
    convex path). Fixed before the verdicts were read; the saturation stress study sweeps the limit.
  range:
    kind: none
    reason: Only for the saturation claims (threshold claims, not comparative); the saturation study sweeps it.
- key: verdicts.resolution_refinements
  source: assumption
  reason: >-
    The numerical resolution of every judged metric is its relative change when the plant RK4 substeps
    double and quadruple at the same control instants and gains (results/tables/resolution.csv): numerical
    error only, the closed loop keeps its definition.  A comparison inside tie_rule.safety_factor
    (paper_check/claims.yaml) times that resolution is INCONCLUSIVE.
  range:
    kind: none
    reason: A numerical resolution setting of the verdicts, not a modelling choice.
- key: verdicts.noise_seeds
  source: assumption
  reason: >-
    Where measurement noise is on, the AFHSM/SM ratio is judged over this many seeds (common to both
    controllers); its relative standard deviation joins the resolution.
  range:
    kind: none
    reason: A statistical resolution setting of the verdicts, not a modelling choice.
- key: verdicts.practical_band
  source: assumption
  value: 0.05
  read_by: paper_check
  reason: >-
    Practical-equivalence band of the comparative verdicts, read from this entry by paper_check (its one source; not
    a key of config.yaml: it changes no run): a comparison whose ratio AFHSM / SM lies within [1/1.05, 1.05] is
    EQUIVALENT, a practical tie, beside the numerical tie rule (tie_rule, paper_check/claims.yaml). 5 % on a ratio is
    a common engineering convention for "no practical difference": below what a control engineer reading two
    torque or error traces would call a difference (the paper prints no performance numbers, only figures, whose
    spread could set it). The headline numbers were already known when the band was added; the value is a
    convention fixed before the band's verdicts were computed, not chosen from them, and it is not retuned to move a
    verdict.
  range:
    kind: none
    reason: A convention of the verdicts (how large a difference must be to count), not a modelling choice.
- key: verdicts.control_rates_hz
  source: assumption
  reason: >-
    Control rates of the convergence study (results/tables/control_rate.csv): the control period defines the
    sampled-data controller, so its effect is reported as a physical dependence with each controller's dt slope.
  range:
    kind: none
    reason: The rates of a reported study; the control rate itself is ranged (control.rate_hz).
- key: fronts.gamma_scale_min
  source: assumption
  reason: Lower end of the fronts' gamma grid, as a multiple of SM's fair gamma (two decades to gamma_scale_max).
  range: {kind: none, reason: A setting of the fronts study; the fronts themselves range the gain.}
- key: fronts.gamma_scale_max
  source: assumption
  reason: Upper end of the fronts' gamma grid (three times SM's fair gamma).
  range: {kind: none, reason: A setting of the fronts study; the fronts themselves range the gain.}
- key: fronts.gamma_scales
  source: assumption
  reason: >-
    Number of log-spaced gamma scales of the fronts, the same grid for every controller (at least 48, so that no controller's front is resolved more coarsely than another's):
    each controller's fair-rule and paper-default gains are added to it as exact points, and every verdict is
    checked again at half this density.
  range: {kind: none, reason: A resolution setting of the fronts study.}
- key: fronts.min_overlap
  source: assumption
  reason: >-
    Smallest overlap at which a front pair is judged: the common effort range must cover at least half (0.5) of
    each controller's own effort range, in decades of the efforts its sweep reaches (first written as the range
    along its Pareto front; changed to the sweep's range, with the value 0.5 kept, because a front's high end sits
    at its lowest error and on a plateau of nearly equal errors jumps with the sampling). A claim "lower at
    every effort" compares the controllers where both can be tuned; on less than half of either one's range the
    verdict describes where a sweep ends more than the controllers, so such a pair is NOT COMPARABLE, never
    reproduced. One half is a convention (the majority of each range), fixed before the equal-sampling verdicts
    were computed and not retuned to move a verdict.
  range: {kind: none, reason: A convention of the fronts' verdicts (when a comparison counts), not a modelling choice.}
- key: fronts.adaptation_rates
  source: assumption
  reason: AFHSM's eta over the declared range of control.adaptation_rate (0.5-128), in octaves.
  range: {kind: none, reason: A setting of the fronts study, spanning a declared range.}
- key: fronts.baselines
  source: assumption
  reason: The baselines drawn beside the SM and AFHSM fronts.
  range: {kind: none, reason: A setting of the fronts study.}
- key: fronts.plant_draws
  source: assumption
  reason: Number of plants in the uncertainty box over which each front setting is judged by its worst case (0 = the headline plant); with fronts.box_corners they are the figure's bands instead, never judged.
  range: {kind: none, reason: A setting of the fronts study (its robust variant).}
- key: fronts.plant_seed
  source: assumption
  reason: Seed of the fronts' plant draws (draw k uses rng([plant_seed, k])).
  range: {kind: none, reason: A seed.}
- key: fronts.box_corners
  source: assumption
  reason: >-
    true judges every front setting by its worst case over the 8 corners of the uncertainty box (d, m2, I2 at
    nominal x (1 +- uncertainty), the corners the gain design already covers), the plant_draws draws giving only
    the figure's bands; false (the default run) keeps the plants above. Off in the default run because 8 corners
    and 20 draws multiply the fronts' CPU time by 24.6 (measured, convex: 487 against 19.8 CPU s), the default
    run's by about 2.5, beyond the 1.5x of the default run a study may add to it (docs/performance.md); config/variants/fronts_robust.yaml
    turns it on.
  range: {kind: none, reason: A setting of the fronts study (its whole-box variant).}
- key: robustness.seed
  source: assumption
  reason: Any fixed seed; every draw is a function of (seed, level, draw index) only.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.levels
  source: assumption
  reason: Five levels from 0 to 80 %; the paper reports 60 % only.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.draws_per_level
  source: assumption
  reason: 40 draws keep the default pipeline within a few minutes on 2 cores; the Wilson interval shows the resulting uncertainty.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.shard_size
  source: assumption
  reason: Draws per Snakemake job; a cluster run uses larger shards. Results do not depend on it (tested).
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.gain_map.gamma_scales
  source: assumption
  reason: Multiples of each controller's designed switching gain, a factor 16 either side.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.gain_map.adaptation_rates
  source: assumption
  reason: Around the paper's factor 2 of Eq (53), a factor 256 range.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.baselines
  source: assumption
  reason: >-
    Stronger baselines than classical SM; their gains follow documented rules in afhsm.physics.controllers
    (boundary layer 10 sliding bands; super-twisting from the Moreno-Osorio condition on sup |d lambda_o/dt|;
    computed torque with control.lqr, Q = diag(4, 0), R = 1, which reproduces Eq (44)'s linear part).
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.saturation.tau_limits
  source: assumption
  reason: From the 1 N m default down to 0.03 N m, where the nominal demand (~0.2 N m peak) is far beyond the limit.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.baseline_settings.boundary_layer_factor
  source: assumption
  reason: >-
    Boundary layer of sm_tanh, phi_i = 10 gamma_i dt: ten discrete sliding bands, so the linear law inside
    the layer converges without chattering (b gamma dt / phi <= 0.18).
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.baseline_settings.lqr_q
  source: assumption
  reason: Q = diag(4, 0) with R = 1 gives K = [2, 2], the linear part of Eq (44); ct_lqr is then SM without the robust term.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.baseline_settings.sta_rate_bound
  source: assumption
  reason: >-
    The Moreno-Osorio condition of the super-twisting design needs a Lipschitz bound C of the perturbation
    (|rho_dot| <= C). lambda_o0 is smooth except at the start of the hold, where the reference acceleration
    w_d_ddot jumps (0.17 m/s^2 triangle, 0.69 m/s^2 convex): differenced over one sample that jump reads as
    C = jump / dt (55-221 m/s^3 at 1 kHz, against 0.35-1.4 m/s^3 on the smooth pieces), so the old design
    scaled as 1/dt. A jump is not a rate: it resets the STA's integral state by a bounded amount, after
    which the STA reconverges in finite time. "smooth" designs from the bound on the smooth pieces, which does
    not depend on dt; "per_sample" keeps the old rule.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.baseline_settings.lqr_r
  source: assumption
  reason: See lqr_q.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: robustness.saturation.projection_factor
  source: assumption
  reason: >-
    Box of the projection variant, 2 x max sup|lambda_o|: it contains Lambda* (|Lambda*_il| <= sup|lambda_o,i|),
    so the projection never increases |Lambda - Lambda*| and V keeps its decrease; the factor 2 leaves room for
    the part of the realised lambda_o the a priori evaluation does not see.
  range:
    kind: none
    reason: A setting of the robustness study, not of the experiment the claims are judged on.
- key: realism.actuator_lag_s
  source: assumption
  reason: >-
    Off (0) as in the paper's simulation. A motor driver's current loop lags the torque command by a few
    milliseconds; a lag is one of the usual reasons a high-gain sign() law chatters on hardware.
  range:
    kind: value
    low: 0.0
    high: 0.02
    reason: 0 (ideal) to 20 ms, the electrical/driver time constants of small geared DC motors.
- key: realism.noise_w_std
  source: assumption
  reason: Off (0) as in the paper; the controller of Eq (44) reads w exactly.
  range:
    kind: span
    ref: [0.001, 0.001, 0.001]
    low: 0.0
    high: 1.0
    reason: 0 to 1 mm, 1 mm, 1 mrad std, odometry / motion-capture noise of indoor robots.
- key: realism.noise_w_dot_std
  source: assumption
  reason: Off (0) as in the paper; w_dot is read exactly.
  range:
    kind: span
    ref: [0.01, 0.01, 0.01]
    low: 0.0
    high: 1.0
    reason: 0 to 1 cm/s (rad/s) std, encoder speeds differenced at 1 kHz.
- key: realism.seed
  source: assumption
  reason: Noise seed of a single run; the multiverse seeds point i by (multiverse.seed, i).
  range:
    kind: none
    reason: A seed, not a modelling choice; each design point has its own (the noise level is ranged).
- key: realism.delay_steps
  source: assumption
  reason: Off (0) as in the paper; 1 = the controller acts on the previous sample (sensor / bus latency).
  range:
    kind: choice
    values: [0, 1]
    reason: No delay or one control period, the smallest latency a sampled implementation has.
- key: multiverse
  source: assumption
  reason: >-
    Study settings of the multiverse: Morris with r = 20 trajectories (enough for a stable ranking) in the default run,
    Sobol with N = 512 (Saltelli) at scale; shards from the estimated work, about a minute of one core per job (an integer fixes them); flip points from a 17-point grid refined by 2 bisections
    (range / 64 resolution, as the 5-point grid with 4 bisections before it, but a band of opposite verdict
    wider than range / 16 is no longer stepped over: the 5-point grid missed a 0.06-wide band of eta). Results do not depend on the shards (tested). Gain rules over the design: the fair
    rule in the default run (every rule at the printed setting), all five in config/variants/multiverse_rules.yaml.
    Seed spread at noisy points: not measured in the default run (noise_seeds 1, one common seed), 4 seeds in that
    variant, whose flip search steps eta and the gain margin only (flip_choices; empty = every choice).
  range:
    kind: none
    reason: Settings of the study itself, not of the experiment it varies.
