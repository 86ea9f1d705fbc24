# Single source of truth for every parameter of the replication.
#
# Read by the Snakemake pipeline (validated against config/schema.yaml) and by
# `afhsm.simulate(...)` when no config is given.  Every value carries its source:
#   [paper Eq N / Table N]  taken from the paper (../shared/paper/afhsm-paper.md)
#   [assumption]            the paper is silent; the reason is written next to it
# Units are SI unless stated; angles given in degrees are marked `_deg`.

# Parametric uncertainty of d, m2, I2 [paper Sec 4.1: "60% of d, m2, I2"].
# The plant uses p_true = p_nominal * (1 + uncertainty * uncertainty_direction[p]);
# the controllers only know the nominal Table 2 values.
uncertainty: 0.6
# [assumption] direction of the perturbation: +1 = larger (the paper motivates the
# uncertainty by "the AMR carries different loads", i.e. heavier and bigger).
uncertainty_direction: {d: 1.0, m2: 1.0, I2: 1.0}

robot:                  # [paper Table 2] nominal parameters
  r: 0.05               # wheel radius, m                       [Table 2]
  l: 0.02               # distance W to W1, m                   [Table 2]
  d: 0.25               # distance W to each wheel, m           [Table 2]
  m1: 0.35              # wheel mass, kg                        [Table 2]
  m2: 3.1               # platform mass, kg                     [Table 2]
  I1: 6.25e-4           # wheel inertia, kg m^2                 [Table 2]
  I2: 0.032             # platform inertia, kg m^2              [Table 2]
  # [assumption] psi is never given.  psi = 45 deg zeroes the third column of T(w)
  # (Eq 5) and the heading becomes uncontrollable; psi = 0 makes the rotational
  # lever arm sqrt(2) d sin(pi/4 - psi) equal to d, the "distance from W to each
  # wheel" of Table 2, and the wheel term of I33 (Eq 3) four point masses at d.
  psi_deg: 0.0

friction:               # Coulomb wheel friction, Eqs (6)-(8)
  # [assumption] f_i in N at the wheel rim (the unit of tau = tau_wheel / r, Eq 9):
  # rolling resistance ~0.018 x the static load per wheel (4.5 kg robot / 4 wheels).
  f: [0.2, 0.2, 0.2, 0.2]
  # [assumption] sgn(zeta_dot) of Eq (6) is regularised as
  # zeta_dot / sqrt(zeta_dot^2 + eps^2) with eps in rad/s (5 mm/s rim speed): the
  # plant stays Lipschitz, so RK4 converges at 4th order and the friction
  # Jacobian (~3/eps 1/s) is stable at 1 kHz.  0 = exact sign.
  smoothing_speed: 0.1
  # [paper Eq 7 erratum] Eq (7) as printed multiplies the positions w; wheel speeds
  # need the velocities w_dot.  "velocity" (derived) or "eq7_printed"; the form
  # applies to the plant and to the controller's friction term in p (Eq 18) alike.
  wheel_speed: velocity

disturbance:            # delta(t) of Eqs (1), (10); the paper gives no numbers
  # [assumption] delta_i(t) = bias_i + amplitude_i * sin(omega_i t + phase_i):
  # a constant push (a 1 N load is ~1 deg of floor slope for this robot) plus a
  # slow oscillation; units N, N, N m.
  bias: [1.0, 1.0, 0.1]
  amplitude: [0.5, 0.5, 0.05]
  omega: [0.5, 0.7, 0.9]          # rad/s
  phase_deg: [0.0, 0.0, 0.0]

trajectory:
  # [assumption] the paper gives no timing.  Waypoints are reached at times
  # proportional to the chord length at this mean speed (typical indoor AMR speed).
  speed: 1.0                      # m/s
  # [assumption] theta_d is never given.  "tangent": a clamped cubic spline through
  # the path-tangent heading at every waypoint (C2, zero rate at the ends), so the
  # heading figures (6, 9, 16, 19) follow the turns the paper discusses;
  # "constant": theta_d = heading_deg throughout.
  heading: tangent
  heading_deg: 0.0
  # [assumption] rest at the last waypoint after the motion, s.  The paper's runs end
  # at the last waypoint; 10 s (10 time constants of the nominal error dynamics,
  # decay rate 1/s) lets the robot settle before it is judged, so post-transient
  # maxima include the settled error and an error still growing at the end shows.
  hold_s: 10.0

