"""Rewards the robot finds itself: ``--reward intrinsic`` (issue 16; the seed paper's future work).

There is no reward table. Each cycle's reward is made of signals every wheeled robot has without a
designer, none of which says which action is good (docs/rewards.md, "Intrinsic")::

    r = - block * blocked                   the body: the bumper or a stall says the move did not happen
        + place / sqrt(h(cell))             odometry: how used the robot is to where the move left it
        + novelty * (1 - score / max_score) the state maker: how unfamiliar the new reading was

* ``blocked`` is the body's own event (a bumper press or a stalled wheel), the "pain" of a
  primary reward that evolution, not a designer, wires in (Singh, Lewis, Barto & Sorg 2010,
  "Intrinsically motivated reinforcement learning: an evolutionary perspective").
* ``h(cell)`` is the robot's habituation to an odometry cell of side ``cell_m`` (dead-reckoned
  from the wheels: :func:`odometry_step`): each cycle that ends in the cell adds 1, and it recovers
  (decays by ``decay`` per cycle) while the robot is elsewhere - habituation with recovery
  (Stanley 1976; Marsland, Nehmzow & Shapiro 2000/2002 on novelty detection for mobile robots).
  ``1 / sqrt(h)`` is then a count-based exploration bonus (Strehl & Littman 2008, MBIE-EB;
  Bellemare et al. 2016; Tang et al. 2017, counts over hashed codes) whose counts forget, so it
  does not fade to nothing once a small world is known. Moves that change nothing - a spin and its
  undoing, spinning on the spot, pushing into a wall - end in the same cell and earn less each
  time; the agent has to learn which of its invented states and actions lead somewhere new.
* ``score`` is the winning score of the new reading (AutoWiSARD's RAMs firing); a reading no
  class knows is novel (Marsland, Shapiro & Nehmzow 2002, "A self-organising network that grows
  when required", uses the same familiarity for novelty detection on a mobile robot).

The habituations live in a fixed open-addressing table (``slots`` cells, linear probing): memory does
not grow with the run. When the table is full a cell not yet in it earns no bonus (and is counted
in ``full``). A new run starts a new odometry frame, so it starts with no counts.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

from wisardq.files.strict import StrictReader
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT

REWARD_MODES = ("table", "intrinsic")
MAX_SLOTS = 1 << 20

# Columns of the odometry state: dead-reckoned x, y (m), heading (degrees), cells in the count
# table, cells refused because it was full.
ODO_X, ODO_Y, ODO_HEADING = 0, 1, 2
ODO_SIZE = 3


@dataclass(frozen=True)
class IntrinsicConfig:
    """Weights of the intrinsic reward's three signals and the odometry cell.

    :param block: cost of a move the body says did not happen (bumper or stall).
    :param place: weight of the place bonus ``1 / sqrt(h)``.
    :param decay: how much of a cell's habituation is left after a cycle away (1 = plain counts).
    :param cell_m: side of an odometry cell in metres (default: the sonar robot's diameter, 0.30 m,
        so a cell is a place the body fits in once).
    :param novelty: weight of the state maker's unfamiliarity ``1 - score / max_score``.
    :param slots: capacity of the cell-count table (a power of two).
    """

    block: float = 5.0
    place: float = 1.0
    cell_m: float = 0.3
    novelty: float = 0.2
    decay: float = 0.9999
    slots: int = 1 << 13

    def __post_init__(self) -> None:
        for name in ("block", "place", "novelty"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= 1e6:
                raise ValueError(f"intrinsic.{name} must be a number in [0, 1e6], got {v!r}")
        c = self.cell_m
        if isinstance(c, bool) or not isinstance(c, int | float) or not 1e-3 <= c <= 1e3:
            raise ValueError(f"intrinsic.cell_m must be a number in [0.001, 1000] (metres), got {c!r}")
        d = self.decay
        if isinstance(d, bool) or not isinstance(d, int | float) or not 0.0 < d <= 1.0:
            raise ValueError(f"intrinsic.decay must be a number in (0, 1], got {d!r}")
        s = self.slots
        if isinstance(s, bool) or not isinstance(s, int) or not 16 <= s <= MAX_SLOTS or s & (s - 1):
            raise ValueError(f"intrinsic.slots must be a power of two in [16, {MAX_SLOTS}], got {s!r}")

    def to_dict(self) -> dict[str, object]:
        return asdict(self)

    def as_array(self) -> np.ndarray:
        """(block, place, cell_m, novelty, decay) for the kernels."""
        return np.array([self.block, self.place, self.cell_m, self.novelty, self.decay], dtype=np.float64)


@njit(cache=True, inline="always")
def odometry_step(odo: np.ndarray, action: int, moved_m: float, turned_deg: float) -> None:
    """Dead reckoning: a forward move advances ``moved_m`` along the heading; a spin turns it."""
    if action == FORWARD:
        a = odo[ODO_HEADING] * (math.pi / 180.0)
        odo[ODO_X] = odo[ODO_X] + moved_m * math.cos(a)
        odo[ODO_Y] = odo[ODO_Y] + moved_m * math.sin(a)
    elif action == SPIN_LEFT or action == SPIN_RIGHT:  # noqa: SIM109 - numba cannot type a tuple "in"
        h = odo[ODO_HEADING] + turned_deg
        odo[ODO_HEADING] = h - 360.0 * math.floor(h / 360.0)  # in [0, 360): IEEE operations, no libm


@njit(cache=True, inline="always")
def cell_key(x: float, y: float, cell_m: float) -> np.uint64:
    """The odometry cell of (x, y) as one 64-bit key (two 32-bit cell indices, clamped)."""
    cx = min(max(math.floor(x / cell_m), -2.0**31), 2.0**31 - 1.0)
    cy = min(max(math.floor(y / cell_m), -2.0**31), 2.0**31 - 1.0)
    ux = np.uint64(np.int64(cx) & 0xFFFFFFFF)
    uy = np.uint64(np.int64(cy) & 0xFFFFFFFF)
    return (ux << np.uint64(32)) | uy


# Columns of the table's meta: cells held, visits refused because it was full, the cycle clock.
M_HELD, M_REFUSED, M_CLOCK, M_LAST = 0, 1, 2, 3
META_SIZE = 4


@njit(cache=True, inline="always")
def slot_of(key: np.uint64, slots: int) -> int:
    """Where the probe for ``key`` starts (Fibonacci hashing; ``slots`` a power of two <= 2**20)."""
    return int((key * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(44)) & (slots - 1)


@njit(cache=True, inline="always")
def visit(
    keys: np.ndarray, habit: np.ndarray, last: np.ndarray, key: np.uint64, decay: float, meta: np.ndarray
) -> float:
    """One cycle ends in cell ``key``: its habituation after it, or 0.0 when the table was full.

    ``habit[i]`` decays by ``decay`` per cycle since ``last[i]``, then gains 1 (``habit[i] == 0``
    marks a free slot). ``meta`` is [cells held, visits refused, the clock], the clock counting
    this table's visits.
    """
    now = meta[M_CLOCK]
    meta[M_CLOCK] = now + 1
    slots = keys.shape[0]
    i = slot_of(key, slots)
    for _ in range(slots):
        if habit[i] == 0.0:
            if meta[M_HELD] >= slots - 1:  # keep one slot free so every probe ends
                meta[M_REFUSED] += 1
                return 0.0
            keys[i] = key
            habit[i] = 1.0
            last[i] = now
            meta[M_HELD] += 1
            return 1.0
        if keys[i] == key:
            h = habit[i] * decay ** (now - last[i]) + 1.0 if decay < 1.0 else habit[i] + 1.0
            habit[i] = min(h, 1e300)
            last[i] = now
            return habit[i]
        i = (i + 1) & (slots - 1)
    meta[M_REFUSED] += 1
    return 0.0


@njit(cache=True, inline="always")
def intrinsic_reward(
    weights: np.ndarray, blocked: bool, odo: np.ndarray, keys: np.ndarray, habit: np.ndarray, last: np.ndarray,
    meta: np.ndarray, score: int, max_score: int,
) -> float:
    """The cycle's reward (module docstring), after the move and the learn step; counts the visit."""
    key = cell_key(odo[ODO_X], odo[ODO_Y], weights[2])
    h = 0.0
    if meta[M_CLOCK] == 0 or np.int64(key) != meta[M_LAST]:  # a move that stays in its cell earns no bonus
        h = visit(keys, habit, last, key, weights[4], meta)
    meta[M_LAST] = np.int64(key)
    r = 0.0
    if blocked:
        r = r - weights[0]
    if h > 0.0:
        r = r + weights[1] / math.sqrt(h)
    familiar = 0.0 if score < 0 else score / max_score
    r = r + weights[3] * (1.0 - familiar)
    return r


