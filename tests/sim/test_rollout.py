"""The fused rollout is the step-by-step agent, compiled: identical for the same seed; batches too."""

import numpy as np
import pytest

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset, preset_body
from wisardq.loop.rollout import AgentArrays, run_batch
from wisardq.loop.session import SIM_STREAM, resolve_world, simulate, simulate_batch
from wisardq.rng import derive_seed
from wisardq.sim.robot import SimRobot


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


def test_recognized_repeats_skip_the_learn_step_and_change_nothing():
    """The rollout skips the learn step when the pattern is the one the last step recognized
    (rollout.recognized_again). Over a long run, where most steps are such repeats, the fused
    rollout still equals the step-by-step agent, which learns every cycle."""
    from harness.stages import encode_stage, rays_stage

    from wisardq.wnn.autowisard_kernels import RECOGNIZED

    w, seed, cycles = resolve_world("env1"), 6, 4000
    fused_agent = SelfLearningAgent(preset("paper-sim").with_seed(seed))
    fused_robot = SimRobot(w, "sonar13", seed=seed)
    arrays = AgentArrays.stack([fused_agent], [fused_robot])
    trace = run_batch(w.index, arrays, cycles, record=True)
    arrays.unstack([fused_agent], [fused_robot])
    agent = SelfLearningAgent(preset("paper-sim").with_seed(seed))
    robot = SimRobot(w, "sonar13", seed=seed)
    steps = agent.run(robot, cycles)
    assert [c.next_state for c in steps] == trace.states[0, 1:].tolist()
    assert [c.action for c in steps] == trace.actions[0].tolist()
    assert np.array_equal(agent.autowisard.rams, fused_agent.autowisard.rams)
    assert np.array_equal(agent.q.q_values(), fused_agent.q.q_values())
    names = {0: "created", 1: "trained", 2: "recognized"}  # the kernels' event codes
    assert [c.event for c in steps] == [names[e] for e in trace.events[0, 1:].tolist()]
    # the patterns the fused robot read, from its poses: most steps were skipped repeats
    poses = np.ascontiguousarray(trace.poses)
    ranges = np.empty((1, cycles + 1, 13))
    bits = np.empty((1, cycles + 1, 30), dtype=np.uint8)
    rays_stage(w.index.segments, w.index.circles, poses, arrays.rows, ranges)
    encode_stage(ranges, arrays.rows, bits)
    repeats = (bits[0, 1:] == bits[0, :-1]).all(axis=1) & (trace.events[0, :-1] == RECOGNIZED)
    assert repeats.mean() > 0.5, repeats.mean()


def test_a_repeat_is_recognized_only_for_the_very_same_pattern_after_a_recognized_step():
    from wisardq.encoding import PATTERN_BITS
    from wisardq.loop.rollout import no_pattern_recognized, recognized_again, remember, robot_rows
    from wisardq.wnn.autowisard_kernels import CREATED, META_LAST_SCORE, META_SIZE, RECOGNIZED, TRAINED

    rng = np.random.default_rng(0)
    bits = rng.integers(0, 2, PATTERN_BITS).astype(np.uint8)
    row = robot_rows(1)[0]
    row["w_max"] = 13
    meta = np.zeros(META_SIZE, dtype=np.int64)
    meta[META_LAST_SCORE] = 13  # a recognition: the best class answered with at least W_max
    last = no_pattern_recognized()
    assert not recognized_again(bits, last)  # nothing learned yet in this call
    remember(bits, RECOGNIZED, meta, row, last)
    assert recognized_again(bits, last) and recognized_again(bits.copy(), last)
    for j in range(PATTERN_BITS):  # any one bit differing is another pattern
        other = bits.copy()
        other[j] ^= 1
        assert not recognized_again(other, last), j
    for written in (CREATED, TRAINED):  # a step that wrote: the RAMs changed, so nothing is repeated
        remember(bits, RECOGNIZED, meta, row, last)
        remember(bits, written, meta, row, last)
        assert not recognized_again(bits, last)
    # a recognition at the class cap (at_cap="recognize", its score below W_max) counts a cap event each time
    remember(bits, CREATED, meta, row, last)
    meta[META_LAST_SCORE] = 12
    remember(bits, RECOGNIZED, meta, row, last)
    assert not recognized_again(bits, last)
