"""docs/pairings.md and README: the pairing study's summary is what the committed sweep tables say."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from doc_figures import benchmark_script
from wisardq.output import docsection
from wisardq.sweep import load_spec

ROOT = Path(__file__).parents[1]
EXAMPLES = ROOT / "src" / "wisardq" / "sweep" / "examples"


PS = benchmark_script("pairings_summary")


@pytest.mark.parametrize(
    "doc, name", [("docs/pairings.md", "pairings-summary"), ("docs/pairings.md", "pairings-gym"),
                  ("README.md", "pairings-best")]
)  # fmt: skip
def test_generated_sections_are_the_summary_of_the_committed_tables(doc, name):
    body = docsection.body_of((ROOT / doc).read_text(), name)
    assert body is not None, f"{doc} has no generated section {name}"
    assert body == "\n".join(PS.SECTIONS[name]()) + "\n"


@pytest.mark.parametrize("task", PS.TASKS, ids=lambda t: t.table)
def test_each_table_is_its_committed_spec_whole(task):
    """Every run of the spec is in the table once, written by that spec (its fingerprint), with a report."""
    spec = load_spec(EXAMPLES / task.table.replace(".csv", ".yaml"))
    with (ROOT / "docs" / "pairings" / task.table).open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["sweep"] for r in rows} == {spec.fingerprint}
    assert sorted(r["run_id"] for r in rows) == sorted(r.run_id for r in spec.runs())
    assert {r["seed"] for r in rows} == {str(s) for s in range(3000, 3020)}  # held out (NAV_REPORT_SEEDS)
    assert (ROOT / "docs" / "pairings" / task.table[:-4] / "SWEEP.md").exists()


def test_the_rule_picks_fewest_hits_near_the_best_forward_share():
    figs = {
        ("a", "q"): {"hit_rate": 0.01, "forward_share": 0.50, "model_bytes": 1.0},  # hits least, barely moves
        ("b", "q"): {"hit_rate": 0.03, "forward_share": 0.80, "model_bytes": 9.0},
        ("c", "q"): {"hit_rate": 0.02, "forward_share": 0.79, "model_bytes": 5.0},
        ("d", "q"): {"hit_rate": 0.02, "forward_share": 0.785, "model_bytes": 4.0},
    }
    assert PS.best_robot(figs) == ("d", "q")  # within 2 points of 0.80, fewest hits, then fewer bytes
