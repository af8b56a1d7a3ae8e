"""The nav presets learn (issue 13): short runs on held-out test seeds, thresholds that can fail.

The 20,000-cycle targets (hit rate <= 1 %, forward share >= 85 % in the last 2,000 cycles) are in
benchmarks/learning.py; here 6,000 cycles must already show nav well ahead of the paper preset.
"""

import json

import numpy as np
import pytest

from wisardq import knowledge
from wisardq.config.presets import PRESETS
from wisardq.experiments.navigation import last_window
from wisardq.experiments.seeds import TEST_SEEDS
from wisardq.loop.session import resolve_world, simulate, simulate_batch
from wisardq.output import metrics

SEEDS = list(TEST_SEEDS[:10])
CYCLES, WINDOW = 6_000, 1_000


# sonar13's gain is mostly fewer hits; the EV3 under paper-ev3 already hits little in env2, its gain is travel.
@pytest.mark.parametrize(("world", "robot", "paper", "nav", "hit_ratio", "forward_gain"),
                         [("env1", "sonar13", "paper-sim", "nav", 0.5, 0.0),
                          ("env2", "ev3", "paper-ev3", "nav-ev3", 1.0, 0.05)])  # fmt: skip
def test_nav_hits_less_and_travels_more_than_the_paper_preset(world, robot, paper, nav, hit_ratio, forward_gain):
    w = resolve_world(world)
    p_hits, p_fwd = last_window(simulate_batch(w, robot, CYCLES, SEEDS, preset_name=paper), WINDOW)
    n_runs = simulate_batch(w, robot, CYCLES, SEEDS, preset_name=nav)
    n_hits, n_fwd = last_window(n_runs, WINDOW)
    assert np.mean(n_hits) <= hit_ratio * np.mean(p_hits)
    assert np.mean(n_hits) < 0.02
    assert np.mean(n_fwd) > np.mean(p_fwd) + forward_gain
    first = np.mean([r.trace.hits[:WINDOW].mean() for r in n_runs])
    assert np.mean(n_hits) < first  # and it improved over its own first cycles


def test_nav_knowledge_keeps_the_schedule_clock_and_continues(tmp_path):
    run = simulate(resolve_world("env1"), "sonar13", 700, 5, preset_name="nav")
    path = tmp_path / "k.json"
    knowledge.save(path, run.agent)
    data = json.loads(path.read_text())
    assert data["qlearning"]["steps"] == 700
    assert data["qlearning"]["config"]["epsilon_end"] == PRESETS["nav"].qlearning.epsilon_end
    back = knowledge.load(path)
    assert back.q.steps == 700 and back.q.epsilon == run.agent.q.epsilon < 0.1
    del data["qlearning"]["steps"]
    path.write_text(json.dumps(data))
    with pytest.raises(knowledge.KnowledgeError, match=r"qlearning\.steps"):
        knowledge.load(path)


def test_metrics_show_how_autowisard_learned():
    run = simulate(resolve_world("env1"), "sonar13", 2000, 7)
    m = metrics.compute(run, world_name="env1")
    hist, sizes = m["score_histogram"], m["class_sizes"]
    assert len(hist) == run.agent.autowisard.config.rams + 1
    assert sum(hist) == 2000  # every learn step after the first reading
    assert len(sizes) == m["states"] and min(sizes) >= 1
    assert sum(sizes) == m["events"]["created"] + m["events"]["trained"]
    cfg = run.agent.autowisard.config
    assert sum(hist[cfg.w_max_count :]) == m["events"]["recognized"]
