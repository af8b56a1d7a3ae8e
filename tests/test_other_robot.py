"""``--set knowledge.other_robot=true`` (issue 27, "Bring your own robot"): knowledge learned on one robot runs
on another that its agent can read (the same robot kind, as many pattern bits); the new knowledge records the
robot it ran on. Without the key the refusal is today's, with a hint when the key would help; with it, a robot
the agent cannot read is still refused, exit 2. The key is a permission to load, never a recorded setting."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from robot_files import MINIMAL_ROBOT
from stop_flags import StopAfter
from wisardq.cli import main
from wisardq.errors import SpecError
from wisardq.sim.robot_file import ROBOTS_DIR, load_robot
from wisardq.sweep.spec import load_spec

KEY = "knowledge.other_robot=true"
HINT = "; --set knowledge.other_robot=true runs it on"


@pytest.fixture(scope="module")
def learned(tmp_path_factory) -> dict[str, Path]:
    """my-bot.yaml (the issue's minimal robot, 8 pattern bits), two robots its agent can read (the same file
    with a longer step, and that renamed), and the knowledge learned on my-bot and on the paper's sonar13."""
    d = tmp_path_factory.mktemp("other-robot")
    files = {
        "my-bot": MINIMAL_ROBOT,
        "edited": MINIMAL_ROBOT.replace("step_m: 0.05", "step_m: 0.07"),  # the same name, another digest
        "renamed": MINIMAL_ROBOT.replace("step_m: 0.05", "step_m: 0.07").replace("robot: my-bot", "robot: his-bot"),
        "wide": (ROBOTS_DIR / "sonar13.yaml").read_text().replace("robot: sonar13", "robot: wide-13")
        .replace("step_m: 0.05", "step_m: 0.08"),  # a Table 1 robot of its own
    }  # fmt: skip
    out: dict[str, Path] = {}
    for name, text in files.items():
        out[name] = d / f"{name}.yaml"
        out[name].write_text(text, encoding="utf-8")
    assert main(["run", "--robot", str(out["my-bot"]), "--cycles", "300", "--seed", "5", "--out", str(d / "k-bot"),
                 "--quiet"]) == 0  # fmt: skip
    assert main(["run", "--cycles", "300", "--seed", "5", "--out", str(d / "k-paper"), "--quiet"]) == 0
    out["k-bot"], out["k-paper"] = d / "k-bot" / "knowledge.json", d / "k-paper" / "knowledge.json"
    return out


def run(capsys, out: Path, *args: str) -> tuple[int, str]:
    capsys.readouterr()
    code = main(["run", "--cycles", "200", "--seed", "2", "--out", str(out), "--quiet", *args])
    return code, capsys.readouterr().err


def test_without_the_key_the_refusal_is_todays_with_a_hint_when_the_key_would_help(learned, tmp_path, capsys):
    k, bot, edited = learned["k-bot"], load_robot(learned["my-bot"]), load_robot(learned["edited"])
    code, err = run(capsys, tmp_path / "a", "--robot", str(learned["edited"]), "--knowledge", str(k))
    today = (f"{k}: robot_file.digest: learned on robot 'my-bot' defined as {bot.digest}, but this run's 'my-bot' "
             f"is {edited.digest}: the robot file has changed")  # fmt: skip
    assert code == 2 and f"error: {today}{HINT} 'my-bot' all the same (its 8-bit patterns" in err, err
    code, err = run(capsys, tmp_path / "b", "--robot", str(learned["renamed"]), "--knowledge", str(k))
    assert code == 2 and "robot_file: learned on robot 'my-bot', not on 'his-bot' (the robot of this run): a " \
        f"knowledge file runs on the robot it was learned on{HINT} 'his-bot'" in err, err  # fmt: skip
    # the paper's sonar13 knowledge on a Table 1 robot of its own: one body, 30 bits each
    code, err = run(capsys, tmp_path / "c", "--robot", str(learned["wide"]), "--knowledge", str(learned["k-paper"]))
    assert code == 2 and "learned on robot 'sonar13', not on 'wide-13'" in err and HINT in err, err
    # no hint where the key cannot help: another pattern length, another kind
    for robot, name in (("sonar13-fine", "sonar13-fine"), ("sonar13", "sonar13")):
        code, err = run(capsys, tmp_path / "d", "--robot", robot, "--knowledge", str(k))
        assert code == 2 and f"learned on robot 'my-bot', not on {name!r}" in err and "other_robot" not in err, err
    assert not any(tmp_path.iterdir())  # nothing was written


