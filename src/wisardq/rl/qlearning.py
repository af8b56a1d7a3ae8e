"""Tabular Q-learning whose table grows by one row per state AutoWiSARD invents (seed paper §III.A).

Watkins' update ``Q[s,a] += alpha * (r + gamma * max_a' Q[s',a'] - Q[s,a])`` is computed in one
fixed order - ``target = r + gamma * m; delta = target - q; q = q + alpha * delta`` - in IEEE
double, so the ev3dev and leJOS controllers reproduce the same table bit for bit.

Action choice is epsilon-greedy from the portable generator: one ``random()`` draw every cycle;
when it is below epsilon a second draw ``below(n_actions)`` picks the action, otherwise the greedy
action (ties to the lowest index, so a fresh state tries "forward" first).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

from wisardq.rng import SplitMix64, check_seed, derive_seed, next_below, next_float
from wisardq.robot import ACTIONS

QLEARNING_STREAM = 2


@njit(cache=True, inline="always")
def greedy(table: np.ndarray, s: int) -> int:
    best = 0
    for a in range(1, table.shape[1]):
        if table[s, a] > table[s, best]:
            best = a
    return best


@njit(cache=True, inline="always")
def act(table: np.ndarray, s: int, epsilon: float, rng: np.ndarray) -> int:
    if next_float(rng) < epsilon:
        return next_below(rng, table.shape[1])
    return greedy(table, s)


@njit(cache=True, inline="always")
def update(table: np.ndarray, s: int, a: int, r: float, s_next: int, alpha: float, gamma: float) -> None:
    m = table[s_next, 0]
    for b in range(1, table.shape[1]):
        if table[s_next, b] > m:
            m = table[s_next, b]
    target = r + gamma * m
    delta = target - table[s, a]
    table[s, a] = table[s, a] + alpha * delta


@dataclass(frozen=True)
class QConfig:
    """Q-learning parameters.

    :param alpha: learning rate (Tables 3 and 6: 0.1).
    :param gamma: discount factor (Tables 3 and 6: 0.9).
    :param epsilon: exploration rate (Table 3: 0.1 in simulation; Table 6: 0.2 on the EV3).
    :param n_actions: number of actions (3: forward, spin left, spin right).
    :param max_states: rows preallocated; matches the AutoWiSARD class cap.
    :param seed: seed of the epsilon-greedy draws (sub-stream 2).
    """

    alpha: float = 0.1
    gamma: float = 0.9
    epsilon: float = 0.1
    n_actions: int = 3
    max_states: int = 128
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("alpha", "gamma", "epsilon"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be a number in [0, 1], got {v!r}")
        for name in ("n_actions", "max_states"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        check_seed(self.seed)

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


class QLearner:
    """A Q-table that grows one row per new state; epsilon-greedy from the portable generator."""

    def __init__(self, config: QConfig | None = None, actions: tuple[str, ...] = ACTIONS) -> None:
        self.config = config or QConfig()
        if len(actions) != self.config.n_actions:
            raise ValueError(f"{len(actions)} action names for n_actions={self.config.n_actions}")
        self.actions = tuple(actions)
        self.rng = SplitMix64(derive_seed(self.config.seed, QLEARNING_STREAM))
        self.table = np.zeros((self.config.max_states, self.config.n_actions), dtype=np.float64)
        self.n_states = 0

    def ensure_state(self, s: int) -> None:
        """Grow the table to hold state ``s`` (new rows are zeros)."""
        if not 0 <= s < self.config.max_states:
            raise ValueError(f"state {s} outside the table's capacity {self.config.max_states}")
        self.n_states = max(self.n_states, s + 1)

    def act(self, s: int) -> int:
        self._check(s)
        return int(act(self.table, s, self.config.epsilon, self.rng.state))

    def greedy(self, s: int) -> int:
        self._check(s)
        return int(greedy(self.table, s))

    def update(self, s: int, a: int, r: float, s_next: int) -> None:
        self._check(s)
        self._check(s_next)
        if not 0 <= a < self.config.n_actions:
            raise ValueError(f"action must be in [0, {self.config.n_actions}), got {a}")
        update(self.table, s, a, float(r), s_next, self.config.alpha, self.config.gamma)

    def q_values(self) -> np.ndarray:
        """The used part of the table, (n_states, n_actions), a copy."""
        return self.table[: self.n_states].copy()

    def _check(self, s: int) -> None:
        if not 0 <= s < self.n_states:
            raise ValueError(f"state must be in [0, {self.n_states}), got {s}")
