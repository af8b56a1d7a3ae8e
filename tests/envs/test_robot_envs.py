"""wisardq/SonarRobot-v0 and wisardq/EV3Robot-v0: Gymnasium's contract, the paper's rules, the vector env."""

import os
import subprocess
import sys

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # no window system in tests

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import wisardq.envs
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.encoding import encode_ev3, encode_sonar13
from wisardq.loop.session import resolve_world, simulate
from wisardq.rl.rewards import TABLE2_SIM

IDS = [wisardq.envs.SONAR_ID, wisardq.envs.EV3_ID]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("observation", ["ranges", "bits"])
def test_check_env_passes(env_id, observation):
    env = gym.make(env_id, observation=observation, render_mode="rgb_array")
    check_env(env.unwrapped)
    assert isinstance(env.action_space, gym.spaces.Discrete) and env.action_space.n == 3
    if observation == "bits":
        assert env.observation_space == gym.spaces.MultiBinary(30)


def test_spaces_and_observations():
    env = gym.make(wisardq.envs.SONAR_ID)
    assert env.observation_space.shape == (13,) and env.observation_space.dtype == np.float32
    assert float(env.observation_space.high[0]) == pytest.approx(1.5)
    obs, info = env.reset(seed=0)
    assert np.array_equal(info["bits"], encode_sonar13(obs.astype(np.float64), 0.08))
    ev3 = gym.make(wisardq.envs.EV3_ID)
    obs, info = ev3.reset(seed=0)
    assert obs.shape == (3,) and 0 <= obs[0] <= 255
    assert np.array_equal(info["bits"], encode_ev3(float(obs[0]), bool(obs[1]), bool(obs[2]), 30.0))


@pytest.mark.parametrize(("env_id", "steps"), [(wisardq.envs.SONAR_ID, 500), (wisardq.envs.EV3_ID, 250)])
def test_continuing_task_truncated_at_the_papers_cycles(env_id, steps):
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == steps
    env.reset(seed=0)
    env.action_space.seed(0)
    for t in range(1, steps + 1):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert not terminated
        assert truncated == (t == steps)


def rollout(env, seed, n, action_seed=7, options=None):
    obs, info = env.reset(seed=seed, options=options)
    rng = np.random.default_rng(action_seed)
    out = [(obs.copy(), 0.0, info["pose"].copy())]
    for _ in range(n):
        obs, r, _, _, info = env.step(int(rng.integers(3)))
        out.append((obs.copy(), r, info["pose"].copy()))
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout_and_seeds_matter_with_random_start(env_id):
    a = rollout(gym.make(env_id, random_start=True), 11, 200)
    b = rollout(gym.make(env_id, random_start=True), 11, 200)
    c = rollout(gym.make(env_id, random_start=True), 12, 200)
    for (oa, ra, pa), (ob, rb, pb) in zip(a, b, strict=True):
        assert np.array_equal(oa, ob) and ra == rb and np.array_equal(pa, pb)
    assert not np.array_equal(a[0][2], c[0][2])  # another seed, another start pose


def test_start_pose_is_the_worlds_unless_random():
    env = gym.make(wisardq.envs.SONAR_ID)
    _, info = env.reset(seed=5)
    assert tuple(info["pose"]) == pytest.approx(resolve_world("env1").start)
    _, info = env.reset(seed=5, options={"random_start": True})
    assert tuple(info["pose"]) != pytest.approx(resolve_world("env1").start)
    _, info = env.reset(options={"pose": (1.0, 1.0, 90.0)})
    assert tuple(info["pose"]) == pytest.approx((1.0, 1.0, 90.0))
    with pytest.raises(ValueError, match="not free"):
        env.reset(options={"pose": (2.0, 0.5, 0.0)})  # on the inner wall
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"start": 1})


def test_reward_is_table2_with_last_spin():
    env = gym.make(wisardq.envs.SONAR_ID)
    env.reset(seed=0)
    rewards = [env.step(a)[1] for a in (1, 1, 2, 0, 2, 1)]
    t = TABLE2_SIM
    # first spin counts as "same"; a forward move in between keeps the last spin
    assert rewards == [t.spin_same, t.spin_same, t.spin_opposite, t.forward, t.spin_same, t.spin_opposite]
    env.reset(options={"pose": (0.18, 2.0, 180.0)})  # facing the left wall, 3 cm away
    _, r, _, _, info = env.step(0)
    assert info["hit"] and r == t.hit
    assert tuple(info["pose"]) == pytest.approx((0.18, 2.0, 180.0))  # the blocked move was undone


