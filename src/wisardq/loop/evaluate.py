"""What a robot learned, judged: its knowledge run greedily with learning frozen (``wisardq eval``).

From Python (after ``wisardq run --preset nav --cycles 5000 --out runs/nav5000``)::

    from wisardq.loop.evaluate import evaluate

    ev = evaluate("runs/nav5000/knowledge.json", cycles=500, random_starts=10, seed=0)
    ev.hit_rate, ev.forward_share, ev.coverage, ev.unseen_share  # the four measures below
    ev.to_dict()  # what ``wisardq eval --json`` prints

The robot starts from the world's start pose (when the world has one) and from ``random_starts``
free poses drawn with the seed (:func:`start_poses`), and runs ``cycles`` cycles from each. A
cycle is: sense, encode, ask the state maker which state the pattern is (``recall``, read only),
take the learner's greedy action for it (epsilon 0; ties go to the lowest action, forward), move.

**Frozen.** Nothing is learned: no state is created or trained, no Q-value is updated, no
generator draws and the epsilon clock does not move; the knowledge file is read, never written.
A reading for which the state maker would have created a new state (its own rule:
AutoWiSARD's window and learning control, the leader's radius, a k-means pattern off every centre,
an exact pattern never seen; at the class cap too) is counted as **unseen**, and the robot acts on
the state it matches best: AutoWiSARD's best class, the nearest leader or centre, the nearest
stored pattern. With no state at all (knowledge that learned nothing) it moves forward, the action
of a fresh state's all-zero Q-row.

**Learning on** (``learning="on"``, ``--learning on``; issue 25). The same starts and the same greedy
choice (epsilon 0, no exploration), but the Figure 7 loop keeps learning as it goes, as a robot running
its knowledge does (the bricks learn on): states are created and trained, Q-values updated. Each start
begins from the knowledge as the file holds it (a copy of the agent per start, so the starts stay
independent samples) and the file is never written. Frozen, a blocked forward leaves the pose and so the
reading as it was, and a memoryless greedy policy repeats it forever; learning on, the hit's reward lowers
that forward's value until another action wins, as it did while the robot learned. ``unseen`` counts the
readings that made a new state (or were a cap event).

**Robot files.** Knowledge learned on a robot file (``wisardq run --robot NAME|FILE.yaml``) records its
name and digest (:func:`learned_robot`): a built-in robot file is found by that name, a user's is given
(``robot=``, ``--robot FILE.yaml``), and another robot is refused, unless ``other_robot=True`` (``--set
knowledge.other_robot=true``) and the agent can read it: the same kind and pattern length. One on the
general sensor model is judged as its :class:`~wisardq.sim.file_robot.FileRobot`, its sensor noise drawn
from the seed's stream :data:`EVAL_NOISE_STREAM` (:func:`eval_body`); each start senses afresh (no stale
reading carries over).

**Measures** (over every start together):

* ``hit_rate``: blocked forward moves per cycle, as in metrics.json;
* ``forward_share``: forward moves that were not hits, per cycle;
* ``coverage``: the mean over the starts of the share of the world's free 0.25 m cells (those a
  robot disc fits in, metrics.json's ``coverage``) whose area the robot's centre entered, its start
  included;
* ``unseen_share``: unseen readings per cycle (one reading is acted on each cycle);
* ``cycles``: cycles per start; ``starts`` the starts, ``total_cycles`` their product.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from wisardq import knowledge as kn
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import FILE_ROBOT
from wisardq.errors import UsageError
from wisardq.loop.session import (
    DEFAULT_CYCLES,
    DEFAULT_WORLD,
    MAX_CYCLES,
    Body,
    Learned,
    load_learned,
    make_body,
    resolve_world,
)
from wisardq.loop.tally import COVERAGE_CELL_M
from wisardq.rng import SplitMix64, check_seed, derive_seed
from wisardq.robot import FORWARD
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot_file import ROBOTS_DIR, RobotDef, builtin_robots, load_robot
from wisardq.sim.world import World, coverage_cells, free_pose

EVAL_STREAM = 5  # sub-stream of the seed for the random start poses (wisardq.rng.derive_seed)
EVAL_NOISE_STREAM = 6  # sub-stream of the seed for a robot file's sensor noise (its own, not the start poses')
DEFAULT_RANDOM_STARTS = 10
MAX_STARTS = 100_000
LEARNING = ("frozen", "on")  # wisardq eval --learning (module docstring)
POLICY = {"frozen": "greedy (epsilon 0), learning frozen", "on": "greedy (epsilon 0), learning on"}


@dataclass(frozen=True)
class StartResult:
    """One start: where it began and what the frozen policy did from there."""

    pose: tuple[float, float, float]  # x, y, heading_deg
    kind: str  # "world" (the world's start pose) or "random"
    hits: int
    forward_moves: int
    unseen: int
    coverage: float


@dataclass(frozen=True)
class Evaluation:
    """The frozen policy's record over every start (module docstring: the measures)."""

    knowledge: str
    world: str
    robot: str
    preset: str
    pairing: str  # "state maker + learner", e.g. "autowisard + q"
    reward: str  # "table" or "intrinsic"
    states: int  # states the knowledge holds
    seed: int
    cycles: int  # per start
    starts: list[StartResult] = field(default_factory=list)
    learning: str = "frozen"  # LEARNING

    @property
    def total_cycles(self) -> int:
        return self.cycles * len(self.starts)

    @property
    def hits(self) -> int:
        return sum(s.hits for s in self.starts)

    @property
    def forward_moves(self) -> int:
        return sum(s.forward_moves for s in self.starts)

    @property
    def unseen(self) -> int:
        return sum(s.unseen for s in self.starts)

    @property
    def hit_rate(self) -> float:
        return self.hits / self.total_cycles

    @property
    def forward_share(self) -> float:
        return self.forward_moves / self.total_cycles

    @property
    def unseen_share(self) -> float:
        return self.unseen / self.total_cycles

    @property
    def coverage(self) -> float:
        return float(np.mean([s.coverage for s in self.starts]))

    def to_dict(self) -> dict[str, Any]:
        """The evaluation as JSON-ready values: the measures first, then what ran, then each start."""
        return {
            "hit_rate": self.hit_rate,
            "forward_share": self.forward_share,
            "coverage": self.coverage,
            "unseen_share": self.unseen_share,
            "cycles": self.cycles,
            "starts": len(self.starts),
            "total_cycles": self.total_cycles,
            "hits": self.hits,
            "forward_moves": self.forward_moves,
            "unseen": self.unseen,
            "knowledge": self.knowledge,
            "world": self.world,
            "robot": self.robot,
            "preset": self.preset,
            "pairing": self.pairing,
            "reward": self.reward,
            "states": self.states,
            "seed": self.seed,
            "policy": POLICY[self.learning],
            "learning": self.learning,
            "per_start": [{**asdict(s), "pose": list(s.pose)} for s in self.starts],
        }


