"""The fused rollout is the step-by-step agent, compiled: identical for the same seed; batches too."""

import numpy as np
import pytest

from wisardq.agent import SelfLearningAgent
from wisardq.presets import preset, preset_body
from wisardq.rng import derive_seed
from wisardq.runner import SIM_STREAM, resolve_world, simulate, simulate_batch
from wisardq.sim.robot import SimRobot
from wisardq.sim.rollout import AgentArrays, run_batch


@pytest.mark.parametrize(
    ("world", "kind", "preset_name"),
    [("env1", "sonar13", "paper-sim"), ("ev3-arena", "ev3", "paper-ev3"), ("env2", "sonar13", "nav"),
     ("ev3-arena", "ev3", "nav-ev3")],
)  # fmt: skip
@pytest.mark.parametrize("seed", [0, 3])
def test_fused_equals_step_by_step(world, kind, preset_name, seed):
    w = resolve_world(world)
    fused = simulate(w, kind, 800, seed, preset_name=preset_name)
    agent = SelfLearningAgent(preset(preset_name).with_seed(seed))
    robot = SimRobot(w, kind, seed=derive_seed(seed, SIM_STREAM), **preset_body(preset_name))
    poses = [robot.pose]
    cycles = agent.run(robot, 800, on_cycle=lambda i, c: poses.append(robot.pose))
    assert [c.action for c in cycles] == fused.trace.actions.tolist()
    assert [c.next_state for c in cycles] == fused.trace.states[1:].tolist()
    assert [c.hit for c in cycles] == fused.trace.hits.tolist()
    assert [c.reward for c in cycles] == fused.trace.rewards.tolist()
    assert np.array_equal(np.array(poses), fused.trace.poses)
    assert np.array_equal(agent.q.q_values(), fused.agent.q.q_values())
    assert np.array_equal(agent.autowisard.rams, fused.agent.autowisard.rams)
    assert agent.event_counts() == fused.agent.event_counts()
    assert agent.q.steps == fused.agent.q.steps == 800  # the epsilon schedule's clock
    assert fused.agent.n_states > 1  # something was learned


def test_chunked_equals_one_call():
    w = resolve_world("env1")
    one = simulate_batch(w, "sonar13", 1000, [5], chunk=1000)[0]
    chunked = simulate_batch(w, "sonar13", 1000, [5], chunk=137)[0]
    for field in ("states", "events", "n_classes", "actions", "hits", "rewards", "poses", "scores"):
        assert np.array_equal(getattr(one.trace, field), getattr(chunked.trace, field)), field


def test_batch_equals_single_runs():
    w = resolve_world("env1")
    seeds = [0, 1, 2, 9]
    batch = simulate_batch(w, "sonar13", 600, seeds)
    for seed, run in zip(seeds, batch, strict=True):
        single = simulate(w, "sonar13", 600, seed)
        assert np.array_equal(run.trace.states, single.trace.states)
        assert np.array_equal(run.trace.poses, single.trace.poses)
        assert np.array_equal(run.agent.q.q_values(), single.agent.q.q_values())
    assert len({r.trace.actions.tobytes() for r in batch}) == len(seeds)  # seeds really differ


def test_unrecorded_batch_ends_in_the_same_state():
    w = resolve_world("env1")
    agents = [SelfLearningAgent(preset("paper-sim").with_seed(s)) for s in (1, 2)]
    robots = [SimRobot(w, "sonar13", seed=s) for s in (1, 2)]
    a = AgentArrays.stack(agents, robots)
    b = AgentArrays.stack(agents, robots)
    run_batch(w.index, a, 500, record=True)
    run_batch(w.index, b, 500, record=False)
    assert np.array_equal(a.tables, b.tables) and np.array_equal(a.poses, b.poses)


def test_winning_scores_are_recorded_and_agree_with_the_events():
    """The trace's score is the best class's response: recognised steps score >= W_max, created ones <= W_min
    (or below the control's need), trained ones inside the window."""
    run = simulate(resolve_world("env1"), "sonar13", 3000, 4)
    cfg = run.agent.autowisard.config
    s, e = run.trace.scores, run.trace.events
    assert s[0] == -1  # the very first reading had no class to answer it
    assert np.all(s[1:] >= 0) and np.all(s[1:] <= cfg.rams)
    assert np.all(s[e == 2] >= cfg.w_max_count)
    assert np.all(s[1:][e[1:] == 0] <= cfg.w_min_count)
    trained = s[e == 1]
    assert np.all((trained > cfg.w_min_count) & (trained < cfg.w_max_count))
