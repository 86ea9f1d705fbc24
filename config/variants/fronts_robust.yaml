# The error-versus-effort fronts (results/fronts/) over the whole 60 % uncertainty box:
# every setting judged by its worst case over the 8 corners of the box (d, m2, I2 at nominal x
# (1 +- 0.6)), and SM's and AFHSM's fronts on 20 plants drawn in the box drawn as bands; controllers
# designed once for the nominal model, as in the headline runs.  Everything else is today's
# config/config.yaml, so its verdicts compare one to one with the default run's (which uses the
# all-heavier corner only).  Not in the default run: 28 runs per setting cost more than the 1.5x of
# the default run's CPU time a study may add to it (docs/performance.md).  Use:
#   snakemake --cores 2 --configfile config/variants/fronts_robust.yaml results/fronts/dominance.csv \
#     figures/fronts_triangle.png figures/fronts_convex.png figures/fronts_matrix.png
# (the fronts of this variant only; `afhsm reference refresh-variant --variant fronts_robust` commits
# its tables to reference/variants/fronts_robust/).  Every value is an assumption:
fronts:
  # the judged fronts: each setting's worst case (largest value) over the 8 corners of the box
  box_corners: true
  # the bands: 20 plants drawn in the box (d, m2, I2 x U[0.4, 1.6], rng([plant_seed, k])), never judged
  plant_draws: 20
