# A table-sized arena for the EV3 robot (paper §V, Figures 15-16): static obstacles (books and
# boxes) and a few scattered small ones (cans), 1.8 x 1.2 m. The EV3 robot is about 0.17 m wide;
# passages are >= 0.25 m. Units: metres and degrees.
name: ev3-arena
size: [1.8, 1.2]
boxes:
  - {center: [0.9, 0.6], size: [0.3, 0.2], angle: 0}      # a book in the middle
  - {center: [1.5, 0.28], size: [0.2, 0.14], angle: 20}   # a small box
  - {center: [0.55, 1.05], size: [0.25, 0.15], angle: 0}  # a box against the top edge
circles:
  - {center: [0.55, 0.25], radius: 0.035}   # cans
  - {center: [1.3, 0.95], radius: 0.035}
  - {center: [1.55, 0.75], radius: 0.04}
polygons:
  - [[1.15, 0.12], [1.25, 0.12], [1.2, 0.3]]  # a wedge
start: [0.25, 0.5, 0]
