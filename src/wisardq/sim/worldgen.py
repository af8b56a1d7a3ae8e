"""Seeded random worlds: rooms with doorways, clutter, corridors, or a mix (issue 13, docs/worlds.md).

:func:`generate_world` turns a seed and a kind into a world mapping in the YAML format of
:mod:`wisardq.sim.world`; :func:`world_yaml` writes it as text, and :func:`generated_world` builds
the :class:`~wisardq.sim.world.World` in process through the same validation as a file. Every
random choice draws from one :class:`~wisardq.rng.SplitMix64` generator, seeded with
``derive_seed(seed, WORLDGEN_STREAM + kind index)``, and every coordinate is rounded to the
millimetre. The same seed and kind give the same world, and the same YAML byte for byte.

Kinds:

- ``rooms``: a grid of 2-6 rooms whose shared walls have doorways. The doors of a random spanning
  tree make every room reachable; other walls get a door, stay solid or are left out. Rooms hold
  furniture: discs, boxes and convex polygons.
- ``clutter``: one open room with many discs, boxes, convex polygons and free-standing walls
  (straight or L-shaped).
- ``corridors``: a maze on a grid of 0.8-1.0 m cells, carved by a randomised depth-first search,
  with a few walls knocked out to make loops.
- ``mixed``: a corridor maze on one side and furnished rooms on the other, joined by doorways
  through the wall between them.

Clearances (the sonar13 robot is 0.30 m across, the ev3 0.17 m): doorways are 0.7-1.0 m wide,
corridors 0.8-1.0 m, and an obstacle keeps :data:`GAP_M` from every other obstacle and from the
edges of its room, except a clutter solid that stands against one wall (it is convex and keeps
GAP_M from the walls beside it, so it closes no pocket off). The free space is therefore one
connected piece, and the start pose keeps :data:`START_CLEARANCE_M` from every obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from wisardq.rng import SplitMix64, check_seed, derive_seed
from wisardq.sim.params import START_CHECK_RADIUS_M
from wisardq.sim.world import World, world_from_dict

KINDS = ("rooms", "clutter", "corridors", "mixed")
GENERATOR_VERSION = 1  # written into the file's header; bump when the same seed would give another world
WORLDGEN_STREAM = 16  # the generator of kind k draws from derive_seed(seed, WORLDGEN_STREAM + KINDS.index(k))

GAP_M = 0.6  # clear space around every obstacle: two sonar13 diameters
DOOR_M = (0.7, 1.0)  # doorway widths
DOOR_END_M = 0.25  # a doorway keeps this far from the ends of its wall
ROOM_MIN_M = 1.8  # nominal room size: rooms vary by +-8 % around width / cols, height / rows
CELL_M = (0.8, 0.9, 1.0)  # corridor widths (maze cells)
LOOP_SHARE = 0.08  # maze walls knocked out after the carve, for loops
START_CLEARANCE_M = START_CHECK_RADIUS_M + 0.1  # the start pose's clearance from every obstacle
START_TRIES = 1000
PLACE_TRIES = 60  # positions tried per obstacle before it is dropped
HUG_SHARE = 0.35  # in clutter, the share of solids that stand against a wall
HUG_M = 0.01  # ... this far from it (rounding to the millimetre keeps them inside the world)

Point = list[float]


def _r3(v: float) -> float:
    """Millimetres: stable in YAML. ``+ 0.0`` turns -0.0 into 0.0."""
    return round(v, 3) + 0.0


def _uniform(rng: SplitMix64, lo: float, hi: float) -> float:
    return lo + (hi - lo) * rng.random()


def _grid_step(rng: SplitMix64, lo: float, hi: float, step: float) -> float:
    """One of lo, lo + step, ..., hi (inclusive)."""
    n = round((hi - lo) / step)
    return _r3(lo + step * rng.below(n + 1))


def _chance(rng: SplitMix64, p: float) -> bool:
    return rng.random() < p


@dataclass
class _Layout:
    """A world under construction; ``keep_out`` holds the obstacles placed so far."""

    width: float
    height: float
    walls: list[list[Point]] = field(default_factory=list)
    boxes: list[dict[str, Any]] = field(default_factory=list)
    circles: list[dict[str, Any]] = field(default_factory=list)
    polygons: list[list[Point]] = field(default_factory=list)
    keep_out: list[_Placed] = field(default_factory=list)

    def wall(self, *points: tuple[float, float]) -> None:
        self.walls.append([[_r3(x), _r3(y)] for x, y in points])


# ------------------------------------------------------------------------------------ obstacles


@dataclass(frozen=True)
class _Shape:
    """An obstacle around the origin. For clearances it is the polyline ``outline`` (closed for
    solids; one point for a disc) grown by ``grow``; ``bound`` is the radius of its bounding disc."""

    kind: str  # circle, box, polygon or wall
    geom: Any  # radius; (w, h, angle); vertices; polyline points
    outline: tuple[tuple[float, float], ...]
    closed: bool
    grow: float
    bound: float


def _shape(rng: SplitMix64, walls: bool) -> _Shape:
    """A random obstacle around the origin."""
    kinds = ("circle", "box", "polygon", "wall") if walls else ("circle", "box", "polygon")
    kind = kinds[rng.below(len(kinds))]
    if kind == "circle":
        radius = _r3(_uniform(rng, 0.1, 0.35))
        return _Shape(kind, radius, ((0.0, 0.0),), False, radius, radius)
    if kind == "box":
        w, h = _r3(_uniform(rng, 0.25, 1.2)), _r3(_uniform(rng, 0.2, 0.6))
        angle = float(90 * rng.below(2)) if _chance(rng, 0.5) else round(_uniform(rng, 0.0, 180.0), 1)
        c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        corners = tuple((lx * c - ly * s, lx * s + ly * c) for lx, ly in
                        ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)))  # fmt: skip
        return _Shape(kind, (w, h, angle), corners, True, 0.0, math.hypot(w, h) / 2.0)
    if kind == "polygon":
        # k points, one in the middle 60 % of each of k equal sectors of a circle, squashed and
        # turned: an affine image of a convex polygon, so convex, with no short edges.
        k = 3 + rng.below(4)
        radius = _uniform(rng, 0.2, 0.45)
        squash = _uniform(rng, 0.6, 1.0)
        turn = _uniform(rng, 0.0, 2.0 * math.pi)
        c, s = math.cos(turn), math.sin(turn)
        pts = []
        for i in range(k):
            a = (i + 0.2 + 0.6 * rng.random()) * 2.0 * math.pi / k
            px, py = radius * math.cos(a), radius * squash * math.sin(a)
            pts.append((px * c - py * s, px * s + py * c))
        return _Shape(kind, pts, tuple(pts), True, 0.0, radius)
    # a free-standing wall: straight, or an L (its bounding disc is the legs' Thales circle)
    if _chance(rng, 0.5):
        length = _uniform(rng, 0.6, 1.6)
        a = math.pi / 2 * rng.below(2) if _chance(rng, 0.5) else _uniform(rng, 0.0, math.pi)
        dx, dy = length / 2 * math.cos(a), length / 2 * math.sin(a)
        line = [(-dx, -dy), (dx, dy)]
        return _Shape("wall", line, tuple(line), False, 0.0, length / 2)
    leg_a, leg_b = _uniform(rng, 0.5, 1.0), _uniform(rng, 0.5, 1.0)
    line = [(leg_a / 2, -leg_b / 2), (-leg_a / 2, -leg_b / 2), (-leg_a / 2, leg_b / 2)]  # tip, corner, tip
    for _ in range(rng.below(4)):  # turned by a random multiple of 90 degrees
        line = [(-y, x) for x, y in line]
    return _Shape("wall", line, tuple(line), False, 0.0, math.hypot(leg_a, leg_b) / 2)


@dataclass(frozen=True)
class _Placed:
    x: float
    y: float
    shape: _Shape

    def edges(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        pts = [(self.x + px, self.y + py) for px, py in self.shape.outline]
        if len(pts) == 1:
            return [(pts[0], pts[0])]
        ends = range(len(pts)) if self.shape.closed else range(1, len(pts))
        return [(pts[k - 1], pts[k]) for k in ends]

    def contains(self, p: tuple[float, float]) -> bool:
        """Is ``p`` inside this solid's outline (even-odd rule)? Never for discs and walls."""
        if not self.shape.closed:
            return False
        inside = False
        for (ax, ay), (bx, by) in self.edges():
            if (ay > p[1]) != (by > p[1]) and p[0] < ax + (p[1] - ay) * (bx - ax) / (by - ay):
                inside = not inside
        return inside


