"""The intrinsic reward against the reward table, held out (issue 16, item 1).

For ``nav`` and ``nav-ev3``, the table agent (the preset) and the intrinsic agent (the same preset
with ``reward: intrinsic``: no table, the robot's own signals, docs/rewards.md) learn from nothing
for CYCLES cycles on every built-in world their robot fits and on the generated worlds, over the
held-out seeds. The targets, on the last WINDOW cycles, per world:

* hit rate: the intrinsic agent's at most 2x the table agent's;
* coverage (the share of the world's free cells the robot's body visited in the whole run): at
  least the table agent's.

Seeds: ``NAV_REPORT_SEEDS``; the intrinsic weights were chosen on ``NAV_CALIBRATION_SEEDS`` in the
built-in worlds and the calibration worlds ``NAV_CALIBRATION_WORLD_SEEDS``
(benchmarks/intrinsic_calibration.py), none of which is reported here.

    .venv/bin/python benchmarks/intrinsic.py --out docs/learning --into docs/rewards.md README.md
        # writes intrinsic.json and intrinsic.md, and the 'intrinsic-summary' section of the files
    .venv/bin/python benchmarks/intrinsic.py --from-json docs/learning/intrinsic.json --into README.md
        # rewrites the summary from the raw data without running
"""

from __future__ import annotations

import argparse
import dataclasses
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

HIT_RATIO_TARGET = 2.0


def intrinsic_label(preset: str) -> str:
    return f"{preset} --reward intrinsic"


def compare(table: nav.Cell, mine: nav.Cell) -> dict[str, object]:
    """One world: both agents' means and whether each target holds."""
    th, ih = float(np.mean(table.hit_rate)), float(np.mean(mine.hit_rate))
    tc, ic = float(np.mean(table.coverage)), float(np.mean(mine.coverage))
    return {
        "world": table.world, "table_hit_rate": th, "intrinsic_hit_rate": ih,
        "table_forward_share": float(np.mean(table.forward_share)),
        "intrinsic_forward_share": float(np.mean(mine.forward_share)),
        "table_coverage": tc, "intrinsic_coverage": ic,
        "hits_ok": bool(ih <= HIT_RATIO_TARGET * th), "coverage_ok": bool(ic >= tc),
    }  # fmt: skip


def lines_for(preset: str, rows: list[dict[str, object]]) -> list[str]:
    out = [f"### {preset}: table against intrinsic", "",
           "| world | hit rate: table / intrinsic | within 2x | forward share: table / intrinsic | "
           "coverage: table / intrinsic | at least the table's |", "|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        out.append(
            f"| {r['world']} | {r['table_hit_rate']:.2%} / {r['intrinsic_hit_rate']:.2%} | "
            f"{'yes' if r['hits_ok'] else 'no'} | "
            f"{r['table_forward_share']:.1%} / {r['intrinsic_forward_share']:.1%} | "
            f"{r['table_coverage']:.2f} / {r['intrinsic_coverage']:.2f} | {'yes' if r['coverage_ok'] else 'no'} |"
        )
    mean = {k: float(np.mean([r[k] for r in rows])) for k in rows[0] if k.endswith(("rate", "share", "coverage"))}
    out.append(
        f"| **mean of {len(rows)} worlds** | {mean['table_hit_rate']:.2%} / {mean['intrinsic_hit_rate']:.2%} | "
        f"{sum(bool(r['hits_ok']) for r in rows)} of {len(rows)} | {mean['table_forward_share']:.1%} / "
        f"{mean['intrinsic_forward_share']:.1%} | {mean['table_coverage']:.2f} / {mean['intrinsic_coverage']:.2f} | "
        f"{sum(bool(r['coverage_ok']) for r in rows)} of {len(rows)} |"
    )
    return out


