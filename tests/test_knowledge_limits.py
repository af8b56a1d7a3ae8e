"""Knowledge files are read with limits (issue 15): special files, duplicate keys, value bounds, and
no run can write a value that the loader then refuses."""

import json
import os
from dataclasses import replace

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.cli import main
from wisardq.config.presets import preset
from wisardq.knowledge import MAX_COUNT, MAX_COUNTER, MAX_Q_VALUE, KnowledgeError, check_room_to_run
from wisardq.rl.rewards import RewardTable


@pytest.fixture
def doc():
    agent = SelfLearningAgent(preset("paper-sim").with_seed(3))
    agent.start(np.zeros(30, dtype=np.uint8))
    rng = np.random.default_rng(0)
    for _ in range(60):
        a = agent.act()
        agent.feedback(a, bool(rng.random() < 0.3), rng.integers(0, 2, 30).astype(np.uint8))
    return knowledge.to_dict(agent)


def write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda d: d["qlearning"]["table"][0].__setitem__(0, 1e308),
            r"qlearning.table\[0\]\[0\]: expected a finite number in \[-1000000000000.0, 1000000000000.0\], "
            r"got 1e\+308",
        ),
        (
            lambda d: d["qlearning"]["table"][1].__setitem__(2, -1.5e12),
            r"qlearning.table\[1\]\[2\]: expected a finite number",
        ),
        (
            lambda d: d["qlearning"]["rewards"].__setitem__("hit", 1e7),
            r"qlearning.rewards.hit: expected a finite number in \[-1000000.0, 1000000.0\]",
        ),
        (
            lambda d: d["autowisard"]["counts"].__setitem__(0, MAX_COUNT + 1),
            r"autowisard.counts\[0\]: expected an integer in \[1, 4611686018427387904\]",
        ),
    ],
)
def test_values_out_of_bounds_are_refused(tmp_path, doc, edit, message):
    edit(doc)
    p = write(tmp_path / "k.json", json.dumps(doc))
    with pytest.raises(KnowledgeError, match=f"{p}: {message}"):
        knowledge.load(p)


def test_a_number_that_overflows_a_float_is_refused(tmp_path, doc):
    text = json.dumps(doc).replace('"hit": -0.7', '"hit": -1e400')
    assert "-1e400" in text
    with pytest.raises(KnowledgeError, match="1e400 is too large for a 64-bit float"):
        knowledge.load(write(tmp_path / "k.json", text))


def test_duplicate_keys_are_refused_with_their_path(tmp_path, doc):
    text = json.dumps(doc).replace('"alpha": ', '"alpha": 0.5, "alpha": ', 1)
    with pytest.raises(KnowledgeError, match=r"k.json: qlearning.config.alpha: duplicate key"):
        knowledge.load(write(tmp_path / "k.json", text))


def test_valid_files_keep_their_bytes(tmp_path, doc):
    p = write(tmp_path / "k.json", knowledge.dumps(doc))
    assert knowledge.dumps(knowledge.to_dict(knowledge.load(p))) == p.read_text()


