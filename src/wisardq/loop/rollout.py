"""The fused rollout: many cycles of the whole self-learning loop in one compiled call (DESIGN §3, §9).

:func:`rollout_kernel` composes the very kernels the step-by-step path uses - the sensor kernels
of :mod:`wisardq.sim.robot`, the encoders of :mod:`wisardq.encoding`, AutoWiSARD's ``learn``, the
Q-learner's ``act``/``update``, the reward table and ``move_kernel`` - in the order of
:class:`wisardq.agent.SelfLearningAgent`, so both paths give identical states, actions, Q-values
and poses for a seed (tested). :func:`batch_rollout_kernel` runs B independent robots, each with
its own learners and generators, in parallel threads over the same world.

The learner state lives in an :class:`AgentArrays` (a batch of one for a single robot), which can
be built from and written back to :class:`SelfLearningAgent` objects.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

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
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT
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


KIND_CODES = {"sonar13": 0, "ev3": 1}

# Columns of the per-robot float parameter row (body, sensors, learners).
(P_STEP, P_SPIN, P_RADIUS, P_RANGE, P_REACH, P_THRESHOLD, P_THETA, P_ALPHA, P_GAMMA, P_EPS, P_BEAM,
 P_EPS_END) = range(12)  # fmt: skip
N_PAR = 12
# Columns of the per-robot integer state row.
I_KIND, I_WMIN, I_WMAX, I_PARTIAL, I_QSTATES, I_LAST_SPIN, I_STATE, I_RELATIVE, I_EPS_CYCLES, I_STEPS = range(10)
N_IPAR = 10

# Which sensor model a compiled rollout runs, told to numba by the dtype of an empty "tag" array
# (one compiled rollout per tag): a cold run compiles only the model its robots use instead of all
# of them (issue 17: the cones alone were a quarter of a cold `wisardq run`). SENSE_ANY chooses at
# run time from kind, beam and world size, as sense_encode does; every tag runs the same kernels.
SENSE_ANY = np.empty(0, dtype=np.int64)
SENSE_RAYS_FAN = np.empty(0, dtype=np.uint8)  # sonar13, exact rays, small world (cast_fan_brute)
SENSE_RAYS_GRID = np.empty(0, dtype=np.uint16)  # sonar13, exact rays, large world (grid walk)
SENSE_CONES = np.empty(0, dtype=np.uint32)  # sonar13, beam cones
SENSE_EV3 = np.empty(0, dtype=np.int8)  # ev3: ultrasonic and two bumpers


def sense_tag(world_index: GridIndex, par: np.ndarray, ipar: np.ndarray) -> np.ndarray:
    """The tag of the one sensor model all robots of a batch use in this world, else SENSE_ANY."""
    kinds = set(ipar[:, I_KIND].tolist())
    if kinds == {1}:
        return SENSE_EV3
    if kinds != {0}:
        return SENSE_ANY
    cones = par[:, P_BEAM] > 0.0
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


def learn_tags(ipar: np.ndarray, n_rams: int) -> tuple[np.ndarray, np.ndarray]:
    """AutoWiSARD's score and training tags (AW.SCORE_*, AW.TRAIN_*) if all robots share them, else *_ANY.

    The paper's score reads the fired mirror (AW.SCORE_MIRRORED) when its ``n_rams`` fit a byte.
    """
    relative = set(ipar[:, I_RELATIVE].tolist())
    partial = set(ipar[:, I_PARTIAL].tolist())
    score = AW.score_tag(bool(relative.pop()), n_rams) if len(relative) == 1 else AW.SCORE_ANY
    train = AW.train_tag(bool(partial.pop())) if len(partial) == 1 else AW.TRAIN_ANY
    return score, train


@njit(cache=True)
def sense_encode(
    index: GridIndex,
    kind: int,
    pose: np.ndarray,
    par: np.ndarray,
    fan: np.ndarray,
    sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> None:
    """robot.sense() then the Table 1 / Table 4 encoder, into ``bits``; ``fan`` is a direction cache
    and scratch (:func:`~wisardq.sim.robot.new_fan`), so that it allocates nothing."""
    if kind == 0:
        sonar13_sense(index, pose, par[P_RADIUS], par[P_RANGE], par[P_BEAM], fan, sensor_buf)
        encode_sonar13_kernel(sensor_buf, par[P_THRESHOLD], TABLE1_SENSOR, TABLE1_IS_LE, bits)
    else:
        ev3_sense_kernel(index, pose, par[P_RADIUS], par[P_RANGE], par[P_REACH], sensor_buf)
        encode_ev3_kernel(sensor_buf[0], sensor_buf[1] > 0.5, sensor_buf[2] > 0.5, par[P_THRESHOLD], TABLE4_CODES, bits)


def sense_for(
    tag: np.ndarray,
    index: GridIndex,
    kind: int,
    pose: np.ndarray,
    par: np.ndarray,
    fan: np.ndarray,
    sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> None:
    """:func:`sense_encode` with the sensor model fixed by ``tag`` when the kernel is compiled.

    ``fan`` is the sonar direction cache (:func:`~wisardq.sim.robot.new_fan`) that SENSE_RAYS_FAN keeps.
    """
    sense_encode(index, kind, pose, par, fan, sensor_buf, bits)


@overload(sense_for)  # compiled once per tag, shared by the first reading and body_cycle
def _sense_for(tag, index, kind, pose, par, fan, sensor_buf, bits):
    dtype = tag.dtype
    if dtype == types.uint8:

        def rays_fan(tag, index, kind, pose, par, fan, sensor_buf, bits):
            sonar13_rays_fan(index.segments, index.circles, pose, par[P_RADIUS], par[P_RANGE], fan, sensor_buf)
            encode_sonar13_kernel(sensor_buf, par[P_THRESHOLD], TABLE1_SENSOR, TABLE1_IS_LE, bits)

        return rays_fan
    if dtype == types.uint16:

        def rays_grid(tag, index, kind, pose, par, fan, sensor_buf, bits):
            sonar13_rays_grid(index, pose, par[P_RADIUS], par[P_RANGE], sensor_buf)
            encode_sonar13_kernel(sensor_buf, par[P_THRESHOLD], TABLE1_SENSOR, TABLE1_IS_LE, bits)

        return rays_grid
    if dtype == types.uint32:

        def cones(tag, index, kind, pose, par, fan, sensor_buf, bits):
            sonar13_cones(index, pose, par[P_RADIUS], par[P_RANGE], par[P_BEAM], cone_edges(fan), sensor_buf)
            encode_sonar13_kernel(sensor_buf, par[P_THRESHOLD], TABLE1_SENSOR, TABLE1_IS_LE, bits)

        return cones
    if dtype == types.int8:

        def ev3(tag, index, kind, pose, par, fan, sensor_buf, bits):
            ev3_sense_kernel(index, pose, par[P_RADIUS], par[P_RANGE], par[P_REACH], sensor_buf)
            encode_ev3_kernel(sensor_buf[0], sensor_buf[1] > 0.5, sensor_buf[2] > 0.5, par[P_THRESHOLD], TABLE4_CODES,
                              bits)  # fmt: skip

        return ev3

    def any_model(tag, index, kind, pose, par, fan, sensor_buf, bits):
        sense_encode(index, kind, pose, par, fan, sensor_buf, bits)

    return any_model


@borrowing_kernel
def first_reading(
    tag: np.ndarray, index: GridIndex, kind: int, pose: np.ndarray, par: np.ndarray, fan: np.ndarray,
    sensor_buf: np.ndarray, bits: np.ndarray,
) -> None:  # fmt: skip
    """:func:`sense_for` for the rollout's first reading, compiled as :func:`body_cycle` is (without
    reference counting), so that both share one compile of the sensor model."""
    sense_for(tag, index, kind, pose, par, fan, sensor_buf, bits)


@borrowing_kernel
def body_cycle(
    tag: np.ndarray,
    index: GridIndex,
    kind: int,
    pose: np.ndarray,
    action: int,
    last_spin: int,
    par: np.ndarray,
    rewards: np.ndarray,
    fan: np.ndarray,
    sensor_buf: np.ndarray,
    bits: np.ndarray,
) -> tuple[float, bool, int]:
    """What the body does in a cycle: act, reward (Tables 2/5), sense and encode the new reading.

    Returns (reward, hit, the remembered spin direction). Shared by the fused rollout and the
    Gymnasium environments (wisardq.envs.kernels); ``tag`` is a SENSE_* array (:func:`sense_for`).
    ``fan`` is the sonar direction cache (:func:`~wisardq.sim.robot.new_fan`): the fused rollout
    keeps one from cycle to cycle; a caller without one passes a fresh one.
    """
    hit = move_kernel(index, pose, action, par[P_STEP], par[P_SPIN], par[P_RADIUS], fan)
    r = reward(rewards, action, last_spin, hit and action == FORWARD)
    sense_for(tag, index, kind, pose, par, fan, sensor_buf, bits)
    return r, hit, next_last_spin(action, last_spin)


def reward_for(
    tag: np.ndarray, r: float, intrinsic: tuple[np.ndarray, ...], action: int, hit: bool, par: np.ndarray,
    score: int, max_score: int,
) -> float:
    """The cycle's reward: ``r`` (the table's) for REWARD_TABLE, the intrinsic reward for REWARD_INTRINSIC."""
    return r


@overload(reward_for)
def _reward_for(tag, r, intrinsic, action, hit, par, score, max_score):
    if tag.dtype == types.float64:

        def intrinsic_mode(tag, r, intrinsic, action, hit, par, score, max_score):
            odo, keys, habit, last, imeta, weights = intrinsic
            moved = par[P_STEP] if action == FORWARD and not hit else 0.0
            turned = par[P_SPIN] if action == SPIN_LEFT else -par[P_SPIN] if action == SPIN_RIGHT else 0.0
            odometry_step(odo, action, moved, turned)
            return intrinsic_reward(weights, hit and action == FORWARD, odo, keys, habit, last, imeta, score,
                                    max_score)  # fmt: skip

        return intrinsic_mode

    def table_mode(tag, r, intrinsic, action, hit, par, score, max_score):
        return r

    return table_mode


@njit(cache=True, inline="always")
def choose_action(table: np.ndarray, s: int, par: np.ndarray, ipar: np.ndarray, q_rng: np.ndarray) -> int:
    """QLearner.act: epsilon-greedy at the schedule's epsilon for this action, then the clock ticks."""
    eps = Q.epsilon_at(par[P_EPS], par[P_EPS_END], ipar[I_EPS_CYCLES], ipar[I_STEPS])
    a = Q.act(table, s, eps, q_rng)
    ipar[I_STEPS] += 1
    return a


