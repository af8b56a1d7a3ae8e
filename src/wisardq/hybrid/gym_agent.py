"""AutoWiSARD + Q-learning on any Gymnasium environment with a Discrete action space (the paper's future work).

The robot's loop (Figure 7) generalised: an encoder chosen from the observation space turns each
observation into bits, AutoWiSARD invents a state for them, tabular Q-learning learns an action per
state. ``state_maker`` and ``learner`` swap either half for another (issue 16, "Other pairings"): any
of :data:`~wisardq.wnn.state_makers.STATE_MAKERS` with any of :data:`~wisardq.rl.learners.LEARNERS`,
made by the same factories as the robot's agent; the default pairing is the paper's. Encoders (:func:`make_encoder`):

- ``Box`` -> :class:`~wisardq.encoding.ThermometerEncoder` per dimension (``resolution`` bits each,
  0 drops a dimension) over the space's bounds, or over user-given ``bounds`` where they are infinite;
- ``Discrete`` -> :class:`~wisardq.encoding.OneHotEncoder` (``copies`` times);
- ``MultiBinary`` -> the bits as they are; ``Tuple`` / ``Dict`` -> their parts, concatenated.

Episodic environments differ from the robot's continuing task in one rule: a *terminated* step's
target is its reward alone (no bootstrap, the learner's ``update_terminal``); a truncated one
bootstraps as usual. Every reset starts a new episode for the learner (``end_episode``: SARSA's
pending action and Q(lambda)'s traces do not cross it). Exploration and the learning rate follow
schedules over training episodes (:class:`HybridConfig`): the learner's configuration carries the
episode's epsilon and alpha. Greedy evaluation does not learn: states come from the state maker's
``classify``.

``reward="intrinsic"`` (issue 16) ignores the environment's reward and learns from the one the robot
agent computes (:mod:`wisardq.rl.intrinsic`): the body's ``hit`` and the odometry of each step, taken
from the change of ``info["pose"]`` (moved = the distance between the poses, turned = the heading
change in (-180, 180]), and the state maker's score of the new reading. Only environments whose
``info`` carries ``hit`` and ``pose`` with wisardq's actions (0 forward, 1 / 2 spins) have these: the
robot environments of :mod:`wisardq.envs`. Every episode starts a new odometry frame (a fresh
:class:`~wisardq.rl.intrinsic.IntrinsicState`). Returns stay the environment's own; the intrinsic
ones are kept beside them.

:data:`GYM_PRESETS` holds the tuned defaults per environment id (measured in docs/gym.md).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

import numpy as np

from wisardq.config.presets import EV3_INTRINSIC, PRESETS
from wisardq.encoding import OneHotEncoder, ThermometerEncoder
from wisardq.rl import qlearning as Q
from wisardq.rl.intrinsic import REWARD_MODES, IntrinsicConfig, IntrinsicState
from wisardq.rl.learners import LEARNERS, LearnerOptions, make_learner
from wisardq.rl.qlearning import QConfig, QLearner
from wisardq.robot import FORWARD
from wisardq.wnn.autowisard import SCORES, AutoWiSARDConfig
from wisardq.wnn.leader import DEFAULT_RADIUS
from wisardq.wnn.state_makers import STATE_MAKERS, StateMaker, StateMakerOptions, make_state_maker
from wisardq.wnn.state_makers import max_score as best_possible_score

SCHEDULES = ("constant", "linear", "exponential")
EVAL_SEED_OFFSET = 1_000_003  # evaluation episodes use other env seeds than training ones
BODY_SIGNALS = ("hit", "pose")  # the info keys --reward intrinsic needs (wisardq.envs' robots have them)


# ----------------------------------------------------------------------------------- encoders


class BoxEncoder:
    """A Box observation as thermometer bits, one :class:`ThermometerEncoder` per kept dimension."""

    def __init__(
        self,
        low: np.ndarray,
        high: np.ndarray,
        resolution: int | Sequence[int] = 8,
        bounds: Sequence[tuple[float, float] | None] | None = None,
    ) -> None:
        lo = np.asarray(low, dtype=np.float64).ravel()
        hi = np.asarray(high, dtype=np.float64).ravel()
        d = lo.size
        res = [int(resolution)] * d if isinstance(resolution, int | np.integer) else [int(r) for r in resolution]
        if len(res) != d:
            raise ValueError(f"resolution needs one value per dimension ({d}), got {len(res)}")
        if any(r < 0 for r in res):
            raise ValueError(f"resolution values must be >= 0, got {res}")
        if bounds is not None and len(bounds) != d:
            raise ValueError(f"bounds needs one (low, high) or None per dimension ({d}), got {len(bounds)}")
        self.dims: list[int] = []
        self.parts: list[ThermometerEncoder] = []
        for i in range(d):
            if res[i] == 0:
                continue
            b = bounds[i] if bounds is not None else None
            a, z = (float(b[0]), float(b[1])) if b is not None else (float(lo[i]), float(hi[i]))
            if not (math.isfinite(a) and math.isfinite(z)):
                raise ValueError(
                    f"dimension {i} of the Box is unbounded ({a}, {z}): give bounds for it, e.g. --bounds"
                )
            self.dims.append(i)
            self.parts.append(ThermometerEncoder(np.array([a]), np.array([z]), res[i]))
        if not self.parts:
            raise ValueError("every dimension has resolution 0: nothing to encode")
        self.size = d

    @property
    def bits(self) -> int:
        return sum(p.bits for p in self.parts)

    def __call__(self, x: Any) -> np.ndarray:
        v = np.asarray(x, dtype=np.float64).ravel()
        if v.size != self.size:
            raise ValueError(f"observation must have {self.size} values, got {v.size}")
        return np.concatenate([p(v[i : i + 1]) for i, p in zip(self.dims, self.parts, strict=True)])


class DiscreteEncoder:
    """A Discrete observation (with its ``start``) as a one-hot vector, ``copies`` times."""

    def __init__(self, n: int, start: int = 0, copies: int = 1) -> None:
        self.start = int(start)
        self.onehot = OneHotEncoder(int(n), copies)

    @property
    def bits(self) -> int:
        return self.onehot.bits

    def __call__(self, x: Any) -> np.ndarray:
        return self.onehot(int(x) - self.start)


class MultiBinaryEncoder:
    """MultiBinary observations are bit patterns already (flattened)."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.shape = tuple(shape)

    @property
    def bits(self) -> int:
        return int(np.prod(self.shape))

    def __call__(self, x: Any) -> np.ndarray:
        return np.asarray(x).astype(np.uint8).ravel()


