"""``wisardq serve --robot NAME|FILE.yaml`` (issue 27): a robot file of a paper body and encoder is served as
``wisardq run --robot FILE`` drives it; one on the general sensor model is refused by name (exit 2)."""

from __future__ import annotations

from wisardq.cli import main
from wisardq.cli.commands.serve import robot_factory
from wisardq.loop.session import make_body, resolve_world
from wisardq.sim.robot_file import load_robot, robot_text


def test_an_ev3_file_with_a_longer_step_is_the_body_served(tmp_path):
    text = robot_text("ev3").replace("step_m: 0.03", "step_m: 0.04").replace("robot: ev3", "robot: ev3-long")
    path = tmp_path / "ev3-long.yaml"
    path.write_text(text)
    robot_def = load_robot(path)
    world = resolve_world("ev3-arena")
    served = robot_factory(world, "ev3", robot_def)(7)
    run = make_body(world, "ev3", 7, None, None, robot_def)  # wisardq run --robot ev3-long.yaml --seed 7's body
    assert served.step_m == run.step_m == 0.04 and served.pose == run.pose
    assert robot_factory(world, "ev3", load_robot("ev3"))(7).step_m == 0.03  # the paper's EV3 is unchanged


def test_a_robot_file_on_the_general_sensor_model_is_refused(capsys):
    assert main(["serve", "--robot", "sonar13-fine", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert "sonar13-fine" in err and "general sensor model" in err and "Traceback" not in err
