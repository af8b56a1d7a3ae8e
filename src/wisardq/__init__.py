"""wisardq: self-learning robot navigation with AutoWiSARD and Q-learning.

AutoWiSARD (an unsupervised WiSARD weightless neural network) invents the robot's states from raw
binary sensor patterns; Q-learning learns an action for each state it invents.
"""

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import PRESETS, AgentConfig, preset
from wisardq.rl.qlearning import QConfig, QLearner
from wisardq.rng import SplitMix64
from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig
from wisardq.wnn.wisard import WiSARD

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "AgentConfig",
    "AutoWiSARD",
    "AutoWiSARDConfig",
    "QConfig",
    "QLearner",
    "SelfLearningAgent",
    "SplitMix64",
    "WiSARD",
    "__version__",
    "preset",
]
