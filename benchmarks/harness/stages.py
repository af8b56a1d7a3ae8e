"""Where a batch cycle goes (issue 17, item 1): each stage of the loop timed alone, on the data a batch made.

A batch of B paper-sim robots first runs ``cycles`` recorded cycles in the peer world. Then each
stage runs again by itself over what was recorded, in a compiled loop over robots and cycles: the
13 rays (``sonar13_rays_fan``), the Table 1 encoder, the move and collision test, AutoWiSARD's
learn step on the patterns the robots saw (a fresh learner per robot, as in the batch, with the rollout's
score and training tags and its fired mirror), and the
Q-learner's act and update on the recorded transitions. Everything runs on one thread, the whole
fused cycle too, so the stages add up to something comparable with it; what is left over is the
fused loop's own bookkeeping and the memory traffic of switching between stages. The stages reuse
the rollout's own kernels: nothing here is a second implementation.
"""

from __future__ import annotations

import time
from typing import Any

import numba
import numpy as np
from numba import njit

from wisardq.encoding import PATTERN_BITS, TABLE1_IS_LE, TABLE1_SENSOR, encode_sonar13_kernel
from wisardq.loop.rollout import (
    LearnerArrays,
    learn_state,
    learn_tags,
    no_pattern_recognized,
    recognized_again,
    remember,
    run_batch,
)
from wisardq.rl import qlearning as Q
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import move_kernel, new_fan, sonar13_directions, sonar13_rays_fan
from wisardq.wnn import autowisard_kernels as AW


@njit(cache=True)
def rays_stage(segments: np.ndarray, circles: np.ndarray, poses: np.ndarray, rows: np.ndarray,
               out: np.ndarray) -> None:  # fmt: skip
    for b in range(poses.shape[0]):
        fan = new_fan()  # each robot keeps its directions from cycle to cycle, as in the rollout
        for c in range(poses.shape[1]):
            sonar13_rays_fan(segments, circles, poses[b, c], rows[b].radius_m, rows[b].range_m, fan, out[b, c])


@njit(cache=True)
def encode_stage(ranges: np.ndarray, rows: np.ndarray, out: np.ndarray) -> None:
    for b in range(ranges.shape[0]):
        for c in range(ranges.shape[1]):
            encode_sonar13_kernel(ranges[b, c], rows[b].threshold, TABLE1_SENSOR, TABLE1_IS_LE, out[b, c])


@njit(cache=True)
def move_stage(index: GridIndex, poses: np.ndarray, actions: np.ndarray, rows: np.ndarray) -> int:
    hits = 0
    pose = np.empty(3)
    for b in range(actions.shape[0]):
        fan = new_fan()  # a forward move takes its direction from the last reading's, as in the rollout
        for c in range(actions.shape[1]):
            pose[:] = poses[b, c]
            sonar13_directions(pose[2], fan)  # recomputed only after a spin (the rays stage pays that too)
            row = rows[b]
            hits += move_kernel(index, pose, actions[b, c], row.step_m, row.spin_deg, row.radius_m, fan)
    return hits


@njit(cache=True)
def learn_stage(score: np.ndarray, train: np.ndarray, learners: LearnerArrays, rows: np.ndarray,
                bits: np.ndarray) -> tuple[int, int]:  # fmt: skip
    """The rollout's learn step (its tags, the fired mirror) over each robot's recorded patterns.

    As in the rollout, a pattern the last step recognized is not learned again
    (:func:`~wisardq.loop.rollout.recognized_again`). Returns (a sum of the states, the steps skipped so).
    """
    total = 0
    skipped = 0
    lr = learners
    for b in range(bits.shape[0]):
        addr = np.empty(lr.mapping.shape[1], dtype=np.int64)
        scratch = AW.new_scratch(lr.rams[b])
        last_bits = no_pattern_recognized()
        s = 0
        # one robot's arrays taken once, as the batch hands them to its rollout (a view per call
        # would time numba's reference counting of nine views, not the learn step)
        robot = LearnerArrays(lr.rams[b], lr.mirror[b], lr.counts[b], lr.awmeta[b], lr.mapping[b], lr.aw_rng[b],
                              lr.table[b], lr.q_rng[b], lr.rewards[b])  # fmt: skip
        row, patterns = rows[b], bits[b]
        for c in range(bits.shape[1]):
            if recognized_again(patterns[c], last_bits):
                skipped += 1
            else:
                s, e = learn_state(score, train, robot, row, patterns[c], addr, scratch)
                remember(patterns[c], e, robot.awmeta, row, last_bits)
            total += s
    return total, skipped


