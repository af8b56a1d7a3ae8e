"""Knowledge moves between wisardq and the brick both ways, and learning continues identically."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import AgentConfig, EncoderConfig, preset
from wisardq.rl.qlearning import QConfig
from wisardq.rl.rewards import RewardTable
from wisardq.wnn.autowisard import AutoWiSARDConfig

from .conftest import CONFORMANCE, assert_both_refuse


def vector(name: str) -> dict[str, Any]:
    return json.loads((CONFORMANCE / f"{name}.json").read_text())


def agent_config(d: dict[str, Any]) -> AgentConfig:
    """A wisardq AgentConfig from a vector's config dict."""
    aw = {k: v for k, v in d["autowisard"].items() if k not in ("rams", "w_min_count", "w_max_count")}
    return AgentConfig(
        robot=d["robot"],
        encoder=EncoderConfig(**d["encoder"]),
        autowisard=AutoWiSARDConfig(**aw),
        qlearning=QConfig(**d["qlearning"]),
        rewards=RewardTable(**d["rewards"]),
    )


def inputs(brick: ModuleType, v: dict[str, Any]) -> list[list[int]]:
    cfg = v["config"]["encoder"]
    if "patterns" in v["input"]:
        return [[int(ch) for ch in p] for p in v["input"]["patterns"]]
    return [brick.encode_ev3(d, left, right, cfg["threshold"]) for d, left, right in v["input"]["readings"]]


def drive(agent: Any, patterns: list[list[int]], hits: list[int], lo: int, hi: int, wisardq: bool) -> list[list[Any]]:
    """Cycles lo..hi-1 of the loop on either implementation; agent.start(patterns[lo]) when not started."""
    arr = (lambda p: np.array(p, dtype=np.uint8)) if wisardq else (lambda p: p)
    if agent.state < 0:
        agent.start(arr(patterns[lo]))
    out = []
    for i in range(lo, hi):
        s = agent.state
        a = agent.act()
        r, s1, ev = agent.feedback(a, bool(hits[i]), arr(patterns[i + 1]))
        out.append([int(s), int(a), float(r), int(s1), ev])
    return out


VECTORS = [
    "agent-control-partial",
    "agent-capped-full",
    "agent-paper-ev3-readings",
    "agent-paper-sim",
    "agent-nav-ev3-readings",
]


@pytest.mark.parametrize("name", VECTORS)
def test_brick_knowledge_loads_in_wisardq_byte_for_byte(brick: ModuleType, tmp_path: Path, name: str):
    v = vector(name)
    pats, hits = inputs(brick, v), v["hits"]
    b = brick.Agent(brick.check_agent_config(v["config"], name))
    drive(b, pats, hits, 0, len(hits), wisardq=False)
    path = tmp_path / "brick.json"
    brick.save(str(path), b)
    w = knowledge.load(path)
    assert w.n_states == b.n_states > 1
    # wisardq writes back exactly the bytes the brick wrote: same layout, same numbers
    assert knowledge.dumps(knowledge.to_dict(w)) == path.read_text()


@pytest.mark.parametrize("name", VECTORS)
def test_wisardq_knowledge_loads_in_the_brick_byte_for_byte(brick: ModuleType, tmp_path: Path, name: str):
    v = vector(name)
    pats, hits = inputs(brick, v), v["hits"]
    w = SelfLearningAgent(agent_config(v["config"]))
    drive(w, pats, hits, 0, len(hits), wisardq=True)
    path = tmp_path / "wisardq.json"
    knowledge.save(path, w)
    b = brick.load(str(path))
    assert b.n_states == w.n_states > 1
    assert brick.dumps(brick.to_dict(b)) == path.read_text()


@pytest.mark.parametrize("name", VECTORS)
@pytest.mark.parametrize("first", ["wisardq", "brick"])
def test_learning_continues_identically_across_the_hand_over(brick: ModuleType, tmp_path: Path, name: str,
                                                              first: str):  # fmt: skip
    """Half the run in one implementation, the knowledge file, the other half in the other one ==
    the whole run in wisardq alone (cycles and the final knowledge)."""
    v = vector(name)
    pats, hits = inputs(brick, v), v["hits"]
    n = len(hits)
    half = n // 2
    ref = SelfLearningAgent(agent_config(v["config"]))
    ref_cycles = drive(ref, pats, hits, 0, n, wisardq=True)

    path = tmp_path / "k.json"
    if first == "wisardq":
        a1 = SelfLearningAgent(agent_config(v["config"]))
        c1 = drive(a1, pats, hits, 0, half, wisardq=True)
        knowledge.save(path, a1)
        a2 = brick.load(str(path))
        a2.state = a1.state  # the loop's current state is not part of the knowledge; carry it over
        c2 = drive(a2, pats, hits, half, n, wisardq=False)
        final = json.loads(brick.dumps(brick.to_dict(a2)))
    else:
        b1 = brick.Agent(brick.check_agent_config(v["config"], name))
        c1 = drive(b1, pats, hits, 0, half, wisardq=False)
        brick.save(str(path), b1)
        w2 = knowledge.load(path)
        w2.state = b1.state
        c2 = drive(w2, pats, hits, half, n, wisardq=True)
        final = json.loads(knowledge.dumps(knowledge.to_dict(w2)))
    assert c1 + c2 == ref_cycles
    assert final == json.loads(knowledge.dumps(knowledge.to_dict(ref)))


