"""Every knowledge file ``wisardq run`` writes loads back (issue 26): for every state maker x learner x
reward x robot, the file of a run is the agent the run held, ``knowledge.load``, ``run --knowledge``,
``view --knowledge`` and ``eval --knowledge`` take it, a run from it continues exactly as the agent would have in memory
(and learns), and ``export`` ships it to a brick or refuses it with the brick's own message."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from wisardq import knowledge
from wisardq.cli.program import main
from wisardq.config import settings as S
from wisardq.config.presets import DEFAULT_PRESET, PRESETS, ROBOTS
from wisardq.loop.evaluate import evaluate
from wisardq.loop.live import LiveRun
from wisardq.loop.session import DEFAULT_WORLD, begin_run, make_robot, resolve_world, simulate
from wisardq.output.single_run import RunRequest, run_to_folder
from wisardq.rl.intrinsic import REWARD_MODES
from wisardq.rl.learners import LEARNERS
from wisardq.wnn.state_makers import STATE_MAKERS

GRID = list(itertools.product(STATE_MAKERS, LEARNERS, REWARD_MODES, ROBOTS))
FIRST, THEN = 150, 100  # cycles of the run that writes the file, and of the run that continues it
ORIGIN = ("preset", "settings")


def without_origin(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k not in ORIGIN}


@pytest.mark.parametrize(("maker", "learner", "reward", "robot"), GRID, ids=["-".join(g) for g in GRID])
def test_every_file_wisardq_run_writes_loads_back_and_continues(maker, learner, reward, robot, tmp_path, capsys):
    items = (f"state_maker={maker}", f"learner={learner}")
    run_to_folder(RunRequest(robot=robot, cycles=FIRST, seed=3, settings=items, reward=reward, out=tmp_path / "a"))
    path = tmp_path / "a" / "knowledge.json"
    written = path.read_bytes()
    doc = json.loads(written)
    assert doc["preset"] == DEFAULT_PRESET[robot]
    assert doc["settings"] == {"reward": reward, "state_maker": maker, "learner": learner}

    # knowledge.load takes it, and the file is the agent the run held: the same run in memory
    agent, preset, setting = knowledge.load_with_origin(path, robot=robot)
    assert knowledge.to_dict(agent, preset, setting) == doc
    world = resolve_world(DEFAULT_WORLD[robot])
    config = S.agent_config(PRESETS[preset], S.parse_assignments([f"reward={reward}", *items], robot))
    held = simulate(world, robot, FIRST, 3, preset_name=preset, config=config).agent
    assert knowledge.to_dict(held) == without_origin(doc)

    # run --knowledge continues it exactly as the agent in memory would go on (it never left memory)
    run_to_folder(RunRequest(robot=robot, cycles=THEN, seed=5, knowledge=path, out=tmp_path / "b"))
    after = json.loads((tmp_path / "b" / "knowledge.json").read_text())
    assert {k: after[k] for k in ORIGIN} == {k: doc[k] for k in ORIGIN}
    begin_run(held)
    held.run(make_robot(world, robot, 5, None, preset), THEN)
    assert knowledge.to_dict(held) == without_origin(after)
    assert after["qlearning"]["table"] != doc["qlearning"]["table"]  # it went on learning

    # view --knowledge takes it (the model of the live window, a few cycles)
    live = LiveRun(world, robot, 7, knowledge_in=path, cycles=5)
    while live.step() is not None:
        pass
    assert live.done == 5

    # eval --knowledge runs it greedily, learning frozen
    ev = evaluate(path, cycles=40, random_starts=1, seed=1)
    assert (ev.robot, ev.pairing, ev.reward, ev.states) == (robot, f"{maker} + {learner}", reward, agent.n_states)
    assert ev.total_cycles == 80 and 0 <= ev.unseen_share <= 1 and ev.hit_rate + ev.forward_share <= 1

    # export ships the paper's pairing to a brick, and refuses every other file with the brick's own words
    capsys.readouterr()
    code = main(["export", "--brick", "ev3dev", "--knowledge", str(path), str(tmp_path / "brick")])
    err = capsys.readouterr().err
    if robot != "ev3":
        assert code == 2 and f"{path}: robot: expected 'ev3'" in err
    elif (maker, learner, reward) == ("autowisard", "q", "table"):
        assert code == 0, err
        shipped = tmp_path / "brick" / "knowledge.json"
        assert shipped.read_bytes() == written and knowledge.brick_refusal(shipped) is None
    else:
        first_key = next(k for k, v in (("reward", reward != "table"), ("state_maker", maker != "autowisard"),
                                        ("learner", learner != "q")) if v)  # fmt: skip
        assert code == 2 and f"--brick ev3dev: {path}: {first_key}: " in err and "is not run on this brick" in err
        assert not (tmp_path / "brick").exists()
    assert path.read_bytes() == written  # nothing read it for writing


def test_settings_keys_without_a_section_are_the_settings_tables():
    assert set(knowledge.SETTINGS_TOP_LEVEL) == set(S.TOP_LEVEL)


def test_a_key_without_a_section_that_is_not_a_setting_is_still_refused(tmp_path):
    agent = knowledge.load(_paper_file(tmp_path))
    doc = knowledge.to_dict(agent, "paper-sim", {"learner": "q", "alpha": 0.2})
    with pytest.raises(knowledge.KnowledgeError) as e:
        knowledge.from_dict(doc)
    assert "settings: expected SECTION.FIELD keys such as qlearning.alpha, got 'alpha'" in str(e.value)


def _paper_file(tmp_path: Path) -> Path:
    run_to_folder(RunRequest(cycles=20, out=tmp_path / "p"))
    return tmp_path / "p" / "knowledge.json"
