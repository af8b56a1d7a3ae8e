"""The hybrid agent on any Gymnasium environment (``wisardq gym``): encoders from observations to
bit patterns, its configuration, and the agent (:mod:`~wisardq.hybrid.gym_agent`)."""
