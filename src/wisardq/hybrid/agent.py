"""AutoWiSARD + Q-learning on any Gymnasium environment with a Discrete action space (the paper's future work).

The robot's loop (Figure 7) generalised: an encoder chosen from the observation space turns each
observation into bits, AutoWiSARD invents a state for them, tabular Q-learning learns an action per
state. ``state_maker`` and ``learner`` swap either half for another (issue 16, "Other pairings"): any
of :data:`~wisardq.wnn.state_makers.STATE_MAKERS` with any of :data:`~wisardq.rl.learners.LEARNERS`,
made by the same factories as the robot's agent; the default pairing is the paper's. Encoders:
:mod:`wisardq.hybrid.encoders`; configuration and the tuned presets: :mod:`wisardq.hybrid.config`.

The loop has the robot agent's three calls (:class:`~wisardq.agent.SelfLearningAgent`):
``start(obs)`` learns an episode's first observation, ``act()`` chooses in the current state,
``feedback(action, obs, reward, terminated, ...)`` learns the step's new observation and updates the
learner; :meth:`AutoWiSARDQAgent.train` runs them over whole episodes.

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
"""


from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from wisardq.hybrid.config import DEFAULT_CONFIG, HybridConfig
from wisardq.hybrid.encoders import make_encoder
from wisardq.rl import qlearning as Q
from wisardq.rl.intrinsic import IntrinsicState
from wisardq.rl.learners import make_learner
from wisardq.rl.qlearning import QConfig, QLearner
from wisardq.robot import FORWARD
from wisardq.wnn.autowisard import AutoWiSARDConfig
from wisardq.wnn.state_makers import StateMaker, make_state_maker
from wisardq.wnn.state_makers import max_score as best_possible_score

EVAL_SEED_OFFSET = 1_000_003  # evaluation episodes use other env seeds than training ones
BODY_SIGNALS = ("hit", "pose")  # the info keys --reward intrinsic needs (wisardq.envs' robots have them)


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


