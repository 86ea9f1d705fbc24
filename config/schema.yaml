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
    default: "@config.yaml"
  uncertainty_direction:
    type: object
    additionalProperties: false
    properties:
      d: {type: number, minimum: -1, maximum: 1, default: "@config.yaml"}
      m2: {type: number, minimum: -1, maximum: 1, default: "@config.yaml"}
      I2: {type: number, minimum: -1, maximum: 1, default: "@config.yaml"}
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
        default: "@config.yaml"
      smoothing_speed: {type: number, minimum: 0, default: "@config.yaml"}
      wheel_speed: {enum: [velocity, eq7_printed], default: "@config.yaml"}
    default: {}
  disturbance:
    type: object
    additionalProperties: false
    properties:
      bias: {$ref: "#/$defs/number3", default: "@config.yaml"}
      amplitude: {$ref: "#/$defs/number3", default: "@config.yaml"}
      omega: {$ref: "#/$defs/number3", default: "@config.yaml"}
      phase_deg: {$ref: "#/$defs/number3", default: "@config.yaml"}
    default: {}
  trajectory:
    type: object
    additionalProperties: false
    properties:
      speed: {type: number, minimum: 0.001, maximum: 100, default: "@config.yaml",
              description: "m/s; 1 mm/s to 100 m/s (a slower path is a longer run, bounded by MAX_RUN_STEPS)"}
      heading: {enum: [tangent, constant], default: "@config.yaml"}
      heading_deg: {type: number, default: "@config.yaml"}
      hold_s: {type: number, minimum: 0, maximum: 600, default: "@config.yaml",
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
    default: "@config.yaml"
  control:
    type: object
    additionalProperties: false
    properties:
      rate_hz: {type: number, minimum: 50, maximum: 20000, default: "@config.yaml",
                description: "Hz; the paper's 1 kHz (assumption), 50 Hz-20 kHz as the control-rate study (verdicts.control_rates_hz)"}
      substeps: {type: integer, minimum: 1, maximum: 64, default: "@config.yaml",
                 description: "plant RK4 steps per control step; the resolution study quadruples it, past 256 round-off dominates"}
      sigma: {type: number, minimum: 0, default: "@config.yaml"}
      tau_wheel_max: {$ref: "#/$defs/positive", default: "@config.yaml"}
      gain_margin: {type: number, minimum: 1, default: "@config.yaml"}
      adaptation_rate: {$ref: "#/$defs/positive", default: "@config.yaml"}
      fuzzy_centres:
        type: array
        items: {type: number}
        minItems: 6
        maxItems: 6
        default: "@config.yaml"
      surface: {enum: [eq48, eq26], default: "@config.yaml"}
      adaptation: {enum: [derived, eq53], default: "@config.yaml"}
      membership_scaling: {enum: [none, error_scale], default: "@config.yaml"}
      membership_input_scale:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 6
        maxItems: 6
        default: "@config.yaml"
    default: {}
  realism:
    type: object
    additionalProperties: false
    properties:
      actuator_lag_s: {type: number, minimum: 0, maximum: 1.0, default: "@config.yaml",
                       description: "s; a lag of a second is 25 times the slowest motor of this class"}
      noise_w_std: {type: array, items: {type: number, minimum: 0}, minItems: 3, maxItems: 3, default: "@config.yaml"}
      noise_w_dot_std: {type: array, items: {type: number, minimum: 0}, minItems: 3, maxItems: 3, default: "@config.yaml"}
      seed: {type: integer, minimum: 0, default: "@config.yaml"}
      delay_steps: {enum: [0, 1], default: "@config.yaml"}
    default: {}
  multiverse:
    type: object
    additionalProperties: false
    properties:
      method: {enum: [morris, sobol], default: "@config.yaml"}
      seed: {type: integer, minimum: 0, default: "@config.yaml"}
      morris_trajectories: {type: integer, minimum: 2, maximum: 1000, default: "@config.yaml"}
      morris_levels: {type: integer, minimum: 2, maximum: 64, default: "@config.yaml"}
      sobol_n: {type: integer, minimum: 2, maximum: 16384, default: "@config.yaml",
                description: "Saltelli base sample; 16384 is 32 times README's N = 512 (the pipeline's work limit applies too)"}
      shards:
        description: >-
          Snakemake jobs of the design runs and of the flip search: an integer (that many of each),
          or auto (afhsm.study.workload.shard_plan: about a minute of one core per job, from the design size)
        oneOf:
          - {type: integer, minimum: 1, maximum: 4096}
          - {const: auto}
        default: "@config.yaml"
      flip_grid: {type: integer, minimum: 2, maximum: 257, default: "@config.yaml"}
      flip_bisections: {type: integer, minimum: 0, maximum: 30, default: "@config.yaml",
                        description: "30 halvings of the unit range reach 1e-9, below any setting's meaning"}
      band_bisections: {type: integer, minimum: 0, maximum: 30, default: "@config.yaml",
                        description: "bisections per edge of the one-change band (afhsm multiverse one-change)"}
      gain_rules:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [fair, equal_sm, equal_afhsm, measured, sm_min, afhsm_min]}
        default: "@config.yaml"
      noise_seeds: {type: integer, minimum: 1, maximum: 64, default: "@config.yaml"}
      flip_choices: {type: array, items: {type: string, maxLength: 100}, maxItems: 200, uniqueItems: true, default: "@config.yaml"}
    default: {}
  metrics:
    type: object
    additionalProperties: false
    properties:
      transient_s: {type: number, minimum: 0, maximum: 3600, default: "@config.yaml",
                    description: "s; the settled window's earliest start, shorter than every run (checked in afhsm.config.validate_config)"}
      settle_s: {type: number, exclusiveMinimum: 0, maximum: 600, default: "@config.yaml",
                 description: "s; the settled window starts where the rest of the run, from settle_s on, comes back to the error's level (afhsm.physics.metrics)"}
      grid_s: {type: number, minimum: 0.05, maximum: 10, default: "@config.yaml",
               description: "s; the grid of candidate window starts, not longer than settle_s (afhsm.physics.metrics)"}
    default: {}
  estimator:
    type: object
    additionalProperties: false
    properties:
      eq55_merge_gap_s: {type: number, minimum: 0, maximum: 60, default: "@config.yaml"}
    default: {}
  simulation:
    type: object
    additionalProperties: false
    properties:
      position_error_bound: {$ref: "#/$defs/positive", default: "@config.yaml"}
      heading_error_bound_deg: {$ref: "#/$defs/positive", default: "@config.yaml"}
      record_every: {type: integer, minimum: 1, maximum: 1000000, default: "@config.yaml"}
    default: {}
  saturation_check:
    type: object
    additionalProperties: false
    properties:
      tau_wheel_max: {$ref: "#/$defs/positive", default: "@config.yaml"}
    default: {}
  verdicts:
    type: object
    additionalProperties: false
    properties:
      resolution_refinements: {type: array, items: {enum: [substeps_double, substeps_quadruple]}, minItems: 1,
                               uniqueItems: true, default: "@config.yaml"}
      noise_seeds: {type: integer, minimum: 2, maximum: 64, default: "@config.yaml"}
      control_rates_hz:
        type: array
        items: {type: number, minimum: 50, maximum: 20000}
        minItems: 3
        maxItems: 16
        uniqueItems: true
        default: "@config.yaml"
    default: {}
  fronts:
    type: object
    additionalProperties: false
    properties:
      gamma_scale_min: {$ref: "#/$defs/positive", default: "@config.yaml"}
      gamma_scale_max: {$ref: "#/$defs/positive", default: "@config.yaml"}
      gamma_scales: {type: integer, minimum: 2, maximum: 256, default: "@config.yaml"}
      min_overlap: {type: number, minimum: 0, maximum: 1, default: "@config.yaml"}
      adaptation_rates:
        type: array
        items: {type: number, minimum: 0, maximum: 10000}
        minItems: 1
        maxItems: 64
        uniqueItems: true
        default: "@config.yaml"
      baselines: {type: array, items: {enum: [sm_tanh, sta, sm_int, ct_lqr]}, uniqueItems: true,
                  default: "@config.yaml"}
      plant_draws: {type: integer, minimum: 0, maximum: 200, default: "@config.yaml"}
      plant_seed: {type: integer, minimum: 0, default: "@config.yaml"}
      box_corners: {type: boolean, default: "@config.yaml"}
    default: {}
  robustness:
    type: object
    additionalProperties: false
    properties:
      seed: {type: integer, minimum: 0, default: "@config.yaml"}
      levels:
        type: array
        items: {type: number, minimum: 0, maximum: 0.95}
        minItems: 1
        maxItems: 20
        default: "@config.yaml"
      draws_per_level: {type: integer, minimum: 1, maximum: 100000, default: "@config.yaml"}
      shard_size: {type: integer, minimum: 1, maximum: 100000, default: "@config.yaml"}
      baselines:
        type: array
        items: {enum: [sm_tanh, sta, ct_lqr]}
        uniqueItems: true
        default: "@config.yaml"
      baseline_settings:
        type: object
        additionalProperties: false
        properties:
          boundary_layer_factor: {type: number, exclusiveMinimum: 0, default: "@config.yaml"}
          lqr_q:
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: "@config.yaml"
          lqr_r: {type: number, exclusiveMinimum: 0, default: "@config.yaml"}
          sta_rate_bound: {enum: [smooth, per_sample], default: "@config.yaml"}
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
            default: "@config.yaml"
          projection_factor: {type: number, minimum: 1, default: "@config.yaml"}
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
            default: "@config.yaml"
          adaptation_rates:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
            maxItems: 32
            default: "@config.yaml"
        default: {}
    default: {}
required: [uncertainty, robot, scenarios]
