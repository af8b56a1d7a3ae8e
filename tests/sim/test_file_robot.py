"""The general sensor model (issue 27; wisardq.sim.file_robot): a robot file's sensors read what the paper
bodies' kernels read, its encoding makes the file's pattern, and its noise is seeded."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot import SimRobot
from wisardq.sim.robot_file import NoiseDef, RobotDef, load_robot, robot_from_dict
from wisardq.sim.world import load_world

ACTIONS = [FORWARD, FORWARD, SPIN_LEFT, FORWARD, SPIN_RIGHT, FORWARD, FORWARD, SPIN_RIGHT]


def quiet(robot: RobotDef) -> RobotDef:
    return dataclasses.replace(robot, noise=NoiseDef())


def ev3_like(encoding: dict[str, object]) -> RobotDef:
    """The EV3's sensors, described as a robot file on a general encoding."""
    return robot_from_dict({
        "robot": "ev3-general", "radius_m": 0.085, "step_m": 0.03, "spin_deg": 45,
        "sensors": [{"kind": "ultrasonic", "angle_deg": 0, "range_m": 2.55, "beam_deg": 20},
                    {"kind": "touch", "angle_deg": 32.5, "range_m": 0.03, "beam_deg": 55},
                    {"kind": "touch", "angle_deg": -32.5, "range_m": 0.03, "beam_deg": 55}],
        "encoding": encoding,
    })  # fmt: skip


@pytest.mark.parametrize("beam", [0.0, 15.0])
def test_sonar13_fine_without_noise_reads_sonar13s_ranges(beam):
    world = load_world("env1")
    fine = quiet(load_robot("sonar13-fine"))
    fine = dataclasses.replace(fine, sensors=tuple(dataclasses.replace(s, beam_deg=beam) for s in fine.sensors))
    for seed in range(4):
        paper, general = SimRobot(world, "sonar13", seed=seed, beam_deg=beam), FileRobot(world, fine, seed=seed)
        assert paper.pose == general.pose
        for a in ACTIONS * 5:
            ranges, reading = paper.sense().ranges, general.sense()
            assert np.array_equal(ranges, reading.values)
            cuts = np.array(fine.sensors[0].cuts_m)
            assert np.array_equal(reading.bits, (ranges[:, None] > cuts[None, :]).astype(np.uint8).ravel())
            assert paper.act(a) == general.act(a)


def test_the_ev3s_sensors_as_a_robot_file_read_what_the_ev3_reads():
    world = load_world("ev3-arena")
    general = ev3_like({"kind": "threshold", "threshold_m": 0.3})
    seen = set()
    for seed in range(6):
        paper, robot = SimRobot(world, "ev3", seed=seed), FileRobot(world, general, seed=seed)
        for a in ACTIONS * 8:
            r, g = paper.sense(), robot.sense()
            want_m = 2.55 if r.distance_cm == 255.0 else r.distance_cm / 100.0
            assert g.values[0] == pytest.approx(want_m, abs=1e-12)
            assert (bool(g.values[1]), bool(g.values[2])) == (r.touch_left, r.touch_right)
            assert g.bits.tolist() == [int(g.values[0] <= 0.3), int(r.touch_left), int(r.touch_right)]
            seen.add(tuple(g.bits.tolist()))
            paper.act(a)
            robot.act(a)
    assert len(seen) > 1


def test_noise_is_seeded_and_within_the_range():
    world = load_world("env1")
    fine = load_robot("sonar13-fine")
    a, b, c = (FileRobot(world, fine, seed=1, noise_seed=s) for s in (7, 7, 8))
    ra, rb, rc = a.sense(), b.sense(), c.sense()
    assert np.array_equal(ra.values, rb.values) and not np.array_equal(ra.values, rc.values)
    exact = FileRobot(world, quiet(fine), seed=1).sense().values
    assert np.all((ra.values >= 0) & (ra.values <= 1.5))
    inside = exact < 1.5
    assert np.all(np.abs(ra.values - exact)[inside] <= 0.03 * exact[inside] * 6)  # within 6 sigma


def test_dropout_hears_nothing_and_stale_repeats():
    world = load_world("env1")
    fine = load_robot("sonar13-fine")
    deaf = FileRobot(world, dataclasses.replace(fine, noise=NoiseDef(dropout=1.0)), seed=2)
    assert np.all(deaf.sense().values == 1.5)
    stuck = FileRobot(world, dataclasses.replace(fine, noise=NoiseDef(stale=1.0)), seed=2)
    first = stuck.sense().values
    for a in ACTIONS:
        stuck.act(a)
        assert np.array_equal(stuck.sense().values, first)


def test_the_bumper_hit_rule_counts_a_pressed_bumper():
    world = load_world("ev3-arena")
    stall = ev3_like({"kind": "threshold", "threshold_m": 0.3})
    bumper = dataclasses.replace(stall, hit="bumper")
    hits = {}
    for robot in (stall, bumper):
        r = FileRobot(world, robot, seed=3)
        hits[robot.hit] = sum(r.act(FORWARD).hit for _ in range(400))
    assert hits["bumper"] > hits["stall"]
