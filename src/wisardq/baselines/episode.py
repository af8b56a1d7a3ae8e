"""One run of one controller: its environment, its loop and the figures of the run.

Shared by the comparison (:mod:`wisardq.baselines.compare`), DQN (:mod:`wisardq.baselines.dqn`) and
the learning benchmark's yardstick (:func:`wisardq.experiments.navigation.reactive_reference`), so
that every controller is measured by the same rules.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from wisardq.baselines.policies import Policy
from wisardq.output.metrics import COVERAGE_CELL_M
from wisardq.robot import FORWARD
from wisardq.sim.world import World, coverage_cells


@dataclass
class RunFigures:
    method: str
    world: str
    robot: str
    seed: int
    cycles: int
    hit_rate: float
    forward_share: float
    coverage: float
    states: int | None
    model_bytes: int
    wall_s: float


def make_env(world: World | str, kind: str, cycles: int) -> Any:
    from gymnasium.wrappers import TimeLimit

    from wisardq.envs import EV3RobotEnv, SonarRobotEnv

    cls = SonarRobotEnv if kind == "sonar13" else EV3RobotEnv
    return TimeLimit(cls(world), max_episode_steps=cycles)


def coverage_of(world: World, radius: float, poses: np.ndarray) -> float:
    """The share of free cells the centre entered (the rule of :func:`wisardq.output.metrics.coverage`)."""
    free = coverage_cells(world, COVERAGE_CELL_M, radius=radius)
    ny, nx = free.shape
    i = np.clip((poses[:, 0] // COVERAGE_CELL_M).astype(np.int64), 0, nx - 1)
    j = np.clip((poses[:, 1] // COVERAGE_CELL_M).astype(np.int64), 0, ny - 1)
    visited = np.zeros_like(free)
    visited[j, i] = True
    n_free = int(free.sum())
    return float((visited & free).sum() / n_free) if n_free else 0.0


def figures(method: str, env: Any, seed: int, poses: list[np.ndarray], actions: list[int], hits: list[bool],
            states: int | None, model_bytes: int, wall_s: float) -> RunFigures:  # fmt: skip
    u = env.unwrapped
    a, h = np.asarray(actions), np.asarray(hits, dtype=bool)
    return RunFigures(
        method=method, world=u.world.name, robot=u.KIND, seed=seed, cycles=int(a.size),
        hit_rate=float(h.mean()), forward_share=float(((a == FORWARD) & ~h).mean()),
        coverage=coverage_of(u.world, u.cfg.robot.radius_m, np.asarray(poses)), states=states,
        model_bytes=int(model_bytes), wall_s=wall_s,
    )  # fmt: skip


def run_policy(policy_cls: type[Policy], world: World | str, kind: str, cycles: int, seed: int,
               window: int | None = None) -> RunFigures:  # fmt: skip
    """One run of ``cycles`` cycles: the policy acts and learns online from the first reading.

    With ``window``, the figures are those of the last ``window`` cycles only.
    """
    env = make_env(world, kind, cycles)
    obs, info = env.reset(seed=seed)
    start = time.perf_counter()
    policy = policy_cls(kind, seed)
    policy.start(obs, info)
    poses, actions, hits = [info["pose"]], [], []
    truncated = False
    while not truncated:
        a = policy.act()
        obs, r, terminated, truncated, info = env.step(a)
        assert not terminated  # a continuing task
        policy.feedback(a, float(r), obs, info)
        poses.append(info["pose"])
        actions.append(a)
        hits.append(bool(info["hit"]))
    wall = time.perf_counter() - start
    if window is not None:
        poses, actions, hits = poses[-window - 1 :], actions[-window:], hits[-window:]
    return figures(policy_cls.name, env, seed, poses, actions, hits, policy.n_states, policy.model_bytes(), wall)
