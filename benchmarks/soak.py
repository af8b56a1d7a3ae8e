"""Soak test: 10 million cycles of one robot; memory stays flat, the class cap holds, Q stays finite.

    .venv/bin/python benchmarks/soak.py [--cycles 10000000] [--world env1] [--robot sonar13]

A benchmark, not a unit test: it prints resident memory after warm-up and at the end, the growth,
the classes used against the cap, cap events and whether any Q-value is NaN or infinite, and
exits 1 if memory grew by 5 % or more, the cap was exceeded or a Q-value is not finite.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from wisardq.agent import SelfLearningAgent
from wisardq.presets import DEFAULT_PRESET, preset
from wisardq.runner import resolve_world
from wisardq.sim.robot import SimRobot
from wisardq.sim.rollout import AgentArrays, run_batch

CHUNK = 250_000


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cycles", type=int, default=10_000_000)
    ap.add_argument("--world", default="env1")
    ap.add_argument("--robot", default="sonar13", choices=("sonar13", "ev3"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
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


if __name__ == "__main__":
    sys.exit(main())
