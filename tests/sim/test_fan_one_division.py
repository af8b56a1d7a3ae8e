"""cast_fan_brute's division-free side tests (``one_division``) give the ranges of the two-division test to
the bit wherever their bounds hold (geometry.sides_exact), and the sonar fan uses them only there."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wisardq.sim.geometry import SIDES_MAX, SIDES_MIN, cast_fan_brute, fan_front, segments_sides_exact, sides_exact
from wisardq.sim.robot import FAN_DIRS_EXACT, FAN_WORLD_EXACT, new_fan, sonar13_rays_fan

NO_CIRCLES = np.zeros((0, 3))


def both(segments: np.ndarray, x: float, y: float, dxs: np.ndarray, dys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    two, one = np.empty(dxs.shape[0]), np.empty(dxs.shape[0])
    cast_fan_brute(segments, NO_CIRCLES, x, y, dxs, dys, fan_front(dxs, dys), 9.0, two, False)
    cast_fan_brute(segments, NO_CIRCLES, x, y, dxs, dys, fan_front(dxs, dys), 9.0, one, True)
    return two, one


def fan_of(heading_deg: float) -> tuple[np.ndarray, np.ndarray]:
    a = np.radians(heading_deg + 90.0 - 15.0 * np.arange(13))
    return np.cos(a), np.sin(a)


def test_random_worlds_and_fans_agree_to_the_bit() -> None:
    rng = np.random.default_rng(17)
    for _ in range(300):
        segs = rng.uniform(-4.0, 4.0, (30, 4))
        x, y = rng.uniform(-4.0, 4.0, 2)
        dxs, dys = fan_of(rng.uniform(0.0, 360.0))
        two, one = both(segs, float(x), float(y), dxs, dys)
        assert np.array_equal(two.view(np.uint64), one.view(np.uint64))
        assert np.isfinite(two).any() or (two == np.inf).all()


def test_degenerate_fans_agree_to_the_bit() -> None:
    """Rays through segment ends, along segments, from on a segment's line, axis-aligned walls."""
    rng = np.random.default_rng(3)
    grid = np.round(rng.uniform(0.0, 5.0, (400, 4)) * 4.0) / 4.0  # ends on a 0.25 m grid: many collinear cases
    hits = 0
    for i in range(200):
        segs = grid[rng.integers(0, 400, 12)]
        x, y = segs[0, 0], segs[1, 3]  # the robot on a segment end's x and another's y
        heading = 15.0 * int(rng.integers(0, 24))  # rays at multiples of 15 degrees: along the walls
        dxs, dys = fan_of(heading)
        two, one = both(segs, float(x), float(y), dxs, dys)
        assert np.array_equal(two.view(np.uint64), one.view(np.uint64)), i
        hits += int(np.isfinite(two).sum())
    assert hits > 500  # the cases really hit segments


@given(
    st.lists(st.tuples(*[st.integers(-40, 40)] * 4), min_size=1, max_size=8),
    st.integers(-40, 40),
    st.integers(-40, 40),
    st.integers(0, 71),
)
def test_any_small_grid_world_agrees_to_the_bit(ends: list[tuple[int, ...]], xi: int, yi: int, h: int) -> None:
    segs = np.array(ends, dtype=np.float64) * 0.125
    dxs, dys = fan_of(5.0 * h)
    two, one = both(segs, xi * 0.125, yi * 0.125, dxs, dys)
    assert np.array_equal(two.view(np.uint64), one.view(np.uint64))


def test_the_bounds_are_needed() -> None:
    """A quotient that underflows to -0 is a hit (s = -0 >= 0); the division-free test would call it a
    miss, so a subnormal coordinate is outside the bounds and the fan divides twice."""
    seg = np.array([[1.0, 5e-324, 1.0, 4.0]])
    two, one = both(seg, 0.0, 0.0, np.array([1.0]), np.array([0.0]))
    assert two[0] == 1.0 and one[0] == 9.0  # the exact test hits at 1 m; unguarded, the other misses
    assert not segments_sides_exact(seg)


@pytest.mark.parametrize(
    ("value", "exact"),
    [(0.0, True), (-0.0, True), (1.0, True), (-3.5, True), (SIDES_MIN, True), (SIDES_MAX, True),
     (SIDES_MIN / 2, False), (5e-324, False), (SIDES_MAX * 2, False), (math.inf, False), (math.nan, False)],
)  # fmt: skip
def test_sides_exact_bounds(value: float, exact: bool) -> None:
    assert sides_exact(value) is exact


def test_the_sonar_fan_divides_twice_outside_the_bounds() -> None:
    """The fan checks the world once and the directions on each refresh; its ranges are the exact ones."""
    inside = np.array([[0.0, 0.0, 5.0, 0.0], [5.0, 0.0, 5.0, 5.0], [5.0, 5.0, 0.0, 5.0], [0.0, 5.0, 0.0, 0.0]])
    tiny = inside.copy()
    tiny[0, 1] = 1e-300  # a wall end a hair above 0: outside the bounds
    pose = np.array([2.5, 2.5, 30.0])
    for segs, world_exact in ((inside, 1.0), (tiny, 0.0)):
        fan, out = new_fan(), np.empty(13)
        sonar13_rays_fan(segs, NO_CIRCLES, pose, 0.2, 4.8, fan, out)
        assert fan[FAN_WORLD_EXACT] == world_exact and fan[FAN_DIRS_EXACT] == 1.0
        dxs, dys = fan[1:14], fan[14:27]
        ref = np.empty(13)
        cast_fan_brute(segs, NO_CIRCLES, 2.5, 2.5, dxs, dys, fan_front(dxs, dys), 5.0, ref, False)
        assert np.array_equal(out, np.minimum(np.maximum(ref - 0.2, 0.0), 4.8))
