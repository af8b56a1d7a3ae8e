"""The fused rollout: many cycles of the whole self-learning loop in one compiled call (DESIGN §3, §9).

:func:`rollout_kernel` composes the very kernels the step-by-step path uses - the sensor kernels
of :mod:`wisardq.sim.robot`, the encoders of :mod:`wisardq.encoding`, AutoWiSARD's ``learn``, the
Q-learner's ``act``/``update``, the reward table and ``move_kernel`` - in the order of
:class:`wisardq.agent.SelfLearningAgent`, so both paths give identical states, actions, Q-values
and poses for a seed (tested). :func:`batch_rollout_kernel` runs B independent robots, each with
its own learners and generators, in parallel threads over the same world.

The learner state lives in an :class:`AgentArrays` (a batch of one for a single robot), which can
be built from and written back to :class:`SelfLearningAgent` objects. The kernels take it as named
tuples, as the world's :class:`~wisardq.sim.grid.GridIndex` is: :class:`LearnerArrays`,
:class:`IntrinsicArrays`, :class:`RolloutTags` and the records of a :class:`BatchTrace`; and each
robot's settings and counters as one structured row of :data:`ROBOT_ROW` (fields by name).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange, types
from numba.extending import overload

from wisardq.agent import SelfLearningAgent
from wisardq.encoding import (
    PATTERN_BITS,
    TABLE1_IS_LE,
    TABLE1_SENSOR,
    TABLE4_CODES,
    encode_ev3_kernel,
    encode_sonar13_kernel,
)
from wisardq.rl import qlearning as Q
from wisardq.rl.intrinsic import IntrinsicState, intrinsic_reward, odometry_step
from wisardq.rl.rewards import next_last_spin, reward
from wisardq.rl.schedule import epsilon_at
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.geometry import FAN_BRUTE_MAX_ITEMS
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import (
    SimRobot,
    cone_edges,
    ev3_sense_kernel,
    move_kernel,
    new_fan,
    sonar13_cones,
    sonar13_rays_fan,
    sonar13_rays_grid,
    sonar13_sense,
)
from wisardq.wnn import autowisard_kernels as AW


def borrowing_kernel(fn: Any) -> Any:
    """``njit(cache=True)`` without numba's reference counting, for a kernel called every cycle.

    Such a kernel allocates nothing and only borrows arrays its caller keeps alive, so counting
    references to them buys nothing. With counting, numba increfed and decrefed each array
    argument on entry and on every return: in a perf profile of a batch, those calls were second
    only to the rays (issue 17; docs/benchmarks.md). A kernel that allocated would fail to compile,
    not misbehave.
    """
    return njit(cache=True, _nrt=False)(fn)  # type: ignore[call-overload]  # numba's option, not in its stubs


KIND_CODES = {"sonar13": 0, "ev3": 1, "file": 2}  # file: a robot file's body (loop/file_rollout.py)

_F, _I = np.float64, np.int64
# One robot's settings and counters, a record per robot: the kernels read them by name (row.step_m).
ROBOT_ROW = np.dtype(
    [
        # the body and its sensors (wisardq.sim.robot.SimRobot)
        ("kind", _I), ("step_m", _F), ("spin_deg", _F), ("radius_m", _F), ("range_m", _F), ("reach_m", _F),
        ("beam_deg", _F),
        ("threshold", _F),  # the encoder's (Table 1: metres; Table 4: centimetres)
        # AutoWiSARD (Figure 6), as AutoWiSARDConfig resolves it
        ("theta", _F), ("w_min", _I), ("w_max", _I), ("partial", _I), ("relative", _I), ("cap_recognize", _I),
        ("bleach", _I),
        # Q-learning (Table 3) and its exploration schedule
        ("alpha", _F), ("gamma", _F), ("epsilon", _F), ("epsilon_end", _F), ("epsilon_cycles", _I),
        # what the run changes: Q-table rows in use, the last spin (Tables 2/5), the state, actions taken
        ("n_states", _I), ("last_spin", _I), ("state", _I), ("steps", _I),
    ],
    align=True,
)  # fmt: skip


def robot_rows(n: int) -> np.ndarray:
    """``n`` zeroed :data:`ROBOT_ROW` records."""
    return np.zeros(n, dtype=ROBOT_ROW)


class LearnerArrays(NamedTuple):
    """A robot's learners as the kernels take them (a batch's: the same arrays stacked, row b = robot b)."""

    rams: np.ndarray  # AutoWiSARD's RAMs (N, 2**n, K) uint32
    mirror: np.ndarray  # their fired mirror (AW.new_mirror), kept by the learn steps that write the RAMs
    counts: np.ndarray  # (K,) patterns trained into each class
    awmeta: np.ndarray  # (3,) classes, cap events, last score
    mapping: np.ndarray  # (N, n) the input bits of each RAM
    aw_rng: np.ndarray  # (1,) uint64, AutoWiSARD's generator
    table: np.ndarray  # (K, 3) the Q-table
    q_rng: np.ndarray  # (1,) uint64, the epsilon-greedy generator
    rewards: np.ndarray  # (4,) the reward table (Tables 2 / 5)


class IntrinsicArrays(NamedTuple):
    """The intrinsic reward's state (:class:`~wisardq.rl.intrinsic.IntrinsicState`) and weights
    (``IntrinsicConfig.as_array``), in the order :func:`~wisardq.rl.intrinsic.intrinsic_reward` takes them."""

    odometry: np.ndarray
    keys: np.ndarray
    habit: np.ndarray
    last: np.ndarray
    meta: np.ndarray
    weights: np.ndarray


class RolloutTags(NamedTuple):
    """What one compiled rollout is specialised to (empty arrays whose dtype tells numba; see below)."""

    sensor: np.ndarray  # SENSE_*
    score: np.ndarray  # AW.SCORE_*
    train: np.ndarray  # AW.TRAIN_*
    reward: np.ndarray  # REWARD_*

# Which sensor model a compiled rollout runs, told to numba by the dtype of an empty "tag" array
# (one compiled rollout per tag): a cold run compiles only the model its robots use instead of all
# of them (issue 17: the cones alone were a quarter of a cold `wisardq run`). SENSE_ANY chooses at
# run time from kind, beam and world size, as sense_encode does; every tag runs the same kernels.
SENSE_ANY = np.empty(0, dtype=np.int64)
SENSE_RAYS_FAN = np.empty(0, dtype=np.uint8)  # sonar13, exact rays, small world (cast_fan_brute)
SENSE_RAYS_GRID = np.empty(0, dtype=np.uint16)  # sonar13, exact rays, large world (grid walk)
SENSE_CONES = np.empty(0, dtype=np.uint32)  # sonar13, beam cones
SENSE_EV3 = np.empty(0, dtype=np.int8)  # ev3: ultrasonic and two bumpers


def sense_tag(world_index: GridIndex, rows: np.ndarray) -> np.ndarray:
    """The tag of the one sensor model all robots of a batch (their :data:`ROBOT_ROW` s) use in this world,
    else SENSE_ANY."""
    kinds = set(rows["kind"].tolist())
    if kinds == {1}:
        return SENSE_EV3
    if kinds != {0}:
        return SENSE_ANY
    cones = rows["beam_deg"] > 0.0
    if cones.all():
        return SENSE_CONES
    if cones.any():
        return SENSE_ANY
    small = world_index.segments.shape[0] + world_index.circles.shape[0] <= FAN_BRUTE_MAX_ITEMS
    return SENSE_RAYS_FAN if small else SENSE_RAYS_GRID


# Which reward a compiled rollout computes, by the same device: the table (Tables 2 and 5) or the
# intrinsic reward (wisardq.rl.intrinsic), so a table run compiles none of the intrinsic code.
REWARD_TABLE = np.empty(0, dtype=np.int64)
REWARD_INTRINSIC = np.empty(0, dtype=np.float64)


def reward_tag(intrinsic: bool) -> np.ndarray:
    return REWARD_INTRINSIC if intrinsic else REWARD_TABLE


def learn_tags(rows: np.ndarray, n_rams: int) -> tuple[np.ndarray, np.ndarray]:
    """AutoWiSARD's score and training tags (AW.SCORE_*, AW.TRAIN_*) if all robots share them, else *_ANY.

    The paper's score reads the fired mirror (AW.SCORE_MIRRORED) when its ``n_rams`` fit a byte.
    """
    relative = set(rows["relative"].tolist())
    partial = set(rows["partial"].tolist())
    score = AW.score_tag(bool(relative.pop()), n_rams) if len(relative) == 1 else AW.SCORE_ANY
    train = AW.train_tag(bool(partial.pop())) if len(partial) == 1 else AW.TRAIN_ANY
    return score, train


@njit(cache=True)
def sense_encode(
    index: GridIndex,
    pose: np.ndarray,
    row: Any,
    fan: np.ndarray,
    sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> None:
    """robot.sense() then the Table 1 / Table 4 encoder, into ``bits``, for the body of ``row`` (a
    :data:`ROBOT_ROW`); ``fan`` is a direction cache and scratch (:func:`~wisardq.sim.robot.new_fan`),
    so that it allocates nothing."""
    if row.kind == 0:
        sonar13_sense(index, pose, row.radius_m, row.range_m, row.beam_deg, fan, sensor_buf)
        encode_sonar13_kernel(sensor_buf, row.threshold, TABLE1_SENSOR, TABLE1_IS_LE, bits)
    else:
        ev3_sense_kernel(index, pose, row.radius_m, row.range_m, row.reach_m, sensor_buf)
        encode_ev3_kernel(sensor_buf[0], sensor_buf[1] > 0.5, sensor_buf[2] > 0.5, row.threshold, TABLE4_CODES, bits)


def sense_for(
    tag: np.ndarray,
    index: GridIndex,
    pose: np.ndarray,
    row: Any,
    fan: np.ndarray,
    sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> None:
    """:func:`sense_encode` with the sensor model fixed by ``tag`` when the kernel is compiled.

    ``fan`` is the sonar direction cache (:func:`~wisardq.sim.robot.new_fan`) that SENSE_RAYS_FAN keeps.
    """
    sense_encode(index, pose, row, fan, sensor_buf, bits)


@overload(sense_for)  # compiled once per tag, shared by the first reading and body_cycle
def _sense_for(tag, index, pose, row, fan, sensor_buf, bits):
    dtype = tag.dtype
    if dtype == types.uint8:

        def rays_fan(tag, index, pose, row, fan, sensor_buf, bits):
            sonar13_rays_fan(index.segments, index.circles, pose, row.radius_m, row.range_m, fan, sensor_buf)
            encode_sonar13_kernel(sensor_buf, row.threshold, TABLE1_SENSOR, TABLE1_IS_LE, bits)

        return rays_fan
    if dtype == types.uint16:

        def rays_grid(tag, index, pose, row, fan, sensor_buf, bits):
            sonar13_rays_grid(index, pose, row.radius_m, row.range_m, sensor_buf)
            encode_sonar13_kernel(sensor_buf, row.threshold, TABLE1_SENSOR, TABLE1_IS_LE, bits)

        return rays_grid
    if dtype == types.uint32:

        def cones(tag, index, pose, row, fan, sensor_buf, bits):
            sonar13_cones(index, pose, row.radius_m, row.range_m, row.beam_deg, cone_edges(fan), sensor_buf)
            encode_sonar13_kernel(sensor_buf, row.threshold, TABLE1_SENSOR, TABLE1_IS_LE, bits)

        return cones
    if dtype == types.int8:

        def ev3(tag, index, pose, row, fan, sensor_buf, bits):
            ev3_sense_kernel(index, pose, row.radius_m, row.range_m, row.reach_m, sensor_buf)
            encode_ev3_kernel(sensor_buf[0], sensor_buf[1] > 0.5, sensor_buf[2] > 0.5, row.threshold, TABLE4_CODES,
                              bits)  # fmt: skip

        return ev3

    def any_model(tag, index, pose, row, fan, sensor_buf, bits):
        sense_encode(index, pose, row, fan, sensor_buf, bits)

    return any_model


@borrowing_kernel
def first_reading(
    tag: np.ndarray, index: GridIndex, pose: np.ndarray, row: Any, fan: np.ndarray, sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> None:  # fmt: skip
    """:func:`sense_for` for the rollout's first reading, compiled as :func:`body_cycle` is (without
    reference counting), so that both share one compile of the sensor model."""
    sense_for(tag, index, pose, row, fan, sensor_buf, bits)


@borrowing_kernel
def body_cycle(
    tag: np.ndarray,
    index: GridIndex,
    pose: np.ndarray,
    action: int,
    last_spin: int,
    row: Any,
    rewards: np.ndarray,
    fan: np.ndarray,
    sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> tuple[float, bool, int]:
    """What the body does in a cycle: act, reward (Tables 2/5), sense and encode the new reading.

    Returns (reward, hit, the remembered spin direction). Shared by the fused rollout and the
    Gymnasium environments (wisardq.envs.kernels); ``tag`` is a SENSE_* array (:func:`sense_for`);
    ``row`` a :data:`ROBOT_ROW` whose body fields it reads.
    ``fan`` is the sonar direction cache (:func:`~wisardq.sim.robot.new_fan`): the fused rollout
    keeps one from cycle to cycle; a caller without one passes a fresh one.
    """
    hit = move_kernel(index, pose, action, row.step_m, row.spin_deg, row.radius_m, fan)
    r = reward(rewards, action, last_spin, hit and action == FORWARD)
    sense_for(tag, index, pose, row, fan, sensor_buf, bits)
    return r, hit, next_last_spin(action, last_spin)


def reward_for(
    tag: np.ndarray, r: float, intrinsic: IntrinsicArrays, action: int, hit: bool, blocked: bool, row: Any,
    score: int, max_score: int,
) -> float:  # fmt: skip
    """The cycle's reward: ``r`` (the table's) for REWARD_TABLE, the intrinsic reward for REWARD_INTRINSIC.

    ``hit`` is what the hit rule says, ``blocked`` whether the move was undone: the odometry counts a
    forward move that was made, so under the bumper rule a bumped forward still moves (FileRobot.act).
    """
    return r


@overload(reward_for)
def _reward_for(tag, r, intrinsic, action, hit, blocked, row, score, max_score):
    if tag.dtype == types.float64:

        def intrinsic_mode(tag, r, intrinsic, action, hit, blocked, row, score, max_score):
            moved = row.step_m if action == FORWARD and not blocked else 0.0
            turned = row.spin_deg if action == SPIN_LEFT else -row.spin_deg if action == SPIN_RIGHT else 0.0
            odometry_step(intrinsic.odometry, action, moved, turned)
            return intrinsic_reward(intrinsic.weights, hit and action == FORWARD, intrinsic.odometry, intrinsic.keys,
                                    intrinsic.habit, intrinsic.last, intrinsic.meta, score, max_score)  # fmt: skip

        return intrinsic_mode

    def table_mode(tag, r, intrinsic, action, hit, blocked, row, score, max_score):
        return r

    return table_mode


@njit(cache=True, inline="always")
def choose_action(table: np.ndarray, s: int, row: Any, q_rng: np.ndarray) -> int:
    """QLearner.act: epsilon-greedy at the schedule's epsilon for this action, then the clock ticks."""
    eps = epsilon_at(row.epsilon, row.epsilon_end, row.epsilon_cycles, row.steps)
    a = Q.act(table, s, eps, q_rng)
    row.steps += 1
    return a


