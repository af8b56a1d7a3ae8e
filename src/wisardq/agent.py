"""The self-learning agent: the seed paper's Figure 7 loop over any :class:`~wisardq.robot.Robot`.

One cycle::

    a = Q.act(s)                      # epsilon-greedy on the current invented state
    outcome = robot.act(a)            # forward / spin left / spin right; hit = blocked forward
    r = reward(a, last_spin, hit)     # Table 2 or Table 5 (or the intrinsic reward, rl/intrinsic.py)
    s' = AutoWiSARD.learn(encode(robot.sense()))
    Q.update(s, a, r, s'); s = s'

The first reading is learned before the first cycle, so a run of C cycles senses C + 1 times.
The loop is written on bit patterns (:meth:`start`, :meth:`act`, :meth:`feedback`) so the same
code drives a simulated robot, a physical one, or a conformance vector.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wisardq.config.presets import AgentConfig
from wisardq.encoding import encode_ev3, encode_sonar13
from wisardq.rl.intrinsic import IntrinsicState
from wisardq.rl.learners import make_learner
from wisardq.rl.rewards import NO_SPIN, next_last_spin, reward
from wisardq.robot import FORWARD, EV3Reading, PatternReading, Reading, Robot, SonarReading
from wisardq.wnn.autowisard import AutoWiSARD
from wisardq.wnn.autowisard_kernels import EVENT_NAMES
from wisardq.wnn.state_makers import AUTOWISARD_MAKERS, make_state_maker
from wisardq.wnn.state_makers import max_score as best_possible_score

EVENT_CODES = {name: i for i, name in enumerate(EVENT_NAMES)}


@dataclass(frozen=True)
class Cycle:
    """What happened in one cycle of the loop."""

    state: int
    action: int
    hit: bool
    moved_m: float
    reward: float
    next_state: int
    event: str  # what AutoWiSARD did with the new reading


class SelfLearningAgent:
    """AutoWiSARD + Q-learning, knowing nothing at the start (seed paper §III.C).

    :param config: encoder, AutoWiSARD, Q-learning and reward settings (see :mod:`wisardq.config.presets`).
    """

    def __init__(self, config: AgentConfig) -> None:
        self.config = config
        # the pairing (issue 16): any state maker with any learner; the paper's is AutoWiSARD + Q-learning
        self.states = make_state_maker(config.state_maker, config.autowisard, config.state_options)
        self.q = make_learner(config.learner, config.qlearning, config.learner_options)
        self.reward_table = config.rewards.as_array()
        # --reward intrinsic: the reward's weights and what it remembers (odometry, place counts)
        self.intrinsic_weights = config.intrinsic.as_array()
        self.intrinsic = IntrinsicState.fresh(config.intrinsic.slots) if config.reward == "intrinsic" else None
        self.last_spin = NO_SPIN
        self.state = -1
        self.events = np.zeros(3, dtype=np.int64)

    # -- the loop on bit patterns -------------------------------------------------------------
    def start(self, bits: np.ndarray) -> tuple[int, str]:
        """Learn the first pattern; the loop can then :meth:`act`."""
        return self._learn(bits)

    def act(self) -> int:
        if self.state < 0:
            raise RuntimeError("call start() (or run()) with a first reading before act()")
        return self.q.act(self.state)

    def feedback(
        self, action: int, hit: bool, next_bits: np.ndarray, moved_m: float = 0.0, turned_deg: float = 0.0
    ) -> tuple[float, int, str]:
        """Reward the action, learn the new pattern, update Q: (reward, next state, event).

        ``moved_m`` and ``turned_deg`` are the move's odometry; only the intrinsic reward uses them.
        """
        blocked = bool(hit and action == FORWARD)
        r = float(reward(self.reward_table, action, self.last_spin, blocked))
        self.last_spin = int(next_last_spin(action, self.last_spin))
        s = self.state
        s_next, event = self._learn(next_bits)
        if self.intrinsic is not None:
            r = self.intrinsic.step_reward(self.intrinsic_weights, action, blocked, moved_m, turned_deg,
                                           self.states.last_score, self.max_score)  # fmt: skip
        self.q.update(s, action, r, s_next)
        return r, s_next, event

    def _learn(self, bits: np.ndarray) -> tuple[int, str]:
        s, event = self.states.learn(bits)
        self.q.ensure_state(s)
        self.events[EVENT_CODES[event]] += 1
        self.state = s
        return s, event

    # -- the loop on a robot ------------------------------------------------------------------
    def encode(self, reading: Reading) -> np.ndarray:
        enc = self.config.encoder
        if isinstance(reading, SonarReading):
            if enc.kind != "sonar13":
                raise ValueError(f"a sonar13 reading reached an agent configured for {enc.kind!r}")
            return encode_sonar13(reading.ranges, enc.threshold)
        if isinstance(reading, EV3Reading):
            if enc.kind != "ev3":
                raise ValueError(f"an ev3 reading reached an agent configured for {enc.kind!r}")
            return encode_ev3(reading.distance_cm, reading.touch_left, reading.touch_right, enc.threshold)
        if isinstance(reading, PatternReading):
            if enc.kind != "file":
                raise ValueError(f"a robot file's reading reached an agent configured for {enc.kind!r}")
            return reading.bits  # the robot file's encoding made it (wisardq.sim.file_robot)
        raise TypeError(f"unknown reading type {type(reading).__name__}")

    def cycle(self, robot: Robot) -> Cycle:
        """One Figure 7 cycle on a robot (call :meth:`start` with its first reading before)."""
        s = self.state
        a = self.act()
        outcome = robot.act(a)
        bits = self.encode(robot.sense())
        r, s_next, event = self.feedback(a, outcome.hit, bits, outcome.moved_m, outcome.turned_deg)
        return Cycle(s, a, bool(outcome.hit), float(outcome.moved_m), r, s_next, event)

    def run(self, robot: Robot, cycles: int, on_cycle: Callable[[int, Cycle], None] | None = None) -> list[Cycle]:
        """Run ``cycles`` cycles; starts from the robot's current reading if not started yet."""
        if cycles < 0:
            raise ValueError(f"cycles must be >= 0, got {cycles}")
        if self.state < 0:
            self.start(self.encode(robot.sense()))
        out = []
        for i in range(cycles):
            c = self.cycle(robot)
            out.append(c)
            if on_cycle is not None:
                on_cycle(i, c)
        return out

    @property
    def n_states(self) -> int:
        return self.states.n_classes

    @property
    def autowisard(self) -> AutoWiSARD:
        """The state maker when it is an AutoWiSARD (``autowisard``, ``cluswisard``)."""
        if not isinstance(self.states, AutoWiSARD):
            raise TypeError(f"the state maker {self.config.state_maker!r} is not an AutoWiSARD")
        return self.states

    @property
    def max_score(self) -> int:
        """The best score a reading can get (:func:`~wisardq.wnn.state_makers.max_score`)."""
        return best_possible_score(self.states, self.config.autowisard.input_bits)

    @property
    def fused(self) -> bool:
        """True when the fused rollout runs this pairing (loop/rollout.py); the others run cycle by cycle."""
        return self.config.state_maker in AUTOWISARD_MAKERS and self.config.learner == "q"

    def event_counts(self) -> dict[str, int]:
        return {name: int(self.events[i]) for i, name in enumerate(EVENT_NAMES)}
