"""wisardq: self-learning robot navigation with AutoWiSARD and Q-learning.

AutoWiSARD (an unsupervised WiSARD weightless neural network) invents the robot's states from raw
binary sensor patterns; Q-learning learns an action for each state it invents.

The names below are the public API, grouped as Gymnasium's ``__init__`` groups its own. They are
imported on first use (PEP 562), so ``import wisardq`` and the command line's warm start load
nothing they do not need. The layers, lowest first, are in docs/architecture.md.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# name -> the module that defines it (or "module:attribute" when the public name differs)
_EXPORTS = {
    # the loop and the simulator
    "simulate": "wisardq.loop.session",
    "simulate_batch": "wisardq.loop.session",
    "Session": "wisardq.loop.session",
    "resolve_world": "wisardq.loop.session",
    "World": "wisardq.sim.world",
    "load_world": "wisardq.sim.world",
    # the body seam: what a robot senses and does (simulator, TCP bridge, EV3 hardware)
    "Robot": "wisardq.robot",
    "Outcome": "wisardq.robot",
    "Reading": "wisardq.robot",
    "SonarReading": "wisardq.robot",
    "EV3Reading": "wisardq.robot",
    # knowledge: what a robot learned, saved and loaded (docs/knowledge.md)
    "load_knowledge": "wisardq.knowledge:load",
    "save_knowledge": "wisardq.knowledge:save",
    # configuration
    "preset": "wisardq.config.presets",
    "PRESETS": "wisardq.config.presets",
    "AgentConfig": "wisardq.config.presets",
    # the agent and its learners
    "SelfLearningAgent": "wisardq.agent",
    "AutoWiSARD": "wisardq.wnn.autowisard",
    "AutoWiSARDConfig": "wisardq.wnn.autowisard",
    "WiSARD": "wisardq.wnn.wisard",
    "QLearner": "wisardq.rl.qlearning",
    "QConfig": "wisardq.rl.qlearning",
    "SplitMix64": "wisardq.rng",
    # errors (wisardq.errors)
    "WisardqError": "wisardq.errors",
    "UsageError": "wisardq.errors",
    "KnowledgeError": "wisardq.errors",
    "WorldError": "wisardq.errors",
    "DiskError": "wisardq.errors",
}

__all__ = [  # the names of _EXPORTS, spelled out for linters and IDEs
    "PRESETS",
    "AgentConfig",
    "AutoWiSARD",
    "AutoWiSARDConfig",
    "DiskError",
    "EV3Reading",
    "KnowledgeError",
    "Outcome",
    "QConfig",
    "QLearner",
    "Reading",
    "Robot",
    "SelfLearningAgent",
    "Session",
    "SonarReading",
    "SplitMix64",
    "UsageError",
    "WiSARD",
    "WisardqError",
    "World",
    "WorldError",
    "__version__",
    "load_knowledge",
    "load_world",
    "preset",
    "resolve_world",
    "save_knowledge",
    "simulate",
    "simulate_batch",
]


def __getattr__(name: str) -> Any:
    """Import a public name on first use and keep it (PEP 562)."""
    where = _EXPORTS.get(name)
    if where is None:
        raise AttributeError(f"module 'wisardq' has no attribute {name!r}")
    module, _, attribute = where.partition(":")
    value = getattr(importlib.import_module(module), attribute or name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


if TYPE_CHECKING:  # what a type checker and an IDE see
    from wisardq.agent import SelfLearningAgent
    from wisardq.config.presets import PRESETS, AgentConfig, preset
    from wisardq.errors import DiskError, KnowledgeError, UsageError, WisardqError, WorldError
    from wisardq.knowledge import load as load_knowledge
    from wisardq.knowledge import save as save_knowledge
    from wisardq.loop.session import Session, resolve_world, simulate, simulate_batch
    from wisardq.rl.qlearning import QConfig, QLearner
    from wisardq.rng import SplitMix64
    from wisardq.robot import EV3Reading, Outcome, Reading, Robot, SonarReading
    from wisardq.sim.world import World, load_world
    from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig
    from wisardq.wnn.wisard import WiSARD