def summary(results: dict[str, list[dict[str, object]]]) -> list[str]:
    """One row per preset: worlds meeting each target and the means over all worlds."""
    out = ["| preset | worlds: hits within 2x the table's | worlds: coverage at least the table's | "
           "mean hit rate: table / intrinsic | mean forward share: table / intrinsic | "
           "mean coverage: table / intrinsic |", "|---|---|---|---|---|---|"]  # fmt: skip
    for p, rows in results.items():
        def mean(k: str, rows: list[dict[str, object]] = rows) -> float:
            return float(np.mean([float(r[k]) for r in rows]))  # type: ignore[arg-type]

        n = len(rows)
        out.append(
            f"| {p} | {sum(bool(r['hits_ok']) for r in rows)} of {n} | {sum(bool(r['coverage_ok']) for r in rows)} "
            f"of {n} | {mean('table_hit_rate'):.2%} / {mean('intrinsic_hit_rate'):.2%} | "
            f"{mean('table_forward_share'):.1%} / {mean('intrinsic_forward_share'):.1%} | "
            f"{mean('table_coverage'):.2f} / {mean('intrinsic_coverage'):.2f} |"
        )
    return out


def write_summary(results: dict[str, list[dict[str, object]]], files: list[Path], command: str) -> int:
    try:
        docsection.write_into(files, "intrinsic-summary", "\n".join(summary(results)) + "\n", command)
    except (OSError, UsageError) as e:
        print(f"--into: {e}", file=sys.stderr)
        return 2
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    nav.add_held_out_arguments(ap)
    ap.add_argument("--presets", default="nav,nav-ev3")
    ap.add_argument("--out", type=Path, help="write intrinsic.json and intrinsic.md here")
    ap.add_argument("--from-json", type=Path, help="do not run: take the comparison of an earlier intrinsic.json")
    ap.add_argument("--into", type=Path, nargs="+", default=[],
                    help="rewrite the generated section 'intrinsic-summary' of these Markdown files")  # fmt: skip
    args = ap.parse_args(argv)
    command = "python benchmarks/intrinsic.py " + shlex.join(argv if argv is not None else sys.argv[1:])
    if args.from_json is not None:
        raw = json.loads(args.from_json.read_text())
        return write_summary(raw["comparison"], args.into, raw["command"])
    presets = [p for p in args.presets.split(",") if p]
    if any(p not in PRESETS for p in presets):
        print(f"--presets {args.presets!r}: expected names from {', '.join(PRESETS)}", file=sys.stderr)
        return 2
    seeds, world_seeds = nav.held_out_sets(args)
    generated = nav.generated_worlds(world_seeds)
    head = [f"command: {command.strip()}",
            f"seeds: {describe(seeds)} (held out; the weights were calibrated on {describe(NAV_CALIBRATION_SEEDS)})",
            f"generated worlds: seeds {describe(world_seeds)}; last {args.window} of {args.cycles} cycles"]  # fmt: skip
    print("\n".join(head), flush=True)
    t0 = time.perf_counter()
    cells: list[nav.Cell] = []
    results: dict[str, list[dict[str, object]]] = {}
    for p in presets:
        cfg = dataclasses.replace(PRESETS[p], reward="intrinsic")
        rows = []
        for w in nav.worlds_for(PRESETS[p].robot, generated):
            table = nav.evaluate(p, w, seeds, args.cycles, args.window)
            mine = nav.evaluate(p, w, seeds, args.cycles, args.window, config=cfg, label=intrinsic_label(p))
            cells += [table, mine]
            rows.append(compare(table, mine))
            print(json.dumps(rows[-1]), flush=True)
        results[p] = rows
    elapsed = time.perf_counter() - t0
    body = [*summary(results), ""]
    for p, rows in results.items():
        body += [*lines_for(p, rows), ""]
    print("\n".join(body) + f"({elapsed:.0f} s)")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        raw = {"command": command.strip(), "cycles": args.cycles, "window": args.window, "seeds": seeds,
               "world_seeds": world_seeds, "calibration_seeds": list(NAV_CALIBRATION_SEEDS),
               "comparison": results, "cells": [c.to_dict() for c in cells]}  # fmt: skip
        (args.out / "intrinsic.json").write_text(json.dumps(raw, indent=1) + "\n")
        md = ["# The intrinsic reward against the reward table", "",
              f"Generated by `{command.strip()}`; raw data: `intrinsic.json`. Mean over held-out seeds "
              f"{describe(seeds)}, last {args.window} of {args.cycles} cycles; "
              "coverage over the whole run. Targets: the intrinsic hit rate at most 2x the table's, its "
              "coverage at least the table's.", "", *body]  # fmt: skip
        (args.out / "intrinsic.md").write_text("\n".join(md))
    return write_summary(results, args.into, command.strip())


if __name__ == "__main__":
    sys.exit(main())
