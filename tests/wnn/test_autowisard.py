"""AutoWiSARD: the Figure 6 policy, partial learning, learning control, class cap, determinism."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.wnn import AutoWiSARD

patterns30 = st.lists(st.integers(0, 1), min_size=30, max_size=30)


def random_patterns(n, seed=0, bits=30):
    return np.random.default_rng(seed).integers(0, 2, (n, bits)).astype(np.uint8)


def test_first_pattern_creates_and_then_is_recognized():
    aw = AutoWiSARD(seed=3)
    x = random_patterns(1)[0]
    assert aw.learn(x) == (0, "created")
    assert aw.learn(x) == (0, "recognized")
    assert aw.n_classes == 1
    assert aw.response(x).tolist() == [aw.config.rams]


def test_complement_pattern_creates_a_new_class():
    aw = AutoWiSARD(seed=3)
    x = random_patterns(1)[0]
    aw.learn(x)
    state, event = aw.learn(1 - x)
    assert (state, event) == (1, "created")
    assert aw.response(1 - x)[0] == 0  # no tuple of the complement matches


@settings(max_examples=60, deadline=None)
@given(st.lists(patterns30, min_size=1, max_size=40), st.integers(0, 2**64 - 1))
def test_a_pattern_just_learned_is_recognized(seq, seed):
    aw = AutoWiSARD(seed=seed, max_classes=8)
    for p in seq:
        state, _ = aw.learn(p)
        assert aw.classify(p) == state
        assert aw.learn(p) == (state, "recognized")


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 12), st.integers(0, 1000))
def test_class_cap_is_never_exceeded(cap, seed):
    aw = AutoWiSARD(max_classes=cap, seed=seed)
    states, events = aw.learn_many(random_patterns(300, seed))
    assert aw.n_classes <= cap
    assert states.max() < cap
    assert (events == 0).sum() == aw.n_classes  # one "created" per class, never more
    if aw.n_classes == cap:
        assert aw.cap_events > 0


def test_at_the_cap_recognize_writes_nothing_where_train_widens_the_best_class():
    x = random_patterns(1, 5)[0]
    z = 1 - x  # no RAM fires for z: a "create", which the cap of one class turns into the at_cap rule
    trained, kept = AutoWiSARD(max_classes=1, seed=3), AutoWiSARD(max_classes=1, seed=3, at_cap="recognize")
    for aw in (trained, kept):
        aw.learn(x)
    before = kept.rams.copy()
    assert kept.learn(z) == (0, "recognized")
    assert np.array_equal(kept.rams, before) and kept.class_count(0) == 1 and kept.cap_events == 1
    assert trained.learn(z) == (0, "trained")
    assert trained.class_count(0) == 2 and trained.cap_events == 1
    assert kept.classify(z) == 0 and kept.recall(z) == (0, True)  # still new to every class: eval counts it unseen
    assert kept.config.to_dict()["at_cap"] == "recognize" and "at_cap" not in trained.config.to_dict()


def test_an_unknown_at_cap_rule_is_refused_by_name():
    with pytest.raises(ValueError, match="at_cap must be one of 'train', 'recognize', got 'drop'"):
        AutoWiSARD(at_cap="drop")


def test_trained_class_is_lifted_exactly_to_w_max_by_partial_learning():
    aw = AutoWiSARD(tuple_size=3, w_min=0.2, w_max=0.9, partial=True, seed=11)  # N=10, W_min=2, W_max=9
    x = random_patterns(1, 4)[0]
    aw.learn(x)
    y = x.copy()
    rng = np.random.default_rng(1)
    # flip bits until the response lands inside the window
    for i in rng.permutation(30):
        y[i] ^= 1
        r = aw.response(y)[0]
        if 2 < r < 9:
            break
    r_before = aw.response(y)[0]
    assert 2 < r_before < 9
    assert aw.learn(y) == (0, "trained")
    assert aw.response(y)[0] == 9
    assert aw.class_count(0) == 2


def test_full_training_writes_every_ram():
    aw = AutoWiSARD(tuple_size=3, w_min=0.2, w_max=0.9, partial=False, seed=11)
    x = random_patterns(1, 4)[0]
    aw.learn(x)
    y = x.copy()
    y[:3] ^= 1
    if not 2 < aw.response(y)[0] < 9:
        pytest.skip("pattern outside the window for this mapping")
    aw.learn(y)
    assert aw.response(y)[0] == 10


def test_response_at_or_below_w_min_creates():
    aw = AutoWiSARD(tuple_size=3, w_min=0.5, w_max=0.9, seed=2)  # W_min = 5
    x = random_patterns(1, 9)[0]
    aw.learn(x)
    y = x.copy()
    for i in np.random.default_rng(3).permutation(30):
        y[i] ^= 1
        if aw.response(y)[0] <= 5:
            break
    assert aw.learn(y)[1] == "created"


def test_learning_control_makes_big_classes_harder_to_widen():
    # theta small: need = W_min + N * count / theta grows fast, so a class stops absorbing.
    pats = random_patterns(400, 5)
    free = AutoWiSARD(w_min=0.3, w_max=0.9, theta=None, max_classes=512, seed=1)
    ctrl = AutoWiSARD(w_min=0.3, w_max=0.9, theta=4.0, max_classes=512, seed=1)
    free.learn_many(pats)
    ctrl.learn_many(pats)
    assert ctrl.cap_events == 0
    # W_min=3, N=10: once count >= 3, need = 3 + 10 * 3 / 4 > N, so such a class is never trained
    assert ctrl.counts[: ctrl.n_classes].max() <= 3
    assert ctrl.n_classes > free.n_classes
    assert ctrl.counts[: ctrl.n_classes].max() < free.counts[: free.n_classes].max()


def test_ties_go_to_the_lowest_index():
    aw = AutoWiSARD(tuple_size=1, w_min=0.0, w_max=1.0, seed=0, partial=False)  # N=30, window [0, 30)
    a = np.zeros(30, dtype=np.uint8)
    b = np.zeros(30, dtype=np.uint8)
    a[:15] = 1
    b[15:] = 1
    aw.learn(a)
    aw.learn(b)  # r = 0 <= W_min: a new class
    assert aw.n_classes == 2
    probe = np.zeros(30, dtype=np.uint8)  # matches a on bits 15.., b on bits ..14: 15 each
    assert aw.response(probe).tolist() == [15, 15]
    assert aw.classify(probe) == 0


@given(st.integers(0, 2**64 - 1))
@settings(max_examples=20, deadline=None)
def test_same_seed_same_states(seed):
    pats = random_patterns(200, 8)
    a, b = AutoWiSARD(seed=seed), AutoWiSARD(seed=seed)
    sa, ea = a.learn_many(pats)
    sb, eb = b.learn_many(pats)
    assert np.array_equal(sa, sb) and np.array_equal(ea, eb)
    assert np.array_equal(a.rams, b.rams)


def test_step_by_step_equals_batch():
    pats = random_patterns(300, 2)
    a, b = AutoWiSARD(seed=4, theta=10.0), AutoWiSARD(seed=4, theta=10.0)
    steps = [a.learn(p) for p in pats]
    states, events = b.learn_many(pats)
    names = ("created", "trained", "recognized")
    assert steps == [(int(s), names[e]) for s, e in zip(states, events, strict=True)]
    assert np.array_equal(b.classify_many(pats), [a.classify(p) for p in pats])


def test_classify_is_read_only():
    aw = AutoWiSARD(seed=1)
    aw.learn(random_patterns(1)[0])
    before = aw.rams.copy()
    aw.classify(random_patterns(1, 77)[0])
    assert np.array_equal(before, aw.rams)
    assert AutoWiSARD(seed=1).classify(random_patterns(1)[0]) == -1


def test_mental_image_shows_what_a_class_saw():
    aw = AutoWiSARD(seed=6)
    x = random_patterns(1, 6)[0]
    aw.learn(x)
    assert np.array_equal(aw.mental_image(0), x.astype(float))
    with pytest.raises(ValueError, match="state must be in"):
        aw.mental_image(1)


def test_mental_image_weighs_what_a_class_generalised_over():
    aw = AutoWiSARD(4, 2, w_min=0.5, w_max=1.0, seed=0)
    aw.learn(np.zeros(4, dtype=np.uint8))
    aw.mapping = np.array([[0, 1], [2, 3]])
    aw.rams[:] = 0
    aw.rams[0, 0b01, 0], aw.rams[0, 0b11, 0] = 3, 1  # RAM 0 reads bits (0, 1): bit 0 always on, bit 1 once in 4
    aw.rams[1, 0b10, 0] = 2  # RAM 1 reads bits (2, 3): bit 2 off, bit 3 on
    assert aw.mental_image(0).tolist() == [1.0, 0.25, 0.0, 1.0]
    aw.mapping = np.array([[0, 1], [2, 0]])  # a padded tuple reads input 0 twice: both RAMs count
    assert aw.mental_image(0).tolist() == [(4 + 2) / (4 + 2), 0.25, 0.0, 0.0]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"w_min": 0.9, "w_max": 0.5}, "W_min < W_max"),
        ({"w_min": 0.5, "w_max": 0.52}, "W_min < W_max"),
        ({"w_min": -0.1}, "w_min must be a fraction"),
        ({"w_max": 1.5}, "w_max must be a fraction"),
        ({"theta": 0}, "theta must be a positive"),
        ({"max_classes": 0}, "max_classes"),
        ({"seed": -3}, "seed must be"),
    ],
)
def test_bad_configuration_is_a_clear_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        AutoWiSARD(**kwargs)


def test_bad_patterns_are_refused():
    aw = AutoWiSARD()
    with pytest.raises(ValueError, match="30 bits"):
        aw.learn([1, 0, 1])
    with pytest.raises(ValueError, match="only 0 and 1"):
        aw.learn([2] * 30)


def test_it_clusters_digits_better_than_chance():
    from sklearn.datasets import load_digits

    x, y = load_digits(return_X_y=True)
    bits = (x > 7).astype(np.uint8)
    aw = AutoWiSARD(64, 8, w_min=0.3, w_max=0.7, theta=30.0, max_classes=256, seed=1)
    states, _ = aw.learn_many(bits)
    # purity: share of samples carrying their cluster's majority label
    purity = sum(np.bincount(y[states == c]).max() for c in np.unique(states)) / len(y)
    assert 10 <= aw.n_classes <= 256
    assert purity > 0.5  # a single cluster would score ~0.10


def test_counters_saturate_instead_of_wrapping():
    # A uint32 cell at 2^32 - 1 that is trained again must stay there: a wrap to 0 would make the
    # class forget that cell (issue 15). Class counts and cap events stop at the loader's bound too.
    from wisardq.wnn.autowisard_kernels import CELL_MAX, COUNT_MAX, META_CAP_EVENTS

    aw = AutoWiSARD(tuple_size=3, w_min=0.2, w_max=0.9, partial=False, max_classes=1, seed=11)
    x = random_patterns(1, 4)[0]
    aw.learn(x)
    aw.rams[aw.rams > 0] = CELL_MAX
    aw.counts[0] = COUNT_MAX
    aw.meta[META_CAP_EVENTS] = COUNT_MAX
    y = x.copy()
    y[:3] ^= 1
    assert 2 < aw.response(y)[0] < 9  # inside the window: class 0 is trained on y, every RAM written
    assert aw.learn(y) == (0, "trained")
    assert aw.rams.max() == CELL_MAX and aw.response(x)[0] == 10 and aw.response(y)[0] == 10
    assert int(aw.counts[0]) == COUNT_MAX
    z = 1 - x  # no RAM fires: "create", but the cap of 1 class makes it a (counted) training
    assert aw.learn(z) == (0, "trained")
    assert int(aw.meta[META_CAP_EVENTS]) == COUNT_MAX and aw.response(x)[0] == 10
