"""The intrinsic reward (--reward intrinsic, issue 16): its signals, its memory, and that a robot learns from it."""

import dataclasses
import math

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.experiments import navigation as nav
from wisardq.loop.session import make_robot, resolve_world, simulate, simulate_batch
from wisardq.rl.intrinsic import (
    M_CLOCK,
    M_HELD,
    M_REFUSED,
    IntrinsicConfig,
    IntrinsicState,
    cell_key,
    intrinsic_reward,
    odometry_step,
    visit,
)
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT

NAV_INTRINSIC = dataclasses.replace(preset("nav"), reward="intrinsic")


def test_odometry_dead_reckons_moves_and_spins():
    odo = np.zeros(3)
    odometry_step(odo, FORWARD, 1.0, 0.0)
    odometry_step(odo, SPIN_LEFT, 0.0, 90.0)
    odometry_step(odo, FORWARD, 2.0, 0.0)
    odometry_step(odo, SPIN_RIGHT, 0.0, -450.0)  # wraps into [0, 360)
    assert odo[0] == pytest.approx(1.0) and odo[1] == pytest.approx(2.0)
    assert odo[2] == 0.0


def test_habituation_grows_with_visits_and_recovers_away():
    st = IntrinsicState.fresh(16)
    a, b = cell_key(0.1, 0.1, 0.3), cell_key(0.5, 0.1, 0.3)
    assert a != b and cell_key(0.2, 0.29, 0.3) == a
    assert visit(st.keys, st.habit, st.last, a, 0.5, st.meta) == 1.0
    assert visit(st.keys, st.habit, st.last, a, 0.5, st.meta) == 1.5  # 1 * 0.5^1 + 1
    for _ in range(3):
        visit(st.keys, st.habit, st.last, b, 0.5, st.meta)
    # four cycles away: 1.5 * 0.5^4 + 1
    assert visit(st.keys, st.habit, st.last, a, 0.5, st.meta) == pytest.approx(1.5 / 16 + 1)
    assert st.meta[M_HELD] == 2 and st.meta[M_CLOCK] == 6


def test_a_full_table_refuses_new_cells_and_keeps_one_slot_free():
    st = IntrinsicState.fresh(16)
    got = [visit(st.keys, st.habit, st.last, cell_key(i * 1.0, 0.0, 0.5), 1.0, st.meta) for i in range(20)]
    assert got[:15] == [1.0] * 15 and got[15:] == [0.0] * 5
    assert st.meta[M_HELD] == 15 and st.meta[M_REFUSED] == 5
    assert visit(st.keys, st.habit, st.last, cell_key(0.0, 0.0, 0.5), 1.0, st.meta) == 2.0  # known cells still count


def test_reward_pays_only_for_entering_a_cell_and_charges_a_blocked_move():
    st = IntrinsicState.fresh(64)
    w = IntrinsicConfig(block=5.0, place=1.0, cell_m=1.0, novelty=0.0, decay=1.0).as_array()
    odo = np.array([0.5, 0.5, 0.0])
    r0 = intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, 10, 15)
    r_stay = intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, 10, 15)
    r_hit = intrinsic_reward(w, True, odo, st.keys, st.habit, st.last, st.meta, 10, 15)
    odo[0] = 1.5
    r_new = intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, 10, 15)
    odo[0] = 0.5
    r_back = intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, 10, 15)
    assert (r0, r_stay, r_hit, r_new) == (1.0, 0.0, -5.0, 1.0)
    assert r_back == pytest.approx(1 / math.sqrt(2))  # the second entry into the first cell


def test_novelty_is_the_unfamiliarity_of_the_reading():
    st = IntrinsicState.fresh(64)
    w = IntrinsicConfig(block=0.0, place=0.0, novelty=2.0).as_array()
    odo = np.zeros(3)
    assert intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, -1, 15) == 2.0  # nothing known
    assert intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, 15, 15) == 0.0  # fully familiar
    assert intrinsic_reward(w, False, odo, st.keys, st.habit, st.last, st.meta, 12, 15) == pytest.approx(0.4)


def test_bad_weights_are_refused_naming_the_key():
    for kw, key in (({"block": -1.0}, "block"), ({"decay": 0.0}, "decay"), ({"slots": 100}, "slots"),
                    ({"cell_m": 0.0}, "cell_m"), ({"novelty": True}, "novelty")):  # fmt: skip
        with pytest.raises(ValueError, match=f"intrinsic.{key}"):
            IntrinsicConfig(**kw)


