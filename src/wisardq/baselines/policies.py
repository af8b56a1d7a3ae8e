"""Controllers for the robot environments, all behind one small interface (:class:`Policy`).

A policy sees what the paper's robot sees each cycle - the raw reading (``obs``, ranges or
[distance_cm, touch_left, touch_right]) and the Table 1 / Table 4 pattern (``info["bits"]``) - and
learns online from the environment's reward, as the paper's agent does (no separate training). On a
robot file on the general sensor model (kind ``"file"``, ``wisardq/RobotFile-v0``) ``obs`` and
``info["bits"]`` are the file's pattern: the learners and the random policy run there, the reactive
rules (which read the paper bodies' ranges) do not.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from wisardq.config.presets import DEFAULT_PRESET, ROBOTS, SONAR_THRESHOLD_M, preset
from wisardq.encoding import EV3_OBSTACLE_CM
from wisardq.loop.session import make_agent
from wisardq.rl.qlearning import QLearner
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT
from wisardq.sim.robot_file import RobotDef

# Most distinct patterns a tabular learner may meet: Table 1 has 13 free bits (2**13), Table 4 three
# (a robot file's pattern may have more, but a run meets at most one a cycle: 501 in a 500-cycle run).
TABULAR_MAX_STATES = 1 << 13


class Policy:
    """One controller for one run: ``start`` with the first reading, then ``act`` / ``feedback`` per cycle.

    :param kind: ``"sonar13"``, ``"ev3"`` or ``"file"`` (a robot file on the general sensor model).
    :param seed: the run's seed (learners draw from it as the paper's agent does).
    :param robot: the robot file of the run's body (None: the paper's robot of ``kind``).
    """

    name: ClassVar[str] = "policy"
    learns: ClassVar[bool] = False

    def __init__(self, kind: str, seed: int, robot: RobotDef | None = None) -> None:
        self.kind = kind
        self.seed = seed
        self.robot = robot

    def start(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        self.obs, self.info = obs, info

    def act(self) -> int:
        raise NotImplementedError

    def feedback(self, action: int, reward: float, obs: np.ndarray, info: dict[str, Any]) -> None:
        self.obs, self.info = obs, info

    @property
    def n_states(self) -> int | None:
        """States the controller distinguishes (None: it has no discrete states)."""
        return None

    def model_bytes(self) -> int:
        """Bytes of what it learned (0 for fixed rules)."""
        return 0


class RandomPolicy(Policy):
    """Uniform random actions (numpy's generator seeded with the run's seed)."""

    name = "random"

    def __init__(self, kind: str, seed: int, robot: RobotDef | None = None) -> None:
        super().__init__(kind, seed, robot)
        self.rng = np.random.default_rng(seed)

    def act(self) -> int:
        return int(self.rng.integers(3))


class ReactivePolicy(Policy):
    """Braitenberg-style rules on the raw reading: go forward while the way ahead is clear, else turn
    away from the nearer side and keep turning the same way until it is clear.

    sonar13: blocked when a sonar within ±45° of the heading (S3..S9) reads at most ``threshold``
    (Table 1's t, 0.08 m: the same information the bits carry); the nearer side is the one with the
    smaller minimum range (S0..S5 left, S7..S12 right). ev3: a pressed bumper turns away from its side,
    an ultrasonic reading under 30 cm (Table 4's X) turns left; the EV3 has no side ranges. A robot file on
    the general sensor model has no such reading: refused (ValueError).
    """

    name = "reactive"

    def __init__(self, kind: str, seed: int, threshold: float | None = None, robot: RobotDef | None = None) -> None:
        if kind not in ROBOTS:
            raise ValueError(f"the reactive rules read the paper bodies' ranges ({', '.join(ROBOTS)}), not {kind!r}")
        super().__init__(kind, seed, robot)
        self.threshold = float(threshold if threshold is not None else
                               (SONAR_THRESHOLD_M if kind == "sonar13" else EV3_OBSTACLE_CM))  # fmt: skip
        self.turning = -1

    def act(self) -> int:
        o = np.asarray(self.obs, dtype=np.float64)
        if self.kind == "sonar13":
            blocked = bool(np.any(o[3:10] <= self.threshold))
            side = SPIN_RIGHT if o[:6].min() < o[7:].min() else SPIN_LEFT
        else:
            left, right = o[1] > 0.5, o[2] > 0.5
            blocked = bool(left or right or 0.0 <= o[0] < self.threshold)
            side = SPIN_RIGHT if left and not right else SPIN_LEFT
        if not blocked:
            self.turning = -1
            return FORWARD
        if self.turning < 0:
            self.turning = side
        return self.turning


class TabularQPolicy(Policy):
    """The ablation: Q-learning (the robot's default preset's alpha, gamma, epsilon and rewards: the paper's,
    or nav's for a robot file on the general sensor model) where every distinct pattern (Table 1 / 4's 30
    bits, or the file's) is its own state - no AutoWiSARD, so nothing generalises between patterns."""

    name = "tabular-q"
    learns = True

    def __init__(self, kind: str, seed: int, robot: RobotDef | None = None) -> None:
        super().__init__(kind, seed, robot)
        cfg = preset(DEFAULT_PRESET[kind]).with_seed(seed).qlearning
        from dataclasses import replace

        self.q = QLearner(replace(cfg, max_states=TABULAR_MAX_STATES))
        self.index: dict[bytes, int] = {}
        self.key_bytes = 0  # bytes of one packed pattern (4 for the paper's 30 bits)

    def _state(self, bits: np.ndarray) -> int:
        key = np.packbits(np.asarray(bits, dtype=np.uint8)).tobytes()
        self.key_bytes = len(key)
        s = self.index.setdefault(key, len(self.index))
        self.q.ensure_state(s)
        return s

    def start(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        super().start(obs, info)
        self.s = self._state(info["bits"])

    def act(self) -> int:
        return self.q.act(self.s)

    def feedback(self, action: int, reward: float, obs: np.ndarray, info: dict[str, Any]) -> None:
        super().feedback(action, reward, obs, info)
        s2 = self._state(info["bits"])
        self.q.update(self.s, action, reward, s2)
        self.s = s2

    @property
    def n_states(self) -> int:
        return len(self.index)

    def model_bytes(self) -> int:
        # The used Q rows plus one packed pattern key per state (4 bytes for a 30-bit one).
        return int(self.q.table[: self.n_states].nbytes) + self.key_bytes * self.n_states


class SelfLearningPolicy(Policy):
    """The paper's agent (AutoWiSARD + Q-learning) with the robot's default preset (``paper-sim`` /
    ``paper-ev3``; ``nav`` on a robot file's pattern, :data:`~wisardq.config.presets.DEFAULT_PRESET`) on the
    bits: the agent ``wisardq run --robot R`` builds and the same loop (tests/envs check it cycle for cycle)."""

    name = "autowisard-q"
    learns = True

    def __init__(self, kind: str, seed: int, robot: RobotDef | None = None) -> None:
        super().__init__(kind, seed, robot)
        self.agent, _ = make_agent(kind, None, seed, None, robot_def=robot)

    def start(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        super().start(obs, info)
        self.agent.start(info["bits"])

    def act(self) -> int:
        return self.agent.act()

    def feedback(self, action: int, reward: float, obs: np.ndarray, info: dict[str, Any]) -> None:
        super().feedback(action, reward, obs, info)
        r, _, _ = self.agent.feedback(action, bool(info["hit"]), info["bits"])
        if r != reward:  # the agent computes Table 2/5 itself; the env must agree
            raise RuntimeError(f"reward mismatch: agent {r}, environment {reward}")

    @property
    def n_states(self) -> int:
        return self.agent.n_states

    def model_bytes(self) -> int:
        return self.agent.autowisard.memory_bytes() + int(self.agent.q.table[: self.agent.n_states].nbytes)


POLICIES: dict[str, type[Policy]] = {
    p.name: p for p in (SelfLearningPolicy, TabularQPolicy, ReactivePolicy, RandomPolicy)
}
