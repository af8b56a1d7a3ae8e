"""The schedules of rl/schedule.py give, bit for bit, what the two schedules they replace gave.

``epsilon_at`` was ``end + (start - end) * (1 - steps / cycles)`` in rl/qlearning.py (the
conformance vectors pin it); the hybrid agent's ``_schedule`` was its own function in
hybrid/config.py. Both are now written through ``toward``; the references below are the old code,
copied, over a grid of inputs with the edges: no schedule (cycles <= 0), the first and last annealed
step, the step after, far past the end, equal ends, zero ends and spans of one.
"""

from __future__ import annotations

import itertools
import struct

import numpy as np
import pytest
from numba import njit

from wisardq.rl.qlearning import epsilon_at as qlearning_epsilon_at
from wisardq.rl.schedule import SCHEDULES, epsilon_at, over_episodes, toward

VALUES = (0.0, 0.01, 0.02, 0.05, 0.1, 0.3, 1 / 3, 0.5, 0.7, 0.9, 0.99, 1.0)


def bits(x: float) -> bytes:
    """The IEEE double's bytes: equal bits, not just equal values (0.0 and -0.0 differ)."""
    return struct.pack("<d", x)


def old_epsilon_at(epsilon: float, epsilon_end: float, epsilon_cycles: int, steps: int) -> float:
    if epsilon_cycles <= 0:
        return epsilon
    if steps >= epsilon_cycles:
        return epsilon_end
    return epsilon_end + (epsilon - epsilon_end) * (1.0 - steps / epsilon_cycles)


def old_schedule(kind: str, start: float, end: float, episode: int, span: int) -> float:
    if kind == "constant":
        return start
    f = min(1.0, episode / span)
    if kind == "linear":
        return start + f * (end - start)
    if start <= 0 or end <= 0:
        return start + f * (end - start)
    return float(start * (end / start) ** f)


def _steps(cycles: int) -> list[int]:
    near = [0, 1, 2, cycles // 3, cycles // 2, cycles - 2, cycles - 1, cycles, cycles + 1, 10 * cycles, 10**9]
    return sorted({s for s in near if s >= 0})


EPSILON_CASES = [
    (e0, e1, c, s)
    for e0, e1 in itertools.product(VALUES, VALUES)
    for c in (-5, 0, 1, 2, 3, 7, 100, 250, 8000, 2**31)
    for s in _steps(c)
]


@njit(cache=True)
def _inlined(e0: np.ndarray, e1: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    out = np.empty(e0.size)
    for i in range(e0.size):
        out[i] = epsilon_at(e0[i], e1[i], c[i], s[i])  # inlined, as in the fused rollout
    return out


def test_epsilon_at_is_the_old_formula_bit_for_bit():
    assert qlearning_epsilon_at is epsilon_at  # the kernels' Q.epsilon_at is this one
    cols = [np.array(col) for col in zip(*EPSILON_CASES, strict=True)]
    inlined = _inlined(cols[0].astype(np.float64), cols[1].astype(np.float64), cols[2].astype(np.int64),
                       cols[3].astype(np.int64))  # fmt: skip
    for i, case in enumerate(EPSILON_CASES):
        want = bits(old_epsilon_at(*case))
        assert bits(epsilon_at(*case)) == want, case  # compiled, called from Python
        assert bits(epsilon_at.py_func(*case)) == want, case
        assert bits(inlined[i]) == want, case


@pytest.mark.parametrize("kind", SCHEDULES)
def test_the_episode_schedules_are_the_old_ones_bit_for_bit(kind):
    for start, end in itertools.product((*VALUES, 1, 0), (*VALUES, 1, 0)):  # ints: --set epsilon_start=1
        for span in (1, 2, 3, 20, 40, 300, 500, 3000, 8000):
            for episode in _steps(span):
                got = over_episodes(kind, start, end, episode, span)
                want = old_schedule(kind, start, end, episode, span)
                assert bits(got) == bits(want), (kind, start, end, episode, span)
                assert type(got) is type(want), (kind, start, end, episode, span)


def test_the_two_linear_schedules_share_toward_but_not_their_fraction():
    # why each keeps its own fraction: at the end of the span the hybrid's is start + 1.0 * (end - start)
    assert over_episodes("linear", 1.0, 0.01, 8000, 8000) == toward.py_func(1.0, 0.01, 1.0) == 0.010000000000000009
    assert epsilon_at(1.0, 0.01, 8000, 8000) == 0.01
    assert bits(toward(0.3, 0.7, 0.25)) == bits(0.3 + 0.25 * (0.7 - 0.3)) == bits(toward.py_func(0.3, 0.7, 0.25))