Pose = tuple[float, float, float]


def start_poses(world: World, radius_m: float, random_starts: int, seed: int) -> list[tuple[Pose, str]]:
    """The world's start pose (when it has one), then ``random_starts`` free poses drawn from the seed's
    stream :data:`EVAL_STREAM` (:func:`~wisardq.sim.world.free_pose`): (pose, "world" | "random") each."""
    out: list[tuple[Pose, str]] = []
    if world.start is not None:
        out.append((world.start, "world"))
    rng = SplitMix64(derive_seed(seed, EVAL_STREAM))
    out.extend((free_pose(world, radius_m, rng), "random") for _ in range(random_starts))
    return out


class Visits:
    """The free coverage cells a robot's centre entered (``coverage``, module docstring)."""

    def __init__(self, free: np.ndarray, robot: Body) -> None:
        self.free, self.robot = free, robot
        self.visited = np.zeros_like(free)
        self.visit()

    def visit(self) -> None:
        x, y, _ = self.robot.pose
        ny, nx = self.free.shape
        row, col = min(max(int(y // COVERAGE_CELL_M), 0), ny - 1), min(max(int(x // COVERAGE_CELL_M), 0), nx - 1)
        self.visited[row, col] = True

    def coverage(self) -> float:
        n_free = int(self.free.sum())
        return float((self.visited & self.free).sum() / n_free) if n_free else 0.0


def run_frozen(agent: SelfLearningAgent, robot: Body, cycles: int, free: np.ndarray) -> tuple[int, int, int, float]:
    """``cycles`` frozen greedy cycles from the robot's pose: (hits, forward moves, unseen readings, coverage).

    Only read-only calls reach the agent (``encode``, the state maker's ``recall``, the learner's
    ``greedy``): nothing it holds changes.
    """
    maker, q = agent.states, agent.q
    visits = Visits(free, robot)
    hits = forward = unseen = 0
    for _ in range(cycles):
        state, new = maker.recall(agent.encode(robot.sense()))
        unseen += new
        action = FORWARD if state < 0 else q.greedy(state)
        outcome = robot.act(action)
        hits += outcome.hit
        forward += action == FORWARD and not outcome.hit
        visits.visit()
    return hits, forward, unseen, visits.coverage()


def run_learning(agent: SelfLearningAgent, robot: Body, cycles: int, free: np.ndarray) -> tuple[int, int, int, float]:
    """:func:`run_frozen`'s measures of ``cycles`` greedy cycles with learning on, on a copy of ``agent`` whose
    exploration is 0 (``agent`` itself is left as it was)."""
    learner = copy.deepcopy(agent)
    q = learner.q.config
    learner.q.config = replace(q, epsilon=0.0, epsilon_end=None if q.epsilon_end is None else 0.0)
    learner.state = -1  # the first reading of this start is learned first, as a run's (Session.start)
    learner.q.end_episode()
    visits = Visits(free, robot)
    hits = forward = unseen = 0
    learner.start(learner.encode(robot.sense()))
    for _ in range(cycles):
        caps = learner.states.cap_events
        c = learner.cycle(robot)
        unseen += c.event == "created" or learner.states.cap_events > caps
        hits += c.hit
        forward += c.action == FORWARD and not c.hit
        visits.visit()
    return hits, forward, unseen, visits.coverage()


def run_starts(agent: SelfLearningAgent, robot: Body, poses: list[tuple[Pose, str]], cycles: int, free: np.ndarray,
               learning: str = "frozen", world_name: str = "the world") -> list[StartResult]:  # fmt: skip
    """``cycles`` greedy cycles from each of ``poses`` (:func:`start_poses`), learning ``"frozen"``
    (:func:`run_frozen`) or ``"on"`` (:func:`run_learning`); each start senses afresh."""
    run = run_frozen if learning == "frozen" else run_learning
    starts = []
    for pose, where in poses:
        try:
            robot.reset(pose)
        except ValueError as e:  # the world's start does not fit this body
            raise UsageError(f"{world_name}: {e}") from None
        if isinstance(robot, FileRobot):
            robot.last_reading[:] = np.nan  # each start senses afresh: a stale sensor has nothing to repeat yet
        begun = robot.pose
        hits, forward, unseen, cov = run(agent, robot, cycles, free)
        starts.append(StartResult(begun, where, hits, forward, unseen, cov))
    return starts


def seed_eval_noise(body: Body, seed: int) -> None:
    """A robot file's sensor noise, drawn from :data:`EVAL_NOISE_STREAM` of ``seed`` (its own, not the poses')."""
    if isinstance(body, FileRobot):
        body.noise_rng = SplitMix64(derive_seed(seed, EVAL_NOISE_STREAM))


def evaluate(
    knowledge: str | Path,
    *,
    world: str | None = None,
    cycles: int | None = None,
    random_starts: int = DEFAULT_RANDOM_STARTS,
    seed: int = 0,
    robot: str | Path | None = None,
    learning: str = "frozen",
    other_robot: bool = False,
) -> Evaluation:
    """Run the knowledge's policy greedily, learning frozen, from each start (module docstring).

    ``world`` is a built-in world's name or a YAML path (default: the robot's paper world, env1 or
    ev3-arena; env1 for a robot file on the general sensor model); ``cycles`` per start (default 500
    for sonar13 and a robot file, 250 for ev3); the robot and its body are the knowledge's (its
    preset's body with its ``robot.*`` settings, as ``wisardq run --knowledge`` gives them).

    ``robot``: the robot file the knowledge learned on (a built-in name or a YAML path, as ``wisardq run
    --robot``). Knowledge of a built-in robot file (e.g. ``sonar13-fine``) finds it by the name it
    records; a user's robot file must be given, and one whose name or digest differs from the
    recorded one is refused, unless ``other_robot`` (``--set knowledge.other_robot=true``) and the agent can
    read it: the same robot kind and pattern length. ``learning``: ``"frozen"`` (the default) or ``"on"``
    (module docstring). Bad input raises UsageError (or KnowledgeError, WorldError, RobotFileError) naming it.
    """
    robot_def = None if robot is None else load_robot(robot)
    return evaluate_learned(load_learned(knowledge), str(knowledge), world=world, cycles=cycles,
                            random_starts=random_starts, seed=seed, robot_def=robot_def,
                            learning=learning, other_robot=other_robot)  # fmt: skip


def learned_robot(learned: Learned, source: str, given: RobotDef | None = None,
                  other_robot: bool = False) -> RobotDef | None:  # fmt: skip
    """The robot file the knowledge was learned on: ``given`` (checked by name, digest and kind against what
    the file records, as ``wisardq run --knowledge K --robot R`` checks it; with ``other_robot`` another robot
    that the agent can read), else the built-in robot file of the recorded name; None for the paper robots'
    knowledge that records none.

    Raises KnowledgeError for another robot, UsageError for a user's robot file that is not given.
    """
    recorded, kind = learned.robot_file, learned.agent.config.robot
    bits = learned.agent.config.autowisard.input_bits
    if given is not None:
        shown = given.name if Path(given.source).parent == ROBOTS_DIR else given.source  # a built-in by its name
        kn.check_learned_on(source, recorded, kind, given.identity, given.builtin_kind or FILE_ROBOT,
                            bits=(bits, given.pattern_bits), other_robot=other_robot,
                            context=f" (--robot {shown})")  # fmt: skip
        return given
    if recorded is None:
        return None
    name = recorded[0]
    if name not in builtin_robots():
        raise UsageError(f"{source}: learned on robot {name!r}, a robot file that is not built in: pass --robot FILE "
                         "(the robot file it learned on) to wisardq eval")  # fmt: skip
    builtin = load_robot(name)
    # the same name, another definition: the user's own file of that name
    kn.check_learned_on(source, recorded, kind, builtin.identity, builtin.builtin_kind or FILE_ROBOT,
                        bits=(bits, builtin.pattern_bits), other_robot=other_robot,
                        context=f" (the built-in {name!r}); pass --robot FILE with the robot file it learned on")
    return builtin


def eval_body(world: World, learned: Learned, robot_def: RobotDef | None, seed: int) -> Body:
    """The body the knowledge is judged in: the paper robot of its kind, or its robot file's, as ``wisardq run
    --knowledge`` builds it. A robot file's sensor noise draws from :data:`EVAL_NOISE_STREAM` of the seed."""
    kind = learned.agent.config.robot
    if kind != FILE_ROBOT:
        return make_body(world, kind, seed, learned.robot_params, None, robot_def)
    body = make_body(world, kind, seed, None, None, robot_def)  # the file is the whole body: no robot.* keys
    seed_eval_noise(body, seed)
    return body


def evaluate_learned(
    learned: Learned,
    source: str,
    *,
    world: str | None = None,
    cycles: int | None = None,
    random_starts: int = DEFAULT_RANDOM_STARTS,
    seed: int = 0,
    robot_def: RobotDef | None = None,
    learning: str = "frozen",
    other_robot: bool = False,
) -> Evaluation:
    """:func:`evaluate` of a loaded knowledge file (:func:`~wisardq.loop.session.load_learned`; its agent is
    left exactly as it was), ``source`` naming it in the result; ``robot_def`` the robot file it learned on,
    or with ``other_robot`` one it can read (:func:`learned_robot`)."""
    if learning not in LEARNING:
        raise UsageError(f"--learning: expected one of {', '.join(LEARNING)}, got {learning!r}")
    if not _whole(random_starts, 0, MAX_STARTS):
        raise UsageError(f"--random-starts: expected an integer in [0, {MAX_STARTS}], got {random_starts!r}")
    if cycles is not None and not _whole(cycles, 1, MAX_CYCLES):
        raise UsageError(f"--cycles: expected an integer in [1, {MAX_CYCLES:.0e}], got {cycles!r}")
    try:
        check_seed(seed)
    except ValueError as e:
        raise UsageError(f"--seed: {e}") from None
    agent, kind = learned.agent, learned.agent.config.robot
    # the body a robot file's knowledge names but does not hold
    robot_def = learned_robot(learned, source, robot_def, other_robot)
    world_name = world or DEFAULT_WORLD[kind]
    w = resolve_world(world_name)
    n = cycles or DEFAULT_CYCLES[kind]
    robot = eval_body(w, learned, robot_def, seed)
    poses = start_poses(w, robot.radius_m, random_starts, seed)
    if not poses:
        raise UsageError(f"world {world_name} has no start pose: give --random-starts M (at least 1) to start from "
                         "random free poses")  # fmt: skip
    free = coverage_cells(w, COVERAGE_CELL_M, radius=robot.radius_m)
    starts = run_starts(agent, robot, poses, n, free, learning, world_name)
    cfg = agent.config
    name = kind if robot_def is None else robot_def.name  # metrics.json's robot: a robot file's own name
    return Evaluation(source, world_name, name, learned.preset, cfg.pairing, cfg.reward, agent.n_states,
                      seed, n, starts, learning)  # fmt: skip


def _whole(v: object, lo: int, hi: int) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi
