"""The exploration schedules: the robot learner's epsilon over its actions and the hybrid agent's over episodes."""

from __future__ import annotations

from numba import njit

SCHEDULES = ("constant", "linear", "exponential")


@njit(cache=True, inline="always")
def epsilon_at(epsilon: float, epsilon_end: float, epsilon_cycles: int, steps: int) -> float:
    """The exploration rate of action number ``steps`` (0-based) of the learner's life."""
    if epsilon_cycles <= 0:
        return epsilon
    if steps >= epsilon_cycles:
        return epsilon_end
    return epsilon_end + (epsilon - epsilon_end) * (1.0 - steps / epsilon_cycles)


def _schedule(kind: str, start: float, end: float, episode: int, span: int) -> float:
    if kind == "constant":
        return start
    f = min(1.0, episode / span)
    if kind == "linear":
        return start + f * (end - start)
    if start <= 0 or end <= 0:
        return start + f * (end - start)
    return float(start * (end / start) ** f)
