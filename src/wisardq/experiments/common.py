"""What the experiment modules share: results, per-seed statistics with intervals, figures.

Every figure of the report is a statistic over seeds (the median, or the mean where the paper's
figure is a rate) with a 95 % confidence interval:

* the median's interval is exact and distribution-free: order statistics x_(k) and x_(n+1-k), with
  the largest k for which P(Binomial(n, 1/2) < k) <= 2.5 %; coverage is at least 95 % (n >= 6);
* the mean's interval is a percentile bootstrap (10,000 resamples, numpy ``default_rng(13)``, so
  the report is reproducible bit for bit).

A row **holds** when the whole interval lies inside the target band (docs/calibration.md); the
reason also says where the paper's single-run value falls relative to our interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wisardq.loop.session import Run
from wisardq.output import figures

CONFIDENCE = 0.95
BOOTSTRAP_SEED = 13
BOOTSTRAP_RESAMPLES = 10_000


@dataclass(frozen=True)
class Estimate:
    """A statistic over seeds (``median`` or ``mean``) with its 95 % confidence interval."""

    stat: str
    value: float
    lo: float
    hi: float
    n: int
    method: str

    def text(self, fmt: str = "{:.1f}", unit: str = "") -> str:
        """'median 16 [15, 17]': the statistic and its interval."""
        f = fmt.format
        return f"{self.stat} {f(self.value)}{unit} [{f(self.lo)}, {f(self.hi)}]"


def median_ci(values: np.ndarray | list[float]) -> Estimate:
    """The median with its exact order-statistic interval (no resampling, no assumption on the shape)."""
    v = np.sort(np.asarray(values, dtype=float))
    n = len(v)
    alpha = (1 - CONFIDENCE) / 2
    k, below = 1, 0.0  # P(B < k) for B ~ Binomial(n, 1/2)
    while True:
        nxt = below + math.comb(n, k - 1) / 2**n
        if nxt > alpha:
            break
        k, below = k + 1, nxt
    k = max(k - 1, 1)  # the largest k with P(B < k) <= alpha (k = 1, the full range, when n < 6)
    coverage = 1 - 2 * sum(math.comb(n, i) for i in range(k)) / 2**n
    method = "order statistics" if coverage >= CONFIDENCE else f"order statistics (coverage {coverage:.0%})"
    return Estimate("median", float(np.median(v)), float(v[k - 1]), float(v[n - k]), n, method)


def mean_ci(values: np.ndarray | list[float]) -> Estimate:
    """The mean with a seeded percentile-bootstrap interval."""
    v = np.asarray(values, dtype=float)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    means = v[rng.integers(0, len(v), (BOOTSTRAP_RESAMPLES, len(v)))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - CONFIDENCE) / 2, (1 + CONFIDENCE) / 2])
    return Estimate("mean", float(v.mean()), float(lo), float(hi), len(v), "bootstrap")


@dataclass(frozen=True)
class Row:
    """One line of the report table: the paper's figure next to ours and whether it holds.

    ``ok`` is True when the figure holds (our interval inside the target band), False when it does
    not, None when there is nothing to hold (no paper figure and no target); ``reason`` says why.
    """

    experiment: str
    quantity: str
    paper: str
    ours: str
    target: str
    ok: bool | None
    reason: str = ""
    per_seed: str = ""
    estimate: Estimate | None = None

    @property
    def verdict(self) -> str:
        return "-" if self.ok is None else "holds" if self.ok else "does not hold"


@dataclass
class Result:
    """One experiment's rows, figures and notes: one section of ``REPORT.md``.

    A new section (e.g. a study of what AutoWiSARD learned) is one more ``Result``; ``rows`` may be
    empty, and ``notes`` are printed as bullets under the figures.
    """

    name: str
    title: str
    rows: list[Row]
    figures: list[str]
    notes: list[str] = field(default_factory=list)
    body: list[str] = field(default_factory=list)  # Markdown printed as it is, after the figures (tables)


def judge(est: Estimate, lo: float | None, hi: float | None, paper: float | None = None,
          fmt: str = "{:.1f}", unit: str = "") -> tuple[bool, str]:  # fmt: skip
    """(holds, reason): does the interval of ``est`` lie inside the band [lo, hi] (None: open)?"""
    f = fmt.format
    inside = (lo is None or est.lo >= lo) and (hi is None or est.hi <= hi)
    outside = (lo is not None and est.hi < lo) or (hi is not None and est.lo > hi)
    interval = f"[{f(est.lo)}, {f(est.hi)}]{unit}"
    if inside:
        reason = f"interval {interval} inside the target"
    elif outside:
        reason = f"interval {interval} outside the target"
    else:
        edge = f"below {f(lo)}" if lo is not None and est.lo < lo else f"above {f(hi)}"
        reason = f"interval {interval} reaches {edge}{unit}"
    if paper is not None:
        where = "inside" if est.lo <= paper <= est.hi else "above" if paper > est.hi else "below"
        reason += f"; the paper's {f(paper)}{unit} is {where} it"
    return inside, reason


def band_row(experiment: str, quantity: str, paper: str, est: Estimate, values: np.ndarray, target: str,
             lo: float | None, hi: float | None, paper_value: float | None = None,
             fmt: str = "{:.1f}", unit: str = "") -> Row:  # fmt: skip
    """A row whose figure holds when ``est``'s interval is inside [lo, hi]."""
    ok, reason = judge(est, lo, hi, paper_value, fmt, unit)
    return Row(experiment, quantity, paper, est.text(fmt, unit), target, ok, reason, seed_range(values, fmt, unit), est)


def seed_range(values: np.ndarray | list[float], fmt: str = "{:.1f}", unit: str = "") -> str:
    """'11 to 26': the smallest and largest per-seed value."""
    v = np.asarray(values, dtype=float)
    return f"{fmt.format(v.min())} to {fmt.format(v.max())}{unit}"


def mean_curve_figure(out: Path, name: str, runs: list[Run], what: str, ylabel: str, title: str) -> str:
    """Mean over seeds with the min-max band: states (``n_classes``) or cumulative hits."""
    if what == "states":
        ys = np.stack([r.trace.n_classes[1:] - r.states_before for r in runs])
    else:
        ys = np.stack([np.cumsum(r.trace.hits) for r in runs])
    fname = f"{name}.png"
    figures.curves(out / fname, [(f"mean over {len(runs)} seeds", ys.mean(axis=0))], ylabel, title,
                 band=(ys.min(axis=0), ys.max(axis=0)))  # fmt: skip
    return fname


def trace_figure(out: Path, name: str, run: Run, title: str) -> str:
    fname = f"{name}.png"
    figures.trace(out / fname, run.world, run.trace.poses, run.trace.hits, run.robot.radius_m, title)
    return fname


def patterns_figure(out: Path, name: str, run: Run, title: str) -> str:
    aw = run.agent.states
    fname = f"{name}.png"
    figures.patterns(out / fname, [aw.mental_image(s) for s in range(aw.n_classes)], title, run.robot.kind)
    return fname
