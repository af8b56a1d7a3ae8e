"""The fused rollout of a robot file against its cycle-by-cycle run (issue 27): warm, in one process.

    python benchmarks/file_rollout_speed.py [--robot sonar13-fine] [--preset nav] [--cycles 20000] [--repeats 5]

Runs the same session both ways (loop/file_rollout.py and loop/stepwise.py give the same run bit for bit),
alternating which goes first, and prints the medians and their ratio as JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from wisardq.loop.session import Session, resolve_world
from wisardq.sim.robot_file import load_robot


def once(robot: str, preset: str, cycles: int, fused: bool) -> float:
    s = Session.start(resolve_world("env1"), "file", cycles, [0], preset_name=preset, robot_def=load_robot(robot))
    if not fused:
        s.arrays = s.file_sensors = None  # the session then runs cycle by cycle
    t = time.perf_counter()
    while not s.finished:
        s.advance(5000)
    return time.perf_counter() - t


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--robot", default="sonar13-fine")
    p.add_argument("--preset", default="nav")
    p.add_argument("--cycles", type=int, default=20_000)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    for fused in (True, False):  # compile first
        once(a.robot, a.preset, 200, fused)
    times: dict[str, list[float]] = {"fused_s": [], "stepwise_s": []}
    for r in range(a.repeats):
        for fused in (True, False) if r % 2 == 0 else (False, True):
            times["fused_s" if fused else "stepwise_s"].append(once(a.robot, a.preset, a.cycles, fused))
    med = {k: statistics.median(v) for k, v in times.items()}
    report = {"robot": a.robot, "preset": a.preset, "cycles": a.cycles, **{k: sorted(v) for k, v in times.items()},
              "stepwise_over_fused": med["stepwise_s"] / med["fused_s"]}  # fmt: skip
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
