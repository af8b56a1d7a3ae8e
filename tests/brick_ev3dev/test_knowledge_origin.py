"""The knowledge file's "preset" and "settings" (what it was learned with): the brick reads and keeps them."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import pytest

from wisardq import knowledge
from wisardq.loop.session import resolve_world, simulate

from .conftest import assert_both_refuse

SETTINGS = {"qlearning.alpha": 0.2, "autowisard.theta": None, "autowisard.partial": False, "autowisard.score": "fired"}


@pytest.fixture(scope="module")
def learned() -> object:
    return simulate(resolve_world("ev3-arena"), "ev3", 60, 3, preset_name="paper-ev3").agent


def test_the_brick_loads_and_writes_back_preset_and_settings(brick: ModuleType, tmp_path: Path, learned):
    path = tmp_path / "k.json"
    knowledge.save(path, learned, preset="paper-ev3", settings=SETTINGS)
    b = brick.load(str(path))
    assert b.n_states == learned.n_states > 1
    assert b.origin == {"preset": "paper-ev3", "settings": SETTINGS}
    assert brick.dumps(brick.to_dict(b)) == path.read_text()  # byte for byte, the keys carried
    back = tmp_path / "back.json"
    brick.save(str(back), b)
    assert knowledge.load_with_origin(back)[1:] == ("paper-ev3", SETTINGS)


def test_the_brick_still_reads_files_without_them(brick: ModuleType, tmp_path: Path, learned):
    path = tmp_path / "k.json"
    knowledge.save(path, learned)
    b = brick.load(str(path))
    assert b.origin == {}
    assert "preset" not in brick.to_dict(b) and "settings" not in brick.to_dict(b)
    assert brick.dumps(brick.to_dict(b)) == path.read_text()


@pytest.mark.parametrize(
    ("patch", "said"),
    [
        ({"preset": 7}, "preset: expected a preset name (a non-empty string), got 7"),
        ({"preset": None}, "preset: expected a preset name"),
        ({"settings": "alpha=1"}, "settings: expected an object of SECTION.FIELD: value, got 'str'"),
        ({"settings": {"alpha": 1}}, "settings: expected SECTION.FIELD keys such as qlearning.alpha, got 'alpha'"),
        ({"settings": {"qlearning.alpha": {"x": 1}}}, "settings.qlearning.alpha: expected null, true, false, a"),
        ({"presets": "paper-ev3"}, "unknown: presets"),
    ],
)
def test_bad_preset_or_settings_are_refused_by_both(brick: ModuleType, tmp_path: Path, learned, patch, said):
    path = tmp_path / "k.json"
    path.write_text(json.dumps(knowledge.to_dict(learned, "paper-ev3", {}) | patch))
    assert_both_refuse(brick, path, said)


def test_a_run_file_continues_on_the_brick_and_comes_back_with_them(brick: ModuleType, tmp_path: Path):
    from wisardq.cli import main

    run = tmp_path / "run"
    assert main(["run", "--robot", "ev3", "--cycles", "60", "--set", "qlearning.epsilon=0.05", "--out", str(run),
                 "--quiet"]) == 0  # fmt: skip
    b = brick.load(str(run / "knowledge.json"))
    b.start(brick.encode_ev3(80.0, False, False))
    for i in range(20):
        a = b.act()
        b.feedback(a, i % 7 == 0, brick.encode_ev3(20.0 + i, i % 7 == 0, False))
    out = tmp_path / "brick.json"
    brick.save(str(out), b)
    agent, name, setting = knowledge.load_with_origin(out, robot="ev3")
    assert (name, setting) == ("paper-ev3", {"qlearning.epsilon": 0.05})
    assert agent.config.qlearning.epsilon == 0.05


def test_an_ev3_robot_file_runs_on_the_brick_which_keeps_its_identity(brick: ModuleType, tmp_path: Path):
    # issue 27: the bricks run the EV3 robot files they can drive (Table 4: ultrasonic and two bumpers)
    from wisardq.cli import main
    from wisardq.sim.robot_file import robot_text

    robot = tmp_path / "slow-ev3.yaml"
    robot.write_text(robot_text("ev3").replace("robot: ev3", "robot: slow-ev3").replace("step_m: 0.03", "step_m: 0.02"))
    run = tmp_path / "run"
    assert main(["run", "--robot", str(robot), "--cycles", "60", "--out", str(run), "--quiet"]) == 0
    path = run / "knowledge.json"
    recorded = json.loads(path.read_text())["robot_file"]
    assert recorded["name"] == "slow-ev3"
    b = brick.load(str(path))
    assert b.origin["robot_file"] == recorded
    assert brick.dumps(brick.to_dict(b)) == path.read_text()  # written back byte for byte


@pytest.mark.parametrize(
    ("patch", "said"),
    [
        ({"robot_file": "slow-ev3"}, "robot_file: expected an object"),
        ({"robot_file": {"name": "slow-ev3"}}, "robot_file"),
        ({"robot_file": {"name": "", "digest": "x"}}, "robot_file.name: expected a non-empty string"),
    ],
)
def test_a_bad_robot_file_identity_is_refused_by_the_brick(brick: ModuleType, tmp_path: Path, learned, patch, said):
    path = tmp_path / "k.json"
    path.write_text(json.dumps(knowledge.to_dict(learned, "paper-ev3", {}) | patch))
    with pytest.raises(brick.KnowledgeError) as e:
        brick.load(str(path))
    assert said in str(e.value)


def test_knowledge_of_a_robot_file_on_the_general_sensor_model_is_refused_by_the_brick(brick: ModuleType,
                                                                                      tmp_path: Path):  # fmt: skip
    from wisardq.cli import main

    run = tmp_path / "run"
    assert main(["run", "--robot", "sonar13-fine", "--preset", "nav-fine", "--cycles", "30", "--out", str(run),
                 "--quiet"]) == 0  # fmt: skip
    with pytest.raises(brick.KnowledgeError) as e:
        brick.load(str(run / "knowledge.json"))
    assert "robot" in str(e.value) and "file" in str(e.value)