@njit(cache=True, inline="always")
def act_and_sense(
    tag: np.ndarray, index: GridIndex, pose: np.ndarray, row: Any, table: np.ndarray, q_rng: np.ndarray,
    rewards: np.ndarray, fan: np.ndarray, sensor_buf: np.ndarray, bits: np.ndarray,
) -> tuple[int, float, bool]:  # fmt: skip
    """The first half of a Figure 7 cycle, shared by every fused rollout: choose an action in the robot's
    state (:func:`choose_action`), act, take the table's reward and sense (:func:`body_cycle`).
    Returns (action, reward, hit); the new reading is in ``bits``."""
    a = choose_action(table, row.state, row, q_rng)
    r, hit, last_spin = body_cycle(tag, index, pose, a, row.last_spin, row, rewards, fan, sensor_buf, bits)
    row.last_spin = last_spin
    return a, r, hit


@borrowing_kernel
def learn_state(
    score_tag: np.ndarray,
    train_tag: np.ndarray,
    learners: LearnerArrays,
    row: Any,
    bits: np.ndarray,
    addr: np.ndarray,
    scratch: np.ndarray,
) -> tuple[int, int]:
    """AutoWiSARD.learn, then grow the Q-table to the state (SelfLearningAgent._learn)."""
    lr = learners
    s, e = AW.learn_tagged(
        score_tag, train_tag, lr.rams, lr.mirror, lr.counts, lr.awmeta, lr.mapping,
        AW.Rule(row.w_min, row.w_max, row.theta, row.partial != 0, row.relative != 0, row.cap_recognize != 0,
                row.bleach != 0),
        bits, lr.aw_rng, addr, scratch,
    )  # fmt: skip
    if s + 1 > row.n_states:
        row.n_states = s + 1
    row.state = s
    return s, e


