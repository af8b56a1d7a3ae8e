"""Environment 1 (seed paper §IV-B, Figures 9-11): 500 cycles, sonar13, ``paper-sim`` preset.

The paper's robot discovered 17 states in its first 500 cycles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq.experiments.common import (
    Result,
    Row,
    band_row,
    mean_ci,
    mean_curve_figure,
    median_ci,
    patterns_figure,
    seed_range,
    trace_figure,
)
from wisardq.loop.session import Run, resolve_world, simulate_batch

CYCLES = 500
PAPER_STATES = 17
STATES_RANGE = (12, 25)


def simulate(seeds: list[int]) -> list[Run]:
    return simulate_batch(resolve_world("env1"), "sonar13", CYCLES, seeds, preset_name="paper-sim")


def run(seeds: list[int], out: Path, runs: list[Run] | None = None) -> Result:
    runs = runs or simulate(seeds)
    states = np.array([r.agent.n_states for r in runs])
    hit_rate = np.array([r.trace.hits.mean() * 100 for r in runs])
    figures = [
        trace_figure(out, "env1_trace", runs[0], f"Traced path in environment 1 (seed {runs[0].seed})"),
        mean_curve_figure(out, "env1_states", runs, "states", "states", "States vs run cycles, environment 1"),
        patterns_figure(out, "env1_patterns", runs[0], f"States invented in environment 1 (seed {runs[0].seed})"),
        mean_curve_figure(out, "env1_hits", runs, "hits", "cumulative hits", "Hits vs run cycles, environment 1"),
    ]
    rate = mean_ci(hit_rate)
    rows = [
        band_row("env1, 500 cycles (Fig. 11)", "states discovered", str(PAPER_STATES), median_ci(states), states,
                 f"median in [{STATES_RANGE[0]}, {STATES_RANGE[1]}]", *STATES_RANGE, PAPER_STATES, "{:g}"),
        Row("env1, 500 cycles", "hit rate", "not reported", rate.text(unit=" %"), "-", None,
            "no paper figure", seed_range(hit_rate, unit=" %"), rate),
    ]  # fmt: skip
    return Result("env1", "Environment 1 (Figures 9-11)", rows, figures)
