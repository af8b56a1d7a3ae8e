"""AutoWiSARDQAgent on any Discrete-action Gymnasium env: encoders from the space, learning, determinism."""

import dataclasses
import json
import re
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from wisardq.cli import main
from wisardq.cli.commands.gym import episodes_needed
from wisardq.config.presets import EV3_INTRINSIC, PRESETS
from wisardq.encoding import ThermometerEncoder
from wisardq.errors import UsageError
from wisardq.hybrid import (
    DEFAULT_CONFIG,
    GYM_PRESETS,
    AutoWiSARDQAgent,
    BoxEncoder,
    DiscreteEncoder,
    HybridConfig,
    MultiBinaryEncoder,
    config_for,
    make_encoder,
)
from wisardq.rl.intrinsic import IntrinsicConfig
from wisardq.rl.qlearning import QConfig, QLearner


def test_encoders_follow_the_space():
    box = spaces.Box(np.array([-1.0, 0.0, 5.0]), np.array([1.0, 10.0, 6.0]), dtype=np.float64)
    enc = make_encoder(box, resolution=(4, 0, 3))
    assert isinstance(enc, BoxEncoder) and enc.bits == 7  # dimension 1 dropped
    x = np.array([0.3, 7.0, 5.9])
    want = np.concatenate([ThermometerEncoder([-1.0], [1.0], 4)(x[:1]), ThermometerEncoder([5.0], [6.0], 3)(x[2:])])
    assert np.array_equal(enc(x), want)
    d = make_encoder(spaces.Discrete(5, start=2), copies=2)
    assert isinstance(d, DiscreteEncoder) and d.bits == 10
    assert np.array_equal(d(4), np.array([0, 0, 1, 0, 0] * 2))
    mb = make_encoder(spaces.MultiBinary(30))
    assert isinstance(mb, MultiBinaryEncoder) and np.array_equal(mb(np.ones(30, np.int8)), np.ones(30, np.uint8))
    both = make_encoder(spaces.Dict({"a": spaces.Discrete(3), "b": spaces.MultiBinary(2)}))
    assert np.array_equal(both({"a": 1, "b": np.array([1, 1])}), [0, 1, 0, 1, 1])


def test_unbounded_box_needs_bounds():
    box = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
    with pytest.raises(ValueError, match="dimension 0 of the Box is unbounded"):
        make_encoder(box)
    enc = make_encoder(box, resolution=2, bounds=[(-1.0, 1.0), (0.0, 3.0)])
    assert enc(np.array([5.0, 1.5])).tolist() == [1, 1, 1, 0]
    with pytest.raises(ValueError, match="Discrete action space"):
        AutoWiSARDQAgent(spaces.Discrete(3), spaces.Box(-1, 1, (1,)))


def test_terminal_update_does_not_bootstrap():
    q = QLearner(QConfig(alpha=0.5, gamma=0.9, n_actions=2, max_states=2), actions=("0", "1"))
    q.ensure_state(1)
    q.table[1] = [10.0, 4.0]
    q.update_terminal(0, 1, 1.0)
    assert q.table[0, 1] == 0.5  # 0 + 0.5 * (1 - 0)
    q.update(0, 0, 1.0, 1)
    assert q.table[0, 0] == pytest.approx(0.5 * (1.0 + 0.9 * 10.0))


def test_schedules():
    lin = HybridConfig(epsilon_start=1.0, epsilon_end=0.1, decay_episodes=10, schedule="linear")
    assert [lin.epsilon(e) for e in (0, 5, 10, 50)] == pytest.approx([1.0, 0.55, 0.1, 0.1])
    exp = HybridConfig(epsilon_start=1.0, epsilon_end=0.01, decay_episodes=2, schedule="exponential")
    assert [exp.epsilon(e) for e in (0, 1, 2)] == pytest.approx([1.0, 0.1, 0.01])
    assert HybridConfig().epsilon(123) == 0.1  # Table 3's constant epsilon
    with pytest.raises(ValueError, match="schedule"):
        HybridConfig(schedule="cosine")


