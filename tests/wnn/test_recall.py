"""``recall(bits)``, the read-only question ``wisardq eval`` asks every state maker: which state is the
pattern's, and would learning it have made a new one? It must answer what ``learn`` would do, and
change nothing."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from wisardq.wnn.autowisard import AutoWiSARDConfig
from wisardq.wnn.state_makers import STATE_MAKERS, StateMakerOptions, make_state_maker

CONFIGS = {
    "paper": AutoWiSARDConfig(max_classes=12),
    "learning-control": AutoWiSARDConfig(max_classes=12, theta=4.0),
    "partial": AutoWiSARDConfig(max_classes=12, partial=True, seed=3),
    "nav-window": AutoWiSARDConfig(max_classes=12, w_min=0.9, w_max=1.0),
}


def patterns(seed: int, n: int) -> np.ndarray:
    """Eight prototypes, half of them repeated exactly and half with 1 to 6 bits flipped, so that every rule
    fires: created, trained or recognized, and the cap (12 states) is reached."""
    rng = np.random.default_rng(seed)
    protos = rng.integers(0, 2, (8, 30), dtype=np.uint8)
    out = protos[rng.integers(0, 8, n)].copy()
    for row in out:
        if rng.random() < 0.5:
            row[rng.choice(30, rng.integers(1, 7), replace=False)] ^= 1
    return out


def state_arrays(maker: object) -> dict[str, np.ndarray]:
    return {k: v.copy() for k, v in vars(maker).items() if isinstance(v, np.ndarray) and not k.startswith("_")}


@pytest.mark.parametrize("config", CONFIGS, ids=list(CONFIGS))
@pytest.mark.parametrize("name", STATE_MAKERS)
def test_recall_answers_what_learn_would_do_and_changes_nothing(name, config):
    maker = make_state_maker(name, CONFIGS[config], StateMakerOptions(radius=3))
    assert maker.recall(np.zeros(30, dtype=np.uint8)) == (-1, True)
    seen = {"created": 0, "trained": 0, "recognized": 0, "cap": 0}
    for x in patterns(sorted(CONFIGS).index(config), 400):
        before = state_arrays(maker)
        rng_before = maker.rng.get_state() if hasattr(maker, "rng") else None
        state, unseen = maker.recall(x)
        after = state_arrays(maker)
        assert before.keys() == after.keys()
        for k in before:
            assert np.array_equal(before[k], after[k]), f"recall changed {k}"
        if rng_before is not None:
            assert maker.rng.get_state() == rng_before
        assert state == maker.classify(x)
        trial = copy.deepcopy(maker)
        caps = trial.cap_events
        learned, event = trial.learn(x)
        capped = trial.cap_events > caps
        assert unseen == (event == "created" or capped), (event, capped)
        if not unseen:
            assert learned == state  # a known pattern is learned into the state recall named
        seen["cap" if capped else event] += 1
        maker.learn(x)
    assert seen["created"] > 0 and seen["cap"] > 0 and seen["recognized"] + seen["trained"] > 0, seen


def test_recall_of_the_relative_score_follows_its_window():
    cfg = dataclasses.replace(CONFIGS["paper"], score="relative")
    maker = make_state_maker("autowisard", cfg)
    for x in patterns(5, 200):
        trial = copy.deepcopy(maker)
        caps = trial.cap_events
        _, event = trial.learn(x)
        assert maker.recall(x)[1] == (event == "created" or trial.cap_events > caps)
        maker.learn(x)
