"""``wisardq compare --robot`` (issue 27): the paper robots select their tasks; a robot file runs too.

With ``--presets`` every preset runs on the robot file as ``wisardq run --robot FILE --preset P`` runs it. Without,
a robot file on the general sensor model runs the methods that can read it (autowisard-q, tabular-q, random);
the reactive rules and DQN read the paper bodies and are left out with a note, or exit 2 when asked for.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from robot_files import MINIMAL_ROBOT
from wisardq.cli import main
from wisardq.sim.robot_file import ROBOTS_DIR, load_robot


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    return err[0]


@pytest.fixture
def my_bot(tmp_path: Path) -> str:
    path = tmp_path / "my-bot.yaml"
    path.write_text(MINIMAL_ROBOT)
    return str(path)


def _compare_json(capsys, out: Path, *args: str) -> dict:
    capsys.readouterr()
    assert main(["compare", "--out", str(out), "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def _run_metrics(tmp_path: Path, robot: str, preset: str, cycles: int, seed: int) -> dict:
    """metrics.json of ``wisardq run --robot ROBOT --preset P --cycles N --seed S``."""
    out = tmp_path / f"run-{preset}-{seed}"
    assert main(["run", "--robot", robot, "--preset", preset, "--cycles", str(cycles), "--seed", str(seed),
                 "--out", str(out), "--quiet"]) == 0  # fmt: skip
    return json.loads((out / "metrics.json").read_text())


def _without_wall_time(runs: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in runs]


# -- learning curves (--presets) -----------------------------------------------------------------------------------
def test_presets_run_on_a_robot_file_as_wisardq_run_does(tmp_path, capsys, my_bot):
    args = ("--presets", "paper-sim,nav", "--robot", my_bot, "--cycles", "200", "--block", "50", "--seeds", "2",
            "--seed", "7")  # fmt: skip
    first = _compare_json(capsys, tmp_path / "a" / "C.md", *args)
    again = _compare_json(capsys, tmp_path / "b" / "C.md", *args)
    digest = load_robot(my_bot).digest
    assert [(c["preset"], c["robot"], c["world"]) for c in first["curves"]] == [
        ("paper-sim", "my-bot", "env1"), ("nav", "my-bot", "env1")]  # fmt: skip
    for c, d in zip(first["curves"], again["curves"], strict=True):
        assert c["robot_file"] == {"name": "my-bot", "source": my_bot, "digest": digest, "encoding": "thermometer",
                                   "pattern_bits": 8}  # fmt: skip
        for key in ("hit_rate", "forward_share"):
            per_seed = np.array(c[key]["per_seed"])
            assert per_seed.shape == (2, 4) and ((per_seed >= 0) & (per_seed <= 1)).all()
            assert c[key]["per_seed"] == d[key]["per_seed"]  # the same seeds give the same figures
        assert all(s > 0 for s in c["states"])
    assert first["curves"][0]["hit_rate"]["per_seed"] != first["curves"][1]["hit_rate"]["per_seed"]
    # a curve's seed is wisardq run --robot FILE --preset P --seed S: its whole-run figures and states
    for c in first["curves"]:
        m = _run_metrics(tmp_path, my_bot, c["preset"], 200, 8)
        assert np.mean(c["hit_rate"]["per_seed"][1]) == pytest.approx(m["hit_rate"], abs=1e-12)
        assert np.mean(c["forward_share"]["per_seed"][1]) == pytest.approx(m["forward_share"], abs=1e-12)
        assert c["states"][1] == m["states"]
    text = (tmp_path / "a" / "C.md").read_text()
    assert "| paper-sim | my-bot | env1 |" in text and "| nav | my-bot | env1 |" in text
    assert f"Robot `my-bot` (8 pattern bits, {digest}; the command line names its file)" in text
    assert "the preset's agent reads the file's pattern" in text
    with open(tmp_path / "a" / "learning-curves.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["robot"] for r in rows} == {"my-bot"} and len(rows) == 2 * 2 * 4


def test_presets_run_on_the_builtin_rich_robot(tmp_path, capsys):
    raw = _compare_json(capsys, tmp_path / "C.md", "--presets", "nav-fine,nav", "--robot", "sonar13-fine",
                        "--cycles", "100", "--seeds", "1")  # fmt: skip
    assert [(c["preset"], c["robot"], c["robot_file"]["pattern_bits"]) for c in raw["curves"]] == [
        ("nav-fine", "sonar13-fine", 104), ("nav", "sonar13-fine", 104)]  # fmt: skip
    assert "| nav-fine | sonar13-fine | env1 |" in (tmp_path / "C.md").read_text()


@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--set", "robot.step_m=0.04"], "robot 'my-bot'"),  # as wisardq run --set refuses it
        (["--set", "qlearning.alpah=0.2"], "did you mean 'qlearning.alpha'"),
        (["--worlds", "mars"], "mars"),
    ],
)
def test_presets_on_a_robot_file_refuse_what_wisardq_run_refuses(tmp_path, capsys, my_bot, extra, said):
    out = tmp_path / "out" / "C.md"
    assert main(["compare", "--presets", "nav", "--robot", my_bot, "--cycles", "50", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert said in err and "Traceback" not in err
    if extra[1].startswith("robot."):
        assert "general sensor model" in err and "change its file instead" in err
    assert not out.parent.exists()  # refused before any work


def test_a_robot_file_preset_without_a_robot_file_is_exit_2(tmp_path, capsys):
    assert main(["compare", "--presets", "nav-fine", "--out", str(tmp_path / "C.md")]) == 2
    line = _one_error_line(capsys)
    assert "'nav-fine' is for robot files on the general sensor model" in line and "--robot" in line


# -- baselines ------------------------------------------------------------------------------------------------------
def test_baselines_on_a_robot_file_run_the_methods_that_can_read_it(tmp_path, capsys, my_bot):
    first = _compare_json(capsys, tmp_path / "a" / "C.md", "--robot", my_bot, "--seeds", "2", "--seed", "3")
    again = _compare_json(capsys, tmp_path / "b" / "C.md", "--robot", my_bot, "--seeds", "2", "--seed", "3")
    assert _without_wall_time(first["runs"]) == _without_wall_time(again["runs"])  # deterministic
    assert [(d["method"], d["robot"], d["world"], d["seeds"], d["cycles"]) for d in first["summary"]] == [
        (m, "my-bot", "env1", 2, 500) for m in ("autowisard-q", "tabular-q", "random")]  # fmt: skip
    assert set(first["skipped"]) == {"reactive", "dqn"}
    assert first["robot_file"]["name"] == "my-bot" and first["robot_file"]["pattern_bits"] == 8
    for r in first["runs"]:
        assert r["robot"] == "my-bot" and r["cycles"] == 500
        assert 0 <= r["hit_rate"] <= 1 and 0 <= r["forward_share"] <= 1 and 0 < r["coverage"] <= 1
        if r["method"] == "random":
            assert r["states"] is None and r["model_bytes"] == 0
        else:
            assert 0 < r["states"] <= 501 and r["model_bytes"] > 0
    tab = [r for r in first["runs"] if r["method"] == "tabular-q"]
    assert all(r["model_bytes"] == r["states"] * (3 * 8 + 1) for r in tab)  # Q rows + one 8-bit key per state
    rnd = {r["seed"]: r for r in first["runs"] if r["method"] == "random"}
    auto = {r["seed"]: r for r in first["runs"] if r["method"] == "autowisard-q"}
    assert auto[3]["hit_rate"] != rnd[3]["hit_rate"]
    # autowisard-q is the robot's default preset (nav on its pattern): wisardq run --robot FILE --preset nav
    for seed in (3, 4):
        m = _run_metrics(tmp_path, my_bot, "nav", 500, seed)
        got = auto[seed]
        assert (got["hit_rate"], got["forward_share"], got["states"]) == (m["hit_rate"], m["forward_share"],
                                                                           m["states"])  # fmt: skip
        assert got["coverage"] == pytest.approx(m["coverage"], abs=1e-12)
    text = (tmp_path / "a" / "C.md").read_text()
    assert "## env1 (my-bot, 500 cycles)" in text
    assert "| autowisard-q |" in text and "| tabular-q |" in text and "| random |" in text
    assert "| reactive |" not in text and "| dqn |" not in text
    assert "- reactive skipped: it cannot read this robot: its rules read the paper bodies' ranges" in text
    assert "- dqn skipped: it cannot read this robot: it runs on SonarRobot-v0's 13 sonar ranges" in text
    assert f"on robot `my-bot` ({load_robot(my_bot).digest}), on the general sensor model: its 8-bit pattern" in text
    assert f"`wisardq run --robot {my_bot} --preset nav` builds" in text
    assert "the paper's cycles" not in text


@pytest.mark.parametrize("method", ["reactive", "dqn"])
def test_a_method_that_cannot_read_a_robot_file_is_exit_2_by_name(tmp_path, capsys, my_bot, method):
    out = tmp_path / "out" / "C.md"
    assert main(["compare", "--robot", my_bot, "--methods", f"random,{method}", "--out", str(out)]) == 2
    line = _one_error_line(capsys)
    assert f"--methods random,{method}: {method} cannot run --robot {my_bot}" in line
    why = "paper bodies' ranges" if method == "reactive" else "SonarRobot-v0's 13 sonar ranges"
    assert "general sensor model" in line and why in line
    assert not out.parent.exists()


def test_a_user_robot_file_of_the_paper_body_runs_its_bodys_tasks(tmp_path, capsys):
    data = yaml.safe_load((ROBOTS_DIR / "sonar13.yaml").read_text())
    data.update(robot="my-sonar", step_m=0.04)
    mine = tmp_path / "my-sonar.yaml"
    mine.write_text(yaml.safe_dump(data))
    raw = _compare_json(capsys, tmp_path / "C.md", "--robot", str(mine), "--seeds", "1", "--worlds", "env1",
                        "--methods", "autowisard-q,reactive")  # fmt: skip
    assert [(d["method"], d["robot"], d["world"]) for d in raw["summary"]] == [
        ("autowisard-q", "my-sonar", "env1"), ("reactive", "my-sonar", "env1")]  # fmt: skip
    assert raw["robot_file"]["encoding"] == "table1" and "skipped" not in raw
    m = _run_metrics(tmp_path, str(mine), "paper-sim", 500, 0)  # its body, the paper's agent
    auto = raw["runs"][0]
    assert (auto["hit_rate"], auto["forward_share"], auto["states"]) == (m["hit_rate"], m["forward_share"],
                                                                         m["states"])  # fmt: skip
    text = (tmp_path / "C.md").read_text()
    assert "## env1 (my-sonar, 500 cycles)" in text and "the paper's sonar13 encoder on the file's body" in text
    curves = _compare_json(capsys, tmp_path / "curves" / "C.md", "--presets", "paper-sim", "--robot", str(mine),
                           "--cycles", "50", "--seeds", "1")["curves"]  # fmt: skip
    assert [(c["preset"], c["robot"], c["robot_file"]["encoding"]) for c in curves] == [("paper-sim", "my-sonar",
                                                                                         "table1")]  # fmt: skip
    assert "with the preset's Table 1 encoder" in (tmp_path / "curves" / "C.md").read_text()


def test_a_missing_robot_and_a_task_less_choice_exit_2(tmp_path, capsys):
    assert main(["compare", "--robot", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "C.md")]) == 2
    assert "unknown robot" in _one_error_line(capsys)
    assert main(["compare", "--robot", "ev3", "--worlds", "env1", "--out", str(tmp_path / "C.md")]) == 2
    line = _one_error_line(capsys)
    assert "no paper task of robot ev3" in line and "ev3-arena" in line
    assert main(["compare", "--robot", "ev3", "--presets", "paper-sim", "--out", str(tmp_path / "C.md")]) == 2
    assert "'paper-sim' is for robot 'sonar13', not 'ev3'" in _one_error_line(capsys)


def test_robot_keeps_that_paper_robots_tasks(tmp_path: Path):
    out = tmp_path / "C.md"
    copy = tmp_path / "ev3-copy.yaml"  # an unchanged copy of the paper's EV3 file is the EV3
    copy.write_text((ROBOTS_DIR / "ev3.yaml").read_text())
    rc = main(["compare", "--robot", str(copy), "--seeds", "1", "--methods", "autowisard-q,random", "--out", str(out)])
    assert rc == 0
    text = out.read_text()
    assert "## ev3-arena (ev3, 250 cycles)" in text and "## env1" not in text and "## env2" not in text
    assert "sha256:" not in text and "the paper's cycles (env1, env2" in text  # the paper robot's, as without --robot
