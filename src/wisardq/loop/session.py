"""One self-learning run in the simulator: a world, a robot, an agent, C cycles -> a :class:`Run`.

This is the job behind ``wisardq run`` and each seed of ``wisardq reproduce``. It records per
cycle what the loop did (state, event, action, hit, pose), from which :mod:`wisardq.output.metrics`
derives the figures of the paper.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config import settings as S
from wisardq.config.presets import (
    DEFAULT_PRESET,
    FILE_ROBOT,
    PRESETS,
    AgentConfig,
    for_pattern,
    preset,
    preset_body,
    robot_mismatch,
)
from wisardq.errors import KnowledgeError, UsageError
from wisardq.loop.file_rollout import FileSensorArrays, run_file_batch
from wisardq.loop.rollout import CYCLE_FIELDS, ROW_FIELDS, AgentArrays, BatchTrace, record_arrays, run_batch
from wisardq.loop.stepwise import run_stepwise
from wisardq.loop.tally import RunTally
from wisardq.rng import derive_seed
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot import SimRobot
from wisardq.sim.robot_file import NOISE_STREAM, RobotDef
from wisardq.sim.world import World, WorldError, load_world

SIM_STREAM = 3  # sub-stream of the seed for the simulator (start pose), wisardq.rng.derive_seed
DEFAULT_CYCLES = {"sonar13": 500, "ev3": 250, FILE_ROBOT: 500}  # the paper's run lengths (§IV-B, §VI)
# the paper's first room; the EV3's table arena; a robot file's, the first room too
DEFAULT_WORLD = {"sonar13": "env1", "ev3": "ev3-arena", FILE_ROBOT: "env1"}
Body = SimRobot | FileRobot  # the paper's bodies, or a robot file's on the general sensor model
# Far beyond any run (10^15 cycles at 10^5 cycles/s is 300 years), and small enough that every
# counter of a run stays exact: float64 curve positions below 2^53, int64 counts below 2^62.
MAX_CYCLES = 10**15


@dataclass
class Trace:
    """Per-cycle record of a run (the :data:`~wisardq.loop.rollout.RECORDS` of one robot); index 0 is the
    reading before the first cycle for the per-reading ones."""

    states: np.ndarray  # (C + 1,) state after each learn
    events: np.ndarray  # (C + 1,) event code of each learn
    n_classes: np.ndarray  # (C + 1,) classes after each learn
    actions: np.ndarray  # (C,)
    hits: np.ndarray  # (C,) bool
    rewards: np.ndarray  # (C,)
    poses: np.ndarray  # (C + 1, 3) x, y, heading_deg
    scores: np.ndarray  # (C + 1,) winning AutoWiSARD score of each learn, whole RAMs (-1: no class yet)
    # (C + 1, K) the raw sensor readings at each pose, where they were recorded (a --trace read back), else None
    readings: np.ndarray | None = None

    @classmethod
    def empty(cls, cycles: int) -> Trace:
        return cls(**record_arrays((), cycles))

    def fill(self, out: BatchTrace, b: int, done: int, n: int) -> None:
        """Copy robot b's rows of a batched chunk of n cycles that starts after ``done`` cycles."""
        first = 0 if done == 0 else 1  # row 0 of a later chunk repeats the previous chunk's last row
        for name in ROW_FIELDS:
            getattr(self, name)[done + first : done + n + 1] = getattr(out, name)[b, first : n + 1]
        for name in CYCLE_FIELDS:
            getattr(self, name)[done : done + n] = getattr(out, name)[b, :n]


@dataclass
class Run:
    world: World
    robot: Body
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


def make_robot(
    world: World,
    robot_kind: str,
    seed: int,
    robot_params: dict[str, Any] | None = None,
    preset_name: str | None = None,
    robot_def: RobotDef | None = None,
) -> SimRobot:
    """The simulated robot of a run with this seed (its start pose draws from stream 3).

    The body is the robot file's (``robot_def``; none: the paper's built-in one), then the preset's
    (:func:`~wisardq.config.presets.preset_body`, e.g. nav's beam sonars), then ``robot_params`` on top.
    """
    body = robot_def.body() if robot_def is not None else {}
    params = {**body, **preset_body(preset_name), **(robot_params or {})}
    try:
        return SimRobot(world, robot_kind, seed=derive_seed(seed, SIM_STREAM), **params)
    except WorldError:
        raise  # e.g. the robot cannot fit anywhere: the world's own message says so
    except (ValueError, TypeError) as e:
        raise UsageError(f"robot parameters: {e}") from None


