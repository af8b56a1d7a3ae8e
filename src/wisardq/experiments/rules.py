"""How AutoWiSARD learned: how often each rule of Figure 6 fires, and what theta and partial learning change.

Two tables for ``REPORT.md`` (section "How AutoWiSARD learned"), both over held-out report seeds in
env1, from the trace of every learn step (:attr:`wisardq.loop.session.Trace.scores` and ``events``):

1. per preset (``paper-sim``, ``nav``) and run length: the share of learn steps that created,
   trained or recognised, the share of classes that absorbed more than one pattern, and the
   states; with a figure of the winning-score histograms and the learning window drawn on them;
2. the learning-control constant theta and partial learning on ``paper-sim``: states after 500
   cycles, the share of steps that trained, and the 2,000-cycle learning check (hit rate of the
   first and last 500 cycles, forward share of the last 500) - the table behind every claim about
   theta and partial learning in docs/autowisard.md.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from wisardq.config.presets import PRESETS
from wisardq.experiments import learning
from wisardq.experiments.common import Result
from wisardq.loop.session import Run, resolve_world, simulate_batch
from wisardq.output import plots
from wisardq.wnn.autowisard_kernels import CREATED, RECOGNIZED, TRAINED

WORLD = "env1"
LENGTHS = (500, 5_000)
PRESET_NAMES = ("paper-sim", "nav")
THETAS: tuple[float | None, ...] = (None, 40.0, 20.0, 10.0)
CHECK_CYCLES = learning.CYCLES
SHORT = 500  # the paper's run length (§IV-B): states and the trained share are read at this cycle


def event_shares(runs: list[Run], cycles: int | None = None) -> dict[int, float]:
    """Share of learn steps (all seeds pooled, first readings included) per event code, over the first
    ``cycles`` cycles (all when None)."""
    upto = None if cycles is None else cycles + 1
    ev = np.concatenate([r.trace.events[:upto][r.trace.events[:upto] >= 0] for r in runs])
    return {code: float(np.mean(ev == code)) for code in (CREATED, TRAINED, RECOGNIZED)}


def score_shares(runs: list[Run]) -> np.ndarray:
    """Pooled share of learn steps per winning score r = 0..N (steps with no class left out)."""
    n = runs[0].agent.autowisard.config.rams
    s = np.concatenate([r.trace.scores[r.trace.scores >= 0] for r in runs])
    return np.bincount(np.clip(s, 0, n), minlength=n + 1) / max(s.size, 1)


def multi_pattern_share(runs: list[Run]) -> float:
    """Share of all classes (pooled) that absorbed more than one pattern."""
    sizes = np.concatenate([r.agent.autowisard.counts[: r.agent.n_states] for r in runs])
    return float(np.mean(sizes > 1)) if sizes.size else 0.0


def run(seeds: list[int], out: Path) -> Result:
    world = resolve_world(WORLD)
    body = [
        f"Rules per preset, {WORLD}, {len(seeds)} held-out seeds pooled (share of learn steps):",
        "",
        "| preset | cycles | window W_min / W_max of N | created | trained | recognised | classes with > 1 pattern "
        "| states (median) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    panels = []
    for name in PRESET_NAMES:
        cfg = PRESETS[name].autowisard
        for cycles in LENGTHS:
            runs = simulate_batch(world, "sonar13", cycles, seeds, preset_name=name)
            e = event_shares(runs)
            states = np.median([r.agent.n_states for r in runs])
            body.append(
                f"| {name} | {cycles:,} | {cfg.w_min_count} / {cfg.w_max_count} of {cfg.rams} | {e[CREATED]:.2%} | "
                f"{e[TRAINED]:.2%} | {e[RECOGNIZED]:.2%} | {multi_pattern_share(runs):.1%} | {states:g} |"
            )
            if cycles == LENGTHS[-1]:
                panels.append((f"{name}, {cycles:,} cycles", score_shares(runs), cfg.w_min_count, cfg.w_max_count))
    fname = "autowisard_scores.png"
    plots.score_histograms(out / fname, panels, f"Winning scores in {WORLD} ({len(seeds)} seeds)")
    body += [
        "",
        f"Learning control (theta) and partial learning on paper-sim, {WORLD}, {len(seeds)} held-out seeds "
        f"(states after 500 cycles; the learning check over {CHECK_CYCLES:,} cycles):",
        "",
        "| theta | training | states @500 (median) | trained share @500 | hit rate first / last 500 "
        "| forward share last 500 | fewer hits late? |",
        "|---|---|---|---|---|---|---|",
    ]
    base = PRESETS["paper-sim"]
    for partial in (False, True):
        for theta in THETAS:
            variant = replace(base, autowisard=replace(base.autowisard, theta=theta, partial=partial))
            # One run per setting: its first 500 cycles are the 500-cycle run (the kernel is deterministic).
            runs = simulate_batch(world, "sonar13", CHECK_CYCLES, seeds, config=variant, preset_name="paper-sim")
            first, last, fwd = learning.rates(runs)
            states = np.median([r.trace.n_classes[SHORT] for r in runs])
            body.append(
                f"| {'none (always train)' if theta is None else f'{theta:g}'} | {'partial' if partial else 'full'} | "
                f"{states:g} | {event_shares(runs, SHORT)[TRAINED]:.2%} | {first:.1%} / {last:.1%} | {fwd:.1%} | "
                f"{'yes' if last < first else '**no**'} |"
            )
    notes = [
        "Table 1 codes every sonar twice, so one changed sonar usually changes two RAMs: at paper-sim's window "
        "(11 / 13 of 15) the best class answers it with 13 (recognised, the same state) and two changed sonars "
        "with 11 or less (a new class); a score of exactly 12, the only one that trains, is rare. AutoWiSARD then "
        "acts as a fixed-radius leader clusterer whose state count comes from creation alone.",
        "nav's window (14 / 15 of 15) makes every pattern that is not already known exactly a new state: a score "
        "of 14 or less creates, so on Table 1 patterns nav's AutoWiSARD never trains and is a table of exact "
        "patterns. Its better navigation comes from that resolution (no 'wall ahead' merged into 'free ahead'), "
        "not from refining classes; docs/calibration.md has the measurements.",
    ]
    return Result("autowisard", "How AutoWiSARD learned", [], [fname], notes, body)
