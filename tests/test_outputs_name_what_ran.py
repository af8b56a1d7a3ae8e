"""A run's outputs name what ran (issue 26, item 3): metrics.json, the summary and the figure titles say the
robot, the preset, the pairing and the reward, not only the world and the seed."""

from __future__ import annotations

import json

from wisardq.cli import main
from wisardq.output.single_run import figure_label


def test_metrics_summary_and_figures_name_the_pairing_the_reward_and_the_robot(tmp_path, capsys):
    out = tmp_path / "r"
    capsys.readouterr()
    assert main(["run", "--robot", "ev3", "--preset", "nav-ev3", "--reward", "intrinsic", "--set",
                 "state_maker=leader", "--set", "learner=sarsa", "--cycles", "40", "--out", str(out)]) == 0  # fmt: skip
    summary = capsys.readouterr().out
    m = json.loads((out / "metrics.json").read_text())
    assert (m["robot"], m["preset"], m["pairing"], m["reward"]) == ("ev3", "nav-ev3", "leader + sarsa", "intrinsic")
    assert list(m)[:7] == ["world", "robot", "preset", "settings", "pairing", "reward", "seed"]
    assert "world / robot / preset  ev3-arena / ev3 / nav-ev3" in summary
    assert "pairing / reward        leader + sarsa / intrinsic" in summary
    assert figure_label(m) == "ev3-arena, ev3, nav-ev3, leader + sarsa, intrinsic reward, seed 0"


def test_the_papers_run_names_its_pairing_too(tmp_path):
    out = tmp_path / "r"
    assert main(["run", "--cycles", "30", "--quiet", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert (m["robot"], m["pairing"], m["reward"]) == ("sonar13", "autowisard + q", "table")
    assert figure_label(m) == "env1, sonar13, paper-sim, autowisard + q, table reward, seed 0"


def test_the_gym_plot_title_names_the_pairing_and_the_reward():
    from dataclasses import replace

    from wisardq.cli.commands.gym import plot_title
    from wisardq.hybrid import config_for

    cfg = replace(config_for("FrozenLake-v1"), state_maker="leader", learner="q-lambda")
    assert plot_title(cfg, "FrozenLake-v1") == "leader + q-lambda on FrozenLake-v1, its own reward (training, with " \
                                               "exploration)"  # fmt: skip
    assert "the intrinsic reward" in plot_title(replace(cfg, reward="intrinsic"), "wisardq/SonarRobot-v0")
