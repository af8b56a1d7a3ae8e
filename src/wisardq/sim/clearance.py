"""A clearance map: for each small cell of the world, how far every point of it is from any item.

A forward move is tested for collision every cycle (``geometry.disc_collides``). Most of those
tests are in open space, where a lower bound of the distance to the nearest item already proves
that the disc cannot touch anything. The map holds such a bound for each cell of a fine square
grid over the index's box, so the proof costs one look-up; where it proves nothing the exact test
runs as before. The answer is always the exact test's: the map only skips tests whose result it
has proved (tests/sim/test_clearance.py).

A cell's bound is the distance from its centre to the nearest item, less half the cell's diagonal
(no point of the cell is farther from the centre) and less a margin far above double rounding,
so it is a lower bound for every point that rounding can put in the cell.

The map is built once per world, in numpy (no kernel to compile on a cold start), for worlds of at
most :data:`MAX_ITEMS` items: the work is cells x items. Larger worlds get a map of one cell that
proves nothing, and keep the exact test alone.
"""

from __future__ import annotations

import numpy as np

from wisardq.sim.free_space import segment_offsets

CELLS_PER_SIDE = 128  # along the longer side of the box: 8 cm cells in a 10 m world
MAX_ITEMS = 128  # at most 128 x 128 x 128 = 2.1M distances, some 40 ms, once per world
NOTHING_PROVED = -np.inf
# The bound is lowered by MARGIN_REL * (extent + 1) metres: rounding in the distances and in the
# look-up's cell arithmetic (~1e-16 relative) stays far below it.
MARGIN_REL = 1e-9


def nearest_item(px: np.ndarray, py: np.ndarray, segments: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest segment or circle (inf with no items).

    One item at a time over all the points: the arrays stay the size of the points, in cache.
    """
    out = np.full(px.shape[0], np.inf)
    for x0, y0, x1, y1 in segments:
        qx, qy = segment_offsets(px, py, float(x0), float(y0), float(x1), float(y1))
        np.minimum(out, np.sqrt(qx * qx + qy * qy), out=out)
    for cx, cy, r in circles:
        np.minimum(out, np.sqrt((px - cx) ** 2 + (py - cy) ** 2) - r, out=out)
    return out


def clearance_map(segments: np.ndarray, circles: np.ndarray, gx0: float, gy0: float, width: float,
                  height: float) -> tuple[np.ndarray, float, int, int]:  # fmt: skip
    """(bounds, cell size, nx, ny) over the box from (gx0, gy0), ``width`` x ``height`` metres.

    ``bounds[j * nx + i]`` is a lower bound of the distance from any point of cell (i, j) to the
    nearest item; a cell's points are those that ``clear_of`` puts in it.
    """
    if segments.shape[0] + circles.shape[0] > MAX_ITEMS:
        return np.full(1, NOTHING_PROVED), max(width, height, 1e-6), 1, 1
    side = max(width, height, 1e-6)
    cell = side / CELLS_PER_SIDE
    nx = max(1, int(np.ceil(width / cell)))
    ny = max(1, int(np.ceil(height / cell)))
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny))  # row-major: index j * nx + i
    px = gx0 + (ii.ravel() + 0.5) * cell
    py = gy0 + (jj.ravel() + 0.5) * cell
    margin = MARGIN_REL * (side + abs(gx0) + abs(gy0) + 1.0)
    bounds = nearest_item(px, py, segments, circles) - cell * np.sqrt(0.5) - margin
    return np.ascontiguousarray(bounds, dtype=np.float64), cell, nx, ny
