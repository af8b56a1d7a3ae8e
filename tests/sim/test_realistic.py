"""The realistic EV3 body (wisardq.sim.realistic): the ideal body with noise, dropouts, slip and latency."""

import math

import pytest

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.robot import NO_ECHO_CM, EV3Reading
from wisardq.sim.realistic import RealisticEV3, RealisticParams
from wisardq.sim.robot import SimRobot

NONE = RealisticParams(noise_cm=0.0, dropout=0.0, slip=0.0, latency=0.0)


def drive(robot, actions):
    return [(robot.act(a), robot.sense()) for a in actions]


ACTIONS = [0, 0, 1, 0, 2, 0, 0, 1, 1, 0] * 20


def test_without_imperfections_it_is_the_ideal_body_bit_for_bit():
    ideal = SimRobot("ev3-arena", "ev3", seed=3)
    real = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=3), NONE, seed=9)
    assert drive(ideal, ACTIONS) == drive(real, ACTIONS)
    assert ideal.pose == real.pose


def test_the_same_seed_gives_the_same_run():
    a = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=3), seed=4)
    b = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=3), seed=4)
    assert drive(a, ACTIONS) == drive(b, ACTIONS)
    c = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=3), seed=5)
    assert drive(c, ACTIONS) != drive(RealisticEV3(SimRobot("ev3-arena", "ev3", seed=3), seed=4), ACTIONS)


def test_slip_moves_less_than_the_ideal_step_and_never_more():
    real = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=1), RealisticParams(slip=0.5), seed=2)
    moved = [o.moved_m for o, _ in drive(real, [0] * 40) if not o.hit]
    assert moved and all(0.5 * 0.03 - 1e-12 <= m <= 0.03 for m in moved)
    assert min(moved) < 0.025  # some moves really slipped


def test_dropouts_read_no_echo_and_noise_stays_in_range():
    real = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=1), RealisticParams(noise_cm=5.0, dropout=0.3, latency=0.0),
                        seed=2)  # fmt: skip
    ideal = SimRobot("ev3-arena", "ev3", seed=1)
    readings = [real.sense().distance_cm for _ in range(300)]
    exact = ideal.sense()
    assert isinstance(exact, EV3Reading)
    dropped = sum(d == NO_ECHO_CM for d in readings)
    assert 50 <= dropped <= 130  # about 30 % of 300
    heard = [d for d in readings if d != NO_ECHO_CM]
    assert all(0.0 <= d < NO_ECHO_CM for d in heard)
    if exact.distance_cm < NO_ECHO_CM:
        assert abs(sum(heard) / len(heard) - exact.distance_cm) < 1.5  # the noise is centred on the true distance
        assert max(heard) - min(heard) > 5.0


def test_latency_repeats_the_previous_reading():
    real = RealisticEV3(SimRobot("ev3-arena", "ev3", seed=1), RealisticParams(noise_cm=0, dropout=0, slip=0,
                                                                              latency=1.0), seed=2)  # fmt: skip
    first = real.sense()
    for a in (0, 1, 0, 2):
        real.act(a)
        assert real.sense() is first  # never refreshed


def test_bad_parameters_and_bodies_are_refused():
    with pytest.raises(ValueError, match="dropout"):
        RealisticParams(dropout=1.5)
    with pytest.raises(ValueError, match="noise_cm"):
        RealisticParams(noise_cm=math.nan)
    with pytest.raises(ValueError, match="ev3 body"):
        RealisticEV3(SimRobot("env1", "sonar13", seed=0))


def test_an_agent_runs_on_it_and_learns_states():
    agent = SelfLearningAgent(preset("paper-ev3").with_seed(2))
    run = agent.run(RealisticEV3(SimRobot("ev3-arena", "ev3", seed=2), seed=2), 300)
    assert len(run) == 300 and agent.n_states >= 2