NOT_RECOGNIZED = 2  # last_bits[0] when the last learn step wrote something: no pattern bit is 2


@njit(cache=True, inline="always")
def recognized_again(bits: np.ndarray, last_bits: np.ndarray) -> bool:
    """Whether ``bits`` is the pattern the last learn step recognized (``last_bits``, see :func:`remember`).

    A recognized step writes nothing (Figure 6: W_max <= r_best), and only this robot's learn
    steps write its AutoWiSARD. So the same pattern again meets the same RAMs: the step would give
    the same state with the same score, and writes nothing again. Skipping it is exact.
    """
    differ = 0
    for j in range(bits.shape[0]):  # no early exit, so it compiles to a few vector operations
        differ |= bits[j] ^ last_bits[j]
    return differ == 0


@njit(cache=True, inline="always")
def filled_bits(value: int) -> np.ndarray:
    """A pattern buffer of ``value``s: np.empty and a loop, as np.zeros made a cold start compile more."""
    bits = np.empty(PATTERN_BITS, dtype=np.uint8)
    for j in range(PATTERN_BITS):
        bits[j] = value
    return bits


@njit(cache=True, inline="always")
def no_pattern_recognized() -> np.ndarray:
    """The ``last_bits`` of a rollout call before its first learn step."""
    return filled_bits(NOT_RECOGNIZED)


