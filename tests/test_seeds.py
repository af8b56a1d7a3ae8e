"""Held-out evaluation: disjoint seed sets, the intervals of the report, ``reproduce --seeds``."""

import itertools

import numpy as np
import pytest

from doc_figures import benchmark_script
from wisardq.cli import main
from wisardq.experiments import seeds
from wisardq.experiments.common import judge, mean_ci, median_ci
from wisardq.experiments.reproduce import report_seeds


def test_seed_sets_are_disjoint():
    calibration = set(seeds.CALIBRATION_SEEDS) | set(seeds.CALIBRATION_LEARNING_SEEDS)
    for a, b in itertools.combinations([calibration, set(seeds.REPORT_SEEDS), set(seeds.TEST_SEEDS)], 2):
        assert not a & b
    assert len(seeds.REPORT_SEEDS) >= 100 and len(seeds.TEST_SEEDS) >= 100


def test_calibration_uses_the_calibration_seeds():
    mod = benchmark_script("calibration")
    assert list(seeds.CALIBRATION_SEEDS) == mod.SEEDS
    assert list(seeds.CALIBRATION_LEARNING_SEEDS) == mod.LEARN_SEEDS


def test_report_seeds_are_the_first_n_held_out_seeds():
    assert report_seeds(3) == [1000, 1001, 1002]
    with pytest.raises(ValueError):
        report_seeds(len(seeds.REPORT_SEEDS) + 1)


def test_reproduce_refuses_more_seeds_than_held_out(capsys):
    with pytest.raises(SystemExit) as e:
        main(["reproduce", "--seeds", str(len(seeds.REPORT_SEEDS) + 1), "--out", "unused"])
    assert e.value.code == 2


def test_median_interval_is_the_exact_order_statistic_one():
    # n = 10: [x_(2), x_(9)], coverage 1 - 2 * 11 / 1024 = 97.9 %; n = 100: [x_(40), x_(61)]
    est = median_ci(np.arange(10) * 10)
    assert (est.value, est.lo, est.hi) == (45, 10, 80) and est.method == "order statistics"
    est = median_ci(np.arange(1, 101))
    assert (est.lo, est.hi) == (40, 61)
    assert "coverage" in median_ci([1, 2, 3]).method  # too few seeds for 95 %


def test_mean_interval_is_a_seeded_bootstrap():
    v = np.random.default_rng(0).normal(5, 1, 200)
    a, b = mean_ci(v), mean_ci(v)
    assert a == b and a.lo < v.mean() < a.hi
    assert 0.2 < a.hi - a.lo < 0.35  # about 2 * 1.96 / sqrt(200)


def test_judge_says_why():
    est = median_ci(np.arange(1, 101))  # [40, 61]
    assert judge(est, 12, 80, 50, "{:g}") == (True, "interval [40, 61] inside the target; the paper's 50 is inside it")
    ok, reason = judge(est, None, 50, 70, "{:g}")
    assert not ok and "reaches above 50" in reason and "paper's 70 is above it" in reason


def test_nav_calibration_worlds_are_none_of_the_reported_worlds():
    from wisardq.experiments import generalisation

    reported = set(seeds.NAV_WORLD_SEEDS) | set(generalisation.TARGET_WORLD_SEEDS)
    reported |= set(generalisation.SOURCE_WORLD_SEEDS)
    assert not set(seeds.NAV_CALIBRATION_WORLD_SEEDS) & reported
