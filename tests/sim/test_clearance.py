"""The clearance map proves only what is true, and proves most of open space."""

from __future__ import annotations

import numpy as np
import pytest
from harness.bench import peer_world
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.sim.clearance import MAX_ITEMS, NOTHING_PROVED, nearest_item
from wisardq.sim.geometry import clear_of, disc_collides, disc_collides_brute
from wisardq.sim.grid import build_grid

coord = st.one_of(st.floats(-1.0, 11.0, allow_nan=False), st.integers(-2, 22).map(lambda k: k * 0.5))


def cell_of(index, x: float, y: float) -> int:
    m = index.meta
    return int((y - m[1]) / m[5]) * int(m[6]) + int((x - m[0]) / m[5])


def test_nearest_item_is_the_distance_the_collision_test_measures() -> None:
    world = peer_world()
    seg, circ = world.index.segments, world.index.circles
    rng = np.random.default_rng(1)
    px, py = rng.uniform(0.0, 10.0, 300), rng.uniform(0.0, 10.0, 300)
    for x, y, d in zip(px, py, nearest_item(px, py, seg, circ), strict=True):
        if d > 1e-6:  # outside every item: a disc of radius d just touches the nearest one
            assert disc_collides_brute(seg, circ, x, y, d * (1 + 1e-9))
            assert not disc_collides_brute(seg, circ, x, y, d * (1 - 1e-9))


@settings(max_examples=100, deadline=None)
@given(
    segs=st.lists(st.tuples(coord, coord, coord, coord), min_size=0, max_size=30),
    circs=st.lists(st.tuples(coord, coord, st.floats(0.01, 2.0)), min_size=0, max_size=6),
    corner=st.tuples(st.integers(0, 127), st.integers(0, 127)),
)
def test_every_point_of_a_cell_is_at_least_its_bound_from_every_item(segs, circs, corner) -> None:
    """The bound holds at a cell's corners, the points farthest from its centre, and just inside them."""
    s = np.array(segs, dtype=np.float64).reshape(-1, 4)
    c = np.array(circs, dtype=np.float64).reshape(-1, 3)
    index = build_grid(s, c)
    m = index.meta
    i, j = min(corner[0], int(m[6]) - 1), min(corner[1], int(m[7]) - 1)
    bound = index.clear[j * int(m[6]) + i]
    eps = m[5] * 1e-6  # inside the cell by far more than rounding
    xs = [m[0] + i * m[5] + eps, m[0] + (i + 1) * m[5] - eps]
    ys = [m[1] + j * m[5] + eps, m[1] + (j + 1) * m[5] - eps]
    px = np.array([x for x in xs for _ in ys])
    py = np.array([y for _ in xs for y in ys])
    assert all(cell_of(index, x, y) == j * int(m[6]) + i for x, y in zip(px, py, strict=True))
    assert np.all(nearest_item(px, py, s, c) >= bound)
    for x, y in zip(px, py, strict=True):  # where the map proves a disc free, the exact test agrees
        for r in (bound * 0.999, bound - 1e-6, 0.01):
            if clear_of(index, x, y, r):
                assert not disc_collides_brute(s, c, x, y, r)
                assert not disc_collides(index, x, y, r)


def test_most_of_the_open_space_of_the_peer_world_is_proved_free() -> None:
    world = peer_world()
    index = world.index
    rng = np.random.default_rng(2)
    px, py = rng.uniform(0.0, 10.0, 4000), rng.uniform(0.0, 10.0, 4000)
    free = [(x, y) for x, y in zip(px, py, strict=True)
            if not disc_collides_brute(index.segments, index.circles, x, y, 0.5)]  # fmt: skip
    proved = [clear_of(index, x, y, 0.2) for x, y in free]
    assert len(free) > 2000 and np.mean(proved) > 0.9  # 0.3 m from everything: the 8 cm cells prove it
    for (x, y), p in zip(free, proved, strict=True):
        assert not p or not disc_collides_brute(index.segments, index.circles, x, y, 0.2)
        assert disc_collides(index, x, y, 0.2) == disc_collides_brute(index.segments, index.circles, x, y, 0.2)


@pytest.mark.parametrize(("x", "y"), [(-5.0, 3.0), (3.0, 1e9), (float("nan"), 3.0), (3.0, float("inf"))])
def test_points_outside_the_map_prove_nothing(x: float, y: float) -> None:
    assert not clear_of(peer_world().index, x, y, 0.0)


def test_a_world_of_more_items_than_the_map_takes_proves_nothing() -> None:
    n = MAX_ITEMS + 1
    segs = np.array([[k * 0.1, 0.0, k * 0.1, 0.05] for k in range(n)])
    index = build_grid(segs, np.zeros((0, 3)))
    assert index.clear.shape == (1,) and index.clear[0] == NOTHING_PROVED
    assert not clear_of(index, 5.0, 40.0, 0.0)
    assert disc_collides(index, 0.0, 0.02, 0.01) and not disc_collides(index, 5.0, 40.0, 0.1)
