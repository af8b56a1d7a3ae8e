"""Bleaching breaks ties of AutoWiSARD's best response (issue 25; docs/autowisard.md #4): of the classes tied at
the best response, the one that answers most as the level a cell must reach is raised wins; with it off, the
lowest index wins. The jumping kernel equals a plain level-by-level reference on random networks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.wnn import autowisard_kernels as K
from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig


def network(cells: np.ndarray, *, bleaching: bool) -> AutoWiSARD:
    """An AutoWiSARD of 1-bit tuples whose classes' RAM cells are ``cells`` (N, 2, K), the mapping the identity."""
    n, _, k = cells.shape
    aw = AutoWiSARD(n, 1, w_min=0.0, w_max=1.0, max_classes=k, bleaching=bleaching, seed=0)
    aw.mapping[:, 0] = np.arange(n)
    aw.rams[:] = cells
    aw.counts[:] = 1
    aw.meta[K.META_CLASSES] = k
    return aw


def test_a_tie_goes_to_the_class_with_the_higher_counts_with_bleaching_and_to_the_lowest_index_without():
    cells = np.zeros((4, 2, 2), dtype=np.uint32)
    cells[:, 0, 0] = 1  # class 0 saw the all-zero pattern once
    cells[:, 0, 1] = [3, 3, 1, 1]  # class 1 saw it often on two RAMs: both answer 4 of 4 at level 1
    x = np.zeros(4, dtype=np.uint8)
    assert network(cells, bleaching=False).classify(x) == 0
    assert network(cells, bleaching=True).classify(x) == 1


def test_a_class_that_is_not_tied_at_the_best_response_never_wins():
    cells = np.zeros((4, 2, 3), dtype=np.uint32)
    cells[:, 0, 0] = 1
    cells[:, 0, 1] = [2, 1, 1, 1]
    cells[:3, 0, 2] = 50  # answers 3 of 4 at level 1, and most at every higher level
    x = np.zeros(4, dtype=np.uint8)
    aw = network(cells, bleaching=True)
    assert aw.classify(x) == 1
    assert aw.learn(x) == (1, "recognized")  # the state the window tested: class 1's response 4 = W_max


def reference_pick(cells: np.ndarray, addr: np.ndarray) -> int:
    """Bleaching by its definition, one level at a time (no jumps)."""
    k = cells.shape[2]
    values = cells[np.arange(addr.size), addr, :]  # (N, K): the addressed counters
    response = (values >= 1).sum(axis=0)
    tied = np.flatnonzero(response == response.max())
    if response.max() == 0:
        return 0
    for level in range(2, int(values.max()) + 2):
        if tied.size == 1:
            break
        answer = (values[:, tied] >= level).sum(axis=0)
        if answer.max() == 0:
            break
        tied = tied[answer == answer.max()]
    assert k > 0
    return int(tied[0])


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 12), st.integers(1, 9), st.integers(0, 2**32 - 1), st.integers(0, 6))
def test_the_kernel_picks_what_the_level_by_level_definition_picks(n, k, seed, top):
    rng = np.random.default_rng(seed)
    cells = rng.integers(0, top + 1, (n, 2, k)).astype(np.uint32)
    cells[:, :, rng.integers(0, k)] = cells[:, :, 0]  # a copy of class 0: ties that never break
    x = rng.integers(0, 2, n).astype(np.uint8)
    aw = network(cells, bleaching=True)
    assert aw.classify(x) == reference_pick(cells, x.astype(np.int64))
    plain = network(cells, bleaching=False).classify(x)
    response = (cells[np.arange(n), x, :] >= 1).sum(axis=0)
    assert plain == int(np.argmax(response)) and response[aw.classify(x)] == response[plain]


def test_bleaching_changes_what_a_trained_network_learns():
    """On patterns near a few places, with a training window, ties happen and bleaching parts the runs."""
    rng = np.random.default_rng(3)
    places = rng.integers(0, 2, (5, 24), dtype=np.uint8)
    x = places[rng.integers(0, 5, 800)] ^ (rng.random((800, 24)) < 0.08).astype(np.uint8)
    runs = {}
    for bleaching in (False, True):
        aw = AutoWiSARD(24, 2, w_min=0.6, w_max=0.9, max_classes=64, bleaching=bleaching, seed=1)
        runs[bleaching] = aw.learn_many(x)
        assert (runs[bleaching][1] == K.TRAINED).any()
    assert not np.array_equal(runs[False][0], runs[True][0])


def test_the_setting_is_recorded_only_when_on_and_needs_the_papers_score_and_full_training():
    assert "bleaching" not in AutoWiSARDConfig().to_dict()
    assert AutoWiSARDConfig(bleaching=True).to_dict()["bleaching"] is True
    with pytest.raises(ValueError, match='needs score "fired"'):
        AutoWiSARDConfig(bleaching=True, score="relative")
    with pytest.raises(ValueError, match="needs full training"):
        AutoWiSARDConfig(bleaching=True, partial=True)
    with pytest.raises(ValueError, match="bleaching must be true or false, got 1"):
        AutoWiSARDConfig(bleaching=1)  # type: ignore[arg-type]