@njit(cache=True, inline="always")
def remember(bits: np.ndarray, e: int, awmeta: np.ndarray, row: Any, last_bits: np.ndarray) -> None:
    """Keep the pattern of a learn step that recognized it; forget the last one after any other step.

    A recognition at the class cap (``at_cap="recognize"``: its score is below W_max) counts a cap event
    each time it runs, so it is not skipped (:func:`recognized_again`) and not kept.
    """
    if e == AW.RECOGNIZED and awmeta[AW.META_LAST_SCORE] >= row.w_max:
        for j in range(bits.shape[0]):  # a loop: a slice assignment made a cold start compile far more
            last_bits[j] = bits[j]
    else:
        last_bits[0] = NOT_RECOGNIZED


@njit(cache=True)
def rollout_kernel(
    tags: RolloutTags,
    index: GridIndex,
    pose: np.ndarray,
    row: Any,
    learners: LearnerArrays,
    intrinsic: IntrinsicArrays,
    cycles: int,
    out: BatchTrace,
    record: bool,
) -> None:
    """Run ``cycles`` Figure 7 cycles; if the robot has no state yet, learn its first reading first.

    ``row`` is the robot's :data:`ROBOT_ROW` (its counters are updated), ``learners`` its learners.
    ``out`` holds one robot's records (when ``record``): C + 1 entries for states/events/n_classes/
    poses/scores (entry 0 = before the first cycle of this call) and C for actions/hits/rewards;
    ``scores`` is the winning score of each learn step in whole RAMs (-1 when there was no class yet).
    ``tags`` are the sensor model's, the score's, the training's and the reward's (:func:`run_batch`
    picks them); the learners' ``mirror`` is kept up to date here.
    """
    sensor_model, score_tag, train_tag, reward_mode = tags  # taken once: a tuple item per cycle is a counted reference
    table, awmeta = learners.table, learners.awmeta
    n_rams = learners.mapping.shape[0]
    addr = np.empty(n_rams, dtype=np.int64)
    scratch = AW.new_scratch(learners.rams)
    sensor_buf = np.empty(13 if row.kind == 0 else 3, dtype=np.float64)
    fan = new_fan()
    bits = filled_bits(0)  # zeros: a sensor model with fewer bits leaves the rest equal
    last_bits = no_pattern_recognized()
    if row.state < 0:
        first_reading(sensor_model, index, pose, row, fan, sensor_buf, bits)
        e_first = learn_state(score_tag, train_tag, learners, row, bits, addr, scratch)[1]
        remember(bits, e_first, awmeta, row, last_bits)
    else:
        e_first = -1
    if record:
        out.states[0] = row.state
        out.events[0] = e_first
        out.n_classes[0] = awmeta[AW.META_CLASSES]
        out.poses[0, 0] = pose[0]
        out.poses[0, 1] = pose[1]
        out.poses[0, 2] = pose[2]
        out.scores[0] = awmeta[AW.META_LAST_SCORE] if e_first >= 0 else -1
    for i in range(cycles):
        s = row.state
        a, r, hit = act_and_sense(sensor_model, index, pose, row, table, learners.q_rng, learners.rewards, fan,
                                  sensor_buf, bits)  # fmt: skip
        if recognized_again(bits, last_bits):  # most cycles of a robot that has learned (docs/benchmarks.md)
            s1, e = s, AW.RECOGNIZED
        else:
            s1, e = learn_state(score_tag, train_tag, learners, row, bits, addr, scratch)
            remember(bits, e, awmeta, row, last_bits)
        r = reward_for(reward_mode, r, intrinsic, a, hit, hit, row, awmeta[AW.META_LAST_SCORE], n_rams)  # hit = blocked
        Q.update(table, s, a, r, s1, row.alpha, row.gamma)
        if record:
            out.actions[i] = a
            out.hits[i] = hit
            out.rewards[i] = r
            out.states[i + 1] = s1
            out.events[i + 1] = e
            out.n_classes[i + 1] = awmeta[AW.META_CLASSES]
            out.poses[i + 1, 0] = pose[0]
            out.poses[i + 1, 1] = pose[1]
            out.poses[i + 1, 2] = pose[2]
            out.scores[i + 1] = awmeta[AW.META_LAST_SCORE]