@pytest.mark.parametrize("robot", ["edited", "renamed"])
def test_with_the_key_the_knowledge_runs_on_the_other_robot_and_records_it(learned, tmp_path, capsys, robot):
    k = learned["k-bot"]
    loaded = json.loads(k.read_text())
    code, err = run(capsys, tmp_path / "a", "--robot", str(learned[robot]), "--knowledge", str(k), "--set", KEY)
    assert code == 0, err
    written = json.loads((tmp_path / "a" / "knowledge.json").read_text())
    target = load_robot(learned[robot])
    assert written["robot_file"] == {"name": target.name, "digest": target.digest} != loaded["robot_file"]
    m = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert m["robot"] == target.name
    assert m["states"] - m["new_states"] == len(loaded["autowisard"]["classes"]) > 0  # it went on from the agent
    assert written["preset"] == loaded["preset"] == "nav"
    # the permission is no setting: neither file records it
    assert written["settings"] == loaded["settings"] and "knowledge.other_robot" not in m["settings"]
    # the new knowledge is the other robot's: it goes on there without the key, and is refused on my-bot
    assert run(capsys, tmp_path / "b", "--robot", str(learned[robot]), "--knowledge",
               str(tmp_path / "a" / "knowledge.json"))[0] == 0  # fmt: skip
    code, err = run(capsys, tmp_path / "c", "--robot", str(learned["my-bot"]), "--knowledge",
                    str(tmp_path / "a" / "knowledge.json"))  # fmt: skip
    assert code == 2 and f"learned on robot {target.name!r}" in err, err
    assert (f"defined as {target.digest}" in err) == (robot == "edited")


def test_with_the_key_paper_knowledge_runs_on_a_table_1_robot_of_its_own(learned, tmp_path, capsys):
    code, err = run(capsys, tmp_path / "a", "--robot", str(learned["wide"]), "--knowledge", str(learned["k-paper"]),
                    "--set", KEY)  # fmt: skip
    assert code == 0, err
    written = json.loads((tmp_path / "a" / "knowledge.json").read_text())
    assert written["robot_file"]["name"] == "wide-13" and written["robot"] == "sonar13"
    m = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert m["config"]["sim"]["step_m"] == 0.08  # the run's body, not the one it learned on
    assert m["states"] - m["new_states"] == len(json.loads(learned["k-paper"].read_text())["autowisard"]["classes"])


@pytest.mark.parametrize(
    ("robot", "message"),
    [
        ("sonar13-fine", "autowisard.config.input_bits: learned on robot 'my-bot' (the general sensor model, 8 "
                         "pattern bits), not on 'sonar13-fine' (the general sensor model, 104 pattern bits)"),
        ("sonar13", "robot: learned on robot 'my-bot' (the general sensor model, 8 pattern bits), not on 'sonar13' "
                    "(the sonar13 body, 30 pattern bits)"),
    ],
    ids=["pattern-length", "kind"],
)
def test_with_the_key_a_robot_the_agent_cannot_read_is_still_refused(learned, tmp_path, capsys, robot, message):
    k = learned["k-bot"]
    code, err = run(capsys, tmp_path / "a", "--robot", robot, "--knowledge", str(k), "--set", KEY)
    assert code == 2 and f"{k}: {message}: knowledge.other_robot=true cannot help" in err, err
    assert "Traceback" not in err and not (tmp_path / "a").exists()


def test_bad_values_and_places_of_the_key_are_exit_2(learned, tmp_path, capsys):
    k = str(learned["k-bot"])
    code, err = run(capsys, tmp_path / "a", "--robot", str(learned["edited"]), "--knowledge", k,
                    "--set", "knowledge.other_robot=maybe")  # fmt: skip
    assert code == 2 and "knowledge.other_robot=maybe: expected true or false" in err, err
    code, err = run(capsys, tmp_path / "b", "--set", KEY)  # no knowledge to load
    assert code == 2 and "knowledge.other_robot permits how a knowledge file loads" in err, err
    code, err = run(capsys, tmp_path / "c", "--robot", str(learned["my-bot"]), "--set", KEY)
    assert code == 2 and "these runs load none" in err, err
    # a knowledge file that records the permission among its settings is refused: no file records it
    data = json.loads(learned["k-bot"].read_text())
    data["settings"]["knowledge.other_robot"] = True
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps(data))
    code, err = run(capsys, tmp_path / "d", "--robot", str(learned["my-bot"]), "--knowledge", str(forged))
    assert code == 2 and f"{forged}: settings: knowledge.other_robot: a permission" in err, err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists() and not (tmp_path / "d").exists()


