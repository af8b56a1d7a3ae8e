"""The numpy answer to "is a robot disc free here?" is the compiled kernel's, point for point."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.sim import free_space
from wisardq.sim.world import _free_at, builtin_worlds, coverage_cells, load_world, world_from_dict
from wisardq.sim.worldgen import generated_world


def kernel_free(world, xs: np.ndarray, ys: np.ndarray, radius: float) -> np.ndarray:
    out = np.zeros(xs.shape[0], dtype=np.bool_)
    _free_at(world.index, world.solid_xy, world.solid_start, world.size[0], world.size[1], xs, ys, radius, out)
    return out


def numpy_free(world, xs: np.ndarray, ys: np.ndarray, radius: float) -> np.ndarray:
    return free_space.free_at(xs, ys, radius, world.size[0], world.size[1], world.index.segments, world.index.circles,
                              world.solid_xy, world.solid_start)  # fmt: skip


def probe_points(world, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random points, the items' own end points and centres (on the boundary of every test), and the border."""
    rng = np.random.default_rng(seed)
    w, h = world.size
    xs = [rng.uniform(-0.5, w + 0.5, n)]
    ys = [rng.uniform(-0.5, h + 0.5, n)]
    seg, circ, solid = world.index.segments, world.index.circles, world.solid_xy
    xs += [seg[:, 0], seg[:, 2], circ[:, 0], circ[:, 0] + circ[:, 2], solid[:, 0], np.zeros(3), np.full(3, w)]
    ys += [seg[:, 1], seg[:, 3], circ[:, 1], circ[:, 1], solid[:, 1], np.array([0.0, 1.0, h]), np.array([0.0, 1.0, h])]
    return np.concatenate(xs), np.concatenate(ys)


@pytest.mark.parametrize("name", builtin_worlds())
@pytest.mark.parametrize("radius", [0.0, 0.05, 0.16, 0.5])
def test_builtin_worlds_get_the_kernels_answers(name: str, radius: float) -> None:
    world = load_world(name)
    xs, ys = probe_points(world, 3000, seed=len(name))
    assert np.array_equal(numpy_free(world, xs, ys, radius), kernel_free(world, xs, ys, radius))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.05, 0.16, 0.3]))
def test_generated_worlds_get_the_kernels_answers(seed: int, radius: float) -> None:
    world = generated_world(seed)
    xs, ys = probe_points(world, 500, seed)
    assert np.array_equal(numpy_free(world, xs, ys, radius), kernel_free(world, xs, ys, radius))


def test_points_on_the_edges_of_a_disc_and_inside_a_polygon() -> None:
    world = world_from_dict({"size": [4.0, 4.0], "circles": [{"center": [1.0, 1.0], "radius": 0.5}],
                             "polygons": [[[2.0, 2.0], [3.0, 2.0], [2.5, 3.0]]]})  # fmt: skip
    # exactly radius + 0.5 from the disc's centre: touching is not overlapping, a hair less is
    xs = np.array([1.0 + 0.75, 1.0 + 0.75 - 1e-12, 2.5, 2.5, 3.5])
    ys = np.array([1.0, 1.0, 2.4, 3.2, 3.5])
    got = numpy_free(world, xs, ys, 0.25)
    assert np.array_equal(got, kernel_free(world, xs, ys, 0.25))
    assert got.tolist() == [True, False, False, False, True]


def test_a_question_too_big_for_numpy_goes_to_the_kernel(monkeypatch) -> None:
    world = load_world("env1")
    small = coverage_cells(world, 0.25, radius=0.16)
    monkeypatch.setattr(free_space, "MAX_PAIRS", 0)
    assert not free_space.small_enough(1, world.index.segments, world.index.circles, world.solid_xy)
    assert np.array_equal(coverage_cells(world, 0.25, radius=0.16), small)
    assert small.any() and not small.all()
