"""``wisardq run --robot NAME|FILE.yaml`` (issue 27, item 2): the built-in paper robots run as before and
record nothing new; another robot file is recorded in knowledge.json by name and digest, and knowledge
learned on one robot is refused on another, by name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stop_flags import StopAfter
from wisardq.cli import main
from wisardq.sim.robot_file import ROBOTS_DIR, load_robot

CYCLES = "300"


def run(out: Path, *args: str) -> int:
    return main(["run", "--cycles", CYCLES, "--seed", "5", "--out", str(out), "--quiet", *args])


def wide_bot(tmp_path: Path) -> Path:
    """sonar13's file with another name and a longer step: a Table 1 robot of its own."""
    text = (ROBOTS_DIR / "sonar13.yaml").read_text(encoding="utf-8")
    path = tmp_path / "wide.yaml"
    path.write_text(text.replace("robot: sonar13", "robot: wide-13").replace("step_m: 0.05", "step_m: 0.08"),
                    encoding="utf-8")  # fmt: skip
    return path


def test_the_builtin_by_name_is_the_default_run_and_records_no_robot_file(tmp_path):
    assert run(tmp_path / "default") == 0
    assert run(tmp_path / "named", "--robot", "sonar13") == 0
    for name in ("knowledge.json", "metrics.json"):
        a = json.loads((tmp_path / "default" / name).read_text())
        b = json.loads((tmp_path / "named" / name).read_text())
        a.pop("timing", None)
        b.pop("timing", None)
        assert a == b
    assert "robot_file" not in json.loads((tmp_path / "named" / "knowledge.json").read_text())


def test_the_builtin_ev3_file_by_path_is_the_ev3(tmp_path):
    assert run(tmp_path / "kind", "--robot", "ev3") == 0
    assert run(tmp_path / "path", "--robot", str(ROBOTS_DIR / "ev3.yaml")) == 0
    assert (tmp_path / "kind" / "knowledge.json").read_bytes() == (tmp_path / "path" / "knowledge.json").read_bytes()


def test_another_robot_file_is_recorded_by_name_and_digest(tmp_path):
    bot = wide_bot(tmp_path)
    assert run(tmp_path / "wide", "--robot", str(bot)) == 0
    k = json.loads((tmp_path / "wide" / "knowledge.json").read_text())
    assert k["robot_file"] == {"name": "wide-13", "digest": load_robot(bot).digest}
    m = json.loads((tmp_path / "wide" / "metrics.json").read_text())
    assert m["robot"] == "wide-13" and m["config"]["sim"]["step_m"] == 0.08
    # a nav run keeps nav's own body on a Table 1 robot file: the 15-degree beams
    assert run(tmp_path / "wide-nav", "--robot", str(bot), "--preset", "nav") == 0
    m = json.loads((tmp_path / "wide-nav" / "metrics.json").read_text())
    assert m["config"]["sim"]["beam_deg"] == 15.0 and m["config"]["sim"]["step_m"] == 0.08


def test_knowledge_on_another_robot_is_refused_by_name(tmp_path, capsys):
    bot = wide_bot(tmp_path)
    assert run(tmp_path / "wide", "--robot", str(bot)) == 0
    assert run(tmp_path / "paper") == 0
    capsys.readouterr()
    learned_wide, learned_paper = tmp_path / "wide" / "knowledge.json", tmp_path / "paper" / "knowledge.json"
    assert run(tmp_path / "x", "--knowledge", str(learned_wide)) == 2
    err = capsys.readouterr().err
    assert f"{learned_wide}: robot_file: learned on robot 'wide-13', not on 'sonar13'" in err
    assert run(tmp_path / "y", "--robot", str(bot), "--knowledge", str(learned_paper)) == 2
    assert "learned on robot 'sonar13', not on 'wide-13'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()
    # the same name with another definition is another robot: its digest differs
    bot.write_text(bot.read_text().replace("step_m: 0.08", "step_m: 0.07"))
    assert run(tmp_path / "z", "--robot", str(bot), "--knowledge", str(learned_wide)) == 2
    assert "robot_file.digest" in capsys.readouterr().err and not (tmp_path / "z").exists()
    # and on its own robot it goes on learning
    bot.write_text(bot.read_text().replace("step_m: 0.07", "step_m: 0.08"))
    assert run(tmp_path / "again", "--robot", str(bot), "--knowledge", str(learned_wide)) == 0


@pytest.mark.parametrize("bad", ["no-such-bot", "levels: 0"])
def test_a_bad_robot_is_exit_2_naming_it_and_writes_nothing(tmp_path, capsys, bad):
    robot = bad
    if bad == "levels: 0":
        robot = str(tmp_path / "bad.yaml")
        Path(robot).write_text((ROBOTS_DIR / "sonar13-fine.yaml").read_text().replace("levels: 8", bad))
    assert run(tmp_path / "out", "--robot", robot) == 2
    err = capsys.readouterr().err
    assert robot in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    if bad == "levels: 0":
        assert f"{robot}:" in err and "encoding.levels" in err