@dataclass
class IntrinsicState:
    """What the intrinsic reward remembers during a run: odometry and the cells' habituation."""

    odometry: np.ndarray  # (ODO_SIZE,) float64
    keys: np.ndarray  # (slots,) uint64
    habit: np.ndarray  # (slots,) float64, 0 = free slot
    last: np.ndarray  # (slots,) int64: the clock at the cell's last visit
    meta: np.ndarray  # (META_SIZE,) int64: M_HELD, M_REFUSED, M_CLOCK

    @classmethod
    def fresh(cls, slots: int) -> IntrinsicState:
        return cls(np.zeros(ODO_SIZE), np.zeros(slots, dtype=np.uint64), np.zeros(slots),
                   np.zeros(slots, dtype=np.int64), np.zeros(META_SIZE, dtype=np.int64))  # fmt: skip

    def arrays(self) -> tuple[np.ndarray, ...]:
        """In the order the kernels take them."""
        return self.odometry, self.keys, self.habit, self.last, self.meta

    def step_reward(self, weights: np.ndarray, action: int, blocked: bool, moved_m: float, turned_deg: float,
                    score: int, max_score: int) -> float:  # fmt: skip
        """One cycle of the intrinsic reward after the move and the learn step: dead reckoning, then the
        reward (the Python drivers' form of what the fused rollout runs in its kernel)."""
        odometry_step(self.odometry, action, float(moved_m), float(turned_deg))
        return float(intrinsic_reward(weights, blocked, self.odometry, self.keys, self.habit, self.last, self.meta,
                                      score, max_score))  # fmt: skip

    def reset(self) -> None:
        """A new run: a new odometry frame, no habituation."""
        for a in self.arrays():
            a[:] = 0

    def to_dict(self) -> dict[str, object]:
        """JSON-ready (a checkpoint's ``intrinsic``): the used slots as [slot, key, habituation, last visit]."""
        used = np.flatnonzero(self.habit)
        return {
            "odometry": [float(v) for v in self.odometry],
            "cells": [[int(i), f"0x{int(self.keys[i]):016x}", float(self.habit[i]), int(self.last[i])] for i in used],
            "refused": int(self.meta[M_REFUSED]),
            "clock": int(self.meta[M_CLOCK]),
            "last_cell": f"0x{int(self.meta[M_LAST:M_LAST + 1].view(np.uint64)[0]):016x}",
        }

    def load(self, d: object, source: str) -> None:
        """Restore :meth:`to_dict`'s output; ValueError naming ``source`` and ``intrinsic.KEY`` if anything
        is off (and nothing restored)."""
        ck = StrictReader(source, "intrinsic")
        d = ck.obj(d, "", ("odometry", "cells", "refused", "clock", "last_cell"))
        odo = [ck.num(v, f"odometry[{i}]") for i, v in enumerate(ck.list_(d["odometry"], "odometry", ODO_SIZE))]
        if not 0.0 <= odo[ODO_HEADING] < 360.0:
            raise ck.fail("odometry[2]", "a heading in [0, 360)", odo[ODO_HEADING])
        clock = ck.int_(d["clock"], "clock", 0, 2**62)
        refused = ck.int_(d["refused"], "refused", 0, clock)
        slots = self.keys.shape[0]
        cells = ck.list_(d["cells"], "cells", max_len=slots - 1)
        last_cell = ck.hex64(d["last_cell"], "last_cell")
        self.reset()
        seen: set[int] = set()
        for n, cell in enumerate(cells):
            at = f"cells[{n}]"
            i, raw_key, h, last = ck.list_(cell, at, 4)
            i = ck.int_(i, f"{at}[0] (slot)", 0, slots - 1)
            key = ck.hex64(raw_key, f"{at}[1] (key)")
            h = ck.num(h, f"{at}[2] (habituation)", 1.0, 1e300)
            last = ck.int_(last, f"{at}[3] (last visit)", 0, max(clock - 1, 0))
            if self.habit[i] != 0.0 or key in seen:
                self.reset()
                raise ck.fail(at, "each slot and each key once", cell)
            seen.add(key)
            self.keys[i], self.habit[i], self.last[i] = key, h, last
        for n, cell in enumerate(cells):  # every key where its probe finds it (else a visit would add it twice)
            j = slot_of(np.uint64(self.keys[cell[0]]), slots)
            while j != cell[0]:
                if self.habit[j] == 0.0:
                    self.reset()
                    raise ck.fail(f"cells[{n}]", "a slot its key's probe reaches", cell)
                j = (j + 1) & (slots - 1)
        self.odometry[:] = odo
        self.meta[M_HELD], self.meta[M_REFUSED], self.meta[M_CLOCK] = len(cells), refused, clock
        self.meta[M_LAST : M_LAST + 1].view(np.uint64)[0] = last_cell
