"""Vector versions of the robot environments, backed by the parallel kernel :func:`~wisardq.envs.kernels.step_batch`.

``gymnasium.make_vec("wisardq/SonarRobot-v0", num_envs=N)`` builds :class:`SonarRobotVectorEnv`
(the ``vector_entry_point``). It behaves exactly as ``SyncVectorEnv`` over N single environments
(tested): sub-environment i is seeded with ``seed + i``, and autoreset is ``NEXT_STEP`` - the step
after a truncation resets that robot (its action is ignored, reward 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from wisardq.encoding import PATTERN_BITS
from wisardq.rl.rewards import NO_SPIN, RewardTable
from wisardq.sim.world import World

from .kernels import step_batch
from .robot_env import RobotConfig, body_params


class _RobotVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"]}  # noqa: RUF012
    KIND = "sonar13"
    DEFAULT_WORLD = "env1"
    DEFAULT_STEPS = 500

    def __init__(
        self,
        num_envs: int = 1,
        world: World | str | Path | None = None,
        *,
        max_episode_steps: int | None = None,
        observation: str = "ranges",
        threshold: float | None = None,
        rewards: RewardTable | Mapping[str, float] | None = None,
        random_start: bool = False,
        render_mode: str | None = None,
        preset: str | None = None,
        step_m: float | None = None,
        spin_deg: float | None = None,
        radius_m: float | None = None,
        max_range_m: float | None = None,
        touch_reach_m: float | None = None,
        beam_deg: float | None = None,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"the vector environment renders only 'rgb_array', got {render_mode!r}")
        params = body_params(self.KIND, step_m, spin_deg, radius_m, max_range_m, touch_reach_m, beam_deg)
        self.cfg = RobotConfig(
            self.KIND, world if world is not None else self.DEFAULT_WORLD, observation, threshold, rewards,
            random_start, params, preset,
        )  # fmt: skip
        self.world = self.cfg.world
        self.num_envs = num_envs
        self.max_episode_steps = int(max_episode_steps) if max_episode_steps is not None else self.DEFAULT_STEPS
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
        self.render_mode = render_mode
        from gymnasium import spaces

        self.single_observation_space = self.cfg.observation_space()
        self.single_action_space = spaces.Discrete(3)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._poses = np.zeros((num_envs, 3), dtype=np.float64)
        self._last_spin = np.full(num_envs, NO_SPIN, dtype=np.int64)
        self._steps = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=np.bool_)
        self._sensors = np.zeros((num_envs, self.cfg.n_sensors), dtype=np.float64)
        self._bits = np.zeros((num_envs, PATTERN_BITS), dtype=np.uint8)
        self._rewards = np.zeros(num_envs, dtype=np.float64)
        self._hits = np.zeros(num_envs, dtype=np.bool_)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._started = False

    def _rng(self, i: int, seed: int | None) -> np.random.Generator:
        # Env.reset's contract per sub-environment: a seed reseeds, None keeps (or creates) the generator.
        if seed is not None or self._rngs[i] is None:
            self._rngs[i] = seeding.np_random(seed)[0]
        rng = self._rngs[i]
        assert rng is not None
        return rng

    def _place(self, i: int, seed: int | None, options: dict[str, Any] | None) -> None:
        self._poses[i] = self.cfg.start_pose(self._rng(i, seed), options)
        self._last_spin[i] = NO_SPIN
        self._steps[i] = 0

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        for i, s in enumerate(seeds):
            self._place(i, s, options)
        self._run(np.zeros(self.num_envs, dtype=np.int64), np.ones(self.num_envs, dtype=np.bool_))
        self._autoreset[:] = False
        self._started = True
        return self._obs(), self._info()

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or not self.action_space.contains(a.astype(np.int64)):
            raise ValueError(f"actions must be {self.num_envs} integers in {{0, 1, 2}}, got {actions!r}")
        sense_only = self._autoreset.copy()
        for i in np.flatnonzero(sense_only):
            self._place(int(i), None, None)
        self._run(a.astype(np.int64), sense_only)
        self._steps[~sense_only] += 1
        truncated = (~sense_only) & (self._steps >= self.max_episode_steps)
        self._autoreset = truncated.copy()
        terminated = np.zeros(self.num_envs, dtype=np.bool_)
        return self._obs(), self._rewards.copy(), terminated, truncated, self._info()

    def _run(self, actions: np.ndarray, sense_only: np.ndarray) -> None:
        step_batch(
            self.world.index, self._poses, actions, sense_only, self.cfg.rows, self.cfg.rewards,
            self._last_spin, self._sensors, self._bits, self._rewards, self._hits,
        )  # fmt: skip

    def _obs(self) -> np.ndarray:
        return self.cfg.obs(self._sensors, self._bits)

    def _info(self) -> dict[str, Any]:
        ones = np.ones(self.num_envs, dtype=np.bool_)
        return {
            "hit": self._hits.copy(), "_hit": ones, "pose": self._poses.copy(), "_pose": ones.copy(),
            "bits": self._bits.copy(), "_bits": ones.copy(),
        }  # fmt: skip

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode is None:
            return None
        from wisardq.sim.render import render_rgb

        r = self.cfg.robot.radius_m
        return tuple(render_rgb(self.world, tuple(p), radius=r, size_px=400) for p in self._poses)


class SonarRobotVectorEnv(_RobotVectorEnv):
    """N :class:`~wisardq.envs.robot_env.SonarRobotEnv` robots (same arguments, plus ``num_envs`` and
    ``max_episode_steps``, default 500) in one world, stepped by one parallel compiled call."""

    KIND = "sonar13"
    DEFAULT_WORLD = "env1"
    DEFAULT_STEPS = 500


class EV3RobotVectorEnv(_RobotVectorEnv):
    """N :class:`~wisardq.envs.robot_env.EV3RobotEnv` robots (``max_episode_steps`` default 250)."""

    KIND = "ev3"
    DEFAULT_WORLD = "ev3-arena"
    DEFAULT_STEPS = 250
