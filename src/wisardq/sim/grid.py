"""A uniform-grid spatial index over segments and circles, stored as CSR arrays.

The index is five arrays, passed as they are to every compiled kernel (DESIGN §3)::

    segments   (M, 4) float64   x0, y0, x1, y1
    circles    (C, 3) float64   cx, cy, r (solid discs)
    meta       (5,)   float64   gx0, gy0, cell, nx, ny   (grid origin, cell size in metres, cell counts)
    cell_start (nx*ny + 1,) int64   items of cell c are cell_items[cell_start[c]:cell_start[c+1]]
    cell_items (K,)   int64    item k < M is segments[k], item k >= M is circles[k - M]

Cell (i, j) covers ``[gx0 + i*cell, gx0 + (i+1)*cell) x [gy0 + j*cell, ...)`` and has index
``c = j*nx + i``. An item is listed in every cell it touches, cells grown by a tiny margin, so a
point of an item that rounding puts just across a cell border is still found: ray casting and
disc collision over the grid return exactly what brute force returns (tests/sim/test_grid.py).

Cell size (:func:`choose_cell_size`): ``sqrt(TARGET_ITEMS_PER_CELL * area / n_items)``, i.e. about
two items per cell if they were spread evenly, at least ``sqrt(area / MAX_CELLS)`` (memory bound)
and at most the larger side of the extent (one cell). A ray then visits a handful of cells and tests
a handful of items whatever the number of segments.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

TARGET_ITEMS_PER_CELL = 2.0
MAX_CELLS = 1 << 20
# Grid cells are grown by MARGIN_REL * (extent + 1) metres when items are registered: far above
# double rounding (~1e-16 relative), far below any geometry that matters.
MARGIN_REL = 1e-9


class GridIndex(NamedTuple):
    """The index arrays; unpack with ``*index`` into the kernels of :mod:`wisardq.sim.geometry`."""

    segments: np.ndarray
    circles: np.ndarray
    meta: np.ndarray
    cell_start: np.ndarray
    cell_items: np.ndarray

    @property
    def cell_size(self) -> float:
        return float(self.meta[2])

    @property
    def shape(self) -> tuple[int, int]:
        """(nx, ny): cells along x and along y."""
        return int(self.meta[3]), int(self.meta[4])


def choose_cell_size(width: float, height: float, n_items: int) -> float:
    """The cell size for an extent of ``width x height`` metres holding ``n_items`` items."""
    area = max(width * height, 1e-12)
    side = max(width, height, 1e-6)
    cell = math.sqrt(TARGET_ITEMS_PER_CELL * area / max(n_items, 1))
    cell = max(cell, math.sqrt(area / MAX_CELLS))
    return min(cell, side)


@njit(cache=True)
def cell_span(origin: float, cell: float, n: int, lo: float, hi: float) -> tuple[int, int]:
    """First and last cell (clamped to [0, n-1]) along one axis covering [lo, hi]."""
    a = np.floor((lo - origin) / cell)
    b = np.floor((hi - origin) / cell)
    a = min(max(a, 0.0), n - 1.0)
    b = min(max(b, 0.0), n - 1.0)
    return int(a), int(b)


@njit(cache=True)
def _segment_touches_box(
    x0: float, y0: float, x1: float, y1: float, bx0: float, by0: float, bx1: float, by1: float
) -> bool:
    """Does segment (x0,y0)-(x1,y1) meet the closed box? Liang-Barsky clipping."""
    dx = x1 - x0
    dy = y1 - y0
    t0 = 0.0
    t1 = 1.0
    for k in range(4):
        if k == 0:
            p = -dx
            q = x0 - bx0
        elif k == 1:
            p = dx
            q = bx1 - x0
        elif k == 2:
            p = -dy
            q = y0 - by0
        else:
            p = dy
            q = by1 - y0
        if p == 0.0:
            if q < 0.0:
                return False
        else:
            r = q / p
            if p < 0.0:
                if r > t1:
                    return False
                t0 = max(t0, r)
            else:
                if r < t0:
                    return False
                t1 = min(t1, r)
    return True


@njit(cache=True)
def _disc_touches_box(cx: float, cy: float, r: float, bx0: float, by0: float, bx1: float, by1: float) -> bool:
    qx = min(max(cx, bx0), bx1) - cx
    qy = min(max(cy, by0), by1) - cy
    return qx * qx + qy * qy <= r * r


@njit(cache=True)
def _register(
    segments: np.ndarray,
    circles: np.ndarray,
    meta: np.ndarray,
    margin: float,
    counts: np.ndarray,
    cell_items: np.ndarray,
    cursor: np.ndarray,
    fill: bool,
) -> None:
    """Count (fill=False) or write (fill=True) the cell memberships of every item, in item order."""
    gx0 = meta[0]
    gy0 = meta[1]
    cell = meta[2]
    nx = int(meta[3])
    ny = int(meta[4])
    m = segments.shape[0]
    for k in range(m + circles.shape[0]):
        if k < m:
            x0 = segments[k, 0]
            y0 = segments[k, 1]
            x1 = segments[k, 2]
            y1 = segments[k, 3]
            lox = min(x0, x1)
            hix = max(x0, x1)
            loy = min(y0, y1)
            hiy = max(y0, y1)
        else:
            cx = circles[k - m, 0]
            cy = circles[k - m, 1]
            cr = circles[k - m, 2]
            lox = cx - cr
            hix = cx + cr
            loy = cy - cr
            hiy = cy + cr
        i0, i1 = cell_span(gx0, cell, nx, lox - margin, hix + margin)
        j0, j1 = cell_span(gy0, cell, ny, loy - margin, hiy + margin)
        for j in range(j0, j1 + 1):
            by0 = gy0 + j * cell - margin
            by1 = gy0 + (j + 1) * cell + margin
            for i in range(i0, i1 + 1):
                bx0 = gx0 + i * cell - margin
                bx1 = gx0 + (i + 1) * cell + margin
                if k < m:
                    touches = _segment_touches_box(x0, y0, x1, y1, bx0, by0, bx1, by1)
                else:
                    touches = _disc_touches_box(cx, cy, cr, bx0, by0, bx1, by1)
                if touches:
                    c = j * nx + i
                    if fill:
                        cell_items[cursor[c]] = k
                        cursor[c] += 1
                    else:
                        counts[c] += 1


def build_grid(segments: np.ndarray, circles: np.ndarray, cell_size: float | None = None) -> GridIndex:
    """Build the index of ``segments`` (M, 4) and ``circles`` (C, 3).

    :param cell_size: metres; ``None`` chooses it from the extent and the item count (module doc).
    """
    segs = np.ascontiguousarray(segments, dtype=np.float64).reshape(-1, 4)
    circs = np.ascontiguousarray(circles, dtype=np.float64).reshape(-1, 3)
    xs = np.concatenate([segs[:, 0], segs[:, 2], circs[:, 0] - circs[:, 2], circs[:, 0] + circs[:, 2]])
    ys = np.concatenate([segs[:, 1], segs[:, 3], circs[:, 1] - circs[:, 2], circs[:, 1] + circs[:, 2]])
    if xs.size == 0:
        xs = ys = np.zeros(1)
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise ValueError("segments and circles must be finite")
    lox, hix, loy, hiy = float(xs.min()), float(xs.max()), float(ys.min()), float(ys.max())
    margin = MARGIN_REL * (max(hix - lox, hiy - loy) + 1.0)
    # Pad so that every item lies strictly inside the grid: rays entering the grid find them all.
    lox -= 2 * margin
    loy -= 2 * margin
    hix += 2 * margin
    hiy += 2 * margin
    w, h = hix - lox, hiy - loy
    cell = choose_cell_size(w, h, segs.shape[0] + circs.shape[0]) if cell_size is None else float(cell_size)
    if not cell > 0:
        raise ValueError(f"cell_size must be > 0, got {cell_size}")
    nx = max(1, math.ceil(w / cell))
    ny = max(1, math.ceil(h / cell))
    if nx * ny > 4 * MAX_CELLS:
        raise ValueError(f"cell_size {cell} gives {nx}x{ny} cells, more than {4 * MAX_CELLS}")
    meta = np.array([lox, loy, cell, float(nx), float(ny)], dtype=np.float64)
    counts = np.zeros(nx * ny, dtype=np.int64)
    dummy = np.zeros(0, dtype=np.int64)
    _register(segs, circs, meta, margin, counts, dummy, dummy, False)
    cell_start = np.zeros(nx * ny + 1, dtype=np.int64)
    np.cumsum(counts, out=cell_start[1:])
    cell_items = np.zeros(int(cell_start[-1]), dtype=np.int64)
    cursor = cell_start[:-1].copy()
    _register(segs, circs, meta, margin, counts, cell_items, cursor, True)
    return GridIndex(segs, circs, meta, cell_start, cell_items)
