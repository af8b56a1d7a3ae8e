"""``wisardq gym --steps N`` (issue 27, item 3): the robot's task has no end, so the agent learns in one
continuing episode, epsilon annealed per step, and the first and last steps are reported as
``wisardq run`` reports them."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import wisardq.envs  # noqa: F401 - registers the ids
from wisardq.cli import main
from wisardq.hybrid import AutoWiSARDQAgent, config_for
from wisardq.rl.schedule import over_episodes

SONAR = "wisardq/SonarRobot-v0"
NAV = ["--env-arg", "preset=nav", "--env-arg", "observation=bits", "--set", "w_min=0.9", "--set", "w_max=1.0",
       "--set", "max_classes=512", "--set", "gamma=0.9", "--set", "epsilon_start=0.3", "--set", "epsilon_end=0.005",
       "--set", "schedule=linear"]  # fmt: skip


def _gym_json(capsys, *argv: str) -> dict:
    assert main(["gym", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_robot_learns_in_one_continuing_episode(capsys):
    out = _gym_json(capsys, SONAR, "--steps", "6000", "--window", "1500", "--seeds", "2", "--eval-episodes", "1", *NAV)
    for r in out["seeds"]:
        assert r["resets"] == 0 and r["first"]["steps"] == r["last"]["steps"] == 1500  # no time limit cut it
        assert r["last"]["hit_rate"] < r["first"]["hit_rate"] / 2, r  # it learned to stop hitting
        assert r["last"]["forward_share"] > r["first"]["forward_share"], r


def test_the_same_seed_gives_the_same_run(capsys):
    def figures() -> list[dict]:
        out = _gym_json(capsys, SONAR, "--steps", "800", "--eval-episodes", "1", *NAV)
        return [{k: v for k, v in r.items() if k != "train_wall_s"} for r in out["seeds"]]

    assert figures() == figures()


@pytest.mark.parametrize("decay_steps", [None, 50])
def test_epsilon_anneals_per_step_by_the_configs_schedule(decay_steps):
    env = gym.make(SONAR, observation="bits", max_episode_steps=200)
    cfg = config_for(SONAR)
    agent = AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=3)
    agent.train_steps(env, 200, decay_steps=decay_steps, seed=3)
    span = decay_steps or 200
    expected = over_episodes(cfg.schedule, cfg.epsilon_start, cfg.epsilon_end, 199, span)  # the last step's
    assert agent.q.config.epsilon == expected
    if decay_steps is None:  # still annealing at the last step
        assert expected > cfg.epsilon_end + 1e-3
    else:  # annealed by step 50 and held (to the last bit of over_episodes' fraction, schedule.py)
        assert expected == pytest.approx(cfg.epsilon_end, abs=1e-12)


def test_an_episodic_env_is_reset_and_the_run_goes_on():
    env = gym.make("FrozenLake-v1", max_episode_steps=1000)
    agent = AutoWiSARDQAgent(env.observation_space, env.action_space, config_for("FrozenLake-v1"), seed=0)
    run = agent.train_steps(env, 1000, seed=0)
    assert run.resets > 10 and run.actions.size == 1000 and run.hits is None
    window = run.window(slice(0, 1000))
    assert window["hits"] is None and window["forward_share"] is None  # no robot: no hits, no forward
    assert window["reward"] == float(np.sum(run.rewards))


@pytest.mark.parametrize("argv", [
    ["--steps", "10", "--episodes", "3"], ["--decay-steps", "5"], ["--steps", "10", "--plot", "x.png"],
])  # fmt: skip
def test_steps_with_episode_options_is_refused(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["gym", "CartPole-v1", *argv]) == 2
    err = capsys.readouterr().err
    assert "--steps" in err and "Traceback" not in err and not (tmp_path / "x.png").exists()


def test_docs_continuing_run_says_what_docs_gym_md_claims():
    from pathlib import Path

    raw = Path(__file__).resolve().parents[2] / "docs" / "gym_continuing" / "sonar-nav-steps.json"
    out = json.loads(raw.read_text())
    assert [r["seed"] for r in out["seeds"]] == [3000, 3001, 3002, 3003, 3004] and out["steps"] == 20000
    for r in out["seeds"]:  # "in every seed the last 2,000 steps hit less and move forward more"
        first, last = r["first"], r["last"]
        assert last["hit_rate"] < first["hit_rate"] and last["forward_share"] > first["forward_share"]
    assert any(r["eval_hit_rate"] > 0.5 for r in out["seeds"])  # "in some seeds ... repeats a blocked move"
