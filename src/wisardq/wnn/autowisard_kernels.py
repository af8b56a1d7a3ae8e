"""AutoWiSARD as pure compiled kernels over preallocated arrays (DESIGN §3).

The state of one AutoWiSARD is:

* ``rams``    (N, 2**n, K_max) uint32 - counter cells; ``rams[j, a, c]`` is class c's cell a of RAM j.
  Class-last, so one RAM cell of all classes is one contiguous row: a step adds N rows into the
  class responses with vector instructions instead of gathering N cells per class;
* ``counts``  (K_max,) int64         - patterns each class has absorbed (created = 1);
* ``meta``    (3,) int64             - [number of classes K, cap events, the last step's winning score
  (floored to whole RAMs; -1 when there was no class to score)];
* ``mapping`` (N, n) int64           - the shared tuple mapping;
* ``rng``     (1,) uint64            - the generator state used by partial training.

The step-by-step :class:`~wisardq.wnn.autowisard.AutoWiSARD` and the fused rollout call these same
functions: there is one implementation of each rule. The rule is the seed paper's Figure 6 policy
with the decisions that ``reference/autowisard.md`` leaves open, as fixed in ``docs/autowisard.md``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from wisardq.rng import next_below
from wisardq.wnn.mapping import addresses

CREATED = 0
TRAINED = 1
RECOGNIZED = 2
EVENT_NAMES = ("created", "trained", "recognized")

META_CLASSES = 0
META_CAP_EVENTS = 1
META_LAST_SCORE = 2  # for the instruments: metrics.json's score_histogram (docs/autowisard.md)
META_SIZE = 3



class Rule(NamedTuple):
    """The Figure 6 policy a learn step applies, as AutoWiSARDConfig resolves it (counts in whole RAMs)."""

    w_min: int  # W_min: at or below it, create
    w_max: int  # W_max: at or above it, recognized
    theta: float  # the learning control (inf: always train inside the window)
    partial: bool  # partial learning instead of full training
    relative: bool  # ClusWiSARD's relative score instead of the response (autowisard.md #7)
    cap_recognize: bool  # at the class cap, recognize the best class instead of training it (#5)
    bleach: bool  # ties of the best response broken by bleaching instead of the lowest index (#4)


# Counters saturate instead of wrapping: a RAM cell (uint32) stops at CELL_MAX, a class count and
# the cap events (int64) at COUNT_MAX, the bounds the knowledge loader accepts (wisardq.knowledge),
# so no run can write a value a loader refuses, however long it runs.
CELL_MAX = 2**32 - 1
COUNT_MAX = 2**62


@njit(cache=True, inline="always")
def bump_cell(rams: np.ndarray, j: int, a: int, c: int) -> None:
    """rams[j, a, c] += 1, saturating at CELL_MAX (a wrap to 0 would erase what the cell learned)."""
    if rams[j, a, c] < CELL_MAX:
        rams[j, a, c] += 1


@njit(cache=True, inline="always")
def new_scratch(rams: np.ndarray) -> np.ndarray:
    """Scratch for one step: class scores (2 K_max, or the mirror's whole words of them) and, later, the
    idle RAMs of partial training (N)."""
    return np.empty(max(rams.shape[0], 2 * rams.shape[2], 8 * ((rams.shape[2] + 7) // 8)), dtype=np.int64)


@njit(cache=True, inline="always")
def responses(rams: np.ndarray, n_classes: int, addr: np.ndarray, out: np.ndarray) -> None:
    """out[c] = number of RAMs of class c whose addressed cell is set (cell > 0), c < n_classes."""
    out[:n_classes] = 0
    for j in range(addr.shape[0]):
        row = rams[j, addr[j]]
        for c in range(n_classes):  # contiguous: vectorised
            out[c] += row[c] > 0


@njit(cache=True, inline="always")
def relative_sums(rams: np.ndarray, n_classes: int, addr: np.ndarray, total: np.ndarray, peak: np.ndarray) -> None:
    """total[c] = sum over RAMs of class c's addressed counters, peak[c] = their maximum."""
    total[:n_classes] = 0
    peak[:n_classes] = 0
    for j in range(addr.shape[0]):
        row = rams[j, addr[j]]
        for c in range(n_classes):  # contiguous: vectorised
            v = row[c]
            total[c] += v
            if v > peak[c]:
                peak[c] = v


@njit(cache=True, inline="always")
def best_class(
    rams: np.ndarray, n_classes: int, addr: np.ndarray, scratch: np.ndarray, relative: bool
) -> tuple[int, float]:
    """(class, score) of the best discriminator; ties go to the lowest index (autowisard.md #4).

    The score is the response (RAMs firing) or, when ``relative``, sum(v) / max(v) over the
    addressed counters v: ClusWiSARD's normalised score in RAM units (autowisard.md #7).
    ``scratch`` holds at least 2 * n_classes values.
    """
    if not relative:
        return best_fired(rams, n_classes, addr, scratch)
    return best_relative(rams, n_classes, addr, scratch)


@njit(cache=True, inline="always")
def best_fired(rams: np.ndarray, k: int, addr: np.ndarray, scratch: np.ndarray) -> tuple[int, float]:
    """:func:`best_class` scored by the response (RAMs firing), the paper's score."""
    responses(rams, k, addr, scratch)
    best = 0
    for c in range(1, k):
        if scratch[c] > scratch[best]:
            best = c
    return best, float(scratch[best])


@njit(cache=True, inline="always")
def best_relative(rams: np.ndarray, k: int, addr: np.ndarray, scratch: np.ndarray) -> tuple[int, float]:
    """:func:`best_class` scored by sum(v) / max(v) (autowisard.md #7)."""
    relative_sums(rams, k, addr, scratch[:k], scratch[k : 2 * k])
    best = 0
    best_r = -1.0
    for c in range(k):
        r = scratch[c] / scratch[k + c] if scratch[k + c] > 0 else 0.0
        if r > best_r:
            best_r = r
            best = c
    return best, best_r


# The fired mirror: "cell > 0" of every RAM cell as one byte per class, eight classes to a uint64
# word, shape (N, 2**n, ceil(K_max / 8)). The paper's score counts the RAMs whose addressed cell
# is set, so a step adds the N addressed words (eight class counts per 64-bit add, no carry while
# N <= MIRROR_MAX_RAMS) instead of comparing and widening N rows of uint32 counters (issue 17: the
# learn step was a third of a batch cycle). It is derived from the RAMs and kept by the learn step
# that writes them, never saved: the RAMs stay the one state (the fused rollout's AgentArrays
# derive it from the RAMs they stack).
MIRROR_MAX_RAMS = 255
BYTE = np.uint64(0xFF)


def new_mirror(rams: np.ndarray) -> np.ndarray:
    """The fired mirror of ``rams`` (..., N, 2**n, K) as (..., N, 2**n, ceil(K / 8)) uint64 words.

    In numpy, once per batch (classes past the last created one are all zero, as in the RAMs).
    """
    fired = rams > 0
    words = (fired.shape[-1] + 7) // 8
    padded = np.zeros((*fired.shape[:-1], 8 * words), dtype=np.uint64)
    padded[..., : fired.shape[-1]] = fired
    shifts = np.arange(8, dtype=np.uint64) * np.uint64(8)  # class 8w + i is byte i of word w
    return np.bitwise_or.reduce(padded.reshape(*fired.shape[:-1], words, 8) << shifts, axis=-1)


@njit(cache=True, inline="always")
def mirror_class(mirror: np.ndarray, rams: np.ndarray, addr: np.ndarray, c: int) -> None:
    """Copy class c's addressed cells into the mirror after a step wrote them."""
    bit = np.uint64(1) << np.uint64(8 * (c & 7))
    for j in range(addr.shape[0]):
        if rams[j, addr[j], c] > 0:
            mirror[j, addr[j], c >> 3] |= bit


@njit(cache=True, inline="always")
def best_mirrored(mirror: np.ndarray, k: int, addr: np.ndarray, scratch: np.ndarray) -> tuple[int, float]:
    """:func:`best_fired` from the fired mirror: the same class (ties to the lowest) and score.

    The class counts go to ``scratch`` (:func:`new_scratch`), then the best count is an integer
    max over them and the class the first that has it: two loops the compiler vectorises or cuts
    short, instead of one serial chain of comparisons through every class (issue 17).
    """
    for w in range((k + 7) >> 3):
        total = np.uint64(0)
        for j in range(addr.shape[0]):
            total += mirror[j, addr[j], w]
        for i in range(8):
            scratch[8 * w + i] = np.int64((total >> np.uint64(8 * i)) & BYTE)
    best = np.int64(0)
    for c in range(k):
        best = max(best, scratch[c])
    c = 0
    while scratch[c] != best:
        c += 1
    return c, float(best)


@njit(cache=True, inline="always")
def bleach_ties(rams: np.ndarray, k: int, addr: np.ndarray, scratch: np.ndarray, best: int) -> int:
    """The class bleaching picks among the classes whose response is ``best`` (autowisard.md #4).

    ``scratch[:k]`` holds every class's response, as :func:`best_fired` and :func:`best_mirrored` leave
    it. Bleaching (Grieco et al. 2010; Carvalho et al. 2013) raises the level a cell must reach to count,
    1 (fired), then higher, while the best response is tied: of the tied classes, those that answer most
    at the new level stay. It stops at one class, or when no tied class answers at the new level (the
    lowest index of the last tied set). Only the classes tied at level 1 compete, as the window reads
    the response at level 1: the state is a class with the score the window tested. Each level is one
    past the lowest addressed counter still counted, so a step visits only levels where a response
    changes. ``scratch[k:2k]`` is used for the new responses.
    """
    tied = 0
    first = -1
    for c in range(k):
        if scratch[c] == best:
            tied += 1
            if first < 0:
                first = c
        else:
            scratch[c] = -1
    level = np.int64(1)
    while tied > 1 and best > 0:
        low = np.int64(CELL_MAX) + 1
        for c in range(k):
            if scratch[c] >= 0:
                for j in range(addr.shape[0]):
                    v = np.int64(rams[j, addr[j], c])
                    if level <= v < low:
                        low = v
        level = low + 1
        top = 0
        for c in range(k):
            if scratch[c] >= 0:
                r = 0
                for j in range(addr.shape[0]):
                    r += rams[j, addr[j], c] >= level
                scratch[k + c] = r
                top = max(top, r)
        if top == 0:
            break
        tied = 0
        first = -1
        for c in range(k):
            if scratch[c] >= 0 and scratch[k + c] == top:
                tied += 1
                if first < 0:
                    first = c
            else:
                scratch[c] = -1
    return first


@njit(cache=True, inline="always")
def pick_best(
    tag: np.ndarray, rams: np.ndarray, mirror: np.ndarray, k: int, addr: np.ndarray, scratch: np.ndarray, rule: Rule
) -> tuple[int, float]:
    """(class, score) of the best discriminator by ``rule``'s score, its ties broken by bleaching if the rule
    says so (:func:`bleach_ties`; the relative score is refused with bleaching by AutoWiSARDConfig)."""
    b, r = best_for(tag, rams, mirror, k, addr, scratch, rule.relative)
    if rule.bleach and not rule.relative:
        b = bleach_ties(rams, k, addr, scratch, np.int64(r))
    return b, r


@njit(cache=True, inline="always")
def needed_response(w_min: int, n: int, count: int, theta: float) -> float:
    """The learning-control function: min(N, W_min + N * count / theta) (autowisard.md #1).

    A class that has absorbed many patterns needs a stronger response before it is widened,
    so one class cannot swallow every pattern. theta = inf gives W_min ("always train").
    """
    # N * count in doubles: as int64 it wraps from count 2^63 / N on (a loaded count may be 2^62);
    # exact, and so the same, for every count below 2^53 / N
    need = w_min + (n * float(count)) / theta
    if need > n:
        return float(n)
    return need


@njit(cache=True, inline="always")
def create_class(rams: np.ndarray, counts: np.ndarray, meta: np.ndarray, addr: np.ndarray) -> int:
    """Write every addressed cell of a fresh discriminator; return its id."""
    k = meta[META_CLASSES]
    for j in range(addr.shape[0]):
        bump_cell(rams, j, addr[j], k)
    counts[k] = 1
    meta[META_CLASSES] = k + 1
    return k


@njit(cache=True, inline="always")
def train_class(
    rams: np.ndarray,
    counts: np.ndarray,
    c: int,
    addr: np.ndarray,
    target: int,
    partial: bool,
    rng: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Train class c on a pattern.

    Partial learning (autowisard.md #2): of the RAMs that did not fire, write just enough to lift
    the response to ``target`` (= W_max), chosen by a partial Fisher-Yates over their ascending
    indices: for i in 0..k-1, swap idx[i] with idx[i + below(m - i)]. Full learning writes every
    addressed cell.
    """
    if not partial:
        train_full(rams, counts, c, addr)
    else:
        train_partial(rams, counts, c, addr, target, rng, scratch)


@njit(cache=True, inline="always")
def train_full(rams: np.ndarray, counts: np.ndarray, c: int, addr: np.ndarray) -> None:
    """:func:`train_class` writing every addressed cell."""
    for j in range(addr.shape[0]):
        bump_cell(rams, j, addr[j], c)
    if counts[c] < COUNT_MAX:
        counts[c] += 1


@njit(cache=True, inline="always")
def train_partial(
    rams: np.ndarray, counts: np.ndarray, c: int, addr: np.ndarray, target: int, rng: np.ndarray, scratch: np.ndarray
) -> None:
    """:func:`train_class` writing just enough idle RAMs to reach ``target`` (partial Fisher-Yates)."""
    m = 0
    r = 0
    for j in range(addr.shape[0]):
        if rams[j, addr[j], c] > 0:
            r += 1
        else:
            scratch[m] = j
            m += 1
    k = target - r
    if k > m:
        k = m
    for i in range(k):
        pick = i + next_below(rng, m - i)
        tmp = scratch[i]
        scratch[i] = scratch[pick]
        scratch[pick] = tmp
        j = scratch[i]
        bump_cell(rams, j, addr[j], c)
    if counts[c] < COUNT_MAX:
        counts[c] += 1


# Which score and which training a compiled learn step uses, told to numba by the dtype of an empty
# "tag" array (as the rollout's SENSE_* tags): the fused rollout of a preset compiles only its own
# (issue 17: a cold start compiles what it runs). The *_ANY tags choose at run time from the flags.
SCORE_ANY = np.empty(0, dtype=np.int64)
SCORE_FIRED = np.empty(0, dtype=np.uint8)
SCORE_RELATIVE = np.empty(0, dtype=np.uint16)
SCORE_MIRRORED = np.empty(0, dtype=np.uint32)  # the paper's score, read from the fired mirror
TRAIN_ANY = np.empty(0, dtype=np.int64)
TRAIN_FULL = np.empty(0, dtype=np.uint8)
TRAIN_PARTIAL = np.empty(0, dtype=np.uint16)


NO_MIRROR = np.zeros((0, 0, 0), dtype=np.uint64)  # for the scores that read the RAMs


def score_tag(relative: bool, n_rams: int = 0) -> np.ndarray:
    """The score's tag; the paper's score reads the fired mirror when given ``n_rams`` it can count."""
    if relative:
        return SCORE_RELATIVE
    return SCORE_MIRRORED if 0 < n_rams <= MIRROR_MAX_RAMS else SCORE_FIRED


def train_tag(partial: bool) -> np.ndarray:
    return TRAIN_PARTIAL if partial else TRAIN_FULL


def best_for(
    tag: np.ndarray, rams: np.ndarray, mirror: np.ndarray, k: int, addr: np.ndarray, scratch: np.ndarray,
    relative: bool,
) -> tuple[int, float]:  # fmt: skip
    """:func:`best_class` with the score fixed by ``tag`` when the kernel is compiled."""
    return best_class(rams, k, addr, scratch, relative)


@overload(best_for, inline="always")
def _best_for(tag, rams, mirror, k, addr, scratch, relative):
    if tag.dtype == types.uint8:
        return lambda tag, rams, mirror, k, addr, scratch, relative: best_fired(rams, k, addr, scratch)
    if tag.dtype == types.uint16:
        return lambda tag, rams, mirror, k, addr, scratch, relative: best_relative(rams, k, addr, scratch)
    if tag.dtype == types.uint32:
        return lambda tag, rams, mirror, k, addr, scratch, relative: best_mirrored(mirror, k, addr, scratch)
    return lambda tag, rams, mirror, k, addr, scratch, relative: best_class(rams, k, addr, scratch, relative)


def mirror_for(tag: np.ndarray, mirror: np.ndarray, rams: np.ndarray, addr: np.ndarray, c: int) -> None:
    """:func:`mirror_class` when ``tag`` is SCORE_MIRRORED; nothing (no mirror is kept) for the other scores."""


@overload(mirror_for, inline="always")
def _mirror_for(tag, mirror, rams, addr, c):
    if tag.dtype == types.uint32:
        return lambda tag, mirror, rams, addr, c: mirror_class(mirror, rams, addr, c)
    return lambda tag, mirror, rams, addr, c: None


def train_for(
    tag: np.ndarray, rams: np.ndarray, counts: np.ndarray, c: int, addr: np.ndarray, target: int, partial: bool,
    rng: np.ndarray, scratch: np.ndarray,
) -> None:  # fmt: skip
    """:func:`train_class` with the training fixed by ``tag`` when the kernel is compiled."""
    train_class(rams, counts, c, addr, target, partial, rng, scratch)


@overload(train_for, inline="always")
def _train_for(tag, rams, counts, c, addr, target, partial, rng, scratch):
    if tag.dtype == types.uint8:
        return lambda tag, rams, counts, c, addr, target, partial, rng, scratch: train_full(rams, counts, c, addr)
    if tag.dtype == types.uint16:
        return lambda tag, rams, counts, c, addr, target, partial, rng, scratch: train_partial(
            rams, counts, c, addr, target, rng, scratch
        )
    return lambda tag, rams, counts, c, addr, target, partial, rng, scratch: train_class(
        rams, counts, c, addr, target, partial, rng, scratch
    )


@njit(cache=True)
def learn(
    rams: np.ndarray,
    counts: np.ndarray,
    meta: np.ndarray,
    mapping: np.ndarray,
    rule: Rule,
    bits: np.ndarray,
    rng: np.ndarray,
    addr: np.ndarray,
    scratch: np.ndarray,
) -> tuple[int, int]:
    """One online AutoWiSARD step, score and training chosen at run time (:func:`learn_tagged`)."""
    return learn_tagged(SCORE_ANY, TRAIN_ANY, rams, NO_MIRROR, counts, meta, mapping, rule, bits, rng, addr, scratch)


@njit(cache=True, inline="always")
def learn_tagged(
    score: np.ndarray,
    train: np.ndarray,
    rams: np.ndarray,
    mirror: np.ndarray,
    counts: np.ndarray,
    meta: np.ndarray,
    mapping: np.ndarray,
    rule: Rule,
    bits: np.ndarray,
    rng: np.ndarray,
    addr: np.ndarray,
    scratch: np.ndarray,
) -> tuple[int, int]:
    """One online AutoWiSARD step (seed paper, Figure 6) by ``rule``: returns (state, event code).

    r_best is the best class's response, or its relative score when ``rule.relative``:
    * r_best <= W_min                  -> create a new class;
    * W_min < r_best < W_max           -> train the best class if r_best >= need(count), else create;
    * W_max <= r_best                  -> recognized, nothing is written.

    When the class cap is reached, "create" becomes "train the best" (``rule.cap_recognize``: "recognize the
    best", nothing written; autowisard.md #5) and is counted in meta[1]. Ties of r_best go to the lowest
    index, or to the class bleaching picks (``rule.bleach``; #4).
    ``score`` and ``train`` are SCORE_* and TRAIN_* tags; with the *_ANY tags ``rule.relative`` and
    ``rule.partial`` choose, else the tags do (and must agree with the rule). ``mirror`` is the fired
    mirror (:func:`new_mirror`) that SCORE_MIRRORED reads and keeps; the other scores ignore it.
    """
    addresses(mapping, bits, addr)
    k = meta[META_CLASSES]
    if k == 0:
        meta[META_LAST_SCORE] = -1
        c = create_class(rams, counts, meta, addr)
        mirror_for(score, mirror, rams, addr, c)
        return c, CREATED
    b, r = pick_best(score, rams, mirror, k, addr, scratch, rule)
    meta[META_LAST_SCORE] = math.floor(r)
    if r >= rule.w_max:
        return b, RECOGNIZED
    n = addr.shape[0]
    create = r <= rule.w_min or r < needed_response(rule.w_min, n, counts[b], rule.theta)
    if create:
        if k < rams.shape[2]:
            c = create_class(rams, counts, meta, addr)
            mirror_for(score, mirror, rams, addr, c)
            return c, CREATED
        if meta[META_CAP_EVENTS] < COUNT_MAX:
            meta[META_CAP_EVENTS] += 1
        if rule.cap_recognize:
            return b, RECOGNIZED
    train_for(train, rams, counts, b, addr, rule.w_max, rule.partial, rng, scratch)
    mirror_for(score, mirror, rams, addr, b)
    return b, TRAINED


@njit(cache=True)
def classify(
    rams: np.ndarray, meta: np.ndarray, mapping: np.ndarray, rule: Rule, bits: np.ndarray, addr: np.ndarray,
    scratch: np.ndarray,
) -> int:  # fmt: skip
    """The best class for a pattern without learning (-1 when there are no classes)."""
    addresses(mapping, bits, addr)
    k = meta[META_CLASSES]
    if k == 0:
        return -1
    b, _ = pick_best(SCORE_ANY, rams, NO_MIRROR, k, addr, scratch, rule)
    return b


@njit(cache=True)
def recall(
    rams: np.ndarray,
    counts: np.ndarray,
    meta: np.ndarray,
    mapping: np.ndarray,
    rule: Rule,
    bits: np.ndarray,
    addr: np.ndarray,
    scratch: np.ndarray,
) -> tuple[int, bool]:
    """(the best class, would :func:`learn` create a class for the pattern?), without learning (read only).

    The decision of :func:`learn_tagged` without its writes: r_best >= W_max is known; else
    r_best <= W_min, or below the learning control's need, creates (at the cap: would have). With no
    class at all the answer is (-1, True).
    """
    addresses(mapping, bits, addr)
    k = meta[META_CLASSES]
    if k == 0:
        return -1, True
    b, r = pick_best(SCORE_ANY, rams, NO_MIRROR, k, addr, scratch, rule)
    if r >= rule.w_max:
        return b, False
    return b, r <= rule.w_min or r < needed_response(rule.w_min, addr.shape[0], counts[b], rule.theta)


@njit(cache=True)
def learn_many(
    rams: np.ndarray,
    counts: np.ndarray,
    meta: np.ndarray,
    mapping: np.ndarray,
    rule: Rule,
    patterns: np.ndarray,
    rng: np.ndarray,
    states_out: np.ndarray,
    events_out: np.ndarray,
) -> None:
    """learn() over the rows of ``patterns`` in order, inside one compiled call."""
    addr = np.empty(mapping.shape[0], dtype=np.int64)
    scratch = new_scratch(rams)
    for p in range(patterns.shape[0]):
        s, e = learn(rams, counts, meta, mapping, rule, patterns[p], rng, addr, scratch)
        states_out[p] = s
        events_out[p] = e


@njit(cache=True)
def classify_many(
    rams: np.ndarray, meta: np.ndarray, mapping: np.ndarray, rule: Rule, patterns: np.ndarray, out: np.ndarray
) -> None:
    addr = np.empty(mapping.shape[0], dtype=np.int64)
    scratch = new_scratch(rams)
    for p in range(patterns.shape[0]):
        out[p] = classify(rams, meta, mapping, rule, patterns[p], addr, scratch)
