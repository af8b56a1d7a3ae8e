# sonar13's body and 13 sonars with a rich, noisy reading (issue 27): each sonar as an 8-level
# thermometer over its 1.5 m range (cuts every 1/6 m; 13 x 8 = 104 bits) and 3 % range noise
# (sigma_rel: the noise's standard deviation is 3 % of the distance read). Runs on the general
# sensor model; the noise draws from its own sub-stream of the run's seed.
robot: sonar13-fine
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
encoding: {kind: thermometer, levels: 8}
noise: {sigma_rel: 0.03}
hit: stall