def make_body(
    world: World,
    robot_kind: str,
    seed: int,
    robot_params: dict[str, Any] | None = None,
    preset_name: str | None = None,
    robot_def: RobotDef | None = None,
) -> Body:
    """:func:`make_robot`, or for a robot file on the general sensor model its :class:`FileRobot` (the start
    pose from stream 3, as the paper's, and the sensor noise from :data:`NOISE_STREAM`)."""
    if robot_def is None or robot_def.builtin_kind is not None:
        return make_robot(world, robot_kind, seed, robot_params, preset_name, robot_def)
    if robot_params:
        raise UsageError(f"robot parameters {', '.join(sorted(robot_params))}: robot {robot_def.name!r} is a robot "
                         "file on the general sensor model; change its file instead")  # fmt: skip
    try:
        return FileRobot(world, robot_def, seed=derive_seed(seed, SIM_STREAM),
                         noise_seed=derive_seed(seed, NOISE_STREAM))  # fmt: skip
    except WorldError:
        raise
    except ValueError as e:
        raise UsageError(f"robot {robot_def.name!r}: {e}") from None


def make_agent(
    robot_kind: str,
    preset_name: str | None,
    seed: int,
    knowledge_in: str | Path | None,
    config: AgentConfig | None = None,
    robot_def: RobotDef | None = None,
    other_robot: bool = False,
) -> tuple[SelfLearningAgent, str]:
    """A fresh agent from a preset (or an explicit config), or one that continues from a knowledge file
    (``other_robot``: learned on another robot it can read, :func:`wisardq.knowledge.check_learned_on`)."""
    name = preset_name or DEFAULT_PRESET[robot_kind]
    try:
        cfg = config or preset(name)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if robot_kind == FILE_ROBOT and robot_def is not None and (cfg.robot != FILE_ROBOT
                                                               or cfg.autowisard.input_bits != robot_def.pattern_bits):
        try:
            cfg = for_pattern(cfg, robot_def.pattern_bits)  # any preset's agent on the file's pattern
        except ValueError as e:
            raise UsageError(f"preset {name!r} cannot run robot {robot_def.name!r} ({robot_def.pattern_bits} "
                             f"pattern bits): {e}") from None  # fmt: skip
    if config is None and (why := robot_mismatch(name, robot_kind)):
        raise UsageError(why)
    if cfg.robot != robot_kind:
        raise UsageError(f"preset {name!r} is for robot {cfg.robot!r}, not {robot_kind!r}")
    if knowledge_in is not None:
        identity, bits = (None, None) if robot_def is None else (robot_def.identity, robot_def.pattern_bits)
        return knowledge.load(knowledge_in, robot=robot_kind, robot_file=identity, run_bits=bits,
                              other_robot=other_robot), name  # fmt: skip
    return SelfLearningAgent(cfg.with_seed(seed)), name


@dataclass(frozen=True)
class Learned:
    """A knowledge file's agent with what it was learned with: its preset, its settings and the body they give."""

    agent: SelfLearningAgent
    preset: str  # the preset the file records (else the fallback's, else the robot's paper preset)
    settings: S.Setting  # the file's settings, checked against the settings table
    robot_params: dict[str, Any]  # SimRobot keywords: the preset's body (nav's beams) with the robot.* settings
    robot_file: knowledge.RobotIdentity = None  # (name, digest) of the robot file it learned on; None: a paper robot


def load_learned(source: str | Path, robot_kind: str | None = None, fallback_preset: str | None = None,
                 robot_def: RobotDef | None = None, other_robot: bool = False) -> Learned:  # fmt: skip
    """Load a knowledge file (for ``robot_kind``, else for its own robot) with its preset and settings.

    The body is the one ``wisardq run --knowledge`` gives the robot: the recorded preset's (or
    ``fallback_preset``'s for a file that records none), with the file's ``robot.*`` settings on top.
    ``robot_def``: the robot file it must have been learned on (its name and digest; None: a built-in),
    or with ``other_robot`` one that it can read. Raises KnowledgeError naming the file and the key.
    """
    identity, bits = (None, None) if robot_def is None else (robot_def.identity, robot_def.pattern_bits)
    agent, file_preset, raw, learned_on = knowledge.load_with_identity(source, robot=robot_kind, robot_file=identity,
                                                                       run_bits=bits, other_robot=other_robot)
    robot_kind = agent.config.robot
    try:
        setting = S.check_mapping(raw, robot_kind)
    except ValueError as e:
        raise KnowledgeError(f"{source}: settings: {e}") from None
    label = file_preset or fallback_preset or DEFAULT_PRESET[robot_kind]
    base = label if label in PRESETS and PRESETS[label].robot == robot_kind else DEFAULT_PRESET[robot_kind]
    return Learned(agent, label, setting, S.robot_params(setting, base), learned_on)


