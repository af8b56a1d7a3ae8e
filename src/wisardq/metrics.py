"""The figures of a run, as written to ``metrics.json`` (paper Figures 11, 13, 17, 18).

Curves hold one value per cycle. Runs longer than :data:`MAX_CURVE_POINTS` cycles store the curves
downsampled to that many evenly spaced cycles (always including the last), with the sampled cycle
numbers in ``curve_cycles`` so plots stay exact at the points they show.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wisardq import __version__
from wisardq.robot import FORWARD
from wisardq.runner import Run
from wisardq.sim.world import coverage_cells
from wisardq.wnn.autowisard_kernels import EVENT_NAMES

COVERAGE_CELL_M = 0.25
MAX_CURVE_POINTS = 100_000


def coverage(run: Run) -> float:
    """Fraction of the free 0.25 m cells whose area the robot's centre entered."""
    free = coverage_cells(run.world, COVERAGE_CELL_M, radius=run.robot.radius_m)
    ny, nx = free.shape
    xy = run.trace.poses[:, :2]
    i = np.clip((xy[:, 0] // COVERAGE_CELL_M).astype(np.int64), 0, nx - 1)
    j = np.clip((xy[:, 1] // COVERAGE_CELL_M).astype(np.int64), 0, ny - 1)
    visited = np.zeros_like(free)
    visited[j, i] = True
    n_free = int(free.sum())
    return float((visited & free).sum() / n_free) if n_free else 0.0


def score_histogram(run: Run) -> list[int]:
    """Index r counts the learn steps whose best class answered with r RAMs (N + 1 entries).

    Steps without a class to score (the very first reading) are left out. With the relative score
    r is floored to whole RAMs. Read with the window: r <= W_min created, W_min < r < W_max trained
    (or created by the learning control), r >= W_max recognised (docs/autowisard.md).
    """
    n = run.agent.autowisard.config.rams
    s = run.trace.scores
    return np.bincount(np.clip(s[s >= 0], 0, n), minlength=n + 1).tolist()


def class_sizes(run: Run) -> list[int]:
    """Distinct patterns each class has absorbed (its creating pattern and every one it was trained on).

    A pattern is absorbed at most once: after training, the class answers it with at least W_max
    and it is recognised from then on, so the count of a class is its number of distinct patterns.
    """
    aw = run.agent.autowisard
    return [int(v) for v in aw.counts[: aw.n_classes]]


def curve_points(cycles: int) -> np.ndarray:
    """Cycle indices (1-based) at which curves are stored."""
    if cycles <= MAX_CURVE_POINTS:
        return np.arange(1, cycles + 1)
    return np.unique(np.linspace(1, cycles, MAX_CURVE_POINTS).round().astype(np.int64))


def compute(run: Run, *, world_name: str, elapsed_s: float | None = None) -> dict[str, Any]:
    t = run.trace
    cycles = t.actions.size
    forward_ok = (t.actions == FORWARD) & ~t.hits
    at = curve_points(cycles)
    events = np.bincount(t.events, minlength=3)
    states = int(run.agent.n_states)
    m: dict[str, Any] = {
        "world": world_name,
        "robot": run.robot.kind,
        "preset": run.preset,
        "seed": run.seed,
        "cycles": cycles,
        "hits": int(t.hits.sum()),
        "hit_rate": float(t.hits.mean()),
        "forward_moves": int(forward_ok.sum()),
        "forward_share": float(forward_ok.mean()),
        "distance_m": float(forward_ok.sum() * run.robot.step_m),
        "coverage": coverage(run),
        "states": states,
        "new_states": states - run.states_before,
        "cap_events": run.agent.autowisard.cap_events,
        "events": {name: int(events[k]) for k, name in enumerate(EVENT_NAMES)},
        "score_histogram": score_histogram(run),
        "class_sizes": class_sizes(run),
        "states_curve": t.n_classes[at].tolist(),
        "hits_curve": np.cumsum(t.hits)[at - 1].tolist(),
        "forward_curve": np.cumsum(forward_ok)[at - 1].tolist(),
        "curve_cycles": None if cycles <= MAX_CURVE_POINTS else at.tolist(),
        "config": {
            **run.agent.config.to_dict(),
            "sim": {
                "step_m": run.robot.step_m,
                "spin_deg": run.robot.spin_deg,
                "radius_m": run.robot.radius_m,
                "max_range_m": run.robot.max_range_m,
                "beam_deg": run.robot.beam_deg,
            },
        },
        "version": __version__,
    }
    if elapsed_s is not None:
        m["timing"] = {"wall_s": elapsed_s, "cycles_per_s": cycles / elapsed_s if elapsed_s > 0 else None}
    return m


def window_rates(run: Run, first: int, last: int) -> tuple[float, float, float, float]:
    """(hit rate of the first ``first`` cycles, of the last ``last``, forward shares likewise)."""
    t = run.trace
    fwd = (t.actions == FORWARD) & ~t.hits
    return (
        float(t.hits[:first].mean()),
        float(t.hits[-last:].mean()),
        float(fwd[:first].mean()),
        float(fwd[-last:].mean()),
    )
