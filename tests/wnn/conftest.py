"""Shared input for the state-maker tests: the 30-bit Table 1 patterns a simulated robot really senses."""

import numpy as np
import pytest

from wisardq.config.presets import SONAR_THRESHOLD_M
from wisardq.encoding import encode_sonar13
from wisardq.sim.robot import SimRobot


@pytest.fixture(scope="session")
def robot_patterns() -> np.ndarray:
    """2,000 readings of the sonar13 robot in env1 driving random actions (forward 60 %), encoded by Table 1."""
    robot = SimRobot("env1", "sonar13", seed=7)
    actions = np.random.default_rng(7).choice(3, size=2000, p=[0.6, 0.2, 0.2])
    out = np.empty((2000, 30), dtype=np.uint8)
    for i, a in enumerate(actions):
        out[i] = encode_sonar13(robot.sense().ranges, SONAR_THRESHOLD_M)
        robot.act(int(a))
    return out