def _point_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = dx * dx + dy * dy
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / n))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def _cross(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> float:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _segment_segment(
    a: tuple[float, float], b: tuple[float, float], c: tuple[float, float], d: tuple[float, float]
) -> float:
    if _cross(a, b, c) * _cross(a, b, d) < 0 and _cross(c, d, a) * _cross(c, d, b) < 0:
        return 0.0  # they cross
    return min(_point_segment(a, c, d), _point_segment(b, c, d), _point_segment(c, a, b), _point_segment(d, a, b))


def _clear(p: _Placed, q: _Placed, gap: float) -> bool:
    """Are the two obstacles at least ``gap`` apart?"""
    centres = math.hypot(p.x - q.x, p.y - q.y)
    if centres >= p.shape.bound + q.shape.bound + gap:
        return True
    first_p, first_q = p.edges()[0][0], q.edges()[0][0]
    if p.contains(first_q) or q.contains(first_p):
        return False
    dist = min(_segment_segment(a, b, c, d) for a, b in p.edges() for c, d in q.edges())
    return dist - p.shape.grow - q.shape.grow >= gap


def _place(lay: _Layout, p: _Placed) -> None:
    x, y, s = p.x, p.y, p.shape
    if s.kind == "circle":
        lay.circles.append({"center": [_r3(x), _r3(y)], "radius": s.geom})
    elif s.kind == "box":
        w, h, angle = s.geom
        lay.boxes.append({"center": [_r3(x), _r3(y)], "size": [w, h], "angle": angle})
    elif s.kind == "polygon":
        lay.polygons.append([[_r3(x + px), _r3(y + py)] for px, py in s.geom])
    else:
        lay.wall(*[(x + px, y + py) for px, py in s.geom])
    lay.keep_out.append(p)


def _furnish(
    rng: SplitMix64,
    lay: _Layout,
    rect: tuple[float, float, float, float],
    count: int,
    *,
    walls: bool = False,
    hug: bool = False,
) -> None:
    """Up to ``count`` obstacles inside ``rect``, each GAP_M clear of the rect's edges and of the others.

    With ``hug`` (rect's edges are plain walls, no doorways), HUG_SHARE of the solids stand against
    one edge instead, HUG_M from it and still GAP_M from the two edges beside it: a convex solid
    that touches one wall cannot close a pocket off.
    """
    x0, y0, x1, y1 = rect
    for _ in range(count):
        shape = _shape(rng, walls)
        xs = [px for px, _ in shape.outline]
        ys = [py for _, py in shape.outline]
        g = shape.grow
        lo_x, hi_x = x0 + GAP_M + g - min(xs), x1 - GAP_M - g - max(xs)
        lo_y, hi_y = y0 + GAP_M + g - min(ys), y1 - GAP_M - g - max(ys)
        if lo_x > hi_x or lo_y > hi_y:
            continue  # too big for this room
        side = rng.below(4) if hug and shape.kind != "wall" and _chance(rng, HUG_SHARE) else None
        if side == 0:
            lo_y = hi_y = y0 + HUG_M + g - min(ys)
        elif side == 1:
            lo_y = hi_y = y1 - HUG_M - g - max(ys)
        elif side == 2:
            lo_x = hi_x = x0 + HUG_M + g - min(xs)
        elif side == 3:
            lo_x = hi_x = x1 - HUG_M - g - max(xs)
        for _try in range(PLACE_TRIES):
            p = _Placed(_uniform(rng, lo_x, hi_x), _uniform(rng, lo_y, hi_y), shape)
            if all(_clear(p, q, GAP_M) for q in lay.keep_out):
                _place(lay, p)
                break


# ---------------------------------------------------------------------------------------- walls


def _line_walls(lay: _Layout, vertical: bool, at: float, solid: list[tuple[float, float]]) -> None:
    """Walls along the line x = at (vertical) or y = at over the solid intervals, touching ones merged."""
    merged: list[list[float]] = []
    for a, b in sorted(solid):
        if b - a <= 1e-9:
            continue
        if merged and abs(merged[-1][1] - a) <= 1e-9:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    for a, b in merged:
        lay.wall(*(((at, a), (at, b)) if vertical else ((a, at), (b, at))))


def _door(rng: SplitMix64, a: float, b: float) -> list[tuple[float, float]]:
    """The solid parts of the wall [a, b] with a doorway in it (none: a wall too short for a
    doorway is left out, never given a narrow one; rooms are big enough that this does not happen)."""
    width = min(_grid_step(rng, DOOR_M[0], DOOR_M[1], 0.05), b - a - 2 * DOOR_END_M)
    if width < DOOR_M[0]:
        return []
    t = round(_uniform(rng, a + DOOR_END_M, b - DOOR_END_M - width), 2)
    return [(a, t), (t + width, b)]


def _jittered(rng: SplitMix64, lo: float, hi: float, parts: int) -> list[float]:
    """``parts + 1`` boundaries from lo to hi, the inner ones moved by up to 8 % of a part (5 cm grid)."""
    step = (hi - lo) / parts
    inner = [round((lo + k * step + _uniform(rng, -0.08, 0.08) * step) * 20) / 20 for k in range(1, parts)]
    return [lo, *inner, hi]


def _rooms(rng: SplitMix64, lay: _Layout, xs: list[float], ys: list[float]) -> None:
    """Rooms between the column boundaries ``xs`` and row boundaries ``ys`` (outer ones excluded):
    doorways on a random spanning tree of the rooms, other shared walls a door (50 %), left out
    (10 %) or solid; then furniture."""
    cols, rows = len(xs) - 1, len(ys) - 1
    # shared walls: (vertical, line index, span index, room a, room b)
    edges = [(True, i, j, (i - 1, j), (i, j)) for i in range(1, cols) for j in range(rows)]
    edges += [(False, j, i, (i, j - 1), (i, j)) for j in range(1, rows) for i in range(cols)]
    parent = {(i, j): (i, j) for i in range(cols) for j in range(rows)}

    def root(r: tuple[int, int]) -> tuple[int, int]:
        while parent[r] != r:
            r = parent[r]
        return r

    state: dict[int, str] = {}
    for e in rng.permutation(len(edges)).tolist():  # random Kruskal: a spanning tree of doors
        ra, rb = root(edges[e][3]), root(edges[e][4])
        if ra != rb:
            parent[ra] = rb
            state[e] = "door"
    for e in range(len(edges)):
        if e not in state:
            u = rng.random()
            state[e] = "door" if u < 0.5 else ("open" if u < 0.6 else "solid")
    lines: dict[tuple[bool, int], list[tuple[float, float]]] = {}
    for e, (vertical, line, span, _a, _b) in enumerate(edges):
        bounds = ys if vertical else xs
        a, b = bounds[span], bounds[span + 1]
        solid = lines.setdefault((vertical, line), [])
        if state[e] == "door":
            solid += _door(rng, a, b)
        elif state[e] == "solid":
            solid.append((a, b))
    for (vertical, line), solid in sorted(lines.items()):
        _line_walls(lay, vertical, (xs if vertical else ys)[line], solid)
    for j in range(rows):
        for i in range(cols):
            area = (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j])
            _furnish(rng, lay, (xs[i], ys[j], xs[i + 1], ys[j + 1]), rng.below(2 + int(area // 2.5)))


def _maze(rng: SplitMix64, lay: _Layout, x0: float, nx: int, ny: int, cell: float) -> None:
    """Corridors: a maze of nx x ny cells of ``cell`` metres from (x0, 0), carved by a randomised
    depth-first search (one path between any two cells), then LOOP_SHARE of the walls left out."""
    opened: set[tuple[tuple[int, int], tuple[int, int]]] = set()
    first = (rng.below(nx), rng.below(ny))
    seen = {first}
    stack = [first]
    while stack:
        i, j = stack[-1]
        nbrs = [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1))
                if 0 <= a < nx and 0 <= b < ny and (a, b) not in seen]  # fmt: skip
        if not nbrs:
            stack.pop()
            continue
        nxt = nbrs[rng.below(len(nbrs))]
        opened.add((min((i, j), nxt), max((i, j), nxt)))
        seen.add(nxt)
        stack.append(nxt)
    for k in range(1, nx):  # vertical lines x = x0 + k * cell
        solid = []
        for j in range(ny):
            if ((k - 1, j), (k, j)) not in opened and not _chance(rng, LOOP_SHARE):
                solid.append((j * cell, (j + 1) * cell))
        _line_walls(lay, True, x0 + k * cell, solid)
    for k in range(1, ny):  # horizontal lines y = k * cell
        solid = []
        for i in range(nx):
            if ((i, k - 1), (i, k)) not in opened and not _chance(rng, LOOP_SHARE):
                solid.append((x0 + i * cell, x0 + (i + 1) * cell))
        _line_walls(lay, False, k * cell, solid)


# ----------------------------------------------------------------------------------------- kinds


def _gen_rooms(rng: SplitMix64) -> _Layout:
    w, h = _grid_step(rng, 5.0, 7.0, 0.5), _grid_step(rng, 3.5, 5.0, 0.5)
    lay = _Layout(w, h)
    max_cols = min(3, int(w // ROOM_MIN_M))
    cols = 2 + rng.below(max_cols - 1)
    rows = 1 + rng.below(2) if h >= 2 * ROOM_MIN_M else 1
    _rooms(rng, lay, _jittered(rng, 0.0, w, cols), _jittered(rng, 0.0, h, rows))
    return lay


def _gen_clutter(rng: SplitMix64) -> _Layout:
    w, h = _grid_step(rng, 4.5, 7.0, 0.5), _grid_step(rng, 3.5, 5.0, 0.5)
    lay = _Layout(w, h)
    count = round(w * h * _uniform(rng, 0.5, 0.8))
    _furnish(rng, lay, (0.0, 0.0, w, h), count, walls=True, hug=True)
    return lay


def _gen_corridors(rng: SplitMix64) -> _Layout:
    cell = CELL_M[rng.below(len(CELL_M))]
    nx = max(4, int(_uniform(rng, 5.0, 7.0) / cell))
    ny = max(4, int(_uniform(rng, 3.5, 5.0) / cell))
    lay = _Layout(_r3(nx * cell), _r3(ny * cell))
    _maze(rng, lay, 0.0, nx, ny, cell)
    return lay


def _gen_mixed(rng: SplitMix64) -> _Layout:
    cell = CELL_M[rng.below(len(CELL_M))]
    ny = max(4, int(_uniform(rng, 3.5, 5.0) / cell))
    maze_cols = 3 + rng.below(2)
    xd = _r3(maze_cols * cell)  # the wall between the maze and the rooms
    rooms_w = _grid_step(rng, 2.8, max(2.8, min(4.0, 7.0 - xd)), 0.05)  # at most 7 m wide in all
    w, h = _r3(xd + rooms_w), _r3(ny * cell)
    lay = _Layout(w, h)
    _maze(rng, lay, 0.0, maze_cols, ny, cell)
    cols = 1 + rng.below(2) if rooms_w >= 2 * ROOM_MIN_M else 1
    split = ny // 2  # two rows of rooms meet on a maze cell boundary, so no doorway is cut in two
    row_cells = [0, split, ny] if _chance(rng, 0.5) else [0, ny]
    ys = [_r3(k * cell) for k in row_cells]
    _rooms(rng, lay, _jittered(rng, xd, w, cols), ys)
    # Doorways in the dividing wall: one maze cell wide, at least one, at most one per room.
    doors: set[int] = set()
    for r in range(len(row_cells) - 1):
        if r == 0 or _chance(rng, 0.6):
            doors.add(row_cells[r] + rng.below(row_cells[r + 1] - row_cells[r]))
    _line_walls(lay, True, xd, [(j * cell, (j + 1) * cell) for j in range(ny) if j not in doors])
    if _chance(rng, 0.5):
        _mirror(lay)
    return lay


def _mirror(lay: _Layout) -> None:
    """Mirror the layout left to right (x -> width - x)."""

    def fx(x: float) -> float:
        return _r3(lay.width - x)

    lay.walls = [[[fx(x), y] for x, y in line] for line in lay.walls]
    lay.polygons = [[[fx(x), y] for x, y in poly] for poly in lay.polygons]
    lay.circles = [{**c, "center": [fx(c["center"][0]), c["center"][1]]} for c in lay.circles]
    lay.boxes = [
        {**b, "center": [fx(b["center"][0]), b["center"][1]], "angle": round((180.0 - b["angle"]) % 180.0, 1)}
        for b in lay.boxes
    ]
    lay.keep_out = []  # mirrored last: nothing is placed after it


_BUILDERS = {"rooms": _gen_rooms, "clutter": _gen_clutter, "corridors": _gen_corridors, "mixed": _gen_mixed}


# ------------------------------------------------------------------------------------------- API


def check_kind(kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"unknown world kind {kind!r}; expected one of: {', '.join(KINDS)}")
    return kind


def generate_world(seed: int, kind: str = "mixed") -> dict[str, Any]:
    """The world of this seed and kind as a YAML-ready mapping (the format of :mod:`wisardq.sim.world`).

    Keys in order: ``name`` (``gen-<kind>-<seed>``), ``size``, then ``walls``, ``boxes``,
    ``circles``, ``polygons`` when not empty, and ``start`` (free for a robot of radius
    START_CLEARANCE_M).

    :raises ValueError: a seed outside [0, 2**64) or an unknown kind.
    """
    seed = check_seed(seed)
    check_kind(kind)
    rng = SplitMix64(derive_seed(seed, WORLDGEN_STREAM + KINDS.index(kind)))
    lay = _BUILDERS[kind](rng)
    name = f"gen-{kind}-{seed}"
    data: dict[str, Any] = {"name": name, "size": [lay.width, lay.height]}
    for key in ("walls", "boxes", "circles", "polygons"):
        if getattr(lay, key):
            data[key] = getattr(lay, key)
    world = world_from_dict(data, source=f"<{name}>", default_name=name)
    for _ in range(START_TRIES):
        x = _r3(_uniform(rng, 0.0, lay.width))
        y = _r3(_uniform(rng, 0.0, lay.height))
        heading = float(15 * rng.below(24))
        if world.is_free(x, y, START_CLEARANCE_M):
            data["start"] = [x, y, heading]
            return data
    raise RuntimeError(f"{name}: no start pose with {START_CLEARANCE_M} m clearance in {START_TRIES} tries")


def _num(v: float) -> str:
    return repr(float(v))


def _pt(p: Point) -> str:
    return f"[{_num(p[0])}, {_num(p[1])}]"


def world_yaml(seed: int, kind: str = "mixed") -> str:
    """The world of :func:`generate_world` as YAML text, one obstacle a line, with a header comment."""
    data = generate_world(seed, kind)
    out = [
        f"# {data['name']}: a seeded random world, `wisardq worlds generate --seed {seed} --kind {kind}`",
        f"# (wisardq.sim.worldgen, generator v{GENERATOR_VERSION}). The same seed and kind give this file "
        "byte for byte.",
        "# Units: metres and degrees.",
        f"name: {data['name']}",
        f"size: [{_num(data['size'][0])}, {_num(data['size'][1])}]",
    ]
    if "walls" in data:
        out.append("walls:")
        out += [f"  - [{', '.join(_pt(p) for p in line)}]" for line in data["walls"]]
    if "boxes" in data:
        out.append("boxes:")
        out += [
            f"  - {{center: {_pt(b['center'])}, size: {_pt(b['size'])}, angle: {_num(b['angle'])}}}"
            for b in data["boxes"]
        ]
    if "circles" in data:
        out.append("circles:")
        out += [f"  - {{center: {_pt(c['center'])}, radius: {_num(c['radius'])}}}" for c in data["circles"]]
    if "polygons" in data:
        out.append("polygons:")
        out += [f"  - [{', '.join(_pt(p) for p in poly)}]" for poly in data["polygons"]]
    out.append(f"start: [{', '.join(_num(v) for v in data['start'])}]")
    return "\n".join(out) + "\n"


def generated_world(seed: int, kind: str = "mixed", *, radius_m: float = START_CHECK_RADIUS_M) -> World:
    """The :class:`World` of :func:`generate_world`, built in process (no file) by the loader's own
    validation (:func:`~wisardq.sim.world.world_from_dict`); the same world as loading the file of
    :func:`world_yaml`.

    :param radius_m: the robot disc the start pose must fit (as :func:`~wisardq.sim.world.load_world`).
    """
    data = generate_world(seed, kind)
    return world_from_dict(data, source=f"<{data['name']}>", default_name=data["name"], radius_m=radius_m)
