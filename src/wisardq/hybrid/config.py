"""The hybrid agent's configuration (:class:`HybridConfig`): encoder, state maker, learner, the
schedules of exploration and learning rate over training episodes, and :data:`GYM_PRESETS`, the tuned
defaults per environment id (measured in docs/gym.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from wisardq.config.presets import EV3_INTRINSIC, PRESETS
from wisardq.rl.intrinsic import REWARD_MODES, IntrinsicConfig
from wisardq.rl.learners import LEARNERS, LearnerOptions
from wisardq.rl.schedule import SCHEDULES, over_episodes
from wisardq.wnn.autowisard import SCORES
from wisardq.wnn.leader import DEFAULT_RADIUS
from wisardq.wnn.state_makers import STATE_MAKERS, StateMakerOptions


@dataclass(frozen=True)
class HybridConfig:
    """Settings of :class:`AutoWiSARDQAgent`; defaults are the paper's where it has one (Tables 3, 6).

    :param resolution: thermometer bits per Box dimension (an int for all, or one per dimension; 0 drops it).
    :param bounds: (low, high) per Box dimension, or None to keep the space's bound (needed where it is infinite).
    :param copies: one-hot copies for Discrete observations.
    :param tuple_size: AutoWiSARD tuple size n (paper default 2, docs/calibration.md).
    :param w_min, w_max: AutoWiSARD learning window as fractions of N (0.7 / 0.87 calibrated for the robot).
    :param theta: AutoWiSARD learning-control constant (None = always train inside the window).
    :param score: AutoWiSARD's class score, ``"fired"`` (the paper) or ``"relative"`` (docs/autowisard.md #7).
    :param max_classes: class cap (= Q-table rows).
    :param alpha, gamma: Q-learning rate and discount (Table 3: 0.1, 0.9); ``alpha_end`` < alpha decays it.
    :param epsilon_start, epsilon_end, decay_episodes, schedule: exploration schedule over training
        episodes: ``constant`` (epsilon_start throughout), ``linear`` or ``exponential`` from start to
        end over ``decay_episodes`` (Table 3's 0.1 is ``constant`` 0.1).
    :param episodes: default training episodes for ``wisardq gym``.
    :param eval_episodes: default greedy evaluation episodes for ``wisardq gym``.
    :param target: the evaluation figure that counts as solved (mean return; FrozenLake: success rate).
    :param state_maker: one of :data:`~wisardq.wnn.state_makers.STATE_MAKERS` (default the paper's
        ``autowisard``); each is sized from the encoder's bits and ``max_classes``.
    :param learner: one of :data:`~wisardq.rl.learners.LEARNERS` (default the paper's ``q``).
    :param radius: the ``leader`` state maker's radius in bits (wnn/leader.py).
    :param lambda_: ``q-lambda``'s trace decay; ``planning_steps``: ``dyna-q``'s simulated updates per step.
    :param reward: ``"table"`` (the environment's own reward) or ``"intrinsic"`` (the robot's, module docstring).
    :param intrinsic: the intrinsic reward's weights (an :class:`~wisardq.rl.intrinsic.IntrinsicConfig`, or a
        dict of its fields); :func:`config_for` gives each robot environment its body's preset weights.
    """

    resolution: int | tuple[int, ...] = 8
    bounds: tuple[tuple[float, float] | None, ...] | None = None
    copies: int = 1
    tuple_size: int = 2
    w_min: float = 0.7
    w_max: float = 0.87
    theta: float | None = None
    score: str = "fired"
    max_classes: int = 256
    alpha: float = 0.1
    alpha_end: float | None = None
    gamma: float = 0.9
    epsilon_start: float = 0.1
    epsilon_end: float = 0.1
    decay_episodes: int = 1
    schedule: str = "constant"
    episodes: int = 1_000
    eval_episodes: int = 100
    target: float | None = None
    state_maker: str = "autowisard"
    learner: str = "q"
    radius: int = DEFAULT_RADIUS
    lambda_: float = LearnerOptions.lambda_
    planning_steps: int = LearnerOptions.planning_steps
    reward: str = "table"
    intrinsic: IntrinsicConfig = field(default_factory=IntrinsicConfig)
    notes: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if self.reward not in REWARD_MODES:
            raise ValueError(f"reward must be one of {', '.join(REWARD_MODES)}, got {self.reward!r}")
        if isinstance(self.intrinsic, dict):  # from JSON: --set intrinsic={...}, a saved to_dict()
            names = {f.name for f in fields(IntrinsicConfig)}
            unknown = sorted(set(self.intrinsic) - names)
            if unknown:
                raise ValueError(f"intrinsic.{', '.join(unknown)}: unknown; expected {', '.join(sorted(names))}")
            object.__setattr__(self, "intrinsic", IntrinsicConfig(**self.intrinsic))
        if not isinstance(self.intrinsic, IntrinsicConfig):
            raise ValueError(f"intrinsic must be an IntrinsicConfig or a dict of its fields, got {self.intrinsic!r}")
        if not isinstance(self.state_maker, str) or self.state_maker not in STATE_MAKERS:
            raise ValueError(f"state_maker must be one of {', '.join(STATE_MAKERS)}, got {self.state_maker!r}")
        if not isinstance(self.learner, str) or self.learner not in LEARNERS:
            raise ValueError(f"learner must be one of {', '.join(LEARNERS)}, got {self.learner!r}")
        self.state_options()  # radius: ValueError naming it
        self.learner_options()  # lambda_, planning_steps: ValueError naming them
        if self.score not in SCORES:
            raise ValueError(f"score must be one of {', '.join(SCORES)}, got {self.score!r}")
        if self.schedule not in SCHEDULES:
            raise ValueError(f"schedule must be one of {', '.join(SCHEDULES)}, got {self.schedule!r}")
        for name in ("epsilon_start", "epsilon_end", "alpha", "gamma"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {v}")
        if self.alpha_end is not None and not 0.0 <= self.alpha_end <= 1.0:
            raise ValueError(f"alpha_end must be in [0, 1], got {self.alpha_end}")
        if self.decay_episodes < 1 or self.episodes < 1:
            raise ValueError("decay_episodes and episodes must be >= 1")

    def state_options(self) -> StateMakerOptions:
        return StateMakerOptions(radius=self.radius)

    def learner_options(self) -> LearnerOptions:
        return LearnerOptions(lambda_=self.lambda_, planning_steps=self.planning_steps)

    def epsilon(self, episode: int) -> float:
        return over_episodes(self.schedule, self.epsilon_start, self.epsilon_end, episode, self.decay_episodes)

    def alpha_at(self, episode: int) -> float:
        if self.alpha_end is None:
            return self.alpha
        kind = self.schedule if self.schedule != "constant" else "linear"
        return over_episodes(kind, self.alpha, self.alpha_end, episode, self.decay_episodes)

    def to_dict(self) -> dict[str, Any]:
        """The fields; ``reward`` and ``intrinsic`` only in intrinsic mode (table runs print what they did before)."""
        d = asdict(self)
        if self.reward == "table":
            del d["reward"], d["intrinsic"]
        return d


# Tuned defaults per environment id (docs/gym.md has the measured figures and the reasons).
GYM_PRESETS: dict[str, HybridConfig] = {
    # 16 one-hot cells: any two differ in 2 of 16 bits, so a window W_min = 0.9 N gives every cell its
    # own class (AutoWiSARD reduces to a table here), as does a leader radius of 1 bit; gamma near 1
    # because the only reward is the goal.
    "FrozenLake-v1": HybridConfig(
        copies=1, w_min=0.9, w_max=1.0, max_classes=16, alpha=0.1, alpha_end=0.01, gamma=0.99,
        epsilon_start=1.0, epsilon_end=0.01, decay_episodes=8_000, schedule="linear", episodes=10_000,
        eval_episodes=1_000, target=0.70, radius=1, notes="one class per cell",
    ),
    # Pole angle and angular velocity decide; cart position and velocity get 0 bits. Bounds where the
    # space is infinite: velocities that a balancing pole does not leave.
    "CartPole-v1": HybridConfig(
        resolution=(0, 0, 5, 2), bounds=(None, None, (-0.21, 0.21), (-0.87, 0.87)), w_min=0.8, w_max=1.0,
        max_classes=64, alpha=0.5, alpha_end=0.1, gamma=0.99, epsilon_start=1.0, epsilon_end=0.01,
        decay_episodes=300, schedule="exponential", episodes=500, target=195.0,
        notes="pole angle 6 x angular velocity 3",
    ),
}
DEFAULT_CONFIG = HybridConfig(
    alpha=0.1, gamma=0.99, epsilon_start=1.0, epsilon_end=0.05, decay_episodes=500, schedule="linear"
)
# The robot environments: the generic defaults, with the body's intrinsic weights (those of the robot
# agent's presets: nav for the sonar robot, nav-ev3 / paper-ev3 for the EV3; docs/rewards.md).
GYM_PRESETS["wisardq/SonarRobot-v0"] = replace(DEFAULT_CONFIG, intrinsic=PRESETS["nav"].intrinsic)
GYM_PRESETS["wisardq/EV3Robot-v0"] = replace(DEFAULT_CONFIG, intrinsic=EV3_INTRINSIC)


def config_for(env_id: str) -> HybridConfig:
    """The preset for ``env_id`` (matched without the namespace/version too), else the generic default."""
    return GYM_PRESETS.get(env_id, DEFAULT_CONFIG)
