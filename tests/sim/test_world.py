"""World files: built-ins load, every kind of mistake is a WorldError naming file, key and line."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from wisardq.rng import SplitMix64
from wisardq.sim.params import EV3_RADIUS_M, SONAR13_RADIUS_M, START_CHECK_RADIUS_M
from wisardq.sim.world import (
    World,
    WorldError,
    builtin_worlds,
    coverage_cells,
    free_pose,
    load_world,
    world_from_dict,
)

VALID = """\
name: test
size: [6.0, 4.0]
walls:
  - [[2.0, 0.0], [2.0, 1.5]]
boxes:
  - {center: [4.0, 1.0], size: [0.8, 0.4], angle: 15}
  - {center: [4.0, 3.0], size: [0.4, 0.4]}
  - {center: [1.0, 3.0], size: [0.4, 0.4]}
circles:
  - {center: [5.0, 3.0], radius: 0.3}
polygons:
  - [[2.0, 3.0], [2.6, 3.2], [2.3, 3.6]]
start: [0.6, 0.6, 45]
"""


def write(tmp_path: Path, text: str, name: str = "w.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def edit(old: str, new: str) -> str:
    assert old in VALID
    return VALID.replace(old, new)


def error_of(tmp_path: Path, text: str) -> str:
    path = write(tmp_path, text)
    with pytest.raises(WorldError) as info:
        load_world(path)
    message = str(info.value)
    assert str(path) in message  # every message names the file
    return message


# ------------------------------------------------------------------------------------- built-ins


def test_builtin_names() -> None:
    assert builtin_worlds() == ["env1", "env2", "ev3-arena"]


@pytest.mark.parametrize("name", ["env1", "env2", "ev3-arena"])
def test_builtin_worlds_load_with_a_free_start(name: str) -> None:
    world = load_world(name)
    assert world.name == name
    assert world.source is not None and world.source.is_file()
    assert world.start is not None
    x, y, heading = world.start
    assert 0.0 <= heading < 360.0
    for radius in (START_CHECK_RADIUS_M, SONAR13_RADIUS_M, EV3_RADIUS_M):
        assert world.is_free(x, y, radius)
    # The four boundary walls come first.
    w, h = world.size
    assert world.segments[:4].tolist() == [[0, 0, w, 0], [w, 0, w, h], [w, h, 0, h], [0, h, 0, 0]]


def test_builtin_sizes_follow_the_paper() -> None:
    assert load_world("env1").size == (6.0, 4.0)  # a room about 6 x 4 m (Figure 10)
    assert load_world("ev3-arena").size == (1.8, 1.2)  # table-sized (Figures 15-16)


def test_env2_gap_is_just_wider_than_the_robot() -> None:
    world = load_world("env2")
    assert world.is_free(3.0, 2.0, SONAR13_RADIUS_M)
    assert not world.is_free(3.0, 2.0, SONAR13_RADIUS_M + 0.03)
    assert world.circles.shape[0] >= 2  # round obstacles


def test_load_by_path_and_default_name(tmp_path: Path) -> None:
    path = write(tmp_path, edit("name: test\n", ""), name="room.yaml")
    world = load_world(path)
    assert isinstance(world, World)
    assert world.name == "room"
    assert world.source == path
    assert load_world(str(path)).name == "room"
    # 4 boundary + 1 wall + 3 boxes x 4 + 3 polygon edges; one circle.
    assert world.segments.shape == (20, 4)
    assert world.circles.tolist() == [[5.0, 3.0, 0.3]]
    assert world.start == (0.6, 0.6, 45.0)


def test_world_arrays_are_read_only() -> None:
    world = load_world("env1")
    with pytest.raises(ValueError, match="read-only"):
        world.segments[0, 0] = 1.0


def test_heading_is_normalised() -> None:
    world = world_from_dict({"size": [2, 2], "start": [1, 1, -90]})
    assert world.start == (1.0, 1.0, 270.0)


def test_empty_lists_may_be_left_blank(tmp_path: Path) -> None:
    world = load_world(write(tmp_path, "size: [2, 2]\nwalls:\ncircles:\n"))
    assert world.segments.shape == (4, 4) and world.circles.shape == (0, 3)


# ---------------------------------------------------------------------------------------- errors


def test_unknown_name_lists_the_builtins() -> None:
    with pytest.raises(WorldError, match="env1, env2, ev3-arena"):
        load_world("env9")


def test_unknown_top_level_key(tmp_path: Path) -> None:
    msg = error_of(tmp_path, VALID + "colour: red\n")
    assert ":14: colour: unknown key 'colour'" in msg
    assert "walls" in msg  # lists what is allowed


def test_unknown_nested_key_names_path_and_line(tmp_path: Path) -> None:
    msg = error_of(
        tmp_path, edit("size: [0.4, 0.4]}\n  - {center: [1.0", "size: [0.4, 0.4], colour: red}\n  - {center: [1.0")
    )
    assert ":7: boxes[1].colour: unknown key 'colour'" in msg
    assert "angle, center, size" in msg


def test_wrong_type(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("size: [6.0, 4.0]", "size: big"))
    assert ":2: size:" in msg and "valid list" in msg and "[width, height]" in msg


def test_wrong_type_nested_number(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("radius: 0.3", "radius: '0.3'"))
    assert ":10: circles[0].radius:" in msg and "valid number" in msg


def test_bool_is_not_a_number(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("start: [0.6, 0.6, 45]", "start: [0.6, true, 45]"))
    assert "start[1]" in msg


def test_missing_size(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("size: [6.0, 4.0]\n", ""))
    assert "size: field required" in msg


def test_negative_world_size(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "size: [6.0, -4.0]\n")
    assert ":1: size[1]: must be > 0" in msg


def test_negative_box_size(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("center: [1.0, 3.0], size: [0.4, 0.4]", "center: [1.0, 3.0], size: [-0.4, 0.4]"))
    assert ":8: boxes[2].size[0]: must be > 0, got -0.4" in msg


def test_zero_radius(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("radius: 0.3", "radius: 0"))
    assert ":10: circles[0].radius: must be > 0" in msg


def test_zero_length_wall(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("[[2.0, 0.0], [2.0, 1.5]]", "[[2.0, 0.0], [2.0, 1.5], [2.0, 1.5]]"))
    assert ":4: walls[0][2]: zero-length wall segment" in msg


def test_wall_with_one_point(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("[[2.0, 0.0], [2.0, 1.5]]", "[[2.0, 0.0]]"))
    assert "walls[0]:" in msg and "at least 2" in msg


def test_point_with_three_numbers(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("[[2.0, 0.0], [2.0, 1.5]]", "[[2.0, 0.0, 1.0], [2.0, 1.5]]"))
    assert "walls[0][0]:" in msg and "at most 2" in msg


def test_polygon_with_two_points(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("[[2.0, 3.0], [2.6, 3.2], [2.3, 3.6]]", "[[2.0, 3.0], [2.6, 3.2]]"))
    assert ":12: polygons[0]:" in msg and "at least 3" in msg


def test_self_intersecting_polygon(tmp_path: Path) -> None:
    bow_tie = "[[2.0, 3.0], [2.6, 3.6], [2.6, 3.0], [2.0, 3.6]]"
    msg = error_of(tmp_path, edit("[[2.0, 3.0], [2.6, 3.2], [2.3, 3.6]]", bow_tie))
    assert ":12: polygons[0]: self-intersecting" in msg


def test_degenerate_polygon_folds_back(tmp_path: Path) -> None:
    flat = "[[2.0, 3.0], [2.6, 3.0], [2.3, 3.0]]"
    msg = error_of(tmp_path, edit("[[2.0, 3.0], [2.6, 3.2], [2.3, 3.6]]", flat))
    assert "polygons[0]: self-intersecting" in msg


def test_polygon_repeated_point(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("[[2.0, 3.0], [2.6, 3.2], [2.3, 3.6]]", "[[2.0, 3.0], [2.6, 3.2], [2.0, 3.0]]"))
    assert "polygons[0][0]: zero-length edge" in msg


def test_wall_outside_the_world(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("[2.0, 1.5]]", "[2.0, 4.5]]"))
    assert ":4: walls[0][1]: point [2.0, 4.5] lies outside" in msg


def test_circle_outside_the_world(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("center: [5.0, 3.0]", "center: [5.9, 3.0]"))
    assert ":10: circles[0]: circle reaches outside" in msg


def test_rotated_box_outside_the_world(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("center: [4.0, 1.0]", "center: [4.0, 0.2]"))
    assert ":6: boxes[0]: box reaches outside" in msg


def test_start_overlapping_an_obstacle(tmp_path: Path) -> None:
    msg = error_of(tmp_path, edit("start: [0.6, 0.6, 45]", "start: [2.1, 0.6, 45]"))  # 0.1 m from a wall
    assert ":13: start: the robot disc (radius 0.15 m)" in msg and "overlaps" in msg


def test_start_inside_a_box(tmp_path: Path) -> None:
    # The disc fits inside the solid box without touching its edges: still not a free pose.
    path = write(tmp_path, "size: [4, 4]\nboxes:\n  - {center: [2, 2], size: [2, 2]}\nstart: [2, 2, 0]\n")
    with pytest.raises(WorldError, match="start"):
        load_world(path)


def test_start_checked_with_the_given_radius(tmp_path: Path) -> None:
    path = write(tmp_path, edit("start: [0.6, 0.6, 45]", "start: [2.12, 0.6, 45]"))
    assert load_world(path, radius_m=0.1).start == (2.12, 0.6, 45.0)
    with pytest.raises(WorldError, match="start"):
        load_world(path)


def test_bad_yaml_names_the_line(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "size: [6.0, 4.0]\nwalls:\n  - [[1, 1], [2, 2]\n")
    assert "not valid YAML" in msg


def test_duplicate_key(tmp_path: Path) -> None:
    msg = error_of(tmp_path, VALID + "size: [3.0, 3.0]\n")
    assert ":14: size: duplicate key" in msg


def test_top_level_must_be_a_mapping(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "- 1\n- 2\n")
    assert "expected a mapping" in msg


def test_all_problems_are_reported(tmp_path: Path) -> None:
    path = write(tmp_path, edit("radius: 0.3", "radius: 0").replace("[2.0, 1.5]]", "[2.0, 9.0]]"))
    with pytest.raises(WorldError) as info:
        load_world(path)
    paths = [p for p, _, _ in info.value.problems]
    assert paths == ["walls[0][1]", "circles[0].radius"]
    assert isinstance(info.value, ValueError)


# ------------------------------------------------------------------------------- free poses, cells


def open_world() -> World:
    return world_from_dict({"name": "open", "size": [4.0, 3.0], "boxes": [{"center": [2, 1.5], "size": [2, 1]}]})


def test_free_pose_is_deterministic_for_a_seed() -> None:
    world = open_world()
    a = [free_pose(world, 0.15, rng) for rng in [SplitMix64(42)] for _ in range(5)]
    b = [free_pose(world, 0.15, rng) for rng in [SplitMix64(42)] for _ in range(5)]
    c = [free_pose(world, 0.15, rng) for rng in [SplitMix64(43)] for _ in range(5)]
    assert a == b
    assert a != c


def test_free_pose_recipe() -> None:
    world = world_from_dict({"size": [4.0, 3.0]})
    rng, ref = SplitMix64(7), SplitMix64(7)
    while True:  # the documented recipe: x = u*w, y = u*h, heading = u*360 until free
        x, y, heading = ref.random() * 4.0, ref.random() * 3.0, ref.random() * 360.0
        if world.is_free(x, y, 0.5):
            break
    assert free_pose(world, 0.5, rng) == (x, y, heading)
    assert rng.get_state() == ref.get_state()


def test_free_poses_are_free_and_never_inside_solids() -> None:
    world = open_world()
    rng = SplitMix64(1)
    for _ in range(300):
        x, y, heading = free_pose(world, 0.15, rng)
        assert world.is_free(x, y, 0.15)
        assert not (1.0 <= x <= 3.0 and 1.0 <= y <= 2.0)
        assert 0.0 <= heading < 360.0


def test_free_pose_when_the_robot_cannot_fit() -> None:
    with pytest.raises(WorldError, match="cannot fit"):
        free_pose(open_world(), 2.0, SplitMix64(0))


def test_coverage_cells_of_an_open_square() -> None:
    world = world_from_dict({"size": [1.0, 1.0]})
    assert coverage_cells(world, radius=0.1).tolist() == [[True] * 4] * 4
    inner = coverage_cells(world, radius=0.2)  # centres 0.125 from a wall do not fit r = 0.2
    assert inner.tolist() == [[False] * 4, [False, True, True, False], [False, True, True, False], [False] * 4]


def test_coverage_cells_exclude_solids_and_cover_the_world() -> None:
    world = open_world()
    cells = coverage_cells(world, 0.25, radius=0.1)
    assert cells.shape == (12, 16)  # (ny, nx)
    assert not cells[6, 8]  # centre (2.125, 1.625) lies inside the box
    assert cells[0, 0]
    assert cells.sum() == np.sum(
        [[world.is_free((i + 0.5) * 0.25, (j + 0.5) * 0.25, 0.1) for i in range(16)] for j in range(12)]
    )


def test_a_world_from_its_bytes_is_the_world_load_world_gives(tmp_path):
    from wisardq.sim.world import WORLDS_DIR, read_world_bytes, world_from_bytes

    path = WORLDS_DIR / "env1.yaml"
    a, b = load_world("env1"), world_from_bytes(read_world_bytes(path), path)
    assert (a.name, a.size, a.start, a.source) == (b.name, b.size, b.start, b.source)
    for name in ("segments", "circles", "solid_xy", "solid_start"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    # the same refusals, worded the same
    for text in (b"size: [6.0, 4.0\n", b"name: \xff\n", b"size: [6.0, 4.0]\nsize: [1.0, 1.0]\n", b"size: [-1, 4]\n"):
        p = tmp_path / "bad.yaml"
        p.write_bytes(text)
        with pytest.raises(WorldError) as loaded:
            load_world(p)
        with pytest.raises(WorldError) as built:
            world_from_bytes(read_world_bytes(p), p)
        assert str(built.value) == str(loaded.value)
    with pytest.raises(WorldError, match="no such world file"):
        read_world_bytes(tmp_path / "missing.yaml")
