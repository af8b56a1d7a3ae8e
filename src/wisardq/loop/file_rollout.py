"""The fused rollout of robot files on the general sensor model (issue 27): many cycles in one compiled call.

:func:`file_rollout_kernel` is :func:`wisardq.loop.rollout.rollout_kernel` with the body of a robot file
(:mod:`wisardq.sim.file_robot`): it composes the same kernels in the same order - ``choose_action``
(epsilon-greedy on the schedule), ``move_kernel``, the reward table, AutoWiSARD's ``learn_state`` with the
recognized-again skip, ``reward_for`` and ``Q.update`` - and senses with
:func:`~wisardq.sim.file_robot.sense_encode_kernel`, whose arrays come from the file. No per-robot Python
runs per cycle, and a run gives what the cycle-by-cycle path (loop/stepwise.py) gives, bit for bit
(tests/sim/test_file_rollout.py). The paper's own bodies keep their rollout untouched.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numba import njit, prange

from wisardq.loop.rollout import (
    AgentArrays,
    BatchTrace,
    IntrinsicArrays,
    LearnerArrays,
    RolloutTags,
    choose_action,
    first_of,
    learn_state,
    learn_tags,
    recognized_again,
    remember,
    reward_for,
    reward_tag,
)
from wisardq.rl import qlearning as Q
from wisardq.rl.rewards import next_last_spin, reward
from wisardq.robot import FORWARD
from wisardq.sim.file_robot import FileRobot, bumper_pressed, sense_encode_kernel
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import NO_FAN, move_kernel
from wisardq.wnn import autowisard_kernels as AW

NOT_RECOGNIZED = 2  # as rollout.NOT_RECOGNIZED: no pattern bit is 2


class FileSensors(NamedTuple):
    """A robot file's sensors as the kernel takes them (a batch's: stacked, row b = robot b)."""

    kinds: np.ndarray  # (S,) int64
    angles_deg: np.ndarray  # (S,)
    ranges_m: np.ndarray  # (S,)
    beams_deg: np.ndarray  # (S,)
    bit_sensor: np.ndarray  # (B,) int64
    bit_cut: np.ndarray  # (B,)
    noise: np.ndarray  # (4,) sigma_m, sigma_rel, dropout, stale
    flags: np.ndarray  # (2,) int64: the threshold encoding (a bit is 1 at or under its cut), the bumper hit rule
    noise_rng: np.ndarray  # (1,) uint64, the noise generator (its state changes)
    last: np.ndarray  # (S,) the last reading (NaN before the first), which a stale sensor repeats
    values: np.ndarray  # (S,) scratch for the reading


@dataclass
class FileSensorArrays:
    """The sensors of B robots built from one robot file, stacked (row b = robot b)."""

    sensors: FileSensors

    @classmethod
    def stack(cls, robots: list[FileRobot]) -> FileSensorArrays:
        if len({r.definition.digest for r in robots}) != 1:
            raise ValueError("robots in one fused batch must be built from one robot file")
        a = [r.arrays for r in robots]
        flags = [[int(x.at_most), int(r.definition.hit == "bumper")] for x, r in zip(a, robots, strict=True)]
        return cls(FileSensors(
            np.stack([x.kinds for x in a]), np.stack([x.angles_deg for x in a]), np.stack([x.ranges_m for x in a]),
            np.stack([x.beams_deg for x in a]), np.stack([x.bit_sensor for x in a]), np.stack([x.bit_cut for x in a]),
            np.stack([x.noise for x in a]), np.array(flags, dtype=np.int64),
            np.stack([r.noise_rng.state for r in robots]), np.stack([r.last_reading for r in robots]),
            np.zeros((len(robots), a[0].kinds.size)),
        ))  # fmt: skip

    def unstack(self, robots: list[FileRobot]) -> None:
        """Write the noise generators and last readings back into the robots they came from."""
        for b, r in enumerate(robots):
            r.noise_rng.state[:] = self.sensors.noise_rng[b]
            r.last_reading[:] = self.sensors.last[b]


@njit(cache=True, inline="always")
def sense(index: GridIndex, pose: np.ndarray, row: Any, sensors: FileSensors, bits: np.ndarray) -> None:
    f = sensors
    sense_encode_kernel(index, pose, row.radius_m, f.kinds, f.angles_deg, f.ranges_m, f.beams_deg, f.bit_sensor,
                        f.bit_cut, f.noise, f.flags[0] != 0, f.noise_rng, f.last, f.values, bits)  # fmt: skip


@njit(cache=True, inline="always")
def body_cycle(index: GridIndex, pose: np.ndarray, action: int, row: Any, rewards: np.ndarray, sensors: FileSensors,
               bits: np.ndarray) -> tuple[float, bool, bool]:  # fmt: skip
    """FileRobot.act, the reward (Tables 2/5 or a preset's) and FileRobot.sense, as SelfLearningAgent.cycle:
    (reward, hit, blocked); under the bumper rule a forward move can hit and still be made."""
    blocked = move_kernel(index, pose, action, row.step_m, row.spin_deg, row.radius_m, NO_FAN)
    hit = blocked
    if action == FORWARD and not blocked and sensors.flags[1] != 0:  # hit: bumper
        f = sensors
        hit = bumper_pressed(index, pose, row.radius_m, f.kinds, f.angles_deg, f.ranges_m, f.beams_deg)
    r = reward(rewards, action, row.last_spin, hit and action == FORWARD)
    row.last_spin = next_last_spin(action, row.last_spin)
    sense(index, pose, row, sensors, bits)
    return r, hit, blocked


@njit(cache=True)
def file_rollout_kernel(
    tags: RolloutTags,
    index: GridIndex,
    pose: np.ndarray,
    row: Any,
    learners: LearnerArrays,
    intrinsic: IntrinsicArrays,
    sensors: FileSensors,
    cycles: int,
    out: BatchTrace,
    record: bool,
) -> None:
    """:func:`wisardq.loop.rollout.rollout_kernel` for a robot file's body (the same records in ``out``)."""
    _, score_tag, train_tag, reward_mode = tags
    table, awmeta = learners.table, learners.awmeta
    n_rams = learners.mapping.shape[0]
    addr = np.empty(n_rams, dtype=np.int64)
    scratch = AW.new_scratch(learners.rams)
    n_bits = sensors.bit_sensor.shape[0]
    bits = np.zeros(n_bits, dtype=np.uint8)
    last_bits = np.full(n_bits, NOT_RECOGNIZED, dtype=np.uint8)
    if row.state < 0:
        sense(index, pose, row, sensors, bits)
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
        a = choose_action(table, s, row, learners.q_rng)
        r, hit, blocked = body_cycle(index, pose, a, row, learners.rewards, sensors, bits)
        if recognized_again(bits, last_bits):
            s1, e = s, AW.RECOGNIZED
        else:
            s1, e = learn_state(score_tag, train_tag, learners, row, bits, addr, scratch)
            remember(bits, e, awmeta, row, last_bits)
        r = reward_for(reward_mode, r, intrinsic, a, hit, blocked, row, awmeta[AW.META_LAST_SCORE], n_rams)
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
def batch_file_rollout_kernel(tags: RolloutTags, index: GridIndex, poses: np.ndarray, rows: np.ndarray,
                              learners: LearnerArrays, intrinsic: IntrinsicArrays, sensors: FileSensors, cycles: int,
                              out: BatchTrace, record: bool) -> None:  # fmt: skip
    """:func:`file_rollout_kernel` for B robots in parallel; row b of every array belongs to robot b."""
    lr, it, f = learners, intrinsic, sensors
    for b in prange(poses.shape[0]):
        robot_learners = LearnerArrays(lr.rams[b], lr.mirror[b], lr.counts[b], lr.awmeta[b], lr.mapping[b],
                                       lr.aw_rng[b], lr.table[b], lr.q_rng[b], lr.rewards[b])  # fmt: skip
        robot_intrinsic = IntrinsicArrays(it.odometry[b], it.keys[b], it.habit[b], it.last[b], it.meta[b],
                                          it.weights[b])  # fmt: skip
        robot_sensors = FileSensors(f.kinds[b], f.angles_deg[b], f.ranges_m[b], f.beams_deg[b], f.bit_sensor[b],
                                    f.bit_cut[b], f.noise[b], f.flags[b], f.noise_rng[b], f.last[b], f.values[b])
        robot_out = BatchTrace(out.states[b], out.events[b], out.n_classes[b], out.actions[b], out.hits[b],
                               out.rewards[b], out.poses[b], out.scores[b])  # fmt: skip
        file_rollout_kernel(tags, index, poses[b], rows[b], robot_learners, robot_intrinsic, robot_sensors, cycles,
                            robot_out, record)  # fmt: skip


def run_file_batch(world_index: GridIndex, arrays: AgentArrays, sensors: FileSensorArrays, cycles: int,
                   record: bool = True) -> BatchTrace:  # fmt: skip
    """:func:`wisardq.loop.rollout.run_batch` for robots built from one robot file."""
    out = BatchTrace.empty(arrays.size, cycles, record)
    a = arrays
    score, train = learn_tags(a.rows, a.rams.shape[1])
    tags = RolloutTags(np.empty(0, dtype=np.int64), score, train, reward_tag(a.intrinsic_mode))
    serial: Any = file_rollout_kernel
    parallel: Any = batch_file_rollout_kernel
    if a.size == 1:
        serial(tags, world_index, a.poses[0], a.rows[0], first_of(a.learners), first_of(a.intrinsic),
               first_of(sensors.sensors), cycles, first_of(out), record)  # fmt: skip
    else:
        parallel(tags, world_index, a.poses, a.rows, a.learners, a.intrinsic, sensors.sensors, cycles, out, record)
    return out