def test_a_stopped_run_of_a_robot_file_resumes_on_it_exactly(tmp_path):
    from wisardq.output.single_run import RunRequest, resume_folder, run_to_folder

    bot = str(wide_bot(tmp_path))
    whole = RunRequest(robot=bot, cycles=300, seed=2, out=tmp_path / "whole")
    assert run_to_folder(whole).status == "finished"
    cut = RunRequest(robot=bot, cycles=300, seed=2, out=tmp_path / "cut", checkpoint_every=100)
    assert run_to_folder(cut, StopAfter(1)).status == "stopped"
    assert resume_folder(tmp_path / "cut").status == "finished"
    assert (tmp_path / "cut" / "knowledge.json").read_bytes() == (tmp_path / "whole" / "knowledge.json").read_bytes()


def window(curve: list[int], first: int, last: int) -> int:
    """What a cumulative curve (one point per cycle) gained over cycles first + 1 .. last."""
    return curve[last - 1] - (curve[first - 1] if first else 0)


def test_sonar13_fine_learns_under_nav_and_the_same_seed_is_the_same_run(tmp_path):
    args = ("--robot", "sonar13-fine", "--preset", "nav", "--cycles", "20000")
    for name, seed in (("a", "0"), ("b", "0"), ("c", "1")):
        assert main(["run", *args, "--seed", seed, "--out", str(tmp_path / name), "--quiet"]) == 0
    k = json.loads((tmp_path / "a" / "knowledge.json").read_text())
    assert k["robot"] == "file" and k["robot_file"]["name"] == "sonar13-fine"
    assert k["autowisard"]["config"]["input_bits"] == 104 and k["preset"] == "nav"
    m = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert m["robot"] == "sonar13-fine" and m["cycles"] == 20000
    assert window(m["hits_curve"], 18000, 20000) < window(m["hits_curve"], 0, 2000)  # it learns to stop hitting
    assert (tmp_path / "a" / "knowledge.json").read_bytes() == (tmp_path / "b" / "knowledge.json").read_bytes()
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    m.pop("timing")
    b.pop("timing")
    assert m == b
    # the noise (and the start pose) follow the run's seed
    assert (tmp_path / "a" / "knowledge.json").read_bytes() != (tmp_path / "c" / "knowledge.json").read_bytes()


def test_sonar13_fine_knowledge_goes_on_on_it_and_is_refused_elsewhere(tmp_path, capsys):
    assert run(tmp_path / "fine", "--robot", "sonar13-fine") == 0
    learned = tmp_path / "fine" / "knowledge.json"
    assert run(tmp_path / "more", "--robot", "sonar13-fine", "--knowledge", str(learned)) == 0
    more = json.loads((tmp_path / "more" / "metrics.json").read_text())
    assert more["states"] >= json.loads((tmp_path / "fine" / "metrics.json").read_text())["states"]
    capsys.readouterr()
    assert run(tmp_path / "x", "--knowledge", str(learned)) == 2
    assert "learned on robot 'sonar13-fine', not on 'sonar13'" in capsys.readouterr().err
    assert run(tmp_path / "y", "--robot", "sonar13-fine", "--set", "robot.step_m=0.04") == 2
    assert "change its file instead" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_a_stopped_sonar13_fine_run_resumes_exactly(tmp_path):
    from wisardq.output.single_run import RunRequest, resume_folder, run_to_folder

    whole = RunRequest(robot="sonar13-fine", cycles=300, seed=4, out=tmp_path / "whole")
    assert run_to_folder(whole).status == "finished"
    cut = RunRequest(robot="sonar13-fine", cycles=300, seed=4, out=tmp_path / "cut", checkpoint_every=100)
    assert run_to_folder(cut, StopAfter(1)).status == "stopped"
    assert resume_folder(tmp_path / "cut").status == "finished"
    assert (tmp_path / "cut" / "knowledge.json").read_bytes() == (tmp_path / "whole" / "knowledge.json").read_bytes()


def test_view_shows_a_robot_file(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    png = tmp_path / "fine.png"
    assert main(["view", "--robot", "sonar13-fine", "--preset", "nav", "--cycles", "60", "--screenshot",
                 str(png)]) == 0  # fmt: skip
    assert png.read_bytes()[:4] == b"\x89PNG" and "cycles 60" in capsys.readouterr().out
    assert main(["view", "--robot", "no-such-bot", "--screenshot", str(tmp_path / "x.png")]) == 2


def test_the_issues_minimal_robot_runs_with_no_other_key(tmp_path):
    from fuzz.corpus import base_robot

    bot = tmp_path / "my-bot.yaml"
    bot.write_text(base_robot(), encoding="utf-8")
    assert run(tmp_path / "default", "--robot", str(bot)) == 0  # nav, the default of a robot file
    k = json.loads((tmp_path / "default" / "knowledge.json").read_text())
    # 8 bits are 4 RAMs: nav's window (0.9, 1.0 -> 4 and 4) opens one RAM below its upper edge
    assert k["preset"] == "nav" and k["autowisard"]["config"]["w_min"] == 0.75
    assert k["autowisard"]["config"]["w_min_count"] == 3 and k["autowisard"]["config"]["w_max_count"] == 4
    assert run(tmp_path / "paper", "--robot", str(bot), "--preset", "paper-sim") == 0
