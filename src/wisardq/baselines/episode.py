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
from wisardq.config.presets import DEFAULT_PRESET, FILE_ROBOT
from wisardq.output.metrics import COVERAGE_CELL_M
from wisardq.robot import FORWARD
from wisardq.sim.robot_file import RobotDef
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


def make_env(world: World | str, kind: str, cycles: int, robot: RobotDef | None = None) -> Any:
    """The environment of a run: the paper's body of ``kind``, or ``robot``'s (a Table 1 / Table 4 file on that
    body; for kind ``"file"``, a robot file on the general sensor model, rewarded by its default preset's table,
    which its agent learns with)."""
    from gymnasium.wrappers import TimeLimit

    from wisardq.envs import EV3RobotEnv, RobotFileEnv, SonarRobotEnv

    if kind == FILE_ROBOT:
        if robot is None:
            raise ValueError("a robot of kind 'file' needs its robot file")
        return TimeLimit(RobotFileEnv(robot, world, preset=DEFAULT_PRESET[FILE_ROBOT]), max_episode_steps=cycles)
    cls = SonarRobotEnv if kind == "sonar13" else EV3RobotEnv
    return TimeLimit(cls(world) if robot is None else cls(world, robot=robot), max_episode_steps=cycles)


def robot_record(robot: RobotDef) -> dict[str, Any]:
    """What the raw output records of a robot file a comparison ran: its name, file, digest, encoding, pattern bits."""
    return {"name": robot.name, "source": robot.source, "digest": robot.digest, "encoding": robot.encoding,
            "pattern_bits": robot.pattern_bits}  # fmt: skip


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
            states: int | None, model_bytes: int, wall_s: float,
            robot: RobotDef | None = None) -> RunFigures:  # fmt: skip
    """The figures of one run; ``robot`` (the robot file it ran, None: the paper's robot) names its robot."""
    from wisardq.envs import RobotFileEnv

    u = env.unwrapped
    a, h = np.asarray(actions), np.asarray(hits, dtype=bool)
    radius = u.body.radius_m if isinstance(u, RobotFileEnv) else u.cfg.robot.radius_m
    return RunFigures(
        method=method, world=u.world.name, robot=u.KIND if robot is None else robot.name, seed=seed, cycles=int(a.size),
        hit_rate=float(h.mean()), forward_share=float(((a == FORWARD) & ~h).mean()),
        coverage=coverage_of(u.world, radius, np.asarray(poses)), states=states,
        model_bytes=int(model_bytes), wall_s=wall_s,
    )  # fmt: skip


def run_policy(policy_cls: type[Policy], world: World | str, kind: str, cycles: int, seed: int,
               window: int | None = None, robot: RobotDef | None = None) -> RunFigures:  # fmt: skip
    """One run of ``cycles`` cycles: the policy acts and learns online from the first reading.

    With ``window``, the figures are those of the last ``window`` cycles only. ``robot``: the robot file the
    run's body is built from (:func:`make_env`; None: the paper's robot of ``kind``).
    """
    env = make_env(world, kind, cycles, robot)
    obs, info = env.reset(seed=seed)
    start = time.perf_counter()
    policy = policy_cls(kind, seed) if robot is None else policy_cls(kind, seed, robot=robot)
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
    return figures(policy_cls.name, env, seed, poses, actions, hits, policy.n_states, policy.model_bytes(), wall,
                   robot)  # fmt: skip
