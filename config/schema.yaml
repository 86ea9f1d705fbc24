$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the AFHSM replication (config/config.yaml).  Validated by the
  Snakefile before any job runs and by afhsm.load_config(); semantic checks that
  JSON Schema cannot express (finite numbers, distinct consecutive waypoints,
  non-degenerate psi) are done in afhsm.config.validate_config.
  Upper bounds: a duration or rate has its reason in its own description; a count (trajectories,
  levels, draws, shards, grid points, list lengths) without one is a sanity limit 10-1000 times the
  largest study this project ships (config/variants), refusing a typo such as 1e9 before any job.
  What a run costs as a whole is bounded in afhsm.config (MAX_RUN_STEPS, MAX_RECORD_SAMPLES).
type: object
additionalProperties: false
$defs:
  number3: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
  positive: {type: number, exclusiveMinimum: 0}
  point:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  scenario:
    type: object
    additionalProperties: false
    required: [waypoints, initial_pose]
    properties:
      waypoints:
        type: array
        items: {$ref: "#/$defs/point"}
        minItems: 2
        maxItems: 1000
        description: list of [x, y] in m, at least two (at most 1000; the paper's paths have 4 and 5)
      initial_pose:
        $ref: "#/$defs/number3"
        description: "[x m, y m, theta deg]"
      first_figure:
        type: integer
        minimum: 1
        maximum: 99
        description: paper figure number of this scenario's XY plot (Figs 3 and 13)
      duration:
        type: number
        exclusiveMinimum: 0
        maximum: 3600
        description: >
          optional trajectory duration in s (default length / trajectory.speed); at most an hour,
          90 times the paper's runs (also bounded by the work of one run, afhsm.config.MAX_RUN_STEPS)
properties:
  uncertainty:
    type: number
    minimum: 0
    maximum: 0.95
    default: 0.6
  uncertainty_direction:
    type: object
    additionalProperties: false
    properties:
      d: {type: number, minimum: -1, maximum: 1, default: 1.0}
      m2: {type: number, minimum: -1, maximum: 1, default: 1.0}
      I2: {type: number, minimum: -1, maximum: 1, default: 1.0}
    default: {}
  robot:
    type: object
    additionalProperties: false
    required: [r, l, d, m1, m2, I1, I2, psi_deg]
    properties:
      r: {$ref: "#/$defs/positive"}
      l: {type: number, minimum: 0}
      d: {$ref: "#/$defs/positive"}
      m1: {$ref: "#/$defs/positive"}
      m2: {$ref: "#/$defs/positive"}
      I1: {$ref: "#/$defs/positive"}
      I2: {$ref: "#/$defs/positive"}
      psi_deg: {type: number}
  friction:
    type: object
    additionalProperties: false
    properties:
      f:
        type: array
        items: {type: number, minimum: 0}
        minItems: 4
        maxItems: 4
        default: [0.2, 0.2, 0.2, 0.2]
      smoothing_speed: {type: number, minimum: 0, default: 0.1}
      wheel_speed: {enum: [velocity, eq7_printed], default: velocity}
    default: {}
  disturbance:
    type: object
    additionalProperties: false
    properties:
      bias: {$ref: "#/$defs/number3", default: [1.0, 1.0, 0.1]}
      amplitude: {$ref: "#/$defs/number3", default: [0.5, 0.5, 0.05]}
      omega: {$ref: "#/$defs/number3", default: [0.5, 0.7, 0.9]}
      phase_deg: {$ref: "#/$defs/number3", default: [0.0, 0.0, 0.0]}
    default: {}
  trajectory:
    type: object
    additionalProperties: false
    properties:
      speed: {type: number, minimum: 0.001, maximum: 100, default: 1.0,
              description: "m/s; 1 mm/s to 100 m/s (a slower path is a longer run, bounded by MAX_RUN_STEPS)"}
      heading: {enum: [tangent, constant], default: tangent}
      heading_deg: {type: number, default: 0.0}
      hold_s: {type: number, minimum: 0, maximum: 600, default: 10.0,
               description: "s at rest after the motion; at most 10 min (the robot settles within 10 s)"}
    default: {}
  scenarios:
    type: object
    minProperties: 1
    maxProperties: 32
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9-]*$", maxLength: 40}
    description: >
      at most 32 scenarios; names become file names and shell words (matched in full by
      afhsm.config.validate_config, since a JSON Schema pattern's $ also matches before a newline)
    additionalProperties: {$ref: "#/$defs/scenario"}
  controllers:
    description: the paper compares exactly these two (baselines are under robustness.baselines)
    type: array
    items: {enum: [sm, afhsm]}
    minItems: 2
    maxItems: 2
    uniqueItems: true
    default: [sm, afhsm]
  control:
    type: object
    additionalProperties: false
    properties:
      rate_hz: {type: number, minimum: 50, maximum: 20000, default: 1000,
                description: "Hz; the paper's 1 kHz (assumption), 50 Hz-20 kHz as the control-rate study (verdicts.control_rates_hz)"}
      substeps: {type: integer, minimum: 1, maximum: 64, default: 1,
                 description: "plant RK4 steps per control step; the resolution study quadruples it, past 256 round-off dominates"}
      sigma: {type: number, minimum: 0, default: 0.1}
      tau_wheel_max: {$ref: "#/$defs/positive", default: 1.0}
      gain_margin: {type: number, minimum: 1, default: 1.2}
      adaptation_rate: {$ref: "#/$defs/positive", default: 2.0}
      fuzzy_centres:
        type: array
        items: {type: number}
        minItems: 6
        maxItems: 6
        default: [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]
      surface: {enum: [eq48, eq26], default: eq48}
      adaptation: {enum: [derived, eq53], default: derived}
      membership_scaling: {enum: [none, error_scale], default: none}
      membership_input_scale:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 6
        maxItems: 6
        default: [0.03, 0.09, 0.02, 0.03, 0.06, 0.003]
    default: {}
  realism:
    type: object
    additionalProperties: false
    properties:
      actuator_lag_s: {type: number, minimum: 0, maximum: 1.0, default: 0.0,
                       description: "s; a lag of a second is 25 times the slowest motor of this class"}
      noise_w_std: {type: array, items: {type: number, minimum: 0}, minItems: 3, maxItems: 3, default: [0.0, 0.0, 0.0]}
      noise_w_dot_std: {type: array, items: {type: number, minimum: 0}, minItems: 3, maxItems: 3, default: [0.0, 0.0, 0.0]}
      seed: {type: integer, minimum: 0, default: 0}
      delay_steps: {enum: [0, 1], default: 0}
    default: {}
  multiverse:
    type: object
    additionalProperties: false
    properties:
      method: {enum: [morris, sobol], default: morris}
      seed: {type: integer, minimum: 0, default: 20261216}
      morris_trajectories: {type: integer, minimum: 2, maximum: 1000, default: 20}
      morris_levels: {type: integer, minimum: 2, maximum: 64, default: 4}
      sobol_n: {type: integer, minimum: 2, maximum: 16384, default: 512,
                description: "Saltelli base sample; 16384 is 32 times README's N = 512 (the pipeline's work limit applies too)"}
      shards:
        description: >-
          Snakemake jobs of the design runs and of the flip search: an integer (that many of each),
          or auto (afhsm.study.workload.shard_plan: about a minute of one core per job, from the design size)
        oneOf:
          - {type: integer, minimum: 1, maximum: 4096}
          - {const: auto}
        default: auto
      flip_grid: {type: integer, minimum: 2, maximum: 257, default: 17}
      flip_bisections: {type: integer, minimum: 0, maximum: 30, default: 2,
                        description: "30 halvings of the unit range reach 1e-9, below any setting's meaning"}
      band_bisections: {type: integer, minimum: 0, maximum: 30, default: 5,
                        description: "bisections per edge of the one-change band (afhsm multiverse one-change)"}
      gain_rules:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [fair, equal_sm, equal_afhsm, measured, sm_min, afhsm_min]}
        default: [fair]
      noise_seeds: {type: integer, minimum: 1, maximum: 64, default: 1}
      flip_choices: {type: array, items: {type: string, maxLength: 100}, maxItems: 200, uniqueItems: true, default: []}
    default: {}
  metrics:
    type: object
    additionalProperties: false
    properties:
      transient_s: {type: number, minimum: 0, maximum: 3600, default: 5.0,
                    description: "s; the settled window's earliest start, shorter than every run (checked in afhsm.config.validate_config)"}
      settle_s: {type: number, exclusiveMinimum: 0, maximum: 600, default: 1.0,
                 description: "s; the settled window starts where the rest of the run, from settle_s on, comes back to the error's level (afhsm.physics.metrics)"}
      grid_s: {type: number, minimum: 0.05, maximum: 10, default: 0.1,
               description: "s; the grid of candidate window starts, not longer than settle_s (afhsm.physics.metrics)"}
    default: {}
  estimator:
    type: object
    additionalProperties: false
    properties:
      eq55_merge_gap_s: {type: number, minimum: 0, maximum: 60, default: 0.5}
    default: {}
  simulation:
    type: object
    additionalProperties: false
    properties:
      position_error_bound: {$ref: "#/$defs/positive", default: 10.0}
      heading_error_bound_deg: {$ref: "#/$defs/positive", default: 360.0}
      record_every: {type: integer, minimum: 1, maximum: 1000000, default: 10}
    default: {}
  saturation_check:
    type: object
    additionalProperties: false
    properties:
      tau_wheel_max: {$ref: "#/$defs/positive", default: 0.08}
    default: {}
  verdicts:
    type: object
    additionalProperties: false
    properties:
      resolution_refinements: {type: array, items: {enum: [substeps_double, substeps_quadruple]}, minItems: 1,
                               uniqueItems: true, default: [substeps_double, substeps_quadruple]}
      noise_seeds: {type: integer, minimum: 2, maximum: 64, default: 8}
      control_rates_hz:
        type: array
        items: {type: number, minimum: 50, maximum: 20000}
        minItems: 3
        maxItems: 16
        uniqueItems: true
        default: [250, 500, 1000, 2000, 4000, 8000]
    default: {}
  fronts:
    type: object
    additionalProperties: false
    properties:
      gamma_scale_min: {$ref: "#/$defs/positive", default: 0.03}
      gamma_scale_max: {$ref: "#/$defs/positive", default: 3.0}
      gamma_scales: {type: integer, minimum: 2, maximum: 256, default: 48}
      min_overlap: {type: number, minimum: 0, maximum: 1, default: 0.5}
      adaptation_rates:
        type: array
        items: {type: number, minimum: 0, maximum: 10000}
        minItems: 1
        maxItems: 64
        uniqueItems: true
        default: [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0]
      baselines: {type: array, items: {enum: [sm_tanh, sta, sm_int, ct_lqr]}, uniqueItems: true,
                  default: [sm_tanh, sta, sm_int, ct_lqr]}
      plant_draws: {type: integer, minimum: 0, maximum: 200, default: 0}
      plant_seed: {type: integer, minimum: 0, default: 20261217}
      box_corners: {type: boolean, default: false}
    default: {}
  robustness:
    type: object
    additionalProperties: false
    properties:
      seed: {type: integer, minimum: 0, default: 20261213}
      levels:
        type: array
        items: {type: number, minimum: 0, maximum: 0.95}
        minItems: 1
        maxItems: 20
        default: [0.0, 0.2, 0.4, 0.6, 0.8]
      draws_per_level: {type: integer, minimum: 1, maximum: 100000, default: 40}
      shard_size: {type: integer, minimum: 1, maximum: 100000, default: 20}
      baselines:
        type: array
        items: {enum: [sm_tanh, sta, ct_lqr]}
        uniqueItems: true
        default: [sm_tanh, sta, ct_lqr]
      baseline_settings:
        type: object
        additionalProperties: false
        properties:
          boundary_layer_factor: {type: number, exclusiveMinimum: 0, default: 10.0}
          lqr_q:
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: [4.0, 0.0]
          lqr_r: {type: number, exclusiveMinimum: 0, default: 1.0}
          sta_rate_bound: {enum: [smooth, per_sample], default: smooth}
        default: {}
      saturation:
        type: object
        additionalProperties: false
        properties:
          tau_limits:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
            maxItems: 32
            default: [1.0, 0.15, 0.07, 0.05, 0.04, 0.03]
          projection_factor: {type: number, minimum: 1, default: 2.0}
        default: {}
      gain_map:
        type: object
        additionalProperties: false
        properties:
          gamma_scales:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
            maxItems: 32
            default: [0.25, 0.5, 1.0, 2.0, 4.0]
          adaptation_rates:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
            maxItems: 32
            default: [0.5, 2.0, 8.0, 32.0, 128.0]
        default: {}
    default: {}
required: [uncertainty, robot, scenarios]