scenarios:
  triangle:                       # scenario 1, Figs 3-12
    waypoints: [[0, 0], [10, 10], [20, 20], [30, 30], [40, 40], [50, 50],
                [60, 40], [70, 30], [80, 20], [90, 10], [100, 0]]   # [Table 3]
    initial_pose: [0, 0, 0]                                         # [Table 4] x m, y m, theta deg
    first_figure: 3
  convex:                         # scenario 2, Figs 13-22
    waypoints: [[0, 0], [5, 0], [10, 0], [15, 0], [20, 0], [20, 5], [20, 10],
                [20, 15], [20, 20], [25, 20], [30, 20], [35, 20], [40, 20],
                [40, 15], [40, 10], [40, 5], [40, 0], [45, 0], [50, 0],
                [55, 0], [60, 0]]                                   # [Table 5]
    initial_pose: [0, 0, 0]                                         # [Table 6]
    first_figure: 13

controllers: [sm, afhsm]          # [paper Sec 4]: classical SM against AFHSM

control:
  # [assumption] fixed control rate with zero-order hold, as a MATLAB fixed-step
  # model; the plant is integrated by RK4 with `substeps` steps per control period.
  rate_hz: 1000
  substeps: 1
  # [paper Eq 29] sigma > 0 "constrains the range" of tau_w; no value given.
  # [assumption] 0.1: a 10% margin, absorbed into lambda_o (Eq 31 corrected).
  sigma: 0.1
  # [assumption] physical saturation (Eq 27) acts on each wheel-motor torque, the
  # quantity a motor driver limits; 1 N m is the stall torque class of geared DC
  # motors on ~5 kg Mecanum platforms (the nominal run needs ~0.2 N m).
  tau_wheel_max: 1.0              # N m
  # Switching gains gamma, per axis, follow each controller's own stability
  # condition (afhsm.engine.design.design_switching_gains):
  #   SM:    (B gamma)_i > sup |lambda_o,i|      (V = S1'S1 + S2'S2)
  #   AFHSM: (B gamma)_i > sup |e_d,i|  [paper Eq 55]
  # with B the input gain the uncertain plant applies to tau_w.  Bounds and B are
  # computed a priori along the desired trajectory over the 8 corners of the
  # uncertainty box; gamma is that worst case times this margin [assumption: 20 %].
  gain_margin: 1.2
  # [paper Eq 53] the printed update law has a factor 2 (rate eta = 2 1/s^2), for
  # which V of Eq (46) with its 1/2 trace term is exactly the Lyapunov function.
  adaptation_rate: 2.0
  # [paper Eq 64] centres c_j of the Gaussian memberships (Eqs 57-63), unit width.
  fuzzy_centres: [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]
  # Variants of the printed equations (see docs/errata in the report):
  #   surface:    "eq48" S2 = S1_dot + S1 (derived, consistent with Eqs 48-50)
  #               "eq26" S2 = S1_dot - S1 (as printed in Eq 26)
  #   adaptation: "derived" Lambda_dot = +eta psi_d' S2 (V of Eq 46 decreases)
  #               "eq53"    Lambda_dot = -eta psi_d' S2 (as printed, with Eq 45's sign)
  surface: eq48
  adaptation: derived
  # [assumption, not in the paper] input scaling of the memberships (afhsm.physics.fuzzy).
  # With the printed unit-width Gaussians centred at k c_j (Eqs 57-64) the
  # millimetre errors of these runs leave every rule's activation nearly constant
  # (the basis is a softmax of the scalar c.e), so the estimator acts as a plain
  # integral of S2.  "error_scale" feeds e_j / s_j to the memberships instead, so
  # the errors span the +-3 c_j range of the rule centres and the rules
  # discriminate; "none" = the paper's rule base (default).
  membership_scaling: none
  # [assumption] s_j for [S1_x, S1_y, S1_theta, S2_x, S2_y, S2_theta] in m, m, rad,
  # m/s, m/s, rad/s, used only with error_scale: s_j = E_j / (3 c_j), E_j the largest
  # post-transient |e_j| of the two default AFHSM runs with the paper's memberships
  # (E = 10 mm, 26 mm, 6 mrad, 21 mm/s, 33 mm/s, 2 mrad/s; results/tables/
  # estimator_runs.csv recomputes it), rounded to one significant figure.
  membership_input_scale: [0.03, 0.09, 0.02, 0.03, 0.06, 0.003]