@borrowing_kernel
def learn_state(
    score_tag: np.ndarray,
    train_tag: np.ndarray,
    rams: np.ndarray,
    mirror: np.ndarray,
    counts: np.ndarray,
    awmeta: np.ndarray,
    mapping: np.ndarray,
    par: np.ndarray,
    ipar: np.ndarray,
    bits: np.ndarray,
    aw_rng: np.ndarray,
    addr: np.ndarray,
    scratch: np.ndarray,
) -> tuple[int, int]:
    """AutoWiSARD.learn, then grow the Q-table to the state (SelfLearningAgent._learn)."""
    s, e = AW.learn_tagged(
        score_tag, train_tag, rams, mirror, counts, awmeta, mapping, ipar[I_WMIN], ipar[I_WMAX], par[P_THETA],
        ipar[I_PARTIAL] != 0, ipar[I_RELATIVE] != 0, bits, aw_rng, addr, scratch,
    )  # fmt: skip
    if s + 1 > ipar[I_QSTATES]:
        ipar[I_QSTATES] = s + 1
    ipar[I_STATE] = s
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
def remember(bits: np.ndarray, e: int, last_bits: np.ndarray) -> None:
    """Keep the pattern of a learn step that recognized it; forget the last one after any other step."""
    if e == AW.RECOGNIZED:
        for j in range(bits.shape[0]):  # a loop: a slice assignment made a cold start compile far more
            last_bits[j] = bits[j]
    else:
        last_bits[0] = NOT_RECOGNIZED