class ConcatEncoder:
    """Tuple and Dict spaces: the parts' bits back to back (Dict in key order)."""

    def __init__(self, parts: list[tuple[Any, Any]]) -> None:
        self.parts = parts  # (key or index, encoder)

    @property
    def bits(self) -> int:
        return sum(e.bits for _, e in self.parts)

    def __call__(self, x: Any) -> np.ndarray:
        return np.concatenate([e(x[k]) for k, e in self.parts])


Encoder = BoxEncoder | DiscreteEncoder | MultiBinaryEncoder | ConcatEncoder


def make_encoder(
    space: Any,
    resolution: int | Sequence[int] = 8,
    bounds: Sequence[tuple[float, float] | None] | None = None,
    copies: int = 1,
) -> Encoder:
    """The encoder for a Gymnasium observation space (see the module docstring)."""
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        return BoxEncoder(space.low, space.high, resolution, bounds)
    if isinstance(space, spaces.Discrete):
        return DiscreteEncoder(int(space.n), int(space.start), copies)
    if isinstance(space, spaces.MultiBinary):
        return MultiBinaryEncoder(tuple(space.shape))
    if isinstance(space, spaces.Tuple):
        return ConcatEncoder([(i, make_encoder(s, resolution, None, copies)) for i, s in enumerate(space.spaces)])
    if isinstance(space, spaces.Dict):
        return ConcatEncoder([(k, make_encoder(s, resolution, None, copies)) for k, s in space.spaces.items()])
    raise ValueError(f"no encoder for observation space {space}: expected Box, Discrete, MultiBinary, Tuple or Dict")


