"""docs/rich-sensors.md's tables are what their raw JSON says (benchmarks/rich_sensors.py, issue 25), the report
runs each maker at the setting its calibration chose, nav-fine is the AutoWiSARD it chose, and a calibration
row of the raw JSON is what the run gives today."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from doc_figures import benchmark_script
from wisardq.output import docsection

ROOT = Path(__file__).resolve().parents[1]
RICH = benchmark_script("rich_sensors")
DOC = (ROOT / "docs" / "rich-sensors.md").read_text()
CALIBRATION = json.loads((ROOT / "docs" / "rich-sensors" / "calibration.json").read_text())
REPORT = ROOT / "docs" / "rich-sensors" / "rich-sensors.json"
# docs/rich-sensors.md, "Greedy deployment and transfer across pattern lengths": one per pattern length
GREEDY_GRIDS = ("rich-sensors-greedy-208", "rich-sensors-greedy-52", "rich-sensors-greedy-104")


def test_the_calibration_table_is_its_raw_json_and_the_report_runs_what_it_chose():
    assert docsection.body_of(DOC, "rich-sensors-calibration") == RICH.render_calibration(CALIBRATION)
    for maker, label in CALIBRATION["chosen"].items():
        assert label == RICH.best_candidate(CALIBRATION["summaries"][maker])
        assert RICH.MAKERS[maker] == RICH.CANDIDATES[maker][label], maker
    assert RICH.MAKERS["autowisard"] == ()  # the preset itself: nav-fine is what the calibration chose


def test_the_report_table_is_its_raw_json():
    raw = json.loads(REPORT.read_text())
    assert docsection.body_of(DOC, RICH.SECTION) == RICH.render(raw)
    assert set(raw["seeds"]).isdisjoint(s for _, s in RICH.CALIBRATION_RUNS)  # held out
    assert not {w for w, _ in RICH.CALIBRATION_RUNS} & (set(raw["worlds"]) - {"env1", "env2"})


def test_a_calibration_row_is_todays_run():
    row = next(r for r in CALIBRATION["rows"] if r["maker"] == "autowisard" and r["world"] == "env1")
    job = {"levels": 8, "noise": 0.03, "maker": "autowisard", "label": row["label"], "seed": row["seed"],
           "settings": RICH.CANDIDATES["autowisard"][row["label"]], "home": "env1", "away": None,
           "cycles": CALIBRATION["cycles"], "window": CALIBRATION["window"]}  # fmt: skip
    again = RICH.one(job)
    assert {k: v for k, v in again.items() if k != "cycles_per_s"} == {k: v for k, v in row.items()
                                                                       if k != "cycles_per_s"}  # fmt: skip


def test_the_readme_summary_and_the_grids_are_their_raw_json():
    raw = json.loads(REPORT.read_text())
    readme = (ROOT / "README.md").read_text()
    assert docsection.body_of(readme, "rich-sensors-summary") == RICH.render_summary(raw)
    for name in ("rich-sensors-grid", "rich-sensors-grid-kmeans", "rich-sensors-leader-r2", *GREEDY_GRIDS):
        grid = json.loads((ROOT / "docs" / "rich-sensors" / f"{name}.json").read_text())
        assert docsection.body_of(DOC, name) == RICH.render(grid)


def test_the_greedy_grids_rerun_the_grids_runs_seed_for_seed():
    # "Greedy deployment and transfer across pattern lengths": the same runs as the grids, evaluated greedily
    raw = ROOT / "docs" / "rich-sensors"
    learned = [r for name in ("rich-sensors-grid", "rich-sensors-grid-kmeans")
               for r in json.loads((raw / f"{name}.json").read_text())["rows"]]  # fmt: skip
    grid = {(r["maker"], r["levels"], r["noise"], r["seed"]): r for r in learned}
    keys = ("world", "hits_first", "hits_last", "forward_first", "forward_last", "states", "cap_events", "model_bytes")
    for name in GREEDY_GRIDS:
        doc = json.loads((raw / f"{name}.json").read_text())
        rows, cells = doc["rows"], {(r["levels"], r["noise"]) for r in doc["rows"]}
        assert len(doc["seeds"]) == 20 and set(doc["makers"]) == set(RICH.MAKERS)  # every maker, 20 held-out seeds
        assert len(rows) == len(cells) * 20 * len(RICH.MAKERS)
        assert all("greedy_home" in r and "transfer_hits" in r for r in rows)
        for r in rows:
            assert {k: r[k] for k in keys} == {k: grid[r["maker"], r["levels"], r["noise"], r["seed"]][k] for k in keys}


def test_a_report_row_is_todays_run():
    # the paper robot's row: its greedy evaluation (frozen and learning on) and transfer run too
    raw = json.loads(REPORT.read_text())
    row = next(r for r in raw["rows"] if r["levels"] == 0)
    job = {k: raw[k] for k in ("cycles", "window", "starts", "eval_cycles", "transfer_cycles")}
    job.update(levels=0, noise=row["noise"], maker=row["maker"], label=row["label"], seed=row["seed"],
               settings=tuple(raw["maker_settings"][row["maker"]]), home=row["world"], away=row["unseen"])
    again = RICH.one(job)
    assert {k: v for k, v in again.items() if k != "cycles_per_s"} == {k: v for k, v in row.items()
                                                                       if k != "cycles_per_s"}  # fmt: skip


def test_a_candidate_that_is_not_in_the_table_is_refused(capsys):
    with pytest.raises(SystemExit) as e:
        RICH.main(["--candidate", "leader=radius 9", "--levels", "16", "--makers", "leader", "--seeds", "1"])
    assert e.value.code == 2
    assert "--candidate leader=radius 9: expected MAKER=LABEL" in capsys.readouterr().err


def test_at_208_bits_autowisard_is_the_leader_of_radius_2_seed_for_seed():
    # what "Where the fraction window differs" says: nav-fine's 205 / 206 window recognizes two bits off
    raw = ROOT / "docs" / "rich-sensors"
    grid = json.loads((raw / "rich-sensors-grid.json").read_text())["rows"]
    leader = json.loads((raw / "rich-sensors-leader-r2.json").read_text())["rows"]
    aw = {(r["noise"], r["seed"]): r for r in grid if r["maker"] == "autowisard" and r["levels"] == 16}
    keys = ("hits_first", "hits_last", "forward_first", "forward_last", "states")
    assert len(leader) == len(aw) == 40
    for r in leader:
        assert r["label"] == "radius 2" and {k: r[k] for k in keys} == {k: aw[r["noise"], r["seed"]][k] for k in keys}
