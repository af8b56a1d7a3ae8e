"""Does the robot really learn? 2,000 cycles on every built-in world, 20 seeds (beyond the paper).

Learning shows as fewer hits late than early, while the robot still travels: in the last 500
cycles the hit rate must be below the first 500's, and at least half of the cycles must be
successful forward moves (a robot that only spins never hits).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq import plots
from wisardq.experiments.common import Result, Row
from wisardq.robot import FORWARD
from wisardq.runner import Run, resolve_world, simulate_batch

CYCLES = 2000
WINDOW = 500
WORLDS = (("env1", "sonar13"), ("env2", "sonar13"), ("ev3-arena", "ev3"))


def rates(runs: list[Run]) -> tuple[float, float, float]:
    hits = np.stack([r.trace.hits for r in runs])
    fwd = np.stack([(r.trace.actions == FORWARD) & ~r.trace.hits for r in runs])
    return float(hits[:, :WINDOW].mean()), float(hits[:, -WINDOW:].mean()), float(fwd[:, -WINDOW:].mean())


def run(seeds: list[int], out: Path) -> Result:
    rows, series = [], []
    for world, kind in WORLDS:
        runs = simulate_batch(resolve_world(world), kind, CYCLES, seeds)
        first, last, fwd = rates(runs)
        ok = last < first and fwd >= 0.5
        quantity = "hit rate first / last 500; forward share last 500"
        ours = f"{first:.1%} / {last:.1%}; {fwd:.1%}"
        rows.append(Row(f"{world} ({kind}), {CYCLES} cycles", quantity, "-", ours, "last < first, forward >= 50 %", ok))
        hits = np.stack([r.trace.hits for r in runs]).astype(float)
        series.append((world, hits.reshape(len(runs), -1, 100).mean(axis=(0, 2)) * 100))
    title = f"Hit rate over {CYCLES} cycles, mean of {len(seeds)} seeds"
    x = np.arange(100, CYCLES + 1, 100)
    plots.curves(out / "learning.png", series, "hit rate per 100 cycles (%)", title, x=x)
    return Result("learning", f"Learning over {CYCLES} cycles (beyond the paper)", rows, ["learning.png"])
