"""Reward presets: the seed paper's Table 2 (simulation) and Table 5 (EV3).

A reward depends on the action, whether a forward move hit something, and the previous spin:
"spin in the same direction" means the same direction as the most recent spin (however many
forward moves came between); the very first spin of a run counts as "same" because there is no
previous direction to reverse.

Table 5 lost its action names in the published text; we read its four values in Table 2's row
order (hit, forward, same spin, opposite spin) - the only order in which a hit is punished and a
free forward move rewarded most, as §V describes (docs/rewards.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numba import njit

from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT

NO_SPIN = -1  # last_spin before the first spin of a run

# Index of each value in a reward vector (the kernels take a float64 array of 4).
HIT, FORWARD_OK, SPIN_SAME, SPIN_OPPOSITE = 0, 1, 2, 3


@dataclass(frozen=True)
class RewardTable:
    """Rewards for the four outcomes of a cycle."""

    hit: float
    forward: float
    spin_same: float
    spin_opposite: float

    def as_array(self) -> np.ndarray:
        return np.array([self.hit, self.forward, self.spin_same, self.spin_opposite], dtype=np.float64)

    def to_dict(self) -> dict[str, float]:
        return {
            "hit": self.hit,
            "forward": self.forward,
            "spin_same": self.spin_same,
            "spin_opposite": self.spin_opposite,
        }

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> RewardTable:
        """The table of a plain mapping with exactly the four keys of :meth:`to_dict`, each a finite number
        (what a user passes as ``gymnasium.make(..., rewards={...})``)."""
        if not isinstance(values, Mapping):
            raise ValueError(f"rewards must be a RewardTable or a mapping of {', '.join(REWARD_KEYS)}, got {values!r}")
        missing, unknown = set(REWARD_KEYS) - set(values), set(values) - set(REWARD_KEYS)
        if missing or unknown:
            raise ValueError(f"rewards needs exactly the keys {', '.join(REWARD_KEYS)}"
                             + (f"; missing {', '.join(sorted(missing))}" if missing else "")
                             + (f"; unknown {', '.join(sorted(map(str, unknown)))}" if unknown else ""))  # fmt: skip
        for key in REWARD_KEYS:
            v = values[key]
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"rewards.{key} must be a finite number, got {v!r}")
        return cls(*(float(values[k]) for k in REWARD_KEYS))  # type: ignore[arg-type]


REWARD_KEYS = ("hit", "forward", "spin_same", "spin_opposite")  # RewardTable's fields, in its order


# Table 2: "Move forward and hit obstacle -0.7; ... did not hit 1; spin same -0.1; spin opposite -0.3".
TABLE2_SIM = RewardTable(hit=-0.7, forward=1.0, spin_same=-0.1, spin_opposite=-0.3)
# Table 5: -3.0, 3.0, 0.5, 0.05 read in Table 2's row order (see module docstring).
TABLE5_EV3 = RewardTable(hit=-3.0, forward=3.0, spin_same=0.5, spin_opposite=0.05)


@njit(cache=True, inline="always")
def reward(table: np.ndarray, action: int, last_spin: int, hit: bool) -> float:
    """The reward of one cycle (Tables 2 and 5)."""
    if action == FORWARD:
        return table[HIT] if hit else table[FORWARD_OK]
    if last_spin == NO_SPIN or last_spin == action:  # noqa: SIM109 - numba cannot type a tuple "in" of mixed types
        return table[SPIN_SAME]
    return table[SPIN_OPPOSITE]


@njit(cache=True, inline="always")
def next_last_spin(action: int, last_spin: int) -> int:
    """The spin direction remembered after ``action`` (forward moves keep the previous one)."""
    if action == SPIN_LEFT or action == SPIN_RIGHT:  # noqa: SIM109
        return action
    return last_spin
