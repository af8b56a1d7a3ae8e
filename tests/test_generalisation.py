"""Generalisation to unseen worlds (wisardq.experiments.generalisation): a short version of the benchmark."""

import numpy as np
import pytest

from wisardq.baselines.episode import run_policy
from wisardq.baselines.policies import TabularQPolicy
from wisardq.experiments import generalisation as gen
from wisardq.experiments import seeds as seed_sets
from wisardq.loop.session import resolve_world

SEEDS = list(seed_sets.GENERALISATION_SEEDS)[:3]


@pytest.fixture(scope="module")
def short() -> gen.Result:
    return gen.run(SEEDS, list(gen.TARGET_WORLD_SEEDS)[:2], train_cycles=1_500, target_cycles=300)


def test_generalisation_seeds_are_a_disjoint_named_set():
    sets = list(seed_sets.ALL_SETS.values())
    assert seed_sets.ALL_SETS["generalisation"] == seed_sets.GENERALISATION_SEEDS
    for s in sets:
        if s is not seed_sets.GENERALISATION_SEEDS:
            assert not set(s) & set(seed_sets.GENERALISATION_SEEDS)
    assert len(seed_sets.GENERALISATION_SEEDS) >= 20


def test_targets_are_unseen():
    assert not set(gen.TARGET_WORLD_SEEDS) & set(gen.SOURCE_WORLD_SEEDS)
    assert not set(gen.TARGET_WORLD_SEEDS) & set(seed_sets.NAV_WORLD_SEEDS)


def test_compiled_table_is_tabular_q_policy():
    """The compiled tabular learner decides as TabularQPolicy through the Gymnasium env (paper-sim, env1)."""
    learners = gen.TabularLearners.fresh("paper-sim", SEEDS)
    trace = learners.run(resolve_world("env1"), 400)
    for b, s in enumerate(SEEDS):
        ref = run_policy(TabularQPolicy, "env1", "sonar13", 400, s)
        assert ref.hit_rate == pytest.approx(trace.hits[b].mean())
        assert ref.states == learners.n_states[b]


def test_carried_knowledge_and_shares(short: gen.Result):
    n = len(SEEDS) * len(short.targets)
    for p in gen.PRESETS:
        for m in gen.METHODS:
            for start in gen.SOURCES:
                rows = [r for r in short.records if (r.preset, r.method, r.start) == (p, m, start)]
                assert len(rows) == n
                assert all(r.states_before > 0 for r in rows)  # knowledge was carried in
            fresh = [r for r in short.records if (r.preset, r.method, r.start) == (p, m, gen.START_NOTHING)]
            assert all(r.states_before == 0 and r.unseen_share == 1.0 for r in fresh)
        for r in short.records:
            assert 0.0 <= r.unseen_share <= 1.0 and 0.0 <= r.created_share <= 1.0
            assert 0 <= r.hits <= short.target_cycles


def test_carried_autowisard_creates_fewer_states_than_from_nothing(short: gen.Result):
    for p in gen.PRESETS:
        fresh = short.per_seed(p, "autowisard-q", gen.START_NOTHING, "new_states")
        for start in gen.SOURCES:
            carried = short.per_seed(p, "autowisard-q", start, "new_states")
            assert np.all(carried < fresh)


def test_tables_are_generated(short: gen.Result):
    lines = gen.table(short)
    assert len(lines) == 2 + len(gen.PRESETS) * (len(gen.SOURCES) + 1) * len(gen.METHODS)
    assert all(line.count("|") == 9 for line in lines)
    assert "carried from env1" in "\n".join(gen.differences(short))


def test_target_worlds_must_be_unseen():
    with pytest.raises(ValueError, match="unseen"):
        gen.run(SEEDS[:1], [gen.SOURCE_WORLD_SEEDS[0]], presets=["paper-sim"], train_cycles=10, target_cycles=10)