@njit(cache=True, parallel=True)
def batch_rollout_kernel(
    tags: RolloutTags,
    index: GridIndex,
    poses: np.ndarray,
    rows: np.ndarray,
    learners: LearnerArrays,
    intrinsic: IntrinsicArrays,
    cycles: int,
    out: BatchTrace,
    record: bool,
) -> None:
    """:func:`rollout_kernel` for B robots in parallel; row b of every array belongs to robot b."""
    lr, it = learners, intrinsic
    for b in prange(poses.shape[0]):
        robot_learners = LearnerArrays(lr.rams[b], lr.mirror[b], lr.counts[b], lr.awmeta[b], lr.mapping[b],
                                       lr.aw_rng[b], lr.table[b], lr.q_rng[b], lr.rewards[b])  # fmt: skip
        robot_intrinsic = IntrinsicArrays(it.odometry[b], it.keys[b], it.habit[b], it.last[b], it.meta[b],
                                          it.weights[b])  # fmt: skip
        robot_out = BatchTrace(out.states[b], out.events[b], out.n_classes[b], out.actions[b], out.hits[b],
                               out.rewards[b], out.poses[b], out.scores[b])  # fmt: skip
        rollout_kernel(tags, index, poses[b], rows[b], robot_learners, robot_intrinsic, cycles, robot_out, record)


