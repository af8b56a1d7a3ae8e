"""Tabular Q-learning whose table grows by one row per state AutoWiSARD invents (seed paper §III.A).

Watkins' update ``Q[s,a] += alpha * (r + gamma * max_a' Q[s',a'] - Q[s,a])`` is computed in one
fixed order - ``target = r + gamma * m; delta = target - q; q = q + alpha * delta`` - in IEEE
double, so the ev3dev and leJOS controllers reproduce the same table bit for bit.

Action choice is epsilon-greedy from the portable generator: one ``random()`` draw every cycle;
when it is below epsilon a second draw ``below(n_actions)`` picks the action, otherwise the greedy
action (ties to the lowest index, so a fresh state tries "forward" first).

Epsilon is the paper's constant (Tables 3 and 6) unless ``epsilon_end`` is set: then it is annealed
linearly from ``epsilon`` to ``epsilon_end`` over the learner's first ``epsilon_cycles`` actions and
stays at ``epsilon_end`` (the schedule of Mnih et al. 2015, "Human-level control through deep
reinforcement learning"), computed as ``end + (start - end) * (1 - steps / cycles)``: three IEEE
operations, so every implementation draws against the same value (:func:`~wisardq.rl.schedule.epsilon_at`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

from wisardq.rl.schedule import epsilon_at
from wisardq.rl.terminal import terminal_update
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
    :param epsilon: exploration rate (Table 3: 0.1 in simulation; Table 6: 0.2 on the EV3); the
        start of the schedule when ``epsilon_end`` is set.
    :param epsilon_end: None (the paper: constant epsilon) or the rate reached after
        ``epsilon_cycles`` actions by a linear anneal (beyond the paper; the ``nav`` presets).
    :param epsilon_cycles: length of the anneal in actions (> 0 when ``epsilon_end`` is set).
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
    epsilon_end: float | None = None
    epsilon_cycles: int = 0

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
        e, n = self.epsilon_end, self.epsilon_cycles
        if e is not None and (isinstance(e, bool) or not isinstance(e, int | float) or not 0.0 <= e <= 1.0):
            raise ValueError(f"epsilon_end must be a number in [0, 1] or None (constant epsilon), got {e!r}")
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"epsilon_cycles must be an integer >= 0, got {n!r}")
        if (e is None) != (n == 0):
            raise ValueError(
                f"an epsilon schedule needs both epsilon_end and epsilon_cycles > 0 (got epsilon_end={e!r}, "
                f"epsilon_cycles={n!r}); leave both unset for the paper's constant epsilon"
            )

    @property
    def scheduled(self) -> bool:
        return self.epsilon_end is not None

    @property
    def epsilon_end_value(self) -> float:
        """The kernels' end rate: epsilon itself when there is no schedule."""
        return self.epsilon if self.epsilon_end is None else float(self.epsilon_end)

    def to_dict(self) -> dict[str, object]:
        d = asdict(self)
        if not self.scheduled:  # the paper's constant epsilon: files stay readable by the brick controllers
            del d["epsilon_end"], d["epsilon_cycles"]
        return d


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
        self.steps = 0  # actions chosen so far in the learner's life (the epsilon schedule's clock)

    def ensure_state(self, s: int) -> None:
        """Grow the table to hold state ``s`` (new rows are zeros)."""
        if not 0 <= s < self.config.max_states:
            raise ValueError(f"state {s} outside the table's capacity {self.config.max_states}")
        self.n_states = max(self.n_states, s + 1)

    @property
    def epsilon(self) -> float:
        """The exploration rate of the next action."""
        c = self.config
        return float(epsilon_at(c.epsilon, c.epsilon_end_value, c.epsilon_cycles, self.steps))

    def act(self, s: int) -> int:
        self._check(s)
        a = int(act(self.table, s, self.epsilon, self.rng.state))
        self.steps += 1
        return a

    def greedy(self, s: int) -> int:
        self._check(s)
        return int(greedy(self.table, s))

    def update(self, s: int, a: int, r: float, s_next: int) -> None:
        self._check(s)
        self._check(s_next)
        if not 0 <= a < self.config.n_actions:
            raise ValueError(f"action must be in [0, {self.config.n_actions}), got {a}")
        update(self.table, s, a, float(r), s_next, self.config.alpha, self.config.gamma)

    def update_terminal(self, s: int, a: int, r: float) -> None:
        """An episode's last step (s, a) ended in a terminal state: the target is r alone (rl/terminal.py)."""
        self._check(s)
        if not 0 <= a < self.config.n_actions:
            raise ValueError(f"action must be in [0, {self.config.n_actions}), got {a}")
        terminal_update(self.table, s, a, float(r), self.config.alpha)

    # -- what the other learners (wisardq.rl.learners) keep between cycles; Q-learning keeps nothing --
    def end_episode(self) -> None:
        """An episode ended, or a new run starts from a new reading (nothing to drop for Q-learning)."""

    def extra_state(self) -> dict[str, object]:
        """What the knowledge file holds beyond the table (SARSA's pending action, traces, a model)."""
        return {}

    def load_extra_state(self, d: dict[str, object], source: str) -> None:
        if d:
            raise ValueError(f"{source}: Q-learning keeps no state beyond its table, got keys {sorted(d)}")

    def q_values(self) -> np.ndarray:
        """The used part of the table, (n_states, n_actions), a copy."""
        return self.table[: self.n_states].copy()

    def _check(self, s: int) -> None:
        if not 0 <= s < self.n_states:
            raise ValueError(f"state must be in [0, {self.n_states}), got {s}")