realism:               # what the paper's simulation lacks; all OFF by default
  # [assumption] first-order lag T on each wheel torque, T tau_dot = tau_cmd - tau
  # (motor current loop / driver); 0 = ideal actuator (the paper).  Range 0-20 ms.
  actuator_lag_s: 0.0
  # [assumption] white Gaussian measurement noise added to the w and w_dot the
  # controller reads, std per axis (m, m, rad) and (m/s, m/s, rad/s); 0 = exact
  # state (the paper).  Seeded by `seed` (the multiverse seeds each point by its index).
  noise_w_std: [0.0, 0.0, 0.0]
  noise_w_dot_std: [0.0, 0.0, 0.0]
  seed: 0
  # [assumption] the controller reads the state of the previous control instant
  # (one-sample measurement delay) when 1; 0 = no delay (the paper).
  delay_steps: 0

metrics:
  # The "after transient" maxima maxss_* are taken over a settled window per run and
  # axis (afhsm.physics.metrics): it starts at the first t >= transient_s at which the rest of
  # the run, from t + settle_s on, reaches at least the largest |e| of [t, t + settle_s),
  # i.e. the error no longer falls from its transient.
  # [assumption] earliest start: 5 time constants of the nominal error dynamics
  # e1'' + 2 e1' + 2 e1 = 0 (decay rate 1/s).
  transient_s: 5.0
  # [assumption] one time constant of the nominal error dynamics (decay rate 1/s): an
  # error still falling from its transient falls over this span by a factor e.
  settle_s: 1.0
  # [assumption] candidate window starts every 0.1 s (a tenth of settle_s); the maxima
  # themselves are exact at the control rate.
  grid_s: 0.1

estimator:              # estimator diagnostics and Eq (55) along the runs (afhsm.study.estimator)
  # [assumption] stretches where |lambda_o,i - lambda_hat_i| >= gamma_i closer than
  # this (s) are listed as one failure interval of Eq (55): the 1 kHz switching
  # makes the gap cross gamma many times within one episode; 0.5 s is half the
  # time constant of the nominal error dynamics (decay rate 1/s, metrics.transient_s).
  eq55_merge_gap_s: 0.5

simulation:
  # A run stops with an error when the position error exceeds this bound (m) or the
  # heading error exceeds heading_error_bound_deg.  [assumption: far beyond any
  # tracking error a working controller shows on these 100 m paths]
  position_error_bound: 10.0
  heading_error_bound_deg: 360.0
  # record every k-th control step in the time series written for the figures
  record_every: 10

saturation_check:
  # [assumption] wheel-torque limit of the saturation runs, N m.  The default limit
  # (control.tau_wheel_max = 1 N m) is never reached, so the saturation claims are
  # judged on runs of both controllers with this limit: 80 % of the smallest peak wheel
  # torque any run needs at the default limit (AFHSM triangle, 0.10 N m), rounded down
  # to 0.01 N m, so that every run clips.
  tau_wheel_max: 0.08

