"""The grid index returns exactly what brute force returns."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.rng import SplitMix64
from wisardq.sim.geometry import cast_fan_brute, cast_ray, cast_ray_brute, disc_collides, disc_collides_brute, fan_front
from wisardq.sim.grid import MAX_CELLS, build_grid, choose_cell_size

# Coordinates on and off cell borders: multiples of 0.5 land exactly on borders of 0.5 / 1.0 cells.
coord = st.one_of(st.floats(-1.0, 11.0, allow_nan=False), st.integers(-2, 22).map(lambda k: k * 0.5))
segment = st.tuples(coord, coord, coord, coord)
circle = st.tuples(coord, coord, st.floats(0.01, 2.0))
angle = st.one_of(
    st.floats(-4 * math.pi, 4 * math.pi, allow_nan=False), st.integers(-8, 8).map(lambda k: k * math.pi / 4)
)
cell = st.sampled_from([None, 0.05, 0.5, 1.0, 2.7, 50.0])


@settings(max_examples=150, deadline=None)
@given(
    segs=st.lists(segment, min_size=0, max_size=40),
    circs=st.lists(circle, min_size=0, max_size=8),
    cell_size=cell,
    rays=st.lists(st.tuples(coord, coord, angle, st.floats(0.0, 20.0)), min_size=1, max_size=20),
)
def test_cast_ray_grid_equals_brute_force(
    segs: list[tuple[float, ...]],
    circs: list[tuple[float, ...]],
    cell_size: float | None,
    rays: list[tuple[float, float, float, float]],
) -> None:
    s = np.array(segs, dtype=np.float64).reshape(-1, 4)
    c = np.array(circs, dtype=np.float64).reshape(-1, 3)
    index = build_grid(s, c, cell_size)
    for x, y, a, max_range in rays:
        assert cast_ray(index, x, y, a, max_range) == cast_ray_brute(s, c, x, y, a, max_range)


@settings(max_examples=200, deadline=None)
@given(
    segs=st.lists(segment, min_size=0, max_size=40),
    circs=st.lists(circle, min_size=0, max_size=8),
    origin=st.tuples(coord, coord, st.floats(0.0, 20.0)),
    angles=st.lists(angle, min_size=1, max_size=16),
)
def test_a_fan_of_rays_equals_one_ray_at_a_time(
    segs: list[tuple[float, ...]],
    circs: list[tuple[float, ...]],
    origin: tuple[float, float, float],
    angles: list[float],
) -> None:
    s = np.array(segs, dtype=np.float64).reshape(-1, 4)
    c = np.array(circs, dtype=np.float64).reshape(-1, 3)
    x, y, max_range = origin
    dxs = np.array([math.cos(v) for v in angles])  # the directions cast_ray_brute computes
    dys = np.array([math.sin(v) for v in angles])
    out = np.empty(len(angles))
    cast_fan_brute(s, c, x, y, dxs, dys, fan_front(dxs, dys), max_range, out)
    assert out.tolist() == [cast_ray_brute(s, c, x, y, v, max_range) for v in angles]


@pytest.mark.parametrize("world", ["env1", "env2", "ev3-arena"])
def test_sonar13_fan_equals_the_grid_walk_in_the_built_in_worlds(world: str) -> None:
    from wisardq.loop.session import resolve_world
    from wisardq.sim.geometry import FAN_BRUTE_MAX_ITEMS
    from wisardq.sim.robot import DEG, SONAR13_FIRST_DEG, SONAR13_SPACING_DEG, sonar13_kernel

    w = resolve_world(world)
    index = w.index
    assert len(index.segments) + len(index.circles) <= FAN_BRUTE_MAX_ITEMS  # the fan path is taken
    rng = SplitMix64(4)
    out = np.empty(13)
    for _ in range(3000):
        pose = np.array([rng.random() * w.size[0], rng.random() * w.size[1], rng.random() * 360.0])
        sonar13_kernel(index, pose, 0.15, 2.0, 0.0, out)
        walk = [cast_ray(index, pose[0], pose[1], (pose[2] + (SONAR13_FIRST_DEG - SONAR13_SPACING_DEG * k)) * DEG,
                         2.15) for k in range(13)]  # fmt: skip
        assert out.tolist() == [min(max(t - 0.15, 0.0), 2.0) for t in walk]


@settings(max_examples=150, deadline=None)
@given(
    segs=st.lists(segment, min_size=0, max_size=40),
    circs=st.lists(circle, min_size=0, max_size=8),
    cell_size=cell,
    discs=st.lists(st.tuples(coord, coord, st.floats(0.0, 3.0)), min_size=1, max_size=20),
)
def test_disc_collides_grid_equals_brute_force(
    segs: list[tuple[float, ...]],
    circs: list[tuple[float, ...]],
    cell_size: float | None,
    discs: list[tuple[float, float, float]],
) -> None:
    s = np.array(segs, dtype=np.float64).reshape(-1, 4)
    c = np.array(circs, dtype=np.float64).reshape(-1, 3)
    index = build_grid(s, c, cell_size)
    for x, y, r in discs:
        assert disc_collides(index, x, y, r) == disc_collides_brute(s, c, x, y, r)


def _random_world(n: int, seed: int, width: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    rng = SplitMix64(seed)
    segs = np.zeros((n, 4))
    for k in range(n):
        x, y, a = rng.random() * width, rng.random() * width, rng.random() * 2 * math.pi
        segs[k] = (x, y, x + 0.3 * math.cos(a), y + 0.3 * math.sin(a))
    return segs, np.array([[10.0, 10.0, 0.5], [30.0, 20.0, 1.0]])


def test_many_rays_in_a_dense_world_match_brute_force() -> None:
    segs, circs = _random_world(3000, seed=3)
    index = build_grid(segs, circs)
    rng = SplitMix64(9)
    for _ in range(2000):
        x, y, a = rng.random() * 50, rng.random() * 50, rng.random() * 2 * math.pi
        assert cast_ray(index, x, y, a, 1.65) == cast_ray_brute(segs, circs, x, y, a, 1.65)
        assert cast_ray(index, x, y, a, 60.0) == cast_ray_brute(segs, circs, x, y, a, 60.0)
        assert disc_collides(index, x, y, 0.15) == disc_collides_brute(segs, circs, x, y, 0.15)


def test_csr_lists_every_item_in_the_cells_of_its_points() -> None:
    segs, circs = _random_world(500, seed=1)
    index = build_grid(segs, circs)
    gx0, gy0, size, nx, ny = index.meta[:5]
    nx, ny = int(nx), int(ny)
    assert index.cell_start.shape == (nx * ny + 1,)
    assert index.cell_start[0] == 0 and index.cell_start[-1] == index.cell_items.size
    assert np.all(np.diff(index.cell_start) >= 0)
    for k, (x0, y0, x1, y1) in enumerate(segs):
        for t in (0.0, 0.37, 1.0):
            i = int((x0 + t * (x1 - x0) - gx0) // size)
            j = int((y0 + t * (y1 - y0) - gy0) // size)
            c = j * nx + i
            assert k in index.cell_items[index.cell_start[c] : index.cell_start[c + 1]]


def test_cell_size_keeps_a_few_items_per_cell() -> None:
    segs, circs = _random_world(10_000, seed=2)
    index = build_grid(segs, circs)
    counts = np.diff(index.cell_start)
    # About two items per cell by construction; a short segment touches at most a few cells.
    assert counts.mean() < 6.0
    assert counts.max() < 40


def test_choose_cell_size_bounds() -> None:
    assert choose_cell_size(6.0, 4.0, 1) == 6.0  # one item: one cell, at most the larger side
    assert math.isclose(choose_cell_size(10.0, 10.0, 200), 1.0)  # sqrt(2 * 100 / 200)
    tiny = choose_cell_size(100.0, 100.0, 10**9)
    assert (100.0 / tiny) ** 2 <= MAX_CELLS * 1.0001


def test_ray_does_not_stop_at_a_far_hit_of_an_early_cell() -> None:
    # The long sloping wall crosses the ray's first cell but meets the ray only at x = 2.6; the short
    # wall at x = 1.5 is nearer. A DDA that stops at the first cell with any hit returns 2.1.
    segs = np.array([[0.2, 0.9, 5.0, 0.1], [1.5, 0.0, 1.5, 1.0]])
    circs = np.zeros((0, 3))
    index = build_grid(segs, circs, cell_size=1.0)
    assert cast_ray_brute(segs[:1], circs, 0.5, 0.5, 0.0, 10.0) == pytest.approx(2.1, abs=1e-12)
    assert cast_ray(index, 0.5, 0.5, 0.0, 10.0) == 1.0


def test_registration_in_chunks_gives_the_same_index(monkeypatch) -> None:
    from wisardq.sim import grid

    rng = np.random.default_rng(3)
    segs = rng.uniform(-1.0, 11.0, (300, 4))
    circs = np.column_stack([rng.uniform(0.0, 10.0, (20, 2)), rng.uniform(0.05, 1.0, 20)])
    whole = build_grid(segs, circs, 0.2)
    monkeypatch.setattr(grid, "PAIRS_PER_CHUNK", 7)  # many chunks, some of one item only
    chunked = build_grid(segs, circs, 0.2)
    for a, b in zip(whole, chunked, strict=True):
        assert np.array_equal(a, b)
    assert len(whole.cell_items) > len(segs)  # long random segments touch many cells
