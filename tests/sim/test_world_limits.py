"""World files are read with limits (issue 15): special files, resource bombs, sizes and counts."""

import os
import resource
import time

import pytest

from wisardq.cli import main
from wisardq.files.safe_read import MAX_DEPTH, MAX_WORLD_BYTES
from wisardq.output.metrics import COVERAGE_CELL_M
from wisardq.sim.world import (
    MAX_OBJECTS,
    MAX_POINTS,
    MAX_POLYGON_POINTS,
    MAX_SIDE_M,
    WorldError,
    coverage_cells,
    load_world,
    world_from_dict,
)

BOMB = """a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
e: [*d, *d, *d, *d, *d, *d, *d, *d, *d]
"""


def refusal(tmp_path, text, name="w.yaml"):
    p = tmp_path / name
    p.write_text(text)
    started = time.perf_counter()
    with pytest.raises(WorldError) as e:
        load_world(p)
    assert str(p) in str(e.value)
    return str(e.value), time.perf_counter() - started


def test_alias_bomb_is_refused_before_any_expansion(tmp_path):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    msg, _ = refusal(tmp_path, BOMB)
    assert "w.yaml:2: alias *a: aliases are not allowed" in msg
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50_000  # KB: nothing was expanded


@pytest.mark.parametrize(
    "text",
    [
        "size: " + "{a: " * 5000 + "}" * 5000 + "\n",
        "size: " + "[" * 5000 + "]" * 5000 + "\n",
        "size:\n" + "".join(" " * i + "-\n" for i in range(1, 400)),
    ],
)
def test_deep_nesting_is_refused_without_recursion_error(tmp_path, text):
    msg, _ = refusal(tmp_path, text)
    assert "nested too deeply" in msg or "exceeded maximum nesting depth" in msg


def test_depth_limit_is_the_documented_one(tmp_path):
    msg, _ = refusal(tmp_path, "size: " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1) + "\n")
    assert f"nested too deeply (more than {MAX_DEPTH} levels)" in msg


def test_a_huge_comment_is_refused_by_size(tmp_path):
    msg, took = refusal(tmp_path, "size: [4, 4]\n#" + "x" * (60 << 20) + "\n")
    assert f"larger than the {MAX_WORLD_BYTES}-byte limit for a world file" in msg
    assert took < 5  # read stops at the limit; a generous bound for a loaded 2-core machine


def test_many_circles_are_refused_early(tmp_path):
    many = "size: [100, 100]\ncircles:\n" + "".join(
        f"- {{center: [{1 + i % 90}, 5], radius: 0.1}}\n" for i in range(50_000)
    )
    msg, _ = refusal(tmp_path, many)
    assert "more than 100000 YAML nodes" in msg
    fewer = many.split("\n")
    msg, _ = refusal(tmp_path, "\n".join(fewer[: 2 + MAX_OBJECTS + 1]) + "\n")
    assert f"{MAX_OBJECTS + 1} obstacles (walls, boxes, circles, polygons): the limit is {MAX_OBJECTS}" in msg


@pytest.mark.parametrize("side", ["1000000", "1.0e+12", "1.0e+308", "5000", "200.001"])
def test_world_size_beyond_the_limit_is_refused(tmp_path, side):
    msg, _ = refusal(tmp_path, f"size: [4, {side}]\n")
    assert f"size[1]: must be at most {MAX_SIDE_M:g} m (the world size limit)" in msg


def test_the_largest_world_has_a_small_coverage_grid():
    world = world_from_dict({"size": [MAX_SIDE_M, MAX_SIDE_M], "start": [1, 1, 0]})
    grid = coverage_cells(world, COVERAGE_CELL_M, radius=0.1)
    assert grid.shape == (800, 800) and grid.all()


def test_point_limits():
    wall = [[0.001 * k, 1.0] for k in range(MAX_POLYGON_POINTS + 1)]
    with pytest.raises(WorldError) as e:
        world_from_dict({"size": [10, 10], "walls": [wall] * 20})
    assert f"wall and polygon points: the limit is {MAX_POINTS}" in str(e.value)
    square = [[1, 1], [2, 1], [2, 2]] + [[1, 2 - 0.0001 * k] for k in range(1, MAX_POLYGON_POINTS)]
    with pytest.raises(WorldError, match=rf"polygons\[0\]: {MAX_POLYGON_POINTS + 2} points: the limit is"):
        world_from_dict({"size": [10, 10], "polygons": [square]})


def test_integer_too_long_for_python_is_a_clean_refusal(tmp_path):
    msg, _ = refusal(tmp_path, "size: [" + "9" * 5000 + ", 4]\n")
    assert "not valid YAML" in msg


@pytest.mark.parametrize("special", ["fifo", "/dev/zero", "dir"])
def test_special_files_as_worlds_are_refused_by_type(tmp_path, capsys, special):
    path = {"fifo": tmp_path / "w.yaml", "dir": tmp_path}.get(special, special)
    if special == "fifo":
        os.mkfifo(path)
    assert main(["run", "--world", str(path), "--cycles", "5", "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{path}: is a" in err and "expected a regular world file" in err and "no such file" not in err
    assert not (tmp_path / "out").exists()


def test_a_missing_world_is_still_unknown(tmp_path, capsys):
    assert main(["run", "--world", str(tmp_path / "nope.yaml"), "--cycles", "5", "--quiet"]) == 2
    assert "not a built-in world" in capsys.readouterr().err


def test_serve_refuses_a_fifo_or_a_bomb_as_its_world(tmp_path, capsys):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    assert main(["serve", "--world", str(fifo), "--port", "0"]) == 2
    assert "is a FIFO (named pipe), expected a regular world file" in capsys.readouterr().err
    (tmp_path / "bomb.yaml").write_text(BOMB)
    assert main(["serve", "--world", str(tmp_path / "bomb.yaml"), "--port", "0"]) == 2
    assert "aliases are not allowed" in capsys.readouterr().err