@njit(cache=True)
def rollout_kernel(
    tags: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    index: GridIndex,
    pose: np.ndarray,
    par: np.ndarray,
    ipar: np.ndarray,
    rams: np.ndarray,
    mirror: np.ndarray,
    counts: np.ndarray,
    awmeta: np.ndarray,
    mapping: np.ndarray,
    aw_rng: np.ndarray,
    table: np.ndarray,
    q_rng: np.ndarray,
    rewards: np.ndarray,
    intrinsic: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    cycles: int,
    out_states: np.ndarray,
    out_events: np.ndarray,
    out_classes: np.ndarray,
    out_actions: np.ndarray,
    out_hits: np.ndarray,
    out_rewards: np.ndarray,
    out_poses: np.ndarray,
    out_scores: np.ndarray,
    record: bool,
) -> None:
    """Run ``cycles`` Figure 7 cycles; if the robot has no state yet, learn its first reading first.

    Outputs (when ``record``) have C + 1 rows for states/events/classes/poses/scores (row 0 = before
    the first cycle of this call) and C rows for actions/hits/rewards. ``out_scores`` is the winning
    score of each learn step in whole RAMs (-1 when there was no class yet). ``tags`` are the
    sensor model's, the score's, the training's and the reward's (:func:`run_batch` picks them);
    ``mirror`` is AutoWiSARD's fired mirror (:attr:`AgentArrays.mirrors`, kept up to date here);
    ``intrinsic`` is the intrinsic reward's (odometry, cell keys, habituation, last visit, table meta,
    weights: :class:`~wisardq.rl.intrinsic.IntrinsicState` and ``IntrinsicConfig.as_array``).
    """
    sensor_model, score_tag, train_tag, reward_mode = tags  # taken once: a tuple item per cycle is a counted reference
    kind = ipar[I_KIND]
    n = mapping.shape[0]
    addr = np.empty(n, dtype=np.int64)
    scratch = AW.new_scratch(rams)
    sensor_buf = np.empty(13 if kind == 0 else 3, dtype=np.float64)
    fan = new_fan()
    bits = filled_bits(0)  # zeros: a sensor model with fewer bits leaves the rest equal
    last_bits = no_pattern_recognized()
    if ipar[I_STATE] < 0:
        first_reading(sensor_model, index, kind, pose, par, fan, sensor_buf, bits)
        e_first = learn_state(score_tag, train_tag, rams, mirror, counts, awmeta, mapping, par, ipar, bits, aw_rng,
                              addr, scratch)[1]  # fmt: skip
        remember(bits, e_first, last_bits)
    else:
        e_first = -1
    if record:
        out_states[0] = ipar[I_STATE]
        out_events[0] = e_first
        out_classes[0] = awmeta[AW.META_CLASSES]
        out_poses[0, 0] = pose[0]
        out_poses[0, 1] = pose[1]
        out_poses[0, 2] = pose[2]
        out_scores[0] = awmeta[AW.META_LAST_SCORE] if e_first >= 0 else -1
    for i in range(cycles):
        s = ipar[I_STATE]
        a = choose_action(table, s, par, ipar, q_rng)
        r, hit, last_spin = body_cycle(sensor_model, index, kind, pose, a, ipar[I_LAST_SPIN], par, rewards, fan,
                                        sensor_buf, bits)  # fmt: skip
        ipar[I_LAST_SPIN] = last_spin
        if recognized_again(bits, last_bits):  # most cycles of a robot that has learned (docs/benchmarks.md)
            s1, e = s, AW.RECOGNIZED
        else:
            s1, e = learn_state(score_tag, train_tag, rams, mirror, counts, awmeta, mapping, par, ipar, bits, aw_rng,
                                addr, scratch)  # fmt: skip
            remember(bits, e, last_bits)
        r = reward_for(reward_mode, r, intrinsic, a, hit, par, awmeta[AW.META_LAST_SCORE], mapping.shape[0])
        Q.update(table, s, a, r, s1, par[P_ALPHA], par[P_GAMMA])
        if record:
            out_actions[i] = a
            out_hits[i] = hit
            out_rewards[i] = r
            out_states[i + 1] = s1
            out_events[i + 1] = e
            out_classes[i + 1] = awmeta[AW.META_CLASSES]
            out_poses[i + 1, 0] = pose[0]
            out_poses[i + 1, 1] = pose[1]
            out_poses[i + 1, 2] = pose[2]
            out_scores[i + 1] = awmeta[AW.META_LAST_SCORE]


