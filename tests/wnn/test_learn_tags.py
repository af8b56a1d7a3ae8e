"""A learn step compiled for one score and one training (AW.SCORE_*, AW.TRAIN_*) is the run-time-chosen
step, bit for bit, for every combination; and the fused rollout picks the tags its robots share."""

import numpy as np
import pytest

from wisardq.loop.rollout import learn_tags, robot_rows
from wisardq.wnn import autowisard_kernels as AW
from wisardq.wnn.autowisard import AutoWiSARD


def stream(relative: bool, partial: bool, tagged: bool, mirrored: bool = False,
           at_cap: str = "train", bleaching: bool = False) -> tuple[np.ndarray, ...]:  # fmt: skip
    aw = AutoWiSARD(30, 3, w_min=0.6, w_max=0.9, max_classes=12, partial=partial,
                    score="relative" if relative else "fired", seed=5, at_cap=at_cap, bleaching=bleaching)  # fmt: skip
    rng = np.random.default_rng(0)
    base = rng.integers(0, 2, (6, 30), dtype=np.uint8)
    flips = rng.random((600, 30)) < 0.12
    patterns = (base[rng.integers(0, 6, 600)] ^ flips).astype(np.uint8)
    addr = np.empty(aw.mapping.shape[0], dtype=np.int64)
    scratch = AW.new_scratch(aw.rams)
    score = AW.score_tag(relative, aw.mapping.shape[0] if mirrored else 0) if tagged else AW.SCORE_ANY
    train = AW.train_tag(partial) if tagged else AW.TRAIN_ANY
    mirror = AW.new_mirror(aw.rams) if score is AW.SCORE_MIRRORED else AW.NO_MIRROR
    out = np.empty((600, 2), dtype=np.int64)
    for i, x in enumerate(patterns):
        out[i] = AW.learn_tagged(score, train, aw.rams, mirror, aw.counts, aw.meta, aw.mapping, aw.rule, x,
                                 aw.rng.state, addr, scratch)  # fmt: skip
    if score is AW.SCORE_MIRRORED:  # the mirror the steps kept is the one the RAMs give
        assert np.array_equal(mirror, AW.new_mirror(aw.rams))
    return out, aw.rams.copy(), aw.counts.copy()


@pytest.mark.parametrize("relative", [False, True])
@pytest.mark.parametrize("partial", [False, True])
@pytest.mark.parametrize("mirrored", [False, True])
def test_tagged_learn_equals_the_run_time_choice(relative, partial, mirrored):
    tagged = stream(relative, partial, tagged=True, mirrored=mirrored)
    generic = stream(relative, partial, tagged=False)
    for a, b in zip(tagged, generic, strict=True):
        assert np.array_equal(a, b)
    events = tagged[0][:, 1]
    assert (events == AW.CREATED).any() and (events == AW.TRAINED).any()  # both rules ran


@pytest.mark.parametrize("mirrored", [False, True])
def test_recognize_at_the_cap_tagged_equals_the_run_time_choice(mirrored):
    tagged = stream(False, False, tagged=True, mirrored=mirrored, at_cap="recognize")
    generic = stream(False, False, tagged=False, at_cap="recognize")
    for a, b in zip(tagged, generic, strict=True):
        assert np.array_equal(a, b)
    trained = stream(False, False, tagged=True, mirrored=mirrored)  # the default rule, the same patterns
    assert not np.array_equal(tagged[1], trained[1])  # the cap was reached and the two rules parted there


@pytest.mark.parametrize("mirrored", [False, True])
def test_bleaching_tagged_equals_the_run_time_choice(mirrored):
    tagged = stream(False, False, tagged=True, mirrored=mirrored, bleaching=True)
    generic = stream(False, False, tagged=False, bleaching=True)
    for a, b in zip(tagged, generic, strict=True):
        assert np.array_equal(a, b)
    plain = stream(False, False, tagged=True, mirrored=mirrored)  # ties to the lowest index, the same patterns
    assert not np.array_equal(tagged[0], plain[0])  # ties happened, and bleaching broke them otherwise


def test_batch_tags_are_shared_or_any():
    rows = robot_rows(3)
    score, train = learn_tags(rows, 15)
    assert score is AW.SCORE_MIRRORED and train is AW.TRAIN_FULL
    assert learn_tags(rows, AW.MIRROR_MAX_RAMS + 1)[0] is AW.SCORE_FIRED  # counts that would not fit a byte
    rows["relative"] = 1
    rows["partial"] = 1
    score, train = learn_tags(rows, 15)
    assert score is AW.SCORE_RELATIVE and train is AW.TRAIN_PARTIAL
    rows[0]["partial"] = 0
    assert learn_tags(rows, 15)[1] is AW.TRAIN_ANY


def test_the_mirror_scores_as_the_rams_do():
    """best_mirrored gives best_fired's class and score on RAMs with many classes, ties included."""
    rng = np.random.default_rng(3)
    # a cap of 1 or 3 classes too: the mirror's last word then holds classes past the cap
    for k_max, k in ((1, 1), (3, 2), (3, 3), *((128, k) for k in (1, 7, 8, 9, 27, 64, 100))):
        shape = (15, 4, k_max)
        rams = (rng.random(shape) < 0.4).astype(np.uint32) * rng.integers(1, 5, shape, dtype=np.uint32)
        rams[:, :, k:] = 0
        mirror = AW.new_mirror(rams)
        for _ in range(50):
            addr = rng.integers(0, 4, 15).astype(np.int64)
            mirrored = AW.best_mirrored(mirror, k, addr, AW.new_scratch(rams))
            assert mirrored == AW.best_fired(rams, k, addr, AW.new_scratch(rams))


def test_the_fused_rollout_keeps_its_mirror_true_to_its_rams():
    """After thousands of learn steps in a batch, the mirror the kernels kept is the one the RAMs give."""
    from harness import bench

    from wisardq.loop.rollout import run_batch

    world = bench.peer_world()
    arrays = bench.make_arrays(world, 3)
    out = run_batch(world.index, arrays, 2000)
    assert (out.events == AW.CREATED).sum() > 3 * 5 and (out.events == AW.TRAINED).any()
    assert np.array_equal(arrays.mirrors, AW.new_mirror(arrays.rams))


def test_the_scratch_holds_every_class_count_of_the_mirrors_words():
    # best_mirrored writes 8 counts per mirror word: with 2 RAMs and a cap of 1 class that is 8 > 2 N, 2 K
    for n_rams, k_max in ((2, 1), (1, 3), (15, 128), (3, 9)):
        rams = np.zeros((n_rams, 4, k_max), dtype=np.uint32)
        assert AW.new_scratch(rams).shape[0] >= 8 * AW.new_mirror(rams).shape[-1]
        rams[:, 0, k_max - 1] = 1
        assert AW.best_mirrored(AW.new_mirror(rams), k_max, np.zeros(n_rams, dtype=np.int64), AW.new_scratch(rams)) == (
            k_max - 1, float(n_rams))
