# Sobol indices of the multiverse at scale: Saltelli sampling with
# N = 512 base samples, first- and total-order indices with 95 % confidence intervals
# (SALib, calc_second_order false: N (k + 2) points).  Meant for the SLURM profile:
#   snakemake --profile profiles/slurm --configfile config/variants/sobol.yaml
# Shards: config.yaml's auto, about a minute of one core per job (~110 jobs here).
multiverse:
  method: sobol
  sobol_n: 512