verdicts:
  # [assumption] refinements that measure the numerical resolution of every judged
  # metric (results/tables/resolution.csv): the plant RK4 substeps doubled and
  # quadrupled at the same control instants and gains, so only the integration error
  # of the plant changes.  The control period is not among them: it defines the
  # sampled-data controller (a sign() law's band scales with dt) and is a ranged
  # choice (config/assumptions.yaml; results/tables/control_rate.csv).  A comparison
  # inside paper_check/claims.yaml tie_rule.safety_factor x that resolution is
  # INCONCLUSIVE.
  resolution_refinements: [substeps_double, substeps_quadruple]
  # [assumption] where measurement noise is on, the ratio is also judged over this many
  # noise seeds (realism.seed + k, shared by both controllers); its relative standard
  # deviation joins the resolution.  8 seeds: the spread's own relative error is
  # ~1/sqrt(2 (8 - 1)) = 27 %, inside the safety factor 2.
  noise_seeds: 8
  # [assumption] control rates of the convergence study (results/tables/control_rate.csv,
  # figures/control_rate.png): 250 Hz to 8 kHz in octaves around the assumed 1 kHz, wide
  # enough to fit each controller's dt slope; the rate is a physical setting, never a
  # tolerance.
  control_rates_hz: [250, 500, 1000, 2000, 4000, 8000]

fronts:                 # error-versus-effort fronts over each controller's own tuning; all [assumption]
  # gamma = scale x SM's fair gamma of the scenario: ONE grid for every controller (SM,
  # AFHSM at each eta, sm_tanh, sta), so that AFHSM at eta = 0 and SM meet at equal gamma
  # and no controller is sampled more densely than another.  Scales log-spaced
  # over two decades around the designed gains, from far below AFHSM's fair gamma (~0.5 of
  # SM's) to three times SM's; 48 values (the declared minimum), plus the exact design points
  # (scale 1 = SM's fair gamma; AFHSM's fair gamma axis by axis).  Every verdict is judged
  # again on every other scale (half density): a verdict that moves is resolution-limited.
  gamma_scale_min: 0.03
  gamma_scale_max: 3.0
  gamma_scales: 48
  # a pair of fronts is judged only where the common effort range covers at least this
  # share of each controller's effort range (decades its sweep reaches); below it the pair
  # is "not comparable" (config/assumptions.yaml: fronts.min_overlap)
  min_overlap: 0.5
  # AFHSM's adaptation rate eta over its declared range (config/assumptions.yaml:
  # control.adaptation_rate, 0.5-128), in octaves; 2 is the paper's Eq (53) (the paper's
  # rate is added if absent, so AFHSM's paper-default point lies on its sweep)
  adaptation_rates: [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0]
  # the baselines swept the same way where they have a gain: sm_tanh (gamma, layer
  # factor x gamma x dt), sta (k2 x scale, k1 x sqrt(scale): the super-twisting design for
  # a bound scale x C), sm_int (gamma; its integral gain k_I as designed); ct_lqr has no
  # robust gain and is one point
  baselines: [sm_tanh, sta, sm_int, ct_lqr]
  # 0: every setting runs on the headline plant.  N > 0: every setting runs on N plants drawn in
  # the uncertainty box (d, m2, I2 x U[1 - u, 1 + u], u = `uncertainty`; draw k uses
  # rng([plant_seed, k])), controllers designed once for the nominal model, and each metric is its
  # worst case (largest value) over the draws; with box_corners below, the draws are bands only.
  plant_draws: 0
  plant_seed: 20261217
  # false: the plants above.  true (config/variants/fronts_robust.yaml): every setting is judged by
  # its worst case (largest value) over the 8 corners of the box (d, m2, I2 at nominal x (1 +- u),
  # afhsm.engine.design.box_corners), controllers designed once for the nominal model as today; the
  # plant_draws drawn plants then only give each metric's envelope (the figure's bands), never a
  # judged value.  Off in the default run because of its cost: 8 corners and 20 draws are 28 runs
  # per setting where the default runs 1 (docs/performance.md: more than the 1.5x of the default run a study may add to it).
  box_corners: false

