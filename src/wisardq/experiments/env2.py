"""Environment 2 (seed paper §IV-B, Figures 12-13): 500 cycles starting from env1's knowledge.

The paper's robot, moved to a second environment, found 3 new states. Each seed's knowledge is
carried through a real knowledge file, as a user would carry it; the first ``KEEP_KNOWLEDGE``
files stay in ``out/knowledge`` (examples to load), the others are written to a temporary folder.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from wisardq import knowledge
from wisardq.experiments.common import Result, band_row, mean_curve_figure, median_ci, trace_figure
from wisardq.loop.session import Run, resolve_world, simulate_batch

CYCLES = 500
PAPER_NEW_STATES = 3
NEW_STATES_RANGE = (1, 8)
KEEP_KNOWLEDGE = 3


def run(seeds: list[int], out: Path, env1_runs: list[Run]) -> Result:
    kdir = out / "knowledge"
    kdir.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="wisardq-env1-") as tmp:
        files: list[str | Path | None] = []
        for i, r in enumerate(env1_runs):
            path = (kdir if i < KEEP_KNOWLEDGE else Path(tmp)) / f"env1-seed{r.seed}.json"
            knowledge.save(path, r.agent)
            files.append(path)
        runs = simulate_batch(resolve_world("env2"), "sonar13", CYCLES, seeds, preset_name="paper-sim",
                              knowledge_in=files)  # fmt: skip
    new = np.array([r.agent.n_states - r.states_before for r in runs])
    figures = [
        trace_figure(out, "env2_trace", runs[0], f"Traced path in environment 2 (seed {runs[0].seed})"),
        mean_curve_figure(out, "env2_states", runs, "states", "new states", "New states vs run cycles, environment 2"),
    ]
    lo, hi = NEW_STATES_RANGE
    rows = [
        band_row("env2 from env1 knowledge (Fig. 13)", "new states", str(PAPER_NEW_STATES), median_ci(new), new,
                 f"median in [{lo}, {hi}]", lo, hi, PAPER_NEW_STATES, "{:g}"),
    ]  # fmt: skip
    kept = ", ".join(f"[env1-seed{r.seed}.json](knowledge/env1-seed{r.seed}.json)" for r in env1_runs[:KEEP_KNOWLEDGE])
    notes = [f"env1 knowledge files kept as examples: {kept} (the others were temporary)."]
    return Result("env2", "Environment 2 (Figures 12-13)", rows, figures, notes)
