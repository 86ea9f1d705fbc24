# The small configuration of the pipeline test (tests/test_pipeline.py) and of a quick look:
#   snakemake --cores 2 --configfile .test/config/config.yaml
# merged over config/config.yaml: the paper's runs as they are, the studies cut to their
# smallest meaningful size, so the whole DAG runs in a few minutes.
robustness:
  levels: [0.0, 0.6]          # no uncertainty and the paper's 60 %
  draws_per_level: 4
  shard_size: 2
  gain_map:
    gamma_scales: [0.5, 1.0]
    adaptation_rates: [2.0, 8.0]
# a tiny multiverse: 2 Morris trajectories, a 2-point flip grid without bisection
multiverse:
  morris_trajectories: 2
  shards: 2
  flip_grid: 2
  flip_bisections: 0