robustness:             # "Robustness of the claims"; all [assumption]
  # Monte Carlo: controllers designed for `uncertainty` (the paper's 60 %) and kept
  # fixed; plants drawn at each level u: d, m2, I2 x U[1 - u, 1 + u] independently,
  # disturbance phases U[0, 2 pi).  Draw k of level i uses rng([seed, i, k]).
  seed: 20261213
  levels: [0.0, 0.2, 0.4, 0.6, 0.8]
  draws_per_level: 40             # default run; raise for tighter intervals
  shard_size: 20                  # draws per Snakemake job (results do not depend on it)
  # stronger baselines in the same harness (afhsm.physics.controllers): boundary-layer SM,
  # super-twisting SM, computed torque with python-control LQR gains
  baselines: [sm_tanh, sta, ct_lqr]
  baseline_settings:
    # sm_tanh: layer phi_i = factor * gamma_i * dt, 10 discrete sliding bands wide
    # (b gamma dt / phi <= 0.18: the linear law inside the layer converges without chattering)
    boundary_layer_factor: 10.0
    # ct_lqr: LQR weights on the per-axis error double integrator; Q = diag(4, 0),
    # R = 1 give K = [2, 2], exactly the linear part of Eq (44) (no robust term)
    lqr_q: [4.0, 0.0]
    lqr_r: 1.0
    # sta: the bound C of |d lambda_o0 / dt| the super-twisting gains are designed from.
    # smooth: the Lipschitz bound on the smooth pieces of lambda_o0, the jump at the start
    # of the hold (w_d_ddot is discontinuous there) left out, so C does not depend on dt;
    # per_sample: every sample pair differenced, the jump included (C = jump / dt)
    sta_rate_bound: smooth
  saturation:                     # wheel-torque limits of the stress test, N m
    tau_limits: [1.0, 0.15, 0.07, 0.05, 0.04, 0.03]
    # projection box of the anti-windup variant: factor * max_i sup|lambda_o,i|; it
    # contains Lambda* (|Lambda*_il| <= sup|lambda_o,i|), so V keeps its decrease
    projection_factor: 2.0
  gain_map:                       # multiples of each controller's designed gain, and eta
    gamma_scales: [0.25, 0.5, 1.0, 2.0, 4.0]
    adaptation_rates: [0.5, 2.0, 8.0, 32.0, 128.0]

multiverse:             # "What decides each verdict"; study settings, all [assumption]
  # Morris elementary-effects screening in the default run; "sobol" (Saltelli
  # sampling, config/variants/sobol.yaml) gives S1/ST with confidence intervals.
  # Ranges of the choices: config/assumptions.yaml (`range:` of each entry).
  method: morris
  seed: 20261216                  # design point i uses seed [seed, i] for its noise
  morris_trajectories: 20         # r >= 20 (enough trajectories to rank); points = r (k + 1)
  morris_levels: 4
  sobol_n: 512                    # Saltelli base samples N; points = N (k + 2) (first + total order)
  # Snakemake jobs of the design runs and of the flip search (results do not depend on them):
  # auto = from the estimated work, about a minute of one core per job (workload.shard_plan);
  # each design job runs a contiguous block of equal plant steps (shards/plan.json)
  shards: auto
  flip_grid: 17                   # one-at-a-time grid per choice (range / 16), then bisection
  flip_bisections: 2              # range / 64
  # [assumption] the one-change band's edges on the flip grid, then 5 bisections:
  # range / 512, a factor 1.011 on adaptation_rate's log range, finer than the 3 % between eta = 124 and 128
  band_bisections: 5
  # [assumption] the gain rules (paper_check.rules) each design point is judged under, fair
  # first (the headline); never pooled.  The default run judges every rule at the printed
  # setting only (results/tables/verdicts_by_rule.csv), the variant
  # config/variants/multiverse_rules.yaml over the whole design.
  gain_rules: [fair]
  # [assumption] seeds per design point with measurement noise on: their spread of each
  # AFHSM/SM ratio joins that point's tie limit.  1 = the point's common seed only (the
  # spread is not measured; the variant measures it with 4).
  noise_seeds: 1
  # [assumption] the choices the flip search steps one at a time; empty = every choice
  flip_choices: []