@njit(cache=True, parallel=True)
def batch_rollout_kernel(
    tags: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    index: GridIndex,
    poses: np.ndarray,
    par: np.ndarray,
    ipar: np.ndarray,
    rams: np.ndarray,
    mirrors: np.ndarray,
    counts: np.ndarray,
    awmeta: np.ndarray,
    mappings: np.ndarray,
    aw_rng: np.ndarray,
    tables: np.ndarray,
    q_rng: np.ndarray,
    rewards: np.ndarray,
    intrinsic: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    cycles: int,
    out_states: np.ndarray,
    out_events: np.ndarray,
    out_classes: np.ndarray,
    out_actions: np.ndarray,
    out_hits: np.ndarray,
    out_rewards: np.ndarray,
    out_poses: np.ndarray,
    out_scores: np.ndarray,
    record: bool,
) -> None:
    """:func:`rollout_kernel` for B robots in parallel; row b of every array belongs to robot b."""
    odo, keys, habit, last, imeta, weights = intrinsic
    for b in prange(poses.shape[0]):
        rollout_kernel(
            tags, index, poses[b], par[b], ipar[b], rams[b], mirrors[b], counts[b], awmeta[b], mappings[b], aw_rng[b],
            tables[b],
            q_rng[b], rewards[b],
            (odo[b], keys[b], habit[b], last[b], imeta[b], weights[b]), cycles,
            out_states[b], out_events[b], out_classes[b], out_actions[b], out_hits[b], out_rewards[b],
            out_poses[b], out_scores[b], record,
        )  # fmt: skip


