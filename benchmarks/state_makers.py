"""The state makers side by side on the patterns a simulated robot senses (a benchmark, not a test).

    .venv/bin/python benchmarks/state_makers.py --out docs/state-makers.json --into docs/state-makers.md
    .venv/bin/python benchmarks/state_makers.py --from-json docs/state-makers.json --into docs/state-makers.md

Streams: the sonar13 robot in env1 and env2 driving random actions (forward 60 %, spins 20 % each,
numpy seed = stream seed; start pose from ``SimRobot(seed=...)``), 20,000 readings per stream
(the learning benchmark's run length), encoded by Table 1 at paper-sim's threshold, seeds 0-4:
10 streams. Every maker of ``wisardq.wnn.state_makers`` learns every stream from scratch at
paper-sim's class cap (128) and at 32, where the cap binds, with the default options (leader
radius 2). Per maker and cap: states (mean,
min, max over the streams), cap events (mean), model bytes (mean, ``memory_bytes()``) and the
cost of one learn step in the compiled loop (``learn_many`` over a stream, median of
``--repeats`` runs per stream, then the median over streams), with its ratio to AutoWiSARD's at
the same cap, measured in the same process. The patterns are the robot's, not the agent's (no
Q-learning drives them): the figures compare the state makers, not the pairings.
"""

from __future__ import annotations

import argparse
import json
import shlex
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from harness.bench import machine

from wisardq.config.presets import SONAR_THRESHOLD_M
from wisardq.encoding import encode_sonar13
from wisardq.output import docsection
from wisardq.sim.robot import SimRobot
from wisardq.wnn.autowisard import AutoWiSARDConfig
from wisardq.wnn.state_makers import STATE_MAKERS, StateMakerOptions, make_state_maker

WORLDS = ("env1", "env2")
SEEDS = range(5)
READINGS = 20_000
CAPS = (32, 128)
FORWARD_SHARE = 0.6


def robot_stream(world: str, seed: int, n: int = READINGS) -> np.ndarray:
    """``n`` Table 1 patterns of the sonar13 robot in ``world`` driving random actions."""
    robot = SimRobot(world, "sonar13", seed=seed)
    spin = (1 - FORWARD_SHARE) / 2
    actions = np.random.default_rng(seed).choice(3, size=n, p=[FORWARD_SHARE, spin, spin])
    out = np.empty((n, 30), dtype=np.uint8)
    for i, a in enumerate(actions):
        out[i] = encode_sonar13(robot.sense().ranges, SONAR_THRESHOLD_M)
        robot.act(int(a))
    return out


def run_maker(name: str, cap: int, x: np.ndarray, repeats: int) -> dict[str, Any]:
    """One maker over one stream: what it made, and the median seconds of a fresh learn_many over it."""
    times = []
    maker: Any = None
    for _ in range(repeats):
        maker = make_state_maker(name, AutoWiSARDConfig(max_classes=cap), StateMakerOptions())
        t0 = time.perf_counter()
        maker.learn_many(x)
        times.append(time.perf_counter() - t0)
    return {
        "states": maker.n_classes,
        "cap_events": maker.cap_events,
        "bytes": maker.memory_bytes(),
        "seconds": statistics.median(times),
    }


def measure(repeats: int) -> dict[str, Any]:
    streams = {f"{w}/{s}": robot_stream(w, s) for w in WORLDS for s in SEEDS}
    for name in STATE_MAKERS:  # compile (or load) every kernel before timing
        run_maker(name, 8, streams[next(iter(streams))][:50], 1)
    rows = []
    for cap in CAPS:
        for name in STATE_MAKERS:
            runs = [run_maker(name, cap, x, repeats) for x in streams.values()]
            rows.append({
                "maker": name,
                "cap": cap,
                "states": [r["states"] for r in runs],
                "cap_events": [r["cap_events"] for r in runs],
                "bytes": [r["bytes"] for r in runs],
                "step_us": statistics.median(r["seconds"] / READINGS * 1e6 for r in runs),
            })  # fmt: skip
    distinct = [len(np.unique(x, axis=0)) for x in streams.values()]
    return {
        "streams": list(streams),
        "readings": READINGS,
        "distinct_patterns": distinct,
        "repeats": repeats,
        "machine": machine(),
        "rows": rows,
    }


def mean(v: list[int]) -> float:
    return sum(v) / len(v)


def markdown(raw: dict[str, Any]) -> str:
    d = raw["distinct_patterns"]
    lines = [
        f"{len(raw['streams'])} streams of {raw['readings']:,} readings (env1 and env2, seeds 0-4); "
        f"distinct patterns per stream: mean {mean(d):.1f}, min {min(d)}, max {max(d)}. "
        f"Step cost: median over streams of the median of {raw['repeats']} runs, on {raw['machine']['cpu']}.",
        "",
        "| maker | cap | states mean (min-max) | cap events mean | model bytes mean | µs per step | × AutoWiSARD |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    base = {r["cap"]: r["step_us"] for r in raw["rows"] if r["maker"] == "autowisard"}
    for r in raw["rows"]:
        s = r["states"]
        lines.append(
            f"| {r['maker']} | {r['cap']} | {mean(s):.1f} ({min(s)}-{max(s)}) | {mean(r['cap_events']):.1f} | "
            f"{mean(r['bytes']):,.0f} | {r['step_us']:.2f} | {r['step_us'] / base[r['cap']]:.2f} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", type=Path, help="write the raw JSON here")
    ap.add_argument("--from-json", type=Path, help="do not run: redraw from an earlier run's raw JSON")
    ap.add_argument("--into", type=Path, nargs="+", default=[], help="rewrite the 'state-makers' section of these")
    args = ap.parse_args()
    command = "benchmarks/state_makers.py " + shlex.join(sys.argv[1:])
    if args.from_json:
        raw = json.loads(args.from_json.read_text())
    else:
        raw = measure(args.repeats) | {"command": command}
        if args.out:
            args.out.write_text(json.dumps(raw, indent=1) + "\n")
    md = markdown(raw)
    if args.into:
        docsection.write_into(args.into, "state-makers", md, raw["command"])
    print(md, end="")
    print(f"# {raw['command']}")


if __name__ == "__main__":
    main()