# ------------------------------------------------------------------------------------- config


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
        return _schedule(self.schedule, self.epsilon_start, self.epsilon_end, episode, self.decay_episodes)

    def alpha_at(self, episode: int) -> float:
        if self.alpha_end is None:
            return self.alpha
        kind = self.schedule if self.schedule != "constant" else "linear"
        return _schedule(kind, self.alpha, self.alpha_end, episode, self.decay_episodes)

    def to_dict(self) -> dict[str, Any]:
        """The fields; ``reward`` and ``intrinsic`` only in intrinsic mode (table runs print what they did before)."""
        d = asdict(self)
        if self.reward == "table":
            del d["reward"], d["intrinsic"]
        return d


def _schedule(kind: str, start: float, end: float, episode: int, span: int) -> float:
    if kind == "constant":
        return start
    f = min(1.0, episode / span)
    if kind == "linear":
        return start + f * (end - start)
    if start <= 0 or end <= 0:
        return start + f * (end - start)
    return float(start * (end / start) ** f)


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


# -------------------------------------------------------------------------------------- agent


def missing_body_signals(info: dict[str, Any]) -> list[str]:
    """The :data:`BODY_SIGNALS` a step's ``info`` lacks (none: ``reward="intrinsic"`` can run on it)."""
    return [k for k in BODY_SIGNALS if k not in info]


def pose_change(before: Any, after: Any) -> tuple[float, float]:
    """The body's odometry of one step from two poses (x, y, heading_deg): (moved metres, turned degrees).

    The turn is normalised to (-180, 180]: a spin of 15 degrees across 0 / 360 is 15, not -345.
    """
    moved = math.hypot(float(after[0]) - float(before[0]), float(after[1]) - float(before[1]))
    turned = 180.0 - (180.0 - (float(after[2]) - float(before[2]))) % 360.0
    return moved, turned


@dataclass
class TrainResult:
    returns: list[float]  # the environment's own, in either reward mode
    lengths: list[int]
    states: list[int]  # classes after each episode
    wall_s: float
    hits: list[int] = field(default_factory=list)  # per episode, where the env's info has "hit"
    intrinsic_returns: list[float] = field(default_factory=list)  # per episode, reward="intrinsic" only


@dataclass
class EvalResult:
    returns: list[float]
    lengths: list[int]
    wall_s: float
    hits: list[int] = field(default_factory=list)  # per episode, where the env's info has "hit"

    @property
    def hit_rate(self) -> float | None:
        """Hits per step (None when the environment reports no hits)."""
        return float(sum(self.hits) / sum(self.lengths)) if self.hits and sum(self.lengths) else None

    @property
    def mean_return(self) -> float:
        return float(np.mean(self.returns))

    @property
    def success_rate(self) -> float:
        """Share of episodes with a positive return (the goal, in FrozenLake)."""
        return float(np.mean(np.asarray(self.returns) > 0))


