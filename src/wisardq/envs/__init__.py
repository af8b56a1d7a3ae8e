"""Gymnasium environments of the paper's robots, registered on import (issue 5).

``import wisardq.envs`` registers

- ``wisardq/SonarRobot-v0``: :class:`~wisardq.envs.robot_env.SonarRobotEnv` (§IV, 500 cycles);
- ``wisardq/EV3Robot-v0``: :class:`~wisardq.envs.robot_env.EV3RobotEnv` (§V, 250 cycles);
- ``wisardq/RobotFile-v0``: :class:`~wisardq.envs.file_env.RobotFileEnv`, a robot file's robot on the general
  sensor model (``robot=FILE``; issue 27);

each with a ``vector_entry_point`` (:mod:`wisardq.envs.vector`) for ``gymnasium.make_vec``. Gymnasium
1.x loads no plugins by itself (its registry has no entry-point hook any more), so either import
this module first or name it in the id: ``gymnasium.make("wisardq.envs:wisardq/SonarRobot-v0")``.
``import wisardq`` alone does not import Gymnasium.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from wisardq.envs.file_env import RobotFileEnv
from wisardq.envs.robot_env import EV3RobotEnv, SonarRobotEnv
from wisardq.envs.vector import EV3RobotVectorEnv, SonarRobotVectorEnv

SONAR_ID = "wisardq/SonarRobot-v0"
EV3_ID = "wisardq/EV3Robot-v0"
ENV_IDS = (SONAR_ID, EV3_ID)  # the paper's robots; a robot file's needs robot=...
FILE_ID = "wisardq/RobotFile-v0"

if SONAR_ID not in registry:
    register(
        id=SONAR_ID,
        entry_point="wisardq.envs.robot_env:SonarRobotEnv",
        vector_entry_point="wisardq.envs.vector:SonarRobotVectorEnv",
        max_episode_steps=500,  # the paper's run length in simulation (§IV-B)
    )
if EV3_ID not in registry:
    register(
        id=EV3_ID,
        entry_point="wisardq.envs.robot_env:EV3RobotEnv",
        vector_entry_point="wisardq.envs.vector:EV3RobotVectorEnv",
        max_episode_steps=250,  # the paper's EV3 run length (§VI)
    )
if FILE_ID not in registry:
    register(id=FILE_ID, entry_point="wisardq.envs.file_env:RobotFileEnv", max_episode_steps=500)

__all__ = [
    "ENV_IDS", "EV3_ID", "FILE_ID", "SONAR_ID",
    "EV3RobotEnv", "EV3RobotVectorEnv", "RobotFileEnv", "SonarRobotEnv", "SonarRobotVectorEnv",
]  # fmt: skip
