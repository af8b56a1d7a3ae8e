"""The simulator's ev3 body is conformance/ev3-body.json (the brick controllers read the same file)."""

import json
import math
from pathlib import Path

from wisardq.sim import params, robot

BODY = json.loads((Path(__file__).resolve().parents[1] / "conformance" / "ev3-body.json").read_text())


def test_the_simulated_ev3_moves_and_senses_as_the_body_file_says():
    assert BODY["step_m"] == params.EV3_STEP_M
    assert BODY["spin_deg"] == params.EV3_SPIN_DEG
    assert BODY["body_radius_m"] == params.EV3_RADIUS_M
    assert BODY["ultrasonic"]["max_range_m"] == params.EV3_US_MAX_RANGE_M
    assert list(robot.EV3_US_OFFSETS_DEG) == BODY["ultrasonic"]["rays_deg"]
    assert BODY["touch"]["reach_m"] == params.EV3_TOUCH_REACH_M
    assert (BODY["touch"]["from_deg"], BODY["touch"]["to_deg"]) == (robot.EV3_BUMPER_FROM_DEG, robot.EV3_BUMPER_TO_DEG)


def test_the_wheel_angles_are_the_simulator_moves_on_the_body_geometry():
    wheel, track = BODY["wheel_diameter_mm"], BODY["axle_track_mm"]
    assert round(BODY["step_m"] * 1000 / (math.pi * wheel) * 360) == BODY["forward_wheel_deg"]
    assert round(track * BODY["spin_deg"] / wheel) == BODY["spin_wheel_deg"]
    # what the rounded angles drive on the real wheels: within 1 % of the simulator's move
    assert abs(BODY["forward_wheel_deg"] / 360 * math.pi * wheel / 1000 - BODY["step_m"]) < 0.01 * BODY["step_m"]
    assert abs(BODY["spin_wheel_deg"] * wheel / track - BODY["spin_deg"]) < 0.01 * BODY["spin_deg"]


def test_the_package_reads_the_conformance_file_itself():
    from importlib import resources

    from wisardq.sim.ev3_body import EV3

    packaged = resources.files("wisardq").joinpath("bodies/ev3-body.json").read_bytes()
    assert packaged == (Path(__file__).resolve().parents[1] / "conformance" / "ev3-body.json").read_bytes()
    assert (EV3.step_m, EV3.spin_deg, EV3.forward_wheel_deg, EV3.spin_wheel_deg) == (
        BODY["step_m"], BODY["spin_deg"], BODY["forward_wheel_deg"], BODY["spin_wheel_deg"])  # fmt: skip