def begin_run(agent: SelfLearningAgent) -> None:
    """Make a (loaded) agent ready for a new run, in a new place: what every run does before its first reading."""
    agent.state = -1  # a new run starts from a new reading, whatever was learned before
    agent.q.end_episode()  # (a next action SARSA or Q(lambda) chose at the old reading is dropped)
    if agent.intrinsic is not None:
        agent.intrinsic.reset()  # and from a new odometry frame: no place is familiar yet


def simulate(
    world: World,
    robot_kind: str,
    cycles: int,
    seed: int,
    *,
    preset_name: str | None = None,
    knowledge_in: str | Path | None = None,
    config: AgentConfig | None = None,
    robot_params: dict[str, Any] | None = None,
    on_cycle: Callable[[int], None] | None = None,
) -> Run:
    """Run the Figure 7 loop for ``cycles`` cycles and record everything (one robot)."""
    return simulate_batch(
        world, robot_kind, cycles, [seed], preset_name=preset_name, knowledge_in=[knowledge_in],
        config=config, robot_params=robot_params, on_cycle=on_cycle,
    )[0]  # fmt: skip


def simulate_batch(
    world: World,
    robot_kind: str,
    cycles: int,
    seeds: list[int],
    *,
    preset_name: str | None = None,
    knowledge_in: list[str | Path | None] | None = None,
    config: AgentConfig | None = None,
    robot_params: dict[str, Any] | None = None,
    on_cycle: Callable[[int], None] | None = None,
    chunk: int = 5_000,
    robot_def: RobotDef | None = None,
) -> list[Run]:
    """One run per seed, all robots advanced together by the fused, parallel rollout kernel.

    ``knowledge_in[b]`` (if given) is the knowledge robot b starts from. ``on_cycle(done)`` is
    called after each chunk with the number of cycles done so far (for progress bars). ``robot_def``:
    the robot file the robots are built from, as :meth:`Session.start` takes it.
    """
    session = Session.start(world, robot_kind, cycles, seeds, preset_name=preset_name, knowledge_in=knowledge_in,
                            config=config, robot_params=robot_params, robot_def=robot_def)  # fmt: skip
    while not session.finished:
        done = session.advance(chunk)
        if on_cycle is not None:
            on_cycle(done)
    return session.finish()


def fusable(robots: list[FileRobot], agents: list[SelfLearningAgent]) -> bool:
    """Whether the fused rollout of robot files runs these: every robot is built from one robot file."""
    return len(robots) == len(agents) and len({r.definition.digest for r in robots}) == 1


@dataclass
class RobotRun:
    """One robot of a :class:`Session`: its body, its learner and what the run keeps of it."""

    robot: Body
    agent: SelfLearningAgent
    preset: str  # the preset recorded (from a knowledge file: the one it was learned with)
    seed: int
    states_before: int  # the states the agent knew before the run (new states count from here)
    trace: Trace | None = None  # every cycle (simulate, sweeps), or None
    tally: RunTally | None = None  # only what metrics.json and the figures need (wisardq run), or None


