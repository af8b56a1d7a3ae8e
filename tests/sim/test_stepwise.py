"""Every pairing of state maker and learner runs (issue 16): the fused rollout and the cycle-by-cycle
path agree bit for bit where both run, every pairing learns, and its knowledge continues exactly."""

import dataclasses
import itertools

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.loop.rollout import RECORDS, AgentArrays, run_batch
from wisardq.loop.session import make_robot, resolve_world, simulate, simulate_batch
from wisardq.loop.stepwise import run_stepwise
from wisardq.rl.learners import LEARNERS
from wisardq.wnn.state_makers import STATE_MAKERS

PAIRINGS = list(itertools.product(STATE_MAKERS, LEARNERS))


def pairing(base: str, maker: str, learner: str, **changes):
    cfg = dataclasses.replace(preset(base), state_maker=maker, learner=learner, **changes)
    if maker == "kmeans":  # k = the cap: a small k, so centres really move
        cfg = dataclasses.replace(cfg, autowisard=dataclasses.replace(cfg.autowisard, max_classes=32),
                                  qlearning=dataclasses.replace(cfg.qlearning, max_states=32))  # fmt: skip
    return cfg


@pytest.mark.parametrize("base", ["paper-sim", "nav", "nav-ev3"])
@pytest.mark.parametrize("maker", ["autowisard", "cluswisard"])
@pytest.mark.parametrize("reward", ["table", "intrinsic"])
def test_stepwise_path_equals_the_fused_rollout(base, maker, reward):
    cfg = pairing(base, maker, "q", reward=reward)
    world = resolve_world("env1")
    pairs = []
    for _ in range(2):
        agent = SelfLearningAgent(cfg.with_seed(9))
        pairs.append((agent, make_robot(world, cfg.robot, 9, None, base)))
    (fused_agent, fused_robot), (step_agent, step_robot) = pairs
    arrays = AgentArrays.stack([fused_agent], [fused_robot])
    fused = run_batch(world.index, arrays, 700)
    arrays.unstack([fused_agent], [fused_robot])
    step = run_stepwise([step_agent], [step_robot], 700)
    for name in RECORDS:
        assert np.array_equal(getattr(fused, name), getattr(step, name)), name
    assert knowledge.to_dict(fused_agent) == knowledge.to_dict(step_agent)


@pytest.mark.parametrize(("maker", "learner"), PAIRINGS)
def test_every_pairing_learns_to_avoid_walls(maker, learner):
    runs = simulate_batch(resolve_world("env1"), "sonar13", 6000, [100, 101, 102, 103], preset_name="nav",
                          config=pairing("nav", maker, learner))  # fmt: skip
    first = np.mean([r.trace.hits[:1000].mean() for r in runs])
    last = np.mean([r.trace.hits[-1000:].mean() for r in runs])
    forward = np.mean([((r.trace.actions[-1000:] == 0) & ~r.trace.hits[-1000:]).mean() for r in runs])
    assert last < 0.7 * first and forward > 0.6


@pytest.mark.parametrize(("maker", "learner"), PAIRINGS)
def test_knowledge_of_every_pairing_continues_exactly(maker, learner, tmp_path):
    cfg = pairing("paper-sim", maker, learner, reward="intrinsic" if learner == "sarsa" else "table")
    world = resolve_world("env2")
    straight = SelfLearningAgent(cfg.with_seed(4))
    robot = make_robot(world, "sonar13", 4)
    straight.run(robot, 800)
    halfway = SelfLearningAgent(cfg.with_seed(4))
    robot2 = make_robot(world, "sonar13", 4)
    halfway.run(robot2, 400)
    path = tmp_path / "k.json"
    knowledge.save(path, halfway)
    resumed = knowledge.load(path)
    resumed.state = halfway.state
    if halfway.intrinsic is not None:  # the place memory belongs to the run (a checkpoint keeps it)
        resumed.intrinsic.load(halfway.intrinsic.to_dict(), "intrinsic")
    resumed.run(robot2, 400)
    assert knowledge.to_dict(resumed) == knowledge.to_dict(straight)


def test_a_run_of_another_pairing_writes_its_run_folder():
    run = simulate(resolve_world("env1"), "sonar13", 300, 1, preset_name="paper-sim",
                   config=pairing("paper-sim", "leader", "dyna-q"))  # fmt: skip
    doc = knowledge.to_dict(run.agent)
    assert doc["state_maker"] == "leader" and doc["learner"] == "dyna-q"
    assert "classes" not in doc["autowisard"] and doc["states"]
    assert run.agent.n_states == len(doc["qlearning"]["table"]) > 1


def test_the_paper_pairing_is_written_without_the_new_keys():
    run = simulate(resolve_world("env1"), "sonar13", 50, 1, preset_name="paper-sim")
    doc = knowledge.to_dict(run.agent)
    assert not {"state_maker", "learner", "reward", "states", "intrinsic"} & doc.keys()
    assert "learner_state" not in doc["qlearning"]
