"""The fused rollout of robot files (issue 27; wisardq.loop.file_rollout) gives the cycle-by-cycle run
(loop/stepwise.py) bit for bit: records, knowledge, the noise generator and the last reading."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import for_pattern, preset
from wisardq.loop.file_rollout import FileSensorArrays, run_file_batch
from wisardq.loop.rollout import RECORDS, AgentArrays
from wisardq.loop.session import Session, make_body, resolve_world
from wisardq.loop.stepwise import run_stepwise
from wisardq.robot import FORWARD
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot_file import NoiseDef, RobotDef, load_robot, robot_from_dict


def bumper_bot() -> RobotDef:
    """The EV3's sensors on a threshold encoding, noisy, with the bumper hit rule."""
    return robot_from_dict({
        "robot": "bumper-bot", "radius_m": 0.085, "step_m": 0.03, "spin_deg": 45,
        "sensors": [{"kind": "ultrasonic", "angle_deg": 0, "range_m": 2.55, "beam_deg": 20},
                    {"kind": "sonar", "angle_deg": 60, "range_m": 1.0, "beam_deg": 15},
                    {"kind": "touch", "angle_deg": 32.5, "range_m": 0.03, "beam_deg": 55},
                    {"kind": "touch", "angle_deg": -32.5, "range_m": 0.03, "beam_deg": 55}],
        "encoding": {"kind": "thermometer", "levels": 6},
        "noise": {"sigma_m": 0.01, "dropout": 0.05, "stale": 0.1},
        "hit": "bumper",
    })  # fmt: skip


def pair(robot: RobotDef, base: str, seeds: list[int], world: str, reward: str = "table", **aw):
    cfg = dataclasses.replace(for_pattern(preset(base), robot.pattern_bits), reward=reward)
    if aw:  # AutoWiSARD settings on top, the Q table sized to the class cap
        cfg = dataclasses.replace(cfg, autowisard=dataclasses.replace(cfg.autowisard, **aw),
                                  qlearning=dataclasses.replace(cfg.qlearning, max_states=aw.get("max_classes",
                                                                cfg.qlearning.max_states)))  # fmt: skip
    w = resolve_world(world)
    agents = [SelfLearningAgent(cfg.with_seed(s)) for s in seeds]
    robots = [make_body(w, "file", s, None, base, robot) for s in seeds]
    return w, agents, robots


@pytest.mark.parametrize(("name", "base", "world", "reward"), [
    ("sonar13-fine", "nav", "env1", "table"),
    ("sonar13-fine", "paper-sim", "env2", "intrinsic"),
    ("bumper-bot", "nav-ev3", "ev3-arena", "table"),
    ("bumper-bot", "nav-ev3", "ev3-arena", "intrinsic"),  # a bumped forward is made: the odometry counts it
])  # fmt: skip
def test_the_fused_file_rollout_equals_the_stepwise_path(name, base, world, reward):
    robot = bumper_bot() if name == "bumper-bot" else load_robot(name)
    seeds = [3, 4, 5]
    w, fa, fr = pair(robot, base, seeds, world, reward)
    _, sa, sr = pair(robot, base, seeds, world, reward)
    assert all(isinstance(r, FileRobot) for r in fr + sr)
    arrays, sensors = AgentArrays.stack(fa, fr), FileSensorArrays.stack(fr)
    fused = [run_file_batch(w.index, arrays, sensors, n) for n in (1, 400, 800)]  # chunks go on where they end
    arrays.unstack(fa, fr)
    sensors.unstack(fr)
    step = [run_stepwise(sa, sr, n) for n in (1, 400, 800)]
    for f, s in zip(fused, step, strict=True):
        for field in RECORDS:
            assert np.array_equal(getattr(f, field), getattr(s, field)), field
    assert sum(int(s.hits.sum()) for s in step) > 0
    for a, b, x, y in zip(fa, sa, fr, sr, strict=True):
        assert knowledge.to_dict(a) == knowledge.to_dict(b)
        assert x.pose == y.pose and x.sensor_state() == y.sensor_state()


