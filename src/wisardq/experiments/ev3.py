"""The EV3 robot (seed paper §V-VI, Figures 15-18): 250 cycles in ``ev3-arena``, ``paper-ev3``.

The paper's physical robot classified 6 states and hit obstacles 16 times in 250 cycles (6.4 %).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq.experiments.common import Result, Row, mean_curve_figure, patterns_figure, spread, trace_figure
from wisardq.runner import resolve_world, simulate_batch

CYCLES = 250
PAPER_STATES = 6
PAPER_HITS = 16
STATES_RANGE = (4, 10)
MAX_HIT_RATE = 0.064


def run(seeds: list[int], out: Path) -> Result:
    runs = simulate_batch(resolve_world("ev3-arena"), "ev3", CYCLES, seeds, preset_name="paper-ev3")
    states = np.array([r.agent.n_states for r in runs])
    hits = np.array([r.trace.hits.sum() for r in runs])
    rate = hits / CYCLES
    med = float(np.median(states))
    figures = [
        trace_figure(out, "ev3_trace", runs[0], f"EV3 in the arena (seed {runs[0].seed})"),
        mean_curve_figure(out, "ev3_states", runs, "states", "states", "States vs run cycles, EV3 (Figure 17)"),
        mean_curve_figure(out, "ev3_hits", runs, "hits", "cumulative hits", "Hits vs run cycles, EV3 (Figure 18)"),
        patterns_figure(out, "ev3_patterns", runs[0], f"States invented by the EV3 (seed {runs[0].seed})"),
    ]
    rows = [
        Row("ev3, 250 cycles (Fig. 17)", "states classified", str(PAPER_STATES), spread(states, "{:.0f}"),
            f"median in [{STATES_RANGE[0]}, {STATES_RANGE[1]}]", STATES_RANGE[0] <= med <= STATES_RANGE[1]),
        Row("ev3, 250 cycles (Fig. 18)", "hits", f"{PAPER_HITS} (6.4 %)",
            f"{spread(hits, '{:.0f}')}; mean rate {rate.mean():.1%}", "mean hit rate <= 6.4 %",
            bool(rate.mean() <= MAX_HIT_RATE)),
    ]  # fmt: skip
    return Result("ev3", "The EV3 robot (Figures 15-18)", rows, figures)
