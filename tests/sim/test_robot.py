"""SimRobot: sensor readings against hand-computed geometry, hits, spins, the EV3 sensors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wisardq.rng import SplitMix64
from wisardq.robot import FORWARD, NO_ECHO_CM, SPIN_LEFT, SPIN_RIGHT, EV3Reading, Outcome, SonarReading
from wisardq.sim.geometry import cast_ray
from wisardq.sim.robot import NO_FAN, SimRobot, move_kernel, sonar13_kernel, sonar13_offsets_deg
from wisardq.sim.world import World, free_pose, load_world, world_from_dict

R = 0.15  # sonar13 default radius


def room(w: float = 4.0, h: float = 4.0, **extra: object) -> World:
    return world_from_dict({"name": "room", "size": [w, h], **extra})


def sonar(world: World, pose: tuple[float, float, float], **kw: float) -> np.ndarray:
    reading = SimRobot(world, "sonar13", pose=pose, **kw).sense()
    assert isinstance(reading, SonarReading)
    return reading.ranges


def test_sonar_layout_left_to_right() -> None:
    assert sonar13_offsets_deg().tolist() == [90 - 15 * k for k in range(13)]


def test_facing_a_wall_one_metre_away() -> None:
    ranges = sonar(room(), (3.0, 2.0, 0.0), max_range_m=3.0)
    assert ranges.shape == (13,)
    assert ranges[6] == 1.0 - R  # S6 ahead: from the body surface
    assert ranges[0] == pytest.approx(2.0 - R, abs=1e-12)  # S0 left (+90°): top wall
    assert ranges[12] == pytest.approx(2.0 - R, abs=1e-12)  # S12 right (-90°): bottom wall
    assert ranges[3] == pytest.approx(math.sqrt(2.0) - R, abs=1e-12)  # +45°: (4, 3)
    assert ranges[9] == pytest.approx(math.sqrt(2.0) - R, abs=1e-12)  # -45°: (4, 1)


def test_sonar_turns_with_the_heading() -> None:
    ranges = sonar(room(), (3.0, 2.5, 90.0), max_range_m=4.0)
    assert ranges[6] == pytest.approx(1.5 - R, abs=1e-12)  # ahead is now the top wall
    assert ranges[0] == pytest.approx(3.0 - R, abs=1e-12)  # left: the wall at x = 0
    assert ranges[12] == pytest.approx(1.0 - R, abs=1e-12)  # right: the wall at x = 4


def test_sonar_is_clipped_to_max_range() -> None:
    ranges = sonar(room(10.0, 10.0), (5.0, 5.0, 30.0))
    assert ranges.tolist() == [1.5] * 13
    ranges = sonar(room(10.0, 10.0), (5.0, 5.0, 30.0), max_range_m=4.0)
    assert ranges.tolist() == [4.0] * 13
    assert sonar(room(), (3.0, 2.0, 0.0), max_range_m=0.5)[6] == 0.5


def test_sonar_sees_a_circle() -> None:
    world = room(circles=[{"center": [2.5, 2.0], "radius": 0.5}])
    assert sonar(world, (1.0, 2.0, 0.0))[6] == 1.0 - R  # 1.0 to the circle's surface


def test_sonar_is_clipped_at_zero_inside_the_body() -> None:
    out = np.zeros(13)
    world = room()
    pose = np.array([3.9, 2.0, 0.0])  # closer to the wall than the radius
    sonar13_kernel(world.index, pose, R, 1.5, 0.0, out)
    assert out[6] == 0.0


def test_forward_moves_one_step_along_the_heading() -> None:
    robot = SimRobot(room(), pose=(1.0, 2.0, 0.0))
    assert robot.act(FORWARD) == Outcome(hit=False, moved_m=0.05)
    assert robot.pose == (1.05, 2.0, 0.0)
    robot = SimRobot(room(), pose=(1.0, 2.0, 90.0))
    robot.act(FORWARD)
    x, y, heading = robot.pose
    assert x == pytest.approx(1.0, abs=1e-15) and y == 2.05 and heading == 90.0


def test_a_blocked_move_is_undone_and_is_a_hit() -> None:
    robot = SimRobot(room(), pose=(4.0 - R - 0.03, 2.0, 0.0))
    before = robot.pose
    assert robot.act(FORWARD) == Outcome(hit=True, moved_m=0.0)
    assert robot.pose == before  # exactly where it was
    assert robot.act(FORWARD).hit  # still blocked
    robot.act(SPIN_LEFT)
    assert robot.act(FORWARD).hit  # 15° off the wall the step still reaches it
    for _ in range(5):
        robot.act(SPIN_LEFT)
    assert robot.act(FORWARD) == Outcome(hit=False, moved_m=0.05)  # along the wall: free
    assert robot.pose[:2] != before[:2]


def test_driving_into_a_wall_stops_short_of_it() -> None:
    robot = SimRobot(room(), pose=(2.0, 2.0, 0.0))
    hits = [robot.act(FORWARD).hit for _ in range(60)]
    first = hits.index(True)
    assert all(hits[first:])  # once blocked, always blocked
    x = robot.pose[0]
    assert 4.0 - R - 0.05 <= x < 4.0 - R  # within one step of touching, never overlapping


def test_spins_change_the_heading_exactly() -> None:
    robot = SimRobot(room(), pose=(2.0, 2.0, 0.0), spin_deg=15.0)
    assert robot.act(SPIN_LEFT) == Outcome(hit=False, moved_m=0.0, turned_deg=15.0)  # odometry: the turn
    assert robot.pose == (2.0, 2.0, 15.0)  # counter-clockwise
    robot.act(SPIN_RIGHT)
    robot.act(SPIN_RIGHT)
    assert robot.pose == (2.0, 2.0, 345.0)  # wraps into [0, 360)
    for _ in range(25):
        robot.act(SPIN_LEFT)
    assert robot.pose == (2.0, 2.0, 0.0)  # 345 + 25*15 = 720 -> 0, not 360


def test_custom_spin_and_step() -> None:
    robot = SimRobot(room(), pose=(2.0, 2.0, 10.0), spin_deg=30.0, step_m=0.1)
    robot.act(SPIN_RIGHT)
    assert robot.pose[2] == 340.0
    robot.act(SPIN_LEFT)
    robot.act(SPIN_LEFT)
    assert robot.pose[2] == 40.0
    assert robot.act(FORWARD).moved_m == 0.1


def test_move_kernel_shares_the_pose_array() -> None:
    world = room()
    robot = SimRobot(world, pose=(1.0, 1.0, 0.0))
    hit = move_kernel(world.index, robot.pose_array, FORWARD, 0.25, 15.0, R, NO_FAN)
    assert not hit and robot.pose == (1.25, 1.0, 0.0)


@pytest.mark.parametrize("action", [3, -1, True, 1.0, "forward"])
def test_bad_actions_are_rejected(action: object) -> None:
    robot = SimRobot(room(), pose=(2.0, 2.0, 0.0))
    with pytest.raises(ValueError, match="action"):
        robot.act(action)  # type: ignore[arg-type]


def test_numpy_integer_actions_are_accepted() -> None:
    robot = SimRobot(room(), pose=(2.0, 2.0, 0.0))
    robot.act(np.int64(SPIN_LEFT))  # type: ignore[arg-type]
    assert robot.pose[2] == robot.spin_deg


def test_bad_parameters_are_rejected() -> None:
    with pytest.raises(ValueError, match="kind"):
        SimRobot(room(), "lidar")
    with pytest.raises(ValueError, match="diameter"):
        SimRobot(room(), step_m=0.3)  # could jump a wall
    with pytest.raises(ValueError, match="radius_m"):
        SimRobot(room(), radius_m=-0.1)
    with pytest.raises(ValueError, match="not free"):
        SimRobot(room(), pose=(0.1, 2.0, 0.0))


def test_start_pose_from_the_world_or_the_seed() -> None:
    assert SimRobot("env1").pose == load_world("env1").start
    world = room()
    a, b, c = SimRobot(world, seed=5), SimRobot(world, seed=5), SimRobot(world, seed=6)
    assert a.pose == b.pose != c.pose
    assert a.pose == free_pose(world, R, SplitMix64(5))
    assert SimRobot(world, seed=5).reset() == free_pose(world, R, _advanced(SplitMix64(5), world))


def _advanced(rng: SplitMix64, world: World) -> SplitMix64:
    free_pose(world, R, rng)
    return rng


def test_defaults_per_kind() -> None:
    sonar13 = SimRobot("env1")
    ev3 = SimRobot("ev3-arena", "ev3")
    assert (sonar13.kind, sonar13.radius_m, sonar13.step_m, sonar13.spin_deg, sonar13.max_range_m) == (
        "sonar13", 0.15, 0.05, 30.0, 1.5,
    )  # fmt: skip
    assert (ev3.kind, ev3.radius_m, ev3.step_m, ev3.spin_deg, ev3.max_range_m) == ("ev3", 0.085, 0.03, 45.0, 2.55)


# -------------------------------------------------------------------------------------------- ev3

RE = 0.085


def ev3(world: World, pose: tuple[float, float, float], **kw: float) -> EV3Reading:
    reading = SimRobot(world, "ev3", pose=pose, **kw).sense()
    assert isinstance(reading, EV3Reading)
    return reading


def test_ev3_ultrasonic_reads_255_in_open_space() -> None:
    reading = ev3(room(10.0, 10.0), (5.0, 5.0, 0.0))
    assert reading == EV3Reading(distance_cm=NO_ECHO_CM, touch_left=False, touch_right=False)


def test_ev3_ultrasonic_distance_in_cm() -> None:
    reading = ev3(room(), (3.0, 2.0, 0.0))
    # The nearest of the three rays is the central one: 1 m to the wall minus the radius.
    assert reading.distance_cm == pytest.approx((1.0 - RE) * 100.0, abs=1e-9)
    assert not reading.touch_left and not reading.touch_right


def test_ev3_ultrasonic_cone_sees_off_axis() -> None:
    # A can 9° left of the heading, 1 m away (spanning 7.3°..10.7°): missed by the central ray,
    # seen by the +10° ray of the cone.
    a = math.radians(9.0)
    world = room(circles=[{"center": [1.0 + math.cos(a), 2.0 + math.sin(a)], "radius": 0.03}])
    assert cast_ray(world.index, 1.0, 2.0, 0.0, 5.0) == 3.0  # central ray: the far wall
    reading = ev3(world, (1.0, 2.0, 0.0))
    off = math.sin(math.radians(1.0))  # the +10° ray passes 1° from the can's centre
    t = math.cos(math.radians(1.0)) - math.sqrt(0.03**2 - off**2)
    assert reading.distance_cm == pytest.approx((t - RE) * 100.0, abs=1e-9)


def test_ev3_head_on_push_presses_both_bumpers() -> None:
    robot = SimRobot(room(), "ev3", pose=(3.0, 2.0, 0.0))
    while not robot.act(FORWARD).hit:
        pass
    reading = robot.sense()
    assert isinstance(reading, EV3Reading)
    assert reading.touch_left and reading.touch_right
    assert reading.distance_cm < 3.0


@pytest.mark.parametrize(("heading", "left", "right"), [(30.0, True, False), (150.0, False, True)])
def test_ev3_push_against_a_wall_on_one_side(heading: float, left: bool, right: bool) -> None:
    # Driving up into the top wall at 30° (wall on the left front) or 150° (wall on the right front).
    robot = SimRobot(room(), "ev3", pose=(2.0, 3.5, heading))
    first = robot.sense()
    assert isinstance(first, EV3Reading) and not first.touch_left and not first.touch_right
    while not robot.act(FORWARD).hit:
        pass
    reading = robot.sense()
    assert isinstance(reading, EV3Reading)
    assert (reading.touch_left, reading.touch_right) == (left, right)


def test_ev3_bumpers_do_not_feel_a_wall_beside_the_robot() -> None:
    # A wall 5 mm to the left (90°) is outside the front-left arc (+5°..+60°).
    reading = ev3(room(), (2.0, 4.0 - RE - 0.005, 0.0))
    assert not reading.touch_left and not reading.touch_right


def test_ev3_bumper_reach_parameter() -> None:
    pose = (4.0 - RE - 0.02, 2.0, 0.0)  # 2 cm from the wall ahead
    assert ev3(room(), pose).touch_left
    assert not ev3(room(), pose, touch_reach_m=0.01).touch_left


# -- beam sonars (robot.beam_deg, the nav preset's body) -----------------------------------------
def _thin_wall_world():
    """A zero-thickness wall almost along the line of sight, 5.5-6.5 degrees right of the heading of a robot at
    (1, 1) heading 0: between the exact rays of S6 (0 deg) and S7 (-15 deg), its tip 5 cm from the body."""
    from wisardq.sim.world import world_from_dict

    def at(r, deg):
        return [round(1.0 + r * math.cos(math.radians(deg)), 5), round(1.0 + r * math.sin(math.radians(deg)), 5)]

    return world_from_dict({"name": "tip", "size": [4.0, 4.0], "walls": [[at(0.2, -6.5), at(1.0, -5.5)]]})


def test_a_beam_sees_a_wall_that_the_exact_rays_miss():
    w = _thin_wall_world()
    ray = SimRobot(w, "sonar13", pose=(1.0, 1.0, 0.0))
    beam = SimRobot(w, "sonar13", pose=(1.0, 1.0, 0.0), beam_deg=15.0)  # S6's cone: -7.5 to +7.5 deg
    exact, wide = ray.sense().ranges, beam.sense().ranges
    assert np.all(wide <= exact)  # a beam reads the nearest echo of its sub-rays
    assert exact[6] == exact[7] == ray.max_range_m  # both exact rays pass beside the wall: no echo
    tip = math.hypot(0.2 * math.cos(math.radians(-6.5)), 0.2 * math.sin(math.radians(-6.5)))
    assert wide[6] == pytest.approx(tip - ray.radius_m, abs=1e-4)  # S6's beam hears the tip, 5 cm away
    assert np.array_equal(wide[:6], exact[:6])  # sonars whose beams miss it read as before


def test_beam_width_is_validated():
    w = load_world("env1")
    for bad in (-1.0, 91.0, math.nan, True, "15"):
        with pytest.raises(ValueError, match="beam_deg"):
            SimRobot(w, "sonar13", beam_deg=bad)
    with pytest.raises(ValueError, match="sonar13"):
        SimRobot(w, "ev3", beam_deg=15.0)
