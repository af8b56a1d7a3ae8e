"""The Gymnasium env at parity with ``wisardq run`` (issue 27, item 3): ``preset=`` gives the run's body,
rewards and threshold, ``rewards=`` takes a plain mapping, ``beam_deg=`` the sonar beams."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import wisardq.envs  # noqa: F401 - registers the ids
from wisardq import resolve_world, simulate
from wisardq.config.presets import NAV_REWARDS
from wisardq.rl.rewards import RewardTable

IDS = {"sonar13": "wisardq/SonarRobot-v0", "ev3": "wisardq/EV3Robot-v0"}


def _replay(env_id: str, world: str, trace, **kwargs) -> tuple[int, int]:
    """Step the env with a run's actions from its start pose: (cycles whose pose or hit differ, whose reward does)."""
    env = gym.make(env_id, world=world, max_episode_steps=None, **kwargs).unwrapped
    env.reset(seed=0, options={"pose": tuple(trace.poses[0])})
    moved = paid = 0
    for i, action in enumerate(trace.actions):
        _obs, reward, _term, _trunc, info = env.step(int(action))
        moved += not (np.array_equal(info["pose"], trace.poses[i + 1]) and info["hit"] == bool(trace.hits[i]))
        paid += reward != trace.rewards[i]
    return moved, paid


@pytest.mark.parametrize(("preset", "robot", "world"), [("nav", "sonar13", "env1"), ("nav-ev3", "ev3", "ev3-arena"),
                                                         ("paper-sim", "sonar13", "env2")])  # fmt: skip
def test_a_preset_env_steps_as_wisardq_run_with_that_preset_cycle_for_cycle(preset, robot, world):
    trace = simulate(resolve_world(world), robot, cycles=1500, seed=5, preset_name=preset).trace
    assert trace.hits.sum() > 0 and (trace.actions == 0).sum() > 0  # the run hit and moved: the replay tests both
    assert _replay(IDS[robot], world, trace, preset=preset) == (0, 0)


def test_without_the_preset_the_rewards_are_the_papers_not_navs():
    trace = simulate(resolve_world("env1"), "sonar13", cycles=600, seed=5, preset_name="nav").trace
    moved, paid = _replay(IDS["sonar13"], "env1", trace)
    assert moved == 0 and paid > 0  # the same moves (sensing does not steer), Table 2's rewards


def test_rewards_as_a_plain_mapping_and_explicit_arguments_win_over_the_preset():
    mine = {"hit": -2.0, "forward": 0.5, "spin_same": -0.1, "spin_opposite": -0.2}
    cfg = gym.make(IDS["sonar13"], preset="nav", rewards=mine, beam_deg=5.0, threshold=0.1).unwrapped.cfg
    assert cfg.reward_table == RewardTable(**mine) and cfg.robot.beam_deg == 5.0 and cfg.threshold == 0.1
    nav = gym.make(IDS["sonar13"], preset="nav").unwrapped.cfg
    assert nav.reward_table == NAV_REWARDS and nav.robot.beam_deg == 15.0


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"preset": "nav-ev3"}, "preset 'nav-ev3' is for the ev3 robot, not sonar13"),
    ({"preset": "fast"}, "unknown preset 'fast'"),
    ({"rewards": {"hit": -1.0}}, "missing forward, spin_opposite, spin_same"),
    ({"rewards": {"hit": -1, "forward": 1, "spin_same": 0, "spin_opposite": 0, "bonus": 1}}, "unknown bonus"),
    ({"rewards": {"hit": "x", "forward": 1, "spin_same": 0, "spin_opposite": 0}}, "rewards.hit must be a finite"),
    ({"rewards": [1, 2, 3, 4]}, "rewards must be a RewardTable or a mapping"),
])  # fmt: skip
def test_bad_presets_and_reward_mappings_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(IDS["sonar13"], **kwargs)


def test_the_vector_env_takes_the_same_preset():
    vec = gym.make_vec(IDS["sonar13"], num_envs=2, vectorization_mode="vector_entry_point", preset="nav")
    assert vec.unwrapped.cfg.reward_table == NAV_REWARDS and vec.unwrapped.cfg.robot.beam_deg == 15.0
