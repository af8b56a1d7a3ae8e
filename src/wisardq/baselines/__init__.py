"""Baselines for the paper's robot task (issue 5): what does AutoWiSARD + Q-learning buy?

All run on the same environments (:mod:`wisardq.envs`), worlds, bodies, cycles and seeds as the
paper's experiment, and report the same figures (:mod:`wisardq.baselines.compare`):

- :class:`~wisardq.baselines.policies.RandomPolicy` - uniform actions;
- :class:`~wisardq.baselines.policies.ReactivePolicy` - hand-written rules: turn away from the nearer side;
- :class:`~wisardq.baselines.policies.TabularQPolicy` - Q-learning where every distinct 30-bit
  pattern is its own state (the ablation of AutoWiSARD's generalisation);
- :class:`~wisardq.baselines.policies.SelfLearningPolicy` - the paper's agent itself;
- :func:`~wisardq.baselines.dqn.run_dqn` - DQN from Stable-Baselines3 (optional extra ``[baselines]``).
"""

from wisardq.baselines.policies import (
    POLICIES,
    Policy,
    RandomPolicy,
    ReactivePolicy,
    SelfLearningPolicy,
    TabularQPolicy,
)

__all__ = ["POLICIES", "Policy", "RandomPolicy", "ReactivePolicy", "SelfLearningPolicy", "TabularQPolicy"]
