"""AutoWiSARD that never trains, at 1-bit tuples, is the leader clusterer (issue 25, docs/autowisard.md "When the
WNN helps"): a 1-bit RAM fires when its bit matches, so the response is L minus the Hamming distance, and a
window W_min = L - 2, W_max = L - 1 recognizes one bit off (radius 1), creates otherwise and trains nothing;
with at_cap="recognize" it joins the nearest class at the cap, as the leader does. Ties go to the lowest
index in both. The same states, events, cap events and scores, pattern for pattern."""

from __future__ import annotations

import numpy as np
import pytest

from wisardq.wnn.autowisard import AutoWiSARD
from wisardq.wnn.leader import LeaderClusterer


def noisy_thermometers(n: int, seed: int) -> np.ndarray:
    """n readings of 5 sensors, each an 8-level thermometer (40 bits), near a few places, with level noise."""
    rng = np.random.default_rng(seed)
    places = rng.integers(0, 9, (6, 5))
    levels = np.clip(places[rng.integers(0, 6, n)] + rng.integers(-1, 2, (n, 5)), 0, 8)
    return (np.arange(8)[None, None, :] < levels[:, :, None]).reshape(n, 40).astype(np.uint8)


@pytest.mark.parametrize(("cap", "seed"), [(8, 0), (64, 1), (512, 2)])
def test_a_one_bit_autowisard_that_never_trains_is_the_leader_of_radius_1(cap, seed):
    x = noisy_thermometers(600, seed)
    aw = AutoWiSARD(40, 1, w_min=38 / 40, w_max=39 / 40, max_classes=cap, at_cap="recognize", seed=seed)
    leader = LeaderClusterer(40, max_classes=cap, radius=1)
    assert (aw.config.w_min_count, aw.config.w_max_count) == (38, 39)
    a_states, a_events = aw.learn_many(x)
    l_states, l_events = leader.learn_many(x)
    assert np.array_equal(a_states, l_states) and np.array_equal(a_events, l_events)
    assert (aw.n_classes, aw.cap_events) == (leader.n_classes, leader.cap_events)
    assert not (a_events == 1).any()  # nothing trained
    assert cap > 8 or aw.cap_events > 0  # the small cap is reached, so the at-cap rule ran too


def test_with_training_at_the_cap_it_is_not():
    x = noisy_thermometers(600, 0)
    aw = AutoWiSARD(40, 1, w_min=38 / 40, w_max=39 / 40, max_classes=8, seed=0)  # at_cap="train"
    leader = LeaderClusterer(40, max_classes=8, radius=1)
    assert not np.array_equal(aw.learn_many(x)[1], leader.learn_many(x)[1])