@pytest.mark.parametrize(("env_id", "world", "kind", "name"), [
    (wisardq.envs.SONAR_ID, "env1", "sonar13", "paper-sim"), (wisardq.envs.EV3_ID, "ev3-arena", "ev3", "paper-ev3"),
])  # fmt: skip
def test_the_papers_agent_on_the_bits_env_is_wisardq_run(env_id, world, kind, name):
    cycles = 300
    ref = simulate(resolve_world(world), kind, cycles, 4)
    env = gym.make(env_id, observation="bits")
    agent = SelfLearningAgent(preset(name).with_seed(4))
    obs, info = env.reset(seed=4)
    agent.start(obs.astype(np.uint8))
    poses, actions, hits = [info["pose"]], [], []
    for _ in range(cycles):
        a = agent.act()
        obs, _, _, _, info = env.step(a)
        agent.feedback(a, info["hit"], obs.astype(np.uint8))
        poses.append(info["pose"])
        actions.append(a)
        hits.append(info["hit"])
    assert actions == ref.trace.actions.tolist()
    assert hits == ref.trace.hits.tolist()
    assert np.array_equal(np.array(poses), ref.trace.poses)
    assert np.array_equal(agent.q.q_values(), ref.agent.q.q_values())
    assert sum(hits) > 0 and agent.n_states > 1


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("observation", ["ranges", "bits"])
def test_vector_env_equals_n_single_envs(env_id, observation):
    n, steps = 5, 7  # short episodes so autoreset is crossed twice
    kw = {"observation": observation, "random_start": True, "max_episode_steps": steps}
    vec = gym.make_vec(env_id, num_envs=n, **kw)
    assert type(vec).__name__.endswith("VectorEnv") and "Sync" not in type(vec).__name__
    ref = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **kw)
    o1, i1 = vec.reset(seed=21)
    o2, i2 = ref.reset(seed=21)
    assert np.array_equal(o1, o2) and np.array_equal(i1["pose"], i2["pose"])
    rng = np.random.default_rng(0)
    truncs = 0
    for _ in range(3 * steps + 2):
        a = rng.integers(0, 3, size=n)
        s1, s2 = vec.step(a), ref.step(a)
        for x, y in zip(s1[:4], s2[:4], strict=True):
            assert np.array_equal(x, y)
        assert np.array_equal(s1[4]["pose"], s2[4]["pose"]) and np.array_equal(s1[4]["hit"], s2[4]["hit"])
        truncs += int(s1[3].sum())
    assert truncs == 3 * n
    assert vec.observation_space == ref.observation_space


def test_render_rgb_and_human():
    env = gym.make(wisardq.envs.SONAR_ID, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    env.step(1)
    assert not np.array_equal(frame, env.render())  # the robot turned
    human = gym.make(wisardq.envs.EV3_ID, render_mode="human")
    human.reset(seed=0)
    assert human.render() is None
    human.step(0)
    human.close()


def test_bad_arguments():
    with pytest.raises(ValueError, match="observation"):
        gym.make(wisardq.envs.SONAR_ID, observation="pixels")
    with pytest.raises(ValueError, match="render_mode"):
        wisardq.envs.SonarRobotEnv(render_mode="ascii")
    with pytest.raises(ValueError, match="rgb_array"):
        wisardq.envs.SonarRobotVectorEnv(2, render_mode="human")
    with pytest.raises(ValueError, match="step_m"):
        gym.make(wisardq.envs.SONAR_ID, step_m=0.5)
    with pytest.raises(ValueError, match="touch_reach_m"):
        gym.make(wisardq.envs.SONAR_ID, touch_reach_m=0.1)
    env = gym.make(wisardq.envs.SONAR_ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.unwrapped.step(3)


def test_import_wisardq_stays_light_and_module_prefixed_ids_work():
    code = (
        "import sys, wisardq, wisardq.agent, wisardq.loop.session\n"
        "assert 'gymnasium' not in sys.modules and 'pygame' not in sys.modules\n"
        "import gymnasium as gym\n"
        "env = gym.make('wisardq.envs:wisardq/SonarRobot-v0')\n"
        "print(env.reset(seed=0)[0].shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(13,)"
