"""Compiled steps of the robot environments: one robot (:func:`step_one`) and a batch in parallel.

Both run :func:`wisardq.loop.rollout.body_cycle`, the body's part of the paper's loop that the
fused rollout runs too (Figure 7, one cycle): ``move_kernel`` (a blocked forward move is a hit),
the reward of Table 2 / Table 5 with the last-spin rule, then the sensor kernel and the Table 1 /
Table 4 encoder. The single environment and the vector environment call
the same :func:`step_one`, so a vector of N equals N single environments bit for bit (tested).

``row`` is a :data:`~wisardq.loop.rollout.ROBOT_ROW` record (``rows`` an array of one); its body and
encoder fields are read here (the learner fields are unused).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, prange

from wisardq.loop.rollout import SENSE_ANY, body_cycle, sense_encode
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import one_cast_fan


@njit(cache=True)
def step_one(
    index: GridIndex,
    pose: np.ndarray,
    action: int,
    row: Any,
    rewards: np.ndarray,
    last_spin: np.ndarray,
    sensors: np.ndarray,
    bits: np.ndarray,
) -> tuple[float, bool]:
    """One cycle: act, reward (Tables 2/5), sense and encode (Tables 1/4). Returns (reward, hit)."""
    # one cycle per call, so its fan serves one cast (a fused rollout keeps one instead)
    r, hit, last_spin[0] = body_cycle(SENSE_ANY, index, pose, action, last_spin[0], row, rewards, one_cast_fan(),
                                      sensors, bits)  # fmt: skip
    return r, hit


@njit(cache=True)
def sense_one(
    index: GridIndex,
    pose: np.ndarray,
    row: Any,
    sensors: np.ndarray,
    bits: np.ndarray,
) -> None:
    """The reading after a reset: sense and encode only."""
    sense_encode(index, pose, row, one_cast_fan(), sensors, bits)


@njit(cache=True, parallel=True)
def step_batch(
    index: GridIndex,
    poses: np.ndarray,
    actions: np.ndarray,
    sense_only: np.ndarray,
    rows: np.ndarray,
    rewards: np.ndarray,
    last_spin: np.ndarray,
    sensors: np.ndarray,
    bits: np.ndarray,
    out_rewards: np.ndarray,
    out_hits: np.ndarray,
) -> None:
    """:func:`step_one` for B robots in parallel threads; robot b with ``sense_only[b]`` just senses
    (it was reset this call), with reward 0 and no hit. All share the body of ``rows[0]`` (an array of
    one record: numba cannot hand a record argument itself to the parallel loop's threads)."""
    for b in prange(poses.shape[0]):
        if sense_only[b]:
            sense_one(index, poses[b], rows[0], sensors[b], bits[b])
            out_rewards[b] = 0.0
            out_hits[b] = False
        else:
            r, hit = step_one(
                index, poses[b], actions[b], rows[0], rewards, last_spin[b : b + 1], sensors[b], bits[b]
            )
            out_rewards[b] = r
            out_hits[b] = hit
