"""A cold start on both cores: the learn step compiles in a second process (issue 17, start-up).

On an empty numba cache most of a ``wisardq run`` is numba compiling the fused rollout, one
kernel after another on one core. Its two biggest parts do not depend on each other: the body
(``rollout.body_cycle``: move, collision, sensors, encoder - it needs the world) and the learn
step (``rollout.learn_state``: AutoWiSARD and the Q-table's growth - it needs only the preset's
score and training). So :func:`start` launches ``python -m wisardq.loop.compile_ahead`` to compile
the learn step into numba's cache while this process loads the world and compiles the body;
:meth:`LearnAhead.finish` then waits for it, and the rollout loads the learn step from the cache
instead of compiling it. Nothing changes in what runs: the same kernels, the same cache.

Nothing is started when the cache already holds the learn step (a warm start), when the pairing
does not run the fused rollout, or when ``WISARDQ_COMPILE_AHEAD=0``. A child that fails or is slow
only costs the time it would have saved: the rollout then compiles the learn step itself.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from wisardq.config.presets import AgentConfig
from wisardq.encoding import PATTERN_BITS
from wisardq.loop.rollout import (
    AgentArrays,
    LearnerArrays,
    body_cycle,
    learn_state,
    robot_rows,
    rollout_kernel,
    sense_tag,
)
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import FAN_CACHE_SIZE, ev3_sense_kernel, move_kernel, sonar13_kernel
from wisardq.wnn import autowisard_kernels as AW
from wisardq.wnn.state_makers import AUTOWISARD_MAKERS, effective_autowisard_config

WAIT_S = 120.0  # a child slower than this is stopped; the rollout compiles the learn step itself
SCORES = ("fired", "relative")
TRAININGS = ("full", "partial")


def learn_step_tags(score: str, training: str, n_rams: int) -> tuple[np.ndarray, np.ndarray]:
    """The learn step's tags (AW.SCORE_*, AW.TRAIN_*) for an AutoWiSARD's score, training and RAM count,
    as the rollout's ``learn_tags`` picks them."""
    return AW.score_tag(score == "relative", n_rams), AW.train_tag(training == "partial")


def learn_signature(score: np.ndarray, train: np.ndarray) -> tuple[Any, ...]:
    """The argument types the fused rollout calls ``learn_state`` with, for these AW.SCORE_* / AW.TRAIN_* tags.

    Only dtypes, dimensions and layouts make a numba signature, so small arrays stand in for a
    robot's (the types of :class:`~wisardq.loop.rollout.AgentArrays` rows and the rollout's scratch).
    """
    i64, u64, f64 = np.zeros(3, dtype=np.int64), np.zeros(1, dtype=np.uint64), np.zeros((1, 3))
    rams, mirror = np.zeros((1, 1, 1), dtype=np.uint32), np.zeros((1, 1, 1), dtype=np.uint64)
    learners = LearnerArrays(rams, mirror, i64, i64, np.zeros((1, 1), dtype=np.int64), u64, f64, u64, np.zeros(4))
    args = (score, train, learners, robot_rows(1)[0], np.zeros(PATTERN_BITS, dtype=np.uint8), i64, i64)
    return tuple(numba.typeof(a) for a in args)


def body_signature(index: GridIndex, arrays: AgentArrays) -> tuple[Any, ...]:
    """The argument types the fused rollout of ``arrays`` in this world calls ``body_cycle`` with."""
    a = arrays
    args = (sense_tag(index, a.rows), index, a.poses[0], 0, 0, a.rows[0], a.rewards[0], np.empty(FAN_CACHE_SIZE),
            np.empty(13), np.empty(PATTERN_BITS, dtype=np.uint8))  # fmt: skip
    return tuple(numba.typeof(x) for x in args)


def cached(dispatcher: Any) -> bool:
    """Does numba's cache hold any compile of ``dispatcher`` (a ``cache=True`` kernel) from the current source?"""
    try:
        return bool(dispatcher._cache._cache_file._load_index())  # empty when missing or stale
    except Exception:  # a numba without this layout: behave as if warm
        return True


