"""How the nav presets were chosen: candidates on the nav calibration seeds only (docs/calibration.md).

Each row changes one thing on the way from paper-sim (or paper-ev3) to nav (nav-ev3) and reports
the last 2,000 of 20,000 cycles, mean over ``NAV_CALIBRATION_SEEDS`` (100-119), on the built-in worlds and
on the generated calibration worlds ``NAV_CALIBRATION_WORLD_SEEDS`` (900-907). The held-out verdict is
benchmarks/learning.py's, on other seeds and on other generated worlds.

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

from wisardq.config.presets import NAV_EV3_REWARDS, NAV_REWARDS, PRESETS, AgentConfig, EncoderConfig
from wisardq.experiments.navigation import generated_worlds, last_window
from wisardq.experiments.seeds import NAV_CALIBRATION_SEEDS, NAV_CALIBRATION_WORLD_SEEDS, describe
from wisardq.loop.session import resolve_world, simulate_batch

CYCLES, WINDOW = 20_000, 2_000


def sonar_candidates() -> list[tuple[str, AgentConfig, dict[str, Any]]]:
    paper, nav = PRESETS["paper-sim"], PRESETS["nav"]
    sched = replace(paper.qlearning, epsilon_end=0.02, epsilon_cycles=10_000)
    fine = replace(nav.autowisard)
    big_q = replace(sched, max_states=fine.max_classes)
    hit_only = replace(NAV_REWARDS, spin_same=-0.1, spin_opposite=-0.3)
    round1 = replace(nav, qlearning=big_q)

    def ending(end: float) -> AgentConfig:
        return replace(nav, qlearning=replace(nav.qlearning, epsilon_end=end))

    return [
        ("paper-sim", paper, {}),
        ("+ epsilon 0.1 -> 0.02", replace(paper, qlearning=sched), {}),
        ("+ window 14/15, cap 512", replace(paper, qlearning=big_q, autowisard=fine), {}),
        ("+ 15° sonar cones", replace(paper, qlearning=big_q, autowisard=fine), {"beam_deg": 15.0}),
        ("+ hit -5 (spins -0.1/-0.3)", replace(paper, qlearning=big_q, autowisard=fine, rewards=hit_only),
         {"beam_deg": 15.0}),
        ("+ spins -0.3/-0.5 (nav, round 1)", round1, {"beam_deg": 15.0}),
        ("round 1 with exact rays", round1, {"beam_deg": 0.0}),
        ("round 1 with 30° cones", round1, {"beam_deg": 30.0}),
        ("round 1, gamma 0.95", replace(round1, qlearning=replace(big_q, gamma=0.95)), {"beam_deg": 15.0}),
        ("round 2: epsilon to 0.01", ending(0.01), {"beam_deg": 15.0}),
        ("round 2: epsilon to 0.005 (= nav)", nav, {"beam_deg": 15.0}),
        ("round 2: epsilon to 0.0025", ending(0.0025), {"beam_deg": 15.0}),
        ("round 2: epsilon to 0", ending(0.0), {"beam_deg": 15.0}),
        ("round 2: epsilon to 0.005, hit -8", replace(nav, rewards=replace(NAV_REWARDS, hit=-8.0)),
         {"beam_deg": 15.0}),
    ]


def ev3_candidates() -> list[tuple[str, AgentConfig, dict[str, Any]]]:
    paper, nav = PRESETS["paper-ev3"], PRESETS["nav-ev3"]
    sched = replace(paper.qlearning, epsilon_end=0.02, epsilon_cycles=10_000)
    round1 = replace(NAV_EV3_REWARDS, hit=-6.0)
    rows = [("paper-ev3", paper, {}), ("+ epsilon 0.2 -> 0.02", replace(paper, qlearning=sched), {})]
    for cm in (10.0, 15.0, 20.0, 30.0):
        rows.append((f"round 1: rewards -6/3/-0.3/-0.9, ultrasonic {cm:g} cm",
                     replace(nav, encoder=EncoderConfig("ev3", cm), rewards=round1), {}))  # fmt: skip
    for cm in (20.0, 25.0, 30.0, 40.0):
        same = " (= nav-ev3)" if cm == nav.encoder.threshold else ""
        rows.append((f"round 2: hit -10, ultrasonic {cm:g} cm{same}",
                     replace(nav, encoder=EncoderConfig("ev3", cm)), {}))  # fmt: skip
    rows.append(("round 2: nav-ev3 with epsilon to 0.005",
                 replace(nav, qlearning=replace(nav.qlearning, epsilon_end=0.005)), {}))  # fmt: skip
    rows.append(("round 2: nav-ev3 with same-side spin -0.5",
                 replace(nav, rewards=replace(NAV_EV3_REWARDS, spin_same=-0.5)), {}))  # fmt: skip
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, help="write nav_calibration.md here")
    args = ap.parse_args(argv)
    seeds = list(NAV_CALIBRATION_SEEDS)
    command = ("python benchmarks/nav_calibration.py " + shlex.join(argv if argv is not None else sys.argv[1:])).strip()
    generated = generated_worlds(NAV_CALIBRATION_WORLD_SEEDS)
    lines = [
        f"`{command}`: last {WINDOW:,} of {CYCLES:,} cycles, mean over calibration seeds {describe(seeds)}; "
        f"generated calibration worlds {describe(NAV_CALIBRATION_WORLD_SEEDS).split(' (')[0]} "
        f"({', '.join(w.name for w in generated)}), none of them reported. Round 1 chose on the built-in "
        "worlds only; round 2 added the generated calibration worlds, judged by their worst one (the most "
        "hits, the least forward).",
        "",
    ]  # fmt: skip
    for robot, names, candidates in (("sonar13", ("env1", "env2"), sonar_candidates()),
                                     ("ev3", ("ev3-arena", "env1", "env2"), ev3_candidates())):  # fmt: skip
        lines += [f"| {robot} candidate | " + " | ".join(f"{w} hits / forward" for w in names)
                  + " | generated: most hits / least forward |", "|---|" + "---|" * (len(names) + 1)]  # fmt: skip
        for label, cfg, body in candidates:
            cells = []
            for w in names:
                runs = simulate_batch(resolve_world(w), robot, CYCLES, seeds, config=cfg, robot_params=body)
                hits, fwd = last_window(runs, WINDOW)
                cells.append(f"{np.mean(hits):.2%} / {np.mean(fwd):.1%}")
            worst_hits, worst_fwd = 0.0, 1.0
            for world in generated:
                runs = simulate_batch(world, robot, CYCLES, seeds, config=cfg, robot_params=body)
                hits, fwd = last_window(runs, WINDOW)
                worst_hits, worst_fwd = max(worst_hits, float(np.mean(hits))), min(worst_fwd, float(np.mean(fwd)))
            cells.append(f"{worst_hits:.2%} / {worst_fwd:.1%}")
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
            print(lines[-1], flush=True)
        lines.append("")
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        title = "# nav calibration (calibration seeds and worlds)"
        (args.out / "nav_calibration.md").write_text(f"{title}\n\n{text}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
