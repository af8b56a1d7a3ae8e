"""The figures of a run, as written to ``metrics.json`` (paper Figures 11, 13, 17, 18).

Curves hold one value per cycle. Runs longer than :data:`MAX_CURVE_POINTS` cycles store the curves
downsampled to that many evenly spaced cycles (always including the last), with the sampled cycle
numbers in ``curve_cycles`` so plots stay exact at the points they show. Everything comes from a
:class:`~wisardq.loop.tally.RunTally`, which ``wisardq run`` fills chunk by chunk as the run goes (bounded
memory for any length of run) and :func:`compute` fills from a whole trace.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from wisardq import __version__
from wisardq.agent import SelfLearningAgent
from wisardq.loop.session import Run
from wisardq.loop.tally import COVERAGE_CELL_M, MAX_CURVE_POINTS, RunTally, curve_points
from wisardq.robot import FORWARD
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot import SimRobot
from wisardq.wnn.autowisard_kernels import EVENT_NAMES

__all__ = ["COVERAGE_CELL_M", "MAX_CURVE_POINTS", "compute", "curve_points", "from_tally", "tally_of"]
def tally_of(run: Run) -> RunTally:
    """The tally of a run's whole trace, in one piece (the same as tallied chunk by chunk)."""
    t = run.trace
    tally = RunTally.for_run(t.actions.size, run.world, run.robot.radius_m, run.agent.max_score)
    tally.add(t.events, t.n_classes, t.actions, t.hits, t.poses, t.scores)
    return tally


def coverage(run: Run) -> float:
    """Fraction of the free 0.25 m cells whose area the robot's centre entered."""
    return tally_of(run).coverage


def score_histogram(run: Run) -> list[int]:
    """Index r counts the learn steps whose best class answered with r RAMs (N + 1 entries).

    Steps without a class to score (the very first reading) are left out. With the relative score
    r is floored to whole RAMs. Read with the window: r <= W_min created, W_min < r < W_max trained
    (or created by the learning control), r >= W_max recognised (docs/autowisard.md).
    """
    return tally_of(run).scores.tolist()


def class_sizes(agent: SelfLearningAgent) -> list[int]:
    """Distinct patterns each class has absorbed (its creating pattern and every one it was trained on).

    A pattern is absorbed at most once: after training, the class answers it with at least W_max
    and it is recognised from then on, so the count of a class is its number of distinct patterns.
    """
    return [int(agent.states.class_count(s)) for s in range(agent.n_states)]


def compute(run: Run, *, world_name: str, elapsed_s: float | None = None) -> dict[str, Any]:
    return from_tally(tally_of(run), run.robot, run.agent, preset=run.preset, seed=run.seed,
                      states_before=run.states_before, world_name=world_name, elapsed_s=elapsed_s)  # fmt: skip


def from_tally(
    t: RunTally,
    robot: SimRobot | FileRobot,
    agent: SelfLearningAgent,
    *,
    preset: str,
    seed: int,
    states_before: int,
    world_name: str,
    elapsed_s: float | None = None,
    robot_name: str | None = None,
) -> dict[str, Any]:
    """metrics.json of a run from its tally (the run may have been any length: nothing here grows with it)."""
    cycles = t.cycles
    hits, forward = int(t.hits[0]), int(t.forward[0])
    states = int(agent.n_states)
    m: dict[str, Any] = {
        "world": world_name,
        "robot": robot_name or robot.kind,  # a robot file's name (issue 27); the paper's are their kinds
        "preset": preset,
        "pairing": agent.config.pairing,  # what ran, named (issue 26): "autowisard + q" is the paper's
        "reward": agent.config.reward,
        "seed": seed,
        "cycles": cycles,
        "hits": hits,
        "hit_rate": hits / cycles,
        "forward_moves": forward,
        "forward_share": forward / cycles,
        "distance_m": float(np.int64(forward) * robot.step_m),
        "coverage": t.coverage,
        "states": states,
        "new_states": states - states_before,
        "cap_events": agent.states.cap_events,
        # what the robot keeps: the state maker's memory and the Q-table rows of the states it made
        "model_bytes": int(agent.states.memory_bytes()) + int(agent.q.table[:states].nbytes),
        "events": {name: int(t.events[k]) for k, name in enumerate(EVENT_NAMES)},
        "score_histogram": t.scores.tolist(),
        "class_sizes": class_sizes(agent),
        "states_curve": t.states_curve.tolist(),
        "hits_curve": t.hits_curve.tolist(),
        "forward_curve": t.forward_curve.tolist(),
        "curve_cycles": None if cycles <= MAX_CURVE_POINTS else curve_points(cycles).tolist(),
        "config": {
            **agent.config.to_dict(),
            "sim": {
                "step_m": robot.step_m,
                "spin_deg": robot.spin_deg,
                "radius_m": robot.radius_m,
                "max_range_m": robot.max_range_m,
                "beam_deg": robot.beam_deg,
            },
        },
        "version": __version__,
    }
    if elapsed_s is not None:
        m["timing"] = {"wall_s": elapsed_s, "cycles_per_s": cycles / elapsed_s if elapsed_s > 0 else None}
    return m


def read_without_timing(path: Path) -> dict[str, Any]:
    """A metrics.json without its wall-clock ``timing``: what two runs of one seed share, bit for bit."""
    m: dict[str, Any] = json.loads(Path(path).read_text())
    m.pop("timing", None)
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
