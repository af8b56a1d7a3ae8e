"""Worlds: the YAML format of docs/worlds.md (DESIGN §5), validated with errors that name file, key and line.

::

    name: env1                     # optional; defaults to the file name
    size: [6.0, 4.0]               # width, height in metres; the boundary is walled automatically
    walls:                         # polylines: lists of >= 2 [x, y] points
      - [[2.0, 0.0], [2.0, 1.5]]
    boxes:                         # solid rectangles: centre, size [w, h], rotation (degrees, ccw)
      - {center: [4.0, 1.0], size: [0.8, 0.4], angle: 15}
    circles:                       # solid discs
      - {center: [5.0, 3.0], radius: 0.3}
    polygons:                      # solid simple polygons, >= 3 points, closed automatically
      - [[2.0, 3.0], [2.6, 3.2], [2.3, 3.6]]
    start: [0.6, 0.6, 45]          # x, y, heading (degrees, ccw from +x); omitted -> random free pose

Every obstacle must lie inside ``[0, w] x [0, h]``. Limits (issue 15; a world within them loads in
seconds and its coverage grid fits in a few MB): each side at most :data:`MAX_SIDE_M` metres, at most
:data:`MAX_OBJECTS` obstacles (walls, boxes, circles, polygons), :data:`MAX_POINTS` wall and polygon
points in all and :data:`MAX_POLYGON_POINTS` per polygon; a file is at most
:data:`~wisardq.files.safe_read.MAX_WORLD_BYTES` bytes of YAML without aliases, nested at most
:data:`~wisardq.files.safe_read.MAX_DEPTH` levels (:mod:`wisardq.files.safe_yaml`). The loader turns
everything into segments (boundary, walls, box and polygon edges) and circles, plus the solid
polygons (boxes, polygons) so that a pose *inside* a solid is not taken for free space.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from numba import njit
from pydantic import Field, Strict, ValidationError

from wisardq.errors import WorldError
from wisardq.files import safe_read
from wisardq.files.yaml_schema import KeyPath, Problem, Problems, StrictModel, parse_document, read_file
from wisardq.rng import SplitMix64
from wisardq.sim import free_space
from wisardq.sim.geometry import disc_collides, normalize_deg, point_in_polygons
from wisardq.sim.grid import GridIndex, build_grid
from wisardq.sim.params import START_CHECK_RADIUS_M

WORLDS_DIR = Path(__file__).resolve().parent.parent / "worlds"
FREE_POSE_TRIES = 10_000
# Obstacles may touch the boundary; this absorbs rounding in rotated box corners.
BOUNDS_EPS = 1e-9
# Largest world (issue 15): the coverage grid of a 200 m square is 800 x 800 cells (about 11 MB).
MAX_SIDE_M = 200.0
MAX_OBJECTS = 2_000  # walls + boxes + circles + polygons
MAX_POINTS = 20_000  # all wall and polygon points (the benchmark's poly_world has 10,000)
MAX_POLYGON_POINTS = 1_000  # the self-intersection check is quadratic: 0.3 s for 1,000 points


# ---------------------------------------------------------------------------------------- schema

_Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
_Point = Annotated[list[_Num], Field(min_length=2, max_length=2)]


class _Box(StrictModel):
    center: _Point
    size: _Point
    angle: _Num = 0.0


class _Circle(StrictModel):
    center: _Point
    radius: _Num


class _Spec(StrictModel):
    name: str | None = None
    size: _Point
    walls: list[Annotated[list[_Point], Field(min_length=2)]] = Field(default_factory=list)
    boxes: list[_Box] = Field(default_factory=list)
    circles: list[_Circle] = Field(default_factory=list)
    polygons: list[Annotated[list[_Point], Field(min_length=3)]] = Field(default_factory=list)
    start: Annotated[list[_Num], Field(min_length=3, max_length=3)] | None = None


_EXPECTED = {
    "name": "a string",
    "size": "[width, height] in metres, both > 0",
    "walls": "a list of polylines, each a list of >= 2 [x, y] points",
    "boxes": "a list of {center: [x, y], size: [w, h], angle: degrees}",
    "circles": "a list of {center: [x, y], radius: r}",
    "polygons": "a list of polygons, each a list of >= 3 [x, y] points",
    "center": "[x, y] in metres",
    "radius": "a radius in metres, > 0",
    "angle": "an angle in degrees",
    "start": "[x, y, heading_deg]",
}
_KEYS = {
    "": sorted(_Spec.model_fields),
    "boxes": sorted(_Box.model_fields),
    "circles": sorted(_Circle.model_fields),
}


def _expected(path: KeyPath) -> str:
    names = [p for p in path if isinstance(p, str)]
    if not names:
        return "a mapping with keys " + ", ".join(_KEYS[""])
    if names[-1] in ("boxes", "circles") and isinstance(path[-1], int):
        return "a mapping with keys " + ", ".join(_KEYS[names[-1]])
    return _EXPECTED.get(names[-1], "")


def _world_error(message: str, source: str, problems: list[Problem]) -> WorldError:
    return WorldError(message, source=source, problems=problems)


# -------------------------------------------------------------------------------------- geometry


def _orient(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> float:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _on_segment(a: tuple[float, float], b: tuple[float, float], p: tuple[float, float]) -> bool:
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _segments_meet(
    p1: tuple[float, float], p2: tuple[float, float], p3: tuple[float, float], p4: tuple[float, float]
) -> bool:
    """Do the closed segments p1p2 and p3p4 share a point?"""
    d1, d2 = _orient(p3, p4, p1), _orient(p3, p4, p2)
    d3, d4 = _orient(p1, p2, p3), _orient(p1, p2, p4)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return True
    return (
        (d1 == 0 and _on_segment(p3, p4, p1))
        or (d2 == 0 and _on_segment(p3, p4, p2))
        or (d3 == 0 and _on_segment(p1, p2, p3))
        or (d4 == 0 and _on_segment(p1, p2, p4))
    )


def _self_intersection(pts: list[tuple[float, float]]) -> tuple[int, int] | None:
    """The first pair of edges (i, j) of the closed polygon that cross or fold back, or None."""
    n = len(pts)
    edges = [(pts[i], pts[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        a0, a1 = edges[i]
        b0, b1 = edges[(i + 1) % n]
        ax, ay = a1[0] - a0[0], a1[1] - a0[1]
        bx, by = b1[0] - b0[0], b1[1] - b0[1]
        if ax * by - ay * bx == 0 and ax * bx + ay * by < 0:  # adjacent edges folding back
            return i, (i + 1) % n
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # adjacent through vertex 0
            if _segments_meet(*edges[i], *edges[j]):
                return i, j
    return None


def _box_corners(box: _Box) -> list[tuple[float, float]]:
    cx, cy = box.center
    hw, hh = box.size[0] / 2.0, box.size[1] / 2.0
    a = math.radians(box.angle)
    c, s = math.cos(a), math.sin(a)
    return [(cx + lx * c - ly * s, cy + lx * s + ly * c) for lx, ly in ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))]


# ------------------------------------------------------------------------------------------ world


@dataclass(frozen=True, eq=False)
class World:
    """A loaded world: obstacles as arrays plus their grid index (all arrays read-only).

    :param segments: (M, 4) x0, y0, x1, y1: boundary, walls, box and polygon edges.
    :param circles: (C, 3) cx, cy, r.
    :param start: (x, y, heading_deg) or None (robots then draw a free pose).
    :param index: the grid over segments and circles; kernels take ``world.index``.
    :param solid_xy: (P, 2) vertices of the solid polygons (boxes, polygons), back to back;
        polygon q is ``solid_xy[solid_start[q]:solid_start[q+1]]``.
    """

    name: str
    size: tuple[float, float]
    segments: np.ndarray
    circles: np.ndarray
    start: tuple[float, float, float] | None
    source: Path | None
    index: GridIndex
    solid_xy: np.ndarray
    solid_start: np.ndarray

    @property
    def width(self) -> float:
        return self.size[0]

    @property
    def height(self) -> float:
        return self.size[1]

    def solids(self) -> list[np.ndarray]:
        """The solid polygons as a list of (K, 2) vertex arrays (for drawing)."""
        return [self.solid_xy[a:b] for a, b in zip(self.solid_start[:-1], self.solid_start[1:], strict=True)]

    def is_free(self, x: float, y: float, radius: float) -> bool:
        """Is a robot disc of ``radius`` at (x, y) inside the world and clear of every obstacle?"""
        return bool(free_points(self, np.array([x], dtype=np.float64), np.array([y], dtype=np.float64), radius)[0])


@njit(cache=True, inline="always")
def _pose_free(
    index: GridIndex,
    solid_xy: np.ndarray,
    solid_start: np.ndarray,
    width: float,
    height: float,
    x: float,
    y: float,
    radius: float,
) -> bool:
    if not (x > 0.0 and x < width and y > 0.0 and y < height):
        return False
    if disc_collides(index, x, y, radius):
        return False
    return not point_in_polygons(solid_xy, solid_start, x, y)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def world_from_dict(
    data: Any,
    *,
    source: str = "<dict>",
    default_name: str = "world",
    radius_m: float = START_CHECK_RADIUS_M,
    lines: Mapping[KeyPath, int] | None = None,
    path: Path | None = None,
) -> World:
    """Validate a parsed world mapping (the YAML format above) and build the :class:`World`.

    Four steps, each reporting every problem it finds before the next runs: the schema
    (:func:`_validated`), the size and the counts, the shapes (:func:`_shapes`), the start pose.

    :param radius_m: the robot disc the start pose must fit (default: the largest default robot).
    :param lines: key path -> YAML line, for error messages.
    """
    problems = Problems(source, lines or {}, _world_error)
    spec = _validated(data, problems)
    for k, v in enumerate(spec.size):
        if v <= 0:
            problems.add(("size", k), f"must be > 0, got {v} (expected {_EXPECTED['size']})")
        elif v > MAX_SIDE_M:
            problems.add(("size", k), f"must be at most {MAX_SIDE_M:g} m (the world size limit), got {v}")
    _check_counts(spec, problems)
    problems.raise_if_any()
    segments, solids = _shapes(spec, problems)
    problems.raise_if_any()
    world = _built(spec, segments, solids, spec.name if spec.name is not None else default_name, path)
    start = world.start
    if start is not None and not world.is_free(start[0], start[1], radius_m):
        problems.add(
            ("start",),
            f"the robot disc (radius {radius_m} m) at ({start[0]}, {start[1]}) overlaps an obstacle "
            "or leaves the world (expected a free pose)",
        )
        problems.raise_if_any()
    return world


def _validated(data: Any, problems: Problems) -> _Spec:
    """The mapping checked against the schema; every key that is wrong becomes a problem (then raised)."""
    if not isinstance(data, dict):
        problems.add((), f"expected {_expected(())}, got {type(data).__name__}")
        problems.raise_if_any()
    # An empty list written as a bare key ("walls:") means no items.
    data = {k: ([] if v is None and k in ("walls", "boxes", "circles", "polygons") else v) for k, v in data.items()}
    try:
        return _Spec.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            loc: KeyPath = tuple(err["loc"])
            if err["type"] == "extra_forbidden":
                allowed = _KEYS.get(str(loc[0]) if len(loc) > 1 else "", [])
                problems.add(loc, f"unknown key {loc[-1]!r}; expected one of: {', '.join(allowed)}")
                continue
            what = err["msg"][0].lower() + err["msg"][1:]
            if err["type"] != "missing":
                what += f", got {err['input']!r}"
            hint = _expected(loc)
            problems.add(loc, what + (f" (expected {hint})" if hint else ""))
        problems.raise_if_any()
        raise AssertionError("unreachable: a validation error adds a problem") from None


def _shapes(spec: _Spec, problems: Problems) -> tuple[list[tuple[float, float, float, float]],
                                                      list[list[tuple[float, float]]]]:  # fmt: skip
    """The boundary and wall segments, and the solid outlines (boxes, polygons), of a valid-size spec;
    a shape outside the world, degenerate or self-intersecting becomes a problem."""
    w, h = spec.size

    def inside(p: tuple[float, float] | list[float], r: float = 0.0) -> bool:
        lo, hi_x, hi_y = -BOUNDS_EPS, w + BOUNDS_EPS, h + BOUNDS_EPS
        return p[0] - r >= lo and p[0] + r <= hi_x and p[1] - r >= lo and p[1] + r <= hi_y

    def check_points(key: KeyPath, pts: list[list[float]], closed: bool) -> bool:
        ok = True
        for j, p in enumerate(pts):
            if not inside(p):
                problems.add((*key, j), f"point {p} lies outside the world size [0, {w}] x [0, {h}]")
                ok = False
        n = len(pts)
        for j in range(1 if not closed else 0, n):
            if pts[j] == pts[j - 1]:
                what = "edge" if closed else "wall segment"
                problems.add((*key, j), f"zero-length {what}: point {j} repeats point {(j - 1) % n} {pts[j]}")
                ok = False
        return ok

    segments: list[tuple[float, float, float, float]] = [
        (0, 0, w, 0),
        (w, 0, w, h),
        (w, h, 0, h),
        (0, h, 0, 0),
    ]
    solids: list[list[tuple[float, float]]] = []
    for i, line in enumerate(spec.walls):
        check_points(("walls", i), line, closed=False)
        segments += [(a[0], a[1], b[0], b[1]) for a, b in itertools.pairwise(line)]
    for i, box in enumerate(spec.boxes):
        bad = [k for k, v in enumerate(box.size) if v <= 0]
        for k in bad:
            problems.add(("boxes", i, "size", k), f"must be > 0, got {box.size[k]} (expected {_EXPECTED['size']})")
        if bad:
            continue
        corners = _box_corners(box)
        if not all(inside(c) for c in corners):
            problems.add(("boxes", i), f"box reaches outside the world size [0, {w}] x [0, {h}]")
        solids.append(corners)
    for i, circ in enumerate(spec.circles):
        if circ.radius <= 0:
            problems.add(("circles", i, "radius"), f"must be > 0, got {circ.radius}")
        elif not inside(circ.center, circ.radius):
            problems.add(("circles", i), f"circle reaches outside the world size [0, {w}] x [0, {h}]")
    for i, poly in enumerate(spec.polygons):
        if not check_points(("polygons", i), poly, closed=True):
            continue
        pts = [(p[0], p[1]) for p in poly]
        crossing = _self_intersection(pts)
        if crossing is not None:
            problems.add(("polygons", i), f"self-intersecting: edges {crossing[0]} and {crossing[1]} meet")
            continue
        solids.append(pts)
    return segments, solids


def _built(spec: _Spec, segments: list[tuple[float, float, float, float]], solids: list[list[tuple[float, float]]],
           name: str, path: Path | None) -> World:  # fmt: skip
    """The :class:`World` of checked shapes: every segment (the solids' edges too), the grid index, the start."""
    segments = list(segments)
    for pts in solids:
        n = len(pts)
        segments += [(pts[k][0], pts[k][1], pts[(k + 1) % n][0], pts[(k + 1) % n][1]) for k in range(n)]
    seg_arr = np.array(segments, dtype=np.float64).reshape(-1, 4)
    circ_arr = np.array([(*c.center, c.radius) for c in spec.circles], dtype=np.float64).reshape(-1, 3)
    index = build_grid(seg_arr, circ_arr)
    index = GridIndex(*(_readonly(a) for a in index))
    solid_xy = np.array([p for pts in solids for p in pts], dtype=np.float64).reshape(-1, 2)
    solid_start = np.cumsum([0] + [len(pts) for pts in solids]).astype(np.int64)
    start = None
    if spec.start is not None:
        # the rule itself, run by Python: a one-off need not compile it (cold start, issue 17)
        start = (spec.start[0], spec.start[1], float(normalize_deg.py_func(spec.start[2])))
    return World(
        name=name,
        size=(spec.size[0], spec.size[1]),
        segments=index.segments,
        circles=index.circles,
        start=start,
        source=path,
        index=index,
        solid_xy=_readonly(solid_xy),
        solid_start=_readonly(solid_start),
    )


def _check_counts(spec: _Spec, problems: Problems) -> None:
    """MAX_OBJECTS, MAX_POINTS and MAX_POLYGON_POINTS (the docstring at the top says why)."""
    objects = len(spec.walls) + len(spec.boxes) + len(spec.circles) + len(spec.polygons)
    if objects > MAX_OBJECTS:
        problems.add((), f"{objects} obstacles (walls, boxes, circles, polygons): the limit is {MAX_OBJECTS}")
    points = sum(len(line) for line in spec.walls) + sum(len(poly) for poly in spec.polygons)
    if points > MAX_POINTS:
        problems.add((), f"{points} wall and polygon points: the limit is {MAX_POINTS}")
    for i, poly in enumerate(spec.polygons):
        if len(poly) > MAX_POLYGON_POINTS:
            problems.add(("polygons", i), f"{len(poly)} points: the limit is {MAX_POLYGON_POINTS} per polygon")


def builtin_worlds() -> list[str]:
    """Names of the built-in worlds (``src/wisardq/worlds/*.yaml``)."""
    return sorted(p.stem for p in WORLDS_DIR.glob("*.yaml"))


def load_world(name_or_path: str | Path, *, radius_m: float = START_CHECK_RADIUS_M) -> World:
    """Load a built-in world by name (see :func:`builtin_worlds`) or a YAML file by path.

    :param radius_m: the robot disc the start pose must fit.
    :raises WorldError: unknown name, unreadable file, bad YAML, or any invalid key or geometry.
    """
    text_name = str(name_or_path)
    if not isinstance(name_or_path, Path) and text_name in builtin_worlds():
        path = WORLDS_DIR / f"{text_name}.yaml"
    else:
        path = Path(name_or_path)
        if not os.path.lexists(path):
            names = ", ".join(builtin_worlds())
            raise WorldError(
                f"unknown world {text_name!r}: not a built-in world ({names}) and no such file",
                source=text_name,
            )
    return world_from_bytes(read_world_bytes(path), path, radius_m=radius_m)


def read_world_bytes(path: Path) -> bytes:
    """The bytes of the world file ``path``, read once within the limits of issue 15 (what
    :func:`world_from_bytes` builds from; a sweep spec digests the same bytes).

    :raises WorldError: a refused file (missing, special, too large), named as :func:`load_world` names it.
    """
    return read_file(path, limit=safe_read.MAX_WORLD_BYTES, kind="world", error=_world_error)


def world_from_bytes(raw: bytes, path: Path, *, radius_m: float = START_CHECK_RADIUS_M) -> World:
    """The world in ``raw``, the bytes of the YAML file ``path`` (read by :func:`read_world_bytes`).

    :raises WorldError: not UTF-8, bad YAML, or any invalid key or geometry, as :func:`load_world` reports them.
    """
    data, lines, problems = parse_document(raw, path, kind="world", error=_world_error)
    problems.raise_if_any()  # duplicate keys
    source = str(path)
    return world_from_dict(data, source=source, default_name=path.stem, radius_m=radius_m, lines=lines, path=path)


def start_pose(world: World, radius: float, pose: tuple[float, float, float] | None,
               rng: SplitMix64) -> tuple[float, float, float]:  # fmt: skip
    """Where a robot disc of ``radius`` starts: ``pose`` if free, else the world's start if free, else
    :func:`free_pose` from ``rng``; the heading normalised to [0, 360). ValueError for a pose that does not fit."""
    if pose is None:
        pose = world.start
        if pose is not None and not world.is_free(pose[0], pose[1], radius):
            raise ValueError(f"the start pose of world {world.name} does not fit radius {radius}")
    elif not world.is_free(float(pose[0]), float(pose[1]), radius):
        raise ValueError(f"pose {tuple(pose)} is not free for a robot of radius {radius} m")
    if pose is None:
        pose = free_pose(world, radius, rng)
    return float(pose[0]), float(pose[1]), float(normalize_deg.py_func(float(pose[2])))  # a one-off: no compile


def free_pose(world: World, radius: float, rng: SplitMix64) -> tuple[float, float, float]:
    """A random free pose (x, y, heading_deg) for a robot disc of ``radius``.

    Rejection sampling, three draws per try in this order: ``x = u1 * width``, ``y = u2 * height``,
    ``heading = u3 * 360`` with ``u = rng.random()``; the first free (x, y) wins.

    :raises WorldError: no free pose after 10,000 tries (the robot cannot fit).
    """
    w, h = world.size
    for _ in range(FREE_POSE_TRIES):
        x = rng.random() * w
        y = rng.random() * h
        heading = rng.random() * 360.0
        if world.is_free(x, y, radius):
            return x, y, heading
    raise WorldError(
        f"{world.name}: no free pose for a robot of radius {radius} m after {FREE_POSE_TRIES} tries: "
        "the robot cannot fit",
        source=str(world.source) if world.source else world.name,
    )


@njit(cache=True)
def _free_at(
    index: GridIndex,
    solid_xy: np.ndarray,
    solid_start: np.ndarray,
    width: float,
    height: float,
    xs: np.ndarray,
    ys: np.ndarray,
    radius: float,
    out: np.ndarray,
) -> None:
    """out[k] = is a robot disc of ``radius`` free at (xs[k], ys[k])? (the one kernel behind
    :meth:`World.is_free` and :func:`coverage_cells`)."""
    for k in range(xs.shape[0]):
        out[k] = _pose_free(index, solid_xy, solid_start, width, height, xs[k], ys[k], radius)


def coverage_cells(world: World, cell: float = 0.25, *, radius: float) -> np.ndarray:
    """Free cells for coverage metrics: bool array (ny, nx), ``[j, i]`` is the cell with centre
    ``((i + 0.5) * cell, (j + 0.5) * cell)``; free when a robot disc of ``radius`` fits there.

    ``nx = ceil(width / cell)``, ``ny = ceil(height / cell)``; a pose (x, y) is in cell
    ``(floor(x / cell), floor(y / cell))``.
    """
    if not cell > 0:
        raise ValueError(f"cell must be > 0, got {cell}")
    nx = max(1, math.ceil(world.size[0] / cell - 1e-9))
    ny = max(1, math.ceil(world.size[1] / cell - 1e-9))
    xs = np.tile((np.arange(nx) + 0.5) * cell, ny)  # cell centres, row by row
    ys = np.repeat((np.arange(ny) + 0.5) * cell, nx)
    return free_points(world, xs, ys, radius).reshape(ny, nx)


def free_points(world: World, xs: np.ndarray, ys: np.ndarray, radius: float) -> np.ndarray:
    """For each point, is a robot disc of ``radius`` free there? Small questions in numpy (no compile)."""
    if free_space.small_enough(xs.shape[0], world.index.segments, world.index.circles, world.solid_xy):
        return free_space.free_at(xs, ys, float(radius), world.size[0], world.size[1], world.index.segments,
                                  world.index.circles, world.solid_xy, world.solid_start)  # fmt: skip
    out = np.zeros(xs.shape[0], dtype=np.bool_)
    _free_at(world.index, world.solid_xy, world.solid_start, world.size[0], world.size[1], xs, ys, radius, out)
    return out
