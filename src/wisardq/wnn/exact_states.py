"""Exact states: one state per distinct pattern, the tabular baseline as a state maker.

A pattern seen for the first time becomes a new state -> "created"; a repeat is its state ->
"recognized" (last_score = L). Nothing generalises: this is what Q-learning over raw patterns
(a lookup table) sees, and what the ``nav`` preset's AutoWiSARD window amounts to on Table 1
patterns (docs/autowisard.md, "How often each rule fires"). At the cap (``max_classes`` states) a
new pattern joins the nearest state by Hamming distance (ties to the lowest index): "recognized"
(nothing is stored) and ``cap_events`` += 1. No randomness.

The state is a pattern store (wnn/pattern_store.py: ``patterns`` (max_classes, L) uint8,
``counts``, ``meta``) plus ``slots``, an open-addressing hash table with linear probing, a power
of two >= 2 * max_classes entries (load <= 1/2), each -1 (empty) or the state whose pattern
hashed there. The hash folds the pattern, 62 bits at a time, through SplitMix64's mixer
(:func:`pattern_hash`); a probe compares the stored pattern bit for bit, so the hash decides only
speed, never which state a pattern gets (states are numbered in creation order). The table is not
saved: :meth:`ExactStates.from_dict` rebuilds it by inserting the saved patterns in order.
``last_score`` is L - the Hamming distance to the winning state (L for a repeat; for a new pattern
the distance to the nearest existing state; -1 before any state).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from wisardq.rng import GOLDEN, mix64
from wisardq.wnn.autowisard_kernels import CREATED, META_CLASSES, META_LAST_SCORE, RECOGNIZED
from wisardq.wnn.mapping import as_bits
from wisardq.wnn.pattern_store import add_pattern, count_cap_event, count_pattern, nearest_hamming
from wisardq.wnn.state_maker_base import SizeConfig, StateMakerBase, open_saved

EMPTY = -1
CHUNK_BITS = 62  # bits folded into the hash per mixing round (a non-negative int64)


def table_size(max_classes: int) -> int:
    """The hash table's entries: the smallest power of two >= 2 * max_classes."""
    return 1 << (2 * max_classes - 1).bit_length()


@dataclass(frozen=True)
class ExactConfig(SizeConfig):
    """What defines exact states (only their sizes); stored with their state (``to_dict()["config"]``)."""


@njit(cache=True, inline="always")
def pattern_hash(bits: np.ndarray) -> np.uint64:
    """h = mix64((h ^ chunk) + GOLDEN) over the pattern's 62-bit chunks (bit i of a chunk = bits[62 q + i])."""
    h = np.uint64(0)
    chunk = 0
    n = 0
    for i in range(bits.shape[0]):
        if bits[i] != 0:
            chunk |= 1 << n
        n += 1
        if n == CHUNK_BITS or i == bits.shape[0] - 1:
            h = mix64((h ^ np.uint64(chunk)) + GOLDEN)
            chunk = 0
            n = 0
    return h


@njit(cache=True, inline="always")
def find_slot(patterns: np.ndarray, slots: np.ndarray, bits: np.ndarray) -> int:
    """The slot holding ``bits``' state, or the empty slot where it belongs (linear probing)."""
    mask = np.uint64(slots.shape[0] - 1)
    i = np.int64(pattern_hash(bits) & mask)
    while True:
        s = slots[i]
        if s == EMPTY:
            return i
        same = True
        for b in range(bits.shape[0]):
            if patterns[s, b] != bits[b]:
                same = False
                break
        if same:
            return i
        i = (i + 1) & (slots.shape[0] - 1)


@njit(cache=True)
def exact_learn(
    patterns: np.ndarray, counts: np.ndarray, slots: np.ndarray, meta: np.ndarray, bits: np.ndarray
) -> tuple[int, int]:
    """One step (module docstring): (state, CREATED or RECOGNIZED)."""
    i = find_slot(patterns, slots, bits)
    s = slots[i]
    if s != EMPTY:
        meta[META_LAST_SCORE] = bits.shape[0]
        count_pattern(counts, s)
        return s, RECOGNIZED
    k = meta[META_CLASSES]
    b = 0
    if k == 0:
        meta[META_LAST_SCORE] = -1
    else:
        b, d = nearest_hamming(patterns, k, bits)
        meta[META_LAST_SCORE] = bits.shape[0] - d
    if k < patterns.shape[0]:
        slots[i] = k
        return add_pattern(patterns, counts, meta, bits), CREATED
    count_cap_event(meta)
    count_pattern(counts, b)
    return b, RECOGNIZED