class AutoWiSARDQAgent:
    """AutoWiSARD states + tabular Q-learning (or the configured pairing) for a Discrete action space.

    :param observation_space: picks the encoder (:func:`make_encoder`).
    :param action_space: a ``Discrete`` space; its ``n`` is the Q-table width.
    :param config: a :class:`HybridConfig` (default :data:`DEFAULT_CONFIG`; see :func:`config_for`).
    :param seed: seeds the AutoWiSARD mapping and the epsilon-greedy draws (sub-streams 1 and 2).
    """

    def __init__(self, observation_space: Any, action_space: Any, config: HybridConfig | None = None, seed: int = 0):
        from gymnasium import spaces

        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(f"AutoWiSARDQAgent needs a Discrete action space, got {action_space}")
        self.config = cfg = config or DEFAULT_CONFIG
        self.encoder = make_encoder(observation_space, cfg.resolution, cfg.bounds, cfg.copies)
        self.action_start = int(action_space.start)
        n_actions = int(action_space.n)
        aw_config = AutoWiSARDConfig(
            input_bits=self.encoder.bits, tuple_size=min(cfg.tuple_size, self.encoder.bits), w_min=cfg.w_min,
            w_max=cfg.w_max, theta=cfg.theta, max_classes=cfg.max_classes, score=cfg.score, seed=seed,
        )  # fmt: skip
        self.state_maker: StateMaker = make_state_maker(cfg.state_maker, aw_config, cfg.state_options())
        self.q: QLearner = make_learner(
            cfg.learner,
            QConfig(alpha=cfg.alpha, gamma=cfg.gamma, epsilon=cfg.epsilon_start, n_actions=n_actions,
                    max_states=cfg.max_classes, seed=seed),
            cfg.learner_options(),
            actions=tuple(str(i) for i in range(n_actions)),
        )  # fmt: skip
        self.seed = seed
        # reward="intrinsic": the reward's weights and what it remembers (odometry, place counts)
        self.intrinsic_weights = cfg.intrinsic.as_array()
        self.intrinsic = IntrinsicState.fresh(cfg.intrinsic.slots) if cfg.reward == "intrinsic" else None

    def set_rates(self, epsilon: float | None = None, alpha: float | None = None) -> None:
        """The episode's exploration rate and learning rate, read by every learner from its configuration."""
        c = self.q.config
        e = c.epsilon if epsilon is None else float(epsilon)
        a = c.alpha if alpha is None else float(alpha)
        if (e, a) != (c.epsilon, c.alpha):
            self.q.config = replace(c, epsilon=e, alpha=a)

    # -- one step at a time ------------------------------------------------------------------
    def observe(self, obs: Any) -> int:
        """Learn the observation's pattern; its state."""
        s, _ = self.state_maker.learn(self.encoder(obs))
        self.q.ensure_state(s)
        return s

    def state_of(self, obs: Any) -> int:
        """The state of an observation without learning (the nearest class)."""
        return max(self.state_maker.classify(self.encoder(obs)), 0)

    def begin_episode(self) -> None:
        """A reset: nothing the learner keeps between steps (a pending action, traces) crosses it, and
        the intrinsic reward starts a new odometry frame with no habituation."""
        self.q.end_episode()
        if self.intrinsic is not None:
            self.intrinsic.reset()

    @property
    def max_score(self) -> int:
        """The best score a reading can get (:func:`~wisardq.wnn.state_makers.max_score`)."""
        return best_possible_score(self.state_maker, self.encoder.bits)

    def intrinsic_step(self, action: int, info: dict[str, Any], before: Any) -> float:
        """The robot agent's intrinsic reward for a step (``action`` as the env has it), after :meth:`observe`."""
        i = self.intrinsic
        if i is None:
            raise RuntimeError("intrinsic_step needs reward='intrinsic'")
        moved, turned = pose_change(before, info["pose"])
        blocked = bool(info["hit"]) and action == FORWARD
        return i.step_reward(self.intrinsic_weights, int(action), blocked, moved, turned, self.state_maker.last_score,
                             self.max_score)  # fmt: skip

    def _need_body(self, info: dict[str, Any], where: str) -> None:
        missing = missing_body_signals(info)
        if self.intrinsic is not None and missing:
            raise ValueError(f"reward='intrinsic' needs the body signals in the environment's info: {where} has "
                             f"no key {' and '.join(repr(k) for k in missing)}")  # fmt: skip

    def act(self, s: int, epsilon: float | None = None) -> int:
        """The learner's epsilon-greedy action (``epsilon``: set the rate first)."""
        self.set_rates(epsilon=epsilon)
        return self.q.act(s)

    def greedy(self, s: int) -> int:
        # the table directly: an untrained agent (no state yet) is evaluated from row 0
        return int(Q.greedy(self.q.table, s))

    def update(self, s: int, a: int, r: float, s_next: int, terminal: bool, alpha: float | None = None) -> None:
        """One step's update; a terminated step's target is r alone (``update_terminal``)."""
        self.set_rates(alpha=alpha)
        if terminal:
            self.q.update_terminal(s, a, float(r))
        else:
            self.q.update(s, a, float(r), s_next)

    # -- whole episodes ------------------------------------------------------------------------
    def train(
        self, env: Any, episodes: int | None = None, *, seed: int | None = None,
        on_episode: Callable[[int, float], None] | None = None,
    ) -> TrainResult:  # fmt: skip
        """Train for ``episodes`` episodes; the first reset is seeded with ``seed`` (default the agent's)."""
        n = episodes if episodes is not None else self.config.episodes
        out = TrainResult([], [], [], 0.0)
        start = time.perf_counter()
        env_seed = self.seed if seed is None else seed
        for ep in range(n):
            self.set_rates(self.config.epsilon(ep), self.config.alpha_at(ep))
            obs, info = env.reset(seed=env_seed if ep == 0 else None)
            self._need_body(info, "reset")  # before anything is learned
            self.begin_episode()
            s = self.observe(obs)
            total, own, hits, steps, done = 0.0, 0.0, 0, 0, False
            while not done:
                a = self.act(s)
                before = info.get("pose")
                obs, r, terminated, truncated, info = env.step(a + self.action_start)
                s2 = self.observe(obs)
                hits += bool(info.get("hit", False))
                if self.intrinsic is not None:
                    self._need_body(info, "step")
                    r_in = self.intrinsic_step(a + self.action_start, info, before)
                    self.update(s, a, r_in, s2, bool(terminated))
                    own += r_in
                else:
                    self.update(s, a, float(r), s2, bool(terminated))
                s, total, steps = s2, total + float(r), steps + 1
                done = bool(terminated or truncated)
            out.returns.append(total)
            out.lengths.append(steps)
            out.states.append(self.n_states)
            if "hit" in info:
                out.hits.append(hits)
            if self.intrinsic is not None:
                out.intrinsic_returns.append(own)
            if on_episode is not None:
                on_episode(ep, total)
        out.wall_s = time.perf_counter() - start
        return out

    def evaluate(self, env: Any, episodes: int = 100, *, seed: int | None = None) -> EvalResult:
        """Greedy episodes without learning."""
        out = EvalResult([], [], 0.0)
        start = time.perf_counter()
        env_seed = (self.seed if seed is None else seed) + EVAL_SEED_OFFSET
        for ep in range(episodes):
            obs, info = env.reset(seed=env_seed if ep == 0 else None)
            total, hits, steps, done = 0.0, 0, 0, False
            while not done:
                obs, r, terminated, truncated, info = env.step(self.greedy(self.state_of(obs)) + self.action_start)
                total, hits, steps = total + float(r), hits + bool(info.get("hit", False)), steps + 1
                done = bool(terminated or truncated)
            out.returns.append(total)
            out.lengths.append(steps)
            if "hit" in info:
                out.hits.append(hits)
        out.wall_s = time.perf_counter() - start
        return out

    @property
    def n_states(self) -> int:
        return self.state_maker.n_classes

    def memory_bytes(self) -> int:
        """The learned model: the state maker's (AutoWiSARD: used RAMs, counts, mapping) plus the used Q rows."""
        return self.state_maker.memory_bytes() + int(self.q.table[: self.n_states].nbytes)
