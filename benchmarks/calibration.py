"""Reproduce the calibration tables of docs/calibration.md (a study, not a test).

    .venv/bin/python benchmarks/calibration.py window      # AutoWiSARD window x training mode
    .venv/bin/python benchmarks/calibration.py threshold   # sonar threshold t x spin angle
    .venv/bin/python benchmarks/calibration.py ev3         # EV3 step x spin angle

Every row is over the calibration seeds of wisardq.experiments.seeds: 0..9 (paper figures) and
0..19 (2,000-cycle learning check). These chose the defaults; `wisardq reproduce` and the tests
judge them on other, held-out seeds.
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from wisardq import knowledge
from wisardq.config.presets import EncoderConfig, preset
from wisardq.encoding import PATTERN_BITS
from wisardq.experiments.seeds import CALIBRATION_LEARNING_SEEDS, CALIBRATION_SEEDS
from wisardq.loop.session import Run, resolve_world, simulate_batch
from wisardq.robot import FORWARD

SEEDS = list(CALIBRATION_SEEDS)
LEARN_SEEDS = list(CALIBRATION_LEARNING_SEEDS)
AW_KEYS = ("tuple_size", "w_min", "w_max", "theta", "partial")


def learning(runs: list[Run]) -> str:
    hits = np.stack([r.trace.hits for r in runs])
    fwd = np.stack([(r.trace.actions == FORWARD) & ~r.trace.hits for r in runs])
    return f"{hits[:, :500].mean():.1%} -> {hits[:, -500:].mean():.1%}, fwd {fwd[:, -500:].mean():.0%}"


def sonar_row(p: dict[str, Any], tmp: Path) -> str:
    base = preset("paper-sim")
    cfg = replace(base, autowisard=replace(base.autowisard, **{k: v for k, v in p.items() if k in AW_KEYS}))
    if "threshold" in p:
        cfg = replace(cfg, encoder=EncoderConfig("sonar13", p["threshold"]))
    rp = {k: v for k, v in p.items() if k in ("spin_deg", "step_m")}
    e1 = simulate_batch(resolve_world("env1"), "sonar13", 500, SEEDS, config=cfg, robot_params=rp)
    files: list[str | Path | None] = []
    for r in e1:
        files.append(tmp / f"k{r.seed}.json")
        knowledge.save(tmp / f"k{r.seed}.json", r.agent)
    e2 = simulate_batch(resolve_world("env2"), "sonar13", 500, SEEDS, knowledge_in=files, robot_params=rp)
    long = simulate_batch(resolve_world("env1"), "sonar13", 2000, LEARN_SEEDS, config=cfg, robot_params=rp)
    states = np.median([r.agent.n_states for r in e1])
    new = np.median([r.agent.n_states - r.states_before for r in e2])
    hit = np.mean([r.trace.hits.mean() for r in e1])
    return f"| {p} | {states:.1f} | {new:.1f} | {hit:.1%} | {learning(long)} |"


def ev3_row(p: dict[str, float]) -> str:
    a = resolve_world("ev3-arena")
    short = simulate_batch(a, "ev3", 250, SEEDS, robot_params=p)
    long = simulate_batch(a, "ev3", 2000, LEARN_SEEDS, robot_params=p)
    states = np.median([r.agent.n_states for r in short])
    hit = np.mean([r.trace.hits.mean() for r in short])
    return f"| {p} | {states:.1f} | {hit:.1%} | {learning(long)} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", choices=("window", "threshold", "ev3"))
    study = ap.parse_args().study
    if study == "ev3":
        print("| EV3 robot | states @250 (median) | hit rate @250 | hits first -> last 500 of 2000, forward |")
        print("|---|---|---|---|")
        for step, spin in itertools.product((0.03, 0.06), (15.0, 30.0, 45.0)):
            print(ev3_row({"step_m": step, "spin_deg": spin}), flush=True)
        return
    if study == "window":
        grid = [{"tuple_size": n, "w_min": lo, "w_max": hi, "partial": part}
                for n, lo, hi in ((3, 0.7, 0.9), (3, 0.7, 1.0), (2, 0.7, 0.87), (2, 0.8, 0.93))
                for part in (True, False)]  # fmt: skip
    else:
        grid = [{"threshold": t, "spin_deg": s} for t in (0.06, 0.08, 0.15, 0.3) for s in (15.0, 30.0)]
    print(f"| setting ({PATTERN_BITS} bits) | env1 states @500 | env2 new states | env1 hit rate | "
          "hits first -> last 500 of 2000, forward |")  # fmt: skip
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for p in grid:
            try:
                print(sonar_row(p, Path(tmp)), flush=True)
            except ValueError as e:
                print(f"| {p} | invalid: {e} | | | |")


if __name__ == "__main__":
    main()
