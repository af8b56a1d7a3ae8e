"""Generalisation: does knowledge learned in one world help in a world never seen? (issue 13, item 5)

A learner trains for ``train_cycles`` cycles in a *source* and its knowledge is carried to an
unseen *target* world, where the figure is the number of hits in the first ``target_cycles``
(1,000) cycles. Four learners per preset, on the preset's body (:func:`~wisardq.config.presets.preset_body`)
and with the preset's Q-learning parameters, epsilon schedule and rewards:

* ``autowisard-q`` carried over: the agent trained in the source, carried through the knowledge
  format (:func:`wisardq.knowledge.to_dict` -> JSON text -> :func:`wisardq.knowledge.from_dict`,
  exactly what a knowledge file does), then run in the target by the batched rollout kernel;
* ``tabular-q`` carried over: Q-learning where every distinct 30-bit pattern is its own state
  (the ablation of :class:`wisardq.baselines.policies.TabularQPolicy`), its table of
  pattern -> Q row carried over in process;
* both again from nothing in the target.

Sources: ``env1`` (``train_cycles`` cycles there) and ``generated`` (the generated worlds of
:data:`SOURCE_WORLD_SEEDS` in sequence, ``train_cycles / len(worlds)`` cycles each, so both sources
give the same number of training cycles). Targets: the generated worlds of
:data:`TARGET_WORLD_SEEDS`, kinds in turn (:func:`wisardq.experiments.navigation.generated_worlds`);
no constant was tuned on any generated world and the targets differ from the source worlds.
Robot seeds: :data:`~wisardq.experiments.seeds.GENERALISATION_SEEDS` (held out). Seed s seeds
the learners and the start pose as ``wisardq run --seed s`` does; the carried learner keeps the
generator states (and the epsilon clock) its knowledge recorded, as a knowledge file does.

Why a compiled tabular learner here: ``TabularQPolicy`` runs through the Gymnasium environment one
Python step at a time with the paper preset's Q parameters, and its table cannot be carried into
the batched kernel. :func:`tabular_rollout_kernel` is the fused rollout of
:mod:`wisardq.loop.rollout` (the same ``body_cycle``, ``epsilon_at``, ``act`` and ``update``, in the
same order and on the same generators) with ``AutoWiSARD.learn`` replaced by an exact lookup of
the pattern in an open-addressing hash table (key = the 30 bits as an integer). A pattern seen
for the first time gets the next state and a zero Q row, as ``TabularQPolicy`` does.

Besides hits, each target run records why a learner did (not) generalise:

* ``states_before``: states carried in (0 from nothing);
* ``new_states``: states created in the target run;
* ``unseen_share``: the share of the target run's learn steps (the first reading and one per
  cycle) whose state was not carried in - for the table, a pattern the carried table had never
  seen; for AutoWiSARD, a class it invented in the target world;
* ``created_share``: the share of learn steps that created a state (AutoWiSARD's ``created``
  event; the table's first sight of a pattern); 1 - it is the share answered by an existing state
  (AutoWiSARD: ``recognized`` or ``trained``).

Per seed the figures are averaged over the target worlds; the table gives their mean over seeds
with a 95 % bootstrap interval (:func:`~wisardq.experiments.common.mean_ci`). The interval is over
seeds (the unit the knowledge is learned on) for this fixed set of target worlds.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import astuple, dataclass, field, fields
from typing import Any

import numpy as np
from numba import njit, prange

from wisardq import knowledge
from wisardq.agent import EVENT_CODES, SelfLearningAgent
from wisardq.baselines.policies import TABULAR_MAX_STATES
from wisardq.config.presets import preset
from wisardq.encoding import PATTERN_BITS
from wisardq.experiments.common import Estimate, mean_ci
from wisardq.experiments.navigation import generated_worlds
from wisardq.loop.rollout import SENSE_ANY, AgentArrays, act_and_sense, robot_rows, sense_encode
from wisardq.loop.session import RobotRun, Session, Trace, make_robot, resolve_world
from wisardq.rl import qlearning as Q
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import new_fan
from wisardq.sim.world import World

PRESETS = ("paper-sim", "nav")
METHODS = ("autowisard-q", "tabular-q")
SOURCES = ("env1", "generated")
START_NOTHING = "nothing"
TARGET_WORLD_SEEDS = range(100, 120)
"""World seeds of the unseen targets (kinds in turn); disjoint from the sources and from the learning benchmark's
generated worlds (:data:`~wisardq.experiments.seeds.NAV_WORLD_SEEDS`, 0-19)."""
SOURCE_WORLD_SEEDS = range(200, 205)
"""World seeds of the generated source: the learner drives through them in sequence."""
TRAIN_CYCLES = 20_000
TARGET_CYCLES = 1_000
HASH_SLOTS = 1 << 15  # > 2 * TABULAR_MAX_STATES: the probe sequences stay short
CREATED = EVENT_CODES["created"]
CARRIED = ("n_states", "steps", "last_spin")  # a tabular learner's counters that go on from world to world


# -- the tabular learner, compiled ----------------------------------------------------------------
@njit(cache=True)
def tabular_state(keys: np.ndarray, vals: np.ndarray, row: Any, bits: np.ndarray) -> tuple[int, bool]:
    """The state of pattern ``bits``: its row if seen before, else a new row (returns (state, created))."""
    key = 0
    for i in range(bits.shape[0]):
        key |= np.int64(bits[i]) << i
    n = keys.shape[0]
    h = (key * 2654435761) % n  # key < 2**30: the product fits int64
    while keys[h] != -1 and keys[h] != key:
        h = (h + 1) % n
    if keys[h] == key:
        return vals[h], False
    s = row.n_states
    if s >= TABULAR_MAX_STATES:
        raise ValueError("tabular Q: more distinct patterns than rows")
    keys[h] = key
    vals[h] = s
    row.n_states = s + 1
    return s, True


@njit(cache=True)
def tabular_rollout_kernel(
    index: GridIndex,
    pose: np.ndarray,
    row: Any,
    keys: np.ndarray,
    vals: np.ndarray,
    table: np.ndarray,
    q_rng: np.ndarray,
    rewards: np.ndarray,
    cycles: int,
    out_states: np.ndarray,
    out_created: np.ndarray,
    out_hits: np.ndarray,
) -> None:
    """:func:`wisardq.loop.rollout.rollout_kernel` with the state an exact lookup of the pattern.

    ``out_states`` / ``out_created`` have C + 1 entries (entry 0: the first reading, when the robot
    had no state yet; else -1 / False), ``out_hits`` C.
    """
    sensor_buf = np.empty(13 if row.kind == 0 else 3, dtype=np.float64)
    fan = new_fan()  # SENSE_ANY keeps no directions: body_cycle's slot for them
    bits = np.empty(PATTERN_BITS, dtype=np.uint8)
    out_states[0] = -1
    out_created[0] = False
    if row.state < 0:
        sense_encode(index, pose, row, fan, sensor_buf, bits)
        s0, c0 = tabular_state(keys, vals, row, bits)
        row.state = s0
        out_states[0] = s0
        out_created[0] = c0
    for i in range(cycles):
        s = row.state
        a, r, hit = act_and_sense(SENSE_ANY, index, pose, row, table, q_rng, rewards, fan, sensor_buf, bits)
        s1, c1 = tabular_state(keys, vals, row, bits)
        row.state = s1
        Q.update(table, s, a, r, s1, row.alpha, row.gamma)
        out_states[i + 1] = s1
        out_created[i + 1] = c1
        out_hits[i] = hit


@njit(cache=True, parallel=True)
def tabular_batch_kernel(
    index: GridIndex,
    poses: np.ndarray,
    rows: np.ndarray,
    keys: np.ndarray,
    vals: np.ndarray,
    tables: np.ndarray,
    q_rng: np.ndarray,
    rewards: np.ndarray,
    cycles: int,
    out_states: np.ndarray,
    out_created: np.ndarray,
    out_hits: np.ndarray,
) -> None:
    """:func:`tabular_rollout_kernel` for B robots in parallel threads (row b = robot b)."""
    for b in prange(poses.shape[0]):
        tabular_rollout_kernel(
            index, poses[b], rows[b], keys[b], vals[b], tables[b], q_rng[b], rewards[b], cycles,
            out_states[b], out_created[b], out_hits[b],
        )  # fmt: skip


@dataclass
class TabularTrace:
    states: np.ndarray  # (B, C + 1)
    created: np.ndarray  # (B, C + 1) bool
    hits: np.ndarray  # (B, C) bool


@dataclass
class TabularLearners:
    """B tabular Q-learners (one per seed) as arrays: what a carried-over table consists of."""

    preset: str
    seeds: list[int]
    counters: np.ndarray  # (B,) ROBOT_ROW: n_states (patterns seen), steps and last_spin are what carries over
    keys: np.ndarray  # (B, HASH_SLOTS) int64, -1 empty
    vals: np.ndarray  # (B, HASH_SLOTS) int64, the state of each key
    tables: np.ndarray  # (B, TABULAR_MAX_STATES, 3)
    q_rng: np.ndarray  # (B, 1) uint64

    @classmethod
    def fresh(cls, preset_name: str, seeds: list[int]) -> TabularLearners:
        """Knowing nothing; the epsilon-greedy generator is seeded as the agent's (sub-stream 2)."""
        agents = _fresh_agents(preset_name, seeds)
        b = len(seeds)
        counters = robot_rows(b)
        counters["last_spin"] = [ag.last_spin for ag in agents]
        return cls(preset_name, list(seeds), counters, np.full((b, HASH_SLOTS), -1, dtype=np.int64),
                   np.zeros((b, HASH_SLOTS), dtype=np.int64), np.zeros((b, TABULAR_MAX_STATES, 3)),
                   np.stack([a.q.rng.state for a in agents]))  # fmt: skip

    def copy(self) -> TabularLearners:
        return TabularLearners(self.preset, list(self.seeds), self.counters.copy(), self.keys.copy(), self.vals.copy(),
                               self.tables.copy(), self.q_rng.copy())  # fmt: skip

    @property
    def n_states(self) -> np.ndarray:
        return self.counters["n_states"].copy()

    def run(self, world: World, cycles: int) -> TabularTrace:
        """Place robot b in ``world`` (start pose of seed b, a new reading) and run ``cycles`` cycles."""
        robots = [make_robot(world, "sonar13", s, None, self.preset) for s in self.seeds]
        arrays = AgentArrays.stack(_fresh_agents(self.preset, self.seeds), robots)  # body + Q parameters
        rows = arrays.rows
        for name in CARRIED:
            rows[name] = self.counters[name]
        rows["state"] = -1  # a new run starts from a new reading
        b = len(self.seeds)
        out = TabularTrace(np.zeros((b, cycles + 1), dtype=np.int64), np.zeros((b, cycles + 1), dtype=np.bool_),
                           np.zeros((b, cycles), dtype=np.bool_))  # fmt: skip
        kernel: Any = tabular_batch_kernel  # numba's Dispatcher stubs cannot type the world.index call
        kernel(world.index, arrays.poses, rows, self.keys, self.vals, self.tables, self.q_rng, arrays.rewards, cycles,
               out.states, out.created, out.hits)  # fmt: skip
        for name in CARRIED:
            self.counters[name] = rows[name]
        return out