def cold_start(config: AgentConfig | None, robot_kind: str) -> bool:
    """Will this run compile its kernels first (an empty or stale numba cache, or a pairing not compiled yet)?

    Cheap: it reads numba's cache index of the kernels about to run - the fused rollout and its learn
    step for this configuration (``config`` None: a knowledge file's, not known yet), else the body's
    kernels that the step-by-step loop calls - and compiles nothing.
    """
    if os.environ.get("NUMBA_DISABLE_JIT") == "1":
        return False
    fused = config is None or (config.state_maker in AUTOWISARD_MAKERS and config.learner == "q")
    if fused:
        if not cached(rollout_kernel):
            return True
        if config is None:
            return False
        aw = effective_autowisard_config(config.state_maker, config.autowisard)
        return not learn_step_cached(learn_signature(*learn_step_tags(aw.score, "partial" if aw.partial else "full",
                                                                      aw.rams)))  # fmt: skip
    return stepwise_cold(robot_kind)


def stepwise_cold(robot_kind: str) -> bool:
    """Will the step-by-step loop (``wisardq view``, the other pairings) compile the body's kernels first?"""
    if os.environ.get("NUMBA_DISABLE_JIT") == "1":
        return False
    return not (cached(move_kernel) and cached(sonar13_kernel if robot_kind == "sonar13" else ev3_sense_kernel))


def learn_step_cached(signature: tuple[Any, ...]) -> bool:
    """Does numba's cache hold the learn step for ``signature``, compiled from the current source?"""
    try:
        dispatcher: Any = learn_state  # numba's own index: empty when stale (source stamp, version)
        index = dispatcher._cache._cache_file._load_index()
        return any(key[0] == signature for key in index)  # keys are (signature, target, bytecode)
    except Exception:  # a numba without this layout: behave as if warm, start nothing
        return True


@dataclass
class LearnAhead:
    """The child process compiling the learn step, or nothing to wait for (``process`` None)."""

    process: subprocess.Popen[bytes] | None = None

    def finish(self, index: GridIndex, arrays: AgentArrays | None) -> None:
        """Compile the body for this batch while the child works, then wait for the child."""
        if self.process is None:
            return
        if arrays is not None:
            body_cycle.compile(body_signature(index, arrays))
        try:
            self.process.wait(timeout=WAIT_S)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process = None


def start(score: str, training: str, n_rams: int, *, fused: bool = True) -> LearnAhead:
    """Launch the child that compiles the learn step for ``score`` (fired/relative), ``training``
    (full/partial) and ``n_rams`` RAMs, unless there is nothing to gain (see the module's docstring)."""
    if not fused or score not in SCORES or training not in TRAININGS or os.environ.get("WISARDQ_COMPILE_AHEAD") == "0":
        return LearnAhead()
    if os.environ.get("NUMBA_DISABLE_JIT") == "1":
        return LearnAhead()
    if learn_step_cached(learn_signature(*learn_step_tags(score, training, n_rams))):
        return LearnAhead()
    cmd = [sys.executable, "-m", "wisardq.loop.compile_ahead", score, training, str(n_rams)]
    try:
        child = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return LearnAhead()
    return LearnAhead(child)


def start_for(config: AgentConfig) -> LearnAhead:
    """:func:`start` for an agent's configuration: its AutoWiSARD's score and training."""
    if config.state_maker not in AUTOWISARD_MAKERS or config.learner != "q":
        return LearnAhead()
    aw = effective_autowisard_config(config.state_maker, config.autowisard)
    return start(aw.score, "partial" if aw.partial else "full", aw.rams)


def compile_learn_step(score: str, training: str, n_rams: int) -> None:
    """The child's work: compile ``learn_state`` for these tags; numba writes it to its cache."""
    learn_state.compile(learn_signature(*learn_step_tags(score, training, n_rams)))


if __name__ == "__main__":
    from wisardq.loop.roomy_stack import call_with_room

    call_with_room(lambda: compile_learn_step(sys.argv[1], sys.argv[2], int(sys.argv[3])))
