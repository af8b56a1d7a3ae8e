"""The hybrid agent on any Gymnasium environment (``wisardq gym``), in three parts:

- :mod:`~wisardq.hybrid.encoders`: observations to bit patterns, chosen from the observation space;
- :mod:`~wisardq.hybrid.config`: ``HybridConfig``, its schedules and the tuned ``GYM_PRESETS``;
- :mod:`~wisardq.hybrid.agent`: ``AutoWiSARDQAgent``, which trains and evaluates on an environment.
"""

from wisardq.hybrid.agent import (
    AutoWiSARDQAgent,
    EvalResult,
    StepsResult,
    TrainResult,
    missing_body_signals,
    pose_change,
)
from wisardq.hybrid.config import DEFAULT_CONFIG, GYM_PRESETS, SCHEDULES, HybridConfig, config_for
from wisardq.hybrid.encoders import BoxEncoder, ConcatEncoder, DiscreteEncoder, MultiBinaryEncoder, make_encoder

__all__ = [
    "DEFAULT_CONFIG",
    "GYM_PRESETS",
    "SCHEDULES",
    "AutoWiSARDQAgent",
    "BoxEncoder",
    "ConcatEncoder",
    "DiscreteEncoder",
    "EvalResult",
    "HybridConfig",
    "MultiBinaryEncoder",
    "StepsResult",
    "TrainResult",
    "config_for",
    "make_encoder",
    "missing_body_signals",
    "pose_change",
]
