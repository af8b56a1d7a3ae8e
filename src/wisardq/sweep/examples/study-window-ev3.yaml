# The study of docs/sweeps.md: the AutoWiSARD learning window (w_min, w_max) x tuple size,
# ev3 robot in ev3-arena, the paper's 250 cycles, 20 seeds. Target: the paper's 6 states.
robot: ev3
worlds: [ev3-arena]
cycles: 250
seeds: 20
grid:
  autowisard.tuple_size: [1, 2, 3, 4, 5, 6]
  autowisard.w_min: {from: 0.5, to: 0.85, step: 0.05}
  autowisard.w_max: [0.8, 0.85, 0.87, 0.9, 0.95, 1.0]
invalid: skip   # windows that are empty as RAM counts (W_min >= W_max) are dropped
