"""Generated worlds: deterministic text, valid through the loader, free starts, connected free space."""

from __future__ import annotations

import subprocess
import sys
from collections import deque

import numpy as np
import pytest
import yaml

from wisardq.loop.session import simulate
from wisardq.sim.params import EV3_RADIUS_M, SONAR13_RADIUS_M
from wisardq.sim.world import World, coverage_cells, load_world
from wisardq.sim.worldgen import KINDS, generate_world, generated_world, world_yaml

SEEDS = range(30)


def reachable_share(world: World, radius: float, cell: float) -> tuple[float, float]:
    """(cells reachable from the start's cell / all free cells, free cells / all cells): a 4-connected
    flood fill over :func:`coverage_cells`."""
    free = coverage_cells(world, cell, radius=radius)
    assert world.start is not None
    j0, i0 = int(world.start[1] // cell), int(world.start[0] // cell)
    assert free[j0, i0], "the start's own cell is not free"
    seen = np.zeros_like(free)
    seen[j0, i0] = True
    queue = deque([(j0, i0)])
    while queue:
        j, i = queue.popleft()
        for b, a in ((j + 1, i), (j - 1, i), (j, i + 1), (j, i - 1)):
            if 0 <= b < free.shape[0] and 0 <= a < free.shape[1] and free[b, a] and not seen[b, a]:
                seen[b, a] = True
                queue.append((b, a))
    return float(seen.sum() / free.sum()), float(free.mean())


def geometry(data: dict) -> dict:
    return {k: v for k, v in data.items() if k != "name"}


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_text_in_any_order(kind: str) -> None:
    forward = [world_yaml(s, kind) for s in range(8)]
    backward = [world_yaml(s, kind) for s in reversed(range(8))][::-1]
    other = "rooms" if kind != "rooms" else "clutter"
    interleaved = [(world_yaml(s, other), world_yaml(s, kind))[1] for s in range(8)]
    assert forward == backward == interleaved
    for s, text in enumerate(forward):
        assert yaml.safe_load(text) == generate_world(s, kind)  # the text says exactly what the mapping says


def test_same_seed_same_bytes_in_a_fresh_process() -> None:
    code = "import sys; from wisardq.sim.worldgen import world_yaml; sys.stdout.write(world_yaml(12345, 'KIND'))"
    for kind in KINDS:
        out = subprocess.run([sys.executable, "-c", code.replace("KIND", kind)], capture_output=True, check=True)
        assert out.stdout == world_yaml(12345, kind).encode("utf-8")


@pytest.mark.parametrize("kind", KINDS)
def test_different_seeds_give_different_worlds(kind: str) -> None:
    worlds = [geometry(generate_world(s, kind)) for s in range(20)]
    assert all(worlds[a] != worlds[b] for a in range(20) for b in range(a))
    big = geometry(generate_world(2**64 - 1, kind))  # the whole seed range works
    assert big not in worlds


def test_kinds_differ_and_look_like_their_kind() -> None:
    for s in range(10):
        rooms, clutter, corridors, mixed = (generate_world(s, k) for k in KINDS)
        assert len({str(geometry(w)) for w in (rooms, clutter, corridors, mixed)}) == 4
        assert rooms["walls"] and "walls" in corridors and "walls" in mixed
        assert not {"boxes", "circles", "polygons"} & corridors.keys()  # corridors are walls only
        n_clutter = sum(len(clutter.get(k, [])) for k in ("boxes", "circles", "polygons", "walls"))
        assert n_clutter >= 5
        # a maze's walls all lie on the lines of one grid of 0.8, 0.9 or 1.0 m cells
        coords = [v for line in corridors["walls"] for p in line for v in p] + corridors["size"]
        assert any(all(abs(v / c - round(v / c)) < 1e-6 for v in coords) for c in (0.8, 0.9, 1.0))


@pytest.mark.parametrize("kind", KINDS)
def test_every_generated_file_loads_with_a_free_start(tmp_path, kind: str) -> None:
    for s in SEEDS:
        path = tmp_path / f"{kind}-{s}.yaml"
        path.write_text(world_yaml(s, kind), encoding="utf-8")
        world = load_world(path)
        assert world.name == f"gen-{kind}-{s}"
        assert world.start is not None
        x, y, _ = world.start
        assert world.is_free(x, y, SONAR13_RADIUS_M) and world.is_free(x, y, EV3_RADIUS_M)
        assert 4.0 <= world.width <= 7.0 and 3.0 <= world.height <= 5.0  # the size of the built-in rooms
        same = generated_world(s, kind)  # in process, no file: the very same world
        assert same.name == world.name and same.size == world.size and same.start == world.start
        assert np.array_equal(same.segments, world.segments) and np.array_equal(same.circles, world.circles)
        assert np.array_equal(same.solid_xy, world.solid_xy)


@pytest.mark.parametrize("kind", KINDS)
def test_free_space_is_large_and_reachable_from_the_start(kind: str) -> None:
    for s in SEEDS:
        world = generated_world(s, kind)
        for radius in (SONAR13_RADIUS_M, EV3_RADIUS_M):
            reached, free = reachable_share(world, radius, 0.1)
            assert free >= 0.5, (world.name, radius, free)
            assert reached >= 0.99, (world.name, radius, reached)


@pytest.mark.parametrize("kind", KINDS)
def test_passages_fit_a_robot_almost_twice_as_wide(kind: str) -> None:
    """Doorways, corridors and the gaps between obstacles are >= 0.6 m: a disc 0.54 m across still
    reaches (nearly) every cell it fits in, on a 5 cm grid."""
    for s in range(8):
        reached, _ = reachable_share(generated_world(s, kind), 0.27, 0.05)
        assert reached >= 0.99, (kind, s, reached)


def test_bad_seed_or_kind() -> None:
    with pytest.raises(ValueError, match="seed"):
        generate_world(-1, "rooms")
    with pytest.raises(ValueError, match="seed"):
        world_yaml(2**64, "rooms")
    with pytest.raises(ValueError, match=r"unknown world kind 'maze'.*rooms, clutter, corridors, mixed"):
        generated_world(1, "maze")


@pytest.mark.parametrize("kind", KINDS)
def test_smoke_a_short_learning_run_on_a_generated_world(kind: str) -> None:
    world = generated_world(7, kind)
    for robot in ("sonar13", "ev3"):
        run = simulate(world, robot, cycles=300, seed=1)
        poses = run.trace.poses
        assert world.start is not None and np.allclose(poses[0, :2], world.start[:2])
        assert all(world.is_free(x, y, run.robot.radius_m) for x, y, _ in poses)  # never inside an obstacle
        assert run.agent.n_states >= 2
        assert np.ptp(poses[:, 0]) + np.ptp(poses[:, 1]) > 0.1  # it moved
