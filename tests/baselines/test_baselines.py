"""Baselines on the paper's tasks: the figures are computed as wisardq run's, the rules do what they say."""

import numpy as np
import pytest

from wisardq.baselines import RandomPolicy, ReactivePolicy, SelfLearningPolicy, TabularQPolicy
from wisardq.baselines.compare import summarise
from wisardq.baselines.episode import make_env, run_policy
from wisardq.cli import main
from wisardq.loop.session import resolve_world, simulate
from wisardq.output import metrics


@pytest.mark.parametrize(("world", "kind", "cycles"), [("env1", "sonar13", 500), ("ev3-arena", "ev3", 250)])
def test_the_papers_agent_gives_wisardq_runs_figures(world, kind, cycles):
    ours = run_policy(SelfLearningPolicy, world, kind, cycles, 3)
    ref = metrics.compute(simulate(resolve_world(world), kind, cycles, 3), world_name=world)
    assert ours.hit_rate == ref["hit_rate"] and ours.forward_share == ref["forward_share"]
    assert ours.coverage == ref["coverage"] and ours.states == ref["states"]
    assert ours.cycles == cycles and ours.model_bytes > 0


def test_reactive_rules_beat_random_on_hits_and_forward_moves():
    reactive = [run_policy(ReactivePolicy, "env1", "sonar13", 500, s) for s in (0, 1)]
    rnd = [run_policy(RandomPolicy, "env1", "sonar13", 500, s) for s in (0, 1)]
    assert max(r.hit_rate for r in reactive) < min(r.hit_rate for r in rnd)
    assert min(r.forward_share for r in reactive) > max(r.forward_share for r in rnd)
    assert all(r.states is None and r.model_bytes == 0 for r in reactive + rnd)


def test_reactive_turns_away_from_the_nearer_side():
    p = ReactivePolicy("sonar13", 0)
    far = np.full(13, 1.5)
    p.start(far, {})
    assert p.act() == 0  # clear ahead: forward
    near_left = far.copy()
    near_left[4] = 0.05
    p.start(near_left, {})
    assert p.act() == 2  # obstacle ahead-left: spin right
    near_right = far.copy()
    near_right[8] = 0.05
    p.start(near_right, {})
    assert p.act() == 2  # still turning the same way until clear (no dithering)
    q = ReactivePolicy("ev3", 0)
    q.start(np.array([255.0, 0.0, 1.0]), {})
    assert q.act() == 1  # right bumper pressed: spin left


def test_tabular_q_has_one_state_per_distinct_pattern_and_learns():
    env = make_env("env1", "sonar13", 3000)
    obs, info = env.reset(seed=0)
    p = TabularQPolicy("sonar13", 0)
    p.start(obs, info)
    seen = {info["bits"].tobytes()}
    hits = []
    for _ in range(3000):
        a = p.act()
        obs, r, _, _, info = env.step(a)
        p.feedback(a, float(r), obs, info)
        seen.add(info["bits"].tobytes())
        hits.append(info["hit"])
    assert p.n_states == len(seen) > 10
    assert p.model_bytes() == p.n_states * (3 * 8 + 4)
    assert np.mean(hits[-1000:]) < np.mean(hits[:300])  # fewer hits once it has learned


def test_summary_mean_and_spread():
    rows = [run_policy(RandomPolicy, "env1", "sonar13", 50, s) for s in (0, 1, 2)]
    (d,) = summarise(rows)
    hr = [r.hit_rate for r in rows]
    assert d["hit_rate"]["mean"] == pytest.approx(np.mean(hr))
    assert d["hit_rate"]["std"] == pytest.approx(np.std(hr, ddof=1))
    assert d["states"] is None and d["seeds"] == 3


def test_compare_command_writes_table_and_plot(tmp_path):
    out = tmp_path / "C.md"
    rc = main(["compare", "--seeds", "2", "--worlds", "env1", "--methods", "autowisard-q,tabular-q,random,reactive",
               "--out", str(out)])  # fmt: skip
    assert rc == 0
    text = out.read_text()
    for m in ("autowisard-q", "tabular-q", "random", "reactive"):
        assert f"| {m} |" in text
    assert "## env1 (sonar13, 500 cycles)" in text and "## ev3-arena" not in text
    assert (tmp_path / "comparison.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv", [["compare", "--methods", "ppo"], ["compare", "--worlds", "mars"]])
def test_compare_bad_input_exits_2(argv):
    assert main(argv) == 2


def test_dqn_same_budget_figures():
    pytest.importorskip("stable_baselines3")
    from wisardq.baselines.dqn import run_dqn

    r = run_dqn(resolve_world("env1"), 120, 0)
    assert r.method == "dqn" and r.cycles == 120 and r.states is None
    assert r.model_bytes == 4 * ((13 * 64 + 64) + (64 * 64 + 64) + (64 * 3 + 3))  # float32 64-64 MLP
    assert 0 <= r.hit_rate <= 1 and r.coverage > 0
