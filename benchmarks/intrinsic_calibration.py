"""How the intrinsic reward's weights were chosen (issue 16): candidates on calibration seeds and worlds only.

Each candidate is ``nav`` (or ``nav-ev3``) with ``reward: intrinsic`` and some weights
(wisardq.rl.intrinsic.IntrinsicConfig); it learns from nothing for CYCLES cycles on the built-in
worlds and the calibration worlds ``NAV_CALIBRATION_WORLD_SEEDS`` over ``NAV_CALIBRATION_SEEDS``,
and is judged on the last WINDOW cycles against the table agent in the same runs: the hit rate
(at most 2x the table's) and the coverage (at least the table's), per world. None of these seeds or
worlds is reported by benchmarks/intrinsic.py.

    .venv/bin/python benchmarks/intrinsic_calibration.py --out docs/learning   # intrinsic_calibration.md/.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shlex
import sys
from pathlib import Path

import numpy as np

from wisardq.config.presets import PRESETS
from wisardq.experiments import navigation as nav
from wisardq.experiments.seeds import NAV_CALIBRATION_SEEDS, NAV_CALIBRATION_WORLD_SEEDS, describe

# Candidates; {} is the preset's own intrinsic weights (the choice: the most worlds meeting both
# targets). nav-ev3 first had block 2.0; the first run of this script chose block 5.0 for it.
CANDIDATES: dict[str, list[dict[str, float]]] = {
    "nav": [{}, {"novelty": 0.0}, {"novelty": 1.0}, {"decay": 0.999}, {"decay": 1.0}, {"cell_m": 0.15},
            {"block": 2.0}, {"block": 10.0}],
    "nav-ev3": [{}, {"novelty": 0.0}, {"novelty": 1.0}, {"cell_m": 0.17, "decay": 0.999}, {"block": 2.0},
                {"decay": 0.9999}],
}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cycles", type=int, default=20_000)
    ap.add_argument("--window", type=int, default=2_000)
    ap.add_argument("--presets", default="nav,nav-ev3")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    command = "python benchmarks/intrinsic_calibration.py " + shlex.join(argv if argv is not None else sys.argv[1:])
    seeds = list(NAV_CALIBRATION_SEEDS)
    generated = nav.generated_worlds(list(NAV_CALIBRATION_WORLD_SEEDS))
    lines = [f"Calibration seeds {describe(seeds)}; worlds: built-in and generated "
             f"{describe(NAV_CALIBRATION_WORLD_SEEDS)}; last {args.window} of {args.cycles} cycles. Per candidate: "
             "worlds within 2x the table's hit rate, worlds with at least the table's coverage, mean hit rate, "
             "forward share and coverage.", ""]  # fmt: skip
    raw: dict[str, object] = {"command": command.strip(), "seeds": seeds, "results": {}}
    for p in [x for x in args.presets.split(",") if x]:
        worlds = nav.worlds_for(PRESETS[p].robot, generated)
        tables = [nav.evaluate(p, w, seeds, args.cycles, args.window) for w in worlds]
        th = [np.mean(c.hit_rate) for c in tables]
        tc = [np.mean(c.coverage) for c in tables]
        lines += [f"### {p} (table: mean hit rate {np.mean(th):.2%}, forward "
                  f"{np.mean([np.mean(c.forward_share) for c in tables]):.1%}, coverage {np.mean(tc):.2f})", "",
                  "| intrinsic weights | hits within 2x | coverage at least the table's | hit rate | forward share | "
                  "coverage |", "|---|---|---|---|---|---|"]  # fmt: skip
        rows = []
        for change in CANDIDATES[p]:
            weights = dataclasses.replace(PRESETS[p].intrinsic, **change)
            cfg = dataclasses.replace(PRESETS[p], reward="intrinsic", intrinsic=weights)
            cells = [nav.evaluate(p, w, seeds, args.cycles, args.window, config=cfg) for w in worlds]
            ih = [np.mean(c.hit_rate) for c in cells]
            ic = [np.mean(c.coverage) for c in cells]
            row = {"change": change, "weights": weights.to_dict(),
                   "hits_ok": int(sum(i <= 2 * t for i, t in zip(ih, th, strict=True))),
                   "coverage_ok": int(sum(i >= t for i, t in zip(ic, tc, strict=True))),
                   "hit_rate": float(np.mean(ih)), "coverage": float(np.mean(ic)),
                   "forward_share": float(np.mean([np.mean(c.forward_share) for c in cells]))}  # fmt: skip
            rows.append(row)
            label = "the preset's: " + json.dumps(weights.to_dict()) if not change else json.dumps(change)
            lines.append(f"| {label} | {row['hits_ok']} of {len(worlds)} | {row['coverage_ok']} of {len(worlds)} | "
                         f"{row['hit_rate']:.2%} | {row['forward_share']:.1%} | {row['coverage']:.2f} |")  # fmt: skip
            print(lines[-1], flush=True)
        lines.append("")
        raw["results"][p] = rows  # type: ignore[index]
    print("\n".join(lines))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "intrinsic_calibration.json").write_text(json.dumps(raw, indent=1) + "\n")
        md = ["# Calibrating the intrinsic reward", "", f"Generated by `{command.strip()}`; raw data: "
              "`intrinsic_calibration.json`.", "", *lines]  # fmt: skip
        (args.out / "intrinsic_calibration.md").write_text("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
