"""``wisardq gym`` with every state maker x learner pairing (issue 16): learning, determinism, bad names.

The paper's pairing must not move: the reference figures below were measured with the code before
the pairings existed (AutoWiSARD and Q-learning kernels called directly), seed 0.
"""

import hashlib
import json

import gymnasium as gym
import numpy as np
import pytest

from wisardq.cli import main
from wisardq.cli.commands.gym import _config, train_and_evaluate
from wisardq.hybrid import AutoWiSARDQAgent, HybridConfig, config_for
from wisardq.rl.learners import LEARNERS
from wisardq.wnn.state_makers import STATE_MAKERS


def _digest(returns: list[float]) -> str:
    return hashlib.sha256(np.asarray(returns, dtype=np.float64).tobytes()).hexdigest()[:16]


@pytest.mark.parametrize(("env_id", "episodes", "eval_episodes", "want"), [
    # (sum of training returns, sha256[:16] of them, greedy mean return, states, model bytes)
    ("FrozenLake-v1", 300, 100, (3.0, "85300a86d5c12109", 0.1, 16, 2816)),
    ("CartPole-v1", 60, 5, (1704.0, "f9ce66e4f67e2990", 29.8, 16, 1472)),
])  # fmt: skip
def test_the_paper_pairing_gives_the_numbers_it_gave_before(env_id, episodes, eval_episodes, want):
    r = train_and_evaluate(env_id, _config(env_id, {}), 0, episodes, eval_episodes, {})
    got = (sum(r["train_returns"]), _digest(r["train_returns"]), r["eval_mean_return"], r["states"], r["model_bytes"])
    assert got == want


def _frozenlake(state_maker: str, learner: str, seed: int = 0, episodes: int = 1000) -> tuple[AutoWiSARDQAgent, list]:
    cfg = HybridConfig(**{**config_for("FrozenLake-v1").to_dict(), "state_maker": state_maker, "learner": learner,
                          "decay_episodes": 800})  # fmt: skip
    env = gym.make("FrozenLake-v1", is_slippery=False)
    agent = AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=seed)
    return agent, agent.train(env, episodes, seed=seed).returns


@pytest.mark.parametrize("learner", LEARNERS)
@pytest.mark.parametrize("state_maker", STATE_MAKERS)
def test_every_pairing_learns_frozenlake(state_maker, learner):
    agent, _ = _frozenlake(state_maker, learner, episodes=0)
    assert agent.evaluate(gym.make("FrozenLake-v1", is_slippery=False), 5).success_rate == 0.0  # goes left
    agent, returns = _frozenlake(state_maker, learner)
    assert agent.n_states == 16  # one state per cell (leader: the FrozenLake preset's radius 1)
    assert sum(returns[-100:]) >= 50  # the goal is reached in training, with epsilon near 0.01
    assert agent.evaluate(gym.make("FrozenLake-v1", is_slippery=False), 5).success_rate == 1.0


@pytest.mark.parametrize(("state_maker", "learner"), [("leader", "sarsa"), ("kmeans", "q-lambda"),
                                                      ("cluswisard", "dyna-q"), ("exact", "expected-sarsa")])
def test_a_seed_gives_the_same_run(state_maker, learner):
    a, ra = _frozenlake(state_maker, learner, seed=3, episodes=200)
    b, rb = _frozenlake(state_maker, learner, seed=3, episodes=200)
    assert ra == rb and np.array_equal(a.q.q_values(), b.q.q_values())
    _, rc = _frozenlake(state_maker, learner, seed=4, episodes=200)
    assert rc != ra  # the seed drives the epsilon-greedy draws


def test_the_command_takes_bare_names_and_records_them(capsys):
    rc = main(["gym", "FrozenLake-v1", "--episodes", "30", "--eval-episodes", "3", "--json", "--env-arg",
               "is_slippery=false", "--set", "state_maker=leader", "--set", 'learner="q-lambda"',
               "--set", "lambda_=0.5"])  # fmt: skip
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reward"] == "table"
    cfg = out["config"]
    assert (cfg["state_maker"], cfg["learner"], cfg["lambda_"]) == ("leader", "q-lambda", 0.5)


@pytest.mark.parametrize(("setting", "key"), [
    ("state_maker=nope", "state_maker"), ("learner=nope", "learner"), ("learner=3", "learner"),
    ("radius=-1", "radius"), ("lambda_=2", "lambda_"), ("planning_steps=-3", "planning_steps"),
])  # fmt: skip
def test_bad_pairing_settings_exit_2_naming_the_key(setting, key, capsys):
    assert main(["gym", "FrozenLake-v1", "--episodes", "1", "--set", setting]) == 2
    err = capsys.readouterr().err
    assert key in err and "Traceback" not in err
