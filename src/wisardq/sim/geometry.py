"""Exact 2D geometry kernels: rays and discs against segments and solid circles.

Obstacles are line segments ``(M, 4)`` = x0, y0, x1, y1 and solid circles ``(C, 3)`` = cx, cy, r,
in metres. The public kernels take a :class:`wisardq.sim.grid.GridIndex` as one
argument (``index``) and only test the items of the cells they visit; the ``*_brute`` twins test every item
and exist to check the index. Both use the same per-item functions, so their results are equal to
the last bit. No fastmath anywhere: results must be bit-reproducible (DESIGN §4).

Conventions: a ray from (x, y) at ``angle_rad`` (counter-clockwise from +x) returns the distance to
the first obstacle point at distance >= 0, or ``max_range`` when there is none closer; a ray exactly
parallel to a segment does not hit it; a ray starting inside a circle returns 0 (circles are solid).
A disc *collides* when its interior overlaps an obstacle: distance < radius (touching is free).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from wisardq.sim.grid import GridIndex

INF = math.inf


@njit(cache=True, inline="always")
def ray_segment(x: float, y: float, dx: float, dy: float, x0: float, y0: float, x1: float, y1: float) -> float:
    """Distance along the unit ray (x, y) + t (dx, dy) to segment (x0, y0)-(x1, y1); inf on a miss."""
    ex = x1 - x0
    ey = y1 - y0
    denom = dx * ey - dy * ex
    if denom == 0.0:
        return INF
    wx = x0 - x
    wy = y0 - y
    # s first, t only when s is on the segment: the same expressions and roundings as computing
    # both, one division fewer for most misses.
    s = (wx * dy - wy * dx) / denom
    if not (s >= 0.0 and s <= 1.0):
        return INF
    t = (wx * ey - wy * ex) / denom
    if t >= 0.0:
        return t
    return INF


@njit(cache=True, inline="always")
def ray_circle(x: float, y: float, dx: float, dy: float, cx: float, cy: float, r: float) -> float:
    """Distance along the unit ray to the solid circle (cx, cy, r): 0 from inside, inf on a miss."""
    ox = x - cx
    oy = y - cy
    c = ox * ox + oy * oy - r * r
    if c <= 0.0:
        return 0.0
    b = ox * dx + oy * dy
    if b > 0.0:  # outside and pointing away: both roots are negative
        return INF
    disc = b * b - c
    if disc < 0.0:
        return INF
    return -b - math.sqrt(disc)


@njit(cache=True, inline="always")
def disc_hits_segment(x: float, y: float, r: float, x0: float, y0: float, x1: float, y1: float) -> bool:
    """Is the distance from (x, y) to the segment below r?"""
    ex = x1 - x0
    ey = y1 - y0
    wx = x - x0
    wy = y - y0
    l2 = ex * ex + ey * ey
    t = 0.0
    if l2 > 0.0:
        t = (wx * ex + wy * ey) / l2
        t = min(max(t, 0.0), 1.0)
    qx = x0 + t * ex - x
    qy = y0 + t * ey - y
    return qx * qx + qy * qy < r * r


@njit(cache=True, inline="always")
def disc_hits_circle(x: float, y: float, r: float, cx: float, cy: float, cr: float) -> bool:
    qx = x - cx
    qy = y - cy
    rr = r + cr
    return qx * qx + qy * qy < rr * rr


@njit(cache=True, inline="always")
def _item_ray(segments: np.ndarray, circles: np.ndarray, k: int, x: float, y: float, dx: float, dy: float) -> float:
    m = segments.shape[0]
    if k < m:
        return ray_segment(x, y, dx, dy, segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3])
    k -= m
    return ray_circle(x, y, dx, dy, circles[k, 0], circles[k, 1], circles[k, 2])


@njit(cache=True, inline="always")
def _item_disc(segments: np.ndarray, circles: np.ndarray, k: int, x: float, y: float, r: float) -> bool:
    m = segments.shape[0]
    if k < m:
        return disc_hits_segment(x, y, r, segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3])
    k -= m
    return disc_hits_circle(x, y, r, circles[k, 0], circles[k, 1], circles[k, 2])


@njit(cache=True)
def cast_ray_brute(
    segments: np.ndarray, circles: np.ndarray, x: float, y: float, angle_rad: float, max_range: float
) -> float:
    """:func:`cast_ray` testing every item (the reference for the grid)."""
    dx = math.cos(angle_rad)
    dy = math.sin(angle_rad)
    best = INF
    for k in range(segments.shape[0] + circles.shape[0]):
        best = min(best, _item_ray(segments, circles, k, x, y, dx, dy))
    return best if best < max_range else max_range


# Worlds with at most this many items cast a fan of rays by testing every item against all rays
# at once (vectorised) instead of walking the grid once per ray. Measured for 13 rays in random
# 10 x 10 m worlds: 3x faster at 20 items, 1.4x at 68, even at about 100, slower beyond.
FAN_BRUTE_MAX_ITEMS = 64
FAN_CULL_M = 1e-6  # how far behind a fan or past its range an item must lie to be skipped (cast_fan_brute)


# Coordinates and directions for which a segment's side tests need no division (cast_fan_brute's
# one_division). The brute test divides twice per ray and item, s = ns / d and t = nt / d, and the
# vector divider is what the rays wait on (issue 17). For d != 0 the signs and bounds of the two
# rounded quotients follow from ns, nt and d without dividing: fl(ns / d) <= 1 exactly when ns <= d
# (for d > 0; no double lies between d and d (1 + 2^-53), the largest quotient rounding to 1), and
# fl(q) >= 0 exactly when q >= 0 - unless q underflows to -0, i.e. 0 < |ns| <= |d| 2^-1075. That
# cannot happen when every coordinate (segment ends, the robot) is 0 or has a magnitude in
# [2^-400, 2^100] and every direction component is 0 or at least 2^-400: then a coordinate
# difference is 0 or at least 2^-452, a product 0 or at least 2^-852, a nonzero ns at least 2^-904
# and a nonzero nt at least 2^-956, while |d| 2^-1075 stays below 2^-970. So under these bounds the
# division-free tests give the same hits, and only t is divided, as before: the same ranges to the
# bit (tests/sim/test_fan_one_division.py). Outside them, cast_fan_brute divides twice.
SIDES_MIN = 2.0**-400
SIDES_MAX = 2.0**100


@njit(cache=True, inline="always")
def sides_exact(v: float) -> bool:
    """Is ``v`` a coordinate or direction component the division-free side tests are exact for?"""
    a = abs(v)
    return a == 0.0 or (a >= SIDES_MIN and a <= SIDES_MAX)


@njit(cache=True, inline="always")
def segments_sides_exact(segments: np.ndarray) -> bool:
    """:func:`sides_exact` for every segment end (once per world and rollout, not per cast)."""
    for k in range(segments.shape[0]):
        for c in range(4):
            if not sides_exact(segments[k, c]):
                return False
    return True


@njit(cache=True, inline="always")
def fan_front(dxs: np.ndarray, dys: np.ndarray) -> tuple[float, float, bool]:
    """The unit mean direction (hx, hy) of R rays, and whether every ray lies within 90° of it.

    :func:`cast_fan_brute` skips what lies behind the line through the rays' origin across h; a
    caller whose directions stay the same from cast to cast computes this once for them.
    """
    hx = 0.0
    hy = 0.0
    for r in range(dxs.shape[0]):
        hx += dxs[r]
        hy += dys[r]
    norm = math.sqrt(hx * hx + hy * hy)
    ahead = norm > 0.0
    if ahead:
        hx /= norm
        hy /= norm
        for r in range(dxs.shape[0]):
            ahead = ahead and dxs[r] * hx + dys[r] * hy >= -1e-12
    return hx, hy, ahead


@njit(cache=True, error_model="numpy")
def cast_fan_brute(
    segments: np.ndarray, circles: np.ndarray, x: float, y: float, dxs: np.ndarray, dys: np.ndarray,
    front: tuple[float, float, bool], max_range: float, out: np.ndarray, one_division: bool = False,
) -> None:  # fmt: skip
    """:func:`cast_ray_brute` for R rays from one point (unit directions dxs, dys) into ``out``.

    Every item is tested against all rays in one loop without early exits, so the compiler can
    vectorise it. Each value is computed with the same expressions as :func:`ray_segment` and
    :func:`ray_circle`, and a miss (a division by zero or a root of a negative number included,
    hence ``error_model="numpy"``) becomes inf: the results are those of the per-ray functions,
    to the last bit. ``front`` is :func:`fan_front` of the directions. ``one_division`` tests a
    segment's sides without dividing; the caller passes it only when the segments, (x, y) and the
    directions are all :func:`sides_exact`.
    """
    n = dxs.shape[0]
    out[:] = INF
    # Items wholly behind every ray cannot be hit: with all rays within 90° of the fan's mean
    # direction h, a point of a ray (t >= 0) never lies behind the line through (x, y) across h.
    # Items more than FAN_CULL_M behind that line are skipped (a sonar fan skips about half the
    # items); the margin dwarfs every rounding, so the results do not change (issue 17).
    hx, hy, cull = front
    # Items wholly beyond the range on x or on y cannot give a range below it either: a hit at t
    # lies t from (x, y), and the cast clips every range to max_range. Items more than FAN_CULL_M
    # past it are skipped (the far side of a world larger than the reach); the same margin argument
    # as above, and the grid's cell walk tests no item beyond the range either.
    far = max_range + FAN_CULL_M
    for k in range(segments.shape[0]):
        x0 = segments[k, 0]
        y0 = segments[k, 1]
        wx = x0 - x
        wy = y0 - y
        vx = segments[k, 2] - x
        vy = segments[k, 3] - y
        if (min(wx, vx) > far) or (max(wx, vx) < -far) or (min(wy, vy) > far) or (max(wy, vy) < -far):
            continue
        if cull and wx * hx + wy * hy < -FAN_CULL_M and vx * hx + vy * hy < -FAN_CULL_M:
            continue
        ex = segments[k, 2] - x0
        ey = segments[k, 3] - y0
        if one_division:
            nt = wx * ey - wy * ex  # t's numerator, the same for every ray
            for r in range(n):
                denom = dxs[r] * ey - dys[r] * ex
                ns = wx * dys[r] - wy * dxs[r]
                pos = denom > 0.0  # the side tests of s in [0, 1] and t >= 0, without dividing
                s_in = ((ns >= 0.0) & (ns <= denom)) if pos else ((ns <= 0.0) & (ns >= denom))
                hit = (denom != 0.0) & s_in & ((nt >= 0.0) if pos else (nt <= 0.0))
                out[r] = min(out[r], nt / denom if hit else INF)
            continue
        for r in range(n):
            dx = dxs[r]
            dy = dys[r]
            denom = dx * ey - dy * ex
            s = (wx * dy - wy * dx) / denom
            t = (wx * ey - wy * ex) / denom
            hit = denom != 0.0 and s >= 0.0 and s <= 1.0 and t >= 0.0
            out[r] = min(out[r], t if hit else INF)
    for k in range(circles.shape[0]):
        ox = x - circles[k, 0]
        oy = y - circles[k, 1]
        rr = circles[k, 2]
        if abs(ox) - rr > far or abs(oy) - rr > far:
            continue
        if cull and -(ox * hx + oy * hy) + rr < -FAN_CULL_M:
            continue
        c = ox * ox + oy * oy - rr * rr
        for r in range(n):
            b = ox * dxs[r] + oy * dys[r]
            disc = b * b - c
            t = -b - math.sqrt(disc)
            out[r] = min(out[r], 0.0 if c <= 0.0 else (INF if b > 0.0 or disc < 0.0 else t))
    for r in range(n):
        if not out[r] < max_range:
            out[r] = max_range


@njit(cache=True)
def disc_collides_brute(segments: np.ndarray, circles: np.ndarray, x: float, y: float, radius: float) -> bool:
    """:func:`disc_collides` testing every item."""
    for k in range(segments.shape[0] + circles.shape[0]):  # noqa: SIM110 - a plain loop compiles best
        if _item_disc(segments, circles, k, x, y, radius):
            return True
    return False


@njit(cache=True)
def cast_ray(index: GridIndex, x: float, y: float, angle_rad: float, max_range: float) -> float:
    """Distance from (x, y) along ``angle_rad`` to the nearest obstacle, at most ``max_range``.

    Walks the grid cells the ray crosses in order (Amanatides & Woo 1987 DDA) and stops at the first
    cell whose exit lies beyond the nearest hit found so far: nothing nearer can be further on.
    """
    dx = math.cos(angle_rad)
    dy = math.sin(angle_rad)
    gx0 = index.meta[0]
    gy0 = index.meta[1]
    cell = index.meta[2]
    nx = int(index.meta[3])
    ny = int(index.meta[4])
    gx1 = gx0 + nx * cell
    gy1 = gy0 + ny * cell
    if gx0 < x and x < gx1 and gy0 < y and y < gy1 and max_range >= 0.0:
        # Inside the grid box (every robot is): the slab clip below gives t_in = 0 exactly and
        # px, py = x, y, so skip its four divisions.
        px = x
        py = y
    else:
        # Clip the ray to the grid box (slabs); every item lies inside it.
        t_in = 0.0
        t_out = max_range
        if dx != 0.0:
            ta = (gx0 - x) / dx
            tb = (gx1 - x) / dx
            t_in = max(t_in, min(ta, tb))
            t_out = min(t_out, max(ta, tb))
        elif x < gx0 or x > gx1:
            return max_range
        if dy != 0.0:
            ta = (gy0 - y) / dy
            tb = (gy1 - y) / dy
            t_in = max(t_in, min(ta, tb))
            t_out = min(t_out, max(ta, tb))
        elif y < gy0 or y > gy1:
            return max_range
        if t_in > t_out:
            return max_range
        px = x + t_in * dx
        py = y + t_in * dy
    i = int(min(max(np.floor((px - gx0) / cell), 0.0), nx - 1.0))
    j = int(min(max(np.floor((py - gy0) / cell), 0.0), ny - 1.0))
    # The DDA walk from cell (i, j), in this body: a helper taking the index would take a reference
    # to each of its arrays per ray (atomic counts, measured ~3% of a grid-walk cycle).
    si = 1 if dx > 0.0 else -1
    sj = 1 if dy > 0.0 else -1
    best = INF
    # Exit distances computed from the cell borders (no drift from summing deltas); a step along
    # x leaves ty as it was and vice versa, so only the axis that moved is recomputed.
    tx = _exit_x(gx0, cell, i, x, dx)
    ty = _exit_x(gy0, cell, j, y, dy)
    while True:
        c = j * nx + i
        for p in range(index.cell_start[c], index.cell_start[c + 1]):
            best = min(best, _item_ray(index.segments, index.circles, index.cell_items[p], x, y, dx, dy))
        t_exit = min(tx, ty)
        if best <= t_exit or t_exit >= max_range:
            break
        if tx < ty:
            i += si
            if i < 0 or i >= nx:
                break
            tx = _exit_x(gx0, cell, i, x, dx)
        else:
            j += sj
            if j < 0 or j >= ny:
                break
            ty = _exit_x(gy0, cell, j, y, dy)
    return best if best < max_range else max_range


@njit(cache=True, inline="always")
def _exit_x(gx0: float, cell: float, i: int, x: float, dx: float) -> float:
    """Distance along the ray to the x border through which it leaves column i."""
    if dx > 0.0:
        return (gx0 + (i + 1) * cell - x) / dx
    if dx < 0.0:
        return (gx0 + i * cell - x) / dx
    return INF


@njit(cache=True, inline="always")
def clear_of(index: GridIndex, x: float, y: float, radius: float) -> bool:
    """Does the clearance map prove that the disc (x, y, radius) touches nothing? (False: not proved.)"""
    cell = index.meta[5]
    fx = (x - index.meta[0]) / cell
    fy = (y - index.meta[1]) / cell
    if not (fx >= 0.0 and fy >= 0.0 and fx < index.meta[6] and fy < index.meta[7] and radius >= 0.0):  # also NaN
        return False  # (a negative radius "collides" by the exact tests' squares: left to them)
    return index.clear[int(fy) * int(index.meta[6]) + int(fx)] > radius


@njit(cache=True, inline="always")
def cells_around(meta: np.ndarray, x: float, y: float, radius: float) -> tuple[int, int, int, int]:
    """(i0, i1, j0, j1): the grid cells the square of half-side ``radius`` around (x, y) touches."""
    gx0 = meta[0]
    gy0 = meta[1]
    cell = meta[2]
    nx = int(meta[3])
    ny = int(meta[4])
    # A tiny pad so that rounding in the cell arithmetic never drops a border cell.
    pad = cell * 1e-9
    i0 = int(min(max(np.floor((x - radius - pad - gx0) / cell), 0.0), nx - 1.0))
    i1 = int(min(max(np.floor((x + radius + pad - gx0) / cell), 0.0), nx - 1.0))
    j0 = int(min(max(np.floor((y - radius - pad - gy0) / cell), 0.0), ny - 1.0))
    j1 = int(min(max(np.floor((y + radius + pad - gy0) / cell), 0.0), ny - 1.0))
    return i0, i1, j0, j1


@njit(cache=True, inline="always")
def disc_collides(index: GridIndex, x: float, y: float, radius: float) -> bool:
    """Does the disc (x, y, radius) overlap any segment or circle?

    Where the clearance map proves the disc free (:func:`clear_of`, inline here), nothing is
    called; elsewhere :func:`disc_collides_grid` tests the items of the cells the disc covers.
    """
    return not clear_of(index, x, y, radius) and disc_collides_grid(index, x, y, radius)


@njit(cache=True)
def disc_collides_grid(index: GridIndex, x: float, y: float, radius: float) -> bool:
    """The exact test of :func:`disc_collides`: the items of the grid cells the disc covers.

    Its own compile unit, because it has several callers."""
    nx = int(index.meta[3])
    i0, i1, j0, j1 = cells_around(index.meta, x, y, radius)
    for j in range(j0, j1 + 1):
        for i in range(i0, i1 + 1):
            c = j * nx + i
            for p in range(index.cell_start[c], index.cell_start[c + 1]):
                if _item_disc(index.segments, index.circles, index.cell_items[p], x, y, radius):
                    return True
    return False


@njit(cache=True, inline="always")
def point_in_polygons(poly_xy: np.ndarray, poly_start: np.ndarray, x: float, y: float) -> bool:
    """Is (x, y) strictly inside one of the polygons? Even-odd rule per polygon.

    Polygon q has vertices ``poly_xy[poly_start[q]:poly_start[q+1]]`` (implicitly closed).
    """
    for q in range(poly_start.shape[0] - 1):
        a = poly_start[q]
        b = poly_start[q + 1]
        inside = False
        for v in range(a, b):
            w = v + 1 if v + 1 < b else a
            xv = poly_xy[v, 0]
            yv = poly_xy[v, 1]
            xw = poly_xy[w, 0]
            yw = poly_xy[w, 1]
            if (yv > y) != (yw > y):
                xc = xv + (y - yv) * (xw - xv) / (yw - yv)
                if x < xc:
                    inside = not inside
        if inside:
            return True
    return False


@njit(cache=True, inline="always")
def normalize_deg(deg: float) -> float:
    """An angle in degrees mapped to [0, 360): C ``fmod(deg, 360)``, plus 360 if negative, 0 if 360.

    The last step catches ``-1e-20 + 360 == 360.0`` in doubles. Written out (not ``%``) so the
    brick controllers can reproduce it exactly.
    """
    h = np.fmod(deg, 360.0)
    if h < 0.0:
        h += 360.0
    if h >= 360.0:
        h = 0.0
    return h