@njit(cache=True)
def exact_classify(patterns: np.ndarray, slots: np.ndarray, meta: np.ndarray, bits: np.ndarray) -> int:
    """The pattern's state, or the nearest one (Hamming) for an unseen pattern; read only; -1 before any state."""
    k = meta[META_CLASSES]
    if k == 0:
        return -1
    s = slots[find_slot(patterns, slots, bits)]
    if s != EMPTY:
        return s
    return nearest_hamming(patterns, k, bits)[0]


@njit(cache=True)
def exact_learn_many(
    patterns: np.ndarray, counts: np.ndarray, slots: np.ndarray, meta: np.ndarray, rows: np.ndarray,
    states_out: np.ndarray, events_out: np.ndarray,
) -> None:  # fmt: skip
    for p in range(rows.shape[0]):
        states_out[p], events_out[p] = exact_learn(patterns, counts, slots, meta, rows[p])


@njit(cache=True)
def rebuild_slots(patterns: np.ndarray, k: int, slots: np.ndarray) -> None:
    """Insert rows 0..k-1 of ``patterns`` into an empty table in order (restoring saved states)."""
    slots[:] = EMPTY
    for c in range(k):
        slots[find_slot(patterns, slots, patterns[c])] = c


class ExactStates(StateMakerBase):
    """One state per distinct pattern (module docstring).

    >>> ex = ExactStates()
    >>> ex.learn([0] * 30), ex.learn([1] + [0] * 29), ex.learn([0] * 30)
    ((0, 'created'), (1, 'created'), (0, 'recognized'))
    """

    config: ExactConfig

    def __init__(self, input_bits: int = 30, *, max_classes: int = 128) -> None:
        super().__init__(ExactConfig(input_bits=input_bits, max_classes=max_classes))
        self.patterns = np.zeros((max_classes, input_bits), dtype=np.uint8)
        self.slots = np.full(table_size(max_classes), EMPTY, dtype=np.int64)

    @classmethod
    def from_config(cls, config: ExactConfig) -> ExactStates:
        return cls(config.input_bits, max_classes=config.max_classes)

    def _learn(self, bits: np.ndarray) -> tuple[int, int]:
        return exact_learn(self.patterns, self.counts, self.slots, self.meta, bits)

    def _learn_many(self, patterns: np.ndarray, states: np.ndarray, events: np.ndarray) -> None:
        exact_learn_many(self.patterns, self.counts, self.slots, self.meta, patterns, states, events)

    def classify(self, bits: np.ndarray | list[int]) -> int:
        """The pattern's state, or the nearest (Hamming) for an unseen one; read only; -1 before any state."""
        x = as_bits(bits, self.config.input_bits)
        return int(exact_classify(self.patterns, self.slots, self.meta, x))

    def recall(self, bits: np.ndarray | list[int]) -> tuple[int, bool]:
        """(:meth:`classify`'s state, is the pattern one never seen?), read only; (-1, True) before any state."""
        x = as_bits(bits, self.config.input_bits)
        s = int(exact_classify(self.patterns, self.slots, self.meta, x))
        if s < 0:
            return -1, True
        return s, not np.array_equal(self.patterns[s], x)

    def mental_image(self, state: int) -> np.ndarray:
        """The state's pattern, as floats in {0, 1} (what the Figure 9 style plots draw)."""
        self._check_state(state)
        return self.patterns[state].astype(np.float64)

    def memory_bytes(self) -> int:
        """Bytes of the used patterns and counts plus the whole hash table (preallocated for the cap)."""
        k = self.n_classes
        return int(self.patterns[:k].nbytes + self.counts[:k].nbytes + self.slots.nbytes)

    # -- saving ----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """{config, patterns (one list of L bits per state), counts, cap_events}: JSON-ready."""
        return self._saved("patterns", self.patterns)

    @classmethod
    def from_dict(cls, d: object, config: ExactConfig, source: str = "<state maker>") -> ExactStates:
        """Rebuild saved exact states, refusing any dict they could not have written (ValueError naming the key)."""
        ck, top, k = open_saved(d, "patterns", config, source)
        patterns = ck.int_rows(top["patterns"], "patterns", k, config.input_bits, 0, [1] * k).astype(np.uint8)
        first: dict[bytes, int] = {}
        for j in range(k):
            i = first.setdefault(patterns[j].tobytes(), j)
            if i != j:
                raise ck.fail(f"patterns[{j}]", f"a pattern of its own (one state per pattern); patterns[{i}] is equal")
        out = cls.from_config(config)
        out.patterns[:k] = patterns
        rebuild_slots(out.patterns, k, out.slots)
        out._restore_counts(ck, top, ck.counts(top["counts"], "counts", k))
        return out
