"""The sonar direction cache (robot.new_fan / sonar13_directions): whatever it holds and however it got
there, the current entry is what a fresh cache computes for that heading, to the bit (issue 17)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.sim.robot import FAN_SIZE, FAN_SLOT_DEG, FAN_SLOTS, FAN_WORLD_EXACT, new_fan, sonar13_directions


def fresh(heading: float) -> np.ndarray:
    fan = new_fan()
    sonar13_directions(heading, fan)
    return fan[:FAN_WORLD_EXACT].copy()


def slot_of(fan: np.ndarray, heading: float) -> np.ndarray:
    base = FAN_SIZE * (1 + int(heading / FAN_SLOT_DEG))
    return fan[base : base + FAN_WORLD_EXACT]


lattice = st.integers(0, 11).map(lambda k: 30.0 * k)  # the paper's headings, start 0, 30° spins
heading = st.one_of(lattice, st.floats(0.0, 360.0, exclude_max=True), st.floats(-720.0, 720.0))


@settings(max_examples=200, deadline=None)
@given(st.lists(heading, min_size=1, max_size=60))
def test_every_visit_gives_what_a_fresh_cache_gives(headings: list[float]) -> None:
    fan = new_fan()
    for h in headings:
        sonar13_directions(h, fan)
        # the key matches as numbers do (-0.0 finds 0.0's entry); what it keys is the heading's, to the bit
        assert fan[0] == h
        assert fan[1:FAN_WORLD_EXACT].tobytes() == fresh(h)[1:].tobytes()


def test_a_spin_back_reads_the_kept_slot_and_sectors_share_one() -> None:
    fan = new_fan()
    for h in (0.0, 30.0, 60.0):
        sonar13_directions(h, fan)
    # the kept entry is what is copied back: poison it and the spin back to 30° shows the poison
    slot_of(fan, 30.0)[1] = 7.0
    sonar13_directions(30.0, fan)
    assert fan[1] == 7.0
    # 31° shares 30°'s sector (22.5° - 45°): it computes its own and takes the slot over
    sonar13_directions(31.0, fan)
    assert fan[:FAN_WORLD_EXACT].tobytes() == fresh(31.0).tobytes()
    assert slot_of(fan, 30.0)[0] == 31.0
    sonar13_directions(30.0, fan)
    assert fan[:FAN_WORLD_EXACT].tobytes() == fresh(30.0).tobytes()


def test_headings_outside_a_turn_are_computed_not_kept() -> None:
    fan = new_fan()
    sonar13_directions(-30.0, fan)
    sonar13_directions(390.0, fan)
    assert all(np.isnan(fan[FAN_SIZE * s]) for s in range(1, 1 + FAN_SLOTS))
    assert fan[:FAN_WORLD_EXACT].tobytes() == fresh(390.0).tobytes()
