"""Does the robot really learn? 2,000 cycles on every built-in world, many seeds (beyond the paper).

Learning shows as fewer hits late than early, while the robot still travels: in the last 500
cycles the hit rate must be below the first 500's, and at least half of the cycles must be
successful forward moves (a robot that only spins never hits). Both are judged on their 95 %
intervals over seeds: the mean drop in hit rate (first 500 minus last 500, per seed) must be
above 0, and the mean forward share at least 50 %.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from wisardq.experiments.common import Result, Row, band_row, mean_ci
from wisardq.loop.session import Run, resolve_world, simulate_batch
from wisardq.output import figures
from wisardq.robot import FORWARD

CYCLES = 2000
WINDOW = 500
WORLDS = (("env1", "sonar13"), ("env2", "sonar13"), ("ev3-arena", "ev3"))


def per_seed(runs: list[Run]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per seed: hit rate of the first and of the last ``WINDOW`` cycles, forward share of the last."""
    hits = np.stack([r.trace.hits for r in runs])
    fwd = np.stack([(r.trace.actions == FORWARD) & ~r.trace.hits for r in runs])
    return hits[:, :WINDOW].mean(axis=1), hits[:, -WINDOW:].mean(axis=1), fwd[:, -WINDOW:].mean(axis=1)


def rates(runs: list[Run]) -> tuple[float, float, float]:
    """Means over seeds of :func:`per_seed`."""
    first, last, fwd = per_seed(runs)
    return float(first.mean()), float(last.mean()), float(fwd.mean())


def run(seeds: list[int], out: Path) -> Result:
    rows: list[Row] = []
    series = []
    for world, kind in WORLDS:
        runs = simulate_batch(resolve_world(world), kind, CYCLES, seeds)
        first, last, fwd = (v * 100 for v in per_seed(runs))
        drop = first - last
        exp = f"{world} ({kind}), {CYCLES} cycles"
        row = band_row(exp, f"drop in hit rate, first {WINDOW} -> last {WINDOW} (points)", "-", mean_ci(drop), drop,
                       "mean > 0", 0.0, None)  # fmt: skip
        rows.append(replace(row, ours=f"{row.ours} ({first.mean():.1f} % -> {last.mean():.1f} %)"))
        rows.append(band_row(exp, f"forward share, last {WINDOW}", "-", mean_ci(fwd), fwd, "mean >= 50 %", 50.0, None,
                             unit=" %"))  # fmt: skip
        hits = np.stack([r.trace.hits for r in runs]).astype(float)
        series.append((world, hits.reshape(len(runs), -1, 100).mean(axis=(0, 2)) * 100))
    title = f"Hit rate over {CYCLES} cycles, mean of {len(seeds)} seeds"
    x = np.arange(100, CYCLES + 1, 100)
    figures.curves(out / "learning.png", series, "hit rate per 100 cycles (%)", title, x=x)
    return Result("learning", f"Learning over {CYCLES} cycles (beyond the paper)", rows, ["learning.png"])
