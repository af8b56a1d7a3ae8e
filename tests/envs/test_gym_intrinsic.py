"""``wisardq gym --reward intrinsic`` (issue 16): the robot environments' agent learns from the robot's own reward.

The reward is the robot agent's (rl/intrinsic.py) from the step's ``info``: ``hit`` and the odometry of
the change of ``pose``. Environments without them are refused before anything is trained.
"""

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import TransformReward

import wisardq.envs  # noqa: F401 - registers the robot environments
from wisardq.cli import main
from wisardq.cli.commands.gym import _config, train_and_evaluate
from wisardq.config.presets import EV3_INTRINSIC, PRESETS
from wisardq.hybrid import AutoWiSARDQAgent, pose_change

SONAR = "wisardq/SonarRobot-v0"
ENV_ARGS = {"observation": "bits", "random_start": True}  # Table 1 patterns; starts all over env1
# nav's window and class cap (presets.py), exploration annealed over the first 20 episodes
LEARN = {"w_min": 0.9, "w_max": 1.0, "max_classes": 512, "gamma": 0.9, "epsilon_start": 0.3, "epsilon_end": 0.01,
         "decay_episodes": 20, "schedule": "linear", "reward": "intrinsic"}  # fmt: skip


def _agent(seed: int, env: gym.Env, **over) -> AutoWiSARDQAgent:
    return AutoWiSARDQAgent(env.observation_space, env.action_space, _config(SONAR, {**LEARN, **over}), seed=seed)


def test_the_sonar_robot_learns_to_stop_hitting_from_the_intrinsic_reward():
    trained, untrained = [], []
    for seed in range(4):
        cfg = _config(SONAR, LEARN)
        r = train_and_evaluate(SONAR, cfg, seed, 30, 4, ENV_ARGS)
        hits = r["train_hits_per_episode"]
        # measured: 89 -> 4, 49 -> 8, 84 -> 5, 66 -> 11 hits in the first / last 5 episodes of 500 cycles
        assert sum(hits[-5:]) * 3 < sum(hits[:5]), hits
        trained.append(r["eval_hit_rate"])
        untrained.append(train_and_evaluate(SONAR, cfg, seed, 0, 4, ENV_ARGS)["eval_hit_rate"])
    # greedy, no learning; an untrained agent drives forward into the first wall (measured 0.22 vs 0.9;
    # with all three weights 0 the training hits grow, 1311 -> 2343, and the greedy rate is 0.96)
    assert np.mean(trained) < 0.5 * np.mean(untrained), (trained, untrained)


def test_it_learns_from_the_intrinsic_reward_not_the_environments():
    def run(env: gym.Env, reward: str) -> tuple[np.ndarray, list[float], list[float]]:
        agent = _agent(5, env, reward=reward)
        tr = agent.train(env, 3, seed=5)
        return agent.q.q_values(), tr.returns, tr.intrinsic_returns

    q, own, intrinsic = run(gym.make(SONAR, **ENV_ARGS), "intrinsic")
    # the environment's reward replaced by nonsense changes nothing the agent learns
    q_nonsense, own_nonsense, intrinsic_nonsense = run(
        TransformReward(gym.make(SONAR, **ENV_ARGS), lambda r: 1000.0), "intrinsic"
    )
    assert np.array_equal(q, q_nonsense) and intrinsic == intrinsic_nonsense
    assert own_nonsense == [500_000.0] * 3  # ... and the returns reported are the environment's own
    q_table, _, intrinsic_table = run(gym.make(SONAR, **ENV_ARGS), "table")
    assert intrinsic_table == [] and not np.array_equal(q, q_table)
    assert intrinsic != own  # Table 2 returns are not what it learned from


