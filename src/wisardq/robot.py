"""The one seam between the learning loop and a body: the ``Robot`` protocol and its plain values.

Simulated robots (:mod:`wisardq.sim.robot`), the TCP bridge and physical EV3 adapters all implement
``sense() -> Reading`` and ``act(action) -> Outcome`` (DESIGN §6), so the agent never knows which
body it drives.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

# Action ids, in this order everywhere (Q-table columns, knowledge files, brick controllers).
FORWARD = 0
SPIN_LEFT = 1
SPIN_RIGHT = 2
ACTIONS: tuple[str, ...] = ("forward", "spin_left", "spin_right")

# The ultrasonic sensor reports 255 cm when it hears no echo (EV3 US-DIST-CM).
NO_ECHO_CM = 255.0


@dataclass(frozen=True)
class SonarReading:
    """13 sonar ranges in metres, S0 (+90°, left) .. S6 (ahead) .. S12 (-90°, right)."""

    ranges: np.ndarray


@dataclass(frozen=True)
class EV3Reading:
    """The paper's EV3 (§V): ultrasonic distance in cm (255 = no echo) and two front touch sensors."""

    distance_cm: float
    touch_left: bool
    touch_right: bool


@dataclass(frozen=True)
class PatternReading:
    """A robot file's reading (issue 27; wisardq.sim.file_robot): each sensor's value (metres; a bumper
    0.0 / 1.0) and the pattern the file's encoding makes of them - the file defines both, so the body
    hands the agent its bits."""

    values: np.ndarray
    bits: np.ndarray


Reading = SonarReading | EV3Reading | PatternReading


@dataclass(frozen=True)
class Outcome:
    """What an action did: ``hit`` is a blocked forward move (DESIGN §6); ``moved_m`` and
    ``turned_deg`` are the wheels' odometry of the move (0 when it did not happen)."""

    hit: bool
    moved_m: float = 0.0
    turned_deg: float = 0.0


class Robot(Protocol):
    """Anything the self-learning loop can drive."""

    kind: str  # "sonar13" or "ev3": selects the encoder (Table 1 or Table 4); "file": a robot file's own

    def sense(self) -> Reading: ...

    def act(self, action: int) -> Outcome: ...