@pytest.mark.parametrize(("at_cap", "bleaching"), [("train", False), ("recognize", False), ("train", True)])
def test_the_class_cap_rule_and_bleaching_run_fused_as_stepwise(at_cap, bleaching):
    robot, seeds = load_robot("sonar13-fine"), [1, 2]
    aw = {"tuple_size": 8, "w_min": 0.77, "w_max": 0.9, "max_classes": 24, "at_cap": at_cap, "bleaching": bleaching}
    w, fa, fr = pair(robot, "nav", seeds, "env1", **aw)
    _, sa, sr = pair(robot, "nav", seeds, "env1", **aw)
    fused = run_file_batch(w.index, (arrays := AgentArrays.stack(fa, fr)), FileSensorArrays.stack(fr), 1500)
    arrays.unstack(fa, fr)
    step = run_stepwise(sa, sr, 1500)
    for field in RECORDS:
        assert np.array_equal(getattr(fused, field), getattr(step, field)), field
    assert all(a.autowisard.cap_events > 0 for a in fa)  # the cap was reached, so the rule ran
    for a, b in zip(fa, sa, strict=True):
        assert knowledge.to_dict(a) == knowledge.to_dict(b)


def test_a_batch_of_one_equals_a_batch_of_three():
    robot = load_robot("sonar13-fine")
    w, one_a, one_r = pair(robot, "nav", [7], "env1")
    _, three_a, three_r = pair(robot, "nav", [6, 7, 8], "env1")
    one = run_file_batch(w.index, AgentArrays.stack(one_a, one_r), FileSensorArrays.stack(one_r), 500)
    three = run_file_batch(w.index, AgentArrays.stack(three_a, three_r), FileSensorArrays.stack(three_r), 500)
    for field in RECORDS:
        assert np.array_equal(getattr(one, field)[0], getattr(three, field)[1]), field


def test_a_session_of_a_robot_file_runs_fused_with_any_hit_rule_and_reward():
    w = resolve_world("ev3-arena")
    fine = Session.start(resolve_world("env1"), "file", 10, [1, 2], preset_name="nav",
                         robot_def=load_robot("sonar13-fine"))  # fmt: skip
    assert fine.arrays is not None and fine.file_sensors is not None
    cfg = dataclasses.replace(for_pattern(preset("nav-ev3"), bumper_bot().pattern_bits), reward="intrinsic")
    bumped = Session.start(w, "file", 10, [1], config=cfg, robot_def=bumper_bot())
    assert bumped.arrays is not None and bumped.file_sensors is not None
    quiet = dataclasses.replace(bumper_bot(), noise=NoiseDef(), hit="stall")
    stalled = Session.start(w, "file", 10, [1], config=cfg, robot_def=quiet)
    assert stalled.arrays is not None


def test_a_bumped_forward_moves_the_intrinsic_odometry_fused_as_stepwise():
    """Under the bumper rule a forward that presses the bumper is still made: the fused odometry must move."""
    robot = bumper_bot()
    w, fa, fr = pair(robot, "nav-ev3", [3], "ev3-arena", "intrinsic")
    _, sa, sr = pair(robot, "nav-ev3", [3], "ev3-arena", "intrinsic")
    arrays = AgentArrays.stack(fa, fr)
    fused = run_file_batch(w.index, arrays, FileSensorArrays.stack(fr), 3000)
    arrays.unstack(fa, fr)
    step = run_stepwise(sa, sr, 3000)
    moved = np.any(fused.poses[0, 1:] != fused.poses[0, :-1], axis=1)
    assert (fused.hits[0].astype(bool) & (fused.actions[0] == FORWARD) & moved).any()  # the case happened
    assert np.array_equal(fa[0].intrinsic.odometry, sa[0].intrinsic.odometry)
    assert np.array_equal(fused.rewards, step.rewards)