@pytest.mark.parametrize(("fields", "message"), [
    ({"schedule": "cosine"}, "schedule must be one of constant, linear, exponential, got 'cosine'"),
    ({"reward": "loud"}, "reward must be one of table, intrinsic, got 'loud'"),
    ({"state_maker": 3}, "state_maker must be one of autowisard, cluswisard, kmeans, leader, exact, got 3"),
    ({"learner": "nope"}, "learner must be one of q, sarsa, expected-sarsa, q-lambda, dyna-q, got 'nope'"),
    ({"score": "loud"}, "score must be one of fired, relative, got 'loud'"),
    ({"alpha": 1.5}, "alpha must be in [0, 1], got 1.5"),
    ({"gamma": float("nan")}, "gamma must be in [0, 1], got nan"),
    ({"epsilon_start": "0.1"}, "epsilon_start must be in [0, 1], got '0.1'"),
    ({"epsilon_end": -0.1}, "epsilon_end must be in [0, 1], got -0.1"),
    ({"alpha_end": 2.0}, "alpha_end must be in [0, 1], got 2.0"),
    ({"decay_episodes": 0}, "decay_episodes must be an integer >= 1, got 0"),
    ({"episodes": 2.5}, "episodes must be an integer >= 1, got 2.5"),
    ({"intrinsic": {"bogus": 1}}, "intrinsic.bogus: unknown; expected block, cell_m, decay, novelty, place, slots"),
    ({"intrinsic": {"block": -1}}, "intrinsic.block must be a number in [0, 1e6], got -1"),
    ({"intrinsic": 3}, "intrinsic must be an IntrinsicConfig or a dict of its fields, got 3"),
    ({"radius": -1}, "radius must be a whole number of bits >= 0, got -1"),
    ({"lambda_": 2}, "lambda_ must be a number in [0, 1], got 2"),
    ({"planning_steps": -3}, "planning_steps must be an integer in [0, 1000], got -3"),
    ({"alpha": 2.0, "episodes": 0}, "alpha must be in [0, 1], got 2.0; episodes must be an integer >= 1, got 0"),
])  # fmt: skip
def test_config_refusals_name_the_field_and_what_it_takes(fields, message):
    with pytest.raises(UsageError) as refused:
        HybridConfig(**fields)
    assert str(refused.value) == message
    assert isinstance(refused.value, ValueError)  # as before the rules were pydantic's
    with pytest.raises(UsageError, match=re.escape(message)):
        replace(DEFAULT_CONFIG, **fields)  # replace checks too


def test_config_keeps_its_values_and_is_a_frozen_dataclass():
    cfg = HybridConfig(alpha=1, epsilon_start=1, resolution=(0, 3), intrinsic={"block": 3})
    assert cfg.alpha == 1 and type(cfg.alpha) is int  # as given: --set alpha=1 prints 1
    assert cfg.intrinsic == IntrinsicConfig(block=3) and cfg.to_dict()["resolution"] == (0, 3)
    assert HybridConfig(notes="a") == HybridConfig(notes="b") and hash(HybridConfig(notes="a")) == hash(HybridConfig())
    assert replace(cfg, alpha=0.5) != cfg
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.alpha = 0.2  # type: ignore[misc]
    assert HybridConfig(**{**config_for("CartPole-v1").to_dict()}) == config_for("CartPole-v1")


def test_the_presets_are_defined_once_and_read_only():
    assert list(GYM_PRESETS) == ["FrozenLake-v1", "CartPole-v1", "wisardq/SonarRobot-v0", "wisardq/EV3Robot-v0"]
    with pytest.raises(TypeError):
        GYM_PRESETS["Taxi-v3"] = DEFAULT_CONFIG  # type: ignore[index]
    assert GYM_PRESETS["wisardq/SonarRobot-v0"] == replace(DEFAULT_CONFIG, intrinsic=PRESETS["nav"].intrinsic)
    assert GYM_PRESETS["wisardq/EV3Robot-v0"] == replace(DEFAULT_CONFIG, intrinsic=EV3_INTRINSIC)
    assert config_for("Taxi-v3") is DEFAULT_CONFIG and config_for("CartPole-v1") is GYM_PRESETS["CartPole-v1"]


def test_the_agent_loop_is_start_act_feedback_as_the_robot_agents():
    cfg = HybridConfig(**{**config_for("FrozenLake-v1").to_dict(), "decay_episodes": 20})
    env = gym.make("FrozenLake-v1", is_slippery=False)
    trained = AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=4)
    result = trained.train(env, 30, seed=4)
    by_hand = AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=4)
    with pytest.raises(RuntimeError, match=r"call start\(\)"):
        by_hand.act()
    env = gym.make("FrozenLake-v1", is_slippery=False)
    returns = []
    for ep in range(30):
        by_hand.set_rates(cfg.epsilon(ep), cfg.alpha_at(ep))
        obs, _ = env.reset(seed=4 if ep == 0 else None)
        s, event = by_hand.start(obs)
        assert s == by_hand.state and isinstance(event, str)
        total, done = 0.0, False
        while not done:
            a = by_hand.act()
            obs, r, terminated, truncated, _ = env.step(a)
            learned, s, _ = by_hand.feedback(a, obs, float(r), bool(terminated))
            assert learned == r and s == by_hand.state  # table mode: the environment's reward
            total, done = total + float(r), bool(terminated or truncated)
        returns.append(total)
    assert returns == result.returns and np.array_equal(by_hand.q.q_values(), trained.q.q_values())


