# The paper's simulated robot (§IV, Figure 8): 13 sonars over +-90 degrees, 15 degrees apart, S0 to the
# left, S6 ahead, S12 to the right; exact rays (beam_deg 0; the nav preset's body widens them to 15-degree
# cones); Table 1 encoding (30 bits) at the preset's threshold. wisardq.sim.params holds these numbers.
robot: sonar13
radius_m: 0.15
step_m: 0.05
spin_deg: 30
sensors:
  - {kind: sonar, angle_deg: 90, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: 75, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: 60, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: 45, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: 30, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: 15, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: 0, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: -15, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: -30, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: -45, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: -60, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: -75, range_m: 1.5, beam_deg: 0}
  - {kind: sonar, angle_deg: -90, range_m: 1.5, beam_deg: 0}
encoding: {kind: table1}
hit: stall
