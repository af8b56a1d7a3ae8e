"""A uniform-grid spatial index over segments and circles, stored as CSR arrays.

The index is six arrays in one :class:`GridIndex`, passed as one argument to every compiled kernel
(DESIGN §3; numba types it as a named tuple of arrays)::

    segments   (M, 4) float64   x0, y0, x1, y1
    circles    (C, 3) float64   cx, cy, r (solid discs)
    meta       (8,)   float64   gx0, gy0, cell, nx, ny   (grid origin, cell size in metres, cell counts),
                                then the clearance map's cell size, nx and ny (same origin)
    cell_start (nx*ny + 1,) int64   items of cell c are cell_items[cell_start[c]:cell_start[c+1]]
    cell_items (K,)   int64    item k < M is segments[k], item k >= M is circles[k - M]
    clear      (its nx * ny,) float64  the clearance map (:mod:`wisardq.sim.clearance`): per cell
                                of its finer grid, a lower bound of the distance from its points to
                                the nearest item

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

from wisardq.sim.clearance import clearance_map

TARGET_ITEMS_PER_CELL = 2.0
MAX_CELLS = 1 << 20
# Grid cells are grown by MARGIN_REL * (extent + 1) metres when items are registered: far above
# double rounding (~1e-16 relative), far below any geometry that matters.
MARGIN_REL = 1e-9


class GridIndex(NamedTuple):
    """The index arrays, one argument of the kernels of :mod:`wisardq.sim.geometry` (fields read where used)."""

    segments: np.ndarray
    circles: np.ndarray
    meta: np.ndarray
    cell_start: np.ndarray
    cell_items: np.ndarray
    clear: np.ndarray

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


# Registration runs once per world, in numpy: no kernel to compile on a cold start (issue 17: the
# compiled version was 0.7 s of a 7 s first run), the same floating-point expressions as the
# clipping test had, so the same cells. Candidate (item, cell) pairs go in chunks of at most
# PAIRS_PER_CHUNK, so a long diagonal wall over a fine grid cannot exhaust memory.
PAIRS_PER_CHUNK = 1 << 22


def cell_span(origin: float, cell: float, n: int, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and last cell (clamped to [0, n-1]) along one axis covering [lo, hi], per item."""
    a = np.minimum(np.maximum(np.floor((lo - origin) / cell), 0.0), n - 1.0)
    b = np.minimum(np.maximum(np.floor((hi - origin) / cell), 0.0), n - 1.0)
    return a.astype(np.int64), b.astype(np.int64)


def segments_touch_boxes(seg: np.ndarray, bx0: np.ndarray, by0: np.ndarray, bx1: np.ndarray,
                         by1: np.ndarray) -> np.ndarray:  # fmt: skip
    """Does segment row r meet the closed box r? Liang-Barsky clipping, one pair per row."""
    x0, y0, x1, y1 = seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3]
    dx = x1 - x0
    dy = y1 - y0
    t0 = np.zeros(len(seg))
    t1 = np.ones(len(seg))
    ok = np.ones(len(seg), dtype=bool)
    for p, q in ((-dx, x0 - bx0), (dx, bx1 - x0), (-dy, y0 - by0), (dy, by1 - y0)):
        zero = p == 0.0
        ok &= ~(zero & (q < 0.0))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # as the scalar division did
            r = q / np.where(zero, 1.0, p)
        entering = ~zero & (p < 0.0)
        leaving = ~zero & (p > 0.0)
        ok &= ~(entering & (r > t1))
        t0 = np.where(entering, np.maximum(t0, r), t0)
        ok &= ~(leaving & (r < t0))
        t1 = np.where(leaving, np.minimum(t1, r), t1)
    return ok


def discs_touch_boxes(circ: np.ndarray, bx0: np.ndarray, by0: np.ndarray, bx1: np.ndarray,
                      by1: np.ndarray) -> np.ndarray:  # fmt: skip
    cx, cy, r = circ[:, 0], circ[:, 1], circ[:, 2]
    qx = np.minimum(np.maximum(cx, bx0), bx1) - cx
    qy = np.minimum(np.maximum(cy, by0), by1) - cy
    return qx * qx + qy * qy <= r * r


def memberships(
    segments: np.ndarray, circles: np.ndarray, meta: np.ndarray, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """(cell, item) of every item's touch of a cell (grown by ``margin``), sorted by cell, then item."""
    gx0, gy0, cell = float(meta[0]), float(meta[1]), float(meta[2])
    nx, ny = int(meta[3]), int(meta[4])
    m = segments.shape[0]
    lox = np.concatenate([np.minimum(segments[:, 0], segments[:, 2]), circles[:, 0] - circles[:, 2]])
    hix = np.concatenate([np.maximum(segments[:, 0], segments[:, 2]), circles[:, 0] + circles[:, 2]])
    loy = np.concatenate([np.minimum(segments[:, 1], segments[:, 3]), circles[:, 1] - circles[:, 2]])
    hiy = np.concatenate([np.maximum(segments[:, 1], segments[:, 3]), circles[:, 1] + circles[:, 2]])
    i0, i1 = cell_span(gx0, cell, nx, lox - margin, hix + margin)
    j0, j1 = cell_span(gy0, cell, ny, loy - margin, hiy + margin)
    ni = i1 - i0 + 1
    pairs = ni * (j1 - j0 + 1)
    cells_out, items_out = [], []
    k = 0
    n_items = len(pairs)
    while k < n_items:
        end = k + max(1, int(np.searchsorted(np.cumsum(pairs[k:]), PAIRS_PER_CHUNK, side="right")))
        items = np.repeat(np.arange(k, end), pairs[k:end])
        first = np.repeat(np.cumsum(pairs[k:end]) - pairs[k:end], pairs[k:end])
        off = np.arange(len(items)) - first
        jj = j0[items] + off // ni[items]
        ii = i0[items] + off % ni[items]
        by0 = gy0 + jj * cell - margin
        by1 = gy0 + (jj + 1) * cell + margin
        bx0 = gx0 + ii * cell - margin
        bx1 = gx0 + (ii + 1) * cell + margin
        touch = np.empty(len(items), dtype=bool)
        is_seg = items < m
        s = is_seg.nonzero()[0]
        touch[s] = segments_touch_boxes(segments[items[s]], bx0[s], by0[s], bx1[s], by1[s])
        c = (~is_seg).nonzero()[0]
        touch[c] = discs_touch_boxes(circles[items[c] - m], bx0[c], by0[c], bx1[c], by1[c])
        cells_out.append((jj * nx + ii)[touch])
        items_out.append(items[touch])
        k = end
    cells = np.concatenate(cells_out) if cells_out else np.zeros(0, dtype=np.int64)
    items = np.concatenate(items_out) if items_out else np.zeros(0, dtype=np.int64)
    order = np.argsort(cells, kind="stable")  # pairs come item by item: a stable sort keeps items ascending
    return cells[order], items[order]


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
    clear, clear_cell, clear_nx, clear_ny = clearance_map(segs, circs, lox, loy, nx * cell, ny * cell)
    meta = np.array([lox, loy, cell, float(nx), float(ny), clear_cell, float(clear_nx), float(clear_ny)],
                    dtype=np.float64)  # fmt: skip
    cells, items = memberships(segs, circs, meta, margin)
    cell_start = np.zeros(nx * ny + 1, dtype=np.int64)
    np.cumsum(np.bincount(cells, minlength=nx * ny), out=cell_start[1:])
    return GridIndex(segs, circs, meta, cell_start, np.ascontiguousarray(items, dtype=np.int64), clear)
