"""Robot files the tests share (importable from every test, as doc_figures is)."""

# the minimal robot file (issue 27; docs/robots.md, "The format")
MINIMAL_ROBOT = """\
robot: my-bot
radius_m: 0.12
step_m: 0.05
spin_deg: 30
sensors:
  - {kind: sonar, angle_deg: -90, range_m: 1.2, beam_deg: 10}
  - {kind: sonar, angle_deg: 0, range_m: 1.2, beam_deg: 10}
encoding: {kind: thermometer, levels: 4}
noise: {sigma_m: 0.02, dropout: 0.01}
"""