def _fresh_agents(preset_name: str, seeds: list[int]) -> list[SelfLearningAgent]:
    cfg = preset(preset_name)
    return [SelfLearningAgent(cfg.with_seed(s)) for s in seeds]


# -- AutoWiSARD-Q, through the runner's batched session -------------------------------------------
def run_agents(world: World, agents: list[SelfLearningAgent], preset_name: str, seeds: list[int],
               cycles: int, keep: bool) -> list[Trace]:  # fmt: skip
    """Run the agents in ``world`` from seed b's start pose; ``keep``: write what they learn back into them."""
    robots = [make_robot(world, "sonar13", s, None, preset_name) for s in seeds]
    for a in agents:
        a.state = -1  # as Session.start: a new run starts from a new reading
    runs = [RobotRun(r, a, preset_name, s, a.n_states, Trace.empty(cycles))
            for r, a, s in zip(robots, agents, seeds, strict=True)]  # fmt: skip
    session = Session(world, runs, cycles)
    while not session.finished:
        session.advance(5_000)
    if keep:
        session.finish()
    return [t for r in runs if (t := r.trace) is not None]


def carry(agent: SelfLearningAgent, preset_name: str) -> SelfLearningAgent:
    """The agent as a knowledge file would carry it: to_dict -> JSON text -> from_dict (validated)."""
    return knowledge.from_dict(json.loads(knowledge.dumps(knowledge.to_dict(agent, preset_name))), "<carried>")