class Session:
    """Runs in progress: B robots advanced chunk by chunk, which a checkpoint can save and resume."""

    def __init__(self, world: World, robot_runs: list[RobotRun], cycles: int, done: int = 0,
                 robot_def: RobotDef | None = None) -> None:  # fmt: skip
        """One :class:`RobotRun` per robot; a robot's ``trace`` holds every cycle, its ``tally`` only what
        metrics.json and the figures need, in memory that does not grow with ``cycles``. ``robot_def`` is
        the robot file they were built from (None: the paper's built-in robot of their kind)."""
        self.world, self.robot_runs = world, robot_runs
        self.robot_def = robot_def
        self.cycles, self.done = cycles, done
        self.on_chunk: Callable[[BatchTrace, int, int], None] | None = None  # (chunk, done before it, n)
        # the fused rollout for the paper's pairing (loop/rollout.py; a robot file's: loop/file_rollout.py);
        # every other pairing runs cycle by cycle (loop/stepwise.py)
        paper = [r for r in self.robots if isinstance(r, SimRobot)]
        files = [r for r in self.robots if isinstance(r, FileRobot)]
        fused = all(a.fused for a in self.agents) and (len(paper) == len(self.robots) or fusable(files, self.agents))
        self.arrays = AgentArrays.stack(self.agents, self.robots) if fused else None
        self.file_sensors = FileSensorArrays.stack(files) if fused and files else None

    @property
    def robot_identity(self) -> knowledge.RobotIdentity:
        """(name, digest) of the robot file, which knowledge.json records; None for a paper robot."""
        return None if self.robot_def is None else self.robot_def.identity

    @property
    def robot_name(self) -> str | None:
        """The robot file's name (metrics.json's ``robot``); None: the robots' kind."""
        return None if self.robot_def is None else self.robot_def.name

    @property
    def robots(self) -> list[Body]:
        return [r.robot for r in self.robot_runs]

    @property
    def agents(self) -> list[SelfLearningAgent]:
        return [r.agent for r in self.robot_runs]

    @classmethod
    def start(
        cls,
        world: World,
        robot_kind: str,
        cycles: int,
        seeds: list[int],
        *,
        preset_name: str | None = None,
        knowledge_in: list[str | Path | None] | None = None,
        config: AgentConfig | None = None,
        robot_params: dict[str, Any] | None = None,
        streamed: bool = False,
        robot_def: RobotDef | None = None,
        other_robot: bool = False,
    ) -> Session:
        """New runs; ``streamed`` keeps a :class:`~wisardq.loop.tally.RunTally` per robot instead of its trace.
        ``robot_def`` is the robot file the robots are built from (None: the paper's built-in ``robot_kind``);
        ``other_robot`` lets knowledge learned on another robot that they can read run on them."""
        if isinstance(cycles, bool) or not isinstance(cycles, int) or not 1 <= cycles <= MAX_CYCLES:
            raise UsageError(f"cycles must be an integer in [1, {MAX_CYCLES:.0e}], got {cycles!r}")
        if not seeds:
            raise UsageError("at least one seed is needed")
        starts = knowledge_in or [None] * len(seeds)
        made = [make_agent(robot_kind, preset_name, s, k, config, robot_def, other_robot)
                for s, k in zip(seeds, starts, strict=True)]
        agents = [a for a, _ in made]
        for a, k in zip(agents, starts, strict=True):
            knowledge.check_room_to_run(a, cycles, str(k) if k is not None else "--cycles")  # nothing can wrap
        robots = [make_body(world, robot_kind, s, robot_params, n, robot_def)
                  for s, (_, n) in zip(seeds, made, strict=True)]
        before = [a.n_states for a in agents]
        for a in agents:
            begin_run(a)
        runs = [
            RobotRun(r, a, n, s, b, None if streamed else Trace.empty(cycles),
                     RunTally.for_run(cycles, world, r.radius_m, a.max_score) if streamed else None)
            for r, (a, n), s, b in zip(robots, made, seeds, before, strict=True)
        ]  # fmt: skip
        return cls(world, runs, cycles, robot_def=robot_def)

    @property
    def finished(self) -> bool:
        return self.done >= self.cycles

    def advance(self, n: int) -> int:
        """Run up to ``n`` more cycles (never past ``cycles``); returns the cycles done so far."""
        n = min(n, self.cycles - self.done)
        if n > 0:
            if self.arrays is not None and self.file_sensors is not None:
                out = run_file_batch(self.world.index, self.arrays, self.file_sensors, n)
            elif self.arrays is not None:
                out = run_batch(self.world.index, self.arrays, n)
            else:
                out = run_stepwise(self.agents, self.robots, n)
            for b, r in enumerate(self.robot_runs):
                if r.trace is not None:
                    r.trace.fill(out, b, self.done, n)
                if r.tally is not None:
                    r.tally.add(out.events[b], out.n_classes[b], out.actions[b, :n], out.hits[b, :n], out.poses[b],
                                out.scores[b])  # fmt: skip
            if self.on_chunk is not None:
                self.on_chunk(out, self.done, n)  # e.g. the trace streamed to disk (wisardq.output.trace_stream)
            self.done += n
        return self.done

    def sync(self) -> None:
        """Copy the compiled state back into the agent and robot objects (the stepwise path works on them)."""
        if self.arrays is not None:
            self.arrays.unstack(self.agents, self.robots)
        if self.file_sensors is not None:
            self.file_sensors.unstack([r for r in self.robots if isinstance(r, FileRobot)])  # all are

    def finish(self) -> list[Run]:
        """Each robot's :class:`Run` (a session that keeps traces: a streamed one has tallies instead)."""
        self.sync()
        runs = []
        for r in self.robot_runs:
            t = r.trace
            if t is None:
                raise ValueError("finish() needs every robot's trace; a streamed session keeps tallies")
            r.agent.events[:] = np.bincount(t.events[t.events >= 0], minlength=3)
            runs.append(Run(self.world, r.robot, r.agent, r.preset, r.seed, r.states_before, t))
        return runs
