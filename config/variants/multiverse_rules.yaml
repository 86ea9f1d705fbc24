# Every gain rule over the whole multiverse design, with the seed spread at noisy points.
# The default run judges the fair rule (the headline) over the design and the other four
# rules at the printed setting only (results/tables/verdicts_by_rule.csv); this variant
# gives each rule its own hold fractions and flip points over the same Morris design
# (results/multiverse/hold_fractions_by_rule.csv, flip_points_by_rule.csv, joint.json
# by_gain_rule), side by side, never pooled.  Use:
#   snakemake --cores 2 results/multiverse/hold_fractions_by_rule.csv --configfile config/variants/multiverse_rules.yaml
# Every value is an assumption (config/assumptions.yaml, key multiverse):
multiverse:
  # the six rules of afhsm.plumbing.rules.GAIN_RULES, fair first (sm_min and afhsm_min the symmetric pair)
  gain_rules: [fair, equal_sm, equal_afhsm, measured, sm_min, afhsm_min]
  # four seeds at each point with measurement noise on (the CRN seed and three more): the
  # sample standard deviation of each ratio joins that point's tie limit
  noise_seeds: 4
  # the flip search of every rule along the two choices that trade the error claims against the
  # effort claims (eta and the gain margin); every choice under six rules, with the seed spread,
  # would cost about 2 h on two cores (the default run searches every choice under the fair rule)
  flip_choices: [control.adaptation_rate, control.gain_margin]
