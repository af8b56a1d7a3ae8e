# Environment 2 (paper Figures 12-13: the robot meets new kinds of obstacle): a narrow gap just
# wider than the default sonar13 robot (0.34 m for a 0.30 m body), round obstacles, and sharp
# corners - an acute triangular spike and a concave arrowhead. Units: metres and degrees.
name: env2
size: [6.0, 4.0]
walls:
  - [[3.0, 0.0], [3.0, 1.83]]                # divider with a 0.34 m gap at y = 1.83 .. 2.17
  - [[3.0, 2.17], [3.0, 3.2]]                # ... and a 0.8 m opening at the top
  - [[0.0, 1.2], [0.9, 1.2]]                 # a stub from the left wall
circles:
  - {center: [1.5, 3.0], radius: 0.35}
  - {center: [4.3, 1.0], radius: 0.2}
  - {center: [5.2, 1.8], radius: 0.12}
  - {center: [1.6, 0.6], radius: 0.15}
polygons:
  - [[4.0, 3.6], [5.4, 3.05], [4.0, 3.35]]   # acute spike (about 10 degrees at the tip)
  - [[4.2, 2.0], [4.9, 2.3], [4.2, 2.6], [4.45, 2.3]]   # concave arrowhead: sharp tips, a notch
boxes:
  - {center: [2.2, 2.0], size: [0.3, 0.9], angle: 45}
start: [0.6, 2.0, 0]
