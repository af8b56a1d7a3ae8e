"""``wisardq eval`` of knowledge learned on a robot file on the general sensor model (issue 27): a built-in
robot file is found by the name the knowledge records, a user's is given with ``--robot FILE.yaml``, and
another robot is refused by name and digest. The body is the file's FileRobot, its sensor noise seeded from
--seed; learning stays frozen, and learned knowledge does better than barely learned knowledge."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from robot_files import MINIMAL_ROBOT
from wisardq import knowledge
from wisardq.cli.program import main
from wisardq.loop.evaluate import eval_body, evaluate, evaluate_learned
from wisardq.loop.session import load_learned, resolve_world
from wisardq.output.single_run import RunRequest, run_to_folder
from wisardq.sim.file_robot import FileRobot
from wisardq.sim.robot_file import ROBOTS_DIR, load_robot

MY_BOT = MINIMAL_ROBOT
LEARNED, BARELY = 3000, 1  # cycles of the knowledge judged


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """Knowledge of ``wisardq run --preset nav`` on sonar13-fine and on my-bot.yaml, after 3,000 cycles and after 1."""
    d = tmp_path_factory.mktemp("eval-file")
    bot = d / "my-bot.yaml"
    bot.write_text(MY_BOT, encoding="utf-8")
    out: dict[str, Path] = {"my-bot.yaml": bot}
    for robot, label in (("sonar13-fine", "fine"), (str(bot), "mybot")):
        for cycles in (LEARNED, BARELY):
            run_to_folder(RunRequest(robot=robot, preset="nav", cycles=cycles, seed=1, out=d / f"{label}-{cycles}"))
            out[f"{label}-{cycles}"] = d / f"{label}-{cycles}" / "knowledge.json"
    return out


def cli(capsys, *args: str) -> tuple[int, str, str]:
    capsys.readouterr()
    try:
        code = main(["eval", *args])
    except SystemExit as e:  # argparse
        code = int(e.code or 0)
    got = capsys.readouterr()
    return code, got.out, got.err


def cli_json(capsys, *args: str) -> dict:
    code, out, err = cli(capsys, *args, "--json")
    assert code == 0, err
    return json.loads(out)


def test_a_builtin_robot_file_is_found_by_name_and_eval_is_deterministic(runs, capsys):
    args = ("--knowledge", str(runs[f"fine-{LEARNED}"]), "--cycles", "150", "--random-starts", "3", "--seed", "4")
    doc = cli_json(capsys, *args)
    assert (doc["robot"], doc["world"], doc["preset"], doc["starts"], doc["cycles"]) == (
        "sonar13-fine", "env1", "nav", 4, 150)  # fmt: skip
    assert doc["states"] == len(json.loads(runs[f"fine-{LEARNED}"].read_text())["qlearning"]["table"])
    assert 0 <= doc["hit_rate"] + doc["forward_share"] <= 1 and 0 <= doc["unseen_share"] <= 1
    assert cli_json(capsys, *args) == doc  # the same figures twice
    other = cli_json(capsys, *args[:-1], "5")
    assert {k: v for k, v in other.items() if k != "seed"} != {k: v for k, v in doc.items() if k != "seed"}
    assert [s["pose"] for s in other["per_start"][1:]] != [s["pose"] for s in doc["per_start"][1:]]
    assert other["per_start"][0]["pose"] == doc["per_start"][0]["pose"] == [0.6, 0.6, 45.0]  # env1's start
    # the same robot given by name is the same evaluation
    assert cli_json(capsys, *args, "--robot", "sonar13-fine") == doc


def test_the_noise_is_seeded_from_the_eval_seed(runs):
    learned = load_learned(runs[f"fine-{LEARNED}"])
    world = resolve_world("env1")
    fine = load_robot("sonar13-fine")

    def readings(seed: int) -> np.ndarray:
        body = eval_body(world, learned, fine, seed)
        assert isinstance(body, FileRobot) and body.radius_m == fine.radius_m
        body.reset((1.0, 1.0, 0.0))
        return np.array([body.sense().values for _ in range(20)])

    a = readings(3)
    assert np.array_equal(a, readings(3))  # deterministic
    assert not np.array_equal(a, readings(4))  # and another seed hears other noise


def test_learned_knowledge_does_better_than_barely_learned_knowledge_on_the_same_starts(runs):
    for label, robot in (("fine", None), ("mybot", runs["my-bot.yaml"])):
        ev = {c: evaluate(runs[f"{label}-{c}"], cycles=300, random_starts=6, seed=2, robot=robot)
              for c in (LEARNED, BARELY)}  # fmt: skip
        learned, barely = ev[LEARNED], ev[BARELY]
        assert [s.pose for s in learned.starts] == [s.pose for s in barely.starts]  # the same body, the same starts
        figures = {c: (e.states, e.hit_rate, e.forward_share, e.unseen_share) for c, e in ev.items()}
        assert learned.hit_rate < 0.6 * barely.hit_rate, (label, figures)
        assert learned.unseen_share < barely.unseen_share, (label, figures)
        if label == "mybot":
            # sonar13-fine under nav learns to spin rather than drive (docs/robots.md, "What sonar13-fine does
            # under nav"); my-bot learns to drive: more forward moves as well as fewer hits
            assert learned.forward_share > barely.forward_share, (label, figures)


def test_eval_of_a_robot_file_changes_nothing_the_agent_holds(runs, capsys):
    path = runs[f"fine-{LEARNED}"]
    before_bytes, before_mtime = path.read_bytes(), path.stat().st_mtime_ns
    learned = load_learned(path)
    agent = learned.agent

    def held(a) -> tuple:
        return (knowledge.to_dict(a), a.q.steps, a.q.rng.get_state(), a.states.rng.get_state(), a.events.copy(),
                a.last_spin, a.state, copy.deepcopy(a.q.table))  # fmt: skip

    before = held(agent)
    ev = evaluate_learned(learned, str(path), cycles=300, random_starts=3, robot_def=load_robot("sonar13-fine"))
    assert ev.robot == "sonar13-fine" and ev.total_cycles == 1200
    for b, a in zip(before, held(agent), strict=True):
        assert np.array_equal(b, a) if isinstance(b, np.ndarray) else b == a
    cli_json(capsys, "--knowledge", str(path), "--cycles", "100")
    assert path.read_bytes() == before_bytes and path.stat().st_mtime_ns == before_mtime


def test_a_users_robot_file_is_given_with_robot(runs, capsys):
    path, bot = runs[f"mybot-{LEARNED}"], runs["my-bot.yaml"]
    doc = cli_json(capsys, "--knowledge", str(path), "--robot", str(bot), "--cycles", "100", "--random-starts", "2")
    assert (doc["robot"], doc["world"], doc["total_cycles"]) == ("my-bot", "env1", 300)
    # without --robot: exit 2, saying to pass it
    code, out, err = cli(capsys, "--knowledge", str(path), "--cycles", "100")
    assert code == 2 and out == "" and "Traceback" not in err, err
    assert f"{path}: learned on robot 'my-bot'" in err and "pass --robot FILE" in err, err


def test_the_default_world_and_cycles_of_a_robot_file(runs):
    ev = evaluate(runs[f"mybot-{BARELY}"], random_starts=0, robot=runs["my-bot.yaml"])
    assert (ev.world, ev.cycles, [s.kind for s in ev.starts]) == ("env1", 500, ["world"])


def edited(tmp_path: Path, text: str, name: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("robot", "message"),
    [
        # the same name, another definition: another digest
        (
            lambda tmp: edited(tmp, MY_BOT.replace("levels: 4", "levels: 3"), "my-bot.yaml"),
            "robot_file.digest: learned on robot 'my-bot' defined as sha256:",
        ),
        (
            lambda tmp: edited(tmp, MY_BOT.replace("robot: my-bot", "robot: other-bot"), "other.yaml"),
            "robot_file: learned on robot 'my-bot', not on 'other-bot'",
        ),
        (lambda tmp: "sonar13-fine", "robot_file: learned on robot 'my-bot', not on 'sonar13-fine'"),
        (lambda tmp: "sonar13", "robot_file: learned on robot 'my-bot', not on 'sonar13'"),
        (lambda tmp: str(tmp / "nowhere.yaml"), "nowhere.yaml"),
        (lambda tmp: edited(tmp, "robot: [", "broken.yaml"), "broken.yaml"),
    ],
    ids=["digest", "name", "builtin-file", "paper", "missing", "broken"],
)
def test_another_robot_is_refused_with_exit_2(runs, tmp_path, capsys, robot, message):
    path = runs[f"mybot-{LEARNED}"]
    given = str(robot(tmp_path))
    code, out, err = cli(capsys, "--knowledge", str(path), "--robot", given, "--cycles", "50")
    assert code == 2 and out == "" and message in err, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("wisardq eval: error: "), err
    if message.startswith("robot_file"):
        assert str(path) in err and f"(--robot {given})" in err  # the knowledge file and the robot file given


def test_paper_knowledge_on_a_robot_file_is_refused(runs, capsys):
    paper = runs[f"fine-{LEARNED}"].parent.parent / "paper"
    run_to_folder(RunRequest(cycles=20, seed=1, out=paper))
    code, _, err = cli(capsys, "--knowledge", str(paper / "knowledge.json"), "--robot", "sonar13-fine")
    assert code == 2 and "learned on robot 'sonar13', not on 'sonar13-fine'" in err and "Traceback" not in err
    assert cli_json(capsys, "--knowledge", str(paper / "knowledge.json"), "--robot", "sonar13", "--cycles",
                    "30")["robot"] == "sonar13"  # fmt: skip


def test_a_user_file_named_as_a_builtin_is_not_taken_for_it(runs, tmp_path, capsys):
    """Knowledge learned on an edited copy of sonar13-fine (its name, another digest): the built-in of that name
    is not the robot it learned on, and the message says to give the file."""
    bot = edited(tmp_path, (ROBOTS_DIR / "sonar13-fine.yaml").read_text().replace("levels: 8", "levels: 7"), "f.yaml")
    run_to_folder(RunRequest(robot=str(bot), preset="nav", cycles=30, seed=1, out=tmp_path / "copy"))
    k = tmp_path / "copy" / "knowledge.json"
    code, _, err = cli(capsys, "--knowledge", str(k), "--cycles", "30")
    assert code == 2 and "robot_file.digest" in err and "(the built-in 'sonar13-fine')" in err, err
    assert "pass --robot FILE" in err and "Traceback" not in err
    assert cli_json(capsys, "--knowledge", str(k), "--robot", str(bot), "--cycles", "30")["robot"] == "sonar13-fine"
