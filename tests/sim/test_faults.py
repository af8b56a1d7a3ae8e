"""Sensor faults: the agent keeps learning through NaN, inf, negative, huge and no-echo readings."""

import math

import numpy as np
import pytest

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.encoding import encode_ev3, encode_sonar13
from wisardq.robot import FORWARD, EV3Reading, SonarReading
from wisardq.sim.faults import FaultySensors
from wisardq.sim.robot import SimRobot

WORLDS = [("env1", "sonar13", "paper-sim"), ("ev3-arena", "ev3", "paper-ev3")]


@pytest.mark.parametrize(("world", "kind", "preset_name"), WORLDS)
def test_learning_survives_glitching_sensors(world, kind, preset_name):
    first, last, forward = [], [], []
    for seed in range(6):
        robot = FaultySensors(SimRobot(world, kind, seed=seed), rate=0.3, seed=7)
        agent = SelfLearningAgent(preset(preset_name).with_seed(seed))
        cycles = agent.run(robot, 2000)
        assert robot.glitches > 450  # about 30 % of 2001 readings were corrupted
        assert np.all(np.isfinite(agent.q.q_values()))
        hits = np.array([c.hit for c in cycles])
        fwd = np.array([c.action == FORWARD and not c.hit for c in cycles])
        first.append(hits[:500].mean())
        last.append(hits[-500:].mean())
        forward.append(fwd[-500:].mean())
    assert np.mean(last) < np.mean(first)  # it still learns to avoid obstacles ...
    assert np.mean(forward) > 0.5  # ... and still travels


def test_each_glitch_reads_as_far():
    clean = np.full(13, 1.0)
    far = encode_sonar13(clean, 0.08)
    for glitch in (math.nan, math.inf, -1.0, 1e12):
        r = clean.copy()
        r[6] = glitch
        assert np.array_equal(encode_sonar13(r, 0.08), far), glitch
    free = encode_ev3(255.0, False, False)
    for glitch in (math.nan, math.inf, -100.0, 1e14, 255.0):
        assert np.array_equal(encode_ev3(glitch, False, False), free), glitch


def test_faults_are_seeded_and_only_touch_readings():
    a = FaultySensors(SimRobot("env1", seed=3), rate=0.5, seed=11)
    b = FaultySensors(SimRobot("env1", seed=3), rate=0.5, seed=11)
    ra = [a.sense() for _ in range(50)]
    rb = [b.sense() for _ in range(50)]
    assert all(np.array_equal(x.ranges, y.ranges, equal_nan=True) for x, y in zip(ra, rb, strict=True))
    assert isinstance(ra[0], SonarReading) and a.glitches == b.glitches > 10
    e = FaultySensors(SimRobot("ev3-arena", "ev3", seed=3), rate=1.0, seed=1)
    assert isinstance(e.sense(), EV3Reading) and e.glitches == 1
    with pytest.raises(ValueError, match="rate"):
        FaultySensors(SimRobot("env1"), rate=1.5)
