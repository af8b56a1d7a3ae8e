"""A run's figures, counted as it goes: memory that does not grow with the run's length (issue 15).

:class:`RunTally` takes the per-cycle record one chunk at a time and keeps only what
``metrics.json`` and the figures need: counts (hits, forward moves, events, winning scores), the
coverage grid's visited cells, the curves at :func:`curve_points` (at most
:data:`MAX_CURVE_POINTS` cycles, always including the last), the path at :data:`MAX_PATH_POINTS`
evenly spaced rows and at most :data:`MAX_HIT_POINTS` hit positions. Chunking never changes what
it holds: a run tallied in one piece or in any chunks gives the same arrays (tested), so the
metrics of a 500-cycle run are those of its whole trace, and a checkpoint can save a tally and
resume it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from wisardq.robot import FORWARD
from wisardq.sim.world import World, coverage_cells

COVERAGE_CELL_M = 0.25  # the coverage figure's cells
MAX_CURVE_POINTS = 100_000
MAX_PATH_POINTS = 100_001  # rows of the trace figure's path: every row of a 100,000-cycle run
MAX_HIT_POINTS = 100_000  # hit marks on the trace figure: every k-th hit, k a power of 2


def curve_points(cycles: int) -> np.ndarray:
    """Cycle indices (1-based) at which curves are stored."""
    if cycles <= MAX_CURVE_POINTS:
        return np.arange(1, cycles + 1)
    return np.unique(np.linspace(1, cycles, MAX_CURVE_POINTS).round().astype(np.int64))


def path_rows(cycles: int) -> np.ndarray:
    """Rows (0 = before the first cycle) of the path drawn on the trace figure."""
    if cycles + 1 <= MAX_PATH_POINTS:
        return np.arange(cycles + 1)
    return np.unique(np.linspace(0, cycles, MAX_PATH_POINTS).round().astype(np.int64))


@dataclass
class RunTally:
    """Everything metrics.json and the figures take from one robot's per-cycle record."""

    cycles: int
    free: np.ndarray  # (ny, nx) bool: the coverage grid's free cells (wisardq.sim.world.coverage_cells)
    cell_m: float
    done: np.ndarray  # (1,) cycles tallied so far (arrays only, so a checkpoint saves the tally as is)
    hits: np.ndarray  # (1,)
    forward: np.ndarray  # (1,) forward moves that were not hits
    events: np.ndarray  # (3,) learn steps per event code (created, trained, recognized)
    scores: np.ndarray  # (N + 1,) learn steps per winning score r (RAMs)
    visited: np.ndarray  # like free: cells the robot's centre entered
    states_curve: np.ndarray  # classes after each cycle of curve_points(cycles)
    hits_curve: np.ndarray  # cumulative hits at those cycles
    forward_curve: np.ndarray  # cumulative forward moves at those cycles
    path: np.ndarray  # (len(path_rows), 3) poses at path_rows(cycles)
    hit_xy: np.ndarray  # (MAX_HIT_POINTS, 2) positions of hits number 0, k, 2k, ... (first hit_kept rows)
    hit_meta: np.ndarray  # (2,) [hits kept, k]
    _at: np.ndarray = field(init=False, repr=False, compare=False)  # curve_points(cycles), computed once
    _rows: np.ndarray = field(init=False, repr=False, compare=False)  # path_rows(cycles)

    def __post_init__(self) -> None:
        self._at, self._rows = curve_points(self.cycles), path_rows(self.cycles)

    @classmethod
    def for_run(cls, cycles: int, world: World, radius_m: float, rams: int) -> RunTally:
        """The empty tally of a run; the coverage grid is allocated here, before the run, not after it."""
        return cls.empty(cycles, coverage_cells(world, COVERAGE_CELL_M, radius=radius_m), COVERAGE_CELL_M, rams)

    @classmethod
    def empty(cls, cycles: int, free: np.ndarray, cell_m: float, rams: int) -> RunTally:
        n_curve, n_path = curve_points(cycles).size, path_rows(cycles).size
        z = np.zeros
        i64 = np.int64
        return cls(cycles, free, cell_m, z(1, i64), z(1, i64), z(1, i64), z(3, i64), z(rams + 1, i64),
                   np.zeros_like(free), z(n_curve, i64), z(n_curve, i64), z(n_curve, i64), z((n_path, 3)),
                   z((MAX_HIT_POINTS, 2)), np.array([0, 1], i64))  # fmt: skip

    ARRAYS: ClassVar[tuple[str, ...]] = ("done", "hits", "forward", "events", "scores", "visited", "states_curve",
                                         "hits_curve", "forward_curve", "path", "hit_xy", "hit_meta")  # fmt: skip

    def arrays(self) -> dict[str, np.ndarray]:
        """The state of the tally (for a checkpoint)."""
        return {f: getattr(self, f) for f in self.ARRAYS}

    def add(
        self,
        events: np.ndarray,
        n_classes: np.ndarray,
        actions: np.ndarray,
        hits: np.ndarray,
        poses: np.ndarray,
        scores: np.ndarray,
    ) -> None:
        """Tally the next n cycles: actions/hits have n rows, the others n + 1 (row 0 = the row before them).

        Row 0 is counted only for the first chunk of the run (later chunks repeat the previous row).
        """
        n = actions.shape[0]
        done = int(self.done[0])
        if done + n > self.cycles:
            raise ValueError(f"{done} + {n} cycles is more than the run's {self.cycles}")
        first = 0 if done == 0 else 1
        rows = slice(first, n + 1)  # rows done + first .. done + n of the run
        ev = events[rows]
        self.events += np.bincount(ev[ev >= 0], minlength=3)[:3]
        sc = scores[rows]
        self.scores += np.bincount(np.clip(sc[sc >= 0], 0, self.scores.size - 1), minlength=self.scores.size)
        ny, nx = self.free.shape
        xy = poses[rows, :2]
        i = np.clip((xy[:, 0] // self.cell_m).astype(np.int64), 0, nx - 1)
        j = np.clip((xy[:, 1] // self.cell_m).astype(np.int64), 0, ny - 1)
        self.visited[j, i] = True
        fwd = (actions == FORWARD) & ~hits
        cum_hits = int(self.hits[0]) + np.cumsum(hits, dtype=np.int64)
        cum_fwd = int(self.forward[0]) + np.cumsum(fwd, dtype=np.int64)
        at = self._at
        k = np.arange(np.searchsorted(at, done, "right"), np.searchsorted(at, done + n, "right"))  # in these cycles
        local = at[k] - done  # 1..n: row of n_classes, and cycle at[k] is index local - 1 of hits
        self.states_curve[k] = n_classes[local]
        self.hits_curve[k] = cum_hits[local - 1]
        self.forward_curve[k] = cum_fwd[local - 1]
        pr = self._rows
        p = np.arange(np.searchsorted(pr, done + first, "left"), np.searchsorted(pr, done + n, "right"))
        self.path[p] = poses[pr[p] - done]
        self._add_hits(poses[1 : n + 1][hits], int(self.hits[0]))
        self.hits[0] = cum_hits[-1] if n else self.hits[0]
        self.forward[0] = cum_fwd[-1] if n else self.forward[0]
        self.done[0] = done + n

    def _add_hits(self, xy: np.ndarray, before: int) -> None:
        """Keep hit number h (counted over the run) when h % k == 0; k doubles whenever the marks would overflow."""
        kept, k = int(self.hit_meta[0]), int(self.hit_meta[1])
        number = before + np.arange(xy.shape[0])
        while True:
            new = xy[number % k == 0]
            if kept + new.shape[0] <= MAX_HIT_POINTS:
                break
            k *= 2  # keep every other mark of those kept so far (their numbers were multiples of k / 2)
            old = self.hit_xy[:kept][np.arange(kept) % 2 == 0]
            self.hit_xy[old.shape[0] : kept] = 0.0  # unused rows are zero, so any chunking gives the same arrays
            kept = old.shape[0]
            self.hit_xy[:kept] = old
        self.hit_xy[kept : kept + new.shape[0]] = new[:, :2]
        self.hit_meta[:] = (kept + new.shape[0], k)

    # -- what metrics.json and the figures read ------------------------------------------------
    @property
    def coverage(self) -> float:
        """Fraction of the free cells whose area the robot's centre entered."""
        n_free = int(self.free.sum())
        return float((self.visited & self.free).sum() / n_free) if n_free else 0.0

    @property
    def hit_points(self) -> np.ndarray:
        return self.hit_xy[: int(self.hit_meta[0])]

    def restore(self, saved: dict[str, np.ndarray]) -> None:
        """Take the state of a tally saved by :meth:`arrays` (shapes and types must match this run's)."""
        for f in self.ARRAYS:
            mine, theirs = getattr(self, f), saved[f]
            if theirs.shape != mine.shape or theirs.dtype != mine.dtype:
                raise ValueError(f"{f}: expected shape {mine.shape} of {mine.dtype}, got {theirs.shape} {theirs.dtype}")
            mine[...] = theirs

