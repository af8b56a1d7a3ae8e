"""``wisardq run``: the main job - a robot that knows nothing learns to wander without hitting.

Writes a run folder with ``metrics.json``, ``knowledge.json`` and the paper's figures:
``trace.png`` (Figures 10, 12), ``states.png`` (11, 13, 17), ``hits.png`` (18), ``patterns.png`` (9).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from tqdm import tqdm

from wisardq import knowledge, metrics, plots
from wisardq.cliargs import positive_int, seed
from wisardq.presets import PRESETS, ROBOTS
from wisardq.runfolder import check_target, run_folder
from wisardq.runner import DEFAULT_CYCLES, Run, resolve_world, simulate


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "run",
        help="run the self-learning robot in a world and write its figures",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--world", default="env1", help="built-in world name or YAML path (default env1)")
    p.add_argument("--robot", choices=ROBOTS, default="sonar13", help="robot body and sensors (default sonar13)")
    p.add_argument("--preset", choices=sorted(PRESETS), help="learning preset (default: the robot's paper preset)")
    p.add_argument("--cycles", type=positive_int, help="cycles to run (default 500 for sonar13, 250 for ev3)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the whole run (default 0)")
    p.add_argument("--knowledge", metavar="FILE", help="start from a knowledge file learned before")
    p.add_argument("--out", metavar="DIR", help="run folder (default runs/WORLD-ROBOT-seedS)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.add_argument("--json", action="store_true", help="print metrics.json to stdout")
    p.set_defaults(func=run)


def write_run_folder(folder: Path, r: Run, m: dict[str, Any]) -> None:
    (folder / "metrics.json").write_text(json.dumps(m, indent=1) + "\n")
    knowledge.save(folder / "knowledge.json", r.agent)
    t = r.trace
    label = f"{m['world']}, {m['robot']}, seed {m['seed']}"
    plots.trace(folder / "trace.png", r.world, t.poses, t.hits, r.robot.radius_m, f"Traced path: {label}")
    x = metrics.curve_points(m["cycles"])
    plots.curves(folder / "states.png", [("states", m["states_curve"])], "states", f"States vs run cycles: {label}", x)
    plots.curves(folder / "hits.png", [("hits", m["hits_curve"])], "cumulative hits", f"Hits vs run cycles: {label}", x)
    aw = r.agent.autowisard
    plots.patterns(
        folder / "patterns.png",
        [aw.mental_image(s) for s in range(aw.n_classes)],
        f"The {aw.n_classes} states the robot invented ({label})",
    )


def summary(m: dict[str, Any], out: Path) -> str:
    rows = [
        ("world / robot / preset", f"{m['world']} / {m['robot']} / {m['preset']}"),
        ("cycles, seed", f"{m['cycles']}, {m['seed']}"),
        ("states (new this run)", f"{m['states']} ({m['new_states']})"),
        ("hits (rate)", f"{m['hits']} ({m['hit_rate']:.1%})"),
        ("forward moves (share)", f"{m['forward_moves']} ({m['forward_share']:.1%})"),
        ("distance, coverage", f"{m['distance_m']:.2f} m, {m['coverage']:.1%} of free cells"),
        ("events", ", ".join(f"{k} {v}" for k, v in m["events"].items())),
        ("run folder", str(out)),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def run(args: argparse.Namespace) -> int:
    world = resolve_world(args.world)
    cycles = args.cycles or DEFAULT_CYCLES[args.robot]
    out = Path(args.out or f"runs/{world.name}-{args.robot}-seed{args.seed}")
    check_target(out, args.overwrite)  # fail before the work, not after
    bar = tqdm(total=cycles, unit="cycle", disable=args.quiet or args.json, file=sys.stderr, leave=False)
    start = time.perf_counter()
    r = simulate(
        world,
        args.robot,
        cycles,
        args.seed,
        preset_name=args.preset,
        knowledge_in=args.knowledge,
        on_cycle=lambda i: bar.update(1) if (i + 1) % 50 == 0 or i + 1 == cycles else None,
    )
    elapsed = time.perf_counter() - start
    bar.close()
    m = metrics.compute(r, world_name=args.world, elapsed_s=elapsed)
    with run_folder(out, args.overwrite) as folder:
        write_run_folder(folder, r, m)
    if args.json:
        print(json.dumps(m, indent=1))
    elif not args.quiet:
        print(summary(m, out))
        print(f"figures: {out}/trace.png, states.png, hits.png, patterns.png")
    return 0
