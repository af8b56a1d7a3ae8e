"""Soak test: memory of long runs. Two benchmarks, not unit tests.

    .venv/bin/python benchmarks/soak.py run [--lengths 1000000,10000000] [--seed 0] [--write]
    .venv/bin/python benchmarks/soak.py fused [--cycles 10000000] [--world env1] [--robot sonar13]

``run`` (issue 15, item 3): ``wisardq run --cycles N`` as a child process for each length, its peak
resident memory (``wait4``'s ``ru_maxrss``) and wall time, and whether its ``knowledge.json`` is byte for
byte the knowledge of the same seed advanced by the fused kernel alone in 250,000-cycle chunks without
any record (so the streamed tally changes nothing that is learned). Target: the longest run's peak
within 1.25x of the shortest's and under 600 MiB. With ``--write`` the raw figures go to
docs/soak.json and the table to docs/soak.md. Exits 1 if a target is missed.

``fused``: one robot through the fused kernel without records; prints resident memory after warm-up
and at the end, the growth, the classes used against the cap, cap events and whether any Q-value is
NaN or infinite, and exits 1 if memory grew by 5 % or more, the cap was exceeded or a Q-value is not
finite.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import DEFAULT_PRESET, preset
from wisardq.loop.rollout import AgentArrays, run_batch
from wisardq.loop.session import DEFAULT_WORLD, Session, resolve_world
from wisardq.sim.robot import SimRobot

CHUNK = 250_000


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def fused(args: argparse.Namespace) -> int:
    world = resolve_world(args.world)
    agent = SelfLearningAgent(preset(DEFAULT_PRESET[args.robot]).with_seed(args.seed))
    robot = SimRobot(world, args.robot, seed=args.seed)
    arrays = AgentArrays.stack([agent], [robot])
    done, warm, start = 0, 0, time.perf_counter()
    samples = []
    while done < args.cycles:
        n = min(CHUNK, args.cycles - done)
        run_batch(world.index, arrays, n, record=False)
        done += n
        samples.append((done, rss_kib()))
        if warm == 0 and done >= min(1_000_000, args.cycles // 10):
            warm = samples[-1][1]
    elapsed = time.perf_counter() - start
    arrays.unstack([agent], [robot])
    end = samples[-1][1]
    growth = (end - warm) / warm
    cap = agent.config.autowisard.max_classes
    finite = bool(np.all(np.isfinite(agent.q.table)))
    print(f"command: {' '.join(sys.argv)}")
    print(f"cycles {done:,} in {elapsed:.1f} s ({done / elapsed:,.0f} cycles/s)")
    print(f"resident memory after warm-up {warm / 1024:.1f} MiB, at the end {end / 1024:.1f} MiB, growth {growth:+.2%}")
    print(f"classes {agent.n_states} of cap {cap}, cap events {agent.autowisard.cap_events:,}; Q finite: {finite}")
    ok = growth < 0.05 and agent.n_states <= cap and finite
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


def child_run(cycles: int, seed: int, out: Path) -> tuple[float, float]:
    """(peak resident MiB, wall s) of ``wisardq run --cycles N`` in a child process of its own."""
    cmd = [sys.executable, "-m", "wisardq", "run", "--cycles", str(cycles), "--seed", str(seed), "--out", str(out),
           "--quiet"]  # fmt: skip
    start = time.perf_counter()
    p = subprocess.Popen(cmd, env={**os.environ, "SDL_VIDEODRIVER": "dummy"})
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {p.returncode}")
    return usage.ru_maxrss / 1024, time.perf_counter() - start  # Linux: KiB


def fused_knowledge(cycles: int, seed: int) -> str:
    """knowledge.json of the same run (world, robot, seed, preset) by the fused kernel alone, unrecorded."""
    world = resolve_world(DEFAULT_WORLD["sonar13"])
    session = Session.start(world, "sonar13", cycles, [seed], streamed=True)  # its tally is left untouched
    done = 0
    while done < cycles:
        n = min(CHUNK, cycles - done)
        run_batch(world.index, session.arrays, n, record=False)
        done += n
    session.sync()
    return knowledge.dumps(knowledge.to_dict(session.agents[0], session.robot_runs[0].preset, {}))


def run(args: argparse.Namespace) -> int:
    lengths = [int(v) for v in args.lengths.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in lengths:
            out = Path(tmp) / f"run-{n}"
            rss, wall = child_run(n, args.seed, out)
            same = (out / "knowledge.json").read_text(encoding="utf-8") == fused_knowledge(n, args.seed)
            m = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
            rows.append({"cycles": n, "peak_rss_mib": round(rss, 1), "wall_s": round(wall, 1),
                         "knowledge_identical_to_fused": same, "states": m["states"], "hits": m["hits"]})  # fmt: skip
            print(f"{n:>12,} cycles: peak RSS {rss:7.1f} MiB, {wall:7.1f} s, knowledge.json == fused kernel's: {same}",
                  flush=True)  # fmt: skip
    ratio = rows[-1]["peak_rss_mib"] / rows[0]["peak_rss_mib"]
    ok = ratio <= 1.25 and rows[-1]["peak_rss_mib"] < 600 and all(r["knowledge_identical_to_fused"] for r in rows)
    command = "python benchmarks/soak.py " + " ".join(sys.argv[1:])
    result = {"command": command, "seed": args.seed, "world": DEFAULT_WORLD["sonar13"], "robot": "sonar13",
              "runs": rows, "peak_ratio_longest_to_shortest": round(ratio, 3), "target_ratio": 1.25,
              "target_peak_mib": 600, "ok": ok}  # fmt: skip
    print(f"peak RSS ratio {lengths[-1]:,} / {lengths[0]:,} cycles: {ratio:.3f} (target <= 1.25, and < 600 MiB)")
    print("OK" if ok else "FAILED")
    if args.write:
        docs = Path(__file__).resolve().parents[1] / "docs"
        (docs / "soak.json").write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
        lines = ["# Soak: peak memory of `wisardq run` by run length", "",
                 f"Generated by `{command}` (raw figures: soak.json). Each run is `wisardq run --cycles N "
                 f"--seed {args.seed}` (env1, sonar13) in a child process of its own; peak RSS is its `ru_maxrss`. "
                 "\"Same knowledge\" compares its knowledge.json byte for byte with the same seed advanced by the "
                 "fused kernel alone (250,000-cycle chunks, nothing recorded). Wall times are upper bounds: the "
                 "machine's 2 cores were shared with other jobs.", "",
                 "| cycles | peak RSS (MiB) | wall (s) | same knowledge | states | hits |", "|---|---|---|---|---|---|"]
        lines += [f"| {r['cycles']:,} | {r['peak_rss_mib']:.1f} | {r['wall_s']:.1f} | "
                  f"{'yes' if r['knowledge_identical_to_fused'] else 'NO'} | {r['states']} | {r['hits']:,} |"
                  for r in rows]  # fmt: skip
        lines += ["", f"Peak RSS of the longest run / the shortest: **{ratio:.3f}** (target <= 1.25; "
                      f"longest under 600 MiB: {'yes' if rows[-1]['peak_rss_mib'] < 600 else 'no'}). "
                      f"{'OK' if ok else 'FAILED'}.", ""]  # fmt: skip
        (docs / "soak.md").write_text("\n".join(lines), encoding="utf-8")
    return 0 if ok else 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="mode", required=True)
    r = sub.add_parser("run", help="peak memory of wisardq run by run length")
    r.add_argument("--lengths", default="1000000,10000000", help="comma-separated cycles, shortest first")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--write", action="store_true", help="write docs/soak.json and docs/soak.md")
    f = sub.add_parser("fused", help="memory of the fused kernel over one long run")
    f.add_argument("--cycles", type=int, default=10_000_000)
    f.add_argument("--world", default="env1")
    f.add_argument("--robot", default="sonar13", choices=("sonar13", "ev3"))
    f.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    return run(args) if args.mode == "run" else fused(args)


if __name__ == "__main__":
    sys.exit(main())
