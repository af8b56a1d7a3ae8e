# Environment 1, in the spirit of the paper's Figure 10 (§IV-B): a 6 x 4 m room with inner walls
# making corners and corridors, and a few obstacles. Passages are >= 0.6 m, twice the diameter of the
# default sonar13 robot (0.30 m). Units: metres and degrees.
name: env1
size: [6.0, 4.0]
walls:
  - [[2.0, 0.0], [2.0, 1.5]]                 # inner wall from the bottom
  - [[1.0, 2.6], [2.6, 2.6], [2.6, 2.0]]     # an L: two corners
  - [[4.0, 4.0], [4.0, 2.6]]                 # inner wall from the top
  - [[4.2, 1.2], [5.2, 1.2]]                 # a free-standing wall
boxes:
  - {center: [3.2, 0.9], size: [0.6, 0.4], angle: 0}
  - {center: [5.1, 3.0], size: [0.5, 0.5], angle: 30}
circles:
  - {center: [0.8, 3.4], radius: 0.2}
polygons:
  - [[3.2, 3.0], [3.6, 3.2], [3.3, 3.5]]     # a small triangle
start: [0.6, 0.6, 45]
