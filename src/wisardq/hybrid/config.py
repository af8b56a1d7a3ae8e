"""The hybrid agent's configuration (:class:`HybridConfig`): encoder, state maker, learner, the
schedules of exploration and learning rate over training episodes, and :data:`GYM_PRESETS`, the tuned
defaults per environment id (measured in docs/gym.md).

What a field accepts is declared once, in the pydantic model :class:`_Rules` (a range, a list of
names); :class:`HybridConfig` is checked against it when it is made (also by ``dataclasses.replace``)
and keeps its values as they were given. A refused value raises :class:`~wisardq.errors.UsageError`
(a ``ValueError``) naming each field and what it takes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, ValidationError

from wisardq.config.presets import EV3_INTRINSIC, PRESETS
from wisardq.errors import UsageError
from wisardq.files.yaml_schema import shown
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
        end over ``decay_episodes`` (Table 3's 0.1 is ``constant`` 0.1; :func:`~wisardq.rl.schedule.over_episodes`).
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
        object.__setattr__(self, "intrinsic", _checked(self))  # a dict of weights becomes an IntrinsicConfig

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


# -- what each field accepts -------------------------------------------------------------------------


def _intrinsic(v: Any) -> IntrinsicConfig:
    """The weights as an :class:`IntrinsicConfig`: one, or a dict of its fields (from JSON: ``--set
    intrinsic={...}``, a saved ``to_dict()``), which then checks its own values."""
    if isinstance(v, dict):
        names = {f.name for f in fields(IntrinsicConfig)}
        unknown = sorted(set(v) - names)
        if unknown:
            raise ValueError(f"intrinsic.{', '.join(unknown)}: unknown; expected {', '.join(sorted(names))}")
        return IntrinsicConfig(**v)
    if not isinstance(v, IntrinsicConfig):
        raise ValueError(f"intrinsic must be an IntrinsicConfig or a dict of its fields, got {v!r}")
    return v


_CHOICES = {"reward": REWARD_MODES, "state_maker": STATE_MAKERS, "learner": LEARNERS, "score": SCORES,
            "schedule": SCHEDULES}  # fmt: skip
_Rate = Annotated[float, Field(ge=0.0, le=1.0)]
_Count = Annotated[int, Field(ge=1)]
if TYPE_CHECKING:  # mypy sees strings; pydantic, the names each field takes
    _Reward: TypeAlias = str
    _StateMaker: TypeAlias = str
    _Learner: TypeAlias = str
    _Score: TypeAlias = str
    _Schedule: TypeAlias = str
else:
    _Reward, _StateMaker, _Learner, _Score, _Schedule = (Literal[names] for names in _CHOICES.values())


class _Rules(BaseModel):
    """The fields of :class:`HybridConfig` that it checks, and what each takes (strict: a number is not a
    bool or a string, a count not a float). The others are checked by what they configure (the encoder,
    AutoWiSARD); ``radius``, ``lambda_`` and ``planning_steps`` by their options' own classes."""

    model_config = ConfigDict(strict=True, extra="ignore", frozen=True, from_attributes=True)

    reward: _Reward
    intrinsic: Annotated[IntrinsicConfig, PlainValidator(_intrinsic)]
    state_maker: _StateMaker
    learner: _Learner
    score: _Score
    schedule: _Schedule
    epsilon_start: _Rate
    epsilon_end: _Rate
    alpha: _Rate
    gamma: _Rate
    alpha_end: _Rate | None
    decay_episodes: _Count
    episodes: _Count


_EXPECTED = {  # what each field takes, in the words of a refusal
    **{name: f"one of {', '.join(choices)}" for name, choices in _CHOICES.items()},
    **dict.fromkeys(("epsilon_start", "epsilon_end", "alpha", "gamma", "alpha_end"), "in [0, 1]"),
    **dict.fromkeys(("decay_episodes", "episodes"), "an integer >= 1"),
}


def _problem(err: Any) -> str:
    """One refusal of :class:`_Rules`, worded ``FIELD must be WHAT, got VALUE`` (or as the check raised it)."""
    name = str(err["loc"][0])
    if err["type"] == "value_error":  # _intrinsic's or IntrinsicConfig's own message, which names the key
        return str(err["ctx"]["error"])
    return f"{name} must be {_EXPECTED[name]}, got {shown(err['input'])}"


def _checked(cfg: HybridConfig) -> IntrinsicConfig:
    """Check ``cfg`` against :class:`_Rules` and its options; its weights as an :class:`IntrinsicConfig`.

    :raises UsageError: every refused field, one after the other (``; ``), each named with what it takes.
    """
    problems: list[str] = []
    intrinsic = cfg.intrinsic
    try:
        intrinsic = _Rules.model_validate(cfg).intrinsic
    except ValidationError as exc:
        problems += [_problem(err) for err in exc.errors()]
    for options in (cfg.state_options, cfg.learner_options):
        try:
            options()  # radius; lambda_, planning_steps: a ValueError naming them
        except ValueError as e:
            problems.append(str(e))
    if problems:
        raise UsageError("; ".join(problems))
    return intrinsic


# -- the tuned defaults ------------------------------------------------------------------------------

DEFAULT_CONFIG = HybridConfig(
    alpha=0.1, gamma=0.99, epsilon_start=1.0, epsilon_end=0.05, decay_episodes=500, schedule="linear"
)
# Tuned defaults per environment id (docs/gym.md has the measured figures and the reasons), read-only.
GYM_PRESETS: Mapping[str, HybridConfig] = MappingProxyType({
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
    # The robot environments: the generic defaults, with the body's intrinsic weights (those of the robot
    # agent's presets: nav for the sonar robot, nav-ev3 / paper-ev3 for the EV3; docs/rewards.md).
    "wisardq/SonarRobot-v0": replace(DEFAULT_CONFIG, intrinsic=PRESETS["nav"].intrinsic),
    "wisardq/EV3Robot-v0": replace(DEFAULT_CONFIG, intrinsic=EV3_INTRINSIC),
})  # fmt: skip


def config_for(env_id: str) -> HybridConfig:
    """The preset for ``env_id`` (the exact id, namespace and version included), else the generic default."""
    return GYM_PRESETS.get(env_id, DEFAULT_CONFIG)
