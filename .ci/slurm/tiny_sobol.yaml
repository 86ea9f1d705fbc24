# A tiny Sobol multiverse for the SLURM check in CI (it runs inside CI's time): short paths,
# 500 Hz, Saltelli N = 2 (2 (k + 2) points), 3 shards, a 2-point flip grid.
scenarios:
  triangle: {waypoints: [[0, 0], [2, 2], [4, 0]]}
  convex: {waypoints: [[0, 0], [2, 0], [2, 2]]}
trajectory: {hold_s: 1.0}
control: {rate_hz: 500}   # the bottom of control.rate_hz's declared range
metrics: {transient_s: 0.5}   # runs of ~4 s: the after-transient window must exist
multiverse: {method: sobol, sobol_n: 2, shards: 3, flip_grid: 2, flip_bisections: 1}
