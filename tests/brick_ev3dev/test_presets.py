"""The brick's presets are wisardq's presets (a drift here breaks sim-to-brick parity)."""

from __future__ import annotations

from types import ModuleType

import pytest

from wisardq.config.presets import FILE_ROBOT, PRESETS

# the presets of the paper's robots; those of robot files on the general sensor model (nav-fine) the brick does
# not run: it drives the EV3's own sensors and reads their Table 1 / Table 4 patterns
PAPER_ROBOT_PRESETS = sorted(n for n, p in PRESETS.items() if p.robot != FILE_ROBOT)


def test_same_preset_names(brick: ModuleType):
    assert set(brick.PRESETS) == set(PAPER_ROBOT_PRESETS)
    assert "nav-fine" in PRESETS and "nav-fine" not in PAPER_ROBOT_PRESETS


@pytest.mark.parametrize("name", PAPER_ROBOT_PRESETS)
@pytest.mark.parametrize("seed", [0, 7, 2**64 - 1])
def test_preset_equals_wisardq(brick: ModuleType, name: str, seed: int):
    assert brick.preset_config(name, seed) == PRESETS[name].with_seed(seed).to_dict()


def test_unknown_preset(brick: ModuleType):
    with pytest.raises(brick.KnowledgeError, match="unknown preset"):
        brick.preset_config("paper-mars", 1)
