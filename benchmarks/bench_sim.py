"""Cost per cycle of the fused self-learning loop against world size and against batch size.

    .venv/bin/python benchmarks/bench_sim.py                 # both sweeps, plots into docs/
    .venv/bin/python benchmarks/bench_sim.py --quick --out /tmp/x   # smoke sizes

* world size: :func:`wisardq.bench.poly_world` (the peer world's layout, its 10 obstacles as
  regular polygons) with 10 to 10,004 segments; one robot, not recorded; ns per cycle.
* batch size: 1 to 1,024 peer-sized robots in the peer world (:func:`wisardq.bench.peer_world`),
  batched parallel rollout; ns per robot-cycle (wall time / (robots x cycles)).

Each point is the median of ``--repeats`` fresh runs (the bars are min-max), each after an untimed
warm-up. Writes ``bench_world_size.png``, ``bench_batch_size.png`` and ``bench_sim.json`` to --out.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from wisardq.bench import machine, peer_world, poly_world, rollout_rate

ROOT = Path(__file__).resolve().parent.parent
SEGMENTS = (10, 30, 100, 300, 1000, 3000, 10_000)
BATCHES = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024)


def ns(stat: Any) -> dict[str, float]:
    """A rate Stat as nanoseconds per (robot-)cycle: median and the range."""
    v = [1e9 / r for r in stat.values]
    return {"median": 1e9 / stat.median, "min": min(v), "max": max(v), "rate_median": stat.median}


def plot(path: Path, xs: list[int], pts: list[dict[str, float]], xlabel: str, ylabel: str, title: str) -> None:
    med = [p["median"] for p in pts]
    lo = [p["median"] - p["min"] for p in pts]
    hi = [p["max"] - p["median"] for p in pts]
    fig = Figure(figsize=(6.4, 4.0), dpi=110)
    ax = fig.subplots()
    ax.errorbar(xs, med, yerr=[lo, hi], marker="o", capsize=3)
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes (smoke test)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cycles", type=int, default=100_000, help="timed cycles per world-size point")
    ap.add_argument("--robot-cycles", type=int, default=400_000, help="timed robot-cycles per batch point")
    ap.add_argument("--out", type=Path, default=ROOT / "docs", help="folder for the PNGs and JSON (default docs/)")
    args = ap.parse_args()
    reps = 1 if args.quick else args.repeats
    cycles = 500 if args.quick else args.cycles
    robot_cycles = 2_000 if args.quick else args.robot_cycles
    segments = SEGMENTS[:3] if args.quick else SEGMENTS
    batches = BATCHES[:4] if args.quick else BATCHES
    args.out.mkdir(parents=True, exist_ok=True)

    res: dict[str, Any] = {"command": shlex.join(["python", "benchmarks/bench_sim.py", *sys.argv[1:]])}
    world_pts = []
    for n in segments:
        w = poly_world(n)
        p = ns(rollout_rate(w, 1, cycles, reps, record=False))
        p["segments"] = int(w.segments.shape[0])
        p["grid"] = list(w.index.shape)
        world_pts.append(p)
        print(f"segments {p['segments']:>6}  grid {p['grid']}  {p['median']:8.0f} ns/cycle "
              f"({p['min']:.0f}-{p['max']:.0f})  {p['rate_median']:,.0f} cycles/s", flush=True)  # fmt: skip
    world = peer_world()
    batch_pts = []
    for b in batches:
        c = max(50, robot_cycles // b)
        p = ns(rollout_rate(world, b, c, reps, record=False, warmup=200))
        p["batch"] = b
        p["cycles"] = c
        batch_pts.append(p)
        print(f"batch {b:>5}  x {c:>6} cycles  {p['median']:8.0f} ns/robot-cycle ({p['min']:.0f}-{p['max']:.0f})  "
              f"{p['rate_median']:,.0f} robot-cycles/s", flush=True)  # fmt: skip
    res["world_size"] = world_pts
    res["batch_size"] = batch_pts
    res["machine"] = machine()
    m = res["machine"]
    sub = f"{m['cores']} cores, numba {m['numba_threads']} threads ({m['numba_threading_layer']})"
    plot(args.out / "bench_world_size.png", [p["segments"] for p in world_pts], world_pts, "segments in the world",
         "ns per cycle (median, min-max)", f"Full self-learning cycle vs world size, one robot\n{sub}")  # fmt: skip
    title = f"Full self-learning cycle vs batch size, peer world\n{sub}"
    plot(args.out / "bench_batch_size.png", [p["batch"] for p in batch_pts], batch_pts, "robots in the batch",
         "ns per robot-cycle (median, min-max)", title)  # fmt: skip
    (args.out / "bench_sim.json").write_text(json.dumps(res, indent=1) + "\n")
    print(f"machine: {m['cpu']}, {sub}, load average {m['loadavg_1min']:.2f}")
    print(f"command: {res['command']}")
    print(f"wrote {args.out}/bench_world_size.png, bench_batch_size.png, bench_sim.json")


if __name__ == "__main__":
    main()
