"""Does this checkout behave, bit for bit, and run as fast as another one? The check of a refactor.

    python benchmarks/same_as.py OTHER_CHECKOUT [--repeats N] [--out FILE.json]

Runs the same nine `wisardq run`s (the four presets, both rewards, three other pairings; 3,000
cycles, seed 11) in both checkouts, compares their `knowledge.json` byte for byte and their
`metrics.json` with the timing left out; then times a warm 20,000-cycle run and a 256-robot batch
of 2,000 cycles in the two checkouts side by side, alternating which goes first, and reports
the medians and the ratio (this checkout over the other). Each checkout runs from its own `src/`
(PYTHONPATH) with this interpreter. Prints (and with --out writes) JSON that names the command.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
RUNS = [
    ["--robot", "sonar13", "--preset", "paper-sim"],
    ["--robot", "sonar13", "--preset", "nav"],
    ["--robot", "ev3", "--preset", "paper-ev3"],
    ["--robot", "ev3", "--preset", "nav-ev3"],
    ["--robot", "sonar13", "--preset", "paper-sim", "--reward", "intrinsic"],
    ["--robot", "sonar13", "--preset", "nav", "--reward", "intrinsic"],
    ["--robot", "sonar13", "--preset", "nav", "--set", "state_maker=cluswisard"],
    ["--robot", "sonar13", "--preset", "paper-sim", "--set", "learner=sarsa"],
    ["--robot", "sonar13", "--preset", "nav", "--set", "state_maker=leader", "--set", "learner=expected-sarsa"],
]
# the batch through whichever module holds simulate_batch in that checkout (it moved in issue 24)
BATCH = ("import time\ntry:\n    from wisardq.loop.session import resolve_world, simulate_batch\nexcept ImportError:\n"
         "    from wisardq.runner import resolve_world, simulate_batch\nw = resolve_world('env1')\n"
         "simulate_batch(w, 'sonar13', cycles=200, seeds=list(range(256)))\nt = time.perf_counter()\n"
         "simulate_batch(w, 'sonar13', cycles=2000, seeds=list(range(256)))\nprint(time.perf_counter() - t)")


def wisardq(tree: Path, args: list[str]) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    return subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True, check=False)


def digest(doc: object) -> str:
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def behaviour(trees: list[Path], scratch: Path) -> list[dict[str, object]]:
    rows = []
    for i, args in enumerate(RUNS):
        seen = {}
        for k, tree in enumerate(trees):
            out = scratch / f"{k}-{i}"
            done = wisardq(tree, ["-m", "wisardq", "run", *args, "--cycles", "3000", "--seed", "11", "--out", str(out),
                                  "--quiet"])  # fmt: skip
            if done.returncode != 0:
                raise SystemExit(f"{tree}: wisardq run {' '.join(args)} exited {done.returncode}: {done.stderr[-300:]}")
            metrics = json.loads((out / "metrics.json").read_text())
            metrics.pop("timing", None)
            seen[k] = (hashlib.sha256((out / "knowledge.json").read_bytes()).hexdigest()[:16], digest(metrics))
        rows.append({"run": " ".join(args), "knowledge": [seen[0][0], seen[1][0]],
                     "knowledge_same": seen[0][0] == seen[1][0], "metrics_same": seen[0][1] == seen[1][1]})  # fmt: skip
    return rows


def speed(trees: list[Path], scratch: Path, repeats: int) -> dict[str, object]:
    times: dict[str, list[list[float]]] = {"run": [[], []], "batch": [[], []]}
    for r in range(repeats):
        for k in (0, 1) if r % 2 == 0 else (1, 0):  # alternate which checkout goes first
            t0 = time.perf_counter()
            done = wisardq(trees[k], ["-m", "wisardq", "run", "--cycles", "20000", "--seed", "3", "--out",
                                      str(scratch / f"speed-{k}-{r}"), "--quiet"])  # fmt: skip
            times["run"][k].append(time.perf_counter() - t0)
            batch = wisardq(trees[k], ["-c", BATCH])
            if done.returncode or batch.returncode:
                raise SystemExit(f"{trees[k]}: timing run failed: {done.stderr[-300:]} {batch.stderr[-300:]}")
            times["batch"][k].append(float(batch.stdout.strip()))
    out = {}
    for name, (this, other) in times.items():
        out[name] = {"this_s": sorted(this), "other_s": sorted(other), "this_median_s": statistics.median(this),
                     "other_median_s": statistics.median(other),
                     "ratio_this_over_other": statistics.median(this) / statistics.median(other)}  # fmt: skip
    return out


def commit_of(tree: Path) -> str:
    done = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return done.stdout.strip() or "unknown"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("other", type=Path, help="the other checkout (its src/ is run)")
    p.add_argument("--repeats", type=int, default=9)
    p.add_argument("--out", type=Path)
    args = p.parse_args()
    trees = [HERE, args.other.resolve()]
    with tempfile.TemporaryDirectory() as scratch:
        report = {
            "command": "python benchmarks/same_as.py " + " ".join(sys.argv[1:]),
            "this": str(HERE), "other": str(trees[1]),
            "commits": [commit_of(t) for t in trees],
            "behaviour": behaviour(trees, Path(scratch)),
            "speed": speed(trees, Path(scratch), args.repeats),
            "loadavg_1min_at_end": os.getloadavg()[0],
        }  # fmt: skip
    text = json.dumps(report, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    same = all(r["knowledge_same"] and r["metrics_same"] for r in report["behaviour"])  # type: ignore[index]
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
