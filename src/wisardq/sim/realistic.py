"""A `realistic` EV3 body: the simulated ev3 with the imperfections of the real robot (issue 14).

The ideal simulator's ev3 reads exact distances, moves exactly 3 cm and spins exactly 45°, and
its reading always shows the world after the move. On a brick none of that holds. :class:`RealisticEV3`
wraps a :class:`~wisardq.sim.robot.SimRobot` of kind ``ev3`` and adds, each drawn from its own
seeded generator (independent of the learners' streams):

- sensor noise: the ultrasonic distance plus Gaussian noise of ``noise_cm`` (an echo stays in
  [0, 255) cm);
- no-echo dropouts: with probability ``dropout`` a reading hears nothing (255 cm, the EV3's no-echo);
- wheel slip: every move achieves a uniform share in [1 - ``slip``, 1] of its step or spin;
- cycle latency: with probability ``latency`` the reading is the previous cycle's (the sensor had
  not refreshed when the controller read it; the EV3 ultrasonic updates every few tens of ms).

The numbers are assumptions for a measurement, not measured on a robot; the hit rule is the ideal
body's (conformance/ev3-body.json: a blocked forward move). ``benchmarks/ev3_realistic.py``
measures how knowledge learned on the ideal body holds up on this one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from wisardq.rng import SplitMix64
from wisardq.robot import FORWARD, NO_ECHO_CM, SPIN_LEFT, SPIN_RIGHT, EV3Reading, Outcome
from wisardq.sim.robot import NO_FAN, SimRobot, move_kernel


@dataclass(frozen=True)
class RealisticParams:
    """How far the body is from the ideal one (defaults: a plausible EV3 on a table, assumed)."""

    noise_cm: float = 1.0
    dropout: float = 0.05
    slip: float = 0.15
    latency: float = 0.1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.noise_cm) and self.noise_cm >= 0):
            raise ValueError(f"noise_cm must be a finite number >= 0, got {self.noise_cm!r}")
        for name in ("dropout", "slip", "latency"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {v!r}")


class RealisticEV3:
    """An ev3 :class:`SimRobot` read and moved as a real one would be (see the module docstring).

    :param robot: the simulated ev3 to wrap (its pose is moved by this wrapper).
    :param params: the imperfections; :class:`RealisticParams` () for the defaults.
    :param seed: seed of the imperfections' generator.
    """

    def __init__(self, robot: SimRobot, params: RealisticParams | None = None, seed: int = 0) -> None:
        if robot.kind != "ev3":
            raise ValueError(f"the realistic body is an ev3 body, got a {robot.kind} robot")
        self.robot = robot
        self.kind = robot.kind
        self.params = params or RealisticParams()
        self.rng = SplitMix64(seed)
        self._last: EV3Reading | None = None

    def _gauss(self) -> float:
        # Box-Muller on the portable generator: the same numbers everywhere for a seed
        u1 = 1.0 - self.rng.random()  # (0, 1]
        u2 = self.rng.random()
        return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)

    def sense(self) -> EV3Reading:
        p = self.params
        if self._last is not None and self.rng.random() < p.latency:
            return self._last  # not refreshed yet: the previous cycle's reading
        reading = self.robot.sense()
        assert isinstance(reading, EV3Reading)
        d = reading.distance_cm
        if self.rng.random() < p.dropout:
            d = NO_ECHO_CM
        elif d < NO_ECHO_CM and p.noise_cm > 0:
            d = min(max(d + p.noise_cm * self._gauss(), 0.0), NO_ECHO_CM - 0.01)
        self._last = replace(reading, distance_cm=d)
        return self._last

    def act(self, action: int) -> Outcome:
        if action not in (0, 1, 2):
            return self.robot.act(action)  # the ideal body's refusal of a bad action
        share = 1.0 - self.params.slip * self.rng.random()
        r = self.robot
        step, spin = r.step_m * share, r.spin_deg * share
        hit = bool(move_kernel(r.world.index, r.pose_array, int(action), step, spin, r.radius_m, NO_FAN))
        turned = spin if action == SPIN_LEFT else -spin if action == SPIN_RIGHT else 0.0
        return Outcome(hit=hit, moved_m=step if action == FORWARD and not hit else 0.0, turned_deg=turned)

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.robot.pose
