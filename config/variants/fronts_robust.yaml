# The error-versus-effort fronts (results/fronts/) repeated under a stated realism bundle and as
# the worst case over plants drawn in the 60 % uncertainty box; controllers designed once for the
# nominal model (as in the headline runs).  Use:
#   snakemake --cores 2 --configfile config/variants/fronts_robust.yaml results/fronts/dominance.csv
# (the fronts of this variant only; the whole pipeline with it also reruns every study under the
# realism bundle).  Every value is an assumption, inside its declared range (config/assumptions.yaml):
realism:
  # a 5 ms first-order lag on each wheel torque (a motor current loop; range 0-20 ms)
  actuator_lag_s: 0.005
  # encoder-class measurement noise: 0.1 mm / 0.1 mrad on w, 1 mm/s / 1 mrad/s on w_dot
  noise_w_std: [0.0001, 0.0001, 0.0001]
  noise_w_dot_std: [0.001, 0.001, 0.001]
fronts:
  # every setting on 20 plants drawn in the box (d, m2, I2 x U[0.4, 1.6]), judged by its worst case
  plant_draws: 20
