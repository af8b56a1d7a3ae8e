"""How the nav presets were chosen: candidates on the nav calibration seeds only (docs/calibration.md).

Each row changes one thing on the way from paper-sim (or paper-ev3) to nav (nav-ev3) and reports
the last 2,000 of 20,000 cycles, mean over ``NAV_CALIBRATION_SEEDS`` (100-119). The held-out
verdict is benchmarks/learning.py's, on other seeds and on generated worlds.

    .venv/bin/python benchmarks/nav_calibration.py [--out docs/learning]
"""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from wisardq.experiments.navigation import last_window
from wisardq.experiments.seeds import NAV_CALIBRATION_SEEDS, describe
from wisardq.presets import NAV_EV3_REWARDS, NAV_REWARDS, PRESETS, AgentConfig, EncoderConfig
from wisardq.runner import resolve_world, simulate_batch

CYCLES, WINDOW = 20_000, 2_000


def sonar_candidates() -> list[tuple[str, AgentConfig, dict[str, Any]]]:
    paper, nav = PRESETS["paper-sim"], PRESETS["nav"]
    sched = replace(paper.qlearning, epsilon_end=0.02, epsilon_cycles=10_000)
    fine = replace(nav.autowisard)
    big_q = replace(sched, max_states=fine.max_classes)
    hit_only = replace(NAV_REWARDS, spin_same=-0.1, spin_opposite=-0.3)
    return [
        ("paper-sim", paper, {}),
        ("+ epsilon 0.1 -> 0.02", replace(paper, qlearning=sched), {}),
        ("+ window 14/15, cap 512", replace(paper, qlearning=big_q, autowisard=fine), {}),
        ("+ 15° sonar cones", replace(paper, qlearning=big_q, autowisard=fine), {"beam_deg": 15.0}),
        ("+ hit -5 (spins -0.1/-0.3)", replace(paper, qlearning=big_q, autowisard=fine, rewards=hit_only),
         {"beam_deg": 15.0}),
        ("+ spins -0.3/-0.5 (= nav)", nav, {"beam_deg": 15.0}),
        ("nav with exact rays", nav, {"beam_deg": 0.0}),
        ("nav with 30° cones", nav, {"beam_deg": 30.0}),
        ("nav, gamma 0.95", replace(nav, qlearning=replace(nav.qlearning, gamma=0.95)), {"beam_deg": 15.0}),
    ]


def ev3_candidates() -> list[tuple[str, AgentConfig, dict[str, Any]]]:
    paper, nav = PRESETS["paper-ev3"], PRESETS["nav-ev3"]
    sched = replace(paper.qlearning, epsilon_end=0.02, epsilon_cycles=10_000)
    rows = [("paper-ev3", paper, {}), ("+ epsilon 0.2 -> 0.02", replace(paper, qlearning=sched), {})]
    for cm in (10.0, 15.0, 20.0, 30.0):
        rows.append((f"+ rewards -6/3/-0.3/-0.9, ultrasonic {cm:g} cm",
                     replace(nav, encoder=EncoderConfig("ev3", cm), rewards=NAV_EV3_REWARDS), {}))  # fmt: skip
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="write nav_calibration.md here")
    args = ap.parse_args(argv)
    seeds = list(NAV_CALIBRATION_SEEDS)
    command = ("python benchmarks/nav_calibration.py " + shlex.join(argv if argv is not None else sys.argv[1:])).strip()
    lines = [f"`{command}`: last {WINDOW:,} of {CYCLES:,} cycles, mean over calibration seeds {describe(seeds)}.", ""]
    for robot, worlds, candidates in (("sonar13", ("env1", "env2"), sonar_candidates()),
                                      ("ev3", ("ev3-arena", "env1", "env2"), ev3_candidates())):  # fmt: skip
        lines += [f"| {robot} candidate | " + " | ".join(f"{w} hits / forward" for w in worlds) + " |",
                  "|---|" + "---|" * len(worlds)]  # fmt: skip
        for label, cfg, body in candidates:
            cells = []
            for w in worlds:
                runs = simulate_batch(resolve_world(w), robot, CYCLES, seeds, config=cfg, robot_params=body)
                hits, fwd = last_window(runs, WINDOW)
                cells.append(f"{np.mean(hits):.2%} / {np.mean(fwd):.1%}")
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
            print(lines[-1], flush=True)
        lines.append("")
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "nav_calibration.md").write_text("# nav calibration (calibration seeds)\n\n" + text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
