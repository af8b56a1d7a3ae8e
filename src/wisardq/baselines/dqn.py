"""DQN from Stable-Baselines3 on ``SonarRobot-v0`` with the paper's budget (optional extra ``[baselines]``).

The budget is the paper's: one run of ``cycles`` cycles (500) of online experience from nothing,
and its figures are those of that run - the cycles DQN learns in, exactly as for the paper's agent.
Hyperparameters are SB3's defaults scaled to a 500-step budget (learning after 50 steps, one gradient
step per cycle, target network every 100 steps, exploration from 1.0 to the paper's 0.1 over the
first 10 % of cycles), gamma = 0.9 (Table 3), a 64-64 MLP on the 13 ranges.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from wisardq.baselines.episode import RunFigures, figures, make_env
from wisardq.sim.robot_file import RobotDef
from wisardq.sim.world import World

DQN_KWARGS: dict[str, Any] = {
    "learning_rate": 1e-3,
    "buffer_size": 10_000,
    "learning_starts": 50,
    "batch_size": 32,
    "gamma": 0.9,
    "train_freq": 1,
    "gradient_steps": 1,
    "target_update_interval": 100,
    "exploration_fraction": 0.1,
    "exploration_initial_eps": 1.0,
    "exploration_final_eps": 0.1,
    "policy_kwargs": {"net_arch": [64, 64]},
}


def run_dqn(world: World | str, cycles: int, seed: int, timesteps: int | None = None,
            robot: RobotDef | None = None) -> RunFigures:  # fmt: skip
    """Train DQN for ``timesteps`` (default ``cycles``) steps; the figures of its first ``cycles`` cycles.

    ``robot``: a Table 1 robot file whose body SonarRobot-v0 takes (``robot=``; None: the paper's).

    :raises ImportError: Stable-Baselines3 or torch is not installed (``pip install 'wisardq[baselines]'``).
    """
    import gymnasium as gym
    import torch
    from stable_baselines3 import DQN

    torch.set_num_threads(1)  # a small MLP: threads cost more than they give

    class Recorder(gym.Wrapper[Any, Any, Any, Any]):
        def __init__(self, env: Any) -> None:
            super().__init__(env)
            self.poses: list[np.ndarray] = []
            self.actions: list[int] = []
            self.hits: list[bool] = []

        def reset(self, **kwargs: Any) -> Any:
            obs, info = self.env.reset(**kwargs)
            if not self.poses:
                self.poses.append(info["pose"])
            return obs, info

        def step(self, action: Any) -> Any:
            obs, r, term, trunc, info = self.env.step(action)
            if len(self.actions) < cycles:
                self.actions.append(int(action))
                self.hits.append(bool(info["hit"]))
                self.poses.append(info["pose"])
            return obs, r, term, trunc, info

    env = Recorder(make_env(world, "sonar13", cycles, robot))
    start = time.perf_counter()
    model = DQN("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **DQN_KWARGS)
    model.learn(total_timesteps=timesteps if timesteps is not None else cycles)
    wall = time.perf_counter() - start
    size = sum(p.numel() * p.element_size() for p in model.q_net.parameters())
    return figures("dqn", env, seed, env.poses, env.actions, env.hits, None, int(size), wall, robot)
