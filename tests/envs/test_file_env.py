"""``wisardq/RobotFile-v0`` (issue 27): a robot file's robot through Gymnasium, its spaces sized from the file,
stepping as ``wisardq run --robot FILE`` does cycle for cycle; ``robot=`` on the paper envs for their own kind."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import wisardq.envs  # noqa: F401 - registers the ids
from robot_files import MINIMAL_ROBOT
from wisardq.config.presets import FILE_ROBOT, NAV_REWARDS
from wisardq.envs import FILE_ID, SONAR_ID
from wisardq.errors import RobotFileError
from wisardq.loop.session import Session, resolve_world
from wisardq.sim.robot_file import load_robot

MINIMAL = MINIMAL_ROBOT


def _run_trace(robot: str, seed: int, cycles: int):
    session = Session.start(resolve_world("env1"), FILE_ROBOT, cycles, [seed], preset_name="nav",
                            robot_def=load_robot(robot))  # fmt: skip
    while not session.finished:
        session.advance(500)
    return session.finish()[0].trace


@pytest.mark.parametrize("robot", ["sonar13-fine", "my-bot"])
def test_the_env_steps_as_wisardq_run_with_the_robot_file(robot, tmp_path):
    path = tmp_path / "my-bot.yaml"
    path.write_text(MINIMAL)
    name = robot if robot != "my-bot" else str(path)
    trace = _run_trace(name, seed=4, cycles=1200)
    assert trace.hits.sum() > 0 and (trace.actions == 0).sum() > 0  # the replay tests hits and moves
    env = gym.make(FILE_ID, robot=name, preset="nav", max_episode_steps=None).unwrapped
    env.reset(seed=4)  # the world's start pose, and the noise of --seed 4
    assert np.array_equal(env.body.pose_array, trace.poses[0])
    for i, action in enumerate(trace.actions):
        _obs, r, _term, _trunc, info = env.step(int(action))
        assert np.array_equal(info["pose"], trace.poses[i + 1]) and info["hit"] == bool(trace.hits[i]), i
        assert r == trace.rewards[i], i


def test_the_spaces_are_sized_from_the_file_and_check_env_passes(tmp_path):
    path = tmp_path / "my-bot.yaml"
    path.write_text(MINIMAL)
    env = gym.make(FILE_ID, robot=str(path))
    assert env.observation_space == gym.spaces.MultiBinary(8)  # 2 sonars x 4 levels
    ranges = gym.make(FILE_ID, robot="sonar13-fine", observation="ranges")
    assert ranges.observation_space.shape == (13,)
    assert gym.make(FILE_ID, robot="sonar13-fine").observation_space.n == 104
    check_env(env.unwrapped, skip_render_check=True)
    assert gym.make(FILE_ID, robot=str(path), preset="nav").unwrapped.reward_table == NAV_REWARDS


def test_the_same_seed_gives_the_same_noisy_readings():
    def readings(seed: int) -> list[np.ndarray]:
        env = gym.make(FILE_ID, robot="sonar13-fine", observation="ranges")
        out = [env.reset(seed=seed)[0]]
        out += [env.step(i % 3)[0] for i in range(50)]
        return out

    a, b, c = readings(1), readings(1), readings(2)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c, strict=True))  # the noise is the seed's


def test_paper_envs_take_their_own_robot_files_and_refuse_others_by_name(tmp_path):
    assert gym.make(SONAR_ID, robot="sonar13", preset="nav").unwrapped.cfg.robot.beam_deg == 15.0
    with pytest.raises(ValueError, match=r"sonar13-fine.*wisardq/RobotFile-v0"):
        gym.make(SONAR_ID, robot="sonar13-fine")
    with pytest.raises(ValueError, match=r"'ev3'.*wisardq/EV3Robot-v0"):
        gym.make(SONAR_ID, robot="ev3")
    bad = tmp_path / "bad.yaml"
    bad.write_text(MINIMAL.replace("radius_m", "radius"))
    with pytest.raises(RobotFileError, match=r"bad\.yaml:2: radius"):  # the file, the line and the key
        gym.make(FILE_ID, robot=str(bad))


def test_wisardq_gym_takes_a_robot_file(capsys, tmp_path):
    from wisardq.cli import main

    path = tmp_path / "my-bot.yaml"
    path.write_text(MINIMAL)
    assert main(["gym", FILE_ID, "--robot", str(path), "--steps", "600", "--window", "200", "--eval-episodes", "1",
                 "--set", "w_min=0.5", "--set", "w_max=1.0", "--json"]) == 0  # 8 bits: 4 RAMs, a window that fits
    out = capsys.readouterr().out
    assert '"robot":' in out and "my-bot.yaml" in out and '"hit_rate"' in out
    assert main(["gym", SONAR_ID, "--robot", "sonar13-fine", "--steps", "10"]) == 2
    assert "wisardq/RobotFile-v0" in capsys.readouterr().err
    assert main(["gym", FILE_ID, "--robot", str(path), "--env-arg", f"robot={path}", "--steps", "10"]) == 2