@dataclass
class StepsResult:
    """One continuing run of :meth:`AutoWiSARDQAgent.train_steps`: what happened at each step."""

    actions: np.ndarray  # the action of each step, 0-based (0 is forward on the robot environments)
    rewards: np.ndarray  # the environment's own, in either reward mode
    hits: np.ndarray | None  # per step, where the env's info has "hit"; None elsewhere
    resets: int  # episodes the environment ended (terminated or truncated) and the run reset and went on
    states: int
    wall_s: float

    def window(self, which: slice) -> dict[str, float | int | None]:
        """Hits, hit rate and forward share over the steps ``which`` (e.g. the first or last 2,000), as
        ``wisardq run`` reports them; the environment's reward there. Hits and the forward share only
        where the environment is a robot's (its info has "hit"; action 0 is forward)."""
        acts = self.actions[which]
        n = int(acts.size)
        robot = self.hits is not None and n > 0
        hits = int(self.hits[which].sum()) if robot and self.hits is not None else None
        return {"steps": n, "reward": float(self.rewards[which].sum()), "hits": hits,
                "hit_rate": hits / n if hits is not None else None,
                "forward_share": float(np.mean(acts == FORWARD)) if robot else None}  # fmt: skip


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
        self.state = -1  # the state of the last observation learned (-1: none yet); act() acts in it

    def set_rates(self, epsilon: float | None = None, alpha: float | None = None) -> None:
        """The episode's exploration rate and learning rate, read by every learner from its configuration."""
        c = self.q.config
        e = c.epsilon if epsilon is None else float(epsilon)
        a = c.alpha if alpha is None else float(alpha)
        if (e, a) != (c.epsilon, c.alpha):
            self.q.config = replace(c, epsilon=e, alpha=a)

    # -- one step at a time: start, act, feedback (as SelfLearningAgent's loop) ------------------
    def start(self, obs: Any) -> tuple[int, str]:
        """A new episode from its first observation: :meth:`begin_episode`, then the observation's pattern
        is learned. (state, event), the state being the one the loop can then :meth:`act` in."""
        self.begin_episode()
        return self._learn(obs)

    def act(self, epsilon: float | None = None) -> int:
        """The learner's epsilon-greedy action in the current state, 0-based (``epsilon``: set the rate first)."""
        if self.state < 0:
            raise RuntimeError("call start() with the episode's first observation before act()")
        self.set_rates(epsilon=epsilon)
        return self.q.act(self.state)

    def feedback(
        self, action: int, next_obs: Any, reward: float, terminated: bool, info: dict[str, Any] | None = None,
        before: Any = None, alpha: float | None = None,
    ) -> tuple[float, int, str]:  # fmt: skip
        """Learn the step's new observation and update the learner: (the reward learned from, next state, event).

        ``action`` is :meth:`act`'s; ``reward`` the environment's. With ``reward="intrinsic"`` the agent
        learns from the robot's reward instead, computed from the step's ``info`` (``hit``, ``pose``) and
        ``before``, the pose before the step. A terminated step's target is the reward alone
        (``update_terminal``). ``alpha``: set the learning rate first.
        """
        s = self.state
        s_next, event = self._learn(next_obs)
        r = float(reward)
        if self.intrinsic is not None:
            step_info = info if info is not None else {}
            self._need_body(step_info, "step")
            r = self.intrinsic_step(action + self.action_start, step_info, before)
        self.set_rates(alpha=alpha)
        if terminated:
            self.q.update_terminal(s, action, r)
        else:
            self.q.update(s, action, r, s_next)
        return r, s_next, event

    def _learn(self, obs: Any) -> tuple[int, str]:
        """Learn the observation's pattern; it becomes the current state."""
        s, event = self.state_maker.learn(self.encoder(obs))
        self.q.ensure_state(s)
        self.state = s
        return s, event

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
        """The robot agent's intrinsic reward for a step (``action`` as the env has it), after the step's
        observation is learned (:meth:`feedback` calls it)."""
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

    def greedy(self, s: int) -> int:
        # the table directly: an untrained agent (no state yet) is evaluated from row 0
        return int(Q.greedy(self.q.table, s))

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
            self.start(obs)
            total, own, hits, steps, done = 0.0, 0.0, 0, 0, False
            while not done:
                a = self.act()
                before = info.get("pose")
                obs, r, terminated, truncated, info = env.step(a + self.action_start)
                learned, _, _ = self.feedback(a, obs, float(r), bool(terminated), info, before)
                hits += bool(info.get("hit", False))
                if self.intrinsic is not None:
                    own += learned
                total, steps = total + float(r), steps + 1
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

    def train_steps(
        self, env: Any, steps: int, *, decay_steps: int | None = None, seed: int | None = None
    ) -> StepsResult:
        """Learn in one continuing episode of ``steps`` steps, as the robot's task is (it has no end; §IV):
        epsilon and alpha follow the config's schedule per *step* over the first ``decay_steps`` (default
        all of them) instead of per episode. Make ``env`` with ``max_episode_steps=steps`` so that no time
        limit cuts the run short; should the environment end an episode anyway, the run resets it and goes on."""
        span = steps if decay_steps is None else decay_steps
        cfg = replace(self.config, decay_episodes=max(1, span))  # the same schedules, counted in steps
        actions, rewards = np.zeros(steps, dtype=np.int64), np.zeros(steps, dtype=np.float64)
        hits: np.ndarray | None = None
        resets, start = 0, time.perf_counter()
        obs, info = env.reset(seed=self.seed if seed is None else seed)
        self._need_body(info, "reset")
        self.start(obs)
        for t in range(steps):
            self.set_rates(cfg.epsilon(t), cfg.alpha_at(t))
            a = self.act()
            before = info.get("pose")
            obs, r, terminated, truncated, info = env.step(a + self.action_start)
            self.feedback(a, obs, float(r), bool(terminated), info, before)
            actions[t], rewards[t] = a, float(r)
            if "hit" in info:
                hits = np.zeros(steps, dtype=np.bool_) if hits is None else hits
                hits[t] = bool(info["hit"])
            if (terminated or truncated) and t + 1 < steps:
                resets += 1
                obs, info = env.reset()
                self.start(obs)
        return StepsResult(actions, rewards, hits, resets, self.n_states, time.perf_counter() - start)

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
