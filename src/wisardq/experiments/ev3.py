"""The EV3 robot (seed paper §V-VI, Figures 15-18): 250 cycles in ``ev3-arena``, ``paper-ev3``.

The paper's physical robot classified 6 states and hit obstacles 16 times in 250 cycles (6.4 %).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq.experiments.common import (
    Result,
    band_row,
    mean_ci,
    mean_curve_figure,
    median_ci,
    patterns_figure,
    trace_figure,
)
from wisardq.loop.session import resolve_world, simulate_batch

CYCLES = 250
PAPER_STATES = 6
PAPER_HITS = 16
STATES_RANGE = (4, 10)
MAX_HIT_RATE = 0.064


def run(seeds: list[int], out: Path) -> Result:
    runs = simulate_batch(resolve_world("ev3-arena"), "ev3", CYCLES, seeds, preset_name="paper-ev3")
    states = np.array([r.agent.n_states for r in runs])
    hits = np.array([r.trace.hits.sum() for r in runs])
    rate = hits / CYCLES * 100
    figures = [
        trace_figure(out, "ev3_trace", runs[0], f"EV3 in the arena (seed {runs[0].seed})"),
        mean_curve_figure(out, "ev3_states", runs, "states", "states", "States vs run cycles, EV3 (Figure 17)"),
        mean_curve_figure(out, "ev3_hits", runs, "hits", "cumulative hits", "Hits vs run cycles, EV3 (Figure 18)"),
        patterns_figure(out, "ev3_patterns", runs[0], f"States invented by the EV3 (seed {runs[0].seed})"),
    ]
    lo, hi = STATES_RANGE
    max_pct = MAX_HIT_RATE * 100
    rows = [
        band_row("ev3, 250 cycles (Fig. 17)", "states classified", str(PAPER_STATES), median_ci(states), states,
                 f"median in [{lo}, {hi}]", lo, hi, PAPER_STATES, "{:g}"),
        band_row("ev3, 250 cycles (Fig. 18)", "hit rate", f"{PAPER_HITS} hits (6.4 %)", mean_ci(rate), rate,
                 f"mean <= {max_pct:.1f} %", None, max_pct, PAPER_HITS / CYCLES * 100, unit=" %"),
    ]  # fmt: skip
    med_hits = median_ci(hits)
    notes = [f"Hits in 250 cycles: {med_hits.text('{:g}')} (paper: {PAPER_HITS}), per seed {hits.min()}-{hits.max()}."]
    return Result("ev3", "The EV3 robot (Figures 15-18)", rows, figures, notes)