@dataclass
class AgentArrays:
    """The learner and body state of B robots as stacked arrays (row b = robot b)."""

    poses: np.ndarray  # (B, 3)
    rows: np.ndarray  # (B,) ROBOT_ROW: body, learner settings and counters
    rams: np.ndarray  # (B, N, 2**n, K) uint32
    # AutoWiSARD's fired mirror (AW.new_mirror, (B, N, 2**n, ceil(K / 8)) uint64): derived from the RAMs
    # here, kept by the learn steps that write them (AW.SCORE_MIRRORED), never written back
    mirrors: np.ndarray
    counts: np.ndarray  # (B, K)
    awmeta: np.ndarray  # (B, 3)
    mappings: np.ndarray  # (B, N, n)
    aw_rng: np.ndarray  # (B, 1) uint64
    tables: np.ndarray  # (B, K, 3)
    q_rng: np.ndarray  # (B, 1) uint64
    rewards: np.ndarray  # (B, 4)
    # the intrinsic reward's state (wisardq.rl.intrinsic.IntrinsicState, stacked) and weights;
    # S = 1 for table-reward agents, which never touch them
    odometry: np.ndarray  # (B, 3)
    cell_keys: np.ndarray  # (B, S) uint64
    cell_habit: np.ndarray  # (B, S)
    cell_last: np.ndarray  # (B, S) int64
    cell_meta: np.ndarray  # (B, 4) int64
    intrinsic_weights: np.ndarray  # (B, 5)

    @property
    def size(self) -> int:
        return int(self.poses.shape[0])

    @classmethod
    def stack(cls, agents: list[SelfLearningAgent], robots: Sequence[SimRobot | FileRobot]) -> AgentArrays:
        """Copy the state of agents and their robots into one batch (shapes must agree)."""
        if len(agents) != len(robots) or not agents:
            raise ValueError("need one robot per agent, at least one")
        slow = sorted({a.config.pairing for a in agents if not a.fused})
        if slow:
            raise ValueError(f"the fused rollout runs AutoWiSARD or ClusWiSARD with Q-learning, not {', '.join(slow)} "
                             "(wisardq.stepwise runs every pairing)")
        shapes = {(a.autowisard.rams.shape, a.q.table.shape, a.config.reward, a.config.intrinsic.slots) for a in agents}
        if len(shapes) != 1:
            raise ValueError("agents in one batch must share tuple size, class cap, input length and reward mode")
        places = [a.intrinsic or IntrinsicState.fresh(1) for a in agents]
        rows = robot_rows(len(agents))
        for row, ag, rb in zip(rows, agents, robots, strict=True):
            body_row(row, rb, ag.config.encoder.threshold)
            awc, q = ag.autowisard.config, ag.config.qlearning  # awc: what the AutoWiSARD runs (cluswisard's own)
            row["theta"], row["w_min"], row["w_max"] = awc.theta_value, awc.w_min_count, awc.w_max_count
            row["partial"], row["relative"] = awc.partial, awc.score == "relative"
            row["cap_recognize"], row["bleach"] = awc.at_cap == "recognize", awc.bleaching
            row["alpha"], row["gamma"], row["epsilon"] = q.alpha, q.gamma, q.epsilon
            row["epsilon_end"], row["epsilon_cycles"] = q.epsilon_end_value, q.epsilon_cycles
            row["n_states"], row["steps"] = ag.q.n_states, ag.q.steps
            row["last_spin"], row["state"] = ag.last_spin, ag.state
        return cls(
            poses=np.stack([rb.pose_array for rb in robots]).copy(),
            rows=rows,
            rams=(rams := np.stack([a.autowisard.rams for a in agents])),
            mirrors=AW.new_mirror(rams),
            counts=np.stack([a.autowisard.counts for a in agents]),
            awmeta=np.stack([a.autowisard.meta for a in agents]),
            mappings=np.stack([a.autowisard.mapping for a in agents]),
            aw_rng=np.stack([a.autowisard.rng.state for a in agents]),
            tables=np.stack([a.q.table for a in agents]),
            q_rng=np.stack([a.q.rng.state for a in agents]),
            rewards=np.stack([a.reward_table for a in agents]),
            odometry=np.stack([p.odometry for p in places]),
            cell_keys=np.stack([p.keys for p in places]),
            cell_habit=np.stack([p.habit for p in places]),
            cell_last=np.stack([p.last for p in places]),
            cell_meta=np.stack([p.meta for p in places]),
            intrinsic_weights=np.stack([a.intrinsic_weights for a in agents]),
        )

    @property
    def intrinsic_mode(self) -> bool:
        """True when the batch's agents learn from the intrinsic reward (table agents hold one dummy cell)."""
        return bool(self.cell_keys.shape[1] > 1)

    @property
    def intrinsic(self) -> IntrinsicArrays:
        return IntrinsicArrays(self.odometry, self.cell_keys, self.cell_habit, self.cell_last, self.cell_meta,
                               self.intrinsic_weights)  # fmt: skip

    @property
    def learners(self) -> LearnerArrays:
        return LearnerArrays(self.rams, self.mirrors, self.counts, self.awmeta, self.mappings, self.aw_rng,
                             self.tables, self.q_rng, self.rewards)  # fmt: skip

    def unstack(self, agents: list[SelfLearningAgent], robots: Sequence[SimRobot | FileRobot]) -> None:
        """Write the batch state back into the agents and robots it came from."""
        for b, (ag, rb) in enumerate(zip(agents, robots, strict=True)):
            rb.pose_array[:] = self.poses[b]
            ag.autowisard.rams[:] = self.rams[b]
            ag.autowisard.counts[:] = self.counts[b]
            ag.autowisard.meta[:] = self.awmeta[b]
            ag.autowisard.rng.state[:] = self.aw_rng[b]
            ag.q.table[:] = self.tables[b]
            ag.q.rng.state[:] = self.q_rng[b]
            row = self.rows[b]
            ag.q.n_states, ag.q.steps = int(row["n_states"]), int(row["steps"])
            ag.last_spin, ag.state = int(row["last_spin"]), int(row["state"])
            if ag.intrinsic is not None:
                for mine, stacked in zip(ag.intrinsic.arrays(), self.intrinsic, strict=False):  # not the weights
                    mine[:] = stacked[b]


