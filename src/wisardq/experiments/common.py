"""What the experiment modules share: results, per-seed statistics and mean/spread figures."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wisardq import plots
from wisardq.runner import Run


@dataclass(frozen=True)
class Row:
    """One line of the report table: the paper's figure next to ours."""

    experiment: str
    quantity: str
    paper: str
    ours: str
    target: str
    ok: bool


@dataclass
class Result:
    name: str
    title: str
    rows: list[Row]
    figures: list[str]
    notes: list[str] = field(default_factory=list)


def spread(values: np.ndarray | list[float], fmt: str = "{:.1f}") -> str:
    """'median m (min a - max b)' for a per-seed figure."""
    v = np.asarray(values, dtype=float)
    return f"median {fmt.format(np.median(v))} (min {fmt.format(v.min())}, max {fmt.format(v.max())})"


def mean_curve_figure(out: Path, name: str, runs: list[Run], what: str, ylabel: str, title: str) -> str:
    """Mean over seeds with the min-max band: states (``n_classes``) or cumulative hits."""
    if what == "states":
        ys = np.stack([r.trace.n_classes[1:] - r.states_before for r in runs])
    else:
        ys = np.stack([np.cumsum(r.trace.hits) for r in runs])
    fname = f"{name}.png"
    plots.curves(out / fname, [(f"mean over {len(runs)} seeds", ys.mean(axis=0))], ylabel, title,
                 band=(ys.min(axis=0), ys.max(axis=0)))  # fmt: skip
    return fname


def trace_figure(out: Path, name: str, run: Run, title: str) -> str:
    fname = f"{name}.png"
    plots.trace(out / fname, run.world, run.trace.poses, run.trace.hits, run.robot.radius_m, title)
    return fname


def patterns_figure(out: Path, name: str, run: Run, title: str) -> str:
    aw = run.agent.autowisard
    fname = f"{name}.png"
    plots.patterns(out / fname, [aw.mental_image(s) for s in range(aw.n_classes)], title)
    return fname
