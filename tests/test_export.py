"""Sim to brick and back: an exported controller continues the simulator's knowledge, and its
knowledge loads back into wisardq."""

import json
import subprocess
import sys

import numpy as np

from wisardq import knowledge
from wisardq.bridge import RobotServer
from wisardq.cli import main
from wisardq.files import manifest
from wisardq.files.manifest import NAME as MANIFEST
from wisardq.sim.robot import SimRobot


def test_export_ev3dev_round_trip(tmp_path):
    assert main(["run", "--robot", "ev3", "--world", "ev3-arena", "--seed", "3", "--out", str(tmp_path / "sim"),
                 "--quiet"]) == 0  # fmt: skip
    learned = tmp_path / "sim" / "knowledge.json"
    out = tmp_path / "brick"
    assert main(["export", "--brick", "ev3dev", str(out), "--knowledge", str(learned)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "README.txt", "knowledge.json", "wisardq_brick.py"]
    assert manifest.read(out) == {"README.txt", "knowledge.json", "wisardq_brick.py"}  # what export wrote
    assert json.loads((out / "knowledge.json").read_text()) == json.loads(learned.read_text())

    before = knowledge.load(out / "knowledge.json")
    with RobotServer(SimRobot("ev3-arena", "ev3", seed=9)) as server:
        host, port = server.address
        p = subprocess.run(
            [sys.executable, str(out / "wisardq_brick.py"), "--sim", f"{host}:{port}", "--cycles", "120",
             "--knowledge-in", str(out / "knowledge.json"), "--knowledge-out", str(tmp_path / "back.json"), "--quiet"],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    assert p.returncode == 0, p.stderr
    back = knowledge.load(tmp_path / "back.json", robot="ev3")
    assert back.n_states >= before.n_states  # the brick kept what the simulator learned ...
    assert not np.array_equal(back.q.q_values()[: before.n_states], before.q.q_values())  # ... and learned more
    assert main(["run", "--robot", "ev3", "--world", "ev3-arena", "--knowledge", str(tmp_path / "back.json"),
                 "--out", str(tmp_path / "again"), "--quiet"]) == 0  # fmt: skip


def test_export_refuses_to_overwrite_and_checks_the_robot(tmp_path, capsys):
    out = tmp_path / "brick"
    assert main(["export", "--brick", "ev3dev", str(out), "--seed", "5"]) == 0
    assert main(["export", "--brick", "ev3dev", str(out)]) == 2
    assert "already there" in capsys.readouterr().err
    assert main(["run", "--out", str(tmp_path / "sonar"), "--quiet", "--cycles", "50"]) == 0
    assert main(["export", "--brick", "ev3dev", str(tmp_path / "b2"), "--knowledge",
                 str(tmp_path / "sonar" / "knowledge.json")]) == 2  # fmt: skip
    assert "robot: expected 'ev3'" in capsys.readouterr().err
    assert not (tmp_path / "b2").exists()


def test_knowledge_of_an_ev3_robot_file_is_exported_with_its_identity_and_a_general_one_is_refused(tmp_path, capsys):
    # issue 27: the bricks run the EV3 robot files they can drive (Table 4) and refuse the others
    from wisardq.sim.robot_file import robot_text

    robot = tmp_path / "slow-ev3.yaml"
    robot.write_text(robot_text("ev3").replace("robot: ev3", "robot: slow-ev3").replace("step_m: 0.03", "step_m: 0.02"))
    assert main(["run", "--robot", str(robot), "--cycles", "40", "--out", str(tmp_path / "ev3run"), "--quiet"]) == 0
    assert main(["export", "--brick", "ev3dev", str(tmp_path / "brick"), "--knowledge",
                 str(tmp_path / "ev3run" / "knowledge.json")]) == 0  # fmt: skip
    exported = json.loads((tmp_path / "brick" / "knowledge.json").read_text())
    assert exported["robot_file"]["name"] == "slow-ev3"
    assert exported == json.loads((tmp_path / "ev3run" / "knowledge.json").read_text())
    assert main(["run", "--robot", "sonar13-fine", "--cycles", "20", "--out", str(tmp_path / "fine"), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["export", "--brick", "ev3dev", str(tmp_path / "brick2"), "--knowledge",
                 str(tmp_path / "fine" / "knowledge.json")]) == 2  # fmt: skip
    assert "robot: expected 'ev3' (the brick's robot), got 'file'" in capsys.readouterr().err
    assert not (tmp_path / "brick2").exists()
