"""``wisardq eval`` (issue 26, item 2): learned knowledge run greedily with learning frozen, from the
world's start and random free starts. Learned knowledge must do better than untrained knowledge on
the same starts, nothing the agent holds may change, and bad input exits 2 with one clear line."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.cli.program import main
from wisardq.config.presets import preset
from wisardq.loop.evaluate import evaluate, evaluate_learned, start_poses
from wisardq.loop.session import load_learned, resolve_world
from wisardq.output.single_run import RunRequest, run_to_folder

KEYS = {"hit_rate", "forward_share", "coverage", "unseen_share", "cycles", "starts", "total_cycles", "hits",
        "forward_moves", "unseen", "knowledge", "world", "robot", "preset", "pairing", "reward", "states", "seed",
        "policy", "learning", "per_start"}  # fmt: skip


@pytest.fixture(scope="module")
def nav(tmp_path_factory) -> dict[str, Path]:
    """nav knowledge after 5,000 cycles, after 100, and before any cycle (no state at all)."""
    d = tmp_path_factory.mktemp("nav")
    out = {}
    for name, cycles in (("learned", 5000), ("barely", 100)):
        run_to_folder(RunRequest(preset="nav", cycles=cycles, seed=1, out=d / name))
        out[name] = d / name / "knowledge.json"
    out["fresh"] = d / "fresh.json"
    knowledge.save(out["fresh"], SelfLearningAgent(preset("nav").with_seed(1)), preset="nav", settings={})
    return out


def cli_json(capsys, *args: str) -> dict:
    capsys.readouterr()
    assert main(["eval", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_learned_knowledge_hits_less_than_untrained_knowledge_on_the_same_starts(nav):
    ev = {k: evaluate(p, cycles=400, random_starts=8, seed=2) for k, p in nav.items()}
    poses = {k: [s.pose for s in e.starts] for k, e in ev.items()}
    assert poses["learned"] == poses["barely"] == poses["fresh"]  # the same body, the same starts
    assert ev["learned"].hit_rate < 0.6 * ev["barely"].hit_rate, {k: e.hit_rate for k, e in ev.items()}
    assert ev["learned"].hit_rate < 0.6 * ev["fresh"].hit_rate
    assert ev["learned"].forward_share > ev["barely"].forward_share
    assert ev["learned"].unseen_share < ev["barely"].unseen_share
    # no state at all: every reading is unseen and the robot only goes forward (hits or moves)
    fresh = ev["fresh"]
    assert fresh.unseen_share == 1.0 and fresh.hit_rate + fresh.forward_share == 1.0 and fresh.states == 0


def test_eval_changes_neither_the_file_nor_anything_the_agent_holds(nav, capsys):
    path = nav["learned"]
    before_bytes, before_mtime = path.read_bytes(), path.stat().st_mtime_ns
    learned = load_learned(path)
    agent = learned.agent
    held = (knowledge.to_dict(agent), agent.q.steps, agent.q.rng.get_state(), agent.states.rng.get_state(),
            agent.events.copy(), agent.last_spin, agent.state, copy.deepcopy(agent.q.table))  # fmt: skip
    evaluate_learned(learned, str(path), cycles=300, random_starts=3)
    after = (knowledge.to_dict(agent), agent.q.steps, agent.q.rng.get_state(), agent.states.rng.get_state(),
             agent.events.copy(), agent.last_spin, agent.state, agent.q.table)  # fmt: skip
    for b, a in zip(held, after, strict=True):
        assert np.array_equal(b, a) if isinstance(b, np.ndarray) else b == a
    cli_json(capsys, "--knowledge", str(path), "--cycles", "100")
    assert path.read_bytes() == before_bytes and path.stat().st_mtime_ns == before_mtime


def test_json_has_the_measures_in_their_ranges(nav, capsys):
    doc = cli_json(capsys, "--knowledge", str(nav["learned"]), "--cycles", "120", "--random-starts", "4",
                   "--seed", "9")  # fmt: skip
    assert doc.keys() == KEYS
    for k in ("hit_rate", "forward_share", "coverage", "unseen_share"):
        assert 0.0 <= doc[k] <= 1.0, k
    assert doc["hit_rate"] + doc["forward_share"] <= 1.0
    assert doc["cycles"] == 120 and doc["starts"] == 5 and doc["total_cycles"] == 600
    assert [s["kind"] for s in doc["per_start"]] == ["world"] + ["random"] * 4
    assert doc["per_start"][0]["pose"] == [0.6, 0.6, 45.0]  # env1's start
    assert doc["hits"] == sum(s["hits"] for s in doc["per_start"]) == round(doc["hit_rate"] * 600)
    assert doc["coverage"] == pytest.approx(np.mean([s["coverage"] for s in doc["per_start"]]))
    assert (doc["world"], doc["robot"], doc["preset"], doc["pairing"], doc["reward"]) == (
        "env1", "sonar13", "nav", "autowisard + q", "table")
    assert doc["states"] == len(json.loads(nav["learned"].read_text())["qlearning"]["table"])
    again = cli_json(capsys, "--knowledge", str(nav["learned"]), "--cycles", "120", "--random-starts", "4",
                     "--seed", "9")  # fmt: skip
    assert again == doc  # deterministic
    other = cli_json(capsys, "--knowledge", str(nav["learned"]), "--cycles", "120", "--random-starts", "4")
    assert other["per_start"][1]["pose"] != doc["per_start"][1]["pose"]  # the seed draws the random starts


def test_the_summary_names_what_ran(nav, capsys):
    capsys.readouterr()
    assert main(["eval", "--knowledge", str(nav["learned"]), "--cycles", "50", "--random-starts", "1"]) == 0
    out = capsys.readouterr().out
    for text in ("sonar13 / nav", "autowisard + q / table", "env1: its start and 1 random free poses, 50 cycles",
                 "greedy (epsilon 0), learning frozen", "hits (rate)", "coverage", "unseen readings"):  # fmt: skip
        assert text in out, text


def test_random_starts_are_free_and_drawn_from_the_seed():
    world = resolve_world("env2")
    a = start_poses(world, 0.15, 20, 4)
    assert a == start_poses(world, 0.15, 20, 4) and a[0] == (world.start, "world")
    assert all(world.is_free(p[0], p[1], 0.15) for p, _ in a)
    assert len({p for p, _ in a}) == 21


WORLD_WITHOUT_START = "size: [3.0, 2.0]\ncircles:\n  - {center: [1.5, 1.0], radius: 0.3}\n"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--knowledge", "{tmp}/missing.json"], "missing.json: no such"),
        (["--knowledge", "{tmp}/bad.json"], "bad.json: "),
        (["--knowledge", "{learned}", "--world", "nowhere"], "nowhere"),
        (["--knowledge", "{learned}", "--world", "{tmp}/open.yaml", "--random-starts", "0"],
         "has no start pose: give --random-starts M (at least 1)"),
        (["--knowledge", "{learned}", "--robot", "ev3"], "knowledge.json: robot: expected 'ev3'"),
        (["--knowledge", "{learned}", "--robot", "sonar13-fine"], "not on 'sonar13-fine'"),
        (["--knowledge", "{learned}", "--robot", "{tmp}/none.yaml"], "unknown robot"),
        (["--knowledge", "{learned}", "--cycles", "0"], "--cycles: expected a positive integer, got 0"),
        (["--knowledge", "{learned}", "--random-starts", "-1"], "--random-starts: expected a number of starts in"),
        (["--knowledge", "{learned}", "--seed", "x"], "--seed: expected an integer seed"),
        (["--knowledge", "{learned}", "--learning", "later"], "--learning: invalid choice: 'later'"),
        ([], "the following arguments are required: --knowledge"),
    ],
)
def test_bad_input_exits_2_with_one_clear_line(nav, tmp_path, capsys, args, message):
    (tmp_path / "bad.json").write_text('{"format": "wisardq-knowledge"')
    (tmp_path / "open.yaml").write_text(WORLD_WITHOUT_START)
    argv = [a.format(tmp=tmp_path, learned=nav["learned"]) for a in args]
    capsys.readouterr()
    try:
        code = main(["eval", *argv])
    except SystemExit as e:  # argparse
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and message in err, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith(("wisardq eval: error: ", "wisardq: error: unrecognized")), last


def test_a_world_without_a_start_evaluates_from_random_starts(nav, tmp_path):
    (tmp_path / "open.yaml").write_text(WORLD_WITHOUT_START)
    ev = evaluate(nav["learned"], world=str(tmp_path / "open.yaml"), cycles=50, random_starts=2)
    assert [s.kind for s in ev.starts] == ["random", "random"] and ev.total_cycles == 100


def test_a_greedy_run_asked_of_run_is_pointed_to_eval(nav, tmp_path, capsys):
    """The issue's first try, ``run --knowledge K --set qlearning.epsilon=0``, stays refused (a run keeps the
    agent's configuration) and its message names the command that does run the policy greedily."""
    capsys.readouterr()
    code = main(["run", "--knowledge", str(nav["learned"]), "--set", "qlearning.epsilon=0",
                 "--out", str(tmp_path / "r")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and f"wisardq eval --knowledge {nav['learned']}" in err, err
    assert not (tmp_path / "r").exists()


def test_learning_on_breaks_the_loops_a_frozen_policy_repeats_and_leaves_the_file_and_agent_as_they_were(nav):
    # issue 25: frozen, a blocked forward leaves the reading as it was and the greedy policy repeats it;
    # learning on, the hit lowers that forward's value. The same starts, the same knowledge.
    path = nav["learned"]
    before = path.read_bytes()
    learned = load_learned(path)
    held = knowledge.to_dict(learned.agent)
    frozen = evaluate_learned(learned, str(path), world="env2", cycles=1500, random_starts=6, seed=4)
    on = evaluate_learned(learned, str(path), world="env2", cycles=1500, random_starts=6, seed=4, learning="on")
    assert [s.pose for s in on.starts] == [s.pose for s in frozen.starts]
    assert on.hit_rate < 0.5 * frozen.hit_rate, (on.hit_rate, frozen.hit_rate)
    assert on.to_dict()["policy"] == "greedy (epsilon 0), learning on" and on.learning == "on"
    assert knowledge.to_dict(learned.agent) == held and path.read_bytes() == before  # each start learned on a copy
    again = evaluate_learned(learned, str(path), world="env2", cycles=1500, random_starts=6, seed=4, learning="on")
    assert again.to_dict() == on.to_dict()  # deterministic