def test_compare_refuses_the_key(tmp_path, capsys):
    assert main(["compare", "--presets", "paper-sim", "--cycles", "60", "--seeds", "1", "--out",
                 str(tmp_path / "c.md"), "--set", KEY]) == 2  # fmt: skip
    assert "--presets paper-sim: --set knowledge.other_robot=true: refused: knowledge.other_robot permits how" \
        in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_a_sweep_refuses_the_key_naming_it(tmp_path):
    for where, body in (("fixed", {"knowledge.other_robot": True}), ("grid", {"knowledge.other_robot": [True, False]})):
        spec = tmp_path / f"{where}.yaml"
        spec.write_text(yaml.safe_dump({"robot": "sonar13", "worlds": ["env1"], "cycles": 50, "seeds": [1],
                                        where: body}))  # fmt: skip
        with pytest.raises(SpecError) as e:
            load_spec(spec)
        assert f"{where}.knowledge.other_robot: refused: knowledge.other_robot permits how a knowledge file " \
            "loads" in str(e.value), str(e.value)  # fmt: skip


def evaluate(capsys, *args: str) -> tuple[int, str, str]:
    capsys.readouterr()
    code = main(["eval", "--cycles", "40", "--random-starts", "2", *args])
    got = capsys.readouterr()
    return code, got.out, got.err


def test_eval_with_the_key_judges_the_knowledge_on_a_changed_robot_file(learned, capsys):
    k, edited = str(learned["k-bot"]), str(learned["edited"])
    code, _, err = evaluate(capsys, "--knowledge", k, "--robot", edited)
    assert code == 2 and f"the robot file has changed (--robot {edited}){HINT} 'my-bot'" in err, err
    code, out, err = evaluate(capsys, "--knowledge", k, "--robot", edited, "--set", KEY, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["robot"] == "my-bot" and doc["states"] == len(json.loads(learned["k-bot"].read_text())["autowisard"]
                                                                ["classes"])  # fmt: skip
    assert doc["total_cycles"] == 40 * doc["starts"]
    code, out, err = evaluate(capsys, "--knowledge", k, "--robot", str(learned["renamed"]), "--set", KEY, "--json")
    assert code == 0 and json.loads(out)["robot"] == "his-bot", err
    code, _, err = evaluate(capsys, "--knowledge", k, "--robot", "sonar13-fine", "--set", KEY)
    assert code == 2 and "(the general sensor model, 104 pattern bits) (--robot sonar13-fine): " \
        "knowledge.other_robot=true cannot help" in err, err  # fmt: skip


def test_eval_takes_only_the_permission(learned, capsys):
    k = str(learned["k-bot"])
    code, out, err = evaluate(capsys, "--knowledge", k, "--set", "qlearning.epsilon=0")
    assert code == 2 and out == "" and "--set qlearning.epsilon=0.0: refused: wisardq eval takes only " \
        "knowledge.other_robot" in err, err  # fmt: skip
    code, _, err = evaluate(capsys, "--knowledge", k, "--set", "knowledge.other_robot=maybe")
    assert code == 2 and "knowledge.other_robot=maybe: expected true or false" in err, err
    code, _, err = evaluate(capsys, "--knowledge", k, "--set", "knowledge.other_robt=true")
    assert code == 2 and "did you mean 'knowledge.other_robot'" in err, err


def test_view_with_the_key_runs_the_knowledge_on_the_other_robot(learned, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    k, edited, png = str(learned["k-bot"]), str(learned["edited"]), str(tmp_path / "v.png")
    capsys.readouterr()
    assert main(["view", "--robot", edited, "--knowledge", k, "--cycles", "5", "--screenshot", png]) == 2
    assert HINT in capsys.readouterr().err
    assert main(["view", "--robot", edited, "--knowledge", k, "--set", KEY, "--cycles", "5", "--screenshot",
                 png]) == 0  # fmt: skip
    assert "cycles 5" in capsys.readouterr().out and Path(png).read_bytes()[:4] == b"\x89PNG"


def test_a_stopped_run_on_the_other_robot_resumes_exactly(learned, tmp_path):
    """The checkpoint's knowledge is the run's robot's (the permission is not in its settings): --resume needs
    no key and finishes the run as if it had never stopped."""
    from wisardq.output.single_run import RunRequest, resume_folder, run_to_folder

    args = {"robot": str(learned["renamed"]), "knowledge": learned["k-bot"], "settings": (KEY,), "cycles": 300,
            "seed": 3}  # fmt: skip
    assert run_to_folder(RunRequest(**args, out=tmp_path / "whole")).status == "finished"
    cut = RunRequest(**args, out=tmp_path / "cut", checkpoint_every=100)
    assert run_to_folder(cut, StopAfter(1)).status == "stopped"
    assert resume_folder(tmp_path / "cut").status == "finished"
    assert (tmp_path / "cut" / "knowledge.json").read_bytes() == (tmp_path / "whole" / "knowledge.json").read_bytes()