def test_a_step_is_rewarded_by_the_body_hit_costs_block():
    env = gym.make(SONAR, **ENV_ARGS)
    agent = _agent(2, env)
    seen: list[tuple[float, bool]] = []
    step = env.step

    def spy(action):
        out = step(action)
        seen.append((0.0, bool(out[4]["hit"])))
        return out

    feedback = agent.feedback

    def record(*args, **kwargs):
        out = feedback(*args, **kwargs)
        seen[-1] = (out[0], seen[-1][1])  # the reward the agent learned from
        return out

    env.step, agent.feedback = spy, record  # type: ignore[method-assign]
    agent.train(env, 2, seed=2)
    w = PRESETS["nav"].intrinsic
    rewards = np.array([r for r, _ in seen])
    hit = np.array([h for _, h in seen])
    assert hit.any() and (~hit).any()
    # a blocked move costs block = 5; every other term is in [0, place + novelty] = [0, 1.2]
    assert np.all((rewards < 0) == hit)
    assert np.all(rewards[hit] >= -w.block) and np.all(rewards <= w.place + w.novelty)


def test_a_seed_gives_the_same_run():
    a = train_and_evaluate(SONAR, _config(SONAR, LEARN), 7, 4, 2, ENV_ARGS)
    b = train_and_evaluate(SONAR, _config(SONAR, LEARN), 7, 4, 2, ENV_ARGS)
    assert len(set(a["train_intrinsic_returns"])) == 4
    assert a == {**b, "train_wall_s": a["train_wall_s"]}  # everything but the wall time


def test_the_weights_default_to_the_bodys_preset_and_are_settable():
    assert _config(SONAR, {}).intrinsic == PRESETS["nav"].intrinsic
    assert _config("wisardq/EV3Robot-v0", {}).intrinsic == EV3_INTRINSIC
    assert _config("wisardq/EV3Robot-v0", {"intrinsic.block": 3}).intrinsic == replace(EV3_INTRINSIC, block=3.0)
    assert "intrinsic" not in _config(SONAR, {}).to_dict()  # table runs print the config they did before


def test_the_ev3_robot_runs_intrinsic_from_the_cli(capsys):
    assert main(["gym", "wisardq/EV3Robot-v0", "--reward", "intrinsic", "--episodes", "2", "--eval-episodes", "1",
                 "--set", "intrinsic.block=3", "--json"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert '"reward": "intrinsic"' in out and '"block": 3' in out and '"train_mean_intrinsic_return"' in out


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", "CartPole-v1"])
def test_envs_without_body_signals_are_refused_before_training(env_id, capsys):
    assert main(["gym", env_id, "--episodes", "1", "--reward", "intrinsic"]) == 2
    err = capsys.readouterr().err
    assert env_id in err and "'hit' and 'pose'" in err
    assert "Traceback" not in err and "training" not in err


def test_bad_intrinsic_settings_exit_2_naming_the_key(capsys):
    assert main(["gym", SONAR, "--episodes", "1", "--reward", "intrinsic", "--set", "intrinsic.block=-1"]) == 2
    assert "intrinsic.block" in capsys.readouterr().err
    assert main(["gym", SONAR, "--episodes", "1", "--set", "intrinsic.bogus=1"]) == 2
    assert "intrinsic.bogus" in capsys.readouterr().err


@pytest.mark.parametrize(("before", "after", "want"), [
    ((0.0, 0.0, 90.0), (0.03, 0.04, 90.0), (0.05, 0.0)),
    ((1.0, 1.0, 350.0), (1.0, 1.0, 5.0), (0.0, 15.0)),  # across 0 / 360
    ((1.0, 1.0, 5.0), (1.0, 1.0, 350.0), (0.0, -15.0)),
    ((1.0, 1.0, 0.0), (1.0, 1.0, 180.0), (0.0, 180.0)),  # (-180, 180]
    ((1.0, 1.0, 180.0), (1.0, 1.0, 0.0), (0.0, 180.0)),
])  # fmt: skip
def test_the_odometry_comes_from_the_change_of_pose(before, after, want):
    assert pose_change(before, after) == pytest.approx(want)