@njit(cache=True)
def q_stage(tables: np.ndarray, states: np.ndarray, actions: np.ndarray, rewards: np.ndarray, rows: np.ndarray,
            rng: np.ndarray) -> int:  # fmt: skip
    total = 0
    for b in range(actions.shape[0]):
        for c in range(actions.shape[1]):
            row = rows[b]
            total += Q.act(tables[b], states[b, c], row.epsilon, rng[b])
            Q.update(tables[b], states[b, c], actions[b, c], rewards[b, c], states[b, c + 1], row.alpha, row.gamma)
    return total


def _best_of(repeats: int, run: Any) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - t0)
    return best


def profile(world: Any, make_arrays: Any, batch: int, cycles: int, repeats: int = 3) -> dict[str, Any]:
    """ns per robot-cycle of each stage and of the whole fused cycle, one thread, ``batch`` robots."""
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        arrays = make_arrays(world, batch)
        run_batch(world.index, arrays, 200, record=False)  # warm up: compile, learn a little
        warm = make_arrays(world, batch)
        run_batch(world.index, warm, 200, record=False)
        tr = run_batch(world.index, warm, cycles, record=True)
        n = batch * cycles
        seg, circ = world.index.segments, world.index.circles
        poses = np.ascontiguousarray(tr.poses[:, 1:])
        ranges = np.empty((batch, cycles, 13))
        bits = np.empty((batch, cycles, PATTERN_BITS), dtype=np.uint8)
        stages: dict[str, dict[str, float]] = {}

        def whole() -> None:
            run_batch(world.index, make_arrays(world, batch, first_seed=0), cycles, record=False)

        def setup_only() -> None:
            make_arrays(world, batch, first_seed=0)

        whole_s = _best_of(repeats, whole) - _best_of(repeats, setup_only)
        before = np.ascontiguousarray(tr.poses[:, :-1])

        def ns(run: Any) -> dict[str, float]:
            return {"ns": _best_of(repeats, run) / n * 1e9}

        stages["13 rays (cast_fan_brute)"] = ns(lambda: rays_stage(seg, circ, poses, warm.rows, ranges))
        stages["Table 1 encoding"] = ns(lambda: encode_stage(ranges, warm.rows, bits))
        stages["move and collision"] = ns(lambda: move_stage(world.index, before, tr.actions, warm.rows))

        skipped = [0]

        def learn_all() -> None:
            a = make_arrays(world, batch, first_seed=0)
            skipped[0] = learn_stage(*learn_tags(a.rows, a.rams.shape[1]), a.learners, a.rows, bits)[1]

        stages["AutoWiSARD learn"] = {"ns": (_best_of(repeats, learn_all) - _best_of(repeats, setup_only)) / n * 1e9}
        tables = warm.tables.copy()
        rng = warm.q_rng.copy()
        stages["Q act and update"] = ns(lambda: q_stage(tables, tr.states, tr.actions, tr.rewards, warm.rows, rng))
        per_robot = {name: int(getattr(warm, name).nbytes // batch) for name in
                     ("poses", "rows", "rams", "mirrors", "counts", "awmeta", "mappings", "aw_rng", "tables",
                      "q_rng", "rewards")}  # fmt: skip
    finally:
        numba.set_num_threads(threads)
    return {
        "batch": batch,
        "cycles": cycles,
        "threads": 1,
        "stages": stages,
        "whole_ns": whole_s / n * 1e9,
        "bytes_per_robot": per_robot,
        "bytes_per_robot_total": sum(per_robot.values()),
        "learn_steps_skipped": skipped[0] / n,  # recognized repeats (rollout.recognized_again)
        "note": (f"One thread, {batch:,} paper-sim robots x {cycles:,} cycles in the peer world, best of {repeats}. "
                 "Each stage runs alone over the recorded data with the rollout's own kernels "
                 "(harness.stages); the whole cycle is the fused rollout on the same robots. A robot's "
                 f"state is {sum(per_robot.values()):,} bytes: {per_robot['rams']:,} of AutoWiSARD's RAMs, "
                 f"{per_robot['mirrors']:,} of their fired mirror. {skipped[0] / n:.1%} of the learn steps were "
                 "patterns the step before had recognized, which the rollout does not learn again."),
    }