def test_frozenlake_slippery_is_learned():
    # docs/gym.md promises a greedy success rate >= 0.70 (the optimum of slippery 4x4 is ~0.74). The
    # full budget is 10,000 episodes; 4,000 with the anneal over 3,000 already reach it (0.743 for
    # seed 0, 1,000 greedy episodes), in a few seconds.
    env = gym.make("FrozenLake-v1")
    cfg = HybridConfig(**{**config_for("FrozenLake-v1").to_dict(), "decay_episodes": 3000})
    agent = AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=0)
    before = agent.evaluate(gym.make("FrozenLake-v1"), 200)
    assert before.success_rate == 0.0  # an empty table always goes left
    agent.train(env, 4000)
    assert agent.n_states == 16  # every cell its own class (W_min = 0.9 N)
    after = agent.evaluate(gym.make("FrozenLake-v1"), 1000)
    assert after.success_rate >= 0.70


def test_cartpole_learns_beyond_chance_and_is_deterministic():
    def run(seed):
        env = gym.make("CartPole-v1")
        cfg = HybridConfig(**{**config_for("CartPole-v1").to_dict(), "decay_episodes": 40})
        agent = AutoWiSARDQAgent(env.observation_space, env.action_space, cfg, seed=seed)
        untrained = agent.evaluate(gym.make("CartPole-v1"), 5, seed=seed).mean_return
        tr = agent.train(env, 80, seed=seed)
        return untrained, tr, agent.evaluate(gym.make("CartPole-v1"), 5, seed=seed).mean_return

    u, tr, ev = run(2)
    assert u < 20  # always pushing one way drops the pole in ~10 steps
    assert ev > 50  # after 80 episodes the greedy policy balances several times longer
    _, tr2, ev2 = run(2)
    assert tr2.returns == tr.returns and ev2 == ev


def test_episodes_needed():
    assert episodes_needed([0.0] * 5 + [1.0] * 10, 0.5, window=4) == 7
    assert episodes_needed([0.0] * 10, 0.5, window=4) is None
    assert episodes_needed([1.0] * 10, None) is None


def test_gym_command_json(capsys):
    rc = main(["gym", "FrozenLake-v1", "--episodes", "50", "--eval-episodes", "10", "--seed", "2", "--json",
               "--env-arg", "is_slippery=false", "--set", "decay_episodes=40"])  # fmt: skip
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["env_id"] == "FrozenLake-v1" and out["config"]["decay_episodes"] == 40
    (s,) = out["seeds"]
    assert s["seed"] == 2 and s["train_episodes"] == 50 and s["eval_episodes"] == 10
    assert 0 <= s["eval_success_rate"] <= 1 and s["states"] >= 1 and s["model_bytes"] > 0


def test_gym_command_passes_the_score_to_autowisard(capsys):
    rc = main(["gym", "FrozenLake-v1", "--episodes", "20", "--eval-episodes", "5", "--json",
               "--env-arg", "is_slippery=false", "--set", "score=relative"])  # fmt: skip
    assert rc == 0
    assert json.loads(capsys.readouterr().out)["config"]["score"] == "relative"
    env = gym.make("FrozenLake-v1")
    agent = AutoWiSARDQAgent(env.observation_space, env.action_space, HybridConfig(score="relative"))
    assert agent.state_maker.config.score == "relative"


@pytest.mark.parametrize("argv", [
    ["gym", "NoSuchEnv-v0"], ["gym", "Pendulum-v1", "--episodes", "1"], ["gym", "CartPole-v1", "--set", "nope=1"],
    ["gym", "CartPole-v1", "--set", "schedule=cosine"], ["gym", "CartPole-v1", "--set", "resolution=8"],
    ["gym", "CartPole-v1", "--env-arg", "wind=1", "--episodes", "1"], ["gym", "CartPole-v1", "--set", "gamma"],
    ["gym", "CartPole-v1", "--set", "score=loudest"],
    ["gym", "FrozenLake-v1", "--env-arg", 'map_name="9x9"', "--episodes", "1"],
    ["gym", "wisardq/SonarRobot-v0", "--env-arg", 'rewards={"hit": -5}', "--episodes", "1"],
    ["gym", "wisardq/SonarRobot-v0", "--env-arg", 'preset="nav-ev3"', "--episodes", "1"],
])  # fmt: skip
def test_gym_command_bad_input_exits_2(argv, capsys):
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err
