"""Reinforcement learning: the growing Q-table and the paper's reward tables."""

from wisardq.rl.qlearning import QConfig, QLearner
from wisardq.rl.rewards import TABLE2_SIM, TABLE5_EV3, RewardTable

__all__ = ["TABLE2_SIM", "TABLE5_EV3", "QConfig", "QLearner", "RewardTable"]
