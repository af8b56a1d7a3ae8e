"""One self-learning run in the simulator: a world, a robot, an agent, C cycles -> a :class:`Run`.

This is the job behind ``wisardq run`` and each seed of ``wisardq reproduce``. It records per
cycle what the loop did (state, event, action, hit, pose), from which :mod:`wisardq.metrics`
derives the figures of the paper.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wisardq import knowledge
from wisardq.agent import EVENT_CODES, SelfLearningAgent
from wisardq.errors import UsageError
from wisardq.presets import DEFAULT_PRESET, AgentConfig, preset
from wisardq.rng import derive_seed
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import World, WorldError, load_world

SIM_STREAM = 3  # sub-stream of the seed for the simulator (start pose), wisardq.rng.derive_seed
DEFAULT_CYCLES = {"sonar13": 500, "ev3": 250}  # the paper's run lengths (§IV-B, §VI)


@dataclass
class Trace:
    """Per-cycle record of a run; index 0 is the reading before the first cycle for states/poses."""

    states: np.ndarray  # (C + 1,) state after each learn
    events: np.ndarray  # (C + 1,) event code of each learn
    n_classes: np.ndarray  # (C + 1,) classes after each learn
    actions: np.ndarray  # (C,)
    hits: np.ndarray  # (C,) bool
    rewards: np.ndarray  # (C,)
    poses: np.ndarray  # (C + 1, 3) x, y, heading_deg


@dataclass
class Run:
    world: World
    robot: SimRobot
    agent: SelfLearningAgent
    preset: str
    seed: int
    states_before: int
    trace: Trace


def resolve_world(name: str) -> World:
    try:
        return load_world(name)
    except WorldError as e:
        raise UsageError(str(e)) from None


def make_agent(
    robot_kind: str,
    preset_name: str | None,
    seed: int,
    knowledge_in: str | Path | None,
    config: AgentConfig | None = None,
) -> tuple[SelfLearningAgent, str]:
    """A fresh agent from a preset (or an explicit config), or one that continues from a knowledge file."""
    name = preset_name or DEFAULT_PRESET[robot_kind]
    try:
        cfg = config or preset(name)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if cfg.robot != robot_kind:
        raise UsageError(f"preset {name!r} is for robot {cfg.robot!r}, not {robot_kind!r}")
    if knowledge_in is not None:
        return knowledge.load(knowledge_in, robot=robot_kind), name
    return SelfLearningAgent(cfg.with_seed(seed)), name


def simulate(
    world: World,
    robot_kind: str,
    cycles: int,
    seed: int,
    *,
    preset_name: str | None = None,
    knowledge_in: str | Path | None = None,
    config: AgentConfig | None = None,
    robot_params: dict[str, float] | None = None,
    on_cycle: Callable[[int], None] | None = None,
) -> Run:
    """Run the Figure 7 loop for ``cycles`` cycles and record everything."""
    if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 1:
        raise UsageError(f"cycles must be a positive integer, got {cycles!r}")
    agent, name = make_agent(robot_kind, preset_name, seed, knowledge_in, config)
    robot = SimRobot(world, robot_kind, seed=derive_seed(seed, SIM_STREAM), **(robot_params or {}))
    states_before = agent.n_states
    t = Trace(
        states=np.empty(cycles + 1, dtype=np.int64),
        events=np.empty(cycles + 1, dtype=np.int64),
        n_classes=np.empty(cycles + 1, dtype=np.int64),
        actions=np.empty(cycles, dtype=np.int64),
        hits=np.zeros(cycles, dtype=np.bool_),
        rewards=np.empty(cycles, dtype=np.float64),
        poses=np.empty((cycles + 1, 3), dtype=np.float64),
    )
    agent.state = -1  # a new run starts from a new reading, whatever was learned before
    s, ev = agent.start(agent.encode(robot.sense()))
    t.states[0], t.events[0], t.n_classes[0], t.poses[0] = s, EVENT_CODES[ev], agent.n_states, robot.pose
    for i in range(cycles):
        c = agent.cycle(robot)
        t.actions[i], t.hits[i], t.rewards[i] = c.action, c.hit, c.reward
        t.states[i + 1], t.events[i + 1], t.n_classes[i + 1] = c.next_state, EVENT_CODES[c.event], agent.n_states
        t.poses[i + 1] = robot.pose
        if on_cycle is not None:
            on_cycle(i)
    return Run(world, robot, agent, name, seed, states_before, t)
