"""benchmarks/sb3_peer.py's own logic (issue 27, item 4), without SB3 or torch: the target window, the
wisardq side of the study, the table, and SB3 rows that say they were skipped."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from doc_figures import benchmark_script
from wisardq.output import docsection

SB3 = benchmark_script("sb3_peer")
ROOT = Path(__file__).resolve().parents[1]
HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def _brute_first_reach(hits: np.ndarray, forward: np.ndarray, window: int) -> int | None:
    for t in range(window, hits.size + 1):
        h, f = hits[t - window : t].sum(), forward[t - window : t].sum()
        if h <= SB3.TARGET_HITS * window and f >= SB3.TARGET_FORWARD * window:
            return t
    return None


@pytest.mark.parametrize("seed", range(6))
def test_first_reach_is_the_first_window_meeting_the_target(seed):
    rng = np.random.default_rng(seed)
    n, window = 3_000, 200
    p_hit = np.linspace(0.2, 0.0, n)  # a learner that stops hitting and moves forward more
    hits = rng.random(n) < p_hit
    forward = ~hits & (rng.random(n) < np.linspace(0.5, 0.95, n))
    assert SB3.first_reach(hits, forward, window) == _brute_first_reach(hits, forward, window)


def test_first_reach_is_none_when_no_window_meets_it_or_the_run_is_short():
    hits, forward = np.zeros(500, bool), np.ones(500, bool)
    assert SB3.first_reach(hits, forward, 1_000) is None
    assert SB3.first_reach(np.ones(500, bool), np.zeros(500, bool), 100) is None
    assert SB3.first_reach(hits, forward, 100) == 100


def test_the_quick_study_of_wisardq_gives_every_figure_and_a_table(tmp_path, capsys):
    assert SB3.main(["--quick", "--methods", "wisardq-nav,dqn-default", "--out", str(tmp_path)]) == 0
    raw = json.loads((tmp_path / "sb3.json").read_text())
    ours = [r for r in raw["runs"] if r["method"] == "wisardq-nav"]
    assert [r["seed"] for r in ours] == list(SB3.SEEDS[:2])
    for r in ours:
        assert r["last"]["hit_rate"] < 0.2 and 0 < r["last"]["forward_share"] <= 1
        assert r["samples_to_target"] is None or raw["budget"]["window"] <= r["samples_to_target"] <= 3_000
        assert set(r["eval"]) == {"env1", "gen-rooms-0 (held out)"} and r["model_bytes"] > 0
    dqn = [r for r in raw["runs"] if r["method"] == "dqn-default"]
    if HAVE_SB3:
        assert all(r["model_bytes"] > 0 and "eval" in r for r in dqn)
    else:
        assert all("needs the baselines extra" in r["skipped"] for r in dqn)
    table = capsys.readouterr().out
    assert "| wisardq-nav | " in table and ("| dqn-default | skipped" in table) == (not HAVE_SB3)


def test_the_committed_study_is_the_section_of_comparison_md():
    raw_dir = ROOT / "docs" / "sb3"
    body = docsection.body_of((ROOT / "docs" / "COMPARISON.md").read_text(), SB3.SECTION)
    assert body is not None, "docs/COMPARISON.md has no generated section 'sb3'"
    raw = json.loads((raw_dir / "sb3.json").read_text())
    assert body == SB3.render(raw), "run python benchmarks/sb3_peer.py --from-json docs/sb3 --into docs/COMPARISON.md"
    assert raw["budget"]["steps"] >= 100_000 and len(raw["seeds"]) >= 5