@pytest.mark.parametrize("special", ["/dev/zero", "/dev/urandom", "fifo", "dir"])
def test_run_refuses_special_knowledge_files_by_type(tmp_path, capsys, special):
    path = {"fifo": tmp_path / "fifo", "dir": tmp_path}.get(special, special)
    if special == "fifo":
        os.mkfifo(path)
    code = main(["run", "--knowledge", str(path), "--out", str(tmp_path / "out"), "--cycles", "5", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{path}: is a" in err and "expected a regular knowledge file" in err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()


def _agent(doc):
    return knowledge.from_dict(doc)


def test_room_to_run_steps():
    agent = SelfLearningAgent(preset("nav"))  # an epsilon schedule: its clock is saved as qlearning.steps
    assert agent.q.config.scheduled
    agent.q.steps = MAX_COUNT - 10
    check_room_to_run(agent, 10)
    with pytest.raises(KnowledgeError, match=r"qlearning.steps is at 4611686018427387894, .* at most 10 cycles"):
        check_room_to_run(agent, 11)


def test_saturating_counters_need_no_room(doc):
    doc["autowisard"]["classes"][0][0][2] = MAX_COUNTER  # RAM cells and counts saturate (autowisard_kernels)
    doc["autowisard"]["counts"][0] = MAX_COUNT
    check_room_to_run(_agent(doc), 10**9)


def test_room_to_run_q_values(doc):
    doc["qlearning"]["table"][0][0] = MAX_Q_VALUE - 100.0
    agent = _agent(doc)
    # gamma 0.9 < 1: Watkins' update never takes a value past max(|Q|, R / (1 - gamma)), so only the
    # roundings (2^-50 of the value per cycle) count: (1e12 / (1e12 - 100) - 1) / 2^-50 = 112,590 cycles of room
    check_room_to_run(agent, 112_000)
    with pytest.raises(KnowledgeError, match="could take a Q-value past the limit 1e\\+12; at most 112590 cycles"):
        check_room_to_run(agent, 113_000)


def test_a_fresh_agent_has_room_for_any_run_the_steps_allow():
    agent = SelfLearningAgent(preset("paper-sim"))  # no schedule: its steps are not saved
    check_room_to_run(agent, 10**12)  # |Q| stays within 1 / (1 - 0.9) = 10, roundings included


def test_a_run_without_rewards_has_room(tmp_path):
    # every reward 0 and a fresh table: no value can grow (this divided by zero, a traceback)
    agent = SelfLearningAgent(replace(preset("paper-ev3"), rewards=RewardTable(0.0, 0.0, 0.0, 0.0)))
    check_room_to_run(agent, 10**12)
    zeros = [f"rewards.{k}=0" for k in ("hit", "forward", "spin_same", "spin_opposite")]
    args = ["run", "--robot", "ev3", "--cycles", "20", "--out", str(tmp_path / "run"), "--quiet"]
    assert main([*args, *(x for z in zeros for x in ("--set", z))]) == 0
    assert (tmp_path / "run" / "knowledge.json").exists()


def test_without_discount_every_cycle_may_move_a_value_by_the_largest_reward(doc):
    doc["qlearning"]["config"]["gamma"] = 1.0
    doc["qlearning"]["table"][0][0] = MAX_Q_VALUE - 100.0
    agent = _agent(doc)
    check_room_to_run(agent, 50)  # rewards are at most 1.0 in paper-sim: 50 cycles move a value by < 100
    with pytest.raises(KnowledgeError, match="could take a Q-value past the limit 1e\\+12"):
        check_room_to_run(agent, 200)


def test_a_run_from_values_near_the_limits_writes_a_file_that_loads(tmp_path, capsys):
    first = tmp_path / "first"
    assert main(["run", "--cycles", "100", "--out", str(first), "--quiet"]) == 0
    doc = json.loads((first / "knowledge.json").read_text())
    doc["qlearning"]["table"] = [[-(MAX_Q_VALUE - 100.0)] * 3 for _ in doc["qlearning"]["table"]]
    start = write(tmp_path / "k.json", knowledge.dumps(doc))
    out = tmp_path / "run"
    assert main(["run", "--knowledge", str(start), "--cycles", "90", "--out", str(out), "--quiet"]) == 0
    after = knowledge.load(out / "knowledge.json")  # what the run wrote loads again
    table = after.q.table[: len(doc["qlearning"]["table"])]
    assert (table != -(MAX_Q_VALUE - 100.0)).any()  # the run did update the values near the limit
    # a run that could pass the limit is refused before it starts: exit 2, nothing written
    again = tmp_path / "again"
    assert main(["run", "--knowledge", str(start), "--cycles", "200000", "--out", str(again), "--quiet"]) == 2
    assert "could take a Q-value past the limit 1e+12; at most 112590 cycles" in capsys.readouterr().err
    assert not again.exists()
