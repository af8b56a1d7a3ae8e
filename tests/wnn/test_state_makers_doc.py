"""docs/state-makers.md's table is benchmarks/state_makers.py's raw output, and describes every maker."""

import json
from pathlib import Path

from doc_figures import benchmark_script
from wisardq.output import docsection
from wisardq.wnn.state_makers import STATE_MAKERS

ROOT = Path(__file__).parents[2]


def test_the_table_is_the_raw_json():
    raw = json.loads((ROOT / "docs/state-makers.json").read_text())
    text = (ROOT / "docs/state-makers.md").read_text()
    assert docsection.body_of(text, "state-makers") == benchmark_script("state_makers").markdown(raw)
    assert f"by `{raw['command']}`" in text
    assert {r["maker"] for r in raw["rows"]} == set(STATE_MAKERS)
    for r in raw["rows"]:
        assert max(r["states"]) <= r["cap"]


def test_every_maker_has_its_section():
    text = (ROOT / "docs/state-makers.md").read_text()
    for name in STATE_MAKERS:
        assert f"| `{name}` |" in text
