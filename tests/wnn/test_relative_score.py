"""AutoWiSARD's optional relative score (ClusWiSARD's normalisation): the rule, ties, what it learns."""

from dataclasses import replace

import numpy as np
import pytest
from sklearn.datasets import load_digits

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.loop.session import SIM_STREAM, resolve_world, simulate
from wisardq.rng import derive_seed
from wisardq.sim.robot import SimRobot
from wisardq.wnn import AutoWiSARD


def test_a_class_seen_once_scores_its_response():
    aw = AutoWiSARD(score="relative", seed=4)
    x = np.random.default_rng(0).integers(0, 2, 30)
    aw.learn(x)
    assert aw.scores(x).tolist() == [15.0] == aw.response(x).tolist()


def test_rarely_seen_cells_count_for_less():
    aw = AutoWiSARD(8, 2, w_min=0.25, w_max=1.0, score="relative", seed=0)  # N = 4 RAMs
    x = np.zeros(8, dtype=np.uint8)
    aw.learn(x)  # class 0 holds 1 in each addressed cell (address 0 of every RAM)
    aw.rams[:, 0, 0] = [5, 5, 1, 0]
    assert aw.response(x).tolist() == [3]
    assert aw.scores(x).tolist() == [pytest.approx(11 / 5)]
    assert AutoWiSARD(8, 2, w_min=0.25, w_max=1.0, seed=0).config.score == "fired"


def test_ties_go_to_the_lowest_index_and_the_decision_uses_the_score():
    aw = AutoWiSARD(8, 2, w_min=0.25, w_max=1.0, max_classes=3, score="relative", seed=0)
    x = np.zeros(8, dtype=np.uint8)
    aw.learn(x)
    aw.learn(np.ones(8, dtype=np.uint8))
    aw.rams[:, 0, 1] = 1  # class 1 now answers x exactly as class 0 does
    assert aw.classify(x) == 0
    aw.rams[:, 0, 0] = [4, 4, 1, 1]  # class 0 now scores 10 / 4 = 2.5
    assert aw.classify(x) == 1  # class 1 scores 4
    aw.rams[:, 0, 1] = [3, 3, 3, 0]  # class 1 scores 3 (response 3), class 0 2.5 (response 4)
    assert aw.learn(x) == (1, "trained")  # by the response, class 0 would have recognized x


def purity(states, y):
    return sum(np.bincount(y[states == c]).max() for c in np.unique(states)) / len(y)


@pytest.mark.parametrize("k", [10, 30])
def test_relative_score_clusters_digits_where_the_response_cannot(k):
    x, y = load_digits(return_X_y=True)
    bits = (x > 7).astype(np.uint8)
    result = {}
    for score in ("fired", "relative"):
        aw = AutoWiSARD(64, 2, w_min=0.8, w_max=1.0, max_classes=k, score=score, seed=0)
        aw.learn_many(bits)
        assert aw.n_classes == k
        result[score] = purity(aw.classify_many(bits), y)
    # With the class cap reached, the response lets the oldest classes answer everything.
    assert result["relative"] > 0.6
    assert result["relative"] > result["fired"] + 0.3


def test_fused_rollout_honours_the_relative_score():
    cfg = preset("paper-sim").with_seed(1)
    cfg = replace(cfg, autowisard=replace(cfg.autowisard, score="relative"))
    world = resolve_world("env1")
    fused = simulate(world, "sonar13", 600, 1, config=cfg)
    agent = SelfLearningAgent(cfg)
    cycles = agent.run(SimRobot(world, "sonar13", seed=derive_seed(1, SIM_STREAM)), 600)
    assert [c.next_state for c in cycles] == fused.trace.states[1:].tolist()
    assert np.array_equal(agent.autowisard.rams, fused.agent.autowisard.rams)
    plain = simulate(world, "sonar13", 600, 1, config=preset("paper-sim").with_seed(1))
    assert not np.array_equal(plain.trace.states, fused.trace.states)  # the option changes the run


def test_unknown_score_is_a_clear_error():
    with pytest.raises(ValueError, match="score must be one of 'fired', 'relative', got 'loud'"):
        AutoWiSARD(score="loud")
