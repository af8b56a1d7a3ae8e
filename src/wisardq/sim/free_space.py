"""Is a robot disc free at given points? The compiled test's arithmetic, in numpy, for small worlds.

``World.is_free`` and ``coverage_cells`` ask it for the start pose, the robot's pose and the
coverage grid, before a run starts. The kernel that answers (``world._free_at``) was one more
compile of a cold ``wisardq run`` on its critical path (issue 17), so where the question is small
this module answers instead, with nothing to compile: the expressions of
``geometry.disc_hits_segment``, ``disc_hits_circle`` and ``point_in_polygons`` in the same order,
which IEEE arithmetic rounds alike in numpy and in compiled code, so the answers are the kernel's
(tests/sim/test_free_space.py compares them). Larger questions go to the kernel.
"""

from __future__ import annotations

from typing import Any

import numpy as np

MAX_PAIRS = 1 << 22  # points x (items + polygon vertices) answered here; beyond it the kernel is faster
PAIRS_PER_CHUNK = 1 << 18  # points x items computed at once


def small_enough(points: int, segments: np.ndarray, circles: np.ndarray, solid_xy: np.ndarray) -> bool:
    return points * (segments.shape[0] + circles.shape[0] + solid_xy.shape[0]) <= MAX_PAIRS


def segment_offsets(x: np.ndarray, y: np.ndarray, x0: Any, y0: Any, x1: Any, y1: Any) -> tuple[np.ndarray, np.ndarray]:
    """(qx, qy): from the points to the nearest point of each segment, broadcast, in the order of
    ``geometry.disc_hits_segment``'s expressions (so the same roundings)."""
    ex = x1 - x0
    ey = y1 - y0
    wx = x - x0
    wy = y - y0
    l2 = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):  # l2 = 0: t stays 0, as in the kernel
        t = np.where(l2 > 0.0, np.minimum(np.maximum((wx * ex + wy * ey) / l2, 0.0), 1.0), 0.0)
    return x0 + t * ex - x, y0 + t * ey - y


def disc_collides(xs: np.ndarray, ys: np.ndarray, r: float, segments: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """For each point, does the disc of radius ``r`` overlap a segment or a circle? (points x items at once)"""
    x, y = xs[:, None], ys[:, None]
    hit = np.zeros(xs.shape[0], dtype=np.bool_)
    if segments.shape[0]:
        qx, qy = segment_offsets(x, y, *(segments[:, k][None, :] for k in range(4)))
        hit |= (qx * qx + qy * qy < r * r).any(axis=1)
    if circles.shape[0]:
        qx = x - circles[:, 0][None, :]
        qy = y - circles[:, 1][None, :]
        rr = r + circles[:, 2][None, :]
        hit |= (qx * qx + qy * qy < rr * rr).any(axis=1)
    return hit


def in_polygons(xs: np.ndarray, ys: np.ndarray, solid_xy: np.ndarray, solid_start: np.ndarray) -> np.ndarray:
    """For each point, is it strictly inside one of the polygons? The even-odd rule, edge by edge."""
    inside_any = np.zeros(xs.shape[0], dtype=np.bool_)
    for q in range(solid_start.shape[0] - 1):
        a, b = int(solid_start[q]), int(solid_start[q + 1])
        inside = np.zeros(xs.shape[0], dtype=np.bool_)
        for v in range(a, b):
            w = v + 1 if v + 1 < b else a
            xv, yv, xw, yw = solid_xy[v, 0], solid_xy[v, 1], solid_xy[w, 0], solid_xy[w, 1]
            crosses = (yv > ys) != (yw > ys)
            with np.errstate(divide="ignore", invalid="ignore"):  # yv = yw never crosses
                xc = xv + (ys - yv) * (xw - xv) / (yw - yv)
            inside ^= crosses & (xs < xc)
        inside_any |= inside
    return inside_any


def free_at(xs: np.ndarray, ys: np.ndarray, radius: float, width: float, height: float, segments: np.ndarray,
            circles: np.ndarray, solid_xy: np.ndarray, solid_start: np.ndarray) -> np.ndarray:  # fmt: skip
    """``world._free_at``'s answers: inside the world, clear of every item, outside every solid."""
    out = (xs > 0.0) & (xs < width) & (ys > 0.0) & (ys < height)
    per_chunk = max(1, PAIRS_PER_CHUNK // max(1, segments.shape[0] + circles.shape[0]))
    for a in range(0, xs.shape[0], per_chunk):
        part = slice(a, a + per_chunk)
        out[part] &= ~disc_collides(xs[part], ys[part], radius, segments, circles)
    return out & ~in_polygons(xs, ys, solid_xy, solid_start)
