"""docs/robots.md's sonar13-fine table is what its raw JSON says (benchmarks/robot_fine_nav.py), and the raw
JSON is what the runs give today: the first row is re-run and compared."""

from __future__ import annotations

import json
from pathlib import Path

from doc_figures import benchmark_script
from wisardq.output import docsection
from wisardq.output.single_run import RunRequest, run_to_folder

ROOT = Path(__file__).resolve().parents[1]
FINE = benchmark_script("robot_fine_nav")
RAW = json.loads((ROOT / "docs" / "robots" / "sonar13-fine-nav.json").read_text())


def test_the_doc_table_is_the_raw_json():
    body = docsection.body_of((ROOT / "docs" / "robots.md").read_text(), FINE.SECTION)
    assert body == FINE.render(RAW), "run python benchmarks/robot_fine_nav.py --out docs/robots --into docs/robots.md"


def test_the_raw_json_is_todays_run(tmp_path):
    row = RAW["rows"][0]
    res = run_to_folder(RunRequest(robot=row["robot"], preset="nav", cycles=RAW["cycles"], seed=row["seed"],
                                   settings=tuple(row["settings"]), out=tmp_path / "run"))  # fmt: skip
    assert res.metrics is not None
    assert FINE.windows(res.metrics) == {k: row[k] for k in FINE.windows(res.metrics)}
