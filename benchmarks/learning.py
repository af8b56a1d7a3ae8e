"""The learning benchmark: do the presets keep improving? (issue 13, item 4)

Every preset learns from nothing for CYCLES cycles on every built-in world its robot fits and on
generated worlds (``wisardq worlds generate``), over held-out seeds. It reports the last WINDOW
cycles: mean hit rate and forward share with 95 % intervals, and whether the ``nav`` target holds
(hit rate <= 1 %, forward share >= 85 %). The paper presets run beside them in the same table.

Seeds: runs use ``NAV_REPORT_SEEDS`` (held out); ``nav`` was calibrated on ``NAV_CALIBRATION_SEEDS``
in env1 and env2 (wisardq.experiments.seeds), and no constant was tuned on a generated world.

    .venv/bin/python benchmarks/learning.py                      # the full benchmark (a few minutes)
    .venv/bin/python benchmarks/learning.py --out docs/learning  # and write learning.json + learning.md
    .venv/bin/python benchmarks/learning.py --from-json docs/learning/learning.json --into README.md
                                                   # rewrite README's summary from the raw data
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from wisardq.config.presets import PRESETS
from wisardq.errors import UsageError
from wisardq.experiments import navigation as nav
from wisardq.experiments.seeds import NAV_CALIBRATION_SEEDS, describe
from wisardq.output import docsection

PRESET_ORDER = ("paper-sim", "nav", "paper-ev3", "nav-ev3")


def table(cells: list[nav.Cell], reactive: dict[str, tuple[float, float]]) -> list[str]:
    """One row per preset and world; ``reactive[robot/world]`` is the reactive rule's yardstick."""
    lines = [
        "| preset | world | hit rate, last window | forward share, last window | coverage | states | target | "
        "reactive rule: hits / forward |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in cells:
        h, f, cov = c.estimate("hit_rate"), c.estimate("forward_share"), c.estimate("coverage")
        ok = "meets" if c.meets_target else "misses"
        rh, rf = reactive[f"{PRESETS[c.preset].robot}/{c.world}"]
        lines.append(
            f"| {c.preset} | {c.world} | {h.text('{:.2%}')} | {f.text('{:.1%}')} | {cov.value:.2f} | "
            f"{np.mean(c.states):.0f} | {ok} | {rh:.2%} / {rf:.1%} |"
        )
    return lines


def summary(cells: list[nav.Cell]) -> list[str]:
    """Per preset: the mean over the generated worlds, and how many worlds meet the target."""
    lines = ["| preset | worlds meeting the target | generated worlds: mean hit rate | mean forward share |",
             "|---|---|---|---|"]  # fmt: skip
    for p in dict.fromkeys(c.preset for c in cells):
        mine = [c for c in cells if c.preset == p]
        gen = [c for c in mine if c.world.startswith("gen-")]
        met = sum(c.meets_target for c in mine)
        hit = np.mean([np.mean(c.hit_rate) for c in gen]) if gen else float("nan")
        fwd = np.mean([np.mean(c.forward_share) for c in gen]) if gen else float("nan")
        lines.append(f"| {p} | {met} of {len(mine)} | {hit:.2%} | {fwd:.1%} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    nav.add_held_out_arguments(ap)
    ap.add_argument("--presets", default=",".join(PRESET_ORDER))
    ap.add_argument("--out", type=Path, help="write learning.json and learning.md here")
    ap.add_argument("--from-json", type=Path, help="do not run: take the cells of an earlier run's learning.json")
    ap.add_argument("--into", type=Path, nargs="+", default=[],
                    help="rewrite the generated section 'learning-summary' of these Markdown files")  # fmt: skip
    args = ap.parse_args(argv)
    command = "python benchmarks/learning.py " + shlex.join(argv if argv is not None else sys.argv[1:])
    if args.from_json is not None:
        cells = [nav.Cell(**c) for c in json.loads(args.from_json.read_text())["cells"]]
        return write_summary(cells, args.into, command.strip())
    presets = [p for p in args.presets.split(",") if p]
    unknown = [p for p in presets if p not in PRESETS]
    if unknown:
        print(f"--presets: unknown {', '.join(unknown)}; expected names from {', '.join(PRESETS)}", file=sys.stderr)
        return 2
    seeds, world_seeds = nav.held_out_sets(args)
    print(f"command: {command.strip()}")
    print(f"seeds: {describe(seeds)} (held out; nav calibrated on {describe(NAV_CALIBRATION_SEEDS)})")
    print(f"generated worlds: seeds {describe(world_seeds)}, kinds {', '.join(nav.GENERATED_KINDS)} in turn")
    generated = nav.generated_worlds(world_seeds)
    cells: list[nav.Cell] = []
    reactive: dict[str, tuple[float, float]] = {}
    t0 = time.perf_counter()
    for p in presets:
        robot = PRESETS[p].robot
        for w in nav.worlds_for(robot, generated):
            cells.append(nav.evaluate(p, w, seeds, args.cycles, args.window))
            if f"{robot}/{w.name}" not in reactive:
                reactive[f"{robot}/{w.name}"] = nav.reactive_reference(robot, w, args.cycles, args.window)
    elapsed = time.perf_counter() - t0
    head = (
        f"Last {args.window} of {args.cycles} cycles, mean over {len(seeds)} held-out seeds [95 % bootstrap "
        f"interval]; target: hit rate <= {nav.HIT_TARGET:.0%}, forward share >= {nav.FORWARD_TARGET:.0%}."
    )
    note = ("The last column is a yardstick of each world, not a learner: the reactive rule of docs/COMPARISON.md "
            "(turn away while the way ahead is blocked, keep turning one way until clear; the paper's exact rays) "
            f"on the same robot, its last {args.window} of {args.cycles} cycles from the same start pose.")
    lines = [head, "", *summary(cells), "", *table(cells, reactive), "", note, "", f"({elapsed:.0f} s)"]
    print("\n".join(lines))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        raw = {"command": command.strip(), "cycles": args.cycles, "window": args.window, "seeds": seeds,
               "world_seeds": world_seeds, "calibration_seeds": list(NAV_CALIBRATION_SEEDS),
               "cells": [c.to_dict() for c in cells],
               "reactive": {k: {"hit_rate": h, "forward_share": f} for k, (h, f) in reactive.items()}}  # fmt: skip
        (args.out / "learning.json").write_text(json.dumps(raw, indent=1) + "\n")
        md = ["# Learning benchmark", "", f"Generated by `{command.strip()}`; raw data: `learning.json`.", "",
              *lines[:-1]]  # fmt: skip
        (args.out / "learning.md").write_text("\n".join(md) + "\n")
    return write_summary(cells, args.into, command.strip())


def write_summary(cells: list[nav.Cell], files: list[Path], command: str) -> int:
    """Write the summary table into the 'learning-summary' section of ``files``; 2 on a file without one."""
    try:
        docsection.write_into(files, "learning-summary", "\n".join(summary(cells)) + "\n", command)
    except (OSError, UsageError) as e:
        print(f"--into: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