def source_worlds(source: str) -> list[World]:
    if source == "env1":
        return [resolve_world("env1")]
    if source == "generated":
        return generated_worlds(SOURCE_WORLD_SEEDS)
    raise ValueError(f"unknown source {source!r}; expected one of {', '.join(SOURCES)}")


def split_cycles(total: int, n: int) -> list[int]:
    """``total`` cycles over ``n`` worlds in sequence (the first ones take the remainder)."""
    return [total // n + (1 if i < total % n else 0) for i in range(n)]


def train_autowisard(preset_name: str, seeds: list[int], worlds: list[World], cycles: int) -> list[SelfLearningAgent]:
    agents = _fresh_agents(preset_name, seeds)
    for w, c in zip(worlds, split_cycles(cycles, len(worlds)), strict=True):
        if c > 0:
            run_agents(w, agents, preset_name, seeds, c, keep=True)
    return [carry(a, preset_name) for a in agents]


def train_tabular(preset_name: str, seeds: list[int], worlds: list[World], cycles: int) -> TabularLearners:
    learners = TabularLearners.fresh(preset_name, seeds)
    for w, c in zip(worlds, split_cycles(cycles, len(worlds)), strict=True):
        if c > 0:
            learners.run(w, c)
    return learners


# -- the experiment -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Record:
    """One learner, one seed, one target world: the first ``target_cycles`` cycles there."""

    preset: str
    method: str
    start: str  # "env1", "generated" (carried over) or "nothing"
    seed: int
    world: str
    hits: int
    states_before: int
    new_states: int
    unseen_share: float
    created_share: float


def _record(p: str, method: str, start: str, seed: int, world: str, hits: np.ndarray, states: np.ndarray,
            created: np.ndarray, before: int) -> Record:  # fmt: skip
    return Record(p, method, start, seed, world, int(hits.sum()), int(before), int(created.sum()),
                  float((states >= before).mean()), float(created.mean()))  # fmt: skip


@dataclass
class Result:
    seeds: list[int]
    targets: list[str]
    train_cycles: int
    target_cycles: int
    sources: dict[str, list[str]]
    records: list[Record] = field(default_factory=list)

    def per_seed(self, p: str, method: str, start: str, what: str) -> np.ndarray:
        """Figure ``what`` of each seed, averaged over the target worlds (seed order of ``seeds``)."""
        rows = [r for r in self.records if (r.preset, r.method, r.start) == (p, method, start)]
        return np.array([np.mean([getattr(r, what) for r in rows if r.seed == s]) for s in self.seeds])

    def estimate(self, p: str, method: str, start: str, what: str = "hits") -> Estimate:
        return mean_ci(self.per_seed(p, method, start, what))

    def difference(self, p: str, a: tuple[str, str], b: tuple[str, str], what: str = "hits") -> Estimate:
        """Per-seed paired difference a - b of (method, start) pairs, mean with its interval."""
        return mean_ci(self.per_seed(p, *a, what) - self.per_seed(p, *b, what))

    def to_dict(self) -> dict[str, object]:
        """The raw figures: ``columns`` names the fields of each row of ``records`` (one per run)."""
        return {
            "seeds": self.seeds, "targets": self.targets, "train_cycles": self.train_cycles,
            "target_cycles": self.target_cycles, "sources": self.sources,
            "columns": [f.name for f in fields(Record)],
            "records": [list(astuple(r)) for r in self.records],
        }  # fmt: skip


def run(
    seeds: list[int],
    target_seeds: list[int] | range = TARGET_WORLD_SEEDS,
    presets: tuple[str, ...] | list[str] = PRESETS,
    train_cycles: int = TRAIN_CYCLES,
    target_cycles: int = TARGET_CYCLES,
    sources: tuple[str, ...] | list[str] = SOURCES,
    on_progress: Callable[[str], None] | None = None,
) -> Result:
    """The whole experiment: every preset x learner x start, every seed, every target world."""
    say = on_progress or (lambda _m: None)
    seeds = list(seeds)
    targets = generated_worlds(list(target_seeds))
    src = {s: source_worlds(s) for s in sources}
    clash = {w.name for ws in src.values() for w in ws} & {w.name for w in targets}
    if clash:
        raise ValueError(f"target worlds must be unseen, but {', '.join(sorted(clash))} are source worlds")
    res = Result(seeds, [w.name for w in targets], train_cycles, target_cycles,
                 {s: [w.name for w in ws] for s, ws in src.items()})  # fmt: skip
    for p in presets:
        aw = {s: train_autowisard(p, seeds, ws, train_cycles) for s, ws in src.items()}
        tab = {s: train_tabular(p, seeds, ws, train_cycles) for s, ws in src.items()}
        say(f"{p}: trained on {', '.join(src)}")
        for w in targets:
            for start in (*src, START_NOTHING):
                agents = [carry(a, p) for a in aw[start]] if start in aw else _fresh_agents(p, seeds)
                before = [a.n_states for a in agents]
                for i, t in enumerate(run_agents(w, agents, p, seeds, target_cycles, keep=False)):
                    res.records.append(_record(p, "autowisard-q", start, seeds[i], w.name, t.hits, t.states,
                                               t.events == CREATED, before[i]))  # fmt: skip
                learners = tab[start].copy() if start in tab else TabularLearners.fresh(p, seeds)
                tbefore = learners.n_states
                tt = learners.run(w, target_cycles)
                for i in range(len(seeds)):
                    res.records.append(_record(p, "tabular-q", start, seeds[i], w.name, tt.hits[i], tt.states[i],
                                               tt.created[i], int(tbefore[i])))  # fmt: skip
        say(f"{p}: {len(targets)} target worlds done")
    return res


# -- the tables -----------------------------------------------------------------------------------
def table(res: Result) -> list[str]:
    lines = [
        f"| preset | learner | start | hits in the first {res.target_cycles:,} cycles, mean [95 % CI] | "
        "states carried in | new states in the target | learn steps in states not carried in | "
        "learn steps that created a state |",
        "|---|---|---|---|---|---|---|---|",
    ]
    presets = list(dict.fromkeys(r.preset for r in res.records))
    starts = [*res.sources, START_NOTHING]
    for p in presets:
        for start in starts:
            for m in METHODS:
                h = res.estimate(p, m, start)
                label = f"carried from {start}" if start != START_NOTHING else "from nothing"
                lines.append(
                    f"| {p} | {m} | {label} | {h.text('{:.1f}')} | "
                    f"{res.per_seed(p, m, start, 'states_before').mean():.0f} | "
                    f"{res.per_seed(p, m, start, 'new_states').mean():.1f} | "
                    f"{res.per_seed(p, m, start, 'unseen_share').mean():.1%} | "
                    f"{res.per_seed(p, m, start, 'created_share').mean():.1%} |"
                )
    return lines


def differences(res: Result) -> list[str]:
    """Paired per-seed differences in hits: carrying vs nothing, and AutoWiSARD vs the table."""
    lines = ["| preset | comparison | difference in hits, mean [95 % CI] |", "|---|---|---|"]
    presets = list(dict.fromkeys(r.preset for r in res.records))
    for p in presets:
        for start in res.sources:
            for m in METHODS:
                d = res.difference(p, (m, start), (m, START_NOTHING))
                lines.append(f"| {p} | {m}: carried from {start} - from nothing | {d.text('{:+.1f}')} |")
        for start in (*res.sources, START_NOTHING):
            d = res.difference(p, ("autowisard-q", start), ("tabular-q", start))
            label = f"carried from {start}" if start != START_NOTHING else "from nothing"
            lines.append(f"| {p} | autowisard-q - tabular-q, {label} | {d.text('{:+.1f}')} |")
    return lines


def same_runs(res: Result, p: str, start: str) -> tuple[int, int]:
    """(runs where AutoWiSARD-Q and tabular Q had the same hits, states and created share; runs compared)."""
    key = {(r.method, r.seed, r.world): (r.hits, r.states_before, r.new_states, r.created_share)
           for r in res.records if (r.preset, r.start) == (p, start)}  # fmt: skip
    pairs = [(key[("autowisard-q", s, w)], key[("tabular-q", s, w)]) for s in res.seeds for w in res.targets]
    return sum(a == b for a, b in pairs), len(pairs)