@dataclass
class AgentArrays:
    """The learner and body state of B robots as stacked arrays (row b = robot b)."""

    poses: np.ndarray  # (B, 3)
    par: np.ndarray  # (B, N_PAR) float64, columns P_*
    ipar: np.ndarray  # (B, N_IPAR) int64, columns I_*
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
    def stack(cls, agents: list[SelfLearningAgent], robots: list[SimRobot]) -> AgentArrays:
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
        par = np.zeros((len(agents), N_PAR))
        ipar = np.zeros((len(agents), N_IPAR), dtype=np.int64)
        for b, (ag, rb) in enumerate(zip(agents, robots, strict=True)):
            cfg, awc = ag.config, ag.autowisard.config  # awc: what the AutoWiSARD runs (cluswisard's own)
            par[b] = [rb.step_m, rb.spin_deg, rb.radius_m, rb.max_range_m, rb.touch_reach_m,
                      cfg.encoder.threshold, awc.theta_value, cfg.qlearning.alpha,
                      cfg.qlearning.gamma, cfg.qlearning.epsilon, rb.beam_deg,
                      cfg.qlearning.epsilon_end_value]  # fmt: skip
            ipar[b] = [KIND_CODES[rb.kind], awc.w_min_count, awc.w_max_count,
                       int(awc.partial), ag.q.n_states, ag.last_spin, ag.state,
                       int(awc.score == "relative"), cfg.qlearning.epsilon_cycles,
                       ag.q.steps]  # fmt: skip
        return cls(
            poses=np.stack([rb.pose_array for rb in robots]).copy(),
            par=par,
            ipar=ipar,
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
    def intrinsic(self) -> tuple[np.ndarray, ...]:
        return (self.odometry, self.cell_keys, self.cell_habit, self.cell_last, self.cell_meta, self.intrinsic_weights)

    def unstack(self, agents: list[SelfLearningAgent], robots: list[SimRobot]) -> None:
        """Write the batch state back into the agents and robots it came from."""
        for b, (ag, rb) in enumerate(zip(agents, robots, strict=True)):
            rb.pose_array[:] = self.poses[b]
            ag.autowisard.rams[:] = self.rams[b]
            ag.autowisard.counts[:] = self.counts[b]
            ag.autowisard.meta[:] = self.awmeta[b]
            ag.autowisard.rng.state[:] = self.aw_rng[b]
            ag.q.table[:] = self.tables[b]
            ag.q.rng.state[:] = self.q_rng[b]
            ag.q.n_states = int(self.ipar[b, I_QSTATES])
            ag.q.steps = int(self.ipar[b, I_STEPS])
            ag.last_spin = int(self.ipar[b, I_LAST_SPIN])
            ag.state = int(self.ipar[b, I_STATE])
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


@dataclass
class BatchTrace:
    """Per-robot records of one batched call (:data:`RECORDS`): rows b, columns cycles."""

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
    score, train = learn_tags(a.ipar, a.rams.shape[1])
    tags = (sense_tag(world_index, a.par, a.ipar), score, train, reward_tag(a.intrinsic_mode))
    serial: Any = rollout_kernel  # numba's Dispatcher stubs cannot type the world_index call
    parallel: Any = batch_rollout_kernel
    if a.size == 1:  # one robot: the serial kernel on row 0's views
        serial(
            tags, world_index, a.poses[0], a.par[0], a.ipar[0], a.rams[0], a.mirrors[0], a.counts[0], a.awmeta[0],
            a.mappings[0],
            a.aw_rng[0], a.tables[0], a.q_rng[0], a.rewards[0], tuple(x[0] for x in a.intrinsic), cycles,
            out.states[0], out.events[0],
            out.n_classes[0], out.actions[0], out.hits[0], out.rewards[0], out.poses[0], out.scores[0], record,
        )  # fmt: skip
    else:
        parallel(
            tags, world_index, a.poses, a.par, a.ipar, a.rams, a.mirrors, a.counts, a.awmeta, a.mappings, a.aw_rng,
            a.tables,
            a.q_rng, a.rewards, a.intrinsic, cycles, out.states, out.events, out.n_classes, out.actions, out.hits,
            out.rewards,
            out.poses, out.scores, record,
        )  # fmt: skip
    return out
