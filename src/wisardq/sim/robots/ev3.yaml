# The paper's LEGO EV3 robot (§V, Figures 14-16; conformance/ev3-body.json): an ultrasonic sensor ahead
# that reads the nearest of three rays at -10, 0, +10 degrees, up to 2.55 m, and two touch bumpers, the
# body arcs 5..60 degrees either side of the heading, pressed by an obstacle within 3 cm ahead of them;
# Table 4 encoding (30 bits) at the preset's threshold (30 cm; nav-ev3: 25 cm).
robot: ev3
radius_m: 0.085
step_m: 0.03
spin_deg: 45
sensors:
  - {kind: ultrasonic, angle_deg: 0, range_m: 2.55, beam_deg: 20}
  - {kind: touch, angle_deg: 32.5, range_m: 0.03, beam_deg: 55}
  - {kind: touch, angle_deg: -32.5, range_m: 0.03, beam_deg: 55}
encoding: {kind: table4}
hit: stall
