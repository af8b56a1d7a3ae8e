"""A robot file's robot as a Gymnasium environment (``wisardq/RobotFile-v0``; issue 27, docs/robots.md).

The paper's robots have :mod:`wisardq.envs.robot_env`; a robot file on the general sensor model (any
sensors, a thermometer or threshold encoding, seeded noise) runs here, through the same
:class:`~wisardq.sim.file_robot.FileRobot` that ``wisardq run --robot FILE`` drives, so the spaces are
sized from the file.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from wisardq.config.presets import PRESETS
from wisardq.rl.rewards import NO_SPIN, TABLE2_SIM, RewardTable, next_last_spin, reward
from wisardq.rng import SplitMix64, derive_seed
from wisardq.robot import ACTIONS
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot_file import NOISE_STREAM, RobotDef, load_robot
from wisardq.sim.world import World, load_world

from .robot_env import OBSERVATIONS, draw_free_pose


class RobotFileEnv(gym.Env[np.ndarray, np.int64]):
    """A robot described by a robot file, in a 2-D world.

    **Actions** ``Discrete(3)``: 0 forward (the file's ``step_m``), 1 spin left, 2 spin right (its
    ``spin_deg``). A blocked forward move is undone: a *hit* (or, with ``hit: bumper``, a pressed bumper).

    **Observation** ``"bits"`` (default): ``MultiBinary(P)``, the P bits the file's encoding makes of a
    reading, as the agent sees it; ``"ranges"``: ``Box(0, R, (K,), float32)``, the K sensors' values
    (metres from the body; a bumper 0 or 1) after the file's noise, R the longest range.

    **Reward** Table 2's rules (a hit; a free forward move; a spin the same way as the last one or the
    other way) with ``rewards=`` (a :class:`~wisardq.rl.rewards.RewardTable` or a mapping of its four
    keys), else ``preset=``'s table, else Table 2's values.

    **Episodes** Continuing: never terminated; the registered id truncates after 500 steps.

    **Start and noise** as :class:`~wisardq.envs.robot_env.SonarRobotEnv` (the world's start pose unless
    ``random_start``); ``reset(seed=s)`` also seeds the sensor noise as ``wisardq run --seed s`` does (stream
    5 of the seed), so with the world's start pose the env steps as that run does, cycle for cycle.

    :param robot: a robot file (path), a built-in robot's name, or a :class:`RobotDef`.
    :param world: built-in world name or YAML path (default ``"env1"``), or a :class:`World`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}  # noqa: RUF012

    def __init__(
        self,
        robot: str | Path | RobotDef,
        world: World | str | Path | None = None,
        *,
        observation: str = "bits",
        rewards: RewardTable | Mapping[str, float] | None = None,
        preset: str | None = None,
        random_start: bool = False,
        render_mode: str | None = None,
    ) -> None:
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)}, got {observation!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self.robot_def = robot if isinstance(robot, RobotDef) else load_robot(robot)
        self.world = world if isinstance(world, World) else load_world(world if world is not None else "env1")
        self.body = FileRobot(self.world, self.robot_def)
        if rewards is not None and not isinstance(rewards, RewardTable):
            rewards = RewardTable.from_mapping(rewards)
        if rewards is None and preset is not None:
            if preset not in PRESETS:
                raise ValueError(f"unknown preset {preset!r}; expected one of: {', '.join(PRESETS)}")
            rewards = PRESETS[preset].rewards
        self.reward_table = rewards if rewards is not None else TABLE2_SIM
        self._rewards = self.reward_table.as_array()
        self.observation = observation
        self.random_start = bool(random_start)
        self.render_mode = render_mode
        n_sensors = len(self.robot_def.sensors)
        self.observation_space: spaces.Space[Any] = (
            spaces.MultiBinary(self.robot_def.pattern_bits) if observation == "bits"
            else spaces.Box(0.0, np.float32(max(self.body.max_range_m, 1.0)), shape=(n_sensors,), dtype=np.float32)
        )  # fmt: skip
        self.action_space = spaces.Discrete(len(ACTIONS))
        self._last_spin = NO_SPIN
        self._reading = self.body.sense()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:  # the noise of wisardq run --seed SEED
            self.body.noise_rng = SplitMix64(derive_seed(seed, NOISE_STREAM))
            self.body.last_reading[:] = np.nan
        opts = options or {}
        pose = opts.get("pose")
        if pose is None and (self.world.start is None or opts.get("random_start", self.random_start)):
            pose = draw_free_pose(self.world, self.body.radius_m, self.np_random)
        self.body.reset(None if pose is None else (float(pose[0]), float(pose[1]), float(pose[2])))
        self._last_spin = NO_SPIN
        self._reading = self.body.sense()
        return self._obs(), self._info(False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0 (forward), 1 (spin left) or 2 (spin right), got {action!r}")
        a = int(action)
        hit = self.body.act(a).hit
        r = float(reward(self._rewards, a, self._last_spin, hit))
        self._last_spin = next_last_spin(a, self._last_spin)
        self._reading = self.body.sense()
        return self._obs(), r, False, False, self._info(hit)

    def _obs(self) -> np.ndarray:
        if self.observation == "bits":
            return self._reading.bits.astype(np.int8)
        return self._reading.values.astype(np.float32)

    def _info(self, hit: bool) -> dict[str, Any]:
        return {"hit": bool(hit), "pose": self.body.pose_array.copy(), "bits": self._reading.bits.copy()}

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from wisardq.sim.render import render_rgb  # pygame is imported only when drawing

        return render_rgb(self.world, self.body.pose, radius=self.body.radius_m, rays=self.body.ray_segments(),
                          size_px=600)  # fmt: skip
