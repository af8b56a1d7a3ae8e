"""The leader clusterer as a state maker (Hartigan 1975, "Clustering Algorithms", ch. 3, the leader algorithm).

Each state is a *leader*: the first pattern that was farther than ``radius`` bits (Hamming
distance) from every earlier leader. A pattern joins the nearest leader (ties to the lowest index)
when it is within ``radius`` -> "recognized"; leaders never move. Otherwise it founds a new leader
-> "created". At the cap (``max_classes`` leaders) a pattern that would found one joins the nearest
leader instead: "recognized" (nothing is written, leaders never move) and ``cap_events`` += 1.
One pass, no randomness, order dependent, as Hartigan's algorithm is.

The default radius is 2 bits because Table 1 codes every sonar twice (``S <= t`` in one row,
``S > t`` in another): one changed sonar is exactly 2 changed bits, so radius 2 keeps "one sonar
changed" in the old state and makes "two sonars changed" (4 bits) a new one, which is what the
paper-sim AutoWiSARD window does in practice (docs/autowisard.md, "How often each rule fires").

The state is a pattern store (wnn/pattern_store.py): ``leaders`` (max_classes, L) uint8, ``counts``
(patterns each leader has taken, its founding one included) and ``meta`` = [leaders, cap events,
last score], the layout of AutoWiSARD's (autowisard_kernels.META_*). ``last_score`` is L - distance to the
winning leader, in whole bits matched (-1 before any leader). The rules are the compiled kernels
:func:`leader_learn` and :func:`leader_classify`, callable from a fused loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from wisardq.wnn.autowisard_kernels import CREATED, META_CLASSES, META_LAST_SCORE, RECOGNIZED
from wisardq.wnn.mapping import as_bits
from wisardq.wnn.pattern_store import add_pattern, count_cap_event, count_pattern, first_pair_within, nearest_hamming
from wisardq.wnn.state_maker_base import SizeConfig, StateMakerBase, open_saved

# Table 1 codes each sonar twice: one changed sonar = 2 changed bits (module docstring).
DEFAULT_RADIUS = 2


@dataclass(frozen=True)
class LeaderConfig(SizeConfig):
    """What defines a leader clusterer; stored with its state (``to_dict()["config"]``).

    :param radius: the largest Hamming distance, in bits, at which a pattern joins a leader.
    """

    radius: int = DEFAULT_RADIUS

    def __post_init__(self) -> None:
        super().__post_init__()
        r = self.radius
        if isinstance(r, bool) or not isinstance(r, int) or not 0 <= r <= self.input_bits:
            raise ValueError(f"radius must be an integer number of bits in [0, {self.input_bits}], got {r!r}")


@njit(cache=True)
def leader_learn(
    leaders: np.ndarray, counts: np.ndarray, meta: np.ndarray, radius: int, bits: np.ndarray
) -> tuple[int, int]:
    """One leader-algorithm step (module docstring): (state, CREATED or RECOGNIZED)."""
    k = meta[META_CLASSES]
    if k == 0:
        meta[META_LAST_SCORE] = -1
        return add_pattern(leaders, counts, meta, bits), CREATED
    b, d = nearest_hamming(leaders, k, bits)
    meta[META_LAST_SCORE] = bits.shape[0] - d
    if d > radius:
        if k < leaders.shape[0]:
            return add_pattern(leaders, counts, meta, bits), CREATED
        count_cap_event(meta)
    count_pattern(counts, b)
    return b, RECOGNIZED


@njit(cache=True)
def leader_classify(leaders: np.ndarray, meta: np.ndarray, bits: np.ndarray) -> int:
    """The nearest leader, read only (-1 before any leader)."""
    k = meta[META_CLASSES]
    if k == 0:
        return -1
    return nearest_hamming(leaders, k, bits)[0]


@njit(cache=True)
def leader_learn_many(
    leaders: np.ndarray, counts: np.ndarray, meta: np.ndarray, radius: int, patterns: np.ndarray,
    states_out: np.ndarray, events_out: np.ndarray,
) -> None:  # fmt: skip
    for p in range(patterns.shape[0]):
        states_out[p], events_out[p] = leader_learn(leaders, counts, meta, radius, patterns[p])


class LeaderClusterer(StateMakerBase):
    """Hartigan's leader algorithm over bit patterns (module docstring).

    >>> lc = LeaderClusterer(radius=2)
    >>> lc.learn([0] * 30)
    (0, 'created')
    >>> lc.learn([1, 1] + [0] * 28), lc.learn([1, 1, 1] + [0] * 27)
    ((0, 'recognized'), (1, 'created'))
    """

    config: LeaderConfig

    def __init__(self, input_bits: int = 30, *, max_classes: int = 128, radius: int = DEFAULT_RADIUS) -> None:
        super().__init__(LeaderConfig(input_bits=input_bits, max_classes=max_classes, radius=radius))
        self.leaders = np.zeros((max_classes, input_bits), dtype=np.uint8)

    @classmethod
    def from_config(cls, config: LeaderConfig) -> LeaderClusterer:
        return cls(config.input_bits, max_classes=config.max_classes, radius=config.radius)

    def _learn(self, bits: np.ndarray) -> tuple[int, int]:
        return leader_learn(self.leaders, self.counts, self.meta, self.config.radius, bits)

    def _learn_many(self, patterns: np.ndarray, states: np.ndarray, events: np.ndarray) -> None:
        leader_learn_many(self.leaders, self.counts, self.meta, self.config.radius, patterns, states, events)

    def classify(self, bits: np.ndarray | list[int]) -> int:
        """The nearest leader, read only (-1 before any leader)."""
        return int(leader_classify(self.leaders, self.meta, as_bits(bits, self.config.input_bits)))

    def recall(self, bits: np.ndarray | list[int]) -> tuple[int, bool]:
        """(the nearest leader, would :meth:`learn` found a new one: farther than the radius?), read only.

        (-1, True) before any leader; at the cap, True means a pattern that would found one.
        """
        x = as_bits(bits, self.config.input_bits)
        s = int(leader_classify(self.leaders, self.meta, x))
        if s < 0:
            return -1, True
        return s, int(np.count_nonzero(self.leaders[s] != x)) > self.config.radius

    def mental_image(self, state: int) -> np.ndarray:
        """The leader itself, as floats in {0, 1} (what the Figure 9 style plots draw)."""
        self._check_state(state)
        return self.leaders[state].astype(np.float64)

    def memory_bytes(self) -> int:
        """Bytes of the used leaders and their counts."""
        k = self.n_classes
        return int(self.leaders[:k].nbytes + self.counts[:k].nbytes)

    # -- saving ----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """{config, leaders (one list of L bits per state), counts, cap_events}: JSON-ready."""
        return self._saved("leaders", self.leaders)

    @classmethod
    def from_dict(cls, d: object, config: LeaderConfig, source: str = "<state maker>") -> LeaderClusterer:
        """Rebuild a saved clusterer, refusing any dict it could not have written (ValueError naming the key)."""
        ck, top, k = open_saved(d, "leaders", config, source)
        leaders = ck.int_rows(top["leaders"], "leaders", k, config.input_bits, 0, [1] * k).astype(np.uint8)
        i, j = first_pair_within(leaders, k, config.radius)
        if i >= 0:
            raise ck.fail(f"leaders[{j}]", f"more than radius={config.radius} bits from every earlier leader "
                          f"(the algorithm never founds one that close); leaders[{i}] is within it")  # fmt: skip
        out = cls.from_config(config)
        out.leaders[:k] = leaders
        out._restore_counts(ck, top, ck.counts(top["counts"], "counts", k))
        return out
