"""Rewards: Tables 2 and 5, with spins judged against the previous spin."""

import numpy as np
import pytest

from wisardq.rl.rewards import NO_SPIN, TABLE2_SIM, TABLE5_EV3, next_last_spin, reward
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT

T2 = TABLE2_SIM.as_array()


@pytest.mark.parametrize(
    ("action", "last", "hit", "value"),
    [
        (FORWARD, NO_SPIN, True, -0.7),  # Table 2: move forward and hit obstacle
        (FORWARD, SPIN_LEFT, False, 1.0),  # move forward and did not hit
        (SPIN_LEFT, SPIN_LEFT, False, -0.1),  # spin in same direction
        (SPIN_RIGHT, SPIN_RIGHT, False, -0.1),
        (SPIN_RIGHT, SPIN_LEFT, False, -0.3),  # spin in opposite direction
        (SPIN_LEFT, SPIN_RIGHT, False, -0.3),
        (SPIN_LEFT, NO_SPIN, False, -0.1),  # first spin of a run counts as "same"
        (SPIN_LEFT, SPIN_LEFT, True, -0.1),  # a spin cannot hit
    ],
)
def test_table2(action, last, hit, value):
    assert reward(T2, action, last, hit) == value


def test_table5_values_in_table2_order():
    t5 = TABLE5_EV3.as_array()
    assert reward(t5, FORWARD, NO_SPIN, True) == -3.0
    assert reward(t5, FORWARD, NO_SPIN, False) == 3.0
    assert reward(t5, SPIN_LEFT, SPIN_LEFT, False) == 0.5
    assert reward(t5, SPIN_LEFT, SPIN_RIGHT, False) == 0.05
    assert np.all(TABLE5_EV3.as_array() == [-3.0, 3.0, 0.5, 0.05])


def test_forward_moves_keep_the_last_spin():
    last = NO_SPIN
    for action, expected in [
        (FORWARD, NO_SPIN),
        (SPIN_RIGHT, SPIN_RIGHT),
        (FORWARD, SPIN_RIGHT),
        (SPIN_LEFT, SPIN_LEFT),
    ]:
        last = next_last_spin(action, last)
        assert last == expected
