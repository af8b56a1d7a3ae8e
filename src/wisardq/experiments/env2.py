"""Environment 2 (seed paper §IV-B, Figures 12-13): 500 cycles starting from env1's knowledge.

The paper's robot, moved to a second environment, found 3 new states. Each seed's knowledge is
carried through a real knowledge file, as a user would carry it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wisardq import knowledge
from wisardq.experiments.common import Result, Row, mean_curve_figure, spread, trace_figure
from wisardq.runner import Run, resolve_world, simulate_batch

CYCLES = 500
PAPER_NEW_STATES = 3
NEW_STATES_RANGE = (1, 8)


def run(seeds: list[int], out: Path, env1_runs: list[Run]) -> Result:
    kdir = out / "knowledge"
    kdir.mkdir(exist_ok=True)
    files: list[str | Path | None] = []
    for r in env1_runs:
        path = kdir / f"env1-seed{r.seed}.json"
        knowledge.save(path, r.agent)
        files.append(path)
    runs = simulate_batch(resolve_world("env2"), "sonar13", CYCLES, seeds, preset_name="paper-sim", knowledge_in=files)
    new = np.array([r.agent.n_states - r.states_before for r in runs])
    med = float(np.median(new))
    figures = [
        trace_figure(out, "env2_trace", runs[0], f"Traced path in environment 2 (seed {runs[0].seed})"),
        mean_curve_figure(out, "env2_states", runs, "states", "new states", "New states vs run cycles, environment 2"),
    ]
    rows = [
        Row("env2 from env1 knowledge (Fig. 13)", "new states", str(PAPER_NEW_STATES), spread(new, "{:.0f}"),
            f"median in [{NEW_STATES_RANGE[0]}, {NEW_STATES_RANGE[1]}]",
            NEW_STATES_RANGE[0] <= med <= NEW_STATES_RANGE[1]),
    ]  # fmt: skip
    return Result("env2", "Environment 2 (Figures 12-13)", rows, figures)