@dataclass(frozen=True)
class RecordField:
    """One record a run keeps: its type, its value before it is written, and whether it has one entry
    per reading (index 0 is the reading before the first cycle) or one per cycle."""

    dtype: type
    fill: int
    per_reading: bool
    width: int = 0  # a vector per entry (poses: x, y, heading), else a scalar


# The records of :class:`BatchTrace` and of the session's single-robot Trace, in their order.
RECORDS = {
    "states": RecordField(np.int64, 0, True),
    "events": RecordField(np.int64, 0, True),
    "n_classes": RecordField(np.int64, 0, True),
    "actions": RecordField(np.int64, 0, False),
    "hits": RecordField(np.bool_, 0, False),
    "rewards": RecordField(np.float64, 0, False),
    "poses": RecordField(np.float64, 0, True, 3),
    "scores": RecordField(np.int64, -1, True),
}
CYCLE_FIELDS = tuple(k for k, f in RECORDS.items() if not f.per_reading)  # ("actions", "hits", "rewards")
ROW_FIELDS = tuple(k for k, f in RECORDS.items() if f.per_reading)  # states, events, n_classes, poses, scores


def record_arrays(lead: tuple[int, ...], cycles: int, min_cycles: int = 0) -> dict[str, np.ndarray]:
    """Every record for ``cycles`` cycles, each shaped ``lead + (entries,) [+ (width,)]``, at its fill value;
    the per-cycle ones get at least ``min_cycles`` entries."""
    out = {}
    for name, f in RECORDS.items():
        n = cycles + 1 if f.per_reading else max(cycles, min_cycles)
        shape = (*lead, n, *((f.width,) if f.width else ()))
        # zeros come from calloc's untouched pages: a large batch does not pay to write them
        out[name] = np.zeros(shape, dtype=f.dtype) if f.fill == 0 else np.full(shape, f.fill, dtype=f.dtype)
    return out


