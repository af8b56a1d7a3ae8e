"""The cold-start helper (loop/compile_ahead.py): the child compiles exactly the learn step the rollout
loads, the parent compiles exactly the body it calls, and nothing starts when there is nothing to gain."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from wisardq.config.presets import preset
from wisardq.loop import compile_ahead
from wisardq.loop.rollout import learn_tags, robot_rows


def _overloads(cache: Path, kernel: str) -> int:
    """How many compiled versions numba's cache index holds for ``kernel`` (e.g. "rollout.learn_state")."""
    (index,) = cache.rglob(f"{kernel}-*.nbi")
    with index.open("rb") as f:
        pickle.load(f)  # numba's index format version
        _stamp, overloads = pickle.loads(f.read())
    return len(overloads)


BODIES = [("paper-sim", "env1", "sonar13"), ("nav-ev3", "ev3-arena", "ev3")]


@pytest.mark.parametrize(("name", "world", "robot"), BODIES)
def test_a_cold_run_uses_what_the_child_compiled_and_writes_the_same_knowledge(
    tmp_path: Path, name: str, world: str, robot: str
) -> None:
    """End to end on an empty cache: the child compiles the learn step, the run compiles the body,
    and the rollout uses both (one version of each in the cache: no signature was compiled twice);
    the knowledge is byte for byte that of a run on the warm cache."""
    args = ["run", "--world", world, "--robot", robot, "--preset", name, "--cycles", "300", "--seed", "4", "--quiet"]
    cache = tmp_path / "cache"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    subprocess.run([sys.executable, "-m", "wisardq", *args, "--out", str(tmp_path / "cold")], env=env, check=True)
    assert _overloads(cache, "rollout.learn_state") == 1
    assert _overloads(cache, "rollout.body_cycle") == 1
    subprocess.run([sys.executable, "-m", "wisardq", *args, "--out", str(tmp_path / "warm")], check=True)
    assert (tmp_path / "cold" / "knowledge.json").read_bytes() == (tmp_path / "warm" / "knowledge.json").read_bytes()


@pytest.mark.parametrize("n_rams", [15, 300])
def test_every_score_and_training_has_the_rollouts_tags(n_rams: int) -> None:
    for score in compile_ahead.SCORES:
        for training in compile_ahead.TRAININGS:
            rows = robot_rows(1)
            rows["relative"] = score == "relative"
            rows["partial"] = training == "partial"
            assert learn_tags(rows, n_rams) == compile_ahead.learn_step_tags(score, training, n_rams)


def test_the_child_fills_an_empty_cache_with_the_learn_step(tmp_path: Path) -> None:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    code = ("from wisardq.loop import compile_ahead as C; "
            "fired, relative = (C.learn_signature(*C.learn_step_tags(s, 'full', 15)) for s in ('fired', 'relative')); "
            "print(C.learn_step_cached(fired)); C.compile_learn_step('fired', 'full', 15); "
            "print(C.learn_step_cached(fired), C.learn_step_cached(relative))")  # fmt: skip
    before_after = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert before_after.stdout.split() == ["False", "True", "False"]  # only the signature compiled is cached
    # a second process finds the learn step in that cache and starts no child
    code = "from wisardq.loop import compile_ahead as C; print(C.start('fired', 'full', 15).process is None)"
    warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert warm.stdout.split() == ["True"]


def test_nothing_starts_without_a_gain(monkeypatch: pytest.MonkeyPatch) -> None:
    assert compile_ahead.start("fired", "full", 15, fused=False).process is None
    assert compile_ahead.start("fired", "nonsense", 15).process is None
    assert compile_ahead.start_for(replace(preset("paper-sim"), learner="sarsa")).process is None
    assert compile_ahead.start_for(replace(preset("paper-sim"), state_maker="leader")).process is None
    monkeypatch.setenv("WISARDQ_COMPILE_AHEAD", "0")
    monkeypatch.setattr(compile_ahead, "learn_step_cached", lambda signature: False)
    assert compile_ahead.start("fired", "full", 15).process is None
