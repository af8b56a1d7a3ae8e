"""The brick's presets are wisardq's presets (a drift here breaks sim-to-brick parity)."""

from __future__ import annotations

from types import ModuleType

import pytest

from wisardq.config.presets import PRESETS


def test_same_preset_names(brick: ModuleType):
    assert set(brick.PRESETS) == set(PRESETS)


@pytest.mark.parametrize("name", sorted(PRESETS))
@pytest.mark.parametrize("seed", [0, 7, 2**64 - 1])
def test_preset_equals_wisardq(brick: ModuleType, name: str, seed: int):
    assert brick.preset_config(name, seed) == PRESETS[name].with_seed(seed).to_dict()


def test_unknown_preset(brick: ModuleType):
    with pytest.raises(brick.KnowledgeError, match="unknown preset"):
        brick.preset_config("paper-mars", 1)