class BatchTrace(NamedTuple):
    """Per-robot records of one batched call (:data:`RECORDS`): rows b, columns cycles. The kernels take
    it as it is, and one robot's views of it (row b of each) for that robot's records."""

    states: np.ndarray  # (B, C + 1)
    events: np.ndarray  # (B, C + 1), -1 where no reading was learned at row 0
    n_classes: np.ndarray  # (B, C + 1)
    actions: np.ndarray  # (B, C)
    hits: np.ndarray  # (B, C)
    rewards: np.ndarray  # (B, C)
    poses: np.ndarray  # (B, C + 1, 3)
    scores: np.ndarray  # (B, C + 1) winning score of each learn step, whole RAMs (-1: no class yet)

    @classmethod
    def empty(cls, b: int, cycles: int, record: bool = True) -> BatchTrace:
        return cls(**record_arrays((b,), cycles if record else 0, min_cycles=1))


def run_batch(world_index: GridIndex, arrays: AgentArrays, cycles: int, record: bool = True) -> BatchTrace:
    """Advance every robot of the batch by ``cycles`` cycles in one compiled call.

    A batch of one runs :func:`rollout_kernel` directly (no thread start-up); larger batches run
    robots in parallel threads. Without ``record`` only the final state is kept (for speed).
    """
    out = BatchTrace.empty(arrays.size, cycles, record)
    a = arrays
    score, train = learn_tags(a.rows, a.rams.shape[1])
    tags = RolloutTags(sense_tag(world_index, a.rows), score, train, reward_tag(a.intrinsic_mode))
    serial: Any = rollout_kernel  # numba's Dispatcher stubs cannot type the world_index call
    parallel: Any = batch_rollout_kernel
    if a.size == 1:  # one robot: the serial kernel on row 0's views
        serial(tags, world_index, a.poses[0], a.rows[0], first_of(a.learners), first_of(a.intrinsic), cycles,
               first_of(out), record)  # fmt: skip
    else:
        parallel(tags, world_index, a.poses, a.rows, a.learners, a.intrinsic, cycles, out, record)
    return out


def first_of(stacked: Any) -> Any:
    """Robot 0's views of a named tuple of stacked arrays."""
    return type(stacked)(*(x[0] for x in stacked))


def body_row(row: Any, robot: SimRobot | FileRobot, threshold: float) -> None:
    """Fill the body and encoder fields of a :data:`ROBOT_ROW` (the ones :func:`body_cycle` reads)."""
    row["kind"], row["step_m"], row["spin_deg"] = KIND_CODES[robot.kind], robot.step_m, robot.spin_deg
    row["radius_m"], row["range_m"], row["reach_m"] = robot.radius_m, robot.max_range_m, robot.touch_reach_m
    row["beam_deg"], row["threshold"] = robot.beam_deg, threshold
