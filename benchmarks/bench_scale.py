"""Scale, measured in one run (issue 17, item 4): cost per cycle against world size and robot count, and a sweep on Ray.

    .venv/bin/python benchmarks/bench_scale.py                       # docs/bench/scale.json + 2 plots
    .venv/bin/python benchmarks/bench_scale.py --quick --out /tmp/x  # smoke sizes
    .venv/bin/wisardq bench --render docs/bench/ --into docs/benchmarks.md   # its tables in the docs

* world size: :func:`harness.bench.poly_world` (the peer world's layout, its 10 obstacles as regular
  polygons) with 10 to 100,004 segments; one robot, not recorded; ns per cycle.
* robot count: 1 to 65,536 paper-sim robots in the peer world (:func:`harness.bench.peer_world`),
  batched parallel rollout, each point after :data:`WARMUP` untimed cycles; ns per robot-cycle and
  bytes of state per robot. Robots past
  :data:`DISTINCT` are copies of the first ones (same seeds, so the same paths): building 65,536
  learners one by one takes longer than running them, and a copy costs the same per cycle.
* sweep: the 1,000-run sweep of docs/sweeps.md (``bench-env1-1000.yaml``, 500 cycles each) run with the
  local backend and on a local Ray cluster of several worker processes on this machine, plus what
  limits a cluster: the driver's Ray tasks per second and the table writer's rows per second. From
  those, :func:`harness.scale_report.ray_estimate` gives runs/s for N machines.

Each point is the median of ``--repeats`` fresh runs (min-max beside it), each after an untimed warm-up.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import resource
import shlex
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from harness.bench import machine, make_arrays, peer_world, poly_world, rollout_rate
from matplotlib.figure import Figure

from wisardq.loop.rollout import AgentArrays

ROOT = Path(__file__).resolve().parent.parent
SEGMENTS = (10, 30, 100, 300, 1000, 3000, 10_000, 30_000, 100_000)
ROBOTS = (1, 4, 16, 64, 256, 1024, 4096, 16_384, 65_536)
DISTINCT = 4096
WARMUP = 500  # untimed cycles before each robot-count point
SWEEP_SPEC = ROOT / "src/wisardq/sweep/examples/bench-env1-1000.yaml"


def ns(stat: Any) -> dict[str, float]:
    """A rate Stat as nanoseconds per (robot-)cycle: median and range, and the rate."""
    v = [1e9 / r for r in stat.values]
    return {"median": 1e9 / stat.median, "min": min(v), "max": max(v), "rate_median": stat.median}


def tiled(world: Any, n: int, first_seed: int = 0) -> AgentArrays:
    """n robots: distinct learners up to DISTINCT, then copies of them (their arrays copied, not shared)."""
    base = make_arrays(world, min(n, DISTINCT), first_seed)
    if n <= DISTINCT:
        return base
    reps = -(-n // DISTINCT)
    return AgentArrays(**{k: np.ascontiguousarray(np.concatenate([v] * reps)[:n]) for k, v in base.__dict__.items()})


def robots_point(world: Any, n: int, cycles: int, repeats: int) -> dict[str, Any]:
    from wisardq.loop.rollout import run_batch

    rates = []
    for r in range(repeats):
        arrays = tiled(world, n, first_seed=r)
        # the same untimed warm-up for every count, so every point times learners at the same stage
        # (a fresh learner has few classes, and its step is cheaper than after WARMUP cycles)
        run_batch(world.index, arrays, WARMUP, record=False)
        t0 = time.perf_counter()
        run_batch(world.index, arrays, cycles, record=False)
        rates.append(n * cycles / (time.perf_counter() - t0))
    state = sum(v.nbytes for v in arrays.__dict__.values())
    med = statistics.median(rates)
    v = [1e9 / x for x in rates]
    rss_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"robots": n, "cycles": cycles, "median": 1e9 / med, "min": min(v), "max": max(v), "rate_median": med,
            "bytes_per_robot": state // n, "peak_rss_mib": rss_mib}  # fmt: skip


def sweep_part(quick: bool, workers: list[int]) -> dict[str, Any]:
    """The 1,000-run sweep locally and on local Ray clusters; the driver's and the table writer's limits."""
    import ray

    from wisardq.sweep.driver import run_sweep
    from wisardq.sweep.spec import load_spec
    from wisardq.sweep.table import TableWriter, read_table, schema

    spec = load_spec(SWEEP_SPEC)
    runs = len(spec.runs())
    out: dict[str, Any] = {"spec": str(SWEEP_SPEC.relative_to(ROOT)), "runs": runs, "cycles": spec.cycles}
    with tempfile.TemporaryDirectory(prefix="wisardq-scale-") as tmp:
        t = Path(tmp)
        run_sweep(spec, out=t / "warm.parquet", progress=False, overwrite=True)  # compiles; not timed
        res = run_sweep(spec, out=t / "local.parquet", progress=False, overwrite=True)
        out["local"] = {"wall_s": res.wall_s, "runs_per_s": runs / res.wall_s, "chunks": res.chunks}
        rows = read_table(t / "local.parquet").to_pylist()
        # the table writer alone: the same rows again, in chunks of the sweep's size
        chunk = max(1, runs // res.chunks)
        from wisardq.sweep.execute import METRIC_COLUMNS

        w = TableWriter(t / "rewrite.parquet", "parquet", schema(spec.params, METRIC_COLUMNS), "x" * 16, overwrite=True)
        rows = [{**r, "sweep": "x" * 16} for r in rows]
        t0 = time.perf_counter()
        for i in range(0, len(rows), chunk):
            w.write(rows[i : i + chunk])
        write_s = time.perf_counter() - t0
        out["writer"] = {"rows_per_s": len(rows) / write_s, "chunk_rows": chunk, "s_per_chunk": write_s / res.chunks}
        out["ray"] = []
        for n in workers:
            ray.init(num_cpus=n, include_dashboard=False, log_to_driver=False, configure_logging=False)
            try:
                # driver limit: no-op tasks per second through this driver
                noop = ray.remote(num_cpus=1)(lambda: None)
                ray.get([noop.remote() for _ in range(20)])
                k = 50 if quick else 400
                t0 = time.perf_counter()
                ray.get([noop.remote() for _ in range(k)])
                tasks_per_s = k / (time.perf_counter() - t0)
                run_sweep(spec, out=t / f"rwarm{n}.parquet", backend="ray", progress=False, overwrite=True)
                r = run_sweep(spec, out=t / f"ray{n}.parquet", backend="ray", progress=False, overwrite=True)
            finally:
                ray.shutdown()
            got = len(read_table(t / f"ray{n}.parquet"))
            out["ray"].append({"workers": n, "wall_s": r.wall_s, "runs_per_s": runs / r.wall_s, "chunks": r.chunks,
                               "rows": got, "noop_tasks_per_s": tasks_per_s})  # fmt: skip
    return out


def plot(path: Path, xs: list[int], pts: list[dict[str, Any]], xlabel: str, ylabel: str, title: str) -> None:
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
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cycles", type=int, default=50_000, help="timed cycles per world-size point")
    ap.add_argument("--robot-cycles", type=int, default=400_000, help="timed robot-cycles per robot-count point")
    ap.add_argument("--no-ray", action="store_true", help="skip the sweep part")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "bench", help="folder (default docs/bench/)")
    args = ap.parse_args()
    reps = 1 if args.quick else args.repeats
    cycles = 500 if args.quick else args.cycles
    robot_cycles = 2_000 if args.quick else args.robot_cycles
    segments = SEGMENTS[:3] if args.quick else SEGMENTS
    robots = ROBOTS[:3] if args.quick else ROBOTS
    args.out.mkdir(parents=True, exist_ok=True)
    res: dict[str, Any] = {
        "command": shlex.join(["python", "benchmarks/bench_scale.py", *sys.argv[1:]]),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ"),
        "machine": machine(),
    }
    world_pts = []
    for n in segments:
        w = poly_world(n)
        p = ns(rollout_rate(w, 1, cycles, reps, record=False))
        p["segments"] = int(w.segments.shape[0])
        p["grid"] = [int(w.index.meta[3]), int(w.index.meta[4])]
        world_pts.append(p)
        print(f"segments {p['segments']:>7}  {p['median']:8.0f} ns/cycle  {p['rate_median']:,.0f} cycles/s", flush=True)
    world = peer_world()
    robot_pts = []
    for n in robots:
        p = robots_point(world, n, max(20, robot_cycles // n), reps)
        robot_pts.append(p)
        print(f"robots {n:>6}  {p['median']:8.0f} ns/robot-cycle  {p['bytes_per_robot']:,} B/robot  "
              f"peak RSS {p['peak_rss_mib']:,.0f} MiB", flush=True)  # fmt: skip
    res["world_size"] = world_pts
    res["robots"] = robot_pts
    if not args.no_ray:
        res["sweep"] = sweep_part(args.quick, [2] if args.quick else [2, 4])
        print(json.dumps(res["sweep"]), flush=True)
    res["machine"]["loadavg_1min_end"] = os.getloadavg()[0]
    m = res["machine"]
    sub = f"{m['cores']} cores, numba {m['numba_threads']} threads, load average {m['loadavg_1min']:.1f}-" \
          f"{m['loadavg_1min_end']:.1f}"  # fmt: skip
    plot(args.out / "scale_world.png", [p["segments"] for p in world_pts], world_pts, "segments in the world",
         "ns per cycle (median, min-max)", f"Whole self-learning cycle vs world size, one robot\n{sub}")  # fmt: skip
    title = f"Whole self-learning cycle vs robot count, peer world\n{sub}"
    plot(args.out / "scale_robots.png", [p["robots"] for p in robot_pts], robot_pts, "robots in the batch",
         "ns per robot-cycle (median, min-max)", title)  # fmt: skip
    (args.out / "scale.json").write_text(json.dumps(res, indent=1) + "\n")
    print(f"wrote {args.out}/scale.json, scale_world.png, scale_robots.png")


if __name__ == "__main__":
    main()
