"""Default bodies and sensors of the simulated robots, in one place so they are easy to calibrate.

All lengths in metres, angles in degrees. :class:`wisardq.sim.robot.SimRobot` uses these when an
argument is not given; :func:`wisardq.sim.world.load_world` checks start poses with
:data:`START_CHECK_RADIUS_M`.

sonar13 (paper §IV, Figure 8): a round robot of 0.30 m diameter, the size of a small sonar robot
in a 6 x 4 m room (Figure 10). It moves 5 cm per forward cycle (a third of its radius, so a hit
stops it close to the obstacle) and spins 30°, twice the spacing of its 13 sonars, so one spin
shifts the pattern by two sensors (docs/calibration.md: 15° spins gave 10.4 % hits in env1's first
500 cycles, 30° gave 6.4 %, with the same state counts). Sonars read up to 1.5 m from the body
surface: far enough to see the next wall of a room, short enough that open space reads "far".

ev3 (paper §V, Figures 14-16): a LEGO EV3 two-wheel robot, about 0.17 m wide -> radius 0.085 m.
3 cm per forward cycle (a short motor burst on a table-sized arena) and 45° spins: with only the
Table 4 bits to go by, a wide turn is what gets the narrow ultrasonic cone off an obstacle
(docs/calibration.md: 15° spins gave 9 % hits in 250 cycles, 45° gave 4.5 %). The ultrasonic
sensor hears up to 2.55 m (EV3 US-DIST-CM). The touch bumpers reach 3 cm ahead of the body (one
forward step): an obstacle that blocks the next forward move in front of a bumper presses it, as
pushing into a wall does on the brick (Table 4 L/R bits).
"""

from __future__ import annotations

from wisardq.sim.ev3_body import EV3

SONAR13_RADIUS_M = 0.15
SONAR13_STEP_M = 0.05
SONAR13_SPIN_DEG = 30.0
SONAR13_MAX_RANGE_M = 1.5
SONAR13_BEAM_DEG = 0.0  # the paper's exact rays; the nav preset's body uses 15° beams (docs/calibration.md)

# The ev3 body is conformance/ev3-body.json, shared with both brick controllers (wisardq.sim.ev3_body).
EV3_RADIUS_M = EV3.body_radius_m  # 0.085
EV3_STEP_M = EV3.step_m  # 0.03
EV3_SPIN_DEG = EV3.spin_deg  # 45.0
EV3_US_MAX_RANGE_M = EV3.us_max_range_m  # 2.55
EV3_TOUCH_REACH_M = EV3.touch_reach_m  # 0.03

# The largest default body: a world's start pose must fit any default robot.
START_CHECK_RADIUS_M = max(SONAR13_RADIUS_M, EV3_RADIUS_M)
