# The benchmark of docs/sweeps.md: 1,000 runs of env1 x 500 cycles (50 settings x 20 seeds).
robot: sonar13
worlds: [env1]
cycles: 500
seeds: 20
grid:
  autowisard.tuple_size: [2, 3]
  autowisard.w_min: [0.6, 0.65, 0.7, 0.75, 0.8]
  qlearning.epsilon: [0.05, 0.1, 0.15, 0.2, 0.25]
