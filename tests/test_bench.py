"""Smoke tests of the benchmarks: tiny budgets, the JSON keys are there and positive. No timing asserts."""

import functools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from harness import bench
from harness.report import table

from wisardq.cli import main

ROOT = Path(__file__).resolve().parent.parent
KEYS = (
    "single_cycles_per_s",
    "batch_robot_cycles_per_s",
    "cycles_per_s_10000_segments",
    "autowisard_step_us",
    "cold_start_s",
    "warm_start_s",
)


@pytest.fixture(scope="module", autouse=True)
def _one_poly_world_per_size():
    """Build each poly world once for this module: ``poly_world(10_000)`` goes through the world file's checks
    (about 10 s under load) and the size test, ``bench --json`` and the table test all ask for it. The world is
    frozen and the benchmark only reads it, so sharing it changes nothing a test sees."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(bench, "poly_world", functools.cache(bench.poly_world))
        yield


def test_smoke_peer_world_matches_the_peer_task():
    w = bench.peer_world()
    assert w.size == (10.0, 10.0)
    assert w.segments.shape == (4 + 5 * 4, 4)  # 4 boundary walls + 5 boxes
    assert w.circles.shape == (5, 3)
    assert w.start == (5.0, 5.0, 0.0)


@pytest.mark.parametrize(("n", "expected"), [(10, 10), (100, 104), (10_000, 10_004)])
def test_smoke_poly_world_sizes(n, expected):
    assert bench.poly_world(n).segments.shape[0] == expected


@pytest.mark.slow
def test_smoke_bench_json_has_every_key(capsys):
    assert main(["bench", "--quick", "--json", "--no-peers"]) == 0
    res = json.loads(capsys.readouterr().out)
    for key in KEYS:
        assert key in res, key
        assert res[key] > 0, key
        assert res["figures"][key]["min"] > 0
    assert res["command"] == "wisardq bench --json --quick --no-peers"
    assert "start_error" not in res
    text = table(res)  # the table renders from the JSON alone
    assert "single robot, whole loop" in text and "by `wisardq bench --json --quick --no-peers`" in text


def test_smoke_bench_table_without_start_and_peers(capsys):
    assert main(["bench", "--quick", "--no-peers", "--no-start", "--repeats", "1", "--batch", "3"]) == 0
    out = capsys.readouterr().out
    assert "batch of 3, whole loop" in out and "goal" in out


def test_smoke_missing_peer_is_skipped(tmp_path):
    (tmp_path / "peers").mkdir()
    assert "skipped" in bench.run_peer(tmp_path, "wisardpkg", [])


@pytest.mark.slow
@pytest.mark.skipif(not (ROOT / "benchmarks/.venv-wisardpkg/bin/python").exists(), reason="no wisardpkg venv")
def test_smoke_wisardpkg_peer_runs():
    out = bench.run_peer(ROOT / "benchmarks", "wisardpkg", ["--quick", "--only", "cluswisard_online"])
    assert out["cluswisard_online"]["step_us_median"] > 0


@pytest.mark.slow
def test_smoke_bench_wnn_script():
    p = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks/bench_wnn.py"), "--quick", "--no-peer", "--json"],
        capture_output=True, text=True, check=True, cwd=ROOT,
    )  # fmt: skip
    res = json.loads(p.stdout)
    assert res["random30"]["train_patterns_per_s"]["median"] > 0
    # tuple 32 gives 2 RAMs that mostly memorise (about 0.5 on digits, for wisardpkg too)
    assert all(d["accuracy"] > 0.5 for d in res["digits"] if d["tuple_size"] <= 16)
    assert [d["tuple_size"] for d in res["digits"]] == [2, 4, 8, 16, 32]
    assert all(o["compiled_us"]["median"] > 0 for o in res["online"].values())
    assert res["clusterer"]["settings_tried"] > 0


@pytest.mark.slow
def test_smoke_bench_scale_script(tmp_path):
    subprocess.run(
        [sys.executable, str(ROOT / "benchmarks/bench_scale.py"), "--quick", "--no-ray", "--out", str(tmp_path)],
        capture_output=True, text=True, check=True, cwd=ROOT,
    )  # fmt: skip
    res = json.loads((tmp_path / "scale.json").read_text())
    assert all(p["median"] > 0 for p in res["world_size"] + res["robots"])
    assert all(p["bytes_per_robot"] > 30_000 for p in res["robots"])  # paper-sim's RAMs alone are 30,720 bytes
    assert (tmp_path / "scale_world.png").stat().st_size > 0
    assert (tmp_path / "scale_robots.png").stat().st_size > 0


def test_poly_world_past_the_file_limits_is_the_same_world_shape():
    big = bench.poly_world(100_000)
    assert big.segments.shape == (100_004, 4)
    assert big.index.meta[3] * big.index.meta[4] > 200 * 200  # a grid fine enough for the items
    assert np.array_equal(big.segments[:4], bench.poly_world(10).segments[:4])  # the same boundary walls


def test_a_paired_ratio_is_the_median_of_the_pairs_ratios():
    # ours 10, 20, 30 beside the peer's 10, 5, 30: pairs 1, 4, 1 -> 1, where median / median is 2
    b = {"batch": 4, "big_batch": 8}
    res = {
        "budget": b,
        "figures": {"single_cycles_per_s": {"median": 1.0}, "autowisard_step_us": {"median": 1.0},
                    "batch_robot_cycles_per_s": {"median": 20.0}, "batch_8_robot_cycles_per_s": {"median": 20.0}},
        "peers": {"irsim-x": {"batch": {size: {"batch_robot_steps_per_s": 10.0} for size in ("4", "8")}}},
        "pairs": {"batch4_vs_irsimx_batch4": [1.0, 4.0, 1.0]},
    }  # fmt: skip
    r = bench.ratios(res)
    assert r["batch4_vs_irsimx_batch4"] == 1.0  # the pairs'
    assert r["batch8_vs_irsimx_batch8"] == 2.0  # no pairs: median over median


def test_smoke_paired_batches_without_the_peer_time_ours_alone():
    b = bench.Budget.quick()
    figures, peers, pairs = bench.paired_batches(bench.peer_world(), b, None, lambda s: None)
    assert set(figures) == {"batch_robot_cycles_per_s", f"batch_{b.big_batch}_robot_cycles_per_s",
                            f"batch_{b.batch}_robot_cycles_per_s_1thread",
                            f"batch_{b.big_batch}_robot_cycles_per_s_1thread"}  # fmt: skip
    assert all(len(f.values) == b.repeats and f.median > 0 for f in figures.values())
    assert peers == {} and pairs == {}


def test_smoke_paired_batches_with_the_peer_missing_say_why_and_pair_nothing(tmp_path):
    (tmp_path / "peers").mkdir()  # a benchmarks folder without the peers' venvs
    b = bench.Budget.quick()
    figures, peers, pairs = bench.paired_batches(bench.peer_world(), b, tmp_path, lambda s: None)
    assert all(len(f.values) == b.repeats for f in figures.values())
    assert "no venv" in peers["irsim-x"]["batch_skipped"] and pairs == {}


@pytest.mark.slow
@pytest.mark.skipif(not (ROOT / "benchmarks/.venv-irsimx/bin/python").exists(), reason="no irsim-x venv")
def test_smoke_paired_batches_beside_irsim_x():
    b = bench.Budget(repeats=2, batch=4, batch_cycles=20, big_batch=8)
    figures, peers, pairs = bench.paired_batches(bench.peer_world(), b, ROOT / "benchmarks", lambda s: None)
    assert set(peers) == {"irsim-x", "irsim-x-1thread"} and peers["irsim-x-1thread"]["omp_num_threads"] == "1"
    for size in ("4", "8"):
        assert len(peers["irsim-x"]["batch"][size]["repeats"]) == 2
    assert len(pairs) == 4 and all(len(v) == 2 and min(v) > 0 for v in pairs.values())
    ours, theirs = figures["batch_robot_cycles_per_s"].values, peers["irsim-x"]["batch"]["4"]["repeats"]
    assert pairs["batch4_vs_irsimx_batch4"] == [o / p for o, p in zip(ours, theirs, strict=True)]
