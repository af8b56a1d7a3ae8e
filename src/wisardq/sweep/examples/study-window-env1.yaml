# The study of docs/sweeps.md: the AutoWiSARD learning window (w_min, w_max) x tuple size,
# sonar13 robot in env1, the paper's 500 cycles, 20 seeds. Target: the paper's 17 states.
robot: sonar13
worlds: [env1]
cycles: 500
seeds: 20
grid:
  autowisard.tuple_size: [1, 2, 3, 4, 5, 6]
  autowisard.w_min: {from: 0.5, to: 0.85, step: 0.05}
  autowisard.w_max: [0.8, 0.85, 0.87, 0.9, 0.95, 1.0]
invalid: skip   # windows that are empty as RAM counts (W_min >= W_max) are dropped
