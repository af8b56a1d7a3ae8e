"""Sensor fault injection: wrap any robot so its readings glitch like real sensors do.

Real sonars and the EV3 ultrasonic return NaN, infinity, negative or absurd values on bad
echoes, and 255 cm when they hear nothing. :class:`FaultySensors` corrupts a seeded share of the
readings of any :class:`~wisardq.robot.Robot` so robustness can be tested and measured. The agent's
treatment of each fault is the encoder's (``wisardq.encoding``): NaN and negative ranges are "no
echo" (far), +inf and huge values are far, 255 cm is far.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from wisardq.rng import SplitMix64
from wisardq.robot import NO_ECHO_CM, EV3Reading, Outcome, Reading, Robot, SonarReading

# The glitches a sensor can produce, drawn uniformly.
GLITCHES = (math.nan, math.inf, -1.0, 1e12, NO_ECHO_CM / 100.0)


class FaultySensors:
    """A robot whose readings are corrupted with probability ``rate`` each.

    :param robot: the robot to wrap (its actions pass through unchanged).
    :param rate: probability that a reading has a glitch, in [0, 1].
    :param seed: seed of the fault generator (independent of the learners' streams).
    """

    def __init__(self, robot: Robot, rate: float, seed: int = 0) -> None:
        if not 0.0 <= rate <= 1.0:
            raise ValueError(f"rate must be in [0, 1], got {rate}")
        self.robot, self.rate, self.rng = robot, rate, SplitMix64(seed)
        self.kind = robot.kind
        self.glitches = 0

    def act(self, action: int) -> Outcome:
        return self.robot.act(action)

    def sense(self) -> Reading:
        reading = self.robot.sense()
        if self.rng.random() >= self.rate:
            return reading
        self.glitches += 1
        glitch = GLITCHES[self.rng.below(len(GLITCHES))]
        if isinstance(reading, SonarReading):
            ranges = reading.ranges.copy()
            ranges[self.rng.below(ranges.size)] = glitch
            return SonarReading(ranges=ranges)
        assert isinstance(reading, EV3Reading)
        return replace(reading, distance_cm=glitch * 100.0 if math.isfinite(glitch) else glitch)

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.robot.pose  # type: ignore[attr-defined]


def is_finite_table(table: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(table)))
