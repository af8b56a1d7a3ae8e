"""The cold-start helper (sim/compile_ahead.py): the child compiles exactly the learn step the rollout
loads, the parent compiles exactly the body it calls, and nothing starts when there is nothing to gain."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wisardq.agent import SelfLearningAgent
from wisardq.presets import preset
from wisardq.sim import compile_ahead
from wisardq.sim.robot import SimRobot
from wisardq.sim.rollout import (
    I_PARTIAL,
    I_RELATIVE,
    N_IPAR,
    AgentArrays,
    body_cycle,
    learn_state,
    learn_tags,
    run_batch,
)
from wisardq.sim.world import load_world
from wisardq.wnn.state_makers import effective_autowisard_config


def _batch(name: str, world: str = "env1", robot: str = "sonar13") -> tuple[object, AgentArrays]:
    w = load_world(world)
    cfg = preset(name).with_seed(3)
    return w, AgentArrays.stack([SelfLearningAgent(cfg)], [SimRobot(w, robot, seed=3)])


BODIES = [("paper-sim", "env1", "sonar13"), ("nav-ev3", "ev3-arena", "ev3")]


@pytest.mark.parametrize(("name", "world", "robot"), BODIES)
def test_the_signatures_are_those_the_rollout_compiles(name: str, world: str, robot: str) -> None:
    w, arrays = _batch(name, world, robot)
    run_batch(w.index, arrays, 5)  # the rollout types its calls of learn_state and body_cycle
    aw = effective_autowisard_config(preset(name).state_maker, preset(name).autowisard)
    tags = compile_ahead.TAGS[(aw.score, "partial" if aw.partial else "full")]
    assert tags == learn_tags(arrays.ipar)
    assert compile_ahead.learn_signature(*tags) in learn_state.signatures
    assert compile_ahead.body_signature(w.index, arrays) in body_cycle.signatures


def test_every_score_and_training_has_the_rollouts_tags() -> None:
    for (score, training), tags in compile_ahead.TAGS.items():
        ipar = np.zeros((1, N_IPAR), dtype=np.int64)
        ipar[0, I_RELATIVE] = score == "relative"
        ipar[0, I_PARTIAL] = training == "partial"
        assert learn_tags(ipar) == tags


def test_a_cold_run_with_the_child_writes_the_same_knowledge(tmp_path: Path) -> None:
    """End to end on an empty cache: the child compiles, the run loads its learn step, the bytes agree."""
    args = ["run", "--world", "env1", "--preset", "paper-sim", "--cycles", "300", "--seed", "4", "--quiet"]
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    subprocess.run([sys.executable, "-m", "wisardq", *args, "--out", str(tmp_path / "cold")], env=env, check=True)
    subprocess.run([sys.executable, "-m", "wisardq", *args, "--out", str(tmp_path / "warm")], check=True)
    assert any((tmp_path / "cache").rglob("rollout.learn_state-*.nbi"))
    assert (tmp_path / "cold" / "knowledge.json").read_bytes() == (tmp_path / "warm" / "knowledge.json").read_bytes()


def test_the_child_fills_an_empty_cache_with_the_learn_step(tmp_path: Path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    code = ("from wisardq.sim import compile_ahead as C; print(C.learn_step_cached()); "
            "C.compile_learn_step('fired', 'full'); print(C.learn_step_cached())")  # fmt: skip
    before_after = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert before_after.stdout.split() == ["False", "True"]
    # a second process finds the learn step in that cache and starts no child
    code = "from wisardq.sim import compile_ahead as C; print(C.start('fired', 'full').process is None)"
    warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert warm.stdout.split() == ["True"]


def test_nothing_starts_without_a_gain(monkeypatch: pytest.MonkeyPatch) -> None:
    assert compile_ahead.start("fired", "full", fused=False).process is None
    assert compile_ahead.start("fired", "nonsense").process is None
    assert compile_ahead.start_for(replace(preset("paper-sim"), learner="sarsa")).process is None
    assert compile_ahead.start_for(replace(preset("paper-sim"), state_maker="leader")).process is None
    monkeypatch.setenv("WISARDQ_COMPILE_AHEAD", "0")
    monkeypatch.setattr(compile_ahead, "learn_step_cached", lambda: False)
    assert compile_ahead.start("fired", "full").process is None