def test_a_new_run_from_knowledge_starts_from_a_new_reading(brick: ModuleType, tmp_path: Path):
    # as wisardq.loop.session does: a loaded agent has no current state; start() learns the first reading
    b = brick.Agent(brick.preset_config("paper-ev3", 9))
    b.start(brick.encode_ev3(10.0, True, False))
    path = tmp_path / "k.json"
    brick.save(str(path), b)
    again = brick.load(str(path))
    assert again.state == -1
    with pytest.raises(RuntimeError):
        again.act()


def test_atomic_write_leaves_no_temp_and_ordinary_mode(brick: ModuleType, tmp_path: Path):
    b = brick.Agent(brick.preset_config("paper-ev3", 1))
    b.start(brick.encode_ev3(100.0, False, False))
    path = tmp_path / "k.json"
    path.write_text("old")
    brick.save(str(path), b)
    assert [p.name for p in tmp_path.iterdir()] == ["k.json"]
    assert path.stat().st_mode & 0o777 == knowledge_mode(tmp_path)
    assert json.loads(path.read_text())["format"] == "wisardq-knowledge"


def knowledge_mode(tmp_path: Path) -> int:
    """The mode wisardq's own writer gives a knowledge file here (0666 less the umask)."""
    probe = tmp_path / "probe"
    knowledge.write_atomic(probe, "x")
    mode = probe.stat().st_mode & 0o777
    probe.unlink()
    return mode


def test_failed_write_keeps_the_old_file(brick: ModuleType, tmp_path: Path):
    path = tmp_path / "k.json"
    path.write_text("the old knowledge")
    # a lone surrogate cannot be encoded as UTF-8: the write fails after the temp file was created
    with pytest.raises(UnicodeEncodeError):
        brick.write_atomic(str(path), '{"x": "\ud800"}')
    assert path.read_text() == "the old knowledge"
    assert [p.name for p in tmp_path.iterdir()] == ["k.json"]


def test_paper_ev3_knowledge_from_preset_matches_wisardq(brick: ModuleType):
    b = brick.Agent(brick.preset_config("paper-ev3", 4))
    w = SelfLearningAgent(preset("paper-ev3").with_seed(4))
    b.start(brick.encode_ev3(12.0, False, True))
    w.start(np.array(brick.encode_ev3(12.0, False, True), dtype=np.uint8))
    assert json.loads(brick.dumps(brick.to_dict(b))) == json.loads(knowledge.dumps(knowledge.to_dict(w)))


# -- the epsilon schedule (nav-ev3): qlearning.config.epsilon_end / epsilon_cycles and qlearning.steps --
def _nav_ev3_run(tmp_path: Path) -> Path:
    from wisardq.cli import main

    run = tmp_path / "run"
    assert main(["run", "--robot", "ev3", "--preset", "nav-ev3", "--cycles", "60", "--seed", "5", "--out", str(run),
                 "--quiet"]) == 0  # fmt: skip
    return run / "knowledge.json"


