# Peer task world for benchmarks/peers/irsim_task.py (IR-SIM 2.12 and irsim-x 1.1.4).
# 10 x 10 m, 4 boundary walls, 10 static obstacles, one differential-drive robot
# with a 13-beam 2D lidar over +-90 deg (angle_range = pi).
# `robot` is a single mapping (not a list) because irsim-x's BatchEnvBase parser
# reads robot config as a mapping; both simulators accept either form.
# The fixed command in irsim_task.py ([0.5 m/s, 0.5 rad/s]) drives the robot on a
# 1 m-radius circle centred at (5, 6), clear of every obstacle, so no step is a
# collision-stopped step.
world:
  height: 10
  width: 10
  step_time: 0.1
  sample_time: 0.1
  offset: [0, 0]
  collision_mode: 'stop'
  control_mode: 'auto'

robot:
  kinematics: {name: 'diff'}
  shape: {name: 'circle', radius: 0.2}
  state: [5, 5, 0]
  sensors:
    - name: 'lidar2d'
      range_min: 0
      range_max: 5
      angle_range: 3.141592653589793
      number: 13
      noise: False

obstacle:
  # boundary walls
  - shape: {name: 'linestring', vertices: [[0, 0], [10, 0]]}
    state: [0, 0, 0]
  - shape: {name: 'linestring', vertices: [[10, 0], [10, 10]]}
    state: [0, 0, 0]
  - shape: {name: 'linestring', vertices: [[10, 10], [0, 10]]}
    state: [0, 0, 0]
  - shape: {name: 'linestring', vertices: [[0, 10], [0, 0]]}
    state: [0, 0, 0]
  # 10 obstacles
  - shape: {name: 'circle', radius: 0.4}
    state: [2, 2, 0]
  - shape: {name: 'circle', radius: 0.4}
    state: [8, 2, 0]
  - shape: {name: 'circle', radius: 0.4}
    state: [2, 8.5, 0]
  - shape: {name: 'circle', radius: 0.4}
    state: [8, 8.5, 0]
  - shape: {name: 'circle', radius: 0.5}
    state: [5, 2, 0]
  - shape: {name: 'rectangle', length: 0.8, width: 0.6}
    state: [1.5, 5, 0]
  - shape: {name: 'rectangle', length: 0.8, width: 0.6}
    state: [8.5, 5, 0]
  - shape: {name: 'rectangle', length: 1.0, width: 0.4}
    state: [5, 9.2, 0]
  - shape: {name: 'rectangle', length: 0.6, width: 0.6}
    state: [3, 3.5, 0]
  - shape: {name: 'rectangle', length: 0.6, width: 0.6}
    state: [7, 3.5, 0]
