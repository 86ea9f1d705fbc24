# A FINDING, NOT THE DEFAULT: the most central setting of the multiverse at which every comparative
# claim of the paper holds at once under the fair gain rule: of the design points where all hold, the one
# with the widest margin (every claim's max log(AFHSM/SM) <= -0.359; tightest: torque-peak/convex).
# Found by afhsm multiverse analyse (morris design, point 367 of 520); range-normalised distance from the defaults 2.62.
# Changed from the replication's defaults:
#   uncertainty_direction.d: -1 (default 1)
#   uncertainty_direction.m2: -0.333333 (default 1)
#   uncertainty_direction.I2: -1 (default 1)
#   robot.psi_deg: 30 (default 0)
#   friction.f: 3 x the default 1
#   friction.smoothing_speed: 10 x the default 0.1
#   disturbance.bias: 3 x the default 1
#   disturbance.amplitude: 0 x the default 1
#   disturbance.omega: 0.2 x the default 1
#   trajectory.speed: 0.794 x the default 1
#   trajectory.hold_s: 13.3333 (default 10)
#   control.rate_hz: 0.5 x the default 1000
#   control.sigma: 0.166667 (default 0.1)
#   control.tau_wheel_max: 3 x the default 1
#   control.gain_margin: 1.05 (default 1.2)
#   control.adaptation_rate: 64 x the default 2
#   control.membership_input_scale: 0.63 x the default 1
#   realism.noise_w_std: 0.666667 (default 0)
#   realism.noise_w_dot_std: 0.333333 (default 0)
# Use: snakemake --cores 2 --configfile config/variants/all_claims_hold.yaml
#
# Verdicts at this setting (paper_check on the multiverse's runs):
#   claim / scenario | status | worst log(AFHSM/SM)
#   errors-position / triangle | reproduced | -1.367
#   errors-position / convex | reproduced | -0.899
#   errors-heading / triangle | reproduced | -0.726
#   errors-heading / convex | reproduced | -0.391
#   errors-bound / triangle | reproduced | -1.197
#   errors-bound / convex | reproduced | -0.742
#   torque-rms / triangle | reproduced | -0.637
#   torque-rms / convex | reproduced | -0.667
#   torque-peak / triangle | reproduced | -0.489
#   torque-peak / convex | reproduced | -0.359
#   energy / triangle | reproduced | -1.344
#   energy / convex | reproduced | -1.348
#   smoothness / triangle | reproduced | -1.027
#   smoothness / convex | reproduced | -0.879
uncertainty_direction: {d: -1.0, m2: -0.33333333333333326, I2: -1.0}
robot: {psi_deg: 30.0}
friction:
  f: [0.6000000000000001, 0.6000000000000001, 0.6000000000000001, 0.6000000000000001]
  smoothing_speed: 1.0
disturbance:
  bias: [3.0, 3.0, 0.30000000000000004]
  amplitude: [0.0, 0.0, 0.0]
  omega: [0.1, 0.13999999999999999, 0.18000000000000002]
trajectory: {speed: 0.7937005259840998, hold_s: 13.333333333333332}
control:
  rate_hz: 500.0
  sigma: 0.16666666666666669
  tau_wheel_max: 3.0
  gain_margin: 1.05
  adaptation_rate: 128.0
  membership_input_scale: [0.018898815748423097, 0.05669644724526929, 0.012599210498948733,
    0.018898815748423097, 0.037797631496846194, 0.0018898815748423098]
realism:
  noise_w_std: [0.0006666666666666666, 0.0006666666666666666, 0.0006666666666666666]
  noise_w_dot_std: [0.003333333333333334, 0.003333333333333334, 0.003333333333333334]
  seed: 1733201229
saturation_check: {tau_wheel_max: 0.21}