def test_fused_rollout_and_step_by_step_agent_agree_bit_for_bit():
    world = resolve_world("env1")
    run = simulate(world, "sonar13", 1500, 11, preset_name="nav", config=NAV_INTRINSIC)
    agent = SelfLearningAgent(NAV_INTRINSIC.with_seed(11))
    cycles = agent.run(make_robot(world, "sonar13", 11, None, "nav"), 1500)
    assert np.array_equal(run.trace.rewards, [c.reward for c in cycles])
    assert np.array_equal(run.agent.q.table, agent.q.table)
    assert run.agent.intrinsic is not None and agent.intrinsic is not None
    for mine, theirs in zip(run.agent.intrinsic.arrays(), agent.intrinsic.arrays(), strict=True):
        assert np.array_equal(mine, theirs)


def test_no_reward_table_is_used_or_written():
    world = resolve_world("env1")
    changed = dataclasses.replace(NAV_INTRINSIC, rewards=dataclasses.replace(NAV_INTRINSIC.rewards, forward=100.0))
    a = simulate(world, "sonar13", 800, 3, preset_name="nav", config=NAV_INTRINSIC)
    b = simulate(world, "sonar13", 800, 3, preset_name="nav", config=changed)
    assert np.array_equal(a.trace.rewards, b.trace.rewards)
    doc = knowledge.to_dict(a.agent)
    assert "rewards" not in doc["qlearning"] and doc["reward"] == "intrinsic"
    again = knowledge.from_dict(knowledge.parse(knowledge.dumps(doc)), "k.json")
    assert again.config.reward == "intrinsic" and again.config.intrinsic == NAV_INTRINSIC.intrinsic


def test_place_memory_round_trips_and_refuses_damage():
    run = simulate(resolve_world("env1"), "sonar13", 600, 5, preset_name="nav", config=NAV_INTRINSIC)
    st = run.agent.intrinsic
    assert st is not None and st.meta[M_HELD] > 5
    copy = IntrinsicState.fresh(st.keys.shape[0])
    copy.load(st.to_dict(), "intrinsic")
    for mine, theirs in zip(copy.arrays(), st.arrays(), strict=True):
        assert np.array_equal(mine, theirs)
    d = st.to_dict()
    d["cells"][0][0] = (d["cells"][0][0] + 1) % st.keys.shape[0]  # a key moved off its probe
    d["cells"] = [d["cells"][0]] + [c for c in d["cells"][1:] if c[0] != d["cells"][0][0]]
    with pytest.raises(ValueError, match=r"intrinsic\.cells\[0\]"):
        copy.load(d, "intrinsic")
    d = st.to_dict()
    d["clock"] = -1
    with pytest.raises(ValueError, match=r"intrinsic\.clock"):
        copy.load(d, "intrinsic")


def test_a_robot_learns_from_its_own_signals():
    """Learned, not wired in: after 12,000 cycles the robot hits less and drives forward more than at first,
    and more than a robot whose reward ignores the body (block = 0) avoids walls."""
    world = resolve_world("env1")
    runs = simulate_batch(world, "sonar13", 12_000, [100, 101, 102, 103], preset_name="nav", config=NAV_INTRINSIC)
    first_h, first_f = nav.last_window([_head(r, 1000) for r in runs], 1000)
    last_h, last_f = nav.last_window(runs, 2000)
    assert np.mean(last_h) < 0.25 * np.mean(first_h)
    assert np.mean(last_f) > np.mean(first_f) + 0.1 and np.mean(last_f) > 0.6
    numb = dataclasses.replace(NAV_INTRINSIC, intrinsic=dataclasses.replace(NAV_INTRINSIC.intrinsic, block=0.0))
    numb_runs = simulate_batch(world, "sonar13", 12_000, [100, 101, 102, 103], preset_name="nav", config=numb)
    assert np.mean(nav.last_window(numb_runs, 2000)[0]) > 2 * np.mean(last_h)


def _head(run, n):
    """The run's first ``n`` cycles, as the object last_window reads."""
    trace = dataclasses.replace(run.trace, hits=run.trace.hits[:n], actions=run.trace.actions[:n])
    return dataclasses.replace(run, trace=trace)
