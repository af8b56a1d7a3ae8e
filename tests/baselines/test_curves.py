"""``wisardq compare --presets``: learning curves of presets over seeds (wisardq.baselines.curves)."""

import csv
import json

import numpy as np
import pytest

from wisardq.baselines import curves as LC
from wisardq.cli import main
from wisardq.loop.session import resolve_world, simulate
from wisardq.output import docsection
from wisardq.robot import FORWARD


def compare(tmp_path, *args: str) -> int:
    return main(["compare", "--out", str(tmp_path / "C.md"), *args])


def summary_rows(text: str) -> list[list[str]]:
    """The rows of the summary table (one per preset and world)."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| preset | robot | world |"))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_presets_write_one_row_per_preset_the_blocks_and_raw_figures(tmp_path):
    assert compare(tmp_path, "--presets", "paper-sim,paper-ev3", "--cycles", "210", "--block", "50", "--seeds", "3",
                   "--seed", "4") == 0  # fmt: skip
    text = (tmp_path / "C.md").read_text()
    rows = summary_rows(text)
    assert [r[:3] for r in rows] == [["paper-sim", "sonar13", "env1"], ["paper-ev3", "ev3", "ev3-arena"]]
    assert "| 1-50 |" in text and "| 201-210 |" in text and "| 151-200 |" in text  # the last block is shorter
    assert "![learning curves](learning-curves.png)" in text
    assert (tmp_path / "learning-curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    raw = json.loads((tmp_path / "learning-curves.json").read_text())
    assert [c["preset"] for c in raw["curves"]] == ["paper-sim", "paper-ev3"] and raw["settings"] == {}
    sim = raw["curves"][0]
    assert sim["seeds"] == [4, 5, 6] and sim["blocks"] == [[1, 50], [51, 100], [101, 150], [151, 200], [201, 210]]
    assert np.array(sim["hit_rate"]["per_seed"]).shape == (3, 5)
    # the figures are those of the same run done on its own (seed 5, the second robot of the batch)
    r = simulate(resolve_world("env1"), "sonar13", 210, 5, preset_name="paper-sim")
    hits, ok = r.trace.hits, (r.trace.actions == FORWARD) & ~r.trace.hits
    assert sim["hit_rate"]["per_seed"][1] == pytest.approx([hits[a - 1 : b].mean() for a, b in sim["blocks"]])
    assert sim["forward_share"]["per_seed"][1] == pytest.approx([ok[a - 1 : b].mean() for a, b in sim["blocks"]])
    per_seed = np.array(sim["hit_rate"]["per_seed"])
    assert sim["hit_rate"]["mean"] == pytest.approx(per_seed.mean(axis=0).tolist())
    assert all(lo <= m <= hi for lo, m, hi in zip(sim["hit_rate"]["lo"], sim["hit_rate"]["mean"],
                                                   sim["hit_rate"]["hi"], strict=True))  # fmt: skip
    assert sim["states"][1] == r.agent.n_states
    # the summary's mean hit rate over the whole run is the runs' hit rate
    whole = float(rows[0][5].split(" ")[0])
    assert whole == pytest.approx(np.mean([simulate(resolve_world("env1"), "sonar13", 210, s).trace.hits.mean()
                                           for s in (4, 5, 6)]), abs=5e-4)  # fmt: skip
    with open(tmp_path / "learning-curves.csv", newline="") as f:
        table = list(csv.reader(f))
    assert table[0][:4] == ["preset", "robot", "world", "seed"] and len(table) == 1 + 2 * 3 * 5


def test_set_applies_to_every_preset_and_is_stated(tmp_path):
    assert compare(tmp_path, "--presets", "paper-sim", "--cycles", "200", "--seeds", "2", "--set",
                   "qlearning.epsilon=0") == 0  # fmt: skip
    assert "settings changed: `qlearning.epsilon=0.0`" in (tmp_path / "C.md").read_text()
    raw = json.loads((tmp_path / "learning-curves.json").read_text())
    assert raw["settings"] == {"qlearning.epsilon": 0.0}
    plain = tmp_path / "plain"
    plain.mkdir()
    assert compare(plain, "--presets", "paper-sim", "--cycles", "200", "--seeds", "2") == 0
    other = json.loads((plain / "learning-curves.json").read_text())
    assert other["curves"][0]["forward_share"]["per_seed"] != raw["curves"][0]["forward_share"]["per_seed"]


def test_the_section_is_replaced_in_place_and_the_baselines_keep_it(tmp_path):
    doc = tmp_path / "C.md"
    doc.write_text("# Comparison\n\nhand-written intro\n")
    mark = f"<!-- generated:{LC.SECTION} by `"
    assert compare(tmp_path, "--presets", "paper-sim", "--cycles", "100", "--seeds", "2") == 0
    first = doc.read_text()
    assert first.startswith("# Comparison\n\nhand-written intro\n\n" + mark)
    assert compare(tmp_path, "--presets", "paper-sim", "--cycles", "100", "--seeds", "3") == 0
    again = doc.read_text()
    assert again.count(mark) == 1 and "seeds 0..2 (3 runs per preset)" in again
    assert again.startswith("# Comparison\n\nhand-written intro\n")
    # the baselines rewrite their own section only: the intro and the learning curves stay
    doc.write_text(again + "\n## Hand-written after the sections\n\nkept\n")
    assert compare(tmp_path, "--seeds", "2", "--worlds", "env1", "--methods", "autowisard-q,random") == 0
    text = doc.read_text()
    assert "| random |" in text and text.count(mark) == 1
    assert docsection.block_of(text, LC.SECTION) == docsection.block_of(again, LC.SECTION)
    assert text.startswith("# Comparison\n\nhand-written intro\n")
    assert "## Hand-written after the sections\n\nkept\n" in text
    assert compare(tmp_path, "--seeds", "3", "--worlds", "env1", "--methods", "autowisard-q,random") == 0
    assert doc.read_text().count("<!-- generated:baselines by `") == 1


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--presets", "paper-sin"], "unknown preset 'paper-sin' (did you mean 'paper-sim'?)"),
        (["--presets", ","], "expected a comma-separated list of: paper-sim, paper-ev3"),
        (["--presets", "paper-sim,paper-sim"], "named twice"),
        (["--presets", "paper-sim", "--set", "qlearning.alpah=0.2"], "did you mean 'qlearning.alpha'"),
        (["--presets", "paper-sim", "--set", "robot.touch_reach_m=0.1"], "applies to the ev3 robot only"),
        (["--presets", "paper-sim", "--methods", "random"], "--methods and --no-dqn choose baselines"),
        (["--presets", "paper-sim", "--cycles", "10", "--block", "11"], "--block 11: longer than the run"),
        (["--presets", "paper-sim", "--worlds", "mars"], "mars"),
        (["--cycles", "100"], "--cycles applies to --presets"),
    ],
)
def test_bad_input_is_exit_2_and_writes_nothing(tmp_path, capsys, args, said):
    assert compare(tmp_path, *args) == 2
    assert said in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_blocks_cover_the_run():
    assert LC.blocks_of(10, 4) == [(1, 4), (5, 8), (9, 10)]
    assert LC.blocks_of(8, 8) == [(1, 8)]


def test_without_out_compare_writes_under_runs_and_never_into_docs(tmp_path, monkeypatch):
    """The default --out was the tracked docs/COMPARISON.md (issue 26, item 3): a user's run rewrote the docs."""
    (tmp_path / "docs").mkdir()
    monkeypatch.chdir(tmp_path)
    assert main(["compare", "--presets", "paper-sim", "--cycles", "60", "--seeds", "1"]) == 0
    assert sorted(p.name for p in (tmp_path / "runs" / "compare").iterdir()) == [
        ".wisardq-manifest.json", "COMPARISON.md", "learning-curves.csv", "learning-curves.json", "learning-curves.png"]
    assert list((tmp_path / "docs").iterdir()) == []
    assert "## Learning curves of the presets" in (tmp_path / "runs" / "compare" / "COMPARISON.md").read_text()
