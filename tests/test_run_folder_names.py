"""The default run folder says what ran (issue 26, item 3): the world, the robot, the preset, and the reward
and the pairing when they are not the paper's, so the README's consecutive commands do not meet in one
folder (they used to, as runs/WORLD-ROBOT-seedS)."""

from __future__ import annotations

import json

from wisardq.cli import main


def run(*args: str) -> int:
    return main(["run", "--cycles", "30", "--quiet", *args])


def test_runs_that_differ_in_preset_reward_or_pairing_get_folders_of_their_own(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    commands = {
        "env1-sonar13-paper-sim-seed0": [],
        "env1-sonar13-nav-seed0": ["--preset", "nav"],
        "env1-sonar13-paper-sim-intrinsic-seed0": ["--reward", "intrinsic"],
        "env1-sonar13-nav-leader+q-lambda-seed0": ["--preset", "nav", "--set", "state_maker=leader", "--set",
                                                    "learner=q-lambda"],
        "env1-sonar13-paper-sim-intrinsic-kmeans+q-seed3": ["--set", "reward=intrinsic", "--set",
                                                             "state_maker=kmeans", "--seed", "3"],
        "ev3-arena-ev3-paper-ev3-seed0": ["--robot", "ev3"],
        "env2-sonar13-paper-sim-seed0": ["--world", "env2"],
    }  # fmt: skip
    for name, args in commands.items():
        assert run(*args) == 0, args
        m = json.loads((tmp_path / "runs" / name / "metrics.json").read_text())
        assert m["preset"] in name and m["world"] in name
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == sorted(commands)


def test_a_run_from_knowledge_is_named_for_what_the_file_was_learned_with(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run("--preset", "nav", "--set", "learner=sarsa", "--reward", "intrinsic", "--out", "first") == 0
    assert run("--knowledge", "first/knowledge.json", "--world", "env2", "--seed", "4") == 0
    assert [p.name for p in (tmp_path / "runs").iterdir()] == ["env2-sonar13-nav-intrinsic-autowisard+sarsa-seed4"]
