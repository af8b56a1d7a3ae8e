"""Figures in README and docs that a command writes: each generated section equals its raw output."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from doc_figures import benchmark_script
from wisardq.errors import UsageError
from wisardq.experiments.navigation import Cell
from wisardq.output import docsection

ROOT = Path(__file__).parents[1]


def test_readme_learning_summary_is_the_benchmarks_raw_data():
    cells = [Cell(**c) for c in json.loads((ROOT / "docs/learning/learning.json").read_text())["cells"]]
    body = docsection.body_of((ROOT / "README.md").read_text(), "learning-summary")
    assert body is not None
    assert body == "\n".join(benchmark_script("learning").summary(cells)) + "\n"


@pytest.mark.parametrize("doc", ["README.md", "docs/rewards.md"])
def test_intrinsic_summary_is_the_benchmarks_raw_data(doc):
    raw = json.loads((ROOT / "docs/learning/intrinsic.json").read_text())
    body = docsection.body_of((ROOT / doc).read_text(), "intrinsic-summary")
    assert body is not None
    assert body == "\n".join(benchmark_script("intrinsic").summary(raw["comparison"])) + "\n"


def test_readme_paper_summary_is_the_reports_raw_rows():
    from wisardq.experiments.reproduce import PAPER_SUMMARY, paper_summary

    rows = json.loads((ROOT / "docs/reproduce/report.json").read_text())["rows"]
    body = docsection.body_of((ROOT / "README.md").read_text(), PAPER_SUMMARY)
    assert body is not None and body == paper_summary(rows)
    assert "does not hold" in body  # the EV3 hit rate: a documented finding (tests/test_paper.py)


GENERALISATION = [
    ("generalisation", "docs/generalisation"),
    ("generalisation-train-1000", "docs/generalisation/train-1000"),
]


@pytest.mark.parametrize("section, folder", GENERALISATION)
def test_comparison_generalisation_tables_are_the_benchmarks_output(section, folder):
    body = docsection.body_of((ROOT / "docs/COMPARISON.md").read_text(), section)
    md = (ROOT / folder / "generalisation.md").read_text()
    assert body is not None and md.endswith(body)
    assert json.loads((ROOT / folder / "generalisation.json").read_text())["command"] in body


def test_a_section_is_replaced_and_nothing_else():
    text = "a\n<!-- generated:t by `old`; do not edit -->\nold body\n<!-- /generated:t -->\nz\n"
    out = docsection.replace(text, "t", "new body", "cmd --x")
    assert out == "a\n<!-- generated:t by `cmd --x`; do not edit -->\nnew body\n<!-- /generated:t -->\nz\n"
    assert docsection.body_of(out, "t") == "new body\n"
    assert docsection.body_of(out, "other") is None


def test_a_file_without_the_section_is_refused_by_name(tmp_path):
    f = tmp_path / "doc.md"
    f.write_text("no sections here\n")
    with pytest.raises(UsageError, match=r"doc\.md: no generated section 'learning-summary'"):
        docsection.write_into([f], "learning-summary", "x", "cmd")
    assert f.read_text() == "no sections here\n"


def test_a_name_is_not_the_start_of_a_longer_one():
    text = "<!-- generated:bench-speed by `x`; do not edit -->\nfast\n<!-- /generated:bench-speed -->\n"
    assert docsection.body_of(text, "bench") is None
    assert docsection.sections(text) == {"bench-speed": "fast\n"}
    with pytest.raises(UsageError):
        docsection.replace(text, "bench", "slow", "cmd")


def test_benchmarks_wnn_table_is_the_raw_json():
    raw = json.loads((ROOT / "docs/bench_wnn.json").read_text())
    body = docsection.body_of((ROOT / "docs/benchmarks.md").read_text(), "wnn")
    assert body is not None and body == benchmark_script("bench_wnn").markdown(raw)