def test_a_nav_ev3_run_file_continues_on_the_brick_as_in_wisardq(brick: ModuleType, tmp_path: Path):
    path = _nav_ev3_run(tmp_path)
    data = json.loads(path.read_text())
    assert data["preset"] == "nav-ev3" and data["qlearning"]["steps"] == 60
    nav_ev3 = preset("nav-ev3")
    assert data["encoder"]["threshold"] == nav_ev3.encoder.threshold
    assert data["qlearning"]["rewards"]["hit"] == nav_ev3.rewards.hit
    b = brick.load(str(path))
    assert b.q.steps == 60 and b.q.scheduled and b.origin["preset"] == "nav-ev3"
    assert brick.dumps(brick.to_dict(b)) == path.read_text()  # byte for byte, the schedule carried
    w = knowledge.load(path)
    readings = [(5.0 + 4.0 * (i % 17), i % 5 == 0, i % 11 == 0) for i in range(41)]
    pats = [brick.encode_ev3(d, left, right, 20.0) for d, left, right in readings]
    hits = [int(i % 4 == 0) for i in range(40)]
    assert b.q.current_epsilon() == w.q.epsilon == 0.02 + (0.2 - 0.02) * (1.0 - 60 / 10000)
    on_brick = drive(b, pats, hits, 0, 40, wisardq=False)
    assert on_brick == drive(w, pats, hits, 0, 40, wisardq=True)  # the same decisions, cycle for cycle
    assert b.q.steps == w.q.steps == 100 and b.q.current_epsilon() == w.q.epsilon < 0.2
    out = tmp_path / "brick.json"
    brick.save(str(out), b)
    assert knowledge.dumps(knowledge.to_dict(w, "nav-ev3", {})) == out.read_text()
    back, name, _ = knowledge.load_with_origin(out, robot="ev3")
    assert name == "nav-ev3" and back.q.steps == 100 and back.config.qlearning == w.config.qlearning


def test_a_fresh_nav_ev3_agent_matches_wisardq(brick: ModuleType):
    b = brick.Agent(brick.preset_config("nav-ev3", 4))
    w = SelfLearningAgent(preset("nav-ev3").with_seed(4))
    pats = [brick.encode_ev3(15.0 + 3 * i, i % 6 == 0, False, 20.0) for i in range(31)]
    hits = [int(i % 3 == 0) for i in range(30)]
    assert drive(b, pats, hits, 0, 30, wisardq=False) == drive(w, pats, hits, 0, 30, wisardq=True)
    assert json.loads(brick.dumps(brick.to_dict(b))) == json.loads(knowledge.dumps(knowledge.to_dict(w)))
    assert json.loads(brick.dumps(brick.to_dict(b)))["qlearning"]["steps"] == 30


def test_paper_files_carry_no_schedule(brick: ModuleType):
    b = brick.Agent(brick.preset_config("paper-ev3", 4))
    b.start(brick.encode_ev3(12.0, False, True))
    b.act()
    q = brick.to_dict(b)["qlearning"]
    assert "steps" not in q and "epsilon_end" not in q["config"] and "epsilon_cycles" not in q["config"]
    assert b.q.current_epsilon() == 0.2 and b.q.steps == 1


def _scheduled_file(brick: ModuleType, tmp_path: Path) -> dict[str, Any]:
    b = brick.Agent(brick.preset_config("nav-ev3", 2))
    b.start(brick.encode_ev3(12.0, False, True))
    return json.loads(brick.dumps(brick.to_dict(b)))


def _without(d: dict[str, Any], key: str) -> dict[str, Any]:
    return {k: v for k, v in d.items() if k != key}


@pytest.mark.parametrize(
    ("edit", "said"),
    [
        (lambda q: q.update(config=_without(q["config"], "epsilon_cycles")),
         "qlearning.config: expected both epsilon_end and epsilon_cycles, or neither"),
        (lambda q: q.update(config=_without(q["config"], "epsilon_end")),
         "qlearning.config: expected both epsilon_end and epsilon_cycles, or neither"),
        (lambda q: q.pop("steps"), "qlearning.steps: expected present exactly when qlearning.config has an epsilon"),
        (lambda q: q.update(steps=True), "qlearning.steps: expected an integer in [0, 4611686018427387904], got True"),
        (lambda q: q.update(steps=-1), "qlearning.steps: expected an integer in [0, 4611686018427387904], got -1"),
        (lambda q: q.update(steps=1.0), "qlearning.steps: expected an integer in"),
        (lambda q: q["config"].update(epsilon_end=1.5), "qlearning.config.epsilon_end: expected a finite number in"),
        (lambda q: q["config"].update(epsilon_end="0.02"), "qlearning.config.epsilon_end: expected a finite number"),
        (lambda q: q["config"].update(epsilon_cycles=0), "qlearning.config.epsilon_cycles: expected an integer in [1,"),
        (lambda q: q["config"].update(epsilon_cycles=2.5), "qlearning.config.epsilon_cycles: expected an integer"),
        (lambda q: q.update(config=_without(_without(q["config"], "epsilon_end"), "epsilon_cycles")),
         "qlearning.steps: expected present exactly when qlearning.config has an epsilon schedule"),
    ],
)  # fmt: skip
def test_bad_schedules_are_refused_by_both(brick: ModuleType, tmp_path: Path, edit: Any, said: str):
    d = _scheduled_file(brick, tmp_path)
    edit(d["qlearning"])
    path = tmp_path / "k.json"
    path.write_text(json.dumps(d))
    assert_both_refuse(brick, path, said)
