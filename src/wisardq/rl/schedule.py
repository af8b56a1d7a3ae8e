"""The exploration schedules, in one place: the robot learner's epsilon over its actions
(:func:`epsilon_at`, compiled and inlined in the fused rollout) and the hybrid agent's epsilon and
learning rate over training episodes (:func:`over_episodes`, behind ``HybridConfig.epsilon`` and
``HybridConfig.alpha_at``).

Both linear schedules go a fraction of the way from one value to another through the one
:func:`toward`, ``a + f * (b - a)``; each keeps the fraction it was written with, since each one's
results are pinned (the robot's bit for bit by the conformance vectors, the hybrid's by the gym
presets' measured runs):

- the robot's, over ``cycles`` actions: ``toward(end, start, 1 - steps / cycles)`` while it anneals
  (the ``end + (start - end) * (1 - steps / cycles)`` of conformance/README.md), exactly ``end``
  afterwards, and ``start`` throughout when ``cycles <= 0`` (the paper's constant epsilon);
- the hybrid's, over ``span`` episodes: ``toward(start, end, min(1, episode / span))`` for
  ``linear`` (and for ``exponential`` where either end is 0 or below), ``start * (end / start) **
  f`` for ``exponential``, ``start`` for ``constant``.

The two are not interchangeable in IEEE double: ``toward(1.0, 0.01, 1.0)`` is 0.010000000000000009,
not 0.01, so writing either through the other's fraction would move its results in the last bit.
"""

from __future__ import annotations

from numba import njit

SCHEDULES = ("constant", "linear", "exponential")  # the kinds of over_episodes (HybridConfig.schedule)


@njit(cache=True, inline="always")
def toward(a: float, b: float, f: float) -> float:
    """The value a fraction ``f`` of the way from ``a`` to ``b``: ``a + f * (b - a)``, two IEEE operations."""
    return a + f * (b - a)


@njit(cache=True, inline="always")
def epsilon_at(epsilon: float, epsilon_end: float, epsilon_cycles: int, steps: int) -> float:
    """The exploration rate of action number ``steps`` (0-based) of the learner's life."""
    if epsilon_cycles <= 0:
        return epsilon
    if steps >= epsilon_cycles:
        return epsilon_end
    return toward(epsilon_end, epsilon, 1.0 - steps / epsilon_cycles)


def over_episodes(kind: str, start: float, end: float, episode: int, span: int) -> float:
    """The value of a schedule of :data:`SCHEDULES` at training episode ``episode`` (0-based), from
    ``start`` to ``end`` over the first ``span`` episodes (>= 1) and ``end`` afterwards."""
    if kind == "constant":
        return start
    f = min(1.0, episode / span)
    if kind == "linear" or start <= 0 or end <= 0:
        return float(toward.py_func(start, end, f))  # plain Python: no compiled call per episode
    return float(start * (end / start) ** f)
