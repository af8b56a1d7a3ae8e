"""The ev3dev controller refuses every bad knowledge file of conformance/knowledge-refusals.json.

The same cases as wisardq's tests/test_knowledge_refusals.py and the leJOS KnowledgeRefusalsTest:
exit code 2, one message line naming the case's key, and no knowledge written.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import pytest

from .conftest import CONFORMANCE, run_brick_cli

VECTOR = json.loads((CONFORMANCE / "knowledge-refusals.json").read_text())
CASES = VECTOR["cases"]
ACCEPTED = VECTOR["accepted"]


def test_the_valid_file_loads(brick: ModuleType, tmp_path: Path):
    path = tmp_path / "k.json"
    path.write_text(VECTOR["valid"])
    agent = brick.load(str(path), robot="ev3")
    assert agent.n_states == 5 and agent.q.steps == 5
    # written back unchanged, byte for byte as wisardq writes it
    assert brick.dumps(brick.to_dict(agent)) == brick.dumps(json.loads(VECTOR["valid"]))


@pytest.mark.parametrize("case", ACCEPTED, ids=[c["name"] for c in ACCEPTED])
def test_a_file_at_a_bound_loads_and_is_written_back_byte_for_byte(brick: ModuleType, case, tmp_path: Path):
    path = tmp_path / "k.json"
    path.write_text(case["text"])
    agent = brick.load(str(path), robot="ev3")
    written = brick.dumps(brick.to_dict(agent))
    assert written == brick.dumps(json.loads(case["text"]))
    assert written != brick.dumps(json.loads(VECTOR["valid"]))  # the value at the bound survived


LEARNS = [c for c in ACCEPTED if "learn" in c]


@pytest.mark.parametrize("case", LEARNS, ids=[c["name"] for c in LEARNS])
def test_a_counter_at_its_bound_saturates_as_in_wisardq(brick: ModuleType, case, tmp_path: Path):
    # a RAM cell at 2^32 - 1, a class count or the cap events at 2^62, and a pattern that would take it
    # past: the controller learns what wisardq learned and writes wisardq's file (the counter stays)
    path = tmp_path / "k.json"
    path.write_text(case["text"])
    agent = brick.load(str(path), robot="ev3")
    assert list(agent.start([int(b) for b in case["learn"]])) == case["learned"]
    assert brick.dumps(brick.to_dict(agent)) == brick.dumps(json.loads(case["after"]))


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_refuses_the_file_naming_the_key(brick: ModuleType, case, tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    bad = tmp_path / "bad.json"
    bad.write_text(case["text"])
    out = tmp_path / "out.json"
    code = brick.main(["--knowledge-in", str(bad), "--knowledge-out", str(out), "--cycles", "3"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert case["key"] in err and str(bad) in err, err
    assert err.count("\n") == 1 and err.startswith("wisardq_brick: error: ")
    assert not out.exists()


@pytest.mark.parametrize("name", ["version-float", "last-spin-float", "rams-float"])
def test_the_program_exits_2(name: str, tmp_path: Path):
    case = next(c for c in CASES if c["name"] == name)
    bad = tmp_path / "bad.json"
    bad.write_text(case["text"])
    code, _out, err = run_brick_cli("--knowledge-in", str(bad), "--knowledge-out", str(tmp_path / "o.json"))
    assert code == 2 and case["key"] in err and "Traceback" not in err, err
    assert not (tmp_path / "o.json").exists()


@pytest.mark.parametrize("name", ["paper-sim", "paper-ev3", "nav", "nav-ev3"])
def test_what_wisardq_writes_the_controller_reads_and_writes_back_byte_for_byte(brick: ModuleType, name: str,
                                                                               tmp_path: Path):  # fmt: skip
    import numpy as np

    from wisardq import knowledge
    from wisardq.agent import SelfLearningAgent
    from wisardq.config.presets import preset

    agent = SelfLearningAgent(preset(name).with_seed(11))
    r = np.random.default_rng(4)
    agent.start(r.random(30) < 0.4)
    for _ in range(60):
        a = agent.act()
        agent.feedback(a, bool(r.random() < 0.3), r.random(30) < 0.4)
    path = tmp_path / "k.json"
    knowledge.save(path, agent, preset=name, settings={"robot.spin_deg": 45.0})
    back = brick.load(str(path))
    assert brick.dumps(brick.to_dict(back)) == path.read_text()
